//! Static output feedback (issue 14 parts 4 and 5): `[[feedback]]` loops
//! close every model in assembly, so the closed loop's poles, flutter speed
//! and KS damping go through the evaluation path with exact derivatives
//! with respect to the gains and blend weights.

use flexdyn::evaluate::{evaluate, Design, Output, Request};
use flexdyn::model::{assemble, ModelKind};
use flexdyn::vehicle::Vehicle;
use nalgebra::DMatrix;
use num_complex::Complex;

const FILE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/studies/maewing2_feedback.toml"
);

fn vehicle(gain: f64, blend: [f64; 2]) -> Vehicle<f64> {
    let mut v = flexdyn::load(FILE).unwrap();
    v.feedback[0].gain = gain;
    v.feedback[0].blend = blend.to_vec();
    v
}

/// Eigenvalues sorted by (re, im) for comparison.
fn sorted_eigs(a: &DMatrix<f64>) -> Vec<Complex<f64>> {
    let mut e = flexdyn::linalg::eigen(a).unwrap().values;
    e.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
    e
}

/// Closed-loop poles (every model, at two speeds) equal the eigenvalues of
/// `A + B K C` formed independently from the open-loop model (gain 0) and
/// the loop written out by hand; for the SEA model (D != 0 on `theta_cb`)
/// `A + B (I - K D)^-1 K C`. Tolerance 1e-9 of the spectral radius
/// (eigenvalue round-off of a 10x10 nonnormal matrix, ~1e-12, with room).
#[test]
fn closed_loop_poles_are_eigenvalues_of_a_plus_bkc() {
    for (output, kind) in [
        ("q_cb", ModelKind::Elastic),
        ("q_cb", ModelKind::Sea),
        ("theta_cb", ModelKind::Sea),
        ("q", ModelKind::Rigid),
    ] {
        for speed in [80.0, 140.0] {
            let mut cl = vehicle(-0.04, [1.0, 0.6]);
            cl.feedback[0].output = output.into();
            cl.flight.speed = speed;
            let mut open = cl.clone();
            open.feedback[0].gain = 0.0;
            let m = assemble(&open, kind).unwrap();
            let o = m.output_index(output).unwrap();
            // K: 5 controls x outputs; delta_4, delta_5 = inputs 3, 4
            let mut k = DMatrix::zeros(m.b.ncols(), m.c.nrows());
            k[(3, o)] = -0.04 * 1.0;
            k[(4, o)] = -0.04 * 0.6;
            let i = DMatrix::identity(m.b.ncols(), m.b.ncols());
            let minv = (i - &k * &m.d).try_inverse().unwrap();
            let want = &m.a + &m.b * minv * &k * &m.c;
            let got = assemble(&cl, kind).unwrap();
            let (ew, eg) = (sorted_eigs(&want), sorted_eigs(&got.a));
            let rho = ew.iter().map(|z| z.norm()).fold(0.0, f64::max);
            for (a, b) in ew.iter().zip(&eg) {
                assert!(
                    (a - b).norm() <= 1e-9 * rho,
                    "{output} {kind:?} {speed}: {a} vs {b}"
                );
            }
            // and the loop changes the poles (it is not a no-op)
            let e0 = sorted_eigs(&m.a);
            let moved = e0
                .iter()
                .zip(&eg)
                .map(|(a, b)| (a - b).norm())
                .fold(0.0, f64::max);
            assert!(
                moved > 1e-6 * rho,
                "{output} {kind:?}: the loop did not move the poles"
            );
            if kind == ModelKind::Sea && output == "theta_cb" {
                assert!(m.d[(o, 3)] != 0.0, "this case exercises D != 0");
            }
        }
    }
}

/// Exact gradients of closed-loop outputs with respect to the gain and a
/// blend weight against central differences: a pole's damping, the
/// flutter speed (sweep crossing, implicit function theorem) and the KS
/// damping aggregate. Step 1e-6 (gain 0.003, blend 0.6); tolerance 1e-5 relative for
/// the pole, 1e-4 for sweep outputs (crossing solver tolerance in the FD).
#[test]
fn closed_loop_gradients_match_finite_differences() {
    // gain -0.003: the loop moves BFF from 65.7 kt to ~70 kt (it stays in range)
    let v = vehicle(-0.003, [1.0, 0.6]);
    let names = ["feedback[0].gain", "feedback[0].blend[1]"];
    let outputs = Output::parse_list(
        "aeroelastic_1.zeta, flutter.speed, ks_damping(zeta_min=0.02,rho=50,points=31)",
    )
    .unwrap();
    let req = Request::new(ModelKind::Elastic, outputs)
        .with_range("40kt..140kt", &v)
        .unwrap();
    let d = Design::with_variables(v.clone(), &names).unwrap();
    // closed loop: the gain reaches A, so it is seeded for eigenvalue outputs
    assert!(d.variables().iter().all(|x| x.enters_state_matrix));
    let e = evaluate(&d, &req.clone().jacobian()).unwrap();
    let j = e.jacobian().unwrap();
    let x0 = d.values();
    for (k, name) in names.iter().enumerate() {
        let h = 1e-6;
        let f = |s: f64| {
            let mut dd = d.clone();
            let mut x = x0.clone();
            x[k] += s * h;
            dd.set_values(&x).unwrap();
            evaluate(&dd, &req).unwrap().values().unwrap()
        };
        let (p, m) = (f(1.0), f(-1.0));
        for i in 0..3 {
            let fd = (p[i] - m[i]) / (2.0 * h);
            let g = j[(i, k)];
            let tol = if i == 0 { 1e-5 } else { 1e-4 };
            assert!(
                (g - fd).abs() <= tol * g.abs().max(fd.abs()) + 1e-12,
                "d {} / d {name}: exact {g}, finite difference {fd}",
                e.outputs[i]
            );
            assert!(g != 0.0, "d {} / d {name} is zero", e.outputs[i]);
        }
    }
}

/// The aircraft file's `[[feedback]]` errors name the field.
#[test]
fn bad_feedback_sections_are_typed_errors() {
    let text = std::fs::read_to_string(FILE).unwrap();
    for (from, to, want) in [
        (
            "output = \"q_cb\"",
            "output = \"q_cbb\"",
            "feedback[0].output",
        ),
        ("\"delta_5\"]", "\"delta_6\"]", "feedback[0].controls[1]"),
        ("blend = [1.0, 1.0]", "blend = [1.0]", "feedback[0].blend"),
        ("gain = 0.0", "gain = 0.0\ngian = 1.0", "gian"),
    ] {
        assert!(text.contains(from), "{from}");
        let bad = text.replace(from, to);
        let e = flexdyn::parse("bad.toml", &bad, None)
            .unwrap_err()
            .to_string();
        assert!(e.contains(want), "{e}");
    }
    // a file without the output the model needs: typed error at assembly
    let mut v = vehicle(0.1, [1.0, 1.0]);
    v.feedback[0].output = "eta_3".into();
    let e = assemble(&v, ModelKind::Rigid).unwrap_err().to_string();
    assert!(e.contains("feedback[0].output"), "{e}");
}

/// The registry and the file writer know the loop: names, round trip.
#[test]
fn feedback_parameters_are_registry_parameters_and_round_trip() {
    let v = vehicle(-0.04, [1.0, 0.6]);
    assert_eq!(v.param("feedback[0].gain"), Some(-0.04));
    assert_eq!(v.param("feedback[0].blend[1]"), Some(0.6));
    let text = flexdyn::vehicle::write::to_toml(&v, "round trip");
    let w = flexdyn::parse("w.toml", &text, None).unwrap();
    assert_eq!(w.feedback, v.feedback);
}

/// The feedback study: minimize `||K||_F^2 = gain^2 (1 + b^2)` over the gain
/// and the blend weight `b` of the `q_cb -> delta_4 + b delta_5` loop,
/// subject to the closed loop's KS damping margin over 40..100 kt. Gradients
/// against finite differences at the start; the optimum against an
/// exhaustive grid over (gain, b) and a finer grid around it.
#[test]
fn minimum_effort_loop_with_ks_margin_matches_grid_search() {
    use flexdyn::optimize::{
        check_derivatives_fd, minimize_sqp, DesignObjective, DesignProblem, EffortProblem,
        OutputConstraint, SqpOptions, Status,
    };
    const KS: &str = "ks_damping(zeta_min=0.005,rho=400,points=41)";
    let v = vehicle(0.0, [1.0, 1.0]);
    let mut d = Design::new(v.clone());
    d.add("feedback[0].gain", -0.012, 0.0, Some(0.01)).unwrap();
    d.add("feedback[0].blend[1]", 0.0, 3.0, Some(1.0)).unwrap();
    let ks: Output = KS.parse().unwrap();
    let cons = vec![OutputConstraint {
        output: ks.clone(),
        range: Some("40kt..100kt".into()),
        lower: f64::NEG_INFINITY,
        upper: 0.0,
        at: None,
    }];
    let inner =
        DesignProblem::new(d, ModelKind::Elastic, DesignObjective::Minimize(ks), cons).unwrap();
    let p = EffortProblem::new(inner).unwrap();
    // FD check away from gain 0 (where the effort's blend gradient is 0):
    // KS is a smooth aggregate with exact first-order eigenvalue lifts;
    // 1e-5 relative covers the FD truncation at the default step.
    let zc = [-0.5, 1.2];
    let chk = check_derivatives_fd(&p, &zc, None).unwrap();
    for f in &chk.functions {
        assert!(f.max_relative_error < 1e-5, "{chk:?}");
    }
    let sol = minimize_sqp(&p, &p.inner().z0(), &SqpOptions::default(), vec![]).unwrap();
    assert_eq!(sol.status, Status::Converged, "{}", sol.message);
    let x = p.inner().to_physical(&sol.x);
    let effort = |g: f64, b: f64| g * g * (1.0 + b * b);
    // KS of the closed loop by a fresh evaluation (not the adapter)
    let ks_at = |g: f64, b: f64| {
        let w = vehicle(g, [1.0, b]);
        let req = Request::new(ModelKind::Elastic, Output::parse_list(KS).unwrap())
            .with_range("40kt..100kt", &w)
            .unwrap();
        evaluate(&Design::new(w), &req).unwrap().value(0).unwrap()
    };
    let e_opt = effort(x[0], x[1]);
    // the margin is what costs effort: active at the optimum (SQP
    // feasibility 1e-6 on a bound of 0: absolute in KS)
    let k_opt = ks_at(x[0], x[1]);
    assert!(k_opt <= 1e-6 && k_opt > -1e-4, "KS at optimum {k_opt}");
    let grid = |g0: f64, g1: f64, b0: f64, b1: f64, n: usize| {
        let mut best = (f64::INFINITY, 0.0, 0.0);
        for i in 0..n {
            for j in 0..n {
                let g = g0 + (g1 - g0) * i as f64 / (n - 1) as f64;
                let b = b0 + (b1 - b0) * j as f64 / (n - 1) as f64;
                let e = effort(g, b);
                if e < best.0 && ks_at(g, b) <= 0.0 {
                    best = (e, g, b);
                }
            }
        }
        best
    };
    // coarse grid: gain step 3e-4, b step 0.1
    let (eg, gg, bg) = grid(-0.012, 0.0, 0.0, 3.0, 41);
    assert!(eg.is_finite());
    assert!(
        eg >= e_opt * (1.0 - 1e-6),
        "grid {eg} at ({gg}, {bg}) beats SQP {e_opt} at {x:?}"
    );
    // ... and resolves it to its spacing: effort ~ gain^2, a gain step of
    // 3e-4 at gain ~4e-3 is 15 % in effort. (The effort is nearly flat
    // along the KS boundary in b, so the grid's b is not compared.)
    assert!(
        eg <= e_opt * 1.2,
        "grid {eg} at ({gg}, {bg}) vs SQP {e_opt} at {x:?}"
    );
    // fine grid around the optimum: nothing feasible is cheaper by more than
    // the SQP's feasibility slack (1e-6 in KS times dE/dKS ~ 1e-3 relative)
    let (ef, gf, bf) = grid(
        x[0] - 6e-4,
        (x[0] + 6e-4).min(0.0),
        x[1] - 0.2,
        x[1] + 0.2,
        31,
    );
    assert!(
        ef >= e_opt * (1.0 - 1e-3),
        "fine grid {ef} at ({gf}, {bf}) beats SQP {e_opt}"
    );
    eprintln!(
        "min effort: gain {:.6}, b {:.4}, ||K||^2 {e_opt:.3e}, {} iterations; grid {eg:.3e} at ({gg:.5}, {bg:.2})",
        x[0], x[1], sol.iterations
    );
}

/// A loop may feed back an accelerometer `nz(x=..,y=..)` (gust-load
/// alleviation): the loop declares it, so the models carry it as an output
/// (its `C`, `D` rows from the open-loop rows, D != 0: the flap's own lift
/// accelerates the point), and the closed loop is `A + B (I - K D)^-1 K C`
/// formed here from the open loop (gain 0). Every model, Geri's
/// geometry-derived file with a wing-tip accelerometer on the outboard pair;
/// tolerance 1e-9 of the spectral radius, as above. A malformed
/// accelerometer is a field error.
#[test]
fn an_accelerometer_is_a_feedback_output() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/geri.toml");
    let text = std::fs::read_to_string(path).unwrap()
        + "\n[[feedback]]\noutput = \"nz(x=0.8,y=4.5)\"\ncontrols = [\"delta_4\"]\ngain = -0.002\n";
    let cl = flexdyn::parse("geri+nz.toml", &text, None).unwrap();
    assert_eq!(cl.accelerometers.len(), 1);
    for kind in [ModelKind::Rigid, ModelKind::Elastic, ModelKind::Sea] {
        let mut open = cl.clone();
        open.feedback[0].gain = 0.0;
        let m = assemble(&open, kind).unwrap();
        let o = m
            .output_index("nz(x=0.8,y=4.5)")
            .expect("the loop's accelerometer");
        let j = 3; // delta_4
        assert!(m.d[(o, j)] != 0.0, "{kind:?}: D != 0");
        let mut k = DMatrix::zeros(m.b.ncols(), m.c.nrows());
        k[(j, o)] = -0.002;
        let i = DMatrix::identity(m.b.ncols(), m.b.ncols());
        let want = &m.a + &m.b * (i - &k * &m.d).try_inverse().unwrap() * &k * &m.c;
        let got = assemble(&cl, kind).unwrap();
        let (ew, eg) = (sorted_eigs(&want), sorted_eigs(&got.a));
        let rho = ew.iter().map(|z| z.norm()).fold(0.0, f64::max);
        for (a, b) in ew.iter().zip(&eg) {
            assert!((a - b).norm() <= 1e-9 * rho, "{kind:?}: {a} vs {b}");
        }
        let moved = sorted_eigs(&m.a)
            .iter()
            .zip(&eg)
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        assert!(
            moved > 1e-6 * rho,
            "{kind:?}: the loop did not move the poles"
        );
    }
    let bad = text.replace("nz(x=0.8,y=4.5)", "nz(x=0.8)");
    let e = flexdyn::parse("x.toml", &bad, None)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("feedback[0].output") && e.contains("nz(x=<length>,y=<length>)"),
        "{e}"
    );
}
