//! The vertical gust input [`GUST_INPUT`] (`w_gust`), the last input of
//! every model: a gust velocity in the file's speed unit, positive for an
//! upward gust. An upward gust `w_g` meets the wing as a change `w_g / V`
//! of the angle of attack seen by the air (it acts as a positive `w`), but
//! not of the attitude or the flight path, so:
//!
//! - by default its column is the aerodynamic part of the angle-of-attack
//!   column of the open-loop `A`, divided by `V` (in body axes of a
//!   six-DOF model: the `w` column), with the kinematic rows (`theta`,
//!   `eta`, and `h` in a six-DOF model) zero: the aerodynamic terms of
//!   that column include the rotation of the trim lift and drag with the
//!   relative wind (`X_alpha = qbar S (C_L0 - CD_alpha) / m`);
//! - a file's `[gust]` table (`CL`, `CD`, `CM` per rad of gust angle
//!   `w_gust / V`, the modes' `CQ_gust`, a six-DOF file's `lateral`)
//!   *replaces* that column: it is built as a control's column (paper
//!   Eqs. 11-17) divided by `V`. The two agree when `CL = CL_alpha + CD_0`,
//!   `CD = CD_alpha - C_L0` (`C_L0 = W / (qbar S)`), `CM = CM_alpha`,
//!   `CQ_gust = CQ_alpha`, which is how Schmidt's Geri set writes its gust
//!   coefficients (docs/six-dof.md).

use super::assemble::Dim;
use super::StateLayout;
use crate::vehicle::Vehicle;
use crate::Scalar;
use nalgebra::DMatrix;

pub use crate::vehicle::GUST_INPUT;

/// Fill the gust column, the last column of the longitudinal `b` (rigid:
/// 4 rows; elastic: [`StateLayout`]), from the open-loop `a` of the same
/// model (default) or from the vehicle's `[gust]` table.
pub(super) fn fill_column<T: Scalar>(
    veh: &Vehicle<T>,
    d: &Dim<T>,
    a: &DMatrix<T>,
    b: &mut DMatrix<T>,
) {
    let j = b.ncols() - 1;
    let n = (a.nrows() - StateLayout::RIGID) / 2;
    let layout = StateLayout::new(n);
    let v = d.v.clone();
    match &veh.gust {
        None => {
            for r in 0..a.nrows() {
                b[(r, j)] = a[(r, StateLayout::ALPHA)].clone() / v.clone();
            }
            // the kinematic rows do not see the gust
            b[(StateLayout::THETA, j)] = T::zero();
            for i in 0..n {
                b[(layout.eta(i), j)] = T::zero();
            }
        }
        Some(g) => {
            // a control's column (rigid_b, elastic_b) per rad of gust angle
            let mv = d.m.clone() * v.clone();
            b[(StateLayout::U, j)] = -(d.qs.clone() * g.cd.clone()) / (mv.clone());
            b[(StateLayout::ALPHA, j)] = -(d.qs.clone() * g.cl.clone()) / (mv * v.clone());
            b[(StateLayout::Q, j)] = d.qsc.clone() * g.cm.clone() / (d.iyy.clone() * v.clone());
            for (i, mode) in veh.modes.iter().enumerate().take(n) {
                let xi = d.qsc.clone() / mode.generalized_mass.clone();
                b[(layout.etadot(i), j)] = xi * mode.cq_gust.clone() / v.clone();
            }
        }
    }
}

/// The input names of a model of `veh`: its controls, then [`GUST_INPUT`].
pub fn input_names<T>(veh: &Vehicle<T>) -> Vec<String> {
    veh.controls
        .iter()
        .map(|c| c.name.clone())
        .chain(std::iter::once(GUST_INPUT.to_string()))
        .collect()
}

/// The unit of a model input: the file's speed unit for the gust, `rad`
/// for a control deflection.
pub fn input_unit(name: &str, speed: &str) -> String {
    if name == GUST_INPUT {
        speed.to_string()
    } else {
        "rad".to_string()
    }
}
