//! TOML text of gfins' input files, written one way wherever it is written: by `gfins fit`'s
//! model file and by the Python package (`Model.from_terms`, `Array.from_positions`,
//! `Motion.from_sinusoids`, `sweep_toml`), which had its own writer until 2026-12-21.
//!
//! - keys bare where TOML allows (`A–Z a–z 0–9 _ -`), else a quoted one-line basic string, so
//!   a key can never open a table of its own;
//! - strings by the `toml` crate's own escaping (any Unicode, a multi-line string for text
//!   with line breaks);
//! - integers as written; floats as Rust's shortest round-trip form (`7.9e-7`, `100.0`), and
//!   NaN or infinity refused, naming the key;
//! - a document's tables as `[table]` sections and its arrays of tables as `[[table]]`
//!   sections (after its plain keys, a blank line before each), deeper tables inline.

use crate::error::{Error, Result};

/// A key: bare when it can be, else quoted.
pub fn key(k: &str) -> String {
    let bare = !k.is_empty()
        && k.bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-');
    if bare {
        return k.to_string();
    }
    // JSON's escapes are TOML's (\" \\ \n \t \uXXXX …); DEL, which JSON leaves, is escaped too.
    serde_json::to_string(k)
        .unwrap_or_default()
        .replace('\u{7f}', "\\u007F")
}

/// A string value.
pub fn string(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}

/// A float: the shortest text that reads back to the same f64.
///
/// # Errors
/// [`Error::InvalidParameter`] naming `name` for NaN or infinity.
pub fn float(x: f64, name: &str) -> Result<String> {
    if !x.is_finite() {
        return Err(Error::invalid(name, format!("must be finite, got {x}")));
    }
    Ok(format!("{x:?}"))
}

/// A value inline (`name`, the key path, names it in errors).
///
/// # Errors
/// As [`float`].
pub fn value(v: &toml::Value, name: &str) -> Result<String> {
    Ok(match v {
        toml::Value::String(s) => string(s),
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::Float(x) => float(*x, name)?,
        toml::Value::Boolean(b) => b.to_string(),
        toml::Value::Datetime(d) => d.to_string(),
        toml::Value::Array(a) => {
            let items = a
                .iter()
                .enumerate()
                .map(|(i, x)| value(x, &format!("{name}[{i}]")))
                .collect::<Result<Vec<_>>>()?;
            format!("[{}]", items.join(", "))
        }
        toml::Value::Table(t) => {
            if t.is_empty() {
                return Ok("{}".into());
            }
            let items = t
                .iter()
                .map(|(k, x)| {
                    Ok(format!(
                        "{} = {}",
                        key(k),
                        value(x, &format!("{name}.{k}"))?
                    ))
                })
                .collect::<Result<Vec<_>>>()?;
            format!("{{ {} }}", items.join(", "))
        }
    })
}

fn is_table_array(v: &toml::Value) -> bool {
    matches!(v, toml::Value::Array(a) if !a.is_empty() && a.iter().all(toml::Value::is_table))
}

fn entries(t: &toml::Table, prefix: &str, out: &mut String) -> Result<()> {
    for (k, v) in t {
        *out += &format!("{} = {}\n", key(k), value(v, &format!("{prefix}{k}"))?);
    }
    Ok(())
}

/// A whole document: `t`'s plain keys, then each table as a `[section]` and each array of
/// tables as `[[sections]]`, in the order given.
///
/// # Errors
/// As [`float`].
pub fn document(t: &toml::Table) -> Result<String> {
    let mut out = String::new();
    let plain: toml::Table = t
        .iter()
        .filter(|(_, v)| !v.is_table() && !is_table_array(v))
        .map(|(k, v)| (k.clone(), v.clone()))
        .collect();
    entries(&plain, "", &mut out)?;
    for (k, v) in t {
        match v {
            toml::Value::Table(sub) => {
                out += &format!("\n[{}]\n", key(k));
                entries(sub, &format!("{k}."), &mut out)?;
            }
            toml::Value::Array(items) if is_table_array(v) => {
                for (i, item) in items.iter().enumerate() {
                    out += &format!("\n[[{}]]\n", key(k));
                    if let toml::Value::Table(sub) = item {
                        entries(sub, &format!("{k}[{i}]."), &mut out)?;
                    }
                }
            }
            _ => {}
        }
    }
    Ok(out)
}

/// [`document`] of a JSON object (the Python package's route: its dicts as JSON). `null` has
/// no TOML form and is refused.
///
/// # Errors
/// [`Error::InvalidParameter`] naming `document` for text that is not a JSON object, and as
/// [`float`].
pub fn document_from_json(json: &str) -> Result<String> {
    let v: toml::Value = serde_json::from_str(json)
        .map_err(|e| Error::invalid("document", format!("not a TOML-shaped JSON object: {e}")))?;
    match v {
        toml::Value::Table(t) => document(&t),
        _ => Err(Error::invalid("document", "must be a JSON object")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every document reads back, by the `toml` crate's parser, as the table written; keys that
    /// would open a table, Unicode beyond the BMP and line breaks included.
    #[test]
    fn documents_read_back_as_written() {
        let json = r#"{"name": "x \u00e9 \ud83d\ude00", "provenance": "a\nb \"q\"",
            "odd]\n[key": 1.5, "record": {"sample_rate_hz": 100.0, "duration_s": 500},
            "term": [{"kind": "power_law", "asd_at_1hz": 7.9e-7, "exponent": -4.0},
                     {"kind": "power_law", "psd_at_1hz": 1e300, "f": [1, 2.5e-300],
                      "inline": {"a b": true}}]}"#;
        let text = document_from_json(json).unwrap();
        let back: toml::Table = toml::from_str(&text).unwrap();
        let want: toml::Value = serde_json::from_str(json).unwrap();
        assert_eq!(toml::Value::Table(back), want, "{text}");
        assert!(text.contains("asd_at_1hz = 7.9e-7\n"), "{text}");
        assert!(text.contains("\n[[term]]\n"), "{text}");
        assert!(text.starts_with("name = \"x é 😀\"\n"), "{text}");
    }

    #[test]
    fn non_finite_and_non_objects_are_refused() {
        let mut t = toml::Table::new();
        t.insert("x".into(), toml::Value::Float(f64::NAN));
        let e = document(&t).unwrap_err().to_string();
        assert!(e.contains("x") && e.contains("finite"), "{e}");
        assert!(document_from_json("[1]").is_err());
        assert!(document_from_json(r#"{"a": null}"#).is_err());
    }
}
