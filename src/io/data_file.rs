//! Measured rate series: one number per line, or a named column of a CSV file with a header.

use std::path::Path;

use crate::error::{Error, Result};

/// Reads a series. Without `column`: one number per line; blank lines and lines starting
/// with `#` are skipped. With `column`: a CSV file whose header names the column.
///
/// # Errors
/// [`Error::Io`]; [`Error::Parse`] naming `file:line` for a cell that is not a finite number,
/// a missing column, or an empty series.
pub fn read_series(path: &Path, column: Option<&str>) -> Result<Vec<f64>> {
    let name = path.display().to_string();
    let text = crate::io::read_text(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let number = |s: &str, line: u64| -> Result<f64> {
        let v: f64 = s.trim().parse().map_err(|_| {
            Error::parse(
                format!("{name}:{line}"),
                format!("`{}` is not a number", s.trim()),
            )
        })?;
        if !v.is_finite() {
            return Err(Error::parse(
                format!("{name}:{line}"),
                format!("value {v} is not finite"),
            ));
        }
        Ok(v)
    };
    let mut out = Vec::new();
    match column {
        None => {
            for (i, l) in text.lines().enumerate() {
                let t = l.trim();
                if t.is_empty() || t.starts_with('#') {
                    continue;
                }
                out.push(number(t, i as u64 + 1)?);
            }
        }
        Some(col) => {
            let mut rdr = csv::ReaderBuilder::new()
                .trim(csv::Trim::All)
                .comment(Some(b'#'))
                .from_reader(text.as_bytes());
            let header = rdr
                .headers()
                .map_err(|e| Error::parse(&name, format!("cannot read the header: {e}")))?
                .clone();
            let idx = header.iter().position(|h| h == col).ok_or_else(|| {
                Error::parse(
                    format!("{name}:1"),
                    format!(
                        "no column `{col}` in the header [{}]",
                        header.iter().collect::<Vec<_>>().join(", ")
                    ),
                )
            })?;
            for rec in rdr.records() {
                let rec = rec.map_err(|e| {
                    let line = e.position().map(|p| p.line()).unwrap_or(0);
                    Error::parse(format!("{name}:{line}"), e.to_string())
                })?;
                let line = rec.position().map(|p| p.line()).unwrap_or(0);
                out.push(number(rec.get(idx).unwrap_or(""), line)?);
            }
        }
    }
    if out.len() < 2 {
        return Err(Error::parse(
            name,
            format!("need at least 2 samples, found {}", out.len()),
        ));
    }
    Ok(out)
}
