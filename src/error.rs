//! The crate-wide error type: every failure a user can meet, typed.

use thiserror::Error;

/// Any flexdyn error. Each variant's message says what was wrong and where.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum Error {
    #[error(transparent)]
    Input(#[from] crate::vehicle::InputError),
    #[error(transparent)]
    Model(#[from] crate::model::ModelError),
    #[error("aero: {0}")]
    Aero(#[from] crate::aero::AeroError),
    #[error("eigenanalysis failed: {0}")]
    Linalg(#[from] crate::linalg::LinalgError),
    #[error(transparent)]
    Flutter(#[from] crate::analysis::flutter::FlutterError),
    #[error(transparent)]
    Response(#[from] crate::analysis::response::ResponseError),
    #[error("trim: {0}")]
    Trim(#[from] crate::trim::TrimError),
    #[error(transparent)]
    Blend(#[from] crate::trim::blend::BlendError),
    #[error(transparent)]
    Analysis(#[from] crate::analysis::AnalysisError),
    /// A checked call of the façade (an unknown output, parameter or
    /// model, an invalid setting), naming the field.
    #[error(transparent)]
    Call(#[from] crate::api::CallError),
    #[error(transparent)]
    Study(#[from] crate::study::StudyError),
    #[error(transparent)]
    SpeedUnit(#[from] crate::vehicle::units::UnknownSpeedUnit),
    /// Command-line usage (an option's value out of its domain).
    #[error("{0}")]
    Usage(String),
    /// A result that is not a number: nothing was printed or written.
    #[error(transparent)]
    NonFinite(#[from] crate::finite::NonFiniteResult),
    /// An error inside a study section: names the study file and section
    /// (`studies/x.toml [[response]] #2: ...`).
    #[error("{context}: {source}")]
    Context {
        context: String,
        #[source]
        source: Box<Error>,
    },
    #[error("{path}: cannot write: {message}")]
    Write { path: String, message: String },
    /// An optimizer setup error (bad problem, start point or settings).
    #[error(transparent)]
    Optimize(#[from] crate::optimize::OptimizeError),
    /// A failure of an `[optimize]` study section after its field checks.
    #[error(transparent)]
    OptimizeStudy(#[from] crate::study::optimize::OptimizeStudyError),
}

/// Write `contents` to `path`; an I/O failure is [`Error::Write`] naming
/// the file.
pub fn write_file(path: &std::path::Path, contents: impl AsRef<[u8]>) -> Result<(), Error> {
    std::fs::write(path, contents).map_err(|e| Error::Write {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

impl Error {
    pub fn usage(msg: impl Into<String>) -> Self {
        Error::Usage(msg.into())
    }
    /// This error inside `context` (e.g. a study file and section).
    pub fn context(self, context: impl Into<String>) -> Self {
        Error::Context {
            context: context.into(),
            source: Box::new(self),
        }
    }
}
