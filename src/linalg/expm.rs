//! Matrix exponential and exact zero-order-hold discretization.
//!
//! - [`expm`]: scaling and squaring with diagonal Padé approximants of degree
//!   3, 5, 7, 9 or 13, chosen from the 1-norm of the matrix, after
//!   N. J. Higham, "The scaling and squaring method for the matrix exponential
//!   revisited", SIAM J. Matrix Anal. Appl. 26(4):1179-1193, 2005
//!   (Algorithm 2.3 there).
//! - [`zoh`]: `Ad = e^{A dt}`, `Bd = int_0^dt e^{A s} ds B` from one exponential
//!   of the augmented matrix `[[A, B], [0, 0]] dt`, after C. F. Van Loan,
//!   "Computing integrals involving the matrix exponential", IEEE Trans.
//!   Automat. Control 23(3):395-404, 1978. No inverse of `A` is involved, so
//!   singular `A` (integrators, rigid-body modes) is fine.

use nalgebra::DMatrix;

use super::LinalgError;
use crate::Scalar;

/// Padé degrees tried before scaling, with Higham's (2005, Table 2.3)
/// thresholds `theta_m`: for `||A||_1 <= theta_m` the degree-`m` diagonal
/// Padé approximant is accurate to unit roundoff in exact arithmetic.
const THETA: [(usize, f64); 4] = [
    (3, 1.495585217958292e-2),
    (5, 2.53939833006323e-1),
    (7, 9.504178996162932e-1),
    (9, 2.097847961257068e0),
];
/// `theta_13` (Higham 2005, Table 2.3).
const THETA_13: f64 = 5.371920351148152e0;

/// Coefficients `b_0..b_m` of the numerator `p_m(x) = sum b_j x^j` of the
/// `[m/m]` Padé approximant of `e^x` (the denominator is `p_m(-x)`); Higham
/// (2005), Eq. 2.2 / Algorithm 2.3, scaled so that `b_m = 1`.
const B3: [f64; 4] = [120.0, 60.0, 12.0, 1.0];
const B5: [f64; 6] = [30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0];
const B7: [f64; 8] = [
    17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0,
];
const B9: [f64; 10] = [
    17643225600.0,
    8821612800.0,
    2075673600.0,
    302702400.0,
    30270240.0,
    2162160.0,
    110880.0,
    3960.0,
    90.0,
    1.0,
];
const B13: [f64; 14] = [
    64764752532480000.0,
    32382376266240000.0,
    7771770303897600.0,
    1187353796428800.0,
    129060195264000.0,
    10559470521600.0,
    670442572800.0,
    33522128640.0,
    1323241920.0,
    40840800.0,
    960960.0,
    16380.0,
    182.0,
    1.0,
];

/// Matrix 1-norm (largest absolute column sum).
pub(crate) fn norm1(a: &DMatrix<f64>) -> f64 {
    a.column_iter()
        .map(|c| c.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Matrix exponential `e^A` of a real square matrix.
///
/// Scaling and squaring with Padé approximants (Higham 2005, Algorithm 2.3):
/// if `||A||_1 <= theta_m` for `m` in 3, 5, 7, 9 the `[m/m]` approximant is
/// used directly; otherwise `A` is scaled by `2^-s` so that
/// `||A / 2^s||_1 <= theta_13`, the `[13/13]` approximant is evaluated with 6
/// matrix products, and the result is squared `s` times.
///
/// Errors: [`LinalgError::InvalidInput`] for a non-square matrix,
/// [`LinalgError::NonFinite`] for NaN/infinite entries,
/// [`LinalgError::Singular`] if the Padé denominator cannot be factorized
/// (cannot happen in exact arithmetic for `||A||_1 <= theta_13`), and
/// [`LinalgError::Overflow`] if the result does not fit in `f64`.
pub fn expm(a: &DMatrix<f64>) -> Result<DMatrix<f64>, LinalgError> {
    expm_t(a)
}

/// [`expm`] of a matrix in any [`Scalar`] (dual numbers: exact
/// derivatives of `e^A`); the degree and scaling are chosen on the f64
/// parts, so for `f64` it is [`expm`] itself.
pub fn expm_t<T: Scalar>(a: &DMatrix<T>) -> Result<DMatrix<T>, LinalgError> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(LinalgError::InvalidInput {
            what: format!("expm: matrix must be square, got {}x{}", n, a.ncols()),
        });
    }
    if a.iter().any(|x| !x.re().is_finite()) {
        return Err(LinalgError::NonFinite);
    }
    if n == 0 {
        return Ok(DMatrix::zeros(0, 0));
    }
    let norm = norm1(&a.map(|x| x.re()));
    let ident = DMatrix::<T>::identity(n, n);

    for &(m, theta) in &THETA {
        if norm <= theta {
            let a2 = a * a;
            let (u, v) = match m {
                3 => pade_uv(a, &ident, &[&a2], &B3),
                5 => {
                    let a4 = &a2 * &a2;
                    pade_uv(a, &ident, &[&a2, &a4], &B5)
                }
                7 => {
                    let a4 = &a2 * &a2;
                    let a6 = &a4 * &a2;
                    pade_uv(a, &ident, &[&a2, &a4, &a6], &B7)
                }
                _ => {
                    let a4 = &a2 * &a2;
                    let a6 = &a4 * &a2;
                    let a8 = &a4 * &a4;
                    pade_uv(a, &ident, &[&a2, &a4, &a6, &a8], &B9)
                }
            };
            return finish(pade_solve(&u, &v)?);
        }
    }

    // Scaling: smallest s >= 0 with ||A||_1 / 2^s <= theta_13 (Higham 2005,
    // Algorithm 2.3, line 9). `norm` is finite, so s <= 1024 and 2^-s is
    // representable (as a subnormal at worst) when split in two factors.
    let s = (norm / THETA_13).log2().ceil().max(0.0) as i32;
    let (scale1, scale2) = (0.5f64.powi(s / 2), 0.5f64.powi(s - s / 2));
    let a1 = a * T::cst(scale1) * T::cst(scale2);
    let a2 = &a1 * &a1;
    let a4 = &a2 * &a2;
    let a6 = &a4 * &a2;
    let b = &B13;
    // U = A [A6 (b13 A6 + b11 A4 + b9 A2) + b7 A6 + b5 A4 + b3 A2 + b1 I]
    // V = A6 (b12 A6 + b10 A4 + b8 A2) + b6 A6 + b4 A4 + b2 A2 + b0 I
    let c = |k: usize| T::cst(b[k]);
    let u_inner = &a6 * (&a6 * c(13) + &a4 * c(11) + &a2 * c(9))
        + &a6 * c(7)
        + &a4 * c(5)
        + &a2 * c(3)
        + &ident * c(1);
    let u = &a1 * u_inner;
    let v = &a6 * (&a6 * c(12) + &a4 * c(10) + &a2 * c(8))
        + &a6 * c(6)
        + &a4 * c(4)
        + &a2 * c(2)
        + &ident * c(0);
    let mut r = pade_solve(&u, &v)?;
    for _ in 0..s {
        r = &r * &r;
        if r.iter().any(|x| !x.re().is_finite()) {
            return Err(LinalgError::Overflow {
                what: "expm (squaring phase)".into(),
            });
        }
    }
    finish(r)
}

/// Odd and even parts `U = A sum_k b_{2k+1} A^{2k}`, `V = sum_k b_{2k} A^{2k}`
/// of the Padé numerator, given the even powers `A^2, A^4, ...`.
fn pade_uv<T: Scalar>(
    a: &DMatrix<T>,
    ident: &DMatrix<T>,
    even_powers: &[&DMatrix<T>],
    b: &[f64],
) -> (DMatrix<T>, DMatrix<T>) {
    let mut u_inner = ident * T::cst(b[1]);
    let mut v = ident * T::cst(b[0]);
    for (k, p) in even_powers.iter().enumerate() {
        u_inner += *p * T::cst(b[2 * k + 3]);
        v += *p * T::cst(b[2 * k + 2]);
    }
    (a * u_inner, v)
}

/// `r_m = (V - U)^{-1} (V + U)` by LU with partial pivoting.
fn pade_solve<T: Scalar>(u: &DMatrix<T>, v: &DMatrix<T>) -> Result<DMatrix<T>, LinalgError> {
    let q = v - u;
    let p = v + u;
    q.lu().solve(&p).ok_or_else(|| LinalgError::Singular {
        what: "expm: Pade denominator".into(),
    })
}

fn finish<T: Scalar>(r: DMatrix<T>) -> Result<DMatrix<T>, LinalgError> {
    if r.iter().any(|x| !x.re().is_finite()) {
        return Err(LinalgError::Overflow {
            what: "expm".into(),
        });
    }
    Ok(r)
}

/// Exact zero-order-hold discretization of `x' = A x + B u` with sample time
/// `dt`: `x[k+1] = Ad x[k] + Bd u[k]` with `Ad = e^{A dt}` and
/// `Bd = int_0^dt e^{A s} ds B`.
///
/// Both come from one exponential (Van Loan 1978):
/// `exp([[A, B], [0, 0]] dt) = [[Ad, Bd], [0, I]]`. `A` may be singular.
///
/// Errors: [`LinalgError::InvalidInput`] for inconsistent shapes or a
/// negative or non-finite `dt`; otherwise those of [`expm`].
pub fn zoh(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    dt: f64,
) -> Result<(DMatrix<f64>, DMatrix<f64>), LinalgError> {
    let n = a.nrows();
    if a.ncols() != n || b.nrows() != n {
        return Err(LinalgError::InvalidInput {
            what: format!(
                "zoh: A must be n x n and B n x m, got A {}x{}, B {}x{}",
                n,
                a.ncols(),
                b.nrows(),
                b.ncols()
            ),
        });
    }
    if !dt.is_finite() || dt < 0.0 {
        return Err(LinalgError::InvalidInput {
            what: format!("zoh: sample time must be finite and >= 0, got {dt}"),
        });
    }
    let m = b.ncols();
    let mut aug = DMatrix::<f64>::zeros(n + m, n + m);
    aug.view_mut((0, 0), (n, n)).copy_from(&(a * dt));
    aug.view_mut((0, n), (n, m)).copy_from(&(b * dt));
    let e = expm(&aug)?;
    let ad = e.view((0, 0), (n, n)).clone_owned();
    let bd = e.view((0, n), (n, m)).clone_owned();
    Ok((ad, bd))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Relative Frobenius-norm distance `||x - y|| / max(||y||, tiny)`.
    fn rel(x: &DMatrix<f64>, y: &DMatrix<f64>) -> f64 {
        (x - y).norm() / y.norm().max(1e-300)
    }

    #[test]
    fn empty_and_zero() {
        assert_eq!(expm(&DMatrix::zeros(0, 0)).unwrap().nrows(), 0);
        let e = expm(&DMatrix::zeros(3, 3)).unwrap();
        assert_eq!(e, DMatrix::identity(3, 3));
    }

    #[test]
    fn scalar_matches_exp_on_every_pade_branch() {
        // Norms below theta_3, theta_5, theta_7, theta_9, theta_13 and well
        // above (scaling and squaring), positive and negative. Tolerance:
        // 1e-13 relative, except that for x < 0 with large |x| the relative
        // condition number of e^x is |x|, so allow 1e-15 * |x| extra.
        for &x in &[
            1e-3, 0.2, 0.9, 2.0, 5.0, 7.5, 30.0, 300.0, -1e-3, -0.2, -0.9, -2.0, -5.0, -7.5, -30.0,
            -300.0,
        ] {
            let e = expm(&DMatrix::from_element(1, 1, x)).unwrap()[(0, 0)];
            let tol = 1e-13 + 1e-15 * f64::abs(x);
            assert!(
                ((e - x.exp()) / x.exp()).abs() < tol,
                "x = {x}: {e} vs {}",
                x.exp()
            );
        }
    }

    #[test]
    fn diagonal_matches_exp() {
        let d = [-4.0, -0.5, 0.0, 0.01, 1.3, 3.0];
        let a = DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&d));
        let e = expm(&a).unwrap();
        for i in 0..d.len() {
            for j in 0..d.len() {
                if i == j {
                    assert!((e[(i, i)] / d[i].exp() - 1.0).abs() < 1e-13);
                } else {
                    assert_eq!(e[(i, j)], 0.0);
                }
            }
        }
    }

    #[test]
    fn rotation_generator_gives_cos_sin() {
        // exp([[0, -w], [w, 0]] t) = [[cos wt, -sin wt], [sin wt, cos wt]].
        // Absolute tolerance 1e-13 * (1 + wt) (squaring error grows with s).
        for &wt in &[0.01, 0.5, 1.0, 3.0, 10.0, 100.0] {
            let a = DMatrix::from_row_slice(2, 2, &[0.0, -wt, wt, 0.0]);
            let e = expm(&a).unwrap();
            let r = DMatrix::from_row_slice(2, 2, &[wt.cos(), -wt.sin(), wt.sin(), wt.cos()]);
            assert!(
                (&e - &r).amax() < 1e-13 * (1.0 + wt),
                "wt = {wt}: {e} vs {r}"
            );
        }
    }

    #[test]
    fn nilpotent_matches_finite_series() {
        // Strictly upper triangular N (N^5 = 0): e^N = I + N + N^2/2 + N^3/6 + N^4/24.
        let mut nmat = DMatrix::<f64>::zeros(5, 5);
        for i in 0..5 {
            for j in (i + 1)..5 {
                nmat[(i, j)] = (1 + i + 2 * j) as f64 * 0.7;
            }
        }
        for &scale in &[0.01, 1.0, 10.0] {
            let a = &nmat * scale;
            let mut series = DMatrix::<f64>::identity(5, 5);
            let mut term = DMatrix::<f64>::identity(5, 5);
            for k in 1..5 {
                term = &term * &a / k as f64;
                series += &term;
            }
            assert!((&a * &a * &a * &a * &a).amax() == 0.0);
            let e = expm(&a).unwrap();
            assert!(
                rel(&e, &series) < 1e-13,
                "scale {scale}: rel {}",
                rel(&e, &series)
            );
        }
    }

    #[test]
    fn inverse_property() {
        let a = DMatrix::from_row_slice(
            4,
            4,
            &[
                -1.0, 2.0, 0.3, 0.0, -3.0, -0.5, 0.0, 1.0, 0.0, 0.2, -4.0, 8.0, 0.1, 0.0, -6.0,
                -7.0,
            ],
        );
        for &s in &[0.001, 0.1, 1.0, 3.0] {
            let a = &a * s;
            let (e, ei) = (expm(&a).unwrap(), expm(&(-&a)).unwrap());
            let err = (&e * &ei - DMatrix::identity(4, 4)).amax();
            // Rounding in each factor is relative to its own norm, which
            // grows like e^(s ||A||): tolerance 100 eps ||e^A|| ||e^-A||.
            let tol = 100.0 * f64::EPSILON * e.norm() * ei.norm();
            assert!(err < tol, "s = {s}: err {err:e}, tol {tol:e}");
        }
    }

    #[test]
    fn errors_are_typed() {
        let a = DMatrix::from_row_slice(1, 1, &[f64::NAN]);
        assert_eq!(expm(&a).unwrap_err(), LinalgError::NonFinite);
        assert!(matches!(
            expm(&DMatrix::zeros(2, 3)),
            Err(LinalgError::InvalidInput { .. })
        ));
        assert!(matches!(
            expm(&DMatrix::from_element(1, 1, 1000.0)),
            Err(LinalgError::Overflow { .. })
        ));
        let (a, b) = (DMatrix::zeros(2, 2), DMatrix::zeros(2, 1));
        assert!(matches!(
            zoh(&a, &b, -0.1),
            Err(LinalgError::InvalidInput { .. })
        ));
        assert!(matches!(
            zoh(&a, &b, f64::NAN),
            Err(LinalgError::InvalidInput { .. })
        ));
        assert!(matches!(
            zoh(&a, &DMatrix::zeros(3, 1), 0.1),
            Err(LinalgError::InvalidInput { .. })
        ));
    }

    #[test]
    fn zoh_of_integrators() {
        // A = 0: Ad = I, Bd = B dt exactly (up to rounding).
        let a = DMatrix::zeros(2, 2);
        let b = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, -3.0, 0.5]);
        let (ad, bd) = zoh(&a, &b, 0.05).unwrap();
        assert!((ad - DMatrix::identity(2, 2)).amax() < 1e-15);
        assert!((bd - &b * 0.05).amax() < 1e-15);
        // Pitch attitude: theta' = q, q' = u (double integrator), singular A.
        // Ad = [[1, dt], [0, 1]], Bd = [dt^2/2, dt].
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let dt = 0.3;
        let (ad, bd) = zoh(&a, &b, dt).unwrap();
        let ad_ref = DMatrix::from_row_slice(2, 2, &[1.0, dt, 0.0, 1.0]);
        let bd_ref = DMatrix::from_row_slice(2, 1, &[dt * dt / 2.0, dt]);
        assert!((ad - ad_ref).amax() < 1e-15);
        assert!((bd - bd_ref).amax() < 1e-15);
        // dt = 0 is the identity map.
        let (ad, bd) = zoh(&a, &b, 0.0).unwrap();
        assert_eq!(ad, DMatrix::identity(2, 2));
        assert_eq!(bd, DMatrix::zeros(2, 1));
    }

    #[test]
    fn zoh_of_first_order_lag() {
        // x' = -x/tau + k u / tau: Ad = e^{-dt/tau}, Bd = k (1 - e^{-dt/tau}).
        for &(tau, k, dt) in &[
            (0.5, 2.0, 0.01),
            (0.5, 2.0, 1.0),
            (0.02, -1.5, 0.3),
            (30.0, 1.0, 0.1),
        ] {
            let a = DMatrix::from_element(1, 1, -1.0 / tau);
            let b = DMatrix::from_element(1, 1, k / tau);
            let (ad, bd) = zoh(&a, &b, dt).unwrap();
            let e = f64::exp(-dt / tau);
            assert!((ad[(0, 0)] - e).abs() < 1e-15 * (1.0 + e) * 4.0);
            let bref = k * -f64::exp_m1(-dt / tau);
            assert!(
                (bd[(0, 0)] - bref).abs() < 1e-13 * bref.abs(),
                "{} vs {bref}",
                bd[(0, 0)]
            );
        }
    }

    /// Reference `e^A` and `int_0^1 e^{As} ds B` by N sequential steps of
    /// length h = 1/N with degree-20 Taylor series (h ||A||_1 <= 1/8, so the
    /// truncation error is below 1e-30): an approximant independent of Padé.
    fn taylor_reference(a: &DMatrix<f64>, b: &DMatrix<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
        let n = a.nrows();
        let steps = (8.0 * norm1(a)).ceil().max(1.0) as usize;
        let h = 1.0 / steps as f64;
        let ah = a * h;
        // phi0 = sum (Ah)^k / k!, phi1 = sum (Ah)^k h / (k+1)!
        let mut phi0 = DMatrix::<f64>::identity(n, n);
        let mut phi1 = DMatrix::<f64>::identity(n, n) * h;
        let mut term = DMatrix::<f64>::identity(n, n);
        for k in 1..=20 {
            term = &term * &ah / k as f64;
            phi0 += &term;
            phi1 += &term * (h / (k + 1) as f64);
        }
        let bh = phi1 * b;
        let mut ad = DMatrix::<f64>::identity(n, n);
        let mut bd = DMatrix::<f64>::zeros(n, b.ncols());
        for _ in 0..steps {
            bd = &phi0 * bd + &bh;
            ad = &phi0 * ad;
        }
        (ad, bd)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// Random stable 10x10: Gershgorin-shifted so every eigenvalue has
        /// Re < -margin, then scaled so ||A||_1 spans the Padé branches and
        /// the scaling branch. Tolerance 1e-11 relative (Frobenius); the
        /// reference itself carries ~N eps rounding from its N steps.
        #[test]
        fn random_stable_matches_taylor_steps(
            entries in proptest::collection::vec(-1.0f64..1.0, 100),
            bentries in proptest::collection::vec(-1.0f64..1.0, 20),
            margin in 0.05f64..1.0,
            scale in 0.001f64..4.0,
        ) {
            let m = DMatrix::from_row_slice(10, 10, &entries);
            let radius = (0..10)
                .map(|i| (0..10).filter(|&j| j != i).map(|j| m[(i, j)].abs()).sum::<f64>() + m[(i, i)])
                .fold(f64::NEG_INFINITY, f64::max);
            let a = (m - DMatrix::identity(10, 10) * (radius + margin)) * scale;
            let b = DMatrix::from_row_slice(10, 2, &bentries);
            let (ad_ref, bd_ref) = taylor_reference(&a, &b);
            let e = expm(&a).unwrap();
            prop_assert!(rel(&e, &ad_ref) < 1e-11, "expm rel err {}", rel(&e, &ad_ref));
            let (ad, bd) = zoh(&a, &b, 1.0).unwrap();
            prop_assert!(rel(&ad, &ad_ref) < 1e-11, "Ad rel err {}", rel(&ad, &ad_ref));
            prop_assert!(rel(&bd, &bd_ref) < 1e-11, "Bd rel err {}", rel(&bd, &bd_ref));
        }
    }
}
