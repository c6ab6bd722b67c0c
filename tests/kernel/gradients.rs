//! Exact gradients (DualDVec64 + eigen lift) against central finite
//! differences of f64 re-analyses, for every registry parameter.
//!
//! FD: Richardson-extrapolated central differences, `(4 D(h/2) - D(h)) / 3`
//! with h = 1e-3 max(|p|, 1e-2): truncation O(h^4) ~ 1e-12. Round-off is the
//! limit: the eigenvalues of A (||A|| ~ 1e6 from omega_3^2) carry absolute
//! errors ~ 1e-16 ||A|| ~ 1e-10, which for the slow phugoid divide by h into
//! ~1e-7 relative. Hence a tolerance of 1e-6 of the output's gradient scale.

use flexdyn::analysis::modes;
use flexdyn::evaluate::sensitivity::jacobian;
use flexdyn::model::{assemble, sea_derivatives, ModelKind};

fn f64_output(v: &flexdyn::Vehicle<f64>, kind: ModelKind, name: &str) -> f64 {
    let m = assemble(v, kind).unwrap();
    if let Some((mode, q)) = name.rsplit_once('.') {
        let p = modes(&m).unwrap().pole(mode).unwrap().clone();
        match q {
            "wn" => p.wn,
            "zeta" => p.zeta,
            "re" => p.re,
            "im" => p.im,
            _ => unreachable!(),
        }
    } else {
        let d = sea_derivatives(v, &m);
        match name {
            "CL_alpha" => d.CL_alpha,
            "CM_q" => d.CM_q,
            "CL_delta_4" => d.CL_delta[3],
            _ => unreachable!(),
        }
    }
}

fn check(file: &str, kind: ModelKind, outputs: &[&str]) {
    let v = flexdyn::load(format!("{}/studies/{file}", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let outs: Vec<String> = outputs.iter().map(|s| s.to_string()).collect();
    let j = jacobian(&v, kind, &outs, None).unwrap();
    assert_eq!(j.params.len(), v.params().len());
    for (i, out) in outputs.iter().enumerate() {
        assert!(
            (j.values[i] - f64_output(&v, kind, out)).abs() < 1e-12 * (1.0 + j.values[i].abs())
        );
        // scale of this output's gradient, to judge tiny entries
        let gscale: f64 = (0..j.params.len())
            .map(|k| (j.jac[(i, k)] * j.param_values[k].abs().max(1e-2)).abs())
            .fold(0.0, f64::max);
        for (k, p) in j.params.iter().enumerate() {
            let x = j.param_values[k];
            let h = 1e-3 * x.abs().max(1e-2);
            let d = |h: f64| {
                let plus = f64_output(&v.with_param(p, x + h).unwrap(), kind, out);
                let minus = f64_output(&v.with_param(p, x - h).unwrap(), kind, out);
                (plus - minus) / (2.0 * h)
            };
            let fd = (4.0 * d(h / 2.0) - d(h)) / 3.0;
            let exact = j.jac[(i, k)];
            let err = (exact - fd).abs() * x.abs().max(1e-2);
            assert!(
                err <= 1e-6 * gscale.max(1e-12) + 1e-7 * (exact * x.abs().max(1e-2)).abs(),
                "{file} {kind:?} d{out}/d{p}: exact {exact:.9e} vs FD {fd:.9e}"
            );
        }
    }
}

#[test]
fn maewing1_elastic_pole_gradients_match_finite_differences() {
    check(
        "maewing1.toml",
        ModelKind::Elastic,
        &[
            "short_period.zeta",
            "short_period.wn",
            "phugoid.zeta",
            "aeroelastic_1.wn",
            "aeroelastic_2.zeta",
            "aeroelastic_3.re",
        ],
    );
}

#[test]
fn maewing2_sea_gradients_match_finite_differences() {
    check(
        "maewing2.toml",
        ModelKind::Sea,
        &[
            "short_period.zeta",
            "phugoid.wn",
            "CL_alpha",
            "CM_q",
            "CL_delta_4",
        ],
    );
}

#[test]
fn rigid_gradient_of_recovered_derivative_is_identity() {
    // On the rigid model CL_alpha is the input itself: d/d(rigid.CL_alpha) = 1,
    // everything else 0 (an exact invariant, no FD).
    let v = flexdyn::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/maewing1.toml"
    ))
    .unwrap();
    let j = jacobian(&v, ModelKind::Rigid, &["CL_alpha".into()], None).unwrap();
    for (k, p) in j.params.iter().enumerate() {
        let want = if p == "rigid.CL_alpha" { 1.0 } else { 0.0 };
        assert!(
            (j.jac[(0, k)] - want).abs() < 1e-12,
            "{p}: {}",
            j.jac[(0, k)]
        );
    }
}

#[test]
fn unknown_names_are_errors() {
    let v = flexdyn::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/maewing1.toml"
    ))
    .unwrap();
    let e = jacobian(&v, ModelKind::Elastic, &["dutch_roll.zeta".into()], None)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("unknown mode `dutch_roll`") && e.contains("short_period"),
        "{e}"
    );
    let e = jacobian(
        &v,
        ModelKind::Elastic,
        &["short_period.zeta".into()],
        Some(&["mass.Iyy".into()]),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("unknown parameter `mass.Iyy`"), "{e}");
}

#[test]
fn jacobian_first_order_formula_equals_bordered_lift() {
    // jacobian() uses w dA v / (w v); the bordered lift of linalg::lift is
    // the general-order path. For first derivatives they must agree to
    // round-off (independent computations of the same quantity).
    use flexdyn::linalg::lift_pair;
    use num_dual::Dual64;
    let v = flexdyn::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/maewing2.toml"
    ))
    .unwrap();
    let m0 = assemble(&v, ModelKind::Elastic).unwrap();
    let modal = modes(&m0).unwrap();
    for param in [
        "modes[0].CL_eta",
        "mass.iyy",
        "flight.speed",
        "modes[2].CQ_etadot[1]",
    ] {
        let j = jacobian(
            &v,
            ModelKind::Elastic,
            &["aeroelastic_1.re".into(), "aeroelastic_1.im".into()],
            Some(&[param.to_string()]),
        )
        .unwrap();
        let vd = v.lift(&mut |_, name, x| {
            if name == param {
                Dual64::from(x).derivative()
            } else {
                Dual64::from(x)
            }
        });
        let md = assemble(&vd, ModelKind::Elastic).unwrap();
        let p = modal.pole("aeroelastic_1").unwrap();
        let lifted = lift_pair(&md.a, &modal.eigen, p.index).unwrap();
        let (dre, dim) = (lifted.value.re.eps, lifted.value.im.eps);
        let scale = dre.abs().max(dim.abs());
        assert!(
            (j.jac[(0, 0)] - dre).abs() < 1e-10 * scale,
            "{param}: {} vs {dre}",
            j.jac[(0, 0)]
        );
        assert!(
            (j.jac[(1, 0)] - dim).abs() < 1e-10 * scale,
            "{param}: {} vs {dim}",
            j.jac[(1, 0)]
        );
    }
}

#[test]
fn study_sensitivity_section_reports_the_exact_jacobian() {
    let s = flexdyn::study::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/maewing2/study.toml"
    ))
    .unwrap();
    let (results, report) = flexdyn::study::run(&s).unwrap();
    assert!(report.contains("## Sensitivities") && report.contains("sensitivity_2.svg"));
    let doc = results.sensitivity.as_ref().unwrap();
    let names: Vec<String> = doc.outputs.iter().map(|o| o.name.clone()).collect();
    let j = jacobian(&s.vehicle, ModelKind::Elastic, &names, None)
        .unwrap()
        .ranked();
    for (a, b) in doc.outputs.iter().zip(&j) {
        assert_eq!(a.value, b.value);
        assert_eq!(a.sensitivities[0].param, b.sensitivities[0].param);
        assert_eq!(a.sensitivities[0].derivative, b.sensitivities[0].derivative);
    }
    // the value is the elastic model's pole at the file speed (Table 10 case)
    let zeta = results
        .analyze
        .as_ref()
        .unwrap()
        .models
        .iter()
        .find(|m| m.kind == ModelKind::Elastic)
        .unwrap()
        .poles
        .iter()
        .find(|p| p.mode == "aeroelastic_1")
        .unwrap()
        .zeta;
    assert!((doc.outputs[1].value - zeta).abs() < 1e-12);
}

#[test]
fn residue_magnitude_gradients_match_finite_differences() {
    // |R| of paper Eq. 46 for the Table 11 case (q_cb from L4-R4 on the
    // calibrated mAEWing2 file), exact through the lifted eigenvectors,
    // against Richardson differences of f64 analysis::residues.
    let v = flexdyn::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/maewing2_calibrated.toml"
    ))
    .unwrap();
    let outs: Vec<String> = ["short_period", "aeroelastic_1", "aeroelastic_3"]
        .iter()
        .map(|m| format!("residue(q_cb,delta_4,{m})"))
        .collect();
    let j = jacobian(&v, ModelKind::Elastic, &outs, None).unwrap();
    let f = |v: &flexdyn::Vehicle<f64>, mode: &str| -> f64 {
        let m = assemble(v, ModelKind::Elastic).unwrap();
        let modal = modes(&m).unwrap();
        flexdyn::analysis::residues(&m, &modal, "q_cb", &["delta_4".to_string()])
            .unwrap()
            .into_iter()
            .find(|r| r.mode == mode)
            .unwrap()
            .magnitude
    };
    for (i, out) in outs.iter().enumerate() {
        let mode = out.trim_end_matches(')').rsplit(',').next().unwrap();
        assert!((j.values[i] - f(&v, mode)).abs() < 1e-9 * j.values[i]);
        let gscale: f64 = (0..j.params.len())
            .map(|k| (j.jac[(i, k)] * j.param_values[k].abs().max(1e-2)).abs())
            .fold(0.0, f64::max);
        for (k, p) in j.params.iter().enumerate() {
            let x = j.param_values[k];
            let h = 1e-3 * x.abs().max(1e-2);
            let d = |h: f64| {
                (f(&v.with_param(p, x + h).unwrap(), mode)
                    - f(&v.with_param(p, x - h).unwrap(), mode))
                    / (2.0 * h)
            };
            let fd = (4.0 * d(h / 2.0) - d(h)) / 3.0;
            let err = (j.jac[(i, k)] - fd).abs() * x.abs().max(1e-2);
            assert!(
                err <= 1e-6 * gscale,
                "d{out}/d{p}: exact {:e} vs FD {fd:e}",
                j.jac[(i, k)]
            );
        }
    }
}

/// The model's declared A-sparsity (`model::enters_state_matrix`), which
/// the Jacobian uses to skip parameters, is the true one: every parameter
/// it excludes has exactly zero `dA/dp` in every model of both aircraft
/// (mAEWing1 has pitch slopes, mAEWing2 five flaps), while the included
/// ones reach A; and `state_matrix` equals `assemble(..).a` with its duals.
#[test]
fn declared_state_matrix_sparsity_is_exact() {
    use flexdyn::model::{enters_state_matrix, state_matrix};
    use nalgebra::{Dyn, U1};
    use num_dual::DualDVec64;
    for file in ["maewing1", "maewing2"] {
        let v = flexdyn::load(format!(
            "{}/studies/{file}.toml",
            env!("CARGO_MANIFEST_DIR")
        ))
        .unwrap();
        let paths = v.param_paths();
        let np = paths.len();
        let vd: flexdyn::Vehicle<DualDVec64> =
            v.lift(&mut |k, _, x| DualDVec64::from_re(x).derivative(np, k));
        for kind in [ModelKind::Rigid, ModelKind::Elastic, ModelKind::Sea] {
            let full = assemble(&vd, kind).unwrap();
            let a = state_matrix(&vd, kind).unwrap();
            assert_eq!(a.shape(), full.a.shape());
            let grads: Vec<_> = a
                .iter()
                .zip(full.a.iter())
                .map(|(x, y)| {
                    assert_eq!(x.re, y.re);
                    let g = x.eps.clone().unwrap_generic(Dyn(np), U1);
                    assert_eq!(g, y.eps.clone().unwrap_generic(Dyn(np), U1));
                    g
                })
                .collect();
            let (mut excluded, mut reaching) = (0, 0);
            for (k, (path, _)) in paths.iter().enumerate() {
                let touches = grads.iter().any(|g| g[k] != 0.0);
                if enters_state_matrix(*path) {
                    reaching += usize::from(touches);
                } else {
                    excluded += 1;
                    assert!(
                        !touches,
                        "{file} {kind:?}: {path} is declared outside A but reaches it"
                    );
                }
            }
            assert!(excluded >= 15, "{file}: {excluded} excluded");
            assert!(
                reaching >= 10,
                "{file} {kind:?}: {reaching} parameters reach A"
            );
        }
    }
}
