//! Polynomial coefficients against the f64 range, and their decimal
//! exponents against direct products.

use super::*;

fn c(re: f64, im: f64) -> Complex<f64> {
    Complex::new(re, im)
}

#[test]
fn log10_magnitudes_match_direct_coefficients() {
    // (s + 2)(s^2 + 0.4 s + 9) = s^3 + 2.4 s^2 + 9.8 s + 18, times -3
    let w = 8.96f64.sqrt();
    let roots = [c(-2.0, 0.0), c(-0.2, w), c(-0.2, -w)];
    let logs = poly_log10_magnitudes(&roots, -3.0);
    let want = [3.0f64, 7.2, 29.4, 54.0];
    for (l, x) in logs.iter().zip(want) {
        assert!((l - x.log10()).abs() < 1e-14, "{l} vs {}", x.log10());
    }
    let coef = poly_coefficients(&roots, -3.0).expect("in range");
    for (a, b) in coef.iter().zip([-3.0, -7.2, -29.4, -54.0]) {
        assert!((a - b).abs() < 1e-13 * b.abs(), "{a} vs {b}");
    }
    // a zero coefficient (root at the origin) is -inf, and allowed
    let logs = poly_log10_magnitudes(&[c(0.0, 0.0), c(-1.0, 0.0)], 1.0);
    assert_eq!(logs[2], f64::NEG_INFINITY);
    assert_eq!(
        poly_coefficients(&[c(0.0, 0.0), c(-1.0, 0.0)], 1.0),
        Ok(vec![1.0, 1.0, 0.0])
    );
    assert_eq!(poly_coefficients(&[], 2.5), Ok(vec![2.5]));
}

#[test]
fn overflowing_coefficients_are_unavailable_with_the_range() {
    // 200 roots of modulus 100 (the poles of a 100-mode aircraft are of
    // this size): the constant term is 1e400. log10 of every coefficient
    // is known in closed form for equal real roots -r: c_k = C(n, k) r^k.
    let n = 200;
    let roots = vec![c(-100.0, 0.0); n];
    let logs = poly_log10_magnitudes(&roots, 1.0);
    let (mut lbinom, mut max) = (0.0f64, 0.0f64); // log10 C(n, k)
    for (k, l) in logs.iter().enumerate() {
        if k > 0 {
            lbinom += ((n - k + 1) as f64 / k as f64).log10();
        }
        let want = lbinom + 2.0 * k as f64;
        max = max.max(want);
        // (the scaled polynomial's coefficients carry ~1e-13 relative error)
        assert!(
            (l - want).abs() < 1e-12 * want.max(1.0),
            "k {k}: {l} vs {want}"
        );
    }
    let err = poly_coefficients(&roots, 1.0).unwrap_err();
    assert_eq!(err.degree, n);
    // largest: C(200, 199) 100^199 = 2e400
    assert!(
        (err.max_log10 - max).abs() < 1e-9 && err.min_log10 == 0.0,
        "{err:?}"
    );
    assert!((max - 400.301).abs() < 1e-3);
    assert!(err.to_string().contains("1e400"), "{err}");
    // tiny coefficients: 40 roots of modulus 1e-9 give a constant of 1e-360
    let err = poly_coefficients(&vec![c(1e-9, 0.0); 40], 1.0).unwrap_err();
    assert!((err.min_log10 + 360.0).abs() < 1e-9, "{err:?}");
    // the same roots at modulus 10: in range, and equal to the direct product
    let ok = poly_coefficients(&vec![c(-10.0, 0.0); 40], 1.0).expect("in range");
    assert_eq!(ok, poly_from_roots(&vec![c(-10.0, 0.0); 40]));
}
