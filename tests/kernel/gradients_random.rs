//! Property tests on randomly generated valid aircraft (1-6 modes, random
//! aeroelastic derivatives): every pole gradient against finite differences,
//! Hessians against finite differences of exact gradients, and matrix-entry
//! gradients against their closed forms.

use flexdyn::analysis::modes;
use flexdyn::evaluate::sensitivity::{hessian, jacobian};
use flexdyn::model::{assemble, ModelKind};
use flexdyn::vehicle::Vehicle;
use proptest::prelude::*;

fn base() -> Vehicle<f64> {
    flexdyn::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/maewing1.toml"
    ))
    .unwrap()
}

/// mAEWing1's rigid data with `n` random modes (frequencies 4-30 Hz,
/// derivatives of the size of Table C).
fn random_aircraft(n: usize, draws: &[f64]) -> Vehicle<f64> {
    let mut v = base();
    let nc = v.n_controls();
    let mut k = 0;
    let mut next = || {
        let x = draws[k % draws.len()];
        k += 1;
        x
    };
    let template = v.modes[0].clone();
    v.modes = (0..n)
        .map(|i| {
            let mut m = template.clone();
            m.name = format!("mode {}", i + 1);
            m.frequency_hz = 4.0 + 26.0 * (i as f64 + 0.5 * (next() + 1.0)) / n as f64;
            m.cl_eta = next();
            m.cl_etadot = 0.5 * next();
            m.cm_eta = 0.5 * next();
            m.cm_etadot = 0.5 * next();
            m.cq_alpha = 0.5 * next();
            m.cq_q = 0.5 * next();
            m.cq_eta = (0..n).map(|_| 0.2 * next()).collect();
            m.cq_etadot = (0..n).map(|_| 0.2 * next()).collect();
            m.cq_delta = (0..nc).map(|_| 0.1 * next()).collect();
            m.pitch_slope = Some(0.3 * next());
            m
        })
        .collect();
    v
}

fn pole_value(v: &Vehicle<f64>, mode: &str, q: &str) -> Option<f64> {
    let p = modes(&assemble(v, ModelKind::Elastic).ok()?)
        .ok()?
        .pole(mode)?
        .clone();
    Some(match q {
        "wn" => p.wn,
        _ => p.zeta,
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, .. ProptestConfig::default() })]

    #[test]
    fn pole_gradients_match_finite_differences(n in 1usize..=6, draws in prop::collection::vec(-1.0f64..1.0, 64)) {
        let v = random_aircraft(n, &draws);
        let Ok(m) = assemble(&v, ModelKind::Elastic) else { return Ok(()) };
        let Ok(modal) = modes(&m) else { return Ok(()) };
        // Central differences with a 1e-3 relative step are only accurate
        // away from near-coalescence (the curvature grows like 1/separation):
        // draws with two poles closer than 5 % are skipped.
        let close = modal.eigen.values.iter().enumerate().any(|(i, a)| {
            modal.eigen.values.iter().enumerate().any(|(j, b)| i != j && (a - b).norm() < 0.05 * a.norm().max(1.0))
        });
        if close { return Ok(()) }
        // only oscillatory, well-separated poles have smooth wn/zeta (skip the rest)
        let names: Vec<String> = modal.poles.iter()
            .filter(|p| p.kind == flexdyn::analysis::PoleKind::Oscillatory && !p.mode.ends_with("_a") && !p.mode.ends_with("_b"))
            .flat_map(|p| [format!("{}.wn", p.mode), format!("{}.zeta", p.mode)])
            .collect();
        // an aircraft whose poles are valid must have a Jacobian
        let j = jacobian(&v, ModelKind::Elastic, &names, None).map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert!(names.len() >= 2, "at least one oscillatory pole");
        let mut checked = 0;
        for (i, out) in names.iter().enumerate() {
            let (mode, q) = out.rsplit_once('.').unwrap();
            let gscale = (0..j.params.len()).map(|k| (j.jac[(i, k)] * j.param_values[k].abs().max(1e-2)).abs()).fold(0.0, f64::max);
            for (k, p) in j.params.iter().enumerate() {
                let x = j.param_values[k];
                let h = 1e-3 * x.abs().max(1e-2);
                let d = |h: f64| -> Option<f64> {
                    let plus = pole_value(&v.with_param(p, x + h)?, mode, q)?;
                    let minus = pole_value(&v.with_param(p, x - h)?, mode, q)?;
                    Some((plus - minus) / (2.0 * h))
                };
                // identification may change under the step near a mode swap: skip
                let (Some(d1), Some(d2)) = (d(h), d(h / 2.0)) else { continue };
                let fd = (4.0 * d2 - d1) / 3.0;
                checked += 1;
                let err = (j.jac[(i, k)] - fd).abs() * x.abs().max(1e-2);
                // tolerance as in tests/gradients.rs (round-off bound of the FD)
                prop_assert!(err <= 1e-5 * gscale.max(1e-12),
                    "n={} d{}/d{}: exact {:e} vs FD {:e}", n, out, p, j.jac[(i, k)], fd);
            }
        }
        // most derivatives must really have been compared
        prop_assert!(checked * 2 > names.len() * j.params.len(), "only {} checked", checked);
    }
}

#[test]
fn hessian_matches_finite_differences_of_exact_gradients() {
    let v = base();
    let outs: Vec<String> = ["short_period.zeta", "aeroelastic_1.wn"]
        .map(String::from)
        .to_vec();
    let ps: Vec<String> = [
        "mass.iyy",
        "modes[0].frequency_hz",
        "rigid.CM_alpha",
        "flight.speed",
    ]
    .map(String::from)
    .to_vec();
    let h = hessian(&v, ModelKind::Elastic, &outs, &ps).unwrap();
    for (j, pj) in ps.iter().enumerate() {
        let x = v.param(pj).unwrap();
        let step = 1e-4 * x.abs();
        let g = |x: f64| {
            jacobian(
                &v.with_param(pj, x).unwrap(),
                ModelKind::Elastic,
                &outs,
                Some(&ps),
            )
            .unwrap()
            .jac
        };
        let fd = (g(x + step) - g(x - step)) / (2.0 * step);
        for o in 0..outs.len() {
            let scale = h[o].abs().max();
            for k in 0..ps.len() {
                // truncation ~ h^2 = 1e-8 relative; exact first derivatives so no
                // round-off amplification beyond ~1e-12 / 1e-4
                assert!(
                    (h[o][(k, j)] - fd[(o, k)]).abs() <= 1e-6 * scale,
                    "d2 {}/d{} d{}: {:e} vs {:e}",
                    outs[o],
                    ps[k],
                    pj,
                    h[o][(k, j)],
                    fd[(o, k)]
                );
            }
            assert_eq!(h[o][(j, 0)], h[o][(0, j)]);
        }
    }
}

#[test]
fn matrix_entry_gradients_have_their_closed_form() {
    // A[q,alpha] = qbar S cbar CM_alpha / Iyy (paper Table 2): its derivative
    // with respect to CM_alpha is qbar S cbar / Iyy, and w.r.t. Iyy it is
    // -A[q,alpha] / Iyy.
    let v = base();
    let outs = vec!["A[q,alpha]".to_string(), "B[alpha,delta_3]".to_string()];
    let ps = vec![
        "rigid.CM_alpha".to_string(),
        "mass.iyy".to_string(),
        "controls[2].CL".to_string(),
    ];
    let j = jacobian(&v, ModelKind::Elastic, &outs, Some(&ps)).unwrap();
    let m = assemble(&v, ModelKind::Elastic).unwrap();
    let a_q_alpha = m.a[(3, 1)];
    assert_eq!(j.values[0], a_q_alpha);
    let qsc_over_i = a_q_alpha / v.rigid.cm_alpha;
    assert!((j.jac[(0, 0)] - qsc_over_i).abs() < 1e-12 * qsc_over_i.abs());
    assert!((j.jac[(0, 1)] + a_q_alpha / v.mass.iyy).abs() < 1e-12 * a_q_alpha.abs());
    // B[alpha,delta_3] = -qbar S CL_delta / (m V): linear in CL_delta
    assert!((j.jac[(1, 2)] - m.b[(1, 2)] / v.controls[2].cl).abs() < 1e-12);
    let e = jacobian(&v, ModelKind::Elastic, &["A[q,beta]".to_string()], None)
        .unwrap_err()
        .to_string();
    // names the bad state and lists the valid ones
    assert!(
        e.contains("unknown state `beta`") && e.contains("alpha"),
        "{e}"
    );
}
