//! Accelerometer outputs `nz(x=..,y=..)` (src/model/accelerometer.rs):
//! the acceleration the output reports is the time derivative of the
//! velocities the states give, at the point, with the mode shapes
//! interpolated independently here; the roll term of six-DOF models; exact
//! gradients; and errors naming the accelerometer.

use flexdyn::analysis::response::simulate;
use flexdyn::evaluate::{Design, Output, Request};
use flexdyn::model::accelerometer::with_requested;
use flexdyn::model::{assemble, ModelKind, StateSpace};
use flexdyn::Vehicle;

fn load(p: &str) -> Vehicle<f64> {
    flexdyn::load(format!("{}/{p}", env!("CARGO_MANIFEST_DIR"))).expect("shipped file loads")
}

/// Linear interpolation of `v` over the stations `ys` at `y`, written
/// here independently of the crate's.
fn lerp(ys: &[f64], v: &[f64], y: f64) -> f64 {
    let k = (0..ys.len() - 1)
        .find(|&k| y <= ys[k + 1])
        .expect("inside the stations");
    let t = (y - ys[k]) / (ys[k + 1] - ys[k]);
    v[k] + (v[k + 1] - v[k]) * t
}

/// The model with every state as an output and no feedthrough: the state
/// history of the same simulation.
fn states_only(m: &StateSpace<f64>) -> StateSpace<f64> {
    let n = m.n_states();
    let mut s = m.clone();
    s.c = nalgebra::DMatrix::identity(n, n);
    s.d = nalgebra::DMatrix::zeros(n, m.inputs.len());
    s.outputs = m.states.clone();
    s
}

/// On Geri's longitudinal model with its FEM shapes, the accelerometer at
/// a wing point reads `V alphadot - V q + x qdot + sum_i phi_i etaddot_i`
/// with `phi_i = -(plunge - twist (x_cg + x - x_axis))` at the point: the
/// output of a step response against central differences of the state
/// history of the same simulation (dt = 1e-5 s; the differences' error
/// `dt^2 x''' / 6` is below 1e-4 of the peak for modes up to 33 Hz), to
/// 2e-3 of the output's peak, for the fully elastic model at two points
/// and the rigid model (no mode terms).
#[test]
fn nz_is_the_derivative_of_the_velocities_at_the_point() {
    let v = load("studies/geri_schmidt.toml");
    let x_cg = v.geometry.as_ref().expect("geometry").x_ref;
    for (kind, x, y) in [
        (ModelKind::Elastic, 0.5, 4.0),
        (ModelKind::Elastic, -0.3, -2.5),
        (ModelKind::Rigid, 0.8, 0.0),
    ] {
        let name = format!("nz(x={x},y={y})");
        let w = with_requested(&v, &[&name])
            .expect("valid")
            .expect("an accelerometer");
        let m = assemble(&w, kind).expect("model builds");
        let k = m.output_index(&name).expect("the accelerometer output");
        let j = m.input_index("delta_4").expect("flap");
        let dt = 1e-5;
        let n = 20_000;
        let mut row = vec![0.0; m.inputs.len()];
        row[j] = 0.01;
        let u = vec![row; n];
        let out = simulate(&m, &u, dt).expect("simulates");
        let st = simulate(&states_only(&m), &u, dt).expect("simulates");
        let s = |name: &str| m.state_index(name).expect("state");
        let d = |i: usize, t: usize| (st.y[i][t + 1] - st.y[i][t - 1]) / (2.0 * dt);
        let speed = m.speed;
        let phis: Vec<(usize, f64)> = v
            .modes
            .iter()
            .enumerate()
            .filter_map(|(i, mode)| {
                let e = m.state_index(&format!("etadot_{}", i + 1))?;
                let sh = mode.shape.as_ref().expect("shape");
                let up = lerp(&sh.y, &sh.plunge, y)
                    - lerp(&sh.y, &sh.twist, y) * (x_cg + x - lerp(&sh.y, &sh.x_axis, y));
                Some((e, -up))
            })
            .collect();
        assert_eq!(phis.is_empty(), kind == ModelKind::Rigid);
        let peak = out.y[k].iter().fold(0.0f64, |a, b| a.max(b.abs()));
        assert!(peak > 0.0);
        for t in (50..n - 1).step_by(997) {
            let mut want = speed * d(s("alpha"), t) - speed * st.y[s("q")][t] + x * d(s("q"), t);
            for (e, phi) in &phis {
                want += phi * d(*e, t);
            }
            assert!(
                (out.y[k][t] - want).abs() <= 2e-3 * peak,
                "{kind} {name} t = {}: output {} vs differentiated states {want}",
                t as f64 * dt,
                out.y[k][t]
            );
        }
    }
}

/// `nz_cg`, the acceleration of the mean axes' origin, reads
/// `V alphadot - V q` with no modal term, from the states' own history (as above, to
/// 2e-3 of the peak), on mAEWing2, whose modes have no shapes (an
/// `nz(x=..,y=..)` there is an error), in the fully elastic model, where the
/// modes still move it through the aerodynamic forces: its response to a
/// flap step differs from the rigid model's by more than 5 % of the peak.
#[test]
fn nz_cg_is_the_mean_axis_acceleration() {
    let v = load("studies/maewing2.toml");
    assert!(with_requested(&v, &["nz(x=0,y=0)"])
        .ok()
        .flatten()
        .and_then(|w| assemble(&w, ModelKind::Elastic).ok())
        .is_none());
    let w = with_requested(&v, &["nz_cg"]).unwrap().unwrap();
    let dt = 1e-5;
    let n = 20_000;
    let mut peaks = Vec::new();
    let mut histories = Vec::new();
    for kind in [ModelKind::Elastic, ModelKind::Rigid] {
        let m = assemble(&w, kind).expect("model builds");
        let k = m.output_index("nz_cg").expect("nz_cg");
        let j = m.input_index("delta_4").expect("flap");
        let mut row = vec![0.0; m.inputs.len()];
        row[j] = 0.01;
        let u = vec![row; n];
        let out = simulate(&m, &u, dt).expect("simulates");
        let st = simulate(&states_only(&m), &u, dt).expect("simulates");
        let s = |name: &str| m.state_index(name).expect("state");
        let d = |i: usize, t: usize| (st.y[i][t + 1] - st.y[i][t - 1]) / (2.0 * dt);
        let peak = out.y[k].iter().fold(0.0f64, |a, b| a.max(b.abs()));
        for t in (50..n - 1).step_by(997) {
            let want = m.speed * d(s("alpha"), t) - m.speed * st.y[s("q")][t];
            assert!(
                (out.y[k][t] - want).abs() <= 2e-3 * peak,
                "{kind} t = {}: {} vs {want}",
                t as f64 * dt,
                out.y[k][t]
            );
        }
        peaks.push(peak);
        histories.push(out.y[k].clone());
    }
    let diff = histories[0]
        .iter()
        .zip(&histories[1])
        .fold(0.0f64, |a, (e, r)| a.max((e - r).abs()));
    assert!(
        diff > 0.05 * peaks[0],
        "elastic and rigid nz_cg differ: {diff}"
    );
}

/// In a six-DOF model a point off the centerline also feels the roll
/// acceleration: two accelerometers `y` apart at the same `x` differ by `y
/// pdot` plus their mode-shape terms; on the rigid model by `y pdot`
/// alone, rows of `A` and `B` exactly (1e-12 of the row).
#[test]
fn off_centerline_accelerometers_feel_the_roll_acceleration() {
    let v = load("studies/geri_6dof.toml");
    let names = ["nz(x=0.2,y=0)", "nz(x=0.2,y=3)"];
    let w = with_requested(&v, &names)
        .expect("valid")
        .expect("accelerometers");
    let m = assemble(&w, ModelKind::Rigid).expect("model builds");
    let (a, b) = (
        m.output_index(names[0]).expect("output"),
        m.output_index(names[1]).expect("output"),
    );
    let p = m.state_index("p").expect("p state");
    let c = m.c.row(b) - m.c.row(a);
    let d = m.d.row(b) - m.d.row(a);
    let (cw, dw) = (m.a.row(p) * 3.0, m.b.row(p) * 3.0);
    assert!((&c - &cw).amax() <= 1e-12 * cw.amax().max(1.0));
    assert!((&d - &dw).amax() <= 1e-12 * dw.amax().max(1.0));
    // an antisymmetric flap rolls the aircraft: the two points differ
    let j = m.input_index("delta_a4").expect("aileron pair");
    assert!(d[j].abs() > 0.0);
    // and the elastic and SEA models build with the shapes
    for kind in [ModelKind::Elastic, ModelKind::Sea] {
        let m = assemble(&w, kind).expect("model builds");
        assert!(m.output_index(names[1]).is_some());
    }
}

/// Exact gradients of accelerometer outputs (dual path; the reverse pass
/// steps aside for them) against central differences, relative step 1e-4
/// (truncation ~1e-8 relative; a 1e-6 step leaves the residue's round-off,
/// 1e-12 of 5.7e3 over the step, at 2e-5 of the derivative), bound 1e-6 of
/// the gradient's scale.
#[test]
fn accelerometer_gradients_match_finite_differences() {
    let v = load("studies/geri_schmidt.toml");
    let vars = [
        "rigid.CL_alpha",
        "modes[0].CQ_alpha",
        "modes[0].shape.plunge[30]",
        "modes[0].shape.twist[30]",
        "flight.speed",
    ];
    let outs = Output::parse_list(
        "residue(nz(x=0.5,y=4),delta_4,short_period),D[nz(x=0.5,y=4),w_gust],C[nz(x=0.5,y=4),q]",
    )
    .expect("outputs parse");
    let design = Design::with_variables(v.clone(), &vars).expect("variables exist");
    for req in [
        Request::new(ModelKind::Elastic, outs.clone()).jacobian(),
        Request::new(ModelKind::Elastic, outs.clone()).reverse_jacobian(),
    ] {
        crate::common::assert_gradients_match_central_differences(&design, &req, 1e-4, 1e-6);
    }
}

/// Bad accelerometers are errors naming them and what is wrong.
#[test]
fn bad_accelerometers_name_the_output() {
    let geri = load("studies/geri_schmidt.toml");
    for (name, want) in [
        ("nz(x=1)", "expected nz(x=<length>,y=<length>)"),
        ("nz(x=1,y=0,z=2)", "expected nz("),
        ("nz(x=a,y=0)", "expected nz("),
        ("nz(x=0,y=9)", "outside the stations of modes[0].shape"),
    ] {
        let e = with_requested(&geri, &[name])
            .and_then(|w| assemble(&w.unwrap_or(geri.clone()), ModelKind::Elastic))
            .expect_err("invalid accelerometer")
            .to_string();
        assert!(e.contains(name) && e.contains(want), "{name}: {e}");
    }
    // mAEWing1's modes have no shapes: the rigid model reads it, the
    // elastic one cannot
    let m1 = load("studies/maewing1.toml");
    let w = with_requested(&m1, &["nz(x=0,y=0)"])
        .expect("valid")
        .expect("one");
    assert!(assemble(&w, ModelKind::Rigid).is_ok());
    let e = assemble(&w, ModelKind::Elastic)
        .expect_err("no shapes")
        .to_string();
    assert!(e.contains("has no shape"), "{e}");
}
