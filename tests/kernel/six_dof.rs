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
