//! The eigen-decomposition kernels against size (issue 12): flexdyn's
//! small-matrix kernel (`Kernel::Small`: Hessenberg + Francis double-shift
//! QR + substitution) and faer 0.24's blocked `evd_real` (`Kernel::Faer`),
//! both with right and left eigenvectors, checks and normalization, on the
//! fully elastic `A` of the random aircraft (`flexdyn::testing`, seed 1) with
//! 3 to 100 modes (10 to 204 states). The crossover `FAER_CROSSOVER` in
//! `src/linalg/eigen.rs` is read off this benchmark.
//!
//! `cargo bench --bench eigen -- --warm-up-time 1 --measurement-time 4`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use flexdyn::linalg::eigen::Kernel;
use flexdyn::linalg::{Eigen, EigenWorkspace};
use flexdyn::model::{assemble, ModelKind};
use std::hint::black_box;

fn benches(c: &mut Criterion) {
    let mut g = c.benchmark_group("kernel");
    for modes in [3, 10, 15, 25, 35, 50, 75, 100] {
        let v = flexdyn::testing::random_aircraft(modes, 1).expect("valid aircraft");
        let a = assemble(&v, ModelKind::Elastic).expect("model").a;
        let n = a.nrows();
        for (name, kernel) in [("small", Kernel::Small), ("faer", Kernel::Faer)] {
            let mut ws = EigenWorkspace::new();
            let mut out = Eigen::default();
            g.bench_with_input(BenchmarkId::new(name, n), &a, |b, a| {
                b.iter(|| {
                    ws.eigen_with(black_box(a), &mut out, kernel)
                        .expect("eigen")
                })
            });
        }
    }
    g.finish();
}

criterion_group!(eigen_benches, benches);
criterion_main!(eigen_benches);
