//! Continuous turbulence: `rms(..)` and `n0(..)` by the Lyapunov equation
//! against an independent frequency-domain integral of the output PSD, their
//! exact gradients against central differences, and the typed errors.

use flexdyn::evaluate::{evaluate, Design, Output, Request};
use flexdyn::model::{accelerometer, assemble, ModelKind};
use flexdyn::Vehicle;
use nalgebra::{Complex, DMatrix, DVector};
use std::f64::consts::PI;

fn root(p: &str) -> String {
    format!("{}/{p}", env!("CARGO_MANIFEST_DIR"))
}

/// A shipped Geri file with profile drag `CD_0 = 0.02` (the files have
/// none): Geri's phugoid is then damped (Re -0.045 1/s at 23 m/s instead
/// of +0.003), so the aircraft is stable and its turbulence response
/// stationary.
fn stable_geri(file: &str) -> Vehicle<f64> {
    let text = std::fs::read_to_string(root(file)).unwrap();
    let line = text
        .lines()
        .find(|l| l.starts_with("CD_0 = 0.0"))
        .expect("CD_0 line");
    let text = text.replacen(line, "CD_0 = 0.02", 1);
    flexdyn::parse(file, &text, None).unwrap()
}

fn value(v: &Vehicle<f64>, out: &str) -> Result<f64, String> {
    let o = Output::parse_list(out).map_err(|e| e.to_string())?;
    evaluate(
        &Design::new(v.clone()),
        &Request::new(ModelKind::Elastic, o),
    )
    .map_err(|e| e.to_string())?
    .value(0)
    .map_err(|e| e.to_string())
}

/// `|G(jw)|^2` of output `k` to the model's input `w_gust`, solved per
/// frequency (complex LU), independent of the shaping filter and of the
/// Lyapunov solver.
fn gain2(a: &DMatrix<f64>, b: &DVector<f64>, c: &DVector<f64>, d: f64, w: f64) -> f64 {
    let n = a.nrows();
    let m = DMatrix::<Complex<f64>>::from_fn(n, n, |i, j| {
        let diag = if i == j {
            Complex::new(0.0, w)
        } else {
            Complex::new(0.0, 0.0)
        };
        diag - Complex::new(a[(i, j)], 0.0)
    });
    let rhs = DVector::<Complex<f64>>::from_fn(n, |i, _| Complex::new(b[i], 0.0));
    let x = m.lu().solve(&rhs).expect("jw I - A regular");
    let g = (0..n).fold(Complex::new(d, 0.0), |s, i| s + x[i] * c[i]);
    g.norm_sqr()
}

/// The Dryden vertical spectrum (MIL-F-8785C), one-sided in `w` (rad/s).
fn dryden(sigma: f64, tau: f64, w: f64) -> f64 {
    let x = tau * w;
    sigma * sigma * tau / PI * (1.0 + 3.0 * x * x) / (1.0 + x * x).powi(2)
}

/// `sqrt(int_0^inf |G|^2 Phi dw)` by the trapezoid rule in `log w` over
/// 1e-5..1e5 rad/s (200 points per decade; the integrand falls as `w^-2`
/// or faster at both ends of the band beyond it, a relative tail below
/// 1e-6 here).
fn psd_rms(
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    c: &DVector<f64>,
    d: f64,
    phi: &dyn Fn(f64) -> f64,
) -> f64 {
    let n = 2000;
    let (lo, hi) = (-5.0f64, 5.0f64);
    let mut s = 0.0;
    let mut prev: Option<(f64, f64)> = None;
    for k in 0..=n {
        let lw = lo + (hi - lo) * k as f64 / n as f64;
        let w = 10f64.powf(lw);
        let f = gain2(a, b, c, d, w) * phi(w) * w; // d w = w d(ln w)
        if let Some((l0, f0)) = prev {
            s += 0.5 * (f + f0) * (lw - l0) * std::f64::consts::LN_10;
        }
        prev = Some((lw, f));
    }
    s.sqrt()
}

/// The Lyapunov RMS equals the RMS from the output PSD `|G(jw)|^2
/// Phi(w)` integrated in frequency with the Dryden spectrum written out
/// (no shaping filter, no Lyapunov solve): Geri (elastic, 23 m/s, stable
/// below its 31 m/s flutter, with drag, [`stable_geri`]) for the pitch rate, the centerbody pitch rate
/// and a wing-tip accelerometer (which has direct gust feedthrough), and
/// mAEWing2 for `q`. Tolerance 1e-4 relative: the quadrature's error at
/// 200 points per decade on resonances of damping 2 % and more.
#[test]
fn lyapunov_rms_equals_the_integral_of_the_output_psd() {
    for (file, outs) in [
        ("studies/geri.toml", &["q", "q_cb", "nz(x=0.5,y=4)"][..]),
        ("studies/maewing2.toml", &["q"][..]),
    ] {
        let v0 = if file.contains("geri") {
            stable_geri(file)
        } else {
            flexdyn::load(root(file)).unwrap()
        };
        let v = accelerometer::with_requested(&v0, outs)
            .unwrap()
            .unwrap_or(v0.clone());
        let m = assemble(&v, ModelKind::Elastic).unwrap();
        let g = m.input_index("w_gust").unwrap();
        let (sigma, scale) = (2.0, 500.0);
        let tau = scale / v.flight.speed;
        for out in outs {
            let k = m.output_index(out).unwrap();
            let b = m.b.column(g).into_owned();
            let c = m.c.row(k).transpose();
            let want = psd_rms(&m.a, &b, &c, m.d[(k, g)], &|w| dryden(sigma, tau, w));
            let got = value(
                &v0,
                &format!("rms({out},spectrum=dryden,sigma={sigma},L={scale})"),
            )
            .unwrap();
            println!("{file} {out}: Lyapunov {got:.6e}, PSD integral {want:.6e}");
            assert!(
                (got / want - 1.0).abs() < 1e-4,
                "{file} {out}: {got} vs {want}"
            );
        }
    }
}

/// The output PSD of `flexdyn::analysis::turbulence::psd` (what `flexdyn
/// gust` prints and plots) equals `|G(jw)|^2 Phi(w)` with the Dryden
/// spectrum written out and `G` from the model's own gust column (no
/// filter): 1e-9 relative at 0.01 to 1000 rad/s, through Geri's
/// resonances; for a wing-tip accelerometer with direct gust feedthrough
/// too.
#[test]
fn the_output_psd_is_the_gain_squared_times_the_spectrum() {
    use flexdyn::analysis::turbulence::{psd, Spectrum, Turbulence};
    let outs = ["q_cb", "nz(x=0.5,y=4)", "nz_cg"];
    let v0 = stable_geri("studies/geri.toml");
    let v = accelerometer::with_requested(&v0, &outs).unwrap().unwrap();
    let m = assemble(&v, ModelKind::Elastic).unwrap();
    let g = m.input_index("w_gust").unwrap();
    let (sigma, scale) = (1.5, 300.0);
    let tau = scale / v.flight.speed;
    let turb = Turbulence {
        spectrum: Spectrum::Dryden,
        sigma,
        scale,
    };
    let ws: Vec<f64> = (0..=50)
        .map(|i| 10f64.powf(-2.0 + 5.0 * i as f64 / 50.0))
        .collect();
    for out in outs {
        let k = m.output_index(out).unwrap();
        let b = m.b.column(g).into_owned();
        let c = m.c.row(k).transpose();
        let got = psd(&m, k, &turb, &ws).unwrap();
        for (w, p) in ws.iter().zip(&got) {
            let want = gain2(&m.a, &b, &c, m.d[(k, g)], *w) * dryden(sigma, tau, *w);
            assert!((p / want - 1.0).abs() < 1e-9, "{out} at {w}: {p} vs {want}");
        }
    }
}

/// Exact gradients of `rms` (Dryden and von Karman) and `n0` against
/// central differences on Geri (6 modes) and mAEWing2 (3 modes), in a
/// rigid, a modal, a speed and an inertia parameter (bound 1e-5 of the
/// largest entry for `rms`, 5e-5 for `n0`). The values carry rounding that small steps amplify:
/// `rms` ~1e-11 relative (Schur form and back-substitution; its quotient
/// is within 5e-9 of the exact derivative at step 1e-3 and drifts away
/// below 1e-5), `n0` ~1e-8 (the rate variance `C A P A^T C^T` multiplies
/// `P`'s rounding by `A` twice: its quotient is off by 1.6e-5 at 1e-3 and
/// 5e-6 at 3e-3, where truncation is still below that, and up to 2.2e-5 on
/// mAEWing2's pitch attitude): steps 1e-3 for `rms`, 3e-3 for `n0`.
#[test]
fn turbulence_gradients_match_finite_differences() {
    for (file, vars, outs, step, bound) in [
        (
            "studies/geri_schmidt.toml",
            &[
                "rigid.CM_alpha",
                "modes[0].CQ_alpha",
                "flight.speed",
                "mass.iyy",
            ][..],
            "rms(q,spectrum=dryden,sigma=2,L=500),rms(nz(x=0.5,y=4),sigma=2,L=500)",
            1e-3,
            1e-5,
        ),
        (
            "studies/geri_schmidt.toml",
            &[
                "rigid.CM_alpha",
                "modes[0].CQ_alpha",
                "flight.speed",
                "mass.iyy",
            ][..],
            "n0(q_cb,spectrum=dryden,L=500)",
            3e-3,
            5e-5,
        ),
        (
            "studies/maewing2.toml",
            &["rigid.CM_alpha", "modes[1].frequency_hz", "flight.speed"][..],
            "rms(q,sigma=3),n0(theta,spectrum=dryden)",
            3e-3,
            5e-5,
        ),
    ] {
        let v = if file.contains("geri") {
            stable_geri(file)
        } else {
            flexdyn::load(root(file)).unwrap()
        };
        let design = Design::with_variables(v, vars).unwrap();
        let req = Request::new(ModelKind::Elastic, Output::parse_list(outs).unwrap()).jacobian();
        crate::common::assert_gradients_match_central_differences(&design, &req, step, bound);
    }
}

/// The first stable random aircraft with `n` modes (deterministic seeds),
/// with profile drag `CD_0 = 0.03` to damp its phugoid.
fn stable_random(n: usize) -> Vehicle<f64> {
    (1..50)
        .filter_map(|seed| {
            let text = flexdyn::testing::random_aircraft_toml(n, seed)
                .replace("CD_0 = 0.0", "CD_0 = 0.03");
            flexdyn::parse("random.toml", &text, None).ok()
        })
        .find(|v| value(v, "rms(q)").is_ok())
        .expect("a stable random aircraft")
}

/// At 10 and 25 modes (random aircraft, [`stable_random`]): exact
/// gradients of `rms` and `n0` by the reverse pass and of `gust_peak` by
/// the forward dual exponential against central differences in a rigid,
/// a modal and the speed parameter, with the steps and bounds of the
/// tests above (rms 1e-3 / 1e-5, n0 3e-3 / 5e-5, gust_peak 1e-4 / 1e-5).
#[test]
fn gust_gradients_match_finite_differences_at_10_and_25_modes() {
    for n in [10, 25] {
        let v = stable_random(n);
        let vars = ["rigid.CM_alpha", "modes[3].frequency_hz", "flight.speed"];
        let design = Design::with_variables(v, &vars).unwrap();
        for (outs, step, bound, reverse) in [
            ("rms(q,spectrum=dryden,sigma=2,L=500)", 1e-3, 1e-5, true),
            ("n0(q,spectrum=dryden,L=500)", 3e-3, 5e-5, true),
            ("gust_peak(q,H=100,U=5)", 1e-4, 1e-5, false),
        ] {
            let req = Request::new(ModelKind::Elastic, Output::parse_list(outs).unwrap());
            let req = match reverse {
                true => req.reverse_jacobian(),
                false => req.jacobian(),
            };
            crate::common::assert_gradients_match_central_differences(&design, &req, step, bound);
        }
    }
}

/// Bad inputs are typed errors, never numbers: an unstable flight
/// condition (Geri above its body-freedom flutter), the zero-crossing rate
/// of an output with direct gust feedthrough (an accelerometer), a
/// non-positive scale length or RMS, an unknown spectrum or output.
#[test]
fn turbulence_outputs_refuse_undefined_cases() {
    let v = stable_geri("studies/geri_schmidt.toml");
    let mut fast = v.clone();
    fast.flight.speed *= 35.0 / 23.0;
    let e = value(&fast, "rms(q)").unwrap_err();
    assert!(e.contains("unstable"), "{e}");
    let e = value(&v, "n0(nz(x=0.5,y=4))").unwrap_err();
    assert!(e.contains("zero-crossing rate is infinite"), "{e}");
    for (bad, needle) in [
        ("rms(q,L=0)", "L (scale length): expected a positive number"),
        (
            "rms(q,sigma=-1)",
            "sigma (RMS gust velocity): expected a positive number",
        ),
        ("rms(q,spectrum=white)", "expected dryden or von_karman"),
        ("rms(q,H=3)", "unknown setting `H`"),
        ("rms(sigma=3)", "expected rms(<output>"),
    ] {
        let e = value(&v, bad).unwrap_err();
        assert!(e.contains(needle), "{bad}: {e}");
    }
    let e = value(&v, "rms(nope)").unwrap_err();
    assert!(e.contains("nope"), "{e}");
    // the output's RMS scales with sigma (a linear system)
    let (r1, r2) = (
        value(&v, "rms(q,sigma=1)").unwrap(),
        value(&v, "rms(q,sigma=4)").unwrap(),
    );
    assert!((r2 / r1 - 4.0).abs() < 1e-12);
}

/// A long simulation: mAEWing2 in Dryden turbulence (L = 100 ft, so the
/// correlation time `L / V` is ~1 s), driven by sampled white noise (a
/// seeded generator: deterministic) through the exact zero-order-hold
/// discretization of the filter-augmented model, 2,000 s at 2 ms. The
/// sample RMS of `q` estimates the Lyapunov RMS with a statistical error
/// of about `sqrt(tau_c / T)` in the variance (a few percent here) plus the
/// O(dt) bias of holding the noise over a step (0.1 %): tolerance 5 % on
/// the RMS.
#[test]
fn a_long_white_noise_simulation_agrees_with_the_lyapunov_rms() {
    use flexdyn::analysis::turbulence::{augment, Spectrum, Turbulence};
    let v = flexdyn::load(root("studies/maewing2.toml")).unwrap();
    let m = assemble(&v, ModelKind::Elastic).unwrap();
    let turb = Turbulence {
        spectrum: Spectrum::Dryden,
        sigma: 3.0,
        scale: 100.0,
    };
    let aug = augment(&m, &turb).unwrap();
    let k = m.output_index("q").unwrap();
    let dt = 2e-3;
    let (ad, bd) = flexdyn::linalg::zoh(&aug.a, &aug.b, dt).unwrap();
    // xorshift64* and Box-Muller: unit-variance normals, fixed seed
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let mut uniform = move || {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        ((state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    };
    let n = aug.a.nrows();
    let mut x = DVector::<f64>::zeros(n);
    let c = aug.c.row(k).transpose();
    let (steps, burn) = (1_000_000usize, 10_000usize);
    let mut sum2 = 0.0;
    for s in 0..steps + burn {
        // white noise of unit intensity held over dt: variance 1 / dt
        let (u1, u2) = (uniform(), uniform());
        let w = (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos() / dt.sqrt();
        x = &ad * &x + bd.column(0) * w;
        if s >= burn {
            let y = c.dot(&x);
            sum2 += y * y;
        }
    }
    let sim = (sum2 / steps as f64).sqrt();
    let got = value(&v, "rms(q,spectrum=dryden,sigma=3,L=100)").unwrap();
    println!("simulated RMS {sim:.5e}, Lyapunov {got:.5e}");
    assert!((sim / got - 1.0).abs() < 0.05, "{sim} vs {got}");
}
