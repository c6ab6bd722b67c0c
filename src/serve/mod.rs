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
//! Ops: `load` (`aircraft` path inside the server's [`Root`], or inline
//! `aircraft_doc`), `evaluate`,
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
//!
//! Bounds ([`limits`]): a request line of at most [`limits::LINE_LIMIT`]
//! bytes (a longer one is answered with a `bad_request` error and skipped
//! up to its newline, never held in memory), inline documents of at most
//! [`limits::DOC_LIMIT`], and per request at most
//! [`limits::MAX_SPEEDS`] sweep speeds, [`limits::MAX_OUTPUTS`] outputs,
//! [`limits::MAX_DESIGNS`] designs; at most [`limits::MAX_SESSIONS`]
//! sessions open. A `load` path outside the root is an `outside_root`
//! error, and the file is not opened.

pub mod dispatch;
pub mod protocol;
pub mod root;
pub mod session;

/// The checked call lives in the façade ([`crate::api`]), which the Python
/// extension shares; the server answers its errors as they are.
pub mod call {
    pub use crate::api::call::*;
}
/// The bounds on a request (shared with the Python extension).
pub mod limits {
    pub use crate::api::limits::*;
}
/// The error answered to a client: the façade's [`crate::api::CallError`].
pub mod error {
    pub use crate::api::error::{join, CallError as ServeError};
}

pub use crate::api::{Call, CallSpec, Outcome, SetLayer};
pub use dispatch::Server;
pub use error::ServeError;
pub use root::{Root, RootError};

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

/// One line of input, read with a bound.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Line {
    /// The end of the input: nothing was read.
    End,
    /// A line (in the buffer, without its newline).
    Complete,
    /// A line longer than the limit, of this many bytes (without the
    /// newline): read to its newline and discarded; the buffer is empty.
    TooLong(u64),
}

/// Read one line of `input` into `buf` (cleared first) without its `\n`,
/// keeping at most `limit` bytes: the rest of a longer line is read and
/// discarded up to its newline, so memory stays bounded whatever the input.
pub fn read_line(input: &mut impl BufRead, buf: &mut Vec<u8>, limit: usize) -> io::Result<Line> {
    buf.clear();
    let mut total: u64 = 0;
    let mut any = false;
    loop {
        let chunk = match input.fill_buf() {
            Ok(c) => c,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(e),
        };
        if chunk.is_empty() {
            break;
        }
        any = true;
        let (piece, done) = match chunk.iter().position(|&b| b == b'\n') {
            Some(i) => (&chunk[..i], Some(i + 1)),
            None => (chunk, None),
        };
        total += piece.len() as u64;
        if total <= limit as u64 {
            buf.extend_from_slice(piece);
        } else if buf.capacity() > 0 {
            // over the limit: drop what was kept (and its memory)
            *buf = Vec::new();
        }
        let used = done.unwrap_or(chunk.len());
        input.consume(used);
        if done.is_some() {
            break;
        }
    }
    Ok(if !any {
        Line::End
    } else if total > limit as u64 {
        Line::TooLong(total)
    } else {
        Line::Complete
    })
}

/// Serve requests from `input` until it ends with a server whose root is
/// the working directory ([`Server::new`]; [`Server::run`] for another).
pub fn serve(input: impl BufRead, output: impl Write) -> io::Result<()> {
    Server::new().run(input, output)
}

impl Server {
    /// Serve requests from `input` until it ends, one response line per
    /// input line, flushed after each. Lines that are not UTF-8 are
    /// answered with a `parse` error, lines longer than
    /// [`limits::LINE_LIMIT`] with a `bad_request` error (and skipped to
    /// their newline). The error returned is an I/O error of `input` or
    /// `output`, never a request's.
    pub fn run(&mut self, mut input: impl BufRead, mut output: impl Write) -> io::Result<()> {
        let mut buf = Vec::new();
        loop {
            let line = match read_line(&mut input, &mut buf, limits::LINE_LIMIT)? {
                Line::End => return Ok(()),
                Line::TooLong(n) => encode(&error_response(
                    Value::Null,
                    ServeError::new(
                        "bad_request",
                        format!(
                            "the request line is {n} bytes, longer than the {} MiB limit: \
                             it was skipped (send a smaller request)",
                            limits::LINE_LIMIT >> 20
                        ),
                        None,
                    ),
                )),
                Line::Complete => {
                    while matches!(buf.last(), Some(b'\r')) {
                        buf.pop();
                    }
                    match std::str::from_utf8(&buf) {
                        Ok(text) => self.handle_line(text),
                        Err(e) => encode(&error_response(
                            Value::Null,
                            ServeError::new(
                                "parse",
                                format!("the line is not UTF-8 text: {e}"),
                                None,
                            ),
                        )),
                    }
                }
            };
            output.write_all(line.as_bytes())?;
            output.write_all(b"\n")?;
            output.flush()?;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_are_read_with_a_bound() {
        // a tiny BufReader capacity: lines span several chunks
        let text = b"short\r\nexactly8\nmuch longer than eight\n\nlast";
        let mut input = io::BufReader::with_capacity(3, &text[..]);
        let mut buf = Vec::new();
        let mut got = Vec::new();
        loop {
            match read_line(&mut input, &mut buf, 8).unwrap() {
                Line::End => break,
                Line::Complete => got.push(String::from_utf8(buf.clone()).unwrap()),
                Line::TooLong(n) => {
                    assert!(buf.is_empty() && buf.capacity() == 0);
                    got.push(format!("<{n}>"));
                }
            }
        }
        assert_eq!(got, ["short\r", "exactly8", "<22>", "", "last"]);
    }

    #[test]
    fn an_overlong_line_is_answered_and_the_next_one_too() {
        let mut input = format!(
            "{{\"id\": 1, \"op\": \"{}\"}}\n",
            "x".repeat(limits::LINE_LIMIT)
        )
        .into_bytes();
        input.extend_from_slice(b"{\"id\": 2, \"op\": \"params\", \"session\": \"s9\"}\n");
        let mut out = Vec::new();
        serve(&input[..], &mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 2, "{text}");
        assert!(
            lines[0].starts_with(r#"{"id":null,"ok":false,"error":{"kind":"bad_request""#),
            "{}",
            lines[0]
        );
        assert!(lines[0].contains("16 MiB limit"), "{}", lines[0]);
        assert!(
            lines[1].starts_with(r#"{"id":2,"ok":false,"error":{"kind":"unknown_session""#),
            "{}",
            lines[1]
        );
    }
}
