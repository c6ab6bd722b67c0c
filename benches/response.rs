//! Issue 5 benchmarks, mAEWing2: impulse residues for all modes x 4 flaps,
//! a 10 s step response at 1 ms (exact ZOH), and the theta/delta_4
//! transfer function. Run: `cargo bench --bench response`.
use criterion::{criterion_group, criterion_main, Criterion};
use flexdyn::analysis::{modes, residues, response, transfer_function};
use flexdyn::model::{assemble, ModelKind};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let v = flexdyn::load("studies/maewing2_calibrated.toml").expect("file");
    let m = assemble(&v, ModelKind::Elastic).expect("model");
    let flaps: Vec<String> = (2..=5).map(|k| format!("delta_{k}")).collect();
    c.bench_function("maewing2 residues: 5 modes x 4 flaps (incl. eigen)", |b| {
        b.iter(|| {
            let modal = modes(black_box(&m)).expect("eigen");
            residues(&m, &modal, "q_cb", &flaps).expect("residues")
        })
    });
    c.bench_function(
        "maewing2 step response 10 s at 1 ms (10001 steps, all outputs)",
        |b| {
            b.iter(|| response::step(black_box(&m), "delta_4", -0.01745, 10.0, 1e-3).expect("step"))
        },
    );
    let r = assemble(&v, ModelKind::Rigid).expect("model");
    c.bench_function(
        "maewing2 rigid theta/delta_4 transfer function (zeros, gain)",
        |b| b.iter(|| transfer_function(black_box(&r), "theta", "delta_4").expect("tf")),
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
