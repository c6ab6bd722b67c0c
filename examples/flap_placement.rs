//! Flap placement on Geri (issue 14 part 2), library-driven:
//!
//! ```text
//! cargo run --release --example flap_placement [OUT_DIR]
//! ```
//!
//! (a) pitch control with modal isolation: the outboard flap pair
//! (`delta_4`) placed to maximize the short-period residue in `q_cb` with
//! the first aeroelastic mode's residue at most 20;
//! (b) flutter suppression: a flap pair of at most 0.6 ft within the span
//! of `delta_3` placed to maximize the first aeroelastic mode's residue.
//! Writes `OUT_DIR/flap_placement.md` (default `target/flap_placement`) with
//! the residues before and after, the planform with the optimal layout
//! and the FEM mode node lines (`planform_<case>.svg`), and residue bars.

use flexdyn::evaluate::flap;
use flexdyn::evaluate::Design;
use flexdyn::model::ModelKind;
use flexdyn::optimize::{
    minimize, placement_problem, DesignObjective, FlapLayoutRules, Options, OutputConstraint,
    PlacementSpec,
};
use flexdyn::report::flap_layout;
use flexdyn::report::plot::write_svg;
use flexdyn::vehicle::Vehicle;
use std::fmt::Write;

struct Case {
    key: &'static str,
    title: &'static str,
    flap: usize,
    maximize: &'static str,
    bound: Option<(&'static str, f64)>,
    rules: FlapLayoutRules,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "target/flap_placement".into());
    std::fs::create_dir_all(&dir)?;
    let v = flexdyn::load("studies/geri.toml")?;
    let cases = [
        Case {
            key: "pitch",
            title: "(a) pitch control with modal isolation, delta_4",
            flap: 3,
            maximize: "residue(q_cb,delta_4,short_period)",
            bound: Some(("residue(q_cb,delta_4,aeroelastic_1)", 20.0)),
            rules: FlapLayoutRules {
                gap: 0.05,
                min_size: 0.3,
                max_size: Some(1.0),
                ..Default::default()
            },
        },
        Case {
            key: "suppression",
            title: "(b) flutter suppression, delta_3 (at most 0.6 ft)",
            flap: 2,
            maximize: "residue(q_cb,delta_3,aeroelastic_1)",
            bound: None,
            rules: FlapLayoutRules {
                gap: 0.05,
                min_size: 0.2,
                max_size: Some(0.6),
                ..Default::default()
            },
        },
    ];
    let mut md = String::from("# Flap placement on Geri\n\n");
    let _ = writeln!(
        md,
        "Command: `cargo run --release --example flap_placement`. Residues |R| of `q_cb` \
         (paper Eq. 46, elastic model, {:.1} ft/s), per rad.\n",
        v.flight.speed
    );
    for c in &cases {
        let spec = PlacementSpec {
            flaps: vec![c.flap],
            model: ModelKind::Elastic,
            objective: DesignObjective::Maximize(c.maximize.parse()?),
            constraints: c
                .bound
                .iter()
                .map(|(o, ub)| {
                    Ok(OutputConstraint {
                        output: o.parse()?,
                        range: None,
                        lower: f64::NEG_INFINITY,
                        upper: *ub,
                        at: None,
                    })
                })
                .collect::<Result<Vec<_>, flexdyn::analysis::AnalysisError>>()?,
            rules: c.rules,
        };
        let p = placement_problem(v.clone(), &spec)?;
        let t = std::time::Instant::now();
        let sol = minimize(&p, &p.z0(), &Options::default())?;
        let elapsed = t.elapsed();
        let x = p.to_physical(&sol.x);
        let ctl = format!("delta_{}", c.flap + 1);
        let modes = flap::residue_modes(&v);
        let layout = |xs: &[f64]| -> Result<Vehicle<f64>, Box<dyn std::error::Error>> {
            let mut d = Design::with_variables(
                v.clone(),
                &[
                    format!("geometry.flaps[{}].y_in", c.flap),
                    format!("geometry.flaps[{}].y_out", c.flap),
                ],
            )?;
            d.set_values(xs)?;
            Ok(d.vehicle().clone())
        };
        let before = flap::flap_residues(&layout(p.x0())?, ModelKind::Elastic, &ctl, &modes)?;
        let opt = layout(&x)?;
        let after = flap::flap_residues(&opt, ModelKind::Elastic, &ctl, &modes)?;
        let x0 = p.x0();
        let _ = writeln!(md, "## {}\n", c.title);
        let _ = writeln!(
            md,
            "maximize `{}`{}; layout rules: gap {} ft, size {}..{} ft. SQP: {} in {} \
             iterations (KKT residual {:.1e}, {:.2} s).\n",
            c.maximize,
            c.bound
                .map(|(o, ub)| format!(" subject to `{o}` <= {ub}"))
                .unwrap_or_default(),
            c.rules.gap,
            c.rules.min_size,
            c.rules.max_size.map_or("-".into(), |m| m.to_string()),
            sol.status,
            sol.iterations,
            sol.kkt_residual,
            elapsed.as_secs_f64()
        );
        let _ = writeln!(
            md,
            "| | y_in (ft) | y_out (ft) | {} |\n|---|---|---|{}",
            modes.join(" | "),
            "---|".repeat(modes.len())
        );
        for (name, xs, r) in [("file layout", x0, &before), ("optimum", &x[..], &after)] {
            let vals: Vec<String> = r.iter().map(|r| format!("{r:.3}")).collect();
            let _ = writeln!(
                md,
                "| {name} | {:.4} | {:.4} | {} |",
                xs[0],
                xs[1],
                vals.join(" | ")
            );
        }
        let svg =
            flap_layout::residue_bars("Geri", flap::RESIDUE_OUTPUT, &ctl, &modes, &before, &after)?;
        write_svg(format!("{dir}/residues_{}.svg", c.key), &svg)?;
        // planform at the optimum (flaps shaded, FEM mode node lines)
        let aero = flexdyn::aero::derivatives(&opt, flexdyn::aero::Options { lateral: false })?;
        let svg = flexdyn::report::aero_plot::planform(&opt, &aero)?;
        write_svg(format!("{dir}/planform_{}.svg", c.key), &svg)?;
        let _ = writeln!(
            md,
            "\n![residues](residues_{k}.svg)\n![planform](planform_{k}.svg)\n",
            k = c.key
        );
        println!(
            "{}: {} {} iterations; y_in {:.4} -> {:.4} ft, y_out {:.4} -> {:.4} ft; {} {:.3} -> {:.3}{}",
            c.title,
            sol.status,
            sol.iterations,
            x0[0],
            x[0],
            x0[1],
            x[1],
            c.maximize,
            before[if c.key == "pitch" { 0 } else { 1 }],
            after[if c.key == "pitch" { 0 } else { 1 }],
            c.bound
                .map(|(_, ub)| format!(" (AE1 {:.3} -> {:.3}, bound {ub})", before[1], after[1]))
                .unwrap_or_default()
        );
    }
    std::fs::write(format!("{dir}/flap_placement.md"), md)?;
    println!("report: {dir}/flap_placement.md");
    Ok(())
}
