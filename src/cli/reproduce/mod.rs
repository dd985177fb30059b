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
use gfins::io::{load_device, load_model, Device};
use gfins::motion::Motion;
use gfins::plot::{self, colors, Figure};
use gfins::propagation::{predict, LeakageModel, NoiseBudget, Settings};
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
            lft: model("lf-thermal")?,
            adis: load_device(Path::new("adis16490"))?,
            astrix: load_device(Path::new("astrix-ns"))?,
            motion: gfins::io::parse_motion(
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

/// The five predictions: HF, LF, LF thermal limit (finite record), LF stationary, LF with
/// the paper's motion.
struct Predictions {
    hf: NoiseBudget,
    lf: NoiseBudget,
    lf_stationary: NoiseBudget,
    lft: NoiseBudget,
    lf_motion: NoiseBudget,
}

fn predict_all(b: &Bundled) -> Result<Predictions> {
    let run = |m: &AccelerometerModel, leak: LeakageModel, motion: Option<Motion>| {
        let mut st = Settings::new(rec(m));
        st.leakage = leak;
        st.motion = motion;
        predict(m, &b.cube, &st)
    };
    Ok(Predictions {
        hf: run(&b.hf, LeakageModel::FiniteRecord, None)?,
        lf: run(&b.lf, LeakageModel::FiniteRecord, None)?,
        lf_stationary: run(&b.lf, LeakageModel::Stationary, None)?,
        lft: run(&b.lft, LeakageModel::FiniteRecord, None)?,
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
    simulate(m, &b.cube, &st, &|_| {})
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
    _registered: gfins::io::export::InFlight,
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
        let tmp = tempfile::Builder::new()
            .prefix(".gfins-reproduce-")
            .tempdir_in(&parent)
            .map_err(io(&parent))?;
        let registered = gfins::io::export::InFlight::new(tmp.path());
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
            gfins::io::export::set_default_dir_mode(self.tmp.path())?;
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
            gfins::io::write_atomic(&self.out_dir.join(name), &bytes)?;
        }
        Ok(())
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
    let steps = 15;
    let mut step = 0;
    let mut say = |m: &str| {
        step += 1;
        progress(&format!("[{step}/{steps}] {m}"));
    };
    let b = Bundled::load()?;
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
    let hf_hist = vec![50.0, 100.0, 200.0, 300.0, 400.0, last_sample_s(&b.hf)];
    let s_hf = simulate_one(&b, &b.hf, s.runs, s.seed, hf_hist, None)?;
    say(&format!(
        "simulating LF at rest ({} runs, seed {})",
        s.runs,
        s.seed + 1
    ));
    let lf_end = last_sample_s(&b.lf);
    let lf_hist = vec![500.0, 1000.0, 2000.0, 4000.0, 6000.0, lf_end];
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
        s_hf: &s_hf,
        s_lf: &s_lf,
        s_lf_motion: &s_lf_motion,
        lf: &b.lf,
        lft: &b.lft,
        adis: &b.adis,
        astrix: &b.astrix,
    });
    let report = s.out_dir.join("report.md");
    let text = report_markdown(s, &rows, &designs_md, &figs);
    gfins::io::write_atomic(&staging.dir().join("report.md"), text.as_bytes())?;
    staging.finish()?;
    Ok(ReproduceOutput {
        figures: figs,
        report,
    })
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
            gfins::io::load_array(Path::new("tetra12"))?,
        ),
        (
            "face12 (tensor)",
            colors::LF_THERMAL,
            gfins::io::load_array(Path::new("face12"))?,
        ),
    ];
    let run = |array: &SensorArray, motion: Option<Motion>| {
        let mut st = Settings::new(rec(&b.lf));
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
