//! Strip theory for the mode inputs, as the seed paper does (Sec. III.A):
//! each strip lifts in proportion to its local incidence with the section
//! lift slope `c_l_alpha(y)` of the vortex lattice's `alpha` loading, the
//! lift acting at that loading's section centre of pressure (the local
//! aerodynamic centre, near the quarter chord). The incidence of a mode is its
//! twist (`eta`) and minus the plunge velocity of its reference axis over
//! `V` (`etadot`), as in Schmidt, *Modern Flight Dynamics*, Ch. 7: the rate
//! of twist adds no incidence (quasi-steady strip theory without the
//! pitch-rate term; the vortex-lattice method keeps it).

use super::geometry::Lattice;
use super::virtual_work::Loading;
use crate::Scalar;

/// The strip-theory loading of strip incidences `iota_r`, `iota_l` (right
/// and left strips), with the lift slope and centre of pressure of the
/// lattice's `alpha` loading.
pub fn loading<T: Scalar>(
    lat: &Lattice<T>,
    alpha: &Loading<T>,
    iota_r: &[T],
    iota_l: &[T],
) -> Loading<T> {
    let mut l = Loading::zeros(lat.ns);
    for k in 0..lat.ns {
        l.lift_r[k] = alpha.lift_r[k].clone() * iota_r[k].clone();
        l.lift_l[k] = alpha.lift_l[k].clone() * iota_l[k].clone();
        l.moment_r[k] = alpha.moment_r[k].clone() * iota_r[k].clone();
        l.moment_l[k] = alpha.moment_l[k].clone() * iota_l[k].clone();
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
