//! Static output feedback loops of an aircraft file (`[[feedback]]`,
//! issue 14 part 4): each loop feeds one model output, times a gain, to a
//! blended command over some controls,
//!
//! ```text
//! u_j += gain * blend_k * y        (control j = controls[k] of the loop)
//! ```
//!
//! so that with all loops `u = K y + r` (`K = sum_l gain_l blend_l e_l^T`).
//! Gains and blend weights are registry parameters (`feedback[0].gain`,
//! `feedback[0].blend[1]`), hence design variables with exact derivatives;
//! the closed loop is formed in [`crate::model::assemble()`]
//! ([`crate::model::feedback`]).
//!
//! ```toml
//! [[feedback]]
//! output = "q_cb"                   # a model output (q_cb, q, alpha, theta, eta_1, nz(x=..,y=..), ...)
//! controls = ["delta_3", "delta_4"] # the blended command's controls
//! blend = [1.0, 0.5]                # weight per control (default all 1)
//! gain = 0.02                       # rad of command per unit of output
//! ```

use super::file::InputError;
use serde::Deserialize;

/// One static output feedback loop.
#[derive(Debug, Clone, PartialEq)]
pub struct Feedback<T> {
    /// The fed-back model output (a name of the model's outputs).
    pub output: String,
    /// Control indices (into the vehicle's controls) of the blended command.
    pub controls: Vec<usize>,
    /// Control names, in the order of `controls` (for reports and writing).
    pub control_names: Vec<String>,
    /// Weight per control of the blended command.
    pub blend: Vec<T>,
    /// Loop gain: rad of command per unit of the output.
    pub gain: T,
}

/// The file form of one `[[feedback]]` table.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct FileFeedback {
    output: String,
    controls: Vec<String>,
    blend: Option<Vec<f64>>,
    gain: f64,
}

/// Outputs a loop may feed back: the rigid-body states (the lateral ones
/// of a six-DOF model too), the centerbody sensor outputs, the modal
/// displacements and accelerometers `nz(x=..,y=..)`, which the loop
/// declares (the model checks that it has the output when it closes the
/// loop).
fn output_allowed(name: &str) -> bool {
    matches!(
        name,
        "u" | "alpha"
            | "w"
            | "theta"
            | "q"
            | "q_cb"
            | "theta_cb"
            | "beta"
            | "phi"
            | "p"
            | "r"
            | "p_cb"
    ) || super::Accelerometer::parse(name).is_some_and(|a| a.is_ok())
        || name
            .strip_prefix("eta_")
            .or_else(|| name.strip_prefix("q_cb_elastic_"))
            .is_some_and(|n| n.parse::<usize>().is_ok_and(|i| i >= 1))
}

impl FileFeedback {
    /// Resolve control names against the vehicle's `controls`.
    pub(crate) fn build(
        self,
        file: &str,
        l: usize,
        controls: &[String],
    ) -> Result<Feedback<f64>, InputError> {
        let err = |field: &str, message: String| InputError::Field {
            file: file.into(),
            path: format!("feedback[{l}].{field}"),
            message,
        };
        if !output_allowed(&self.output) {
            return Err(err(
                "output",
                format!(
                    "`{}` is not an output a loop can feed back; expected u, alpha (w), theta, q, \
                     q_cb, theta_cb, eta_<i>, q_cb_elastic_<i>, an accelerometer \
                     nz(x=<length>,y=<length>) or, six-DOF, beta, phi, p, r, p_cb",
                    crate::fmt::printable(&self.output, 40)
                ),
            ));
        }
        if self.controls.is_empty() {
            return Err(err("controls", "expected at least one control".into()));
        }
        let mut idx = Vec::with_capacity(self.controls.len());
        for (k, c) in self.controls.iter().enumerate() {
            let Some(j) = controls.iter().position(|n| n == c) else {
                let nearest = controls
                    .iter()
                    .min_by_key(|n| strsim::levenshtein(n, c))
                    .map(|n| format!("; did you mean `{n}`?"))
                    .unwrap_or_default();
                return Err(err(
                    &format!("controls[{k}]"),
                    format!(
                        "no control named `{}` in [[controls]]{nearest}",
                        crate::fmt::printable(c, 40)
                    ),
                ));
            };
            if idx.contains(&j) {
                return Err(err(
                    &format!("controls[{k}]"),
                    format!("control `{c}` given twice"),
                ));
            }
            idx.push(j);
        }
        let blend = self.blend.unwrap_or_else(|| vec![1.0; idx.len()]);
        if blend.len() != idx.len() {
            return Err(err(
                "blend",
                format!(
                    "expected {} weights (one per entry of `controls`), found {}",
                    idx.len(),
                    blend.len()
                ),
            ));
        }
        if let Some(k) = blend.iter().position(|b| !b.is_finite()) {
            return Err(err(
                &format!("blend[{k}]"),
                format!("expected a finite number, found {}", blend[k]),
            ));
        }
        if !self.gain.is_finite() {
            return Err(err(
                "gain",
                format!("expected a finite number, found {}", self.gain),
            ));
        }
        Ok(Feedback {
            output: self.output,
            control_names: self.controls,
            controls: idx,
            blend,
            gain: self.gain,
        })
    }
}
