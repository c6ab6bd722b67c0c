//! The `[[response]]` study sections: one chart (and optionally Bode
//! charts) of step responses of several models per section (paper Figures
//! 4, 12, 14-17).

use super::response::{response_doc, skipped_notes, ResponseDoc, ResponseKind, ResponseSpec};
use crate::vehicle::Vehicle;
use crate::Error;
use serde::Serialize;
use std::path::Path;

/// A `[[response]]` study section: one chart (and optionally Bode charts)
/// of step responses of several models (paper Figures 4, 12, 14-17).
#[derive(Debug, Clone, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResponseSection {
    /// Short name: the chart is `response_<name>.svg`.
    pub name: String,
    /// Caption in the report (e.g. "paper Figure 4").
    pub title: Option<String>,
    /// Aircraft file for this section, relative to the study file.
    pub aircraft: Option<std::path::PathBuf>,
    pub input: String,
    pub outputs: Vec<String>,
    #[serde(default = "all_models")]
    pub models: Vec<String>,
    /// Control deflection, deg (default -1).
    pub deflection_deg: Option<f64>,
    /// Gust velocity for `input = "w_gust"`, in the file's speed unit,
    /// positive upward (default 1).
    pub gust: Option<f64>,
    #[serde(default = "five")]
    pub t_end: f64,
    #[serde(default = "one_ms")]
    pub dt: f64,
    pub speed: Option<f64>,
    /// Also write Bode charts of this output (`bode_<name>.svg`).
    pub bode: Option<String>,
}

fn all_models() -> Vec<String> {
    vec!["all".into()]
}
fn five() -> f64 {
    5.0
}
fn one_ms() -> f64 {
    1e-3
}

pub(crate) const RESPONSE_KEYS: crate::vehicle::file::Section = crate::vehicle::file::Section {
    keys: crate::vehicle::file::fields_of::<ResponseSection>,
    children: &[],
};

/// A computed section, with the files it writes.
#[derive(Debug, Clone, Serialize)]
pub struct ResponseSectionDoc {
    pub name: String,
    #[serde(flatten)]
    pub doc: ResponseDoc,
    #[serde(skip)]
    bode: Option<String>,
}

impl ResponseSection {
    /// Simulate; returns the document and its Markdown.
    pub fn run(
        &self,
        v: &Vehicle<f64>,
        study_dir: &Path,
    ) -> Result<(ResponseSectionDoc, String), Error> {
        let veh = &*super::section_vehicle(v, study_dir, self.aircraft.as_deref())?;
        let (models, lenient) = super::parse_model_list(&self.models)?;
        let gust = self.input == crate::model::gust::GUST_INPUT;
        let (deflection, deflection_unit) = match (gust, self.gust, self.deflection_deg) {
            (true, _, Some(_)) => {
                return Err(super::invalid(format!(
                    "response `{}`: deflection_deg: the gust input takes `gust` (a velocity in {})",
                    self.name,
                    veh.units.speed()
                )))
            }
            (false, Some(_), _) => {
                return Err(super::invalid(format!(
                    "response `{}`: gust: a gust velocity is for input = \"{}\"",
                    self.name,
                    crate::model::gust::GUST_INPUT
                )))
            }
            (true, g, None) => (g.unwrap_or(1.0), veh.units.speed()),
            (false, None, d) => (d.unwrap_or(-1.0), "deg"),
        };
        let spec = ResponseSpec {
            input: self.input.clone(),
            outputs: self.outputs.clone(),
            models,
            deflection,
            deflection_unit,
            t_end: self.t_end,
            dt: self.dt,
            kind: ResponseKind::Step,
            history: None,
            speed: self.speed,
            t_end_from: "t_end".into(),
            dt_from: "dt".into(),
            lenient,
        };
        let doc = response_doc(veh, &spec)?;
        let mut md = format!(
            "### {}\n\n{}\n\n![{}](response_{}.svg)\n\n",
            self.title.clone().unwrap_or_else(|| self.name.clone()),
            doc.summary_table().to_markdown(),
            self.name,
            self.name
        );
        if !doc.skipped.is_empty() {
            md.insert_str(
                md.find("\n\n![").unwrap_or(md.len()),
                &format!("\n\n{}", skipped_notes(&doc.skipped).trim_end()),
            );
        }
        if self.bode.is_some() {
            md.push_str(&format!(
                "![Bode magnitude](bode_{n}.svg) ![Bode phase](bode_{n}_phase.svg)\n\n",
                n = self.name
            ));
        }
        Ok((
            ResponseSectionDoc {
                name: self.name.clone(),
                doc,
                bode: self.bode.clone(),
            },
            md,
        ))
    }
}

impl ResponseSectionDoc {
    /// Write the section's charts into `dir`.
    pub fn write_plots(&self, dir: &Path) -> Result<(), Error> {
        self.doc
            .write_plot(&dir.join(format!("response_{}.svg", self.name)))?;
        if let Some(out) = &self.bode {
            self.doc.write_bode(
                &dir.join(format!("bode_{}.svg", self.name)),
                out,
                0.1,
                1000.0,
            )?;
        }
        Ok(())
    }
}
