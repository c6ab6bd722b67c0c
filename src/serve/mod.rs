//! The evaluation server: a JSON-lines protocol (one request per line, one
//! response per line, in order) over any reader and writer; `flexdyn
//! serve` runs it on stdin/stdout.
//!
//! ```
//! use flexdyn::serve::Server;
//! let mut s = Server::new();
//! let r = s.handle_line(r#"{"id": 1, "op": "load", "aircraft": "studies/maewing2.toml"}"#);
//! assert!(r.starts_with(r#"{"id":1,"ok":true,"session":"s1""#), "{r}");
//! let r = s.handle_line(r#"{"id": 2, "op": "evaluate", "session": "s1",
//!     "outputs": ["short_period.zeta"], "wrt": ["mass.iyy"]}"#);
//! let doc: serde_json::Value = serde_json::from_str(&r)?;
//! assert_eq!(doc["ok"], true);
//! assert_eq!(doc["jacobian"][0].as_array().map(Vec::len), Some(1));
//! let r = s.handle_line("not json");
//! assert!(r.starts_with(r#"{"id":null,"ok":false,"error":{"kind":"parse""#), "{r}");
//! # Ok::<(), serde_json::Error>(())
//! ```
//!
//! Ops: `load` (`aircraft` path or inline `aircraft_doc`), `evaluate`,
//! `evaluate_batch` (rayon, answers in design order), `params`, `outputs`,
//! `close`. Every failure is answered `{"id", "ok": false, "error":
//! {"kind", "message", "field"}}` ([`ServeError`]) and the server goes on:
//! it ends only at the end of its input (or when its output is closed).
//!
//! Failed outputs: by default an `evaluate` fails as a whole when any
//! requested output fails (an optimizer gets complete values and a complete
//! Jacobian, or an error naming `outputs[i]`); with `"partial": true` it
//! answers `null` for the failed outputs and an `errors` array aligned with
//! `outputs`. In `evaluate_batch`, whatever belongs to one design (its
//! parameter names and values, its evaluation) is answered in that design's
//! entry of `results`; whatever is common (session, outputs, wrt, model,
//! range, the common `set`) fails the request.

pub mod dispatch;
pub mod protocol;
pub mod session;

/// The checked call lives in the façade ([`crate::api`]), which the Python
/// extension shares; the server answers its errors as they are.
pub mod call {
    pub use crate::api::call::*;
}
/// The error answered to a client: the façade's [`crate::api::CallError`].
pub mod error {
    pub use crate::api::error::{join, CallError as ServeError};
}

pub use crate::api::{Call, CallSpec, Outcome, SetLayer};
pub use dispatch::Server;
pub use error::ServeError;

use protocol::{Body, Response};
use serde_json::Value;
use std::io::{self, BufRead, Write};
use std::panic::{catch_unwind, AssertUnwindSafe};

fn error_response(id: Value, error: ServeError) -> Response {
    Response {
        id,
        ok: false,
        body: Body::Error { error },
    }
}

/// Encode a response as one line (without the newline).
fn encode(r: &Response) -> String {
    serde_json::to_string(r).unwrap_or_else(|e| {
        format!(
            r#"{{"id":null,"ok":false,"error":{{"kind":"internal","message":{},"field":null}}}}"#,
            Value::String(format!("the response could not be encoded: {e}"))
        )
    })
}

impl Server {
    /// Answer one line of input with one line of output (no newline). A
    /// line that is not JSON gets `"id": null`; a panic in a handler (a
    /// bug) is answered as an `internal` error and the server goes on.
    pub fn handle_line(&mut self, line: &str) -> String {
        let request: Value = match serde_json::from_str(line) {
            Ok(v) => v,
            Err(e) => {
                let message = if line.trim().is_empty() {
                    "empty line: expected one JSON request per line".to_string()
                } else {
                    format!("not a JSON request: {e}")
                };
                return encode(&error_response(
                    Value::Null,
                    ServeError::new("parse", message, None),
                ));
            }
        };
        let id = request.get("id").cloned().unwrap_or(Value::Null);
        match catch_unwind(AssertUnwindSafe(|| self.handle(request))) {
            Ok(r) => encode(&r),
            Err(panic) => {
                let what = panic
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| panic.downcast_ref::<String>().cloned())
                    .unwrap_or_default();
                encode(&error_response(
                    id,
                    ServeError::new(
                        "internal",
                        format!("internal error (a flexdyn bug, please report it): {what}"),
                        None,
                    ),
                ))
            }
        }
    }
}

/// Serve requests from `input` until it ends, one response line per input
/// line, flushed after each. Lines that are not UTF-8 are answered with a
/// `parse` error. The error returned is an I/O error of `input` or
/// `output`, never a request's.
pub fn serve(mut input: impl BufRead, mut output: impl Write) -> io::Result<()> {
    let mut server = Server::new();
    let mut buf = Vec::new();
    loop {
        buf.clear();
        if input.read_until(b'\n', &mut buf)? == 0 {
            return Ok(());
        }
        while matches!(buf.last(), Some(b'\n' | b'\r')) {
            buf.pop();
        }
        let line = match std::str::from_utf8(&buf) {
            Ok(text) => server.handle_line(text),
            Err(e) => encode(&error_response(
                Value::Null,
                ServeError::new("parse", format!("the line is not UTF-8 text: {e}"), None),
            )),
        };
        output.write_all(line.as_bytes())?;
        output.write_all(b"\n")?;
        output.flush()?;
    }
}
