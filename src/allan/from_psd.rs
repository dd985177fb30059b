use std::f64::consts::PI;

use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::quad::{integrate_kernel, Kernel};

/// Allan variance `σ²(τ) = 2∫ G(f) sin⁴(πfτ)/(πfτ)² df` of a PSD given as a function,
/// integrated over `[lo_hz, hi_hz]` (finite `hi_hz`) by the rule of the crate's quadrature
/// module (tanh-sinh at a singular f = 0, Gauss–Legendre per half period, period average
/// beyond 400 periods). Relative accuracy ~1e-9 for smooth spectra.
pub fn avar_from_psd(psd: &dyn Fn(f64) -> f64, lo_hz: f64, hi_hz: f64, tau_s: f64) -> f64 {
    integrate_kernel(
        psd,
        lo_hz,
        hi_hz,
        &Kernel::Allan {
            tau_s,
            integrated: false,
        },
    )
}

/// Allan deviations of a PSD function over `[lo_hz, hi_hz]` at each τ; see [`avar_from_psd`].
///
/// # Errors
/// [`Error::InvalidParameter`] for a τ that is not finite and > 0, or a band that is not
/// `0 ≤ lo_hz < hi_hz < ∞`.
pub fn adev_from_psd(
    psd: &(dyn Fn(f64) -> f64 + Sync),
    lo_hz: f64,
    hi_hz: f64,
    tau_s: &[f64],
) -> Result<Vec<f64>> {
    if !(lo_hz >= 0.0 && hi_hz.is_finite() && hi_hz > lo_hz) {
        return Err(Error::invalid(
            "band",
            format!("need 0 <= lo_hz < hi_hz < inf, got [{lo_hz}, {hi_hz}]"),
        ));
    }
    check_taus(tau_s)?;
    Ok(tau_s
        .par_iter()
        .map(|&t| avar_from_psd(psd, lo_hz, hi_hz, t).sqrt())
        .collect())
}

fn check_taus(tau_s: &[f64]) -> Result<()> {
    for &t in tau_s {
        if !(t.is_finite() && t > 0.0) {
            return Err(Error::invalid(
                "tau_s",
                format!("averaging times must be finite and > 0 s, got {t}"),
            ));
        }
    }
    Ok(())
}

/// Allan deviations of a PSD sampled on a grid, by the trapezoid rule over the grid:
/// `σ²(τ) = 2 Σ_m w_m G_m sin⁴(πf_mτ)/(πf_mτ)² Δf_m`.
///
/// On a uniform grid (the usual case: an FFT grid, possibly starting at f = 0) the kernel is
/// evaluated by a complex rotation recurrence re-synchronised every 256 points, so the cost is
/// a few multiply-adds per point and τ; τ values run in parallel. The rule resolves the kernel
/// when `Δf·τ ≪ 1` (τ well below the record length 1/Δf).
///
/// # Errors
/// [`Error::InvalidParameter`] when the arrays differ in length, have fewer than 2 points,
/// frequencies are negative, not increasing or not finite, a PSD value is negative or not
/// finite, or a τ is not finite and > 0.
pub fn adev_from_grid(f_hz: &[f64], psd: &[f64], tau_s: &[f64]) -> Result<Vec<f64>> {
    if f_hz.len() != psd.len() || f_hz.len() < 2 {
        return Err(Error::invalid(
            "psd grid",
            format!(
                "need equal-length frequency and PSD arrays of >= 2 points, got {} and {}",
                f_hz.len(),
                psd.len()
            ),
        ));
    }
    for i in 0..f_hz.len() {
        if !(f_hz[i].is_finite() && f_hz[i] >= 0.0) || (i > 0 && f_hz[i] <= f_hz[i - 1]) {
            return Err(Error::invalid(
                "frequency_hz",
                format!(
                    "point {}: must be finite, >= 0 and increasing, got {}",
                    i + 1,
                    f_hz[i]
                ),
            ));
        }
        if !(psd[i].is_finite() && psd[i] >= 0.0) {
            return Err(Error::invalid(
                "psd",
                format!("point {}: must be finite and >= 0, got {}", i + 1, psd[i]),
            ));
        }
    }
    check_taus(tau_s)?;
    let n = f_hz.len();
    let df = (f_hz[n - 1] - f_hz[0]) / (n - 1) as f64;
    let uniform = f_hz
        .iter()
        .enumerate()
        .all(|(i, &f)| (f - (f_hz[0] + i as f64 * df)).abs() <= 1e-9 * f_hz[n - 1]);
    // q_m = w_m G_m Δf_m / f_m² (the kernel is 0 at f = 0).
    let q: Vec<f64> = (0..n)
        .map(|i| {
            let f = f_hz[i];
            if f == 0.0 {
                return 0.0;
            }
            let w = if uniform {
                if i == 0 || i == n - 1 {
                    0.5 * df
                } else {
                    df
                }
            } else {
                let left = if i > 0 { f - f_hz[i - 1] } else { 0.0 };
                let right = if i + 1 < n { f_hz[i + 1] - f } else { 0.0 };
                0.5 * (left + right)
            };
            w * psd[i] / (f * f)
        })
        .collect();
    Ok(tau_s
        .par_iter()
        .map(|&tau| {
            let s4 = if uniform {
                sum_sin4_uniform(&q, f_hz[0], df, tau)
            } else {
                q.iter()
                    .zip(f_hz)
                    .map(|(qm, &f)| {
                        let s = (PI * f * tau).sin();
                        qm * s * s * s * s
                    })
                    .sum()
            };
            (2.0 * s4 / (PI * tau * PI * tau)).sqrt()
        })
        .collect())
}

/// `Σ_m q_m sin⁴(π(f0 + m·df)τ)` by rotation recurrence, resynchronised every 256 points.
///
/// The block runs as [`LANES`] interleaved recurrences (point `m` in lane `m mod LANES`, each
/// lane rotating by `LANES·θ`), so that the processor overlaps them instead of waiting on one
/// chain of dependent multiply-adds.
fn sum_sin4_uniform(q: &[f64], f0: f64, df: f64, tau: f64) -> f64 {
    const BLOCK: usize = 256;
    const LANES: usize = 4;
    let theta = PI * df * tau;
    let (rs, rc) = (LANES as f64 * theta).sin_cos();
    let mut total = 0.0;
    for (b, chunk) in q.chunks(BLOCK).enumerate() {
        let start = (b * BLOCK) as f64;
        let mut s = [0.0; LANES];
        let mut c = [0.0; LANES];
        for l in 0..LANES {
            (s[l], c[l]) = (PI * (f0 + (start + l as f64) * df) * tau).sin_cos();
        }
        let mut acc = [0.0; LANES];
        let mut groups = chunk.chunks_exact(LANES);
        for g in groups.by_ref() {
            for l in 0..LANES {
                let s2 = s[l] * s[l];
                acc[l] += g[l] * s2 * s2;
                let s_next = s[l] * rc + c[l] * rs;
                c[l] = c[l] * rc - s[l] * rs;
                s[l] = s_next;
            }
        }
        for (l, &qm) in groups.remainder().iter().enumerate() {
            let s2 = s[l] * s[l];
            acc[l] += qm * s2 * s2;
        }
        total += acc.iter().sum::<f64>();
    }
    total
}
