//! The GF-INS as a virtual IMU in Kalibr's `imu.yaml` terms (`gfins predict --format kalibr`;
//! theory.md §15).
//!
//! Kalibr's IMU noise model has, per sensor, a white noise of continuous-time density σ
//! (`E[n(t)n(t')] = σ²δ(t − t')`: a one-sided PSD `2σ²`) and a bias random walk of density σ_b
//! (`ḃ = σ_b·w`). Their Allan variances are `σ²/τ` and `σ_b²τ/3`: the IEEE 952 coefficients N
//! and K. gfins fits `σ²(τ) = N²/τ + K²τ/3` to the predicted Allan deviations at τ ≥ 10/fs
//! (below, the band limit lowers a white deviation) by least squares in relative terms
//! (non-negative coefficients) and writes:
//!
//! | key | from |
//! |---|---|
//! | `accelerometer_noise_density` | N of the linear-acceleration ADEV (the largest axis), m/s²/√Hz |
//! | `accelerometer_random_walk` | K of the same fit, m/s³/√Hz |
//! | `gyroscope_noise_density` | N of the angular-velocity ADEV, rad/s/√Hz |
//! | `gyroscope_random_walk` | K of the same fit, rad/s²/√Hz |
//! | `update_rate` | the record's sample rate, Hz |
//!
//! For a gyro-free array the angular rate is the integral of the angular-acceleration noise: a
//! white angular acceleration of one-sided PSD G is exactly Kalibr's gyroscope random walk with
//! `σ_b = √(G/2)`, and the gyroscope's white density is what is left (near zero when the
//! angular acceleration is white). Noise that neither term describes (the cube's leakage, red
//! terms, flicker) is approximated by the fit; its largest relative misfit over τ is written as a
//! comment, so a user sees how well two numbers stand for the array.

use crate::error::{Error, Result};
use crate::propagation::NoiseBudget;

/// `(N, K, worst relative misfit of the deviation)` of `σ²(τ) = N²/τ + K²τ/3` fitted to
/// `adev` at `tau_s` (least squares on `model/σ² − 1`, coefficients ≥ 0).
///
/// # Errors
/// [`Error::InvalidParameter`] for fewer than two points or a non-positive deviation.
pub fn fit_white_and_random_walk(tau_s: &[f64], adev: &[f64]) -> Result<(f64, f64, f64)> {
    if tau_s.len() < 2 || tau_s.len() != adev.len() {
        return Err(Error::invalid(
            "tau_s",
            "the Kalibr fit needs at least two averaging times",
        ));
    }
    if let Some(v) = adev.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
        return Err(Error::invalid(
            "adev",
            format!("the Kalibr fit needs positive, finite deviations, got {v}"),
        ));
    }
    // Rows [1/(τσ²), τ/(3σ²)] · [N², K²] ≈ 1.
    let rows: Vec<[f64; 2]> = tau_s
        .iter()
        .zip(adev)
        .map(|(&t, &s)| [1.0 / (t * s * s), t / (3.0 * s * s)])
        .collect();
    let solve = |use_a: bool, use_b: bool| -> [f64; 2] {
        let (mut aa, mut ab, mut bb, mut ya, mut yb) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for r in &rows {
            aa += r[0] * r[0];
            ab += r[0] * r[1];
            bb += r[1] * r[1];
            ya += r[0];
            yb += r[1];
        }
        match (use_a, use_b) {
            (true, true) => {
                let det = aa * bb - ab * ab;
                [(ya * bb - yb * ab) / det, (yb * aa - ya * ab) / det]
            }
            (true, false) => [ya / aa, 0.0],
            _ => [0.0, yb / bb],
        }
    };
    let misfit = |c: [f64; 2]| -> f64 {
        rows.iter()
            .map(|r| ((r[0] * c[0] + r[1] * c[1]).sqrt() - 1.0).abs())
            .fold(0.0, f64::max)
    };
    let mut best = solve(true, true);
    if !(best[0] >= 0.0 && best[1] >= 0.0 && best.iter().all(|v| v.is_finite())) {
        let (a, b) = (solve(true, false), solve(false, true));
        best = if misfit(a) <= misfit(b) { a } else { b };
    }
    Ok((best[0].sqrt(), best[1].sqrt(), misfit(best)))
}

/// The largest of the three axes' deviations at the τ kept.
fn largest(a: &crate::propagation::Axes<Vec<f64>>, keep: &[usize]) -> Vec<f64> {
    keep.iter()
        .map(|&i| a.x[i].max(a.y[i]).max(a.z[i]))
        .collect()
}

/// Shortest τ used, in samples: below ~10 samples the band limit at fs/2 makes a white
/// noise's deviation fall below `N/√τ` (by 7.5 % at 2 samples, 1.5 % at 10, 0.15 % at 100).
pub const MIN_TAU_SAMPLES: f64 = 10.0;

/// The `imu.yaml` text of a budget.
///
/// # Errors
/// As [`fit_white_and_random_walk`] (a budget with fewer than two averaging times).
pub fn kalibr_yaml(b: &NoiseBudget) -> Result<String> {
    let i = &b.inputs;
    let min_tau = MIN_TAU_SAMPLES / i.sample_rate_hz * (1.0 - 1e-9);
    let keep: Vec<usize> = (0..b.tau_s.len())
        .filter(|&j| b.tau_s[j] >= min_tau)
        .collect();
    let taus: Vec<f64> = keep.iter().map(|&j| b.tau_s[j]).collect();
    let (na, ka, ma) =
        fit_white_and_random_walk(&taus, &largest(&b.linear_acceleration_adev, &keep))?;
    let (ng, kg, mg) = fit_white_and_random_walk(&taus, &largest(&b.angular_velocity_adev, &keep))?;
    let (lo, hi) = (
        taus.first().copied().unwrap_or(0.0),
        taus.last().copied().unwrap_or(0.0),
    );
    Ok(format!(
        "# gfins {}: a gyro-free INS as a virtual IMU in Kalibr's imu.yaml terms (continuous-time\n\
         # densities; docs/theory.md section 15). Model: {}; array: {} ({} estimator); record: {} s at\n\
         # {} Hz{}. Each pair (N, K) fits sigma^2(tau) = N^2/tau + K^2 tau/3 to the predicted Allan\n\
         # deviation (largest axis) over tau = {lo}..{hi} s; largest relative misfit: accelerometer\n\
         # {:.1} %, gyroscope {:.1} %.\n\
         accelerometer_noise_density: {:e}   # [m/s^2/sqrt(Hz)]\n\
         accelerometer_random_walk: {:e}   # [m/s^3/sqrt(Hz)]\n\
         gyroscope_noise_density: {:e}   # [rad/s/sqrt(Hz)]\n\
         gyroscope_random_walk: {:e}   # [rad/s^2/sqrt(Hz)] (the integral of the angular-acceleration noise)\n\
         rostopic: /imu0\n\
         update_rate: {}   # [Hz]\n",
        env!("CARGO_PKG_VERSION"),
        i.model.name().replace(['\n', '\r'], " "),
        i.array.name().replace(['\n', '\r'], " "),
        i.array.estimator_kind(),
        i.duration_s,
        i.sample_rate_hz,
        match i.gravity_m_s2 {
            Some(_) => ", with gravity (the spectra and deviations do not change with it)",
            None => "",
        },
        100.0 * ma,
        100.0 * mg,
        na,
        ka,
        ng,
        kg,
        i.sample_rate_hz
    ))
}
