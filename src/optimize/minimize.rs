//! The one way into the optimizers: [`minimize`] a [`Problem`] from a start
//! point with one [`Options`] whose [`Method`] picks the solver, and one
//! tolerance vocabulary for all three:
//!
//! | method | problem | `tolerance` is the bound on | default |
//! |---|---|---|---|
//! | [`Method::Sqp`] | [`NlpProblem`] | the scaled KKT residual ([`crate::optimize::KktResidual`]) | 1e-8 |
//! | [`Method::Lbfgs`] | [`NlpProblem`], no constraints or bounds | `\|grad f\|_2` | 1e-10 |
//! | [`Method::GaussNewton`] | [`LeastSquaresProblem`] | the change of `\|r\|` relative to `max(1, \|r(x0)\|)` | 1e-13 |
//!
//! The solvers themselves are unchanged: SQP (Nocedal & Wright,
//! *Numerical Optimization*, 2nd ed., Algorithm 18.3, [`crate::optimize::sqp`]),
//! argmin's L-BFGS with the More-Thuente line search (N&W Algorithm 7.5)
//! and argmin's Gauss-Newton with Armijo backtracking (N&W Sec. 10.3).
//! `minimize_sqp`, `minimize_lbfgs` and `least_squares` remain as thin
//! wrappers with their own option structs.

use super::driver::{run_sqp, CheckpointOptions, SqpObserver, SqpOptions};
use super::least_squares::{run_gauss_newton, LeastSquaresOptions, LeastSquaresProblem};
use super::problem::{NlpProblem, OptimizeError};
use super::solution::Solution;
use super::sqp::{HessianMode, SqpSettings};
use super::unconstrained::{run_lbfgs, LbfgsOptions};

/// Which solver [`minimize`] runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[non_exhaustive]
pub enum Method {
    /// Sequential quadratic programming: bounds and general constraints.
    #[default]
    Sqp,
    /// argmin's L-BFGS: unconstrained problems without bounds.
    Lbfgs,
    /// argmin's Gauss-Newton: unconstrained nonlinear least squares.
    GaussNewton,
}

impl Method {
    /// The names of the methods (study files, reports), in order.
    pub const NAMES: [&'static str; 3] = ["sqp", "lbfgs", "gauss-newton"];

    pub fn name(self) -> &'static str {
        match self {
            Method::Sqp => "sqp",
            Method::Lbfgs => "lbfgs",
            Method::GaussNewton => "gauss-newton",
        }
    }

    /// The method of a name in [`Method::NAMES`].
    pub fn from_name(name: &str) -> Option<Method> {
        match name {
            "sqp" => Some(Method::Sqp),
            "lbfgs" => Some(Method::Lbfgs),
            "gauss-newton" => Some(Method::GaussNewton),
            _ => None,
        }
    }

    /// The iteration limit when [`Options::max_iterations`] is `None`.
    pub fn default_max_iterations(self) -> u64 {
        match self {
            Method::Sqp | Method::GaussNewton => 100,
            Method::Lbfgs => 1000,
        }
    }

    /// The tolerance when [`Options::tolerance`] is `None` (see the module
    /// docs for what it bounds).
    pub fn default_tolerance(self) -> f64 {
        match self {
            Method::Sqp => 1e-8,
            Method::Lbfgs => 1e-10,
            Method::GaussNewton => 1e-13,
        }
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The options of [`minimize`], for every method. Build with
/// `Options::new(method)` (or `Options::default()`, SQP) and the `with_*`
/// methods; a setting a method does not use is ignored by it.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Options {
    pub method: Method,
    /// Iteration limit; `None`: [`Method::default_max_iterations`].
    pub max_iterations: Option<u64>,
    /// The method's convergence test (module docs); `None`:
    /// [`Method::default_tolerance`].
    pub tolerance: Option<f64>,
    /// L-BFGS: converged also when the objective changes by less than this.
    pub objective_change_tolerance: f64,
    /// SQP: the largest scaled violation of a feasible point (best feasible
    /// point, active flags of the report).
    pub feasibility_tolerance: f64,
    /// SQP: the Hessian model of the QP subproblems.
    pub hessian: HessianMode,
    /// SQP: try a second-order correction when a step is rejected.
    pub second_order_correction: bool,
    /// SQP and Gauss-Newton: the Armijo sufficient-decrease constant of
    /// the backtracking line search.
    pub armijo: f64,
    /// SQP: most backtracking steps per line search.
    pub max_backtracks: u32,
    /// SQP: upper limit of the elastic-mode penalty.
    pub max_penalty: f64,
    /// L-BFGS: number of stored correction pairs.
    pub memory: usize,
    /// SQP: checkpoint file and resume (the other methods run without).
    pub checkpoint: Option<CheckpointOptions>,
}

impl Default for Options {
    fn default() -> Self {
        Options::new(Method::Sqp)
    }
}

impl Options {
    /// The defaults of every setting, with `method`.
    pub fn new(method: Method) -> Self {
        let sqp = SqpSettings::default();
        Options {
            method,
            max_iterations: None,
            tolerance: None,
            objective_change_tolerance: LbfgsOptions::default().tolerance_cost,
            feasibility_tolerance: sqp.feasibility_tolerance,
            hessian: sqp.hessian,
            second_order_correction: sqp.second_order_correction,
            armijo: sqp.armijo,
            max_backtracks: sqp.max_backtracks,
            max_penalty: sqp.max_penalty,
            memory: LbfgsOptions::default().memory,
            checkpoint: None,
        }
    }
    pub fn with_method(mut self, method: Method) -> Self {
        self.method = method;
        self
    }
    pub fn with_max_iterations(mut self, max_iterations: u64) -> Self {
        self.max_iterations = Some(max_iterations);
        self
    }
    pub fn with_tolerance(mut self, tolerance: f64) -> Self {
        self.tolerance = Some(tolerance);
        self
    }
    pub fn with_objective_change_tolerance(mut self, tolerance: f64) -> Self {
        self.objective_change_tolerance = tolerance;
        self
    }
    pub fn with_feasibility_tolerance(mut self, tolerance: f64) -> Self {
        self.feasibility_tolerance = tolerance;
        self
    }
    pub fn with_hessian(mut self, hessian: HessianMode) -> Self {
        self.hessian = hessian;
        self
    }
    pub fn with_second_order_correction(mut self, on: bool) -> Self {
        self.second_order_correction = on;
        self
    }
    pub fn with_armijo(mut self, armijo: f64) -> Self {
        self.armijo = armijo;
        self
    }
    pub fn with_max_backtracks(mut self, max_backtracks: u32) -> Self {
        self.max_backtracks = max_backtracks;
        self
    }
    pub fn with_max_penalty(mut self, max_penalty: f64) -> Self {
        self.max_penalty = max_penalty;
        self
    }
    pub fn with_memory(mut self, memory: usize) -> Self {
        self.memory = memory;
        self
    }
    pub fn with_checkpoint(mut self, checkpoint: CheckpointOptions) -> Self {
        self.checkpoint = Some(checkpoint);
        self
    }

    /// The iteration limit in force.
    pub fn iteration_limit(&self) -> u64 {
        self.max_iterations
            .unwrap_or(self.method.default_max_iterations())
    }

    /// The tolerance in force.
    pub fn tolerance_value(&self) -> f64 {
        self.tolerance.unwrap_or(self.method.default_tolerance())
    }

    /// The settings of the SQP solver (for argmin's `Executor` directly).
    pub fn sqp_settings(&self) -> SqpSettings {
        SqpSettings {
            tolerance: self.tolerance.unwrap_or(Method::Sqp.default_tolerance()),
            feasibility_tolerance: self.feasibility_tolerance,
            hessian: self.hessian,
            second_order_correction: self.second_order_correction,
            armijo: self.armijo,
            max_backtracks: self.max_backtracks,
            max_penalty: self.max_penalty,
        }
    }
}

impl From<&SqpOptions> for Options {
    fn from(o: &SqpOptions) -> Self {
        let s = &o.settings;
        Options {
            max_iterations: Some(o.max_iterations),
            tolerance: Some(s.tolerance),
            feasibility_tolerance: s.feasibility_tolerance,
            hessian: s.hessian,
            second_order_correction: s.second_order_correction,
            armijo: s.armijo,
            max_backtracks: s.max_backtracks,
            max_penalty: s.max_penalty,
            checkpoint: o.checkpoint.clone(),
            ..Options::new(Method::Sqp)
        }
    }
}

impl From<&LbfgsOptions> for Options {
    fn from(o: &LbfgsOptions) -> Self {
        Options {
            max_iterations: Some(o.max_iterations),
            tolerance: Some(o.tolerance_grad),
            objective_change_tolerance: o.tolerance_cost,
            memory: o.memory,
            ..Options::new(Method::Lbfgs)
        }
    }
}

impl From<&LeastSquaresOptions> for Options {
    fn from(o: &LeastSquaresOptions) -> Self {
        Options {
            max_iterations: Some(o.max_iterations),
            tolerance: Some(o.tolerance),
            ..Options::new(Method::GaussNewton)
        }
    }
}

/// What [`minimize`] works on: a nonlinear program (SQP, L-BFGS) or a
/// sum of squared residuals (Gauss-Newton). `&p` of an [`NlpProblem`]
/// converts into it; a least-squares problem is `Problem::least_squares(&r)`.
#[derive(Clone, Copy)]
#[non_exhaustive]
pub enum Problem<'a> {
    Nlp(&'a dyn NlpProblem),
    LeastSquares(&'a dyn LeastSquaresProblem),
}

impl<'a> Problem<'a> {
    pub fn nlp(problem: &'a dyn NlpProblem) -> Self {
        Problem::Nlp(problem)
    }
    pub fn least_squares(problem: &'a dyn LeastSquaresProblem) -> Self {
        Problem::LeastSquares(problem)
    }
    fn form(&self) -> &'static str {
        match self {
            Problem::Nlp(_) => "a nonlinear program",
            Problem::LeastSquares(_) => "a least-squares problem",
        }
    }
}

impl<'a, P: NlpProblem + 'a> From<&'a P> for Problem<'a> {
    fn from(problem: &'a P) -> Self {
        Problem::Nlp(problem)
    }
}

/// Minimizes `problem` from `x0` by `options.method`. Setup errors (bad
/// bounds, start point, settings, a method that does not take the
/// problem's form, an unreadable checkpoint) are `Err`; everything that
/// happens while iterating is a [`crate::optimize::Status`] of the
/// [`Solution`]. A Gauss-Newton solution carries its [`Solution::fit`].
pub fn minimize<'a>(
    problem: impl Into<Problem<'a>>,
    x0: &[f64],
    options: &Options,
) -> Result<Solution, OptimizeError> {
    minimize_with(problem, x0, options, Vec::new())
}

/// [`minimize`] with argmin observers of the SQP iterations (e.g. a
/// progress bar). L-BFGS and Gauss-Newton record their iterations in
/// [`Solution::history`] and do not call them.
pub fn minimize_with<'a>(
    problem: impl Into<Problem<'a>>,
    x0: &[f64],
    options: &Options,
    observers: Vec<SqpObserver>,
) -> Result<Solution, OptimizeError> {
    let problem = problem.into();
    let mismatch = |takes: &str| OptimizeError::ProblemForm {
        method: options.method.name().into(),
        takes: takes.into(),
        given: problem.form().into(),
    };
    match (options.method, problem) {
        (Method::Sqp, Problem::Nlp(p)) => run_sqp(p, x0, options, observers),
        (Method::Lbfgs, Problem::Nlp(p)) => run_lbfgs(p, x0, options),
        (Method::GaussNewton, Problem::LeastSquares(p)) => run_gauss_newton(p, x0, options),
        (Method::Sqp | Method::Lbfgs, _) => Err(mismatch("a nonlinear program")),
        (Method::GaussNewton, _) => Err(mismatch("a least-squares problem")),
    }
}
