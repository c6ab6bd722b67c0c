//! Consistency of the aero layer: rigid-body pseudo-modes reproduce the
//! rigid derivatives (both methods, displacement and rate terms), a uniform
//! twist is an angle of attack, both methods agree on a high-aspect-ratio
//! wing, and flap edges swept across a strip give continuous derivatives.

use crate::common;
use common::*;
use flexdyn::aero::{derivatives, derivatives_with, Modeling, Options};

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
/// a unit rotation about `x_ref`, seed Eqs. 1-4). Its rate is a pitch
/// rate: in both methods `CL_etadot` (per etadot/V) `= CL_q cbar / 2` (CL_q
/// per q cbar / 2V), and the same for `CM_etadot`, `CQ_q` and
/// `CQ_etadot` (`= CM_q cbar / 2`). Without the twist-rate incidence the
/// rate is the axis plunge velocity alone: `CL_etadot = -CL_alpha plunge`.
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
        let c2 = v.reference.chord / 2.0;
        close(
            m.cl_etadot,
            d.rigid.cl_q * c2,
            &format!("{method} CL_etadot"),
        );
        close(
            m.cm_etadot,
            d.rigid.cm_q * c2,
            &format!("{method} CM_etadot"),
        );
        close(m.cq_q, d.rigid.cm_q * c2, &format!("{method} CQ_q"));
        close(
            m.cq_etadot[0],
            d.rigid.cm_q * c2,
            &format!("{method} CQ_etadot"),
        );
        // the same mode without the twist-rate term: a plunge velocity
        // `-(x_ref - x_axis) etadot` of every section, an angle of attack
        let off = Modeling { twist_rate: false };
        let d0 = derivatives_with(&v, Options::default(), off).unwrap();
        let m0 = &d0.modes[0];
        let h = x_ref - xa;
        close(
            m0.cl_etadot,
            -d.rigid.cl_alpha * h,
            "CL_etadot, no twist rate",
        );
        close(
            m0.cm_etadot,
            -d.rigid.cm_alpha * h,
            "CM_etadot, no twist rate",
        );
        close(
            m0.cl_eta,
            m.cl_eta,
            "CL_eta does not depend on the rate model",
        );
    }
}

/// A rigid plunge (plunge 1 ft per unit eta, up) moving at `etadot`
/// meets the air at `alpha = -etadot / V`: `CL_etadot = -CL_alpha`,
/// `CM_etadot = -CM_alpha` (per etadot/V), in both methods and with or
/// without the twist-rate term (the mode has no twist); the generalized
/// force of the plunge mode is the lift (Eqs. 1-4: `CQ_alpha = CL_alpha S
/// / (S cbar)`, `CQ_q = CL_q (cbar / 2) / cbar`, `CQ_etadot = -CL_alpha /
/// cbar`).
#[test]
fn rigid_plunge_mode_reproduces_alpha_rate_terms() {
    let shape = "{ y = [0.0, 4.0], x_axis = [0.5, 0.5], plunge = [1.0, 1.0], twist = [0.0, 0.0] }";
    for method in ["vlm", "strip"] {
        let v = wing_with_mode(method, shape);
        let c = v.reference.chord;
        for twist_rate in [true, false] {
            let d = derivatives_with(&v, Options::default(), Modeling { twist_rate }).unwrap();
            let m = &d.modes[0];
            let what = |n: &str| format!("{method}, twist rate {twist_rate}: {n}");
            close(m.cl_etadot, -d.rigid.cl_alpha, &what("CL_etadot"));
            close(m.cm_etadot, -d.rigid.cm_alpha, &what("CM_etadot"));
            close(m.cl_eta, 0.0, &what("CL_eta"));
            close(m.cq_alpha, d.rigid.cl_alpha / c, &what("CQ_alpha"));
            close(m.cq_q, d.rigid.cl_q / 2.0, &what("CQ_q"));
            close(m.cq_etadot[0], -d.rigid.cl_alpha / c, &what("CQ_etadot"));
        }
    }
}

/// A uniform twist `tau` about a straight axis is an angle of attack
/// `tau`: `CL_eta = CL_alpha tau`, `CM_eta = CM_alpha tau`, in both methods,
/// and its generalized force is `tau` times the moment of `tau`'s loading
/// about the axis (Eqs. 1-4): `CQ_eta = tau^2 (CM_alpha + CL_alpha (x_axis
/// - x_ref) / cbar)`.
#[test]
fn uniform_twist_mode_is_an_angle_of_attack() {
    let (tau, xa, x_ref) = (0.3, 0.9, 1.1);
    let shape =
        format!("{{ y = [0.0, 4.0], x_axis = [{xa:?}, {xa:?}], plunge = [0.0, 0.0], twist = [{tau:?}, {tau:?}] }}");
    for method in ["vlm", "strip"] {
        let v = wing_with_mode(method, &shape);
        let d = derivatives(&v, Options::default()).unwrap();
        let m = &d.modes[0];
        let c = v.reference.chord;
        close(
            m.cl_eta,
            d.rigid.cl_alpha * tau,
            &format!("{method} CL_eta"),
        );
        close(
            m.cm_eta,
            d.rigid.cm_alpha * tau,
            &format!("{method} CM_eta"),
        );
        let cq = tau * tau * (d.rigid.cm_alpha + d.rigid.cl_alpha * (xa - x_ref) / c);
        close(m.cq_eta[0], cq, &format!("{method} CQ_eta"));
    }
}

/// On a high-aspect-ratio wing (A = 20, taper 0.5, 5 deg sweep) with a
/// bending-torsion mode (plunge `(y/s)^2`, twist `-0.2 y/s`, axis at 40 %
/// chord), strip theory on the lattice's section responses and the full
/// lattice agree in sign on every mode derivative and within the 3-D
/// correction of the wing: `|strip - vlm| <= (1 - CL_alpha / 2 pi)
/// max(|strip|, |vlm|)` (the lift-slope reduction, 9 % here, bounds the
/// redistribution by the induced downwash of a smooth non-uniform
/// incidence), with and without the twist-rate term.
#[test]
fn strip_and_lattice_agree_on_a_high_aspect_ratio_wing() {
    let (s, c0) = (10.0, 4.0 / 3.0);
    let ct = c0 / 2.0;
    let xle_t = s * 5f64.to_radians().tan();
    let n = 9;
    let ys: Vec<f64> = (0..n).map(|k| s * k as f64 / (n - 1) as f64).collect();
    let list = |f: &dyn Fn(f64) -> f64| -> String {
        ys.iter()
            .map(|&y| format!("{:?}", f(y)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let ya = ys
        .iter()
        .map(|y| format!("{y:?}"))
        .collect::<Vec<_>>()
        .join(", ");
    let axis = |y: f64| {
        let t = y / s;
        xle_t * t + 0.4 * (c0 + (ct - c0) * t)
    };
    let modes = format!(
        "[[modes]]\nname = \"bending-torsion\"\nfrequency_hz = 5.0\ndamping = 0.02\ngeneralized_mass = 1.0\nshape = {{ y = [{ya}], x_axis = [{}], plunge = [{}], twist = [{}] }}\n",
        list(&axis),
        list(&|y: f64| (y / s) * (y / s)),
        list(&|y: f64| -0.2 * y / s),
    );
    let text = |method: &str| {
        wing_file(&[(0.0, 0.0, c0), (s, xle_t, ct)], 1.0, 0.5, (40, 8), &modes)
            .replace("method = \"vlm\"", &format!("method = \"{method}\""))
    };
    let (vv, vs) = (vehicle(&text("vlm")), vehicle(&text("strip")));
    for twist_rate in [true, false] {
        let mdl = Modeling { twist_rate };
        let dv = derivatives_with(&vv, Options::default(), mdl).unwrap();
        let ds = derivatives_with(&vs, Options::default(), mdl).unwrap();
        let bound = 1.0 - dv.rigid.cl_alpha / (2.0 * std::f64::consts::PI);
        assert!(bound > 0.05 && bound < 0.15, "3-D correction {bound}");
        let (a, b) = (&dv.modes[0], &ds.modes[0]);
        for (name, x, y) in [
            ("CL_eta", a.cl_eta, b.cl_eta),
            ("CM_eta", a.cm_eta, b.cm_eta),
            ("CL_etadot", a.cl_etadot, b.cl_etadot),
            ("CM_etadot", a.cm_etadot, b.cm_etadot),
            ("CQ_alpha", a.cq_alpha, b.cq_alpha),
            ("CQ_q", a.cq_q, b.cq_q),
            ("CQ_eta", a.cq_eta[0], b.cq_eta[0]),
            ("CQ_etadot", a.cq_etadot[0], b.cq_etadot[0]),
        ] {
            println!("twist rate {twist_rate}: {name}: vlm {x:.5} strip {y:.5}");
            assert!(
                x * y > 0.0,
                "{name} (twist rate {twist_rate}): vlm {x} strip {y}"
            );
            assert!(
                (x - y).abs() <= bound * x.abs().max(y.abs()),
                "{name} (twist rate {twist_rate}): vlm {x} strip {y}, 3-D bound {bound}"
            );
        }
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
