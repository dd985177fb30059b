use std::path::Path;

use serde::{Deserialize, Serialize};

use super::Psd;
use crate::error::{Error, Result};

/// What a [`MeasuredSpectrum`] does outside the frequencies it was measured at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Extrapolation {
    /// Outside the data the spectrum is undefined; asking for it is an error.
    #[default]
    None,
    /// Continue the log-log slope of the first (below) or last (above) segment.
    PowerLaw,
}

/// A measured one-sided PSD, interpolated linearly in log(f)–log(G).
///
/// Fields are private: the points are always validated ([`MeasuredSpectrum::new`]), also when
/// read back from a saved output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "MeasuredFields")]
pub struct MeasuredSpectrum {
    source: String,
    frequency_hz: Vec<f64>,
    psd: Vec<f64>,
    extrapolate: Extrapolation,
    /// Standard deviation of each PSD value, when the file gives one (`psd_std`; null at a
    /// point where it is unknown, e.g. an LPSD frequency of one average).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    psd_std: Option<Vec<Option<f64>>>,
    #[serde(skip)]
    ln_f: Vec<f64>,
    #[serde(skip)]
    ln_g: Vec<f64>,
}

#[derive(Deserialize)]
struct MeasuredFields {
    source: String,
    frequency_hz: Vec<f64>,
    psd: Vec<f64>,
    extrapolate: Extrapolation,
    #[serde(default)]
    psd_std: Option<Vec<Option<f64>>>,
}

impl TryFrom<MeasuredFields> for MeasuredSpectrum {
    type Error = Error;
    fn try_from(m: MeasuredFields) -> Result<Self> {
        let s = MeasuredSpectrum::new(m.source, m.frequency_hz, m.psd, m.extrapolate)?;
        match m.psd_std {
            Some(v) => s.with_psd_std(v),
            None => Ok(s),
        }
    }
}

impl MeasuredSpectrum {
    /// The file it came from (for messages and the `inputs` echo).
    pub fn source(&self) -> &str {
        &self.source
    }

    /// Measured frequencies in Hz, strictly increasing, > 0.
    pub fn frequency_hz(&self) -> &[f64] {
        &self.frequency_hz
    }

    /// Measured PSD in `[unit]²/Hz`, > 0.
    pub fn psd_values(&self) -> &[f64] {
        &self.psd
    }

    /// Standard deviation of each PSD value (`psd_std` of an LPSD output), if known. The engine
    /// uses the PSD values; the uncertainty is kept for the user (and the `inputs` echo).
    /// `None` at a point where it is unknown.
    pub fn psd_std(&self) -> Option<&[Option<f64>]> {
        self.psd_std.as_deref()
    }

    /// The same spectrum with a standard deviation per point.
    ///
    /// # Errors
    /// [`Error::Parse`] naming the source when the length differs or a value is not finite and
    /// ≥ 0.
    pub fn with_psd_std(mut self, std: Vec<Option<f64>>) -> Result<Self> {
        if std.len() != self.psd.len() {
            return Err(Error::parse(
                &self.source,
                format!(
                    "{} PSD values but {} psd_std values",
                    self.psd.len(),
                    std.len()
                ),
            ));
        }
        if let Some(i) = std
            .iter()
            .position(|v| v.is_some_and(|v| !(v.is_finite() && v >= 0.0)))
        {
            return Err(Error::parse(
                format!("{}: point {}", self.source, i + 1),
                format!(
                    "psd_std must be finite and >= 0, got {}",
                    std[i].unwrap_or(f64::NAN)
                ),
            ));
        }
        self.psd_std = Some(std);
        Ok(self)
    }

    /// Behaviour outside [`Self::frequency_hz`].
    pub fn extrapolate(&self) -> Extrapolation {
        self.extrapolate
    }

    /// From frequency/PSD pairs. `source` names them in error messages.
    ///
    /// # Errors
    /// [`Error::Parse`] naming `source` and the 1-based point when a frequency is not finite,
    /// not > 0 or not increasing, or a PSD value is not finite or not > 0; or with fewer than
    /// two points.
    pub fn new(
        source: impl Into<String>,
        frequency_hz: Vec<f64>,
        psd: Vec<f64>,
        extrapolate: Extrapolation,
    ) -> Result<Self> {
        let source = source.into();
        Self::check(&source, &frequency_hz, &psd, |i| format!("point {}", i + 1))?;
        Ok(Self::build(source, frequency_hz, psd, extrapolate))
    }

    fn build(source: String, f: Vec<f64>, g: Vec<f64>, extrapolate: Extrapolation) -> Self {
        let ln_f = f.iter().map(|x| x.ln()).collect();
        let ln_g = g.iter().map(|x| x.ln()).collect();
        MeasuredSpectrum {
            source,
            frequency_hz: f,
            psd: g,
            extrapolate,
            psd_std: None,
            ln_f,
            ln_g,
        }
    }

    fn check(source: &str, f: &[f64], g: &[f64], at: impl Fn(usize) -> String) -> Result<()> {
        if f.len() != g.len() {
            return Err(Error::parse(
                source,
                format!("{} frequencies but {} PSD values", f.len(), g.len()),
            ));
        }
        if f.len() < 2 {
            return Err(Error::parse(
                source,
                format!(
                    "a measured spectrum needs at least 2 points, got {}",
                    f.len()
                ),
            ));
        }
        for i in 0..f.len() {
            if !(f[i].is_finite() && f[i] > 0.0) {
                return Err(Error::parse(
                    format!("{source}: {}", at(i)),
                    format!("frequency_hz must be finite and > 0, got {}", f[i]),
                ));
            }
            if i > 0 && f[i] <= f[i - 1] {
                return Err(Error::parse(
                    format!("{source}: {}", at(i)),
                    format!(
                        "frequency_hz must increase strictly, got {} after {}",
                        f[i],
                        f[i - 1]
                    ),
                ));
            }
            if !(g[i].is_finite() && g[i] > 0.0) {
                return Err(Error::parse(
                    format!("{source}: {}", at(i)),
                    format!(
                        "spectral density must be finite and > 0 (log-log interpolation), got {}",
                        g[i]
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Reads a CSV file with a header row holding `frequency_hz` and exactly one of `asd`
    /// (`[unit]/√Hz`) or `psd` (`[unit]²/Hz`); other columns are ignored.
    ///
    /// # Errors
    /// [`Error::Io`] if unreadable; [`Error::Parse`] naming `file:line` for a bad header, a
    /// cell that is not a number, or a value rejected by [`MeasuredSpectrum::new`].
    pub fn from_csv(path: &Path, extrapolate: Extrapolation) -> Result<Self> {
        let text = crate::files::read_text(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let name = path.display().to_string();
        let mut rdr = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .comment(Some(b'#'))
            .from_reader(text.as_bytes());
        let header = rdr
            .headers()
            .map_err(|e| Error::parse(&name, format!("cannot read the header: {e}")))?
            .clone();
        let col = |n: &str| header.iter().position(|h| h == n);
        if col("frequency_hz").is_none() {
            if let (Some(q), Some(x), Some(v)) = (col("quantity"), col("x"), col("value")) {
                return Self::from_long_form(&name, &mut rdr, (q, x, v), extrapolate);
            }
        }
        let fcol = col("frequency_hz").ok_or_else(|| {
            Error::parse(
                format!("{name}:1"),
                format!(
                    "header must have a `frequency_hz` column, found [{}]",
                    header.iter().collect::<Vec<_>>().join(", ")
                ),
            )
        })?;
        let (vcol, is_asd) = match (col("asd"), col("psd")) {
            (Some(a), None) => (a, true),
            (None, Some(p)) => (p, false),
            (Some(_), Some(_)) => {
                return Err(Error::parse(
                    format!("{name}:1"),
                    "header has both `asd` and `psd` columns: give exactly one",
                ))
            }
            (None, None) => {
                return Err(Error::parse(
                    format!("{name}:1"),
                    "header must have an `asd` (unit/sqrt(Hz)) or a `psd` (unit^2/Hz) column",
                ))
            }
        };
        let scol = col("psd_std");
        let mut f = Vec::new();
        let mut g = Vec::new();
        let mut sd = Vec::new();
        let mut lines = Vec::new();
        for rec in rdr.records() {
            let rec = rec.map_err(|e| {
                let line = e.position().map(|p| p.line()).unwrap_or(0);
                Error::parse(format!("{name}:{line}"), format!("{e}"))
            })?;
            let line = rec.position().map(|p| p.line()).unwrap_or(0);
            let cell = |c: usize, what: &str| -> Result<f64> {
                let s = rec.get(c).unwrap_or("");
                s.parse::<f64>().map_err(|_| {
                    Error::parse(
                        format!("{name}:{line}"),
                        format!("{what} `{s}` is not a number"),
                    )
                })
            };
            f.push(cell(fcol, "frequency_hz")?);
            let v = cell(vcol, if is_asd { "asd" } else { "psd" })?;
            if is_asd && !(v.is_finite() && v > 0.0) {
                return Err(Error::parse(
                    format!("{name}:{line}"),
                    format!("asd must be finite and > 0, got {v}"),
                ));
            }
            g.push(if is_asd { v * v } else { v });
            if let Some(c) = scol {
                // An empty cell: unknown at this point (an LPSD frequency of one average).
                sd.push(if rec.get(c).unwrap_or("").trim().is_empty() {
                    None
                } else {
                    Some(cell(c, "psd_std")?)
                });
            }
            lines.push(line);
        }
        Self::check(&name, &f, &g, |i| format!("line {}", lines[i])).map_err(|e| match e {
            Error::Parse { location, message } => Error::Parse {
                location: location.replacen(": line ", ":", 1),
                message,
            },
            other => other,
        })?;
        let m = Self::build(name, f, g, extrapolate);
        if scol.is_some() {
            m.with_psd_std(sd)
        } else {
            Ok(m)
        }
    }

    /// The long-form CSV of a `gfins psd` output (`quantity,axis,x_name,x,value,unit`): the
    /// `psd` rows over `frequency_hz`, and `psd_std` when present.
    fn from_long_form(
        name: &str,
        rdr: &mut csv::Reader<&[u8]>,
        (q, x, v): (usize, usize, usize),
        extrapolate: Extrapolation,
    ) -> Result<Self> {
        let (mut f, mut g, mut sd, mut fs) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for rec in rdr.records() {
            let rec = rec.map_err(|e| {
                let line = e.position().map(|p| p.line()).unwrap_or(0);
                Error::parse(format!("{name}:{line}"), format!("{e}"))
            })?;
            let line = rec.position().map(|p| p.line()).unwrap_or(0);
            let num = |c: usize| -> Result<f64> {
                let s = rec.get(c).unwrap_or("");
                s.parse::<f64>().map_err(|_| {
                    Error::parse(format!("{name}:{line}"), format!("`{s}` is not a number"))
                })
            };
            match rec.get(q).unwrap_or("") {
                "psd" => {
                    f.push(num(x)?);
                    g.push(num(v)?);
                }
                "psd_std" => {
                    fs.push(num(x)?);
                    sd.push(num(v)?);
                }
                _ => {}
            }
        }
        if f.is_empty() {
            return Err(Error::parse(
                format!("{name}:1"),
                "a long-form CSV (quantity,axis,x_name,x,value,unit) needs `psd` rows (the CSV \
                 report of a PSD estimate, `report::PsdReport`)",
            ));
        }
        let m = Self::new(name, f, g, extrapolate)?;
        if fs.is_empty() {
            return Ok(m);
        }
        // psd_std rows are written where the std is known (an LPSD point of one average has
        // none): each must be at a psd row's frequency, in order.
        let mut std = vec![None; m.frequency_hz.len()];
        let mut j = 0;
        for (f, v) in fs.iter().zip(&sd) {
            match m.frequency_hz[j..]
                .iter()
                .position(|g| g.to_bits() == f.to_bits())
            {
                Some(k) => {
                    j += k;
                    std[j] = Some(*v);
                    j += 1;
                }
                None => {
                    return Err(Error::parse(
                        name,
                        format!(
                            "a psd_std row at {f:e} Hz is not at a psd row's frequency (or is \
                             out of order)"
                        ),
                    ))
                }
            }
        }
        m.with_psd_std(std)
    }

    /// Lowest measured frequency in Hz.
    pub fn f_first_hz(&self) -> f64 {
        self.frequency_hz[0]
    }

    /// Highest measured frequency in Hz.
    pub fn f_last_hz(&self) -> f64 {
        *self.frequency_hz.last().expect("at least two points")
    }

    /// Log-log slope of the first segment (the PSD exponent continued below the data).
    pub fn low_slope(&self) -> f64 {
        (self.ln_g[1] - self.ln_g[0]) / (self.ln_f[1] - self.ln_f[0])
    }
}

impl Psd for MeasuredSpectrum {
    /// Log-log interpolation; outside the data, the end segment's power law (callers keep
    /// evaluation inside the data unless extrapolation is allowed — see
    /// [`super::AccelerometerModel::band_limited`]).
    fn psd(&self, f_hz: f64) -> f64 {
        let n = self.ln_f.len();
        if f_hz <= 0.0 {
            return if self.low_slope() < 0.0 {
                f64::INFINITY
            } else {
                0.0
            };
        }
        let x = f_hz.ln();
        let i = match self
            .ln_f
            .binary_search_by(|v| v.partial_cmp(&x).unwrap_or(std::cmp::Ordering::Less))
        {
            Ok(i) => return self.psd[i],
            Err(0) => 0,
            Err(i) if i >= n => n - 2,
            Err(i) => i - 1,
        };
        let t = (x - self.ln_f[i]) / (self.ln_f[i + 1] - self.ln_f[i]);
        (self.ln_g[i] + t * (self.ln_g[i + 1] - self.ln_g[i])).exp()
    }
}
