//! Charts of a flap layout (issue 14 part 2): the residues of one flap
//! pair's command in `q_cb` (paper Eq. 46) for the short period and each
//! aeroelastic mode, before and after, as bars; and the planform of a
//! layout with its flaps and the mode node lines
//! ([`super::aero_plot::planform`]). Used by `[optimize]` study reports
//! whose variables move flap edges, and by examples/flap_placement.rs.

use super::plot::{bar_chart, Axes, PlotError};
use crate::aero::AeroError;
use crate::analysis::AnalysisError;
use crate::evaluate::{evaluate, Design, Output, Request};
use crate::model::ModelKind;
use crate::vehicle::Vehicle;

/// The output whose residues measure a flap's effect on each mode.
pub const RESIDUE_OUTPUT: &str = "q_cb";

#[derive(Debug, thiserror::Error)]
pub enum LayoutError {
    #[error("aero layer: {0}")]
    Aero(#[from] AeroError),
    #[error("chart: {0}")]
    Plot(#[from] PlotError),
    #[error("residues: {0}")]
    Analysis(#[from] AnalysisError),
}

/// `short_period` and `aeroelastic_1..n` (one per elastic mode).
pub fn residue_modes(v: &Vehicle<f64>) -> Vec<String> {
    std::iter::once("short_period".to_string())
        .chain((1..=v.modes.len()).map(|k| format!("aeroelastic_{k}")))
        .collect()
}

/// `|R|` of [`RESIDUE_OUTPUT`] to `control` for each of `modes`, `model`
/// at the file's speed (per rad of command).
pub fn flap_residues(
    v: &Vehicle<f64>,
    model: ModelKind,
    control: &str,
    modes: &[String],
) -> Result<Vec<f64>, AnalysisError> {
    let outs: Vec<Output> = modes
        .iter()
        .map(|m| format!("residue({RESIDUE_OUTPUT},{control},{m})").parse())
        .collect::<Result<_, _>>()?;
    evaluate(&Design::new(v.clone()), &Request::new(model, outs))?.values()
}

/// Bars of the residues before and after, per mode.
pub fn residue_bars(
    aircraft: &str,
    control: &str,
    modes: &[String],
    before: &[f64],
    after: &[f64],
) -> Result<String, PlotError> {
    let axes = Axes::new(
        format!("{aircraft}: residues of {RESIDUE_OUTPUT} to {control}"),
        "mode",
        "|R| per rad",
    );
    bar_chart(
        &axes,
        modes,
        &[
            ("start layout".into(), before.to_vec()),
            ("optimum".into(), after.to_vec()),
        ],
    )
}

/// The planform of `v`'s layout: lattice, flaps, mode node lines.
pub fn layout_planform(v: &Vehicle<f64>) -> Result<String, LayoutError> {
    let aero = crate::aero::derivatives(v, crate::aero::Options { lateral: false })?;
    Ok(super::aero_plot::planform(v, &aero)?)
}
