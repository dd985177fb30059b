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
    note_input(&file, path);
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

/// The files this process has read as inputs, by device and inode (so a hard link or a
/// symbolic link to one is the same file), with the name each was read by.
type InputsRead = std::sync::Mutex<Vec<((u64, u64), std::path::PathBuf)>>;

fn inputs_read() -> &'static InputsRead {
    static READ: std::sync::OnceLock<InputsRead> = std::sync::OnceLock::new();
    READ.get_or_init(Default::default)
}

static GUARD_INPUTS: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// From now on, every file read as an input (a model, array, motion, sweep, device or data
/// file, and every file those name, at any depth) is remembered, and [`export::check_output`]
/// refuses to replace it. The command-line tool turns this on for its whole run; a library
/// user who wants the same protection calls it once. Off by default, so that a long-lived
/// program (a notebook that writes a model, reads it, refits and writes it again) is not
/// refused its own files.
pub fn guard_inputs() {
    GUARD_INPUTS.store(true, std::sync::atomic::Ordering::Relaxed);
}

#[cfg(unix)]
fn file_id(m: &std::fs::Metadata) -> Option<(u64, u64)> {
    use std::os::unix::fs::MetadataExt;
    Some((m.dev(), m.ino()))
}

#[cfg(not(unix))]
fn file_id(_: &std::fs::Metadata) -> Option<(u64, u64)> {
    None
}

fn note_input(file: &std::fs::File, path: &Path) {
    if !GUARD_INPUTS.load(std::sync::atomic::Ordering::Relaxed) {
        return;
    }
    if let Some(id) = file.metadata().ok().as_ref().and_then(file_id) {
        let mut v = inputs_read().lock().unwrap_or_else(|e| e.into_inner());
        if !v.iter().any(|(i, _)| *i == id) {
            v.push((id, path.to_path_buf()));
        }
    }
}

/// The name an input was read by, when the file `m` describes is one this process has read
/// (with [`guard_inputs`] on).
pub(crate) fn read_as_input(m: &std::fs::Metadata) -> Option<std::path::PathBuf> {
    let id = file_id(m)?;
    let v = inputs_read().lock().unwrap_or_else(|e| e.into_inner());
    v.iter().find(|(i, _)| *i == id).map(|(_, p)| p.clone())
}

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
