//! One-sided power spectral densities and accelerometer noise models.
//!
//! Every spectrum here is a **one-sided** PSD `G(f)`, `f ≥ 0`, in `[unit]²/Hz`, normalised so
//! that `∫₀^∞ G(f) df` is the variance. The ASD is `√G`.
//!
//! An [`AccelerometerModel`] is a sum of [`Term`]s, each a [`PowerLaw`] or a
//! [`MeasuredSpectrum`] limited to a band `[f_min_hz, f_max_hz]`. Before it is used for a record
//! it is resolved into a [`BandLimitedModel`] (see [`AccelerometerModel::band_limited`]), which
//! fixes the lowest frequency of every term by the rule in the crate docs ("Lowest frequency").

mod bins;
mod estimate;
pub mod ieee952;
pub mod lpsd;
mod measured;
mod model;
mod power_law;
pub mod resonator;
pub mod sensor_models;

pub use estimate::{welch, Welch};
pub use ieee952::{Ieee952, Quantity};
pub use measured::{Extrapolation, MeasuredSpectrum};
pub use model::{
    check_noise_scale, AccelerometerModel, BandLimitedModel, BandLimitedTerm, Shape, Term,
};
pub use power_law::PowerLaw;
pub use resonator::{Damping, Readout, Resonator};
pub use sensor_models::SensorModels;

/// A one-sided power spectral density G(f) in `[unit]²/Hz`.
pub trait Psd {
    /// G at `f_hz` (≥ 0). May be infinite at `f_hz = 0` for red spectra.
    fn psd(&self, f_hz: f64) -> f64;

    /// Amplitude spectral density √G(f) in `[unit]/√Hz`.
    fn asd(&self, f_hz: f64) -> f64 {
        self.psd(f_hz).sqrt()
    }
}

impl<F: Fn(f64) -> f64> Psd for F {
    fn psd(&self, f_hz: f64) -> f64 {
        self(f_hz)
    }
}
