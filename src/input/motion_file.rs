//! Motion files: TOML sinusoids and sampled angular-velocity CSV (see [`crate::motion`] for
//! the format).

use std::path::Path;

use serde::Deserialize;

use crate::error::{Error, Result};
use crate::input::toml_error;
use crate::motion::{Motion, SampledAngularVelocity, Sinusoid};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MotionFile {
    name: Option<String>,
    #[allow(dead_code)]
    provenance: Option<String>,
    #[serde(default)]
    angular_acceleration: Vec<toml::Spanned<AngularTerm>>,
    #[serde(default)]
    linear_acceleration: Vec<toml::Spanned<LinearTerm>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct AngularTerm {
    axis: String,
    amplitude_rad_s2: f64,
    frequency_hz: f64,
    #[serde(default)]
    phase_rad: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LinearTerm {
    axis: String,
    amplitude_m_s2: f64,
    frequency_hz: f64,
    #[serde(default)]
    phase_rad: f64,
}

/// Loads a motion file: TOML (sinusoids), or CSV (extension `.csv`) with a header naming
/// `omega_x_rad_s`, `omega_y_rad_s`, `omega_z_rad_s` — the true angular velocity sampled at
/// `sample_rate_hz`, starting from rest (the first row must be zero) — other columns ignored.
///
/// # Errors
/// [`Error::Io`]; [`Error::Parse`] naming `file:line` for TOML and key errors, an axis other
/// than x, y, z, or a non-finite amplitude, phase or frequency ≤ 0.
pub fn load_motion(path: &Path) -> Result<Motion> {
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"))
    {
        return Err(Error::parse(
            path.display().to_string(),
            "a CSV motion is an angular velocity sampled at the record's rate, read with that \
             rate (`io::load_motion_csv`), not a TOML motion file",
        ));
    }
    let file = path.display().to_string();
    let text = crate::files::read_text(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_motion(&text, &file)
}

/// Parses motion TOML; `file` names it in messages.
///
/// # Errors
/// As [`load_motion`].
pub fn parse_motion(text: &str, file: &str) -> Result<Motion> {
    let raw: MotionFile = toml::from_str(text).map_err(|e| toml_error(file, text, &e))?;
    let check =
        |table: &str, (i, offset): (usize, usize), axis: &str, amp: f64, f: f64, ph: f64| {
            let line = crate::input::line_col(text, offset).0;
            let at = format!("{file}:{line}: {table} {}", i + 1);
            let axis = match axis {
                "x" => 0,
                "y" => 1,
                "z" => 2,
                other => {
                    return Err(Error::parse(
                        at,
                        format!("axis must be x, y or z, got `{other}`"),
                    ))
                }
            };
            if !(amp.is_finite() && amp.abs() <= crate::motion::MAX_AMPLITUDE) {
                return Err(Error::parse(
                    at,
                    format!(
                        "amplitude must be finite and at most {:e} in size (its square enters \
                         the spectra), got {amp}",
                        crate::motion::MAX_AMPLITUDE
                    ),
                ));
            }
            if !(f.is_finite() && f > 0.0 && f <= crate::motion::MAX_FREQUENCY_HZ) {
                return Err(Error::parse(
                    at,
                    format!(
                        "frequency_hz must be finite, > 0 and at most {:e}, got {f}",
                        crate::motion::MAX_FREQUENCY_HZ
                    ),
                ));
            }
            if !ph.is_finite() {
                return Err(Error::parse(
                    at,
                    format!("phase_rad must be finite, got {ph}"),
                ));
            }
            Ok(Sinusoid {
                axis,
                amplitude: amp,
                frequency_hz: f,
                phase_rad: ph,
            })
        };
    let angular = raw
        .angular_acceleration
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let at = (i, t.span().start);
            let t = t.get_ref();
            check(
                "angular_acceleration",
                at,
                &t.axis,
                t.amplitude_rad_s2,
                t.frequency_hz,
                t.phase_rad,
            )
        })
        .collect::<Result<Vec<_>>>()?;
    let linear = raw
        .linear_acceleration
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let at = (i, t.span().start);
            let t = t.get_ref();
            check(
                "linear_acceleration",
                at,
                &t.axis,
                t.amplitude_m_s2,
                t.frequency_hz,
                t.phase_rad,
            )
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(Motion {
        name: raw.name.unwrap_or_else(|| file.to_string()),
        angular_acceleration: angular,
        linear_acceleration: linear,
        sampled: None,
    })
}

/// A motion file as the command line and the Python package read one: a CSV angular velocity
/// sampled at `sample_rate_hz` ([`load_motion_csv`]) when its extension is `.csv` (any case),
/// else TOML sinusoids ([`load_motion`]).
///
/// # Errors
/// Those of the reader it chooses.
pub fn load_motion_at(path: &Path, sample_rate_hz: f64) -> Result<Motion> {
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"))
    {
        load_motion_csv(path, sample_rate_hz)
    } else {
        load_motion(path)
    }
}

/// Loads a sampled angular velocity (CSV; see [`load_motion`]) taken at `sample_rate_hz`.
///
/// # Errors
/// [`Error::Io`]; [`Error::Parse`] naming `file:line` for a missing column, a cell that is not
/// a finite number, fewer than 2 rows, or a first row that is not at rest.
pub fn load_motion_csv(path: &Path, sample_rate_hz: f64) -> Result<Motion> {
    let name = path.display().to_string();
    let cols = ["omega_x_rad_s", "omega_y_rad_s", "omega_z_rad_s"];
    let series: Vec<Vec<f64>> = cols
        .iter()
        .map(|c| crate::input::data_file::read_series(path, Some(c)))
        .collect::<Result<_>>()?;
    let n = series[0].len();
    let omega: Vec<[f64; 3]> = (0..n)
        .map(|i| [series[0][i], series[1][i], series[2][i]])
        .collect();
    if omega[0].iter().any(|v| v.abs() > 0.0) {
        return Err(Error::parse(
            format!("{name}:2"),
            "the first sample must be at rest (0, 0, 0): initial conditions are known",
        ));
    }
    Ok(Motion {
        name: name.clone(),
        angular_acceleration: Vec::new(),
        linear_acceleration: Vec::new(),
        sampled: Some(SampledAngularVelocity {
            sample_rate_hz,
            omega_rad_s: omega,
        }),
    })
}

/// A motion from a sampled true angular velocity held in memory (what a CSV motion file holds;
/// [`load_motion_csv`]): `omega_rad_s[k]` is Ω at `k / sample_rate_hz`, from rest.
///
/// # Errors
/// [`Error::InvalidParameter`] naming `omega_rad_s` for fewer than 2 samples, a sample that is
/// not finite or beyond [`crate::motion::MAX_AMPLITUDE`] in size (naming its row, from 0), or
/// a first sample that is not at rest; naming `sample_rate_hz` for a rate that is not finite
/// and > 0.
pub fn sampled_motion(
    name: &str,
    sample_rate_hz: f64,
    omega_rad_s: Vec<[f64; 3]>,
) -> Result<Motion> {
    if !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0) {
        return Err(Error::invalid(
            "sample_rate_hz",
            format!(
                "must be finite and > 0, got {}",
                crate::error::num(sample_rate_hz)
            ),
        ));
    }
    if omega_rad_s.len() < 2 {
        return Err(Error::invalid(
            "omega_rad_s",
            format!(
                "needs at least 2 samples (rows of x, y, z), got {}",
                omega_rad_s.len()
            ),
        ));
    }
    for (k, w) in omega_rad_s.iter().enumerate() {
        if let Some(v) = w
            .iter()
            .find(|v| !(v.is_finite() && v.abs() <= crate::motion::MAX_AMPLITUDE))
        {
            return Err(Error::invalid(
                "omega_rad_s",
                format!(
                    "row {k}: every sample must be finite and at most {:e} rad/s in size, got {}",
                    crate::motion::MAX_AMPLITUDE,
                    crate::error::num(*v)
                ),
            ));
        }
    }
    if omega_rad_s[0].iter().any(|v| v.abs() > 0.0) {
        return Err(Error::invalid(
            "omega_rad_s",
            "row 0: the first sample must be at rest (0, 0, 0): initial conditions are known",
        ));
    }
    Ok(Motion {
        name: name.to_string(),
        angular_acceleration: Vec::new(),
        linear_acceleration: Vec::new(),
        sampled: Some(SampledAngularVelocity {
            sample_rate_hz,
            omega_rad_s,
        }),
    })
}

#[cfg(test)]
mod sampled_tests {
    use super::*;

    #[test]
    fn sampled_motion_checks_its_samples() {
        let m = sampled_motion(
            "spin",
            10.0,
            vec![[0.0; 3], [0.0, 0.0, 0.5], [0.0, 0.0, 1.0]],
        )
        .unwrap();
        // Linear between samples: Ω(0.15 s) is halfway between rows 1 and 2.
        assert!((m.angular_velocity(0.15)[2] - 0.75).abs() < 1e-12);
        let e = |v: Vec<[f64; 3]>| sampled_motion("m", 10.0, v).unwrap_err().to_string();
        assert!(e(vec![[0.0; 3]]).contains("at least 2 samples"));
        assert!(e(vec![[0.0; 3], [f64::NAN, 0.0, 0.0]]).contains("row 1"));
        assert!(e(vec![[0.0; 3], [0.0, 2e100, 0.0]]).contains("row 1"));
        assert!(e(vec![[1.0, 0.0, 0.0], [0.0; 3]]).contains("at rest"));
        assert!(sampled_motion("m", 0.0, vec![[0.0; 3]; 2])
            .unwrap_err()
            .to_string()
            .contains("sample_rate_hz"));
    }
}
