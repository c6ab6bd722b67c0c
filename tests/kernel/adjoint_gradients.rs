//! The reverse (adjoint) gradient path of the evaluation
//! (`src/model/adjoint.rs`, `src/evaluate/adjoint.rs`) against the forward
//! dual path (`Derivatives::ForwardJacobian`, independent: dual-number
//! assembly of `A`, SEA residualization in duals) and against central
//! finite differences, on random aircraft with 3 and 10 modes and on the
//! shipped mAEWing1 / mAEWing2 tables, for all three models.

use flexdyn::analysis::flutter::{flutter, resolve, Direction, PointKind, SweepOptions};
use flexdyn::evaluate::sensitivity::point_gradient;
use flexdyn::evaluate::{evaluate, output_names, Design, Evaluation, Output, Request};
use flexdyn::model::ModelKind;
use flexdyn::testing::random_aircraft;
use flexdyn::Vehicle;

fn load(name: &str) -> Vehicle<f64> {
    flexdyn::load(format!(
        "{}/studies/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .expect("aircraft file loads")
}

/// Both paths on the same request; returns (reverse, forward).
fn both(v: &Vehicle<f64>, req: Request) -> (Evaluation, Evaluation) {
    let d = Design::all_parameters(v.clone());
    let rev = evaluate(&d, &req.clone().jacobian()).expect("evaluates");
    let fwd = evaluate(&d, &req.forward_jacobian()).expect("evaluates");
    (rev, fwd)
}

/// Reverse and forward gradients agree to 1e-10 of the gradient's largest
/// entry. Both evaluate the same exact first-order formula; they differ
/// only in the order of rounding: sums of up to n^2 products of size at
/// most max|G| max|dA/dp| (n <= 24 states here), about 1e-13 of the largest
/// entry, and the SEA path's f64 solves (condition of A_eta, ~1e2-1e3 on
/// these aircraft). 1e-10 leaves margin and still catches any wrong term
/// (a missing factor or sign is an O(1) error in some entry). Plus an
/// absolute floor of 1e-13 |y| per unit of parameter: outputs whose
/// gradient is zero in exact arithmetic (the damping ratio of a real root
/// is -1 or 1 whatever the parameters) come out at rounding level (1e-17
/// to 1e-15 here) on one path and exactly 0 on the other.
/// Returns the number of outputs compared.
fn assert_same(rev: &Evaluation, fwd: &Evaluation, what: &str) -> usize {
    assert_eq!(rev.variables, fwd.variables);
    let mut compared = 0;
    for (i, out) in rev.outputs.iter().enumerate() {
        let (Ok(a), Ok(b)) = (rev.result(i), fwd.result(i)) else {
            // a repeated / ill-conditioned pole or no crossing: the same
            // typed error on both paths
            assert_eq!(
                rev.result(i).is_ok(),
                fwd.result(i).is_ok(),
                "{what} {out}: one path failed"
            );
            continue;
        };
        assert_eq!(a.value, b.value, "{what} {out}: values differ");
        let scale = b.gradient.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for (k, (x, y)) in a.gradient.iter().zip(&b.gradient).enumerate() {
            assert!(
                (x - y).abs() <= 1e-10 * scale + 1e-13 * b.value.abs(),
                "{what} {out} d/d{}: reverse {x:e}, forward {y:e} (scale {scale:e})",
                rev.variables[k]
            );
        }
        compared += 1;
    }
    compared
}

/// Every pole quantity of every identified mode, and two `A` entries.
fn pole_outputs(v: &Vehicle<f64>, kind: ModelKind) -> Vec<Output> {
    let mut names: Vec<String> = output_names(v, kind)
        .expect("model builds")
        .into_iter()
        .filter(|n| n.contains('.'))
        .collect();
    names.push("A[alpha,q]".into());
    names.push("A[q,alpha]".into());
    names
        .iter()
        .map(|n| n.parse().expect("valid output"))
        .collect()
}

#[test]
fn pole_gradients_match_the_forward_path_on_random_aircraft() {
    for n in [3, 10] {
        for seed in [1, 2] {
            let v = random_aircraft(n, seed).unwrap();
            for kind in ModelKind::ALL {
                let (rev, fwd) = both(&v, Request::new(kind, pole_outputs(&v, kind)));
                let what = format!("random-{n} seed {seed} {}", kind.name());
                let compared = assert_same(&rev, &fwd, &what);
                // rigid: 2 poles x 5 quantities + 2 entries at least
                assert!(compared >= 12, "{what}: only {compared} outputs compared");
            }
        }
    }
}

#[test]
fn pole_gradients_match_the_forward_path_on_shipped_aircraft() {
    // mAEWing2 has non-zero drag derivatives (the random aircraft do not)
    for name in ["maewing1", "maewing2"] {
        let v = load(name);
        for kind in ModelKind::ALL {
            let (rev, fwd) = both(&v, Request::new(kind, pole_outputs(&v, kind)));
            assert!(assert_same(&rev, &fwd, name) >= 12);
        }
    }
}

#[test]
fn crossing_gradients_match_the_forward_path() {
    for n in [3, 10] {
        let v = random_aircraft(n, 1).unwrap();
        for kind in [ModelKind::Elastic, ModelKind::Sea] {
            let outs = Output::parse_list(
                "flutter.speed, flutter.frequency_hz, divergence.speed, flutter[1].speed",
            )
            .unwrap();
            let req = Request::new(kind, outs)
                .with_range("30kt..160kt", &v)
                .unwrap();
            let (rev, fwd) = both(&v, req);
            let what = format!("random-{n} {}", kind.name());
            let compared = assert_same(&rev, &fwd, &what);
            if kind == ModelKind::Elastic {
                // the random aircraft flutter in 30-160 kt (benches/scaling.rs)
                assert!(compared >= 2, "{what}: {compared}");
            }
        }
    }
}

/// Central differences of f64 evaluations against the reverse-path
/// gradient of poles, for one parameter of each kind the pass handles
/// (local coefficients by hand, the rest forward). Step 1e-6 relative
/// (absolute for |p| < 1): truncation ~1e-12, round-off of the eigenvalues
/// (~1e-14 relative) over the step ~1e-8; tolerance 1e-6 of the larger of
/// the derivative and the gradient's largest entry.
#[test]
fn pole_gradients_match_central_differences() {
    let params = [
        "flight.speed",
        "flight.altitude",
        "mass.weight",
        "mass.iyy",
        "reference.area",
        "reference.chord",
        "rigid.CL_alpha",
        "rigid.CM_q",
        "rigid.CD_0",
        "rigid.CD_alpha",
        "rigid.CD_q",
        "modes[0].frequency_hz",
        "modes[0].damping",
        "modes[1].generalized_mass",
        "modes[1].CL_etadot",
        "modes[2].CM_eta",
        "modes[2].CQ_q",
        "modes[0].CQ_alpha",
        "modes[1].CQ_eta[2]",
        "modes[2].CQ_etadot[0]",
        "modes[1].CQ_eta[1]",
    ];
    let v = random_aircraft(3, 3).unwrap();
    for kind in ModelKind::ALL {
        let outs = pole_outputs(&v, kind);
        let d = Design::all_parameters(v.clone());
        let e = evaluate(&d, &Request::new(kind, outs.clone()).jacobian()).unwrap();
        let mut checked = 0;
        for (i, out) in outs.iter().enumerate() {
            let Ok(r) = e.result(i) else { continue };
            let scale = r.gradient.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            for p in params {
                let k = e.variables.iter().position(|n| n == p).unwrap();
                let x0 = e.variable_values[k];
                let h = 1e-6 * x0.abs().max(1.0);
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
                    (g - fd).abs() <= 1e-6 * scale.max(fd.abs()),
                    "{} {out} d/d{p}: reverse {g:e}, central difference {fd:e}",
                    kind.name()
                );
                checked += 1;
            }
        }
        assert!(checked >= 12 * params.len(), "{checked}");
    }
}

/// The flutter point's gradient (reverse path, `point_gradient`) against
/// central differences of re-solved crossings (`resolve` to 1e-13 of the
/// speed), random aircraft with 3 modes, every parameter that reaches `A`.
/// Fourth-order stencil with step 1e-3 relative (absolute below 1):
/// truncation ~h^4 |f^(5)|, round-off of Re lambda (~1e-11) over the step;
/// tolerance 1e-5 of the larger of the entry and 1e-4 of the largest entry
/// (as tests/flutter_gradients.rs, which checks the shipped aircraft).
#[test]
fn flutter_point_gradient_matches_central_differences() {
    let v = random_aircraft(3, 1).unwrap();
    let kt = v.units.speed_per_kt();
    let s = flutter(
        &v,
        ModelKind::Elastic,
        &SweepOptions::new(30.0 * kt, 160.0 * kt, 1.0 * kt),
        &mut |_, _| {},
    )
    .unwrap();
    let p = s
        .points
        .into_iter()
        .find(|p| p.kind == PointKind::Flutter && p.direction == Direction::Destabilizing)
        .expect("a flutter crossing in 30-160 kt");
    let g = point_gradient(&v, ModelKind::Elastic, &p).unwrap();
    let gmax = g.speed.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let fmax = g.frequency_hz.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let mut checked = 0;
    for (k, prm) in v.params().iter().enumerate() {
        if !flexdyn::model::enters_state_matrix(v.param_paths()[k].0) || prm.name == "flight.speed"
        {
            // exactly zero on both paths (checked against the forward
            // path in crossing_gradients_match_the_forward_path)
            continue;
        }
        let h = 1e-3 * prm.value.abs().max(1.0);
        let solve = |x: f64| {
            let vk = v.with_param(&prm.name, x).unwrap();
            let q = resolve(&vk, ModelKind::Elastic, &p, 1e-13 * p.speed).unwrap();
            assert!(q.converged, "{}", prm.name);
            (q.speed, q.frequency_hz)
        };
        let (p1, m1, p2, m2) = (
            solve(prm.value + h),
            solve(prm.value - h),
            solve(prm.value + 2.0 * h),
            solve(prm.value - 2.0 * h),
        );
        let fd = |a: f64, b: f64, c: f64, d: f64| (8.0 * (a - b) - (c - d)) / (12.0 * h);
        let fd_v = fd(p1.0, m1.0, p2.0, m2.0);
        let fd_f = fd(p1.1, m1.1, p2.1, m2.1);
        for (exact, fd, max, what) in [
            (g.speed[k], fd_v, gmax, "speed"),
            (g.frequency_hz[k], fd_f, fmax, "frequency"),
        ] {
            let tol = 1e-5 * exact.abs().max(1e-4 * max);
            assert!(
                (exact - fd).abs() <= tol,
                "{what} d/d{}: reverse {exact:e}, central difference {fd:e}",
                prm.name
            );
        }
        checked += 1;
    }
    assert!(checked > 30, "{checked}");
}

/// The reverse pass itself (`flexdyn::model::adjoint`) for a random
/// cotangent `G` on each model's `A`: the local cotangents equal
/// `d <G, A(p)> / dp` by one `Dual64` assembly per parameter (SEA: the
/// residualization in duals), and for the other parameters the open-loop
/// cotangent (SEA: `residualization_adjoint`) contracted with the dual
/// open-loop `A` gives the same derivative. Tolerance 1e-11 of the largest
/// derivative: the same sums in another order (SEA: plus f64 solves with
/// `A_eta`, condition ~1e2 here).
#[test]
fn reverse_pass_matches_dual_assembly_for_a_random_cotangent() {
    use flexdyn::model::adjoint::{
        contract, is_local, local_cotangent, open_cotangent, open_kind, registry_vector,
    };
    use flexdyn::model::state_matrix;
    use num_dual::Dual64;
    for n in [3, 10] {
        let v = random_aircraft(n, 5).unwrap();
        let params = v.param_paths();
        let mut rng = flexdyn::testing::Rng(7 + n as u64);
        for kind in ModelKind::ALL {
            let a = state_matrix(&v, kind).unwrap();
            let g = rng.matrix(a.nrows(), a.ncols());
            let a_open = state_matrix(&v, open_kind(kind)).unwrap();
            let g_open = open_cotangent(&v, kind, &a_open, &g).unwrap();
            let bar = registry_vector(&v, &local_cotangent(&v, &g_open).unwrap());
            assert_eq!(bar.len(), params.len());
            let mut exact = Vec::new();
            let mut reverse = Vec::new();
            for (k, (path, _)) in params.iter().enumerate() {
                let vd = v.lift(&mut |i, _, x| {
                    if i == k {
                        Dual64::from(x).derivative()
                    } else {
                        Dual64::from(x)
                    }
                });
                exact.push(contract(&g, &state_matrix(&vd, kind).unwrap()).eps);
                reverse.push(if is_local(*path) {
                    bar[k]
                } else {
                    assert_eq!(bar[k], 0.0, "{path}");
                    contract(&g_open, &state_matrix(&vd, open_kind(kind)).unwrap()).eps
                });
            }
            let scale = exact.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            assert!(scale > 0.0);
            let mut local = 0;
            for (k, (x, y)) in reverse.iter().zip(&exact).enumerate() {
                assert!(
                    (x - y).abs() <= 1e-11 * scale,
                    "random-{n} {} d<G,A>/d{}: reverse {x:e}, dual {y:e}",
                    kind.name(),
                    params[k].0
                );
                local += usize::from(is_local(params[k].0) && y.abs() > 0.0);
            }
            // local coefficients that reach this A (so the comparison is not
            // vacuous): the 7 rigid ones; elastic: also all 9 + 2n modal ones
            // per mode; SEA: not those of the etadot columns (damping,
            // CL_etadot, CM_etadot, CQ_etadot[j]: residualized away)
            let expect = match kind {
                ModelKind::Rigid => 7,
                ModelKind::Elastic => 7 + n * (9 + 2 * n),
                ModelKind::Sea => 7 + n * (6 + n),
            };
            assert_eq!(local, expect, "random-{n} {}", kind.name());
        }
    }
}
