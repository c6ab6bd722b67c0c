//! Flutter benchmarks on mAEWing2: the 30-120 kt sweep with mode tracking
//! (1001 speeds; with the default predictor-matched tracker and with the
//! eigenvector-correlation tracker, `TrackOptions::predictor` off; and by
//! continuation from the same 0.09 kt first step, `Method::Continuation`,
//! with the same crossings), and the BFF point with its full parameter
//! gradient.
//!
//! `cargo bench --bench flutter -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, criterion_main, Criterion};
use flexdyn::analysis::flutter::{flutter, resolve, Direction, Method, PointKind, SweepOptions};
use flexdyn::evaluate::sensitivity::point_gradient;
use flexdyn::model::ModelKind;
use std::hint::black_box;

fn benches(c: &mut Criterion) {
    let v = flexdyn::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/maewing2.toml"
    ))
    .expect("mAEWing2 loads");
    let kt = v.units.speed_per_kt();
    let opts = SweepOptions::new(30.0 * kt, 120.0 * kt, 0.09 * kt); // 1001 speeds
    c.bench_function(
        "maewing2 sweep 30-120 kt, 1001 speeds, tracking + crossings",
        |b| {
            b.iter(|| {
                flutter(black_box(&v), ModelKind::Elastic, &opts, &mut |_, _| {}).expect("sweep")
            })
        },
    );
    let mut corr = opts;
    corr.track.predictor = false;
    c.bench_function(
        "maewing2 sweep 30-120 kt, 1001 speeds, correlation tracker",
        |b| {
            b.iter(|| {
                flutter(black_box(&v), ModelKind::Elastic, &corr, &mut |_, _| {}).expect("sweep")
            })
        },
    );
    let mut cont = opts;
    cont.method = Method::Continuation;
    c.bench_function(
        "maewing2 sweep 30-120 kt by continuation from 0.09 kt, tracking + crossings",
        |b| {
            b.iter(|| {
                flutter(black_box(&v), ModelKind::Elastic, &cont, &mut |_, _| {}).expect("sweep")
            })
        },
    );
    let s = flutter(&v, ModelKind::Elastic, &opts, &mut |_, _| {}).expect("sweep");
    let bff = s
        .points
        .iter()
        .find(|p| p.kind == PointKind::Flutter && p.direction == Direction::Destabilizing)
        .expect("BFF")
        .clone();
    c.bench_function("maewing2 BFF re-solve + full gradient", |b| {
        b.iter(|| {
            let p = resolve(black_box(&v), ModelKind::Elastic, &bff, 1e-9).expect("resolve");
            point_gradient(&v, ModelKind::Elastic, &p).expect("gradient")
        })
    });
    c.bench_function("maewing2 BFF gradient only", |b| {
        b.iter(|| point_gradient(black_box(&v), ModelKind::Elastic, &bff).expect("gradient"))
    });
}

/// Geri six-DOF (20 states in the sweep: the altitude integrator is
/// left out), 15-40 m/s in 1001 speeds.
fn six_dof(c: &mut Criterion) {
    let v = flexdyn::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/geri_6dof.toml"
    ))
    .expect("Geri six-DOF loads");
    let mps = 1.0 / 0.3048;
    let opts = SweepOptions::new(15.0 * mps, 40.0 * mps, 0.025 * mps); // 1001 speeds
    c.bench_function(
        "geri six-DOF sweep 15-40 m/s, 1001 speeds, tracking + crossings",
        |b| {
            b.iter(|| {
                flutter(black_box(&v), ModelKind::Elastic, &opts, &mut |_, _| {}).expect("sweep")
            })
        },
    );
}

criterion_group!(flutter_benches, benches, six_dof);
criterion_main!(flutter_benches);
