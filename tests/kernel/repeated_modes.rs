//! Exactly repeated eigenvalues (issue 10): two structurally identical,
//! aerodynamically decoupled modes share one eigenvalue, so the eigenvectors
//! are any basis of a two-dimensional eigenspace. `analyze` must still name
//! each pole after its own mode (with full confidence), flag the pair as
//! repeated, and leave every basis-independent result unchanged.

use crate::common;

use flexdyn::analysis::modes;
use flexdyn::model::{assemble, ModelKind};

/// mAEWing1's rigid data with two identical modes whose aerodynamic
/// coupling is zero: the structural eigenvalue `-zeta w +- i w sqrt(1 -
/// zeta^2)` (7 Hz, 2 %) is double in the fully elastic model.
fn twin_modes() -> String {
    let mode = |name: &str| {
        format!(
            r#"
[[modes]]
name = "{name}"
frequency_hz = 7.0
damping = 0.02
generalized_mass = 0.0833
CL_eta = 0.0
CL_etadot = 0.0
CM_eta = 0.0
CM_etadot = 0.0
CQ_alpha = 0.0
CQ_q = 0.0
CQ_eta = [0.0, 0.0]
CQ_etadot = [0.0, 0.0]
CQ_delta = [0.0]
pitch_slope = 0.0
"#
        )
    };
    format!(
        r#"
name = "twins"
units = "us"
elastic_rates = "per_V"
[reference]
area = 11.55
chord = 1.312
span = 10.0
[mass]
weight = 14.7
iyy = 0.3983
[flight]
speed = 85.3
altitude = 1000.0
[rigid]
CL_alpha = 4.59
CL_q = 4.13
CM_alpha = -0.16
CM_q = -1.85
CD_0 = 0.0
CD_alpha = 0.0
CD_q = 0.0
[[controls]]
name = "delta_1"
CL = 0.5
CD = 0.0
CM = -0.2
{}{}"#,
        mode("left twin"),
        mode("right twin")
    )
}

#[test]
fn twin_modes_are_named_apart_with_full_confidence() {
    let v = common::vehicle(&twin_modes());
    let m = assemble(&v, ModelKind::Elastic).expect("assembles");
    let modal = modes(&m).expect("eigen");
    let ae: Vec<_> = modal
        .poles
        .iter()
        .filter(|p| p.mode.starts_with("aeroelastic"))
        .collect();
    let names: Vec<&str> = ae.iter().map(|p| p.mode.as_str()).collect();
    assert_eq!(
        names,
        ["aeroelastic_1", "aeroelastic_2"],
        "{:#?}",
        modal.poles
    );
    let w = 2.0 * std::f64::consts::PI * 7.0;
    for p in &ae {
        // Localized on its own mode: participation 1 up to rounding (the
        // modes are exactly decoupled, so any leak is round-off).
        assert!(p.confidence > 1.0 - 1e-9, "{p:?}");
        assert!(p.repeated, "{p:?}");
        // The structural eigenvalue itself (decoupled: exact to rounding).
        assert!((p.wn - w).abs() < 1e-9 * w, "{p:?}");
        assert!((p.zeta - 0.02).abs() < 1e-12, "{p:?}");
    }
    // The rigid poles are not repeated.
    assert!(modal
        .poles
        .iter()
        .filter(|p| !p.mode.starts_with("aeroelastic"))
        .all(|p| !p.repeated));
}

#[test]
fn localized_basis_is_still_an_eigen_decomposition() {
    let v = common::vehicle(&twin_modes());
    let m = assemble(&v, ModelKind::Elastic).expect("assembles");
    let modal = modes(&m).expect("eigen");
    let e = &modal.eigen;
    let n = e.len();
    let a = m.a.map(|x| nalgebra::Complex::new(x, 0.0));
    let scale = a.norm();
    for i in 0..n {
        let v = e.right.column(i);
        let r = &a * v - v * e.values[i];
        assert!(
            r.norm() < 1e-12 * scale,
            "A v = lambda v fails for {i}: {}",
            r.norm()
        );
        let wl = e.left.row(i);
        let r = wl * &a - wl * e.values[i];
        assert!(
            r.norm() < 1e-12 * scale * wl.norm(),
            "w A = lambda w fails for {i}"
        );
    }
    let wv = &e.left * &e.right;
    let id = nalgebra::DMatrix::<nalgebra::Complex<f64>>::identity(n, n);
    assert!((wv - id).norm() < 1e-12, "W V = I fails");
}

#[test]
fn analyze_text_notes_the_repeated_pair() {
    let v = common::vehicle(&twin_modes());
    let doc = flexdyn::study::analyze_models(&v, &[ModelKind::Elastic], false, |_| None)
        .expect("analyze");
    let text = doc.to_text();
    assert!(
        text.contains("aeroelastic_1, aeroelastic_2 share a repeated eigenvalue"),
        "{text}"
    );
    let json = serde_json::to_value(&doc).expect("json");
    let poles = json["models"][0]["poles"].as_array().expect("poles");
    let flagged = poles.iter().filter(|p| p["repeated"] == true).count();
    assert_eq!(flagged, 2, "{json}");
}
