//! The eigen-decomposition (`linalg::eigen`): flexdyn's small-matrix kernel
//! (Hessenberg + Francis QR + substitution) and the faer path, against
//! their contract and two independent eigenvalue solvers (nalgebra's real
//! Schur, faer's `eigenvalues`):
//!
//! - residuals `||A v - lambda v||` and `||w A - lambda w||` relative to
//!   `||A||_F` (backward stability: a small multiple of `n eps`);
//! - `W V = I`, unit right vectors with the largest entry real positive,
//!   conjugate pairs adjacent (`Im > 0` first, exactly conjugate vectors),
//!   eigenvalues sorted by modulus then real part;
//! - eigenvalues against nalgebra's and faer's to `100 n eps kappa_i ||A||`
//!   (`kappa_i = ||w_i|| ||v_i|| / |w_i v_i|`, the eigenvalue's condition
//!   number: the first-order error bound of a backward-stable solver, with
//!   a factor 100 for the two solvers' own constants);
//! - sizes 1..40, and structured cases: zero, identity, repeated,
//!   defective, already triangular, 2x2 rotation blocks, companion,
//!   reducible, graded, huge and tiny scale; a property test.

use flexdyn::linalg::eigen::Kernel;
use flexdyn::linalg::{eigen, Eigen, EigenWorkspace, LinalgError};
use flexdyn::testing::Rng;
use nalgebra::{Complex, DMatrix};
use proptest::prelude::*;

const EPS: f64 = f64::EPSILON;

fn cplx(a: &DMatrix<f64>) -> DMatrix<Complex<f64>> {
    a.map(|x| Complex::new(x, 0.0))
}

/// `||A||_F` without overflow or underflow.
fn fro(a: &DMatrix<f64>) -> f64 {
    let m = a.amax();
    if m == 0.0 {
        return 0.0;
    }
    m * (a / m).norm()
}

/// Every property of the contract; returns the largest relative residual.
fn check_contract(a: &DMatrix<f64>, e: &Eigen, label: &str) -> f64 {
    let n = a.nrows();
    assert_eq!(e.len(), n, "{label}");
    assert_eq!(e.right.shape(), (n, n), "{label}");
    assert_eq!(e.left.shape(), (n, n), "{label}");
    let anorm = fro(a).max(f64::MIN_POSITIVE);
    let s = a.amax().max(f64::MIN_POSITIVE);
    let ac = cplx(&(a / s));
    let mut worst: f64 = 0.0;
    for i in 0..n {
        let lam = e.values[i];
        let v = e.right.column(i);
        let w = e.left.row(i);
        // unit 2-norm, largest entry real and positive
        assert!(
            (v.norm() - 1.0).abs() < 1e-14,
            "{label}: |v_{i}| = {}",
            v.norm()
        );
        let (kmax, vmax) =
            v.iter().enumerate().fold(
                (0, 0.0),
                |b, (k, z)| if z.norm() > b.1 { (k, z.norm()) } else { b },
            );
        assert!(
            v[kmax].re > 0.0 && v[kmax].im.abs() <= 1e-15 * vmax,
            "{label}: largest entry of v_{i} is {}",
            v[kmax]
        );
        // (on A / max|a_ij|: residuals of huge or tiny matrices stay finite)
        let r = (&ac * v - v * (lam / s)).norm() / (anorm / s);
        // (relative to ||W||_F: rows of V^-1, the fallback's left vectors,
        // have residuals ~ eps ||A|| ||W||)
        let rl = (w * &ac - w * (lam / s)).norm() / (anorm / s * e.left.norm());
        worst = worst.max(r).max(rl);
        // backward stable: residual a small multiple of n eps ||A||
        assert!(
            r < 50.0 * n as f64 * EPS,
            "{label}: right residual {r:e} of {lam}"
        );
        // (a row of V^-1 has residual <= ||W|| eps ||A|| ||W||: looser by
        // ||W||_F / sqrt(n) ~ 1 for well-conditioned V)
        let wscale = (e.left.norm() / (n as f64).sqrt()).max(1.0);
        assert!(
            rl < 50.0 * n as f64 * EPS * wscale,
            "{label}: left residual {rl:e} of {lam}"
        );
        let wv: Complex<f64> = (0..n).map(|k| w[k] * v[k]).sum();
        let cond = e.right.norm() * e.left.norm();
        assert!(
            (wv - 1.0).norm() < 1e-14 * n as f64 * cond + 1e-12,
            "{label}: w v = {wv}, cond {cond:e}"
        );
        if lam.im != 0.0 {
            // pairs adjacent, Im > 0 first, exactly conjugate
            let (p, q) = if lam.im > 0.0 { (i, i + 1) } else { (i - 1, i) };
            assert!(
                e.values[p].im > 0.0 && e.values[q] == e.values[p].conj(),
                "{label}: pair {p} {q}: {} {}",
                e.values[p],
                e.values[q]
            );
            assert_eq!(
                e.right.column(q),
                e.right.column(p).map(|z| z.conj()),
                "{label}"
            );
            assert_eq!(e.left.row(q), e.left.row(p).map(|z| z.conj()), "{label}");
        }
        if i > 0 {
            // by modulus (ties within round-off in either order)
            let (m0, m1) = ((e.values[i - 1] / s).norm(), (lam / s).norm());
            assert!(
                m0 <= m1 * (1.0 + 8.0 * EPS) + 1e-300,
                "{label}: order at {i}"
            );
        }
    }
    let cond = e.right.norm() * e.left.norm();
    let wv = &e.left * &e.right - DMatrix::identity(n, n);
    // eps-level for separated eigenvalues; pairs closer than 1e-5 ||A||
    // are made biorthogonal to 1e-10 (or W = V^-1), farther ones reach
    // ~eps ||A|| / gap <= 2e-11 times their condition numbers
    assert!(
        wv.norm() < 1e-14 * cond * n as f64 + 1e-10,
        "{label}: |W V - I| = {:e}, cond {cond:e}",
        wv.norm()
    );
    worst
}

/// Condition number `||w_i|| ||v_i|| / |w_i v_i|` of each eigenvalue.
fn kappas(e: &Eigen) -> Vec<f64> {
    (0..e.len())
        .map(|i| e.left.row(i).norm() * e.right.column(i).norm())
        .collect()
}

/// Each of `ours` matched (nearest first, one to one) in `theirs` within
/// `100 n eps kappa_i ||A||_F`.
fn assert_same_values(a: &DMatrix<f64>, e: &Eigen, theirs: &[Complex<f64>], who: &str) {
    let n = a.nrows();
    assert_eq!(theirs.len(), n, "{who}");
    let anorm = fro(a);
    let kap = kappas(e);
    let mut used = vec![false; n];
    for (i, z) in e.values.iter().enumerate() {
        let (k, d) = theirs
            .iter()
            .enumerate()
            .filter(|(k, _)| !used[*k])
            .map(|(k, t)| (k, (t - z).norm()))
            .fold(
                (usize::MAX, f64::INFINITY),
                |b, x| if x.1 < b.1 { x } else { b },
            );
        let tol = 100.0 * n as f64 * EPS * kap[i] * anorm;
        assert!(
            d <= tol,
            "{who}: eigenvalue {z} (kappa {:e}) off by {d:e} > {tol:e}",
            kap[i]
        );
        used[k] = true;
    }
}

/// nalgebra's eigenvalues (its real Schur, capped at 1000 n iterations:
/// without exceptional shifts it can cycle forever, e.g. on the coupled
/// rotation blocks below); `None` if it does not converge.
fn nalgebra_values(a: &DMatrix<f64>) -> Option<Vec<Complex<f64>>> {
    let n = a.nrows();
    let schur = a.clone().try_schur(EPS, 1000 * n.max(1))?;
    Some(schur.complex_eigenvalues().iter().copied().collect())
}

fn faer_values(a: &DMatrix<f64>) -> Vec<Complex<f64>> {
    let n = a.nrows();
    let m = faer::Mat::<f64>::from_fn(n, n, |i, j| a[(i, j)]);
    m.eigenvalues()
        .expect("faer converges")
        .iter()
        .map(|z| Complex::new(z.re, z.im))
        .collect()
}

/// 2-norm condition number of faer's (independently computed) eigenvector
/// matrix, columns scaled to unit norm.
fn faer_vector_condition(a: &DMatrix<f64>) -> f64 {
    let n = a.nrows();
    let m = faer::Mat::<f64>::from_fn(n, n, |i, j| a[(i, j)]);
    let Ok(evd) = m.eigen() else {
        return f64::INFINITY;
    };
    let mut u = evd.U().to_owned();
    for j in 0..n {
        let nrm = (0..n).map(|i| u[(i, j)].norm_sqr()).sum::<f64>().sqrt();
        for i in 0..n {
            u[(i, j)] /= nrm;
        }
    }
    // (faer's SVD: nalgebra's, uncapped, can cycle on such matrices)
    match u.singular_values() {
        Ok(sv) => {
            sv.iter().fold(0.0f64, |m, x| m.max(*x))
                / sv.iter().fold(f64::INFINITY, |m, x| m.min(*x))
        }
        Err(_) => f64::INFINITY,
    }
}

fn with(kernel: Kernel, a: &DMatrix<f64>) -> Result<Eigen, LinalgError> {
    let mut out = Eigen::default();
    EigenWorkspace::new().eigen_with(a, &mut out, kernel)?;
    Ok(out)
}

#[test]
fn random_matrices_of_sizes_1_to_40_both_kernels() {
    let mut worst: f64 = 0.0;
    for n in 1..=40 {
        for seed in 0..3 {
            let a = Rng(1000 * n as u64 + seed).matrix(n, n);
            let nal = nalgebra_values(&a).expect("nalgebra converges on random matrices");
            let fae = faer_values(&a);
            for kernel in [Kernel::Small, Kernel::Faer] {
                let label = format!("n {n} seed {seed} {kernel:?}");
                let e = with(kernel, &a).unwrap_or_else(|err| panic!("{label}: {err}"));
                worst = worst.max(check_contract(&a, &e, &label));
                assert_same_values(&a, &e, &nal, &format!("{label} vs nalgebra"));
                assert_same_values(&a, &e, &fae, &format!("{label} vs faer"));
            }
            // the default dispatch is the small kernel at these sizes
            let auto = eigen(&a).expect("eigen");
            let small = with(Kernel::Small, &a).expect("eigen");
            assert_eq!(auto.values, small.values);
            assert_eq!(auto.right, small.right);
        }
    }
    println!("largest relative residual over sizes 1..40: {worst:.2e}");
}

#[test]
fn kernels_agree_on_aircraft_matrices_up_to_204_states() {
    // The random aircraft's fully elastic A (the sweep's matrices): both
    // kernels give the same eigenvalues (to the bound above) and, the
    // eigenvalues being simple, the same normalized vectors (to
    // kappa-scaled round-off).
    for n_modes in [3, 10, 25, 50, 100] {
        let v = flexdyn::testing::random_aircraft(n_modes, 1).expect("valid");
        let a = flexdyn::model::assemble(&v, flexdyn::model::ModelKind::Elastic)
            .expect("model")
            .a;
        let small = with(Kernel::Small, &a).expect("small kernel");
        let large = with(Kernel::Faer, &a).expect("faer");
        check_contract(&a, &small, &format!("{n_modes} modes small"));
        check_contract(&a, &large, &format!("{n_modes} modes faer"));
        assert_same_values(&a, &small, &large.values, &format!("{n_modes} modes"));
        let kap = kappas(&small);
        for (i, k) in kap.iter().enumerate() {
            let d = (small.right.column(i) - large.right.column(i)).norm();
            // vector error ~ eps kappa / gap; gaps here are >= 1e-3 ||A||
            assert!(
                d < 1e-8 * k.max(1.0),
                "{n_modes} modes: v_{i} differs by {d:e}"
            );
        }
    }
}

#[test]
fn structured_matrices() {
    let check = |a: DMatrix<f64>, label: &str| -> Eigen {
        let e = eigen(&a).unwrap_or_else(|err| panic!("{label}: {err}"));
        check_contract(&a, &e, label);
        assert_same_values(&a, &e, &faer_values(&a), &format!("{label} vs faer"));
        match nalgebra_values(&a) {
            Some(nal) => assert_same_values(&a, &e, &nal, &format!("{label} vs nalgebra")),
            None => println!("{label}: nalgebra's Schur does not converge"),
        }
        e
    };
    // 1x1
    let e = check(DMatrix::from_element(1, 1, -2.5), "1x1");
    assert_eq!(e.values[0], Complex::new(-2.5, 0.0));
    // zero matrix and identity: one repeated eigenvalue, any basis
    for n in [2, 5] {
        let e = check(DMatrix::zeros(n, n), "zero");
        assert!(e.values.iter().all(|z| *z == Complex::new(0.0, 0.0)));
        let e = check(DMatrix::identity(n, n) * 3.0, "3 I");
        assert!(e.values.iter().all(|z| *z == Complex::new(3.0, 0.0)));
    }
    // repeated semisimple eigenvalues in a non-diagonal basis
    let q = Rng(5).matrix(6, 6).qr().q();
    let d = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![
        2.0, -1.0, 2.0, 0.5, -1.0, 2.0,
    ]));
    let e = check(&q * d * q.transpose(), "repeated");
    assert_eq!(
        e.values
            .iter()
            .filter(|z| (*z - 2.0).norm() < 1e-12)
            .count(),
        3
    );
    // already upper triangular (distinct) and upper Hessenberg input
    let mut t = Rng(6).matrix(8, 8);
    for j in 0..8 {
        for i in j + 1..8 {
            t[(i, j)] = 0.0;
        }
        t[(j, j)] = j as f64 - 3.5;
    }
    let e = check(t.clone(), "triangular");
    for (k, z) in e.values.iter().enumerate() {
        // exact: no rotation touches an already triangular matrix
        assert!(
            t.diagonal().iter().any(|d| Complex::new(*d, 0.0) == *z),
            "{k}: {z}"
        );
    }
    let mut h = Rng(7).matrix(12, 12);
    for j in 0..12 {
        for i in j + 2..12 {
            h[(i, j)] = 0.0;
        }
    }
    check(h, "Hessenberg");
    // 2x2 rotation blocks [a b; -b a] (exact pairs a +- i b), block diagonal
    // and coupled above the diagonal
    let mut r = DMatrix::zeros(6, 6);
    for (k, (a, b)) in [(-0.1, 3.0), (0.2, 0.5), (-2.0, 40.0)].iter().enumerate() {
        let p = 2 * k;
        r[(p, p)] = *a;
        r[(p + 1, p + 1)] = *a;
        r[(p, p + 1)] = *b;
        r[(p + 1, p)] = -*b;
        if p + 2 < 6 {
            r[(p, p + 2)] = 0.7;
        }
    }
    let e = check(r, "rotation blocks");
    for (a, b) in [(-0.1, 3.0), (0.2, 0.5), (-2.0, 40.0)] {
        assert!(e
            .values
            .iter()
            .any(|z| (z - Complex::new(a, b)).norm() < 1e-13 * b));
    }
    // companion matrix of (s + 1)(s + 2)(s + 3)(s^2 + 2 s + 5)
    let c = [1.0, 8.0, 28.0, 58.0, 67.0, 30.0];
    let mut m = DMatrix::zeros(5, 5);
    for i in 0..4 {
        m[(i + 1, i)] = 1.0;
    }
    for i in 0..5 {
        m[(0, i)] = -c[i + 1];
    }
    let e = check(m, "companion");
    for z in [
        Complex::new(-1.0, 0.0),
        Complex::new(-2.0, 0.0),
        Complex::new(-3.0, 0.0),
        Complex::new(-1.0, 2.0),
    ] {
        assert!(
            e.values.iter().any(|x| (x - z).norm() < 1e-10),
            "{z} in {:?}",
            e.values
        );
    }
    // reducible: block diagonal of random blocks (exact zero subdiagonals)
    let mut b = DMatrix::zeros(9, 9);
    b.view_mut((0, 0), (4, 4)).copy_from(&Rng(8).matrix(4, 4));
    b.view_mut((4, 4), (5, 5))
        .copy_from(&(Rng(9).matrix(5, 5) * 10.0));
    check(b, "reducible");
    // graded: entries 10^(i - j) (residuals relative to ||A||)
    check(
        DMatrix::from_fn(10, 10, |i, j| {
            10f64.powi(i as i32 - j as i32) * (1.0 + 0.1 * (i + 2 * j) as f64)
        }),
        "graded",
    );
}

#[test]
fn huge_and_tiny_scales() {
    // A power of 2 scales exactly (the kernel scales to max |a_ij| ~ 1 by
    // a power of 2 itself): identical vectors, eigenvalues scaled exactly.
    let a = Rng(11).matrix(15, 15);
    let e = eigen(&a).expect("eigen");
    for k in [-1000, -500, 500, 1000] {
        let s = 2f64.powi(k);
        let es = eigen(&(&a * s)).expect("scaled");
        assert_eq!(es.right, e.right, "2^{k}");
        for (x, y) in es.values.iter().zip(&e.values) {
            assert_eq!(*x, y * s, "2^{k}");
        }
    }
    // other factors: same eigenvalues relative to the scale
    for s in [1e150, 1e-150, 3e300, 7e-300] {
        let es = eigen(&(&a * s)).expect("scaled");
        check_contract(&(&a * s), &es, &format!("scale {s:e}"));
        for (x, y) in es.values.iter().zip(&e.values) {
            assert!((x / s - y).norm() < 1e-13 * fro(&a), "{s:e}: {x} vs {y}");
        }
    }
}

#[test]
fn defective_and_bad_input_are_typed_errors() {
    // Jordan blocks and a nearly defective pair (cond(V) > 1e10)
    for a in [
        DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 0.0, 1.0]),
        DMatrix::from_row_slice(3, 3, &[2.0, 1.0, 0.0, 0.0, 2.0, 1.0, 0.0, 0.0, 2.0]),
        DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 1e-24, 1.0]),
    ] {
        for kernel in [Kernel::Auto, Kernel::Small, Kernel::Faer] {
            assert!(
                matches!(with(kernel, &a), Err(LinalgError::Defective { .. })),
                "{kernel:?}: {a}"
            );
        }
    }
    let mut a = Rng(3).matrix(4, 4);
    a[(2, 1)] = f64::INFINITY;
    assert_eq!(eigen(&a).unwrap_err(), LinalgError::NonFinite);
    assert!(matches!(
        eigen(&DMatrix::zeros(3, 2)),
        Err(LinalgError::DimensionMismatch { .. })
    ));
    let e = eigen(&DMatrix::zeros(0, 0)).expect("empty");
    assert!(e.is_empty());
}

#[test]
fn workspace_reuse_gives_identical_results() {
    // One workspace and one output across sizes and kernels: bitwise the
    // same as fresh decompositions, and the output's storage is reused.
    let mut ws = EigenWorkspace::new();
    let mut out = Eigen::default();
    for (k, n) in [10, 10, 4, 24, 10, 150, 10].iter().enumerate() {
        let a = Rng(50 + k as u64).matrix(*n, *n);
        let ptr = out.right.as_ptr();
        let same_size = out.right.nrows() == *n;
        ws.eigen_into(&a, &mut out).expect("eigen");
        let fresh = eigen(&a).expect("eigen");
        assert_eq!(out.values, fresh.values);
        assert_eq!(out.right, fresh.right);
        assert_eq!(out.left, fresh.left);
        if same_size {
            assert_eq!(out.right.as_ptr(), ptr, "storage reused at n = {n}");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    /// Random sizes, scales and sparsity patterns (zeros make reducible
    /// and nearly triangular matrices): the contract and faer's eigenvalues.
    /// Draws reported `Defective` (sparse draws can have nearly defective
    /// zero eigenvalues) must be confirmed by faer's own eigenvectors: their
    /// (column-normalized) matrix has a 2-norm condition number above 1e7
    /// (`Defective` means `||V||_F ||W||_F > 1e10`, at most `n` times the
    /// 2-norm condition number of the same V).
    #[test]
    fn decompositions_satisfy_the_contract(
        n in 1usize..=30,
        seed in any::<u64>(),
        scale in -3i32..=3,
        density in 0.1f64..=1.0,
    ) {
        let mut rng = Rng(seed);
        let a = DMatrix::from_fn(n, n, |_, _| {
            let keep = 0.5 * (rng.uniform() + 1.0) < density;
            if keep { rng.uniform() * 10f64.powi(scale) } else { 0.0 }
        });
        match eigen(&a) {
            Ok(e) => {
                check_contract(&a, &e, "proptest");
                assert_same_values(&a, &e, &faer_values(&a), "proptest vs faer");
            }
            Err(LinalgError::Defective { .. }) => {
                let cond = faer_vector_condition(&a);
                prop_assert!(cond > 1e7, "defective, but faer's eigenvectors have cond {:e}", cond);
            }
            Err(err) => prop_assert!(false, "{}", err),
        }
    }
}

/// Two identical, decoupled oscillators beside a short-period block: a
/// double complex pair whose 2x2 Schur pivot is a determinant of rounding
/// size. The substituted vector once came out with residual 0.5; the
/// residual check now sends it to the fallback. Both kernels must meet the
/// contract (residuals, `W V = I`).
#[test]
fn exactly_repeated_complex_pair_both_kernels() {
    // (not w = 1: the eigenvector entries eta, etadot then tie in modulus
    // and "largest entry" is decided by rounding)
    for w in [2.0 * std::f64::consts::PI * 7.0, 3.0, 250.0] {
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
        for kernel in [Kernel::Small, Kernel::Faer] {
            let e = with(kernel, &a).expect("eigen");
            check_contract(&a, &e, &format!("twins w = {w}, {kernel:?}"));
        }
    }
}
