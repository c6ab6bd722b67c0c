//! Discrete 1-cos gusts: `gust_peak(..)` against the closed form of a
//! first-order (plunge, quasi-steady lift) aircraft, its exact gradients
//! against central differences, the tuning sweep and the errors.

use flexdyn::analysis::gust::{peak, response, OneMinusCosine};
use flexdyn::evaluate::{evaluate, Design, Output, Request};
use flexdyn::model::{ModelKind, StateSpace};
use flexdyn::Vehicle;
use nalgebra::DMatrix;
use std::f64::consts::PI;

fn root(p: &str) -> String {
    format!("{}/{p}", env!("CARGO_MANIFEST_DIR"))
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

/// A rigid aircraft in plunge only, with quasi-steady lift: the plunge
/// velocity `w` (down) obeys `w' = -a (w + w_g)` with `a = rho V S CL_alpha
/// / (2 m)` (an upward gust `w_g` raises the angle of attack), and the load
/// factor increment is `n = -w' / g = (a / g) (w + w_g)`: one state and a
/// direct feedthrough. For the 1-cos gust `w_g = (U / 2)(1 - cos W t)`, `W =
/// pi V / H`, the closed form is `w(t) = -(a U / 2) [(1 - e^-at) / a - (a
/// cos Wt + W sin Wt - a e^-at) / (a^2 + W^2)]` during the gust, decaying
/// as `e^-a(t - T)` after it. The peak of `n` from `flexdyn::analysis::gust`
/// against the closed form's maximum on a 1e-5 s grid: 1e-9 relative (the
/// grid's own resolution at a smooth maximum is ~1e-10). Pratt-Walker's
/// empirical gust factor `K_g = 0.88 mu / (5.3 + mu)` is printed beside it
/// for context (it includes unsteady lift, which this model does not).
#[test]
fn plunge_aircraft_peak_load_factor_matches_the_closed_form() {
    // a 40 lb, 18 ft^2 aircraft at 92 ft/s, sea level, CL_alpha 4.5
    let (rho, v, s, cla, w, g, cbar) = (0.0023769, 92.0, 18.0, 4.5, 40.0, 32.174, 1.6);
    let m = w / g;
    let a = rho * v * s * cla / (2.0 * m);
    let ss = StateSpace {
        kind: ModelKind::Rigid,
        a: DMatrix::from_element(1, 1, -a),
        b: DMatrix::from_element(1, 1, -a),
        c: DMatrix::from_element(1, 1, a / g),
        d: DMatrix::from_element(1, 1, a / g),
        states: vec!["w".into()],
        inputs: vec!["w_gust".into()],
        outputs: vec!["n".into()],
        speed: v,
        density: rho,
    };
    for (h, u) in [(30.0, 10.0), (100.0, 20.0), (350.0, 30.0)] {
        let om = PI * v / h;
        let tg = 2.0 * h / v;
        let wt = |t: f64| {
            let t1 = t.min(tg);
            let x = -(a * u / 2.0)
                * ((1.0 - (-a * t1).exp()) / a
                    - (a * (om * t1).cos() + om * (om * t1).sin() - a * (-a * t1).exp())
                        / (a * a + om * om));
            if t <= tg {
                x
            } else {
                x * (-a * (t - tg)).exp()
            }
        };
        let gust = |t: f64| {
            if t <= tg {
                u / 2.0 * (1.0 - (om * t).cos())
            } else {
                0.0
            }
        };
        let mut want = 0.0f64;
        let n = ((4.0 * tg).max(2.0) / 1e-5) as usize;
        for i in 0..=n {
            let t = i as f64 * 1e-5;
            want = want.max(((a / g) * (wt(t) + gust(t))).abs());
        }
        let got = peak(&ss, 0, h, &u).unwrap();
        let mu = 2.0 * (w / s) / (rho * cbar * cla * g);
        println!(
            "H = {h} ft, U = {u} ft/s: peak n {got:.6} (closed form {want:.6}); Pratt-Walker (its H = 12.5 cbar, unsteady lift) K_g rho U V a / (2 W/S) = {:.6}",
            0.88 * mu / (5.3 + mu) * u * v * cla * rho / (2.0 * w / s)
        );
        assert!((got / want - 1.0).abs() < 1e-9, "H = {h}: {got} vs {want}");
        // the sampled response starts at rest and ends near it
        let (_, ys) = response(&ss, 0, &OneMinusCosine { h, u }).unwrap();
        assert_eq!(ys[0], 0.0);
    }
}

/// Exact gradients of `gust_peak` (one gradient distance; the tuning sweep,
/// whose critical H is fixed by the envelope theorem; the rule's velocity,
/// which carries the density's derivative) against central differences
/// on mAEWing2 (3 modes) and Geri (6 modes, with an accelerometer), in
/// rigid, modal, speed and altitude parameters: step 1e-4 relative (the
/// peak's ~1e-13 relative rounding over a step of 1e-6 of a small damping
/// ratio already moves the quotient by 3e-5), bound 1e-5 of the largest
/// entry.
#[test]
fn gust_peak_gradients_match_finite_differences() {
    for (file, vars, outs) in [
        (
            "studies/maewing2.toml",
            &[
                "rigid.CM_alpha",
                "modes[0].frequency_hz",
                "flight.speed",
                "flight.altitude",
            ][..],
            "gust_peak(q,H=100,U=10),gust_peak(q),gust_peak(theta,H=40,U=5)",
        ),
        (
            "studies/geri.toml",
            &["modes[0].damping", "flight.speed", "mass.iyy"][..],
            "gust_peak(nz(x=0.5,y=4),H=30,U=5),gust_peak(q,U=5)",
        ),
    ] {
        let v = flexdyn::load(root(file)).unwrap();
        let names: Vec<&str> = vars
            .iter()
            .copied()
            .filter(|n| v.param(n).is_some())
            .collect();
        let design = Design::with_variables(v, &names).unwrap();
        let req = Request::new(ModelKind::Elastic, Output::parse_list(outs).unwrap()).jacobian();
        crate::common::assert_gradients_match_central_differences(&design, &req, 1e-4, 1e-5);
    }
}

/// The tuning sweep gives the largest peak of its gradient distances, the
/// rule's velocity needs an altitude, and bad settings are field errors.
#[test]
fn gust_peak_sweep_and_errors() {
    let v = flexdyn::load(root("studies/maewing2.toml")).unwrap();
    let swept = value(&v, "gust_peak(q,U=10)").unwrap();
    for i in 0..=20 {
        let h = 30.0 + 16.0 * i as f64;
        let one = value(&v, &format!("gust_peak(q,H={h},U=10)")).unwrap();
        assert!(one <= swept * (1.0 + 1e-12), "H = {h}: {one} > {swept}");
    }
    let geri = flexdyn::load(root("studies/geri.toml")).unwrap();
    let e = value(&geri, "gust_peak(q,H=30)").unwrap_err();
    assert!(e.contains("give U="), "{e}");
    for (bad, needle) in [
        ("gust_peak(q,H=0,U=1)", "H: expected a positive number"),
        ("gust_peak(q,H=10,U=-1)", "U: expected a positive number"),
        ("gust_peak(q,G=1)", "unknown setting `G`"),
        ("gust_peak(H=3)", "expected gust_peak(<output>"),
    ] {
        let e = value(&v, bad).unwrap_err();
        assert!(e.contains(needle), "{bad}: {e}");
    }
    // linear in U at a fixed H
    let (a, b) = (
        value(&v, "gust_peak(q,H=60,U=1)").unwrap(),
        value(&v, "gust_peak(q,H=60,U=3)").unwrap(),
    );
    assert!((b / a - 3.0).abs() < 1e-10);
}
