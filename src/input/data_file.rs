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
    let text = crate::files::read_text(path).map_err(|source| Error::Io {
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
                match number(t, i as u64 + 1) {
                    Ok(v) => out.push(v),
                    // A first line of names is a CSV header: say which column option to give.
                    Err(_) if out.is_empty() && t.contains(',') => {
                        let names: Vec<String> =
                            t.split(',').map(|c| format!("`{}`", c.trim())).collect();
                        return Err(Error::parse(
                            format!("{name}:{}", i + 1),
                            format!(
                                "`{t}` is not a number but a CSV header: name the column to \
                                 read (the column option; the header has {})",
                                names.join(", ")
                            ),
                        ));
                    }
                    Err(e) => return Err(e),
                }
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

/// An Allan-deviation table: `tau_s`, `adev` and, when the file has it, `edf` per point.
#[derive(Debug, Clone, PartialEq)]
pub struct AdevTable {
    /// Averaging times, s.
    pub tau_s: Vec<f64>,
    /// Allan deviations.
    pub adev: Vec<f64>,
    /// Equivalent degrees of freedom, when given for every point.
    pub edf: Option<Vec<f64>>,
}

/// Reads an Allan-deviation table (a datasheet curve or another tool's output): a CSV file
/// with a header naming `tau_s` and `adev` (and optionally `edf`), or the long-form CSV of
/// `gfins adev --format csv` (rows `adev` and `edf` over `tau_s`). `#` lines are comments.
///
/// # Errors
/// [`Error::Io`]; [`Error::Parse`] naming `file:line` for a cell that is not a finite number
/// > 0, a missing column, τ not strictly increasing, or fewer than 2 points.
pub fn read_adev_table(path: &Path) -> Result<AdevTable> {
    let name = path.display().to_string();
    let text = crate::files::read_text(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(text.as_bytes());
    let header = rdr
        .headers()
        .map_err(|e| Error::parse(&name, format!("cannot read the header: {e}")))?
        .clone();
    let col = |c: &str| header.iter().position(|h| h == c);
    let positive = |s: &str, line: u64, what: &str| -> Result<f64> {
        match s.trim().parse::<f64>() {
            Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
            _ => Err(Error::parse(
                format!("{name}:{line}"),
                format!("{what} `{}` is not a finite number > 0", s.trim()),
            )),
        }
    };
    let records = |rdr: &mut csv::Reader<&[u8]>| -> Result<Vec<(u64, csv::StringRecord)>> {
        rdr.records()
            .map(|r| {
                let r = r.map_err(|e| {
                    let line = e.position().map(|p| p.line()).unwrap_or(0);
                    Error::parse(format!("{name}:{line}"), e.to_string())
                })?;
                Ok((r.position().map(|p| p.line()).unwrap_or(0), r))
            })
            .collect()
    };
    let (mut tau, mut adev, mut edf) = (Vec::new(), Vec::new(), Vec::new());
    let mut edf_lines = 0usize;
    match (
        col("tau_s"),
        col("adev"),
        col("quantity"),
        col("x"),
        col("value"),
    ) {
        (Some(it), Some(ia), ..) => {
            let ie = col("edf");
            for (line, r) in records(&mut rdr)? {
                tau.push(positive(r.get(it).unwrap_or(""), line, "tau_s")?);
                adev.push(positive(r.get(ia).unwrap_or(""), line, "adev")?);
                if let Some(ie) = ie {
                    edf.push(positive(r.get(ie).unwrap_or(""), line, "edf")?);
                    edf_lines += 1;
                }
            }
        }
        (_, _, Some(iq), Some(ix), Some(iv)) => {
            let mut edf_at: Vec<(f64, f64)> = Vec::new();
            for (line, r) in records(&mut rdr)? {
                match r.get(iq).unwrap_or("") {
                    "adev" => {
                        tau.push(positive(r.get(ix).unwrap_or(""), line, "tau_s")?);
                        adev.push(positive(r.get(iv).unwrap_or(""), line, "adev")?);
                    }
                    "edf" => edf_at.push((
                        positive(r.get(ix).unwrap_or(""), line, "tau_s")?,
                        positive(r.get(iv).unwrap_or(""), line, "edf")?,
                    )),
                    _ => {}
                }
            }
            // Degrees of freedom only when every τ has one.
            for t in &tau {
                if let Some((_, e)) = edf_at.iter().find(|(x, _)| (x - t).abs() <= 1e-12 * t) {
                    edf.push(*e);
                    edf_lines += 1;
                }
            }
        }
        _ => {
            return Err(Error::parse(
                format!("{name}:1"),
                format!(
                    "need columns `tau_s` and `adev` (optionally `edf`), or the long form of \
                     an Allan-deviation CSV report (`report::AdevReport`); the header is [{}]",
                    header.iter().collect::<Vec<_>>().join(", ")
                ),
            ))
        }
    }
    if tau.len() < 2 {
        return Err(Error::parse(
            name,
            format!(
                "need at least 2 Allan-deviation points, found {}",
                tau.len()
            ),
        ));
    }
    if let Some(i) = (1..tau.len()).find(|&i| tau[i] <= tau[i - 1]) {
        return Err(Error::parse(
            name,
            format!(
                "tau_s must increase strictly: point {} ({}) follows {}",
                i + 1,
                tau[i],
                tau[i - 1]
            ),
        ));
    }
    Ok(AdevTable {
        edf: (edf_lines == tau.len()).then_some(edf),
        tau_s: tau,
        adev,
    })
}
