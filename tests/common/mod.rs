//! Helpers shared by the aero tests: aircraft files for analytic planforms.
#![allow(dead_code)]

use flexdyn::parse;
use flexdyn::vehicle::{FileFormat, Vehicle};

/// A wing planform as an aircraft file: `sections` are `(y, x_le, chord)`
/// of the right half-wing; reference area and span from the planform,
/// reference chord `cref`; `extra` is appended (flaps, modes).
pub fn wing_file(
    sections: &[(f64, f64, f64)],
    cref: f64,
    x_ref: f64,
    panels: (usize, usize),
    extra: &str,
) -> String {
    let mut area = 0.0;
    for w in sections.windows(2) {
        area += (w[1].0 - w[0].0) * (w[0].2 + w[1].2);
    }
    let span = 2.0 * sections.last().unwrap().0;
    let secs: Vec<String> = sections
        .iter()
        .map(|(y, x, c)| format!("{{ y = {y:?}, x_le = {x:?}, chord = {c:?} }}"))
        .collect();
    format!(
        r#"name = "test wing"
[reference]
area = {area:?}
chord = {cref:?}
span = {span:?}
[mass]
mass = 1.0
iyy = 1.0
[flight]
speed = 100.0
density = 0.002
[rigid]
CD_0 = 0.0
[geometry]
method = "vlm"
x_ref = {x_ref:?}
sections = [{}]
panels = {{ spanwise = {}, chordwise = {} }}
{extra}
"#,
        secs.join(", "),
        panels.0,
        panels.1
    )
}

/// Parse (and derive) a test aircraft file.
pub fn vehicle(text: &str) -> Vehicle<f64> {
    parse("test wing", text, Some(FileFormat::Toml)).expect("test aircraft parses")
}

/// Right half of an elliptic planform (chord `c0 sqrt(1 - (y/s)^2)`,
/// quarter-chord line straight), `n` stations with cosine spacing; the tip
/// station keeps a small chord (a zero chord is not a panel).
pub fn elliptic(s: f64, c0: f64, n: usize) -> Vec<(f64, f64, f64)> {
    (0..=n)
        .map(|k| {
            let t = (k as f64 / n as f64) * std::f64::consts::FRAC_PI_2;
            let y = s * t.sin();
            let c = (c0 * t.cos()).max(1e-3 * c0);
            (y, 0.25 * (c0 - c), c)
        })
        .collect()
}

/// Every gradient entry of `req` (a Jacobian request on `design`'s
/// variables) against a central difference of a values-only evaluation,
/// step `rel_step` relative to the variable (absolute 1e-3 times it for a
/// zero value), within `bound` of the output's largest gradient entry; an
/// all-zero gradient fails (the check would be vacuous).
pub fn assert_gradients_match_central_differences(
    design: &flexdyn::evaluate::Design,
    req: &flexdyn::evaluate::Request,
    rel_step: f64,
    bound: f64,
) {
    use flexdyn::evaluate::{evaluate, Request};
    let ev = evaluate(design, req).expect("evaluates");
    let names = design.names();
    for (k, out) in req.outputs.iter().enumerate() {
        let r = ev.result(k).expect("output has a value");
        let scale = r.gradient.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(scale > 0.0, "{out}: zero gradient");
        for (i, name) in names.iter().enumerate() {
            let x0 = design.values()[i];
            let h = rel_step * x0.abs().max(1e-3);
            let at = |x: f64| {
                let mut d = design.clone();
                d.set(name, x).expect("settable");
                evaluate(&d, &Request::new(req.model, vec![out.clone()]))
                    .expect("evaluates")
                    .value(0)
                    .expect("value")
            };
            let fd = (at(x0 + h) - at(x0 - h)) / (2.0 * h);
            assert!(
                (r.gradient[i] - fd).abs() <= bound * scale,
                "{} d{out}/d{name}: exact {} vs central difference {fd}",
                design.vehicle().name,
                r.gradient[i]
            );
        }
    }
}
