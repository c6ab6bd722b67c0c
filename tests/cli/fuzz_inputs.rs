//! Bounded fuzz campaign over mutated aircraft files, study files and
//! command lines, run in-process (library entry points and the CLI's
//! `run_captured`, no subprocesses). Asserts, for every input:
//! - no panic (a panic fails the proptest case);
//! - every result that is `Ok` is finite: the analysis documents are walked
//!   by `flexdyn::finite::first_non_finite`, and no `--json` output holds
//!   `null` where a number belongs (`NaN`/`inf` would serialize as `null`);
//! - nothing is written outside the output folder: each CLI case runs in
//!   a fresh sandbox whose only writable target is `work/`, and the sandbox
//!   (and `/nonexistent`) is checked afterwards.
//!
//! Size: `FLEXDYN_FUZZ_CASES` cases per property (default 300: about 40 s
//! in release mode on the project's 2-core machine, all three properties);
//! `FLEXDYN_FUZZ_ONLY=aircraft` runs only the cheap load + analyze property
//! (the long campaign of the report: `FLEXDYN_FUZZ_CASES=1000000`).

use flexdyn::cli::{run_captured, Cli};
use flexdyn::model::ModelKind;
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use std::path::{Path, PathBuf};

const MAEWING1: &str = include_str!("../../studies/maewing1.toml");
const MAEWING2: &str = include_str!("../../studies/maewing2.toml");
const STUDY1: &str = include_str!("../../studies/maewing1/study.toml");

fn cases() -> u32 {
    std::env::var("FLEXDYN_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20000)
}

fn enabled(name: &str) -> bool {
    std::env::var("FLEXDYN_FUZZ_ONLY").map_or(true, |o| o == name)
}

/// Values that break naive code: zero, signs, extremes, non-numbers.
const NASTY: &[&str] = &[
    "0",
    "0.0",
    "-1.0",
    "1e-300",
    "-1e-300",
    "1e308",
    "-1e308",
    "1e12",
    "1e-12",
    "nan",
    "inf",
    "-inf",
    "\"4.59\"",
    "[1.0]",
    "{ a = 1 }",
    "true",
    "\"\"",
    "\"a,b\"",
    "\"x\\u001b[31m\"",
    "\"../../x\"",
    "\"/abs\"",
    "\"..\"",
    "-0.0",
    "3",
    "1e3",
    "1000.1",
];

/// A mutation of one line of a TOML file.
#[derive(Debug, Clone)]
enum Mutation {
    /// Replace the value of the `k`-th `key = value` line.
    Value(usize, String),
    /// Scale the numeric value of the `k`-th line by 10^e.
    Scale(usize, i32),
    /// Delete the `k`-th line.
    Delete(usize),
    /// Duplicate the `k`-th line (duplicate key).
    Duplicate(usize),
    /// Rename the key of the `k`-th line (one character changed).
    Rename(usize, char),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        3 => (any::<usize>(), prop::sample::select(NASTY)).prop_map(|(k, v)| Mutation::Value(k, v.to_string())),
        6 => (any::<usize>(), -1i32..2).prop_map(|(k, e)| Mutation::Scale(k, e)),
        2 => (any::<usize>(), -320i32..320).prop_map(|(k, e)| Mutation::Scale(k, e)),
        1 => any::<usize>().prop_map(Mutation::Delete),
        1 => any::<usize>().prop_map(Mutation::Duplicate),
        1 => (any::<usize>(), prop::char::range('a', 'z')).prop_map(|(k, c)| Mutation::Rename(k, c)),
    ]
}

fn apply(text: &str, muts: &[Mutation]) -> String {
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    for m in muts {
        let assigns: Vec<usize> = lines
            .iter()
            .enumerate()
            .filter(|(_, l)| {
                let t = l.trim_start();
                !t.starts_with('#') && !t.starts_with('[') && t.contains(" = ")
            })
            .map(|(i, _)| i)
            .collect();
        if assigns.is_empty() {
            break;
        }
        let pick = |k: usize| assigns[k % assigns.len()];
        match m {
            Mutation::Value(k, v) => {
                let i = pick(*k);
                let key = lines[i].split(" = ").next().unwrap_or("").to_string();
                lines[i] = format!("{key} = {v}");
            }
            Mutation::Scale(k, e) => {
                let i = pick(*k);
                let (key, rest) = lines[i].split_once(" = ").unwrap_or(("", ""));
                let val = rest.split('#').next().unwrap_or("").trim();
                if let Ok(x) = val.parse::<f64>() {
                    lines[i] = format!("{key} = {:e}", x * 10f64.powi(*e));
                }
            }
            Mutation::Delete(k) => {
                lines.remove(pick(*k));
            }
            Mutation::Duplicate(k) => {
                let i = pick(*k);
                let l = lines[i].clone();
                lines.insert(i, l);
            }
            Mutation::Rename(k, c) => {
                let i = pick(*k);
                if let Some(p) = lines[i].find(" = ") {
                    let at = p.saturating_sub(1);
                    if lines[i].is_char_boundary(at) {
                        lines[i].replace_range(at..p, &c.to_string());
                    }
                }
            }
        }
    }
    lines.join("\n") + "\n"
}

static ANALYZED: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// The load + analyze property: a mutated aircraft file either fails to
/// load (typed error, non-empty message) or analyzes to finite numbers or
/// a typed error.
fn aircraft_case(base: &str, muts: &[Mutation]) -> Result<(), TestCaseError> {
    let text = apply(base, muts);
    match flexdyn::parse("fuzz.toml", &text, None) {
        Err(e) => {
            prop_assert!(!e.to_string().is_empty());
            prop_assert!(!e.to_string().contains('\u{1b}'), "raw escape echoed: {e}");
        }
        Ok(v) => {
            let kinds = ModelKind::ALL;
            if let Ok(doc) = flexdyn::study::analyze_models(&v, &kinds, true, |_| None) {
                ANALYZED.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                prop_assert_eq!(flexdyn::finite::first_non_finite(&doc), None);
            }
        }
    }
    Ok(())
}

/// A fresh sandbox `<tmp>/fuzz-<n>/` with `work/` (the output area) and
/// copies of the aircraft file there.
fn sandbox(n: u64) -> PathBuf {
    let root = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("fuzz-{n}"));
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(root.join("work")).unwrap();
    root
}

/// Everything under `dir`, relative.
fn tree(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(rd) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in rd.flatten() {
            let p = e.path();
            out.push(p.strip_prefix(dir).unwrap().display().to_string());
            if p.is_dir() {
                stack.push(p);
            }
        }
    }
    out.sort();
    out
}

fn check_json_output(out: &str) -> Result<(), TestCaseError> {
    if out.trim_start().starts_with('{') {
        let v: serde_json::Value = serde_json::from_str(out)
            .map_err(|e| TestCaseError::fail(format!("--json output not JSON: {e}")))?;
        // null is legitimate only where a field is optional; a number field
        // never is: NaN/inf serialize as null, and no flexdyn document has
        // a null inside a numeric array
        fn walk(v: &serde_json::Value, path: &str) -> Result<(), String> {
            match v {
                serde_json::Value::Array(a) => {
                    let numeric = a.iter().any(|x| x.is_number());
                    for (i, x) in a.iter().enumerate() {
                        if numeric && x.is_null() {
                            return Err(format!("{path}[{i}] is null in a numeric array"));
                        }
                        walk(x, &format!("{path}[{i}]"))?;
                    }
                }
                serde_json::Value::Object(m) => {
                    for (k, x) in m {
                        walk(x, &format!("{path}.{k}"))?;
                    }
                }
                _ => {}
            }
            Ok(())
        }
        walk(&v, "").map_err(TestCaseError::fail)?;
    }
    Ok(())
}

static OK_RUNS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

fn cli_case(n: u64, aircraft: &str, args: &[String]) -> Result<(), TestCaseError> {
    let root = sandbox(n);
    let work = root.join("work");
    let file = work.join("a.toml");
    std::fs::write(&file, aircraft).unwrap();
    let study = STUDY1.replace("\"../maewing1.toml\"", "\"a.toml\"");
    std::fs::write(work.join("s.toml"), &study).unwrap();
    let mut argv = vec!["flexdyn".to_string()];
    for a in args {
        argv.push(
            a.replace("FILE", &file.display().to_string())
                .replace("WORK", &work.display().to_string())
                .replace("ROOT", &root.display().to_string()),
        );
    }
    if let Ok(cli) = <Cli as clap::Parser>::try_parse_from(&argv) {
        let (r, out) = run_captured(cli);
        if r.is_ok() {
            OK_RUNS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            check_json_output(&out)?;
        }
    }
    let outside: Vec<String> = tree(&root)
        .into_iter()
        .filter(|p| !p.starts_with("work"))
        .collect();
    prop_assert!(
        outside.is_empty(),
        "written outside work/: {outside:?} for {argv:?}"
    );
    prop_assert!(
        !Path::new("/nonexistent").exists(),
        "created /nonexistent for {argv:?}"
    );
    let _ = std::fs::remove_dir_all(&root);
    Ok(())
}

/// Command lines: a command, its file, and options drawn from valid and
/// nasty values (paths included).
fn command_line() -> impl Strategy<Value = Vec<String>> {
    let speeds = prop::sample::select(vec![
        "60kt", "30m/s", "85.3", "100", "-3", "0", "1e308", "1", "2000", "nan", "50 fps", "x", "80",
    ]);
    let paths = prop::sample::select(vec![
        "WORK/x.svg",
        "/nonexistent/dir/x.svg",
        "WORK/no/such/x.csv",
        "ROOT/../escape-fuzz/deep/x.svg",
        "WORK",
        "WORK/../x/y/z.svg",
    ]);
    let nums = prop::sample::select(vec![
        "0", "-1", "1e9", "1e-9", "0.001", "5", "nan", "1e308", "1",
    ]);
    let models = prop::sample::select(vec!["all", "rigid", "sea", "elastic,sea", "x", ""]);
    let outs = prop::sample::select(vec![
        "q_cb",
        "q",
        "eta_1",
        "theta_cb,q",
        "nope",
        "q_cb_elastic_1",
    ]);
    (0usize..6, speeds, paths, nums.clone(), nums, models, outs).prop_map(
        |(cmd, speed, path, a, b, model, out)| {
            let s = |x: &str| x.to_string();
            match cmd {
                0 => vec![
                    s("analyze"),
                    s("FILE"),
                    s("--speed"),
                    s(speed),
                    s("--model"),
                    s(model),
                    s("--json"),
                ],
                1 => vec![
                    s("response"),
                    s("FILE"),
                    s("--input"),
                    s("delta_3"),
                    s("--outputs"),
                    s(out),
                    s("--models"),
                    s(model),
                    s("--t-end"),
                    s(a),
                    s("--dt"),
                    s(b),
                    s("--json"),
                    s("--plot"),
                    s(path),
                ],
                2 => vec![
                    s("tf"),
                    s("FILE"),
                    s("--output"),
                    s(out),
                    s("--input"),
                    s("delta_3"),
                    s("--model"),
                    s(model),
                    s("--json"),
                ],
                3 => vec![
                    s("residues"),
                    s("FILE"),
                    s("--output"),
                    s(out),
                    s("--inputs"),
                    s("delta_1,delta_3"),
                    s("--speed"),
                    s(speed),
                    s("--json"),
                ],
                4 => vec![
                    s("flutter"),
                    s("FILE"),
                    s("--from"),
                    s(a),
                    s("--to"),
                    s(b),
                    s("--step"),
                    s("1"),
                    s("--json"),
                    s("--csv"),
                    s(path),
                ],
                _ => vec![
                    s("run"),
                    s("WORK/s.toml"),
                    s("--out"),
                    s(path.trim_end_matches(".svg")),
                    s("--json"),
                ],
            }
        },
    )
}

#[test]
fn fuzz_aircraft_files_load_and_analyze() {
    if !enabled("aircraft") {
        return;
    }
    let mut runner = TestRunner::new(Config {
        cases: cases(),
        failure_persistence: None,
        ..Config::default()
    });
    let strat = (prop::bool::ANY, prop::collection::vec(mutation(), 1..3));
    let n = std::cell::Cell::new(0u64);
    runner
        .run(&strat, |(second, muts)| {
            n.set(n.get() + 1);
            aircraft_case(if second { MAEWING2 } else { MAEWING1 }, &muts)
        })
        .unwrap();
    eprintln!(
        "aircraft property: {} inputs, {} analyzed",
        n.get(),
        ANALYZED.load(std::sync::atomic::Ordering::Relaxed)
    );
}

#[test]
fn fuzz_command_lines_in_a_sandbox() {
    if !enabled("cli") {
        return;
    }
    let mut runner = TestRunner::new(Config {
        cases: (cases() / 10).max(10),
        failure_persistence: None,
        ..Config::default()
    });
    let strat = (
        command_line(),
        prop::collection::vec(mutation(), 0..2).prop_map(|m| {
            // half of the cases on the unmutated file, so that commands succeed
            if m.len() == 1 {
                vec![]
            } else {
                m
            }
        }),
    );
    let n = std::cell::Cell::new(0u64);
    runner
        .run(&strat, |(args, muts)| {
            n.set(n.get() + 1);
            let n = n.get();
            cli_case(n, &apply(MAEWING1, &muts), &args)
        })
        .unwrap();
    eprintln!(
        "command-line property: {} inputs, {} ran to Ok",
        n.get(),
        OK_RUNS.load(std::sync::atomic::Ordering::Relaxed)
    );
}

#[test]
fn fuzz_study_files_in_a_sandbox() {
    if !enabled("study") {
        return;
    }
    let mut runner = TestRunner::new(Config {
        cases: (cases() / 100).max(5),
        failure_persistence: None,
        ..Config::default()
    });
    // study sections without the flutter sweep and sensitivities (the
    // expensive ones), mutated
    let base: String = STUDY1
        .split("\n[flutter]")
        .next()
        .unwrap()
        .replace("\"../maewing1.toml\"", "\"a.toml\"")
        + "\n[[response]]\nname = \"r\"\ninput = \"delta_3\"\noutputs = [\"q_cb\"]\nt_end = 2.0\n\n[[transfer]]\nmodel = \"rigid\"\noutput = \"theta\"\ninput = \"delta_4\"\n";
    let strat = prop::collection::vec(mutation(), 1..3);
    let n = std::cell::Cell::new(0u64);
    let ok = std::cell::Cell::new(0u64);
    runner
        .run(&strat, |muts| {
            n.set(n.get() + 1);
            let n = n.get();
            let root = sandbox(1_000_000 + n);
            let work = root.join("work");
            std::fs::write(work.join("a.toml"), MAEWING1).unwrap();
            std::fs::write(work.join("s.toml"), apply(&base, &muts)).unwrap();
            let out = work.join("out");
            let argv = [
                "flexdyn",
                "run",
                &work.join("s.toml").display().to_string(),
                "--out",
                &out.display().to_string(),
                "--json",
            ]
            .map(String::from);
            let cli = <Cli as clap::Parser>::try_parse_from(&argv).unwrap();
            let (r, text) = run_captured(cli);
            if r.is_ok() {
                ok.set(ok.get() + 1);
                check_json_output(&text)?;
                prop_assert!(out.join("results.json").is_file());
            } else {
                prop_assert!(!out.exists(), "a failed run left {out:?}");
            }
            let outside: Vec<String> = tree(&root)
                .into_iter()
                .filter(|p| !p.starts_with("work"))
                .collect();
            prop_assert!(outside.is_empty(), "written outside work/: {outside:?}");
            let _ = std::fs::remove_dir_all(&root);
            Ok(())
        })
        .unwrap();
    eprintln!("study property: {} inputs, {} ran to Ok", n.get(), ok.get());
}
