//! A KS-aggregated damping constraint over a speed grid, for optimizers
//! (Kreisselmeier-Steinhauser; as used for flutter constraints by Jonsson,
//! Riso, Lupp, Cesnik, Martins and Epureanu, Prog. Aerosp. Sci. 109, 2019).
//!
//! `KS = (1/rho) ln sum_{k,i} exp(rho (zeta_min - zeta_i(V_k)))`, evaluated
//! in the max-shifted form `m + (1/rho) ln sum exp(rho (g_ki - m))`,
//! `g_ki = zeta_min - zeta_i(V_k)`, `m = max g` (no overflow; the shift is a
//! constant, so derivatives are unchanged). `KS <= 0` implies every damping
//! ratio is at least `zeta_min` (KS is conservative:
//! `max g <= KS <= max g + ln(N)/rho` for `N` terms). Unlike a flutter
//! speed, KS is smooth where the critical mode switches.
//!
//! Terms: the oscillatory poles (`Im lambda > 0`) at every grid speed, with
//! `zeta = -Re lambda / |lambda|`. Real poles are left out (their damping
//! ratio jumps between -1 and +1 at a divergence); guard divergence with
//! the sweep's divergence points instead.
//!
//! Derivatives: each eigenvalue is lifted to `T` to first order,
//! `lambda(T) = lambda0 + w (A(T) - A0) v / (w v)`, which makes the first
//! derivatives of KS exact (dual types such as `Dual64` or `DualDVec64`);
//! second derivatives would need a second lifting pass and are not provided.

use super::FlutterError;
use crate::linalg::eigen;
use crate::model::{assemble, ModelKind};
use crate::vehicle::Vehicle;
use crate::Scalar;
use nalgebra::Complex;

/// KS settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KsOptions {
    /// Aggregation parameter. Default 100: conservative by at most
    /// `ln(N)/100` (0.07 in damping ratio for N = 1000 terms). Larger is
    /// tighter but less smooth; 50..200 is the usual range.
    pub rho: f64,
    /// Required damping ratio.
    pub zeta_min: f64,
}

impl Default for KsOptions {
    fn default() -> Self {
        KsOptions {
            rho: 100.0,
            zeta_min: 0.0,
        }
    }
}

/// KS damping constraint of `veh`'s model over `speeds` (file units), at
/// the vehicle's own density (computed from `veh`, so derivatives w.r.t.
/// altitude or density flow through). `flight.speed` does not enter.
pub fn ks_damping<T: Scalar>(
    veh: &Vehicle<T>,
    kind: ModelKind,
    speeds: &[f64],
    opts: &KsOptions,
) -> Result<T, FlutterError> {
    if speeds.is_empty() || opts.rho.is_nan() || opts.rho <= 0.0 {
        return Err(FlutterError::Range(
            "KS: needs at least one speed and rho > 0".into(),
        ));
    }
    let mut terms: Vec<T> = Vec::new();
    for &v in speeds {
        let a_t = assemble(&veh.at_speed(T::cst(v)), kind)?.a;
        let a0 = a_t.map(|x| x.re());
        let e = eigen(&a0).map_err(|source| FlutterError::Eigen { speed: v, source })?;
        let n = e.len();
        let scale = e.values.iter().map(|z| z.norm()).fold(1.0, f64::max);
        for j in 0..n {
            let lam = e.values[j];
            if lam.im <= 1e-9 * scale {
                continue;
            }
            let mut wv = Complex::new(0.0, 0.0);
            for k in 0..n {
                wv += e.left[(j, k)] * e.right[(k, j)];
            }
            let mut re = T::cst(lam.re);
            let mut im = T::cst(lam.im);
            for k in 0..n {
                for l in 0..n {
                    let c = e.left[(j, k)] * e.right[(l, j)] / wv;
                    let d = a_t[(k, l)].clone() - T::cst(a0[(k, l)]);
                    re += d.clone() * c.re;
                    im += d * c.im;
                }
            }
            let wn = (re.clone() * re.clone() + im.clone() * im).sqrt();
            let zeta = -re / wn;
            terms.push(T::cst(opts.zeta_min) - zeta);
        }
    }
    if terms.is_empty() {
        return Err(FlutterError::Range(
            "KS: no oscillatory poles on the speed grid".into(),
        ));
    }
    let m = terms
        .iter()
        .map(|g| g.re())
        .fold(f64::NEG_INFINITY, f64::max);
    let mut sum = T::zero();
    for g in terms {
        sum += ((g - T::cst(m)) * opts.rho).exp();
    }
    Ok(T::cst(m) + sum.ln() / opts.rho)
}
