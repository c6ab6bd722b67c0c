//! Mode tracking and crossing refinement on constructed cases with known
//! answers.

use flexdyn::analysis::flutter::{sweep, Direction, MatrixFamily, PointKind, SweepOptions};
use nalgebra::DMatrix;
use num_dual::Dual64;

fn names(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

/// Two oscillators `x'' + c x' + K(V) x = 0`, `K = [[w1^2, k V], [-k V, w2^2]]`
/// (a circulatory, speed-dependent coupling). The eigenvalues `mu` of `K`
/// are `a +- sqrt(d^2 - k^2 V^2)` with `a = (w1^2 + w2^2)/2`,
/// `d = (w2^2 - w1^2)/2`: the frequencies approach each other and coalesce
/// at `V = d/k`; beyond it `mu = a +- i b`, `b = sqrt(k^2 V^2 - d^2)`, and
/// `lambda^2 + c lambda + mu = 0` has a root on the imaginary axis
/// (`lambda = i w`) when `w^2 = a` and `c w = b`: flutter at
/// `V_f = sqrt(d^2 + c^2 a) / k`, frequency `sqrt(a)` rad/s.
fn coalescence(w1: f64, w2: f64, k: f64, c: f64) -> impl Fn(Dual64) -> DMatrix<Dual64> {
    move |v: Dual64| {
        let z = Dual64::from(0.0);
        let o = Dual64::from(1.0);
        let kv = v * k;
        DMatrix::from_row_slice(
            4,
            4,
            &[
                z,
                z,
                o,
                z,
                z,
                z,
                z,
                o,
                Dual64::from(-w1 * w1),
                -kv,
                Dual64::from(-c),
                z,
                kv,
                Dual64::from(-w2 * w2),
                z,
                Dual64::from(-c),
            ],
        )
    }
}

#[test]
fn coalescence_flutter_speed_and_branch_identity() {
    let (w1, w2, k, c) = (2.0, 3.0, 0.1, 0.05);
    let sys = MatrixFamily {
        states: names(&["eta_1", "eta_2", "etadot_1", "etadot_2"]),
        f: coalescence(w1, w2, k, c),
    };
    let opts = SweepOptions::new(1.0, 40.0, 0.5);
    let s = sweep(&sys, &opts, &mut |_, _| {}).unwrap();
    let a = 0.5 * (w1 * w1 + w2 * w2);
    let d = 0.5 * (w2 * w2 - w1 * w1);
    let vf = (d * d + c * c * a).sqrt() / k;
    let flutter: Vec<_> = s
        .points
        .iter()
        .filter(|p| p.kind == PointKind::Flutter && p.direction == Direction::Destabilizing)
        .collect();
    assert_eq!(flutter.len(), 1, "{:#?}", s.points);
    let p = flutter[0];
    assert!((p.speed - vf).abs() < 1e-7, "V_f {} vs {vf}", p.speed);
    assert!(p.converged);
    let f = a.sqrt() / (2.0 * std::f64::consts::PI);
    assert!(
        (p.frequency_hz - f).abs() < 1e-7,
        "{} vs {f}",
        p.frequency_hz
    );
    // Two branches with Im > 0 (one per pair), named by their low-speed
    // identity; below coalescence each keeps its own frequency side.
    let b1 = s
        .branches
        .iter()
        .find(|b| b.name == "aeroelastic_1")
        .unwrap();
    let b2 = s
        .branches
        .iter()
        .find(|b| b.name == "aeroelastic_2")
        .unwrap();
    assert!((b1.im[0] - w1).abs() < 0.05 && (b2.im[0] - w2).abs() < 0.05);
    let vc = d / k; // coalescence speed 25
    for (kk, &v) in s.speeds.iter().enumerate() {
        if v < vc - 0.5 {
            assert!(
                b1.im[kk] < b2.im[kk],
                "branches swapped at V = {v}: {} vs {}",
                b1.im[kk],
                b2.im[kk]
            );
            // the analytic frequencies (undamped part): mu = a -+ sqrt(d^2 - k^2 V^2)
            let r = (d * d - k * k * v * v).sqrt();
            let m1 = ((a - r) - c * c / 4.0).sqrt();
            assert!(
                (b1.im[kk] - m1).abs() < 1e-6,
                "V {v}: {} vs {m1}",
                b1.im[kk]
            );
        }
        // continuity: no jumps between neighbouring points
        if kk > 0 {
            let dv = v - s.speeds[kk - 1];
            for b in [b1, b2] {
                let dl =
                    ((b.re[kk] - b.re[kk - 1]).powi(2) + (b.im[kk] - b.im[kk - 1]).powi(2)).sqrt();
                assert!(dl < 0.3 + 2.0 * dv, "jump on {} at V = {v}: {dl}", b.name);
            }
        }
    }
    // the branch that flutters is one of the two; the other restabilizes never
    assert!(p.branch.starts_with("aeroelastic_"));
    // refinement was used near the coalescence (sqrt branch point)
    assert!(s.refinements > 0);
}

/// Two uncoupled oscillators whose frequencies cross (no veering): the
/// branches must go straight through the crossing, keeping their identity.
#[test]
fn crossing_frequencies_keep_identity() {
    let sys = MatrixFamily {
        states: names(&["eta_1", "eta_2", "etadot_1", "etadot_2"]),
        f: |v: Dual64| {
            let z = Dual64::from(0.0);
            let o = Dual64::from(1.0);
            // mode 1: w = 2 (fixed), zeta 0.02; mode 2: w = 1 + 0.1 V, zeta 0.05
            let w2 = v * 0.1 + 1.0;
            DMatrix::from_row_slice(
                4,
                4,
                &[
                    z,
                    z,
                    o,
                    z,
                    z,
                    z,
                    z,
                    o,
                    Dual64::from(-4.0),
                    z,
                    Dual64::from(-0.08),
                    z,
                    z,
                    -w2 * w2,
                    z,
                    -w2 * 0.1,
                ],
            )
        },
    };
    let s = sweep(&sys, &SweepOptions::new(1.0, 20.0, 0.7), &mut |_, _| {}).unwrap();
    assert_eq!(s.refinements, 0, "{:?}", s.speeds);
    assert!(s.points.is_empty(), "no crossing of Re = 0: {:?}", s.points);
    assert_eq!(s.branches.len(), 2);
    // at V = 1 mode 2 (w 1.1) is the lower: identify names by participation
    let fixed = s
        .branches
        .iter()
        .find(|b| b.name == "aeroelastic_1")
        .unwrap();
    let moving = s
        .branches
        .iter()
        .find(|b| b.name == "aeroelastic_2")
        .unwrap();
    for (kk, &v) in s.speeds.iter().enumerate() {
        assert!((fixed.wn[kk] - 2.0).abs() < 1e-9, "V {v}: {}", fixed.wn[kk]);
        assert!((moving.wn[kk] - (1.0 + 0.1 * v)).abs() < 1e-9);
        assert!((fixed.zeta[kk] - 0.02).abs() < 1e-9);
    }
    assert!(
        fixed.confidence > 0.99 && moving.confidence > 0.95,
        "{} {} {:?}",
        fixed.confidence,
        moving.confidence,
        s.speeds
    );
}

/// `A(V) = R(theta) diag(-1, -2) R(theta)^T` with `theta = 1000 V`: constant
/// eigenvalues whose eigenvectors turn by 1000 rad per unit speed, so no
/// bisection depth resolves them by correlation (at depth 8 a sub-step of
/// a unit grid step still turns them by ~4 rad). Unbounded, a grid step
/// can cost the full 255 bisections; the per-sweep budget bounds the work
/// and the result says the tracking is degenerate.
fn turning(v: Dual64) -> DMatrix<Dual64> {
    use num_dual::DualNum;
    let th = v * 1000.0;
    let (c, s) = (th.cos(), th.sin());
    let (d1, d2) = (Dual64::from(-1.0), Dual64::from(-2.0));
    // R D R^T for R = [[c, -s], [s, c]]
    DMatrix::from_row_slice(
        2,
        2,
        &[
            c * c * d1 + s * s * d2,
            c * s * (d1 - d2),
            c * s * (d1 - d2),
            s * s * d1 + c * c * d2,
        ],
    )
}

#[test]
fn refinement_budget_bounds_degenerate_tracking() {
    use flexdyn::analysis::flutter::{default_refinement_budget, TrackingStatus};
    let sys = MatrixFamily {
        states: names(&["x_1", "x_2"]),
        f: turning,
    };
    // 11 speeds, 10 grid steps: default budget 16 * 10 + 128 = 288.
    let opts = SweepOptions::new(1.0, 11.0, 1.0);
    let budget = default_refinement_budget(11);
    assert_eq!(budget, 288);
    let s = sweep(&sys, &opts, &mut |_, _| {}).unwrap();
    assert_eq!(s.refinements, budget, "the budget is spent, not exceeded");
    match s.tracking {
        TrackingStatus::Degenerate {
            refinements,
            budget: b,
            from_speed,
            weak_steps,
        } => {
            assert_eq!((refinements, b), (budget, budget));
            assert!((1.0..=11.0).contains(&from_speed), "{from_speed}");
            assert_eq!(weak_steps, s.weak_steps.len());
            assert!(weak_steps > 0);
        }
        ref other => panic!("expected degenerate tracking, got {other:?}"),
    }
    // Whatever the assignment, every tracked value is one of the exact
    // eigenvalues (-1, -2) to rounding, and nothing crosses the axis.
    for b in &s.branches {
        for (re, im) in b.re.iter().zip(&b.im) {
            let d = (re + 1.0).abs().min((re + 2.0).abs());
            assert!(d < 1e-12 && im.abs() < 1e-12, "{re} {im}");
        }
    }
    assert!(s.points.is_empty());
    // Unbounded (the old behaviour), the same sweep bisects until each
    // sub-step's turn lands near a multiple of pi (where the correlation
    // happens to be high): more than the budget, and, the budget not being
    // spent, not reported degenerate.
    let mut opts = opts;
    opts.track.max_total_refinements = Some(usize::MAX);
    let s = sweep(&sys, &opts, &mut |_, _| {}).unwrap();
    assert!(s.refinements > budget, "{}", s.refinements);
    assert!(
        !matches!(s.tracking, TrackingStatus::Degenerate { .. }),
        "{:?}",
        s.tracking
    );
}

/// mAEWing1 with its modes replaced by two identical modes coupled to
/// nothing (issue 10: "two exactly repeated decoupled modes: the sweep makes
/// 53,431 bisections and finds nothing"). Their eigenvalue is exactly
/// repeated at every speed, `-zeta w +- i w sqrt(1 - zeta^2)`, independent
/// of speed. The sweep must stay within its budget, report both branches at
/// that value (to 1e-9 relative: a double eigenvalue of a normal 2x2 block
/// pair is computed to rounding) and find no crossing on them.
#[test]
fn exactly_repeated_decoupled_modes() {
    use flexdyn::analysis::flutter::{default_refinement_budget, flutter, TrackingStatus};
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/maewing1.toml"
    ))
    .unwrap();
    let head = text.split("[[modes]]").next().unwrap();
    let mode = |k: usize| {
        format!(
            "[[modes]]\nname = \"bend {k}\"\nfrequency_hz = 6.07\ndamping = 0.02\n\
             generalized_mass = 0.08333333333333333\nCL_eta = 0.0\nCL_etadot = 0.0\n\
             CM_eta = 0.0\nCM_etadot = 0.0\nCQ_alpha = 0.0\nCQ_q = 0.0\n\
             CQ_eta = [0.0, 0.0]\nCQ_etadot = [0.0, 0.0]\nCQ_delta = [0.0, 0.0, 0.0, 0.0]\n"
        )
    };
    let toml = format!("{head}{}\n{}", mode(1), mode(2));
    let v = flexdyn::parse("repeated.toml", &toml, None).unwrap();
    let kt = v.units.speed_per_kt();
    let opts = SweepOptions::new(30.0 * kt, 160.0 * kt, 0.5 * kt);
    let s = flutter(
        &v,
        flexdyn::model::ModelKind::Elastic,
        &opts,
        &mut |_, _| {},
    )
    .unwrap();
    assert!(s.refinements <= default_refinement_budget(261));
    assert!(!matches!(s.tracking, TrackingStatus::Degenerate { .. }));
    let w = 2.0 * std::f64::consts::PI * 6.07;
    let (re, im) = (-0.02 * w, w * (1.0 - 0.02f64 * 0.02).sqrt());
    let on_mode: Vec<_> = s
        .branches
        .iter()
        .filter(|b| (b.im[0] - im).abs() < 1e-6 * w)
        .collect();
    assert_eq!(on_mode.len(), 2, "one branch per repeated mode");
    for b in &on_mode {
        for (r, i) in b.re.iter().zip(&b.im) {
            assert!(
                (r - re).abs() < 1e-9 * w && (i - im).abs() < 1e-9 * w,
                "{}: {r} {i} vs {re} {im}",
                b.name
            );
        }
    }
    assert!(s
        .points
        .iter()
        .all(|p| on_mode.iter().all(|b| b.name != p.branch)));
}
