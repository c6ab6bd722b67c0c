//! Exact gradients of flutter points (implicit function theorem) and of the
//! KS damping constraint, against central finite differences.

use flexdyn::analysis::flutter::{
    flutter, ks_damping, resolve, Direction, InstabilityPoint, KsOptions, PointKind, SweepOptions,
};
use flexdyn::evaluate::sensitivity::point_gradient;
use flexdyn::model::ModelKind;
use num_dual::Dual64;

fn load(name: &str) -> flexdyn::Vehicle<f64> {
    flexdyn::load(format!(
        "{}/studies/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .expect("aircraft file loads")
}

fn bff(v: &flexdyn::Vehicle<f64>) -> InstabilityPoint {
    let kt = v.units.speed_per_kt();
    let s = flutter(
        v,
        ModelKind::Elastic,
        &SweepOptions::new(30.0 * kt, 120.0 * kt, 1.0 * kt),
        &mut |_, _| {},
    )
    .unwrap();
    s.points
        .into_iter()
        .find(|p| p.kind == PointKind::Flutter && p.direction == Direction::Destabilizing)
        .expect("BFF in range")
}

/// Central differences of re-solved flutter points against the IFT
/// gradient: agreement to 1e-5 relative (to the larger of the entry and
/// 1e-4 of the largest entry, for entries near zero).
///
/// Step: 1e-3 relative (1e-3 absolute for parameters below 1 in magnitude)
/// with the fourth-order stencil `(8 (f(h) - f(-h)) - (f(2h) - f(-2h))) /
/// 12 h`. A plain 1e-6 relative step does not resolve 1e-5: the eigenvalue
/// round-off (about 1e-11 in Re lambda, entries of A up to omega^2 ~ 1e4)
/// divided by the step is already 1e-5 of typical gradients, and more for
/// small parameters (damping 0.02, zero drag derivatives).
fn check_gradient(name: &str) {
    let v = load(name);
    let p = bff(&v);
    let g = point_gradient(&v, ModelKind::Elastic, &p).unwrap();
    let params = v.params();
    assert_eq!(g.names.len(), params.len());
    let gmax_v = g.speed.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let gmax_f = g.frequency_hz.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(gmax_v > 0.0 && gmax_f > 0.0);
    let mut checked = 0;
    for (k, prm) in params.iter().enumerate() {
        let h = 1e-3 * prm.value.abs().max(1.0);
        let solve = |x: f64| {
            let vk = v.with_param(&prm.name, x).unwrap();
            let q = resolve(&vk, ModelKind::Elastic, &p, 1e-13 * p.speed).unwrap();
            assert!(q.converged, "{}", prm.name);
            (q.speed, q.frequency_hz)
        };
        let (vp, fp) = solve(prm.value + h);
        let (vm, fm) = solve(prm.value - h);
        let (vp2, fp2) = solve(prm.value + 2.0 * h);
        let (vm2, fm2) = solve(prm.value - 2.0 * h);
        let fd_v = (8.0 * (vp - vm) - (vp2 - vm2)) / (12.0 * h);
        let fd_f = (8.0 * (fp - fm) - (fp2 - fm2)) / (12.0 * h);
        let tol_v = 1e-5 * g.speed[k].abs().max(1e-4 * gmax_v);
        let tol_f = 1e-5 * g.frequency_hz[k].abs().max(1e-4 * gmax_f);
        assert!(
            (fd_v - g.speed[k]).abs() <= tol_v,
            "{name} dV/d{}: IFT {} vs FD {fd_v}",
            prm.name,
            g.speed[k]
        );
        assert!(
            (fd_f - g.frequency_hz[k]).abs() <= tol_f,
            "{name} df/d{}: IFT {} vs FD {fd_f}",
            prm.name,
            g.frequency_hz[k]
        );
        checked += 1;
    }
    assert!(checked > 50);
    // The sweep variable itself has no effect.
    let ks = g.names.iter().position(|n| n == "flight.speed").unwrap();
    assert_eq!(g.speed[ks], 0.0);
}

#[test]
fn maewing1_bff_gradient_matches_finite_differences() {
    check_gradient("maewing1");
}

#[test]
fn maewing2_bff_gradient_matches_finite_differences() {
    check_gradient("maewing2");
}

#[test]
fn bff_speed_rises_with_first_mode_frequency() {
    // Physics sanity: a stiffer first mode separates it from the short
    // period, raising the BFF speed.
    let v = load("maewing1");
    let p = bff(&v);
    let g = point_gradient(&v, ModelKind::Elastic, &p).unwrap();
    let k = g
        .names
        .iter()
        .position(|n| n == "modes[0].frequency_hz")
        .unwrap();
    assert!(g.speed[k] > 0.0, "{}", g.speed[k]);
}

#[test]
fn ks_gradient_matches_finite_differences() {
    let v = load("maewing2");
    let kt = v.units.speed_per_kt();
    let speeds: Vec<f64> = (0..=30).map(|k| (30.0 + 3.0 * k as f64) * kt).collect();
    let opts = KsOptions {
        rho: 100.0,
        zeta_min: 0.02,
    };
    let f =
        |veh: &flexdyn::Vehicle<f64>| ks_damping(veh, ModelKind::Elastic, &speeds, &opts).unwrap();
    let ks0 = f(&v);
    // BFF in range: some damping is negative, so KS > zeta_min - min zeta > 0.02
    assert!(ks0 > 0.02, "{ks0}");
    for name in [
        "modes[0].frequency_hz",
        "modes[0].CQ_alpha",
        "rigid.CM_alpha",
        "mass.iyy",
        "flight.altitude",
        "modes[0].CQ_etadot[0]",
    ] {
        let x = v.param(name).unwrap();
        let vd = v.lift(&mut |_, n, val| {
            if n == name {
                Dual64::from(val).derivative()
            } else {
                Dual64::from(val)
            }
        });
        let d = ks_damping(&vd, ModelKind::Elastic, &speeds, &opts).unwrap();
        assert!((d.re - ks0).abs() < 1e-12);
        let h = 1e-4 * x.abs().max(1e-3);
        let fd = (f(&v.with_param(name, x + h).unwrap()) - f(&v.with_param(name, x - h).unwrap()))
            / (2.0 * h);
        assert!(
            (fd - d.eps).abs() <= 1e-5 * d.eps.abs().max(1e-8),
            "dKS/d{name}: dual {} vs FD {fd}",
            d.eps
        );
    }
}

#[test]
fn ks_is_max_shifted_and_bounded() {
    // max g <= KS <= max g + ln(N)/rho, and no overflow for large rho.
    let v = load("maewing1");
    let kt = v.units.speed_per_kt();
    let speeds: Vec<f64> = (0..=20).map(|k| (30.0 + 2.0 * k as f64) * kt).collect();
    let lo = ks_damping(
        &v,
        ModelKind::Elastic,
        &speeds,
        &KsOptions {
            rho: 1e4,
            zeta_min: 0.0,
        },
    )
    .unwrap();
    let mid = ks_damping(&v, ModelKind::Elastic, &speeds, &KsOptions::default()).unwrap();
    assert!(lo.is_finite() && mid >= lo - 1e-12);
    let n_terms = (speeds.len() * 6) as f64;
    assert!(mid <= lo + n_terms.ln() / 100.0 + 1e-3);
}

#[test]
fn study_report_ranks_the_critical_flutter_speed_sensitivities() {
    // The mAEWing1 study's flutter section reports d V*/dp of the BFF point
    // in kt: it must equal point_gradient (analysis units ft/s converted by
    // 1 kt = 1.68781 ft/s), be sorted by |normalized|, and name the BFF branch.
    let s = flexdyn::study::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/maewing1/study.toml"
    ))
    .unwrap();
    let (results, report) = flexdyn::study::run(&s).unwrap();
    assert!(report.contains("Sensitivity of the critical flutter speed"));
    let cs = results
        .flutter
        .as_ref()
        .unwrap()
        .critical_sensitivity
        .as_ref()
        .unwrap();
    assert_eq!(cs.branch, "aeroelastic_1");
    assert!((cs.speed - 64.06).abs() < 0.01, "{}", cs.speed);
    let v = &s.vehicle;
    let g = point_gradient(v, ModelKind::Elastic, &bff(v)).unwrap();
    let fps_per_kt = flexdyn::vehicle::units::FPS_PER_KT;
    for e in &cs.sensitivities {
        let k = g.names.iter().position(|n| n == &e.param).unwrap();
        // the two sweeps refine the crossing to different tolerances (1e-7 kt
        // vs the default), which moves the gradient by ~1e-9 relative
        assert!(
            (e.derivative - g.speed[k] / fps_per_kt).abs() <= 1e-7 * (1.0 + e.derivative.abs()),
            "{}: {} vs {}",
            e.param,
            e.derivative,
            g.speed[k] / fps_per_kt
        );
    }
    for w in cs.sensitivities.windows(2) {
        assert!(w[0].normalized.abs() >= w[1].normalized.abs());
    }
}
