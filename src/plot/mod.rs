//! Charts: log-log spectra and Allan deviations, uncertainty versus time, histograms with
//! fitted curves and time series, drawn with plotters on any [`DrawingBackend`].
//!
//! A [`Figure`] is a grid of [`Chart`] panels; [`save`] writes it as PNG or SVG by the file's
//! extension (atomically), [`render_png`] / [`render_svg`] return the bytes, and
//! [`draw_figure`] draws on a caller's backend. Every draw returns a [`PanelSummary`] per
//! panel (series drawn, points per series, axis ranges), which is what the tests assert.
//!
//! Text uses the bundled DejaVu Sans (`assets/fonts/`, Bitstream Vera licence) through
//! plotters' `ab_glyph` renderer: nothing is read from the system, so charts render on a
//! machine without font packages.
//!
//! Log axes are drawn in `log10` coordinates with a labelled line at every decade (or every
//! 2nd, 5th… when there are many) and light lines at 2…9 × 10ᵏ. Points that a log axis cannot
//! show (≤ 0, NaN) split a line instead of being dropped silently, and lines leaving the axes
//! are clipped at their edge; the summary counts only the points inside the axes. By default a log y axis spans at most [`MAX_LOG_DECADES`] decades below the
//! data's maximum.

mod axes;
mod draw;
mod render;

use axes::*;
pub use draw::{draw_chart, draw_figure};
pub use render::{render_png, render_svg, save, save_checked};

use plotters::prelude::*;

use crate::stats::FittedHistogram;

/// Default span of a log y axis below the data's maximum, in decades.
pub const MAX_LOG_DECADES: f64 = 12.0;

/// An sRGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    fn color(self) -> RGBColor {
        RGBColor(self.0, self.1, self.2)
    }

    /// `#rrggbb`, as the SVG backend writes it.
    pub fn hex(self) -> String {
        format!("#{:02X}{:02X}{:02X}", self.0, self.1, self.2)
    }
}

/// The colours used for the same thing in every chart (after the paper's figures).
pub mod colors {
    use super::Rgb;
    /// HF GF-INS (paper: black).
    pub const HF: Rgb = Rgb(0, 0, 0);
    /// LF GF-INS (paper: red).
    pub const LF: Rgb = Rgb(214, 39, 40);
    /// LF GF-INS at the thermal limit (paper: blue).
    pub const LF_THERMAL: Rgb = Rgb(31, 119, 180);
    /// MEMS IMU (paper: magenta).
    pub const MEMS: Rgb = Rgb(200, 0, 200);
    /// Fibre-optic gyro (paper: green).
    pub const FOG: Rgb = Rgb(0, 150, 60);
    /// Analytic predictions drawn over simulations (paper: ocher).
    pub const PREDICTION: Rgb = Rgb(204, 140, 0);
    /// Simulation histograms (paper: blue).
    pub const SIMULATION: Rgb = Rgb(31, 119, 180);
    /// Gaussian fit (paper: red).
    pub const GAUSSIAN: Rgb = Rgb(214, 39, 40);
    /// Cauchy fit (paper: ocher).
    pub const CAUCHY: Rgb = Rgb(204, 140, 0);
    /// Reference lines.
    pub const REFERENCE: Rgb = Rgb(110, 110, 110);
    /// Axes x, y, z (paper's Figure 10: blue, red, black).
    pub const AXES: [Rgb; 3] = [Rgb(31, 119, 180), Rgb(214, 39, 40), Rgb(0, 0, 0)];
    /// Further series, in order.
    pub const CYCLE: [Rgb; 8] = [
        Rgb(0, 0, 0),
        Rgb(214, 39, 40),
        Rgb(31, 119, 180),
        Rgb(0, 150, 60),
        Rgb(200, 0, 200),
        Rgb(204, 140, 0),
        Rgb(140, 86, 75),
        Rgb(23, 190, 207),
    ];
}

/// An axis scale.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    /// Linear.
    Linear,
    /// Base-10 logarithmic (positive values only).
    Log,
}

impl Scale {
    fn map(self, v: f64) -> Option<f64> {
        match self {
            Scale::Linear => v.is_finite().then_some(v),
            Scale::Log => (v.is_finite() && v > 0.0).then(|| v.log10()),
        }
    }

    fn unmap(self, v: f64) -> f64 {
        match self {
            Scale::Linear => v,
            Scale::Log => 10f64.powf(v),
        }
    }
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// A solid line.
    Line,
    /// A dashed line.
    Dashed,
    /// Circle markers.
    Markers,
    /// Histogram bars: `x` holds the bin edges (one more than `y`).
    Bars,
}

/// One data series.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text (empty: no legend entry).
    pub label: String,
    /// Abscissae (bin edges for [`Style::Bars`]).
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
    /// Colour.
    pub color: Rgb,
    /// Line, dashed, markers or bars.
    pub style: Style,
}

impl Series {
    /// A series of `style`.
    pub fn new(
        label: impl Into<String>,
        x: Vec<f64>,
        y: Vec<f64>,
        color: Rgb,
        style: Style,
    ) -> Self {
        Series {
            label: label.into(),
            x,
            y,
            color,
            style,
        }
    }

    /// A solid line.
    pub fn line(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>, color: Rgb) -> Self {
        Self::new(label, x, y, color, Style::Line)
    }

    /// A dashed line.
    pub fn dashed(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>, color: Rgb) -> Self {
        Self::new(label, x, y, color, Style::Dashed)
    }

    /// Circle markers.
    pub fn markers(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>, color: Rgb) -> Self {
        Self::new(label, x, y, color, Style::Markers)
    }

    /// Histogram bars on `edges` (length `heights.len() + 1`).
    pub fn bars(label: impl Into<String>, edges: Vec<f64>, heights: Vec<f64>, color: Rgb) -> Self {
        Self::new(label, edges, heights, color, Style::Bars)
    }
}

/// Where the legend goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Legend {
    /// Upper right corner.
    UpperRight,
    /// Upper left corner.
    UpperLeft,
    /// Lower left corner.
    LowerLeft,
    /// Lower right corner.
    LowerRight,
    /// No legend.
    Hidden,
}

/// A horizontal reference line across the chart (e.g. "1 m"), dashed grey, with a legend
/// entry.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceLine {
    /// Its ordinate.
    pub y: f64,
    /// Legend text.
    pub label: String,
}

/// One panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    /// Title above the panel.
    pub title: String,
    /// x-axis label, with unit.
    pub x_label: String,
    /// y-axis label, with unit.
    pub y_label: String,
    /// x scale.
    pub x_scale: Scale,
    /// y scale.
    pub y_scale: Scale,
    /// The series, drawn in order.
    pub series: Vec<Series>,
    /// Horizontal reference lines.
    pub reference_lines: Vec<ReferenceLine>,
    /// Fixed x range in data units (default: from the data; whole decades on log axes).
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range in data units.
    pub y_range: Option<(f64, f64)>,
    /// Legend position.
    pub legend: Legend,
    /// A colour map under the series (sweep charts), with its colour bar at the right.
    pub heatmap: Option<Heatmap>,
}

/// Values on a grid drawn as coloured cells on a log colour scale, with a labelled colour bar
/// and an optional contour.
#[derive(Debug, Clone, PartialEq)]
pub struct Heatmap {
    /// Cell centres along x, increasing.
    pub x: Vec<f64>,
    /// Cell centres along y, increasing.
    pub y: Vec<f64>,
    /// `z[j][i]` at `(x[i], y[j])`; `None` (or ≤ 0) is left blank.
    pub z: Vec<Vec<Option<f64>>>,
    /// Colour-bar label, with unit.
    pub z_label: String,
    /// Draw the contour `z = level` (black).
    pub contour: Option<f64>,
}

impl Chart {
    /// An empty panel.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
        x_scale: Scale,
        y_scale: Scale,
    ) -> Self {
        Chart {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            x_scale,
            y_scale,
            series: Vec::new(),
            reference_lines: Vec::new(),
            x_range: None,
            y_range: None,
            legend: Legend::UpperRight,
            heatmap: None,
        }
    }

    /// A log-log amplitude-spectral-density panel; `unit` is the quantity's (`m/s^2`).
    pub fn asd(title: impl Into<String>, unit: &str) -> Self {
        Self::new(
            title,
            "Frequency (Hz)",
            format!("ASD ({}/√Hz)", pretty_unit(unit)),
            Scale::Log,
            Scale::Log,
        )
    }

    /// A log-log Allan-deviation panel.
    pub fn adev(title: impl Into<String>, unit: &str) -> Self {
        let mut c = Self::new(
            title,
            "Averaging time τ (s)",
            format!("Allan deviation ({})", pretty_unit(unit)),
            Scale::Log,
            Scale::Log,
        );
        c.legend = Legend::LowerLeft;
        c
    }

    /// A log-log uncertainty-versus-time panel (`what` e.g. "position error, 95 %").
    pub fn uncertainty(title: impl Into<String>, what: &str, unit: &str) -> Self {
        let mut c = Self::new(
            title,
            "Time (s)",
            format!("{what} ({})", pretty_unit(unit)),
            Scale::Log,
            Scale::Log,
        );
        c.legend = Legend::UpperLeft;
        c
    }

    /// A linear time-series panel.
    pub fn time_series(title: impl Into<String>, what: &str, unit: &str) -> Self {
        Self::new(
            title,
            "Time (s)",
            format!("{what} ({})", pretty_unit(unit)),
            Scale::Linear,
            Scale::Linear,
        )
    }

    /// A histogram of simulated values (probability density, bars) with its Gaussian and
    /// Cauchy fits drawn as curves; `what` and `unit` label the x axis.
    pub fn histogram(
        title: impl Into<String>,
        what: &str,
        unit: &str,
        h: &FittedHistogram,
    ) -> Self {
        let mut c = Self::new(
            title,
            format!("{what} ({})", pretty_unit(unit)),
            "Probability density (1/".to_string() + &pretty_unit(unit) + ")",
            Scale::Linear,
            Scale::Linear,
        );
        c.series.push(Series::bars(
            "simulation",
            h.edges.clone(),
            h.density.clone(),
            colors::SIMULATION,
        ));
        let (lo, hi) = match (h.edges.first(), h.edges.last()) {
            (Some(&a), Some(&b)) => (a, b),
            _ => (0.0, 0.0), // no bins: the curves collapse to a point and draw nothing
        };
        let x: Vec<f64> = (0..=200)
            .map(|i| lo + (hi - lo) * i as f64 / 200.0)
            .collect();
        let gauss = |v: f64| {
            let z = (v - h.gaussian_mean) / h.gaussian_sigma;
            (-0.5 * z * z).exp() / (h.gaussian_sigma * (2.0 * std::f64::consts::PI).sqrt())
        };
        let cauchy = |v: f64| {
            let z = (v - h.cauchy_location) / h.cauchy_scale;
            1.0 / (std::f64::consts::PI * h.cauchy_scale * (1.0 + z * z))
        };
        let mark = |fit: crate::stats::Fit| {
            if h.better_fit == fit {
                " (better, KS)"
            } else {
                ""
            }
        };
        c.series.push(Series::line(
            format!("Gaussian fit{}", mark(crate::stats::Fit::Gaussian)),
            x.clone(),
            x.iter().map(|&v| gauss(v)).collect(),
            colors::GAUSSIAN,
        ));
        c.series.push(Series::line(
            format!("Cauchy fit{}", mark(crate::stats::Fit::Cauchy)),
            x.clone(),
            x.iter().map(|&v| cauchy(v)).collect(),
            colors::CAUCHY,
        ));
        c
    }

    /// Adds a series (builder style).
    pub fn with(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }

    /// Adds a horizontal reference line (builder style).
    pub fn with_reference(mut self, y: f64, label: impl Into<String>) -> Self {
        self.reference_lines.push(ReferenceLine {
            y,
            label: label.into(),
        });
        self
    }
}

/// A grid of panels, filled row by row.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Title across the top (empty: none).
    pub title: String,
    /// The panels.
    pub panels: Vec<Chart>,
    /// Panels per row.
    pub columns: usize,
    /// Width in pixels (PNG) or user units (SVG).
    pub width_px: u32,
    /// Height in pixels.
    pub height_px: u32,
}

impl Figure {
    /// One panel, 900 × 600.
    pub fn single(chart: Chart) -> Self {
        Figure {
            title: String::new(),
            panels: vec![chart],
            columns: 1,
            width_px: 900,
            height_px: 600,
        }
    }

    /// Panels stacked in `columns` columns, each about 900 × 560.
    pub fn grid(title: impl Into<String>, panels: Vec<Chart>, columns: usize) -> Self {
        let columns = columns.max(1);
        let rows = panels.len().div_ceil(columns).max(1);
        let title = title.into();
        let extra = if title.is_empty() { 0 } else { 50 };
        Figure {
            title,
            panels,
            columns,
            width_px: 900 * columns as u32,
            height_px: 560 * rows as u32 + extra,
        }
    }
}

/// What was drawn in one panel.
#[derive(Debug, Clone, PartialEq)]
pub struct PanelSummary {
    /// The panel's title.
    pub title: String,
    /// `(label, points drawn)` for each series in order, then each reference line.
    pub series: Vec<(String, usize)>,
    /// x range of the axes, data units.
    pub x_range: (f64, f64),
    /// y range of the axes, data units.
    pub y_range: (f64, f64),
}

/// A point in mapped (axis) coordinates.
type Point = (f64, f64);
