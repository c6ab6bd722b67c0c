//! Speed units of command-line options and study sections, and speed
//! checks whose messages use the unit the user typed (a knot sweep is
//! never reported in ft/s).

use crate::fmt::sig;
use crate::vehicle::Vehicle;
use crate::Error;

pub use crate::vehicle::units::{SpeedUnit, UnknownSpeedUnit, SPEED_UNITS};

/// Check a sweep `from..to` by `step` in `unit` before converting it: the
/// message quotes the numbers as typed.
pub fn check_sweep(from: f64, to: f64, step: f64, unit: SpeedUnit) -> Result<(), Error> {
    let u = unit.label();
    if !(from.is_finite() && to.is_finite() && step.is_finite())
        || from <= 0.0
        || to <= from
        || step <= 0.0
    {
        return Err(crate::study::invalid(format!(
            "flutter sweep: expected 0 < from < to and step > 0, found from {} {u}, to {} {u}, \
             step {} {u}",
            sig(from, 4),
            sig(to, 4),
            sig(step, 4)
        )));
    }
    Ok(())
}

/// Parse a `--speed` value: a number in the file's speed unit, or with a
/// unit suffix (`60kt`, `30 m/s`, `100fps`); checked for the vehicle
/// (positive, subsonic, fast enough for level flight), the message in the
/// unit typed. Returns file units.
pub fn parse_speed(s: &str, v: &Vehicle<f64>) -> Result<f64, Error> {
    let (x, label, file) = parse_velocity("--speed", s, v)?;
    if !(x.is_finite() && x > 0.0) {
        return Err(crate::study::invalid(format!(
            "--speed: expected a positive speed, found {} {label}",
            sig(x, 4)
        )));
    }
    let t = s.trim();
    crate::vehicle::plausible::check_speed(v, file).map_err(|m| {
        crate::study::invalid(format!("--speed `{}`: {m}", crate::fmt::printable(t, 40)))
    })?;
    Ok(file)
}

/// Parse a signed velocity given to `option` (a gust velocity): a number
/// in the file's speed unit or with a unit suffix, finite. Returns file
/// units.
pub fn parse_gust(option: &str, s: &str, v: &Vehicle<f64>) -> Result<f64, Error> {
    let (x, label, file) = parse_velocity(option, s, v)?;
    if !x.is_finite() {
        return Err(crate::study::invalid(format!(
            "{option}: expected a finite velocity, found {} {label}",
            sig(x, 4)
        )));
    }
    Ok(file)
}

/// Parse a positive length given to `option`: a number in the file's
/// length unit, or with a suffix `ft` or `m`. Returns file units.
pub fn parse_length(option: &str, s: &str, v: &Vehicle<f64>) -> Result<f64, Error> {
    match parse_signed_length(option, s, v)? {
        x if x > 0.0 => Ok(x),
        _ => Err(crate::study::invalid(format!(
            "{option}: expected a positive length (file units, {}, or `<number>ft`, \
             `<number>m`), found `{}`",
            v.units.length(),
            crate::fmt::printable(s.trim(), 40)
        ))),
    }
}

/// Parse a finite length of any sign (an altitude) given to `option`: a
/// number in the file's length unit, or with a suffix `ft` or `m`.
/// Returns file units.
pub fn parse_signed_length(option: &str, s: &str, v: &Vehicle<f64>) -> Result<f64, Error> {
    let t = s.trim();
    let (num, suffix) = crate::vehicle::units::split_speed(t);
    let per_m = 1.0 / v.units.length_to_m();
    let f = match suffix.to_ascii_lowercase().as_str() {
        "" => 1.0,
        "ft" | "feet" => crate::vehicle::units::FT * per_m,
        "m" => per_m,
        other => {
            return Err(crate::study::invalid(format!(
                "{option}: unknown unit `{}` in `{}` (expected ft or m, or no unit for the \
                 file's {})",
                crate::fmt::printable(other, 20),
                crate::fmt::printable(t, 40),
                v.units.length()
            )))
        }
    };
    match num.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x * f),
        _ => Err(crate::study::invalid(format!(
            "{option}: expected a length (file units, {}, or `<number>ft`, \
             `<number>m`), found `{}`",
            v.units.length(),
            crate::fmt::printable(t, 40)
        ))),
    }
}

/// A number with an optional speed-unit suffix: the number as typed, the
/// unit's label, the value in file units.
fn parse_velocity(
    option: &str,
    s: &str,
    v: &Vehicle<f64>,
) -> Result<(f64, &'static str, f64), Error> {
    let t = s.trim();
    let (num, suffix) = crate::vehicle::units::split_speed(t);
    let unit = if suffix.is_empty() {
        None
    } else {
        Some(suffix.parse::<SpeedUnit>().map_err(|_| {
            crate::study::invalid(format!(
                "{option}: unknown unit `{}` in `{}` (expected {SPEED_UNITS}, or no unit for the \
                 file's {})",
                crate::fmt::printable(suffix, 20),
                crate::fmt::printable(t, 40),
                v.units.speed()
            ))
        })?)
    };
    let x: f64 = num.parse().map_err(|_| {
        crate::study::invalid(format!(
            "{option}: expected a number (file units, {}) or `<number>kt`, found `{}`",
            v.units.speed(),
            crate::fmt::printable(t, 40)
        ))
    })?;
    let f = unit.map_or(1.0, |u| u.to_file(v.units));
    let label = unit.map_or(v.units.speed(), SpeedUnit::label);
    Ok((x, label, x * f))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::units::{Units, FT};

    #[test]
    fn units_convert_both_ways() {
        // 1 kt = 1852/3600 m/s; 1 ft = 0.3048 m
        assert!((SpeedUnit::Mps.to_file(Units::Us) * FT - 1.0).abs() < 1e-15);
        assert!((SpeedUnit::Fps.to_file(Units::Si) - FT).abs() < 1e-15);
        assert!((SpeedUnit::Kt.to_file(Units::Si) - 1852.0 / 3600.0).abs() < 1e-15);
        for s in ["m/s", "MPS", "kt", "knots", "Knot", "KTS", "ft/s", "FPS"] {
            assert!(s.parse::<SpeedUnit>().is_ok(), "{s}");
        }
        assert!("mph".parse::<SpeedUnit>().is_err());
        let e = check_sweep(100.0, 50.0, 0.5, SpeedUnit::Kt)
            .unwrap_err()
            .to_string();
        assert!(e.contains("from 100 kt, to 50 kt"), "{e}");
    }
}
