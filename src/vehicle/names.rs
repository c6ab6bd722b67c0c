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
    /// Per `p b / 2V` or `r b / 2V` (rigid lateral rate derivatives).
    PerPhat,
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
            Unit::PerPhat => "per (rate b/2V)".into(),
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
    /// Optional, 0 when absent, with `derivatives = "tables"`; derived
    /// from the geometry otherwise (the lateral rows of a six-DOF file that
    /// the lattice gives: rolling moments, the yawing moments of induced
    /// drag, the modes' roll- and yaw-rate generalized forces).
    TableZero,
    /// Optional, 0 when absent; never derived.
    Zero,
    /// Required when the file has a `[gust]` table (the gust input's
    /// coefficients, which replace its default column), absent otherwise.
    Gust,
}

impl Presence {
    /// Whether the aero layer derives the row from a geometry
    /// ([`Presence::Table`] or [`Presence::TableZero`]).
    pub fn derivable(self) -> bool {
        matches!(self, Presence::Table | Presence::TableZero)
    }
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
                (cq_gust, CQ_gust, PerRad, Gust, B, "generalized force per rad of gust angle w_gust / V"),
            ]
            [
                (cq_eta, CQ_eta, modes, PerEta, Table, A, "generalized force due to the displacement of each mode j"),
                (cq_etadot, CQ_etadot, modes, ElasticRate, Table, A, "generalized force due to the rate of each mode j"),
                (cq_delta, CQ_delta, controls, PerRad, Table, B, "generalized force due to the deflection of each control j"),
            ]
        }
    };
}

/// The rigid lateral-directional derivatives of a six-DOF file, `[lateral]`
/// (side force, rolling and yawing moment; rates per `p b / 2V`, `r b / 2V`;
/// moments normalized by `qbar S b`). Separate tables keep the rolling
/// moment `Cl_*` apart from the lift `CL_*`: no table holds two keys that
/// differ only by letter case.
macro_rules! lateral_table {
    ($view:ident) => {
        $view! {
            (cy_beta, CY_beta, PerRad, Required, A, "side force due to sideslip"),
            (cy_p, CY_p, PerPhat, Zero, A, "side force due to roll rate"),
            (cy_r, CY_r, PerPhat, Zero, A, "side force due to yaw rate"),
            (croll_beta, Cl_beta, PerRad, Required, A, "rolling moment due to sideslip (dihedral effect)"),
            (croll_p, Cl_p, PerPhat, Table, A, "roll damping"),
            (croll_r, Cl_r, PerPhat, TableZero, A, "rolling moment due to yaw rate"),
            (cn_beta, Cn_beta, PerRad, Required, A, "yawing moment due to sideslip (weathercock stability)"),
            (cn_p, Cn_p, PerPhat, TableZero, A, "yawing moment due to roll rate"),
            (cn_r, Cn_r, PerPhat, Required, A, "yaw damping"),
        }
    };
}

/// The lateral derivatives of one control of a six-DOF file, the control's
/// `lateral = { .. }` table, per rad of deflection (moments by `qbar S b`).
macro_rules! control_lateral_table {
    ($view:ident) => {
        $view! {
            (cy, CY, PerRad, Zero, B, "side force due to deflection"),
            (croll, Cl, PerRad, TableZero, B, "rolling moment due to deflection"),
            (cn, Cn, PerRad, TableZero, B, "yawing moment due to deflection"),
        }
    };
}

/// The lateral coefficients of one elastic mode of a six-DOF file, the
/// mode's `lateral = { .. }` table: side force and moments due to the
/// modal displacement and rate, and the generalized force due to sideslip,
/// roll and yaw rate (normalized by `qbar S b`; every rate in the file's
/// `elastic_rates` convention, as the longitudinal `CQ_q`).
macro_rules! mode_lateral_table {
    ($view:ident) => {
        $view! {
            (cy_eta, CY_eta, PerEta, Zero, A, "side force due to the modal displacement"),
            (cy_etadot, CY_etadot, ElasticRate, Zero, A, "side force due to the modal rate"),
            (croll_eta, Cl_eta, PerEta, TableZero, A, "rolling moment due to the modal displacement"),
            (croll_etadot, Cl_etadot, ElasticRate, TableZero, A, "rolling moment due to the modal rate"),
            (cn_eta, Cn_eta, PerEta, TableZero, A, "yawing moment due to the modal displacement"),
            (cn_etadot, Cn_etadot, ElasticRate, TableZero, A, "yawing moment due to the modal rate"),
            (cq_beta, CQ_beta, PerRad, Zero, A, "generalized force due to sideslip (by qbar S b)"),
            (cq_p, CQ_p, ElasticRate, TableZero, A, "generalized force due to roll rate (by qbar S b)"),
            (cq_r, CQ_r, ElasticRate, TableZero, A, "generalized force due to yaw rate (by qbar S b)"),
            (roll_slope, roll_slope, RadPerEta, Zero, C, "roll rotation at the centerbody sensor, right wing down positive (the p_cb output)"),
        }
    };
}

pub(crate) use {
    control_lateral_table, control_table, lateral_table, mode_lateral_table, mode_table,
    rigid_table,
};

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
/// `[lateral]` (six-DOF files), in registry order.
pub const LATERAL: &[Coefficient] = lateral_table!(coefficients);
/// A control's `lateral` table (six-DOF files), in registry order.
pub const CONTROL_LATERAL: &[Coefficient] = control_lateral_table!(coefficients);
/// A mode's `lateral` table (six-DOF files), in registry order.
pub const MODE_LATERAL: &[Coefficient] = mode_lateral_table!(coefficients);

/// Every coefficient table: the longitudinal ones, then the lateral ones.
pub const ALL: [&[Coefficient]; 7] = [
    RIGID,
    CONTROL,
    MODE,
    MODE_ARRAYS,
    LATERAL,
    CONTROL_LATERAL,
    MODE_LATERAL,
];

/// The registry path `lateral.<key>` of a row of [`LATERAL`].
pub fn lateral_path(key: &'static str) -> ParamPath {
    match LATERAL.iter().position(|c| c.key == key) {
        Some(k) => ParamPath::Field(LATERAL_PATHS[k]),
        None => ParamPath::Field("lateral"),
    }
}

macro_rules! lateral_fields {
    ($(($field:ident, $key:ident, $unit:ident, $presence:ident, $reach:ident, $doc:literal)),* $(,)?) => {
        &[$((stringify!($key), concat!("lateral.", stringify!($key)))),*]
    };
}
/// `(key, "lateral.<key>")` of the control and mode lateral tables.
const LATERAL_FIELDS: &[&[(&str, &str)]] = &[
    control_lateral_table!(lateral_fields),
    mode_lateral_table!(lateral_fields),
];

/// The registry field `lateral.<key>` of a control's or a mode's lateral
/// row (static: [`ParamPath`] holds `&'static str`).
pub fn lateral_field(key: &'static str) -> &'static str {
    LATERAL_FIELDS
        .iter()
        .flat_map(|t| t.iter())
        .find(|(k, _)| *k == key)
        .map_or("lateral", |(_, f)| *f)
}

/// The prefix of the registry fields of a control's and a mode's lateral
/// table (`controls[j].lateral.Cl`, `modes[i].lateral.CQ_p`).
pub const LATERAL_PREFIX: &str = "lateral.";

/// The registry names of the rigid rows, `rigid.<KEY>` (static, for
/// [`ParamPath::Field`]).
macro_rules! rigid_paths {
    ($(($field:ident, $key:ident, $unit:ident, $presence:ident, $reach:ident, $doc:literal)),* $(,)?) => {
        &[$(concat!("rigid.", stringify!($key))),*]
    };
}
/// `rigid.<KEY>` for every row of [`RIGID`], in the same order.
pub const RIGID_PATHS: &[&str] = rigid_table!(rigid_paths);

macro_rules! lateral_paths {
    ($(($field:ident, $key:ident, $unit:ident, $presence:ident, $reach:ident, $doc:literal)),* $(,)?) => {
        &[$(concat!("lateral.", stringify!($key))),*]
    };
}
/// `lateral.<KEY>` for every row of [`LATERAL`], in the same order.
pub const LATERAL_PATHS: &[&str] = lateral_table!(lateral_paths);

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
        ParamPath::Field(f) => match RIGID_PATHS.iter().position(|p| *p == f) {
            Some(k) => Some(&RIGID[k]),
            None => {
                let k = LATERAL_PATHS.iter().position(|p| *p == f)?;
                Some(&LATERAL[k])
            }
        },
        ParamPath::Control(_, f) => match f.strip_prefix(LATERAL_PREFIX) {
            Some(f) => CONTROL_LATERAL.iter().find(|c| c.key == f),
            None => CONTROL.iter().find(|c| c.key == f),
        },
        ParamPath::Mode(_, f) => match f.strip_prefix(LATERAL_PREFIX) {
            Some(f) => MODE_LATERAL.iter().find(|c| c.key == f),
            None => MODE.iter().find(|c| c.key == f),
        },
        ParamPath::ModeEntry(_, f, _) => MODE_ARRAYS.iter().find(|c| c.key == f),
        // the gust input's coefficients are a control's rows
        ParamPath::Gust(f) => match f.strip_prefix(LATERAL_PREFIX) {
            Some(f) => CONTROL_LATERAL.iter().find(|c| c.key == f),
            None => CONTROL.iter().find(|c| c.key == f),
        },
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
/// [`MODE`] or [`MODE_ARRAYS`]; `None` for the lateral tables).
pub fn row(path: ParamPath) -> Option<usize> {
    match path {
        ParamPath::Control(_, f) | ParamPath::Mode(_, f) if f.starts_with(LATERAL_PREFIX) => None,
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
    let field = field.strip_prefix(LATERAL_PREFIX).unwrap_or(field);
    if let Some(c) = ALL.into_iter().flatten().find(|c| c.key == field) {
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
        "iyy" | "ixx" | "izz" | "ixz" => units.inertia().into(),
        "alpha0_deg" | "theta0_deg" => "deg".into(),
        "gravity" => units.acceleration().into(),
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
        ("`[lateral]` (six-DOF)", LATERAL),
        (
            "`[[controls]]` `lateral = { .. }` (six-DOF)",
            CONTROL_LATERAL,
        ),
        ("`[[modes]]` `lateral = { .. }` (six-DOF)", MODE_LATERAL),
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
                Presence::TableZero => "optional, 0; derived from `[geometry]` when it derives",
                Presence::Zero => "optional, 0",
                Presence::Gust => "with `[gust]` only, then required",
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
        let all: Vec<&str> = ALL.into_iter().flatten().map(|c| c.key).collect();
        for (k, key) in all.iter().enumerate() {
            assert!(!all[..k].contains(key), "{key} declared twice");
        }
        // and no table holds two keys that differ only by letter case
        for table in ALL {
            for (k, c) in table.iter().enumerate() {
                assert!(
                    !table[..k].iter().any(|o| o.key.eq_ignore_ascii_case(c.key)),
                    "{} differs from another key of its table only by case",
                    c.key
                );
            }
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
