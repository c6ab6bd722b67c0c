//! The f64 complex LU factors of the bordered matrix, applied to
//! `Complex<T>` right-hand sides with only `f64 x T` products, and the
//! small `Complex<T>` helpers of the lift (split from `lift.rs`).

use crate::Scalar;
use nalgebra::linalg::PermutationSequence;
use nalgebra::{Complex, DMatrix, DVector, Dyn};

/// `sum_j x_j y_j` (no conjugation).
pub(super) fn dot<T: Scalar>(x: &DVector<Complex<T>>, y: &DVector<Complex<T>>) -> Complex<T> {
    let mut acc = Complex::new(T::zero(), T::zero());
    for (a, b) in x.iter().zip(y.iter()) {
        acc += a.clone() * b.clone();
    }
    acc
}

/// A constant `Complex<T>`.
pub(super) fn lift_c<T: Scalar>(z: Complex<f64>) -> Complex<T> {
    Complex::new(T::cst(z.re), T::cst(z.im))
}

/// `z * s` for real f64 `s`.
pub(super) fn scale_f<T: Scalar>(z: &Complex<T>, s: f64) -> Complex<T> {
    Complex::new(z.re.clone() * s, z.im.clone() * s)
}

/// `a * z` with `a` f64 complex: only f64 x T products.
pub(super) fn mul_fc<T: Scalar>(a: &Complex<f64>, z: &Complex<T>) -> Complex<T> {
    Complex::new(
        z.re.clone() * a.re - z.im.clone() * a.im,
        z.re.clone() * a.im + z.im.clone() * a.re,
    )
}

/// Maximum column sum of moduli.
pub(super) fn norm1(m: &DMatrix<Complex<f64>>) -> f64 {
    m.column_iter()
        .map(|c| c.iter().map(|z| z.norm()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// f64 complex LU factors `P J = L U`, applied to `Complex<T>` vectors.
pub(super) struct Factors {
    p: PermutationSequence<Dyn>,
    l: DMatrix<Complex<f64>>,
    u: DMatrix<Complex<f64>>,
    inv_diag: Vec<Complex<f64>>,
}

impl Factors {
    /// `None` if a pivot is zero or non-finite (singular matrix).
    pub(super) fn new(j: &DMatrix<Complex<f64>>) -> Option<Self> {
        let (p, l, u) = j.clone().lu().unpack();
        let mut inv_diag = Vec::with_capacity(u.nrows());
        for i in 0..u.nrows() {
            let d = u[(i, i)];
            if d.norm() == 0.0 || !d.re.is_finite() || !d.im.is_finite() {
                return None;
            }
            inv_diag.push(Complex::new(1.0, 0.0) / d);
        }
        Some(Self { p, l, u, inv_diag })
    }

    /// `b <- J^-1 b`.
    pub(super) fn solve<T: Scalar>(&self, b: &mut DVector<Complex<T>>) {
        let m = self.inv_diag.len();
        self.p.permute_rows(b);
        for i in 0..m {
            for j in 0..i {
                let lij = &self.l[(i, j)];
                if lij.re != 0.0 || lij.im != 0.0 {
                    let t = mul_fc(lij, &b[j]);
                    b[i] -= t;
                }
            }
        }
        for i in (0..m).rev() {
            for j in i + 1..m {
                let uij = &self.u[(i, j)];
                if uij.re != 0.0 || uij.im != 0.0 {
                    let t = mul_fc(uij, &b[j]);
                    b[i] -= t;
                }
            }
            b[i] = mul_fc(&self.inv_diag[i], &b[i]);
        }
    }

    /// `b <- J^-T b` (plain transpose, no conjugation).
    pub(super) fn solve_transpose<T: Scalar>(&self, b: &mut DVector<Complex<T>>) {
        let m = self.inv_diag.len();
        // J^T = U^T L^T P: solve U^T z = b, then L^T y = z, then x = P^T y.
        for i in 0..m {
            for j in 0..i {
                let uji = &self.u[(j, i)];
                if uji.re != 0.0 || uji.im != 0.0 {
                    let t = mul_fc(uji, &b[j]);
                    b[i] -= t;
                }
            }
            b[i] = mul_fc(&self.inv_diag[i], &b[i]);
        }
        for i in (0..m).rev() {
            for j in i + 1..m {
                let lji = &self.l[(j, i)];
                if lji.re != 0.0 || lji.im != 0.0 {
                    let t = mul_fc(lji, &b[j]);
                    b[i] -= t;
                }
            }
        }
        self.p.inv_permute_rows(b);
    }

    /// Hager–Higham estimate (a lower bound, usually within a factor of a
    /// few) of `||J^-1||_1`, plus Higham's alternating-sign safeguard.
    pub(super) fn inverse_norm1_estimate(&self) -> f64 {
        let m = self.inv_diag.len();
        let one = Complex::new(1.0, 0.0);
        let l1 = |x: &DVector<Complex<f64>>| x.iter().map(|z| z.norm()).sum::<f64>();
        let mut x = DVector::from_element(m, one / m as f64);
        let mut est = 0.0_f64;
        let mut last = None;
        for iter in 0..5 {
            let mut y = x.clone();
            self.solve(&mut y);
            let ny = l1(&y);
            if iter > 0 && ny <= est {
                break;
            }
            est = ny;
            // z = J^-H sign(y) = conj(J^-T conj(sign(y))).
            let mut z = y.map(|t| {
                let r = t.norm();
                if r > 0.0 {
                    (t / r).conj()
                } else {
                    one
                }
            });
            self.solve_transpose(&mut z);
            let z = z.map(|t| t.conj());
            let (mut jmax, mut zmax) = (0, -1.0);
            for (j, t) in z.iter().enumerate() {
                if t.norm() > zmax {
                    zmax = t.norm();
                    jmax = j;
                }
            }
            let ztx: f64 = z.iter().zip(x.iter()).map(|(a, b)| (a.conj() * b).re).sum();
            if iter > 0 && (last == Some(jmax) || zmax <= ztx) {
                break;
            }
            last = Some(jmax);
            x = DVector::from_element(m, Complex::new(0.0, 0.0));
            x[jmax] = one;
        }
        let denom = if m > 1 { (m - 1) as f64 } else { 1.0 };
        let mut alt = DVector::from_fn(m, |i, _| {
            let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
            Complex::new(sign * (1.0 + i as f64 / denom), 0.0)
        });
        self.solve(&mut alt);
        est.max(2.0 * l1(&alt) / (3.0 * m as f64))
    }
}
