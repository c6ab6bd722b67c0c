//! The large-matrix path of [`super::eigen()`]: faer 0.24's `evd_real`
//! (Hessenberg reduction, multishift QR with aggressive early deflation,
//! blocked eigenvectors from the Schur form), run sequentially
//! (`faer::Par::Seq`: faer's default would start rayon's global pool, and
//! the sweep already runs one decomposition per core), with its right
//! vectors checked by their residual on `A` and the result written in the
//! conventions of [`Eigen`].

use super::eigen::{Eigen, LinalgError};
use super::eigvec::{write_left, write_right, VecWork};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd;
use faer::{Mat, Par};
use nalgebra::DMatrix;

/// faer's buffers, kept for the next call of the same size.
#[derive(Default)]
pub(crate) struct FaerWork {
    inner: Option<Buffers>,
}

impl std::fmt::Debug for FaerWork {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "FaerWork(n = {:?})", self.inner.as_ref().map(|b| b.n))
    }
}

struct Buffers {
    n: usize,
    mem: MemBuffer,
    a: Mat<f64>,
    ur: Mat<f64>,
    ul: Mat<f64>,
    av: Mat<f64>,
    wr: Vec<f64>,
    wi: Vec<f64>,
    buf: [Vec<f64>; 4],
}

impl Buffers {
    fn new(n: usize) -> Self {
        let req = evd::evd_scratch::<f64>(
            n,
            evd::ComputeEigenvectors::Yes,
            evd::ComputeEigenvectors::Yes,
            Par::Seq,
            Default::default(),
        );
        Buffers {
            n,
            mem: MemBuffer::new(req),
            a: Mat::zeros(n, n),
            ur: Mat::zeros(n, n),
            ul: Mat::zeros(n, n),
            av: Mat::zeros(n, n),
            wr: vec![0.0; n],
            wi: vec![0.0; n],
            buf: std::array::from_fn(|_| vec![0.0; n]),
        }
    }
}

impl FaerWork {
    /// Decompose `a` (square, finite, `n >= 1`, Frobenius norm `anorm`) into
    /// `out` (shaped); flags representatives whose right vector fails the
    /// residual check `||A v - lambda v|| <= 1e-8 ||A||_F ||v||` (as the
    /// small kernel's) in `vw.failed`, and returns whether any did.
    pub fn decompose(
        &mut self,
        a: &DMatrix<f64>,
        anorm: f64,
        vw: &mut VecWork,
        out: &mut Eigen,
    ) -> Result<bool, LinalgError> {
        let n = a.nrows();
        if self.inner.as_ref().is_none_or(|b| b.n != n) {
            self.inner = Some(Buffers::new(n));
        }
        let Some(w) = self.inner.as_mut() else {
            return Err(LinalgError::NoConvergence); // (set just above)
        };
        for j in 0..n {
            for i in 0..n {
                w.a[(i, j)] = a[(i, j)];
            }
        }
        let mut s_re = faer::diag::Diag::<f64>::zeros(n);
        let mut s_im = faer::diag::Diag::<f64>::zeros(n);
        evd::evd_real(
            w.a.as_ref(),
            s_re.as_mut(),
            s_im.as_mut(),
            Some(w.ul.as_mut()),
            Some(w.ur.as_mut()),
            Par::Seq,
            MemStack::new(&mut w.mem),
            Default::default(),
        )
        .map_err(|_| LinalgError::NoConvergence)?;
        // faer stores a pair (lambda, conj lambda) in two consecutive
        // slots, the vector of the first as (Re, Im) columns; make the
        // first the one with Im > 0.
        let mut j = 0;
        while j < n {
            let im = s_im[j];
            w.wr[j] = s_re[j];
            w.wi[j] = im;
            if im != 0.0 && j + 1 < n {
                w.wr[j + 1] = s_re[j + 1];
                w.wi[j + 1] = -im.abs();
                w.wi[j] = im.abs();
                if im < 0.0 {
                    for i in 0..n {
                        w.ur[(i, j + 1)] = -w.ur[(i, j + 1)];
                        w.ul[(i, j + 1)] = -w.ul[(i, j + 1)];
                    }
                }
                j += 2;
            } else {
                w.wi[j] = 0.0;
                j += 1;
            }
        }
        vw.order_values(&w.wr, &w.wi, 1.0, out);
        faer::linalg::matmul::matmul(
            w.av.as_mut(),
            faer::Accum::Replace,
            w.a.as_ref(),
            w.ur.as_ref(),
            1.0,
            Par::Seq,
        );
        let mut any_failed = false;
        let [vr, vi, wr, wi] = &mut w.buf;
        for (r, rep) in vw.reps.iter().enumerate() {
            let p = rep.p;
            let (lr, li) = (rep.lam.re, rep.lam.im);
            let (mut res, mut vn) = (0.0, 0.0);
            for i in 0..n {
                let (x, y) = (w.ur[(i, p)], if rep.two { w.ur[(i, p + 1)] } else { 0.0 });
                let ax = w.av[(i, p)];
                let ay = if rep.two { w.av[(i, p + 1)] } else { 0.0 };
                let (rr, ri) = (ax - lr * x + li * y, ay - lr * y - li * x);
                res += rr * rr + ri * ri;
                vn += x * x + y * y;
                vr[i] = x;
                vi[i] = y;
                // faer's left vectors u satisfy u^H A = lambda u^H: w = conj(u)
                wr[i] = w.ul[(i, p)];
                wi[i] = if rep.two { -w.ul[(i, p + 1)] } else { 0.0 };
            }
            let ok = vn.is_finite() && vn > 0.0 && res <= 1e-16 * anorm * anorm * vn;
            match ok
                .then(|| write_right(out, vw.pos[r], rep.two, vr, vi))
                .flatten()
            {
                Some(f) => {
                    if !write_left(out, vw.pos[r], rep.two, f, vr, vi, wr, wi) {
                        any_failed = true; // (W = V^-1 in the fallback)
                    }
                }
                None => {
                    vw.failed[r] = true;
                    any_failed = true;
                }
            }
        }
        Ok(any_failed)
    }
}
