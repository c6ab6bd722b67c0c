//! The design-problem adapter over the evaluation path on mAEWing2: the
//! flutter-margin problem of issue 13 (smallest relative change of the
//! first mode's frequency and of `mass.iyy` that moves body-freedom
//! flutter from 65.7 kt to >= 80 kt with short-period damping >= 0.35).

use flexdyn::evaluate::{evaluate, parse_speed, Design, Output, Request};
use flexdyn::model::ModelKind;
use flexdyn::optimize::{
    check_derivatives_fd, minimize_sqp, DesignObjective, DesignProblem, NlpProblem,
    OutputConstraint, SqpOptions, Status,
};

const FILE: &str = "studies/maewing2.toml";

fn problem() -> DesignProblem {
    let v = flexdyn::load(FILE).unwrap();
    let units = v.units;
    let mut d = Design::new(v);
    // Physical bounds: the first (BFF) mode between 4 and 10 Hz, pitch
    // inertia within +-50 % of the model value (~1 slug ft^2).
    d.add("modes[0].frequency_hz", 4.0, 10.0, Some(5.0))
        .unwrap();
    d.add("mass.iyy", 0.5, 1.5, None).unwrap();
    let cons = vec![
        OutputConstraint {
            output: "flutter.speed".parse::<Output>().unwrap(),
            range: Some("30kt..150kt".into()),
            lower: parse_speed("80kt", units).unwrap(),
            upper: f64::INFINITY,
            at: None,
        },
        OutputConstraint {
            output: "short_period.zeta".parse::<Output>().unwrap(),
            range: None,
            lower: 0.35,
            upper: f64::INFINITY,
            at: None,
        },
    ];
    DesignProblem::new(d, ModelKind::Elastic, DesignObjective::DesignChange, cons).unwrap()
}

#[test]
fn flutter_margin_converges_and_holds_independently() {
    let p = problem();
    let z0 = p.z0();
    // Start point: BFF at 65.7 kt (README), below the 80 kt bound.
    let start = p.physical(p.x0()).unwrap();
    let v = flexdyn::load(FILE).unwrap();
    let kt = parse_speed("1kt", v.units).unwrap();
    assert!((start.constraints[0] / kt - 65.7).abs() < 0.1, "{start:?}");

    // Gradients agree with central differences at the start point. The
    // flutter speed is a sweep crossing refined by the implicit function
    // theorem; FD of it carries the crossing solver's tolerance, so 1e-4
    // relative is the bound (exact derivatives agree far better).
    let chk = check_derivatives_fd(&p, &z0, None).unwrap();
    for f in &chk.functions {
        // design_change has a zero gradient at x0: compare absolutely
        // (round-off of z0 * scale gives ~1e-16).
        assert!(
            f.max_relative_error < 1e-4 || f.max_absolute_error < 1e-12,
            "{chk:?}"
        );
    }

    let opts = SqpOptions::default();
    let sol = minimize_sqp(&p, &z0, &opts, vec![]).unwrap();
    assert_eq!(sol.status, Status::Converged, "{}", sol.message);
    // Converged on the scaled KKT residual (SqpSettings::default tolerance).
    assert!(sol.kkt_residual < 1e-6, "{}", sol.kkt_residual);

    // Independent re-evaluation of the optimum with a fresh design and the
    // plain evaluation path (not through the adapter).
    let x = p.to_physical(&sol.x);
    let mut d = Design::with_variables(v.clone(), &["modes[0].frequency_hz", "mass.iyy"]).unwrap();
    d.set_values(&x).unwrap();
    let req = Request::new(
        ModelKind::Elastic,
        Output::parse_list("flutter.speed").unwrap(),
    )
    .with_range("30kt..150kt", &v)
    .unwrap();
    let bff = evaluate(&d, &req).unwrap().value(0).unwrap();
    let req = Request::new(
        ModelKind::Elastic,
        Output::parse_list("short_period.zeta").unwrap(),
    );
    let zeta = evaluate(&d, &req).unwrap().value(0).unwrap();
    // Constraints hold to the SQP feasibility tolerance (scaled 1e-8 of
    // 80 kt -> 1e-6 kt); 1e-5 kt leaves room for the sweep refinement.
    assert!(bff / kt >= 80.0 - 1e-5, "BFF {} kt", bff / kt);
    assert!(zeta >= 0.35 - 1e-6, "zeta {zeta}");
    // The flutter bound is what limits the change: it is active.
    assert!((bff / kt - 80.0).abs() < 1e-3, "BFF {} kt", bff / kt);
    assert!(sol.constraints[0].active);
    // The optimum moved the design (the start violates the bound).
    assert!(sol.objective.final_value > 0.0);
    // Bounds respected.
    for (xj, var) in x.iter().zip(p.design().variables()) {
        assert!(*xj >= var.lower - 1e-9 && *xj <= var.upper + 1e-9);
    }
    eprintln!(
        "x = {x:?}, BFF {:.3} kt, zeta {zeta:.4}, J = {:.6}, {} iterations, kkt {:.2e}",
        bff / kt,
        sol.objective.final_value,
        sol.iterations,
        sol.kkt_residual
    );
    let _ = p.variables();
}

#[test]
fn bad_constraint_is_a_typed_error() {
    let v = flexdyn::load(FILE).unwrap();
    let mut d = Design::new(v);
    d.add("mass.iyy", 0.5, 1.5, None).unwrap();
    let c = OutputConstraint {
        output: "short_period.zeta".parse::<Output>().unwrap(),
        range: None,
        lower: 0.5,
        upper: 0.1,
        at: None,
    };
    let e = DesignProblem::new(
        d,
        ModelKind::Elastic,
        DesignObjective::DesignChange,
        vec![c],
    );
    let msg = e.unwrap_err().to_string();
    assert!(msg.contains("lower <= upper"), "{msg}");
}
