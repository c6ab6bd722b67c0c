//! Consistency of the aero layer: rigid-body pseudo-modes reproduce the
//! rigid derivatives, and flap edges swept across a strip give continuous
//! derivatives.

use crate::common;
use common::*;
use flexdyn::aero::{derivatives, Options};

/// A swept, tapered wing (A = 6.4, 25 deg leading-edge sweep) with one
/// mode given by `shape` (half-span).
fn wing_with_mode(method: &str, shape: &str) -> flexdyn::Vehicle<f64> {
    let s = 4.0;
    let modes = format!(
        "[[modes]]\nname = \"pseudo\"\nfrequency_hz = 5.0\ndamping = 0.02\ngeneralized_mass = 1.0\nshape = {shape}\n"
    );
    let text = wing_file(
        &[(0.0, 0.0, 1.6), (s, s * 25f64.to_radians().tan(), 0.9)],
        1.3,
        1.1,
        (20, 8),
        &modes,
    )
    .replace("method = \"vlm\"", &format!("method = \"{method}\""));
    vehicle(&text)
}

fn close(a: f64, b: f64, what: &str) {
    // both sides are the same linear functional of the same lattice
    // solution up to round-off: 1e-10 relative
    assert!(
        (a - b).abs() <= 1e-10 * a.abs().max(b.abs()).max(1e-3),
        "{what}: {a} vs {b}"
    );
}

/// A rigid pitch rotation about `x_ref` (twist 1, plunge `-(x_axis -
/// x_ref)`) is an angle of attack: `CL_eta = CL_alpha`, `CM_eta =
/// CM_alpha`, and its generalized force is the pitching moment
/// (`CQ_eta = CQ_alpha = CM_alpha`: the virtual work of the loads through
/// a unit rotation about `x_ref`). Its rate is a pitch rate: with the
/// vortex lattice, `CL_etadot` (per etadot/V) `= CL_q cbar / 2` (CL_q per
/// q cbar / 2V), and the same for `CM`.
#[test]
fn rigid_pitch_mode_reproduces_alpha_and_q_derivatives() {
    let (x_ref, xa) = (1.1, 0.7);
    let shape = format!(
        "{{ y = [0.0, 4.0], x_axis = [{xa:?}, {xa:?}], plunge = [{p:?}, {p:?}], twist = [1.0, 1.0] }}",
        p = -(xa - x_ref)
    );
    for method in ["vlm", "strip"] {
        let v = wing_with_mode(method, &shape);
        let d = derivatives(&v, Options::default()).unwrap();
        let m = &d.modes[0];
        close(m.cl_eta, d.rigid.cl_alpha, "CL_eta");
        close(m.cm_eta, d.rigid.cm_alpha, "CM_eta");
        close(m.cq_alpha, d.rigid.cm_alpha, "CQ_alpha");
        close(m.cq_eta[0], d.rigid.cm_alpha, "CQ_eta");
        close(m.pitch_slope, 1.0, "pitch slope");
        if method == "vlm" {
            let c2 = v.reference.chord / 2.0;
            close(m.cl_etadot, d.rigid.cl_q * c2, "CL_etadot");
            close(m.cm_etadot, d.rigid.cm_q * c2, "CM_etadot");
            close(m.cq_q, d.rigid.cm_q * c2, "CQ_q");
        }
    }
}

/// A rigid plunge (plunge 1 ft per unit eta, up) moving at `etadot`
/// meets the air at `alpha = -etadot / V`: `CL_etadot = -CL_alpha`,
/// `CM_etadot = -CM_alpha` (per etadot/V), in both methods, and the
/// generalized force of the plunge mode is the lift (`CQ_alpha = CL_alpha
/// S / (S cbar)`).
#[test]
fn rigid_plunge_mode_reproduces_alpha_rate_terms() {
    let shape = "{ y = [0.0, 4.0], x_axis = [0.5, 0.5], plunge = [1.0, 1.0], twist = [0.0, 0.0] }";
    for method in ["vlm", "strip"] {
        let v = wing_with_mode(method, shape);
        let d = derivatives(&v, Options::default()).unwrap();
        let m = &d.modes[0];
        close(m.cl_etadot, -d.rigid.cl_alpha, "CL_etadot");
        close(m.cm_etadot, -d.rigid.cm_alpha, "CM_etadot");
        close(m.cl_eta, 0.0, "CL_eta");
        close(m.cq_alpha, d.rigid.cl_alpha / v.reference.chord, "CQ_alpha");
    }
}

/// Sweeping a flap's inner edge across several strips (fine steps, edges
/// of strips included) gives `CL_delta`, `CM_delta` and `CQ_delta` that are
/// continuous: every step changes them by no more than twice the largest
/// slope seen times the step (a jump at a strip edge would break this),
/// and the exact derivative (dual numbers) matches the difference quotient
/// between steps away from strip edges.
#[test]
fn flap_edges_swept_across_strips_give_continuous_derivatives() {
    use num_dual::Dual64;
    let shape = "{ y = [0.0, 2.0, 4.0], x_axis = [0.5, 1.2, 2.0], plunge = [0.0, 0.3, 1.0], twist = [0.0, -0.05, -0.1] }";
    let base = wing_with_mode("vlm", shape);
    let n = 120;
    let (y0, y1) = (1.0, 2.2); // a few strips of the 20-strip lattice
    let mut vals: Vec<[f64; 3]> = Vec::new();
    let mut duals: Vec<[f64; 3]> = Vec::new();
    for k in 0..=n {
        let y = y0 + (y1 - y0) * k as f64 / n as f64;
        let text = format!("[[geometry.flaps]]\ncontrol = \"d\"\ny_in = {y:?}\ny_out = 3.0\nchord_fraction = 0.3\n");
        let mut v = base.clone();
        let extra = vehicle(&wing_file(&[(0.0, 0.0, 1.6), (4.0, 4.0 * 25f64.to_radians().tan(), 0.9)], 1.3, 1.1, (20, 8), &format!("{text}\n[[modes]]\nname = \"pseudo\"\nfrequency_hz = 5.0\ndamping = 0.02\ngeneralized_mass = 1.0\nshape = {shape}\n")));
        v.geometry = extra.geometry.clone();
        v.controls = extra.controls.clone();
        v.modes = extra.modes.clone();
        let d = derivatives(&v, Options::default()).unwrap();
        vals.push([d.controls[0].cl, d.controls[0].cm, d.modes[0].cq_delta[0]]);
        // exact derivative in y_in
        let vd: flexdyn::Vehicle<Dual64> = v.lift(&mut |_, p, x| {
            if p == "geometry.flaps[0].y_in" {
                Dual64::from(x).derivative()
            } else {
                Dual64::from(x)
            }
        });
        let dd = derivatives(&vd, Options::default()).unwrap();
        duals.push([
            dd.controls[0].cl.eps,
            dd.controls[0].cm.eps,
            dd.modes[0].cq_delta[0].eps,
        ]);
    }
    let h = (y1 - y0) / n as f64;
    for c in 0..3 {
        let smax = duals.iter().map(|d| d[c].abs()).fold(0.0, f64::max);
        assert!(smax > 0.0);
        for k in 0..n {
            let jump = (vals[k + 1][c] - vals[k][c]).abs();
            assert!(
                jump <= 2.0 * smax * h,
                "output {c}: jump {jump} at step {k} (slope bound {})",
                smax * h
            );
            // where both ends share one strip (same one-sided slope) the
            // exact slope equals the difference quotient
            if (duals[k + 1][c] - duals[k][c]).abs() <= 1e-9 * smax {
                let fd = (vals[k + 1][c] - vals[k][c]) / h;
                assert!(
                    (fd - duals[k][c]).abs() <= 1e-6 * smax,
                    "output {c} step {k}: {fd} vs {}",
                    duals[k][c]
                );
            }
        }
    }
}
