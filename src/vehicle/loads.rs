//! Station loads of an aircraft file (`[[loads]]`): a bending moment,
//! torque or shear at a station by the mode-displacement method,
//!
//! ```text
//! L(t) = sum_i per_mode[i] eta_i(t)
//! ```
//!
//! `per_mode[i]` is the station's internal load in mode `i` at unit modal
//! displacement (from the structural model: `K phi_i` summed outboard of
//! the station). The models carry `L` as an output ([`crate::model::loads`]).
//!
//! ```toml
//! [[loads]]
//! name = "root_bending"            # the output name
//! description = "wing-root bending moment"
//! unit = "ft lbf"                  # label (default "load")
//! per_mode = [120.0, -35.0, 8.0]   # load per unit eta_i, one per mode
//! ```

use super::file::InputError;
use super::StationLoad;
use serde::Deserialize;

/// The file form of one `[[loads]]` table.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct FileLoad {
    name: String,
    description: Option<String>,
    unit: Option<String>,
    per_mode: Vec<f64>,
}

/// Names a load may not take: the models' own states, outputs and inputs.
fn reserved(name: &str, controls: &[String]) -> bool {
    matches!(
        name,
        "u" | "alpha"
            | "w"
            | "theta"
            | "q"
            | "h"
            | "q_cb"
            | "theta_cb"
            | "beta"
            | "phi"
            | "psi"
            | "p"
            | "r"
            | "p_cb"
            | "v"
            | super::NZ_CG
            | super::GUST_INPUT
    ) || ["eta_", "etadot_", "q_cb_elastic_", "nz("]
        .iter()
        .any(|p| name.starts_with(p))
        || controls.iter().any(|c| c == name)
}

impl FileLoad {
    /// Check against the vehicle's modes and controls.
    pub(crate) fn build(
        self,
        file: &str,
        k: usize,
        n_modes: usize,
        controls: &[String],
    ) -> Result<StationLoad, InputError> {
        let err = |field: &str, message: String| InputError::Field {
            file: file.into(),
            path: format!("loads[{k}].{field}"),
            message,
        };
        let ok = self
            .name
            .chars()
            .next()
            .is_some_and(|c| c.is_ascii_alphabetic())
            && self.name.len() <= 64
            && self
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_');
        if !ok {
            return Err(err(
                "name",
                format!(
                    "`{}`: expected a name of letters, digits and `_` starting with a letter \
                     (at most 64 characters)",
                    crate::fmt::printable(&self.name, 40)
                ),
            ));
        }
        if reserved(&self.name, controls) {
            return Err(err(
                "name",
                format!(
                    "`{}` is already a state, output or input of the models",
                    self.name
                ),
            ));
        }
        if n_modes == 0 {
            return Err(err(
                "per_mode",
                "the mode-displacement method needs elastic modes: the file has no [[modes]]"
                    .into(),
            ));
        }
        if self.per_mode.len() != n_modes {
            return Err(err(
                "per_mode",
                format!(
                    "expected one load per mode ({n_modes}), found {}",
                    self.per_mode.len()
                ),
            ));
        }
        if let Some(i) = self.per_mode.iter().position(|x| !x.is_finite()) {
            return Err(err(
                &format!("per_mode[{i}]"),
                "expected a finite number".into(),
            ));
        }
        Ok(StationLoad {
            name: self.name,
            description: self.description,
            unit: self.unit.unwrap_or_else(|| "load".into()),
            per_mode: self.per_mode,
        })
    }
}
