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

/// How the quantity whose PSD is G reaches the Allan estimator: the kernel of the estimator
/// the simulator (and any user of sampled data) computes, as a factor on the continuous one.
///
/// With `x = πf/fs` and `m = τ·fs` averaged samples, the overlapping estimator on samples has
/// the transfer function `2 sin⁴(πfτ)/(m² sin²x)` (the difference of two m-sample means), the
/// continuous kernel `2 sin⁴(πfτ)/(πfτ)²` times `(x/sin x)²`. For white noise of band fs/2 it
/// gives `σ²/m` exactly, where the continuous kernel cut at fs/2 is low by `≈ 3/(π²m)`. A
/// quantity integrated from samples by the trapezoid rule (the navigator's angular velocity)
/// has the rule's `|H|² = (1/(2fs))²·cot²x` in place of `1/(2πf)²`: a further `x²cot²x`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Sampling {
    /// The continuous-time kernel (an average over continuous time).
    Continuous,
    /// Means of `m = τ·fs` samples taken at `sample_rate_hz`: factor `(x/sin x)²`.
    Samples {
        /// Sample rate fs in Hz.
        sample_rate_hz: f64,
    },
    /// Samples of the trapezoid-rule integral of a quantity sampled at `sample_rate_hz`,
    /// against the exact integral's `1/(2πf)²`: factor `x⁴cos²x/sin⁴x`.
    TrapezoidIntegral {
        /// Sample rate fs in Hz.
        sample_rate_hz: f64,
    },
}

impl Sampling {
    /// The factor on the continuous kernel at `f_hz` (`0 ≤ f ≤ fs/2`): 1 at f = 0;
    /// at fs/2, `π²/4` for samples and 0 for the trapezoid integral.
    pub fn factor(&self, f_hz: f64) -> f64 {
        let ratio = |fs: f64| {
            let x = PI * f_hz / fs;
            // x/sin x, by its series where sin x/x rounds to 1.
            if x < 1e-4 {
                1.0 + x * x / 6.0
            } else {
                x / x.sin()
            }
        };
        match *self {
            Sampling::Continuous => 1.0,
            Sampling::Samples { sample_rate_hz } => ratio(sample_rate_hz).powi(2),
            Sampling::TrapezoidIntegral { sample_rate_hz } => {
                let r = ratio(sample_rate_hz);
                let c = (PI * f_hz / sample_rate_hz).cos();
                r.powi(4) * c * c
            }
        }
    }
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
    let [v] = avar_from_grids(f_hz, [psd], tau_s)?;
    Ok(v.into_iter().map(f64::sqrt).collect())
}

/// Allan variances of `K` PSDs on one grid in one pass (the kernel's rotation shared): as
/// [`adev_from_grid`], squared.
pub(crate) fn avar_from_grids<const K: usize>(
    f_hz: &[f64],
    psds: [&[f64]; K],
    tau_s: &[f64],
) -> Result<[Vec<f64>; K]> {
    let qs: Vec<Vec<f64>> = psds
        .iter()
        .map(|p| grid_weights(f_hz, p))
        .collect::<Result<_>>()?;
    check_taus(tau_s)?;
    let n = f_hz.len();
    let df = (f_hz[n - 1] - f_hz[0]) / (n - 1) as f64;
    let uniform = is_uniform(f_hz, df);
    let q: [&[f64]; K] = std::array::from_fn(|k| &qs[k][..]);
    let per_tau: Vec<[f64; K]> = tau_s
        .par_iter()
        .map(|&tau| {
            let s4 = if uniform {
                sum_sin4_uniform(q, f_hz[0], df, tau)
            } else {
                std::array::from_fn(|k| {
                    q[k].iter()
                        .zip(f_hz)
                        .map(|(qm, &f)| {
                            let s = (PI * f * tau).sin();
                            qm * s * s * s * s
                        })
                        .sum()
                })
            };
            s4.map(|v| 2.0 * v / (PI * tau * PI * tau))
        })
        .collect();
    Ok(std::array::from_fn(|k| {
        per_tau.iter().map(|v| v[k]).collect()
    }))
}

fn is_uniform(f_hz: &[f64], df: f64) -> bool {
    let n = f_hz.len();
    f_hz.iter()
        .enumerate()
        .all(|(i, &f)| (f - (f_hz[0] + i as f64 * df)).abs() <= 1e-9 * f_hz[n - 1])
}

/// Validates a grid and returns `q_m = w_m G_m Δf_m / f_m²` (trapezoid weights; the kernel
/// is 0 at f = 0).
fn grid_weights(f_hz: &[f64], psd: &[f64]) -> Result<Vec<f64>> {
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
    let n = f_hz.len();
    let df = (f_hz[n - 1] - f_hz[0]) / (n - 1) as f64;
    let uniform = is_uniform(f_hz, df);
    // q_m = w_m G_m Δf_m / f_m² (the kernel is 0 at f = 0).
    Ok((0..n)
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
        .collect())
}

/// Points of the grid summed per block of [`sum_sin4_uniform`] and [`avar_uniform`]: one
/// `sin_cos` a block and τ resynchronises the rotation (its drift over a block is ~1e-13
/// relative).
const BLOCK: usize = 1024;

/// Interleaved rotations per block (see [`block_sum`]).
const LANES: usize = 4;

/// `Σ_j q_j[k] sin⁴(θ(m0 + j) + φ0)` over one block, for each of the `K` weights of each point:
/// the phase starts at `π(f0 + m0·df)τ` (`start`, its sine and cosine) and advances by θ (`one`)
/// from point to point.
///
/// The block runs as [`LANES`] interleaved recurrences (point `j` in lane `j mod LANES`, each
/// lane rotating by `LANES·θ`, `step`), so that the processor overlaps them instead of waiting
/// on one chain of dependent multiply-adds; the `K` weights share the rotation.
#[inline]
fn block_sum<const K: usize>(
    q: &[[f64; K]],
    start: (f64, f64),
    one: (f64, f64),
    step: (f64, f64),
) -> [f64; K] {
    let (s1, c1) = one;
    let (rs, rc) = step;
    let end = q.len();
    let mut s = [0.0; LANES];
    let mut c = [0.0; LANES];
    (s[0], c[0]) = start;
    for l in 1..LANES {
        s[l] = s[l - 1] * c1 + c[l - 1] * s1;
        c[l] = c[l - 1] * c1 - s[l - 1] * s1;
    }
    let mut acc = [[0.0; LANES]; K];
    let mut m = 0;
    while m + LANES <= end {
        for l in 0..LANES {
            let s2 = s[l] * s[l];
            let s4 = s2 * s2;
            for k in 0..K {
                acc[k][l] += q[m + l][k] * s4;
            }
            let s_next = s[l] * rc + c[l] * rs;
            c[l] = c[l] * rc - s[l] * rs;
            s[l] = s_next;
        }
        m += LANES;
    }
    for l in 0..end - m {
        let s2 = s[l] * s[l];
        for k in 0..K {
            acc[k][l] += q[m + l][k] * s2 * s2;
        }
    }
    std::array::from_fn(|k| acc[k].iter().sum::<f64>())
}

/// `Σ_m q_m sin⁴(π(f0 + m·df)τ)` for each of the `K` weight arrays, block by block
/// ([`block_sum`]).
fn sum_sin4_uniform<const K: usize>(q: [&[f64]; K], f0: f64, df: f64, tau: f64) -> [f64; K] {
    let theta = PI * df * tau;
    let one = theta.sin_cos();
    let step = (LANES as f64 * theta).sin_cos();
    let n = q.first().map_or(0, |v| v.len());
    let mut total = [0.0; K];
    let mut buf = vec![[0.0; K]; BLOCK.min(n)];
    let mut b0 = 0;
    while b0 < n {
        let end = (b0 + BLOCK).min(n);
        let block = &mut buf[..end - b0];
        for (j, p) in block.iter_mut().enumerate() {
            *p = std::array::from_fn(|k| q[k][b0 + j]);
        }
        let start = (PI * (f0 + b0 as f64 * df) * tau).sin_cos();
        let part = block_sum(block, start, one, step);
        for k in 0..K {
            total[k] += part[k];
        }
        b0 = end;
    }
    total
}

/// Allan variances `σ²(τ) = 2/(πτ)² Σ_m q_m sin⁴(π·m·df·τ)` of `K` weight sequences on the
/// uniform grid `f_m = m·df`, `m = 0..n`, with the weights made block by block by `fill`
/// (`fill(m0, out)` writes the `K` weights of the points `m0..m0 + out.len()`), so that no
/// full-length array of weights exists and each block's weights, made once, serve every τ.
///
/// The sums are those of [`adev_from_grid`]'s uniform rule, to the bit: the same blocks, the
/// same recurrence, and the blocks' partial sums added in order (whatever the threads), so
/// the result does not depend on how the work was split. Blocks run in parallel.
///
/// # Errors
/// [`Error::InvalidParameter`] for a weight that is not finite and `≥ 0` (named as the PSD
/// point it came from, 1-based from f = 0), or a τ that is not finite and > 0.
pub(crate) fn avar_uniform<const K: usize>(
    n: usize,
    df: f64,
    tau_s: &[f64],
    fill: impl Fn(usize, &mut [[f64; K]]) + Sync,
) -> Result<[Vec<f64>; K]> {
    check_taus(tau_s)?;
    let rotations: Vec<((f64, f64), (f64, f64))> = tau_s
        .iter()
        .map(|&tau| {
            let theta = PI * df * tau;
            (theta.sin_cos(), (LANES as f64 * theta).sin_cos())
        })
        .collect();
    let blocks = n.div_ceil(BLOCK);
    // Each block's partial sums for every τ; added in block order below.
    let parts: Vec<Vec<[f64; K]>> = (0..blocks)
        .into_par_iter()
        .map(|b| {
            let b0 = b * BLOCK;
            let end = (b0 + BLOCK).min(n);
            let mut q = [[0.0; K]; BLOCK];
            let q = &mut q[..end - b0];
            fill(b0, q);
            for (j, p) in q.iter().enumerate() {
                if let Some(v) = p.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
                    return Err(Error::invalid(
                        "psd",
                        format!("point {}: must be finite and >= 0, got {v}", b0 + j + 1),
                    ));
                }
            }
            Ok(tau_s
                .iter()
                .zip(&rotations)
                .map(|(&tau, &(one, step))| {
                    let start = (PI * (b0 as f64 * df) * tau).sin_cos();
                    block_sum(q, start, one, step)
                })
                .collect())
        })
        .collect::<Result<_>>()?;
    Ok(std::array::from_fn(|k| {
        tau_s
            .iter()
            .enumerate()
            .map(|(i, &tau)| {
                let mut total = 0.0;
                for p in &parts {
                    total += p[i][k];
                }
                2.0 * total / (PI * tau * PI * tau)
            })
            .collect()
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The block-by-block sums with weights made on the fly are the grid rule's to the bit
    /// (the same blocks, recurrence and order of addition), for several weights at once, a
    /// grid that ends inside a block and τ up to half the record; against the closed form of
    /// white noise on samples, `σ²/m`: the grid rule with the sampled kernel's factor on a
    /// grid from 0 to fs/2 is exact for it (measured within 2e-14), so 1e-12 allows the
    /// rounding of sums over 5000 points and no more. A negative weight is refused by point.
    #[test]
    fn block_sums_are_the_grid_rule() {
        let n = 5 * BLOCK + 37;
        let fs = 1.0;
        let df = 0.5 * fs / (n - 1) as f64;
        let f: Vec<f64> = (0..n).map(|m| m as f64 * df).collect();
        let psd_a: Vec<f64> = f.iter().map(|&f| 2e-10 * (1.0 + 3.0 * f)).collect();
        let psd_b: Vec<f64> = f
            .iter()
            .map(|&f| 1e-12 / (1.0 + (f / 0.01).powi(2)))
            .collect();
        let taus = [1.0, 3.7, 40.0, 1000.0, 0.5 / df / 2.0];
        let weights = |p: &[f64]| grid_weights(&f, p).unwrap();
        let (qa, qb) = (weights(&psd_a), weights(&psd_b));
        let [a, b] = avar_uniform(n, df, &taus, |m0, out| {
            for (j, q) in out.iter_mut().enumerate() {
                *q = [qa[m0 + j], qb[m0 + j]];
            }
        })
        .unwrap();
        let [ga, gb] = avar_from_grids(&f, [&psd_a, &psd_b], &taus).unwrap();
        for i in 0..taus.len() {
            assert_eq!(a[i].to_bits(), ga[i].to_bits(), "a, tau {}", taus[i]);
            assert_eq!(b[i].to_bits(), gb[i].to_bits(), "b, tau {}", taus[i]);
        }
        // White noise of PSD S on samples at fs: σ²(τ) = S·fs/2 / m, m = τ·fs.
        let s = 2e-10;
        let samples = Sampling::Samples { sample_rate_hz: fs };
        let [w] = avar_uniform(n, df, &[1.0, 10.0, 100.0], |m0, out| {
            for (j, q) in out.iter_mut().enumerate() {
                let m = m0 + j;
                let w = if m + 1 == n { 0.5 * df } else { df };
                let fm = m as f64 * df;
                q[0] = if m == 0 {
                    0.0
                } else {
                    w * s * samples.factor(fm) / (fm * fm)
                };
            }
        })
        .unwrap();
        for (v, m) in w.iter().zip([1.0, 10.0, 100.0]) {
            let want = s * fs / 2.0 / m;
            assert!(
                (v / want - 1.0).abs() < 1e-12,
                "m = {m}: {v:e} against {want:e}"
            );
        }
        let e = avar_uniform(n, df, &[1.0], |m0, out: &mut [[f64; 1]]| {
            for (j, q) in out.iter_mut().enumerate() {
                q[0] = if m0 + j == 2000 { -1.0 } else { 1.0 };
            }
        })
        .unwrap_err()
        .to_string();
        assert!(e.contains("point 2001") && e.contains("psd"), "{e}");
    }
}
