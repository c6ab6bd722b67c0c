//! The `[[transfer]]` study sections: transfer functions in the paper's
//! factored form (Table 13), next to the paper's where given.

use super::table::Table;
use crate::analysis::{transfer_function, TransferFunction};
use crate::model::{assemble, ModelKind};
use crate::vehicle::file::Section;
use crate::vehicle::Vehicle;
use crate::Error;
use serde::{Deserialize, Serialize};

/// One `[[transfer]]` entry.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TransferSpec {
    pub model: String,
    pub output: String,
    pub input: String,
    /// Speed (file units); default the file's.
    pub speed: Option<f64>,
    /// The paper's factored form, as printed (free text).
    pub paper: Option<String>,
    pub source: Option<String>,
}

pub(crate) const TRANSFER_KEYS: Section = Section {
    keys: &["model", "output", "input", "speed", "paper", "source"],
    children: &[],
};

/// One computed entry (`results.json` key `transfer`).
#[derive(Debug, Clone, Serialize)]
pub struct TransferDoc {
    pub model: ModelKind,
    pub speed: f64,
    pub factored: String,
    pub tf: TransferFunction,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub paper: Option<String>,
}

/// Run all entries: the documents and one Markdown table.
pub fn run(v: &Vehicle<f64>, specs: &[TransferSpec]) -> Result<(Vec<TransferDoc>, String), Error> {
    let mut docs = Vec::new();
    let mut rows = Vec::new();
    for s in specs {
        let kind = ModelKind::parse(&s.model)
            .ok_or_else(|| crate::model::ModelError::UnknownKind(s.model.clone()))?;
        let veh = s.speed.map(|x| v.at_speed(x)).unwrap_or_else(|| v.clone());
        let m = assemble(&veh, kind)?;
        let tf = transfer_function(&m, &s.output, &s.input)?;
        let factored = tf.factored();
        rows.push(vec![
            kind.name().to_string(),
            format!("{}/{}", s.output, s.input),
            format!("{}", veh.flight.speed),
            format!("`{factored}`"),
            s.paper
                .as_ref()
                .map(|p| format!("`{p}`"))
                .unwrap_or_else(|| "-".into()),
            s.source.clone().unwrap_or_default(),
        ]);
        docs.push(TransferDoc {
            model: kind,
            speed: veh.flight.speed,
            factored,
            tf,
            paper: s.paper.clone(),
        });
    }
    let header = [
        "Model",
        "Transfer function",
        "Speed",
        "flexdyn",
        "Paper",
        "Source",
    ]
    .map(String::from)
    .to_vec();
    let md = format!(
        "## Transfer functions\n\n`K[a][zeta, omega] / [..]`: `[a]` = `(s + a)`, `[zeta, omega]` = \
         `(s^2 + 2 zeta omega s + omega^2)`; zeros from the system pencil. `|K| = |M_delta|` \
         scales with 1/Iyy: with Schmidt's Iyy = 1.011 slug ft^2 instead of the VT FEM 0.8725 it is \
         within 4 % of Table 13, whose input is labelled `-delta_4` (see the README).\n\n{}\n\n",
        Table { header, rows }.to_markdown()
    );
    Ok((docs, md))
}
