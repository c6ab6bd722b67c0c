//! Errors of the analysis layer: unknown names, invalid arguments, and
//! quantities that do not exist (or have no derivative) at a design.

use crate::analysis::flutter::FlutterError;
use crate::analysis::response::ResponseError;
use crate::linalg::LinalgError;
use crate::model::ModelError;
use thiserror::Error;

/// Why an analysis or one evaluation output failed.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum AnalysisError {
    /// A name that the model or the registry does not know, with the valid
    /// choices (or the nearest one) in `expected`.
    #[error("unknown {what} `{name}`; {expected}")]
    UnknownName {
        what: &'static str,
        name: String,
        expected: String,
    },
    /// An output string that does not parse.
    #[error("output `{text}`: {reason}")]
    BadOutput { text: String, reason: String },
    /// An argument out of its domain (a speed range, a KS setting, ...).
    #[error("{0}")]
    InvalidArgument(String),
    /// The quantity exists but has no derivative here (a repeated or
    /// ill-conditioned eigenvalue, a zero at the origin, second
    /// derivatives of a crossing speed).
    #[error("output `{output}`: no derivative: {reason}")]
    NoDerivative { output: String, reason: String },
    /// The quantity does not exist at this design (no flutter in range, a
    /// singular state matrix for a DC gain).
    #[error("output `{output}`: {reason}")]
    Unavailable { output: String, reason: String },
    /// A value that is not a finite number.
    #[error("output `{output}` is not finite ({value}): {reason}")]
    NonFinite {
        output: String,
        value: f64,
        reason: String,
    },
    #[error(transparent)]
    Model(#[from] ModelError),
    #[error("eigenanalysis failed: {0}")]
    Linalg(#[from] LinalgError),
    #[error(transparent)]
    Flutter(#[from] FlutterError),
    /// An output or input name the state-space model does not have; the
    /// message lists the valid names.
    #[error("{message}")]
    UnknownSignal {
        /// `output` or `input`.
        what: &'static str,
        name: String,
        message: String,
    },
    /// A time or frequency response that cannot be computed.
    #[error(transparent)]
    Response(#[from] ResponseError),
}

impl AnalysisError {
    /// The error's kind as a short stable word, for machine-readable
    /// reports (`unknown_name`, `bad_output`, ...).
    pub fn kind(&self) -> &'static str {
        match self {
            AnalysisError::UnknownName { .. } => "unknown_name",
            AnalysisError::BadOutput { .. } => "bad_output",
            AnalysisError::InvalidArgument(_) => "invalid_argument",
            AnalysisError::NoDerivative { .. } => "no_derivative",
            AnalysisError::Unavailable { .. } => "unavailable",
            AnalysisError::NonFinite { .. } => "non_finite",
            AnalysisError::Model(_) => "model",
            AnalysisError::Linalg(_) => "linalg",
            AnalysisError::Flutter(_) => "flutter",
            AnalysisError::UnknownSignal { .. } => "unknown_name",
            AnalysisError::Response(_) => "response",
        }
    }
}
