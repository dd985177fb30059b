//! Coloured Gaussian noise with the one-sided PSD of a model, by frequency-domain shaping
//! (Timmer & König 1995).
//!
//! For a record of N samples at fs the generator draws a periodic sequence of length
//! `L = 4·N` rounded up to an even 2·3·5-smooth size (≥ 2N so the cut record is not periodic,
//! and fine enough that the record sees lines 4× denser than its resolution 1/T), with independent
//! Gaussian Fourier coefficients
//!
//! ```text
//! X_k = σ_k (a_k + i b_k),  σ_k² = Ḡ_k·fs·L/4   (0 < k < L/2),   X_0, X_{L/2} real, σ² = Ḡ·fs·L/2 (Ḡ over the half bin)
//! ```
//!
//! (stored divided by L, the inverse FFT's normalisation), where `Ḡ_k` is the model's PSD averaged over the bin `[(k−½), (k+½)]·fs/L` (so integrable
//! singularities at f = 0 and band edges are honoured; the model is zero below its resolved
//! lowest frequency, exactly as in the engine). The inverse real FFT divided by L then has
//! `Σ_k Ḡ_k·fs/L` as variance, and its first N samples are the record: its Welch PSD matches
//! the model (white `G₀` ↔ variance `G₀·fs/2`). A purely white model is drawn directly as
//! independent samples of variance `G₀·fs/2`, which is exact.
//!
//! The shaping FFT runs in f32 on coefficients normalised by the largest one (twice as fast;
//! the result is scaled back in f64, so any PSD level works). Its rounding adds a white floor
//! ~1e-7 below the record's RMS, i.e. a PSD ≥ 14 decades under the red models' low-frequency
//! level — below any spectrum the engine is compared on (validated to fs/4 and tested).

use std::sync::Arc;

use realfft::num_complex::Complex;
use realfft::{ComplexToReal, RealFftPlanner};

use super::rng::Stream;
use crate::psd::{BandLimitedModel, Psd, Shape};
use crate::record::Record;

/// A generator of coloured noise for one model and record, reusable across realizations.
pub struct NoiseGenerator {
    n: usize,
    kind: Kind,
}

enum Kind {
    White {
        sigma: f64,
    },
    Shaped {
        /// Coefficient standard deviations divided by `peak`, in f32.
        sigma: Vec<f32>,
        /// The largest coefficient standard deviation.
        peak: f64,
        plan: Arc<dyn ComplexToReal<f32>>,
    },
}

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
                kind: Kind::White {
                    sigma: (g0 * fs / 2.0).sqrt(),
                },
            };
        }
        let l = smooth_at_least(4 * n).max(4);
        let df = fs / l as f64;
        let half = l / 2;
        let bins = band.uniform_bins(df, half, 0, 0.0, record.nyquist_hz());
        let sigma: Vec<f64> = (0..=half)
            .map(|k| {
                let s = bins[k];
                // Average over a full bin width; DC and Nyquist are real and carry their
                // half-bin variance whole.
                let gbar = s / df;
                let w = if k == 0 || k == half { 1.0 } else { 0.25 };
                (gbar * fs * l as f64 * w).sqrt() / l as f64
            })
            .collect();
        let peak = sigma.iter().fold(0.0f64, |a, &v| a.max(v));
        let peak = if peak > 0.0 { peak } else { 1.0 };
        let sigma = sigma.iter().map(|v| (v / peak) as f32).collect();
        let plan = RealFftPlanner::<f32>::new().plan_fft_inverse(l);
        NoiseGenerator {
            n,
            kind: Kind::Shaped { sigma, peak, plan },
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
            Kind::Shaped { sigma, peak, plan } => {
                let half = sigma.len() - 1;
                let l = 2 * half;
                scratch.spectrum.resize(half + 1, Complex::new(0.0, 0.0));
                scratch.time.resize(l, 0.0);
                for out in outs.iter_mut() {
                    for (x, s) in scratch.spectrum[1..half].iter_mut().zip(&sigma[1..half]) {
                        let (re, im) = rng.normal_pair();
                        *x = Complex::new(s * re as f32, s * im as f32);
                    }
                    scratch.spectrum[0] = Complex::new(sigma[0] * rng.normal() as f32, 0.0);
                    scratch.spectrum[half] = Complex::new(sigma[half] * rng.normal() as f32, 0.0);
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
