//! Trade studies: one table row per design of a Cartesian product of design axes
//! (`gfins sweep`). The sweep file is a contract:
//!
//! ```toml
//! model = "lf"                 # the base design: a model name or file, as in predict
//! array = "cube"               # array name or file; optional (default: the paper's cube)
//! [record]                     # optional; defaults as in predict (the model's [record])
//! sample_rate_hz = 1.0
//! duration_s = 10000.0
//! [axes]                       # the Cartesian product of every axis given
//! half_size_m = { from = 0.05, to = 1.0, points = 100, spacing = "log" }   # or "linear"
//! noise_scale = [0.1, 0.3, 1.0]                                            # or a list
//! [outputs]
//! tau_s = [1.0, 10.0, 100.0]
//! ```
//!
//! Axes (and base keys, except the lists): `model`, `array`, `estimator`, `half_size_m`,
//! `noise_scale`, `sample_rate_hz`, `duration_s`, `leakage`, `motion_scale` (multiplies the
//! motion's amplitudes), `motion` (a motion TOML file), and navigation on Earth:
//! `gravity_m_s2` (0: none, the default; 9.80665 as `--gravity`), `schuler` (true, the
//! default, or false as `--no-schuler`), `initial_tilt_error_rad` and
//! `initial_angular_velocity_error_rad_s`. Rows follow the axes in the order
//! written, the last fastest. Columns: the axis values under their own names; then for
//! `linear_acceleration_adev` and `angular_velocity_adev`, per axis x, y, z, per τ,
//! `<quantity>_<axis>_tau_<τ>s` (τ as Rust's `{}` prints it: `1`, `0.5`, `100`); then
//! `position_error_p95_reaches_1m_s_<axis>`, `orientation_error_p95_reaches_2pi_s_<axis>`,
//! `leakage_crossover_hz_<axis>` (empty where not reached),
//! `linear_analysis_valid_until_s_<axis>` (with gravity; empty without, or where the analysis
//! holds at every output time), per axis and τ the dominant contributor of the two Allan
//! variances, `linear_acceleration_dominant_<axis>_tau_<τ>s` and
//! `angular_velocity_dominant_<axis>_tau_<τ>s` (the name of the largest of the budget's
//! `contributions` there) and `warnings`. Every value is what
//! `gfins predict` gives for that design (the engine is prepared once per model, record,
//! leakage and motion, [`Predictor`], and each design is a [`Predictor::summary`]).

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::geometry::EstimatorKind;
use crate::input::{load_array_spec, load_model, load_motion, ArraySpec};
use crate::motion::Motion;
use crate::propagation::{Design, Predictor, Scenario};
use crate::psd::AccelerometerModel;
use crate::spec::{Input, MotionInput, ScenarioSpec};

/// Memory of a prepared engine per frequency bin, bytes: a sweep of one 2^23-bin record
/// peaks at 1.02 GB (122 B a bin; docs/limits.md), and `gfins predict lf --duration-s 1.6e7`,
/// which also builds its output, at 1.67 GB (200 B a bin); 256 leaves room.
pub const ENGINE_BYTES_PER_BIN: f64 = 256.0;

/// Most memory of prepared engines a sweep holds at once, bytes (1 GiB): engines beyond it
/// are prepared after the designs of the earlier ones are done and those engines dropped.
pub const ENGINE_BATCH_BYTES: f64 = (1u64 << 30) as f64;

/// Most designs a sweep may have (a 1000 × 1000 product).
pub const MAX_DESIGNS: usize = 1_000_000;

/// The names an axis (or base key) may have.
pub const AXES: [&str; 14] = [
    "model",
    "array",
    "estimator",
    "half_size_m",
    "noise_scale",
    "sample_rate_hz",
    "duration_s",
    "leakage",
    "motion_scale",
    "motion",
    "gravity_m_s2",
    "schuler",
    "initial_tilt_error_rad",
    "initial_angular_velocity_error_rad_s",
];

fn is_numeric(name: &str) -> bool {
    matches!(
        name,
        "half_size_m"
            | "noise_scale"
            | "sample_rate_hz"
            | "duration_s"
            | "motion_scale"
            | "gravity_m_s2"
            | "initial_tilt_error_rad"
            | "initial_angular_velocity_error_rad_s"
    )
}

/// A TOML boolean where a key takes one (`schuler`), as the text `true` or `false`.
fn boolean(key: &str, v: &toml::Value) -> Option<Value> {
    match v {
        toml::Value::Boolean(b) if key == "schuler" => Some(Value::Text(b.to_string())),
        _ => None,
    }
}

/// One value of a design parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Value {
    /// A number.
    Num(f64),
    /// A name or a file.
    Text(String),
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Num(v) => write!(f, "{v}"),
            Value::Text(s) => f.write_str(s),
        }
    }
}

/// A parsed sweep file.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSpec {
    /// The base design: every parameter given at the top level.
    pub base: Vec<(String, Value)>,
    /// The axes, in the order written.
    pub axes: Vec<(String, Vec<Value>)>,
    /// Averaging times of the Allan-deviation columns, s.
    pub tau_s: Vec<f64>,
    /// The directory files are relative to.
    pub dir: Option<PathBuf>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFile {
    model: Option<toml::Spanned<toml::Value>>,
    array: Option<toml::Spanned<toml::Value>>,
    estimator: Option<toml::Spanned<toml::Value>>,
    half_size_m: Option<toml::Spanned<toml::Value>>,
    noise_scale: Option<toml::Spanned<toml::Value>>,
    leakage: Option<toml::Spanned<toml::Value>>,
    motion_scale: Option<toml::Spanned<toml::Value>>,
    motion: Option<toml::Spanned<toml::Value>>,
    gravity_m_s2: Option<toml::Spanned<toml::Value>>,
    schuler: Option<toml::Spanned<toml::Value>>,
    initial_tilt_error_rad: Option<toml::Spanned<toml::Value>>,
    initial_angular_velocity_error_rad_s: Option<toml::Spanned<toml::Value>>,
    record: Option<RecordSection>,
    axes: Option<toml::Spanned<toml::Table>>,
    outputs: Option<OutputsSection>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RecordSection {
    sample_rate_hz: Option<toml::Spanned<toml::Value>>,
    duration_s: Option<toml::Spanned<toml::Value>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct OutputsSection {
    tau_s: Vec<f64>,
}

/// Loads a sweep file.
///
/// # Errors
/// [`Error::Io`] if unreadable; [`Error::Parse`] naming `file:line` for TOML errors, unknown
/// keys and axes, empty or invalid axes.
pub fn load_sweep(path: &Path) -> Result<SweepSpec> {
    let text = crate::files::read_text(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut s = parse_sweep(&text, &path.display().to_string())?;
    s.dir = path.parent().map(Path::to_path_buf);
    Ok(s)
}

/// Parses sweep TOML; `file` names it in messages.
///
/// # Errors
/// As [`load_sweep`].
pub fn parse_sweep(text: &str, file: &str) -> Result<SweepSpec> {
    let raw: SweepFile = toml::from_str(text).map_err(|e| {
        match crate::input::toml_error(file, text, &e) {
            // A record's fields written at the top: say where they go.
            Error::Parse { location, message }
                if ["`sample_rate_hz`", "`duration_s`"]
                    .iter()
                    .any(|k| message.starts_with(&format!("unknown field {k}"))) =>
            {
                Error::parse(
                    location,
                    format!(
                        "{message}; sample_rate_hz and duration_s go in the [record] table \
                         (or are axes, under [axes])"
                    ),
                )
            }
            other => other,
        }
    })?;
    let line = |span: std::ops::Range<usize>| crate::input::line_col(text, span.start).0;
    let at = |span: std::ops::Range<usize>, key: &str| format!("{file}:{}: {key}", line(span));
    let scalar = |key: &str, v: &toml::Spanned<toml::Value>| -> Result<Value> {
        let where_ = at(v.span(), key);
        if let Some(b) = boolean(key, v.get_ref()) {
            return Ok(b);
        }
        match (is_numeric(key), v.get_ref()) {
            (true, toml::Value::Float(x)) => Ok(Value::Num(*x)),
            (true, toml::Value::Integer(i)) => Ok(Value::Num(*i as f64)),
            (false, toml::Value::String(s)) => Ok(Value::Text(s.clone())),
            (true, other) => Err(Error::parse(
                where_,
                format!("expected a number, got {}", other.type_str()),
            )),
            (false, other) => Err(Error::parse(
                where_,
                format!("expected a string, got {}", other.type_str()),
            )),
        }
    };
    let mut base = Vec::new();
    for (key, v) in [
        ("model", &raw.model),
        ("array", &raw.array),
        ("estimator", &raw.estimator),
        ("half_size_m", &raw.half_size_m),
        ("noise_scale", &raw.noise_scale),
        ("leakage", &raw.leakage),
        ("motion_scale", &raw.motion_scale),
        ("motion", &raw.motion),
        ("gravity_m_s2", &raw.gravity_m_s2),
        ("schuler", &raw.schuler),
        ("initial_tilt_error_rad", &raw.initial_tilt_error_rad),
        (
            "initial_angular_velocity_error_rad_s",
            &raw.initial_angular_velocity_error_rad_s,
        ),
    ] {
        if let Some(v) = v {
            base.push((key.to_string(), scalar(key, v)?));
        }
    }
    if let Some(r) = &raw.record {
        for (key, v) in [
            ("sample_rate_hz", &r.sample_rate_hz),
            ("duration_s", &r.duration_s),
        ] {
            if let Some(v) = v {
                base.push((key.to_string(), scalar(key, v)?));
            }
        }
    }
    if !base.iter().any(|(k, _)| k == "model") {
        return Err(Error::parse(
            file,
            "a sweep needs model = \"NAME\" (a bundled model or a model file)",
        ));
    }
    // Axes in the order written: the TOML table keeps it (toml's preserve_order), for bare and
    // quoted keys, a [axes] section or an inline `axes = {...}` alike.
    let mut axes = Vec::new();
    if let Some(table) = &raw.axes {
        let entries: Vec<(&String, &toml::Value)> = table.get_ref().iter().collect();
        let axes_start = table.span().start;
        let axes_line = line(table.span());
        for (key, v) in entries {
            let where_ = format!(
                "{file}:{}: axes.{key}",
                line_of_key(text, axes_start, key).unwrap_or(axes_line)
            );
            if !AXES.contains(&key.as_str()) {
                return Err(Error::parse(
                    where_,
                    format!("unknown axis; the axes are {}", AXES.join(", ")),
                ));
            }
            let values = axis_values(key, v).map_err(|m| Error::parse(&where_, m))?;
            if values.is_empty() {
                return Err(Error::parse(where_, "an axis needs at least one value"));
            }
            axes.push((key.clone(), values));
        }
    }
    let tau_s = match raw.outputs {
        Some(o) => o.tau_s,
        None => vec![1.0, 10.0, 100.0],
    };
    if tau_s.is_empty() || tau_s.iter().any(|t| !(t.is_finite() && *t > 0.0)) {
        return Err(Error::parse(
            format!("{file}: outputs.tau_s"),
            "needs at least one finite averaging time > 0 s",
        ));
    }
    // Each τ names columns (`..._tau_<τ>s`): a repeated one would repeat column names.
    if let Some((i, t)) = tau_s
        .iter()
        .enumerate()
        .find(|(i, t)| tau_s[..*i].iter().any(|u| u.to_string() == t.to_string()))
    {
        return Err(Error::parse(
            format!("{file}: outputs.tau_s"),
            format!(
                "{t} s is given twice (value {}): each τ names its columns",
                i + 1
            ),
        ));
    }
    let designs: f64 = axes.iter().map(|(_, v)| v.len() as f64).product();
    if designs > MAX_DESIGNS as f64 {
        return Err(Error::parse(
            format!("{file}: axes"),
            format!("{designs} designs, more than the limit of {MAX_DESIGNS}"),
        ));
    }
    Ok(SweepSpec {
        base,
        axes,
        tau_s,
        dir: None,
    })
}

fn line_of_key(text: &str, from: usize, key: &str) -> Option<usize> {
    let mut off = from;
    for l in text[from..].lines() {
        let t = l.trim_start();
        let quoted = [format!("\"{key}\""), format!("'{key}'")];
        let rest = t
            .strip_prefix(key)
            .or_else(|| quoted.iter().find_map(|q| t.strip_prefix(q.as_str())));
        if rest.is_some_and(|r| r.trim_start().starts_with('=')) {
            return Some(crate::input::line_col(text, off).0);
        }
        off += l.len() + 1;
    }
    None
}

/// An axis: a list of values, or `{ from, to, points, spacing }` for a numeric one.
fn axis_values(key: &str, v: &toml::Value) -> std::result::Result<Vec<Value>, String> {
    let one = |x: &toml::Value| -> std::result::Result<Value, String> {
        if let Some(b) = boolean(key, x) {
            return Ok(b);
        }
        match (is_numeric(key), x) {
            (true, toml::Value::Float(f)) => Ok(Value::Num(*f)),
            (true, toml::Value::Integer(i)) => Ok(Value::Num(*i as f64)),
            (false, toml::Value::String(s)) => Ok(Value::Text(s.clone())),
            (true, o) => Err(format!("expected numbers, got {}", o.type_str())),
            (false, o) => Err(format!("expected strings, got {}", o.type_str())),
        }
    };
    match v {
        toml::Value::Array(a) => a.iter().map(one).collect(),
        toml::Value::Table(t) if is_numeric(key) => {
            for k in t.keys() {
                if !["from", "to", "points", "spacing"].contains(&k.as_str()) {
                    return Err(format!(
                        "unknown key `{k}`; a range is {{ from, to, points, spacing }}"
                    ));
                }
            }
            let num = |k: &str| -> std::result::Result<f64, String> {
                match t.get(k) {
                    Some(toml::Value::Float(f)) => Ok(*f),
                    Some(toml::Value::Integer(i)) => Ok(*i as f64),
                    Some(o) => Err(format!("{k}: expected a number, got {}", o.type_str())),
                    None => Err(format!("a range needs `{k}`")),
                }
            };
            let (from, to) = (num("from")?, num("to")?);
            let points = match t.get("points") {
                Some(toml::Value::Integer(i)) if *i >= 1 && *i <= MAX_DESIGNS as i64 => *i as usize,
                Some(o) => return Err(format!("points: expected an integer >= 1, got {o}")),
                None => return Err("a range needs `points`".into()),
            };
            let log = match t.get("spacing") {
                None => false,
                Some(toml::Value::String(s)) if s == "linear" => false,
                Some(toml::Value::String(s)) if s == "log" => true,
                Some(o) => return Err(format!("spacing: expected \"linear\" or \"log\", got {o}")),
            };
            if !(from.is_finite() && to.is_finite()) {
                return Err("from and to must be finite".into());
            }
            if log && !(from > 0.0 && to > 0.0) {
                return Err(format!(
                    "a log range needs from and to > 0, got {from} and {to}"
                ));
            }
            Ok((0..points)
                .map(|i| {
                    let t = if points == 1 {
                        0.0
                    } else {
                        i as f64 / (points - 1) as f64
                    };
                    // The end points exactly as written.
                    let x = if i == 0 {
                        from
                    } else if i + 1 == points {
                        to
                    } else if log {
                        (from.ln() + t * (to.ln() - from.ln())).exp()
                    } else {
                        from + t * (to - from)
                    };
                    Value::Num(x)
                })
                .collect())
        }
        toml::Value::Table(_) => Err("a text axis is a list of values".into()),
        other => Ok(vec![one(other)?]),
    }
}

/// One cell of the table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Cell {
    /// A number.
    Num(f64),
    /// A name, a file or the warnings.
    Text(String),
    /// Not reached (a crossing time or crossover).
    Empty,
}

/// The result of a sweep: named columns, one row per design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepTable {
    /// Column names.
    pub columns: Vec<String>,
    /// Rows, in the order of the designs.
    pub rows: Vec<Vec<Cell>>,
}

/// τ as a column name: `1`, `0.5`, `100`.
fn tau_name(t: f64) -> String {
    format!("{t}")
}

/// The output columns after the axes.
pub fn output_columns(tau_s: &[f64]) -> Vec<String> {
    let mut c = Vec::new();
    for q in ["linear_acceleration_adev", "angular_velocity_adev"] {
        for a in ["x", "y", "z"] {
            for &t in tau_s {
                c.push(format!("{q}_{a}_tau_{}s", tau_name(t)));
            }
        }
    }
    for q in [
        "position_error_p95_reaches_1m_s",
        "orientation_error_p95_reaches_2pi_s",
        "leakage_crossover_hz",
        "linear_analysis_valid_until_s",
    ] {
        for a in ["x", "y", "z"] {
            c.push(format!("{q}_{a}"));
        }
    }
    for q in ["linear_acceleration_dominant", "angular_velocity_dominant"] {
        for a in ["x", "y", "z"] {
            for &t in tau_s {
                c.push(format!("{q}_{a}_tau_{}s", tau_name(t)));
            }
        }
    }
    c.push("warnings".into());
    c
}

impl SweepSpec {
    /// Number of designs.
    pub fn designs(&self) -> usize {
        self.axes.iter().map(|(_, v)| v.len()).product()
    }

    /// Design `i` (the last axis fastest): every parameter, base then axes.
    pub fn design(&self, mut i: usize) -> Vec<(String, Value)> {
        let mut picks = vec![0; self.axes.len()];
        for (j, (_, v)) in self.axes.iter().enumerate().rev() {
            picks[j] = i % v.len();
            i /= v.len();
        }
        let mut d: Vec<(String, Value)> = self
            .base
            .iter()
            .filter(|(k, _)| !self.axes.iter().any(|(a, _)| a == k))
            .cloned()
            .collect();
        for (j, (k, v)) in self.axes.iter().enumerate() {
            d.push((k.clone(), v[picks[j]].clone()));
        }
        d
    }

    /// A file the sweep names, relative to the sweep file (`bundled`: the short names that
    /// mean a bundled file instead).
    fn resolve(&self, name: &str, bundled: &[crate::input::BundledFile]) -> PathBuf {
        crate::input::beside(self.dir.as_deref(), name, bundled)
    }
}

fn get<'a>(d: &'a [(String, Value)], k: &str) -> Option<&'a Value> {
    d.iter().find(|(n, _)| n == k).map(|(_, v)| v)
}

fn num(d: &[(String, Value)], k: &str) -> Option<f64> {
    match get(d, k) {
        Some(Value::Num(v)) => Some(*v),
        _ => None,
    }
}

fn text<'a>(d: &'a [(String, Value)], k: &str) -> Option<&'a str> {
    match get(d, k) {
        Some(Value::Text(v)) => Some(v),
        _ => None,
    }
}

/// What prepares an engine: model, record, leakage, motion and its scale.
#[derive(Debug, Clone, PartialEq, Hash, Eq)]
struct EngineKey {
    model: String,
    /// The array whose sensors name models of their own (the engine is prepared for them).
    sensor_models: Option<String>,
    fs_bits: u64,
    t_bits: u64,
    leakage: String,
    motion: Option<String>,
    motion_scale_bits: u64,
    navigation: [u64; 4],
}

/// Runs a sweep; `progress` is called with the number of designs done.
///
/// # Errors
/// The one-line errors of the models, arrays, motions and of [`Predictor`], naming the design
/// (`design 17 (half_size_m = 0.3, noise_scale = 1): ...`).
pub fn run_sweep(spec: &SweepSpec, progress: &(dyn Fn(usize) + Sync)) -> Result<SweepTable> {
    let n = spec.designs();
    let designs: Vec<Vec<(String, Value)>> = (0..n).map(|i| spec.design(i)).collect();
    let label = |i: usize| {
        let d = &designs[i];
        let axes: Vec<String> = spec
            .axes
            .iter()
            .map(|(k, _)| {
                format!(
                    "{k} = {}",
                    get(d, k).map_or(String::new(), |v| v.to_string())
                )
            })
            .collect();
        format!("design {} ({})", i + 1, axes.join(", "))
    };
    let in_design = |i: usize, e: Error| Error::parse(label(i), e.to_string());
    // Distinct models, arrays and motions, loaded once.
    let mut models: HashMap<String, AccelerometerModel> = HashMap::new();
    let mut arrays: HashMap<String, ArraySpec> = HashMap::new();
    let mut motions: HashMap<String, Motion> = HashMap::new();
    for (i, d) in designs.iter().enumerate() {
        let m = text(d, "model").unwrap_or("lf").to_string();
        if let std::collections::hash_map::Entry::Vacant(slot) = models.entry(m) {
            let model = load_model(&spec.resolve(slot.key(), crate::input::bundled_models()))
                .map_err(|e| in_design(i, e))?;
            slot.insert(model);
        }
        if let Some(a) = text(d, "array") {
            if !arrays.contains_key(a) {
                let s = load_array_spec(&spec.resolve(a, crate::input::bundled_arrays()))
                    .map_err(|e| in_design(i, e))?;
                arrays.insert(a.to_string(), s);
            }
        }
        if let Some(mo) = text(d, "motion") {
            if !motions.contains_key(mo) {
                let path = spec.resolve(mo, &[]);
                if path
                    .extension()
                    .is_some_and(|e| e.eq_ignore_ascii_case("csv"))
                {
                    return Err(in_design(
                        i,
                        Error::invalid(
                            "motion",
                            format!(
                                "{mo}: a sweep's motion is a TOML file of sinusoids; a CSV \
                                 angular velocity is sampled at one rate, which the designs \
                                 of a sweep may vary"
                            ),
                        ),
                    ));
                }
                let m = load_motion(&path).map_err(|e| in_design(i, e))?;
                motions.insert(mo.to_string(), m);
            }
        }
    }
    // Each design's engine key and settings; for an array whose sensors name models, the
    // engine's models (the design's model first) and each sensor's.
    let mut keys: Vec<EngineKey> = Vec::new();
    let mut settings: Vec<Scenario> = Vec::new();
    let mut engine_models: Vec<Vec<AccelerometerModel>> = Vec::new();
    let mut sensor_models: HashMap<(String, String), crate::propagation::sources::SensorModels> =
        HashMap::new();
    let mut design_key = Vec::with_capacity(n);
    let mut design_sensors: Vec<Option<Vec<usize>>> = Vec::with_capacity(n);
    for (i, d) in designs.iter().enumerate() {
        let m = text(d, "model").unwrap_or("lf");
        let model = &models[m];
        let per_sensor =
            text(d, "array").filter(|a| arrays[*a].sensor_models.iter().any(Option::is_some));
        if let Some(a) = per_sensor {
            let key = (a.to_string(), m.to_string());
            if !sensor_models.contains_key(&key) {
                let sm = arrays[a]
                    .sensor_models(model, 1.0)
                    .map_err(|e| in_design(i, e))?;
                sensor_models.insert(key.clone(), sm);
            }
            design_sensors.push(Some(sensor_models[&key].of_sensor.clone()));
        } else {
            design_sensors.push(None);
        }
        let schuler = match text(d, "schuler").unwrap_or("true") {
            "true" => true,
            "false" => false,
            other => {
                return Err(in_design(
                    i,
                    Error::invalid("schuler", format!("{other:?}: use true or false")),
                ))
            }
        };
        // The design's scenario through the library's one path (crate::spec), with the files
        // read once above.
        let gravity = num(d, "gravity_m_s2").unwrap_or(0.0);
        let scenario = ScenarioSpec {
            sample_rate_hz: num(d, "sample_rate_hz"),
            duration_s: num(d, "duration_s"),
            leakage: crate::spec::leakage_named(text(d, "leakage").unwrap_or("finite-record"))
                .map_err(|e| in_design(i, e))?,
            tau_s: Some(spec.tau_s.clone()),
            motion: text(d, "motion")
                .map(|mo| MotionInput::Input(Input::Value(motions[mo].clone()))),
            motion_scale: num(d, "motion_scale"),
            gravity_m_s2: (gravity != 0.0).then_some(gravity),
            schuler,
            initial_angular_velocity_error_rad_s: num(d, "initial_angular_velocity_error_rad_s")
                .unwrap_or(0.0),
            initial_tilt_error_rad: num(d, "initial_tilt_error_rad").unwrap_or(0.0),
        }
        .scenario(model)
        .map_err(|e| in_design(i, e))?;
        let nav = &scenario.navigation;
        let key = EngineKey {
            navigation: [
                nav.gravity().to_bits(),
                u64::from(nav.schuler_on()),
                nav.initial_tilt_error_rad.to_bits(),
                nav.initial_angular_velocity_error_rad_s.to_bits(),
            ],
            model: m.to_string(),
            sensor_models: per_sensor.map(str::to_string),
            fs_bits: scenario.record.sample_rate_hz().to_bits(),
            t_bits: scenario.record.duration_s().to_bits(),
            leakage: format!("{:?}", scenario.leakage),
            motion: text(d, "motion").map(str::to_string),
            motion_scale_bits: num(d, "motion_scale").unwrap_or(1.0).to_bits(),
        };
        let k = match keys.iter().position(|x| *x == key) {
            Some(k) => k,
            None => {
                engine_models.push(match &key.sensor_models {
                    Some(a) => sensor_models[&(a.clone(), m.to_string())].models.clone(),
                    None => vec![model.clone()],
                });
                keys.push(key);
                settings.push(scenario);
                keys.len() - 1
            }
        };
        design_key.push(k);
    }
    let first_design = |k: usize| design_key.iter().position(|&x| x == k).unwrap_or(0);
    // Memory: each prepared spectrum holds ~ENGINE_BYTES_PER_BIN per frequency bin, and an
    // engine one per part of its models (independent, common-mode) and per pair of parts.
    // Engines are prepared in batches of at most ENGINE_BATCH_BYTES (one engine alone when
    // larger), their designs evaluated, and the batch dropped before the next. The peak goes
    // through the estimate before any work.
    let engine_bytes: Vec<f64> = settings
        .iter()
        .zip(&engine_models)
        .enumerate()
        .map(|(k, (s, ms))| {
            let parts: usize = ms
                .iter()
                .map(|m| if m.has_common_mode() { 2 } else { 1 })
                .sum();
            let spectra = parts + parts * (parts - 1) / 2;
            s.record
                .bins()
                .map(|b| b as f64 * ENGINE_BYTES_PER_BIN * spectra as f64)
                .map_err(|e| in_design(first_design(k), e))
        })
        .collect::<Result<_>>()?;
    let mut batches: Vec<Vec<usize>> = Vec::new();
    let mut held = f64::INFINITY;
    for (k, &b) in engine_bytes.iter().enumerate() {
        if held + b > ENGINE_BATCH_BYTES {
            batches.push(Vec::new());
            held = 0.0;
        }
        held += b;
        if let Some(last) = batches.last_mut() {
            last.push(k);
        }
    }
    let batch_peak = batches
        .iter()
        .map(|ks| ks.iter().map(|&k| engine_bytes[k]).sum::<f64>())
        .fold(0.0, f64::max);
    let need = batch_peak;
    if need > crate::record::MAX_MEMORY_BYTES as f64 {
        return Err(Error::TooLarge {
            unit: "bytes of memory",
            what: format!(
                "a sweep of {n} designs over {} distinct record{} (the largest engine {:.0} \
                 MB)",
                settings.len(),
                if settings.len() == 1 { "" } else { "s" },
                engine_bytes.iter().fold(0.0f64, |a, &b| a.max(b)) / 1e6,
            ),
            needed: need.min(u64::MAX as f64) as u64,
            limit: crate::record::MAX_MEMORY_BYTES,
            hint: "shorten the records, lower the sample rates, or use fewer `threads`".into(),
        });
    }
    let done = std::sync::atomic::AtomicUsize::new(0);
    let evaluate = |i: usize, engine: &Predictor| -> Result<Vec<Cell>> {
        let d = &designs[i];

        let estimator = text(d, "estimator")
            .map(str::parse::<EstimatorKind>)
            .transpose()
            .map_err(|e| in_design(i, e))?;
        let array = crate::spec::sized_array(
            text(d, "array").map(|a| &arrays[a]),
            num(d, "half_size_m"),
            estimator,
        )
        .map_err(|e| in_design(i, e))?;
        let k = num(d, "noise_scale").unwrap_or(1.0);
        let design = Design {
            array,
            sensor_models: design_sensors[i].clone(),
            noise_scale: k,
        };
        let summary = engine.summary_of(&design).map_err(|e| in_design(i, e))?;
        let mut row: Vec<Cell> = spec
            .axes
            .iter()
            .map(|(name, _)| match get(d, name) {
                Some(Value::Num(v)) => Cell::Num(*v),
                Some(Value::Text(s)) => Cell::Text(s.clone()),
                None => Cell::Empty,
            })
            .collect();
        for q in [
            &summary.linear_acceleration_adev,
            &summary.angular_velocity_adev,
        ] {
            for a in 0..3 {
                row.extend(q.get(a).iter().map(|&v| Cell::Num(v)));
            }
        }
        for q in [
            &summary.position_error_p95_reaches_1m_s,
            &summary.orientation_error_p95_reaches_2pi_s,
            &summary.leakage_crossover_hz,
        ] {
            for a in 0..3 {
                row.push(q.get(a).map_or(Cell::Empty, Cell::Num));
            }
        }
        for a in 0..3 {
            let until = summary
                .linear_analysis_valid_until_s
                .as_ref()
                .and_then(|d| *d.get(a));
            row.push(until.map_or(Cell::Empty, Cell::Num));
        }
        for q in [
            &summary.linear_acceleration_dominant,
            &summary.angular_velocity_dominant,
        ] {
            for a in 0..3 {
                row.extend(q.get(a).iter().map(|v| Cell::Text(v.clone())));
            }
        }
        row.push(Cell::Text(summary.warnings.join("; ")));
        let c = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        if c % 256 == 0 || c == n {
            progress(c);
        }
        Ok(row)
    };
    let mut rows: Vec<Option<Vec<Cell>>> = vec![None; n];
    for ks in &batches {
        let engines: Vec<(usize, Predictor)> = ks
            .par_iter()
            .map(|&k| {
                Predictor::with_models(&engine_models[k], &settings[k])
                    .map(|p| (k, p))
                    .map_err(|e| in_design(first_design(k), e))
            })
            .collect::<Result<_>>()?;
        let mine: Vec<usize> = (0..n).filter(|&i| ks.contains(&design_key[i])).collect();
        let done_rows: Vec<(usize, Vec<Cell>)> = mine
            .par_iter()
            .map(|&i| {
                let engine = engines
                    .iter()
                    .find(|(k, _)| *k == design_key[i])
                    .map(|(_, p)| p)
                    .ok_or_else(|| Error::invalid("sweep", "internal: no engine for a design"))?;
                evaluate(i, engine).map(|r| (i, r))
            })
            .collect::<Result<_>>()?;
        for (i, r) in done_rows {
            rows[i] = Some(r);
        }
    }
    let rows: Vec<Vec<Cell>> = rows.into_iter().flatten().collect();
    let mut columns: Vec<String> = spec.axes.iter().map(|(k, _)| k.clone()).collect();
    columns.extend(output_columns(&spec.tau_s));
    Ok(SweepTable { columns, rows })
}

impl SweepTable {
    /// CSV with a header; numbers as Rust's `{}` prints them (shortest round trip), empty
    /// cells where not reached.
    ///
    /// # Errors
    /// Never for a table in memory (the CSV writer's errors propagate).
    pub fn to_csv(&self) -> Result<String> {
        let mut w = csv::Writer::from_writer(Vec::new());
        let io = |e: csv::Error| Error::invalid("csv", e.to_string());
        w.write_record(&self.columns).map_err(io)?;
        for r in &self.rows {
            w.write_record(r.iter().map(|c| match c {
                Cell::Num(v) => format!("{v}"),
                Cell::Text(s) => s.clone(),
                Cell::Empty => String::new(),
            }))
            .map_err(io)?;
        }
        let bytes = w
            .into_inner()
            .map_err(|e| Error::invalid("csv", e.to_string()))?;
        String::from_utf8(bytes).map_err(|e| Error::invalid("csv", e.to_string()))
    }

    /// JSON: an object of columns in the table's order, each a list of values (`null` where
    /// not reached).
    pub fn to_json(&self) -> String {
        let mut out = String::from("{\n");
        for (j, c) in self.columns.iter().enumerate() {
            let col: Vec<serde_json::Value> = self
                .rows
                .iter()
                .map(|r| match &r[j] {
                    Cell::Num(v) => serde_json::json!(v),
                    Cell::Text(s) => serde_json::json!(s),
                    Cell::Empty => serde_json::Value::Null,
                })
                .collect();
            out += &format!(
                "  {}: {}{}\n",
                serde_json::Value::String(c.clone()),
                serde_json::Value::Array(col),
                if j + 1 < self.columns.len() { "," } else { "" }
            );
        }
        out + "}\n"
    }
}

impl SweepTable {
    /// Reads a table written by [`SweepTable::to_csv`] (`gfins sweep` output): numbers where a
    /// cell parses as one, empty cells as [`Cell::Empty`], the rest as text.
    ///
    /// # Errors
    /// [`Error::Parse`] naming `file:line` for a malformed CSV or a row of the wrong length.
    pub fn from_csv(text: &str, file: &str) -> Result<Self> {
        let mut r = csv::ReaderBuilder::new()
            .has_headers(true)
            .from_reader(text.as_bytes());
        let columns: Vec<String> = r
            .headers()
            .map_err(|e| Error::parse(format!("{file}:1"), e.to_string()))?
            .iter()
            .map(str::to_string)
            .collect();
        let mut raw: Vec<csv::StringRecord> = Vec::new();
        for (i, rec) in r.records().enumerate() {
            let rec = rec.map_err(|e| Error::parse(format!("{file}:{}", i + 2), e.to_string()))?;
            if rec.len() != columns.len() {
                return Err(Error::parse(
                    format!("{file}:{}", i + 2),
                    format!("{} cells, the header has {}", rec.len(), columns.len()),
                ));
            }
            raw.push(rec);
        }
        // A column with a finite number in it is numeric: a NaN or an infinity there (which
        // gfins never writes) is named by its line, not read as text.
        let numeric: Vec<bool> = (0..columns.len())
            .map(|j| {
                raw.iter()
                    .any(|r| r[j].parse::<f64>().is_ok_and(f64::is_finite))
            })
            .collect();
        let mut rows = Vec::with_capacity(raw.len());
        for (i, rec) in raw.iter().enumerate() {
            let mut row = Vec::with_capacity(columns.len());
            for (j, c) in rec.iter().enumerate() {
                row.push(if c.is_empty() {
                    Cell::Empty
                } else {
                    match c.parse::<f64>() {
                        Ok(v) if v.is_finite() => Cell::Num(v),
                        Ok(_) if numeric[j] => {
                            return Err(Error::parse(
                                format!("{file}:{}", i + 2),
                                format!(
                                    "column {}: `{c}` is not a finite number (gfins writes \
                                     none; an unreached value is an empty cell)",
                                    columns[j]
                                ),
                            ))
                        }
                        _ => Cell::Text(c.to_string()),
                    }
                });
            }
            rows.push(row);
        }
        if rows.is_empty() {
            return Err(Error::parse(file, "no rows: not a gfins sweep table"));
        }
        Ok(SweepTable { columns, rows })
    }

    /// The index of column `name`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `flag` and listing the columns.
    pub fn column(&self, name: &str, flag: &str) -> Result<usize> {
        self.columns.iter().position(|c| c == name).ok_or_else(|| {
            Error::invalid(
                flag,
                format!(
                    "no column {name:?}; the table has {}",
                    self.columns.join(", ")
                ),
            )
        })
    }
}
