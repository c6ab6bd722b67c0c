//! Plausibility limits on aircraft inputs, where physics gives them. A file
//! that passes them can still describe an odd aircraft; one that fails them
//! cannot be an aircraft in level flight that this model describes, and is
//! almost always a unit or typing error (mAEWing1's file with `units =
//! "si"`: 14.7 N on 11.55 m^2 has a mass ratio of 0.18). Each message says
//! the limit and why. README "Aircraft file" lists them.
//!
//! - Rigid and control derivatives (per rad, rate derivatives per `q cbar /
//!   2V`): `|x| <= 1000`. Thin-airfoil theory gives a lift slope of `2 pi`
//!   per rad; no wing, tail or flap comes within two orders of magnitude.
//! - Modal derivatives depend on the mode normalization, so they are
//!   bounded after rescaling each mode to the generalized mass `rho S
//!   cbar^3` (`eta_i = k_i eta^_i`, `k_i = sqrt(rho S cbar^3 / M_i)`):
//!   `CL_eta k_i`, `CQ_eta[j] k_i k_j`, `pitch_slope k_i`, ..., and
//!   elastic rate derivatives per `rate cbar / 2V`, all `<= 1000` in
//!   magnitude. This also bounds `generalized_mass` against the rest.
//! - Mass ratio `mu = 2 m / (rho S cbar)` in `[1, 1e5]` and relative pitch
//!   inertia `8 Iyy / (rho S cbar^3)` in `[1, 1e7]`: below 1 the air's
//!   apparent mass (about `pi rho S cbar / 4` for a plate in heave) exceeds
//!   the aircraft's, which the quasi-steady model (no apparent-mass or
//!   alpha-dot terms) cannot represent; human-powered aircraft are near 1.6,
//!   mAEWing1 26, a 747 at cruise a few hundred.
//! - Trim lift coefficient `C_L0 = W / (qbar S) <= 5` at the file's speed:
//!   no wing trims above that (high-lift systems reach 3-4), so level flight
//!   does not exist there.
//! - Speed below Mach 1 (ISA speed of sound at the file's altitude, sea level
//!   when a density is given): the derivatives are incompressible.
//! - Density in `[0.01, 10]` kg/m^3 (ISA 30 km to beyond heavy-gas wind
//!   tunnels); planform: aspect ratio `b^2 / S` in `[0.2, 100]` and `S / (b
//!   cbar)` in `[0.25, 4]`; mode frequencies at most 10 kHz.

use super::atmosphere::{isa_si, H_MAX, H_MIN, R_AIR};
use super::units::RateConvention;
use super::{names, Air, Vehicle};
use crate::fmt::sig;

/// Largest magnitude of a (normalized) non-dimensional derivative.
pub const MAX_DERIVATIVE: f64 = 1e3;
/// Largest trim lift coefficient.
pub const MAX_CL0: f64 = 5.0;

/// Speed of sound at the vehicle's flight condition, file units (ISA at the
/// altitude; sea level when a density is given).
pub fn speed_of_sound(v: &Vehicle<f64>) -> f64 {
    let to_m = v.units.length_to_m();
    let h = match v.flight.air {
        Air::Altitude(h) => (h * to_m).clamp(H_MIN, H_MAX),
        Air::Density(_) => 0.0,
    };
    let (t, _, _) = isa_si(h);
    (1.4 * R_AIR * t).sqrt() / to_m
}

/// Check a flight speed (file units) for `v`: positive, finite, below Mach
/// 1, and fast enough for level flight (`C_L0 <= 5`). The message names the
/// limit.
pub fn check_speed(v: &Vehicle<f64>, speed: f64) -> Result<(), String> {
    let unit = v.units.speed();
    if !(speed.is_finite() && speed > 0.0) {
        return Err(format!(
            "expected a positive speed, found {} {unit}",
            sig(speed, 4)
        ));
    }
    let a = speed_of_sound(v);
    if speed >= a {
        return Err(format!(
            "{} {unit} is at or above Mach 1 ({} {unit} here): the derivatives are incompressible, \
             so the model needs a subsonic speed (check the unit)",
            sig(speed, 4),
            sig(a, 4)
        ));
    }
    let rho = v.density();
    let qs = 0.5 * rho * speed * speed * v.reference.area;
    let cl0 = v.weight() / qs;
    if cl0 > MAX_CL0 {
        let v_min = (v.weight() / (0.5 * rho * v.reference.area * MAX_CL0)).sqrt();
        return Err(format!(
            "{} {unit} is too slow for level flight: trim C_L0 = W / (qbar S) = {} exceeds {MAX_CL0} \
             (no wing trims above that); the slowest plausible speed for this aircraft is {} {unit}",
            sig(speed, 4),
            sig(cl0, 3),
            sig(v_min, 4)
        ));
    }
    Ok(())
}

/// Check the plausibility limits (module docs) of a vehicle whose numbers
/// are finite and positive where physical. Returns the dotted path of the
/// offending input and the reason.
pub fn check(v: &Vehicle<f64>) -> Result<(), (String, String)> {
    let e = |path: &str, m: String| Err((path.to_string(), m));
    let rho = v.density();
    let si_rho = rho / v.units.density_from_si();
    if !(0.01..=10.0).contains(&si_rho) {
        return e(
            "flight.density",
            format!(
                "density {} {} is outside the plausible range 0.01-10 kg/m^3 (ISA 30 km to \
                 heavy-gas wind tunnels; check the unit)",
                sig(rho, 4),
                v.units.density()
            ),
        );
    }
    let (s, c, b) = (v.reference.area, v.reference.chord, v.reference.span);
    let ar = b * b / s;
    if !(0.2..=100.0).contains(&ar) {
        return e(
            "reference.span",
            format!(
                "aspect ratio span^2 / area = {} is outside 0.2-100: span and area do not \
                 describe one wing (check the units)",
                sig(ar, 3)
            ),
        );
    }
    let fill = s / (b * c);
    if !(0.25..=4.0).contains(&fill) {
        return e(
            "reference.chord",
            format!(
                "area / (span chord) = {} is outside 0.25-4: the mean chord does not belong to this \
                 planform (check the units)",
                sig(fill, 3)
            ),
        );
    }
    let mass_path = match v.mass.mass {
        super::MassSpec::Weight(_) => "mass.weight",
        super::MassSpec::Mass(_) => "mass.mass",
    };
    let mu = 2.0 * v.mass() / (rho * s * c);
    if !(1.0..=1e5).contains(&mu) {
        return e(
            mass_path,
            format!(
                "mass ratio 2 m / (rho S cbar) = {} is outside 1-1e5: {} (check the units; \
                 `units = \"{}\"`)",
                sig(mu, 3),
                if mu < 1.0 {
                    "the aircraft would be lighter than the apparent mass of the air it moves, \
                     which the quasi-steady model cannot represent"
                } else {
                    "far heavier than any aircraft for its wing"
                },
                v.units.name()
            ),
        );
    }
    let i_rel = 8.0 * v.mass.iyy / (rho * s * c.powi(3));
    if !(1.0..=1e7).contains(&i_rel) {
        return e(
            "mass.iyy",
            format!(
                "relative pitch inertia 8 Iyy / (rho S cbar^3) = {} is outside 1-1e7 (check the \
                 units; the air's apparent pitch inertia alone is about 0.2)",
                sig(i_rel, 3)
            ),
        );
    }
    check_speed(v, v.flight.speed).or_else(|m| e("flight.speed", m))?;
    let big = |x: f64| x.abs() > MAX_DERIVATIVE;
    let why =
        "per rad (or per q cbar/2V): thin-airfoil theory gives a lift slope of 2 pi per rad, \
               so a magnitude above 1000 is a unit or typing error";
    for (name, x) in names::RIGID_PATHS.iter().zip(v.rigid.coefficients()) {
        if big(*x) {
            return e(name, format!("{} {why}", sig(*x, 3)));
        }
    }
    for (j, ctl) in v.controls.iter().enumerate() {
        for (c, x) in names::CONTROL.iter().zip(ctl.coefficients()) {
            if big(*x) {
                return e(
                    &format!("controls[{j}].{}", c.key),
                    format!("{} {why}", sig(*x, 3)),
                );
            }
        }
    }
    // modes, rescaled to generalized mass rho S cbar^3 (module docs)
    let scale = rho * s * c.powi(3);
    let k: Vec<f64> = v
        .modes
        .iter()
        .map(|m| (scale / m.generalized_mass).sqrt())
        .collect();
    // elastic rate derivatives to per (rate cbar / 2V)
    let rate = match v.elastic_rates {
        RateConvention::PerV => 2.0 / c,
        RateConvention::PerQhat => 1.0,
    };
    for (i, m) in v.modes.iter().enumerate() {
        if m.frequency_hz > 1e4 {
            return e(
                &format!("modes[{i}].frequency_hz"),
                format!(
                    "{} Hz is above 10 kHz, far outside aircraft structural modes (a few Hz to a few \
                     hundred Hz)",
                    sig(m.frequency_hz, 3)
                ),
            );
        }
        // every aerodynamic row of the table of names, scaled by its unit
        let scale = |c: &names::Coefficient, j: usize| {
            let mut f = k[i];
            if c.over == Some(names::Over::Modes) {
                f *= k[j];
            }
            if c.unit == names::Unit::ElasticRate {
                f *= rate;
            }
            f
        };
        let mut entries: Vec<(String, f64, f64)> = Vec::new();
        for (c, x) in names::MODE.iter().zip(m.coefficients()) {
            if c.presence != names::Presence::Required {
                entries.push((c.key.into(), *x, scale(c, 0)));
            }
        }
        for (c, xs) in names::MODE_ARRAYS.iter().zip(m.arrays()) {
            for (j, x) in xs.iter().enumerate() {
                entries.push((format!("{}[{j}]", c.key), *x, scale(c, j)));
            }
        }
        if let Some(p) = m.pitch_slope {
            entries.push(("pitch_slope".into(), p, k[i]));
        }
        for (field, x, f) in entries {
            if big(x * f) {
                return e(
                    &format!("modes[{i}].{field}"),
                    format!(
                        "{} is {} after rescaling the mode{} to generalized mass rho S cbar^3 \
                         (generalized_mass = {} {}): modal derivatives above 1000 in magnitude \
                         are not physical; check the value, generalized_mass and the mode \
                         normalization",
                        sig(x, 3),
                        sig(x * f, 3),
                        if plural(&field) { "s" } else { "" },
                        sig(m.generalized_mass, 3),
                        v.units.inertia()
                    ),
                );
            }
        }
    }
    Ok(())
}

/// Whether a modal field scales with two modes (an array over the modes).
fn plural(field: &str) -> bool {
    let key = field.split('[').next().unwrap_or(field);
    names::MODE_ARRAYS
        .iter()
        .any(|c| c.key == key && c.over == Some(names::Over::Modes))
}
