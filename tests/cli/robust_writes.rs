//! Issue 10 (writes): names that become paths are plain file names,
//! checked before any output; file outputs create no folders; study
//! outputs are replaced atomically (stale files disappear, an interrupted
//! run leaves the previous output intact, also under a real SIGINT).

use flexdyn::cli::{run_captured, Cli};
use std::path::{Path, PathBuf};

const MAEWING1: &str = include_str!("../../studies/maewing1.toml");
const M1: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/maewing1.toml");

fn dir(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("robust_writes")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn cli(args: &[&str]) -> Result<String, String> {
    let argv = std::iter::once("flexdyn").chain(args.iter().copied());
    let cli = <Cli as clap::Parser>::try_parse_from(argv).map_err(|e| e.to_string())?;
    let (r, out) = run_captured(cli);
    r.map(|_| out).map_err(|e| e.to_string())
}

/// A small study (poles, one response with a Bode chart) in `d`.
fn study(d: &Path, name: &str, response: &str) -> PathBuf {
    std::fs::write(d.join("a.toml"), MAEWING1).unwrap();
    let p = d.join("s.toml");
    std::fs::write(
        &p,
        format!(
            "name = \"{name}\"\naircraft = \"a.toml\"\n[analyze]\n[[response]]\nname = \"{response}\"\n\
             input = \"delta_3\"\noutputs = [\"q_cb\"]\nt_end = 1.0\nbode = \"q_cb\"\n"
        ),
    )
    .unwrap();
    p
}

fn listing(d: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(d)
        .map(|r| {
            r.flatten()
                .map(|e| e.file_name().to_string_lossy().to_string())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

#[test]
fn names_that_would_escape_are_refused_before_any_output() {
    let d = dir("names");
    let work = d.join("work");
    std::fs::create_dir_all(&work).unwrap();
    for (name, resp) in [
        ("../../tmp/x", "r"),
        ("..", "r"),
        ("/abs/x", "r"),
        ("ok", "/../../../../X"),
        ("ok", "../x"),
        ("a b", "r"),
    ] {
        let s = study(&work, name, resp);
        let out = work.join("out");
        let e = cli(&["run", s.to_str().unwrap(), "--out", out.to_str().unwrap()]).unwrap_err();
        assert!(e.contains("plain file name"), "{name} / {resp}: {e}");
        assert!(!out.exists());
        assert_eq!(listing(&d), vec!["work"], "{name} / {resp}");
        assert_eq!(listing(&work), vec!["a.toml", "s.toml"]);
    }
}

#[test]
fn file_outputs_create_no_folders() {
    let d = dir("paths");
    // before: `--plot /nonexistent/dir/x.svg` created /nonexistent/dir
    for opt in ["--plot", "--csv", "--bode"] {
        let e = cli(&[
            "response",
            M1,
            "--input",
            "delta_3",
            opt,
            "/nonexistent/dir/x.svg",
        ])
        .unwrap_err();
        assert!(e.contains("does not exist") && e.contains(opt), "{e}");
        assert!(!Path::new("/nonexistent").exists());
    }
    let deep = d.join("a/b/c.svg");
    let e = cli(&[
        "response",
        M1,
        "--input",
        "delta_3",
        "--plot",
        deep.to_str().unwrap(),
    ])
    .unwrap_err();
    assert!(e.contains("at most one missing folder"), "{e}");
    assert!(!d.join("a").exists());
    // flutter --plot DIR: the folder and its parent may be created, no more
    let e = cli(&["flutter", M1, "--plot", d.join("x/y/z").to_str().unwrap()]).unwrap_err();
    assert!(e.contains("at most one missing folder"), "{e}");
    assert!(!d.join("x").exists());
    // an existing folder works, and so does one missing level
    let ok = d.join("r.svg");
    cli(&[
        "response",
        M1,
        "--input",
        "delta_3",
        "--plot",
        ok.to_str().unwrap(),
    ])
    .unwrap();
    assert!(ok.is_file());
    let one = d.join("new/r.csv");
    cli(&[
        "response",
        M1,
        "--input",
        "delta_3",
        "--csv",
        one.to_str().unwrap(),
    ])
    .unwrap();
    assert!(one.is_file());
    // run --out: the folder and its missing parent (CI's target/ci-out/x)
    let s = study(&d, "st", "r");
    let out = d.join("ci-out/st");
    cli(&["run", s.to_str().unwrap(), "--out", out.to_str().unwrap()]).unwrap();
    assert!(out.join("report.md").is_file());
    let e = cli(&[
        "run",
        s.to_str().unwrap(),
        "--out",
        d.join("p/q/r").to_str().unwrap(),
    ])
    .unwrap_err();
    assert!(e.contains("at most one missing folder"), "{e}");
    assert!(!d.join("p").exists());
}

#[test]
fn study_outputs_are_replaced_atomically() {
    let d = dir("atomic");
    let s = study(&d, "st", "first");
    let out = d.join("out");
    cli(&["run", s.to_str().unwrap(), "--out", out.to_str().unwrap()]).unwrap();
    let first = listing(&out);
    assert!(
        first.contains(&"response_first.svg".to_string()),
        "{first:?}"
    );
    let old_report = std::fs::read_to_string(out.join("report.md")).unwrap();
    // a second run with another response name: the stale chart disappears
    let s = study(&d, "st", "second");
    cli(&["run", s.to_str().unwrap(), "--out", out.to_str().unwrap()]).unwrap();
    let second = listing(&out);
    assert!(second.contains(&"response_second.svg".to_string()));
    assert!(
        !second.contains(&"response_first.svg".to_string()),
        "{second:?}"
    );
    assert_eq!(
        listing(&d),
        vec!["a.toml", "out", "s.toml"],
        "no temporary folder left"
    );
    // an interrupted write (stopped after 1, 2, 3 stages, as a kill would
    // stop it) leaves the previous output byte for byte
    let loaded = flexdyn::study::load(&s).unwrap();
    let (results, mut report) = flexdyn::study::run(&loaded).unwrap();
    report.push_str("\nthird run\n");
    let before: Vec<(String, Vec<u8>)> = second
        .iter()
        .map(|f| (f.clone(), std::fs::read(out.join(f)).unwrap()))
        .collect();
    for stop in 0..4 {
        flexdyn::study::output::write_outputs_stopping(&out, &results, &report, Some(stop))
            .unwrap();
        let now: Vec<(String, Vec<u8>)> = listing(&out)
            .iter()
            .map(|f| (f.clone(), std::fs::read(out.join(f)).unwrap()))
            .collect();
        assert!(now == before, "stage {stop}: previous output changed");
    }
    // the next complete run cleans the leftovers and writes the new report
    flexdyn::study::write_outputs(&out, &results, &report).unwrap();
    assert_eq!(listing(&d), vec!["a.toml", "out", "s.toml"]);
    let r = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(r.ends_with("third run\n") && r != old_report);
    // a folder flexdyn did not write is never replaced
    let mine = d.join("mine");
    std::fs::create_dir_all(&mine).unwrap();
    std::fs::write(mine.join("thesis.tex"), "precious").unwrap();
    let e = cli(&["run", s.to_str().unwrap(), "--out", mine.to_str().unwrap()]).unwrap_err();
    assert!(e.contains("refusing to replace"), "{e}");
    assert_eq!(
        std::fs::read_to_string(mine.join("thesis.tex")).unwrap(),
        "precious"
    );
}

#[cfg(unix)]
#[test]
fn sigint_leaves_either_the_old_or_the_new_output() {
    // A real Ctrl-C at several moments of `flexdyn run` (the mAEWing1 study:
    // sweep, sensitivities, responses, about a second): afterwards the
    // output folder holds a complete run (old or new), never a mix, and a
    // following run succeeds.
    let d = dir("sigint");
    let study = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/maewing1/study.toml");
    let out = d.join("out");
    let bin = env!("CARGO_BIN_EXE_flexdyn");
    let run = || {
        std::process::Command::new(bin)
            .args(["run", study, "--out", out.to_str().unwrap(), "--json"])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap()
    };
    assert!(run().wait().unwrap().success());
    let complete = listing(&out);
    assert!(complete.contains(&"results.json".to_string()));
    for delay_ms in [5u64, 50, 150, 300, 500, 700, 900, 1200] {
        let mut child = run();
        std::thread::sleep(std::time::Duration::from_millis(delay_ms));
        let _ = std::process::Command::new("kill")
            .args(["-INT", &child.id().to_string()])
            .status();
        let _ = child.wait();
        let now = listing(&out);
        assert_eq!(now, complete, "after SIGINT at {delay_ms} ms");
        let json = std::fs::read_to_string(out.join("results.json")).unwrap();
        serde_json::from_str::<serde_json::Value>(&json).expect("complete results.json");
    }
    assert!(run().wait().unwrap().success());
    let left: Vec<String> = listing(&d).into_iter().filter(|f| f != "out").collect();
    assert!(left.is_empty(), "temporary folders left: {left:?}");
}
