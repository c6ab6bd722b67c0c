//! `flexdyn gust`: its peaks and RMS values are those of the evaluation
//! path's `gust_peak(..)` and `rms(..)` outputs (a second route to the same
//! numbers: the planner's tuning sweep and output lookup), its critical gust
//! is the sweep's largest magnitude, its files are written, and bad input
//! is a clear error.

use flexdyn::cli::{run_captured, Cli};
use flexdyn::evaluate::{evaluate, Design, Output, Request};
use flexdyn::model::ModelKind;
use serde_json::Value;
use std::path::PathBuf;

const M2: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/maewing2.toml");
const GERI: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/geri.toml");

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

fn value(kind: ModelKind, out: &str) -> f64 {
    let v = flexdyn::load(M2).unwrap();
    let o = Output::parse_list(out).unwrap();
    evaluate(&Design::new(v), &Request::new(kind, o))
        .unwrap()
        .value(0)
        .unwrap()
}

/// On mAEWing2 with a given design velocity: every model's critical peak
/// is the largest `|peak|` of its sweep, and equals `gust_peak(<output>,
/// U=5)` of the evaluation path (which picks the critical H of the same
/// tuning sweep itself), each sweep point equals `gust_peak(<output>,
/// H=..,U=5)`, and the RMS and N0 equal `rms(..)` and `n0(..)`, all to
/// 1e-12 relative (the same kernels by different routes: rounding only).
/// `nz_cg` has direct gust feedthrough, so its N0 is null with a note.
#[test]
fn the_gust_command_agrees_with_the_evaluation_path() {
    let out = cli(&[
        "gust",
        M2,
        "--outputs",
        "nz_cg,q",
        "--u",
        "5",
        "--json",
        "--spectrum",
        "dryden",
        "--sigma",
        "2",
        "--scale",
        "1000",
    ])
    .unwrap();
    let doc: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(doc["gust"]["velocity"], "given");
    assert_eq!(doc["gust"]["h"].as_array().unwrap().len(), 21);
    let models = doc["models"].as_array().unwrap();
    assert_eq!(models.len(), 3);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1e-300);
    for m in models {
        let kind: ModelKind = m["kind"].as_str().unwrap().parse().unwrap();
        for o in m["outputs"].as_array().unwrap() {
            let name = o["output"].as_str().unwrap();
            let sweep = o["one_minus_cosine"].as_array().unwrap();
            let peak = |p: &Value| p["peak"].as_f64().unwrap();
            let largest = sweep.iter().map(|p| peak(p).abs()).fold(0.0, f64::max);
            let crit = peak(&o["critical"]);
            assert_eq!(crit.abs(), largest, "{kind} {name}");
            let want = value(kind, &format!("gust_peak({name},U=5)"));
            assert!(close(crit.abs(), want), "{kind} {name}: {crit} vs {want}");
            for p in sweep.iter().step_by(7) {
                let h = p["h"].as_f64().unwrap();
                let want = value(kind, &format!("gust_peak({name},H={h},U=5)"));
                assert!(close(peak(p).abs(), want), "{kind} {name} H {h}");
            }
            let turb = "spectrum=dryden,sigma=2,L=1000";
            let rms = o["rms"].as_f64().unwrap();
            let want = value(kind, &format!("rms({name},{turb})"));
            assert!(close(rms, want), "{kind} {name}: rms {rms} vs {want}");
            match name {
                "nz_cg" => {
                    assert!(o["n0"].is_null());
                    assert!(o["notes"][0].as_str().unwrap().contains("zero-crossing"));
                }
                _ => {
                    let n0 = o["n0"].as_f64().unwrap();
                    let want = value(kind, &format!("n0({name},{turb})"));
                    assert!(close(n0, want), "{kind} {name}: n0 {n0} vs {want}");
                }
            }
            let psd = o["psd"].as_array().unwrap();
            assert_eq!(psd.len(), doc["omega"].as_array().unwrap().len());
            assert!(psd.iter().all(|p| p.as_f64().unwrap() > 0.0));
        }
    }
}

/// Without `--u` the rule's velocity at the file's altitude (mAEWing2
/// flies at 1,000 ft): `U_ds = U_ref (H/350)^(1/6) / sqrt(sigma)` grows
/// with H and is 55.2 ft/s EAS at 350 ft, 1,000 ft; `--fg` scales it; the
/// text names the rule.
#[test]
fn the_rule_gives_the_velocity_without_u() {
    let out = cli(&[
        "gust",
        M2,
        "--models",
        "elastic",
        "--outputs",
        "q",
        "--json",
    ])
    .unwrap();
    let doc: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(doc["gust"]["velocity"], "14 CFR 25.341(a)");
    let u: Vec<f64> = doc["gust"]["u"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(u.windows(2).all(|w| w[1] > w[0]));
    let rho = doc["density"].as_f64().unwrap();
    let eas = u[20] * (rho / 0.0023769).sqrt();
    assert!(
        (eas - (56.0 - 12.0 * 1000.0 / 15_000.0)).abs() < 0.01,
        "{eas}"
    );
    let half = cli(&[
        "gust",
        M2,
        "--models",
        "elastic",
        "--outputs",
        "q",
        "--fg",
        "0.5",
        "--json",
    ])
    .unwrap();
    let half: Value = serde_json::from_str(&half).unwrap();
    assert!((half["gust"]["u"][20].as_f64().unwrap() / u[20] - 0.5).abs() < 1e-12);
    let text = cli(&["gust", M2, "--models", "elastic", "--outputs", "q"]).unwrap();
    assert!(
        text.contains("14 CFR 25.341(a)") && text.contains("Critical H"),
        "{text}"
    );
}

/// `--csv` has one row per model, output and H; `--plot` writes the
/// envelope, critical-gust, sweep and PSD charts of every output.
#[test]
fn csv_and_charts_are_written() {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("gust_command");
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let csv = d.join("g.csv");
    let plots = d.join("plots");
    cli(&[
        "gust",
        M2,
        "--outputs",
        "nz_cg,q",
        "--u",
        "3ft/s",
        "--h",
        "30ft..300ft",
        "--points",
        "4",
        "--csv",
        csv.to_str().unwrap(),
        "--plot",
        plots.to_str().unwrap(),
    ])
    .unwrap();
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("model,output,unit,h,u,peak,t_peak,rms,n0"));
    assert_eq!(text.lines().count(), 1 + 3 * 2 * 4);
    for o in ["nz_cg", "q"] {
        for c in ["envelope", "gusts", "sweep", "psd"] {
            let f = plots.join(format!("{c}_{o}.svg"));
            let svg = std::fs::read_to_string(&f).unwrap_or_else(|_| panic!("{}", f.display()));
            assert!(
                svg.starts_with("<svg") && svg.contains("</svg>"),
                "{}",
                f.display()
            );
        }
    }
}

/// Bad input names the option and what was expected; an unstable flight
/// condition (Geri without profile drag: a slightly unstable phugoid)
/// reports the RMS as undefined with the pole, never a number; a file that
/// gives a density needs `--u`.
#[test]
fn bad_gust_input_is_a_clear_error() {
    let e = err(&["gust", M2, "--u", "5", "--h", "-30"]);
    assert!(e.contains("--h") && e.contains("positive length"), "{e}");
    let e = err(&["gust", M2, "--u", "5", "--scale", "0"]);
    assert!(e.contains("--scale") && e.contains("positive"), "{e}");
    let e = err(&["gust", M2, "--u", "5", "--outputs", "lift"]);
    assert!(e.contains("unknown output `lift`"), "{e}");
    let e = err(&["gust", M2, "--u", "500"]);
    assert!(e.contains("U:") && e.contains("flight speed"), "{e}");
    let e = err(&["gust", M2, "--u", "5", "--spectrum", "kaimal"]);
    assert!(e.contains("--spectrum") && e.contains("dryden"), "{e}");
    let e = err(&["gust", M2, "--u", "5", "--altitude", "30km"]);
    assert!(
        e.contains("--altitude") && e.contains("unknown unit"),
        "{e}"
    );
    let e = err(&["gust", M2, "--u", "5", "--altitude", "100000ft"]);
    assert!(e.contains("altitude") && e.contains("ISA"), "{e}");
    let e = err(&["gust", M2, "--u", "5", "--h", "30..10"]);
    assert!(e.contains("FROM < TO"), "{e}");
    let e = err(&["gust", GERI, "--outputs", "q"]);
    assert!(
        e.contains("density") && e.contains("design gust velocity"),
        "{e}"
    );
    let out = cli(&[
        "gust",
        GERI,
        "--models",
        "elastic",
        "--outputs",
        "q",
        "--u",
        "1",
        "--json",
    ])
    .unwrap();
    let doc: Value = serde_json::from_str(&out).unwrap();
    let o = &doc["models"][0]["outputs"][0];
    assert_eq!(doc["models"][0]["stable"], false);
    assert!(o["rms"].is_null() && o["n0"].is_null() && o["psd"].is_null());
    assert!(o["notes"][0].as_str().unwrap().contains("unstable"), "{o}");
    assert!(o["critical"]["peak"].as_f64().unwrap().is_finite());
}
