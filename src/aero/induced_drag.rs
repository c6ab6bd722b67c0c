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

/// The Trefftz-plane kernel `k_kj = [1 / (y_k - e_j+1) - 1 / (y_k - e_j)] /
/// (2 pi)`: the upwash per V at `y_k` of a unit strip circulation (per V)
/// between the edges `e_j`, `e_j+1`.
fn kernel<T: Scalar>(y: &T, e0: &T, e1: &T) -> T {
    (T::one() / (y.clone() - e1.clone()) - T::one() / (y.clone() - e0.clone())) / (2.0 * PI)
}

/// The kinematic incidence of a motion input, `a + b x` on each right
/// (`a_r`, `b_r`) and left (`a_l`, `b_l`) strip.
#[derive(Debug, Clone, Copy)]
pub struct Motion<'a, T> {
    pub a_r: &'a [T],
    pub b_r: &'a [T],
    pub a_l: &'a [T],
    pub b_l: &'a [T],
}

/// The yawing moment of induced drag, linearized about a reference (trim)
/// loading: the lateral counterpart of [`quadratic_form`].
///
/// Strip `k`'s induced drag is `D_k / qbar = -dy_k g_k w_k` (`g_k` its
/// circulation per V, `w_k = sum_j k_kj g_j` the Trefftz-plane upwash per
/// V, Katz and Plotkin Sec. 8.1, as in [`quadratic_form`]). About the
/// symmetric reference `g0` an input `g` changes it by `-dy_k (g_k w0_k +
/// g0_k w_k)`. An input that is a motion (roll rate, a mode's rate) also
/// tilts the reference lift by its own incidence: each panel's lift acts
/// normal to the local relative wind, so the strip gains the thrust
/// `sum_p G0_p iota_p` (`iota = a + b x`: `a G0_k + b M0_k` with the
/// strip's lift `G0_k` and first moment `M0_k`; the term that gives an
/// elliptic wing its `Cn_p = -CL/8` in the strip-theory limit, Etkin,
/// *Dynamics of Flight*, Sec. 5.7). Only the antisymmetric part of an
/// input yaws a symmetric reference, and only it is used, so a symmetric
/// input gives exactly zero. The yawing moment, nose right positive, is
/// `Cn = sum_k y_k D_k / (S b)` over the full span.
pub struct YawForm<T> {
    /// Right strips: mid-span stations and widths.
    y: Vec<T>,
    dy: Vec<T>,
    /// `k_kj` of a right strip `k` due to an antisymmetric unit circulation
    /// on strip `j` (right `+1`, mirror `-1`).
    k_anti: DMatrix<T>,
    /// The reference's circulation, upwash, lift and first moment (right
    /// strips).
    g0: Vec<T>,
    w0: Vec<T>,
    lift0: Vec<T>,
    moment0: Vec<T>,
    /// `S b`.
    sb: T,
}

impl<T: Scalar> YawForm<T> {
    /// The form about `reference` (a symmetric loading).
    pub fn new(lat: &Lattice<T>, reference: &Loading<T>, area: &T, span: &T) -> Self {
        let ns = lat.ns;
        let e = &lat.edges;
        let mut k_anti = DMatrix::<T>::zeros(ns, ns);
        let mut k_sym = DMatrix::<T>::zeros(ns, ns);
        for k in 0..ns {
            let y = &lat.strip_y[k];
            for j in 0..ns {
                let right = kernel(y, &e[j], &e[j + 1]);
                // the mirror strip spans -e_j+1 .. -e_j
                let mirror = kernel(y, &-e[j + 1].clone(), &-e[j].clone());
                k_anti[(k, j)] = right.clone() - mirror.clone();
                k_sym[(k, j)] = right + mirror;
            }
        }
        let g0: Vec<T> = (0..ns)
            .map(|k| reference.lift_r[k].clone() / (lat.strip_dy[k].clone() * 2.0))
            .collect();
        let w0: Vec<T> = (0..ns)
            .map(|k| (0..ns).map(|j| k_sym[(k, j)].clone() * g0[j].clone()).sum())
            .collect();
        YawForm {
            y: lat.strip_y.clone(),
            dy: lat.strip_dy.clone(),
            k_anti,
            g0,
            w0,
            lift0: reference.lift_r.clone(),
            moment0: reference.moment_r.clone(),
            sb: area.clone() * span.clone(),
        }
    }

    /// `Cn` of an input loading; `motion`: its kinematic incidence when
    /// the input is a motion.
    pub fn yaw(&self, input: &Loading<T>, motion: Option<Motion<'_, T>>) -> T {
        let ns = self.y.len();
        // the antisymmetric part of the input's circulation
        let ga: Vec<T> = (0..ns)
            .map(|k| {
                (input.lift_r[k].clone() - input.lift_l[k].clone()) / (self.dy[k].clone() * 4.0)
            })
            .collect();
        let mut cn = T::zero();
        for k in 0..ns {
            let wa: T = (0..ns)
                .map(|j| self.k_anti[(k, j)].clone() * ga[j].clone())
                .sum();
            let mut d = -(self.dy[k].clone()
                * (ga[k].clone() * self.w0[k].clone() + self.g0[k].clone() * wa));
            if let Some(m) = &motion {
                let a = (m.a_r[k].clone() - m.a_l[k].clone()) * 0.5;
                let b = (m.b_r[k].clone() - m.b_l[k].clone()) * 0.5;
                d -= a * self.lift0[k].clone() + b * self.moment0[k].clone();
            }
            // right strip and its mirror: y D_r - y D_l = 2 y D_r
            cn += self.y[k].clone() * d * 2.0;
        }
        cn / self.sb.clone()
    }
}
