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

// Small dense linear algebra and per-bin sums read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::geometry::{Estimator, SensorArray};
use crate::psd::AccelerometerModel;

/// The accelerometer model of each sensor of an array.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SensorModels {
    /// The distinct models.
    pub models: Vec<AccelerometerModel>,
    /// `of_sensor[i]`: the index in `models` of sensor i's model.
    pub of_sensor: Vec<usize>,
}

impl SensorModels {
    /// Every one of `sensors` sensors with `model`.
    pub fn uniform(model: &AccelerometerModel, sensors: usize) -> Self {
        SensorModels {
            models: vec![model.clone()],
            of_sensor: vec![0; sensors],
        }
    }

    /// Checks the assignment against an array.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `sensor` when the assignment does not have one entry
    /// per sensor or names a model that is not there.
    pub fn check(&self, array: &SensorArray) -> Result<()> {
        check_assignment(self.models.len(), &self.of_sensor, array)
    }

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
        settings: &super::Settings,
    ) -> Result<super::NoiseBudget> {
        super::Predictor::with_models(&self.models, settings)?
            .budget_of(&self.design(array.clone()))
    }

    /// One model for every sensor and no common-mode term.
    pub fn is_uniform(&self) -> bool {
        let used: std::collections::BTreeSet<usize> = self.of_sensor.iter().copied().collect();
        used.len() <= 1 && used.iter().all(|&m| !self.models[m].has_common_mode())
    }

    /// The noise sources: (spectrum, sensors, common).
    ///
    /// # Errors
    /// Those of [`AccelerometerModel::common_mode_split`].
    pub fn sources(&self) -> Result<Vec<Source>> {
        let mut out = Vec::new();
        for (m, model) in self.models.iter().enumerate() {
            let sensors: Vec<usize> = (0..self.of_sensor.len())
                .filter(|&i| self.of_sensor[i] == m)
                .collect();
            if sensors.is_empty() {
                continue;
            }
            let (independent, common) = model.common_mode_split()?;
            if let Some(model) = independent {
                out.push(Source {
                    model,
                    sensors: sensors.clone(),
                    common: false,
                });
            }
            if let Some(model) = common {
                out.push(Source {
                    model,
                    sensors,
                    common: true,
                });
            }
        }
        Ok(out)
    }
}

/// One noise source: a spectrum driving a set of sensors, independently or in common.
#[derive(Debug, Clone, PartialEq)]
pub struct Source {
    /// Its spectrum (no common-mode part of its own).
    pub model: AccelerometerModel,
    /// The sensors it drives (indices into the array).
    pub sensors: Vec<usize>,
    /// One realization shared by all of `sensors` (else one each).
    pub common: bool,
}

impl Source {
    /// The output gain matrix `P_s` (module docs).
    pub fn gain_matrix(&self, est: &Estimator) -> [[f64; 6]; 6] {
        gain_matrix(est, &self.sensors, self.common)
    }
}

/// The output gain matrix `P_s` of a source on `sensors` (module docs).
pub(crate) fn gain_matrix(est: &Estimator, sensors: &[usize], common: bool) -> [[f64; 6]; 6] {
    let mut p = [[0.0; 6]; 6];
    if common {
        let mut v = [0.0; 6];
        for &i in sensors {
            for k in 0..6 {
                v[k] += est.weights[i][k];
            }
        }
        for a in 0..6 {
            for b in 0..6 {
                p[a][b] = v[a] * v[b];
            }
        }
    } else {
        for &i in sensors {
            let w = &est.weights[i];
            for a in 0..6 {
                for b in 0..6 {
                    p[a][b] += w[a] * w[b];
                }
            }
        }
    }
    p
}

/// Checks that `of_sensor` gives each sensor of `array` one of `models` models
/// ([`SensorModels::check`]).
///
/// # Errors
/// As [`SensorModels::check`].
pub(crate) fn check_assignment(
    models: usize,
    of_sensor: &[usize],
    array: &SensorArray,
) -> Result<()> {
    if models == 0 {
        return Err(Error::invalid("sensor", "no accelerometer model"));
    }
    if of_sensor.len() != array.sensors().len() {
        return Err(Error::invalid(
            "sensor",
            format!(
                "{} per-sensor models for an array of {} sensors",
                of_sensor.len(),
                array.sensors().len()
            ),
        ));
    }
    if let Some((i, m)) = of_sensor.iter().enumerate().find(|(_, &m)| m >= models) {
        return Err(Error::invalid(
            format!("sensor {}", i + 1),
            format!("model index {m} but only {models} models"),
        ));
    }
    Ok(())
}
