//! The flutter sweep of an aircraft file with the predictor-matched tracker
//! and with the eigenvector-correlation tracker (`TrackOptions::predictor`
//! off), back to back in one process: tracked speeds, bisections, crossings
//! (and whether they agree to 1e-6 kt) and wall time of each, elastic model,
//! the `flexdyn flutter` defaults (30-160 kt by 0.5 kt) unless given.
//!
//! `cargo run --release --example sweep_compare -- FILE [FROM TO STEP]`

use flexdyn::analysis::flutter::{flutter, SweepOptions};
use flexdyn::model::ModelKind;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(file) = args.first() else {
        return Err("usage: sweep_compare FILE [FROM TO STEP] (kt)".into());
    };
    let num = |k: usize, d: f64| -> Result<f64, Box<dyn std::error::Error>> {
        Ok(args.get(k).map(|s| s.parse()).transpose()?.unwrap_or(d))
    };
    let (from, to, step) = (num(1, 30.0)?, num(2, 160.0)?, num(3, 0.5)?);
    let v = flexdyn::load(file)?;
    let kt = v.units.speed_per_kt();
    let mut opts = SweepOptions::new(from * kt, to * kt, step * kt);
    opts.tol = 1e-7 * kt; // as `flexdyn flutter`
    let mut results = Vec::new();
    for predictor in [false, true] {
        opts.track.predictor = predictor;
        let t = Instant::now();
        let s = flutter(&v, ModelKind::Elastic, &opts, &mut |_, _| {})?;
        let dt = t.elapsed().as_secs_f64();
        println!(
            "{:<12} {:>6} tracked speeds, {:>5} bisections, {:>3} crossings, tracking {:?}, {:.3} s",
            if predictor { "predictor" } else { "correlation" },
            s.speeds.len(),
            s.refinements,
            s.points.len(),
            s.tracking,
            dt
        );
        results.push(s);
    }
    let (a, b) = (&results[1], &results[0]);
    let same = a.points.len() == b.points.len()
        && a.points.iter().zip(&b.points).all(|(p, q)| {
            p.branch == q.branch && p.kind == q.kind && (p.speed - q.speed).abs() < 1e-6 * kt
        });
    println!("same crossings (branch, kind, speed to 1e-6 kt): {same}");
    Ok(())
}
