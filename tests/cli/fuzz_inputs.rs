//! Bounded fuzz campaign over mutated aircraft files, study files and
//! command lines, run in-process (library entry points and the CLI's
//! `run_captured`, no subprocesses). Asserts, for every input:
//! - no panic (a panic fails the proptest case);
//! - every result that is `Ok` is finite: the analysis documents are walked
//!   by `flexdyn::finite::first_non_finite`, and no `--json` output holds
//!   `null` where a number belongs (`NaN`/`inf` would serialize as `null`);
//! - nothing is written outside the output folder: each CLI case runs in
//!   a fresh sandbox whose only writable target is `work/`, and the sandbox
//!   (and `/nonexistent`) is checked afterwards;
//! - the server (`fuzz_server_requests_in_a_sandbox`) answers every line,
//!   in order, with a known kind: `load` paths made of random prefixes
//!   (`../`, absolute, through symbolic links) and names (a named pipe, a
//!   folder, a file with a secret) get the answer their place in the root
//!   implies, the secret is never answered, and overlong lines, oversized
//!   documents and requests over the work bounds are refused.
//!
//! Size: `FLEXDYN_FUZZ_CASES` cases per property (default 300: about 40 s
//! in release mode on the project's 2-core machine, all three properties);
//! `FLEXDYN_FUZZ_ONLY=aircraft` (or `cli`, `study`, `serve`) runs only that
//! property; `aircraft` is the cheap load + analyze one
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

/// What a fuzzed server line must get.
#[derive(Debug, Clone, PartialEq)]
enum Expect {
    Ok,
    /// An error of this kind (and field, when given).
    Error(&'static str, Option<&'static str>),
    /// Anything of a known kind.
    Any,
}

/// Where a `load` prefix leads, from the sandbox root `<base>/root`.
#[derive(Debug, Clone, Copy)]
enum Prefix {
    /// The root itself (`""`, `./`, `sub/../`, the root's absolute path).
    Root,
    /// `<base>` (`up/`, a link to it; its absolute path).
    Base,
    /// `../` from the root (= `<base>`, lexically).
    Parent,
    /// Far outside (`../../`, `/`).
    Far,
}

/// Names below a prefix, with what loading them from the root gives.
const SERVER_NAMES: &[&str] = &[
    "a.toml",
    "pipe.toml",
    "dir.toml",
    "inside.toml",
    "link.toml",
    "absent.toml",
    "etc/passwd",
    "dev/zero",
    "root/a.toml",
    "secret.toml",
];

fn expect_load(prefix: Prefix, name: &str) -> Expect {
    let outside = Expect::Error("outside_root", Some("aircraft"));
    match (prefix, name) {
        (Prefix::Root, "a.toml") => Expect::Ok,
        (Prefix::Root, "link.toml") => outside,
        (Prefix::Root, _) => Expect::Error("input", Some("aircraft")),
        (Prefix::Base | Prefix::Parent, "root/a.toml") => Expect::Ok,
        _ => outside,
    }
}

fn server_line(base: &Path) -> impl Strategy<Value = (String, Expect)> {
    use serde_json::json;
    let root = base.join("root").display().to_string();
    let prefixes: Vec<(String, Prefix)> = vec![
        (String::new(), Prefix::Root),
        ("./".into(), Prefix::Root),
        ("sub/../".into(), Prefix::Root),
        (format!("{root}/"), Prefix::Root),
        ("up/".into(), Prefix::Base),
        (format!("{}/", base.display()), Prefix::Base),
        ("../".into(), Prefix::Parent),
        ("../../".into(), Prefix::Far),
        ("/".into(), Prefix::Far),
    ];
    let load = (
        prop::sample::select(prefixes),
        prop::sample::select(SERVER_NAMES),
    )
        .prop_map(|((p, kind), name)| {
            (
                json!({"id": 1, "op": "load", "aircraft": format!("{p}{name}")}).to_string(),
                expect_load(kind, name),
            )
        });
    // (range, step): within the bounds (cheap), over them (refused), or
    // beyond what the sweep itself accepts (its own error)
    let sweep = prop::sample::select(vec![
        ("30kt..150kt", None, Expect::Ok),
        ("30kt..150kt", Some("2kt"), Expect::Ok),
        ("1kt..90000kt", None, Expect::Error("invalid_argument", Some("range"))),
        ("30kt..31kt", Some("0.00001kt"), Expect::Error("invalid_argument", Some("step"))),
        ("30kt..150kt", Some("1e-9kt"), Expect::Any),
        ("1kt..1e12kt", None, Expect::Any),
        ("30kt..150kt", Some("-1kt"), Expect::Error("invalid_argument", Some("step"))),
    ])
    .prop_map(|(range, step, expect)| {
        let mut r = json!({"id": 2, "op": "evaluate", "session": "s1", "outputs": ["flutter.speed", "short_period.zeta"],
                           "range": range, "partial": true});
        if let Some(s) = step {
            r["step"] = json!(s);
        }
        (r.to_string(), expect)
    });
    let ks = prop_oneof![
        Just((
            json!({"id": 3, "op": "evaluate", "session": "s1", "range": "30kt..150kt",
                   "outputs": ["ks_damping(points=60000)", "ks_damping(points=60000)"]})
            .to_string(),
            Expect::Error("invalid_argument", Some("outputs[1]")),
        )),
        Just((
            json!({"id": 3, "op": "evaluate", "session": "s1", "range": "30kt..150kt", "outputs": ["ks_damping"], "partial": true})
                .to_string(),
            Expect::Ok,
        )),
    ];
    let batch = prop::sample::select(vec![
        (0usize, 3usize, Expect::Ok),
        (2, 0, Expect::Ok),
        (0, flexdyn::serve::limits::MAX_DESIGNS + 1, Expect::Error("invalid_argument", Some("designs"))),
        (20, 60_000, Expect::Error("invalid_argument", Some("designs"))),
    ])
    .prop_map(|(common, designs, expect)| {
        let set: serde_json::Map<String, serde_json::Value> = (0..common)
            .map(|i| (format!("p{i}"), json!(1.0)))
            .collect();
        (
            json!({"id": 4, "op": "evaluate_batch", "session": "s1", "outputs": ["short_period.zeta"],
                   "designs": vec![json!({}); designs], "set": set})
            .to_string(),
            if common > 0 && expect == Expect::Ok { Expect::Error("unknown_name", Some("set.p0")) } else { expect },
        )
    });
    let outputs = prop::sample::select(vec![1usize, 3, flexdyn::serve::limits::MAX_OUTPUTS + 1]).prop_map(|n| {
        (
            json!({"id": 5, "op": "evaluate", "session": "s1", "outputs": vec!["short_period.zeta"; n]}).to_string(),
            if n > flexdyn::serve::limits::MAX_OUTPUTS {
                Expect::Error("invalid_argument", Some("outputs"))
            } else {
                Expect::Ok
            },
        )
    });
    let doc = prop_oneof![
        3 => "[ -~]{0,60}".prop_map(|t| (json!({"id": 6, "op": "load", "aircraft_doc": t}).to_string(), Expect::Any)),
        1 => Just(()).prop_map(|_| (
            json!({"id": 6, "op": "load", "aircraft_doc": "#".repeat(flexdyn::serve::limits::DOC_LIMIT + 1)}).to_string(),
            Expect::Error("input", Some("aircraft_doc")),
        )),
    ];
    let overlong = (0usize..3).prop_map(|extra| {
        (
            format!(
                "{{\"id\": 7, \"x\": \"{}\"}}",
                "y".repeat(flexdyn::serve::limits::LINE_LIMIT + extra)
            ),
            Expect::Error("bad_request", None),
        )
    });
    prop_oneof![
        6 => load,
        3 => sweep,
        1 => ks,
        2 => batch,
        1 => outputs,
        2 => doc,
        1 => overlong,
        1 => "[ -~]{0,40}".prop_map(|t| (t, Expect::Any)),
    ]
}

#[cfg(unix)]
#[test]
fn fuzz_server_requests_in_a_sandbox() {
    use flexdyn::serve::Server;
    if !enabled("serve") {
        return;
    }
    const SECRET: &str = "SECRET-5be02a";
    let base = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("fuzz-serve");
    let _ = std::fs::remove_dir_all(&base);
    let root = base.join("root");
    std::fs::create_dir_all(root.join("sub")).unwrap();
    std::fs::create_dir_all(root.join("dir.toml")).unwrap();
    std::fs::write(root.join("a.toml"), MAEWING1).unwrap();
    std::fs::write(root.join("inside.toml"), format!("x = {SECRET}\n")).unwrap();
    std::fs::write(
        base.join("secret.toml"),
        format!("password = \"{SECRET}\"\n"),
    )
    .unwrap();
    std::os::unix::fs::symlink(base.join("secret.toml"), root.join("link.toml")).unwrap();
    std::os::unix::fs::symlink(&base, root.join("up")).unwrap();
    let made = std::process::Command::new("mkfifo")
        .arg(root.join("pipe.toml"))
        .status();
    assert!(made.is_ok_and(|s| s.success()), "mkfifo");
    let mut runner = TestRunner::new(Config {
        cases: (cases() / 100).max(20),
        failure_persistence: None,
        ..Config::default()
    });
    let n = std::cell::Cell::new(0u64);
    runner
        .run(&prop::collection::vec(server_line(&base), 1..8), |lines| {
            n.set(n.get() + 1);
            let mut server = Server::with_root(&root).unwrap();
            let mut input =
                String::from("{\"id\": 0, \"op\": \"load\", \"aircraft\": \"a.toml\"}\n");
            for (l, _) in &lines {
                input.push_str(l);
                input.push('\n');
            }
            let mut out = Vec::new();
            server
                .run(std::io::Cursor::new(input.as_bytes()), &mut out)
                .unwrap();
            let text = String::from_utf8(out).unwrap();
            prop_assert!(!text.contains(SECRET), "the secret was answered: {}", text);
            let answers: Vec<serde_json::Value> = text
                .lines()
                .map(|a| serde_json::from_str(a).unwrap())
                .collect();
            prop_assert_eq!(answers.len(), lines.len() + 1);
            prop_assert_eq!(&answers[0]["ok"], true);
            for ((l, expect), a) in lines.iter().zip(&answers[1..]) {
                let shown = &l[..l.len().min(200)];
                let kind = a["error"]["kind"].as_str();
                if let Some(k) = kind {
                    prop_assert!(crate::serve::KINDS.contains(&k), "{} -> {}", shown, a);
                }
                match expect {
                    Expect::Ok => prop_assert_eq!(&a["ok"], true, "{} -> {}", shown, a),
                    Expect::Error(k, field) => {
                        prop_assert_eq!(kind, Some(*k), "{} -> {}", shown, a);
                        if let Some(f) = field {
                            prop_assert_eq!(
                                a["error"]["field"].as_str(),
                                Some(*f),
                                "{} -> {}",
                                shown,
                                a
                            );
                        }
                    }
                    Expect::Any => prop_assert!(a["ok"].is_boolean(), "{} -> {}", shown, a),
                }
            }
            Ok(())
        })
        .unwrap();
    eprintln!("server property: {} request streams", n.get());
    let _ = std::fs::remove_dir_all(&base);
}
