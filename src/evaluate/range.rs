//! Speeds and speed ranges with unit suffixes: `60kt`, `92.3` (file units),
//! `28m/s`, `30kt..150kt`.

use crate::analysis::AnalysisError;
use crate::vehicle::units::{split_speed, SpeedUnit, SPEED_UNITS};
use crate::vehicle::Units;
use serde::{Deserialize, Serialize};

/// A speed written with an optional unit suffix: `kt`/`kts`, `fps`/`ft/s`,
/// `m/s`/`mps`; without one, the aircraft file's speed unit.
pub fn parse_speed(text: &str, units: Units) -> Result<f64, AnalysisError> {
    let (num, unit) = split_speed(text);
    let to_mps = match unit {
        "" => None,
        other => Some(
            other
                .parse::<SpeedUnit>()
                .map_err(|_| {
                    AnalysisError::InvalidArgument(format!(
                        "speed `{text}`: unknown unit `{other}` (expected {SPEED_UNITS}; none = \
                         the file's {})",
                        units.speed()
                    ))
                })?
                .mps(),
        ),
    };
    let x: f64 = num.parse().map_err(|_| {
        AnalysisError::InvalidArgument(format!(
            "speed `{text}`: expected a number with an optional unit (e.g. 60kt, 92.3, 28m/s)"
        ))
    })?;
    if !x.is_finite() {
        return Err(AnalysisError::InvalidArgument(format!(
            "speed `{text}`: not a finite number"
        )));
    }
    Ok(match to_mps {
        None => x,
        Some(f) => x * f / units.length_to_m(),
    })
}

/// A speed interval in the aircraft file's speed unit, `from < to`, both
/// positive, with the text it was written as (for messages and reports).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpeedRange {
    pub from: f64,
    pub to: f64,
    pub text: String,
}

impl SpeedRange {
    /// Parse `A..B` (each with an optional unit suffix, the suffix of `B`
    /// applying to a bare `A`: `30..150kt`).
    pub fn parse(text: &str, units: Units) -> Result<Self, AnalysisError> {
        let (a, b) = text.split_once("..").ok_or_else(|| {
            AnalysisError::InvalidArgument(format!(
                "speed range `{text}`: expected FROM..TO, e.g. 30kt..150kt"
            ))
        })?;
        let to = parse_speed(b, units)?;
        let a_bare = a
            .trim()
            .chars()
            .all(|c| c.is_ascii_digit() || ".-+eE".contains(c));
        let from = if a_bare {
            let unit = b
                .trim()
                .trim_start_matches(|c: char| c.is_ascii_digit() || ".-+eE".contains(c));
            parse_speed(&format!("{}{unit}", a.trim()), units)?
        } else {
            parse_speed(a, units)?
        };
        if !(from > 0.0 && to > from) {
            return Err(AnalysisError::InvalidArgument(format!(
                "speed range `{text}`: expected 0 < FROM < TO"
            )));
        }
        Ok(SpeedRange {
            from,
            to,
            text: text.trim().to_string(),
        })
    }

    /// `points` evenly spaced speeds, both ends included (`points >= 2`).
    pub fn grid(&self, points: usize) -> Vec<f64> {
        let n = points.max(2);
        (0..n)
            .map(|k| self.from + (self.to - self.from) * k as f64 / (n - 1) as f64)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::units::{FPS_PER_KT, FT, MPS_PER_KT};

    #[test]
    fn speeds_and_ranges_in_file_units() {
        assert!((parse_speed("60kt", Units::Us).unwrap() - 60.0 * FPS_PER_KT).abs() < 1e-12);
        assert_eq!(parse_speed("92.3", Units::Us).unwrap(), 92.3);
        assert!((parse_speed("10 m/s", Units::Us).unwrap() - 10.0 / FT).abs() < 1e-12);
        assert!((parse_speed("10fps", Units::Si).unwrap() - 3.048).abs() < 1e-12);
        assert!((parse_speed("1kt", Units::Si).unwrap() - MPS_PER_KT).abs() < 1e-15);
        // one grammar with the study's speed units: any case, `knot` too
        for (t, kt) in [
            ("2 KT", 2.0),
            ("2Knots", 2.0),
            ("1 knot", 1.0),
            ("3kts", 3.0),
        ] {
            assert!(
                (parse_speed(t, Units::Si).unwrap() - kt * MPS_PER_KT).abs() < 1e-15,
                "{t}"
            );
        }
        assert!((parse_speed("10 M/S", Units::Si).unwrap() - 10.0).abs() < 1e-15);
        assert!((parse_speed("10 FT/S", Units::Us).unwrap() - 10.0).abs() < 1e-15);
        let r = SpeedRange::parse("30kt..150kt", Units::Us).unwrap();
        assert!(
            (r.from - 30.0 * FPS_PER_KT).abs() < 1e-12 && (r.to - 150.0 * FPS_PER_KT).abs() < 1e-12
        );
        let r2 = SpeedRange::parse("30..150kt", Units::Us).unwrap();
        assert_eq!(r.from, r2.from);
        let g = r.grid(5);
        assert_eq!(g.len(), 5);
        assert_eq!(g[0], r.from);
        assert_eq!(g[4], r.to);
        for bad in [
            "150kt..30kt",
            "30kt",
            "-5..10",
            "30kt..1e400kt",
            "30furlongs..40kt",
            "0..10",
        ] {
            assert!(SpeedRange::parse(bad, Units::Us).is_err(), "{bad}");
        }
    }
}
