//! Log-spaced frequency bands: a budget's spectra averaged onto at most N bands, so that long
//! records give outputs of a readable size.
//!
//! The record's bins `f_k = k/T` (each standing for `[f_k − Δf/2, f_k + Δf/2]`) are assigned
//! to N bands of equal width in log f spanning `[Δf/2, f_K + Δf/2]`; each non-empty band
//! reports the plain mean of its bins' PSD values (the exact average of the one-sided PSD over
//! the band, since the bins are equally wide) and the mean of their frequencies, with its
//! edges `[f_first − Δf/2, f_last + Δf/2]`. At low frequency, where a band is narrower than a
//! bin, bands are empty and dropped: every bin there is its own band, so a budget has at most
//! N points and never fewer than N unless it has fewer bins.

use super::{Axes, NoiseBudget};

/// Default number of bands for records with more than [`AUTO_BANDS_ABOVE_BINS`] bins.
pub const AUTO_BANDS: usize = 4096;

/// Records with more bins than this are banded by default (the paper's records, 5 000 and
/// 25 000 bins, are not).
pub const AUTO_BANDS_ABOVE_BINS: usize = 65_536;

/// Which bins fall in which band: `(first, last)` bin indices (inclusive) per non-empty band.
pub(crate) fn band_ranges(freq: &[f64], resolution_hz: f64, points: usize) -> Vec<(usize, usize)> {
    let k = freq.len();
    if k == 0 {
        return Vec::new();
    }
    let lo = 0.5 * resolution_hz;
    let hi = freq[k - 1] + 0.5 * resolution_hz;
    let span = (hi / lo).ln();
    let band_of =
        |f: f64| ((points as f64 * (f / lo).ln() / span).floor() as usize).min(points - 1);
    // The band index is non-decreasing in f: each band's last bin by bisection (~20
    // logarithms a band instead of one a bin).
    let mut ranges: Vec<(usize, usize)> = Vec::new();
    let mut i = 0;
    while i < k {
        let b = band_of(freq[i]);
        let end = i + freq[i..].partition_point(|&f| band_of(f) <= b);
        ranges.push((i, end - 1));
        i = end;
    }
    ranges
}

fn average_psd_of_asd(asd: &[f64], ranges: &[(usize, usize)]) -> Vec<f64> {
    ranges
        .iter()
        .map(|&(a, b)| {
            let sum: f64 = asd[a..=b].iter().map(|v| v * v).sum();
            (sum / (b - a + 1) as f64).sqrt()
        })
        .collect()
}

/// Where a budget's spectra are made ([`super::Predictor::budget_with_options`]): on every
/// bin of the record, or as the plain means of each band's bins, summed as they are made, so
/// that no spectrum of the record's length exists.
pub(crate) struct SpectralGrid {
    bins: usize,
    bands: Option<Bands>,
}

/// The bands of a [`SpectralGrid`]: their bins, mean frequencies and edges.
pub(crate) struct Bands {
    /// `(first, last)` bin per band (inclusive).
    pub(crate) ranges: Vec<(usize, usize)>,
    /// The mean of each band's bin frequencies, and its edges (Hz).
    pub(crate) frequency_hz: Vec<f64>,
    pub(crate) lower_hz: Vec<f64>,
    pub(crate) upper_hz: Vec<f64>,
    /// The number of bands asked for.
    pub(crate) points: usize,
}

impl Bands {
    /// At most `points` log-spaced bands over the bins `freq` of width `resolution_hz`.
    fn new(freq: &[f64], resolution_hz: f64, points: usize) -> Self {
        let ranges = band_ranges(freq, resolution_hz, points);
        let half = 0.5 * resolution_hz;
        Bands {
            frequency_hz: ranges
                .iter()
                .map(|&(a, b)| freq[a..=b].iter().sum::<f64>() / (b - a + 1) as f64)
                .collect(),
            lower_hz: ranges.iter().map(|&(a, _)| freq[a] - half).collect(),
            upper_hz: ranges.iter().map(|&(_, b)| freq[b] + half).collect(),
            ranges,
            points,
        }
    }
}

impl SpectralGrid {
    /// The grid of a budget over the bins `freq` (width `resolution_hz`) kept as `points`
    /// asks ([`FrequencyPoints::bands`]): every bin unless there are more than the bands.
    pub(crate) fn new(freq: &[f64], resolution_hz: f64, points: FrequencyPoints) -> Self {
        let bands = points
            .bands(freq.len())
            .map(|n| n.max(1))
            .filter(|&n| freq.len() > n)
            .map(|n| Bands::new(freq, resolution_hz, n));
        SpectralGrid {
            bins: freq.len(),
            bands,
        }
    }

    /// The bands, or `None` for every bin.
    pub(crate) fn bands(&self) -> Option<&Bands> {
        self.bands.as_ref()
    }

    /// The number of points of a spectrum on this grid.
    pub(crate) fn len(&self) -> usize {
        self.bands.as_ref().map_or(self.bins, |b| b.ranges.len())
    }

    /// The spectrum whose value at bin `i` (0-based) is `at(i)`: per bin, or each band's mean
    /// (bands in parallel).
    pub(crate) fn make(&self, at: impl Fn(usize) -> f64 + Sync) -> Vec<f64> {
        use rayon::prelude::*;
        match &self.bands {
            None => (0..self.bins).map(at).collect(),
            Some(b) => b
                .ranges
                .par_iter()
                .with_min_len(64)
                .map(|&(lo, hi)| (lo..=hi).map(&at).sum::<f64>() / (hi - lo + 1) as f64)
                .collect(),
        }
    }

    /// `v` (one value per bin) on this grid: itself, or its band means.
    pub(crate) fn of_bins(&self, v: Vec<f64>) -> Vec<f64> {
        match self.bands {
            None => v,
            Some(_) => self.make(|i| v[i]),
        }
    }
}

impl NoiseBudget {
    /// A copy with the per-bin spectra left empty (they are replaced by their band averages).
    fn clone_without_spectra(&self) -> NoiseBudget {
        let empty = || Axes::from_fn(|_| Vec::new());
        NoiseBudget {
            frequency_hz: Vec::new(),
            frequency_band_lower_hz: None,
            frequency_band_upper_hz: None,
            accelerometer_asd: Vec::new(),
            accelerometer_components: Vec::new(),
            angular_acceleration_asd: empty(),
            angular_velocity_asd: empty(),
            linear_acceleration_asd: empty(),
            linear_acceleration_direct_asd: empty(),
            linear_acceleration_leakage_asd: empty(),
            linear_acceleration_motion_asd: None,
            tau_s: self.tau_s.clone(),
            linear_acceleration_adev: self.linear_acceleration_adev.clone(),
            angular_velocity_adev: self.angular_velocity_adev.clone(),
            angular_acceleration_adev: self.angular_acceleration_adev.clone(),
            adev_intervals: self.adev_intervals.clone(),
            leakage_crossover_hz: self.leakage_crossover_hz.clone(),
            leakage_onset_s: self.leakage_onset_s.clone(),
            time_s: self.time_s.clone(),
            position_error_p95_m: self.position_error_p95_m.clone(),
            position_error_p50_m: self.position_error_p50_m.clone(),
            position_error_direct_p95_m: self.position_error_direct_p95_m.clone(),
            position_error_includes_leakage: self.position_error_includes_leakage,
            position_error_non_gaussian_from_s: self.position_error_non_gaussian_from_s.clone(),
            velocity_error_p95_m_s: self.velocity_error_p95_m_s.clone(),
            velocity_error_p50_m_s: self.velocity_error_p50_m_s.clone(),
            velocity_error_direct_p95_m_s: self.velocity_error_direct_p95_m_s.clone(),
            velocity_error_non_gaussian_from_s: self.velocity_error_non_gaussian_from_s.clone(),
            position_error_tilt_p95_m: self.position_error_tilt_p95_m.clone(),
            orientation_error_p95_rad: self.orientation_error_p95_rad.clone(),
            position_error_mean_m: self.position_error_mean_m.clone(),
            linear_analysis_valid_until_s: self.linear_analysis_valid_until_s.clone(),
            position_error_p95_reaches_1m_s: self.position_error_p95_reaches_1m_s.clone(),
            orientation_error_p95_reaches_2pi_s: self.orientation_error_p95_reaches_2pi_s.clone(),
            angular_velocity_record_rms: self.angular_velocity_record_rms.clone(),
            feedback_index: self.feedback_index,
            warnings: self.warnings.clone(),
            contributions: Vec::new(),
            inputs: self.inputs.clone(),
        }
    }

    /// The budget with its spectra averaged onto at most `points` log-spaced bands (see the
    /// module docs); Allan deviations, bounds and crossovers (computed on every bin) are
    /// unchanged. Band edges are in `frequency_band_lower_hz` / `frequency_band_upper_hz`
    /// and `inputs.frequency_points` records `points`. A budget with no more bins than
    /// `points` is returned as it is.
    ///
    /// # Panics
    /// Never; `points = 0` is treated as 1.
    pub fn banded(self, points: usize) -> NoiseBudget {
        let points = points.max(1);
        if self.frequency_hz.len() <= points || self.frequency_band_lower_hz.is_some() {
            return self;
        }
        let mut out = self.clone_without_spectra();
        let df = self.inputs.resolution_hz;
        let ranges = band_ranges(&self.frequency_hz, df, points);
        let f = &self.frequency_hz;
        out.frequency_hz = ranges
            .iter()
            .map(|&(a, b)| f[a..=b].iter().sum::<f64>() / (b - a + 1) as f64)
            .collect();
        out.frequency_band_lower_hz = Some(ranges.iter().map(|&(a, _)| f[a] - 0.5 * df).collect());
        out.frequency_band_upper_hz = Some(ranges.iter().map(|&(_, b)| f[b] + 0.5 * df).collect());
        let avg = |v: &[f64]| average_psd_of_asd(v, &ranges);
        let axes = |a: &Axes<Vec<f64>>| Axes::from_fn(|i| avg(a.get(i)));
        out.accelerometer_asd = avg(&self.accelerometer_asd);
        out.accelerometer_components = self
            .accelerometer_components
            .iter()
            .map(|c| super::AccelerometerComponent {
                name: c.name.clone(),
                asd: avg(&c.asd),
            })
            .collect();
        out.angular_acceleration_asd = axes(&self.angular_acceleration_asd);
        out.angular_velocity_asd = axes(&self.angular_velocity_asd);
        out.linear_acceleration_asd = axes(&self.linear_acceleration_asd);
        out.linear_acceleration_direct_asd = axes(&self.linear_acceleration_direct_asd);
        out.linear_acceleration_leakage_asd = axes(&self.linear_acceleration_leakage_asd);
        out.linear_acceleration_motion_asd = self.linear_acceleration_motion_asd.as_ref().map(axes);
        // The contributions' PSDs (signed: a leakage cross term can be negative) by the
        // same plain means, so that they still add up to the total's band by band.
        let mean_psd = |v: &[f64]| -> Vec<f64> {
            ranges
                .iter()
                .map(|&(a, b)| v[a..=b].iter().sum::<f64>() / (b - a + 1) as f64)
                .collect()
        };
        let psd_axes =
            |a: &Option<Axes<Vec<f64>>>| a.as_ref().map(|a| Axes::from_fn(|i| mean_psd(a.get(i))));
        out.contributions = self
            .contributions
            .iter()
            .map(|c| super::Contribution {
                name: c.name.clone(),
                kind: c.kind,
                model: c.model.clone(),
                common_mode: c.common_mode,
                linear_acceleration_psd: psd_axes(&c.linear_acceleration_psd),
                angular_acceleration_psd: psd_axes(&c.angular_acceleration_psd),
                angular_velocity_psd: psd_axes(&c.angular_velocity_psd),
                linear_acceleration_avar: c.linear_acceleration_avar.clone(),
                angular_acceleration_avar: c.angular_acceleration_avar.clone(),
                angular_velocity_avar: c.angular_velocity_avar.clone(),
                position_error_p95_m: c.position_error_p95_m.clone(),
                orientation_error_p95_rad: c.orientation_error_p95_rad.clone(),
            })
            .collect();
        out.inputs.frequency_points = Some(points);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every bin lands in exactly one band, in order, bands never exceed `points`, and at
    /// high frequency a band holds about `f·(ratio − 1)/Δf` bins.
    #[test]
    fn bands_partition_the_bins() {
        let df = 1e-3;
        let freq: Vec<f64> = (1..=200_000).map(|k| k as f64 * df).collect();
        for points in [1usize, 10, 500, 4096] {
            let r = band_ranges(&freq, df, points);
            assert!(r.len() <= points, "{points}: {} bands", r.len());
            assert_eq!(r[0].0, 0);
            assert_eq!(r.last().unwrap().1, freq.len() - 1);
            for w in r.windows(2) {
                assert_eq!(w[0].1 + 1, w[1].0);
            }
        }
        let r = band_ranges(&freq, df, 500);
        let ratio = ((freq[199_999] + 0.5 * df) / (0.5 * df)).powf(1.0 / 500.0);
        let (a, b) = r[r.len() - 2];
        let expected = freq[a] * (ratio - 1.0) / df;
        let got = (b - a + 1) as f64;
        assert!((got / expected - 1.0).abs() < 0.01, "{got} vs {expected}");
    }
}

/// How many points a budget's spectra keep in an output (`--frequency-points`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FrequencyPoints {
    /// Every bin up to [`AUTO_BANDS_ABOVE_BINS`], [`AUTO_BANDS`] bands above.
    #[default]
    Auto,
    /// Every bin.
    All,
    /// At most this many log-spaced bands.
    Bands(usize),
}

impl std::str::FromStr for FrequencyPoints {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "auto" => Ok(FrequencyPoints::Auto),
            "all" => Ok(FrequencyPoints::All),
            _ => match s.parse::<usize>() {
                Ok(n) if n >= 1 => Ok(FrequencyPoints::Bands(n)),
                _ => Err(format!(
                    "expected a number of bands >= 1, `all` or `auto`, got `{s}`"
                )),
            },
        }
    }
}

impl FrequencyPoints {
    /// Number of bands for a budget of `bins` bins (`None`: every bin).
    pub fn bands(self, bins: usize) -> Option<usize> {
        match self {
            FrequencyPoints::All => None,
            FrequencyPoints::Bands(n) => Some(n),
            FrequencyPoints::Auto => (bins > AUTO_BANDS_ABOVE_BINS).then_some(AUTO_BANDS),
        }
    }
}
