//! Issue 14 studies end to end: one flap-placement optimization on Geri
//! (pitch flap `delta_4`, maximize the short-period residue with the first
//! aeroelastic residue <= 20) and one feedback optimization on mAEWing2
//! (minimum-effort `q_cb` loop with a KS damping margin over 40..100 kt).
//! The whole `studies/maewing2_suppression.toml` study (`optimize_study`:
//! solve, report sweeps, margins and gain schedule) is the third case.
//! `cargo bench --bench flap_studies`; iteration counts are printed first.

use criterion::{criterion_group, criterion_main, Criterion};
use flexdyn::evaluate::{Design, Output};
use flexdyn::model::ModelKind;
use flexdyn::optimize::{
    minimize_sqp, placement_problem, DesignObjective, DesignProblem, EffortProblem,
    FlapLayoutRules, OutputConstraint, PlacementSpec, SqpOptions, Status,
};
use std::hint::black_box;

fn out(s: &str) -> Output {
    s.parse().expect("valid output")
}

fn bench(c: &mut Criterion) {
    let geri = flexdyn::load("studies/geri.toml").expect("Geri loads");
    let spec = PlacementSpec {
        flaps: vec![3],
        model: ModelKind::Elastic,
        objective: DesignObjective::Maximize(out("residue(q_cb,delta_4,short_period)")),
        constraints: vec![OutputConstraint {
            output: out("residue(q_cb,delta_4,aeroelastic_1)"),
            range: None,
            lower: f64::NEG_INFINITY,
            upper: 20.0,
            at: None,
        }],
        rules: FlapLayoutRules {
            gap: 0.05,
            min_size: 0.3,
            max_size: Some(1.0),
            ..Default::default()
        },
    };
    let placement = placement_problem(geri, &spec).expect("valid problem");

    let mut m2 = flexdyn::load("studies/maewing2_feedback.toml").expect("loads");
    m2.feedback[0].gain = 0.0;
    let mut d = Design::new(m2);
    d.add("feedback[0].gain", -0.012, 0.0, Some(0.01))
        .expect("param");
    d.add("feedback[0].blend[1]", 0.0, 3.0, Some(1.0))
        .expect("param");
    let ks = out("ks_damping(zeta_min=0.005,rho=400,points=41)");
    let cons = vec![OutputConstraint {
        output: ks.clone(),
        range: Some("40kt..100kt".into()),
        lower: f64::NEG_INFINITY,
        upper: 0.0,
        at: None,
    }];
    let inner = DesignProblem::new(d, ModelKind::Elastic, DesignObjective::Minimize(ks), cons)
        .expect("valid problem");
    let feedback = EffortProblem::new(inner).expect("has a loop");

    let opts = SqpOptions::default();
    let mut g = c.benchmark_group("flap_studies");
    g.sample_size(10);
    let z0 = placement.z0();
    let s = minimize_sqp(&placement, &z0, &opts, vec![]).expect("solves");
    assert_eq!(s.status, Status::Converged, "{}", s.message);
    eprintln!(
        "placement: {} iterations, {} evaluations",
        s.iterations,
        s.evaluations.total()
    );
    g.bench_function("geri_pitch_flap_placement", |b| {
        b.iter(|| minimize_sqp(black_box(&placement), &z0, &opts, vec![]).expect("solves"))
    });
    let z0 = feedback.inner().z0();
    let s = minimize_sqp(&feedback, &z0, &opts, vec![]).expect("solves");
    assert_eq!(s.status, Status::Converged, "{}", s.message);
    eprintln!(
        "feedback: {} iterations, {} evaluations",
        s.iterations,
        s.evaluations.total()
    );
    g.bench_function("maewing2_min_effort_feedback", |b| {
        b.iter(|| minimize_sqp(black_box(&feedback), &z0, &opts, vec![]).expect("solves"))
    });
    // the whole study file: solve, derivative check, open/closed-loop
    // sweeps, margins at 4 speeds and the 5-point gain schedule
    let study = flexdyn::study::load("studies/maewing2_suppression.toml").expect("study loads");
    g.bench_function("maewing2_suppression_study", |b| {
        b.iter(|| {
            flexdyn::study::optimize::optimize_study(black_box(&study), Default::default())
                .expect("study runs")
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
