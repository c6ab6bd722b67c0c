//! First-order perturbation of a simple eigenvalue (or of any simple root
//! of a linear pencil), in one place.
//!
//! For a simple eigenvalue `lambda` of `A` with right vector `v` and left
//! vector `w` (a row, `w A = lambda w`), differentiating `A v = lambda v`
//! and multiplying by `w` gives the classical
//!
//! ```text
//! d lambda = w dA v / (w v) = sum_kl P_kl dA_kl,   P_kl = w_k v_l / (w v)
//! ```
//!
//! [`FirstOrder`] stores the weights `P` once and applies them to any
//! scalar type: with `A(T)` assembled in dual numbers, [`FirstOrder::lift`]
//! returns `lambda0 + sum_kl P_kl (A_kl(T) - A0_kl)`, whose value is
//! `lambda0` and whose (first) derivative parts are exact. It is used for
//! pole gradients, flutter-point gradients (implicit function theorem), the
//! KS damping aggregate, and, with the null vectors of the system pencil,
//! for transmission-zero gradients (`dz = y^H dM x / (y^H E x)`): the same
//! formula with other vectors. Second and higher derivatives need the
//! eigenvector derivatives too: see [`crate::linalg::lift`].

use super::Eigen;
use crate::Scalar;
use nalgebra::{Complex, Const, DMatrix, DVector, SVector, U1};
use num_dual::{Derivative, Dual64, DualSVec64, HyperDual64};

/// Weights `P_kl = left_k right_l / (left . right)` of one simple root,
/// column-major (`k + rows * l`), real and imaginary parts apart.
#[derive(Debug, Clone, PartialEq)]
pub struct FirstOrder {
    /// The root's f64 value.
    pub value: Complex<f64>,
    rows: usize,
    cols: usize,
    re: Vec<f64>,
    im: Vec<f64>,
}

impl FirstOrder {
    /// Weights from a left row vector `left` (length `rows`) and a right
    /// column vector `right` (length `cols`), normalized by `norm` (for an
    /// eigenvalue `w v`, for a pencil root `y^H E x`).
    pub fn from_vectors(
        value: Complex<f64>,
        left: &[Complex<f64>],
        right: &[Complex<f64>],
        norm: Complex<f64>,
    ) -> Self {
        let (rows, cols) = (left.len(), right.len());
        let mut re = Vec::with_capacity(rows * cols);
        let mut im = Vec::with_capacity(rows * cols);
        for r in right {
            for l in left {
                let p = l * r / norm;
                re.push(p.re);
                im.push(p.im);
            }
        }
        FirstOrder {
            value,
            rows,
            cols,
            re,
            im,
        }
    }

    /// Weights of eigenvalue `i` of a decomposition.
    pub fn eigenvalue(e: &Eigen, i: usize) -> Self {
        let n = e.len();
        let left: Vec<Complex<f64>> = (0..n).map(|k| e.left[(i, k)]).collect();
        let right: Vec<Complex<f64>> = (0..n).map(|k| e.right[(k, i)]).collect();
        let wv: Complex<f64> = left.iter().zip(&right).map(|(l, r)| l * r).sum();
        Self::from_vectors(e.values[i], &left, &right, wv)
    }

    /// The root in `T`: `value + sum_kl P_kl (M_kl(T) - M_kl.re())`, exact
    /// in its first derivative parts. `m` is the matrix whose f64 part the
    /// weights were computed for.
    pub fn lift<T: Scalar>(&self, m: &DMatrix<T>) -> Complex<T> {
        debug_assert_eq!((m.nrows(), m.ncols()), (self.rows, self.cols));
        // sum P M(T) once, then drop its value part: the value of the
        // result is exactly `self.value` and no per-entry subtraction is
        // needed (two multiply-adds per entry).
        let (mut re, mut im) = (T::zero(), T::zero());
        for ((x, pr), pi) in m.iter().zip(&self.re).zip(&self.im) {
            re += x.clone() * *pr;
            im += x.clone() * *pi;
        }
        let (r0, i0) = (re.re(), im.re());
        Complex::new(
            re - T::cst(r0) + T::cst(self.value.re),
            im - T::cst(i0) + T::cst(self.value.im),
        )
    }

    /// The root of a nearby matrix in `T` to first order:
    /// `value + sum_kl P_kl (M_kl(T) - M0_kl)`, where `m0` is the f64 matrix
    /// the weights were computed for (a first-order extrapolation when the
    /// f64 part of `m` differs from `m0`; exact first derivatives).
    pub fn lift_from<T: Scalar>(&self, m: &DMatrix<T>, m0: &DMatrix<f64>) -> Complex<T> {
        debug_assert_eq!((m0.nrows(), m0.ncols()), (self.rows, self.cols));
        let (mut re, mut im) = (T::cst(self.value.re), T::cst(self.value.im));
        for (((x, x0), pr), pi) in m.iter().zip(m0.iter()).zip(&self.re).zip(&self.im) {
            let d = x.clone() - T::cst(*x0);
            re += d.clone() * *pr;
            im += d * *pi;
        }
        Complex::new(re, im)
    }

    /// The real cotangent `G = c_re Re P + c_im Im P` (`rows x cols`): for a
    /// real function `y(root)` with partials `c_re = dy/d Re root`,
    /// `c_im = dy/d Im root`, `dy = sum_kl G_kl dM_kl`. What a reverse
    /// (adjoint) pass over the assembly of `M` takes ([`crate::model::adjoint`]).
    pub fn cotangent(&self, c_re: f64, c_im: f64) -> DMatrix<f64> {
        DMatrix::from_iterator(
            self.rows,
            self.cols,
            self.re
                .iter()
                .zip(&self.im)
                .map(|(pr, pi)| c_re * pr + c_im * pi),
        )
    }

    /// The directional derivative `sum_kl P_kl dM_kl` for an f64 matrix of
    /// derivatives `dm`.
    pub fn derivative(&self, dm: &DMatrix<f64>) -> Complex<f64> {
        let (mut re, mut im) = (0.0, 0.0);
        for ((x, pr), pi) in dm.iter().zip(&self.re).zip(&self.im) {
            re += x * pr;
            im += x * pi;
        }
        Complex::new(re, im)
    }
}

/// [`FirstOrder::lift`] with a fast path per scalar type: for stack vector
/// duals the derivative parts are accumulated as `axpy`s over the entries
/// that carry any (the generic path costs three passes per entry; this was
/// 30 % of a Jacobian).
pub trait LiftFirstOrder: Scalar {
    fn lift_first_order(w: &FirstOrder, m: &DMatrix<Self>) -> Complex<Self> {
        w.lift(m)
    }
}

impl LiftFirstOrder for f64 {
    fn lift_first_order(w: &FirstOrder, _m: &DMatrix<f64>) -> Complex<f64> {
        w.value
    }
}
impl LiftFirstOrder for Dual64 {}
impl LiftFirstOrder for HyperDual64 {}

impl<const N: usize> LiftFirstOrder for DualSVec64<N> {
    fn lift_first_order(w: &FirstOrder, m: &DMatrix<Self>) -> Complex<Self> {
        debug_assert_eq!((m.nrows(), m.ncols()), (w.rows, w.cols));
        let mut dre = SVector::<f64, N>::zeros();
        let mut dim = SVector::<f64, N>::zeros();
        let none = Derivative::none();
        for ((x, pr), pi) in m.iter().zip(&w.re).zip(&w.im) {
            if x.eps != none {
                let g = x.eps.unwrap_generic(Const::<N>, U1);
                dre.axpy(*pr, &g, 1.0);
                dim.axpy(*pi, &g, 1.0);
            }
        }
        Complex::new(
            DualSVec64::new(w.value.re, Derivative::some(dre)),
            DualSVec64::new(w.value.im, Derivative::some(dim)),
        )
    }
}

/// First-order eigenvalue derivative `d lambda_j = w_j dA v_j / (w_j v_j)`
/// of a simple eigenvalue for one direction `dA` (see the module docs).
pub fn eig_derivative(e: &Eigen, j: usize, da: &DMatrix<f64>) -> Complex<f64> {
    FirstOrder::eigenvalue(e, j).derivative(da)
}

/// The bilinear form `R = c P b` of the spectral projector
/// `P = v w / (w v)` of a simple eigenvalue (paper Eq. 46: the impulse
/// residue `R_kij = (c_k v_i)(w_i b_j)` with `w_i v_i = 1`), and its
/// complex cotangents: `dR = sum_kl H_A[k,l] dA_kl + sum_l H_c[l] dc_l +
/// sum_l H_b[l] db_l`.
///
/// Derivation (first-order eigenvector perturbation, not only the
/// eigenvalue's rank-one weights): with `Z` the group inverse of
/// `lambda I - A` (`Z v = 0`, `w Z = 0`, `Z (lambda I - A) = I - P`),
/// differentiating `A v = lambda v` and `w A = lambda w` under the
/// normalization `w dv = 0`, `dw v = 0` (so `d(w v) = 0`) gives
/// `dv = Z dA v`, `dw = w dA Z`, hence `dP = Z dA P + P dA Z` and
///
/// ```text
/// dR = (w b)(c Z) dA v + (c v) w dA (Z b) + dc v (w b) + (c v) w db
/// H_A = (w b) (c Z)^T v^T + (c v) w^T (Z b)^T
/// ```
///
/// `y = Z b` and `x = c Z` come from the bordered matrix
/// `M = [[lambda I - A, v], [w, 0]]` (nonsingular exactly when `lambda` is
/// simple): `M [y; t] = [b; 0]` and `[x, s] M = [c, 0]`. Cost: one complex
/// `(n+1)^2` LU (the transposed solve reuses it), then `O(n^2)`.
/// `None` if `M` is singular to working precision.
pub fn projector_form_cotangent(
    a: &DMatrix<f64>,
    e: &Eigen,
    i: usize,
    c: &[f64],
    b: &[f64],
) -> Option<ProjectorForm> {
    let n = e.len();
    if a.shape() != (n, n) || c.len() != n || b.len() != n || i >= n {
        return None;
    }
    let lambda = e.values[i];
    let v: Vec<Complex<f64>> = (0..n).map(|k| e.right[(k, i)]).collect();
    let w0: Vec<Complex<f64>> = (0..n).map(|k| e.left[(i, k)]).collect();
    let wv: Complex<f64> = w0.iter().zip(&v).map(|(l, r)| l * r).sum();
    if wv.norm() == 0.0 {
        return None;
    }
    let w: Vec<Complex<f64>> = w0.iter().map(|x| x / wv).collect();
    let mut m = DMatrix::<Complex<f64>>::zeros(n + 1, n + 1);
    for l in 0..n {
        for k in 0..n {
            m[(k, l)] = Complex::new(-a[(k, l)], 0.0);
        }
        m[(l, l)] += lambda;
        m[(l, n)] = v[l];
        m[(n, l)] = w[l];
    }
    let lu = m.lu();
    let mut rhs = DVector::<Complex<f64>>::zeros(n + 1);
    for l in 0..n {
        rhs[l] = Complex::new(b[l], 0.0);
    }
    let y = lu.solve(&rhs)?;
    // M^T = U^T L^T P (P M = L U): U^T z = c, L^T q = z, x = P^-1 q
    let mut rhs = DVector::<Complex<f64>>::zeros(n + 1);
    for l in 0..n {
        rhs[l] = Complex::new(c[l], 0.0);
    }
    let z = lu.u().tr_solve_upper_triangular(&rhs)?;
    let mut x = lu.l().tr_solve_lower_triangular(&z)?;
    lu.p().inv_permute_rows(&mut x);
    let cv: Complex<f64> = (0..n).map(|l| v[l] * c[l]).sum();
    let wb: Complex<f64> = (0..n).map(|l| w[l] * b[l]).sum();
    if !(0..n).all(|l| x[l].is_finite() && y[l].is_finite()) {
        return None;
    }
    let h_a = DMatrix::from_fn(n, n, |k, l| wb * x[k] * v[l] + cv * w[k] * y[l]);
    Some(ProjectorForm {
        value: cv * wb,
        h_a,
        h_c: v.iter().map(|x| x * wb).collect(),
        h_b: w.iter().map(|x| x * cv).collect(),
    })
}

/// [`projector_form_cotangent`]'s result.
#[derive(Debug, Clone, PartialEq)]
pub struct ProjectorForm {
    /// `R = (c v)(w b) / (w v)`.
    pub value: Complex<f64>,
    /// `dR / dA_kl`.
    pub h_a: DMatrix<Complex<f64>>,
    /// `dR / dc_l`.
    pub h_c: Vec<Complex<f64>>,
    /// `dR / db_l`.
    pub h_b: Vec<Complex<f64>>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::eigen;
    use num_dual::{Dual64, DualNum};

    /// A 3x3 non-normal family A(p) = A0 + p A1: the lifted eigenvalues'
    /// derivatives agree with central differences of f64 eigenvalues
    /// (step 1e-6: truncation ~1e-12, round-off ~1e-10 relative).
    #[test]
    fn lift_matches_central_differences() {
        let a0 = DMatrix::from_row_slice(3, 3, &[-1.0, 2.0, 0.5, -3.0, -0.2, 1.0, 0.3, 0.0, -2.0]);
        let a1 = DMatrix::from_row_slice(3, 3, &[0.1, -0.4, 0.0, 0.7, 0.2, -0.3, 0.0, 0.5, 0.9]);
        let e = eigen(&a0).unwrap();
        let ad = DMatrix::from_fn(3, 3, |i, j| {
            Dual64::from(a0[(i, j)]) + Dual64::from(0.0).derivative() * a1[(i, j)]
        });
        let h = 1e-6;
        let ep = eigen(&(&a0 + &a1 * h)).unwrap();
        let em = eigen(&(&a0 - &a1 * h)).unwrap();
        for i in 0..3 {
            let fo = FirstOrder::eigenvalue(&e, i);
            let z = fo.lift(&ad);
            assert_eq!(z.re.re, e.values[i].re);
            assert_eq!(z.im.re, e.values[i].im);
            let near = |f: &crate::linalg::Eigen| {
                f.values
                    .iter()
                    .min_by(|a, b| {
                        (*a - e.values[i])
                            .norm()
                            .total_cmp(&(*b - e.values[i]).norm())
                    })
                    .copied()
                    .unwrap()
            };
            let fd = (near(&ep) - near(&em)) / (2.0 * h);
            assert!((z.re.eps - fd.re).abs() < 1e-7, "{} vs {}", z.re.eps, fd.re);
            assert!((z.im.eps - fd.im).abs() < 1e-7, "{} vs {}", z.im.eps, fd.im);
            let d = eig_derivative(&e, i, &a1);
            assert!((d.re - z.re.eps).abs() < 1e-13 && (d.im - z.im.eps).abs() < 1e-13);
        }
        let _ = Dual64::from(1.0).sin();
    }
}
