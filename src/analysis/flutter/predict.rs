//! Matching the eigenvalues of neighbouring speeds by first-order
//! prediction (issue 12, part 3).
//!
//! For a step from `V0` to `V1` with state matrices `A0`, `A1` and
//! `dA = A1 - A0`, the first-order perturbation formula
//! ([`crate::linalg::first_order`]) predicts every simple eigenvalue from
//! both ends:
//!
//! ```text
//! forward   p_i = lambda_i(V0) + w_i dA v_i / (w_i v_i)      (pairs of V0)
//! backward  q_j = lambda_j(V1) - w_j dA v_j / (w_j v_j)      (pairs of V1)
//! ```
//!
//! With `lambda(V0 + h) = lambda0 + lambda' h + lambda'' h^2 / 2 + ...`, the
//! forward error is `lambda'' h^2 / 2 + O(h^3)` and the two first-order
//! changes differ by `lambda'' h^2 + O(h^3)`: their difference bounds the
//! forward error (twice over, to second order) without any further
//! decomposition. Pair `i` of `V0` is matched to the eigenvalue `j` of `V1`
//! nearest `p_i` when the match is *unambiguous*:
//!
//! - the prediction is consistent: `|lambda_j - p_i|` and the error estimate
//!   `e_i = |dl0_i - dl1_j| + |lambda_j - p_i|` are small against the
//!   separation, i.e. every other eigenvalue of `V1` is more than
//!   [`MARGIN`]` * e_i` from `p_i`;
//! - the same holds backward (`lambda_i(V0)` is the eigenvalue of `V0`
//!   nearest `q_j`, every other one more than [`MARGIN`]` * e_i` away);
//! - the matches form a permutation.
//!
//! Otherwise (a coalescence or branch point, where `lambda''` blows up;
//! nearly repeated eigenvalues, where the separation vanishes; eigenvectors
//! that turn so fast that first order means nothing) the step is
//! *ambiguous* and the tracker falls back to eigenvector correlation and
//! bisection (`super::track`). The cost is two complex-by-real matrix
//! products per step (`O(n^3)`, less than the correlation of two bases).

use crate::linalg::Eigen;
use nalgebra::{Complex, DMatrix};

/// Minimum ratio of the distance to the second-nearest candidate to the
/// error estimate: the true forward error is about half the estimate, so a
/// wrong candidate is at least 8 forward errors away.
pub const MARGIN: f64 = 4.0;

/// The first-order change `w_i dA v_i / (w_i v_i)` of every eigenvalue of
/// `e` for a matrix change `da`.
pub fn first_order_changes(e: &Eigen, da: &DMatrix<f64>) -> Vec<Complex<f64>> {
    let n = e.len();
    // dA V as two real products (right vectors split in re and im)
    let vr = e.right.map(|z| z.re);
    let vi = e.right.map(|z| z.im);
    let (xr, xi) = (da * &vr, da * &vi);
    (0..n)
        .map(|i| {
            let (mut num, mut wv) = (Complex::new(0.0, 0.0), Complex::new(0.0, 0.0));
            for k in 0..n {
                let w = e.left[(i, k)];
                num += w * Complex::new(xr[(k, i)], xi[(k, i)]);
                wv += w * e.right[(k, i)];
            }
            num / wv
        })
        .collect()
}

/// Whether a rival candidate at distance `d` is clearly apart from a
/// prediction of error `err` (false for NaN: ambiguous).
fn separated(d: f64, err: f64) -> bool {
    d > MARGIN * err
}

/// Nearest and second-nearest distance from `p` to `values` (index of the
/// nearest).
fn nearest(values: &[Complex<f64>], p: Complex<f64>) -> (usize, f64, f64) {
    // squared distances (no hypot), the root taken of the two kept
    let (mut best, mut d1, mut d2) = (0, f64::INFINITY, f64::INFINITY);
    for (j, z) in values.iter().enumerate() {
        let d = (z - p).norm_sqr();
        if d < d1 {
            d2 = d1;
            d1 = d;
            best = j;
        } else if d < d2 {
            d2 = d;
        }
    }
    (best, d1.sqrt(), d2.sqrt())
}

/// The match `result[i] = j` (pair `i` of `e0` continues as pair `j` of
/// `e1`) of a step from `a0` to `a1`, or `None` where it is ambiguous
/// (module docs). `curvature` is a second difference of the family at the
/// step's scale (`A(V-h) - 2 A(V) + A(V+h)`, about `A'' h^2`): the
/// prediction follows the straight path from `a0` to `a1`, which the family
/// leaves by up to `|curvature| / 8`; its effect on every eigenvalue
/// (first order, `|w C v / (w v)|`) is added to the error estimate. (The
/// `O(n^2)` bound `|C|_F |w| |v| / |w v|` instead of this third product was
/// measured far too loose: at 50 random modes it left 649 of the 674
/// bisections of the correlation tracker.)
pub fn predictor_match(
    e0: &Eigen,
    a0: &DMatrix<f64>,
    e1: &Eigen,
    a1: &DMatrix<f64>,
    curvature: &DMatrix<f64>,
) -> Option<Vec<usize>> {
    let n = e0.len();
    if n == 0
        || e1.len() != n
        || a0.shape() != (n, n)
        || a1.shape() != (n, n)
        || curvature.shape() != (n, n)
    {
        return None;
    }
    let da = a1 - a0;
    let dl0 = first_order_changes(e0, &da);
    let dl1 = first_order_changes(e1, &da);
    let bend: Vec<f64> = first_order_changes(e0, curvature)
        .iter()
        .map(|z| z.norm())
        .collect();
    match_changes(e0, &dl0, e1, &dl1, &bend).map(|m| m.assign)
}

/// An unambiguous match of a step and how close it came to ambiguity.
#[derive(Debug, Clone, PartialEq)]
pub struct StepMatch {
    /// `assign[i] = j`: pair `i` of the start continues as pair `j` of the end.
    pub assign: Vec<usize>,
    /// `err[i]`: the error estimate of pair `i` (module docs).
    pub err: Vec<f64>,
    /// The largest `MARGIN * err / d2` over both directions (below 1: the
    /// match is unambiguous; continuation steps aim at a fraction of it).
    pub ratio: f64,
}

/// The matching rule of the module docs, given the first-order changes
/// `dl0` (from `e0`) and `dl1` (from `e1`) over the step and an extra error
/// term per pair of `e0` (`extra`, e.g. the path's curvature effect; zeros
/// where the changes come from the exact `d lambda / dV`).
pub fn match_changes(
    e0: &Eigen,
    dl0: &[Complex<f64>],
    e1: &Eigen,
    dl1: &[Complex<f64>],
    extra: &[f64],
) -> Option<StepMatch> {
    let n = e0.len();
    if n == 0 || e1.len() != n || dl0.len() != n || dl1.len() != n || extra.len() != n {
        return None;
    }
    let scale = e0.values.iter().map(|z| z.norm()).fold(1.0, f64::max);
    // rounding floor of the eigenvalues: a consistent prediction is never
    // asked to be sharper than this
    let floor = 1e-12 * scale;
    let mut taken = vec![false; n];
    let mut assign = Vec::with_capacity(n);
    let mut errs = Vec::with_capacity(n);
    let mut ratio = 0.0f64;
    for i in 0..n {
        let p = e0.values[i] + dl0[i];
        if !p.is_finite() {
            return None;
        }
        let (j, d1, d2) = nearest(&e1.values, p);
        let err = (dl0[i] - dl1[j]).norm() + d1 + extra[i] + floor;
        if !separated(d2, err) || std::mem::replace(&mut taken[j], true) {
            return None;
        }
        let q = e1.values[j] - dl1[j];
        let (ib, _, b2) = nearest(&e0.values, q);
        if ib != i || !separated(b2, err) {
            return None;
        }
        ratio = ratio.max(MARGIN * err / d2).max(MARGIN * err / b2);
        assign.push(j);
        errs.push(err);
    }
    Some(StepMatch {
        assign,
        err: errs,
        ratio,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::eigen;

    /// The first-order changes agree with the eigenvalue changes of a small
    /// perturbation to second order (`|dA| = 1e-5`: error ~1e-10, checked at
    /// 1e-8), and the match of a well-separated family is the identity
    /// (after sorting both decompositions the same way it would be).
    #[test]
    fn first_order_changes_and_a_clean_match() {
        let a0 = DMatrix::from_row_slice(3, 3, &[-1.0, 2.0, 0.5, -3.0, -0.2, 1.0, 0.3, 0.0, -2.0]);
        let a1 = DMatrix::from_row_slice(3, 3, &[0.1, -0.4, 0.0, 0.7, 0.2, -0.3, 0.0, 0.5, 0.9]);
        let e0 = eigen(&a0).unwrap();
        let h = 1e-5;
        let a = &a0 + &a1 * h;
        let e = eigen(&a).unwrap();
        let d = first_order_changes(&e0, &(&a1 * h));
        let flat = DMatrix::zeros(3, 3);
        let m = predictor_match(&e0, &a0, &e, &a, &flat).expect("unambiguous");
        for i in 0..3 {
            let j = m[i];
            // the match is the nearest eigenvalue, and it is predicted
            assert!((e.values[j] - e0.values[i] - d[i]).norm() < 1e-8);
        }
    }

    /// `A(theta) = R(theta) diag(-1, -1.5) R(theta)^T`: constant eigenvalues.
    /// A step that turns the eigenvectors by 0.02 rad is matched (each
    /// eigenvalue to itself); by 0.7 rad the straight path between the ends
    /// bends the eigenvalues by about their separation: ambiguous. With the
    /// family's curvature over a quarter turn, even a step whose ends look
    /// alike is ambiguous.
    #[test]
    fn turning_eigenvectors_are_ambiguous() {
        let at = |t: f64| {
            let (c, s) = (t.cos(), t.sin());
            let r = DMatrix::from_row_slice(2, 2, &[c, -s, s, c]);
            &r * DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![-1.0, -1.5]))
                * r.transpose()
        };
        let flat = DMatrix::zeros(2, 2);
        let (a0, a1) = (at(0.0), at(0.02));
        let (e0, e1) = (eigen(&a0).unwrap(), eigen(&a1).unwrap());
        let m = predictor_match(&e0, &a0, &e1, &a1, &flat).expect("a small turn");
        for (i, &j) in m.iter().enumerate() {
            assert!((e0.values[i] - e1.values[j]).norm() < 1e-12);
        }
        let a2 = at(0.7);
        let e2 = eigen(&a2).unwrap();
        assert!(predictor_match(&e0, &a0, &e2, &a2, &flat).is_none());
        // ends a half turn apart are the same matrix; the family's second
        // difference over the step says it is not a straight path
        let a3 = at(std::f64::consts::PI);
        let e3 = eigen(&a3).unwrap();
        let curv = &a0 - at(std::f64::consts::FRAC_PI_2) * 2.0 + &a3;
        assert!(predictor_match(&e0, &a0, &e3, &a3, &flat).is_some());
        assert!(predictor_match(&e0, &a0, &e3, &a3, &curv).is_none());
    }
}
