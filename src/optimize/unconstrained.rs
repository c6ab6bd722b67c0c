//! Unconstrained problems by argmin's L-BFGS with its More-Thuente line
//! search, over the same [`NlpProblem`] abstraction (no constraints, no
//! finite bounds); reached through [`crate::optimize::minimize`] or the
//! older [`minimize_lbfgs`].

use super::kkt::KktResidual;
use super::minimize::Options;
use super::problem::{validate_start, EvalError, NlpProblem, OptimizeError};
use super::solution::{
    free_variable_reports, Evaluations, IterationRecord, ObjectiveReport, Solution, Status,
};
use argmin::core::observers::{Observe, ObserverMode};
use argmin::core::{CostFunction, Executor, Gradient, IterState, State, KV};
use argmin::solver::linesearch::MoreThuenteLineSearch;
use argmin::solver::quasinewton::LBFGS;
use std::sync::{Arc, Mutex};

/// L-BFGS settings of [`minimize_lbfgs`] (the one [`Options`] of
/// [`crate::optimize::minimize`] converts from them: `tolerance_grad` is its
/// `tolerance`, `tolerance_cost` its `objective_change_tolerance`).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct LbfgsOptions {
    /// Number of stored correction pairs.
    pub memory: usize,
    /// Converged when `|grad f|_2` is below this.
    pub tolerance_grad: f64,
    /// ... or when the objective changes by less than this.
    pub tolerance_cost: f64,
    pub max_iterations: u64,
}

impl Default for LbfgsOptions {
    fn default() -> Self {
        LbfgsOptions {
            memory: 7,
            tolerance_grad: 1e-10,
            tolerance_cost: 1e-15,
            max_iterations: 1000,
        }
    }
}

struct Adapter<'a, P: ?Sized>(&'a P);

impl<P: NlpProblem + ?Sized> CostFunction for Adapter<'_, P> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, x: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        let v = self.0.values(x)?;
        if !v.objective.is_finite() {
            return Err(EvalError::NonFinite {
                what: "objective".into(),
            }
            .into());
        }
        Ok(v.objective)
    }
}

impl<P: NlpProblem + ?Sized> Gradient for Adapter<'_, P> {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;
    fn gradient(&self, x: &Vec<f64>) -> Result<Vec<f64>, argmin::core::Error> {
        let d = self.0.derivatives(x)?;
        if d.gradient.len() != x.len() {
            return Err(EvalError::Shape {
                what: "objective gradient".into(),
                expected: x.len(),
                got: d.gradient.len(),
            }
            .into());
        }
        if d.gradient.iter().any(|g| !g.is_finite()) {
            return Err(EvalError::NonFinite {
                what: "objective gradient".into(),
            }
            .into());
        }
        Ok(d.gradient)
    }
}

type LState = IterState<Vec<f64>, Vec<f64>, (), (), (), f64>;

/// Records one history row per iteration.
struct Recorder(Arc<Mutex<Vec<IterationRecord>>>);

impl Observe<LState> for Recorder {
    fn observe_iter(&mut self, st: &LState, _kv: &KV) -> Result<(), argmin::core::Error> {
        let g = st.get_gradient().map_or(0.0, |g| inf_norm(g));
        let step = match (st.get_param(), st.get_prev_param()) {
            (Some(a), Some(b)) => a
                .iter()
                .zip(b)
                .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs())),
            _ => 0.0,
        };
        if let Ok(mut h) = self.0.lock() {
            h.push(IterationRecord {
                iteration: st.get_iter(),
                objective: st.get_cost(),
                kkt: g,
                step,
                alpha: 1.0,
                ..Default::default()
            });
        }
        Ok(())
    }
}

fn inf_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0_f64, |m, x| m.max(x.abs()))
}

/// Minimizes an unconstrained problem by L-BFGS. The problem must have no
/// constraints and no finite bounds (use [`crate::optimize::minimize_sqp`]
/// otherwise). The same as [`crate::optimize::minimize`] with
/// `Options::from(options)`.
pub fn minimize_lbfgs<P: NlpProblem>(
    problem: &P,
    x0: &[f64],
    options: &LbfgsOptions,
) -> Result<Solution, OptimizeError> {
    run_lbfgs(problem, x0, &Options::from(options))
}

/// The L-BFGS run of [`crate::optimize::minimize`].
pub(super) fn run_lbfgs<P: NlpProblem + ?Sized>(
    problem: &P,
    x0: &[f64],
    options: &Options,
) -> Result<Solution, OptimizeError> {
    let vars = problem.variables();
    let cons = problem.constraints();
    let method = "lbfgs".to_string();
    if !cons.is_empty() {
        return Err(OptimizeError::Unsupported {
            method,
            what: format!("{} constraints", cons.len()),
        });
    }
    if let Some(v) = vars
        .iter()
        .find(|v| v.lower.is_finite() || v.upper.is_finite())
    {
        return Err(OptimizeError::Unsupported {
            method,
            what: format!("bounds (variable {})", v.name),
        });
    }
    let x0 = validate_start(&vars, &cons, x0)?;
    let f0 = problem
        .values(&x0)
        .map_err(OptimizeError::StartEvaluation)?
        .objective;
    let bad = |e: argmin::core::Error| OptimizeError::Setting {
        name: "lbfgs".into(),
        message: e.to_string(),
    };
    let solver = LBFGS::new(MoreThuenteLineSearch::new(), options.memory.max(1))
        .with_tolerance_grad(options.tolerance_value())
        .map_err(bad)?
        .with_tolerance_cost(options.objective_change_tolerance)
        .map_err(bad)?;
    let history = Arc::new(Mutex::new(Vec::new()));
    let result = Executor::new(Adapter(problem), solver)
        .configure(|s| {
            s.param(x0.clone())
                .max_iters(options.iteration_limit())
                .counting(true)
        })
        .add_observer(Recorder(history.clone()), ObserverMode::Always)
        .ctrlc(false)
        .run();
    let history = history.lock().map(|h| h.clone()).unwrap_or_default();
    let (status, message, x, f, iterations, counts) = match result {
        Ok(r) => {
            let st = r.state;
            let (status, message) =
                Status::from_termination(st.get_termination_reason(), String::new);
            let x = st
                .get_best_param()
                .or(st.get_param())
                .cloned()
                .unwrap_or_else(|| x0.clone());
            (
                status,
                message,
                x,
                st.get_best_cost(),
                st.get_iter(),
                st.get_func_counts().clone(),
            )
        }
        Err(e) => {
            let (status, message) = Status::from_run_error(&e);
            // argmin does not hand back the state on error: report the last
            // recorded iterate's objective with the start point.
            (
                status,
                message,
                x0.clone(),
                f0,
                history.len() as u64,
                Default::default(),
            )
        }
    };
    let f = if f.is_finite() { f } else { f0 };
    let g = problem
        .derivatives(&x)
        .map(|d| d.gradient)
        .unwrap_or_default();
    let stationarity = inf_norm(&g);
    let count = |k: &str| counts.get(k).copied().unwrap_or(0);
    Ok(Solution {
        method: "lbfgs (argmin, More-Thuente)".into(),
        status,
        message,
        iterations,
        objective: ObjectiveReport {
            name: problem.objective_name(),
            initial: f0,
            final_value: f,
        },
        variables: free_variable_reports(&vars, &x0, &x),
        x,
        constraints: vec![],
        kkt: KktResidual {
            stationarity,
            max: stationarity,
            ..Default::default()
        },
        kkt_residual: stationarity,
        max_violation: 0.0,
        evaluations: Evaluations {
            values: count("cost_count"),
            derivatives: count("gradient_count"),
            ..Default::default()
        },
        best_feasible: None,
        history,
        fit: None,
    })
}
