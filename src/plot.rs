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

use std::path::Path;
use std::sync::Once;

use plotters::chart::SeriesAnno;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use crate::error::{Error, Result};
use crate::stats::FittedHistogram;

/// DejaVu Sans 2.37 (Bitstream Vera licence; see `assets/fonts/LICENSE-DejaVu.txt`).
static FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

/// Default span of a log y axis below the data's maximum, in decades.
pub const MAX_LOG_DECADES: f64 = 12.0;

const FAMILY: &str = "sans-serif";

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TrueType file compiled in; a failure would show as missing
        // text, caught by the tests.
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, FONT);
    });
}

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
        let mark = |fit: &str| {
            if h.better_fit == fit {
                " (better, KS)"
            } else {
                ""
            }
        };
        c.series.push(Series::line(
            format!("Gaussian fit{}", mark("gaussian")),
            x.clone(),
            x.iter().map(|&v| gauss(v)).collect(),
            colors::GAUSSIAN,
        ));
        c.series.push(Series::line(
            format!("Cauchy fit{}", mark("cauchy")),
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

/// `m/s^2` → `m/s²`, `rad/s^2` → `rad/s²`.
fn pretty_unit(u: &str) -> String {
    u.replace("^2", "²").replace("^3", "³")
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

fn plot_err<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> Error {
    Error::Plot(e.to_string())
}

fn superscript(k: i64) -> String {
    const SUP: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::from("10");
    if k < 0 {
        s.push('⁻');
    }
    for c in k.unsigned_abs().to_string().chars() {
        s.push(SUP[c.to_digit(10).unwrap_or(0) as usize]);
    }
    s
}

/// Tick text for a linear axis spanning `span`.
fn linear_label(v: f64, lo: f64, hi: f64) -> String {
    let big = lo.abs().max(hi.abs());
    if v.abs() <= 1e-9 * (hi - lo) {
        return "0".into();
    }
    if !(1e-3..1e5).contains(&big) {
        return format!("{v:.1e}");
    }
    let step = (hi - lo) / 8.0;
    let decimals = (-step.log10().floor()).clamp(0.0, 6.0) as usize;
    format!("{v:.decimals$}")
}

/// The axis range, in mapped coordinates, for a scale and the mapped data extent.
fn axis_range(
    scale: Scale,
    data: Option<(f64, f64)>,
    fixed: Option<(f64, f64)>,
) -> Result<(f64, f64)> {
    if let Some((a, b)) = fixed {
        let (ma, mb) = (scale.map(a), scale.map(b));
        return match (ma, mb) {
            (Some(a), Some(b)) if b > a => Ok((a, b)),
            _ => Err(Error::invalid(
                "range",
                format!("axis range [{a}, {b}] is empty or not valid on this scale"),
            )),
        };
    }
    let (lo, hi) = data.ok_or_else(|| Error::Plot("nothing to plot: no finite data".into()))?;
    Ok(match scale {
        Scale::Log => {
            let (mut a, mut b) = ((lo + 1e-9).floor(), (hi - 1e-9).ceil());
            if b <= a {
                a -= 0.5;
                b += 0.5;
                a = a.floor();
                b = b.ceil();
            }
            (a, b)
        }
        Scale::Linear => {
            if hi > lo {
                let pad = 0.05 * (hi - lo);
                (lo - pad, hi + pad)
            } else {
                let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
                (lo - d, hi + d)
            }
        }
    })
}

fn extend(r: &mut Option<(f64, f64)>, v: f64) {
    *r = Some(match *r {
        None => (v, v),
        Some((a, b)) => (a.min(v), b.max(v)),
    });
}

/// A point in mapped (axis) coordinates.
type Point = (f64, f64);

/// The part of the segment `a → b` inside the box (Liang–Barsky): its ends, and whether they
/// are `a` and `b` themselves (unclipped).
fn clip_segment(
    a: Point,
    b: Point,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Option<(Point, Point, bool, bool)> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - x0),
        (dx, x1 - a.0),
        (-dy, a.1 - y0),
        (dy, y1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    let at = |t: f64| (a.0 + t * dx, a.1 + t * dy);
    Some((at(t0), at(t1), t0 <= 0.0, t1 >= 1.0))
}

/// Draws one chart on `area`.
///
/// # Errors
/// [`Error::Plot`] when the backend fails or no series has a point the axes can show;
/// [`Error::InvalidParameter`] for a fixed range that is empty or not positive on a log axis.
pub fn draw_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    chart: &Chart,
) -> Result<PanelSummary>
where
    DB::ErrorType: 'static,
{
    register_font();
    let (xs, ys) = (chart.x_scale, chart.y_scale);
    // Data extents in mapped coordinates.
    let mut xe = None;
    let mut ye = None;
    for s in &chart.series {
        match s.style {
            Style::Bars => {
                for (i, &h) in s.y.iter().enumerate() {
                    if let (Some(a), Some(b), Some(v)) = (
                        s.x.get(i).and_then(|&x| xs.map(x)),
                        s.x.get(i + 1).and_then(|&x| xs.map(x)),
                        ys.map(h),
                    ) {
                        extend(&mut xe, a);
                        extend(&mut xe, b);
                        extend(&mut ye, v);
                        if ys == Scale::Linear {
                            extend(&mut ye, 0.0);
                        }
                    }
                }
            }
            _ => {
                for (&x, &y) in s.x.iter().zip(&s.y) {
                    if let (Some(a), Some(b)) = (xs.map(x), ys.map(y)) {
                        extend(&mut xe, a);
                        extend(&mut ye, b);
                    }
                }
            }
        }
    }
    for r in &chart.reference_lines {
        if let Some(v) = ys.map(r.y) {
            extend(&mut ye, v);
        }
    }
    let (x0, x1) = axis_range(xs, xe, chart.x_range)?;
    if ys == Scale::Log && chart.y_range.is_none() {
        if let Some((lo, hi)) = ye {
            ye = Some((lo.max(hi - MAX_LOG_DECADES), hi));
        }
    }
    let (y0, y1) = axis_range(ys, ye, chart.y_range)?;

    let font = |size: u32| (FAMILY, size).into_font();
    let mut builder = ChartBuilder::on(area);
    builder
        .margin(12)
        .x_label_area_size(52)
        .y_label_area_size(88);
    if !chart.title.is_empty() {
        builder.caption(&chart.title, font(20));
    }
    let mut ctx = builder
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(plot_err)?;

    let labels = |scale: Scale, lo: f64, hi: f64| match scale {
        Scale::Log => {
            let span = (hi - lo).round() as usize;
            if span <= 10 {
                span + 1
            } else {
                span / 2 + 1
            }
        }
        Scale::Linear => 8,
    };
    let x_fmt = move |v: &f64| match xs {
        Scale::Log if (v - v.round()).abs() < 1e-6 => superscript(v.round() as i64),
        Scale::Log => String::new(),
        Scale::Linear => linear_label(*v, x0, x1),
    };
    let y_fmt = move |v: &f64| match ys {
        Scale::Log if (v - v.round()).abs() < 1e-6 => superscript(v.round() as i64),
        Scale::Log => String::new(),
        Scale::Linear => linear_label(*v, y0, y1),
    };
    ctx.configure_mesh()
        .x_desc(&chart.x_label)
        .y_desc(&chart.y_label)
        .x_labels(labels(xs, x0, x1))
        .y_labels(labels(ys, y0, y1))
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .max_light_lines(0)
        .bold_line_style(RGBColor(215, 215, 215))
        .label_style(font(15))
        .axis_desc_style(font(16))
        .draw()
        .map_err(plot_err)?;

    // Light grid at 2..9 × 10^k on log axes.
    let minor = RGBColor(238, 238, 238);
    let minors = |lo: f64, hi: f64| -> Vec<f64> {
        let mut v = Vec::new();
        let mut k = lo.floor();
        while k < hi {
            for m in 2..=9 {
                let t = k + (m as f64).log10();
                if t > lo && t < hi {
                    v.push(t);
                }
            }
            k += 1.0;
        }
        v
    };
    if xs == Scale::Log {
        for t in minors(x0, x1) {
            ctx.draw_series(std::iter::once(PathElement::new(
                vec![(t, y0), (t, y1)],
                minor,
            )))
            .map_err(plot_err)?;
        }
    }
    if ys == Scale::Log {
        for t in minors(y0, y1) {
            ctx.draw_series(std::iter::once(PathElement::new(
                vec![(x0, t), (x1, t)],
                minor,
            )))
            .map_err(plot_err)?;
        }
    }

    let inside = |x: f64, y: f64| x >= x0 && x <= x1 && y >= y0 - 1e-12 && y <= y1 + 1e-12;
    let mut summary = Vec::with_capacity(chart.series.len() + chart.reference_lines.len());
    for s in &chart.series {
        let color = s.color.color();
        let drawn;
        let mut labelled = false;
        let legend_style = match s.style {
            Style::Bars => color.mix(0.45).filled(),
            _ => color.stroke_width(2),
        };
        let add_label = |anno: &mut SeriesAnno<'_, DB>, labelled: &mut bool| {
            if !s.label.is_empty() && !*labelled {
                let style = legend_style;
                match s.style {
                    Style::Bars => anno
                        .label(&s.label)
                        .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 18, y + 5)], style)),
                    Style::Markers => anno
                        .label(&s.label)
                        .legend(move |(x, y)| Circle::new((x + 9, y), 3, style)),
                    Style::Dashed => anno.label(&s.label).legend(move |(x, y)| {
                        DashedPathElement::new(vec![(x, y), (x + 22, y)], 6, 4, style)
                    }),
                    Style::Line => anno
                        .label(&s.label)
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style)),
                };
                *labelled = true;
            }
        };
        match s.style {
            Style::Bars => {
                let base = y0.max(if ys == Scale::Linear { 0.0 } else { y0 });
                let rects: Vec<_> = s
                    .y
                    .iter()
                    .enumerate()
                    .filter_map(|(i, &h)| {
                        let a = xs.map(*s.x.get(i)?)?;
                        let b = xs.map(*s.x.get(i + 1)?)?;
                        let v = ys.map(h)?.min(y1);
                        (a >= x0 && b <= x1)
                            .then(|| Rectangle::new([(a, base), (b, v)], color.mix(0.45).filled()))
                    })
                    .collect();
                drawn = rects.len();
                let anno = ctx.draw_series(rects).map_err(plot_err)?;
                add_label(anno, &mut labelled);
            }
            Style::Markers => {
                let pts: Vec<(f64, f64)> =
                    s.x.iter()
                        .zip(&s.y)
                        .filter_map(|(&x, &y)| Some((xs.map(x)?, ys.map(y)?)))
                        .filter(|&(x, y)| inside(x, y))
                        .collect();
                drawn = pts.len();
                let anno = ctx
                    .draw_series(pts.into_iter().map(|p| Circle::new(p, 3, color.filled())))
                    .map_err(plot_err)?;
                add_label(anno, &mut labelled);
            }
            Style::Line | Style::Dashed => {
                // Runs of segments clipped to the axes; a point the scale cannot show
                // (≤ 0 on a log axis, NaN) ends a run.
                let pts: Vec<Option<(f64, f64)>> =
                    s.x.iter()
                        .zip(&s.y)
                        .map(|(&x, &y)| Some((xs.map(x)?, ys.map(y)?)))
                        .collect();
                drawn = pts.iter().flatten().filter(|&&(x, y)| inside(x, y)).count();
                let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
                let mut open = false; // the last run ends at the previous (unclipped) point
                for w in pts.windows(2) {
                    let seg = match (w[0], w[1]) {
                        (Some(a), Some(b)) => clip_segment(a, b, (x0, x1), (y0, y1)),
                        _ => None,
                    };
                    match seg {
                        Some((c, d, whole_start, whole_end)) => {
                            match runs.last_mut() {
                                Some(r) if open && whole_start => r.push(d),
                                _ => runs.push(vec![c, d]),
                            }
                            open = whole_end;
                        }
                        None => open = false,
                    }
                }
                for r in runs {
                    let style = color.stroke_width(2);
                    let anno = if s.style == Style::Dashed {
                        ctx.draw_series(DashedLineSeries::new(r, 8, 5, style))
                            .map_err(plot_err)?
                    } else {
                        ctx.draw_series(LineSeries::new(r, style))
                            .map_err(plot_err)?
                    };
                    add_label(anno, &mut labelled);
                }
            }
        }
        summary.push((s.label.clone(), drawn));
    }
    for r in &chart.reference_lines {
        let color = colors::REFERENCE.color();
        let style = color.stroke_width(2);
        let drawn = match ys.map(r.y) {
            Some(v) if v >= y0 && v <= y1 => {
                let anno = ctx
                    .draw_series(DashedLineSeries::new(vec![(x0, v), (x1, v)], 8, 5, style))
                    .map_err(plot_err)?;
                anno.label(&r.label).legend(move |(x, y)| {
                    DashedPathElement::new(vec![(x, y), (x + 22, y)], 6, 4, style)
                });
                2
            }
            _ => 0,
        };
        summary.push((r.label.clone(), drawn));
    }
    let position = match chart.legend {
        Legend::UpperRight => Some(SeriesLabelPosition::UpperRight),
        Legend::UpperLeft => Some(SeriesLabelPosition::UpperLeft),
        Legend::LowerLeft => Some(SeriesLabelPosition::LowerLeft),
        Legend::LowerRight => Some(SeriesLabelPosition::LowerRight),
        Legend::Hidden => None,
    };
    let has_labels =
        chart.series.iter().any(|s| !s.label.is_empty()) || !chart.reference_lines.is_empty();
    if let (Some(p), true) = (position, has_labels) {
        ctx.configure_series_labels()
            .position(p)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .label_font(font(14))
            .draw()
            .map_err(plot_err)?;
    }
    Ok(PanelSummary {
        title: chart.title.clone(),
        series: summary,
        x_range: (xs.unmap(x0), xs.unmap(x1)),
        y_range: (ys.unmap(y0), ys.unmap(y1)),
    })
}

/// Draws a figure on `root` (cleared to white first).
///
/// # Errors
/// As [`draw_chart`]; [`Error::Plot`] for a figure without panels.
pub fn draw_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &Figure,
) -> Result<Vec<PanelSummary>>
where
    DB::ErrorType: 'static,
{
    register_font();
    if fig.panels.is_empty() {
        return Err(Error::Plot("a figure needs at least one panel".into()));
    }
    root.fill(&WHITE).map_err(plot_err)?;
    let body = if fig.title.is_empty() {
        root.clone()
    } else {
        root.titled(&fig.title, (FAMILY, 24).into_font())
            .map_err(plot_err)?
    };
    let columns = fig.columns.max(1);
    let rows = fig.panels.len().div_ceil(columns);
    let areas = body.split_evenly((rows, columns));
    let mut out = Vec::with_capacity(fig.panels.len());
    for (chart, area) in fig.panels.iter().zip(areas.iter()) {
        out.push(draw_chart(area, chart)?);
    }
    root.present().map_err(plot_err)?;
    Ok(out)
}

/// Renders a figure as SVG text.
///
/// # Errors
/// As [`draw_figure`].
pub fn render_svg(fig: &Figure) -> Result<(String, Vec<PanelSummary>)> {
    let mut text = String::new();
    let summary = {
        let root =
            SVGBackend::with_string(&mut text, (fig.width_px, fig.height_px)).into_drawing_area();
        draw_figure(&root, fig)?
    };
    Ok((text, summary))
}

/// Renders a figure as PNG bytes (8-bit RGB).
///
/// # Errors
/// As [`draw_figure`]; [`Error::Plot`] when encoding fails.
pub fn render_png(fig: &Figure) -> Result<(Vec<u8>, Vec<PanelSummary>)> {
    let (w, h) = (fig.width_px, fig.height_px);
    let mut pixels = vec![255u8; w as usize * h as usize * 3];
    let summary = {
        let root = BitMapBackend::with_buffer(&mut pixels, (w, h)).into_drawing_area();
        draw_figure(&root, fig)?
    };
    let mut png = Vec::new();
    use image::ImageEncoder;
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(&pixels, w, h, image::ColorType::Rgb8)
        .map_err(|e| Error::Plot(format!("PNG encoding: {e}")))?;
    Ok((png, summary))
}

/// Writes a figure to `path`: PNG for `.png`, SVG for `.svg` (case-insensitive), atomically
/// (a temporary file in the same directory, renamed).
///
/// # Errors
/// [`Error::InvalidParameter`] naming `output` for another extension; as [`render_png`] /
/// [`render_svg`]; [`Error::Io`] when the file cannot be written.
pub fn save(fig: &Figure, path: &Path) -> Result<Vec<PanelSummary>> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let (bytes, summary) = match ext.as_deref() {
        Some("png") => render_png(fig)?,
        Some("svg") => {
            let (t, s) = render_svg(fig)?;
            (t.into_bytes(), s)
        }
        _ => {
            return Err(Error::invalid(
                "output",
                format!(
                    "{}: the chart format is chosen by the extension: .png or .svg",
                    path.display()
                ),
            ))
        }
    };
    crate::io::write_atomic(path, &bytes)?;
    Ok(summary)
}

#[cfg(test)]
mod tests {
    use super::clip_segment;

    #[test]
    fn segments_are_clipped_to_the_box_exactly() {
        let b = ((0.0, 1.0), (0.0, 1.0));
        // Inside: unchanged, both ends kept.
        assert_eq!(
            clip_segment((0.2, 0.2), (0.8, 0.6), b.0, b.1),
            Some(((0.2, 0.2), (0.8, 0.6), true, true))
        );
        // Leaving through the right edge at x = 1, y = 0.5 (exact in binary).
        assert_eq!(
            clip_segment((0.5, 0.5), (1.5, 0.5), b.0, b.1),
            Some(((0.5, 0.5), (1.0, 0.5), true, false))
        );
        // Entering through the bottom and leaving through the top: y = 2x − 0.5.
        assert_eq!(
            clip_segment((0.25, 0.0 - 0.0), (0.75, 1.0), b.0, b.1),
            Some(((0.25, 0.0), (0.75, 1.0), true, true))
        );
        let (c, d, s, e) = clip_segment((0.0, -1.0), (1.0, 3.0), b.0, b.1).unwrap();
        assert_eq!((c, d, s, e), ((0.25, 0.0), (0.5, 1.0), false, false));
        // Entirely outside, or parallel outside an edge.
        assert_eq!(clip_segment((1.5, 0.0), (2.0, 1.0), b.0, b.1), None);
        assert_eq!(clip_segment((0.0, 1.5), (1.0, 1.5), b.0, b.1), None);
        assert_eq!(clip_segment((-1.0, 0.9), (0.9, 3.0), b.0, b.1), None);
    }
}
