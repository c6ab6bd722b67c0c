//! Time of SQP solves (and so per SQP iteration) on HS 71 and on a
//! 20-variable chained Rosenbrock with 19 nonlinear constraints.
//! `cargo bench --bench optimize`; the iteration counts are printed first.

use criterion::{criterion_group, criterion_main, Criterion};
use flexdyn::optimize::test_problems::{Kind, TestProblem};
use flexdyn::optimize::{minimize_sqp, HessianMode, SqpOptions, SqpSettings, Status};
use std::hint::black_box;

fn options(hessian: HessianMode) -> SqpOptions {
    SqpOptions {
        settings: SqpSettings {
            hessian,
            ..Default::default()
        },
        max_iterations: 500,
        checkpoint: None,
    }
}

fn bench(c: &mut Criterion) {
    let cases = [
        ("hs71_bfgs", Kind::Hs71, HessianMode::Bfgs),
        ("hs71_exact_hessian", Kind::Hs71, HessianMode::Exact),
        (
            "chained_rosenbrock20_bfgs",
            Kind::ChainedRosenbrock(20),
            HessianMode::Bfgs,
        ),
        (
            "chained_rosenbrock20_exact_hessian",
            Kind::ChainedRosenbrock(20),
            HessianMode::Exact,
        ),
    ];
    let mut g = c.benchmark_group("sqp");
    for (name, kind, hessian) in cases {
        let p = TestProblem::new(kind);
        let opts = options(hessian);
        let s = minimize_sqp(&p, &p.x0, &opts, vec![]).expect("valid problem");
        assert_eq!(s.status, Status::Converged, "{name}: {}", s.message);
        eprintln!(
            "{name}: {} iterations, {} QP solves, {} evaluations",
            s.iterations,
            s.evaluations.qp_solves,
            s.evaluations.total()
        );
        g.bench_function(name, |b| {
            b.iter(|| minimize_sqp(black_box(&p), &p.x0, &opts, vec![]).expect("solves"))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
