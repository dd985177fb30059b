//! Allan deviations: from a PSD (model or grid) and from time series.
//!
//! Definition (one-sided PSD G of a rate y, NIST SP 1065 Eq. 65):
//!
//! ```text
//! σ²(τ) = 2 ∫₀^∞ G(f) · sin⁴(πfτ) / (πfτ)² df
//! ```
//!
//! Closed forms (tested): white `G₀` → `G₀/(2τ)`; `h/f` → `2 ln2 · h`; `h/f²` →
//! `(2π²/3)·h·τ`. From samples, the overlapping estimator of [`time_domain`].

pub mod confidence;
pub mod fit;
mod from_psd;
pub mod time_domain;

pub(crate) use from_psd::avar_uniform;
pub use from_psd::{adev_from_grid, adev_from_psd, avar_from_psd, Sampling};
pub use time_domain::{octave_taus, overlapping_adev};

use serde::{Deserialize, Serialize};

/// Allan deviations at a list of averaging times.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AllanDeviation {
    /// Averaging times τ in s (for time series: the multiples of 1/fs actually used).
    pub tau_s: Vec<f64>,
    /// Allan deviation at each τ, in the unit of the rate.
    pub adev: Vec<f64>,
}
