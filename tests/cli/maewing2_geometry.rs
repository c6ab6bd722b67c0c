//! mAEWing2's geometry from the NASTRAN aerodynamic cards
//! (`studies/maewing2.toml`, `derivatives = "tables"`): the paper's models
//! are untouched by it, the lattice's lift slope is within 10 % of Table
//! B's, the minimum-drag trim has drag above the profile drag and no
//! bang-bang schedule, the uniform-flap baseline costs at least as much,
//! and bad geometry names the field.

use flexdyn::cli::{run_captured, Cli};
use flexdyn::model::{assemble, ModelKind};
use serde_json::Value;

const M2: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/maewing2.toml");

fn cli(args: &[&str]) -> Result<String, String> {
    let argv = std::iter::once("flexdyn").chain(args.iter().copied());
    let cli = <Cli as clap::Parser>::try_parse_from(argv).map_err(|e| e.to_string())?;
    let (r, out) = run_captured(cli);
    r.map(|_| out).map_err(|e| e.to_string())
}

fn text() -> String {
    std::fs::read_to_string(M2).unwrap()
}

/// The file without its `[geometry]` section and flap tables.
fn without_geometry() -> String {
    let t = text();
    let i = t
        .find("\n# Planform and flap layout")
        .expect("geometry block");
    t[..i].to_string()
}

/// Every model of the shipped file equals that of the file without its
/// geometry, bit for bit (A, B, C, D), and the registry keeps its 94
/// parameters: the geometry reaches no model with `derivatives = "tables"`.
#[test]
fn the_geometry_leaves_the_paper_models_unchanged() {
    let with = flexdyn::load(M2).unwrap();
    let bare = flexdyn::parse("bare.toml", &without_geometry(), None).unwrap();
    assert!(with.geometry.is_some() && bare.geometry.is_none());
    for k in ModelKind::ALL {
        let (a, b) = (assemble(&with, k).unwrap(), assemble(&bare, k).unwrap());
        assert_eq!((a.a, a.b, a.c, a.d), (b.a, b.b, b.c, b.d), "{k}");
    }
    assert_eq!(with.params().len(), 94);
    assert_eq!(with.params().len(), bare.params().len());
}

/// `flexdyn aero --json`: the lattice's lift-curve slope within 10 % of
/// the paper's 4.61 (measured -1.2 %), the three inboard outer-wing flaps'
/// lift within 5 % of Table B, and a note that the modes have no shapes.
#[test]
fn the_lattice_is_close_to_table_b() {
    let doc: Value = serde_json::from_str(&cli(&["aero", M2, "--json"]).unwrap()).unwrap();
    let cla = doc["rigid"]["CL_alpha"].as_f64().unwrap();
    assert!((cla / 4.61 - 1.0).abs() < 0.10, "{cla}");
    for (k, table) in [(1, 0.48), (2, 0.41), (3, 0.37)] {
        let cl = doc["controls"][k]["CL"].as_f64().unwrap();
        assert!((cl / table - 1.0).abs() < 0.05, "delta_{}: {cl}", k + 1);
    }
    assert!(doc["note"].as_str().unwrap().contains("no shapes"));
    assert!(doc["modes"].as_array().unwrap().is_empty());
}

/// `flexdyn trim studies/maewing2.toml --speeds 50kt..100kt --points 6
/// --model sea --json`: every point optimal, drag above the profile drag
/// `CD_0 = 0.023` at every speed, lift = weight (recomputed here from
/// the ISA density at 1,000 ft, 1e-9) and `CM = 0` (1e-12), at most two
/// flaps on a +-30 deg limit at any speed and none at most speeds; and the
/// uniform-flap baseline (one common deflection) costs at least the
/// optimum's drag.
#[test]
fn the_trim_schedule_is_a_flight_schedule() {
    let out = cli(&[
        "trim",
        M2,
        "--speeds",
        "50kt..100kt",
        "--points",
        "6",
        "--model",
        "sea",
        "--json",
    ])
    .unwrap();
    let doc: Value = serde_json::from_str(&out).unwrap();
    let pts = doc["points"].as_array().unwrap();
    assert_eq!(pts.len(), 6);
    let v = flexdyn::load(M2).unwrap();
    let rho = v.density();
    let limit = 30f64.to_radians();
    let mut speeds_with_a_limit = 0;
    for p in pts {
        assert_eq!(p["status"], "optimal", "{p}");
        let cd = p["CD"].as_f64().unwrap();
        assert!(cd > 0.023, "{p}");
        let v_fps = p["speed"].as_f64().unwrap() * 1852.0 / 3600.0 / 0.3048;
        let cl_target = 37.48 / (0.5 * rho * v_fps * v_fps * 18.38);
        assert!((p["CL"].as_f64().unwrap() / cl_target - 1.0).abs() < 1e-9);
        assert!(p["CM"].as_f64().unwrap().abs() < 1e-12);
        let on_limit = p["deflections"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|d| (d["value"].as_f64().unwrap().abs() - limit).abs() < 1e-6)
            .count();
        assert!(on_limit <= 2, "{p}");
        speeds_with_a_limit += (on_limit > 0) as usize;
        let speed = v_fps;
        let drag = flexdyn::trim::DragModel::of(&v).unwrap().map(|(d, _)| d);
        let u = flexdyn::trim::uniform_trim(&v, ModelKind::Sea, drag.as_ref(), speed)
            .unwrap()
            .expect("a common deflection trims");
        assert!(
            u.cd >= cd - 1e-12,
            "uniform {} below the optimum {cd}",
            u.cd
        );
    }
    assert!(
        speeds_with_a_limit <= 2,
        "{speeds_with_a_limit} speeds on a limit"
    );
}

/// Overlapping flaps, a flap outside the span and reversed limits are
/// errors naming the field.
#[test]
fn bad_geometry_names_the_field() {
    let t = text();
    for (from, to, field) in [
        ("y_in = 2.0833333", "y_in = 1.9", "geometry.flaps[1].y_in"),
        ("y_out = 6.9975", "y_out = 7.5", "geometry.flaps[4].y_out"),
        ("min_deg = -30.0", "min_deg = 35.0", "controls[0].min_deg"),
    ] {
        let bad = t.replacen(from, to, 1);
        assert_ne!(bad, t, "fixture {from}");
        let e = flexdyn::parse("bad.toml", &bad, None)
            .unwrap_err()
            .to_string();
        assert!(e.contains(field), "{to}: {e}");
    }
}
