//! Size and work bounds of one request, for the server and the Python
//! package alike (docs/server.md "Limits"): far above real use (batches of
//! 500 designs, 1001-speed sweeps, a 100-mode aircraft's ~1 MB document),
//! low enough that no single request can hold the server for hours or take
//! its memory. Exceeding a work bound is an `invalid_argument` error naming
//! the field and the limit, answered before any evaluation.

use super::call::{Call, CallSpec};
use super::error::CallError as ServeError;
use crate::evaluate::Output;
use crate::vehicle::Vehicle;

/// Longest request line: 16 MiB (a batch of 100000 designs of a few
/// parameters each is about 12 MB). A longer line is answered with a
/// `bad_request` error and discarded up to its newline, never buffered.
pub const LINE_LIMIT: usize = 16 << 20;

/// Largest inline aircraft document (`aircraft_doc`, as text or as the
/// JSON of the object): 8 MiB (a 100-mode aircraft is about 1 MB).
pub const DOC_LIMIT: usize = 8 << 20;

/// Most speeds of one flutter sweep (`range` / `step`): 100000 (the
/// default 0.5 kt step over 30-150 kt is 241, a 1001-speed sweep is common).
pub const MAX_SPEEDS: usize = 100_000;

/// Most `ks_damping` grid speeds of one request, the `points` of all its
/// `ks_damping` outputs together: 100000 (the default is 41 per output).
pub const MAX_KS_POINTS: usize = 100_000;

/// Most outputs of one request: 10000.
pub const MAX_OUTPUTS: usize = 10_000;

/// Most designs of one `evaluate_batch`: 100000.
pub const MAX_DESIGNS: usize = 100_000;

/// Most parameter values one request applies: 1000000, counting the
/// common `set` once per design (every design starts from it) and each
/// design's own values (500 designs of 100 values each are 50000).
pub const MAX_SET_VALUES: usize = 1_000_000;

/// Most sessions one server keeps open: 1000 (a client needs one per
/// aircraft it studies; `close` frees one).
pub const MAX_SESSIONS: usize = 1000;

fn too_many(field: &str, message: String) -> ServeError {
    ServeError::new("invalid_argument", message, Some(field.into()))
}

/// The checked call of `spec` on `v` ([`Call::new`]) within the work
/// bounds: at most [`MAX_OUTPUTS`] outputs (checked before they are
/// parsed), [`MAX_SPEEDS`] sweep speeds and [`MAX_KS_POINTS`] KS grid
/// speeds.
pub fn call(v: &Vehicle<f64>, spec: &CallSpec) -> Result<Call, ServeError> {
    if spec.outputs.len() > MAX_OUTPUTS {
        return Err(too_many(
            "outputs",
            format!(
                "{} outputs: at most {MAX_OUTPUTS} per request (split the request)",
                spec.outputs.len()
            ),
        ));
    }
    let call = Call::new(v, spec)?;
    if let Some(n) = call.request.sweep_speeds(v) {
        if n > MAX_SPEEDS {
            let (field, how) = match spec.step {
                Some(step) => (
                    "step",
                    format!("step `{}`", crate::fmt::printable(step, 40)),
                ),
                None => ("range", "the default step (0.5 kt)".to_string()),
            };
            let range = call.request.range.as_ref().map_or("", |r| r.text.as_str());
            return Err(too_many(
                field,
                format!(
                    "the flutter sweep over `{}` with {how} has {n} speeds: at most \
                     {MAX_SPEEDS} per request (use a larger step or a shorter range)",
                    crate::fmt::printable(range, 60)
                ),
            ));
        }
    }
    let mut points = 0usize;
    for (i, o) in call.request.outputs.iter().enumerate() {
        if let Output::KsDamping(spec) = o {
            points = points.saturating_add(spec.points);
            if points > MAX_KS_POINTS {
                return Err(too_many(
                    &format!("outputs[{i}]"),
                    format!(
                        "the ks_damping outputs up to outputs[{i}] have {points} grid speeds \
                         together: at most {MAX_KS_POINTS} per request (fewer points)"
                    ),
                ));
            }
        }
    }
    Ok(call)
}

/// A batch within the bounds: at most [`MAX_DESIGNS`] designs and
/// [`MAX_SET_VALUES`] parameter values applied (`common` is the common
/// `set`'s length, `own` the designs' own lengths).
pub fn batch(common: usize, own: impl ExactSizeIterator<Item = usize>) -> Result<(), ServeError> {
    let n = own.len();
    if n > MAX_DESIGNS {
        return Err(too_many(
            "designs",
            format!("{n} designs: at most {MAX_DESIGNS} per evaluate_batch (split the batch)"),
        ));
    }
    let values = own.fold(common.saturating_mul(n), usize::saturating_add);
    if values > MAX_SET_VALUES {
        return Err(too_many(
            "designs",
            format!(
                "{values} parameter values to apply (the common set once per design and each \
                 design's own): at most {MAX_SET_VALUES} per request"
            ),
        ));
    }
    Ok(())
}

/// A single evaluation's `set` within [`MAX_SET_VALUES`].
pub fn set(len: usize) -> Result<(), ServeError> {
    if len > MAX_SET_VALUES {
        return Err(too_many(
            "set",
            format!("{len} parameter values in `set`: at most {MAX_SET_VALUES} per request"),
        ));
    }
    Ok(())
}

/// Room for one more session besides the `open` ones ([`MAX_SESSIONS`]).
pub fn sessions(open: usize) -> Result<(), ServeError> {
    if open >= MAX_SESSIONS {
        return Err(ServeError::new(
            "invalid_argument",
            format!(
                "{open} sessions are open, the most one server keeps ({MAX_SESSIONS}): close one \
                 (`{{\"op\": \"close\", \"session\": ...}}`) before loading another"
            ),
            Some("op".into()),
        ));
    }
    Ok(())
}

/// An inline aircraft document within [`DOC_LIMIT`] (`len` in bytes).
pub fn doc(len: usize) -> Result<(), ServeError> {
    if len > DOC_LIMIT {
        return Err(ServeError::new(
            "input",
            format!(
                "aircraft_doc: the document is {len} bytes, larger than the {} MiB limit for \
                 inline documents (load it from a file under the server's root instead)",
                DOC_LIMIT >> 20
            ),
            Some("aircraft_doc".into()),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn maewing2() -> Vehicle<f64> {
        crate::load(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/studies/maewing2.toml"
        ))
        .unwrap()
    }

    fn spec<'a>(
        outputs: &'a [String],
        range: Option<&'a str>,
        step: Option<&'a str>,
    ) -> CallSpec<'a> {
        CallSpec {
            outputs,
            range,
            step,
            ..CallSpec::default()
        }
    }

    #[test]
    fn work_bounds_name_the_field_and_the_limit() {
        let v = maewing2();
        let flutter = ["flutter.speed".to_string()];
        // 1001 speeds, and 50000: fine; 120000: refused, naming `range`
        assert!(call(&v, &spec(&flutter, Some("30kt..150kt"), Some("0.12kt"))).is_ok());
        assert!(call(&v, &spec(&flutter, Some("1kt..25001kt"), None)).is_ok());
        let e = call(&v, &spec(&flutter, Some("1kt..60001kt"), None)).unwrap_err();
        assert_eq!(
            (e.kind.as_str(), e.field.as_deref()),
            ("invalid_argument", Some("range"))
        );
        assert!(
            e.message.contains("1kt..60001kt") && e.message.contains("at most 100000"),
            "{e}"
        );
        let e = call(&v, &spec(&flutter, Some("30kt..150kt"), Some("0.001kt"))).unwrap_err();
        assert_eq!(e.field.as_deref(), Some("step"), "{e}");
        // no crossing output: no sweep, no bound
        let zeta = ["short_period.zeta".to_string()];
        assert!(call(&v, &spec(&zeta, Some("30kt..150kt"), Some("0.0001kt"))).is_ok());
        // KS points add up over the outputs
        let ks: Vec<String> = (0..3)
            .map(|_| "ks_damping(points=40000)".to_string())
            .collect();
        let e = call(&v, &spec(&ks, Some("30kt..150kt"), None)).unwrap_err();
        assert_eq!(e.field.as_deref(), Some("outputs[2]"), "{e}");
        assert!(call(&v, &spec(&ks[..2], Some("30kt..150kt"), None)).is_ok());
        // outputs are counted before they are parsed
        let many = vec!["not an output".to_string(); MAX_OUTPUTS + 1];
        let e = call(&v, &spec(&many, None, None)).unwrap_err();
        assert_eq!(
            (e.kind.as_str(), e.field.as_deref()),
            ("invalid_argument", Some("outputs"))
        );
        assert!(e.message.contains("10000"), "{e}");
    }

    #[test]
    fn batch_and_document_bounds() {
        assert!(batch(3, [1usize; 500].into_iter()).is_ok());
        let e = batch(0, std::iter::repeat_n(0, MAX_DESIGNS + 1)).unwrap_err();
        assert_eq!(e.field.as_deref(), Some("designs"));
        assert!(e.message.contains("100000"), "{e}");
        let e = batch(20, std::iter::repeat_n(0, 50_001)).unwrap_err();
        assert!(e.message.contains("1000020 parameter values"), "{e}");
        assert!(set(MAX_SET_VALUES).is_ok() && set(MAX_SET_VALUES + 1).is_err());
        assert!(sessions(MAX_SESSIONS - 1).is_ok());
        assert!(sessions(MAX_SESSIONS).unwrap_err().message.contains("1000"));
        assert!(doc(DOC_LIMIT).is_ok());
        let e = doc(DOC_LIMIT + 1).unwrap_err();
        assert_eq!(
            (e.kind.as_str(), e.field.as_deref()),
            ("input", Some("aircraft_doc"))
        );
        assert!(e.message.contains("8 MiB"), "{e}");
    }
}
