//! Sensor-array files (TOML):
//!
//! ```toml
//! name = "cube, 0.25 m"          # optional
//! [[sensor]]
//! position_m = [0.0, 0.0, -0.25] # from the centre of mass, m
//! axis = [1.0, 1.0, 0.0]         # sensitive axis, normalised on load
//! # ... at least 6 sensors
//! ```

use std::path::Path;

use serde::Deserialize;

use super::toml_error;
use crate::error::{Error, Result};
use crate::geometry::{Sensor, SensorArray};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ArrayFile {
    name: Option<String>,
    sensor: Vec<toml::Spanned<Sensor>>,
}

/// Loads an array file.
///
/// # Errors
/// [`Error::Io`] if unreadable; [`Error::Parse`] naming `file:line:column` for TOML and key
/// errors, `file:line: sensor N` for a bad sensor, fewer than 6 sensors.
pub fn load_array(path: &Path) -> Result<SensorArray> {
    let file = path.display().to_string();
    let text = crate::io::read_text(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_array(&text, &file)
}

/// Parses array TOML; `file` names it in messages.
///
/// # Errors
/// As [`load_array`].
pub fn parse_array(text: &str, file: &str) -> Result<SensorArray> {
    let raw: ArrayFile = toml::from_str(text).map_err(|e| toml_error(file, text, &e))?;
    let name = raw.name.unwrap_or_else(|| file.to_string());
    let lines: Vec<usize> = raw
        .sensor
        .iter()
        .map(|s| super::line_col(text, s.span().start).0)
        .collect();
    let sensors = raw.sensor.into_iter().map(|s| s.into_inner()).collect();
    SensorArray::new(name, sensors).map_err(|e| match e {
        Error::InvalidParameter { field, message } => {
            let loc = field
                .strip_prefix("sensor ")
                .and_then(|n| n.split(' ').next())
                .and_then(|n| n.parse::<usize>().ok())
                .and_then(|n| lines.get(n.wrapping_sub(1)).copied())
                .map_or(file.to_string(), |l| format!("{file}:{l}"));
            Error::parse(loc, format!("{field}: {message}"))
        }
        other => other,
    })
}
