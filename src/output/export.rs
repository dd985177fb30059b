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
use crate::propagation::Axes;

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
    /// Kalibr's `imu.yaml` (predict only; [`crate::output::kalibr`]).
    Kalibr,
    /// VINS-Fusion's IMU noise parameters (predict only).
    Vins,
    /// OpenVINS' `imu.yaml` (predict only).
    #[serde(rename = "openvins")]
    OpenVins,
}

impl Format {
    /// The name as `--format` takes it.
    pub fn name(self) -> &'static str {
        match self {
            Format::Table => "table",
            Format::Json => "json",
            Format::Csv => "csv",
            Format::Kalibr => "kalibr",
            Format::Vins => "vins",
            Format::OpenVins => "openvins",
        }
    }

    /// The estimation stack of an IMU noise format (`None` for table, JSON and CSV).
    pub fn imu_stack(self) -> Option<crate::output::kalibr::ImuStack> {
        use crate::output::kalibr::ImuStack;
        match self {
            Format::Kalibr => Some(ImuStack::Kalibr),
            Format::Vins => Some(ImuStack::Vins),
            Format::OpenVins => Some(ImuStack::OpenVins),
            Format::Table | Format::Json | Format::Csv => None,
        }
    }
}

impl FromStr for Format {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "table" => Ok(Format::Table),
            "json" => Ok(Format::Json),
            "csv" => Ok(Format::Csv),
            "kalibr" => Ok(Format::Kalibr),
            "vins" => Ok(Format::Vins),
            "openvins" => Ok(Format::OpenVins),
            _ => Err(format!(
                "unknown format `{s}`: expected table, json, csv, or kalibr, vins or openvins \
                 (predict only)"
            )),
        }
    }
}

/// One long-form CSV row.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row<'a> {
    /// What the value is (`linear_acceleration_asd`, ...).
    pub quantity: &'a str,
    /// `x`, `y`, `z`, a component's name (`accelerometer_components`), how a noise type was
    /// chosen (`noise_alpha`: `lag1`, `slope`, `carried`), or empty for scalar quantities.
    pub axis: &'a str,
    /// Name of the abscissa (`frequency_hz`, `tau_s`).
    pub x_name: &'static str,
    /// Abscissa.
    pub x: f64,
    /// Value.
    pub value: f64,
    /// Unit of the value.
    pub unit: &'a str,
}

impl Row<'_> {
    /// The value and the abscissa are finite.
    ///
    /// # Errors
    /// [`Error::NonFinite`] naming the quantity (and axis) and the abscissa.
    pub fn check_finite(&self) -> Result<()> {
        for (v, what) in [(self.value, self.quantity), (self.x, self.x_name)] {
            if !v.is_finite() {
                return Err(Error::NonFinite {
                    quantity: if self.axis.is_empty() {
                        what.to_string()
                    } else {
                        format!("{what} ({})", self.axis)
                    },
                    at: format!("{} = {}", self.x_name, self.x),
                    value: v,
                });
            }
        }
        Ok(())
    }
}

/// The values of one [`Field`]: a single series or one per axis.
#[derive(Debug, Clone, Copy)]
pub enum Values<'a> {
    /// One series (CSV axis empty); in JSON an array.
    One(&'a [f64]),
    /// One series per axis; in JSON an object `{x, y, z}` of arrays.
    PerAxis(&'a Axes<Vec<f64>>),
    /// One series per named component (the CSV axis is the name); in JSON an array of
    /// `{name, asd}` objects.
    Components(&'a [crate::propagation::AccelerometerComponent]),
}

/// One series of an output. An output's list of fields is the one table that drives its CSV
/// (a row per point) and that its JSON keys are tested against (every numeric series in the
/// JSON is a field, and every field is in the JSON with these values), so the two cannot
/// drift apart.
#[derive(Debug, Clone, Copy)]
pub struct Field<'a> {
    /// The JSON key, and the CSV `quantity`.
    pub name: &'static str,
    /// Unit of the values.
    pub unit: &'static str,
    /// The JSON key of the abscissa, and the CSV `x_name`.
    pub grid: &'static str,
    /// The abscissa.
    pub x: &'a [f64],
    /// The values on it.
    pub values: Values<'a>,
}

impl<'a> Field<'a> {
    /// A single series.
    pub fn one(
        name: &'static str,
        unit: &'static str,
        grid: &'static str,
        x: &'a [f64],
        values: &'a [f64],
    ) -> Self {
        Field {
            name,
            unit,
            grid,
            x,
            values: Values::One(values),
        }
    }

    /// A series per axis.
    pub fn per_axis(
        name: &'static str,
        unit: &'static str,
        grid: &'static str,
        x: &'a [f64],
        values: &'a Axes<Vec<f64>>,
    ) -> Self {
        Field {
            name,
            unit,
            grid,
            x,
            values: Values::PerAxis(values),
        }
    }

    /// Every value and abscissa is finite.
    ///
    /// # Errors
    /// [`Error::NonFinite`] naming the first that is not.
    pub fn check_finite(&self) -> Result<()> {
        self.each_row(&mut |r| r.check_finite())
    }

    /// Calls `f` with each long-form row of the field, axis by axis.
    pub(crate) fn each_row(&self, f: &mut dyn FnMut(Row<'a>) -> Result<()>) -> Result<()> {
        let series: Vec<(&'a str, &'a [f64])> = match self.values {
            Values::One(v) => vec![("", v)],
            Values::PerAxis(a) => vec![("x", &a.x[..]), ("y", &a.y[..]), ("z", &a.z[..])],
            Values::Components(c) => c.iter().map(|c| (c.name.as_str(), &c.asd[..])).collect(),
        };
        for (axis, values) in series {
            for (x, value) in self.x.iter().zip(values) {
                f(Row {
                    quantity: self.name,
                    axis,
                    x_name: self.grid,
                    x: *x,
                    value: *value,
                    unit: self.unit,
                })?;
            }
        }
        Ok(())
    }
}

/// A result that can be rendered in every [`Format`].
pub trait Report: Serialize {
    /// Human-readable summary.
    fn table(&self) -> String;

    /// The output's series: the table that drives its CSV (see [`Field`]).
    fn fields(&self) -> Vec<Field<'_>>;

    /// Calls `f` with each long-form CSV row in order, without collecting them (by default
    /// the rows of [`Report::fields`]).
    ///
    /// # Errors
    /// Whatever `f` returns.
    fn each_row<'s>(&'s self, f: &mut dyn FnMut(Row<'s>) -> Result<()>) -> Result<()> {
        for field in self.fields() {
            field.each_row(f)?;
        }
        Ok(())
    }

    /// Every number of the output is finite (checked before anything is written): by default
    /// every row of [`Report::each_row`].
    ///
    /// # Errors
    /// [`Error::NonFinite`] naming the first quantity, axis and abscissa that is not.
    fn check_finite(&self) -> Result<()> {
        self.each_row(&mut |r| r.check_finite())
    }

    /// The IMU noise file of the result for `stack`, for the results that have one (a
    /// prediction).
    ///
    /// # Errors
    /// Those of [`crate::output::kalibr::imu_yaml`].
    fn imu_yaml(
        &self,
        _stack: crate::output::kalibr::ImuStack,
        _opts: &crate::output::kalibr::ImuExport,
    ) -> Option<Result<String>> {
        None
    }

    /// The output's own CSV, for the results whose rows are not the long form of
    /// [`Report::fields`] (the budget by contributor: [`crate::output::budget::BudgetAt`]).
    fn csv(&self) -> Option<Result<String>> {
        None
    }

    /// The long-form rows, collected.
    fn rows(&self) -> Vec<Row<'_>> {
        let mut rows = Vec::new();
        self.each_row(&mut |r| {
            rows.push(r);
            Ok(())
        })
        .expect("collecting rows cannot fail");
        rows
    }
}

/// Renders a report.
///
/// # Errors
/// [`Error::NonFinite`] when a number of the report is not finite ([`Report::check_finite`]);
/// [`Error::InvalidParameter`] if serialisation fails (it does not for gfins types).
pub fn render<R: Report>(report: &R, format: Format) -> Result<String> {
    render_with(report, format, &crate::output::kalibr::ImuExport::default())
}

/// [`render`] with the options of the IMU noise formats.
///
/// # Errors
/// As [`render`]; for the IMU formats, those of [`crate::output::kalibr::imu_yaml`].
pub fn render_with<R: Report>(
    report: &R,
    format: Format,
    imu: &crate::output::kalibr::ImuExport,
) -> Result<String> {
    report.check_finite()?;
    let Some(stack) = format.imu_stack() else {
        return match format {
            Format::Json => serde_json::to_string_pretty(report)
                .map(|mut s| {
                    s.push('\n');
                    s
                })
                .map_err(|e| Error::invalid("json", e.to_string())),
            Format::Csv => {
                if let Some(csv) = report.csv() {
                    return csv;
                }
                let mut w = csv::Writer::from_writer(Vec::new());
                report.each_row(&mut |r| {
                    w.serialize(r)
                        .map_err(|e| Error::invalid("csv", e.to_string()))
                })?;
                let bytes = w
                    .into_inner()
                    .map_err(|e| Error::invalid("csv", e.to_string()))?;
                String::from_utf8(bytes).map_err(|e| Error::invalid("csv", e.to_string()))
            }
            _ => Ok(report.table()),
        };
    };
    report.imu_yaml(stack, imu).unwrap_or_else(|| {
        Err(Error::invalid(
            "format",
            "kalibr, vins and openvins are written by predict only: use table, json or csv",
        ))
    })
}

fn output_dir(path: &Path) -> std::path::PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    }
}

/// The checks [`write_atomic`] makes before it writes, on their own: a command with two
/// outputs checks both before writing either. Returns the existing file's metadata.
///
/// # Errors
/// [`Error::Io`] naming `path` when it is not a file path, is a symbolic link, is not a
/// regular file (a directory, device or FIFO), is read-only, is a file this run read as an
/// input ([`crate::files::guard_inputs`]: the CLI's model, array, sweep, data or measured file,
/// or a hard link to one), or its directory does not exist.
pub fn check_output(path: &Path) -> Result<Option<std::fs::Metadata>> {
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let refuse = |why: &str| io(std::io::Error::other(why.to_string()));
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
        if let Some(input) = crate::files::read_as_input(m) {
            let how = if input == path {
                String::new()
            } else {
                format!(" (read as {})", input.display())
            };
            return Err(refuse(&format!(
                "is an input of this run{how}; refusing to replace it with an output"
            )));
        }
    }
    if !output_dir(path).is_dir() {
        return Err(refuse("its directory does not exist"));
    }
    Ok(existing)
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
    let existing = check_output(path)?;
    let dir = output_dir(path);
    let (tmp, _registered) = InFlight::create(
        || {
            tempfile::Builder::new()
                .prefix(".gfins-")
                .suffix(".tmp")
                .tempfile_in(&dir)
        },
        |t| t.path(),
    );
    let mut tmp = tmp.map_err(io)?;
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

/// Temporary files and directories being written, removed by [`remove_in_flight`] when the
/// process is interrupted (the CLI's SIGINT/SIGTERM handler) so that no partial output is
/// left behind.
fn in_flight() -> &'static std::sync::Mutex<Vec<std::path::PathBuf>> {
    static PATHS: std::sync::OnceLock<std::sync::Mutex<Vec<std::path::PathBuf>>> =
        std::sync::OnceLock::new();
    PATHS.get_or_init(Default::default)
}

/// A registered temporary path, for the lifetime of the guard ([`InFlight::create`]; the
/// registering after the creation that `new` did left a moment with an unregistered file).
#[derive(Debug)]
pub struct InFlight(std::path::PathBuf);

impl InFlight {
    /// Creates a temporary file or directory with `make` and registers it (`path` names it)
    /// under the registry's lock, so that an interruption finds it either not yet created or
    /// registered: never a file on disk that the handler does not know. On an error nothing
    /// is registered (the guard is `None`).
    pub fn create<T, E>(
        make: impl FnOnce() -> std::result::Result<T, E>,
        path: impl FnOnce(&T) -> &Path,
    ) -> (std::result::Result<T, E>, Option<Self>) {
        let mut v = in_flight().lock().unwrap_or_else(|e| e.into_inner());
        match make() {
            Ok(t) => {
                let p = path(&t).to_path_buf();
                v.push(p.clone());
                (Ok(t), Some(InFlight(p)))
            }
            Err(e) => (Err(e), None),
        }
    }
}

impl Drop for InFlight {
    fn drop(&mut self) {
        let mut v = in_flight().lock().unwrap_or_else(|e| e.into_inner());
        if let Some(i) = v.iter().position(|p| *p == self.0) {
            v.swap_remove(i);
        }
    }
}

/// Removes every registered temporary file and directory (for a signal handler; the process
/// must exit after it). The registry stays locked from here on, so no thread creates another
/// temporary output ([`InFlight::create`] waits); a directory that other threads are still
/// writing into is removed again until it is gone (at most 50 tries, 2 ms apart).
pub fn remove_in_flight() {
    let v = in_flight().lock().unwrap_or_else(|e| e.into_inner());
    for p in v.iter() {
        for _ in 0..50 {
            match std::fs::symlink_metadata(p) {
                Ok(m) if m.is_dir() => {
                    let _ = std::fs::remove_dir_all(p);
                }
                Ok(_) => {
                    let _ = std::fs::remove_file(p);
                }
                Err(_) => break,
            }
            std::thread::sleep(std::time::Duration::from_millis(2));
        }
    }
    // Held until the process exits.
    std::mem::forget(v);
}

/// Gives a directory the usual mode of a created directory (0777 less the umask), e.g. a
/// temporary directory (0700) about to be renamed into place.
///
/// # Errors
/// [`Error::Io`] naming `path`.
pub fn set_default_dir_mode(path: &Path) -> Result<()> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o777 & !umask())).map_err(
            |source| Error::Io {
                path: path.to_path_buf(),
                source,
            },
        )?;
    }
    #[cfg(not(unix))]
    let _ = path;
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

/// Largest JSON or CSV output of a prediction, bytes (2 GiB).
pub const MAX_OUTPUT_BYTES: f64 = 2.0 * (1u64 << 30) as f64;

/// Refuses, before predicting, a JSON or CSV output whose spectra would exceed
/// [`MAX_OUTPUT_BYTES`]: up to 21 series per frequency point (the accelerometer, five spectra
/// per axis, the motion term and band edges) and, in JSON, nine per contribution
/// (`contributions`, at most
/// [`crate::propagation::sources::contributions_bound`]), ~30 bytes a value in
/// JSON, ~64 a CSV row.
///
/// # Errors
/// [`crate::Error::InvalidParameter`] naming `frequency_points`; those of
/// [`crate::record::Record::bins`].
pub fn check_output_size(
    record: &crate::record::Record,
    points: crate::propagation::bands::FrequencyPoints,
    format: Format,
    motion: bool,
    contributions: usize,
) -> crate::Result<()> {
    let bytes_per_value = match format {
        Format::Json => 30.0,
        Format::Csv => 64.0,
        Format::Table | Format::Kalibr | Format::Vins | Format::OpenVins => return Ok(()),
    };
    let bins = record.bins()?;
    let n = points.bands(bins).map_or(bins, |b| b.min(bins)) as f64;
    // The budget's own spectra and, in JSON, each contribution's three per-axis PSDs.
    let series = 16.0
        + if motion { 3.0 } else { 0.0 }
        + 2.0
        + if format == Format::Json {
            9.0 * contributions as f64
        } else {
            0.0
        };
    let bytes = n * series * bytes_per_value;
    if bytes > MAX_OUTPUT_BYTES {
        return Err(crate::Error::invalid(
            "frequency_points",
            format!(
                "{series} spectra of {n} points would write ~{:.1} GB of {}, more than the limit \
                 of {:.0} GiB; give a number of bands (e.g. 4096) or auto",
                bytes / 1e9,
                if format == Format::Csv { "CSV" } else { "JSON" },
                MAX_OUTPUT_BYTES / (1u64 << 30) as f64
            ),
        ));
    }
    Ok(())
}
