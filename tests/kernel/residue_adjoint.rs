//! The reverse-pass gradients of residue magnitudes `|R_kij|` (paper
//! Eq. 46; `src/linalg/first_order.rs::projector_form_cotangent`,
//! `src/model/adjoint_io.rs`, `src/evaluate/adjoint_residue.rs`) against
//! the forward dual path (`Derivatives::ForwardJacobian`: the eigenpair
//! lifted to duals by the bordered-system chord iteration, an independent
//! computation) and against central finite differences, on random aircraft
//! with 3 and 10 modes and on mAEWing2 (non-zero drag derivatives), for all
//! three models.

use flexdyn::analysis::modes;
use flexdyn::evaluate::{evaluate, Design, Evaluation, Output, Request};
use flexdyn::linalg::pair_conditioning;
use flexdyn::model::{assemble, ModelKind};
use flexdyn::testing::random_aircraft;
use flexdyn::Vehicle;

/// `residue(out, in, mode)` for a few outputs (rigid states, the pitch-rate
/// sensor `q_cb` and `theta_cb` that read the pitch slopes, a modal
/// coordinate and an elastic rate output where the model has them), two
/// controls and the gust input (whose column is `A`'s alpha column over V)
/// and every identified mode; with each, the derivative condition
/// number of its eigenpair ([`pair_conditioning`]).
fn residue_outputs(v: &Vehicle<f64>, kind: ModelKind) -> Vec<(Output, f64)> {
    let m = assemble(v, kind).expect("model builds");
    let modal = modes(&m).expect("decomposes");
    let poles = &modal.poles;
    let mut out = Vec::new();
    for o in ["alpha", "q", "q_cb", "theta_cb", "eta_1", "q_cb_elastic_1"] {
        if !m.outputs.iter().any(|n| n == o) {
            continue;
        }
        for i in ["delta_1", "delta_4", "w_gust"] {
            for p in poles {
                let cond = pair_conditioning(&m.a, &modal.eigen, p.index)
                    .expect("simple eigenvalue")
                    .derivative_condition;
                let out_name = format!("residue({o},{i},{})", p.mode);
                out.push((out_name.parse().expect("valid output"), cond));
            }
        }
    }
    out
}

/// Reverse and forward gradients agree to 1e-10 of the gradient's largest
/// entry (the bound of tests/adjoint_gradients.rs: both paths are exact
/// first-order formulas and differ in rounding only; a wrong term is an
/// O(1) error in some entry), or for a poorly conditioned eigenpair to
/// `1e-14 cond` of it: each path's eigenvector derivatives carry a relative
/// error of about `1.1e-16 cond` (`cond` the derivative condition number,
/// src/linalg/lift.rs docs: up to 3e6 here, the phugoid and the flutter
/// modes), and a small residue (cancelling products `c v`, `w b`)
/// amplifies it further: measured up to 1.5e-9 of the largest entry on
/// the phugoid of random-3 (cond 2.3e6; both paths equally far from a
/// central difference). Returns the number of outputs compared.
fn assert_same(rev: &Evaluation, fwd: &Evaluation, conds: &[f64], what: &str) -> usize {
    let mut compared = 0;
    for (i, out) in rev.outputs.iter().enumerate() {
        let tol = (1e-14 * conds[i]).max(1e-10);
        let (Ok(a), Ok(b)) = (rev.result(i), fwd.result(i)) else {
            assert_eq!(rev.result(i).is_ok(), fwd.result(i).is_ok(), "{what} {out}");
            continue;
        };
        assert_eq!(a.value, b.value, "{what} {out}: values differ");
        let scale = b.gradient.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(scale > 0.0, "{what} {out}: zero gradient");
        for (k, (x, y)) in a.gradient.iter().zip(&b.gradient).enumerate() {
            assert!(
                (x - y).abs() <= tol * scale,
                "{what} {out} d/d{}: reverse {x:e}, forward {y:e} (scale {scale:e})",
                rev.variables[k]
            );
        }
        compared += 1;
    }
    compared
}

fn check(v: &Vehicle<f64>, what: &str) {
    for kind in ModelKind::ALL {
        let (outs, conds): (Vec<Output>, Vec<f64>) = residue_outputs(v, kind).into_iter().unzip();
        let d = Design::all_parameters(v.clone());
        let req = Request::new(kind, outs.clone());
        let rev = evaluate(&d, &req.clone().reverse_jacobian()).expect("evaluates");
        let fwd = evaluate(&d, &req.forward_jacobian()).expect("evaluates");
        let what = format!("{what} {}", kind.name());
        let compared = assert_same(&rev, &fwd, &conds, &what);
        // at least 2 outputs x 2 inputs x 2 poles (the rigid model)
        assert!(compared >= 8, "{what}: only {compared} of {}", outs.len());
    }
}

#[test]
fn residue_gradients_match_the_forward_path_on_random_aircraft() {
    for n in [3, 10] {
        let v = random_aircraft(n, 1).unwrap();
        check(&v, &format!("random-{n}"));
    }
}

#[test]
fn residue_gradients_match_the_forward_path_on_maewing2() {
    let v = flexdyn::load(format!(
        "{}/studies/maewing2.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .expect("aircraft file loads");
    check(&v, "maewing2");
}

/// Central differences of f64 evaluations against the reverse-path
/// gradient, for parameters of every kind the pass handles: `A`-local
/// coefficients, the `B` / `C` coefficients (control derivatives,
/// `CQ_delta`, pitch slopes, the generalized mass that scales both) and
/// the forward-differentiated flight condition and mass. Step 1e-4
/// relative (absolute for a zero parameter): truncation ~1e-8 relative.
/// The f64 residues carry round-off: eigenvector errors of about
/// `1.1e-16 cond` with derivative condition numbers up to ~3e6 here (the
/// phugoid, see [`assert_same`]), measured ~3e-11 of `|R|` on the 10-mode
/// phugoid (central differences of one entry moved from -5e-6 to +1e-4 as
/// the step went from 1e-3 to 1e-5). Tolerance: 1e-6 of the larger of the
/// derivative and the gradient's largest entry, plus that round-off over
/// the step, `1e-10 |R| / h` (3x the measured noise). The 10-mode
/// phugoid's small residues (`q_cb_elastic_1`: relative noise above 1e-9)
/// are left to the dual-path comparison above.
#[test]
fn residue_gradients_match_central_differences() {
    let params = [
        "flight.speed",
        "flight.altitude",
        "mass.weight",
        "mass.iyy",
        "reference.chord",
        "rigid.CL_alpha",
        "rigid.CM_q",
        "controls[0].CL",
        "controls[3].CM",
        "controls[1].CD",
        "modes[0].frequency_hz",
        "modes[1].generalized_mass",
        "modes[2].CQ_delta[3]",
        "modes[0].CQ_delta[0]",
        "modes[1].pitch_slope",
        "modes[2].CQ_etadot[0]",
    ];
    for n in [3, 10] {
        let v = random_aircraft(n, 3).unwrap();
        for kind in ModelKind::ALL {
            // the controls' residues (the gust input's reverse gradients
            // are checked against the forward path above, and the forward
            // path against central differences in gust_input.rs)
            let outs: Vec<Output> = residue_outputs(&v, kind)
                .into_iter()
                .filter(|(o, _)| !o.to_string().contains("w_gust"))
                .step_by(3)
                .map(|(o, _)| o)
                .filter(|o| n == 3 || !o.to_string().contains("phugoid"))
                .collect();
            let d = Design::all_parameters(v.clone());
            let e = evaluate(&d, &Request::new(kind, outs.clone()).reverse_jacobian()).unwrap();
            let mut checked = 0;
            for (i, out) in outs.iter().enumerate() {
                let Ok(r) = e.result(i) else { continue };
                let scale = r.gradient.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                for p in params {
                    let k = e.variables.iter().position(|n| n == p).unwrap();
                    let x0 = e.variable_values[k];
                    let h = if x0 == 0.0 { 1e-4 } else { 1e-4 * x0.abs() };
                    let at = |x: f64| {
                        let mut dd = Design::all_parameters(v.clone());
                        dd.set(p, x).unwrap();
                        evaluate(&dd, &Request::new(kind, vec![out.clone()]))
                            .unwrap()
                            .value(0)
                            .unwrap()
                    };
                    let fd = (at(x0 + h) - at(x0 - h)) / (2.0 * h);
                    let g = r.gradient[k];
                    assert!(
                        (g - fd).abs() <= 1e-6 * scale.max(fd.abs()) + 1e-10 * r.value / h,
                        "{n} modes {} {out} d/d{p}: reverse {g:e}, central difference {fd:e}",
                        kind.name()
                    );
                    checked += 1;
                }
            }
            assert!(checked >= 3 * params.len(), "{checked}");
        }
    }
}

/// `Derivatives::Jacobian` takes the forward blocks up to
/// `CROSSOVER_BLOCKS` blocks of 16 seeded variables and the reverse pass
/// above (the two give different rounding, so bitwise equality tells which
/// ran).
#[test]
fn the_jacobian_picks_the_path_by_the_number_of_blocks() {
    use flexdyn::evaluate::CROSSOVER_BLOCKS;
    let v = random_aircraft(3, 1).unwrap();
    let outs = Output::parse_list("short_period.wn, residue(q_cb,delta_1,short_period)").unwrap();
    let all = Design::all_parameters(v.clone());
    let names: Vec<String> = all.variables().iter().map(|x| x.name.clone()).collect();
    let limit = CROSSOVER_BLOCKS * 16;
    assert!(names.len() > limit + 1);
    for (np, reverse) in [(limit, false), (limit + 1, true)] {
        let d = Design::with_variables(v.clone(), &names[..np]).unwrap();
        let req = Request::new(ModelKind::Elastic, outs.clone());
        let auto = evaluate(&d, &req.clone().jacobian())
            .unwrap()
            .jacobian()
            .unwrap();
        let rev = evaluate(&d, &req.clone().reverse_jacobian())
            .unwrap()
            .jacobian()
            .unwrap();
        let fwd = evaluate(&d, &req.forward_jacobian())
            .unwrap()
            .jacobian()
            .unwrap();
        assert_ne!(
            rev, fwd,
            "{np}: the paths round alike, the test cannot tell"
        );
        assert_eq!(auto, if reverse { rev } else { fwd }, "{np} variables");
    }
}

/// The KS damping aggregate (`src/evaluate/adjoint_ks.rs`: one cotangent
/// per grid speed, softmax-weighted damping-ratio cotangents) by the
/// reverse pass against the forward dual path (1e-10 of the largest entry:
/// both are the same first-order formula, summed over 21 speeds in another
/// order) and central differences (step 1e-4 relative; KS with rho = 50 is
/// smooth, truncation ~1e-8 relative; tolerance 1e-6 of the largest entry),
/// at 3 and 10 modes, elastic and SEA.
#[test]
fn ks_gradients_match_the_forward_path_and_central_differences() {
    let ks = "ks_damping(zeta_min=0.02,rho=50,points=21)";
    for n in [3, 10] {
        let v = random_aircraft(n, 1).unwrap();
        for kind in [ModelKind::Elastic, ModelKind::Sea] {
            let req = Request::new(kind, Output::parse_list(ks).unwrap())
                .with_range("30kt..160kt", &v)
                .unwrap();
            let d = Design::all_parameters(v.clone());
            let rev = evaluate(&d, &req.clone().reverse_jacobian()).unwrap();
            let fwd = evaluate(&d, &req.clone().forward_jacobian()).unwrap();
            let (a, b) = (rev.result(0).unwrap(), fwd.result(0).unwrap());
            assert_eq!(a.value, b.value);
            let scale = b.gradient.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            assert!(scale > 0.0);
            for (k, (x, y)) in a.gradient.iter().zip(&b.gradient).enumerate() {
                assert!(
                    (x - y).abs() <= 1e-10 * scale,
                    "{n} {} d/d{}: reverse {x:e}, forward {y:e}",
                    kind.name(),
                    rev.variables[k]
                );
            }
            for p in [
                "flight.altitude",
                "mass.weight",
                "rigid.CM_q",
                "modes[0].frequency_hz",
                "modes[1].CQ_etadot[1]",
            ] {
                let k = rev.variables.iter().position(|x| x == p).unwrap();
                let x0 = rev.variable_values[k];
                let h = 1e-4 * x0.abs().max(1e-3);
                let at = |x: f64| {
                    let mut dd = Design::all_parameters(v.clone());
                    dd.set(p, x).unwrap();
                    evaluate(&dd, &req.clone()).unwrap().value(0).unwrap()
                };
                let fd = (at(x0 + h) - at(x0 - h)) / (2.0 * h);
                assert!(
                    (a.gradient[k] - fd).abs() <= 1e-6 * scale.max(fd.abs()),
                    "{n} {} d/d{p}: reverse {:e}, central difference {fd:e}",
                    kind.name(),
                    a.gradient[k]
                );
            }
        }
    }
}
