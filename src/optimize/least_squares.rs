//! Nonlinear least squares `min 1/2 |r(x)|^2` by argmin's Gauss-Newton
//! method with a backtracking (Armijo) line search, and the statistics of
//! the fit: residuals, `sigma^2 = r^T r / (m - n)`, the covariance
//! `sigma^2 (J^T J)^-1` of the fitted parameters, their standard errors and
//! correlation matrix (the linearized-regression formulas, e.g. Bates &
//! Watts, *Nonlinear Regression Analysis*, 1988, Sec. 2.3; the NIST StRD
//! certified standard deviations use the same definition). Reached through
//! [`crate::optimize::minimize`] (`Problem::least_squares`, method
//! Gauss-Newton) or the older [`least_squares`].

use super::kkt::KktResidual;
use super::minimize::Options;
use super::problem::{EvalError, OptimizeError, Variable};
use super::solution::{
    free_variable_reports, Evaluations, Fit, IterationRecord, ObjectiveReport, Solution, Status,
};
use argmin::core::observers::{Observe, ObserverMode};
use argmin::core::{Executor, IterState, Jacobian, Operator, State, KV};
use argmin::solver::gaussnewton::GaussNewtonLS;
use argmin::solver::linesearch::condition::ArmijoCondition;
use argmin::solver::linesearch::BacktrackingLineSearch;
use nalgebra::{DMatrix, DVector};
use serde::Serialize;
use std::sync::{Arc, Mutex};

/// A residual vector `r(x)` (length `m >= n`) with its Jacobian.
pub trait LeastSquaresProblem {
    /// The fitted parameters (bounds must be infinite: Gauss-Newton is unconstrained).
    fn variables(&self) -> Vec<Variable>;
    /// Names of the residuals, for the report.
    fn residual_names(&self) -> Vec<String>;
    fn residuals(&self, x: &[f64]) -> Result<Vec<f64>, EvalError>;
    /// `dr/dx`, `m x n`.
    fn jacobian(&self, x: &[f64]) -> Result<DMatrix<f64>, EvalError>;
}

/// The options of [`least_squares`] (the one [`Options`] of
/// [`crate::optimize::minimize`] converts from them).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct LeastSquaresOptions {
    pub max_iterations: u64,
    /// Converged when `|r|` (relative to `max(1, |r(x0)|)`) changes by less than this.
    pub tolerance: f64,
}

impl Default for LeastSquaresOptions {
    fn default() -> Self {
        LeastSquaresOptions {
            max_iterations: 100,
            tolerance: 1e-13,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResidualReport {
    pub name: String,
    pub value: f64,
}

/// Linearized statistics of a fit at its solution.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct FitStatistics {
    pub sum_of_squares: f64,
    pub degrees_of_freedom: usize,
    /// `r^T r / (m - n)`; `None` when `m <= n`.
    pub sigma2: Option<f64>,
    /// `sqrt(diag(covariance))`; `None` without degrees of freedom or with a
    /// rank-deficient Jacobian.
    pub standard_errors: Option<Vec<f64>>,
    pub covariance: Option<Vec<Vec<f64>>>,
    pub correlation: Option<Vec<Vec<f64>>>,
    /// Why the covariance is missing, if it is.
    pub note: String,
}

/// `sigma^2 (J^T J)^-1` by the QR factorization `J = Q R` (so
/// `(J^T J)^-1 = R^-1 R^-T`, without forming the squared-condition normal
/// matrix).
pub fn fit_statistics(r: &[f64], jac: &DMatrix<f64>) -> FitStatistics {
    let (m, n) = (jac.nrows(), jac.ncols());
    let sum_of_squares: f64 = r.iter().map(|v| v * v).sum();
    let mut out = FitStatistics {
        sum_of_squares,
        degrees_of_freedom: m.saturating_sub(n),
        sigma2: None,
        standard_errors: None,
        covariance: None,
        correlation: None,
        note: String::new(),
    };
    if m <= n || r.len() != m {
        out.note = format!("{m} residuals for {n} parameters: no degrees of freedom");
        return out;
    }
    let sigma2 = sum_of_squares / (m - n) as f64;
    out.sigma2 = Some(sigma2);
    let rr = jac.clone().qr().r();
    let dmax = rr.diagonal().amax();
    if dmax.is_nan() || dmax <= 0.0 || rr.diagonal().iter().any(|d| d.abs() <= 1e-12 * dmax) {
        out.note = "the Jacobian is rank deficient: parameters are not identifiable".into();
        return out;
    }
    let Some(rinv) = rr.solve_upper_triangular(&DMatrix::identity(n, n)) else {
        out.note = "the Jacobian's R factor is singular".into();
        return out;
    };
    let cov = &rinv * rinv.transpose() * sigma2;
    let se: Vec<f64> = (0..n).map(|i| cov[(i, i)].sqrt()).collect();
    out.correlation = Some(
        (0..n)
            .map(|i| (0..n).map(|j| cov[(i, j)] / (se[i] * se[j])).collect())
            .collect(),
    );
    out.covariance = Some(
        (0..n)
            .map(|i| (0..n).map(|j| cov[(i, j)]).collect())
            .collect(),
    );
    out.standard_errors = Some(se);
    out
}

#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct LeastSquaresSolution {
    /// Status, iterations, parameters; the objective is `r^T r`.
    pub solution: Solution,
    pub residuals: Vec<ResidualReport>,
    pub statistics: FitStatistics,
}

/// The argmin operator: residuals scaled by `1 / max(1, |r(x0)|)` (the
/// Gauss-Newton step is invariant to it; it keeps argmin's line search,
/// which works on `|r|`, well scaled).
struct Adapter<'a, P: ?Sized> {
    problem: &'a P,
    scale: f64,
    m: usize,
}

impl<P: LeastSquaresProblem + ?Sized> Adapter<'_, P> {
    fn checked(&self, r: Vec<f64>) -> Result<DVector<f64>, argmin::core::Error> {
        if r.len() != self.m {
            return Err(EvalError::Shape {
                what: "residuals".into(),
                expected: self.m,
                got: r.len(),
            }
            .into());
        }
        if r.iter().any(|v| !v.is_finite()) {
            return Err(EvalError::NonFinite {
                what: "residuals".into(),
            }
            .into());
        }
        Ok(DVector::from_vec(r) * self.scale)
    }
}

impl<P: LeastSquaresProblem + ?Sized> Operator for Adapter<'_, P> {
    type Param = DVector<f64>;
    type Output = DVector<f64>;
    fn apply(&self, x: &DVector<f64>) -> Result<DVector<f64>, argmin::core::Error> {
        self.checked(self.problem.residuals(x.as_slice())?)
    }
}

impl<P: LeastSquaresProblem + ?Sized> Jacobian for Adapter<'_, P> {
    type Param = DVector<f64>;
    type Jacobian = DMatrix<f64>;
    fn jacobian(&self, x: &DVector<f64>) -> Result<DMatrix<f64>, argmin::core::Error> {
        let j = self.problem.jacobian(x.as_slice())?;
        if j.nrows() != self.m || j.ncols() != x.len() {
            return Err(EvalError::Shape {
                what: "residual Jacobian (rows x columns)".into(),
                expected: self.m * x.len(),
                got: j.nrows() * j.ncols(),
            }
            .into());
        }
        if j.iter().any(|v| !v.is_finite()) {
            return Err(EvalError::NonFinite {
                what: "residual Jacobian".into(),
            }
            .into());
        }
        Ok(j * self.scale)
    }
}

type GState = IterState<DVector<f64>, DVector<f64>, DMatrix<f64>, (), (), f64>;

/// Keeps the history and the last iterate (argmin returns no state on error).
/// History rows and the last iterate.
type Record = (Vec<IterationRecord>, Option<Vec<f64>>);

struct Recorder(Arc<Mutex<Record>>);

impl Observe<GState> for Recorder {
    fn observe_iter(&mut self, st: &GState, _kv: &KV) -> Result<(), argmin::core::Error> {
        if let (Ok(mut h), Some(x)) = (self.0.lock(), st.get_param()) {
            h.0.push(IterationRecord {
                iteration: st.get_iter(),
                objective: st.get_cost(),
                alpha: 1.0,
                ..Default::default()
            });
            h.1 = Some(x.as_slice().to_vec());
        }
        Ok(())
    }
}

/// Fits `problem` from `x0` by Gauss-Newton with an Armijo line search.
/// The same as [`crate::optimize::minimize`] of
/// `Problem::least_squares(problem)` with `Options::from(options)`.
pub fn least_squares<P: LeastSquaresProblem>(
    problem: &P,
    x0: &[f64],
    options: &LeastSquaresOptions,
) -> Result<LeastSquaresSolution, OptimizeError> {
    let mut solution = run_gauss_newton(problem, x0, &Options::from(options))?;
    let (residuals, statistics) = match solution.fit.take() {
        Some(f) => (f.residuals, f.statistics),
        None => return Err(OptimizeError::Solver("Gauss-Newton returned no fit".into())),
    };
    Ok(LeastSquaresSolution {
        solution,
        residuals,
        statistics,
    })
}

/// The Gauss-Newton run of [`crate::optimize::minimize`]: the solution
/// with its [`Solution::fit`].
pub(super) fn run_gauss_newton<P: LeastSquaresProblem + ?Sized>(
    problem: &P,
    x0: &[f64],
    options: &Options,
) -> Result<Solution, OptimizeError> {
    let vars = problem.variables();
    let names = problem.residual_names();
    let (n, m) = (vars.len(), names.len());
    if x0.len() != n {
        return Err(OptimizeError::StartLength {
            expected: n,
            got: x0.len(),
        });
    }
    if let Some(v) = vars
        .iter()
        .find(|v| v.lower.is_finite() || v.upper.is_finite())
    {
        return Err(OptimizeError::Unsupported {
            method: "gauss-newton".into(),
            what: format!("bounds (variable {})", v.name),
        });
    }
    if m < n {
        return Err(OptimizeError::LeastSquares(format!(
            "{m} residuals cannot determine {n} parameters"
        )));
    }
    let r0 = problem
        .residuals(x0)
        .map_err(OptimizeError::StartEvaluation)?;
    if r0.len() != m || r0.iter().any(|v| !v.is_finite()) {
        return Err(OptimizeError::StartEvaluation(EvalError::NonFinite {
            what: format!("residuals (expected {m} finite numbers)"),
        }));
    }
    let norm0 = r0.iter().map(|v| v * v).sum::<f64>().sqrt();
    let adapter = Adapter {
        problem,
        scale: 1.0 / norm0.max(1.0),
        m,
    };
    let bad = |e: argmin::core::Error| OptimizeError::Setting {
        name: "gauss-newton".into(),
        message: e.to_string(),
    };
    let ls = BacktrackingLineSearch::new(ArmijoCondition::new(options.armijo).map_err(bad)?);
    let solver = GaussNewtonLS::new(ls)
        .with_tolerance(options.tolerance_value())
        .map_err(bad)?;
    let rec = Arc::new(Mutex::new((Vec::new(), None)));
    let result = Executor::new(adapter, solver)
        .configure(|s| {
            s.param(DVector::from_column_slice(x0))
                .max_iters(options.iteration_limit())
                .counting(true)
        })
        .add_observer(Recorder(rec.clone()), ObserverMode::Always)
        .ctrlc(false)
        .run();
    let (history, last) = rec.lock().map(|h| h.clone()).unwrap_or_default();
    let (status, message, x, iterations, counts) = match result {
        Ok(r) => {
            let st = r.state;
            let (status, message) =
                Status::from_termination(st.get_termination_reason(), String::new);
            let x = st
                .get_param()
                .map(|p| p.as_slice().to_vec())
                .unwrap_or_else(|| x0.to_vec());
            (
                status,
                message,
                x,
                st.get_iter(),
                st.get_func_counts().clone(),
            )
        }
        Err(e) => {
            let (status, message) = Status::from_run_error(&e);
            let x = last.unwrap_or_else(|| x0.to_vec());
            (status, message, x, history.len() as u64, Default::default())
        }
    };
    let at_end = |e: EvalError| {
        OptimizeError::LeastSquares(format!("cannot evaluate at the final point: {e}"))
    };
    let r = problem.residuals(&x).map_err(at_end)?;
    let jac = problem.jacobian(&x).map_err(at_end)?;
    let statistics = fit_statistics(&r, &jac);
    let grad = jac.transpose() * DVector::from_column_slice(&r);
    let stationarity = grad.amax();
    let count = |k: &str| counts.get(k).copied().unwrap_or(0);
    let residuals = names
        .into_iter()
        .zip(r)
        .map(|(name, value)| ResidualReport { name, value })
        .collect();
    Ok(Solution {
        method: "gauss-newton (argmin, Armijo backtracking)".into(),
        status,
        message,
        iterations,
        objective: ObjectiveReport {
            name: "sum of squared residuals".into(),
            initial: norm0 * norm0,
            final_value: statistics.sum_of_squares,
        },
        variables: free_variable_reports(&vars, x0, &x),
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
            values: count("operator_count"),
            derivatives: count("jacobian_count"),
            ..Default::default()
        },
        best_feasible: None,
        history,
        fit: Some(Fit {
            residuals,
            statistics,
        }),
    })
}
