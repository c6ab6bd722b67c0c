//! Minimum-drag trim (issue 14 parts 1 and 5): every schedule point checked
//! with the model matrices, against the general SQP, against a grid search,
//! and the SQP gradients against finite differences.

use flexdyn::model::{assemble, ModelKind};
use flexdyn::optimize::{minimize_sqp, NlpProblem, SqpOptions};
use flexdyn::trim::{self, nlp::TrimNlp, DragModel, TrimStatus};
use flexdyn::vehicle::{self, units::FPS_PER_KT, Vehicle};

fn load(name: &str) -> Vehicle<f64> {
    flexdyn::load(format!(
        "{}/studies/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

fn drag(v: &Vehicle<f64>) -> Option<DragModel> {
    DragModel::of(v).unwrap().map(|(d, _)| d)
}

fn speeds(from_kt: f64, to_kt: f64) -> Vec<f64> {
    (0..6)
        .map(|k| (from_kt + (to_kt - from_kt) * k as f64 / 5.0) * FPS_PER_KT)
        .collect()
}

/// The cases: (aircraft, speed range in kt). Geri is geometry-derived
/// (induced drag), mAEWing2 tables only (an LP, regularized).
const CASES: [(&str, f64, f64); 2] = [("geri", 30.0, 60.0), ("maewing2", 50.0, 100.0)];

/// Residuals of a trimmed point from the elastic model's own A and B rows
/// (not from the trim code): the alpha row gives lift, the q row the
/// pitching moment, the etadot rows the modal equilibrium (paper Eq. 17 at
/// rest), each plus the absolute terms CL_0, CM_0, CQ_0 the perturbation
/// model leaves out. Returned as coefficients (lift and moment) and as
/// generalized forces over qbar S cbar (modes).
fn elastic_residuals(v: &Vehicle<f64>, p: &trim::TrimPoint) -> (f64, f64, Vec<f64>) {
    let m = assemble(v, ModelKind::Elastic).unwrap();
    let n = v.n_modes();
    let qbar = 0.5 * v.density() * v.flight.speed.powi(2);
    let (qs, qsc) = (
        qbar * v.reference.area,
        qbar * v.reference.area * v.reference.chord,
    );
    let mv = v.mass() * v.flight.speed;
    let z = p.z();
    let row = |r: usize| {
        let mut s = m.a[(r, 1)] * p.alpha;
        for j in 0..n {
            s += m.a[(r, 4 + j)] * p.eta[j];
        }
        for (j, d) in z[1..].iter().enumerate() {
            s += m.b[(r, j)] * d;
        }
        s
    };
    // alpha row: -(qbar S / m V) (CL_alpha + CD_0) alpha - ... => CL
    let cl = -row(1) * mv / qs - v.rigid.cd_0 * p.alpha + v.rigid.cl_0;
    let cm = row(3) * v.mass.iyy / qsc + v.rigid.cm_0;
    let modal = (0..n)
        .map(|i| {
            let mi = v.modes[i].generalized_mass;
            (row(4 + n + i) + qsc * v.modes[i].cq_0 / mi) * mi / qsc
        })
        .collect();
    (cl - p.cl_target, cm, modal)
}

/// Trim residuals are zero to 1e-10 at every schedule point (coefficients
/// of order 0.1-1: 1e-10 is six orders above the round-off of the
/// polished KKT solve, far below any trim error that matters), checked with
/// the elastic model's matrices and, for lift and moment, with the SEA
/// model's residualized A and B (the files have CQ_0 = 0, so the SEA
/// perturbation model at eta_0 = 0 is the absolute one).
#[test]
fn schedule_points_satisfy_trim_with_the_model_matrices() {
    for (name, a, b) in CASES {
        let v = load(name);
        assert!(v.modes.iter().all(|m| m.cq_0 == 0.0));
        let s = trim::schedule(&v, ModelKind::Sea, &speeds(a, b)).unwrap();
        for p in &s.points {
            assert_eq!(p.status, TrimStatus::Optimal, "{name} at {}", p.speed);
            let vs = v.at_speed(p.speed);
            let (rl, rm, rq) = elastic_residuals(&vs, p);
            assert!(
                rl.abs() < 1e-10 && rm.abs() < 1e-10,
                "{name}: {rl:e} {rm:e}"
            );
            assert!(rq.iter().all(|r| r.abs() < 1e-10), "{name}: {rq:?}");
            // SEA model rows: no eta at all
            let sea = assemble(&vs, ModelKind::Sea).unwrap();
            let qbar = 0.5 * vs.density() * vs.flight.speed.powi(2);
            let qs = qbar * vs.reference.area;
            let z = p.z();
            let row = |r: usize| {
                sea.a[(r, 1)] * p.alpha
                    + z[1..]
                        .iter()
                        .enumerate()
                        .map(|(j, d)| sea.b[(r, j)] * d)
                        .sum::<f64>()
            };
            let cl = -row(1) * vs.mass() * vs.flight.speed / qs - vs.rigid.cd_0 * p.alpha;
            let cm = row(3) * vs.mass.iyy / (qs * vs.reference.chord);
            assert!((cl - p.cl_target).abs() < 1e-10, "{name} SEA lift {cl}");
            assert!(cm.abs() < 1e-10, "{name} SEA moment {cm}");
            // deflections within the limits
            for ((_, d), c) in p.deflections.iter().zip(&v.controls) {
                assert!(*d >= c.min_deg.to_radians() - 1e-12);
                assert!(*d <= c.max_deg.to_radians() + 1e-12);
            }
        }
        // the rigid schedule: rigid model rows, eta empty
        let r = trim::schedule(&v, ModelKind::Rigid, &speeds(a, b)).unwrap();
        for p in &r.points {
            assert!(p.eta.is_empty());
            let vs = v.at_speed(p.speed);
            let m = assemble(&vs, ModelKind::Rigid).unwrap();
            let qs = 0.5 * vs.density() * vs.flight.speed.powi(2) * vs.reference.area;
            let z = p.z();
            let row = |r: usize| {
                m.a[(r, 1)] * p.alpha
                    + z[1..]
                        .iter()
                        .enumerate()
                        .map(|(j, d)| m.b[(r, j)] * d)
                        .sum::<f64>()
            };
            let cl = -row(1) * vs.mass() * vs.flight.speed / qs - vs.rigid.cd_0 * p.alpha;
            assert!((cl - p.cl_target).abs() < 1e-10);
            assert!((row(3) * vs.mass.iyy / (qs * vs.reference.chord)).abs() < 1e-10);
        }
    }
}

/// With non-zero absolute terms (CL_0, CM_0, CQ_0) the residuals still
/// vanish: the constants enter exactly as the modal equation says.
#[test]
fn absolute_coefficients_enter_the_trim() {
    let mut v = load("maewing2");
    v.rigid.cl_0 = 0.05;
    v.rigid.cm_0 = 0.01;
    for (i, m) in v.modes.iter_mut().enumerate() {
        m.cq_0 = 0.02 * (i as f64 + 1.0);
    }
    let s = trim::schedule(&v, ModelKind::Elastic, &speeds(50.0, 100.0)).unwrap();
    let base = trim::schedule(&load("maewing2"), ModelKind::Elastic, &speeds(50.0, 100.0)).unwrap();
    for (p, q) in s.points.iter().zip(&base.points) {
        assert_eq!(p.status, TrimStatus::Optimal);
        let (rl, rm, rq) = elastic_residuals(&v.at_speed(p.speed), p);
        assert!(rl.abs() < 1e-10 && rm.abs() < 1e-10 && rq.iter().all(|r| r.abs() < 1e-10));
        // and they change the answer (the test would pass vacuously otherwise)
        assert!((p.alpha - q.alpha).abs() > 1e-4);
    }
}

/// The clarabel QP and the general SQP (independent evaluation path, exact
/// dual gradients) agree to 1e-6 rad on every variable at every point. The
/// SQP stops at a scaled KKT residual of 1e-10 here, so its distance to the
/// unique optimum is far below 1e-6.
#[test]
fn qp_and_sqp_schedules_agree() {
    let mut options = SqpOptions::default();
    options.settings.tolerance = 1e-10;
    options.max_iterations = 300;
    for (name, a, b) in CASES {
        let v = load(name);
        let d = drag(&v);
        for kind in [ModelKind::Sea, ModelKind::Rigid] {
            for speed in speeds(a, b) {
                let vs = v.at_speed(speed);
                let p = trim::trim_point(&v, kind, d.as_ref(), speed).unwrap();
                assert_eq!(p.status, TrimStatus::Optimal);
                let nlp = TrimNlp {
                    veh: &vs,
                    kind,
                    drag: d.as_ref(),
                    reg: p.regularization,
                };
                let x0 = vec![0.0; 1 + v.n_controls()];
                let sol = minimize_sqp(&nlp, &x0, &options, vec![]).unwrap();
                let z = p.z();
                let err = sol
                    .x
                    .iter()
                    .zip(&z)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                assert!(
                    err < 1e-6,
                    "{name} {kind:?} {speed}: QP {z:?} SQP {:?} ({:?})",
                    sol.x,
                    sol.status
                );
                // same drag, through the independent path
                let (_, _, obj, eta) = nlp.functions(&z).unwrap();
                let reg: f64 = z.iter().map(|x| x * x).sum::<f64>() * p.regularization;
                assert!((obj - reg - p.cd).abs() < 1e-12 * (1.0 + p.cd.abs()));
                for (a, b) in eta.iter().zip(&p.eta) {
                    assert!((a - b).abs() < 1e-12 * (1.0 + b.abs()));
                }
            }
        }
    }
}

/// The optimum against an exhaustive grid on a two-variable reduction:
/// all controls but three fixed at their optimal values, alpha and the
/// third control eliminated by the two trim equations, the remaining two
/// deflections on a 161 x 161 grid over their full limits and on a fine
/// grid (0.01 deg) around the optimum. No grid point within the limits has
/// less drag than the QP optimum (up to the regularization's effect,
/// `reg |z|^2`), and the fine grid comes within its resolution of it.
#[test]
fn optimum_beats_an_exhaustive_grid() {
    for ((name, a, b), free) in CASES.iter().zip([[0usize, 1, 3], [2, 3, 4]]) {
        let v = load(name);
        let d = drag(&v);
        let speed = speeds(*a, *b)[2];
        let vs = v.at_speed(speed);
        let p = trim::trim_point(&v, ModelKind::Sea, d.as_ref(), speed).unwrap();
        let nlp = TrimNlp {
            veh: &vs,
            kind: ModelKind::Sea,
            drag: d.as_ref(),
            reg: 0.0,
        };
        let zopt = p.z();
        let n = zopt.len();
        // the trim residuals are affine in z: probe them at unit steps
        let c = |z: &[f64]| {
            let (l, m, _, _) = nlp.functions(z).unwrap();
            [l, m]
        };
        let c0 = c(&vec![0.0; n]);
        let col = |k: usize| {
            let mut e = vec![0.0; n];
            e[k] = 1.0;
            let ck = c(&e);
            [ck[0] - c0[0], ck[1] - c0[1]]
        };
        let (ia, ib, ic) = (1 + free[0], 1 + free[1], 1 + free[2]);
        let (ja, jc) = (col(0), col(ic));
        let det = ja[0] * jc[1] - ja[1] * jc[0];
        assert!(det.abs() > 1e-8);
        let lim = |i: usize| {
            let c = &v.controls[i - 1];
            (c.min_deg.to_radians(), c.max_deg.to_radians())
        };
        let eval = |xa: f64, xb: f64| -> Option<f64> {
            let mut z = zopt.clone();
            z[ia] = xa;
            z[ib] = xb;
            z[0] = 0.0;
            z[ic] = 0.0;
            let r = c(&z);
            // solve [ja jc] [alpha, x_c] = -r
            let alpha = (-r[0] * jc[1] + r[1] * jc[0]) / det;
            let xc = (-ja[0] * r[1] + ja[1] * r[0]) / det;
            let (lo, hi) = lim(ic);
            if xc < lo || xc > hi {
                return None;
            }
            z[0] = alpha;
            z[ic] = xc;
            let (l, m, cd, _) = nlp.functions(&z).unwrap();
            assert!(l.abs() < 1e-9 && m.abs() < 1e-9);
            Some(cd)
        };
        let reg_effect = p.regularization * zopt.iter().map(|x| x * x).sum::<f64>();
        let mut best = f64::INFINITY;
        let ((la, ha), (lb, hb)) = (lim(ia), lim(ib));
        for i in 0..=160 {
            for j in 0..=160 {
                let xa = la + (ha - la) * i as f64 / 160.0;
                let xb = lb + (hb - lb) * j as f64 / 160.0;
                if let Some(cd) = eval(xa, xb) {
                    best = best.min(cd);
                }
            }
        }
        assert!(
            best >= p.cd - reg_effect - 1e-12,
            "{name}: grid {best} < QP {}",
            p.cd
        );
        let step = 0.01_f64.to_radians();
        let mut fine = f64::INFINITY;
        for i in -50..=50 {
            for j in -50..=50 {
                let xa = (zopt[ia] + step * i as f64).clamp(la, ha);
                let xb = (zopt[ib] + step * j as f64).clamp(lb, hb);
                if let Some(cd) = eval(xa, xb) {
                    fine = fine.min(cd);
                }
            }
        }
        assert!(
            fine >= p.cd - reg_effect - 1e-12,
            "{name}: fine {fine} < {}",
            p.cd
        );
        // within the grid's resolution: drag gradient x 0.01 deg, bounded by 1e-6
        assert!(
            fine - p.cd < 1e-6,
            "{name}: fine grid {fine} vs QP {}",
            p.cd
        );
    }
}

/// The SQP form's exact (dual) gradients against central differences
/// (step 1e-6 rad; the functions are quadratic, so the truncation error is
/// zero and the round-off about 1e-10 relative).
#[test]
fn sqp_gradients_match_finite_differences() {
    for (name, a, _) in CASES {
        let v = load(name);
        let d = drag(&v);
        let vs = v.at_speed(a * FPS_PER_KT);
        let nlp = TrimNlp {
            veh: &vs,
            kind: ModelKind::Sea,
            drag: d.as_ref(),
            reg: 1e-6,
        };
        let n = 1 + v.n_controls();
        let x: Vec<f64> = (0..n).map(|k| 0.03 - 0.011 * k as f64).collect();
        let der = nlp.derivatives(&x).unwrap();
        let h = 1e-6;
        for k in 0..n {
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[k] += h;
            xm[k] -= h;
            let (fp, fm) = (nlp.values(&xp).unwrap(), nlp.values(&xm).unwrap());
            let g = (fp.objective - fm.objective) / (2.0 * h);
            assert!(
                (g - der.gradient[k]).abs() < 1e-7 * (1.0 + g.abs()),
                "{name} dCD/dz{k}"
            );
            for i in 0..2 {
                let gc = (fp.constraints[i] - fm.constraints[i]) / (2.0 * h);
                assert!((gc - der.jacobian[(i, k)]).abs() < 1e-7 * (1.0 + gc.abs()));
            }
        }
    }
}

/// Limits that cannot trim give `infeasible` with the closest trim within
/// the limits (finite, inside the limits, missing CL or CM); a singular
/// static-elastic stiffness gives `divergence`; neither is a NaN.
#[test]
fn statuses_for_untrimmable_points() {
    let mut v = load("geri");
    for c in &mut v.controls {
        c.min_deg = -0.05;
        c.max_deg = 0.05;
    }
    let s = trim::schedule(&v, ModelKind::Sea, &[30.0 * FPS_PER_KT]).unwrap();
    let p = &s.points[0];
    assert_eq!(p.status, TrimStatus::Infeasible);
    assert!(p
        .deflections
        .iter()
        .all(|d| d.1.abs() <= 0.05_f64.to_radians() + 1e-12));
    assert!((p.cl - p.cl_target).abs() > 1e-4 || p.cm.abs() > 1e-4);
    assert!(p.cd.is_finite() && p.alpha.is_finite());

    let mut w = load("maewing2");
    let qsc = 0.5 * w.density() * w.flight.speed.powi(2) * w.reference.area * w.reference.chord;
    let m0 = &mut w.modes[0];
    let k = m0.generalized_mass * (2.0 * std::f64::consts::PI * m0.frequency_hz).powi(2) / qsc;
    m0.cq_eta[0] = k; // K[0,0] = 0 and, mode 0 decoupled, K singular
    for j in 1..w.modes.len() {
        w.modes[0].cq_eta[j] = 0.0;
        w.modes[j].cq_eta[0] = 0.0;
    }
    let s = trim::schedule(&w, ModelKind::Sea, &[w.flight.speed]).unwrap();
    assert_eq!(s.points[0].status, TrimStatus::Divergence);
}

/// The rigid-schedule comparison: the re-trimmed rigid schedule trims the
/// flexible aircraft (same residual check) and never has less drag than the
/// optimum.
#[test]
fn rigid_schedule_costs_drag() {
    for (name, a, b) in CASES {
        let v = load(name);
        let s = trim::schedule(&v, ModelKind::Sea, &speeds(a, b)).unwrap();
        for (p, c) in s.points.iter().zip(&s.rigid_schedule) {
            let c = c.as_ref().expect("comparison");
            assert_eq!(c.retrimmed.status, TrimStatus::Optimal);
            let (rl, rm, rq) = elastic_residuals(&v.at_speed(p.speed), &c.retrimmed);
            assert!(rl.abs() < 1e-10 && rm.abs() < 1e-10 && rq.iter().all(|r| r.abs() < 1e-10));
            let reg = p.regularization * p.z().iter().map(|x| x * x).sum::<f64>();
            assert!(c.drag_saved >= -reg - 1e-12, "{name}: {}", c.drag_saved);
        }
    }
}

/// The CLI's JSON is exactly the contract: `{"model", "points": [{"speed",
/// "speed_unit", "alpha", "deflections": [{"control", "value"}], "eta",
/// "CL", "CM", "CD", "status"}]}`.
#[test]
fn cli_json_contract() {
    use clap::Parser;
    let file = format!("{}/studies/maewing2.toml", env!("CARGO_MANIFEST_DIR"));
    let cli = flexdyn::cli::Cli::try_parse_from([
        "flexdyn",
        "trim",
        file.as_str(),
        "--speeds",
        "50kt..100kt",
        "--points",
        "6",
        "--json",
    ])
    .unwrap();
    let (r, out) = flexdyn::cli::run_captured(cli);
    r.unwrap();
    let doc: serde_json::Value = serde_json::from_str(&out).unwrap();
    let keys = |v: &serde_json::Value| {
        let mut k: Vec<String> = v.as_object().unwrap().keys().cloned().collect();
        k.sort();
        k
    };
    assert_eq!(keys(&doc), ["model", "points"]);
    assert_eq!(doc["model"], "sea");
    let pts = doc["points"].as_array().unwrap();
    assert_eq!(pts.len(), 6);
    assert_eq!(
        keys(&pts[0]),
        [
            "CD",
            "CL",
            "CM",
            "alpha",
            "deflections",
            "eta",
            "speed",
            "speed_unit",
            "status"
        ]
    );
    assert_eq!(pts[0]["speed"], 50.0);
    assert_eq!(pts[5]["speed"], 100.0);
    assert_eq!(pts[0]["speed_unit"], "kt");
    assert_eq!(keys(&pts[0]["deflections"][0]), ["control", "value"]);
    assert_eq!(pts[0]["eta"].as_array().unwrap().len(), 3);
}

/// Deflection limits: defaults, and errors that name the field.
#[test]
fn deflection_limits_are_validated() {
    let base = std::fs::read_to_string(format!(
        "{}/studies/maewing2.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    // the shipped file gives the cards' +-30 deg; without them, the defaults
    let shipped = flexdyn::parse("m2", &base, Some(vehicle::FileFormat::Toml)).unwrap();
    assert!(shipped
        .controls
        .iter()
        .all(|c| c.min_deg == -30.0 && c.max_deg == 30.0));
    let base: String = base
        .lines()
        .filter(|l| !l.starts_with("min_deg") && !l.starts_with("max_deg"))
        .map(|l| format!("{l}\n"))
        .collect();
    let v = flexdyn::parse("m2", &base, Some(vehicle::FileFormat::Toml)).unwrap();
    assert!(v
        .controls
        .iter()
        .all(|c| c.min_deg == vehicle::DEFAULT_MIN_DEG && c.max_deg == vehicle::DEFAULT_MAX_DEG));
    let with = |extra: &str| base.replacen("CD = 0.017", &format!("CD = 0.017\n{extra}"), 1);
    let e = flexdyn::parse("m2", &with("min_deg = 5.0\nmax_deg = -5.0"), None)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("controls[0].min_deg") && e.contains("min_deg <= max_deg"),
        "{e}"
    );
    let e = flexdyn::parse("m2", &with("max_deg = 120.0"), None)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("controls[0].max_deg") && e.contains("-90 to 90"),
        "{e}"
    );
    let v = flexdyn::parse("m2", &with("min_deg = -10.0\nmax_deg = 15.0"), None).unwrap();
    assert_eq!(
        (v.controls[0].min_deg, v.controls[0].max_deg),
        (-10.0, 15.0)
    );
    // registry: CL_0, CM_0, CQ_0 are parameters; the limits are not
    let names: Vec<String> = v.params().into_iter().map(|p| p.name).collect();
    for n in ["rigid.CL_0", "rigid.CM_0", "modes[2].CQ_0"] {
        assert!(names.iter().any(|x| x == n), "{n}");
    }
    assert!(!names.iter().any(|x| x.contains("min_deg")));
}
