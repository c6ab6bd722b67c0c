//! V-g and V-f charts of eigenvalue branches over a swept speed, and the
//! oscillatory window of a root locus.
//!
//! A complex-conjugate pair has the same damping ratio and the same |damped
//! frequency| on both members, so plotting both draws every pair twice, one
//! line hiding the other (and its legend colour). [`one_per_pair`] keeps, at
//! each speed, only the member with `Im >= 0` (and every real root); the
//! other member's samples are dropped, and a branch left with none is
//! dropped altogether, so every line on the chart is one pair or one real
//! root and each legend colour is a visible line.

use super::*;

/// One eigenvalue branch tracked over the speeds of a sweep.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RootBranch {
    /// Legend text.
    pub label: String,
    /// Real part per speed [1/s].
    pub re: Vec<f64>,
    /// Imaginary part per speed [rad/s].
    pub im: Vec<f64>,
}

impl RootBranch {
    /// A branch from its label and eigenvalue parts.
    pub fn new(label: impl Into<String>, re: Vec<f64>, im: Vec<f64>) -> Self {
        Self {
            label: label.into(),
            re,
            im,
        }
    }
}

/// A crossing of the imaginary axis, marked on the V-g (at zero damping)
/// and V-f (at its frequency) charts.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Crossing {
    /// Speed, in the charts' x unit.
    pub speed: f64,
    /// Frequency at the crossing \[Hz\] (0 for a real root).
    pub frequency_hz: f64,
    /// Destabilizing (filled diamond) or restabilizing (open diamond).
    pub destabilizing: bool,
    /// Text next to the marker, e.g. `"65.7 kt"`.
    pub label: String,
}

/// Options of [`v_g`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VgOptions {
    /// Largest damping-ratio range ever shown: a fitted range is cut to it,
    /// with a note naming what was clipped. The damping ratio of any
    /// eigenvalue lies in [-1, 1] (real roots at exactly -1 or +1), so the
    /// default cap, [-1.05, 1.05], only leaves room for the padding.
    pub zeta_cap: (f64, f64),
}

impl Default for VgOptions {
    fn default() -> Self {
        Self {
            zeta_cap: (-1.05, 1.05),
        }
    }
}

/// Samples closer to the real axis than this are real roots: 1e-9 of the
/// largest eigenvalue magnitude (the eigen-solver's relative accuracy is
/// about 1e-14, a tracked pair's imaginary part is orders above this).
fn real_tolerance(branches: &[RootBranch]) -> f64 {
    let scale = branches
        .iter()
        .flat_map(|b| b.re.iter().zip(&b.im))
        .map(|(r, i)| r.hypot(*i))
        .filter(|m| m.is_finite())
        .fold(1.0, f64::max);
    1e-9 * scale
}

/// The branches with, at each speed, the `Im < 0` member of every complex
/// pair removed (set to NaN), and branches left without any sample dropped.
/// Real roots (|Im| below 1e-9 of the largest |lambda|) are kept.
pub fn one_per_pair(branches: &[RootBranch]) -> Vec<RootBranch> {
    let tol = real_tolerance(branches);
    branches
        .iter()
        .map(|b| {
            let keep = |i: f64| i >= -tol;
            RootBranch {
                label: b.label.clone(),
                re: b
                    .re
                    .iter()
                    .zip(&b.im)
                    .map(|(r, i)| if keep(*i) { *r } else { f64::NAN })
                    .collect(),
                im: b
                    .im
                    .iter()
                    .map(|i| if keep(*i) { i.max(0.0) } else { f64::NAN })
                    .collect(),
            }
        })
        .filter(|b| {
            b.re.iter()
                .zip(&b.im)
                .any(|(r, i)| r.is_finite() && i.is_finite())
        })
        .collect()
}

fn check_branches(speeds: &[f64], branches: &[RootBranch]) -> Result<(), PlotError> {
    if branches.is_empty() {
        return Err(PlotError::Empty("no branches given"));
    }
    for b in branches {
        for len in [b.re.len(), b.im.len()] {
            if len != speeds.len() {
                return Err(PlotError::SeriesLength {
                    label: b.label.clone(),
                    x_len: speeds.len(),
                    y_len: len,
                });
            }
        }
    }
    Ok(())
}

/// Markers of the crossings, destabilizing ones first (so that the legend
/// names them first).
fn crossing_markers(crossings: &[Crossing], v_f: bool) -> Vec<Marker> {
    let mut ordered: Vec<&Crossing> = crossings.iter().collect();
    ordered.sort_by_key(|c| !c.destabilizing);
    ordered
        .into_iter()
        .map(|c| {
            let y = if v_f { c.frequency_hz.abs() } else { 0.0 };
            let m = Marker::new(c.label.clone(), c.speed, y);
            if c.destabilizing {
                m.filled().legend("destabilizing crossing")
            } else {
                m.legend("restabilizing crossing")
            }
        })
        .collect()
}

/// V-g chart: damping ratio `zeta = -Re / |lambda|` of each branch against
/// speed, one line per conjugate pair ([`one_per_pair`]), a dashed zero
/// line, and the crossings as diamonds at zero damping (filled:
/// destabilizing, open: restabilizing), named in the legend.
///
/// Without an explicit `y_range` the range is fitted to the drawn data
/// (5 % padding, zero included) and cut to `opts.zeta_cap`; when data lie
/// outside the range shown (the cap or an explicit `y_range`), a note under
/// the chart says so. Errors as for [`line_chart`], and a branch whose
/// length differs from `speeds`.
pub fn v_g(
    axes: &Axes,
    speeds: &[f64],
    branches: &[RootBranch],
    crossings: &[Crossing],
    opts: &VgOptions,
) -> Result<String, PlotError> {
    check_branches(speeds, branches)?;
    let series: Vec<Series> = one_per_pair(branches)
        .into_iter()
        .map(|b| {
            let zeta =
                b.re.iter()
                    .zip(&b.im)
                    .map(|(r, i)| {
                        let m = r.hypot(*i);
                        if m > 0.0 {
                            -r / m
                        } else if m == 0.0 {
                            0.0 // a root at the origin: neutral
                        } else {
                            f64::NAN // the dropped conjugate member
                        }
                    })
                    .collect();
            Series::new(b.label, speeds.to_vec(), zeta)
        })
        .collect();
    let (_, ys) = plottable(&series, false, false);
    let lo = ys.iter().copied().fold(0.0, f64::min);
    let hi = ys.iter().copied().fold(0.0, f64::max);
    let (ylo, yhi) = match axes.y_range {
        Some(r) => r,
        None => {
            let pad = 0.05 * (hi - lo).max(1e-3);
            (
                (lo - pad).max(opts.zeta_cap.0),
                (hi + pad).min(opts.zeta_cap.1),
            )
        }
    };
    let mut a = axes.clone().hline(0.0);
    a.y_range = Some((ylo, yhi));
    if lo < ylo || hi > yhi {
        let clipped = format!(
            "damping ratios outside [{}, {}] are clipped (data span {} to {})",
            format_sig(ylo, 3),
            format_sig(yhi, 3),
            format_sig(lo, 3),
            format_sig(hi, 3)
        );
        a.note = if a.note.is_empty() {
            clipped
        } else {
            format!("{}; {clipped}", a.note)
        };
    }
    line_chart_with_markers(&a, &series, &crossing_markers(crossings, false))
}

/// V-f chart: damped frequency `Im / 2 pi` \[Hz\] of each branch against
/// speed, one line per conjugate pair (real roots at 0 Hz), crossings as
/// diamonds at their frequency. Errors as for [`v_g`].
pub fn v_f(
    axes: &Axes,
    speeds: &[f64],
    branches: &[RootBranch],
    crossings: &[Crossing],
) -> Result<String, PlotError> {
    check_branches(speeds, branches)?;
    let series: Vec<Series> = one_per_pair(branches)
        .into_iter()
        .map(|b| {
            let hz =
                b.im.iter()
                    .map(|i| i / (2.0 * std::f64::consts::PI))
                    .collect();
            Series::new(b.label, speeds.to_vec(), hz)
        })
        .collect();
    line_chart_with_markers(axes, &series, &crossing_markers(crossings, true))
}

/// The window of a root locus that holds its oscillatory roots: real parts
/// from the leftmost complex root to the rightmost one (and the imaginary
/// axis), imaginary parts from just below 0 to the highest (real parts padded by
/// 8 %, imaginary by 3 % below and 8 % above); `None` when
/// there are no complex roots or when the window is not at least twice
/// narrower in real part than the whole locus (real roots do not dominate,
/// and a zoom would show nothing new).
pub fn oscillatory_window(branches: &[Series]) -> Option<((f64, f64), (f64, f64))> {
    let all: Vec<(f64, f64)> = branches
        .iter()
        .flat_map(|s| s.x.iter().copied().zip(s.y.iter().copied()))
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .collect();
    let scale = all.iter().map(|(x, y)| x.hypot(*y)).fold(1.0, f64::max);
    let tol = 1e-9 * scale;
    let osc: Vec<(f64, f64)> = all.iter().copied().filter(|(_, y)| *y > tol).collect();
    if osc.is_empty() {
        return None;
    }
    let xlo = osc.iter().map(|p| p.0).fold(0.0, f64::min);
    let xhi = osc.iter().map(|p| p.0).fold(0.0, f64::max);
    let yhi = osc.iter().map(|p| p.1).fold(0.0, f64::max);
    let full_lo = all.iter().map(|p| p.0).fold(0.0, f64::min);
    let full_hi = all.iter().map(|p| p.0).fold(0.0, f64::max);
    if 2.0 * (xhi - xlo) > full_hi - full_lo {
        return None;
    }
    let px = 0.08 * (xhi - xlo).max(1e-9);
    Some(((xlo - px, xhi + px), (-0.03 * yhi, 1.08 * yhi)))
}
