//! Right and left eigenvectors from a real Schur form `A = Q T Q^T`, written
//! into an [`Eigen`] with its conventions (right vectors of unit 2-norm with
//! the largest entry real positive; left ones scaled to `w v = 1`).
//!
//! Right vectors of `T` by back-substitution and left ones by forward
//! substitution (the column-oriented substitutions of LAPACK's `dtrevc`, in
//! real arithmetic for real eigenvalues), both mapped by `Q`.
//!
//! **Checks.** A substituted vector's residual `(T - lambda I) y` is
//! round-off (a few `eps ||T|| ||y||`, far inside the `1e-8 ||T|| ||y||` the
//! decomposition promises) unless a pivot `t_ii - lambda` (or the
//! determinant of a 2x2 pivot block) is within `eps ||T||_F` (`eps^2
//! ||T||_F^2`) of zero, which happens only where two eigenvalues agree to
//! working precision; so the residual check on `T` (equal to that on `A`:
//! `Q` is orthogonal) reduces to checking the pivots and finiteness, done
//! during the substitution. A representative with a small pivot in its
//! right or left substitution, or with an overflowing vector, is flagged for
//! the fallback of [`super::eigen()`] (inverse iteration on `A`, `W = V^-1`),
//! which also gives repeated eigenvalues left vectors with `W V = I`.

use super::eigen::Eigen;
use super::hqr::SchurWork;
use nalgebra::{Complex, DMatrix};

/// One eigenvalue per real root and per conjugate pair (`Im > 0`), in Schur
/// order: `lam` of the scaled matrix, block start `p`, 2x2 block `two`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Rep {
    pub lam: Complex<f64>,
    pub p: usize,
    pub two: bool,
}

type Key = (f64, f64, f64);

/// Buffers for the vector stage (reused across calls).
#[derive(Debug, Clone, Default)]
pub(crate) struct VecWork {
    pub reps: Vec<Rep>,
    /// (key, representative, conjugate?) sorted into the output order.
    order: Vec<(Key, usize, bool)>,
    /// Output column of each representative and of its conjugate.
    pub pos: Vec<(usize, usize)>,
    /// Which representatives need the fallback.
    pub failed: Vec<bool>,
    /// T-space vector, right image `Q y`, left image `Q l` (re, im).
    yr: Vec<f64>,
    yi: Vec<f64>,
    pub vr: Vec<f64>,
    pub vi: Vec<f64>,
    wr: Vec<f64>,
    wi: Vec<f64>,
}

impl VecWork {
    fn resize(&mut self, n: usize) {
        for b in [
            &mut self.yr,
            &mut self.yi,
            &mut self.vr,
            &mut self.vi,
            &mut self.wr,
            &mut self.wi,
        ] {
            if b.len() != n {
                b.clear();
                b.resize(n, 0.0);
            }
        }
    }

    /// Representatives from eigenvalues `(wr, wi)` in Schur order (a pair
    /// occupies two consecutive slots) of a matrix scaled by `scale` (a
    /// power of 2), and the output order of the eigenvalues `lambda / scale`:
    /// by modulus, then real part, then `Im > 0` first (ties by Schur
    /// position). Writes `out.values`.
    pub fn order_values(&mut self, wr: &[f64], wi: &[f64], scale: f64, out: &mut Eigen) {
        let n = wr.len();
        self.reps.clear();
        let mut p = 0;
        while p < n {
            let two = wi[p] != 0.0 && p + 1 < n;
            self.reps.push(Rep {
                lam: Complex::new(wr[p], if two { wi[p].abs() } else { 0.0 }),
                p,
                two,
            });
            p += if two { 2 } else { 1 };
        }
        self.order.clear();
        // keys from the eigenvalues of the scaled matrix (`|lambda|^2` of
        // the unscaled one may overflow or underflow; a power-of-2 scale
        // keeps the order)
        let key = |z: Complex<f64>| (z.norm_sqr(), z.re, -z.im);
        // (sorted by representative, each pair's conjugate right after its
        // Im > 0 member: sorting the two members separately would put
        // exactly repeated pairs as lambda, lambda, conj, conj)
        for (j, r) in self.reps.iter().enumerate() {
            self.order.push((key(r.lam), j, false));
        }
        self.order.sort_unstable_by(|x, y| {
            x.0.partial_cmp(&y.0)
                .unwrap_or(std::cmp::Ordering::Equal)
                .then(x.1.cmp(&y.1))
        });
        let mut k = 0;
        while k < self.order.len() {
            let (key_k, j, _) = self.order[k];
            if self.reps[j].two {
                self.order.insert(k + 1, (key_k, j, true));
                k += 1;
            }
            k += 1;
        }
        self.pos.clear();
        self.pos.resize(self.reps.len(), (0, 0));
        out.values.clear();
        for (col, &(_, j, conj)) in self.order.iter().enumerate() {
            let lam = self.reps[j].lam / scale;
            if conj {
                self.pos[j].1 = col;
                out.values.push(lam.conj());
            } else {
                self.pos[j] = (col, col);
                out.values.push(lam);
            }
        }
        self.failed.clear();
        self.failed.resize(self.reps.len(), false);
    }
}

/// Shape `out` for an `n x n` problem, reusing its storage when it fits.
pub(crate) fn shape_output(out: &mut Eigen, n: usize) {
    // (one allocation for the values, not one per doubling)
    out.values.reserve(n.saturating_sub(out.values.len()));
    if out.right.shape() != (n, n) {
        out.right = DMatrix::zeros(n, n);
    }
    if out.left.shape() != (n, n) {
        out.left = DMatrix::zeros(n, n);
    }
}

/// Vectors of every representative from the Schur form in `sw` (of a
/// matrix with `||T||_F = tnorm`) into `out` (shaped, values ordered by
/// [`VecWork::order_values`]). Representatives whose right vectors fail the
/// checks (module docs) are flagged in `vw.failed`, their columns left to
/// the fallback; returns whether the fallback must run (`W = V^-1`).
pub(crate) fn schur_vectors(sw: &SchurWork, tnorm: f64, vw: &mut VecWork, out: &mut Eigen) -> bool {
    let n = sw.n;
    vw.resize(n);
    // (a zero matrix has tnorm = 0: every pivot is then perturbed)
    let tiny = f64::EPSILON * tnorm.max(f64::MIN_POSITIVE);
    let mut fallback = false;
    for j in 0..vw.reps.len() {
        let rep = vw.reps[j];
        let cplx = rep.lam.im != 0.0;
        let end = rep.p + if rep.two { 2 } else { 1 };
        let right = if cplx {
            right_complex(sw, rep, tiny, &mut vw.yr, &mut vw.yi)
        } else {
            right_real(sw, rep, tiny, &mut vw.yr)
        };
        fallback |= right.guarded;
        let (yr, yi) = (&vw.yr, &vw.yi);
        map_q(&sw.z, n, 0..end, yr, yi, cplx, &mut vw.vr, &mut vw.vi);
        let Some(f) = right
            .ok
            .then(|| write_right(out, vw.pos[j], cplx, &vw.vr, &vw.vi))
            .flatten()
        else {
            vw.failed[j] = true;
            fallback = true;
            continue;
        };
        let left = if cplx {
            left_complex(sw, rep, tiny, &mut vw.yr, &mut vw.yi)
        } else {
            left_real(sw, rep, tiny, &mut vw.yr)
        };
        fallback |= left.guarded;
        let (yr, yi) = (&vw.yr, &vw.yi);
        map_q(&sw.z, n, rep.p..n, yr, yi, cplx, &mut vw.wr, &mut vw.wi);
        // (a left vector that cannot be scaled is replaced with the rest
        // by V^-1 in the fallback)
        let wr = (&vw.wr, &vw.wi);
        if !(left.ok && write_left(out, vw.pos[j], cplx, f, &vw.vr, &vw.vi, wr.0, wr.1)) {
            fallback = true;
        }
    }
    fallback
}

/// Outcome of one substitution: `ok` (finite, and for right vectors the
/// residual check passed), `guarded` (a pivot was perturbed).
#[derive(Debug, Clone, Copy)]
struct Subst {
    ok: bool,
    guarded: bool,
}

/// The normalizer `f = ||v|| v_k / |v_k|` (`k` the largest entry) of
/// `v = vr + i vi`; `None` if `v` is zero or not finite.
fn normalizer(vr: &[f64], vi: &[f64], cplx: bool) -> Option<Complex<f64>> {
    let (mut nrm2, mut kmax, mut max) = (0.0, 0, -1.0);
    for k in 0..vr.len() {
        let x = if cplx {
            vr[k] * vr[k] + vi[k] * vi[k]
        } else {
            vr[k] * vr[k]
        };
        nrm2 += x;
        if x > max {
            (kmax, max) = (k, x);
        }
    }
    if !(nrm2 > 0.0 && nrm2.is_finite()) {
        return None;
    }
    let vmax = Complex::new(vr[kmax], if cplx { vi[kmax] } else { 0.0 });
    Some(vmax / max.sqrt() * nrm2.sqrt())
}

/// Write the right vector `v / f` (unit norm, largest entry real positive)
/// into column `pos.0` (and its conjugate into `pos.1` if `cplx`); returns
/// `f`, or `None` if `v` is zero or not finite.
pub(crate) fn write_right(
    out: &mut Eigen,
    pos: (usize, usize),
    cplx: bool,
    vr: &[f64],
    vi: &[f64],
) -> Option<Complex<f64>> {
    let n = vr.len();
    let f = normalizer(vr, vi, cplx)?;
    let finv = f.inv();
    let (c0, c1) = pos;
    let data = out.right.as_mut_slice();
    for k in 0..n {
        let v = Complex::new(vr[k], if cplx { vi[k] } else { 0.0 }) * finv;
        data[c0 * n + k] = v;
        if cplx {
            data[c1 * n + k] = v.conj();
        }
    }
    Some(f)
}

/// Write the left vector `w / (w v / f)` (so that `w (v / f) = 1`) into row
/// `pos.0` (and its conjugate into `pos.1`); false if `w v` is zero or not
/// finite.
#[allow(clippy::too_many_arguments)]
pub(crate) fn write_left(
    out: &mut Eigen,
    pos: (usize, usize),
    cplx: bool,
    f: Complex<f64>,
    vr: &[f64],
    vi: &[f64],
    wr: &[f64],
    wi: &[f64],
) -> bool {
    let n = vr.len();
    let mut wv = Complex::new(0.0, 0.0);
    for k in 0..n {
        let w = Complex::new(wr[k], if cplx { wi[k] } else { 0.0 });
        wv += w * Complex::new(vr[k], if cplx { vi[k] } else { 0.0 });
    }
    let wv = wv / f;
    if !(wv.norm_sqr() > 0.0 && wv.norm_sqr().is_finite()) {
        return false;
    }
    let s = wv.inv();
    let (c0, c1) = pos;
    for k in 0..n {
        let w = Complex::new(wr[k], if cplx { wi[k] } else { 0.0 }) * s;
        out.left[(c0, k)] = w;
        if cplx {
            out.left[(c1, k)] = w.conj();
        }
    }
    true
}

/// `out = Q[:, cols] y[cols]` (and the imaginary part if `cplx`).
#[allow(clippy::too_many_arguments)]
fn map_q(
    q: &[f64],
    n: usize,
    cols: std::ops::Range<usize>,
    yr: &[f64],
    yi: &[f64],
    cplx: bool,
    outr: &mut [f64],
    outi: &mut [f64],
) {
    outr.fill(0.0);
    if cplx {
        outi.fill(0.0);
        for j in cols {
            let (a, b) = (yr[j], yi[j]);
            let qj = &q[j * n..(j + 1) * n];
            for ((x, y), &qk) in outr.iter_mut().zip(outi.iter_mut()).zip(qj) {
                *x += a * qk;
                *y += b * qk;
            }
        }
    } else {
        for j in cols {
            let a = yr[j];
            let qj = &q[j * n..(j + 1) * n];
            for (x, &qk) in outr.iter_mut().zip(qj) {
                *x += a * qk;
            }
        }
    }
}

/// Is the 2x2 block of `T` starting at row `r` (rows `r, r+1`) a pair?
#[inline(always)]
fn pair_at(h: &[f64], n: usize, r: usize) -> bool {
    r + 1 < n && h[r + 1 + r * n] != 0.0
}

/// Right vector of `T` for a real eigenvalue (block at `p` is 1x1), real
/// arithmetic, with the residual check of the module docs.
fn right_real(sw: &SchurWork, rep: Rep, tiny: f64, y: &mut [f64]) -> Subst {
    let (n, t) = (sw.n, &sw.h[..]);
    let lam = rep.lam.re;
    let p = rep.p;
    y.fill(0.0);
    y[p] = 1.0;
    // rhs in y[0..p]: -T[0..p, p]
    for (yi, &tip) in y[..p].iter_mut().zip(&t[p * n..p * n + p]) {
        *yi = -tip;
    }
    let (mut res, mut guarded) = (0.0, false);
    let mut r = p;
    while r > 0 {
        if r >= 2 && pair_at(t, n, r - 2) {
            let (i0, i1) = (r - 2, r - 1);
            let m00 = t[i0 + i0 * n] - lam;
            let m01 = t[i0 + i1 * n];
            let m10 = t[i1 + i0 * n];
            let m11 = t[i1 + i1 * n] - lam;
            let (b0, b1) = (y[i0], y[i1]);
            let det = m00 * m11 - m01 * m10;
            let g = if det.abs() < tiny * tiny {
                guarded = true;
                tiny * tiny
            } else {
                det
            };
            let x0 = (b0 * m11 - m01 * b1) / g;
            let x1 = (m00 * b1 - m10 * b0) / g;
            if g != det {
                let (r0, r1) = (m00 * x0 + m01 * x1 - b0, m10 * x0 + m11 * x1 - b1);
                res += r0 * r0 + r1 * r1;
            }
            y[i0] = x0;
            y[i1] = x1;
            let (c0, c1) = (&t[i0 * n..i0 * n + i0], &t[i1 * n..i1 * n + i0]);
            for ((yk, a), b) in y[..i0].iter_mut().zip(c0).zip(c1) {
                *yk -= x0 * a + x1 * b;
            }
            r -= 2;
        } else {
            let i = r - 1;
            let d = t[i + i * n] - lam;
            let g = if d.abs() < tiny {
                guarded = true;
                tiny
            } else {
                d
            };
            let x = y[i] / g;
            res += ((d - g) * x) * ((d - g) * x);
            y[i] = x;
            for (yk, a) in y[..i].iter_mut().zip(&t[i * n..i * n + i]) {
                *yk -= x * a;
            }
            r -= 1;
        }
    }
    let ynorm: f64 = y.iter().map(|x| x * x).sum();
    let tnorm = tiny / f64::EPSILON;
    Subst {
        ok: ynorm.is_finite() && ynorm > 0.0 && res <= 1e-16 * tnorm * tnorm * ynorm,
        guarded,
    }
}

#[inline(always)]
fn cmul(a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
    (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0)
}

/// `a / b` (`b` is a pivot of the scaled `T`, bounded away from 0 and
/// infinity: no rescaling needed).
#[inline(always)]
fn cdiv(a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
    let r = 1.0 / (b.0 * b.0 + b.1 * b.1);
    cmul(a, (b.0 * r, -b.1 * r))
}

/// Right vector of `T` for the complex eigenvalue of the 2x2 block at `p`.
fn right_complex(sw: &SchurWork, rep: Rep, tiny: f64, yr: &mut [f64], yi: &mut [f64]) -> Subst {
    let (n, t) = (sw.n, &sw.h[..]);
    let (lr, li) = (rep.lam.re, rep.lam.im);
    let p = rep.p;
    yr.fill(0.0);
    yi.fill(0.0);
    // null vector of [a b; c a] - (a + i w) I: (b, i w) or (i w, c)
    let (b, c) = (t[p + (p + 1) * n], t[p + 1 + p * n]);
    if b.abs() >= c.abs() {
        (yr[p], yi[p + 1]) = (b, li);
    } else {
        (yi[p], yr[p + 1]) = (li, c);
    }
    let (ya, yb) = ((yr[p], yi[p]), (yr[p + 1], yi[p + 1]));
    {
        let (c0, c1) = (&t[p * n..p * n + p], &t[(p + 1) * n..(p + 1) * n + p]);
        for k in 0..p {
            yr[k] = -(ya.0 * c0[k] + yb.0 * c1[k]);
            yi[k] = -(ya.1 * c0[k] + yb.1 * c1[k]);
        }
    }
    let tiny2 = tiny * tiny;
    let (mut res, mut guarded) = (0.0, false);
    let mut r = p;
    while r > 0 {
        if r >= 2 && pair_at(t, n, r - 2) {
            let (i0, i1) = (r - 2, r - 1);
            let m00 = (t[i0 + i0 * n] - lr, -li);
            let m01 = t[i0 + i1 * n];
            let m10 = t[i1 + i0 * n];
            let m11 = (t[i1 + i1 * n] - lr, -li);
            let (b0, b1) = ((yr[i0], yi[i0]), (yr[i1], yi[i1]));
            let mm = cmul(m00, m11);
            let det = (mm.0 - m01 * m10, mm.1);
            let g = if det.0 * det.0 + det.1 * det.1 < tiny2 * tiny2 {
                guarded = true;
                (tiny2, 0.0)
            } else {
                det
            };
            let n0 = cmul(b0, m11);
            let x0 = cdiv((n0.0 - m01 * b1.0, n0.1 - m01 * b1.1), g);
            let n1 = cmul(m00, b1);
            let x1 = cdiv((n1.0 - m10 * b0.0, n1.1 - m10 * b0.1), g);
            if g != det {
                let a0 = cmul(m00, x0);
                let a1 = cmul(m11, x1);
                let r0 = (a0.0 + m01 * x1.0 - b0.0, a0.1 + m01 * x1.1 - b0.1);
                let r1 = (m10 * x0.0 + a1.0 - b1.0, m10 * x0.1 + a1.1 - b1.1);
                res += r0.0 * r0.0 + r0.1 * r0.1 + r1.0 * r1.0 + r1.1 * r1.1;
            }
            (yr[i0], yi[i0]) = x0;
            (yr[i1], yi[i1]) = x1;
            let (c0, c1) = (&t[i0 * n..i0 * n + i0], &t[i1 * n..i1 * n + i0]);
            for k in 0..i0 {
                yr[k] -= x0.0 * c0[k] + x1.0 * c1[k];
                yi[k] -= x0.1 * c0[k] + x1.1 * c1[k];
            }
            r -= 2;
        } else {
            let i = r - 1;
            let d = (t[i + i * n] - lr, -li);
            let g = if d.0 * d.0 + d.1 * d.1 < tiny2 {
                guarded = true;
                (tiny, 0.0)
            } else {
                d
            };
            let x = cdiv((yr[i], yi[i]), g);
            if g != d {
                let e = cmul((d.0 - g.0, d.1 - g.1), x);
                res += e.0 * e.0 + e.1 * e.1;
            }
            (yr[i], yi[i]) = x;
            let c = &t[i * n..i * n + i];
            for k in 0..i {
                yr[k] -= x.0 * c[k];
                yi[k] -= x.1 * c[k];
            }
            r -= 1;
        }
    }
    let ynorm: f64 = yr.iter().zip(yi.iter()).map(|(a, b)| a * a + b * b).sum();
    let tnorm = tiny / f64::EPSILON;
    Subst {
        ok: ynorm.is_finite() && ynorm > 0.0 && res <= 1e-16 * tnorm * tnorm * ynorm,
        guarded,
    }
}

/// Left vector `l` (`l^T T = lambda l^T`) for a real eigenvalue: forward
/// substitution on `T^T`, small pivots perturbed.
fn left_real(sw: &SchurWork, rep: Rep, tiny: f64, l: &mut [f64]) -> Subst {
    let (n, t) = (sw.n, &sw.h[..]);
    let lam = rep.lam.re;
    let p = rep.p;
    l.fill(0.0);
    l[p] = 1.0;
    let dot = |l: &[f64], i: usize| -> f64 { super::hqr::dot(&t[i * n + p..i * n + i], &l[p..i]) };
    let mut guarded = false;
    let mut i = p + 1;
    while i < n {
        if pair_at(t, n, i) {
            let (b0, b1) = (-dot(l, i), -dot(l, i + 1));
            let m00 = t[i + i * n] - lam;
            let m01 = t[i + 1 + i * n];
            let m10 = t[i + (i + 1) * n];
            let m11 = t[i + 1 + (i + 1) * n] - lam;
            let mut det = m00 * m11 - m01 * m10;
            if det.abs() < tiny * tiny {
                (det, guarded) = (tiny * tiny, true);
            }
            l[i] = (b0 * m11 - m01 * b1) / det;
            l[i + 1] = (m00 * b1 - m10 * b0) / det;
            i += 2;
        } else {
            let mut d = t[i + i * n] - lam;
            if d.abs() < tiny {
                (d, guarded) = (tiny, true);
            }
            l[i] = -dot(l, i) / d;
            i += 1;
        }
    }
    Subst {
        ok: l.iter().all(|x| x.is_finite()),
        guarded,
    }
}

/// Left vector for the complex eigenvalue of the 2x2 block at `p`.
fn left_complex(sw: &SchurWork, rep: Rep, tiny: f64, lr_: &mut [f64], li_: &mut [f64]) -> Subst {
    let (n, t) = (sw.n, &sw.h[..]);
    let (lr, li) = (rep.lam.re, rep.lam.im);
    let p = rep.p;
    lr_.fill(0.0);
    li_.fill(0.0);
    // left null vector of [a b; c a] - (a + i w) I: (c, i w) or (i w, b)
    let (b, c) = (t[p + (p + 1) * n], t[p + 1 + p * n]);
    if c.abs() >= b.abs() {
        (lr_[p], li_[p + 1]) = (c, li);
    } else {
        (li_[p], lr_[p + 1]) = (li, b);
    }
    let dot = |xr: &[f64], xi: &[f64], i: usize| -> (f64, f64) {
        let col = &t[i * n + p..i * n + i];
        let (re, im) = (
            super::hqr::dot(col, &xr[p..i]),
            super::hqr::dot(col, &xi[p..i]),
        );
        (-re, -im)
    };
    let tiny2 = tiny * tiny;
    let mut guarded = false;
    let mut i = p + 2;
    while i < n {
        if pair_at(t, n, i) {
            let (b0, b1) = (dot(lr_, li_, i), dot(lr_, li_, i + 1));
            let m00 = (t[i + i * n] - lr, -li);
            let m01 = t[i + 1 + i * n];
            let m10 = t[i + (i + 1) * n];
            let m11 = (t[i + 1 + (i + 1) * n] - lr, -li);
            let mm = cmul(m00, m11);
            let mut det = (mm.0 - m01 * m10, mm.1);
            if det.0 * det.0 + det.1 * det.1 < tiny2 * tiny2 {
                (det, guarded) = ((tiny2, 0.0), true);
            }
            let n0 = cmul(b0, m11);
            let x0 = cdiv((n0.0 - m01 * b1.0, n0.1 - m01 * b1.1), det);
            let n1 = cmul(m00, b1);
            let x1 = cdiv((n1.0 - m10 * b0.0, n1.1 - m10 * b0.1), det);
            (lr_[i], li_[i]) = x0;
            (lr_[i + 1], li_[i + 1]) = x1;
            i += 2;
        } else {
            let mut d = (t[i + i * n] - lr, -li);
            if d.0 * d.0 + d.1 * d.1 < tiny2 {
                (d, guarded) = ((tiny, 0.0), true);
            }
            let x = cdiv(dot(lr_, li_, i), d);
            (lr_[i], li_[i]) = x;
            i += 1;
        }
    }
    Subst {
        ok: lr_.iter().chain(li_.iter()).all(|x| x.is_finite()),
        guarded,
    }
}
