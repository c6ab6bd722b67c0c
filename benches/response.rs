//! Issue 5 benchmarks, mAEWing2: impulse residues for all modes x 4 flaps,
//! a 10 s step response at 1 ms (exact ZOH), and the theta/delta_4
//! transfer function; continuous-turbulence RMS and 1-cos gust peaks with
//! and without their gradients over every parameter (mAEWing2 and a
//! 25-mode random aircraft). Run: `cargo bench --bench response`.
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

/// `rms` and `gust_peak` values against value + gradient over all
/// registry parameters (the adjoint Lyapunov pass, the dual exponential).
fn gusts(c: &mut Criterion) {
    use flexdyn::evaluate::{evaluate, Design, Output, Request};
    let maewing2 = flexdyn::load("studies/maewing2.toml").expect("file");
    // the first stable 25-mode random aircraft (deterministic seeds), with
    // profile drag to damp mAEWing1's phugoid
    let random = (1..50)
        .filter_map(|seed| {
            let text = flexdyn::testing::random_aircraft_toml(25, seed)
                .replace("CD_0 = 0.0", "CD_0 = 0.03");
            flexdyn::parse("random-25.toml", &text, None).ok()
        })
        .find(|v| {
            let o = Output::parse_list("rms(q)").expect("output");
            evaluate(
                &Design::new(v.clone()),
                &Request::new(ModelKind::Elastic, o),
            )
            .is_ok_and(|e| e.value(0).is_ok())
        })
        .expect("a stable random aircraft");
    for (name, v) in [
        ("maewing2 (3 modes)", maewing2),
        ("random 25 modes", random),
    ] {
        let design = Design::all_parameters(v.clone());
        let n = design.names().len();
        let outs: &[&str] = if name.starts_with("random") {
            // the dual exponential over ~2,700 parameters takes seconds:
            // the 25-mode gust gradient is measured by the CLI (docs)
            &["rms(q,spectrum=dryden,sigma=3)"]
        } else {
            &["rms(q,spectrum=dryden,sigma=3)", "gust_peak(q,H=100,U=10)"]
        };
        for out in outs.iter().copied() {
            let o = Output::parse_list(out).expect("output");
            let req = Request::new(ModelKind::Elastic, o);
            c.bench_function(&format!("{name}: {out} value"), |b| {
                b.iter(|| evaluate(black_box(&design), &req).expect("value"))
            });
            let jac = req.clone().jacobian();
            c.bench_function(
                &format!("{name}: {out} value + gradient ({n} params)"),
                |b| b.iter(|| evaluate(black_box(&design), &jac).expect("gradient")),
            );
        }
    }
}

criterion_group!(benches, bench, gusts);
criterion_main!(benches);
