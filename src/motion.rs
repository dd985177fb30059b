//! True rigid-body motion: per-axis sums of sinusoids of linear and angular acceleration
//! (paper Eqs. 12–14), starting from rest.
//!
//! ```toml
//! name = "paper Eqs. 12-14"
//! provenance = "Sensors 2023, 23(8), 4093, Section 4.2"
//! [[angular_acceleration]]     # Ω̇_axis(t) += amplitude_rad_s2 · sin(2π f t + phase_rad)
//! axis = "x"
//! amplitude_rad_s2 = 1e-3
//! frequency_hz = 0.01
//! phase_rad = 0.5
//! [[linear_acceleration]]      # a_axis(t) += amplitude_m_s2 · sin(2π f t + phase_rad)
//! axis = "z"
//! amplitude_m_s2 = 0.1
//! frequency_hz = 0.2
//! ```
//!
//! With Ω(0) = 0 the angular velocity is exact: `Ω(t) = A/(2πf)·(cos φ − cos(2πft + φ))`.

// The per-axis loops index several arrays in step.
#![allow(clippy::needless_range_loop)]

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use crate::geometry::Vec3;

/// Largest motion amplitude accepted from a file (rad/s² or m/s²): the engine squares
/// amplitudes and multiplies them with noise spectra, which must stay inside f64.
pub const MAX_AMPLITUDE: f64 = 1e100;

/// Largest frequency of a sinusoidal term, Hz: far above any accelerometer record's Nyquist
/// frequency (where a term is refused at use anyway), and low enough that `2πf·t` stays finite
/// (a 1e308 Hz term made the phase infinite and the motion NaN).
pub const MAX_FREQUENCY_HZ: f64 = 1e12;

/// One sinusoid on one axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sinusoid {
    /// Axis index 0 (x), 1 (y), 2 (z).
    pub axis: usize,
    /// Amplitude (rad/s² or m/s²).
    pub amplitude: f64,
    /// Frequency in Hz (> 0).
    pub frequency_hz: f64,
    /// Phase in rad.
    pub phase_rad: f64,
}

impl Sinusoid {
    fn value(&self, t: f64) -> f64 {
        self.amplitude * (2.0 * PI * self.frequency_hz * t + self.phase_rad).sin()
    }

    /// `∫₀ᵗ value`.
    fn integral(&self, t: f64) -> f64 {
        let w = 2.0 * PI * self.frequency_hz;
        self.amplitude / w * (self.phase_rad.cos() - (w * t + self.phase_rad).cos())
    }
}

/// A sampled true angular velocity (from a CSV file), from rest at its first sample.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SampledAngularVelocity {
    /// Sample rate of the series, Hz.
    pub sample_rate_hz: f64,
    /// Ω at `k / sample_rate_hz`, rad/s.
    pub omega_rad_s: Vec<[f64; 3]>,
}

/// A motion: sums of sinusoids and/or a sampled angular velocity; empty means at rest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Motion {
    /// Name.
    pub name: String,
    /// Angular-acceleration terms, rad/s².
    pub angular_acceleration: Vec<Sinusoid>,
    /// Linear-acceleration terms, m/s².
    pub linear_acceleration: Vec<Sinusoid>,
    /// A sampled angular velocity, added to the sinusoids' (linear interpolation between
    /// samples; its angular acceleration is the slope between them).
    #[serde(default)]
    pub sampled: Option<SampledAngularVelocity>,
}

impl Motion {
    /// The motion with every amplitude and sampled angular velocity multiplied by `k`, each
    /// checked after scaling (a scale can take an amplitude past [`MAX_AMPLITUDE`] or to
    /// infinity, which would otherwise pass as a motion or vanish from it).
    ///
    /// # Errors
    /// [`crate::Error::InvalidParameter`] naming `motion_scale` for a `k` that is not finite
    /// and ≥ 0, or a scaled amplitude beyond [`MAX_AMPLITUDE`].
    pub fn scaled(&self, k: f64) -> crate::Result<Motion> {
        if !(k.is_finite() && k >= 0.0) {
            return Err(crate::Error::invalid(
                "motion_scale",
                format!("must be finite and >= 0, got {k}"),
            ));
        }
        let mut m = self.clone();
        let too_big = |v: f64| !(v.is_finite() && v.abs() <= MAX_AMPLITUDE);
        for s in m
            .angular_acceleration
            .iter_mut()
            .chain(m.linear_acceleration.iter_mut())
        {
            s.amplitude *= k;
            if too_big(s.amplitude) {
                return Err(crate::Error::invalid(
                    "motion_scale",
                    format!(
                        "{k} takes the amplitude of {}'s {} Hz term to {:e}, beyond \
                         {MAX_AMPLITUDE:e}",
                        self.name, s.frequency_hz, s.amplitude
                    ),
                ));
            }
        }
        if let Some(sm) = &mut m.sampled {
            for w in sm.omega_rad_s.iter_mut().flatten() {
                *w *= k;
                if too_big(*w) {
                    return Err(crate::Error::invalid(
                        "motion_scale",
                        format!(
                            "{k} takes the sampled angular velocity of {} to {w:e}, beyond \
                             {MAX_AMPLITUDE:e}",
                            self.name
                        ),
                    ));
                }
            }
        }
        Ok(m)
    }

    /// True angular acceleration at `t_s`.
    pub fn angular_acceleration(&self, t_s: f64) -> Vec3 {
        let mut v = sum(&self.angular_acceleration, |s| s.value(t_s));
        if let Some(sm) = &self.sampled {
            // Central difference at the samples (one-sided at the ends).
            let fs = sm.sample_rate_hz;
            let n = sm.omega_rad_s.len();
            let k = ((t_s * fs).round().max(0.0) as usize).min(n - 1);
            let (lo, hi) = (k.saturating_sub(1), (k + 1).min(n - 1));
            let dt = (hi - lo) as f64 / fs;
            for a in 0..3 {
                v[a] += (sm.omega_rad_s[hi][a] - sm.omega_rad_s[lo][a]) / dt;
            }
        }
        v
    }

    /// True angular velocity at `t_s` (from rest).
    pub fn angular_velocity(&self, t_s: f64) -> Vec3 {
        let mut v = sum(&self.angular_acceleration, |s| s.integral(t_s));
        if let Some(sm) = &self.sampled {
            let x = (t_s * sm.sample_rate_hz).max(0.0);
            let n = sm.omega_rad_s.len();
            let k = (x.floor() as usize).min(n - 1);
            let k1 = (k + 1).min(n - 1);
            let frac = (x - k as f64).clamp(0.0, 1.0);
            for a in 0..3 {
                v[a] +=
                    sm.omega_rad_s[k][a] + frac * (sm.omega_rad_s[k1][a] - sm.omega_rad_s[k][a]);
            }
        }
        v
    }

    /// True linear acceleration at `t_s`.
    pub fn linear_acceleration(&self, t_s: f64) -> Vec3 {
        sum(&self.linear_acceleration, |s| s.value(t_s))
    }

    /// Whether the body is at rest throughout.
    pub fn is_rest(&self) -> bool {
        self.angular_acceleration.is_empty()
            && self.linear_acceleration.is_empty()
            && self.sampled.is_none()
    }

    /// Whether the motion rotates the body (sinusoids or a sampled angular velocity).
    pub fn rotates(&self) -> bool {
        !self.angular_acceleration.is_empty() || self.sampled.is_some()
    }

    /// Highest frequency in the motion, Hz (0 at rest).
    pub fn max_frequency_hz(&self) -> f64 {
        self.angular_acceleration
            .iter()
            .chain(&self.linear_acceleration)
            .map(|s| s.frequency_hz)
            .fold(0.0, f64::max)
    }
}

fn sum(terms: &[Sinusoid], f: impl Fn(&Sinusoid) -> f64) -> Vec3 {
    let mut v = [0.0; 3];
    for s in terms {
        v[s.axis] += f(s);
    }
    v
}
