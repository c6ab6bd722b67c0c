//! The JSON-lines server: a scripted session with bad requests mixed in
//! (every answer checked against the library or against finite
//! differences through the server itself), its root directory and its
//! bounds (the binary under a memory limit), and a fuzzed request stream
//! (no panic, one response per line, in order, ids echoed).

use flexdyn::evaluate::{evaluate, Design, Output, Request};
use flexdyn::model::ModelKind;
use flexdyn::serve::{limits, serve, Server};
use proptest::prelude::*;
use serde_json::{json, Value};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

const FPS_PER_KT: f64 = 1.687_809_857_101_196;

fn path(file: &str) -> String {
    format!("{}/studies/{file}", env!("CARGO_MANIFEST_DIR"))
}

fn ask(s: &mut Server, req: Value) -> Value {
    let line = s.handle_line(&req.to_string());
    assert!(!line.contains('\n'), "one line per response: {line}");
    let r: Value = serde_json::from_str(&line).unwrap();
    assert_eq!(
        r["id"],
        req.get("id").cloned().unwrap_or(Value::Null),
        "{line}"
    );
    r
}

/// The error of a failed answer: (kind, field).
fn err(r: &Value) -> (String, Value) {
    assert_eq!(r["ok"], false, "expected an error: {r}");
    let e = &r["error"];
    assert!(e["message"].as_str().is_some_and(|m| !m.is_empty()), "{r}");
    (e["kind"].as_str().unwrap().to_string(), e["field"].clone())
}

fn nums(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn loaded(s: &mut Server, file: &str) -> String {
    let r = ask(s, json!({"id": 0, "op": "load", "aircraft": path(file)}));
    assert_eq!(r["ok"], true, "{r}");
    r["session"].as_str().unwrap().to_string()
}

#[test]
fn scripted_session_with_bad_requests() {
    let mut s = Server::new();
    let v = flexdyn::load(path("maewing2.toml")).unwrap();

    // not JSON: id null
    let line = s.handle_line("{\"id\": 7, \"op\": ");
    let r: Value = serde_json::from_str(&line).unwrap();
    assert_eq!(r["id"], Value::Null);
    assert_eq!(err(&r).0, "parse");

    // load by path: the registry names, in order
    let r = ask(
        &mut s,
        json!({"id": 1, "op": "load", "aircraft": path("maewing2.toml")}),
    );
    assert_eq!(r["ok"], true, "{r}");
    assert_eq!(r["session"], "s1");
    let names: Vec<String> = v.params().into_iter().map(|p| p.name).collect();
    assert_eq!(r["params"], json!(names));

    // the contract's evaluate: values equal the library's at the same
    // design, and the Jacobian columns follow `wrt`
    let req = json!({"id": 2, "op": "evaluate", "session": "s1",
        "set": {"modes[0].frequency_hz": 6.0},
        "outputs": ["short_period.zeta", "flutter.speed"], "range": "30kt..150kt",
        "wrt": ["modes[0].frequency_hz", "mass.iyy"], "model": "elastic"});
    let r = ask(&mut s, req.clone());
    assert_eq!(r["ok"], true, "{r}");
    let values = nums(&r["values"]);
    let mut d = Design::with_variables(v.clone(), &["modes[0].frequency_hz", "mass.iyy"]).unwrap();
    d.set("modes[0].frequency_hz", 6.0).unwrap();
    let lib = evaluate(
        &d,
        &Request::new(
            ModelKind::Elastic,
            Output::parse_list("short_period.zeta,flutter.speed").unwrap(),
        )
        .with_range("30kt..150kt", &v)
        .unwrap()
        .jacobian(),
    )
    .unwrap();
    assert_eq!(values, lib.values().unwrap());
    // the set was applied: the BFF speed moved from 65.7 kt
    assert!((values[1] / FPS_PER_KT - 65.7).abs() > 1.0, "{values:?}");
    let jac: Vec<Vec<f64>> = r["jacobian"].as_array().unwrap().iter().map(nums).collect();
    assert_eq!((jac.len(), jac[0].len()), (2, 2));
    // Central differences through the server: step 1e-4 relative; the
    // truncation error O(h^2) ~ 1e-8 relative, the crossing speed is
    // Newton-converged to round-off, so 1e-5 relative agreement is ample
    // and a wrong column order or a wrong scale fails by orders.
    let mut fd_server = Server::new();
    loaded(&mut fd_server, "maewing2.toml");
    for (k, (p, x0)) in [("modes[0].frequency_hz", 6.0), ("mass.iyy", 0.8725)]
        .into_iter()
        .enumerate()
    {
        let h = 1e-4 * x0;
        let mut at = |x: f64| {
            let mut set = serde_json::Map::new();
            set.insert("modes[0].frequency_hz".into(), json!(6.0));
            set.insert(p.into(), json!(x));
            let mut q = req.clone();
            q["set"] = Value::Object(set);
            q["wrt"] = json!([]);
            nums(&ask(&mut fd_server, q)["values"])
        };
        let (up, down) = (at(x0 + h), at(x0 - h));
        for i in 0..2 {
            let fd = (up[i] - down[i]) / (2.0 * h);
            assert!(
                (jac[i][k] - fd).abs() <= 1e-5 * fd.abs().max(1e-3),
                "d out{i} / d {p}: exact {} fd {fd}",
                jac[i][k]
            );
        }
    }

    // bad requests, each answered with its field, the server going on
    let cases = [
        (
            json!({"id": 3, "op": "evaluat", "session": "s1"}),
            "unknown_op",
            json!("op"),
        ),
        (json!({"id": 4}), "bad_request", json!("op")),
        (json!({"id": 5, "op": 17}), "bad_request", json!("op")),
        (json!([1, 2]), "bad_request", Value::Null),
        (
            json!({"id": 6, "op": "evaluate", "session": "s1", "outputs": ["short_period.zeta"], "wrt": ["mass.iyy", "mass.iyyy"]}),
            "unknown_name",
            json!("wrt[1]"),
        ),
        (
            json!({"id": "x", "op": "evaluate", "session": "s1", "outputs": ["short_period.zeta"], "wrt": ["mass.iyy", "mass.iyy"]}),
            "invalid_argument",
            json!("wrt[1]"),
        ),
        (
            json!({"id": 8, "op": "evaluate", "session": "s1", "outputs": ["short_period.zeta"], "set": {"mass.iyyy": 1.0}}),
            "unknown_name",
            json!("set.mass.iyyy"),
        ),
        (
            json!({"id": 9, "op": "evaluate", "session": "s1", "outputs": ["short_period.zeta"], "set": {"mass.iyy": "big"}}),
            "bad_request",
            json!("set.mass.iyy"),
        ),
        (
            json!({"id": 10, "op": "evaluate", "session": "s1", "outputs": ["short_period.zeta"], "set": {"mass.iyy": -1.0}}),
            "invalid_argument",
            json!("set.mass.iyy"),
        ),
        (
            json!({"id": 11, "op": "evaluate", "session": "s1", "outputs": "short_period.zeta"}),
            "bad_request",
            json!("outputs"),
        ),
        (
            json!({"id": 12, "op": "evaluate", "session": "s1", "outputs": ["short_period.zeta"], "wrtt": ["mass.iyy"]}),
            "bad_request",
            json!("wrtt"),
        ),
        (
            json!({"id": 13, "op": "evaluate", "outputs": ["short_period.zeta"]}),
            "bad_request",
            json!("session"),
        ),
        (
            json!({"id": 14, "op": "evaluate", "session": "s9", "outputs": ["short_period.zeta"]}),
            "unknown_session",
            json!("session"),
        ),
        (
            json!({"id": 15, "op": "evaluate", "session": "s1", "outputs": ["short_period.zeta", "short_period.damping"]}),
            "bad_output",
            json!("outputs[1]"),
        ),
        (
            json!({"id": 16, "op": "evaluate", "session": "s1", "outputs": ["dutch_roll.zeta"]}),
            "unknown_name",
            json!("outputs[0]"),
        ),
        (
            json!({"id": 17, "op": "evaluate", "session": "s1", "outputs": ["flutter.speed"]}),
            "invalid_argument",
            json!("range"),
        ),
        (
            json!({"id": 18, "op": "evaluate", "session": "s1", "outputs": ["flutter.speed"], "range": "150kt..30kt"}),
            "invalid_argument",
            json!("range"),
        ),
        (
            json!({"id": 19, "op": "evaluate", "session": "s1", "outputs": ["short_period.zeta"], "model": "stiff"}),
            "unknown_name",
            json!("model"),
        ),
        // no flutter crossing in 30-40 kt: the output does not exist there
        (
            json!({"id": 20, "op": "evaluate", "session": "s1", "outputs": ["short_period.zeta", "flutter.speed"], "range": "30kt..40kt"}),
            "unavailable",
            json!("outputs[1]"),
        ),
        (
            json!({"id": 21, "op": "evaluate", "session": "s1", "outputs": []}),
            "bad_request",
            json!("outputs"),
        ),
        // outside the root (the working directory): refused unopened
        (
            json!({"id": 22, "op": "load", "aircraft": "/nonexistent/x.toml"}),
            "outside_root",
            json!("aircraft"),
        ),
        (
            json!({"id": 22, "op": "load", "aircraft": "no/such/x.toml"}),
            "input",
            json!("aircraft"),
        ),
        (
            json!({"id": 23, "op": "load", "aircraft_doc": {"name": "x", "mass": {"weight": 1.0}}}),
            "input",
            Value::Null, // field checked below: it names the document's field
        ),
        (
            json!({"id": 24, "op": "load", "aircraft_doc": 5}),
            "bad_request",
            json!("aircraft_doc"),
        ),
        (
            json!({"id": 25, "op": "evaluate", "session": "s1", "outputs": ["short_period.zeta"], "hessian": true}),
            "invalid_argument",
            json!("hessian"),
        ),
    ];
    for (req, kind, field) in cases {
        let r = ask(&mut s, req.clone());
        let (k, f) = err(&r);
        assert_eq!(k, kind, "{req} -> {r}");
        if !field.is_null() {
            assert_eq!(f, field, "{req} -> {r}");
        } else if req["op"] == "load" {
            assert!(f.as_str().unwrap().starts_with("aircraft_doc"), "{r}");
        }
    }

    // partial mode: the failing output is null with its error, the other
    // output keeps its value (the strict evaluation's value)
    let r = ask(
        &mut s,
        json!({"id": 30, "op": "evaluate", "session": "s1", "outputs": ["short_period.zeta", "flutter.speed"],
               "range": "30kt..40kt", "partial": true, "wrt": ["mass.iyy"]}),
    );
    assert_eq!(r["ok"], true, "{r}");
    assert_eq!(r["values"][1], Value::Null);
    assert_eq!(r["jacobian"][1], Value::Null);
    assert_eq!(r["errors"][0], Value::Null);
    assert_eq!(r["errors"][1]["kind"], "unavailable");
    let strict = ask(
        &mut s,
        json!({"id": 31, "op": "evaluate", "session": "s1", "outputs": ["short_period.zeta"], "wrt": ["mass.iyy"]}),
    );
    assert_eq!(r["values"][0], strict["values"][0]);
    assert_eq!(r["jacobian"][0], strict["jacobian"][0]);

    // params: the current values
    let r = ask(&mut s, json!({"id": 40, "op": "params", "session": "s1"}));
    let p = &r["params"].as_array().unwrap()[names.iter().position(|n| n == "mass.iyy").unwrap()];
    assert_eq!(
        (p["name"].as_str(), p["value"].as_f64()),
        (Some("mass.iyy"), Some(0.8725))
    );

    // outputs: every listed name evaluates
    let r = ask(
        &mut s,
        json!({"id": 41, "op": "outputs", "session": "s1", "model": "sea"}),
    );
    let outs: Vec<String> = serde_json::from_value(r["outputs"].clone()).unwrap();
    assert!(
        outs.contains(&"short_period.zeta".to_string()) && outs.contains(&"CL_alpha".to_string())
    );
    let r2 = ask(
        &mut s,
        json!({"id": 42, "op": "evaluate", "session": "s1", "model": "sea", "outputs": outs}),
    );
    assert_eq!(r2["ok"], true, "{r2}");
    assert!(r["states"].as_array().unwrap().contains(&json!("alpha")));

    // close, then the session is gone
    assert_eq!(
        ask(&mut s, json!({"id": 50, "op": "close", "session": "s1"}))["ok"],
        true
    );
    let r = ask(&mut s, json!({"id": 51, "op": "params", "session": "s1"}));
    assert_eq!(err(&r), ("unknown_session".to_string(), json!("session")));
    assert!(s.sessions().is_empty());
}

#[test]
fn inline_documents_and_batches_in_order() {
    let mut s = Server::new();
    let s1 = loaded(&mut s, "maewing2.toml");
    // the same aircraft inline, as a JSON object and as TOML text
    let text = std::fs::read_to_string(path("maewing2.toml")).unwrap();
    let tree: toml::Value = toml::from_str(&text).unwrap();
    let r = ask(
        &mut s,
        json!({"id": 1, "op": "load", "aircraft_doc": serde_json::to_value(&tree).unwrap()}),
    );
    let s2 = r["session"].as_str().unwrap().to_string();
    let r = ask(&mut s, json!({"id": 2, "op": "load", "aircraft_doc": text}));
    let s3 = r["session"].as_str().unwrap().to_string();
    let outs = json!([
        "short_period.zeta",
        "aeroelastic_1.frequency_hz",
        "residue(q,delta_4,aeroelastic_1)"
    ]);
    let mut answers = Vec::new();
    for sid in [&s1, &s2, &s3] {
        let r = ask(
            &mut s,
            json!({"id": 3, "op": "evaluate", "session": sid, "outputs": outs, "wrt": ["mass.iyy"]}),
        );
        assert_eq!(r["ok"], true, "{r}");
        answers.push((r["values"].clone(), r["jacobian"].clone()));
    }
    assert_eq!(answers[0], answers[1]);
    assert_eq!(answers[0], answers[2]);

    // a batch: results in design order, each equal to its own evaluate;
    // design 2's unknown name is answered in its entry only
    let freqs = [5.0, 5.54, 6.0, 6.5, 7.0];
    let mut designs: Vec<Value> = freqs
        .iter()
        .map(|f| json!({"modes[0].frequency_hz": f}))
        .collect();
    designs[2] = json!({"modes[0].frequency_hzz": 6.0});
    let batch = ask(
        &mut s,
        json!({"id": 4, "op": "evaluate_batch", "session": s1, "designs": designs, "outputs": outs,
               "wrt": ["modes[0].frequency_hz"], "set": {"mass.iyy": 0.9}}),
    );
    assert_eq!(batch["ok"], true, "{batch}");
    let results = batch["results"].as_array().unwrap();
    assert_eq!(results.len(), freqs.len());
    for (k, f) in freqs.iter().enumerate() {
        if k == 2 {
            assert_eq!(
                err(&results[k]),
                (
                    "unknown_name".into(),
                    json!("designs[2].modes[0].frequency_hzz")
                )
            );
            continue;
        }
        let one = ask(
            &mut s,
            json!({"id": 5, "op": "evaluate", "session": s1, "outputs": outs, "wrt": ["modes[0].frequency_hz"],
                   "set": {"mass.iyy": 0.9, "modes[0].frequency_hz": f}}),
        );
        assert_eq!(results[k]["values"], one["values"], "design {k}");
        assert_eq!(results[k]["jacobian"], one["jacobian"], "design {k}");
    }
    // frequencies differ, so do the answers (order is observable)
    assert_ne!(results[0]["values"], results[1]["values"]);
    // a common error fails the whole batch
    let r = ask(
        &mut s,
        json!({"id": 6, "op": "evaluate_batch", "session": s1, "designs": [{}], "outputs": outs, "set": {"x": 1.0}}),
    );
    assert_eq!(err(&r), ("unknown_name".into(), json!("set.x")));
}

#[test]
fn hessians_match_differences_of_the_jacobian() {
    let mut s = Server::new();
    let sid = loaded(&mut s, "maewing2.toml");
    let wrt = ["modes[0].frequency_hz", "rigid.CM_alpha"];
    let at = |s: &mut Server, f: f64, hessian: bool| {
        ask(
            s,
            json!({"id": 1, "op": "evaluate", "session": sid, "outputs": ["short_period.wn", "flutter.speed"],
                   "range": "30kt..150kt", "wrt": wrt, "hessian": hessian, "set": {"modes[0].frequency_hz": f}}),
        )
    };
    let r = at(&mut s, 5.54, true);
    assert_eq!(r["ok"], true, "{r}");
    // crossing speeds have no second derivatives here: null
    assert_eq!(r["hessian"][1], Value::Null);
    let h = &r["hessian"][0];
    // d/df of the Jacobian row by central differences (h = 1e-4 f):
    // truncation ~1e-8 relative, so 1e-5 relative agreement.
    let step = 1e-4 * 5.54;
    let up = at(&mut s, 5.54 + step, false);
    let down = at(&mut s, 5.54 - step, false);
    for k in 0..2 {
        let fd = (up["jacobian"][0][k].as_f64().unwrap()
            - down["jacobian"][0][k].as_f64().unwrap())
            / (2.0 * step);
        let exact = h[0][k].as_f64().unwrap();
        assert!(
            (exact - fd).abs() <= 1e-5 * fd.abs().max(1e-6),
            "H[0][{k}]: {exact} vs {fd}"
        );
        assert_eq!(h[0][k], h[k][0], "symmetric");
    }
}

#[test]
fn no_derivative_at_a_repeated_eigenvalue() {
    // Two identical, uncoupled modes (no aero coupling): a repeated
    // eigenvalue pair, whose eigenvalue has no derivative.
    let text = std::fs::read_to_string(path("maewing1.toml")).unwrap();
    let mut doc: toml::Value = toml::from_str(&text).unwrap();
    let modes = doc["modes"].as_array_mut().unwrap();
    modes.truncate(1);
    let m = modes[0].as_table_mut().unwrap();
    for (k, val) in m.iter_mut() {
        if k.starts_with("CL_") || k.starts_with("CM_") || k.starts_with("CQ_") {
            *val = match val {
                toml::Value::Array(a) => {
                    toml::Value::Array(a.iter().map(|_| toml::Value::Float(0.0)).collect())
                }
                _ => toml::Value::Float(0.0),
            };
        }
    }
    m.remove("pitch_slope");
    let mut second = modes[0].clone();
    second
        .as_table_mut()
        .unwrap()
        .insert("name".into(), toml::Value::String("twin".into()));
    modes.push(second);
    for mode in modes.iter_mut() {
        for key in ["CQ_eta", "CQ_etadot"] {
            mode.as_table_mut().unwrap().insert(
                key.into(),
                toml::Value::Array(vec![toml::Value::Float(0.0); 2]),
            );
        }
    }
    let mut s = Server::new();
    let r = ask(
        &mut s,
        json!({"id": 1, "op": "load", "aircraft_doc": serde_json::to_value(&doc).unwrap()}),
    );
    assert_eq!(r["ok"], true, "{r}");
    let o = ask(&mut s, json!({"id": 2, "op": "outputs", "session": "s1"}));
    let ae: Vec<String> = serde_json::from_value::<Vec<String>>(o["outputs"].clone())
        .unwrap()
        .into_iter()
        .filter(|n| n.starts_with("aeroelastic") && n.ends_with(".wn"))
        .collect();
    assert!(!ae.is_empty(), "{o}");
    let r = ask(
        &mut s,
        json!({"id": 3, "op": "evaluate", "session": "s1", "outputs": [ae[0]], "wrt": ["mass.iyy"]}),
    );
    let (kind, field) = err(&r);
    assert_eq!(
        (kind.as_str(), field),
        ("no_derivative", json!("outputs[0]")),
        "{r}"
    );
    // the value itself exists
    let r = ask(
        &mut s,
        json!({"id": 4, "op": "evaluate", "session": "s1", "outputs": [ae[0]]}),
    );
    assert_eq!(r["ok"], true, "{r}");
}

/// Address-space limit of the binary in the tests that could read without
/// bound if the bounds regressed: 512 MiB (`ulimit -v`; the server needs
/// about 150 MB of address space with two malloc arenas and two threads),
/// so a regression fails the test instead of taking the machine's memory.
pub(crate) const MEMORY_LIMIT_KB: u64 = 512 * 1024;

/// `flexdyn ARGS` under [`MEMORY_LIMIT_KB`] (two malloc arenas).
pub(crate) fn limited(args: &[&std::ffi::OsStr]) -> Command {
    let mut c = Command::new("sh");
    c.arg("-c")
        .arg(format!(
            "ulimit -v {MEMORY_LIMIT_KB} || exit 97; exec \"$0\" \"$@\""
        ))
        .arg(env!("CARGO_BIN_EXE_flexdyn"))
        .args(args)
        .env("MALLOC_ARENA_MAX", "2");
    c
}

/// `flexdyn serve --threads 2 --root ROOT` under the memory limit, fed by
/// `feed` from a thread; its answers, parsed, checked to be one per line.
/// A server that has not answered after two minutes (a hang) fails.
fn serve_limited(root: &Path, feed: impl FnOnce(&mut dyn Write) + Send + 'static) -> Vec<Value> {
    let mut child = limited(&[
        "serve".as_ref(),
        "--threads".as_ref(),
        "2".as_ref(),
        "--root".as_ref(),
        root.as_os_str(),
    ])
    .stdin(Stdio::piped())
    .stdout(Stdio::piped())
    .stderr(Stdio::piped())
    .spawn()
    .expect("sh runs");
    let mut stdin = child.stdin.take().unwrap();
    let writer = std::thread::spawn(move || feed(&mut stdin));
    let pid = child.id();
    let watchdog = std::thread::spawn(move || {
        for _ in 0..1200 {
            std::thread::sleep(std::time::Duration::from_millis(100));
            if !Path::new(&format!("/proc/{pid}")).exists() {
                return false;
            }
        }
        // still running after 2 minutes: a hang
        let _ = Command::new("kill").arg(pid.to_string()).status();
        true
    });
    let out = child.wait_with_output().unwrap();
    let hung = watchdog.join().unwrap();
    writer.join().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!hung, "the server hung; stderr: {stderr}");
    assert!(out.status.success(), "{:?}: {stderr}", out.status);
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

fn write_lines(w: &mut dyn Write, lines: &[Value]) {
    for l in lines {
        // a closed pipe (the server ended early) shows in its answers
        let _ = writeln!(w, "{l}");
    }
}

/// A fresh folder under the target's temporary directory.
pub(crate) fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The secret of the files outside the roots: it must never be answered.
pub(crate) const SECRET: &str = "SECRET-9d41c7";

/// Paths outside the root (`..`, absolute, through a symbolic link) are
/// refused without being opened and without quoting them; absolute paths
/// inside it load; a file inside it that is not an aircraft is answered
/// with the parser's reason and position, not its text.
#[cfg(unix)]
#[test]
fn load_paths_stay_inside_the_root() {
    let base = scratch("serve_root");
    let root = base.join("root");
    std::fs::create_dir_all(root.join("sub")).unwrap();
    let shadow = format!("root:$6${SECRET}:19000:0:99999:7:::\n");
    std::fs::write(base.join("shadow"), &shadow).unwrap();
    std::fs::write(root.join("sub/shadow"), &shadow).unwrap();
    std::fs::write(
        root.join("sub/config.toml"),
        format!("password = \"{SECRET}\"\n"),
    )
    .unwrap();
    std::fs::copy(path("maewing2.toml"), root.join("a.toml")).unwrap();
    std::os::unix::fs::symlink(base.join("shadow"), root.join("link.toml")).unwrap();
    std::os::unix::fs::symlink(&base, root.join("up")).unwrap();
    std::os::unix::fs::symlink(root.join("a.toml"), root.join("sub/b.toml")).unwrap();
    let mut s = Server::with_root(&root).unwrap();
    assert_eq!(
        s.root().unwrap().dir(),
        std::fs::canonicalize(&root).unwrap()
    );
    let outside = [
        "../shadow".to_string(),
        "sub/../../shadow".to_string(),
        "../".repeat(30) + "etc/passwd",
        base.join("shadow").display().to_string(),
        format!("{}/../shadow", root.display()),
        "/etc/passwd".into(),
        "/dev/zero".into(),
        "link.toml".into(),
        "up/shadow".into(),
        "up/root/../shadow".into(),
        // absent files outside: the same answer as present ones
        "../absent.toml".into(),
        "up/absent/absent.toml".into(),
    ];
    for (i, p) in outside.iter().enumerate() {
        let r = ask(&mut s, json!({"id": i, "op": "load", "aircraft": p}));
        assert_eq!(
            err(&r),
            ("outside_root".into(), json!("aircraft")),
            "{p}: {r}"
        );
        let m = r["error"]["message"].as_str().unwrap();
        assert!(m.contains("--root") && !m.contains(SECRET), "{m}");
        // the server goes on
        assert_eq!(
            err(&ask(
                &mut s,
                json!({"id": 0, "op": "params", "session": "s0"})
            ))
            .0,
            "unknown_session"
        );
    }
    // inside: relative, absolute, through a link that stays inside
    for p in [
        "a.toml".to_string(),
        "./sub/../a.toml".into(),
        root.join("a.toml").display().to_string(),
        "sub/b.toml".into(),
        format!("{}/up/root/a.toml", root.display()),
    ] {
        let r = ask(&mut s, json!({"id": 1, "op": "load", "aircraft": p}));
        assert_eq!(r["ok"], true, "{p}: {r}");
    }
    // inside but not an aircraft: no source line, no value in the answer
    let r = ask(
        &mut s,
        json!({"id": 2, "op": "load", "aircraft": "sub/shadow"}),
    );
    let m = r["error"]["message"].as_str().unwrap().to_string();
    assert_eq!(err(&r).0, "input", "{r}");
    assert!(
        m.starts_with("sub/shadow: not valid TOML or JSON: ") && m.contains("line 1, column"),
        "{m}"
    );
    let r = ask(
        &mut s,
        json!({"id": 3, "op": "load", "aircraft": "sub/config.toml"}),
    );
    assert_eq!(err(&r).0, "input", "{r}");
    let answers = format!("{r}");
    assert!(
        !answers.contains(SECRET) && !m.contains(SECRET),
        "{answers} {m}"
    );
    // the CLI, for the user's own file, still shows the offending line
    let out = Command::new(env!("CARGO_BIN_EXE_flexdyn"))
        .arg("analyze")
        .arg(root.join("sub/shadow"))
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&out.stderr).contains(SECRET));
    // a root that is not a folder
    assert!(Server::with_root(root.join("a.toml")).is_err());
    assert!(Server::with_root(base.join("absent")).is_err());
}

/// Special and oversized files inside the root are refused by the bounded
/// reader (the binary, under a memory limit, with a watchdog for hangs):
/// a named pipe, a folder, a 100 MiB file, `/dev/zero` with the root `/dev`;
/// each answered and the next request answered too.
#[cfg(unix)]
#[test]
fn special_files_inside_the_root_are_refused_and_the_server_goes_on() {
    let root = scratch("serve_special");
    let fifo = root.join("pipe.toml");
    let made = Command::new("mkfifo").arg(&fifo).status();
    assert!(made.is_ok_and(|s| s.success()), "mkfifo");
    std::fs::create_dir_all(root.join("dir.toml")).unwrap();
    let big = std::fs::File::create(root.join("big.toml")).unwrap();
    big.set_len(100 << 20).unwrap();
    std::fs::copy(path("maewing2.toml"), root.join("a.toml")).unwrap();
    let load = |id: u32, p: &str| json!({"id": id, "op": "load", "aircraft": p});
    let lines = vec![
        load(1, "pipe.toml"),
        load(2, "dir.toml"),
        load(3, "big.toml"),
        load(4, "a.toml"),
    ];
    let a = serve_limited(&root, move |w| write_lines(w, &lines));
    assert_eq!(a.len(), 4, "{a:?}");
    for (r, what) in a
        .iter()
        .zip(["a named pipe", "a directory", "64 MiB limit"])
    {
        assert_eq!(err(r), ("input".into(), json!("aircraft")), "{r}");
        assert!(
            r["error"]["message"].as_str().unwrap().contains(what),
            "{r}"
        );
    }
    assert_eq!(a[3]["ok"], true, "{}", a[3]);
    // the devices' folder as the root: `zero` is inside it, and refused
    let lines = vec![load(1, "zero"), load(2, "../etc/passwd"), load(3, "null")];
    let a = serve_limited(Path::new("/dev"), move |w| write_lines(w, &lines));
    assert_eq!(a.len(), 3, "{a:?}");
    assert!(
        a[0]["error"]["message"]
            .as_str()
            .unwrap()
            .contains("a device"),
        "{}",
        a[0]
    );
    assert_eq!(err(&a[1]).0, "outside_root");
    assert!(
        a[2]["error"]["message"]
            .as_str()
            .unwrap()
            .contains("a device"),
        "{}",
        a[2]
    );
}

/// Requests over the bounds: an overlong line (600 MiB, larger than the
/// memory limit: it must not be buffered), an oversized inline document, a
/// batch of too many designs, a sweep of too many speeds, too many
/// outputs, too many set values; each answered with its error and the
/// server answering the next request.
#[cfg(unix)]
#[test]
fn requests_over_the_bounds_are_refused_and_the_server_goes_on() {
    let studies = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("studies");
    let ev = |id: u32| json!({"id": id, "op": "evaluate", "session": "s1", "outputs": ["short_period.zeta"]});
    let mut lines = vec![
        json!({"id": 1, "op": "load", "aircraft": "maewing2.toml"}),
        json!({"id": 2, "op": "load", "aircraft_doc": "x".repeat(limits::DOC_LIMIT + 1)}),
        json!({"id": 3, "op": "evaluate_batch", "session": "s1", "outputs": ["short_period.zeta"],
               "designs": vec![json!({}); limits::MAX_DESIGNS + 1]}),
        json!({"id": 4, "op": "evaluate", "session": "s1", "outputs": ["flutter.speed"], "range": "1kt..90000kt"}),
        json!({"id": 5, "op": "evaluate", "session": "s1", "outputs": ["flutter.speed"], "range": "30kt..150kt", "step": "0.0001kt"}),
        json!({"id": 6, "op": "evaluate", "session": "s1", "outputs": vec!["short_period.zeta"; limits::MAX_OUTPUTS + 1]}),
        json!({"id": 7, "op": "evaluate_batch", "session": "s1", "outputs": ["short_period.zeta"],
               "set": (0..20).map(|i| (format!("p{i}"), json!(0.9))).collect::<serde_json::Map<_, _>>(),
               "designs": vec![json!({}); 60_000]}),
    ];
    lines.push(ev(8));
    let expected = [
        (2, "input", json!("aircraft_doc"), "8 MiB"),
        (3, "invalid_argument", json!("designs"), "at most 100000"),
        (4, "invalid_argument", json!("range"), "at most 100000"),
        (5, "invalid_argument", json!("step"), "at most 100000"),
        (6, "invalid_argument", json!("outputs"), "at most 10000"),
        (
            7,
            "invalid_argument",
            json!("designs"),
            "1200000 parameter values",
        ),
    ];
    const HEAD: &[u8] = b"{\"id\": 0, \"op\": \"load\", \"aircraft_doc\": \"";
    let a = serve_limited(&studies, move |w| {
        // 600 MiB in one line, then the requests
        let chunk = vec![b'x'; 1 << 20];
        let _ = w.write_all(HEAD);
        for _ in 0..600 {
            if w.write_all(&chunk).is_err() {
                return;
            }
        }
        let _ = w.write_all(b"\"}\n");
        write_lines(w, &lines);
    });
    assert_eq!(a.len(), 9, "{a:?}");
    assert_eq!(a[0]["id"], Value::Null);
    assert_eq!(err(&a[0]), ("bad_request".into(), Value::Null), "{}", a[0]);
    let m = a[0]["error"]["message"].as_str().unwrap();
    let n = HEAD.len() + (600 << 20) + 2;
    assert!(
        m.contains(&format!("{n} bytes")) && m.contains("16 MiB limit"),
        "{m}"
    );
    assert_eq!(a[1]["ok"], true, "{}", a[1]);
    for (k, (id, kind, field, limit)) in expected.iter().enumerate() {
        let r = &a[k + 2];
        assert_eq!(r["id"], json!(id));
        assert_eq!(err(r), (kind.to_string(), field.clone()), "{r}");
        assert!(
            r["error"]["message"].as_str().unwrap().contains(limit),
            "{r}"
        );
    }
    assert_eq!(a[8]["ok"], true, "{}", a[8]);
}

/// At most `MAX_SESSIONS` sessions are open at once; `close` makes room.
#[test]
fn open_sessions_are_bounded() {
    let mut s = Server::new();
    for _ in 0..limits::MAX_SESSIONS {
        loaded(&mut s, "maewing1.toml");
    }
    let load = json!({"id": 1, "op": "load", "aircraft": path("maewing1.toml")});
    let r = ask(&mut s, load.clone());
    assert_eq!(err(&r), ("invalid_argument".into(), json!("op")), "{r}");
    assert!(
        r["error"]["message"].as_str().unwrap().contains("1000"),
        "{r}"
    );
    let r = ask(&mut s, json!({"id": 2, "op": "close", "session": "s7"}));
    assert_eq!(r["ok"], true, "{r}");
    let r = ask(&mut s, load);
    assert_eq!(
        r["session"],
        json!(format!("s{}", limits::MAX_SESSIONS + 1)),
        "{r}"
    );
}

/// Request-like lines: valid requests, mutated ones, random JSON, bytes.
fn line() -> impl Strategy<Value = String> {
    let name = prop_oneof![
        Just("mass.iyy".to_string()),
        Just("modes[0].frequency_hz".to_string()),
        Just("rigid.CM_alpha".to_string()),
        "[a-z_.\\[\\]0-9]{0,12}",
    ];
    let output = prop_oneof![
        Just("short_period.zeta".to_string()),
        Just("phugoid.wn".to_string()),
        Just("A[q,alpha]".to_string()),
        Just("residue(q,delta_4,aeroelastic_1)".to_string()),
        Just("CL_alpha".to_string()),
        "[a-zA-Z_.(),\\[\\]0-9]{0,16}",
    ];
    let scalar = prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::from),
        (-1e3f64..1e3).prop_map(Value::from),
        any::<i64>().prop_map(Value::from),
        "[ -~]{0,10}".prop_map(Value::from),
    ];
    let json_any = scalar.prop_recursive(3, 16, 4, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..4).prop_map(Value::from),
            prop::collection::btree_map("[a-z_]{1,8}", inner, 0..4)
                .prop_map(|m| Value::Object(m.into_iter().collect())),
        ]
    });
    let op = prop_oneof![
        Just("evaluate"),
        Just("evaluate_batch"),
        Just("params"),
        Just("outputs"),
        Just("close"),
        Just("load"),
        Just("bogus"),
    ];
    let request = (
        op,
        prop::option::of(0u32..100),
        prop::collection::vec(output, 0..3),
        prop::collection::vec(name.clone(), 0..3),
        prop::collection::btree_map(name, -10.0f64..10.0, 0..3),
        prop::option::of(prop_oneof![
            Just("rigid"),
            Just("elastic"),
            Just("sea"),
            Just("x")
        ]),
        any::<bool>(),
        prop::option::of(json_any.clone()),
        prop_oneof![Just("s1"), Just("s2"), Just("")],
        // load paths: inside the root (the working directory), outside it,
        // special files
        prop_oneof![
            4 => Just("studies/maewing2.toml"),
            1 => Just("./studies/../studies/maewing1.toml"),
            1 => Just("../../../../etc/passwd"),
            1 => Just("/etc/passwd"),
            1 => Just("/dev/zero"),
            1 => Just("studies"),
            1 => Just("README.md"),
            1 => Just(""),
        ],
    )
        .prop_map(
            |(op, id, outputs, wrt, set, model, hessian, extra, session, load)| {
                let mut r = json!({"op": op, "session": session, "outputs": outputs, "wrt": wrt,
                               "set": set, "hessian": hessian});
                if op == "evaluate_batch" {
                    r["designs"] = json!([set, {}]);
                }
                if op == "load" {
                    r = json!({"op": "load", "aircraft": load});
                }
                if op == "close" || op == "params" {
                    r = json!({"op": op, "session": session});
                }
                if let Some(m) = model {
                    r["model"] = json!(m);
                }
                if let Some(id) = id {
                    r["id"] = json!(id);
                }
                if let Some(x) = extra {
                    r["extra"] = x;
                }
                r.to_string()
            },
        );
    prop_oneof![
        4 => request,
        1 => json_any.prop_map(|v| v.to_string()),
        1 => "[ -~]{0,40}",
        1 => prop::collection::vec(any::<u8>(), 0..40)
            .prop_map(|b| String::from_utf8_lossy(&b).replace('\n', " ")),
    ]
}

/// Every error kind a request may get; `internal` (a caught panic) is
/// not among them.
pub(crate) const KINDS: [&str; 15] = [
    "parse",
    "bad_request",
    "unknown_op",
    "unknown_session",
    "input",
    "outside_root",
    "unknown_name",
    "bad_output",
    "invalid_argument",
    "no_derivative",
    "unavailable",
    "non_finite",
    "model",
    "linalg",
    "flutter",
];

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]
    #[test]
    fn fuzzed_stream_one_answer_per_line_in_order(lines in prop::collection::vec(line(), 1..12)) {
        let mut input = String::from("{\"id\": \"load\", \"op\": \"load\", \"aircraft\": \"studies/maewing2.toml\"}\n");
        for l in &lines {
            input.push_str(l);
            input.push('\n');
        }
        let mut out = Vec::new();
        serve(std::io::Cursor::new(input.as_bytes()), &mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        let answers: Vec<&str> = text.lines().collect();
        prop_assert_eq!(answers.len(), lines.len() + 1);
        for (l, a) in std::iter::once(input.lines().next().unwrap()).chain(lines.iter().map(String::as_str)).zip(&answers) {
            let r: Value = serde_json::from_str(a).unwrap();
            let expected_id = serde_json::from_str::<Value>(l)
                .ok()
                .and_then(|v| v.get("id").cloned())
                .unwrap_or(Value::Null);
            prop_assert_eq!(&r["id"], &expected_id, "{} -> {}", l, a);
            // a well-formed load outside the working directory is refused
            if let Ok(Value::Object(req)) = serde_json::from_str::<Value>(l) {
                let plain = req.keys().all(|k| ["id", "op", "aircraft"].contains(&k.as_str()));
                if let (true, Some(p)) = (plain, req.get("aircraft").and_then(Value::as_str)) {
                    if p.starts_with('/') || p.starts_with("../") {
                        prop_assert_eq!(r["error"]["kind"].as_str(), Some("outside_root"), "{} -> {}", l, a);
                    }
                }
            }
            match r["ok"].as_bool() {
                Some(true) => {}
                Some(false) => {
                    let kind = r["error"]["kind"].as_str().unwrap_or("");
                    prop_assert!(KINDS.contains(&kind), "{} -> {}", l, a);
                    prop_assert!(r["error"]["message"].as_str().is_some_and(|m| !m.is_empty()));
                }
                None => prop_assert!(false, "no ok: {}", a),
            }
        }
    }
}

/// The gust outputs through the server: `rms(..)`, `n0(..)` and
/// `gust_peak(..)` values and Jacobian rows equal the library's
/// `evaluate` on the same design (bit for bit: the same code path behind a
/// JSON line), for a single design and in a batch.
#[test]
fn gust_outputs_through_the_server() {
    let mut s = Server::new();
    let sid = loaded(&mut s, "maewing2.toml");
    let outs = [
        "rms(nz_cg,spectrum=dryden,sigma=3)",
        "n0(q,spectrum=dryden)",
        "gust_peak(q,H=100,U=5)",
    ];
    let wrt = ["modes[0].frequency_hz", "mass.iyy"];
    let r = ask(
        &mut s,
        json!({"id": 1, "op": "evaluate", "session": sid, "outputs": outs, "wrt": wrt}),
    );
    assert_eq!(r["ok"], true, "{r}");
    let v = flexdyn::load(path("maewing2.toml")).unwrap();
    let d = Design::with_variables(v, &wrt).unwrap();
    let list: Vec<Output> = outs.iter().map(|o| o.parse().unwrap()).collect();
    let e = evaluate(&d, &Request::new(ModelKind::Elastic, list).jacobian()).unwrap();
    let vals = nums(&r["values"]);
    for k in 0..outs.len() {
        assert_eq!(vals[k], e.value(k).unwrap(), "{}", outs[k]);
        assert_eq!(nums(&r["jacobian"][k]), e.result(k).unwrap().gradient);
    }
    let b = ask(
        &mut s,
        json!({"id": 2, "op": "evaluate_batch", "session": sid, "outputs": outs,
               "designs": [{"mass.iyy": 0.9}, {"mass.iyy": 0.8}]}),
    );
    assert_eq!(b["ok"], true, "{b}");
    for res in b["results"].as_array().unwrap() {
        assert_eq!(res["ok"], true, "{res}");
        assert!(nums(&res["values"])
            .iter()
            .all(|x| x.is_finite() && *x > 0.0));
    }
}
