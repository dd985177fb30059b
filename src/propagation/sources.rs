//! Sensors that are not identical or not independent: per-sensor models and common-mode noise.
//!
//! The noise of sensor `i` is a sum over **sources** `s`, each a spectrum `G_s` that drives a
//! set of sensors `S_s` either independently (each sensor its own realization) or in common
//! (one realization shared by all of them). A model whose terms carry `common_mode_fraction`
//! φ gives two sources: its independent part (each term × (1 − φ)) and its common part (× φ).
//! With `e_i` the estimator's weights of sensor i (a 6-vector), source s has the output gain
//! matrix
//!
//! ```text
//! P_s = Σ_{i∈S_s} e_i e_iᵀ            (independent)      P_s = (Σ_{i∈S_s} e_i)(Σ_{i∈S_s} e_i)ᵀ   (common)
//! ```
//!
//! so the output cross-spectra are `E Σ(f) Eᵀ = Σ_s P_s G_s(f)`: a common-mode noise cancels in
//! every output whose estimator row sums to zero over its sensors. The angular-velocity error
//! is a sum of independent Gaussian parts with covariances `C_s R_s(t, t')` (`C_s` the angular
//! block of `P_s`), so every second-order quantity of the quadratic terms (the leakage
//! spectrum, its mean drift, their Allan variances) is a sum over **pairs** of sources,
//! `Σ_{s,s'} tr(M_k C_s M_k C_s')·B(R_s, R_s') + ½tr(M_k C_s)tr(M_k C_s')·B̄(R_s, R_s')`, of
//! bilinear functionals `B`, `B̄` of which the single-model engine computes the diagonal
//! `L[R] = B(R, R)`. The cross terms follow by polarization from the engine prepared for the
//! summed spectrum: `B(R_s, R_s') = (L[R_s + R_s'] − L[R_s] − L[R_s'])/2` — one leakage
//! convolution (and finite-record periodogram) per pair. Direct terms, the motion term and the
//! bounds are linear in the covariance: sums over sources. The engine ([`super::Predictor`])
//! computes every design this way; one model on every sensor is its one-source case.

use crate::error::Result;
use crate::geometry::SensorArray;

pub(crate) use crate::psd::sensor_models::{check_assignment, gain_matrix};
pub use crate::psd::sensor_models::{SensorModels, Source};

/// At most how many contributions ([`super::NoiseBudget::contributions`]) a budget over
/// `models` has on `record`: each model's components in each of its parts (independent,
/// common mode), the leakage of each part and of each pair of parts, and the motion and
/// initial-error terms.
///
/// # Errors
/// Those of [`crate::psd::AccelerometerModel::band_limited`].
pub fn contributions_bound(
    models: &[crate::psd::AccelerometerModel],
    record: &crate::record::Record,
) -> Result<usize> {
    let mut direct = 0;
    let mut parts = 0;
    for m in models {
        let n_parts = if m.has_common_mode() { 2 } else { 1 };
        direct += n_parts * m.band_limited(record)?.components().len();
        parts += n_parts;
    }
    Ok(direct + parts * (parts + 1) / 2 + 4)
}

impl SensorModels {
    /// The design of `array` with these models on its sensors (noise scale 1), for a
    /// [`super::Predictor`] prepared with [`Self::models`].
    pub fn design(&self, array: SensorArray) -> super::Design {
        super::Design::new(array).with_sensor_models(self.of_sensor.clone())
    }

    /// The noise budget of `array` with these models on its sensors: the engine prepared for
    /// `models` ([`super::Predictor::with_models`]), then [`super::Predictor::budget_of`].
    ///
    /// # Errors
    /// Those of both.
    pub fn predict(
        &self,
        array: &SensorArray,
        settings: &super::Scenario,
    ) -> Result<super::NoiseBudget> {
        super::Predictor::with_models(&self.models, settings)?
            .budget_of(&self.design(array.clone()))
    }

    /// [`Self::predict`] with what `options` asks ([`super::Predictor::budget_with_options`]).
    ///
    /// # Errors
    /// As [`Self::predict`].
    pub fn predict_with_options(
        &self,
        array: &SensorArray,
        settings: &super::Scenario,
        options: super::BudgetOptions,
    ) -> Result<super::NoiseBudget> {
        super::Predictor::with_models(&self.models, settings)?
            .budget_with_options(&self.design(array.clone()), options)
    }

    /// [`Self::predict`] without the contributions ([`super::Predictor::budget_totals_of`]).
    ///
    /// # Errors
    /// As [`Self::predict`].
    pub fn predict_totals(
        &self,
        array: &SensorArray,
        settings: &super::Scenario,
    ) -> Result<super::NoiseBudget> {
        super::Predictor::with_models(&self.models, settings)?
            .budget_totals_of(&self.design(array.clone()))
    }
}
