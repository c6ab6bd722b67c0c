//! The gust-load-alleviation study (`studies/maewing2_gla.toml`): the
//! optimum of its load-factor loop against an exhaustive grid, its active
//! constraints, and the report's open- and closed-loop gust loads against
//! independent evaluations of the open-loop file.

use flexdyn::evaluate::{evaluate, Design, Output, Request};
use flexdyn::model::ModelKind;
use flexdyn::study::optimize::{optimize_study, RunOptions};

const RMS: &str = "rms(nz_cg,spectrum=dryden,sigma=3,L=1000)";
const FLAP: &str = "rms(delta_1,spectrum=dryden,sigma=3,L=1000)";
const KS: &str = "ks_damping(zeta_min=0.005,rho=1000,points=46)";

/// Objective, flap RMS and KS margin of the loop at `(gain, b)`; `None`
/// where the closed loop is unstable at the flight condition.
fn point(gain: f64, b: f64) -> Option<(f64, f64, f64)> {
    let mut v = flexdyn::load("studies/maewing2_gla_loop.toml").unwrap();
    v.feedback[0].gain = gain;
    v.feedback[0].blend = vec![1.0, b];
    let outs = Output::parse_list(&format!("{RMS},{FLAP},{KS}")).unwrap();
    let req = Request::new(ModelKind::Elastic, outs)
        .with_range("35kt..80kt", &v)
        .unwrap();
    let e = evaluate(&Design::new(v), &req).ok()?;
    Some((e.value(0).ok()?, e.value(1).ok()?, e.value(2).ok()?))
}

/// The study converges with both constraints active (the flap RMS at its
/// 1.5 deg bound to 1e-7, the KS margin at 0 to 1e-8), and no point of a
/// 41 x 41 grid over gain in [0.0005, 0.02] and b in [-1, 1] (and of a
/// finer 21 x 21 grid around the optimum) that satisfies both constraints
/// has a lower RMS load factor by more than 1e-4 relative (the grids'
/// feasible points near the active constraints' corner approach the
/// optimum from inside).
#[test]
fn gla_study_reaches_the_grid_optimum() {
    let s = flexdyn::study::load("studies/maewing2_gla.toml").unwrap();
    let (results, md) = optimize_study(&s, RunOptions::default()).unwrap();
    let doc = results.optimize.as_ref().unwrap();
    assert_eq!(doc.status, "converged", "{}", doc.message);
    let x: Vec<f64> = doc.variables.iter().map(|v| v.value).collect();
    let (obj, flap, ks) = point(x[0], x[1]).unwrap();
    assert!((obj - doc.objective.final_value).abs() <= 1e-12 * obj);
    assert!((flap - 0.02618).abs() <= 1e-7, "{flap}");
    assert!(ks.abs() <= 1e-8, "{ks}");
    let mut best = f64::INFINITY;
    let mut scan = |g0: f64, g1: f64, b0: f64, b1: f64, n: usize| {
        for i in 0..n {
            for j in 0..n {
                let g = g0 + (g1 - g0) * i as f64 / (n - 1) as f64;
                let b = b0 + (b1 - b0) * j as f64 / (n - 1) as f64;
                if let Some((o, f, k)) = point(g, b) {
                    if f <= 0.02618 && k <= 0.0 {
                        best = best.min(o);
                    }
                }
            }
        }
    };
    scan(0.0005, 0.02, -1.0, 1.0, 41);
    scan(x[0] - 0.001, x[0] + 0.001, x[1] - 0.2, x[1] + 0.2, 21);
    assert!(
        best >= obj * (1.0 - 1e-4),
        "grid {best} below the optimum {obj}"
    );
    // the report: the gust section and the feedback loop's
    for s in [
        "## Gust loads: open and closed loop",
        "## Feedback loop",
        "gust/psd_nz_cg.svg",
        "none in 30kt..150kt",
    ] {
        assert!(md.contains(s), "report lacks {s}");
    }
}

/// The report's open loop is the file at gain 0 (its RMS an independent
/// `rms(nz_cg,..)` evaluation of `maewing2_gla_loop.toml` as shipped), the
/// closed loop the optimum (its RMS the objective's final value), the
/// reduction at least 20 %, the flap's commanded RMS 0 open loop and at its
/// bound closed loop, and the critical 1-cos peak of the load factor at
/// least 5 % lower.
#[test]
fn gla_report_shows_the_reduction() {
    let s = flexdyn::study::load("studies/maewing2_gla.toml").unwrap();
    let (results, _) = optimize_study(&s, RunOptions::default()).unwrap();
    let doc = results.optimize.as_ref().unwrap();
    let g = doc.gust.as_ref().unwrap();
    let out = |d: &flexdyn::study::gust::GustDoc, name: &str| {
        d.models[0]
            .outputs
            .iter()
            .find(|o| o.output == name)
            .unwrap()
            .clone()
    };
    let v = flexdyn::load("studies/maewing2_gla_loop.toml").unwrap();
    let open = evaluate(
        &Design::new(v),
        &Request::new(ModelKind::Elastic, Output::parse_list(RMS).unwrap()),
    )
    .unwrap()
    .value(0)
    .unwrap();
    let (o, c) = (out(&g.open_loop, "nz_cg"), out(&g.closed_loop, "nz_cg"));
    assert!((o.rms.unwrap() - open).abs() <= 1e-12 * open);
    let fin = doc.objective.final_value;
    assert!((c.rms.unwrap() - fin).abs() <= 1e-12 * fin);
    assert!(
        c.rms.unwrap() <= 0.8 * o.rms.unwrap(),
        "{:?} {:?}",
        c.rms,
        o.rms
    );
    assert_eq!(out(&g.open_loop, "delta_1").rms, Some(0.0));
    assert!((out(&g.closed_loop, "delta_1").rms.unwrap() - 0.02618).abs() <= 1e-7);
    assert!(c.critical.peak.abs() < 0.95 * o.critical.peak.abs());
    assert_eq!(g.closed_loop.turbulence.spectrum, "dryden");
}
