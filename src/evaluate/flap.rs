//! A flap's effect on each mode, as the flap-layout studies measure it:
//! the impulse residues (paper Eq. 46) of one flap's command in
//! [`RESIDUE_OUTPUT`] for the short period and each aeroelastic mode,
//! evaluated on the one evaluation path ([`evaluate`]).

use super::{evaluate, Design, Output, Request};
use crate::analysis::AnalysisError;
use crate::model::ModelKind;
use crate::vehicle::Vehicle;

/// The output whose residues measure a flap's effect on each mode.
pub const RESIDUE_OUTPUT: &str = "q_cb";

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
