//! Repeated eigenvalues and the choice of basis in their eigenspace.
//!
//! At an eigenvalue of multiplicity `k` (two structurally identical,
//! aerodynamically decoupled modes, say) the eigenvectors are any basis of a
//! `k`-dimensional eigenspace: what a QR-based solver returns is an arbitrary
//! mixture, and participation factors computed from it split between the
//! modes (0.5 / 0.5), so the identification is a coin toss. What is unique
//! is the spectral projector `P = V_c W_c` (`V_c` the cluster's right
//! eigenvectors as columns, `W_c` its left ones as rows, `W_c V_c = I`).
//!
//! [`localize`] replaces the cluster's basis by columns of `P`: `v'_j = P
//! e_{s_j}` for `k` states `s_j` chosen greedily by the projector's diagonal
//! `|P_ss|` (the basis-independent participation of state `s` in the
//! cluster) among those whose `W_c e_s` are independent. Every `v'_j` is an
//! eigenvector (it lies in the eigenspace), the new left vectors are `T^-1
//! W_c` with `T = W_c [e_s1 .. e_sk]` (so `W' V' = I` still holds and the
//! projector, hence every basis-independent result such as the sum of the
//! cluster's residues, is unchanged), and for decoupled modes each `v'_j` is
//! exactly one mode: the identification then has confidence 1.
//!
//! Conjugate clusters (`Im < 0`) get the complex conjugate basis.

use crate::linalg::Eigen;
use nalgebra::{Complex, DMatrix, DVector};

/// Two eigenvalues are one repeated eigenvalue when they differ by at most
/// this times `max(1, |lambda|_max)`. A semi-simple repeated eigenvalue is
/// split by rounding by about `eps ||A||` (1e-16 relative); distinct
/// eigenvalues this close have eigenvectors that rounding alone rotates
/// within the pair's invariant subspace, so treating them as one
/// eigenspace costs at most a residual `|lambda_1 - lambda_2| |v|`.
pub const REPEATED_RELATIVE: f64 = 1e-10;

/// Indices of the eigenvalues with `Im >= 0` (one per conjugate pair, and
/// the real ones) grouped into clusters of repeated eigenvalues; only
/// clusters of two or more are returned.
pub fn clusters(values: &[Complex<f64>]) -> Vec<Vec<usize>> {
    // (max |lambda| from |lambda|^2: one square root instead of one hypot
    // per eigenvalue; the overflow of |lambda|^2 near f64::MAX only makes
    // the tolerance infinite, which cannot happen for a model's poles, whose
    // scaled decomposition bounds them far below sqrt(f64::MAX))
    let scale = values
        .iter()
        .map(|z| z.norm_sqr())
        .fold(1.0, f64::max)
        .sqrt();
    let tol = REPEATED_RELATIVE * scale;
    if !any_close(values, tol) {
        // the common case (no repeated eigenvalue): no allocation
        return Vec::new();
    }
    let reps: Vec<usize> = (0..values.len())
        .filter(|&i| values[i].im >= -tol)
        .collect();
    let mut seen = vec![false; values.len()];
    let mut out = Vec::new();
    for (a, &i) in reps.iter().enumerate() {
        if seen[i] {
            continue;
        }
        let mut c = vec![i];
        seen[i] = true;
        // Single linkage: a chain of close values is one cluster.
        let mut head = 0;
        while head < c.len() {
            let z = values[c[head]];
            for &j in &reps[a + 1..] {
                if !seen[j] && (values[j] - z).norm_sqr() <= tol * tol {
                    seen[j] = true;
                    c.push(j);
                }
            }
            head += 1;
        }
        if c.len() > 1 {
            c.sort_unstable();
            out.push(c);
        }
    }
    out
}

/// Whether two eigenvalues with `Im >= -tol` lie within `tol` of each other
/// (the condition for [`clusters`] to find one): `O(n^2)` squared distances,
/// no allocation.
fn any_close(values: &[Complex<f64>], tol: f64) -> bool {
    let tol2 = tol * tol;
    values.iter().enumerate().any(|(i, &z)| {
        z.im >= -tol
            && values[i + 1..]
                .iter()
                .any(|&y| y.im >= -tol && (y - z).norm_sqr() <= tol2)
    })
}

/// Re-base every repeated eigenvalue's eigenspace on state-localized
/// eigenvectors (module docs). Returns the clusters found (indices with
/// `Im >= 0`), re-based or not: a cluster is left as it is when no `k`
/// independent states are found or `T` cannot be inverted (a defective
/// eigenvalue, whose eigenvectors are nearly parallel).
pub fn localize(e: &mut Eigen) -> Vec<Vec<usize>> {
    let found = clusters(&e.values);
    for c in &found {
        rebase(e, c);
    }
    found
}

fn rebase(e: &mut Eigen, c: &[usize]) {
    let n = e.len();
    let k = c.len();
    // Projector diagonal |P_ss| = |sum_i v_si w_is|.
    let diag: Vec<f64> = (0..n)
        .map(|s| {
            c.iter()
                .map(|&i| e.right[(s, i)] * e.left[(i, s)])
                .sum::<Complex<f64>>()
                .norm()
        })
        .collect();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| diag[b].total_cmp(&diag[a]));
    // Greedy choice of states whose columns W_c e_s are independent
    // (Gram-Schmidt residual at least a tenth of the column).
    let mut basis: Vec<DVector<Complex<f64>>> = Vec::new();
    let mut cols: Vec<DVector<Complex<f64>>> = Vec::new();
    for &s in &order {
        if cols.len() == k {
            break;
        }
        let t = DVector::from_iterator(k, c.iter().map(|&i| e.left[(i, s)]));
        let norm = t.norm();
        if norm == 0.0 || !norm.is_finite() {
            continue;
        }
        let mut r = t.clone();
        for q in &basis {
            let proj = q.dotc(&r);
            r -= q * proj;
        }
        let rn = r.norm();
        if rn >= 0.1 * norm {
            basis.push(r / Complex::new(rn, 0.0));
            cols.push(t);
        }
    }
    if cols.len() < k {
        return;
    }
    let vc = DMatrix::from_fn(n, k, |s, j| e.right[(s, c[j])]);
    let wc = DMatrix::from_fn(k, n, |j, s| e.left[(c[j], s)]);
    let mut t = DMatrix::from_columns(&cols);
    let mut v_new = &vc * &t;
    // The eigen convention: unit 2-norm, largest entry real and positive.
    for j in 0..k {
        let col = v_new.column(j);
        let norm = col.norm();
        let big = col
            .iter()
            .copied()
            .max_by(|a, b| a.norm().total_cmp(&b.norm()))
            .unwrap_or(Complex::new(1.0, 0.0));
        if norm == 0.0 || big.norm() == 0.0 {
            return;
        }
        let factor = big.conj() / (big.norm() * norm);
        for x in v_new.column_mut(j).iter_mut() {
            *x *= factor;
        }
        for x in t.column_mut(j).iter_mut() {
            *x *= factor;
        }
    }
    let Some(t_inv) = t.try_inverse() else {
        return;
    };
    let w_new = &t_inv * &wc;
    if !(v_new.iter().chain(w_new.iter())).all(|z| z.re.is_finite() && z.im.is_finite()) {
        return;
    }
    let partners = conjugates(&e.values, c);
    for (j, &i) in c.iter().enumerate() {
        e.right.set_column(i, &v_new.column(j));
        e.left.set_row(i, &w_new.row(j));
        if let Some(&p) = partners.get(j) {
            e.right.set_column(p, &v_new.column(j).map(|x| x.conj()));
            e.left.set_row(p, &w_new.row(j).map(|x| x.conj()));
        }
    }
}

/// The conjugate cluster of a complex cluster `c` (the eigenvalues with
/// `Im < 0` equal to `conj(lambda)`), in index order; empty for a real one.
pub fn conjugates(values: &[Complex<f64>], c: &[usize]) -> Vec<usize> {
    let scale = values.iter().map(|z| z.norm()).fold(1.0, f64::max);
    let tol = REPEATED_RELATIVE * scale;
    let Some(&first) = c.first() else {
        return Vec::new();
    };
    let z = values[first];
    if z.im <= tol {
        return Vec::new();
    }
    let p: Vec<usize> = (0..values.len())
        .filter(|&j| values[j].im < -tol && (values[j] - z.conj()).norm() <= tol * c.len() as f64)
        .collect();
    if p.len() == c.len() {
        p
    } else {
        Vec::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::identify;
    use crate::linalg::eigen;

    /// A short-period block (alpha, q) and two identical, decoupled
    /// structural modes (7 Hz, 2 %): the structural eigenvalue is double.
    fn twins() -> (DMatrix<f64>, Vec<String>) {
        let w = 2.0 * std::f64::consts::PI * 7.0;
        let mut a = DMatrix::zeros(6, 6);
        a[(0, 0)] = -1.2;
        a[(0, 1)] = 1.0;
        a[(1, 0)] = -30.0;
        a[(1, 1)] = -2.0;
        for k in 0..2 {
            let r = 2 + 2 * k;
            a[(r, r + 1)] = 1.0;
            a[(r + 1, r)] = -w * w;
            a[(r + 1, r + 1)] = -2.0 * 0.02 * w;
        }
        let states = ["alpha", "q", "eta_1", "etadot_1", "eta_2", "etadot_2"]
            .map(String::from)
            .to_vec();
        (a, states)
    }

    /// The cluster's basis mixed by `R` (`V R`, `R^-1 W`), conjugates alike:
    /// what a solver may return for a repeated eigenvalue.
    fn mixed(e: &Eigen, c: &[usize]) -> Eigen {
        let mut m = e.clone();
        let r = DMatrix::from_row_slice(
            2,
            2,
            &[
                Complex::new(0.8, 0.1),
                Complex::new(0.6, -0.3),
                Complex::new(-0.5, 0.2),
                Complex::new(0.7, 0.0),
            ],
        );
        let r_inv = r.clone().try_inverse().expect("R is invertible");
        let vc = DMatrix::from_fn(e.len(), 2, |s, j| e.right[(s, c[j])]) * &r;
        let wc = &r_inv * DMatrix::from_fn(2, e.len(), |j, s| e.left[(c[j], s)]);
        let partners = conjugates(&e.values, c);
        assert_eq!(partners.len(), 2);
        for (j, (&i, &p)) in c.iter().zip(&partners).enumerate() {
            m.right.set_column(i, &vc.column(j));
            m.left.set_row(i, &wc.row(j));
            m.right.set_column(p, &vc.column(j).map(|x| x.conj()));
            m.left.set_row(p, &wc.row(j).map(|x| x.conj()));
        }
        m
    }

    fn projector(e: &Eigen, c: &[usize]) -> DMatrix<Complex<f64>> {
        let n = e.len();
        DMatrix::from_fn(n, n, |r, s| {
            c.iter().map(|&i| e.right[(r, i)] * e.left[(i, s)]).sum()
        })
    }

    #[test]
    fn the_double_structural_eigenvalue_is_one_cluster() {
        let (a, _) = twins();
        let e = eigen(&a).expect("eigen");
        let c = clusters(&e.values);
        assert_eq!(c.len(), 1, "{:?}", e.values);
        assert_eq!(c[0].len(), 2);
        assert!(c[0].iter().all(|&i| e.values[i].im > 0.0));
    }

    #[test]
    fn a_mixed_basis_is_localized_back_onto_the_modes() {
        let (a, _) = twins();
        let e0 = eigen(&a).expect("eigen");
        let c = clusters(&e0.values).remove(0);
        let mut e = mixed(&e0, &c);
        // Before: each vector has both modes in it (the test's premise).
        for &i in &c {
            let on1 = e.right[(2, i)].norm() + e.right[(3, i)].norm();
            let on2 = e.right[(4, i)].norm() + e.right[(5, i)].norm();
            assert!(on1 > 0.1 && on2 > 0.1);
        }
        let p0 = projector(&e, &c);
        assert_eq!(localize(&mut e), vec![c.clone()]);
        // The projector (basis independent) is unchanged to rounding.
        assert!((projector(&e, &c) - p0).norm() < 1e-12);
        // Each vector now lies on one mode only (the other's entries are
        // rounding), and the conjugate partner is its conjugate.
        let mut owners = Vec::new();
        for &i in &c {
            let on1 = e.right[(2, i)].norm() + e.right[(3, i)].norm();
            let on2 = e.right[(4, i)].norm() + e.right[(5, i)].norm();
            assert!(on1.min(on2) < 1e-12, "{on1} {on2}");
            owners.push(on1 > on2);
        }
        for (&i, &p) in c.iter().zip(&conjugates(&e.values, &c)) {
            for s in 0..6 {
                assert_eq!(e.right[(s, p)], e.right[(s, i)].conj());
                assert_eq!(e.left[(p, s)], e.left[(i, s)].conj());
            }
        }
        assert_ne!(owners[0], owners[1], "both on the same mode");
        // Still an eigen-decomposition: W V = I and A v = lambda v.
        let n = e.len();
        let id = DMatrix::<Complex<f64>>::identity(n, n);
        assert!((&e.left * &e.right - id).norm() < 1e-12);
        let ac = a.map(|x| Complex::new(x, 0.0));
        for i in 0..n {
            let v = e.right.column(i);
            assert!((&ac * v - v * e.values[i]).norm() < 1e-12 * ac.norm());
        }
    }

    #[test]
    fn identify_names_mixed_twins_apart() {
        let (a, states) = twins();
        let e0 = eigen(&a).expect("eigen");
        let c = clusters(&e0.values).remove(0);
        let poles = identify(&mixed(&e0, &c), &states);
        let ae: Vec<_> = poles
            .iter()
            .filter(|p| p.mode.starts_with("aeroelastic"))
            .collect();
        assert_eq!(ae.len(), 2);
        assert_ne!(ae[0].mode, ae[1].mode);
        assert!(ae.iter().all(|p| p.confidence > 1.0 - 1e-9 && p.repeated));
        let sp = poles.iter().find(|p| p.mode == "short_period");
        assert!(sp.is_some_and(|p| !p.repeated && p.confidence > 0.999));
    }

    /// The allocation-free early exit agrees with the clustering: `clusters`
    /// is non-empty exactly when `any_close` finds a pair, on random spectra
    /// against the definition
    /// (hypot distances), with planted near-repeats (distance up to 3 tolerances, both sides of
    /// the threshold), conjugates and real values.
    #[test]
    fn the_early_exit_agrees_with_the_clusters() {
        let mut rng = crate::testutil::Lcg(7);
        for case in 0..400 {
            let n = 1 + case % 9;
            let mut values: Vec<Complex<f64>> = (0..n)
                .map(|_| Complex::new(rng.next() * 50.0 - 25.0, (rng.next() - 0.3) * 40.0))
                .collect();
            if case % 3 == 0 && n > 1 {
                let z = values[0];
                let scale = values.iter().map(|z| z.norm()).fold(1.0, f64::max);
                let d = (0.3 + 2.7 * rng.next()) * REPEATED_RELATIVE * scale;
                values[n - 1] = z + Complex::new(d * 0.6, d * 0.8);
            }
            if case % 4 == 1 {
                values.push(values[0].conj());
            }
            if case % 5 == 2 {
                values.push(Complex::new(values[0].re, 0.0));
            }
            // the definition, with the old hypot distances
            let scale = values.iter().map(|z| z.norm()).fold(1.0, f64::max);
            let tol = REPEATED_RELATIVE * scale;
            let want = (0..values.len()).any(|i| {
                (i + 1..values.len()).any(|j| {
                    values[i].im >= -tol
                        && values[j].im >= -tol
                        && (values[i] - values[j]).norm() <= tol
                })
            });
            assert_eq!(!clusters(&values).is_empty(), want, "{values:?}");
            assert_eq!(any_close(&values, tol), want, "{values:?}");
        }
    }

    #[test]
    fn distinct_eigenvalues_are_left_alone() {
        let (mut a, _) = twins();
        a[(5, 4)] *= 1.01; // second mode 0.5 % stiffer
        let e0 = eigen(&a).expect("eigen");
        let mut e = e0.clone();
        assert!(localize(&mut e).is_empty());
        assert_eq!(e.right, e0.right);
        assert_eq!(e.left, e0.left);
    }
}
