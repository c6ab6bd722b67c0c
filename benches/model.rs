//! Assemble + eigen-decompose the mAEWing2 fully elastic model (10 states).
//! Run: `cargo bench --bench model`.
use criterion::{criterion_group, criterion_main, Criterion};
use flexdyn::analysis::modes;
use flexdyn::model::{assemble, ModelKind};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let v = flexdyn::vehicle::load("studies/maewing2.toml").expect("mAEWing2 file");
    c.bench_function("maewing2 elastic: assemble", |b| {
        b.iter(|| assemble(black_box(&v), ModelKind::Elastic).expect("model"))
    });
    c.bench_function("maewing2 elastic: assemble + eigen + identify", |b| {
        b.iter(|| {
            let m = assemble(black_box(&v), ModelKind::Elastic).expect("model");
            modes(&m).expect("eigen")
        })
    });
    c.bench_function("maewing2 sea: assemble (residualize) + eigen", |b| {
        b.iter(|| {
            let m = assemble(black_box(&v), ModelKind::Sea).expect("model");
            modes(&m).expect("eigen")
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
