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

/// Right and left eigen-decomposition of a real square matrix (faer's
/// Hessenberg-Schur algorithm, sequential).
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
    let fa = faer::Mat::<f64>::from_fn(n, n, |i, j| a[(i, j)]);
    let evd = faer_eigen(fa.as_ref())?;
    let (s, u) = evd;
    // Order: by |Im| descending? Keep faer's order but put Im>0 first in pairs.
    let mut values: Vec<Complex<f64>> = s;
    let mut right = DMatrix::<Complex<f64>>::from_fn(n, n, |i, j| u[j][i]);
    // Make conjugate pairs adjacent, positive imaginary part first.
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| {
        let (a, b) = (values[i], values[j]);
        let ka = (a.norm(), a.re, -a.im);
        let kb = (b.norm(), b.re, -b.im);
        ka.partial_cmp(&kb).unwrap_or(std::cmp::Ordering::Equal)
    });
    values = order.iter().map(|&i| values[i]).collect();
    right = DMatrix::from_fn(n, n, |i, j| right[(i, order[j])]);
    for j in 0..n {
        let mut col = right.column(j).clone_owned();
        let norm = col.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        if norm == 0.0 || !norm.is_finite() {
            return Err(LinalgError::Defective {
                condition: f64::INFINITY,
            });
        }
        let (kmax, _) = col
            .iter()
            .enumerate()
            .fold((0, -1.0), |(k, m), (i, z)| if z.norm() > m { (i, z.norm()) } else { (k, m) });
        let phase = col[kmax] / col[kmax].norm();
        col /= phase * norm;
        right.set_column(j, &col);
    }
    let left = right
        .clone()
        .try_inverse()
        .ok_or(LinalgError::Defective {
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

type Evd = (Vec<Complex<f64>>, Vec<Vec<Complex<f64>>>);

fn faer_eigen(a: faer::MatRef<'_, f64>) -> Result<Evd, LinalgError> {
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::linalg::evd;
    let n = a.nrows();
    let par = faer::Par::Seq;
    let mut u = faer::Mat::<f64>::zeros(n, n);
    let mut s_re = faer::diag::Diag::<f64>::zeros(n);
    let mut s_im = faer::diag::Diag::<f64>::zeros(n);
    let mut mem = MemBuffer::new(evd::evd_scratch::<f64>(
        n,
        evd::ComputeEigenvectors::No,
        evd::ComputeEigenvectors::Yes,
        par,
        Default::default(),
    ));
    evd::evd_real(
        a,
        s_re.as_mut(),
        s_im.as_mut(),
        None,
        Some(u.as_mut()),
        par,
        MemStack::new(&mut mem),
        Default::default(),
    )
    .map_err(|_| LinalgError::NoConvergence)?;
    // Real storage: for a pair (j, j+1) with im_j > 0, the eigenvector is
    // u[:, j] + i u[:, j+1] and its conjugate belongs to j+1.
    let mut values = Vec::with_capacity(n);
    let mut vecs = Vec::with_capacity(n);
    let mut j = 0;
    while j < n {
        let (re, im) = (s_re[j], s_im[j]);
        if im == 0.0 || j + 1 == n {
            values.push(Complex::new(re, 0.0));
            vecs.push((0..n).map(|i| Complex::new(u[(i, j)], 0.0)).collect());
            j += 1;
        } else {
            let v: Vec<Complex<f64>> = (0..n).map(|i| Complex::new(u[(i, j)], u[(i, j + 1)])).collect();
            let vc: Vec<Complex<f64>> = v.iter().map(|z| z.conj()).collect();
            let (l1, l2) = (Complex::new(re, im), Complex::new(s_re[j + 1], s_im[j + 1]));
            if im > 0.0 {
                values.push(l1);
                vecs.push(v);
                values.push(l2);
                vecs.push(vc);
            } else {
                values.push(l2);
                vecs.push(vc);
                values.push(l1);
                vecs.push(v);
            }
            j += 2;
        }
    }
    Ok((values, vecs))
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
            assert!(r.norm() < 1e-12 * (1.0 + a.norm()), "right residual {}", r.norm());
            let w = e.left.row(i);
            let r = w * &ac - w * e.values[i];
            assert!(r.norm() < 1e-10 * (1.0 + a.norm()), "left residual {}", r.norm());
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
