//! Transfer functions: the factored form reproduces C (sI - A)^-1 B, and
//! mAEWing2's pitch-attitude transfer functions for delta_4 against paper
//! Table 13:
//!   rigid (93.2 ft/s): -65.67[7.28][0.09] / [0.60, 11.49][0.085, 0.40]
//!   SEA   (92.3 ft/s): -64.5[10.78][0.092] / [0.76, 11.90][0.09, 0.36]

use flexdyn::analysis::transfer_function;
use flexdyn::model::{assemble, ModelKind};
use nalgebra::{Complex, DMatrix};

fn maewing2() -> flexdyn::Vehicle<f64> {
    flexdyn::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/maewing2.toml"
    ))
    .unwrap()
}

fn g_direct(
    m: &flexdyn::model::StateSpace<f64>,
    k: usize,
    j: usize,
    s: Complex<f64>,
) -> Complex<f64> {
    let n = m.n_states();
    let a = m.a.map(|x| Complex::new(x, 0.0));
    let si = DMatrix::<Complex<f64>>::identity(n, n) * s - a;
    let b = m.b.column(j).map(|x| Complex::new(x, 0.0));
    let x = si.lu().solve(&b).unwrap();
    (0..n).map(|i| x[i] * m.c[(k, i)]).sum::<Complex<f64>>() + m.d[(k, j)]
}

fn polyval(p: &[f64], s: Complex<f64>) -> Complex<f64> {
    p.iter().fold(Complex::new(0.0, 0.0), |acc, c| acc * s + c)
}

#[test]
fn polynomial_form_reproduces_the_state_space_model() {
    // Independent check of zeros, poles and gain: N(s)/D(s) against a
    // complex LU solve of (sI - A) at test frequencies, for several pairs
    // of both aircraft (relative error < 1e-8).
    for (file, out, inp) in [
        ("maewing2.toml", "theta", "delta_4"),
        ("maewing2.toml", "q", "delta_2"),
        ("maewing1.toml", "q_cb", "delta_3"),
        ("maewing1.toml", "alpha", "delta_1"),
    ] {
        let v = flexdyn::load(format!("{}/studies/{file}", env!("CARGO_MANIFEST_DIR"))).unwrap();
        for kind in ModelKind::ALL {
            let m = assemble(&v, kind).unwrap();
            let tf = transfer_function(&m, out, inp).unwrap();
            let (k, j) = (m.output_index(out).unwrap(), m.input_index(inp).unwrap());
            for s in [
                Complex::new(0.3, 2.0),
                Complex::new(-1.0, 15.0),
                Complex::new(5.0, 60.0),
            ] {
                let g = g_direct(&m, k, j, s);
                let r = polyval(&tf.numerator, s) / polyval(&tf.denominator, s);
                assert!(
                    (r - g).norm() < 1e-8 * g.norm(),
                    "{file} {kind:?} {out}/{inp} at {s}: {r} vs {g}"
                );
            }
            if let Some(dc) = tf.dc_gain {
                let r = polyval(&tf.numerator, Complex::new(0.0, 0.0))
                    / polyval(&tf.denominator, Complex::new(0.0, 0.0));
                // q/delta has a zero at the origin (q = s theta): dc ~ 1e-16
                assert!(
                    (r.re - dc).abs() < 1e-8 * dc.abs() + 1e-10,
                    "{file} {kind:?} dc {} vs {dc}; {}",
                    r.re,
                    tf.factored()
                );
            }
        }
    }
}

fn real_zeros(tf: &flexdyn::analysis::TransferFunction) -> Vec<f64> {
    tf.zeros
        .iter()
        .filter(|z| z.im == 0.0)
        .map(|z| -z.re)
        .collect()
}

#[test]
fn table13_rigid_pitch_attitude_for_delta_4() {
    let v = maewing2().at_speed(93.2);
    let tf =
        transfer_function(&assemble(&v, ModelKind::Rigid).unwrap(), "theta", "delta_4").unwrap();
    // two real zeros (paper [7.28][0.09]): within 3 %, and 0.01 absolute
    // for the small one (printed with one significant digit)
    let z = real_zeros(&tf);
    assert_eq!(z.len(), 2, "{}", tf.factored());
    assert!((z[0] - 7.28).abs() < 0.03 * 7.28, "{}", tf.factored());
    assert!((z[1] - 0.09).abs() < 0.01, "{}", tf.factored());
    // denominator [0.60, 11.49][0.085, 0.40]
    assert_eq!(tf.poles.len(), 2);
    assert!(
        (tf.poles[0].wn - 11.49).abs() < 0.02 * 11.49 && (tf.poles[0].zeta - 0.60).abs() < 0.02
    );
    assert!((tf.poles[1].wn - 0.40).abs() < 0.03 * 0.40 && (tf.poles[1].zeta - 0.085).abs() < 0.01);
    // gain: K = M_delta = qbar S cbar CM_delta / Iyy (relative degree 2).
    // The paper's 65.67 is for Schmidt's Iyy = 1.011 slug ft^2
    // (docs/CONVENTIONS.md); flexdyn uses the VT FEM 0.8725. Scaled to the
    // paper's inertia, |K| is within 5 %. (Table 13's sign convention for
    // "-delta_4" is not stated; the magnitude is compared.)
    let k_paper_inertia = tf.gain.abs() * 0.8725 / 1.011;
    assert!(
        (k_paper_inertia - 65.67).abs() < 0.05 * 65.67,
        "{}",
        tf.gain
    );
}

#[test]
fn table13_sea_pitch_attitude_for_delta_4() {
    let v = maewing2().at_speed(92.3);
    let tf = transfer_function(&assemble(&v, ModelKind::Sea).unwrap(), "theta", "delta_4").unwrap();
    // zeros [10.78][0.092]: the large zero is proportional to CL_alpha (paper
    // Sec. VI.D), which the SEA rebuild gets 5 % low (Table 12): within 5 %.
    let z = real_zeros(&tf);
    assert_eq!(z.len(), 2, "{}", tf.factored());
    assert!((z[0] - 10.78).abs() < 0.05 * 10.78, "{}", tf.factored());
    assert!((z[1] - 0.092).abs() < 0.005, "{}", tf.factored());
    // and the paper's finding: the SEA large zero exceeds the rigid one
    let rigid = transfer_function(
        &assemble(&maewing2().at_speed(93.2), ModelKind::Rigid).unwrap(),
        "theta",
        "delta_4",
    )
    .unwrap();
    assert!(z[0] > 1.3 * real_zeros(&rigid)[0]);
    let k_paper_inertia = tf.gain.abs() * 0.8725 / 1.011;
    assert!((k_paper_inertia - 64.5).abs() < 0.05 * 64.5, "{}", tf.gain);
}

#[test]
fn unknown_names_are_errors() {
    let m = assemble(&maewing2(), ModelKind::Rigid).unwrap();
    let e = transfer_function(&m, "theta", "delta_9")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("unknown input `delta_9`") && e.contains("delta_4"),
        "{e}"
    );
    let e = transfer_function(&m, "q_cb", "delta_4")
        .unwrap_err()
        .to_string();
    assert!(e.contains("unknown output `q_cb`"), "{e}");
}

#[test]
fn maewing2_study_reports_table13() {
    let s = flexdyn::study::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/maewing2/study.toml"
    ))
    .unwrap();
    let (results, report) = flexdyn::study::run(&s).unwrap();
    assert!(report.contains("## Transfer functions") && report.contains("Table 13 (SEA)"));
    assert_eq!(results.transfer.len(), 2);
    let direct = transfer_function(
        &assemble(&maewing2().at_speed(93.2), ModelKind::Rigid).unwrap(),
        "theta",
        "delta_4",
    )
    .unwrap();
    assert_eq!(results.transfer[0].factored, direct.factored());
}

#[test]
fn zero_gradients_match_finite_differences() {
    // Exact dz/dp of the Table 13 zeros (pencil null vectors, on the
    // evaluation path as outputs `zero(theta,delta_4,k).re`) against central
    // differences of re-computed transmission zeros, for every parameter:
    // within 1e-6 of the gradient's scale.
    use flexdyn::evaluate::sensitivity::jacobian;
    for kind in [ModelKind::Rigid, ModelKind::Sea] {
        let v = maewing2();
        let outs: Vec<String> = (0..2)
            .map(|k| format!("zero(theta,delta_4,{k}).re"))
            .collect();
        let j = jacobian(&v, kind, &outs, None).unwrap();
        assert!(jacobian(&v, kind, &["zero(theta,delta_4,2).re".into()], None).is_err());
        let params = v.params();
        let zeros_at = |w: &flexdyn::Vehicle<f64>| -> Vec<f64> {
            real_zeros(&transfer_function(&assemble(w, kind).unwrap(), "theta", "delta_4").unwrap())
        };
        for i in 0..2 {
            let z: Vec<f64> = j.jac.row(i).iter().copied().collect();
            assert_eq!(-j.values[i], zeros_at(&v)[i]);
            let scale = params
                .iter()
                .zip(&z)
                .map(|(p, g)| (g * p.value.abs().max(1e-2)).abs())
                .fold(0.0, f64::max);
            assert!(scale > 0.0);
            for (p, g) in params.iter().zip(&z) {
                let x = p.value;
                let h = 1e-4 * x.abs().max(1e-2);
                let zp = zeros_at(&v.with_param(&p.name, x + h).unwrap());
                let zm = zeros_at(&v.with_param(&p.name, x - h).unwrap());
                // real_zeros returns -Re z (the paper's [a]); zeros are real here
                let fd = -(zp[i] - zm[i]) / (2.0 * h);
                let err = (g - fd).abs() * x.abs().max(1e-2);
                assert!(
                    err <= 1e-6 * scale,
                    "{kind:?} dz{i}/d{}: exact {g:e} vs FD {fd:e}",
                    p.name
                );
            }
        }
    }
}

/// `K prod(s - z) / prod(s - p)` from the factored form (conjugate pairs
/// expanded), summed in logarithms so that 200 factors do not overflow.
fn factored_value(tf: &flexdyn::analysis::TransferFunction, s: Complex<f64>) -> Complex<f64> {
    let log_prod = |fs: &[flexdyn::analysis::transfer::Factor]| {
        fs.iter()
            .map(|f| {
                let z = Complex::new(f.re, f.im);
                if f.im == 0.0 {
                    (s - z).ln()
                } else {
                    (s - z).ln() + (s - z.conj()).ln()
                }
            })
            .sum::<Complex<f64>>()
    };
    (log_prod(&tf.zeros) - log_prod(&tf.poles)).exp() * tf.gain
}

#[test]
fn hundred_mode_transfer_function_is_factored_and_polynomials_unavailable() {
    // Issue 12: at 100 modes (204 states) the elastic denominator's
    // constant term is the product of all pole moduli (~1e398), so the
    // coefficients are reported unavailable with the reason; the gain and
    // factored form must still reproduce C (sI - A)^-1 B (independent
    // complex LU solve) to 1e-6 relative: 200 zeros and 204 poles, each
    // accurate to ~1e-9 relative in the backward sense, accumulate rounding
    // in the product. At 10 modes the polynomials exist and agree too.
    for (modes, available) in [(10, true), (100, false)] {
        let v = flexdyn::testing::random_aircraft(modes, 1).unwrap();
        let m = assemble(&v, ModelKind::Elastic).unwrap();
        let tf = transfer_function(&m, "theta", "delta_1").unwrap();
        match (&tf.polynomials, available) {
            (flexdyn::analysis::transfer::Polynomials::Available, true) => {
                assert_eq!(tf.denominator.len(), m.n_states() + 1);
            }
            (flexdyn::analysis::transfer::Polynomials::Unavailable { reason }, false) => {
                assert!(
                    reason.contains("denominator") && reason.contains("outside the f64 range"),
                    "{reason}"
                );
                assert!(tf.numerator.is_empty() && tf.denominator.is_empty());
                let json = serde_json::to_value(&tf).unwrap();
                assert_eq!(json["polynomials"]["status"], "unavailable");
                assert!(json.get("denominator").is_none());
            }
            (p, _) => panic!("{modes} modes: unexpected {p:?}"),
        }
        assert!(tf.gain.is_finite() && tf.gain != 0.0);
        let (k, j) = (
            m.output_index("theta").unwrap(),
            m.input_index("delta_1").unwrap(),
        );
        for s in [
            Complex::new(0.3, 2.0),
            Complex::new(-1.0, 15.0),
            Complex::new(5.0, 60.0),
        ] {
            let g = g_direct(&m, k, j, s);
            let r = factored_value(&tf, s);
            assert!(
                (r - g).norm() < 1e-6 * g.norm(),
                "{modes} modes at {s}: {r} vs {g}"
            );
        }
    }
}
