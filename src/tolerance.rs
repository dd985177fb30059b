//! Mounting tolerances (`gfins tolerance`): the systematic errors of an array whose sensors
//! are not where, nor pointing where, nor as sensitive as the estimator assumes (theory.md §14).
//!
//! Each draw perturbs every sensor i independently: its axis by a small rotation
//! `u_i' = R(θ_i)u_i`, `θ_i ~ N(0, σ_θ²I₃)` (first order `δu = θ × u`), its position by
//! `δr_i ~ N(0, σ_r²I₃)`, its scale factor by `(1 + s_i)`, `s_i ~ N(0, σ_s²)`. The readings of
//! the true motion (at rest by default) plus the specific force of gravity (`g·ẑ`, with
//! gravity on) are
//!
//! ```text
//! A_i = (1 + s_i)·u_i'·(a + g·ẑ + Ω̇ × r_i' + Ω × (Ω × r_i'))
//! ```
//!
//! and the **nominal** estimator is applied to them. Two propagations are made for each draw:
//!
//! * **first order** (exact to first order in σ): the reading errors
//!   `δA_i = s_i·A_i + (θ_i × u_i)·F_i + u_i·(Ω̇ × δr_i + Ω × (Ω × δr_i))` (`F_i` the nominal
//!   specific force at sensor i) through the linear estimator, with the centripetal correction
//!   linearised (`2ΩᵀM_kδΩ`, `δΩ = ∫δΩ̇`), one kind of tolerance at a time (their effects add);
//! * **exact geometry**: the estimator (and its Ω̂ integration, as the simulator's) run on the
//!   perturbed and on the nominal readings, the error their difference — every order, including
//!   the centripetal correction's `δΩᵀM_kδΩ` of the integrated angular-acceleration bias.
//!
//! The errors feed the navigation error equations of [`crate::navigation`] (the simulator's
//! [`crate::navigation::Integrator`]) from exact initial conditions. Over the draws the report
//! gives rms and 95th percentiles per axis of the equivalent constant biases (each draw's record
//! rms) and of |position| and |orientation| at the output times, against the noise alone
//! (`predict` on the same inputs), and the tolerance at which the systematic error equals the
//! noise.

// The per-sample loops index several arrays in step.
#![allow(clippy::needless_range_loop)]

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::geometry::{cross, dot, Estimator, SensorArray, Vec3};
use crate::motion::Motion;
use crate::navigation::{Integrator, Navigation};
use crate::propagation::sources::SensorModels;
use crate::propagation::{Axes, LeakageModel, Scenario};
use crate::record::Record;
use crate::synthesis::rng::Stream;

/// Largest number of draws accepted.
pub const MAX_DRAWS: usize = 1_000_000;

/// Largest scale-factor tolerance, ppm: 1e5 (0.1). The analysis is first order in each
/// relative error, as in the misalignment angle (at most 0.1 rad): a scale-factor error ε
/// enters as (1 + ε), so the same 0.1.
pub const MAX_SCALE_FACTOR_PPM: f64 = 1e5;

/// Largest misplacement tolerance, as a fraction of the smallest distance of a sensor from
/// the centre: 0.1, the same first-order reasoning (the lever arm r enters as r + δr).
pub const MAX_MISPLACEMENT_FRACTION: f64 = 0.1;
/// Largest `draws × samples` accepted (each draw runs the record five times): 3e8, about a
/// minute on 2 cores (`gfins tolerance lf --gravity --misalignment-rad 1e-4
/// --sample-rate-hz 1 --duration-s 1000 --draws 20000`: 2e7 sample-draws in 3.7 s).
pub const MAX_WORK: u64 = 300_000_000;

/// Memory kept per draw and output time, bytes: five runs, each a position and an orientation
/// error of 3 f64 (240 B), with their vectors' growth and the transposes the percentiles
/// sort. Measured (peak RSS, 20 000 and 80 000 draws of `gfins tolerance lf --gravity
/// --misalignment-rad 1e-4 --sample-rate-hz 1`): 454 B per draw and point at 200 s (72
/// output times), 465 B at 20 s (19).
const BYTES_PER_DRAW_POINT: f64 = 480.0;
/// Relative difference between the exact-geometry and first-order 95 % bounds from which
/// second order "matters" ([`ToleranceReport::second_order_from_s`]).
pub const SECOND_ORDER_THRESHOLD: f64 = 0.1;

/// The standard deviations of the mounting errors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct Tolerances {
    /// Axis misalignment per sensor, rad (per component of the rotation vector).
    pub misalignment_rad: f64,
    /// Position error per sensor, m (per component).
    pub misplacement_m: f64,
    /// Scale-factor error per sensor, ppm.
    pub scale_factor_ppm: f64,
}

impl Tolerances {
    fn sigmas(&self) -> [f64; 3] {
        [
            self.misalignment_rad,
            self.misplacement_m,
            self.scale_factor_ppm,
        ]
    }
}

/// The kinds of tolerance, in [`Tolerances`] order.
pub const KINDS: [(&str, &str); 3] = [
    ("misalignment", "rad"),
    ("misplacement", "m"),
    ("scale_factor", "ppm"),
];

/// What `gfins tolerance` runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ToleranceSettings {
    /// Sample rate and record length.
    pub record: Record,
    /// The mounting errors' standard deviations.
    pub tolerances: Tolerances,
    /// Gravity (the static 1 g specific force) and the navigation equations.
    pub navigation: Navigation,
    /// True motion (`None`: at rest).
    pub motion: Option<Motion>,
    /// Number of draws.
    pub draws: usize,
    /// Seed (draw d uses the stream `(seed, d)`).
    pub seed: u64,
    /// Averaging times for the noise's Allan deviations (`None`: the record's default).
    pub tau_s: Option<Vec<f64>>,
}

impl ToleranceSettings {
    /// 1000 draws, seed 1, at rest, no gravity.
    pub fn new(record: Record, tolerances: Tolerances) -> Self {
        ToleranceSettings {
            record,
            tolerances,
            navigation: Navigation::default(),
            motion: None,
            draws: 1000,
            seed: 1,
            tau_s: None,
        }
    }

    /// 1000 draws, seed 1, in `scenario`: its record, τ, motion and navigation.
    pub fn in_scenario(scenario: crate::propagation::Scenario, tolerances: Tolerances) -> Self {
        ToleranceSettings {
            tau_s: scenario.tau_s,
            motion: scenario.motion,
            navigation: scenario.navigation,
            ..Self::new(scenario.record, tolerances)
        }
    }
}

/// A quantity's spread over the draws, per axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Spread {
    /// Root mean square over the draws.
    pub rms: Axes<f64>,
    /// 95th percentile of the magnitude over the draws.
    pub p95: Axes<f64>,
}

/// A time series' spread over the draws, per axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpreadSeries {
    /// Root mean square over the draws at each time.
    pub rms: Axes<Vec<f64>>,
    /// 95th percentile of the magnitude over the draws at each time.
    pub p95: Axes<Vec<f64>>,
}

/// One kind of tolerance alone, to first order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KindReport {
    /// `misalignment`, `misplacement` or `scale_factor`.
    pub kind: String,
    /// Its unit (`rad`, `m`, `ppm`).
    pub unit: String,
    /// The standard deviation given.
    pub sigma: f64,
    /// Equivalent constant linear-acceleration bias (record rms per draw), m/s².
    pub linear_acceleration_bias_m_s2: Spread,
    /// Equivalent constant angular-acceleration bias, rad/s².
    pub angular_acceleration_bias_rad_s2: Spread,
    /// |Position error| over the draws, m.
    pub position_error_m: SpreadSeries,
    /// The tolerance (in `unit`) at which the rms linear-acceleration bias equals the noise's
    /// Allan deviation at each τ, on the worst axis (null: this kind causes no bias).
    pub equal_noise_linear_acceleration_adev: Vec<Option<f64>>,
    /// The tolerance at which the rms angular-acceleration bias equals the noise's
    /// angular-acceleration Allan deviation at each τ, on the worst axis.
    pub equal_noise_angular_acceleration_adev: Vec<Option<f64>>,
    /// The tolerance at which the 95 % systematic position error equals the noise's 95 %
    /// bound at each time, on the worst axis.
    pub equal_noise_position_p95: Vec<Option<f64>>,
}

/// The output of `gfins tolerance`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct ToleranceReport {
    /// Output times, s.
    pub time_s: Vec<f64>,
    /// Averaging times of the noise's Allan deviations, s.
    pub tau_s: Vec<f64>,
    /// Draws.
    pub draws: usize,
    /// Seed.
    pub seed: u64,
    /// The tolerances given.
    pub tolerances: Tolerances,
    /// All tolerances together, first order: equivalent linear-acceleration bias, m/s².
    pub linear_acceleration_bias_m_s2: Spread,
    /// All together, first order: equivalent angular-acceleration bias, rad/s².
    pub angular_acceleration_bias_rad_s2: Spread,
    /// All together, first order: |position error|, m.
    pub position_error_m: SpreadSeries,
    /// All together, first order: |orientation error|, rad.
    pub orientation_error_rad: SpreadSeries,
    /// All together, exact geometry: 95th percentile of |position error|, m.
    pub position_error_exact_p95_m: Axes<Vec<f64>>,
    /// All together, exact geometry: 95th percentile of |orientation error|, rad.
    pub orientation_error_exact_p95_rad: Axes<Vec<f64>>,
    /// First time at which the exact-geometry 95 % position error differs from the first-order
    /// one by more than [`SECOND_ORDER_THRESHOLD`] (null: never within the record), s.
    pub second_order_from_s: Axes<Option<f64>>,
    /// Each kind alone.
    pub kinds: Vec<KindReport>,
    /// The factor on every tolerance at which the 95 % systematic position error equals the
    /// noise's 95 % bound at each time (worst axis).
    pub equal_noise_scale_position_p95: Vec<Option<f64>>,
    /// The noise alone (`predict`): 95 % position bound, m.
    pub noise_position_error_p95_m: Axes<Vec<f64>>,
    /// The noise alone: 95 % orientation bound, rad.
    pub noise_orientation_error_p95_rad: Axes<Vec<f64>>,
    /// The noise alone: linear-acceleration Allan deviation, m/s².
    pub noise_linear_acceleration_adev: Axes<Vec<f64>>,
    /// The noise alone: angular-acceleration Allan deviation, rad/s².
    pub noise_angular_acceleration_adev: Axes<Vec<f64>>,
    /// What was run.
    pub inputs: ToleranceInputs,
}

/// The inputs echoed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ToleranceInputs {
    /// The model file (set by the caller).
    pub model_file: Option<String>,
    /// The array file (set by the caller).
    pub array_file: Option<String>,
    /// The motion file (set by the caller).
    pub motion_file: Option<String>,
    /// The array.
    pub array: SensorArray,
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
    /// Record length, s.
    pub duration_s: f64,
    /// Gravity, m/s² (absent: none).
    pub gravity_m_s2: Option<f64>,
    /// Schuler loop on.
    pub schuler: bool,
}

/// One propagation of one draw: record-rms biases and the errors at the output times.
#[derive(Debug, Clone, Default)]
struct Run {
    bias_lin: [f64; 3],
    bias_ang: [f64; 3],
    pos: Vec<[f64; 3]>,
    ori: Vec<[f64; 3]>,
}

fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `R(θ)u` (Rodrigues).
fn rotate(theta: Vec3, u: Vec3) -> Vec3 {
    let phi = dot(theta, theta).sqrt();
    if phi == 0.0 {
        return u;
    }
    let k = theta.map(|v| v / phi);
    let (s, c) = phi.sin_cos();
    let kxu = cross(k, u);
    let ku = dot(k, u);
    std::array::from_fn(|j| u[j] * c + kxu[j] * s + k[j] * ku * (1.0 - c))
}

/// The true state at each sample.
struct Truth {
    a: Vec<Vec3>,
    wd: Vec<Vec3>,
    w: Vec<Vec3>,
    gravity: Vec3,
}

/// One draw's perturbations.
struct Draw {
    theta: Vec<Vec3>,
    dr: Vec<Vec3>,
    s: Vec<f64>,
}

/// The specific force at a point `r` (nominal rigid-body kinematics plus gravity's `g·ẑ`).
fn specific_force(t: &Truth, n: usize, r: Vec3) -> Vec3 {
    let w = t.w[n];
    add(
        add(t.a[n], t.gravity),
        add(cross(t.wd[n], r), cross(w, cross(w, r))),
    )
}

/// Runs the nominal estimator on `readings` — the simulator's own time-stepping
/// ([`crate::geometry::EstimatorStepper`]: Ω̂ from Ω(0) by the trapezoid, Heun with quadratic
/// angular rows); returns the estimated a, Ω̇ and Ω̂ per sample.
fn estimate(
    est: &Estimator,
    readings: &dyn Fn(usize, &mut [f64]),
    n: usize,
    dt: f64,
    w0: Vec3,
) -> Vec<[f64; 9]> {
    let sensors = est.weights.len();
    let mut step = crate::geometry::EstimatorStepper::new(est, dt, w0);
    let mut buf = vec![0.0; sensors];
    let mut out = Vec::with_capacity(n);
    for idx in 0..n {
        readings(idx, &mut buf);
        let lin: [f64; 6] =
            std::array::from_fn(|k| (0..sensors).map(|i| est.weights[i][k] * buf[i]).sum());
        let (a, wd, w) = step.step(&lin);
        out.push([a[0], a[1], a[2], wd[0], wd[1], wd[2], w[0], w[1], w[2]]);
    }
    out
}

/// Integrates error series (`ea`, `eωd`, `eω` per sample) into a [`Run`].
fn navigate(
    errors: &dyn Fn(usize) -> [f64; 9],
    n: usize,
    dt: f64,
    nav: &Navigation,
    out_idx: &[usize],
) -> Run {
    let step = Integrator::new(nav, dt);
    let mut vp = [[0.0; 3]; 2];
    let mut theta = [0.0; 3];
    let mut run = Run::default();
    let mut sq = [0.0; 6];
    let mut prev = errors(0);
    let mut next_out = 0;
    for idx in 0..n {
        let e = errors(idx);
        for c in 0..6 {
            sq[c] += e[c] * e[c];
        }
        if idx > 0 {
            step.step(
                &mut vp,
                &mut theta,
                [[prev[0], prev[1], prev[2]], [e[0], e[1], e[2]]],
                [[prev[6], prev[7], prev[8]], [e[6], e[7], e[8]]],
            );
        }
        prev = e;
        while next_out < out_idx.len() && out_idx[next_out] == idx {
            run.pos.push(vp[1]);
            run.ori.push(theta);
            next_out += 1;
        }
    }
    run.bias_lin = std::array::from_fn(|c| (sq[c] / n as f64).sqrt());
    run.bias_ang = std::array::from_fn(|c| (sq[3 + c] / n as f64).sqrt());
    run
}

/// First-order propagation of the reading errors `da` through the estimator linearised about
/// the true motion.
fn first_order(
    est: &Estimator,
    truth: &Truth,
    da: &dyn Fn(usize, &mut [f64]),
    n: usize,
    dt: f64,
) -> Vec<[f64; 9]> {
    let sensors = est.weights.len();
    // 2ΩᵀM_kδΩ with M symmetrised.
    let lin_quad = |k: usize, w: Vec3, dw: Vec3| -> f64 {
        let m = &est.quadratic[k];
        (0..3)
            .map(|i| {
                (0..3)
                    .map(|j| (m[i][j] + m[j][i]) * w[i] * dw[j])
                    .sum::<f64>()
            })
            .sum()
    };
    let angular_quadratic = (3..6).any(|k| est.has_quadratic(k));
    let mut buf = vec![0.0; sensors];
    let mut out = Vec::with_capacity(n);
    let mut dw = [0.0; 3];
    let mut wd_prev = [0.0; 3];
    for idx in 0..n {
        da(idx, &mut buf);
        let lin: [f64; 6] =
            std::array::from_fn(|k| (0..sensors).map(|i| est.weights[i][k] * buf[i]).sum());
        let w = truth.w[idx];
        if idx > 0 {
            let mut wd_next = [lin[3], lin[4], lin[5]];
            if angular_quadratic {
                let pred: Vec3 = std::array::from_fn(|c| dw[c] + dt * wd_prev[c]);
                for c in 0..3 {
                    wd_next[c] += lin_quad(3 + c, w, pred);
                }
            }
            for c in 0..3 {
                dw[c] += 0.5 * dt * (wd_prev[c] + wd_next[c]);
            }
        }
        let mut wd = [lin[3], lin[4], lin[5]];
        if angular_quadratic {
            for c in 0..3 {
                wd[c] += lin_quad(3 + c, w, dw);
            }
        }
        let a: Vec3 = std::array::from_fn(|c| lin[c] + lin_quad(c, w, dw));
        out.push([a[0], a[1], a[2], wd[0], wd[1], wd[2], dw[0], dw[1], dw[2]]);
        wd_prev = wd;
    }
    out
}

/// One array's mounting errors, sensor by sensor (rotation vectors, position errors, scale
/// factors as fractions).
#[derive(Debug, Clone, PartialEq)]
pub struct Perturbation {
    /// Axis rotation vector θ_i per sensor, rad.
    pub theta_rad: Vec<Vec3>,
    /// Position error δr_i per sensor, m.
    pub dr_m: Vec<Vec3>,
    /// Scale-factor error s_i per sensor (fraction).
    pub scale: Vec<f64>,
}

/// The static systematic errors of `p` on `array` at rest under gravity `g·ẑ`: the estimator's
/// outputs `[a, Ω̇]` to first order and with exact geometry (the same propagations as
/// [`tolerance`], for one deterministic perturbation).
///
/// # Errors
/// Those of [`SensorArray::estimator`]; [`Error::InvalidParameter`] when `p` does not have one
/// entry per sensor.
pub fn static_errors(
    array: &SensorArray,
    p: &Perturbation,
    gravity_m_s2: f64,
) -> Result<([f64; 6], [f64; 6])> {
    let sensors = array.sensors();
    let n = sensors.len();
    if p.theta_rad.len() != n || p.dr_m.len() != n || p.scale.len() != n {
        return Err(Error::invalid(
            "perturbation",
            format!("needs one entry per sensor ({n})"),
        ));
    }
    let est = array.estimator()?;
    let truth = Truth {
        a: vec![[0.0; 3]],
        wd: vec![[0.0; 3]],
        w: vec![[0.0; 3]],
        gravity: [0.0, 0.0, gravity_m_s2],
    };
    let nominal = |idx: usize, out: &mut [f64]| {
        for (o, sen) in out.iter_mut().zip(sensors) {
            *o = dot(sen.axis, specific_force(&truth, idx, sen.position_m));
        }
    };
    let perturbed = |idx: usize, out: &mut [f64]| {
        for (i, (o, sen)) in out.iter_mut().zip(sensors).enumerate() {
            let u = rotate(p.theta_rad[i], sen.axis);
            let r = add(sen.position_m, p.dr_m[i]);
            *o = (1.0 + p.scale[i]) * dot(u, specific_force(&truth, idx, r));
        }
    };
    let linear = |idx: usize, out: &mut [f64]| {
        for (i, (o, sen)) in out.iter_mut().zip(sensors).enumerate() {
            let f = specific_force(&truth, idx, sen.position_m);
            *o = dot(cross(p.theta_rad[i], sen.axis), f) + p.scale[i] * dot(sen.axis, f);
        }
    };
    let (b, e) = (
        estimate(&est, &nominal, 1, 1.0, [0.0; 3]),
        estimate(&est, &perturbed, 1, 1.0, [0.0; 3]),
    );
    let f = first_order(&est, &truth, &linear, 1, 1.0);
    Ok((
        std::array::from_fn(|k| f[0][k]),
        std::array::from_fn(|k| e[0][k] - b[0][k]),
    ))
}

/// Root mean square and 95th percentile of |v| over draws.
fn spread_of(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let mut v: Vec<f64> = values.map(f64::abs).collect();
    let rms = (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    v.sort_by(|a, b| a.total_cmp(b));
    (rms, crate::stats::quantile_sorted(&v, 0.95))
}

fn spread(runs: &[&Run], f: impl Fn(&Run) -> [f64; 3]) -> Spread {
    let per: Vec<[f64; 3]> = runs.iter().map(|r| f(r)).collect();
    let s: [(f64, f64); 3] = std::array::from_fn(|a| spread_of(per.iter().map(|v| v[a])));
    Spread {
        rms: Axes::from_fn(|a| s[a].0),
        p95: Axes::from_fn(|a| s[a].1),
    }
}

fn spread_series(runs: &[&Run], times: usize, pos: bool) -> SpreadSeries {
    let col = |a: usize, i: usize| {
        spread_of(
            runs.iter()
                .map(|r| if pos { r.pos[i][a] } else { r.ori[i][a] }),
        )
    };
    let both: [Vec<(f64, f64)>; 3] =
        std::array::from_fn(|a| (0..times).map(|i| col(a, i)).collect());
    SpreadSeries {
        rms: Axes::from_fn(|a| both[a].iter().map(|v| v.0).collect()),
        p95: Axes::from_fn(|a| both[a].iter().map(|v| v.1).collect()),
    }
}

/// `sigma · min over axes of noise/systematic` (axes with a systematic part only).
fn equal_noise(sigma: f64, noise: [f64; 3], sys: [f64; 3]) -> Option<f64> {
    (0..3)
        .filter(|&a| sys[a] > 0.0 && noise[a] > 0.0)
        .map(|a| sigma * noise[a] / sys[a])
        .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.min(v))))
}

/// Runs `gfins tolerance`.
///
/// # Errors
/// [`Error::InvalidParameter`] naming the field for a negative or non-finite tolerance, no
/// tolerance at all, fewer than 2 or more than [`MAX_DRAWS`] draws, or nothing that could
/// produce a systematic error (no gravity and no motion); [`Error::TooLarge`] beyond
/// [`MAX_WORK`]; the errors of predict for the noise.
pub fn tolerance(
    models: &SensorModels,
    array: &SensorArray,
    s: &ToleranceSettings,
) -> Result<ToleranceReport> {
    let t = &s.tolerances;
    for (v, field) in [
        (t.misalignment_rad, "misalignment_rad"),
        (t.misplacement_m, "misplacement_m"),
        (t.scale_factor_ppm, "scale_factor_ppm"),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(Error::invalid(
                field,
                format!("must be finite and >= 0, got {v}"),
            ));
        }
    }
    if t.misalignment_rad > crate::navigation::MAX_TILT_ERROR_RAD {
        return Err(Error::invalid(
            "misalignment_rad",
            format!(
                "must be at most {} rad (small angles), got {}",
                crate::navigation::MAX_TILT_ERROR_RAD,
                t.misalignment_rad
            ),
        ));
    }
    if t.scale_factor_ppm > MAX_SCALE_FACTOR_PPM {
        return Err(Error::invalid(
            "scale_factor_ppm",
            format!(
                "must be at most {MAX_SCALE_FACTOR_PPM:e} ppm (0.1: the analysis is first order \
                 in the scale-factor error, as in the misalignment), got {}",
                t.scale_factor_ppm
            ),
        ));
    }
    let lever_m = array
        .sensors()
        .iter()
        .map(|x| x.position_m.iter().map(|c| c * c).sum::<f64>().sqrt())
        .filter(|&r| r > 0.0)
        .fold(f64::INFINITY, f64::min);
    if lever_m.is_finite() && t.misplacement_m > MAX_MISPLACEMENT_FRACTION * lever_m {
        return Err(Error::invalid(
            "misplacement_m",
            format!(
                "must be at most {} m ({MAX_MISPLACEMENT_FRACTION} of the smallest sensor \
                 distance from the centre, {lever_m} m: the analysis is first order in the \
                 misplacement), got {}",
                MAX_MISPLACEMENT_FRACTION * lever_m,
                t.misplacement_m
            ),
        ));
    }
    if t.sigmas().iter().all(|&v| v == 0.0) {
        return Err(Error::invalid(
            "tolerances",
            "give at least one of `misalignment_rad`, `misplacement_m`, `scale_factor_ppm`",
        ));
    }
    if !(2..=MAX_DRAWS).contains(&s.draws) {
        return Err(Error::invalid(
            "draws",
            format!("must be 2..={MAX_DRAWS}, got {}", s.draws),
        ));
    }
    let rotates_or_accelerates = s.motion.as_ref().is_some_and(|m| !m.is_rest());
    if s.navigation.gravity_m_s2.is_none() && !rotates_or_accelerates {
        return Err(Error::invalid(
            "gravity",
            "at rest without gravity the readings are zero and mounting errors cause no \
             systematic error: set `gravity_m_s2` or a `motion`",
        ));
    }
    let record = s.record;
    let n64 = record.samples();
    if n64.saturating_mul(s.draws as u64) > MAX_WORK {
        return Err(Error::TooLarge {
            unit: "sample-draws",
            what: format!("{} draws of {} samples", s.draws, n64),
            needed: n64.saturating_mul(s.draws as u64),
            limit: MAX_WORK,
            hint: "lower `draws`, `sample_rate_hz` or `duration_s`".into(),
        });
    }
    let points = record.output_indices().len() as f64;
    let need = s.draws as f64 * (points * BYTES_PER_DRAW_POINT + 1024.0);
    if need > crate::record::MAX_MEMORY_BYTES as f64 {
        return Err(Error::TooLarge {
            unit: "bytes of memory",
            what: format!(
                "{} draws, each keeping {points} output times of five runs",
                s.draws
            ),
            needed: need as u64,
            limit: crate::record::MAX_MEMORY_BYTES,
            hint: "lower `draws`".into(),
        });
    }
    // The noise alone, on the same inputs.
    let budget = models.predict(
        array,
        &Scenario {
            record,
            leakage: LeakageModel::FiniteRecord,
            tau_s: s.tau_s.clone(),
            motion: s.motion.clone(),
            navigation: Navigation {
                initial_angular_velocity_error_rad_s: 0.0,
                initial_tilt_error_rad: 0.0,
                ..s.navigation
            },
        },
    )?;
    let est = array.estimator()?;
    let n = n64 as usize;
    let dt = 1.0 / record.sample_rate_hz();
    let motion = s.motion.clone().unwrap_or_default();
    let truth = Truth {
        a: (0..n)
            .map(|i| motion.linear_acceleration(i as f64 * dt))
            .collect(),
        wd: (0..n)
            .map(|i| motion.angular_acceleration(i as f64 * dt))
            .collect(),
        w: (0..n)
            .map(|i| motion.angular_velocity(i as f64 * dt))
            .collect(),
        gravity: [0.0, 0.0, s.navigation.gravity()],
    };
    let sensors = array.sensors();
    let nominal = |idx: usize, out: &mut [f64]| {
        for (o, sen) in out.iter_mut().zip(sensors) {
            *o = dot(sen.axis, specific_force(&truth, idx, sen.position_m));
        }
    };
    let w0 = truth.w[0];
    let base = estimate(&est, &nominal, n, dt, w0);
    let at_rest = motion.is_rest();
    let out_idx = record.output_indices();
    let nav = s.navigation;
    let [s_theta, s_r, s_ppm] = t.sigmas();
    let runs: Vec<([Run; 3], Run, Run)> = (0..s.draws)
        .into_par_iter()
        .map(|d| {
            let mut rng = Stream::new(s.seed, d as u64);
            let mut normal3 = |sigma: f64| -> Vec3 {
                let v: Vec3 = std::array::from_fn(|_| rng.normal());
                v.map(|x| x * sigma)
            };
            let draw = Draw {
                theta: sensors.iter().map(|_| normal3(s_theta)).collect(),
                dr: sensors.iter().map(|_| normal3(s_r)).collect(),
                s: sensors.iter().map(|_| normal3(s_ppm * 1e-6)[0]).collect(),
            };
            let da_kind_at = |kind: usize, idx: usize, out: &mut [f64]| {
                for (i, (o, sen)) in out.iter_mut().zip(sensors).enumerate() {
                    let r = sen.position_m;
                    *o = match kind {
                        0 => dot(
                            cross(draw.theta[i], sen.axis),
                            specific_force(&truth, idx, r),
                        ),
                        1 => {
                            let w = truth.w[idx];
                            let dr = draw.dr[i];
                            dot(
                                sen.axis,
                                add(cross(truth.wd[idx], dr), cross(w, cross(w, dr))),
                            )
                        }
                        _ => draw.s[i] * dot(sen.axis, specific_force(&truth, idx, r)),
                    };
                }
            };
            // At rest the readings do not change over the record: computed once.
            let cached: Option<[Vec<f64>; 3]> = at_rest.then(|| {
                std::array::from_fn(|kind| {
                    let mut v = vec![0.0; sensors.len()];
                    da_kind_at(kind, 0, &mut v);
                    v
                })
            });
            let da_kind = |kind: usize, idx: usize, out: &mut [f64]| match &cached {
                Some(c) => out.copy_from_slice(&c[kind]),
                None => da_kind_at(kind, idx, out),
            };
            let kinds: [Vec<[f64; 9]>; 3] = std::array::from_fn(|kind| {
                if t.sigmas()[kind] == 0.0 {
                    vec![[0.0; 9]; n]
                } else {
                    first_order(&est, &truth, &|i, o| da_kind(kind, i, o), n, dt)
                }
            });
            let kind_runs: [Run; 3] =
                std::array::from_fn(|kind| navigate(&|i| kinds[kind][i], n, dt, &nav, &out_idx));
            let combined = navigate(
                &|i| std::array::from_fn(|c| kinds[0][i][c] + kinds[1][i][c] + kinds[2][i][c]),
                n,
                dt,
                &nav,
                &out_idx,
            );
            let perturbed_at = |idx: usize, out: &mut [f64]| {
                for (i, (o, sen)) in out.iter_mut().zip(sensors).enumerate() {
                    let u = rotate(draw.theta[i], sen.axis);
                    let r = add(sen.position_m, draw.dr[i]);
                    *o = (1.0 + draw.s[i]) * dot(u, specific_force(&truth, idx, r));
                }
            };
            let cached_exact: Option<Vec<f64>> = at_rest.then(|| {
                let mut v = vec![0.0; sensors.len()];
                perturbed_at(0, &mut v);
                v
            });
            let perturbed = |idx: usize, out: &mut [f64]| match &cached_exact {
                Some(c) => out.copy_from_slice(c),
                None => perturbed_at(idx, out),
            };
            let exact_est = estimate(&est, &perturbed, n, dt, w0);
            let exact = navigate(
                &|i| std::array::from_fn(|c| exact_est[i][c] - base[i][c]),
                n,
                dt,
                &nav,
                &out_idx,
            );
            (kind_runs, combined, exact)
        })
        .collect();
    let times = out_idx.len();
    let combined: Vec<&Run> = runs.iter().map(|r| &r.1).collect();
    let exact: Vec<&Run> = runs.iter().map(|r| &r.2).collect();
    let position = spread_series(&combined, times, true);
    let exact_pos = spread_series(&exact, times, true);
    let exact_ori = spread_series(&exact, times, false);
    let noise_pos = &budget.position_error_p95_m;
    let noise_at =
        |v: &Axes<Vec<f64>>, i: usize| -> [f64; 3] { std::array::from_fn(|a| v.get(a)[i]) };
    let kinds: Vec<KindReport> = (0..3)
        .filter(|&k| t.sigmas()[k] > 0.0)
        .map(|k| {
            let rs: Vec<&Run> = runs.iter().map(|r| &r.0[k]).collect();
            let lin = spread(&rs, |r| r.bias_lin);
            let ang = spread(&rs, |r| r.bias_ang);
            let pos = spread_series(&rs, times, true);
            let sigma = t.sigmas()[k];
            let arr = |x: &Axes<f64>| -> [f64; 3] { [x.x, x.y, x.z] };
            KindReport {
                kind: KINDS[k].0.into(),
                unit: KINDS[k].1.into(),
                sigma,
                equal_noise_linear_acceleration_adev: (0..budget.tau_s.len())
                    .map(|i| {
                        equal_noise(
                            sigma,
                            noise_at(&budget.linear_acceleration_adev, i),
                            arr(&lin.rms),
                        )
                    })
                    .collect(),
                equal_noise_angular_acceleration_adev: (0..budget.tau_s.len())
                    .map(|i| {
                        equal_noise(
                            sigma,
                            noise_at(&budget.angular_acceleration_adev, i),
                            arr(&ang.rms),
                        )
                    })
                    .collect(),
                equal_noise_position_p95: (0..times)
                    .map(|i| equal_noise(sigma, noise_at(noise_pos, i), noise_at(&pos.p95, i)))
                    .collect(),
                linear_acceleration_bias_m_s2: lin,
                angular_acceleration_bias_rad_s2: ang,
                position_error_m: pos,
            }
        })
        .collect();
    let second_order_from_s = Axes::from_fn(|a| {
        (0..times)
            .find(|&i| {
                let f = position.p95.get(a)[i];
                f > 0.0 && (exact_pos.p95.get(a)[i] / f - 1.0).abs() > SECOND_ORDER_THRESHOLD
            })
            .map(|i| budget.time_s[i])
    });
    Ok(ToleranceReport {
        time_s: budget.time_s.clone(),
        tau_s: budget.tau_s.clone(),
        draws: s.draws,
        seed: s.seed,
        tolerances: *t,
        linear_acceleration_bias_m_s2: spread(&combined, |r| r.bias_lin),
        angular_acceleration_bias_rad_s2: spread(&combined, |r| r.bias_ang),
        equal_noise_scale_position_p95: (0..times)
            .map(|i| equal_noise(1.0, noise_at(noise_pos, i), noise_at(&position.p95, i)))
            .collect(),
        position_error_m: position,
        orientation_error_rad: spread_series(&combined, times, false),
        position_error_exact_p95_m: exact_pos.p95,
        orientation_error_exact_p95_rad: exact_ori.p95,
        second_order_from_s,
        kinds,
        noise_position_error_p95_m: budget.position_error_p95_m.clone(),
        noise_orientation_error_p95_rad: budget.orientation_error_p95_rad.clone(),
        noise_linear_acceleration_adev: budget.linear_acceleration_adev.clone(),
        noise_angular_acceleration_adev: budget.angular_acceleration_adev.clone(),
        inputs: ToleranceInputs {
            model_file: None,
            array_file: None,
            motion_file: None,
            array: array.clone(),
            sample_rate_hz: record.sample_rate_hz(),
            duration_s: record.duration_s(),
            gravity_m_s2: s.navigation.gravity_m_s2,
            schuler: s.navigation.schuler_on(),
        },
    })
}
