//! The record: sample rate and duration of the data a prediction is for.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// A record of `duration_s` seconds sampled at `sample_rate_hz`.
///
/// The record sets the frequency grid of every spectrum gfins computes: bins at
/// `f_k = k / duration_s` for `k = 1 ..= floor(sample_rate_hz * duration_s / 2)`.
///
/// Its fields are private: a `Record` exists only validated ([`Record::new`]), also when it is
/// read back from a saved output (deserialising goes through [`Record::new`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RecordFields")]
pub struct Record {
    sample_rate_hz: f64,
    duration_s: f64,
}

/// The serialised form of a [`Record`], validated on the way in.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RecordFields {
    sample_rate_hz: f64,
    duration_s: f64,
}

impl TryFrom<RecordFields> for Record {
    type Error = Error;
    fn try_from(r: RecordFields) -> Result<Self> {
        Record::new(r.sample_rate_hz, r.duration_s)
    }
}

/// The largest number of positive-frequency bins a prediction may use (2^23). A prediction
/// peaks near 360 bytes per bin (the convolution's zero-padded transforms, the spectra of every
/// output, the quadrature grids), so this bounds memory near 3 GB: measured 3.0 GB peak
/// resident for `gfins predict` of a white model at fs = 1 Hz, T = 2^24 s (docs/limits.md).
pub const MAX_BINS: u64 = 1 << 23;

/// Largest memory a simulation, a sweep or a tolerance analysis may plan for, bytes (8 GiB):
/// each one's estimate (for the simulator [`crate::simulate::memory_estimate_bytes`]) is
/// checked against it before anything is allocated.
pub const MAX_MEMORY_BYTES: u64 = 8 << 30;

impl Record {
    /// A validated record: fs > 0, T ≥ 2/fs, both finite.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `sample_rate_hz` or `duration_s`.
    pub fn new(sample_rate_hz: f64, duration_s: f64) -> Result<Self> {
        if !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0) {
            return Err(Error::invalid(
                "sample_rate_hz",
                format!(
                    "must be a finite number > 0 Hz, got {}",
                    crate::error::num(sample_rate_hz)
                ),
            ));
        }
        if !(duration_s.is_finite() && duration_s > 0.0) {
            return Err(Error::invalid(
                "duration_s",
                format!(
                    "must be a finite number > 0 s, got {}",
                    crate::error::num(duration_s)
                ),
            ));
        }
        if duration_s * sample_rate_hz < 2.0 * (1.0 - 1e-12) {
            return Err(Error::invalid(
                "duration_s",
                format!(
                    "record of {} s at {} Hz holds fewer than 2 samples (need duration_s >= \
                     2/sample_rate_hz = {} s)",
                    crate::error::num(duration_s),
                    crate::error::num(sample_rate_hz),
                    crate::error::num(2.0 / sample_rate_hz)
                ),
            ));
        }
        Ok(Record {
            sample_rate_hz,
            duration_s,
        })
    }

    /// Sample rate fs in Hz.
    pub fn sample_rate_hz(&self) -> f64 {
        self.sample_rate_hz
    }

    /// Record length T in s.
    pub fn duration_s(&self) -> f64 {
        self.duration_s
    }

    /// Nyquist frequency fs/2 in Hz.
    pub fn nyquist_hz(&self) -> f64 {
        0.5 * self.sample_rate_hz
    }

    /// Frequency resolution 1/T in Hz.
    pub fn resolution_hz(&self) -> f64 {
        1.0 / self.duration_s
    }

    /// Number of samples, floor(fs·T).
    pub fn samples(&self) -> u64 {
        (self.sample_rate_hz * self.duration_s + 1e-9).floor() as u64
    }

    /// Number of positive-frequency bins k = 1..=K with K = floor(fs·T/2).
    ///
    /// # Errors
    /// [`Error::TooLarge`] when K exceeds [`MAX_BINS`]; nothing is allocated before this check.
    pub fn bins(&self) -> Result<usize> {
        let k = (0.5 * self.sample_rate_hz * self.duration_s + 1e-9).floor();
        if k > MAX_BINS as f64 {
            return Err(Error::TooLarge {
                unit: "points",
                what: format!(
                    "the frequency grid of a {} s record at {} Hz",
                    self.duration_s, self.sample_rate_hz
                ),
                needed: k.min(u64::MAX as f64) as u64,
                limit: MAX_BINS,
                hint: "lower `sample_rate_hz` or `duration_s`".into(),
            });
        }
        Ok(k as usize)
    }

    /// Checks that an averaging time is supported by the record: 1/fs ≤ τ ≤ T/2.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `tau_s`.
    pub fn check_tau(&self, tau_s: f64) -> Result<()> {
        let lo = 1.0 / self.sample_rate_hz;
        let hi = 0.5 * self.duration_s;
        if !(tau_s.is_finite() && tau_s >= lo * (1.0 - 1e-9) && tau_s <= hi * (1.0 + 1e-9)) {
            return Err(Error::invalid(
                "tau_s",
                format!(
                    "tau {} s is outside what the record supports: [1/fs, T/2] = [{}, {}] s",
                    crate::error::num(tau_s),
                    crate::error::num(lo),
                    crate::error::num(hi)
                ),
            ));
        }
        Ok(())
    }

    /// The averaging times of a prediction or a simulation on this record: `tau_s`, or
    /// [`Self::default_taus`] when None; each checked by [`Self::check_tau`].
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `tau_s` for an empty list or a τ outside
    /// `[1/fs, T/2]`.
    pub fn averaging_times(&self, tau_s: Option<&[f64]>) -> Result<Vec<f64>> {
        let taus = match tau_s {
            Some([]) => {
                return Err(Error::invalid(
                    "tau_s",
                    "the list of averaging times is empty",
                ))
            }
            Some(t) => t.to_vec(),
            None => self.default_taus(),
        };
        for &t in &taus {
            self.check_tau(t)?;
        }
        Ok(taus)
    }

    /// ~120 log-spaced sample indices from 1 to N − 1 (unique), the times at which position
    /// and orientation errors are reported (by `predict` and `simulate` alike).
    pub fn output_indices(&self) -> Vec<usize> {
        let n = self.samples().max(2) as usize;
        let mut idx: Vec<usize> = (0..=120)
            .map(|i| ((n - 1) as f64).powf(i as f64 / 120.0).round() as usize)
            .filter(|&i| i >= 1)
            .collect();
        idx.dedup();
        idx
    }

    /// The times of [`Self::output_indices`], s.
    pub fn output_times_s(&self) -> Vec<f64> {
        self.output_indices()
            .iter()
            .map(|&i| i as f64 / self.sample_rate_hz)
            .collect()
    }

    /// Default averaging times: 1-2-5 steps per decade from 1/fs to T/4 (at least one).
    pub fn default_taus(&self) -> Vec<f64> {
        let lo = 1.0 / self.sample_rate_hz;
        let hi = 0.25 * self.duration_s;
        let mut out = Vec::new();
        let mut decade = 10f64.powf(lo.log10().floor() - 1.0);
        while decade <= hi * 10.0 {
            for m in [1.0, 2.0, 5.0] {
                let t = decade * m;
                if t >= lo * (1.0 - 1e-9) && t <= hi * (1.0 + 1e-9) {
                    out.push(t);
                }
            }
            decade *= 10.0;
        }
        if out.is_empty() {
            out.push(lo);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn averaging_times_default_and_refuse_by_one_rule() {
        let r = Record::new(10.0, 100.0).unwrap();
        assert_eq!(r.averaging_times(None).unwrap(), r.default_taus());
        assert_eq!(
            r.averaging_times(Some(&[0.1, 50.0])).unwrap(),
            vec![0.1, 50.0]
        );
        for (bad, needle) in [
            (&[][..], "the list of averaging times is empty"),
            (
                &[0.06][..],
                "tau 0.06 s is outside what the record supports",
            ),
            (&[50.1][..], "tau 50.1 s is outside"),
            (&[f64::NAN][..], "tau NaN s is outside"),
        ] {
            let e = r.averaging_times(Some(bad)).unwrap_err().to_string();
            assert!(
                e.starts_with("invalid tau_s: ") && e.contains(needle),
                "{e}"
            );
        }
    }
}
