//! The one way in: load an aircraft, list and set its parameters, evaluate
//! outputs with values and exact derivatives over chosen parameters, sweep
//! for flutter, run a study or its optimization. The command line, the
//! JSON-lines server ([`crate::serve`]) and the Python extension are
//! adapters over this module (none imports another); the layers below it
//! ([`crate::evaluate`], [`crate::analysis`], [`crate::optimize`], ...) stay
//! public for work the façade does not cover.
//!
//! ```
//! use flexdyn::{Aircraft, Query};
//! let mut ac = Aircraft::load("studies/maewing1.toml")?;
//! assert!(ac.parameters().iter().any(|p| p.name == "rigid.CM_q"));
//! // the short period's damping and the flutter speed, with their exact
//! // gradients in two parameters
//! let q = Query::new(["short_period.zeta", "flutter.speed"])
//!     .wrt(["rigid.CM_q", "modes[0].frequency_hz"])
//!     .range("30kt..200kt");
//! let out = ac.evaluate(&q)?;
//! let zeta = out.value(0)?;
//! assert!((zeta.value - 0.68).abs() < 0.05); // paper Table 5: [13.94, 0.68]
//! assert_eq!(zeta.gradient.len(), 2);
//! // a stiffer first mode: the changed aircraft evaluates the same way
//! ac.set("modes[0].frequency_hz", 7.0)?;
//! assert!(ac.evaluate(&q)?.value(1)?.value > out.value(1)?.value);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod call;
pub mod error;
pub mod limits;

pub use call::{Call, CallSpec, Outcome, SetLayer};
pub use error::CallError;

use crate::evaluate::{Design, OutputValue};
use crate::study::flutter::{FlutterDoc, SpeedUnit};
use crate::study::{LoadedStudy, StudyResults};
use crate::vehicle::{FileFormat, Param, Vehicle};
use crate::Error;
use std::path::Path;

/// An aircraft: a validated, complete vehicle (tables derived from the
/// geometry when its file asks for that) at its file's flight condition.
#[derive(Debug, Clone)]
pub struct Aircraft {
    vehicle: Vehicle<f64>,
}

impl Aircraft {
    /// Read an aircraft file (TOML or JSON; [`crate::load`]).
    pub fn load(path: impl AsRef<Path>) -> Result<Self, Error> {
        Ok(Aircraft {
            vehicle: crate::load(path)?,
        })
    }

    /// An aircraft from file text; `name` names it in errors, `format`
    /// `None` tries TOML then JSON ([`crate::parse`]).
    pub fn parse(name: &str, text: &str, format: Option<FileFormat>) -> Result<Self, Error> {
        Ok(Aircraft {
            vehicle: crate::parse(name, text, format)?,
        })
    }

    /// An aircraft from a vehicle built in code (validated as a file is).
    pub fn from_vehicle(vehicle: Vehicle<f64>) -> Result<Self, CallError> {
        check(&vehicle, "")?;
        Ok(Aircraft { vehicle })
    }

    pub fn vehicle(&self) -> &Vehicle<f64> {
        &self.vehicle
    }

    pub fn into_vehicle(self) -> Vehicle<f64> {
        self.vehicle
    }

    /// Every parameter by its registry name (`rigid.CM_q`,
    /// `modes[0].frequency_hz`, `flight.speed`), value and unit: the names
    /// `wrt` and [`Aircraft::set`] take.
    pub fn parameters(&self) -> Vec<Param> {
        self.vehicle.params()
    }

    /// Set one parameter by its registry name; the changed aircraft is
    /// validated again (positive mass, damping in [0, 1), ...) and left
    /// unchanged when it is not valid.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), CallError> {
        let mut d = Design::new(self.vehicle.clone());
        d.set(name, value)
            .map_err(|e| CallError::analysis(&e, Some(name.to_string())))?;
        check(d.vehicle(), name)?;
        self.vehicle = d.vehicle().clone();
        Ok(())
    }

    /// Evaluate `query`'s outputs (with their gradients, and Hessians when
    /// asked, in the `wrt` parameters): each output its value or its own
    /// error.
    pub fn evaluate(&self, query: &Query) -> Result<Evaluated, CallError> {
        let call = Call::new(&self.vehicle, &query.spec())?;
        let design = call.design(&self.vehicle, &[])?;
        Ok(Evaluated {
            names: call.output_names(),
            wrt: call.wrt.clone(),
            outcome: call.run(&design)?,
        })
    }

    /// The velocity root locus of the elastic and SEA models from `from`
    /// to `to` every `step` (in `unit`), with the flutter and divergence
    /// crossings and the rigid short period (the `flexdyn flutter`
    /// document).
    pub fn flutter(
        &self,
        (from, to, step): (f64, f64, f64),
        unit: SpeedUnit,
    ) -> Result<FlutterDoc, Error> {
        crate::study::flutter::flutter_doc(&self.vehicle, from, to, step, unit, &mut |_, _| {})
    }
}

/// `v` valid, or the error naming `field` (`""` for the whole vehicle).
fn check(v: &Vehicle<f64>, field: &str) -> Result<(), CallError> {
    crate::vehicle::file::validate(v).map_err(|(path, message)| {
        CallError::new(
            "invalid_argument",
            format!("parameter `{path}`: {message}"),
            Some(if field.is_empty() { path } else { field.into() }),
        )
    })
}

/// What to evaluate: output names in the output grammar
/// ([`crate::evaluate::Output`]: `short_period.zeta`, `flutter.speed`,
/// `residue(q_cb,delta_1,aeroelastic_1)`, `A[q,alpha]`, ...), the
/// parameters to differentiate in, the model and the speed range.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Query {
    outputs: Vec<String>,
    wrt: Vec<String>,
    model: Option<String>,
    range: Option<String>,
    step: Option<String>,
    hessian: bool,
}

impl Query {
    pub fn new<S: Into<String>>(outputs: impl IntoIterator<Item = S>) -> Self {
        Query {
            outputs: outputs.into_iter().map(Into::into).collect(),
            ..Query::default()
        }
    }
    /// Differentiate in these parameters (registry names).
    pub fn wrt<S: Into<String>>(mut self, names: impl IntoIterator<Item = S>) -> Self {
        self.wrt = names.into_iter().map(Into::into).collect();
        self
    }
    /// `rigid`, `elastic` (the default) or `sea`.
    pub fn model(mut self, kind: impl Into<String>) -> Self {
        self.model = Some(kind.into());
        self
    }
    /// The speed range of crossing and KS outputs (`30kt..150kt`).
    pub fn range(mut self, range: impl Into<String>) -> Self {
        self.range = Some(range.into());
        self
    }
    /// The sweep step (`0.5kt`, the default).
    pub fn step(mut self, step: impl Into<String>) -> Self {
        self.step = Some(step.into());
        self
    }
    /// Second derivatives too (needs `wrt`).
    pub fn hessian(mut self, yes: bool) -> Self {
        self.hessian = yes;
        self
    }
    /// The call as the server and the Python package spell it.
    pub fn spec(&self) -> CallSpec<'_> {
        CallSpec {
            outputs: &self.outputs,
            wrt: &self.wrt,
            model: self.model.as_deref(),
            range: self.range.as_deref(),
            step: self.step.as_deref(),
            hessian: self.hessian,
        }
    }
}

/// The answer to a [`Query`]: per output its value (gradient, Hessian) or
/// its error, with the flight condition it was evaluated at.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct Evaluated {
    /// Canonical output names, in query order.
    pub names: Vec<String>,
    /// The parameters the gradients are in, in order.
    pub wrt: Vec<String>,
    pub outcome: Outcome,
}

impl Evaluated {
    /// Output `i`, or its error.
    pub fn value(&self, i: usize) -> Result<&OutputValue, CallError> {
        match self.outcome.entries.get(i) {
            Some(Ok(v)) => Ok(v),
            Some(Err(e)) => Err(e.clone()),
            None => Err(CallError::new(
                "invalid_argument",
                format!("no output {i}: the query has {}", self.names.len()),
                None,
            )),
        }
    }
    /// All outputs, or the first failing output's error.
    pub fn values(&self) -> Result<Vec<&OutputValue>, CallError> {
        self.outcome.strict()
    }
}

/// A study file with its aircraft, checked ([`crate::study::load`]).
#[derive(Debug, Clone)]
pub struct Study {
    loaded: LoadedStudy,
}

/// A study's results document and Markdown report.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct StudyOutcome {
    pub results: StudyResults,
    pub report: String,
}

impl Study {
    pub fn load(path: impl AsRef<Path>) -> Result<Self, Error> {
        Ok(Study {
            loaded: crate::study::load(path)?,
        })
    }

    /// The study as parsed, with its path and aircraft.
    pub fn loaded(&self) -> &LoadedStudy {
        &self.loaded
    }

    /// Run every section (`flexdyn run`).
    pub fn run(&self) -> Result<StudyOutcome, Error> {
        let (results, report) = crate::study::run(&self.loaded)?;
        Ok(StudyOutcome { results, report })
    }

    /// Run only the `[optimize]` section (`flexdyn optimize`), with its
    /// checkpoint and observers.
    pub fn optimize(
        &self,
        options: crate::study::optimize::RunOptions,
    ) -> Result<StudyOutcome, Error> {
        let (results, report) = crate::study::optimize::optimize_study(&self.loaded, options)?;
        Ok(StudyOutcome { results, report })
    }
}

impl StudyOutcome {
    /// Write `report.md`, `results.json` and the charts and tables into
    /// `dir`, atomically ([`crate::study::write_outputs`]).
    pub fn write(&self, dir: &Path) -> Result<(), Error> {
        crate::study::write_outputs(dir, &self.results, &self.report)
    }
}
