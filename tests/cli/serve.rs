//! The JSON-lines server: a scripted session with bad requests mixed in
//! (every answer checked against the library or against finite
//! differences through the server itself), and a fuzzed request stream
//! (no panic, one response per line, in order, ids echoed).

use flexdyn::evaluate::{evaluate, Design, Output, Request};
use flexdyn::model::ModelKind;
use flexdyn::serve::{serve, Server};
use proptest::prelude::*;
use serde_json::{json, Value};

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
        (
            json!({"id": 22, "op": "load", "aircraft": "/nonexistent/x.toml"}),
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
    )
        .prop_map(
            |(op, id, outputs, wrt, set, model, hessian, extra, session)| {
                let mut r = json!({"op": op, "session": session, "outputs": outputs, "wrt": wrt,
                               "set": set, "hessian": hessian});
                if op == "evaluate_batch" {
                    r["designs"] = json!([set, {}]);
                }
                if op == "load" {
                    r = json!({"op": "load", "aircraft": "studies/maewing2.toml"});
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
const KINDS: [&str; 14] = [
    "parse",
    "bad_request",
    "unknown_op",
    "unknown_session",
    "input",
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
