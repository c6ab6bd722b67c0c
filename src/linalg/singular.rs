//! Extreme singular values of small dense matrices: the conditioning test
//! of the SEA residualization (paper Eq. 30), the trim stiffness and the
//! feedback loop's `I - K D`.

use nalgebra::DMatrix;

/// Smallest singular value of `m` relative to `scale` (or to its largest
/// singular value when `scale` is zero); 0 for a non-finite matrix.
pub fn relative_min_singular_value(m: &DMatrix<f64>, scale: f64) -> f64 {
    if m.iter().any(|x| !x.is_finite()) {
        return 0.0;
    }
    let (smin, smax) = if m.is_square() && m.nrows() <= JACOBI_MAX {
        jacobi_extreme_singular_values(m)
    } else {
        let sv = m.clone().svd(false, false).singular_values;
        (
            sv.iter().copied().fold(f64::INFINITY, f64::min),
            sv.iter().copied().fold(0.0, f64::max),
        )
    };
    let s = if scale > 0.0 { scale.max(smax) } else { smax };
    if s > 0.0 {
        smin / s
    } else {
        0.0
    }
}

/// Up to this size [`relative_min_singular_value`] uses one-sided Jacobi
/// (a few sweeps of `O(n^3)`, one buffer) instead of nalgebra's
/// bidiagonalizing SVD, whose allocations dominate at the 3-10 modes of the
/// SEA residualization (paper Eq. 30) of the common models.
const JACOBI_MAX: usize = 10;

/// Smallest and largest singular values of the finite square `m` by
/// one-sided Jacobi (Hestenes 1958; Golub & Van Loan, *Matrix
/// Computations*, 4th ed., Sec. 8.6.4): rotate column pairs until all are
/// orthogonal to `eps` (relative to their norms); the singular values are
/// then the column norms, to high relative accuracy. The matrix is first
/// scaled by a power of 2 to max `|m_ij| ~ 1` (no overflow in the squares).
fn jacobi_extreme_singular_values(m: &DMatrix<f64>) -> (f64, f64) {
    let n = m.nrows();
    if n == 0 {
        return (f64::INFINITY, 0.0);
    }
    let amax = m.amax();
    if amax == 0.0 {
        return (0.0, 0.0);
    }
    let scale = (-amax.log2().round()).clamp(-1020.0, 1020.0).exp2();
    let mut u: Vec<f64> = m.iter().map(|x| x * scale).collect();
    let dot = |u: &[f64], p: usize, q: usize| -> f64 {
        u[p * n..(p + 1) * n]
            .iter()
            .zip(&u[q * n..(q + 1) * n])
            .map(|(a, b)| a * b)
            .sum()
    };
    // (quadratic convergence: a handful of sweeps; 60 is a safe cap, after
    // which the column norms are still singular values to the achieved
    // orthogonality)
    for _sweep in 0..60 {
        let mut rotated = false;
        for p in 0..n {
            for q in p + 1..n {
                let (alpha, beta, gamma) = (dot(&u, p, p), dot(&u, q, q), dot(&u, p, q));
                if gamma.abs() <= f64::EPSILON * (alpha * beta).sqrt() || gamma == 0.0 {
                    continue;
                }
                rotated = true;
                let zeta = (beta - alpha) / (2.0 * gamma);
                let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
                let c = 1.0 / (1.0 + t * t).sqrt();
                let s = c * t;
                let (left, right) = u.split_at_mut(q * n);
                for (x, y) in left[p * n..(p + 1) * n].iter_mut().zip(&mut right[..n]) {
                    let (a, b) = (*x, *y);
                    *x = c * a - s * b;
                    *y = s * a + c * b;
                }
            }
        }
        if !rotated {
            break;
        }
    }
    let (mut smin, mut smax) = (f64::INFINITY, 0.0f64);
    for p in 0..n {
        let s = dot(&u, p, p).sqrt() / scale;
        smin = smin.min(s);
        smax = smax.max(s);
    }
    (smin, smax)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::Lcg;

    /// The Jacobi extremes equal nalgebra's SVD on random, graded and
    /// rank-deficient matrices of every size it handles: both compute the
    /// singular values backward stably, so they agree to a few `eps`
    /// times the largest (1e-13 relative allows `n eps` growth with
    /// margin); for the exactly singular cases the smallest is then below
    /// 1e-13 of the largest in both.
    #[test]
    fn jacobi_matches_the_svd() {
        let mut rng = Lcg(11);
        for n in 1..=JACOBI_MAX {
            for case in 0..12 {
                let mut m = rng.mat(n, n);
                if case % 3 == 1 {
                    // graded: columns from 1 to 1e6 (as omega^2 of modes)
                    for j in 0..n {
                        let g = 10f64.powi((6 * j / n.max(1)) as i32);
                        m.column_mut(j).scale_mut(g);
                    }
                }
                if case % 3 == 2 && n > 1 {
                    // rank deficient: last column a combination of the others
                    let c = m.column(0) * 0.7 - m.column(n - 2) * 1.3;
                    m.set_column(n - 1, &c);
                }
                if case == 5 {
                    m *= 1e200;
                }
                let sv = m.clone().svd(false, false).singular_values;
                let want_max = sv.iter().copied().fold(0.0, f64::max);
                let want_min = sv.iter().copied().fold(f64::INFINITY, f64::min);
                let (smin, smax) = jacobi_extreme_singular_values(&m);
                assert!((smax - want_max).abs() <= 1e-13 * want_max, "{n} {case}");
                assert!((smin - want_min).abs() <= 1e-13 * want_max, "{n} {case}");
            }
        }
        assert_eq!(
            jacobi_extreme_singular_values(&DMatrix::zeros(3, 3)),
            (0.0, 0.0)
        );
        // a known case: diag(3, -4) rotated has singular values 4 and 3
        let (c, s) = (0.6f64, 0.8f64);
        let r = DMatrix::from_row_slice(2, 2, &[c, -s, s, c]);
        let d = DMatrix::from_row_slice(2, 2, &[3.0, 0.0, 0.0, -4.0]);
        let (smin, smax) = jacobi_extreme_singular_values(&(&r * d * r.transpose()));
        assert!((smin - 3.0).abs() < 1e-15 && (smax - 4.0).abs() < 1e-15);
    }
}
