//! Step 4 of loading: validate the deserialized file and build the
//! [`Vehicle<f64>`] with the record of which fields were given.

use super::*;
use crate::vehicle::names::{self, Presence};

/// One coefficient from the file by its row's [`Presence`]: given (recorded
/// in `given`), derived from the geometry (0 until derived), 0 by default,
/// or missing.
fn take(
    given: &mut Vec<String>,
    path: String,
    x: impl Into<Option<f64>>,
    presence: Presence,
    derived: bool,
    missing: impl FnOnce(&str) -> InputError,
) -> Result<f64, InputError> {
    match (x.into(), presence) {
        (Some(v), _) => {
            given.push(path);
            Ok(v)
        }
        (None, Presence::Table) if derived => Ok(0.0),
        (None, Presence::Zero | Presence::TableZero) => Ok(0.0),
        // checked against the [gust] table by `build_gust`
        (None, Presence::Gust) => Ok(0.0),
        (None, _) => Err(missing(&path)),
    }
}

/// `[rigid]` from the file, row by row ([`names::RIGID`]).
macro_rules! build_rigid {
    ($(($field:ident, $key:ident, $unit:ident, $presence:ident, $reach:ident, $doc:literal)),* $(,)?) => {
        fn build_rigid(
            r: FileRigid,
            given: &mut Vec<String>,
            derive: bool,
            missing: &impl Fn(&str) -> InputError,
        ) -> Result<Rigid<f64>, InputError> {
            Ok(Rigid {
                $($field: take(
                    given,
                    concat!("rigid.", stringify!($key)).into(),
                    r.$key,
                    Presence::$presence,
                    derive,
                    missing,
                )?,)*
            })
        }
    };
}
names::rigid_table!(build_rigid);

/// The derivatives of control `j` ([`names::CONTROL`]); `flap`: derived
/// from the geometry.
macro_rules! control_coefficients {
    ($(($field:ident, $key:ident, $unit:ident, $presence:ident, $reach:ident, $doc:literal)),* $(,)?) => {
        fn build_control(
            c: FileControl,
            j: usize,
            (min_deg, max_deg): (f64, f64),
            given: &mut Vec<String>,
            flap: bool,
            missing: &impl Fn(&str) -> InputError,
        ) -> Result<Control<f64>, InputError> {
            Ok(Control {
                min_deg,
                max_deg,
                symmetry: Default::default(),
                lateral: None,
                $($field: take(
                    given,
                    format!(concat!("controls[{}].", stringify!($key)), j),
                    c.$key,
                    Presence::$presence,
                    flap,
                    missing,
                )?,)*
                name: c.name,
                description: c.description,
            })
        }
    };
}
names::control_table!(control_coefficients);

/// The gust input's coefficients of `[gust]` ([`names::CONTROL`], per rad
/// of gust angle): `CL` and `CM` required, `CD` 0 when absent.
macro_rules! gust_coefficients {
    ($(($field:ident, $key:ident, $unit:ident, $presence:ident, $reach:ident, $doc:literal)),* $(,)?) => {
        fn gust_table(
            g: &FileGust,
            given: &mut Vec<String>,
            missing: &impl Fn(&str) -> InputError,
        ) -> Result<Control<f64>, InputError> {
            Ok(Control {
                name: crate::vehicle::GUST_INPUT.into(),
                description: None,
                min_deg: crate::vehicle::DEFAULT_MIN_DEG,
                max_deg: crate::vehicle::DEFAULT_MAX_DEG,
                symmetry: Default::default(),
                lateral: None,
                $($field: take(
                    given,
                    concat!("gust.", stringify!($key)).into(),
                    g.$key,
                    Presence::$presence,
                    false,
                    missing,
                )?,)*
            })
        }
    };
}
names::control_table!(gust_coefficients);

/// `[gust]` and the modes' `CQ_gust`, checked: with the table every mode
/// gives `CQ_gust` ([`Presence::Gust`]), without it none does; its
/// lateral table only in six-DOF files (zero when a six-DOF file leaves it
/// out).
fn build_gust(
    raw: Option<FileGust>,
    six_dof: bool,
    n_modes: usize,
    given: &mut Vec<String>,
    err: &impl Fn(&str, String) -> InputError,
) -> Result<Option<Control<f64>>, InputError> {
    // the modes' gust rows (`CQ_gust`): every (mode, key) the file gives
    let keys: Vec<&str> = names::MODE
        .iter()
        .filter(|c| c.presence == Presence::Gust)
        .map(|c| c.key)
        .collect();
    let cells = (0..n_modes).flat_map(|i| keys.iter().map(move |k| (i, *k)));
    let given_cell =
        |given: &[String], (i, k): (usize, &str)| given.contains(&format!("modes[{i}].{k}"));
    let Some(g) = raw else {
        if let Some((i, k)) = cells.clone().find(|c| given_cell(given, *c)) {
            return Err(err(
                &format!("modes[{i}].{k}"),
                "a gust coefficient without a [gust] table: give the gust input's CL, CD, CM in \
                 [gust] (they replace its default column), or leave it out"
                    .into(),
            ));
        }
        return Ok(None);
    };
    let missing = |path: &str| err(path, "missing (required in [gust])".into());
    let mut gust = gust_table(&g, given, &missing)?;
    if let Some((i, k)) = cells.clone().find(|c| !given_cell(given, *c)) {
        return Err(err(
            &format!("modes[{i}].{k}"),
            "missing (required on every mode with a [gust] table: the gust column replaces the \
             default, its modal rows included)"
                .into(),
        ));
    }
    gust.lateral =
        match (g.lateral, six_dof) {
            (Some(_), false) => return Err(err(
                "gust.lateral",
                "a six-DOF field: add a [six_dof] section (the models are longitudinal without it)"
                    .into(),
            )),
            (Some(t), true) => Some(build_control_lateral(
                t,
                "gust.lateral.",
                given,
                false,
                &|p: &str| err(p, "missing (required in [gust].lateral)".into()),
            )?),
            (None, true) => Some(crate::vehicle::ControlLateral::zero()),
            (None, false) => None,
        };
    Ok(Some(gust))
}

/// The scalar coefficients of mode `i` ([`names::MODE`]) and its arrays
/// ([`names::MODE_ARRAYS`]) as they come from the file.
macro_rules! mode_coefficients {
    (
        [$(($field:ident, $key:ident, $unit:ident, $presence:ident, $reach:ident, $doc:literal)),* $(,)?]
        [$(($afield:ident, $akey:ident, $over:ident, $aunit:ident, $apresence:ident, $areach:ident, $adoc:literal)),* $(,)?]
    ) => {
        /// A mode's coefficients with its arrays still to be checked.
        struct ModeValues {
            $($field: f64,)*
            arrays: Vec<(&'static str, Option<Vec<f64>>)>,
        }
        fn mode_values(
            m: &mut FileMode,
            i: usize,
            given: &mut Vec<String>,
            derive: bool,
            missing: &impl Fn(&str) -> InputError,
        ) -> Result<ModeValues, InputError> {
            Ok(ModeValues {
                $($field: take(
                    given,
                    format!(concat!("modes[{}].", stringify!($key)), i),
                    m.$key,
                    Presence::$presence,
                    derive,
                    missing,
                )?,)*
                arrays: vec![$((stringify!($akey), m.$akey.take()),)*],
            })
        }
        fn build_mode(
            name: String,
            c: ModeValues,
            mut arrays: Vec<Vec<f64>>,
            pitch_slope: Option<f64>,
            shape: Option<crate::vehicle::ModeShape<f64>>,
        ) -> Mode<f64> {
            // one array per row, in table order
            let mut arrays = arrays.drain(..);
            Mode {
                name,
                $($field: c.$field,)*
                $($afield: arrays.next().unwrap_or_default(),)*
                pitch_slope,
                shape,
                symmetry: None,
                lateral: None,
            }
        }
    };
}
names::mode_table!(mode_coefficients);

macro_rules! lateral_builder {
    ($fn_name:ident, $file_ty:ident, $ty:ident, $(($field:ident, $key:ident, $unit:ident, $presence:ident, $reach:ident, $doc:literal)),* $(,)?) => {
        /// A lateral table from the file, row by row; `prefix` makes the
        /// dotted names (`lateral.`, `controls[2].lateral.`).
        fn $fn_name(
            t: $file_ty,
            prefix: &str,
            given: &mut Vec<String>,
            derive: bool,
            missing: &impl Fn(&str) -> InputError,
        ) -> Result<crate::vehicle::$ty<f64>, InputError> {
            Ok(crate::vehicle::$ty {
                $($field: take(
                    given,
                    format!(concat!("{}", stringify!($key)), prefix),
                    t.$key,
                    Presence::$presence,
                    derive,
                    missing,
                )?,)*
            })
        }
    };
}
macro_rules! build_lateral_rigid {
    ($($row:tt),* $(,)?) => { lateral_builder!(build_lateral, FileLateral, Lateral, $($row),*); };
}
macro_rules! build_lateral_control {
    ($($row:tt),* $(,)?) => { lateral_builder!(build_control_lateral, FileControlLateral, ControlLateral, $($row),*); };
}
macro_rules! build_lateral_mode {
    ($($row:tt),* $(,)?) => { lateral_builder!(build_mode_lateral, FileModeLateral, ModeLateral, $($row),*); };
}
names::lateral_table!(build_lateral_rigid);
names::control_lateral_table!(build_lateral_control);
names::mode_lateral_table!(build_lateral_mode);

/// The six-DOF parts of a file, checked (`None`: a longitudinal file, and
/// then none of them may be given).
struct SixDofParts {
    six_dof: crate::vehicle::SixDof<f64>,
    controls: Vec<(
        crate::vehicle::Symmetry,
        crate::vehicle::ControlLateral<f64>,
    )>,
    modes: Vec<(
        Option<crate::vehicle::ModeSymmetry>,
        crate::vehicle::ModeLateral<f64>,
    )>,
}

/// `derive`: the file derives its tables from its geometry, whose flaps
/// drive the controls `flap_controls` (their lateral rows are derived too).
fn six_dof_parts(
    raw: &mut FileVehicle,
    given: &mut Vec<String>,
    err: &impl Fn(&str, String) -> InputError,
    derive: bool,
    flap_controls: &[String],
) -> Result<Option<SixDofParts>, InputError> {
    use crate::vehicle::{Axes, ControlLateral, ModeLateral, SixDof};
    let Some(sd) = raw.six_dof.take() else {
        // a longitudinal file: no lateral data anywhere
        let needs = |path: &str| {
            err(
                path,
                "a six-DOF field: add a [six_dof] section (the models are longitudinal without it)"
                    .into(),
            )
        };
        if raw.lateral.is_some() {
            return Err(needs("lateral"));
        }
        for (key, x) in [
            ("ixx", raw.mass.ixx),
            ("izz", raw.mass.izz),
            ("ixz", raw.mass.ixz),
        ] {
            if x.is_some() {
                return Err(needs(&format!("mass.{key}")));
            }
        }
        for (j, c) in raw.controls.iter().enumerate() {
            if c.lateral.is_some() {
                return Err(needs(&format!("controls[{j}].lateral")));
            }
            if c.symmetry.is_some() {
                return Err(needs(&format!("controls[{j}].symmetry")));
            }
        }
        for (i, m) in raw.modes.iter().enumerate() {
            if m.lateral.is_some() {
                return Err(needs(&format!("modes[{i}].lateral")));
            }
            if m.symmetry.is_some() {
                return Err(needs(&format!("modes[{i}].symmetry")));
            }
        }
        return Ok(None);
    };
    let missing6 = |path: &str| err(path, "missing (required with [six_dof])".into());
    let Some(lat) = raw.lateral.take() else {
        return Err(err(
            "lateral",
            "missing: a [six_dof] file needs the rigid lateral-directional derivatives \
             ([lateral] with CY_beta, Cl_beta, Cl_p, Cn_beta, Cn_r, ...)"
                .into(),
        ));
    };
    let lateral = build_lateral(lat, "lateral.", given, derive, &missing6)?;
    let (Some(ixx), Some(izz)) = (raw.mass.ixx, raw.mass.izz) else {
        let key = if raw.mass.ixx.is_none() { "ixx" } else { "izz" };
        return Err(missing6(&format!("mass.{key}")));
    };
    let ixz = raw.mass.ixz.unwrap_or(0.0);
    for (key, x) in [("ixx", ixx), ("izz", izz), ("ixz", ixz)] {
        if !x.is_finite() || (key != "ixz" && x <= 0.0) {
            return Err(err(
                &format!("mass.{key}"),
                format!(
                    "expected a finite{} number, found {x}",
                    if key == "ixz" { "" } else { " positive" }
                ),
            ));
        }
    }
    if ixx * izz - ixz * ixz <= 0.0 {
        return Err(err(
            "mass.ixz",
            format!(
                "expected Ixx Izz - Ixz^2 > 0 (a positive-definite inertia), found {} with Ixx = {}, \
                 Izz = {}, Ixz = {}",
                sig(ixx * izz - ixz * ixz, 4),
                sig(ixx, 4),
                sig(izz, 4),
                sig(ixz, 4)
            ),
        ));
    }
    let alpha0_deg = sd.alpha0_deg.unwrap_or(0.0);
    if sd.axes == Axes::Stability && alpha0_deg != 0.0 {
        return Err(err(
            "six_dof.alpha0_deg",
            format!(
                "a trim angle of attack of {} deg needs axes = \"body\" (in stability axes it is 0 by definition)",
                sig(alpha0_deg, 4)
            ),
        ));
    }
    let theta0_deg = sd.theta0_deg.unwrap_or(0.0);
    for (key, x) in [("alpha0_deg", alpha0_deg), ("theta0_deg", theta0_deg)] {
        if !(x.is_finite() && x.abs() < 90.0) {
            return Err(err(
                &format!("six_dof.{key}"),
                format!("expected an angle in degrees within -90 to 90, found {x}"),
            ));
        }
    }
    let mut controls = Vec::with_capacity(raw.controls.len());
    for (j, c) in raw.controls.iter_mut().enumerate() {
        let symmetry = c.symmetry.unwrap_or_default();
        let path = format!("controls[{j}]");
        let flap = derive && flap_controls.contains(&c.name);
        let lat = match c.lateral.take() {
            Some(t) => {
                build_control_lateral(t, &format!("{path}.lateral."), given, flap, &missing6)?
            }
            None if symmetry != crate::vehicle::Symmetry::Symmetric && !flap => {
                return Err(err(
                    &format!("{path}.lateral"),
                    format!(
                        "missing: a control declared {} needs its lateral derivatives \
                         (`lateral = {{ CY = .., Cl = .., Cn = .. }}`)",
                        symmetry_name(symmetry)
                    ),
                ))
            }
            None => ControlLateral::zero(),
        };
        controls.push((symmetry, lat));
    }
    let mut modes = Vec::with_capacity(raw.modes.len());
    for (i, m) in raw.modes.iter_mut().enumerate() {
        let lat = match m.lateral.take() {
            Some(t) => {
                build_mode_lateral(t, &format!("modes[{i}].lateral."), given, derive, &missing6)?
            }
            None => ModeLateral::zero(),
        };
        modes.push((m.symmetry, lat));
    }
    Ok(Some(SixDofParts {
        six_dof: SixDof {
            axes: sd.axes,
            alpha0_deg,
            theta0_deg,
            altitude: sd.altitude,
            heading: sd.heading,
            ixx,
            izz,
            ixz,
            lateral,
        },
        controls,
        modes,
    }))
}

fn symmetry_name(s: crate::vehicle::Symmetry) -> &'static str {
    match s {
        crate::vehicle::Symmetry::Symmetric => "symmetric",
        crate::vehicle::Symmetry::Antisymmetric => "antisymmetric",
        crate::vehicle::Symmetry::Single => "single",
    }
}

/// The symmetry rules of a six-DOF vehicle: an antisymmetric control has
/// no longitudinal derivatives, a symmetric one no lateral ones; a mode
/// declared symmetric has no lateral coefficients, one declared
/// antisymmetric no longitudinal aerodynamic ones.
fn check_symmetry(v: &Vehicle<f64>) -> Result<(), (String, String)> {
    use crate::vehicle::{ModeSymmetry, Symmetry};
    let nonzero = |xs: Vec<&f64>| xs.iter().position(|x| **x != 0.0);
    for (j, c) in v.controls.iter().enumerate() {
        let lat = c
            .lateral
            .as_ref()
            .map(|l| l.coefficients())
            .unwrap_or_default();
        match c.symmetry {
            Symmetry::Antisymmetric => {
                if let Some(k) = nonzero(c.coefficients()) {
                    let key = names::CONTROL[k].key;
                    return Err((
                        format!("controls[{j}].{key}"),
                        format!(
                            "a control declared antisymmetric has no longitudinal derivatives: \
                             expected 0, found {} (declare it `symmetry = \"single\"` if it is one surface)",
                            sig(*c.coefficients()[k], 4)
                        ),
                    ));
                }
            }
            Symmetry::Symmetric => {
                if let Some(k) = nonzero(lat.clone()) {
                    let key = names::CONTROL_LATERAL[k].key;
                    return Err((
                        format!("controls[{j}].lateral.{key}"),
                        format!(
                            "a symmetric control has no lateral derivatives: expected 0, found {} \
                             (declare `symmetry = \"antisymmetric\"` or `\"single\"`)",
                            sig(*lat[k], 4)
                        ),
                    ));
                }
            }
            Symmetry::Single => {}
        }
    }
    for (i, m) in v.modes.iter().enumerate() {
        let lat = m
            .lateral
            .as_ref()
            .map(|l| l.coefficients())
            .unwrap_or_default();
        match m.symmetry {
            Some(ModeSymmetry::Symmetric) => {
                if let Some(k) = nonzero(lat.clone()) {
                    let key = names::MODE_LATERAL[k].key;
                    return Err((
                        format!("modes[{i}].lateral.{key}"),
                        format!(
                            "a mode declared symmetric has no lateral coefficients: expected 0, found {}",
                            sig(*lat[k], 4)
                        ),
                    ));
                }
            }
            Some(ModeSymmetry::Antisymmetric) => {
                // the longitudinal aerodynamic rows: those a geometry
                // derives (`Presence::Table`)
                let long: Vec<(&str, &f64)> = names::MODE
                    .iter()
                    .zip(m.coefficients())
                    .filter(|(c, _)| c.presence == Presence::Table)
                    .map(|(c, x)| (c.key, x))
                    .collect();
                if let Some((key, x)) = long.iter().find(|(_, x)| **x != 0.0) {
                    return Err((
                        format!("modes[{i}].{key}"),
                        format!(
                            "a mode declared antisymmetric has no longitudinal aerodynamic coefficients: \
                             expected 0, found {}",
                            sig(**x, 4)
                        ),
                    ));
                }
            }
            None => {}
        }
    }
    Ok(())
}

pub(super) fn build(file: &str, mut raw: FileVehicle) -> Result<Tabulated, InputError> {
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
    // Which derivatives the models use (README "Geometry").
    let r = &raw.rigid;
    let tables_given = [r.CL_alpha, r.CL_q, r.CM_alpha, r.CM_q]
        .iter()
        .any(Option::is_some)
        || raw
            .controls
            .iter()
            .any(|c| c.CL.is_some() || c.CM.is_some())
        || raw
            .modes
            .iter()
            .any(|m| m.CL_eta.is_some() || m.CQ_alpha.is_some());
    let source =
        match &raw.geometry {
            None => None,
            Some(g) => Some(match g.source() {
                Some(s) => s,
                None if tables_given => return Err(err(
                    "geometry.derivatives",
                    "the file has both geometry and derivative tables: say which the models use \
                     (`derivatives = \"geometry\"` or `\"tables\"`)"
                        .into(),
                )),
                None => DerivativeSource::Geometry,
            }),
        };
    let derive = source == Some(DerivativeSource::Geometry);
    let why = if raw.geometry.is_some() {
        " with geometry.derivatives = \"tables\""
    } else {
        " (or a [geometry] section to derive it from)"
    };
    let mut given: Vec<String> = Vec::new();
    let flap_controls: Vec<String> = raw
        .geometry
        .as_ref()
        .map(|g| g.flaps.iter().map(|f| f.control.clone()).collect())
        .unwrap_or_default();
    let six = six_dof_parts(&mut raw, &mut given, &err, derive, &flap_controls)?;
    if let Some(g) = raw.flight.gravity {
        if !(g.is_finite() && g > 0.0) {
            return Err(err(
                "flight.gravity",
                format!("expected a positive number, found {g}"),
            ));
        }
    }
    let missing = |path: &str| err(path, format!("missing (required{why})"));
    let mut controls: Vec<Control<f64>> = Vec::with_capacity(raw.controls.len());
    for (j, c) in raw.controls.into_iter().enumerate() {
        let flap = derive && flap_controls.contains(&c.name);
        let (min_deg, max_deg) = deflection_limits(&err, j, c.min_deg, c.max_deg)?;
        controls.push(build_control(
            c,
            j,
            (min_deg, max_deg),
            &mut given,
            flap,
            &missing,
        )?);
    }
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
    // flaps whose control is not listed define it (geometry-derived only)
    for (k, name) in flap_controls.iter().enumerate() {
        if controls.iter().any(|c| &c.name == name) {
            continue;
        }
        if !derive {
            return Err(err(
                &format!("geometry.flaps[{k}].control"),
                format!(
                    "no control named `{}` in [[controls]] (with derivatives = \"tables\" every \
                     flap needs one)",
                    crate::fmt::printable(name, 40)
                ),
            ));
        }
        controls.push(Control {
            name: name.clone(),
            description: Some(format!("flap pair geometry.flaps[{k}]")),
            cl: 0.0,
            cd: 0.0,
            cm: 0.0,
            min_deg: crate::vehicle::DEFAULT_MIN_DEG,
            max_deg: crate::vehicle::DEFAULT_MAX_DEG,
            symmetry: Default::default(),
            lateral: six.as_ref().map(|_| crate::vehicle::ControlLateral::zero()),
        });
    }
    let n_controls = controls.len();
    let n_modes = raw.modes.len();
    let flap_of: Vec<bool> = controls
        .iter()
        .map(|c| derive && flap_controls.contains(&c.name))
        .collect();
    for (i, m) in raw.modes.iter().enumerate() {
        if let Some(n) = &m.name {
            check_label(n, false).map_err(|e| err(&format!("modes[{i}].name"), e))?;
        }
        if let Some(d) = &m.description {
            check_label(d, true).map_err(|e| err(&format!("modes[{i}].description"), e))?;
        }
    }
    // a mode's pitch slope is given, or follows from its shape
    let without: Vec<String> = raw
        .modes
        .iter()
        .enumerate()
        .filter(|(_, m)| m.pitch_slope.is_none() && m.shape.is_none())
        .map(|(i, _)| format!("modes[{i}]"))
        .collect();
    if !without.is_empty() && without.len() < n_modes {
        return Err(err(
            &format!("{}.pitch_slope", without[0]),
            format!(
                "missing on {} while other modes give it (or a shape): the centerbody outputs q_cb and \
                 theta_cb (Eq. 48) need `pitch_slope` on every mode (or on none)",
                without.join(", ")
            ),
        ));
    }
    let mut modes = Vec::with_capacity(n_modes);
    for (i, mut m) in raw.modes.into_iter().enumerate() {
        let p = |f: &str| format!("modes[{i}].{f}");
        let mut values = mode_values(&mut m, i, &mut given, derive, &missing)?;
        let mut arrays = Vec::with_capacity(values.arrays.len());
        for (row, (field, v)) in std::mem::take(&mut values.arrays).into_iter().enumerate() {
            let controls = names::MODE_ARRAYS[row].over == Some(names::Over::Controls);
            let (want, derived, over) = match controls {
                true => (n_controls, flap_of.iter().all(|f| *f), "controls"),
                false => (n_modes, derive, "modes"),
            };
            let v = match v {
                Some(v) => {
                    given.extend((0..v.len()).map(|j| format!("modes[{i}].{field}[{j}]")));
                    v
                }
                None if derived => vec![0.0; want],
                None if controls && !derive => Vec::new(),
                None => {
                    return Err(err(
                        &p(field),
                        format!("missing (required for the controls without a flap{why})"),
                    ))
                }
            };
            if v.len() != want {
                return Err(err(
                    &p(field),
                    format!("expected {want} values (one per {over}), found {}", v.len()),
                ));
            }
            arrays.push(v);
        }
        if derive && m.shape.is_none() {
            return Err(err(
                &p("shape"),
                "missing (required with geometry-derived derivatives)".into(),
            ));
        }
        let shape = m.shape.map(|s| s.build(m.pitch_slope.is_some()));
        let pitch_slope = match (m.pitch_slope, &shape) {
            (Some(v), _) => Some(v),
            // follows from the shape (aero::derive sets it)
            (None, Some(_)) if derive => Some(0.0),
            // tables: the shape's twist at the centerline, once
            (None, Some(sh)) if sh.y.len() == sh.twist.len() && !sh.y.is_empty() => Some(
                crate::vehicle::geometry::interpolate(&sh.y, &sh.twist, &0.0),
            ),
            (None, _) => None,
        };
        let name = m.name.unwrap_or_else(|| format!("mode {}", i + 1));
        modes.push(build_mode(name, values, arrays, pitch_slope, shape));
    }
    let rigid = build_rigid(raw.rigid, &mut given, derive, &missing)?;
    let geometry = match (raw.geometry, source) {
        (Some(g), Some(s)) => Some(g.build(file, s)?),
        _ => None,
    };
    let names: Vec<String> = controls.iter().map(|c| c.name.clone()).collect();
    let feedback = raw
        .feedback
        .into_iter()
        .enumerate()
        .map(|(l, f)| f.build(file, l, &names))
        .collect::<Result<Vec<_>, _>>()?;
    let gust = build_gust(raw.gust, six.is_some(), n_modes, &mut given, &err)?;
    let loads = raw
        .loads
        .into_iter()
        .enumerate()
        .map(|(k, l)| l.build(file, k, n_modes, &names))
        .collect::<Result<Vec<_>, _>>()?;
    if let Some((k, l)) = loads
        .iter()
        .enumerate()
        .find(|(k, l)| loads[..*k].iter().any(|m| m.name == l.name))
    {
        return Err(err(
            &format!("loads[{k}].name"),
            format!("`{}` is the name of an earlier load", l.name),
        ));
    }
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
            x_cg: raw.mass.x_cg,
        },
        flight: Flight {
            speed: raw.flight.speed,
            air,
            gravity: raw.flight.gravity,
        },
        rigid,
        controls,
        modes,
        geometry,
        feedback,
        six_dof: None,
        gust,
        // a loop that feeds back an accelerometer declares it
        accelerometers: Vec::new(),
        loads,
    };
    let mut v = v;
    for f in &v.feedback {
        if let Some(Ok(a)) = crate::vehicle::Accelerometer::parse(&f.output) {
            if !v.accelerometers.iter().any(|b| b.name == a.name) {
                v.accelerometers.push(a);
            }
        }
    }
    if let Some(parts) = six {
        for (c, (symmetry, lat)) in v.controls.iter_mut().zip(parts.controls) {
            c.symmetry = symmetry;
            c.lateral = Some(lat);
        }
        for c in v.controls.iter_mut().filter(|c| c.lateral.is_none()) {
            // controls defined by a flap of the geometry
            c.lateral = Some(crate::vehicle::ControlLateral::zero());
        }
        for (m, (symmetry, lat)) in v.modes.iter_mut().zip(parts.modes) {
            m.symmetry = symmetry;
            m.lateral = Some(lat);
        }
        v.six_dof = Some(parts.six_dof);
        check_symmetry(&v).map_err(|(path, message)| err(&path, message))?;
    }
    validate(&v).map_err(|(path, message)| err(&path, message))?;
    if let Some(g) = &v.geometry {
        let shapes: Vec<_> = v.modes.iter().map(|m| m.shape.as_ref()).collect();
        crate::vehicle::geometry::check(g, &shapes)
            .map_err(|(path, message)| err(&path, message))?;
        crate::vehicle::geometry::check_overlaps(g)
            .map_err(|(path, message)| err(&path, message))?;
    }
    Ok(Tabulated { vehicle: v, given })
}

/// A control's deflection limits `min_deg`, `max_deg` (defaults
/// [`crate::vehicle::DEFAULT_MIN_DEG`], [`crate::vehicle::DEFAULT_MAX_DEG`]): finite, within
/// +-90 deg, `min_deg <= max_deg`.
fn deflection_limits(
    err: &impl Fn(&str, String) -> InputError,
    j: usize,
    min: Option<f64>,
    max: Option<f64>,
) -> Result<(f64, f64), InputError> {
    let lo = min.unwrap_or(crate::vehicle::DEFAULT_MIN_DEG);
    let hi = max.unwrap_or(crate::vehicle::DEFAULT_MAX_DEG);
    for (field, x) in [("min_deg", lo), ("max_deg", hi)] {
        if !(x.is_finite() && (-90.0..=90.0).contains(&x)) {
            return Err(err(
                &format!("controls[{j}].{field}"),
                format!("expected a deflection limit in degrees within -90 to 90, found {x}"),
            ));
        }
    }
    if lo > hi {
        return Err(err(
            &format!("controls[{j}].min_deg"),
            format!(
                "expected min_deg <= max_deg, found min_deg = {} > max_deg = {}",
                sig(lo, 4),
                sig(hi, 4)
            ),
        ));
    }
    Ok((lo, hi))
}
