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
        Some(s) => v.at_speed(s),
        None => v.clone(),
    };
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

    /// Human-readable text (the CLI's default output).
    pub fn to_text(&self) -> String {
        format!(
            "{}: impulse residues |R| of {} ({} model, {:.1} {}), per rad of input (Eq. 46)\n\n{}\n",
            self.aircraft,
            self.output,
            self.model.name(),
            self.speed,
            self.units.speed,
            self.table().to_text()
        )
    }
}
