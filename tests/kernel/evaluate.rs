//! The evaluation path against finite differences: for one output of every
//! kind, the exact Jacobian from `evaluate` equals central differences of
//! f64 evaluations (values only) at perturbed designs.

use flexdyn::evaluate::{evaluate, Design, Output, Request};
use flexdyn::model::ModelKind;

fn maewing2() -> flexdyn::Vehicle<f64> {
    flexdyn::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/maewing2.toml"
    ))
    .unwrap()
}

/// Parameters that reach every kind of output: A (frequency, inertia,
/// CM_alpha, CL_eta), B (a control derivative, CQ_delta), C (a pitch slope).
const WRT: [&str; 6] = [
    "modes[0].frequency_hz",
    "mass.iyy",
    "rigid.CM_alpha",
    "modes[0].CL_eta",
    "controls[3].CL",
    "modes[0].CQ_delta[3]",
];

/// Fourth-order central differences `(8 (f(h) - f(-h)) - (f(2h) - f(-2h))) / 12h`
/// of every output with respect to each variable, step `1e-4 max(|x|, 0.1)`:
/// truncation ~h^4 f^(5) (below 1e-10 relative here), round-off ~1e-13 / h.
fn finite_differences(design: &Design, req: &Request) -> Vec<Vec<f64>> {
    let x0 = design.values();
    let values = |x: &[f64]| -> Vec<f64> {
        let mut d = design.clone();
        d.set_values(x).unwrap();
        let mut r = req.clone();
        r.derivatives = flexdyn::evaluate::Derivatives::None;
        evaluate(&d, &r).unwrap().values().unwrap()
    };
    let mut cols = Vec::new();
    for k in 0..x0.len() {
        let h = 1e-4 * x0[k].abs().max(0.1);
        let at = |s: f64| {
            let mut x = x0.clone();
            x[k] += s * h;
            values(&x)
        };
        let (p1, m1, p2, m2) = (at(1.0), at(-1.0), at(2.0), at(-2.0));
        cols.push(
            (0..p1.len())
                .map(|i| (8.0 * (p1[i] - m1[i]) - (p2[i] - m2[i])) / (12.0 * h))
                .collect(),
        );
    }
    cols
}

fn check(kind: ModelKind, outputs: &str, range: Option<&str>) {
    let v = maewing2();
    let design = Design::with_variables(v.clone(), &WRT).unwrap();
    let mut req = Request::new(kind, Output::parse_list(outputs).unwrap()).jacobian();
    if let Some(r) = range {
        req = req.with_range(r, &v).unwrap();
    }
    let e = evaluate(&design, &req).unwrap();
    let jac = e.jacobian().unwrap();
    let fd = finite_differences(&design, &req);
    for (i, out) in req.outputs.iter().enumerate() {
        // scale: the largest |dy/dx| x over the variables, so that entries
        // that are exactly or nearly zero are judged against the output's
        // overall sensitivity
        let scale = (0..WRT.len())
            .map(|k| (jac[(i, k)] * design.values()[k].abs().max(0.1)).abs())
            .fold(0.0, f64::max);
        assert!(scale > 0.0, "{out}: no sensitivity at all");
        for k in 0..WRT.len() {
            let x = design.values()[k].abs().max(0.1);
            let err = (jac[(i, k)] - fd[k][i]).abs() * x;
            // 1e-6 of the scale: FD round-off (values to ~1e-12 relative,
            // crossing speeds to 1e-9) over a 1e-4 step stays below 1e-7
            assert!(
                err <= 1e-6 * scale,
                "{out} d/d{}: exact {:e} vs FD {:e} (scale {scale:e})",
                WRT[k],
                jac[(i, k)],
                fd[k][i]
            );
        }
    }
}

#[test]
fn poles_matrix_entries_and_residues() {
    check(
        ModelKind::Elastic,
        "short_period.zeta, aeroelastic_1.frequency_hz, phugoid.wn, A[q,alpha], B[q,delta_4], \
         residue(q,delta_4,aeroelastic_1)",
        None,
    );
}

#[test]
fn sea_derivatives_zeros_and_dc_gains() {
    check(
        ModelKind::Sea,
        "CL_alpha, CM_delta_4, zero(theta,delta_4,0).re, dc_gain(theta,delta_4), short_period.wn",
        None,
    );
}

#[test]
fn crossings_and_ks() {
    check(
        ModelKind::Elastic,
        "flutter.speed, flutter.frequency_hz, divergence.speed, ks_damping(zeta_min=0.02,points=31)",
        Some("30kt..150kt"),
    );
}

#[test]
fn hessians_where_they_exist() {
    // second derivatives of a pole against differences of exact gradients;
    // crossings have none (first-order formula only) and say so
    let v = maewing2();
    let design = Design::with_variables(v.clone(), &WRT[..2]).unwrap();
    let req = Request::new(
        ModelKind::Elastic,
        Output::parse_list("aeroelastic_1.zeta, flutter.speed").unwrap(),
    )
    .with_range("30kt..150kt", &v)
    .unwrap()
    .hessian();
    let e = evaluate(&design, &req).unwrap();
    let h = e.result(0).unwrap().hessian.clone().unwrap();
    assert!(e.result(1).unwrap().hessian.is_none());
    let grad = |x: &[f64]| {
        let mut d = design.clone();
        d.set_values(x).unwrap();
        evaluate(&d, &req.clone().jacobian())
            .unwrap()
            .result(0)
            .unwrap()
            .gradient
            .clone()
    };
    let x0 = design.values();
    for k in 0..2 {
        let hk = 1e-5 * x0[k].abs();
        let mut xp = x0.clone();
        xp[k] += hk;
        let mut xm = x0.clone();
        xm[k] -= hk;
        let (gp, gm) = (grad(&xp), grad(&xm));
        for j in 0..2 {
            let fd = (gp[j] - gm[j]) / (2.0 * hk);
            assert!(
                (h[(j, k)] - fd).abs() <= 1e-5 * h[(j, k)].abs().max(1e-6),
                "H[{j},{k}] {} vs {fd}",
                h[(j, k)]
            );
        }
    }
}

#[test]
fn per_output_errors_do_not_fail_the_evaluation() {
    let v = maewing2();
    let design = Design::with_variables(v.clone(), &["mass.iyy"]).unwrap();
    let req = Request::new(
        ModelKind::Elastic,
        Output::parse_list("short_period.zeta, dutch_roll.zeta, flutter[5].speed, CL_alpha")
            .unwrap(),
    )
    .with_range("30kt..150kt", &v)
    .unwrap()
    .jacobian();
    let e = evaluate(&design, &req).unwrap();
    assert!(e.results[0].is_ok());
    let kinds: Vec<&str> = e.results[1..]
        .iter()
        .map(|r| r.as_ref().unwrap_err().kind())
        .collect();
    assert_eq!(kinds, ["unknown_name", "unavailable", "invalid_argument"]);
    assert!(e.results[2]
        .as_ref()
        .unwrap_err()
        .to_string()
        .contains("1 found"));
}

#[test]
fn exactly_repeated_eigenvalues_have_no_derivative() {
    // Two identical, decoupled modes: their poles coincide exactly. The
    // value is reported; the derivative is a typed error, not a number.
    let mut v = maewing2();
    let m0 = v.modes[0].clone();
    let n = 2;
    let mk = |m: &flexdyn::vehicle::Mode<f64>| {
        let mut m = m.clone();
        (
            m.cl_eta,
            m.cl_etadot,
            m.cm_eta,
            m.cm_etadot,
            m.cq_alpha,
            m.cq_q,
        ) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        m.cq_eta = vec![0.0; n];
        m.cq_etadot = vec![0.0; n];
        m
    };
    v.modes = vec![mk(&m0), mk(&m0)];
    let design = Design::with_variables(v.clone(), &["modes[0].frequency_hz"]).unwrap();
    let outs = Output::parse_list("aeroelastic_1.wn").unwrap();
    let values = evaluate(&design, &Request::new(ModelKind::Elastic, outs.clone())).unwrap();
    assert!(values.results[0].is_ok());
    let e = evaluate(&design, &Request::new(ModelKind::Elastic, outs).jacobian()).unwrap();
    let err = e.results[0].as_ref().unwrap_err();
    assert_eq!(err.kind(), "no_derivative", "{err}");
    assert!(err.to_string().contains("repeated"), "{err}");
}
