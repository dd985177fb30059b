//! The unit structure function of the angular-velocity error over a finite record,
//!
//! ```text
//! D(τ) = ½·Var Ω(τ) = ∫ g(f)·(1 − cos 2πfτ) df,   g = G_n/(4π²f²),
//! ```
//!
//! at the record's N lags τ = n/fs, n = 0 … N−1, by a Filon-type rule in two parts split at
//! `F = (J − ½)δ` on a line grid `δ = fs/M`, `M ≥ 2N` a power of two, [`LOW_BINS`] = J:
//!
//! * **Grid, f ≥ F.** On every bin `[f_j − δ/2, f_j + δ/2]` g is replaced by the line with
//!   its exact moments `m0 = ∫g`, `m1 = ∫g·(f − f_j)` (closed-form bin integrals of the
//!   model, [`BandLimitedModel::uniform_bins`] with p = −2 and −1), and the oscillating
//!   factor is integrated exactly:
//!   `∫_bin g cos 2πfτ ≈ m0·sinc x·cos θ_j − m1·A₁(τ)·sin θ_j`, `x = πδτ`, `θ_j = 2πf_jτ`,
//!   `A₁ = 6(sin x − x cos x)/(δx²)`. Both sums over j are one inverse real FFT of length M
//!   (`Σ m0 cos θ` and `Σ m1 sin θ` are the even and odd parts of its output in n).
//!   The rule's error is the curvature of g over a bin, `∝ (πδτ)²·(δ/f)²·γ²/720`, largest at
//!   the split (`f/δ = J`).
//! * **Low region, f < F** (the steep part of a red spectrum and its band edge at 1/T, where
//!   a line through a bin would not do): Gauss–Legendre nodes (8 per panel, panels of at
//!   most 1/T, doubling from the band edge), `D_low(τ) = Σ_l W_l·2 sin²(πf_lτ)`, plus
//!   `τ²/2·∫₀^ε G` for a band that reaches f = 0. `D_low/τ²` is smooth and band-limited in τ
//!   (its highest frequency is F), so it is evaluated exactly at degree-[`CHEB_DEGREE`]
//!   Chebyshev points on pieces of half a cycle of F and interpolated: N·16 operations
//!   instead of N per node.
//!
//! Against a reference quadrature of D (16-point Gauss–Legendre panels of 1/(16τ), graded at
//! the band edge) the rule is within 5e-9 relative at every lag for the paper's LF and HF
//! models and 1.4e-8 for power laws of exponent 0, −0.5, −1, −2 and −3 on a 2000-sample
//! record (test `structure_matches_the_reference_quadrature`); the line-grid midpoint rule
//! it replaces (M ≥ 16N) was within 1.8e-3 (LF) and 3.3e-3 (HF), its error largest at lags
//! near 0.6 N.

use std::f64::consts::PI;

use realfft::num_complex::Complex;

use crate::psd::{BandLimitedModel, Psd};
use crate::record::Record;

/// Grid bins below the split `F = (LOW_BINS − ½)δ` go to the low region.
const LOW_BINS: usize = 32;

/// Degree of the Chebyshev interpolant of the low region on each piece of half a cycle.
const CHEB_DEGREE: usize = 16;

/// Gauss–Legendre points per low-region panel.
const LOW_POINTS: usize = 8;

/// Unit structure function `D(τ)`, τ = 0 … N−1 samples, for the PSD divided by `scale`
/// (see the module docs).
pub(crate) fn structure_function(band: &BandLimitedModel, record: &Record, scale: f64) -> Vec<f64> {
    let n = record.samples() as usize;
    let fs = record.sample_rate_hz();
    let m = (2 * n).next_power_of_two().max(4);
    let delta = fs / m as f64;
    let half = m / 2;
    let f_nyq = record.nyquist_hz();
    let j0 = LOW_BINS.min(half + 1);
    let f_split = ((j0 as f64 - 0.5) * delta).min(f_nyq);
    let norm = 1.0 / (scale * 4.0 * PI * PI);
    let mut d = grid_part(band, n, m, delta, j0, f_split, norm);
    low_part(band, record, f_split, norm, &mut d);
    d[0] = 0.0;
    d.iter_mut().for_each(|v| *v = v.max(0.0));
    d
}

/// `Σ_j ∫_bin g(1 − cos 2πfτ)` over the grid bins j ≥ j0, for n < N.
fn grid_part(
    band: &BandLimitedModel,
    n: usize,
    m: usize,
    delta: f64,
    j0: usize,
    f_split: f64,
    norm: f64,
) -> Vec<f64> {
    let half = m / 2;
    let f_nyq = half as f64 * delta;
    if j0 > half {
        return vec![0.0; n];
    }
    let (b2, b1) = rayon::join(
        || band.uniform_bins(delta, half, -2, f_split, f_nyq),
        || band.uniform_bins(delta, half, -1, f_split, f_nyq),
    );
    // X_k = (m0 − i·m1)/2, so that the inverse real FFT is x_n = Σ m0 cos θ + m1 sin θ and
    // x_{M−n} = Σ m0 cos θ − m1 sin θ. The half bin at fs/2 has sin θ = 0 for every n.
    let mut total = 0.0;
    let mut spec = vec![Complex::new(0.0, 0.0); half + 1];
    for k in j0..=half {
        let m0 = b2[k] * norm;
        total += m0;
        spec[k] = if k == half {
            Complex::new(m0, 0.0)
        } else {
            let m1 = (b1[k] - k as f64 * delta * b2[k]) * norm;
            Complex::new(0.5 * m0, -0.5 * m1)
        };
    }
    drop((b1, b2));
    let inv = crate::fft::inverse(m);
    let mut x = inv.make_output_vec();
    inv.process(&mut spec, &mut x)
        .expect("buffer sizes from the plan");
    // e^{ix}, x = πk/M = πδτ.
    let step = PI / m as f64;
    super::windowed::phasors(n, step)
        .iter()
        .enumerate()
        .map(|(k, z)| {
            let (c_sum, s_sum) = if k == 0 {
                (x[0], 0.0)
            } else {
                (0.5 * (x[k] + x[m - k]), 0.5 * (x[k] - x[m - k]))
            };
            let (a0, a1) = filon_factors(k as f64 * step, z.im, z.re, delta);
            total - (a0 * c_sum - a1 * s_sum)
        })
        .collect()
}

/// `(sinc x, 6(sin x − x cos x)/(δx²))` from `sin x`, `cos x`, with their series below 0.1.
fn filon_factors(x: f64, sin_x: f64, cos_x: f64, delta: f64) -> (f64, f64) {
    if x < 0.1 {
        let x2 = x * x;
        (
            1.0 - x2 / 6.0 * (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0 * (1.0 - x2 / 72.0))),
            2.0 * x / delta * (1.0 - x2 / 10.0 * (1.0 - x2 / 28.0 * (1.0 - x2 / 54.0))),
        )
    } else {
        (sin_x / x, 6.0 / (delta * x * x) * (sin_x - x * cos_x))
    }
}

/// Adds the low region `[lowest, f_split]` (module docs) to `d`.
fn low_part(band: &BandLimitedModel, record: &Record, f_split: f64, norm: f64, d: &mut [f64]) {
    let n = d.len();
    let fs = record.sample_rate_hz();
    let df = record.resolution_hz();
    let t_max = (n as f64 - 1.0) / fs;
    let (gx, gw) = crate::quad::gauss_legendre_rule(LOW_POINTS);
    // Nodes (f, W): D_low(τ) = τ²·tau2 + Σ W·2 sin²(πfτ).
    let mut nodes: Vec<(f64, f64)> = Vec::new();
    let mut tau2 = 0.0;
    for t in &band.terms {
        let (lo, hi) = (t.lo_hz, t.hi_hz.min(f_split));
        if hi <= lo {
            continue;
        }
        let mut a = lo;
        if lo == 0.0 {
            // [0, ε]: 1 − cos 2πfτ = 2π²f²τ² to a relative 1e-15 at τ ≤ T, so the piece is
            // τ²/2·∫₀^ε G, with ∫₀^ε G = G(ε)·ε/(1 + s) for the local log slope s (exact for a
            // power law; an integrable term has s > −1).
            let eps = (1e-8 / t_max.max(1.0 / fs)).min(hi);
            let (g1, g2) = (t.psd(eps), t.psd(0.5 * eps));
            if g1 > 0.0 && g2 > 0.0 {
                let s = (g1 / g2).log2();
                tau2 += 0.5 * g1 * eps / (1.0 + s) * 4.0 * PI * PI * norm;
            }
            a = eps;
        }
        while a < hi {
            let b = (2.0 * a).min(a + df).min(hi);
            let (c, h) = (0.5 * (a + b), 0.5 * (b - a));
            for (xi, wi) in gx.iter().zip(&gw) {
                let f = c + h * xi;
                let v = t.psd(f);
                if v != 0.0 {
                    nodes.push((f, wi * h * v * norm / (f * f)));
                }
            }
            a = b;
        }
    }
    if nodes.is_empty() && tau2 == 0.0 {
        return;
    }
    // D_low(τ)/τ² at τ > 0.
    let over_tau2 = |tau: f64| -> f64 {
        tau2 + nodes
            .iter()
            .map(|&(f, w)| {
                let s = (PI * f * tau).sin();
                w * 2.0 * s * s
            })
            .sum::<f64>()
            / (tau * tau)
    };
    let f_top = nodes.iter().fold(0.0f64, |a, nd| a.max(nd.0));
    let pieces = ((2.0 * f_top * t_max).ceil() as usize).clamp(1, n);
    let p = CHEB_DEGREE;
    let cheb_x: Vec<f64> = (0..=p)
        .map(|i| (PI * (i as f64 + 0.5) / (p + 1) as f64).cos())
        .collect();
    // c_k = (2/(p+1))·Σ_i y_i·cos(πk(i + ½)/(p + 1)): the same matrix for every piece.
    let dct: Vec<Vec<f64>> = (0..=p)
        .map(|k| {
            (0..=p)
                .map(|i| (PI * k as f64 * (i as f64 + 0.5) / (p + 1) as f64).cos())
                .collect()
        })
        .collect();
    let mut coef = vec![0.0; p + 1];
    let mut start = 1usize;
    for c in 0..pieces {
        let tb = t_max * (c + 1) as f64 / pieces as f64;
        // Lags start..end (τ = k/fs) fall in this piece.
        let end = if c + 1 == pieces {
            n
        } else {
            ((tb * fs).floor() as usize + 1).min(n)
        };
        if end <= start {
            continue;
        }
        // The piece [ta, tb] holds these lags (to rounding at its upper edge).
        let ta = t_max * c as f64 / pieces as f64;
        let (mid, hw) = (0.5 * (ta + tb), 0.5 * (tb - ta));
        let y: Vec<f64> = cheb_x.iter().map(|&u| over_tau2(mid + hw * u)).collect();
        for (ck, row) in coef.iter_mut().zip(&dct) {
            *ck = row.iter().zip(&y).map(|(a, b)| a * b).sum::<f64>() * 2.0 / (p + 1) as f64;
        }
        coef[0] *= 0.5;
        clenshaw_add(&coef, start, end, fs, mid, hw, d);
        start = end;
    }
}

/// `d[k] += τ²·Σ c_j T_j((τ − mid)/hw)`, τ = k/fs, k in `start..end`, four lags at a time
/// (independent Clenshaw recurrences, which the compiler vectorises).
fn clenshaw_add(coef: &[f64], start: usize, end: usize, fs: f64, mid: f64, hw: f64, d: &mut [f64]) {
    const W: usize = 4;
    let mut k = start;
    while k < end {
        let mut u = [0.0; W];
        let mut tau = [0.0; W];
        let lanes = (end - k).min(W);
        for l in 0..W {
            tau[l] = (k + l.min(lanes - 1)) as f64 / fs;
            u[l] = (tau[l] - mid) / hw;
        }
        let (mut b1, mut b2) = ([0.0; W], [0.0; W]);
        for &cj in coef.iter().skip(1).rev() {
            for l in 0..W {
                let b0 = cj + 2.0 * u[l] * b1[l] - b2[l];
                b2[l] = b1[l];
                b1[l] = b0;
            }
        }
        for l in 0..lanes {
            let v = coef[0] + u[l] * b1[l] - b2[l];
            d[k + l] += v * tau[l] * tau[l];
        }
        k += lanes;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::psd::{PowerLaw, Shape, Term};
    use crate::AccelerometerModel;

    /// D(τ) by 16-point Gauss–Legendre panels of width ≤ 1/(16τ), growing by 2 % from the
    /// band edge (the integrand is smooth on each): an independent quadrature of the defining
    /// integral, accurate to ~1e-12 here.
    fn reference(band: &BandLimitedModel, tau: f64) -> f64 {
        let mut total = 0.0;
        for t in &band.terms {
            let (lo, hi) = (t.lo_hz, t.hi_hz);
            if hi <= lo {
                continue;
            }
            let g = |f: f64| {
                let s = (PI * f * tau).sin();
                t.psd(f) * 2.0 * s * s / (4.0 * PI * PI * f * f)
            };
            let w0 = 1.0 / (16.0 * tau);
            let mut a = lo;
            if lo == 0.0 {
                a = 1e-14 * hi;
                let (g1, g2) = (t.psd(a), t.psd(0.5 * a));
                total += 0.5 * tau * tau * g1 * a / (1.0 + (g1 / g2).log2());
            }
            while a < hi {
                let b = (a * 1.02).min(a + w0).max(a + w0.min(a * 0.02)).min(hi);
                total += crate::quad::gauss_legendre(&g, a, b);
                a = b;
            }
        }
        total
    }

    fn power_law(exponent: f64) -> AccelerometerModel {
        let pl = PowerLaw::new(1e-8, exponent).unwrap();
        AccelerometerModel::new("pl", vec![Term::new(Shape::PowerLaw(pl))]).unwrap()
    }

    /// Within 1e-7 of the reference at 24 log-spaced lags (measured worst 1.4e-8, for the 1/f
    /// law; 5e-9 for LF, 1.2e-9 for HF; the margin covers the reference's own error and
    /// rounding). The old midpoint rule fails this (1.8e-3 for LF, 3.3e-3 for HF).
    #[test]
    fn structure_matches_the_reference_quadrature() {
        let mut cases: Vec<(String, AccelerometerModel, Record)> = ["lf", "hf"]
            .iter()
            .map(|name| {
                let m = crate::input::load_model(name.as_ref()).unwrap();
                let r = m.record().unwrap();
                (name.to_string(), m, r)
            })
            .collect();
        let short = Record::new(1.0, 2000.0).unwrap();
        for a in [0.0, -0.5, -1.0, -2.0, -3.0] {
            cases.push((format!("f^{a}"), power_law(a), short));
        }
        for (name, model, record) in cases {
            let band = model.band_limited(&record).unwrap();
            let n = record.samples() as usize;
            let fs = record.sample_rate_hz();
            let d = structure_function(&band, &record, 1.0);
            assert_eq!(d.len(), n);
            assert!(d[0] == 0.0, "D(0) = {}", d[0]);
            for i in 0..24 {
                let lag = ((n as f64 - 1.0).powf(i as f64 / 23.0)).round() as usize;
                let r = reference(&band, lag as f64 / fs);
                let rel = (d[lag] - r) / r;
                assert!(
                    rel.abs() < 1e-7,
                    "{name} lag {lag}: {} vs {r} ({rel:e})",
                    d[lag]
                );
            }
        }
    }

    /// White noise G on [0, fs/2], fs = 1: with `∫_{½}^∞ cos(2πnf)/f² df` by parts and
    /// `π/2 − Si(πn) = (−1)ⁿ/(πn)·S(πn)`, `S(x) = 1 − 2/x² + 24/x⁴ − 720/x⁶ + …` (sin πn = 0),
    /// `Var Ω(n) = G·[n/2 − (1 − (−1)ⁿ + (−1)ⁿ·S(πn))/π²]` and D = Var/2. The series is
    /// truncated after x⁻⁸ (next term 9!·x⁻¹⁰, below 1e-14 for n ≥ 40).
    #[test]
    fn white_noise_structure_is_the_closed_form() {
        let g = 1e-8;
        let model = power_law(0.0);
        let record = Record::new(1.0, 4000.0).unwrap();
        let band = model.band_limited(&record).unwrap();
        let d = structure_function(&band, &record, 1.0);
        for n in [40usize, 41, 100, 1001, 3999] {
            let x = PI * n as f64;
            let x2 = 1.0 / (x * x);
            let s = 1.0 - x2 * (2.0 - x2 * (24.0 - x2 * (720.0 - x2 * 40320.0)));
            let sign = if n % 2 == 0 { 1.0 } else { -1.0 };
            let var = g * (n as f64 / 2.0 - (1.0 - sign + sign * s) / (PI * PI));
            let want = 0.5 * var;
            assert!(
                ((d[n] - want) / want).abs() < 2e-8,
                "n={n}: {} vs {want}",
                d[n]
            );
        }
    }
}
