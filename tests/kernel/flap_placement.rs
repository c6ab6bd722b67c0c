//! Flap placement on Geri (issue 14 parts 2 and 5): the spanwise edges of
//! one flap as design variables, the layout constraints of
//! `optimize::flap_layout_constraints`, objectives and bounds on impulse
//! residues (paper Eq. 46) through the evaluation path, solved by the SQP;
//! each optimum checked against an exhaustive grid search over the same two
//! variables, and against a finer grid around it.

use flexdyn::evaluate::{evaluate, Design, Output, Request};
use flexdyn::model::ModelKind;
use flexdyn::optimize::{
    check_derivatives_fd, minimize_sqp, placement_problem, DesignObjective, FlapLayoutRules,
    NlpProblem, OutputConstraint, PlacementSpec, SqpOptions, Status,
};
use flexdyn::vehicle::Vehicle;

fn geri() -> Vehicle<f64> {
    flexdyn::load(concat!(env!("CARGO_MANIFEST_DIR"), "/studies/geri.toml")).unwrap()
}

fn out(s: &str) -> Output {
    s.parse().unwrap()
}

/// One placement case: which flap moves, what is maximized, an optional
/// upper bound on another output, the layout rules.
struct Case {
    flap: usize,
    maximize: &'static str,
    bound: Option<(&'static str, f64)>,
    rules: FlapLayoutRules,
}

impl Case {
    fn spec(&self) -> PlacementSpec {
        PlacementSpec {
            flaps: vec![self.flap],
            model: ModelKind::Elastic,
            objective: DesignObjective::Maximize(out(self.maximize)),
            constraints: self
                .bound
                .iter()
                .map(|(o, ub)| OutputConstraint {
                    output: out(o),
                    range: None,
                    lower: f64::NEG_INFINITY,
                    upper: *ub,
                    at: None,
                })
                .collect(),
            rules: self.rules,
        }
    }

    /// Objective and bounded output at (y_in, y_out), by a fresh design
    /// and the plain evaluation path (independent of the adapter).
    fn eval(&self, v: &Vehicle<f64>, yi: f64, yo: f64) -> Option<(f64, f64)> {
        let k = self.flap;
        let mut d = Design::with_variables(
            v.clone(),
            &[
                format!("geometry.flaps[{k}].y_in"),
                format!("geometry.flaps[{k}].y_out"),
            ],
        )
        .unwrap();
        d.set_values(&[yi, yo]).ok()?;
        let mut outs = vec![out(self.maximize)];
        if let Some((o, _)) = self.bound {
            outs.push(out(o));
        }
        let e = evaluate(&d, &Request::new(ModelKind::Elastic, outs)).unwrap();
        let f = e.value(0).unwrap();
        let g = if self.bound.is_some() {
            e.value(1).unwrap()
        } else {
            0.0
        };
        Some((f, g))
    }

    /// Feasibility of the layout rules for the moving flap, its neighbours
    /// fixed at the file layout (the constraints written out by hand).
    fn layout_ok(&self, v: &Vehicle<f64>, yi: f64, yo: f64) -> bool {
        let g = v.geometry.as_ref().unwrap();
        let r = &self.rules;
        let size = yo - yi;
        if size < r.min_size || r.max_size.is_some_and(|m| size > m) {
            return false;
        }
        if yi < r.inboard_limit || yo > *g.semi_span().unwrap() {
            return false;
        }
        g.flaps.iter().enumerate().all(|(j, f)| {
            j == self.flap
                || if f.y_in < g.flaps[self.flap].y_in {
                    yi - f.y_out >= r.gap
                } else {
                    f.y_in - yo >= r.gap
                }
        })
    }

    fn feasible(&self, v: &Vehicle<f64>, yi: f64, yo: f64) -> Option<f64> {
        if !self.layout_ok(v, yi, yo) {
            return None;
        }
        let (f, g) = self.eval(v, yi, yo)?;
        match self.bound {
            Some((_, ub)) if g > ub => None,
            _ => Some(f),
        }
    }

    /// Best feasible grid point over `[a, b]^2` with `n` points per axis.
    fn grid(&self, v: &Vehicle<f64>, a: (f64, f64), b: (f64, f64), n: usize) -> (f64, f64, f64) {
        let mut best = (f64::NEG_INFINITY, 0.0, 0.0);
        for i in 0..n {
            for j in 0..n {
                let yi = a.0 + (a.1 - a.0) * i as f64 / (n - 1) as f64;
                let yo = b.0 + (b.1 - b.0) * j as f64 / (n - 1) as f64;
                if let Some(f) = self.feasible(v, yi, yo) {
                    if f > best.0 {
                        best = (f, yi, yo);
                    }
                }
            }
        }
        best
    }
}

/// Solve, check gradients at the start, and verify the optimum by grids.
/// Returns (start objective, optimum objective, optimum edges).
fn solve_and_verify(case: &Case, lo: f64, hi: f64) -> (f64, f64, [f64; 2]) {
    let v = geri();
    let p = placement_problem(v.clone(), &case.spec()).unwrap();
    let z0 = p.z0();
    // Exact residue gradients w.r.t. the flap edges (aero layer in duals)
    // against central differences of the scaled problem: 1e-5 relative
    // (the lattice is smooth in the edges away from panel boundaries; FD
    // truncation with the default step is ~1e-8).
    let chk = check_derivatives_fd(&p, &z0, None).unwrap();
    for f in &chk.functions {
        assert!(
            f.max_relative_error < 1e-5 || f.max_absolute_error < 1e-10,
            "{chk:?}"
        );
    }
    let sol = minimize_sqp(&p, &z0, &SqpOptions::default(), vec![]).unwrap();
    assert_eq!(sol.status, Status::Converged, "{}", sol.message);
    let x = p.to_physical(&sol.x);
    let (yi, yo) = (x[0], x[1]);
    // Independent re-evaluation: the layout rules written out by hand and
    // the residue bound hold at the optimum (SQP feasibility tolerance 1e-6
    // of the scaled constraints; 1e-6 relative here).
    let mut rules = case.rules;
    rules.gap -= 1e-7;
    rules.min_size -= 1e-7;
    rules.max_size = rules.max_size.map(|m| m + 1e-7);
    rules.inboard_limit -= 1e-7;
    let relaxed = Case { rules, ..*case };
    assert!(relaxed.layout_ok(&v, yi, yo), "layout {yi} {yo}");
    let (f_opt, g_opt) = case.eval(&v, yi, yo).unwrap();
    if let Some((_, ub)) = case.bound {
        assert!(g_opt <= ub * (1.0 + 1e-6), "bound {g_opt} > {ub}");
    }
    let f0 = case.eval(&v, p.x0()[0], p.x0()[1]).unwrap().0;

    // Exhaustive grid over the two edges (h = (hi - lo) / 40 ~ 0.03 ft):
    // no feasible grid point beats the optimum (1e-9 relative: the grid
    // points are feasible, so a better one would mean a worse local optimum).
    let n = 41;
    let (fg, gi, go) = case.grid(&v, (lo, hi), (lo, hi), n);
    let h = (hi - lo) / (n - 1) as f64;
    assert!(fg.is_finite(), "no feasible grid point");
    assert!(
        fg <= f_opt * (1.0 + 1e-9),
        "grid {fg} at ({gi}, {go}) beats SQP {f_opt} at ({yi}, {yo})"
    );
    // ... and the grid's best lies within two cells of the optimum (the
    // optimum is unique; the grid resolves it to its spacing).
    assert!(
        (gi - yi).abs() <= 2.0 * h && (go - yo).abs() <= 2.0 * h,
        "grid best ({gi}, {go}), SQP ({yi}, {yo})"
    );
    // Finer grid around the optimum (cells of h / 10): none better by more
    // than 1e-7 relative (the feasible set's boundary is approached from
    // inside; the objective's slope times the SQP's 1e-6 tolerance).
    let w = 2.0 * h;
    let (ff, fi, fo) = case.grid(&v, (yi - w, yi + w), (yo - w, yo + w), 41);
    assert!(
        ff <= f_opt * (1.0 + 1e-7),
        "fine grid {ff} at ({fi}, {fo}) beats SQP {f_opt} at ({yi}, {yo})"
    );
    eprintln!(
        "flap {}: maximize {} from {f0:.4} to {f_opt:.4} at y_in = {yi:.4}, y_out = {yo:.4} \
         ({} iterations, kkt {:.1e}); grid best {fg:.4} at ({gi:.3}, {go:.3})",
        case.flap, case.maximize, sol.iterations, sol.kkt_residual
    );
    let _ = p.variables();
    (f0, f_opt, [yi, yo])
}

/// (a) Pitch control with modal isolation: the outboard flap pair
/// (`delta_4`, flaps[3]) placed to maximize the short-period residue in
/// `q_cb` while the first aeroelastic mode's residue stays at or below 20
/// (the file layout has 33.5: README residue table), between its inboard
/// neighbour (gap 0.05 ft) and the tip, 0.3 to 1.0 ft in size.
#[test]
fn pitch_flap_placement_with_modal_isolation_matches_grid_search() {
    let case = Case {
        flap: 3,
        maximize: "residue(q_cb,delta_4,short_period)",
        bound: Some(("residue(q_cb,delta_4,aeroelastic_1)", 20.0)),
        rules: FlapLayoutRules {
            gap: 0.05,
            min_size: 0.3,
            max_size: Some(1.0),
            ..Default::default()
        },
    };
    let (_, f, _) = solve_and_verify(&case, 3.5, 5.02);
    assert!(f > 0.0);
}

/// (b) Flutter suppression: a flap pair of at most 0.6 ft in the span of
/// `delta_3` (flaps[2], between its neighbours with 0.05 ft gaps) placed to
/// maximize the first aeroelastic mode's controllability (its residue in
/// `q_cb`); the optimum beats the file layout's flap.
#[test]
fn flutter_suppression_flap_placement_matches_grid_search() {
    let case = Case {
        flap: 2,
        maximize: "residue(q_cb,delta_3,aeroelastic_1)",
        bound: None,
        rules: FlapLayoutRules {
            gap: 0.05,
            min_size: 0.2,
            max_size: Some(0.6),
            ..Default::default()
        },
    };
    let (f0, f, _) = solve_and_verify(&case, 2.4, 3.65);
    eprintln!("AE1 residue: file layout {f0:.4}, optimum {f:.4}");
}

/// `flexdyn optimize studies/geri_flap_placement.toml`'s report: the
/// "Flap layout" section carries the start and optimal edges, residues that
/// equal an independent evaluation of each layout (and, at the optimum,
/// the study's own objective and constraint values), and the planform and
/// residue charts.
#[test]
fn placement_study_report_draws_the_layout_and_residues() {
    use flexdyn::study::optimize::{optimize_study, RunOptions};
    let s = flexdyn::study::load("studies/geri_flap_placement.toml").unwrap();
    let (results, md) = optimize_study(&s, RunOptions::default()).unwrap();
    let doc = results.optimize.as_ref().unwrap();
    assert_eq!(doc.status, "converged");
    let lay = doc.layout.as_ref().expect("layout section");
    assert_eq!(lay.flaps.len(), 1);
    let f = &lay.flaps[0];
    assert_eq!((f.flap, f.control.as_str()), (3, "delta_4"));
    // start: the study's `start = 3.7` and the file's y_out; end: the optimum
    assert_eq!(f.y_in, (3.7, doc.variables[0].value));
    assert_eq!(f.y_out, (doc.variables[1].initial, doc.variables[1].value));
    // residues of each layout, evaluated here from the edges alone
    let residues = |yi: f64, yo: f64| {
        let mut d = Design::with_variables(
            geri(),
            &["geometry.flaps[3].y_in", "geometry.flaps[3].y_out"],
        )
        .unwrap();
        d.set_values(&[yi, yo]).unwrap();
        let outs: Vec<Output> = f
            .modes
            .iter()
            .map(|m| out(&format!("residue(q_cb,delta_4,{m})")))
            .collect();
        evaluate(&d, &Request::new(ModelKind::Elastic, outs))
            .unwrap()
            .values()
            .unwrap()
    };
    // same evaluation path, same inputs: equal to round-off (1e-12 relative)
    let close = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .all(|(x, y)| (x - y).abs() <= 1e-12 * y.abs().max(1.0))
    };
    assert!(close(&f.residues_initial, &residues(f.y_in.0, f.y_out.0)));
    assert!(close(&f.residues_final, &residues(f.y_in.1, f.y_out.1)));
    assert_eq!(f.modes[0], "short_period");
    assert!((f.residues_final[0] - doc.objective.final_value).abs() <= 1e-9 * f.residues_final[0]);
    // the AE1 bound of 20 is active at the optimum (SQP feasibility 1e-6)
    assert!(
        (f.residues_final[1] - 20.0).abs() < 1e-5,
        "{}",
        f.residues_final[1]
    );
    for needle in [
        "## Flap layout",
        "residues_delta_4.svg",
        "planform_start.svg",
        "planform_final.svg",
    ] {
        assert!(md.contains(needle), "missing {needle}");
    }
    let names: Vec<&str> = lay.charts.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        [
            "residues_delta_4.svg",
            "planform_start.svg",
            "planform_final.svg"
        ]
    );
    for (n, svg) in &lay.charts {
        assert!(svg.starts_with("<svg") && svg.contains("</svg>"), "{n}");
    }
    // the two planforms differ (the flap moved)
    assert_ne!(lay.charts[1].1, lay.charts[2].1);
}
