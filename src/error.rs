//! The library's error type.
//!
//! Every variant renders as **one line** that names the file, line, field or parameter at
//! fault, so that the command-line tool can print it as it is.

use std::path::PathBuf;

/// Everything that can go wrong in gfins. Messages are one line and name what is at fault.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// A file could be read but its contents are wrong; `location` is `file`, `file:line` or
    /// `file: term 2` and so on.
    #[error("{location}: {message}")]
    Parse {
        /// Where: file, and line or field when known.
        location: String,
        /// What is wrong, and what was expected.
        message: String,
    },
    /// A parameter is out of its allowed range (`field` names it, with its unit).
    #[error("invalid {field}: {message}")]
    InvalidParameter {
        /// The parameter, as the user spells it (`--half-size-m`, `duration_s`, ...).
        field: String,
        /// What is wrong, with the value that came and what was expected.
        message: String,
    },
    /// A sensor array whose estimator cannot be formed reliably.
    #[error("sensor array {name}: {message}")]
    IllConditionedArray {
        /// The array's name or file.
        name: String,
        /// Condition number `σ_max/σ_min` of the design matrix (infinite when singular, NaN
        /// when it has non-finite entries).
        condition_number: f64,
        /// The condition number and what it means.
        message: String,
    },
    /// A chart could not be drawn or encoded.
    #[error("chart: {0}")]
    Plot(String),
    /// A result that is not a finite number (an overflow, or 0/0): refused rather than written.
    #[error("{quantity} is not finite ({value}) at {at}: the inputs lead outside f64's range; nothing was written (check the model's level, `noise_scale`, the motion's amplitudes and the record)")]
    NonFinite {
        /// The output quantity (`linear_acceleration_adev (x)`).
        quantity: String,
        /// Where (`tau_s = 1`).
        at: String,
        /// The value (NaN, inf).
        value: f64,
    },
    /// More than half of a simulation's realizations diverged: no statistic over the rest
    /// would describe the ensemble.
    #[error("simulation diverged: {diverged} of {runs} realizations' angular-velocity estimates blew up (more than half may not, for statistics over the rest to describe the ensemble): the array's angular rows feed the error back (feedback coefficient {feedback_coefficient:.3}); lower the noise or the record, or use a symmetric array or the tensor estimator")]
    Diverged {
        /// Diverged realizations.
        diverged: usize,
        /// Realizations run.
        runs: usize,
        /// The array's feedback coefficient μ.
        feedback_coefficient: f64,
    },
    /// A frequency grid or data set too large to hold in memory; refused before allocating.
    #[error("{what} needs {needed} {unit}, more than the limit of {limit}: {hint}")]
    TooLarge {
        /// What would have been allocated.
        what: String,
        /// How many it would need.
        needed: u64,
        /// Of what: `points`, `samples`, `bytes of memory`.
        unit: &'static str,
        /// The limit.
        limit: u64,
        /// How to get below the limit.
        hint: String,
    },
}

impl Error {
    /// [`Error::InvalidParameter`] naming `field`.
    pub fn invalid(field: impl Into<String>, message: impl Into<String>) -> Self {
        Error::InvalidParameter {
            field: field.into(),
            message: message.into(),
        }
    }

    /// [`Error::Parse`] at `location` (a file, `file:line` or a field).
    pub fn parse(location: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Parse {
            location: location.into(),
            message: message.into(),
        }
    }
}

/// A number as messages print it: as Rust's `{}` when that is short (`0.25`, `1000`), in
/// exponent form otherwise (`1e300`, not three hundred digits).
pub fn num(v: f64) -> String {
    let plain = format!("{v}");
    if plain.len() <= 12 {
        plain
    } else {
        format!("{v:e}")
    }
}

/// `Result` with [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
