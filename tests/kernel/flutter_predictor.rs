//! The predictor-matched tracker (first-order `d lambda`, issue 12 part 3)
//! against the eigenvector-correlation tracker it replaces on unambiguous
//! steps: the same crossings (kind, direction, branch name, speed to
//! 1e-6 kt) on every shipped aircraft and on random aircraft (3-10 modes),
//! with far fewer bisections on the random ones.

use flexdyn::analysis::flutter::{flutter, FlutterSweep, SweepOptions};
use flexdyn::model::ModelKind;
use flexdyn::vehicle::Vehicle;

/// Sweep with the predictor on and off (the CLI's default grid, 30-160 kt
/// by 0.5 kt, crossings converged to 1e-7 kt as `flexdyn flutter` does).
fn both(v: &Vehicle<f64>, kind: ModelKind) -> (FlutterSweep, FlutterSweep) {
    let kt = v.units.speed_per_kt();
    let mut opts = SweepOptions::new(30.0 * kt, 160.0 * kt, 0.5 * kt);
    opts.tol = 1e-7 * kt;
    let new = flutter(v, kind, &opts, &mut |_, _| {}).expect("predictor sweep");
    opts.track.predictor = false;
    let old = flutter(v, kind, &opts, &mut |_, _| {}).expect("correlation sweep");
    (new, old)
}

/// Same crossings: the refinement converges each to 1e-7 kt, so two
/// trackers that bracket the same root agree to well within 1e-6 kt.
fn same_crossings(what: &str, kt: f64, new: &FlutterSweep, old: &FlutterSweep) {
    let show = |s: &FlutterSweep| {
        s.points
            .iter()
            .map(|p| {
                format!(
                    "{} {} {:?} {:.7}",
                    p.branch,
                    p.kind.name(),
                    p.direction,
                    p.speed / kt
                )
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(
        new.points.len(),
        old.points.len(),
        "{what}: {:#?} vs {:#?}",
        show(new),
        show(old)
    );
    for (p, q) in new.points.iter().zip(&old.points) {
        assert!(
            p.kind == q.kind
                && p.direction == q.direction
                && p.branch == q.branch
                && (p.speed - q.speed).abs() < 1e-6 * kt,
            "{what}: {:#?} vs {:#?}",
            show(new),
            show(old)
        );
    }
}

#[test]
fn shipped_aircraft_same_crossings() {
    let shipped = flexdyn::testing::shipped_aircraft().expect("the studies folders are readable");
    let mut swept = 0;
    for (f, v) in &shipped {
        swept += 1;
        let kt = v.units.speed_per_kt();
        for kind in [ModelKind::Elastic, ModelKind::Rigid] {
            let (new, old) = both(v, kind);
            let what = format!("{} {kind:?}", f.display());
            same_crossings(&what, kt, &new, &old);
            // prediction settles steps correlation found weak, never the
            // other way round here
            assert!(
                new.refinements <= old.refinements && new.weak_steps.len() <= old.weak_steps.len(),
                "{what}: {:?} vs {:?}",
                new.tracking,
                old.tracking
            );
            eprintln!(
                "{what}: {} crossings; bisections {} (correlation tracker {})",
                new.points.len(),
                new.refinements,
                old.refinements
            );
        }
    }
    // geri, geri_schmidt, maewing1, maewing2, maewing2_calibrated at least
    assert!(swept >= 5, "{swept} aircraft files");
}

#[test]
fn random_aircraft_same_crossings() {
    let (mut new_total, mut old_total) = (0, 0);
    for n in 3..=10 {
        for seed in 1..=3 {
            let v = flexdyn::testing::random_aircraft(n, seed).unwrap();
            let kt = v.units.speed_per_kt();
            let (new, old) = both(&v, ModelKind::Elastic);
            let what = format!("random {n} modes seed {seed}");
            same_crossings(&what, kt, &new, &old);
            eprintln!(
                "{what}: {} crossings; bisections {} (correlation tracker {}), {:?} / {:?}",
                new.points.len(),
                new.refinements,
                old.refinements,
                new.tracking,
                old.tracking
            );
            new_total += new.refinements;
            old_total += old.refinements;
        }
    }
    eprintln!("bisections: {new_total} against {old_total}");
    assert!(new_total < old_total, "{new_total} vs {old_total}");
}
