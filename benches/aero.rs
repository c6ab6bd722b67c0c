//! Aero layer benchmarks (issue 11): Geri's derivatives at the default
//! lattice (24 x 8 per half-wing, symmetric and antisymmetric systems: the
//! mode shapes are asymmetric), and their exact Jacobian with respect to all
//! twelve flap-layout parameters (one block of stack vector duals; the
//! influence matrix stays f64, the flaps enter the right-hand sides only).

use criterion::{criterion_group, criterion_main, Criterion};
use flexdyn::vehicle::Vehicle;
use num_dual::DualSVec64;
use std::hint::black_box;

fn geri() -> Vehicle<f64> {
    flexdyn::load(concat!(env!("CARGO_MANIFEST_DIR"), "/studies/geri.toml")).unwrap()
}

fn bench(c: &mut Criterion) {
    let v = geri();
    c.bench_function("aero: Geri derivatives (f64, default lattice)", |b| {
        b.iter(|| flexdyn::aero::derive(black_box(&v)).unwrap())
    });
    let flaps: Vec<usize> = v
        .param_paths()
        .iter()
        .enumerate()
        .filter(|(_, (p, _))| p.is_flap_layout())
        .map(|(k, _)| k)
        .collect();
    assert_eq!(flaps.len(), 12);
    c.bench_function(
        "aero: Geri derivatives + Jacobian w.r.t. 12 flap-layout parameters",
        |b| {
            b.iter(|| {
                let vd: Vehicle<DualSVec64<12>> =
                    black_box(&v).lift(&mut |k, _, x| match flaps.iter().position(|&f| f == k) {
                        Some(i) => DualSVec64::from_re(x).derivative(i),
                        None => DualSVec64::from_re(x),
                    });
                flexdyn::aero::derive(&vd).unwrap()
            })
        },
    );
    let planform: Vec<usize> = v
        .param_paths()
        .iter()
        .enumerate()
        .filter(|(_, (p, _))| p.is_planform())
        .map(|(k, _)| k)
        .collect();
    c.bench_function(
        "aero: Geri derivatives + Jacobian w.r.t. the planform (8 parameters)",
        |b| {
            b.iter(|| {
                let vd: Vehicle<DualSVec64<9>> = black_box(&v).lift(&mut |k, _, x| match planform
                    .iter()
                    .position(|&f| f == k)
                {
                    Some(i) => DualSVec64::from_re(x).derivative(i),
                    None => DualSVec64::from_re(x),
                });
                flexdyn::aero::derive(&vd).unwrap()
            })
        },
    );
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30);
    targets = bench
}
criterion_main!(benches);
