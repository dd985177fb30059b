//! The input formats: model, array, device and motion files (TOML, CSV) and data files
//! (CSV), with the bundled copies of the repository's models, arrays and devices. The
//! outputs are [`crate::output`]'s.

pub mod array_file;
pub mod data_file;
pub mod device_file;
pub mod model_file;
pub mod motion_file;

pub use crate::files::{guard_inputs, read_input, MAX_TEXT_BYTES};
pub use array_file::{
    bundled_arrays, load_array, load_array_spec, parse_array, parse_array_spec, ArraySpec,
};
pub use device_file::{bundled_devices, load_device, parse_device, Device};
pub use model_file::{bundled_models, load_model, parse_model, BundledModel};
pub use motion_file::{load_motion, load_motion_at, load_motion_csv, parse_motion, sampled_motion};

use std::path::Path;

/// Where a file named inside another file is: a bundled short name (`lf`, `cube`) is left as
/// it is (it means the bundled file); a relative path is taken relative to `dir`, the
/// directory of the file that names it, whatever the current directory holds; an absolute
/// path is itself. A repository path of a bundled file (`models/lf.toml`) that does not exist
/// beside the naming file still means the bundled copy.
pub(crate) fn beside(
    dir: Option<&Path>,
    name: &str,
    bundled: &[BundledFile],
) -> std::path::PathBuf {
    let p = Path::new(name);
    if bundled.iter().any(|b| b.name == name) {
        return p.to_path_buf();
    }
    match dir {
        Some(d) if p.is_relative() && !d.as_os_str().is_empty() => {
            let joined = d.join(p);
            if !joined.exists() && bundled.iter().any(|b| Path::new(b.path) == p) {
                p.to_path_buf()
            } else {
                joined
            }
        }
        _ => p.to_path_buf(),
    }
}

/// A file shipped inside the binary (the model and device files of `models/`).
#[derive(Debug, Clone, Copy)]
pub struct BundledFile {
    /// Short name (`lf`, `adis16490`, ...).
    pub name: &'static str,
    /// Path in the repository.
    pub path: &'static str,
    /// The TOML text.
    pub text: &'static str,
}

/// The bundled file a name means. The rule: a bundled short name (`lf`, `adis16490`, exactly,
/// without a directory or an extension) always means the bundled file, whatever the current
/// directory holds; anything else is a path, read from disk (`./lf`, `lf.toml`). A repository
/// path (`models/lf.toml`) that does not exist also means the bundled copy of that file.
pub(crate) fn bundled_in(
    files: &'static [BundledFile],
    path: &Path,
) -> Option<&'static BundledFile> {
    if let Some(b) = files.iter().find(|b| path.as_os_str() == b.name) {
        return Some(b);
    }
    if path.exists() {
        return None;
    }
    files.iter().find(|b| Path::new(b.path) == path)
}

/// One-line message from a TOML error, with the 1-based line and column of its span.
pub(crate) fn toml_error(file: &str, text: &str, err: &toml::de::Error) -> crate::Error {
    let location = match err.span() {
        Some(span) => {
            let (line, col) = line_col(text, span.start);
            format!("{file}:{line}:{col}")
        }
        None => file.to_string(),
    };
    let message = err.message().replace('\n', " ").trim().to_string();
    crate::Error::parse(location, message)
}

/// 1-based line and column of a byte offset.
pub(crate) fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |s| s.chars().count()) + 1;
    (line, col)
}
