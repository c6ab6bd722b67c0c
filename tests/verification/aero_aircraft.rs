//! Real aircraft: Geri's geometry-derived derivatives against Schmidt's own
//! coefficient set (`studies/geri/geri.json`), coefficient by
//! coefficient, for both methods, and the modeling differences that
//! separate them (docs/aero-fidelity.md); Geri's geometry-derived
//! body-freedom flutter against Schmidt's tables; mAEWing2's planform
//! against the paper's Table B. The assertions pin the coefficients that
//! agree within stated bands and the direction of every named difference, so
//! a regression shows; the printed table is the docs'.

use flexdyn::aero::virtual_work::{generalized_force, Norm, ShapeAtStrips};
use flexdyn::aero::{apply, derivatives, derivatives_with, Modeling, Options};
use flexdyn::analysis::flutter::{flutter, Direction, PointKind, SweepOptions};
use flexdyn::model::ModelKind;
use flexdyn::vehicle::DerivativeSource;

const GERI: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/geri.toml");

/// The tip station of `studies/geri.toml` and the planar stand-in for its
/// winglets (0.1397 m above and below the tip, not modeled by the planar
/// lattice): the tip extended in the plane by half a winglet height along
/// the winglet's leading and trailing edges (Geri_Outline.m).
const TIP: &str = "  { y = 5.01148, x_le = 3.09383, chord = 0.725066 },";
const WINGLET: &str = "  { y = 5.240645, x_le = 3.28576, chord = 0.533137 },";

/// Geri with `method`, and with the winglet stand-in if `winglet`.
fn geri_with(method: &str, winglet: bool) -> flexdyn::Vehicle<f64> {
    let text = std::fs::read_to_string(GERI).unwrap();
    assert!(text.contains(TIP), "the tip station of studies/geri.toml");
    let mut text = text.replace("method = \"vlm\"", &format!("method = \"{method}\""));
    if winglet {
        text = text.replace(TIP, &format!("{TIP}\n{WINGLET}"));
    }
    flexdyn::parse(GERI, &text, None).unwrap()
}

fn geri(method: &str) -> flexdyn::Vehicle<f64> {
    geri_with(method, false)
}

fn schmidt() -> serde_json::Value {
    let p = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/geri/geri.json");
    let text = std::fs::read_to_string(p).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// `(name, derived, Schmidt)` for every coefficient both sets have. Schmidt's
/// C_Z are body-axis values at 2 deg: `CL = -CZ` (the axis rotation changes
/// them by 0.06 %, below the comparison's resolution).
fn comparison(method: &str) -> Vec<(String, f64, f64)> {
    comparison_of(&geri(method), Modeling::default())
}

fn comparison_of(v: &flexdyn::Vehicle<f64>, modeling: Modeling) -> Vec<(String, f64, f64)> {
    let d = derivatives_with(v, Options { lateral: true }, modeling).unwrap();
    let s = &schmidt()["coeffdata"];
    let x = |k: &str| s[k].as_f64().unwrap();
    let xi = |k: &str, i: usize| s[k][i].as_f64().unwrap();
    let xij = |k: &str, i: usize, j: usize| s[k][i][j].as_f64().unwrap();
    let mut out = vec![
        ("CL_alpha".to_string(), d.rigid.cl_alpha, -x("CZ_alpha")),
        ("CM_alpha".into(), d.rigid.cm_alpha, x("Cm_alpha")),
        ("CL_q".into(), d.rigid.cl_q, -x("CZ_q")),
        ("CM_q".into(), d.rigid.cm_q, x("Cm_q")),
        ("Cl_p".into(), d.rigid.roll_p.unwrap(), x("Cl_p")),
    ];
    for (j, c) in d.controls.iter().enumerate() {
        out.push((format!("CL_{}", c.name), c.cl, -xi("CZ_Li", j)));
        out.push((format!("CM_{}", c.name), c.cm, xi("Cm_Li", j)));
        out.push((
            format!("Cl_{} (antisym.)", c.name),
            c.roll_antisymmetric.unwrap(),
            xi("Cl_Li", j),
        ));
    }
    for (i, m) in d.modes.iter().enumerate() {
        let n = i + 1;
        out.push((format!("CL_eta_{n}"), m.cl_eta, -xi("CZ_eta_i", i)));
        out.push((format!("CM_eta_{n}"), m.cm_eta, xi("Cm_eta_i", i)));
        out.push((format!("CL_etadot_{n}"), m.cl_etadot, -xi("CZ_etadt_i", i)));
        out.push((format!("CM_etadot_{n}"), m.cm_etadot, xi("Cm_etadt_i", i)));
        out.push((format!("Cl_eta_{n}"), m.roll_eta, xi("Cl_eta_i", i)));
        out.push((format!("CQ_alpha_{n}"), m.cq_alpha, xi("CQ_alpha", i)));
        out.push((format!("CQ_q_{n}"), m.cq_q, xi("CQ_q", i)));
        out.push((format!("CQ_p_{n}"), m.cq_p.unwrap(), xi("CQ_p", i)));
        for j in 0..d.modes.len() {
            out.push((
                format!("CQ_{n},eta_{}", j + 1),
                m.cq_eta[j],
                xij("CQ_eta_i", i, j),
            ));
            out.push((
                format!("CQ_{n},etadot_{}", j + 1),
                m.cq_etadot[j],
                xij("CQ_etadot_i", i, j),
            ));
        }
        for (j, c) in d.controls.iter().enumerate() {
            out.push((
                format!("CQ_{n},{}", c.name),
                m.cq_delta[j],
                xij("CQ_Li_long", i, j),
            ));
        }
    }
    out
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b) / b.abs()
}

fn get(t: &[(String, f64, f64)], n: &str) -> (f64, f64) {
    t.iter()
        .find(|r| r.0 == n)
        .map(|r| (r.1, r.2))
        .unwrap_or_else(|| panic!("no coefficient {n}"))
}

/// Prints the coefficient-by-coefficient table (docs/aero-fidelity.md) and
/// checks the bands on the shipped model (planar lattice of Schmidt's
/// outline, twist rate included): the rigid lift, `CM_q` and the wing flaps
/// within 20 %, the first mode's lift, generalized forces of `alpha` and
/// `q` and its flap-3 force within 20 %; and both methods agree in sign on
/// every elastic derivative larger than 0.05 in both but the first mode's
/// `CL_etadot`, a near-cancellation of a plunge-rate and a twist-rate part
/// that each agree in sign between the methods (checked).
#[test]
fn geri_against_schmidts_coefficients() {
    let vlm = comparison("vlm");
    let strip = comparison("strip");
    println!("| coefficient | Schmidt | VLM | diff | strip | diff |\n|---|---|---|---|---|---|");
    for ((n, a, s), (_, b, _)) in vlm.iter().zip(&strip) {
        println!(
            "| {n} | {s:.4} | {a:.4} | {:+.0} % | {b:.4} | {:+.0} % |",
            100.0 * rel(*a, *s),
            100.0 * rel(*b, *s)
        );
    }
    for n in [
        "CL_alpha",
        "CM_q",
        "CL_delta_1",
        "CL_delta_2",
        "CL_delta_3",
        "CL_delta_4",
        "CM_delta_2",
        "CM_delta_3",
        "CM_delta_4",
    ] {
        let (a, s) = get(&vlm, n);
        assert!(rel(a, s).abs() < 0.2, "{n}: {a} vs Schmidt {s}");
    }
    for t in [&vlm, &strip] {
        for n in [
            "CL_eta_1",
            "CQ_alpha_1",
            "CQ_q_1",
            "CQ_1,delta_3",
            "CQ_2,eta_2",
        ] {
            let (a, s) = get(t, n);
            assert!(rel(a, s).abs() < 0.2, "{n}: {a} vs Schmidt {s}");
        }
    }
    // sign agreement of the two methods wherever both exceed 0.05
    let elastic = |n: &str| n.contains("eta") || n.starts_with("CQ");
    for ((n, a, _), (_, b, _)) in vlm.iter().zip(&strip) {
        if !elastic(n) || a.abs().min(b.abs()) <= 0.05 || n == "CL_etadot_1" {
            continue;
        }
        assert!(a * b > 0.0, "{n}: vlm {a} strip {b}");
    }
    // the exception: both parts agree in sign, their sum nearly cancels
    let n = "CL_etadot_1";
    let off = Modeling { twist_rate: false };
    let plunge: Vec<f64> = ["vlm", "strip"]
        .iter()
        .map(|m| get(&comparison_of(&geri(m), off), n).0)
        .collect();
    let total = [get(&vlm, n).0, get(&strip, n).0];
    let twist: Vec<f64> = total.iter().zip(&plunge).map(|(t, p)| t - p).collect();
    println!("{n}: plunge-rate part {plunge:?}, twist-rate part {twist:?}, sum {total:?}");
    assert!(plunge.iter().all(|&p| p < 0.0) && twist.iter().all(|&t| t > 0.0));
    for (t, p) in total.iter().zip(&plunge) {
        assert!(
            t.abs() < 0.4 * p.abs(),
            "{n}: {t} against its plunge part {p}"
        );
    }
}

/// The generalized force of `alpha` with the strip lift at the section
/// quarter chord (the aerodynamic centre of strip theory) instead of the
/// lattice's section centre of pressure.
fn cq_alpha_quarter_chord(v: &flexdyn::Vehicle<f64>, mode: usize) -> (f64, f64) {
    let d = derivatives(v, Options::default()).unwrap();
    let alpha = &d.loadings.iter().find(|(n, _)| n == "alpha").unwrap().1;
    let lat = &d.lattice;
    let mut qc = alpha.clone();
    for k in 0..lat.ns {
        let x = lat.strip_xle[k] + 0.25 * lat.strip_chord[k];
        qc.moment_r[k] = qc.lift_r[k] * x;
        qc.moment_l[k] = qc.lift_l[k] * x;
    }
    let g = v.geometry.as_ref().unwrap();
    let norm = Norm {
        area: v.reference.area,
        chord: v.reference.chord,
        span: v.reference.span,
        x_ref: g.x_ref,
    };
    let shape = v.modes[mode].shape.as_ref().unwrap();
    let at = ShapeAtStrips::new(shape, &lat.strip_y);
    (
        generalized_force(alpha, &at, &norm),
        generalized_force(&qc, &at, &norm),
    )
}

/// The named modeling differences between the shipped model and Schmidt's,
/// each switched and shown to move the derivatives it explains toward
/// Schmidt's values (docs/aero-fidelity.md):
/// - winglets (Schmidt's lattice has them; the planar lattice stands them
///   in by the tip extended by half a winglet height): the rigid
///   `CL_alpha`, `CM_alpha`, `CL_q`, `CM_q`, the first mode's `CQ_alpha`,
///   `CQ_q`, `CQ_1,eta_1`, `CM_eta_1`, `CQ_1,delta_4` and the third mode's
///   `CL_eta_3`, `CM_eta_3`;
/// - the twist-rate term (Schmidt's rate incidence is the axis plunge
///   velocity alone): `CL_etadot_1`, `CM_etadot_1`, `CQ_1,etadot_1` (with
///   the winglets), `CM_etadot_3`, `CQ_3,etadot_3`, `CQ_2,etadot_2`;
/// - strip theory (Schmidt's) against the lattice: `CM_eta_1`,
///   `CQ_1,eta_2`, `CQ_1,eta_3`, `CL_eta_2`, `CM_eta_2`, `CL_eta_3`,
///   `CM_eta_3`, `CQ_3,eta_3`;
/// - lift at the quarter chord against the lattice's centre of pressure:
///   `CQ_alpha_2`, `CQ_alpha_3`.
///
/// All switched together (strip, winglets, no twist rate), every
/// derivative of the first mode but the body and outboard flaps'
/// generalized forces and every displacement derivative of modes 2 and 3
/// with `|Schmidt| > 0.1` is within 20 % of Schmidt's.
#[test]
fn geri_modeling_differences_move_toward_schmidt() {
    let on = Modeling::default();
    let off = Modeling { twist_rate: false };
    let closer = |a: &[(String, f64, f64)], b: &[(String, f64, f64)], names: &[&str], why: &str| {
        for n in names {
            let ((x, s), (y, _)) = (get(a, n), get(b, n));
            println!("{why}: {n}: {x:.4} -> {y:.4} (Schmidt {s:.4})");
            assert!(
                (y - s).abs() < (x - s).abs(),
                "{why}: {n}: {x} -> {y}, Schmidt {s}"
            );
        }
    };
    let vlm = comparison_of(&geri("vlm"), on);
    let vlm_w = comparison_of(&geri_with("vlm", true), on);
    closer(
        &vlm,
        &vlm_w,
        &[
            "CL_alpha",
            "CM_alpha",
            "CL_q",
            "CM_q",
            "CQ_alpha_1",
            "CQ_q_1",
            "CQ_1,eta_1",
            "CM_eta_1",
            "CQ_1,delta_4",
            "CL_eta_3",
            "CM_eta_3",
        ],
        "winglets",
    );
    let strip_w = comparison_of(&geri_with("strip", true), on);
    let strip_w0 = comparison_of(&geri_with("strip", true), off);
    closer(
        &strip_w,
        &strip_w0,
        &[
            "CL_etadot_1",
            "CM_etadot_1",
            "CQ_1,etadot_1",
            "CM_etadot_3",
            "CQ_3,etadot_3",
            "CQ_2,etadot_2",
        ],
        "no twist rate",
    );
    let vlm_w0 = comparison_of(&geri_with("vlm", true), off);
    closer(
        &vlm_w0,
        &strip_w0,
        &[
            "CM_eta_1",
            "CQ_1,eta_2",
            "CQ_1,eta_3",
            "CL_eta_2",
            "CM_eta_2",
            "CL_eta_3",
            "CM_eta_3",
            "CQ_3,eta_3",
        ],
        "strip theory",
    );
    let v = geri_with("strip", true);
    let sch = schmidt();
    for mode in [1, 2] {
        let s = sch["coeffdata"]["CQ_alpha"][mode].as_f64().unwrap();
        let (cp, qc) = cq_alpha_quarter_chord(&v, mode);
        println!(
            "quarter chord: CQ_alpha_{}: {cp:.4} -> {qc:.4} (Schmidt {s:.4})",
            mode + 1
        );
        assert!((qc - s).abs() < (cp - s).abs(), "CQ_alpha_{}", mode + 1);
    }
    // all switched together
    let mut checked = 0;
    for (n, a, s) in &strip_w0 {
        let first = n.ends_with("_1") || n.starts_with("CQ_1,");
        let displacement = ["CL_eta_", "CM_eta_", "CQ_2,eta_", "CQ_3,eta_"]
            .iter()
            .any(|p| n.starts_with(p));
        let flap = n == "CQ_1,delta_1" || n == "CQ_1,delta_4";
        let lateral = n.starts_with("Cl_") || n.starts_with("CQ_p");
        let modes_1_3 = !["_4", "_5", "_6"].iter().any(|x| n.contains(x));
        if (first || displacement) && !flap && !lateral && modes_1_3 && s.abs() > 0.1 {
            assert!(
                rel(*a, *s).abs() < 0.2,
                "all switched: {n}: {a} vs Schmidt {s}"
            );
            checked += 1;
        }
    }
    assert!(checked >= 15, "{checked} coefficients checked");
}

/// Body-freedom flutter of Geri from its geometry (the shipped model) and
/// from Schmidt's tables in the same model (`studies/geri_schmidt.toml`:
/// 60.27 kt, 5.29 Hz): the geometry's speed within 5 %; its frequency is
/// higher (6.17 Hz), and replacing the first mode's rate terms by the model
/// with Schmidt's rate incidence, strip theory and the winglets (the
/// differences of the table) brings both within 5 % in speed and 10 % in
/// frequency.
#[test]
fn geri_geometry_body_freedom_flutter() {
    let bff = |v: &flexdyn::Vehicle<f64>| -> (f64, f64) {
        let kt = v.units.speed_per_kt();
        let mut o = SweepOptions::new(30.0 * kt, 160.0 * kt, 0.5 * kt);
        o.tol = 1e-7 * kt;
        let s = flutter(v, ModelKind::Elastic, &o, &mut |_, _| {}).expect("sweep");
        let p = s
            .points
            .iter()
            .find(|p| {
                p.branch == "aeroelastic_1"
                    && p.kind == PointKind::Flutter
                    && p.direction == Direction::Destabilizing
            })
            .expect("body-freedom flutter");
        (p.speed / kt, p.frequency_hz)
    };
    let tables = flexdyn::load(GERI.replace("geri.toml", "geri_schmidt.toml")).unwrap();
    let (vs, fs) = bff(&tables);
    assert!(
        (vs - 60.27).abs() < 0.05 && (fs - 5.29).abs() < 0.01,
        "{vs} {fs}"
    );
    let (vg, fg) = bff(&geri("vlm"));
    println!("BFF: geometry {vg:.2} kt {fg:.3} Hz, Schmidt's tables {vs:.2} kt {fs:.3} Hz");
    assert!(rel(vg, vs).abs() < 0.05, "speed {vg} vs {vs}");
    assert!(
        rel(fg, fs) > 0.1 && rel(fg, fs) < 0.25,
        "frequency {fg} vs {fs}"
    );
    // the model of the table's differences, as tables
    let v = geri_with("strip", true);
    let d = derivatives_with(&v, Options::default(), Modeling { twist_rate: false }).unwrap();
    let mut t = apply(&v, &d);
    if let Some(g) = t.geometry.as_mut() {
        g.derivatives = DerivativeSource::Tables;
    }
    let (vt, ft) = bff(&t);
    println!("BFF: strip, winglets, no twist rate {vt:.2} kt {ft:.3} Hz");
    assert!(
        rel(vt, vs).abs() < 0.05 && rel(ft, fs).abs() < 0.1,
        "{vt} kt {ft} Hz"
    );
}

/// mAEWing2's planform (docs/CONVENTIONS.md chords, the paper's 22 deg
/// leading-edge sweep, a straight leading edge assumed) against the paper's
/// Table B `CL_alpha = 4.61` (Tornado VLM): within 2 % (measured -0.3 %).
/// The flaps (docs/CONVENTIONS.md spans; chords not published: 25 % assumed)
/// against Table B's `CL_delta` 0.64, 0.48, 0.41, 0.37, 0.29: the
/// outboard decrease of TE2-TE5 is reproduced, each within 30 % (the
/// assumed chord fraction sets the level).
#[test]
fn maewing2_planform_lift_slope() {
    let stations = [
        (0.0, 45.27),
        (5.0, 35.20),
        (9.5, 26.14),
        (11.66, 24.17),
        (23.569, 13.31),
        (25.0, 12.0),
        (84.0, 12.0),
    ];
    let t = 22f64.to_radians().tan();
    let secs: Vec<String> = stations
        .iter()
        .map(|(y, c)| {
            format!(
                "{{ y = {:?}, x_le = {:?}, chord = {:?} }}",
                y / 12.0,
                y * t / 12.0,
                c / 12.0
            )
        })
        .collect();
    let full = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/maewing2.toml"
    ))
    .unwrap();
    // the rigid aircraft (its modes have no shapes)
    let mut text = full[..full.find("[[modes]]").unwrap()].to_string();
    text.push_str(&format!(
        "\n[geometry]\nderivatives = \"tables\"\nx_ref = 1.5\nsections = [{}]\npanels = {{ spanwise = 40, chordwise = 8 }}\n",
        secs.join(", ")
    ));
    let spans = [
        (11.66, 23.569),
        (26.268, 40.24),
        (40.34, 54.32),
        (54.42, 68.399),
        (68.499, 82.478),
    ];
    for (k, (a, b)) in spans.iter().enumerate() {
        text.push_str(&format!(
            "[[geometry.flaps]]\ncontrol = \"delta_{}\"\ny_in = {:?}\ny_out = {:?}\nchord_fraction = 0.25\n",
            k + 1,
            a / 12.0,
            b / 12.0
        ));
    }
    let v = flexdyn::parse("maewing2+planform", &text, None).unwrap();
    let d = derivatives(&v, Options::default()).unwrap();
    println!("mAEWing2 CL_alpha {} (Table B 4.61)", d.rigid.cl_alpha);
    for c in &d.controls {
        println!("{} CL {}", c.name, c.cl);
    }
    assert!(
        rel(d.rigid.cl_alpha, 4.61).abs() < 0.02,
        "{}",
        d.rigid.cl_alpha
    );
    let table_b = [0.64, 0.48, 0.41, 0.37, 0.29];
    for (c, t) in d.controls.iter().zip(table_b).skip(1) {
        assert!(
            rel(c.cl, t).abs() < 0.3,
            "{}: {} vs Table B {t}",
            c.name,
            c.cl
        );
    }
    for w in d.controls[1..].windows(2) {
        assert!(w[1].cl < w[0].cl, "TE2-TE5 lift decreases outboard");
    }
}

/// The lateral rows of Geri's six-DOF geometry file (the lattice's
/// antisymmetric half, `studies/geri_6dof_geometry.toml`) beside Schmidt's
/// set, in the six-DOF file's conventions (moments by `qbar S b`, rates
/// per `p b / 2V`; the modes' `CQ_p` per `p / V` by `qbar S b`). Schmidt's
/// positive antisymmetric deflection rolls right wing down (`Cl_Li > 0`),
/// the lattice's (right trailing edge down) left: his `Cl_Li`, `Cn_Li`
/// are compared with their negatives. Bands pinned on the measured table
/// (docs/six-dof.md): roll damping within 15 %, the wing pairs' rolling
/// moments within 15 %, the antisymmetric wing-bending mode's (FEM mode 8)
/// `Cl_eta` and `CQ_p` within 30 %; the yawing moments are small numbers of
/// either sign in his set (proverse aileron yaw), the lattice's are the
/// induced-drag ones (adverse), and `Cl_r` is 4x his: printed, not pinned.
#[test]
fn geri_lateral_rows_from_the_geometry_against_schmidt() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/geri_6dof_geometry.toml"
    );
    let v = flexdyn::load(path).unwrap();
    let sd = v.six_dof.as_ref().unwrap();
    let s = &schmidt()["coeffdata"];
    let x = |k: &str| s[k].as_f64().unwrap();
    let xi = |k: &str, i: usize| s[k][i].as_f64().unwrap();
    let mut rows = vec![
        ("Cl_p".to_string(), sd.lateral.croll_p, x("Cl_p")),
        ("Cl_r".into(), sd.lateral.croll_r, x("Cl_r")),
        ("Cn_p".into(), sd.lateral.cn_p, x("Cn_p")),
    ];
    for k in 0..4 {
        let c = &v.controls[v.control_index(&format!("delta_a{}", k + 1)).unwrap()];
        let l = c.lateral.as_ref().unwrap();
        rows.push((format!("Cl_{}", c.name), l.croll, -xi("Cl_Li", k)));
        rows.push((format!("Cn_{}", c.name), l.cn, -xi("Cn_Li", k)));
    }
    for (i, m) in v.modes.iter().enumerate() {
        let l = m.lateral.as_ref().unwrap();
        rows.push((format!("Cl_eta_{}", i + 1), l.croll_eta, xi("Cl_eta_i", i)));
        rows.push((
            format!("Cl_etadot_{}", i + 1),
            l.croll_etadot,
            xi("Cl_etadt_i", i),
        ));
        rows.push((format!("CQ_p_{}", i + 1), l.cq_p, xi("CQ_p", i)));
    }
    println!("| coefficient | Schmidt | geometry | diff |\n|---|---|---|---|");
    for (n, a, s) in &rows {
        println!("| {n} | {s:.4} | {a:.4} | {:+.0} % |", 100.0 * rel(*a, *s));
    }
    let band = |n: &str, b: f64| {
        let (a, s) = get(&rows, n);
        assert!(rel(a, s).abs() < b, "{n}: {a} vs Schmidt {s}");
    };
    band("Cl_p", 0.15);
    for n in ["Cl_delta_a2", "Cl_delta_a3", "Cl_delta_a4"] {
        band(n, 0.15);
    }
    band("Cl_eta_2", 0.3);
    band("CQ_p_2", 0.3);
}
