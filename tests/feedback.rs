//! Static output feedback (issue 14 parts 4 and 5): `[[feedback]]` loops
//! close every model in assembly, so the closed loop's poles, flutter speed
//! and KS damping go through the evaluation path with exact derivatives
//! with respect to the gains and blend weights.

use flexdyn::evaluate::{evaluate, Design, Output, Request};
use flexdyn::model::{assemble, ModelKind};
use flexdyn::vehicle::Vehicle;
use nalgebra::DMatrix;
use num_complex::Complex;

const FILE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/maewing2_feedback.toml");

fn vehicle(gain: f64, blend: [f64; 2]) -> Vehicle<f64> {
    let mut v = flexdyn::vehicle::load(FILE).unwrap();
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
            let moved = e0.iter().zip(&eg).map(|(a, b)| (a - b).norm()).fold(0.0, f64::max);
            assert!(moved > 1e-6 * rho, "{output} {kind:?}: the loop did not move the poles");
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
        ("output = \"q_cb\"", "output = \"q_cbb\"", "feedback[0].output"),
        ("\"delta_5\"]", "\"delta_6\"]", "feedback[0].controls[1]"),
        ("blend = [1.0, 1.0]", "blend = [1.0]", "feedback[0].blend"),
        ("gain = 0.0", "gain = 0.0\ngian = 1.0", "gian"),
    ] {
        assert!(text.contains(from), "{from}");
        let bad = text.replace(from, to);
        let e = flexdyn::vehicle::parse("bad.toml", &bad, None)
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
    let w = flexdyn::vehicle::parse("w.toml", &text, None).unwrap();
    assert_eq!(w.feedback, v.feedback);
}
