//! Exact second derivatives of a [`DesignProblem`]'s Lagrangian (the
//! SQP's `hessian = exact`), from the evaluation path's hyper-dual Hessians.

use super::{eval_error, DesignObjective, DesignProblem};
use crate::evaluate::{evaluate, Output};
use crate::optimize::problem::EvalError;
use nalgebra::DMatrix;

impl DesignProblem {
    /// Whether every output has second derivatives (`hessian = exact`).
    pub fn has_hessian(&self) -> bool {
        self.groups
            .iter()
            .all(|g| g.request.outputs.iter().all(Output::has_hessian))
    }

    /// `sigma f + sum_i lambda_i c_i` differentiated twice in the scaled
    /// variables: `d2/dz_j dz_k = s_j s_k d2/dx_j dx_k`. Linear constraints
    /// contribute nothing.
    pub(super) fn scaled_hessian(
        &self,
        z: &[f64],
        sigma: f64,
        lambda: &[f64],
    ) -> Result<Option<DMatrix<f64>>, EvalError> {
        if !self.has_hessian() {
            return Ok(None);
        }
        let x = self.to_physical(z);
        let scales: Vec<f64> = self.design.variables().iter().map(|v| v.scale).collect();
        let n = x.len();
        let mut d = self.design.clone();
        d.set_values(&x).map_err(eval_error)?;
        // physical Hessian of the Lagrangian
        let mut h = DMatrix::<f64>::zeros(n, n);
        if matches!(self.objective, DesignObjective::DesignChange) {
            for j in 0..n {
                h[(j, j)] += sigma * 2.0 / self.x0[j].powi(2);
            }
        }
        for g in &self.groups {
            let req = g.request.clone().hessian();
            let e = match g.at {
                None => evaluate(&d, &req),
                Some(speed) => {
                    let mut da = d.clone();
                    da.set("flight.speed", speed).map_err(eval_error)?;
                    evaluate(&da, &req)
                }
            }
            .map_err(eval_error)?;
            for (k, t) in g.targets.iter().enumerate() {
                let r = e.result(k).map_err(eval_error)?;
                let Some(hk) = &r.hessian else {
                    return Err(EvalError::DerivativeUnavailable {
                        reason: format!("output `{}` has no second derivatives here", e.outputs[k]),
                    });
                };
                let w = match t {
                    None => sigma * self.sign() / self.objective_scale,
                    Some(i) => lambda.get(*i).copied().unwrap_or(0.0) / self.constraints[*i].norm(),
                };
                h += hk * w;
            }
        }
        for j in 0..n {
            for k in 0..n {
                h[(j, k)] *= scales[j] * scales[k];
            }
        }
        Ok(Some(h))
    }
}
