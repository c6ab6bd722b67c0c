//! Crossing refinement: safeguarded Newton on `Re lambda(V) = 0` with the
//! exact `d lambda / dV` (dual-number assembly) and eigenpair
//! continuation; re-solving a crossing for a changed vehicle.

use super::sweep::eig_of;
use super::track::{self, Tracking};
use super::{FlutterError, InstabilityPoint, PointEigen, PointKind, SpeedSystem, VehicleSystem};
use crate::linalg::{eig_derivative, eigen, Eigen};
use crate::model::ModelKind;
use crate::vehicle::Vehicle;
use nalgebra::{Complex, DMatrix};
use num_dual::Dual64;
use std::f64::consts::PI;

pub(super) struct Refined {
    pub(super) speed: f64,
    pub(super) lambda: Complex<f64>,
    pub(super) right: Vec<Complex<f64>>,
    pub(super) left: Vec<Complex<f64>>,
    pub(super) dlambda_dv: Complex<f64>,
    pub(super) a: DMatrix<f64>,
    pub(super) converged: bool,
}

/// The eigenpair at `speed` continuing a reference (`refe`, index `ri`),
/// with `d lambda / dV` from the dual assembly.
fn continue_at<S: SpeedSystem>(
    sys: &S,
    speed: f64,
    refe: &Eigen,
    ri: usize,
    pred: Complex<f64>,
) -> Result<(Eigen, usize, Complex<f64>, DMatrix<f64>), FlutterError> {
    let ad = sys.matrix_dual(Dual64::from(speed).derivative())?;
    let a = ad.map(|x| x.re);
    let da = ad.map(|x| x.eps);
    let e = eigen(&a).map_err(|source| FlutterError::Eigen { speed, source })?;
    let n = e.len();
    // the correlation column of every candidate j (track::correlation_matrix,
    // row `ri` only, normalized by the column sums of |W_ref V|): one
    // blocked product instead of n^3 scalar complex operations
    let prod = track::complex_product(&refe.left, &e.right);
    let mut best = (0, f64::NEG_INFINITY);
    for j in 0..n {
        let col = prod.column(j);
        let total: f64 = col.iter().map(|z| z.norm()).sum();
        let c = if total > 0.0 {
            col[ri].norm() / total
        } else {
            0.0
        };
        let sc = c * track::distance_weight(e.values[j], pred, refe.values[ri]);
        if sc > best.1 {
            best = (j, sc);
        }
    }
    let j = best.0;
    let dl = eig_derivative(&e, j, &da);
    Ok((e, j, dl, a))
}

/// Safeguarded Newton (bisection fallback) on `Re lambda_b(V) = 0` inside
/// the bracket `[speeds[k], speeds[k+1]]`, with eigenpair continuation from
/// the nearer bracket end.
pub(super) fn refine_crossing<S: SpeedSystem>(
    sys: &S,
    t: &Tracking,
    b: usize,
    k: usize,
    tol: f64,
) -> Result<Refined, FlutterError> {
    let (mut lo, mut hi) = (t.speeds[k], t.speeds[k + 1]);
    // the bracket ends as the tracker decomposed them (kept), else again
    let end = |k: usize, v: f64| -> Result<Eigen, FlutterError> {
        match t.kept_at(k) {
            Some(e) => Ok(e.clone()),
            None => eig_of(sys, v).map(|x| x.1),
        }
    };
    let elo = end(k, lo)?;
    let ehi = end(k + 1, hi)?;
    let (mut ilo, mut ihi) = (t.index[b][k], t.index[b][k + 1]);
    let sign_lo = t.values[b][k].re < 0.0;
    let (mut lam_lo, mut lam_hi) = (elo.values[ilo], ehi.values[ihi]);
    let (mut elo, mut ehi) = (elo, ehi);
    // start from the secant
    let (r0, r1) = (lam_lo.re, lam_hi.re);
    let mut x = if r1 != r0 {
        lo - r0 * (hi - lo) / (r1 - r0)
    } else {
        0.5 * (lo + hi)
    };
    let mut last: Option<Refined> = None;
    let mut width = hi - lo;
    for _ in 0..200 {
        x = x.clamp(lo, hi);
        let f = (x - lo) / (hi - lo).max(f64::MIN_POSITIVE);
        let pred = lam_lo + (lam_hi - lam_lo) * f;
        let (refe, ri) = if f < 0.5 { (&elo, ilo) } else { (&ehi, ihi) };
        let (e, j, dl, a) = continue_at(sys, x, refe, ri, pred)?;
        let lam = e.values[j];
        let here = Refined {
            speed: x,
            lambda: lam,
            right: (0..e.len()).map(|q| e.right[(q, j)]).collect(),
            left: (0..e.len()).map(|q| e.left[(j, q)]).collect(),
            dlambda_dv: dl,
            a,
            converged: true,
        };
        if (lam.re < 0.0) == sign_lo {
            lo = x;
            lam_lo = lam;
            elo = e;
            ilo = j;
        } else {
            hi = x;
            lam_hi = lam;
            ehi = e;
            ihi = j;
        }
        let newton = x - lam.re / dl.re;
        let inside = newton.is_finite() && newton >= lo && newton <= hi;
        if lam.re == 0.0 || hi - lo < tol || (inside && (newton - x).abs() < tol) {
            return Ok(here);
        }
        // Newton while it keeps the bracket shrinking fast, else bisection.
        let fast = hi - lo <= 0.5 * width;
        x = if inside && (fast || last.is_none()) {
            newton
        } else {
            0.5 * (lo + hi)
        };
        width = hi - lo;
        last = Some(Refined {
            converged: false,
            ..here
        });
    }
    last.ok_or_else(|| FlutterError::Range("crossing refinement did not start".into()))
}

/// Re-solve a crossing for a (slightly) changed vehicle by Newton on
/// `Re lambda(V) = 0` from `point`, following its eigenvector (for finite
/// differences, continuation in a design loop). `tol` in speed units.
pub fn resolve(
    veh: &Vehicle<f64>,
    kind: ModelKind,
    point: &InstabilityPoint,
    tol: f64,
) -> Result<InstabilityPoint, FlutterError> {
    let sys = VehicleSystem::new(veh, kind)?;
    let mut x = point.speed;
    let mut lam_ref = point.eigenpair.lambda;
    let mut v_ref = point.eigenpair.right.clone();
    let mut prev_step = f64::INFINITY;
    for iter in 0..50 {
        let ad = sys.matrix_dual(Dual64::from(x).derivative())?;
        let a = ad.map(|z| z.re);
        let e = eigen(&a).map_err(|source| FlutterError::Eigen { speed: x, source })?;
        let n = e.len();
        if v_ref.len() != n {
            return Err(FlutterError::Range(
                "resolve: the point belongs to a model of another size".into(),
            ));
        }
        let nref = v_ref.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        let j = (0..n)
            .max_by(|&p, &q| {
                let score = |j: usize| {
                    let s: Complex<f64> = v_ref
                        .iter()
                        .enumerate()
                        .map(|(k, vk)| vk.conj() * e.right[(k, j)])
                        .sum();
                    s.norm() / nref * track::distance_weight(e.values[j], lam_ref, lam_ref)
                };
                score(p).total_cmp(&score(q))
            })
            .unwrap_or(0);
        let da = ad.map(|z| z.eps);
        let dl = eig_derivative(&e, j, &da);
        let lam = e.values[j];
        let step = -lam.re / dl.re;
        if !step.is_finite() {
            return Err(FlutterError::Repeated {
                branch: point.branch.clone(),
                speed: x,
            });
        }
        // Converged at the tolerance, or at the round-off floor of the
        // eigenvalues (Newton steps stop shrinking).
        let floor = iter >= 3 && step.abs() >= 0.5 * prev_step && step.abs() < 1e-8 * x.abs();
        if step.abs() < tol || floor {
            let mut p = point.clone();
            p.speed = x + step;
            p.frequency_hz = match p.kind {
                PointKind::Flutter | PointKind::Phugoid => lam.im / (2.0 * PI),
                PointKind::Divergence => 0.0,
            };
            p.wn = lam.norm();
            p.slope = dl.re;
            p.residual = (lam.re + dl.re * step).abs();
            p.converged = true;
            p.eigenpair = PointEigen {
                lambda: lam,
                right: (0..n).map(|q| e.right[(q, j)]).collect(),
                left: (0..n).map(|q| e.left[(j, q)]).collect(),
                dlambda_dv: dl,
                a,
            };
            return Ok(p);
        }
        lam_ref = lam + dl * step;
        v_ref = (0..n).map(|q| e.right[(q, j)]).collect();
        x += step;
        prev_step = step.abs();
    }
    let mut p = point.clone();
    p.converged = false;
    Ok(p)
}
