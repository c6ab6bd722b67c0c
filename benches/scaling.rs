//! Cost against model size (issue 12): deterministic random aircraft
//! (`flexdyn::testing::random_aircraft`, seed 1) with 3, 10, 25, 50 and 100
//! modes (10 to 204 states) and five workloads:
//!
//! - `analysis`: assemble the fully elastic model, eigen-decompose (right and
//!   left vectors), identify the modes;
//! - `eigen`: one per-speed decomposition (`linalg::eigen` of the assembled
//!   `A`), what a sweep does at every speed;
//! - `sweep`: `analysis::flutter::flutter`, 30-160 kt by 2 kt (66 grid
//!   speeds, plus the tracker's bisections and the crossings' refinement);
//! - `point_gradient`: `flutter::point_gradient` at the first destabilizing
//!   flutter point of that sweep (all parameters; reverse pass,
//!   `model::adjoint`); `value_only/N`, the same call without derivatives
//!   (one f64 point evaluation: assemble, eigen-decompose, identify, the
//!   crossing's value); up to 25 modes `forward/N`, the same gradient by
//!   forward dual blocks only (`Derivatives::ForwardJacobian`);
//! - `sea_jacobian`: `sensitivity::jacobian` of `short_period.wn` of the SEA
//!   model w.r.t. all parameters (reverse pass), and up to 25 modes
//!   `forward/N` by forward dual blocks only (at 100 modes that took about
//!   a minute per call, issue 12).
//! - `residue_jacobian`: two residue magnitudes of the elastic model w.r.t.
//!   all parameters at 25 and 100 modes (reverse pass), `forward/25` by
//!   forward dual blocks, `value_only/N` the values alone.
//!
//! `cargo bench --bench scaling -- --warm-up-time 1 --measurement-time 4`
//! (one workload: append e.g. `analysis/`). The README chart is drawn from
//! the medians criterion writes to `target/criterion/` by
//! `cargo run --release --example scaling_chart`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use flexdyn::analysis::flutter::{flutter, Direction, PointKind, SweepOptions};
use flexdyn::analysis::modes;
use flexdyn::evaluate::sensitivity::{self, point_gradient, point_gradient_with};
use flexdyn::evaluate::{evaluate, Derivatives, Design, Output, Request};
use flexdyn::model::{assemble, ModelKind};
use flexdyn::testing::{random_aircraft, SCALING_SIZES};
use std::hint::black_box;

fn benches(c: &mut Criterion) {
    let aircraft: Vec<_> = SCALING_SIZES
        .iter()
        .map(|&n| {
            (
                n,
                random_aircraft(n, 1).expect("generated aircraft is valid"),
            )
        })
        .collect();

    let mut g = c.benchmark_group("analysis");
    for (n, v) in &aircraft {
        g.bench_with_input(BenchmarkId::from_parameter(n), v, |b, v| {
            b.iter(|| {
                let m = assemble(black_box(v), ModelKind::Elastic).expect("model");
                modes(&m).expect("eigen")
            })
        });
    }
    g.finish();

    let mut g = c.benchmark_group("eigen");
    for (n, v) in &aircraft {
        let a = assemble(v, ModelKind::Elastic).expect("model").a;
        g.bench_with_input(BenchmarkId::from_parameter(n), &a, |b, a| {
            b.iter(|| flexdyn::linalg::eigen(black_box(a)).expect("eigen"))
        });
    }
    g.finish();

    let mut g = c.benchmark_group("sweep");
    g.sample_size(10);
    let mut points = Vec::new();
    for (n, v) in &aircraft {
        let kt = v.units.speed_per_kt();
        let opts = SweepOptions::new(30.0 * kt, 160.0 * kt, 2.0 * kt);
        g.bench_with_input(BenchmarkId::from_parameter(n), v, |b, v| {
            b.iter(|| {
                flutter(black_box(v), ModelKind::Elastic, &opts, &mut |_, _| {}).expect("sweep")
            })
        });
        let s = flutter(v, ModelKind::Elastic, &opts, &mut |_, _| {}).expect("sweep");
        let p = s
            .points
            .iter()
            .find(|p| p.kind == PointKind::Flutter && p.direction == Direction::Destabilizing)
            .expect("the random aircraft flutter in 30-160 kt")
            .clone();
        points.push((*n, v, p));
    }
    g.finish();

    let mut g = c.benchmark_group("point_gradient");
    g.sample_size(10);
    for (n, v, p) in &points {
        g.bench_with_input(BenchmarkId::from_parameter(n), p, |b, p| {
            b.iter(|| point_gradient(black_box(v), ModelKind::Elastic, p).expect("gradient"))
        });
    }
    // the f64 point evaluation alone (assemble, eigen-decompose, identify,
    // the crossing's value) and the same gradient by forward dual blocks
    // only (the path before the reverse pass; up to 25 modes)
    for (n, v, p) in &points {
        g.bench_with_input(BenchmarkId::new("value_only", n), p, |b, p| {
            b.iter(|| {
                point_gradient_with(black_box(v), ModelKind::Elastic, p, Derivatives::None)
                    .expect("value")
            })
        });
    }
    for (n, v, p) in points.iter().filter(|(n, _, _)| *n <= 25) {
        g.bench_with_input(BenchmarkId::new("forward", n), p, |b, p| {
            b.iter(|| {
                point_gradient_with(
                    black_box(v),
                    ModelKind::Elastic,
                    p,
                    Derivatives::ForwardJacobian,
                )
                .expect("gradient")
            })
        });
    }
    g.finish();

    let mut g = c.benchmark_group("sea_jacobian");
    g.sample_size(10);
    let out = vec!["short_period.wn".to_string()];
    for (n, v) in &aircraft {
        g.bench_with_input(BenchmarkId::from_parameter(n), v, |b, v| {
            b.iter(|| {
                sensitivity::jacobian(black_box(v), ModelKind::Sea, &out, None).expect("jacobian")
            })
        });
    }
    // forward dual blocks only (before the reverse pass), up to 25 modes
    for (n, v) in aircraft.iter().filter(|(n, _)| *n <= 25) {
        let d = Design::all_parameters(v.clone());
        let req = Request::new(
            ModelKind::Sea,
            Output::parse_list("short_period.wn").expect("output"),
        )
        .forward_jacobian();
        g.bench_with_input(BenchmarkId::new("forward", n), &d, |b, d| {
            b.iter(|| evaluate(black_box(d), &req).expect("jacobian"))
        });
    }
    g.finish();

    // residue magnitudes (paper Eq. 46) of the elastic model w.r.t. all
    // parameters: reverse pass (projector_form_cotangent), and at 25 modes
    // the forward dual blocks (eigenpairs lifted per block)
    let mut g = c.benchmark_group("residue_jacobian");
    g.sample_size(10);
    let out = Output::parse_list(
        "residue(q_cb,delta_1,short_period), residue(alpha,delta_4,aeroelastic_1)",
    )
    .expect("outputs");
    for (n, v) in aircraft.iter().filter(|(n, _)| *n >= 25) {
        let d = Design::all_parameters(v.clone());
        let req = Request::new(ModelKind::Elastic, out.clone()).jacobian();
        g.bench_with_input(BenchmarkId::from_parameter(n), &d, |b, d| {
            b.iter(|| evaluate(black_box(d), &req).expect("jacobian"))
        });
    }
    for (n, v) in aircraft.iter().filter(|(n, _)| *n == 25) {
        let d = Design::all_parameters(v.clone());
        let req = Request::new(ModelKind::Elastic, out.clone()).forward_jacobian();
        g.bench_with_input(BenchmarkId::new("forward", n), &d, |b, d| {
            b.iter(|| evaluate(black_box(d), &req).expect("jacobian"))
        });
    }
    for (n, v) in aircraft.iter().filter(|(n, _)| *n >= 25) {
        let d = Design::all_parameters(v.clone());
        let req = Request::new(ModelKind::Elastic, out.clone());
        g.bench_with_input(BenchmarkId::new("value_only", n), &d, |b, d| {
            b.iter(|| evaluate(black_box(d), &req).expect("values"))
        });
    }
    g.finish();
}

criterion_group!(scaling, benches);
criterion_main!(scaling);
