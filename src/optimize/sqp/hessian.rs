//! Hessian models for the QP: Powell's damped BFGS update, and the exact
//! Hessian of the Lagrangian made positive definite for the convex QP solver.

use nalgebra::{DMatrix, DVector};

/// Powell's damped BFGS update (Nocedal & Wright, Procedure 18.2) of `b`
/// with step `s` and Lagrangian-gradient change `y`:
/// `theta = 1` if `s^T y >= 0.2 s^T B s`, else `0.8 s^T B s / (s^T B s - s^T y)`;
/// `r = theta y + (1 - theta) B s`; `B+ = B - B s s^T B / s^T B s + r r^T / s^T r`.
/// Keeps `B` positive definite. On the first update, `B = I` is first scaled
/// to `(y^T y / s^T y) I` (Shanno-Phua; N&W eq. 6.20) when `s^T y > 0`.
/// Returns false (and leaves `b` unchanged) when the step is too small to
/// carry curvature information.
pub(crate) fn damped_bfgs(
    b: &mut DMatrix<f64>,
    s: &DVector<f64>,
    y: &DVector<f64>,
    first: bool,
) -> bool {
    let sy = s.dot(y);
    if first && sy > 0.0 {
        let gamma = y.dot(y) / sy;
        if gamma.is_finite() && gamma > 0.0 {
            *b = DMatrix::identity(s.len(), s.len()) * gamma;
        }
    }
    let bs = &*b * s;
    let sbs = s.dot(&bs);
    if sbs.is_nan() || sbs <= 1e-300 || s.amax() == 0.0 {
        return false;
    }
    let theta = if sy >= 0.2 * sbs {
        1.0
    } else {
        0.8 * sbs / (sbs - sy)
    };
    let r = y * theta + &bs * (1.0 - theta);
    let sr = s.dot(&r);
    if sr.is_nan() || sr <= 0.0 {
        return false;
    }
    let next = &*b - &bs * bs.transpose() / sbs + &r * r.transpose() / sr;
    if next.iter().any(|v| !v.is_finite()) {
        return false;
    }
    *b = (&next + next.transpose()) * 0.5;
    true
}

/// Positive-definite QP model from an exact Lagrangian Hessian `h`.
///
/// If `h` is not positive definite, first add `rho J_A^T J_A` over the rows
/// `A` active at the last QP (equalities always; bounds as unit rows): on the
/// linearized active set this term is constant, so the step is the Newton
/// step as long as `h` is positive definite on the null space of `J_A`
/// (second-order sufficiency). `rho` grows by 10 from `max(1, |h|)`; if that
/// does not help, a multiple of the identity is added (as IPOPT's inertia
/// correction does). Returns the model and `rho` (0 when unused).
pub(crate) fn convexify(
    h: &DMatrix<f64>,
    jac: &DMatrix<f64>,
    active_rows: &[bool],
    active_bounds: &[bool],
) -> (DMatrix<f64>, f64) {
    let n = h.nrows();
    let sym = (h + h.transpose()) * 0.5;
    if is_pd(&sym) {
        return (sym, 0.0);
    }
    let mut ja = DMatrix::zeros(n, n);
    let mut any = false;
    for (i, &a) in active_rows.iter().enumerate() {
        if a {
            let r = jac.row(i);
            ja += r.transpose() * r;
            any = true;
        }
    }
    for (j, &a) in active_bounds.iter().enumerate() {
        if a {
            ja[(j, j)] += 1.0;
            any = true;
        }
    }
    let hnorm = sym.amax().max(1.0);
    if any {
        let jnorm = ja.amax().max(1e-300);
        let mut rho = hnorm / jnorm;
        for _ in 0..6 {
            let cand = &sym + &ja * rho;
            if is_pd(&cand) {
                return (cand, rho);
            }
            rho *= 10.0;
        }
    }
    let mut delta = 1e-4 * hnorm;
    loop {
        let cand = &sym + DMatrix::identity(n, n) * delta;
        if (is_pd(&cand)) || delta > 1e12 * hnorm {
            return (cand, 0.0);
        }
        delta *= 10.0;
    }
}

/// Cholesky succeeds on matrices that are only numerically semidefinite;
/// require a pivot margin relative to the largest diagonal entry.
fn is_pd(a: &DMatrix<f64>) -> bool {
    let Some(ch) = a.clone().cholesky() else {
        return false;
    };
    let l = ch.l();
    let dmax = a.diagonal().amax().max(1e-300);
    (0..a.nrows()).all(|i| l[(i, i)] * l[(i, i)] > 1e-12 * dmax)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The BFGS update satisfies the secant equation `B+ s = y` when no
    /// damping is needed, and stays positive definite when damping is.
    #[test]
    fn bfgs_secant_and_damping() {
        let mut b = DMatrix::identity(2, 2);
        let s = DVector::from_vec(vec![1.0, 0.5]);
        let y = DVector::from_vec(vec![2.0, 1.5]);
        assert!(damped_bfgs(&mut b, &s, &y, false));
        let r = &b * &s - &y;
        assert!(r.amax() < 1e-14, "{r}");
        // Negative curvature: damped, still positive definite.
        let y2 = DVector::from_vec(vec![-1.0, 0.0]);
        assert!(damped_bfgs(&mut b, &s, &y2, false));
        assert!(b.clone().cholesky().is_some());
    }

    /// An indefinite Hessian that is positive definite on the null space of
    /// the active row is fixed by `rho J^T J`, which leaves it unchanged on
    /// that null space.
    #[test]
    fn convexify_keeps_null_space_curvature() {
        let h = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]);
        let j = DMatrix::from_row_slice(1, 2, &[0.0, 1.0]);
        let (b, rho) = convexify(&h, &j, &[true], &[false, false]);
        assert!(rho > 0.0);
        assert_eq!(b[(0, 0)], 1.0);
        assert!(b.clone().cholesky().is_some());
    }
}
