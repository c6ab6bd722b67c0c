//! The aero layer's antisymmetric half: roll- and yaw-rate derivatives,
//! antisymmetric flaps and modes, fed into six-DOF files whose tables come
//! from their geometry (`derivatives = "geometry"` with `[six_dof]`).

use crate::common;
use common::*;
use flexdyn::aero::{derivatives, Options};
use flexdyn::evaluate::{Design, Output, Request};
use flexdyn::model::ModelKind;
use flexdyn::Vehicle;

fn root(p: &str) -> String {
    format!("{}/{p}", env!("CARGO_MANIFEST_DIR"))
}

fn lateral(v: &Vehicle<f64>) -> flexdyn::aero::AeroDerivatives<f64> {
    derivatives(v, Options { lateral: true }).expect("derives")
}

/// An elliptic wing against lifting-line theory (Prandtl; section lift
/// slope 2 pi), derived for this test as the classic `Cl_p = -pi A / (4 (A
/// + 4))` is: a roll rate's (and a yaw rate's) linear incidence excites
/// the second Fourier term of the circulation, whose induced angle reduces
/// it by `A / (A + 4)`. Then
/// - `Cl_r = (CL / 4) (A + 3) / (A + 4)`: the Kutta-Joukowski force of the
///   trim circulation in the local speed `V - r y` (`CL / 8`) plus the
///   circulation of the scaled freestream incidence (`CL (A + 2) / (8 (A +
///   4))`, the geometric trim angle being `CL (A + 2) / (2 pi A)`);
/// - `Cn_p = -(CL / 8) (A - 2) / (A + 4)`: the trim lift tilted forward by
///   the effective roll incidence (`-(CL / 8) A / (A + 4)`) and the roll
///   loading's induced drag at the trim downwash (`CL / (4 (A + 4))`);
///   `-CL / 8` as A grows (Etkin, *Dynamics of Flight*, Sec. 5.7).
///
/// Lifting-line theory becomes exact as A grows; at moderate A it
/// overstates the roll damping (the lattice's lifting surface resolves the
/// chordwise loading it lumps). Measured differences: at most 5.0 % at
/// A = 13 (`Cl_p`), 0.5 % at A = 51. Tolerance 6 % at every A, 1 % at
/// A = 51, and the difference must shrink as A grows.
#[test]
fn elliptic_wing_roll_and_yaw_rates_match_lifting_line_theory() {
    let mut errs = Vec::new();
    for s in [5.0, 10.0, 20.0] {
        let text = wing_file(&elliptic(s, 1.0, 40), 1.0, 0.25, (40, 4), "");
        let v = vehicle(&text);
        let a = v.reference.span.powi(2) / v.reference.area;
        let d = lateral(&v);
        let cl = d.rigid.cl_alpha * d.trim_alpha;
        let cl_p = d.rigid.roll_p.expect("lateral");
        let cl_r = d.rigid.roll_r.expect("lateral");
        let cn_p = d.rigid.yaw_p.expect("lateral");
        let ll_p = -std::f64::consts::PI * a / (4.0 * (a + 4.0));
        let ll_r = cl / 4.0 * (a + 3.0) / (a + 4.0);
        let ll_n = -cl / 8.0 * (a - 2.0) / (a + 4.0);
        println!(
            "A = {a:.1}: Cl_p {cl_p:.4} ({ll_p:.4}), Cl_r / CL {:.4} ({:.4}), Cn_p / CL {:.4} ({:.4})",
            cl_r / cl,
            ll_r / cl,
            cn_p / cl,
            ll_n / cl
        );
        errs.push([cl_p / ll_p - 1.0, cl_r / ll_r - 1.0, cn_p / ll_n - 1.0].map(f64::abs));
    }
    assert!(errs.iter().flatten().all(|e| *e < 0.06), "{errs:?}");
    assert!(errs[2].iter().all(|e| *e < 0.01), "{errs:?}");
    for q in 0..3 {
        assert!(errs[2][q] < errs[0][q], "difference grows with A: {errs:?}");
    }
}

/// An aileron (an antisymmetric flap pair, right trailing edge down) rolls
/// left and yaws right: the right wing's extra lift carries extra induced
/// drag (adverse yaw, `Cn_delta_a Cl_delta_a < 0`). That yawing moment is
/// induced drag about the trim loading, so it is proportional to the trim
/// lift coefficient: twice the weight, twice `Cn` (to rounding), the same
/// `Cl`. A symmetric input has exactly no yawing or rolling moment.
#[test]
fn aileron_yaw_is_adverse_and_proportional_to_the_trim_lift() {
    let flap = "[[geometry.flaps]]\ncontrol = \"ail\"\ny_in = 3.0\ny_out = 4.5\nchord_fraction = 0.25\n[[controls]]\nname = \"ail\"\n";
    let wing = wing_file(
        &[(0.0, 0.0, 1.2), (5.0, 0.3, 0.6)],
        1.0,
        0.25,
        (20, 6),
        flap,
    );
    let d1 = lateral(&vehicle(&wing));
    let d2 = lateral(&vehicle(&wing.replace("mass = 1.0", "mass = 2.0")));
    let (c1, c2) = (&d1.controls[0], &d2.controls[0]);
    let (cl1, cn1) = (
        c1.roll_antisymmetric.unwrap(),
        c1.yaw_antisymmetric.unwrap(),
    );
    assert!(cl1 < 0.0 && cn1 > 0.0, "Cl {cl1}, Cn {cn1}");
    assert!((d2.trim_alpha / d1.trim_alpha - 2.0).abs() < 1e-12);
    assert!((c2.yaw_antisymmetric.unwrap() / cn1 - 2.0).abs() < 1e-10);
    assert_eq!(c2.roll_antisymmetric.unwrap(), cl1);
    // the symmetric half-span shape of a mode neither rolls nor yaws
    let mode = "[[modes]]\nname = \"bend\"\nfrequency_hz = 5.0\ndamping = 0.02\ngeneralized_mass = 1.0\nshape.y = [0.0, 5.0]\nshape.x_axis = [0.3, 0.5]\nshape.plunge = [0.0, 1.0]\nshape.twist = [0.0, 0.2]\n";
    let with_mode = wing_file(
        &[(0.0, 0.0, 1.2), (5.0, 0.3, 0.6)],
        1.0,
        0.25,
        (20, 6),
        mode,
    );
    let m = &lateral(&vehicle(&with_mode)).modes[0];
    assert_eq!(m.roll_eta, 0.0);
    assert_eq!(m.roll_etadot, 0.0);
    assert_eq!(m.yaw_eta, Some(0.0));
    assert_eq!(m.yaw_etadot, Some(0.0));
    assert_eq!(m.cq_p, Some(0.0));
    assert_eq!(m.cq_r, Some(0.0));
}

fn geri_geometry() -> Vehicle<f64> {
    flexdyn::load(root("studies/geri_6dof_geometry.toml")).expect("shipped file loads")
}

/// The geometry-derived six-DOF Geri carries the lattice's lateral rows in
/// its model: `Cl_p`, `Cl_r`, `Cn_p` and each pair's `Cl`, `Cn` are the
/// aero layer's numbers, a symmetric pair has none, an antisymmetric one no
/// `CL`, `CM`, `CD`, and its generalized forces are by `qbar S b` (the
/// lattice's by `qbar S cbar` times `cbar / b`); a mode's `CQ_p` is the
/// lattice's per `p b / 2V` converted to per `p / V` (`cbar / 2`, per_V
/// rates). Schmidt's aileron roll `Cl_delta_a4 = 0.1568` (his positive
/// deflection rolls right wing down) has the lattice's magnitude: 0.156.
#[test]
fn geometry_derived_six_dof_file_takes_the_lateral_rows_of_the_lattice() {
    let v = geri_geometry();
    let sd = v.six_dof.as_ref().expect("six-DOF");
    let d = lateral(&v);
    assert_eq!(sd.lateral.croll_p, d.rigid.roll_p.unwrap());
    assert_eq!(sd.lateral.croll_r, d.rigid.roll_r.unwrap());
    assert_eq!(sd.lateral.cn_p, d.rigid.yaw_p.unwrap());
    // Schmidt's tables keep what the lattice cannot give
    assert_eq!(sd.lateral.cy_beta, -0.21);
    assert_eq!(sd.lateral.cn_r, -0.01);
    let (cbar, b) = (v.reference.chord, v.reference.span);
    for c in &d.controls {
        let vc = &v.controls[c.control];
        let l = vc.lateral.as_ref().expect("six-DOF control");
        if vc.symmetry == flexdyn::vehicle::Symmetry::Antisymmetric {
            assert_eq!(l.croll, c.roll_antisymmetric.unwrap());
            assert_eq!(l.cn, c.yaw_antisymmetric.unwrap());
            assert_eq!((vc.cl, vc.cm, vc.cd), (0.0, 0.0, 0.0));
            for (m, dm) in v.modes.iter().zip(&d.modes) {
                let x = dm.cq_delta[d.controls.iter().position(|o| o.name == c.name).unwrap()];
                assert!((m.cq_delta[c.control] - x * cbar / b).abs() <= 1e-15 * x.abs().max(1e-3));
            }
        } else {
            assert_eq!((l.croll, l.cn), (0.0, 0.0));
            assert!(vc.cl > 0.0);
        }
    }
    let a4 = v.control_index("delta_a4").expect("delta_a4");
    let cl = v.controls[a4].lateral.as_ref().unwrap().croll;
    assert!((cl.abs() / 0.1568 - 1.0).abs() < 0.05, "{cl}");
    for (m, dm) in v.modes.iter().zip(&d.modes) {
        let ml = m.lateral.as_ref().expect("six-DOF mode");
        assert_eq!(ml.croll_eta, dm.roll_eta);
        assert_eq!(ml.cn_etadot, dm.yaw_etadot.unwrap());
        let want = dm.cq_p.unwrap() * cbar / 2.0;
        assert!((ml.cq_p - want).abs() <= 1e-15 * want.abs().max(1e-3));
    }
}

/// Every derived lateral row is differentiable in the flap layout and the
/// planform: roll power, the reversal-free rolling moment of the outboard
/// pair and the Dutch roll damping, by dual numbers through the lattice,
/// against central differences of the re-derived aircraft (step 1e-4
/// relative: its truncation error is ~1e-8 relative, while at 1e-6 the
/// eigen-solver's rounding already moves the Dutch roll damping's
/// difference quotient by 1e-3; bound 1e-5 of the largest entry).
#[test]
fn lateral_outputs_are_differentiable_in_the_flap_layout() {
    let outs = Output::parse_list("roll_power(delta_a4),dutch_roll.zeta,B[p,delta_a4]")
        .expect("outputs parse");
    let design = Design::with_variables(
        geri_geometry(),
        &[
            "geometry.flaps[7].y_in",
            "geometry.flaps[7].y_out",
            "geometry.sections[4].chord",
        ],
    )
    .expect("variables exist");
    let req = Request::new(ModelKind::Elastic, outs).jacobian();
    crate::common::assert_gradients_match_central_differences(&design, &req, 1e-4, 1e-5);
}

/// Bad input: a geometry flap cannot drive a control declared a single
/// surface (the lattice's flaps are left/right pairs), and the error names
/// the field.
#[test]
fn a_flap_of_a_single_surface_control_is_an_error_naming_it() {
    let text = std::fs::read_to_string(root("studies/geri_6dof_geometry.toml")).unwrap();
    let bad = text.replacen("symmetry = \"antisymmetric\"", "symmetry = \"single\"", 1);
    let e = flexdyn::parse("x.toml", &bad, None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("controls[4].symmetry"), "{e}");
    assert!(e.contains("left/right pair"), "{e}");
}

/// `flexdyn optimize studies/geri_roll_placement.toml` converges, its
/// optimum is feasible (layout rules; reversal and flutter above their
/// bounds), and no layout of a 41 x 41 grid over the same feasible set
/// (outboard wing, size 0.3 to 1.149 ft) has more roll power than it by more
/// than the grid's own resolution allows (0.1 % of the roll power: the
/// optimum lies between grid points; the grid's best is within 0.1 % above).
#[test]
fn roll_placement_study_converges_to_the_grid_search_optimum() {
    use flexdyn::study::optimize::{optimize_study, RunOptions};
    let s = flexdyn::study::load("studies/geri_roll_placement.toml").unwrap();
    let (results, _) = optimize_study(&s, RunOptions::default()).unwrap();
    let doc = results.optimize.as_ref().unwrap();
    assert_eq!(doc.status, "converged");
    let (yi, yo) = (doc.variables[0].value, doc.variables[1].value);
    assert!(yi >= 3.0 - 1e-9 && yo <= 5.01148 + 1e-9);
    let size = yo - yi;
    assert!((0.3 - 1e-9..=1.149 + 1e-9).contains(&size), "{size}");
    let best = doc.objective.final_value;
    let vars = ["geometry.flaps[7].y_in", "geometry.flaps[7].y_out"];
    let mut d = Design::with_variables(geri_geometry(), &vars).unwrap();
    let power = |d: &Design| {
        flexdyn::evaluate::evaluate(
            d,
            &Request::new(
                ModelKind::Elastic,
                vec![Output::parse_list("roll_power(delta_a4)").unwrap()[0].clone()],
            ),
        )
        .unwrap()
        .value(0)
        .unwrap()
    };
    d.set_values(&[yi, yo]).unwrap();
    assert!((power(&d) - best).abs() <= 1e-12 * best.abs());
    let mut grid_best = f64::INFINITY;
    for i in 0..=40 {
        for j in 0..=40 {
            let a = 3.0 + (5.01148 - 0.3 - 3.0) * i as f64 / 40.0;
            let w = 0.3 + (1.149 - 0.3) * j as f64 / 40.0;
            if a + w > 5.01148 {
                continue;
            }
            d.set_values(&[a, a + w]).unwrap();
            grid_best = grid_best.min(power(&d));
        }
    }
    assert!(
        best <= grid_best + 1e-3 * best.abs(),
        "optimum {best}, grid {grid_best}"
    );
    assert!(best < -0.29, "{best}");
}
