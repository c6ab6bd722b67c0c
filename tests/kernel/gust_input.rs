//! The vertical gust input `w_gust` (src/model/gust.rs): its default column
//! is the aerodynamic part of the angle-of-attack column over `V`, a file's
//! `[gust]` table replaces it (Schmidt's Geri set gives the same column
//! both ways), its gradients are exact, and bad `[gust]` input names the
//! field.

use flexdyn::evaluate::{Design, Output, Request};
use flexdyn::model::{assemble, ModelKind};
use flexdyn::vehicle::FileFormat;
use flexdyn::Vehicle;
use nalgebra::DMatrix;

fn root(p: &str) -> String {
    format!("{}/{p}", env!("CARGO_MANIFEST_DIR"))
}

fn load(p: &str) -> Vehicle<f64> {
    flexdyn::load(root(p)).expect("shipped file loads")
}

fn parse(text: &str) -> Result<Vehicle<f64>, String> {
    flexdyn::parse("x.toml", text, Some(FileFormat::Toml)).map_err(|e| e.to_string())
}

fn gust_column(m: &flexdyn::model::StateSpace<f64>) -> Vec<f64> {
    let j = m
        .input_index("w_gust")
        .expect("every model has the gust input");
    assert_eq!(j + 1, m.inputs.len(), "the gust input is last");
    m.b.column(j).iter().copied().collect()
}

fn amax(x: &[f64]) -> f64 {
    x.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

/// By default the gust column of the rigid, elastic and SEA models of the
/// longitudinal aircraft is the `alpha` column of `A` over `V`, with the
/// kinematic rows (`theta`, `eta_i`) zero. Rigid and elastic: the same
/// floating-point operations, so equal to 1e-15 of the column; SEA: the
/// residualization of both is the same linear map (paper Eqs. 35-36), equal
/// to 1e-12 of the column (the LU solve's rounding).
#[test]
fn default_gust_column_is_the_aerodynamic_alpha_column_over_v() {
    for file in [
        "studies/maewing1.toml",
        "studies/maewing2.toml",
        "studies/geri.toml",
    ] {
        let v = load(file);
        assert!(v.gust.is_none());
        for kind in ModelKind::ALL {
            let m = assemble(&v, kind).expect("model builds");
            let g = gust_column(&m);
            let a = m.state_index("alpha").expect("alpha state");
            let th = m.state_index("theta").expect("theta state");
            let tol = if kind == ModelKind::Sea { 1e-12 } else { 1e-15 } * amax(&g);
            assert!(amax(&g) > 0.0);
            for (r, name) in m.states.iter().enumerate() {
                let want = if r == th || name.starts_with("eta_") {
                    0.0
                } else {
                    m.a[(r, a)] / m.speed
                };
                assert!(
                    (g[r] - want).abs() <= tol,
                    "{file} {kind} row {name}: {} vs {want}",
                    g[r]
                );
            }
            // no gust feedthrough but in the SEA model, where the gust's
            // static deflection eta0 = -A_eta^-1 B_E reaches the eta and
            // theta_cb outputs at once (Eq. 41)
            if kind != ModelKind::Sea {
                assert!(m.d.column(m.inputs.len() - 1).iter().all(|x| *x == 0.0));
            }
        }
    }
}

/// Geri's six-DOF file gives Schmidt's gust coefficients (`[gust]`, the
/// modes' `CQ_gust`: his `CZ_gust`, `CX_gust`, `Cm_gust`, `CQ_Li_gust` per
/// ft/s, times V). They must give the default column of the same model:
/// the `w` column of the body-axis `A`, zero in the kinematic `h` row,
/// which is also how his model code builds it. Agreement to 1e-13 of the
/// column: the two routes are different sums of the same products (his
/// `C_Ltrim` equals `W / (qbar S)` with g = 32.17 to 1e-16).
#[test]
fn geri_gust_coefficients_give_the_default_gust_column() {
    let v = load("studies/geri_6dof.toml");
    let g = v.gust.as_ref().expect("Geri's file has a [gust] table");
    assert!(g.cl > 4.0 && g.cd < 0.0, "Schmidt's values: {g:?}");
    let mut w = v.clone();
    w.gust = None;
    for kind in ModelKind::ALL {
        let from_file = gust_column(&assemble(&v, kind).expect("model builds"));
        let default = gust_column(&assemble(&w, kind).expect("model builds"));
        let scale = amax(&default);
        let m = assemble(&w, kind).expect("model builds");
        let (wi, h) = (
            m.state_index("w").expect("body axes"),
            m.state_index("h").expect("altitude state"),
        );
        assert_eq!(default[h], 0.0);
        assert!(m.a[(h, wi)] != 0.0, "hdot sees w, not the gust");
        for (r, name) in m.states.iter().enumerate() {
            assert!(
                (from_file[r] - default[r]).abs() <= 1e-13 * scale,
                "{kind} row {name}: file {} vs default {}",
                from_file[r],
                default[r]
            );
            if r != h && !name.starts_with("eta_") && name != "theta" {
                assert!((default[r] - m.a[(r, wi)]).abs() <= 1e-15 * scale);
            }
        }
    }
}

fn maewing1_with(tail: &str, mode_line: &str) -> String {
    let text = std::fs::read_to_string(root("studies/maewing1.toml")).expect("maewing1.toml");
    let text = text.replace("[[modes]]\n", &format!("[[modes]]\n{mode_line}"));
    format!("{text}\n{tail}")
}

/// A `[gust]` table replaces the default column, it does not add to it:
/// with `CL = 1` and everything else 0 the column is the alpha-row entry
/// of a unit lift per rad of gust angle, `-qbar S / (m V^2)`, and zero
/// elsewhere (an independent formula from the file's values).
#[test]
fn a_gust_table_replaces_the_default_column() {
    let v = parse(&maewing1_with(
        "[gust]\nCL = 1.0\nCM = 0.0\n",
        "CQ_gust = 0.0\n",
    ))
    .expect("valid file");
    let speed = v.flight.speed;
    let qs = 0.5 * v.density() * speed * speed * v.reference.area;
    let want = -qs / (v.mass() * speed * speed);
    for kind in ModelKind::ALL {
        let m = assemble(&v, kind).expect("model builds");
        let g = gust_column(&m);
        for (r, x) in g.iter().enumerate() {
            let w = if r == 1 { want } else { 0.0 };
            let tol = if kind == ModelKind::Sea { 1e-12 } else { 1e-15 } * want.abs();
            assert!(
                (x - w).abs() <= tol,
                "{kind} row {}: {x} vs {w}",
                m.states[r]
            );
        }
    }
    // the gust coefficients are registry parameters
    let names: Vec<String> = v.params().into_iter().map(|p| p.name).collect();
    for n in ["gust.CL", "gust.CD", "gust.CM", "modes[0].CQ_gust"] {
        assert!(names.iter().any(|x| x == n), "{n} in {names:?}");
    }
}

/// Bad `[gust]` input is an error naming the field.
#[test]
fn bad_gust_input_names_the_field() {
    let cases = [
        // [gust] needs CQ_gust on every mode
        (
            maewing1_with("[gust]\nCL = 1.0\nCM = 0.0\n", ""),
            "modes[0].CQ_gust",
        ),
        // CQ_gust without [gust]
        (maewing1_with("", "CQ_gust = 0.3\n"), "modes[0].CQ_gust"),
        // CL, CM required
        (
            maewing1_with("[gust]\nCM = 0.0\n", "CQ_gust = 0.0\n"),
            "gust.CL",
        ),
        // a lateral table needs [six_dof]
        (
            maewing1_with(
                "[gust]\nCL = 1.0\nCM = 0.0\nlateral = { Cl = 0.1 }\n",
                "CQ_gust = 0.0\n",
            ),
            "gust.lateral",
        ),
        // unknown key
        (
            maewing1_with("[gust]\nCL = 1.0\nCM = 0.0\nCZ = 1\n", "CQ_gust = 0.0\n"),
            "CZ",
        ),
    ];
    for (text, field) in cases {
        let e = parse(&text).expect_err("invalid file");
        assert!(e.contains(field), "{field}: {e}");
    }
    // a control may not take the gust input's name
    let text = std::fs::read_to_string(root("studies/maewing1.toml")).expect("maewing1.toml");
    let text = text.replacen("name = \"delta_1\"", "name = \"w_gust\"", 1);
    let e = parse(&text).expect_err("reserved name");
    assert!(e.contains("controls[0].name") && e.contains("gust"), "{e}");
}

/// Exact gradients of gust outputs (`B[q,w_gust]`, a residue from the gust
/// input) with respect to rigid, modal and gust coefficients, by the dual
/// path, against central differences (relative step 1e-6: truncation
/// 1e-12 relative, rounding 1e-10; bound 1e-6 of the gradient's scale).
#[test]
fn gust_gradients_match_finite_differences() {
    let cases: [(Vehicle<f64>, &[&str]); 2] = [
        (
            load("studies/maewing2.toml"),
            &[
                "rigid.CL_alpha",
                "rigid.CM_alpha",
                "modes[0].CQ_alpha",
                "flight.speed",
            ],
        ),
        (
            load("studies/geri_6dof.toml"),
            &[
                "gust.CL",
                "gust.CM",
                "modes[0].CQ_gust",
                "modes[0].generalized_mass",
            ],
        ),
    ];
    for (v, vars) in cases {
        let outs = Output::parse_list("B[q,w_gust],residue(q,w_gust,short_period)")
            .expect("outputs parse");
        let design = Design::with_variables(v, vars).expect("variables exist");
        let req = Request::new(ModelKind::Elastic, outs).jacobian();
        crate::common::assert_gradients_match_central_differences(&design, &req, 1e-6, 1e-6);
    }
}

/// The gust input reaches responses. Since the default gust column is
/// `A e_alpha / V` (the rows it zeroes are zero in that column), a steady
/// upward gust `w_g` settles at `alpha = -w_g / V` with every other state
/// back at trim (the aircraft rises with the air, and the relative wind is
/// restored): the DC gain `-A^-1 B` of the gust column is `-e_alpha / V`,
/// to 1e-10 (the LU solve of the 4- to 16-state `A`), for the three
/// models. And the step response's slope at `t = 0` is the column itself
/// (exact ZOH over 1e-4 s: within 1e-3 of `B[alpha]`).
#[test]
fn a_steady_gust_settles_at_minus_w_over_v() {
    for file in ["studies/maewing1.toml", "studies/maewing2.toml"] {
        let v = load(file);
        for kind in ModelKind::ALL {
            let m = assemble(&v, kind).expect("model builds");
            let j = m.input_index("w_gust").expect("gust input");
            let a = m.state_index("alpha").expect("alpha state");
            let x: DMatrix<f64> =
                -m.a.clone()
                    .lu()
                    .solve(&m.b.columns(j, 1).into_owned())
                    .expect("A nonsingular");
            for (r, name) in m.states.iter().enumerate() {
                let want = if r == a { -1.0 / m.speed } else { 0.0 };
                assert!(
                    (x[(r, 0)] - want).abs() <= 1e-10 / m.speed,
                    "{file} {kind} {name}: {} vs {want}",
                    x[(r, 0)]
                );
            }
            let dt = 1e-4;
            let mut row = vec![0.0; m.inputs.len()];
            row[j] = 1.0;
            let r = flexdyn::analysis::response::simulate(&m, &[row.clone(), row], dt)
                .expect("simulates");
            let ai = m.output_index("alpha").expect("alpha output");
            let slope = r.y[ai][1] / dt;
            assert!(
                (slope - m.b[(a, j)]).abs() <= 1e-3 * m.b[(a, j)].abs(),
                "{file} {kind}: {slope} vs {}",
                m.b[(a, j)]
            );
        }
    }
}
