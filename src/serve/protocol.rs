//! Request and response types of the JSON-lines protocol (README "Using
//! flexdyn from Python" has the contract and a transcript).
//!
//! A request is one JSON object per line with `id` (any JSON value, echoed
//! back; `null` when missing) and `op`; the other fields depend on `op`
//! and unknown fields are errors (a misspelt `wrt` must not be ignored).

use super::error::ServeError;
use serde::de::{Deserializer, MapAccess, Visitor};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::fmt;

/// Parameter values by registry name, in the order written.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SetMap(pub Vec<(String, f64)>);

impl<'de> Deserialize<'de> for SetMap {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = SetMap;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("an object of parameter names and numbers, e.g. {\"mass.iyy\": 0.9}")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<SetMap, A::Error> {
                let mut out = Vec::new();
                while let Some((k, v)) = map.next_entry::<String, f64>()? {
                    out.push((k, v));
                }
                Ok(SetMap(out))
            }
        }
        d.deserialize_map(V)
    }
}

/// `load`: an aircraft file path (inside the server's root directory,
/// relative to it or absolute: [`super::Root`]) or an inline document (a
/// JSON object in the aircraft schema, or TOML/JSON text as a string, at
/// most [`super::limits::DOC_LIMIT`]).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadReq {
    pub aircraft: Option<String>,
    pub aircraft_doc: Option<Value>,
}

/// `params`, `close`: one session.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SessionReq {
    pub session: String,
}

/// `outputs`: the output names valid for a session's model.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputsReq {
    pub session: String,
    pub model: Option<String>,
}

/// `evaluate`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EvaluateReq {
    pub session: String,
    #[serde(default)]
    pub set: SetMap,
    pub outputs: Vec<String>,
    #[serde(default)]
    pub wrt: Vec<String>,
    pub model: Option<String>,
    pub range: Option<String>,
    pub step: Option<String>,
    #[serde(default)]
    pub hessian: bool,
    /// Answer per output (`null` values and an `errors` array) instead of
    /// failing the request when one output fails.
    #[serde(default)]
    pub partial: bool,
}

/// `evaluate_batch`: `set` applies to every design, then the design's own
/// values.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BatchReq {
    pub session: String,
    pub designs: Vec<SetMap>,
    #[serde(default)]
    pub set: SetMap,
    pub outputs: Vec<String>,
    #[serde(default)]
    pub wrt: Vec<String>,
    pub model: Option<String>,
    pub range: Option<String>,
    pub step: Option<String>,
    #[serde(default)]
    pub hessian: bool,
    #[serde(default)]
    pub partial: bool,
}

/// One response line.
#[derive(Debug, Serialize)]
pub struct Response {
    pub id: Value,
    pub ok: bool,
    #[serde(flatten)]
    pub body: Body,
}

/// The op-specific part of a response.
#[derive(Debug, Serialize)]
#[serde(untagged)]
pub enum Body {
    Error {
        error: ServeError,
    },
    Loaded {
        session: String,
        aircraft: String,
        units: &'static str,
        params: Vec<String>,
    },
    Evaluated(Evaluated),
    Batch {
        model: &'static str,
        units: &'static str,
        outputs: Vec<String>,
        wrt: Vec<String>,
        results: Vec<BatchEntry>,
    },
    Params {
        session: String,
        params: Vec<ParamEntry>,
    },
    Outputs {
        session: String,
        model: &'static str,
        outputs: Vec<String>,
        patterns: Vec<&'static str>,
        states: Vec<String>,
        inputs: Vec<String>,
        model_outputs: Vec<String>,
    },
    Closed {
        session: String,
    },
}

/// Values and derivatives of one design (`null` entries only in partial
/// mode, for the outputs that failed).
#[derive(Debug, Serialize)]
pub struct Values {
    pub values: Vec<Option<f64>>,
    /// Rows = outputs, columns = `wrt` (absent without `wrt`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub jacobian: Option<Vec<Option<Vec<f64>>>>,
    /// Per output a `wrt x wrt` matrix, `null` where second derivatives do
    /// not exist (crossings, KS, zeros); only with `"hessian": true`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hessian: Option<Vec<Option<Vec<Vec<f64>>>>>,
    /// Partial mode only: per output `null` or its error.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub errors: Option<Vec<Option<ServeError>>>,
}

/// The answer to `evaluate`.
#[derive(Debug, Serialize)]
pub struct Evaluated {
    pub model: &'static str,
    pub units: &'static str,
    /// Flight speed and density of the model (file units).
    pub speed: f64,
    pub density: f64,
    pub outputs: Vec<String>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub wrt: Vec<String>,
    #[serde(flatten)]
    pub values: Values,
}

/// One design of a batch: its evaluation or its error.
#[derive(Debug, Serialize)]
pub struct BatchEntry {
    pub ok: bool,
    #[serde(flatten)]
    pub body: BatchBody,
}

#[derive(Debug, Serialize)]
#[serde(untagged)]
pub enum BatchBody {
    Error {
        error: ServeError,
    },
    Values {
        speed: f64,
        density: f64,
        #[serde(flatten)]
        values: Values,
    },
}

/// A registry parameter with its current value and unit.
#[derive(Debug, Serialize)]
pub struct ParamEntry {
    pub name: String,
    pub value: f64,
    pub unit: String,
}
