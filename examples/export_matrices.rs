//! Writes the state matrices the benchmarks decompose, as JSON, for the
//! NumPy comparison (`benches/numpy_eig.py`, README "Performance"):
//! mAEWing2's rigid, fully elastic and SEA `A` (the "full analysis") and
//! the fully elastic `A` of the random aircraft (`flexdyn::testing`, seed 1)
//! with 3, 10, 25, 50 and 100 modes; Geri's six-DOF rigid, elastic and SEA
//! `A` and the 1001 elastic sweep matrices (15-40 m/s, 20 states).
//!
//! `cargo run --release --example export_matrices -- /tmp/flexdyn-matrices.json`

use flexdyn::model::{assemble, ModelKind};
use serde_json::json;

fn rows(a: &nalgebra::DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..a.nrows())
        .map(|i| a.row(i).iter().copied().collect())
        .collect()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "flexdyn-matrices.json".into());
    let v = flexdyn::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/maewing2.toml"
    ))?;
    let mut maewing2 = serde_json::Map::new();
    for kind in [ModelKind::Rigid, ModelKind::Elastic, ModelKind::Sea] {
        maewing2.insert(kind.name().to_string(), json!(rows(&assemble(&v, kind)?.a)));
    }
    // Geri six-DOF: the three models, and the 1001 sweep matrices of the
    // elastic model without the altitude integrator (15-40 m/s)
    let g = flexdyn::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/geri_6dof.toml"
    ))?;
    let mut geri = serde_json::Map::new();
    for kind in [ModelKind::Rigid, ModelKind::Elastic, ModelKind::Sea] {
        geri.insert(kind.name().to_string(), json!(rows(&assemble(&g, kind)?.a)));
    }
    let mut sweep_v = g.clone();
    sweep_v.drop_neutral_states();
    let mps = 1.0 / 0.3048;
    let sweep: Vec<_> = (0..1001)
        .map(|k| {
            let speed = (15.0 + 0.025 * k as f64) * mps;
            assemble(&sweep_v.at_speed(speed), ModelKind::Elastic).map(|m| rows(&m.a))
        })
        .collect::<Result<_, _>>()?;
    let mut random = serde_json::Map::new();
    for n in flexdyn::testing::SCALING_SIZES {
        let v = flexdyn::testing::random_aircraft(n, 1)?;
        random.insert(
            n.to_string(),
            json!(rows(&assemble(&v, ModelKind::Elastic)?.a)),
        );
    }
    let doc = json!({
        "maewing2": maewing2,
        "geri_6dof": geri,
        "geri_6dof_sweep": sweep,
        "random_elastic": random
    });
    std::fs::write(&path, serde_json::to_string(&doc)?)?;
    println!("wrote {path}");
    Ok(())
}
