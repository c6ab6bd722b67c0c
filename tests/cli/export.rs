//! `flexdyn export` (JSON, CSV, MAT, python) and the `--csv` outputs of
//! `analyze`, `tf` and `params`, checked against the library's model and
//! against the commands' own JSON. The MAT-file and the python-control
//! module are also read back by SciPy / python-control when a Python with
//! them is available (`FLEXDYN_PYTHON`, default `python3`); otherwise those
//! two checks say so and pass (CI has no SciPy).

use flexdyn::model::{assemble, ModelKind};
use std::path::PathBuf;
use std::process::Command;

fn flexdyn(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_flexdyn"))
        .args(args)
        .output()
        .expect("run flexdyn");
    assert!(
        out.status.success(),
        "flexdyn {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("flexdyn-export-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn json(s: &str) -> serde_json::Value {
    serde_json::from_str(s).unwrap()
}

/// A CSV with a header (no quoted fields in these files) as maps.
fn csv_rows(s: &str) -> Vec<std::collections::HashMap<String, String>> {
    let mut lines = s.lines();
    let head: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines
        .map(|l| {
            head.iter()
                .cloned()
                .zip(l.split(',').map(String::from))
                .collect()
        })
        .collect()
}

fn num(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap()
}

/// A Python that can import `module`, if any.
fn python_with(module: &str) -> Option<String> {
    let py = std::env::var("FLEXDYN_PYTHON").unwrap_or_else(|_| "python3".into());
    let ok = Command::new(&py)
        .args(["-c", &format!("import {module}")])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    ok.then_some(py)
}

#[test]
fn json_export_is_the_library_model() {
    let v = flexdyn::load("studies/maewing2.toml").unwrap();
    let m = assemble(&v.at_speed(100.0), ModelKind::Sea).unwrap();
    let doc = json(&flexdyn(&[
        "export",
        "studies/maewing2.toml",
        "--model",
        "sea",
        "--speed",
        "100",
        "--format",
        "json",
    ]));
    assert_eq!(doc["model"], "sea");
    assert_eq!(num(&doc["speed"]), 100.0);
    for (key, mat) in [("A", &m.a), ("B", &m.b), ("C", &m.c), ("D", &m.d)] {
        let rows = doc[key].as_array().unwrap();
        assert_eq!(rows.len(), mat.nrows(), "{key}");
        for (i, r) in rows.iter().enumerate() {
            for (j, x) in r.as_array().unwrap().iter().enumerate() {
                // serde_json prints shortest round-trip floats: exact.
                assert_eq!(num(x), mat[(i, j)], "{key}[{i}][{j}]");
            }
        }
    }
    let names: Vec<&str> = doc["states"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        m.states.iter().map(String::as_str).collect::<Vec<_>>()
    );
    assert_eq!(doc["states"][0]["unit"], "ft/s");
    // CSV: same numbers, one row per entry.
    let csv = flexdyn(&[
        "export",
        "studies/maewing2.toml",
        "--model",
        "sea",
        "--speed",
        "100",
        "--format",
        "csv",
    ]);
    let rows = csv_rows(&csv);
    assert_eq!(rows.len(), m.a.len() + m.b.len() + m.c.len() + m.d.len());
    for r in &rows {
        let (i, j): (usize, usize) = (r["row"].parse().unwrap(), r["column"].parse().unwrap());
        let x: f64 = r["value"].parse().unwrap();
        assert_eq!(x, num(&doc[r["matrix"].as_str()][i][j]));
    }
}

#[test]
fn mat_file_reads_back_in_scipy() {
    let path = tmp("m1.mat");
    let p = path.to_str().unwrap();
    flexdyn(&[
        "export",
        "studies/maewing1.toml",
        "--format",
        "mat",
        "--out",
        p,
    ]);
    let doc = json(&flexdyn(&[
        "export",
        "studies/maewing1.toml",
        "--format",
        "json",
    ]));
    // Without --out a MAT-file is a usage error, not binary on a terminal.
    let st = Command::new(env!("CARGO_BIN_EXE_flexdyn"))
        .args(["export", "studies/maewing1.toml", "--format", "mat"])
        .output()
        .unwrap();
    assert!(!st.status.success());
    let Some(py) = python_with("scipy.io") else {
        eprintln!("SKIPPED: no Python with SciPy (set FLEXDYN_PYTHON); MAT-file not read back");
        return;
    };
    let script = "import sys, json, scipy.io as s\n\
        d = s.loadmat(sys.argv[1])\n\
        print(json.dumps({k: d[k].tolist() for k in 'ABCD'} | {\n\
          'states': [str(c[0]) for c in d['states'][0]],\n\
          'outputs': [str(c[0]) for c in d['outputs'][0]],\n\
          'aircraft': str(d['aircraft'][0]), 'speed': float(d['speed'][0][0])}))";
    let out = Command::new(py).args(["-c", script, p]).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let back = json(&String::from_utf8(out.stdout).unwrap());
    for k in ["A", "B", "C", "D"] {
        assert_eq!(back[k], doc[k], "{k} differs after scipy.io.loadmat");
    }
    let names: Vec<serde_json::Value> = doc["states"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["name"].clone())
        .collect();
    assert_eq!(back["states"].as_array().unwrap(), &names);
    assert_eq!(back["aircraft"], "mAEWing1");
    assert_eq!(num(&back["speed"]), 85.3);
}

#[test]
fn python_module_loads_in_python_control() {
    let path = tmp("m1_model.py");
    let p = path.to_str().unwrap();
    flexdyn(&[
        "export",
        "studies/maewing1.toml",
        "--format",
        "python",
        "--out",
        p,
    ]);
    let Some(py) = python_with("control") else {
        eprintln!("SKIPPED: no Python with python-control (set FLEXDYN_PYTHON)");
        return;
    };
    let dir = path.parent().unwrap().to_str().unwrap().to_string();
    let script = format!(
        "import sys; sys.path.insert(0, {dir:?})\n\
         import control, json, m1_model as m\n\
         s = control.ss(m.A, m.B, m.C, m.D)\n\
         n = m.sys()\n\
         print(json.dumps({{'A': s.A.tolist(), 'n': s.nstates, 'states': list(n.state_labels)}}))"
    );
    let out = Command::new(py).args(["-c", &script]).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let back = json(&String::from_utf8(out.stdout).unwrap());
    let doc = json(&flexdyn(&[
        "export",
        "studies/maewing1.toml",
        "--format",
        "json",
    ]));
    assert_eq!(back["A"], doc["A"]);
    assert_eq!(back["n"], 10);
    assert_eq!(back["states"][4], "eta_1");
}

#[test]
fn analyze_csv_matches_its_json_for_several_aircraft() {
    let csv_path = tmp("poles.csv");
    let c = csv_path.to_str().unwrap();
    let files = ["studies/maewing1.toml", "studies/maewing2.toml"];
    let docs = json(&flexdyn(&[
        "analyze", files[0], files[1], "--json", "--csv", c,
    ]));
    let docs = docs.as_array().expect("a JSON array for several aircraft");
    assert_eq!(docs.len(), 2);
    assert_eq!(docs[0]["aircraft"], "mAEWing1");
    assert_eq!(docs[1]["aircraft"], "mAEWing2");
    let rows = csv_rows(&std::fs::read_to_string(&csv_path).unwrap());
    let mut n = 0;
    for d in docs {
        for m in d["models"].as_array().unwrap() {
            for p in m["poles"].as_array().unwrap() {
                let r = rows
                    .iter()
                    .find(|r| {
                        r["aircraft"] == d["aircraft"].as_str().unwrap()
                            && r["model"] == m["kind"].as_str().unwrap()
                            && r["mode"] == p["mode"].as_str().unwrap()
                    })
                    .expect("CSV row for every JSON pole");
                for k in ["re", "im", "wn", "zeta", "frequency_hz", "confidence"] {
                    assert_eq!(r[k].parse::<f64>().unwrap(), num(&p[k]), "{k}");
                }
                assert_eq!(r["speed"].parse::<f64>().unwrap(), num(&m["speed"]));
                n += 1;
            }
        }
    }
    assert_eq!(n, rows.len());
    // One file: the single document (unchanged interface), and the table
    // has one column group per aircraft with several.
    assert!(json(&flexdyn(&["analyze", files[0], "--json"])).is_object());
    let text = flexdyn(&["analyze", files[0], files[1], "--model", "rigid"]);
    assert!(text.contains("mAEWing1: Rigid") && text.contains("mAEWing2: Rigid"));
}

#[test]
fn tf_and_params_csv_match_their_json() {
    let tp = tmp("tf.csv");
    let doc = json(&flexdyn(&[
        "tf",
        "studies/maewing2.toml",
        "--output",
        "theta",
        "--input",
        "delta_4",
        "--model",
        "rigid,sea",
        "--json",
        "--csv",
        tp.to_str().unwrap(),
    ]));
    let rows = csv_rows(&std::fs::read_to_string(&tp).unwrap());
    let mut n = 0;
    for m in doc["models"].as_array().unwrap() {
        let kind = m["kind"].as_str().unwrap();
        for (what, key) in [("zero", "zeros"), ("pole", "poles")] {
            let mine: Vec<_> = rows
                .iter()
                .filter(|r| r["model"] == kind && r["root"] == what)
                .collect();
            let theirs = m["tf"][key].as_array().unwrap();
            assert_eq!(mine.len(), theirs.len(), "{kind} {key}");
            for (r, z) in mine.iter().zip(theirs) {
                for k in ["re", "im", "wn", "zeta"] {
                    assert_eq!(r[k].parse::<f64>().unwrap(), num(&z[k]));
                }
                assert_eq!(r["gain"].parse::<f64>().unwrap(), num(&m["tf"]["gain"]));
                n += 1;
            }
        }
    }
    assert_eq!(n, rows.len());
    let pp = tmp("params.csv");
    let doc = json(&flexdyn(&[
        "params",
        "studies/maewing1.toml",
        "--json",
        "--csv",
        pp.to_str().unwrap(),
    ]));
    let rows = csv_rows(&std::fs::read_to_string(&pp).unwrap());
    let params = doc["params"].as_array().unwrap();
    assert_eq!(rows.len(), params.len());
    for (r, p) in rows.iter().zip(params) {
        assert_eq!(r["name"], p["name"].as_str().unwrap());
        assert_eq!(r["value"].parse::<f64>().unwrap(), num(&p["value"]));
        assert_eq!(r["unit"], p["unit"].as_str().unwrap());
    }
}
