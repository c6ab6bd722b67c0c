//! Induced drag in the Trefftz plane as a quadratic form in the inputs.
//!
//! Far downstream the wake of the lattice is a row of trailing vortices at
//! the strip edges, each of the strength jump of the strip circulations
//! `g_k = sum_m gamma_p` (per V). Their downwash at strip `k` is
//! `w_k / V = sum_j g_j [1 / (y_k - e_j+1) - 1 / (y_k - e_j)] / (2 pi)` and
//! the induced drag `D = -(rho / 2) sum_k Gamma_k w_k dy_k` (Katz and
//! Plotkin Sec. 8.1), so `C_Di = g^T Q g` with
//! `Q_kj = -dy_k [1 / (y_k - e_j+1) - 1 / (y_k - e_j)] / (2 pi S)`. The
//! strip circulations are linear in the inputs `x`, hence
//! `C_Di = x^T H x + g^T x + c`; an uncambered, untwisted lattice has
//! `g = 0`, `c = 0`.

use super::geometry::Lattice;
use super::virtual_work::Loading;
use crate::Scalar;
use nalgebra::DMatrix;
use std::f64::consts::PI;

/// `C_Di = x^T H x + g^T x + c`.
#[derive(Debug, Clone)]
pub struct InducedDrag<T> {
    /// Input names, the order of `x`.
    pub inputs: Vec<String>,
    pub h: DMatrix<T>,
    pub g: Vec<T>,
    pub c: T,
}

impl<T: Scalar> InducedDrag<T> {
    /// `C_Di` at `x`.
    pub fn eval(&self, x: &[T]) -> T {
        let mut d = self.c.clone();
        for (i, xi) in x.iter().enumerate() {
            d += self.g[i].clone() * xi.clone();
            for (j, xj) in x.iter().enumerate() {
                d += self.h[(i, j)].clone() * xi.clone() * xj.clone();
            }
        }
        d
    }
}

/// The quadratic form of the loadings `inputs` (one per entry of `x`).
pub fn quadratic_form<T: Scalar>(
    lat: &Lattice<T>,
    names: Vec<String>,
    inputs: &[&Loading<T>],
    area: &T,
) -> InducedDrag<T> {
    let ns = lat.ns;
    // full span, left tip to right tip: strips (mid, width) and edges
    let mut y = Vec::with_capacity(2 * ns);
    let mut dy = Vec::with_capacity(2 * ns);
    let mut edges = Vec::with_capacity(2 * ns + 1);
    for k in (0..ns).rev() {
        y.push(-lat.strip_y[k].clone());
        dy.push(lat.strip_dy[k].clone());
    }
    for k in 0..ns {
        y.push(lat.strip_y[k].clone());
        dy.push(lat.strip_dy[k].clone());
    }
    for k in (1..=ns).rev() {
        edges.push(-lat.edges[k].clone());
    }
    for k in 0..=ns {
        edges.push(lat.edges[k].clone());
    }
    let m = 2 * ns;
    let mut q = DMatrix::<T>::zeros(m, m);
    for k in 0..m {
        for j in 0..m {
            let kk = (T::one() / (y[k].clone() - edges[j + 1].clone())
                - T::one() / (y[k].clone() - edges[j].clone()))
                / (2.0 * PI);
            q[(k, j)] = -(dy[k].clone() * kk) / area.clone();
        }
    }
    let qs = (&q + q.transpose()) * T::cst(0.5);
    // strip circulations g = G / (2 dy), full span
    let ni = inputs.len();
    let mut gm = DMatrix::<T>::zeros(m, ni);
    for (u, l) in inputs.iter().enumerate() {
        for k in 0..ns {
            let w = lat.strip_dy[k].clone() * 2.0;
            gm[(ns - 1 - k, u)] = l.lift_l[k].clone() / w.clone();
            gm[(ns + k, u)] = l.lift_r[k].clone() / w;
        }
    }
    let h = gm.transpose() * qs * &gm;
    InducedDrag {
        inputs: names,
        h,
        g: vec![T::zero(); ni],
        c: T::zero(),
    }
}
