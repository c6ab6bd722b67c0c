//! Sweeps by continuation (issue 12, part 3): adaptive speed steps instead
//! of a fixed grid.
//!
//! Every accepted speed has a full decomposition and the exact
//! `d lambda / dV = w (dA/dV) v / (w v)` of every pair (dual-number
//! assembly, [`super::predict::first_order_changes`]). A step `h` from `V0`
//! to `V1` is matched by [`super::predict::match_changes`] with the
//! first-order changes `h lambda'(V0)` (forward) and `h lambda'(V1)`
//! (backward): their difference is `h^2 lambda'' + O(h^3)`, twice the
//! forward predictor's error, and a match is accepted only where every
//! rival eigenvalue is more than [`super::predict::MARGIN`] error
//! estimates away, in both directions, and the matches form a permutation.
//! On top of that, the cubic Hermite interpolant of every branch's
//! `Re lambda` (values and exact slopes at both ends) must not change sign
//! inside the step unless the ends do, and only once where they do: a
//! root pair crossing the axis and coming back within a step is a
//! rejected step, not a missed crossing.
//!
//! **Step control.** The first step is the user's `step`; after an
//! accepted step of length `h1` the next aims at `h1 sqrt(TARGET / ratio)`
//! (the predictor error grows as `h^2`; `ratio` is how close the match
//! came to ambiguity), at least `h1 / 2` and at most twice the step
//! planned, and is kept between `step / 2^max_refinements` and
//! `max(step, (to - from) / 32)`. A rejected
//! step (ambiguous match, failed Hermite check, a decomposition that
//! failed at the trial speed) is halved; each halving counts as a
//! refinement against the same budget as the grid tracker's bisections
//! ([`super::TrackOptions::max_total_refinements`]). At the smallest step,
//! or once the budget is spent, the step is matched by eigenvector
//! correlation as on the grid ([`super::track`]), and recorded weak where
//! the correlation stays below [`super::TrackOptions::min_correlation`]
//! (with `budget_exhausted` set when the budget ran out): the tracking
//! statuses mean what they mean for the grid.
//!
//! **Two cores.** From [`SPECULATE_FROM`] states on, each iteration
//! decomposes the trial speed `V + h` and the speculative next one
//! `V + 2h` in parallel (rayon); a point not used
//! yet is kept for the following steps (after a rejection the old trial
//! speed is the new speculative one, after an acceptance the speculative
//! speed is the next trial).
//!
//! The locus is reported at the accepted speeds only: the sweep's `speeds`
//! are not the user's grid.

use super::predict::{first_order_changes, match_changes};
use super::track::{self, default_refinement_budget, Tracking};
use super::{FlutterError, SpeedSystem, SweepOptions};
use crate::linalg::{eigen, Eigen};
use nalgebra::Complex;
use num_dual::Dual64;

/// The aimed-at `ratio` of an accepted step (1: the edge of ambiguity).
const TARGET: f64 = 0.25;

/// Largest step as a fraction of the speed range.
const MAX_SPAN: f64 = 1.0 / 32.0;

/// Smallest state count for which the speculative next speed is decomposed
/// on the second core (below it the hand-off costs more than it saves).
const SPECULATE_FROM: usize = 30;

/// Interior samples of the Hermite sign check.
const SAMPLES: usize = 32;

/// A continuation point: the decomposition at `speed` and the exact
/// `d lambda / dV` of every pair.
pub(super) struct Point {
    pub(super) speed: f64,
    pub(super) eig: Eigen,
    rate: Vec<Complex<f64>>,
}

/// The decomposition and eigenvalue rates at `speed` (one dual assembly:
/// its real part is `A(V)`, its eps part `dA/dV`).
pub(super) fn point<S: SpeedSystem>(sys: &S, speed: f64) -> Result<Point, FlutterError> {
    let ad = sys.matrix_dual(Dual64::from(speed).derivative())?;
    let a = ad.map(|x| x.re);
    let da = ad.map(|x| x.eps);
    let eig = eigen(&a).map_err(|source| FlutterError::Eigen { speed, source })?;
    let rate = first_order_changes(&eig, &da);
    Ok(Point { speed, eig, rate })
}

/// Sign changes of the cubic Hermite interpolant on `[0, 1]` with values
/// `r0`, `r1` and slopes (per unit step) `m0`, `m1`, counted at
/// [`SAMPLES`] interior points and the ends.
fn hermite_sign_changes(r0: f64, m0: f64, r1: f64, m1: f64) -> usize {
    let mut changes = 0;
    let mut last = r0 < 0.0;
    for k in 1..=SAMPLES + 1 {
        let t = k as f64 / (SAMPLES + 1) as f64;
        let p = if k == SAMPLES + 1 {
            r1
        } else {
            let (t2, t3) = (t * t, t * t * t);
            (2.0 * t3 - 3.0 * t2 + 1.0) * r0
                + (t3 - 2.0 * t2 + t) * m0
                + (-2.0 * t3 + 3.0 * t2) * r1
                + (t3 - t2) * m1
        };
        let s = p < 0.0;
        if s != last {
            changes += 1;
            last = s;
        }
    }
    changes
}

/// Whether no branch's `Re lambda` hides a crossing inside the step
/// `p0 -> p1` (the cubic Hermite interpolant with the exact slopes changes
/// sign exactly when the ends do): pair `i` of `p0` continuing as pair
/// `j` of `p1` for `i = perm[b]`, `j = assign[b]`.
fn hermite_ok(p0: &Point, p1: &Point, perm: &[usize], assign: &[usize]) -> bool {
    let h = p1.speed - p0.speed;
    perm.iter().zip(assign).all(|(&i, &j)| {
        let (r0, r1) = (p0.eig.values[i].re, p1.eig.values[j].re);
        let ends = usize::from((r0 < 0.0) != (r1 < 0.0));
        hermite_sign_changes(r0, h * p0.rate[i].re, r1, h * p1.rate[j].re) == ends
    })
}

/// The predictor match of the step `p0 -> p1` (`assign[i] = j`: pair `i`
/// of `p0` continues as pair `j` of `p1`) and its ratio, or `None` where
/// the step must be refined (module docs).
fn judge(p0: &Point, p1: &Point) -> Option<(Vec<usize>, f64)> {
    let h = p1.speed - p0.speed;
    let n = p0.eig.len();
    if p1.eig.len() != n {
        return None;
    }
    let dl0: Vec<Complex<f64>> = p0.rate.iter().map(|r| r * h).collect();
    let dl1: Vec<Complex<f64>> = p1.rate.iter().map(|r| r * h).collect();
    let m = match_changes(&p0.eig, &dl0, &p1.eig, &dl1, &vec![0.0; n])?;
    let identity: Vec<usize> = (0..n).collect();
    hermite_ok(p0, p1, &identity, &m.assign).then_some((m.assign, m.ratio))
}

/// The computed point at `speed` among `ahead` (within rounding of the
/// step arithmetic).
fn find(ahead: &[Point], speed: f64) -> Option<usize> {
    ahead
        .iter()
        .position(|p| (p.speed - speed).abs() <= 1e-12 * speed.abs().max(1.0))
}

/// Follow every eigenvalue from `opts.from` to `opts.to` by continuation;
/// also returns the decomposition at the first speed (for the branch
/// names).
pub(super) fn continuation<S: SpeedSystem + Sync>(
    sys: &S,
    opts: &SweepOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<(Tracking, Eigen), FlutterError> {
    let grid_len = opts.grid_len()?;
    let (from, to) = (opts.from, opts.to);
    let depth = i32::try_from(opts.track.max_refinements).unwrap_or(i32::MAX);
    let h_min = opts.step * 0.5f64.powi(depth);
    let h_max = opts.step.max((to - from) * MAX_SPAN);
    let h_floor = opts.step.min(h_max);
    let mut h = h_floor;
    let mut cur = point(sys, from)?;
    let e0 = cur.eig.clone();
    let n = e0.len();
    let budget = opts
        .track
        .max_total_refinements
        .unwrap_or_else(|| default_refinement_budget(grid_len));
    let mut out = Tracking::start(from, &e0, budget);
    let mut perm: Vec<usize> = (0..n).collect();
    let mut prev: Option<(f64, Vec<Complex<f64>>)> = None;
    // computed points beyond `cur`, not used yet
    let mut ahead: Vec<Point> = Vec::new();
    while cur.speed < to {
        // the trial: the farthest computed point within h, else cur + h
        // (the range's end if within a hundredth of a step of it)
        let reach = cur.speed + h * (1.0 + 1e-9);
        let t1 = ahead
            .iter()
            .filter(|p| p.speed <= reach && p.speed >= cur.speed + 0.5 * h)
            .map(|p| p.speed)
            .fold(None, |a: Option<f64>, s| Some(a.map_or(s, |a| a.max(s))))
            .unwrap_or_else(|| {
                let t = cur.speed + h;
                if t >= to - 0.01 * h {
                    to
                } else {
                    t
                }
            });
        // speculate only where a decomposition outweighs a thread hand-off
        let t2 = if t1 < to && n >= SPECULATE_FROM {
            let t = t1 + h;
            if t >= to - 0.01 * h {
                to
            } else {
                t
            }
        } else {
            t1
        };
        let missing: Vec<f64> = [t1, t2]
            .into_iter()
            .filter(|&v| find(&ahead, v).is_none())
            .fold(Vec::new(), |mut m, v| {
                if !m.contains(&v) {
                    m.push(v);
                }
                m
            });
        let (r1, r2) = match missing.as_slice() {
            [a, b] => rayon::join(|| Some(point(sys, *a)), || Some(point(sys, *b))),
            [a] => (Some(point(sys, *a)), None),
            _ => (None, None),
        };
        let mut trial_failed = None;
        for (v, r) in missing.iter().zip([r1, r2].into_iter().flatten()) {
            match r {
                Ok(p) => ahead.push(p),
                // a failed speculative point is simply not kept
                Err(e) if *v == t1 => trial_failed = Some(e),
                Err(_) => {}
            }
        }
        let can_refine = out.refinements < out.refinement_budget;
        let smallest = t1 - cur.speed <= 1.5 * h_min;
        if let Some(err) = trial_failed {
            // a (nearly) defective matrix at the trial speed: step around it
            match err {
                FlutterError::Eigen { .. } if can_refine && !smallest => {
                    out.refinements += 1;
                    h = 0.5 * (t1 - cur.speed);
                    continue;
                }
                err => return Err(err),
            }
        }
        let Some(i1) = find(&ahead, t1) else {
            return Err(FlutterError::Range(format!(
                "continuation: no decomposition at speed {t1}"
            )));
        };
        let p1 = ahead.swap_remove(i1);
        let h1 = p1.speed - cur.speed;
        let judged = judge(&cur, &p1);
        let (assign, c) = match judged {
            Some((m, ratio)) => {
                let assign: Vec<usize> = perm.iter().map(|&i| m[i]).collect();
                let c = track::correlation_matrix(&cur.eig, &p1.eig);
                // the error grows as h^2: the step that would reach TARGET,
                // at most twice the planned one and at least half the taken
                // one; below the user's step (where the correlation decides
                // as on the grid) at least doubled, as a bisection climbs
                let aim = h1 * (TARGET / ratio.max(1e-12)).sqrt();
                h = aim
                    .clamp(0.5 * h1, 2.0 * h.max(h1))
                    .max(h_floor.min(2.0 * h1))
                    .clamp(h_min, h_max);
                (assign, c)
            }
            None => {
                // at the grid's step or finer, the grid's rule: a step the
                // eigenvector correlation settles is accepted
                let correlate = || {
                    track::correlation_step(
                        cur.speed,
                        &cur.eig,
                        &perm,
                        prev.clone(),
                        p1.speed,
                        &p1.eig,
                    )
                };
                let corr = (h1 <= h_floor * (1.0 + 1e-9)).then(correlate);
                let strong = corr.as_ref().is_some_and(|(assign, worst, _)| {
                    *worst >= opts.track.min_correlation && hermite_ok(&cur, &p1, &perm, assign)
                });
                match corr {
                    Some((assign, _, c)) if strong => {
                        h = h_floor.min(2.0 * h1).clamp(h_min, h_max);
                        (assign, c)
                    }
                    _ if can_refine && !smallest => {
                        out.refinements += 1;
                        h = 0.5 * h1;
                        ahead.push(p1);
                        continue;
                    }
                    corr => {
                        let (assign, worst, c) = corr.unwrap_or_else(correlate);
                        if worst < opts.track.min_correlation {
                            out.weak_steps.push(p1.speed);
                            if !smallest && out.budget_exhausted.is_none() {
                                out.budget_exhausted = Some(p1.speed);
                            }
                        }
                        h = h_floor.min(2.0 * h1).clamp(h_min, h_max);
                        (assign, c)
                    }
                }
            }
        };
        out.push(&cur.eig, &perm, p1.speed, &p1.eig, &assign, &c);
        prev = Some((cur.speed, perm.iter().map(|&i| cur.eig.values[i]).collect()));
        perm = assign;
        cur = p1;
        ahead.retain(|p| p.speed > cur.speed);
        let done = ((cur.speed - from) / opts.step).round() as usize;
        progress(done.min(grid_len - 1), grid_len);
    }
    Ok((out, e0))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Hermite check sees a dip across zero between two negative ends
    /// (values -1, -1, slopes +6, -6: the cubic peaks at +0.5 at t = 1/2),
    /// one crossing for ends of opposite sign, none for a monotone step.
    #[test]
    fn hermite_sign_changes_counts_hidden_crossings() {
        assert_eq!(hermite_sign_changes(-1.0, 6.0, -1.0, -6.0), 2);
        assert_eq!(hermite_sign_changes(-1.0, 2.0, 1.0, 2.0), 1);
        assert_eq!(hermite_sign_changes(-2.0, 0.5, -1.0, 0.5), 0);
    }
}
