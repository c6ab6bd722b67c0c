//! Non-dimensional derivatives recovered from a 4-state model (paper Tables 6
//! and 12): inverting the dimensional forms of paper Table 2 on the entries of
//! `A_SEA`, `B_SEA` (Eq. 36) gives the static-elastically adjusted `CL` and
//! `CM` derivatives; on the rigid model it gives back the file's values.

use super::StateSpace;
use crate::vehicle::Vehicle;
use crate::Scalar;
use serde::Serialize;

/// `CL` and `CM` derivatives for alpha, q (per `q cbar / 2V`) and each control.
#[derive(Debug, Clone, Serialize, PartialEq)]
#[allow(non_snake_case)]
pub struct NondimDerivatives<T> {
    pub CL_alpha: T,
    pub CL_q: T,
    pub CM_alpha: T,
    pub CM_q: T,
    /// Per control, in the vehicle's control order.
    pub CL_delta: Vec<T>,
    pub CM_delta: Vec<T>,
}

impl<T: Scalar> NondimDerivatives<T> {
    /// The alpha and q derivatives in the order of
    /// [`names::recovered_rigid`](crate::vehicle::names::recovered_rigid).
    pub fn rigid(&self) -> [&T; 4] {
        [&self.CL_alpha, &self.CL_q, &self.CM_alpha, &self.CM_q]
    }

    /// One derivative by its name (`CL_alpha`, `CM_q`, ...; the controls'
    /// as `CL_delta[j]`), as [`NondimDerivatives::named`] names them.
    pub fn get(&self, name: &str) -> Option<T> {
        self.named()
            .into_iter()
            .find(|(n, _)| n == name)
            .map(|(_, x)| x)
    }

    /// Named entries, e.g. `("CL_alpha", x)`, `("CM_delta[2]", x)`.
    pub fn named(&self) -> Vec<(String, T)> {
        let mut out: Vec<(String, T)> = crate::vehicle::names::recovered_rigid()
            .iter()
            .zip(self.rigid())
            .map(|(c, x)| (c.key.to_string(), x.clone()))
            .collect();
        for (j, x) in self.CL_delta.iter().enumerate() {
            out.push((format!("CL_delta[{j}]"), x.clone()));
        }
        for (j, x) in self.CM_delta.iter().enumerate() {
            out.push((format!("CM_delta[{j}]"), x.clone()));
        }
        out
    }
}

/// Recover `CL`, `CM` derivatives from the rigid-body rows of a 4-state
/// model (rigid or SEA) built for `veh`:
/// `CL_alpha = -A[alpha,alpha] m V / (qbar S) - CD_0`,
/// `CL_q = (1 - A[alpha,q]) m V / (qbar S) / (cbar/2V)`,
/// `CM_alpha = A[q,alpha] Iyy / (qbar S cbar)`, `CM_q = A[q,q] Iyy / (qbar S cbar) / (cbar/2V)`,
/// `CL_delta = -B[alpha,delta] m V / (qbar S)`, `CM_delta = B[q,delta] Iyy / (qbar S cbar)`.
pub fn sea_derivatives<T: Scalar>(veh: &Vehicle<T>, model: &StateSpace<T>) -> NondimDerivatives<T> {
    let v = model.speed.clone();
    let qs = super::dynamic_pressure(model.density.clone(), v.clone()) * veh.reference.area.clone();
    let qsc = qs.clone() * veh.reference.chord.clone();
    let c2v = veh.reference.chord.clone() / (v.clone() * 2.0);
    let mv = veh.mass() * v;
    let iyy = veh.mass.iyy.clone();
    let (a, b) = (&model.a, &model.b);
    // the controls' columns (the gust column is last)
    let nc = veh.n_controls();
    // The entries of the alpha-state rows (a six-DOF model in body axes has
    // the state w = V alpha and the kinematic term U0 in A[w, q]:
    // docs/six-dof.md).
    let body = veh
        .six_dof
        .as_ref()
        .filter(|sd| sd.axes == crate::vehicle::Axes::Body);
    let (a13, a31, b_alpha): (T, T, Vec<T>) = match body {
        None => (
            a[(1, 3)].clone(),
            a[(3, 1)].clone(),
            (0..nc).map(|j| b[(1, j)].clone()).collect(),
        ),
        Some(sd) => {
            let v = model.speed.clone();
            let u0 = v.clone() * (sd.alpha0_deg.clone() * (std::f64::consts::PI / 180.0)).cos();
            (
                (a[(1, 3)].clone() - u0 + v.clone()) / v.clone(),
                a[(3, 1)].clone() * v.clone(),
                (0..nc).map(|j| b[(1, j)].clone() / v.clone()).collect(),
            )
        }
    };
    NondimDerivatives {
        CL_alpha: -(a[(1, 1)].clone() * mv.clone()) / qs.clone() - veh.rigid.cd_0.clone(),
        CL_q: (T::one() - a13) * mv.clone() / (qs.clone() * c2v.clone()),
        CM_alpha: a31 * iyy.clone() / qsc.clone(),
        CM_q: a[(3, 3)].clone() * iyy.clone() / (qsc.clone() * c2v),
        CL_delta: b_alpha
            .into_iter()
            .map(|x| -(x * mv.clone()) / qs.clone())
            .collect(),
        CM_delta: (0..nc)
            .map(|j| b[(3, j)].clone() * iyy.clone() / qsc.clone())
            .collect(),
    }
}
