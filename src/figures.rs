//! Ready-made figures from the outputs of `predict` and `simulate` (and from their saved JSON):
//! noise budgets, analytic-versus-simulated comparisons, error histograms, time traces and the
//! Figure 11 style comparison with conventional IMUs and gyros.
//!
//! Every builder takes the typed outputs ([`NoiseBudget`], [`SimulationReport`], ...); `gfins
//! plot json` reads a saved file back into them ([`crate::output::read_output`]), so a chart of a
//! saved file and of a live run are drawn by the same code, and a renamed field is a compile
//! error here. The x axis of the cube's statistically identical axes is drawn unless a figure
//! says otherwise.

use crate::error::{Error, Result};
use crate::input::Device;
use crate::output::report::{AdevReport, PsdReport};
use crate::plot::{colors, Chart, Figure, Legend, Rgb, Series};
use crate::propagation::NoiseBudget;
use crate::psd::Quantity;
use crate::simulate::SimulationReport;

/// A labelled, coloured output.
#[derive(Debug, Clone)]
pub struct Entry<'a, T> {
    /// Legend label (e.g. "HF GF-INS").
    pub label: String,
    /// Colour of its series.
    pub color: Rgb,
    /// The output drawn.
    pub output: &'a T,
}

/// The conventional colour of a bundled model's name (`hf`, `lf`, `lf-thermal`), else one of
/// [`colors::CYCLE`] by `index`.
pub fn model_color(name: &str, index: usize) -> Rgb {
    match file_stem(name) {
        "hf" => colors::HF,
        "lf" => colors::LF,
        "lf-thermal" => colors::LF_THERMAL,
        _ => colors::CYCLE[index % colors::CYCLE.len()],
    }
}

/// `models/lf.toml` → `lf`; a bare name is itself.
fn file_stem(name: &str) -> &str {
    std::path::Path::new(name)
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or(name)
}

fn line<T>(e: &Entry<'_, T>, suffix: &str, x: &[f64], y: &[f64]) -> Series {
    Series::line(
        format!("{}{suffix}", e.label),
        x.to_vec(),
        y.to_vec(),
        e.color,
    )
}

/// Abscissae and ordinates of a line.
pub type Points = (Vec<f64>, Vec<f64>);

/// `(x, y)` cut at `limit` (the linear analysis' domain): the points up to it, and those from
/// the last one inside on (`None` when every point is inside).
pub fn domain_split(x: &[f64], y: &[f64], limit: Option<f64>) -> (Points, Option<Points>) {
    let n = limit.map_or(x.len(), |l| x.partition_point(|&t| t <= l));
    if n >= x.len() {
        return ((x.to_vec(), y.to_vec()), None);
    }
    let from = n.saturating_sub(1);
    (
        (x[..n].to_vec(), y[..n].to_vec()),
        Some((x[from..].to_vec(), y[from..].to_vec())),
    )
}

/// The label of the part of a bound beyond the linear analysis' domain.
pub const BEYOND_DOMAIN: &str = "beyond the linear analysis' domain";

/// A bound's line in `chart`, drawn by `style` (`Series::line`, `dashed`, ...) up to `limit`
/// in `color`, and from there in grey under one [`BEYOND_DOMAIN`] legend entry per chart.
pub fn push_with_domain(
    chart: &mut Chart,
    style: fn(String, Vec<f64>, Vec<f64>, Rgb) -> Series,
    label: String,
    (x, y): (&[f64], &[f64]),
    limit: Option<f64>,
    color: Rgb,
) {
    let ((xi, yi), beyond) = domain_split(x, y, limit);
    chart.series.push(style(label, xi, yi, color));
    if let Some((xb, yb)) = beyond {
        let shown = chart.series.iter().any(|s| s.label == BEYOND_DOMAIN);
        let label = if shown { "" } else { BEYOND_DOMAIN };
        chart
            .series
            .push(style(label.into(), xb, yb, colors::REFERENCE));
    }
}

/// The domain limits of a budget's bound panels: the position's x by its own, the
/// orientation by the tilt axes' (`None` without gravity).
pub fn domain_limits(b: &NoiseBudget) -> (Option<f64>, Option<f64>) {
    match &b.linear_analysis_valid_until_s {
        Some(d) => (d.x, [d.x, d.y].into_iter().flatten().reduce(f64::min)),
        None => (None, None),
    }
}

/// The six panels of a noise budget for one or more `predict` outputs: linear-acceleration
/// ASD (total solid, leakage dashed, motion up-conversion as markers; the single accelerometer
/// in grey for one model), angular acceleration ASD, linear-acceleration and angular-velocity
/// Allan deviations (with dashed the 68 % interval one record would show), and the 95 %
/// position and orientation bounds with the paper's 1 m and 2π rad references.
///
/// # Errors
/// [`Error::Parse`] when there is no budget to draw.
pub fn budget_figure(title: &str, entries: &[Entry<'_, NoiseBudget>]) -> Result<Figure> {
    if entries.is_empty() {
        return Err(Error::parse("budget", "no prediction to draw"));
    }
    let mut lin = Chart::asd("Linear acceleration noise (x)", "m/s^2");
    let mut ang = Chart::asd("Angular acceleration noise (x)", "rad/s^2");
    let mut lin_adev = Chart::adev("Linear acceleration Allan deviation (x)", "m/s^2");
    let mut w_adev = Chart::adev("Angular velocity Allan deviation (x)", "rad/s");
    let mut pos = Chart::uncertainty("Position error bound (x)", "95 % |error|", "m");
    let mut ori = Chart::uncertainty("Orientation error bound (x)", "95 % |error|", "rad");
    w_adev.legend = Legend::UpperLeft;
    for e in entries {
        let b = e.output;
        let f = &b.frequency_hz;
        if entries.len() == 1 {
            lin.series.push(Series::line(
                "single accelerometer",
                f.clone(),
                b.accelerometer_asd.clone(),
                colors::REFERENCE,
            ));
            // Its components (thermal, read-out, ...), dashed, when there is more than one.
            if b.accelerometer_components.len() > 1 {
                for (i, c) in b.accelerometer_components.iter().enumerate() {
                    lin.series.push(Series::dashed(
                        format!("accelerometer: {}", c.name),
                        f.clone(),
                        c.asd.clone(),
                        colors::CYCLE[(i + 3) % colors::CYCLE.len()],
                    ));
                }
            }
        }
        lin.series
            .push(line(e, "", f, &b.linear_acceleration_asd.x));
        lin.series.push(Series::dashed(
            format!("{} leakage", e.label),
            f.clone(),
            b.linear_acceleration_leakage_asd.x.clone(),
            e.color,
        ));
        if let Some(m) = &b.linear_acceleration_motion_asd {
            lin.series.push(Series::markers(
                format!("{} motion", e.label),
                f.clone(),
                m.x.clone(),
                e.color,
            ));
        }
        ang.series
            .push(line(e, "", f, &b.angular_acceleration_asd.x));
        lin_adev
            .series
            .push(line(e, "", &b.tau_s, &b.linear_acceleration_adev.x));
        w_adev
            .series
            .push(line(e, "", &b.tau_s, &b.angular_velocity_adev.x));
        // The 68 % interval one record of this length would show (dashed, no legend entry).
        if let Some(iv) = &b.adev_intervals {
            for (chart, lo, hi) in [
                (
                    &mut lin_adev,
                    &iv.linear_acceleration_adev_lo.x,
                    &iv.linear_acceleration_adev_hi.x,
                ),
                (
                    &mut w_adev,
                    &iv.angular_velocity_adev_lo.x,
                    &iv.angular_velocity_adev_hi.x,
                ),
            ] {
                for v in [lo, hi] {
                    chart
                        .series
                        .push(Series::dashed("", b.tau_s.clone(), v.clone(), e.color));
                }
            }
        }
        // On Earth, the part past the linear analysis' domain in grey.
        let (lim_x, lim_o) = domain_limits(b);
        for (chart, y, lim) in [
            (&mut pos, &b.position_error_p95_m.x, lim_x),
            (&mut ori, &b.orientation_error_p95_rad.x, lim_o),
        ] {
            push_with_domain(
                chart,
                Series::line,
                e.label.to_string(),
                (&b.time_s, y),
                lim,
                e.color,
            );
        }
    }
    let pos = pos.with_reference(1.0, "1 m");
    let ori = ori.with_reference(2.0 * std::f64::consts::PI, "2π rad");
    Ok(Figure::grid(
        title,
        vec![lin, ang, lin_adev, w_adev, pos, ori],
        2,
    ))
}

/// The budget-plot convention for one prediction's contributors ([`NoiseBudget::contributions`]):
/// the total in black, each contributor alone in colour (a leakage cross term, which can be
/// negative, as its magnitude, dashed), the legend ordered by size (each contributor's
/// largest value on the panel): the linear-acceleration and angular-velocity ASDs (x axis),
/// their Allan deviations and the 95 % position and orientation bounds.
///
/// # Errors
/// [`Error::Parse`] naming `budget` when the prediction has no contributions (a saved output
/// of an older gfins).
pub fn contributions_figure(title: &str, b: &NoiseBudget) -> Result<Figure> {
    use crate::propagation::{Axes, Contribution, ContributionKind};
    if b.contributions.is_empty() {
        return Err(Error::parse(
            "budget",
            "the prediction has no contributions (saved by an older gfins: predict again)",
        ));
    }
    type Get = fn(&Contribution) -> &Option<Axes<Vec<f64>>>;
    /// A panel: the chart, x, the total on x, each contributor's values, whether they are
    /// squares (PSDs, Allan variances).
    type Panel<'a> = (Chart, &'a [f64], &'a [f64], Get, bool);
    let panels: [Panel<'_>; 6] = [
        (
            Chart::asd("Linear acceleration noise (x)", "m/s^2"),
            &b.frequency_hz,
            &b.linear_acceleration_asd.x,
            |c| &c.linear_acceleration_psd,
            true,
        ),
        (
            Chart::asd("Angular velocity noise (x)", "rad/s"),
            &b.frequency_hz,
            &b.angular_velocity_asd.x,
            |c| &c.angular_velocity_psd,
            true,
        ),
        (
            Chart::adev("Linear acceleration Allan deviation (x)", "m/s^2"),
            &b.tau_s,
            &b.linear_acceleration_adev.x,
            |c| &c.linear_acceleration_avar,
            true,
        ),
        (
            Chart::adev("Angular velocity Allan deviation (x)", "rad/s"),
            &b.tau_s,
            &b.angular_velocity_adev.x,
            |c| &c.angular_velocity_avar,
            true,
        ),
        (
            Chart::uncertainty("Position error bound (x)", "95 % |error|", "m"),
            &b.time_s,
            &b.position_error_p95_m.x,
            |c| &c.position_error_p95_m,
            false,
        ),
        (
            Chart::uncertainty("Orientation error bound (x)", "95 % |error|", "rad"),
            &b.time_s,
            &b.orientation_error_p95_rad.x,
            |c| &c.orientation_error_p95_rad,
            false,
        ),
    ];
    // One colour per contributor across the panels.
    // (Black is the total's.)
    let color_of = |i: usize| colors::CYCLE[1 + i % (colors::CYCLE.len() - 1)];
    let mut charts = Vec::new();
    for (mut chart, x, total, get, squares) in panels {
        chart.legend = Legend::UpperLeft;
        chart.series.push(Series::line(
            "total",
            x.to_vec(),
            total.to_vec(),
            Rgb(0, 0, 0),
        ));
        let mut parts: Vec<(f64, Series)> = b
            .contributions
            .iter()
            .enumerate()
            .filter_map(|(i, c)| {
                let v = get(c).as_ref()?;
                let y: Vec<f64> =
                    v.x.iter()
                        .map(|&v| if squares { v.abs().sqrt() } else { v })
                        .collect();
                let size = y.iter().copied().fold(0.0f64, f64::max);
                if size <= 0.0 {
                    return None;
                }
                let series = if c.kind == ContributionKind::LeakageCross {
                    Series::dashed(format!("|{}|", c.name), x.to_vec(), y, color_of(i))
                } else {
                    Series::line(c.name.clone(), x.to_vec(), y, color_of(i))
                };
                Some((size, series))
            })
            .collect();
        parts.sort_by(|a, b| b.0.total_cmp(&a.0));
        chart.series.extend(parts.into_iter().map(|p| p.1));
        // The total again on top, without a legend entry.
        chart
            .series
            .push(Series::line("", x.to_vec(), total.to_vec(), Rgb(0, 0, 0)));
        charts.push(chart);
    }
    Ok(Figure::grid(title, charts, 2))
}

/// The (x, y) pairs of the six validation panels (x axis), in panel order: linear and
/// angular acceleration ASDs, linear-acceleration and angular-velocity Allan deviations,
/// 95 % position and orientation bounds.
trait ValidationPanels {
    fn panels(&self) -> [(&[f64], &[f64]); 6];
}

impl ValidationPanels for SimulationReport {
    fn panels(&self) -> [(&[f64], &[f64]); 6] {
        [
            (&self.frequency_hz, &self.linear_acceleration_asd.x),
            (&self.frequency_hz, &self.angular_acceleration_asd.x),
            (&self.tau_s, &self.linear_acceleration_adev.x),
            (&self.tau_s, &self.angular_velocity_adev.x),
            (&self.time_s, &self.position_error_p95_m.x),
            (&self.time_s, &self.orientation_error_p95_rad.x),
        ]
    }
}

impl ValidationPanels for NoiseBudget {
    fn panels(&self) -> [(&[f64], &[f64]); 6] {
        [
            (&self.frequency_hz, &self.linear_acceleration_asd.x),
            (&self.frequency_hz, &self.angular_acceleration_asd.x),
            (&self.tau_s, &self.linear_acceleration_adev.x),
            (&self.tau_s, &self.angular_velocity_adev.x),
            (&self.time_s, &self.position_error_p95_m.x),
            (&self.time_s, &self.orientation_error_p95_rad.x),
        ]
    }
}

/// Simulated (solid) against predicted (dashed, ocher) for one model: linear- and
/// angular-acceleration ASDs, the two Allan deviations and the 95 % bounds. `prediction` may
/// be `None` (simulation only).
///
/// # Errors
/// None today; the `Result` is kept for builders that validate their inputs.
pub fn simulation_figure(
    title: &str,
    sim: &Entry<'_, SimulationReport>,
    prediction: Option<&NoiseBudget>,
) -> Result<Figure> {
    let mut panels = vec![
        Chart::asd("Linear acceleration noise (x)", "m/s^2"),
        Chart::asd("Angular acceleration noise (x)", "rad/s^2"),
        Chart::adev("Linear acceleration Allan deviation (x)", "m/s^2"),
        Chart::adev("Angular velocity Allan deviation (x)", "rad/s"),
        Chart::uncertainty("Position error (x)", "95 % |error|", "m"),
        Chart::uncertainty("Orientation error (x)", "95 % |error|", "rad"),
    ];
    panels[3].legend = Legend::UpperLeft;
    let s = sim.output;
    let simulated = s.panels();
    let predicted = prediction.map(|p| p.panels());
    for (i, c) in panels.iter_mut().enumerate() {
        let (x, y) = simulated[i];
        c.series.push(Series::line(
            format!("{} simulated ({} runs)", sim.label, s.runs),
            x.to_vec(),
            y.to_vec(),
            sim.color,
        ));
        if let Some(p) = &predicted {
            let (x, y) = p[i];
            c.series.push(Series::dashed(
                format!("{} predicted", sim.label),
                x.to_vec(),
                y.to_vec(),
                colors::PREDICTION,
            ));
        }
    }
    panels[4].reference_lines.push(crate::plot::ReferenceLine {
        y: 1.0,
        label: "1 m".into(),
    });
    panels[5].reference_lines.push(crate::plot::ReferenceLine {
        y: 2.0 * std::f64::consts::PI,
        label: "2π rad".into(),
    });
    Ok(Figure::grid(title, panels, 2))
}

/// A histogram read back from a file must have one more edge than bins.
fn check_histogram(h: &crate::stats::FittedHistogram, field: String) -> Result<()> {
    if h.edges.len() < 2 || h.edges.len() != h.density.len() + 1 {
        return Err(Error::parse(
            format!("{field}.edges"),
            format!(
                "{} edges for {} bins: need one more edge than bins",
                h.edges.len(),
                h.density.len()
            ),
        ));
    }
    Ok(())
}

/// The position (top row) and orientation (bottom row) error distributions of a `simulate`
/// output at each histogram time, with Gaussian and Cauchy fits (the paper's Figures 7–8).
///
/// # Errors
/// [`Error::Parse`] when there are no histograms, or one has edges that do not fit its bins.
pub fn histogram_figure(title: &str, sim: &SimulationReport) -> Result<Figure> {
    if sim.histograms.is_empty() {
        return Err(Error::parse("histograms", "missing or empty"));
    }
    let mut top = Vec::new();
    let mut bottom = Vec::new();
    for (i, h) in sim.histograms.iter().enumerate() {
        let (p, o) = (&h.position_error_m.x, &h.orientation_error_rad.x);
        check_histogram(p, format!("histograms[{i}].position_error_m.x"))?;
        check_histogram(o, format!("histograms[{i}].orientation_error_rad.x"))?;
        let t = h.time_s;
        top.push(Chart::histogram(
            format!("Position, t = {t:.0} s"),
            "x error",
            "m",
            p,
        ));
        bottom.push(Chart::histogram(
            format!("Orientation, t = {t:.0} s"),
            "x error",
            "rad",
            o,
        ));
    }
    let columns = top.len();
    top.extend(bottom);
    let mut f = Figure::grid(title, top, columns);
    f.width_px = 600 * columns as u32;
    f.height_px = 2 * 460 + 50;
    Ok(f)
}

/// Time traces of a `simulate` output made with `trace_runs > 0`: estimated linear (top) and
/// angular (bottom) acceleration of every kept realization, x axis (the paper's Figure 5).
///
/// # Errors
/// [`Error::Parse`] when the output holds no traces.
pub fn trace_figure(title: &str, sim: &Entry<'_, SimulationReport>) -> Result<Figure> {
    let s = sim.output;
    if s.traces.is_empty() || s.trace_time_s.is_empty() {
        return Err(Error::parse(
            "traces",
            "none in this output: simulate with traces",
        ));
    }
    let t = &s.trace_time_s;
    let mut lin = Chart::time_series("Linear acceleration (x)", "estimated", "m/s^2");
    let mut ang = Chart::time_series("Angular acceleration (x)", "estimated", "rad/s^2");
    lin.legend = Legend::UpperLeft;
    ang.legend = Legend::UpperLeft;
    for (i, tr) in s.traces.iter().enumerate() {
        let label = if i == 0 {
            format!("{} ({} realizations)", sim.label, s.traces.len())
        } else {
            String::new()
        };
        lin.series.push(Series::line(
            label.clone(),
            t.clone(),
            tr.linear_acceleration_m_s2.x.clone(),
            sim.color,
        ));
        ang.series.push(Series::line(
            label,
            t.clone(),
            tr.angular_acceleration_rad_s2.x.clone(),
            sim.color,
        ));
    }
    Ok(Figure::grid(title, vec![lin, ang], 1))
}

/// Figure 11: Allan deviations of GF-INS linear acceleration (top) and angular velocity
/// (bottom) from `predict` outputs, against the accelerometers and gyros of `devices`
/// (IEEE 952 closed forms, dashed) over the same averaging times.
///
/// # Errors
/// [`Error::Parse`] naming `tau_s` when the outputs hold no range of averaging times.
pub fn compare_figure(
    title: &str,
    entries: &[Entry<'_, NoiseBudget>],
    devices: &[(Device, Rgb)],
) -> Result<Figure> {
    let mut lin = Chart::adev("Linear acceleration", "m/s^2");
    let mut ang = Chart::adev("Angular velocity", "rad/s");
    ang.legend = Legend::UpperLeft;
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for e in entries {
        let b = e.output;
        for &t in &b.tau_s {
            lo = lo.min(t);
            hi = hi.max(t);
        }
        lin.series
            .push(line(e, " GF-INS", &b.tau_s, &b.linear_acceleration_adev.x));
        ang.series
            .push(line(e, " GF-INS", &b.tau_s, &b.angular_velocity_adev.x));
    }
    if !(lo.is_finite() && hi > lo) {
        return Err(Error::parse("tau_s", "no averaging times to compare over"));
    }
    let n = 60;
    let taus: Vec<f64> = (0..=n)
        .map(|i| lo * (hi / lo).powf(i as f64 / n as f64))
        .collect();
    for (d, color) in devices {
        for (q, chart) in [
            (Quantity::LinearAcceleration, &mut lin),
            (Quantity::AngularVelocity, &mut ang),
        ] {
            if let Some(m) = d.terms(q) {
                chart.series.push(Series::dashed(
                    d.name.clone(),
                    taus.clone(),
                    taus.iter().map(|&t| m.adev(t)).collect(),
                    *color,
                ));
            }
        }
    }
    Ok(Figure::grid(title, vec![lin, ang], 1))
}

/// The conventional colour of a bundled device (`adis16490` magenta, `astrix-ns` green), else
/// one of the cycle.
pub fn device_color(name: &str, index: usize) -> Rgb {
    match file_stem(name) {
        "adis16490" => colors::MEMS,
        "astrix-ns" => colors::FOG,
        _ => colors::CYCLE[(index + 3) % colors::CYCLE.len()],
    }
}

/// One chart of an `adev` output.
pub fn adev_figure(title: &str, r: &AdevReport) -> Figure {
    Figure::single(Chart::adev(title, "unit").with(Series::line(
        r.inputs.file.clone(),
        r.tau_s.clone(),
        r.adev.clone(),
        colors::CYCLE[0],
    )))
}

/// One chart of a `psd` output (its ASD).
pub fn psd_figure(title: &str, r: &PsdReport) -> Figure {
    Figure::single(Chart::asd(title, "unit").with(Series::line(
        r.inputs.file.clone(),
        r.frequency_hz.clone(),
        r.asd.clone(),
        colors::CYCLE[0],
    )))
}

/// `gfins tolerance`: the 95 % systematic errors over the draws (first order solid, exact
/// geometry dashed) against the noise's 95 % bounds (grey), for position and orientation on
/// the x and z axes.
pub fn tolerance_figure(title: &str, r: &crate::tolerance::ToleranceReport) -> Figure {
    let t = &r.time_s;
    let panel = |name: &str, unit: &str, first: &[f64], exact: &[f64], noise: &[f64]| {
        Chart::uncertainty(name, "95 % |error|", unit)
            .with(Series::line(
                "systematic, first order",
                t.clone(),
                first.to_vec(),
                colors::CYCLE[0],
            ))
            .with(Series::dashed(
                "systematic, exact geometry",
                t.clone(),
                exact.to_vec(),
                colors::CYCLE[1],
            ))
            .with(Series::line(
                "noise",
                t.clone(),
                noise.to_vec(),
                colors::REFERENCE,
            ))
    };
    Figure::grid(
        title,
        vec![
            panel(
                "Position error (x)",
                "m",
                &r.position_error_m.p95.x,
                &r.position_error_exact_p95_m.x,
                &r.noise_position_error_p95_m.x,
            ),
            panel(
                "Position error (z)",
                "m",
                &r.position_error_m.p95.z,
                &r.position_error_exact_p95_m.z,
                &r.noise_position_error_p95_m.z,
            ),
            panel(
                "Orientation error (x)",
                "rad",
                &r.orientation_error_rad.p95.x,
                &r.orientation_error_exact_p95_rad.x,
                &r.noise_orientation_error_p95_rad.x,
            ),
            panel(
                "Orientation error (z)",
                "rad",
                &r.orientation_error_rad.p95.z,
                &r.orientation_error_exact_p95_rad.z,
                &r.noise_orientation_error_p95_rad.z,
            ),
        ],
        2,
    )
}

#[cfg(test)]
mod domain_tests {
    use super::*;

    #[test]
    fn a_bound_is_cut_at_the_domain_and_the_parts_meet() {
        let x = [1.0, 2.0, 3.0, 4.0];
        let y = [10.0, 20.0, 30.0, 40.0];
        let ((xi, yi), beyond) = domain_split(&x, &y, Some(2.5));
        assert_eq!((xi, yi), (vec![1.0, 2.0], vec![10.0, 20.0]));
        // The part beyond starts at the last point inside, so the two lines meet.
        assert_eq!(beyond, Some((vec![2.0, 3.0, 4.0], vec![20.0, 30.0, 40.0])));
        assert!(domain_split(&x, &y, None).1.is_none());
        assert!(domain_split(&x, &y, Some(4.0)).1.is_none());
        // Beyond from the first output time: nothing inside.
        let ((xi, _), b) = domain_split(&x, &y, Some(0.5));
        assert!(xi.is_empty() && b.is_some_and(|(xb, _)| xb.len() == 4));
    }
}
