//! A crossing lifted to any scalar by the implicit function theorem.

use super::{FlutterError, InstabilityPoint, PointKind};
use crate::linalg::FirstOrder;
use crate::model::{state_matrix, ModelKind};
use crate::vehicle::Vehicle;
use crate::Scalar;
use nalgebra::{Complex, DMatrix};
use std::f64::consts::PI;

/// Lift a crossing to scalar type `T` by one Newton step of the implicit
/// function theorem (first-order exact): with `lambda(V0, p(T)) = lambda0 +
/// w (A(V0, p(T)) - A0) v` and `s = d lambda / dV`,
/// `V* = V0 - Re lambda(V0, p) / Re s` and
/// `f* = (Im lambda(V0, p) + Im s (V* - V0)) / 2 pi` (Hz).
///
/// `veh` must be the vehicle the point was computed for, lifted to `T`
/// (the sweep's density is recomputed from it; `flight.speed` has no
/// effect: the speed is the unknown). Returns `(V*, f*)`.
pub fn lift_point<T: Scalar>(
    veh: &Vehicle<T>,
    kind: ModelKind,
    point: &InstabilityPoint,
) -> Result<(T, T), FlutterError> {
    let pe = &point.eigenpair;
    let v0 = point.speed;
    // the sweep's model: six-DOF without its neutral states
    let mut veh = veh.at_speed(T::cst(v0));
    veh.drop_neutral_states();
    let a_t = state_matrix(&veh, kind)?;
    let n = pe.right.len();
    if a_t.nrows() != n || pe.a.nrows() != n {
        return Err(FlutterError::Range(
            "lift_point: the point belongs to a model of another size".into(),
        ));
    }
    let wv: Complex<f64> = pe.left.iter().zip(&pe.right).map(|(l, r)| l * r).sum();
    let lam = FirstOrder::from_vectors(pe.lambda, &pe.left, &pe.right, wv).lift_from(&a_t, &pe.a);
    let (re, im) = (lam.re, lam.im);
    let s = pe.dlambda_dv;
    if s.re == 0.0 {
        return Err(FlutterError::Repeated {
            branch: point.branch.clone(),
            speed: v0,
        });
    }
    let dv = -re / s.re;
    let speed = dv.clone() + T::cst(v0);
    let freq = match point.kind {
        PointKind::Flutter | PointKind::Phugoid => (im + dv * s.im) / (2.0 * PI),
        PointKind::Divergence => T::zero(),
    };
    Ok((speed, freq))
}

/// The real cotangents on `A(V0)` of a crossing's speed and frequency (Hz):
/// [`lift_point`]'s first-order formulas differentiated once, so that
/// `dV*/dp = <G_V, dA/dp>` and `df*/dp = <G_f, dA/dp>` with `A` the state
/// matrix of `kind` at the point's speed `V0` (what
/// [`crate::model::adjoint`] takes). With `P` the first-order weights and
/// `s = d lambda / dV`: `G_V = -Re P / Re s`,
/// `G_f = (Im P - (Im s / Re s) Re P) / 2 pi` (0 for a divergence point).
pub fn point_cotangents(
    point: &InstabilityPoint,
) -> Result<(DMatrix<f64>, DMatrix<f64>), FlutterError> {
    let pe = &point.eigenpair;
    let s = pe.dlambda_dv;
    if s.re == 0.0 {
        return Err(FlutterError::Repeated {
            branch: point.branch.clone(),
            speed: point.speed,
        });
    }
    let wv: Complex<f64> = pe.left.iter().zip(&pe.right).map(|(l, r)| l * r).sum();
    let w = FirstOrder::from_vectors(pe.lambda, &pe.left, &pe.right, wv);
    let g_speed = w.cotangent(-1.0 / s.re, 0.0);
    let g_freq = match point.kind {
        PointKind::Flutter | PointKind::Phugoid => {
            w.cotangent(-s.im / s.re / (2.0 * PI), 1.0 / (2.0 * PI))
        }
        PointKind::Divergence => DMatrix::zeros(g_speed.nrows(), g_speed.ncols()),
    };
    Ok((g_speed, g_freq))
}
