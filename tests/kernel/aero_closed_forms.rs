//! The vortex lattice against closed forms and classic lifting-surface
//! results, and the consistency checks of issue 11.

use crate::common;
use common::*;
use flexdyn::aero::{derivatives, Options};
use std::f64::consts::PI;

fn rigid(text: &str) -> flexdyn::aero::AeroDerivatives<f64> {
    derivatives(&vehicle(text), Options::default()).unwrap()
}

/// Elliptic planform, A = 25.5: lifting-line theory `2 pi A / (A + 2)` is
/// accurate to O(1/A) there (lifting-surface theory lies below it by the
/// chord's finite extent: Helmbold's `2 pi A / (2 + sqrt(A^2 + 4))` is
/// 0.3 % lower at this A). Tolerance 1 % at every lattice (measured 0.2,
/// 0.5, 0.6 % below at 10 x 4, 20 x 8, 40 x 8), and the lattice must
/// converge: successive refinements change `CL_alpha` less and less.
#[test]
fn elliptic_wing_approaches_lifting_line() {
    let mut errs = Vec::new();
    for (ns, nc) in [(10, 4), (20, 8), (40, 8)] {
        let text = wing_file(&elliptic(10.0, 1.0, ns), 1.0, 0.25, (ns, nc), "");
        let v = vehicle(&text);
        let a = v.reference.span.powi(2) / v.reference.area;
        assert!(a > 20.0);
        let d = derivatives(&v, Options::default()).unwrap();
        let ll = 2.0 * PI * a / (a + 2.0);
        errs.push((d.rigid.cl_alpha / ll - 1.0).abs());
    }
    assert!(errs.iter().all(|e| *e < 0.01), "{errs:?}");
    assert!(
        (errs[2] - errs[1]).abs() < (errs[1] - errs[0]).abs(),
        "{errs:?}"
    );
}

/// Elliptic loading: induced drag `CL^2 / (pi A)` (Trefftz plane). The
/// step-wise strip circulation converges at first order in the strip
/// width (measured 6 %, 3 %, 1.5 % at 10, 20, 40 strips): 2 % at 40.
#[test]
fn elliptic_induced_drag_is_cl2_over_pi_a() {
    let ns = 40;
    let text = wing_file(&elliptic(10.0, 1.0, ns), 1.0, 0.25, (ns, 8), "");
    let v = vehicle(&text);
    let a = v.reference.span.powi(2) / v.reference.area;
    let d = derivatives(&v, Options::default()).unwrap();
    // C_Di = H_aa alpha^2 and C_L = CL_alpha alpha
    let k = d.induced_drag.h[(0, 0)] / d.rigid.cl_alpha.powi(2);
    assert!(
        (k * PI * a - 1.0).abs() < 0.02,
        "CDi/CL^2 = {k}, 1/(pi A) = {}",
        1.0 / (PI * a)
    );
    assert_eq!(d.induced_drag.inputs[0], "alpha");
}

/// Circular wing (A = 4 / pi): lifting-surface theory gives
/// `CL_alpha = 1.790` per rad (Kinner 1937; Jordan, J. Aircraft 1973).
/// Tolerance 2 %: the lattice resolves the round tips with sine spacing
/// (measured error under 1 % at 48 x 16).
#[test]
fn circular_wing_lift_slope() {
    let r = 1.0;
    let n = 48;
    let secs: Vec<(f64, f64, f64)> = (0..=n)
        .map(|k| {
            let y = r * (k as f64 / n as f64 * PI / 2.0).sin();
            let h = (r * r - y * y).max(0.0).sqrt().max(1e-3);
            (y, r - h, 2.0 * h)
        })
        .collect();
    let mut text = wing_file(&secs, 1.0, 0.0, (n, 16), "");
    text = text.replacen(
        &format!("area = {:?}", {
            let mut area = 0.0;
            for w in secs.windows(2) {
                area += (w[1].0 - w[0].0) * (w[0].2 + w[1].2);
            }
            area
        }),
        &format!("area = {:?}", PI * r * r),
        1,
    );
    let d = rigid(&text);
    assert!(
        (d.rigid.cl_alpha / 1.790 - 1.0).abs() < 0.02,
        "{}",
        d.rigid.cl_alpha
    );
}

/// Warren 12 planform (A = 2 sqrt 2, taper 1/3, leading-edge sweep
/// 53.54 deg), the standard lifting-surface test case: `CL_alpha = 2.743`
/// per rad (Garner, ARC R&M 3532; Mason, *Applied Computational
/// Aerodynamics*, Sec. 6.9). Tolerance 2 % (vortex-lattice codes agree
/// within about 1 %).
#[test]
fn warren_12_lift_slope() {
    let s = 2f64.sqrt();
    let tip_le = s * 53.54f64.to_radians().tan();
    let text = wing_file(&[(0.0, 0.0, 1.5), (s, tip_le, 0.5)], 1.0, 0.0, (32, 12), "");
    let d = rigid(&text);
    assert!(
        (d.rigid.cl_alpha / 2.743 - 1.0).abs() < 0.02,
        "{}",
        d.rigid.cl_alpha
    );
}

/// A full-span flap on a high-aspect-ratio wing: `CL_delta / CL_alpha` is
/// thin-airfoil theory's flap effectiveness
/// `tau = 1 - (theta_h - sin theta_h) / pi`, `cos theta_h = 2 E - 1`
/// (Abbott and von Doenhoff Sec. 8.6), E the flap chord fraction. The
/// hinge makes the loading singular, so the lattice converges slowly in the
/// chordwise direction (hinge on a panel boundary; measured for E = 0.25:
/// -5.0, -2.6, -1.3 % at 8, 16, 32 panels): first order. Checked: the error
/// halves with each doubling (ratio within 0.4-0.65) and is under 2 % at 32.
#[test]
fn full_span_flap_has_thin_airfoil_effectiveness() {
    let s = 20.0; // A = 40
    for e in [0.25, 0.5] {
        let flap = format!(
            "[[geometry.flaps]]\ncontrol = \"flap\"\ny_in = 0.0\ny_out = {s:?}\nchord_fraction = {e:?}\n"
        );
        let th = (2.0 * e - 1.0f64).acos();
        let tau = 1.0 - (th - th.sin()) / PI;
        let err: Vec<f64> = [8, 16, 32]
            .iter()
            .map(|&nc| {
                let text = wing_file(
                    &[(0.0, 0.0, 1.0), (s, 0.0, 1.0)],
                    1.0,
                    0.25,
                    (40, nc),
                    &flap,
                );
                let d = rigid(&text);
                d.controls[0].cl / d.rigid.cl_alpha / tau - 1.0
            })
            .collect();
        assert!(err[2].abs() < 0.02, "E = {e}: {err:?}");
        for w in err.windows(2) {
            let r = w[1] / w[0];
            assert!(
                (0.4..0.65).contains(&r),
                "E = {e}: first-order convergence {err:?}"
            );
        }
    }
}
