//! Eigen-decomposition of a real square matrix, with right and left
//! eigenvectors, normalized so that `W V = I` (the left eigenvectors are the
//! rows of `V^-1`, paper Eq. 43 `M^-1`).
//!
//! Two kernels, chosen by size ([`FAER_CROSSOVER`]): up to it, flexdyn's own
//! small-matrix kernel (Hessenberg reduction and Francis double-shift QR in
//! `linalg::hqr`, eigenvectors by substitution in `linalg::eigvec`), which
//! allocates nothing once an [`EigenWorkspace`] has the size; above it,
//! faer's blocked `evd_real` (multishift QR with aggressive early deflation),
//! sequential. Both give the same conventions and go through the same checks
//! and fallback.

use super::eigvec::{schur_vectors, shape_output, VecWork};
use super::hqr::SchurWork;
use nalgebra::{Complex, DMatrix, DVector};
use std::cell::RefCell;
use thiserror::Error;

/// Errors from the dense linear algebra.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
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
/// real and positive; the left ones to `w_i v_i = 1`, which makes `W` the
/// inverse of `V` (to round-off for distinct eigenvalues). Complex
/// conjugate pairs appear next to each other, the one with `Im > 0` first.
/// Eigenvalues are sorted by modulus, then real part.
#[derive(Debug, Clone)]
pub struct Eigen {
    pub values: Vec<Complex<f64>>,
    pub right: DMatrix<Complex<f64>>,
    pub left: DMatrix<Complex<f64>>,
}

impl Default for Eigen {
    /// The decomposition of a 0x0 matrix (an output buffer for
    /// [`EigenWorkspace::eigen_into`]).
    fn default() -> Self {
        Eigen {
            values: vec![],
            right: DMatrix::zeros(0, 0),
            left: DMatrix::zeros(0, 0),
        }
    }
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

/// Above this many states [`eigen`] uses faer's blocked `evd_real`, below
/// and at it the small-matrix kernel. Measured with `cargo bench --bench
/// eigen` (README, Performance) on this project's 2-core machine: the small
/// kernel is 3.2x faster at 10 states, 1.6x at 54, 1.1x at 104 states;
/// faer 1.2x faster at 154 and 204 states (the crossover near 125).
pub const FAER_CROSSOVER: usize = 128;

/// Reusable buffers for [`eigen`]: decomposing many matrices (a speed
/// sweep) with one workspace and one output [`Eigen`] allocates nothing
/// after the first call of each size (except on the fallback path, for
/// repeated eigenvalues).
#[derive(Debug, Default)]
pub struct EigenWorkspace {
    schur: SchurWork,
    vectors: VecWork,
    large: super::eigen_faer::FaerWork,
}

impl EigenWorkspace {
    /// An empty workspace (buffers grow on first use).
    pub fn new() -> Self {
        Self::default()
    }

    /// [`eigen`] into `out`, reusing its storage when the size matches.
    /// On error `out` holds no valid decomposition.
    pub fn eigen_into(&mut self, a: &DMatrix<f64>, out: &mut Eigen) -> Result<(), LinalgError> {
        self.eigen_with(a, out, Kernel::Auto)
    }

    /// [`eigen_into`](Self::eigen_into) with the kernel chosen explicitly
    /// (tests and the crossover benchmark).
    #[doc(hidden)]
    pub fn eigen_with(
        &mut self,
        a: &DMatrix<f64>,
        out: &mut Eigen,
        kernel: Kernel,
    ) -> Result<(), LinalgError> {
        let n = a.nrows();
        if a.ncols() != n {
            return Err(LinalgError::DimensionMismatch {
                expected: n,
                rows: n,
                cols: a.ncols(),
            });
        }
        // (one pass: the largest |a_ij|, NaN-propagating through the sum)
        let (amax, sum) = a
            .iter()
            .fold((0.0f64, 0.0f64), |(m, s), x| (m.max(x.abs()), s + x * 0.0));
        if !sum.is_finite() || !amax.is_finite() {
            return Err(LinalgError::NonFinite);
        }
        shape_output(out, n);
        out.values.clear();
        if n == 0 {
            return Ok(());
        }
        // Scale by a power of 2 (exact) to max |a_ij| ~ 1: no overflow or
        // underflow in the QR (or in ||A||_F) for huge or tiny matrices.
        let scale = if amax > 0.0 {
            (-amax.log2().round()).clamp(-1020.0, 1020.0).exp2()
        } else {
            1.0
        };
        let tnorm = a
            .iter()
            .map(|x| (x * scale) * (x * scale))
            .sum::<f64>()
            .sqrt();
        let anorm = tnorm / scale;
        let use_faer = match kernel {
            Kernel::Auto => n > FAER_CROSSOVER,
            Kernel::Small => false,
            Kernel::Faer => true,
        };
        let failed = if use_faer {
            self.large.decompose(a, anorm, &mut self.vectors, out)?
        } else {
            match self.schur.compute(a.as_slice(), n, scale) {
                Ok(()) => {
                    let (wr, wi) = (&self.schur.wr, &self.schur.wi);
                    self.vectors.order_values(wr, wi, scale, out);
                    let guarded = schur_vectors(&self.schur, tnorm, &mut self.vectors, out);
                    self.residual_check(a, scale, tnorm, out) || guarded
                }
                // (the unblocked QR gave up: faer's blocked one may not)
                Err(_) if kernel == Kernel::Auto => {
                    self.large.decompose(a, anorm, &mut self.vectors, out)?
                }
                Err(_) => return Err(LinalgError::NoConvergence),
            }
        };
        if failed || !biorthogonal(out, anorm) {
            self.fallback(a, anorm, out)?;
        }
        let condition = out.right.norm() * out.left.norm();
        if !condition.is_finite() || condition > 1e10 {
            return Err(LinalgError::Defective { condition });
        }
        Ok(())
    }

    /// Marks the representatives whose right vector has a residual
    /// `||A v - lambda v||` above `1e-8 ||A||_F` (`v` of unit norm) as
    /// failed, for the fallback. The substitution's own checks see perturbed
    /// pivots only; at an exactly repeated complex pair an unperturbed but
    /// tiny 2x2 pivot (Cramer's rule on a determinant of rounding size)
    /// gives a vector that is not an eigenvector (found with two identical,
    /// decoupled modes: residual 0.5). In real arithmetic, column by column
    /// (`A v = sum_k a_k v_k` with `a_k` contiguous): `2 n^2` flops per
    /// real eigenvalue and `4 n^2` per pair, `2 n^3` in all, against the
    /// QR's `~25 n^3`.
    fn residual_check(&mut self, a: &DMatrix<f64>, scale: f64, tnorm: f64, out: &Eigen) -> bool {
        // (on the power-of-2 scaled matrix, as the QR: no overflow)
        let n = a.nrows();
        let tol = 1e-8 * tnorm.max(f64::MIN_POSITIVE);
        let tol2 = tol * tol;
        let vw = &mut self.vectors;
        let (rr, ri) = (&mut vw.vr, &mut vw.vi);
        let data = a.as_slice();
        let right = out.right.as_slice();
        let mut any = false;
        for j in 0..vw.reps.len() {
            if vw.failed[j] {
                continue;
            }
            let c0 = vw.pos[j].0;
            let lam = out.values[c0] * scale;
            let v = &right[c0 * n..(c0 + 1) * n];
            let cplx = vw.reps[j].two;
            // r = -lambda v
            for ((x, y), z) in rr.iter_mut().zip(ri.iter_mut()).zip(v) {
                let p = -lam * z;
                (*x, *y) = (p.re, p.im);
            }
            for (col, z) in data.chunks_exact(n).zip(v) {
                let (zr, zi) = (z.re, z.im);
                if cplx {
                    for ((x, y), &c) in rr.iter_mut().zip(ri.iter_mut()).zip(col) {
                        let c = c * scale;
                        *x += c * zr;
                        *y += c * zi;
                    }
                } else {
                    for (x, &c) in rr.iter_mut().zip(col) {
                        *x += (c * scale) * zr;
                    }
                }
            }
            let r2 = if cplx {
                super::hqr::dot(rr, rr) + super::hqr::dot(ri, ri)
            } else {
                super::hqr::dot(rr, rr)
            };
            if r2.is_nan() || r2 > tol2 {
                vw.failed[j] = true;
                any = true;
            }
        }
        any
    }

    /// Representatives whose vectors failed the checks (repeated
    /// eigenvalues): a right vector by inverse iteration on `A`; and then,
    /// for any reason to fall back (also a perturbed pivot, or a close pair
    /// whose left and right vectors are not biorthogonal), `W = V^-1`.
    fn fallback(&self, a: &DMatrix<f64>, anorm: f64, out: &mut Eigen) -> Result<(), LinalgError> {
        let scale = anorm.max(f64::MIN_POSITIVE);
        let vw = &self.vectors;
        for (j, rep) in vw.reps.iter().enumerate() {
            if !vw.failed[j] {
                continue;
            }
            let (c0, c1) = vw.pos[j];
            let lam = out.values[c0];
            let mut x = inverse_iteration(a, lam, scale, j)?;
            // the Eigen convention: largest entry real and positive
            let big = x
                .iter()
                .copied()
                .max_by(|p, q| p.norm().total_cmp(&q.norm()))
                .unwrap_or(Complex::new(1.0, 0.0));
            if big.norm() > 0.0 {
                let f = big.conj() / big.norm();
                x.iter_mut().for_each(|z| *z *= f);
            }
            for k in 0..a.nrows() {
                out.right[(k, c0)] = x[k];
                if rep.two {
                    out.right[(k, c1)] = x[k].conj();
                }
            }
        }
        // (full pivoting: V is ill-conditioned here, and partial pivoting
        // loses up to 1e5 more in W V - I on nearly defective clusters)
        out.left = out
            .right
            .clone()
            .full_piv_lu()
            .try_inverse()
            .ok_or(LinalgError::Defective {
                condition: f64::INFINITY,
            })?;
        // conjugate columns of V have conjugate rows of V^-1: exactly so
        for (rep, &(c0, c1)) in vw.reps.iter().zip(&vw.pos) {
            if rep.two {
                for k in 0..a.nrows() {
                    out.left[(c1, k)] = out.left[(c0, k)].conj();
                }
            }
        }
        Ok(())
    }
}

/// False if two eigenvalues closer than `1e-5 ||A||_F` have vectors with
/// `|w_i v_j| > 1e-10` (`i != j`): separately computed left and right
/// vectors of nearly repeated or nearly defective eigenvalues are
/// biorthogonal only to about `eps ||A|| / gap`, and `W = V^-1` must be
/// restored. Well-separated pairs reach `eps`-level biorthogonality by
/// themselves and are not checked (O(n) per close pair).
fn biorthogonal(e: &Eigen, anorm: f64) -> bool {
    let n = e.len();
    let close2 = (1e-5 * anorm) * (1e-5 * anorm);
    let cross = |i: usize, j: usize| -> f64 {
        (0..n)
            .map(|k| e.left[(i, k)] * e.right[(k, j)])
            .sum::<Complex<f64>>()
            .norm_sqr()
    };
    for i in 0..n {
        for j in i + 1..n {
            if (e.values[i] - e.values[j]).norm_sqr() < close2
                && (cross(i, j) > 1e-20 || cross(j, i) > 1e-20)
            {
                return false;
            }
        }
    }
    true
}

/// Which kernel [`EigenWorkspace::eigen_with`] runs.
#[doc(hidden)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kernel {
    /// By size ([`FAER_CROSSOVER`]).
    Auto,
    /// The small-matrix kernel at any size.
    Small,
    /// faer's `evd_real` at any size.
    Faer,
}

thread_local! {
    static WORKSPACE: RefCell<EigenWorkspace> = RefCell::new(EigenWorkspace::new());
}

/// Right and left eigen-decomposition of a real square matrix.
///
/// Up to [`FAER_CROSSOVER`] states, the small-matrix kernel: `A` scaled by
/// a power of 2, the real Schur form `A = Q T Q^T` by Householder
/// Hessenberg reduction and Francis double-shift QR (`linalg::hqr`), each
/// right eigenvector by back-substitution on `T` and each left one by
/// forward substitution, mapped by `Q` (`linalg::eigvec`). Above it,
/// faer 0.24's `evd_real` (sequential), whose right vectors are checked by
/// their residual on `A`. Where a check fails (repeated eigenvalues), that
/// eigenvalue's right vector comes from two steps of inverse iteration on
/// `A - sigma I` instead, and `W = V^-1` by LU. Errors: a non-square matrix
/// ([`LinalgError::DimensionMismatch`]), non-finite entries, no convergence,
/// and `cond(V) > 1e10` ([`LinalgError::Defective`]).
///
/// Each thread keeps one [`EigenWorkspace`], so repeated calls (a sweep)
/// allocate only the returned [`Eigen`].
pub fn eigen(a: &DMatrix<f64>) -> Result<Eigen, LinalgError> {
    let mut out = Eigen::default();
    WORKSPACE.with(|ws| match ws.try_borrow_mut() {
        Ok(mut ws) => ws.eigen_into(a, &mut out),
        // (not reachable: eigen does not call itself; a fresh one is safe)
        Err(_) => EigenWorkspace::new().eigen_into(a, &mut out),
    })?;
    Ok(out)
}

/// Scale to unit 2-norm with the largest entry real positive; false if the
/// vector is zero or not finite.
fn normalize(x: &mut DVector<Complex<f64>>) -> bool {
    let nrm = x.norm();
    if !(nrm.is_finite() && nrm > 0.0) {
        return false;
    }
    let mut kmax = 0;
    let mut max = -1.0;
    for (i, v) in x.iter().enumerate() {
        if v.norm_sqr() > max {
            (kmax, max) = (i, v.norm_sqr());
        }
    }
    let phase = x[kmax] / max.sqrt();
    *x /= phase * nrm;
    true
}

/// `||M v - lambda v||` for real `M`.
fn residual(a: &DMatrix<f64>, v: &DVector<Complex<f64>>, lam: Complex<f64>) -> f64 {
    let mut r = v * (-lam);
    for (j, vj) in v.iter().enumerate() {
        for (ri, aij) in r.iter_mut().zip(a.column(j).iter()) {
            *ri += vj * *aij;
        }
    }
    r.norm()
}

/// Unit right eigenvector for eigenvalue `z`, largest entry real positive.
fn inverse_iteration(
    a: &DMatrix<f64>,
    z: Complex<f64>,
    scale: f64,
    seed: usize,
) -> Result<DVector<Complex<f64>>, LinalgError> {
    let n = a.nrows();
    let ac = a.map(|x| Complex::new(x, 0.0));
    // Real eigenvalues get a real shift (and so an exactly real eigenvector).
    // The shift is off by 10 eps ||A||: (A - sigma I) nonsingular in
    // floating point, and residuals at that level.
    let off = 10.0 * f64::EPSILON * scale;
    let im = if z.im == 0.0 { 0.0 } else { off };
    let shift = z + Complex::new(off, im);
    let mut m = ac.clone();
    for i in 0..n {
        m[(i, i)] -= shift;
    }
    let lu = m.lu();
    // A start vector unlikely to be orthogonal to any eigenvector, different
    // for each index `seed`, so that the copies of a semisimple repeated
    // eigenvalue get independent vectors of its eigenspace.
    let mut x = DVector::<Complex<f64>>::from_fn(n, |i, _| {
        Complex::new(0.5 + (1.3 * ((i + 1) * (seed + 1)) as f64).cos(), 0.0)
    });
    for _ in 0..2 {
        x = lu.solve(&x).ok_or(LinalgError::Defective {
            condition: f64::INFINITY,
        })?;
        if !normalize(&mut x) {
            return Err(LinalgError::Defective {
                condition: f64::INFINITY,
            });
        }
    }
    let resid = residual(a, &x, z);
    if resid.is_nan() || resid > 1e-8 * scale {
        return Err(LinalgError::NoConvergence);
    }
    Ok(x)
}

#[cfg(test)]
mod tests;
