//! `[blend]` study section: the flap blend for a pitch command that
//! maximizes the short-period residue with the first aeroelastic mode's
//! below a bound ([`crate::trim::blend`]), and step responses of the
//! blended command against single flaps.

use crate::model::ModelKind;
use crate::report::plot::{line_chart, Axes, Series};
use crate::trim::blend::{
    isolated_at_fixed_target, optimal_blend, with_blended_input, Blend, BlendData,
};
use crate::vehicle::file::Section;
use crate::vehicle::Vehicle;
use crate::Error;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// `[blend]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlendSpec {
    /// Another aircraft file for this section (relative to the study).
    pub aircraft: Option<PathBuf>,
    #[serde(default = "elastic")]
    pub model: String,
    #[serde(default = "q_cb")]
    pub output: String,
    pub inputs: Vec<String>,
    #[serde(default = "short_period")]
    pub target: String,
    #[serde(default = "aeroelastic_1")]
    pub isolate: String,
    /// Absolute bound on the isolated mode's residue (per rad of command).
    pub bound: Option<f64>,
    /// Or: the bound as a fraction of the isolated-mode residue of the
    /// single flap with the largest target residue.
    pub bound_fraction: Option<f64>,
    /// `maximize_target` (default: the target residue with the isolated
    /// one bounded), or `minimize_isolated` / `maximize_isolated`: the
    /// isolated mode's residue at a fixed target residue.
    pub objective: Option<String>,
    /// The fixed target residue of the `*_isolated` objectives (per rad).
    pub target_residue: Option<f64>,
    /// Or: as a fraction of the largest single-flap target residue.
    pub target_fraction: Option<f64>,
    /// File units; default the file's speed.
    pub speed: Option<f64>,
    #[serde(default = "minus_one")]
    pub deflection_deg: f64,
    #[serde(default = "two")]
    pub t_end: f64,
    #[serde(default = "ms")]
    pub dt: f64,
}

fn elastic() -> String {
    "elastic".into()
}
fn q_cb() -> String {
    "q_cb".into()
}
fn short_period() -> String {
    "short_period".into()
}
fn aeroelastic_1() -> String {
    "aeroelastic_1".into()
}
fn minus_one() -> f64 {
    -1.0
}
fn two() -> f64 {
    2.0
}
fn ms() -> f64 {
    1e-3
}

pub(crate) const BLEND_KEYS: Section = Section {
    keys: crate::vehicle::file::fields_of::<BlendSpec>,
    children: &[],
};

/// One single flap's residues (per rad).
#[derive(Debug, Clone, Serialize)]
pub struct SingleFlapDoc {
    pub input: String,
    pub target_residue: f64,
    pub isolated_residue: f64,
}

/// What the section produced.
#[derive(Debug, Clone, Serialize)]
pub struct BlendSectionDoc {
    pub aircraft: String,
    pub model: ModelKind,
    pub speed: f64,
    pub output: String,
    pub target: String,
    pub isolate: String,
    pub blend: Blend,
    pub single: Vec<SingleFlapDoc>,
    /// Step responses (deg/s for rates): `t` and one history per command.
    pub t: Vec<f64>,
    pub responses: Vec<(String, Vec<f64>)>,
}

pub const BLEND_CHART: &str = "blend_response.svg";

impl BlendSpec {
    pub fn run(
        &self,
        v: &Vehicle<f64>,
        study_dir: &Path,
    ) -> Result<(BlendSectionDoc, String), Error> {
        let veh = &*super::section_vehicle(v, study_dir, self.aircraft.as_deref())?;
        let kind: ModelKind = self.model.parse()?;
        if let Some(s) = self.speed {
            crate::vehicle::plausible::check_speed(veh, s)
                .map_err(|m| crate::study::invalid(format!("speed: {m}")))?;
        }
        let vs = self.speed.map_or_else(|| veh.clone(), |s| veh.at_speed(s));
        let m = crate::model::assemble(&vs, kind)?;
        let d = BlendData::of(&m, &self.output, &self.inputs, &self.target, &self.isolate)?;
        let single: Vec<SingleFlapDoc> = (0..d.inputs.len())
            .map(|j| SingleFlapDoc {
                input: d.inputs[j].clone(),
                target_residue: d.a[j].norm(),
                isolated_residue: d.b[j].norm(),
            })
            .collect();
        let objective = self.objective.as_deref().unwrap_or("maximize_target");
        let strongest = single.iter().map(|s| s.target_residue).fold(0.0, f64::max);
        let fixed = match objective {
            "maximize_target" => None,
            "minimize_isolated" | "maximize_isolated" => {
                if self.bound.is_some() || self.bound_fraction.is_some() {
                    return Err(crate::study::invalid(format!(
                        "objective = \"{objective}\" fixes the target residue: give \
                         `target_residue` or `target_fraction`, not `bound`"
                    )));
                }
                Some(match (self.target_residue, self.target_fraction) {
                    (Some(g), None) => g,
                    (None, Some(f)) => f * strongest,
                    _ => {
                        return Err(crate::study::invalid(
                            "give exactly one of `target_residue` and `target_fraction`",
                        ))
                    }
                })
            }
            other => {
                return Err(crate::study::invalid(format!(
                    "objective: expected maximize_target, minimize_isolated or \
                     maximize_isolated, found `{}`",
                    crate::fmt::printable(other, 40)
                )))
            }
        };
        let beta = match (self.bound, self.bound_fraction, fixed) {
            (_, _, Some(g)) => g,
            (Some(b), None, None) => b,
            (None, Some(f), None) => {
                let best = single
                    .iter()
                    .max_by(|x, y| x.target_residue.total_cmp(&y.target_residue))
                    .map(|s| s.isolated_residue)
                    .unwrap_or(0.0);
                f * best
            }
            _ => {
                return Err(crate::study::invalid(
                    "give exactly one of `bound` (absolute) and `bound_fraction`",
                ))
            }
        };
        let blend = match fixed {
            None => optimal_blend(&d, beta)?,
            Some(g) => isolated_at_fixed_target(&d, g, objective == "maximize_isolated")?,
        };
        // step responses: blended command and each flap alone, same amplitude
        let mb = with_blended_input(&m, &d.inputs, &blend.weights, "blend")?;
        let amp = self.deflection_deg.to_radians();
        if !(self.deflection_deg.is_finite() && self.deflection_deg.abs() <= 90.0) {
            return Err(crate::study::invalid(
                "deflection_deg: expected a number within +-90",
            ));
        }
        let mut t = Vec::new();
        let mut responses = Vec::new();
        for name in std::iter::once("blend".to_string()).chain(d.inputs.iter().cloned()) {
            let r = crate::analysis::response::step(&mb, &name, amp, self.t_end, self.dt)?;
            let y = r
                .output(&self.output)
                .ok_or_else(|| crate::study::invalid(format!("no output `{}`", self.output)))?;
            t = r.t.clone();
            responses.push((name, y.iter().map(|x| x.to_degrees()).collect()));
        }
        let goal = match fixed {
            None => format!(
                "maximize the {} residue of `{}` (paper Eq. 46) with the {} residue at most {}",
                self.target,
                self.output,
                self.isolate,
                crate::fmt::sig(beta, 4)
            ),
            Some(g) => format!(
                "{} the {} residue of `{}` (paper Eq. 46) at a fixed {} residue of {} ({} of the \
                 strongest single flap's)",
                if objective == "maximize_isolated" {
                    "maximize"
                } else {
                    "minimize"
                },
                self.isolate,
                self.output,
                self.target,
                crate::fmt::sig(g, 4),
                crate::fmt::sig(g / strongest.max(f64::MIN_POSITIVE), 3)
            ),
        };
        let mut md = format!(
            "## Flap blending for modal isolation\n\nBlend `w` over {} for a pitch command: \
             {goal} and `||w||_2 <= 1`, {} model at {:.1} {} (second-order cone programs over \
             the residue phase, clarabel).\n\n",
            d.inputs.join(", "),
            kind.name(),
            vs.flight.speed,
            vs.units.speed()
        );
        let mut rows: Vec<Vec<String>> = single
            .iter()
            .map(|s| {
                vec![
                    s.input.clone(),
                    "1 (alone)".into(),
                    format!("{:.4}", s.target_residue),
                    format!("{:.4}", s.isolated_residue),
                ]
            })
            .collect();
        rows.push(vec![
            "blend".into(),
            blend
                .inputs
                .iter()
                .zip(&blend.weights)
                .map(|(i, w)| format!("{i} {w:+.3}"))
                .collect::<Vec<_>>()
                .join(", "),
            format!("{:.4}", blend.target_residue),
            format!("{:.4}", blend.isolated_residue),
        ]);
        let table = super::Table {
            header: vec![
                "command".into(),
                "weights".into(),
                format!("residue {} (magnitude)", self.target),
                format!("residue {} (magnitude)", self.isolate),
            ],
            rows,
        };
        md.push_str(&table.to_markdown());
        md.push_str(&format!(
            "\n\nStep responses of `{}` to {} deg of each command:\n\n![blend]({BLEND_CHART})\n\n",
            self.output, self.deflection_deg
        ));
        Ok((
            BlendSectionDoc {
                aircraft: veh.name.clone(),
                model: kind,
                speed: vs.flight.speed,
                output: self.output.clone(),
                target: self.target.clone(),
                isolate: self.isolate.clone(),
                blend,
                single,
                t,
                responses,
            },
            md,
        ))
    }
}

impl BlendSectionDoc {
    pub fn write_plots(&self, dir: &Path) -> Result<(), Error> {
        let series: Vec<Series> = self
            .responses
            .iter()
            .map(|(n, y)| Series::new(n.clone(), self.t.clone(), y.clone()))
            .collect();
        let axes = Axes::new(
            format!(
                "{}: {} step responses, blended command vs single flaps",
                self.aircraft, self.output
            ),
            "t [s]",
            format!("{} [deg/s]", self.output),
        )
        .hline(0.0);
        let svg = line_chart(&axes, &series).map_err(|e| crate::study::chart("blend chart", e))?;
        let p = dir.join(BLEND_CHART);
        crate::error::write_file(&p, svg)
    }
}
