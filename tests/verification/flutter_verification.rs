//! Flutter verification: mAEWing1 against paper Table 7 and the rebuild of
//! docs/CONVENTIONS.md; mAEWing2 against Table 14 with the documented gap.
//!
//! Sweeps: 30-160 kt in 0.5 kt steps at the file's density (1000 ft ISA),
//! derivatives held constant (paper Secs. V.B, VI.D). Every crossing is
//! refined to 1e-6 kt.

use flexdyn::analysis::flutter::{
    flutter, Direction, FlutterSweep, InstabilityPoint, PointKind, SweepOptions,
};
use flexdyn::model::ModelKind;

fn load(name: &str) -> flexdyn::Vehicle<f64> {
    flexdyn::load(format!(
        "{}/studies/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .expect("aircraft file loads")
}

fn sweep(name: &str, kind: ModelKind) -> (FlutterSweep, f64) {
    let v = load(name);
    let kt = v.units.speed_per_kt();
    let mut o = SweepOptions::new(30.0 * kt, 160.0 * kt, 0.5 * kt);
    o.tol = 1e-7 * kt;
    (flutter(&v, kind, &o, &mut |_, _| {}).expect("sweep"), kt)
}

fn find<'a>(
    s: &'a FlutterSweep,
    branch: &str,
    kind: PointKind,
    dir: Direction,
) -> Vec<&'a InstabilityPoint> {
    s.points
        .iter()
        .filter(|p| p.branch == branch && p.kind == kind && p.direction == dir)
        .collect()
}

fn one<'a>(
    s: &'a FlutterSweep,
    branch: &str,
    kind: PointKind,
    dir: Direction,
) -> &'a InstabilityPoint {
    let v = find(s, branch, kind, dir);
    assert_eq!(v.len(), 1, "{branch} {kind:?} {dir:?}: {:#?}", s.points);
    assert!(v[0].converged && v[0].residual < 1e-8, "{:?}", v[0]);
    v[0]
}

#[test]
fn maewing1_table7_body_freedom_flutter() {
    let (s, kt) = sweep("maewing1", ModelKind::Elastic);
    // BFF on the first aeroelastic branch (paper Sec. V.B: short period and
    // first aeroelastic mode coalescing). Paper Table 7: 63.0 kt, 4.85 Hz;
    // within 3 %. docs/CONVENTIONS.md rebuild: 64.06 kt, 4.875 Hz (to 0.05 kt).
    let p = one(
        &s,
        "aeroelastic_1",
        PointKind::Flutter,
        Direction::Destabilizing,
    );
    let v = p.speed / kt;
    assert!((v - 63.0).abs() / 63.0 < 0.03, "BFF {v} kt");
    assert!(
        (p.frequency_hz - 4.85).abs() / 4.85 < 0.03,
        "{} Hz",
        p.frequency_hz
    );
    assert!((v - 64.06).abs() < 0.05, "BFF {v} kt vs rebuild 64.06");
    assert!((p.frequency_hz - 4.875).abs() < 0.005);
    // It is the first destabilizing oscillatory crossing.
    let first = s
        .points
        .iter()
        .find(|p| p.kind == PointKind::Flutter && p.direction == Direction::Destabilizing)
        .unwrap();
    assert_eq!(first.branch, "aeroelastic_1");
    // The BFF branch does not restabilize below 160 kt in this model.
    assert!(find(
        &s,
        "aeroelastic_1",
        PointKind::Flutter,
        Direction::Restabilizing
    )
    .is_empty());
}

#[test]
fn maewing1_bending_torsion_flutter_and_restabilization() {
    let (s, kt) = sweep("maewing1", ModelKind::Elastic);
    // Second (bending-torsion) crossing, on the second aeroelastic branch.
    // Paper: about 90 kt, 9.75 Hz (read off Figure 5). docs/CONVENTIONS.md
    // rebuild: 84.5 kt, 9.99 Hz; flexdyn 84.523 kt, 9.985 Hz: within
    // 0.1 kt and 0.02 Hz of the rebuild (6 % below the paper's reading).
    let p = one(
        &s,
        "aeroelastic_2",
        PointKind::Flutter,
        Direction::Destabilizing,
    );
    let v = p.speed / kt;
    assert!((v - 84.5).abs() < 0.1, "{v} kt");
    assert!(
        (p.frequency_hz - 9.99).abs() < 0.02,
        "{} Hz",
        p.frequency_hz
    );
    // Restabilizing crossing near 149 kt (docs/CONVENTIONS.md). flexdyn finds it
    // at 148.73 kt, 7.61 Hz, on the branch that went unstable at 84.5 kt;
    // that branch's frequency falls smoothly from 10 to 7.6 Hz and stays
    // more than 1.3 Hz from the BFF branch, so the attribution is not a
    // tracking ambiguity.
    let r = one(
        &s,
        "aeroelastic_2",
        PointKind::Flutter,
        Direction::Restabilizing,
    );
    let v = r.speed / kt;
    assert!((v - 149.0).abs() < 1.0, "{v} kt");
    assert!(
        (r.frequency_hz - 7.61).abs() < 0.05,
        "{} Hz",
        r.frequency_hz
    );
    // Tracking is confident on the aeroelastic branches.
    for b in s
        .branches
        .iter()
        .filter(|b| b.name.starts_with("aeroelastic"))
    {
        assert!(b.confidence > 0.9, "{}: {}", b.name, b.confidence);
    }
    // The third aeroelastic mode stays stable (paper Sec. V.B).
    assert!(s.points.iter().all(|p| p.branch != "aeroelastic_3"));
}

#[test]
fn maewing1_rigid_model_has_no_flutter() {
    let (s, _) = sweep("maewing1", ModelKind::Rigid);
    assert!(
        s.points.iter().all(|p| p.branch.starts_with("phugoid")),
        "{:#?}",
        s.points
    );
}

#[test]
fn maewing2_table14_with_the_documented_gap() {
    let (s, kt) = sweep("maewing2", ModelKind::Elastic);
    // Paper Table 14: 74.5 kt / 4.01 Hz (paper model), 78.5 kt / 3.62 Hz
    // (NASTRAN). With the published derivatives the first aeroelastic mode
    // is under-damped (0.025 vs the paper's 0.079 at 92.3 ft/s,
    // docs/CONVENTIONS.md), and BFF comes out at 65.73 kt / 4.38 Hz: asserted
    // as found (65-67 kt, docs/CONVENTIONS.md), 12 % below the paper.
    let p = one(
        &s,
        "aeroelastic_1",
        PointKind::Flutter,
        Direction::Destabilizing,
    );
    let v = p.speed / kt;
    assert!((65.0..67.0).contains(&v), "BFF {v} kt");
    assert!((v - 65.73).abs() < 0.05, "BFF {v} kt");
    assert!(
        (p.frequency_hz - 4.38).abs() < 0.02,
        "{} Hz",
        p.frequency_hz
    );
    assert!(
        (v - 74.5).abs() / 74.5 > 0.1,
        "the gap closed: update the docs"
    );
    // The BFF branch restabilizes near 101 kt (docs/CONVENTIONS.md).
    let r = one(
        &s,
        "aeroelastic_1",
        PointKind::Flutter,
        Direction::Restabilizing,
    );
    assert!((r.speed / kt - 101.3).abs() < 0.5, "{} kt", r.speed / kt);
    // A real root crosses into the right half plane near 85 kt: the
    // phugoid pair splits into two real roots and one of them diverges.
    let d: Vec<_> = s
        .points
        .iter()
        .filter(|p| p.kind == PointKind::Divergence)
        .collect();
    assert_eq!(d.len(), 1, "{:#?}", s.points);
    assert_eq!(d[0].direction, Direction::Destabilizing);
    assert!(d[0].branch.starts_with("phugoid"));
    assert!(
        (d[0].speed / kt - 85.3).abs() < 0.5,
        "{} kt",
        d[0].speed / kt
    );
    assert_eq!(d[0].frequency_hz, 0.0);
}
