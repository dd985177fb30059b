//! PSD estimation from samples: Welch's method with a Hann window.

use std::sync::Arc;

use realfft::num_complex::Complex;
use realfft::RealToComplex;

use crate::error::{Error, Result};

/// One-sided Welch PSD estimate of `x` sampled at `fs_hz`: Hann-windowed segments of
/// `segment_len` samples with 50 % overlap, no detrending, averaged periodograms
///
/// ```text
/// G_k = c_k |Σ_n w_n x_n e^{−2πikn/L}|² / (fs Σ_n w_n²),   c_k = 1 at k = 0 and k = L/2, else 2
/// ```
///
/// on `f_k = k·fs/L`, `k = 0..=L/2`, so that `Σ_k G_k·fs/L = Σ(w x)²/Σw²` (Parseval with the
/// one-sided bins doubled): the mean square for white data.
///
/// # Errors
/// [`Error::InvalidParameter`] when `fs_hz` is not finite and > 0, `segment_len < 2`,
/// `segment_len > x.len()`, or a sample is not finite.
pub fn welch(x: &[f64], fs_hz: f64, segment_len: usize) -> Result<(Vec<f64>, Vec<f64>)> {
    if !(fs_hz.is_finite() && fs_hz > 0.0) {
        return Err(Error::invalid(
            "sample_rate_hz",
            format!("must be finite and > 0 Hz, got {fs_hz}"),
        ));
    }
    if segment_len < 2 || segment_len > x.len() {
        return Err(Error::invalid(
            "segment_len",
            format!(
                "must be between 2 and the number of samples {}, got {segment_len}",
                x.len()
            ),
        ));
    }
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Err(Error::invalid(
            "data",
            format!("sample {} is not a finite number ({})", i + 1, x[i]),
        ));
    }
    // Data beyond 1e±100 are estimated at unit size and the spectrum rescaled by k² (exact
    // for the power of two k; their squares would leave f64's range).
    let (x, k) = crate::stats::rescaled_for_squares(x)?;
    let mut w = Welch::new(segment_len, fs_hz);
    let mut psd = vec![0.0; w.bins()];
    w.accumulate(&x, &mut psd);
    psd.iter_mut().for_each(|p| *p *= k * k);
    Ok((w.frequencies_hz(), psd))
}

/// A reusable Welch estimator (plan, window and buffers kept between calls).
pub struct Welch {
    len: usize,
    fs_hz: f64,
    window: Vec<f64>,
    w2: f64,
    plan: Arc<dyn RealToComplex<f64>>,
    buf: Vec<f64>,
    spec: Vec<Complex<f64>>,
}

impl std::fmt::Debug for Welch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Welch(segment {} at {} Hz)", self.len, self.fs_hz)
    }
}

impl Welch {
    /// Segments of `segment_len ≥ 2` samples at `fs_hz`.
    pub fn new(segment_len: usize, fs_hz: f64) -> Self {
        let l = segment_len;
        let window: Vec<f64> = (0..l)
            .map(|n| {
                let s = (std::f64::consts::PI * n as f64 / l as f64).sin();
                s * s
            })
            .collect();
        let w2 = window.iter().map(|v| v * v).sum();
        let plan = crate::fft::forward(l);
        let buf = plan.make_input_vec();
        let spec = plan.make_output_vec();
        Welch {
            len: l,
            fs_hz,
            window,
            w2,
            plan,
            buf,
            spec,
        }
    }

    /// Number of frequency bins, `L/2 + 1`.
    pub fn bins(&self) -> usize {
        self.len / 2 + 1
    }

    /// Bin frequencies `k·fs/L`.
    pub fn frequencies_hz(&self) -> Vec<f64> {
        (0..self.bins())
            .map(|k| k as f64 * self.fs_hz / self.len as f64)
            .collect()
    }

    /// Adds the Welch estimate of `x` (length ≥ segment) to `out` (length [`Self::bins`]).
    pub fn accumulate(&mut self, x: &[f64], out: &mut [f64]) {
        let l = self.len;
        let step = (l / 2).max(1);
        let segments = (x.len() - l) / step + 1;
        let norm = 1.0 / (self.fs_hz * self.w2 * segments as f64);
        let last = l / 2;
        for s in 0..segments {
            let start = s * step;
            for ((b, xv), wv) in self
                .buf
                .iter_mut()
                .zip(&x[start..start + l])
                .zip(&self.window)
            {
                *b = xv * wv;
            }
            self.plan
                .process(&mut self.buf, &mut self.spec)
                .expect("buffer sizes from the plan");
            for (k, (o, c)) in out.iter_mut().zip(&self.spec).enumerate() {
                let dbl = if k == 0 || (l % 2 == 0 && k == last) {
                    1.0
                } else {
                    2.0
                };
                *o += dbl * c.norm_sqr() * norm;
            }
        }
    }
}
