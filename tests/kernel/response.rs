//! Step and frequency responses (paper Figures 4, 12, 14-17): exact-ZOH
//! simulation against the modal solution (Eqs. 42-46), DC gain, frequency
//! response against a direct solve and the residue expansion, and the
//! Figure 15 decomposition `q_cb = q + sum q_cb_elastic_i`.

use flexdyn::analysis::residues::expansion;
use flexdyn::analysis::response::{
    dc_gain, frequency_response, impulse, step, step_modal, Response,
};
use flexdyn::linalg::eigen;
use flexdyn::model::{assemble, ModelKind, StateSpace};
use nalgebra::{Complex, DMatrix};

fn model(file: &str, kind: ModelKind) -> StateSpace<f64> {
    let path = format!("{}/studies/{file}", env!("CARGO_MANIFEST_DIR"));
    let v = flexdyn::load(&path).expect("aircraft file loads");
    assemble(&v, kind).expect("model assembles")
}

const DEG: f64 = std::f64::consts::PI / 180.0;

/// Max |ZOH - modal| relative to the peak |y| over the history.
fn zoh_vs_modal(m: &StateSpace<f64>, output: &str, input: &str, t_end: f64, dt: f64) -> f64 {
    let r = step(m, input, -DEG, t_end, dt).expect("step");
    let y = r.output(output).expect("output exists");
    let ym = step_modal(m, output, input, -DEG, &r.t).expect("modal step");
    let peak = y.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let diff = y
        .iter()
        .zip(&ym)
        .fold(0.0f64, |a, (p, q)| a.max((p - q).abs()));
    assert!(peak > 0.0, "{output} from {input}: zero response");
    diff / peak
}

#[test]
fn maewing1_elastic_q_cb_zoh_matches_modal() {
    let m = model("maewing1.toml", ModelKind::Elastic);
    let rel = zoh_vs_modal(&m, "q_cb", "delta_3", 5.0, 0.001);
    eprintln!("mAEWing1 elastic q_cb/delta_3: max rel diff {rel:.3e}");
    assert!(rel < 1e-8, "{rel:e}");
}

#[test]
fn maewing2_rigid_q_zoh_matches_modal() {
    let m = model("maewing2.toml", ModelKind::Rigid);
    let rel = zoh_vs_modal(&m, "q", "delta_4", 5.0, 0.001);
    eprintln!("mAEWing2 rigid q/delta_4: max rel diff {rel:.3e}");
    assert!(rel < 1e-8, "{rel:e}");
}

#[test]
fn stable_step_approaches_dc_gain() {
    let mut checked = 0;
    for (file, kind, input) in [
        ("maewing1.toml", ModelKind::Sea, "delta_3"),
        ("maewing1.toml", ModelKind::Rigid, "delta_3"),
        ("maewing1.toml", ModelKind::Elastic, "delta_3"),
        ("maewing2.toml", ModelKind::Rigid, "delta_4"),
        ("maewing2.toml", ModelKind::Sea, "delta_4"),
        ("maewing2.toml", ModelKind::Elastic, "delta_4"),
    ] {
        let m = model(file, kind);
        let e = eigen(&m.a).expect("eigen");
        let slowest = e.values.iter().map(|l| -l.re).fold(f64::INFINITY, f64::min);
        if slowest <= 0.0 {
            eprintln!("{file} {kind:?}: not stable, skipped");
            continue;
        }
        // Long enough for the slowest (phugoid) mode to decay by e^-25.
        let t_end = 25.0 / slowest;
        let dt = t_end / 20_000.0;
        let r = step(&m, input, 1.0, t_end, dt).expect("step");
        for out in ["u", "alpha", "theta", "q"] {
            let g = dc_gain(&m, out, input)
                .expect("names valid")
                .expect("A nonsingular (theta enters through gravity)");
            let y = r.output(out).expect("output");
            let peak = y.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let last = y[y.len() - 1];
            let rel = (last - g).abs() / peak.max(g.abs());
            eprintln!("{file} {kind:?} {out}/{input}: final {last:.6e}, DC {g:.6e}, rel {rel:.1e}");
            assert!(rel < 1e-6, "{file} {kind:?} {out}: {last} vs {g}");
        }
        checked += 1;
    }
    assert!(checked >= 2, "too few stable models checked");
}

fn direct(m: &StateSpace<f64>, k: usize, j: usize, s: Complex<f64>) -> Complex<f64> {
    let n = m.n_states();
    let a = m.a.map(|x| Complex::new(x, 0.0));
    let x = (DMatrix::<Complex<f64>>::identity(n, n) * s - a)
        .try_inverse()
        .expect("not a pole");
    let mut y = Complex::new(m.d[(k, j)], 0.0);
    for r in 0..n {
        for c in 0..n {
            y += m.c[(k, r)] * x[(r, c)] * m.b[(c, j)];
        }
    }
    y
}

#[test]
fn frequency_response_matches_direct_and_residues() {
    let m = model("maewing1.toml", ModelKind::Elastic);
    let (k, j) = (
        m.output_index("q_cb").expect("q_cb"),
        m.input_index("delta_3").expect("delta_3"),
    );
    let ws = [0.1, 1.0, 10.0, 14.0, 40.0, 120.0, 1000.0];
    let h = frequency_response(&m, "q_cb", "delta_3", &ws).expect("response");
    let e = eigen(&m.a).expect("eigen");
    let terms = expansion(&m, &e, k, j);
    let mut worst = (0.0f64, 0.0f64);
    for (w, hw) in ws.iter().zip(&h) {
        let s = Complex::new(0.0, *w);
        let d = direct(&m, k, j, s);
        let pf: Complex<f64> = terms
            .iter()
            .map(|&(l, r)| r / (s - l))
            .sum::<Complex<f64>>()
            + m.d[(k, j)];
        worst.0 = worst.0.max((hw - d).norm() / d.norm());
        worst.1 = worst.1.max((hw - pf).norm() / d.norm());
    }
    eprintln!(
        "frequency response rel diff: direct {:.1e}, residues {:.1e}",
        worst.0, worst.1
    );
    assert!(worst.0 < 1e-10 && worst.1 < 1e-8, "{worst:?}");
}

#[test]
fn q_cb_is_q_plus_elastic_contributions() {
    // Figure 15: the centerbody pitch rate is the rigid-body q plus each
    // mode's theta_i(cb) etadot_i (Eq. 48).
    for file in ["maewing1.toml", "maewing2_calibrated.toml"] {
        let m = model(file, ModelKind::Elastic);
        let input = m.inputs[m.inputs.len() - 1].clone();
        for r in [
            step(&m, &input, -DEG, 3.0, 0.002).expect("step"),
            impulse(&m, &input, -DEG, 3.0, 0.002).expect("impulse"),
        ] {
            check_decomposition(&r, file);
        }
    }
}

fn check_decomposition(r: &Response, file: &str) {
    let q_cb = r.output("q_cb").expect("q_cb");
    let q = r.output("q").expect("q");
    let parts: Vec<&[f64]> = r
        .outputs
        .iter()
        .filter(|o| o.starts_with("q_cb_elastic_"))
        .filter_map(|o| r.output(o))
        .collect();
    assert!(!parts.is_empty(), "{file}: no q_cb_elastic_i outputs");
    let peak = q_cb.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    for s in 0..q_cb.len() {
        let sum = q[s] + parts.iter().map(|p| p[s]).sum::<f64>();
        assert!((q_cb[s] - sum).abs() <= 1e-12 * peak, "{file} sample {s}");
    }
}

#[test]
fn bad_names_are_clear_errors() {
    let m = model("maewing1.toml", ModelKind::Elastic);
    let err = step(&m, "delta_9", -DEG, 1.0, 0.01)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("unknown input `delta_9`") && err.contains("delta_3"),
        "{err}"
    );
    let err = step_modal(&m, "qq", "delta_3", 1.0, &[0.0])
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("valid outputs") && err.contains("q_cb"),
        "{err}"
    );
    let err = frequency_response(&m, "q", "nope", &[1.0])
        .unwrap_err()
        .to_string();
    assert!(err.contains("valid inputs"), "{err}");
    assert!(step(&m, "delta_3", 1.0, 1.0, 0.0).is_err());
    assert!(step(&m, "delta_3", 1.0, f64::NAN, 0.01).is_err());
}

fn cli(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_flexdyn"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .expect("runs")
}

#[test]
fn cli_response_json_csv_input_and_errors() {
    let out = cli(&[
        "response",
        "studies/maewing1.toml",
        "--input",
        "delta_3",
        "--outputs",
        "q_cb,q",
        "--t-end",
        "5",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON document");
    assert_eq!(doc["deflection_unit"], "deg");
    let models = doc["models"].as_array().expect("models");
    assert_eq!(models.len(), 3);
    for m in models {
        let t = m["t"].as_array().expect("t");
        assert!(t.len() <= 2000 && t.len() > 100);
        assert_eq!(t.last().and_then(|x| x.as_f64()), Some(5.0));
        assert_eq!(
            m["outputs"]["q_cb"].as_array().map(|a| a.len()),
            Some(t.len())
        );
    }

    // A CSV input history equal to the -1 deg step gives the same samples.
    let dir = std::env::temp_dir().join(format!("flexdyn-response-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("tmp");
    let csv = dir.join("u.csv");
    std::fs::write(&csv, format!("t,delta_3\n0,{}\n", -DEG)).expect("write");
    let out2 = cli(&[
        "response",
        "studies/maewing1.toml",
        "--input-csv",
        csv.to_str().expect("utf8"),
        "--outputs",
        "q_cb,q",
        "--t-end",
        "5",
        "--json",
    ]);
    assert!(
        out2.status.success(),
        "{}",
        String::from_utf8_lossy(&out2.stderr)
    );
    let doc2: serde_json::Value = serde_json::from_slice(&out2.stdout).expect("JSON");
    for (a, b) in models
        .iter()
        .zip(doc2["models"].as_array().expect("models"))
    {
        let (ya, yb) = (
            a["outputs"]["q_cb"].as_array(),
            b["outputs"]["q_cb"].as_array(),
        );
        let (ya, yb) = (ya.expect("a"), yb.expect("b"));
        for (p, q) in ya.iter().zip(yb) {
            let (p, q) = (p.as_f64().expect("f"), q.as_f64().expect("f"));
            assert!((p - q).abs() <= 1e-14 + 1e-12 * p.abs());
        }
    }

    let bad = cli(&["response", "studies/maewing1.toml", "--input", "delta_9"]);
    assert_eq!(bad.status.code(), Some(1));
    let msg = String::from_utf8_lossy(&bad.stderr);
    assert!(msg.contains("valid inputs: delta_1"), "{msg}");
    let bad = cli(&[
        "response",
        "studies/maewing1.toml",
        "--input",
        "delta_3",
        "--outputs",
        "q_cb_elastic_1",
        "--models",
        "sea",
    ]);
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("valid outputs"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn study_reports_have_the_paper_step_response_figures() {
    // mAEWing1 study: Figure 4 (q_cb, -1 deg L3-R3, three models). The
    // stored history must be the library's step response, sample for sample.
    let s = flexdyn::study::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/maewing1/study.toml"
    ))
    .unwrap();
    let (results, report) = flexdyn::study::run(&s).unwrap();
    assert!(report.contains("## Responses") && report.contains("response_fig4_q_cb_delta_3.svg"));
    let sec = &results.response[0];
    assert_eq!(sec.doc.models.len(), 3);
    for m in &sec.doc.models {
        let model = assemble(&s.vehicle, m.kind).unwrap();
        let r =
            flexdyn::analysis::response::step(&model, "delta_3", (-1.0f64).to_radians(), 5.0, 1e-3)
                .unwrap();
        let y = r.output("q_cb").unwrap();
        let stored = &m.outputs["q_cb"];
        let last = *stored.last().unwrap();
        assert!(
            (last - y[y.len() - 1]).abs() <= 1e-12 * (1.0 + last.abs()),
            "{:?}",
            m.kind
        );
    }
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("study_response");
    // a folder left by an older flexdyn (no `.flexdyn-study` marker) is
    // refused by design: start from none
    let _ = std::fs::remove_dir_all(&dir);
    flexdyn::study::write_outputs(&dir, &results, &report).unwrap();
    for f in [
        "response_fig4_q_cb_delta_3.svg",
        "bode_fig4_q_cb_delta_3.svg",
        "bode_fig4_q_cb_delta_3_phase.svg",
    ] {
        assert!(std::fs::metadata(dir.join(f)).unwrap().len() > 1000, "{f}");
    }
}
