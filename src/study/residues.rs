//! The `residues` job: impulse residues of one output from several inputs
//! (paper Eqs. 42-46, Table 11 layout).

use super::analyze::UnitsDoc;
use super::table::Table;
use crate::analysis::{modes, residues, Residue};
use crate::model::{assemble, ModelKind};
use crate::vehicle::Vehicle;
use crate::Error;
use serde::Serialize;

/// The `flexdyn residues --json` document.
#[derive(Debug, Clone, Serialize)]
pub struct ResiduesDoc {
    pub aircraft: String,
    pub units: UnitsDoc,
    pub model: ModelKind,
    pub speed: f64,
    pub density: f64,
    pub output: String,
    pub residues: Vec<Residue>,
}

/// Residues of `output` from each of `inputs` for one model of `v`
/// (at `speed`, file units, if given).
pub fn residues_doc(
    v: &Vehicle<f64>,
    kind: ModelKind,
    speed: Option<f64>,
    output: &str,
    inputs: &[String],
) -> Result<ResiduesDoc, Error> {
    let veh = match speed {
        Some(s) => {
            crate::vehicle::plausible::check_speed(v, s)
                .map_err(|m| crate::study::invalid(format!("speed: {m}")))?;
            v.at_speed(s)
        }
        None => v.clone(),
    };
    let veh = crate::model::accelerometer::with_requested(&veh, &[output])?.unwrap_or(veh);
    let m = assemble(&veh, kind)?;
    let modal = modes(&m)?;
    let r = residues(&m, &modal, output, inputs)?;
    Ok(ResiduesDoc {
        aircraft: v.name.clone(),
        units: UnitsDoc::of(v),
        model: kind,
        speed: m.speed,
        density: m.density,
        output: output.to_string(),
        residues: r,
    })
}

impl ResiduesDoc {
    /// Modes (rows) by inputs (columns), residue magnitude (Table 11 layout).
    pub fn table(&self) -> Table {
        let mut inputs: Vec<String> = Vec::new();
        let mut mode_names: Vec<String> = Vec::new();
        for r in &self.residues {
            if !inputs.contains(&r.input) {
                inputs.push(r.input.clone());
            }
            if !mode_names.contains(&r.mode) {
                mode_names.push(r.mode.clone());
            }
        }
        let header = std::iter::once("Mode".to_string())
            .chain(inputs.iter().cloned())
            .collect();
        let rows = mode_names
            .iter()
            .map(|m| {
                std::iter::once(m.clone())
                    .chain(inputs.iter().map(|i| {
                        self.residues
                            .iter()
                            .find(|r| &r.mode == m && &r.input == i)
                            .map(|r| format!("{:.3}", r.magnitude))
                            .unwrap_or_else(|| "-".into())
                    }))
                    .collect()
            })
            .collect();
        Table { header, rows }
    }

    /// What the residues are per: a rad of deflection, and for the gust
    /// input a unit of its velocity.
    fn per_input(&self) -> String {
        match self
            .residues
            .iter()
            .any(|r| r.input == crate::model::gust::GUST_INPUT)
        {
            true => format!(
                "per rad of input ({} per {})",
                crate::model::gust::GUST_INPUT,
                self.units.speed
            ),
            false => "per rad of input".into(),
        }
    }

    /// Human-readable text (the CLI's default output).
    pub fn to_text(&self) -> String {
        format!(
            "{}: impulse residues |R| of {} ({} model, {:.1} {}), {} (Eq. 46)\n\n{}\n",
            self.aircraft,
            self.output,
            self.model.name(),
            self.speed,
            self.units.speed,
            self.per_input(),
            self.table().to_text()
        )
    }
}

/// `[residues]` study section: residues of one output from several inputs,
/// optionally for another aircraft file (e.g. one with calibrated mode
/// slopes), with paper values to compare.
#[derive(Debug, Clone, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResiduesSpec {
    /// Aircraft file for this section, relative to the study file (default:
    /// the study's aircraft).
    pub aircraft: Option<std::path::PathBuf>,
    #[serde(default = "elastic")]
    pub model: String,
    pub output: String,
    pub inputs: Vec<String>,
    /// Speed (file units); default the file's.
    pub speed: Option<f64>,
    #[serde(default)]
    pub paper: Vec<PaperResidue>,
}

fn elastic() -> String {
    "elastic".into()
}

/// A residue magnitude printed in the paper.
#[derive(Debug, Clone, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaperResidue {
    pub mode: String,
    pub input: String,
    pub magnitude: f64,
    pub source: String,
}

const PAPER_RESIDUE_KEYS: crate::vehicle::file::Section = crate::vehicle::file::Section {
    keys: crate::vehicle::file::fields_of::<PaperResidue>,
    children: &[],
};
pub(crate) const RESIDUES_KEYS: crate::vehicle::file::Section = crate::vehicle::file::Section {
    keys: crate::vehicle::file::fields_of::<ResiduesSpec>,
    children: &[("paper", &PAPER_RESIDUE_KEYS)],
};

/// File name of the residue bar chart.
pub const RESIDUE_CHART: &str = "residues.svg";

impl ResiduesSpec {
    /// Run the section: the document, its Markdown and the paper comparison.
    pub fn run(
        &self,
        v: &Vehicle<f64>,
        study_dir: &std::path::Path,
    ) -> Result<(ResiduesDoc, String, Vec<super::Comparison>), Error> {
        let veh = &*super::section_vehicle(v, study_dir, self.aircraft.as_deref())?;
        let kind: ModelKind = self.model.parse()?;
        let doc = residues_doc(veh, kind, self.speed, &self.output, &self.inputs)?;
        let mut md = format!(
            "## Impulse residues\n\n`|R_kij| = |(c_k v_i)(w_i b_j)|` (paper Eq. 46) of `{}` per rad of \
             each input, {} model at {:.1} {}{}.\n\n",
            self.output,
            kind.name(),
            doc.speed,
            doc.units.speed,
            self.aircraft
                .as_ref()
                .map(|p| format!(", aircraft file `{}`", p.display()))
                .unwrap_or_default()
        );
        md.push_str(&doc.table().to_markdown());
        md.push_str(&format!("\n\n![impulse residues]({RESIDUE_CHART})\n\n"));
        let cmp: Vec<super::Comparison> = self
            .paper
            .iter()
            .filter_map(|p| {
                let r = doc
                    .residues
                    .iter()
                    .find(|r| r.mode == p.mode && r.input == p.input)?;
                Some(super::Comparison {
                    model: kind.name().into(),
                    quantity: format!("residue({},{},{})", self.output, p.input, p.mode),
                    paper: p.magnitude,
                    flexdyn: r.magnitude,
                    source: p.source.clone(),
                })
            })
            .collect();
        if !cmp.is_empty() {
            md.push_str("### Residues against the paper\n\n");
            md.push_str(&super::comparison_table(&cmp).to_markdown());
            md.push_str("\n\n");
        }
        Ok((doc, md, cmp))
    }
}

impl ResiduesDoc {
    /// Grouped bar chart: modes by input (paper Table 11 as a figure).
    pub fn chart(&self) -> Result<String, Error> {
        let t = self.table();
        let categories: Vec<String> = t.rows.iter().map(|r| r[0].clone()).collect();
        let groups: Vec<(String, Vec<f64>)> = t.header[1..]
            .iter()
            .map(|input| {
                let vals = categories
                    .iter()
                    .map(|m| {
                        self.residues
                            .iter()
                            .find(|r| &r.mode == m && &r.input == input)
                            .map(|r| r.magnitude)
                            .unwrap_or(0.0)
                    })
                    .collect();
                (input.clone(), vals)
            })
            .collect();
        let axes = crate::report::plot::Axes::new(
            format!(
                "{}: impulse residues of {} ({} model)",
                self.aircraft,
                self.output,
                self.model.name()
            ),
            "mode",
            format!("|R| {}", self.per_input()),
        );
        crate::report::plot::bar_chart(&axes, &categories, &groups)
            .map_err(|e| crate::study::chart("residue chart", e))
    }
}
