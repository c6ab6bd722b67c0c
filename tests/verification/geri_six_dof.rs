//! Geri's six-DOF model (`studies/geri_6dof.toml`, Schmidt's complete
//! coefficient set) against Schmidt's own poles, and against an independent
//! construction of the documented equations (docs/six-dof.md) written here
//! from `studies/geri/geri.json` directly.

use flexdyn::analysis::modes::modes;
use flexdyn::model::{assemble, ModelKind};
use flexdyn::{Aircraft, Query};
use nalgebra::{Complex, DMatrix};
use serde_json::Value;

fn root(p: &str) -> String {
    format!("{}/{p}", env!("CARGO_MANIFEST_DIR"))
}

fn geri6() -> Aircraft {
    Aircraft::load(root("studies/geri_6dof.toml")).expect("studies/geri_6dof.toml loads")
}

fn schmidt_json() -> Value {
    let text = std::fs::read_to_string(root("studies/geri/geri.json")).expect("geri.json");
    serde_json::from_str(&text).expect("geri.json parses")
}

/// Schmidt's poles at 23 m/s (his code, 6 decimals): `../shared/data/geri/`
/// when the shared data are beside the repository, else the copy in the
/// studies folder.
fn schmidt_poles() -> Vec<(f64, f64, String)> {
    let shared = root("../shared/data/geri/schmidt_poles_23mps.json");
    let local = root("studies/geri/schmidt_poles_23mps.json");
    let text = std::fs::read_to_string(&shared)
        .or_else(|_| std::fs::read_to_string(&local))
        .expect("schmidt_poles_23mps.json");
    let v: Value = serde_json::from_str(&text).expect("poles parse");
    v["poles"]
        .as_array()
        .expect("poles")
        .iter()
        .map(|p| {
            (
                p["re"].as_f64().expect("re"),
                p["im"].as_f64().expect("im"),
                p["mode"].as_str().expect("mode").to_string(),
            )
        })
        .collect()
}

/// Every pole of Schmidt's model is a pole of ours to the printed precision
/// (each part within half a unit of the sixth decimal, 5e-7, plus 1e-9 for
/// our own round-off), with the same mode name (his `flex` are our
/// `aeroelastic_k`), and there are no other poles.
#[test]
fn geri_six_dof_poles_match_schmidts() {
    let ac = geri6();
    let m = assemble(ac.vehicle(), ModelKind::Elastic).expect("elastic model");
    assert_eq!(m.a.nrows(), 21, "21 states: {:?}", m.states);
    let modal = modes(&m).expect("eigen");
    let reference = schmidt_poles();
    assert_eq!(modal.poles.len(), reference.len(), "{:?}", modal.poles);
    for (re, im, name) in &reference {
        let z = Complex::new(*re, *im);
        let p = modal
            .poles
            .iter()
            .min_by(|a, b| (a.lambda() - z).norm().total_cmp(&(b.lambda() - z).norm()))
            .expect("a pole");
        assert!(
            (p.re - re).abs() <= 5e-7 + 1e-9 && (p.im - im).abs() <= 5e-7 + 1e-9,
            "{name}: Schmidt {re} {im}, ours {} {}",
            p.re,
            p.im
        );
        if name == "flex" {
            assert!(p.mode.starts_with("aeroelastic_"), "{name}: {}", p.mode);
        } else {
            assert_eq!(&p.mode, name, "pole {re} {im}");
        }
    }
}

/// The documented equations, written out here independently of the crate
/// (REFERENCE-DATA's six-DOF conventions of the Geri set, in the numbering
/// of docs/six-dof.md), at speed `v` (ft/s).
fn documented_a(v: f64) -> DMatrix<f64> {
    let d = schmidt_json();
    let (m, a, c) = (&d["massProp"], &d["aeroProp"], &d["coeffdata"]);
    let f = |x: &Value| x.as_f64().expect("number");
    let arr = |x: &Value| -> Vec<f64> { x.as_array().expect("array").iter().map(f).collect() };
    let g = 32.17;
    let (rho, s, b, cb, al) = (
        f(&a["rho"]),
        f(&a["S"]),
        f(&a["b"]),
        f(&a["cbar"]),
        f(&a["alpha"]),
    );
    let (mass, iyy, ixx, izz) = (f(&m["m"]), f(&m["Iyy"]), f(&m["Ixx"]), f(&m["Izz"]));
    let qb = 0.5 * rho * v * v;
    let (u0, w0) = (v * al.cos(), v * al.sin());
    let clt = mass * g / (qb * s);
    let om = arr(&m["omega"]);
    let ze = arr(&m["zeta"]);
    let n = 6;
    let mi = 1.0 / 12.0;
    let mut am = DMatrix::<f64>::zeros(9 + 2 * n, 9 + 2 * n);
    let (u, w, th, q, h, be, ph, p, r) = (0, 1, 2, 3, 4, 5, 6, 7, 8);
    let e = |i: usize| 9 + i;
    let ed = |i: usize| 15 + i;
    let k = |name: &str| f(&c[name]);
    am[(u, w)] = (k("CX_alpha") + clt) * qb * s / (mass * v);
    am[(u, th)] = -g;
    am[(u, q)] = k("CX_q") * (cb / (2.0 * v)) * qb * s / mass - w0;
    am[(w, u)] = -2.0 * clt * qb * s / (mass * v);
    am[(w, w)] = k("CZ_alpha") * qb * s / (mass * v);
    am[(w, q)] = u0 + k("CZ_q") * (cb / (2.0 * v)) * qb * s / mass;
    am[(th, q)] = 1.0;
    am[(q, w)] = k("Cm_alpha") * qb * s * cb / (iyy * v);
    am[(q, q)] = k("Cm_q") * (cb / (2.0 * v)) * qb * s * cb / iyy;
    am[(h, w)] = -1.0;
    am[(h, th)] = u0;
    let b2v = b / (2.0 * v);
    am[(be, be)] = k("CY_beta") * qb * s / mass / v;
    am[(be, ph)] = g / v;
    am[(be, p)] = (k("CY_p") * b2v * qb * s / mass + w0) / v;
    am[(be, r)] = (k("CY_r") * b2v * qb * s / mass - u0) / v;
    am[(ph, p)] = 1.0;
    let lm = |x: f64| x * qb * s * b / ixx;
    let nm = |x: f64| x * qb * s * b / izz;
    am[(p, be)] = lm(k("Cl_beta"));
    am[(p, p)] = lm(k("Cl_p") * b2v);
    am[(p, r)] = lm(k("Cl_r") * b2v);
    am[(r, be)] = nm(k("Cn_beta"));
    am[(r, p)] = nm(k("Cn_p") * b2v);
    am[(r, r)] = nm(k("Cn_r") * b2v);
    let cq_eta = c["CQ_eta_i"].as_array().expect("CQ_eta_i");
    let cq_etadot = c["CQ_etadot_i"].as_array().expect("CQ_etadot_i");
    for i in 0..n {
        let ki = |name: &str| arr(&c[name])[i];
        am[(w, e(i))] = ki("CZ_eta_i") * qb * s / mass;
        am[(w, ed(i))] = ki("CZ_etadt_i") * qb * s / (mass * v);
        am[(q, e(i))] = ki("Cm_eta_i") * qb * s * cb / iyy;
        am[(q, ed(i))] = ki("Cm_etadt_i") * qb * s * cb / (iyy * v);
        am[(be, e(i))] = ki("CY_eta_i") * qb * s / mass / v;
        am[(be, ed(i))] = ki("CY_etadt_i") * qb * s / (mass * v) / v;
        am[(p, e(i))] = lm(ki("Cl_eta_i"));
        am[(p, ed(i))] = lm(ki("Cl_etadt_i") / v);
        am[(r, e(i))] = nm(ki("Cn_eta_i"));
        am[(r, ed(i))] = nm(ki("Cn_etadt_i") / v);
        am[(e(i), ed(i))] = 1.0;
        am[(ed(i), w)] = qb * s * cb * ki("CQ_alpha") / (mi * v);
        am[(ed(i), q)] = qb * s * cb * ki("CQ_q") / (mi * v);
        am[(ed(i), be)] = qb * s * b * ki("CQ_beta") / mi;
        am[(ed(i), p)] = qb * s * b * ki("CQ_p") / (mi * v);
        am[(ed(i), r)] = qb * s * b * ki("CQ_r") / (mi * v);
        let row_eta = arr(&cq_eta[i]);
        let row_etadot = arr(&cq_etadot[i]);
        for j in 0..n {
            am[(ed(i), e(j))] += qb * s * cb * row_eta[j] / mi;
            am[(ed(i), ed(j))] += qb * s * cb * row_etadot[j] / (mi * v);
        }
        am[(ed(i), e(i))] -= om[i] * om[i];
        am[(ed(i), ed(i))] -= 2.0 * ze[i] * om[i];
    }
    am
}

/// At 23 m/s and at other speeds the state matrix equals the documented
/// equations entry by entry, to 1e-10 of the largest entry of its row (the
/// two constructions differ only in the order of floating-point operations
/// and in the frequency stored in Hz; 1e-10 is far below the 1e-6 that
/// the poles need).
#[test]
fn geri_six_dof_state_matrix_follows_the_documented_equations() {
    let ac = geri6();
    for mps in [15.0, 23.0, 31.0, 40.0] {
        let v = mps / 0.3048;
        let veh = ac.vehicle().at_speed(v);
        let a = assemble(&veh, ModelKind::Elastic).expect("model").a;
        let r = documented_a(v);
        for i in 0..21 {
            let scale = (0..21).map(|j| r[(i, j)].abs()).fold(1e-300, f64::max);
            for j in 0..21 {
                assert!(
                    (a[(i, j)] - r[(i, j)]).abs() <= 1e-10 * scale,
                    "{mps} m/s: A[{i},{j}] = {}, documented {}",
                    a[(i, j)],
                    r[(i, j)]
                );
            }
        }
    }
}

/// The gradient of the Dutch-roll damping and of a flexible pole's
/// frequency with respect to lateral, inertia, trim and modal-lateral
/// parameters is exact: it matches central differences of the value (step
/// 1e-4 times max(|p|, 1): the eigenvalues of the 21-state matrix carry round-off
/// of about 1e-13 rad/s, from its 200 rad/s modes, which a smaller step
/// would amplify; agreement to 1e-5 relative, well above that round-off
/// and the O(h^2) truncation, with an absolute floor of 1e-6 of the output
/// per unit of the parameter for derivatives near zero).
#[test]
fn six_dof_gradients_match_finite_differences() {
    let ac = geri6();
    let wrt = [
        "lateral.Cn_beta",
        "lateral.Cl_p",
        "mass.ixx",
        "six_dof.alpha0_deg",
        "modes[1].lateral.Cl_eta",
        "modes[0].lateral.CQ_p",
        "controls[5].lateral.Cl",
    ];
    let outputs = ["dutch_roll.zeta", "roll.re", "aeroelastic_2.wn"];
    let q = Query::new(outputs).wrt(wrt).model("elastic");
    let out = ac.evaluate(&q).expect("evaluate");
    let values = out.values().expect("values");
    for (k, name) in outputs.iter().enumerate() {
        let grad = values[k].gradient.clone();
        assert_eq!(
            grad.len(),
            wrt.len(),
            "{name}: one derivative per parameter"
        );
        for (j, p) in wrt.iter().enumerate() {
            let x0 = ac.vehicle().param(p).expect("parameter");
            let hstep = 1e-4 * x0.abs().max(1.0);
            let at = |x: f64| {
                let mut b = ac.clone();
                b.set(p, x).expect("set");
                b.evaluate(&Query::new([*name]).model("elastic"))
                    .expect("evaluate")
                    .values()
                    .expect("value")[0]
                    .value
            };
            let fd = (at(x0 + hstep) - at(x0 - hstep)) / (2.0 * hstep);
            let g = grad[j];
            // absolute floor: a millionth of the output per unit of the
            // parameter (a derivative that small is compared absolutely)
            let floor = 1e-6 * values[k].value.abs() / x0.abs().max(1.0);
            assert!(
                (g - fd).abs() <= 1e-5 * g.abs().max(fd.abs()) + floor,
                "d {name} / d {p}: exact {g}, central difference {fd}"
            );
        }
    }
}

/// The first destabilizing crossing of Geri's six-DOF elastic model from
/// 15 to 40 m/s is body-freedom flutter on the first flexible branch, where
/// Schmidt's model has it (60.21 kt = 30.97 m/s, 5.34 Hz: within 0.5 % in
/// speed and 1 % in frequency, his figures being rounded to 4 digits and
/// his sweep's own resolution), and the altitude state adds no crossing.
#[test]
fn geri_six_dof_first_crossing_is_body_freedom_flutter() {
    use flexdyn::analysis::flutter::{flutter, Direction, PointKind, SweepOptions};
    let ac = geri6();
    let mps = 1.0 / 0.3048;
    let sweep = flutter(
        ac.vehicle(),
        ModelKind::Elastic,
        &SweepOptions::new(15.0 * mps, 40.0 * mps, 0.1 * mps),
        &mut |_, _| {},
    )
    .expect("sweep");
    let mut destabilizing: Vec<_> = sweep
        .points
        .iter()
        .filter(|p| p.direction == Direction::Destabilizing)
        .collect();
    destabilizing.sort_by(|a, b| a.speed.total_cmp(&b.speed));
    let first = destabilizing.first().expect("a destabilizing crossing");
    assert_eq!(first.kind, PointKind::Flutter, "{first:?}");
    assert_eq!(first.branch, "aeroelastic_1");
    let speed = first.speed / mps;
    assert!((speed - 30.97).abs() <= 0.005 * 30.97, "{speed} m/s");
    assert!(
        (first.frequency_hz - 5.34).abs() <= 0.01 * 5.34,
        "{} Hz",
        first.frequency_hz
    );
    assert!(
        sweep.points.iter().all(|p| p.branch != "altitude"),
        "{:?}",
        sweep.points
    );
}
