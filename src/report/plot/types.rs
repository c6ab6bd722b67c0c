//! Chart inputs: series, markers, legend placement and axes options.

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
    /// Legend text; markers sharing one non-empty text share one legend
    /// entry. Empty: no legend entry.
    pub legend: String,
    /// Filled diamond (e.g. a destabilizing crossing) instead of an open one.
    pub filled: bool,
}

impl Marker {
    /// An open-diamond marker from its label and position, without a legend entry.
    pub fn new(label: impl Into<String>, x: f64, y: f64) -> Self {
        Self {
            label: label.into(),
            x,
            y,
            legend: String::new(),
            filled: false,
        }
    }

    /// Name the marker's kind in the legend (one entry per distinct text).
    #[must_use]
    pub fn legend(mut self, text: impl Into<String>) -> Self {
        self.legend = text.into();
        self
    }

    /// Draw a filled diamond.
    #[must_use]
    pub fn filled(mut self) -> Self {
        self.filled = true;
        self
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
    /// A note printed in small type under the plot's upper edge, e.g. what
    /// was clipped; empty for none.
    pub note: String,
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
            note: String::new(),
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

    /// Print a note in small type at the top left of the plot area.
    #[must_use]
    pub fn note(mut self, text: impl Into<String>) -> Self {
        self.note = text.into();
        self
    }

    /// Root locus: legend texts of the first-point and last-point symbols.
    #[must_use]
    pub fn endpoint_labels(mut self, first: impl Into<String>, last: impl Into<String>) -> Self {
        self.endpoint_labels = (first.into(), last.into());
        self
    }
}
