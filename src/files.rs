//! Reading files safely, below every format: text inputs with a size limit and no
//! byte-order mark, devices refused, and (with [`guard_inputs`]) a record of the inputs read,
//! which the output writers refuse to replace.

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
    if NO_FILES.with(std::cell::Cell::get) {
        return Err(Error::new(
            ErrorKind::PermissionDenied,
            "not read: files are off here (a request to `gfins serve` reads no file on the \
             server; send the file's text instead)",
        ));
    }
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

thread_local! {
    static NO_FILES: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Runs `f` with file reading off on this thread: every input a format would read from disk
/// (a model, an array, a motion, a measured spectrum or data file a model or array names) is
/// refused with `PermissionDenied` instead, so that text from an untrusted source (a request
/// to `gfins serve`) cannot make gfins read a file. Bundled models and arrays are not files
/// and are still found by name.
pub fn without_files<R>(f: impl FnOnce() -> R) -> R {
    struct Restore(bool);
    impl Drop for Restore {
        fn drop(&mut self) {
            NO_FILES.with(|c| c.set(self.0));
        }
    }
    let _restore = Restore(NO_FILES.with(|c| c.replace(true)));
    f()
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
/// file, and every file those name, at any depth) is remembered, and [`crate::output::export::check_output`]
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

/// Reads a text file as the formats read theirs (no byte-order mark), with the path in the error.
///
/// # Errors
/// [`crate::Error::Io`] naming the file.
pub fn read_input(path: &Path) -> crate::Result<String> {
    read_text(path).map_err(|source| crate::Error::Io {
        path: path.to_path_buf(),
        source,
    })
}
