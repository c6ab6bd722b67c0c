//! The `[sensitivity]` study section: exact derivatives of chosen outputs
//! with respect to every parameter, ranked, with a tornado chart per output.

use super::table::Table;
use crate::evaluate::sensitivity::{jacobian_with, OutputSensitivity, SensitivityEntry};
use crate::evaluate::SpeedRange;
use crate::model::ModelKind;
use crate::report::plot::{tornado, write_svg, Axes};
use crate::vehicle::file::Section;
use crate::vehicle::Vehicle;
use crate::Error;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// `[sensitivity]`: outputs (`short_period.zeta`, `CL_alpha`, `A[q,alpha]`,
/// ...) of one model, and how many parameters to show per output.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensitivitySpec {
    #[serde(default = "elastic")]
    pub model: ModelKind,
    pub of: Vec<String>,
    #[serde(default = "ten")]
    pub top: usize,
    /// Speed range for sweep outputs (`flutter.speed`, `ks_damping`), e.g. `"30kt..150kt"`.
    #[serde(default)]
    pub range: Option<String>,
}

fn elastic() -> ModelKind {
    ModelKind::Elastic
}
fn ten() -> usize {
    10
}

pub(crate) const SENSITIVITY_KEYS: Section = Section {
    keys: crate::vehicle::file::fields_of::<SensitivitySpec>,
    children: &[],
};

/// The section's results (`results.json` key `sensitivity`).
#[derive(Debug, Clone, Serialize)]
pub struct SensitivityDoc {
    pub model: ModelKind,
    pub speed: f64,
    pub outputs: Vec<OutputSensitivity>,
    #[serde(skip)]
    top: usize,
}

/// Table rows (parameter, value, derivative, normalized) of the `top`
/// first entries.
pub fn rows(entries: &[SensitivityEntry], top: usize) -> Vec<Vec<String>> {
    entries
        .iter()
        .take(top)
        .map(|e| {
            vec![
                e.param.clone(),
                format!("{}", e.value),
                format!("{:.4e}", e.derivative),
                format!("{:+.4}", e.normalized),
            ]
        })
        .collect()
}

/// File name of the tornado chart of output `k`.
fn chart_name(k: usize) -> String {
    format!("sensitivity_{}.svg", k + 1)
}

impl SensitivitySpec {
    /// Run the section: the document and its Markdown.
    pub fn run(&self, v: &Vehicle<f64>) -> Result<(SensitivityDoc, String), Error> {
        let kind = self.model;
        let range = self
            .range
            .as_deref()
            .map(|r| SpeedRange::parse(r, v.units))
            .transpose()?;
        let j = jacobian_with(v, kind, &self.of, None, range.as_ref())?;
        let doc = SensitivityDoc {
            model: kind,
            speed: v.flight.speed,
            outputs: j.ranked(),
            top: self.top.max(1),
        };
        let mut md = format!(
            "## Sensitivities\n\nExact derivatives ({} model, V = {} {}) of each output with \
             respect to all {} parameters, by dual numbers through the eigenanalysis; the {} \
             largest normalized sensitivities `(p / y) dy/dp` per output.\n\n",
            kind.name(),
            v.flight.speed,
            v.units.speed(),
            j.params.len(),
            doc.top
        );
        for (k, o) in doc.outputs.iter().enumerate() {
            md.push_str(&format!("### `{}` = {:.6}\n\n", o.name, o.value));
            let rows = rows(&o.sensitivities, doc.top);
            let header = ["Parameter", "Value", "dy/dp", "(p/y) dy/dp"]
                .map(String::from)
                .to_vec();
            md.push_str(&Table { header, rows }.to_markdown());
            md.push_str(&format!("\n\n![{}]({})\n\n", o.name, chart_name(k)));
        }
        Ok((doc, md))
    }
}

impl SensitivityDoc {
    /// Tornado charts, one per output, into `dir`.
    pub fn write_plots(&self, dir: &Path) -> Result<(), Error> {
        for (k, o) in self.outputs.iter().enumerate() {
            let rows: Vec<_> = o.sensitivities.iter().take(self.top).collect();
            let labels: Vec<String> = rows.iter().map(|e| e.param.clone()).collect();
            let values: Vec<f64> = rows.iter().map(|e| e.normalized).collect();
            let title = format!(
                "{}: normalized sensitivity, {} model",
                o.name,
                self.model.name()
            );
            let svg = tornado(
                &Axes::new(&title, "(p / y) dy/dp", "parameter"),
                &labels,
                &values,
            )
            .map_err(|e| crate::study::chart("sensitivity plot", e))?;
            let path = dir.join(chart_name(k));
            write_svg(&path, &svg).map_err(|e| Error::Write {
                path: path.display().to_string(),
                message: e.to_string(),
            })?;
        }
        Ok(())
    }
}
