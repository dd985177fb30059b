use serde::{Deserialize, Serialize};

use super::Psd;
use crate::error::{Error, Result};

/// `G(f) = psd_at_1hz · f^exponent`, one-sided, `[unit]²/Hz`.
///
/// Exponent 0 is white noise; −1 is flicker (1/f); −2 is a random walk of the quantity.
///
/// Fields are private: a `PowerLaw` is always validated ([`PowerLaw::new`]), also when read
/// back from a saved output.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "PowerLawFields")]
pub struct PowerLaw {
    psd_at_1hz: f64,
    exponent: f64,
}

#[derive(Deserialize)]
struct PowerLawFields {
    psd_at_1hz: f64,
    exponent: f64,
}

impl TryFrom<PowerLawFields> for PowerLaw {
    type Error = Error;
    fn try_from(p: PowerLawFields) -> Result<Self> {
        PowerLaw::new(p.psd_at_1hz, p.exponent)
    }
}

impl PowerLaw {
    /// A validated power law: `psd_at_1hz` finite and ≥ 0, `exponent` finite.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the field.
    pub fn new(psd_at_1hz: f64, exponent: f64) -> Result<Self> {
        if !(psd_at_1hz.is_finite() && psd_at_1hz >= 0.0) {
            return Err(Error::invalid(
                "psd_at_1hz",
                format!("must be finite and >= 0 (m/s^2)^2/Hz, got {psd_at_1hz}"),
            ));
        }
        if !exponent.is_finite() {
            return Err(Error::invalid(
                "exponent",
                format!("must be finite, got {exponent}"),
            ));
        }
        Ok(PowerLaw {
            psd_at_1hz,
            exponent,
        })
    }

    /// G(1 Hz) in `[unit]²/Hz`.
    pub fn psd_at_1hz(&self) -> f64 {
        self.psd_at_1hz
    }

    /// PSD exponent (the ASD exponent is half of it).
    pub fn exponent(&self) -> f64 {
        self.exponent
    }

    /// From the ASD at 1 Hz (`[unit]/√Hz`) and the **PSD** exponent.
    ///
    /// # Errors
    /// As [`PowerLaw::new`], naming `asd_at_1hz`.
    pub fn from_asd(asd_at_1hz: f64, exponent: f64) -> Result<Self> {
        if !(asd_at_1hz.is_finite() && asd_at_1hz >= 0.0) {
            return Err(Error::invalid(
                "asd_at_1hz",
                format!("must be finite and >= 0 m/s^2/sqrt(Hz), got {asd_at_1hz}"),
            ));
        }
        let psd = asd_at_1hz * asd_at_1hz;
        if asd_at_1hz > 0.0 && !psd.is_normal() {
            return Err(Error::invalid(
                "asd_at_1hz",
                format!(
                    "its square {asd_at_1hz:e}^2 is outside f64's normal range (the PSD would \
                     be {psd:e})"
                ),
            ));
        }
        PowerLaw::new(psd, exponent)
    }
}

impl Psd for PowerLaw {
    fn psd(&self, f_hz: f64) -> f64 {
        if self.exponent == 0.0 {
            self.psd_at_1hz
        } else {
            self.psd_at_1hz * f_hz.powf(self.exponent)
        }
    }
}
