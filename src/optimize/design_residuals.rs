//! A [`LeastSquaresProblem`] over the evaluation path: residuals
//! `r_i = (y_i(x) - t_i) / sigma_i` of outputs `y_i` against targets `t_i`
//! with standard deviations `sigma_i`, in the physical design variables.
//! The outputs (with their ranges and speeds) are the constraints of a
//! [`DesignProblem`], which does the grouping and the exact Jacobians.

use super::design_problem::DesignProblem;
use super::least_squares::LeastSquaresProblem;
use super::problem::{EvalError, Variable};
use crate::analysis::AnalysisError;
use nalgebra::DMatrix;

#[derive(Debug, Clone)]
pub struct DesignResiduals {
    problem: DesignProblem,
    targets: Vec<f64>,
    sigmas: Vec<f64>,
}

fn eval_error(e: AnalysisError) -> EvalError {
    match e {
        AnalysisError::NoDerivative { output, reason } => EvalError::DerivativeUnavailable {
            reason: format!("output `{output}`: {reason}"),
        },
        other => EvalError::Failed {
            reason: other.to_string(),
        },
    }
}

impl DesignResiduals {
    /// `problem`'s output constraints are the fitted outputs; `targets` and
    /// `sigmas` (positive) have one entry per output.
    pub fn new(
        problem: DesignProblem,
        targets: Vec<f64>,
        sigmas: Vec<f64>,
    ) -> Result<Self, AnalysisError> {
        let m = problem.output_constraints().len();
        if targets.len() != m || sigmas.len() != m {
            return Err(AnalysisError::InvalidArgument(format!(
                "{m} residual outputs, {} targets, {} sigmas",
                targets.len(),
                sigmas.len()
            )));
        }
        if let Some(s) = sigmas.iter().find(|s| !(s.is_finite() && **s > 0.0)) {
            return Err(AnalysisError::InvalidArgument(format!(
                "sigma must be positive and finite, found {s}"
            )));
        }
        Ok(DesignResiduals {
            problem,
            targets,
            sigmas,
        })
    }

    pub fn problem(&self) -> &DesignProblem {
        &self.problem
    }

    /// The start design (physical units).
    pub fn x0(&self) -> Vec<f64> {
        self.problem.x0().to_vec()
    }
}

impl LeastSquaresProblem for DesignResiduals {
    fn variables(&self) -> Vec<Variable> {
        self.problem
            .design()
            .variables()
            .iter()
            .map(|v| Variable::new(v.name.clone(), v.lower, v.upper))
            .collect()
    }
    fn residual_names(&self) -> Vec<String> {
        self.problem
            .output_constraints()
            .iter()
            .map(|c| c.label())
            .collect()
    }
    fn residuals(&self, x: &[f64]) -> Result<Vec<f64>, EvalError> {
        let y = self
            .problem
            .constraint_outputs(x, false)
            .map_err(eval_error)?;
        Ok(y.iter()
            .zip(self.targets.iter().zip(&self.sigmas))
            .map(|((y, _), (t, s))| (y - t) / s)
            .collect())
    }
    fn jacobian(&self, x: &[f64]) -> Result<DMatrix<f64>, EvalError> {
        let y = self
            .problem
            .constraint_outputs(x, true)
            .map_err(eval_error)?;
        let n = x.len();
        let mut j = DMatrix::zeros(y.len(), n);
        for (i, ((_, g), s)) in y.iter().zip(&self.sigmas).enumerate() {
            for k in 0..n {
                j[(i, k)] = g.get(k).copied().unwrap_or(0.0) / s;
            }
        }
        Ok(j)
    }
}
