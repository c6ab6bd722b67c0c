//! mAEWing2 against the seed paper (AIAA 2018-3425), Tables 10, 12 and the
//! denominators of Table 13, with the known gap of docs/CONVENTIONS.md.
//!
//! Why the tolerances are wider than for mAEWing1: cbar, Iyy and C_D0 are not
//! printed in the paper (docs/CONVENTIONS.md gives sourced values, C_D0 fitted
//! to the phugoid), and a faithful rebuild lands within about 5 % in
//! frequency. The first aeroelastic mode's damping (paper 0.079) is NOT
//! reproduced by the published derivatives (about 0.025): that is asserted
//! as found, so that a change which silently "fixes" it is noticed.

use flexdyn::analysis::modes;
use flexdyn::model::{assemble, sea_derivatives, ModelKind};

fn vehicle() -> flexdyn::Vehicle<f64> {
    flexdyn::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/maewing2.toml"
    ))
    .expect("mAEWing2 file loads")
}

fn pole(kind: ModelKind, speed: f64, mode: &str) -> (f64, f64) {
    let v = vehicle().at_speed(speed);
    let modal = modes(&assemble(&v, kind).unwrap()).unwrap();
    let p = modal
        .pole(mode)
        .unwrap_or_else(|| panic!("no {mode}: {:?}", modal.poles));
    (p.wn, p.zeta)
}

fn within(what: &str, got: f64, paper: f64, rel: f64) {
    assert!(
        (got - paper).abs() <= rel * paper.abs(),
        "{what}: flexdyn {got:.4} vs paper {paper} (> {:.0} %)",
        rel * 100.0
    );
}

#[test]
fn table10_rigid_at_93_2_fps() {
    // Rigid short period within 2 %, 0.02 (docs/CONVENTIONS.md: 1-2 %); phugoid
    // within 3 % of Table 13's [0.085, 0.40] (C_D0 fitted to it).
    let (wn, z) = pole(ModelKind::Rigid, 93.2, "short_period");
    within("rigid short_period wn", wn, 11.49, 0.02);
    assert!((z - 0.60).abs() < 0.02);
    let (wn, z) = pole(ModelKind::Rigid, 93.2, "phugoid");
    within("rigid phugoid wn", wn, 0.40, 0.03);
    assert!((z - 0.085).abs() < 0.01);
}

#[test]
fn table10_fully_elastic_at_92_3_fps() {
    // Frequencies within 6 % (docs/CONVENTIONS.md: about 5 %; the short period is
    // 5.3 % low); dampings within 0.02 except aeroelastic_1 (the gap).
    for (mode, wn_p, z_p) in [
        ("short_period", 12.34, 0.69),
        ("phugoid", 0.37, 0.09),
        ("aeroelastic_1", 28.81, 0.079),
        ("aeroelastic_2", 110.14, 0.007),
        ("aeroelastic_3", 121.78, 0.045),
    ] {
        let (wn, z) = pole(ModelKind::Elastic, 92.3, mode);
        within(&format!("elastic {mode} wn"), wn, wn_p, 0.06);
        if mode != "aeroelastic_1" {
            assert!(
                (z - z_p).abs() < 0.02,
                "elastic {mode}: zeta {z} vs paper {z_p}"
            );
        }
    }
}

#[test]
fn known_gap_first_aeroelastic_mode_damping() {
    // docs/CONVENTIONS.md: "with the published derivatives the first
    // aeroelastic mode's damping comes out near 0.025, not 0.079".
    let (_, z) = pole(ModelKind::Elastic, 92.3, "aeroelastic_1");
    assert!((z - 0.025).abs() < 0.005, "aeroelastic_1 zeta {z}");
    assert!((z - 0.079).abs() > 0.04);
}

#[test]
fn table13_sea_denominator() {
    // Table 13 (SEA): [0.76, 11.90] short period, [0.09, 0.36] phugoid.
    // Within 3 % and 0.03 (the phugoid frequency prints two digits).
    let (wn, z) = pole(ModelKind::Sea, 92.3, "short_period");
    within("SEA short_period wn", wn, 11.90, 0.03);
    assert!((z - 0.76).abs() < 0.03, "{z}");
    let (wn, z) = pole(ModelKind::Sea, 92.3, "phugoid");
    within("SEA phugoid wn", wn, 0.36, 0.04);
    assert!((z - 0.09).abs() < 0.01, "{z}");
}

#[test]
fn table12_sea_derivatives() {
    // The alpha and q derivatives within 7 %; the control derivatives show
    // the mAEWing2 gap (up to 36 % on CL_delta_2 = 0.203): for them we check
    // the paper's qualitative finding, that the outboard flaps' CL more than
    // doubles (CL_delta_4, CL_delta_5 "increased by more than two times")
    // while CM_delta changes little.
    let v = vehicle();
    let m = assemble(&v, ModelKind::Sea).unwrap();
    let d = sea_derivatives(&v, &m);
    within("CL_alpha", d.CL_alpha, 7.19, 0.07);
    within("CL_q", d.CL_q, 6.52, 0.07);
    within("CM_alpha", d.CM_alpha, -0.25, 0.07);
    within("CM_q", d.CM_q, -2.06, 0.07);
    within("CL_delta_4", d.CL_delta[3], 0.681, 0.05);
    within("CL_delta_5", d.CL_delta[4], 0.973, 0.10);
    assert!(d.CL_delta[4] > 2.0 * v.controls[4].cl);
    assert!(d.CL_delta[3] > 1.8 * v.controls[3].cl);
    for j in 2..5 {
        within(
            &format!("CM_delta_{}", j + 1),
            d.CM_delta[j],
            v.controls[j].cm,
            0.10,
        );
    }
}
