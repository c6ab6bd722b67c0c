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

mod axis;
mod bar;
mod frame;
mod geometry;
mod legend;
mod line;
mod locus;
mod markers;
#[cfg(test)]
mod samples;
mod style;
#[cfg(test)]
mod tests;
mod tornado;
mod types;
mod vg;

use std::ops::Range;
use std::path::{Path, PathBuf};

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use axis::*;
use frame::*;
use geometry::*;
use legend::*;
use markers::*;
use style::*;

pub use bar::bar_chart;
pub use line::{line_chart, line_chart_with_markers};
pub use locus::root_locus;
pub use style::{MAX_SIZE, MIN_SIZE};
pub use tornado::tornado;
pub use types::{Axes, Legend, Marker, Series};
pub use vg::{one_per_pair, oscillatory_window, v_f, v_g, Crossing, RootBranch, VgOptions};

/// Errors from building or saving a chart.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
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
