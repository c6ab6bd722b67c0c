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
    /// Free text printed under the table (e.g. what an aircraft's gain
    /// depends on); entries with the same note print it once.
    pub note: Option<String>,
}

pub(crate) const TRANSFER_KEYS: Section = Section {
    keys: crate::vehicle::file::fields_of::<TransferSpec>,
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
        let kind: ModelKind = s.model.parse()?;
        let veh = s.speed.map(|x| v.at_speed(x)).unwrap_or_else(|| v.clone());
        let veh = crate::model::accelerometer::with_requested(&veh, &[&s.output])?.unwrap_or(veh);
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
    let mut md = format!(
        "## Transfer functions\n\n`K[a][zeta, omega] / [..]`: `[a]` = `(s + a)`, `[zeta, omega]` = \
         `(s^2 + 2 zeta omega s + omega^2)`; zeros from the system pencil.\n\n{}\n\n",
        Table { header, rows }.to_markdown()
    );
    // The study's own notes (text about one aircraft lives in its study file).
    let mut seen: Vec<&str> = Vec::new();
    for note in specs.iter().filter_map(|s| s.note.as_deref()) {
        let note = note.trim();
        if !note.is_empty() && !seen.contains(&note) {
            seen.push(note);
            md.push_str(note);
            md.push_str("\n\n");
        }
    }
    Ok((docs, md))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(note: Option<&str>) -> TransferSpec {
        TransferSpec {
            model: "rigid".into(),
            output: "theta".into(),
            input: "delta_3".into(),
            speed: None,
            paper: None,
            source: None,
            note: note.map(String::from),
        }
    }

    #[test]
    fn notes_come_from_the_study_only() {
        let v = crate::load("studies/maewing1.toml").unwrap();
        let (_, md) = run(&v, &[spec(None)]).unwrap();
        // No aircraft-specific text from code (the mAEWing2 Iyy remark was).
        assert!(!md.contains("Iyy") && !md.contains("Schmidt"), "{md}");
        let note = "Gain scales with 1/Iyy.";
        let (_, md) = run(&v, &[spec(Some(note)), spec(Some(note))]).unwrap();
        assert_eq!(md.matches(note).count(), 1, "{md}");
    }
}
