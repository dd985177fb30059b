//! The exact expected Hann-windowed periodogram of the leakage over a finite record.
//!
//! The angular-velocity error starts at zero: `Ω(t) = ∫₀ᵗ x`, with unit structure function
//! `D(τ) = ½·Var Ω(τ) = ½∫ G_n(f)·sin²(πfτ)/(πf)² df` and covariance
//! `R(t, s) = D(t) + D(s) − D(|t − s|)`. For Gaussian errors the quadratic term has covariance
//! `gain·R(t, s)²` (Isserlis), so the expected periodogram of a record of N samples with window
//! `w` is `gain·Σ_t Σ_s w_t w_s e^{−iω(t−s)} R(t, s)²`. Expanding the square,
//!
//! ```text
//! (D_t + D_s − D_τ)² = D_t² + D_s² + 2D_tD_s + D_τ² − 2(D_t + D_s)D_τ,   τ = t − s,
//! ```
//!
//! every term is a product of a function of t, of s and of τ, so the double sum is
//! `2Re(B·Ū) + 2|A|²` with `A = F[wD]`, `B = F[wD²]`, `U = F[w]`, plus the transform over τ of
//! `D_τ²·r_ww(τ) − 2D_τ·(r_aw(τ) + r_aw(−τ))`, with `a = wD` and `r` the cross-correlations:
//! three real FFTs of length N (see [`hann_periodogram_of_square`]). O(N log N), exact for the
//! time-varying variance — and as accurate as f64
//! allows, which at high frequency (where the result has fallen by many decades) is not enough:
//! the engine uses it up to the frequency where it meets the local form `4V̄_w·g(f)`.

use std::f64::consts::PI;

use realfft::num_complex::Complex;

/// The Hann window of a record of N samples and the zero-padded FFTs of length 2N used to
/// evaluate windowed double sums without wrap-around.
pub(crate) struct HannFft {
    /// `w_t = sin²(πt/N)`.
    pub window: Vec<f64>,
    /// `Σ w_t²`.
    pub w2: f64,
    size: usize,
    fwd: std::sync::Arc<dyn realfft::RealToComplex<f64>>,
    inv: std::sync::Arc<dyn realfft::ComplexToReal<f64>>,
}

impl HannFft {
    pub(crate) fn new(n: usize) -> Self {
        let window: Vec<f64> = (0..n)
            .map(|t| (PI * t as f64 / n as f64).sin().powi(2))
            .collect();
        let w2 = window.iter().map(|v| v * v).sum();
        let size = 2 * n;
        HannFft {
            window,
            w2,
            size,
            fwd: crate::fft::forward(size),
            inv: crate::fft::inverse(size),
        }
    }

    /// `Σ_t x_t e^{−2πijt/2N}`, j = 0 … N (x zero-padded to 2N).
    pub(crate) fn transform(&self, x: &[f64]) -> Vec<Complex<f64>> {
        let mut buf = vec![0.0; self.size];
        buf[..x.len()].copy_from_slice(x);
        let mut out = self.fwd.make_output_vec();
        self.fwd
            .process(&mut buf, &mut out)
            .expect("buffer sizes from the plan");
        out
    }

    /// Cross-correlation `r(τ) = Σ_s x_{s+τ} y_s` from the transforms, lags stored circularly
    /// (τ mod 2N; no wrap for |τ| < N).
    pub(crate) fn correlate(&self, fx: &[Complex<f64>], fy: &[Complex<f64>]) -> Vec<f64> {
        let mut prod: Vec<Complex<f64>> = fx.iter().zip(fy).map(|(x, y)| x * y.conj()).collect();
        prod[0].im = 0.0;
        let last = prod.len() - 1;
        prod[last].im = 0.0;
        let mut out = self.inv.make_output_vec();
        self.inv
            .process(&mut prod, &mut out)
            .expect("buffer sizes from the plan");
        out.iter_mut().for_each(|v| *v /= self.size as f64);
        out
    }

    /// `f(|τ|)` for τ = −(N−1) … N−1, stored circularly for [`Self::transform`].
    pub(crate) fn even_lags(
        &self,
        f: impl Fn(usize) -> f64,
        also: impl Fn(usize) -> f64,
    ) -> Vec<f64> {
        let n = self.size / 2;
        let mut v = vec![0.0; self.size];
        for tau in 0..n {
            v[tau] = f(tau);
            if tau > 0 {
                v[self.size - tau] = also(tau);
            }
        }
        v
    }
}

/// `Σ_t Σ_s w_t w_s e^{−2πik(t−s)/N} R(t,s)²` for k = 0 … N/2, with the Hann window
/// `w_t = sin²(πt/N)`, as the one-sided PSD `2·P_k/(fs·Σw²)` of a unit-gain quadratic term;
/// and the same periodogram of the unit mean `E[Ωᵀ·Ω] = 2D(t)` (for arrays whose quadratic
/// forms have a trace).
///
/// Only frequencies k/N are wanted, so every transform has length N (a lag sum over
/// `τ ∈ (−N, N)` folds onto τ mod N). The Hann window's own transform has three lines
/// (`U_0 = N/2`, `U_{±1} = −N/4`), and its correlations with any `a_t` are O(N) from running
/// sums of `a_t` and `a_t·e^{2πit/N}` (`w_s = ½ − ½cos 2πs/N`): three real FFTs in all.
pub(crate) fn hann_periodogram_of_square(d: &[f64], fs_hz: f64) -> (Vec<f64>, Vec<f64>) {
    let n = d.len();
    let (cos_t, sin_t) = twiddles(n);
    let window: Vec<f64> = cos_t.iter().map(|c| 0.5 - 0.5 * c).collect();
    let w2: f64 = window.iter().map(|v| v * v).sum();
    let a: Vec<f64> = window.iter().zip(d).map(|(w, v)| w * v).collect();
    let b: Vec<f64> = a.iter().zip(d).map(|(x, v)| x * v).collect();
    let (r_ww, _) = hann_correlations(&window, &cos_t, &sin_t);
    let (r_aw_pos, r_aw_neg) = hann_correlations(&a, &cos_t, &sin_t);
    // F(τ) = D_τ²·r_ww(τ) − 2D_τ·(r_aw(τ) + r_aw(−τ)), even in τ, folded mod N.
    let f = |tau: usize| {
        let dt = d[tau];
        dt * dt * r_ww[tau] - 2.0 * dt * (r_aw_pos[tau] + r_aw_neg[tau])
    };
    let folded: Vec<f64> = (0..n)
        .map(|tau| if tau == 0 { f(0) } else { f(tau) + f(n - tau) })
        .collect();
    let fwd = crate::fft::forward(n);
    let transform = |x: Vec<f64>| {
        let mut buf = x;
        let mut out = fwd.make_output_vec();
        fwd.process(&mut buf, &mut out)
            .expect("buffer sizes from the plan");
        out
    };
    let (fa, fb, ft) = (transform(a), transform(b), transform(folded));
    let norm = 2.0 / (fs_hz * w2);
    let u = |k: usize| match k {
        0 => 0.5 * n as f64,
        1 => -0.25 * n as f64,
        _ => 0.0,
    };
    let fluctuation = (0..=n / 2)
        .map(|k| norm * (2.0 * fb[k].re * u(k) + 2.0 * fa[k].norm_sqr() + ft[k].re))
        .collect();
    let mean = (0..=n / 2).map(|k| norm * 4.0 * fa[k].norm_sqr()).collect();
    (fluctuation, mean)
}

/// `(cos 2πt/N, sin 2πt/N)`, t = 0 … N−1.
fn twiddles(n: usize) -> (Vec<f64>, Vec<f64>) {
    phasors(n, 2.0 * PI / n as f64)
        .into_iter()
        .map(|z| (z.re, z.im))
        .unzip()
}

/// `e^{ik·step}`, k = 0 … n−1, by rotation re-anchored on an exact `sin_cos` every 64 points
/// (rounding grows by ~1 ulp a step between anchors).
pub(crate) fn phasors(n: usize, step: f64) -> Vec<Complex<f64>> {
    let rot = Complex::from_polar(1.0, step);
    let mut z = Complex::new(1.0, 0.0);
    (0..n)
        .map(|k| {
            if k % 64 == 0 {
                let (s, c) = (k as f64 * step).sin_cos();
                z = Complex::new(c, s);
            } else {
                z *= rot;
            }
            z
        })
        .collect()
}

/// Hann-window correlations of `a`: `r(τ) = Σ_s a_{s+τ} w_s` and `r(−τ) = Σ_s a_s w_{s+τ}`,
/// τ = 0 … N−1, with `w_s = ½ − ½cos θs`, θ = 2π/N:
/// `r(τ) = ½·Σ_{t≥τ} a_t − ½·Re[e^{−iθτ}·Σ_{t≥τ} a_t e^{iθt}]` and
/// `r(−τ) = ½·Σ_{s<N−τ} a_s − ½·Re[e^{iθτ}·Σ_{s<N−τ} a_s e^{iθs}]`, the running sums
/// compensated (Neumaier).
fn hann_correlations(a: &[f64], cos_t: &[f64], sin_t: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let n = a.len();
    // prefix[L] = Σ_{s<L} (a_s, a_s cos θs, a_s sin θs).
    let mut prefix = vec![[0.0f64; 3]; n + 1];
    let mut acc = [
        Neumaier::default(),
        Neumaier::default(),
        Neumaier::default(),
    ];
    for t in 0..n {
        acc[0].add(a[t]);
        acc[1].add(a[t] * cos_t[t]);
        acc[2].add(a[t] * sin_t[t]);
        prefix[t + 1] = [acc[0].value(), acc[1].value(), acc[2].value()];
    }
    let total = prefix[n];
    let mut pos = vec![0.0; n];
    let mut neg = vec![0.0; n];
    for tau in 0..n {
        // Suffix from τ: total − prefix[τ]; e^{−iθτ} = (cos θτ, −sin θτ).
        let (c, s) = (cos_t[tau], sin_t[tau]);
        let p = prefix[tau];
        let (s0, sc, ss) = (total[0] - p[0], total[1] - p[1], total[2] - p[2]);
        pos[tau] = 0.5 * s0 - 0.5 * (c * sc + s * ss);
        let q = prefix[n - tau];
        neg[tau] = 0.5 * q[0] - 0.5 * (c * q[1] - s * q[2]);
    }
    (pos, neg)
}

/// Compensated running sum.
#[derive(Default, Clone, Copy)]
pub(crate) struct Neumaier {
    sum: f64,
    comp: f64,
}

impl Neumaier {
    pub(crate) fn add(&mut self, x: f64) {
        let t = self.sum + x;
        if self.sum.abs() >= x.abs() {
            self.comp += (self.sum - t) + x;
        } else {
            self.comp += (x - t) + self.sum;
        }
        self.sum = t;
    }
    pub(crate) fn value(&self) -> f64 {
        self.sum + self.comp
    }
}

/// Half-width, in bins, of the near field of [`expected_hann_spectrum`]: inside it the Hann
/// kernel is integrated as it is; outside, its bin average (the kernel's weight beyond 8 bins
/// is `2/(15π²·8⁵) ≈ 4e-7`, and the average leaves out only its oscillation against a model
/// smooth over a bin).
const NEAR_BINS: usize = 8;

/// Relative size of the second-order smoothing `ΔΔG/6` above which a bin's expected
/// periodogram is integrated in full. Below it the correction is applied as it is; its error
/// is of the fourth order. Against the full integral at every bin with a near field of ±16
/// bins: 7.5e-8 relative at most on the bundled hf and 2.7e-7 on lf.
const EXACT_ABOVE: f64 = 1e-3;

/// The Hann window's normalised spectral kernel at `y = u·T` bins (dimensionless; times T it
/// is `|W(u)|²/∫w²`, of unit integral over u): `2 sin²(πy)/(3π²y²(y²−1)²)`, written with
/// `sinc` about y = 0 and about |y| = 1 (where it is `1/6`) so that it is exact at both.
fn hann_kernel(y: f64) -> f64 {
    let sinc = |x: f64| {
        let p = PI * x;
        if p.abs() < 1e-4 {
            1.0 - p * p / 6.0
        } else {
            p.sin() / p
        }
    };
    let a = y.abs();
    if a < 0.5 {
        let s = sinc(a);
        2.0 * s * s / (3.0 * (a * a - 1.0).powi(2))
    } else {
        // sin²(πy) = sin²(π(|y| − 1)), so sin²(πy)/(y² − 1)² = π²·sinc²(|y| − 1)/(|y| + 1)².
        let s = sinc(a - 1.0);
        2.0 * s * s / (3.0 * a * a * (a + 1.0).powi(2))
    }
}

/// Log-spaced panels (4 per decade) with 8-point Gauss–Legendre each, `0 < a < b`: for the
/// far field's power-law-like integrands (the model times `k̄ ∝ y⁻⁶`), relative error
/// ≲ 1e-7 on a far field that is itself ≲ 1e-4 of the result where it matters.
fn log_panels8(g: &dyn Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    crate::quad::log_panels_with(g, a, b, 4.0, crate::quad::gl8_panel)
}

/// The kernel's average over a period of `sin²(πy)`, for |y| ≥ [`NEAR_BINS`].
fn hann_kernel_mean(y: f64) -> f64 {
    let y2 = y * y;
    1.0 / (3.0 * PI * PI * y2 * (y2 - 1.0).powi(2))
}

/// The expectation of the Hann-windowed periodogram of the whole record (the one-sided
/// `2|Σ w_t x_t e^{−iω_k t}|²/(fs Σw²)` the simulator and a user's measurement average) of a
/// stationary process with one-sided PSD `band`, at the grid bins `freq` (`gn` = `G` at them,
/// `df = 1/T`):
///
/// ```text
/// E_k = ∫₀^{fs/2} G(ν)·[K(f_k − ν) + K(f_k + ν)] dν,   K(u) = T·k(uT),
/// k(y) = 2 sin²(πy) / (3π² y² (y² − 1)²),   ∫k = 1,  ∫y²k = 1/3.
/// ```
///
/// Where `G` is smooth on the scale of a bin `E_k = G_k + G''/(6T²) + …`: the grid's second
/// difference `ΔΔG_k/6` is applied as it is wherever it is below [`EXACT_ABOVE`] of `G_k`.
/// Elsewhere — the lowest [`NEAR_BINS`] bins (where the image `K(f + ν)` and the band's lower
/// edge matter), a bend, a term's band edge, a steep red slope at low bins — and
/// [`NEAR_BINS`] bins either side, the integral is done in full: 8-point Gauss–Legendre on
/// panels of one bin (one period of `sin²(πy)`: relative error ~1e-6) split at the terms' band
/// edges within ±8 bins, the kernel's bin average on log-spaced panels beyond. The top
/// [`NEAR_BINS`] bins below fs/2 keep the second-order form: there the discrete window's
/// kernel folds about fs/2, which the continuous one does not describe.
pub(crate) fn expected_hann_spectrum(
    band: &crate::psd::BandLimitedModel,
    freq: &[f64],
    gn: &[f64],
    df: f64,
) -> Vec<f64> {
    expected_hann_spectra(band, freq, gn, df, &[(band, gn)])
        .pop()
        .unwrap_or_default()
}

/// [`expected_hann_spectrum`] of each part `(band_c, gn_c)` of `band` (its components: the
/// terms of `band` split among them, `gn_c` on the grid), with the bins done in full, the
/// panels and the band edges chosen for the whole `band`: every step is linear in the PSD,
/// so the parts' spectra sum to the whole's to rounding.
pub(crate) fn expected_hann_spectra(
    band: &crate::psd::BandLimitedModel,
    freq: &[f64],
    gn: &[f64],
    df: f64,
    parts: &[(&crate::psd::BandLimitedModel, &[f64])],
) -> Vec<Vec<f64>> {
    let n = gn.len();
    if n < 3 {
        return parts.iter().map(|(_, g)| g.to_vec()).collect();
    }
    let nyquist = freq[n - 1];
    let d2 = |i: usize| second_difference(gn, i);
    // Every term's band edge strictly inside the grid's span.
    let mut edges: Vec<f64> = band
        .terms
        .iter()
        .filter(|b| b.lo_hz < b.hi_hz)
        .flat_map(|b| [b.lo_hz, b.hi_hz])
        .filter(|&e| e > 0.0 && e < nyquist)
        .collect();
    edges.sort_by(f64::total_cmp);
    edges.dedup();
    let mut exact = vec![false; n];
    let mut mark = |c: usize| {
        let lo = c.saturating_sub(NEAR_BINS);
        let hi = (c + NEAR_BINS).min(n - 1);
        exact[lo..=hi].iter_mut().for_each(|v| *v = true);
    };
    mark(0);
    let rough: Vec<usize> = (1..n - 1)
        .filter(|&i| {
            if gn[i] > 0.0 {
                d2(i).abs() / (6.0 * gn[i]) > EXACT_ABOVE
            } else {
                d2(i) != 0.0
            }
        })
        .collect();
    for i in rough {
        mark(i);
    }
    for &e in &edges {
        mark(((e / df).round() as usize).saturating_sub(1).min(n - 1));
    }
    let top = n.saturating_sub(NEAR_BINS);
    let lowest = band.lowest_hz().max(0.0);
    parts
        .iter()
        .map(|&(part, gp)| {
            hann_spectrum_of(part, freq, gp, df, &edges, &exact, top, lowest, nyquist)
        })
        .collect()
}

/// `G_{i−1} − 2G_i + G_{i+1}`.
fn second_difference(gn: &[f64], i: usize) -> f64 {
    gn[i - 1] - 2.0 * gn[i] + gn[i + 1]
}

/// One part's expected Hann periodogram on the whole model's mask `exact` and `edges`
/// ([`expected_hann_spectra`]).
#[allow(clippy::too_many_arguments)]
fn hann_spectrum_of(
    part: &crate::psd::BandLimitedModel,
    freq: &[f64],
    gn: &[f64],
    df: f64,
    edges: &[f64],
    exact: &[bool],
    top: usize,
    lowest: f64,
    nyquist: f64,
) -> Vec<f64> {
    use crate::psd::Psd;
    use rayon::prelude::*;
    let n = gn.len();
    let t = 1.0 / df;
    let d2 = |i: usize| second_difference(gn, i);
    let g = |nu: f64| part.psd(nu);
    // ∫ G·(k̄(f−ν) + k̄(f+ν))·T dν over [a, b] (both > 0 or a = 0), split at the band edges.
    let far = |f: f64, a: f64, b: f64| -> f64 {
        let weight =
            |nu: f64| t * g(nu) * (hann_kernel_mean((f - nu) * t) + hann_kernel_mean((f + nu) * t));
        let mut cuts = vec![a];
        cuts.extend(edges.iter().copied().filter(|&e| e > a && e < b));
        cuts.push(b);
        cuts.windows(2)
            .map(|w| {
                let (lo, hi) = (w[0], w[1]);
                if lo > 0.0 {
                    log_panels8(&weight, lo, hi)
                } else {
                    let first = hi.min(df);
                    crate::quad::gl8_panel(&weight, 0.0, first)
                        + if hi > first {
                            log_panels8(&weight, first, hi)
                        } else {
                            0.0
                        }
                }
            })
            .sum()
    };
    let full = |i: usize| -> f64 {
        let f = freq[i];
        let near_lo = (f - NEAR_BINS as f64 * df).max(0.0);
        let near_hi = (f + NEAR_BINS as f64 * df).min(nyquist);
        let integrand =
            |nu: f64| t * g(nu) * (hann_kernel((f - nu) * t) + hann_kernel((f + nu) * t));
        let mut cuts: Vec<f64> = Vec::with_capacity(2 * NEAR_BINS + 4);
        let mut x = near_lo;
        while x < near_hi {
            cuts.push(x);
            x += df;
        }
        cuts.push(near_hi);
        cuts.extend(
            edges
                .iter()
                .copied()
                .filter(|&e| e > near_lo && e < near_hi),
        );
        cuts.sort_by(f64::total_cmp);
        cuts.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * df);
        let near: f64 = cuts
            .windows(2)
            .map(|w| crate::quad::gl8_panel(&integrand, w[0], w[1]))
            .sum();
        let below = if near_lo > lowest {
            far(f, lowest, near_lo)
        } else {
            0.0
        };
        let above = if near_hi < nyquist {
            far(f, near_hi, nyquist)
        } else {
            0.0
        };
        near + below + above
    };
    (0..n)
        .into_par_iter()
        .map(|i| {
            if exact[i] && i < top {
                full(i)
            } else if i > 0 && i + 1 < n {
                gn[i] + d2(i) / 6.0
            } else {
                gn[i]
            }
        })
        .collect()
}

#[cfg(test)]
mod hann_spectrum_tests {
    use super::*;
    use crate::psd::{AccelerometerModel, PowerLaw, Psd, Shape, Term};
    use crate::record::Record;

    fn grid(r: &Record) -> Vec<f64> {
        let df = r.resolution_hz();
        (1..=r.bins().unwrap()).map(|k| k as f64 * df).collect()
    }

    /// White noise over [0, fs/2]: the kernel and its image integrate to one at every bin,
    /// so the expected periodogram is the PSD itself (to the quadrature's ~1e-6).
    #[test]
    fn white_noise_is_its_own_expected_periodogram() {
        let r = Record::new(10.0, 200.0).unwrap();
        let band = AccelerometerModel::white(1e-3)
            .unwrap()
            .band_limited(&r)
            .unwrap();
        let f = grid(&r);
        let g: Vec<f64> = f.iter().map(|&v| band.psd(v)).collect();
        let e = expected_hann_spectrum(&band, &f, &g, r.resolution_hz());
        for (i, (a, b)) in e.iter().zip(&g).enumerate() {
            assert!((a / b - 1.0).abs() < 1e-6, "bin {}: {a} vs {b}", i + 1);
        }
    }

    /// A bend like the bundled hf model's (f⁻¹ below a corner, f⁻⁴ above, a white floor,
    /// every red term cut at 1/T) against the definition, computed independently: the
    /// discrete Hann window's transform in closed form (Dirichlet kernels), the sampled
    /// process's periodogram expectation `∫G(ν)(|W(f−ν)|² + |W(f+ν)|²)dν/(fs Σw²)` by the
    /// midpoint rule on cells of 1/(64T) whose edges hold the terms' band edges. The bend
    /// moves the bins by up to 64 % (bin 1) and 4 % (above the corner); the two agree to the
    /// midpoint rule's O(h²): 7.6e-5 with cells of 1/(32T), 1.9e-5 with 1/(64T) (bin 1,
    /// beside the 1/T edge; ≤ 2e-6 at the others), asserted at 1e-4.
    #[test]
    fn a_bend_matches_the_discrete_window_expectation() {
        let (fs, t_s) = (10.0, 200.0);
        let r = Record::new(fs, t_s).unwrap();
        let df = 1.0 / t_s;
        let corner = 8.5 * df;
        let hi = 1e-3 * corner.powi(4);
        let lo = hi / corner.powi(3);
        let term = |level: f64, exp: f64, band: (Option<f64>, Option<f64>)| {
            Term::new(Shape::PowerLaw(PowerLaw::new(level, exp).unwrap()))
                .with_band(band.0, band.1)
                .unwrap()
        };
        let model = AccelerometerModel::new(
            "bend",
            vec![
                term(1e-7, 0.0, (None, None)),
                term(hi, -4.0, (Some(corner), None)),
                term(lo, -1.0, (None, Some(corner))),
            ],
        )
        .unwrap();
        let band = model.band_limited(&r).unwrap();
        let f = grid(&r);
        let g: Vec<f64> = f.iter().map(|&v| band.psd(v)).collect();
        let e = expected_hann_spectrum(&band, &f, &g, df);
        let n = (fs * t_s) as usize;
        let w2: f64 = (0..n)
            .map(|t| (PI * t as f64 / n as f64).sin().powi(4))
            .sum();
        // |Σ_t w_t e^{−iθt}|², w_t = ½ − ¼e^{2πit/N} − ¼e^{−2πit/N}.
        let window_power = |nu: f64| {
            let dirichlet = |theta: f64| -> Complex<f64> {
                let half = 0.5 * theta;
                let amp = if half.sin().abs() < 1e-12 {
                    n as f64
                } else {
                    (n as f64 * half).sin() / half.sin()
                };
                Complex::from_polar(amp, -half * (n as f64 - 1.0))
            };
            let theta = 2.0 * PI * nu / fs;
            let step = 2.0 * PI / n as f64;
            (dirichlet(theta) * 0.5
                - dirichlet(theta - step) * 0.25
                - dirichlet(theta + step) * 0.25)
                .norm_sqr()
        };
        let h = df / 64.0;
        let cells = (0.5 * fs / h).round() as usize;
        for k in 1..=60 {
            let fk = k as f64 * df;
            let def: f64 = (0..cells)
                .map(|j| {
                    let nu = (j as f64 + 0.5) * h;
                    band.psd(nu) * (window_power(fk - nu) + window_power(fk + nu))
                })
                .sum::<f64>()
                * h
                / (fs * w2);
            let rel = e[k - 1] / def - 1.0;
            assert!(rel.abs() < 1e-4, "bin {k}: {} vs {def} ({rel:e})", e[k - 1]);
        }
        // The effect being tested is large: bin 1 loses a third, bins above the corner gain.
        assert!(
            e[0] / g[0] < 0.7 && e[9] / g[9] > 1.02,
            "{} {}",
            e[0] / g[0],
            e[9] / g[9]
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The FFT expansion equals the defining O(N²) double sum for any structure function.
    #[test]
    fn fft_expansion_matches_the_double_sum() {
        for n in [17usize, 64, 100] {
            // A positive, growing, wiggly D with D(0) = 0.
            let d: Vec<f64> = (0..n)
                .map(|t| {
                    let x = t as f64;
                    0.3 * x + 0.01 * x * x + 0.5 * (0.7 * x).sin().abs()
                })
                .collect();
            let fs = 2.0;
            let (fast, mean) = hann_periodogram_of_square(&d, fs);
            let w: Vec<f64> = (0..n)
                .map(|t| (PI * t as f64 / n as f64).sin().powi(2))
                .collect();
            let w2: f64 = w.iter().map(|v| v * v).sum();
            for k in 0..=n / 2 {
                let om = 2.0 * PI * k as f64 / n as f64;
                let (mut re, mut m_re, mut m_im) = (0.0, 0.0, 0.0);
                for t in 0..n {
                    m_re += w[t] * 2.0 * d[t] * (om * t as f64).cos();
                    m_im -= w[t] * 2.0 * d[t] * (om * t as f64).sin();
                    for s in 0..n {
                        let r = d[t] + d[s] - d[t.abs_diff(s)];
                        re += w[t] * w[s] * (om * (t as f64 - s as f64)).cos() * r * r;
                    }
                }
                let slow = 2.0 * re / (fs * w2);
                let slow_mean = 2.0 * (m_re * m_re + m_im * m_im) / (fs * w2);
                let scale =
                    2.0 * (0..n).map(|t| w[t] * d[t] * d[t]).sum::<f64>() * w.iter().sum::<f64>();
                assert!(
                    (fast[k] - slow).abs() <= 1e-10 * scale.max(slow.abs()),
                    "n={n} k={k}: {} vs {slow}",
                    fast[k]
                );
                assert!(
                    (mean[k] - slow_mean).abs() <= 1e-10 * slow_mean.max(1.0),
                    "mean n={n} k={k}"
                );
            }
        }
    }
}

/// Exact expectation of the overlapping Allan variance, at lag `m` samples, of a unit quadratic
/// term with covariance `R(t,s)²` (and, separately, of its mean `2D(t)`), over a record of
/// `d.len()` samples at `fs_hz`.
///
/// With `h` the Allan filter (−1 on `[0, m)`, +1 on `[m, 2m)`) and `n_i = N − 2m + 1` windows,
/// `Σ_i Σ_t Σ_s h_i(t) h_i(s) (D_t + D_s − D_{|t−s|})²` reduces (`Σ h = 0` removes the `D_t²`
/// terms) to `2Σ_i a_i² + n_i·Σ_τ ρ_h(τ) D_|τ|² − 4Σ_u h(u) q(u) Σ_i D_{i+u}`, with
/// `a_i = Σ_t h_i(t) D_t`, `ρ_h` the filter's autocorrelation and `q(u) = Σ_j h(j) D_{|u−j|}`:
/// all O(N + m) with prefix sums of D. Returns `(fluctuation, mean)` Allan variances.
pub(crate) fn allan_of_square(d: &[f64], fs_hz: f64, m: usize) -> (f64, f64) {
    let n = d.len();
    let dt = 1.0 / fs_hz;
    let tau = m as f64 * dt;
    let ni = n + 1 - 2 * m;
    // s[k] = Σ_{τ<k} D_τ.
    let mut s = vec![0.0; n + 1];
    for k in 0..n {
        s[k + 1] = s[k] + d[k];
    }
    // Σ_{j=a}^{b−1} D_{|u−j|}.
    let sum_abs = |u: usize, a: usize, b: usize| -> f64 {
        if b <= a {
            return 0.0;
        }
        if u + 1 >= b {
            s[u - a + 1] - s[u + 1 - b]
        } else if u < a {
            s[b - u] - s[a - u]
        } else {
            (s[u - a + 1] - s[0]) + (s[b - u] - s[1])
        }
    };
    let h = |j: usize| if j < m { -1.0 } else { 1.0 };
    // 2 Σ a_i², a_i = Σ_t h(t − i) D_t = (S[i+2m] − S[i+m]) − (S[i+m] − S[i]).
    let a2: f64 = (0..ni)
        .map(|i| {
            let a = (s[i + 2 * m] - s[i + m]) - (s[i + m] - s[i]);
            a * a
        })
        .sum();
    // ρ_h(τ) for |τ| < 2m: Σ_j h(j)h(j+τ) = 2m − 3τ for τ ≤ m, τ − 2m for m ≤ τ < 2m.
    let rho = |t: usize| -> f64 {
        if t <= m {
            2.0 * m as f64 - 3.0 * t as f64
        } else {
            t as f64 - 2.0 * m as f64
        }
    };
    let b: f64 = d
        .iter()
        .take((2 * m).min(n))
        .enumerate()
        .map(|(t, &v)| if t == 0 { 1.0 } else { 2.0 } * rho(t) * v * v)
        .sum();
    // C = Σ_u h(u) q(u) (S[u + n_i] − S[u]).
    let c: f64 = (0..2 * m)
        .map(|u| {
            let q = sum_abs(u, m, 2 * m) - sum_abs(u, 0, m);
            h(u) * q * (s[u + ni] - s[u])
        })
        .sum();
    let norm = dt * dt / (2.0 * tau * tau * ni as f64);
    (norm * (2.0 * a2 + ni as f64 * b - 4.0 * c), norm * 4.0 * a2)
}

#[cfg(test)]
mod allan_tests {
    use super::*;

    /// The prefix-sum form equals the defining triple sum.
    #[test]
    fn allan_of_square_matches_the_triple_sum() {
        let n = 60;
        let d: Vec<f64> = (0..n)
            .map(|t| {
                let x = t as f64;
                0.2 * x + 0.02 * x * x + (0.9 * x).cos().abs()
            })
            .collect();
        let fs = 4.0;
        for m in [1usize, 3, 7, 20, 30] {
            let (fast, fast_mean) = allan_of_square(&d, fs, m);
            let ni = n + 1 - 2 * m;
            let h = |j: isize| -> f64 {
                if j < 0 || j >= 2 * m as isize {
                    0.0
                } else if (j as usize) < m {
                    -1.0
                } else {
                    1.0
                }
            };
            let (mut tot, mut mean) = (0.0, 0.0);
            for i in 0..ni {
                let mut a = 0.0;
                for t in 0..n {
                    let ht = h(t as isize - i as isize);
                    a += ht * 2.0 * d[t];
                    for s in 0..n {
                        let r = d[t] + d[s] - d[t.abs_diff(s)];
                        tot += ht * h(s as isize - i as isize) * r * r;
                    }
                }
                mean += a * a;
            }
            let dt = 1.0 / fs;
            let tau = m as f64 * dt;
            let norm = dt * dt / (2.0 * tau * tau * ni as f64);
            let slow = norm * tot;
            assert!(
                (fast - slow).abs() <= 1e-9 * slow.abs().max(1e-300),
                "m={m}: {fast} vs {slow}"
            );
            assert!(
                (fast_mean - norm * mean).abs() <= 1e-9 * (norm * mean),
                "mean m={m}"
            );
        }
    }
}
