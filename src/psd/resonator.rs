//! Opto-mechanical resonator noise: thermal (Brownian) noise of the test mass and read-out
//! (displacement) noise referred to acceleration through the mechanical susceptibility.
//!
//! A test mass `m` on a spring of resonance `ω₀ = 2π f₀` responds to an acceleration `a` as
//! `x = χ(ω)·a` with the susceptibility
//!
//! * viscous damping (quality factor `Q`): `χ = 1/(ω₀² − ω² + iωω₀/Q)`;
//! * structural damping (loss angle `φ`): `χ = 1/(ω₀²(1 + iφ) − ω²)`.
//!
//! Every spectrum below is one-sided, in (m/s²)²/Hz, with `ω = 2πf`:
//!
//! | component | viscous | structural |
//! |---|---|---|
//! | thermal | `4k_BTω₀/(mQ)` (white) | `4k_BTω₀²φ/(mω)` (∝ 1/f) |
//! | read-out | `S_x(f)·|ω₀² − ω² + iωω₀/Q|²` | `S_x(f)·|ω₀²(1 + iφ) − ω²|²` |
//!
//! with the read-out displacement noise `S_x(f) = x_n²·(1 + f_c/f)` (white `x_n` in m/√Hz and an
//! optional 1/f excess below the corner `f_c`). The two thermal forms agree at `ω = ω₀` when
//! `φ = 1/Q`; the read-out term is flat (`x_n·ω₀²` in ASD) well below resonance and rises as
//! `ω⁴` above it.
//!
//! A [`Resonator`] becomes model [`Term`]s labelled by component (`thermal`, `read-out`,
//! `read-out 1/f excess`), so a budget reports each on its own.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use super::{PowerLaw, Psd, Shape, Term};
use crate::error::{num, Error, Result};

/// Boltzmann's constant, J/K (exact in the 2019 SI).
pub const BOLTZMANN_J_K: f64 = 1.380_649e-23;

/// Component label of the thermal term.
pub const THERMAL: &str = "thermal";
/// Component label of the white read-out term.
pub const READOUT: &str = "read-out";
/// Component label of the read-out's 1/f excess.
pub const READOUT_EXCESS: &str = "read-out 1/f excess";

/// How the resonator dissipates.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Damping {
    /// Velocity-proportional damping with quality factor `Q` (gas, eddy currents).
    Viscous {
        /// Mechanical quality factor `Q` (> 0).
        quality_factor: f64,
    },
    /// Frequency-independent internal loss of the spring material (loss angle `φ`).
    Structural {
        /// Loss angle `φ` (> 0, rad); `φ = 1/Q` at resonance.
        loss_angle: f64,
    },
}

impl Damping {
    fn validate(self) -> Result<Self> {
        let (field, v) = match self {
            Damping::Viscous { quality_factor } => ("quality_factor", quality_factor),
            Damping::Structural { loss_angle } => ("loss_angle", loss_angle),
        };
        if v.is_finite() && v > 0.0 {
            Ok(self)
        } else {
            Err(Error::invalid(
                field,
                format!("must be finite and > 0, got {}", num(v)),
            ))
        }
    }

    /// `|χ(f)|⁻²` for resonance `f0_hz`, in s⁻⁴.
    fn inverse_susceptibility_sq(self, f0_hz: f64, f_hz: f64) -> f64 {
        let w0 = 2.0 * PI * f0_hz;
        let w = 2.0 * PI * f_hz;
        let w02 = w0 * w0;
        match self {
            Damping::Viscous { quality_factor: q } => {
                let re = w02 - w * w;
                let im = w * w0 / q;
                re * re + im * im
            }
            Damping::Structural { loss_angle: phi } => {
                let re = w02 - w * w;
                let im = w02 * phi;
                re * re + im * im
            }
        }
    }
}

/// Read-out noise referred to acceleration: a displacement power law
/// `S_x(f) = displacement_psd_at_1hz · f^displacement_exponent` (m²/Hz) times `|χ(f)|⁻²`.
///
/// Fields are private: a `Readout` is always validated ([`Readout::new`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ReadoutFields")]
pub struct Readout {
    displacement_psd_at_1hz: f64,
    displacement_exponent: f64,
    resonance_hz: f64,
    damping: Damping,
}

#[derive(Deserialize)]
struct ReadoutFields {
    displacement_psd_at_1hz: f64,
    displacement_exponent: f64,
    resonance_hz: f64,
    damping: Damping,
}

impl TryFrom<ReadoutFields> for Readout {
    type Error = Error;
    fn try_from(r: ReadoutFields) -> Result<Self> {
        Readout::new(
            r.displacement_psd_at_1hz,
            r.displacement_exponent,
            r.resonance_hz,
            r.damping,
        )
    }
}

impl Readout {
    /// A validated read-out term.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the field: the level must be finite and ≥ 0, the
    /// exponent finite, the resonance finite and > 0, the damping finite and > 0.
    pub fn new(
        displacement_psd_at_1hz: f64,
        displacement_exponent: f64,
        resonance_hz: f64,
        damping: Damping,
    ) -> Result<Self> {
        if !(displacement_psd_at_1hz.is_finite() && displacement_psd_at_1hz >= 0.0) {
            return Err(Error::invalid(
                "displacement_psd_at_1hz",
                format!(
                    "must be finite and >= 0 m^2/Hz, got {}",
                    num(displacement_psd_at_1hz)
                ),
            ));
        }
        if !displacement_exponent.is_finite() {
            return Err(Error::invalid(
                "displacement_exponent",
                format!("must be finite, got {}", num(displacement_exponent)),
            ));
        }
        check_positive("resonance_hz", resonance_hz, "Hz")?;
        Ok(Readout {
            displacement_psd_at_1hz,
            displacement_exponent,
            resonance_hz,
            damping: damping.validate()?,
        })
    }

    /// Displacement PSD at 1 Hz, m²/Hz.
    pub fn displacement_psd_at_1hz(&self) -> f64 {
        self.displacement_psd_at_1hz
    }

    /// Exponent of the displacement PSD (0 white, −1 the 1/f excess).
    pub fn displacement_exponent(&self) -> f64 {
        self.displacement_exponent
    }

    /// Resonance frequency `f₀`, Hz.
    pub fn resonance_hz(&self) -> f64 {
        self.resonance_hz
    }

    /// The damping that shapes the susceptibility.
    pub fn damping(&self) -> Damping {
        self.damping
    }

    /// The same term with its PSD multiplied by `factor` ≥ 0.
    pub(crate) fn scaled(&self, factor: f64) -> Result<Self> {
        Readout::new(
            self.displacement_psd_at_1hz * factor,
            self.displacement_exponent,
            self.resonance_hz,
            self.damping,
        )
    }
}

impl Psd for Readout {
    fn psd(&self, f_hz: f64) -> f64 {
        if self.displacement_psd_at_1hz == 0.0 {
            return 0.0;
        }
        let sx = if self.displacement_exponent == 0.0 {
            self.displacement_psd_at_1hz
        } else {
            self.displacement_psd_at_1hz * f_hz.powf(self.displacement_exponent)
        };
        sx * self
            .damping
            .inverse_susceptibility_sq(self.resonance_hz, f_hz)
    }
}

fn check_positive(field: &str, v: f64, unit: &str) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(
            field,
            format!("must be finite and > 0 {unit}, got {}", num(v)),
        ))
    }
}

/// A mechanical resonator read out interferometrically: the physical parameters of
/// `kind = "resonator"` in a model file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resonator {
    /// Test mass, kg.
    pub mass_kg: f64,
    /// Resonance frequency `f₀`, Hz.
    pub resonance_hz: f64,
    /// Damping: quality factor (viscous) or loss angle (structural).
    pub damping: Damping,
    /// Temperature, K.
    pub temperature_k: f64,
    /// White read-out displacement noise `x_n`, m/√Hz (0: no read-out term).
    pub readout_displacement_asd_m: f64,
    /// Corner below which the read-out has a 1/f excess (`S_x = x_n²(1 + f_c/f)`), Hz.
    pub readout_corner_hz: Option<f64>,
}

impl Resonator {
    /// Checks every parameter.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first field that is not finite and positive
    /// (`readout_displacement_asd_m` may be 0).
    pub fn validate(&self) -> Result<()> {
        check_positive("mass_kg", self.mass_kg, "kg")?;
        check_positive("resonance_hz", self.resonance_hz, "Hz")?;
        self.damping.validate()?;
        check_positive("temperature_k", self.temperature_k, "K")?;
        let x = self.readout_displacement_asd_m;
        if !(x.is_finite() && x >= 0.0) {
            return Err(Error::invalid(
                "readout_displacement_asd_m",
                format!("must be finite and >= 0 m/sqrt(Hz), got {}", num(x)),
            ));
        }
        if let Some(fc) = self.readout_corner_hz {
            check_positive("readout_corner_hz", fc, "Hz")?;
        }
        Ok(())
    }

    /// `ω₀ = 2πf₀`, rad/s.
    pub fn angular_resonance_rad_s(&self) -> f64 {
        2.0 * PI * self.resonance_hz
    }

    /// The thermal term as a power law: white `4k_BTω₀/(mQ)` (viscous) or
    /// `4k_BTω₀²φ/(mω)` = `(4k_BTω₀²φ/(2πm))·f⁻¹` (structural), (m/s²)²/Hz.
    ///
    /// # Errors
    /// As [`Resonator::validate`].
    pub fn thermal(&self) -> Result<PowerLaw> {
        self.validate()?;
        let four_kt = 4.0 * BOLTZMANN_J_K * self.temperature_k;
        let w0 = self.angular_resonance_rad_s();
        let (level, exponent, fields) = match self.damping {
            Damping::Viscous { quality_factor: q } => (
                four_kt * w0 / (self.mass_kg * q),
                0.0,
                "4kT(2 pi resonance_hz)/(mass_kg quality_factor)",
            ),
            Damping::Structural { loss_angle: phi } => (
                four_kt * w0 * w0 * phi / (self.mass_kg * 2.0 * PI),
                -1.0,
                "4kT(2 pi resonance_hz)^2 loss_angle/(2 pi mass_kg)",
            ),
        };
        // Name the fields written, not the derived level.
        if !level.is_finite() || (level > 0.0 && !level.is_normal()) {
            return Err(Error::invalid(
                "mass_kg",
                format!(
                    "the thermal PSD {fields} = {} (m/s^2)^2/Hz is outside f64's range: check \
                     mass_kg, resonance_hz, temperature_k and the damping",
                    num(level)
                ),
            ));
        }
        PowerLaw::new(level, exponent)
    }

    /// The read-out terms: white, and the 1/f excess when a corner is given.
    ///
    /// # Errors
    /// As [`Resonator::validate`].
    pub fn readout(&self) -> Result<Vec<Readout>> {
        self.validate()?;
        let sx = self.readout_displacement_asd_m * self.readout_displacement_asd_m;
        if sx == 0.0 && self.readout_displacement_asd_m == 0.0 {
            return Ok(Vec::new());
        }
        if !(sx.is_normal() && sx.is_finite()) {
            return Err(Error::invalid(
                "readout_displacement_asd_m",
                format!(
                    "its square {:e}^2 is outside f64's normal range",
                    self.readout_displacement_asd_m
                ),
            ));
        }
        if let Some(fc) = self.readout_corner_hz {
            if !(sx * fc).is_finite() {
                return Err(Error::invalid(
                    "readout_corner_hz",
                    format!(
                        "the 1/f read-out level readout_displacement_asd_m^2 x readout_corner_hz \
                         = {:e} m^2 overflows f64",
                        sx * fc
                    ),
                ));
            }
        }
        let mut out = vec![Readout::new(sx, 0.0, self.resonance_hz, self.damping)?];
        if let Some(fc) = self.readout_corner_hz {
            out.push(Readout::new(
                sx * fc,
                -1.0,
                self.resonance_hz,
                self.damping,
            )?);
        }
        Ok(out)
    }

    /// Total acceleration-equivalent PSD at `f_hz`, (m/s²)²/Hz.
    ///
    /// # Errors
    /// As [`Resonator::validate`].
    pub fn psd(&self, f_hz: f64) -> Result<f64> {
        Ok(self.thermal()?.psd(f_hz) + self.readout()?.iter().map(|r| r.psd(f_hz)).sum::<f64>())
    }

    /// The model terms, each labelled with its component ([`THERMAL`], [`READOUT`],
    /// [`READOUT_EXCESS`]).
    ///
    /// # Errors
    /// As [`Resonator::validate`].
    pub fn terms(&self) -> Result<Vec<Term>> {
        let mut terms = vec![Term::new(Shape::PowerLaw(self.thermal()?)).with_component(THERMAL)];
        for (i, r) in self.readout()?.into_iter().enumerate() {
            let label = if i == 0 { READOUT } else { READOUT_EXCESS };
            terms.push(Term::new(Shape::Readout(r)).with_component(label));
        }
        Ok(terms)
    }
}
