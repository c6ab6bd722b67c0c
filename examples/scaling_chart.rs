//! Draws the README's performance charts from the medians criterion wrote
//! to `target/criterion/` (run the benches first):
//!
//! - `docs/figures/scaling.svg`: `cargo bench --bench scaling` (analysis,
//!   per-speed eigen-decomposition, 66-speed sweep on the grid and by
//!   continuation, flutter point gradient, SEA and residue Jacobians against
//!   the number of states of the random aircraft);
//! - `docs/figures/eigen_kernels.svg`: `cargo bench --bench eigen` (the
//!   small-matrix kernel and faer's `evd_real` against size: the crossover).
//!
//! If `target/numpy_eig.json` exists (written by `benches/numpy_eig.py
//! MATRICES target/numpy_eig.json`), NumPy's `eig` + `inv` (LAPACK dgeev and
//! the left vectors, one BLAS thread) on the same matrices is drawn beside
//! the per-speed decomposition.
//!
//! `cargo run --release --example scaling_chart` (prints the medians, µs).

use flexdyn::report::plot::{line_chart, write_svg, Axes, Series};
use std::path::Path;

/// Median of one criterion benchmark, µs (`None` if it was not run).
fn median_us(dir: &Path) -> Option<f64> {
    let text = std::fs::read_to_string(dir.join("new/estimates.json")).ok()?;
    let doc: serde_json::Value = serde_json::from_str(&text).ok()?;
    Some(doc["median"]["point_estimate"].as_f64()? / 1e3)
}

/// `(x, median)` for every `id` under `criterion/group` that was measured.
fn series(root: &Path, group: &str, ids: &[(String, f64)], label: &str) -> Option<Series> {
    let (x, y): (Vec<f64>, Vec<f64>) = ids
        .iter()
        .filter_map(|(id, x)| Some((*x, median_us(&root.join(group).join(id))?)))
        .unzip();
    for (x, y) in x.iter().zip(&y) {
        println!("{group:>16} {x:>5} states: {y:12.1} us");
    }
    (!x.is_empty()).then(|| Series::new(label, x, y))
}

/// NumPy's `eig` + `inv` medians from `benches/numpy_eig.py` (`None` if
/// the file is absent or not what that script writes).
fn numpy_series(path: &Path) -> Option<Series> {
    let doc: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()?;
    let column = |key: &str| -> Option<Vec<f64>> {
        doc[key].as_array()?.iter().map(|v| v.as_f64()).collect()
    };
    let mut points: Vec<(f64, f64)> = column("states")?
        .into_iter()
        .zip(column("eig_inv_us")?)
        .collect();
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (x, y): (Vec<f64>, Vec<f64>) = points.into_iter().unzip();
    for (x, y) in x.iter().zip(&y) {
        println!("{:>16} {x:>5} states: {y:12.1} us", "numpy eig+inv");
    }
    let version = doc["numpy"].as_str().unwrap_or("?");
    (x.len() == y.len() && !x.is_empty()).then(|| {
        Series::new(
            format!("NumPy {version} eig + inv (LAPACK, 1 thread)"),
            x,
            y,
        )
    })
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/criterion");
    let out = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/figures");
    // random aircraft with n modes: 4 rigid + 2 n elastic states
    let by_modes: Vec<(String, f64)> = flexdyn::testing::SCALING_SIZES
        .iter()
        .map(|&n| (n.to_string(), (2 * n + 4) as f64))
        .collect();
    let workloads = [
        ("analysis", "analysis (assemble, eigen, identify)"),
        ("eigen", "one eigen-decomposition"),
        ("sweep", "flutter sweep 30-160 kt, 2 kt grid"),
        ("sweep/continuation", "the same sweep by continuation"),
        ("point_gradient", "flutter point gradient, all parameters"),
        ("sea_jacobian", "SEA Jacobian, all parameters"),
        ("residue_jacobian", "two residues' Jacobian, all parameters"),
    ];
    let mut s: Vec<Series> = workloads
        .iter()
        .filter_map(|(g, label)| series(&root, g, &by_modes, label))
        .collect();
    if let Some(numpy) = numpy_series(&root.join("../numpy_eig.json")) {
        s.push(numpy);
    }
    if s.is_empty() {
        return Err(
            "no scaling medians under target/criterion: run `cargo bench --bench scaling`".into(),
        );
    }
    let axes = Axes::new(
        "Cost against model size (random aircraft, 2-core machine)",
        "states",
        "median time [µs]",
    )
    .log_x()
    .log_y();
    write_svg(out.join("scaling.svg"), &line_chart(&axes, &s)?)?;
    println!("wrote docs/figures/scaling.svg");

    let sizes: Vec<(String, f64)> = [3usize, 10, 15, 25, 35, 50, 75, 100]
        .iter()
        .map(|&n| ((2 * n + 4).to_string(), (2 * n + 4) as f64))
        .collect();
    let k: Vec<Series> = [
        ("small", "flexdyn small-matrix kernel"),
        ("faer", "faer 0.24 evd_real"),
    ]
    .iter()
    .filter_map(|(id, label)| series(&root, &format!("kernel/{id}"), &sizes, label))
    .collect();
    if !k.is_empty() {
        let axes = Axes::new(
            "Eigen-decomposition with left and right vectors",
            "states",
            "median time [µs]",
        )
        .log_x()
        .log_y();
        write_svg(out.join("eigen_kernels.svg"), &line_chart(&axes, &k)?)?;
        println!("wrote docs/figures/eigen_kernels.svg");
    }
    Ok(())
}
