//! Issue 14 benchmarks: minimum-drag trim schedules end to end (6 speeds,
//! SEA model, with the rigid-schedule comparison at every speed), for Geri
//! (geometry: the aero layer's induced-drag form is derived once per
//! schedule, inside the timing) and mAEWing2 (tables, an LP); one SEA trim
//! point alone; and the flap blend of mAEWing2 (4 flaps, 180 + 42 cone
//! programs, residues included). Run: `cargo bench --bench trim`.
use criterion::{criterion_group, criterion_main, Criterion};
use flexdyn::model::ModelKind;
use flexdyn::trim::{schedule, trim_point, DragModel};
use flexdyn::vehicle::units::FPS_PER_KT;
use std::hint::black_box;

fn speeds(a: f64, b: f64) -> Vec<f64> {
    (0..6)
        .map(|k| (a + (b - a) * k as f64 / 5.0) * FPS_PER_KT)
        .collect()
}

fn bench(c: &mut Criterion) {
    let geri = flexdyn::load("studies/geri.toml").expect("file");
    let m2 = flexdyn::load("studies/maewing2.toml").expect("file");
    c.bench_function(
        "geri trim schedule: 6 speeds, SEA + rigid comparison, incl. aero layer",
        |b| {
            b.iter(|| {
                schedule(black_box(&geri), ModelKind::Sea, &speeds(30.0, 60.0)).expect("trim")
            })
        },
    );
    c.bench_function(
        "maewing2 trim schedule: 6 speeds, SEA + rigid comparison (LP)",
        |b| {
            b.iter(|| schedule(black_box(&m2), ModelKind::Sea, &speeds(50.0, 100.0)).expect("trim"))
        },
    );
    let d = DragModel::of(&geri).expect("aero").map(|x| x.0);
    c.bench_function(
        "geri one SEA trim point (QP + polish, drag form given)",
        |b| {
            b.iter(|| {
                trim_point(
                    black_box(&geri),
                    ModelKind::Sea,
                    d.as_ref(),
                    45.0 * FPS_PER_KT,
                )
                .expect("trim")
            })
        },
    );
}

fn blend(c: &mut Criterion) {
    use flexdyn::trim::blend::{optimal_blend, BlendData};
    let v = flexdyn::load("studies/maewing2_calibrated.toml").expect("file");
    let m = flexdyn::model::assemble(&v, ModelKind::Elastic).expect("model");
    let flaps: Vec<String> = (2..=5).map(|k| format!("delta_{k}")).collect();
    c.bench_function(
        "maewing2 flap blend: residues + SOCP phase search (4 flaps)",
        |b| {
            b.iter(|| {
                let d = BlendData::of(
                    black_box(&m),
                    "q_cb",
                    &flaps,
                    "short_period",
                    "aeroelastic_1",
                )
                .expect("residues");
                let beta = 0.25 * d.b[2].norm();
                optimal_blend(&d, beta).expect("blend")
            })
        },
    );
}

criterion_group!(benches, bench, blend);
criterion_main!(benches);
