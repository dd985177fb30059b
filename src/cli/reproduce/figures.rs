//! The figure builders of `reproduce` that the library's [`gfins::figures`] does not have:
//! Figures 2, 4, 5 (assembly), 6, 9 and 10.

use gfins::error::{Error, Result};
use gfins::figures::{self, Entry};
use gfins::plot::{self, colors, Chart, Figure, Legend, Series};
use gfins::propagation::NoiseBudget;
use gfins::psd::{AccelerometerModel, Psd};
use gfins::record::Record;
use gfins::simulate::SimulationReport;

/// Figure 5: the HF and LF trace figures side by side, panel by panel.
pub(super) fn fig5(
    hf: &Entry<'_, SimulationReport>,
    lf: &Entry<'_, SimulationReport>,
) -> Result<Figure> {
    let f5 = figures::trace_figure("", hf)?;
    let f5_lf = figures::trace_figure("", lf)?;
    let mut panels = Vec::new();
    for (mut a, mut b) in f5.panels.into_iter().zip(f5_lf.panels) {
        a.title = format!("HF: {}", a.title);
        b.title = format!("LF: {}", b.title);
        panels.push(a);
        panels.push(b);
    }
    Ok(Figure::grid(
        "Figure 5 analogue: estimated accelerations at rest (should be zero)",
        panels,
        2,
    ))
}

pub(super) fn single_adev(m: &AccelerometerModel, r: Record, taus: &[f64]) -> Result<Vec<f64>> {
    let band = m.band_limited(&r)?;
    // The deviation of the sensor's samples at the record's rate (the sampled kernel), as
    // `gfins adev` measures it and as predict reports the estimator's.
    let sampling = gfins::allan::Sampling::Samples {
        sample_rate_hz: r.sample_rate_hz(),
    };
    let psd = |f: f64| band.psd(f) * sampling.factor(f);
    gfins::allan::adev_from_psd(&psd, band.lowest_hz(), r.nyquist_hz(), taus)
}

pub(super) fn fig2(models: &[(&AccelerometerModel, &str, plot::Rgb, Record)]) -> Result<Figure> {
    let mut asd = Chart::asd("Single accelerometer ASD (models)", "m/s^2");
    let mut adev = Chart::adev("Single accelerometer Allan deviation", "m/s^2");
    for &(m, label, color, r) in models {
        let band = m.band_limited(&r)?;
        let (lo, hi) = (r.resolution_hz(), r.nyquist_hz());
        let f: Vec<f64> = (0..=200)
            .map(|i| lo * (hi / lo).powf(i as f64 / 200.0))
            .collect();
        asd.series.push(Series::line(
            label,
            f.clone(),
            f.iter().map(|&x| band.asd(x)).collect(),
            color,
        ));
        let taus = r.default_taus();
        adev.series.push(Series::line(
            label,
            taus.clone(),
            single_adev(m, r, &taus)?,
            color,
        ));
    }
    Ok(Figure::grid(
        "Figure 2 analogue: accelerometer noise models",
        vec![asd, adev],
        1,
    ))
}

pub(super) fn fig4(hf: &NoiseBudget, lf: &NoiseBudget, lf_stat: &NoiseBudget) -> Result<Figure> {
    let mut c = Chart::asd("Predicted linear-acceleration noise (x)", "m/s^2");
    for (b, label, color) in [(hf, "HF", colors::HF), (lf, "LF", colors::LF)] {
        c.series.push(Series::line(
            format!("{label} direct (Eq. 9, first term)"),
            b.frequency_hz.clone(),
            b.linear_acceleration_direct_asd.x.clone(),
            color,
        ));
        c.series.push(Series::dashed(
            format!("{label} leakage, finite record"),
            b.frequency_hz.clone(),
            b.linear_acceleration_leakage_asd.x.clone(),
            color,
        ));
    }
    c.series.push(Series::dashed(
        "LF leakage, stationary 1/T cut (paper's Fig. 4)",
        lf_stat.frequency_hz.clone(),
        lf_stat.linear_acceleration_leakage_asd.x.clone(),
        colors::PREDICTION,
    ));
    c.legend = Legend::LowerLeft;
    let mut f = Figure::grid(
        "Figure 4 analogue: direct noise and angular-velocity leakage",
        vec![c],
        1,
    );
    f.height_px = 640;
    Ok(f)
}

pub(super) type SimPair<'a> = (&'a SimulationReport, &'a NoiseBudget, &'a str, plot::Rgb);

pub(super) fn fig6(sims: &[SimPair<'_>]) -> Result<Figure> {
    let mut lin = Chart::asd("Linear acceleration (x)", "m/s^2");
    let mut ang = Chart::asd("Angular acceleration (x)", "rad/s^2");
    lin.legend = Legend::LowerLeft;
    ang.legend = Legend::LowerLeft;
    for &(s, p, label, color) in sims {
        lin.series.push(Series::line(
            format!("{label} cube, simulated"),
            s.frequency_hz.clone(),
            s.linear_acceleration_asd.x.clone(),
            color,
        ));
        lin.series.push(Series::dashed(
            format!("{label} single accelerometer"),
            p.frequency_hz.clone(),
            p.accelerometer_asd.clone(),
            color,
        ));
        lin.series.push(Series::dashed(
            format!("{label} cube, predicted"),
            p.frequency_hz.clone(),
            p.linear_acceleration_asd.x.clone(),
            colors::PREDICTION,
        ));
        ang.series.push(Series::line(
            format!("{label} cube, simulated"),
            s.frequency_hz.clone(),
            s.angular_acceleration_asd.x.clone(),
            color,
        ));
        ang.series.push(Series::dashed(
            format!("{label} cube, predicted"),
            p.frequency_hz.clone(),
            p.angular_acceleration_asd.x.clone(),
            colors::PREDICTION,
        ));
    }
    Ok(Figure::grid(
        "Figure 6 analogue: simulated spectra (solid), predictions (ocher dashed)",
        vec![lin, ang],
        1,
    ))
}

pub(super) fn fig9(sims: &[SimPair<'_>]) -> Result<Figure> {
    let mut pos = Chart::uncertainty("Position", "95 % |x error|", "m").with_reference(1.0, "1 m");
    let mut ori = Chart::uncertainty("Orientation", "95 % |x error|", "rad")
        .with_reference(2.0 * std::f64::consts::PI, "2π rad");
    for &(s, p, label, color) in sims {
        pos.series.push(Series::line(
            format!("{label} simulated"),
            s.time_s.clone(),
            s.position_error_p95_m.x.clone(),
            color,
        ));
        pos.series.push(Series::dashed(
            format!("{label} predicted, leakage included"),
            p.time_s.clone(),
            p.position_error_p95_m.x.clone(),
            colors::PREDICTION,
        ));
        pos.series.push(Series::dashed(
            format!("{label} predicted, direct (Gaussian) part"),
            p.time_s.clone(),
            p.position_error_direct_p95_m.x.clone(),
            color,
        ));
        ori.series.push(Series::line(
            format!("{label} simulated"),
            s.time_s.clone(),
            s.orientation_error_p95_rad.x.clone(),
            color,
        ));
        ori.series.push(Series::dashed(
            format!("{label} predicted"),
            p.time_s.clone(),
            p.orientation_error_p95_rad.x.clone(),
            color,
        ));
    }
    Ok(Figure::grid(
        "Figure 9 analogue: 95 % uncertainty against time",
        vec![pos, ori],
        1,
    ))
}

pub(super) fn fig10(
    s: &SimulationReport,
    p: &NoiseBudget,
    motion: &gfins::motion::Motion,
) -> Result<Figure> {
    let names = ["x", "y", "z"];
    let tr = s
        .traces
        .first()
        .ok_or_else(|| Error::Plot("no trace kept".into()))?;
    let t = &s.trace_time_s;
    let keep: Vec<usize> = (0..t.len()).filter(|&i| t[i] <= 150.0).collect();
    let tt: Vec<f64> = keep.iter().map(|&i| t[i]).collect();
    let mut ang = Chart::time_series(
        "Recovered angular acceleration (first 150 s)",
        "angular acceleration",
        "rad/s^2",
    );
    let mut lin = Chart::time_series(
        "Recovered linear acceleration (applied: none)",
        "linear acceleration",
        "m/s^2",
    );
    let mut asd = Chart::asd(
        "Linear acceleration ASD: simulated (solid), predicted (dashed)",
        "m/s^2",
    );
    ang.legend = Legend::LowerLeft;
    lin.legend = Legend::UpperLeft;
    asd.legend = Legend::LowerLeft;
    for (a, name) in names.iter().enumerate() {
        let c = colors::AXES[a];
        let v = tr.angular_acceleration_rad_s2.get(a);
        ang.series.push(Series::line(
            *name,
            tt.clone(),
            keep.iter().map(|&i| v[i]).collect(),
            c,
        ));
        ang.series.push(Series::dashed(
            "",
            tt.clone(),
            tt.iter()
                .map(|&x| motion.angular_acceleration(x)[a])
                .collect(),
            colors::PREDICTION,
        ));
        lin.series.push(Series::line(
            *name,
            t.clone(),
            tr.linear_acceleration_m_s2.get(a).clone(),
            c,
        ));
        asd.series.push(Series::line(
            format!("{} simulated", name),
            s.frequency_hz.clone(),
            s.linear_acceleration_asd.get(a).clone(),
            c,
        ));
        asd.series.push(Series::dashed(
            format!("{} predicted", name),
            p.frequency_hz.clone(),
            p.linear_acceleration_asd.get(a).clone(),
            c,
        ));
    }
    if let Some(first) = ang.series.get_mut(1) {
        first.label = "injected (Eqs. 12-14)".into();
    }
    asd.x_range = Some((1e-3, 0.5));
    let mut f = Figure::grid(
        "Figure 10 analogue: LF GF-INS with the paper's angular accelerations",
        vec![ang, lin, asd],
        2,
    );
    f.height_px = 1170;
    Ok(f)
}

/// Figure 12 (beyond the paper): the paper's cube against the decoupled 12-sensor designs
/// (tensor estimator), LF, at rest and under the paper's motion (Figure 10's inputs):
/// linear-acceleration ASD (x) and Allan deviation (x). `rest` and `moving` hold
/// (label, colour, budget) in the same order.
pub(super) fn fig12(
    rest: &[(&str, plot::Rgb, NoiseBudget)],
    moving: &[(&str, plot::Rgb, NoiseBudget)],
) -> Result<Figure> {
    let mut panels = Vec::new();
    for (cases, when) in [(rest, "at rest"), (moving, "under the paper's motion")] {
        let mut asd = Chart::asd(format!("Linear acceleration ASD (x), {when}"), "m/s^2");
        let mut adev = Chart::adev(
            format!("Linear acceleration Allan deviation (x), {when}"),
            "m/s^2",
        );
        asd.legend = Legend::LowerLeft;
        adev.legend = Legend::UpperLeft;
        for (label, color, b) in cases {
            asd.series.push(Series::line(
                *label,
                b.frequency_hz.clone(),
                b.linear_acceleration_asd.x.clone(),
                *color,
            ));
            adev.series.push(Series::line(
                *label,
                b.tau_s.clone(),
                b.linear_acceleration_adev.x.clone(),
                *color,
            ));
        }
        panels.push(asd);
        panels.push(adev);
    }
    // Rows: ASD at rest, ADEV at rest; ASD moving, ADEV moving.
    Ok(Figure::grid(
        "Beyond the paper: cube (integrating) against tetra12 and face12 (tensor estimator), LF",
        panels,
        2,
    ))
}
