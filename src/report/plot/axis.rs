//! Axes: range fitting and validation, tick choice and tick labels, linear
//! or logarithmic mapping (plotters' own coordinate types do the mapping).

use super::*;
use plotters::coord::combinators::{IntoLogRange, LogCoord};
use plotters::coord::types::RangedCoordf64;

#[derive(Debug, Clone)]
pub(super) enum TickFormat {
    /// Fixed-point with this many decimals.
    Fixed(usize),
    /// Scientific with this many mantissa decimals.
    Sci(usize),
    /// Decades and their 2x/5x multiples.
    Log,
    /// Tick `i` is labelled with the `i`-th string.
    Category(Vec<String>),
}

impl TickFormat {
    pub(super) fn format(&self, v: f64) -> String {
        match self {
            TickFormat::Fixed(d) => {
                let s = format!("{v:.d$}", d = *d);
                // Avoid "-0.0".
                if s.trim_start_matches('-')
                    .chars()
                    .all(|c| c == '0' || c == '.')
                {
                    s.trim_start_matches('-').to_string()
                } else {
                    s
                }
            }
            TickFormat::Sci(d) => {
                if v == 0.0 {
                    "0".to_string()
                } else {
                    format!("{v:.d$e}", d = *d)
                }
            }
            TickFormat::Log => {
                if v <= 0.0 || !v.is_finite() {
                    return String::new();
                }
                let k = (v.log10() + 1e-9).floor() as i32;
                let m = (v / 10f64.powi(k)).round();
                if (-3..=5).contains(&k) {
                    if k < 0 {
                        format!("{v:.d$}", d = (-k) as usize)
                    } else {
                        format!("{v:.0}")
                    }
                } else if m == 1.0 {
                    format!("1e{k}")
                } else {
                    format!("{m}e{k}")
                }
            }
            TickFormat::Category(names) => {
                let i = v.round();
                if i >= 0.0 && (i as usize) < names.len() && (v - i).abs() < 1e-6 {
                    names[i as usize].clone()
                } else {
                    String::new()
                }
            }
        }
    }
}

/// A plotters coordinate: linear or log mapping with our own tick choice.
#[derive(Debug, Clone)]
pub(super) struct AxisSpec {
    pub(super) lo: f64,
    pub(super) hi: f64,
    pub(super) log: bool,
    pub(super) major: Vec<f64>,
    pub(super) minor: Vec<f64>,
    pub(super) format: TickFormat,
}

impl AxisSpec {
    /// Linear or log axis over `[lo, hi]` with about `target` labelled ticks.
    /// The range must already be valid (see [`check_range`]).
    pub(super) fn numeric(lo: f64, hi: f64, log: bool, target: usize) -> Self {
        let (major, minor, format) = if log {
            log_ticks(lo, hi, target)
        } else {
            linear_ticks(lo, hi, target)
        };
        Self {
            lo,
            hi,
            log,
            major,
            minor,
            format,
        }
    }

    /// Category axis: `names[i]` centred at position `i`, range `[-0.5, n - 0.5]`.
    pub(super) fn categories(names: Vec<String>) -> Self {
        let n = names.len();
        Self {
            lo: -0.5,
            hi: n as f64 - 0.5,
            log: false,
            major: (0..n).map(|i| i as f64).collect(),
            minor: Vec::new(),
            format: TickFormat::Category(names),
        }
    }

    /// Coordinate in which the axis is linear.
    pub(super) fn t(&self, v: f64) -> f64 {
        if self.log {
            v.log10()
        } else {
            v
        }
    }

    pub(super) fn t_inv(&self, t: f64) -> f64 {
        if self.log {
            10f64.powf(t)
        } else {
            t
        }
    }

    /// Whether `v` can be placed on this axis at all.
    pub(super) fn accepts(&self, v: f64) -> bool {
        v.is_finite() && (!self.log || v > 0.0)
    }

    pub(super) fn contains(&self, v: f64) -> bool {
        let tol = 1e-9 * (self.t(self.hi) - self.t(self.lo));
        self.accepts(v) && self.t(v) >= self.t(self.lo) - tol && self.t(v) <= self.t(self.hi) + tol
    }

    pub(super) fn tick_labels(&self) -> impl Iterator<Item = String> + '_ {
        self.major.iter().map(|&v| self.format.format(v))
    }
}

impl Ranged for AxisSpec {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    /// Pixel of `value`: plotters' own linear ([`RangedCoordf64`]) or
    /// logarithmic ([`LogCoord`]) mapping; only the tick choice is ours.
    /// Values off the axis (clipped data never are) saturate in the cast.
    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        if self.log {
            LogCoord::from((self.lo..self.hi).log_scale()).map(value, limit)
        } else {
            RangedCoordf64::from(self.lo..self.hi).map(value, limit)
        }
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.minor.clone()
        } else {
            self.major.clone()
        }
    }

    fn range(&self) -> Range<f64> {
        self.lo..self.hi
    }
}

pub(super) fn linear_ticks(lo: f64, hi: f64, target: usize) -> (Vec<f64>, Vec<f64>, TickFormat) {
    let span = hi - lo;
    let raw = span / target.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw * (1.0 - 1e-9))
        .unwrap_or(10.0 * mag);
    let first = (lo / step - 1e-9).ceil();
    let last = (hi / step + 1e-9).floor();
    let maxabs = lo.abs().max(hi.abs());
    let sci = !(1e-3..1e6).contains(&maxabs);
    let step_exp = (step.log10() + 1e-9).floor();
    let format = if sci {
        let d = ((maxabs.log10() + 1e-9).floor() - step_exp).clamp(0.0, 6.0);
        TickFormat::Sci(d as usize)
    } else {
        TickFormat::Fixed((-step_exp).clamp(0.0, 12.0) as usize)
    };
    if !(step.is_finite() && step > 0.0 && first.is_finite() && last.is_finite())
        || last - first > 200.0
        || last < first
    {
        return (vec![lo, hi], Vec::new(), format);
    }
    let major = (0..=(last - first) as i64)
        .map(|k| {
            let v = (first + k as f64) * step;
            if v.abs() < step * 1e-9 {
                0.0
            } else {
                v
            }
        })
        .collect();
    (major, Vec::new(), format)
}

pub(super) fn log_ticks(lo: f64, hi: f64, target: usize) -> (Vec<f64>, Vec<f64>, TickFormat) {
    let (a, b) = (lo.log10(), hi.log10());
    let k0 = (a - 1e-9).ceil() as i32;
    let k1 = (b + 1e-9).floor() as i32;
    let inside = |v: f64| v >= lo * (1.0 - 1e-9) && v <= hi * (1.0 + 1e-9);
    let decades = k1 - k0 + 1;
    if decades >= 2 {
        let stride = ((decades as usize).div_ceil(target.max(1))).max(1) as i32;
        let major: Vec<f64> = (k0..=k1)
            .filter(|k| (k - k0) % stride == 0)
            .map(|k| 10f64.powi(k))
            .collect();
        let minor = if stride == 1 && b - a <= 12.0 {
            (a.floor() as i32..=b.floor() as i32)
                .flat_map(|k| (2..=9).map(move |m| f64::from(m) * 10f64.powi(k)))
                .filter(|v| inside(*v))
                .collect()
        } else {
            Vec::new()
        };
        return (major, minor, TickFormat::Log);
    }
    // Less than two decade ticks: label the 1-2-5 multiples, or all of 1..9.
    let multiples = |ms: &[u8]| -> Vec<f64> {
        (a.floor() as i32..=b.floor() as i32)
            .flat_map(|k| ms.iter().map(move |m| f64::from(*m) * 10f64.powi(k)))
            .filter(|v| inside(*v))
            .collect()
    };
    let mut major = multiples(&[1, 2, 5]);
    let mut minor = multiples(&[3, 4, 6, 7, 8, 9]);
    if major.len() < 3 {
        major = multiples(&[1, 2, 3, 4, 5, 6, 7, 8, 9]);
        minor.clear();
    }
    if major.len() < 2 {
        // Less than a factor of two: fall back to linear ticks, log mapping.
        let (lin, _, format) = linear_ticks(lo, hi, target);
        return (lin, Vec::new(), format);
    }
    (major, minor, TickFormat::Log)
}

/// Validate a final axis range.
pub(super) fn check_range(
    axis: &'static str,
    lo: f64,
    hi: f64,
    log: bool,
) -> Result<(), PlotError> {
    let ok = lo.is_finite()
        && hi.is_finite()
        && lo < hi
        && (hi - lo).is_finite()
        && (!log || (lo > 0.0 && (hi / lo).is_finite()));
    if ok {
        Ok(())
    } else {
        Err(PlotError::InvalidRange { axis, lo, hi })
    }
}

/// Range that covers `values` (already filtered to be plottable on the axis)
/// with `pad` of the span added on each side; zero-width ranges are widened.
pub(super) fn fit_range(values: &[f64], log: bool, pad: f64) -> Option<(f64, f64)> {
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !(lo.is_finite() && hi.is_finite()) {
        return None;
    }
    if log {
        let (a, b) = (lo.log10(), hi.log10());
        if b - a < 1e-9 {
            return Some((lo / 2.0, hi * 2.0));
        }
        let d = pad * (b - a);
        Some((10f64.powf(a - d), 10f64.powf(b + d)))
    } else {
        let mag = lo.abs().max(hi.abs());
        let span = hi - lo;
        if span <= mag * 1e-12 {
            let d = if mag > 0.0 { 0.1 * mag } else { 1.0 };
            return Some((lo - d, hi + d));
        }
        Some((lo - pad * span, hi + pad * span))
    }
}

/// Final range of one axis: the explicit one if given, else fitted to `values`.
pub(super) fn axis_range(
    axis: &'static str,
    explicit: Option<(f64, f64)>,
    values: &[f64],
    log: bool,
    pad: f64,
) -> Result<(f64, f64), PlotError> {
    let (lo, hi) = match explicit {
        Some(r) => r,
        None => fit_range(values, log, pad).ok_or(PlotError::NoFiniteData)?,
    };
    check_range(axis, lo, hi, log)?;
    Ok((lo, hi))
}

pub(super) fn check_size(size: (u32, u32)) -> Result<(u32, u32), PlotError> {
    let ok = |v: u32| (MIN_SIZE..=MAX_SIZE).contains(&v);
    if ok(size.0) && ok(size.1) {
        Ok(size)
    } else {
        Err(PlotError::InvalidSize {
            width: size.0,
            height: size.1,
        })
    }
}
