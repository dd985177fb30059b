//! Comparison-device files (TOML): a conventional IMU, accelerometer or gyro described by its
//! datasheet's IEEE 952 terms. The format is a contract:
//!
//! ```toml
//! name = "ADIS16490 tactical MEMS IMU"
//! source = "Analog Devices ADIS16490 data sheet, Rev. ..., Table 1"
//! uncertain = ["rate random walk: not stated, left out"]   # optional
//! [accelerometer]                 # optional; compared with GF-INS linear acceleration
//! kind = "ieee952"
//! random_walk = "0.008 m/s/sqrt(h)"
//! bias_instability_adev = "3.6 ug"
//! [gyro]                          # optional; compared with GF-INS angular velocity
//! kind = "ieee952"
//! random_walk = "0.09 deg/sqrt(h)"
//! bias_instability_adev = "1.8 deg/h"
//! ```
//!
//! At least one of `[accelerometer]` and `[gyro]`. Coefficients are `"<value> <unit>"`
//! strings; see [`crate::psd::ieee952`] for the accepted units and conventions.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::toml_error;
use crate::error::{Error, Result};
use crate::psd::ieee952::{Ieee952, Ieee952Text, Quantity};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DeviceFile {
    name: String,
    source: String,
    #[serde(default)]
    uncertain: Vec<String>,
    accelerometer: Option<toml::Spanned<SensorSection>>,
    gyro: Option<toml::Spanned<SensorSection>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SensorSection {
    kind: String,
    random_walk: Option<String>,
    bias_instability: Option<String>,
    bias_instability_adev: Option<String>,
    rate_random_walk: Option<String>,
}

impl SensorSection {
    fn terms(&self) -> Ieee952Text {
        Ieee952Text {
            random_walk: self.random_walk.clone(),
            bias_instability: self.bias_instability.clone(),
            bias_instability_adev: self.bias_instability_adev.clone(),
            rate_random_walk: self.rate_random_walk.clone(),
        }
    }
}

/// A comparison device.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Device {
    /// Human-readable name.
    pub name: String,
    /// Where the numbers come from.
    pub source: String,
    /// Values the file flags as uncertain.
    pub uncertain: Vec<String>,
    /// Accelerometer terms (m/s²), if the device has one.
    pub accelerometer: Option<Ieee952>,
    /// Gyro terms (rad/s), if the device has one.
    pub gyro: Option<Ieee952>,
}

impl Device {
    /// The terms for `q`, if the device measures it.
    pub fn terms(&self, q: Quantity) -> Option<&Ieee952> {
        match q {
            Quantity::LinearAcceleration => self.accelerometer.as_ref(),
            Quantity::AngularVelocity => self.gyro.as_ref(),
        }
    }
}

/// A device file shipped inside the binary (the device files of `models/`).
pub type BundledDevice = super::BundledFile;

/// The bundled comparison devices.
pub fn bundled_devices() -> &'static [BundledDevice] {
    const DEVICES: &[BundledDevice] = &[
        BundledDevice {
            name: "adis16490",
            path: "models/adis16490.toml",
            text: include_str!("../../models/adis16490.toml"),
        },
        BundledDevice {
            name: "astrix-ns",
            path: "models/astrix-ns.toml",
            text: include_str!("../../models/astrix-ns.toml"),
        },
    ];
    DEVICES
}

/// Loads a device file; a path that does not exist but names a bundled device
/// (`adis16490`, `astrix-ns`, or its `models/…` path) loads that device.
///
/// # Errors
/// [`Error::Io`] if unreadable; [`Error::Parse`] with `file:line:column` for TOML errors,
/// `file: [gyro] field` for invalid values.
pub fn load_device(path: &Path) -> Result<Device> {
    if let Some(b) = super::bundled_in(bundled_devices(), path) {
        return parse_device(b.text, b.path);
    }
    let text = crate::files::read_text(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_device(&text, &path.display().to_string())
}

/// Parses device TOML; `file` names it in messages.
///
/// # Errors
/// As [`load_device`].
pub fn parse_device(text: &str, file: &str) -> Result<Device> {
    let raw: DeviceFile = toml::from_str(text).map_err(|e| toml_error(file, text, &e))?;
    let section =
        |s: &Option<toml::Spanned<SensorSection>>, table: &str, q| -> Result<Option<Ieee952>> {
            let Some(s) = s else { return Ok(None) };
            let line = super::line_col(text, s.span().start).0;
            let at = format!("{file}:{line}: [{table}]");
            let s = s.get_ref();
            if s.kind != "ieee952" {
                return Err(Error::parse(
                    at,
                    format!(
                        "kind = {:?} is not supported; use kind = \"ieee952\"",
                        s.kind
                    ),
                ));
            }
            s.terms().resolve(q).map(Some).map_err(|e| match e {
                Error::InvalidParameter { field, message } => {
                    Error::parse(at, format!("{field}: {message}"))
                }
                other => other,
            })
        };
    let accelerometer = section(
        &raw.accelerometer,
        "accelerometer",
        Quantity::LinearAcceleration,
    )?;
    let gyro = section(&raw.gyro, "gyro", Quantity::AngularVelocity)?;
    if accelerometer.is_none() && gyro.is_none() {
        return Err(Error::parse(
            file,
            "a device needs an [accelerometer] or a [gyro] table (or both)",
        ));
    }
    Ok(Device {
        name: raw.name,
        source: raw.source,
        uncertain: raw.uncertain,
        accelerometer,
        gyro,
    })
}
