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
        (None, Presence::Zero) => Ok(0.0),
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
            }
        }
    };
}
names::mode_table!(mode_coefficients);

pub(super) fn build(file: &str, raw: FileVehicle) -> Result<Tabulated, InputError> {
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
    let missing = |path: &str| err(path, format!("missing (required{why})"));
    let flap_controls: Vec<String> = raw
        .geometry
        .as_ref()
        .map(|g| g.flaps.iter().map(|f| f.control.clone()).collect())
        .unwrap_or_default();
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
                    "no control named `{name}` in [[controls]] (with derivatives = \"tables\" every flap needs one)"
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
        rigid,
        controls,
        modes,
        geometry,
        feedback,
    };
    validate(&v).map_err(|(path, message)| err(&path, message))?;
    if let Some(g) = &v.geometry {
        let shapes: Vec<_> = v.modes.iter().map(|m| m.shape.as_ref()).collect();
        crate::vehicle::geometry::check(g, &shapes)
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
