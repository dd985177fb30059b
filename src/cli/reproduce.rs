//! `gfins reproduce`: the paper's figures regenerated from the bundled models, and a report
//! comparing every number the paper states with ours.
//!
//! Inputs: `models/hf.toml`, `models/lf.toml`, `models/lf-thermal.toml` (cube, ℓ = 0.25 m,
//! each model's own record), `models/motion-paper.toml` (Eqs. 12–14) and the comparison devices
//! `models/adis16490.toml`, `models/astrix-ns.toml`. Three Monte Carlo runs (HF and LF at rest,
//! LF with the paper's motion) of `runs` realizations each, seeds `seed`, `seed + 1`,
//! `seed + 2`. Outputs in the directory: one PNG per figure, `validation-hf.png` and
//! `validation-lf.png` (analytic versus simulated), and `report.md`.

use std::path::{Path, PathBuf};

use gfins::error::{Error, Result};
use gfins::figures::{self, Entry};
use gfins::io::{load_device, load_model, Device};
use gfins::plot::{self, colors, Chart, Figure, Legend, Series};
use gfins::propagation::{crossing_time_s, predict, LeakageModel, NoiseBudget, Settings};
use gfins::psd::{AccelerometerModel, Psd};
use gfins::record::Record;
use gfins::simulate::{simulate, SimulationReport, SimulationSettings};
use gfins::SensorArray;

/// What to reproduce.
#[derive(Debug, Clone)]
pub struct ReproduceSettings {
    /// Output directory (created if missing).
    pub out_dir: PathBuf,
    /// Realizations per Monte Carlo run (the paper: 1000).
    pub runs: usize,
    /// Seed of the first Monte Carlo run.
    pub seed: u64,
}

/// One row of the report: a number the paper states, ours, and why they differ.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportRow {
    /// What is compared.
    pub quantity: String,
    /// Where the paper states it.
    pub source: &'static str,
    /// The paper's value as it writes it.
    pub paper_text: String,
    /// The paper's value as a number.
    pub paper: f64,
    /// Ours (NaN when not reached within the record).
    pub ours: f64,
    /// Unit of both.
    pub unit: &'static str,
    /// Why they differ (or agree).
    pub note: String,
}

impl ReportRow {
    /// ours / paper.
    pub fn ratio(&self) -> f64 {
        self.ours / self.paper
    }
}

/// What was written.
#[derive(Debug, Clone)]
pub struct ReproduceOutput {
    /// Figure files, in order.
    pub figures: Vec<PathBuf>,
    /// The report.
    pub report: PathBuf,
}

fn model(name: &str) -> Result<AccelerometerModel> {
    load_model(Path::new(name))
}

fn at1(tau: &[f64], v: &[f64], t: f64) -> f64 {
    tau.iter()
        .position(|&x| (x - t).abs() < 1e-9 * t)
        .map_or(f64::NAN, |i| v[i])
}

/// τ where `a` and `b` cross (log-log interpolation), in increasing τ.
fn crossings(tau: &[f64], a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut out = Vec::new();
    for i in 1..tau.len() {
        let d0 = (a[i - 1] / b[i - 1]).ln();
        let d1 = (a[i] / b[i]).ln();
        if d0.is_finite() && d1.is_finite() && d0.signum() != d1.signum() {
            let s = d0 / (d0 - d1);
            out.push((tau[i - 1].ln() + s * (tau[i].ln() - tau[i - 1].ln())).exp());
        }
    }
    out
}

/// Least-squares log-log slope of `y(t)` for `t` in `[t0, t1]`.
fn loglog_slope(t: &[f64], y: &[f64], t0: f64, t1: f64) -> f64 {
    let pts: Vec<(f64, f64)> = t
        .iter()
        .zip(y)
        .filter(|(&t, &y)| t >= t0 && t <= t1 && t > 0.0 && y > 0.0)
        .map(|(&t, &y)| (t.ln(), y.ln()))
        .collect();
    let n = pts.len() as f64;
    if n < 3.0 {
        return f64::NAN;
    }
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    sxy / sxx
}

/// First histogram time at which at least two of the three position axes fit a Cauchy
/// distribution better (KS distance) than a Gaussian; NaN when none does.
fn cauchy_onset_s(sim: &SimulationReport) -> f64 {
    sim.histograms
        .iter()
        .find(|h| {
            [
                &h.position_error_m.x,
                &h.position_error_m.y,
                &h.position_error_m.z,
            ]
            .iter()
            .filter(|f| f.better_fit == gfins::stats::Fit::Cauchy)
            .count()
                >= 2
        })
        .map_or(f64::NAN, |h| h.time_s)
}

fn mean_axes(a: &gfins::propagation::Axes<Option<f64>>) -> f64 {
    let v: Vec<f64> = [a.x, a.y, a.z].into_iter().flatten().collect();
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

/// Runs everything; `progress` gets one line per step.
///
/// # Errors
/// [`Error::InvalidParameter`] for `runs` = 0; I/O errors of the output directory; errors of
/// the engine and simulator (none expected on the bundled inputs).
pub fn reproduce(s: &ReproduceSettings, progress: &dyn Fn(&str)) -> Result<ReproduceOutput> {
    if s.runs == 0 {
        return Err(Error::invalid("--runs", "need at least 1 realization"));
    }
    std::fs::create_dir_all(&s.out_dir).map_err(|source| Error::Io {
        path: s.out_dir.clone(),
        source,
    })?;
    let steps = 14;
    let mut step = 0;
    let mut say = |m: &str| {
        step += 1;
        progress(&format!("[{step}/{steps}] {m}"));
    };
    let cube = SensorArray::cube(0.25)?;
    let (hf, lf, lft) = (model("hf")?, model("lf")?, model("lf-thermal")?);
    let rec = |m: &AccelerometerModel| m.record().expect("bundled models have a [record]");
    let (hf_rec, lf_rec) = (rec(&hf), rec(&lf));
    let adis = load_device(Path::new("adis16490"))?;
    let astrix = load_device(Path::new("astrix-ns"))?;
    let motion = gfins::io::parse_motion(
        include_str!("../../models/motion-paper.toml"),
        "models/motion-paper.toml",
    )?;

    say("predicting HF, LF, LF thermal limit (finite record) and LF (stationary leakage)");
    let run_predict = |m: &AccelerometerModel, r: Record, leak: LeakageModel| {
        let mut st = Settings::new(r);
        st.leakage = leak;
        predict(m, &cube, &st)
    };
    let p_hf = run_predict(&hf, hf_rec, LeakageModel::FiniteRecord)?;
    let p_lf = run_predict(&lf, lf_rec, LeakageModel::FiniteRecord)?;
    let p_lf_stat = run_predict(&lf, lf_rec, LeakageModel::Stationary)?;
    let p_lft = run_predict(&lft, rec(&lft), LeakageModel::FiniteRecord)?;
    let mut motion_settings = Settings::new(lf_rec);
    motion_settings.motion = Some(motion.clone());
    let p_lf_motion = predict(&lf, &cube, &motion_settings)?;

    let mut figs = Vec::new();
    let mut save = |name: &str, fig: &Figure| -> Result<()> {
        let p = s.out_dir.join(name);
        plot::save(fig, &p)?;
        figs.push(p);
        Ok(())
    };

    say("Figure 2: single-accelerometer noise");
    save(
        "fig02-accelerometers.png",
        &fig2(&[
            (&hf, "HF", colors::HF, hf_rec),
            (&lf, "LF", colors::LF, lf_rec),
            (&lft, "LF thermal limit", colors::LF_THERMAL, rec(&lft)),
        ])?,
    )?;

    say("Figure 4: predicted linear-acceleration noise and leakage");
    save("fig04-leakage.png", &fig4(&p_hf, &p_lf, &p_lf_stat)?)?;

    let sim = |m: &AccelerometerModel, r: Record, seed: u64, hist: Vec<f64>, mo: Option<_>| {
        let mut st = SimulationSettings::new(r);
        st.runs = s.runs;
        st.seed = seed;
        st.histogram_times_s = Some(hist);
        // Figure 5: 20 realizations, decimated; Figure 10: one, every sample (its first
        // 150 s are drawn).
        st.trace_runs = if mo.is_some() { 1 } else { 20.min(s.runs) };
        st.trace_points = if mo.is_some() {
            r.samples() as usize
        } else {
            1500
        };
        st.motion = mo;
        simulate(m, &cube, &st, &|_| {})
    };
    say(&format!(
        "simulating HF at rest ({} runs, seed {})",
        s.runs, s.seed
    ));
    let hf_end = hf_rec.duration_s() - 1.0 / hf_rec.sample_rate_hz();
    let s_hf = sim(
        &hf,
        hf_rec,
        s.seed,
        vec![50.0, 100.0, 200.0, 300.0, 400.0, hf_end],
        None,
    )?;
    say(&format!(
        "simulating LF at rest ({} runs, seed {})",
        s.runs,
        s.seed + 1
    ));
    let lf_end = lf_rec.duration_s() - 1.0 / lf_rec.sample_rate_hz();
    let s_lf = sim(
        &lf,
        lf_rec,
        s.seed + 1,
        vec![500.0, 1000.0, 2000.0, 4000.0, 6000.0, lf_end],
        None,
    )?;
    say(&format!(
        "simulating LF with the paper's motion ({} runs, seed {})",
        s.runs,
        s.seed + 2
    ));
    let s_lf_motion = sim(&lf, lf_rec, s.seed + 2, vec![lf_end], Some(motion.clone()))?;

    let e_hf = Entry {
        label: "HF".into(),
        color: colors::HF,
        output: &s_hf,
    };
    let e_lf = Entry {
        label: "LF".into(),
        color: colors::LF,
        output: &s_lf,
    };

    say("Figure 5: time-domain errors of 20 realizations");
    let mut f5 = figures::trace_figure("", &e_hf)?;
    let f5_lf = figures::trace_figure("", &e_lf)?;
    let mut panels = Vec::new();
    for (a, b) in f5.panels.drain(..).zip(f5_lf.panels) {
        let mut a = a;
        let mut b = b;
        a.title = format!("HF: {}", a.title);
        b.title = format!("LF: {}", b.title);
        panels.push(a);
        panels.push(b);
    }
    save(
        "fig05-time-domain.png",
        &Figure::grid(
            "Figure 5 analogue: estimated accelerations at rest (should be zero)",
            panels,
            2,
        ),
    )?;

    say("Figure 6: simulated spectra against the prediction");
    save(
        "fig06-spectra.png",
        &fig6(&[
            (&s_hf, &p_hf, "HF", colors::HF),
            (&s_lf, &p_lf, "LF", colors::LF),
        ])?,
    )?;

    say("Figures 7-8: position and orientation error distributions");
    save(
        "fig07-histograms-hf.png",
        &figures::histogram_figure(
            "Figure 7 analogue: HF position (top) and orientation (bottom) errors",
            &s_hf,
        )?,
    )?;
    save(
        "fig08-histograms-lf.png",
        &figures::histogram_figure(
            "Figure 8 analogue: LF position (top) and orientation (bottom) errors",
            &s_lf,
        )?,
    )?;

    say("Figure 9: 95 % position and orientation bounds");
    save(
        "fig09-uncertainty.png",
        &fig9(&[
            (&s_hf, &p_hf, "HF", colors::HF),
            (&s_lf, &p_lf, "LF", colors::LF),
        ])?,
    )?;

    say("Figure 10: motion-induced up-conversion");
    save(
        "fig10-motion.png",
        &fig10(&s_lf_motion, &p_lf_motion, &motion)?,
    )?;

    say("Figure 11: comparison with a MEMS IMU and a fibre-optic gyro");
    let entries = [
        Entry {
            label: "HF".into(),
            color: colors::HF,
            output: &p_hf,
        },
        Entry {
            label: "LF".into(),
            color: colors::LF,
            output: &p_lf,
        },
        Entry {
            label: "LF thermal limit".into(),
            color: colors::LF_THERMAL,
            output: &p_lft,
        },
    ];
    save(
        "fig11-comparison.png",
        &figures::compare_figure(
            "Figure 11 analogue: Allan deviations against conventional sensors",
            &entries,
            &[(adis.clone(), colors::MEMS), (astrix.clone(), colors::FOG)],
        )?,
    )?;

    say("validation charts: analytic against simulated");
    save(
        "validation-hf.png",
        &figures::simulation_figure("HF: simulated against predicted", &e_hf, Some(&p_hf))?,
    )?;
    save(
        "validation-lf.png",
        &figures::simulation_figure("LF: simulated against predicted", &e_lf, Some(&p_lf))?,
    )?;

    say("report");
    let rows = rows(&Numbers {
        p_hf: &p_hf,
        p_lf: &p_lf,
        p_lf_stat: &p_lf_stat,
        p_lft: &p_lft,
        s_hf: &s_hf,
        s_lf: &s_lf,
        s_lf_motion: &s_lf_motion,
        lf: &lf,
        lft: &lft,
        adis: &adis,
        astrix: &astrix,
    });
    let report = s.out_dir.join("report.md");
    let text = report_markdown(s, &rows, &figs);
    gfins::io::write_atomic(&report, text.as_bytes())?;
    Ok(ReproduceOutput {
        figures: figs,
        report,
    })
}

fn single_adev(m: &AccelerometerModel, r: Record, taus: &[f64]) -> Result<Vec<f64>> {
    let band = m.band_limited(&r)?;
    gfins::allan::adev_from_psd(&|f| band.psd(f), band.lowest_hz(), r.nyquist_hz(), taus)
}

fn fig2(models: &[(&AccelerometerModel, &str, plot::Rgb, Record)]) -> Result<Figure> {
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

fn fig4(hf: &NoiseBudget, lf: &NoiseBudget, lf_stat: &NoiseBudget) -> Result<Figure> {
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

type SimPair<'a> = (&'a SimulationReport, &'a NoiseBudget, &'a str, plot::Rgb);

fn fig6(sims: &[SimPair<'_>]) -> Result<Figure> {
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

fn fig9(sims: &[SimPair<'_>]) -> Result<Figure> {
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
            format!("{label} predicted (Gaussian part)"),
            p.time_s.clone(),
            p.position_error_p95_m.x.clone(),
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

fn fig10(s: &SimulationReport, p: &NoiseBudget, motion: &gfins::motion::Motion) -> Result<Figure> {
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

struct Numbers<'a> {
    p_hf: &'a NoiseBudget,
    p_lf: &'a NoiseBudget,
    p_lf_stat: &'a NoiseBudget,
    p_lft: &'a NoiseBudget,
    s_hf: &'a SimulationReport,
    s_lf: &'a SimulationReport,
    s_lf_motion: &'a SimulationReport,
    lf: &'a AccelerometerModel,
    lft: &'a AccelerometerModel,
    adis: &'a Device,
    astrix: &'a Device,
}

/// Frequency of the largest simulated linear-acceleration ASD bin of `axis` within ±25 % of
/// `f0`.
fn peak_near(s: &SimulationReport, axis: usize, f0: f64) -> f64 {
    let v = s.linear_acceleration_asd.get(axis);
    s.frequency_hz
        .iter()
        .zip(v)
        .filter(|(&f, _)| f > 0.75 * f0 && f < 1.25 * f0)
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map_or(f64::NAN, |(&f, _)| f)
}

fn rows(n: &Numbers<'_>) -> Vec<ReportRow> {
    let mut r = Vec::new();
    let row = |quantity: &str,
               source: &'static str,
               paper_text: &str,
               paper: f64,
               ours: f64,
               unit: &'static str,
               note: &str| ReportRow {
        quantity: quantity.into(),
        source,
        paper_text: paper_text.into(),
        paper,
        ours,
        unit,
        note: note.into(),
    };
    let gain = n.p_hf.inputs.gain_matrix[3][3];
    r.push(row("Angular-acceleration PSD gain S_Ω̇/S_n at ℓ = 0.25 m", "Eq. 6", "1/(8ℓ²) = 2", 2.0, gain, "1",
        "Eq. 6 as printed is 4× too small: each angular row of Eq. 4 sums four sensors weighted 1/(2√2ℓ), so the gain is 4/(8ℓ²) = 1/(2ℓ²). Ours is computed from the estimator's pseudo-inverse and matches Eq. 9's second term."));
    let adev1 = |b: &NoiseBudget, lin: bool| {
        if lin {
            at1(&b.tau_s, &b.linear_acceleration_adev.x, 1.0)
        } else {
            at1(&b.tau_s, &b.angular_velocity_adev.x, 1.0)
        }
    };
    let cal = "The measured curves of Figure 2 are not public; the bundled single-power-law model was calibrated to these two numbers, so agreement is by construction.";
    r.push(row(
        "HF linear-acceleration ADEV at τ = 1 s",
        "Sec. 5, Fig. 11",
        "~1e-5",
        1e-5,
        adev1(n.p_hf, true),
        "m/s²",
        cal,
    ));
    r.push(row("HF angular-velocity ADEV at τ = 1 s", "Sec. 5, Fig. 11", "~5e-4", 5e-4, adev1(n.p_hf, false), "rad/s",
        "Calibrated as above; no single power law reaches the paper's ratio of 50 between the two deviations (at most ≈40, near PSD exponent −2.4), so one of the pair is off by ~15 %."));
    r.push(row(
        "LF linear-acceleration ADEV at τ = 1 s",
        "Sec. 5, Fig. 11",
        "~1e-7",
        1e-7,
        adev1(n.p_lf, true),
        "m/s²",
        cal,
    ));
    r.push(row(
        "LF angular-velocity ADEV at τ = 1 s",
        "Sec. 5, Fig. 11",
        "~1e-5",
        1e-5,
        adev1(n.p_lf, false),
        "rad/s",
        cal,
    ));
    let asd1 = |m: &AccelerometerModel| {
        m.band_limited(&Record::new(10.0, 100.0).expect("valid"))
            .map_or(f64::NAN, |b| b.asd(1.0))
    };
    r.push(row(
        "LF model ASD / thermal-limit ASD at 1 Hz",
        "Sec. 2",
        "1000",
        1000.0,
        asd1(n.lf) / asd1(n.lft),
        "1",
        "By construction: the LF model is 5e-8/f against the thermal 5e-11/√f.",
    ));
    let th =
        single_adev(n.lft, n.lft.record().expect("record"), &[100.0]).map_or(f64::NAN, |v| v[0]);
    r.push(row("Thermal-limit single-accelerometer ADEV (flat), at τ = 100 s", "Sec. 5", "≃5e-11", 5e-11, th, "m/s²",
        "A 1/f PSD h/f has the flat Allan variance 2 ln2·h: √(2 ln 2)·5e-11 = 5.9e-11; the paper rounds it. (At τ = 1 s the fs/2 = 0.5 Hz band edge of the 1 Hz record lowers it to 5.4e-11.)"));
    let tl = (
        at1(&n.p_lft.tau_s, &n.p_lft.linear_acceleration_adev.x, 1000.0),
        at1(&n.p_lft.tau_s, &n.p_lft.linear_acceleration_adev.x, 1.0),
    );
    r.push(row("Thermal-limit GF-INS linear ADEV, σ(1000 s)/σ(1 s)", "Sec. 5, Fig. 11 (flat blue trace)", "1 (flat, no leakage)", 1.0, tl.0 / tl.1, "1",
        "Leakage is negligible at the thermal limit; the deviation stays flat (the 1/T lowest frequency bends it slightly at τ approaching T/4)."));
    r.push(row("LF leakage crossover (finite record, default)", "Sec. 3.1, Fig. 4", "~6 mHz", 6e-3, mean_axes(&n.p_lf.leakage_crossover_hz), "Hz",
        "Our default treats the angular-velocity error as integrated from zero over the finite record (the exact expected Hann periodogram); docs/theory.md shows that the paper's hard 1/T cut underestimates the simulated leakage ~10× near 5/T. The crossover lies below the paper's because our calibrated single power law is not Figure 2's measured curve."));
    r.push(row("LF leakage crossover (stationary, 1/T cut)", "Sec. 3.1, Fig. 4", "~6 mHz", 6e-3, mean_axes(&n.p_lf_stat.leakage_crossover_hz), "Hz",
        "The paper's own treatment (Eqs. 9–10, hard cut at 1/T): lower still, as expected; both depend on the unpublished low-frequency shape of the LF curve."));
    let cross = |s: &SimulationReport, level: f64, pos: bool| {
        let v = if pos {
            &s.position_error_p95_m.x
        } else {
            &s.orientation_error_p95_rad.x
        };
        crossing_time_s(&s.time_s, v, level).unwrap_or(f64::NAN)
    };
    let two_pi = 2.0 * std::f64::consts::PI;
    let shape = "Position and orientation grow with the integrated low-frequency noise, which a single power law fixed by the 1 s deviations cannot carry (Figure 2's curves flatten or steepen differently below 0.1 Hz); this is where the models, not the method, differ from the paper.";
    r.push(row(
        "HF: 95 % position error reaches 1 m (simulated)",
        "Sec. 4.1, Fig. 9",
        "~100 s",
        100.0,
        cross(n.s_hf, 1.0, true),
        "s",
        shape,
    ));
    r.push(row("HF: 95 % position error reaches 1 m (engine, Gaussian part)", "Sec. 4.1, Fig. 9", "~100 s", 100.0, n.p_hf.position_error_p95_reaches_1m_s.x.unwrap_or(f64::NAN), "s",
        "The engine's analytic bound covers the direct (Gaussian) term only; where leakage matters the simulation is the reference."));
    r.push(row(
        "HF: 95 % orientation error reaches 2π rad (simulated)",
        "Sec. 4.1, Fig. 9",
        "~200 s",
        200.0,
        cross(n.s_hf, two_pi, false),
        "s",
        shape,
    ));
    r.push(row(
        "LF: 95 % position error reaches 1 m (simulated)",
        "Sec. 4.1, Fig. 9",
        "~1000 s",
        1000.0,
        cross(n.s_lf, 1.0, true),
        "s",
        shape,
    ));
    r.push(row(
        "LF: 95 % position error reaches 1 m (engine, Gaussian part)",
        "Sec. 4.1, Fig. 9",
        "~1000 s",
        1000.0,
        n.p_lf.position_error_p95_reaches_1m_s.x.unwrap_or(f64::NAN),
        "s",
        "As for HF: Gaussian part only.",
    ));
    r.push(row(
        "LF: 95 % orientation error reaches 2π rad (simulated)",
        "Sec. 4.1, Fig. 9",
        "~2000 s",
        2000.0,
        cross(n.s_lf, two_pi, false),
        "s",
        shape,
    ));
    let slope_after = |s: &SimulationReport| {
        let t1 = cross(s, 1.0, true);
        loglog_slope(
            &s.time_s,
            &s.position_error_p95_m.x,
            t1,
            s.inputs.settings.record.duration_s(),
        )
    };
    r.push(row("HF: position-error growth exponent after 1 m", "Sec. 4.1", "t⁵", 5.0, slope_after(n.s_hf), "1",
        "Log-log slope of the simulated 95 % bound from the 1 m crossing to the end of the record; the exponent follows the low-frequency slope of the noise model."));
    r.push(row(
        "LF: position-error growth exponent after 1 m",
        "Sec. 4.1",
        "t⁴",
        4.0,
        slope_after(n.s_lf),
        "1",
        "As for HF: the slope follows the model's low-frequency exponent, not the paper's measured curve.",
    ));
    r.push(row("HF: position distribution turns Cauchy-like", "Sec. 4.1, Fig. 7", "t > 500 s", 500.0, cauchy_onset_s(n.s_hf), "s",
        "First histogram time (of 50, 100, 200, 300, 400, 500 s) at which two of three axes fit a Cauchy better than a Gaussian (KS distance). Leakage, hence the heavy tail, sets in earlier with our HF model."));
    r.push(row("LF: position distribution turns Cauchy-like", "Sec. 4.1, Fig. 8", "~2000 s", 2000.0, cauchy_onset_s(n.s_lf), "s",
        "First of 500, 1000, 2000, 4000, 6000, 10000 s; a coarse grid, so the ratio is within a factor of the grid step."));
    let pk = |axis: usize, f0: f64| peak_near(n.s_lf_motion, axis, f0);
    let peak_note = "Frequency of the highest simulated linear-acceleration ASD bin within ±25 % of the line (bins 0.1 mHz apart); the engine predicts the same lines (Eq. 18 generalised to a convolution).";
    r.push(row(
        "Fig. 10: x-axis line (20 mHz)",
        "Sec. 4.2, Fig. 10",
        "20 mHz",
        0.02,
        pk(0, 0.02),
        "Hz",
        peak_note,
    ));
    r.push(row(
        "Fig. 10: y-axis line at 10 mHz",
        "Sec. 4.2, Fig. 10",
        "10 mHz",
        0.01,
        pk(1, 0.01),
        "Hz",
        peak_note,
    ));
    r.push(row(
        "Fig. 10: y-axis line at 20 mHz",
        "Sec. 4.2, Fig. 10",
        "20 mHz",
        0.02,
        pk(1, 0.02),
        "Hz",
        peak_note,
    ));
    r.push(row(
        "Fig. 10: z-axis line (10 mHz)",
        "Sec. 4.2, Fig. 10",
        "10 mHz",
        0.01,
        pk(2, 0.01),
        "Hz",
        peak_note,
    ));
    // Figure 11 statements.
    let dev_adev = |d: &Device, q, taus: &[f64]| -> Vec<f64> {
        d.terms(q).map_or(vec![f64::NAN; taus.len()], |m| {
            taus.iter().map(|&t| m.adev(t)).collect()
        })
    };
    use gfins::psd::Quantity::{AngularVelocity, LinearAcceleration};
    let mems_note = "τ where the GF-INS linear-acceleration ADEV crosses the ADIS16490 accelerometer's (IEEE 952 terms from its data sheet; rate random walk not stated, so the MEMS curve stays flat at long τ).";
    let hf_mems = dev_adev(n.adis, LinearAcceleration, &n.p_hf.tau_s);
    let hf_better = better_interval(&n.p_hf.tau_s, &n.p_hf.linear_acceleration_adev.x, &hf_mems);
    r.push(row("HF beats the MEMS accelerometer from", "Sec. 5, Fig. 11", "a few 10 ms (~0.03 s)", 0.03, hf_better.0, "s",
        &format!("{mems_note} Our HF model has no high-frequency floor, so it is better already at the shortest τ of the record (1/fs = 0.01 s); the paper's measured curve flattens above ~10 Hz.")));
    r.push(row(
        "HF beats the MEMS accelerometer up to",
        "Sec. 5, Fig. 11",
        "a few s (~3 s)",
        3.0,
        hf_better.1,
        "s",
        mems_note,
    ));
    let lf_x = crossings(
        &n.p_lf.tau_s,
        &n.p_lf.linear_acceleration_adev.x,
        &dev_adev(n.adis, LinearAcceleration, &n.p_lf.tau_s),
    );
    r.push(row(
        "LF beats the MEMS accelerometer up to",
        "Sec. 5, Fig. 11",
        "hundreds of s (~300 s)",
        300.0,
        lf_x.last().copied().unwrap_or(f64::NAN),
        "s",
        mems_note,
    ));
    let th_x = crossings(
        &n.p_lft.tau_s,
        &n.p_lft.angular_velocity_adev.x,
        &dev_adev(n.astrix, AngularVelocity, &n.p_lft.tau_s),
    );
    r.push(row("Thermal-limit GF-INS angular velocity comparable to the FOG up to", "Sec. 5, Fig. 11", "~1000 s", 1000.0, th_x.last().copied().unwrap_or(f64::NAN), "s",
        "τ where the thermal-limit GF-INS angular-velocity ADEV rises through the Astrix gyro's. The Astrix NS values are stand-ins (Astrix 120 data sheet; flagged in models/astrix-ns.toml)."));
    r
}

/// The τ interval in which `a < b`: from its first τ (or the crossing into it) to the
/// crossing out of it (NaN when it never ends within the τ range).
fn better_interval(tau: &[f64], a: &[f64], b: &[f64]) -> (f64, f64) {
    let x = crossings(tau, a, b);
    let start = if a.first().zip(b.first()).is_some_and(|(a, b)| a < b) {
        tau[0]
    } else {
        x.first().copied().unwrap_or(f64::NAN)
    };
    let end = if a.first().zip(b.first()).is_some_and(|(a, b)| a < b) {
        x.first().copied().unwrap_or(f64::NAN)
    } else {
        x.get(1).copied().unwrap_or(f64::NAN)
    };
    (start, end)
}

fn fmt_num(v: f64) -> String {
    if !v.is_finite() {
        return "not reached".into();
    }
    if v != 0.0 && !(1e-2..1e4).contains(&v.abs()) {
        format!("{v:.3e}")
    } else {
        format!("{:.4}", v)
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string()
    }
}

fn report_markdown(s: &ReproduceSettings, rows: &[ReportRow], figs: &[PathBuf]) -> String {
    let mut t = String::new();
    t += "# Reproduction of the reference paper (Sensors 2023, 23(8), 4093)\n\n";
    t += &format!(
        "Made by `gfins reproduce --runs {} --seed {}` (gfins {}) from the bundled models: \
         `models/hf.toml`, `models/lf.toml`, `models/lf-thermal.toml` (cube, ℓ = 0.25 m, HF: \
         fs = 100 Hz, T = 500 s; LF: fs = 1 Hz, T = 10 000 s), `models/motion-paper.toml`, \
         `models/adis16490.toml`, `models/astrix-ns.toml`. Monte Carlo runs: {} realizations \
         each, seeds {} (HF), {} (LF), {} (LF with motion). The paper's measured noise curves are \
         not public; the models are parametric approximations calibrated to the paper's 1 s \
         Allan deviations (see each file's provenance).\n\n",
        s.runs,
        s.seed,
        env!("CARGO_PKG_VERSION"),
        s.runs,
        s.seed,
        s.seed + 1,
        s.seed + 2
    );
    t += "## Numbers the paper states\n\n";
    t += "| # | quantity | where | paper | ours | unit | ours / paper | why they differ |\n";
    t += "|---|---|---|---|---|---|---|---|\n";
    for (i, r) in rows.iter().enumerate() {
        t += &format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} |\n",
            i + 1,
            r.quantity,
            r.source,
            r.paper_text,
            fmt_num(r.ours),
            r.unit,
            if r.ratio().is_finite() {
                format!("{:.2}", r.ratio())
            } else {
                "—".into()
            },
            r.note
        );
    }
    t += "\n## Figures\n\n";
    for f in figs {
        let name = f.file_name().and_then(|n| n.to_str()).unwrap_or("");
        t += &format!("### {name}\n\n![{name}]({name})\n\n");
    }
    t
}
