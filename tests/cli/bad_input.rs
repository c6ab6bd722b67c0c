//! Bad input gets a clear error and exit code 1, never a panic. Each case
//! edits the shipped mAEWing1 file and checks that `flexdyn analyze` names
//! the file, the field path and what was expected.

use std::path::PathBuf;
use std::process::Command;

const MAEWING1: &str = include_str!("../../studies/maewing1.toml");

fn tmp(name: &str, text: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("bad_input");
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Run `flexdyn analyze FILE [args]`; returns (exit code, stderr).
fn analyze(path: &PathBuf, args: &[&str]) -> (i32, String) {
    let mut c = Command::new(env!("CARGO_BIN_EXE_flexdyn"));
    c.arg("analyze").arg(path).args(args);
    run(c)
}

/// [`analyze`] under the memory limit of the server tests
/// ([`crate::serve::limited`]): for the files that a regression would read
/// without bound.
#[cfg(unix)]
fn analyze_limited(path: &std::path::Path) -> (i32, String) {
    run(crate::serve::limited(&[
        "analyze".as_ref(),
        path.as_os_str(),
    ]))
}

fn run(mut c: Command) -> (i32, String) {
    let out = c.output().expect("binary runs");
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(!stderr.contains("panicked"), "panic: {stderr}");
    (out.status.code().unwrap_or(-1), stderr)
}

fn edited(from: &str, to: &str) -> String {
    assert!(MAEWING1.contains(from), "fixture text `{from}` not in file");
    MAEWING1.replacen(from, to, 1)
}

fn expect_error(name: &str, text: &str, needles: &[&str]) {
    let p = tmp(name, text);
    let (code, err) = analyze(&p, &[]);
    assert_eq!(code, 1, "exit code for {name}: {err}");
    assert!(err.contains(name), "error names the file: {err}");
    for n in needles {
        assert!(err.contains(n), "`{n}` missing from: {err}");
    }
}

#[test]
fn missing_field() {
    expect_error(
        "missing.toml",
        &edited("CL_q = 4.13 ", "# removed "),
        &["rigid.CL_q", "missing"],
    );
}

#[test]
fn mistyped_field() {
    expect_error(
        "mistyped.toml",
        &edited("CL_alpha = 4.59", "CL_alpha = \"4.59\""),
        &["rigid.CL_alpha", "expected a number", "found the text"],
    );
}

#[test]
fn unknown_key_with_nearest_name() {
    expect_error(
        "unknown.toml",
        &edited("CL_alpha = 4.59", "CL_alpa = 4.59"),
        &["rigid.CL_alpa", "did you mean `CL_alpha`"],
    );
    expect_error(
        "unknown2.toml",
        &edited("frequency_hz = 6.07", "frequency = 6.07"),
        &["modes[0].frequency", "frequency_hz"],
    );
}

#[test]
fn negative_or_zero_physical_values() {
    expect_error(
        "negmass.toml",
        &edited("weight = 14.7", "weight = -14.7"),
        &["mass.weight", "positive"],
    );
    expect_error(
        "zerofreq.toml",
        &edited("frequency_hz = 12.15", "frequency_hz = 0.0"),
        &["modes[1].frequency_hz", "positive"],
    );
    expect_error(
        "zeroarea.toml",
        &edited("area = 11.55", "area = 0"),
        &["reference.area", "positive"],
    );
}

#[test]
fn array_length_mismatch() {
    expect_error(
        "cqeta.toml",
        &edited("CQ_eta = [0.157, 0.497, 0.069]", "CQ_eta = [0.157, 0.497]"),
        &["modes[1].CQ_eta", "expected 3 values", "found 2"],
    );
    expect_error(
        "cqdelta.toml",
        &edited(
            "CQ_delta = [0.100, 0.084, -0.008, -0.185]",
            "CQ_delta = [0.100, 0.084, -0.008]",
        ),
        &["modes[0].CQ_delta", "expected 4 values (one per controls)"],
    );
}

#[test]
fn nan_and_infinite_values() {
    expect_error(
        "nan.toml",
        &edited("CM_alpha = -0.16", "CM_alpha = nan"),
        &["rigid.CM_alpha", "finite"],
    );
    expect_error(
        "inf.toml",
        &edited("CL_eta = 0.254", "CL_eta = inf"),
        &["modes[2].CL_eta", "finite"],
    );
}

#[test]
fn altitude_outside_isa_model() {
    expect_error(
        "alt.toml",
        &edited("altitude = 1000.0", "altitude = 90000.0"),
        &["flight.altitude", "ISA"],
    );
}

#[test]
fn syntax_error() {
    expect_error(
        "syntax.toml",
        &edited("[mass]", "[mass"),
        &["not valid TOML"],
    );
}

#[test]
fn missing_file() {
    let (code, err) = analyze(&PathBuf::from("no/such/file.toml"), &[]);
    assert_eq!(code, 1);
    assert!(
        err.contains("no/such/file.toml") && err.contains("cannot read"),
        "{err}"
    );
}

#[test]
fn singular_residualization() {
    // One mode whose aerodynamic stiffness cancels its structural stiffness
    // exactly: Xi_11 - omega^2 = 0, so A_eta (Eq. 30) is singular.
    let v = flexdyn::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/maewing1.toml"
    ))
    .unwrap();
    let rho = v.density();
    let (s, c, vel) = (v.reference.area, v.reference.chord, v.flight.speed);
    let qsc = 0.5 * rho * vel * vel * s * c;
    let w = 2.0 * std::f64::consts::PI * 6.07;
    let m = 1.0 / 12.0;
    let cq = w * w * m / qsc;
    let text = format!(
        r#"name = "singular"
[reference]
area = {s}
chord = {c}
span = 10.0
[mass]
weight = 14.7
iyy = 0.3983
[flight]
speed = {vel}
altitude = 1000.0
[rigid]
CL_alpha = 4.59
CL_q = 4.13
CM_alpha = -0.16
CM_q = -1.85
[[modes]]
frequency_hz = 6.07
damping = 0.02
generalized_mass = {m}
CL_eta = -1.5
CL_etadot = 0.2
CM_eta = 0.01
CM_etadot = -0.4
CQ_alpha = -0.4
CQ_q = -0.4
CQ_eta = [{cq:.17e}]
CQ_etadot = [-0.2]
"#
    );
    let p = tmp("singular.toml", &text);
    let (code, err) = analyze(&p, &["--model", "sea"]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("singular residualization") && err.contains("divergence"),
        "{err}"
    );
    // the rigid and elastic models of the same file still work
    let (code, err) = analyze(&p, &["--model", "rigid,elastic"]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn bad_command_line_values() {
    let p = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/maewing1.toml"
    ));
    let (code, err) = analyze(&p, &["--model", "flexible"]);
    assert_eq!(code, 1);
    assert!(err.contains("unknown model kind `flexible`"), "{err}");
    let (code, err) = analyze(&p, &["--speed=-3"]);
    assert_eq!(code, 1);
    assert!(err.contains("--speed"), "{err}");
}

#[test]
fn json_file_with_the_same_schema_gives_the_same_result() {
    // The TOML file converted to JSON (same schema) must load to the same
    // vehicle: checks that the two formats share the serde types.
    let table: toml::Table = toml::from_str(MAEWING1).unwrap();
    let json = serde_json::to_string(&table).unwrap();
    let p = tmp("maewing1.json", &json);
    let a = flexdyn::load(&p).unwrap();
    let b = flexdyn::parse("maewing1.toml", MAEWING1, None).unwrap();
    assert_eq!(a, b);
    // and an unknown key in JSON is caught the same way
    let bad = json.replacen("\"iyy\"", "\"Iyy\"", 1);
    let p = tmp("bad.json", &bad);
    let e = flexdyn::load(&p).unwrap_err().to_string();
    assert!(
        e.contains("mass.Iyy") && e.contains("did you mean `iyy`"),
        "{e}"
    );
}

/// Special files are refused before they are opened (a named pipe would
/// block the reader, `/dev/zero` never ends), and the error names the path
/// and what it is; a file over the size limit is refused with the limit.
#[cfg(unix)]
#[test]
fn special_and_oversized_files_are_refused_naming_the_path() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("bad_input_special");
    std::fs::create_dir_all(&dir).unwrap();
    let fifo = dir.join("pipe.toml");
    let _ = std::fs::remove_file(&fifo);
    let made = Command::new("mkfifo").arg(&fifo).status();
    if made.is_ok_and(|s| s.success()) {
        let (code, err) = analyze_limited(&fifo);
        assert_eq!(code, 1, "{err}");
        assert!(
            err.contains("pipe.toml") && err.contains("a named pipe"),
            "{err}"
        );
    }
    let (code, err) = analyze_limited(std::path::Path::new("/dev/zero"));
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("/dev/zero") && err.contains("a device"),
        "{err}"
    );
    let (code, err) = analyze(&dir, &[]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("a directory"), "{err}");
    // 64 MiB + 1 byte of comment: refused by the bound, not parsed
    let big = dir.join("big.toml");
    let f = std::fs::File::create(&big).unwrap();
    f.set_len(flexdyn::vehicle::input::FILE_LIMIT + 1).unwrap();
    let (code, err) = analyze_limited(&big);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("big.toml") && err.contains("64 MiB limit"),
        "{err}"
    );
    std::fs::remove_file(&big).unwrap();
}
