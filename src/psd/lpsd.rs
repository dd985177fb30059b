//! LPSD: spectra on a logarithmic frequency axis (M. Tröbs and G. Heinzel, "Improved spectrum
//! estimation from digitized time series on a logarithmic frequency axis", Measurement 39
//! (2006) 120–129, doi:10.1016/j.measurement.2005.10.010).
//!
//! Instead of one FFT length for every frequency (Welch), LPSD picks for each frequency `f_j`
//! of a logarithmic grid its own resolution `r_j` and segment length `L_j = fs/r_j`, evaluates
//! the windowed DFT of each segment at the (fractional) bin `m_j = f_j/r_j`, and averages the
//! `K_j` overlapping segments. The plan follows the authors' reference implementation (the
//! `lpsd` package's `ltf_plan`): with `N` samples, overlap ξ, `K_des` desired averages and
//! `J_des` desired frequencies,
//!
//! ```text
//! f_0 = b_min·fs/N,  f_{j+1} = f_j + r_j,  r'_j = f_j·((N/2)^{1/J_des} − 1),
//! r_lim = (fs/N)·(1 + (1 − ξ)(K_des − 1)),  r_j = √(r'_j·r_lim) where r'_j ≤ r_lim,
//! L_j = round(fs/r_j),  K_j = round((N − L_j)/((1 − ξ)L_j) + 1),
//! ```
//!
//! and, per frequency, with window `w` (sums `S₁ = Σw`, `S₂ = Σw²`) and each segment's mean
//! removed: `G(f_j) = 2⟨|Σ_n w_n x_n e^{2πi m_j n/L_j}|²⟩/(fs·S₂)` (one-sided PSD), its
//! standard deviation `2·sd(|·|²)/(fs·S₂)` over the segments (the spread of one segment's
//! estimate; that of the average is smaller by about `√K_j`), and the equivalent noise
//! bandwidth `fs·S₂/S₁²`.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// The window of each segment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LpsdWindow {
    /// Hann, `0.5 − 0.5cos(2πn/(L − 1))` (NumPy's `hanning`); overlap 50 %.
    Hann,
    /// Kaiser with peak side-lobe level `psll_db` (periodic: NumPy's `kaiser(L + 1)` without
    /// its last point); overlap the recommended one for its α (Heinzel's fits, as in the
    /// reference implementation).
    Kaiser {
        /// Peak side-lobe level, dB (the reference implementation's default: 200).
        psll_db: f64,
    },
}

/// Lowest peak side-lobe level of a Kaiser window, dB: the rectangular window's (α = 0).
pub const MIN_PSLL_DB: f64 = 13.3;

impl LpsdWindow {
    /// Kaiser α from the peak side-lobe level (Heinzel's polynomial fit).
    fn kaiser_alpha(psll_db: f64) -> f64 {
        let x = psll_db / 100.0;
        (((0.088_973_2 * x - 0.493_285) * x + 4.714_69) * x) - 0.082_137_7
    }

    /// The recommended overlap of the window.
    pub fn recommended_overlap(self) -> f64 {
        match self {
            LpsdWindow::Hann => 0.5,
            LpsdWindow::Kaiser { psll_db } => {
                let a = Self::kaiser_alpha(psll_db);
                (100.0
                    - 1.0
                        / ((((4.422_04e-05 * a) - 0.000_925_946) * a + 0.009_122_23) * a
                            + 0.006_107_6))
                    / 100.0
            }
        }
    }

    fn coefficients(self, l: usize) -> Vec<f64> {
        match self {
            LpsdWindow::Hann => {
                if l == 1 {
                    return vec![1.0];
                }
                (0..l)
                    .map(|n| {
                        0.5 - 0.5 * (2.0 * std::f64::consts::PI * n as f64 / (l - 1) as f64).cos()
                    })
                    .collect()
            }
            LpsdWindow::Kaiser { psll_db } => {
                let beta = Self::kaiser_alpha(psll_db) * std::f64::consts::PI;
                let half = l as f64 / 2.0;
                let i0b = bessel_i0(beta);
                (0..l)
                    .map(|n| {
                        let r = (n as f64 - half) / half;
                        bessel_i0(beta * (1.0 - r * r).max(0.0).sqrt()) / i0b
                    })
                    .collect()
            }
        }
    }
}

/// The modified Bessel function `I₀(x)` by its power series (x ≤ ~700; terms fall once
/// k > x/2, and 1e-17 relative is reached well within 500 terms for the Kaiser β used here).
fn bessel_i0(x: f64) -> f64 {
    let q = x * x / 4.0;
    let (mut term, mut sum) = (1.0, 1.0);
    for k in 1..1000 {
        term *= q / (k * k) as f64;
        sum += term;
        if term < 1e-17 * sum {
            break;
        }
    }
    sum
}

/// LPSD parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LpsdSettings {
    /// Desired number of frequencies `J_des` (the plan gives about this many).
    pub frequencies: usize,
    /// Desired number of averages `K_des` (default 100).
    pub averages: usize,
    /// Lowest bin number `b_min` (default 1: the first frequency is fs/N).
    pub min_bins: f64,
    /// Window.
    pub window: LpsdWindow,
    /// Overlap of the segments, in [0, 1) (default: the window's recommended overlap).
    pub overlap: Option<f64>,
}

impl LpsdSettings {
    /// `frequencies` points, 100 averages, b_min = 1, Hann.
    pub fn new(frequencies: usize) -> Self {
        LpsdSettings {
            frequencies,
            averages: 100,
            min_bins: 1.0,
            window: LpsdWindow::Hann,
            overlap: None,
        }
    }
}

/// An LPSD estimate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Lpsd {
    /// Frequencies, Hz.
    pub frequency_hz: Vec<f64>,
    /// One-sided PSD, `[unit]²/Hz`.
    pub psd: Vec<f64>,
    /// Standard deviation of one segment's PSD estimate over the segments, `[unit]²/Hz`;
    /// `None` (null) where only one segment is averaged: one estimate has no spread to show.
    pub psd_std: Vec<Option<f64>>,
    /// Resolution `r_j = fs/L_j`, Hz.
    pub resolution_hz: Vec<f64>,
    /// Segment length `L_j`, samples.
    pub segment_len: Vec<usize>,
    /// Segments averaged `K_j`.
    pub averages: Vec<usize>,
    /// Equivalent noise bandwidth `fs·S₂/S₁²`, Hz.
    pub enbw_hz: Vec<f64>,
    /// The overlap used.
    pub overlap: f64,
}

/// Rounds half up, as the reference implementation (`_myround`).
fn round_half_up(v: f64) -> f64 {
    if v.rem_euclid(1.0) >= 0.5 {
        v.ceil()
    } else {
        v.round()
    }
}

/// The frequency plan `(f, r, m, L, K)` of the reference implementation.
/// Shortest segment: the shortest whose windows are not all zero.
const MIN_SEGMENT: usize = 3;

fn plan(n: usize, fs: f64, overlap: f64, s: &LpsdSettings) -> Vec<(f64, f64, f64, usize, usize)> {
    let nd = n as f64;
    let xov = 1.0 - overlap;
    let fmin = fs / nd * s.min_bins;
    let fmax = fs / 2.0;
    let fresmin = fs / nd;
    let freslim = fresmin * (1.0 + xov * (s.averages as f64 - 1.0));
    let logfact = (nd / 2.0).powf(1.0 / s.frequencies as f64) - 1.0;
    let mut out = Vec::new();
    let mut fi = fmin;
    while fi < fmax {
        let mut fres = fi * logfact;
        if fres <= freslim {
            fres = (fres * freslim).sqrt();
        }
        fres = fres.max(fresmin);
        let mut fbin = fi / fres;
        if fbin < s.min_bins {
            fbin = s.min_bins;
            fres = fi / fbin;
        }
        // At least 3 samples a segment: a symmetric Hann window of 2 is [0, 0], whose PSD is
        // 0/0 (the fuzz test found it at the top frequency with `min_bins` ≈ 1).
        let mut dftlen = (round_half_up(fs / fres) as usize).clamp(MIN_SEGMENT, n);
        let nseg = round_half_up((nd - dftlen as f64) / (xov * dftlen as f64) + 1.0) as usize;
        if nseg == 1 {
            dftlen = n;
        }
        fres = fs / dftlen as f64;
        fbin = fi / fres;
        out.push((fi, fres, fbin, dftlen, nseg.max(1)));
        fi += fres;
    }
    out
}

/// LPSD of `y` sampled at `fs_hz` (see the module docs).
///
/// # Errors
/// [`Error::InvalidParameter`] naming `frequencies` (< 2), `averages` (< 1), `min_bins`
/// (not ≥ 1), `overlap` (outside [0, 1)), `psll_db` (not in [13.3, 400]), `fs_hz` or
/// `samples` (fewer than 16).
pub fn lpsd(y: &[f64], fs_hz: f64, s: &LpsdSettings) -> Result<Lpsd> {
    if !(fs_hz.is_finite() && fs_hz > 0.0) {
        return Err(Error::invalid(
            "fs_hz",
            format!("must be finite and > 0, got {fs_hz}"),
        ));
    }
    if y.len() < 16 {
        return Err(Error::invalid(
            "samples",
            format!("LPSD needs at least 16 samples, got {}", y.len()),
        ));
    }
    if s.frequencies < 2 {
        return Err(Error::invalid("frequencies", "need at least 2 frequencies"));
    }
    if s.averages < 1 {
        return Err(Error::invalid("averages", "need at least 1 average"));
    }
    if !(s.min_bins.is_finite() && s.min_bins >= 1.0) {
        return Err(Error::invalid(
            "min_bins",
            format!("must be >= 1, got {}", s.min_bins),
        ));
    }
    if let LpsdWindow::Kaiser { psll_db } = s.window {
        // A Kaiser window of α = 0 is the rectangular one, whose side lobes are 13.26 dB
        // down: no Kaiser window has a higher side-lobe level (and Heinzel's fits give a
        // negative recommended overlap below ~11 dB).
        if !((MIN_PSLL_DB..=400.0).contains(&psll_db)) {
            return Err(Error::invalid(
                "psll_db",
                format!(
                    "must be in [{MIN_PSLL_DB}, 400] dB (the rectangular window, a Kaiser window \
                     of alpha = 0, already has its side lobes 13.3 dB down), got {psll_db}"
                ),
            ));
        }
    }
    let overlap = s.overlap.unwrap_or_else(|| s.window.recommended_overlap());
    if !(0.0..1.0).contains(&overlap) {
        return Err(Error::invalid(
            "overlap",
            format!("must be in [0, 1), got {overlap}"),
        ));
    }
    let n = y.len();
    let points = plan(n, fs_hz, overlap, s);
    let work: f64 = points
        .iter()
        .map(|&(_, _, _, l, _)| segments(n, l, overlap).0 as f64 * l as f64)
        .sum();
    if work > MAX_WORK {
        return Err(Error::invalid(
            "overlap",
            format!(
                "{overlap} on {n} samples means {work:.2e} multiply-adds over {} frequencies, \
                 more than the limit of {MAX_WORK:e}: lower the overlap or the number of \
                 frequencies",
                points.len()
            ),
        ));
    }
    // Data beyond 1e±100 are estimated at unit size and rescaled by k² (exact for the power
    // of two k): the periodograms square them.
    let (y, k) = crate::stats::rescaled_for_squares(y)?;
    let (y, scale2) = (&y[..], k * k);
    use rayon::prelude::*;
    let rows: Vec<(f64, f64, f64, usize)> = points
        .par_iter()
        .map(|&(_, _, m, l, _)| segment_average(y, fs_hz, m, l, overlap, s.window))
        .collect();
    let mut out = Lpsd {
        frequency_hz: Vec::with_capacity(points.len()),
        psd: Vec::with_capacity(points.len()),
        psd_std: Vec::with_capacity(points.len()),
        resolution_hz: Vec::with_capacity(points.len()),
        segment_len: Vec::with_capacity(points.len()),
        averages: Vec::with_capacity(points.len()),
        enbw_hz: Vec::with_capacity(points.len()),
        overlap,
    };
    // `k`: the segments actually averaged (the plan's K can differ by rounding).
    for (&(f, r, _, l, _), &(g, sd, enbw, k)) in points.iter().zip(&rows) {
        out.frequency_hz.push(f);
        out.psd.push(g * scale2);
        out.psd_std.push((k >= 2).then_some(sd * scale2));
        out.resolution_hz.push(r);
        out.segment_len.push(l);
        out.averages.push(k);
        out.enbw_hz.push(enbw);
    }
    Ok(out)
}

/// Most multiply-adds of one LPSD (segments × segment length, summed over the frequencies):
/// about 12 s on this project's 2-core machine (1.58e10 of them, overlap 0.99995 on 1e5
/// samples, took 18.4 s with `gfins psd --log-frequency 50`).
pub const MAX_WORK: f64 = 1e10;

/// Number of segments of length `l` and their spacing (as the reference implementation), at
/// most one segment per sample of shift: an overlap so close to 1 that the spacing falls below
/// a sample would only repeat the last segment (the reference's rounding clamps them there).
fn segments(n: usize, l: usize, overlap: f64) -> (usize, f64) {
    let ovfact = 1.0 / (1.0 - overlap);
    let navg =
        (round_half_up((n - l) as f64 * ovfact / l as f64 + 1.0) as usize).clamp(1, n - l + 1);
    let shift = if navg == 1 {
        1.0
    } else {
        ((n - l) as f64 / (navg - 1) as f64).max(1.0)
    };
    (navg, shift)
}

/// `(G, sd, ENBW, K)` at fractional bin `m` of segments of length `l`.
fn segment_average(
    y: &[f64],
    fs: f64,
    m: f64,
    l: usize,
    overlap: f64,
    window: LpsdWindow,
) -> (f64, f64, f64, usize) {
    let w = window.coefficients(l);
    let s1: f64 = w.iter().sum();
    let s2: f64 = w.iter().map(|v| v * v).sum();
    // DFT kernel w_n·e^{2πi m n/l}, by angle (no recurrence: exact to rounding per term).
    let step = 2.0 * std::f64::consts::PI * m / l as f64;
    let (cr, ci): (Vec<f64>, Vec<f64>) = w
        .iter()
        .enumerate()
        .map(|(k, wk)| {
            let (sn, cs) = (step * k as f64).sin_cos();
            (wk * cs, wk * sn)
        })
        .unzip();
    let (navg, shift) = segments(y.len(), l, overlap);
    let (mut mean, mut m2) = (0.0, 0.0);
    let mut start = 0.0;
    for j in 0..navg {
        let i0 = (round_half_up(start) as usize).min(y.len() - l);
        start += shift;
        let seg = &y[i0..i0 + l];
        let mu = seg.iter().sum::<f64>() / l as f64;
        let (mut re, mut im) = (0.0, 0.0);
        for k in 0..l {
            let x = seg[k] - mu;
            re += cr[k] * x;
            im += ci[k] * x;
        }
        let p = re * re + im * im;
        // Welford's running mean and sum of squared deviations.
        let d = p - mean;
        mean += d / (j + 1) as f64;
        m2 += d * (p - mean);
    }
    let norm = 2.0 / (fs * s2);
    let sd = (m2 / navg as f64).sqrt() * norm;
    (mean * norm, sd, fs * s2 / (s1 * s1), navg)
}
