//! Time-domain Monte Carlo simulator that checks the engine (paper Sections 3–4).
//!
//! Each realization `k` (stream [`crate::synthesis::rng::Stream::new`]`(seed, k)`):
//!
//! 1. draws independent coloured noise for every sensor from the same band-limited model the
//!    engine uses ([`crate::synthesis::noise::NoiseGenerator`]);
//! 2. forms the readings `A_i = u_i·(a + Ω̇×r_i + Ω×(Ω×r_i)) + n_i` from the true motion
//!    ([`crate::motion::Motion`], at rest by default; true Ω exact);
//! 3. runs the engine's estimator: `Ω̇̂_n = E_ω A_n + Ω̂_nᵀM_ωΩ̂_n`,
//!    `â_n = E_a A_n + Ω̂_nᵀM_aΩ̂_n`, with `Ω̂` integrated from the known `Ω̂_0 = Ω(0)` by the
//!    **trapezoidal rule** `Ω̂_{n+1} = Ω̂_n + Δt(Ω̇̂_n + Ω̇̂_{n+1})/2` (Heun predictor–corrector
//!    when `M_ω ≠ 0`, exact trapezoid for the cube where `M_ω = 0`);
//! 4. integrates the errors by the same rule: `e_Ω = Ω̂ − Ω_trap` (the truth integrated by the
//!    same rule, so the rule's own O(Δt²) error on the true motion is excluded), orientation
//!    `e_θ = ∫e_Ω` per axis (as the paper does), velocity `∫e_a` and position `∫∫e_a`;
//! 5. adds to the ensemble statistics: Welch PSD (Hann window, one segment = the whole record
//!    unless set) of the linear- and angular-acceleration errors, their per-run band averages,
//!    overlapping Allan variances of the linear-acceleration and angular-velocity errors, and
//!    `|e_p|`, `|e_θ|` at ~120 log-spaced output times and the signed errors at the histogram
//!    times.
//!
//! Realizations run in parallel (rayon) in waves of [`WAVE`]; each wave's results are added in
//! realization order, so the result is identical for any thread count. Memory is bounded by
//! the wave, the spectra and `R × (output times + histogram times)` scalars — never R × N.

// The per-sample loops index several arrays in step.
#![allow(clippy::needless_range_loop)]

mod strapdown;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::allan::time_domain::overlapping_avar_lags;
use crate::error::{Error, Result};
use crate::geometry::SensorArray;
use crate::motion::Motion;
use crate::propagation::Axes;
use crate::psd::SensorModels;
use crate::psd::{AccelerometerModel, Welch};
use crate::record::Record;
use crate::stats::{fitted_histogram, quantile_sorted, FittedHistogram};
use crate::synthesis::noise::{NoiseGenerator, NoiseScratch};
use crate::synthesis::rng::Stream;

/// Realizations per wave (a fixed number, so that summation order never depends on threads).
pub const WAVE: usize = 16;

/// Largest number of samples per realization accepted (2^25).
pub const MAX_SAMPLES: u64 = 1 << 25;

pub use crate::record::MAX_MEMORY_BYTES;

/// The memory a simulation needs, bytes, within ~20 %: the ideal readings and truth
/// (`8N(sensors + 9)`; callers add 18 to `sensors` for the strapdown navigator's true states
/// under a motion), per worker thread the noise and output series (`8N(sensors + 24)`),
/// and per realization the kept errors at the output and histogram times (48 bytes a kept
/// time; an output time counts three: nine |errors| and their sorted copies for the
/// percentiles, 144 bytes) and the traces. Computed in f64 so that no input overflows it.
pub fn memory_estimate_bytes(
    samples: u64,
    sensors: usize,
    threads: usize,
    runs: usize,
    kept_times: usize,
    trace_runs: usize,
    trace_points: usize,
) -> f64 {
    let n = samples as f64;
    let sensors = sensors as f64;
    8.0 * n * (sensors + 9.0)
        + threads as f64 * 8.0 * n * (sensors + 24.0)
        + runs as f64 * 48.0 * kept_times as f64
        + trace_runs.min(runs) as f64 * 48.0 * (trace_points as f64).min(n)
}

/// What to simulate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimulationSettings {
    /// Sample rate and record length.
    pub record: Record,
    /// Number of realizations R.
    pub runs: usize,
    /// Seed of the random streams.
    pub seed: u64,
    /// Averaging times in s (rounded to multiples of 1/fs); `None`: [`Record::default_taus`].
    pub tau_s: Option<Vec<f64>>,
    /// Welch segment length in samples; `None`: the whole record.
    pub segment_len: Option<usize>,
    /// Times at which histograms are made; `None`: T/8, T/4, T/2, T.
    pub histogram_times_s: Option<Vec<f64>>,
    /// True motion; `None`: at rest.
    pub motion: Option<Motion>,
    /// Keep the estimated linear and angular accelerations of the first `trace_runs`
    /// realizations as time series (for plots such as the paper's Figures 5 and 10).
    pub trace_runs: usize,
    /// Most points kept per trace (every ⌈N/trace_points⌉-th sample).
    pub trace_points: usize,
    /// Gravity, the Schuler loop and initial-condition errors ([`crate::navigation`]).
    pub navigation: crate::navigation::Navigation,
    /// With gravity, integrate the linear navigation error equations (the engine's,
    /// [`crate::navigation::Integrator`]) instead of simulating the strapdown navigator as
    /// built (the default; `strapdown` module): for comparison (`--linearized`).
    #[serde(default)]
    pub linearized: bool,
}

impl SimulationSettings {
    /// Defaults: 1000 runs, seed 1, at rest.
    pub fn new(record: Record) -> Self {
        SimulationSettings {
            record,
            runs: 1000,
            seed: 1,
            tau_s: None,
            segment_len: None,
            histogram_times_s: None,
            motion: None,
            trace_runs: 0,
            trace_points: 2000,
            navigation: Default::default(),
            linearized: false,
        }
    }

    /// Defaults (1000 runs, seed 1) in `scenario`: its record, τ, motion and navigation (a
    /// simulation has no leakage treatment to choose).
    pub fn in_scenario(scenario: crate::propagation::Scenario) -> Self {
        SimulationSettings {
            tau_s: scenario.tau_s,
            motion: scenario.motion,
            navigation: scenario.navigation,
            ..Self::new(scenario.record)
        }
    }
}

/// The estimated outputs of one realization over time (signal + error), decimated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Trace {
    /// Realization index.
    pub run: usize,
    /// Estimated linear acceleration, m/s².
    pub linear_acceleration_m_s2: Axes<Vec<f64>>,
    /// Estimated angular acceleration, rad/s².
    pub angular_acceleration_rad_s2: Axes<Vec<f64>>,
}

/// Mean and standard error of the mean of a per-run quantity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct MeanSem {
    /// Ensemble mean.
    pub mean: f64,
    /// Standard error of the mean (sample standard deviation / √R).
    pub sem: f64,
}

/// Per-run band averages of the PSD over `[lo_hz, hi_hz)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct PsdBand {
    /// Lower edge, Hz.
    pub lo_hz: f64,
    /// Upper edge, Hz.
    pub hi_hz: f64,
    /// Linear-acceleration error PSD, (m/s²)²/Hz.
    pub linear_acceleration_psd: Axes<MeanSem>,
    /// Angular-acceleration error PSD, (rad/s²)²/Hz.
    pub angular_acceleration_psd: Axes<MeanSem>,
}

/// Histograms of position and orientation errors at one time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct ErrorHistograms {
    /// Time, s.
    pub time_s: f64,
    /// Position error (m) per axis.
    pub position_error_m: Axes<FittedHistogram>,
    /// Orientation error (rad) per axis.
    pub orientation_error_rad: Axes<FittedHistogram>,
}

/// The standard errors of [`SimulationReport`]'s percentiles per axis and output time, from
/// the order statistics (distribution-free, so right for a heavy tail too): half the spread
/// between the sample quantiles at `p ∓ √(p(1 − p)/R)`, the ranks one binomial standard
/// deviation either side.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[non_exhaustive]
pub struct PercentileSem {
    /// Of `position_error_p50_m`, m.
    pub position_error_p50_m: Axes<Vec<f64>>,
    /// Of `position_error_p95_m`, m.
    pub position_error_p95_m: Axes<Vec<f64>>,
    /// Of `orientation_error_p50_rad`, rad.
    pub orientation_error_p50_rad: Axes<Vec<f64>>,
    /// Of `orientation_error_p95_rad`, rad.
    pub orientation_error_p95_rad: Axes<Vec<f64>>,
    /// Of `velocity_error_p50_m_s`, m/s.
    pub velocity_error_p50_m_s: Axes<Vec<f64>>,
    /// Of `velocity_error_p95_m_s`, m/s.
    pub velocity_error_p95_m_s: Axes<Vec<f64>>,
}

/// How the simulator integrates angular acceleration into angular velocity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Integration {
    /// Trapezoidal, with a Heun predictor-corrector step where an angular row carries
    /// quadratic terms in Ω.
    TrapezoidalHeun,
}

impl std::fmt::Display for Integration {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Integration::TrapezoidalHeun => {
                "trapezoidal (Heun predictor-corrector for angular quadratic terms)"
            }
        })
    }
}

/// Inputs echoed by a simulation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct SimulationInputs {
    /// Model file, when given (set by the caller).
    pub model_file: Option<String>,
    /// Array file, when given (set by the caller).
    pub array_file: Option<String>,
    /// Motion file, when given (set by the caller).
    pub motion_file: Option<String>,
    /// The model.
    pub model: AccelerometerModel,
    /// The array.
    pub array: SensorArray,
    /// Per-sensor models, when the sensors do not all have `model`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensor_models: Option<crate::psd::SensorModels>,
    /// Everything else.
    pub settings: SimulationSettings,
    /// Welch segment length used, samples.
    pub segment_len: usize,
    /// Integration rule.
    pub integration: Integration,
    /// The navigator on Earth was simulated as built (gravity, not `linearized`): attitude by
    /// exact rotation increments, the specific force resolved through it, the gravity model
    /// at the indicated position.
    #[serde(default)]
    pub strapdown: bool,
}

/// The result of a simulation. Spectra are ASDs of ensemble-mean Welch PSDs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct SimulationReport {
    /// Welch frequencies, Hz (from 0).
    pub frequency_hz: Vec<f64>,
    /// Linear-acceleration error ASD, m/s²/√Hz.
    pub linear_acceleration_asd: Axes<Vec<f64>>,
    /// Angular-acceleration error ASD, rad/s²/√Hz.
    pub angular_acceleration_asd: Axes<Vec<f64>>,
    /// Averaging times actually used, s.
    pub tau_s: Vec<f64>,
    /// Linear-acceleration Allan deviation, √(mean of per-run variances), m/s².
    pub linear_acceleration_adev: Axes<Vec<f64>>,
    /// Angular-velocity Allan deviation, rad/s.
    pub angular_velocity_adev: Axes<Vec<f64>>,
    /// Per-run Allan variances of linear acceleration, mean and standard error, (m/s²)².
    pub linear_acceleration_avar: Axes<Vec<MeanSem>>,
    /// Per-run Allan variances of angular velocity, (rad/s)².
    pub angular_velocity_avar: Axes<Vec<MeanSem>>,
    /// PSD band averages (3 per decade) with their standard errors.
    pub psd_bands: Vec<PsdBand>,
    /// Output times, s.
    pub time_s: Vec<f64>,
    /// Median |position error| per axis, m.
    pub position_error_p50_m: Axes<Vec<f64>>,
    /// 95th percentile of |position error| per axis, m.
    pub position_error_p95_m: Axes<Vec<f64>>,
    /// Median |orientation error| per axis, rad.
    pub orientation_error_p50_rad: Axes<Vec<f64>>,
    /// 95th percentile of |orientation error| per axis, rad.
    pub orientation_error_p95_rad: Axes<Vec<f64>>,
    /// Median |velocity error| per axis, m/s.
    #[serde(default)]
    pub velocity_error_p50_m_s: Axes<Vec<f64>>,
    /// 95th percentile of |velocity error| per axis, m/s.
    #[serde(default)]
    pub velocity_error_p95_m_s: Axes<Vec<f64>>,
    /// Standard errors of the percentiles above, from the order statistics.
    #[serde(default)]
    pub percentile_sem: PercentileSem,
    /// Histograms with Gaussian and Cauchy fits at the histogram times.
    pub histograms: Vec<ErrorHistograms>,
    /// Seed used.
    pub seed: u64,
    /// Number of realizations.
    pub runs: usize,
    /// Realizations that diverged and were left out of every statistic (the statistics are
    /// over `runs − diverged_runs`): an array whose angular rows feed the angular-velocity
    /// error back can blow up in finite time (docs/theory.md, feedback index).
    #[serde(default)]
    pub diverged_runs: usize,
    /// Feedback index κ = μ·σ_Ω·T with σ_Ω the simulated record rms of `|δΩ|` over the
    /// surviving realizations (0 without angular feedback).
    #[serde(default)]
    pub feedback_index: f64,
    /// Where the simulation is outside the first-order analysis' domain (one line each;
    /// always present, usually empty).
    #[serde(default)]
    pub warnings: Vec<String>,
    /// Times of the trace samples, s.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub trace_time_s: Vec<f64>,
    /// Time series of the first `trace_runs` realizations.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub traces: Vec<Trace>,
    /// Everything the simulation used.
    pub inputs: SimulationInputs,
}

/// Running sums for the realizations of one wave position, and the last one's per-time
/// values.
struct Slot {
    psd: [Vec<f64>; 6],
    band: Vec<[f64; 6]>,
    band_sq: Vec<[f64; 6]>,
    avar: [Vec<f64>; 6],
    avar_sq: [Vec<f64>; 6],
    /// |position|, |orientation| and |velocity| errors at the output times.
    out_abs: Vec<[f64; 9]>,
    hist: Vec<[f64; 6]>,
    trace: Option<[Vec<f64>; 6]>,
    /// The last realization diverged (nothing of it was added).
    diverged: bool,
    /// Sum over the slot's surviving realizations of the record mean of `|δΩ|²`.
    omega_ms: f64,
}

impl Slot {
    fn new(bins: usize, bands: usize, taus: usize) -> Self {
        Slot {
            psd: std::array::from_fn(|_| vec![0.0; bins]),
            band: vec![[0.0; 6]; bands],
            band_sq: vec![[0.0; 6]; bands],
            avar: std::array::from_fn(|_| vec![0.0; taus]),
            avar_sq: std::array::from_fn(|_| vec![0.0; taus]),
            out_abs: Vec::new(),
            hist: Vec::new(),
            trace: None,
            diverged: false,
            omega_ms: 0.0,
        }
    }
}

/// Shared, per-simulation data.
struct Plan {
    n: usize,
    dt: f64,
    fs: f64,
    generator: NoiseGenerator,
    /// Per-sensor models or common-mode noise: one generator per source (sensors, common).
    sources: Vec<(NoiseGenerator, Vec<usize>, bool)>,
    est: crate::geometry::Estimator,
    ideal: Vec<f64>,      // N × sensors, sample-major
    truth: Vec<[f64; 9]>, // a, Ω̇, Ω_trap per sample
    segment: usize,
    band_bins: Vec<(usize, usize)>,
    ms: Vec<usize>,
    out_idx: Vec<usize>,
    hist_idx: Vec<usize>,
    /// Feedback coefficient μ of the angular rows times Δt: a realization whose error's
    /// blow-up time `1/(μ|δΩ|)` falls below one sample has diverged.
    mu_dt: f64,
    at_rest: bool,
    trace_runs: usize,
    trace_stride: usize,
    /// Gravity, Schuler loop and initial errors.
    nav: crate::navigation::Navigation,
    /// The strapdown navigator on Earth (gravity, not linearized).
    earth: Option<EarthPlan>,
}

/// What the strapdown navigator needs beyond the error channels.
struct EarthPlan {
    gravity: strapdown::Gravity,
    /// The true state per sample under a motion (`None`: at rest at the start).
    truth: Option<Vec<strapdown::State>>,
    /// At rest: the estimator's outputs of the constant specific force's readings, added to
    /// every sample (`Σ_i E_ki·r_i`; zero under a motion, whose readings carry it).
    static_outputs: [f64; 6],
}

/// Runs the simulation; `progress` is called with the number of realizations done.
///
/// # Errors
/// [`Error::InvalidParameter`] for `runs` = 0, a τ outside `[1/fs, T/2]`, a segment length
/// outside `[2, N]`, a histogram time outside `(0, T]`, a motion frequency above fs/2;
/// [`Error::TooLarge`] beyond [`MAX_SAMPLES`] samples; errors of the model and array.
pub fn simulate(
    model: &AccelerometerModel,
    array: &SensorArray,
    settings: &SimulationSettings,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<SimulationReport> {
    simulate_sensors(
        &SensorModels::uniform(model, array.sensors().len()),
        array,
        settings,
        progress,
    )
}

/// [`simulate`] for sensors with their own models or common-mode noise
/// ([`crate::propagation::sources`]): each source draws its own realizations — one per sensor
/// for an independent part, one shared by its sensors for a common-mode part — and a sensor's
/// noise is the sum of its sources'. With one model for all and no common mode this is
/// [`simulate`] (the same streams).
///
/// # Errors
/// As [`simulate`]; [`Error::InvalidParameter`] when the assignment does not fit the array.
pub fn simulate_sensors(
    models: &SensorModels,
    array: &SensorArray,
    settings: &SimulationSettings,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<SimulationReport> {
    models.check(array)?;
    let model = &models.models[models.of_sensor[0]];
    let mixed = !models.is_uniform();
    let mut plan = make_plan(model, array, settings, mixed)?;
    if mixed {
        plan.sources = models
            .sources()?
            .into_iter()
            .map(|s| -> Result<_> {
                let band = s.model.band_limited(&settings.record)?;
                Ok((
                    NoiseGenerator::new(&band, &settings.record),
                    s.sensors,
                    s.common,
                ))
            })
            .collect::<Result<_>>()?;
    }
    let bins = plan.segment / 2 + 1;
    let nb = plan.band_bins.len();
    let nt = plan.ms.len();
    // One accumulator per position in a wave: realization k always adds into slot k mod
    // WAVE, in increasing k, and the slots are combined in slot order — a summation order
    // that does not depend on the number of threads.
    let mut slots: Vec<Slot> = (0..WAVE.min(settings.runs))
        .map(|_| Slot::new(bins, nb, nt))
        .collect();
    let mut out_abs: Vec<Vec<[f64; 9]>> = Vec::with_capacity(settings.runs);
    let mut hist_vals: Vec<Vec<[f64; 6]>> = Vec::with_capacity(settings.runs);
    let mut traces = Vec::new();
    let mut done = 0;
    let mut diverged = 0usize;
    while done < settings.runs {
        let this_wave = WAVE.min(settings.runs - done);
        slots[..this_wave].par_iter_mut().enumerate().for_each_init(
            || Workspace::new(&plan),
            |ws, (j, slot)| run_one(&plan, settings.seed, (done + j) as u64, ws, slot),
        );
        for slot in &mut slots[..this_wave] {
            if slot.diverged {
                diverged += 1;
                continue;
            }
            out_abs.push(std::mem::take(&mut slot.out_abs));
            hist_vals.push(std::mem::take(&mut slot.hist));
        }
        for (j, slot) in slots[..this_wave].iter_mut().enumerate() {
            if let Some([ax, ay, az, wx, wy, wz]) = slot.trace.take() {
                traces.push(Trace {
                    run: done + j,
                    linear_acceleration_m_s2: Axes {
                        x: ax,
                        y: ay,
                        z: az,
                    },
                    angular_acceleration_rad_s2: Axes {
                        x: wx,
                        y: wy,
                        z: wz,
                    },
                });
            }
        }
        done += this_wave;
        progress(done);
    }
    let mut psd_sum: [Vec<f64>; 6] = std::array::from_fn(|_| vec![0.0; bins]);
    let mut band_sum = vec![[0.0; 6]; nb];
    let mut band_sq = vec![[0.0; 6]; nb];
    let mut avar_sum: [Vec<f64>; 6] = std::array::from_fn(|_| vec![0.0; nt]);
    let mut avar_sq: [Vec<f64>; 6] = std::array::from_fn(|_| vec![0.0; nt]);
    for slot in &slots {
        for c in 0..6 {
            psd_sum[c]
                .iter_mut()
                .zip(&slot.psd[c])
                .for_each(|(a, b)| *a += b);
            for i in 0..nt {
                avar_sum[c][i] += slot.avar[c][i];
                avar_sq[c][i] += slot.avar_sq[c][i];
            }
        }
        for b in 0..nb {
            for c in 0..6 {
                band_sum[b][c] += slot.band[b][c];
                band_sq[b][c] += slot.band_sq[b][c];
            }
        }
    }
    let survivors = settings.runs - diverged;
    if diverged * 2 > settings.runs || survivors < 2 {
        return Err(Error::Diverged {
            diverged,
            runs: settings.runs,
            feedback_coefficient: plan.mu_dt / plan.dt,
        });
    }
    let r = survivors as f64;
    let omega_rms = (slots.iter().map(|s| s.omega_ms).sum::<f64>() / r).sqrt();
    let feedback_index = crate::geometry::feedback_index(
        plan.mu_dt / plan.dt,
        omega_rms,
        settings.record.duration_s(),
    );
    let mut warnings: Vec<String> = Vec::new();
    if diverged > 0 {
        warnings.push(format!(
            "{diverged} of {} realizations diverged (the angular-velocity estimate's error \
             reached a blow-up time below one sample: the angular rows' centripetal terms, \
             feedback coefficient {:.3}, feed it back into itself); every statistic is over the \
             {survivors} that did not, and describes them only",
            settings.runs,
            plan.mu_dt / plan.dt
        ));
    }
    if feedback_index > crate::geometry::FEEDBACK_INDEX_LIMIT {
        warnings.push(format!(
            "feedback index {feedback_index:.3} > {} (from the simulated angular-velocity \
             error, {omega_rms:.3e} rad/s rms): the first-order analysis of predict is outside \
             its domain for these inputs",
            crate::geometry::FEEDBACK_INDEX_LIMIT
        ));
    }
    let mean_sem = |s: f64, q: f64| {
        let mean = s / r;
        let var = if survivors > 1 {
            ((q - s * s / r) / (r - 1.0)).max(0.0)
        } else {
            0.0
        };
        MeanSem {
            mean,
            sem: (var / r).sqrt(),
        }
    };
    let welch = Welch::new(plan.segment, plan.fs);
    let freq = welch.frequencies_hz();
    let asd = |c: usize| -> Vec<f64> { psd_sum[c].iter().map(|v| (v / r).sqrt()).collect() };
    let adev = |c: usize| -> Vec<f64> { avar_sum[c].iter().map(|v| (v / r).sqrt()).collect() };
    let avar_ms = |c: usize| -> Vec<MeanSem> {
        (0..nt)
            .map(|i| mean_sem(avar_sum[c][i], avar_sq[c][i]))
            .collect()
    };
    let psd_bands = plan
        .band_bins
        .iter()
        .enumerate()
        .map(|(b, &(lo, hi))| PsdBand {
            lo_hz: freq[lo],
            hi_hz: if hi < freq.len() {
                freq[hi]
            } else {
                freq[freq.len() - 1]
            },
            linear_acceleration_psd: Axes::from_fn(|a| mean_sem(band_sum[b][a], band_sq[b][a])),
            angular_acceleration_psd: Axes::from_fn(|a| {
                mean_sem(band_sum[b][3 + a], band_sq[b][3 + a])
            }),
        })
        .collect();
    // Quantiles across runs at each output time, and their standard errors.
    let sorted: Vec<[Vec<f64>; 9]> = (0..plan.out_idx.len())
        .into_par_iter()
        .map(|t| {
            std::array::from_fn(|c| {
                let mut v: Vec<f64> = out_abs.iter().map(|run| run[t][c]).collect();
                v.sort_by(|a, b| a.total_cmp(b));
                v
            })
        })
        .collect();
    let quantiles = |c: usize, q: f64| -> Vec<f64> {
        sorted.iter().map(|v| quantile_sorted(&v[c], q)).collect()
    };
    let sem = |c: usize, q: f64| -> Vec<f64> {
        let d = (q * (1.0 - q) / r).sqrt();
        sorted
            .iter()
            .map(|v| {
                let hi = quantile_sorted(&v[c], (q + d).min(1.0));
                let lo = quantile_sorted(&v[c], (q - d).max(0.0));
                0.5 * (hi - lo)
            })
            .collect()
    };
    let histograms = plan
        .hist_idx
        .iter()
        .enumerate()
        .map(|(h, &idx)| {
            let col = |c: usize| -> Vec<f64> { hist_vals.iter().map(|run| run[h][c]).collect() };
            ErrorHistograms {
                time_s: idx as f64 * plan.dt,
                position_error_m: Axes::from_fn(|a| fitted_histogram(&col(a), 40)),
                orientation_error_rad: Axes::from_fn(|a| fitted_histogram(&col(3 + a), 40)),
            }
        })
        .collect();
    Ok(SimulationReport {
        linear_acceleration_asd: Axes::from_fn(asd),
        angular_acceleration_asd: Axes::from_fn(|a| asd(3 + a)),
        tau_s: plan.ms.iter().map(|&m| m as f64 / plan.fs).collect(),
        linear_acceleration_adev: Axes::from_fn(adev),
        angular_velocity_adev: Axes::from_fn(|a| adev(3 + a)),
        linear_acceleration_avar: Axes::from_fn(avar_ms),
        angular_velocity_avar: Axes::from_fn(|a| avar_ms(3 + a)),
        psd_bands,
        time_s: settings.record.output_times_s(),
        position_error_p50_m: Axes::from_fn(|a| quantiles(a, 0.5)),
        position_error_p95_m: Axes::from_fn(|a| quantiles(a, 0.95)),
        orientation_error_p50_rad: Axes::from_fn(|a| quantiles(3 + a, 0.5)),
        orientation_error_p95_rad: Axes::from_fn(|a| quantiles(3 + a, 0.95)),
        velocity_error_p50_m_s: Axes::from_fn(|a| quantiles(6 + a, 0.5)),
        velocity_error_p95_m_s: Axes::from_fn(|a| quantiles(6 + a, 0.95)),
        percentile_sem: PercentileSem {
            position_error_p50_m: Axes::from_fn(|a| sem(a, 0.5)),
            position_error_p95_m: Axes::from_fn(|a| sem(a, 0.95)),
            orientation_error_p50_rad: Axes::from_fn(|a| sem(3 + a, 0.5)),
            orientation_error_p95_rad: Axes::from_fn(|a| sem(3 + a, 0.95)),
            velocity_error_p50_m_s: Axes::from_fn(|a| sem(6 + a, 0.5)),
            velocity_error_p95_m_s: Axes::from_fn(|a| sem(6 + a, 0.95)),
        },
        histograms,
        trace_time_s: if traces.is_empty() {
            Vec::new()
        } else {
            (0..plan.n)
                .step_by(plan.trace_stride)
                .map(|i| i as f64 * plan.dt)
                .collect()
        },
        traces,
        frequency_hz: freq,
        seed: settings.seed,
        runs: settings.runs,
        diverged_runs: diverged,
        feedback_index,
        warnings,
        inputs: SimulationInputs {
            model_file: None,
            array_file: None,
            motion_file: None,
            model: model.clone(),
            array: array.clone(),
            sensor_models: (models.models.len() > 1 || !models.is_uniform())
                .then(|| models.clone()),
            settings: settings.clone(),
            segment_len: plan.segment,
            integration: Integration::TrapezoidalHeun,
            strapdown: plan.earth.is_some(),
        },
    })
}

/// The checks [`simulate`] makes before any work (settings, record, memory estimate), on their
/// own: a command that runs several simulations checks them all before starting the first.
///
/// # Errors
/// As [`simulate`] before it starts.
pub fn validate(
    model: &AccelerometerModel,
    array: &SensorArray,
    settings: &SimulationSettings,
) -> Result<()> {
    make_plan(model, array, settings, false).map(|_| ())
}

/// `sources`: per-sensor models or common-mode noise, whose draws need a second buffer of
/// `sensors` series per thread (counted in the memory estimate).
fn make_plan(
    model: &AccelerometerModel,
    array: &SensorArray,
    s: &SimulationSettings,
    sources: bool,
) -> Result<Plan> {
    let record = s.record;
    if s.runs < 2 {
        return Err(Error::invalid(
            "runs",
            format!(
                "need at least 2 realizations (spreads, standard errors and the error \
                 distributions' fits need two), got {}",
                s.runs
            ),
        ));
    }
    let n64 = record.samples();
    if n64 > MAX_SAMPLES {
        return Err(Error::TooLarge {
            unit: "samples",
            what: format!(
                "a simulated record of {} s at {} Hz",
                record.duration_s(),
                record.sample_rate_hz()
            ),
            needed: n64,
            limit: MAX_SAMPLES,
            hint: "lower `sample_rate_hz` or `duration_s`".into(),
        });
    }
    let n = n64 as usize;
    let fs = record.sample_rate_hz();
    let dt = 1.0 / fs;
    let band = model.band_limited(&record)?;
    let est = array.estimator()?;
    s.navigation.validate()?;
    crate::propagation::check_initial_rate_error(&est, &s.navigation)?;
    let generator = NoiseGenerator::new(&band, &record);
    let motion = s.motion.clone().unwrap_or_default();
    crate::propagation::check_motion(&motion, &record)?;
    let segment = s.segment_len.unwrap_or(n);
    if segment < 2 || segment > n {
        return Err(Error::invalid(
            "segment_len",
            format!("Welch segment must be 2..={n} samples, got {segment}"),
        ));
    }
    // The engine's rule (1/fs <= τ <= T/2), then each τ as a whole number of samples.
    let taus = record.averaging_times(s.tau_s.as_deref())?;
    let mut ms = Vec::new();
    for &t in &taus {
        let m = (t * fs).round();
        if !(t.is_finite() && m >= 1.0 && m <= (n / 2) as f64) {
            return Err(Error::invalid(
                "tau_s",
                format!(
                    "tau {t} s is outside what the record supports: [1/fs, N/(2 fs)] = [{}, {}] s",
                    dt,
                    (n / 2) as f64 * dt
                ),
            ));
        }
        ms.push(m as usize);
    }
    // Default times T/8, T/4, T/2 and the last sample, each at least one sample in (a short
    // record gets fewer, distinct times).
    let hist_times = s.histogram_times_s.clone().unwrap_or_else(|| {
        let t = record.duration_s();
        let mut v: Vec<f64> = [t / 8.0, t / 4.0, t / 2.0, (n - 1) as f64 * dt]
            .iter()
            .map(|&x| ((x * fs).round().max(1.0)) * dt)
            .collect();
        v.dedup();
        v
    });
    let mut hist_idx = Vec::new();
    for &t in &hist_times {
        let i = (t * fs).round();
        if !(t.is_finite() && i >= 1.0 && i <= (n - 1) as f64 + 0.5) {
            return Err(Error::invalid(
                "histogram_times_s",
                format!(
                    "time {t} s is outside the record (0, {}] s",
                    (n - 1) as f64 * dt
                ),
            ));
        }
        hist_idx.push((i as usize).min(n - 1));
    }
    let out_idx = record.output_indices();
    // The strapdown navigator under a motion keeps the true state per sample (18 values).
    let strapdown_truth = if s.navigation.gravity_m_s2.is_some()
        && !s.linearized
        && s.motion.as_ref().is_some_and(|m| !m.is_rest())
    {
        18
    } else {
        0
    };
    let need = memory_estimate_bytes(
        n64,
        array.sensors().len() * if sources { 2 } else { 1 } + strapdown_truth,
        rayon::current_num_threads(),
        s.runs,
        3 * out_idx.len() + hist_idx.len(),
        s.trace_runs,
        s.trace_points,
    );
    if need > MAX_MEMORY_BYTES as f64 {
        return Err(Error::TooLarge {
            unit: "bytes of memory",
            what: format!(
                "a simulation of {} runs of {n} samples on {} sensors",
                s.runs,
                array.sensors().len()
            ),
            needed: need.min(u64::MAX as f64) as u64,
            limit: MAX_MEMORY_BYTES,
            hint: "lower `runs`, `duration_s`, `sample_rate_hz` or `threads`".into(),
        });
    }
    // PSD bands: 3 per decade from the first non-zero bin to Nyquist.
    let df = fs / segment as f64;
    let bins = segment / 2 + 1;
    let mut band_bins = Vec::new();
    let mut lo_f = df;
    while lo_f < fs / 2.0 {
        let hi_f = lo_f * 10f64.powf(1.0 / 3.0);
        let lo = (lo_f / df).ceil() as usize;
        let hi = ((hi_f / df).ceil() as usize).min(bins);
        if hi > lo {
            band_bins.push((lo, hi));
        }
        lo_f = hi_f;
    }
    // Ideal readings and trapezoid-integrated truth.
    let sensors = array.sensors().len();
    // Read only under a motion (at rest the readings are the noise alone).
    let mut ideal = vec![0.0; if motion.is_rest() { 0 } else { n * sensors }];
    let mut truth = vec![[0.0; 9]; n];
    let mut w_trap = [0.0; 3];
    let mut prev_wd = motion.angular_acceleration(0.0);
    // On Earth, as built: the sensors read the true specific force (the motion's kinematics
    // minus gravity at the true centre, in body axes), and the truth carries it.
    let gravity = s
        .navigation
        .gravity_m_s2
        .filter(|_| !s.linearized)
        .and(strapdown::Gravity::of(&s.navigation));
    let mut earth_truth: Vec<strapdown::State> = Vec::new();
    let mut true_state: Option<strapdown::State> = None;
    let mut prev_w = [0.0; 3];
    for i in 0..n {
        let t = i as f64 * dt;
        let a = motion.linear_acceleration(t);
        let wd = motion.angular_acceleration(t);
        let w = motion.angular_velocity(t);
        if i > 0 {
            for c in 0..3 {
                w_trap[c] += 0.5 * dt * (prev_wd[c] + wd[c]);
            }
        }
        prev_wd = wd;
        let mut f = a;
        if let (Some(grav), false) = (&gravity, motion.is_rest()) {
            // The true body: attitude by the increments of its (trapezoid) rate, its centre
            // accelerated by the motion's linear acceleration; the specific force
            // `a − R_tᵀγ(p_t)`.
            let state = match true_state.as_mut() {
                None => {
                    let g0 = grav.at(&[0.0; 3]);
                    let f0: [f64; 3] = std::array::from_fn(|c| a[c] - g0[c]);
                    true_state.insert(strapdown::State::start(strapdown::IDENTITY, &f0, grav))
                }
                Some(st) => {
                    // The step wants the body-frame specific force after it; the truth's
                    // centre follows `R_t·a` whatever gravity is: step with the kinematic
                    // acceleration and no gravity.
                    st.step_kinematic(dt, &prev_w, &w_trap, &a);
                    st
                }
            };
            let gw = grav.at(&state.position);
            let gb = strapdown::mat_t_vec(&state.attitude, &gw);
            f = std::array::from_fn(|c| a[c] - gb[c]);
            earth_truth.push(*state);
        } else if gravity.is_some() {
            // At rest at the start: the specific force g·ẑ.
            let g0 = gravity.as_ref().map_or([0.0; 3], |g| g.at(&[0.0; 3]));
            f = std::array::from_fn(|c| a[c] - g0[c]);
        }
        prev_w = w_trap;
        if !motion.is_rest() {
            let r = array.readings(f, wd, w);
            ideal[i * sensors..(i + 1) * sensors].copy_from_slice(&r);
        }
        truth[i] = [
            f[0], f[1], f[2], wd[0], wd[1], wd[2], w_trap[0], w_trap[1], w_trap[2],
        ];
    }
    let earth = gravity.map(|gravity| {
        let static_outputs = if motion.is_rest() {
            let r = array.readings(
                truth[0][..3].try_into().unwrap_or([0.0; 3]),
                [0.0; 3],
                [0.0; 3],
            );
            std::array::from_fn(|k| (0..sensors).map(|i| est.weights[i][k] * r[i]).sum())
        } else {
            [0.0; 6]
        };
        EarthPlan {
            gravity,
            truth: (!motion.is_rest()).then_some(earth_truth),
            static_outputs,
        }
    });
    let mu_dt = est.feedback_coefficient() * dt;
    Ok(Plan {
        n,
        dt,
        fs,
        generator,
        sources: Vec::new(),
        est,
        ideal,
        truth,
        segment,
        band_bins,
        ms,
        out_idx,
        hist_idx,
        mu_dt,
        at_rest: motion.is_rest(),
        trace_runs: s.trace_runs.min(s.runs),
        trace_stride: n.div_ceil(s.trace_points.max(1)),
        nav: s.navigation,
        earth,
    })
}

/// Per-thread buffers.
struct Workspace {
    noise: Vec<Vec<f64>>,
    source: Vec<Vec<f64>>, // one source's draws (per-sensor models, common mode)
    scratch: NoiseScratch,
    linear: [Vec<f64>; 6], // E·A per output
    series: [Vec<f64>; 6], // e_a (3), e_Ω̇ (3)
    omega_err: [Vec<f64>; 3],
    welch: Welch,
    psd_run: Vec<f64>,
    phase: Vec<f64>,
}

impl Workspace {
    fn new(plan: &Plan) -> Self {
        let n = plan.n;
        Workspace {
            noise: vec![vec![0.0; n]; plan.est.weights.len()],
            source: if plan.sources.is_empty() {
                Vec::new()
            } else {
                vec![vec![0.0; n]; plan.est.weights.len()]
            },
            scratch: NoiseScratch::default(),
            linear: std::array::from_fn(|_| vec![0.0; n]),
            series: std::array::from_fn(|_| vec![0.0; n]),
            omega_err: std::array::from_fn(|_| vec![0.0; n]),
            welch: Welch::new(plan.segment, plan.fs),
            psd_run: vec![0.0; plan.segment / 2 + 1],
            phase: Vec::with_capacity(n + 1),
        }
    }
}

fn run_one(plan: &Plan, seed: u64, k: u64, ws: &mut Workspace, slot: &mut Slot) {
    let n = plan.n;
    let dt = plan.dt;
    let sensors = plan.est.weights.len();
    let mut rng = Stream::new(seed, k);
    if plan.sources.is_empty() {
        plan.generator
            .generate(&mut rng, &mut ws.scratch, &mut ws.noise);
    } else {
        ws.noise.iter_mut().flatten().for_each(|v| *v = 0.0);
        for (generator, sensors, common) in &plan.sources {
            let draws = if *common { 1 } else { sensors.len() };
            generator.generate(&mut rng, &mut ws.scratch, &mut ws.source[..draws]);
            for (j, &i) in sensors.iter().enumerate() {
                let draw = &ws.source[if *common { 0 } else { j }];
                ws.noise[i].iter_mut().zip(draw).for_each(|(a, b)| *a += b);
            }
        }
    }
    let e = &plan.est.weights;
    // Linear part of the estimator for the whole record, output by output (vectorised):
    // lin_k = Σ_i E_ki (ideal_i + n_i).
    for k in 0..6 {
        let out = &mut ws.linear[k];
        out.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..sensors {
            let w = e[i][k];
            for (o, x) in out.iter_mut().zip(&ws.noise[i]) {
                *o += w * x;
            }
            if !plan.at_rest {
                for (n, o) in out.iter_mut().enumerate() {
                    *o += w * plan.ideal[n * sensors + i];
                }
            }
        }
        if let Some(e) = plan.earth.as_ref().filter(|e| e.static_outputs[k] != 0.0) {
            out.iter_mut().for_each(|o| *o += e.static_outputs[k]);
        }
    }
    let mut lin = [0.0; 6];
    let mut w_hat: [f64; 3] = plan.truth[0][6..9].try_into().unwrap_or([0.0; 3]);
    let nav = &plan.nav;
    let mut theta = [0.0f64; 3];
    if nav.initial_angular_velocity_error_rad_s > 0.0 || nav.initial_tilt_error_rad > 0.0 {
        // Initial errors from their own stream (the noise is the same with and without).
        let mut ic = Stream::new(seed, k | 1 << 63);
        for w in &mut w_hat {
            *w += nav.initial_angular_velocity_error_rad_s * ic.normal();
        }
        for th in &mut theta[..2] {
            *th = nav.initial_tilt_error_rad * ic.normal();
        }
    }
    let nav_step = crate::navigation::Integrator::new(nav, dt);
    let nav_on = nav.is_active();
    // The strapdown navigator and the truth at rest (under a motion the plan's).
    let mut strap: Option<(strapdown::State, strapdown::State)> = None;
    let mut w_hat_prev = w_hat;
    let mut stepper = crate::geometry::EstimatorStepper::new(&plan.est, dt, w_hat);
    let mut pos = [[0.0f64; 3]; 2]; // velocity and position errors
    let mut prev_ea = [0.0; 3];
    let mut prev_ew = [0.0; 3];
    let mut out_abs = Vec::with_capacity(plan.out_idx.len());
    let mut hist = Vec::with_capacity(plan.hist_idx.len());
    let mut next_out = 0;
    let mut hist_at: Vec<(usize, usize)> = plan.hist_idx.iter().copied().enumerate().collect();
    hist_at.sort_by_key(|&(_, i)| i);
    let mut hist_vals = vec![[0.0; 6]; plan.hist_idx.len()];
    let mut next_hist = 0;
    let mut omega_ms = 0.0;
    slot.diverged = false;
    for idx in 0..n {
        for k in 0..6 {
            lin[k] = ws.linear[k][idx];
        }
        // The estimator as built (trapezoid for Ω̂; Heun for quadratic angular rows).
        let (a_hat, wd, w) = stepper.step(&lin);
        w_hat = w;
        let truth = &plan.truth[idx];
        let mut ea = [0.0; 3];
        let mut ew = [0.0; 3];
        for c in 0..3 {
            ea[c] = a_hat[c] - truth[c];
            ew[c] = w_hat[c] - truth[6 + c];
            ws.series[c][idx] = ea[c];
            ws.series[3 + c][idx] = wd[c] - truth[3 + c];
            ws.omega_err[c][idx] = ew[c];
        }
        let ew2 = ew[0] * ew[0] + ew[1] * ew[1] + ew[2] * ew[2];
        // Diverged (arrays with angular feedback only; elsewhere a non-finite value is an
        // overflow, reported as such): not finite, or the error's blow-up time is below one
        // sample.
        if plan.mu_dt > 0.0
            && (!(ew2.is_finite() && ea.iter().all(|v| v.is_finite()))
                || plan.mu_dt * ew2.sqrt() >= 1.0)
        {
            slot.diverged = true;
            slot.out_abs = Vec::new();
            slot.hist = Vec::new();
            slot.trace = None;
            return;
        }
        omega_ms += ew2;
        if let Some(earth) = &plan.earth {
            // As built: the navigator's own specific-force estimate and rate, against the truth.
            let fb: [f64; 3] = std::array::from_fn(|c| ea[c] + truth[c]);
            let true_at =
                |i: usize, rest: &strapdown::State| earth.truth.as_ref().map_or(*rest, |t| t[i]);
            match strap.as_mut() {
                None => {
                    let rest = strapdown::State::start(
                        strapdown::IDENTITY,
                        &[truth[0], truth[1], truth[2]],
                        &earth.gravity,
                    );
                    let t0 = true_at(0, &rest);
                    let tilt = strapdown::exp_so3(&[theta[0], theta[1], 0.0]);
                    let r0 = strapdown::mat_mul(&tilt, &t0.attitude);
                    strap = Some((strapdown::State::start(r0, &fb, &earth.gravity), rest));
                }
                Some((s, _)) => s.step(dt, &w_hat_prev, &w_hat, &fb, &earth.gravity),
            }
            w_hat_prev = w_hat;
            let at_output = (next_out < plan.out_idx.len() && plan.out_idx[next_out] == idx)
                || (next_hist < hist_at.len() && hist_at[next_hist].1 == idx);
            if at_output {
                if let Some((s, rest)) = &strap {
                    let t = true_at(idx, rest);
                    pos = s.navigation_error(&t, &earth.gravity);
                    theta = s.orientation_error(&t, &earth.gravity);
                }
            }
        } else if idx > 0 && nav_on {
            nav_step.step(&mut pos, &mut theta, [prev_ea, ea], [prev_ew, ew]);
        } else if idx > 0 {
            for c in 0..3 {
                let v_prev = pos[0][c];
                pos[0][c] += 0.5 * dt * (prev_ea[c] + ea[c]);
                pos[1][c] += 0.5 * dt * (v_prev + pos[0][c]);
                theta[c] += 0.5 * dt * (prev_ew[c] + ew[c]);
            }
        }
        prev_ea = ea;
        prev_ew = ew;
        while next_out < plan.out_idx.len() && plan.out_idx[next_out] == idx {
            out_abs.push([
                pos[1][0].abs(),
                pos[1][1].abs(),
                pos[1][2].abs(),
                theta[0].abs(),
                theta[1].abs(),
                theta[2].abs(),
                pos[0][0].abs(),
                pos[0][1].abs(),
                pos[0][2].abs(),
            ]);
            next_out += 1;
        }
        while next_hist < hist_at.len() && hist_at[next_hist].1 == idx {
            hist_vals[hist_at[next_hist].0] = [
                pos[1][0], pos[1][1], pos[1][2], theta[0], theta[1], theta[2],
            ];
            next_hist += 1;
        }
    }
    hist.extend_from_slice(&hist_vals);
    slot.trace = ((k as usize) < plan.trace_runs).then(|| {
        std::array::from_fn(|c| {
            // series holds errors; the estimate is error + truth (a for c < 3, Ω̇ above).
            (0..n)
                .step_by(plan.trace_stride)
                .map(|i| ws.series[c][i] + plan.truth[i][c])
                .collect()
        })
    });
    for c in 0..6 {
        let p = &mut ws.psd_run;
        p.iter_mut().for_each(|v| *v = 0.0);
        ws.welch.accumulate(&ws.series[c], p);
        slot.psd[c]
            .iter_mut()
            .zip(p.iter())
            .for_each(|(a, b)| *a += b);
        for (b, &(lo, hi)) in plan.band_bins.iter().enumerate() {
            let v = p[lo..hi].iter().sum::<f64>() / (hi - lo) as f64;
            slot.band[b][c] += v;
            slot.band_sq[b][c] += v * v;
        }
        let y = if c < 3 {
            &ws.series[c]
        } else {
            &ws.omega_err[c - 3]
        };
        let av = overlapping_avar_lags(y, plan.fs, &plan.ms, &mut ws.phase);
        for (i, v) in av.into_iter().enumerate() {
            slot.avar[c][i] += v;
            slot.avar_sq[c][i] += v * v;
        }
    }
    slot.out_abs = out_abs;
    slot.hist = hist;
    slot.omega_ms += omega_ms / n as f64;
}
