//! Real Schur decomposition `A = Q T Q^T` of a small dense matrix: Householder
//! reduction to upper Hessenberg form, then the Francis implicit double-shift
//! QR iteration, with the orthogonal factor accumulated.
//!
//! Algorithms: G. H. Golub and C. F. Van Loan, *Matrix Computations*, 4th ed.,
//! Johns Hopkins 2013: Householder vectors (Alg. 5.1.1), backward
//! accumulation of the orthogonal factor (Sec. 5.1.6), Hessenberg reduction
//! (Alg. 7.4.2), the Francis double-shift step (Alg. 7.5.1) and the QR
//! algorithm with deflation (Alg. 7.5.2). Details from LAPACK's `dlahqr`
//! (the small-matrix QR of LAPACK 3.x, which is what NumPy runs below 75
//! states): the deflation criterion of M. Ahues and F. Tisseur ("A new
//! deflation criterion for the QR algorithm", LAPACK Working Note 122, 1997),
//! exceptional ("ad hoc") shifts every 10 iterations without deflation,
//! starting the bulge below two consecutive small subdiagonal entries, both
//! shifts set to the real eigenvalue of the trailing 2x2 block closer to its
//! last diagonal entry, and the standardization of converged 2x2 blocks
//! (`dlanv2`: complex pairs as `[a b; c a]` with `b c < 0`, real pairs split).
//!
//! Everything runs in the buffers of a [`SchurWork`]: no allocation once the
//! workspace has the size. Storage is column-major, `h[i + j n]`. The QR
//! iteration itself is in [`francis`].

mod francis;
use francis::francis_qr;

/// Buffers of the Schur decomposition of an `n x n` matrix.
#[derive(Debug, Clone, Default)]
pub(crate) struct SchurWork {
    pub n: usize,
    /// `T` (upper quasi-triangular) on return.
    pub h: Vec<f64>,
    /// `Q` on return.
    pub z: Vec<f64>,
    /// Eigenvalues in Schur order: real and imaginary parts.
    pub wr: Vec<f64>,
    pub wi: Vec<f64>,
    /// Householder scalars of the Hessenberg reduction; an n-vector.
    tau: Vec<f64>,
    tmp: Vec<f64>,
}

/// The QR iteration did not converge.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct NoConvergence;

impl SchurWork {
    /// Size the buffers for `n`, keeping their capacity: a workspace that
    /// alternates between sizes (rigid 4, elastic 10, SEA 4 states in one
    /// analysis) allocates only for the largest. (Every buffer is fully
    /// overwritten before it is read: `h` by `compute`, `z` by `form_q`,
    /// `tau` by `hessenberg`, `tmp`, `wr`, `wi` entry by entry.)
    fn resize(&mut self, n: usize) {
        self.n = n;
        for (b, len) in [
            (&mut self.h, n * n),
            (&mut self.z, n * n),
            (&mut self.wr, n),
            (&mut self.wi, n),
            (&mut self.tau, n),
            (&mut self.tmp, n),
        ] {
            if b.len() != len {
                b.clear();
                b.resize(len, 0.0);
            }
        }
    }

    /// Real Schur form of `scale * a` (column-major `n x n`, finite) into
    /// `h` (T) and `z` (Q), eigenvalues into `wr`, `wi` (both of `scale * a`).
    pub fn compute(&mut self, a: &[f64], n: usize, scale: f64) -> Result<(), NoConvergence> {
        self.resize(n);
        for (h, &x) in self.h.iter_mut().zip(a) {
            *h = x * scale;
        }
        if n == 0 {
            return Ok(());
        }
        hessenberg(n, &mut self.h, &mut self.tau, &mut self.tmp);
        form_q(n, &self.h, &self.tau, &mut self.z);
        // Below the subdiagonal: the Householder vectors, now used.
        for j in 0..n {
            for i in j + 2..n {
                self.h[i + j * n] = 0.0;
            }
        }
        francis_qr(n, &mut self.h, &mut self.z, &mut self.wr, &mut self.wi)
    }
}

/// `sum a_i b_i` with four partial sums (a strictly sequential sum is
/// latency-bound and cannot be vectorized).
#[inline(always)]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    let mut s = (acc[0] + acc[2]) + (acc[1] + acc[3]);
    for (x, y) in ra.iter().zip(rb) {
        s += x * y;
    }
    s
}

/// Householder reduction to upper Hessenberg form (GVL Alg. 7.4.2), in
/// place; reflector `k` has `v = [1; h[k+2.., k]]` and scalar `tau[k]`.
fn hessenberg(n: usize, h: &mut [f64], tau: &mut [f64], w: &mut [f64]) {
    tau.fill(0.0);
    for k in 0..n.saturating_sub(2) {
        let col = &mut h[k * n + k + 1..(k + 1) * n];
        // GVL Alg. 5.1.1 on x / max|x| (scale-free v and tau, no overflow)
        let xmax = col.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        if xmax == 0.0 {
            continue;
        }
        let inv = 1.0 / xmax;
        let alpha = col[0] * inv;
        let sigma: f64 = col[1..].iter().map(|x| (x * inv) * (x * inv)).sum();
        if sigma == 0.0 {
            continue;
        }
        let mu = (alpha * alpha + sigma).sqrt();
        let v0 = if alpha <= 0.0 {
            alpha - mu
        } else {
            -sigma / (alpha + mu)
        };
        let t = 2.0 * v0 * v0 / (sigma + v0 * v0);
        let vscale = inv / v0;
        for x in col[1..].iter_mut() {
            *x *= vscale;
        }
        col[0] = mu * xmax;
        tau[k] = t;
        let (head, tail) = h.split_at_mut((k + 1) * n);
        let v = &head[k * n + k + 2..(k + 1) * n];
        // left: rows k+1.., columns k+1..
        for cj in tail.chunks_exact_mut(n) {
            let c = &mut cj[k + 1..];
            let s = t * (c[0] + dot(v, &c[1..]));
            c[0] -= s;
            for (x, vi) in c[1..].iter_mut().zip(v) {
                *x -= s * vi;
            }
        }
        // right: all rows, columns k+1..: w = H v, H -= t w v^T
        w.copy_from_slice(&tail[..n]);
        for (cj, vi) in tail.chunks_exact(n).skip(1).zip(v) {
            for (wr, x) in w.iter_mut().zip(cj) {
                *wr += vi * x;
            }
        }
        for (wr, x) in w.iter().zip(tail[..n].iter_mut()) {
            *x -= t * wr;
        }
        for (cj, vi) in tail.chunks_exact_mut(n).skip(1).zip(v) {
            let s = t * vi;
            for (x, wr) in cj.iter_mut().zip(w.iter()) {
                *x -= s * wr;
            }
        }
    }
}

/// `Q = H_0 H_1 ... H_{n-3}` by backward accumulation (GVL Sec. 5.1.6).
fn form_q(n: usize, h: &[f64], tau: &[f64], z: &mut [f64]) {
    z.fill(0.0);
    for i in 0..n {
        z[i + i * n] = 1.0;
    }
    for k in (0..n.saturating_sub(2)).rev() {
        let t = tau[k];
        if t == 0.0 {
            continue;
        }
        let v = &h[k * n + k + 2..(k + 1) * n];
        for cj in z.chunks_exact_mut(n).skip(k + 1) {
            let c = &mut cj[k + 1..];
            let s = t * (c[0] + dot(v, &c[1..]));
            c[0] -= s;
            for (x, vi) in c[1..].iter_mut().zip(v) {
                *x -= s * vi;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::Lcg;

    fn check_schur(a: &nalgebra::DMatrix<f64>) {
        let n = a.nrows();
        let mut w = SchurWork::default();
        w.compute(a.as_slice(), n, 1.0).expect("converges");
        let t = nalgebra::DMatrix::from_column_slice(n, n, &w.h);
        let q = nalgebra::DMatrix::from_column_slice(n, n, &w.z);
        // Q orthogonal, A = Q T Q^T, T quasi-triangular with standard blocks
        let scale = a.norm().max(1e-300);
        assert!(
            (q.transpose() * &q - nalgebra::DMatrix::identity(n, n)).norm() <= 1e-13 * n as f64
        );
        assert!((&q * &t * q.transpose() - a).norm() <= 1e-13 * n as f64 * scale);
        for j in 0..n {
            for i in j + 2..n {
                assert_eq!(t[(i, j)], 0.0);
            }
        }
        for p in 0..n.saturating_sub(1) {
            if t[(p + 1, p)] != 0.0 {
                assert_eq!(
                    t[(p, p)],
                    t[(p + 1, p + 1)],
                    "equal diagonal in a 2x2 block"
                );
                assert!(t[(p, p + 1)] * t[(p + 1, p)] < 0.0, "complex block");
                assert!(p + 2 >= n || t[(p + 2, p + 1)] == 0.0, "isolated blocks");
            }
        }
    }

    #[test]
    fn schur_of_random_matrices() {
        for n in 0..=30 {
            for seed in 0..4 {
                check_schur(&Lcg(77 * n as u64 + seed).mat(n, n));
            }
        }
    }
}
