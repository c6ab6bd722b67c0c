//! The flutter-suppression study `studies/maewing2_suppression.toml`
//! (`minimize = "feedback_effort"` with `[optimize.suppression]`) end to
//! end: it converges from the file to the optimum of the same problem
//! built with the library (as examples/flutter_suppression.rs builds it),
//! its report carries open/closed-loop flutter, margins and the gain
//! schedule with their SVGs, the margins equal `loop_margins` computed
//! directly, and bad sections are typed errors naming the field.

use flexdyn::analysis::{loop_margins, response::log_space};
use flexdyn::evaluate::{evaluate, parse_speed, Design, Output, Request};
use flexdyn::model::ModelKind;
use flexdyn::optimize::{
    minimize_sqp, DesignObjective, DesignProblem, EffortProblem, OutputConstraint, SqpOptions,
    Status,
};
use flexdyn::study::optimize::{optimize_study, RunOptions};
use std::path::PathBuf;

const KS: &str = "ks_damping(zeta_min=0.005,rho=400,points=41)";

/// The example's problem over `range`, solved by the library directly.
fn library_optimum(range: &str) -> Vec<f64> {
    let mut v = flexdyn::load("studies/maewing2_feedback.toml").unwrap();
    v.feedback[0].gain = 0.0;
    v.feedback[0].blend = vec![1.0, 1.0];
    let mut d = Design::new(v);
    d.add("feedback[0].gain", -0.012, 0.0, Some(0.01)).unwrap();
    d.add("feedback[0].blend[1]", 0.0, 3.0, Some(1.0)).unwrap();
    let ks: Output = KS.parse().unwrap();
    let cons = vec![OutputConstraint {
        output: ks.clone(),
        range: Some(range.into()),
        lower: f64::NEG_INFINITY,
        upper: 0.0,
        at: None,
    }];
    let p = EffortProblem::new(
        DesignProblem::new(d, ModelKind::Elastic, DesignObjective::Minimize(ks), cons).unwrap(),
    )
    .unwrap();
    let sol = minimize_sqp(&p, &p.inner().z0(), &SqpOptions::default(), vec![]).unwrap();
    assert_eq!(sol.status, Status::Converged, "{}", sol.message);
    p.inner().to_physical(&sol.x)
}

fn tempdir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("flexdyn_fbstudy_{tag}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn suppression_study_reaches_the_library_optimum_and_reports_it() {
    let s = flexdyn::study::load("studies/maewing2_suppression.toml").unwrap();
    let (results, md) = optimize_study(&s, RunOptions::default()).unwrap();
    let doc = results.optimize.as_ref().unwrap();
    assert_eq!(doc.status, "converged", "{}", doc.message);
    let x: Vec<f64> = doc.variables.iter().map(|v| v.value).collect();
    // Same problem, same start, same SQP settings: the two runs are the
    // same arithmetic, so they agree far below the KKT tolerance (1e-8
    // scaled); 1e-7 relative allows for a different evaluation order.
    let lib = library_optimum("40kt..100kt");
    for (a, b) in x.iter().zip(&lib) {
        assert!(
            (a - b).abs() <= 1e-7 * b.abs(),
            "study {x:?} vs library {lib:?}"
        );
    }
    // the objective is ||K||_F^2 = gain^2 (1 + b^2), recomputed here
    let e = x[0] * x[0] * (1.0 + x[1] * x[1]);
    assert!((doc.objective.final_value - e).abs() <= 1e-12 * e, "{e}");
    assert_eq!(doc.objective.name, "feedback_effort");
    assert_eq!(doc.objective.initial, 0.0);

    let fb = doc.feedback.as_ref().expect("suppression report");
    let kt = parse_speed("1kt", s.vehicle.units).unwrap();
    // open loop: body-freedom flutter at 65.73 kt (README; an independent
    // evaluation of flutter.speed of the file's open loop)
    let open = {
        let v = &s.vehicle;
        let req = Request::new(
            ModelKind::Elastic,
            Output::parse_list("flutter.speed").unwrap(),
        )
        .with_range("30kt..150kt", v)
        .unwrap();
        evaluate(&Design::new(v.clone()), &req)
            .unwrap()
            .value(0)
            .unwrap()
    };
    assert_eq!(fb.open_loop.flutter_speed, Some(open));
    assert!((open / kt - 65.73).abs() < 0.01, "{}", open / kt);
    // closed loop: no flutter crossing left in 30..150 kt
    assert_eq!(fb.closed_loop.flutter_speed, None);
    assert_eq!(fb.closed_loop.gain, x[0]);
    assert_eq!(fb.closed_loop.blend, vec![1.0, x[1]]);

    // margins: the same numbers as loop_margins of the final design
    let omegas = log_space(0.5, 200.0, 800).unwrap();
    assert_eq!(fb.margins.len(), 4);
    for m in &fb.margins {
        let mut at = s.vehicle.clone();
        at.feedback[0].gain = x[0];
        at.feedback[0].blend[1] = x[1];
        at.flight.speed = m.speed;
        let d = loop_margins(&at, ModelKind::Elastic, 0, &omegas).unwrap();
        assert_eq!(d.gain_margin_db, m.gain_margin_db);
        assert_eq!(d.phase_margin_deg, m.phase_margin_deg);
        assert_eq!(d.open_loop_unstable, m.open_loop_unstable);
    }
    // open-loop BFF is unstable at 80 and 95 kt and not at 50 kt
    assert_eq!(fb.margins[0].open_loop_unstable, 0);
    assert!(fb.margins[2].open_loop_unstable > 0);

    // gain schedule: each point is the library optimum over V +- 2 kt
    assert_eq!(fb.schedule.len(), 5);
    for r in &fb.schedule {
        assert_eq!(r.status, "converged");
        let v = r.speed / kt;
        if (v - 80.0).abs() < 1e-9 || (v - 100.0).abs() < 1e-9 {
            let lib = library_optimum(&format!("{}kt..{}kt", v - 2.0, v + 2.0));
            for (a, b) in r.variables.iter().zip(&lib) {
                assert!(
                    (a - b).abs() <= 1e-7 * b.abs(),
                    "{v} kt: {:?} vs {lib:?}",
                    r.variables
                );
            }
        }
    }

    for needle in [
        "## Flutter-suppression feedback",
        "### Margins at the loop break point",
        "### Gain schedule",
        "open_loop/v_g.svg",
        "closed_loop/root_locus.svg",
        "feedback_schedule.svg",
        "65.73 kt",
        "none in 30kt..150kt",
    ] {
        assert!(md.contains(needle), "missing {needle}:\n{md}");
    }
    let dir = tempdir("svg");
    flexdyn::study::write_outputs(&dir.join("out"), &results, &md).unwrap();
    for f in [
        "open_loop/v_g.svg",
        "open_loop/root_locus.svg",
        "closed_loop/v_g.svg",
        "closed_loop/root_locus.svg",
        "feedback_schedule.svg",
    ] {
        let t = std::fs::read_to_string(dir.join("out").join(f)).unwrap();
        assert!(t.starts_with("<svg") && t.contains("</svg>"), "{f}");
    }
    let json = std::fs::read_to_string(dir.join("out/results.json")).unwrap();
    let j: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(
        j["optimize"]["feedback"]["schedule"]
            .as_array()
            .unwrap()
            .len(),
        5
    );
    let _ = std::fs::remove_dir_all(dir);
}

fn error_of(optimize: &str) -> String {
    let dir = tempdir(&format!("bad{}", optimize.len()));
    let aircraft = std::fs::canonicalize("studies/maewing2_feedback.toml").unwrap();
    let p = dir.join("s.toml");
    std::fs::write(
        &p,
        format!(
            "name = \"t\"\naircraft = {:?}\n{optimize}",
            aircraft.display().to_string()
        ),
    )
    .unwrap();
    let msg = match flexdyn::study::load(&p) {
        Err(e) => e.to_string(),
        Ok(s) => optimize_study(&s, RunOptions::default())
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default(),
    };
    let _ = std::fs::remove_dir_all(dir);
    msg
}

#[test]
fn bad_suppression_sections_are_typed_errors_naming_the_field() {
    let head = "[optimize]\n[[optimize.variables]]\nparam = \"feedback[0].gain\"\nlower = -0.01\nupper = 0.0\nscale = 0.01\n\
                [optimize.objective]\nminimize = \"feedback_effort\"\n";
    let ks = "[[optimize.constraints]]\noutput = \"ks_damping(zeta_min=0.005,rho=400,points=41)\"\nrange = \"40kt..100kt\"\nupper = 0.0\n";
    let cases: Vec<(String, &[&str])> = vec![
        (
            head.to_string(),
            &["optimize.objective.minimize", "without constraints"],
        ),
        (
            head.replace(
                "minimize = \"feedback_effort\"",
                "maximize = \"feedback_effort\"",
            ),
            &["optimize.objective.maximize", "can only be minimized"],
        ),
        (
            head.replace("[optimize]\n", "[optimize]\nmethod = \"lbfgs\"\n"),
            &["optimize.objective.minimize", "sqp"],
        ),
        (
            format!("{head}{ks}[optimize.suppression]\nloop = 3\n"),
            &["optimize.suppression.loop", "1 [[feedback]] loop"],
        ),
        (
            format!("{head}{ks}[optimize.suppression]\nschedule = [\"60kt\", \"fast\"]\n"),
            &["optimize.suppression.schedule[1]", "speed unit"],
        ),
        (
            format!("{head}{ks}[optimize.suppression]\nfrequencies = [10.0, 1.0]\n"),
            &["optimize.suppression.frequencies", "0 < w_min < w_max"],
        ),
        (
            format!("{head}{ks}[optimize.suppression]\nband = \"-1kt\"\n"),
            &["optimize.suppression.band", "positive"],
        ),
        (
            format!("{head}{ks}[optimize.suppression]\nflutter_range = \"150kt..30kt\"\n"),
            &["optimize.suppression.flutter_range", "FROM < TO"],
        ),
        (
            format!("{head}{ks}[optimize.suppression]\nschedul = [\"60kt\"]\n"),
            &["schedul", "schedule"],
        ),
    ];
    for (text, needles) in &cases {
        let e = error_of(text);
        assert!(e.contains("s.toml"), "no file in `{e}` for\n{text}");
        for n in *needles {
            assert!(e.contains(n), "`{n}` not in `{e}` for\n{text}");
        }
    }
    // an aircraft without [[feedback]]: the effort objective is refused
    let dir = tempdir("nofb");
    let aircraft = std::fs::canonicalize("studies/maewing2.toml").unwrap();
    let p = dir.join("s.toml");
    std::fs::write(
        &p,
        format!(
            "name = \"t\"\naircraft = {:?}\n[optimize]\n[[optimize.variables]]\nparam = \"mass.iyy\"\n\
             [optimize.objective]\nminimize = \"feedback_effort\"\n{ks}",
            aircraft.display().to_string()
        ),
    )
    .unwrap();
    let s = flexdyn::study::load(&p).unwrap();
    let e = optimize_study(&s, RunOptions::default())
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("optimize.objective.minimize") && e.contains("no [[feedback]]"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(dir);
}
