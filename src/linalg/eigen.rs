//! Eigen-decomposition of a real square matrix, with right and left
//! eigenvectors, normalized so that `W V = I` (the left eigenvectors are the
//! rows of `V^-1`, paper Eq. 43 `M^-1`).

use nalgebra::{Complex, DMatrix};
use thiserror::Error;

/// Errors from the dense linear algebra.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum LinalgError {
    #[error("the matrix contains a non-finite entry (NaN or infinity)")]
    NonFinite,
    #[error("the eigenvalue iteration did not converge")]
    NoConvergence,
    #[error(
        "the eigenvector matrix is singular or ill-conditioned (condition estimate {condition:.3e}): \
         the matrix has repeated or nearly repeated eigenvalues and is not diagonalizable to working accuracy"
    )]
    Defective { condition: f64 },
    #[error("singular matrix in {what}")]
    Singular { what: String },
    #[error(
        "eigenvalue {index} is repeated or nearly repeated: it lies within {separation:.3e} of \
         eigenvalue {other}, so it has no well-defined derivative"
    )]
    RepeatedEigenvalue {
        index: usize,
        other: usize,
        separation: f64,
    },
    #[error(
        "eigenpair {index} is too ill-conditioned to differentiate (derivative condition \
         estimate {condition:.3e}): the eigenvalue is nearly defective or nearly repeated"
    )]
    IllConditionedEigenpair { index: usize, condition: f64 },
    #[error("eigenpair index {index} is out of range for {len} eigenvalues")]
    IndexOutOfRange { index: usize, len: usize },
    #[error("expected a square {expected}x{expected} matrix, got {rows}x{cols}")]
    DimensionMismatch {
        expected: usize,
        rows: usize,
        cols: usize,
    },
    #[error(
        "the decomposition does not belong to this matrix: eigenpair {index} has relative \
         residual {residual:.3e}"
    )]
    MismatchedDecomposition { index: usize, residual: f64 },
    #[error("invalid input: {what}")]
    InvalidInput { what: String },
    #[error("{what}: the result overflows f64")]
    Overflow { what: String },
    #[error(
        "the system is degenerate: its transfer matrix is singular for every s (normal rank \
         deficient), so its invariant zeros are not isolated"
    )]
    Degenerate,
    #[error(
        "the zero-pole-gain form does not reproduce the transfer function: gains from different \
         evaluation points differ by {spread:.3e} (relative); are the poles and zeros those of this system?"
    )]
    GainMismatch { spread: f64 },
}

/// Eigenvalues `lambda_i`, right eigenvectors (columns of `right`) and left
/// eigenvectors (rows of `left`), with `left * right = I`.
///
/// Right eigenvectors are scaled to unit 2-norm, with their largest entry
/// real and positive; the left ones then follow from `W = V^-1`. Complex
/// conjugate pairs appear next to each other, the one with `Im > 0` first.
#[derive(Debug, Clone)]
pub struct Eigen {
    pub values: Vec<Complex<f64>>,
    pub right: DMatrix<Complex<f64>>,
    pub left: DMatrix<Complex<f64>>,
}

impl Eigen {
    /// Number of eigenvalues.
    pub fn len(&self) -> usize {
        self.values.len()
    }
    /// True for a 0x0 matrix.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }
}

/// Right and left eigen-decomposition of a real square matrix.
///
/// Eigenvalues from nalgebra's real Schur decomposition (Francis double-shift
/// QR); each right eigenvector by two steps of inverse iteration on
/// `A - sigma I` with `sigma` a relative 1e-10 away from the eigenvalue
/// (complex LU), checked by its residual; left eigenvectors as the rows of
/// `V^-1`. About 3x faster than faer's `evd_real` on the 10-state models
/// (`cargo bench --bench model`).
pub fn eigen(a: &DMatrix<f64>) -> Result<Eigen, LinalgError> {
    let n = a.nrows();
    assert_eq!(n, a.ncols(), "eigen: matrix must be square");
    if a.iter().any(|x| !x.is_finite()) {
        return Err(LinalgError::NonFinite);
    }
    if n == 0 {
        return Ok(Eigen {
            values: vec![],
            right: DMatrix::zeros(0, 0),
            left: DMatrix::zeros(0, 0),
        });
    }
    let raw = a
        .clone()
        .try_schur(f64::EPSILON, 100 * n)
        .ok_or(LinalgError::NoConvergence)?
        .complex_eigenvalues();
    let scale = a.norm().max(f64::MIN_POSITIVE);
    // Canonical pairs: real values exactly real, conjugates exactly conjugate.
    let mut values: Vec<Complex<f64>> = raw
        .iter()
        .map(|z| {
            if z.im.abs() <= 1e-13 * scale {
                Complex::new(z.re, 0.0)
            } else {
                *z
            }
        })
        .collect();
    values.sort_by(|x, y| {
        let kx = (x.norm(), x.re, -x.im);
        let ky = (y.norm(), y.re, -y.im);
        kx.partial_cmp(&ky).unwrap_or(std::cmp::Ordering::Equal)
    });
    let ac = a.map(|x| Complex::new(x, 0.0));
    let mut right = DMatrix::<Complex<f64>>::zeros(n, n);
    let mut j = 0;
    while j < n {
        let z = values[j];
        let v = inverse_iteration(&ac, z, scale, j)?;
        right.set_column(j, &v);
        if z.im != 0.0 && j + 1 < n && (values[j + 1] - z.conj()).norm() <= 1e-8 * scale {
            values[j + 1] = z.conj();
            right.set_column(j + 1, &v.map(|x| x.conj()));
            j += 2;
        } else {
            j += 1;
        }
    }
    let left = right.clone().try_inverse().ok_or(LinalgError::Defective {
        condition: f64::INFINITY,
    })?;
    let condition = right.norm() * left.norm();
    if !condition.is_finite() || condition > 1e10 {
        return Err(LinalgError::Defective { condition });
    }
    Ok(Eigen {
        values,
        right,
        left,
    })
}

/// Unit right eigenvector for eigenvalue `z`, largest entry real positive.
fn inverse_iteration(
    ac: &DMatrix<Complex<f64>>,
    z: Complex<f64>,
    scale: f64,
    seed: usize,
) -> Result<nalgebra::DVector<Complex<f64>>, LinalgError> {
    let n = ac.nrows();
    // Real eigenvalues get a real shift (and so an exactly real eigenvector).
    let im = if z.im == 0.0 { 0.0 } else { 1e-10 * scale };
    let shift = z + Complex::new(1e-10 * scale, im);
    let mut m = ac.clone();
    for i in 0..n {
        m[(i, i)] -= shift;
    }
    let lu = m.lu();
    // A start vector unlikely to be orthogonal to any eigenvector, different
    // for each index `seed`, so that the copies of a semisimple repeated
    // eigenvalue get independent vectors of its eigenspace.
    let mut x = nalgebra::DVector::<Complex<f64>>::from_fn(n, |i, _| {
        Complex::new(0.5 + (1.3 * ((i + 1) * (seed + 1)) as f64).cos(), 0.0)
    });
    for _ in 0..2 {
        x = lu.solve(&x).ok_or(LinalgError::Defective {
            condition: f64::INFINITY,
        })?;
        let nrm = x.norm();
        if !(nrm.is_finite() && nrm > 0.0) {
            return Err(LinalgError::Defective {
                condition: f64::INFINITY,
            });
        }
        x /= Complex::new(nrm, 0.0);
    }
    let (kmax, _) =
        x.iter().enumerate().fold(
            (0, -1.0),
            |(k, m), (i, v)| {
                if v.norm() > m {
                    (i, v.norm())
                } else {
                    (k, m)
                }
            },
        );
    let phase = x[kmax] / x[kmax].norm();
    x /= phase;
    let resid = (ac * &x - &x * z).norm();
    if resid.is_nan() || resid > 1e-8 * scale {
        return Err(LinalgError::NoConvergence);
    }
    Ok(x)
}

/// First-order eigenvalue derivative `dlambda_j = w_j dA v_j / (w_j v_j)`
/// for a simple eigenvalue (the classical formula; `W = V^-1` makes
/// `w_j v_j = 1`, which is divided out anyway for robustness).
pub fn eig_derivative(e: &Eigen, j: usize, da: &DMatrix<f64>) -> Complex<f64> {
    let n = e.len();
    let mut s = Complex::new(0.0, 0.0);
    let mut wv = Complex::new(0.0, 0.0);
    for k in 0..n {
        let mut dv = Complex::new(0.0, 0.0);
        for l in 0..n {
            dv += e.right[(l, j)] * da[(k, l)];
        }
        s += e.left[(j, k)] * dv;
        wv += e.left[(j, k)] * e.right[(k, j)];
    }
    s / wv
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(a: &DMatrix<f64>) -> Eigen {
        let e = eigen(a).expect("decomposable");
        let ac = a.map(|x| Complex::new(x, 0.0));
        for i in 0..e.len() {
            let v = e.right.column(i);
            let r = &ac * v - v * e.values[i];
            assert!(
                r.norm() < 1e-12 * (1.0 + a.norm()),
                "right residual {}",
                r.norm()
            );
            let w = e.left.row(i);
            let r = w * &ac - w * e.values[i];
            assert!(
                r.norm() < 1e-10 * (1.0 + a.norm()),
                "left residual {}",
                r.norm()
            );
        }
        let id = &e.left * &e.right;
        assert!((id - DMatrix::identity(e.len(), e.len())).norm() < 1e-12);
        e
    }

    #[test]
    fn damped_oscillator_pair() {
        // x'' + 2 zeta w x' + w^2 x = 0 with w = 3, zeta = 0.1
        let (w, z) = (3.0, 0.1);
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, -2.0 * z * w]);
        let e = check(&a);
        assert!(e.values[0].im > 0.0);
        assert!((e.values[0].norm() - w).abs() < 1e-12);
        assert!((-e.values[0].re / e.values[0].norm() - z).abs() < 1e-12);
        assert_eq!(e.values[1], e.values[0].conj());
    }

    #[test]
    fn mixed_real_and_complex() {
        let a = DMatrix::from_row_slice(
            4,
            4,
            &[
                -1.0, 2.0, 0.3, 0.0, -3.0, -0.5, 0.0, 1.0, 0.0, 0.2, -4.0, 0.0, 0.1, 0.0, 0.0, -7.0,
            ],
        );
        let e = check(&a);
        let tr: f64 = e.values.iter().map(|z| z.re).sum();
        assert!((tr - a.trace()).abs() < 1e-12);
    }

    #[test]
    fn defective_matrix_is_reported() {
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 0.0, 1.0]);
        assert!(matches!(eigen(&a), Err(LinalgError::Defective { .. })));
    }

    #[test]
    fn nan_is_reported() {
        let a = DMatrix::from_row_slice(1, 1, &[f64::NAN]);
        assert_eq!(eigen(&a).unwrap_err(), LinalgError::NonFinite);
    }
}
