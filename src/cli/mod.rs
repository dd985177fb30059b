//! Command-line interface. Every failure prints one line and exits non-zero: 2 for a usage
//! error, 1 for bad input or a failed computation.

mod data;
mod fit_cmd;
mod models;
mod plot;
mod predict;
mod reproduce;
mod reproduce_command;
#[cfg(feature = "serve")]
mod serve;
mod simulate;
mod sweep_cmd;
mod tolerance_cmd;

use data::*;
use fit_cmd::*;
use models::*;
use plot::*;
use predict::*;
use reproduce_command::*;
use simulate::*;
use sweep_cmd::*;
use tolerance_cmd::*;

use std::ffi::OsString;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, Context, Result};
use clap::{Args, Parser, Subcommand};

use gfins::geometry::EstimatorKind;
use gfins::input::data_file::read_series;
use gfins::input::{bundled_models, parse_model};
use gfins::output::export::{render, Report};
use gfins::output::{write_atomic, Format};
use gfins::propagation::sources::SensorModels;
use gfins::report::{AdevInputs, AdevReport, PsdReport};
use gfins::simulate::SimulationSettings;
use gfins::spec::{self, DesignSpec, MotionInput, ResolvedDesign, ScenarioSpec};
use gfins::{AccelerometerModel, LeakageModel, Record, Scenario, SensorArray};

/// Noise of gyro-free inertial navigation systems (accelerometer arrays), predicted in the
/// frequency domain. One-sided PSDs, SI units.
#[derive(Parser, Debug)]
#[command(name = "gfins", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Predict spectra and Allan deviations of linear acceleration, angular acceleration and
    /// angular velocity for an accelerometer model and a sensor array.
    Predict(PredictArgs),
    /// Time-domain Monte Carlo of the same model, array and record: spectra, Allan
    /// deviations, position/orientation error bands and distributions.
    Simulate(SimulateArgs),
    /// Run predict and simulate on the same inputs and compare them band by band and τ by τ;
    /// exits non-zero when a ratio is outside the tolerance.
    Check(CheckArgs),
    /// Overlapping Allan deviation of a measured rate series.
    Adev(AdevArgs),
    /// Welch PSD (Hann window) of a measured series, the simulator's estimator.
    Psd(PsdArgs),
    /// IEEE 952 coefficients (Q, N, B, K, R) with 1σ uncertainties, fitted to the
    /// overlapping Allan deviation of a rate series or to an Allan-deviation table; writes a
    /// model file predict loads.
    Fit(FitArgs),
    /// Charts (PNG or SVG by the output's extension): noise budgets, Figure 11 style
    /// comparisons with conventional IMUs, or saved JSON outputs.
    #[command(subcommand)]
    Plot(PlotCommand),
    /// Regenerate the paper's figures from the bundled models and write report.md comparing
    /// every number the paper states with ours.
    Reproduce(ReproduceArgs),
    /// List the bundled accelerometer models and comparison devices.
    Models,
    /// List the bundled sensor arrays: N, estimator, condition number, noise gains.
    Arrays(ArraysArgs),
    /// Trade study: one row per design of the Cartesian product of a sweep file's axes.
    Sweep(SweepArgs),
    /// Mounting tolerances: the systematic errors of misaligned, misplaced and mis-scaled
    /// sensors (first order and exact geometry) against the noise, and the tolerance at which
    /// they are equal.
    Tolerance(ToleranceArgs),
    /// The design explorer: a local web page (and its HTTP API) that predicts a design as its
    /// controls move. Binds to 127.0.0.1 unless --host says otherwise.
    #[cfg(feature = "serve")]
    Serve(serve::ServeArgs),
}

#[derive(Args, Debug)]
struct ArraysArgs {
    /// Redraw the arrays at this half-size, m [default: as written, 0.25 m].
    #[arg(long, value_name = "M")]
    half_size_m: Option<f64>,
    /// Use this estimator for every array [default: each file's].
    #[arg(long, value_name = "KIND")]
    estimator: Option<String>,
    /// table or json.
    #[arg(long, value_name = "FORMAT", default_value = "table")]
    format: ArraysFormat,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
enum ArraysFormat {
    Table,
    Json,
}

#[derive(Subcommand, Debug)]
enum PlotCommand {
    /// Noise budget of one or more models: ASDs, Allan deviations, 95 % position and
    /// orientation bounds.
    Predict(PlotPredictArgs),
    /// Figure 11: linear-acceleration and angular-velocity Allan deviations of GF-INS models
    /// against conventional accelerometers and gyros (IEEE 952 device files).
    Compare(PlotCompareArgs),
    /// Chart saved `--format json` outputs: predict files (one budget chart), or a simulate
    /// file with an optional predict file of the same inputs (simulated against predicted), or
    /// a check file (its simulation against its prediction), or an adev / psd file.
    Json(PlotJsonArgs),
    /// A column of a `gfins sweep` table against another, one line per value of a third.
    Sweep(PlotSweepArgs),
}

#[derive(Args, Debug)]
struct OutputArgs {
    /// Output format: table (summary), json (everything) or csv (long form:
    /// quantity,axis,x_name,x,value,unit); predict also writes the array as a virtual IMU for
    /// Kalibr, VINS-Fusion or OpenVINS (kalibr, vins, openvins).
    #[arg(long, value_name = "FORMAT", default_value = "table")]
    format: Format,
    /// Write to this file (atomically) instead of standard output.
    #[arg(long, short, value_name = "PATH")]
    output: Option<PathBuf>,
}

/// The sensor array: the paper's cube of a given size, a bundled array or an array file, and
/// its estimator.
#[derive(Args, Debug)]
struct ArrayArgs {
    /// Half-size ℓ of the array in m: the paper's cube's (side 2ℓ) [default: 0.25], or the
    /// size a bundled array (or a file that states half_size_m) is redrawn at.
    #[arg(long, value_name = "M")]
    half_size_m: Option<f64>,
    /// Sensor array: a bundled array's name (cube, tetra12, face12; see `gfins arrays`) or a
    /// TOML file [default: the paper's cube].
    #[arg(long, value_name = "ARRAY.toml")]
    array: Option<PathBuf>,
    /// Estimator: integrating (least squares for [a; Ω̇] with the centripetal correction from
    /// the integrated angular velocity) or tensor (least squares for a and the 9 entries of
    /// W = [Ω̇×] + [Ω×]², N >= 12) [default: the array file's, else integrating].
    #[arg(long, value_name = "KIND")]
    estimator: Option<String>,
    /// The array file's text when `array` is [`ARRAY_TOML`] (uploaded to `gfins serve`).
    #[arg(skip)]
    array_toml: Option<String>,
}

/// The names under which `gfins serve` passes uploaded files' text (its `model_toml`,
/// `array_toml` and `motion_toml` fields) in place of paths; messages name the field.
pub(super) const MODEL_TOML: &str = "model_toml";
pub(super) const ARRAY_TOML: &str = "array_toml";
pub(super) const MOTION_TOML: &str = "motion_toml";

/// `path` as an input: the uploaded text when the path is `placeholder` ([`MODEL_TOML`],
/// [`ARRAY_TOML`], [`MOTION_TOML`]) and text was uploaded, messages then naming the field.
fn input_of<T>(path: &Path, placeholder: &str, text: Option<&str>) -> spec::Input<T> {
    match text {
        Some(t) if path == Path::new(placeholder) => spec::Input::Text {
            text: t.to_string(),
            label: placeholder.to_string(),
            dir: None,
        },
        _ => spec::Input::Path(path.to_path_buf()),
    }
}

/// The estimator named by `--estimator`.
fn estimator_of(e: Option<&str>) -> Result<Option<EstimatorKind>> {
    e.map(|e| e.parse::<EstimatorKind>().map_err(with_flag_names))
        .transpose()
}

impl ArrayArgs {
    /// The array as given (None: the cube).
    fn input(&self) -> Option<spec::Input<gfins::input::ArraySpec>> {
        self.array
            .as_deref()
            .map(|p| input_of(p, ARRAY_TOML, self.array_toml.as_deref()))
    }
}

/// The record, defaulting to the model's `[record]`.
#[derive(Args, Debug)]
struct RecordArgs {
    /// Sample rate fs in Hz [default: the model's [record]].
    #[arg(long, value_name = "HZ")]
    sample_rate_hz: Option<f64>,
    /// Record length T in s [default: the model's [record]].
    #[arg(long, value_name = "S")]
    duration_s: Option<f64>,
}

/// The accelerometer model, array and record shared by predict, simulate and check.
#[derive(Args, Debug)]
struct ScenarioArgs {
    /// Accelerometer model: a bundled model's name (lf, hf, lf-thermal; always the bundled
    /// one) or a TOML file (a path: ./lf or lf.toml reads the file).
    model: PathBuf,
    #[command(flatten)]
    array: ArrayArgs,
    #[command(flatten)]
    record: RecordArgs,
    /// Multiply the accelerometer noise amplitude (ASD) by this factor.
    #[arg(long, value_name = "FACTOR", default_value_t = 1.0)]
    noise_scale: f64,
    #[command(flatten)]
    navigation: NavigationArgs,
    /// The model file's text when `model` is [`MODEL_TOML`] (uploaded to `gfins serve`).
    #[arg(skip)]
    model_toml: Option<String>,
}

/// Navigation on Earth and initial-condition errors (predict, simulate, check, plot predict).
#[derive(Args, Debug, Clone)]
pub(super) struct NavigationArgs {
    /// Navigate on Earth: standard gravity (9.80665 m/s², z up) tilts into the horizontal
    /// channels through the orientation error, with the Schuler loop (R = 6.371e6 m) and the
    /// vertical channel's 2g/R [default: no gravity, as the paper].
    #[arg(long)]
    gravity: bool,
    /// Gravity in m/s² (implies --gravity).
    #[arg(long, value_name = "G")]
    gravity_m_s2: Option<f64>,
    /// With gravity, the flat-Earth form: no Schuler loop, no vertical 2g/R.
    #[arg(long)]
    no_schuler: bool,
    /// Standard deviation of a constant initial angular-velocity error per axis, drawn per
    /// realization (rad/s).
    #[arg(long, value_name = "RAD_S", default_value_t = 0.0)]
    initial_angular_velocity_error_rad_s: f64,
    /// Standard deviation of the initial tilt error about x and y (rad).
    #[arg(long, value_name = "RAD", default_value_t = 0.0)]
    initial_tilt_error_rad: f64,
}

impl NavigationArgs {
    /// `spec` with gravity, the Schuler loop and the initial errors of these flags (refusing
    /// --no-schuler without gravity, which the library would ignore).
    fn apply(&self, spec: &mut ScenarioSpec) -> Result<()> {
        spec.gravity_m_s2 = match (self.gravity, self.gravity_m_s2) {
            (_, Some(g)) => Some(g),
            (true, None) => Some(gfins::navigation::STANDARD_GRAVITY_M_S2),
            (false, None) => None,
        };
        if self.no_schuler && spec.gravity_m_s2.is_none() {
            return Err(anyhow!(
                "invalid --no-schuler: the Schuler loop exists only with gravity; add --gravity"
            ));
        }
        spec.schuler = !self.no_schuler;
        spec.initial_angular_velocity_error_rad_s = self.initial_angular_velocity_error_rad_s;
        spec.initial_tilt_error_rad = self.initial_tilt_error_rad;
        Ok(())
    }
}

impl RecordArgs {
    /// A scenario on this record (each field defaulting to the model's) with these
    /// navigation flags and `motion` (uploaded as `motion_toml` under `gfins serve`); the rest
    /// as [`ScenarioSpec::default`].
    fn scenario_spec(
        &self,
        navigation: &NavigationArgs,
        motion: Option<&Path>,
        motion_toml: Option<&str>,
    ) -> Result<ScenarioSpec> {
        let mut spec = ScenarioSpec {
            sample_rate_hz: self.sample_rate_hz,
            duration_s: self.duration_s,
            motion: motion.map(|p| MotionInput::Input(input_of(p, MOTION_TOML, motion_toml))),
            ..Default::default()
        };
        navigation.apply(&mut spec)?;
        Ok(spec)
    }
}

/// The record of `spec` for `model` (read from `path`): a record the model would have had to
/// give names the model file.
fn record_of(spec: &ScenarioSpec, model: &AccelerometerModel, path: &Path) -> Result<Record> {
    let needs_model = spec.sample_rate_hz.is_none() || spec.duration_s.is_none();
    spec.record(model).map_err(|e| match model.record() {
        None if needs_model => anyhow!("{}: {}", path.display(), with_flag_names(e)),
        _ => with_flag_names(e),
    })
}

impl ScenarioArgs {
    /// The design these arguments describe.
    fn design_spec(&self) -> Result<DesignSpec> {
        Ok(DesignSpec {
            model: input_of(&self.model, MODEL_TOML, self.model_toml.as_deref()),
            array: self.array.input(),
            half_size_m: self.array.half_size_m,
            estimator: estimator_of(self.array.estimator.as_deref())?,
            noise_scale: self.noise_scale,
        })
    }

    /// The design, read and checked.
    fn resolve(&self) -> Result<ResolvedDesign> {
        self.design_spec()?.resolve().map_err(with_flag_names)
    }

    /// The scenario's record and navigation as these arguments give them, with `motion`
    /// (uploaded as `motion_toml` under `gfins serve`).
    fn scenario_spec(
        &self,
        motion: Option<&Path>,
        motion_toml: Option<&str>,
    ) -> Result<ScenarioSpec> {
        self.record
            .scenario_spec(&self.navigation, motion, motion_toml)
    }

    /// The model and array files, as outputs echo them.
    fn files_echo(&self) -> (Option<String>, Option<String>) {
        (
            Some(self.model.display().to_string()),
            self.array.array.as_ref().map(|p| p.display().to_string()),
        )
    }

    /// The record of `spec` for the design's `model`, a missing one naming the model file.
    fn record(&self, spec: &ScenarioSpec, model: &AccelerometerModel) -> Result<Record> {
        record_of(spec, model, &self.model)
    }

    /// The scenario of `spec` for the design's `model`.
    fn scenario(&self, spec: &ScenarioSpec, model: &AccelerometerModel) -> Result<Scenario> {
        spec.scenario_on(self.record(spec, model)?)
            .map_err(with_flag_names)
    }

    /// The array, each sensor's model and the simulation these arguments and `mc` describe.
    fn simulation(
        &self,
        mc: &MonteCarloArgs,
    ) -> Result<(SensorArray, SensorModels, SimulationSettings)> {
        let design = self.resolve()?;
        let spec = self.scenario_spec(mc.motion.as_deref(), None)?;
        let scenario = self.scenario(&spec, &design.model)?;
        let settings = mc.settings(scenario)?;
        Ok((design.array, design.sensor_models, settings))
    }
}

/// Monte Carlo options shared by simulate and check.
#[derive(Args, Debug)]
struct MonteCarloArgs {
    /// Number of realizations.
    #[arg(long, value_name = "R", default_value_t = 1000)]
    runs: usize,
    /// Seed of the random streams (realization k uses a stream derived from (seed, k)).
    #[arg(long, value_name = "S", default_value_t = 1)]
    seed: u64,
    /// Worker threads [default: all cores]; results do not depend on it.
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// True motion: TOML (sinusoids of angular and linear acceleration) or CSV (columns
    /// omega_x_rad_s, omega_y_rad_s, omega_z_rad_s sampled at the record's rate, from rest)
    /// [default: at rest].
    #[arg(long, value_name = "MOTION.toml")]
    motion: Option<PathBuf>,
    /// Averaging times in s, comma-separated, rounded to multiples of 1/fs [default: 1-2-5
    /// per decade from 1/fs to T/4].
    #[arg(long, value_name = "S,S,...", value_delimiter = ',')]
    tau_s: Option<Vec<f64>>,
    /// Welch segment length in s (Hann window, 50 % overlap) [default: the whole record].
    #[arg(long, value_name = "S")]
    segment_s: Option<f64>,
    /// Times in s at which to histogram position and orientation errors [default: T/8, T/4,
    /// T/2, T].
    #[arg(long, value_name = "S,S,...", value_delimiter = ',')]
    histogram_times_s: Option<Vec<f64>>,
    /// Keep the estimated accelerations of the first N realizations as time series (JSON
    /// `traces`, at most 2000 points each) for `gfins plot json --figure traces`.
    #[arg(long, value_name = "N", default_value_t = 0)]
    traces: usize,
    /// With gravity, integrate the linear navigation error equations (the engine's) instead
    /// of simulating the strapdown navigator as built [default: the strapdown navigator].
    #[arg(long)]
    linearized: bool,
}

impl MonteCarloArgs {
    /// The simulation in `scenario` with these options.
    fn settings(&self, scenario: Scenario) -> Result<SimulationSettings> {
        let record = scenario.record;
        let mut s = SimulationSettings::in_scenario(scenario);
        s.runs = self.runs;
        s.seed = self.seed;
        s.tau_s = self.tau_s.clone();
        s.histogram_times_s = self.histogram_times_s.clone();
        s.trace_runs = self.traces;
        s.linearized = self.linearized;
        if let Some(seg) = self.segment_s {
            if !(seg.is_finite() && seg > 0.0) {
                return Err(anyhow!(
                    "invalid --segment-s: must be finite and > 0 s, got {seg}"
                ));
            }
            s.segment_len = Some((seg * record.sample_rate_hz()).round() as usize);
        }
        if s.linearized && s.navigation.gravity_m_s2.is_none() {
            return Err(anyhow!(
                "invalid --linearized: it chooses the navigator on Earth; add --gravity"
            ));
        }
        Ok(s)
    }

    fn pool(&self) -> Result<rayon::ThreadPool> {
        let mut b = rayon::ThreadPoolBuilder::new();
        if let Some(n) = self.threads {
            if n == 0 || n > MAX_THREADS {
                return Err(anyhow!(
                    "invalid --threads: must be 1..={MAX_THREADS}, got {n}"
                ));
            }
            b = b.num_threads(n);
        }
        b.build()
            .map_err(|e| anyhow!("invalid --threads: cannot start the worker threads: {e}"))
    }
}

/// A library error with the simulator's setting names turned into the flags that set them.
/// The library's parameter names, as its messages quote them (`` `duration_s` ``), and the
/// flags that set them.
const FLAG_OF: &[(&str, &str)] = &[
    ("`sample_rate_hz`", "--sample-rate-hz"),
    ("`duration_s`", "--duration-s"),
    ("`noise_scale`", "--noise-scale"),
    ("`runs`", "--runs"),
    ("`threads`", "--threads"),
    ("`draws`", "--draws"),
    ("`schuler = false`", "--no-schuler"),
    ("`half_size_m`", "--half-size-m"),
    (
        "`initial_angular_velocity_error_rad_s`",
        "--initial-angular-velocity-error-rad-s",
    ),
    ("`misalignment_rad`", "--misalignment-rad"),
    ("`misplacement_m`", "--misplacement-m"),
    ("`scale_factor_ppm`", "--scale-factor-ppm"),
];

/// A message with the library's quoted parameter names (`` `duration_s` ``) replaced by
/// their flags.
fn flag_names_in(msg: &str) -> String {
    FLAG_OF
        .iter()
        .fold(msg.to_string(), |m, (name, flag)| m.replace(name, flag))
}

fn with_flag_names(e: gfins::Error) -> anyhow::Error {
    match e {
        gfins::Error::InvalidParameter { field, message } => {
            let flag = flag_of(&field).unwrap_or(&field);
            anyhow!("invalid {flag}: {}", flags_in(&message))
        }
        other => anyhow!(flags_in(&other.to_string())),
    }
}

/// The library parameters that are command-line flags, and their flags.
const FLAGS: &[(&str, &str)] = &[
    ("runs", "--runs"),
    ("segment_len", "--segment-s"),
    ("histogram_times_s", "--histogram-times-s"),
    ("tau_s", "--tau-s"),
    ("inflate", "--kalibr-inflate"),
    ("frequency_points", "--frequency-points"),
    ("sample_rate_hz", "--sample-rate-hz"),
    ("duration_s", "--duration-s"),
    ("noise_scale", "--noise-scale"),
    ("half_size_m", "--half-size-m"),
    ("leakage", "--leakage"),
    ("gravity_m_s2", "--gravity-m-s2"),
    ("schuler = false", "--no-schuler"),
    ("motion", "--motion"),
    ("terms", "--terms"),
    ("threads", "--threads"),
    (
        "initial_angular_velocity_error_rad_s",
        "--initial-angular-velocity-error-rad-s",
    ),
    ("initial_tilt_error_rad", "--initial-tilt-error-rad"),
    ("budget_at_tau_s", "--budget-at-tau"),
    ("budget_at_time_s", "--budget-at-time"),
    ("estimator", "--estimator"),
];

/// The flag of a library parameter, if it is one.
fn flag_of(field: &str) -> Option<&'static str> {
    FLAGS.iter().find(|(p, _)| *p == field).map(|(_, f)| *f)
}

/// A library message with the parameters it names in backticks (`duration_s`) written as
/// the flags that set them (--duration-s).
fn flags_in(message: &str) -> String {
    let mut out = message.to_string();
    for (param, flag) in FLAGS {
        out = out.replace(&format!("`{param}`"), flag);
    }
    out
}

/// Most worker threads accepted: beyond a few per core they only cost memory and start-up.
const MAX_THREADS: usize = 256;

/// A progress bar on standard error when it is a terminal; silent otherwise.
fn progress_bar(runs: usize) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if std::io::stderr().is_terminal() {
        let pb = indicatif::ProgressBar::new(runs as u64);
        pb.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} realizations, {eta} left",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        pb
    } else {
        indicatif::ProgressBar::hidden()
    }
}

/// A clap error as one line. Clap puts what is missing on the lines after the first
/// ("the following required arguments were not provided:" then "  <MODEL>"); they are joined.
fn usage_error_line(e: &clap::Error) -> String {
    let text = e.render().to_string();
    let mut lines = text.lines();
    let first = lines
        .next()
        .unwrap_or("error: invalid arguments")
        .trim_end();
    if first.ends_with(':') {
        let items: Vec<&str> = lines.map(str::trim).take_while(|l| !l.is_empty()).collect();
        if !items.is_empty() {
            return format!("{first} {}", items.join(", "));
        }
    }
    first.to_string()
}

/// `--flag -1e-4` → `--flag=-1e-4`. clap takes a value that starts with `-` only where it
/// looks like a plain negative number (`-1`, `-0.5`) and the command allows them, not
/// `-1e-4` or a list `-1,10`, and then reports "unexpected argument '-1'" without naming the
/// flag. Joining every value that reads as numbers (comma-separated) to the long flag before it
/// lets the flag's own check refuse it by name (`invalid --misalignment-rad: must be ... >= 0`),
/// on every command.
fn join_negative_values(args: impl IntoIterator<Item = OsString>) -> Vec<OsString> {
    let numeric = |s: &str| {
        s.len() > 1 && s.starts_with('-') && s.split(',').all(|p| p.trim().parse::<f64>().is_ok())
    };
    let mut out: Vec<OsString> = Vec::new();
    for a in args {
        if let (Some(v), Some(prev)) = (a.to_str(), out.last().and_then(|p| p.to_str())) {
            if numeric(v) && prev.len() > 2 && prev.starts_with("--") && !prev.contains('=') {
                let joined = format!("{prev}={v}");
                *out.last_mut().expect("checked above") = joined.into();
                continue;
            }
        }
        out.push(a);
    }
    out
}

/// Parses the arguments and runs; returns the exit code.
pub fn run() -> i32 {
    // An interrupted run removes its temporary files and directories, then exits 130.
    let _ = ctrlc::set_handler(|| {
        gfins::output::export::remove_in_flight();
        eprintln!("error: interrupted; partial outputs removed");
        std::process::exit(130);
    });
    let cli = match Cli::try_parse_from(join_negative_values(std::env::args_os())) {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                let _ = e.print();
                return if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                    2
                } else {
                    0
                };
            }
            eprintln!("{} (see gfins --help)", usage_error_line(&e));
            return 2;
        }
    };
    // No output of a run replaces a file the run read (at any depth: a model named by a sweep,
    // a measured spectrum named by a model, a hard link to either).
    gfins::files::guard_inputs();
    // Library messages name their parameters in backticks (`duration_s`); on the command line
    // they are the flags, except in a sweep, whose designs are written with the library's names
    // (its one flag of the kind, --threads, is still named).
    let sweep = matches!(cli.command, Command::Sweep(_));
    match dispatch(cli.command) {
        Ok(()) => 0,
        Err(e) if e.downcast_ref::<BrokenPipe>().is_some() => 141,
        Err(e) if e.downcast_ref::<OutsideDomain>().is_some() => {
            eprintln!("error: {e}");
            3
        }
        Err(e) => {
            eprintln!("error: {}", error_line(&e, sweep));
            1
        }
    }
}

/// An error as the one line the command prints after `error: `: the context chain, each
/// cause once (a gfins I/O error already names its cause), the library's parameter names as
/// their flags (in a sweep, whose designs use the library's names, only --threads).
fn error_line(e: &anyhow::Error, sweep: bool) -> String {
    let mut msg = e.to_string();
    for cause in e.chain().skip(1) {
        let c = cause.to_string();
        if !msg.contains(&c) {
            msg = format!("{msg}: {c}");
        }
    }
    msg = if sweep {
        msg.replace("`threads`", "--threads")
    } else {
        flag_names_in(&msg)
    };
    msg.replace('\n', " ")
}

fn dispatch(cmd: Command) -> Result<()> {
    match cmd {
        Command::Predict(a) => cmd_predict(a),
        Command::Simulate(a) => cmd_simulate(a),
        Command::Check(a) => cmd_check(a),
        Command::Adev(a) => cmd_adev(a),
        Command::Psd(a) => cmd_psd(a),
        Command::Fit(a) => cmd_fit(a),
        Command::Plot(p) => match p {
            PlotCommand::Predict(a) => cmd_plot_predict(a),
            PlotCommand::Compare(a) => cmd_plot_compare(a),
            PlotCommand::Json(a) => cmd_plot_json(a),
            PlotCommand::Sweep(a) => cmd_plot_sweep(a),
        },
        Command::Reproduce(a) => cmd_reproduce(a),
        Command::Models => cmd_models(),
        Command::Arrays(a) => cmd_arrays(&a),
        Command::Sweep(a) => cmd_sweep(a),
        Command::Tolerance(a) => cmd_tolerance(a),
        #[cfg(feature = "serve")]
        Command::Serve(a) => serve::cmd_serve(a),
    }
}

/// `check` ran, but its inputs are outside the first-order analysis' domain: exit status 3
/// (its output, written in full, says why).
#[derive(Debug)]
struct OutsideDomain;

impl std::fmt::Display for OutsideDomain {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(
            "check: the inputs are outside the first-order analysis' domain (see the warnings); \
             the comparison does not test the engine",
        )
    }
}

impl std::error::Error for OutsideDomain {}

/// Standard output was closed by its reader (`| head`): the run stops quietly with the
/// conventional status 141 (128 + SIGPIPE).
#[derive(Debug)]
struct BrokenPipe;

impl std::fmt::Display for BrokenPipe {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("standard output closed")
    }
}

impl std::error::Error for BrokenPipe {}

/// Writes `text` to standard output and flushes it; every failure is an error (a full disk,
/// `/dev/full`), a closed pipe is [`BrokenPipe`].
/// Prints warnings on standard error, unless the table that carries them goes to standard
/// output (then once is enough); an output file that will be refused is refused first, so
/// that the error is the one line said.
fn warn(warnings: &[String], out: &OutputArgs) -> Result<()> {
    if let Some(o) = &out.output {
        gfins::output::export::check_output(o)?;
    }
    if !(out.format == Format::Table && out.output.is_none()) {
        for w in warnings {
            eprintln!("warning: {w}");
        }
    }
    Ok(())
}

fn write_stdout(text: &str) -> Result<()> {
    use std::io::Write;
    let mut stdout = std::io::stdout().lock();
    match stdout
        .write_all(text.as_bytes())
        .and_then(|()| stdout.flush())
    {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Err(BrokenPipe.into()),
        Err(e) => Err(anyhow!("standard output: {e}")),
    }
}

/// Whether two paths name the same existing file (device and inode; hard links and links
/// included).
fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (std::fs::metadata(a), std::fs::metadata(b)) {
            (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        match (a.canonicalize(), b.canonicalize()) {
            (Ok(x), Ok(y)) => x == y,
            _ => false,
        }
    }
}

/// Refuses an output (`flag` names it) that is one of the inputs.
fn refuse_inputs(flag: &str, output: &Path, inputs: &[&Path]) -> Result<()> {
    match inputs.iter().find(|i| same_file(output, i)) {
        Some(i) => Err(anyhow!(
            "invalid {flag} {}: it is the input {}; choose another output file",
            output.display(),
            i.display()
        )),
        None => Ok(()),
    }
}

impl OutputArgs {
    /// Refuses an `--output` that names one of `inputs` (checked before any work is done).
    fn check_inputs(&self, inputs: &[&Path]) -> Result<()> {
        match &self.output {
            Some(o) => refuse_inputs("--output", o, inputs),
            None => Ok(()),
        }
    }
}

impl ScenarioArgs {
    /// The files the scenario reads.
    fn inputs(&self) -> Vec<&Path> {
        let mut v = vec![self.model.as_path()];
        v.extend(self.array.array.as_deref());
        v
    }
}

fn emit<R: Report>(report: &R, out: &OutputArgs) -> Result<()> {
    emit_with(report, out, &gfins::output::kalibr::ImuExport::default())
}

/// [`emit`] with the options of the IMU noise formats.
fn emit_with<R: Report>(
    report: &R,
    out: &OutputArgs,
    imu: &gfins::output::kalibr::ImuExport,
) -> Result<()> {
    let text =
        gfins::output::export::render_with(report, out.format, imu).map_err(with_flag_names)?;
    match &out.output {
        Some(p) => write_atomic(p, text.as_bytes())?,
        None => write_stdout(&text)?,
    }
    Ok(())
}

/// The noise budget of `array` with `models` on its sensors, with what `options` asks
/// (contributions, bands): from an engine prepared for this call, or under `gfins serve` from
/// its cache of prepared engines (the same numbers, to the bit: see [`serve::Engines`]).
fn budget_of(
    models: &SensorModels,
    array: &SensorArray,
    settings: &Scenario,
    options: gfins::BudgetOptions,
) -> gfins::Result<gfins::NoiseBudget> {
    #[cfg(feature = "serve")]
    if let Some(engines) = serve::engines() {
        let design = models.design(array.clone());
        return engines.with_engine(&models.models, settings, |engine| {
            engine.budget_with_options(&design, options)
        });
    }
    models.predict_with_options(array, settings, options)
}
