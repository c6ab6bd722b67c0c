//! Gradient-based optimization through one entry, [`minimize`]: a
//! constrained SQP method (an argmin [`Solver`](argmin::core::Solver) whose
//! QP subproblems clarabel solves), and argmin's own L-BFGS and
//! Gauss-Newton for unconstrained and least-squares problems, all over one
//! problem abstraction ([`NlpProblem`], [`LeastSquaresProblem`]), one
//! [`Options`] (its [`Method`] picks the solver; one tolerance vocabulary)
//! and one [`Solution`]. [`conic`] is the crate's one clarabel set-up
//! (the SQP subproblems and the trim programs).
//!
//! ```
//! use flexdyn::optimize::{minimize, Constraint, Derivatives, EvalError, Method, NlpProblem,
//!     Options, Status, Values, Variable};
//! use nalgebra::DMatrix;
//! /// min x0^2 + x1^2 s.t. x0 + x1 = 1  ->  x = (0.5, 0.5)
//! struct P;
//! impl NlpProblem for P {
//!     fn variables(&self) -> Vec<Variable> { vec![Variable::free("a"), Variable::free("b")] }
//!     fn constraints(&self) -> Vec<Constraint> { vec![Constraint::equal("sum", 1.0)] }
//!     fn values(&self, x: &[f64]) -> Result<Values, EvalError> {
//!         Ok(Values { objective: x[0] * x[0] + x[1] * x[1], constraints: vec![x[0] + x[1]] })
//!     }
//!     fn derivatives(&self, x: &[f64]) -> Result<Derivatives, EvalError> {
//!         Ok(Derivatives { values: self.values(x)?, gradient: vec![2.0 * x[0], 2.0 * x[1]],
//!             jacobian: DMatrix::from_row_slice(1, 2, &[1.0, 1.0]) })
//!     }
//! }
//! let sol = minimize(&P, &[3.0, -1.0], &Options::new(Method::Sqp).with_tolerance(1e-8))?;
//! assert_eq!(sol.status, Status::Converged);
//! assert!((sol.x[0] - 0.5).abs() < 1e-8 && (sol.constraints[0].multiplier + 1.0).abs() < 1e-6);
//! # Ok::<(), flexdyn::optimize::OptimizeError>(())
//! ```

pub mod check;
pub mod checkpoint;
pub mod conic;
pub mod design_problem;
pub mod design_residuals;
mod driver;
pub mod effort;
pub mod kkt;
pub mod least_squares;
mod minimize;
pub mod placement;
pub mod problem;
pub(crate) mod qp;
pub mod solution;
pub mod sqp;
#[cfg(any(test, feature = "testing"))]
pub mod test_problems;
pub mod unconstrained;

pub use check::{check_derivatives_fd, DerivativeCheck, FunctionCheck};
pub use checkpoint::JsonCheckpoint;
pub use design_problem::{
    DesignObjective, DesignProblem, LinearConstraint, OutputConstraint, PhysicalPoint,
};
pub use design_residuals::DesignResiduals;
pub use driver::{minimize_sqp, sqp_solution, CheckpointOptions, SqpObserver, SqpOptions};
pub use effort::EffortProblem;
pub use kkt::KktResidual;
pub use least_squares::{
    fit_statistics, least_squares, FitStatistics, LeastSquaresOptions, LeastSquaresProblem,
    LeastSquaresSolution, ResidualReport,
};
pub use minimize::{minimize, minimize_with, Method, Options, Problem};
pub use placement::{
    flap_layout_constraints, placement_problem, FlapLayoutRules, LayoutConstraint, PlacementSpec,
};
pub use problem::{
    Constraint, Derivatives, EvalError, NlpProblem, OptimizeError, Values, Variable,
};
pub use solution::{
    BestPoint, ConstraintReport, Evaluations, Fit, IterationRecord, ObjectiveReport, Solution,
    Status, VariableReport,
};
pub use sqp::{HessianMode, Sqp, SqpSettings, SqpState};
pub use unconstrained::{minimize_lbfgs, LbfgsOptions};
