//! Drawing charts and figures on any plotters backend (the bundled font, panels, series, legends).

use super::*;
use std::sync::Once;

use plotters::chart::SeriesAnno;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use crate::error::{Error, Result};

/// DejaVu Sans 2.37 (Bitstream Vera licence; see `assets/fonts/LICENSE-DejaVu.txt`).
pub(super) static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

pub(super) const FAMILY: &str = "sans-serif";

pub(super) fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TrueType file compiled in; a failure would show as missing
        // text, caught by the tests.
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, FONT);
    });
}

pub(super) fn plot_err<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> Error {
    Error::Plot(e.to_string())
}

/// The extents of the chart's data (and reference lines) in mapped coordinates.
type Extent = Option<(f64, f64)>;

fn data_extents(chart: &Chart) -> (Extent, Extent) {
    let (xs, ys) = (chart.x_scale, chart.y_scale);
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
    if let Some(h) = &chart.heatmap {
        for (scale, c, e) in [(xs, &h.x, &mut xe), (ys, &h.y, &mut ye)] {
            if let Some(m) = mapped(scale, c) {
                for v in cell_edges(&m) {
                    extend(e, v);
                }
            }
        }
    }
    (xe, ye)
}

/// Positions of the light grid lines at 2..9 × 10^k inside `(lo, hi)` (log axes, mapped).
fn minor_ticks(lo: f64, hi: f64) -> Vec<f64> {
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
}

/// The runs of line segments of `pts` clipped to the axes `xr × yr`; a point the scale cannot
/// show (`None`: ≤ 0 on a log axis, NaN) ends a run.
fn line_runs(pts: &[Option<(f64, f64)>], xr: (f64, f64), yr: (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut open = false; // the last run ends at the previous (unclipped) point
    for w in pts.windows(2) {
        let seg = match (w[0], w[1]) {
            (Some(a), Some(b)) => clip_segment(a, b, xr, yr),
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
    runs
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
    let (xe, mut ye) = data_extents(chart);
    let (x0, x1) = axis_range(xs, xe, chart.x_range)?;
    if ys == Scale::Log && chart.y_range.is_none() {
        if let Some((lo, hi)) = ye {
            ye = Some((lo.max(hi - MAX_LOG_DECADES), hi));
        }
    }
    let (y0, y1) = axis_range(ys, ye, chart.y_range)?;

    let font = |size: u32| (FAMILY, size).into_font();
    // A heatmap's colour bar takes the right edge of the panel.
    let (main, bar) = match &chart.heatmap {
        Some(_) => {
            let w = area.dim_in_pixel().0 as i32;
            let (m, b) = area.split_horizontally(w - 130);
            (m, Some(b))
        }
        None => (area.clone(), None),
    };
    let area = &main;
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

    draw_mesh(&mut ctx, chart, (x0, x1), (y0, y1))?;

    let mut summary = Vec::with_capacity(chart.series.len() + chart.reference_lines.len() + 1);
    if let Some(h) = &chart.heatmap {
        let cells = draw_heatmap(&mut ctx, h, (xs, ys))?;
        summary.push((h.z_label.clone(), cells));
        if let Some(b) = &bar {
            draw_colorbar(b, h)?;
        }
    }
    for s in &chart.series {
        let drawn = draw_one_series(&mut ctx, s, (xs, ys), (x0, x1), (y0, y1))?;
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
    let position = legend_position(chart.legend);
    let has_labels = chart.series.iter().any(|s| !s.label.is_empty())
        || !chart.reference_lines.is_empty()
        || chart.heatmap.as_ref().is_some_and(|h| h.contour.is_some());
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

/// The cartesian context of one chart, in mapped coordinates.
type Ctx<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Axes, labels, the bold grid and, on log axes, the light grid at 2..9 × 10^k.
fn draw_mesh<DB: DrawingBackend>(
    ctx: &mut Ctx<'_, DB>,
    chart: &Chart,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (xs, ys) = (chart.x_scale, chart.y_scale);
    let font = |size: u32| (FAMILY, size).into_font();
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
    if xs == Scale::Log {
        for t in minor_ticks(x0, x1) {
            ctx.draw_series(std::iter::once(PathElement::new(
                vec![(t, y0), (t, y1)],
                minor,
            )))
            .map_err(plot_err)?;
        }
    }
    if ys == Scale::Log {
        for t in minor_ticks(y0, y1) {
            ctx.draw_series(std::iter::once(PathElement::new(
                vec![(x0, t), (x1, t)],
                minor,
            )))
            .map_err(plot_err)?;
        }
    }
    Ok(())
}

/// Draws one series; returns how many of its points (bars) lie inside the axes.
fn draw_one_series<DB: DrawingBackend>(
    ctx: &mut Ctx<'_, DB>,
    s: &Series,
    (xs, ys): (Scale, Scale),
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Result<usize>
where
    DB::ErrorType: 'static,
{
    let inside = |x: f64, y: f64| x >= x0 && x <= x1 && y >= y0 - 1e-12 && y <= y1 + 1e-12;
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
            let rects: Vec<_> =
                s.y.iter()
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
            let runs = line_runs(&pts, (x0, x1), (y0, y1));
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
    Ok(drawn)
}

fn legend_position(l: Legend) -> Option<SeriesLabelPosition> {
    match l {
        Legend::UpperRight => Some(SeriesLabelPosition::UpperRight),
        Legend::UpperLeft => Some(SeriesLabelPosition::UpperLeft),
        Legend::LowerLeft => Some(SeriesLabelPosition::LowerLeft),
        Legend::LowerRight => Some(SeriesLabelPosition::LowerRight),
        Legend::Hidden => None,
    }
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

/// Viridis-like colour for `t` in [0, 1] (linear between six of viridis' stops).
pub fn colormap(t: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 6] = [
        (68, 1, 84),
        (65, 68, 135),
        (42, 120, 142),
        (34, 168, 132),
        (122, 209, 81),
        (253, 231, 37),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (STOPS.len() - 1) as f64;
    let i = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - i as f64;
    let mix = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Cell edges (mapped coordinates) around increasing cell centres: midpoints, and half a
/// spacing beyond the ends (±0.5 for a single centre).
fn cell_edges(c: &[f64]) -> Vec<f64> {
    match c.len() {
        0 => Vec::new(),
        1 => vec![c[0] - 0.5, c[0] + 0.5],
        n => {
            let mut e = Vec::with_capacity(n + 1);
            e.push(c[0] - 0.5 * (c[1] - c[0]));
            e.extend(c.windows(2).map(|w| 0.5 * (w[0] + w[1])));
            e.push(c[n - 1] + 0.5 * (c[n - 1] - c[n - 2]));
            e
        }
    }
}

impl Heatmap {
    /// The outer edges of the cells in data units, `((x_lo, x_hi), (y_lo, y_hi))`, on the
    /// given scales (for an axis range that ends at the cells); None where a scale cannot show
    /// a centre.
    pub fn extent(&self, xs: Scale, ys: Scale) -> Option<((f64, f64), (f64, f64))> {
        let ends = |scale: Scale, c: &[f64]| -> Option<(f64, f64)> {
            let e = cell_edges(&mapped(scale, c)?);
            Some((scale.unmap(*e.first()?), scale.unmap(*e.last()?)))
        };
        Some((ends(xs, &self.x)?, ends(ys, &self.y)?))
    }
}

/// A heatmap's centres in mapped coordinates (None where the scale cannot show them).
fn mapped(scale: Scale, v: &[f64]) -> Option<Vec<f64>> {
    v.iter().map(|&x| scale.map(x)).collect()
}

/// The range of log10(z) over the positive cells.
pub(super) fn log_z_range(h: &Heatmap) -> Option<(f64, f64)> {
    let mut r = None;
    for v in h.z.iter().flatten().flatten() {
        if *v > 0.0 && v.is_finite() {
            extend(&mut r, v.log10());
        }
    }
    r.map(|(lo, hi): (f64, f64)| {
        if hi - lo < 1e-9 {
            (lo - 0.5, hi + 0.5)
        } else {
            (lo, hi)
        }
    })
}

/// Segments of the contour `log10 z = level` by marching squares on the grid of centres, in
/// mapped coordinates (linear interpolation of log10 z along each cell edge).
pub fn contour_segments(
    x: &[f64],
    y: &[f64],
    lz: &[Vec<Option<f64>>],
    level: f64,
) -> Vec<[Point; 2]> {
    let mut out = Vec::new();
    for j in 0..y.len().saturating_sub(1) {
        for i in 0..x.len().saturating_sub(1) {
            let (Some(a), Some(b), Some(c), Some(d)) =
                (lz[j][i], lz[j][i + 1], lz[j + 1][i + 1], lz[j + 1][i])
            else {
                continue;
            };
            // Corners counter-clockwise: (i, j), (i+1, j), (i+1, j+1), (i, j+1).
            let corners = [
                (x[i], y[j], a),
                (x[i + 1], y[j], b),
                (x[i + 1], y[j + 1], c),
                (x[i], y[j + 1], d),
            ];
            let mut pts = Vec::new();
            for k in 0..4 {
                let (p, q) = (corners[k], corners[(k + 1) % 4]);
                if (p.2 < level) != (q.2 < level) {
                    let t = (level - p.2) / (q.2 - p.2);
                    pts.push((p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1)));
                }
            }
            match pts.len() {
                2 => out.push([pts[0], pts[1]]),
                4 => {
                    // A saddle: pair the crossings by the centre's side.
                    let centre = 0.25 * (a + b + c + d);
                    if (centre < level) == (a < level) {
                        out.push([pts[0], pts[3]]);
                        out.push([pts[1], pts[2]]);
                    } else {
                        out.push([pts[0], pts[1]]);
                        out.push([pts[2], pts[3]]);
                    }
                }
                _ => {}
            }
        }
    }
    out
}

/// Draws a heatmap's cells and contour into the chart; returns the cells drawn.
fn draw_heatmap<DB: DrawingBackend>(
    ctx: &mut Ctx<'_, DB>,
    h: &Heatmap,
    (xs, ys): (Scale, Scale),
) -> Result<usize>
where
    DB::ErrorType: 'static,
{
    let (Some(mx), Some(my), Some((lo, hi))) = (mapped(xs, &h.x), mapped(ys, &h.y), log_z_range(h))
    else {
        return Err(Error::Plot(
            "a heatmap needs positive cell centres on log axes and a positive value".into(),
        ));
    };
    let (ex, ey) = (cell_edges(&mx), cell_edges(&my));
    let mut cells = Vec::new();
    for (j, row) in h.z.iter().enumerate() {
        for (i, v) in row.iter().enumerate() {
            if let Some(v) = v.filter(|v| *v > 0.0 && v.is_finite()) {
                let t = (v.log10() - lo) / (hi - lo);
                cells.push(Rectangle::new(
                    [(ex[i], ey[j]), (ex[i + 1], ey[j + 1])],
                    colormap(t).filled(),
                ));
            }
        }
    }
    let n = cells.len();
    ctx.draw_series(cells).map_err(plot_err)?;
    if let Some(level) = h.contour.filter(|l| *l > 0.0 && l.is_finite()) {
        let lz: Vec<Vec<Option<f64>>> =
            h.z.iter()
                .map(|r| {
                    r.iter()
                        .map(|v| v.filter(|v| *v > 0.0).map(f64::log10))
                        .collect()
                })
                .collect();
        let segs = contour_segments(&mx, &my, &lz, level.log10());
        let style = BLACK.stroke_width(2);
        let label = format!("{} = {level:e}", h.z_label);
        let mut first = true;
        for s in segs {
            let anno = ctx
                .draw_series(std::iter::once(PathElement::new(s.to_vec(), style)))
                .map_err(plot_err)?;
            if first {
                anno.label(label.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], style));
                first = false;
            }
        }
    }
    Ok(n)
}

/// The colour bar of a heatmap: log10 z on a vertical axis, labelled.
fn draw_colorbar<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, h: &Heatmap) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let Some((lo, hi)) = log_z_range(h) else {
        return Ok(());
    };
    let font = |size: u32| (FAMILY, size).into_font();
    let mut ctx = ChartBuilder::on(area)
        .margin_top(50)
        .margin_bottom(64)
        .margin_right(8)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(plot_err)?;
    let steps = 128;
    ctx.draw_series((0..steps).map(|k| {
        let (a, b) = (k as f64 / steps as f64, (k + 1) as f64 / steps as f64);
        Rectangle::new(
            [(0.0, lo + a * (hi - lo)), (1.0, lo + b * (hi - lo))],
            colormap(0.5 * (a + b)).filled(),
        )
    }))
    .map_err(plot_err)?;
    let fmt = |v: &f64| {
        if (v - v.round()).abs() < 1e-6 {
            superscript(v.round() as i64)
        } else {
            format!("{:.2e}", 10f64.powf(*v))
        }
    };
    let span = (hi - lo).max(1e-9);
    ctx.configure_mesh()
        .disable_x_mesh()
        .disable_y_mesh()
        .x_labels(0)
        .y_labels(if span >= 2.0 {
            (span.floor() as usize + 1).min(12)
        } else {
            4
        })
        .y_label_formatter(&fmt)
        .y_desc(&h.z_label)
        .label_style(font(14))
        .axis_desc_style(font(15))
        .draw()
        .map_err(plot_err)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contours_of_a_plane_lie_on_its_level_line() {
        // log z = x + 2y on a 5 × 4 grid: marching squares with linear interpolation along the
        // cell edges is exact for a linear field, so every segment end lies on x + 2y = 1.3.
        let x: Vec<f64> = (0..5).map(|i| i as f64 * 0.5).collect();
        let y: Vec<f64> = (0..4).map(|j| j as f64 * 0.3).collect();
        let lz: Vec<Vec<Option<f64>>> = y
            .iter()
            .map(|&yj| x.iter().map(|&xi| Some(xi + 2.0 * yj)).collect())
            .collect();
        let segs = contour_segments(&x, &y, &lz, 1.3);
        assert!(segs.len() >= 3, "{segs:?}");
        for s in &segs {
            for p in s {
                assert!((p.0 + 2.0 * p.1 - 1.3).abs() < 1e-12, "{p:?}");
            }
        }
        // A missing corner leaves its cells out; a level outside the data draws nothing.
        let mut holes = lz.clone();
        holes[0][0] = None;
        assert!(contour_segments(&x, &y, &holes, 0.1).is_empty());
        assert!(contour_segments(&x, &y, &lz, 99.0).is_empty());
        // Edges: midpoints, half a spacing beyond the ends.
        assert_eq!(cell_edges(&[0.0, 1.0, 3.0]), vec![-0.5, 0.5, 2.0, 4.0]);
        assert_eq!(cell_edges(&[2.0]), vec![1.5, 2.5]);
        // The colour map runs from viridis' dark violet to its yellow.
        assert_eq!(colormap(0.0), RGBColor(68, 1, 84));
        assert_eq!(colormap(1.0), RGBColor(253, 231, 37));
        assert_eq!(colormap(f64::NAN), RGBColor(68, 1, 84));
    }

    #[test]
    fn line_runs_break_at_unshowable_points_and_clip_at_the_axes() {
        let p = |x: f64, y: f64| Some((x, y));
        // A gap (None) splits the line; a segment leaving the box is cut at its edge and the
        // next one re-enters as a new run.
        let pts = [
            p(0.0, 0.0),
            p(1.0, 1.0),
            None,
            p(2.0, 1.0),
            p(3.0, 1.0),
            p(4.0, 3.0),
            p(5.0, 1.0),
        ];
        let runs = line_runs(&pts, (0.0, 5.0), (0.0, 2.0));
        assert_eq!(runs.len(), 3, "{runs:?}");
        assert_eq!(runs[0], vec![(0.0, 0.0), (1.0, 1.0)]);
        assert_eq!(runs[1][..2], [(2.0, 1.0), (3.0, 1.0)]);
        // 1 → 3 between x = 3 and 4 crosses y = 2 at x = 3.5.
        assert!((runs[1][2].0 - 3.5).abs() < 1e-12 && (runs[1][2].1 - 2.0).abs() < 1e-12);
        assert!((runs[2][0].0 - 4.5).abs() < 1e-12, "{:?}", runs[2]);
        assert_eq!(minor_ticks(0.0, 1.0).len(), 8);
    }
}
