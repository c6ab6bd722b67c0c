//! The one table of names: every coefficient of the aircraft file, declared
//! once, with its file key, unit, whether a file must give it, whether it
//! can reach the state matrix `A`, and a line of documentation.
//!
//! Each table is an "x-macro": `rigid_table!(view)` calls the macro `view`
//! with every row, and each view expands the rows into one thing the crate
//! needs. The views are:
//! - the [`Rigid`](super::Rigid), [`Control`](super::Control) and
//!   [`Mode`](super::Mode) struct fields (`vehicle/mod.rs`);
//! - the registry walk and dotted names ([`Vehicle::map_fields`](super::Vehicle::map_fields));
//! - the serde structs of the file, whose `deny_unknown_fields` key lists
//!   also give the unknown-key hints (`vehicle/file.rs`);
//! - the file writer (`vehicle/write.rs`);
//! - the metadata arrays [`RIGID`], [`CONTROL`], [`MODE`], [`MODE_ARRAYS`]
//!   below, from which the units ([`unit_of`]), the derived-from-geometry
//!   mask, the `A`-sparsity ([`crate::model::enters_state_matrix`]), the
//!   adjoint's local slots and the documentation's field tables come.
//!
//! Adding a coefficient is one row here plus its physics in `model`.
//!
//! Row format: `(field, KEY, Unit, Presence, Reach, "doc")` where `field` is
//! the Rust field of the vehicle struct and `KEY` the file key and registry
//! name (the string form comes from `stringify!`, so the name is written
//! once).

use super::units::{RateConvention, Units};
use super::ParamPath;

/// The unit of a coefficient, named in the vehicle's unit system by
/// [`Unit::name`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Unit {
    /// Per radian (angle and deflection derivatives).
    PerRad,
    /// Per `q cbar / 2V` (rigid rate derivatives).
    PerQhat,
    /// Per elastic rate in the file's `elastic_rates` convention.
    ElasticRate,
    /// Per unit of the modal coordinate `eta`.
    PerEta,
    /// Non-dimensional.
    None,
    /// Hertz.
    Hz,
    /// Mass times length squared (generalized mass, inertia).
    Inertia,
    /// Radian per unit `eta` (slopes of a mode shape).
    RadPerEta,
}

impl Unit {
    /// The unit's name in a unit system and elastic-rate convention.
    pub fn name(self, units: Units, rates: RateConvention) -> String {
        match self {
            Unit::PerRad => "per rad".into(),
            Unit::PerQhat => "per (q cbar/2V)".into(),
            Unit::ElasticRate => match rates {
                RateConvention::PerV => "per (rate/V)".into(),
                RateConvention::PerQhat => "per (rate cbar/2V)".into(),
            },
            Unit::PerEta => "per unit eta".into(),
            Unit::None => "-".into(),
            Unit::Hz => "Hz".into(),
            Unit::Inertia => units.inertia().into(),
            Unit::RadPerEta => "rad per unit eta".into(),
        }
    }
}

/// Whether an aircraft file must give a coefficient.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Presence {
    /// Always required.
    Required,
    /// Required with `derivatives = "tables"` (or without `[geometry]`);
    /// derived from the geometry otherwise (for a control or a
    /// `CQ_delta` entry: when the control is a flap of the geometry).
    Table,
    /// Optional, 0 when absent; never derived.
    Zero,
}

/// Which matrices of the linear model a coefficient can reach.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Reach {
    /// The state matrix `A` (and possibly others).
    A,
    /// The input matrix `B` only.
    B,
    /// The output matrix `C` only.
    C,
    /// None of them: trim only (absolute coefficients at `alpha = 0`).
    Trim,
}

/// One row of a coefficient table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub struct Coefficient {
    /// File key and last component of the registry name (`CL_etadot`).
    pub key: &'static str,
    pub unit: Unit,
    pub presence: Presence,
    pub reach: Reach,
    /// What the entries of an array coefficient run over (`None`: a scalar).
    pub over: Option<Over>,
    /// One line for the documentation's field tables.
    pub doc: &'static str,
}

/// What the entries of an array coefficient run over.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Over {
    /// One entry per mode `j`.
    Modes,
    /// One entry per control `j`.
    Controls,
}

macro_rules! over {
    (modes) => {
        Over::Modes
    };
    (controls) => {
        Over::Controls
    };
}

/// The rigid stability derivatives, `[rigid]` (paper Table 1); rate
/// derivatives per `q cbar / 2V`. Rows with `Reach::A` are the rigid
/// coefficients of the adjoint's local slots, in this order.
macro_rules! rigid_table {
    ($view:ident) => {
        $view! {
            (cl_alpha, CL_alpha, PerRad, Table, A, "lift-curve slope"),
            (cl_q, CL_q, PerQhat, Table, A, "lift due to pitch rate"),
            (cm_alpha, CM_alpha, PerRad, Table, A, "pitch stiffness"),
            (cm_q, CM_q, PerQhat, Table, A, "pitch damping"),
            (cd_0, CD_0, None, Zero, A, "drag at the trim condition"),
            (cd_alpha, CD_alpha, PerRad, Zero, A, "drag due to angle of attack"),
            (cd_q, CD_q, PerQhat, Zero, A, "drag due to pitch rate"),
            (cl_0, CL_0, None, Zero, Trim, "lift coefficient at alpha = 0, zero deflections and eta = 0 (absolute; trim only)"),
            (cm_0, CM_0, None, Zero, Trim, "pitching-moment coefficient at alpha = 0, zero deflections and eta = 0 (absolute; trim only)"),
        }
    };
}

/// The derivatives of one symmetric control, `[[controls]]`, per rad of
/// deflection. `Table` rows are derived when the control is a flap of a
/// geometry-derived file.
macro_rules! control_table {
    ($view:ident) => {
        $view! {
            (cl, CL, PerRad, Table, B, "lift due to deflection"),
            (cd, CD, PerRad, Zero, B, "drag due to deflection"),
            (cm, CM, PerRad, Table, B, "pitching moment due to deflection"),
        }
    };
}

/// The coefficients of one elastic mode, `[[modes]]` (paper Table 1,
/// Table C): first the scalars, then the arrays `(field, KEY, over, Unit,
/// Presence, Reach, "doc")`, `over` being what the entries run over
/// (`modes` or `controls`). Rows with `Reach::A` are the modal coefficients
/// of the adjoint's local slots, in this order.
macro_rules! mode_table {
    ($view:ident) => {
        $view! {
            [
                (frequency_hz, frequency_hz, Hz, Required, A, "natural frequency"),
                (damping, damping, None, Required, A, "structural damping ratio, in [0, 1)"),
                (generalized_mass, generalized_mass, Inertia, Required, A, "generalized mass"),
                (cl_eta, CL_eta, PerEta, Table, A, "lift due to the modal displacement"),
                (cl_etadot, CL_etadot, ElasticRate, Table, A, "lift due to the modal rate"),
                (cm_eta, CM_eta, PerEta, Table, A, "pitching moment due to the modal displacement"),
                (cm_etadot, CM_etadot, ElasticRate, Table, A, "pitching moment due to the modal rate"),
                (cq_alpha, CQ_alpha, PerRad, Table, A, "generalized force due to angle of attack"),
                (cq_q, CQ_q, ElasticRate, Table, A, "generalized force due to pitch rate"),
                (cq_0, CQ_0, None, Zero, Trim, "generalized force at alpha = 0, zero deflections and eta = 0 (absolute; trim only)"),
            ]
            [
                (cq_eta, CQ_eta, modes, PerEta, Table, A, "generalized force due to the displacement of each mode j"),
                (cq_etadot, CQ_etadot, modes, ElasticRate, Table, A, "generalized force due to the rate of each mode j"),
                (cq_delta, CQ_delta, controls, PerRad, Table, B, "generalized force due to the deflection of each control j"),
            ]
        }
    };
}

pub(crate) use {control_table, mode_table, rigid_table};

/// The metadata view: a `&[Coefficient]` of a table's rows.
macro_rules! coefficients {
    ($(($field:ident, $key:ident, $unit:ident, $presence:ident, $reach:ident, $doc:literal)),* $(,)?) => {
        &[$(Coefficient {
            key: stringify!($key),
            unit: Unit::$unit,
            presence: Presence::$presence,
            reach: Reach::$reach,
            over: None,
            doc: $doc,
        }),*]
    };
}
macro_rules! mode_scalars {
    ([$($row:tt),* $(,)?] [$($arr:tt),* $(,)?]) => {
        coefficients!($($row),*)
    };
}
macro_rules! mode_arrays {
    ([$($row:tt),* $(,)?] [$(($field:ident, $key:ident, $over:ident, $unit:ident, $presence:ident, $reach:ident, $doc:literal)),* $(,)?]) => {
        &[$(Coefficient {
            key: stringify!($key),
            unit: Unit::$unit,
            presence: Presence::$presence,
            reach: Reach::$reach,
            over: Some(over!($over)),
            doc: $doc,
        }),*]
    };
}

/// `[rigid]`, in registry order.
pub const RIGID: &[Coefficient] = rigid_table!(coefficients);
/// `[[controls]]` derivatives, in registry order.
pub const CONTROL: &[Coefficient] = control_table!(coefficients);
/// `[[modes]]` scalar coefficients, in registry order.
pub const MODE: &[Coefficient] = mode_table!(mode_scalars);
/// `[[modes]]` array coefficients, in registry order.
pub const MODE_ARRAYS: &[Coefficient] = mode_table!(mode_arrays);

/// The registry names of the rigid rows, `rigid.<KEY>` (static, for
/// [`ParamPath::Field`]).
macro_rules! rigid_paths {
    ($(($field:ident, $key:ident, $unit:ident, $presence:ident, $reach:ident, $doc:literal)),* $(,)?) => {
        &[$(concat!("rigid.", stringify!($key))),*]
    };
}
/// `rigid.<KEY>` for every row of [`RIGID`], in the same order.
pub const RIGID_PATHS: &[&str] = rigid_table!(rigid_paths);

/// The SEA (and rigid) non-dimensional derivatives that a 4-state model
/// gives back (paper Tables 6 and 12): the first four rows of [`RIGID`].
pub fn recovered_rigid() -> &'static [Coefficient] {
    &RIGID[..4]
}

/// The derivative outputs a model has, for messages: the recovered rigid
/// keys, then `CL_<control>` and `CM_<control>` (`CL_alpha, CL_q, ...`).
pub fn derivative_outputs() -> String {
    let keys: Vec<&str> = recovered_rigid().iter().map(|c| c.key).collect();
    format!("{}, CL_<control>, CM_<control>", keys.join(", "))
}

/// The table row of a registry path, if it is a table coefficient (a rigid,
/// control or modal coefficient or a modal array entry).
pub fn coefficient(path: ParamPath) -> Option<&'static Coefficient> {
    match path {
        ParamPath::Field(f) => {
            let k = RIGID_PATHS.iter().position(|p| *p == f)?;
            Some(&RIGID[k])
        }
        ParamPath::Control(_, f) => CONTROL.iter().find(|c| c.key == f),
        ParamPath::Mode(_, f) => MODE.iter().find(|c| c.key == f),
        ParamPath::ModeEntry(_, f, _) => MODE_ARRAYS.iter().find(|c| c.key == f),
        _ => None,
    }
}

/// Whether a registry path is an entry of a modal array over the controls
/// (`modes[i].CQ_delta[j]`), whose `j` is a control.
pub fn over_controls(path: ParamPath) -> bool {
    matches!(path, ParamPath::ModeEntry(..))
        && coefficient(path).is_some_and(|c| c.over == Some(Over::Controls))
}

/// The index of a table coefficient in its table ([`RIGID`], [`CONTROL`],
/// [`MODE`] or [`MODE_ARRAYS`]).
pub fn row(path: ParamPath) -> Option<usize> {
    match path {
        ParamPath::Field(f) => RIGID_PATHS.iter().position(|p| *p == f),
        ParamPath::Control(_, f) => CONTROL.iter().position(|c| c.key == f),
        ParamPath::Mode(_, f) => MODE.iter().position(|c| c.key == f),
        ParamPath::ModeEntry(_, f, _) => MODE_ARRAYS.iter().position(|c| c.key == f),
        _ => None,
    }
}

/// The unit of a registry parameter from the last component of its name
/// (`CL_etadot`, `iyy`, `plunge`; the keys of all tables are distinct): the
/// table's unit for a coefficient, the quantity's unit for references,
/// masses, flight condition, geometry and feedback.
pub fn unit_of(field: &str, units: Units, rates: RateConvention) -> String {
    if let Some(c) = [RIGID, CONTROL, MODE, MODE_ARRAYS]
        .into_iter()
        .flatten()
        .find(|c| c.key == field)
    {
        return c.unit.name(units, rates);
    }
    match field {
        "area" => units.area().into(),
        "chord" | "span" | "altitude" | "y" | "x_le" | "x_ref" | "y_in" | "y_out" | "x_axis" => {
            units.length().into()
        }
        "plunge" => format!("{} per unit eta", units.length()),
        "twist" | "pitch_slope" => Unit::RadPerEta.name(units, rates),
        "chord_fraction" | "mach" => "-".into(),
        "weight" => units.force().into(),
        "mass" => units.mass().into(),
        "iyy" => units.inertia().into(),
        "speed" => units.speed().into(),
        "density" => units.density().into(),
        "gain" => "rad per unit of the output".into(),
        _ => "-".into(),
    }
}

/// The file keys of a table (what the field tables of the documentation
/// list, and the unknown-key hints offer).
pub fn keys(table: &[Coefficient]) -> impl Iterator<Item = &'static str> + '_ {
    table.iter().map(|c| c.key)
}

/// The coefficient tables as Markdown, one table per section, for the
/// aircraft-file reference (`docs/aircraft-file.md` holds this text between
/// its `coefficient-tables` markers, and a test keeps the two equal).
/// Units are those of `units = "us"` with `elastic_rates = "per_V"`.
pub fn markdown_tables() -> String {
    let mut s = String::new();
    for (section, table) in [
        ("`[rigid]`", RIGID),
        ("`[[controls]]`", CONTROL),
        ("`[[modes]]`", MODE),
        ("`[[modes]]` arrays", MODE_ARRAYS),
    ] {
        s.push_str(&format!(
            "\n{section}\n\n| key | unit | in the file | reaches | meaning |\n|---|---|---|---|---|\n"
        ));
        for c in table {
            let key = match c.over {
                Some(Over::Modes) => format!("`{}` (one per mode)", c.key),
                Some(Over::Controls) => format!("`{}` (one per control)", c.key),
                None => format!("`{}`", c.key),
            };
            let presence = match c.presence {
                Presence::Required => "required",
                Presence::Table => "required unless derived from `[geometry]`",
                Presence::Zero => "optional, 0",
            };
            let reach = match c.reach {
                Reach::A => "A",
                Reach::B => "B",
                Reach::C => "C",
                Reach::Trim => "trim only",
            };
            s.push_str(&format!(
                "| {key} | {} | {presence} | {reach} | {} |\n",
                c.unit.name(Units::Us, RateConvention::PerV),
                c.doc
            ));
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_key_is_declared_once_in_all_tables() {
        let all: Vec<&str> = [RIGID, CONTROL, MODE, MODE_ARRAYS]
            .into_iter()
            .flatten()
            .map(|c| c.key)
            .collect();
        for (k, key) in all.iter().enumerate() {
            assert!(!all[..k].contains(key), "{key} declared twice");
        }
    }

    #[test]
    fn paths_find_their_rows() {
        assert_eq!(
            coefficient(ParamPath::Field("rigid.CM_q")).map(|c| c.unit),
            Some(Unit::PerQhat)
        );
        assert_eq!(row(ParamPath::Mode(3, "CQ_q")), Some(8));
        assert_eq!(row(ParamPath::ModeEntry(0, "CQ_delta", 2)), Some(2));
        assert!(coefficient(ParamPath::Field("mass.iyy")).is_none());
        assert_eq!(
            unit_of("CL_etadot", Units::Us, RateConvention::PerQhat),
            "per (rate cbar/2V)"
        );
    }
}
