//! The reverse-pass cotangent of a residue magnitude `|R_kij|`,
//! `R_kij = (c_k v_i)(w_i b_j)` with `w_i v_i = 1` (paper Eq. 46), on the
//! model's `A`, `B` and `C` ([`crate::linalg::projector_form_cotangent`]
//! gives the complex derivatives of `R`; here they become the real
//! cotangents of `|R|`: `d|R| = Re(conj(R) dR) / |R|`).

use crate::linalg::{projector_form_cotangent, Eigen};
use crate::model::adjoint_io::Cotangent;
use crate::model::StateSpace;
use nalgebra::DMatrix;

/// Cotangents `G_A, G_B, G_C` of `|R_kij|` on `m` (`eig` the decomposition
/// of `m.a`, `index` the eigenvalue `i`); `None` when `R = 0` (`|R|` has no
/// derivative there) or the bordered system is singular (the dual path
/// then reports the error).
pub(crate) fn residue_cotangent(
    m: &StateSpace<f64>,
    eig: &Eigen,
    k: usize,
    j: usize,
    index: usize,
) -> Option<Cotangent> {
    if k >= m.c.nrows() || j >= m.b.ncols() {
        return None;
    }
    let c: Vec<f64> = m.c.row(k).iter().copied().collect();
    let b: Vec<f64> = m.b.column(j).iter().copied().collect();
    let pf = projector_form_cotangent(&m.a, eig, index, &c, &b)?;
    let r = pf.value.norm();
    if r == 0.0 || !r.is_finite() {
        return None;
    }
    let s = pf.value.conj() / r;
    let ga = pf.h_a.map(|h| (s * h).re);
    let mut gb = DMatrix::zeros(m.b.nrows(), m.b.ncols());
    for (l, h) in pf.h_b.iter().enumerate() {
        gb[(l, j)] = (s * h).re;
    }
    let mut gc = DMatrix::zeros(m.c.nrows(), m.c.ncols());
    for (l, h) in pf.h_c.iter().enumerate() {
        gc[(k, l)] = (s * h).re;
    }
    Some(Cotangent {
        a: ga,
        b: gb,
        c: gc,
    })
}
