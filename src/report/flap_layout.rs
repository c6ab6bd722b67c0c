//! Charts of a flap layout: the residues of one flap pair's command in
//! `q_cb` (paper Eq. 46) for the short period and each aeroelastic mode,
//! before and after, as bars (the values come from
//! [`crate::evaluate::flap`]); the planform of a layout with its flaps and
//! mode node lines is [`super::aero_plot::planform`]. Used by `[optimize]`
//! study reports whose variables move flap edges, and by
//! examples/flap_placement.rs.

use super::plot::{bar_chart, Axes, PlotError};

/// Bars of the residues of `output` to `control` before and after, per
/// mode.
pub fn residue_bars(
    aircraft: &str,
    output: &str,
    control: &str,
    modes: &[String],
    before: &[f64],
    after: &[f64],
) -> Result<String, PlotError> {
    let axes = Axes::new(
        format!("{aircraft}: residues of {output} to {control}"),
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
