//! The typed failures of an `[optimize]` section after its field checks
//! (those are [`crate::vehicle::InputError::Field`]): the step that failed
//! and the typed cause, so that a caller can match them. The messages are
//! the ones the section has always printed.

use crate::analysis::AnalysisError;
use crate::optimize::{EvalError, OptimizeError};
use thiserror::Error;

/// The step of an `[optimize]` run that failed (its `Display` is the
/// message prefix).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Step {
    /// The optimizer run itself.
    Solve,
    /// The `feedback_effort` objective over the section's problem.
    FeedbackEffort,
    /// The least-squares residuals of a `gauss-newton` section.
    Residuals,
    /// The outputs at the start design.
    StartDesign,
    /// The outputs at the final design.
    FinalDesign,
    /// Setting the optimized values into the design.
    FinalValues,
    /// The sweep range of the final design's flutter sweep.
    Range,
    /// `[optimize.suppression]`: the flutter-speed output.
    FlutterOutput,
    /// `[optimize.suppression]`: its flutter range.
    FlutterRange,
    /// `[optimize.suppression]`: evaluating the flutter speed.
    FlutterSpeed,
    /// `[optimize.suppression]`: loop margins at a speed (file units).
    LoopMargins { speed: f64 },
    /// `[optimize.suppression]`: the gain-schedule problem over a band.
    ScheduleBand { range: String },
    /// `[optimize.suppression]`: a gain-schedule solve at a speed.
    ScheduleSolve { speed: f64, unit: &'static str },
    /// `[optimize.suppression]`: the gain schedule otherwise.
    Schedule,
}

impl std::fmt::Display for Step {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Step::Solve => f.write_str("optimize"),
            Step::FeedbackEffort => f.write_str("feedback effort"),
            Step::Residuals => f.write_str("residuals"),
            Step::StartDesign => f.write_str("evaluating the start design"),
            Step::FinalDesign => f.write_str("evaluating the final design"),
            Step::FinalValues => f.write_str("the final design"),
            Step::Range => f.write_str("range"),
            Step::FlutterOutput => f.write_str("flutter.speed"),
            Step::FlutterRange => f.write_str("flutter range"),
            Step::FlutterSpeed => f.write_str("flutter speed"),
            Step::LoopMargins { speed } => write!(f, "loop margins at {speed}"),
            Step::ScheduleBand { range } => write!(f, "gain schedule over {range}"),
            Step::ScheduleSolve { speed, unit } => write!(f, "gain schedule at {speed} {unit}"),
            Step::Schedule => f.write_str("gain schedule"),
        }
    }
}

/// A failure of an `[optimize]` section (or of `flexdyn optimize`).
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum OptimizeStudyError {
    #[error("{file}: the study has no [optimize] section (README, \"Optimization studies\")")]
    NoSection { file: String },
    #[error("no [optimize] results")]
    NoResults,
    #[error("derivative check at the start point: {0}")]
    DerivativeCheck(#[source] EvalError),
    /// The optimizer refused the problem (a setup error, never an
    /// iteration: those are the solution's status).
    #[error("{step}: {source}")]
    Optimizer {
        step: Step,
        #[source]
        source: OptimizeError,
    },
    /// An evaluation or problem set-up of the analysis layer failed.
    #[error("{step}: {source}")]
    Analysis {
        step: Step,
        #[source]
        source: AnalysisError,
    },
    #[error("flap layout: the aircraft has no [geometry]")]
    NoGeometry,
    #[error("flap layout chart `{chart}`: {message}")]
    Chart { chart: String, message: String },
}

impl OptimizeStudyError {
    /// `source` at `step`, as the crate's error.
    pub(crate) fn analysis(step: Step) -> impl FnOnce(AnalysisError) -> crate::Error {
        move |source| OptimizeStudyError::Analysis { step, source }.into()
    }
    /// An optimizer setup error at `step`, as the crate's error.
    pub(crate) fn optimizer(step: Step) -> impl FnOnce(OptimizeError) -> crate::Error {
        move |source| OptimizeStudyError::Optimizer { step, source }.into()
    }
}
