//! Unit systems of aircraft files and conversion factors.

use serde::{Deserialize, Serialize};

/// Metres per foot.
pub const FT: f64 = 0.3048;
/// (slug/ft^3) per (kg/m^3).
pub const SLUG_PER_FT3: f64 = 1.0 / 515.378_818;
/// ft/s per knot (1 kt = 1852 m / 3600 s).
pub const FPS_PER_KT: f64 = 1852.0 / 3600.0 / FT;
/// m/s per knot.
pub const MPS_PER_KT: f64 = 1852.0 / 3600.0;
/// Standard gravity in ft/s^2.
pub const G_US: f64 = 9.80665 / FT;

/// The unit system of an aircraft file. All computation happens in the
/// file's own units; results carry the unit names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Units {
    /// ft, slug, lbf, s (default).
    #[default]
    Us,
    /// m, kg, N, s.
    Si,
}

impl Units {
    pub fn gravity(self) -> f64 {
        match self {
            Units::Us => G_US,
            Units::Si => 9.80665,
        }
    }
    /// File length unit to metres.
    pub fn length_to_m(self) -> f64 {
        match self {
            Units::Us => FT,
            Units::Si => 1.0,
        }
    }
    /// kg/m^3 to the file's density unit.
    pub fn density_from_si(self) -> f64 {
        match self {
            Units::Us => SLUG_PER_FT3,
            Units::Si => 1.0,
        }
    }
    /// Speed unit per knot.
    pub fn speed_per_kt(self) -> f64 {
        match self {
            Units::Us => FPS_PER_KT,
            Units::Si => MPS_PER_KT,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Units::Us => "us",
            Units::Si => "si",
        }
    }
    pub fn length(self) -> &'static str {
        match self {
            Units::Us => "ft",
            Units::Si => "m",
        }
    }
    pub fn speed(self) -> &'static str {
        match self {
            Units::Us => "ft/s",
            Units::Si => "m/s",
        }
    }
    pub fn mass(self) -> &'static str {
        match self {
            Units::Us => "slug",
            Units::Si => "kg",
        }
    }
    pub fn force(self) -> &'static str {
        match self {
            Units::Us => "lbf",
            Units::Si => "N",
        }
    }
    pub fn density(self) -> &'static str {
        match self {
            Units::Us => "slug/ft^3",
            Units::Si => "kg/m^3",
        }
    }
    pub fn inertia(self) -> &'static str {
        match self {
            Units::Us => "slug ft^2",
            Units::Si => "kg m^2",
        }
    }
    pub fn acceleration(self) -> &'static str {
        match self {
            Units::Us => "ft/s^2",
            Units::Si => "m/s^2",
        }
    }
    pub fn area(self) -> &'static str {
        match self {
            Units::Us => "ft^2",
            Units::Si => "m^2",
        }
    }
}

/// How elastic rate derivatives (`CL_etadot`, `CM_etadot`, `CQ_etadot`,
/// `CQ_q`) are non-dimensionalized.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum RateConvention {
    /// Per (rate / V) (Schmidt's code, docs/CONVENTIONS.md; default).
    #[default]
    #[serde(rename = "per_V")]
    PerV,
    /// Per (rate cbar / 2V), like the rigid rate derivatives.
    #[serde(rename = "per_qhat")]
    PerQhat,
}

/// A speed unit as users write it in ranges, `--speed` values, sweeps and
/// study sections (`60kt`, `30 m/s`, `100fps`): the one speed grammar.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SpeedUnit {
    /// Knots (the paper's unit).
    Kt,
    /// Feet per second.
    Fps,
    /// Metres per second.
    Mps,
}

/// The spellings [`SpeedUnit`] parses, for messages.
pub const SPEED_UNITS: &str = "kt (kts, knot, knots), fps (ft/s), m/s (mps)";

/// A speed unit that is none of [`SPEED_UNITS`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("speed unit: expected {SPEED_UNITS}, found `{0}`")]
pub struct UnknownSpeedUnit(pub String);

/// `kt`/`kts`/`knot`/`knots`, `fps`/`ft/s`, `m/s`/`mps`, in any case, for
/// US and SI aircraft alike.
impl std::str::FromStr for SpeedUnit {
    type Err = UnknownSpeedUnit;
    fn from_str(s: &str) -> Result<Self, UnknownSpeedUnit> {
        match s.trim().to_ascii_lowercase().as_str() {
            "kt" | "kts" | "knot" | "knots" => Ok(SpeedUnit::Kt),
            "fps" | "ft/s" => Ok(SpeedUnit::Fps),
            "m/s" | "mps" => Ok(SpeedUnit::Mps),
            _ => Err(UnknownSpeedUnit(crate::fmt::printable(s.trim(), 20))),
        }
    }
}

impl SpeedUnit {
    pub fn label(self) -> &'static str {
        match self {
            SpeedUnit::Kt => "kt",
            SpeedUnit::Fps => "ft/s",
            SpeedUnit::Mps => "m/s",
        }
    }
    /// Metres per second per one of this unit.
    pub fn mps(self) -> f64 {
        match self {
            SpeedUnit::Kt => MPS_PER_KT,
            SpeedUnit::Fps => FT,
            SpeedUnit::Mps => 1.0,
        }
    }
    /// File speed units per one of this unit.
    pub fn to_file(self, units: Units) -> f64 {
        match (self, units) {
            (SpeedUnit::Kt, u) => u.speed_per_kt(),
            (SpeedUnit::Fps, Units::Us) | (SpeedUnit::Mps, Units::Si) => 1.0,
            (SpeedUnit::Fps, Units::Si) => FT,
            (SpeedUnit::Mps, Units::Us) => 1.0 / FT,
        }
    }
}

/// A speed as written, split into its number text and its unit text
/// (`"60 kt"` -> `("60", "kt")`, `"92.3"` -> `("92.3", "")`): the unit
/// starts at the first letter or `/`.
pub fn split_speed(text: &str) -> (&str, &str) {
    let t = text.trim();
    let split = t
        .find(|c: char| c.is_ascii_alphabetic() || c == '/')
        .unwrap_or(t.len());
    (t[..split].trim(), t[split..].trim())
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn knot_conversion() {
        // 1 kt = 1.687810 ft/s
        assert!((FPS_PER_KT - 1.687_809_857).abs() < 1e-8);
        assert!((G_US - 32.174_048_6).abs() < 1e-6);
    }
}
