//! Writes the state matrices the benchmarks decompose, as JSON, for the
//! NumPy comparison (`benches/numpy_eig.py`, README "Performance"):
//! mAEWing2's rigid, fully elastic and SEA `A` (the "full analysis") and
//! the fully elastic `A` of the random aircraft (`flexdyn::testing`, seed 1)
//! with 3, 10, 25, 50 and 100 modes.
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
    let mut random = serde_json::Map::new();
    for n in flexdyn::testing::SCALING_SIZES {
        let v = flexdyn::testing::random_aircraft(n, 1)?;
        random.insert(
            n.to_string(),
            json!(rows(&assemble(&v, ModelKind::Elastic)?.a)),
        );
    }
    let doc = json!({"maewing2": maewing2, "random_elastic": random});
    std::fs::write(&path, serde_json::to_string(&doc)?)?;
    println!("wrote {path}");
    Ok(())
}
