//! Ready-made figures from the outputs of `predict` and `simulate` (and from their saved JSON):
//! noise budgets, analytic-versus-simulated comparisons, error histograms, time traces and the
//! Figure 11 style comparison with conventional IMUs and gyros.
//!
//! Every builder reads the JSON form of the outputs (`serde_json::Value`), so `gfins plot json`
//! draws a saved file exactly as the live commands do. The x axis (`x`) of the cube's
//! statistically identical axes is drawn unless a figure says otherwise.

use serde_json::Value;

use crate::error::{Error, Result};
use crate::io::Device;
use crate::plot::{colors, Chart, Figure, Legend, Rgb, Series};
use crate::psd::Quantity;

/// A labelled, coloured data set.
#[derive(Debug, Clone)]
pub struct Entry<'a> {
    /// Legend label (e.g. "HF GF-INS").
    pub label: String,
    /// Colour of its series.
    pub color: Rgb,
    /// The JSON form of a `predict` or `simulate` output.
    pub value: &'a Value,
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

/// The value at a dotted path (`linear_acceleration_asd.x`).
fn at<'v>(v: &'v Value, path: &str) -> Option<&'v Value> {
    path.split('.').try_fold(v, |v, k| v.get(k))
}

/// A numeric array at `path`; JSON `null` (a NaN or infinity on output) reads as NaN.
///
/// # Errors
/// [`Error::Parse`] naming the path when it is missing or not an array of numbers.
pub fn array(v: &Value, path: &str) -> Result<Vec<f64>> {
    let a = at(v, path)
        .and_then(Value::as_array)
        .ok_or_else(|| Error::parse(path, "missing, or not an array"))?;
    a.iter()
        .map(|x| match x {
            Value::Null => Ok(f64::NAN),
            x => x
                .as_f64()
                .ok_or_else(|| Error::parse(path, format!("not a number: {x}"))),
        })
        .collect()
}

/// A number at `path` (`null` → `None`).
pub fn number(v: &Value, path: &str) -> Option<f64> {
    at(v, path).and_then(Value::as_f64)
}

/// What kind of output a JSON value is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutputKind {
    /// `gfins predict`.
    Predict,
    /// `gfins simulate`.
    Simulate,
    /// `gfins adev`.
    Adev,
    /// `gfins psd`.
    Psd,
}

/// Recognises a saved output by its keys.
///
/// # Errors
/// [`Error::Parse`] when it is none of the four.
pub fn output_kind(v: &Value) -> Result<OutputKind> {
    let has = |k: &str| v.get(k).is_some();
    if has("linear_acceleration_direct_asd") {
        Ok(OutputKind::Predict)
    } else if has("runs") && has("position_error_p95_m") {
        Ok(OutputKind::Simulate)
    } else if has("adev") && has("tau_s") {
        Ok(OutputKind::Adev)
    } else if has("psd") && has("frequency_hz") {
        Ok(OutputKind::Psd)
    } else {
        Err(Error::parse(
            "json",
            "not a gfins predict, simulate, adev or psd JSON output (use --format json)",
        ))
    }
}

fn line(e: &Entry<'_>, suffix: &str, x: &str, y: &str) -> Result<Series> {
    Ok(Series::line(
        format!("{}{suffix}", e.label),
        array(e.value, x)?,
        array(e.value, y)?,
        e.color,
    ))
}

/// The six panels of a noise budget for one or more `predict` outputs: linear-acceleration
/// ASD (total solid, leakage dashed; the single accelerometer in grey for one model), angular
/// acceleration ASD, linear-acceleration and angular-velocity Allan deviations, and the 95 %
/// position and orientation bounds with the paper's 1 m and 2π rad references.
///
/// # Errors
/// [`Error::Parse`] naming a missing field.
pub fn budget_figure(title: &str, entries: &[Entry<'_>]) -> Result<Figure> {
    let mut lin = Chart::asd("Linear acceleration noise (x)", "m/s^2");
    let mut ang = Chart::asd("Angular acceleration noise (x)", "rad/s^2");
    let mut lin_adev = Chart::adev("Linear acceleration Allan deviation (x)", "m/s^2");
    let mut w_adev = Chart::adev("Angular velocity Allan deviation (x)", "rad/s");
    let mut pos = Chart::uncertainty("Position error bound (x)", "95 % |error|", "m");
    let mut ori = Chart::uncertainty("Orientation error bound (x)", "95 % |error|", "rad");
    w_adev.legend = Legend::UpperLeft;
    for e in entries {
        let f = array(e.value, "frequency_hz")?;
        if entries.len() == 1 {
            lin.series.push(Series::line(
                "single accelerometer",
                f.clone(),
                array(e.value, "accelerometer_asd")?,
                colors::REFERENCE,
            ));
        }
        lin.series
            .push(line(e, "", "frequency_hz", "linear_acceleration_asd.x")?);
        lin.series.push(Series::dashed(
            format!("{} leakage", e.label),
            f.clone(),
            array(e.value, "linear_acceleration_leakage_asd.x")?,
            e.color,
        ));
        if at(e.value, "linear_acceleration_motion_asd").is_some_and(|v| !v.is_null()) {
            lin.series.push(Series::markers(
                format!("{} motion", e.label),
                f.clone(),
                array(e.value, "linear_acceleration_motion_asd.x")?,
                e.color,
            ));
        }
        ang.series
            .push(line(e, "", "frequency_hz", "angular_acceleration_asd.x")?);
        lin_adev
            .series
            .push(line(e, "", "tau_s", "linear_acceleration_adev.x")?);
        w_adev
            .series
            .push(line(e, "", "tau_s", "angular_velocity_adev.x")?);
        pos.series
            .push(line(e, "", "time_s", "position_error_p95_m.x")?);
        ori.series
            .push(line(e, "", "time_s", "orientation_error_p95_rad.x")?);
    }
    let pos = pos.with_reference(1.0, "1 m");
    let ori = ori.with_reference(2.0 * std::f64::consts::PI, "2π rad");
    Ok(Figure::grid(
        title,
        vec![lin, ang, lin_adev, w_adev, pos, ori],
        2,
    ))
}

/// Simulated (solid) against predicted (dashed, ocher) for one model: linear- and
/// angular-acceleration ASDs, the two Allan deviations and the 95 % bounds. `prediction` may
/// be `None` (simulation only).
///
/// # Errors
/// [`Error::Parse`] naming a missing field.
pub fn simulation_figure(
    title: &str,
    sim: &Entry<'_>,
    prediction: Option<&Value>,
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
    let keys = [
        ("frequency_hz", "linear_acceleration_asd.x"),
        ("frequency_hz", "angular_acceleration_asd.x"),
        ("tau_s", "linear_acceleration_adev.x"),
        ("tau_s", "angular_velocity_adev.x"),
        ("time_s", "position_error_p95_m.x"),
        ("time_s", "orientation_error_p95_rad.x"),
    ];
    let runs = number(sim.value, "runs").unwrap_or(0.0);
    for (c, (x, y)) in panels.iter_mut().zip(keys) {
        c.series.push(Series::line(
            format!("{} simulated ({runs} runs)", sim.label),
            array(sim.value, x)?,
            array(sim.value, y)?,
            sim.color,
        ));
        if let Some(p) = prediction {
            c.series.push(Series::dashed(
                format!("{} predicted", sim.label),
                array(p, x)?,
                array(p, y)?,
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

fn histogram_from(v: &Value) -> Result<crate::stats::FittedHistogram> {
    let num =
        |k: &str| number(v, k).ok_or_else(|| Error::parse(format!("histograms.{k}"), "missing"));
    let edges = array(v, "edges")?;
    let density = array(v, "density")?;
    if edges.len() < 2 || edges.len() != density.len() + 1 {
        return Err(Error::parse(
            "histograms.edges",
            format!(
                "{} edges for {} bins: need one more edge than bins",
                edges.len(),
                density.len()
            ),
        ));
    }
    Ok(crate::stats::FittedHistogram {
        edges,
        density,
        gaussian_mean: num("gaussian_mean")?,
        gaussian_sigma: num("gaussian_sigma")?,
        cauchy_location: num("cauchy_location")?,
        cauchy_scale: num("cauchy_scale")?,
        gaussian_ks: num("gaussian_ks")?,
        cauchy_ks: num("cauchy_ks")?,
        better_fit: if v.get("better_fit").and_then(Value::as_str) == Some("cauchy") {
            "cauchy"
        } else {
            "gaussian"
        },
    })
}

/// The position (top row) and orientation (bottom row) error distributions of a `simulate`
/// output at each histogram time, with Gaussian and Cauchy fits (the paper's Figures 7–8).
///
/// # Errors
/// [`Error::Parse`] naming a missing field, or when there are no histograms.
pub fn histogram_figure(title: &str, sim: &Value) -> Result<Figure> {
    let hs = sim
        .get("histograms")
        .and_then(Value::as_array)
        .filter(|h| !h.is_empty())
        .ok_or_else(|| Error::parse("histograms", "missing or empty"))?;
    let mut top = Vec::new();
    let mut bottom = Vec::new();
    for h in hs {
        let t = number(h, "time_s").unwrap_or(f64::NAN);
        let p = histogram_from(
            h.get("position_error_m")
                .and_then(|a| a.get("x"))
                .ok_or_else(|| Error::parse("histograms.position_error_m.x", "missing"))?,
        )?;
        let o = histogram_from(
            h.get("orientation_error_rad")
                .and_then(|a| a.get("x"))
                .ok_or_else(|| Error::parse("histograms.orientation_error_rad.x", "missing"))?,
        )?;
        top.push(Chart::histogram(
            format!("Position, t = {t:.0} s"),
            "x error",
            "m",
            &p,
        ));
        bottom.push(Chart::histogram(
            format!("Orientation, t = {t:.0} s"),
            "x error",
            "rad",
            &o,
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
pub fn trace_figure(title: &str, sim: &Entry<'_>) -> Result<Figure> {
    let t = array(sim.value, "trace_time_s")
        .map_err(|_| Error::parse("traces", "none in this output: simulate with traces"))?;
    let traces = sim
        .value
        .get("traces")
        .and_then(Value::as_array)
        .ok_or_else(|| Error::parse("traces", "missing"))?;
    let mut lin = Chart::time_series("Linear acceleration (x)", "estimated", "m/s^2");
    let mut ang = Chart::time_series("Angular acceleration (x)", "estimated", "rad/s^2");
    lin.legend = Legend::UpperLeft;
    ang.legend = Legend::UpperLeft;
    for (i, tr) in traces.iter().enumerate() {
        let label = if i == 0 {
            format!("{} ({} realizations)", sim.label, traces.len())
        } else {
            String::new()
        };
        lin.series.push(Series::line(
            label.clone(),
            t.clone(),
            array(tr, "linear_acceleration_m_s2.x")?,
            sim.color,
        ));
        ang.series.push(Series::line(
            label,
            t.clone(),
            array(tr, "angular_acceleration_rad_s2.x")?,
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
/// [`Error::Parse`] naming a missing field.
pub fn compare_figure(
    title: &str,
    entries: &[Entry<'_>],
    devices: &[(Device, Rgb)],
) -> Result<Figure> {
    let mut lin = Chart::adev("Linear acceleration", "m/s^2");
    let mut ang = Chart::adev("Angular velocity", "rad/s");
    ang.legend = Legend::UpperLeft;
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for e in entries {
        let tau = array(e.value, "tau_s")?;
        for &t in &tau {
            lo = lo.min(t);
            hi = hi.max(t);
        }
        lin.series
            .push(line(e, " GF-INS", "tau_s", "linear_acceleration_adev.x")?);
        ang.series
            .push(line(e, " GF-INS", "tau_s", "angular_velocity_adev.x")?);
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

/// One chart of a saved `adev` or `psd` output.
///
/// # Errors
/// [`Error::Parse`] naming a missing field.
pub fn measured_figure(title: &str, v: &Value, kind: OutputKind) -> Result<Figure> {
    let file = at(v, "inputs.file")
        .and_then(Value::as_str)
        .unwrap_or("data")
        .to_string();
    let chart = match kind {
        OutputKind::Adev => Chart::adev(title, "unit").with(Series::line(
            file,
            array(v, "tau_s")?,
            array(v, "adev")?,
            colors::CYCLE[0],
        )),
        _ => Chart::asd(title, "unit").with(Series::line(
            file,
            array(v, "frequency_hz")?,
            array(v, "asd")?,
            colors::CYCLE[0],
        )),
    };
    Ok(Figure::single(chart))
}
