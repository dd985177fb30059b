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
//! bounds are linear in the covariance: sums over sources.

// Small dense linear algebra and per-bin sums read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::{
    all_finite, crossover_hz, grid_avar, integrated_psd, overflow, p95_bound, AllanStage,
    NoiseBudget, Predictor, Settings, Spectra,
};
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
        if self.models.is_empty() {
            return Err(Error::invalid("sensor", "no accelerometer model"));
        }
        if self.of_sensor.len() != array.sensors().len() {
            return Err(Error::invalid(
                "sensor",
                format!(
                    "{} per-sensor models for an array of {} sensors",
                    self.of_sensor.len(),
                    array.sensors().len()
                ),
            ));
        }
        if let Some((i, m)) = self
            .of_sensor
            .iter()
            .enumerate()
            .find(|(_, &m)| m >= self.models.len())
        {
            return Err(Error::invalid(
                format!("sensor {}", i + 1),
                format!("model index {m} but only {} models", self.models.len()),
            ));
        }
        Ok(())
    }

    /// One model for every sensor and no common-mode term: the single-model engine applies.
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
        let mut p = [[0.0; 6]; 6];
        if self.common {
            let mut v = [0.0; 6];
            for &i in &self.sensors {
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
            for &i in &self.sensors {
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
}

/// The leakage quantities of one prepared engine in absolute units (unit quantities × scale²).
struct Leak {
    fluct: Vec<f64>,
    mean: Vec<f64>,
    fluct_avar: Vec<f64>,
    mean_avar: Vec<f64>,
    vel_avar: Vec<f64>,
}

fn leak_of(p: &Predictor, angular: bool) -> Result<Leak> {
    let s2 = p.scale * p.scale;
    let abs = |v: &[f64]| -> Vec<f64> { v.iter().map(|x| x.max(0.0) * s2).collect() };
    let signed = |v: &[f64]| -> Vec<f64> { v.iter().map(|x| x * s2).collect() };
    Ok(Leak {
        fluct: abs(&p.unit_leak),
        mean: signed(&p.unit_mean),
        fluct_avar: abs(&p.unit_leak_avar),
        mean_avar: signed(&p.unit_mean_avar),
        vel_avar: if angular {
            abs(p.angular_leak_vel_avar()?)
        } else {
            Vec::new()
        },
    })
}

/// `(L_u − L_a − L_b)/2`, the cross term by polarization.
fn cross(u: &[f64], a: &[f64], b: &[f64]) -> Vec<f64> {
    u.iter()
        .zip(a.iter().zip(b))
        .map(|(u, (a, b))| 0.5 * (u - a - b))
        .collect()
}

fn tr_mcmc(m: &[[f64; 3]; 3], c1: &[[f64; 3]; 3], c2: &[[f64; 3]; 3]) -> f64 {
    let mul = |a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]| -> [[f64; 3]; 3] {
        std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
    };
    let x = mul(&mul(m, c1), &mul(m, c2));
    x[0][0] + x[1][1] + x[2][2]
}

fn tr_mc(m: &[[f64; 3]; 3], c: &[[f64; 3]; 3]) -> f64 {
    (0..3)
        .map(|a| (0..3).map(|b| m[a][b] * c[b][a]).sum::<f64>())
        .sum()
}

fn angular_block(p: &[[f64; 6]; 6]) -> [[f64; 3]; 3] {
    std::array::from_fn(|a| std::array::from_fn(|b| p[3 + a][3 + b]))
}

/// The noise budget of `array` whose sensors have the models `models` (module docs). With one
/// model for all sensors and no common-mode term this is [`super::predict`].
///
/// # Errors
/// Those of [`Predictor::new`] and [`Predictor::budget`]; [`Error::InvalidParameter`] when the
/// assignment does not fit the array.
pub fn predict_sensors(
    models: &SensorModels,
    array: &SensorArray,
    settings: &Settings,
) -> Result<NoiseBudget> {
    models.check(array)?;
    if models.is_uniform() {
        let mut b = super::predict(&models.models[models.of_sensor[0]], array, settings)?;
        if models.models.len() > 1 {
            // The sensors have different models: no single set of components describes them.
            b.accelerometer_components.clear();
            b.inputs.sensor_models = Some(models.clone());
        }
        return Ok(b);
    }
    let est = array.estimator()?;
    super::check_initial_rate_error(&est, &settings.navigation)?;
    let sources = models.sources()?;
    let n_src = sources.len();
    let quad: Vec<bool> = (0..6).map(|k| est.has_quadratic(k)).collect();
    let any_quad = quad.iter().any(|&q| q);
    let angular_quad = quad[3..].iter().any(|&q| q);
    // Prepared engines: one per source, and with leakage one per pair of sources.
    let pairs: Vec<(usize, usize)> = if any_quad {
        (0..n_src)
            .flat_map(|a| (a + 1..n_src).map(move |b| (a, b)))
            .collect()
    } else {
        Vec::new()
    };
    let mut jobs: Vec<AccelerometerModel> = sources.iter().map(|s| s.model.clone()).collect();
    for &(a, b) in &pairs {
        jobs.push(AccelerometerModel::sum(
            &sources[a].model,
            &sources[b].model,
        )?);
    }
    let prepared: Vec<Predictor> = jobs
        .par_iter()
        .map(|m| Predictor::new(m, settings))
        .collect::<Result<_>>()?;
    let (single, pair_pred) = prepared.split_at(n_src);
    let p: Vec<[[f64; 6]; 6]> = sources.iter().map(|s| s.gain_matrix(&est)).collect();
    let c: Vec<[[f64; 3]; 3]> = p.iter().map(angular_block).collect();
    let p0 = &single[0];
    let k_bins = p0.freq.len();
    let n_tau = p0.taus.len();

    // Bilinear leakage quantities B(s, s') for every ordered pair.
    let leaks: Vec<Leak> = if any_quad {
        single
            .iter()
            .chain(pair_pred)
            .map(|pr| leak_of(pr, angular_quad))
            .collect::<Result<_>>()?
    } else {
        Vec::new()
    };
    let pair_leak = |a: usize, b: usize| -> Leak {
        if a == b {
            let l = &leaks[a];
            return Leak {
                fluct: l.fluct.clone(),
                mean: l.mean.clone(),
                fluct_avar: l.fluct_avar.clone(),
                mean_avar: l.mean_avar.clone(),
                vel_avar: l.vel_avar.clone(),
            };
        }
        let (a, b) = (a.min(b), a.max(b));
        let idx = n_src + pairs.iter().position(|&x| x == (a, b)).unwrap_or(0);
        let (u, la, lb) = (&leaks[idx], &leaks[a], &leaks[b]);
        Leak {
            fluct: cross(&u.fluct, &la.fluct, &lb.fluct)
                .into_iter()
                .map(|v| v.max(0.0))
                .collect(),
            mean: cross(&u.mean, &la.mean, &lb.mean),
            fluct_avar: cross(&u.fluct_avar, &la.fluct_avar, &lb.fluct_avar)
                .into_iter()
                .map(|v| v.max(0.0))
                .collect(),
            mean_avar: cross(&u.mean_avar, &la.mean_avar, &lb.mean_avar),
            vel_avar: if angular_quad {
                cross(&u.vel_avar, &la.vel_avar, &lb.vel_avar)
                    .into_iter()
                    .map(|v| v.max(0.0))
                    .collect()
            } else {
                Vec::new()
            },
        }
    };
    // Per output k: Σ_{s,s'} tr(M C_s M C_s')·B + ½tr(M C_s)tr(M C_s')·B̄ for the spectrum
    // (fluct, mean), the Allan variances (fluct_avar, mean_avar) and the integrated leakage.
    let mut leak_psd: Vec<Vec<f64>> = vec![vec![0.0; k_bins]; 6];
    let mut leak_avar: Vec<Vec<f64>> = vec![vec![0.0; n_tau]; 6];
    let mut leak_vel_avar: Vec<Vec<f64>> = vec![vec![0.0; n_tau]; 6];
    if any_quad {
        for a in 0..n_src {
            for b in 0..n_src {
                let l = pair_leak(a, b);
                for k in (0..6).filter(|&k| quad[k]) {
                    let m = &est.quadratic[k];
                    let g = tr_mcmc(m, &c[a], &c[b]);
                    let h = 0.5 * tr_mc(m, &c[a]) * tr_mc(m, &c[b]);
                    for i in 0..k_bins {
                        leak_psd[k][i] += g * l.fluct[i] + h * l.mean[i];
                    }
                    for i in 0..n_tau {
                        leak_avar[k][i] += g * l.fluct_avar[i] + 2.0 * h * l.mean_avar[i];
                        if k >= 3 {
                            leak_vel_avar[k][i] += g * l.vel_avar[i];
                        }
                    }
                }
            }
        }
    }
    // Direct spectra, motion, totals.
    // As a periodogram of the record shows them (see `Predictor::spectra`), and the model's
    // for the angular velocity.
    let direct_of = |grid: &dyn Fn(&Predictor) -> &[f64]| -> Vec<Vec<f64>> {
        (0..6)
            .map(|k| {
                (0..k_bins)
                    .map(|i| (0..n_src).map(|s| p[s][k][k] * grid(&single[s])[i]).sum())
                    .collect()
            })
            .collect()
    };
    let direct = direct_of(&|q| &q.gn_window);
    let model_direct = direct_of(&|q| &q.gn);
    // The motion term summed over the sources, with the initial angular-velocity error's
    // variance `omega0_var` in it.
    let motion_sum = |omega0_var: f64| -> Result<Option<[Vec<f64>; 3]>> {
        let mut motion: Option<[Vec<f64>; 3]> = None;
        for s in 0..n_src {
            if let Some(m) = single[s].motion_psd_with(&est, &c[s], 1.0, omega0_var, false)? {
                match &mut motion {
                    None => motion = Some(m),
                    Some(t) => {
                        for a in 0..3 {
                            t[a].iter_mut().zip(&m[a]).for_each(|(x, y)| *x += y);
                        }
                    }
                }
            }
        }
        Ok(motion)
    };
    let omega0_var = p0.omega0_var();
    let mut motion = motion_sum(omega0_var)?;
    // The Allan variances take the motion without the initial error, whose cross term is
    // added exactly (`omega0_cross_gain`).
    let without_omega0 = if omega0_var > 0.0 {
        motion_sum(0.0)?
    } else {
        None
    };
    if let Some(m) = &mut motion {
        super::add_initial_rate_bias(m, &est, omega0_var, &settings.record);
    }
    let motion_for_allan = if omega0_var > 0.0 {
        without_omega0.as_ref()
    } else {
        motion.as_ref()
    };
    let n_sensors = array.sensors().len() as f64;
    let accelerometer: Vec<f64> = (0..k_bins)
        .map(|i| {
            (0..n_src)
                .map(|s| sources[s].sensors.len() as f64 * single[s].gn[i])
                .sum::<f64>()
                / n_sensors
        })
        .collect();
    let linear_direct: [Vec<f64>; 3] = std::array::from_fn(|a| direct[a].clone());
    let linear_leakage: [Vec<f64>; 3] = std::array::from_fn(|a| leak_psd[a].clone());
    let linear_total: [Vec<f64>; 3] = std::array::from_fn(|a| {
        (0..k_bins)
            .map(|i| direct[a][i] + leak_psd[a][i] + motion.as_ref().map_or(0.0, |m| m[a][i]))
            .collect()
    });
    let angular_acceleration: [Vec<f64>; 3] = std::array::from_fn(|a| {
        (0..k_bins)
            .map(|i| direct[3 + a][i] + leak_psd[3 + a][i])
            .collect()
    });
    let angular_velocity: [Vec<f64>; 3] = std::array::from_fn(|a| {
        let model: Vec<f64> = (0..k_bins)
            .map(|i| model_direct[3 + a][i] + leak_psd[3 + a][i])
            .collect();
        integrated_psd(&model, &p0.freq)
    });
    // Allan variances.
    // The motion term's, exact for sinusoids on the finite record (the sources' terms are
    // independent: their variances add), else on the grid of its spectrum.
    let exact_motion = match motion_for_allan {
        Some(_) => (0..n_src)
            .map(|s| single[s].exact_motion_avar_with(&est, &c[s], 1.0))
            .collect::<Option<Result<Vec<_>>>>()
            .transpose()?,
        None => None,
    };
    let mut allan = AllanStage::default();
    for a in 0..3 {
        let mut mv = match (motion_for_allan, &exact_motion) {
            (Some(_), Some(e)) => (0..n_tau)
                .map(|i| e.iter().map(|v| v[a][i]).sum())
                .collect(),
            (Some(m), None) => grid_avar(&p0.freq, &m[a], &p0.taus, p0.sampling())?,
            (None, _) => vec![0.0; n_tau],
        };
        for (s, pr) in single.iter().enumerate() {
            let w0 = super::omega0_cross_gain(&est.quadratic[a], &c[s], omega0_var);
            if w0 > 0.0 {
                mv.iter_mut()
                    .zip(&pr.unit_int)
                    .for_each(|(v, u)| *v += w0 * u);
            }
        }
        let sum_over = |gain: &dyn Fn(usize) -> f64, unit: &dyn Fn(&Predictor) -> &[f64], i| {
            (0..n_src)
                .map(|s| gain(s) * unit(&single[s])[i])
                .sum::<f64>()
        };
        allan.linear_acceleration[a] = (0..n_tau)
            .map(|i| {
                (sum_over(&|s| p[s][a][a], &|pr| &pr.unit_lin, i) + leak_avar[a][i] + mv[i]).sqrt()
            })
            .collect();
        allan.angular_velocity[a] = (0..n_tau)
            .map(|i| {
                (sum_over(&|s| c[s][a][a], &|pr| &pr.unit_int, i) + leak_vel_avar[3 + a][i]).sqrt()
            })
            .collect();
        allan.angular_acceleration[a] = (0..n_tau)
            .map(|i| {
                (sum_over(&|s| c[s][a][a], &|pr| &pr.unit_lin, i) + leak_avar[3 + a][i]).sqrt()
            })
            .collect();
    }
    if !allan.is_finite() || !all_finite(linear_total.iter().chain(&angular_velocity)) {
        return Err(overflow());
    }
    // Bounds: the double integral's variance is linear in the covariance.
    let bound = |gain: &dyn Fn(usize) -> f64| -> Vec<f64> {
        let var: Vec<f64> = (0..p0.time_s.len())
            .map(|i| (0..n_src).map(|s| gain(s) * single[s].unit_var[i]).sum())
            .collect();
        p95_bound(&var, 1.0)
    };
    let velocity_bound = |gain: &dyn Fn(usize) -> f64| -> Vec<f64> {
        let var: Vec<f64> = (0..p0.time_s.len())
            .map(|i| (0..n_src).map(|s| gain(s) * single[s].single_var[i]).sum())
            .collect();
        p95_bound(&var, 1.0)
    };
    let (pos95, vel95, ori95, tilt95) = if settings.navigation.is_active() {
        let gains: Vec<crate::navigation::SourceGains<'_>> = (0..n_src)
            .map(|s| crate::navigation::SourceGains {
                kernels: single[s].nav.as_ref().expect("prepared with navigation"),
                double_integral: &single[s].unit_var,
                p: p[s],
            })
            .collect();
        let (pos95, ori95, tilt95) = super::nav_axes(
            crate::navigation::bounds(&gains, &est.quadratic, &settings.navigation),
            &settings.navigation,
        );
        let mut position = super::IntegralBounds::gaussian(pos95);
        let tilt: Vec<_> = (0..n_src)
            .map(|s| single[s].tilt_source(&c[s], 1.0))
            .collect();
        super::earth_vertical(
            &mut position,
            &settings.navigation,
            settings.record.sample_rate_hz(),
            &p0.time_s,
            &tilt,
            &ori95,
        );
        (position, None, ori95, tilt95)
    } else {
        (
            super::IntegralBounds::gaussian(super::Axes::from_fn(|a| bound(&|s| p[s][a][a]))),
            Some(super::Axes::from_fn(|a| velocity_bound(&|s| p[s][a][a]))),
            super::Axes::from_fn(|a| bound(&|s| c[s][a][a])),
            None,
        )
    };
    let spectra = Spectra {
        accelerometer,
        linear_direct,
        linear_leakage,
        motion,
        linear_total,
        angular_acceleration,
        angular_velocity,
    };
    let g0 = p0.gains(array, 1.0)?;
    let mean_z = pos95.mean_z.clone();
    let mut b = p0.assemble(
        models.models[models.of_sensor[0]].clone(),
        array,
        &g0,
        spectra,
        allan,
        super::Stage4 {
            position: pos95,
            velocity: vel95.map(super::IntegralBounds::gaussian),
            ori95,
            tilt95,
        },
    );
    // What assemble took from source 0 alone, for all sources.
    let v_bar = |gain: &dyn Fn(usize) -> f64| -> f64 {
        (0..n_src).map(|s| gain(s) * single[s].v_bar).sum()
    };
    b.angular_velocity_record_rms = super::Axes::from_fn(|a| v_bar(&|s| c[s][a][a]).sqrt());
    let omega_rms = v_bar(&|s| c[s][0][0] + c[s][1][1] + c[s][2][2]).sqrt();
    let t = settings.record.duration_s();
    b.feedback_index = crate::geometry::feedback_index(est.feedback_coefficient(), omega_rms, t);
    b.warnings = super::feedback_warning(b.feedback_index, omega_rms, t)
        .into_iter()
        .collect();
    b.leakage_crossover_hz =
        super::Axes::from_fn(|a| crossover_hz(&p0.freq, &direct[a], &leak_psd[a]));
    let onset: Vec<super::OnsetSource<'_>> = (0..n_src)
        .map(|s| super::OnsetSource {
            c: c[s],
            p_linear: std::array::from_fn(|k| p[s][k][k]),
            single_var: &single[s].single_var,
            band_power: single[s].band_power,
        })
        .collect();
    b.leakage_onset_s = super::leakage_onset(&est, &p0.time_s, &onset);
    b.warnings.extend(super::bounds_without_leakage_warning(
        false,
        settings.navigation.is_active(),
        &est,
    ));
    if let Some(m) = &b.linear_acceleration_motion_asd {
        let w = super::bounds_without_motion_warning(m.x.iter().chain(&m.y).chain(&m.z));
        b.warnings.extend(w);
    }
    b.warnings.extend(super::motion_adev_warning(settings));
    // The domain from the combined bounds (source 0's warning is replaced).
    if let Some(w) = b
        .linear_analysis_valid_until_s
        .as_ref()
        .and_then(|d| super::linear_domain_warning(&[d.x, d.y, d.z]))
    {
        b.warnings.retain(|x| *x != w);
    }
    super::apply_linear_domain(&mut b, &settings.navigation, mean_z);
    // Source 0's budget carries its own warnings: each once.
    let mut seen = std::collections::HashSet::new();
    b.warnings.retain(|w| seen.insert(w.clone()));
    // The sensors have different models: no single set of components describes them.
    b.accelerometer_components.clear();
    b.inputs.sensor_models = Some(models.clone());
    b.inputs.gain_matrix = est.gain_matrix();
    Ok(b)
}
