//! Statistics below the engine and the simulator: the Gaussian's 95 % factor, crossing
//! times, quantiles, histograms and distribution fits.

use serde::{Deserialize, Serialize};

/// Two-sided 95 % quantile of a Gaussian in units of σ.
pub const P95_FACTOR: f64 = 1.959_963_984_540_054;

/// The first time at which `values` reaches `level` (linear interpolation), if it does.
pub fn crossing_time_s(time_s: &[f64], values: &[f64], level: f64) -> Option<f64> {
    let i = values.iter().position(|&v| v >= level)?;
    if i == 0 {
        return Some(time_s[0]);
    }
    let (t0, t1, v0, v1) = (time_s[i - 1], time_s[i], values[i - 1], values[i]);
    Some(t0 + (level - v0) / (v1 - v0) * (t1 - t0))
}

/// `y` scaled to unit size when its largest magnitude is beyond 1e±100, with the power of
/// two `k` it was divided by (`y = k·y'`; 1 and `y` itself, borrowed, otherwise). Dividing by a
/// power of two is exact, so a scale-free analysis (a deviation, a spectrum, a noise type) of
/// `y'` rescaled by `k` (or `k²`) is the analysis of `y` without overflow or underflow in its
/// squares; ordinary data are used bit for bit as they are.
///
/// # Errors
/// [`crate::Error::InvalidParameter`] naming `data` when the largest magnitude is subnormal
/// (below 2.2e-308, where f64 keeps fewer significant digits than an analysis needs).
pub fn rescaled(y: &[f64]) -> crate::Result<(std::borrow::Cow<'_, [f64]>, f64)> {
    let peak = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if peak > 0.0 && peak < f64::MIN_POSITIVE {
        return Err(crate::Error::invalid(
            "data",
            format!(
                "the largest sample magnitude is {peak:e}, subnormal (below f64's normal range \
                 from 2.2e-308), so the samples have lost their significant digits: rescale \
                 the data (a smaller unit) before writing them"
            ),
        ));
    }
    if !(peak > 1e100 || (peak > 0.0 && peak < 1e-100)) || !peak.is_finite() {
        return Ok((std::borrow::Cow::Borrowed(y), 1.0));
    }
    let k = power_of_two(peak.log2().round() as i32);
    Ok((
        std::borrow::Cow::Owned(y.iter().map(|v| v / k).collect()),
        k,
    ))
}

/// `2^e` exactly, for `e` in f64's normal exponent range (clamped to it).
fn power_of_two(e: i32) -> f64 {
    let e = e.clamp(-1022, 1023);
    f64::from_bits(((e + 1023) as u64) << 52)
}

/// [`rescaled`] for an analysis that reports the square of the data's scale (a spectrum).
///
/// # Errors
/// As [`rescaled`]; naming `data` when the square of the data's magnitude is outside f64's
/// normal range (beyond ~1e±154), so that no spectrum of them can be written.
pub fn rescaled_for_squares(y: &[f64]) -> crate::Result<(std::borrow::Cow<'_, [f64]>, f64)> {
    let (z, k) = rescaled(y)?;
    let k2 = k * k;
    if !(k2.is_normal() && k2.is_finite()) {
        let peak = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        return Err(crate::Error::invalid(
            "data",
            format!(
                "the largest sample magnitude is {peak:e}: its square, the scale of the \
                 spectrum, is outside f64's range (1e±308), so no PSD of these data can be \
                 written; rescale the data (another unit) first (the Allan deviation, which \
                 scales as the data, can be computed as they are)"
            ),
        ));
    }
    Ok((z, k))
}

/// Linear-interpolated quantile `q ∈ [0, 1]` of sorted data.
pub fn quantile_sorted(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let pos = q * (sorted.len() - 1) as f64;
    let i = pos.floor() as usize;
    let frac = pos - i as f64;
    if i + 1 < sorted.len() {
        sorted[i] + frac * (sorted[i + 1] - sorted[i])
    } else {
        sorted[i]
    }
}

/// A fitted distribution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Fit {
    /// Gaussian (normal).
    Gaussian,
    /// Cauchy (Lorentzian).
    Cauchy,
}

impl std::fmt::Display for Fit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Fit::Gaussian => "gaussian",
            Fit::Cauchy => "cauchy",
        })
    }
}

/// A histogram with Gaussian and Cauchy maximum-likelihood fits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FittedHistogram {
    /// Bin edges (length bins + 1), in the unit of the data.
    pub edges: Vec<f64>,
    /// Probability density in each bin (counts / (n · width)).
    pub density: Vec<f64>,
    /// Gaussian fit: mean.
    pub gaussian_mean: f64,
    /// Gaussian fit: standard deviation.
    pub gaussian_sigma: f64,
    /// Cauchy fit: location.
    pub cauchy_location: f64,
    /// Cauchy fit: scale (half width at half maximum).
    pub cauchy_scale: f64,
    /// Kolmogorov–Smirnov distance of the data to the Gaussian fit.
    pub gaussian_ks: f64,
    /// Kolmogorov–Smirnov distance of the data to the Cauchy fit.
    pub cauchy_ks: f64,
    /// The fit with the smaller KS distance.
    pub better_fit: Fit,
}

fn normal_cdf(x: f64) -> f64 {
    0.5 * erfc(-x / std::f64::consts::SQRT_2)
}

/// Complementary error function (libm's `erfc`, the tested port of FreeBSD's msun; it
/// replaced a Numerical Recipes fit of relative error 1.2e-7).
pub(crate) fn erfc(x: f64) -> f64 {
    libm::erfc(x)
}

/// Histogram of `data` in `bins` bins spanning the 0.5 %–99.5 % quantiles, with fits.
pub fn fitted_histogram(data: &[f64], bins: usize) -> FittedHistogram {
    let mut s = data.to_vec();
    s.sort_by(|a, b| a.total_cmp(b));
    let n = s.len() as f64;
    let mean = s.iter().sum::<f64>() / n;
    let sigma = (s.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt();
    // Cauchy MLE: start at the median and half the interquartile range, then iterate the
    // likelihood equations (weights 1/(1 + z²)).
    let mut x0 = quantile_sorted(&s, 0.5);
    let mut g = 0.5 * (quantile_sorted(&s, 0.75) - quantile_sorted(&s, 0.25));
    if g <= 0.0 {
        g = sigma.max(f64::MIN_POSITIVE);
    }
    for _ in 0..200 {
        let (mut sw, mut swx, mut swz2) = (0.0, 0.0, 0.0);
        for v in &s {
            let z = (v - x0) / g;
            let w = 1.0 / (1.0 + z * z);
            sw += w;
            swx += w * v;
            swz2 += w * z * z;
        }
        let nx0 = swx / sw;
        // Scale equation: Σ z²/(1+z²) = n/2.
        let ng = g * (2.0 * swz2 / n).sqrt();
        let done = (nx0 - x0).abs() <= 1e-12 * g && (ng - g).abs() <= 1e-12 * g;
        x0 = nx0;
        g = ng;
        if done {
            break;
        }
    }
    let ks = |cdf: &dyn Fn(f64) -> f64| {
        s.iter()
            .enumerate()
            .map(|(i, &v)| {
                let c = cdf(v);
                (c - i as f64 / n).abs().max(((i + 1) as f64 / n - c).abs())
            })
            .fold(0.0, f64::max)
    };
    let gaussian_ks = if sigma > 0.0 {
        ks(&|v| normal_cdf((v - mean) / sigma))
    } else {
        1.0
    };
    let cauchy_ks = ks(&|v| 0.5 + ((v - x0) / g).atan() / std::f64::consts::PI);
    let lo = quantile_sorted(&s, 0.005);
    let hi = quantile_sorted(&s, 0.995);
    let (lo, hi) = if hi > lo {
        (lo, hi)
    } else {
        (lo - 1.0, lo + 1.0)
    };
    let width = (hi - lo) / bins as f64;
    let edges: Vec<f64> = (0..=bins).map(|i| lo + i as f64 * width).collect();
    let mut counts = vec![0usize; bins];
    for v in &s {
        if *v >= lo && *v <= hi {
            let i = (((v - lo) / width) as usize).min(bins - 1);
            counts[i] += 1;
        }
    }
    FittedHistogram {
        edges,
        density: counts.iter().map(|&c| c as f64 / (n * width)).collect(),
        gaussian_mean: mean,
        gaussian_sigma: sigma,
        cauchy_location: x0,
        cauchy_scale: g,
        gaussian_ks,
        cauchy_ks,
        better_fit: if gaussian_ks <= cauchy_ks {
            Fit::Gaussian
        } else {
            Fit::Cauchy
        },
    }
}
