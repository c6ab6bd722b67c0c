//! Control reversal: the speed at which the static-elastically adjusted
//! rolling moment of a control, `Cl_delta(V)`
//! ([`crate::model::six_dof::rolling_coefficient`]), crosses zero. The
//! first sign change on a speed grid at the vehicle's density, refined by
//! Newton's method with the exact `dCl_delta / dV` (one dual speed), and
//! lifted to any scalar by the implicit function theorem: `V* = V0 -
//! Cl_delta(V0, p) / (dCl_delta / dV)`, exact to first order in `p`.

use super::AnalysisError;
use crate::model::six_dof::rolling_coefficient;
use crate::model::ModelKind;
use crate::vehicle::{Air, Vehicle};
use crate::Scalar;
use num_dual::Dual64;

/// A reversal speed: where the adjusted `Cl_delta` of a control is zero.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reversal {
    /// Control index.
    pub control: usize,
    /// The reversal speed (file units).
    pub speed: f64,
    /// `dCl_delta / dV` there (per file speed unit).
    pub slope: f64,
}

fn at_density<T: Scalar>(veh: &Vehicle<T>) -> Vehicle<T> {
    let mut v = veh.clone();
    v.flight.air = Air::Density(veh.density());
    v
}

fn coefficient(
    v: &Vehicle<f64>,
    kind: ModelKind,
    j: usize,
    speed: f64,
) -> Result<f64, AnalysisError> {
    Ok(rolling_coefficient(&v.at_speed(speed), kind, j)?)
}

fn with_slope(
    v: &Vehicle<f64>,
    kind: ModelKind,
    j: usize,
    speed: f64,
) -> Result<(f64, f64), AnalysisError> {
    let vd: Vehicle<Dual64> = v.constant();
    let c = rolling_coefficient(&vd.at_speed(Dual64::from(speed).derivative()), kind, j)?;
    Ok((c.re, c.eps))
}

/// The first reversal of control `j` between `from` and `to` (file speed
/// units) on a grid of `step`, or a typed "no reversal in range" error
/// naming the control (`name`) and the values at the ends.
pub fn reversal(
    veh: &Vehicle<f64>,
    kind: ModelKind,
    j: usize,
    name: &str,
    (from, to, step): (f64, f64, f64),
) -> Result<Reversal, AnalysisError> {
    let unavailable = |reason: String| AnalysisError::Unavailable {
        output: format!("reversal[{name}].speed"),
        reason,
    };
    if !(from.is_finite()
        && to.is_finite()
        && step.is_finite()
        && from > 0.0
        && to > from
        && step > 0.0)
    {
        return Err(AnalysisError::InvalidArgument(format!(
            "reversal[{name}].speed: needs a speed range 0 < from < to and a step > 0 (found {from}..{to} by {step})"
        )));
    }
    let v = at_density(veh);
    let n = ((to - from) / step).ceil() as usize;
    let speeds = (0..=n).map(|k| (from + k as f64 * step).min(to));
    let mut prev: Option<(f64, f64)> = None;
    let mut first = None;
    for speed in speeds {
        let c = coefficient(&v, kind, j, speed)?;
        first.get_or_insert(c);
        if let Some((s0, c0)) = prev {
            if c == 0.0 || c0.signum() != c.signum() {
                return refine(&v, kind, j, (s0, c0), (speed, c), &unavailable);
            }
        }
        prev = Some((speed, c));
    }
    let (c0, c1) = (first.unwrap_or(0.0), prev.map_or(0.0, |p| p.1));
    Err(unavailable(format!(
        "no control reversal between {from} and {to} {}: the adjusted rolling-moment coefficient \
         Cl_{name} stays {} ({c0:.4} to {c1:.4} per rad)",
        veh.units.speed(),
        if c0 > 0.0 { "positive" } else { "negative" },
    )))
}

/// Newton's method on `Cl_delta(V) = 0` from the bracket, kept inside it
/// (a step that leaves the bracket is a bisection).
fn refine(
    v: &Vehicle<f64>,
    kind: ModelKind,
    j: usize,
    (mut lo, c_lo): (f64, f64),
    (mut hi, _): (f64, f64),
    unavailable: &impl Fn(String) -> AnalysisError,
) -> Result<Reversal, AnalysisError> {
    let mut x = 0.5 * (lo + hi);
    for _ in 0..100 {
        let (c, dc) = with_slope(v, kind, j, x)?;
        if c.signum() == c_lo.signum() {
            lo = x;
        } else {
            hi = x;
        }
        let newton = x - c / dc;
        let next = if dc != 0.0 && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (next - x).abs() <= 1e-12 * x.abs() || hi - lo <= 1e-12 * x.abs() {
            let (_, slope) = with_slope(v, kind, j, next)?;
            if slope == 0.0 {
                return Err(unavailable(
                    "the rolling-moment coefficient touches zero without crossing (zero slope): \
                     the reversal speed has no derivative"
                        .into(),
                ));
            }
            return Ok(Reversal {
                control: j,
                speed: next,
                slope,
            });
        }
        x = next;
    }
    Err(unavailable(
        "the reversal speed did not converge in 100 Newton steps".into(),
    ))
}

/// The reversal speed lifted to `T` (the vehicle `veh` lifted to `T`;
/// `point` from [`reversal`] on its f64 part).
pub fn lift_reversal<T: Scalar>(
    veh: &Vehicle<T>,
    kind: ModelKind,
    point: &Reversal,
) -> Result<T, AnalysisError> {
    let v = at_density(veh);
    let c = rolling_coefficient(&v.at_speed(T::cst(point.speed)), kind, point.control)?;
    Ok(T::cst(point.speed) - c / point.slope)
}
