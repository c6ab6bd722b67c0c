//! The error a caller of the façade gets (and the server and the Python
//! package pass on): a stable machine word (`kind`), a message that says
//! what was wrong, and the request field it concerns.

use crate::analysis::AnalysisError;
use crate::vehicle::InputError;
use serde::Serialize;

/// An error of one checked call (`{"kind", "message", "field"}` in the
/// server's answers; `flexdyn.FlexdynError` in Python).
///
/// `kind` is one of the [`AnalysisError::kind`] words (`unknown_name`,
/// `bad_output`, `invalid_argument`, `no_derivative`, `unavailable`,
/// `non_finite`, `model`, `linalg`, `flutter`) or a protocol word:
/// `parse` (the line is not JSON), `bad_request` (a missing field, a field
/// of the wrong type, an unknown field), `unknown_op`, `unknown_session`,
/// `input` (an aircraft file or document that does not load),
/// `outside_root` (a `load` path outside the server's root), `internal`
/// (a bug: the server caught a panic; please report it).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct CallError {
    pub kind: String,
    pub message: String,
    /// Path of the offending request field (`outputs[1]`, `set.mass.iyy`,
    /// `designs[2].modes[0].frequency_hz`, `wrt[0]`), when there is one.
    pub field: Option<String>,
}

impl std::fmt::Display for CallError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for CallError {}

impl CallError {
    pub fn new(kind: &str, message: impl Into<String>, field: Option<String>) -> Self {
        CallError {
            kind: kind.to_string(),
            message: message.into(),
            field,
        }
    }

    /// A malformed request (missing or mistyped field).
    pub fn bad_request(message: impl Into<String>, field: impl Into<String>) -> Self {
        CallError::new("bad_request", message, Some(field.into()))
    }

    /// An unknown model kind in `field`.
    pub fn model_kind(e: &crate::model::ModelError, field: &str) -> Self {
        CallError::new("unknown_name", e.to_string(), Some(field.to_string()))
    }

    /// An analysis error about `field`.
    pub fn analysis(e: &AnalysisError, field: Option<String>) -> Self {
        CallError::new(e.kind(), e.to_string(), field)
    }

    /// An aircraft file or document that does not load; `field` is the
    /// request field that carried it (`aircraft` or `aircraft_doc`), to
    /// which the document's own field path is appended for inline
    /// documents.
    pub fn input(e: &InputError, field: &str, inline: bool) -> Self {
        let path = match e {
            InputError::UnknownKey { path, .. } | InputError::Field { path, .. }
                if inline && !path.is_empty() =>
            {
                format!("{field}.{path}")
            }
            _ => field.to_string(),
        };
        CallError::new("input", e.to_string(), Some(path))
    }
}

/// `parent.child` (or `child` at the top level).
pub fn join(parent: &str, child: &str) -> String {
    if parent.is_empty() {
        child.to_string()
    } else {
        format!("{parent}.{child}")
    }
}
