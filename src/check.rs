//! Analytic versus simulated: the engine's prediction against the simulator's ensemble on the
//! same inputs.
//!
//! * PSD: for each simulator band of 1/3 decade inside `[5/T, fs/4]`, the ensemble mean of the
//!   per-run band-averaged Welch PSD over the mean of the engine's PSD at the same Welch bins
//!   (log-log interpolated), for linear and angular acceleration on each axis. Its statistical
//!   uncertainty is the standard error of the mean over runs, divided by the prediction.
//! * ADEV: for each simulated τ inside `[4/fs, T/16]`, √(mean per-run Allan variance) over the
//!   engine's ADEV at the same τ, for linear acceleration and angular velocity; uncertainty
//!   `½·sem/mean` of the variance.
//! * Bounds (with gravity or initial-condition errors only): at every output time from 20
//!   samples on, the simulated 95th percentile of |orientation error| (every axis) and, with
//!   gravity, of |position error| (every axis: the tilt's first-order term on the horizontal
//!   ones, its second-order one on the vertical) over the predicted 95 % bound, with the
//!   Allan tolerance; uncertainty `0.95/√R` (the sample quantile of |N(0, σ²)|). Without
//!   gravity no tilt term dominates: the leakage's non-Gaussian position errors take over at
//!   long times and the navigation's Gaussian bound is not a prediction of the percentile
//!   (docs/validation.md).
//!
//! A comparison fails when `|ratio − 1|` exceeds its tolerance: 0.20 for PSD bands and 0.15
//! for Allan deviations by default — the agreement the engine is built to (docs/validation.md
//! gives the measured ratios; with the default 1000 runs the standard errors are ≤ 3 %).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::geometry::SensorArray;
use crate::propagation::sources::SensorModels;
use crate::propagation::{Axis, NoiseBudget, Scenario};
use crate::psd::AccelerometerModel;
use crate::simulate::{simulate_sensors, SimulationReport, SimulationSettings};

/// Default tolerance on PSD band ratios.
pub const PSD_TOLERANCE: f64 = 0.20;
/// The fewest surviving runs whose percentiles are compared with the position and velocity
/// bounds without gravity (the 95 % point of fewer is the largest run or next to it).
pub const MIN_BOUND_RUNS: usize = 20;

/// A bound's comparison passes within the tolerance plus this many of the simulated
/// percentile's standard errors (the percentiles of tens of runs are not sharper than that).
pub const BOUND_SIGMAS: f64 = 3.0;

/// A bound at `time`: the simulated percentile and its standard error against the predicted;
/// it passes when `|ratio − 1| ≤ tolerance + sigmas·σ_ratio` (`sigmas` is [`BOUND_SIGMAS`]
/// for the heavy-tailed bounds without gravity, 0 for the Gaussian ones with it, whose rule is
/// the tolerance alone as before). The standard error is the
/// larger of the order statistics' ([`crate::simulate::PercentileSem`], right for a heavy
/// tail but itself noisy for tens of runs) and a Gaussian's sample percentile from `runs`,
/// 0.95/√R of the 95 % bound and 1.17/√R of the median.
#[allow(clippy::too_many_arguments)]
fn bound_comparison(
    quantity: Checked,
    axis: Axis,
    time: f64,
    [s, s_sem]: [f64; 2],
    p: f64,
    tolerance: f64,
    sigmas: f64,
    runs: usize,
    model: &AccelerometerModel,
) -> Result<Comparison> {
    if p.is_nan() || p < 0.0 {
        return Err(zero_prediction(quantity, axis, model));
    }
    let gaussian = match quantity {
        Checked::PositionErrorP50 | Checked::VelocityErrorP50 => 1.17,
        _ => 0.95,
    };
    let ratio = if p > 0.0 { s / p } else { 0.0 };
    let ratio_sigma = if p > 0.0 {
        (s_sem / p).max(gaussian * ratio / (runs.max(1) as f64).sqrt())
    } else {
        0.0
    };
    Ok(Comparison {
        quantity,
        axis,
        lo: time,
        hi: time,
        simulated: s,
        predicted: p,
        ratio,
        ratio_sigma,
        tolerance,
        pass: (ratio - 1.0).abs() <= tolerance + sigmas * ratio_sigma,
        cancelled: false,
        beyond_domain: false,
    })
}

/// Default tolerance on Allan-deviation ratios.
pub const ADEV_TOLERANCE: f64 = 0.15;

/// A quantity `check` compares.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Checked {
    /// Linear-acceleration PSD, band averages.
    LinearAccelerationPsd,
    /// Angular-acceleration PSD, band averages.
    AngularAccelerationPsd,
    /// Linear-acceleration Allan deviation at one τ.
    LinearAccelerationAdev,
    /// Angular-velocity Allan deviation at one τ.
    AngularVelocityAdev,
    /// 95th percentile of |position error| at one time (with gravity or initial errors).
    PositionErrorP95,
    /// 95th percentile of |orientation error| at one time (with gravity or initial errors).
    OrientationErrorP95,
    /// Median |position error| at one time (without gravity or initial errors).
    PositionErrorP50,
    /// 95th percentile of |velocity error| at one time (without gravity or initial errors).
    VelocityErrorP95,
    /// Median |velocity error| at one time (without gravity or initial errors).
    VelocityErrorP50,
}

impl Checked {
    /// The JSON name (`linear_acceleration_psd`, ...).
    pub fn as_str(self) -> &'static str {
        match self {
            Checked::LinearAccelerationPsd => "linear_acceleration_psd",
            Checked::AngularAccelerationPsd => "angular_acceleration_psd",
            Checked::LinearAccelerationAdev => "linear_acceleration_adev",
            Checked::AngularVelocityAdev => "angular_velocity_adev",
            Checked::PositionErrorP95 => "position_error_p95",
            Checked::OrientationErrorP95 => "orientation_error_p95",
            Checked::PositionErrorP50 => "position_error_p50",
            Checked::VelocityErrorP95 => "velocity_error_p95",
            Checked::VelocityErrorP50 => "velocity_error_p50",
        }
    }

    /// A bound at one time (else a PSD band or an Allan deviation at one τ).
    pub fn is_bound(self) -> bool {
        matches!(
            self,
            Checked::PositionErrorP95
                | Checked::OrientationErrorP95
                | Checked::PositionErrorP50
                | Checked::VelocityErrorP95
                | Checked::VelocityErrorP50
        )
    }

    /// A PSD band comparison (else an Allan deviation at one τ).
    pub fn is_psd(self) -> bool {
        matches!(
            self,
            Checked::LinearAccelerationPsd | Checked::AngularAccelerationPsd
        )
    }
}

impl std::fmt::Display for Checked {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// One comparison.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct Comparison {
    /// What is compared.
    pub quantity: Checked,
    /// Axis.
    pub axis: Axis,
    /// Band lower edge (Hz) or τ (s).
    pub lo: f64,
    /// Band upper edge (Hz) or τ (s).
    pub hi: f64,
    /// Simulated value.
    pub simulated: f64,
    /// Predicted value.
    pub predicted: f64,
    /// simulated / predicted.
    pub ratio: f64,
    /// Statistical standard uncertainty of the ratio.
    pub ratio_sigma: f64,
    /// Tolerance applied.
    pub tolerance: f64,
    /// `|ratio − 1| ≤ tolerance`; for a cancelled output, that the simulation cancels too.
    pub pass: bool,
    /// The design cancels this output exactly (a fully common-mode noise on a symmetric
    /// array): its prediction is round-off, below [`CANCELLED_FRACTION`] of the largest axis
    /// of the same quantity at the same point, and it passes when the simulated value is round-off too. The
    /// ratio of two round-offs says nothing.
    #[serde(default)]
    pub cancelled: bool,
    /// With gravity, the time is past the linear analysis' domain on this axis
    /// (`linear_analysis_valid_until_s`): shown, not judged.
    #[serde(default)]
    pub beyond_domain: bool,
}

/// Below this fraction of the largest axis of the same quantity at the same band, τ or time,
/// an output is taken as cancelled by the design (its square for a PSD). Round-off in the
/// gains is ~1e-16 of them, so round-off is never this large, and a real output this small
/// would need a design 1e9 times more sensitive on one axis than on another.
pub const CANCELLED_FRACTION: f64 = 1e-9;

/// The result of `gfins check`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct CheckReport {
    /// All comparisons.
    pub comparisons: Vec<Comparison>,
    /// Whether every comparison passed (false outside the analysis' domain).
    pub pass: bool,
    /// Whether the inputs are inside the first-order analysis' domain: the predicted feedback
    /// index is at most [`crate::geometry::FEEDBACK_INDEX_LIMIT`] and no realization
    /// diverged. Outside it the comparisons are listed but say nothing about the engine.
    #[serde(default = "yes")]
    pub in_domain: bool,
    /// The prediction's and the simulation's warnings, and the domain verdict (one line each;
    /// always present, usually empty).
    #[serde(default)]
    pub warnings: Vec<String>,
    /// Seed of the simulation.
    pub seed: u64,
    /// Realizations.
    pub runs: usize,
    /// The prediction compared against (on the record's bins).
    pub budget: NoiseBudget,
    /// The simulation compared.
    pub simulation: SimulationReport,
}

fn yes() -> bool {
    true
}

fn zero_prediction(quantity: Checked, axis: Axis, model: &AccelerometerModel) -> Error {
    Error::invalid(
        "model",
        format!(
            "{}: the prediction of {quantity} ({axis}) is zero (a noise-free model): there is \
             nothing to compare a simulation with",
            model.name()
        ),
    )
}

/// Marks the outputs the design cancels ([`Comparison::cancelled`]): at each point (a band,
/// τ or time) of each quantity, the axes predicted below [`CANCELLED_FRACTION`] of the
/// largest axis there (its square for a spectrum). Such a comparison passes when its
/// simulated value is as small beside the largest simulated axis there.
fn mark_cancelled(comparisons: &mut [Comparison]) {
    let same = |a: &Comparison, b: &Comparison| {
        a.quantity == b.quantity
            && a.lo.to_bits() == b.lo.to_bits()
            && a.hi.to_bits() == b.hi.to_bits()
    };
    let marks: Vec<Option<bool>> = comparisons
        .iter()
        .map(|c| {
            let (pmax, smax) = comparisons
                .iter()
                .filter(|o| same(o, c))
                .fold((0.0f64, 0.0f64), |(p, s), o| {
                    (p.max(o.predicted), s.max(o.simulated))
                });
            let frac = if c.quantity.is_psd() {
                CANCELLED_FRACTION * CANCELLED_FRACTION
            } else {
                CANCELLED_FRACTION
            };
            (pmax > 0.0 && c.predicted < frac * pmax).then_some(c.simulated <= frac * smax)
        })
        .collect();
    for (c, m) in comparisons.iter_mut().zip(marks) {
        if let Some(pass) = m {
            c.cancelled = true;
            c.pass = pass;
        }
    }
}

fn interp_loglog(x: &[f64], y: &[f64], at: f64) -> f64 {
    let i = x.partition_point(|&v| v < at);
    if i == 0 {
        return y[0];
    }
    if i >= x.len() {
        return y[x.len() - 1];
    }
    let (x0, x1, y0, y1) = (x[i - 1], x[i], y[i - 1], y[i]);
    if y0 <= 0.0 || y1 <= 0.0 {
        return y0 + (y1 - y0) * (at - x0) / (x1 - x0);
    }
    let t = (at.ln() - x0.ln()) / (x1.ln() - x0.ln());
    (y0.ln() + t * (y1.ln() - y0.ln())).exp()
}

/// Runs both and compares.
///
/// # Errors
/// Those of [`crate::propagation::predict`] and [`crate::simulate::simulate`]; [`Error::InvalidParameter`] naming `duration_s` when
/// the record leaves no band or τ to compare (a check that compares nothing is no check).
pub fn check(
    model: &AccelerometerModel,
    array: &SensorArray,
    settings: &SimulationSettings,
    leakage: crate::LeakageModel,
    psd_tolerance: f64,
    adev_tolerance: f64,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<CheckReport> {
    check_sensors(
        &SensorModels::uniform(model, array.sensors().len()),
        array,
        settings,
        leakage,
        psd_tolerance,
        adev_tolerance,
        progress,
    )
}

/// [`check`] for sensors with their own models or common-mode noise
/// ([`crate::propagation::sources`]).
///
/// # Errors
/// As [`check`].
pub fn check_sensors(
    models: &SensorModels,
    array: &SensorArray,
    settings: &SimulationSettings,
    leakage: crate::LeakageModel,
    psd_tolerance: f64,
    adev_tolerance: f64,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<CheckReport> {
    let model = &models.models[models.of_sensor.first().copied().unwrap_or(0)];
    let sim = simulate_sensors(models, array, settings, progress)?;
    let record = settings.record;
    let budget = models.predict(
        array,
        &Scenario {
            record,
            leakage,
            tau_s: Some(sim.tau_s.clone()),
            motion: settings.motion.clone(),
            navigation: settings.navigation,
        },
    )?;
    let t = record.duration_s();
    let fs = record.sample_rate_hz();
    let mut comparisons = Vec::new();
    let psd_of = |asd: &[f64]| -> Vec<f64> { asd.iter().map(|v| v * v).collect() };
    for (quantity, pred_asd) in [
        (
            Checked::LinearAccelerationPsd,
            &budget.linear_acceleration_asd,
        ),
        (
            Checked::AngularAccelerationPsd,
            &budget.angular_acceleration_asd,
        ),
    ] {
        for (a, axis) in Axis::ALL.into_iter().enumerate() {
            let pred = psd_of(pred_asd.get(a));
            for band in &sim.psd_bands {
                if band.lo_hz < 5.0 / t * (1.0 - 1e-9) || band.hi_hz > fs / 4.0 * (1.0 + 1e-9) {
                    continue;
                }
                let ms = if quantity == Checked::LinearAccelerationPsd {
                    band.linear_acceleration_psd.get(a)
                } else {
                    band.angular_acceleration_psd.get(a)
                };
                let bins: Vec<f64> = sim
                    .frequency_hz
                    .iter()
                    .copied()
                    .filter(|&f| f >= band.lo_hz && f < band.hi_hz)
                    .collect();
                if bins.is_empty() {
                    continue;
                }
                let p = bins
                    .iter()
                    .map(|&f| interp_loglog(&budget.frequency_hz, &pred, f))
                    .sum::<f64>()
                    / bins.len() as f64;
                if p.is_nan() || p < 0.0 {
                    return Err(zero_prediction(quantity, axis, model));
                }
                let ratio = if p > 0.0 { ms.mean / p } else { 0.0 };
                comparisons.push(Comparison {
                    quantity,
                    axis,
                    lo: band.lo_hz,
                    hi: band.hi_hz,
                    simulated: ms.mean,
                    predicted: p,
                    ratio,
                    ratio_sigma: if p > 0.0 { ms.sem / p } else { 0.0 },
                    tolerance: psd_tolerance,
                    pass: (ratio - 1.0).abs() <= psd_tolerance,
                    cancelled: false,
                    beyond_domain: false,
                });
            }
        }
    }
    for (quantity, sim_avar, pred_adev) in [
        (
            Checked::LinearAccelerationAdev,
            &sim.linear_acceleration_avar,
            &budget.linear_acceleration_adev,
        ),
        (
            Checked::AngularVelocityAdev,
            &sim.angular_velocity_avar,
            &budget.angular_velocity_adev,
        ),
    ] {
        for (a, axis) in Axis::ALL.into_iter().enumerate() {
            for (i, &tau) in sim.tau_s.iter().enumerate() {
                if tau < 4.0 / fs * (1.0 - 1e-9) || tau > t / 16.0 * (1.0 + 1e-9) {
                    continue;
                }
                let ms = sim_avar.get(a)[i];
                let s = ms.mean.sqrt();
                let p = pred_adev.get(a)[i];
                if p.is_nan() || p < 0.0 {
                    return Err(zero_prediction(quantity, axis, model));
                }
                let ratio = if p > 0.0 { s / p } else { 0.0 };
                comparisons.push(Comparison {
                    quantity,
                    axis,
                    lo: tau,
                    hi: tau,
                    simulated: s,
                    predicted: p,
                    ratio,
                    ratio_sigma: if ms.mean > 0.0 {
                        0.5 * ratio * ms.sem / ms.mean
                    } else {
                        0.0
                    },
                    tolerance: adev_tolerance,
                    pass: (ratio - 1.0).abs() <= adev_tolerance,
                    cancelled: false,
                    beyond_domain: false,
                });
            }
        }
    }
    // With gravity or initial errors the position and orientation errors are Gaussian to first
    // order (the tilt terms dominate the leakage's): the 95 % bounds are compared at every
    // output time from 20 samples on. The sample 95th percentile of |N(0, σ²)| from R runs has
    // a standard error of 0.95/√R of the bound.
    if settings.navigation.is_active() {
        for (quantity, sim_q, pred_q, sem) in [
            (
                Checked::PositionErrorP95,
                &sim.position_error_p95_m,
                &budget.position_error_p95_m,
                &sim.percentile_sem.position_error_p95_m,
            ),
            (
                Checked::OrientationErrorP95,
                &sim.orientation_error_p95_rad,
                &budget.orientation_error_p95_rad,
                &sim.percentile_sem.orientation_error_p95_rad,
            ),
        ] {
            for (a, axis) in Axis::ALL.into_iter().enumerate() {
                // Positions only with gravity, where the tilt dominates: its first-order term
                // on the horizontal axes, its second-order one on the vertical.
                if quantity == Checked::PositionErrorP95
                    && settings.navigation.gravity_m_s2.is_none()
                {
                    continue;
                }
                for (i, &time) in sim.time_s.iter().enumerate() {
                    if time < 20.0 / fs * (1.0 - 1e-9) {
                        continue;
                    }
                    let (s, p) = (sim_q.get(a)[i], pred_q.get(a)[i]);
                    let mut c = bound_comparison(
                        quantity,
                        axis,
                        time,
                        [s, sem.get(a)[i]],
                        p,
                        adev_tolerance,
                        0.0,
                        sim.runs - sim.diverged_runs,
                        model,
                    )?;
                    // With gravity, past the linear analysis' domain: shown, not judged (the
                    // orientation by the horizontal axes' limit, the tilt's).
                    if let Some(d) = &budget.linear_analysis_valid_until_s {
                        let limit = match quantity {
                            Checked::OrientationErrorP95 => {
                                [d.x, d.y].into_iter().flatten().reduce(f64::min)
                            }
                            _ => *d.get(a),
                        };
                        c.beyond_domain = limit.is_some_and(|l| time > l);
                    }
                    comparisons.push(c);
                }
            }
        }
    }
    // Without them, the position and velocity bounds at every output time from 20 samples on,
    // where they hold: the leakage included or none (else predict's warning says they are
    // low, and they are not compared), from MIN_BOUND_RUNS runs.
    let leak = &budget.linear_acceleration_leakage_asd;
    let bounds_hold = budget.position_error_includes_leakage
        || [&leak.x, &leak.y, &leak.z]
            .iter()
            .all(|v| v.iter().all(|x| *x <= 0.0));
    // A motion's term in the linear acceleration is left out of the bounds (predict warns).
    let motion_term = budget
        .linear_acceleration_motion_asd
        .as_ref()
        .is_some_and(|m| m.x.iter().chain(&m.y).chain(&m.z).any(|v| *v > 0.0));
    let bounds_hold = bounds_hold && !motion_term;
    let survivors = sim.runs - sim.diverged_runs;
    if !settings.navigation.is_active() && bounds_hold && survivors >= MIN_BOUND_RUNS {
        let (Some(v95), Some(v50)) = (
            &budget.velocity_error_p95_m_s,
            &budget.velocity_error_p50_m_s,
        ) else {
            return Err(Error::invalid(
                "navigation",
                "the prediction has no velocity bounds without gravity (internal)",
            ));
        };
        let sem = &sim.percentile_sem;
        for (quantity, sim_q, sim_sem, pred_q) in [
            (
                Checked::PositionErrorP95,
                &sim.position_error_p95_m,
                &sem.position_error_p95_m,
                &budget.position_error_p95_m,
            ),
            (
                Checked::PositionErrorP50,
                &sim.position_error_p50_m,
                &sem.position_error_p50_m,
                &budget.position_error_p50_m,
            ),
            (
                Checked::VelocityErrorP95,
                &sim.velocity_error_p95_m_s,
                &sem.velocity_error_p95_m_s,
                v95,
            ),
            (
                Checked::VelocityErrorP50,
                &sim.velocity_error_p50_m_s,
                &sem.velocity_error_p50_m_s,
                v50,
            ),
        ] {
            for (a, axis) in Axis::ALL.into_iter().enumerate() {
                for (i, &time) in sim.time_s.iter().enumerate() {
                    if time < 20.0 / fs * (1.0 - 1e-9) {
                        continue;
                    }
                    comparisons.push(bound_comparison(
                        quantity,
                        axis,
                        time,
                        [sim_q.get(a)[i], sim_sem.get(a)[i]],
                        pred_q.get(a)[i],
                        adev_tolerance,
                        BOUND_SIGMAS,
                        sim.runs - sim.diverged_runs,
                        model,
                    )?);
                }
            }
        }
    }
    if comparisons.is_empty() {
        return Err(Error::invalid(
            "duration_s",
            format!(
                "a record of {t} s at {fs} Hz leaves nothing to compare: check needs PSD bands \
                 between 5/T and fs/4, or averaging times between 4/fs and T/16; lengthen the \
                 record"
            ),
        ));
    }
    mark_cancelled(&mut comparisons);
    if let Some(c) = comparisons
        .iter()
        .find(|c| c.predicted <= 0.0 && !c.cancelled)
    {
        // Every axis of this output is zero: nothing is left to compare.
        return Err(zero_prediction(c.quantity, c.axis, model));
    }
    let in_domain =
        budget.feedback_index <= crate::geometry::FEEDBACK_INDEX_LIMIT && sim.diverged_runs == 0;
    let mut warnings: Vec<String> = budget
        .warnings
        .iter()
        .chain(&sim.warnings)
        .cloned()
        .collect();
    if !in_domain {
        warnings.push(format!(
            "the comparison is outside the analysis' domain (feedback index {:.3} predicted, \
             {:.3} simulated, limit {}; {} of {} realizations diverged): the ratios below do \
             not test the engine",
            budget.feedback_index,
            sim.feedback_index,
            crate::geometry::FEEDBACK_INDEX_LIMIT,
            sim.diverged_runs,
            sim.runs
        ));
    }
    let beyond: Vec<&Comparison> = comparisons.iter().filter(|c| c.beyond_domain).collect();
    if let Some(first) = beyond.iter().map(|c| c.lo).reduce(f64::min) {
        let worst = beyond
            .iter()
            .map(|c| c.ratio)
            .max_by(|a, b| (a.ln().abs()).total_cmp(&b.ln().abs()))
            .unwrap_or(1.0);
        warnings.push(format!(
            "{} bound comparisons from {first} s are past the linear analysis' domain on their \
             axis (`linear_analysis_valid_until_s`): shown, not judged; the strapdown \
             simulator's worst ratio there is {worst:.3}",
            beyond.len()
        ));
    }
    let pass = in_domain && comparisons.iter().all(|c| c.pass || c.beyond_domain);
    Ok(CheckReport {
        comparisons,
        pass,
        in_domain,
        warnings,
        seed: sim.seed,
        runs: sim.runs,
        budget,
        simulation: sim,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(quantity: Checked, predicted: f64, simulated: f64) -> Comparison {
        Comparison {
            quantity,
            axis: Axis::X,
            lo: 1.0,
            hi: 1.0,
            simulated,
            predicted,
            ratio: simulated / predicted,
            ratio_sigma: 0.0,
            tolerance: 0.15,
            pass: (simulated / predicted - 1.0).abs() <= 0.15,
            cancelled: false,
            beyond_domain: false,
        }
    }

    #[test]
    fn cancelled_outputs_pass_only_when_both_sides_cancel() {
        let mut c = vec![
            row(Checked::LinearAccelerationAdev, 1e-3, 1.01e-3),
            // Round-off on both sides: cancelled, passes although the ratio is 0.5.
            row(Checked::LinearAccelerationAdev, 2e-20, 1e-20),
            // The prediction cancels but the simulation does not: fails.
            row(Checked::LinearAccelerationAdev, 2e-20, 1e-4),
            // A small but real output (1e-6 of the largest) is compared as usual.
            row(Checked::LinearAccelerationAdev, 1e-9, 2e-9),
            // Spectra are judged against the square: 1e-30 of the largest is round-off...
            row(Checked::LinearAccelerationPsd, 1.0, 1.0),
            row(Checked::LinearAccelerationPsd, 1e-30, 3e-30),
            // ...1e-12 is not.
            row(Checked::LinearAccelerationPsd, 1e-12, 3e-12),
        ];
        mark_cancelled(&mut c);
        let got: Vec<(bool, bool)> = c.iter().map(|c| (c.cancelled, c.pass)).collect();
        assert_eq!(
            got,
            [
                (false, true),
                (true, true),
                (true, false),
                (false, false),
                (false, true),
                (true, true),
                (false, false)
            ]
        );
    }
}
