//! Overlapping Allan deviation of a sampled rate series.
//!
//! For rate samples `y_0 … y_{M−1}` at `fs`, the phase is `x_0 = 0`,
//! `x_{i+1} = x_i + (y_i − ȳ)/fs` (subtracting the mean first keeps the cumulative sum
//! well-conditioned and does not change the result), and for `τ = m/fs` (NIST SP 1065 Eq. 14)
//!
//! ```text
//! σ²(τ) = Σ_{i=0}^{M−2m} (x_{i+2m} − 2x_{i+m} + x_i)² / (2 (M − 2m + 1) τ²)
//! ```
//!
//! O(M) per τ, all τ in one blocked pass over the phase; blocks run in parallel (rayon).

use rayon::prelude::*;

use super::AllanDeviation;
use crate::error::{Error, Result};

/// The default averaging times of a record of `samples` samples at `fs_hz` (`gfins adev`, the
/// Python `gfins.adev`): octaves `m/fs`, m = 1, 2, 4, … up to a quarter of the record (at
/// least one).
pub fn octave_taus(samples: usize, fs_hz: f64) -> Vec<f64> {
    let mut t = Vec::new();
    let mut m = 1usize;
    while m <= (samples / 4).max(1) {
        t.push(m as f64 / fs_hz);
        m *= 2;
    }
    t
}

/// Overlapping Allan deviation of `y` (a rate sampled at `fs_hz`) at the averaging times
/// `tau_s`, each rounded to the nearest multiple `m/fs` (the τ actually used is returned).
///
/// # Errors
/// [`Error::InvalidParameter`] for `fs_hz` not finite and > 0, fewer than 2 samples, a
/// non-finite sample (naming its 1-based index), or a τ outside `[1/fs, M/(2 fs)]`.
pub fn overlapping_adev(y: &[f64], fs_hz: f64, tau_s: &[f64]) -> Result<AllanDeviation> {
    if !(fs_hz.is_finite() && fs_hz > 0.0) {
        return Err(Error::invalid(
            "sample_rate_hz",
            format!(
                "must be finite and > 0 Hz, got {}",
                crate::error::num(fs_hz)
            ),
        ));
    }
    let n = y.len();
    if n < 2 {
        return Err(Error::invalid(
            "data",
            format!("need at least 2 samples, got {n}"),
        ));
    }
    if let Some(i) = y.iter().position(|v| !v.is_finite()) {
        return Err(Error::invalid(
            "data",
            format!("sample {} is not a finite number ({})", i + 1, y[i]),
        ));
    }
    let max_m = n / 2;
    let mut ms = Vec::with_capacity(tau_s.len());
    for &t in tau_s {
        let m = (t * fs_hz).round();
        if !(t.is_finite() && m >= 1.0 && m <= max_m as f64) {
            return Err(Error::invalid(
                "tau_s",
                format!(
                    "tau {t} s is outside what the record supports: [1/fs, N/(2 fs)] = [{}, {}] s",
                    1.0 / fs_hz,
                    max_m as f64 / fs_hz
                ),
            ));
        }
        ms.push(m as usize);
    }
    // Data of extreme magnitude (beyond 1e±100) are scaled to unit size first, so that the
    // squared differences neither overflow nor underflow: σ(k·y) = k·σ(y), exactly for a power
    // of two. Ordinary data are used as they are (bit for bit the unscaled result).
    let (y, scale) = crate::stats::rescaled(y)?;
    let y = &y[..];
    let phase = phase_from_rate(y, fs_hz);
    let sums = second_difference_sums(&phase, &ms);
    let adev: Vec<f64> = ms
        .iter()
        .zip(&sums)
        .map(|(&m, &s)| {
            let tau = m as f64 / fs_hz;
            scale * (s / (2.0 * (phase.len() - 2 * m) as f64 * tau * tau)).sqrt()
        })
        .collect();
    if let Some(i) = adev.iter().position(|v| !v.is_finite()) {
        return Err(Error::invalid(
            "sample_rate_hz",
            format!(
                "the Allan deviation at tau {} s is not finite with fs = {} Hz: the phase \
                 (rate / fs) leaves f64's range",
                crate::error::num(ms[i] as f64 / fs_hz),
                crate::error::num(fs_hz)
            ),
        ));
    }
    Ok(AllanDeviation {
        tau_s: ms.iter().map(|&m| m as f64 / fs_hz).collect(),
        adev,
    })
}

/// Number of phase points per cache block: 8192 × 8 B = 64 KiB, so the block and the
/// windows it is differenced against stay in L2 for every small lag.
const BLOCK: usize = 8192;

/// `S_m = Σ_{i=0}^{N−2m−1} (x_{i+2m} − 2x_{i+m} + x_i)²` for every lag `m`, in one pass over
/// cache-sized blocks of `i` (blocks run in parallel; each computes all lags, so the data
/// are streamed from memory about once per large lag instead of three times per lag).
fn second_difference_sums(x: &[f64], ms: &[usize]) -> Vec<f64> {
    let n = x.len();
    let blocks = n.div_ceil(BLOCK);
    (0..blocks)
        .into_par_iter()
        .map(|b| {
            let i0 = b * BLOCK;
            ms.iter()
                .map(|&m| {
                    let terms = n - 2 * m;
                    if i0 >= terms {
                        return 0.0;
                    }
                    let len = BLOCK.min(terms - i0);
                    sum_sq_second_diff(
                        &x[i0..i0 + len],
                        &x[i0 + m..i0 + m + len],
                        &x[i0 + 2 * m..i0 + 2 * m + len],
                    )
                })
                .collect::<Vec<f64>>()
        })
        .reduce(
            || vec![0.0; ms.len()],
            |mut a, b| {
                a.iter_mut().zip(&b).for_each(|(x, y)| *x += y);
                a
            },
        )
}

/// `Σ (c − 2b + a)²`, with AVX2 where the processor has it (detected at run time; the same
/// code, compiled for wider vectors).
fn sum_sq_second_diff(a: &[f64], b: &[f64], c: &[f64]) -> f64 {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the feature was detected on this processor.
            return unsafe { sum_sq_second_diff_avx2(a, b, c) };
        }
    }
    sum_sq_second_diff_generic(a, b, c)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn sum_sq_second_diff_avx2(a: &[f64], b: &[f64], c: &[f64]) -> f64 {
    sum_sq_second_diff_generic(a, b, c)
}

/// `Σ (c − 2b + a)²` with eight accumulators so the loop vectorises.
#[inline(always)]
fn sum_sq_second_diff_generic(a: &[f64], b: &[f64], c: &[f64]) -> f64 {
    const W: usize = 8;
    let mut acc = [0.0f64; W];
    let (ca, cb, cc) = (a.chunks_exact(W), b.chunks_exact(W), c.chunks_exact(W));
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .zip(cc.remainder())
        .map(|((x, y), z)| {
            let d = z - 2.0 * y + x;
            d * d
        })
        .sum();
    for ((x, y), z) in ca.zip(cb).zip(cc) {
        let x: &[f64; W] = x.try_into().expect("chunks of W");
        let y: &[f64; W] = y.try_into().expect("chunks of W");
        let z: &[f64; W] = z.try_into().expect("chunks of W");
        for l in 0..W {
            let d = z[l] - 2.0 * y[l] + x[l];
            acc[l] += d * d;
        }
    }
    acc.iter().sum::<f64>() + tail
}

/// Phase `x` (length M + 1, `x_0 = 0`) of a rate series, mean removed.
pub fn phase_from_rate(y: &[f64], fs_hz: f64) -> Vec<f64> {
    let mut x = Vec::with_capacity(y.len() + 1);
    phase_into(y, fs_hz, &mut x);
    x
}

/// [`phase_from_rate`] into a reused buffer (compensated summation).
fn phase_into(y: &[f64], fs_hz: f64, x: &mut Vec<f64>) {
    let mean = y.iter().sum::<f64>() / y.len() as f64;
    let dt = 1.0 / fs_hz;
    x.clear();
    x.push(0.0);
    let mut acc = 0.0;
    let mut comp = 0.0; // Kahan compensation
    for v in y {
        let term = (v - mean) * dt - comp;
        let t = acc + term;
        comp = (t - acc) - term;
        acc = t;
        x.push(acc);
    }
}

/// [`phase_into`] with the compensated sums run on four contiguous quarters at once (four
/// independent dependency chains instead of one), each quarter's local phase then offset by
/// the compensated total before it: the same accuracy class (each stored value within an ulp
/// or two of the exact prefix sum, as Kahan's), about 3× faster on the simulator's records.
fn phase_into_chunked(y: &[f64], fs_hz: f64, x: &mut Vec<f64>) {
    const C: usize = 4;
    let n = y.len();
    if n < 64 * C {
        return phase_into(y, fs_hz, x);
    }
    let mean = y.iter().sum::<f64>() / n as f64;
    let dt = 1.0 / fs_hz;
    x.clear();
    x.resize(n + 1, 0.0);
    let q = n / C;
    let starts = [0, q, 2 * q, 3 * q, n];
    // Local compensated prefix sums of the four quarters, interleaved.
    let mut acc = [0.0f64; C];
    let mut comp = [0.0f64; C];
    for k in 0..q {
        for c in 0..C {
            let i = starts[c] + k;
            let term = (y[i] - mean) * dt - comp[c];
            let t = acc[c] + term;
            comp[c] = (t - acc[c]) - term;
            acc[c] = t;
            x[i + 1] = t;
        }
    }
    // The last quarter's remainder.
    let (a3, mut c3) = (&mut acc[C - 1], comp[C - 1]);
    for i in starts[C - 1] + q..n {
        let term = (y[i] - mean) * dt - c3;
        let t = *a3 + term;
        c3 = (t - *a3) - term;
        *a3 = t;
        x[i + 1] = t;
    }
    comp[C - 1] = c3;
    // Offsets: the compensated totals of the earlier quarters (their residuals kept).
    let (mut off, mut off_c) = (0.0f64, 0.0f64);
    for c in 1..C {
        let term = acc[c - 1] - comp[c - 1] - off_c;
        let t = off + term;
        off_c = (t - off) - term;
        off = t;
        let o = off - off_c;
        for v in &mut x[starts[c] + 1..=starts[c + 1]] {
            *v += o;
        }
    }
}

/// Obviously-correct O(M·m) reference (averages of y, then overlapping differences), for
/// tests: `σ² = Σ_i (ȳ_{i+m} − ȳ_i)² / (2(M − 2m + 1))` with `ȳ_i` the mean of
/// `y_i … y_{i+m−1}`.
pub fn overlapping_adev_reference(y: &[f64], m: usize) -> f64 {
    let n = y.len();
    let terms = n + 1 - 2 * m;
    let avg = |i: usize| y[i..i + m].iter().sum::<f64>() / m as f64;
    let s: f64 = (0..terms)
        .map(|i| {
            let d = avg(i + m) - avg(i);
            d * d
        })
        .sum();
    (s / (2.0 * terms as f64)).sqrt()
}

/// Overlapping Allan variances of `y` at integer lags `ms` (each `1 ≤ m ≤ len/2`), computed
/// sequentially — for callers that already run in parallel (the simulator).
pub(crate) fn overlapping_avar_lags(
    y: &[f64],
    fs_hz: f64,
    ms: &[usize],
    phase: &mut Vec<f64>,
) -> Vec<f64> {
    phase_into_chunked(y, fs_hz, phase);
    let n = phase.len();
    ms.iter()
        .map(|&m| {
            let terms = n - 2 * m;
            let s = sum_sq_second_diff(&phase[..terms], &phase[m..m + terms], &phase[2 * m..]);
            let tau = m as f64 / fs_hz;
            s / (2.0 * terms as f64 * tau * tau)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The chunked phase equals the sequential compensated one to rounding (a few ulps of the
    /// phase's scale), on a series with a large mean and a drift, and on a length that leaves
    /// a remainder in the last quarter; below 256 samples it is the sequential one.
    #[test]
    fn chunked_phase_matches_the_sequential_one() {
        let mut rng = crate::synthesis::rng::Stream::new(3, 0);
        for n in [255, 1000, 10_007] {
            let y: Vec<f64> = (0..n)
                .map(|i| 1e3 + 1e-3 * i as f64 + rng.normal())
                .collect();
            let (mut a, mut b) = (Vec::new(), Vec::new());
            phase_into(&y, 10.0, &mut a);
            phase_into_chunked(&y, 10.0, &mut b);
            assert_eq!(a.len(), b.len());
            let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (i, (p, q)) in a.iter().zip(&b).enumerate() {
                assert!(
                    (p - q).abs() <= 4.0 * f64::EPSILON * scale,
                    "{n} {i}: {p} {q}"
                );
            }
        }
    }
}
