//! Issue 10 (robustness): responses bounded on every path, results finite
//! or a typed error, plausibility limits, messages in the user's terms.
//! Each test ran into the reported failure before the fix (abort, `null`
//! in the JSON, a Rust type name, a wrong hint, a message in ft/s for a
//! knot sweep, ...). Commands run in-process through `cli::run_captured`.

use flexdyn::cli::{run_captured, Cli};
use std::path::PathBuf;

const MAEWING1: &str = include_str!("../../studies/maewing1.toml");

fn dir(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("robust_cli")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn file(d: &std::path::Path, name: &str, text: &str) -> String {
    let p = d.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

fn edited(from: &str, to: &str) -> String {
    assert!(MAEWING1.contains(from), "fixture `{from}`");
    MAEWING1.replacen(from, to, 1)
}

/// Run a command line in-process: `Ok(stdout)` or `Err(message)`.
fn cli(args: &[&str]) -> Result<String, String> {
    let argv = std::iter::once("flexdyn").chain(args.iter().copied());
    let cli = <Cli as clap::Parser>::try_parse_from(argv).map_err(|e| e.to_string())?;
    let (r, out) = run_captured(cli);
    r.map(|_| out).map_err(|e| e.to_string())
}

fn err(args: &[&str]) -> String {
    match cli(args) {
        Ok(out) => panic!("{args:?} succeeded: {}", &out[..out.len().min(300)]),
        Err(e) => e,
    }
}

const M1: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/maewing1.toml");
const M2: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/maewing2.toml");

#[test]
fn response_sample_limit_holds_on_the_input_history_path() {
    // Before: `memory allocation of 24000000000024 bytes failed` (abort).
    let d = dir("limit");
    let long = file(&d, "long.csv", "t,delta_3\n0,0\n1e9,0.01\n");
    let short = file(&d, "short.csv", "t,delta_3\n0,0\n1,0.01\n");
    let e = err(&["response", M1, "--input-csv", &long]);
    assert!(
        e.contains("last time of") && e.contains("50,000,000") && e.contains("--dt"),
        "{e}"
    );
    let e = err(&["response", M1, "--input-csv", &short, "--t-end", "1e9"]);
    assert!(e.contains("--t-end") && e.contains("50,000,000"), "{e}");
    // --dt 1 on the 1e9 s history: 1e9 samples, refused before allocating
    let e = err(&["response", M1, "--input-csv", &long, "--dt", "1"]);
    assert!(e.contains("1e9 samples") && e.contains("--dt"), "{e}");
    // the step path too
    let e = err(&["response", M1, "--input", "delta_3", "--t-end", "1e9"]);
    assert!(e.contains("--t-end") && e.contains("50,000,000"), "{e}");
    // the limit is a typed error of the library
    assert!(matches!(
        flexdyn::analysis::response::sample_count(1e9, 1e-3),
        Err(flexdyn::analysis::response::ResponseError::TooManySamples { .. })
    ));
    assert_eq!(
        flexdyn::analysis::response::sample_count(5.0, 1e-3).unwrap(),
        5001
    );
}

#[test]
fn streamed_response_equals_the_stored_simulation() {
    // The study/CLI path streams (no per-sample storage); its stored samples
    // must be exactly the library's full simulation at the same indices.
    let v = flexdyn::load(M1).unwrap();
    let out = cli(&[
        "response",
        M1,
        "--input",
        "delta_3",
        "--outputs",
        "q_cb,q",
        "--models",
        "elastic",
        "--t-end",
        "4",
        "--json",
    ])
    .unwrap();
    let doc: serde_json::Value = serde_json::from_str(&out).unwrap();
    let m = flexdyn::model::assemble(&v, flexdyn::model::ModelKind::Elastic).unwrap();
    let full = flexdyn::analysis::response::step(&m, "delta_3", (-1.0f64).to_radians(), 4.0, 1e-3)
        .unwrap();
    let t: Vec<f64> = serde_json::from_value(doc["models"][0]["t"].clone()).unwrap();
    let y: Vec<f64> = serde_json::from_value(doc["models"][0]["outputs"]["q_cb"].clone()).unwrap();
    assert!(t.len() <= 2000 && t.len() > 1000);
    let q = full.output("q_cb").unwrap();
    for (ti, yi) in t.iter().zip(&y) {
        let s = (ti / 1e-3).round() as usize;
        // identical arithmetic in both paths: equal to round-off
        assert!((yi - q[s]).abs() <= 1e-12 * q[s].abs().max(1e-9), "{ti}");
    }
    assert_eq!(*t.last().unwrap(), 4.0);
}

#[test]
fn overflowing_response_is_a_typed_error_not_nulls() {
    // mAEWing1 at 100 kt is past body-freedom flutter (64 kt): 1000 s of
    // that divergence leaves the f64 range. Before: nulls in --json.
    let e = err(&[
        "response", M1, "--input", "delta_3", "--speed", "100kt", "--t-end", "1000", "--json",
    ]);
    assert!(
        e.contains("floating-point range") && e.contains("unstable"),
        "{e}"
    );
    // deflection_deg = 1e308 (before: inf in every sample)
    let e = err(&[
        "response",
        M1,
        "--input",
        "delta_3",
        "--deflection-deg",
        "1e308",
    ]);
    assert!(e.contains("90 deg"), "{e}");
}

#[test]
fn implausible_inputs_are_refused_with_the_reason() {
    let d = dir("plausible");
    // CL = 1e308 on a control: before, `null` for the SEA CL and `inf` in
    // the table
    let p = file(&d, "cl.toml", &edited("CL = 0.77", "CL = 1e308"));
    let e = err(&["analyze", &p, "--json"]);
    assert!(e.contains("controls[0].CL") && e.contains("1000"), "{e}");
    // the shipped mAEWing1 file with only `units = "si"` changed: before,
    // 1,576 null q_cb samples; now a clear error
    let p = file(&d, "si.toml", &edited("units = \"us\"", "units = \"si\""));
    let e = err(&["analyze", &p]);
    assert!(e.contains("mass ratio") && e.contains("units"), "{e}");
    // a mode coefficient of 1e12 (before: a 12-18 s sweep)
    let p = file(
        &d,
        "cleta.toml",
        &edited("CL_eta = -1.543", "CL_eta = 1e12"),
    );
    let e = err(&["analyze", &p]);
    assert!(
        e.contains("modes[0].CL_eta") && e.contains("generalized mass"),
        "{e}"
    );
    // tiny weight, huge area
    let p = file(&d, "w.toml", &edited("weight = 14.7", "weight = 1e-12"));
    assert!(err(&["analyze", &p]).contains("mass ratio"));
    let p = file(&d, "s.toml", &edited("area = 11.55", "area = 1e12"));
    assert!(err(&["analyze", &p]).contains("reference."));
    // speeds: supersonic, and too slow for level flight (C_L0 > 5)
    let e = err(&["analyze", M1, "--speed", "2000"]);
    assert!(e.contains("Mach 1"), "{e}");
    let e = err(&["analyze", M1, "--speed", "1"]);
    assert!(
        e.contains("C_L0") && e.contains("slowest plausible speed"),
        "{e}"
    );
    // the shipped aircraft still load and analyze to finite numbers
    for f in [M1, M2] {
        let out = cli(&["analyze", f, "--json"]).unwrap();
        assert!(!out.contains("null"), "{f}");
    }
}

#[test]
fn finite_check_names_the_quantity() {
    #[derive(serde::Serialize)]
    struct Doc {
        models: Vec<Model>,
    }
    #[derive(serde::Serialize)]
    #[allow(non_snake_case)]
    struct Model {
        CL: f64,
    }
    let d = Doc {
        models: vec![Model { CL: 1.0 }, Model { CL: f64::INFINITY }],
    };
    let v = flexdyn::load(M1).unwrap();
    let e = flexdyn::finite::check("analyze", &d, Some(&v)).unwrap_err();
    assert_eq!(
        (e.quantity.as_str(), e.value),
        ("models[1].CL", f64::INFINITY)
    );
    let e = flexdyn::Error::from(e);
    assert!(matches!(e, flexdyn::Error::NonFinite(_)));
    let s = e.to_string();
    assert!(s.contains("models[1].CL") && s.contains("inf"), "{s}");
    // an extreme input is named as the cause
    let odd = v.with_param("controls[0].CL", 1e300).unwrap();
    let s = flexdyn::finite::check("analyze", &d, Some(&odd))
        .unwrap_err()
        .to_string();
    assert!(s.contains("controls[0].CL = 1e300"), "{s}");
}

#[test]
fn messages_say_what_a_field_should_be() {
    let d = dir("messages");
    // before: `found floating point 1.0, expected struct FileReference`
    let p = file(
        &d,
        "ref.toml",
        &edited(
            "[reference]\narea = 11.55",
            "reference = 1.0\n[referencex]\narea = 11.55",
        ),
    );
    let e = err(&["analyze", &p]);
    assert!(!e.contains("FileReference") && !e.contains("struct"), "{e}");
    assert!(e.contains("reference") && e.contains("table"), "{e}");
    // before: `field rigid[0]: wrong type: found map, expected f64`
    let p = file(&d, "rigid.toml", &edited("[rigid]", "[[rigid]]"));
    let e = err(&["analyze", &p]);
    assert!(!e.contains("f64") && !e.contains("map"), "{e}");
    assert!(e.contains("`rigid`") && e.contains("a table"), "{e}");
    let p = file(
        &d,
        "str.toml",
        &edited("CL_alpha = 4.59", "CL_alpha = \"4.59\""),
    );
    let e = err(&["analyze", &p]);
    assert!(e.contains("expected a number") && !e.contains("f64"), "{e}");
    // no hint from a distant key: before `controls.a (did you mean CL?)`
    let p = file(&d, "a.toml", &edited("CL = 0.77", "a = 0.77"));
    let e = err(&["analyze", &p]);
    assert!(
        !e.contains("did you mean") && e.contains("valid keys here"),
        "{e}"
    );
    // a close key still gets one
    let p = file(
        &d,
        "alfa.toml",
        &edited("CL_alpha = 4.59", "CL_alfa = 4.59"),
    );
    assert!(err(&["analyze", &p]).contains("did you mean `CL_alpha`"));
    // `--model all` where one model is expected: no `or all` in the hint
    let e = err(&[
        "residues", M1, "--model", "all", "--output", "q", "--inputs", "delta_1",
    ]);
    assert!(
        e.contains("expected rigid, elastic or sea") && !e.contains("or all"),
        "{e}"
    );
    // a 300-character number: damping = -1e-300
    let p = file(
        &d,
        "damp.toml",
        &edited("damping = 0.02", "damping = -1e-300"),
    );
    let e = err(&["analyze", &p]);
    assert!(e.contains("-1e-300") && e.len() < 200, "{e}");
}

#[test]
fn speed_ranges_in_the_unit_typed() {
    // before: `found from 168.78098571011958, to 84.39...` (ft/s, no unit)
    let e = err(&["flutter", M1, "--from", "100", "--to", "50"]);
    assert!(e.contains("from 100 kt, to 50 kt"), "{e}");
    // m/s and mps for a US aircraft, kt and fps too
    for unit in ["m/s", "mps", "kt", "fps", "ft/s"] {
        let out = cli(&[
            "flutter", M1, "--from", "20", "--to", "25", "--step", "1", "--unit", unit, "--json",
        ])
        .unwrap_or_else(|e| panic!("{unit}: {e}"));
        let doc: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert_eq!(doc["from"], 20.0);
    }
    // 20 m/s = 65.6 ft/s: the swept speeds (in the document's unit) match
    let out = cli(&[
        "flutter", M1, "--from", "20", "--to", "21", "--step", "1", "--unit", "m/s", "--json",
    ])
    .unwrap();
    let doc: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(doc["speed_unit"], "m/s");
    assert!((doc["tracked"]["speeds"][0].as_f64().unwrap() - 20.0).abs() < 1e-9);
    // --speed with a unit suffix: 26 m/s = 85.3 ft/s
    let a = cli(&["analyze", M1, "--speed", "26m/s", "--json"]).unwrap();
    let doc: serde_json::Value = serde_json::from_str(&a).unwrap();
    assert!((doc["models"][0]["speed"].as_f64().unwrap() - 26.0 / 0.3048).abs() < 1e-9);
}

#[test]
fn centerbody_outputs_need_pitch_slopes() {
    // mAEWing2's file gives no pitch slopes: the error says why and what to add
    let e = err(&["residues", M2, "--output", "q_cb", "--inputs", "delta_2"]);
    assert!(e.contains("pitch_slope") && e.contains("[[modes]]"), "{e}");
    // a slope on only some modes is an error naming the modes without it
    let d = dir("slopes");
    let text =
        MAEWING1
            .replacen("pitch_slope = -0.41171", "", 1)
            .replacen("pitch_slope = 0.26455", "", 1);
    let p = file(&d, "some.toml", &text);
    let e = err(&["analyze", &p]);
    assert!(
        e.contains("modes[1], modes[2]") && e.contains("every mode"),
        "{e}"
    );
}

#[test]
fn default_commands_skip_models_that_do_not_apply() {
    let d = dir("skip");
    // rigid-only aircraft: before, `the SEA model needs at least one elastic mode`
    let rigid = MAEWING1.split("# Modes [paper T4]").next().unwrap();
    let p = file(&d, "rigid.toml", rigid);
    let out = cli(&["analyze", &p]).unwrap();
    assert!(out.contains("note: sea model skipped"), "{out}");
    let out = cli(&["analyze", &p, "--json"]).unwrap();
    let doc: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(doc["models"].as_array().unwrap().len(), 2);
    assert_eq!(doc["skipped"][0]["kind"], "sea");
    // an explicit list still fails
    assert!(err(&["analyze", &p, "--model", "sea"]).contains("at least one elastic mode"));
    // eta_1 exists in the elastic and SEA models only: the rigid one is skipped
    let out = cli(&[
        "response",
        M1,
        "--input",
        "delta_3",
        "--outputs",
        "eta_1",
        "--t-end",
        "1",
    ])
    .unwrap();
    assert!(out.contains("note: rigid model skipped"), "{out}");
    let out = cli(&["tf", M1, "--output", "eta_1", "--input", "delta_3"]).unwrap();
    assert!(out.contains("note: rigid model skipped"), "{out}");
}

#[test]
fn json_duplicate_keys_and_names() {
    let d = dir("names");
    let table: toml::Table = toml::from_str(MAEWING1).unwrap();
    let json = serde_json::to_string(&table).unwrap();
    let dup = json.replacen("\"iyy\"", "\"iyy\": 1.0, \"iyy\"", 1);
    let p = file(&d, "dup.json", &dup);
    let e = err(&["analyze", &p]);
    assert!(e.contains("duplicate key `iyy`"), "{e}");
    // control names usable on the command line only
    let p = file(
        &d,
        "comma.toml",
        &edited("name = \"delta_1\"", "name = \"delta,1\""),
    );
    let e = err(&["analyze", &p]);
    assert!(
        e.contains("controls[0].name") && e.contains("no spaces or commas"),
        "{e}"
    );
    // control characters are never echoed raw
    let p = file(
        &d,
        "esc.toml",
        &edited("name = \"delta_1\"", "name = \"d\\u001b[31m\""),
    );
    let e = err(&["analyze", &p]);
    assert!(!e.contains('\u{1b}') && e.contains("\\u{1b}"), "{e}");
    let p = file(
        &d,
        "esckey.toml",
        &edited("CL_alpha = 4.59", "\"CL\\u001b]0;x\" = 4.59"),
    );
    let e = err(&["analyze", &p]);
    assert!(!e.contains('\u{1b}'), "{e}");
    let p = file(
        &d,
        "mode.toml",
        &edited("name = \"1st symmetric\"", "name = \"bad\\u0007\""),
    );
    assert!(err(&["analyze", &p]).contains("modes[0].name"));
}

#[test]
fn study_errors_name_the_file_and_section() {
    let d = dir("study");
    let aircraft = file(&d, "a.toml", MAEWING1);
    let base = format!(
        "name = \"s\"\naircraft = \"{aircraft}\"\n[[response]]\nname = \"one\"\ninput = \"delta_3\"\noutputs = [\"q\"]\nt_end = 1.0\n[[response]]\nname = \"two\"\ninput = \"delta_3\"\noutputs = [\"q\"]\nt_end = 1.0\n"
    );
    let s = file(
        &d,
        "x.toml",
        &base
            .replacen("t_end = 1.0\n", "t_end = 1.0\ndt = 0\n", 2)
            .replacen("dt = 0\n", "", 1),
    );
    let out = d.join("out");
    let e = err(&["run", &s, "--out", out.to_str().unwrap()]);
    assert!(
        e.contains("x.toml [[response]] #2") && e.contains("time step must be positive"),
        "{e}"
    );
    assert!(!out.exists(), "nothing written on error");
    // aircraft = "": before `error: : cannot read the file`
    let s = file(&d, "y.toml", "name = \"y\"\naircraft = \"\"\n");
    let e = err(&["run", &s, "--out", out.to_str().unwrap()]);
    assert!(
        e.contains("y.toml") && e.contains("`aircraft`") && e.contains("empty"),
        "{e}"
    );
    // negative section speeds: before, a 3.4e15 deg/s peak
    let s = file(
        &d,
        "z.toml",
        &base.replacen("t_end = 1.0\n", "t_end = 1.0\nspeed = -85.3\n", 1),
    );
    let e = err(&["run", &s, "--out", out.to_str().unwrap()]);
    assert!(
        e.contains("response[0].speed") && e.contains("positive"),
        "{e}"
    );
    let s = file(
        &d,
        "t.toml",
        &format!("name = \"t\"\naircraft = \"{aircraft}\"\n[[transfer]]\nmodel = \"rigid\"\noutput = \"theta\"\ninput = \"delta_4\"\nspeed = -1.0\n"),
    );
    let e = err(&["run", &s, "--out", out.to_str().unwrap()]);
    assert!(
        e.contains("transfer[0].speed") && e.contains("positive"),
        "{e}"
    );
    // a study section on a non-finite result: before, report.md and a
    // results.json with 1,255 nulls were already on disk
    let s = file(
        &d,
        "f.toml",
        &base.replacen("t_end = 1.0\n", "t_end = 1.0\ndeflection_deg = 1e308\n", 1),
    );
    let e = err(&["run", &s, "--out", out.to_str().unwrap()]);
    assert!(
        e.contains("f.toml [[response]] #1") && e.contains("90 deg"),
        "{e}"
    );
    assert!(!out.exists());
}
