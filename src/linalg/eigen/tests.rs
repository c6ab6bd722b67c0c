//! Unit tests of the eigen-decomposition (small kernel and faer path).
use super::*;

fn check(a: &DMatrix<f64>) -> Eigen {
    let e = eigen(a).expect("decomposable");
    let ac = a.map(|x| Complex::new(x, 0.0));
    for i in 0..e.len() {
        let v = e.right.column(i);
        let r = &ac * v - v * e.values[i];
        assert!(
            r.norm() < 1e-12 * (1.0 + a.norm()),
            "right residual {}",
            r.norm()
        );
        let w = e.left.row(i);
        let r = w * &ac - w * e.values[i];
        assert!(
            r.norm() < 1e-10 * (1.0 + a.norm()),
            "left residual {}",
            r.norm()
        );
    }
    let id = &e.left * &e.right;
    assert!((id - DMatrix::identity(e.len(), e.len())).norm() < 1e-12);
    e
}

#[test]
fn damped_oscillator_pair() {
    // x'' + 2 zeta w x' + w^2 x = 0 with w = 3, zeta = 0.1
    let (w, z) = (3.0, 0.1);
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, -2.0 * z * w]);
    let e = check(&a);
    assert!(e.values[0].im > 0.0);
    assert!((e.values[0].norm() - w).abs() < 1e-12);
    assert!((-e.values[0].re / e.values[0].norm() - z).abs() < 1e-12);
    assert_eq!(e.values[1], e.values[0].conj());
}

#[test]
fn mixed_real_and_complex() {
    let a = DMatrix::from_row_slice(
        4,
        4,
        &[
            -1.0, 2.0, 0.3, 0.0, -3.0, -0.5, 0.0, 1.0, 0.0, 0.2, -4.0, 0.0, 0.1, 0.0, 0.0, -7.0,
        ],
    );
    let e = check(&a);
    let tr: f64 = e.values.iter().map(|z| z.re).sum();
    assert!((tr - a.trace()).abs() < 1e-12);
}

#[test]
fn random_matrices_of_many_sizes() {
    // residuals of every right and left pair, W V = I, trace and
    // determinant-free invariants (sum of eigenvalues = trace)
    for n in 1..=12 {
        for seed in 0..8 {
            let a = crate::testutil::Lcg(1000 * n as u64 + seed).mat(n, n) * 10.0;
            let e = check(&a);
            let tr: f64 = e.values.iter().map(|z| z.re).sum();
            assert!(
                (tr - a.trace()).abs() < 1e-10 * (1.0 + a.norm()),
                "n {n} seed {seed}"
            );
            let im: f64 = e.values.iter().map(|z| z.im).sum();
            assert!(im.abs() < 1e-12 * (1.0 + a.norm()), "conjugate pairs");
        }
    }
}

#[test]
fn semisimple_repeated_eigenvalue_falls_back_to_inverse_iteration() {
    // diag(2, 3, 2) with coupling: the back-substitution pivot vanishes
    // for the second copy of 2; the checked fallback still gives a basis.
    let a = DMatrix::from_row_slice(3, 3, &[2.0, 1.0, 0.0, 0.0, 3.0, 0.0, 0.0, 0.0, 2.0]);
    let e = check(&a);
    assert_eq!(
        e.values
            .iter()
            .filter(|z| (z.re - 2.0).abs() < 1e-12)
            .count(),
        2
    );
}

#[test]
fn defective_matrix_is_reported() {
    let a = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 0.0, 1.0]);
    assert!(matches!(eigen(&a), Err(LinalgError::Defective { .. })));
}

#[test]
fn nan_is_reported() {
    let a = DMatrix::from_row_slice(1, 1, &[f64::NAN]);
    assert_eq!(eigen(&a).unwrap_err(), LinalgError::NonFinite);
}
