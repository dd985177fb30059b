//! The engine: one set of noise spectra prepared once, then the budget of any design over
//! them — one model for every sensor, per-sensor models and common-mode noise alike.
//!
//! A [`Predictor`] holds the distinct accelerometer models of the designs it will answer,
//! each split into its independent part and its common-mode part (a **spectrum** each,
//! prepared by [`Prepared`]: the grid, the bin integrals, the leakage convolution, the
//! finite-record structure function and its periodogram, the quadratures). A [`Design`] (the
//! array and its estimator, the model of each sensor, the noise scale) turns the spectra into
//! **sources** ([`super::sources`]): spectrum `s` driving the sensors `S_s`, independently or
//! in common, with the output gain matrix `P_s`. Every quantity of the budget is then
//!
//! * **linear in the sources** for the direct terms, the motion term, the Ω₀ cross term and
//!   the Gaussian bounds: `Σ_s P_s,kk·X_s` with `X_s` the unit quantity of spectrum `s`;
//! * **bilinear** for the leakage (the quadratic terms of the angular-velocity error, whose
//!   covariance is `Σ_s C_s R_s`): `Σ_{s,s'} tr(M_k C_s M_k C_s')·B(R_s, R_s') +
//!   ½tr(M_k C_s)tr(M_k C_s')·B̄(R_s, R_s')`, the diagonal `B(R_s, R_s)` being spectrum s's
//!   prepared leakage and the cross terms found by polarization from the spectrum prepared for
//!   the sum, `B(R_s, R_s') = (L[R_s + R_s'] − L[R_s] − L[R_s'])/2`, once per pair of
//!   spectra at preparation.
//!
//! One model without a common-mode part is the one-source case: every sum has one term and
//! every number is the single-spectrum engine's. The position and velocity bounds with the
//! leakage's generalised chi-square ([`super::position_distribution`]) need the covariance
//! `Σ_s C_s R_s` to factor as `C ⊗ R`: they are computed when the design's spectra are
//! proportional (one model, or a common-mode fraction that is the same for all its terms),
//! and otherwise left at the direct part with the warning that says so.

// Small dense linear algebra and per-bin sums read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use std::f64::consts::PI;

use rayon::prelude::*;

mod contributions;

use super::bands::{FrequencyPoints, SpectralGrid};
use super::sources::SensorModels;
use super::{
    all_finite, apply_linear_domain, bounds_without_leakage_warning, bounds_without_motion_warning,
    check_initial_rate_error, crossing_time_s, crossover_hz, earth_vertical, feedback_warning,
    grid_avars, integrated_psd, leakage_onset, linear_domain_warning, motion_adev_warning,
    nav_axes, omega0_cross_gain, overflow, p95_bound, position_distribution, vertical,
    AccelerometerComponent, AdevIntervals, AllanStage, Axes, DesignSummary, GridPsd, Inputs,
    IntegralBounds, NoiseBudget, OnsetSource, Prepared, Scenario, Spectra, Stage4,
};
use crate::error::{Error, Result};
use crate::geometry::{Estimator, SensorArray};
use crate::psd::{AccelerometerModel, BandLimitedModel};

/// One design: the array (sensor positions and axes at its size, and its estimator), the
/// model of each sensor (an index into the [`Predictor`]'s models) and the noise scale.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    /// The array, with its estimator.
    pub array: SensorArray,
    /// `sensor_models[i]`: the index of sensor i's model among the predictor's models; `None`
    /// for the first model on every sensor.
    pub sensor_models: Option<Vec<usize>>,
    /// The factor on every sensor's noise amplitude (ASD); its square on the PSDs.
    pub noise_scale: f64,
}

impl Design {
    /// `array` with the predictor's first model on every sensor, noise scale 1.
    pub fn new(array: SensorArray) -> Self {
        Design {
            array,
            sensor_models: None,
            noise_scale: 1.0,
        }
    }

    /// The same design with the noise amplitude multiplied by `noise_scale`.
    #[must_use]
    pub fn with_noise_scale(mut self, noise_scale: f64) -> Self {
        self.noise_scale = noise_scale;
        self
    }

    /// The same design with sensor i's model `sensor_models[i]` (indices into the
    /// predictor's models).
    #[must_use]
    pub fn with_sensor_models(mut self, sensor_models: Vec<usize>) -> Self {
        self.sensor_models = Some(sensor_models);
        self
    }
}

/// What a budget computes and where its spectra are kept ([`Predictor::budget_with_options`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BudgetOptions {
    /// The budget by contributor ([`NoiseBudget::contributions`]) as well as the totals.
    pub contributions: bool,
    /// The spectra on every bin of the record, or as band means ([`super::bands`]) made as
    /// the budget is computed: on a long record no spectrum of the record's length is made.
    pub frequency_points: FrequencyPoints,
}

impl Default for BudgetOptions {
    /// The budget by contributor on every bin ([`Predictor::budget_of`]).
    fn default() -> Self {
        BudgetOptions {
            contributions: true,
            frequency_points: FrequencyPoints::All,
        }
    }
}

/// The cross terms of a pair of spectra, by polarization (module docs), in absolute units.
#[derive(Debug, Clone)]
struct Cross {
    /// The two spectra (a < b).
    pair: (usize, usize),
    fluct: Vec<f64>,
    mean: Vec<f64>,
    fluct_avar: Vec<f64>,
    mean_avar: Vec<f64>,
    /// The integrated leakage's (angular rows with quadratic terms).
    vel_avar: Vec<f64>,
}

/// How a model's components are read on the grid.
#[derive(Debug, Clone)]
enum Components {
    /// The spectrum of that index is the model itself.
    Spectrum(usize),
    /// The model has a common-mode part: its components on the grid (name, PSD).
    Own(Vec<(String, Vec<f64>)>),
}

/// The engine prepared for a set of accelerometer models and one [`Scenario`] (module docs);
/// [`Self::budget`] and [`Self::summary`] then answer any [`Design`] over those models without
/// preparing again.
///
/// ```
/// use gfins::{AccelerometerModel, Predictor, Record, SensorArray, Scenario};
/// let model = AccelerometerModel::white(1e-6)?;
/// let predictor = Predictor::new(&model, &Scenario::new(Record::new(1.0, 1000.0)?))?;
/// for half_size_m in [0.1, 0.25, 0.5] {
///     let budget = predictor.budget(&SensorArray::cube(half_size_m)?)?;
///     assert!(budget.linear_acceleration_adev.x[0] > 0.0);
/// }
/// # Ok::<(), gfins::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct Predictor {
    settings: Scenario,
    models: Vec<AccelerometerModel>,
    /// Each model's band-limited form (its terms' frequency limits).
    bands: Vec<BandLimitedModel>,
    /// Per model, the spectrum indices of its independent and its common-mode part.
    parts: Vec<[Option<usize>; 2]>,
    spectra: Vec<Prepared>,
    /// `ratio[s][r]`: `Some(α)` when spectrum s is α × spectrum r (structure functions equal to
    /// 1e-9 relative), the condition of the leakage's bounds for several spectra.
    ratio: Vec<Vec<Option<f64>>>,
    cross: Vec<Cross>,
    components: Vec<Components>,
}

/// One source of a design: a spectrum on a set of sensors, its gains (unscaled).
struct Src {
    /// The model whose part it is, and whether the common-mode part.
    model: usize,
    common: bool,
    spectrum: usize,
    sensors: usize,
    p: [[f64; 6]; 6],
    c: [[f64; 3]; 3],
}

/// What the stages take from a design: its estimator, its sources and the noise scale².
pub(crate) struct Gains {
    pub(crate) est: Estimator,
    /// Noise scale squared (the PSD factor).
    pub(crate) k2: f64,
    sources: Vec<Src>,
    /// Per model used (in index order): (model, number of its sensors).
    used: Vec<(usize, usize)>,
    /// Per output k with a quadratic term: the leakage's pair terms (module docs), one per
    /// pair of sources in the order of `pairs`.
    leak: [Vec<LeakTerm>; 6],
    /// The pairs `(i, j)`, `i ≤ j`, of sources the leakage terms are of.
    pairs: Vec<(usize, usize)>,
}

/// One pair term of an output's leakage: `g·B + h·B̄` (g, h with the pair's multiplicity and
/// the unit conversion in them).
#[derive(Clone, Copy)]
struct LeakTerm {
    /// `Diagonal(s)`: spectrum s's unit quantities; `Cross(j)`: the j-th cross term's.
    of: TermOf,
    g: f64,
    h: f64,
}

#[derive(Clone, Copy)]
enum TermOf {
    Diagonal(usize),
    Cross(usize),
}

/// A spectrum's direct PSD per bin as the record's periodogram shows it.
fn window_psd(p: &Prepared) -> &[f64] {
    &p.gn_window
}

/// A spectrum's model PSD per bin.
fn model_psd(p: &Prepared) -> &[f64] {
    &p.gn
}

fn mat_mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
}

fn trace3(a: &[[f64; 3]; 3]) -> f64 {
    a[0][0] + a[1][1] + a[2][2]
}

fn angular_block(p: &[[f64; 6]; 6]) -> [[f64; 3]; 3] {
    std::array::from_fn(|a| std::array::from_fn(|b| p[3 + a][3 + b]))
}

impl Predictor {
    /// Prepares the engine for `model` on every sensor (its common-mode part, if any, as a
    /// source of its own).
    ///
    /// # Errors
    /// As [`Self::with_models`].
    pub fn new(model: &AccelerometerModel, settings: &Scenario) -> Result<Self> {
        Self::with_models(std::slice::from_ref(model), settings)
    }

    /// Prepares the engine for the designs whose sensors have models among `models`: each
    /// model's independent and common-mode parts, and for several spectra the sum of each
    /// pair (the leakage's cross terms).
    ///
    /// # Errors
    /// [`Error::TooLarge`] when the grid exceeds [`crate::record::MAX_BINS`] (checked before
    /// allocating); [`Error::InvalidParameter`] for no model, a τ outside `[1/fs, T/2]`, an
    /// empty τ list, a motion that does not fit the record or a model whose spectra overflow;
    /// [`Error::Parse`] when a measured spectrum does not cover the record's band.
    pub fn with_models(models: &[AccelerometerModel], settings: &Scenario) -> Result<Self> {
        if models.is_empty() {
            return Err(Error::invalid("model", "no accelerometer model"));
        }
        let record = settings.record;
        let mut part_models: Vec<AccelerometerModel> = Vec::new();
        let mut parts = Vec::with_capacity(models.len());
        for model in models {
            let mut idx = [None, None];
            if model.has_common_mode() {
                let (independent, common) = model.common_mode_split()?;
                for (slot, m) in idx.iter_mut().zip([independent, common]) {
                    if let Some(m) = m {
                        *slot = Some(part_models.len());
                        part_models.push(m);
                    }
                }
            } else {
                idx[0] = Some(part_models.len());
                part_models.push(model.clone());
            }
            parts.push(idx);
        }
        let n = part_models.len();
        let pairs: Vec<(usize, usize)> = (0..n)
            .flat_map(|a| (a + 1..n).map(move |b| (a, b)))
            .collect();
        let mut jobs = part_models.clone();
        for &(a, b) in &pairs {
            jobs.push(AccelerometerModel::sum(&part_models[a], &part_models[b])?);
        }
        let mut prepared: Vec<Prepared> = jobs
            .par_iter()
            .map(|m| Prepared::new(m, settings))
            .collect::<Result<_>>()?;
        let pair_prepared = prepared.split_off(n);
        let spectra = prepared;
        let cross: Vec<Cross> = pairs
            .par_iter()
            .zip(&pair_prepared)
            .map(|(&(a, b), u)| Cross::of((a, b), u, &spectra[a], &spectra[b]))
            .collect::<Result<_>>()?;
        drop(pair_prepared);
        let ratio = (0..n)
            .map(|s| (0..n).map(|r| spectra[s].ratio_to(&spectra[r])).collect())
            .collect();
        let bands = models
            .iter()
            .map(|m| m.band_limited(&record))
            .collect::<Result<Vec<_>>>()?;
        let freq = &spectra[0].freq;
        let components = models
            .iter()
            .zip(&bands)
            .zip(&parts)
            .map(|((model, band), idx)| {
                if !model.has_common_mode() {
                    return Components::Spectrum(idx[0].unwrap_or(0));
                }
                let names = band.components();
                Components::Own(
                    names
                        .into_iter()
                        .map(|c| {
                            let v = freq
                                .par_iter()
                                .map(|&f| band.component_psd(&c, f))
                                .collect();
                            (c, v)
                        })
                        .collect(),
                )
            })
            .collect();
        Ok(Predictor {
            settings: settings.clone(),
            models: models.to_vec(),
            bands,
            parts,
            spectra,
            ratio,
            cross,
            components,
        })
    }

    /// The prepared spectrum `s` (its unit quantities).
    #[cfg(test)]
    pub(crate) fn prepared(&self, s: usize) -> &Prepared {
        &self.spectra[s]
    }

    /// The first model the engine was prepared for.
    pub fn model(&self) -> &AccelerometerModel {
        &self.models[0]
    }

    /// The models the engine was prepared for.
    pub fn models(&self) -> &[AccelerometerModel] {
        &self.models
    }

    /// The settings the engine was prepared for.
    pub fn settings(&self) -> &Scenario {
        &self.settings
    }

    /// The noise budget of `array` with the first model on every sensor.
    ///
    /// # Errors
    /// As [`Self::budget_of`].
    pub fn budget(&self, array: &SensorArray) -> Result<NoiseBudget> {
        self.budget_scaled(array, 1.0)
    }

    /// The noise budget of `array` with the first model on every sensor, its noise amplitude
    /// (ASD) multiplied by `noise_scale`: equal to [`super::predict`] with
    /// [`AccelerometerModel::scaled`], without preparing again.
    ///
    /// # Errors
    /// As [`Self::budget_of`].
    pub fn budget_scaled(&self, array: &SensorArray, noise_scale: f64) -> Result<NoiseBudget> {
        self.budget_of(&Design::new(array.clone()).with_noise_scale(noise_scale))
    }

    /// The noise budget of `design`.
    ///
    /// # Errors
    /// [`Error::IllConditionedArray`]; [`Error::InvalidParameter`] naming `noise_scale` unless
    /// it is finite and > 0, `sensor` when the sensor models do not fit the array or the
    /// predictor, `initial_angular_velocity_error_rad_s` for an estimator that cannot carry
    /// one, and `model` when the propagated spectra overflow f64.
    pub fn budget_of(&self, design: &Design) -> Result<NoiseBudget> {
        self.budget_with_options(design, BudgetOptions::default())
    }

    /// [`Self::budget_of`] without [`NoiseBudget::contributions`] (left empty): every other
    /// field equal, for the outputs that show only the totals (a table, a chart of totals).
    /// On a 1e6-bin record the contributions' spectra are most of the budget's memory.
    ///
    /// # Errors
    /// As [`Self::budget_of`].
    pub fn budget_totals_of(&self, design: &Design) -> Result<NoiseBudget> {
        self.budget_with_options(
            design,
            BudgetOptions {
                contributions: false,
                ..BudgetOptions::default()
            },
        )
    }

    /// The noise budget of `design`, with or without the budget by contributor, its spectra
    /// on every bin or on bands (`options`). On bands, each spectrum (totals and
    /// contributions) is made band by band as the plain mean of its bins' values, which are
    /// summed as they are computed: the same numbers as [`NoiseBudget::banded`] of the budget
    /// on every bin (to rounding: a band's mean of the PSD, not of the ASD squared), without
    /// its spectra of the record's length. (A motion's spectrum is still made on every bin:
    /// its Allan variances are taken on the grid.)
    ///
    /// # Errors
    /// As [`Self::budget_of`].
    pub fn budget_with_options(
        &self,
        design: &Design,
        options: BudgetOptions,
    ) -> Result<NoiseBudget> {
        let g = self.gains(design)?;
        let p0 = &self.spectra[0];
        let grid = SpectralGrid::new(
            &p0.freq,
            self.settings.record.resolution_hz(),
            options.frequency_points,
        );
        let motion = self.motion_psd(&g, self.omega0_var(), true)?;
        let allan = if self.spectra[0].omega0_var() > 0.0 {
            let motion = self.motion_psd(&g, 0.0, false)?;
            self.allan(&g, motion.as_ref())?
        } else {
            self.allan(&g, motion.as_ref())?
        };
        let spectra = self.spectra(&g, &grid, motion)?;
        let contributions = options.contributions;
        let all_finite = allan.is_finite()
            && all_finite(spectra.linear_total.iter().chain(&spectra.angular_velocity));
        if !all_finite || !self.omega_rms(&g).is_finite() {
            return Err(overflow());
        }
        let bounds = self.bounds(&g, true, contributions);
        let contributions = if contributions {
            self.contributions(&g, &grid, &spectra, &bounds)?
        } else {
            Vec::new()
        };
        let mut b = self.assemble(design, &g, &grid, spectra, allan, bounds)?;
        b.contributions = contributions;
        Ok(b)
    }

    /// The summary of `array` with the first model on every sensor at noise scale
    /// `noise_scale` ([`Self::summary_of`]).
    ///
    /// # Errors
    /// As [`Self::budget_of`].
    pub fn summary(&self, array: &SensorArray, noise_scale: f64) -> Result<DesignSummary> {
        self.summary_of(&Design::new(array.clone()).with_noise_scale(noise_scale))
    }

    /// What a trade study tabulates for `design`, without the spectra of a full budget: the
    /// Allan deviations at the prepared τ, the times the 95 % bounds reach 1 m and 2π rad, the
    /// leakage crossovers, the feedback index and warnings. Every number is computed by the
    /// same stages as [`Self::budget_of`] and equals its value bit for bit (tested).
    ///
    /// # Errors
    /// As [`Self::budget_of`].
    pub fn summary_of(&self, design: &Design) -> Result<DesignSummary> {
        let g = self.gains(design)?;
        // Only the linear axes' direct and leakage spectra (for the crossovers) and the motion
        // term (for the Allan variances).
        let grid = SpectralGrid::new(
            &self.spectra[0].freq,
            self.settings.record.resolution_hz(),
            FrequencyPoints::All,
        );
        let crossover = Axes::from_fn(|a| {
            if g.leak[a].is_empty() {
                return None;
            }
            let direct = self.direct(&g, &grid, a, window_psd);
            let leak = self.leak(&g, &grid, a);
            crossover_hz(&self.spectra[0].freq, |i| direct[i], |i| leak[i])
        });
        let motion = self.motion_psd(&g, 0.0, false)?;
        let motion_avar = self.motion_avar(&g, motion.as_ref())?;
        let allan = self.allan_of(&g, motion_avar.as_ref())?;
        if !allan.is_finite() || !self.omega_rms(&g).is_finite() {
            return Err(overflow());
        }
        let [linear_dominant, angular_dominant] = self.dominant(&g, motion_avar.as_ref())?;
        let time_s = &self.spectra[0].time_s;
        let (position_reach, ori95, includes_leakage) = self.summary_bounds(&g);
        let reach = |v: &Axes<Vec<f64>>, level: f64| {
            Axes::from_fn(|a| crossing_time_s(time_s, v.get(a), level))
        };
        let (feedback_index, mut warnings) = self.feedback(&g);
        warnings.extend(bounds_without_leakage_warning(
            includes_leakage,
            self.settings.navigation.is_active(),
            &g.est,
        ));
        warnings.extend(bounds_without_motion_warning(
            motion.iter().flatten().flatten(),
        ));
        warnings.extend(motion_adev_warning(&self.settings));
        // On Earth the domain, from the tilt bounds, and its warning, as the budget's.
        let domain = self.settings.navigation.gravity_m_s2.map(|_| {
            let d = crate::navigation::linear_domain_s(time_s, [&ori95.x, &ori95.y]);
            warnings.extend(linear_domain_warning(&d));
            let [x, y, z] = d;
            Axes { x, y, z }
        });
        let [la, lb, lc] = allan.linear_acceleration;
        let [wa, wb, wc] = allan.angular_velocity;
        Ok(DesignSummary {
            tau_s: self.spectra[0].taus.clone(),
            linear_acceleration_adev: Axes {
                x: la,
                y: lb,
                z: lc,
            },
            angular_velocity_adev: Axes {
                x: wa,
                y: wb,
                z: wc,
            },
            position_error_p95_reaches_1m_s: position_reach,
            orientation_error_p95_reaches_2pi_s: reach(&ori95, 2.0 * PI),
            leakage_crossover_hz: crossover,
            feedback_index,
            linear_analysis_valid_until_s: domain,
            warnings,
            linear_acceleration_dominant: linear_dominant,
            angular_velocity_dominant: angular_dominant,
        })
    }

    /// Stage 1, gains: the design's estimator, its sources with their gain matrices `P_s`,
    /// and each output's leakage pair terms.
    pub(crate) fn gains(&self, design: &Design) -> Result<Gains> {
        crate::psd::check_noise_scale(design.noise_scale)?;
        let array = &design.array;
        let n_sensors = array.sensors().len();
        let of_sensor: Vec<usize> = match &design.sensor_models {
            Some(v) => {
                super::sources::check_assignment(self.models.len(), v, array)?;
                v.clone()
            }
            None => vec![0; n_sensors],
        };
        let est = array.estimator()?;
        check_initial_rate_error(&est, &self.settings.navigation)?;
        let k = design.noise_scale;
        let k2 = k * k;
        let mut sources = Vec::new();
        let mut used = Vec::new();
        for (m, idx) in self.parts.iter().enumerate() {
            let sensors: Vec<usize> = (0..n_sensors).filter(|&i| of_sensor[i] == m).collect();
            if sensors.is_empty() {
                continue;
            }
            used.push((m, sensors.len()));
            for (common, s) in [(false, idx[0]), (true, idx[1])] {
                let Some(spectrum) = s else { continue };
                let p = super::sources::gain_matrix(&est, &sensors, common);
                sources.push(Src {
                    model: m,
                    common,
                    spectrum,
                    sensors: sensors.len(),
                    p,
                    c: angular_block(&p),
                });
            }
        }
        // The pair terms per output: the diagonal's in units of spectrum s's scale², the
        // cross terms' (absolute) twice, for (s, s') and (s', s).
        let leak: [Vec<LeakTerm>; 6] = std::array::from_fn(|k| {
            if !est.has_quadratic(k) {
                return Vec::new();
            }
            let m = &est.quadratic[k];
            let mut terms = Vec::new();
            for (i, a) in sources.iter().enumerate() {
                for b in &sources[i..] {
                    let (ma, mb) = (mat_mul(m, &a.c), mat_mul(m, &b.c));
                    let g = trace3(&mat_mul(&ma, &mb));
                    let h = 0.5 * trace3(&ma) * trace3(&mb);
                    if a.spectrum == b.spectrum {
                        // One spectrum is one source (each model's part drives all its
                        // sensors): the diagonal term.
                        let scale = self.spectra[a.spectrum].scale * k2;
                        let unit = scale * scale;
                        terms.push(LeakTerm {
                            of: TermOf::Diagonal(a.spectrum),
                            g: g * unit,
                            h: h * unit,
                        });
                    } else {
                        let (lo, hi) = (a.spectrum.min(b.spectrum), a.spectrum.max(b.spectrum));
                        let j = self
                            .cross
                            .iter()
                            .position(|c| c.pair == (lo, hi))
                            .expect("every pair of spectra prepared");
                        let unit = 2.0 * k2 * k2;
                        terms.push(LeakTerm {
                            of: TermOf::Cross(j),
                            g: g * unit,
                            h: h * unit,
                        });
                    }
                }
            }
            terms
        });
        let pairs = (0..sources.len())
            .flat_map(|i| (i..sources.len()).map(move |j| (i, j)))
            .collect();
        Ok(Gains {
            est,
            k2,
            sources,
            used,
            leak,
            pairs,
        })
    }
}

impl Cross {
    /// The cross terms of spectra a and b from `u`, prepared for their sum (module docs).
    fn of(pair: (usize, usize), u: &Prepared, a: &Prepared, b: &Prepared) -> Result<Self> {
        let abs = |p: &Prepared, v: &[f64]| -> Vec<f64> {
            let s2 = p.scale * p.scale;
            v.iter().map(|x| x.max(0.0) * s2).collect()
        };
        let signed = |p: &Prepared, v: &[f64]| -> Vec<f64> {
            let s2 = p.scale * p.scale;
            v.iter().map(|x| x * s2).collect()
        };
        let polarize = |f: &dyn Fn(&Prepared) -> Vec<f64>, clamp: bool| -> Vec<f64> {
            let (fu, fa, fb) = (f(u), f(a), f(b));
            fu.iter()
                .zip(fa.iter().zip(&fb))
                .map(|(u, (a, b))| {
                    let v = 0.5 * (u - a - b);
                    if clamp {
                        v.max(0.0)
                    } else {
                        v
                    }
                })
                .collect()
        };
        let vel: Vec<Vec<f64>> = [u, a, b]
            .iter()
            .map(|p| p.angular_leak_vel_avar().map(|v| abs(p, v)))
            .collect::<Result<_>>()?;
        Ok(Cross {
            pair,
            fluct: polarize(&|p| abs(p, &p.unit_leak), true),
            mean: polarize(&|p| signed(p, &p.unit_mean), false),
            fluct_avar: polarize(&|p| abs(p, &p.unit_leak_avar), true),
            mean_avar: polarize(&|p| signed(p, &p.unit_mean_avar), false),
            vel_avar: vel[0]
                .iter()
                .zip(vel[1].iter().zip(&vel[2]))
                .map(|(u, (a, b))| (0.5 * (u - a - b)).max(0.0))
                .collect(),
        })
    }
}

impl Predictor {
    /// `Σ_s P_s,kk·k²·of(s)[i]`: output k's direct spectrum at bin `i`, of the spectra's
    /// per-bin PSDs `of` (the model's, or as a periodogram shows it).
    fn direct_at(&self, g: &Gains, k: usize, of: &impl Fn(&Prepared) -> &[f64], i: usize) -> f64 {
        let mut o = 0.0;
        for s in &g.sources {
            o += s.p[k][k] * (of(&self.spectra[s.spectrum])[i] * g.k2);
        }
        o
    }

    /// Output k's direct spectrum on `grid` ([`Self::direct_at`]; on every bin, source by
    /// source over the whole grid: the same sums, in the order of the vector loops).
    fn direct(
        &self,
        g: &Gains,
        grid: &SpectralGrid,
        k: usize,
        of: impl Fn(&Prepared) -> &[f64] + Sync,
    ) -> Vec<f64> {
        if grid.bands().is_some() {
            return grid.make(|i| self.direct_at(g, k, &of, i));
        }
        let mut out = vec![0.0; grid.len()];
        for s in &g.sources {
            let gain = s.p[k][k];
            let v = of(&self.spectra[s.spectrum]);
            out.iter_mut()
                .zip(v)
                .for_each(|(o, x)| *o += gain * (x * g.k2));
        }
        out
    }

    /// Output k's leakage spectrum on `grid` ([`Self::leak_at`]; on every bin, term by term).
    fn leak(&self, g: &Gains, grid: &SpectralGrid, k: usize) -> Vec<f64> {
        if grid.bands().is_some() {
            return grid.make(|i| self.leak_at(g, k, i));
        }
        let mut out = vec![0.0; grid.len()];
        for t in &g.leak[k] {
            let (fluct, mean) = self.leak_term_arrays(t);
            for ((o, v), m) in out.iter_mut().zip(fluct).zip(mean) {
                *o += t.g * v.max(0.0) + t.h * m;
            }
        }
        out
    }

    /// One pair term's per-bin fluctuation and mean-drift spectra.
    fn leak_term_arrays(&self, t: &LeakTerm) -> (&[f64], &[f64]) {
        match t.of {
            TermOf::Diagonal(s) => (&self.spectra[s].unit_leak, &self.spectra[s].unit_mean),
            TermOf::Cross(j) => (&self.cross[j].fluct, &self.cross[j].mean),
        }
    }

    /// Output k's leakage spectrum at bin `i`: its pair terms' (module docs).
    fn leak_at(&self, g: &Gains, k: usize, i: usize) -> f64 {
        let mut o = 0.0;
        for t in &g.leak[k] {
            o += self.leak_term_at(t, i);
        }
        o
    }

    /// One pair term's leakage spectrum at bin `i`.
    fn leak_term_at(&self, t: &LeakTerm, i: usize) -> f64 {
        let (fluct, mean) = self.leak_term_arrays(t);
        t.g * fluct[i].max(0.0) + t.h * mean[i]
    }

    /// The leakage crossover of each linear axis: where its leakage spectrum last reaches its
    /// direct one, bin by bin ([`crossover_hz`]); `None` for an axis without leakage. From
    /// the spectra on every bin when they are at hand (`spectra`), else bin by bin as the
    /// scan needs them.
    fn crossovers(&self, g: &Gains, spectra: Option<&Spectra>) -> Axes<Option<f64>> {
        let freq = &self.spectra[0].freq;
        Axes::from_fn(|a| {
            if g.leak[a].is_empty() {
                return None;
            }
            match spectra {
                Some(s) => {
                    let (d, l) = (&s.linear_direct[a], &s.linear_leakage[a]);
                    crossover_hz(freq, |i| d[i], |i| l[i])
                }
                None => crossover_hz(
                    freq,
                    |i| self.direct_at(g, a, &window_psd, i),
                    |i| self.leak_at(g, a, i),
                ),
            }
        })
    }

    /// The mean PSD of the design's sensors, `Σ_s |S_s|·G_s / N`, on `grid`.
    fn accelerometer(&self, g: &Gains, grid: &SpectralGrid) -> Vec<f64> {
        let n: usize = g.used.iter().map(|u| u.1).sum();
        if grid.bands().is_none() {
            let mut out = vec![0.0; grid.len()];
            for s in &g.sources {
                let w = s.sensors as f64 / n as f64;
                out.iter_mut()
                    .zip(&self.spectra[s.spectrum].gn)
                    .for_each(|(o, x)| *o += x * g.k2 * w);
            }
            return out;
        }
        grid.make(|i| {
            let mut o = 0.0;
            for s in &g.sources {
                let w = s.sensors as f64 / n as f64;
                o += self.spectra[s.spectrum].gn[i] * g.k2 * w;
            }
            o
        })
    }

    /// The motion up-conversion PSD on the linear axes summed over the sources (with the
    /// initial angular-velocity error's variance `omega0_var`, and its bias with `with_bias`),
    /// when the settings have a rotating motion or an initial error.
    fn motion_psd(
        &self,
        g: &Gains,
        omega0_var: f64,
        with_bias: bool,
    ) -> Result<Option<[Vec<f64>; 3]>> {
        let mut total: Option<[Vec<f64>; 3]> = None;
        for s in &g.sources {
            let m =
                self.spectra[s.spectrum].motion_psd_with(&g.est, &s.c, g.k2, omega0_var, false)?;
            match (&mut total, m) {
                (None, m) => total = m,
                (Some(t), Some(m)) => {
                    for a in 0..3 {
                        t[a].iter_mut().zip(&m[a]).for_each(|(x, y)| *x += y);
                    }
                }
                (Some(_), None) => {}
            }
        }
        if with_bias {
            if let Some(m) = &mut total {
                super::add_initial_rate_bias(m, &g.est, omega0_var, &self.settings.record);
            }
        }
        if total.iter().flatten().flatten().any(|v| !v.is_finite()) {
            return Err(overflow());
        }
        Ok(total)
    }

    /// The variance per axis of the initial angular-velocity error (rad²/s²).
    fn omega0_var(&self) -> f64 {
        self.spectra[0].omega0_var()
    }

    /// Stage 2, spectra (PSDs on `grid`): direct `Σ_s P_s,kk·G_s`, leakage, motion
    /// up-conversion (`motion`, on every bin, from [`Self::motion_psd`]), their sums, and the
    /// angular velocity `G_Ω̇ / (2πf)²`.
    fn spectra(
        &self,
        g: &Gains,
        grid: &SpectralGrid,
        motion: Option<[Vec<f64>; 3]>,
    ) -> Result<Spectra> {
        let n = grid.len();
        let freq = &self.spectra[0].freq;
        let leakage: Vec<Option<Vec<f64>>> = (0..6)
            .map(|k| (!g.leak[k].is_empty()).then(|| self.leak(g, grid, k)))
            .collect();
        if leakage.iter().flatten().flatten().any(|v| !v.is_finite()) {
            return Err(overflow());
        }
        let motion = motion.map(|m| m.map(|v| grid.of_bins(v)));
        let accelerometer = self.accelerometer(g, grid);
        // The direct terms as a periodogram of the record shows them (the window's kernel
        // against the model), as the leakage is; the angular velocity's spectrum is the
        // model's, integrated (its periodogram is not a stationary one).
        let model = model_psd;
        let direct = |k: usize| self.direct(g, grid, k, window_psd);
        let mut linear_leak = leakage;
        let angular_leak = linear_leak.split_off(3);
        // The linear and the angular outputs are independent: built concurrently.
        let (
            (linear_direct, linear_leakage, linear_total),
            (angular_acceleration, angular_velocity),
        ) = rayon::join(
            || {
                let linear_direct: [Vec<f64>; 3] = std::array::from_fn(direct);
                let linear_leakage: [Vec<f64>; 3] =
                    std::array::from_fn(|k| linear_leak[k].take().unwrap_or_else(|| vec![0.0; n]));
                let linear_total: [Vec<f64>; 3] = std::array::from_fn(|k| {
                    (0..n)
                        .map(|i| {
                            linear_direct[k][i]
                                + linear_leakage[k][i]
                                + motion.as_ref().map_or(0.0, |m| m[k][i])
                        })
                        .collect()
                });
                (linear_direct, linear_leakage, linear_total)
            },
            || {
                let with_leak = |d: Vec<f64>, a: usize| match &angular_leak[a] {
                    Some(l) => d.iter().zip(l).map(|(x, y)| x + y).collect(),
                    None => d,
                };
                let angular_acceleration: [Vec<f64>; 3] =
                    std::array::from_fn(|a| with_leak(direct(3 + a), a));
                // The model's direct term with the leakage, over (2πf)², bin by bin.
                let angular_velocity: [Vec<f64>; 3] = std::array::from_fn(|a| {
                    if grid.bands().is_none() {
                        let v = with_leak(self.direct(g, grid, 3 + a, model), a);
                        return v
                            .iter()
                            .zip(freq)
                            .map(|(&v, &f)| integrated_psd(v, f))
                            .collect();
                    }
                    let leaks = angular_leak[a].is_some();
                    grid.make(|i| {
                        let d = self.direct_at(g, 3 + a, &model, i);
                        let v = if leaks {
                            d + self.leak_at(g, 3 + a, i)
                        } else {
                            d
                        };
                        integrated_psd(v, freq[i])
                    })
                });
                (angular_acceleration, angular_velocity)
            },
        );
        Ok(Spectra {
            accelerometer,
            linear_direct,
            linear_leakage,
            motion,
            linear_total,
            angular_acceleration,
            angular_velocity,
        })
    }

    /// Output k's leakage Allan variances per τ: of the quantity (`velocity` false, with the
    /// mean drift when `mean`) or of its integral (`velocity` true).
    fn leak_avar(&self, g: &Gains, k: usize, velocity: bool, mean: bool) -> Result<Vec<f64>> {
        let n_tau = self.spectra[0].taus.len();
        let mut out = vec![0.0; n_tau];
        for t in &g.leak[k] {
            self.add_leak_term_avar(t, velocity, mean, &mut out)?;
        }
        Ok(out)
    }

    /// Adds one pair term's leakage Allan variances to `out` ([`Self::leak_avar`]).
    fn add_leak_term_avar(
        &self,
        t: &LeakTerm,
        velocity: bool,
        mean: bool,
        out: &mut [f64],
    ) -> Result<()> {
        {
            let (fluct, mean_avar): (&[f64], &[f64]) = match t.of {
                TermOf::Diagonal(s) => {
                    let p = &self.spectra[s];
                    // A diagonal term's gain is a squared norm: zero for no leakage.
                    if t.g <= 0.0 {
                        return Ok(());
                    }
                    let f = if velocity {
                        p.angular_leak_vel_avar()?
                    } else {
                        &p.unit_leak_avar
                    };
                    (f, &p.unit_mean_avar)
                }
                TermOf::Cross(j) => {
                    let c = &self.cross[j];
                    (
                        if velocity { &c.vel_avar } else { &c.fluct_avar },
                        &c.mean_avar,
                    )
                }
            };
            let h = if mean && !velocity { 2.0 * t.h } else { 0.0 };
            for ((o, v), m) in out.iter_mut().zip(fluct).zip(mean_avar) {
                *o += t.g * v.max(0.0) + h * m;
            }
        }
        Ok(())
    }

    /// `Σ_s gain(s)·k²·unit(s)[i]` at every i.
    fn linear_sum(
        &self,
        g: &Gains,
        gain: impl Fn(&Src) -> f64,
        unit: impl Fn(&Prepared) -> &[f64],
    ) -> Vec<f64> {
        let len = g
            .sources
            .first()
            .map_or(0, |s| unit(&self.spectra[s.spectrum]).len());
        (0..len)
            .map(|i| {
                g.sources
                    .iter()
                    .map(|s| gain(s) * g.k2 * unit(&self.spectra[s.spectrum])[i])
                    .sum()
            })
            .collect()
    }

    /// Stage 3, Allan deviations per τ: the model's (direct) Allan variances times the gains,
    /// plus the leakage's (with the mean drift for the acceleration outputs, not for the
    /// integrated angular velocity) and the motion spectrum's.
    ///
    /// `motion` is the motion term's spectrum without the initial angular-velocity error
    /// (its Allan variance is taken on the grid); the error's cross term `2Ω₀ᵀM_k n` is added
    /// exactly (see [`omega0_cross_gain`]).
    fn allan(&self, g: &Gains, motion: Option<&[Vec<f64>; 3]>) -> Result<AllanStage> {
        let motion_avar = self.motion_avar(g, motion)?;
        self.allan_of(g, motion_avar.as_ref())
    }

    /// [`Self::allan`] with the motion term's Allan variances given ([`Self::motion_avar`]).
    fn allan_of(&self, g: &Gains, motion_avar: Option<&[Vec<f64>; 3]>) -> Result<AllanStage> {
        let n_tau = self.spectra[0].taus.len();
        let omega0_var = self.omega0_var();
        let mut out = AllanStage::default();
        for a in 0..3 {
            let lv = self.leak_avar(g, a, false, true)?;
            let mut mv = match motion_avar {
                Some(m) => m[a].clone(),
                None => vec![0.0; n_tau],
            };
            for s in &g.sources {
                let w0 = omega0_cross_gain(&g.est.quadratic[a], &s.c, omega0_var) * g.k2;
                if w0 > 0.0 {
                    mv.iter_mut()
                        .zip(&self.spectra[s.spectrum].unit_int)
                        .for_each(|(v, u)| *v += w0 * u);
                }
            }
            let av = self.leak_avar(g, 3 + a, true, false)?;
            let aa = self.leak_avar(g, 3 + a, false, true)?;
            let lin = self.linear_sum(g, |s| s.p[a][a], |p| &p.unit_lin);
            let int = self.linear_sum(g, |s| s.c[a][a], |p| &p.unit_int);
            out.linear_acceleration[a] = (0..n_tau)
                .map(|i| (lin[i] + lv[i] + mv[i]).sqrt())
                .collect();
            out.angular_velocity[a] = (0..n_tau).map(|i| (int[i] + av[i]).sqrt()).collect();
            let ang = self.linear_sum(g, |s| s.c[a][a], |p| &p.unit_lin);
            out.angular_acceleration[a] = (0..n_tau).map(|i| (ang[i] + aa[i]).sqrt()).collect();
        }
        Ok(out)
    }

    /// The motion term's Allan variances on the linear axes (`motion` its spectrum without
    /// the initial angular-velocity error), exact for sinusoids on the finite record (the
    /// sources' terms are independent: their variances add), else on the grid of its
    /// spectrum.
    fn motion_avar(
        &self,
        g: &Gains,
        motion: Option<&[Vec<f64>; 3]>,
    ) -> Result<Option<[Vec<f64>; 3]>> {
        let p0 = &self.spectra[0];
        let n_tau = p0.taus.len();
        let exact_motion: Option<[Vec<f64>; 3]> = match motion {
            None => None,
            Some(_) => g
                .sources
                .iter()
                .map(|s| self.spectra[s.spectrum].exact_motion_avar_with(&g.est, &s.c, g.k2))
                .collect::<Option<Result<Vec<_>>>>()
                .transpose()?
                .map(|parts| {
                    std::array::from_fn(|a| {
                        (0..n_tau)
                            .map(|i| parts.iter().map(|v| v[a][i]).sum())
                            .collect()
                    })
                }),
        };
        let Some(mp) = motion else { return Ok(None) };
        Ok(Some(match exact_motion {
            Some(e) => e,
            None => {
                let mut out: [Vec<f64>; 3] = Default::default();
                for a in 0..3 {
                    [out[a]] =
                        grid_avars(&p0.freq, [GridPsd::new(&mp[a], p0.sampling())], &p0.taus)?;
                }
                out
            }
        }))
    }

    /// The record rms of the angular-velocity error's magnitude, rad/s.
    fn omega_rms(&self, g: &Gains) -> f64 {
        g.sources
            .iter()
            .map(|s| trace3(&s.c) * g.k2 * self.spectra[s.spectrum].v_bar)
            .sum::<f64>()
            .sqrt()
    }

    /// The feedback index of a design and its warning (see [`crate::geometry::feedback_index`]).
    fn feedback(&self, g: &Gains) -> (f64, Vec<String>) {
        let t = self.settings.record.duration_s();
        let omega_rms = self.omega_rms(g);
        let kappa = crate::geometry::feedback_index(g.est.feedback_coefficient(), omega_rms, t);
        let warnings = feedback_warning(kappa, omega_rms, t).into_iter().collect();
        (kappa, warnings)
    }

    /// The design's angular-velocity error sources for the vertical's tilt term.
    fn tilt_sources(&self, g: &Gains) -> Vec<vertical::TiltSource<'_>> {
        g.sources
            .iter()
            .map(|s| self.spectra[s.spectrum].tilt_source(&s.c, g.k2))
            .collect()
    }

    /// The navigation bounds of the linear analysis (Gaussian): position, orientation and,
    /// with gravity, the tilt's part of the position.
    #[allow(clippy::type_complexity)]
    fn nav_gaussian(&self, g: &Gains) -> (Axes<Vec<f64>>, Axes<Vec<f64>>, Option<Axes<Vec<f64>>>) {
        let sources: Vec<crate::navigation::SourceGains<'_>> = g
            .sources
            .iter()
            .map(|s| {
                let p = &self.spectra[s.spectrum];
                crate::navigation::SourceGains {
                    kernels: p.nav.as_ref().expect("prepared with navigation"),
                    double_integral: &p.unit_var,
                    p: s.p.map(|r| r.map(|v| v * g.k2)),
                }
            })
            .collect();
        let nav = &self.settings.navigation;
        nav_axes(
            crate::navigation::bounds(&sources, &g.est.quadratic, nav),
            nav,
        )
    }

    /// The leakage's part of the position and velocity distributions, when the design's
    /// spectra are proportional (module docs): the record's eigenvalues (of the reference
    /// spectrum's structure function) and the design's per linear axis.
    fn leakage_shape(
        &self,
        g: &Gains,
    ) -> Option<(&[position_distribution::RecordEigen; 2], [Vec<f64>; 3])> {
        if !(0..3).any(|k| g.est.has_quadratic(k)) {
            return None;
        }
        let r = g.sources.first()?.spectrum;
        let mut c = [[0.0; 3]; 3];
        for s in &g.sources {
            let alpha = self.ratio[s.spectrum][r]?;
            for a in 0..3 {
                for b in 0..3 {
                    c[a][b] += alpha * s.c[a][b];
                }
            }
        }
        let p = &self.spectra[r];
        let eig = p.integral_eigen()?;
        Some((
            eig,
            position_distribution::design_eigenvalues(&g.est, &c, g.k2 * p.scale),
        ))
    }

    /// Stage 4, bounds: the position, velocity and orientation bounds at `time_s`. Without
    /// gravity or initial errors, the direct noise's integrals from zero (Gaussian) and, for
    /// proportional spectra with the finite-record structure function, the leakage's
    /// ([`position_distribution`]); with them, the navigation-frame errors
    /// ([`crate::navigation::bounds`], Gaussian; no velocity) and the tilt's part of the
    /// position bound (with gravity) with the vertical's second-order terms ([`vertical`]).
    /// (The velocity's only `with_velocity`: a trade study's summary has none; the vertical's
    /// second-order terms alone, for the gravity tilt's contribution, only `with_tilt_alone`.)
    pub(crate) fn bounds(&self, g: &Gains, with_velocity: bool, with_tilt_alone: bool) -> Stage4 {
        let p0 = &self.spectra[0];
        if self.settings.navigation.is_active() {
            let nav = &self.settings.navigation;
            let (pos95, ori95, tilt95) = self.nav_gaussian(g);
            let mut position = IntegralBounds::gaussian(pos95);
            let mut alone = Vec::new();
            earth_vertical(
                &mut position,
                nav,
                self.settings.record.sample_rate_hz(),
                &p0.time_s,
                &self.tilt_sources(g),
                &ori95,
                with_tilt_alone.then_some(&mut alone),
            );
            return Stage4 {
                position,
                velocity: None,
                ori95,
                tilt95,
                tilt_alone_z95: (with_tilt_alone && nav.gravity_m_s2.is_some()).then_some(alone),
            };
        }
        let ori95 =
            Axes::from_fn(|a| p95_bound(&self.linear_sum(g, |s| s.c[a][a], |p| &p.unit_var), 1.0));
        let shape = self.leakage_shape(g);
        let of = |unit: &dyn Fn(&Prepared) -> &[f64], which: usize| {
            let var: [Vec<f64>; 3] =
                std::array::from_fn(|k| self.linear_sum(g, |s| s.p[k][k], unit));
            let direct = Axes::from_fn(|a| p95_bound(&var[a], 1.0));
            match &shape {
                Some((eig, mu)) => {
                    let q =
                        position_distribution::bounds(&eig[which], [&var[0], &var[1], &var[2]], mu);
                    IntegralBounds::with_leakage(q, direct, &p0.time_s)
                }
                None => IntegralBounds::gaussian(direct),
            }
        };
        let (velocity, position) = rayon::join(
            || with_velocity.then(|| of(&|p| &p.single_var, 0)),
            || of(&|p| &p.unit_var, 1),
        );
        Stage4 {
            position,
            velocity,
            ori95,
            tilt95: None,
            tilt_alone_z95: None,
        }
    }

    /// What [`Self::summary_of`] takes from stage 4: the time the 95 % position bound reaches
    /// 1 m (with the leakage, computed only around the crossing:
    /// [`position_distribution::first_crossing`]), the orientation bound and whether the
    /// position's includes the leakage.
    fn summary_bounds(&self, g: &Gains) -> (Axes<Option<f64>>, Axes<Vec<f64>>, bool) {
        let time_s = &self.spectra[0].time_s;
        let reach = |v: &Axes<Vec<f64>>| Axes::from_fn(|a| crossing_time_s(time_s, v.get(a), 1.0));
        if self.settings.navigation.is_active() {
            // The vertical's second-order bound only around its crossing.
            let nav = &self.settings.navigation;
            let (pos95, ori95, _) = self.nav_gaussian(g);
            let mut r = reach(&pos95);
            if nav.gravity_m_s2.is_some() {
                let tilt = crate::navigation::vertical_tilt_mean_m(nav, time_s, &ori95.x, &ori95.y);
                r.z = vertical::first_crossing(
                    nav,
                    self.settings.record.sample_rate_hz(),
                    time_s,
                    &self.tilt_sources(g),
                    [&ori95.x, &ori95.y],
                    &tilt,
                    &pos95.z,
                    1.0,
                );
            }
            return (r, ori95, false);
        }
        let ori95 =
            Axes::from_fn(|a| p95_bound(&self.linear_sum(g, |s| s.c[a][a], |p| &p.unit_var), 1.0));
        let var: [Vec<f64>; 3] =
            std::array::from_fn(|k| self.linear_sum(g, |s| s.p[k][k], |p| &p.unit_var));
        match self.leakage_shape(g) {
            Some((eig, mu)) => {
                let [x, y, z] = position_distribution::first_crossing(
                    &eig[1],
                    [&var[0], &var[1], &var[2]],
                    &mu,
                    time_s,
                    1.0,
                );
                (Axes { x, y, z }, ori95, true)
            }
            None => {
                let direct = Axes::from_fn(|a| p95_bound(&var[a], 1.0));
                (reach(&direct), ori95, false)
            }
        }
    }

    /// Each used model's components on the grid, as the mean PSD over the design's sensors
    /// (named by model when the design has several), noise scale included, as ASDs.
    fn components(&self, g: &Gains, grid: &SpectralGrid) -> Vec<AccelerometerComponent> {
        let n: usize = g.used.iter().map(|u| u.1).sum();
        let several = g.used.len() > 1;
        let mut out = Vec::new();
        for &(m, count) in &g.used {
            let w = count as f64 / n as f64;
            let name = |c: &str| {
                if several {
                    format!("{}: {c}", self.models[m].name())
                } else {
                    c.to_string()
                }
            };
            let asd = |v: &[f64]| -> Vec<f64> {
                if grid.bands().is_none() {
                    return v.iter().map(|x| (x * g.k2 * w).sqrt()).collect();
                }
                let mut psd = grid.make(|i| v[i] * g.k2 * w);
                psd.iter_mut().for_each(|x| *x = x.sqrt());
                psd
            };
            match &self.components[m] {
                Components::Spectrum(s) => {
                    let p = &self.spectra[*s];
                    if p.component_psd.is_empty() {
                        let c = p.band.components().pop().unwrap_or_default();
                        out.push(AccelerometerComponent {
                            name: name(&c),
                            asd: asd(&p.gn),
                        });
                    } else {
                        out.extend(p.component_psd.iter().map(|(c, v)| AccelerometerComponent {
                            name: name(c),
                            asd: asd(v),
                        }));
                    }
                }
                Components::Own(list) => {
                    out.extend(list.iter().map(|(c, v)| AccelerometerComponent {
                        name: name(c),
                        asd: asd(v),
                    }));
                }
            }
        }
        out
    }

    /// The budget from its stages: ASDs from the PSDs, the crossings and the inputs echo.
    fn assemble(
        &self,
        design: &Design,
        g: &Gains,
        grid: &SpectralGrid,
        s: Spectra,
        allan: AllanStage,
        bounds: Stage4,
    ) -> Result<NoiseBudget> {
        let p0 = &self.spectra[0];
        let Stage4 {
            position,
            velocity,
            ori95,
            tilt95,
            ..
        } = bounds;
        let mean_z = position.mean_z.clone();
        let crossover = self.crossovers(g, grid.bands().is_none().then_some(&s));
        let reach = |v: &Axes<Vec<f64>>, level: f64| {
            Axes::from_fn(|a| crossing_time_s(&p0.time_s, v.get(a), level))
        };
        let record = self.settings.record;
        let (kappa, mut warnings) = self.feedback(g);
        let onset: Vec<OnsetSource<'_>> = g
            .sources
            .iter()
            .map(|src| {
                let p = &self.spectra[src.spectrum];
                OnsetSource {
                    c: src.c.map(|r| r.map(|v| v * g.k2)),
                    p_linear: std::array::from_fn(|k| src.p[k][k] * g.k2),
                    single_var: &p.single_var,
                    band_power: p.band_power,
                }
            })
            .collect();
        let leakage_onset_s = leakage_onset(&g.est, &p0.time_s, &onset);
        warnings.extend(bounds_without_leakage_warning(
            position.includes_leakage,
            self.settings.navigation.is_active(),
            &g.est,
        ));
        warnings.extend(bounds_without_motion_warning(
            s.motion.iter().flatten().flatten(),
        ));
        warnings.extend(motion_adev_warning(&self.settings));
        let k = design.noise_scale;
        let of_sensor = design
            .sensor_models
            .clone()
            .unwrap_or_else(|| vec![0; design.array.sensors().len()]);
        let first = of_sensor.first().copied().unwrap_or(0);
        let band = &self.bands[first];
        let echo_models = self.models.len() > 1 || self.models[0].has_common_mode();
        let sensor_models = if echo_models {
            Some(SensorModels {
                models: self
                    .models
                    .iter()
                    .map(|m| m.clone().scaled(k))
                    .collect::<Result<_>>()?,
                of_sensor,
            })
        } else {
            None
        };
        let inputs = Inputs {
            model_file: None,
            array_file: None,
            model: self.models[first].clone().scaled(k)?,
            array: design.array.clone(),
            sample_rate_hz: record.sample_rate_hz(),
            duration_s: record.duration_s(),
            leakage: self.settings.leakage,
            resolution_hz: record.resolution_hz(),
            frequency_points: grid.bands().map(|b| b.points),
            term_lowest_frequency_hz: band.terms.iter().map(|t| t.lo_hz).collect(),
            term_highest_frequency_hz: band.terms.iter().map(|t| t.hi_hz).collect(),
            condition_number: g.est.condition_number,
            gain_matrix: g.est.gain_matrix(),
            leakage_exact_below_hz: g
                .sources
                .first()
                .and_then(|s| self.spectra[s.spectrum].exact_below_hz),
            sensor_models,
            gravity_m_s2: self.settings.navigation.gravity_m_s2,
            schuler: self.settings.navigation.schuler_on(),
            initial_angular_velocity_error_rad_s: self
                .settings
                .navigation
                .initial_angular_velocity_error_rad_s,
            initial_tilt_error_rad: self.settings.navigation.initial_tilt_error_rad,
        };
        let accelerometer_components = self.components(g, grid);
        // PSD → ASD in place: the spectra are not needed after this (half the allocations).
        let sqrt_all = |mut v: Vec<f64>| -> Vec<f64> {
            v.iter_mut().for_each(|x| *x = x.sqrt());
            v
        };
        let Spectra {
            accelerometer,
            linear_direct,
            linear_leakage,
            motion,
            linear_total,
            angular_acceleration,
            angular_velocity,
        } = s;
        let axes = |v: [Vec<f64>; 3]| {
            let [x, y, z] = v.map(sqrt_all);
            Axes { x, y, z }
        };
        let [la, lb, lc] = allan.linear_acceleration;
        let [wa, wb, wc] = allan.angular_velocity;
        let [aa, ab, ac] = allan.angular_acceleration;
        let record_rms = Axes::from_fn(|a| {
            g.sources
                .iter()
                .map(|s| s.c[a][a] * g.k2 * self.spectra[s.spectrum].v_bar)
                .sum::<f64>()
                .sqrt()
        });
        let mut b = NoiseBudget {
            accelerometer_components,
            accelerometer_asd: sqrt_all(accelerometer),
            angular_acceleration_asd: axes(angular_acceleration),
            angular_velocity_asd: axes(angular_velocity),
            linear_acceleration_asd: axes(linear_total),
            linear_acceleration_direct_asd: axes(linear_direct),
            linear_acceleration_leakage_asd: axes(linear_leakage),
            linear_acceleration_motion_asd: motion.map(axes),
            linear_acceleration_adev: Axes {
                x: la,
                y: lb,
                z: lc,
            },
            angular_velocity_adev: Axes {
                x: wa,
                y: wb,
                z: wc,
            },
            angular_acceleration_adev: Axes {
                x: aa,
                y: ab,
                z: ac,
            },
            adev_intervals: None,
            leakage_crossover_hz: crossover,
            leakage_onset_s,
            angular_velocity_record_rms: record_rms,
            feedback_index: kappa,
            warnings,
            position_error_p95_reaches_1m_s: reach(&position.p95, 1.0),
            orientation_error_p95_reaches_2pi_s: reach(&ori95, 2.0 * PI),
            position_error_p95_m: position.p95,
            position_error_p50_m: position.p50,
            position_error_direct_p95_m: position.direct_p95,
            position_error_includes_leakage: position.includes_leakage,
            position_error_non_gaussian_from_s: position.non_gaussian_from_s,
            velocity_error_p95_m_s: velocity.as_ref().map(|v| v.p95.clone()),
            velocity_error_p50_m_s: velocity.as_ref().map(|v| v.p50.clone()),
            velocity_error_direct_p95_m_s: velocity.as_ref().map(|v| v.direct_p95.clone()),
            velocity_error_non_gaussian_from_s: velocity.map(|v| v.non_gaussian_from_s),
            position_error_tilt_p95_m: tilt95,
            orientation_error_p95_rad: ori95,
            position_error_mean_m: None,
            linear_analysis_valid_until_s: None,
            time_s: p0.time_s.clone(),
            frequency_hz: grid
                .bands()
                .map_or_else(|| p0.freq.clone(), |b| b.frequency_hz.clone()),
            frequency_band_lower_hz: grid.bands().map(|b| b.lower_hz.clone()),
            frequency_band_upper_hz: grid.bands().map(|b| b.upper_hz.clone()),
            tau_s: p0.taus.clone(),
            contributions: Vec::new(),
            inputs,
        };
        apply_linear_domain(&mut b, &self.settings.navigation, mean_z);
        b.adev_intervals = Some(AdevIntervals::of(
            &b.tau_s,
            &b.linear_acceleration_adev,
            &b.angular_velocity_adev,
            &record,
        ));
        Ok(b)
    }
}

impl Prepared {
    /// `Some(α)` when this spectrum is α × `other` (their structure functions, in absolute
    /// units, equal to 1e-9 of the largest value); `None` otherwise or without them.
    fn ratio_to(&self, other: &Prepared) -> Option<f64> {
        if std::ptr::eq(self, other) {
            return Some(1.0);
        }
        let (a, b) = (self.structure.as_ref()?, other.structure.as_ref()?);
        let (sa, sb) = (self.scale, other.scale);
        let (na, nb) = (
            a.iter().fold(0.0f64, |m, v| m.max(v.abs())) * sa,
            b.iter().fold(0.0f64, |m, v| m.max(v.abs())) * sb,
        );
        if a.len() != b.len() || na <= 0.0 || nb <= 0.0 {
            return None;
        }
        let alpha = na / nb;
        a.iter()
            .zip(b)
            .all(|(x, y)| (x * sa - alpha * y * sb).abs() <= 1e-9 * na)
            .then_some(alpha)
    }
}

#[cfg(test)]
mod stage_tests {
    //! Each stage of [`Predictor::budget_scaled`] against closed forms, for white noise of
    //! one-sided PSD `G` on the cube of half-size ℓ: `P_kk = 1/2` and `C_aa = 1/(2ℓ²)`
    //! (docs/theory.md), no quadratic term on the angular rows.
    use super::super::{integrated_psd, p95_bound, P95_FACTOR};
    use super::*;
    use crate::record::Record;

    const G: f64 = 1e-8;
    const L: f64 = 0.25;
    const K: f64 = 2.0;

    fn prepared() -> (Predictor, SensorArray) {
        let model = AccelerometerModel::white(G.sqrt()).unwrap();
        let mut s = Scenario::new(Record::new(10.0, 200.0).unwrap());
        s.tau_s = Some(vec![1.0, 10.0, 50.0]);
        (
            Predictor::new(&model, &s).unwrap(),
            SensorArray::cube(L).unwrap(),
        )
    }

    fn close(what: &str, a: f64, b: f64, tol: f64) {
        assert!((a / b - 1.0).abs() <= tol, "{what}: {a:e} vs {b:e}");
    }

    #[test]
    fn gains_are_the_cubes_closed_forms() {
        let (pr, cube) = prepared();
        let g = pr
            .gains(&Design::new(cube.clone()).with_noise_scale(K))
            .unwrap();
        close("k²", g.k2, K * K, 1e-15);
        for a in 0..3 {
            close("P_kk", g.sources[0].p[a][a], 0.5, 1e-12);
            close("C_aa", g.sources[0].c[a][a], 1.0 / (2.0 * L * L), 1e-12);
            assert!(
                g.leak[a].first().is_some_and(|t| t.g > 0.0),
                "linear rows leak"
            );
            assert!(g.leak[3 + a].is_empty(), "the cube's angular rows do not");
        }
    }

    #[test]
    fn spectra_are_gains_times_the_model() {
        let (pr, cube) = prepared();
        let g = pr
            .gains(&Design::new(cube.clone()).with_noise_scale(K))
            .unwrap();
        let p0 = &pr.spectra[0];
        let grid = SpectralGrid::new(
            &p0.freq,
            p0.settings.record.resolution_hz(),
            FrequencyPoints::All,
        );
        let s = pr.spectra(&g, &grid, None).unwrap();
        let c = 1.0 / (2.0 * L * L);
        for (i, &f) in pr.spectra[0].freq.iter().enumerate().step_by(97) {
            close("accelerometer", s.accelerometer[i], K * K * G, 1e-12);
            // The direct terms are the expected Hann periodogram of the model, which for
            // white noise is the model (to the quadrature's 1e-6 at the lowest bins; the
            // kernel itself is tested in `windowed`).
            let window = pr.spectra[0].gn_window[i];
            close("window", window, G, 1e-6);
            close("direct", s.linear_direct[0][i], 0.5 * K * K * window, 1e-12);
            close(
                "angular",
                s.angular_acceleration[1][i],
                c * K * K * window,
                1e-12,
            );
            let w = 2.0 * PI * f;
            close(
                "velocity",
                s.angular_velocity[2][i],
                c * K * K * G / (w * w),
                1e-12,
            );
            let sum = s.linear_direct[0][i] + s.linear_leakage[0][i];
            close("total", s.linear_total[0][i], sum, 1e-15);
        }
        assert!(s.motion.is_none());
    }

    /// White noise band-limited at F = fs/2: σ²(τ) = G/(2τ) less the Allan kernel
    /// `2 sin⁴(πfτ)/(πfτ)²` beyond F, where sin⁴ averages 3/8: a relative
    /// `1.5/(π²τF)` (3 % at τ = 1 s, F = 5 Hz). What remains of the oscillating tail is
    /// O(1/(2πτF)) of that correction, < 0.1 %: tolerance 0.5 %.
    #[test]
    fn allan_stage_is_white_noise_avar_times_gain() {
        let (pr, cube) = prepared();
        let g = pr
            .gains(&Design::new(cube.clone()).with_noise_scale(K))
            .unwrap();
        let a = pr.allan(&g, None).unwrap();
        let c = 1.0 / (2.0 * L * L);
        let fs = 10.0;
        for (i, &tau) in pr.spectra[0].taus.iter().enumerate() {
            // Means of m = τ·fs samples of variance G·fs/2: σ²/m = G/(2τ) exactly (the
            // continuous kernel cut at fs/2 would be low by ≈ 3/(π²m), 3 % at m = 10).
            let white = K * K * G / (2.0 * tau);
            close(
                "angular acceleration",
                a.angular_acceleration[0][i].powi(2),
                c * white,
                1e-6,
            );
            // Linear: the direct part is a lower bound (leakage adds).
            assert!(a.linear_acceleration[0][i].powi(2) >= 0.5 * white * (1.0 - 1e-6));
            // Angular velocity, the trapezoid-rule integral of white angular acceleration
            // noise (the navigator's), against its Allan variance in the time domain.
            let m = tau * fs;
            let sigma2 = K * K * c * G * fs / 2.0;
            let dt = 1.0 / fs;
            let expect = trapezoid_random_walk_avar(m.round() as usize, sigma2, dt);
            close(
                "angular velocity",
                a.angular_velocity[0][i].powi(2),
                expect,
                1e-6,
            );
        }
    }

    /// The Allan variance at m samples of `Ω_n = Δt·Σ_{k<n} (α_k + α_{k+1})/2` for white α of
    /// variance σ², in the time domain: the difference of two m-sample means is
    /// `(Δt/m)·Σ_j w_j α_j` with `w_j` counted from the rule, so `σ²_A = ½(Δt/m)²σ²Σw_j²`.
    fn trapezoid_random_walk_avar(m: usize, sigma2: f64, dt: f64) -> f64 {
        let mut w = vec![0.0; 2 * m];
        for i in 0..m {
            // Ω_{m+i} − Ω_i = Δt·[(α_i + α_{m+i})/2 + Σ_{k=i+1}^{m+i−1} α_k].
            w[i] += 0.5;
            w[m + i] += 0.5;
            for wk in &mut w[i + 1..m + i] {
                *wk += 1.0;
            }
        }
        let ss: f64 = w.iter().map(|x| x * x).sum();
        0.5 * (dt / m as f64).powi(2) * sigma2 * ss
    }

    /// The double integral from zero of white noise of two-sided density G/2 has variance
    /// (G/2)·t³/3, the single one (G/2)·t; band-limiting at fs/2 changes them by O(1/(fs·t)):
    /// 2 % from t = 20 s.
    #[test]
    fn bounds_are_the_double_integral_of_white_noise() {
        let (pr, cube) = prepared();
        let g = pr
            .gains(&Design::new(cube.clone()).with_noise_scale(K))
            .unwrap();
        let Stage4 {
            position: pos,
            velocity,
            ori95: ori,
            ..
        } = pr.bounds(&g, true, false);
        let vel = velocity.unwrap();
        for (i, &t) in pr.spectra[0]
            .time_s
            .iter()
            .enumerate()
            .filter(|(_, &t)| t >= 20.0)
        {
            let var = K * K * G / 2.0 * t.powi(3) / 3.0;
            close(
                "position",
                pos.direct_p95.x[i],
                P95_FACTOR * (0.5 * var).sqrt(),
                2e-2,
            );
            close(
                "velocity",
                vel.direct_p95.y[i],
                P95_FACTOR * (0.5 * K * K * G / 2.0 * t).sqrt(),
                2e-2,
            );
            close(
                "orientation",
                ori.z[i],
                P95_FACTOR * (var / (2.0 * L * L)).sqrt(),
                2e-2,
            );
        }
    }

    #[test]
    fn integrated_psd_divides_by_omega_squared() {
        let f = [0.5, 1.0, 2.0];
        for ((&f, g), want) in f.iter().zip([1.0, 1.0, 4.0]).zip([
            1.0 / PI.powi(2),
            0.25 / PI.powi(2),
            0.25 / PI.powi(2),
        ]) {
            close("1/(2πf)²", integrated_psd(g, f), want, 1e-15);
        }
        let b = p95_bound(&[4.0], 0.25);
        close("p95", b[0], P95_FACTOR, 1e-15);
    }
}
