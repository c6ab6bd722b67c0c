//! Time of SQP solves (and so per SQP iteration) on HS 71 and on a
//! 20-variable chained Rosenbrock with 19 nonlinear constraints.
//! `cargo bench --bench optimize`; the iteration counts are printed first.
//! Also the two shipped optimization studies end to end (load, derivative
//! check, solve, final flutter sweep and report; no file writes), and per
//! iteration = time / iterations.

use criterion::{criterion_group, criterion_main, Criterion};
use flexdyn::optimize::test_problems::{Kind, TestProblem};
use flexdyn::optimize::{minimize, HessianMode, Method, Options, Status};
use std::hint::black_box;

fn options(hessian: HessianMode) -> Options {
    Options::new(Method::Sqp)
        .with_hessian(hessian)
        .with_max_iterations(500)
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
        let s = minimize(&p, &p.x0, &opts).expect("valid problem");
        assert_eq!(s.status, Status::Converged, "{name}: {}", s.message);
        eprintln!(
            "{name}: {} iterations, {} QP solves, {} evaluations",
            s.iterations,
            s.evaluations.qp_solves,
            s.evaluations.total()
        );
        g.bench_function(name, |b| {
            b.iter(|| minimize(black_box(&p), &p.x0, &opts).expect("solves"))
        });
    }
    g.finish();
}

fn studies(c: &mut Criterion) {
    use flexdyn::study::optimize::{optimize_study, RunOptions};
    let mut g = c.benchmark_group("study");
    g.sample_size(10);
    for (name, file) in [
        (
            "maewing2_flutter_margin",
            "studies/maewing2_flutter_margin.toml",
        ),
        ("maewing2_calibration", "studies/maewing2_calibration.toml"),
    ] {
        let s = flexdyn::study::load(file).expect("shipped study");
        let (r, _) = optimize_study(&s, RunOptions::default()).expect("solves");
        let d = r.optimize.expect("an [optimize] section");
        eprintln!(
            "{name}: {} ({}), {} iterations, {} value + {} derivative evaluations",
            d.status, d.method, d.iterations, d.evaluations.values, d.evaluations.derivatives
        );
        g.bench_function(name, |b| {
            b.iter(|| {
                let s = flexdyn::study::load(black_box(file)).expect("shipped study");
                optimize_study(&s, RunOptions::default()).expect("solves")
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench, studies);
criterion_main!(benches);
