//! Station-load outputs (`[[loads]]`, [`crate::vehicle::loads`]) by the
//! mode-displacement method: `L = sum_i c_i eta_i`, one row of `C` on the
//! modal displacements of the fully elastic model (the SEA model then
//! residualizes it like any output: `L` of the quasi-static modes, with a
//! direct feedthrough of the controls and the gust). The rigid model has no
//! modal displacements and so no load outputs.
//!
//! The method's limits: the load is that of the modal deflections alone
//! (no rigid-body inertia relief or aerodynamic load increment at the
//! station, which a force-summation method adds), and it converges slowly
//! with the number of retained modes for loads near concentrated forces.

use super::StateSpace;
use crate::vehicle::Vehicle;
use crate::Scalar;
use nalgebra::DMatrix;

/// `m` (an open-loop fully elastic model of `veh`) with a row of `C` and
/// `D` per load of `veh` (unchanged without any, or without modes).
pub fn append<T: Scalar>(veh: &Vehicle<T>, mut m: StateSpace<T>) -> StateSpace<T> {
    let eta: Vec<Option<usize>> = (0..veh.n_modes())
        .map(|i| m.state_index(&format!("eta_{}", i + 1)))
        .collect();
    if veh.loads.is_empty() || eta.iter().any(Option::is_none) {
        return m;
    }
    let (ny, ns, ni) = (m.c.nrows(), m.c.ncols(), m.d.ncols());
    let nl = veh.loads.len();
    let mut c = DMatrix::<T>::zeros(ny + nl, ns);
    let mut d = DMatrix::<T>::zeros(ny + nl, ni);
    c.rows_mut(0, ny).copy_from(&m.c);
    d.rows_mut(0, ny).copy_from(&m.d);
    for (r, load) in veh.loads.iter().enumerate() {
        for (i, s) in eta.iter().enumerate() {
            if let (Some(s), Some(x)) = (s, load.per_mode.get(i)) {
                c[(ny + r, *s)] = T::cst(*x);
            }
        }
    }
    m.c = c;
    m.d = d;
    m.outputs.extend(veh.loads.iter().map(|l| l.name.clone()));
    m
}
