//! IEEE Std 952 coefficients fitted to an Allan variance.
//!
//! The overlapping Allan variance of a rate whose noise is a sum of the IEEE 952 terms is
//!
//! ```text
//! σ²(τ) = 3Q²/τ² + N²/τ + (2 ln 2/π)·B² + K²τ/3 + R²τ²/2
//! ```
//!
//! (quantization Q, random walk N, bias instability B, rate random walk K, rate ramp R), which
//! is linear in the squared coefficients `c = (Q², N², B², K², R²)`. [`fit_ieee952`] finds the
//! `c ≥ 0` that minimise the weighted squared residuals of σ²:
//!
//! * weights: an estimate σ̂² with ν equivalent degrees of freedom has variance `2σ⁴/ν`
//!   (chi-square), so each τ gets weight `ν/(2σ⁴)` with σ² the current fit (iterated from the
//!   measured values). Without degrees of freedom (a datasheet curve) every τ has the same
//!   relative weight `1/σ⁴` and the covariance is scaled by the residual `χ²/dof`;
//! * non-negativity: the exact non-negative least-squares solution, by solving every subset of
//!   the requested terms and keeping the feasible one of least χ² (at most 2⁵ − 1 small
//!   solves);
//! * uncertainties: the covariance of `c` on the active set is `(AᵀWA)⁻¹`; a coefficient
//!   `X = √c` has `σ_X = σ_c/(2X)`. A term the fit sets to zero is reported as unresolved with
//!   the 1σ upper limit `√σ_c` from the fit that includes it at zero.
//!
//! Correlations between the Allan variances at different τ are not modelled; octave-spaced τ
//! keep them moderate (the round-trip coverage is tested in the suite).

use serde::{Deserialize, Serialize};

use crate::error::{num, Error, Result};

/// One IEEE 952 term of the fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FitTerm {
    /// Quantization `Q`: `σ² = 3Q²/τ²`.
    Quantization,
    /// (Velocity or angle) random walk `N`: `σ² = N²/τ`.
    White,
    /// Bias instability `B`: `σ² = (2 ln 2/π)B²`.
    Flicker,
    /// Rate random walk `K`: `σ² = K²τ/3`.
    RandomWalk,
    /// Rate ramp `R`: `σ² = R²τ²/2`.
    RateRamp,
}

impl FitTerm {
    /// Every term, in the order of the formula.
    pub const ALL: [FitTerm; 5] = [
        FitTerm::Quantization,
        FitTerm::White,
        FitTerm::Flicker,
        FitTerm::RandomWalk,
        FitTerm::RateRamp,
    ];

    /// The default terms of a fit: white, flicker and random walk (N, B, K).
    pub const DEFAULT: [FitTerm; 3] = [FitTerm::White, FitTerm::Flicker, FitTerm::RandomWalk];

    /// The term's contribution to σ²(τ) per unit squared coefficient.
    pub fn basis(self, tau_s: f64) -> f64 {
        match self {
            FitTerm::Quantization => 3.0 / (tau_s * tau_s),
            FitTerm::White => 1.0 / tau_s,
            FitTerm::Flicker => 2.0 * std::f64::consts::LN_2 / std::f64::consts::PI,
            FitTerm::RandomWalk => tau_s / 3.0,
            FitTerm::RateRamp => tau_s * tau_s / 2.0,
        }
    }

    /// The `--terms` name.
    pub fn name(self) -> &'static str {
        match self {
            FitTerm::Quantization => "quantization",
            FitTerm::White => "white",
            FitTerm::Flicker => "flicker",
            FitTerm::RandomWalk => "random-walk",
            FitTerm::RateRamp => "rate-ramp",
        }
    }

    /// IEEE 952's symbol.
    pub fn symbol(self) -> &'static str {
        match self {
            FitTerm::Quantization => "Q",
            FitTerm::White => "N",
            FitTerm::Flicker => "B",
            FitTerm::RandomWalk => "K",
            FitTerm::RateRamp => "R",
        }
    }

    /// The coefficient's unit for a rate in m/s².
    pub fn unit(self) -> &'static str {
        match self {
            FitTerm::Quantization => "m/s",
            FitTerm::White => "m/s^2/sqrt(Hz)",
            FitTerm::Flicker => "m/s^2",
            FitTerm::RandomWalk => "m/s^2*sqrt(Hz)",
            FitTerm::RateRamp => "m/s^3",
        }
    }

    /// The noise type α (`S_y ∝ f^α`) of the term, for its degrees of freedom (rate ramp,
    /// α = −3, has no Allan-variance case in Greenhall's algorithm: its EDF is taken as the
    /// random walk's, the nearest).
    pub fn alpha(self) -> i32 {
        match self {
            FitTerm::Quantization => 2,
            FitTerm::White => 0,
            FitTerm::Flicker => -1,
            FitTerm::RandomWalk | FitTerm::RateRamp => -2,
        }
    }

    /// Parses a `--terms` name.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `terms` for an unknown name.
    pub fn parse(s: &str) -> Result<Self> {
        FitTerm::ALL
            .into_iter()
            .find(|t| t.name() == s)
            .ok_or_else(|| {
                Error::invalid(
                    "terms",
                    format!(
                        "unknown term `{s}`: expected quantization, white, flicker, random-walk \
                         or rate-ramp"
                    ),
                )
            })
    }
}

/// One fitted coefficient.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Coefficient {
    /// The term (`white`, ...).
    pub term: FitTerm,
    /// IEEE 952 symbol (`N`, ...).
    pub symbol: String,
    /// Value (0 when the fit does not resolve the term).
    pub value: f64,
    /// 1σ uncertainty; for an unresolved term, the 1σ upper limit of the value.
    pub sigma: f64,
    /// The bootstrap's estimate of the fit's bias (mean of the replicas − value; 0 without a
    /// bootstrap). The value is not corrected by it.
    #[serde(default)]
    pub bootstrap_bias: f64,
    /// Whether the fit resolves the term: its value exceeds twice its 1σ uncertainty.
    pub resolved: bool,
    /// Unit (for a rate in m/s²).
    pub unit: String,
}

/// The result of [`fit_ieee952`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Ieee952Fit {
    /// The coefficients, in the order of the requested terms.
    pub coefficients: Vec<Coefficient>,
    /// Averaging times fitted, s.
    pub tau_s: Vec<f64>,
    /// The Allan deviation fitted.
    pub adev: Vec<f64>,
    /// The fit's Allan deviation at the same τ.
    pub adev_fit: Vec<f64>,
    /// Residuals `adev/adev_fit − 1`.
    pub residual: Vec<f64>,
    /// Weighted sum of squared σ² residuals.
    pub chi2: f64,
    /// Degrees of freedom of the fit (points − resolved terms).
    pub dof: usize,
    /// `edf` (chi-square weights from the equivalent degrees of freedom) or `relative`
    /// (equal relative weights, covariance scaled by χ²/dof).
    pub weighting: String,
    /// How the uncertainties were found: `covariance` (the weighted least squares'
    /// `(AᵀWA)⁻¹`) or `bootstrap` ([`fit_series`]).
    pub uncertainty: String,
    /// Parametric-bootstrap replicas behind the uncertainties (0: covariance).
    #[serde(default)]
    pub bootstrap_replicas: usize,
    /// Seed of the bootstrap's random streams.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bootstrap_seed: Option<u64>,
}

impl Ieee952Fit {
    /// The fit of the data multiplied by `k` (a power of two, so exactly): every coefficient,
    /// uncertainty, bias and deviation scales as the data; residuals and χ² do not change.
    fn rescaled(mut self, k: f64) -> Self {
        for c in &mut self.coefficients {
            c.value *= k;
            c.sigma *= k;
            c.bootstrap_bias *= k;
        }
        for v in self.adev.iter_mut().chain(&mut self.adev_fit) {
            *v *= k;
        }
        self
    }

    /// The fitted value of `term` (0 when not fitted or not resolved).
    pub fn value(&self, term: FitTerm) -> f64 {
        self.coefficients
            .iter()
            .find(|c| c.term == term)
            .map_or(0.0, |c| c.value)
    }

    /// The fitted noise as an accelerometer model: one-sided power laws `2N²` (white),
    /// `B²/(πf)` (flicker), `K²/(2π²f²)` (random walk) and, with a sample rate, `(4π²Q²/f_h)·f²`
    /// up to `f_h = fs/2` (quantization: `σ² = 3h₂f_h/(4π²τ²)`). Rate ramp is a deterministic
    /// drift, not a stationary noise: it is left out (see [`Ieee952Fit::rate_ramp`]).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `terms` when no resolved noise term remains.
    pub fn model(&self, name: &str, fs_hz: Option<f64>) -> Result<crate::psd::AccelerometerModel> {
        use crate::psd::{Ieee952, PowerLaw, Quantity, Shape, Term};
        let resolved = |t: FitTerm| {
            self.coefficients
                .iter()
                .find(|c| c.term == t && c.resolved)
                .map_or(0.0, |c| c.value)
        };
        let label = |t: FitTerm| format!("{} ({})", t.name(), t.symbol());
        let mut terms = Vec::new();
        let (n, b, k) = (
            resolved(FitTerm::White),
            resolved(FitTerm::Flicker),
            resolved(FitTerm::RandomWalk),
        );
        if n > 0.0 || b > 0.0 || k > 0.0 {
            // N, B, K → one-sided power laws: the same conversion as an `ieee952` model term.
            for p in Ieee952::new(Quantity::LinearAcceleration, n, b, k)?.power_laws() {
                let t = [FitTerm::White, FitTerm::Flicker, FitTerm::RandomWalk]
                    [(-p.exponent()).round() as usize];
                terms.push(Term::new(Shape::PowerLaw(p)).with_component(label(t)));
            }
        }
        let q = resolved(FitTerm::Quantization);
        if let (true, Some(fs)) = (q > 0.0, fs_hz) {
            let pi2 = std::f64::consts::PI * std::f64::consts::PI;
            let p = PowerLaw::new(4.0 * pi2 * q * q / (fs / 2.0), 2.0)?;
            terms.push(
                Term::new(Shape::PowerLaw(p))
                    .with_band(None, Some(fs / 2.0))?
                    .with_component(label(FitTerm::Quantization)),
            );
        }
        if terms.is_empty() {
            return Err(Error::invalid(
                "terms",
                "the fit resolves no noise term that a model can hold",
            ));
        }
        crate::psd::AccelerometerModel::new(name, terms)
    }

    /// The fitted noise as a model file (`kind = "power_law"` terms, one-sided, with their
    /// components named), loadable by `predict`. `record`, when known, becomes its `[record]`.
    ///
    /// # Errors
    /// As [`Ieee952Fit::model`].
    pub fn model_toml(
        &self,
        name: &str,
        provenance: &str,
        fs_hz: Option<f64>,
        record: Option<crate::Record>,
    ) -> Result<String> {
        let model = self.model(name, fs_hz)?;
        let mut t = String::new();
        t += "# Written by `gfins fit`. Every PSD here is ONE-SIDED, G(f) in (m/s^2)^2/Hz with
";
        t += "# integral over f >= 0 equal to the variance: white 2N^2, flicker B^2/(pi f), random
";
        t += "# walk K^2/(2 pi^2 f^2), quantization (4 pi^2 Q^2/f_h) f^2 up to f_h = fs/2. IEEE 952
";
        t += "# writes the two-sided forms (N^2, B^2/(2 pi f), K^2/(4 pi^2 f^2)): half of these.
";
        for c in &self.coefficients {
            t += &format!(
                "# {} = {:e} +- {:e} {} ({}{})
",
                c.symbol,
                c.value,
                c.sigma,
                c.unit,
                c.term.name(),
                if c.resolved {
                    ""
                } else {
                    ", not resolved: left out"
                }
            );
        }
        if self.rate_ramp() > 0.0 {
            t += "# The rate ramp R is a deterministic drift, not a stationary noise: left out.
";
        }
        // The tables through the one TOML writer (`toml_text`).
        let mut doc = toml::Table::new();
        doc.insert("name".into(), name.into());
        doc.insert("provenance".into(), provenance.into());
        if let Some(r) = record {
            let mut rec = toml::Table::new();
            rec.insert("sample_rate_hz".into(), r.sample_rate_hz().into());
            rec.insert("duration_s".into(), r.duration_s().into());
            doc.insert("record".into(), rec.into());
        }
        let mut terms = Vec::new();
        for term in model.terms() {
            let crate::psd::Shape::PowerLaw(p) = term.shape() else {
                continue;
            };
            let mut row = toml::Table::new();
            row.insert("kind".into(), "power_law".into());
            row.insert("component".into(), term.component().into());
            row.insert("psd_at_1hz".into(), p.psd_at_1hz().into());
            row.insert("exponent".into(), p.exponent().into());
            if let Some(f) = term.f_max_hz() {
                row.insert("f_max_hz".into(), f.into());
            }
            terms.push(toml::Value::Table(row));
        }
        if !terms.is_empty() {
            doc.insert("term".into(), terms.into());
        }
        t += &crate::toml_text::document(&doc)?;
        Ok(t)
    }

    /// The fitted rate ramp `R` (0 when not fitted or not resolved).
    pub fn rate_ramp(&self) -> f64 {
        self.value(FitTerm::RateRamp)
    }

    /// The fitted σ²(τ).
    pub fn avar(&self, tau_s: f64) -> f64 {
        self.coefficients
            .iter()
            .map(|c| c.value * c.value * c.term.basis(tau_s))
            .sum()
    }
}

/// A least-squares solution on an active set: the set, its coefficients, their covariance and
/// χ².
type Solution = (Vec<usize>, Vec<f64>, Vec<Vec<f64>>, f64);

/// Weighted least squares of `y ≈ A c` on the columns `set`: the solution, its covariance
/// `(AᵀWA)⁻¹` and χ². None when singular.
///
/// Solved by a Householder QR of `B = W^½ A D⁻¹` (nalgebra), `D` the columns' norms (the bases
/// span decades), not by inverting the normal equations `AᵀWA`, whose condition number is
/// `B`'s squared: `c = D⁻¹R⁻¹Qᵀ W^½ y` and `(AᵀWA)⁻¹ = D⁻¹R⁻¹R⁻ᵀD⁻¹`. Columns that `R`'s
/// diagonal shows dependent (at `rows·ε` of its largest) make it singular.
fn wls(
    a: &[Vec<f64>],
    y: &[f64],
    w: &[f64],
    set: &[usize],
) -> Option<(Vec<f64>, Vec<Vec<f64>>, f64)> {
    let k = set.len();
    let rows = y.len();
    if rows < k {
        return None;
    }
    let d: Vec<f64> = set
        .iter()
        .map(|&j| {
            (0..rows)
                .map(|i| w[i] * a[i][j] * a[i][j])
                .sum::<f64>()
                .sqrt()
        })
        .collect();
    if d.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
        return None;
    }
    let b = nalgebra::DMatrix::from_fn(rows, k, |i, p| w[i].sqrt() * a[i][set[p]] / d[p]);
    let rhs = nalgebra::DVector::from_fn(rows, |i, _| w[i].sqrt() * y[i]);
    let qr = b.qr();
    let r = qr.r();
    // Numerical rank (LAPACK's rule): a diagonal of R at rounding level of the largest is a
    // dependent column.
    let largest = (0..k).map(|p| r[(p, p)].abs()).fold(0.0, f64::max);
    if (0..k).any(|p| r[(p, p)].abs() <= rows as f64 * f64::EPSILON * largest) {
        return None;
    }
    let qty = qr.q().transpose() * rhs;
    let scaled = r.solve_upper_triangular(&qty)?;
    let r_inv = r.solve_upper_triangular(&nalgebra::DMatrix::identity(k, k))?;
    let cov_scaled = &r_inv * r_inv.transpose();
    let cov: Vec<Vec<f64>> = (0..k)
        .map(|p| (0..k).map(|q| cov_scaled[(p, q)] / (d[p] * d[q])).collect())
        .collect();
    let c: Vec<f64> = (0..k).map(|p| scaled[p] / d[p]).collect();
    if c.iter().chain(cov.iter().flatten()).any(|v| !v.is_finite()) {
        return None;
    }
    let chi2 = (0..rows)
        .map(|i| {
            let m: f64 = set.iter().zip(&c).map(|(&j, cj)| a[i][j] * cj).sum();
            w[i] * (y[i] - m).powi(2)
        })
        .sum();
    Some((c, cov, chi2))
}

/// Fits the IEEE 952 coefficients of `terms` to the Allan deviations `adev` at `tau_s` (see the
/// module docs). `edf`, when given, holds each point's equivalent degrees of freedom.
///
/// # Errors
/// [`Error::InvalidParameter`] naming `tau_s`, `adev` or `edf` for a value that is not finite
/// and > 0 or lists of different lengths, `terms` for an empty or repeated list, and `adev`
/// when there are fewer points than terms.
pub fn fit_ieee952(
    tau_s: &[f64],
    adev: &[f64],
    edf: Option<&[f64]>,
    terms: &[FitTerm],
) -> Result<Ieee952Fit> {
    fit_rescaled(tau_s, adev, edf, terms, true)
}

/// [`fit_ieee952`] with the weights of the data themselves, `edf/(2σ⁴)` from the deviations
/// given, not re-weighted by the fitted model: the least squares of the relative misfit of the
/// variance, `Σ edf·(model/σ² − 1)²/2`, which the Kalibr export's `least-squares` rule fits
/// (one fitter of the noise terms, two weightings).
///
/// # Errors
/// As [`fit_ieee952`].
pub fn fit_ieee952_data_weights(
    tau_s: &[f64],
    adev: &[f64],
    edf: Option<&[f64]>,
    terms: &[FitTerm],
) -> Result<Ieee952Fit> {
    fit_rescaled(tau_s, adev, edf, terms, false)
}

/// The fit at unit size: the coefficients scale as the deviation, so deviations beyond 1e±100
/// (whose variances would leave f64's range) are fitted at unit size and the result rescaled,
/// exactly. `reweight`: the weights from the fitted model ([`fit_ieee952`]) or the data's.
fn fit_rescaled(
    tau_s: &[f64],
    adev: &[f64],
    edf: Option<&[f64]>,
    terms: &[FitTerm],
    reweight: bool,
) -> Result<Ieee952Fit> {
    let (unit, k) = crate::stats::rescaled(adev).map_err(|e| match e {
        Error::InvalidParameter { message, .. } => Error::invalid("adev", message),
        other => other,
    })?;
    fit_ieee952_unit(tau_s, &unit, edf, terms, reweight).map(|f| f.rescaled(k))
}

/// [`fit_ieee952`] of deviations of ordinary size.
fn fit_ieee952_unit(
    tau_s: &[f64],
    adev: &[f64],
    edf: Option<&[f64]>,
    terms: &[FitTerm],
    reweight: bool,
) -> Result<Ieee952Fit> {
    if terms.is_empty() {
        return Err(Error::invalid("terms", "no term to fit"));
    }
    for (i, t) in terms.iter().enumerate() {
        if terms[..i].contains(t) {
            return Err(Error::invalid(
                "terms",
                format!("`{}` is listed twice", t.name()),
            ));
        }
    }
    let n = tau_s.len();
    if adev.len() != n || edf.is_some_and(|e| e.len() != n) {
        return Err(Error::invalid(
            "adev",
            "tau_s, adev and edf differ in length",
        ));
    }
    for (field, v) in [("tau_s", tau_s), ("adev", adev)]
        .into_iter()
        .chain(edf.map(|e| ("edf", e)))
    {
        if let Some((i, x)) = v
            .iter()
            .enumerate()
            .find(|(_, x)| !(x.is_finite() && **x > 0.0))
        {
            return Err(Error::invalid(
                field,
                format!("point {} must be finite and > 0, got {}", i + 1, num(*x)),
            ));
        }
    }
    if n < terms.len() {
        return Err(Error::invalid(
            "adev",
            format!(
                "{n} points cannot determine {} coefficients: give more averaging times or fewer \
                 `terms`",
                terms.len()
            ),
        ));
    }
    let y: Vec<f64> = adev.iter().map(|d| d * d).collect();
    let a: Vec<Vec<f64>> = tau_s
        .iter()
        .map(|&t| terms.iter().map(|term| term.basis(t)).collect())
        .collect();
    let weights = |model: &[f64]| -> Vec<f64> {
        (0..n)
            .map(|i| {
                let s = if model[i] > 0.0 { model[i] } else { y[i] };
                edf.map_or(1.0, |e| e[i] / 2.0) / (s * s)
            })
            .collect()
    };
    let subsets: Vec<Vec<usize>> = (1u32..(1 << terms.len()))
        .map(|mask| (0..terms.len()).filter(|j| mask & (1 << j) != 0).collect())
        .collect();
    let solve = |w: &[f64]| -> Option<Solution> {
        let mut best: Option<Solution> = None;
        for set in &subsets {
            if let Some((c, cov, chi2)) = wls(&a, &y, w, set) {
                if c.iter().all(|v| *v >= 0.0) && best.as_ref().map_or(true, |b| chi2 < b.3) {
                    best = Some((set.clone(), c, cov, chi2));
                }
            }
        }
        best
    };
    let model_of = |set: &[usize], c: &[f64]| -> Vec<f64> {
        (0..n)
            .map(|i| set.iter().zip(c).map(|(&j, cj)| a[i][j] * cj).sum())
            .collect()
    };
    let mut w = weights(&y);
    let mut fit = solve(&w).ok_or_else(|| Error::invalid("adev", "the fit is singular"))?;
    for _ in 0..if reweight { 8 } else { 0 } {
        let model = model_of(&fit.0, &fit.1);
        w = weights(&model);
        fit = solve(&w).ok_or_else(|| Error::invalid("adev", "the fit is singular"))?;
    }
    let (set, c, cov, chi2) = fit;
    let dof = n.saturating_sub(set.len());
    let scale = if edf.is_some() {
        1.0
    } else if dof > 0 {
        chi2 / dof as f64
    } else {
        // Relative weights take the uncertainty from the residual scatter, and an exact fit
        // (as many points as resolved terms) has none: σ = 0 would claim a perfect answer.
        return Err(Error::invalid(
            "adev",
            format!(
                "{n} points and {} fitted terms leave 0 degrees of freedom: without an edf \
                 column the uncertainties come from the residual scatter, and there is none; \
                 give more averaging times, fewer terms, or an edf column",
                set.len()
            ),
        ));
    };
    let mut coefficients = Vec::with_capacity(terms.len());
    for (j, &term) in terms.iter().enumerate() {
        let (value, sigma) = match set.iter().position(|&s| s == j) {
            Some(p) if c[p] > 0.0 => {
                let x = c[p].sqrt();
                (x, (cov[p][p] * scale).max(0.0).sqrt() / (2.0 * x))
            }
            _ => {
                // Upper limit from the fit that includes the term (at zero).
                let mut with: Vec<usize> = set.clone();
                if !with.contains(&j) {
                    with.push(j);
                }
                let s = wls(&a, &y, &w, &with)
                    .map(|(_, cv, _)| {
                        let p = with.iter().position(|&s| s == j).unwrap_or(0);
                        (cv[p][p] * if edf.is_some() { 1.0 } else { scale })
                            .max(0.0)
                            .sqrt()
                    })
                    .unwrap_or(0.0);
                (0.0, s.sqrt())
            }
        };
        coefficients.push(Coefficient {
            term,
            symbol: term.symbol().to_string(),
            value,
            sigma,
            bootstrap_bias: 0.0,
            resolved: value > 2.0 * sigma,
            unit: term.unit().to_string(),
        });
    }
    let out = Ieee952Fit {
        coefficients,
        tau_s: tau_s.to_vec(),
        adev: adev.to_vec(),
        adev_fit: Vec::new(),
        residual: Vec::new(),
        chi2,
        dof,
        weighting: if edf.is_some() { "edf" } else { "relative" }.to_string(),
        uncertainty: "covariance".to_string(),
        bootstrap_replicas: 0,
        bootstrap_seed: None,
    };
    let adev_fit: Vec<f64> = tau_s.iter().map(|&t| out.avar(t).sqrt()).collect();
    let residual = adev
        .iter()
        .zip(&adev_fit)
        .map(|(d, f)| d / f - 1.0)
        .collect();
    Ok(Ieee952Fit {
        adev_fit,
        residual,
        ..out
    })
}

/// The degrees of freedom of overlapping Allan variances of a record of `samples` samples at
/// `fs_hz`, for the noise type of `terms` that dominates σ²(τ) in `fit` at each τ (Greenhall's
/// algorithm, d = 2); None where the algorithm has no case.
pub fn edf_for(
    fit: &[(FitTerm, f64)],
    tau_s: &[f64],
    fs_hz: f64,
    samples: usize,
) -> Vec<Option<f64>> {
    tau_s
        .iter()
        .map(|&t| {
            let dominant = fit
                .iter()
                .max_by(|a, b| (a.1 * a.0.basis(t)).total_cmp(&(b.1 * b.0.basis(t))))
                .map_or(0, |(term, _)| term.alpha());
            let m = (t * fs_hz).round().max(1.0);
            super::confidence::edf_greenhall(dominant, 2, m, samples as f64 + 1.0, true)
        })
        .collect()
}

/// Octave averaging times from 1/fs to N/(8 fs) (each overlapping estimate still spans ≥ 8
/// independent blocks).
fn octave_taus(samples: usize, fs_hz: f64) -> Vec<f64> {
    let mut taus = Vec::new();
    let mut m = 1usize;
    while m <= samples / 8 {
        taus.push(m as f64 / fs_hz);
        m *= 2;
    }
    taus
}

/// One fit of a series at `taus`: EDF weights from the identified noise types
/// ([`super::confidence::identify_noise`]), then twice
/// from the noise type the fit finds dominant at each τ.
fn fit_once(y: &[f64], fs_hz: f64, taus: &[f64], terms: &[FitTerm]) -> Result<Ieee952Fit> {
    let dev = crate::allan::overlapping_adev(y, fs_hz, taus)?;
    if let Some(i) = dev.adev.iter().position(|d| *d <= 0.0) {
        return Err(Error::invalid(
            "data",
            format!(
                "the Allan deviation at tau {} s is 0: the data do not vary between averages \
                 of that length (a constant series), so there is no noise to fit",
                num(dev.tau_s[i])
            ),
        ));
    }
    let ms: Vec<usize> = dev
        .tau_s
        .iter()
        .map(|t| (t * fs_hz).round().max(1.0) as usize)
        .collect();
    let edf0: Vec<f64> = super::confidence::identify_noise(y, &ms)
        .iter()
        .zip(&ms)
        .map(|(id, &m)| {
            super::confidence::edf_greenhall(
                id.map_or(0, |i| i.alpha),
                2,
                m as f64,
                y.len() as f64 + 1.0,
                true,
            )
            .unwrap_or(1.0)
        })
        .collect();
    let mut fit = fit_ieee952(&dev.tau_s, &dev.adev, Some(&edf0), terms)?;
    for _ in 0..2 {
        let c: Vec<(FitTerm, f64)> = fit
            .coefficients
            .iter()
            .map(|c| (c.term, c.value * c.value))
            .collect();
        let edf: Vec<f64> = edf_for(&c, &dev.tau_s, fs_hz, y.len())
            .into_iter()
            .zip(&edf0)
            .map(|(e, e0)| e.unwrap_or(*e0))
            .collect();
        fit = fit_ieee952(&dev.tau_s, &dev.adev, Some(&edf), terms)?;
    }
    Ok(fit)
}

/// Default number of parametric-bootstrap replicas of [`fit_series`].
pub const DEFAULT_BOOTSTRAP: usize = 200;

/// Fewest replicas of a bootstrap: the standard deviation of n replicas is itself uncertain
/// by ~1/√(2(n − 1)) (24 % at 10; one replica would give σ = 0 and call every coefficient
/// resolved).
pub const MIN_BOOTSTRAP: usize = 10;

/// Most replica-samples of a bootstrap (replicas × series length): each replica draws and
/// fits a series, ~26 ns a replica-sample of wall time on this project's 2-core machine (200
/// replicas of 1e5 samples: 0.53 s, `gfins fit`), so the limit is about a minute.
pub const MAX_BOOTSTRAP_WORK: f64 = 2e9;

/// Fits a rate series (`fs_hz` samples per second): overlapping Allan deviations at octave τ
/// from 1/fs to N/(8 fs), weighted by the degrees of freedom of the noise type the fit finds
/// dominant at each τ (iterated from the identification of
/// [`super::confidence::identify_noise`]).
///
/// The Allan variances at neighbouring τ of one record are correlated, which the weighted
/// least squares' covariance ignores (it understates the spread of B by ~1.6× in the suite's
/// round trip). The 1σ uncertainties are therefore those of a **parametric bootstrap**:
/// `replicas` series of the same length drawn from the fitted model through the simulator's
/// noise generator (stream `(seed, k)`; the rate ramp added as the drift `R·t`), each fitted
/// the same way; a coefficient's σ is the standard deviation of its replicas. `replicas = 0`
/// keeps the covariance.
///
/// # Errors
/// As [`fit_ieee952`] and [`crate::allan::overlapping_adev`]; [`Error::InvalidParameter`]
/// naming `samples` for a series too short to fit.
pub fn fit_series(
    y: &[f64],
    fs_hz: f64,
    terms: &[FitTerm],
    replicas: usize,
    seed: u64,
) -> Result<Ieee952Fit> {
    // Data beyond 1e±100 are fitted (and bootstrapped) at unit size and the coefficients
    // rescaled: each scales as the data, exactly for the power of two k.
    let (unit, k) = crate::stats::rescaled(y)?;
    fit_series_unit(&unit, fs_hz, terms, replicas, seed).map(|f| f.rescaled(k))
}

/// [`fit_series`] of data of ordinary size.
fn fit_series_unit(
    y: &[f64],
    fs_hz: f64,
    terms: &[FitTerm],
    replicas: usize,
    seed: u64,
) -> Result<Ieee952Fit> {
    let taus = octave_taus(y.len(), fs_hz);
    if taus.len() < terms.len().max(2) {
        return Err(Error::invalid(
            "samples",
            format!(
                "{} samples give {} octave averaging times up to N/8: too few to fit {} \
                 coefficients",
                y.len(),
                taus.len(),
                terms.len()
            ),
        ));
    }
    if replicas != 0 && replicas < MIN_BOOTSTRAP {
        return Err(Error::invalid(
            "replicas",
            format!(
                "a bootstrap needs at least {MIN_BOOTSTRAP} replicas for its standard deviations \
                 to mean anything, got {replicas} (0 keeps the covariance)"
            ),
        ));
    }
    let work = replicas as f64 * y.len() as f64;
    if work > MAX_BOOTSTRAP_WORK {
        return Err(Error::invalid(
            "replicas",
            format!(
                "{replicas} replicas of {} samples are {work:.3e} replica-samples, more than \
                 the limit of {MAX_BOOTSTRAP_WORK:e}: use at most {} replicas",
                y.len(),
                (MAX_BOOTSTRAP_WORK / y.len().max(1) as f64).floor()
            ),
        ));
    }
    let mut fit = fit_once(y, fs_hz, &taus, terms)?;
    if replicas == 0 {
        return Ok(fit);
    }
    // The replicas' red terms keep power down to 1/(4T), below the record's 1/T as IEEE 952's
    // noises have (the engine's default 1/T would understate K's long-τ variance).
    let t_s = y.len() as f64 / fs_hz;
    let model = match fit.model("fit", Some(fs_hz)).and_then(|m| {
        let terms = m
            .terms()
            .iter()
            .map(|t| match t.shape() {
                crate::psd::Shape::PowerLaw(p) if p.exponent() < 0.0 => {
                    t.clone().with_band(Some(0.25 / t_s), t.f_max_hz())
                }
                _ => Ok(t.clone()),
            })
            .collect::<Result<Vec<_>>>()?;
        crate::psd::AccelerometerModel::new("fit", terms)
    }) {
        Ok(m) => Some(m),
        Err(_) if fit.rate_ramp() > 0.0 => None,
        Err(e) => return Err(e),
    };
    let record = crate::Record::new(fs_hz, y.len() as f64 / fs_hz)?;
    let generator = match &model {
        Some(m) => Some(crate::synthesis::noise::NoiseGenerator::new(
            &m.band_limited(&record)?,
            &record,
        )),
        None => None,
    };
    let ramp = fit.rate_ramp();
    use rayon::prelude::*;
    let values: Vec<Vec<f64>> = (0..replicas as u64)
        .into_par_iter()
        .map(|k| -> Result<Vec<f64>> {
            let mut out = vec![vec![0.0; y.len()]];
            if let Some(g) = &generator {
                let mut rng = crate::synthesis::rng::Stream::new(seed, k);
                let mut scratch = crate::synthesis::noise::NoiseScratch::default();
                g.generate(&mut rng, &mut scratch, &mut out);
            }
            let mut series = out.pop().unwrap_or_default();
            for (i, v) in series.iter_mut().enumerate() {
                *v += ramp * i as f64 / fs_hz;
            }
            let f = fit_once(&series, fs_hz, &taus, terms)?;
            Ok(f.coefficients.iter().map(|c| c.value).collect())
        })
        .collect::<Result<_>>()?;
    for (j, c) in fit.coefficients.iter_mut().enumerate() {
        let n = values.len() as f64;
        let mean = values.iter().map(|v| v[j]).sum::<f64>() / n;
        let var = values.iter().map(|v| (v[j] - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
        c.sigma = var.sqrt();
        c.bootstrap_bias = mean - c.value;
        c.resolved = c.value > 2.0 * c.sigma;
    }
    fit.uncertainty = "bootstrap".to_string();
    fit.bootstrap_replicas = replicas;
    fit.bootstrap_seed = Some(seed);
    Ok(fit)
}

#[cfg(test)]
mod least_squares {
    use super::wls;

    /// Exact data on five of IEEE 952's bases (τ⁻² … τ²) over a narrow span, τ = 1…3 s, where
    /// they are nearly dependent: the scaled design's condition number is 2.4e3, so the normal
    /// equations' is 5.8e6 (numpy on the same data: 7e-9 relative error by the normal
    /// equations' inverse, 7e-14 by QR). The QR solve recovers the coefficients to 1e-11.
    #[test]
    #[allow(clippy::needless_range_loop)] // (AᵀWA)·cov indexed as the matrices are written
    fn recovers_exact_coefficients_on_nearly_dependent_bases() {
        let tau: Vec<f64> = (0..25).map(|i| 1.0 + 2.0 * i as f64 / 24.0).collect();
        let truth = [2e-12, 3e-12, 5e-12, 7e-12, 1e-12];
        let a: Vec<Vec<f64>> = tau
            .iter()
            .map(|t| vec![t.powi(-2), 1.0 / t, 1.0, *t, t * t])
            .collect();
        let y: Vec<f64> = a
            .iter()
            .map(|r| r.iter().zip(&truth).map(|(x, c)| x * c).sum())
            .collect();
        // Relative weights, as the fit uses: each point's misfit relative to its value.
        let w: Vec<f64> = y.iter().map(|v| 1.0 / (v * v)).collect();
        let (c, cov, chi2) = wls(&a, &y, &w, &[0, 1, 2, 3, 4]).expect("full rank");
        for (got, want) in c.iter().zip(&truth) {
            assert!(
                ((got - want) / want).abs() < 1e-11,
                "{got:e} against {want:e}"
            );
        }
        assert!(chi2 < 1e-18, "chi2 {chi2:e}");
        // The covariance is the inverse of AᵀWA: (AᵀWA)·cov = I to 1e-7 (cond 5.8e6 · ε).
        for p in 0..5 {
            for q in 0..5 {
                let v: f64 = (0..5)
                    .map(|k| {
                        (0..a.len()).map(|i| w[i] * a[i][p] * a[i][k]).sum::<f64>() * cov[k][q]
                    })
                    .sum();
                let want = if p == q { 1.0 } else { 0.0 };
                assert!((v - want).abs() < 1e-7, "({p},{q}): {v:e}");
            }
        }
        // A repeated column is singular.
        assert!(wls(&a, &y, &w, &[1, 1]).is_none());
    }
}
