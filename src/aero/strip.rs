//! Strip theory for the mode inputs, as the seed paper does (Sec. III.A,
//! after Schmidt, *Modern Flight Dynamics*, Ch. 7): each strip lifts in
//! proportion to its local incidence with the section lift slope
//! `c_l_alpha(y)` of the vortex lattice's `alpha` loading, the lift acting
//! at that loading's section centre of pressure (the local aerodynamic
//! centre, near the quarter chord).
//!
//! A mode's incidence is, on each strip, linear in the chordwise station:
//! `a + b x` (the twist for `eta`; `-(plunge - twist (x - x_axis))` per
//! `etadot / V` for the rate, the section's upward velocity). The constant
//! part lifts with the `alpha` loading's section response, the linear part
//! (a twist rate: a local pitch rate about `x = 0`) with the section
//! response of the lattice's loading of the incidence `x` (the section
//! pitch-rate response `c_l_q(y)`, the quasi-steady three-quarter-chord
//! term of thin-airfoil theory). A rigid pitch of every strip about `x_ref`
//! is then exactly the lattice's pitch-rate loading, so both methods give
//! the rigid `CL_q`, `CM_q` for a rigid pitch mode. Schmidt's strip theory
//! keeps the axis plunge velocity only (`b = 0`):
//! [`Modeling::twist_rate`](super::Modeling) selects it.

use super::geometry::Lattice;
use super::virtual_work::Loading;
use crate::Scalar;

/// The strip-theory loading of the strip incidences `a_k + b_k x` (right
/// strips `(a_r, b_r)`, left `(a_l, b_l)`), with the section responses of
/// the lattice's `alpha` loading (to `a`) and of its loading of the
/// incidence `x` (to `b`): `responses = (alpha, x)`.
pub fn loading<T: Scalar>(
    lat: &Lattice<T>,
    responses: (&Loading<T>, &Loading<T>),
    right: (&[T], &[T]),
    left: (&[T], &[T]),
) -> Loading<T> {
    let (al, xl) = responses;
    let mut l = Loading::zeros(lat.ns);
    let comb = |u: &T, v: &T, a: &T, b: &T| u.clone() * a.clone() + v.clone() * b.clone();
    for k in 0..lat.ns {
        let (ar, br) = (&right.0[k], &right.1[k]);
        let (a_l, b_l) = (&left.0[k], &left.1[k]);
        l.lift_r[k] = comb(&al.lift_r[k], &xl.lift_r[k], ar, br);
        l.lift_l[k] = comb(&al.lift_l[k], &xl.lift_l[k], a_l, b_l);
        l.moment_r[k] = comb(&al.moment_r[k], &xl.moment_r[k], ar, br);
        l.moment_l[k] = comb(&al.moment_l[k], &xl.moment_l[k], a_l, b_l);
    }
    l
}

/// Section lift slope `c_l_alpha` of each right strip (per rad), from the
/// `alpha` loading: strip lift / (qbar dy c).
pub fn lift_slope<T: Scalar>(lat: &Lattice<T>, alpha: &Loading<T>) -> Vec<T> {
    (0..lat.ns)
        .map(|k| alpha.lift_r[k].clone() / (lat.strip_dy[k].clone() * lat.strip_chord[k].clone()))
        .collect()
}
