//! Lattice convergence of Geri's derivatives, and the default lattice.
//!
//! Reference: 48 x 24 panels per half-wing (errors relative to
//! max(|value|, 0.05), so near-zero moments are judged absolutely). The
//! default 24 x 8 (chosen for the 5 ms budget of benches/aero.rs: 3.5-4 ms
//! for all of Geri's derivatives) is checked against it: rigid and mode
//! derivatives within 5 % (measured at most 4.1 %, CM_alpha, i.e. 0.002
//! absolute; the others under 1 %), flap derivatives within 8 % (measured
//! up to 7.2 %: the hinge of a flap given by its chord length lies inside a
//! panel and the hinge singularity converges at first order in the
//! chordwise count, tests/aero_closed_forms.rs). 24 x 16 brings the flaps
//! within 2 %, 48 x 16 everything within 1.5 %; README "Geometry" gives the
//! measured table and the cost.

use flexdyn::aero::{derivatives, Options};

fn geri(ns: usize, nc: usize) -> flexdyn::aero::AeroDerivatives<f64> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/geri.toml");
    let text = std::fs::read_to_string(path).unwrap().replace(
        "panels = { spanwise = 24, chordwise = 8 }",
        &format!("panels = {{ spanwise = {ns}, chordwise = {nc} }}"),
    );
    let v = flexdyn::parse(path, &text, None).unwrap();
    derivatives(&v, Options::default()).unwrap()
}

fn key(d: &flexdyn::aero::AeroDerivatives<f64>) -> Vec<(String, f64)> {
    let mut out = vec![
        ("CL_alpha".to_string(), d.rigid.cl_alpha),
        ("CM_alpha".into(), d.rigid.cm_alpha),
        ("CL_q".into(), d.rigid.cl_q),
        ("CM_q".into(), d.rigid.cm_q),
    ];
    for c in &d.controls {
        out.push((format!("CL_{}", c.name), c.cl));
        out.push((format!("CM_{}", c.name), c.cm));
    }
    let m = &d.modes[0];
    out.push(("CL_eta_1".into(), m.cl_eta));
    out.push(("CQ_alpha_1".into(), m.cq_alpha));
    out.push(("CQ_1,eta_1".into(), m.cq_eta[0]));
    out.push(("CQ_1,delta_4".into(), m.cq_delta[3]));
    out
}

#[test]
fn geri_derivatives_converge_and_the_default_lattice_is_within_its_bands() {
    let reference = key(&geri(48, 24));
    let lattices = [(12, 4), (24, 8), (24, 16), (48, 8), (48, 16)];
    let mut errs = Vec::new();
    print!("| derivative | 48 x 24 |");
    for (ns, nc) in lattices {
        print!(" {ns} x {nc} |");
    }
    println!();
    let rows: Vec<Vec<(String, f64)>> = lattices.iter().map(|&(a, b)| key(&geri(a, b))).collect();
    // Each error relative to its reference value, with a floor: 0.05 for
    // lift and generalized forces; for a pitching-moment derivative 0.05
    // CL_alpha, so that a 5 % band bounds the centre-of-pressure (or
    // neutral-point) shift, `dCM / CL_alpha`, by 0.25 % of the chord
    // (Geri's outline planform puts its neutral point within 0.2 % of the
    // chord of the cg: CM_alpha = 0.009, for which a plain relative error
    // means nothing).
    let cl_alpha = reference[0].1;
    let floor = |name: &str| {
        if name.starts_with("CM_") {
            0.05 * cl_alpha.abs()
        } else {
            0.05
        }
    };
    for (i, (name, r)) in reference.iter().enumerate() {
        print!("| {name} | {r:.4} |");
        for row in &rows {
            let e = (row[i].1 - r) / r.abs().max(floor(name));
            print!(" {:+.1} % |", 100.0 * e);
        }
        println!();
        errs.push(
            rows.iter()
                .map(|row| ((row[i].1 - r) / r.abs().max(floor(name))).abs())
                .collect::<Vec<f64>>(),
        );
    }
    for (i, (name, _)) in reference.iter().enumerate() {
        let band = if name.contains("delta") { 0.08 } else { 0.05 };
        assert!(
            errs[i][1] < band,
            "default lattice: {name} off by {:.2} %",
            100.0 * errs[i][1]
        );
        // the finest lattice below the reference is the closest
        assert!(
            errs[i][4] <= errs[i][0] + 1e-3,
            "{name}: no convergence {:?}",
            errs[i]
        );
    }
}
