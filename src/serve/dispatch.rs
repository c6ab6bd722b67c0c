//! One request in, one response out: op dispatch and the op handlers.

use super::call::{Call, CallSpec, Outcome, SetLayer};
use super::error::{join, ServeError};
use super::limits;
use super::protocol::{
    BatchBody, BatchEntry, BatchReq, Body, EvaluateReq, Evaluated, LoadReq, OutputsReq, ParamEntry,
    Response, SessionReq, Values,
};
use super::root::{Root, RootError};
use super::session::{Session, Sessions};
use crate::evaluate::{output_names, Derivatives};
use crate::model::ModelKind;
use crate::vehicle::{FileFormat, Vehicle};
use rayon::prelude::*;
use serde::de::DeserializeOwned;
use serde_json::Value;

/// The ops, for messages.
pub const OPS: [&str; 6] = [
    "load",
    "evaluate",
    "evaluate_batch",
    "params",
    "outputs",
    "close",
];

/// Deserialize a request's fields; errors name the offending field.
fn fields<T: DeserializeOwned>(rest: Value) -> Result<T, ServeError> {
    serde_path_to_error::deserialize(rest).map_err(|e| {
        let path = e.path().to_string();
        let path = if path == "." { String::new() } else { path };
        let message = e.inner().to_string();
        // `missing field `x`` / `unknown field `x`, expected ...`: the
        // field is the named one, below the path.
        let named = ["missing field `", "unknown field `"]
            .iter()
            .find_map(|p| message.strip_prefix(p))
            .and_then(|r| r.split('`').next())
            .map(|name| {
                if path == name || path.ends_with(&format!(".{name}")) {
                    path.clone()
                } else {
                    join(&path, name)
                }
            });
        let field = named.unwrap_or(path);
        ServeError::bad_request(
            if field.is_empty() {
                message
            } else {
                format!("field `{field}`: {message}")
            },
            field,
        )
    })
}

/// The server state: open sessions and the root directory that `load`
/// paths are resolved against ([`Root`]).
#[derive(Debug)]
pub struct Server {
    sessions: Sessions,
    /// The root, or why the working directory could not be one (then every
    /// `load` by path is answered with that error).
    root: Result<Root, RootError>,
}

impl Default for Server {
    fn default() -> Self {
        Server::new()
    }
}

impl Server {
    /// A server whose root is the working directory.
    pub fn new() -> Self {
        Server {
            sessions: Sessions::default(),
            root: Root::new("."),
        }
    }

    /// A server whose root is `dir` (an existing folder; canonicalized).
    pub fn with_root(dir: impl AsRef<std::path::Path>) -> Result<Self, RootError> {
        Ok(Server {
            sessions: Sessions::default(),
            root: Ok(Root::new(dir)?),
        })
    }

    /// The root directory, or why there is none.
    pub fn root(&self) -> Result<&Root, &RootError> {
        self.root.as_ref()
    }

    /// Open sessions.
    pub fn sessions(&self) -> &Sessions {
        &self.sessions
    }

    /// Answer one parsed request.
    pub fn handle(&mut self, request: Value) -> Response {
        let id = request.get("id").cloned().unwrap_or(Value::Null);
        match self.dispatch(request) {
            Ok(body) => Response { id, ok: true, body },
            Err(error) => Response {
                id,
                ok: false,
                body: Body::Error { error },
            },
        }
    }

    fn dispatch(&mut self, request: Value) -> Result<Body, ServeError> {
        let Value::Object(mut map) = request else {
            return Err(ServeError::new(
                "bad_request",
                "expected a JSON object with an \"op\" field",
                None,
            ));
        };
        map.remove("id");
        let op = match map.remove("op") {
            Some(Value::String(s)) => s,
            Some(other) => {
                return Err(ServeError::bad_request(
                    format!("field `op`: expected a string, found {other}"),
                    "op",
                ))
            }
            None => {
                return Err(ServeError::bad_request(
                    format!("missing field `op` (one of {})", OPS.join(", ")),
                    "op",
                ))
            }
        };
        let rest = Value::Object(map);
        match op.as_str() {
            "load" => self.load(fields(rest)?),
            "evaluate" => self.evaluate(fields(rest)?),
            "evaluate_batch" => self.evaluate_batch(fields(rest)?),
            "params" => self.params(fields(rest)?),
            "outputs" => self.outputs(fields(rest)?),
            "close" => {
                let r: SessionReq = fields(rest)?;
                self.sessions.remove(&r.session)?;
                Ok(Body::Closed { session: r.session })
            }
            other => {
                let nearest = OPS
                    .iter()
                    .min_by_key(|o| strsim::levenshtein(o, other))
                    .filter(|o| strsim::levenshtein(o, other) <= 3);
                let hint = nearest.map_or(String::new(), |n| format!("did you mean `{n}`? "));
                Err(ServeError::new(
                    "unknown_op",
                    format!(
                        "unknown op `{other}`; {hint}expected one of {}",
                        OPS.join(", ")
                    ),
                    Some("op".into()),
                ))
            }
        }
    }

    /// Load `requested` (a path) inside the root; errors name the path
    /// as requested and quote no file contents.
    fn load_path(&self, requested: &str) -> Result<Vehicle<f64>, ServeError> {
        let resolve_error =
            |e: &RootError| ServeError::new(e.kind(), e.to_string(), Some("aircraft".into()));
        let root = self.root.as_ref().map_err(resolve_error)?;
        let real = root.resolve(requested).map_err(|e| resolve_error(&e))?;
        let shown = crate::fmt::printable(requested, 200);
        let text = crate::vehicle::file::read_named(&real, &shown)
            .map_err(|e| ServeError::input(&e, "aircraft", false))?;
        let format = crate::vehicle::file::format_of(std::path::Path::new(requested));
        crate::parse(&shown, &text, format)
            .map_err(|e| ServeError::input(&e.without_source(), "aircraft", false))
    }

    fn load(&mut self, req: LoadReq) -> Result<Body, ServeError> {
        limits::sessions(self.sessions.len())?;
        let (vehicle, source) = match (req.aircraft, req.aircraft_doc) {
            (Some(path), None) => (self.load_path(&path)?, path),
            (None, Some(doc)) => {
                let (text, format) = match doc {
                    Value::String(s) => (s, None),
                    Value::Object(_) => (doc.to_string(), Some(FileFormat::Json)),
                    other => {
                        return Err(ServeError::bad_request(
                            format!(
                                "field `aircraft_doc`: expected an object (the aircraft schema) or a string (TOML or JSON text), found {}",
                                kind_of(&other)
                            ),
                            "aircraft_doc",
                        ))
                    }
                };
                limits::doc(text.len())?;
                (
                    crate::parse("aircraft_doc", &text, format)
                        .map_err(|e| ServeError::input(&e, "aircraft_doc", true))?,
                    "aircraft_doc".to_string(),
                )
            }
            (Some(_), Some(_)) => {
                return Err(ServeError::bad_request(
                    "give either `aircraft` (a path) or `aircraft_doc` (a document), not both",
                    "aircraft_doc",
                ))
            }
            (None, None) => {
                return Err(ServeError::bad_request(
                    "missing field `aircraft` (a file path) or `aircraft_doc` (an inline document)",
                    "aircraft",
                ))
            }
        };
        let params = vehicle.params().into_iter().map(|p| p.name).collect();
        let aircraft = vehicle.name.clone();
        let units = vehicle.units.name();
        let session = self.sessions.insert(Session { source, vehicle });
        Ok(Body::Loaded {
            session,
            aircraft,
            units,
            params,
        })
    }

    fn evaluate(&self, req: EvaluateReq) -> Result<Body, ServeError> {
        let v = &self.sessions.get(&req.session)?.vehicle;
        limits::set(req.set.0.len())?;
        let call = limits::call(
            v,
            &CallSpec {
                outputs: &req.outputs,
                wrt: &req.wrt,
                model: req.model.as_deref(),
                range: req.range.as_deref(),
                step: req.step.as_deref(),
                hessian: req.hessian,
            },
        )?;
        let layers = [SetLayer {
            field: "set".into(),
            values: &req.set.0,
        }];
        let design = call.design(v, &layers)?;
        let outcome = call.run(&design)?;
        Ok(Body::Evaluated(Evaluated {
            model: call.request.model.name(),
            units: v.units.name(),
            speed: outcome.speed,
            density: outcome.density,
            outputs: call.output_names(),
            wrt: call.wrt.clone(),
            values: values(&call, &outcome, req.partial)?,
        }))
    }

    fn evaluate_batch(&self, req: BatchReq) -> Result<Body, ServeError> {
        let v = &self.sessions.get(&req.session)?.vehicle;
        limits::batch(req.set.0.len(), req.designs.iter().map(|d| d.0.len()))?;
        let call = limits::call(
            v,
            &CallSpec {
                outputs: &req.outputs,
                wrt: &req.wrt,
                model: req.model.as_deref(),
                range: req.range.as_deref(),
                step: req.step.as_deref(),
                hessian: req.hessian,
            },
        )?;
        let common = SetLayer {
            field: "set".into(),
            values: &req.set.0,
        };
        call.design(v, std::slice::from_ref(&common))?;
        let results = batch(&call, v, &req.set.0, &req.designs, req.partial);
        Ok(Body::Batch {
            model: call.request.model.name(),
            units: v.units.name(),
            outputs: call.output_names(),
            wrt: call.wrt.clone(),
            results,
        })
    }

    fn params(&self, req: SessionReq) -> Result<Body, ServeError> {
        let v = &self.sessions.get(&req.session)?.vehicle;
        Ok(Body::Params {
            session: req.session,
            params: v
                .params()
                .into_iter()
                .map(|p| ParamEntry {
                    name: p.name,
                    value: p.value,
                    unit: p.unit,
                })
                .collect(),
        })
    }

    fn outputs(&self, req: OutputsReq) -> Result<Body, ServeError> {
        let v = &self.sessions.get(&req.session)?.vehicle;
        let kind = match req.model.as_deref() {
            None => ModelKind::Elastic,
            Some(m) => m
                .parse::<ModelKind>()
                .map_err(|e| ServeError::model_kind(&e, "model"))?,
        };
        let m = crate::model::assemble(v, kind)
            .map_err(|e| ServeError::new("model", e.to_string(), None))?;
        let outputs = output_names(v, kind).map_err(|e| ServeError::analysis(&e, None))?;
        Ok(Body::Outputs {
            session: req.session,
            model: kind.name(),
            outputs,
            patterns: crate::evaluate::output::SYNTAX
                .iter()
                .map(|s| s.pattern)
                .collect(),
            states: m.states,
            inputs: m.inputs,
            model_outputs: m.outputs,
        })
    }
}

fn kind_of(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

/// The `values` part of an answer: strict (the first failing output's
/// error fails the design) or partial (`null` and an error per failed
/// output).
pub fn values(call: &Call, outcome: &Outcome, partial: bool) -> Result<Values, ServeError> {
    if !partial {
        outcome.strict()?;
    }
    let d = call.request.derivatives;
    let ok = |i: usize| outcome.entries[i].as_ref().ok();
    let n = outcome.entries.len();
    Ok(Values {
        values: (0..n).map(|i| ok(i).map(|o| o.value)).collect(),
        jacobian: (d != Derivatives::None)
            .then(|| (0..n).map(|i| ok(i).map(|o| o.gradient.clone())).collect()),
        hessian: (d == Derivatives::Hessian).then(|| {
            (0..n)
                .map(|i| {
                    ok(i).and_then(|o| o.hessian.as_ref()).map(|h| {
                        (0..h.nrows())
                            .map(|r| h.row(r).iter().copied().collect())
                            .collect()
                    })
                })
                .collect()
        }),
        errors: partial.then(|| {
            outcome
                .entries
                .iter()
                .map(|e| e.as_ref().err().cloned())
                .collect()
        }),
    })
}

/// Evaluate designs in parallel (rayon), in order: each design is the
/// common `set`, then its own values.
pub fn batch(
    call: &Call,
    v: &Vehicle<f64>,
    common: &[(String, f64)],
    designs: &[super::protocol::SetMap],
    partial: bool,
) -> Vec<BatchEntry> {
    designs
        .par_iter()
        .enumerate()
        .map(|(k, d)| {
            let layers = [
                SetLayer {
                    field: "set".into(),
                    values: common,
                },
                SetLayer {
                    field: format!("designs[{k}]"),
                    values: &d.0,
                },
            ];
            let answer = call.design(v, &layers).and_then(|design| {
                let outcome = call.run(&design)?;
                Ok((
                    outcome.speed,
                    outcome.density,
                    values(call, &outcome, partial)?,
                ))
            });
            match answer {
                Ok((speed, density, values)) => BatchEntry {
                    ok: true,
                    body: BatchBody::Values {
                        speed,
                        density,
                        values,
                    },
                },
                Err(error) => BatchEntry {
                    ok: false,
                    body: BatchBody::Error { error },
                },
            }
        })
        .collect()
}
