//! Field errors and value parsing shared by the `[optimize]` checks: every
//! error names the study file, the field (`optimize.<path>`), what was
//! expected and, for names, the nearest valid one.

use super::spec::Quantity;
use crate::evaluate::{parse_speed, Output};
use crate::vehicle::{InputError, Vehicle};

/// An `InputError::Field` of `optimize.<path>`.
pub(super) fn field(
    file: &str,
    path: impl Into<String>,
    message: impl Into<String>,
) -> crate::Error {
    InputError::Field {
        file: file.to_string(),
        path: match path.into() {
            p if p.is_empty() => "optimize".to_string(),
            p => format!("optimize.{p}"),
        },
        message: message.into(),
    }
    .into()
}

pub(super) fn nearest_hint(name: &str, valid: &[&str]) -> String {
    match crate::vehicle::file::nearest(name, valid) {
        Some(n) => format!(" (did you mean `{n}`?)"),
        None => format!("; expected one of: {}", valid.join(", ")),
    }
}

/// A bound or speed: a number in file units, or text with a speed unit.
pub(super) fn quantity(v: &Vehicle<f64>, q: &Quantity) -> Result<f64, String> {
    let x = match q {
        Quantity::Number(x) => *x,
        Quantity::Text(t) => parse_speed(t, v.units).map_err(|e| {
            format!(
                "{e}; a number is in file units, text takes a speed unit (`80kt`, `120fps`, `30m/s`)"
            )
        })?,
    };
    if x.is_finite() {
        Ok(x)
    } else {
        Err(format!("expected a finite number, found {x}"))
    }
}

pub(super) fn output(file: &str, path: String, text: &str) -> Result<Output, crate::Error> {
    text.parse::<Output>().map_err(|e| {
        field(
            file,
            path,
            format!(
                "`{}`: {e} (output syntax: README, \"Outputs of the evaluation path\")",
                crate::fmt::printable(text, 80)
            ),
        )
    })
}

pub(super) fn speed_at(
    file: &str,
    v: &Vehicle<f64>,
    path: String,
    at: &Option<Quantity>,
) -> Result<Option<f64>, crate::Error> {
    at.as_ref()
        .map(|q| {
            let s = quantity(v, q).map_err(|m| field(file, path.clone(), m))?;
            crate::vehicle::plausible::check_speed(v, s)
                .map_err(|m| field(file, path.clone(), m))?;
            Ok(s)
        })
        .transpose()
}

/// Sweep outputs need a range; others must not have one.
pub(super) fn check_range(
    file: &str,
    v: &Vehicle<f64>,
    o: &Output,
    range: &Option<String>,
    path: String,
) -> Result<(), crate::Error> {
    match (o.needs_range(), range) {
        (true, None) => Err(field(
            file,
            path,
            format!("`{o}` is a sweep output: give `range = \"30kt..150kt\"`"),
        )),
        (false, Some(_)) => Err(field(
            file,
            path,
            format!("`{o}` is not a sweep output: remove `range`"),
        )),
        (true, Some(r)) => crate::evaluate::SpeedRange::parse(r, v.units)
            .map(|_| ())
            .map_err(|e| field(file, path, e.to_string())),
        (false, None) => Ok(()),
    }
}
