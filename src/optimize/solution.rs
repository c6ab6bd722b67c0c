//! The result of an optimization: status, final design, constraint report
//! with multipliers, KKT residual, evaluation counts and per-iteration
//! history (for CSV and convergence charts). Serializable with serde.

use super::kkt::KktResidual;
use super::least_squares::{FitStatistics, ResidualReport};
use super::problem::EvalError;
use argmin::core::TerminationReason;
use serde::{Deserialize, Serialize};

/// How an optimization ended. Failures are statuses, never panics; the best
/// feasible point seen is kept in [`Solution::best_feasible`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Status {
    /// Scaled KKT residual below the tolerance (or, for argmin's
    /// unconstrained and least-squares solvers, their own convergence test).
    Converged,
    /// The linearized constraints cannot be made more feasible: a stationary
    /// point of the constraint violation that is not feasible.
    Infeasible,
    /// Maximum number of iterations reached.
    IterationLimit,
    /// No step along the search direction decreased the merit function.
    LineSearchFailure,
    /// The problem could not supply a derivative (e.g. repeated eigenvalue).
    DerivativeUnavailable,
    /// The QP subproblem could not be solved.
    QpFailure,
    /// The problem could not be evaluated (other than a missing derivative).
    EvaluationFailed,
    /// Stopped from outside (argmin interrupt or timeout).
    Interrupted,
}

impl Status {
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Converged => "converged",
            Status::Infeasible => "infeasible",
            Status::IterationLimit => "iteration_limit",
            Status::LineSearchFailure => "line_search_failure",
            Status::DerivativeUnavailable => "derivative_unavailable",
            Status::QpFailure => "qp_failure",
            Status::EvaluationFailed => "evaluation_failed",
            Status::Interrupted => "interrupted",
        }
    }

    /// The one reading of argmin's termination reason (every solver run
    /// under argmin's `Executor`): converged, iteration limit (with
    /// `limit_message` as its message), anything else an interruption.
    pub(crate) fn from_termination(
        reason: Option<&TerminationReason>,
        limit_message: impl FnOnce() -> String,
    ) -> (Status, String) {
        match reason {
            Some(TerminationReason::SolverConverged) => (Status::Converged, String::new()),
            Some(TerminationReason::MaxItersReached) => (Status::IterationLimit, limit_message()),
            Some(r) => (Status::Interrupted, r.text().to_string()),
            None => (Status::Interrupted, "not terminated".into()),
        }
    }

    /// The status of an argmin run that ended in an error raised while
    /// iterating: the problem's own [`EvalError`] (a missing derivative, or
    /// an evaluation failure), otherwise the line search's.
    pub(crate) fn from_run_error(e: &argmin::core::Error) -> (Status, String) {
        match e.downcast_ref::<EvalError>() {
            Some(ev @ EvalError::DerivativeUnavailable { .. }) => {
                (Status::DerivativeUnavailable, ev.to_string())
            }
            Some(ev) => (Status::EvaluationFailed, ev.to_string()),
            None => (Status::LineSearchFailure, e.to_string()),
        }
    }
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// One row of the iteration history: the iterate `x_k` (objective, largest
/// scaled constraint violation, scaled KKT residual with the multipliers of
/// the QP solved at `x_k`) and the step taken from it.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct IterationRecord {
    pub iteration: u64,
    pub objective: f64,
    pub violation: f64,
    pub kkt: f64,
    /// `|alpha d|_inf` of the accepted step (0 on the converged row).
    pub step: f64,
    /// Line-search step length (1 = full step).
    pub alpha: f64,
    /// l1 merit penalty parameter.
    pub penalty: f64,
    /// The QP linearization was inconsistent and the elastic QP was used.
    pub elastic: bool,
    /// The step was a second-order correction.
    pub second_order_correction: bool,
}

/// Evaluation counts (values only, values with first derivatives, Hessians).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Evaluations {
    pub values: u64,
    pub derivatives: u64,
    pub hessians: u64,
    pub qp_solves: u64,
}

impl Evaluations {
    pub fn total(&self) -> u64 {
        self.values + self.derivatives + self.hessians
    }
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObjectiveReport {
    pub name: String,
    pub initial: f64,
    #[serde(rename = "final")]
    pub final_value: f64,
}

/// A design variable at the end. Bounds are `None` when infinite.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VariableReport {
    pub name: String,
    pub initial: f64,
    pub value: f64,
    pub lower: Option<f64>,
    pub upper: Option<f64>,
    /// Bound multiplier (`L = f + ... + nu x`; negative at an active lower bound).
    pub multiplier: f64,
    pub active: bool,
}

/// A constraint at the end. Bounds are `None` when infinite.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConstraintReport {
    pub name: String,
    pub value: f64,
    pub lower: Option<f64>,
    pub upper: Option<f64>,
    /// `lambda_i` in `L = f + lambda^T c`: `-lambda_i` is d(optimal
    /// objective)/d(active bound).
    pub multiplier: f64,
    pub active: bool,
}

/// The best feasible point seen (largest scaled violation at most the
/// feasibility tolerance).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BestPoint {
    pub x: Vec<f64>,
    pub objective: f64,
    pub violation: f64,
    pub iteration: u64,
}

/// The residuals and statistics of a least-squares fit (Gauss-Newton).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct Fit {
    pub residuals: Vec<ResidualReport>,
    pub statistics: FitStatistics,
}

/// Everything a report needs about one optimization run.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct Solution {
    pub method: String,
    pub status: Status,
    /// Human-readable detail of the status (empty when converged).
    pub message: String,
    pub iterations: u64,
    pub objective: ObjectiveReport,
    /// Final variable values (also in `variables`).
    pub x: Vec<f64>,
    pub variables: Vec<VariableReport>,
    pub constraints: Vec<ConstraintReport>,
    pub kkt: KktResidual,
    /// `kkt.max`, the convergence measure.
    pub kkt_residual: f64,
    /// Largest scaled constraint violation at the final point.
    pub max_violation: f64,
    pub evaluations: Evaluations,
    pub best_feasible: Option<BestPoint>,
    pub history: Vec<IterationRecord>,
    /// A least-squares fit's residuals and statistics (Gauss-Newton only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fit: Option<Fit>,
}

pub(crate) fn opt_bound(b: f64) -> Option<f64> {
    b.is_finite().then_some(b)
}

/// Variable reports of an unconstrained (bound-free in the solver's sense)
/// run: no multipliers, nothing active.
pub(crate) fn free_variable_reports(
    vars: &[super::problem::Variable],
    x0: &[f64],
    x: &[f64],
) -> Vec<VariableReport> {
    vars.iter()
        .zip(x0.iter().zip(x))
        .map(|(v, (&initial, &value))| VariableReport {
            name: v.name.clone(),
            initial,
            value,
            lower: opt_bound(v.lower),
            upper: opt_bound(v.upper),
            multiplier: 0.0,
            active: false,
        })
        .collect()
}
