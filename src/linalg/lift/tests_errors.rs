//! Typed errors of the lift: repeated, nearly defective and invalid input
//! (split from `tests.rs`).

use super::tests::{dual_c, nearest};
use super::*;
use crate::linalg::eigen::eigen;
use num_dual::{Dual64, HyperDual64};

use crate::testutil::Lcg;

/// `S diag-blocks S^-1` for a random, well-conditioned `S`.
fn similar(blocks: &DMatrix<f64>, seed: u64) -> DMatrix<f64> {
    let n = blocks.nrows();
    let s = DMatrix::identity(n, n) + Lcg(seed).mat(n, n) * 0.3;
    let si = s.clone().try_inverse().expect("invertible");
    s * blocks * si
}

fn block_diag(blocks: &[DMatrix<f64>]) -> DMatrix<f64> {
    let n: usize = blocks.iter().map(|b| b.nrows()).sum();
    let mut m = DMatrix::zeros(n, n);
    let mut o = 0;
    for b in blocks {
        m.view_mut((o, o), (b.nrows(), b.nrows())).copy_from(b);
        o += b.nrows();
    }
    m
}

#[test]
fn linalg_lift_repeated_eigenvalue_is_a_typed_error() {
    // Two identical oscillator blocks (double pair -0.5 +- 2i) and two
    // distinct real eigenvalues, mixed by a similarity transform.
    let b = DMatrix::from_row_slice(2, 2, &[-0.5, 2.0, -2.0, -0.5]);
    let c = DMatrix::from_row_slice(2, 2, &[-1.0, 0.5, 0.0, -3.0]);
    let a0 = similar(&block_diag(&[b.clone(), b, c]), 5);
    let e = eigen(&a0).expect("semisimple: diagonalizable");
    let a = a0.map(|x| Dual64::new(x, 0.0)) + Lcg(9).mat(6, 6).map(|x| Dual64::new(0.0, x));
    let each = lift_each(&a, &e).expect("valid input");
    let mut repeated = 0;
    for (i, r) in each.iter().enumerate() {
        let double = (e.values[i].re + 0.5).abs() < 1e-6;
        match r {
            Err(LinalgError::RepeatedEigenvalue {
                index,
                other,
                separation,
            }) => {
                assert!(double, "only the double pair may fail, got {i}");
                assert_eq!(*index, i);
                assert!((e.values[*other] - e.values[i]).norm() < 1e-6);
                assert!(*separation < 1e-8);
                repeated += 1;
            }
            Ok(p) => {
                assert!(!double, "index {i} of the double pair was lifted");
                let (v, _) = dual_c(&p.value);
                assert!(v.im == 0.0 && (v.re + 1.0).abs().min((v.re + 3.0).abs()) < 1e-10);
            }
            Err(other) => panic!("unexpected error {other}"),
        }
    }
    assert_eq!(repeated, 4);
    assert!(matches!(
        lift_all(&a, &e),
        Err(LinalgError::RepeatedEigenvalue { .. })
    ));
    assert!(matches!(
        lift_pair(&a, &e, 1),
        Err(LinalgError::RepeatedEigenvalue { index: 1, .. })
    ));

    // A real semisimple double eigenvalue on a triangular matrix.
    let t = DMatrix::from_row_slice(3, 3, &[2.0, 1.0, 0.0, 0.0, 3.0, 0.0, 0.0, 0.0, 2.0]);
    let e = eigen(&t).expect("diagonalizable");
    let each = lift_each(&t, &e).expect("valid input");
    for (i, r) in each.iter().enumerate() {
        if e.values[i].re == 2.0 {
            assert!(matches!(r, Err(LinalgError::RepeatedEigenvalue { index, .. }) if *index == i));
        } else {
            assert!(r.is_ok());
        }
    }
}

/// `A = S J S^-1` with `J = [[1, 1], [eta, 1 + d]]`, `S = [[1, 1], [1, -1]]`,
/// `S^-1 = S / 2`, formed exactly in f64 for dyadic `d`. With `eta` the
/// parameter, at `eta = 0`: `lambda = 1` has `dlambda/deta = -1/d`,
/// `d2lambda/deta2 = 2/d^3` (from `lambda = 1 + d/2 - sqrt(d^2/4 + eta)`).
fn near_jordan(d: f64) -> DMatrix<HyperDual64> {
    let s = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 1.0, -1.0]).map(HyperDual64::from);
    let si = &s * HyperDual64::from(0.5);
    let c = HyperDual64::from;
    let eta = HyperDual64::new(0.0, 1.0, 1.0, 0.0);
    let j = DMatrix::from_row_slice(2, 2, &[c(1.0), c(1.0), eta, c(1.0 + d)]);
    &s * j * si
}

#[test]
fn linalg_lift_nearly_defective_eigenvalue_is_a_typed_error() {
    let eps = 1.1e-16;
    let loose = LiftOptions {
        separation_tol: 0.0,
        condition_tol: f64::INFINITY,
    };
    for e in [4, 8, 12, 14, 16, 18, 20, 22, 24, 26] {
        let d = 2f64.powi(-e);
        let a = near_jordan(d);
        let a0 = a.map(|x| x.re);
        // eigen() itself may already reject the closest cases as defective
        // (inverse iteration cannot separate eigenvectors ~1e-6 apart in
        // angle): that is the typed outcome too.
        let eg = match eigen(&a0) {
            Ok(eg) => eg,
            Err(LinalgError::Defective { .. }) if e >= 16 => continue,
            Err(err) => panic!("2^-{e}: eigen failed: {err}"),
        };
        let i = nearest(&eg.values, Complex::new(1.0, 0.0));
        let c = pair_conditioning(&a0, &eg, i).expect("valid");
        let strict = lift_pair(&a, &eg, i);
        // With the thresholds disabled the derivative is computed anyway, and
        // its error must stay within the derivative condition estimate.
        let rel = |x: f64, exact: f64| (x - exact).abs() / exact.abs();
        let (e1, e2) = match lift_pair_with(&a, &eg, i, &loose) {
            Ok(l) => (
                rel(l.value.re.eps1, -1.0 / d),
                rel(l.value.re.eps1eps2, 2.0 / d.powi(3)),
            ),
            Err(err) => panic!("loose lift of 2^-{e}: {err}"),
        };
        println!(
            "d = 2^-{e}: rel sep {:.1e} kappa {:.1e} cond(J) {:.1e} derivative cond {:.1e} | \
             rel err d1 {e1:.1e} (est {:.1e}) d2 {e2:.1e} | {}",
            c.relative_separation,
            c.eigenvalue_condition,
            c.bordered_condition,
            c.derivative_condition,
            c.derivative_condition * eps,
            match &strict {
                Ok(_) => "Ok".to_string(),
                Err(err) => format!("{err:?}"),
            }
        );
        if c.relative_separation > 1e-6 {
            assert!(
                e1 <= 4.0 * c.derivative_condition * eps + 1e-14,
                "2^-{e}: {e1:e}"
            );
        }
        match (e, &strict) {
            (4..=14, Ok(_)) => assert!(e1 < 1e-6 && e2 < 1e-6),
            (16..=26, Err(LinalgError::IllConditionedEigenpair { index, condition })) => {
                assert_eq!(*index, i);
                assert!(*condition > DEFAULT_CONDITION_TOL);
                assert_eq!(*condition, c.derivative_condition);
            }
            // at the separation threshold (2^-26 ~ 1.5e-8 vs 1e-8 ||A||) the
            // f64 eigenvalues may also be reported as repeated: both are typed
            (25..=26, Err(LinalgError::RepeatedEigenvalue { .. })) => {}
            (_, r) => panic!("2^-{e}: unexpected {r:?}"),
        }
        // The far eigenvalue of a 3x3 extension is unaffected.
        if e == 20 {
            let mut b = DMatrix::from_element(3, 3, HyperDual64::from(0.0));
            b.view_mut((0, 0), (2, 2)).copy_from(&a);
            b[(2, 2)] = HyperDual64::from(-2.0);
            b[(0, 2)] = HyperDual64::from(0.5);
            let eb = eigen(&b.map(|x| x.re)).expect("eigen");
            let each = lift_each(&b, &eb).expect("valid");
            for (j, r) in each.iter().enumerate() {
                assert_eq!(r.is_ok(), eb.values[j].re < 0.0, "{j}: {r:?}");
            }
        }
    }
    // Closer still, and the exact Jordan block: a typed error either from
    // eigen (cond(V) > 1e10) or from the lift, never numbers.
    for d in [2f64.powi(-27), 2f64.powi(-28), 2f64.powi(-40), 0.0] {
        let a = near_jordan(d);
        match eigen(&a.map(|x| x.re)) {
            Err(LinalgError::Defective { .. }) => {}
            Ok(eg) => {
                for r in lift_each(&a, &eg).expect("valid") {
                    assert!(
                        matches!(
                            r,
                            Err(LinalgError::RepeatedEigenvalue { .. }
                                | LinalgError::IllConditionedEigenpair { .. })
                        ),
                        "d = {d:e}: {r:?}"
                    );
                }
            }
            Err(err) => panic!("d = {d:e}: {err}"),
        }
    }
}

#[test]
fn linalg_lift_invalid_input_is_a_typed_error() {
    let a = Lcg(1).mat(4, 4);
    let e = eigen(&a).expect("eigen");
    assert_eq!(
        lift_pair(&a, &e, 4).unwrap_err(),
        LinalgError::IndexOutOfRange { index: 4, len: 4 }
    );
    let b = Lcg(2).mat(5, 5);
    assert!(matches!(
        lift_all(&b, &e),
        Err(LinalgError::DimensionMismatch {
            expected: 4,
            rows: 5,
            cols: 5
        })
    ));
    let c = Lcg(3).mat(4, 4);
    assert!(matches!(
        lift_pair(&c, &e, 0),
        Err(LinalgError::MismatchedDecomposition { index: 0, .. })
    ));
    let mut d = a.map(|x| Dual64::new(x, 1.0));
    d[(1, 2)] = Dual64::new(f64::NAN, 0.0);
    assert_eq!(lift_all(&d, &e).unwrap_err(), LinalgError::NonFinite);
    // 0x0 and 1x1.
    let z = DMatrix::<f64>::zeros(0, 0);
    assert!(lift_all(&z, &eigen(&z).expect("empty"))
        .expect("empty")
        .is_empty());
    let one = DMatrix::from_element(1, 1, Dual64::new(-2.0, 3.0));
    let l = lift_all(&one, &eigen(&one.map(|x| x.re)).expect("1x1")).expect("1x1");
    assert_eq!(
        dual_c(&l[0].value),
        (Complex::new(-2.0, 0.0), Complex::new(3.0, 0.0))
    );
}
