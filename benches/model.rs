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
    let np = v.params().len();
    c.bench_function(
        "maewing2 elastic: assemble in DualDVec64 (all parameters seeded)",
        |b| {
            b.iter(|| {
                let vd: flexdyn::Vehicle<num_dual::DualDVec64> =
                    v.lift(&mut |k, _, x| num_dual::DualDVec64::from_re(x).derivative(np, k));
                assemble(black_box(&vd), ModelKind::Elastic).expect("model")
            })
        },
    );
    let outputs: Vec<String> = [
        "phugoid",
        "short_period",
        "aeroelastic_1",
        "aeroelastic_2",
        "aeroelastic_3",
    ]
    .iter()
    .flat_map(|m| [format!("{m}.wn"), format!("{m}.zeta")])
    .collect();
    c.bench_function(
        "maewing2 elastic: exact Jacobian, 10 pole outputs x 89 params",
        |b| {
            b.iter(|| {
                flexdyn::analysis::sensitivity::jacobian(
                    black_box(&v),
                    ModelKind::Elastic,
                    &outputs,
                    None,
                )
                .expect("jacobian")
            })
        },
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
