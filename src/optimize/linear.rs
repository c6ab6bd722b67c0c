//! Linear constraints between design variables, `lower <= sum_j a_j x_j <=
//! upper` over registry parameters (the `[[optimize.linear]]` idea of
//! issue 13: `terms = { "<param>" = coef, ... }`), and a
//! [`DesignProblem`] with them appended ([`LinearlyConstrained`]).
//!
//! Terms may name parameters that are not design variables: their current
//! values are constants and move to the bounds. A constraint none of whose
//! terms is a variable is checked once (an error when the fixed design
//! violates it) and dropped.

use super::design_problem::DesignProblem;
use super::problem::{Constraint, Derivatives, EvalError, NlpProblem, Values, Variable};
use crate::analysis::AnalysisError;
use nalgebra::DMatrix;

/// `lower <= sum_j coef_j * param_j <= upper` (physical units; a missing
/// side is infinite).
#[derive(Debug, Clone, PartialEq)]
pub struct LinearConstraint {
    /// Report name (e.g. `gap geometry.flaps[1]..[2]`).
    pub name: String,
    /// `(registry parameter, coefficient)` pairs.
    pub terms: Vec<(String, f64)>,
    pub lower: f64,
    pub upper: f64,
}

impl LinearConstraint {
    /// `sum terms >= lower`.
    pub fn at_least(name: impl Into<String>, terms: Vec<(String, f64)>, lower: f64) -> Self {
        LinearConstraint {
            name: name.into(),
            terms,
            lower,
            upper: f64::INFINITY,
        }
    }
    /// `sum terms <= upper`.
    pub fn at_most(name: impl Into<String>, terms: Vec<(String, f64)>, upper: f64) -> Self {
        LinearConstraint {
            name: name.into(),
            terms,
            lower: f64::NEG_INFINITY,
            upper,
        }
    }
    /// The value `sum coef * param` at a vehicle (physical units).
    pub fn value(&self, v: &crate::vehicle::Vehicle<f64>) -> Result<f64, AnalysisError> {
        let mut s = 0.0;
        for (name, a) in &self.terms {
            s += a * self.value_of(v, name)?;
        }
        Ok(s)
    }

    fn value_of(&self, v: &crate::vehicle::Vehicle<f64>, name: &str) -> Result<f64, AnalysisError> {
        v.param(name).ok_or_else(|| AnalysisError::UnknownName {
            what: "parameter",
            name: name.to_string(),
            expected: format!("a registry parameter (linear constraint `{}`)", self.name),
        })
    }
}

/// A design problem with linear constraints appended after its output
/// constraints. In the scaled variables `z_j = x_j / s_j` row `i` is
/// `sum_j a_ij s_j z_j / r_i` with `r_i = max_j |a_ij s_j|`, so every row has
/// unit size; the bounds (less the fixed terms) are divided by `r_i` too.
#[derive(Debug, Clone)]
pub struct LinearlyConstrained {
    inner: DesignProblem,
    /// Scaled rows (`m_lin x n`).
    rows: DMatrix<f64>,
    bounds: Vec<(f64, f64)>,
    names: Vec<String>,
    /// The constraints that were kept (in row order), physical.
    kept: Vec<LinearConstraint>,
}

impl LinearlyConstrained {
    /// Resolve `constraints` against the problem's design variables.
    pub fn new(
        inner: DesignProblem,
        constraints: Vec<LinearConstraint>,
    ) -> Result<Self, AnalysisError> {
        let design = inner.design();
        let vars = design.variables();
        let n = vars.len();
        let mut rows = Vec::new();
        let (mut bounds, mut names, mut kept) = (Vec::new(), Vec::new(), Vec::new());
        for c in constraints {
            if c.lower.is_nan() || c.upper.is_nan() || c.lower > c.upper {
                return Err(AnalysisError::InvalidArgument(format!(
                    "linear constraint `{}`: expected lower <= upper, found {} and {}",
                    c.name, c.lower, c.upper
                )));
            }
            let mut row = vec![0.0; n];
            let mut fixed = 0.0;
            let mut any = false;
            for (name, a) in &c.terms {
                if !a.is_finite() {
                    return Err(AnalysisError::InvalidArgument(format!(
                        "linear constraint `{}`: coefficient of `{name}` is not finite",
                        c.name
                    )));
                }
                design.registry_index(name)?;
                match vars.iter().position(|v| &v.name == name) {
                    Some(j) => {
                        row[j] += a * vars[j].scale;
                        any = true;
                    }
                    None => fixed += a * c.value_of(design.vehicle(), name)?,
                }
            }
            if !any {
                if fixed < c.lower - 1e-12 * c.lower.abs()
                    || fixed > c.upper + 1e-12 * c.upper.abs()
                {
                    return Err(AnalysisError::InvalidArgument(format!(
                        "linear constraint `{}` involves no design variable and the design \
                         violates it: {fixed} is outside [{}, {}]",
                        c.name, c.lower, c.upper
                    )));
                }
                continue;
            }
            let r = row.iter().map(|a| a.abs()).fold(0.0, f64::max);
            rows.extend(row.iter().map(|a| a / r));
            bounds.push(((c.lower - fixed) / r, (c.upper - fixed) / r));
            names.push(c.name.clone());
            kept.push(c);
        }
        let m = names.len();
        Ok(LinearlyConstrained {
            inner,
            rows: DMatrix::from_row_slice(m, n, &rows),
            bounds,
            names,
            kept,
        })
    }

    pub fn inner(&self) -> &DesignProblem {
        &self.inner
    }

    /// The linear constraints in the problem (those with a variable term).
    pub fn linear(&self) -> &[LinearConstraint] {
        &self.kept
    }

    fn append(&self, z: &[f64], values: &mut Values) {
        let zv = nalgebra::DVector::from_column_slice(z);
        let lin = &self.rows * zv;
        values.constraints.extend(lin.iter());
    }
}

impl NlpProblem for LinearlyConstrained {
    fn variables(&self) -> Vec<Variable> {
        self.inner.variables()
    }
    fn constraints(&self) -> Vec<Constraint> {
        let mut c = self.inner.constraints();
        for (name, (l, u)) in self.names.iter().zip(&self.bounds) {
            c.push(Constraint::new(name.clone(), *l, *u));
        }
        c
    }
    fn objective_name(&self) -> String {
        self.inner.objective_name()
    }
    fn values(&self, z: &[f64]) -> Result<Values, EvalError> {
        let mut v = self.inner.values(z)?;
        self.append(z, &mut v);
        Ok(v)
    }
    fn derivatives(&self, z: &[f64]) -> Result<Derivatives, EvalError> {
        let mut d = self.inner.derivatives(z)?;
        self.append(z, &mut d.values);
        let (m0, n) = (d.jacobian.nrows(), z.len());
        let m = m0 + self.rows.nrows();
        let mut j = DMatrix::zeros(m, n);
        if m0 > 0 {
            j.view_mut((0, 0), (m0, n)).copy_from(&d.jacobian);
        }
        j.view_mut((m0, 0), self.rows.shape()).copy_from(&self.rows);
        d.jacobian = j;
        Ok(d)
    }
}
