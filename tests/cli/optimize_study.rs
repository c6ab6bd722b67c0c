//! `[optimize]` study sections end to end: the shipped flutter-margin and
//! calibration studies, an interrupted and resumed `flexdyn optimize`,
//! linear and multi-point constraints, the exact-Hessian option, and the
//! errors of bad sections.

use flexdyn::evaluate::{evaluate, parse_speed, Design, Output, Request};
use flexdyn::model::ModelKind;
use flexdyn::optimize::{
    minimize_sqp, DesignObjective, DesignProblem, OutputConstraint, SqpOptions, Status,
};
use flexdyn::study::optimize::{optimize_study, OptimizeDoc, RunOptions};
use std::path::{Path, PathBuf};
use std::process::Command;

fn run_study(path: &str) -> OptimizeDoc {
    let s = flexdyn::study::load(path).unwrap();
    let (r, md) = optimize_study(&s, RunOptions::default()).unwrap();
    assert!(md.contains("## Optimization"), "{md}");
    r.optimize.unwrap()
}

fn value(doc: &OptimizeDoc, name: &str) -> f64 {
    doc.variables.iter().find(|v| v.name == name).unwrap().value
}

/// The same problem built directly (as tests/optimize_design.rs does).
fn direct_flutter_margin() -> Vec<f64> {
    let v = flexdyn::load("studies/maewing2.toml").unwrap();
    let units = v.units;
    let mut d = Design::new(v);
    d.add("modes[0].frequency_hz", 4.0, 10.0, Some(5.0))
        .unwrap();
    d.add("mass.iyy", 0.5, 1.5, None).unwrap();
    let cons = vec![
        OutputConstraint::new(
            "flutter.speed".parse().unwrap(),
            parse_speed("80kt", units).unwrap(),
            f64::INFINITY,
        )
        .with_range("30kt..150kt"),
        OutputConstraint::new("short_period.zeta".parse().unwrap(), 0.35, f64::INFINITY),
    ];
    let p = DesignProblem::new(d, ModelKind::Elastic, DesignObjective::DesignChange, cons).unwrap();
    let sol = minimize_sqp(&p, &p.z0(), &SqpOptions::default(), vec![]).unwrap();
    assert_eq!(sol.status, Status::Converged);
    p.to_physical(&sol.x)
}

#[test]
fn flutter_margin_study_reaches_the_library_optimum() {
    let doc = run_study("studies/maewing2_flutter_margin.toml");
    assert_eq!(doc.status, "converged", "{}", doc.message);
    // SQP convergence test: scaled KKT residual <= tolerance 1e-8.
    assert!(doc.kkt_residual <= 1e-8, "{}", doc.kkt_residual);
    // The start-point derivative check agrees (bound of the report).
    assert!(doc
        .derivative_check
        .functions
        .iter()
        .all(flexdyn::study::optimize::run::agrees));
    // Same optimum as the problem built directly with the library; both
    // converge to KKT 1e-8, so the designs agree far below 1e-6 relative.
    let x = direct_flutter_margin();
    let f1 = value(&doc, "modes[0].frequency_hz");
    let iyy = value(&doc, "mass.iyy");
    assert!((f1 - x[0]).abs() < 1e-6 * x[0], "{f1} vs {}", x[0]);
    assert!((iyy - x[1]).abs() < 1e-6 * x[1], "{iyy} vs {}", x[1]);
    // tests/optimize_design.rs's optimum: 6.822 Hz, Iyy 0.8115.
    assert!((f1 - 6.822).abs() < 1e-3 && (iyy - 0.8115).abs() < 1e-4);
    // design_change recomputed from the reported values.
    let dc = ((f1 - 5.54) / 5.54).powi(2) + ((iyy - 0.8725) / 0.8725).powi(2);
    assert!((doc.objective.final_value - dc).abs() < 1e-12);

    // The final aircraft file is complete: loaded on its own, its flutter
    // speed is the 80 kt bound (1e-5 kt: the sweep refinement) and the
    // short-period damping holds.
    let dir = tempdir("fm_final");
    let file = dir.join("final.toml");
    std::fs::write(&file, &doc.aircraft_toml).unwrap();
    let v = flexdyn::load(&file).unwrap();
    let kt = parse_speed("1kt", v.units).unwrap();
    let d = Design::new(v.clone());
    let req = Request::new(
        ModelKind::Elastic,
        Output::parse_list("flutter.speed").unwrap(),
    )
    .with_range("30kt..150kt", &v)
    .unwrap();
    let bff = evaluate(&d, &req).unwrap().value(0).unwrap() / kt;
    assert!((bff - 80.0).abs() < 1e-5, "{bff}");
    let req = Request::new(
        ModelKind::Elastic,
        Output::parse_list("short_period.zeta").unwrap(),
    );
    assert!(evaluate(&d, &req).unwrap().value(0).unwrap() >= 0.35 - 1e-8);
    // The report's V-g chart data: the final design flutters at 80 kt.
    let fl = doc.final_flutter.as_ref().unwrap();
    assert!(fl
        .points
        .iter()
        .any(|p| p.branch == "aeroelastic_1" && (p.speed - 80.0).abs() < 1e-4));
    // Active flutter constraint with a negative multiplier (raising the
    // bound raises the optimal design change), inactive damping bound.
    assert!(doc.constraints[0].active && doc.constraints[0].multiplier < 0.0);
    assert!(!doc.constraints[1].active);
}

/// Sum of squared relative residuals of the study's 20 Table 11 residues
/// at given slopes, computed with the plain evaluation path.
fn sum_of_squares(slopes: &[f64]) -> f64 {
    let text = std::fs::read_to_string("studies/maewing2_calibration.toml").unwrap();
    let doc: toml::Table = toml::from_str(&text).unwrap();
    let res = doc["optimize"]["residuals"].as_array().unwrap();
    let v = flexdyn::load("studies/maewing2_calibrated.toml").unwrap();
    let names = [
        "modes[0].pitch_slope",
        "modes[1].pitch_slope",
        "modes[2].pitch_slope",
    ];
    let mut d = Design::with_variables(v, &names).unwrap();
    d.set_values(slopes).unwrap();
    let outs: Vec<Output> = res
        .iter()
        .map(|r| r["output"].as_str().unwrap().parse().unwrap())
        .collect();
    let e = evaluate(&d, &Request::new(ModelKind::Elastic, outs)).unwrap();
    res.iter()
        .enumerate()
        .map(|(i, r)| {
            let t = r["target"].as_float().unwrap();
            ((e.value(i).unwrap() - t) / t).powi(2)
        })
        .sum()
}

#[test]
fn calibration_study_is_a_least_squares_minimum() {
    let doc = run_study("studies/maewing2_calibration.toml");
    assert_eq!(doc.status, "converged", "{}", doc.message);
    let fit = doc.fit.as_ref().unwrap();
    assert_eq!(fit.residuals.len(), 20);
    let s: Vec<f64> = doc.variables.iter().map(|v| v.value).collect();
    // The reported sum of squares is the independent one.
    let f = sum_of_squares(&s);
    assert!((f - fit.statistics.sum_of_squares).abs() < 1e-10 * f, "{f}");
    // A local minimum: every coordinate step of 1e-3 (a few % of the
    // standard errors) increases the sum (independent of the Jacobian).
    for j in 0..3 {
        for h in [-1e-3, 1e-3] {
            let mut p = s.clone();
            p[j] += h;
            assert!(sum_of_squares(&p) > f, "slope {j} step {h}");
        }
    }
    // Better, in this criterion, than the hand calibration (and its mirror
    // image: magnitudes do not fix the sign of the first slope).
    assert!(f < sum_of_squares(&[-0.35717, -0.04700, 0.05730]));
    assert!(f < sum_of_squares(&[0.35717, -0.04700, 0.05730]));
    // Standard errors: sqrt(diag(sigma^2 (J^T J)^-1)), positive, and a
    // correlation matrix with unit diagonal, symmetric, |r| <= 1.
    let se = fit.statistics.standard_errors.as_ref().unwrap();
    let c = fit.statistics.correlation.as_ref().unwrap();
    for (j, row) in c.iter().enumerate() {
        assert!(se[j] > 0.0 && se[j].is_finite());
        assert!((row[j] - 1.0).abs() < 1e-12);
        for (k, r) in row.iter().enumerate() {
            assert!((r - c[k][j]).abs() < 1e-12 && r.abs() <= 1.0 + 1e-12);
        }
    }
}

fn tempdir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("flexdyn_optstudy_{tag}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The shipped flutter-margin study with another iteration limit, the
/// aircraft path made absolute.
fn margin_study(dir: &Path, max_iterations: u64) -> PathBuf {
    let text = std::fs::read_to_string("studies/maewing2_flutter_margin.toml").unwrap();
    let aircraft = std::fs::canonicalize("studies/maewing2.toml").unwrap();
    let text = text
        .replace(
            "max_iterations = 50",
            &format!("max_iterations = {max_iterations}"),
        )
        .replace(
            "aircraft = \"maewing2.toml\"",
            &format!("aircraft = {:?}", aircraft.display().to_string()),
        );
    let p = dir.join("study.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn optimize_cli(study: &Path, out: &Path, resume: bool) -> serde_json::Value {
    let mut c = Command::new(env!("CARGO_BIN_EXE_flexdyn"));
    c.arg("optimize")
        .arg(study)
        .arg("--json")
        .arg("--out")
        .arg(out);
    if resume {
        c.arg("--resume");
    }
    let o = c.output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn interrupted_optimize_resumes_to_the_same_optimum() {
    let dir = tempdir("resume");
    let out = dir.join("out");
    // Fresh, uninterrupted run.
    let full = optimize_cli(&margin_study(&dir, 50), &dir.join("fresh"), false);
    assert_eq!(full["status"], "converged");
    // The contract's --json keys, exactly.
    let mut keys: Vec<&str> = full
        .as_object()
        .unwrap()
        .keys()
        .map(String::as_str)
        .collect();
    keys.sort();
    assert_eq!(
        keys,
        [
            "constraints",
            "evaluations",
            "iterations",
            "kkt_residual",
            "objective",
            "status",
            "variables"
        ]
    );
    // Stopped after 2 iterations, then resumed with the full limit.
    let part = optimize_cli(&margin_study(&dir, 2), &out, false);
    assert_eq!(part["status"], "iteration_limit");
    assert_eq!(part["iterations"], 2);
    assert!(out.join("optimize_checkpoint.json").is_file());
    let resumed = optimize_cli(&margin_study(&dir, 50), &out, true);
    assert_eq!(resumed["status"], "converged");
    // Same iterates (the checkpoint holds the whole solver state), so the
    // same optimum to round-off and the same total iteration count.
    assert_eq!(resumed["iterations"], full["iterations"]);
    for j in 0..2 {
        let a = full["variables"][j]["value"].as_f64().unwrap();
        let b = resumed["variables"][j]["value"].as_f64().unwrap();
        assert!((a - b).abs() <= 1e-12 * a.abs(), "{a} vs {b}");
    }
    for f in [
        "report.md",
        "results.json",
        "optimize_history.csv",
        "optimize_convergence.svg",
        "optimize_variables.svg",
        "optimized_aircraft.toml",
        "final_design/v_g.svg",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    // The resumed run's history (kept in the checkpointed state) is the
    // uninterrupted run's, row for row, one row per iteration.
    let csv = std::fs::read_to_string(out.join("optimize_history.csv")).unwrap();
    let fresh = std::fs::read_to_string(dir.join("fresh/optimize_history.csv")).unwrap();
    assert_eq!(csv, fresh);
    assert_eq!(
        csv.lines().count() - 1,
        resumed["iterations"].as_u64().unwrap() as usize
    );
    let _ = std::fs::remove_dir_all(&dir);
}

fn study_with(optimize: &str) -> (PathBuf, PathBuf) {
    let dir = tempdir(&format!("bad{}", optimize.len()));
    let aircraft = std::fs::canonicalize("studies/maewing2.toml").unwrap();
    let p = dir.join("s.toml");
    std::fs::write(
        &p,
        format!(
            "name = \"t\"\naircraft = {:?}\n{optimize}",
            aircraft.display().to_string()
        ),
    )
    .unwrap();
    (dir, p)
}

const VARS: &str = "[[optimize.variables]]\nparam = \"mass.iyy\"\nlower = 0.5\nupper = 1.5\n";

fn error_of(optimize: &str) -> String {
    let (dir, p) = study_with(optimize);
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
fn bad_sections_name_file_field_expectation_and_nearest_name() {
    let obj = "[optimize.objective]\nminimize = \"design_change\"\n";
    let zeta = "[[optimize.constraints]]\noutput = \"short_period.zeta\"\nlower = 0.35\n";
    let cases: Vec<(String, Vec<&str>)> = vec![
        (
            format!("[optimize]\nmax_iteration = 3\n{VARS}{obj}"),
            vec!["s.toml", "optimize.max_iteration", "did you mean `max_iterations`"],
        ),
        (
            format!("[optimize]\nmethod = \"sqpp\"\n{VARS}{obj}"),
            vec!["optimize.method", "did you mean `sqp`"],
        ),
        (
            format!("[optimize]\nhessian = \"exakt\"\n{VARS}{obj}"),
            vec!["optimize.hessian", "did you mean `exact`"],
        ),
        (
            format!("[optimize]\n[[optimize.variables]]\nparam = \"mass.iyz\"\n{obj}"),
            vec!["optimize.variables[0].param", "did you mean `mass.iyy`"],
        ),
        (
            format!("[optimize]\n{VARS}{obj}[[optimize.constraints]]\noutput = \"short_perod.zeta\"\nlower = 0.35\n"),
            vec!["short_perod", "short_period"],
        ),
        (
            format!("[optimize]\n{VARS}{obj}[[optimize.constraints]]\noutput = \"flutter.speed\"\nlower = \"80kt\"\n"),
            vec!["optimize.constraints[0].range", "sweep output"],
        ),
        (
            format!("[optimize]\n{VARS}{obj}[[optimize.constraints]]\noutput = \"flutter.speed\"\nrange = \"30kt..150kt\"\nlower = \"80 furlongs\"\n"),
            vec!["optimize.constraints[0].lower", "unknown unit"],
        ),
        (
            format!("[optimize]\n{VARS}{obj}{zeta}at = \"-5kt\"\n"),
            vec!["optimize.constraints[0].at"],
        ),
        (
            format!("[optimize]\nmethod = \"gauss-newton\"\n{VARS}"),
            vec!["optimize.variables[0]", "unconstrained"],
        ),
        (
            format!("[optimize]\n{VARS}{obj}[[optimize.linear]]\nterms = {{ \"mass.iyz\" = 1.0 }}\nupper = 1.0\n"),
            vec!["optimize.linear[0].terms", "did you mean `mass.iyy`"],
        ),
        (
            format!("[optimize]\nhessian = \"exact\"\n{VARS}{obj}[[optimize.constraints]]\noutput = \"flutter.speed\"\nrange = \"30kt..150kt\"\nlower = \"80kt\"\n"),
            vec!["optimize.hessian", "bfgs"],
        ),
        (
            format!("[optimize]\n{VARS}"),
            vec!["optimize.objective", "minimize"],
        ),
        (
            format!("[optimize]\n[[optimize.variables]]\nparam = \"mass.iyy\"\nlower = 1.0\nupper = 1.5\n{obj}"),
            vec!["optimize.variables[0]", "outside"],
        ),
    ];
    for (text, want) in cases {
        let msg = error_of(&text);
        for w in &want {
            assert!(
                msg.contains(w),
                "expected `{w}` in: {msg}\n--- section:\n{text}"
            );
        }
    }
}

#[test]
fn linear_and_multi_point_constraints_and_the_exact_hessian() {
    // minimize design change of (f1, Iyy) with the short-period damping at
    // 60 kt at least 0.70 (multi-point; 0.716 at the start) and f1 - 5 Iyy >= 1.5 (linear):
    // smooth outputs only, so `hessian = "exact"` applies.
    let base = |hessian: &str| {
        format!(
            "[optimize]\nhessian = \"{hessian}\"\nmax_iterations = 60\n\
             [[optimize.variables]]\nparam = \"modes[0].frequency_hz\"\nlower = 4.0\nupper = 10.0\nscale = 5.0\n\
             {VARS}[optimize.objective]\nminimize = \"design_change\"\n\
             [[optimize.constraints]]\noutput = \"short_period.zeta\"\nlower = 0.70\nat = \"60kt\"\n\
             [[optimize.linear]]\nterms = {{ \"modes[0].frequency_hz\" = 1.0, \"mass.iyy\" = -5.0 }}\nlower = 1.5\n"
        )
    };
    let mut docs = Vec::new();
    for h in ["bfgs", "exact"] {
        let (dir, p) = study_with(&base(h));
        let s = flexdyn::study::load(&p).unwrap();
        let (r, _) = optimize_study(&s, RunOptions::default()).unwrap();
        let _ = std::fs::remove_dir_all(dir);
        let doc = r.optimize.unwrap();
        assert_eq!(doc.status, "converged", "{h}: {}", doc.message);
        docs.push(doc);
    }
    let v = flexdyn::load("studies/maewing2.toml").unwrap();
    for doc in &docs {
        let f1 = value(doc, "modes[0].frequency_hz");
        let iyy = value(doc, "mass.iyy");
        // the linear constraint, recomputed (feasibility tolerance 1e-6 scaled)
        assert!(f1 - 5.0 * iyy >= 1.5 - 1e-6 * 1.5, "{f1} {iyy}");
        // the 60 kt damping, evaluated independently on the vehicle at 60 kt
        let at = v.at_speed(parse_speed("60kt", v.units).unwrap());
        let mut d = Design::with_variables(at, &["modes[0].frequency_hz", "mass.iyy"]).unwrap();
        d.set_values(&[f1, iyy]).unwrap();
        let req = Request::new(
            ModelKind::Elastic,
            Output::parse_list("short_period.zeta").unwrap(),
        );
        let z = evaluate(&d, &req).unwrap().value(0).unwrap();
        assert!(z >= 0.70 - 1e-6 * 0.70, "zeta at 60 kt {z}");
        // at least one of the two constraints limits the change
        assert!(doc.constraints.iter().any(|c| c.active));
    }
    // Both Hessian models reach the same optimum (both KKT <= 1e-8).
    for j in 0..2 {
        let (a, b) = (docs[0].variables[j].value, docs[1].variables[j].value);
        assert!((a - b).abs() < 1e-6 * a.abs(), "{a} vs {b}");
    }
    assert!(docs[1].evaluations.hessians > 0 && docs[0].evaluations.hessians == 0);
    eprintln!(
        "iterations: bfgs {}, exact {}",
        docs[0].iterations, docs[1].iterations
    );
}

/// Failures after the field checks are typed: a caller matches the step
/// and the optimizer's own error under the study's context, and the
/// message is the one the section has always printed.
#[test]
fn optimizer_failures_are_typed_errors() {
    use flexdyn::optimize::OptimizeError;
    use flexdyn::study::optimize::{OptimizeStudyError, Step};
    let typed_study = |tag: &str, optimize: &str| {
        let dir = tempdir(tag);
        let aircraft = std::fs::canonicalize("studies/maewing2.toml").unwrap();
        let p = dir.join("s.toml");
        let text = format!(
            "name = \"t\"\naircraft = {:?}\n{optimize}",
            aircraft.display().to_string()
        );
        std::fs::write(&p, text).unwrap();
        (dir, p)
    };
    let (dir, p) = typed_study(
        "typed_lbfgs",
        &format!(
            "[optimize]\nmethod = \"lbfgs\"\n{VARS}\
             [optimize.objective]\nminimize = \"design_change\"\n"
        ),
    );
    let s = flexdyn::study::load(&p).unwrap();
    let e = optimize_study(&s, RunOptions::default()).unwrap_err();
    let text = e.to_string();
    let flexdyn::Error::Context { source, .. } = e else {
        panic!("expected the study's context: {text}")
    };
    assert!(
        matches!(
            *source,
            flexdyn::Error::OptimizeStudy(OptimizeStudyError::Optimizer {
                step: Step::Solve,
                source: OptimizeError::Unsupported { .. },
            })
        ),
        "{source:?}"
    );
    assert!(
        text.ends_with(
            "[optimize]: optimize: lbfgs does not handle bounds (variable mass.iyy); \
             use the SQP method"
        ),
        "{text}"
    );
    let _ = std::fs::remove_dir_all(dir);

    let (dir, p) = typed_study("typed_none", "");
    let s = flexdyn::study::load(&p).unwrap();
    let e = optimize_study(&s, RunOptions::default()).unwrap_err();
    assert!(
        matches!(
            e,
            flexdyn::Error::OptimizeStudy(OptimizeStudyError::NoSection { .. })
        ),
        "{e:?}"
    );
    assert!(e.to_string().ends_with(
        "s.toml: the study has no [optimize] section (README, \"Optimization studies\")"
    ));
    let _ = std::fs::remove_dir_all(dir);
}
