//! The accelerometer model of each sensor of an array: which model, of several, drives each
//! sensor (the engine's sources are built from it, [`crate::propagation::sources`]).

// Small dense linear algebra reads best with explicit indices.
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
    /// The output gain matrix `P_s` ([`crate::propagation::sources`]).
    pub fn gain_matrix(&self, est: &Estimator) -> [[f64; 6]; 6] {
        gain_matrix(est, &self.sensors, self.common)
    }
}

/// The output gain matrix `P_s` of a source on `sensors` ([`crate::propagation::sources`]).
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
