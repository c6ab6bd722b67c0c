//! Six-DOF models: the longitudinal and lateral blocks, the input rules of
//! the six-DOF fields, and the registry.

use flexdyn::linalg::eigen;
use flexdyn::model::{assemble, ModelKind};
use flexdyn::vehicle::FileFormat;
use nalgebra::{Complex, DMatrix};

fn root(p: &str) -> String {
    format!("{}/{p}", env!("CARGO_MANIFEST_DIR"))
}

fn maewing1_text() -> String {
    std::fs::read_to_string(root("studies/maewing1.toml")).expect("maewing1.toml")
}

/// mAEWing1 with a six-DOF part in stability axes: the lateral rigid
/// derivatives of Geri's set and the given extra text in `[mass]`, after
/// `[six_dof]` and at the end.
fn six_dof_text(mass_extra: &str, six_dof: &str, tail: &str) -> String {
    let text = maewing1_text();
    let text = text.replacen(
        "[mass]\n",
        &format!("[mass]\nixx = 1.947\nizz = 2.006\n{mass_extra}"),
        1,
    );
    format!(
        "{text}\n[six_dof]\n{six_dof}\n[lateral]\nCY_beta = -0.21\nCY_p = 0.006\nCY_r = 0.073\n\
         Cl_beta = -0.0044\nCl_p = -0.549\nCl_r = 0.011\nCn_beta = 0.03\nCn_p = -0.008\nCn_r = -0.01\n{tail}"
    )
}

fn parse(text: &str) -> Result<flexdyn::vehicle::Vehicle<f64>, String> {
    flexdyn::parse("x.toml", text, Some(FileFormat::Toml)).map_err(|e| e.to_string())
}

fn sorted(mut z: Vec<Complex<f64>>) -> Vec<Complex<f64>> {
    z.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    z
}

fn eigenvalues(a: &DMatrix<f64>) -> Vec<Complex<f64>> {
    sorted(eigen(a).expect("eigen").values.to_vec())
}

/// With no lateral coupling (stability axes, no mode lateral data) the
/// six-DOF poles are the longitudinal model's and those of the 4x4 rigid
/// lateral block, for every model (to 1e-9 relative to the largest pole:
/// the two are eigenvalues of block-diagonal permutations of one matrix).
#[test]
fn zero_lateral_coupling_gives_the_longitudinal_poles_and_the_lateral_block() {
    let long = parse(&maewing1_text()).expect("maewing1");
    let six = parse(&six_dof_text("", "axes = \"stability\"", "")).expect("six-DOF file");
    for kind in [ModelKind::Rigid, ModelKind::Elastic, ModelKind::Sea] {
        let a6 = assemble(&six, kind).expect("six-DOF model").a;
        let al = assemble(&long, kind).expect("longitudinal model").a;
        let nl = al.nrows();
        assert_eq!(a6.nrows(), nl + 4, "{kind:?}");
        // the lateral block: rows and columns 4..8 of the six-DOF matrix
        let lat = a6.view((4, 4), (4, 4)).clone_owned();
        let mut expected = eigenvalues(&al);
        expected.extend(eigenvalues(&lat));
        let expected = sorted(expected);
        let got = eigenvalues(&a6);
        let scale = expected.iter().map(|z| z.norm()).fold(1.0, f64::max);
        for (g, e) in got.iter().zip(&expected) {
            assert!((g - e).norm() <= 1e-9 * scale, "{kind:?}: {g} vs {e}");
        }
        // and the longitudinal block is the longitudinal model's, entry by
        // entry (same formulas, same order of operations: exact)
        let idx: Vec<usize> = (0..4).chain(8..nl + 4).collect();
        for (i, &r) in idx.iter().enumerate() {
            for (j, &c) in idx.iter().enumerate() {
                assert_eq!(a6[(r, c)], al[(i, j)], "{kind:?} A[{r},{c}]");
            }
        }
    }
}

/// The lateral block is the documented one: `beta` row `Y_beta/V`, `g/V`,
/// `Y_p/V`, `Y_r/V - 1`; `p` and `r` rows `L/Ixx`, `N/Izz`, rates times
/// `b/2V` (no `Ixz`); with `Ixz` the inverse inertia couples them.
#[test]
fn lateral_rows_follow_the_documented_equations_with_and_without_ixz() {
    for ixz in [0.0, 0.3] {
        let v = parse(&six_dof_text(
            &format!("ixz = {ixz}\n"),
            "axes = \"stability\"",
            "",
        ))
        .expect("six-DOF file");
        let a = assemble(&v, ModelKind::Rigid).expect("rigid").a;
        let speed = v.flight.speed;
        let qbar = 0.5 * v.density() * speed * speed;
        let (s, b) = (v.reference.area, v.reference.span);
        let m = v.mass();
        let g = v.gravity();
        let (ixx, izz) = (1.947, 2.006);
        let b2v = b / (2.0 * speed);
        let close = |x: f64, y: f64, what: &str| {
            assert!(
                (x - y).abs() <= 1e-12 * y.abs().max(1.0),
                "{what}: {x} vs {y}"
            )
        };
        close(a[(4, 4)], -0.21 * qbar * s / m / speed, "Y_beta/V");
        close(a[(4, 5)], g / speed, "g/V");
        close(
            a[(4, 7)],
            (0.073 * b2v * qbar * s / m - speed) / speed,
            "Y_r/V - 1",
        );
        close(a[(5, 6)], 1.0, "phidot = p");
        let det = ixx * izz - ixz * ixz;
        let (l, n) = (-0.549 * b2v * qbar * s * b, -0.008 * b2v * qbar * s * b);
        close(a[(6, 6)], (izz * l + ixz * n) / det, "L'_p");
        close(a[(7, 6)], (ixz * l + ixx * n) / det, "N'_p");
    }
}

/// Every six-DOF value is a registry parameter with a unit.
#[test]
fn six_dof_values_are_registry_parameters() {
    let v = parse(&six_dof_text("ixz = 0.1\n", "axes = \"stability\"", "")).expect("file");
    let params = v.params();
    let unit = |name: &str| {
        params
            .iter()
            .find(|p| p.name == name)
            .map(|p| p.unit.clone())
            .unwrap_or_else(|| panic!("{name} is not a parameter"))
    };
    assert_eq!(unit("lateral.Cl_p"), "per (rate b/2V)");
    assert_eq!(unit("lateral.Cn_beta"), "per rad");
    assert_eq!(unit("mass.ixz"), "slug ft^2");
    assert_eq!(unit("six_dof.alpha0_deg"), "deg");
    assert_eq!(unit("controls[0].lateral.Cl"), "per rad");
    assert_eq!(unit("modes[0].lateral.CQ_p"), "per (rate/V)");
    let changed = v.with_param("lateral.Cl_p", -0.6).expect("set");
    assert_eq!(changed.six_dof.expect("six-DOF").lateral.croll_p, -0.6);
    // a longitudinal file has none of them
    let long = parse(&maewing1_text()).expect("maewing1");
    assert!(!long.params().iter().any(|p| p.name.contains("lateral")
        || p.name.starts_with("six_dof")
        || p.name.starts_with("mass.ix")));
}

/// Bad six-DOF input is an error naming the field and saying what was
/// expected, never a panic or a silent default.
#[test]
fn bad_six_dof_input_names_the_field() {
    let cases: Vec<(String, &str, &str)> = vec![
        (
            six_dof_text("ixz = 2.0\n", "", ""),
            "mass.ixz",
            "Ixx Izz - Ixz^2 > 0",
        ),
        (
            six_dof_text("", "alpha0_deg = 2.0", ""),
            "six_dof.alpha0_deg",
            "axes = \"body\"",
        ),
        (
            six_dof_text("", "", "").replacen(
                "[[controls]]\n",
                "[[controls]]\nsymmetry = \"antisymmetric\"\nlateral = { Cl = 0.1 }\n",
                1,
            ),
            "controls[0].CL",
            "antisymmetric has no longitudinal derivatives",
        ),
        (
            six_dof_text("", "", "").replacen(
                "[[controls]]\n",
                "[[controls]]\nsymmetry = \"antisymmetric\"\n",
                1,
            ),
            "controls[0].lateral",
            "needs its lateral derivatives",
        ),
        (
            maewing1_text().replacen("[mass]\n", "[mass]\nixx = 1.0\n", 1),
            "mass.ixx",
            "add a [six_dof] section",
        ),
        (
            format!(
                "{}\n[lateral]\nCY_beta = -0.2\nCl_beta = -0.01\nCl_p = -0.5\nCn_beta = 0.03\nCn_r = -0.01\n",
                maewing1_text()
            ),
            "lateral",
            "add a [six_dof] section",
        ),
        (
            maewing1_text().replacen("[mass]\n", "[mass]\nixx = 1.947\nizz = 2.006\n", 1)
                + "\n[six_dof]\n",
            "lateral",
            "[lateral] with CY_beta",
        ),
        (
            six_dof_text("", "", "").replacen("Cl_p = -0.549\n", "", 1),
            "lateral.Cl_p",
            "missing",
        ),
        (
            six_dof_text("", "", "").replacen("Cl_p = -0.549\n", "Cl_P = -0.549\n", 1),
            "Cl_P",
            "unknown key",
        ),
    ];
    for (text, field, expected) in cases {
        let e = parse(&text).expect_err(field);
        assert!(
            e.contains(field) && e.contains(expected),
            "expected an error naming `{field}` with `{expected}`, got: {e}"
        );
    }
    // a mode declared symmetric with a lateral coefficient
    let text = six_dof_text("", "", "").replacen(
        "[[modes]]\n",
        "[[modes]]\nsymmetry = \"symmetric\"\nlateral = { Cl_eta = 0.1 }\n",
        1,
    );
    let e = parse(&text).expect_err("symmetric mode");
    assert!(
        e.contains("modes[0].lateral.Cl_eta") && e.contains("declared symmetric"),
        "{e}"
    );
}

/// A six-DOF aircraft with one antisymmetric torsion mode whose only
/// coupling is the aileron's twisting of the wing (`CQ_delta`) and the
/// rolling moment of that twist (`Cl_eta`): its static-elastic aileron
/// effectiveness has a closed form, `Cl_delta,SEA = Cl_delta + Cl_eta qbar S
/// b CQ_delta / (M omega^2)`, zero at `qbar* = -Cl_delta M omega^2 /
/// (Cl_eta S b CQ_delta)`.
fn aileron_aircraft(cq_delta: f64, cl_eta: f64) -> String {
    format!(
        r#"name = "aileron reversal"
units = "us"
[reference]
area = 11.55
chord = 1.312
span = 10.0
[mass]
weight = 14.7
iyy = 0.3983
ixx = 1.9
izz = 2.0
[flight]
speed = 85.3
density = 0.0023081
[six_dof]
[lateral]
CY_beta = -0.2
Cl_beta = -0.01
Cl_p = -0.5
Cn_beta = 0.03
Cn_r = -0.01
[rigid]
CL_alpha = 4.59
CL_q = 4.13
CM_alpha = -0.16
CM_q = -1.85
[[controls]]
name = "delta_e"
CL = 0.5
CM = -0.2
[[controls]]
name = "delta_a"
symmetry = "antisymmetric"
CL = 0.0
CM = 0.0
lateral = {{ Cl = 0.15 }}
[[modes]]
name = "antisymmetric torsion"
symmetry = "antisymmetric"
frequency_hz = 12.0
damping = 0.02
generalized_mass = 0.08333333333333333
CL_eta = 0.0
CL_etadot = 0.0
CM_eta = 0.0
CM_etadot = 0.0
CQ_alpha = 0.0
CQ_q = 0.0
CQ_eta = [0.0]
CQ_etadot = [0.0]
CQ_delta = [0.0, {cq_delta}]
lateral = {{ Cl_eta = {cl_eta} }}
"#
    )
}

fn closed_form_reversal(v: &flexdyn::vehicle::Vehicle<f64>, cq_delta: f64, cl_eta: f64) -> f64 {
    let omega = 2.0 * std::f64::consts::PI * 12.0;
    let m = 1.0 / 12.0;
    let (s, b) = (v.reference.area, v.reference.span);
    let qbar = -0.15 * m * omega * omega / (cl_eta * s * b * cq_delta);
    (2.0 * qbar / v.density()).sqrt()
}

/// Roll power is `-Cl_delta / Cl_p` of the file in the rigid model and of
/// the closed-form adjusted `Cl_delta` in the elastic and SEA models
/// (1e-12 relative: the same arithmetic in another order).
#[test]
fn roll_power_is_the_adjusted_rolling_moment_over_roll_damping() {
    let (cq, cl) = (0.05, -0.5);
    let ac = flexdyn::Aircraft::parse("x.toml", &aileron_aircraft(cq, cl), Some(FileFormat::Toml))
        .expect("aircraft");
    let v = ac.vehicle();
    let qbar = 0.5 * v.density() * v.flight.speed * v.flight.speed;
    let omega = 2.0 * std::f64::consts::PI * 12.0;
    let adjusted =
        0.15 + cl * qbar * v.reference.area * v.reference.span * cq / (omega * omega / 12.0);
    for (model, cl_delta) in [("rigid", 0.15), ("elastic", adjusted), ("sea", adjusted)] {
        let out = ac
            .evaluate(&flexdyn::Query::new(["roll_power(delta_a)"]).model(model))
            .expect("evaluate");
        let got = out.values().expect("value")[0].value;
        let want = -cl_delta / -0.5;
        assert!(
            (got - want).abs() <= 1e-12 * want.abs(),
            "{model}: {got} vs {want}"
        );
    }
    // a longitudinal file has no roll power: a typed error
    let long = flexdyn::Aircraft::load(root("studies/maewing1.toml")).expect("maewing1");
    let e = long
        .evaluate(&flexdyn::Query::new(["roll_power(delta_1)"]))
        .expect("call")
        .value(0)
        .expect_err("no six-DOF");
    assert!(e.to_string().contains("[six_dof]"), "{e}");
}

/// Control reversal: found where the closed form puts it (1e-9 relative:
/// Newton converged to 1e-12), with an exact gradient (central differences
/// of the reversal speed, 1e-6 relative); when the twist helps the
/// aileron there is no reversal, and the error says so.
#[test]
fn reversal_speed_has_both_outcomes_and_an_exact_gradient() {
    let (cq, cl) = (0.05, -0.5);
    let ac = flexdyn::Aircraft::parse("x.toml", &aileron_aircraft(cq, cl), Some(FileFormat::Toml))
        .expect("aircraft");
    let want = closed_form_reversal(ac.vehicle(), cq, cl);
    assert!((50.0..300.0).contains(&want), "{want}");
    let wrt = [
        "modes[0].frequency_hz",
        "controls[1].lateral.Cl",
        "modes[0].lateral.Cl_eta",
    ];
    let q = flexdyn::Query::new(["reversal[delta_a].speed"])
        .wrt(wrt)
        .range("50fps..300fps")
        .step("1fps");
    let out = ac.evaluate(&q).expect("evaluate");
    let r = out.values().expect("reversal")[0].clone();
    assert!(
        (r.value - want).abs() <= 1e-9 * want,
        "{} vs {want}",
        r.value
    );
    for (k, p) in wrt.iter().enumerate() {
        let x0 = ac.vehicle().param(p).expect("parameter");
        let h = 1e-5 * x0.abs();
        let at = |x: f64| {
            let mut b = ac.clone();
            b.set(p, x).expect("set");
            b.evaluate(
                &flexdyn::Query::new(["reversal[delta_a].speed"])
                    .range("50fps..300fps")
                    .step("1fps"),
            )
            .expect("evaluate")
            .values()
            .expect("value")[0]
                .value
        };
        let fd = (at(x0 + h) - at(x0 - h)) / (2.0 * h);
        assert!(
            (r.gradient[k] - fd).abs() <= 1e-6 * fd.abs(),
            "d reversal / d {p}: exact {}, central difference {fd}",
            r.gradient[k]
        );
    }
    // the twist adds to the aileron's moment: no reversal at any speed
    let helps = flexdyn::Aircraft::parse(
        "x.toml",
        &aileron_aircraft(-0.05, cl),
        Some(FileFormat::Toml),
    )
    .expect("aircraft");
    let e = helps
        .evaluate(&flexdyn::Query::new(["reversal[delta_a].speed"]).range("50fps..300fps"))
        .expect("call")
        .value(0)
        .expect_err("no reversal");
    assert!(
        e.kind == "unavailable" && e.message.contains("no control reversal"),
        "{e}"
    );
}

/// Aeroelastic poles of a six-DOF model carry the symmetry of their mode:
/// Geri's whole-span FEM shapes give symmetric, antisymmetric and mixed
/// modes by the share of their antisymmetric part (2, 94, 17, 99, 54 and
/// 4 %, computed independently from the file's shapes); a declared
/// symmetry wins; a longitudinal model's poles have none.
#[test]
fn aeroelastic_poles_carry_their_mode_symmetry() {
    use flexdyn::analysis::modes::{label_symmetry, modes, Symmetry};
    let geri = flexdyn::load(root("studies/geri_6dof.toml")).expect("Geri");
    let m = assemble(&geri, ModelKind::Elastic).expect("model");
    let mut modal = modes(&m).expect("modes");
    label_symmetry(&mut modal.poles, &geri);
    let expected = [
        Symmetry::Symmetric,
        Symmetry::Antisymmetric,
        Symmetry::Mixed,
        Symmetry::Antisymmetric,
        Symmetry::Mixed,
        Symmetry::Symmetric,
    ];
    for (k, want) in expected.iter().enumerate() {
        let p = modal
            .pole(&format!("aeroelastic_{}", k + 1))
            .expect("an aeroelastic pole");
        assert_eq!(p.symmetry, Some(*want), "aeroelastic_{}", k + 1);
    }
    assert!(modal
        .pole("dutch_roll")
        .expect("dutch roll")
        .symmetry
        .is_none());
    // declared: the aileron aircraft's torsion mode (no shape)
    let v = parse(&aileron_aircraft(0.05, -0.5)).expect("aircraft");
    let m = assemble(&v, ModelKind::Elastic).expect("model");
    let mut modal = modes(&m).expect("modes");
    label_symmetry(&mut modal.poles, &v);
    assert_eq!(
        modal.pole("aeroelastic_1").expect("pole").symmetry,
        Some(Symmetry::Antisymmetric)
    );
    // longitudinal: none, so its JSON is unchanged
    let long = parse(&maewing1_text()).expect("maewing1");
    let m = assemble(&long, ModelKind::Elastic).expect("model");
    let mut modal = modes(&m).expect("modes");
    label_symmetry(&mut modal.poles, &long);
    assert!(modal.poles.iter().all(|p| p.symmetry.is_none()));
}

/// The centerbody roll rate `p_cb = p + sum roll_slope_i etadot_i`: its row
/// of C in Geri's elastic model, with the roll slopes read independently
/// here from the FEM data (`-rx` of the centerline node 3000: the FEM's x
/// axis points aft, the body's forward); exact. In the SEA model the
/// modal rates are residualized (`etadot = 0`) and `p_cb` is `p`.
#[test]
fn p_cb_adds_the_modes_roll_rotation_rates_at_the_centerline() {
    let v = flexdyn::load(root("studies/geri_6dof.toml")).expect("Geri six-DOF file");
    let fem: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root("studies/geri/geri_modes.json")).expect("FEM modes"),
    )
    .expect("JSON");
    let m = assemble(&v, ModelKind::Elastic).expect("model");
    let row = m.output_index("p_cb").expect("p_cb output");
    for (k, name) in m.states.iter().enumerate() {
        let want = match name.strip_prefix("etadot_") {
            _ if name == "p" => 1.0,
            Some(i) => {
                let i: usize = i.parse().expect("mode number");
                let rx = fem["modes"][(i + 6).to_string()]
                    .as_array()
                    .expect("mode")
                    .iter()
                    .find(|p| p["id"] == 3000)
                    .and_then(|p| p["rx"].as_f64())
                    .expect("node 3000");
                -rx
            }
            None => 0.0,
        };
        assert_eq!(m.c[(row, k)], want, "p_cb / {name}");
    }
    let sea = assemble(&v, ModelKind::Sea).expect("SEA model");
    let row = sea.output_index("p_cb").expect("p_cb output");
    let p = sea.state_index("p").expect("p state");
    for k in 0..sea.n_states() {
        assert!((sea.c[(row, k)] - if k == p { 1.0 } else { 0.0 }).abs() < 1e-12);
    }
}
