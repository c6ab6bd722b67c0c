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
//! `lambda(T) = lambda0 + w (A(T) - A0) v / (w v)` ([`FirstOrder`]), which
//! makes the first derivatives of KS exact (dual types such as `Dual64` or
//! `DualSVec64`); second derivatives would need a second lifting pass and
//! are not provided. [`KsGrid`] holds the f64 decompositions so that many
//! dual evaluations (blocks of a Jacobian) share them; a (nearly) repeated
//! oscillatory eigenvalue on the grid is an error, since it has no
//! derivative.

use super::FlutterError;
use crate::analysis::PoleQuantity;
use crate::linalg::{eigen, FirstOrder};
use crate::model::{state_matrix, ModelKind};
use crate::vehicle::{Air, Vehicle};
use crate::Scalar;
use nalgebra::DMatrix;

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

/// Relative separation (to `max(||A||_F, 1)`) below which two eigenvalues
/// count as repeated.
const SEPARATION_TOL: f64 = 1e-8;

/// One grid speed: the f64 state matrix and the first-order weights of its
/// oscillatory poles (`Im lambda > 0`).
#[derive(Debug, Clone)]
struct GridSpeed {
    speed: f64,
    a0: DMatrix<f64>,
    poles: Vec<FirstOrder>,
}

/// The f64 decompositions of a model over a speed grid, for KS values and
/// derivatives.
#[derive(Debug, Clone)]
pub struct KsGrid {
    kind: ModelKind,
    speeds: Vec<GridSpeed>,
}

impl KsGrid {
    /// Decompose `veh`'s model at each speed (file units) at the vehicle's
    /// density.
    pub fn new(veh: &Vehicle<f64>, kind: ModelKind, speeds: &[f64]) -> Result<Self, FlutterError> {
        if speeds.is_empty() {
            return Err(FlutterError::Range("KS: needs at least one speed".into()));
        }
        let v = fixed_density(veh);
        let mut out = Vec::with_capacity(speeds.len());
        for &speed in speeds {
            let a0 = state_matrix(&v.at_speed(speed), kind)?;
            let e = eigen(&a0).map_err(|source| FlutterError::Eigen { speed, source })?;
            let scale = e.values.iter().map(|z| z.norm()).fold(1.0, f64::max);
            let sep_tol = SEPARATION_TOL * a0.norm().max(1.0);
            let mut poles = Vec::new();
            for j in 0..e.len() {
                let lam = e.values[j];
                if lam.im <= 1e-9 * scale {
                    continue;
                }
                if (0..e.len()).any(|k| k != j && (e.values[k] - lam).norm() <= sep_tol) {
                    return Err(FlutterError::Repeated {
                        branch: format!("pole {j}"),
                        speed,
                    });
                }
                poles.push(FirstOrder::eigenvalue(&e, j));
            }
            out.push(GridSpeed { speed, a0, poles });
        }
        if out.iter().all(|g| g.poles.is_empty()) {
            return Err(FlutterError::Range(
                "KS: no oscillatory poles on the speed grid".into(),
            ));
        }
        Ok(KsGrid { kind, speeds: out })
    }

    /// KS of `veh` (the grid's vehicle, lifted to `T`).
    pub fn value<T: Scalar>(&self, veh: &Vehicle<T>, opts: &KsOptions) -> Result<T, FlutterError> {
        if opts.rho.is_nan() || opts.rho <= 0.0 || !opts.zeta_min.is_finite() {
            return Err(FlutterError::Range(
                "KS: needs rho > 0 and a finite zeta_min".into(),
            ));
        }
        let v = fixed_density(veh);
        let mut terms: Vec<T> = Vec::new();
        for g in &self.speeds {
            let a_t = state_matrix(&v.at_speed(T::cst(g.speed)), self.kind)?;
            for w in &g.poles {
                let z = w.lift_from(&a_t, &g.a0);
                terms.push(T::cst(opts.zeta_min) - PoleQuantity::Zeta.of(&z));
            }
        }
        Ok(aggregate(&terms, opts.rho))
    }
}

/// The vehicle with its density evaluated once (as in a sweep); with an
/// altitude in `T`, the density keeps its derivative.
fn fixed_density<T: Scalar>(veh: &Vehicle<T>) -> Vehicle<T> {
    let mut v = veh.clone();
    v.flight.air = Air::Density(veh.density());
    v.drop_neutral_states();
    v
}

/// Kreisselmeier-Steinhauser aggregate of `terms`, max-shifted:
/// `m + (1/rho) ln sum exp(rho (g - m))`, `m = max g` (no overflow).
pub fn aggregate<T: Scalar>(terms: &[T], rho: f64) -> T {
    let m = terms
        .iter()
        .map(|g| g.re())
        .fold(f64::NEG_INFINITY, f64::max);
    let mut sum = T::zero();
    for g in terms {
        sum += ((g.clone() - T::cst(m)) * rho).exp();
    }
    T::cst(m) + sum.ln() / rho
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
    let v0: Vehicle<f64> = veh.map_fields(&mut |_, x| x.re());
    KsGrid::new(&v0, kind, speeds)?.value(veh, opts)
}
