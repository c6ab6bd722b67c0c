//! SVG charts for reports: line charts (time responses, V-g / V-f, Bode),
//! root loci, grouped bar charts and sensitivity tornado charts.
//!
//! Every chart function renders to an SVG document held in a [`String`]; use
//! [`write_svg`] to save it. Charts share one look: white background,
//! sans-serif text, light grid, a legend placed where it hides the least data
//! and the colour-blind-friendly Tableau 10 palette (series 11-20 reuse the
//! colours with dashed lines).
//!
//! Input is validated rather than trusted: an empty input, mismatched lengths
//! or an invalid explicit range give a [`PlotError`]; non-finite points (and
//! non-positive ones on a logarithmic axis) are skipped, breaking the line
//! there; a range of zero width (e.g. a constant signal) is padded.
//!
//! ```
//! use flexdyn::report::plot::{line_chart, Axes, Series};
//! let t: Vec<f64> = (0..100).map(|i| i as f64 * 0.1).collect();
//! let y: Vec<f64> = t.iter().map(|t| 1.0 - (-t).exp()).collect();
//! let axes = Axes::new("Pitch-rate step response", "time [s]", "q [deg/s]").hline(0.0);
//! let svg = line_chart(&axes, &[Series::new("rigid", t, y)]).unwrap();
//! assert!(svg.starts_with("<svg"));
//! ```

use std::ops::Range;
use std::path::{Path, PathBuf};

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Errors from building or saving a chart.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// Nothing was given to plot (no series, no categories, no rows...).
    #[error("nothing to plot: {0}")]
    Empty(&'static str),
    /// Input was given but none of it is a finite, plottable point.
    #[error("no finite data to plot (all points are NaN/infinite, or non-positive on a log axis)")]
    NoFiniteData,
    /// A series has different numbers of x and y values.
    #[error("series '{label}' has {x_len} x values but {y_len} y values")]
    SeriesLength {
        /// Series label.
        label: String,
        /// Number of x values.
        x_len: usize,
        /// Number of y values.
        y_len: usize,
    },
    /// A bar group or the tornado values do not match the number of categories/labels.
    #[error("'{name}' has {got} values but there are {expected} categories")]
    CategoryCount {
        /// Group name (or "values" for a tornado chart).
        name: String,
        /// Number of categories (labels).
        expected: usize,
        /// Number of values given.
        got: usize,
    },
    /// An axis range is unusable: not finite, not increasing, too wide, or not
    /// positive on a logarithmic axis.
    #[error("invalid {axis} axis range [{lo}, {hi}] (must be finite and increasing, and positive on a log axis)")]
    InvalidRange {
        /// "x" or "y".
        axis: &'static str,
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
    },
    /// The requested image size is too small or absurdly large.
    #[error("invalid chart size {width}x{height} px (allowed: {MIN_SIZE}..={MAX_SIZE} in each direction)")]
    InvalidSize {
        /// Width in pixels.
        width: u32,
        /// Height in pixels.
        height: u32,
    },
    /// The plotting backend reported an error.
    #[error("rendering failed: {0}")]
    Render(String),
    /// Writing the SVG file failed.
    #[error("cannot write {path}: {source}")]
    Io {
        /// File that could not be written.
        path: PathBuf,
        /// Underlying error.
        #[source]
        source: std::io::Error,
    },
}

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for PlotError {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        PlotError::Render(e.to_string())
    }
}

/// One labelled data series: `x[i]` pairs with `y[i]`.
///
/// For a root locus, `x` is the real part and `y` the imaginary part of one
/// branch, ordered along the locus parameter (e.g. increasing speed).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Legend text; an empty label gives no legend entry.
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates, same length as `x`.
    pub y: Vec<f64>,
}

impl Series {
    /// A series from its label and coordinates.
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self {
            label: label.into(),
            x,
            y,
        }
    }
}

/// A labelled point of interest on a root locus (e.g. a flutter onset).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Marker {
    /// Text drawn next to the symbol.
    pub label: String,
    /// Abscissa (real part on a root locus).
    pub x: f64,
    /// Ordinate (imaginary part on a root locus).
    pub y: f64,
}

impl Marker {
    /// A marker from its label and position.
    pub fn new(label: impl Into<String>, x: f64, y: f64) -> Self {
        Self {
            label: label.into(),
            x,
            y,
        }
    }
}

/// Where the legend goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Legend {
    /// Inside the plot, in the corner that hides the least data; outside on
    /// the right when it is too big to fit inside.
    #[default]
    Auto,
    /// Inside, upper right corner.
    UpperRight,
    /// Inside, upper left corner.
    UpperLeft,
    /// Inside, lower right corner.
    LowerRight,
    /// Inside, lower left corner.
    LowerLeft,
    /// Outside the plot, on the right.
    Outside,
    /// No legend.
    Hidden,
}

/// Chart title, axis labels and options shared by all chart kinds.
///
/// Build with [`Axes::new`] and the chainable setters. Options that do not
/// apply to a chart kind are ignored by it (documented per function).
#[derive(Debug, Clone, PartialEq)]
pub struct Axes {
    /// Title above the chart; empty for none.
    pub title: String,
    /// X axis label, with units, e.g. `"airspeed [m/s]"`.
    pub x_label: String,
    /// Y axis label, with units.
    pub y_label: String,
    /// Image size in pixels; `None` is 900x600 (tornado: 900 wide and as
    /// tall as its rows need).
    pub size: Option<(u32, u32)>,
    /// Logarithmic x axis (non-positive x values are skipped).
    pub log_x: bool,
    /// Logarithmic y axis (non-positive y values are skipped).
    pub log_y: bool,
    /// Explicit x range; `None` fits the data. Data outside is clipped.
    pub x_range: Option<(f64, f64)>,
    /// Explicit y range; `None` fits the data. Data outside is clipped.
    pub y_range: Option<(f64, f64)>,
    /// Horizontal reference lines (dashed grey), e.g. `0.0` for damping.
    pub hlines: Vec<f64>,
    /// Vertical reference lines (dashed grey), e.g. a flutter speed.
    pub vlines: Vec<f64>,
    /// Draw a dot at every data point of a line chart.
    pub show_points: bool,
    /// Legend placement.
    pub legend: Legend,
    /// Root locus only: legend texts for the first-point and last-point
    /// symbols, e.g. `("V = 50 m/s", "V = 250 m/s")`. Empty strings omit the entry.
    pub endpoint_labels: (String, String),
}

impl Default for Axes {
    fn default() -> Self {
        Self {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            size: None,
            log_x: false,
            log_y: false,
            x_range: None,
            y_range: None,
            hlines: Vec::new(),
            vlines: Vec::new(),
            show_points: false,
            legend: Legend::Auto,
            endpoint_labels: ("start".to_string(), "end".to_string()),
        }
    }
}

impl Axes {
    /// Title and axis labels; every other option at its default.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..Self::default()
        }
    }

    /// Set the image size in pixels.
    #[must_use]
    pub fn size(mut self, width: u32, height: u32) -> Self {
        self.size = Some((width, height));
        self
    }

    /// Use a logarithmic x axis.
    #[must_use]
    pub fn log_x(mut self) -> Self {
        self.log_x = true;
        self
    }

    /// Use a logarithmic y axis.
    #[must_use]
    pub fn log_y(mut self) -> Self {
        self.log_y = true;
        self
    }

    /// Fix the x range.
    #[must_use]
    pub fn x_range(mut self, lo: f64, hi: f64) -> Self {
        self.x_range = Some((lo, hi));
        self
    }

    /// Fix the y range.
    #[must_use]
    pub fn y_range(mut self, lo: f64, hi: f64) -> Self {
        self.y_range = Some((lo, hi));
        self
    }

    /// Add a horizontal reference line at `y`.
    #[must_use]
    pub fn hline(mut self, y: f64) -> Self {
        self.hlines.push(y);
        self
    }

    /// Add a vertical reference line at `x`.
    #[must_use]
    pub fn vline(mut self, x: f64) -> Self {
        self.vlines.push(x);
        self
    }

    /// Draw a dot at every data point of a line chart.
    #[must_use]
    pub fn points(mut self) -> Self {
        self.show_points = true;
        self
    }

    /// Set the legend placement.
    #[must_use]
    pub fn legend(mut self, legend: Legend) -> Self {
        self.legend = legend;
        self
    }

    /// Root locus: legend texts of the first-point and last-point symbols.
    #[must_use]
    pub fn endpoint_labels(mut self, first: impl Into<String>, last: impl Into<String>) -> Self {
        self.endpoint_labels = (first.into(), last.into());
        self
    }
}

/// Write an SVG document to `path`, creating missing parent directories.
pub fn write_svg(path: impl AsRef<Path>, svg: &str) -> Result<(), PlotError> {
    let path = path.as_ref();
    let io_err = |source| PlotError::Io {
        path: path.to_path_buf(),
        source,
    };
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(io_err)?;
    }
    std::fs::write(path, svg).map_err(io_err)
}

// ---------------------------------------------------------------------------
// Style constants
// ---------------------------------------------------------------------------

/// Tableau 10, a palette designed to stay distinguishable for colour-blind readers.
const PALETTE: [RGBColor; 10] = [
    RGBColor(0x4E, 0x79, 0xA7), // blue
    RGBColor(0xF2, 0x8E, 0x2B), // orange
    RGBColor(0xE1, 0x57, 0x59), // red
    RGBColor(0x76, 0xB7, 0xB2), // teal
    RGBColor(0x59, 0xA1, 0x4F), // green
    RGBColor(0xED, 0xC9, 0x48), // yellow
    RGBColor(0xB0, 0x7A, 0xA1), // purple
    RGBColor(0xFF, 0x9D, 0xA7), // pink
    RGBColor(0x9C, 0x75, 0x5F), // brown
    RGBColor(0xBA, 0xB0, 0xAC), // grey
];
/// Tornado bars with a positive value.
const POSITIVE: RGBColor = PALETTE[0];
/// Tornado bars with a negative value.
const NEGATIVE: RGBColor = PALETTE[1];
const TEXT: RGBColor = RGBColor(0x22, 0x22, 0x22);
const TICK_TEXT: RGBColor = RGBColor(0x44, 0x44, 0x44);
const AXIS: RGBColor = RGBColor(0x66, 0x66, 0x66);
const GRID: RGBColor = RGBColor(0xE3, 0xE3, 0xE3);
const GRID_MINOR: RGBColor = RGBColor(0xF2, 0xF2, 0xF2);
const REFERENCE: RGBColor = RGBColor(0x55, 0x55, 0x55);
const IMAG_AXIS: RGBColor = RGBColor(0x99, 0x99, 0x99);
const LEGEND_BORDER: RGBColor = RGBColor(0xBB, 0xBB, 0xBB);
const MARKER_INK: RGBColor = RGBColor(0x11, 0x11, 0x11);

const DEFAULT_SIZE: (u32, u32) = (900, 600);
/// Smallest accepted width/height in pixels.
pub const MIN_SIZE: u32 = 200;
/// Largest accepted width/height in pixels.
pub const MAX_SIZE: u32 = 20_000;

const TITLE_PX: f64 = 20.0;
const DESC_PX: f64 = 15.0;
const TICK_PX: f64 = 13.0;
const LEGEND_PX: f64 = 13.0;
const NOTE_PX: f64 = 12.0;
const TICK_LEN: i32 = 5;

/// Plotters divides font sizes by 1.24 when writing SVG; undo that so the
/// constants above are the real CSS pixel sizes.
const PLOTTERS_FONT_SCALE: f64 = 1.24;

fn font(px: f64) -> FontDesc<'static> {
    FontDesc::new(
        FontFamily::SansSerif,
        px * PLOTTERS_FONT_SCALE,
        FontStyle::Normal,
    )
}

fn text_style(px: f64, color: &RGBColor, h: HPos, v: VPos) -> TextStyle<'static> {
    font(px).color(color).pos(Pos::new(h, v))
}

/// Conservative estimate of the rendered width of `s` in pixels (metrics of
/// DejaVu Sans, the widest common sans-serif, so other fonts fit too).
fn text_width(s: &str, px: f64) -> f64 {
    let em: f64 = s
        .chars()
        .map(|c| match c {
            'i' | 'j' | 'l' | '.' | ',' | ':' | ';' | '\'' | '!' | '|' | 'I' => 0.30,
            ' ' => 0.32,
            'f' | 't' | 'r' | '(' | ')' | '[' | ']' | '{' | '}' | '-' | '/' => 0.42,
            'm' | 'w' => 0.98,
            'M' | 'W' => 1.0,
            '0'..='9' => 0.64,
            c if c.is_ascii_lowercase() => 0.61,
            c if c.is_ascii_uppercase() => 0.74,
            _ => 0.70,
        })
        .sum();
    em * px
}

/// Shorten `s` with an ellipsis so that it is at most `max_w` pixels wide.
fn fit_text(s: &str, px: f64, max_w: f64) -> String {
    if text_width(s, px) <= max_w {
        return s.to_string();
    }
    let mut out = String::new();
    for c in s.chars() {
        out.push(c);
        if text_width(&out, px) + text_width("…", px) > max_w {
            out.pop();
            break;
        }
    }
    out.push('…');
    out
}

fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// Series beyond the palette size are dashed so that they stay distinguishable.
fn dashed(i: usize) -> bool {
    (i / PALETTE.len()) % 2 == 1
}

// ---------------------------------------------------------------------------
// Axis: range, ticks and tick labels, linear or logarithmic
// ---------------------------------------------------------------------------

#[derive(Debug, Clone)]
enum TickFormat {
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
    fn format(&self, v: f64) -> String {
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
struct AxisSpec {
    lo: f64,
    hi: f64,
    log: bool,
    major: Vec<f64>,
    minor: Vec<f64>,
    format: TickFormat,
}

impl AxisSpec {
    /// Linear or log axis over `[lo, hi]` with about `target` labelled ticks.
    /// The range must already be valid (see [`check_range`]).
    fn numeric(lo: f64, hi: f64, log: bool, target: usize) -> Self {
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
    fn categories(names: Vec<String>) -> Self {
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
    fn t(&self, v: f64) -> f64 {
        if self.log {
            v.log10()
        } else {
            v
        }
    }

    fn t_inv(&self, t: f64) -> f64 {
        if self.log {
            10f64.powf(t)
        } else {
            t
        }
    }

    /// Whether `v` can be placed on this axis at all.
    fn accepts(&self, v: f64) -> bool {
        v.is_finite() && (!self.log || v > 0.0)
    }

    fn contains(&self, v: f64) -> bool {
        let tol = 1e-9 * (self.t(self.hi) - self.t(self.lo));
        self.accepts(v) && self.t(v) >= self.t(self.lo) - tol && self.t(v) <= self.t(self.hi) + tol
    }

    fn tick_labels(&self) -> impl Iterator<Item = String> + '_ {
        self.major.iter().map(|&v| self.format.format(v))
    }
}

impl Ranged for AxisSpec {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        let (a, b) = (self.t(self.lo), self.t(self.hi));
        let frac = (self.t(*value) - a) / (b - a);
        let px = f64::from(limit.0) + frac * f64::from(limit.1 - limit.0);
        if px.is_finite() {
            px.round().clamp(-1e6, 1e6) as i32
        } else {
            limit.0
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

fn linear_ticks(lo: f64, hi: f64, target: usize) -> (Vec<f64>, Vec<f64>, TickFormat) {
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

fn log_ticks(lo: f64, hi: f64, target: usize) -> (Vec<f64>, Vec<f64>, TickFormat) {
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
fn check_range(axis: &'static str, lo: f64, hi: f64, log: bool) -> Result<(), PlotError> {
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
fn fit_range(values: &[f64], log: bool, pad: f64) -> Option<(f64, f64)> {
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
fn axis_range(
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

fn check_size(size: (u32, u32)) -> Result<(u32, u32), PlotError> {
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

// ---------------------------------------------------------------------------
// Geometry helpers
// ---------------------------------------------------------------------------

/// Split a series into runs of consecutive plottable points.
fn runs(s: &Series, x: &AxisSpec, y: &AxisSpec) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut cur = Vec::new();
    for (&px, &py) in s.x.iter().zip(&s.y) {
        if x.accepts(px) && y.accepts(py) {
            cur.push((px, py));
        } else if !cur.is_empty() {
            out.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// Liang-Barsky: parameter interval of segment `p`-`q` inside the box.
fn clip_segment(p: (f64, f64), q: (f64, f64), b: [f64; 4]) -> Option<(f64, f64)> {
    let (dx, dy) = (q.0 - p.0, q.1 - p.1);
    let mut t0: f64 = 0.0;
    let mut t1: f64 = 1.0;
    for (den, num) in [
        (-dx, p.0 - b[0]),
        (dx, b[1] - p.0),
        (-dy, p.1 - b[2]),
        (dy, b[3] - p.1),
    ] {
        if den == 0.0 {
            if num < 0.0 {
                return None;
            }
        } else {
            let r = num / den;
            if den < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    (t0 <= t1).then_some((t0, t1))
}

/// Clip a polyline (plottable points) to the axes' ranges, in the axes'
/// linear coordinates; returns the visible pieces.
fn clip_polyline(pts: &[(f64, f64)], x: &AxisSpec, y: &AxisSpec) -> Vec<Vec<(f64, f64)>> {
    let bounds = [x.t(x.lo), x.t(x.hi), y.t(y.lo), y.t(y.hi)];
    let mut out = Vec::new();
    if pts.len() == 1 {
        if x.contains(pts[0].0) && y.contains(pts[0].1) {
            out.push(pts.to_vec());
        }
        return out;
    }
    let mut cur: Vec<(f64, f64)> = Vec::new();
    for w in pts.windows(2) {
        let p = (x.t(w[0].0), y.t(w[0].1));
        let q = (x.t(w[1].0), y.t(w[1].1));
        let at = |t: f64| {
            (
                x.t_inv(p.0 + t * (q.0 - p.0)),
                y.t_inv(p.1 + t * (q.1 - p.1)),
            )
        };
        match clip_segment(p, q, bounds) {
            None => {
                if !cur.is_empty() {
                    out.push(std::mem::take(&mut cur));
                }
            }
            Some((t0, t1)) => {
                if t0 > 0.0 || cur.is_empty() {
                    if !cur.is_empty() {
                        out.push(std::mem::take(&mut cur));
                    }
                    cur.push(if t0 > 0.0 { at(t0) } else { w[0] });
                }
                cur.push(if t1 < 1.0 { at(t1) } else { w[1] });
                if t1 < 1.0 {
                    out.push(std::mem::take(&mut cur));
                }
            }
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// Append points every few pixels along a pixel polyline (legend placement).
fn sample_path(px: &[(i32, i32)], out: &mut Vec<(i32, i32)>) {
    out.extend(px.first());
    for w in px.windows(2) {
        let (dx, dy) = (w[1].0 - w[0].0, w[1].1 - w[0].1);
        let n = (dx.abs().max(dy.abs()) / 4).clamp(1, 2000);
        for k in 1..=n {
            out.push((w[0].0 + dx * k / n, w[0].1 + dy * k / n));
        }
    }
}

/// Append a grid of points covering a pixel rectangle (legend placement).
fn sample_rect(a: (i32, i32), b: (i32, i32), out: &mut Vec<(i32, i32)>) {
    let (x0, x1) = (a.0.min(b.0), a.0.max(b.0));
    let (y0, y1) = (a.1.min(b.1), a.1.max(b.1));
    let mut yy = y0;
    while yy <= y1 {
        let mut xx = x0;
        while xx <= x1 {
            out.push((xx, yy));
            xx += 5;
        }
        out.push((x1, yy));
        yy += 5;
    }
}

// ---------------------------------------------------------------------------
// Legend
// ---------------------------------------------------------------------------

#[derive(Debug, Clone, Copy)]
enum Symbol {
    Dot,
    Circle,
    Square,
    Diamond,
}

#[derive(Debug, Clone)]
enum Icon {
    Line { color: RGBColor, dashed: bool },
    LineDot { color: RGBColor },
    Symbol { symbol: Symbol, color: RGBColor },
    Swatch(RGBColor),
}

#[derive(Debug, Clone)]
struct LegendEntry {
    label: String,
    icon: Icon,
}

const LEGEND_PAD: i32 = 8;
const LEGEND_ROW: i32 = 20;
const LEGEND_ICON: i32 = 28;
const LEGEND_GAP: i32 = 6;

fn legend_size(entries: &[LegendEntry]) -> (i32, i32) {
    let text = entries
        .iter()
        .map(|e| text_width(&e.label, LEGEND_PX))
        .fold(0.0, f64::max)
        .ceil() as i32;
    (
        2 * LEGEND_PAD + LEGEND_ICON + LEGEND_GAP + text,
        2 * LEGEND_PAD + LEGEND_ROW * entries.len() as i32 - 4,
    )
}

/// Draw a point symbol centred at pixel `c`.
fn draw_symbol(
    root: &Root<'_>,
    symbol: Symbol,
    c: (i32, i32),
    color: &RGBColor,
) -> Result<(), PlotError> {
    let white = ShapeStyle::from(&WHITE).stroke_width(1);
    match symbol {
        Symbol::Dot => root.draw(&Circle::new(c, 2, color.filled()))?,
        Symbol::Circle => {
            root.draw(&Circle::new(c, 6, white.filled()))?;
            root.draw(&Circle::new(c, 5, color.filled()))?;
        }
        Symbol::Square => {
            root.draw(&Rectangle::new(
                [(c.0 - 5, c.1 - 5), (c.0 + 5, c.1 + 5)],
                white.filled(),
            ))?;
            root.draw(&Rectangle::new(
                [(c.0 - 4, c.1 - 4), (c.0 + 4, c.1 + 4)],
                color.filled(),
            ))?;
        }
        Symbol::Diamond => {
            let d = 7;
            let pts = vec![
                (c.0, c.1 - d),
                (c.0 + d, c.1),
                (c.0, c.1 + d),
                (c.0 - d, c.1),
            ];
            root.draw(&Polygon::new(pts.clone(), WHITE.filled()))?;
            let mut outline = pts;
            outline.push((c.0, c.1 - d));
            root.draw(&PathElement::new(outline, color.stroke_width(2)))?;
            root.draw(&Circle::new(c, 1, color.filled()))?;
        }
    }
    Ok(())
}

fn draw_icon(root: &Root<'_>, icon: &Icon, x: i32, yc: i32) -> Result<(), PlotError> {
    match icon {
        Icon::Line { color, dashed } => {
            if *dashed {
                for (a, b) in [(0, 8), (12, 20), (24, LEGEND_ICON)] {
                    root.draw(&PathElement::new(
                        vec![(x + a, yc), (x + b, yc)],
                        color.stroke_width(2),
                    ))?;
                }
            } else {
                root.draw(&PathElement::new(
                    vec![(x, yc), (x + LEGEND_ICON, yc)],
                    color.stroke_width(2),
                ))?;
            }
        }
        Icon::LineDot { color } => {
            root.draw(&PathElement::new(
                vec![(x, yc), (x + LEGEND_ICON, yc)],
                color.stroke_width(2),
            ))?;
            draw_symbol(root, Symbol::Dot, (x + LEGEND_ICON / 2, yc), color)?;
        }
        Icon::Symbol { symbol, color } => {
            draw_symbol(root, *symbol, (x + LEGEND_ICON / 2, yc), color)?;
        }
        Icon::Swatch(color) => {
            root.draw(&Rectangle::new(
                [(x + 6, yc - 6), (x + LEGEND_ICON - 6, yc + 6)],
                color.filled(),
            ))?;
        }
    }
    Ok(())
}

/// Place and draw the legend. `plot` is the plotting area in pixels,
/// `occupied` pixels already holding data.
fn draw_legend(
    root: &Root<'_>,
    entries: &[LegendEntry],
    placement: Legend,
    plot: (Range<i32>, Range<i32>),
    occupied: &[(i32, i32)],
) -> Result<usize, PlotError> {
    if entries.is_empty() || placement == Legend::Hidden {
        return Ok(0);
    }
    let (w, h) = legend_size(entries);
    let (xr, yr) = plot;
    let inset = 10;
    let corner = |p: Legend| -> (i32, i32) {
        match p {
            Legend::UpperLeft => (xr.start + inset, yr.start + inset),
            Legend::LowerRight => (xr.end - inset - w, yr.end - inset - h),
            Legend::LowerLeft => (xr.start + inset, yr.end - inset - h),
            Legend::Outside => (xr.end + 18, yr.start),
            _ => (xr.end - inset - w, yr.start + inset),
        }
    };
    let score = |p: Legend| {
        if p == Legend::Outside {
            return 0;
        }
        let (cx, cy) = corner(p);
        occupied
            .iter()
            .filter(|(px, py)| {
                *px >= cx - 4 && *px <= cx + w + 4 && *py >= cy - 4 && *py <= cy + h + 4
            })
            .count()
    };
    let chosen = match placement {
        Legend::Auto => [
            Legend::UpperRight,
            Legend::UpperLeft,
            Legend::LowerRight,
            Legend::LowerLeft,
        ]
        .into_iter()
        .min_by_key(|p| score(*p))
        .unwrap_or(Legend::UpperRight),
        p => p,
    };
    let (x0, y0) = corner(chosen);
    root.draw(&Rectangle::new(
        [(x0, y0), (x0 + w, y0 + h)],
        WHITE.mix(0.92).filled(),
    ))?;
    root.draw(&Rectangle::new(
        [(x0, y0), (x0 + w, y0 + h)],
        LEGEND_BORDER.stroke_width(1),
    ))?;
    for (i, e) in entries.iter().enumerate() {
        let yc = y0 + LEGEND_PAD + LEGEND_ROW * i as i32 + (LEGEND_ROW - 4) / 2;
        draw_icon(root, &e.icon, x0 + LEGEND_PAD, yc)?;
        root.draw(&Text::new(
            e.label.clone(),
            (x0 + LEGEND_PAD + LEGEND_ICON + LEGEND_GAP, yc),
            text_style(LEGEND_PX, &TEXT, HPos::Left, VPos::Center),
        ))?;
    }
    Ok(score(chosen))
}

/// Whether an automatic legend is too big for the plot and goes outside.
fn outside_legend(entries: &[LegendEntry], plot_w: i32, plot_h: i32) -> bool {
    let (w, h) = legend_size(entries);
    f64::from(h) > 0.6 * f64::from(plot_h) || f64::from(w) > 0.4 * f64::from(plot_w)
}

// ---------------------------------------------------------------------------
// Frame: title, axes, grid; the chart functions draw into it
// ---------------------------------------------------------------------------

type Root<'b> = DrawingArea<SVGBackend<'b>, Shift>;
type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<AxisSpec, AxisSpec>>;

struct Frame<'t> {
    size: (u32, u32),
    axes: &'t Axes,
    x: AxisSpec,
    y: AxisSpec,
    x_grid: bool,
    y_grid: bool,
    /// Extra room below the axis for hand-drawn x tick labels.
    x_label_extra: u32,
    legend: Vec<LegendEntry>,
}

/// Approximate plotting-area size for a canvas, before layout.
fn estimated_plot_size(size: (u32, u32), title: &str) -> (f64, f64) {
    let top = if title.is_empty() { 20.0 } else { 50.0 };
    (f64::from(size.0) - 120.0, f64::from(size.1) - top - 70.0)
}

/// Tick count for an axis of `len` pixels, one label per `spacing` pixels.
fn tick_target(len: f64, spacing: f64) -> usize {
    (len / spacing).clamp(3.0, 12.0) as usize
}

/// Point `(x, y)` in data coordinates to pixels.
fn px(chart: &Chart<'_, '_>, x: f64, y: f64) -> (i32, i32) {
    chart.backend_coord(&(x, y))
}

impl Frame<'_> {
    /// Lay out title, axes and grid, add the reference lines, call `draw` for
    /// the content, then add the legend. `draw` appends the pixels it covered,
    /// so that an automatic legend can avoid them; if every corner would hide
    /// data, the chart is drawn again with the legend outside.
    fn render<F>(self, draw: F) -> Result<String, PlotError>
    where
        F: Fn(&Chart<'_, '_>, &Root<'_>, &mut Vec<(i32, i32)>) -> Result<(), PlotError>,
    {
        let (svg, hidden) = self.render_pass(&draw, false)?;
        if hidden > 0 && self.axes.legend == Legend::Auto && self.room_outside() {
            return Ok(self.render_pass(&draw, true)?.0);
        }
        Ok(svg)
    }

    /// Whether a legend outside the plot leaves most of the width to the plot.
    fn room_outside(&self) -> bool {
        f64::from(legend_size(&self.legend).0 + 30) <= 0.3 * f64::from(self.size.0)
    }

    /// One rendering; also returns how many data pixels the legend covers.
    fn render_pass<F>(&self, draw: &F, legend_outside: bool) -> Result<(String, usize), PlotError>
    where
        F: Fn(&Chart<'_, '_>, &Root<'_>, &mut Vec<(i32, i32)>) -> Result<(), PlotError>,
    {
        let (w, h) = check_size(self.size)?;
        let hidden;
        let mut buf = String::new();
        {
            let root = SVGBackend::with_string(&mut buf, (w, h)).into_drawing_area();
            root.fill(&WHITE)?;

            let top = if self.axes.title.is_empty() {
                16
            } else {
                let t = fit_text(&self.axes.title, TITLE_PX, f64::from(w) - 40.0);
                root.draw(&Text::new(
                    t,
                    (w as i32 / 2, 14),
                    font(TITLE_PX)
                        .style(FontStyle::Bold)
                        .color(&TEXT)
                        .pos(Pos::new(HPos::Center, VPos::Top)),
                ))?;
                (14.0 + TITLE_PX * 1.25 + 14.0) as u32
            };

            let (pw, ph) = estimated_plot_size((w, h), &self.axes.title);
            let legend_outside = !self.legend.is_empty()
                && (legend_outside
                    || match self.axes.legend {
                        Legend::Outside => true,
                        Legend::Auto => {
                            self.room_outside()
                                && outside_legend(&self.legend, pw as i32, ph as i32)
                        }
                        _ => false,
                    });
            let right = if legend_outside {
                (legend_size(&self.legend).0 + 30) as u32
            } else {
                // Room for half of the last x tick label.
                let last = self.x.tick_labels().last().unwrap_or_default();
                (text_width(&last, TICK_PX) / 2.0 + 12.0).max(24.0) as u32
            };
            let desc_h = (DESC_PX * 1.3) as u32;
            let y_desc = if self.axes.y_label.is_empty() {
                0
            } else {
                desc_h + 8
            };
            let x_desc = if self.axes.x_label.is_empty() {
                0
            } else {
                desc_h + 6
            };
            let y_ticks = self
                .y
                .tick_labels()
                .map(|s| text_width(&s, TICK_PX))
                .fold(0.0, f64::max);
            let y_area = (2 * TICK_LEN) as u32 + y_ticks.ceil() as u32 + 6 + y_desc;
            let x_area =
                (2 * TICK_LEN) as u32 + (TICK_PX * 1.25) as u32 + 6 + x_desc + self.x_label_extra;

            let mut chart = ChartBuilder::on(&root)
                .margin_top(top)
                .margin_right(right)
                .margin_left(12)
                .margin_bottom(10)
                .x_label_area_size(x_area)
                .y_label_area_size(y_area)
                .build_cartesian_2d(self.x.clone(), self.y.clone())?;

            let x_fmt = |v: &f64| self.x.format.format(*v);
            let y_fmt = |v: &f64| self.y.format.format(*v);
            let tick_font = font(TICK_PX).color(&TICK_TEXT);
            let desc_font = font(DESC_PX).color(&TEXT);
            {
                let mut mesh = chart.configure_mesh();
                mesh.x_label_formatter(&x_fmt)
                    .y_label_formatter(&y_fmt)
                    .label_style(tick_font)
                    .axis_desc_style(desc_font)
                    .bold_line_style(GRID.stroke_width(1))
                    .light_line_style(GRID_MINOR.stroke_width(1))
                    .axis_style(AXIS.stroke_width(1))
                    .set_all_tick_mark_size(TICK_LEN);
                if !self.axes.x_label.is_empty() {
                    mesh.x_desc(self.axes.x_label.clone());
                }
                if !self.axes.y_label.is_empty() {
                    mesh.y_desc(self.axes.y_label.clone());
                }
                if !self.x_grid {
                    mesh.disable_x_mesh();
                }
                if !self.y_grid {
                    mesh.disable_y_mesh();
                }
                mesh.draw()?;
            }

            // Reference lines under the data.
            let (xr, yr) = chart.plotting_area().get_pixel_range();
            for &v in self.axes.hlines.iter().filter(|v| self.y.contains(**v)) {
                let y = px(&chart, self.x.lo, v).1;
                root.draw(&DashedPathElement::new(
                    vec![(xr.start, y), (xr.end, y)],
                    6,
                    4,
                    REFERENCE.stroke_width(1),
                ))?;
            }
            for &v in self.axes.vlines.iter().filter(|v| self.x.contains(**v)) {
                let x = px(&chart, v, self.y.lo).0;
                root.draw(&DashedPathElement::new(
                    vec![(x, yr.start), (x, yr.end)],
                    6,
                    4,
                    REFERENCE.stroke_width(1),
                ))?;
            }

            let mut occupied = Vec::new();
            draw(&chart, &root, &mut occupied)?;

            let placement = if legend_outside {
                Legend::Outside
            } else {
                self.axes.legend
            };
            hidden = draw_legend(&root, &self.legend, placement, (xr, yr), &occupied)?;
            root.present()?;
        }
        Ok((buf, hidden))
    }
}

/// Draw data polyline pieces (data coordinates) in pixels.
fn draw_pieces(
    chart: &Chart<'_, '_>,
    root: &Root<'_>,
    pieces: &[Vec<(f64, f64)>],
    color: &RGBColor,
    is_dashed: bool,
    occupied: &mut Vec<(i32, i32)>,
) -> Result<(), PlotError> {
    let style = color.stroke_width(2);
    for piece in pieces {
        let pix: Vec<(i32, i32)> = piece.iter().map(|&(x, y)| px(chart, x, y)).collect();
        if pix.len() == 1 {
            root.draw(&Circle::new(pix[0], 2, color.filled()))?;
        } else if is_dashed {
            root.draw(&DashedPathElement::new(pix.iter().copied(), 9, 5, style))?;
        } else {
            root.draw(&PathElement::new(pix.clone(), style))?;
        }
        sample_path(&pix, occupied);
    }
    Ok(())
}

fn check_series(series: &[Series]) -> Result<(), PlotError> {
    if series.is_empty() {
        return Err(PlotError::Empty("no series given"));
    }
    for s in series {
        if s.x.len() != s.y.len() {
            return Err(PlotError::SeriesLength {
                label: s.label.clone(),
                x_len: s.x.len(),
                y_len: s.y.len(),
            });
        }
    }
    Ok(())
}

/// Plottable coordinates of all series, for range fitting.
fn plottable(series: &[Series], log_x: bool, log_y: bool) -> (Vec<f64>, Vec<f64>) {
    let ok = |v: f64, log: bool| v.is_finite() && (!log || v > 0.0);
    series
        .iter()
        .flat_map(|s| s.x.iter().zip(&s.y))
        .filter(|(x, y)| ok(**x, log_x) && ok(**y, log_y))
        .map(|(x, y)| (*x, *y))
        .unzip()
}

fn numeric_axes(
    axes: &Axes,
    size: (u32, u32),
    mut xs: Vec<f64>,
    mut ys: Vec<f64>,
    x_pad: f64,
    y_pad: f64,
) -> Result<(AxisSpec, AxisSpec), PlotError> {
    if xs.is_empty() && axes.x_range.is_none() || ys.is_empty() && axes.y_range.is_none() {
        return Err(PlotError::NoFiniteData);
    }
    let ok = |v: f64, log: bool| v.is_finite() && (!log || v > 0.0);
    xs.extend(axes.vlines.iter().filter(|v| ok(**v, axes.log_x)));
    ys.extend(axes.hlines.iter().filter(|v| ok(**v, axes.log_y)));
    let (xlo, xhi) = axis_range("x", axes.x_range, &xs, axes.log_x, x_pad)?;
    let (ylo, yhi) = axis_range("y", axes.y_range, &ys, axes.log_y, y_pad)?;
    let (pw, ph) = estimated_plot_size(size, &axes.title);
    Ok((
        AxisSpec::numeric(xlo, xhi, axes.log_x, tick_target(pw, 95.0)),
        AxisSpec::numeric(ylo, yhi, axes.log_y, tick_target(ph, 55.0)),
    ))
}

// ---------------------------------------------------------------------------
// Public chart functions
// ---------------------------------------------------------------------------

/// Line chart of one or more labelled series, e.g. step responses of
/// competing models, V-g / V-f diagrams or Bode plots (`log_x`).
///
/// Uses every [`Axes`] option except `endpoint_labels`. The x range fits the
/// data tightly, the y range with 5 % padding. Non-finite points break the
/// line; isolated points are drawn as dots.
///
/// Errors: no series, a series with `x.len() != y.len()`, no plottable point,
/// an invalid explicit range or size.
pub fn line_chart(axes: &Axes, series: &[Series]) -> Result<String, PlotError> {
    check_series(series)?;
    let size = axes.size.unwrap_or(DEFAULT_SIZE);
    let (xs, ys) = plottable(series, axes.log_x, axes.log_y);
    if xs.is_empty() {
        return Err(PlotError::NoFiniteData);
    }
    let (x, y) = numeric_axes(axes, size, xs, ys, 0.0, 0.05)?;
    let legend = series
        .iter()
        .enumerate()
        .filter(|(_, s)| !s.label.is_empty())
        .map(|(i, s)| LegendEntry {
            label: s.label.clone(),
            icon: Icon::Line {
                color: colour(i),
                dashed: dashed(i),
            },
        })
        .collect();
    let frame = Frame {
        size,
        axes,
        x: x.clone(),
        y: y.clone(),
        x_grid: true,
        y_grid: true,
        x_label_extra: 0,
        legend,
    };
    frame.render(|chart, root, occupied| {
        for (i, s) in series.iter().enumerate() {
            let color = colour(i);
            for run in runs(s, &x, &y) {
                let pieces = clip_polyline(&run, &x, &y);
                draw_pieces(chart, root, &pieces, &color, dashed(i), occupied)?;
                if axes.show_points {
                    for &(px_, py_) in run.iter().filter(|p| x.contains(p.0) && y.contains(p.1)) {
                        root.draw(&Circle::new(px(chart, px_, py_), 3, color.filled()))?;
                    }
                }
            }
        }
        Ok(())
    })
}

/// Root locus: each series is one branch with x = real part and y =
/// imaginary part, ordered along the locus parameter.
///
/// Each branch is a coloured line with small dots at the computed points, a
/// filled circle at its first point and a filled square at its last point
/// (named in the legend by `axes.endpoint_labels`). The imaginary axis
/// (x = 0) is drawn in grey and always inside the x range. `markers` (e.g.
/// flutter points) are drawn as diamonds with their label next to them.
///
/// Uses every [`Axes`] option except `show_points`; both ranges get 8 %
/// padding. Errors as for [`line_chart`].
pub fn root_locus(
    axes: &Axes,
    branches: &[Series],
    markers: &[Marker],
) -> Result<String, PlotError> {
    check_series(branches)?;
    let size = axes.size.unwrap_or(DEFAULT_SIZE);
    let (mut xs, mut ys) = plottable(branches, axes.log_x, axes.log_y);
    if xs.is_empty() {
        return Err(PlotError::NoFiniteData);
    }
    for m in markers {
        if m.x.is_finite() && m.y.is_finite() {
            xs.push(m.x);
            ys.push(m.y);
        }
    }
    if !axes.log_x {
        xs.push(0.0);
    }
    let (x, y) = numeric_axes(axes, size, xs, ys, 0.08, 0.08)?;
    let mut legend: Vec<LegendEntry> = branches
        .iter()
        .enumerate()
        .filter(|(_, s)| !s.label.is_empty())
        .map(|(i, s)| LegendEntry {
            label: s.label.clone(),
            icon: Icon::LineDot { color: colour(i) },
        })
        .collect();
    let grey = RGBColor(0x77, 0x77, 0x77);
    for (label, symbol) in [
        (&axes.endpoint_labels.0, Symbol::Circle),
        (&axes.endpoint_labels.1, Symbol::Square),
    ] {
        if !label.is_empty() {
            legend.push(LegendEntry {
                label: label.clone(),
                icon: Icon::Symbol {
                    symbol,
                    color: grey,
                },
            });
        }
    }
    let frame = Frame {
        size,
        axes,
        x: x.clone(),
        y: y.clone(),
        x_grid: true,
        y_grid: true,
        x_label_extra: 0,
        legend,
    };
    frame.render(|chart, root, occupied| {
        if x.contains(0.0) {
            let (_, yr) = chart.plotting_area().get_pixel_range();
            let x0 = px(chart, 0.0, y.lo).0;
            root.draw(&PathElement::new(
                vec![(x0, yr.start), (x0, yr.end)],
                IMAG_AXIS.stroke_width(2),
            ))?;
        }
        let visible = |p: &(f64, f64)| x.contains(p.0) && y.contains(p.1);
        for (i, s) in branches.iter().enumerate() {
            let color = colour(i);
            let runs = runs(s, &x, &y);
            for run in &runs {
                let pieces = clip_polyline(run, &x, &y);
                draw_pieces(chart, root, &pieces, &color, dashed(i), occupied)?;
                for p in run.iter().filter(|p| visible(p)) {
                    draw_symbol(root, Symbol::Dot, px(chart, p.0, p.1), &color)?;
                }
            }
            let first = runs.first().and_then(|r| r.first()).filter(|p| visible(p));
            let last = runs.last().and_then(|r| r.last()).filter(|p| visible(p));
            if let Some(p) = first {
                draw_symbol(root, Symbol::Circle, px(chart, p.0, p.1), &color)?;
            }
            if let Some(p) = last {
                draw_symbol(root, Symbol::Square, px(chart, p.0, p.1), &color)?;
            }
        }
        let (xr, yr) = chart.plotting_area().get_pixel_range();
        for m in markers.iter().filter(|m| visible(&(m.x, m.y))) {
            let c = px(chart, m.x, m.y);
            draw_symbol(root, Symbol::Diamond, c, &MARKER_INK)?;
            if !m.label.is_empty() {
                // Label to the upper right, flipped when it would leave the plot.
                let w = text_width(&m.label, NOTE_PX) as i32;
                let (tx, h) = if c.0 + 10 + w <= xr.end {
                    (c.0 + 10, HPos::Left)
                } else {
                    (c.0 - 10, HPos::Right)
                };
                let (ty, v) = if c.1 - 8 - (NOTE_PX as i32) >= yr.start {
                    (c.1 - 8, VPos::Bottom)
                } else {
                    (c.1 + 8, VPos::Top)
                };
                root.draw(&Text::new(
                    m.label.clone(),
                    (tx, ty),
                    text_style(NOTE_PX, &MARKER_INK, h, v),
                ))?;
            }
            occupied.push(c);
        }
        Ok(())
    })
}

/// Grouped vertical bar chart: one cluster of bars per category, one bar
/// (and legend entry) per group, e.g. impulse-residue magnitude per mode
/// (category) for each control surface (group).
///
/// Each group holds one value per category; NaN values leave a gap. Bars
/// start at zero (at the bottom of the axis with `log_y`). Uses `title`,
/// `x_label`, `y_label`, `size`, `log_y`, `y_range`, `hlines` and `legend`.
///
/// Errors: no categories or groups, a group with the wrong number of
/// values, no finite value, an invalid explicit range or size.
pub fn bar_chart(
    axes: &Axes,
    categories: &[String],
    groups: &[(String, Vec<f64>)],
) -> Result<String, PlotError> {
    if categories.is_empty() {
        return Err(PlotError::Empty("no categories given"));
    }
    if groups.is_empty() {
        return Err(PlotError::Empty("no bar groups given"));
    }
    for (name, values) in groups {
        if values.len() != categories.len() {
            return Err(PlotError::CategoryCount {
                name: name.clone(),
                expected: categories.len(),
                got: values.len(),
            });
        }
    }
    let size = check_size(axes.size.unwrap_or(DEFAULT_SIZE))?;
    let log = axes.log_y;
    let ok = |v: f64| v.is_finite() && (!log || v > 0.0);
    let mut ys: Vec<f64> = groups
        .iter()
        .flat_map(|(_, v)| v.iter().copied())
        .filter(|v| ok(*v))
        .collect();
    if ys.is_empty() {
        return Err(PlotError::NoFiniteData);
    }
    ys.extend(axes.hlines.iter().filter(|v| ok(**v)));
    let (ylo, yhi) = match axes.y_range {
        Some(r) => r,
        None if log => fit_range(&ys, true, 0.05).ok_or(PlotError::NoFiniteData)?,
        None => {
            let lo = ys.iter().copied().fold(0.0, f64::min);
            let hi = ys.iter().copied().fold(0.0, f64::max);
            let span = if hi > lo { hi - lo } else { 1.0 };
            let lo = if lo < 0.0 { lo - 0.05 * span } else { 0.0 };
            let hi = if hi > 0.0 || lo == 0.0 {
                hi + 0.05 * span
            } else {
                0.0
            };
            (lo, hi)
        }
    };
    check_range("y", ylo, yhi, log)?;
    let (pw, ph) = estimated_plot_size(size, &axes.title);
    let y = AxisSpec::numeric(ylo, yhi, log, tick_target(ph, 55.0));
    let x = AxisSpec::categories(vec![String::new(); categories.len()]);

    // Category labels: horizontal if they fit their slot, else rotated.
    let slot = pw / categories.len() as f64;
    let widest = categories
        .iter()
        .map(|c| text_width(c, TICK_PX))
        .fold(0.0, f64::max);
    let rotate = widest > slot * 0.92;
    let max_rot = 0.3 * f64::from(size.1);
    let labels: Vec<String> = categories
        .iter()
        .map(|c| {
            if rotate {
                fit_text(c, TICK_PX, max_rot)
            } else {
                c.clone()
            }
        })
        .collect();
    let extra = if rotate {
        (widest.min(max_rot) - TICK_PX * 1.25).max(0.0) as u32 + 4
    } else {
        0
    };
    let legend = groups
        .iter()
        .enumerate()
        .filter(|(_, (name, _))| !name.is_empty())
        .map(|(i, (name, _))| LegendEntry {
            label: name.clone(),
            icon: Icon::Swatch(colour(i)),
        })
        .collect();
    let frame = Frame {
        size,
        axes,
        x: x.clone(),
        y: y.clone(),
        x_grid: false,
        y_grid: true,
        x_label_extra: extra,
        legend,
    };
    let k = groups.len() as f64;
    let cluster = 0.8;
    let bar_w = cluster / k;
    frame.render(|chart, root, occupied| {
        let base = if log { y.lo } else { 0.0_f64.clamp(y.lo, y.hi) };
        for (g, (_, values)) in groups.iter().enumerate() {
            let color = colour(g);
            for (c, &v) in values.iter().enumerate() {
                if !ok(v) {
                    continue;
                }
                let v = v.clamp(y.lo, y.hi);
                let x0 = c as f64 - cluster / 2.0 + g as f64 * bar_w;
                let a = px(chart, x0, base);
                let b = px(chart, x0 + bar_w, v);
                // 1 px white gap between neighbouring bars when they are wide enough.
                let gap = i32::from(b.0 - a.0 > 6);
                let (a, b) = ((a.0 + gap, a.1), (b.0 - gap, b.1));
                root.draw(&Rectangle::new([a, b], color.filled()))?;
                sample_rect(a, b, occupied);
            }
        }
        if !log && y.lo < 0.0 && y.hi > 0.0 {
            let (xr, _) = chart.plotting_area().get_pixel_range();
            let y0 = px(chart, 0.0, 0.0).1;
            root.draw(&PathElement::new(
                vec![(xr.start, y0), (xr.end, y0)],
                AXIS.stroke_width(1),
            ))?;
        }
        let (_, yr) = chart.plotting_area().get_pixel_range();
        let ty = yr.end + 2 * TICK_LEN;
        for (c, label) in labels.iter().enumerate() {
            let tx = px(chart, c as f64, y.lo).0;
            let style = if rotate {
                text_style(TICK_PX, &TICK_TEXT, HPos::Right, VPos::Center)
                    .transform(FontTransform::Rotate270)
            } else {
                text_style(TICK_PX, &TICK_TEXT, HPos::Center, VPos::Top)
            };
            root.draw(&Text::new(label.clone(), (tx, ty), style))?;
        }
        Ok(())
    })
}

/// Tornado chart of signed sensitivities: one horizontal bar per label, in
/// the order given (first on top; sort before calling), centred on zero,
/// positive values blue and negative values orange, each annotated with its
/// value. NaN values show "n/a".
///
/// Without an explicit `size` the chart is 900 px wide and as tall as its
/// rows need. Uses `title`, `x_label` (the sensitivity, with units),
/// `y_label`, `size` and `x_range`.
///
/// Errors: no labels, `labels.len() != values.len()`, no finite value, an
/// invalid explicit range or size.
pub fn tornado(axes: &Axes, labels: &[String], values: &[f64]) -> Result<String, PlotError> {
    if labels.is_empty() {
        return Err(PlotError::Empty("no tornado rows given"));
    }
    if labels.len() != values.len() {
        return Err(PlotError::CategoryCount {
            name: "values".to_string(),
            expected: labels.len(),
            got: values.len(),
        });
    }
    let n = labels.len();
    let title_h = if axes.title.is_empty() { 16 } else { 57 };
    let size = check_size(axes.size.unwrap_or((
        900,
        (title_h + 28 * n.min(700) as u32 + 80).max(MIN_SIZE + 60),
    )))?;
    let max_abs = values
        .iter()
        .filter(|v| v.is_finite())
        .map(|v| v.abs())
        .fold(f64::NAN, f64::max);
    if max_abs.is_nan() {
        return Err(PlotError::NoFiniteData);
    }
    let label_w = 0.45 * f64::from(size.0);
    let shown: Vec<String> = labels
        .iter()
        .map(|l| fit_text(l, TICK_PX, label_w))
        .collect();
    let widest = shown
        .iter()
        .map(|l| text_width(l, TICK_PX))
        .fold(0.0, f64::max);
    let annotation = |v: f64| -> String {
        if v.is_finite() {
            let s = format_sig(v, 3);
            if v > 0.0 {
                format!("+{s}")
            } else {
                s
            }
        } else {
            "n/a".to_string()
        }
    };
    let (xlo, xhi) = match axes.x_range {
        Some(r) => r,
        None => {
            let m = if max_abs > 0.0 { max_abs } else { 1.0 };
            // Leave room for the value annotations at the ends of the longest bars.
            let half_px = (f64::from(size.0) - widest - 100.0).max(100.0) / 2.0;
            let ann_px = values
                .iter()
                .map(|v| text_width(&annotation(*v), NOTE_PX))
                .fold(0.0, f64::max)
                + 10.0;
            let scale = half_px / (half_px - ann_px).max(0.3 * half_px);
            (-m * scale, m * scale)
        }
    };
    check_range("x", xlo, xhi, false)?;
    let (pw, _) = estimated_plot_size(size, &axes.title);
    let x = AxisSpec::numeric(xlo, xhi, false, tick_target(pw - widest, 95.0));
    // Row i sits at y = n-1-i so that the first row is on top.
    let mut rows = shown;
    rows.reverse();
    let y = AxisSpec::categories(rows);
    let frame = Frame {
        size,
        axes,
        x: x.clone(),
        y: y.clone(),
        x_grid: true,
        y_grid: false,
        x_label_extra: 0,
        legend: Vec::new(),
    };
    frame.render(|chart, root, _| {
        let (xr, yr) = chart.plotting_area().get_pixel_range();
        let row_px = f64::from(yr.end - yr.start) / n as f64;
        let half = (0.35 * row_px).clamp(1.0, 14.0) as i32;
        let zero = 0.0_f64.clamp(x.lo, x.hi);
        for (i, &v) in values.iter().enumerate() {
            let yc = px(chart, zero, (n - 1 - i) as f64).1;
            let x0 = px(chart, zero, 0.0).0;
            if !v.is_finite() {
                root.draw(&Text::new(
                    "n/a",
                    (x0 + 6, yc),
                    text_style(NOTE_PX, &IMAG_AXIS, HPos::Left, VPos::Center),
                ))?;
                continue;
            }
            let color = if v >= 0.0 { POSITIVE } else { NEGATIVE };
            let x1 = px(chart, v.clamp(x.lo, x.hi), 0.0).0;
            if x1 != x0 {
                root.draw(&Rectangle::new(
                    [(x0.min(x1), yc - half), (x0.max(x1), yc + half)],
                    color.filled(),
                ))?;
            }
            let (tx, h) = if v >= 0.0 {
                (x1 + 5, HPos::Left)
            } else {
                (x1 - 5, HPos::Right)
            };
            if tx > xr.start && tx < xr.end {
                root.draw(&Text::new(
                    annotation(v),
                    (tx, yc),
                    text_style(NOTE_PX, &TICK_TEXT, h, VPos::Center),
                ))?;
            }
        }
        if x.contains(0.0) {
            let x0 = px(chart, 0.0, 0.0).0;
            root.draw(&PathElement::new(
                vec![(x0, yr.start), (x0, yr.end)],
                TEXT.stroke_width(1),
            ))?;
        }
        Ok(())
    })
}

/// `v` with `sig` significant digits, trailing zeros removed, scientific
/// notation outside [1e-3, 1e6).
fn format_sig(v: f64, sig: usize) -> String {
    if v == 0.0 {
        return "0".to_string();
    }
    let e = v.abs().log10().floor() as i32;
    if !(-3..6).contains(&e) {
        return format!("{v:.d$e}", d = sig.saturating_sub(1));
    }
    let d = (sig as i32 - 1 - e).max(0) as usize;
    let s = format!("{v:.d$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hex(c: RGBColor) -> String {
        format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
    }

    /// Number of `<polyline` elements stroked with colour `c`.
    fn polylines_in(svg: &str, c: RGBColor) -> usize {
        let stroke = format!("stroke=\"{}\"", hex(c));
        svg.lines()
            .filter(|l| l.starts_with("<polyline") && l.contains(&stroke))
            .count()
    }

    fn count(svg: &str, tag: &str) -> usize {
        svg.matches(tag).count()
    }

    fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
            .collect()
    }

    /// All coordinates of all polylines, in pixels.
    fn polyline_points(svg: &str) -> Vec<(f64, f64)> {
        svg.lines()
            .filter(|l| l.starts_with("<polyline"))
            .filter_map(|l| l.split("points=\"").nth(1))
            .filter_map(|rest| rest.split('"').next())
            .flat_map(|pts| {
                pts.split_whitespace()
                    .filter_map(|p| {
                        let (x, y) = p.split_once(',')?;
                        Some((x.parse().ok()?, y.parse().ok()?))
                    })
                    .collect::<Vec<_>>()
            })
            .collect()
    }

    fn svg_height(svg: &str) -> u32 {
        svg.split("height=\"")
            .nth(1)
            .and_then(|r| r.split('"').next())
            .and_then(|h| h.parse().ok())
            .unwrap_or(0)
    }

    fn step(label: &str, zeta: f64, wn: f64) -> Series {
        let t = linspace(0.0, 10.0, 201);
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let y = t
            .iter()
            .map(|&t| 1.0 - (-zeta * wn * t).exp() * (wd * t).cos())
            .collect();
        Series::new(label, t, y)
    }

    #[test]
    fn line_chart_has_title_labels_and_one_line_per_series() {
        let axes = Axes::new("Step response", "time [s]", "q [deg/s]");
        let one = line_chart(&axes, &[step("rigid", 0.5, 2.0)]).unwrap();
        let two = line_chart(
            &axes,
            &[step("rigid", 0.5, 2.0), step("flexible", 0.2, 3.0)],
        )
        .unwrap();
        for s in [&one, &two] {
            assert!(s.starts_with("<svg"));
            assert!(s.contains("Step response"));
            assert!(s.contains("time [s]"));
            assert!(s.contains("q [deg/s]"));
            assert!(s.contains(">\nrigid\n</text>") || s.contains("rigid"));
        }
        assert!(two.contains("flexible"));
        assert!(!one.contains("flexible"));
        // Data line + legend sample per series, in the series' colour.
        assert_eq!(polylines_in(&one, PALETTE[0]), 2);
        assert_eq!(polylines_in(&one, PALETTE[1]), 0);
        assert_eq!(polylines_in(&two, PALETTE[1]), 2);
        // Default size.
        assert!(one.contains("width=\"900\" height=\"600\""));
    }

    #[test]
    fn nan_points_are_skipped_and_break_the_line() {
        let mut s = step("with gap", 0.3, 2.0);
        s.y[50] = f64::NAN;
        s.y[120] = f64::INFINITY;
        let axes = Axes::new("gap", "t [s]", "y [-]");
        let svg = line_chart(&axes, &[s]).unwrap();
        // Three runs plus the legend sample.
        assert_eq!(polylines_in(&svg, PALETTE[0]), 4);
        assert!(!svg.to_lowercase().contains("nan"));
        assert!(!svg.contains("inf"));
    }

    #[test]
    fn empty_and_invalid_input_are_errors() {
        let axes = Axes::new("t", "x", "y");
        assert!(matches!(line_chart(&axes, &[]), Err(PlotError::Empty(_))));
        let empty = Series::new("e", vec![], vec![]);
        assert!(matches!(
            line_chart(&axes, std::slice::from_ref(&empty)),
            Err(PlotError::NoFiniteData)
        ));
        let nan = Series::new("n", vec![f64::NAN, 1.0], vec![1.0, f64::NAN]);
        assert!(matches!(
            line_chart(&axes, &[nan]),
            Err(PlotError::NoFiniteData)
        ));
        let bad = Series::new("bad", vec![1.0, 2.0], vec![1.0]);
        assert!(matches!(
            line_chart(&axes, std::slice::from_ref(&bad)),
            Err(PlotError::SeriesLength {
                x_len: 2,
                y_len: 1,
                ..
            })
        ));
        assert!(root_locus(&axes, &[bad], &[]).is_err());
        assert!(matches!(
            root_locus(&axes, &[], &[]),
            Err(PlotError::Empty(_))
        ));
        let ok = step("ok", 0.5, 1.0);
        for a in [
            axes.clone().x_range(1.0, 1.0),
            axes.clone().y_range(f64::NAN, 1.0),
            axes.clone().log_x().x_range(-1.0, 10.0),
        ] {
            assert!(matches!(
                line_chart(&a, std::slice::from_ref(&ok)),
                Err(PlotError::InvalidRange { .. })
            ));
        }
        assert!(matches!(
            line_chart(&axes.clone().size(10, 10), std::slice::from_ref(&ok)),
            Err(PlotError::InvalidSize { .. })
        ));
        // Spans that overflow are rejected, not looped on.
        let huge = Series::new("h", vec![0.0, 1.0], vec![-1e308, 1e308]);
        assert!(matches!(
            line_chart(&axes, &[huge]),
            Err(PlotError::InvalidRange { .. })
        ));
        // An empty series next to a real one is fine (legend entry, no line).
        let svg = line_chart(&axes, &[ok, empty]).unwrap();
        assert_eq!(polylines_in(&svg, PALETTE[1]), 1);
    }

    #[test]
    fn degenerate_ranges_are_padded() {
        let axes = Axes::new("flat", "t [s]", "y [-]");
        let flat = Series::new("flat", linspace(0.0, 1.0, 11), vec![2.5; 11]);
        let svg = line_chart(&axes, &[flat]).unwrap();
        assert_eq!(polylines_in(&svg, PALETTE[0]), 2);
        assert!(svg.contains("2.5"));
        let zero = Series::new("zero", linspace(0.0, 1.0, 11), vec![0.0; 11]);
        assert!(line_chart(&axes, &[zero]).is_ok());
        // A single point: degenerate in x and y, drawn as a dot.
        let single = Series::new("single", vec![3.0], vec![-1.0]);
        let svg = line_chart(&axes, std::slice::from_ref(&single)).unwrap();
        assert!(svg.contains(&format!("fill=\"{}\"", hex(PALETTE[0]))));
        assert!(root_locus(&axes, std::slice::from_ref(&single), &[]).is_ok());
        assert!(line_chart(
            &axes.clone().log_x().log_y(),
            &[Series::new("p", vec![5.0], vec![5.0])]
        )
        .is_ok());
        let tiny = Series::new("tiny", vec![0.0, 1.0], vec![1.0, 1.0 + 1e-15]);
        assert!(line_chart(&axes, &[tiny]).is_ok());
    }

    #[test]
    fn explicit_range_clips_lines_inside_the_canvas() {
        let axes = Axes::new("clip", "t [s]", "y [-]").y_range(-0.5, 0.5);
        let s = Series::new("s", vec![0.0, 1.0, 2.0, 3.0], vec![0.0, 1e6, -1e6, 0.0]);
        let svg = line_chart(&axes, &[s]).unwrap();
        let pts = polyline_points(&svg);
        assert!(!pts.is_empty());
        for (x, y) in pts {
            assert!(
                (0.0..=900.0).contains(&x) && (0.0..=600.0).contains(&y),
                "{x},{y}"
            );
        }
        // Three visible pieces (up, across, down) + legend sample.
        let axes = axes.legend(Legend::Hidden);
        let s = Series::new("s", vec![0.0, 1.0, 2.0, 3.0], vec![0.0, 1e6, -1e6, 0.0]);
        assert_eq!(
            polylines_in(&line_chart(&axes, &[s]).unwrap(), PALETTE[0]),
            3
        );
    }

    #[test]
    fn reference_lines_and_points() {
        let base = Axes::new("V-g", "V [m/s]", "g [-]");
        let s = Series::new("mode 1", linspace(50.0, 250.0, 9), linspace(-0.1, 0.05, 9));
        let plain = line_chart(&base, std::slice::from_ref(&s)).unwrap();
        let with = line_chart(&base.clone().hline(0.0).vline(200.0).points(), &[s]).unwrap();
        let refs = |svg: &str| polylines_in(svg, REFERENCE);
        assert_eq!(refs(&plain), 0);
        assert!(refs(&with) >= 2);
        assert_eq!(count(&with, "<circle") - count(&plain, "<circle"), 9);
    }

    #[test]
    fn log_axes_skip_non_positive_points() {
        let w = linspace(-1.0, 3.0, 41)
            .into_iter()
            .map(|e| 10f64.powf(e))
            .collect::<Vec<_>>();
        let mag: Vec<f64> = w.iter().map(|w| 1.0 / (1.0 + w * w).sqrt()).collect();
        let mut x = w.clone();
        x[0] = 0.0;
        x[1] = -1.0;
        let axes = Axes::new("Bode", "frequency [rad/s]", "|G| [-]")
            .log_x()
            .log_y();
        let svg = line_chart(&axes, &[Series::new("G", x, mag)]).unwrap();
        assert_eq!(polylines_in(&svg, PALETTE[0]), 2);
        for tick in ["0.1", "1", "10", "100", "1000"] {
            assert!(
                svg.contains(&format!("\n{tick}\n</text>")),
                "missing tick {tick}"
            );
        }
    }

    #[test]
    fn root_locus_draws_branches_axis_endpoints_and_markers() {
        let branch = |label: &str, n: usize, re0: f64| {
            let v = linspace(0.0, 1.0, n);
            Series::new(
                label,
                v.iter().map(|v| re0 + 3.0 * v).collect(),
                v.iter().map(|v| 10.0 + 5.0 * v).collect(),
            )
        };
        let axes = Axes::new("Root locus", "Re [1/s]", "Im [rad/s]");
        let flutter = Marker::new("flutter 182 m/s", 0.0, 12.5);
        let a = root_locus(&axes, &[branch("bending", 10, -2.0)], &[]).unwrap();
        let b = root_locus(
            &axes,
            &[branch("bending", 10, -2.0), branch("torsion", 20, -2.5)],
            std::slice::from_ref(&flutter),
        )
        .unwrap();
        assert!(b.contains("bending") && b.contains("torsion") && b.contains("Root locus"));
        assert!(b.contains("flutter 182 m/s") && !a.contains("flutter"));
        assert!(a.contains(">\nstart\n</text>") && a.contains(">\nend\n</text>"));
        // Dots per point + start/end symbols grow with the number of points.
        assert!(count(&b, "<circle") >= count(&a, "<circle") + 20);
        // The imaginary axis.
        assert_eq!(polylines_in(&a, IMAG_AXIS), 1);
        // Diamond marker outline in marker ink.
        assert_eq!(polylines_in(&b, MARKER_INK), 1);
        let named = root_locus(
            &axes.clone().endpoint_labels("V = 50 m/s", ""),
            &[branch("bending", 10, -2.0)],
            &[],
        )
        .unwrap();
        assert!(named.contains("V = 50 m/s") && !named.contains(">\nend\n</text>"));
    }

    #[test]
    fn bar_chart_draws_one_bar_per_finite_value() {
        let axes = Axes::new("Residues", "mode", "|residue| [-]");
        let cats: Vec<String> = (1..=4).map(|i| format!("mode {i}")).collect();
        let groups = vec![
            ("aileron".to_string(), vec![1.0, 2.0, 0.5, 3.0]),
            ("elevator".to_string(), vec![0.2, f64::NAN, 1.5, 0.1]),
        ];
        let svg = bar_chart(&axes, &cats, &groups).unwrap();
        let rects = |c: RGBColor| {
            let fill = format!("fill=\"{}\"", hex(c));
            svg.lines()
                .filter(|l| l.starts_with("<rect") && l.contains(&fill))
                .count()
        };
        // Bars + legend swatch.
        assert_eq!(rects(PALETTE[0]), 5);
        assert_eq!(rects(PALETTE[1]), 4);
        for c in &cats {
            assert!(svg.contains(c.as_str()));
        }
        assert!(svg.contains("aileron") && svg.contains("elevator"));
        assert!(matches!(
            bar_chart(&axes, &cats, &[("x".into(), vec![1.0])]),
            Err(PlotError::CategoryCount {
                expected: 4,
                got: 1,
                ..
            })
        ));
        assert!(bar_chart(&axes, &[], &groups).is_err());
        assert!(bar_chart(&axes, &cats, &[]).is_err());
        assert!(matches!(
            bar_chart(&axes, &cats, &[("x".into(), vec![f64::NAN; 4])]),
            Err(PlotError::NoFiniteData)
        ));
        // Negative, all-zero and log-scale bars render.
        assert!(bar_chart(&axes, &cats, &[("n".into(), vec![-1.0, 2.0, -3.0, 0.0])]).is_ok());
        assert!(bar_chart(&axes, &cats, &[("z".into(), vec![0.0; 4])]).is_ok());
        assert!(bar_chart(&axes.clone().log_y(), &cats, &groups).is_ok());
    }

    #[test]
    fn tornado_uses_two_colours_and_grows_with_rows() {
        let axes = Axes::new("Sensitivity", "dV_f / dp [m/s per unit]", "");
        let labels: Vec<String> = (0..6).map(|i| format!("param {i}")).collect();
        let mixed = tornado(&axes, &labels, &[5.0, -4.0, 3.0, -2.0, 1.0, f64::NAN]).unwrap();
        assert!(mixed.contains(&hex(POSITIVE)) && mixed.contains(&hex(NEGATIVE)));
        assert!(mixed.contains("+5") && mixed.contains("-4") && mixed.contains("n/a"));
        for l in &labels {
            assert!(mixed.contains(l.as_str()));
        }
        let positive = tornado(&axes, &labels, &[5.0, 4.0, 3.0, 2.0, 1.0, 0.5]).unwrap();
        assert!(positive.contains(&hex(POSITIVE)) && !positive.contains(&hex(NEGATIVE)));
        let many: Vec<String> = (0..20).map(|i| format!("p{i}")).collect();
        let tall = tornado(&axes, &many, &linspace(-1.0, 1.0, 20)).unwrap();
        assert!(svg_height(&tall) > svg_height(&positive));
        assert!(tornado(&axes, &[], &[]).is_err());
        assert!(tornado(&axes, &labels, &[1.0]).is_err());
        assert!(matches!(
            tornado(&axes, &labels[..1], &[f64::NAN]),
            Err(PlotError::NoFiniteData)
        ));
        assert!(tornado(&axes, &labels[..2], &[0.0, 0.0]).is_ok());
    }

    #[test]
    fn text_is_escaped() {
        let axes = Axes::new("a < b & c", "x", "y");
        let svg = line_chart(
            &axes,
            &[Series::new("<tag>", vec![0.0, 1.0], vec![0.0, 1.0])],
        )
        .unwrap();
        assert!(svg.contains("a &lt; b &amp; c") && svg.contains("&lt;tag&gt;"));
        assert!(!svg.contains("<tag>"));
    }

    #[test]
    fn write_svg_creates_directories_and_reports_errors() {
        let dir = std::env::temp_dir().join(format!("flexdyn-plot-{}", std::process::id()));
        let path = dir.join("sub/chart.svg");
        write_svg(&path, "<svg/>").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "<svg/>");
        // A file in the way of the directory.
        let err = write_svg(path.join("x.svg"), "<svg/>").unwrap_err();
        assert!(matches!(err, PlotError::Io { .. }));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn tick_formatting() {
        assert_eq!(TickFormat::Fixed(1).format(-0.0001), "0.0");
        assert_eq!(TickFormat::Fixed(2).format(1.5), "1.50");
        assert_eq!(TickFormat::Log.format(0.01), "0.01");
        assert_eq!(TickFormat::Log.format(1000.0), "1000");
        assert_eq!(TickFormat::Log.format(1e-6), "1e-6");
        assert_eq!(TickFormat::Log.format(2e7), "2e7");
        assert_eq!(format_sig(0.012345, 3), "0.0123");
        assert_eq!(format_sig(-4.0, 3), "-4");
        assert_eq!(format_sig(123456789.0, 3), "1.23e8");
        let (major, _, f) = linear_ticks(0.0, 10.0, 5);
        assert_eq!(major, vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]);
        assert!(matches!(f, TickFormat::Fixed(0)));
        let (major, minor, _) = log_ticks(0.1, 1000.0, 10);
        assert_eq!(major.len(), 5);
        assert_eq!(minor.len(), 4 * 8);
    }

    #[test]
    fn extreme_inputs_do_not_panic() {
        let long = "a very long label that does not fit anywhere at all, really".to_string();
        let tiny = Axes::new(long.clone(), long.clone(), long.clone()).size(MIN_SIZE, MIN_SIZE);
        let s = Series::new(
            long.clone(),
            vec![0.0, 1e-300, 2e-300],
            vec![1e300, -1e300, 0.0],
        );
        let _ = line_chart(&tiny, std::slice::from_ref(&s));
        let _ = line_chart(&tiny.clone().log_x().log_y(), std::slice::from_ref(&s));
        let _ = root_locus(
            &tiny,
            std::slice::from_ref(&s),
            &[Marker::new(long.clone(), 0.0, 0.0)],
        );
        let cats = vec![long.clone(); 50];
        let _ = bar_chart(&tiny, &cats, &[(long.clone(), vec![1e300; 50])]);
        let _ = bar_chart(
            &tiny.clone().log_y(),
            &cats,
            &[(long.clone(), vec![1e-300; 50])],
        );
        let _ = tornado(&tiny, &cats, &vec![1e-300; 50]);
        let _ = tornado(&tiny.clone().x_range(1.0, 2.0), &cats, &vec![-5.0; 50]);
        let wide = Axes::new("", "", "").size(MAX_SIZE, MIN_SIZE);
        let many: Vec<String> = (0..5000).map(|i| format!("r{i}")).collect();
        let svg = tornado(&Axes::new("", "", ""), &many, &vec![1.0; 5000]).unwrap();
        assert!(svg_height(&svg) <= MAX_SIZE);
        let sub = Series::new("sub", vec![0.0, 5e-324], vec![5e-324, 0.0]);
        let _ = line_chart(&wide, std::slice::from_ref(&sub));
        let _ = root_locus(&wide.log_y(), &[sub], &[]);
    }

    /// Realistic examples of every chart, written to `target/plot-samples/`
    /// for visual inspection.
    #[test]
    fn write_samples() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/plot-samples");
        let save = |name: &str, svg: Result<String, PlotError>| {
            write_svg(dir.join(name), &svg.unwrap()).unwrap();
        };

        // Step responses of three models.
        let t = linspace(0.0, 8.0, 400);
        let resp = |label: &str, k: f64, z: f64, w: f64, zf: f64, wf: f64, a: f64| {
            let y = t
                .iter()
                .map(|&t| {
                    let wd = w * (1.0 - z * z).sqrt();
                    let wdf = wf * (1.0 - zf * zf).sqrt();
                    k * (1.0 - (-z * w * t).exp() * (wd * t).cos())
                        + a * (-zf * wf * t).exp() * (wdf * t).sin()
                })
                .collect();
            Series::new(label, t.clone(), y)
        };
        save(
            "step_response.svg",
            line_chart(
                &Axes::new(
                    "Pitch-rate response to a 1° elevator step",
                    "time [s]",
                    "pitch rate q [deg/s]",
                )
                .hline(0.0),
                &[
                    resp("rigid", 2.0, 0.45, 3.0, 0.1, 20.0, 0.0),
                    resp("quasi-static flexible", 1.8, 0.40, 2.7, 0.1, 20.0, 0.0),
                    resp(
                        "dynamic flexible (12 modes)",
                        1.8,
                        0.40,
                        2.7,
                        0.05,
                        18.0,
                        0.35,
                    ),
                ],
            ),
        );

        // V-g and V-f diagrams.
        let v = linspace(40.0, 260.0, 23);
        let modes = [
            ("1st wing bending", 2.1, -0.02, 0.01, 0.0),
            ("1st wing torsion", 6.8, -0.03, -0.25, 0.0),
            ("2nd wing bending", 9.5, -0.025, 0.06, 0.12),
            ("fuselage bending", 4.2, -0.015, -0.005, 0.0),
        ];
        let vg: Vec<Series> = modes
            .iter()
            .map(|&(l, _, g0, slope, bump)| {
                let g = v
                    .iter()
                    .map(|&v| {
                        let s = (v - 40.0) / 220.0;
                        g0 + slope * s * s + bump * (s * 3.0).powi(4) / 81.0 * 3.0
                    })
                    .collect();
                Series::new(l, v.clone(), g)
            })
            .collect();
        save(
            "v_g.svg",
            line_chart(
                &Axes::new(
                    "V-g diagram",
                    "true airspeed [m/s]",
                    "structural damping g [-]",
                )
                .hline(0.0)
                .points(),
                &vg,
            ),
        );
        let vf: Vec<Series> = modes
            .iter()
            .map(|&(l, f0, ..)| {
                let f = v
                    .iter()
                    .map(|&v| f0 * (1.0 - 0.0004 * (v - 40.0) * f0 / 6.8))
                    .collect();
                Series::new(l, v.clone(), f)
            })
            .collect();
        save(
            "v_f.svg",
            line_chart(
                &Axes::new("V-f diagram", "true airspeed [m/s]", "frequency [Hz]").points(),
                &vf,
            ),
        );

        // Bode magnitude, log x.
        let w: Vec<f64> = linspace(-1.0, 2.5, 300)
            .into_iter()
            .map(|e| 10f64.powf(e))
            .collect();
        let bode = |label: &str, wn: f64, z: f64, wf: f64, zf: f64| {
            let m = w
                .iter()
                .map(|&w| {
                    let a = num_complex::Complex64::new(wn * wn - w * w, 2.0 * z * wn * w);
                    let b = num_complex::Complex64::new(wf * wf - w * w, 2.0 * zf * wf * w);
                    20.0 * (wn * wn / a.norm() * (1.0 + 0.3 * wf * wf / b.norm())).log10()
                })
                .collect();
            Series::new(label, w.clone(), m)
        };
        save(
            "bode.svg",
            line_chart(
                &Axes::new(
                    "Elevator to pitch rate",
                    "frequency [rad/s]",
                    "magnitude [dB]",
                )
                .log_x(),
                &[
                    bode("rigid", 3.0, 0.5, 1e3, 1.0),
                    bode("flexible", 2.8, 0.45, 20.0, 0.03),
                ],
            ),
        );

        // Root locus over speed with a flutter crossing.
        let s = linspace(0.0, 1.0, 25);
        let locus = |label: &str, re: &dyn Fn(f64) -> f64, im: &dyn Fn(f64) -> f64| {
            Series::new(
                label,
                s.iter().map(|&s| re(s)).collect(),
                s.iter().map(|&s| im(s)).collect(),
            )
        };
        let branches = [
            locus("short period", &|s| -1.5 - 2.5 * s, &|s| 1.5 + 3.0 * s),
            locus("1st wing bending", &|s| -0.8 - 2.0 * s * s, &|s| {
                13.0 + 4.0 * s
            }),
            locus("1st wing torsion", &|s| -1.0 + 2.2 * s * s, &|s| {
                42.0 - 18.0 * s
            }),
            locus("2nd wing bending", &|s| -1.2 - 0.5 * s, &|s| 58.0 - 4.0 * s),
        ];
        save(
            "root_locus.svg",
            root_locus(
                &Axes::new(
                    "Root locus, V = 40 … 260 m/s",
                    "real part [1/s]",
                    "imaginary part [rad/s]",
                )
                .endpoint_labels("V = 40 m/s", "V = 260 m/s"),
                &branches,
                &[Marker::new("flutter, V = 215 m/s", 0.0, 30.0)],
            ),
        );

        // Grouped bars.
        let cats: Vec<String> = [
            "short period",
            "phugoid",
            "1st bending",
            "1st torsion",
            "2nd bending",
            "fin bending",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        save(
            "residues.svg",
            bar_chart(
                &Axes::new(
                    "Impulse residue by mode and control surface",
                    "mode",
                    "|residue| [deg/s]",
                ),
                &cats,
                &[
                    ("elevator".into(), vec![4.2, 0.8, 1.1, 0.4, 0.2, 0.05]),
                    ("aileron".into(), vec![0.1, 0.05, 2.3, 1.6, 0.7, 0.3]),
                    ("rudder".into(), vec![0.02, 0.01, 0.4, 0.2, 0.1, 1.9]),
                ],
            ),
        );
        let long: Vec<String> = (1..=14)
            .map(|i| format!("mode {i} (coupled bending-torsion)"))
            .collect();
        save(
            "residues_long_labels.svg",
            bar_chart(
                &Axes::new("Long category names", "", "residue [-]"),
                &long,
                &[
                    (
                        "flap 1".into(),
                        (0..14).map(|i| (i as f64 * 0.7).sin()).collect(),
                    ),
                    (
                        "flap 2".into(),
                        (0..14).map(|i| (i as f64 * 0.4).cos()).collect(),
                    ),
                ],
            ),
        );

        // Tornado with 20 rows, sorted by magnitude.
        let params = [
            "wing bending stiffness EI",
            "wing torsional stiffness GJ",
            "elastic axis position",
            "CG position",
            "aileron mass balance",
            "engine pylon stiffness",
            "fuel mass",
            "tip mass",
            "structural damping",
            "Mach number",
            "altitude",
            "lift-curve slope",
            "aerodynamic centre",
            "flap hinge stiffness",
            "fuselage EI",
            "tail mass",
            "payload mass",
            "wing sweep",
            "dihedral",
            "control-system delay",
        ];
        let mut rows: Vec<(String, f64)> = params
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let v = 40.0 / (1.0 + i as f64) * if i % 3 == 1 { -1.0 } else { 1.0 };
                (p.to_string(), v)
            })
            .collect();
        rows.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
        let (labels, values): (Vec<String>, Vec<f64>) = rows.into_iter().unzip();
        save(
            "tornado.svg",
            tornado(
                &Axes::new(
                    "Flutter-speed sensitivity (±10 % parameter change)",
                    "change in flutter speed [m/s]",
                    "",
                ),
                &labels,
                &values,
            ),
        );

        // Many series: dashed second cycle, legend outside.
        let many: Vec<Series> = (0..14)
            .map(|i| {
                let x = linspace(0.0, 10.0, 100);
                let y = x
                    .iter()
                    .map(|x| (x * 0.5 + i as f64 * 0.3).sin() + i as f64 * 0.2)
                    .collect();
                Series::new(format!("case {}", i + 1), x, y)
            })
            .collect();
        save(
            "many_series.svg",
            line_chart(
                &Axes::new("Fourteen load cases", "time [s]", "load factor [g]"),
                &many,
            ),
        );

        // Degenerate range and NaN gaps.
        let mut gap = step("gapped response", 0.3, 2.0);
        for i in 60..70 {
            gap.y[i] = f64::NAN;
        }
        save(
            "degenerate.svg",
            line_chart(
                &Axes::new("Constant signal and a NaN gap", "time [s]", "value [-]"),
                &[
                    Series::new("constant", linspace(0.0, 10.0, 11), vec![1.0; 11]),
                    gap,
                ],
            ),
        );

        // Edge cases: constant signal, small canvas, narrow log range, tiny/huge numbers.
        save(
            "constant.svg",
            line_chart(
                &Axes::new("Constant signal", "time [s]", "value [-]"),
                &[Series::new(
                    "constant",
                    linspace(0.0, 10.0, 11),
                    vec![1.0; 11],
                )],
            ),
        );
        save(
            "small.svg",
            line_chart(
                &Axes::new("V-g, 420x300", "V [m/s]", "g [-]")
                    .size(420, 300)
                    .hline(0.0),
                &vg[..2],
            ),
        );
        let x = linspace(2.0, 8.0, 50);
        save(
            "loglog_narrow.svg",
            line_chart(
                &Axes::new("Narrow log-log range", "x [-]", "y [-]")
                    .log_x()
                    .log_y(),
                &[Series::new(
                    "y = x^2",
                    x.clone(),
                    x.iter().map(|x| x * x).collect(),
                )],
            ),
        );
        let x = linspace(0.0, 3e6, 50);
        save(
            "sci_ticks.svg",
            line_chart(
                &Axes::new(
                    "Scientific tick labels",
                    "stiffness [N/m]",
                    "compliance [m/N]",
                ),
                &[Series::new(
                    "c",
                    x.clone(),
                    x.iter().map(|x| 1e-5 / (1.0 + x / 1e6)).collect(),
                )],
            ),
        );
    }
}
