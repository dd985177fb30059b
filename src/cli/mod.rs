//! Command-line interface. Every failure prints one line and exits non-zero: 2 for a usage
//! error, 1 for bad input or a failed computation.

mod reproduce;

use std::path::{Path, PathBuf};

use anyhow::{anyhow, Context, Result};
use clap::{Args, Parser, Subcommand};

use gfins::io::data_file::read_series;
use gfins::io::export::{render, Report};
use gfins::io::{bundled_models, load_array, load_model, parse_model, write_atomic, Format};
use gfins::io::{load_motion, load_motion_csv};
use gfins::report::{AdevInputs, AdevReport, PsdReport};
use gfins::simulate::{simulate, SimulationSettings};
use gfins::{predict, AccelerometerModel, LeakageModel, Record, SensorArray, Settings};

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
    /// Charts (PNG or SVG by the output's extension): noise budgets, Figure 11 style
    /// comparisons with conventional IMUs, or saved JSON outputs.
    #[command(subcommand)]
    Plot(PlotCommand),
    /// Regenerate the paper's figures from the bundled models and write report.md comparing
    /// every number the paper states with ours.
    Reproduce(ReproduceArgs),
    /// List the bundled accelerometer models and comparison devices.
    Models,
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
    /// file with an optional predict file of the same inputs (simulated against predicted),
    /// or an adev / psd file.
    Json(PlotJsonArgs),
}

/// Chart output shared by the plot commands.
#[derive(Args, Debug)]
struct ChartArgs {
    /// Output file: .png or .svg.
    #[arg(long, short, value_name = "FIG.png|FIG.svg")]
    output: PathBuf,
    /// Title across the top [default: one naming the inputs].
    #[arg(long, value_name = "TEXT")]
    title: Option<String>,
}

impl ChartArgs {
    fn check(&self) -> Result<()> {
        let ok = self
            .output
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("png") || e.eq_ignore_ascii_case("svg"));
        if ok {
            Ok(())
        } else {
            Err(anyhow!(
                "invalid --output {}: the chart format is chosen by the extension, .png or .svg",
                self.output.display()
            ))
        }
    }
}

/// Models and the record options of predict, for charts of several models.
#[derive(Args, Debug)]
#[command(allow_negative_numbers = true)]
struct PlotPredictArgs {
    /// Accelerometer models (TOML files or bundled names: lf, hf, lf-thermal).
    #[arg(required = true, num_args = 1..)]
    models: Vec<PathBuf>,
    #[command(flatten)]
    array: ArrayArgs,
    /// Every model uses its own [record] unless these are given.
    #[command(flatten)]
    record: RecordArgs,
    /// Leakage treatment (see predict).
    #[arg(long, value_name = "MODEL", default_value = "finite-record")]
    leakage: LeakageModel,
    /// True motion (see predict).
    #[arg(long, value_name = "MOTION.toml")]
    motion: Option<PathBuf>,
    #[command(flatten)]
    chart: ChartArgs,
}

#[derive(Args, Debug)]
#[command(allow_negative_numbers = true)]
struct PlotCompareArgs {
    #[command(flatten)]
    predict: PlotPredictArgs,
    /// Comparison devices, comma-separated: IEEE 952 device files or bundled names
    /// (adis16490, astrix-ns).
    #[arg(
        long,
        value_name = "DEV.toml,...",
        value_delimiter = ',',
        required = true
    )]
    devices: Vec<PathBuf>,
}

#[derive(Args, Debug)]
struct PlotJsonArgs {
    /// Saved outputs (`--format json`).
    #[arg(required = true, num_args = 1..)]
    files: Vec<PathBuf>,
    /// For a simulate file: validation (spectra, deviations, bounds), histograms (error
    /// distributions) or traces (time series; simulate with --traces).
    #[arg(long, value_name = "KIND", default_value = "validation")]
    figure: SimFigure,
    #[command(flatten)]
    chart: ChartArgs,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum SimFigure {
    Validation,
    Histograms,
    Traces,
}

#[derive(Args, Debug)]
struct ReproduceArgs {
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR", default_value = "reproduce")]
    out: PathBuf,
    /// Realizations per Monte Carlo run (the paper used 1000).
    #[arg(long, value_name = "R", default_value_t = 1000)]
    runs: usize,
    /// Seed of the first Monte Carlo run (the others use seed+1, seed+2).
    #[arg(long, value_name = "S", default_value_t = 1)]
    seed: u64,
}

#[derive(Args, Debug)]
struct OutputArgs {
    /// Output format: table (summary), json (everything) or csv (long form:
    /// quantity,axis,x_name,x,value,unit).
    #[arg(long, value_name = "FORMAT", default_value = "table")]
    format: Format,
    /// Write to this file (atomically) instead of standard output.
    #[arg(long, short, value_name = "PATH")]
    output: Option<PathBuf>,
}

/// The sensor array: the paper's cube of a given size, or an array file.
#[derive(Args, Debug)]
struct ArrayArgs {
    /// Half-size ℓ of the paper's cube in m (side 2ℓ) [default: 0.25].
    #[arg(long, value_name = "M", conflicts_with = "array")]
    half_size_m: Option<f64>,
    /// Sensor array file (TOML, N >= 6 sensors) instead of the cube.
    #[arg(long, value_name = "ARRAY.toml")]
    array: Option<PathBuf>,
}

impl ArrayArgs {
    fn resolve(&self) -> Result<SensorArray> {
        Ok(match &self.array {
            Some(p) => load_array(p)?,
            None => SensorArray::cube(self.half_size_m.unwrap_or(0.25)).map_err(|e| {
                anyhow!(e
                    .to_string()
                    .replace("invalid half_size_m", "invalid --half-size-m"))
            })?,
        })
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

impl RecordArgs {
    /// The record for `model` (read from `path`).
    fn resolve(&self, model: &AccelerometerModel, path: &Path) -> Result<Record> {
        let default = model.record;
        let fs = self
            .sample_rate_hz
            .or(default.map(|r| r.sample_rate_hz))
            .ok_or_else(|| {
                anyhow!(
                    "{}: no sample rate: give --sample-rate-hz or a [record] table in the model",
                    path.display()
                )
            })?;
        let t = self
            .duration_s
            .or(default.map(|r| r.duration_s))
            .ok_or_else(|| {
                anyhow!(
                    "{}: no record length: give --duration-s or a [record] table in the model",
                    path.display()
                )
            })?;
        Ok(Record::new(fs, t)?)
    }
}

/// The accelerometer model, array and record shared by predict, simulate and check.
#[derive(Args, Debug)]
struct ScenarioArgs {
    /// Accelerometer model (TOML file), or a bundled model's name: lf, hf, lf-thermal.
    model: PathBuf,
    #[command(flatten)]
    array: ArrayArgs,
    #[command(flatten)]
    record: RecordArgs,
    /// Multiply the accelerometer noise amplitude (ASD) by this factor.
    #[arg(long, value_name = "FACTOR", default_value_t = 1.0)]
    noise_scale: f64,
}

impl ScenarioArgs {
    fn resolve(&self) -> Result<(AccelerometerModel, SensorArray, Record)> {
        let model = load_model(&self.model)?.scaled(self.noise_scale)?;
        let record = self.record.resolve(&model, &self.model)?;
        Ok((model, self.array.resolve()?, record))
    }
}

#[derive(Args, Debug)]
#[command(allow_negative_numbers = true)]
struct PredictArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Leakage treatment: finite-record (angular-velocity error integrated from zero over
    /// the record) or stationary (hard cut at 1/T, as the paper's Figure 4).
    #[arg(long, value_name = "MODEL", default_value = "finite-record")]
    leakage: LeakageModel,
    /// Averaging times in s, comma-separated [default: 1,10,100 for the table; 1-2-5 per
    /// decade from 1/fs to T/4 otherwise].
    #[arg(long, value_name = "S,S,...", value_delimiter = ',')]
    tau_s: Option<Vec<f64>>,
    /// True motion (TOML sinusoids or CSV angular velocity, as simulate reads); adds the
    /// motion-induced term `linear_acceleration_motion_asd` [default: at rest].
    #[arg(long, value_name = "MOTION.toml")]
    motion: Option<PathBuf>,
    /// Spectra in the output: `all` (one point per bin k/T), N (averaged onto at most N
    /// log-spaced bands, with each band's edges), or `auto`: every bin up to 65536 bins,
    /// 4096 bands above. Allan deviations and bounds always use every bin.
    #[arg(long, value_name = "N|all|auto", default_value = "auto")]
    frequency_points: FrequencyPoints,
    #[command(flatten)]
    out: OutputArgs,
}

/// `--frequency-points`.
#[derive(Debug, Clone, Copy)]
enum FrequencyPoints {
    Auto,
    All,
    Bands(usize),
}

impl std::str::FromStr for FrequencyPoints {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "auto" => Ok(FrequencyPoints::Auto),
            "all" => Ok(FrequencyPoints::All),
            _ => match s.parse::<usize>() {
                Ok(n) if n >= 1 => Ok(FrequencyPoints::Bands(n)),
                _ => Err(format!(
                    "expected a number of bands >= 1, `all` or `auto`, got `{s}`"
                )),
            },
        }
    }
}

impl FrequencyPoints {
    /// Number of bands for a budget of `bins` bins (`None`: every bin).
    fn bands(self, bins: usize) -> Option<usize> {
        use gfins::propagation::bands::{AUTO_BANDS, AUTO_BANDS_ABOVE_BINS};
        match self {
            FrequencyPoints::All => None,
            FrequencyPoints::Bands(n) => Some(n),
            FrequencyPoints::Auto => (bins > AUTO_BANDS_ABOVE_BINS).then_some(AUTO_BANDS),
        }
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
}

impl MonteCarloArgs {
    fn settings(&self, record: Record) -> Result<SimulationSettings> {
        let mut s = SimulationSettings::new(record);
        s.runs = self.runs;
        s.seed = self.seed;
        s.tau_s = self.tau_s.clone();
        s.histogram_times_s = self.histogram_times_s.clone();
        s.trace_runs = self.traces;
        if let Some(seg) = self.segment_s {
            if !(seg.is_finite() && seg > 0.0) {
                return Err(anyhow!(
                    "invalid --segment-s: must be finite and > 0 s, got {seg}"
                ));
            }
            s.segment_len = Some((seg * record.sample_rate_hz).round() as usize);
        }
        if let Some(p) = &self.motion {
            s.motion = Some(read_motion(p, record.sample_rate_hz)?);
        }
        Ok(s)
    }

    fn pool(&self) -> Result<rayon::ThreadPool> {
        let mut b = rayon::ThreadPoolBuilder::new();
        if let Some(n) = self.threads {
            if n == 0 {
                return Err(anyhow!("invalid --threads: must be at least 1"));
            }
            b = b.num_threads(n);
        }
        Ok(b.build()?)
    }
}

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

#[derive(Args, Debug)]
#[command(allow_negative_numbers = true)]
struct SimulateArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    #[command(flatten)]
    mc: MonteCarloArgs,
    #[command(flatten)]
    out: OutputArgs,
}

#[derive(Args, Debug)]
#[command(allow_negative_numbers = true)]
struct CheckArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    #[command(flatten)]
    mc: MonteCarloArgs,
    /// Leakage treatment of the prediction (see predict).
    #[arg(long, value_name = "MODEL", default_value = "finite-record")]
    leakage: LeakageModel,
    /// Largest accepted |simulated/predicted − 1| for PSD bands.
    #[arg(long, value_name = "FRACTION", default_value_t = gfins::check::PSD_TOLERANCE)]
    tolerance: f64,
    /// Largest accepted |simulated/predicted − 1| for Allan deviations.
    #[arg(long, value_name = "FRACTION", default_value_t = gfins::check::ADEV_TOLERANCE)]
    adev_tolerance: f64,
    #[command(flatten)]
    out: OutputArgs,
}

#[derive(Args, Debug)]
#[command(allow_negative_numbers = true)]
struct PsdArgs {
    /// Series: one number per line, or a CSV file with a header (see --column).
    data: PathBuf,
    /// Sample rate in Hz.
    #[arg(long, value_name = "HZ")]
    sample_rate_hz: f64,
    /// Column of a CSV file with a header holding the series.
    #[arg(long, value_name = "NAME")]
    column: Option<String>,
    /// Welch segment length in s (Hann window, 50 % overlap) [default: the whole series].
    #[arg(long, value_name = "S")]
    segment_s: Option<f64>,
    #[command(flatten)]
    out: OutputArgs,
}

#[derive(Args, Debug)]
#[command(allow_negative_numbers = true)]
struct AdevArgs {
    /// Rate series: one number per line, or a CSV file with a header (see --column).
    data: PathBuf,
    /// Sample rate in Hz.
    #[arg(long, value_name = "HZ")]
    sample_rate_hz: f64,
    /// Column of a CSV file with a header holding the series.
    #[arg(long, value_name = "NAME")]
    column: Option<String>,
    /// Averaging times in s, comma-separated, rounded to multiples of 1/fs [default: octaves
    /// from 1/fs to N/(4 fs)].
    #[arg(long, value_name = "S,S,...", value_delimiter = ',')]
    tau_s: Option<Vec<f64>>,
    #[command(flatten)]
    out: OutputArgs,
}

/// Parses the arguments and runs; returns the exit code.
pub fn run() -> i32 {
    let cli = match Cli::try_parse() {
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
            let text = e.render().to_string();
            let first = text.lines().next().unwrap_or("error: invalid arguments");
            eprintln!("{first} (see gfins --help)");
            return 2;
        }
    };
    match dispatch(cli.command) {
        Ok(()) => 0,
        Err(e) => {
            // The context chain, each cause once (a gfins I/O error already names its cause).
            let mut msg = e.to_string();
            for cause in e.chain().skip(1) {
                let c = cause.to_string();
                if !msg.contains(&c) {
                    msg = format!("{msg}: {c}");
                }
            }
            eprintln!("error: {}", msg.replace('\n', " "));
            1
        }
    }
}

fn dispatch(cmd: Command) -> Result<()> {
    match cmd {
        Command::Predict(a) => cmd_predict(a),
        Command::Simulate(a) => cmd_simulate(a),
        Command::Check(a) => cmd_check(a),
        Command::Adev(a) => cmd_adev(a),
        Command::Psd(a) => cmd_psd(a),
        Command::Plot(p) => match p {
            PlotCommand::Predict(a) => cmd_plot_predict(a),
            PlotCommand::Compare(a) => cmd_plot_compare(a),
            PlotCommand::Json(a) => cmd_plot_json(a),
        },
        Command::Reproduce(a) => cmd_reproduce(a),
        Command::Models => cmd_models(),
    }
}

fn emit<R: Report>(report: &R, out: &OutputArgs) -> Result<()> {
    let text = render(report, out.format)?;
    match &out.output {
        Some(p) => write_atomic(p, text.as_bytes())?,
        None => {
            use std::io::Write;
            let mut stdout = std::io::stdout().lock();
            // A closed pipe (e.g. `| head`) is not an error worth a message.
            let _ = stdout.write_all(text.as_bytes());
        }
    }
    Ok(())
}

fn cmd_predict(a: PredictArgs) -> Result<()> {
    let (model, array, record) = a.scenario.resolve()?;
    let tau_s = match (&a.tau_s, a.out.format) {
        (Some(t), _) => Some(t.clone()),
        (None, Format::Table) => {
            let t: Vec<f64> = [1.0, 10.0, 100.0]
                .into_iter()
                .filter(|&t| record.check_tau(t).is_ok())
                .collect();
            (!t.is_empty()).then_some(t)
        }
        (None, _) => None,
    };
    let motion = a
        .motion
        .as_deref()
        .map(|p| read_motion(p, record.sample_rate_hz))
        .transpose()?;
    let settings = Settings {
        record,
        leakage: a.leakage,
        tau_s,
        motion,
    };
    let mut budget = predict(&model, &array, &settings)?;
    if let Some(n) = a.frequency_points.bands(budget.frequency_hz.len()) {
        budget = budget.banded(n);
    }
    budget.inputs.model_file = Some(a.scenario.model.display().to_string());
    budget.inputs.array_file = a
        .scenario
        .array
        .array
        .as_ref()
        .map(|p| p.display().to_string());
    emit(&budget, &a.out)
}

fn cmd_simulate(a: SimulateArgs) -> Result<()> {
    let (model, array, record) = a.scenario.resolve()?;
    let settings = a.mc.settings(record)?;
    let pb = progress_bar(settings.runs);
    let mut report = a.mc.pool()?.install(|| {
        simulate(&model, &array, &settings, &|done| {
            pb.set_position(done as u64)
        })
    })?;
    pb.finish_and_clear();
    report.inputs.model_file = Some(a.scenario.model.display().to_string());
    report.inputs.array_file = a
        .scenario
        .array
        .array
        .as_ref()
        .map(|p| p.display().to_string());
    report.inputs.motion_file = a.mc.motion.as_ref().map(|p| p.display().to_string());
    emit(&report, &a.out)
}

fn cmd_check(a: CheckArgs) -> Result<()> {
    let (model, array, record) = a.scenario.resolve()?;
    let settings = a.mc.settings(record)?;
    for (flag, v) in [
        ("--tolerance", a.tolerance),
        ("--adev-tolerance", a.adev_tolerance),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(anyhow!(
                "invalid {flag}: must be a finite fraction > 0, got {v}"
            ));
        }
    }
    let pb = progress_bar(settings.runs);
    let report = a.mc.pool()?.install(|| {
        gfins::check::check(
            &model,
            &array,
            &settings,
            a.leakage,
            a.tolerance,
            a.adev_tolerance,
            &|done| pb.set_position(done as u64),
        )
    })?;
    pb.finish_and_clear();
    emit(&report, &a.out)?;
    if report.pass {
        Ok(())
    } else {
        let failed = report.comparisons.iter().filter(|c| !c.pass).count();
        Err(anyhow!(
            "check failed: {failed} of {} comparisons outside the tolerance",
            report.comparisons.len()
        ))
    }
}

fn cmd_psd(a: PsdArgs) -> Result<()> {
    let y = read_series(&a.data, a.column.as_deref())?;
    check_sample_rate(a.sample_rate_hz)?;
    let seg = match a.segment_s {
        Some(s) if !(s.is_finite() && s > 0.0) => {
            return Err(anyhow!(
                "invalid --segment-s: must be finite and > 0 s, got {s}"
            ))
        }
        Some(s) => (s * a.sample_rate_hz).round() as usize,
        None => y.len(),
    };
    let (f, p) = gfins::psd::welch(&y, a.sample_rate_hz, seg).map_err(|e| {
        anyhow!(
            "{}: {}",
            a.data.display(),
            e.to_string().replace("segment_len", "--segment-s")
        )
    })?;
    let report = PsdReport {
        asd: p.iter().map(|v| v.sqrt()).collect(),
        frequency_hz: f,
        psd: p,
        segment_len: seg,
        inputs: data_inputs(&a.data, &a.column, a.sample_rate_hz, y.len()),
    };
    emit(&report, &a.out)
}

/// What a measured-series command (adev, psd) read, for its output.
fn data_inputs(file: &Path, column: &Option<String>, fs: f64, samples: usize) -> AdevInputs {
    AdevInputs {
        file: file.display().to_string(),
        column: column.clone(),
        sample_rate_hz: fs,
        samples,
    }
}

/// A motion file: TOML sinusoids, or a CSV angular velocity sampled at the record's rate.
fn read_motion(p: &Path, fs: f64) -> Result<gfins::motion::Motion> {
    let csv = p.extension().is_some_and(|e| e.eq_ignore_ascii_case("csv"));
    Ok(if csv {
        load_motion_csv(p, fs)?
    } else {
        load_motion(p)?
    })
}

fn check_sample_rate(fs: f64) -> Result<()> {
    if fs.is_finite() && fs > 0.0 {
        Ok(())
    } else {
        Err(anyhow!(
            "invalid --sample-rate-hz: must be finite and > 0 Hz, got {fs}"
        ))
    }
}

fn cmd_adev(a: AdevArgs) -> Result<()> {
    let y = read_series(&a.data, a.column.as_deref())?;
    check_sample_rate(a.sample_rate_hz)?;
    let taus = match &a.tau_s {
        Some(t) => t.clone(),
        None => {
            let mut t = Vec::new();
            let mut m = 1usize;
            while m <= (y.len() / 4).max(1) {
                t.push(m as f64 / a.sample_rate_hz);
                m *= 2;
            }
            t
        }
    };
    let dev = gfins::allan::overlapping_adev(&y, a.sample_rate_hz, &taus)
        .with_context(|| a.data.display().to_string())?;
    let report = AdevReport {
        tau_s: dev.tau_s,
        adev: dev.adev,
        inputs: data_inputs(&a.data, &a.column, a.sample_rate_hz, y.len()),
    };
    emit(&report, &a.out)
}

fn cmd_models() -> Result<()> {
    println!("{:<12} {:<24} {:<22} name", "model", "file", "record");
    for b in bundled_models() {
        let m = parse_model(b.text, b.path, Some(Path::new("models")))?;
        let rec = m.record.map_or("-".to_string(), |r| {
            format!("{} Hz, {} s", r.sample_rate_hz, r.duration_s)
        });
        println!("{:<12} {:<24} {:<22} {}", b.name, b.path, rec, m.name);
    }
    println!();
    println!("{:<12} {:<24} {:<22} name", "device", "file", "measures");
    for b in gfins::io::bundled_devices() {
        let d = gfins::io::parse_device(b.text, b.path)?;
        let what = match (&d.accelerometer, &d.gyro) {
            (Some(_), Some(_)) => "accelerometer, gyro",
            (Some(_), None) => "accelerometer",
            _ => "gyro",
        };
        println!("{:<12} {:<24} {:<22} {}", b.name, b.path, what, d.name);
    }
    Ok(())
}

/// Predicts every model of a plot command, each on its own record unless overridden.
fn plot_budgets(a: &PlotPredictArgs) -> Result<Vec<(String, serde_json::Value)>> {
    a.chart.check()?;
    let array = a.array.resolve()?;
    let mut out = Vec::new();
    for path in &a.models {
        let model = load_model(path)?;
        let record = a.record.resolve(&model, path)?;
        let motion = a
            .motion
            .as_deref()
            .map(|p| read_motion(p, record.sample_rate_hz))
            .transpose()?;
        let settings = Settings {
            record,
            leakage: a.leakage,
            tau_s: None,
            motion,
        };
        let budget =
            predict(&model, &array, &settings).with_context(|| path.display().to_string())?;
        let label = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("model")
            .to_uppercase();
        out.push((label, serde_json::to_value(&budget)?));
    }
    Ok(out)
}

fn entries<'a>(
    values: &'a [(String, serde_json::Value)],
    names: &[PathBuf],
) -> Vec<gfins::figures::Entry<'a>> {
    values
        .iter()
        .zip(names)
        .enumerate()
        .map(|(i, ((label, v), p))| gfins::figures::Entry {
            label: label.clone(),
            color: gfins::figures::model_color(&p.display().to_string(), i),
            value: v,
        })
        .collect()
}

fn save_chart(fig: &gfins::plot::Figure, chart: &ChartArgs) -> Result<()> {
    gfins::plot::save(fig, &chart.output)?;
    eprintln!("wrote {}", chart.output.display());
    Ok(())
}

fn cmd_plot_predict(a: PlotPredictArgs) -> Result<()> {
    let values = plot_budgets(&a)?;
    let e = entries(&values, &a.models);
    let title = a.chart.title.clone().unwrap_or_else(|| {
        format!(
            "GF-INS noise budget: {}",
            values
                .iter()
                .map(|v| v.0.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        )
    });
    save_chart(&gfins::figures::budget_figure(&title, &e)?, &a.chart)
}

fn cmd_plot_compare(a: PlotCompareArgs) -> Result<()> {
    a.predict.chart.check()?;
    let devices = a
        .devices
        .iter()
        .enumerate()
        .map(|(i, p)| {
            Ok((
                gfins::io::load_device(p)?,
                gfins::figures::device_color(&p.display().to_string(), i),
            ))
        })
        .collect::<Result<Vec<_>>>()?;
    let values = plot_budgets(&a.predict)?;
    let e = entries(&values, &a.predict.models);
    let title = a
        .predict
        .chart
        .title
        .clone()
        .unwrap_or_else(|| "Allan deviations: GF-INS against conventional sensors".into());
    save_chart(
        &gfins::figures::compare_figure(&title, &e, &devices)?,
        &a.predict.chart,
    )
}

fn cmd_plot_json(a: PlotJsonArgs) -> Result<()> {
    use gfins::figures::{output_kind, OutputKind};
    a.chart.check()?;
    let mut values = Vec::new();
    for p in &a.files {
        let text = std::fs::read_to_string(p).with_context(|| p.display().to_string())?;
        let v: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| anyhow!("{}:{}:{}: not JSON: {e}", p.display(), e.line(), e.column()))?;
        let kind = output_kind(&v).map_err(|e| anyhow!("{}: {e}", p.display()))?;
        let label = p
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("output")
            .to_string();
        values.push((p.clone(), kind, label, v));
    }
    let named = |e: gfins::Error, p: &Path| anyhow!("{}: {e}", p.display());
    let kinds: Vec<OutputKind> = values.iter().map(|v| v.1).collect();
    let fig = if kinds.iter().all(|k| *k == OutputKind::Predict) {
        let e: Vec<_> = values
            .iter()
            .enumerate()
            .map(|(i, (p, _, label, v))| gfins::figures::Entry {
                label: label.clone(),
                color: gfins::figures::model_color(&p.display().to_string(), i),
                value: v,
            })
            .collect();
        let title = a
            .chart
            .title
            .clone()
            .unwrap_or_else(|| "GF-INS noise budget".into());
        gfins::figures::budget_figure(&title, &e).map_err(|e| named(e, &values[0].0))?
    } else if kinds[0] == OutputKind::Simulate {
        if values.len() > 2 || (values.len() == 2 && kinds[1] != OutputKind::Predict) {
            return Err(anyhow!(
                "plot json: give one simulate file, optionally followed by one predict file"
            ));
        }
        let (p, _, label, v) = &values[0];
        let e = gfins::figures::Entry {
            label: label.clone(),
            color: gfins::figures::model_color(label, 0),
            value: v,
        };
        let title = a.chart.title.clone().unwrap_or_default();
        match a.figure {
            SimFigure::Validation => {
                gfins::figures::simulation_figure(&title, &e, values.get(1).map(|x| &x.3))
            }
            SimFigure::Histograms => gfins::figures::histogram_figure(&title, v),
            SimFigure::Traces => gfins::figures::trace_figure(&title, &e),
        }
        .map_err(|e| named(e, p))?
    } else if values.len() == 1 {
        let (p, kind, label, v) = &values[0];
        let title = a.chart.title.clone().unwrap_or_else(|| label.clone());
        gfins::figures::measured_figure(&title, v, *kind).map_err(|e| named(e, p))?
    } else {
        return Err(anyhow!(
            "plot json: give predict files, or one simulate file (and its predict file), or one              adev or psd file"
        ));
    };
    save_chart(&fig, &a.chart)
}

fn cmd_reproduce(a: ReproduceArgs) -> Result<()> {
    let settings = reproduce::ReproduceSettings {
        out_dir: a.out.clone(),
        runs: a.runs,
        seed: a.seed,
    };
    let start = std::time::Instant::now();
    let out = reproduce::reproduce(&settings, &|m| eprintln!("{m}"))?;
    eprintln!(
        "wrote {} figures and {} in {:.1} s",
        out.figures.len(),
        out.report.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
