//! The flap layout of an `[optimize]` section whose variables move flap
//! edges (`geometry.flaps[k].*`): the edges before and
//! after, the residues of each moving flap's command in `q_cb` before and
//! after (`residues_<control>.svg`), and the planform at the start and at
//! the optimum with flaps and mode node lines (`planform_start.svg`,
//! `planform_final.svg`), drawn by [`crate::report::flap_layout`].

use super::error::OptimizeStudyError;
use crate::analysis::AnalysisError;
use crate::evaluate::flap::{flap_residues, residue_modes, RESIDUE_OUTPUT};
use crate::model::ModelKind;
use crate::report::flap_layout::residue_bars;
use crate::study::table::Table;
use crate::vehicle::Vehicle;
use crate::Error;
use serde::Serialize;
use std::path::Path;

/// One moving flap: edges (file length units) at the start and the optimum.
#[derive(Debug, Clone, Serialize)]
pub struct FlapRow {
    pub flap: usize,
    pub control: String,
    pub y_in: (f64, f64),
    pub y_out: (f64, f64),
    pub modes: Vec<String>,
    pub residues_initial: Vec<f64>,
    #[serde(rename = "residues_final")]
    pub residues_final: Vec<f64>,
}

#[derive(Debug, Clone, Serialize)]
pub struct LayoutDoc {
    pub output: &'static str,
    pub flaps: Vec<FlapRow>,
    /// `(file name, SVG)` of every chart.
    #[serde(skip)]
    pub charts: Vec<(String, String)>,
}

/// Indices `k` of the flaps whose edges or chord are variables.
pub fn moving_flaps(names: &[String]) -> Vec<usize> {
    let mut ks: Vec<usize> = names
        .iter()
        .filter_map(|n| {
            let rest = n.strip_prefix("geometry.flaps[")?;
            rest.split_once(']')?.0.parse().ok()
        })
        .collect();
    ks.sort_unstable();
    ks.dedup();
    ks
}

fn chart_err(name: &str, e: impl std::fmt::Display) -> Error {
    OptimizeStudyError::Chart {
        chart: name.to_string(),
        message: e.to_string(),
    }
    .into()
}

/// The planform of `v`'s layout (lattice, flaps, mode node lines).
fn planform(v: &Vehicle<f64>) -> Result<String, String> {
    let aero = crate::aero::derivatives(v, crate::aero::Options { lateral: false })
        .map_err(|e| format!("aero layer: {e}"))?;
    crate::report::aero_plot::planform(v, &aero).map_err(|e| format!("chart: {e}"))
}

/// The layout document of `start` -> `end` for the flaps `ks`.
pub fn layout_doc(
    ks: &[usize],
    model: ModelKind,
    start: &Vehicle<f64>,
    end: &Vehicle<f64>,
) -> Result<LayoutDoc, Error> {
    let (Some(g0), Some(g1)) = (&start.geometry, &end.geometry) else {
        return Err(OptimizeStudyError::NoGeometry.into());
    };
    let modes = residue_modes(start);
    let mut flaps = Vec::new();
    let mut charts = Vec::new();
    for &k in ks {
        let (Some(f0), Some(f1)) = (g0.flaps.get(k), g1.flaps.get(k)) else {
            continue;
        };
        // the modes both designs have (a pair may split into real roots on
        // the way: `short_period_a`, `short_period_b`)
        let mut modes = modes.clone();
        let mut kept = Vec::with_capacity(modes.len());
        for m in modes.drain(..) {
            let one = std::slice::from_ref(&m);
            let mut both = true;
            for (v, c) in [(start, &f0.control), (end, &f1.control)] {
                match flap_residues(v, model, c, one) {
                    Ok(_) => {}
                    Err(AnalysisError::UnknownName { what: "mode", .. }) => both = false,
                    Err(e) => return Err(chart_err(c, e)),
                }
            }
            if both {
                kept.push(m);
            }
        }
        let modes = kept;
        let before = flap_residues(start, model, &f0.control, &modes)
            .map_err(|e| chart_err(&f0.control, e))?;
        let after = flap_residues(end, model, &f1.control, &modes)
            .map_err(|e| chart_err(&f1.control, e))?;
        let name = format!("residues_{}.svg", f0.control);
        let svg = residue_bars(
            &start.name,
            RESIDUE_OUTPUT,
            &f0.control,
            &modes,
            &before,
            &after,
        )
        .map_err(|e| chart_err(&name, e))?;
        charts.push((name, svg));
        flaps.push(FlapRow {
            flap: k,
            control: f0.control.clone(),
            y_in: (f0.y_in, f1.y_in),
            y_out: (f0.y_out, f1.y_out),
            modes: modes.clone(),
            residues_initial: before,
            residues_final: after,
        });
    }
    for (name, v) in [("planform_start.svg", start), ("planform_final.svg", end)] {
        charts.push((
            name.to_string(),
            planform(v).map_err(|e| chart_err(name, e))?,
        ));
    }
    Ok(LayoutDoc {
        output: RESIDUE_OUTPUT,
        flaps,
        charts,
    })
}

impl LayoutDoc {
    pub fn markdown(&self, length_unit: &str) -> String {
        let mut md = format!(
            "## Flap layout\n\nEdges of the moving flaps ({length_unit}) and the residues |R| of \
             their commands in `{}` (paper Eq. 46, per rad), start layout -> optimum.\n\n",
            self.output
        );
        for f in &self.flaps {
            let mut header = vec!["".to_string(), "y_in".into(), "y_out".into()];
            header.extend(f.modes.iter().cloned());
            let row = |n: &str, yi: f64, yo: f64, r: &[f64]| {
                let mut row = vec![
                    n.to_string(),
                    crate::fmt::sig(yi, 6),
                    crate::fmt::sig(yo, 6),
                ];
                row.extend(r.iter().map(|x| crate::fmt::sig(*x, 5)));
                row
            };
            let t = Table {
                header,
                rows: vec![
                    row("start", f.y_in.0, f.y_out.0, &f.residues_initial),
                    row("optimum", f.y_in.1, f.y_out.1, &f.residues_final),
                ],
            };
            md.push_str(&format!(
                "Flap {} (`{}`):\n\n{}\n\n![residues](residues_{}.svg)\n\n",
                f.flap,
                f.control,
                t.to_markdown(),
                f.control
            ));
        }
        md.push_str(
            "Planform (flaps shaded, mode node lines): start layout \
             ![planform, start](planform_start.svg) and optimum \
             ![planform, optimum](planform_final.svg)\n\n",
        );
        md
    }

    pub fn write_files(&self, dir: &Path) -> Result<(), Error> {
        for (name, svg) in &self.charts {
            let p = dir.join(name);
            crate::error::write_file(&p, svg)?;
        }
        Ok(())
    }
}
