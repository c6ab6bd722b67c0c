//! Vortex lattice over both half-wings (planar horseshoe vortices, Katz and
//! Plotkin, *Low-Speed Aerodynamics*, Sec. 12.3), split by symmetry.
//!
//! With unit circulations per freestream speed `gamma = Gamma / V`, the
//! flow tangency at the control points reads `K gamma = iota` (`iota`: the
//! local incidence, `K = -` normalwash per unit `gamma`). The left half-wing
//! is the mirror image of the right one, so `K` splits into a symmetric
//! system `K_s = K_RR + K_RL` (for `gamma_L = gamma_R`) and an antisymmetric
//! one `K_a = K_RR - K_RL`, each of the size of a half-wing: two LU
//! factorizations (faer, partial pivoting) of half the size instead of one
//! of twice the size.
//!
//! Every output of the aero layer is a linear functional of `gamma`, so the
//! layer solves the adjoint systems `K^T Lambda = F` once for the functionals
//! `F` (strip lift and strip moment) and evaluates every input as
//! `Lambda^T iota`. The factorizations are f64 (of the f64 lattice); when
//! the lattice carries derivatives (the planform is seeded) `Lambda` is
//! lifted by Newton steps `Lambda += K0^-T (F - K(T)^T Lambda)` with f64
//! factors and `T` right-hand sides (one step per derivative order: exact
//! derivatives without a dual LU).

use super::geometry::Lattice;
use super::AeroError;
use crate::Scalar;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::lu::partial_pivoting::{factor, inverse, solve};
use faer::perm::PermRef;
use faer::{Mat, Par};
use nalgebra::DMatrix;
use std::f64::consts::PI;

/// Normalwash (up positive) at `p` induced by a planar horseshoe vortex of
/// unit circulation: bound segment `a -> b`, trailing legs from `a` and `b`
/// to `x = +inf` (the Biot-Savart law for straight segments, Katz and
/// Plotkin Eq. 10.115, and its semi-infinite limits).
pub fn horseshoe<T: Scalar>(p: &[T; 2], a: &[T; 2], b: &[T; 2]) -> T {
    let r1 = [p[0].clone() - a[0].clone(), p[1].clone() - a[1].clone()];
    let r2 = [p[0].clone() - b[0].clone(), p[1].clone() - b[1].clone()];
    let n1 = (r1[0].clone() * r1[0].clone() + r1[1].clone() * r1[1].clone()).sqrt();
    let n2 = (r2[0].clone() * r2[0].clone() + r2[1].clone() * r2[1].clone()).sqrt();
    let cross = r1[0].clone() * r2[1].clone() - r1[1].clone() * r2[0].clone();
    let inv4pi = 0.25 / PI;
    // bound segment; on its line (outside it) the induced velocity is zero
    let mut w = if cross.re().abs() > 1e-12 * n1.re() * n2.re() {
        let r0 = [b[0].clone() - a[0].clone(), b[1].clone() - a[1].clone()];
        let dot = r0[0].clone() * (r1[0].clone() / n1.clone() - r2[0].clone() / n2.clone())
            + r0[1].clone() * (r1[1].clone() / n1.clone() - r2[1].clone() / n2.clone());
        dot / cross * inv4pi
    } else {
        T::zero()
    };
    // trailing legs: from +inf into a, and from b out to +inf. A control
    // point never lies on a leg (legs at strip edges, points mid-strip).
    w -= (T::one() + r1[0].clone() / n1) / r1[1].clone() * inv4pi;
    w += (T::one() + r2[0].clone() / n2) / r2[1].clone() * inv4pi;
    w
}

/// The symmetric and antisymmetric influence matrices `K_s`, `K_a` of a
/// lattice whose x coordinates are divided by `beta` (Prandtl-Glauert:
/// the incompressible problem on the stretched planform; `beta = 1` for
/// incompressible flow). `anti = false` skips `K_a`.
pub fn influence<T: Scalar>(
    lat: &Lattice<T>,
    beta: &T,
    anti: bool,
) -> (DMatrix<T>, Option<DMatrix<T>>) {
    let n = lat.n();
    let st = |p: &[T; 2]| [p[0].clone() / beta.clone(), p[1].clone()];
    let cp: Vec<[T; 2]> = lat.control.iter().map(st).collect();
    let a: Vec<[T; 2]> = lat.bound_a.iter().map(st).collect();
    let b: Vec<[T; 2]> = lat.bound_b.iter().map(st).collect();
    // the mirror image of panel j (bound vortex still traversed left to right)
    let mirror = |q: &[T; 2]| [q[0].clone(), -q[1].clone()];
    let am: Vec<[T; 2]> = b.iter().map(mirror).collect();
    let bm: Vec<[T; 2]> = a.iter().map(mirror).collect();
    let mut ks = DMatrix::<T>::zeros(n, n);
    let mut ka = anti.then(|| DMatrix::<T>::zeros(n, n));
    for j in 0..n {
        for i in 0..n {
            let rr = -horseshoe(&cp[i], &a[j], &b[j]);
            let rl = -horseshoe(&cp[i], &am[j], &bm[j]);
            if let Some(ka) = ka.as_mut() {
                ka[(i, j)] = rr.clone() - rl.clone();
            }
            ks[(i, j)] = rr + rl;
        }
    }
    (ks, ka)
}

/// An f64 LU factorization with partial pivoting (faer, sequential: this
/// crate configures its own parallelism).
pub struct Lu {
    lu: Mat<f64>,
    fwd: Vec<usize>,
    bwd: Vec<usize>,
}

impl Lu {
    /// Factor `a`; a (numerically) singular matrix is an error.
    pub fn new(a: &DMatrix<f64>, which: &'static str) -> Result<Self, AeroError> {
        let n = a.nrows();
        let mut lu = Mat::<f64>::from_fn(n, n, |i, j| a[(i, j)]);
        let mut fwd = vec![0usize; n];
        let mut bwd = vec![0usize; n];
        let par = Par::Seq;
        let mut buf = MemBuffer::new(factor::lu_in_place_scratch::<usize, f64>(
            n,
            n,
            par,
            Default::default(),
        ));
        factor::lu_in_place(
            lu.as_mut(),
            &mut fwd,
            &mut bwd,
            par,
            MemStack::new(&mut buf),
            Default::default(),
        );
        // conditioning guard on the pivots (a lattice with coincident or
        // degenerate panels has a vanishing one)
        let (mut lo, mut hi) = (f64::INFINITY, 0.0_f64);
        for k in 0..n {
            let d = lu[(k, k)].abs();
            lo = lo.min(d);
            hi = hi.max(d);
        }
        if !(lo.is_finite() && hi.is_finite() && lo > 1e-13 * hi) {
            return Err(AeroError::Singular {
                which,
                ratio: if hi > 0.0 { lo / hi } else { 0.0 },
            });
        }
        Ok(Lu { lu, fwd, bwd })
    }

    fn perm(&self) -> PermRef<'_, usize> {
        PermRef::new_checked(&self.fwd, &self.bwd, self.fwd.len())
    }

    /// Solve `A^T X = rhs` in place (columns of `rhs`).
    pub fn solve_transpose(&self, rhs: &mut Mat<f64>) {
        let n = self.lu.nrows();
        let mut buf = MemBuffer::new(solve::solve_transpose_in_place_scratch::<usize, f64>(
            n,
            rhs.ncols(),
            Par::Seq,
        ));
        solve::solve_transpose_in_place(
            self.lu.as_ref(),
            self.lu.as_ref(),
            self.perm(),
            rhs.as_mut(),
            Par::Seq,
            MemStack::new(&mut buf),
        );
    }

    /// Solve `A X = rhs` in place.
    pub fn solve(&self, rhs: &mut Mat<f64>) {
        let n = self.lu.nrows();
        let mut buf = MemBuffer::new(solve::solve_in_place_scratch::<usize, f64>(
            n,
            rhs.ncols(),
            Par::Seq,
        ));
        solve::solve_in_place(
            self.lu.as_ref(),
            self.lu.as_ref(),
            self.perm(),
            rhs.as_mut(),
            Par::Seq,
            MemStack::new(&mut buf),
        );
    }

    /// `A^-1`.
    pub fn inverse(&self) -> Mat<f64> {
        let n = self.lu.nrows();
        let mut out = Mat::<f64>::zeros(n, n);
        let mut buf = MemBuffer::new(inverse::inverse_scratch::<usize, f64>(n, Par::Seq));
        inverse::inverse(
            out.as_mut(),
            self.lu.as_ref(),
            self.lu.as_ref(),
            self.perm(),
            Par::Seq,
            MemStack::new(&mut buf),
        );
        out
    }
}

/// The adjoint solution `Lambda = K^-T F` in `T`.
///
/// `k0` factors the f64 part of `K`; `k_t` is `K` in `T` when the lattice
/// carries derivatives (else `Lambda`'s derivatives come from `F` alone,
/// through the f64 inverse); `f` holds the functionals as columns.
pub fn adjoint<T: Scalar>(k0: &Lu, k_t: Option<&DMatrix<T>>, f: &DMatrix<T>) -> DMatrix<T> {
    let (n, nf) = f.shape();
    let mut l0 = Mat::<f64>::from_fn(n, nf, |i, j| f[(i, j)].re());
    k0.solve_transpose(&mut l0);
    let mut lam = DMatrix::<T>::from_fn(n, nf, |i, j| T::cst(l0[(i, j)]));
    let f_seeded = f.iter().any(Scalar::has_derivative);
    if T::NDERIV == 0 || (k_t.is_none() && !f_seeded) {
        return lam;
    }
    // K0^-T applied to T columns: the f64 inverse, transposed
    let inv = k0.inverse();
    let apply = |r: &DMatrix<T>| -> DMatrix<T> {
        DMatrix::<T>::from_fn(n, nf, |i, j| {
            let mut s = T::zero();
            for k in 0..n {
                let a = inv[(k, i)];
                if a != 0.0 {
                    s += r[(k, j)].clone() * a;
                }
            }
            s
        })
    };
    match k_t {
        None => {
            // K is f64: Lambda = K0^-T F exactly, to every order
            lam = apply(f);
        }
        Some(k) => {
            // one Newton step per derivative order (num-dual's NDERIV)
            for _ in 0..T::NDERIV {
                let r = f - k.transpose() * &lam;
                lam += apply(&r);
            }
        }
    }
    lam
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn infinite_bound_vortex_gives_the_two_dimensional_downwash() {
        // a very wide horseshoe: w at distance d behind the bound vortex is
        // -1/(2 pi d) (Biot-Savart for an infinite line vortex)
        let l = 1e6;
        let w = horseshoe(&[0.5, 0.0], &[0.0, -l], &[0.0, l]);
        assert!((w + 1.0 / (2.0 * PI * 0.5)).abs() < 1e-6, "{w}");
        // on the line of the bound vortex, outside it: only the legs act
        let w2 = horseshoe(&[0.0, 3.0], &[0.0, -1.0], &[0.0, 1.0]);
        // legs: -(1/4)/(4 pi) from a (4 away), +(1/2)/(4 pi) from b (2 away)
        let legs = (0.5 - 0.25) / (4.0 * PI);
        assert!((w2 - legs).abs() < 1e-12, "{w2} {legs}");
    }

    #[test]
    fn lu_solves_and_inverts() {
        let a = DMatrix::from_row_slice(3, 3, &[4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.1, 0.4, 2.0]);
        let lu = Lu::new(&a, "test").unwrap();
        let mut x = Mat::<f64>::from_fn(3, 1, |i, _| [1.0, 2.0, 3.0][i]);
        lu.solve_transpose(&mut x);
        let xv = nalgebra::DVector::from_fn(3, |i, _| x[(i, 0)]);
        let r = a.transpose() * xv - nalgebra::DVector::from_row_slice(&[1.0, 2.0, 3.0]);
        assert!(r.norm() < 1e-14);
        let inv = lu.inverse();
        let invn = DMatrix::from_fn(3, 3, |i, j| inv[(i, j)]);
        assert!((a * invn - DMatrix::identity(3, 3)).norm() < 1e-14);
        assert!(Lu::new(&DMatrix::<f64>::zeros(2, 2), "zero").is_err());
    }
}
