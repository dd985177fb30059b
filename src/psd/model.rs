use serde::{Deserialize, Serialize};

use super::{Extrapolation, MeasuredSpectrum, PowerLaw, Psd, Readout};
use crate::error::{Error, Result};
use crate::record::Record;

/// The spectral shape of one model term.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Shape {
    /// `G(f) = psd_at_1hz · f^exponent`.
    PowerLaw(PowerLaw),
    /// A measured spectrum, log-log interpolated.
    Measured(MeasuredSpectrum),
    /// A resonator's read-out noise: displacement noise through the inverse susceptibility
    /// (see [`crate::psd::resonator`]).
    Readout(Readout),
}

impl Shape {
    fn psd(&self, f_hz: f64) -> f64 {
        match self {
            Shape::PowerLaw(p) => p.psd(f_hz),
            Shape::Measured(m) => m.psd(f_hz),
            Shape::Readout(r) => r.psd(f_hz),
        }
    }

    /// The component name of a term without an explicit one.
    fn default_component(&self) -> String {
        match self {
            Shape::PowerLaw(p) => format!("power law f^{}", p.exponent()),
            Shape::Measured(m) => format!("measured {}", m.source()),
            Shape::Readout(_) => super::resonator::READOUT.to_string(),
        }
    }

    /// Whether `∫₀ G(f) df` converges at f → 0 (the PSD falls slower than 1/f): such a term
    /// needs no low-frequency cut.
    fn integrable_at_zero(&self) -> bool {
        match self {
            Shape::PowerLaw(p) => p.exponent() > -1.0,
            Shape::Measured(m) => {
                m.extrapolate() == Extrapolation::PowerLaw && m.low_slope() > -1.0
            }
            // |χ|⁻² → ω₀⁴(1 + φ²) or ω₀⁴ at f → 0: the displacement exponent decides.
            Shape::Readout(r) => r.displacement_exponent() > -1.0,
        }
    }
}

/// One term of an accelerometer model: a shape limited to a band.
///
/// Fields are private: the band is always validated ([`Term::with_band`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "TermFields")]
pub struct Term {
    #[serde(flatten)]
    shape: Shape,
    f_min_hz: Option<f64>,
    f_max_hz: Option<f64>,
    #[serde(default, skip_serializing_if = "is_zero")]
    common_mode_fraction: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    component: Option<String>,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

#[derive(Deserialize)]
struct TermFields {
    #[serde(flatten)]
    shape: Shape,
    f_min_hz: Option<f64>,
    f_max_hz: Option<f64>,
    #[serde(default)]
    common_mode_fraction: f64,
    #[serde(default)]
    component: Option<String>,
}

impl TryFrom<TermFields> for Term {
    type Error = Error;
    fn try_from(t: TermFields) -> Result<Self> {
        let term = Term::new(t.shape)
            .with_band(t.f_min_hz, t.f_max_hz)?
            .with_common_mode_fraction(t.common_mode_fraction)?;
        Ok(match t.component {
            Some(c) => term.with_component(c),
            None => term,
        })
    }
}

impl Term {
    /// Spectral shape.
    pub fn shape(&self) -> &Shape {
        &self.shape
    }

    /// Lowest frequency in Hz (see the crate docs, "Lowest frequency", for the default).
    pub fn f_min_hz(&self) -> Option<f64> {
        self.f_min_hz
    }

    /// Highest frequency in Hz (default: none; every term is also cut at fs/2).
    pub fn f_max_hz(&self) -> Option<f64> {
        self.f_max_hz
    }

    /// Fraction (0–1) of this term's PSD that is one noise shared by every sensor of this
    /// model (a common laser, a common temperature); the rest is independent per sensor.
    pub fn common_mode_fraction(&self) -> f64 {
        self.common_mode_fraction
    }

    /// A term without band limits, independent between sensors.
    pub fn new(shape: Shape) -> Self {
        Term {
            shape,
            f_min_hz: None,
            f_max_hz: None,
            common_mode_fraction: 0.0,
            component: None,
        }
    }

    /// The noise component this term belongs to: its explicit label (`component` in a model
    /// file, or the resonator's `thermal`, `read-out`, `read-out 1/f excess`), else one from
    /// its shape (`power law f^-2`, `measured FILE`). A budget reports the terms of one
    /// component summed, each component on its own (`accelerometer_components`).
    pub fn component(&self) -> String {
        self.component
            .clone()
            .unwrap_or_else(|| self.shape.default_component())
    }

    /// The same term labelled as part of component `name`.
    pub fn with_component(mut self, name: impl Into<String>) -> Self {
        self.component = Some(name.into());
        self
    }

    /// The same term with a fraction `fraction` of its PSD common to every sensor of the
    /// model.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `common_mode_fraction` unless it is in `[0, 1]`.
    pub fn with_common_mode_fraction(mut self, fraction: f64) -> Result<Self> {
        if !(0.0..=1.0).contains(&fraction) {
            return Err(Error::invalid(
                "common_mode_fraction",
                format!(
                    "must be a fraction in [0, 1] of the term's PSD, got {}",
                    crate::error::num(fraction)
                ),
            ));
        }
        self.common_mode_fraction = fraction;
        Ok(self)
    }

    /// The same term with its PSD multiplied by `factor` > 0 and no common-mode part.
    fn psd_scaled(&self, factor: f64) -> Result<Term> {
        let shape = match &self.shape {
            Shape::PowerLaw(p) => {
                Shape::PowerLaw(PowerLaw::new(p.psd_at_1hz() * factor, p.exponent())?)
            }
            Shape::Measured(m) => {
                let s = MeasuredSpectrum::new(
                    m.source(),
                    m.frequency_hz().to_vec(),
                    m.psd_values().iter().map(|v| v * factor).collect(),
                    m.extrapolate(),
                )?;
                Shape::Measured(match m.psd_std() {
                    Some(sd) => {
                        s.with_psd_std(sd.iter().map(|v| v.map(|v| v * factor)).collect())?
                    }
                    None => s,
                })
            }
            Shape::Readout(r) => Shape::Readout(r.scaled(factor)?),
        };
        Ok(Term {
            shape,
            f_min_hz: self.f_min_hz,
            f_max_hz: self.f_max_hz,
            common_mode_fraction: 0.0,
            component: self.component.clone(),
        })
    }

    /// The same term limited to `[f_min_hz, f_max_hz]`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] when a limit is NaN or negative, or `f_max_hz ≤ f_min_hz`.
    pub fn with_band(mut self, f_min_hz: Option<f64>, f_max_hz: Option<f64>) -> Result<Self> {
        for (name, v) in [("f_min_hz", f_min_hz), ("f_max_hz", f_max_hz)] {
            if let Some(v) = v {
                if v.is_nan() || v < 0.0 {
                    return Err(Error::invalid(name, format!("must be >= 0 Hz, got {v}")));
                }
            }
        }
        if let (Some(lo), Some(hi)) = (f_min_hz, f_max_hz) {
            if hi <= lo {
                return Err(Error::invalid(
                    "f_max_hz",
                    format!("must be greater than f_min_hz = {lo}, got {hi}"),
                ));
            }
        }
        self.f_min_hz = f_min_hz;
        self.f_max_hz = f_max_hz;
        Ok(self)
    }
}

/// The check of [`AccelerometerModel::scaled`]: a noise scale factor is finite and > 0.
///
/// # Errors
/// [`Error::InvalidParameter`] naming `noise_scale`.
pub fn check_noise_scale(factor: f64) -> Result<()> {
    if factor.is_finite() && factor > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(
            "noise_scale",
            format!("must be finite and > 0, got {factor}"),
        ))
    }
}

/// Smallest largest-PSD-in-band a model may have, (m/s²)²/Hz (a model of exactly zero noise
/// is allowed). Below it the direct terms' products with the kernels (down to ~1e-20) leave
/// f64's normal range, and the ADEVs come out 0; above it they are exact to rounding (the
/// leakage, the PSD's square, then underflows, correctly negligible beside the direct term).
/// Measured: `gfins predict lf --noise-scale 1e-140` scales every ADEV by exactly 1e-140.
pub const MIN_BAND_PSD: f64 = 1e-250;

/// Largest PSD in band a model may have, (m/s²)²/Hz: the leakage squares the PSD, and with
/// the kernels it overflows f64 not far above this (`gfins predict lf --noise-scale 1e80`,
/// a largest PSD of 3e151, overflowed before this limit). An ASD of 1e50 m/s²/√Hz is no
/// accelerometer.
pub const MAX_BAND_PSD: f64 = 1e100;

/// Most terms a model may have (see docs/limits.md).
pub const MAX_TERMS: usize = 256;

/// A uniaxial accelerometer noise model: a sum of one-sided PSD terms in (m/s²)²/Hz.
///
/// Fields are private: a model always has at least one term and a finite, positive scale
/// ([`AccelerometerModel::new`], [`AccelerometerModel::scaled`]), also when read back from a
/// saved output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ModelFields")]
pub struct AccelerometerModel {
    name: String,
    provenance: String,
    record: Option<Record>,
    terms: Vec<Term>,
    asd_scale: f64,
}

#[derive(Deserialize)]
struct ModelFields {
    name: String,
    provenance: String,
    record: Option<Record>,
    terms: Vec<Term>,
    asd_scale: f64,
}

impl TryFrom<ModelFields> for AccelerometerModel {
    type Error = Error;
    fn try_from(m: ModelFields) -> Result<Self> {
        AccelerometerModel::new(m.name, m.terms)?
            .with_provenance(m.provenance)
            .with_record(m.record)
            .scaled(m.asd_scale)
    }
}

impl AccelerometerModel {
    /// Human-readable name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Where the numbers come from.
    pub fn provenance(&self) -> &str {
        &self.provenance
    }

    /// Default record for `predict` and `simulate`, if the model gives one.
    pub fn record(&self) -> Option<Record> {
        self.record
    }

    /// The terms, summed.
    pub fn terms(&self) -> &[Term] {
        &self.terms
    }

    /// Amplitude (ASD) scale factor applied to every term; the PSD scales by its square.
    pub fn asd_scale(&self) -> f64 {
        self.asd_scale
    }

    /// The same model with its provenance set.
    pub fn with_provenance(mut self, provenance: impl Into<String>) -> Self {
        self.provenance = provenance.into();
        self
    }

    /// The same model with a default record.
    pub fn with_record(mut self, record: Option<Record>) -> Self {
        self.record = record;
        self
    }

    /// The same model renamed.
    pub fn with_name(mut self, name: impl Into<String>) -> Self {
        self.name = name.into();
        self
    }

    /// A model from its terms.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `term` when there is none, or more than
    /// `MAX_TERMS`.
    pub fn new(name: impl Into<String>, terms: Vec<Term>) -> Result<Self> {
        if terms.is_empty() {
            return Err(Error::invalid(
                "term",
                "a model needs at least one [[term]]",
            ));
        }
        if terms.len() > MAX_TERMS {
            return Err(Error::invalid(
                "term",
                format!(
                    "a model may have at most {MAX_TERMS} terms, got {} (each term has its own \
                     quadrature tables: ~5 ms a term even on a short record)",
                    terms.len()
                ),
            ));
        }
        Ok(AccelerometerModel {
            name: name.into(),
            provenance: String::new(),
            record: None,
            terms,
            asd_scale: 1.0,
        })
    }

    /// Whether a term has a common-mode part.
    pub fn has_common_mode(&self) -> bool {
        self.terms.iter().any(|t| t.common_mode_fraction > 0.0)
    }

    /// The model split into its independent part (each term's PSD × (1 − φ)) and its
    /// common-mode part (× φ), φ each term's `common_mode_fraction`; a part with no term is
    /// `None`. Both keep the amplitude scale and the record; neither has a common mode.
    ///
    /// # Errors
    /// Never for a valid model (the scaled terms are valid); propagates a term's error.
    pub fn common_mode_split(&self) -> Result<(Option<Self>, Option<Self>)> {
        let part = |suffix: &str, frac: &dyn Fn(f64) -> f64| -> Result<Option<Self>> {
            let terms = self
                .terms
                .iter()
                .filter(|t| frac(t.common_mode_fraction) > 0.0)
                .map(|t| t.psd_scaled(frac(t.common_mode_fraction)))
                .collect::<Result<Vec<_>>>()?;
            if terms.is_empty() {
                return Ok(None);
            }
            let mut m = AccelerometerModel::new(format!("{} ({suffix})", self.name), terms)?;
            m.provenance.clone_from(&self.provenance);
            m.record = self.record;
            m.asd_scale = self.asd_scale;
            Ok(Some(m))
        };
        Ok((
            part("independent part", &|f| 1.0 - f)?,
            part("common-mode part", &|f| f)?,
        ))
    }

    /// The sum of two models' spectra (their terms together), with `a`'s record and a scale
    /// of 1 (each term carries its own model's amplitude scale).
    ///
    /// # Errors
    /// More than `MAX_TERMS` terms together.
    pub fn sum(a: &Self, b: &Self) -> Result<Self> {
        let scaled = |m: &Self| -> Result<Vec<Term>> {
            let k2 = m.asd_scale * m.asd_scale;
            m.terms.iter().map(|t| t.psd_scaled(k2)).collect()
        };
        let mut terms = scaled(a)?;
        terms.extend(scaled(b)?);
        let mut m = AccelerometerModel::new(format!("{} + {}", a.name, b.name), terms)?;
        m.record = a.record;
        Ok(m)
    }

    /// White noise of one-sided ASD `asd` (m/s²/√Hz), no band limits.
    pub fn white(asd: f64) -> Result<Self> {
        let p = PowerLaw::from_asd(asd, 0.0)?;
        Self::new(
            format!("white {asd:e} m/s^2/sqrt(Hz)"),
            vec![Term::new(Shape::PowerLaw(p))],
        )
    }

    /// The same model with its noise amplitude multiplied by `factor` (PSD by `factor²`).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `noise_scale` unless `factor` is finite and > 0.
    pub fn scaled(mut self, factor: f64) -> Result<Self> {
        check_noise_scale(factor)?;
        self.asd_scale *= factor;
        Ok(self)
    }

    /// Resolves every term's band for `record`:
    ///
    /// * lowest frequency: the term's `f_min_hz` if given; otherwise 0 when the term is
    ///   integrable at f → 0 (a power law with exponent > −1, or a measured spectrum
    ///   extrapolated with a low-end slope > −1), else 1/T (below 1/T such noise is
    ///   indistinguishable from a bias over the record, a systematic error left out here);
    /// * highest frequency: `min(f_max_hz, fs/2)` (anti-aliased sampling).
    ///
    /// # Errors
    /// [`Error::Parse`] naming the measured file when the resolved band leaves its data and
    /// `extrapolate` is not `power_law`; [`Error::InvalidParameter`] naming the term when an
    /// explicit `f_min_hz = 0` is given to a term that is not integrable at f → 0 (PSD
    /// exponent ≤ −1: the angular velocity's variance and the position error diverge), and
    /// naming `model` when no term reaches into the record's band.
    pub fn band_limited(&self, record: &Record) -> Result<BandLimitedModel> {
        let mut terms = Vec::with_capacity(self.terms.len());
        let scale = self.asd_scale * self.asd_scale;
        let mut has_power = false;
        for (i, t) in self.terms.iter().enumerate() {
            let lo = t.f_min_hz.unwrap_or(if t.shape.integrable_at_zero() {
                0.0
            } else {
                record.resolution_hz()
            });
            if lo == 0.0 && !t.shape.integrable_at_zero() {
                return Err(Error::invalid(
                    format!("term {} f_min_hz", i + 1),
                    "this term's PSD falls as 1/f or faster at low frequency, so its variance \
                     (and the angular velocity's and the position error's) diverges down to \
                     f = 0: give f_min_hz > 0, or leave it out for the default 1/T",
                ));
            }
            let hi = t.f_max_hz.unwrap_or(f64::INFINITY).min(record.nyquist_hz());
            has_power |= lo < hi;
            if let Shape::Measured(m) = &t.shape {
                if m.extrapolate() == Extrapolation::None && lo < hi {
                    let tol = 1e-9;
                    if lo < m.f_first_hz() * (1.0 - tol) || hi > m.f_last_hz() * (1.0 + tol) {
                        return Err(Error::parse(
                            format!("{}: term {}", m.source(), i + 1),
                            format!(
                                "measured spectrum covers {:e}..{:e} Hz but this record needs \
                                 {:e}..{:e} Hz; set extrapolate = \"power_law\" or narrow \
                                 f_min_hz/f_max_hz",
                                m.f_first_hz(),
                                m.f_last_hz(),
                                lo,
                                hi
                            ),
                        ));
                    }
                }
            }
            terms.push(BandLimitedTerm {
                shape: t.shape.clone(),
                component: t.component(),
                // An explicit f_max_hz below fs/2 is exclusive, so that a term ending where
                // the next begins (f_max_hz = f_min_hz = f_c) is counted once at f_c.
                hi_inclusive: t.f_max_hz.map_or(true, |f| f >= record.nyquist_hz()),
                lo_hz: lo,
                hi_hz: hi,
                scale,
                tables: Default::default(),
            });
        }
        if !(scale.is_normal() && scale > 0.0) {
            return Err(Error::invalid(
                "noise_scale",
                format!(
                    "{}: the noise scale {:e} squared ({scale:e}) is outside f64's normal range",
                    self.name, self.asd_scale
                ),
            ));
        }
        if has_power {
            let band = BandLimitedModel {
                terms: terms.clone(),
            };
            let (lo, hi) = (record.resolution_hz(), record.nyquist_hz());
            let peak = (0..=64)
                .map(|k| band.psd(lo * (hi / lo).powf(f64::from(k) / 64.0)))
                .fold(0.0_f64, f64::max);
            if peak > 0.0 && !(MIN_BAND_PSD..=MAX_BAND_PSD).contains(&peak) {
                return Err(Error::invalid(
                    "model",
                    format!(
                        "{}: its largest PSD in the record's band is {peak:.3e} (m/s^2)^2/Hz{}, \
                         outside [{MIN_BAND_PSD:e}, {MAX_BAND_PSD:e}]: the engine squares the \
                         PSD (the leakage term), which would underflow or overflow f64",
                        self.name,
                        if (self.asd_scale - 1.0).abs() < f64::EPSILON {
                            String::new()
                        } else {
                            format!(" after the noise scale {:e}", self.asd_scale)
                        }
                    ),
                ));
            }
        }
        if !has_power {
            return Err(Error::invalid(
                "model",
                format!(
                    "{}: no term reaches into the record's band (1/T = {:e} Hz to fs/2 = \
                     {:e} Hz): every term's f_min_hz..f_max_hz lies outside it",
                    self.name,
                    record.resolution_hz(),
                    record.nyquist_hz()
                ),
            ));
        }
        Ok(BandLimitedModel { terms })
    }
}

/// One term with its resolved band `[lo_hz, hi_hz]`; zero outside it.
#[derive(Debug, Clone)]
pub struct BandLimitedTerm {
    shape: Shape,
    /// The component the term belongs to ([`Term::component`]).
    pub component: String,
    /// Whether `hi_hz` itself is in the band (fs/2 is; an explicit `f_max_hz` below it is
    /// not).
    hi_inclusive: bool,
    /// Lowest frequency in Hz.
    pub lo_hz: f64,
    /// Highest frequency in Hz.
    pub hi_hz: f64,
    scale: f64,
    /// Quadrature tables of a power-law term, built on first use.
    tables: crate::quad::PowerLawTables,
}

impl PartialEq for BandLimitedTerm {
    fn eq(&self, other: &Self) -> bool {
        self.shape == other.shape
            && self.lo_hz == other.lo_hz
            && self.hi_hz == other.hi_hz
            && self.scale == other.scale
    }
}

impl BandLimitedTerm {
    /// The term's spectral shape (before scaling).
    pub fn shape(&self) -> &Shape {
        &self.shape
    }

    /// A power-law term's scaled level `G(1 Hz)` (ignoring the band); 0 for a measured term.
    pub(crate) fn level_at_1hz(&self) -> f64 {
        match &self.shape {
            Shape::PowerLaw(p) => self.scale * p.psd_at_1hz(),
            Shape::Measured(_) | Shape::Readout(_) => 0.0,
        }
    }
}

impl Psd for BandLimitedTerm {
    fn psd(&self, f_hz: f64) -> f64 {
        if f_hz < self.lo_hz || f_hz > self.hi_hz || (f_hz >= self.hi_hz && !self.hi_inclusive) {
            0.0
        } else {
            self.scale * self.shape.psd(f_hz)
        }
    }
}

/// A model with every band resolved for one record (see [`AccelerometerModel::band_limited`]).
#[derive(Debug, Clone, PartialEq)]
pub struct BandLimitedModel {
    /// The terms.
    pub terms: Vec<BandLimitedTerm>,
}

impl BandLimitedModel {
    /// The component names, in the order of their first term.
    pub fn components(&self) -> Vec<String> {
        let mut names: Vec<String> = Vec::new();
        for t in &self.terms {
            if !names.contains(&t.component) {
                names.push(t.component.clone());
            }
        }
        names
    }

    /// The PSD of component `name` (its terms summed) at `f_hz`.
    pub fn component_psd(&self, name: &str, f_hz: f64) -> f64 {
        self.terms
            .iter()
            .filter(|t| t.component == name)
            .map(|t| t.psd(f_hz))
            .sum()
    }

    /// Lowest frequency at which any term is non-zero.
    pub fn lowest_hz(&self) -> f64 {
        self.terms
            .iter()
            .filter(|t| t.lo_hz < t.hi_hz)
            .map(|t| t.lo_hz)
            .fold(f64::INFINITY, f64::min)
    }

    /// `∫ G(f)·kernel(f) df` summed over terms, each over its band, with the rule of
    /// [`crate::quad::integrate_kernel`].
    pub(crate) fn integrate(&self, kernel: &crate::quad::Kernel) -> f64 {
        self.terms
            .iter()
            .filter(|t| t.lo_hz < t.hi_hz)
            .map(|t| match &t.shape {
                Shape::PowerLaw(p) => crate::quad::integrate_power_law(
                    t.level_at_1hz(),
                    p.exponent(),
                    t.lo_hz,
                    t.hi_hz,
                    kernel,
                    &t.tables,
                ),
                Shape::Measured(_) | Shape::Readout(_) => {
                    crate::quad::integrate_kernel(&|f| t.psd(f), t.lo_hz, t.hi_hz, kernel)
                }
            })
            .sum()
    }
}

impl Psd for BandLimitedModel {
    fn psd(&self, f_hz: f64) -> f64 {
        self.terms.iter().map(|t| t.psd(f_hz)).sum()
    }
}
