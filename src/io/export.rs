//! Output formats and atomic file writing.
//!
//! Every result type implements [`Report`]: a human-readable table, and long-form ("tidy")
//! CSV rows `quantity,axis,x_name,x,value,unit` that load straight into pandas or R. JSON is
//! the serde serialisation of the result itself (its keys are a contract, see the README).

use std::io::Write;
use std::path::Path;
use std::str::FromStr;

use serde::Serialize;

use crate::error::{Error, Result};

/// Output format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Format {
    /// Short human-readable summary.
    #[default]
    Table,
    /// The full result as JSON.
    Json,
    /// Long-form CSV: `quantity,axis,x_name,x,value,unit`.
    Csv,
}

impl FromStr for Format {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "table" => Ok(Format::Table),
            "json" => Ok(Format::Json),
            "csv" => Ok(Format::Csv),
            _ => Err(format!("unknown format `{s}`: expected table, json or csv")),
        }
    }
}

/// One long-form CSV row.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// What the value is (`linear_acceleration_asd`, ...).
    pub quantity: &'static str,
    /// `x`, `y`, `z`, or empty for scalar quantities.
    pub axis: &'static str,
    /// Name of the abscissa (`frequency_hz`, `tau_s`).
    pub x_name: &'static str,
    /// Abscissa.
    pub x: f64,
    /// Value.
    pub value: f64,
    /// Unit of the value.
    pub unit: &'static str,
}

/// A result that can be rendered in every [`Format`].
pub trait Report: Serialize {
    /// Human-readable summary.
    fn table(&self) -> String;
    /// Long-form rows.
    fn rows(&self) -> Vec<Row>;
}

/// Renders a report.
///
/// # Errors
/// [`Error::InvalidParameter`] if serialisation fails (it does not for gfins types).
pub fn render<R: Report>(report: &R, format: Format) -> Result<String> {
    match format {
        Format::Table => Ok(report.table()),
        Format::Json => serde_json::to_string_pretty(report)
            .map(|mut s| {
                s.push('\n');
                s
            })
            .map_err(|e| Error::invalid("json", e.to_string())),
        Format::Csv => {
            let mut w = csv::Writer::from_writer(Vec::new());
            for r in report.rows() {
                w.serialize(r)
                    .map_err(|e| Error::invalid("csv", e.to_string()))?;
            }
            let bytes = w
                .into_inner()
                .map_err(|e| Error::invalid("csv", e.to_string()))?;
            String::from_utf8(bytes).map_err(|e| Error::invalid("csv", e.to_string()))
        }
    }
}

/// Appends per-axis series as rows.
pub fn axis_rows<'a>(
    rows: &mut Vec<Row>,
    quantity: &'static str,
    unit: &'static str,
    x_name: &'static str,
    x: &[f64],
    axes: impl IntoIterator<Item = (&'static str, &'a [f64])>,
) {
    for (axis, values) in axes {
        for (xi, v) in x.iter().zip(values) {
            rows.push(Row {
                quantity,
                axis,
                x_name,
                x: *xi,
                value: *v,
                unit,
            });
        }
    }
}

/// Writes `contents` to `path` atomically: a temporary file with an unpredictable name,
/// created exclusively in the target's directory (`tempfile`, never following a planted
/// link), written, synced and renamed over `path`. An existing `path` keeps its permissions;
/// one that is not a regular file (a symbolic link, device, FIFO or directory) or that is
/// read-only is refused, untouched. On any error the temporary file is removed and `path` is
/// unchanged.
///
/// # Errors
/// [`Error::Io`] naming `path`.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<()> {
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let refuse = |why: &str| io(std::io::Error::other(why.to_string()));
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    if path.file_name().is_none() {
        return Err(refuse("not a file path"));
    }
    let existing = match std::fs::symlink_metadata(path) {
        Ok(m) => Some(m),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
        Err(e) => return Err(io(e)),
    };
    if let Some(m) = &existing {
        let t = m.file_type();
        if t.is_symlink() {
            return Err(refuse(
                "is a symbolic link; refusing to replace it (name its target instead)",
            ));
        }
        if !t.is_file() {
            return Err(refuse(
                "is not a regular file (a directory, device or FIFO); refusing to replace it",
            ));
        }
        if m.permissions().readonly() {
            return Err(refuse("is read-only; refusing to replace it"));
        }
    }
    let mut tmp = tempfile::Builder::new()
        .prefix(".gfins-")
        .suffix(".tmp")
        .tempfile_in(&dir)
        .map_err(io)?;
    tmp.write_all(contents).map_err(io)?;
    if let Some(m) = &existing {
        tmp.as_file().set_permissions(m.permissions()).map_err(io)?;
    } else {
        // A new output gets the usual mode of a created file (0666 less the umask), not the
        // temporary file's private 0600.
        set_default_mode(tmp.as_file()).map_err(io)?;
    }
    tmp.as_file().sync_all().map_err(io)?;
    tmp.persist(path).map_err(|e| io(e.error))?;
    Ok(())
}

#[cfg(unix)]
fn set_default_mode(f: &std::fs::File) -> std::io::Result<()> {
    use std::os::unix::fs::PermissionsExt;
    let mask = umask();
    f.set_permissions(std::fs::Permissions::from_mode(0o666 & !mask))
}

#[cfg(unix)]
fn umask() -> u32 {
    // /proc/self/status has the umask on Linux; elsewhere assume the common 022.
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("Umask:"))
                .and_then(|v| u32::from_str_radix(v.trim(), 8).ok())
        })
        .unwrap_or(0o022)
}

#[cfg(not(unix))]
fn set_default_mode(_: &std::fs::File) -> std::io::Result<()> {
    Ok(())
}
