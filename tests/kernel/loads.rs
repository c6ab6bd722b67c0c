//! Station loads by the mode-displacement method (`[[loads]]`): no shipped
//! aircraft has per-mode load coefficients, so these tests construct one
//! (mAEWing2 with an invented root-bending station) and check the load
//! output against a direct computation from the same model's modal
//! displacements, in time, in the SEA residualization and in the gust
//! outputs, plus the file's errors and the write round trip.

use flexdyn::analysis::response::simulate;
use flexdyn::evaluate::{evaluate, Design, Output, Request};
use flexdyn::model::{assemble, ModelKind};
use flexdyn::Vehicle;

const C: [f64; 3] = [40.0, -12.0, 5.0];

fn text() -> String {
    let base = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/maewing2.toml"
    ))
    .unwrap();
    format!(
        "{base}\n[[loads]]\nname = \"root_bending\"\ndescription = \"constructed\"\nunit = \
         \"ft lbf\"\nper_mode = [{}, {}, {}]\n",
        C[0], C[1], C[2]
    )
}

fn vehicle() -> Vehicle<f64> {
    flexdyn::parse("constructed.toml", &text(), None).unwrap()
}

/// The fully elastic model's load output under a flap step and a gust step
/// equals `sum_i c_i eta_i(t)` of the same simulation's modal states (to
/// 1e-12 of the peak: the same rows, summed in another order); it has no
/// feedthrough.
#[test]
fn the_load_is_the_sum_of_the_modal_displacements() {
    let v = vehicle();
    let m = assemble(&v, ModelKind::Elastic).unwrap();
    let k = m.output_index("root_bending").unwrap();
    assert!(m.d.row(k).iter().all(|x| *x == 0.0));
    let etas: Vec<usize> = (1..=3)
        .map(|i| m.output_index(&format!("eta_{i}")).unwrap())
        .collect();
    for input in ["delta_4", "w_gust"] {
        let j = m.input_index(input).unwrap();
        let mut row = vec![0.0; m.inputs.len()];
        row[j] = 0.01;
        let out = simulate(&m, &vec![row; 3000], 1e-3).unwrap();
        let peak = out.y[k].iter().fold(0.0f64, |a, b| a.max(b.abs()));
        assert!(peak > 0.0);
        for t in 0..3000 {
            let want: f64 = etas.iter().zip(C).map(|(e, c)| c * out.y[*e][t]).sum();
            assert!((out.y[k][t] - want).abs() <= 1e-12 * peak, "{input} t {t}");
        }
    }
}

/// In the SEA model the load is that of the quasi-static modal
/// displacements: its `C` and `D` rows are `sum_i c_i` times the rows of
/// the SEA model's own `eta_i` outputs (1e-12 of the row), so it responds
/// to a flap or a gust at once (`D != 0`).
#[test]
fn the_sea_load_is_that_of_the_residualized_modes() {
    let v = vehicle();
    let m = assemble(&v, ModelKind::Sea).unwrap();
    let k = m.output_index("root_bending").unwrap();
    let rows = |mat: &nalgebra::DMatrix<f64>| -> Vec<f64> {
        (0..mat.ncols())
            .map(|s| {
                (1..=3)
                    .map(|i| C[i - 1] * mat[(m.output_index(&format!("eta_{i}")).unwrap(), s)])
                    .sum()
            })
            .collect()
    };
    for (mat, want) in [(&m.c, rows(&m.c)), (&m.d, rows(&m.d))] {
        let scale = want.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        assert!(scale > 0.0);
        for (s, w) in want.iter().enumerate() {
            assert!((mat[(k, s)] - w).abs() <= 1e-12 * scale);
        }
    }
    // the rigid model has no modal displacements, hence no load
    let r = assemble(&v, ModelKind::Rigid).unwrap();
    assert!(r.output_index("root_bending").is_none());
}

/// The load's RMS in turbulence and its 1-cos peak are linear in the
/// coefficients: with `per_mode = e_i` the load is `eta_i`, whose RMS and
/// peak the model also gives (1e-12); and the exact gradient of
/// `gust_peak(root_bending,..)` and `rms(root_bending,..)` in a modal
/// frequency and the speed matches fourth-order central differences (step
/// 1e-4 relative for the peak, 1e-3 for the RMS, whose values' ~1e-11
/// rounding dominates smaller steps; 1e-5 of the output's largest gradient
/// entry).
#[test]
fn gust_outputs_of_a_load() {
    let unit = text().replace(
        &format!("per_mode = [{}, {}, {}]", C[0], C[1], C[2]),
        "per_mode = [0.0, 1.0, 0.0]",
    );
    let v1 = flexdyn::parse("unit.toml", &unit, None).unwrap();
    let outs = Output::parse_list(
        "rms(root_bending,spectrum=dryden),rms(eta_2,spectrum=dryden),\
         gust_peak(root_bending,H=100,U=5),gust_peak(eta_2,H=100,U=5)",
    )
    .unwrap();
    let e = evaluate(&Design::new(v1), &Request::new(ModelKind::Elastic, outs)).unwrap();
    for (a, b) in [(0, 1), (2, 3)] {
        let (x, y) = (e.value(a).unwrap(), e.value(b).unwrap());
        assert!((x - y).abs() <= 1e-12 * y, "{x} {y}");
    }
    let v = vehicle();
    let names = ["modes[1].frequency_hz", "flight.speed"];
    let mut d = Design::new(v.clone());
    for n in names {
        d.add(n, f64::NEG_INFINITY, f64::INFINITY, None).unwrap();
    }
    let outs = Output::parse_list("gust_peak(root_bending,H=100,U=5),rms(root_bending)").unwrap();
    let req = Request::new(ModelKind::Elastic, outs.clone());
    let g = evaluate(&d, &req.clone().jacobian()).unwrap();
    for (k, n) in names.iter().enumerate() {
        let x0 = d.values()[k];
        let at = |x: f64| {
            let mut dd = d.clone();
            let mut vals = dd.values();
            vals[k] = x;
            dd.set_values(&vals).unwrap();
            evaluate(&dd, &req).unwrap()
        };
        // gust_peak: step 1e-4; rms: 1e-3
        for (o, step) in [(0, 1e-4), (1, 1e-3)] {
            let h = step * x0.abs();
            let f = |x: f64| at(x).value(o).unwrap();
            // fourth-order central stencil
            let fd =
                (8.0 * (f(x0 + h) - f(x0 - h)) - (f(x0 + 2.0 * h) - f(x0 - 2.0 * h))) / (12.0 * h);
            let grad = &g.result(o).unwrap().gradient;
            let scale = grad.iter().fold(0.0f64, |a, b| a.max(b.abs()));
            let exact = grad[k];
            assert!(
                (exact - fd).abs() <= 1e-5 * scale,
                "{} d/d{n}: {exact} vs {fd}",
                outs[o]
            );
        }
    }
}

/// Bad `[[loads]]` tables name the field; the written aircraft file keeps
/// the loads (re-parsed equal).
#[test]
fn load_tables_are_checked_and_written() {
    let t = text();
    for (from, to, field) in [
        (
            "per_mode = [40, -12, 5]",
            "per_mode = [40, -12]",
            "loads[0].per_mode",
        ),
        ("name = \"root_bending\"", "name = \"q\"", "loads[0].name"),
        (
            "name = \"root_bending\"",
            "name = \"root bending\"",
            "loads[0].name",
        ),
        (
            "per_mode = [40, -12, 5]",
            "per_mode = [40, -12, nan]",
            "loads[0].per_mode[2]",
        ),
    ] {
        let bad = t.replacen(from, to, 1);
        assert_ne!(bad, t, "fixture {from}");
        let e = flexdyn::parse("bad.toml", &bad, None)
            .unwrap_err()
            .to_string();
        assert!(e.contains(field), "{to}: {e}");
    }
    let twice = format!("{t}\n[[loads]]\nname = \"root_bending\"\nper_mode = [1, 2, 3]\n");
    let e = flexdyn::parse("bad.toml", &twice, None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("loads[1].name") && e.contains("earlier"), "{e}");
    let v = vehicle();
    let written = flexdyn::vehicle::write::to_toml(&v, "# round trip");
    let back = flexdyn::parse("back.toml", &written, None).unwrap();
    assert_eq!(back.loads, v.loads);
}
