//! Aircraft files: TOML or JSON, one schema (README "Aircraft file").
//!
//! Loading goes in four steps, each with errors that name the file, the
//! dotted field path and what was expected:
//! 1. parse the text (TOML or JSON, by extension, else by trying both);
//! 2. check every key against the schema, suggesting the nearest valid name;
//! 3. deserialize into the serde types of this module (types, missing fields);
//! 4. validate values (finite, positive where physical, array lengths) and
//!    build a [`Vehicle<f64>`].

use super::atmosphere::{H_MAX, H_MIN};
pub(crate) use super::parse::{check_keys, deserialize_tree, parse_tree, read_text, Section};
use super::units::{RateConvention, Units};
use super::{Air, Control, Flight, MassProps, MassSpec, Mode, Reference, Rigid, Vehicle};
use crate::fmt::sig;
use serde::Deserialize;
use std::path::Path;
use thiserror::Error;

/// Why an aircraft (or study) file could not be used.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum InputError {
    #[error("{file}: cannot read the file: {message}")]
    Io { file: String, message: String },
    #[error("{file}: not valid {format}: {message}")]
    Syntax {
        file: String,
        format: &'static str,
        message: String,
    },
    #[error("{file}: unknown key `{path}`{hint}")]
    UnknownKey {
        file: String,
        path: String,
        hint: String,
    },
    #[error("{file}: field `{path}`: {message}")]
    Field {
        file: String,
        path: String,
        message: String,
    },
}

/// File formats of aircraft and study files.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileFormat {
    Toml,
    Json,
}

// ---- serde types of the file ------------------------------------------------

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileVehicle {
    name: Option<String>,
    #[allow(dead_code)]
    description: Option<String>,
    #[serde(default)]
    units: Units,
    #[serde(default)]
    elastic_rates: RateConvention,
    reference: FileReference,
    mass: FileMass,
    flight: FileFlight,
    rigid: FileRigid,
    #[serde(default)]
    controls: Vec<FileControl>,
    #[serde(default)]
    modes: Vec<FileMode>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileReference {
    area: f64,
    chord: f64,
    span: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileMass {
    weight: Option<f64>,
    mass: Option<f64>,
    iyy: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileFlight {
    speed: f64,
    altitude: Option<f64>,
    density: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case)]
struct FileRigid {
    CL_alpha: f64,
    CL_q: f64,
    CM_alpha: f64,
    CM_q: f64,
    #[serde(default)]
    CD_0: f64,
    #[serde(default)]
    CD_alpha: f64,
    #[serde(default)]
    CD_q: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case)]
struct FileControl {
    name: String,
    description: Option<String>,
    CL: f64,
    #[serde(default)]
    CD: f64,
    CM: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case)]
struct FileMode {
    name: Option<String>,
    #[allow(dead_code)]
    description: Option<String>,
    frequency_hz: f64,
    damping: f64,
    generalized_mass: f64,
    CL_eta: f64,
    CL_etadot: f64,
    CM_eta: f64,
    CM_etadot: f64,
    CQ_alpha: f64,
    CQ_q: f64,
    CQ_eta: Vec<f64>,
    CQ_etadot: Vec<f64>,
    #[serde(default)]
    CQ_delta: Vec<f64>,
    pitch_slope: Option<f64>,
}

// ---- key schema (for unknown-key hints) ------------------------------------

const REFERENCE: Section = Section {
    keys: &["area", "chord", "span"],
    children: &[],
};
const MASS: Section = Section {
    keys: &["weight", "mass", "iyy"],
    children: &[],
};
const FLIGHT: Section = Section {
    keys: &["speed", "altitude", "density"],
    children: &[],
};
const RIGID: Section = Section {
    keys: &[
        "CL_alpha", "CL_q", "CM_alpha", "CM_q", "CD_0", "CD_alpha", "CD_q",
    ],
    children: &[],
};
const CONTROL: Section = Section {
    keys: &["name", "description", "CL", "CD", "CM"],
    children: &[],
};
const MODE: Section = Section {
    keys: &[
        "name",
        "description",
        "frequency_hz",
        "damping",
        "generalized_mass",
        "CL_eta",
        "CL_etadot",
        "CM_eta",
        "CM_etadot",
        "CQ_alpha",
        "CQ_q",
        "CQ_eta",
        "CQ_etadot",
        "CQ_delta",
        "pitch_slope",
    ],
    children: &[],
};
pub(crate) const VEHICLE: Section = Section {
    keys: &[
        "name",
        "description",
        "units",
        "elastic_rates",
        "reference",
        "mass",
        "flight",
        "rigid",
        "controls",
        "modes",
    ],
    children: &[
        ("reference", &REFERENCE),
        ("mass", &MASS),
        ("flight", &FLIGHT),
        ("rigid", &RIGID),
        ("controls", &CONTROL),
        ("modes", &MODE),
    ],
};

/// Read and validate an aircraft file (TOML or JSON).
pub fn load(path: impl AsRef<Path>) -> Result<Vehicle<f64>, InputError> {
    let path = path.as_ref();
    let text = read_text(path)?;
    parse(&path.display().to_string(), &text, format_of(path))
}

/// The format a path's extension names, if any.
pub fn format_of(path: &Path) -> Option<FileFormat> {
    match path.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("toml") => Some(FileFormat::Toml),
        Some(e) if e.eq_ignore_ascii_case("json") => Some(FileFormat::Json),
        _ => None,
    }
}

/// Parse and validate aircraft-file text; `file` names it in errors.
pub fn parse(
    file: &str,
    text: &str,
    format: Option<FileFormat>,
) -> Result<Vehicle<f64>, InputError> {
    let (tree, _) = parse_tree(file, text, format)?;
    check_keys(file, &tree, &VEHICLE, "")?;
    let raw: FileVehicle = deserialize_tree(file, tree)?;
    build(file, raw)
}

fn build(file: &str, raw: FileVehicle) -> Result<Vehicle<f64>, InputError> {
    let err = |path: &str, message: String| InputError::Field {
        file: file.into(),
        path: path.into(),
        message,
    };
    let mass = match (raw.mass.weight, raw.mass.mass) {
        (Some(w), None) => MassSpec::Weight(w),
        (None, Some(m)) => MassSpec::Mass(m),
        (Some(_), Some(_)) => {
            return Err(err(
                "mass",
                "give either `weight` or `mass`, not both".into(),
            ))
        }
        (None, None) => {
            return Err(err(
                "mass.weight",
                "missing: give `weight` or `mass`".into(),
            ))
        }
    };
    let air = match (raw.flight.altitude, raw.flight.density) {
        (Some(h), None) => Air::Altitude(h),
        (None, Some(d)) => Air::Density(d),
        (Some(_), Some(_)) => {
            return Err(err(
                "flight",
                "give either `altitude` or `density`, not both".into(),
            ))
        }
        (None, None) => {
            return Err(err(
                "flight.altitude",
                "missing: give `altitude` (ISA) or `density`".into(),
            ))
        }
    };
    let n_controls = raw.controls.len();
    let n_modes = raw.modes.len();
    let controls: Vec<Control<f64>> = raw
        .controls
        .into_iter()
        .map(|c| Control {
            name: c.name,
            description: c.description,
            cl: c.CL,
            cd: c.CD,
            cm: c.CM,
        })
        .collect();
    if let Some(n) = &raw.name {
        check_label(n, false).map_err(|m| err("name", m))?;
    }
    if let Some(d) = &raw.description {
        check_label(d, true).map_err(|m| err("description", m))?;
    }
    for (j, c) in controls.iter().enumerate() {
        check_control_name(&c.name).map_err(|m| err(&format!("controls[{j}].name"), m))?;
        if let Some(d) = &c.description {
            check_label(d, true).map_err(|m| err(&format!("controls[{j}].description"), m))?;
        }
        if controls[..j].iter().any(|o| o.name == c.name) {
            return Err(err(
                &format!("controls[{j}].name"),
                format!("duplicate control name `{}`", c.name),
            ));
        }
    }
    for (i, m) in raw.modes.iter().enumerate() {
        if let Some(n) = &m.name {
            check_label(n, false).map_err(|e| err(&format!("modes[{i}].name"), e))?;
        }
        if let Some(d) = &m.description {
            check_label(d, true).map_err(|e| err(&format!("modes[{i}].description"), e))?;
        }
    }
    let without: Vec<String> = raw
        .modes
        .iter()
        .enumerate()
        .filter(|(_, m)| m.pitch_slope.is_none())
        .map(|(i, _)| format!("modes[{i}]"))
        .collect();
    if !without.is_empty() && without.len() < n_modes {
        return Err(err(
            &format!("{}.pitch_slope", without[0]),
            format!(
                "missing on {} while other modes give it: the centerbody outputs q_cb and \
                 theta_cb (Eq. 48) need `pitch_slope` on every mode (or on none)",
                without.join(", ")
            ),
        ));
    }
    let mut modes = Vec::with_capacity(n_modes);
    for (i, m) in raw.modes.into_iter().enumerate() {
        for (field, len, want, what) in [
            ("CQ_eta", m.CQ_eta.len(), n_modes, "modes"),
            ("CQ_etadot", m.CQ_etadot.len(), n_modes, "modes"),
            ("CQ_delta", m.CQ_delta.len(), n_controls, "controls"),
        ] {
            if len != want {
                return Err(err(
                    &format!("modes[{i}].{field}"),
                    format!("expected {want} values (one per {what}), found {len}"),
                ));
            }
        }
        modes.push(Mode {
            name: m.name.unwrap_or_else(|| format!("mode {}", i + 1)),
            frequency_hz: m.frequency_hz,
            damping: m.damping,
            generalized_mass: m.generalized_mass,
            cl_eta: m.CL_eta,
            cl_etadot: m.CL_etadot,
            cm_eta: m.CM_eta,
            cm_etadot: m.CM_etadot,
            cq_alpha: m.CQ_alpha,
            cq_q: m.CQ_q,
            cq_eta: m.CQ_eta,
            cq_etadot: m.CQ_etadot,
            cq_delta: m.CQ_delta,
            pitch_slope: m.pitch_slope,
        });
    }
    let r = raw.rigid;
    let v = Vehicle {
        name: raw.name.unwrap_or_else(|| "aircraft".into()),
        units: raw.units,
        elastic_rates: raw.elastic_rates,
        reference: Reference {
            area: raw.reference.area,
            chord: raw.reference.chord,
            span: raw.reference.span,
        },
        mass: MassProps {
            mass,
            iyy: raw.mass.iyy,
        },
        flight: Flight {
            speed: raw.flight.speed,
            air,
        },
        rigid: Rigid {
            cl_alpha: r.CL_alpha,
            cl_q: r.CL_q,
            cm_alpha: r.CM_alpha,
            cm_q: r.CM_q,
            cd_0: r.CD_0,
            cd_alpha: r.CD_alpha,
            cd_q: r.CD_q,
        },
        controls,
        modes,
    };
    validate(&v).map_err(|(path, message)| err(&path, message))?;
    Ok(v)
}

/// The rule for control names (they are input names on the command line,
/// in CSV headers and study files): 1-40 characters, ASCII letters, digits,
/// `_`, `-`, `.` or `+`, starting with a letter.
pub const CONTROL_NAME_RULE: &str =
    "1-40 characters, ASCII letters, digits, `_`, `-`, `.` or `+`, \
     starting with a letter (e.g. `delta_3`); no spaces or commas";

/// Check a control name against [`CONTROL_NAME_RULE`].
pub fn check_control_name(name: &str) -> Result<(), String> {
    let ok = (1..=40).contains(&name.chars().count())
        && name.starts_with(|c: char| c.is_ascii_alphabetic())
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.' | '+'));
    if ok {
        Ok(())
    } else {
        Err(format!(
            "control name `{}` not allowed: {CONTROL_NAME_RULE}",
            crate::fmt::printable(name, 60)
        ))
    }
}

/// Check a free-text label (names, descriptions): no control characters
/// (newlines and tabs allowed in multi-line text), at most 200 characters
/// for a one-line label.
pub fn check_label(text: &str, multiline: bool) -> Result<(), String> {
    let bad = text
        .chars()
        .find(|c| c.is_control() && !(multiline && matches!(c, '\n' | '\t' | '\r')));
    if let Some(c) = bad {
        return Err(format!(
            "contains the control character {} (text must be printable{})",
            c.escape_unicode(),
            if multiline {
                "; newlines and tabs are allowed"
            } else {
                ", on one line"
            }
        ));
    }
    if !multiline && text.chars().count() > 200 {
        return Err("longer than 200 characters".into());
    }
    Ok(())
}

/// Check the values of a vehicle: every number finite, physical quantities
/// positive, altitude inside the ISA model, then the plausibility limits of
/// [`super::plausible`]. Returns the offending dotted path and what was
/// expected.
pub fn validate(v: &Vehicle<f64>) -> Result<(), (String, String)> {
    let mut problem: Option<(String, String)> = None;
    let to_m = v.units.length_to_m();
    v.map_named(&mut |name, x| {
        if problem.is_some() {
            return;
        }
        let field = name.rsplit('.').next().unwrap_or(name);
        let msg = if !x.is_finite() {
            Some(format!("expected a finite number, found {x}"))
        } else {
            match field {
                "area" | "chord" | "span" | "weight" | "mass" | "iyy" | "speed" | "density"
                | "frequency_hz" | "generalized_mass"
                    if *x <= 0.0 =>
                {
                    Some(format!("expected a positive number, found {}", sig(*x, 4)))
                }
                "damping" if !(0.0..1.0).contains(x) => Some(format!(
                    "expected a structural damping ratio in [0, 1), found {}",
                    sig(*x, 4)
                )),
                "altitude" if !(H_MIN..=H_MAX).contains(&(x * to_m)) => Some(format!(
                    "expected an altitude within the ISA model ({:.0} to {:.0} {}), found {}",
                    H_MIN / to_m,
                    H_MAX / to_m,
                    v.units.length(),
                    sig(*x, 4)
                )),
                _ => None,
            }
        };
        if let Some(m) = msg {
            problem = Some((name.to_string(), m));
        }
    });
    match problem {
        Some(p) => Err(p),
        None => super::plausible::check(v),
    }
}
