//! Coloured Gaussian noise with the one-sided PSD of a model, by frequency-domain shaping
//! (Timmer & König 1995) on a split set of lines.
//!
//! A record of N samples at fs (T = N/fs) is a sum of independent Gaussian lines, each the
//! model's power over its bin. Two sets of lines, split at `f_c = 16/T` (at most fs/4, for
//! records of ≤ 64 samples):
//!
//! - **above f_c**, lines at spacing `fs/L` with `L = 2·N` rounded up to an even 2·3·5-smooth
//!   size (the sequence is periodic over L ≥ 2N samples, so the cut record is not), drawn by an
//!   inverse real FFT of length L;
//! - **below f_c**, lines at the finer spacing `fs/M ≤ 1/(16T)` (`M ≥ 16·N`, ~256 lines), drawn
//!   by an inverse real FFT of length `P = M/D` on a grid of one point every D samples, and
//!   interpolated to every sample by the 8-point Lagrange rule (D ≤ N/512, so ≥ 32 grid points
//!   a period of the highest line: amplitude error ≤ 2.3e-9 of that line, ~(f/f_c)⁸ less below;
//!   D = 1, exact, for N < 1024).
//!
//! Each line k of a set with spacing δ has independent Gaussian Fourier coefficients
//!
//! ```text
//! X_k = σ_k (a_k + i b_k),  σ_k² = S_k/4   (k > 0),   X_0 real, σ_0² = S_0
//! ```
//!
//! where `S_k` is the model's power over the bin `[(k−½)δ, (k+½)δ]`, clipped at f_c (below it
//! for the fine lines, above it for the others, so that the two sets hold the model's power once)
//! and at fs/2 (the Nyquist line of the coarse set: its half bin, real). So integrable
//! singularities at f = 0 and band edges are honoured, and the model is zero below its resolved
//! lowest frequency, exactly as in the engine. The record's variance is `Σ_k S_k`, its Welch PSD
//! matches the model (white `G₀` ↔ variance `G₀·fs/2`). A purely white model is drawn directly
//! as independent samples of variance `G₀·fs/2`, which is exact.
//!
//! Why split: a line spectrum's covariance is the model's periodised over 1/δ, and the
//! statistics of integrated quantities see the lowest lines. Today's expectations against 64×
//! finer lines (`python benches/synthesis_lines.py`): one set at spacing 1/(2T) puts the HF
//! orientation variance at T 14.5 % high, one at 1/(4T) (this generator until 2026-12) 4.0 %
//! high, the split 0.24 % (the HF single power law 0.39 %, LF 0.35 %), at the 2N set's cost.
//!
//! The coarse FFT runs in f32 on coefficients normalised by the largest one (twice as fast; the
//! result is scaled back in f64, so any PSD level works). Its rounding adds a white floor ~1e-7
//! below the coarse lines' RMS. The fine lines, where the red models' power is, run in f64.

use std::sync::Arc;

use realfft::num_complex::Complex;
use realfft::{ComplexToReal, RealFftPlanner};

use super::rng::Stream;
use crate::psd::{BandLimitedModel, Psd, Shape};
use crate::record::Record;

/// A generator of coloured noise for one model and record, reusable across realizations.
pub struct NoiseGenerator {
    n: usize,
    sample_rate_hz: f64,
    kind: Kind,
}

enum Kind {
    White {
        sigma: f64,
    },
    Shaped {
        /// The lines above f_c: coefficient standard deviations divided by `peak`, in f32
        /// (empty when the model has no power there).
        sigma: Vec<f32>,
        /// The largest of them.
        peak: f64,
        plan: Arc<dyn ComplexToReal<f32>>,
        /// The lines below f_c, when the model has power there.
        fine: Option<Box<Fine>>,
    },
}

/// The lines below f_c: spacing fs/M, drawn on a grid of one point every `step` samples.
struct Fine {
    /// Coefficient standard deviations, lines 0 ..= K.
    sigma: Vec<f64>,
    /// Inverse real FFT of length P = M/step.
    plan: Arc<dyn ComplexToReal<f64>>,
    /// Samples per grid point (D).
    step: usize,
    /// The 8-point Lagrange weights on grid points `j−3 ..= j+4` (`weights[i]`) of the samples
    /// `r < step` of a grid interval (`weights[i][r]`).
    weights: [Vec<f64>; TAPS],
}

/// Points of the fine lines' interpolation rule.
const TAPS: usize = 8;

impl std::fmt::Debug for NoiseGenerator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "NoiseGenerator(n = {})", self.n)
    }
}

/// Per-thread work buffers for [`NoiseGenerator::generate`].
#[derive(Debug, Default)]
pub struct NoiseScratch {
    spectrum: Vec<Complex<f32>>,
    time: Vec<f32>,
    fft: Vec<Complex<f32>>,
    fine_spectrum: Vec<Complex<f64>>,
    fine_time: Vec<f64>,
    fine_fft: Vec<Complex<f64>>,
}

impl NoiseGenerator {
    /// A generator for `band` (a model resolved for `record`), producing `record.samples()`
    /// samples per call.
    pub fn new(band: &BandLimitedModel, record: &Record) -> Self {
        let n = record.samples() as usize;
        let fs = record.sample_rate_hz();
        // Pure white noise over the whole band: exact and cheap.
        let white = band.terms.iter().all(|t| {
            t.lo_hz == 0.0
                && t.hi_hz >= record.nyquist_hz()
                && matches!(t.shape(), Shape::PowerLaw(p) if p.exponent() == 0.0)
        });
        if white {
            let g0 = band.psd(record.nyquist_hz() * 0.5);
            return NoiseGenerator {
                n,
                sample_rate_hz: fs,
                kind: Kind::White {
                    sigma: (g0 * fs / 2.0).sqrt(),
                },
            };
        }
        let nyquist = record.nyquist_hz();
        // f_c = 16/T, at most fs/4 (records of ≤ 64 samples), so that the fine lines stay
        // below their own FFT's Nyquist line.
        let f_c = (16.0 / record.duration_s()).min(nyquist / 2.0);
        // Above f_c: L = 2N lines (none drawn when the model has no power there).
        let l = smooth_at_least(2 * n).max(4);
        let half = l / 2;
        let sigma = line_sigmas(
            &band.uniform_bins(fs / l as f64, half, 0, f_c, nyquist),
            true,
        );
        let peak = sigma.iter().fold(0.0f64, |a, &v| a.max(v));
        let sigma = if peak > 0.0 {
            sigma.iter().map(|v| (v / peak) as f32).collect()
        } else {
            Vec::new()
        };
        let plan = RealFftPlanner::<f32>::new().plan_fft_inverse(l);
        NoiseGenerator {
            n,
            sample_rate_hz: fs,
            kind: Kind::Shaped {
                sigma,
                peak,
                plan,
                fine: Fine::new(band, n, fs, f_c).map(Box::new),
            },
        }
    }

    /// Samples per record.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Whether the record is empty (never, for a valid record).
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// The lines the generator draws, `(frequency in Hz, power)` with the power in the model's
    /// unit squared (the record's variance is their sum): the fine lines below f_c = 16/T, then
    /// the coarse lines above it (module docs). None for a purely white model, drawn as
    /// independent samples.
    pub fn lines(&self) -> Option<Vec<(f64, f64)>> {
        let Kind::Shaped {
            sigma, peak, fine, ..
        } = &self.kind
        else {
            return None;
        };
        let fs = self.sample_rate_hz;
        // σ² = S/4, and S for the real lines (0 and the coarse Nyquist).
        let power = |k: usize, last: usize, s: f64| {
            if k == 0 || k == last {
                s * s
            } else {
                4.0 * s * s
            }
        };
        let mut out = Vec::new();
        if let Some(f) = fine {
            let delta = fs / (f.plan.len() * f.step) as f64;
            out.extend(
                f.sigma
                    .iter()
                    .enumerate()
                    .map(|(k, &s)| (k as f64 * delta, power(k, 0, s))),
            );
        }
        if !sigma.is_empty() {
            let half = sigma.len() - 1;
            let delta = fs / (2 * half) as f64;
            out.extend(
                sigma
                    .iter()
                    .enumerate()
                    .map(|(k, &s)| (k as f64 * delta, power(k, half, s as f64 * peak))),
            );
        }
        Some(out)
    }

    /// Fills every record in `outs` (each of length [`Self::len`]) with an independent
    /// realization drawn from `rng`.
    pub fn generate(&self, rng: &mut Stream, scratch: &mut NoiseScratch, outs: &mut [Vec<f64>]) {
        match &self.kind {
            Kind::White { sigma } => {
                for out in outs.iter_mut() {
                    for v in out.iter_mut() {
                        *v = sigma * rng.normal();
                    }
                }
            }
            Kind::Shaped {
                sigma,
                peak,
                plan,
                fine,
            } => {
                for out in outs.iter_mut() {
                    if sigma.is_empty() {
                        out.iter_mut().for_each(|v| *v = 0.0);
                    } else {
                        let half = sigma.len() - 1;
                        let l = 2 * half;
                        scratch.spectrum.resize(half + 1, Complex::new(0.0, 0.0));
                        scratch.time.resize(l, 0.0);
                        for (x, s) in scratch.spectrum[1..half].iter_mut().zip(&sigma[1..half]) {
                            let (re, im) = rng.normal_pair();
                            *x = Complex::new(s * re as f32, s * im as f32);
                        }
                        scratch.spectrum[0] = Complex::new(sigma[0] * rng.normal() as f32, 0.0);
                        scratch.spectrum[half] =
                            Complex::new(sigma[half] * rng.normal() as f32, 0.0);
                        if scratch.fft.len() != plan.get_scratch_len() {
                            scratch.fft = plan.make_scratch_vec();
                        }
                        plan.process_with_scratch(
                            &mut scratch.spectrum,
                            &mut scratch.time,
                            &mut scratch.fft,
                        )
                        .expect("buffer sizes from the plan");
                        for (o, t) in out.iter_mut().zip(&scratch.time) {
                            *o = *t as f64 * peak;
                        }
                    }
                    if let Some(fine) = fine {
                        fine.add(rng, scratch, out);
                    }
                }
            }
        }
    }
}

/// Coefficient standard deviations of lines with bin powers `bins` (`σ_k² = S_k/4`; line 0,
/// and the last when `nyquist`, real with `σ² = S`).
fn line_sigmas(bins: &[f64], nyquist: bool) -> Vec<f64> {
    let last = bins.len() - 1;
    bins.iter()
        .enumerate()
        .map(|(k, &s)| {
            let w = if k == 0 || (nyquist && k == last) {
                1.0
            } else {
                0.25
            };
            (s * w).sqrt()
        })
        .collect()
}

impl Fine {
    /// The lines below `f_c` of `band` for a record of `n` samples at `fs`, or None when the
    /// model has no power there.
    fn new(band: &BandLimitedModel, n: usize, fs: f64, f_c: f64) -> Option<Fine> {
        // D ≤ N/512 samples a grid point, 2·3·5-smooth; P ≥ 16N/D grid points a period.
        let step = (1..=(n / 512).max(1))
            .rev()
            .find(|&d| smooth_at_least(d) == d || d == 1)
            .unwrap_or(1);
        let p = smooth_at_least((16 * n).div_ceil(step)).max(4);
        let delta = fs / (p * step) as f64;
        // Lines 0 ..= K: the last bin reaches f_c.
        let k_max = ((f_c / delta - 0.5).ceil().max(0.0) as usize).min(p / 2 - 1);
        let bins = band.uniform_bins(delta, k_max, 0, 0.0, f_c);
        if bins.iter().all(|&b| b == 0.0) {
            return None;
        }
        let sigma = line_sigmas(&bins, false);
        let plan = RealFftPlanner::<f64>::new().plan_fft_inverse(p);
        let weights = std::array::from_fn(|i| {
            let xi = i as f64 - 3.0;
            (0..step)
                .map(|r| {
                    let x = r as f64 / step as f64;
                    (0..TAPS)
                        .filter(|&j| j != i)
                        .map(|j| {
                            let xj = j as f64 - 3.0;
                            (x - xj) / (xi - xj)
                        })
                        .product()
                })
                .collect()
        });
        Some(Fine {
            sigma,
            plan,
            step,
            weights,
        })
    }

    /// Draws the lines from `rng` and adds them to `out`.
    fn add(&self, rng: &mut Stream, scratch: &mut NoiseScratch, out: &mut [f64]) {
        let spectrum = &mut scratch.fine_spectrum;
        spectrum.clear();
        spectrum.resize(self.plan.len() / 2 + 1, Complex::new(0.0, 0.0));
        spectrum[0] = Complex::new(self.sigma[0] * rng.normal(), 0.0);
        for (x, s) in spectrum[1..self.sigma.len()]
            .iter_mut()
            .zip(&self.sigma[1..])
        {
            let (re, im) = rng.normal_pair();
            *x = Complex::new(s * re, s * im);
        }
        self.add_lines(scratch, out);
    }

    /// Adds to `out` the lines whose coefficients are in `scratch.fine_spectrum` (line k at
    /// `k·fs/M`; consumed): `X_0 + 2 Re Σ_k X_k e^{2πi k n/M}` at every sample n, by the grid
    /// and the interpolation rule.
    fn add_lines(&self, scratch: &mut NoiseScratch, out: &mut [f64]) {
        let p = self.plan.len();
        let spectrum = &mut scratch.fine_spectrum;
        scratch.fine_time.resize(p, 0.0);
        if scratch.fine_fft.len() != self.plan.get_scratch_len() {
            scratch.fine_fft = self.plan.make_scratch_vec();
        }
        self.plan
            .process_with_scratch(spectrum, &mut scratch.fine_time, &mut scratch.fine_fft)
            .expect("buffer sizes from the plan");
        let grid = &scratch.fine_time;
        if self.step == 1 {
            out.iter_mut().zip(grid).for_each(|(o, g)| *o += g);
            return;
        }
        // Grid point j sits at sample j·D; the record spans grid points 0 ..= N/D + 1, the
        // rule reaches 3 before (the grid is periodic over P) and 4 after.
        for (j, chunk) in out.chunks_mut(self.step).enumerate() {
            for (i, w) in self.weights.iter().enumerate() {
                let g = grid[(j + p + i - 3) % p];
                chunk.iter_mut().zip(w).for_each(|(o, w)| *o += w * g);
            }
        }
    }
}

/// The smallest even number ≥ `n` whose only prime factors are 2, 3 and 5.
fn smooth_at_least(n: usize) -> usize {
    let mut m = n.max(2);
    loop {
        if m % 2 == 0 {
            let mut r = m;
            for p in [2, 3, 5] {
                while r % p == 0 {
                    r /= p;
                }
            }
            if r == 1 {
                return m;
            }
        }
        m += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quad::Kernel;

    fn generator(name: &str) -> (BandLimitedModel, Record, NoiseGenerator) {
        let m = crate::input::load_model(name.as_ref()).unwrap();
        let rec = m.record().unwrap();
        let band = m.band_limited(&rec).unwrap();
        let g = NoiseGenerator::new(&band, &rec);
        (band, rec, g)
    }

    /// The interpolated fine lines against their direct sum at every sample: the 8-point rule
    /// at ≥ 32 grid points a period of the highest line errs by ≤ 2.3e-9 of its amplitude
    /// (module docs), so 1e-8 of the lines' total amplitude bounds the whole record.
    #[test]
    fn fine_lines_interpolate_to_their_direct_sum() {
        for name in ["hf", "lf"] {
            let (_, _, g) = generator(name);
            let Kind::Shaped {
                fine: Some(fine), ..
            } = &g.kind
            else {
                panic!("{name}: no fine lines");
            };
            assert!(fine.step > 1, "{name}: the grid is the samples");
            let n = g.len();
            let m = (fine.plan.len() * fine.step) as f64;
            // Unit coefficients with a phase per line, on every line up to the last.
            let k_max = fine.sigma.len() - 1;
            let mut scratch = NoiseScratch {
                fine_spectrum: (0..=fine.plan.len() / 2)
                    .map(|k| {
                        if k > k_max {
                            Complex::new(0.0, 0.0)
                        } else if k == 0 {
                            Complex::new(0.5, 0.0)
                        } else {
                            Complex::from_polar(1.0, 0.37 * k as f64)
                        }
                    })
                    .collect(),
                ..NoiseScratch::default()
            };
            let coef = scratch.fine_spectrum.clone();
            let mut out = vec![0.0; n];
            fine.add_lines(&mut scratch, &mut out);
            let total = 0.5 + 2.0 * k_max as f64;
            let mut worst = 0.0f64;
            for i in (0..n).step_by(7) {
                let direct = coef[0].re
                    + (1..=k_max)
                        .map(|k| {
                            let ph = 2.0 * std::f64::consts::PI * k as f64 * i as f64 / m;
                            2.0 * (coef[k] * Complex::from_polar(1.0, ph)).re
                        })
                        .sum::<f64>();
                worst = worst.max((out[i] - direct).abs() / total);
            }
            assert!(
                worst < 1e-8,
                "{name}: worst error {worst:e} of the total amplitude"
            );
        }
    }

    /// The lines hold the model's power to 2e-7: the coarse lines' amplitudes are stored in f32
    /// (2⁻²⁴ relative, so each power to ~1.2e-7).
    fn assert_power(band: &BandLimitedModel, rec: &Record, g: &NoiseGenerator, what: &str) {
        let power: f64 = g.lines().unwrap().iter().map(|l| l.1).sum();
        let nyquist = rec.nyquist_hz();
        let var: f64 = band
            .uniform_bins(nyquist / 1000.0, 1000, 0, 0.0, nyquist)
            .iter()
            .sum();
        assert!(
            (power / var - 1.0).abs() < 2e-7,
            "{what}: power {power} against {var}"
        );
    }

    /// Short records (the fine lines up to fs/4 at most) keep the model's power.
    #[test]
    fn short_records_keep_the_power() {
        let red = crate::input::load_model("lf".as_ref()).unwrap();
        for n in [2usize, 8, 32, 64, 65, 1000, 1100] {
            let rec = Record::new(1.0, n as f64).unwrap();
            let band = red.band_limited(&rec).unwrap();
            let g = NoiseGenerator::new(&band, &rec);
            assert_power(&band, &rec, &g, &format!("n = {n}"));
            let mut out = vec![vec![0.0; n]];
            g.generate(
                &mut Stream::new(1, 0),
                &mut NoiseScratch::default(),
                &mut out,
            );
            assert!(out[0].iter().all(|v| v.is_finite()));
        }
    }

    /// The lines' expectations of the statistics the simulator is judged on, against the
    /// continuous model (the engine's quadrature): the double integral's variance at T is
    /// −0.03 % (hf), −0.09 % (hf-power-law) and +0.29 % (lf) off, the rest ≤ 0.1 %; 0.6 % and
    /// 0.2 % would catch the former 4N lines (+4.0 to +6.3 % at T, +1.0 % at T/2:
    /// `benches/synthesis_lines.py`) or 2N.
    /// And the lines hold the model's power ([`assert_power`]).
    #[test]
    fn lines_carry_the_model_and_its_low_frequencies() {
        for name in ["hf", "hf-power-law", "lf"] {
            let (band, rec, g) = generator(name);
            let lines = g.lines().unwrap();
            let t = rec.duration_s();
            assert_power(&band, &rec, &g, name);
            for (kernel, tol) in [
                (Kernel::DoubleIntegral { time_s: t }, 0.006),
                (Kernel::DoubleIntegral { time_s: t / 2.0 }, 0.002),
                (Kernel::SingleIntegral { time_s: t }, 0.002),
                (
                    Kernel::Allan {
                        tau_s: t / 4.0,
                        integrated: false,
                    },
                    0.002,
                ),
            ] {
                let drawn: f64 = lines.iter().map(|&(f, p)| p * kernel.eval(f)).sum();
                let model = band.integrate(&kernel);
                let r = drawn / model;
                assert!((r - 1.0).abs() < tol, "{name}: {kernel:?} lines/model {r}");
            }
        }
    }
}
