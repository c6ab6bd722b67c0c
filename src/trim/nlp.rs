//! The trim problem as a general nonlinear program for the SQP
//! ([`crate::optimize::minimize_sqp`]), evaluated by a path independent of
//! [`super::linear`]: at every point the static modal equilibrium is solved
//! for `eta` (an LU in the scalar type), the coefficients summed from the
//! vehicle's derivatives, and the induced drag taken from the quadratic form
//! ([`crate::aero::InducedDrag::eval`] semantics). Generic over [`Scalar`],
//! so the gradients are exact (forward dual numbers, one direction per
//! variable).

use super::linear::DragModel;
use crate::model::ModelKind;
use crate::optimize::{Constraint, Derivatives, EvalError, NlpProblem, Values, Variable};
use crate::vehicle::Vehicle;
use crate::Scalar;
use nalgebra::{DMatrix, DVector};
use num_dual::Dual64;

/// The SQP form of one trim point.
pub struct TrimNlp<'a> {
    /// The vehicle at the trim speed.
    pub veh: &'a Vehicle<f64>,
    pub kind: ModelKind,
    pub drag: Option<&'a DragModel>,
    /// Regularization weight on `|z|^2` (as the QP: [`super::regularization_for`]).
    pub reg: f64,
}

impl TrimNlp<'_> {
    /// `(CL - CL_target, CM, CD + reg |z|^2, eta)` at `z = [alpha, delta..]`.
    pub fn functions<T: Scalar>(&self, z: &[T]) -> Result<(T, T, T, Vec<T>), EvalError> {
        let v = self.veh;
        let nc = v.n_controls();
        if z.len() != 1 + nc {
            return Err(EvalError::Shape {
                what: "trim variables".into(),
                expected: 1 + nc,
                got: z.len(),
            });
        }
        let qbar = crate::model::dynamic_pressure(v.density(), v.flight.speed);
        let qs = qbar * v.reference.area;
        let qsc = qs * v.reference.chord;
        let alpha = z[0].clone();
        let delta = &z[1..];
        let nm = if self.kind == ModelKind::Rigid {
            0
        } else {
            v.n_modes()
        };
        // Eq. 17 at rest: M_i omega_i^2 eta_i = qbar S cbar (CQ_0 + CQ_alpha alpha
        // + CQ_delta delta + CQ_eta eta)
        let eta: Vec<T> = if nm == 0 {
            Vec::new()
        } else {
            let mut k = DMatrix::<T>::zeros(nm, nm);
            let mut rhs = DVector::<T>::zeros(nm);
            for (i, m) in v.modes.iter().enumerate() {
                let w = 2.0 * std::f64::consts::PI * m.frequency_hz;
                for j in 0..nm {
                    k[(i, j)] = T::cst(-qsc * m.cq_eta[j]);
                }
                k[(i, i)] += T::cst(m.generalized_mass * w * w);
                let mut f = T::cst(m.cq_0) + alpha.clone() * m.cq_alpha;
                for (j, d) in delta.iter().enumerate() {
                    f += d.clone() * m.cq_delta.get(j).copied().unwrap_or(0.0);
                }
                rhs[i] = f * qsc;
            }
            let sol = k.lu().solve(&rhs).ok_or_else(|| EvalError::Failed {
                reason: "singular static-elastic stiffness (divergence)".into(),
            })?;
            sol.iter().cloned().collect()
        };
        let r = &v.rigid;
        let mut cl = T::cst(r.cl_0) + alpha.clone() * r.cl_alpha;
        let mut cm = T::cst(r.cm_0) + alpha.clone() * r.cm_alpha;
        // with the induced-drag form the tables' CD_alpha is not added
        // (trim::linear)
        let cd_alpha = if self.drag.is_some() { 0.0 } else { r.cd_alpha };
        let mut cd = T::cst(r.cd_0) + alpha.clone() * cd_alpha;
        let flap = |j: usize| self.drag.is_some_and(|d| d.flap_controls.contains(&j));
        for (j, (c, d)) in v.controls.iter().zip(delta).enumerate() {
            cl += d.clone() * c.cl;
            cm += d.clone() * c.cm;
            if !flap(j) {
                cd += d.clone() * c.cd;
            }
        }
        for (m, e) in v.modes.iter().zip(&eta) {
            cl += e.clone() * m.cl_eta;
            cm += e.clone() * m.cm_eta;
        }
        if let Some(dm) = self.drag {
            // x = [alpha, flaps, eta] in the form's order
            let mut x = vec![alpha.clone()];
            x.extend(dm.flap_controls.iter().map(|&j| delta[j].clone()));
            for i in 0..dm.n_modes {
                x.push(eta.get(i).cloned().unwrap_or_else(T::zero));
            }
            for (i, xi) in x.iter().enumerate() {
                for (j, xj) in x.iter().enumerate() {
                    cd += xi.clone() * xj.clone() * dm.h[(i, j)];
                }
            }
        }
        let mut obj = cd;
        for zi in z {
            obj += zi.clone() * zi.clone() * self.reg;
        }
        let qs_w = v.weight() / qs;
        Ok((cl - qs_w, cm, obj, eta))
    }
}

impl NlpProblem for TrimNlp<'_> {
    fn variables(&self) -> Vec<Variable> {
        let mut out = vec![Variable::free("alpha")];
        for c in &self.veh.controls {
            out.push(Variable::new(
                c.name.clone(),
                c.min_deg.to_radians(),
                c.max_deg.to_radians(),
            ));
        }
        out
    }
    fn constraints(&self) -> Vec<Constraint> {
        vec![
            Constraint::equal("lift = weight (CL - W/(qbar S))", 0.0),
            Constraint::equal("CM", 0.0),
        ]
    }
    fn objective_name(&self) -> String {
        "CD".into()
    }
    fn values(&self, x: &[f64]) -> Result<Values, EvalError> {
        let (l, m, d, _) = self.functions(x)?;
        Ok(Values {
            objective: d,
            constraints: vec![l, m],
        })
    }
    fn derivatives(&self, x: &[f64]) -> Result<Derivatives, EvalError> {
        let n = x.len();
        let (l, m, d, _) = self.functions(x)?;
        let mut gradient = vec![0.0; n];
        let mut jacobian = DMatrix::zeros(2, n);
        for k in 0..n {
            let zd: Vec<Dual64> = x
                .iter()
                .enumerate()
                .map(|(j, &v)| {
                    if j == k {
                        Dual64::from_re(v).derivative()
                    } else {
                        Dual64::from_re(v)
                    }
                })
                .collect();
            let (ld, md, dd, _) = self.functions(&zd)?;
            gradient[k] = dd.eps;
            jacobian[(0, k)] = ld.eps;
            jacobian[(1, k)] = md.eps;
        }
        Ok(Derivatives {
            values: Values {
                objective: d,
                constraints: vec![l, m],
            },
            gradient,
            jacobian,
        })
    }
}
