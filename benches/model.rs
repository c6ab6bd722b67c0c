//! Assemble + eigen-decompose the mAEWing2 fully elastic model (10 states);
//! its exact Jacobian against one analysis and against finite differences;
//! Geri's six-DOF model (21 states).
//! Run: `cargo bench --bench model`.
use criterion::{criterion_group, criterion_main, Criterion};
use flexdyn::analysis::modes;
use flexdyn::model::{assemble, ModelKind};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let v = flexdyn::load("studies/maewing2.toml").expect("mAEWing2 file");
    c.bench_function("maewing2 elastic: assemble", |b| {
        b.iter(|| assemble(black_box(&v), ModelKind::Elastic).expect("model"))
    });
    c.bench_function("maewing2 elastic: assemble + eigen + identify", |b| {
        b.iter(|| {
            let m = assemble(black_box(&v), ModelKind::Elastic).expect("model");
            modes(&m).expect("eigen")
        })
    });
    c.bench_function(
        "maewing2 full analysis: rigid + elastic + SEA (assemble, eigen, identify)",
        |b| {
            b.iter(|| {
                [ModelKind::Rigid, ModelKind::Elastic, ModelKind::Sea].map(|k| {
                    let m = assemble(black_box(&v), k).expect("model");
                    modes(&m).expect("eigen")
                })
            })
        },
    );
    c.bench_function("maewing2 elastic: eigen only (10 states)", |b| {
        let a = assemble(&v, ModelKind::Elastic).expect("model").a;
        b.iter(|| flexdyn::linalg::eigen(black_box(&a)).expect("eigen"))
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
        "maewing2 elastic: exact Jacobian, 10 pole outputs x 94 params",
        |b| {
            b.iter(|| {
                flexdyn::evaluate::sensitivity::jacobian(
                    black_box(&v),
                    ModelKind::Elastic,
                    &outputs,
                    None,
                )
                .expect("jacobian")
            })
        },
    );
    // The same Jacobian by forward dual blocks only (the reference path,
    // `Derivatives::ForwardJacobian`) and by the reverse pass only
    // (`Derivatives::Jacobian` picks one of the two by size: README).
    let design = flexdyn::evaluate::Design::all_parameters(v.clone());
    let outs: Vec<flexdyn::evaluate::Output> =
        outputs.iter().map(|o| o.parse().expect("output")).collect();
    let req = flexdyn::evaluate::Request::new(ModelKind::Elastic, outs);
    for (label, r) in [
        ("forward dual blocks", req.clone().forward_jacobian()),
        ("reverse pass", req.clone().reverse_jacobian()),
    ] {
        c.bench_function(
            &format!("maewing2 elastic: exact Jacobian, 10 pole outputs x 94 params, {label}"),
            |b| b.iter(|| flexdyn::evaluate::evaluate(black_box(&design), &r).expect("jacobian")),
        );
    }
    // The crossover (README, "Sensitivity"): the first 16 and 32 registry
    // parameters that reach A (one and two forward blocks), both paths.
    let reach: Vec<String> = design
        .variables()
        .iter()
        .filter(|var| var.enters_state_matrix)
        .map(|var| var.name.clone())
        .collect();
    for np in [16, 32] {
        let d = flexdyn::evaluate::Design::with_variables(v.clone(), &reach[..np]).expect("design");
        for (label, r) in [
            ("forward dual blocks", req.clone().forward_jacobian()),
            ("reverse pass", req.clone().reverse_jacobian()),
        ] {
            c.bench_function(
                &format!(
                    "maewing2 elastic: exact Jacobian, 10 pole outputs x {np} params, {label}"
                ),
                |b| b.iter(|| flexdyn::evaluate::evaluate(black_box(&d), &r).expect("jacobian")),
            );
        }
    }
    // The same Jacobian by central finite differences: two f64 analyses per
    // parameter (what the exact Jacobian replaces).
    let pole_values = |veh: &flexdyn::Vehicle<f64>| -> Vec<f64> {
        let m = modes(&assemble(veh, ModelKind::Elastic).expect("model")).expect("eigen");
        outputs
            .iter()
            .map(|o| {
                let (mode, q) = o.rsplit_once('.').expect("mode.quantity");
                let p = m.pole(mode).expect("pole");
                if q == "wn" {
                    p.wn
                } else {
                    p.zeta
                }
            })
            .collect()
    };
    c.bench_function(
        "maewing2 elastic: central finite differences, 10 pole outputs x 94 params",
        |b| {
            b.iter(|| {
                let mut jac = vec![vec![0.0; np]; outputs.len()];
                for j in 0..np {
                    let shifted = |sign: f64| {
                        v.lift(&mut |k, _, x| {
                            if k == j {
                                x + sign * 1e-6 * x.abs().max(1e-3)
                            } else {
                                x
                            }
                        })
                    };
                    let (hi, lo) = (pole_values(&shifted(1.0)), pole_values(&shifted(-1.0)));
                    for (i, row) in jac.iter_mut().enumerate() {
                        row[j] = hi[i] - lo[i];
                    }
                }
                black_box(jac)
            })
        },
    );
}

/// Geri's six-DOF model (21 states, Schmidt's set): one full analysis of
/// the three models, and the elastic one alone.
fn six_dof(c: &mut Criterion) {
    let v = flexdyn::load("studies/geri_6dof.toml").expect("Geri six-DOF file");
    c.bench_function(
        "geri six-DOF elastic (21 states): assemble + eigen + identify",
        |b| {
            b.iter(|| {
                let m = assemble(black_box(&v), ModelKind::Elastic).expect("model");
                modes(&m).expect("eigen")
            })
        },
    );
    c.bench_function(
        "geri six-DOF full analysis: rigid + elastic + SEA (assemble, eigen, identify)",
        |b| {
            b.iter(|| {
                [ModelKind::Rigid, ModelKind::Elastic, ModelKind::Sea].map(|k| {
                    let m = assemble(black_box(&v), k).expect("model");
                    modes(&m).expect("eigen")
                })
            })
        },
    );
}

criterion_group!(benches, bench, six_dof);
criterion_main!(benches);
