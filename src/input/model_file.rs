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
//! [[term]]
//! kind = "resonator"       # thermal + read-out noise of a mechanical resonator
//! mass_kg = 2.6e-3
//! resonance_hz = 4.715
//! loss_angle = 2.1e-6      # structural damping; or quality_factor = Q (viscous)
//! temperature_k = 293.15
//! readout_displacement_asd_m = 1e-14   # white read-out, m/sqrt(Hz) (0: none)
//! readout_corner_hz = 0.1  # optional: 1/f read-out excess below this corner
//! ```
//!
//! A `resonator` term becomes its thermal power law and its read-out terms (see
//! [`crate::psd::resonator`]), labelled `thermal`, `read-out` and `read-out 1/f excess`; any
//! `power_law` or `measured` term may name its component with `component = "..."`.
//!
//! An `ieee952` term becomes up to three power laws (white `2N²`, flicker `B²/(πf)`, random
//! walk `K²/(2π²f²)`, one-sided), sharing the term's `f_min_hz`/`f_max_hz`.

use std::path::Path;

use serde::Deserialize;

use super::toml_error;
use crate::error::{Error, Result};
use crate::psd::ieee952::{Ieee952Text, Quantity};
use crate::psd::{
    AccelerometerModel, Damping, Extrapolation, MeasuredSpectrum, PowerLaw, Resonator, Shape, Term,
};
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
        component: Option<String>,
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
        component: Option<String>,
    },
    Resonator {
        mass_kg: f64,
        resonance_hz: f64,
        quality_factor: Option<f64>,
        loss_angle: Option<f64>,
        temperature_k: f64,
        readout_displacement_asd_m: f64,
        readout_corner_hz: Option<f64>,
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
            name: "hf-power-law",
            path: "models/hf-power-law.toml",
            text: include_str!("../../models/hf-power-law.toml"),
        },
        BundledModel {
            name: "lf-power-law",
            path: "models/lf-power-law.toml",
            text: include_str!("../../models/lf-power-law.toml"),
        },
        BundledModel {
            name: "lf-resonator",
            path: "models/lf-resonator.toml",
            text: include_str!("../../models/lf-resonator.toml"),
        },
        BundledModel {
            name: "hf-resonator",
            path: "models/hf-resonator.toml",
            text: include_str!("../../models/hf-resonator.toml"),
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
/// `lf-thermal`, `lf-resonator`, `hf-resonator`, `hf-power-law`, `lf-power-law`) loads that model.
///
/// # Errors
/// [`Error::Io`] if unreadable; [`Error::Parse`] with `file:line:column` for TOML errors and
/// unknown or missing keys, `file:line: term N` for invalid term values.
pub fn load_model(path: &Path) -> Result<AccelerometerModel> {
    if let Some(b) = super::bundled_in(bundled_models(), path) {
        return parse_model(b.text, b.path, None);
    }
    let text = crate::files::read_text(path).map_err(|source| Error::Io {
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
                    // Exponents 0, −1, −2 (psd::ieee952).
                    let e = p.exponent();
                    let label = if e > -0.5 {
                        "random walk (N)"
                    } else if e > -1.5 {
                        "bias instability (B)"
                    } else {
                        "rate random walk (K)"
                    };
                    terms.push(
                        shared(
                            Term::new(Shape::PowerLaw(p)).with_component(label),
                            (f_min_hz, f_max_hz, common_mode_fraction),
                        )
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
                component,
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
                labelled(
                    shared(
                        Term::new(Shape::PowerLaw(p)),
                        (f_min_hz, f_max_hz, common_mode_fraction),
                    )
                    .map_err(|e| wrap(i, e))?,
                    component,
                )
            }
            TermSection::Resonator {
                mass_kg,
                resonance_hz,
                quality_factor,
                loss_angle,
                temperature_k,
                readout_displacement_asd_m,
                readout_corner_hz,
                f_min_hz,
                f_max_hz,
                common_mode_fraction,
            } => {
                let damping =
                    match (quality_factor, loss_angle) {
                        (Some(q), None) => Damping::Viscous { quality_factor: q },
                        (None, Some(phi)) => Damping::Structural { loss_angle: phi },
                        (Some(_), Some(_)) => return Err(Error::parse(
                            at(i),
                            "both quality_factor and loss_angle are given: give quality_factor \
                             for viscous damping or loss_angle for structural damping",
                        )),
                        (None, None) => {
                            return Err(Error::parse(
                                at(i),
                                "resonator needs quality_factor (viscous damping) or loss_angle \
                             (structural damping)",
                            ))
                        }
                    };
                let r = Resonator {
                    mass_kg,
                    resonance_hz,
                    damping,
                    temperature_k,
                    readout_displacement_asd_m,
                    readout_corner_hz,
                };
                for t in r.terms().map_err(|e| wrap(i, e))? {
                    terms.push(
                        shared(t, (f_min_hz, f_max_hz, common_mode_fraction))
                            .map_err(|e| wrap(i, e))?,
                    );
                }
                continue;
            }
            TermSection::Measured {
                file: csv,
                extrapolate,
                f_min_hz,
                f_max_hz,
                common_mode_fraction,
                component,
            } => {
                let p = match dir {
                    Some(d) => d.join(&csv),
                    None => Path::new(&csv).to_path_buf(),
                };
                let m = MeasuredSpectrum::from_csv(&p, extrapolate)?;
                labelled(
                    shared(
                        Term::new(Shape::Measured(m)),
                        (f_min_hz, f_max_hz, common_mode_fraction),
                    )
                    .map_err(|e| wrap(i, e))?,
                    component,
                )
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

/// The band limits and common-mode fraction every term kind shares, applied to `t`.
fn shared(
    t: Term,
    (f_min_hz, f_max_hz, cmf): (Option<f64>, Option<f64>, Option<f64>),
) -> Result<Term> {
    t.with_band(f_min_hz, f_max_hz)?
        .with_common_mode_fraction(cmf.unwrap_or(0.0))
}

fn labelled(t: Term, component: Option<String>) -> Term {
    match component {
        Some(c) => t.with_component(c),
        None => t,
    }
}
