//! The frequency-domain noise-propagation engine (paper Eqs. 6–11, corrected where noted).
//!
//! Inputs: an [`AccelerometerModel`] (one-sided PSD `G_n`, identical and uncorrelated for all
//! sensors), a [`SensorArray`] and a [`Record`] (fs, T). Outputs: a [`NoiseBudget`].
//!
//! * **Direct terms.** Output `k` of the estimator is `Σ_i E_ki A_i`, so its PSD is
//!   `P_kk·G_n` with `P = E Eᵀ` (for the cube: `1/(2ℓ²)` on angular rows — Eq. 6 prints
//!   `1/(8ℓ²)`, 4× low — and `1/2` on linear rows).
//! * **Angular velocity** (Eq. 11): `G_Ω,ab(f) = C_ab·g(f)`, `g = G_n/(2πf)²`, `C` the angular
//!   block of `P`.
//! * **Leakage** (Eqs. 9–10, generalised): output `k` carries `Ω̂ᵀM_kΩ̂`; for Gaussian angular
//!   velocity errors (Isserlis) its one-sided PSD is `tr(M_k C M_k C)·(ĝ*ĝ)(f)` with ĝ the
//!   even extension of the unit spectrum — for the cube `(ℓ²/4ℓ⁴)·(ĝ*ĝ)/2 ·2`, i.e. the
//!   second term of Eq. 9. The convolution runs on the record's grid `f_k = k/T`
//!   ([`convolution::Convolver::even_autoconvolution`]).
//! * **Finite record** ([`LeakageModel::FiniteRecord`], default). The angular-velocity error is
//!   integrated noise that starts at zero, so its record-averaged variance is
//!   `V̄ = ∫ G_n(f)·(1 − sinc(2fT))/(2π²f²) df`, most of it below 1/T. The grid carries the part
//!   above `1/(2T)` as bin averages of `g`; the rest, `V₀ = V̄ − Σ_k ḡ_k Δf`, is a
//!   zero-frequency component (a bin at f = 0 of weight 2V₀ in ĝ). Convolving puts `4V₀·g(f)`
//!   into the leakage — the dominant part — and conserves the variance of the error exactly.
//! * **Stationary** ([`LeakageModel::Stationary`]): no zero-frequency component and a hard
//!   cut of g at 1/T: what the paper's Figure 4 shows.
//! * **Allan deviations** of model-defined terms are exact integrals (quadrature); of the
//!   leakage, the grid rule over its PSD. Direct and leakage terms are uncorrelated (odd
//!   Gaussian moments vanish), so their Allan variances add.

pub mod bands;
pub mod convolution;
mod engine;
mod motion;
mod position_distribution;
pub mod sources;
mod structure;
mod vertical;
mod windowed;

use std::f64::consts::PI;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::allan::Sampling;
use crate::error::{Error, Result};
use crate::geometry::SensorArray;
use crate::psd::{AccelerometerModel, BandLimitedModel, Psd};
use crate::quad::{Kernel, TimeWeight};
use crate::record::Record;
use convolution::Convolver;
pub use engine::{BudgetOptions, Design, Predictor};

/// The exact finite-record periodogram is used from bin 1 up to the first bin ≥
/// `EXACT_BINS_MIN` where it agrees with the local form to `EXACT_MATCH`, at most
/// `EXACT_BINS_MAX`.
const EXACT_BINS_MIN: usize = 16;
const EXACT_BINS_MAX: usize = 2048;
const EXACT_MATCH: f64 = 2e-3;
/// Largest record (samples) for which the exact finite-record periodogram is computed
/// (2^20: ≈ 300 MB of work space).
pub const EXACT_MAX_SAMPLES: u64 = 1 << 20;

pub use crate::stats::{crossing_time_s, P95_FACTOR};

/// How the leakage convolution treats the finite record.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum LeakageModel {
    /// Angular-velocity error integrated from zero over the record: its sub-1/T variance is
    /// a zero-frequency component (default; validated against simulation).
    #[default]
    FiniteRecord,
    /// Stationary spectra with a hard cut at 1/T, as the paper's Figure 4.
    Stationary,
}

/// One body axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    /// x.
    X,
    /// y.
    Y,
    /// z.
    Z,
}

impl Axis {
    /// x, y, z in index order.
    pub const ALL: [Axis; 3] = [Axis::X, Axis::Y, Axis::Z];

    /// `x`, `y` or `z`.
    pub fn as_str(self) -> &'static str {
        match self {
            Axis::X => "x",
            Axis::Y => "y",
            Axis::Z => "z",
        }
    }

    /// 0, 1 or 2.
    pub fn index(self) -> usize {
        self as usize
    }
}

impl std::fmt::Display for Axis {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A per-axis triple.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Axes<T> {
    /// x axis.
    pub x: T,
    /// y axis.
    pub y: T,
    /// z axis.
    pub z: T,
}

impl<T> From<[T; 3]> for Axes<T> {
    /// `[x, y, z]`.
    fn from([x, y, z]: [T; 3]) -> Self {
        Axes { x, y, z }
    }
}

impl<T> Axes<T> {
    /// From a function of the axis index 0, 1, 2.
    pub fn from_fn(mut f: impl FnMut(usize) -> T) -> Self {
        Axes {
            x: f(0),
            y: f(1),
            z: f(2),
        }
    }

    /// The axis with index 0, 1 or 2.
    pub fn get(&self, i: usize) -> &T {
        match i {
            0 => &self.x,
            1 => &self.y,
            _ => &self.z,
        }
    }
}

/// The scenario a design is predicted (or simulated) in: the record, the leakage treatment,
/// the averaging times, the true motion, and navigation on Earth (gravity, the Schuler loop,
/// initial errors). [`crate::spec::ScenarioSpec`] builds one from files and options, as every
/// command and the Python package do.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scenario {
    /// Sample rate and record length.
    pub record: Record,
    /// Finite-record or stationary leakage.
    pub leakage: LeakageModel,
    /// Averaging times in s; `None` for [`Record::default_taus`].
    pub tau_s: Option<Vec<f64>>,
    /// True motion (sinusoids of angular acceleration); `None`: at rest.
    #[serde(default)]
    pub motion: Option<crate::motion::Motion>,
    /// Gravity, the Schuler loop and initial-condition errors ([`crate::navigation`];
    /// default: none, as the paper).
    #[serde(default)]
    pub navigation: crate::navigation::Navigation,
}

/// The former name of [`Scenario`].
#[doc(hidden)]
pub type Settings = Scenario;

impl Scenario {
    /// Finite-record leakage, default τ.
    pub fn new(record: Record) -> Self {
        Scenario {
            record,
            leakage: LeakageModel::default(),
            tau_s: None,
            motion: None,
            navigation: Default::default(),
        }
    }
}

/// Every parameter a prediction used, echoed in its output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct Inputs {
    /// The model file, when the prediction came from one (set by the caller).
    pub model_file: Option<String>,
    /// The array file, when one was given (set by the caller).
    pub array_file: Option<String>,
    /// The accelerometer model.
    pub model: AccelerometerModel,
    /// The sensor array.
    pub array: SensorArray,
    /// Sample rate in Hz.
    pub sample_rate_hz: f64,
    /// Record length in s.
    pub duration_s: f64,
    /// Leakage treatment.
    pub leakage: LeakageModel,
    /// Frequency resolution 1/T of the grid in Hz.
    pub resolution_hz: f64,
    /// Spectra averaged onto at most this many log-spaced bands ([`NoiseBudget::banded`]);
    /// `None`: one point per bin.
    pub frequency_points: Option<usize>,
    /// Lowest frequency of each model term after resolution, Hz.
    pub term_lowest_frequency_hz: Vec<f64>,
    /// Highest frequency of each model term after resolution, Hz.
    pub term_highest_frequency_hz: Vec<f64>,
    /// Condition number of the array's design matrix.
    pub condition_number: f64,
    /// Finite record: the leakage spectrum is the exact expected Hann periodogram up to this
    /// frequency (Hz) and the local form `(ĝ*ĝ) + 4V₀ḡ` above, where the two agree to 2e-3.
    pub leakage_exact_below_hz: Option<f64>,
    /// Gravity, m/s² (`--gravity`; absent: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity_m_s2: Option<f64>,
    /// Whether the Schuler loop (and the vertical channel's 2g/R) is on.
    #[serde(default)]
    pub schuler: bool,
    /// Standard deviation of the initial angular-velocity error per axis, rad/s.
    #[serde(default)]
    pub initial_angular_velocity_error_rad_s: f64,
    /// Standard deviation of the initial tilt error about x and y, rad.
    #[serde(default)]
    pub initial_tilt_error_rad: f64,
    /// Noise gain matrix `P = E Eᵀ` (outputs `[a_x, a_y, a_z, Ω̇_x, Ω̇_y, Ω̇_z]`): the
    /// cross-spectrum of outputs k and l is `P_kl·G_n` for identical, independent sensors.
    pub gain_matrix: [[f64; 6]; 6],
    /// Per-sensor models, when the sensors do not all have `model` ([`sources`]); `model` is
    /// then the command's model, and `accelerometer_asd` the root of the sensors' mean PSD.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensor_models: Option<sources::SensorModels>,
}

/// The predicted noise of a gyro-free INS. Spectra are ASDs (√ of one-sided PSDs) on
/// `frequency_hz = k/T, k = 1..=floor(fs·T/2)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct NoiseBudget {
    /// Frequencies in Hz: the bins `k/T`, or with [`NoiseBudget::banded`] the mean frequency
    /// of each band's bins.
    pub frequency_hz: Vec<f64>,
    /// Lower edge of each band, Hz (banded budgets only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frequency_band_lower_hz: Option<Vec<f64>>,
    /// Upper edge of each band, Hz (banded budgets only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frequency_band_upper_hz: Option<Vec<f64>>,
    /// Single-accelerometer ASD, m/s²/√Hz.
    pub accelerometer_asd: Vec<f64>,
    /// The single accelerometer's noise components ([`crate::psd::Term::component`]: a
    /// resonator's `thermal`, `read-out`, `read-out 1/f excess`; IEEE 952 coefficients; one
    /// per unlabelled term), each an ASD on `frequency_hz`, m/s²/√Hz; their PSDs sum to
    /// `accelerometer_asd`². Empty when the sensors have different models.
    #[serde(default)]
    pub accelerometer_components: Vec<AccelerometerComponent>,
    /// Angular-acceleration error ASD, rad/s²/√Hz.
    pub angular_acceleration_asd: Axes<Vec<f64>>,
    /// Angular-velocity error ASD, rad/s/√Hz.
    pub angular_velocity_asd: Axes<Vec<f64>>,
    /// Linear-acceleration error ASD, direct + leakage, m/s²/√Hz.
    pub linear_acceleration_asd: Axes<Vec<f64>>,
    /// Direct (linear-combination) part, m/s²/√Hz.
    pub linear_acceleration_direct_asd: Axes<Vec<f64>>,
    /// Leakage (centripetal-correction) part, m/s²/√Hz.
    pub linear_acceleration_leakage_asd: Axes<Vec<f64>>,
    /// Motion up-conversion part (present with a motion), m/s²/√Hz.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub linear_acceleration_motion_asd: Option<Axes<Vec<f64>>>,
    /// Averaging times in s.
    pub tau_s: Vec<f64>,
    /// Linear-acceleration Allan deviation, m/s².
    pub linear_acceleration_adev: Axes<Vec<f64>>,
    /// Angular-velocity Allan deviation, rad/s.
    pub angular_velocity_adev: Axes<Vec<f64>>,
    /// Angular-acceleration Allan deviation, rad/s².
    pub angular_acceleration_adev: Axes<Vec<f64>>,
    /// The 68.3 % interval one record of this length would show around the predicted
    /// deviations ([`crate::allan::confidence::predicted_interval`]).
    #[serde(flatten)]
    pub adev_intervals: Option<AdevIntervals>,
    /// Highest frequency at which the leakage PSD reaches the direct PSD (None: never on the
    /// grid), Hz.
    pub leakage_crossover_hz: Axes<Option<f64>>,
    /// First time at which the leakage's rms in the linear acceleration reaches the direct
    /// term's, s (None: not within the record, or no quadratic term): the leakage `nᵀM_k n`
    /// with the angular-velocity error `n` of covariance `Σ(t) = C·v(t)` integrated from zero
    /// (`v` the single-integral kernel, as the bounds), rms `√(2tr(M_kΣM_kΣ) + tr(M_kΣ)²)`,
    /// against `√(P_kk·Σ_k G_n(f_k)Δf)`, the direct term's rms in the record's band.
    #[serde(default)]
    pub leakage_onset_s: Axes<Option<f64>>,
    /// Times of the position and orientation bounds, s.
    pub time_s: Vec<f64>,
    /// 95 % bound of |position error| per axis, m. Where `position_error_includes_leakage`,
    /// the 95th percentile of the direct (Gaussian) part plus the leakage's double integral, a
    /// generalised chi-square (theory.md §7); otherwise `position_error_direct_p95_m`.
    pub position_error_p95_m: Axes<Vec<f64>>,
    /// Median |position error| per axis, m (as `position_error_p95_m`).
    #[serde(default)]
    pub position_error_p50_m: Axes<Vec<f64>>,
    /// 95 % bound of the direct (Gaussian) part alone, m: `1.96·σ_p(t)`,
    /// `σ_p² = P_aa ∫ G_n(f)·|∫₀ᵗ(t − u)e^{2πifu}du|² df` (with gravity or initial errors,
    /// of the navigation error equations of theory.md §13).
    #[serde(default)]
    pub position_error_direct_p95_m: Axes<Vec<f64>>,
    /// Whether the position and velocity bounds include the leakage: the finite-record
    /// treatment of a record of at most 2^20 samples, without gravity or initial errors, one
    /// noise source.
    #[serde(default)]
    pub position_error_includes_leakage: bool,
    /// The first output time at which the position error is no longer Gaussian per axis, s:
    /// where its tail ratio `p95/p50` (of `position_error_p95_m` and `position_error_p50_m`)
    /// departs by more than 10 % ([`NON_GAUSSIAN_LIMIT`]) from a zero-mean Gaussian's,
    /// 1.96/0.6745 = 2.906 (a quantile measure of kurtosis, robust where the moments of a
    /// Cauchy-like tail are not). None when it holds at every output time or the leakage is
    /// not included.
    #[serde(default)]
    pub position_error_non_gaussian_from_s: Axes<Option<f64>>,
    /// 95 % bound of |velocity error| per axis, m/s: as `position_error_p95_m`, of the single
    /// integral. None with gravity or initial errors (not computed there).
    #[serde(default)]
    pub velocity_error_p95_m_s: Option<Axes<Vec<f64>>>,
    /// Median |velocity error| per axis, m/s (as `velocity_error_p95_m_s`).
    #[serde(default)]
    pub velocity_error_p50_m_s: Option<Axes<Vec<f64>>>,
    /// 95 % bound of the velocity's direct (Gaussian) part alone, m/s:
    /// `1.96·√(P_aa ∫ G_n(f)·|∫₀ᵗe^{2πifu}du|² df)`.
    #[serde(default)]
    pub velocity_error_direct_p95_m_s: Option<Axes<Vec<f64>>>,
    /// As `position_error_non_gaussian_from_s`, of the velocity error.
    #[serde(default)]
    pub velocity_error_non_gaussian_from_s: Option<Axes<Option<f64>>>,
    /// 95 % bound of |orientation error| per axis, rad (double integral of the angular
    /// acceleration error).
    pub orientation_error_p95_rad: Axes<Vec<f64>>,
    /// With gravity, the part of `position_error_p95_m` due to the tilt error alone (the
    /// angular-acceleration noise and the initial errors through `θ × g`), m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position_error_tilt_p95_m: Option<Axes<Vec<f64>>>,
    /// With gravity, the mean position error of the second-order tilt term per axis, m: the
    /// vertical's `−g(θ_x² + θ_y²)/2` through the vertical channel
    /// ([`crate::navigation::vertical_tilt_mean_m`]); zero on x and y. The z bounds
    /// (`position_error_p95_m`, `_p50_m`) include the term with its spread
    /// (docs/theory.md §13); `position_error_direct_p95_m` is the linear analysis' alone.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position_error_mean_m: Option<Axes<Vec<f64>>>,
    /// With gravity, per axis, the time after which the linear analysis of navigation on
    /// Earth no longer holds, s (`null`: it holds at every output time;
    /// [`crate::navigation::linear_domain_s`]): the bounds beyond it are outside its domain.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub linear_analysis_valid_until_s: Option<Axes<Option<f64>>>,
    /// First time the 95 % position bound reaches 1 m, s (None: not within the record).
    pub position_error_p95_reaches_1m_s: Axes<Option<f64>>,
    /// First time the 95 % orientation bound reaches 2π rad, s.
    pub orientation_error_p95_reaches_2pi_s: Axes<Option<f64>>,
    /// RMS over the record of the angular-velocity error, rad/s: `√(C_aa V̄)`.
    pub angular_velocity_record_rms: Axes<f64>,
    /// Feedback index κ = μ·σ_Ω·T of the estimator's angular rows
    /// ([`crate::geometry::feedback_index`]; 0 for the cube and the tensor estimator).
    #[serde(default)]
    pub feedback_index: f64,
    /// Where the prediction is outside the first-order analysis' domain (one line each;
    /// always present, usually empty).
    #[serde(default)]
    pub warnings: Vec<String>,
    /// The budget by contributor ([`Contribution`]): each noise component of each sensor
    /// model (independent and common mode apart), the leakage of each noise source and the
    /// cross terms between sources, the motion up-conversion, the initial angular-velocity
    /// error's cross term and bias, the initial errors and, on Earth, the tilt's path. Their
    /// PSDs add up to the total's (`linear_acceleration_asd²`, `angular_acceleration_asd²`,
    /// `angular_velocity_asd²`) bin by bin and their Allan variances to the total's
    /// (`*_adev²`) τ by τ; their bounds are each contributor's alone (they do not add).
    #[serde(default)]
    pub contributions: Vec<Contribution>,
    /// Everything the prediction used.
    pub inputs: Inputs,
}

/// What a [`Contribution`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ContributionKind {
    /// A noise component through the estimator's linear combination (the direct term).
    Direct,
    /// The centripetal correction's leakage of one noise source's angular-velocity error.
    Leakage,
    /// The leakage's cross term between two noise sources (signed: it can be negative).
    LeakageCross,
    /// The motion's up-conversion of the angular-velocity error.
    Motion,
    /// The cross term `2Ω₀ᵀM_k n` of the initial angular-velocity error with the noise.
    InitialRateCross,
    /// The initial errors alone: the bias `Ω₀ᵀM_kΩ₀` in the spectra, the initial angular
    /// velocity and tilt errors in the navigation bounds.
    InitialErrors,
    /// On Earth, the position error through the tilt (`θ × g`) of every noise source and the
    /// initial errors: a path, not a source (it overlaps the others' bounds).
    GravityTilt,
}

impl ContributionKind {
    /// The kind's name as JSON and the tables write it.
    pub fn name(self) -> &'static str {
        match self {
            ContributionKind::Direct => "direct",
            ContributionKind::Leakage => "leakage",
            ContributionKind::LeakageCross => "leakage_cross",
            ContributionKind::Motion => "motion",
            ContributionKind::InitialRateCross => "initial_rate_cross",
            ContributionKind::InitialErrors => "initial_errors",
            ContributionKind::GravityTilt => "gravity_tilt",
        }
    }
}

/// One contributor to a [`NoiseBudget`] ([`NoiseBudget::contributions`]). Its spectra are
/// PSDs (not ASDs: a leakage cross term can be negative) and its Allan deviations Allan
/// variances, so that the contributions add up to the total; a key is absent where the
/// contributor has no part (the motion in the angular outputs, the tilt in the spectra).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Contribution {
    /// `component`, `model: component` when the design has several models, with
    /// ` (common mode)` for a common-mode part; `leakage`, `leakage: <source>`,
    /// `leakage cross: <source> × <source>`; `motion`, `initial rate × noise`,
    /// `initial errors`, `gravity tilt`.
    pub name: String,
    /// What it is.
    pub kind: ContributionKind,
    /// The sensor model it belongs to (direct and leakage terms).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<String>,
    /// Whether it is a common-mode part.
    #[serde(default)]
    pub common_mode: bool,
    /// Its part of the linear-acceleration error PSD, (m/s²)²/Hz, on `frequency_hz`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub linear_acceleration_psd: Option<Axes<Vec<f64>>>,
    /// Its part of the angular-acceleration error PSD, (rad/s²)²/Hz.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angular_acceleration_psd: Option<Axes<Vec<f64>>>,
    /// Its part of the angular-velocity error PSD, (rad/s)²/Hz.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angular_velocity_psd: Option<Axes<Vec<f64>>>,
    /// Its part of the linear-acceleration Allan variance at `tau_s`, (m/s²)².
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub linear_acceleration_avar: Option<Axes<Vec<f64>>>,
    /// Its part of the angular-acceleration Allan variance, (rad/s²)².
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angular_acceleration_avar: Option<Axes<Vec<f64>>>,
    /// Its part of the angular-velocity Allan variance, (rad/s)².
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angular_velocity_avar: Option<Axes<Vec<f64>>>,
    /// The 95 % position bound at `time_s` of this contributor alone, m (Gaussian for a noise
    /// component; for the leakage of a one-source design whose quadratic forms have a pair of
    /// eigenvalues ±m, the cube's family, its distribution (a mixture); with gravity or
    /// initial errors the linear navigation analysis').
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position_error_p95_m: Option<Axes<Vec<f64>>>,
    /// The 95 % orientation bound of this contributor alone, rad.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orientation_error_p95_rad: Option<Axes<Vec<f64>>>,
}

impl Contribution {
    fn new(name: impl Into<String>, kind: ContributionKind) -> Self {
        Contribution {
            name: name.into(),
            kind,
            model: None,
            common_mode: false,
            linear_acceleration_psd: None,
            angular_acceleration_psd: None,
            angular_velocity_psd: None,
            linear_acceleration_avar: None,
            angular_acceleration_avar: None,
            angular_velocity_avar: None,
            position_error_p95_m: None,
            orientation_error_p95_rad: None,
        }
    }
}

/// One noise component of the single accelerometer ([`NoiseBudget::accelerometer_components`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AccelerometerComponent {
    /// Component name (`thermal`, `read-out`, `power law f^-2`, ...).
    pub name: String,
    /// Its ASD on the budget's `frequency_hz`, m/s²/√Hz.
    pub asd: Vec<f64>,
}

/// Single-record confidence intervals of the predicted Allan deviations, per axis and τ.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AdevIntervals {
    /// Two-sided confidence (0.683).
    pub adev_interval_confidence: f64,
    /// Linear acceleration: lower bound, m/s².
    pub linear_acceleration_adev_lo: Axes<Vec<f64>>,
    /// Linear acceleration: upper bound, m/s².
    pub linear_acceleration_adev_hi: Axes<Vec<f64>>,
    /// Linear acceleration: equivalent degrees of freedom.
    pub linear_acceleration_edf: Axes<Vec<f64>>,
    /// Angular velocity: lower bound, rad/s.
    pub angular_velocity_adev_lo: Axes<Vec<f64>>,
    /// Angular velocity: upper bound, rad/s.
    pub angular_velocity_adev_hi: Axes<Vec<f64>>,
    /// Angular velocity: equivalent degrees of freedom.
    pub angular_velocity_edf: Axes<Vec<f64>>,
}

/// Two-sided confidence of [`NoiseBudget::adev_intervals`].
pub const INTERVAL_CONFIDENCE: f64 = 0.683;

impl AdevIntervals {
    /// The intervals of a budget's deviations over its record.
    pub fn of(tau_s: &[f64], lin: &Axes<Vec<f64>>, ang: &Axes<Vec<f64>>, record: &Record) -> Self {
        let run = |v: &Axes<Vec<f64>>| {
            let one = |a: usize| {
                crate::allan::confidence::predicted_interval(
                    tau_s,
                    v.get(a),
                    record.sample_rate_hz(),
                    record.samples(),
                    INTERVAL_CONFIDENCE,
                )
            };
            // Axes with the same deviations (the cube's, by symmetry) share their interval.
            let x = one(0);
            let y = if v.y == v.x { x.clone() } else { one(1) };
            let z = if v.z == v.x {
                x.clone()
            } else if v.z == v.y {
                y.clone()
            } else {
                one(2)
            };
            let r = [x, y, z];
            let pick = |k: usize| -> Axes<Vec<f64>> {
                Axes::from_fn(|a| match k {
                    0 => r[a].0.clone(),
                    1 => r[a].1.clone(),
                    _ => r[a].2.clone(),
                })
            };
            (pick(0), pick(1), pick(2))
        };
        let (llo, lhi, ledf) = run(lin);
        let (alo, ahi, aedf) = run(ang);
        AdevIntervals {
            adev_interval_confidence: INTERVAL_CONFIDENCE,
            linear_acceleration_adev_lo: llo,
            linear_acceleration_adev_hi: lhi,
            linear_acceleration_edf: ledf,
            angular_velocity_adev_lo: alo,
            angular_velocity_adev_hi: ahi,
            angular_velocity_edf: aedf,
        }
    }
}

/// The numbers a trade study tabulates for one design ([`Predictor::summary`]): each equals
/// the field of the same name of the design's [`NoiseBudget`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct DesignSummary {
    /// Averaging times, s.
    pub tau_s: Vec<f64>,
    /// Linear-acceleration Allan deviation, m/s².
    pub linear_acceleration_adev: Axes<Vec<f64>>,
    /// Angular-velocity Allan deviation, rad/s.
    pub angular_velocity_adev: Axes<Vec<f64>>,
    /// First time the 95 % position bound reaches 1 m, s.
    pub position_error_p95_reaches_1m_s: Axes<Option<f64>>,
    /// First time the 95 % orientation bound reaches 2π rad, s.
    pub orientation_error_p95_reaches_2pi_s: Axes<Option<f64>>,
    /// Highest frequency at which the leakage PSD reaches the direct PSD, Hz.
    pub leakage_crossover_hz: Axes<Option<f64>>,
    /// Feedback index of the angular rows.
    pub feedback_index: f64,
    /// With gravity, per axis, where the analysis of navigation on Earth ends, s
    /// ([`NoiseBudget::linear_analysis_valid_until_s`]).
    pub linear_analysis_valid_until_s: Option<Axes<Option<f64>>>,
    /// Warnings (one line each).
    pub warnings: Vec<String>,
    /// Per axis and τ, the name of the contributor with the largest part of the
    /// linear-acceleration Allan variance ([`NoiseBudget::contributions`]).
    #[serde(default)]
    pub linear_acceleration_dominant: Axes<Vec<String>>,
    /// The same of the angular-velocity Allan variance.
    #[serde(default)]
    pub angular_velocity_dominant: Axes<Vec<String>>,
}

/// The name with the largest value (the first of equals; empty for none).
pub(crate) fn largest<'n>(it: impl Iterator<Item = (&'n str, f64)>) -> String {
    let mut best: Option<(&str, f64)> = None;
    for (name, v) in it {
        if best.map_or(true, |b| v > b.1) {
            best = Some((name, v));
        }
    }
    best.map_or_else(String::new, |b| b.0.to_string())
}

impl DesignSummary {
    /// The summary of a full budget.
    pub fn of(b: &NoiseBudget) -> Self {
        DesignSummary {
            tau_s: b.tau_s.clone(),
            linear_acceleration_adev: b.linear_acceleration_adev.clone(),
            angular_velocity_adev: b.angular_velocity_adev.clone(),
            position_error_p95_reaches_1m_s: b.position_error_p95_reaches_1m_s.clone(),
            orientation_error_p95_reaches_2pi_s: b.orientation_error_p95_reaches_2pi_s.clone(),
            leakage_crossover_hz: b.leakage_crossover_hz.clone(),
            feedback_index: b.feedback_index,
            linear_analysis_valid_until_s: b.linear_analysis_valid_until_s.clone(),
            warnings: b.warnings.clone(),
            linear_acceleration_dominant: dominant_of(b, |c| &c.linear_acceleration_avar),
            angular_velocity_dominant: dominant_of(b, |c| &c.angular_velocity_avar),
        }
    }
}

/// Per axis and τ, the contributor of `b` with the largest Allan variance of `get`.
fn dominant_of(
    b: &NoiseBudget,
    get: fn(&Contribution) -> &Option<Axes<Vec<f64>>>,
) -> Axes<Vec<String>> {
    Axes::from_fn(|a| {
        (0..b.tau_s.len())
            .map(|i| {
                largest(
                    b.contributions
                        .iter()
                        .filter_map(|c| Some((c.name.as_str(), get(c).as_ref()?.get(a)[i]))),
                )
            })
            .collect()
    })
}

/// Runs the engine: [`Predictor::new`] then [`Predictor::budget`]. See the module docs for the
/// equations.
///
/// # Errors
/// As [`Predictor::new`] and [`Predictor::budget`].
pub fn predict(
    model: &AccelerometerModel,
    array: &SensorArray,
    settings: &Scenario,
) -> Result<NoiseBudget> {
    Predictor::new(model, settings)?.budget(array)
}

/// The engine prepared for one noise spectrum and one record: everything that does not
/// depend on the array (the grid, the bin integrals, the leakage convolution, the
/// finite-record structure function and its periodogram, the Allan and position-bound
/// quadratures). Every array-independent quantity is kept for the unit spectrum `G_n/scale`
/// (`scale` the largest grid value of `G_n`), so a noise scale factor k only rescales it:
/// direct terms by k², the leakage by k⁴, the motion term by k². [`Predictor`] holds one per
/// spectrum of its models and computes the designs' budgets from them.
#[derive(Debug, Clone)]
pub(crate) struct Prepared {
    settings: Scenario,
    taus: Vec<f64>,
    band: BandLimitedModel,
    /// Largest grid value of `G_n`.
    scale: f64,
    freq: Vec<f64>,
    /// `G_n` on the grid.
    gn: Vec<f64>,
    /// The expected Hann periodogram of `G_n` over the record (the direct terms' reported
    /// spectra; see [`windowed::expected_hann_spectrum`]).
    gn_window: Vec<f64>,
    /// Each noise component's PSD on the grid (empty for a single component: it is `gn`).
    component_psd: Vec<(String, Vec<f64>)>,
    /// Unit angular-velocity half spectrum (see [`unit_velocity_spectrum`]).
    h: Vec<f64>,
    /// `(ĝ*ĝ)(f_m)`, m = 0..=K.
    conv_c: Vec<f64>,
    /// Record-averaged variance of the angular-velocity error (absolute, unit gain).
    v_bar: f64,
    /// Zero-frequency variance per τ (unit); computed on first use when the structure function
    /// makes it unnecessary for the cube.
    v0_tau: std::sync::OnceLock<Vec<f64>>,
    /// In-band variance `Σ h_k Δf` of the unit angular-velocity spectrum.
    in_band: f64,
    /// Unit structure function (finite record, records up to [`EXACT_MAX_SAMPLES`]).
    structure: Option<Vec<f64>>,
    /// Unit leakage spectrum and its mean-drift periodogram, in units of the leakage gain.
    unit_leak: Vec<f64>,
    unit_mean: Vec<f64>,
    exact_below_hz: Option<f64>,
    /// Unit leakage Allan variances (fluctuation, mean drift) per τ.
    unit_leak_avar: Vec<f64>,
    unit_mean_avar: Vec<f64>,
    /// Allan variances of the model (absolute): of the quantity and of its integral.
    unit_lin: Vec<f64>,
    unit_int: Vec<f64>,
    /// Unit Allan variance of the integrated leakage (for arrays whose angular rows have
    /// quadratic terms), computed on first use.
    angular_leak_vel_avar: std::sync::OnceLock<Vec<f64>>,
    time_s: Vec<f64>,
    /// Variance of the double integral from zero of the model (absolute) at `time_s`.
    unit_var: Vec<f64>,
    /// Variance of the single integral from zero (absolute) at `time_s`.
    single_var: Vec<f64>,
    /// The model's power in the record's band, `Σ_k G_n(f_k)·Δf` (absolute).
    band_power: f64,
    /// The navigation kernels at `time_s`, when gravity or initial errors are on.
    nav: Option<crate::navigation::NavKernels>,
    /// The record's part of the leakage's double integral at `time_s` (with the structure
    /// function), computed on first use.
    integral_eigen: std::sync::OnceLock<Option<[position_distribution::RecordEigen; 2]>>,
    /// Each component's unit quantities, for the budget's contributions, computed on first
    /// use ([`Self::component_data`]).
    component_data: std::sync::OnceLock<Vec<ComponentData>>,
    /// With navigation and several components, each component's navigation kernels.
    component_nav: Vec<crate::navigation::NavKernels>,
    /// The vertical's per-unit-c matrices, shared by the designs (see [`vertical::ShapeMemo`]).
    vertical_memo: vertical::ShapeMemo,
}

/// One noise component of a prepared spectrum, in absolute units (the contributions of
/// [`NoiseBudget::contributions`]): its PSD on the grid, its expected Hann periodogram (on
/// the whole spectrum's mask, so the components' add up to the spectrum's:
/// [`windowed::expected_hann_spectra`]), its Allan variances (of the quantity and of its
/// integral, with the sampled estimator's correction), the variance of its double integral
/// at the output times and, with navigation, its navigation kernels. Every one is linear in
/// the component's PSD and sums over the components to the spectrum's own.
#[derive(Debug, Clone)]
pub(crate) struct ComponentData {
    pub(crate) name: String,
    pub(crate) gn: Vec<f64>,
    pub(crate) gn_window: Vec<f64>,
    pub(crate) unit_lin: Vec<f64>,
    pub(crate) unit_int: Vec<f64>,
    pub(crate) unit_var: Vec<f64>,
    pub(crate) nav: Option<crate::navigation::NavKernels>,
}

impl Prepared {
    /// Prepares the engine for `model` and `settings` (record, leakage treatment, τ, motion).
    ///
    /// # Errors
    /// [`Error::TooLarge`] when the grid exceeds [`crate::record::MAX_BINS`] (checked before
    /// allocating); [`Error::InvalidParameter`] for a τ outside `[1/fs, T/2]`, an empty τ
    /// list, a motion that does not fit the record or a model whose spectra overflow;
    /// [`Error::Parse`] when a measured spectrum does not cover the record's band.
    pub fn new(model: &AccelerometerModel, settings: &Scenario) -> Result<Self> {
        let record = settings.record;
        let k_bins = record.bins()?;
        let taus = record.averaging_times(settings.tau_s.as_deref())?;
        let band = model.band_limited(&record)?;
        settings.navigation.validate()?;
        if settings.leakage == LeakageModel::Stationary
            && settings.navigation.initial_angular_velocity_error_rad_s > 0.0
        {
            // The stationary form has no start: the angular-velocity error is a stationary
            // process cut at 1/T, not one integrated from Ω̂(0) = Ω₀ + 0, so the initial
            // error's cross term with the integrated noise has only its local form there.
            return Err(Error::invalid(
                "leakage",
                "the stationary leakage (a hard cut at 1/T, no start) cannot carry an initial \
                 angular-velocity error: its cross term with the integrated noise needs the \
                 record's start; use the finite-record leakage with \
                 `initial_angular_velocity_error_rad_s`",
            ));
        }
        if let Some(m) = &settings.motion {
            check_motion(m, &record)?;
            if m.sampled.is_some() && record.samples() > EXACT_MAX_SAMPLES {
                return Err(Error::TooLarge {
                    unit: "samples",
                    what: "a sampled motion's exact periodogram".into(),
                    needed: record.samples(),
                    limit: EXACT_MAX_SAMPLES,
                    hint: "shorten `duration_s` or describe the motion by sinusoids".into(),
                });
            }
        }
        let df = record.resolution_hz();
        let samples = Sampling::Samples {
            sample_rate_hz: record.sample_rate_hz(),
        };
        let freq: Vec<f64> = (1..=k_bins).map(|k| k as f64 * df).collect();
        let gn: Vec<f64> = freq.par_iter().map(|&f| band.psd(f)).collect();
        let names = band.components();
        let component_psd: Vec<(String, Vec<f64>)> = if names.len() > 1 {
            names
                .into_iter()
                .map(|n| {
                    let v = freq
                        .par_iter()
                        .map(|&f| band.component_psd(&n, f))
                        .collect();
                    (n, v)
                })
                .collect()
        } else {
            Vec::new()
        };
        if let Some(i) = gn.iter().position(|v| !v.is_finite()) {
            return Err(Error::invalid(
                "model",
                format!(
                    "{}: PSD is not finite at {:e} Hz ({}): its level{} exceeds f64's range",
                    model.name(),
                    freq[i],
                    gn[i],
                    if (model.asd_scale() - 1.0).abs() < f64::EPSILON {
                        String::new()
                    } else {
                        format!(
                            " times the noise scale² ({:e}², `noise_scale`)",
                            model.asd_scale()
                        )
                    }
                ),
            ));
        }
        let gn_window = windowed::expected_hann_spectrum(&band, &freq, &gn, df);
        // Unit angular-velocity spectrum on the grid (bin averages), computed for the PSD
        // divided by its largest grid value so that the convolution's products stay inside
        // f64 whatever the model's level; the scale returns squared in `budget`.
        let scale = gn.iter().fold(0.0f64, |a, &v| a.max(v));
        let scale = if scale > 0.0 { scale } else { 1.0 };
        let finite = settings.leakage == LeakageModel::FiniteRecord;
        // The exact part needs ~20·N values of memory (a 2N–4N line grid and the running
        // sums of the periodogram); beyond EXACT_MAX_SAMPLES the local form alone is used (it
        // differs only in the lowest ~20
        // bins).
        let exact_fits = record.samples() <= EXACT_MAX_SAMPLES;
        // Three independent stages, run concurrently: the grid spectra and their convolution,
        // the finite-record structure function and its periodogram, and the quadratures.
        // Without the structure function the leakage's Allan variance takes the grid Allan
        // sums of ĝ and of ĝ*ĝ, in the one pass over the grid of the sampled corrections
        // (after the convolution).
        let grid_allan = !(finite && exact_fits);
        let ((h, in_band, conv_c), ((structure, periodogram, exact_avar), quads)) = rayon::join(
            || {
                let (h, in_band) =
                    unit_velocity_spectrum(&band, &record, k_bins, settings.leakage, scale);
                let conv_c = Convolver::new().even_autoconvolution(&h, df);
                (h, in_band, conv_c)
            },
            || {
                rayon::join(
                    || {
                        let Some(d) = (finite && exact_fits)
                            .then(|| structure::structure_function(&band, &record, scale))
                        else {
                            return (None, None, None);
                        };
                        let fs = record.sample_rate_hz();
                        // The periodogram and the Allan variances both need only D.
                        let (periodogram, avar) = rayon::join(
                            || windowed::hann_periodogram_of_square(&d, fs),
                            || exact_leak_avar(&d, fs, &taus),
                        );
                        (Some(d), Some(periodogram), Some(avar))
                    },
                    || {
                        // With the structure function the single integral's variance is
                        // 2D(t) at the output times; without it, a quadrature per time.
                        let single = !(finite && exact_fits);
                        model_quadratures(&band, &record, &taus, finite, !exact_fits, single)
                    },
                )
            },
        );
        // Zero-frequency variance V₀ = V̄_W − Σḡ Δf for a time weighting W of the record.
        let v0 = |mean_square: f64| (mean_square / scale - in_band).max(0.0);
        let v_bar = quads.v_bar;
        // Reported spectra: the weighting of a Hann-windowed periodogram of the whole record.
        let v0_psd = quads.hann_mean_square.map_or(0.0, v0);
        // The local form, exact far above 1/T ...
        let mut unit_leak: Vec<f64> = (1..=k_bins)
            .map(|m| conv_c[m] + 4.0 * v0_psd * h[m])
            .collect();
        // ... and, near 1/T, the exact expected Hann periodogram of the finite record (see
        // `windowed`), used up to where the two meet.
        let mut unit_mean = vec![0.0; k_bins];
        let mut exact_below_hz = None;
        if let Some((fluct, mean)) = &periodogram {
            let limit = k_bins.min(fluct.len() - 1).min(EXACT_BINS_MAX);
            let mut switch = limit;
            for k in EXACT_BINS_MIN.min(limit)..=limit {
                let local = 0.5 * unit_leak[k - 1];
                if local > 0.0 && ((2.0 * fluct[k]) / (2.0 * local) - 1.0).abs() <= EXACT_MATCH {
                    switch = k;
                    break;
                }
            }
            for k in 1..=switch {
                unit_leak[k - 1] = 2.0 * fluct[k].max(0.0);
                unit_mean[k - 1] = 2.0 * mean[k];
            }
            exact_below_hz = Some(switch as f64 * df);
        }
        let v0_tau = std::sync::OnceLock::new();
        if !finite || !exact_fits {
            let v: Vec<f64> = quads
                .window_mean_square
                .iter()
                .map(|w| w.map_or(0.0, v0))
                .collect();
            let _ = v0_tau.set(v);
        }
        // With the structure function at hand the leakage's Allan variance is exact (the
        // overlapping estimator's expectation over the record, at the nearest lag m = τ·fs);
        // otherwise the local form with the windows' coverage weight.
        // The estimator on samples, not the continuous kernel (`allan::Sampling`): the direct
        // terms' corrections, with the leakage's grid sums when they are needed.
        let fs = record.sample_rate_hz();
        let [c0, c1, c2, c3] = correction_psds(&gn, fs);
        let ((d_lin, d_int), leak_grid) = if grid_allan {
            let [a_g, a_c, a, b, c, d] = grid_avars(
                &freq,
                [
                    GridPsd::new(&h[1..], samples),
                    GridPsd::new(&conv_c[1..], samples),
                    c0,
                    c1,
                    c2,
                    c3,
                ],
                &taus,
            )?;
            (corrections_of([a, b, c, d]), Some((a_g, a_c)))
        } else {
            let sums = grid_avars(&freq, [c0, c1, c2, c3], &taus)?;
            (corrections_of(sums), None)
        };
        let (unit_leak_avar, unit_mean_avar): (Vec<f64>, Vec<f64>) = match exact_avar {
            Some(avar) => avar,
            None => {
                let (a_g, a_c) = leak_grid.expect("summed without a structure function");
                let v0_tau = v0_tau
                    .get()
                    .expect("set above without a structure function");
                (
                    (0..taus.len())
                        .map(|i| a_c[i] + 4.0 * v0_tau[i] * a_g[i])
                        .collect(),
                    vec![0.0; taus.len()],
                )
            }
        };
        if !v_bar.is_finite() || unit_leak.iter().any(|v| !v.is_finite()) {
            return Err(overflow());
        }
        let ModelQuadratures {
            mut unit_lin,
            mut unit_int,
            unit_var,
            single_var,
            time_s,
            ..
        } = quads;
        unit_lin.iter_mut().zip(&d_lin).for_each(|(v, d)| *v += d);
        unit_int.iter_mut().zip(&d_int).for_each(|(v, d)| *v += d);
        let band_power = gn.iter().sum::<f64>() * df;
        // Var Ω(t) = 2D(t) (absolute) where the structure function was computed.
        let single_var = match &structure {
            Some(d) => record
                .output_indices()
                .iter()
                .map(|&i| 2.0 * scale * d[i])
                .collect(),
            None => single_var,
        };
        // The navigation kernels, and each component's from the same per-term integrals.
        let (nav, component_nav) = if settings.navigation.is_active() {
            let names: Vec<String> = component_psd.iter().map(|(n, _)| n.clone()).collect();
            let (k, c) = crate::navigation::kernels_by_component(
                &band,
                &time_s,
                &settings.navigation,
                &names,
            );
            (Some(k), c)
        } else {
            (None, Vec::new())
        };
        if nav
            .as_ref()
            .is_some_and(|k| k.parts.iter().flatten().any(|v| !v.is_finite()))
        {
            return Err(Error::invalid(
                "duration_s",
                format!(
                    "the navigation error bounds overflow f64 over {} s{}: shorten the record{}",
                    record.duration_s(),
                    if settings.navigation.schuler_on() {
                        " (the vertical channel's 2g/R instability grows as e^(t/570 s))"
                    } else {
                        ""
                    },
                    if settings.navigation.schuler_on() {
                        " or turn off the Schuler loop (`schuler = false`)"
                    } else {
                        ""
                    }
                ),
            ));
        }
        Ok(Prepared {
            settings: settings.clone(),
            taus,
            band,
            scale,
            freq,
            gn,
            gn_window,
            component_psd,
            h,
            conv_c,
            v_bar,
            v0_tau,
            in_band,
            structure,
            unit_leak,
            unit_mean,
            exact_below_hz,
            unit_leak_avar,
            unit_mean_avar,
            unit_lin,
            unit_int,
            angular_leak_vel_avar: std::sync::OnceLock::new(),
            time_s,
            unit_var,
            single_var,
            band_power,
            nav,
            integral_eigen: std::sync::OnceLock::new(),
            component_data: std::sync::OnceLock::new(),
            component_nav,
            vertical_memo: vertical::ShapeMemo::default(),
        })
    }

    /// The spectrum's noise components ([`ComponentData`]; one, the spectrum itself, for a
    /// single component), computed on first use.
    ///
    /// # Errors
    /// As the Allan sums of [`sampled_corrections`].
    pub(crate) fn component_data(&self) -> Result<&[ComponentData]> {
        if let Some(v) = self.component_data.get() {
            return Ok(v);
        }
        let record = self.settings.record;
        let data = if self.component_psd.is_empty() {
            vec![ComponentData {
                name: self.band.components().pop().unwrap_or_default(),
                gn: self.gn.clone(),
                gn_window: self.gn_window.clone(),
                unit_lin: self.unit_lin.clone(),
                unit_int: self.unit_int.clone(),
                unit_var: self.unit_var.clone(),
                nav: self.nav.clone(),
            }]
        } else {
            let bands: Vec<BandLimitedModel> = self
                .component_psd
                .iter()
                .map(|(name, _)| BandLimitedModel {
                    terms: self
                        .band
                        .terms
                        .iter()
                        .filter(|t| &t.component == name)
                        .cloned()
                        .collect(),
                })
                .collect();
            let parts: Vec<(&BandLimitedModel, &[f64])> = bands
                .iter()
                .zip(&self.component_psd)
                .map(|(b, (_, g))| (b, g.as_slice()))
                .collect();
            let windows = windowed::expected_hann_spectra(
                &self.band,
                &self.freq,
                &self.gn,
                record.resolution_hz(),
                &parts,
            );
            let fs = record.sample_rate_hz();
            bands
                .par_iter()
                .zip(&self.component_psd)
                .zip(windows)
                .enumerate()
                .map(|(i, ((band, (name, gn)), gn_window))| {
                    let (mut unit_lin, mut unit_int): (Vec<f64>, Vec<f64>) = self
                        .taus
                        .iter()
                        .map(|&t| {
                            let avar = |integrated| {
                                band.integrate(&Kernel::Allan {
                                    tau_s: t,
                                    integrated,
                                })
                            };
                            (avar(false), avar(true))
                        })
                        .unzip();
                    let (d_lin, d_int) = corrections_of(grid_avars(
                        &self.freq,
                        correction_psds(gn, fs),
                        &self.taus,
                    )?);
                    unit_lin.iter_mut().zip(&d_lin).for_each(|(v, d)| *v += d);
                    unit_int.iter_mut().zip(&d_int).for_each(|(v, d)| *v += d);
                    let unit_var = self
                        .time_s
                        .iter()
                        .map(|&t| band.integrate(&Kernel::DoubleIntegral { time_s: t }))
                        .collect();
                    let nav = self.component_nav.get(i).cloned();
                    Ok(ComponentData {
                        name: name.clone(),
                        gn: gn.clone(),
                        gn_window,
                        unit_lin,
                        unit_int,
                        unit_var,
                        nav,
                    })
                })
                .collect::<Result<Vec<_>>>()?
        };
        Ok(self.component_data.get_or_init(|| data))
    }

    /// The record's part of the leakage's single and double integrals (velocity, position;
    /// [`position_distribution`]), with the structure function (computed once, on first use).
    fn integral_eigen(&self) -> Option<&[position_distribution::RecordEigen; 2]> {
        use position_distribution::{record_eigen, Integral};
        self.integral_eigen
            .get_or_init(|| {
                let d = self.structure.as_ref()?;
                let fs = self.settings.record.sample_rate_hz();
                let (v, p) = rayon::join(
                    || record_eigen(d, fs, &self.time_s, Integral::Once),
                    || record_eigen(d, fs, &self.time_s, Integral::Twice),
                );
                Some([v, p])
            })
            .as_ref()
    }

    /// The kernel of the Allan estimator on this record's samples.
    pub(crate) fn sampling(&self) -> Sampling {
        Sampling::Samples {
            sample_rate_hz: self.settings.record.sample_rate_hz(),
        }
    }

    /// Unit Allan variance of the integrated leakage (local form with the windows' coverage).
    fn angular_leak_vel_avar(&self) -> Result<&[f64]> {
        if let Some(v) = self.angular_leak_vel_avar.get() {
            return Ok(v);
        }
        let int = Sampling::TrapezoidIntegral {
            sample_rate_hz: self.settings.record.sample_rate_hz(),
        };
        let [a_c, a_g] = grid_avars(
            &self.freq,
            [
                GridPsd::integrated(&self.conv_c[1..], int),
                GridPsd::integrated(&self.h[1..], int),
            ],
            &self.taus,
        )?;
        let v0_tau = self.v0_tau();
        let v = (0..self.taus.len())
            .map(|i| a_c[i] + 4.0 * v0_tau[i] * a_g[i])
            .collect();
        Ok(self.angular_leak_vel_avar.get_or_init(|| v))
    }

    /// Zero-frequency variance per τ: the record seen through the overlapping windows of 2τ,
    /// whose coverage is a trapezoid (a box of T − 2τ convolved with a box of 2τ).
    fn v0_tau(&self) -> &[f64] {
        self.v0_tau.get_or_init(|| {
            let finite = self.settings.leakage == LeakageModel::FiniteRecord;
            model_quadratures_windows(&self.band, &self.settings.record, &self.taus, finite)
                .into_iter()
                .map(|w| w.map_or(0.0, |v| (v / self.scale - self.in_band).max(0.0)))
                .collect()
        })
    }

    /// The motion term's Allan variances on the linear axes, exact (the overlapping
    /// estimator's expectation, [`motion::exact_motion_avar`]), for a motion of sinusoids on
    /// the finite record; `None` otherwise (a sampled motion, or the stationary leakage, whose
    /// error has no start: the grid of the motion's spectrum then), for the estimator `est`,
    /// the angular-velocity error's covariance `c` and the noise scale² `k2`.
    pub(crate) fn exact_motion_avar_with(
        &self,
        est: &crate::geometry::Estimator,
        c: &[[f64; 3]; 3],
        k2: f64,
    ) -> Option<Result<[Vec<f64>; 3]>> {
        let m = self.settings.motion.as_ref().filter(|m| m.rotates())?;
        if m.sampled.is_some() {
            return None;
        }
        let d = self.structure.as_deref()?;
        let lines = motion::Lines::of(Some(m));
        let fs = self.settings.record.sample_rate_hz();
        let gain = self.scale * k2;
        let quadratic = [0, 1, 2].map(|k| est.quadratic[k]);
        let out = motion::exact_motion_avar(&quadratic, c, &lines, d, fs, &self.taus).map(|v| {
            v.into_iter()
                .map(|v| v.max(0.0) * gain)
                .collect::<Vec<f64>>()
        });
        if out.iter().flatten().any(|v| !v.is_finite()) {
            return Some(Err(overflow()));
        }
        Some(Ok(out))
    }

    /// This engine's angular-velocity error for the vertical's tilt term ([`vertical`]): the
    /// design's covariance `c` at the noise scale² `k2`, with the structure function.
    pub(crate) fn tilt_source(&self, c: &[[f64; 3]; 3], k2: f64) -> vertical::TiltSource<'_> {
        vertical::TiltSource {
            c: c.map(|r| r.map(|v| v * k2 * self.scale)),
            d: self.structure.as_deref(),
            memo: Some(&self.vertical_memo),
        }
    }

    /// The variance per axis of the initial angular-velocity error (rad²/s²).
    pub(crate) fn omega0_var(&self) -> f64 {
        self.settings
            .navigation
            .initial_angular_velocity_error_rad_s
            .powi(2)
    }

    /// Motion up-conversion PSD on the linear axes (noise scale² `k2`, the initial error's
    /// variance `omega0_var`), when the settings have a rotating motion or an initial error.
    pub(crate) fn motion_psd_with(
        &self,
        est: &crate::geometry::Estimator,
        c: &[[f64; 3]; 3],
        k2: f64,
        omega0_var: f64,
        with_bias: bool,
    ) -> Result<Option<[Vec<f64>; 3]>> {
        let m = self.settings.motion.as_ref().filter(|m| m.rotates());
        if m.is_none() && omega0_var == 0.0 {
            return Ok(None);
        }
        let mut mp = motion::motion_psd(
            est,
            c,
            m,
            omega0_var,
            &self.settings.record,
            &self.band,
            self.scale,
            self.structure.as_deref(),
            self.freq.len(),
        );
        // Linear in the noise PSD.
        mp.iter_mut().flatten().for_each(|v| *v *= k2);
        if with_bias {
            add_initial_rate_bias(&mut mp, est, omega0_var, &self.settings.record);
        }
        if mp.iter().flatten().any(|v| !v.is_finite()) {
            return Err(overflow());
        }
        Ok(Some(mp))
    }
}

/// The warning for a feedback index above [`crate::geometry::FEEDBACK_INDEX_LIMIT`] (one line).
pub fn feedback_warning(kappa: f64, omega_rms_rad_s: f64, duration_s: f64) -> Option<String> {
    (kappa > crate::geometry::FEEDBACK_INDEX_LIMIT).then(|| {
        format!(
            "feedback index {kappa:.3} > {}: the angular rows' centripetal terms feed the \
             angular-velocity error ({omega_rms_rad_s:.3e} rad/s rms) back into itself, with a \
             blow-up time of about {:.3e} s against the record's {} s; the first-order \
             prediction is outside its domain (realizations can diverge): lower the noise or \
             the record, or use a symmetric array or the tensor estimator",
            crate::geometry::FEEDBACK_INDEX_LIMIT,
            duration_s / kappa,
            crate::error::num(duration_s)
        )
    })
}

/// The bounds of stage 4.
pub(crate) struct Stage4 {
    pub(crate) position: IntegralBounds,
    /// None with gravity or initial errors.
    pub(crate) velocity: Option<IntegralBounds>,
    pub(crate) ori95: Axes<Vec<f64>>,
    pub(crate) tilt95: Option<Axes<Vec<f64>>>,
    /// With gravity, the vertical's 95 % point of its second-order terms alone.
    pub(crate) tilt_alone_z95: Option<Vec<f64>>,
}

/// The bounds of an integral from zero of the linear-acceleration error (the position's, see
/// [`NoiseBudget::position_error_p95_m`], or the velocity's).
pub(crate) struct IntegralBounds {
    pub(crate) p95: Axes<Vec<f64>>,
    pub(crate) p50: Axes<Vec<f64>>,
    pub(crate) direct_p95: Axes<Vec<f64>>,
    pub(crate) includes_leakage: bool,
    pub(crate) non_gaussian_from_s: Axes<Option<f64>>,
    /// With gravity, the vertical's mean from its second-order terms ([`vertical`]).
    pub(crate) mean_z: Option<Vec<f64>>,
}

/// How far the tail ratio `p95/p50` of |error| may depart (relatively) from a zero-mean
/// Gaussian's, `1.96/0.6745 = 2.906`, before the distribution is called non-Gaussian
/// ([`NoiseBudget::position_error_non_gaussian_from_s`]): the tolerance to which the bounds
/// themselves are validated.
pub const NON_GAUSSIAN_LIMIT: f64 = 0.10;

impl IntegralBounds {
    /// Gaussian bounds from the 95 % ones: the median of |N(0, σ²)| is 0.6745σ.
    pub(crate) fn gaussian(p95: Axes<Vec<f64>>) -> Self {
        let p50 = Axes::from_fn(|a| {
            p95.get(a)
                .iter()
                .map(|v| v * (MEDIAN_ABS_NORMAL / P95_FACTOR))
                .collect()
        });
        IntegralBounds {
            direct_p95: p95.clone(),
            p95,
            p50,
            includes_leakage: false,
            non_gaussian_from_s: Axes::default(),
            mean_z: None,
        }
    }

    /// The leakage-inclusive quantiles `q` with the direct part's bound: non-Gaussian from the
    /// first time the tail ratio departs from the Gaussian's by more than [`NON_GAUSSIAN_LIMIT`].
    fn with_leakage(
        q: position_distribution::Quantiles,
        direct_p95: Axes<Vec<f64>>,
        time_s: &[f64],
    ) -> Self {
        let position_distribution::Quantiles {
            p50: [p50x, p50y, p50z],
            p95: [p95x, p95y, p95z],
        } = q;
        let p95 = Axes {
            x: p95x,
            y: p95y,
            z: p95z,
        };
        let p50 = Axes {
            x: p50x,
            y: p50y,
            z: p50z,
        };
        let gaussian = P95_FACTOR / MEDIAN_ABS_NORMAL;
        let non_gaussian_from_s = Axes::from_fn(|a| {
            p95.get(a)
                .iter()
                .zip(p50.get(a))
                .position(|(p, m)| (p / m / gaussian - 1.0).abs() > NON_GAUSSIAN_LIMIT)
                .map(|i| time_s[i])
        });
        IntegralBounds {
            p95,
            p50,
            direct_p95,
            includes_leakage: true,
            non_gaussian_from_s,
            mean_z: None,
        }
    }
}

/// The warning when the position and velocity bounds leave out the leakage of an estimator
/// whose linear rows have it, without gravity or initial errors (with them the tilt terms
/// dominate, theory.md §13): they are then the direct (Gaussian) part alone, low once the
/// leakage's double integral overtakes the direct one (2–4× on the paper's records; earlier
/// than [`NoiseBudget::leakage_onset_s`], the leakage being red).
pub(crate) fn bounds_without_leakage_warning(
    includes_leakage: bool,
    navigation: bool,
    est: &crate::geometry::Estimator,
) -> Option<String> {
    (!includes_leakage && !navigation && (0..3).any(|k| est.has_quadratic(k))).then(|| {
        "the position and velocity bounds leave out the leakage (it is included for noise \
             sources of one spectral shape — one model, or a common-mode fraction equal for all \
             its terms — with the finite-record treatment, records up to 2^20 samples, without \
             gravity or initial errors): they are the direct part alone, low once the \
             leakage's integral overtakes it"
            .to_string()
    })
}

/// The warning when a motion's term (the true angular velocity times the angular-velocity
/// error, `2Ω(t)ᵀM_k δΩ`, with the spectrum `values`) is in the linear acceleration: the
/// position and velocity bounds leave its integrals out, and are low under that motion.
pub(crate) fn bounds_without_motion_warning<'a>(
    values: impl IntoIterator<Item = &'a f64>,
) -> Option<String> {
    values.into_iter().any(|v| *v > 0.0).then(|| {
        "the position and velocity bounds leave out the motion term (the true angular \
         velocity times the angular-velocity error, in the linear acceleration's spectra and \
         Allan deviations): under this motion they are low"
            .to_string()
    })
}

/// The warning when the motion term's Allan deviations are not the overlapping estimator's
/// exact expectation ([`motion::exact_motion_avar`]): for a sampled motion, and with the
/// stationary leakage (no start), they are taken from the motion's spectrum as if it were
/// stationary. Measured under the paper's motion on LF (`gfins check`, 300 runs): sampled,
/// simulated / predicted 0.86–0.98; stationary, 0.93–2.9.
pub(crate) fn motion_adev_warning(settings: &Scenario) -> Option<String> {
    let m = settings.motion.as_ref().filter(|m| m.rotates())?;
    if m.sampled.is_some() {
        Some(
            "the motion term's Allan deviations for a sampled motion are taken from its \
             spectrum as if it were stationary (up to 16 % high under the paper's motion \
             sampled on LF); describe the motion by sinusoids for the exact expectation"
                .to_string(),
        )
    } else if settings.leakage == LeakageModel::Stationary {
        Some(
            "with the stationary leakage the motion term's Allan deviations have only its \
             local form (no start: the angular-velocity error's offset times the motion's \
             lines is left out; up to 2.9x low under the paper's motion on LF); use the \
             finite-record leakage for the exact expectation"
                .to_string(),
        )
    } else {
        None
    }
}

/// With gravity, the vertical bounds of `position` with the second-order tilt term
/// ([`vertical`]), for the tilt bounds `ori95` of the noise sources `sources`; with `alone`,
/// the 95 % point of the second-order terms alone there (the gravity tilt's contribution).
pub(crate) fn earth_vertical(
    position: &mut IntegralBounds,
    nav: &crate::navigation::Navigation,
    fs: f64,
    time_s: &[f64],
    sources: &[vertical::TiltSource<'_>],
    ori95: &Axes<Vec<f64>>,
    alone: Option<&mut Vec<f64>>,
) {
    if nav.gravity_m_s2.is_none() {
        return;
    }
    let tilt = crate::navigation::vertical_tilt_mean_m(nav, time_s, &ori95.x, &ori95.y);
    vertical::apply(
        position,
        nav,
        fs,
        time_s,
        sources,
        [&ori95.x, &ori95.y],
        &tilt,
        alone,
    );
}

/// With gravity: the second-order tilt term's mean (`position_error_mean_m`), the
/// analysis' domain (`linear_analysis_valid_until_s`) and, when an output time passes it, the
/// warning.
pub(crate) fn apply_linear_domain(
    b: &mut NoiseBudget,
    nav: &crate::navigation::Navigation,
    mean_z: Option<Vec<f64>>,
) {
    if nav.gravity_m_s2.is_none() {
        return;
    }
    let ori = &b.orientation_error_p95_rad;
    let mean = mean_z.unwrap_or_else(|| {
        crate::navigation::vertical_tilt_mean_m(nav, &b.time_s, &ori.x, &ori.y)
            .into_iter()
            .map(|v| -v.abs())
            .collect()
    });
    let [x, y, z] = crate::navigation::linear_domain_s(&b.time_s, [&ori.x, &ori.y]);
    let zeros = vec![0.0; b.time_s.len()];
    b.position_error_mean_m = Some(Axes {
        x: zeros.clone(),
        y: zeros,
        z: mean,
    });
    b.linear_analysis_valid_until_s = Some(Axes { x, y, z });
    if let Some(w) = linear_domain_warning(&[x, y, z]) {
        b.warnings.push(w);
    }
}

/// The warning for a linear analysis on Earth that ends within the record (one line).
pub(crate) fn linear_domain_warning(until: &[Option<f64>; 3]) -> Option<String> {
    until.iter().any(|t| t.is_some()).then(|| {
        let f = |t: &Option<f64>| t.map_or("holds throughout".to_string(), |t| format!("ends at {t:.4} s"));
        format!(
            "the linear analysis of navigation on Earth ends within the record (x: {}, y: {}, z: {}; \
             where the tilt 95 % bound reaches {} rad): the position and orientation bounds \
             beyond are outside its domain (the strapdown simulator, `check` on Earth, runs \
             the navigator as built)",
            f(&until[0]),
            f(&until[1]),
            f(&until[2]),
            crate::navigation::DOMAIN_TILT_RAD,
        )
    })
}

/// The median of |Z| for a standard normal Z.
pub(crate) const MEDIAN_ABS_NORMAL: f64 = 0.674_489_750_196_081_7;

/// The PSDs of stage 2, on the grid.
struct Spectra {
    accelerometer: Vec<f64>,
    linear_direct: [Vec<f64>; 3],
    linear_leakage: [Vec<f64>; 3],
    motion: Option<[Vec<f64>; 3]>,
    linear_total: [Vec<f64>; 3],
    angular_acceleration: [Vec<f64>; 3],
    angular_velocity: [Vec<f64>; 3],
}

/// The Allan deviations of stage 3, per axis and τ.
#[derive(Default)]
struct AllanStage {
    linear_acceleration: [Vec<f64>; 3],
    angular_velocity: [Vec<f64>; 3],
    angular_acceleration: [Vec<f64>; 3],
}

impl AllanStage {
    /// Every Allan deviation is finite.
    fn is_finite(&self) -> bool {
        all_finite(
            self.linear_acceleration
                .iter()
                .chain(&self.angular_velocity)
                .chain(&self.angular_acceleration),
        )
    }
}

/// The bias `b_k = Ω₀ᵀM_kΩ₀` of an initial angular-velocity error in a one-segment Hann
/// periodogram: a constant leaks into the first bin only (periodic Hann: `|W(1/T)|² =
/// (N/4)²`, `Σw² = 3N/8`), `G(1/T) = E[b_k²]·T/3`, with `E[b_k²] = σ⁴(tr(M_k)² + 2tr(M_k²))`.
pub(crate) fn add_initial_rate_bias(
    mp: &mut [Vec<f64>; 3],
    est: &crate::geometry::Estimator,
    omega0_var: f64,
    record: &Record,
) {
    if omega0_var == 0.0 {
        return;
    }
    let bias = bias_bin1(est, omega0_var, record);
    for (series, b) in mp.iter_mut().zip(bias) {
        if let Some(first) = series.first_mut() {
            *first += b;
        }
    }
}

/// The first bin's PSD of the bias `Ω₀ᵀM_kΩ₀` per linear axis (see [`add_initial_rate_bias`]).
fn bias_bin1(est: &crate::geometry::Estimator, omega0_var: f64, record: &Record) -> [f64; 3] {
    std::array::from_fn(|k| {
        let m = &est.quadratic[k];
        let tr: f64 = (0..3).map(|i| m[i][i]).sum();
        let tr2: f64 = (0..3)
            .map(|i| (0..3).map(|j| m[i][j] * m[j][i]).sum::<f64>())
            .sum();
        omega0_var * omega0_var * (tr * tr + 2.0 * tr2) * record.duration_s() / 3.0
    })
}

/// The gain of the initial angular-velocity error's cross term `2Ω₀ᵀM n` on the Allan
/// variance of the integrated noise, `4σ²·Σ_a (M e_a)ᵀC(M e_a)` for `Ω₀ ~ N(0, σ²I)`.
///
/// With Ω₀ constant, the term is a fixed combination of the angular-velocity error, whose
/// increments are stationary (Ω̂ − Ω is the trapezoid integral from zero of stationary noise):
/// the overlapping estimator's expectation is the stationary one at every offset — the
/// model's Allan variance of the integral ([`Predictor`]'s `unit_int`, every term's power
/// included, below 1/T too) times this gain, exactly. The grid of bins k/T (the periodogram's
/// form, which the spectra report) holds only the part of the power below 1/T that the
/// window leaks into k ≥ 1.
pub(crate) fn omega0_cross_gain(m: &[[f64; 3]; 3], c: &[[f64; 3]; 3], omega0_var: f64) -> f64 {
    if omega0_var == 0.0 {
        return 0.0;
    }
    let q: f64 = (0..3)
        .map(|a| {
            // x = M e_a, the a-th column.
            let x: [f64; 3] = std::array::from_fn(|b| m[b][a]);
            (0..3)
                .map(|i| (0..3).map(|j| x[i] * c[i][j] * x[j]).sum::<f64>())
                .sum::<f64>()
        })
        .sum();
    4.0 * omega0_var * q
}

/// An initial angular-velocity error with an estimator whose angular rows are quadratic (they
/// would feed the error back into Ω̇ as a constant bias, outside the first-order analysis).
pub(crate) fn check_initial_rate_error(
    est: &crate::geometry::Estimator,
    nav: &crate::navigation::Navigation,
) -> Result<()> {
    if nav.initial_angular_velocity_error_rad_s > 0.0 && (3..6).any(|k| est.has_quadratic(k)) {
        return Err(Error::invalid(
            "initial_angular_velocity_error_rad_s",
            "this array's angular rows have quadratic terms, which turn an initial angular-\
             velocity error into a growing angular-acceleration bias outside the first-order \
             analysis; it is supported for estimators without (the cube, the tensor estimator)",
        ));
    }
    Ok(())
}

/// The navigation bounds as axes (the tilt part only with gravity).
#[allow(clippy::type_complexity)]
pub(crate) fn nav_axes(
    b: crate::navigation::NavBounds,
    nav: &crate::navigation::Navigation,
) -> (Axes<Vec<f64>>, Axes<Vec<f64>>, Option<Axes<Vec<f64>>>) {
    let axes = |[x, y, z]: [Vec<f64>; 3]| Axes { x, y, z };
    (
        axes(b.position),
        axes(b.orientation),
        nav.gravity_m_s2.is_some().then(|| axes(b.tilt_position)),
    )
}

/// Every value of every series is finite.
fn all_finite<'a>(mut series: impl Iterator<Item = &'a Vec<f64>>) -> bool {
    series.all(|v| v.iter().all(|x| x.is_finite()))
}

/// The PSD at `f_hz` of the integral of a quantity whose PSD there is `g`: `g / (2πf)²`.
fn integrated_psd(g: f64, f_hz: f64) -> f64 {
    g / (2.0 * PI * f_hz).powi(2)
}

/// The two-sided 95 % bound `1.96·√(gain·v)` of a zero-mean Gaussian error of variance
/// `gain·v` at each time.
fn p95_bound(unit_var: &[f64], gain: f64) -> Vec<f64> {
    unit_var
        .iter()
        .map(|v| P95_FACTOR * (gain * v).sqrt())
        .collect()
}

/// With the structure function at hand the leakage's Allan variance is exact: the overlapping
/// estimator's expectation over the record at the nearest lag m = τ·fs, (fluctuation, mean
/// drift) per τ.
fn exact_leak_avar(d: &[f64], fs: f64, taus: &[f64]) -> (Vec<f64>, Vec<f64>) {
    taus.par_iter()
        .map(|&t| {
            let m = ((t * fs).round() as usize).clamp(1, d.len() / 2);
            let (fl, mean) = windowed::allan_of_square(d, fs, m);
            (2.0 * fl, mean)
        })
        .unzip()
}

/// The spectral integrals of the model (absolute, unit gain) that the engine needs.
struct ModelQuadratures {
    /// Record-averaged variance of the angular-velocity error.
    v_bar: f64,
    /// Its Hann-squared-weighted mean square (finite record only).
    hann_mean_square: Option<f64>,
    /// Its mean square over each τ's window coverage (finite record only).
    window_mean_square: Vec<Option<f64>>,
    /// Allan variances of the quantity and of its integral per τ.
    unit_lin: Vec<f64>,
    unit_int: Vec<f64>,
    /// Times of the bounds and the variance of the double integral from zero at each.
    time_s: Vec<f64>,
    unit_var: Vec<f64>,
    /// The variance of the single integral from zero at each time (the angular-velocity
    /// error's, for unit gain).
    single_var: Vec<f64>,
}

/// The model's integrals; the mean squares only for a finite record, and the per-τ window
/// ones only with `windows`.
fn model_quadratures(
    band: &BandLimitedModel,
    record: &Record,
    taus: &[f64],
    finite: bool,
    windows: bool,
    single: bool,
) -> ModelQuadratures {
    let t_rec = record.duration_s();
    let mean_square = |w: TimeWeight| band.integrate(&Kernel::WeightedMeanSquare { weight: w });
    let window_mean_square = model_quadratures_windows(band, record, taus, finite && windows);
    let avar = |tau: f64, integrated: bool| {
        band.integrate(&Kernel::Allan {
            tau_s: tau,
            integrated,
        })
    };
    let (unit_lin, unit_int) = taus
        .par_iter()
        .map(|&t| (avar(t, false), avar(t, true)))
        .unzip();
    // Position and orientation, Gaussian part: the double integral from zero of the direct
    // errors, exact finite-time kernel.
    let time_s = record.output_times_s();
    let (unit_var, single_var) = time_s
        .par_iter()
        .map(|&t| {
            (
                band.integrate(&Kernel::DoubleIntegral { time_s: t }),
                if single {
                    band.integrate(&Kernel::SingleIntegral { time_s: t })
                } else {
                    0.0
                },
            )
        })
        .unzip();
    ModelQuadratures {
        v_bar: mean_square(TimeWeight::uniform(t_rec)),
        hann_mean_square: finite
            .then(|| mean_square(TimeWeight::HannSquared { duration_s: t_rec })),
        window_mean_square,
        unit_lin,
        unit_int,
        time_s,
        unit_var,
        single_var,
    }
}

/// The mean square of the angular-velocity error (absolute, unit gain) over each τ's window
/// coverage, when `finite`.
fn model_quadratures_windows(
    band: &BandLimitedModel,
    record: &Record,
    taus: &[f64],
    finite: bool,
) -> Vec<Option<f64>> {
    let t_rec = record.duration_s();
    taus.par_iter()
        .map(|&t| {
            finite.then(|| {
                let (x, y) = (2.0 * t, (t_rec - 2.0 * t).max(0.0));
                band.integrate(&Kernel::WeightedMeanSquare {
                    weight: TimeWeight::Trapezoid {
                        a_s: x.min(y),
                        b_s: x.max(y),
                    },
                })
            })
        })
        .collect()
}

/// One PSD of a grid Allan sum ([`grid_avars`]): its values on the record's bins, divided by
/// `(2πf)²` when `integrated` (the PSD of the quantity's integral), and the factor of the
/// estimator's kernel on them (`allan::Sampling`).
#[derive(Clone, Copy)]
pub(crate) struct GridPsd<'a> {
    psd: &'a [f64],
    integrated: bool,
    sampling: Sampling,
}

impl<'a> GridPsd<'a> {
    /// `psd` with the kernel factor `sampling`.
    pub(crate) fn new(psd: &'a [f64], sampling: Sampling) -> Self {
        GridPsd {
            psd,
            integrated: false,
            sampling,
        }
    }

    /// The integral of the quantity whose PSD is `psd` (`psd/(2πf)²`), with `sampling`.
    fn integrated(psd: &'a [f64], sampling: Sampling) -> Self {
        GridPsd {
            psd,
            integrated: true,
            sampling,
        }
    }
}

/// Allan variances of `K` PSDs on the record's grid `freq` (`f_k = k·Δf`, k ≥ 1), each with
/// its estimator's kernel (`allan::Sampling`), by the grid rule with the f = 0 point: the
/// trapezoid sum `2 Σ_m w_m G_m c(f_m) sin⁴(πf_mτ)/(πf_mτ)² Δf`, m = 0..=K (`w` = ½ at the
/// last point, the kernel 0 at f = 0). All `K` share one pass over the grid, whose weights are
/// made a block at a time ([`crate::allan::avar_uniform`]): no grid-length copy is made.
pub(crate) fn grid_avars<const K: usize>(
    freq: &[f64],
    psds: [GridPsd<'_>; K],
    taus: &[f64],
) -> Result<[Vec<f64>; K]> {
    let n = freq.len() + 1;
    // The grid's step as the rule sees it (from its end points), and the kernel factors
    // computed once for PSDs that share one.
    let df = freq.last().copied().unwrap_or(0.0) / freq.len() as f64;
    let first_with: [usize; K] = std::array::from_fn(|k| {
        (0..k)
            .find(|&j| psds[j].sampling == psds[k].sampling)
            .unwrap_or(k)
    });
    crate::allan::avar_uniform(n, df, taus, |m0, out| {
        for (j, q) in out.iter_mut().enumerate() {
            let m = m0 + j;
            if m == 0 {
                *q = [0.0; K];
                continue;
            }
            let f = freq[m - 1];
            let w = if m == n - 1 { 0.5 * df } else { df };
            let mut factor = [1.0; K];
            for k in 0..K {
                factor[k] = if first_with[k] < k {
                    factor[first_with[k]]
                } else {
                    psds[k].sampling.factor(f)
                };
            }
            for k in 0..K {
                let g = psds[k].psd[m - 1];
                let g = if psds[k].integrated {
                    integrated_psd(g, f)
                } else {
                    g
                };
                q[k] = w * (g * factor[k]) / (f * f);
            }
        }
    })
}

/// The four grid PSDs of the corrections the estimator on samples adds to the continuous-kernel
/// Allan variances of the direct terms ([`corrections_of`]): the model's PSD `gn` with and
/// without the samples' factor, its integral's with and without the trapezoid rule's.
fn correction_psds(gn: &[f64], fs: f64) -> [GridPsd<'_>; 4] {
    let lin = Sampling::Samples { sample_rate_hz: fs };
    let int = Sampling::TrapezoidIntegral { sample_rate_hz: fs };
    [
        GridPsd::new(gn, lin),
        GridPsd::new(gn, Sampling::Continuous),
        GridPsd::integrated(gn, int),
        GridPsd::integrated(gn, Sampling::Continuous),
    ]
}

/// What the estimator on samples adds to the continuous-kernel Allan variances of the direct
/// terms (quadratures of the model): `∫G·K·(c − 1)` by the grid rule, as the difference of
/// the grid sums with and without the factor c ([`correction_psds`]), so that the grid's own
/// error on the whole integral cancels. `(linear, integrated)`: c of the samples for the
/// quantity, of the trapezoid integral for its integral (`G/(2πf)²`). The correction lives
/// above ~fs/m, where the record's grid resolves the kernel; below its first bin it is
/// `< (π/N)²/3` relative.
fn corrections_of([a, b, c, d]: [Vec<f64>; 4]) -> (Vec<f64>, Vec<f64>) {
    (
        a.iter().zip(&b).map(|(x, y)| x - y).collect(),
        c.iter().zip(&d).map(|(x, y)| x - y).collect(),
    )
}

fn overflow() -> Error {
    Error::invalid(
        "model",
        "the propagated spectra overflow the range of f64 (the leakage is the square of the \
         angular-velocity noise): the model's noise is too large for this record and array \
         (lower its levels or noise_scale, or shorten the record)",
    )
}

/// A motion must fit the record: sinusoids below Nyquist, a sampled series at the record's
/// rate covering it.
pub(crate) fn check_motion(m: &crate::motion::Motion, record: &Record) -> Result<()> {
    if m.max_frequency_hz() > record.nyquist_hz() {
        return Err(Error::invalid(
            "motion",
            format!(
                "a motion frequency of {} Hz is above the Nyquist frequency {} Hz",
                m.max_frequency_hz(),
                record.nyquist_hz()
            ),
        ));
    }
    if let Some(s) = &m.sampled {
        if (s.sample_rate_hz - record.sample_rate_hz()).abs() > 1e-9 * record.sample_rate_hz() {
            return Err(Error::invalid(
                "motion",
                format!(
                    "{}: sampled at {} Hz but the record is at {} Hz",
                    m.name,
                    s.sample_rate_hz,
                    record.sample_rate_hz()
                ),
            ));
        }
        if (s.omega_rad_s.len() as u64) < record.samples() {
            return Err(Error::invalid(
                "motion",
                format!(
                    "{}: {} samples do not cover the record's {}",
                    m.name,
                    s.omega_rad_s.len(),
                    record.samples()
                ),
            ));
        }
    }
    Ok(())
}

/// One noise source's part in [`leakage_onset`]: its angular covariance gain `C` and linear
/// direct gains `P_kk` (noise scale included), its single-integral variance at the output
/// times and its power in the record's band (both absolute, unit gain).
pub(crate) struct OnsetSource<'a> {
    pub c: [[f64; 3]; 3],
    pub p_linear: [f64; 3],
    pub single_var: &'a [f64],
    pub band_power: f64,
}

/// [`NoiseBudget::leakage_onset_s`] of an estimator driven by independent `sources`: the
/// angular-velocity error covariance is `Σ(t) = Σ_s C_s v_s(t)`, the direct variance
/// `Σ_s P_s,kk·power_s`.
pub(crate) fn leakage_onset(
    est: &crate::geometry::Estimator,
    time_s: &[f64],
    sources: &[OnsetSource<'_>],
) -> Axes<Option<f64>> {
    Axes::from_fn(|k| {
        if !est.has_quadratic(k) {
            return None;
        }
        let direct = sources
            .iter()
            .map(|s| s.p_linear[k] * s.band_power)
            .sum::<f64>()
            .sqrt();
        let m = &est.quadratic[k];
        let rms: Vec<f64> = (0..time_s.len())
            .map(|i| {
                let sigma: [[f64; 3]; 3] = std::array::from_fn(|a| {
                    std::array::from_fn(|b| {
                        sources.iter().map(|s| s.c[a][b] * s.single_var[i]).sum()
                    })
                });
                let ms: [[f64; 3]; 3] = std::array::from_fn(|a| {
                    std::array::from_fn(|b| (0..3).map(|j| m[a][j] * sigma[j][b]).sum())
                });
                let tr1: f64 = (0..3).map(|a| ms[a][a]).sum();
                let tr2: f64 = (0..3)
                    .map(|a| (0..3).map(|b| ms[a][b] * ms[b][a]).sum::<f64>())
                    .sum();
                (2.0 * tr2 + tr1 * tr1).max(0.0).sqrt()
            })
            .collect();
        (direct > 0.0 && rms.iter().all(|v| v.is_finite()))
            .then(|| crossing_time_s(time_s, &rms, direct))
            .flatten()
    })
}

/// The half spectrum `h[0..=K]` of the even unit angular-velocity spectrum ĝ used by the
/// leakage convolution, for the PSD divided by `scale`, and its in-band variance `Σ h[k]Δf`.
///
/// `h[k]`, k ≥ 1: average of `g = G_n/(2πf)²` over the bin `[(k−½)Δf, (k+½)Δf]` (stationary:
/// cut at 1/T); `h[0] = 0` (the zero-frequency component enters as `4V₀·ḡ`).
pub(crate) fn unit_velocity_spectrum(
    band: &BandLimitedModel,
    record: &Record,
    k_bins: usize,
    leakage: LeakageModel,
    scale: f64,
) -> (Vec<f64>, f64) {
    let df = record.resolution_hz();
    let cut = match leakage {
        LeakageModel::FiniteRecord => 0.0,
        LeakageModel::Stationary => df,
    };
    // ∫ G/(scale·(2πf)²) over each bin, divided by its width.
    let norm = 1.0 / (scale * 4.0 * PI * PI * df);
    let mut h = band.uniform_bins(df, k_bins, -2, cut, f64::INFINITY);
    h[0] = 0.0;
    h.iter_mut().for_each(|v| *v *= norm);
    let in_band: f64 = h[1..].iter().sum::<f64>() * df;
    (h, in_band)
}

/// The highest grid frequency where `leak ≥ direct`, refined by log-log interpolation of the
/// ratio to the next bin; `None` if the leakage never reaches the direct term.
fn crossover_hz(
    freq: &[f64],
    direct: impl Fn(usize) -> f64,
    leak: impl Fn(usize) -> f64,
) -> Option<f64> {
    let idx = (0..freq.len()).rev().find(|&i| {
        let l = leak(i);
        l >= direct(i) && l > 0.0
    })?;
    if idx + 1 >= freq.len() {
        return Some(freq[idx]);
    }
    let r0 = (leak(idx) / direct(idx)).ln();
    let r1 = (leak(idx + 1) / direct(idx + 1)).ln();
    if !(r1.is_finite() && r0.is_finite()) || (r0 - r1).abs() < f64::EPSILON {
        return Some(freq[idx]);
    }
    let t = r0 / (r0 - r1);
    let (l0, l1) = (freq[idx].ln(), freq[idx + 1].ln());
    Some((l0 + t * (l1 - l0)).exp())
}
