//! Saved outputs read back as typed values: the `--format json` files of `predict`, `simulate`,
//! `check`, `adev` and `psd`.
//!
//! A file is recognised by its keys, then deserialised into its type; a missing or wrong
//! field is a one-line [`Error::Parse`] naming the file and the field's path
//! (`linear_acceleration_asd.x[12]`). Validated parts (the model, the array, the record) go
//! through their constructors, so a read-back output holds the same invariants as a live one.

use std::path::Path;

use serde::de::{DeserializeOwned, IgnoredAny};
use serde::Deserialize;

use crate::check::CheckReport;
use crate::error::{Error, Result};
use crate::output::report::{AdevReport, PsdReport};
use crate::propagation::NoiseBudget;
use crate::simulate::SimulationReport;

/// A saved output of one of the commands.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Output {
    /// `gfins predict`.
    Predict(Box<NoiseBudget>),
    /// `gfins simulate`.
    Simulate(Box<SimulationReport>),
    /// `gfins check`: the comparisons, with the prediction and the simulation compared.
    Check(Box<CheckReport>),
    /// `gfins adev`.
    Adev(AdevReport),
    /// `gfins psd`.
    Psd(PsdReport),
}

impl Output {
    /// The command that writes this kind of output.
    pub fn command(&self) -> &'static str {
        match self {
            Output::Predict(_) => "predict",
            Output::Simulate(_) => "simulate",
            Output::Check(_) => "check",
            Output::Adev(_) => "adev",
            Output::Psd(_) => "psd",
        }
    }
}

/// The keys that tell the outputs apart (their values are skipped unread).
#[derive(Deserialize)]
struct Keys {
    linear_acceleration_direct_asd: Option<IgnoredAny>,
    comparisons: Option<IgnoredAny>,
    runs: Option<IgnoredAny>,
    position_error_p95_m: Option<IgnoredAny>,
    adev: Option<IgnoredAny>,
    psd: Option<IgnoredAny>,
}

fn typed<T: DeserializeOwned>(text: &str, source: &str) -> Result<T> {
    let mut de = serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let at = if path.is_empty() || path == "." {
            source.to_string()
        } else {
            format!("{source}: field {path}")
        };
        Error::parse(at, inner.to_string())
    })
}

/// Reads the JSON text of a saved output; `source` names it in errors.
///
/// # Errors
/// [`Error::Parse`] naming `source` (and the line and column) when the text is not JSON,
/// when it is none of the five outputs, or naming the field when one is missing or wrong.
pub fn parse_output(text: &str, source: &str) -> Result<Output> {
    let keys: Keys = serde_json::from_str(text).map_err(|e| {
        Error::parse(
            format!("{source}:{}:{}", e.line(), e.column()),
            format!("not JSON, or not a JSON object: {e}"),
        )
    })?;
    Ok(if keys.linear_acceleration_direct_asd.is_some() {
        Output::Predict(Box::new(typed(text, source)?))
    } else if keys.comparisons.is_some() {
        Output::Check(Box::new(typed(text, source)?))
    } else if keys.runs.is_some() && keys.position_error_p95_m.is_some() {
        Output::Simulate(Box::new(typed(text, source)?))
    } else if keys.adev.is_some() {
        Output::Adev(typed(text, source)?)
    } else if keys.psd.is_some() {
        Output::Psd(typed(text, source)?)
    } else {
        return Err(Error::parse(
            source,
            "not a gfins predict, simulate, check, adev or psd output (their JSON form)",
        ));
    })
}

/// Reads a saved output file.
///
/// # Errors
/// [`Error::Io`] when it cannot be read; otherwise as [`parse_output`].
pub fn read_output(path: &Path) -> Result<Output> {
    let text = crate::files::read_text(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_output(&text, &path.display().to_string())
}
