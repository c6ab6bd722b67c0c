//! The Francis implicit double-shift QR iteration on an upper Hessenberg
//! matrix (G. H. Golub and C. F. Van Loan, *Matrix Computations*, 4th ed.,
//! Alg. 7.5.1 and 7.5.2, with the `dlahqr` refinements listed in
//! [`super`]'s docs), and the standardization of converged 2x2 blocks
//! (`dlanv2`). Column-major storage, `h[i + j n]`.

use super::NoConvergence;

/// Apply the reflector `I - t u u^T`, `u = [1, v1, v2]` (or `[1, v1]` if
/// `three` is false), to rows `k..` of columns `cols` of `h` (from the left).
#[inline(always)]
fn reflect_rows(h: &mut [f64], n: usize, k: usize, cols: std::ops::Range<usize>, r: Refl) {
    // (one bounds check per column: the rows as a fixed-size pattern)
    let span = &mut h[cols.start * n..cols.end * n];
    if r.three {
        for cj in span.chunks_exact_mut(n) {
            let [c0, c1, c2] = &mut cj[k..k + 3] else {
                continue;
            };
            let s = *c0 + r.v1 * *c1 + r.v2 * *c2;
            *c0 -= s * r.t;
            *c1 -= s * r.t1;
            *c2 -= s * r.t2;
        }
    } else {
        for cj in span.chunks_exact_mut(n) {
            let [c0, c1] = &mut cj[k..k + 2] else {
                continue;
            };
            let s = *c0 + r.v1 * *c1;
            *c0 -= s * r.t;
            *c1 -= s * r.t1;
        }
    }
}

/// Apply the reflector to columns `k..` of rows `rows` of the column-major
/// `m` (`n` rows per column), from the right.
#[inline(always)]
fn reflect_cols(m: &mut [f64], n: usize, k: usize, rows: std::ops::Range<usize>, r: Refl) {
    let (a, rest) = m[k * n..].split_at_mut(n);
    let (b, rest) = rest.split_at_mut(n);
    if r.three {
        let c = &mut rest[..n];
        for ((x, y), w) in a[rows.clone()]
            .iter_mut()
            .zip(b[rows.clone()].iter_mut())
            .zip(c[rows].iter_mut())
        {
            let s = *x + r.v1 * *y + r.v2 * *w;
            *x -= s * r.t;
            *y -= s * r.t1;
            *w -= s * r.t2;
        }
    } else {
        for (x, y) in a[rows.clone()].iter_mut().zip(b[rows].iter_mut()) {
            let s = *x + r.v1 * *y;
            *x -= s * r.t;
            *y -= s * r.t1;
        }
    }
}

/// A 2- or 3-element Householder reflector `I - t u u^T`, `u = [1, v1, v2]`;
/// `t1 = t v1`, `t2 = t v2`.
#[derive(Clone, Copy)]
struct Refl {
    three: bool,
    v1: f64,
    v2: f64,
    t: f64,
    t1: f64,
    t2: f64,
}

impl Refl {
    /// The reflector mapping `x = [x0, x1, x2]` (`x2` ignored unless
    /// `three`) to `[beta, 0, 0]`; returns it with `beta`, or `None` if
    /// `x1 = x2 = 0` (nothing to annihilate).
    #[inline(always)]
    fn new(x0: f64, x1: f64, x2: f64, three: bool) -> Option<(Refl, f64)> {
        let tail = if three { x1 * x1 + x2 * x2 } else { x1 * x1 };
        if tail == 0.0 {
            return None;
        }
        let norm = (x0 * x0 + tail).sqrt();
        let beta = if x0 >= 0.0 { -norm } else { norm };
        // t = (beta - x0) / beta and 1 / (x0 - beta) from one division
        // (the bulge chase is a chain of these: latency matters)
        let d = x0 - beta;
        let r = 1.0 / (beta * d);
        let t = -d * d * r;
        let inv = beta * r;
        let (v1, v2) = (x1 * inv, if three { x2 * inv } else { 0.0 });
        Some((
            Refl {
                three,
                v1,
                v2,
                t,
                t1: t * v1,
                t2: t * v2,
            },
            beta,
        ))
    }
}

/// Francis double-shift QR on the Hessenberg `h` (GVL Alg. 7.5.2, with the
/// `dlahqr` refinements in the module docs), updating the full `T` and `Q`.
pub(super) fn francis_qr(
    n: usize,
    h: &mut [f64],
    z: &mut [f64],
    wr: &mut [f64],
    wi: &mut [f64],
) -> Result<(), NoConvergence> {
    let ulp = f64::EPSILON;
    let safmin = f64::MIN_POSITIVE;
    let smlnum = safmin * (n as f64 / ulp);
    let itmax = 30 * n.max(10);
    let at = |h: &[f64], i: usize, j: usize| h[i + j * n];
    // Active block rows l..=i; everything below i has converged.
    let mut i = n as isize - 1;
    let mut kdefl = 0usize;
    while i >= 0 {
        let iu = i as usize;
        let mut l = 0usize;
        let mut converged = false;
        for _its in 0..=itmax {
            // Look for a single small subdiagonal entry (Ahues & Tisseur).
            let mut k = iu;
            while k > l {
                let hk = at(h, k, k - 1).abs();
                if hk <= smlnum {
                    break;
                }
                let mut tst = at(h, k - 1, k - 1).abs() + at(h, k, k).abs();
                if tst == 0.0 {
                    if k >= l + 2 {
                        tst += at(h, k - 1, k - 2).abs();
                    }
                    if k < iu {
                        tst += at(h, k + 1, k).abs();
                    }
                }
                if hk <= ulp * tst {
                    let hkk1 = at(h, k - 1, k).abs();
                    let ab = hk.max(hkk1);
                    let ba = hk.min(hkk1);
                    let d = (at(h, k - 1, k - 1) - at(h, k, k)).abs();
                    let hkk = at(h, k, k).abs();
                    let aa = hkk.max(d);
                    let bb = hkk.min(d);
                    let s = aa + ab;
                    if ba * (ab / s) <= smlnum.max(ulp * (bb * (aa / s))) {
                        break;
                    }
                }
                k -= 1;
            }
            l = k;
            if l > 0 {
                h[l + (l - 1) * n] = 0.0;
            }
            if l + 1 >= iu {
                converged = true;
                break;
            }
            kdefl += 1;
            // Shifts: the trailing 2x2 block, or an exceptional one.
            let (h11, h21, h12, h22);
            if kdefl % 20 == 0 {
                let s = at(h, iu, iu - 1).abs() + at(h, iu - 1, iu - 2).abs();
                h11 = 0.75 * s + at(h, iu, iu);
                h12 = -0.4375 * s;
                h21 = s;
                h22 = h11;
            } else if kdefl % 10 == 0 {
                let s = at(h, l + 1, l).abs() + at(h, l + 2, l + 1).abs();
                h11 = 0.75 * s + at(h, l, l);
                h12 = -0.4375 * s;
                h21 = s;
                h22 = h11;
            } else {
                h11 = at(h, iu - 1, iu - 1);
                h21 = at(h, iu, iu - 1);
                h12 = at(h, iu - 1, iu);
                h22 = at(h, iu, iu);
            }
            let (r1r, r1i, r2r, r2i) = shifts(h11, h12, h21, h22);
            // First column of (H - s1 I)(H - s2 I) at rows m..m+2, for the
            // largest m whose bulge does not disturb the subdiagonal above
            // (two consecutive small subdiagonal entries).
            // (Unscaled: the matrix is scaled to max |a_ij| ~ 1 and the
            // shifts are eigenvalues of 2x2 blocks of it, so the products
            // cannot overflow, and the test below is scale-invariant;
            // `dlahqr` divides by two scale factors per m.)
            let mut m = iu - 2;
            let (mut v0, mut v1, mut v2);
            loop {
                let hmm = at(h, m, m);
                let h21 = at(h, m + 1, m);
                v0 = h21 * at(h, m, m + 1) + (hmm - r1r) * (hmm - r2r) - r1i * r2i;
                v1 = h21 * (hmm + at(h, m + 1, m + 1) - r1r - r2r);
                v2 = h21 * at(h, m + 2, m + 1);
                if m == l {
                    break;
                }
                let h00 = at(h, m - 1, m - 1).abs();
                let lhs = at(h, m, m - 1).abs() * (v1.abs() + v2.abs());
                let rhs = ulp * v0.abs() * (h00 + hmm.abs() + at(h, m + 1, m + 1).abs());
                if lhs <= rhs {
                    break;
                }
                m -= 1;
            }
            let s = 1.0 / (v0.abs() + v1.abs() + v2.abs());
            (v0, v1, v2) = (v0 * s, v1 * s, v2 * s);
            // The double-shift sweep: chase the bulge from row m to iu.
            for k in m..iu {
                let three = k + 2 <= iu;
                let (x0, x1, x2) = if k == m {
                    (v0, v1, v2)
                } else {
                    let c = k - 1;
                    (
                        at(h, k, c),
                        at(h, k + 1, c),
                        if three { at(h, k + 2, c) } else { 0.0 },
                    )
                };
                let refl = Refl::new(x0, x1, x2, three);
                if k > m {
                    // the bulge column, annihilated (x1, x2 are exactly 0
                    // or, squared, below the underflow threshold)
                    let c = k - 1;
                    h[k + c * n] = refl.map_or(x0, |r| r.1);
                    h[k + 1 + c * n] = 0.0;
                    if three {
                        h[k + 2 + c * n] = 0.0;
                    }
                }
                let Some((r, _)) = refl else {
                    continue;
                };
                if k == m && m > l {
                    // (dlahqr: scale rather than negate H(k, k-1), which is
                    // correct also when the reflector's v1, v2 underflow)
                    h[k + (k - 1) * n] *= 1.0 - r.t;
                }
                reflect_rows(h, n, k, k..n, r);
                let last = (k + 3).min(iu);
                reflect_cols(h, n, k, 0..last + 1, r);
                reflect_cols(z, n, k, 0..n, r);
            }
        }
        if !converged {
            return Err(NoConvergence);
        }
        if l == iu {
            wr[iu] = at(h, iu, iu);
            wi[iu] = 0.0;
        } else {
            // l == iu - 1: a 2x2 block, standardized.
            let p = iu - 1;
            let (blk, rot) = standardize(at(h, p, p), at(h, p, iu), at(h, iu, p), at(h, iu, iu));
            h[p + p * n] = blk.a;
            h[p + iu * n] = blk.b;
            h[iu + p * n] = blk.c;
            h[iu + iu * n] = blk.d;
            if let Some((cs, sn)) = rot {
                rotate_rows(h, n, p, iu + 1..n, cs, sn);
                rotate_cols(h, n, p, 0..p, cs, sn);
                rotate_cols(z, n, p, 0..n, cs, sn);
            }
            wr[p] = blk.a;
            wr[iu] = blk.d;
            if blk.c == 0.0 {
                wi[p] = 0.0;
                wi[iu] = 0.0;
            } else {
                let w = blk.b.abs().sqrt() * blk.c.abs().sqrt();
                wi[p] = w;
                wi[iu] = -w;
            }
        }
        kdefl = 0;
        i = l as isize - 1;
    }
    Ok(())
}

/// The two shifts from the 2x2 block `[h11 h12; h21 h22]`: its complex
/// pair, or, for real eigenvalues, twice the one closer to `h22` (`dlahqr`).
fn shifts(h11: f64, h12: f64, h21: f64, h22: f64) -> (f64, f64, f64, f64) {
    let s = h11.abs() + h12.abs() + h21.abs() + h22.abs();
    if s == 0.0 {
        return (0.0, 0.0, 0.0, 0.0);
    }
    let (h11, h12, h21, h22) = (h11 / s, h12 / s, h21 / s, h22 / s);
    let tr = 0.5 * (h11 + h22);
    let det = (h11 - tr) * (h22 - tr) - h12 * h21;
    let rtdisc = det.abs().sqrt();
    if det >= 0.0 {
        (tr * s, rtdisc * s, tr * s, -rtdisc * s)
    } else {
        let (a, b) = (tr + rtdisc, tr - rtdisc);
        let r = if (a - h22).abs() <= (b - h22).abs() {
            a
        } else {
            b
        };
        (r * s, 0.0, r * s, 0.0)
    }
}

/// A standardized 2x2 block.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Block {
    pub a: f64,
    pub b: f64,
    pub c: f64,
    pub d: f64,
}

/// Rotation `R = [[cs, -sn], [sn, cs]]` with `R^T M R` standardized: upper
/// triangular (`c = 0`) for real eigenvalues, `[[a, b], [c, a]]` with
/// `b c < 0` for a complex pair (the form of LAPACK's `dlanv2`). `None`:
/// already standard.
pub(crate) fn standardize(a: f64, b: f64, c: f64, d: f64) -> (Block, Option<(f64, f64)>) {
    let eps = f64::EPSILON;
    if c == 0.0 {
        return (Block { a, b, c, d }, None);
    }
    if b == 0.0 {
        // swap the rows and columns: R = [[0, -1], [1, 0]]
        return (
            Block {
                a: d,
                b: -c,
                c: 0.0,
                d: a,
            },
            Some((0.0, 1.0)),
        );
    }
    if a == d && b.signum() != c.signum() {
        return (Block { a, b, c, d }, None);
    }
    let p = 0.5 * (a - d);
    let bcmax = b.abs().max(c.abs());
    let bcmis = b.abs().min(c.abs()) * b.signum() * c.signum();
    let scale = p.abs().max(bcmax);
    // discriminant (p^2 + b c) / scale, without overflow
    let disc = (p / scale) * p + (bcmax / scale) * bcmis;
    if disc >= 4.0 * eps {
        // Real eigenvalues: rotate onto the eigenvector (z, c) of
        // lambda_1 = d + z, z = p + sign(p) sqrt(p^2 + b c).
        let z = p + p.signum() * scale.sqrt() * disc.sqrt();
        // (plain sqrt: the matrix is scaled to max |a_ij| ~ 1)
        let tau = (z * z + c * c).sqrt();
        let (cs, sn) = (z / tau, c / tau);
        let l1 = d + z;
        let l2 = d - (bcmax / z) * bcmis;
        return (
            Block {
                a: l1,
                b: b - c,
                c: 0.0,
                d: l2,
            },
            Some((cs, sn)),
        );
    }
    // Complex or nearly equal real eigenvalues: equal diagonal entries by
    // the rotation with tan(2 theta) = -(a - d) / (b + c).
    let sigma = b + c;
    let rho = (sigma * sigma + (a - d) * (a - d)).sqrt();
    let cs = (0.5 * (1.0 + sigma.abs() / rho)).sqrt();
    let sn = -(p / (rho * cs)) * if sigma >= 0.0 { 1.0 } else { -1.0 };
    // [aa bb; cc dd] = M R, then R^T (M R)
    let (aa, bb) = (a * cs + b * sn, -a * sn + b * cs);
    let (cc, dd) = (c * cs + d * sn, -c * sn + d * cs);
    let a2 = aa * cs + cc * sn;
    let mut b2 = bb * cs + dd * sn;
    let mut c2 = -aa * sn + cc * cs;
    let d2 = -bb * sn + dd * cs;
    let mid = 0.5 * (a2 + d2);
    let (mut cs, mut sn) = (cs, sn);
    let (mut a3, mut d3) = (mid, mid);
    if c2 != 0.0 {
        if b2 != 0.0 {
            if b2.signum() == c2.signum() {
                // real after all: split with a second rotation
                let sab = b2.abs().sqrt();
                let sac = c2.abs().sqrt();
                let pp = sac * sab * c2.signum();
                let tau = 1.0 / (b2 + c2).abs().sqrt();
                a3 = mid + pp;
                d3 = mid - pp;
                b2 -= c2;
                c2 = 0.0;
                let cs1 = sab * tau;
                let sn1 = sac * tau;
                let t = cs * cs1 - sn * sn1;
                sn = cs * sn1 + sn * cs1;
                cs = t;
            }
        } else {
            b2 = -c2;
            c2 = 0.0;
            let t = cs;
            cs = -sn;
            sn = t;
        }
    }
    (
        Block {
            a: a3,
            b: b2,
            c: c2,
            d: d3,
        },
        Some((cs, sn)),
    )
}

/// Rows `p, p+1` of columns `cols` times `R^T`.
fn rotate_rows(h: &mut [f64], n: usize, p: usize, cols: std::ops::Range<usize>, cs: f64, sn: f64) {
    for j in cols {
        let (x, y) = (h[p + j * n], h[p + 1 + j * n]);
        h[p + j * n] = cs * x + sn * y;
        h[p + 1 + j * n] = -sn * x + cs * y;
    }
}

/// Columns `p, p+1` of rows `rows` times `R`.
fn rotate_cols(m: &mut [f64], n: usize, p: usize, rows: std::ops::Range<usize>, cs: f64, sn: f64) {
    let (a, b) = m[p * n..(p + 2) * n].split_at_mut(n);
    for (x, y) in a[rows.clone()].iter_mut().zip(b[rows].iter_mut()) {
        let (u, v) = (*x, *y);
        *x = cs * u + sn * v;
        *y = -sn * u + cs * v;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn standardized_blocks_are_similar() {
        // every branch of `standardize`: eigenvalues (trace, determinant)
        // preserved and R^T M R equal to the block
        let cases = [
            (1.0, 2.0, 0.0, 3.0),
            (1.0, 0.0, 2.0, 3.0),
            (1.0, -2.0, 3.0, 1.0),
            (4.0, 1.0, 2.0, -1.0),
            (1.0, 2.0, -3.0, 0.5),
            (1.0, 1e-20, 1e-20, 1.0),
            (0.0, 1.0, 1.0, 0.0),
            (2.0, 3.0, -3.0, 2.0 + 1e-17),
            (1e-3, 5.0, 5e-8, 1e-3),
        ];
        for (a, b, c, d) in cases {
            let (blk, rot) = standardize(a, b, c, d);
            let (cs, sn) = rot.unwrap_or((1.0, 0.0));
            let r = nalgebra::Matrix2::new(cs, -sn, sn, cs);
            let m = nalgebra::Matrix2::new(a, b, c, d);
            let got = r.transpose() * m * r;
            let want = nalgebra::Matrix2::new(blk.a, blk.b, blk.c, blk.d);
            let s = m.norm();
            assert!((got - want).norm() < 1e-14 * s, "{m} -> {want} vs {got}");
            assert!((cs * cs + sn * sn - 1.0).abs() < 1e-15);
            assert!(blk.c == 0.0 || (blk.a == blk.d && blk.b * blk.c < 0.0));
        }
    }
}
