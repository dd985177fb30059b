//! IEEE Std 952 noise terms (random walk, bias instability, rate random walk), as datasheets
//! state them, and their one-sided PSD and Allan deviation.
//!
//! IEEE 952 writes its PSDs **two-sided**; this crate's are one-sided (twice as large). With
//! `N` the random-walk coefficient (`[unit]/√Hz`), `B` the bias-instability coefficient
//! (`[unit]`) and `K` the rate-random-walk coefficient (`[unit]·√Hz`):
//!
//! | term | IEEE 952 (two-sided) | one-sided `G(f)` here | `σ²(τ)` |
//! |---|---|---|---|
//! | random walk | `N²` | `2N²` | `N²/τ` |
//! | bias instability | `(B²/2π)/f` | `B²/(π f)` | `(2 ln 2/π) B²` (floor `0.664 B`) |
//! | rate random walk | `(K/2π)²/f²` | `K²/(2π² f²)` | `K²τ/3` |
//!
//! The Allan variances follow from this crate's closed forms (white `G₀/(2τ)`, `h/f → 2 ln 2·h`,
//! `h/f² → (2π²/3)hτ`), so a term model and its PSD agree exactly. The bias-instability PSD is
//! taken as `1/f` at every frequency (IEEE 952 cuts it above a corner `f₀`; datasheets do not
//! state one). Quantization and rate ramp are not modelled.

use serde::{Deserialize, Serialize};

use super::{PowerLaw, Psd};
use crate::error::{Error, Result};

/// Standard gravity, m/s² (for µg, mg, g units).
pub const STANDARD_GRAVITY_M_S2: f64 = 9.806_65;

/// `√(2 ln 2/π)`: the Allan-deviation floor of bias instability per unit `B`.
pub const BIAS_INSTABILITY_FLOOR: f64 = 0.664_282_470_267_960_1;

/// What a device measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// An accelerometer: m/s².
    LinearAcceleration,
    /// A gyro: rad/s.
    AngularVelocity,
}

impl Quantity {
    /// The SI unit of the measured quantity.
    pub fn unit(self) -> &'static str {
        match self {
            Quantity::LinearAcceleration => "m/s^2",
            Quantity::AngularVelocity => "rad/s",
        }
    }
}

/// The three coefficients a term can state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Coefficient {
    /// `N`, velocity or angle random walk.
    RandomWalk,
    /// `B`, bias instability (or its Allan floor `0.664 B`).
    BiasInstability,
    /// `K`, rate random walk.
    RateRandomWalk,
}

/// Accepted units of each coefficient, and their value in SI (`m/s²`, `rad/s` based).
fn units(q: Quantity, c: Coefficient) -> &'static [(&'static str, f64)] {
    use std::f64::consts::PI;
    const DEG: f64 = PI / 180.0;
    const G: f64 = STANDARD_GRAVITY_M_S2;
    match (q, c) {
        (Quantity::AngularVelocity, Coefficient::RandomWalk) => &[
            ("rad/s/sqrt(hz)", 1.0),
            ("rad/sqrt(s)", 1.0),
            ("deg/sqrt(h)", DEG / 60.0),
            ("deg/sqrt(s)", DEG),
            ("deg/s/sqrt(hz)", DEG),
            ("deg/h/sqrt(hz)", DEG / 3600.0),
        ],
        (Quantity::AngularVelocity, Coefficient::BiasInstability) => {
            &[("rad/s", 1.0), ("deg/s", DEG), ("deg/h", DEG / 3600.0)]
        }
        (Quantity::AngularVelocity, Coefficient::RateRandomWalk) => &[
            ("rad/s/sqrt(s)", 1.0),
            ("rad/s^1.5", 1.0),
            ("deg/s/sqrt(s)", DEG),
            ("deg/h/sqrt(h)", DEG / 3600.0 / 60.0),
            ("deg/h^1.5", DEG / 3600.0 / 60.0),
        ],
        (Quantity::LinearAcceleration, Coefficient::RandomWalk) => &[
            ("m/s^2/sqrt(hz)", 1.0),
            ("m/s/sqrt(s)", 1.0),
            ("m/s/sqrt(h)", 1.0 / 60.0),
            ("ft/s/sqrt(h)", 0.3048 / 60.0),
            ("ug/sqrt(hz)", 1e-6 * G),
            ("mg/sqrt(hz)", 1e-3 * G),
            ("g/sqrt(hz)", G),
        ],
        (Quantity::LinearAcceleration, Coefficient::BiasInstability) => {
            &[("m/s^2", 1.0), ("ug", 1e-6 * G), ("mg", 1e-3 * G), ("g", G)]
        }
        (Quantity::LinearAcceleration, Coefficient::RateRandomWalk) => &[
            ("m/s^2/sqrt(s)", 1.0),
            ("m/s^3/sqrt(hz)", 1.0),
            ("ug/sqrt(s)", 1e-6 * G),
            ("ug/sqrt(h)", 1e-6 * G / 60.0),
            ("m/s/h/sqrt(h)", 1.0 / 3600.0 / 60.0),
        ],
    }
}

/// Normalises a unit as typed: lower case, no spaces, `°`→`deg`, `µ`/`μ`→`u`, `√x`→`sqrt(x)`,
/// `hr`→`h`, `sec`→`s`.
fn normalise_unit(unit: &str) -> String {
    let mut u: String = unit
        .chars()
        .filter(|c| !c.is_whitespace())
        .collect::<String>()
        .to_lowercase()
        .replace('°', "deg")
        .replace(['µ', 'μ'], "u")
        .replace("²", "^2")
        .replace("sqrt(hr)", "sqrt(h)")
        .replace("/hr", "/h")
        .replace("/sec", "/s");
    while let Some(i) = u.find('√') {
        let rest = &u[i + '√'.len_utf8()..];
        let word: String = rest.chars().take_while(|c| c.is_alphabetic()).collect();
        let word = if word == "hr" { "h".to_string() } else { word };
        let len = rest
            .chars()
            .take_while(|c| c.is_alphabetic())
            .map(char::len_utf8)
            .sum::<usize>();
        u = format!("{}sqrt({word}){}", &u[..i], &rest[len..]);
    }
    u
}

/// Parses `"<value> <unit>"` (e.g. `"0.09 deg/sqrt(h)"`, `"3.6 µg"`) for one coefficient
/// into SI. `field` names it in errors.
///
/// # Errors
/// [`Error::InvalidParameter`] naming `field` for a missing or non-finite or negative number
/// or an unknown unit (the message lists the accepted ones).
pub fn parse_coefficient(text: &str, q: Quantity, c: Coefficient, field: &str) -> Result<f64> {
    let t = text.trim();
    let split = t.find(|ch: char| ch.is_whitespace()).unwrap_or_else(|| {
        // "0.09deg/sqrt(h)": the number ends where the unit's first letter begins
        t.find(|ch: char| ch.is_alphabetic() || ch == '°' || ch == 'µ' || ch == 'μ')
            .unwrap_or(t.len())
    });
    let (num, unit) = t.split_at(split);
    let accepted = units(q, c);
    let list = || {
        accepted
            .iter()
            .map(|(u, _)| *u)
            .collect::<Vec<_>>()
            .join(", ")
    };
    let value: f64 = num.trim().parse().map_err(|_| {
        Error::invalid(
            field,
            format!(
                "expected \"<number> <unit>\" (units: {}), got {t:?}",
                list()
            ),
        )
    })?;
    if !(value.is_finite() && value >= 0.0) {
        return Err(Error::invalid(
            field,
            format!("must be finite and >= 0, got {value}"),
        ));
    }
    let u = normalise_unit(unit);
    if u.is_empty() {
        return Err(Error::invalid(
            field,
            format!(
                "{t:?} has no unit; for a {} use one of: {}",
                q.unit(),
                list()
            ),
        ));
    }
    let factor = accepted
        .iter()
        .find(|(name, _)| *name == u)
        .map(|(_, f)| *f)
        .ok_or_else(|| {
            Error::invalid(
                field,
                format!(
                    "unknown unit {:?} for {} ({}); accepted: {}",
                    unit.trim(),
                    match q {
                        Quantity::LinearAcceleration => "an accelerometer",
                        Quantity::AngularVelocity => "a gyro",
                    },
                    q.unit(),
                    list()
                ),
            )
        })?;
    Ok(value * factor)
}

/// IEEE 952 term coefficients in SI units of the measured quantity `u` (m/s² or rad/s).
///
/// Fields are private: the coefficients are always validated ([`Ieee952::new`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "Ieee952Fields")]
pub struct Ieee952 {
    quantity: Quantity,
    random_walk: f64,
    bias_instability: f64,
    rate_random_walk: f64,
}

#[derive(Deserialize)]
struct Ieee952Fields {
    quantity: Quantity,
    random_walk: f64,
    bias_instability: f64,
    rate_random_walk: f64,
}

impl TryFrom<Ieee952Fields> for Ieee952 {
    type Error = Error;
    fn try_from(f: Ieee952Fields) -> Result<Self> {
        Ieee952::new(
            f.quantity,
            f.random_walk,
            f.bias_instability,
            f.rate_random_walk,
        )
    }
}

impl Ieee952 {
    /// A model from SI coefficients.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the coefficient when it is negative or not finite,
    /// or `random_walk` when all three are zero.
    pub fn new(quantity: Quantity, n: f64, b: f64, k: f64) -> Result<Self> {
        for (name, v) in [
            ("random_walk", n),
            ("bias_instability", b),
            ("rate_random_walk", k),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::invalid(
                    name,
                    format!("must be finite and >= 0, got {v}"),
                ));
            }
        }
        if n == 0.0 && b == 0.0 && k == 0.0 {
            return Err(Error::invalid(
                "random_walk",
                "an ieee952 term needs at least one of random_walk, bias_instability, \
                 rate_random_walk",
            ));
        }
        let term = Ieee952 {
            quantity,
            random_walk: n,
            bias_instability: b,
            rate_random_walk: k,
        };
        // A coefficient whose one-sided PSD level (2N², B²/π, K²/2π²) leaves f64's range
        // would silently vanish from the model or overflow it.
        for ((name, v), (level, _)) in [
            ("random_walk", n),
            ("bias_instability", b),
            ("rate_random_walk", k),
        ]
        .into_iter()
        .zip(term.one_sided())
        {
            if v > 0.0 && !(level > 0.0 && level.is_finite()) {
                return Err(Error::invalid(
                    name,
                    format!(
                        "{} is outside what a PSD level can hold (its square leaves f64's range)",
                        crate::error::num(v)
                    ),
                ));
            }
        }
        Ok(term)
    }

    /// What is measured.
    pub fn quantity(&self) -> Quantity {
        self.quantity
    }

    /// Random-walk coefficient `N`, `u/√Hz` (`σ = N/√τ`).
    pub fn random_walk(&self) -> f64 {
        self.random_walk
    }

    /// Bias-instability coefficient `B`, `u` (`σ` floor `0.664·B`).
    pub fn bias_instability(&self) -> f64 {
        self.bias_instability
    }

    /// Rate-random-walk coefficient `K`, `u·√Hz` (`σ = K√(τ/3)`).
    pub fn rate_random_walk(&self) -> f64 {
        self.rate_random_walk
    }

    /// Allan deviation at `tau_s`: `√(N²/τ + (2 ln 2/π)B² + K²τ/3)`.
    pub fn adev(&self, tau_s: f64) -> f64 {
        let b = BIAS_INSTABILITY_FLOOR * self.bias_instability;
        (self.random_walk.powi(2) / tau_s + b * b + self.rate_random_walk.powi(2) * tau_s / 3.0)
            .sqrt()
    }

    /// `(psd_at_1hz, exponent)` of the three one-sided terms: `2N² f⁰`, `(B²/π) f⁻¹`,
    /// `(K²/2π²) f⁻²` (the one place the two-sided coefficients become one-sided).
    fn one_sided(&self) -> [(f64, f64); 3] {
        use std::f64::consts::PI;
        [
            (2.0 * self.random_walk.powi(2), 0.0),
            (self.bias_instability.powi(2) / PI, -1.0),
            (self.rate_random_walk.powi(2) / (2.0 * PI * PI), -2.0),
        ]
    }

    /// The equivalent one-sided power laws (zero coefficients left out): `2N² f⁰`,
    /// `(B²/π) f⁻¹`, `(K²/2π²) f⁻²`.
    pub fn power_laws(&self) -> Vec<PowerLaw> {
        self.one_sided()
            .into_iter()
            .filter(|(p, _)| *p > 0.0)
            .map(|(psd_at_1hz, exponent)| {
                PowerLaw::new(psd_at_1hz, exponent).expect("finite coefficients of a valid term")
            })
            .collect()
    }
}

impl Psd for Ieee952 {
    fn psd(&self, f_hz: f64) -> f64 {
        self.one_sided()
            .iter()
            .filter(|(p, _)| *p > 0.0)
            .map(|&(p, e)| p * f_hz.powf(e))
            .sum()
    }
}

/// The terms of an `ieee952` table as typed: `"<value> <unit>"` strings.
#[derive(Debug, Clone, Default)]
pub struct Ieee952Text {
    /// Random walk `N` (VRW for accelerometers, ARW for gyros).
    pub random_walk: Option<String>,
    /// Bias instability as the IEEE 952 coefficient `B`.
    pub bias_instability: Option<String>,
    /// Bias instability as the flat Allan-deviation floor `0.664·B` (what most datasheets
    /// call "in-run bias stability", read at the minimum of the Allan curve).
    pub bias_instability_adev: Option<String>,
    /// Rate random walk `K`.
    pub rate_random_walk: Option<String>,
}

impl Ieee952Text {
    /// Converts to SI coefficients for a device measuring `q`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the field (see [`parse_coefficient`]), or
    /// `bias_instability` when both it and `bias_instability_adev` are given.
    pub fn resolve(&self, q: Quantity) -> Result<Ieee952> {
        let get = |v: &Option<String>, c, name| -> Result<f64> {
            v.as_deref()
                .map_or(Ok(0.0), |s| parse_coefficient(s, q, c, name))
        };
        let n = get(&self.random_walk, Coefficient::RandomWalk, "random_walk")?;
        let b = match (&self.bias_instability, &self.bias_instability_adev) {
            (Some(_), Some(_)) => {
                return Err(Error::invalid(
                    "bias_instability",
                    "give bias_instability (IEEE B) or bias_instability_adev (the Allan floor \
                     0.664 B), not both",
                ))
            }
            (b, None) => get(b, Coefficient::BiasInstability, "bias_instability")?,
            (None, a) => {
                get(a, Coefficient::BiasInstability, "bias_instability_adev")?
                    / BIAS_INSTABILITY_FLOOR
            }
        };
        let k = get(
            &self.rate_random_walk,
            Coefficient::RateRandomWalk,
            "rate_random_walk",
        )?;
        Ieee952::new(q, n, b, k)
    }
}
