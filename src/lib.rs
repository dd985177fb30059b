#![doc = include_str!("../README.md")]
//!
//! # Conventions
//!
//! * **SI units everywhere**; identifiers carry their unit (`f_hz`, `tau_s`, `half_size_m`,
//!   `sample_rate_hz`). Frequencies are in Hz: the paper's `ω` and `dω/2π` become `f` and `df`.
//! * **Spectra are one-sided** PSDs `G(f)`, `f ≥ 0`, in `[unit]²/Hz`, with
//!   `∫₀^{fs/2} G df` = variance; ASD = `√G`. White noise of level `G₀` sampled at fs has
//!   variance `G₀·fs/2`.
//! * **Allan deviation** from a PSD: `σ²(τ) = 2∫ G(f) sin⁴(πfτ)/(πfτ)² df`; from samples, the
//!   overlapping estimator.
//! * **The record** (fs, T) is an explicit input of every prediction. Spectra are given on
//!   `f_k = k/T`, `k = 1..=⌊fs·T/2⌋`; models are band-limited at fs/2.
//! * **Lowest frequency.** A model term's `f_min_hz` if it has one; otherwise 0 when the
//!   term's PSD is integrable at f → 0 (power-law exponent > −1), else `1/T`: within a record,
//!   noise below 1/T is indistinguishable from a bias, a systematic error left out here, as in
//!   the paper. Results for such red terms depend on T, never on any grid resolution. An
//!   explicit `f_min_hz = 0` on such a term is refused: its angular velocity and position error
//!   diverge at f = 0.
//! * **Axes and outputs**: estimator outputs are ordered `[a_x, a_y, a_z, Ω̇_x, Ω̇_y, Ω̇_z]`.
//!
//! See `docs/theory.md` for the equations as implemented, and where they depart from the
//! paper (its Eq. 6 is 4× low; its leakage integral needs the finite-record treatment).

#![warn(missing_docs)]
#![deny(clippy::float_cmp)]

pub mod allan;
pub mod check;
pub mod error;
mod fft;
#[cfg(feature = "charts")]
pub mod figures;
pub mod files;
pub mod geometry;
pub mod input;
pub mod motion;
pub mod navigation;
pub mod output;
#[cfg(feature = "charts")]
pub mod plot;
pub mod propagation;
pub mod psd;
pub mod quad;
pub mod record;
pub use output::report;
pub mod simulate;
pub mod spec;
pub mod stats;
pub mod sweep;
pub mod synthesis;
pub mod tolerance;
pub mod toml_text;

pub use allan::AllanDeviation;
pub use error::{Error, Result};
pub use geometry::{Estimator, Sensor, SensorArray};
#[doc(hidden)]
pub use propagation::Settings;
pub use propagation::{
    predict, Axes, BudgetOptions, Design, LeakageModel, NoiseBudget, Predictor, Scenario,
};
pub use psd::{AccelerometerModel, Psd};
pub use record::Record;

impl std::str::FromStr for LeakageModel {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "finite-record" => Ok(LeakageModel::FiniteRecord),
            "stationary" => Ok(LeakageModel::Stationary),
            _ => Err(format!(
                "unknown leakage model `{s}`: expected finite-record or stationary"
            )),
        }
    }
}
