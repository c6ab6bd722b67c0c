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
use super::feedback::FileFeedback;
use super::file_geometry::{FileFlap, FileGeometry, FilePanels, FileSection, FileShape};
use super::geometry::DerivativeSource;
pub(crate) use super::parse::{
    check_keys, deserialize_tree, fields_of, nearest, parse_tree, read_named, read_text, Section,
};
use super::units::{RateConvention, Units};
use super::{Air, Control, Flight, MassProps, MassSpec, Mode, Reference, Rigid, Vehicle};
use crate::fmt::sig;
use serde::Deserialize;
use std::path::Path;
use thiserror::Error;

mod build;
use build::build;

/// Why an aircraft (or study) file could not be used.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum InputError {
    #[error("{file}: cannot read the file: {message}")]
    Io { file: String, message: String },
    /// `message` is the parser's (TOML's quotes the offending source
    /// line); `reason` is its reason and position (line, column) only,
    /// without source text ([`InputError::without_source`]).
    #[error("{file}: not valid {format}: {message}")]
    Syntax {
        file: String,
        format: &'static str,
        message: String,
        reason: String,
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

impl InputError {
    /// The error without quoted source text, for an answer to another
    /// process (the server's `load`): a syntax error gives the parser's
    /// reason and the line and column, not the offending line itself.
    pub fn without_source(self) -> InputError {
        match self {
            InputError::Syntax {
                file,
                format,
                reason,
                ..
            } => InputError::Syntax {
                file,
                format,
                message: reason.clone(),
                reason,
            },
            other => other,
        }
    }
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
    geometry: Option<FileGeometry>,
    #[serde(default)]
    feedback: Vec<FileFeedback>,
    six_dof: Option<FileSixDof>,
    lateral: Option<FileLateral>,
    gust: Option<FileGust>,
    #[serde(default)]
    loads: Vec<super::loads::FileLoad>,
}

/// `[six_dof]`: the switch and settings of the six-DOF models.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileSixDof {
    #[serde(default)]
    axes: super::Axes,
    alpha0_deg: Option<f64>,
    theta0_deg: Option<f64>,
    #[serde(default)]
    altitude: bool,
    #[serde(default)]
    heading: bool,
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
    x_cg: Option<f64>,
    ixx: Option<f64>,
    izz: Option<f64>,
    ixz: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileFlight {
    speed: f64,
    altitude: Option<f64>,
    density: Option<f64>,
    gravity: Option<f64>,
}

/// The serde type of a coefficient in the file: a number for the rows a
/// file must always give (serde reports them missing), else optional.
macro_rules! file_type {
    (Required) => {
        f64
    };
    ($other:ident) => {
        Option<f64>
    };
}

macro_rules! file_rigid {
    ($(($field:ident, $key:ident, $unit:ident, $presence:ident, $reach:ident, $doc:literal)),* $(,)?) => {
        /// `[rigid]`: the rows of [`names::RIGID`](super::names::RIGID).
        #[derive(Debug, Deserialize)]
        #[serde(deny_unknown_fields)]
        #[allow(non_snake_case)]
        struct FileRigid {
            $($key: file_type!($presence),)*
        }
    };
}
super::names::rigid_table!(file_rigid);

macro_rules! file_lateral_struct {
    ($name:ident, $what:literal, $(($field:ident, $key:ident, $unit:ident, $presence:ident, $reach:ident, $doc:literal)),* $(,)?) => {
        #[doc = $what]
        #[derive(Debug, Deserialize)]
        #[serde(deny_unknown_fields)]
        #[allow(non_snake_case)]
        struct $name {
            $($key: file_type!($presence),)*
        }
    };
}
macro_rules! file_lateral {
    ($($row:tt),* $(,)?) => {
        file_lateral_struct!(FileLateral, "`[lateral]`: the rows of [`names::LATERAL`](super::names::LATERAL).", $($row),*);
    };
}
macro_rules! file_control_lateral {
    ($($row:tt),* $(,)?) => {
        file_lateral_struct!(FileControlLateral, "A control's `lateral`: the rows of [`names::CONTROL_LATERAL`](super::names::CONTROL_LATERAL).", $($row),*);
    };
}
macro_rules! file_mode_lateral {
    ($($row:tt),* $(,)?) => {
        file_lateral_struct!(FileModeLateral, "A mode's `lateral`: the rows of [`names::MODE_LATERAL`](super::names::MODE_LATERAL).", $($row),*);
    };
}
super::names::lateral_table!(file_lateral);
super::names::control_lateral_table!(file_control_lateral);
super::names::mode_lateral_table!(file_mode_lateral);

macro_rules! file_control {
    ($(($field:ident, $key:ident, $unit:ident, $presence:ident, $reach:ident, $doc:literal)),* $(,)?) => {
        /// `[[controls]]`: name, description, the rows of
        /// [`names::CONTROL`](super::names::CONTROL), deflection limits.
        #[derive(Debug, Deserialize)]
        #[serde(deny_unknown_fields)]
        #[allow(non_snake_case)]
        struct FileControl {
            name: String,
            description: Option<String>,
            $($key: file_type!($presence),)*
            min_deg: Option<f64>,
            max_deg: Option<f64>,
            symmetry: Option<super::Symmetry>,
            lateral: Option<FileControlLateral>,
        }
    };
}
super::names::control_table!(file_control);

macro_rules! file_gust {
    ($(($field:ident, $key:ident, $unit:ident, $presence:ident, $reach:ident, $doc:literal)),* $(,)?) => {
        /// `[gust]`: the gust input's coefficients per rad of gust angle
        /// `w_gust / V`, the rows of [`names::CONTROL`](super::names::CONTROL)
        /// (with the modes' `CQ_gust`), and in six-DOF files its lateral
        /// table.
        #[derive(Debug, Deserialize)]
        #[serde(deny_unknown_fields)]
        #[allow(non_snake_case)]
        struct FileGust {
            $($key: Option<f64>,)*
            lateral: Option<FileControlLateral>,
        }
    };
}
super::names::control_table!(file_gust);

macro_rules! file_mode {
    (
        [$(($field:ident, $key:ident, $unit:ident, $presence:ident, $reach:ident, $doc:literal)),* $(,)?]
        [$(($afield:ident, $akey:ident, $over:ident, $aunit:ident, $apresence:ident, $areach:ident, $adoc:literal)),* $(,)?]
    ) => {
        /// `[[modes]]`: name, description, the rows of
        /// [`names::MODE`](super::names::MODE) and
        /// [`names::MODE_ARRAYS`](super::names::MODE_ARRAYS), pitch slope, shape.
        #[derive(Debug, Deserialize)]
        #[serde(deny_unknown_fields)]
        #[allow(non_snake_case)]
        struct FileMode {
            name: Option<String>,
            #[allow(dead_code)]
            description: Option<String>,
            $($key: file_type!($presence),)*
            $($akey: Option<Vec<f64>>,)*
            pitch_slope: Option<f64>,
            shape: Option<FileShape>,
            symmetry: Option<super::ModeSymmetry>,
            lateral: Option<FileModeLateral>,
        }
    };
}
super::names::mode_table!(file_mode);

// ---- key schema (for unknown-key hints) ------------------------------------

const REFERENCE: Section = Section {
    keys: fields_of::<FileReference>,
    children: &[],
};
const MASS: Section = Section {
    keys: fields_of::<FileMass>,
    children: &[],
};
const FLIGHT: Section = Section {
    keys: fields_of::<FileFlight>,
    children: &[],
};
const RIGID: Section = Section {
    keys: fields_of::<FileRigid>,
    children: &[],
};
const CONTROL: Section = Section {
    keys: fields_of::<FileControl>,
    children: &[("lateral", &CONTROL_LATERAL)],
};
const CONTROL_LATERAL: Section = Section {
    keys: fields_of::<FileControlLateral>,
    children: &[],
};
const GUST: Section = Section {
    keys: fields_of::<FileGust>,
    children: &[("lateral", &CONTROL_LATERAL)],
};
const MODE: Section = Section {
    keys: fields_of::<FileMode>,
    children: &[("shape", &SHAPE), ("lateral", &MODE_LATERAL)],
};
const MODE_LATERAL: Section = Section {
    keys: fields_of::<FileModeLateral>,
    children: &[],
};
const SIX_DOF: Section = Section {
    keys: fields_of::<FileSixDof>,
    children: &[],
};
const LATERAL: Section = Section {
    keys: fields_of::<FileLateral>,
    children: &[],
};
const SHAPE: Section = Section {
    keys: fields_of::<FileShape>,
    children: &[],
};
const STATION: Section = Section {
    keys: fields_of::<FileSection>,
    children: &[],
};
const PANELS: Section = Section {
    keys: fields_of::<FilePanels>,
    children: &[],
};
const FLAP: Section = Section {
    keys: fields_of::<FileFlap>,
    children: &[],
};
const GEOMETRY: Section = Section {
    keys: fields_of::<FileGeometry>,
    children: &[
        ("sections", &STATION),
        ("panels", &PANELS),
        ("flaps", &FLAP),
    ],
};
const FEEDBACK: Section = Section {
    keys: fields_of::<FileFeedback>,
    children: &[],
};
const LOADS: Section = Section {
    keys: fields_of::<super::loads::FileLoad>,
    children: &[],
};
pub(crate) const VEHICLE: Section = Section {
    keys: fields_of::<FileVehicle>,
    children: &[
        ("feedback", &FEEDBACK),
        ("loads", &LOADS),
        ("reference", &REFERENCE),
        ("mass", &MASS),
        ("flight", &FLIGHT),
        ("rigid", &RIGID),
        ("controls", &CONTROL),
        ("modes", &MODE),
        ("geometry", &GEOMETRY),
        ("six_dof", &SIX_DOF),
        ("lateral", &LATERAL),
        ("gust", &GUST),
    ],
};

/// The format a path's extension names, if any.
pub fn format_of(path: &Path) -> Option<FileFormat> {
    match path.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("toml") => Some(FileFormat::Toml),
        Some(e) if e.eq_ignore_ascii_case("json") => Some(FileFormat::Json),
        _ => None,
    }
}

/// An aircraft file as written: the vehicle with the file's own tables
/// (derived-table fields the file leaves out hold 0), before any
/// derivation, and the registry names of the table values it gives.
#[derive(Debug, Clone)]
pub struct Tabulated {
    pub vehicle: Vehicle<f64>,
    /// Names (`rigid.CL_alpha`, `controls[0].CL`, `modes[1].CQ_eta[2]`, ...)
    /// of the derivative-table values the file gives.
    pub given: Vec<String>,
}

/// Read an aircraft file without deriving its tables (what `flexdyn aero`
/// compares the derived values with).
pub fn load_tabulated(path: impl AsRef<Path>) -> Result<Tabulated, InputError> {
    let path = path.as_ref();
    let text = read_text(path)?;
    parse_tabulated(&path.display().to_string(), &text, format_of(path))
}

/// [`load_tabulated`] on text.
pub fn parse_tabulated(
    file: &str,
    text: &str,
    format: Option<FileFormat>,
) -> Result<Tabulated, InputError> {
    let (tree, _) = parse_tree(file, text, format)?;
    check_keys(file, &tree, &VEHICLE, "")?;
    let raw: FileVehicle = deserialize_tree(file, tree)?;
    build(file, raw)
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
    if name == super::GUST_INPUT {
        return Err(format!(
            "control name `{name}` not allowed: it names the gust input of every model"
        ));
    }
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
