//! Sequential quadratic programming as an argmin [`Solver`].
//!
//! One iteration at `x_k` (Nocedal & Wright, Algorithm 18.3, line-search SQP):
//! 1. Hessian model `B_k`: damped BFGS (`hessian::damped_bfgs`) or the
//!    problem's exact Hessian of the Lagrangian made positive definite
//!    (`hessian::convexify`).
//! 2. QP subproblem by clarabel (`optimize::qp`); elastic QP with a
//!    steered penalty when the linearization is inconsistent, and an
//!    infeasibility verdict at a stationary point of the violation.
//! 3. Scaled KKT residual at `x_k` with the QP multipliers; stop when below
//!    the tolerance.
//! 4. Penalty `mu >= 1.1 |lambda|_inf` (so `d` descends on the l1 merit
//!    function), backtracking line search with a second-order correction.
//! 5. BFGS update with `y = grad L(x_{k+1}, lambda) - grad L(x_k, lambda)`.
//!
//! Everything that changes lives in [`SqpState`] (serializable), so argmin's
//! checkpointing resumes an interrupted run exactly.

mod eval;
pub(crate) mod hessian;
mod linesearch;
pub mod state;
mod step;

use crate::optimize::kkt::{self, KktPoint};
use crate::optimize::problem::{
    check_hessian, validate_start, EvalError, NlpProblem, OptimizeError,
};
use crate::optimize::solution::{BestPoint, IterationRecord, Status};
use argmin::core::{Error, Problem, Solver, TerminationReason, TerminationStatus, KV};
use eval::eval_derivatives;
use linesearch::{search, Search, SearchOutcome};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};
pub use state::SqpState;
use step::StepOutcome;

/// Which Hessian model the QP uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HessianMode {
    /// Powell-damped BFGS approximation of the Lagrangian Hessian.
    Bfgs,
    /// The problem's exact Lagrangian Hessian
    /// ([`NlpProblem::lagrangian_hessian`]), convexified where needed.
    Exact,
}

/// SQP settings (all have defaults; [`crate::optimize::Options::sqp_settings`]
/// gives them from the one option struct).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct SqpSettings {
    /// Convergence: scaled KKT residual ([`crate::optimize::KktResidual`]) at most this.
    pub tolerance: f64,
    /// Largest scaled violation for a point to count as feasible (best
    /// feasible point, active flags in the report).
    pub feasibility_tolerance: f64,
    pub hessian: HessianMode,
    pub second_order_correction: bool,
    /// Armijo sufficient-decrease constant.
    pub armijo: f64,
    pub max_backtracks: u32,
    /// Upper limit of the elastic-mode penalty.
    pub max_penalty: f64,
}

impl Default for SqpSettings {
    fn default() -> Self {
        SqpSettings {
            tolerance: 1e-8,
            feasibility_tolerance: 1e-6,
            hessian: HessianMode::Bfgs,
            second_order_correction: true,
            armijo: 1e-4,
            max_backtracks: 40,
            max_penalty: 1e12,
        }
    }
}

impl SqpSettings {
    pub fn validate(&self) -> Result<(), OptimizeError> {
        let bad = |name: &str, message: &str| {
            Err(OptimizeError::Setting {
                name: name.into(),
                message: message.into(),
            })
        };
        if !(self.tolerance > 0.0 && self.tolerance < 1.0) {
            return bad("tolerance", "expected a number in (0, 1)");
        }
        if !(self.feasibility_tolerance > 0.0 && self.feasibility_tolerance < 1.0) {
            return bad("feasibility_tolerance", "expected a number in (0, 1)");
        }
        if !(self.armijo > 0.0 && self.armijo < 0.5) {
            return bad("armijo", "expected a number in (0, 0.5)");
        }
        if self.max_backtracks == 0 {
            return bad("max_backtracks", "expected at least 1");
        }
        if !(self.max_penalty >= 10.0 && self.max_penalty.is_finite()) {
            return bad("max_penalty", "expected a finite number >= 10");
        }
        Ok(())
    }
}

/// The SQP solver. Use it with argmin's `Executor` (state [`SqpState`],
/// start point via `configure(|s| s.param(x0).max_iters(k))`), or through
/// [`crate::optimize::minimize`].
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Sqp {
    pub settings: SqpSettings,
}

impl Sqp {
    pub fn new(settings: SqpSettings) -> Result<Self, OptimizeError> {
        settings.validate()?;
        Ok(Sqp { settings })
    }
}

impl SqpState {
    /// Start point (argmin `configure` style).
    #[must_use]
    pub fn param(mut self, x0: Vec<f64>) -> Self {
        self.x = x0;
        self
    }
}

fn status_of(e: &EvalError) -> Status {
    match e {
        EvalError::DerivativeUnavailable { .. } => Status::DerivativeUnavailable,
        _ => Status::EvaluationFailed,
    }
}

fn kv(st: &SqpState) -> Option<KV> {
    Some(argmin::kv!(
        "objective" => st.objective;
        "violation" => st.violation;
        "kkt" => st.kkt.max;
        "penalty" => st.penalty;
    ))
}

impl Sqp {
    fn update_best(&self, st: &mut SqpState) {
        if st.violation <= self.settings.feasibility_tolerance
            && st.best.as_ref().is_none_or(|b| st.objective < b.objective)
        {
            st.best = Some(BestPoint {
                x: st.x.clone(),
                objective: st.objective,
                violation: st.violation,
                iteration: st.iter,
            });
        }
    }

    fn kkt_at(
        &self,
        st: &SqpState,
        jac: &DMatrix<f64>,
        lambda: &[f64],
        nu: &[f64],
    ) -> kkt::KktResidual {
        kkt::residual(
            &KktPoint {
                x: &st.x,
                gradient: &st.gradient,
                jacobian: jac,
                constraints: &st.constraint_values,
                lambda,
                nu,
            },
            &st.variables,
            &st.constraints,
        )
    }
}

impl<O: NlpProblem> Solver<O, SqpState> for Sqp {
    fn name(&self) -> &str {
        "SQP (clarabel QP, l1 merit line search)"
    }

    fn init(
        &mut self,
        problem: &mut Problem<O>,
        mut st: SqpState,
    ) -> Result<(SqpState, Option<KV>), Error> {
        self.settings.validate()?;
        let (vars, cons) = problem.problem("setup", |p| Ok((p.variables(), p.constraints())))?;
        let x0 = validate_start(&vars, &cons, &st.x)?;
        let (n, m) = (vars.len(), cons.len());
        st.variables = vars;
        st.constraints = cons;
        st.constraint_values = vec![0.0; m];
        let d = eval_derivatives(problem, &mut st, &x0).map_err(OptimizeError::StartEvaluation)?;
        if self.settings.hessian == HessianMode::Exact {
            st.evaluations.hessians += 1;
            let h = problem
                .problem("hessian_count", |p| {
                    Ok(p.lagrangian_hessian(&x0, 1.0, &vec![0.0; m]))
                })?
                .map_err(OptimizeError::StartEvaluation)?;
            match h {
                Some(h) => check_hessian(&h, n).map_err(OptimizeError::StartEvaluation)?,
                None => {
                    return Err(OptimizeError::Setting {
                        name: "hessian".into(),
                        message: "exact Hessian requested, but the problem supplies none".into(),
                    }
                    .into())
                }
            }
        }
        st.x0 = x0.clone();
        st.set_point(x0, d);
        st.lambda = vec![0.0; m];
        st.nu = vec![0.0; n];
        st.set_hessian(&DMatrix::identity(n, n));
        st.hessian_scaled = false;
        st.penalty = 0.0;
        st.active_constraints = st.constraints.iter().map(|k| k.is_equality()).collect();
        st.active_bounds = vec![false; n];
        st.objective_initial = st.objective;
        st.violation = kkt::max_scaled_violation(&st.constraint_values, &st.constraints);
        let jac = st.jacobian_matrix();
        st.kkt = self.kkt_at(&st, &jac, &st.lambda.clone(), &st.nu.clone());
        self.update_best(&mut st);
        let k = kv(&st);
        Ok((st, k))
    }

    fn next_iter(
        &mut self,
        problem: &mut Problem<O>,
        mut st: SqpState,
    ) -> Result<(SqpState, Option<KV>), Error> {
        let set = self.settings.clone();
        let n = st.n();
        let jac = st.jacobian_matrix();
        // 1. Hessian model.
        let b = match set.hessian {
            HessianMode::Bfgs => st.hessian_matrix(),
            HessianMode::Exact => {
                st.evaluations.hessians += 1;
                st.count("hessian_count");
                let (x, lam) = (st.x.clone(), st.lambda.clone());
                let h = problem
                    .problem("hessian_count", |p| Ok(p.lagrangian_hessian(&x, 1.0, &lam)))?
                    .and_then(|h| {
                        h.ok_or(EvalError::Failed {
                            reason: "the problem stopped supplying a Hessian".into(),
                        })
                    })
                    .and_then(|h| check_hessian(&h, n).map(|_| h));
                match h {
                    Ok(h) => {
                        hessian::convexify(&h, &jac, &st.active_constraints, &st.active_bounds).0
                    }
                    Err(e) => {
                        st.stop(status_of(&e), e.to_string());
                        return Ok((st, None));
                    }
                }
            }
        };
        // 2. Step.
        let (outcome, solves) = step::compute(&st, &b, &jac, set.tolerance, set.max_penalty);
        st.evaluations.qp_solves += solves;
        let mut rec = IterationRecord {
            iteration: st.iter,
            objective: st.objective,
            violation: st.violation,
            kkt: st.kkt.max,
            penalty: st.penalty,
            ..Default::default()
        };
        let step = match outcome {
            StepOutcome::Step(s) => s,
            StepOutcome::Infeasible(msg) => {
                rec.elastic = true;
                st.history.push(rec);
                st.stop(Status::Infeasible, msg);
                return Ok((st, None));
            }
            StepOutcome::Failed(msg) => {
                st.history.push(rec);
                st.stop(Status::QpFailure, msg);
                return Ok((st, None));
            }
        };
        let qp = step.qp;
        // 3. KKT residual at x_k with the fresh multipliers.
        let kkt = self.kkt_at(&st, &jac, &qp.lambda, &qp.nu);
        st.kkt = kkt;
        st.lambda = qp.lambda.clone();
        st.nu = qp.nu.clone();
        let s_d = qp
            .lambda
            .iter()
            .chain(&qp.nu)
            .fold(1.0_f64, |a, v| a.max(v.abs()));
        st.active_constraints = st
            .constraints
            .iter()
            .zip(&qp.lambda)
            .map(|(k, l)| k.is_equality() || l.abs() > 1e-8 * s_d)
            .collect();
        st.active_bounds = qp.nu.iter().map(|l| l.abs() > 1e-8 * s_d).collect();
        rec.kkt = kkt.max;
        rec.elastic = step.elastic;
        if !step.elastic && kkt.max <= set.tolerance {
            st.history.push(rec);
            st.stop(Status::Converged, "");
            let k = kv(&st);
            return Ok((st, k));
        }
        let d = DVector::from_column_slice(&qp.d);
        let xmax = st.x.iter().fold(1.0_f64, |a, v| a.max(v.abs()));
        if step.elastic && d.amax() <= set.tolerance * xmax {
            st.history.push(rec);
            st.stop(
                Status::Infeasible,
                "the elastic step vanished while the constraints are still violated",
            );
            return Ok((st, None));
        }
        // 4. Penalty and line search.
        let lam_inf = qp.lambda.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        let mut mu = st.penalty.max(step.penalty);
        if !step.elastic && mu < lam_inf * 1.1 {
            // Han-Powell rule: mu > |lambda|_inf makes d a descent direction
            // of the l1 merit function (N&W Theorem 18.2); elastic steps
            // have |lambda| <= rho = mu by construction.
            mu = lam_inf * 1.5;
        }
        let theta = kkt::l1_violation(&st.constraint_values, &st.constraints);
        let g = DVector::from_column_slice(&st.gradient);
        let slope = g.dot(&d) - mu * (theta - qp.slack_sum);
        rec.penalty = mu;
        let outcome = if slope < 0.0 {
            search(
                problem,
                &mut st,
                &Search {
                    b: &b,
                    jac: &jac,
                    d: &qp.d,
                    penalty: mu,
                    slope,
                    armijo: set.armijo,
                    max_backtracks: set.max_backtracks,
                    second_order_correction: set.second_order_correction && !step.elastic,
                },
            )
        } else {
            SearchOutcome::Failed {
                message: format!(
                    "QP step is not a descent direction of the merit function (slope {slope:.3e}, |d| {:.3e}); \
                     scaled KKT residual {:.3e}",
                    d.amax(),
                    kkt.max
                ),
                derivative: None,
            }
        };
        let acc = match outcome {
            SearchOutcome::Accepted(a) => a,
            SearchOutcome::Failed {
                message,
                derivative,
            } => {
                st.history.push(rec);
                if set.hessian == HessianMode::Bfgs && st.line_search_failures == 0 {
                    // Restart the quasi-Newton model once before giving up.
                    st.line_search_failures += 1;
                    st.set_hessian(&DMatrix::identity(n, n));
                    st.hessian_scaled = false;
                    st.penalty = mu;
                    let k = kv(&st);
                    return Ok((st, k));
                }
                let (status, msg) = match derivative {
                    Some(e) => (status_of(&e), format!("{message}; {e}")),
                    None => (Status::LineSearchFailure, message),
                };
                st.stop(status, msg);
                return Ok((st, None));
            }
        };
        st.line_search_failures = 0;
        // 5. Quasi-Newton update and the new iterate.
        let jac1 = if st.m() == 0 {
            DMatrix::zeros(0, n)
        } else {
            acc.derivatives.jacobian.clone()
        };
        let lam = DVector::from_column_slice(&qp.lambda);
        let g1 = DVector::from_column_slice(&acc.derivatives.gradient);
        let s = DVector::from_column_slice(&acc.x) - DVector::from_column_slice(&st.x);
        if set.hessian == HessianMode::Bfgs {
            let y = (&g1 - &g) + (jac1.transpose() - jac.transpose()) * &lam;
            let mut bm = st.hessian_matrix();
            if hessian::damped_bfgs(&mut bm, &s, &y, !st.hessian_scaled) {
                st.hessian_scaled = true;
                st.set_hessian(&bm);
            }
        }
        rec.step = s.amax();
        rec.alpha = acc.alpha;
        rec.second_order_correction = acc.soc;
        st.history.push(rec);
        st.penalty = mu;
        st.set_point(acc.x, acc.derivatives);
        st.violation = kkt::max_scaled_violation(&st.constraint_values, &st.constraints);
        let jac1 = st.jacobian_matrix();
        st.kkt = self.kkt_at(&st, &jac1, &qp.lambda, &qp.nu);
        // The argmin iteration counter is incremented after this call.
        st.iter += 1;
        self.update_best(&mut st);
        st.iter -= 1;
        let k = kv(&st);
        Ok((st, k))
    }

    fn terminate(&mut self, st: &SqpState) -> TerminationStatus {
        match st.status {
            None => TerminationStatus::NotTerminated,
            Some(Status::Converged) => {
                TerminationStatus::Terminated(TerminationReason::SolverConverged)
            }
            Some(s) => {
                TerminationStatus::Terminated(TerminationReason::SolverExit(s.as_str().into()))
            }
        }
    }
}
