//! `gfins reproduce`: the paper's figures regenerated from the bundled models, and a report
//! comparing every number the paper states with ours.
//!
//! This module orchestrates (predictions, simulations, figures, report, in that order);
//! `figures` builds the figures the library does not have, `claims` holds the paper's
//! numbers as data with how ours is measured, and `report` writes `report.md`.
//!
//! Inputs: `models/hf.toml`, `models/lf.toml`, `models/lf-thermal.toml` (cube, ℓ = 0.25 m,
//! each model's own record), `models/motion-paper.toml` (Eqs. 12–14) and the comparison devices
//! `models/adis16490.toml`, `models/astrix-ns.toml`. Three Monte Carlo runs (HF and LF at rest,
//! LF with the paper's motion) of `runs` realizations each, seeds `seed`, `seed + 1`,
//! `seed + 2`. Outputs in the directory: one PNG per figure, `validation-hf.png` and
//! `validation-lf.png` (analytic versus simulated), and `report.md`.

use std::path::{Path, PathBuf};

mod claims;
mod figures;
mod report;

use gfins::error::{Error, Result};
use gfins::figures::Entry;
use gfins::input::{load_device, load_model, Device};
use gfins::motion::Motion;
use gfins::plot::{self, colors, Figure};
use gfins::propagation::{predict, LeakageModel, NoiseBudget, Scenario};
use gfins::psd::AccelerometerModel;
use gfins::record::Record;
use gfins::simulate::{simulate, SimulationReport, SimulationSettings};
use gfins::SensorArray;

use claims::{rows, Numbers};
use figures::{fig10, fig12, fig2, fig4, fig5, fig6, fig9};
use report::report_markdown;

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

/// The bundled inputs: models, comparison devices, the paper's motion and the cube.
struct Bundled {
    hf: AccelerometerModel,
    lf: AccelerometerModel,
    /// The single power laws hf and lf were before their recalibration.
    hf_single: AccelerometerModel,
    lf_single: AccelerometerModel,
    lft: AccelerometerModel,
    adis: Device,
    astrix: Device,
    motion: Motion,
    cube: SensorArray,
}

impl Bundled {
    fn load() -> Result<Self> {
        Ok(Bundled {
            hf: model("hf")?,
            lf: model("lf")?,
            hf_single: model("hf-power-law")?,
            lf_single: model("lf-power-law")?,
            lft: model("lf-thermal")?,
            adis: load_device(Path::new("adis16490"))?,
            astrix: load_device(Path::new("astrix-ns"))?,
            motion: gfins::input::parse_motion(
                include_str!("../../../models/motion-paper.toml"),
                "models/motion-paper.toml",
            )?,
            cube: SensorArray::cube(0.25)?,
        })
    }
}

/// A bundled model's own record.
fn rec(m: &AccelerometerModel) -> Record {
    m.record().expect("bundled models have a [record]")
}

/// The six predictions: HF, LF, LF thermal limit (finite record, and on a 4 h record for τ = 1 h), LF stationary, LF with
/// the paper's motion.
struct Predictions {
    hf: NoiseBudget,
    lf: NoiseBudget,
    lf_stationary: NoiseBudget,
    lft: NoiseBudget,
    /// The thermal limit on a 4 h record, τ = 1 s and 1 h.
    lft_hour: NoiseBudget,
    lf_motion: NoiseBudget,
}

fn predict_all(b: &Bundled) -> Result<Predictions> {
    let run = |m: &AccelerometerModel, leak: LeakageModel, motion: Option<Motion>| {
        let mut st = Scenario::new(rec(m));
        st.leakage = leak;
        st.motion = motion;
        predict(m, &b.cube, &st)
    };
    Ok(Predictions {
        hf: run(&b.hf, LeakageModel::FiniteRecord, None)?,
        lf: run(&b.lf, LeakageModel::FiniteRecord, None)?,
        lf_stationary: run(&b.lf, LeakageModel::Stationary, None)?,
        lft: run(&b.lft, LeakageModel::FiniteRecord, None)?,
        lft_hour: {
            let mut st = Scenario::new(Record::new(rec(&b.lft).sample_rate_hz(), 14_400.0)?);
            st.tau_s = Some(vec![1.0, 3600.0]);
            predict(&b.lft, &b.cube, &st)?
        },
        lf_motion: run(&b.lf, LeakageModel::FiniteRecord, Some(b.motion.clone()))?,
    })
}

/// One Monte Carlo run of `reproduce`: histograms at `hist`; traces of 20 realizations
/// (decimated, Figure 5), or with a motion of one, every sample (Figure 10 draws its first
/// 150 s).
fn simulate_one(
    b: &Bundled,
    m: &AccelerometerModel,
    runs: usize,
    seed: u64,
    hist: Vec<f64>,
    motion: Option<Motion>,
) -> Result<SimulationReport> {
    simulate(
        m,
        &b.cube,
        &sim_settings(m, runs, seed, hist, motion),
        &|_| {},
    )
}

/// The settings of [`simulate_one`].
fn sim_settings(
    m: &AccelerometerModel,
    runs: usize,
    seed: u64,
    hist: Vec<f64>,
    motion: Option<Motion>,
) -> SimulationSettings {
    let r = rec(m);
    let mut st = SimulationSettings::new(r);
    st.runs = runs;
    st.seed = seed;
    st.histogram_times_s = Some(hist);
    st.trace_runs = if motion.is_some() { 1 } else { 20.min(runs) };
    st.trace_points = if motion.is_some() {
        r.samples() as usize
    } else {
        1500
    };
    st.motion = motion;
    st
}

/// The last sample time of a model's record.
fn last_sample_s(m: &AccelerometerModel) -> f64 {
    let r = rec(m);
    r.duration_s() - 1.0 / r.sample_rate_hz()
}

/// The output is built in a temporary directory beside `out_dir` and moved into place only
/// when complete: a failed or interrupted run leaves `out_dir` as it was.
struct Staging {
    out_dir: PathBuf,
    tmp: tempfile::TempDir,
    _registered: Option<gfins::output::export::InFlight>,
}

impl Staging {
    fn new(out_dir: &Path) -> Result<Self> {
        let io = |path: &Path| {
            let path = path.to_path_buf();
            move |source| Error::Io { path, source }
        };
        match std::fs::symlink_metadata(out_dir) {
            Ok(m) if m.file_type().is_symlink() || !m.is_dir() => {
                return Err(Error::invalid(
                    "--out",
                    format!(
                        "{} is not a directory (or is a symbolic link); name a directory",
                        out_dir.display()
                    ),
                ))
            }
            _ => {}
        }
        let parent = match out_dir.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&parent).map_err(io(&parent))?;
        let (tmp, registered) = gfins::output::export::InFlight::create(
            || {
                tempfile::Builder::new()
                    .prefix(".gfins-reproduce-")
                    .tempdir_in(&parent)
            },
            |t| t.path(),
        );
        let tmp = tmp.map_err(io(&parent))?;
        Ok(Staging {
            out_dir: out_dir.to_path_buf(),
            tmp,
            _registered: registered,
        })
    }

    fn dir(&self) -> &Path {
        self.tmp.path()
    }

    /// A new `out_dir` is the staging directory renamed; into an existing one every file is
    /// written atomically (keeping the rules of `write_atomic`).
    fn finish(self) -> Result<()> {
        let io = |path: &Path| {
            let path = path.to_path_buf();
            move |source| Error::Io { path, source }
        };
        if !self.out_dir.exists() {
            gfins::output::export::set_default_dir_mode(self.tmp.path())?;
            let tmp = self.tmp.keep();
            return std::fs::rename(&tmp, &self.out_dir).map_err(|e| {
                let _ = std::fs::remove_dir_all(&tmp);
                io(&self.out_dir)(e)
            });
        }
        let mut names: Vec<PathBuf> = std::fs::read_dir(self.tmp.path())
            .map_err(io(self.tmp.path()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .collect();
        names.sort();
        for p in names {
            let bytes = std::fs::read(&p).map_err(io(&p))?;
            let name = p.file_name().expect("a file in the staging directory");
            gfins::output::write_atomic(&self.out_dir.join(name), &bytes)?;
        }
        Ok(())
    }
}

/// Runs everything; `progress` gets one line per step.
///
/// # Errors
/// [`Error::InvalidParameter`] for `runs` < 2, and the simulator's other refusals (its memory
/// estimate), all before the first step; I/O errors of the output directory; errors of
/// the engine and simulator (none expected on the bundled inputs).
pub fn reproduce(s: &ReproduceSettings, progress: &dyn Fn(&str)) -> Result<ReproduceOutput> {
    if s.seed.checked_add(2).is_none() {
        return Err(Error::invalid(
            "--seed",
            format!(
                "the three runs use seeds S, S+1, S+2: at most {}",
                u64::MAX - 2
            ),
        ));
    }
    let staging = Staging::new(&s.out_dir)?;
    let steps = 16;
    let mut step = 0;
    let mut say = |m: &str| {
        step += 1;
        progress(&format!("[{step}/{steps}] {m}"));
    };
    let b = Bundled::load()?;
    // The three simulations' settings and memory, checked before the first step.
    let hf_hist = vec![50.0, 100.0, 200.0, 300.0, 400.0, last_sample_s(&b.hf)];
    let lf_end = last_sample_s(&b.lf);
    let lf_hist = vec![500.0, 1000.0, 2000.0, 4000.0, 6000.0, lf_end];
    for (m, hist, motion) in [
        (&b.hf, &hf_hist, None),
        (&b.lf, &lf_hist, None),
        (&b.lf, &vec![lf_end], Some(b.motion.clone())),
    ] {
        gfins::simulate::validate(
            m,
            &b.cube,
            &sim_settings(m, s.runs, s.seed, hist.clone(), motion),
        )
        .map_err(|e| match e {
            Error::InvalidParameter { field, message } if field == "runs" => {
                Error::invalid("--runs", message)
            }
            // The records are the paper's: only --runs is the user's to lower.
            Error::TooLarge {
                unit,
                what,
                needed,
                limit,
                ..
            } => Error::TooLarge {
                unit,
                what,
                needed,
                limit,
                hint: "lower --runs".into(),
            },
            other => other,
        })?;
    }
    say("predicting HF, LF, LF thermal limit (finite record) and LF (stationary leakage)");
    let p = predict_all(&b)?;

    let mut figs = Vec::new();
    let mut save = |name: &str, fig: &Figure| -> Result<()> {
        plot::save(fig, &staging.dir().join(name))?;
        figs.push(s.out_dir.join(name));
        Ok(())
    };
    say("Figure 2: single-accelerometer noise");
    save(
        "fig02-accelerometers.png",
        &fig2(&[
            (&b.hf, "HF", colors::HF, rec(&b.hf)),
            (&b.lf, "LF", colors::LF, rec(&b.lf)),
            (&b.lft, "LF thermal limit", colors::LF_THERMAL, rec(&b.lft)),
        ])?,
    )?;
    say("Figure 4: predicted linear-acceleration noise and leakage");
    save("fig04-leakage.png", &fig4(&p.hf, &p.lf, &p.lf_stationary)?)?;

    say(&format!(
        "simulating HF at rest ({} runs, seed {})",
        s.runs, s.seed
    ));
    let s_hf = simulate_one(&b, &b.hf, s.runs, s.seed, hf_hist, None)?;
    say(&format!(
        "simulating LF at rest ({} runs, seed {})",
        s.runs,
        s.seed + 1
    ));
    let s_lf = simulate_one(&b, &b.lf, s.runs, s.seed + 1, lf_hist, None)?;
    say(&format!(
        "simulating LF with the paper's motion ({} runs, seed {})",
        s.runs,
        s.seed + 2
    ));
    let motion = Some(b.motion.clone());
    let s_lf_motion = simulate_one(&b, &b.lf, s.runs, s.seed + 2, vec![lf_end], motion)?;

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
    save("fig05-time-domain.png", &fig5(&e_hf, &e_lf)?)?;
    let pairs = [
        (&s_hf, &p.hf, "HF", colors::HF),
        (&s_lf, &p.lf, "LF", colors::LF),
    ];
    say("Figure 6: simulated spectra against the prediction");
    save("fig06-spectra.png", &fig6(&pairs)?)?;
    say("Figures 7-8: position and orientation error distributions");
    save(
        "fig07-histograms-hf.png",
        &gfins::figures::histogram_figure(
            "Figure 7 analogue: HF position (top) and orientation (bottom) errors",
            &s_hf,
        )?,
    )?;
    save(
        "fig08-histograms-lf.png",
        &gfins::figures::histogram_figure(
            "Figure 8 analogue: LF position (top) and orientation (bottom) errors",
            &s_lf,
        )?,
    )?;
    say("Figure 9: 95 % position and orientation bounds");
    save("fig09-uncertainty.png", &fig9(&pairs)?)?;
    say("Figure 10: motion-induced up-conversion");
    save(
        "fig10-motion.png",
        &fig10(&s_lf_motion, &p.lf_motion, &b.motion)?,
    )?;
    say("Figure 11: comparison with a MEMS IMU and a fibre-optic gyro");
    save("fig11-comparison.png", &fig11(&b, &p)?)?;
    say("Figure 12 (beyond the paper): the cube against the decoupled 12-sensor designs");
    let (designs_md, fig) = designs(&b)?;
    save("fig12-arrays.png", &fig)?;
    say("Figures 13-14 (beyond the paper): navigation on Earth and mounting tolerances");
    let (earth_md, fig13, fig14) = earth(&b)?;
    save("fig13-gravity.png", &fig13)?;
    save("fig14-tolerance.png", &fig14)?;
    let designs_md = designs_md + &earth_md;
    say("validation charts: analytic against simulated");
    save(
        "validation-hf.png",
        &gfins::figures::simulation_figure("HF: simulated against predicted", &e_hf, Some(&p.hf))?,
    )?;
    save(
        "validation-lf.png",
        &gfins::figures::simulation_figure("LF: simulated against predicted", &e_lf, Some(&p.lf))?,
    )?;

    say("report");
    let rows = rows(&Numbers {
        p_hf: &p.hf,
        p_lf: &p.lf,
        p_lf_stat: &p.lf_stationary,
        p_lft: &p.lft,
        p_lft_hour: &p.lft_hour,
        s_hf: &s_hf,
        s_lf: &s_lf,
        s_lf_motion: &s_lf_motion,
        lf: &b.lf,
        lft: &b.lft,
        adis: &b.adis,
        astrix: &b.astrix,
    });
    // The engine rows again on the single power laws hf and lf were before their
    // recalibration (the simulated rows need a Monte Carlo each: not repeated).
    let single = predict_all(&Bundled {
        hf: b.hf_single.clone(),
        lf: b.lf_single.clone(),
        ..Bundled::load()?
    })?;
    let before = claims::rows(&Numbers {
        p_hf: &single.hf,
        p_lf: &single.lf,
        p_lf_stat: &single.lf_stationary,
        p_lft: &single.lft,
        p_lft_hour: &single.lft_hour,
        s_hf: &s_hf,
        s_lf: &s_lf,
        s_lf_motion: &s_lf_motion,
        lf: &b.lf_single,
        lft: &b.lft,
        adis: &b.adis,
        astrix: &b.astrix,
    });
    let recal = recalibration_markdown(&rows, &before, &[&p.hf, &p.lf], &[&single.hf, &single.lf]);
    let designs_md = recal + &designs_md;
    let report = s.out_dir.join("report.md");
    let text = report_markdown(s, &rows, &designs_md, &figs);
    gfins::output::write_atomic(&staging.dir().join("report.md"), text.as_bytes())?;
    staging.finish()?;
    Ok(ReproduceOutput {
        figures: figs,
        report,
    })
}

/// The report's "Recalibration" section: the engine rows on the single power laws against the
/// multi-component models, and which moved closer to the paper.
fn recalibration_markdown(
    after: &[claims::ReportRow],
    before: &[claims::ReportRow],
    now: &[&NoiseBudget; 2],
    then: &[&NoiseBudget; 2],
) -> String {
    let mut t = String::from(
        "## Recalibration: single power laws → read-out floor + excess\n\n\
         `models/hf.toml` and `models/lf.toml` were one power law each, fitted to the two 1 s \
         deviations alone. They are now a white read-out floor at the published level of the \
         group's devices (`models/hf-resonator.toml`, `models/lf-resonator.toml`) plus a red \
         excess whose level, exponent and (HF) corner were fitted by least squares in log \
         ratio to every engine number below at once (each file's provenance). The single power \
         laws stay bundled as `hf-power-law` and `lf-power-law`. Engine rows, both models, \
         same records (the simulated rows of the table above were not re-run on the old \
         models):\n\n\
         | # | quantity | paper | single power law | floor + excess | moved |\n\
         |---|---|---|---|---|---|\n",
    );
    let engine_rows = [
        2usize, 3, 4, 5, 6, 9, 10, 12, 15, 25, 26, 27, 31, 32, 33, 34, 35,
    ];
    for &i in &engine_rows {
        let (a, b) = (&after[i - 1], &before[i - 1]);
        let d = |r: &claims::ReportRow| r.ratio().ln().abs();
        let moved = if !(a.ratio().is_finite() && b.ratio().is_finite()) {
            "—"
        } else if (a.ratio() / b.ratio() - 1.0).abs() < 0.02 {
            "no"
        } else if d(a) < d(b) {
            "closer"
        } else {
            "further"
        };
        t += &format!(
            "| {i} | {} | {} | {} ({:.2}) | {} ({:.2}) | {moved} |\n",
            a.quantity,
            a.paper_text,
            report::fmt_num(b.ours),
            b.ratio(),
            report::fmt_num(a.ours),
            a.ratio()
        );
    }
    let ori = |b: &NoiseBudget| {
        b.orientation_error_p95_reaches_2pi_s
            .x
            .map_or("not reached".to_string(), |v| format!("{v:.0} s"))
    };
    t += &format!(
        "\nThe engine's 95 % orientation bound reaches 2π rad at {} (HF, paper ~200 s; single \
         power law {}) and {} (LF, paper ~2000 s; single power law {}).\n\n",
        ori(now[0]),
        ori(then[0]),
        ori(now[1]),
        ori(then[1])
    );
    let ratio = |r: &[claims::ReportRow]| r[2].ours / r[1].ours;
    t += &format!(
        "Why: the HF angular-velocity deviation and the position and orientation times need \
          more noise below ~20 mHz relative to 1 Hz than any single power law fixed by the 1 s \
          deviations allows; the fitted excess is steep (PSD ∝ f⁻⁴) above 17 mHz and bends to \
          1/f below, which raises the HF ratio of the two 1 s deviations from {:.0} to {:.0} \
          (paper 50) and brings the 1 m crossing to ~100 s. The paper's orientation times stay out of \
          reach: with the cube's gains (angular PSD gain 16× the linear one) the direct terms' \
          orientation bound reaches 2π rad at most (2π/4)^(2/3) = 1.35× later than the position \
          bound reaches 1 m (both grow as t^γ with γ ≥ 3/2), against the paper's 2×. Row 25 (HF better than the MEMS accelerometer from ~0.03 s) \
          does not move: it would need ~3e-4 m/s²/√Hz at 10–50 Hz, 400× the published read-out \
          floor of 7.9e-7 — Figure 2's HF curve must hold excess noise there that the text does \
          not describe. LF changes little: its single power law already sat near the optimum, \
          and the read-out floor (8e-10) lies far below the excess in the 1 Hz record's band; a \
          corner below which the excess flattens would bring the 1 m crossing from 541 s to \
          ~620 s but puts noise below 1/T, so it was left out.\n\n",
        ratio(before),
        ratio(after)
    );
    t
}

/// The cube against `tetra12` and `face12` (tensor estimator) on the LF record, at rest and
/// with the paper's motion: Figure 12 and the report's table of linear-acceleration Allan
/// deviations.
fn designs(b: &Bundled) -> Result<(String, Figure)> {
    let arrays = [
        ("cube (integrating)", colors::LF, b.cube.clone()),
        (
            "tetra12 (tensor)",
            colors::FOG,
            gfins::input::load_array(Path::new("tetra12"))?,
        ),
        (
            "face12 (tensor)",
            colors::LF_THERMAL,
            gfins::input::load_array(Path::new("face12"))?,
        ),
    ];
    let run = |array: &SensorArray, motion: Option<Motion>| {
        let mut st = Scenario::new(rec(&b.lf));
        st.motion = motion;
        predict(&b.lf, array, &st)
    };
    let mut rest = Vec::new();
    let mut moving = Vec::new();
    for (label, color, array) in &arrays {
        rest.push((*label, *color, run(array, None)?));
        moving.push((*label, *color, run(array, Some(b.motion.clone()))?));
    }
    let mut t = String::from(
        "## Beyond the paper: the decoupled 12-sensor designs\n\n\
         The paper's conclusion proposes a second set of six accelerometers so that linear \
         acceleration decouples from angular acceleration. `tetra12` (four triaxial \
         accelerometers at the vertices of a regular tetrahedron) and `face12` (the cube plus \
         one sensor along each face normal) with the tensor estimator have no angular-velocity \
         feedback: no leakage and no motion up-conversion (`gfins arrays` lists their gains). \
         LF model and record; linear-acceleration Allan deviation (x), m/s² (figure \
         `fig12-arrays.png`):\n\n\
         | array | condition number | τ = 1 s | 10 s | 100 s | 1000 s | with the paper's \
         motion: 1 s | 10 s | 100 s | 1000 s |\n\
         |---|---|---|---|---|---|---|---|---|---|\n",
    );
    for ((label, _, r), (_, _, m)) in rest.iter().zip(&moving) {
        t += &format!("| {label} | {:.2} |", r.inputs.condition_number);
        for budget in [r, m] {
            for tau in [1.0, 10.0, 100.0, 1000.0] {
                let i = budget.tau_s.iter().position(|&x| x == tau).ok_or_else(|| {
                    Error::invalid("tau_s", format!("{tau} s is not a default averaging time"))
                })?;
                t += &format!(" {:.3e} |", budget.linear_acceleration_adev.x[i]);
            }
        }
        t += "\n";
    }
    t += "\nAt rest the cube's deviation grows with τ as its leakage takes over (Figure 4); the \
          tensor designs follow the direct term alone, lower at every τ (tetra12 averages four \
          parallel sensors per axis: PSD gain 1/4 against the cube's 1/2). With the paper's \
          motion the cube's up-conversion (Figure 10) adds to it; the tensor designs do not \
          change.\n\n";
    let fig = fig12(&rest, &moving)?;
    Ok((t, fig))
}

/// Figure 9 on Earth (HF and LF; without gravity as the paper, with gravity on a flat Earth
/// and with the Schuler loop), and the systematic position error at 100 s against the axis
/// misalignment (Figure 14), with the report's section.
fn earth(b: &Bundled) -> Result<(String, Figure, Figure)> {
    use gfins::navigation::Navigation;
    use gfins::tolerance::{tolerance, ToleranceSettings, Tolerances};
    let flat = Navigation {
        schuler: false,
        ..Navigation::on_earth()
    };
    let cases = [
        ("no gravity (paper)", Navigation::default()),
        ("gravity, flat Earth", flat),
        ("gravity, Schuler loop", Navigation::on_earth()),
    ];
    let at = |v: &[f64], times: &[f64], t: f64| -> f64 {
        let i = times
            .iter()
            .position(|&x| x >= t)
            .unwrap_or(times.len() - 1);
        v[i]
    };
    let mut pos =
        gfins::plot::Chart::uncertainty("Position, 95 % bound (x)", "95 % |x error|", "m")
            .with_reference(1.0, "1 m");
    let mut ori =
        gfins::plot::Chart::uncertainty("Orientation, 95 % bound (x)", "95 % |x error|", "rad")
            .with_reference(2.0 * std::f64::consts::PI, "2π rad");
    let mut t = String::from(
        "## Beyond the paper: navigation on Earth\n\n\
         The paper's Figure 9 integrates the array's noise on a body at rest without gravity. \
         On Earth an orientation error θ tilts the 9.80665 m/s² of gravity into the horizontal \
         channels (`gfins predict --gravity`; theory.md §13): the position error becomes the \
         fourth integral of the angular-acceleration noise times g, and the Schuler loop \
         (period 84.4 min) bounds the tilt's growth on the LF record. Analytic 95 % bounds, x \
         axis (figure `fig13-gravity.png`; `gfins check --gravity` validates them against the \
         simulator, docs/validation.md):\n\n\
         | model | case | 1 m reached (s) | linear analysis valid until, x (s) | position at 100 s (m) | orientation at 100 s (rad) |\n\
         |---|---|---|---|---|---|\n",
    );
    let mut noise_100 = Vec::new();
    for (m, name, color) in [(&b.hf, "HF", colors::HF), (&b.lf, "LF", colors::LF)] {
        for (j, (label, nav)) in cases.iter().enumerate() {
            let mut st = Scenario::new(rec(m));
            st.navigation = *nav;
            let p = predict(m, &b.cube, &st)?;
            let series = |v: &[f64]| v.to_vec();
            let s = match j {
                0 => gfins::plot::Series::dashed,
                1 => gfins::plot::Series::markers,
                _ => gfins::plot::Series::line,
            };
            // Past the linear analysis' domain, grey.
            let (lim_x, lim_o) = gfins::figures::domain_limits(&p);
            for (chart, y, lim) in [
                (&mut pos, &p.position_error_p95_m.x, lim_x),
                (&mut ori, &p.orientation_error_p95_rad.x, lim_o),
            ] {
                gfins::figures::push_with_domain(
                    chart,
                    s,
                    format!("{name} {label}"),
                    (&p.time_s, &series(y)),
                    lim,
                    color,
                );
            }
            let domain = p
                .linear_analysis_valid_until_s
                .as_ref()
                .map_or("—".to_string(), |d| {
                    d.x.map_or("the whole record".into(), |v| format!("{v:.1}"))
                });
            let beyond_100 = p
                .linear_analysis_valid_until_s
                .as_ref()
                .and_then(|d| d.x)
                .is_some_and(|v| v < 100.0);
            let mark = if beyond_100 { " (beyond)" } else { "" };
            t += &format!(
                "| {name} | {label} | {} | {domain} | {:.3e}{mark} | {:.3e}{mark} |\n",
                p.position_error_p95_reaches_1m_s
                    .x
                    .map_or("not reached".into(), |v| format!("{v:.1}")),
                at(&p.position_error_p95_m.x, &p.time_s, 100.0),
                at(&p.orientation_error_p95_rad.x, &p.time_s, 100.0),
            );
            if j == 2 {
                noise_100.push((
                    name,
                    color,
                    m,
                    at(&p.position_error_p95_m.x, &p.time_s, 100.0),
                ));
            }
        }
    }
    t += "\nPast the linear analysis' domain (the tilt 95 % bound at 0.1 rad; drawn grey, and marked `(beyond)` in the table) the bounds are the linear analysis' and do not hold: the strapdown navigator's errors there are 0.05–1 of them (docs/validation.md).\n";
    t += "\nWith gravity the 1 m bound is reached within seconds instead of minutes: the tilt term g²·P_ω̇·∫G|F₃|² (t⁷ for white noise) dominates the linear channel's t³ by orders of magnitude, so the paper's Figure 9 times are those of a gravity-free navigator. The Schuler loop matters only beyond a few hundred seconds (the LF record), where it bounds the tilt and slows the growth; the vertical channel (not shown) keeps the paper's double integral and, with the Schuler model, its 2g/R instability.\n\n";
    // Figure 14: the systematic position error at 100 s against the misalignment.
    let sigmas = [1e-8, 1e-7, 1e-6, 1e-5, 1e-4];
    let mut tol = gfins::plot::Chart::new(
        "Position error at 100 s (x, 95 %) against axis misalignment, at rest under 1 g",
        "Misalignment σ (rad)",
        "95 % |x error| at 100 s (m)",
        gfins::plot::Scale::Log,
        gfins::plot::Scale::Log,
    );
    tol.legend = gfins::plot::Legend::UpperLeft;
    t += "Mounting tolerances (`gfins tolerance`, theory.md §14): every sensor's axis tilted by θ ~ N(0, σ²I₃), 200 draws, seed 1, at rest under 1 g with the Schuler loop, the systematic 95 % x-position error at 100 s against the noise's 95 % bound at 100 s (figure `fig14-tolerance.png`):\n\n| model | σ (rad) | systematic, first order (m) | exact geometry (m) | noise (m) |\n|---|---|---|---|---|\n";
    let mut equal = Vec::new();
    for (name, color, m, noise) in &noise_100 {
        let r = rec(m);
        let short = Record::new(r.sample_rate_hz(), 100.0)?;
        let (mut first, mut exact) = (Vec::new(), Vec::new());
        for &sigma in &sigmas {
            let mut st = ToleranceSettings::new(
                short,
                Tolerances {
                    misalignment_rad: sigma,
                    ..Default::default()
                },
            );
            st.navigation = Navigation::on_earth();
            st.draws = 200;
            let rep = tolerance(
                &gfins::propagation::sources::SensorModels::uniform(m, 6),
                &b.cube,
                &st,
            )?;
            let last = rep.time_s.len() - 1;
            first.push(rep.position_error_m.p95.x[last]);
            exact.push(rep.position_error_exact_p95_m.x[last]);
            t += &format!(
                "| {name} | {sigma:.0e} | {:.3e} | {:.3e} | {noise:.3e} |\n",
                first.last().copied().unwrap_or(0.0),
                exact.last().copied().unwrap_or(0.0)
            );
        }
        // First order is linear in σ: the σ at which it equals the noise.
        equal.push((name, noise / first[0] * sigmas[0]));
        tol.series.push(gfins::plot::Series::line(
            format!("{name} systematic, first order"),
            sigmas.to_vec(),
            first,
            *color,
        ));
        tol.series.push(gfins::plot::Series::markers(
            format!("{name} exact geometry"),
            sigmas.to_vec(),
            exact,
            *color,
        ));
        tol.series.push(gfins::plot::Series::dashed(
            format!("{name} noise"),
            sigmas.to_vec(),
            vec![*noise; sigmas.len()],
            *color,
        ));
    }
    t += "\n";
    for (name, s) in &equal {
        t += &format!(
            "{name}: the systematic error equals the noise at σ = {s:.2e} rad of misalignment. "
        );
    }
    t += "A misaligned axis sees a fraction θ of the 1 g specific force, which the estimator turns into linear and angular acceleration biases (g·σ and ~g·σ/ℓ); the angular one is integrated four times into position. Uncalibrated, the misalignment must stay below these σ for the array to navigate at its noise for 100 s; in practice it is calibrated, and they are the residual the calibration must reach.\n\n";
    let fig13 = Figure::grid(
        "Figure 9 on Earth: 95 % uncertainty against time with gravity",
        vec![pos, ori],
        1,
    );
    Ok((t, fig13, Figure::single(tol)))
}

/// Figure 11: HF, LF and the LF thermal limit against the MEMS IMU and the FOG.
fn fig11(b: &Bundled, p: &Predictions) -> Result<Figure> {
    let entry = |label: &str, color, output| Entry {
        label: label.into(),
        color,
        output,
    };
    gfins::figures::compare_figure(
        "Figure 11 analogue: Allan deviations against conventional sensors",
        &[
            entry("HF", colors::HF, &p.hf),
            entry("LF", colors::LF, &p.lf),
            entry("LF thermal limit", colors::LF_THERMAL, &p.lft),
        ],
        &[
            (b.adis.clone(), colors::MEMS),
            (b.astrix.clone(), colors::FOG),
        ],
    )
}
