//! Transmission zeros (and, through them, the zero-pole-gain constant)
//! against known transfer functions, pencil rank and random systems.
use super::*;
use crate::linalg::eigen;
use crate::linalg::zpk::{eval_siso, poly_from_roots, siso_gain};
use proptest::prelude::*;

fn c(re: f64, im: f64) -> Complex<f64> {
    Complex::new(re, im)
}

fn reals(v: &[f64]) -> Vec<Complex<f64>> {
    v.iter().map(|&x| c(x, 0.0)).collect()
}

/// Controllable canonical form of `num(s) / den(s)` (coefficients highest
/// power first, `den` monic, `deg num <= deg den`).
fn ccf(num: &[f64], den: &[f64]) -> System {
    let n = den.len() - 1;
    assert!(num.len() <= n + 1 && den[0] == 1.0);
    let mut b_full = vec![0.0; n + 1 - num.len()];
    b_full.extend_from_slice(num);
    let mut a = DMatrix::zeros(n, n);
    for i in 0..n.saturating_sub(1) {
        a[(i, i + 1)] = 1.0;
    }
    for j in 0..n {
        a[(n - 1, j)] = -den[n - j];
    }
    let mut b = DMatrix::zeros(n, 1);
    b[(n - 1, 0)] = 1.0;
    let d0 = b_full[0];
    let cm = DMatrix::from_fn(1, n, |_, j| b_full[n - j] - den[n - j] * d0);
    (a, b, cm, DMatrix::from_element(1, 1, d0))
}

use crate::testutil::Lcg;

/// Similarity `(T^-1 A T, T^-1 B, C T, D)`: orthogonal `T` if `orth`,
/// otherwise `I + 0.3 R` (well conditioned, not orthogonal).
fn transform(sys: &System, seed: u64, orth: bool) -> System {
    let (a, b, cm, d) = sys;
    let n = a.nrows();
    let mut rng = Lcg(seed);
    let t = if orth {
        rng.mat(n, n).qr().q()
    } else {
        DMatrix::identity(n, n) + rng.mat(n, n) * (0.3 / n as f64)
    };
    let ti = t.clone().try_inverse().unwrap();
    (&ti * a * &t, &ti * b, cm * &t, d.clone())
}

/// Every expected value matched (greedily, nearest first) by a distinct
/// computed one within `tol * max(1, |z|)`.
fn assert_zeros(got: &[Complex<f64>], expected: &[Complex<f64>], tol: f64) {
    assert_eq!(
        got.len(),
        expected.len(),
        "got {got:?}, expected {expected:?}"
    );
    let mut used = vec![false; got.len()];
    for e in expected {
        let (k, dist) = got
            .iter()
            .enumerate()
            .filter(|(k, _)| !used[*k])
            .map(|(k, g)| (k, (g - e).norm()))
            .fold(
                (usize::MAX, f64::INFINITY),
                |b, x| if x.1 < b.1 { x } else { b },
            );
        assert!(
            dist <= tol * e.norm().max(1.0),
            "zero {e} not found in {got:?} (dist {dist:e})"
        );
        used[k] = true;
    }
}

fn poles(a: &DMatrix<f64>) -> Vec<Complex<f64>> {
    eigen(a).unwrap().values
}

#[test]
fn poly_from_roots_basics() {
    assert_eq!(poly_from_roots(&[]), vec![1.0]);
    assert_eq!(poly_from_roots(&reals(&[1.0, -2.0])), vec![1.0, 1.0, -2.0]);
    // (s^2 + 0.4 s + 9) from its roots -0.2 +- i sqrt(8.96)
    let w = 8.96f64.sqrt();
    let p = poly_from_roots(&[c(-0.2, w), c(-0.2, -w)]);
    assert_eq!(p.len(), 3);
    assert!((p[0] - 1.0).abs() < 1e-15 && (p[1] - 0.4).abs() < 1e-15 && (p[2] - 9.0).abs() < 1e-14);
}

/// `K (s+2)(s^2+0.4s+9) / ((s+1)(s+3)(s^2+s+25)(s+7))`, in controllable
/// canonical form and in two other state bases. Tolerance 1e-9 relative
/// on zeros and gain (companion matrices are not well conditioned).
#[test]
fn known_transfer_function() {
    let w = 8.96f64.sqrt();
    let zeros_ref = vec![c(-2.0, 0.0), c(-0.2, w), c(-0.2, -w)];
    let w2 = 24.75f64.sqrt();
    let poles_ref = vec![
        c(-1.0, 0.0),
        c(-3.0, 0.0),
        c(-0.5, w2),
        c(-0.5, -w2),
        c(-7.0, 0.0),
    ];
    let k = 2.5;
    let num: Vec<f64> = poly_from_roots(&zeros_ref).iter().map(|x| k * x).collect();
    let den = poly_from_roots(&poles_ref);
    let sys = ccf(&num, &den);
    for (label, s) in [
        ("ccf", sys.clone()),
        ("orthogonal", transform(&sys, 7, true)),
        ("general", transform(&sys, 11, false)),
    ] {
        let z = transmission_zeros(&s.0, &s.1, &s.2, &s.3).unwrap();
        assert_zeros(&z, &zeros_ref, 1e-9);
        // Order: by modulus, the Im > 0 member of the pair first, exactly conjugate.
        assert!((z[0] - zeros_ref[0]).norm() < 1e-9, "{label}: {z:?}");
        assert!(z[1].im > 0.0 && z[2] == z[1].conj(), "{label}: {z:?}");
        let p = poles(&s.0);
        assert_zeros(&p, &poles_ref, 1e-9);
        let kk = siso_gain(&s.0, &s.1, &s.2, &s.3, &z, &p).unwrap();
        assert!((kk - k).abs() < 1e-9 * k, "{label}: K = {kk}");
    }
}

#[test]
fn relative_degree_three_has_no_finite_zeros() {
    let den = poly_from_roots(&reals(&[-1.0, -2.0, -3.0]));
    let sys = ccf(&[6.0], &den);
    for s in [
        sys.clone(),
        transform(&sys, 3, true),
        transform(&sys, 5, false),
    ] {
        let z = transmission_zeros(&s.0, &s.1, &s.2, &s.3).unwrap();
        assert!(z.is_empty(), "{z:?}");
        let k = siso_gain(&s.0, &s.1, &s.2, &s.3, &z, &poles(&s.0)).unwrap();
        assert!((k - 6.0).abs() < 1e-10, "K = {k}");
    }
}

/// Series connection `G2(s) G1(s)`: `G1 = (A1, B1, C1, D1)` feeds `G2`.
fn series(g1: &System, g2: &System) -> System {
    let (n1, n2) = (g1.0.nrows(), g2.0.nrows());
    let mut a = DMatrix::zeros(n1 + n2, n1 + n2);
    a.view_mut((0, 0), (n1, n1)).copy_from(&g1.0);
    a.view_mut((n1, n1), (n2, n2)).copy_from(&g2.0);
    a.view_mut((n1, 0), (n2, n1)).copy_from(&(&g2.1 * &g1.2));
    let mut b = DMatrix::zeros(n1 + n2, 1);
    b.view_mut((0, 0), (n1, 1)).copy_from(&g1.1);
    b.view_mut((n1, 0), (n2, 1)).copy_from(&(&g2.1 * &g1.3));
    let mut cm = DMatrix::zeros(1, n1 + n2);
    cm.view_mut((0, 0), (1, n1)).copy_from(&(&g2.3 * &g1.2));
    cm.view_mut((0, n1), (1, n2)).copy_from(&g2.2);
    (a, b, cm, &g2.3 * &g1.3)
}

/// Chain of first-order lags `prod 1/(s + p_i)` (lower bidiagonal `A`,
/// a well-conditioned realization of relative degree `len(p)`).
fn lag_chain(p: &[f64], gain: f64) -> System {
    let n = p.len();
    let a = DMatrix::from_fn(n, n, |i, j| {
        if i == j {
            -p[i]
        } else if i == j + 1 {
            1.0
        } else {
            0.0
        }
    });
    let mut b = DMatrix::zeros(n, 1);
    b[(0, 0)] = gain;
    let mut cm = DMatrix::zeros(1, n);
    cm[(0, n - 1)] = 1.0;
    (a, b, cm, DMatrix::zeros(1, 1))
}

/// High relative degree (a chain of actuator, sensor and filter lags).
/// Direct QZ on the `(n+1) x (n+1)` pencil splits the size-`r` infinite
/// Jordan block into spurious finite values of modulus
/// `~ eps^(-1/(r-1))` that no beta-threshold rejects (measured with
/// faer: r = 5 in a rotated basis gives 4 values at |z| ~ 1.1e4 with
/// beta ~ 9e-5; r = 10 gives 9 at |z| ~ 50 with beta ~ 2e-2). The
/// deflation must find none, and exactly the genuine zeros when present.
#[test]
fn high_relative_degree_is_robust() {
    let pl: Vec<f64> = (1..=10).map(|i| i as f64 * 0.7).collect();
    // Structurally exact basis, r = 10, and rotated basis, r = 5.
    let chain10 = lag_chain(&pl, 3.0);
    let chain5 = lag_chain(&pl[..5], 3.0);
    for s in [chain10.clone(), transform(&chain5, 17, true)] {
        let z = transmission_zeros(&s.0, &s.1, &s.2, &s.3).unwrap();
        assert!(z.is_empty(), "{z:?}");
        let k = siso_gain(&s.0, &s.1, &s.2, &s.3, &z, &poles(&s.0)).unwrap();
        assert!((k - 3.0).abs() < 1e-10, "K = {k}");
    }
    // Two genuine zeros behind a 6-lag chain (r = 6), structurally exact
    // and rotated. Rotated, rounding leaves 3 more far out (see below).
    let zref = [c(-0.5, 2.0), c(-0.5, -2.0)];
    let lead = ccf(
        &poly_from_roots(&zref),
        &poly_from_roots(&reals(&[-8.0, -9.5])),
    );
    let sys = series(&lead, &lag_chain(&pl[..6], 3.0));
    for (rot, s) in [(false, sys.clone()), (true, transform(&sys, 19, true))] {
        let z = transmission_zeros(&s.0, &s.1, &s.2, &s.3).unwrap();
        assert_zeros(&z[..2], &zref, 1e-10);
        assert!(
            z[2..].iter().all(|z| z.norm() > 100.0 * 9.5),
            "rotated {rot}: {z:?}"
        );
        assert!(rot || z.len() == 2, "{z:?}");
        // K belongs to the zpk form with all returned zeros: the far
        // ones contribute prod(-z) at in-band frequencies.
        let k = siso_gain(&s.0, &s.1, &s.2, &s.3, &z, &poles(&s.0)).unwrap();
        let far: Complex<f64> = z[2..].iter().map(|z| -z).product();
        assert!(
            (k * far.re - 3.0).abs() < 1e-6 && far.im.abs() < 1e-6 * far.norm(),
            "K = {k}"
        );
        let z = transmission_zeros_with_tol(&s.0, &s.1, &s.2, &s.3, 1e-8).unwrap();
        assert_zeros(&z, &zref, 1e-10);
    }
}

/// r = 10 in a rotated basis: the rounded system itself has finite zeros
/// far out (|z| ~ 450 here, ~65 x the fastest pole); the default keeps
/// them (they are zeros of the matrices as stored, and the zpk form with
/// them still reproduces G in band), a relative tolerance removes them.
#[test]
fn high_relative_degree_rotated_needs_tolerance() {
    let pl: Vec<f64> = (1..=10).map(|i| i as f64 * 0.7).collect();
    let s = transform(&lag_chain(&pl, 3.0), 17, true);
    let z = transmission_zeros(&s.0, &s.1, &s.2, &s.3).unwrap();
    assert!(z.iter().all(|z| z.norm() > 20.0 * 7.0), "{z:?}");
    let p = poles(&s.0);
    let k = siso_gain(&s.0, &s.1, &s.2, &s.3, &z, &p).unwrap();
    for s0 in [c(0.0, 1.0), c(-2.0, 5.0)] {
        let g = eval_siso(&s.0, &s.1, &s.2, &s.3, s0).unwrap();
        let mut zpk = c(k, 0.0);
        z.iter().for_each(|zi| zpk *= s0 - zi);
        p.iter().for_each(|pi| zpk /= s0 - pi);
        assert!((g - zpk).norm() < 1e-6 * g.norm(), "{g} vs {zpk}");
    }
    let z = transmission_zeros_with_tol(&s.0, &s.1, &s.2, &s.3, 1e-8).unwrap();
    assert!(z.is_empty(), "{z:?}");
    assert!(matches!(
        transmission_zeros_with_tol(&s.0, &s.1, &s.2, &s.3, f64::NAN),
        Err(LinalgError::InvalidInput { .. })
    ));
}

#[test]
fn zero_at_origin() {
    // 3 s / ((s+1)(s+2)): washout-like.
    let sys = ccf(&[3.0, 0.0], &poly_from_roots(&reals(&[-1.0, -2.0])));
    for s in [sys.clone(), transform(&sys, 23, false)] {
        let z = transmission_zeros(&s.0, &s.1, &s.2, &s.3).unwrap();
        assert_eq!(z.len(), 1);
        assert!(z[0].norm() < 1e-13, "{z:?}");
        let k = siso_gain(&s.0, &s.1, &s.2, &s.3, &z, &poles(&s.0)).unwrap();
        assert!((k - 3.0).abs() < 1e-12, "K = {k}");
    }
}

#[test]
fn non_minimum_phase_zero() {
    // (-2 s + 6) / ((s+1)(s+2)(s+4)) = -2 (s - 3) / (...)
    let sys = ccf(&[-2.0, 6.0], &poly_from_roots(&reals(&[-1.0, -2.0, -4.0])));
    for s in [sys.clone(), transform(&sys, 29, true)] {
        let z = transmission_zeros(&s.0, &s.1, &s.2, &s.3).unwrap();
        assert_zeros(&z, &[c(3.0, 0.0)], 1e-12);
        let k = siso_gain(&s.0, &s.1, &s.2, &s.3, &z, &poles(&s.0)).unwrap();
        assert!((k + 2.0).abs() < 1e-12, "K = {k}");
    }
}

#[test]
fn biproper_and_integrators() {
    // (2 s + 3) / (s + 1): D = 2, zero -1.5.
    let s = ccf(&[2.0, 3.0], &[1.0, 1.0]);
    let z = transmission_zeros(&s.0, &s.1, &s.2, &s.3).unwrap();
    assert_zeros(&z, &[c(-1.5, 0.0)], 1e-14);
    assert!((siso_gain(&s.0, &s.1, &s.2, &s.3, &z, &poles(&s.0)).unwrap() - 2.0).abs() < 1e-14);
    // Elevator to pitch attitude, theta' = q, q' = M_q q + M_de de, with
    // y = theta: 1.5 / (s (s + 0.8)); singular A, no finite zeros.
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, -0.8]);
    let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.5]);
    let cm = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
    let d = DMatrix::zeros(1, 1);
    let z = transmission_zeros(&a, &b, &cm, &d).unwrap();
    assert!(z.is_empty(), "{z:?}");
    let p = reals(&[0.0, -0.8]);
    assert!((siso_gain(&a, &b, &cm, &d, &z, &p).unwrap() - 1.5).abs() < 1e-13);
    // Same with y = q: 1.5 s / (s (s + 0.8)), invariant zero at the origin.
    let cm = DMatrix::from_row_slice(1, 2, &[0.0, 1.0]);
    let z = transmission_zeros(&a, &b, &cm, &d).unwrap();
    assert_zeros(&z, &[c(0.0, 0.0)], 1e-14);
    // Double integrator 1 / s^2: all poles and zeros at 0.
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
    let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
    let cm = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
    let z = transmission_zeros(&a, &b, &cm, &d).unwrap();
    assert!(z.is_empty());
    let k = siso_gain(&a, &b, &cm, &d, &z, &reals(&[0.0, 0.0])).unwrap();
    assert!((k - 1.0).abs() < 1e-14);
}

#[test]
fn decoupling_zero_is_an_invariant_zero() {
    // The mode at -2 is uncontrollable: G = 1/(s+1), invariant zero -2.
    let a = DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 0.0, -2.0]);
    let b = DMatrix::from_row_slice(2, 1, &[1.0, 0.0]);
    let cm = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
    let d = DMatrix::zeros(1, 1);
    let z = transmission_zeros(&a, &b, &cm, &d).unwrap();
    assert_zeros(&z, &[c(-2.0, 0.0)], 1e-13);
    let k = siso_gain(&a, &b, &cm, &d, &z, &reals(&[-1.0, -2.0])).unwrap();
    assert!((k - 1.0).abs() < 1e-13);
}

#[test]
fn mimo_diagonal() {
    // diag((s+2)/((s+1)(s+3)), 4(s-1)/(s+5)): zeros {-2, 1}.
    let g1 = ccf(&[1.0, 2.0], &poly_from_roots(&reals(&[-1.0, -3.0])));
    let g2 = ccf(&[4.0, -4.0], &[1.0, 5.0]);
    let mut a = DMatrix::zeros(3, 3);
    a.view_mut((0, 0), (2, 2)).copy_from(&g1.0);
    a.view_mut((2, 2), (1, 1)).copy_from(&g2.0);
    let mut b = DMatrix::zeros(3, 2);
    b.view_mut((0, 0), (2, 1)).copy_from(&g1.1);
    b.view_mut((2, 1), (1, 1)).copy_from(&g2.1);
    let mut cm = DMatrix::zeros(2, 3);
    cm.view_mut((0, 0), (1, 2)).copy_from(&g1.2);
    cm.view_mut((1, 2), (1, 1)).copy_from(&g2.2);
    let mut d = DMatrix::zeros(2, 2);
    d[(1, 1)] = g2.3[(0, 0)];
    let sys = (a, b, cm, d);
    for s in [sys.clone(), transform(&sys, 31, false)] {
        let z = transmission_zeros(&s.0, &s.1, &s.2, &s.3).unwrap();
        assert_zeros(&z, &reals(&[1.0, -2.0]), 1e-12);
        assert!(z[0].re > 0.0, "sorted by modulus: {z:?}");
    }
}

/// Smallest singular value of the system pencil at `s`, relative to its
/// norm: ~eps at an invariant zero.
fn pencil_rank_gap(sys: &System, s: Complex<f64>) -> f64 {
    let (a, b, cm, d) = sys;
    let (n, m) = (a.nrows(), b.ncols());
    let mut p = DMatrix::<Complex<f64>>::zeros(n + m, n + m);
    for i in 0..n + m {
        for j in 0..n + m {
            let v = match (i < n, j < n) {
                (true, true) => a[(i, j)],
                (true, false) => b[(i, j - n)],
                (false, true) => cm[(i - n, j)],
                (false, false) => d[(i - n, j - n)],
            };
            p[(i, j)] = c(v, 0.0) - if i == j && i < n { s } else { c(0.0, 0.0) };
        }
    }
    let sv = p.singular_values();
    sv.min() / sv.max()
}

#[test]
fn mimo_coupled_zeros_drop_pencil_rank() {
    // Random 2x2 system with 6 states, D = 0 (4 finite zeros), and one with
    // a rank-1 D (infinite zero of order 1 in one direction only).
    let mut rng = Lcg(41);
    for rank1_d in [false, true] {
        let a = rng.mat(6, 6) - DMatrix::identity(6, 6) * 2.0;
        let b = rng.mat(6, 2);
        let cm = rng.mat(2, 6);
        let d = if rank1_d {
            DMatrix::from_row_slice(2, 2, &[1.0, 0.5, 2.0, 1.0])
        } else {
            DMatrix::zeros(2, 2)
        };
        let sys = (a, b, cm, d);
        let z = transmission_zeros(&sys.0, &sys.1, &sys.2, &sys.3).unwrap();
        // n - (sum of infinite zero orders): 6 - 2 (D = 0) or 6 - 1.
        assert_eq!(z.len(), if rank1_d { 5 } else { 4 }, "{z:?}");
        for zi in &z {
            let gap = pencil_rank_gap(&sys, *zi);
            assert!(gap < 1e-12, "zero {zi}: gap {gap:e}");
        }
    }
}

#[test]
fn errors_are_typed() {
    let a = DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 0.0, -2.0]);
    let b = DMatrix::from_row_slice(2, 1, &[1.0, 1.0]);
    let cm0 = DMatrix::zeros(1, 2);
    let d = DMatrix::zeros(1, 1);
    // G = 0: every s is an invariant zero.
    assert_eq!(
        transmission_zeros(&a, &b, &cm0, &d),
        Err(LinalgError::Degenerate)
    );
    // G = 1/(s+1) - 1/(s+1) = 0 with nonzero C.
    let cm = DMatrix::from_row_slice(1, 2, &[1.0, -1.0]);
    let a1 = DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 0.0, -1.0]);
    assert_eq!(
        transmission_zeros(&a1, &b, &cm, &d),
        Err(LinalgError::Degenerate)
    );
    // Static zero gain.
    let e = DMatrix::zeros(0, 0);
    assert_eq!(
        transmission_zeros(&e, &DMatrix::zeros(0, 1), &DMatrix::zeros(1, 0), &d),
        Err(LinalgError::Degenerate)
    );
    // Static nonzero gain: no zeros, K = D.
    let (b0, c0) = (DMatrix::zeros(0, 1), DMatrix::zeros(1, 0));
    let d1 = DMatrix::from_element(1, 1, 2.0);
    assert_eq!(transmission_zeros(&e, &b0, &c0, &d1), Ok(vec![]));
    assert_eq!(siso_gain(&e, &b0, &c0, &d1, &[], &[]), Ok(2.0));
    let bad = [
        transmission_zeros(&a, &DMatrix::zeros(3, 1), &cm, &d),
        transmission_zeros(
            &a,
            &DMatrix::zeros(2, 2),
            &DMatrix::zeros(1, 2),
            &DMatrix::zeros(1, 2),
        ),
        transmission_zeros(
            &a,
            &DMatrix::zeros(2, 0),
            &DMatrix::zeros(0, 2),
            &DMatrix::zeros(0, 0),
        ),
    ];
    for r in bad {
        assert!(matches!(r, Err(LinalgError::InvalidInput { .. })), "{r:?}");
    }
    let mut an = a.clone();
    an[(0, 1)] = f64::INFINITY;
    assert_eq!(
        transmission_zeros(&an, &b, &cm, &d),
        Err(LinalgError::NonFinite)
    );
    // Wrong poles for the gain.
    let cm = DMatrix::from_row_slice(1, 2, &[1.0, 2.0]);
    let z = transmission_zeros(&a, &b, &cm, &d).unwrap();
    assert!(matches!(
        siso_gain(&a, &b, &cm, &d, &z, &reals(&[-1.0, -3.0])),
        Err(LinalgError::GainMismatch { .. })
    ));
    assert!(matches!(
        siso_gain(
            &a,
            &DMatrix::zeros(2, 2),
            &DMatrix::zeros(2, 2),
            &DMatrix::zeros(2, 2),
            &z,
            &[]
        ),
        Err(LinalgError::InvalidInput { .. })
    ));
}

/// Random SISO system of order n with relative degree `r` (r = 0: random
/// D; r >= 1: D = 0 and C orthogonal to B, AB, ..., A^(r-2) B).
fn random_siso(entries: &[f64], n: usize, r: usize, dval: f64) -> System {
    let a = DMatrix::from_row_slice(n, n, &entries[..n * n]);
    let b = DMatrix::from_row_slice(n, 1, &entries[n * n..n * n + n]);
    let mut cm = DMatrix::from_row_slice(1, n, &entries[n * n + n..n * n + 2 * n]);
    // Orthonormal basis of span{B, AB, ..., A^(r-2) B}; C projected off it.
    let mut basis: Vec<DMatrix<f64>> = vec![];
    let mut kv = b.clone();
    for _ in 1..r {
        let mut q = kv.clone();
        for _ in 0..2 {
            for e in &basis {
                q -= e * (e.transpose() * &q)[(0, 0)];
            }
        }
        q /= q.norm();
        basis.push(q);
        kv = &a * kv;
    }
    for _ in 0..2 {
        for e in &basis {
            cm -= e.transpose() * (&cm * e)[(0, 0)];
        }
    }
    let d = if r == 0 { dval } else { 0.0 };
    (a, b, cm, DMatrix::from_element(1, 1, d))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]
    /// `C (sI - A)^-1 B + D = K prod(s - z) / prod(s - p)` at test points
    /// other than those `siso_gain` uses, to 1e-8 relative. Draws are
    /// skipped (prop_assume) when ill conditioned: A with an eigenvector
    /// matrix of condition > 1e6, or a test point closer than 5% of the
    /// spectral scale to a pole or zero.
    #[test]
    fn zpk_form_reproduces_transfer_function(
        entries in proptest::collection::vec(-1.0f64..1.0, 8 * 8 + 16),
        n in 1usize..=8,
        r in 0usize..=3,
        dval in 0.2f64..2.0,
    ) {
        let r = r.min(n);
        let sys = random_siso(&entries, n, r, dval);
        let (a, b, cm, d) = &sys;
        let ev = eigen(a);
        prop_assume!(ev.is_ok());
        let ev = ev.unwrap();
        let cond = ev.right.norm() * ev.left.norm();
        prop_assume!(cond < 1e6);
        let p = ev.values.clone();
        let z = transmission_zeros(a, b, cm, d);
        prop_assume!(!matches!(z, Err(LinalgError::Degenerate)));
        let z = z.unwrap();
        // Number of zeros = n - relative degree (generically).
        // Number of zeros = n - relative degree. C is orthogonalized in
        // floating point, so C A^k B ~ eps instead of 0 and a zero near
        // ||A|| / eps may be reported: count |z| > 1e10 scale as infinite.
        let scale = p.iter().map(|q| q.norm()).fold(1.0, f64::max);
        let nfinite = z.iter().filter(|q| q.norm() < 1e10 * scale).count();
        prop_assert_eq!(nfinite + r, n, "zeros {:?} for n = {}, r = {}", z, n, r);
        let k = siso_gain(a, b, cm, d, &z, &p).unwrap();
        for s in [c(0.3, 0.9), c(-0.7, 0.4), c(0.05, -0.6), c(1.7, 0.0)] {
            let s = s * scale;
            let gap = p.iter().chain(&z).map(|q| (s - q).norm()).fold(f64::INFINITY, f64::min);
            if gap < 0.05 * scale {
                continue;
            }
            let g = eval_siso(a, b, cm, d, s).unwrap();
            let mut zpk = c(k, 0.0);
            for zi in &z { zpk *= s - zi; }
            for pi in &p { zpk /= s - pi; }
            let err = (g - zpk).norm() / g.norm();
            prop_assert!(err < 1e-8, "s = {s}: G = {g}, zpk = {zpk}, rel err {err:e}; z = {z:?}, p = {p:?}");
        }
    }
}

/// Large pencils (faer's real QZ without eigenvectors loses most eigenvalues
/// from about n = 40 on): a biproper SISO system of 60 states, whose zeros
/// are the eigenvalues of `A - B C / D` (an independent computation), and a
/// strictly proper one of 60 states with `C B != 0` (59 zeros).
#[test]
fn large_systems_keep_every_zero() {
    let mut rng = Lcg(97);
    let n = 60;
    let a = rng.mat(n, n) - DMatrix::identity(n, n) * 3.0;
    let b = rng.mat(n, 1);
    let cm = rng.mat(1, n);
    let d = DMatrix::from_element(1, 1, 0.7);
    let z = transmission_zeros(&a, &b, &cm, &d).unwrap();
    let want = poles(&(&a - &b * &cm / 0.7));
    // tolerance: both sides are backward stable eigenvalue computations of
    // well-conditioned random matrices (|z| ~ 5)
    assert_zeros(&z, &want, 1e-9);
    let z = transmission_zeros(&a, &b, &cm, &DMatrix::zeros(1, 1)).unwrap();
    assert_eq!(z.len(), n - 1, "relative degree 1");
    for zi in &z {
        let gap = pencil_rank_gap(
            &(a.clone(), b.clone(), cm.clone(), DMatrix::zeros(1, 1)),
            *zi,
        );
        assert!(gap < 1e-11, "zero {zi}: gap {gap:e}");
    }
}
