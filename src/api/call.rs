//! One evaluation call as the façade, the server and the Python package make it: the
//! caller's strings checked field by field, a [`Design`] built from `wrt`
//! and `set`, and [`evaluate`] run, every failure a [`CallError`] that
//! names the request field (`outputs[1]`, `wrt[0]`, `set.mass.iyy`).

use super::error::{join, CallError};
use crate::evaluate::{
    evaluate, parse_speed, Derivatives, Design, Output, OutputValue, Request, SpeedRange,
};
use crate::model::ModelKind;
use crate::vehicle::{file::validate, Vehicle};

/// What a caller asks for, as written (strings, checked by [`Call::new`]).
#[derive(Debug, Clone, Default)]
pub struct CallSpec<'a> {
    pub outputs: &'a [String],
    pub wrt: &'a [String],
    /// `rigid`, `elastic` (default) or `sea`.
    pub model: Option<&'a str>,
    /// Speed range for crossing and KS outputs (`30kt..150kt`).
    pub range: Option<&'a str>,
    /// Sweep step (`0.5kt`; default 0.5 kt).
    pub step: Option<&'a str>,
    pub hessian: bool,
}

/// A checked call: outputs parsed, model, range and `wrt` names known.
#[derive(Debug, Clone)]
pub struct Call {
    pub wrt: Vec<String>,
    pub request: Request,
}

/// Parameter values to apply, in order, with the request field they came
/// from (`set`, `designs[3]`).
pub struct SetLayer<'a> {
    pub field: String,
    pub values: &'a [(String, f64)],
}

/// The result of one call at one design: per output a value (with
/// gradient and Hessian as asked) or the error of that output.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct Outcome {
    /// Flight speed and density of the evaluated model (file units).
    pub speed: f64,
    pub density: f64,
    pub entries: Vec<Result<OutputValue, CallError>>,
}

impl Outcome {
    /// All outputs, or the first failing output's error (the strict rule
    /// of `evaluate`: an optimizer gets a complete answer or an error).
    pub fn strict(&self) -> Result<Vec<&OutputValue>, CallError> {
        self.entries
            .iter()
            .map(|e| e.as_ref().map_err(Clone::clone))
            .collect()
    }
}

impl Call {
    /// Check `spec` against the vehicle `v` (its units and registry).
    pub fn new(v: &Vehicle<f64>, spec: &CallSpec) -> Result<Call, CallError> {
        if spec.outputs.is_empty() {
            return Err(CallError::bad_request(
                "give at least one output, e.g. [\"short_period.zeta\"]",
                "outputs",
            ));
        }
        let outputs = spec
            .outputs
            .iter()
            .enumerate()
            .map(|(i, s)| {
                s.parse::<Output>()
                    .map_err(|e| CallError::analysis(&e, Some(format!("outputs[{i}]"))))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let model = match spec.model {
            None => ModelKind::Elastic,
            Some(m) => m
                .parse::<ModelKind>()
                .map_err(|e| CallError::model_kind(&e, "model"))?,
        };
        let range = spec
            .range
            .map(|r| SpeedRange::parse(r, v.units))
            .transpose()
            .map_err(|e| CallError::analysis(&e, Some("range".into())))?;
        if range.is_none() {
            if let Some(o) = outputs.iter().find(|o| o.needs_range()) {
                return Err(CallError::new(
                    "invalid_argument",
                    format!("output `{o}` needs a speed range, e.g. \"range\": \"30kt..150kt\""),
                    Some("range".into()),
                ));
            }
        }
        let step = match spec.step {
            None => None,
            Some(s) => {
                let x = parse_speed(s, v.units)
                    .map_err(|e| CallError::analysis(&e, Some("step".into())))?;
                if x <= 0.0 {
                    return Err(CallError::new(
                        "invalid_argument",
                        format!("step `{s}`: expected a positive speed step"),
                        Some("step".into()),
                    ));
                }
                Some(x)
            }
        };
        let probe = Design::new(v.clone());
        for (i, name) in spec.wrt.iter().enumerate() {
            probe
                .registry_index(name)
                .map_err(|e| CallError::analysis(&e, Some(format!("wrt[{i}]"))))?;
            if spec.wrt[..i].contains(name) {
                return Err(CallError::new(
                    "invalid_argument",
                    format!("`{name}` appears twice in wrt"),
                    Some(format!("wrt[{i}]")),
                ));
            }
        }
        if spec.hessian && spec.wrt.is_empty() {
            return Err(CallError::new(
                "invalid_argument",
                "second derivatives need variables: give wrt",
                Some("hessian".into()),
            ));
        }
        let mut request = Request::new(model, outputs);
        request.range = range;
        request.step = step;
        request.derivatives = match (spec.hessian, spec.wrt.is_empty()) {
            (true, _) => Derivatives::Hessian,
            (false, false) => Derivatives::Jacobian,
            (false, true) => Derivatives::None,
        };
        Ok(Call {
            wrt: spec.wrt.to_vec(),
            request,
        })
    }

    /// The design at `base` with the `wrt` variables and the `set` layers
    /// applied in order; the changed vehicle is validated again (positive
    /// mass, damping in [0, 1), ...).
    pub fn design(&self, base: &Vehicle<f64>, layers: &[SetLayer]) -> Result<Design, CallError> {
        let mut d = Design::with_variables(base.clone(), &self.wrt)
            .map_err(|e| CallError::analysis(&e, Some("wrt".into())))?;
        for layer in layers {
            for (name, value) in layer.values {
                d.set(name, *value)
                    .map_err(|e| CallError::analysis(&e, Some(join(&layer.field, name))))?;
            }
        }
        if let Err((path, message)) = validate(d.vehicle()) {
            let field = layers
                .iter()
                .rev()
                .find(|l| l.values.iter().any(|(n, _)| *n == path))
                .map_or_else(|| path.clone(), |l| join(&l.field, &path));
            return Err(CallError::new(
                "invalid_argument",
                format!("parameter `{path}`: {message}"),
                Some(field),
            ));
        }
        Ok(d)
    }

    /// Evaluate at `design`. The outer error is for a design whose model
    /// cannot be built or decomposed; per-output errors name `outputs[i]`.
    pub fn run(&self, design: &Design) -> Result<Outcome, CallError> {
        let e = evaluate(design, &self.request).map_err(|e| CallError::analysis(&e, None))?;
        let entries = e
            .results
            .into_iter()
            .enumerate()
            .map(|(i, r)| match r {
                Ok(mut out) => {
                    // Second derivatives "where they exist": a non-finite
                    // entry means they do not.
                    if out
                        .hessian
                        .as_ref()
                        .is_some_and(|h| h.iter().any(|x| !x.is_finite()))
                    {
                        out.hessian = None;
                    }
                    Ok(out)
                }
                Err(err) => Err(CallError::analysis(&err, Some(format!("outputs[{i}]")))),
            })
            .collect();
        Ok(Outcome {
            speed: e.speed,
            density: e.density,
            entries,
        })
    }

    /// Number of outputs.
    pub fn n_outputs(&self) -> usize {
        self.request.outputs.len()
    }

    /// Canonical output names.
    pub fn output_names(&self) -> Vec<String> {
        self.request.outputs.iter().map(|o| o.to_string()).collect()
    }
}
