//! Flutter and divergence analysis by speed sweep (paper Secs. V.B and
//! VI.D, "velocity root locus", Figures 5 and 18).
//!
//! The model is assembled at each speed of a sweep at fixed air density,
//! with the non-dimensional derivatives held constant (quasi-steady: no
//! Mach or reduced-frequency dependence). The trim lift coefficient
//! `C_L0 = W / (qbar S)` (docs/CONVENTIONS.md, in `X_alpha` and `Z_u`) changes
//! with speed because assembly uses the swept speed.
//!
//! - [`mod@track`]: every eigenvalue followed by first-order prediction
//!   ([`predict`]) where it is unambiguous, else by eigenvector correlation,
//!   unique (Hungarian) assignment and adaptive bisection of weak steps.
//! - Instability points: every crossing of `Re lambda = 0` on every branch,
//!   oscillatory (flutter) or real (divergence), refined by safeguarded
//!   Newton on `Re lambda(V)` with the exact derivative
//!   `d lambda / dV = w (dA/dV) v / (w v)` (dual-number assembly), with
//!   eigenpair continuation.
//! - Gradients of a point w.r.t. every registry parameter by the implicit
//!   function theorem, `V* = V0 - Re lambda(V0, p) / (dRe lambda / dV)`
//!   ([`lift_point`]; all parameters at once:
//!   [`crate::evaluate::sensitivity::point_gradient`]).
//! - [`ks`]: a KS-aggregated damping constraint for optimizers.

mod continuation;
mod crossing;
mod hungarian;
pub mod ks;
mod lift;
pub mod predict;
mod sweep;
mod system;
pub mod track;

pub use crate::linalg::eig_derivative;
pub use crossing::resolve;
pub use ks::{ks_damping, KsGrid, KsOptions};
pub use lift::{lift_point, point_cotangents};
pub use sweep::sweep;
pub use system::{MatrixFamily, SpeedSystem, VehicleSystem};
pub use track::{default_refinement_budget, track, TrackOptions, Tracking};

use crate::linalg::LinalgError;
use crate::model::{ModelError, ModelKind};
use crate::vehicle::Vehicle;
use nalgebra::{Complex, DMatrix};
use serde::Serialize;
use thiserror::Error;

/// The note every flutter result carries.
pub const NOTE: &str = "derivatives held constant over the sweep (quasi-steady, no Mach or reduced-frequency \
     dependence); air density fixed at the file's flight condition; trim C_L0 = W/(qbar S) follows the swept speed";

/// Why a flutter analysis could not run. Numerical trouble inside a sweep
/// (weak tracking, a crossing that does not converge) is reported in the
/// result instead.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum FlutterError {
    #[error("flutter sweep: {0}")]
    Range(String),
    #[error(transparent)]
    Model(#[from] ModelError),
    #[error("eigenanalysis failed at speed {speed}: {source}")]
    Eigen { speed: f64, source: LinalgError },
    #[error(
        "the eigenvalue of branch `{branch}` at speed {speed} is (nearly) repeated: it has no derivative there"
    )]
    Repeated { branch: String, speed: f64 },
    #[error("unknown sweep method `{0}`: expected `grid` or `continuation`")]
    Method(String),
}

/// How a sweep chooses its speeds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Every speed of the grid `from, from + step, ..., to`, plus the
    /// bisection points of weak steps ([`mod@track`]).
    #[default]
    Grid,
    /// Adaptive steps set by the predictor error, starting at `step`
    /// (`continuation` module docs); the locus is reported at the accepted
    /// speeds only.
    Continuation,
}

impl Method {
    /// The word used on the command line, in files and JSON.
    pub fn name(self) -> &'static str {
        match self {
            Method::Grid => "grid",
            Method::Continuation => "continuation",
        }
    }
}

impl std::str::FromStr for Method {
    type Err = FlutterError;
    fn from_str(s: &str) -> Result<Self, FlutterError> {
        match s.trim().to_ascii_lowercase().as_str() {
            "grid" => Ok(Method::Grid),
            "continuation" => Ok(Method::Continuation),
            _ => Err(FlutterError::Method(crate::fmt::printable(s.trim(), 20))),
        }
    }
}

/// Sweep settings (speeds in the system's speed unit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepOptions {
    pub from: f64,
    pub to: f64,
    pub step: f64,
    pub track: TrackOptions,
    /// Convergence tolerance of crossing speeds (speed unit).
    pub tol: f64,
    /// Fixed grid (default) or continuation.
    pub method: Method,
}

impl SweepOptions {
    /// A sweep with default tracking and a crossing tolerance of `1e-9 max(to, 1)`.
    pub fn new(from: f64, to: f64, step: f64) -> Self {
        SweepOptions {
            from,
            to,
            step,
            track: TrackOptions::default(),
            tol: 1e-9 * to.abs().max(1.0),
            method: Method::Grid,
        }
    }
    fn grid(&self) -> Result<Vec<f64>, FlutterError> {
        let n = self.grid_len()?;
        let (a, b, h) = (self.from, self.to, self.step);
        Ok((0..n).map(|k| (a + h * k as f64).min(b)).collect())
    }
    /// The number of grid speeds `from, from + step, ..., to` (checking
    /// the range; at most 10^7 + 1).
    pub fn grid_len(&self) -> Result<usize, FlutterError> {
        let (a, b, h) = (self.from, self.to, self.step);
        if !(a.is_finite() && b.is_finite() && h.is_finite()) || a <= 0.0 || b <= a || h <= 0.0 {
            return Err(FlutterError::Range(format!(
                "expected 0 < from < to and step > 0, found from {a}, to {b}, step {h}"
            )));
        }
        let n = ((b - a) / h).ceil();
        if n > 1e7 {
            return Err(FlutterError::Range(format!(
                "{n} steps: choose a larger step"
            )));
        }
        Ok(n as usize + 1)
    }
}

/// What a crossing is: flutter (oscillatory), divergence (real root) or a
/// phugoid crossing (named by what it is, not called flutter).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum PointKind {
    /// An oscillatory crossing of an aeroelastic or short-period branch.
    Flutter,
    /// A real root crossing zero (static divergence).
    Divergence,
    /// An oscillatory crossing of the phugoid branch: a flight-dynamics
    /// (rigid-body, low-frequency) instability or its end, not flutter.
    Phugoid,
}

impl PointKind {
    /// Whether the crossing root is complex (has a frequency).
    pub fn oscillatory(self) -> bool {
        self != PointKind::Divergence
    }
    /// The word used in tables and JSON.
    pub fn name(self) -> &'static str {
        match self {
            PointKind::Flutter => "flutter",
            PointKind::Divergence => "divergence",
            PointKind::Phugoid => "phugoid",
        }
    }
}

/// Whether the root moves into (destabilizing) or out of the right half plane
/// with increasing speed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    Destabilizing,
    Restabilizing,
}

impl Direction {
    pub fn name(self) -> &'static str {
        match self {
            Direction::Destabilizing => "destabilizing",
            Direction::Restabilizing => "restabilizing",
        }
    }
}

/// One crossing of the imaginary axis.
#[derive(Debug, Clone, Serialize)]
pub struct InstabilityPoint {
    pub kind: PointKind,
    /// Name of the branch (its low-speed identity).
    pub branch: String,
    /// Index into [`FlutterSweep::branches`].
    pub branch_index: usize,
    /// Crossing speed, in the system's speed unit.
    pub speed: f64,
    /// `Im lambda / 2 pi` at the crossing, Hz (0 for divergence).
    pub frequency_hz: f64,
    /// `|lambda|`, rad/s.
    pub wn: f64,
    pub direction: Direction,
    /// `dRe lambda / dV` at the crossing.
    pub slope: f64,
    /// `|Re lambda|` at the returned speed.
    pub residual: f64,
    /// False if the refinement did not reach the tolerance.
    pub converged: bool,
    /// The eigenvalue, its right eigenvector and left eigenvector (`w v = 1`)
    /// and `d lambda / dV` at the crossing (for [`lift_point`]).
    #[serde(skip)]
    pub eigenpair: PointEigen,
}

/// Eigen data of a crossing.
#[derive(Debug, Clone, Default)]
pub struct PointEigen {
    pub lambda: Complex<f64>,
    pub right: Vec<Complex<f64>>,
    pub left: Vec<Complex<f64>>,
    pub dlambda_dv: Complex<f64>,
    /// The (f64) state matrix at the crossing.
    pub a: DMatrix<f64>,
}

/// One tracked branch, as reported.
#[derive(Debug, Clone, Serialize)]
pub struct Branch {
    /// Low-speed identity (`analysis::modes::identify` at the first speed);
    /// the `Im < 0` member of a pair that later splits is `<mode>_conj`.
    pub name: String,
    /// Identification confidence at the first speed (participation, 0..1).
    pub identification: f64,
    /// Tracking confidence: the smallest step correlation along the branch.
    pub confidence: f64,
    pub re: Vec<f64>,
    pub im: Vec<f64>,
    pub wn: Vec<f64>,
    pub zeta: Vec<f64>,
    /// Index into [`Tracking::values`].
    #[serde(skip)]
    pub track_index: usize,
}

/// The result of a sweep.
#[derive(Debug, Clone, Serialize)]
pub struct FlutterSweep {
    pub kind: ModelKind,
    /// How the speeds were chosen.
    pub method: Method,
    /// Speeds of the tracked points, speed unit: the grid plus bisection
    /// points ([`Method::Grid`]), or the accepted continuation steps
    /// ([`Method::Continuation`]; not the user's grid).
    pub speeds: Vec<f64>,
    /// Branches with `Im >= 0` somewhere (one per conjugate pair, every
    /// real pole).
    pub branches: Vec<Branch>,
    /// Every crossing, ordered by speed. Empty: none in range.
    pub points: Vec<InstabilityPoint>,
    /// Bisection points added by the tracker.
    pub refinements: usize,
    /// Speeds where tracking stayed weak at the deepest refinement (or
    /// after the bisection budget ran out).
    pub weak_steps: Vec<f64>,
    /// How well the branches are resolved.
    pub tracking: TrackingStatus,
}

/// How well a sweep's branches are resolved. JSON: `{"status":
/// "resolved"}`, `{"status": "weak", "weak_steps": n}` or `{"status":
/// "degenerate", "refinements", "budget", "weak_steps", "from_speed"}`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum TrackingStatus {
    /// Every step reached [`TrackOptions::min_correlation`] (after bisection).
    Resolved,
    /// Some steps stayed weak at the deepest bisection: isolated points
    /// where eigenvector correlation cannot decide (a pair splitting into
    /// two real roots, an exact coalescence). Branches elsewhere are
    /// unaffected.
    Weak { weak_steps: usize },
    /// The sweep's bisection budget ([`TrackOptions::max_total_refinements`])
    /// ran out: eigenvector correlation did not resolve the branches (nearly
    /// repeated eigenvalues everywhere, eigenvectors turning faster than
    /// any refinement resolves, degenerate inputs). Branch identities from
    /// `from_speed` on, and the crossings found on them, are not reliable.
    Degenerate {
        refinements: usize,
        budget: usize,
        weak_steps: usize,
        from_speed: f64,
    },
}

impl TrackingStatus {
    /// The status of a tracking result.
    pub fn of(t: &Tracking) -> Self {
        match t.budget_exhausted {
            Some(from_speed) => TrackingStatus::Degenerate {
                refinements: t.refinements,
                budget: t.refinement_budget,
                weak_steps: t.weak_steps.len(),
                from_speed,
            },
            None if t.weak_steps.is_empty() => TrackingStatus::Resolved,
            None => TrackingStatus::Weak {
                weak_steps: t.weak_steps.len(),
            },
        }
    }
}

/// Sweep a vehicle's model over speed (file speed units).
pub fn flutter(
    veh: &Vehicle<f64>,
    kind: ModelKind,
    opts: &SweepOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<FlutterSweep, FlutterError> {
    let sys = VehicleSystem::new(veh, kind)?;
    let mut s = sweep(&sys, opts, progress)?;
    s.kind = kind;
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_ranges_are_errors() {
        for (a, b, h) in [(0.0, 10.0, 1.0), (10.0, 5.0, 1.0), (1.0, 5.0, 0.0)] {
            assert!(matches!(
                SweepOptions::new(a, b, h).grid(),
                Err(FlutterError::Range(_))
            ));
        }
        let g = SweepOptions::new(1.0, 2.0, 0.3).grid().unwrap();
        assert_eq!(g.len(), 5);
        assert_eq!(*g.last().unwrap(), 2.0);
    }

    #[test]
    fn tracking_status_from_tracking_and_its_json() {
        let mut t = Tracking {
            speeds: vec![1.0, 2.0],
            values: vec![],
            index: vec![],
            correlation: vec![],
            refinements: 3,
            weak_steps: vec![],
            refinement_budget: 68,
            budget_exhausted: None,
            kept: vec![],
        };
        assert_eq!(TrackingStatus::of(&t), TrackingStatus::Resolved);
        t.weak_steps = vec![1.5, 2.0];
        assert_eq!(
            TrackingStatus::of(&t),
            TrackingStatus::Weak { weak_steps: 2 }
        );
        t.budget_exhausted = Some(1.5);
        let d = TrackingStatus::of(&t);
        assert_eq!(
            serde_json::to_value(&d).unwrap(),
            serde_json::json!({"status": "degenerate", "refinements": 3, "budget": 68,
                               "weak_steps": 2, "from_speed": 1.5})
        );
    }
}
