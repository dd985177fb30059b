//! Sensor-array files (TOML). The format is a contract:
//!
//! ```toml
//! name = "cube"                  # optional (default: the file name)
//! half_size_m = 0.25             # optional: the size the positions are written for;
//!                                # --half-size-m then rescales them
//! estimator = "integrating"      # optional: "integrating" (default) or "tensor" (N >= 12)
//! [[sensor]]
//! position_m = [0.0, 0.0, -0.25] # from the centre of mass, m
//! axis = [1.0, 1.0, 0.0]         # sensitive axis, normalised on load
//! model = "hf"                   # optional: this sensor's accelerometer model (a bundled
//!                                # name or a model file, relative to this file); default:
//!                                # the command's model
//! # ... at least 6 sensors (12 for the tensor estimator)
//! ```
//!
//! The bundled arrays ([`bundled_arrays`]: `cube`, `tetra12`, `face12`, files in `arrays/`)
//! load by name.

use std::path::Path;

use serde::Deserialize;

use super::toml_error;
use crate::error::{Error, Result};
use crate::geometry::{EstimatorKind, Sensor, SensorArray};
use crate::psd::AccelerometerModel;
use crate::psd::SensorModels;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ArrayFile {
    name: Option<String>,
    half_size_m: Option<toml::Spanned<f64>>,
    estimator: Option<toml::Spanned<String>>,
    sensor: Vec<toml::Spanned<SensorSection>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SensorSection {
    #[serde(deserialize_with = "crate::geometry::three")]
    position_m: [f64; 3],
    #[serde(deserialize_with = "crate::geometry::three")]
    axis: [f64; 3],
    model: Option<String>,
}

/// The bundled arrays (the files of `arrays/`).
pub fn bundled_arrays() -> &'static [super::BundledFile] {
    const ARRAYS: &[super::BundledFile] = &[
        super::BundledFile {
            name: "cube",
            path: "arrays/cube.toml",
            text: include_str!("../../arrays/cube.toml"),
        },
        super::BundledFile {
            name: "tetra12",
            path: "arrays/tetra12.toml",
            text: include_str!("../../arrays/tetra12.toml"),
        },
        super::BundledFile {
            name: "face12",
            path: "arrays/face12.toml",
            text: include_str!("../../arrays/face12.toml"),
        },
    ];
    ARRAYS
}

/// An array as its file describes it: the array and the size its positions are written for.
#[derive(Debug, Clone, PartialEq)]
pub struct ArraySpec {
    /// The array (positions as written).
    pub array: SensorArray,
    /// The file's `half_size_m`, when it states one.
    pub half_size_m: Option<f64>,
    /// The file (or bundled path), for messages.
    pub file: String,
    /// Each sensor's `model`, when the file gives one, with the sensor's line.
    pub sensor_models: Vec<Option<(String, usize)>>,
    /// The directory model files are relative to (None: the current directory).
    pub dir: Option<std::path::PathBuf>,
}

impl ArraySpec {
    /// The array drawn at `half_size_m` (None: as written).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `half_size_m` when the file states no
    /// `half_size_m` to rescale from, or the size is not a finite length > 0.
    pub fn at_size(&self, half_size_m: Option<f64>) -> Result<SensorArray> {
        let Some(to) = half_size_m else {
            return Ok(self.array.clone());
        };
        let Some(from) = self.half_size_m else {
            return Err(Error::invalid(
                "half_size_m",
                format!(
                    "{} states no half_size_m, so its positions cannot be rescaled; edit the \
                     positions or add half_size_m = <the size they are written for>",
                    self.file
                ),
            ));
        };
        let base = self
            .array
            .name()
            .split(" (half-size")
            .next()
            .unwrap_or_default();
        let name = format!("{base} (half-size {} m)", crate::error::num(to));
        self.array.rescaled(from, to, name).map_err(|e| match e {
            Error::InvalidParameter { message, .. } => Error::invalid("half_size_m", message),
            other => other,
        })
    }
}

impl ArraySpec {
    /// The sensors' models: `base` for every sensor without a `model` key, the named model
    /// (a bundled name, or a file relative to the array file) for the others. Each distinct
    /// name is loaded once; `scale` multiplies every model's amplitude (`--noise-scale`).
    ///
    /// # Errors
    /// [`Error::Parse`] naming `file:line` of the sensor whose model cannot be loaded.
    pub fn sensor_models(&self, base: &AccelerometerModel, scale: f64) -> Result<SensorModels> {
        let mut names: Vec<&str> = Vec::new();
        let mut models = vec![base.clone()];
        let mut of_sensor = Vec::with_capacity(self.sensor_models.len());
        for m in &self.sensor_models {
            match m {
                None => of_sensor.push(0),
                Some((name, line)) => {
                    let idx = match names.iter().position(|n| n == name) {
                        Some(j) => j + 1,
                        None => {
                            let path = crate::input::beside(
                                self.dir.as_deref(),
                                name,
                                crate::input::bundled_models(),
                            );
                            let model = crate::input::load_model(&path)
                                .and_then(|m| m.scaled(scale))
                                .map_err(|e| {
                                    Error::parse(
                                        format!("{}:{line}", self.file),
                                        format!("model = {name:?}: {e}"),
                                    )
                                })?;
                            names.push(name);
                            models.push(model);
                            names.len()
                        }
                    };
                    of_sensor.push(idx);
                }
            }
        }
        Ok(SensorModels { models, of_sensor })
    }
}

/// Loads an array file; a path that does not exist but names a bundled array (`cube`,
/// `tetra12`, `face12`, or its `arrays/…` path) loads that array.
///
/// # Errors
/// [`Error::Io`] if unreadable; [`Error::Parse`] naming `file:line:column` for TOML and key
/// errors, `file:line: sensor N` for a bad sensor, fewer than 6 sensors.
pub fn load_array(path: &Path) -> Result<SensorArray> {
    Ok(load_array_spec(path)?.array)
}

/// Loads an array file with the size its positions are written for (see [`load_array`]).
///
/// # Errors
/// As [`load_array`].
pub fn load_array_spec(path: &Path) -> Result<ArraySpec> {
    if let Some(b) = super::bundled_in(bundled_arrays(), path) {
        return parse_array_spec(b.text, b.path);
    }
    let file = path.display().to_string();
    let text = crate::files::read_text(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_array_spec(&text, &file)
}

/// Parses array TOML; `file` names it in messages.
///
/// # Errors
/// As [`load_array`].
pub fn parse_array(text: &str, file: &str) -> Result<SensorArray> {
    Ok(parse_array_spec(text, file)?.array)
}

/// Parses array TOML with its `half_size_m`; `file` names it in messages.
///
/// # Errors
/// As [`load_array`].
pub fn parse_array_spec(text: &str, file: &str) -> Result<ArraySpec> {
    let raw: ArrayFile = toml::from_str(text).map_err(|e| toml_error(file, text, &e))?;
    let at =
        |span: std::ops::Range<usize>| format!("{file}:{}", super::line_col(text, span.start).0);
    let estimator = match &raw.estimator {
        None => EstimatorKind::default(),
        Some(e) => e
            .get_ref()
            .parse::<EstimatorKind>()
            .map_err(|err| match err {
                Error::InvalidParameter { field, message } => {
                    Error::parse(at(e.span()), format!("{field}: {message}"))
                }
                other => other,
            })?,
    };
    let half_size_m = match &raw.half_size_m {
        None => None,
        Some(h) => {
            let v = *h.get_ref();
            if !(v.is_finite() && v > 0.0 && v <= crate::geometry::MAX_POSITION_M) {
                return Err(Error::parse(
                    at(h.span()),
                    format!(
                        "half_size_m: must be a finite length > 0 m and at most 1e6 m, got {}",
                        crate::error::num(v)
                    ),
                ));
            }
            Some(v)
        }
    };
    let base = raw.name.unwrap_or_else(|| file.to_string());
    let name = match half_size_m {
        Some(h) => format!("{base} (half-size {} m)", crate::error::num(h)),
        None => base,
    };
    let lines: Vec<usize> = raw
        .sensor
        .iter()
        .map(|s| super::line_col(text, s.span().start).0)
        .collect();
    let sensor_models = raw
        .sensor
        .iter()
        .zip(&lines)
        .map(|(s, &l)| s.get_ref().model.clone().map(|m| (m, l)))
        .collect();
    let sensors = raw
        .sensor
        .into_iter()
        .map(|s| {
            let s = s.into_inner();
            Sensor {
                position_m: s.position_m,
                axis: s.axis,
            }
        })
        .collect();
    let array = SensorArray::new(name, sensors).map_err(|e| match e {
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
    })?;
    Ok(ArraySpec {
        array: array.with_estimator(estimator),
        half_size_m,
        file: file.to_string(),
        sensor_models,
        dir: Path::new(file).parent().map(|p| p.to_path_buf()),
    })
}
