//! Study files and their runner: `flexdyn run STUDY` reads a study (TOML),
//! runs each analysis section it has, and writes `out/<study>/report.md` and
//! `out/<study>/results.json`.

pub mod analyze;
pub mod blend_section;
pub mod flutter;
pub mod gust;
pub mod optimize;
pub mod output;
pub mod residues;
pub mod response;
mod response_section;
mod run;
pub mod sensitivity;
pub mod speed_unit;
pub mod table;
pub mod transfer;
pub mod trim;
pub mod trim_section;

pub use analyze::{analyze, analyze_models, AnalyzeDoc};
pub use output::write_outputs;
pub use residues::{residues_doc, ResiduesDoc};
pub use run::{comparison_table, run, Comparison, StudyResults};
pub use table::Table;

use crate::model::ModelKind;
use crate::vehicle::file::{
    check_keys, deserialize_tree, format_of, parse_tree, read_text, Section,
};
use crate::vehicle::{InputError, Vehicle};
use crate::Error;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A study file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Study {
    /// Short name, used for the output folder.
    pub name: String,
    /// Report title.
    pub title: Option<String>,
    /// Free text placed under the title.
    pub description: Option<String>,
    /// Aircraft file, relative to the study file.
    pub aircraft: PathBuf,
    pub analyze: Option<AnalyzeSpec>,
    pub flutter: Option<flutter::FlutterSpec>,
    pub sensitivity: Option<sensitivity::SensitivitySpec>,
    pub residues: Option<residues::ResiduesSpec>,
    pub optimize: Option<optimize::OptimizeSpec>,
    #[serde(default)]
    pub transfer: Vec<transfer::TransferSpec>,
    #[serde(default)]
    pub response: Vec<response::ResponseSection>,
    /// `[trim]`: minimum-drag trim schedule.
    pub trim: Option<trim_section::TrimSpec>,
    /// `[blend]`: flap blending for modal isolation.
    pub blend: Option<blend_section::BlendSpec>,
    /// What `results.json` keeps.
    #[serde(default)]
    pub results: ResultsOptions,
}

/// `[results]`: thinning of `results.json` (the report and charts keep
/// everything). The mAEWing2 study's document is ~1.3 MB in full, most of
/// it response histories and tracked branches.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(deny_unknown_fields)]
pub struct ResultsOptions {
    /// Keep the response time series (`false`: summaries only).
    #[serde(default = "yes")]
    pub histories: bool,
    /// Keep every tracked branch of the flutter sweeps (`false`: the
    /// crossing points only).
    #[serde(default = "yes")]
    pub branches: bool,
}

fn yes() -> bool {
    true
}

impl Default for ResultsOptions {
    fn default() -> Self {
        ResultsOptions {
            histories: true,
            branches: true,
        }
    }
}

const RESULTS_KEYS: Section = Section {
    keys: crate::vehicle::file::fields_of::<ResultsOptions>,
    children: &[],
};

/// `[analyze]`: which models, speed overrides, and paper values to compare.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnalyzeSpec {
    #[serde(default = "all_models")]
    pub models: Vec<String>,
    /// Speed per model kind (file units), e.g. `speed = { rigid = 93.2 }`.
    #[serde(default)]
    pub speed: BTreeMap<String, f64>,
    /// Paper poles to compare with.
    #[serde(default)]
    pub paper: Vec<PaperPole>,
    /// Paper derivatives to compare with.
    #[serde(default)]
    pub paper_derivatives: Vec<PaperDerivative>,
}

fn all_models() -> Vec<String> {
    vec!["all".into()]
}

/// A pole printed in the paper.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PaperPole {
    pub model: String,
    pub mode: String,
    pub wn: f64,
    pub zeta: f64,
    pub source: String,
}

/// A derivative printed in the paper, e.g. `name = "CL_alpha"` or
/// `name = "CM_delta_4"` (control name) for the SEA or rigid model.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PaperDerivative {
    pub model: String,
    pub name: String,
    pub value: f64,
    pub source: String,
}

const PAPER_POLE: Section = Section {
    keys: crate::vehicle::file::fields_of::<PaperPole>,
    children: &[],
};
const PAPER_DERIV: Section = Section {
    keys: crate::vehicle::file::fields_of::<PaperDerivative>,
    children: &[],
};
const ANALYZE: Section = Section {
    keys: crate::vehicle::file::fields_of::<AnalyzeSpec>,
    children: &[("paper", &PAPER_POLE), ("paper_derivatives", &PAPER_DERIV)],
};
const STUDY: Section = Section {
    keys: crate::vehicle::file::fields_of::<Study>,
    children: &[
        ("results", &RESULTS_KEYS),
        ("analyze", &ANALYZE),
        ("flutter", &flutter::FLUTTER_KEYS),
        ("sensitivity", &sensitivity::SENSITIVITY_KEYS),
        ("residues", &residues::RESIDUES_KEYS),
        ("optimize", &optimize::spec::OPTIMIZE_KEYS),
        ("transfer", &transfer::TRANSFER_KEYS),
        ("response", &response::RESPONSE_KEYS),
        ("trim", &trim_section::TRIM_KEYS),
        ("blend", &blend_section::BLEND_KEYS),
    ],
};

/// A study with its aircraft loaded.
#[derive(Debug, Clone)]
pub struct LoadedStudy {
    pub study: Study,
    pub path: PathBuf,
    pub vehicle: Vehicle<f64>,
}

/// Why a study (or the command that runs one of its analyses) failed,
/// beyond the typed errors of the layers it calls.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StudyError {
    /// A setting out of its domain (a speed, a sweep, a model or output
    /// list, an input history), with the setting named in the message.
    #[error("{0}")]
    Invalid(String),
    /// A chart that cannot be drawn.
    #[error("{what}: {source}")]
    Chart {
        what: &'static str,
        #[source]
        source: crate::report::plot::PlotError,
    },
}

/// [`StudyError::Invalid`] as a crate error.
pub(crate) fn invalid(message: impl Into<String>) -> Error {
    StudyError::Invalid(message.into()).into()
}

/// [`StudyError::Chart`] as a crate error.
pub(crate) fn chart(what: &'static str, source: crate::report::plot::PlotError) -> Error {
    StudyError::Chart { what, source }.into()
}

/// Parse a model-kind list (`rigid`, `elastic`, `sea`, `all`).
pub fn parse_kinds(list: &[String]) -> Result<Vec<ModelKind>, Error> {
    Ok(parse_model_list(list)?.0)
}

/// Parse a model-kind list; the flag is true when it says `all`: the
/// caller then skips, with a note, a model that does not apply (the SEA
/// model of a rigid-only aircraft, a model without a requested output)
/// instead of failing. Duplicates are dropped.
pub fn parse_model_list(list: &[String]) -> Result<(Vec<ModelKind>, bool), Error> {
    let s = crate::model::Selection::from_items(list)?;
    Ok((s.kinds, s.all))
}

/// The vehicle of a study section: its own `aircraft` file (relative to the
/// study folder) if it names one, else the study's.
pub(crate) fn section_vehicle<'a>(
    v: &'a Vehicle<f64>,
    study_dir: &Path,
    aircraft: Option<&Path>,
) -> Result<std::borrow::Cow<'a, Vehicle<f64>>, Error> {
    Ok(match aircraft {
        Some(p) => std::borrow::Cow::Owned(crate::load(study_dir.join(p))?),
        None => std::borrow::Cow::Borrowed(v),
    })
}

/// Read a study file and its aircraft. Every name that becomes a path is
/// checked here, before anything runs or is written.
pub fn load(path: impl AsRef<Path>) -> Result<LoadedStudy, Error> {
    let path = path.as_ref();
    let file = crate::fmt::printable(&path.display().to_string(), 200);
    let text = read_text(path)?;
    let (tree, _) = parse_tree(&file, &text, format_of(path))?;
    check_keys(&file, &tree, &STUDY, "")?;
    let study: Study = deserialize_tree(&file, tree)?;
    let field = |path: String, message: String| -> Error {
        InputError::Field {
            file: file.clone(),
            path,
            message,
        }
        .into()
    };
    output::check_file_name(&study.name).map_err(|m| field("name".into(), m))?;
    if let Some(t) = &study.title {
        crate::vehicle::file::check_label(t, false).map_err(|m| field("title".into(), m))?;
    }
    if let Some(d) = &study.description {
        crate::vehicle::file::check_label(d, true).map_err(|m| field("description".into(), m))?;
    }
    let aircraft_fields = std::iter::once(("aircraft".to_string(), Some(&study.aircraft)))
        .chain(std::iter::once((
            "residues.aircraft".to_string(),
            study.residues.as_ref().and_then(|r| r.aircraft.as_ref()),
        )))
        .chain(std::iter::once((
            "blend.aircraft".to_string(),
            study.blend.as_ref().and_then(|r| r.aircraft.as_ref()),
        )))
        .chain(
            study
                .response
                .iter()
                .enumerate()
                .map(|(k, r)| (format!("response[{k}].aircraft"), r.aircraft.as_ref())),
        );
    for (name, p) in aircraft_fields {
        if p.is_some_and(|p| p.as_os_str().is_empty()) {
            return Err(field(
                name,
                "empty: give the aircraft file (TOML or JSON), relative to the study file".into(),
            ));
        }
    }
    for (k, r) in study.response.iter().enumerate() {
        output::check_file_name(&r.name).map_err(|m| field(format!("response[{k}].name"), m))?;
        if let Some(j) = study.response[..k].iter().position(|o| o.name == r.name) {
            return Err(field(
                format!("response[{k}].name"),
                format!(
                    "`{}` is also the name of response[{j}]: each [[response]] needs its own name \
                     (its charts are response_<name>.svg)",
                    r.name
                ),
            ));
        }
        if let Some(s) = r.speed {
            positive(s).map_err(|m| field(format!("response[{k}].speed"), m))?;
        }
    }
    for (k, t) in study.transfer.iter().enumerate() {
        if let Some(s) = t.speed {
            positive(s).map_err(|m| field(format!("transfer[{k}].speed"), m))?;
        }
    }
    if let Some(s) = study.residues.as_ref().and_then(|r| r.speed) {
        positive(s).map_err(|m| field("residues.speed".into(), m))?;
    }
    let aircraft = path
        .parent()
        .unwrap_or(Path::new("."))
        .join(&study.aircraft);
    let vehicle = crate::load(&aircraft)?;
    if let Some(a) = &study.analyze {
        for (k, s) in &a.speed {
            if k.parse::<ModelKind>().is_err() {
                return Err(field(
                    format!("analyze.speed.{}", crate::fmt::printable(k, 40)),
                    "expected a model kind: rigid, elastic or sea".into(),
                ));
            }
            positive(*s).map_err(|m| field(format!("analyze.speed.{k}"), m))?;
        }
        parse_kinds(&a.models).map_err(|e| field("analyze.models".into(), e.to_string()))?;
    }
    Ok(LoadedStudy {
        study,
        path: path.to_path_buf(),
        vehicle,
    })
}

/// One `[[transfer]]` entry's model kind, speed and names, as
/// `transfer::run` will use them.
fn check_transfer(v: &Vehicle<f64>, t: &transfer::TransferSpec) -> Result<(), Error> {
    let kind: ModelKind = t.model.parse()?;
    if let Some(x) = t.speed {
        crate::vehicle::plausible::check_speed(v, x)
            .map_err(|m| crate::study::invalid(format!("speed: {m}")))?;
    }
    let veh = t.speed.map_or_else(|| v.clone(), |x| v.at_speed(x));
    let m = crate::model::assemble(&veh, kind)?;
    crate::analysis::residues::output_index(&m, &t.output)?;
    crate::analysis::residues::input_index(&m, &t.input)?;
    Ok(())
}

fn positive(s: f64) -> Result<(), String> {
    if s.is_finite() && s > 0.0 {
        Ok(())
    } else {
        Err(format!(
            "expected a positive speed (file units), found {}",
            crate::fmt::sig(s, 4)
        ))
    }
}
