//! The problem abstraction every optimizer in [`crate::optimize`] works on.
//!
//! A nonlinear program (NLP) in the form
//!
//! ```text
//! minimize f(x)   over x in R^n
//! subject to      x_lower <= x <= x_upper          (variable bounds)
//!                 c_lower <= c(x) <= c_upper       (m general constraints)
//! ```
//!
//! A constraint with `lower == upper` is an equality; either side may be
//! infinite. The problem supplies values, first derivatives (gradient of `f`,
//! Jacobian rows of `c`) and, optionally, the Hessian of the Lagrangian
//! `L = sigma f + sum_i lambda_i c_i` (exact second derivatives, e.g. from
//! hyper-dual numbers). Multiplier sign convention (as in IPOPT): with
//! `L = f + lambda^T c`, `lambda_i <= 0` at an active lower bound and
//! `lambda_i >= 0` at an active upper bound, so `-lambda_i` is the rate at
//! which the optimal objective changes per unit increase of the active bound.
//!
//! An evaluation may fail with a typed [`EvalError`] (e.g. no derivative at a
//! repeated eigenvalue); the solvers turn that into a reported status.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// One design variable: a name (for reports) and its bounds (may be infinite).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Variable {
    pub name: String,
    #[serde(with = "extended_f64")]
    pub lower: f64,
    #[serde(with = "extended_f64")]
    pub upper: f64,
}

impl Variable {
    pub fn new(name: impl Into<String>, lower: f64, upper: f64) -> Self {
        Variable {
            name: name.into(),
            lower,
            upper,
        }
    }
    /// An unbounded variable.
    pub fn free(name: impl Into<String>) -> Self {
        Self::new(name, f64::NEG_INFINITY, f64::INFINITY)
    }
}

/// One general constraint `lower <= c_i(x) <= upper` (equality when
/// `lower == upper`; a missing side is infinite).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Constraint {
    pub name: String,
    #[serde(with = "extended_f64")]
    pub lower: f64,
    #[serde(with = "extended_f64")]
    pub upper: f64,
}

impl Constraint {
    pub fn new(name: impl Into<String>, lower: f64, upper: f64) -> Self {
        Constraint {
            name: name.into(),
            lower,
            upper,
        }
    }
    /// `c(x) = value`.
    pub fn equal(name: impl Into<String>, value: f64) -> Self {
        Self::new(name, value, value)
    }
    /// `c(x) >= lower`.
    pub fn at_least(name: impl Into<String>, lower: f64) -> Self {
        Self::new(name, lower, f64::INFINITY)
    }
    /// `c(x) <= upper`.
    pub fn at_most(name: impl Into<String>, upper: f64) -> Self {
        Self::new(name, f64::NEG_INFINITY, upper)
    }
    pub fn is_equality(&self) -> bool {
        self.lower == self.upper
    }
}

/// Objective and constraint values at one point.
#[derive(Debug, Clone, PartialEq)]
pub struct Values {
    pub objective: f64,
    /// `c(x)`, one entry per [`Constraint`], in the problem's order.
    pub constraints: Vec<f64>,
}

/// Values plus first derivatives at one point.
#[derive(Debug, Clone, PartialEq)]
pub struct Derivatives {
    pub values: Values,
    /// `df/dx`, length `n`.
    pub gradient: Vec<f64>,
    /// `dc/dx`, `m x n` (row `i` is the gradient of constraint `i`).
    pub jacobian: DMatrix<f64>,
}

/// Why a problem could not be evaluated at a point.
#[derive(Debug, Clone, PartialEq, Error, Serialize, Deserialize)]
pub enum EvalError {
    /// The derivative does not exist here (e.g. a repeated eigenvalue).
    #[error("derivative unavailable: {reason}")]
    DerivativeUnavailable { reason: String },
    /// The model cannot be evaluated here at all (e.g. outside its domain).
    #[error("evaluation failed: {reason}")]
    Failed { reason: String },
    /// The problem returned a NaN or infinite number (found by the solver).
    #[error("non-finite {what} at the evaluation point")]
    NonFinite { what: String },
    /// The problem returned arrays of the wrong size (found by the solver).
    #[error("{what}: expected length {expected}, got {got}")]
    Shape {
        what: String,
        expected: usize,
        got: usize,
    },
}

/// A smooth nonlinear program. Implement [`values`](NlpProblem::values) and
/// [`derivatives`](NlpProblem::derivatives); override
/// [`lagrangian_hessian`](NlpProblem::lagrangian_hessian) when exact second
/// derivatives are available.
///
/// Implementations must be pure (same `x`, same result): the solvers rely on
/// it for line searches and checkpoint/resume.
pub trait NlpProblem {
    /// The design variables with their bounds (length `n`).
    fn variables(&self) -> Vec<Variable>;
    /// The general constraints (length `m`, may be empty).
    fn constraints(&self) -> Vec<Constraint> {
        Vec::new()
    }
    /// A name for the objective in reports.
    fn objective_name(&self) -> String {
        "objective".to_string()
    }
    /// Objective and constraint values (no derivatives).
    fn values(&self, x: &[f64]) -> Result<Values, EvalError>;
    /// Values with the objective gradient and the constraint Jacobian.
    fn derivatives(&self, x: &[f64]) -> Result<Derivatives, EvalError>;
    /// The `n x n` Hessian of `sigma f(x) + sum_i lambda_i c_i(x)`, or
    /// `Ok(None)` when the problem has no second derivatives (the default).
    fn lagrangian_hessian(
        &self,
        _x: &[f64],
        _sigma: f64,
        _lambda: &[f64],
    ) -> Result<Option<DMatrix<f64>>, EvalError> {
        Ok(None)
    }
}

/// A borrowed problem is a problem (so callers keep ownership).
impl<P: NlpProblem + ?Sized> NlpProblem for &P {
    fn variables(&self) -> Vec<Variable> {
        (**self).variables()
    }
    fn constraints(&self) -> Vec<Constraint> {
        (**self).constraints()
    }
    fn objective_name(&self) -> String {
        (**self).objective_name()
    }
    fn values(&self, x: &[f64]) -> Result<Values, EvalError> {
        (**self).values(x)
    }
    fn derivatives(&self, x: &[f64]) -> Result<Derivatives, EvalError> {
        (**self).derivatives(x)
    }
    fn lagrangian_hessian(
        &self,
        x: &[f64],
        sigma: f64,
        lambda: &[f64],
    ) -> Result<Option<DMatrix<f64>>, EvalError> {
        (**self).lagrangian_hessian(x, sigma, lambda)
    }
}

/// Checks sizes and finiteness of one evaluation, so that no NaN ever
/// enters a solver.
pub(crate) fn check_values(v: &Values, m: usize) -> Result<(), EvalError> {
    if v.constraints.len() != m {
        return Err(EvalError::Shape {
            what: "constraint values".into(),
            expected: m,
            got: v.constraints.len(),
        });
    }
    if !v.objective.is_finite() {
        return Err(EvalError::NonFinite {
            what: "objective".into(),
        });
    }
    if let Some(i) = v.constraints.iter().position(|c| !c.is_finite()) {
        return Err(EvalError::NonFinite {
            what: format!("constraint {i}"),
        });
    }
    Ok(())
}

pub(crate) fn check_derivatives(d: &Derivatives, n: usize, m: usize) -> Result<(), EvalError> {
    check_values(&d.values, m)?;
    if d.gradient.len() != n {
        return Err(EvalError::Shape {
            what: "objective gradient".into(),
            expected: n,
            got: d.gradient.len(),
        });
    }
    if d.jacobian.nrows() != m || (m > 0 && d.jacobian.ncols() != n) {
        return Err(EvalError::Shape {
            what: "constraint Jacobian (rows x columns)".into(),
            expected: m * n,
            got: d.jacobian.nrows() * d.jacobian.ncols(),
        });
    }
    if d.gradient.iter().any(|g| !g.is_finite()) {
        return Err(EvalError::NonFinite {
            what: "objective gradient".into(),
        });
    }
    if d.jacobian.iter().any(|g| !g.is_finite()) {
        return Err(EvalError::NonFinite {
            what: "constraint Jacobian".into(),
        });
    }
    Ok(())
}

pub(crate) fn check_hessian(h: &DMatrix<f64>, n: usize) -> Result<(), EvalError> {
    if h.nrows() != n || h.ncols() != n {
        return Err(EvalError::Shape {
            what: "Lagrangian Hessian (rows x columns)".into(),
            expected: n * n,
            got: h.nrows() * h.ncols(),
        });
    }
    if h.iter().any(|v| !v.is_finite()) {
        return Err(EvalError::NonFinite {
            what: "Lagrangian Hessian".into(),
        });
    }
    Ok(())
}

/// Setup errors of an optimization (bad problem definition or start point):
/// reported before any iteration, never a panic.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum OptimizeError {
    #[error("start point has {got} entries, the problem has {expected} variables")]
    StartLength { expected: usize, got: usize },
    #[error("start point entry {index} ({name}) is not finite")]
    StartNotFinite { index: usize, name: String },
    #[error("variable {name}: lower bound {lower} is above upper bound {upper} (or NaN)")]
    VariableBounds {
        name: String,
        lower: f64,
        upper: f64,
    },
    #[error("constraint {name}: lower bound {lower} is above upper bound {upper} (or NaN)")]
    ConstraintBounds {
        name: String,
        lower: f64,
        upper: f64,
    },
    #[error("the problem cannot be evaluated at the start point: {0}")]
    StartEvaluation(EvalError),
    #[error("{method} does not handle {what}; use the SQP method")]
    Unsupported { method: String, what: String },
    /// The method does not take the problem's form (Gauss-Newton takes a
    /// least-squares problem, SQP and L-BFGS a nonlinear program).
    #[error("method {method} takes {takes}, not {given}")]
    ProblemForm {
        method: String,
        takes: String,
        given: String,
    },
    #[error("invalid setting {name}: {message}")]
    Setting { name: String, message: String },
    #[error("checkpoint {path}: {message}")]
    Checkpoint { path: String, message: String },
    #[error("least-squares problem: {0}")]
    LeastSquares(String),
    #[error("optimizer: {0}")]
    Solver(String),
}

/// Validates bounds and the start point; returns `x0` projected into the
/// variable bounds (SQP iterates always satisfy the bounds).
pub(crate) fn validate_start(
    vars: &[Variable],
    cons: &[Constraint],
    x0: &[f64],
) -> Result<Vec<f64>, OptimizeError> {
    if x0.len() != vars.len() {
        return Err(OptimizeError::StartLength {
            expected: vars.len(),
            got: x0.len(),
        });
    }
    for v in vars {
        if v.lower.is_nan()
            || v.upper.is_nan()
            || v.lower > v.upper
            || v.lower == f64::INFINITY
            || v.upper == f64::NEG_INFINITY
        {
            return Err(OptimizeError::VariableBounds {
                name: v.name.clone(),
                lower: v.lower,
                upper: v.upper,
            });
        }
    }
    for c in cons {
        if c.lower.is_nan()
            || c.upper.is_nan()
            || c.lower > c.upper
            || c.lower == f64::INFINITY
            || c.upper == f64::NEG_INFINITY
        {
            return Err(OptimizeError::ConstraintBounds {
                name: c.name.clone(),
                lower: c.lower,
                upper: c.upper,
            });
        }
    }
    x0.iter()
        .zip(vars)
        .enumerate()
        .map(|(i, (&x, v))| {
            if x.is_finite() {
                Ok(x.clamp(v.lower, v.upper))
            } else {
                Err(OptimizeError::StartNotFinite {
                    index: i,
                    name: v.name.clone(),
                })
            }
        })
        .collect()
}

/// Serde for bounds that may be infinite: JSON has no infinity, so `+-inf`
/// is written as the string `"inf"` / `"-inf"` (checkpoints must round-trip).
pub(crate) mod extended_f64 {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        if v.is_finite() {
            v.serialize(s)
        } else if *v > 0.0 {
            "inf".serialize(s)
        } else if *v < 0.0 {
            "-inf".serialize(s)
        } else {
            "nan".serialize(s)
        }
    }

    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Repr {
        Num(f64),
        Text(String),
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        match Repr::deserialize(d)? {
            Repr::Num(v) => Ok(v),
            Repr::Text(t) => match t.as_str() {
                "inf" => Ok(f64::INFINITY),
                "-inf" => Ok(f64::NEG_INFINITY),
                "nan" => Ok(f64::NAN),
                other => Err(serde::de::Error::custom(format!(
                    "expected a number, \"inf\" or \"-inf\", got \"{other}\""
                ))),
            },
        }
    }
}
