//! Python bindings of gfins. Every design call takes one `Inputs` (a dict built by
//! `gfins/__init__.py`'s `_inputs`: the model, array and motion — each a bundled name, a path,
//! TOML text or, for a motion, a sampled angular velocity — the design's size, estimator and
//! noise scale, and the scenario's record, τ, leakage and navigation), resolved here by one path
//! into the library's types. Results are built as Python objects straight from the Rust values
//! (`pyser`: dicts with the CLI's JSON keys, numpy arrays from the Rust buffers; no JSON text).
//! Long calls release the GIL. A gfins error is a `ValueError` carrying its one-line message.

use std::path::{Path, PathBuf};

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

mod pyser;

use gfins::geometry::EstimatorKind;
use gfins::input::{load_array_spec, load_model, parse_model, ArraySpec};
use gfins::output::export::check_output_size;
use gfins::propagation::bands::FrequencyPoints;
use gfins::propagation::sources::SensorModels;
use gfins::simulate::{simulate_sensors, SimulationSettings};
use gfins::spec::{DesignSpec, Input, MotionInput, ScenarioSpec};
use gfins::{AccelerometerModel, Record, Scenario, SensorArray};

fn err(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A model from a bundled name or a path (`text` None), or from TOML text named `text` in
/// messages (the file it was read from, or `<model>`); files it names are relative to `dir`.
fn model_of(
    model: &str,
    text: Option<&str>,
    dir: Option<&str>,
) -> gfins::Result<AccelerometerModel> {
    match text {
        Some(label) => parse_model(model, label, dir.map(Path::new)),
        None => load_model(Path::new(model)),
    }
}

/// A sampled angular velocity, N×3 (rad/s), read from a float64 numpy array in one copy.
struct Omega(Vec<[f64; 3]>);

impl<'py> FromPyObject<'py> for Omega {
    fn extract_bound(ob: &Bound<'py, PyAny>) -> PyResult<Self> {
        let a: numpy::PyReadonlyArray2<'py, f64> = ob.extract()?;
        let v = a.as_array();
        if v.ncols() != 3 {
            return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                "omega_rad_s must have 3 columns (x, y, z), got shape {:?}",
                v.shape()
            )));
        }
        Ok(Omega(
            v.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect(),
        ))
    }
}

/// What every design call shares: the design (model, array, size, estimator, noise scale)
/// and the scenario (record, τ, leakage, motion, navigation). A `*_text` field, when set, is
/// the name of its text in messages, and the field is TOML text; else the field is a bundled
/// name or a path. Files a text names are relative to its `*_dir`.
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
struct Inputs {
    model: String,
    model_text: Option<String>,
    model_dir: Option<String>,
    array: Option<String>,
    array_text: Option<String>,
    array_dir: Option<String>,
    half_size_m: Option<f64>,
    estimator: Option<String>,
    noise_scale: f64,
    sample_rate_hz: Option<f64>,
    duration_s: Option<f64>,
    tau_s: Option<Vec<f64>>,
    leakage: String,
    motion: Option<String>,
    motion_text: Option<String>,
    motion_omega_rad_s: Option<Omega>,
    gravity_m_s2: Option<f64>,
    schuler: bool,
    initial_angular_velocity_error_rad_s: f64,
    initial_tilt_error_rad: f64,
}

/// A `*_text`-labelled input: TOML text named `label` when a label is given (files it names
/// relative to `dir`), else a bundled name or a path.
fn input_of<T>(source: &str, label: Option<&str>, dir: Option<&str>) -> Input<T> {
    match label {
        Some(label) => Input::Text {
            text: source.to_string(),
            label: label.to_string(),
            dir: dir.map(PathBuf::from),
        },
        None => Input::Path(PathBuf::from(source)),
    }
}

impl Inputs {
    /// The design, as the library's one path takes it.
    fn design_spec(&self) -> gfins::Result<DesignSpec> {
        Ok(DesignSpec {
            model: input_of(
                &self.model,
                self.model_text.as_deref(),
                self.model_dir.as_deref(),
            ),
            array: self
                .array
                .as_deref()
                .map(|a| input_of(a, self.array_text.as_deref(), self.array_dir.as_deref())),
            half_size_m: self.half_size_m,
            estimator: self
                .estimator
                .as_deref()
                .map(str::parse::<EstimatorKind>)
                .transpose()?,
            noise_scale: self.noise_scale,
        })
    }

    /// The scenario, as the library's one path takes it.
    fn scenario_spec(&self) -> gfins::Result<ScenarioSpec> {
        let motion = match (&self.motion_omega_rad_s, &self.motion) {
            (Some(Omega(w)), m) => Some(MotionInput::Sampled {
                label: m.clone().unwrap_or_else(|| "<motion>".into()),
                omega_rad_s: w.clone(),
            }),
            (None, Some(m)) => Some(MotionInput::Input(input_of(
                m,
                self.motion_text.as_deref(),
                None,
            ))),
            (None, None) => None,
        };
        Ok(ScenarioSpec {
            sample_rate_hz: self.sample_rate_hz,
            duration_s: self.duration_s,
            leakage: gfins::spec::leakage_named(&self.leakage)?,
            tau_s: self.tau_s.clone(),
            motion,
            motion_scale: None,
            gravity_m_s2: self.gravity_m_s2,
            schuler: self.schuler,
            initial_angular_velocity_error_rad_s: self.initial_angular_velocity_error_rad_s,
            initial_tilt_error_rad: self.initial_tilt_error_rad,
        })
    }

    /// The design (array, each sensor's model scaled) and the record (default: the model's
    /// `[record]`), read and checked.
    fn design(&self) -> gfins::Result<(SensorArray, SensorModels, Record)> {
        let d = self.design_spec()?.resolve()?;
        let record = self.scenario_spec()?.record(&d.model)?;
        Ok((d.array, d.sensor_models, record))
    }

    /// What `predict`, `simulate`, `tolerance` and a prepared engine are asked for on
    /// `record`.
    fn settings(&self, record: Record) -> gfins::Result<Scenario> {
        self.scenario_spec()?.scenario_on(record)
    }

    /// The file a model came from, for the inputs echo.
    fn model_file(&self) -> Option<String> {
        self.design_spec().ok()?.model.file_name()
    }

    fn array_file(&self) -> Option<String> {
        self.design_spec().ok()?.array?.file_name()
    }

    fn motion_file(&self) -> Option<String> {
        self.scenario_spec().ok()?.motion_file()
    }
}

/// A budget as the library holds it, kept beside its Python objects for what is computed from
/// it later (the IMU noise files); it pickles as its JSON.
#[pyclass(name = "BudgetData", module = "gfins._gfins", frozen)]
struct PyBudget {
    budget: gfins::NoiseBudget,
}

#[pymethods]
impl PyBudget {
    /// Kalibr's, VINS-Fusion's or OpenVINS' IMU noise file of the budget (`gfins predict
    /// --format kalibr|vins|openvins`): `stack` kalibr, vins or openvins, `fit` bound or
    /// least-squares (`--kalibr-fit`), `inflate` the density factor (`--kalibr-inflate`).
    #[pyo3(signature = (stack, fit, inflate))]
    fn imu_yaml(
        &self,
        py: Python<'_>,
        stack: String,
        fit: String,
        inflate: f64,
    ) -> PyResult<String> {
        use gfins::output::kalibr::{ImuExport, ImuFit, ImuStack};
        py.allow_threads(|| {
            let stack = match stack.as_str() {
                "kalibr" => ImuStack::Kalibr,
                "vins" => ImuStack::Vins,
                "openvins" => ImuStack::OpenVins,
                other => {
                    return Err(gfins::Error::invalid(
                        "stack",
                        format!("unknown stack `{other}`: expected kalibr, vins or openvins"),
                    ))
                }
            };
            let fit: ImuFit = fit
                .parse()
                .map_err(|m: String| gfins::Error::invalid("fit", m))?;
            let opts = ImuExport { fit, inflate };
            opts.validate()?;
            gfins::output::kalibr::imu_yaml(&self.budget, stack, &opts)
        })
        .map_err(err)
    }

    /// The budget as `gfins predict --format json` writes it.
    fn json(&self, py: Python<'_>) -> PyResult<String> {
        py.allow_threads(|| {
            gfins::output::export::render(&self.budget, gfins::output::Format::Json)
        })
        .map_err(err)
    }

    /// A budget from the JSON of `gfins predict --format json`.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        let budget: gfins::NoiseBudget = serde_json::from_str(text)
            .map_err(|e| gfins::Error::invalid("budget", e.to_string()))
            .map_err(err)?;
        Ok(PyBudget { budget })
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let from = slf.get_type().getattr("from_json")?;
        Ok((from, (slf.get().json(slf.py())?,)))
    }
}

/// A budget for Python: its outputs (the JSON's keys and nesting, numpy arrays) and the
/// budget itself.
fn budget_out(py: Python<'_>, b: gfins::NoiseBudget) -> PyResult<(PyObject, PyBudget)> {
    let obj = report_out(py, &b)?;
    Ok((obj, PyBudget { budget: b }))
}

/// A report for Python (the JSON's keys and nesting, numpy arrays). A number that is not
/// finite is the error the CLI's check before writing gives, naming the quantity, axis and
/// abscissa (checked only then: the check walks every number).
fn report_out<R: gfins::output::export::Report>(py: Python<'_>, r: &R) -> PyResult<PyObject> {
    let (obj, non_finite) = pyser::to_python(py, r)?;
    if non_finite {
        r.check_finite().map_err(err)?;
    }
    Ok(obj)
}

/// The budget by contributor with its spectra on the bands `points` asks for.
fn with_bands(points: FrequencyPoints) -> gfins::BudgetOptions {
    gfins::BudgetOptions {
        contributions: true,
        frequency_points: points,
    }
}

/// `predict`: the budget's outputs (the keys of `--format json`, spectra banded as
/// `frequency_points`, the CLI's `--frequency-points`) and the budget.
#[pyfunction]
#[pyo3(signature = (inputs, frequency_points))]
fn predict(
    py: Python<'_>,
    inputs: Inputs,
    frequency_points: String,
) -> PyResult<(PyObject, PyBudget)> {
    let b = py
        .allow_threads(|| -> gfins::Result<gfins::NoiseBudget> {
            let points: FrequencyPoints = frequency_points
                .parse()
                .map_err(|m: String| gfins::Error::invalid("frequency_points", m))?;
            let (array, models, record) = inputs.design()?;
            // The CLI's limit on the JSON it would write for the same outputs.
            check_output_size(
                &record,
                points,
                gfins::output::Format::Json,
                inputs.motion.is_some() || inputs.motion_omega_rad_s.is_some(),
                gfins::propagation::sources::contributions_bound(&models.models, &record)?,
            )?;
            let settings = inputs.settings(record)?;
            // The spectra made on their bands (no spectrum of the record's length).
            let mut b = models.predict_with_options(&array, &settings, with_bands(points))?;
            b.inputs.model_file = inputs.model_file();
            b.inputs.array_file = inputs.array_file();
            Ok(b)
        })
        .map_err(err)?;
    budget_out(py, b)
}

/// Seconds for `n` runs of `predict`'s Rust work (the design read, the engine, the banding;
/// no Python objects): the yardstick of `gfins.predict`'s own cost (`python/examples/overhead.py`).
#[pyfunction]
#[pyo3(signature = (inputs, frequency_points, n))]
fn _rust_predict_loop_s(
    py: Python<'_>,
    inputs: Inputs,
    frequency_points: String,
    n: usize,
) -> PyResult<f64> {
    py.allow_threads(|| -> gfins::Result<f64> {
        let points: FrequencyPoints = frequency_points
            .parse()
            .map_err(|m: String| gfins::Error::invalid("frequency_points", m))?;
        let t = std::time::Instant::now();
        for _ in 0..n {
            let (array, models, record) = inputs.design()?;
            let settings = inputs.settings(record)?;
            let b = models.predict_with_options(&array, &settings, with_bands(points))?;
            std::hint::black_box(b);
        }
        Ok(t.elapsed().as_secs_f64())
    })
    .map_err(err)
}

/// `simulate`: the keys of `gfins simulate --format json`.
#[pyfunction]
#[pyo3(signature = (inputs, runs, seed))]
fn simulate(py: Python<'_>, inputs: Inputs, runs: usize, seed: u64) -> PyResult<PyObject> {
    let r = py
        .allow_threads(|| {
            let (array, models, record) = inputs.design()?;
            let mut s = SimulationSettings::in_scenario(inputs.settings(record)?);
            s.runs = runs;
            s.seed = seed;
            simulate_sensors(&models, &array, &s, &|_| {})
        })
        .map_err(err)?;
    report_out(py, &r)
}

/// A sweep file's table as JSON (an object of columns); `dir` is what its files are
/// relative to.
#[pyfunction]
#[pyo3(signature = (spec, dir))]
fn sweep_json(py: Python<'_>, spec: String, dir: Option<String>) -> PyResult<String> {
    py.allow_threads(|| -> gfins::Result<String> {
        let mut s = gfins::sweep::parse_sweep(&spec, "<sweep>")?;
        s.dir = dir.map(PathBuf::from);
        Ok(gfins::sweep::run_sweep(&s, &|_| {})?.to_json())
    })
    .map_err(err)
}

/// The names of a sweep file's axes, in the order written (the leading columns of its table).
/// The TOML text of a gfins input file from its tables as JSON (`gfins::toml_text`, the one
/// writer of the library and the package).
#[pyfunction]
#[pyo3(signature = (json))]
fn toml_document(json: String) -> PyResult<String> {
    gfins::toml_text::document_from_json(&json).map_err(err)
}

#[pyfunction]
#[pyo3(signature = (spec))]
fn sweep_axes(spec: String) -> PyResult<Vec<String>> {
    let s = gfins::sweep::parse_sweep(&spec, "<sweep>").map_err(err)?;
    Ok(s.axes.into_iter().map(|(name, _)| name).collect())
}

/// Overlapping Allan deviations of a rate series with their noise types, EDFs and intervals
/// (`gfins adev`), from a contiguous float64 array, as numpy arrays (NaN where an interval,
/// EDF or noise type has no value). The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (y, sample_rate_hz, tau_s, confidence))]
#[allow(clippy::type_complexity)]
fn adev_arrays<'py>(
    py: Python<'py>,
    y: numpy::PyReadonlyArray1<'py, f64>,
    sample_rate_hz: f64,
    tau_s: Option<Vec<f64>>,
    confidence: f64,
) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
    use numpy::IntoPyArray;
    let y = y.as_slice().map_err(err)?;
    let dev = py
        .allow_threads(|| {
            if !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0) {
                return Err(gfins::Error::invalid(
                    "sample_rate_hz",
                    format!("must be finite and > 0 Hz, got {sample_rate_hz}"),
                ));
            }
            let taus = tau_s.unwrap_or_else(|| gfins::allan::octave_taus(y.len(), sample_rate_hz));
            gfins::allan::confidence::overlapping_adev_with_ci(y, sample_rate_hz, &taus, confidence)
        })
        .map_err(err)?;
    let nan = |v: &[Option<f64>]| -> Vec<f64> { v.iter().map(|x| x.unwrap_or(f64::NAN)).collect() };
    let out = pyo3::types::PyDict::new(py);
    out.set_item("tau_s", dev.tau_s.into_pyarray(py))?;
    out.set_item("adev", dev.adev.into_pyarray(py))?;
    out.set_item("adev_lo", nan(&dev.adev_lo).into_pyarray(py))?;
    out.set_item("adev_hi", nan(&dev.adev_hi).into_pyarray(py))?;
    out.set_item("edf", nan(&dev.edf).into_pyarray(py))?;
    let alpha: Vec<Option<f64>> = dev.noise_alpha.iter().map(|a| a.map(f64::from)).collect();
    out.set_item("noise_alpha", nan(&alpha).into_pyarray(py))?;
    Ok(out)
}

/// The series of a measured-data call, with its sample rate checked (as the CLI's).
fn check_fs(sample_rate_hz: f64) -> gfins::Result<()> {
    if sample_rate_hz.is_finite() && sample_rate_hz > 0.0 {
        Ok(())
    } else {
        Err(gfins::Error::invalid(
            "sample_rate_hz",
            format!("must be finite and > 0 Hz, got {sample_rate_hz}"),
        ))
    }
}

/// The Welch PSD (Hann window, 50 % overlap) of a series (`gfins psd`): `segment_s` the
/// segment length in s (default the whole series). Returns `frequency_hz`, `psd` (one-sided,
/// the series' unit²/Hz) and `asd`. The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (y, sample_rate_hz, segment_s))]
fn psd_arrays<'py>(
    py: Python<'py>,
    y: numpy::PyReadonlyArray1<'py, f64>,
    sample_rate_hz: f64,
    segment_s: Option<f64>,
) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
    use numpy::IntoPyArray;
    let y = y.as_slice().map_err(err)?;
    let (f, p) = py
        .allow_threads(|| {
            check_fs(sample_rate_hz)?;
            let seg = match segment_s {
                Some(s) if !(s.is_finite() && s > 0.0) => {
                    return Err(gfins::Error::invalid(
                        "segment_s",
                        format!("must be finite and > 0 s, got {s}"),
                    ))
                }
                Some(s) => (s * sample_rate_hz).round() as usize,
                None => y.len(),
            };
            // The library's segment is in samples; the keyword is in seconds.
            gfins::psd::welch(y, sample_rate_hz, seg).map_err(|e| match e {
                gfins::Error::InvalidParameter { field, message } if field == "segment_len" => {
                    gfins::Error::invalid(
                        "segment_s",
                        format!(
                            "{message} samples ({} s at {sample_rate_hz} Hz)",
                            seg as f64 / sample_rate_hz
                        ),
                    )
                }
                other => other,
            })
        })
        .map_err(err)?;
    let out = pyo3::types::PyDict::new(py);
    let asd: Vec<f64> = p.iter().map(|v| v.sqrt()).collect();
    out.set_item("frequency_hz", f.into_pyarray(py))?;
    out.set_item("psd", p.into_pyarray(py))?;
    out.set_item("asd", asd.into_pyarray(py))?;
    Ok(out)
}

/// The LPSD of a series (`gfins psd --log-frequency`, Tröbs & Heinzel 2006): about `points`
/// log-spaced frequencies, `window` hann or kaiser (`psll_db`), `averages` desired per
/// frequency, `overlap` (default the window's). Returns `frequency_hz`, `psd`, `asd`,
/// `psd_std` (NaN where one segment is averaged), `resolution_hz`, `segment_len`,
/// `averages`, `enbw_hz` and `overlap`. The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (y, sample_rate_hz, points, window, psll_db, averages, overlap))]
#[allow(clippy::too_many_arguments)]
fn lpsd_arrays<'py>(
    py: Python<'py>,
    y: numpy::PyReadonlyArray1<'py, f64>,
    sample_rate_hz: f64,
    points: usize,
    window: &str,
    psll_db: f64,
    averages: usize,
    overlap: Option<f64>,
) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
    use gfins::psd::lpsd::{lpsd, LpsdSettings, LpsdWindow};
    use numpy::IntoPyArray;
    let y = y.as_slice().map_err(err)?;
    let window = match window {
        "hann" => LpsdWindow::Hann,
        "kaiser" => LpsdWindow::Kaiser { psll_db },
        w => {
            return Err(err(format!(
                "invalid window: `{w}`: expected hann or kaiser"
            )))
        }
    };
    let settings = LpsdSettings {
        frequencies: points,
        averages,
        min_bins: 1.0,
        window,
        overlap,
    };
    let est = py
        .allow_threads(|| {
            check_fs(sample_rate_hz)?;
            lpsd(y, sample_rate_hz, &settings)
        })
        // The library names its settings' fields; the Python keyword for `frequencies` is
        // `points`.
        .map_err(|e| err(e.to_string().replace("frequencies:", "points:")))?;
    let out = pyo3::types::PyDict::new(py);
    let asd: Vec<f64> = est.psd.iter().map(|v| v.sqrt()).collect();
    let std: Vec<f64> = est.psd_std.iter().map(|v| v.unwrap_or(f64::NAN)).collect();
    let as_f64 = |v: &[usize]| -> Vec<f64> { v.iter().map(|&x| x as f64).collect() };
    out.set_item("segment_len", as_f64(&est.segment_len).into_pyarray(py))?;
    out.set_item("averages", as_f64(&est.averages).into_pyarray(py))?;
    out.set_item("frequency_hz", est.frequency_hz.into_pyarray(py))?;
    out.set_item("psd", est.psd.into_pyarray(py))?;
    out.set_item("asd", asd.into_pyarray(py))?;
    out.set_item("psd_std", std.into_pyarray(py))?;
    out.set_item("resolution_hz", est.resolution_hz.into_pyarray(py))?;
    out.set_item("enbw_hz", est.enbw_hz.into_pyarray(py))?;
    out.set_item("overlap", est.overlap)?;
    Ok(out)
}

/// The IEEE 952 fit (`gfins fit`) of a rate series `y` at `sample_rate_hz` (a parametric
/// bootstrap of `bootstrap` replicas seeded `seed` for the uncertainties), or of an Allan
/// deviation table `tau_s`, `adev` (optionally `edf`). Returns `(fit JSON, model TOML)`: the
/// fit as `gfins fit --format json` writes its `fit`, and the model file `gfins fit -o`
/// writes. The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (y, sample_rate_hz, tau_s, adev, edf, terms, bootstrap, seed))]
#[allow(clippy::too_many_arguments)]
fn fit_json(
    py: Python<'_>,
    y: Option<numpy::PyReadonlyArray1<'_, f64>>,
    sample_rate_hz: Option<f64>,
    tau_s: Option<Vec<f64>>,
    adev: Option<Vec<f64>>,
    edf: Option<Vec<f64>>,
    terms: Vec<String>,
    bootstrap: usize,
    seed: u64,
) -> PyResult<(String, String)> {
    use gfins::allan::fit::{fit_ieee952, fit_series, FitTerm};
    let terms = terms
        .iter()
        .map(|t| FitTerm::parse(t.trim()))
        .collect::<gfins::Result<Vec<_>>>()
        .map_err(err)?;
    let y = match &y {
        Some(a) => Some(a.as_slice().map_err(err)?),
        None => None,
    };
    py.allow_threads(|| {
        if let Some(fs) = sample_rate_hz {
            check_fs(fs)?;
        }
        let (fit, record, what) = match (y, &tau_s, &adev) {
            (Some(y), None, None) => {
                let fs = sample_rate_hz.ok_or_else(|| {
                    gfins::Error::invalid("sample_rate_hz", "a series needs its sample rate, Hz")
                })?;
                let fit = fit_series(y, fs, &terms, bootstrap, seed)?;
                (fit, Record::new(fs, y.len() as f64 / fs).ok(), "a series")
            }
            (None, Some(t), Some(a)) => (
                fit_ieee952(t, a, edf.as_deref(), &terms)?,
                None,
                "an Allan-deviation table",
            ),
            _ => {
                return Err(gfins::Error::invalid(
                    "y",
                    "give a series `y` (with `sample_rate_hz`) or an Allan-deviation table \
                     (`tau_s` and `adev`), not both",
                ))
            }
        };
        let provenance = format!(
            "Fitted by gfins.fit to the overlapping Allan deviation of {what} ({} weights, {} \
             uncertainties); coefficients and 1-sigma uncertainties are in the comments above.",
            fit.weighting, fit.uncertainty
        );
        let toml = fit.model_toml("IEEE 952 fit", &provenance, sample_rate_hz, record)?;
        let json =
            serde_json::to_string(&fit).map_err(|e| gfins::Error::invalid("fit", e.to_string()))?;
        Ok((json, toml))
    })
    // The library's `replicas` is the keyword `bootstrap`.
    .map_err(|e| {
        err(e
            .to_string()
            .replace("invalid replicas:", "invalid bootstrap:"))
    })
}

/// A model's PSD as predict sees it on a record (`sample_rate_hz`, `duration_s`; each term
/// band-limited to it): the total and each component's, at the frequencies `f_hz`.
#[pyfunction]
#[pyo3(signature = (model, is_text, dir, f_hz, sample_rate_hz, duration_s))]
#[allow(clippy::too_many_arguments)]
fn model_psd<'py>(
    py: Python<'py>,
    model: String,
    is_text: Option<String>,
    dir: Option<String>,
    f_hz: numpy::PyReadonlyArray1<'py, f64>,
    sample_rate_hz: f64,
    duration_s: f64,
) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
    use gfins::psd::Psd;
    use numpy::IntoPyArray;
    let f = f_hz.as_slice().map_err(err)?;
    if let Some(bad) = f.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
        return Err(err(format!(
            "invalid f_hz: every frequency must be finite and >= 0 Hz, got {bad}"
        )));
    }
    let m = model_of(&model, is_text.as_deref(), dir.as_deref()).map_err(err)?;
    let band = m
        .band_limited(&Record::new(sample_rate_hz, duration_s).map_err(err)?)
        .map_err(err)?;
    let total: Vec<f64> = f.iter().map(|&x| band.psd(x)).collect();
    let out = pyo3::types::PyDict::new(py);
    out.set_item("psd", total.into_pyarray(py))?;
    let comps = pyo3::types::PyDict::new(py);
    for name in band.components() {
        let v: Vec<f64> = f.iter().map(|&x| band.component_psd(&name, x)).collect();
        comps.set_item(name, v.into_pyarray(py))?;
    }
    out.set_item("components", comps)?;
    Ok(out)
}

/// `tolerance` (`gfins tolerance --format json`'s keys): the systematic errors of the mounting
/// tolerances (misalignment, misplacement, scale factor; `draws` seeded draws) against the
/// noise, at rest on Earth or under a motion. The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (inputs, misalignment_rad, misplacement_m, scale_factor_ppm, draws, seed))]
fn tolerance(
    py: Python<'_>,
    inputs: Inputs,
    misalignment_rad: f64,
    misplacement_m: f64,
    scale_factor_ppm: f64,
    draws: usize,
    seed: u64,
) -> PyResult<PyObject> {
    let report = py
        .allow_threads(|| {
            let (array, models, record) = inputs.design()?;
            let mut s = gfins::tolerance::ToleranceSettings::in_scenario(
                inputs.settings(record)?,
                gfins::tolerance::Tolerances {
                    misalignment_rad,
                    misplacement_m,
                    scale_factor_ppm,
                },
            );
            s.draws = draws;
            s.seed = seed;
            let mut report = gfins::tolerance::tolerance(&models, &array, &s)?;
            report.inputs.model_file = inputs.model_file();
            report.inputs.array_file = inputs.array_file();
            report.inputs.motion_file = inputs.motion_file();
            Ok::<_, gfins::Error>(report)
        })
        .map_err(err)?;
    report_out(py, &report)
}

/// The engine prepared once for a model (and the models an array's sensors name), a record,
/// the leakage treatment, τ, a motion and navigation (`gfins::Predictor`); `summary` and
/// `budget` then answer designs over it (the array's size and estimator, the noise scale)
/// without preparing again.
#[pyclass(name = "Predictor", module = "gfins._gfins", frozen)]
struct PyPredictor {
    engine: gfins::Predictor,
    /// The array the engine was prepared for (at its written size) and each sensor's model.
    array: ArraySpec,
    sensor_models: Vec<usize>,
    model_file: Option<String>,
    array_file: Option<String>,
}

#[pymethods]
impl PyPredictor {
    /// The design's size, estimator and noise scale in `inputs` are ignored: each call gives
    /// its own.
    #[new]
    #[pyo3(signature = (inputs))]
    fn new(py: Python<'_>, inputs: Inputs) -> PyResult<Self> {
        py.allow_threads(|| -> gfins::Result<Self> {
            let given = inputs.design_spec()?;
            let spec = match given.array_spec()? {
                Some(s) => s,
                None => load_array_spec(Path::new("cube"))?,
            };
            let model = given.model()?;
            let models = spec.sensor_models(&model, 1.0)?;
            let settings = inputs.scenario_spec()?.scenario(&model)?;
            let engine = gfins::Predictor::with_models(&models.models, &settings)?;
            Ok(PyPredictor {
                engine,
                array: spec,
                sensor_models: models.of_sensor,
                model_file: inputs.model_file(),
                array_file: inputs.array_file(),
            })
        })
        .map_err(err)
    }

    /// The numbers a trade study tabulates for one design, as a tuple in the order of
    /// `gfins.Summary`'s fields: numpy arrays (per axis in rows; NaN where a bound is not
    /// reached), the feedback index, the domain on Earth (None without gravity), the warnings,
    /// the dominant contributors per axis and τ.
    #[pyo3(signature = (half_size_m, estimator, noise_scale))]
    fn summary<'py>(
        &self,
        py: Python<'py>,
        half_size_m: Option<f64>,
        estimator: Option<String>,
        noise_scale: f64,
    ) -> PyResult<Bound<'py, pyo3::types::PyTuple>> {
        use numpy::{IntoPyArray, PyArrayMethods};
        let s = py
            .allow_threads(|| {
                self.engine.summary_of(&self.design(
                    half_size_m,
                    estimator.as_deref(),
                    noise_scale,
                )?)
            })
            .map_err(err)?;
        let n = s.tau_s.len();
        let rows = |v: gfins::Axes<Vec<f64>>| -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
            let mut flat = v.x;
            flat.extend(v.y);
            flat.extend(v.z);
            flat.into_pyarray(py).reshape([3, n]).map_err(err)
        };
        let opt = |v: &gfins::Axes<Option<f64>>| {
            [0, 1, 2]
                .map(|a| v.get(a).unwrap_or(f64::NAN))
                .to_vec()
                .into_pyarray(py)
        };
        let domain = s.linear_analysis_valid_until_s.as_ref().map(opt);
        let items: Vec<Bound<'py, PyAny>> = vec![
            s.tau_s.into_pyarray(py).into_any(),
            rows(s.linear_acceleration_adev)?.into_any(),
            rows(s.angular_velocity_adev)?.into_any(),
            opt(&s.position_error_p95_reaches_1m_s).into_any(),
            opt(&s.orientation_error_p95_reaches_2pi_s).into_any(),
            opt(&s.leakage_crossover_hz).into_any(),
            s.feedback_index.into_pyobject(py)?.into_any(),
            domain.into_pyobject(py)?.into_any(),
            s.warnings.into_pyobject(py)?.into_any(),
            [
                s.linear_acceleration_dominant.x,
                s.linear_acceleration_dominant.y,
                s.linear_acceleration_dominant.z,
            ]
            .into_pyobject(py)?
            .into_any(),
            [
                s.angular_velocity_dominant.x,
                s.angular_velocity_dominant.y,
                s.angular_velocity_dominant.z,
            ]
            .into_pyobject(py)?
            .into_any(),
        ];
        pyo3::types::PyTuple::new(py, items)
    }

    /// Seconds for `n` summaries of one design in Rust, the same calls as `summary` without
    /// Python: the yardstick of the binding's own cost (`python/examples/overhead.py`).
    #[pyo3(signature = (half_size_m, estimator, noise_scale, n))]
    fn _rust_summary_loop_s(
        &self,
        py: Python<'_>,
        half_size_m: Option<f64>,
        estimator: Option<String>,
        noise_scale: f64,
        n: usize,
    ) -> PyResult<f64> {
        py.allow_threads(|| -> gfins::Result<f64> {
            let t = std::time::Instant::now();
            for _ in 0..n {
                let d = self.design(half_size_m, estimator.as_deref(), noise_scale)?;
                std::hint::black_box(self.engine.summary_of(&d)?);
            }
            Ok(t.elapsed().as_secs_f64())
        })
        .map_err(err)
    }

    /// One design's full budget, as `predict` returns it (`frequency_points` as there).
    #[pyo3(signature = (half_size_m, estimator, noise_scale, frequency_points))]
    fn budget(
        &self,
        py: Python<'_>,
        half_size_m: Option<f64>,
        estimator: Option<String>,
        noise_scale: f64,
        frequency_points: String,
    ) -> PyResult<(PyObject, PyBudget)> {
        let b = py
            .allow_threads(|| -> gfins::Result<gfins::NoiseBudget> {
                let points: FrequencyPoints = frequency_points
                    .parse()
                    .map_err(|m: String| gfins::Error::invalid("frequency_points", m))?;
                let settings = self.engine.settings();
                check_output_size(
                    &settings.record,
                    points,
                    gfins::output::Format::Json,
                    settings.motion.is_some(),
                    gfins::propagation::sources::contributions_bound(
                        self.engine.models(),
                        &settings.record,
                    )?,
                )?;
                let mut b = self.engine.budget_with_options(
                    &self.design(half_size_m, estimator.as_deref(), noise_scale)?,
                    with_bands(points),
                )?;
                b.inputs.model_file.clone_from(&self.model_file);
                b.inputs.array_file.clone_from(&self.array_file);
                Ok(b)
            })
            .map_err(err)?;
        budget_out(py, b)
    }
}

impl PyPredictor {
    /// The design at `half_size_m` (the array's written size when None) with `estimator`.
    fn design(
        &self,
        half_size_m: Option<f64>,
        estimator: Option<&str>,
        noise_scale: f64,
    ) -> gfins::Result<gfins::propagation::Design> {
        let estimator = estimator.map(str::parse::<EstimatorKind>).transpose()?;
        let array = gfins::spec::sized_array(Some(&self.array), half_size_m, estimator)?;
        Ok(gfins::propagation::Design::new(array)
            .with_sensor_models(self.sensor_models.clone())
            .with_noise_scale(noise_scale))
    }
}

/// A model as JSON (its terms, as gfins reads them), from a name, a path or TOML text.
#[pyfunction]
#[pyo3(signature = (model, is_text, dir))]
fn model_json(model: String, is_text: Option<String>, dir: Option<String>) -> PyResult<String> {
    let m = model_of(&model, is_text.as_deref(), dir.as_deref()).map_err(err)?;
    serde_json::to_string(&m).map_err(err)
}

/// An array's name and sensor count, from a bundled name, a path or TOML text (`text` its name
/// in messages): the array checked as the calls will read it.
#[pyfunction]
#[pyo3(signature = (array, text, dir))]
fn array_info(
    array: String,
    text: Option<String>,
    dir: Option<String>,
) -> PyResult<(String, usize)> {
    let spec = match text {
        None => load_array_spec(Path::new(&array)),
        Some(label) => gfins::input::parse_array_spec(&array, &label).map(|mut s| {
            s.dir = dir.map(PathBuf::from);
            s
        }),
    }
    .map_err(err)?;
    Ok((spec.array.name().to_string(), spec.array.sensors().len()))
}

/// A TOML motion's name, from TOML text (`text` its name in messages): checked as the calls
/// will read it.
#[pyfunction]
#[pyo3(signature = (motion, text))]
fn motion_name(motion: String, text: String) -> PyResult<String> {
    Ok(gfins::input::parse_motion(&motion, &text)
        .map_err(err)?
        .name)
}

#[pymodule]
fn _gfins(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(predict, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(_rust_predict_loop_s, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_json, m)?)?;
    m.add_function(wrap_pyfunction!(model_json, m)?)?;
    m.add_function(wrap_pyfunction!(adev_arrays, m)?)?;
    m.add_function(wrap_pyfunction!(psd_arrays, m)?)?;
    m.add_function(wrap_pyfunction!(lpsd_arrays, m)?)?;
    m.add_function(wrap_pyfunction!(fit_json, m)?)?;
    m.add_function(wrap_pyfunction!(model_psd, m)?)?;
    m.add_function(wrap_pyfunction!(tolerance, m)?)?;
    m.add_function(wrap_pyfunction!(array_info, m)?)?;
    m.add_function(wrap_pyfunction!(motion_name, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_axes, m)?)?;
    m.add_function(wrap_pyfunction!(toml_document, m)?)?;
    m.add_class::<PyPredictor>()?;
    m.add_class::<PyBudget>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // The bundled model names: a name among them always means the bundled file.
    let names: Vec<&str> = gfins::input::bundled_models()
        .iter()
        .map(|b| b.name)
        .collect();
    m.add("bundled_models", names)?;
    let names: Vec<&str> = gfins::input::bundled_arrays()
        .iter()
        .map(|b| b.name)
        .collect();
    m.add("bundled_arrays", names)?;
    Ok(())
}
