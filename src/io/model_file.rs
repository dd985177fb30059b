//! Accelerometer model files (TOML). The format is a contract:
//!
//! ```toml
//! name = "LF opto-mechanical accelerometer (thermal limit)"
//! provenance = "where the numbers come from"
//! [record]                 # optional defaults for predict/simulate
//! sample_rate_hz = 1.0
//! duration_s = 10000.0
//! [[term]]
//! kind = "power_law"       # G(f) = psd_at_1hz * f^exponent
//! asd_at_1hz = 5e-11       # or psd_at_1hz; exactly one of the two
//! exponent = -1.0          # PSD exponent
//! f_min_hz = 1e-5          # optional band limits (> 0 for PSD exponents <= -1)
//! f_max_hz = 1e9
//! [[term]]
//! kind = "measured"        # CSV with a header: frequency_hz and either asd or psd
//! file = "hf-measured.csv" # relative to the model file
//! extrapolate = "power_law" # optional; default "none"
//! [[term]]
//! kind = "ieee952"         # datasheet terms, "<value> <unit>" (see psd::ieee952)
//! random_walk = "0.008 m/s/sqrt(h)"   # velocity random walk N
//! bias_instability_adev = "3.6 ug"    # Allan floor 0.664 B (or bias_instability = B)
//! rate_random_walk = "1 ug/sqrt(s)"   # K
//! ```
//!
//! An `ieee952` term becomes up to three power laws (white `2N²`, flicker `B²/(πf)`, random
//! walk `K²/(2π²f²)`, one-sided), sharing the term's `f_min_hz`/`f_max_hz`.

use std::path::Path;

use serde::Deserialize;

use super::toml_error;
use crate::error::{Error, Result};
use crate::psd::ieee952::{Ieee952Text, Quantity};
use crate::psd::{AccelerometerModel, Extrapolation, MeasuredSpectrum, PowerLaw, Shape, Term};
use crate::record::Record;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ModelFile {
    name: String,
    provenance: String,
    record: Option<RecordSection>,
    term: Vec<toml::Spanned<TermSection>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RecordSection {
    sample_rate_hz: f64,
    duration_s: f64,
}

#[derive(Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
enum TermSection {
    PowerLaw {
        asd_at_1hz: Option<f64>,
        psd_at_1hz: Option<f64>,
        exponent: f64,
        f_min_hz: Option<f64>,
        f_max_hz: Option<f64>,
        common_mode_fraction: Option<f64>,
    },
    Ieee952 {
        random_walk: Option<String>,
        bias_instability: Option<String>,
        bias_instability_adev: Option<String>,
        rate_random_walk: Option<String>,
        f_min_hz: Option<f64>,
        f_max_hz: Option<f64>,
        common_mode_fraction: Option<f64>,
    },
    Measured {
        file: String,
        #[serde(default)]
        extrapolate: Extrapolation,
        f_min_hz: Option<f64>,
        f_max_hz: Option<f64>,
        common_mode_fraction: Option<f64>,
    },
}

/// A model shipped inside the binary (the files of `models/`).
pub type BundledModel = super::BundledFile;

/// The bundled models.
pub fn bundled_models() -> &'static [BundledModel] {
    const MODELS: &[BundledModel] = &[
        BundledModel {
            name: "hf",
            path: "models/hf.toml",
            text: include_str!("../../models/hf.toml"),
        },
        BundledModel {
            name: "lf",
            path: "models/lf.toml",
            text: include_str!("../../models/lf.toml"),
        },
        BundledModel {
            name: "lf-thermal",
            path: "models/lf-thermal.toml",
            text: include_str!("../../models/lf-thermal.toml"),
        },
    ];
    MODELS
}

/// Loads a model file. A path that does not exist but names a bundled model (`lf`, `hf`,
/// `lf-thermal`) loads that model.
///
/// # Errors
/// [`Error::Io`] if unreadable; [`Error::Parse`] with `file:line:column` for TOML errors and
/// unknown or missing keys, `file:line: term N` for invalid term values.
pub fn load_model(path: &Path) -> Result<AccelerometerModel> {
    if let Some(b) = super::bundled_in(bundled_models(), path) {
        return parse_model(b.text, b.path, None);
    }
    let text = crate::io::read_text(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_model(&text, &path.display().to_string(), path.parent())
}

/// Parses model TOML. `file` names it in messages; measured files are resolved relative to
/// `dir` (the current directory when `None`).
///
/// # Errors
/// As [`load_model`].
pub fn parse_model(text: &str, file: &str, dir: Option<&Path>) -> Result<AccelerometerModel> {
    let raw: ModelFile = toml::from_str(text).map_err(|e| toml_error(file, text, &e))?;
    // Each term's line from its TOML span (any layout: `[[term]]` tables or inline arrays).
    let term_lines: Vec<usize> = raw
        .term
        .iter()
        .map(|t| super::line_col(text, t.span().start).0)
        .collect();
    let at = |i: usize| format!("{file}:{}: term {}", term_lines[i], i + 1);
    let wrap = |i: usize, e: Error| match e {
        Error::InvalidParameter { field, message } => {
            Error::parse(at(i), format!("{field}: {message}"))
        }
        other => other,
    };
    let mut terms = Vec::with_capacity(raw.term.len());
    for (i, t) in raw.term.into_iter().enumerate() {
        let term = match t.into_inner() {
            TermSection::Ieee952 {
                random_walk,
                bias_instability,
                bias_instability_adev,
                rate_random_walk,
                f_min_hz,
                f_max_hz,
                common_mode_fraction,
            } => {
                let text = Ieee952Text {
                    random_walk,
                    bias_instability,
                    bias_instability_adev,
                    rate_random_walk,
                };
                let m = text
                    .resolve(Quantity::LinearAcceleration)
                    .map_err(|e| wrap(i, e))?;
                for p in m.power_laws() {
                    terms.push(
                        Term::new(Shape::PowerLaw(p))
                            .with_band(f_min_hz, f_max_hz)
                            .and_then(|t| {
                                t.with_common_mode_fraction(common_mode_fraction.unwrap_or(0.0))
                            })
                            .map_err(|e| wrap(i, e))?,
                    );
                }
                continue;
            }
            TermSection::PowerLaw {
                asd_at_1hz,
                psd_at_1hz,
                exponent,
                f_min_hz,
                f_max_hz,
                common_mode_fraction,
            } => {
                let p = match (asd_at_1hz, psd_at_1hz) {
                    (Some(a), None) => PowerLaw::from_asd(a, exponent),
                    (None, Some(p)) => PowerLaw::new(p, exponent),
                    (Some(_), Some(_)) => {
                        return Err(Error::parse(
                            at(i),
                            "both asd_at_1hz and psd_at_1hz are given: give exactly one",
                        ))
                    }
                    (None, None) => {
                        return Err(Error::parse(
                            at(i),
                            "power_law needs asd_at_1hz (m/s^2/sqrt(Hz)) or psd_at_1hz \
                             ((m/s^2)^2/Hz)",
                        ))
                    }
                }
                .map_err(|e| wrap(i, e))?;
                Term::new(Shape::PowerLaw(p))
                    .with_band(f_min_hz, f_max_hz)
                    .and_then(|t| t.with_common_mode_fraction(common_mode_fraction.unwrap_or(0.0)))
                    .map_err(|e| wrap(i, e))?
            }
            TermSection::Measured {
                file: csv,
                extrapolate,
                f_min_hz,
                f_max_hz,
                common_mode_fraction,
            } => {
                let p = match dir {
                    Some(d) => d.join(&csv),
                    None => Path::new(&csv).to_path_buf(),
                };
                let m = MeasuredSpectrum::from_csv(&p, extrapolate)?;
                Term::new(Shape::Measured(m))
                    .with_band(f_min_hz, f_max_hz)
                    .and_then(|t| t.with_common_mode_fraction(common_mode_fraction.unwrap_or(0.0)))
                    .map_err(|e| wrap(i, e))?
            }
        };
        terms.push(term);
    }
    if terms.is_empty() {
        return Err(Error::parse(file, "a model needs at least one [[term]]"));
    }
    let record = match raw.record {
        Some(r) => Some(
            Record::new(r.sample_rate_hz, r.duration_s).map_err(|e| match e {
                Error::InvalidParameter { field, message } => {
                    Error::parse(format!("{file}: [record]"), format!("{field}: {message}"))
                }
                other => other,
            })?,
        ),
        None => None,
    };
    let model = AccelerometerModel::new(raw.name, terms).map_err(|e| match e {
        Error::InvalidParameter { field, message } => {
            Error::parse(file.to_string(), format!("{field}: {message}"))
        }
        other => other,
    })?;
    Ok(model.with_provenance(raw.provenance).with_record(record))
}
