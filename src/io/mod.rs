//! Files in and out: model and array files (TOML), data files (CSV), exports (JSON, CSV,
//! table), all written atomically.

pub mod array_file;
pub mod data_file;
pub mod device_file;
pub mod export;
pub mod kalibr;
pub mod model_file;
pub mod motion_file;
pub mod saved;

pub use array_file::{
    bundled_arrays, load_array, load_array_spec, parse_array, parse_array_spec, ArraySpec,
};
pub use device_file::{bundled_devices, load_device, parse_device, Device};
pub use export::{write_atomic, Format};
pub use model_file::{bundled_models, load_model, parse_model, BundledModel};
pub use motion_file::{load_motion, load_motion_csv, parse_motion};
pub use saved::{parse_output, read_output, Output};

use std::path::Path;

/// Largest text input read (a model, array, motion, sweep or data file), bytes: 1 GiB, ~45
/// million samples of a data CSV. A pipe is read up to it, not beyond.
pub const MAX_TEXT_BYTES: u64 = 1 << 30;

/// Reads a text file, without the UTF-8 byte-order mark that some editors put first (it would
/// otherwise be an invisible part of the first key, number or header). A device (`/dev/zero`,
/// a terminal) is refused before anything is read, and no input is read beyond
/// [`MAX_TEXT_BYTES`].
///
/// # Errors
/// The I/O error of reading it; `InvalidInput` for a device, `InvalidData` beyond the limit.
pub(crate) fn read_text(path: &Path) -> std::io::Result<String> {
    use std::io::{Error, ErrorKind, Read};
    let file = std::fs::File::open(path)?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = file.metadata()?.file_type();
        if t.is_char_device() || t.is_block_device() {
            return Err(Error::new(
                ErrorKind::InvalidInput,
                "is a device, not a text file",
            ));
        }
    }
    let mut text = String::new();
    file.take(MAX_TEXT_BYTES + 1).read_to_string(&mut text)?;
    if text.len() as u64 > MAX_TEXT_BYTES {
        return Err(Error::new(
            ErrorKind::InvalidData,
            format!(
                "is larger than the limit of {} GiB for a text input",
                MAX_TEXT_BYTES >> 30
            ),
        ));
    }
    Ok(match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_string(),
        None => text,
    })
}

/// Reads a text file as [`read_text`] does (no byte-order mark), with the path in the error.
///
/// # Errors
/// [`crate::Error::Io`] naming the file.
pub fn read_input(path: &Path) -> crate::Result<String> {
    read_text(path).map_err(|source| crate::Error::Io {
        path: path.to_path_buf(),
        source,
    })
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
