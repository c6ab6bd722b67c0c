//! The `analyze` job: poles of each model grouped by mode, and the rigid vs
//! SEA non-dimensional derivatives (paper Tables 5, 6, 10, 12).

use super::table::Table;
use crate::analysis::{modes, Pole};
use crate::model::{assemble, sea_derivatives, ModelKind, NondimDerivatives};
use crate::vehicle::{Air, Vehicle};
use crate::Error;
use serde::Serialize;

/// Units of every result document.
#[derive(Debug, Clone, Serialize)]
pub struct UnitsDoc {
    pub system: &'static str,
    pub speed: &'static str,
    pub density: &'static str,
    pub length: &'static str,
    pub frequency: &'static str,
    pub angle: &'static str,
}

impl UnitsDoc {
    pub fn of(v: &Vehicle<f64>) -> Self {
        UnitsDoc {
            system: v.units.name(),
            speed: v.units.speed(),
            density: v.units.density(),
            length: v.units.length(),
            frequency: "rad/s (wn), Hz (frequency_hz)",
            angle: "rad",
        }
    }
}

/// Derivatives table of one model (rigid or SEA), by control name.
#[derive(Debug, Clone, Serialize)]
#[allow(non_snake_case)]
pub struct DerivativesDoc {
    pub CL_alpha: f64,
    pub CL_q: f64,
    pub CM_alpha: f64,
    pub CM_q: f64,
    pub controls: Vec<ControlDerivDoc>,
}

#[derive(Debug, Clone, Serialize)]
#[allow(non_snake_case)]
pub struct ControlDerivDoc {
    pub name: String,
    pub CL: f64,
    pub CM: f64,
}

impl DerivativesDoc {
    /// One rigid derivative by name ([`crate::vehicle::names::recovered_rigid`]).
    pub fn rigid(&self, name: &str) -> Option<f64> {
        let values = [self.CL_alpha, self.CL_q, self.CM_alpha, self.CM_q];
        crate::vehicle::names::recovered_rigid()
            .iter()
            .zip(values)
            .find(|(c, _)| c.key == name)
            .map(|(_, x)| x)
    }

    fn new(v: &Vehicle<f64>, d: &NondimDerivatives<f64>) -> Self {
        DerivativesDoc {
            CL_alpha: d.CL_alpha,
            CL_q: d.CL_q,
            CM_alpha: d.CM_alpha,
            CM_q: d.CM_q,
            controls: v
                .controls
                .iter()
                .enumerate()
                .map(|(j, c)| ControlDerivDoc {
                    name: c.name.clone(),
                    CL: d.CL_delta[j],
                    CM: d.CM_delta[j],
                })
                .collect(),
        }
    }
}

/// One model's result.
#[derive(Debug, Clone, Serialize)]
pub struct ModelDoc {
    pub kind: ModelKind,
    pub speed: f64,
    pub density: f64,
    pub poles: Vec<Pole>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub derivatives: Option<DerivativesDoc>,
}

/// The `analyze` document (`flexdyn analyze --json`).
#[derive(Debug, Clone, Serialize)]
pub struct AnalyzeDoc {
    pub aircraft: String,
    pub units: UnitsDoc,
    /// How the flight condition was given, e.g. "ISA 1000 ft".
    pub atmosphere: String,
    pub models: Vec<ModelDoc>,
    /// Models of an `all` list left out, with the reason.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub skipped: Vec<super::response::Skipped>,
}

/// Run the analysis for the given models; `speeds` overrides the flight
/// speed per model (file units).
pub fn analyze(
    v: &Vehicle<f64>,
    kinds: &[ModelKind],
    speed_for: impl Fn(ModelKind) -> Option<f64>,
) -> Result<AnalyzeDoc, Error> {
    analyze_models(v, kinds, false, speed_for)
}

/// [`analyze`]; with `lenient` (the model list said `all`), a model that
/// cannot be built (the SEA model of a rigid-only aircraft) is skipped with
/// a note instead of failing.
pub fn analyze_models(
    v: &Vehicle<f64>,
    kinds: &[ModelKind],
    lenient: bool,
    speed_for: impl Fn(ModelKind) -> Option<f64>,
) -> Result<AnalyzeDoc, Error> {
    let mut models = Vec::new();
    let mut skipped = Vec::new();
    for &kind in kinds {
        let veh = match speed_for(kind) {
            Some(s) => {
                crate::vehicle::plausible::check_speed(v, s).map_err(|m| {
                    crate::study::invalid(format!("speed of the {} model: {m}", kind.name()))
                })?;
                v.at_speed(s)
            }
            None => v.clone(),
        };
        let m = match assemble(&veh, kind) {
            Ok(m) => m,
            Err(e @ crate::model::ModelError::NoModes) if lenient && kinds.len() > 1 => {
                skipped.push(super::response::Skipped {
                    kind,
                    reason: e.to_string(),
                });
                continue;
            }
            Err(e) => return Err(e.into()),
        };
        let mut modal = modes(&m)?;
        crate::analysis::modes::label_symmetry(&mut modal.poles, &veh);
        let derivatives = (kind != ModelKind::Elastic)
            .then(|| DerivativesDoc::new(v, &sea_derivatives(&veh, &m)));
        models.push(ModelDoc {
            kind,
            speed: m.speed,
            density: m.density,
            poles: modal.poles,
            derivatives,
        });
    }
    Ok(AnalyzeDoc {
        aircraft: v.name.clone(),
        units: UnitsDoc::of(v),
        atmosphere: match v.flight.air {
            Air::Altitude(h) => format!("ISA {h} {}", v.units.length()),
            Air::Density(_) => "density given".into(),
        },
        models,
        skipped,
    })
}

impl AnalyzeDoc {
    /// The poles table: one row per mode, one column per model, `[omega, zeta]`.
    pub fn poles_table(&self) -> Table {
        let mut header = vec!["Mode".to_string()];
        for m in &self.models {
            let short = match m.kind {
                ModelKind::Sea => "SEA",
                k => k.title(),
            };
            header.push(format!("{short} ({:.1} {})", m.speed, self.units.speed));
        }
        let mut rows: Vec<Vec<String>> = Vec::new();
        let mut mode_names: Vec<String> = Vec::new();
        for m in &self.models {
            for p in &m.poles {
                if !mode_names.contains(&p.mode) {
                    mode_names.push(p.mode.clone());
                }
            }
        }
        // keep the paper's order: phugoid, short period, aeroelastic k
        let key = |s: &str| -> (usize, usize, String) {
            if s.starts_with("phugoid") {
                (0, 0, s.into())
            } else if s.starts_with("short_period") {
                (1, 0, s.into())
            } else {
                let k = s
                    .trim_start_matches("aeroelastic_")
                    .split('_')
                    .next()
                    .and_then(|x| x.parse().ok())
                    .unwrap_or(usize::MAX);
                (2, k, s.into())
            }
        };
        mode_names.sort_by_key(|s| key(s));
        for name in &mode_names {
            let mut row = vec![name.clone()];
            for m in &self.models {
                row.push(
                    m.poles
                        .iter()
                        .find(|p| &p.mode == name)
                        .map(|p| p.bracket())
                        .unwrap_or("-".into()),
                );
            }
            rows.push(row);
        }
        Table { header, rows }
    }

    /// Rigid vs SEA derivatives (paper Tables 6 and 12), if both were run.
    pub fn derivatives_table(&self) -> Option<Table> {
        let rigid = self
            .models
            .iter()
            .find(|m| m.kind == ModelKind::Rigid)?
            .derivatives
            .as_ref()?;
        let sea = self
            .models
            .iter()
            .find(|m| m.kind == ModelKind::Sea)?
            .derivatives
            .as_ref()?;
        let header = [
            "Derivative",
            "CL (rigid)",
            "CL (SEA)",
            "CM (rigid)",
            "CM (SEA)",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        let f = |x: f64| format!("{x:.4}");
        let mut rows = vec![
            vec![
                "alpha".into(),
                f(rigid.CL_alpha),
                f(sea.CL_alpha),
                f(rigid.CM_alpha),
                f(sea.CM_alpha),
            ],
            vec![
                "q (per q cbar/2V)".into(),
                f(rigid.CL_q),
                f(sea.CL_q),
                f(rigid.CM_q),
                f(sea.CM_q),
            ],
        ];
        for (r, s) in rigid.controls.iter().zip(&sea.controls) {
            rows.push(vec![r.name.clone(), f(r.CL), f(s.CL), f(r.CM), f(s.CM)]);
        }
        Some(Table { header, rows })
    }

    /// Human-readable text (the CLI's default output).
    pub fn to_text(&self) -> String {
        let mut s = format!(
            "{}: poles [omega (rad/s), zeta]; real poles (s, 1/s); {}\n\n{}\n",
            self.aircraft,
            self.atmosphere,
            self.poles_table().to_text()
        );
        if let Some(t) = self.derivatives_table() {
            s.push_str("\nRigid and static-elastically adjusted derivatives (/rad)\n\n");
            s.push_str(&t.to_text());
            s.push('\n');
        }
        s.push_str(&self.repeated_notes());
        s.push_str(&super::response::skipped_notes(&self.skipped));
        s
    }

    /// One line per model with repeated eigenvalues (poles flagged
    /// `repeated`): their mode shapes are a chosen basis, not unique.
    fn repeated_notes(&self) -> String {
        let mut s = String::new();
        for m in &self.models {
            let names: Vec<&str> = m
                .poles
                .iter()
                .filter(|p| p.repeated)
                .map(|p| p.mode.as_str())
                .collect();
            if !names.is_empty() {
                s.push_str(&format!(
                    "\nnote ({}): {} share a repeated eigenvalue; their mode shapes are the \
                     state-localized basis of the eigenspace and have no derivatives\n",
                    m.kind.name(),
                    names.join(", ")
                ));
            }
        }
        s
    }
}
