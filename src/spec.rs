//! Designs and scenarios from files and options: the one path by which `gfins predict`,
//! `simulate`, `check`, `tolerance`, `plot predict`, `gfins sweep`, `gfins serve` and the Python
//! package turn what they were given — a bundled name, a path, uploaded TOML text, a sampled
//! angular velocity, numbers that may be absent — into the library's inputs: a
//! [`ResolvedDesign`] (the scaled model, the sized array with its estimator, each sensor's
//! model) and a [`Scenario`].
//!
//! Every default and every rule is here once:
//!
//! * the record defaults to the model's `[record]` table, field by field;
//! * the noise scale multiplies the amplitude (ASD) of every sensor's model, the ones an array
//!   file names included;
//! * a size applies to the cube, or to an array file that states the `half_size_m` its
//!   positions are written for;
//! * the Schuler loop (and the vertical channel's 2g/R) exists only with gravity, so `schuler`
//!   is read only when `gravity_m_s2` is given;
//! * a motion is TOML sinusoids, or a CSV angular velocity sampled at the record's rate, or
//!   such a sampled angular velocity given as numbers; `motion_scale` multiplies it;
//! * the averaging times are checked by the engine against the record (1/fs ≤ τ ≤ T/2,
//!   [`Record::check_tau`]).
//!
//! Errors name the library's parameters (`invalid sample_rate_hz: ...`, `` `duration_s` `` in
//! the text); the command line maps them to its flags.
//!
//! ```
//! use gfins::spec::{DesignSpec, Input, ScenarioSpec};
//! let design = DesignSpec::new(Input::Path("lf".into())).resolve()?;
//! let scenario = ScenarioSpec { duration_s: Some(600.0), ..Default::default() }
//!     .scenario(&design.model)?;
//! assert_eq!(scenario.record.duration_s(), 600.0);
//! let budget = design.sensor_models.predict(&design.array, &scenario)?;
//! assert!(budget.linear_acceleration_adev.x[0] > 0.0);
//! # Ok::<(), gfins::Error>(())
//! ```

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::geometry::{EstimatorKind, SensorArray};
use crate::input::{load_array_spec, load_model, load_motion_at, parse_array_spec, parse_model};
use crate::input::{parse_motion, sampled_motion, ArraySpec};
use crate::motion::Motion;
use crate::navigation::Navigation;
use crate::propagation::sources::SensorModels;
use crate::propagation::{LeakageModel, Scenario};
use crate::psd::AccelerometerModel;
use crate::record::Record;

/// Where an input comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum Input<T> {
    /// A bundled name (`lf`, `tetra12`) or a file path (`./lf.toml`).
    Path(PathBuf),
    /// TOML text. `label` names it in messages: the file it was read from, or a name in
    /// angle brackets (`<model>`) for text of no file. Files it names are relative to `dir`
    /// (None: the current directory).
    Text {
        /// The TOML.
        text: String,
        /// Its name in messages.
        label: String,
        /// The directory the files it names are relative to.
        dir: Option<PathBuf>,
    },
    /// Already read (a sweep reads each distinct file once).
    Value(T),
}

impl<T> Input<T> {
    /// The path, for an input read from one.
    pub fn path(&self) -> Option<&Path> {
        match self {
            Input::Path(p) => Some(p),
            _ => None,
        }
    }

    /// The file this input came from, as an output echoes it: the path given, or the file its
    /// text was read from; None for text of no file (a label in angle brackets) and for a
    /// value.
    pub fn file_name(&self) -> Option<String> {
        match self {
            Input::Path(p) => Some(p.display().to_string()),
            Input::Text { label, .. } if !label.starts_with('<') => Some(label.clone()),
            _ => None,
        }
    }
}

impl Input<AccelerometerModel> {
    /// The model.
    ///
    /// # Errors
    /// Those of reading and parsing it ([`load_model`], [`parse_model`]).
    pub fn read(&self) -> Result<AccelerometerModel> {
        match self {
            Input::Path(p) => load_model(p),
            Input::Text { text, label, dir } => parse_model(text, label, dir.as_deref()),
            Input::Value(m) => Ok(m.clone()),
        }
    }
}

impl Input<ArraySpec> {
    /// The array file's description.
    ///
    /// # Errors
    /// Those of reading and parsing it ([`load_array_spec`], [`parse_array_spec`]).
    pub fn read(&self) -> Result<ArraySpec> {
        match self {
            Input::Path(p) => load_array_spec(p),
            Input::Text { text, label, dir } => {
                let mut spec = parse_array_spec(text, label)?;
                spec.dir.clone_from(dir);
                Ok(spec)
            }
            Input::Value(s) => Ok(s.clone()),
        }
    }
}

impl Input<Motion> {
    /// The motion on a record sampled at `sample_rate_hz` (a CSV angular velocity is read at
    /// that rate).
    ///
    /// # Errors
    /// Those of reading and parsing it ([`load_motion_at`], [`parse_motion`]).
    pub fn read_at(&self, sample_rate_hz: f64) -> Result<Motion> {
        match self {
            Input::Path(p) => load_motion_at(p, sample_rate_hz),
            Input::Text { text, label, .. } => parse_motion(text, label),
            Input::Value(m) => Ok(m.clone()),
        }
    }
}

/// A design as given: the model of the sensors, the array (its file, or the paper's cube),
/// its size and estimator, and the noise scale.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignSpec {
    /// The accelerometer model (the model of every sensor an array file does not give one).
    pub model: Input<AccelerometerModel>,
    /// The array; None: the paper's cube.
    pub array: Option<Input<ArraySpec>>,
    /// The array's half size, m; None: the file's (the cube's 0.25 m).
    pub half_size_m: Option<f64>,
    /// The estimator; None: the array file's, else integrating.
    pub estimator: Option<EstimatorKind>,
    /// The factor on every sensor's noise amplitude (ASD).
    pub noise_scale: f64,
}

/// A design read and checked: what the engine, the simulator and the tolerance analysis take.
#[derive(Debug, Clone)]
pub struct ResolvedDesign {
    /// The design's model, scaled by the noise scale.
    pub model: AccelerometerModel,
    /// The array at its size, with its estimator.
    pub array: SensorArray,
    /// Each sensor's model (scaled); `models[0]` is `model`.
    pub sensor_models: SensorModels,
}

impl DesignSpec {
    /// `model` on the paper's cube, noise scale 1.
    pub fn new(model: Input<AccelerometerModel>) -> Self {
        DesignSpec {
            model,
            array: None,
            half_size_m: None,
            estimator: None,
            noise_scale: 1.0,
        }
    }

    /// The model as given (not yet scaled).
    ///
    /// # Errors
    /// Those of [`Input::read`].
    pub fn model(&self) -> Result<AccelerometerModel> {
        self.model.read()
    }

    /// The array file's description; None for the cube.
    ///
    /// # Errors
    /// Those of [`Input::read`].
    pub fn array_spec(&self) -> Result<Option<ArraySpec>> {
        self.array
            .as_ref()
            .map(Input::<ArraySpec>::read)
            .transpose()
    }

    /// The model, the array and each sensor's model, read and checked.
    ///
    /// # Errors
    /// Those of [`Self::model`], [`Self::array_spec`] and [`Self::resolve_with`].
    pub fn resolve(&self) -> Result<ResolvedDesign> {
        self.resolve_with(&self.model()?, self.array_spec()?.as_ref())
    }

    /// [`Self::resolve`] with the model (unscaled) and the array file already read — the
    /// charts draw each of several models on each of several arrays.
    ///
    /// # Errors
    /// An invalid `noise_scale` or `half_size_m`; a size for an array file that states none;
    /// the errors of the models an array file names.
    pub fn resolve_with(
        &self,
        model: &AccelerometerModel,
        array_spec: Option<&ArraySpec>,
    ) -> Result<ResolvedDesign> {
        let model = model.clone().scaled(self.noise_scale)?;
        let array = sized_array(array_spec, self.half_size_m, self.estimator)?;
        let sensor_models = match array_spec {
            None => SensorModels::uniform(&model, array.sensors().len()),
            Some(spec) => spec.sensor_models(&model, self.noise_scale)?,
        };
        Ok(ResolvedDesign {
            model,
            array,
            sensor_models,
        })
    }

    /// The files the design reads (for refusing an output that would overwrite one).
    pub fn files(&self) -> Vec<&Path> {
        let mut v: Vec<&Path> = self.model.path().into_iter().collect();
        v.extend(self.array.as_ref().and_then(Input::path));
        v
    }
}

/// The leakage treatment named `name` (`finite-record` or `stationary`), as the sweep file
/// and the Python package give it.
///
/// # Errors
/// [`Error::InvalidParameter`] naming `leakage` for another name.
pub fn leakage_named(name: &str) -> Result<LeakageModel> {
    name.parse().map_err(|_| {
        Error::invalid(
            "leakage",
            format!("{name:?}: use \"finite-record\" or \"stationary\""),
        )
    })
}

/// The array of a design: the array file's (None: the paper's cube) at `half_size_m` (None:
/// as written; the cube's 0.25 m), with `estimator` (None: the file's, else integrating). A
/// sweep and a prepared Python `Predictor` size each design's array by it.
///
/// # Errors
/// An invalid `half_size_m`, or one for an array file that states no size.
pub fn sized_array(
    array_spec: Option<&ArraySpec>,
    half_size_m: Option<f64>,
    estimator: Option<EstimatorKind>,
) -> Result<SensorArray> {
    let array = match array_spec {
        None => SensorArray::cube(half_size_m.unwrap_or(0.25))?,
        Some(spec) => spec.at_size(half_size_m)?,
    };
    Ok(match estimator {
        Some(e) => array.with_estimator(e),
        None => array,
    })
}

/// Where a motion comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum MotionInput {
    /// A TOML file of sinusoids or a CSV angular velocity at the record's rate, TOML text, or
    /// a motion already read.
    Input(Input<Motion>),
    /// An angular velocity sampled at the record's rate from rest (rad/s per axis); `label`
    /// names it in messages.
    Sampled {
        /// Its name in messages.
        label: String,
        /// `[ω_x, ω_y, ω_z]` per sample, rad/s.
        omega_rad_s: Vec<[f64; 3]>,
    },
}

/// A scenario as given: the record (each field defaulting to the model's `[record]`), the
/// leakage treatment, the averaging times, the motion, and navigation on Earth.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioSpec {
    /// Sample rate, Hz; None: the model's.
    pub sample_rate_hz: Option<f64>,
    /// Record length, s; None: the model's.
    pub duration_s: Option<f64>,
    /// Leakage treatment (default finite-record).
    pub leakage: LeakageModel,
    /// Averaging times, s; None: [`Record::default_taus`].
    pub tau_s: Option<Vec<f64>>,
    /// The true motion; None: at rest.
    pub motion: Option<MotionInput>,
    /// The factor on the motion; None: 1.
    pub motion_scale: Option<f64>,
    /// Gravity, m/s²; None: none (the paper's case).
    pub gravity_m_s2: Option<f64>,
    /// With gravity, the Schuler loop and the vertical channel's 2g/R (default true); false:
    /// flat Earth. Read only with gravity.
    pub schuler: bool,
    /// Standard deviation of the initial angular-velocity error per axis, rad/s.
    pub initial_angular_velocity_error_rad_s: f64,
    /// Standard deviation of the initial tilt error about x and y, rad.
    pub initial_tilt_error_rad: f64,
}

impl Default for ScenarioSpec {
    /// The model's record, finite-record leakage, default τ, at rest, no gravity (Schuler
    /// loop on when gravity is given), exact initial conditions.
    fn default() -> Self {
        ScenarioSpec {
            sample_rate_hz: None,
            duration_s: None,
            leakage: LeakageModel::default(),
            tau_s: None,
            motion: None,
            motion_scale: None,
            gravity_m_s2: None,
            schuler: true,
            initial_angular_velocity_error_rad_s: 0.0,
            initial_tilt_error_rad: 0.0,
        }
    }
}

impl ScenarioSpec {
    /// The record: `sample_rate_hz` and `duration_s`, each defaulting to `model`'s
    /// `[record]`.
    ///
    /// # Errors
    /// A field that is absent with a model without a `[record]`; those of [`Record::new`].
    pub fn record(&self, model: &AccelerometerModel) -> Result<Record> {
        let default = model.record();
        let fs = self
            .sample_rate_hz
            .or(default.map(|r| r.sample_rate_hz()))
            .ok_or_else(|| {
                Error::invalid(
                    "sample_rate_hz",
                    "no sample rate: give `sample_rate_hz`, or a model with a [record] table",
                )
            })?;
        let t = self
            .duration_s
            .or(default.map(|r| r.duration_s()))
            .ok_or_else(|| {
                Error::invalid(
                    "duration_s",
                    "no record length: give `duration_s`, or a model with a [record] table",
                )
            })?;
        Record::new(fs, t)
    }

    /// Gravity, the Schuler loop (only with gravity) and the initial errors, checked.
    ///
    /// # Errors
    /// Those of [`Navigation::validate`].
    pub fn navigation(&self) -> Result<Navigation> {
        let nav = Navigation {
            gravity_m_s2: self.gravity_m_s2,
            schuler: self.gravity_m_s2.is_some() && self.schuler,
            initial_angular_velocity_error_rad_s: self.initial_angular_velocity_error_rad_s,
            initial_tilt_error_rad: self.initial_tilt_error_rad,
        };
        nav.validate()?;
        Ok(nav)
    }

    /// The motion on `record` (a CSV or sampled angular velocity at its rate), scaled; None
    /// at rest.
    ///
    /// # Errors
    /// Those of reading and parsing it; an invalid `motion_scale`, or one without a motion.
    pub fn motion(&self, record: &Record) -> Result<Option<Motion>> {
        let fs = record.sample_rate_hz();
        let motion = match &self.motion {
            None if self.motion_scale.is_some() => {
                return Err(Error::invalid(
                    "motion_scale",
                    "scales a motion, and the scenario has none: give `motion`",
                ))
            }
            None => return Ok(None),
            Some(MotionInput::Input(i)) => i.read_at(fs)?,
            Some(MotionInput::Sampled { label, omega_rad_s }) => {
                sampled_motion(label, fs, omega_rad_s.clone())?
            }
        };
        Ok(Some(match self.motion_scale {
            None => motion,
            Some(k) => motion.scaled(k)?,
        }))
    }

    /// The scenario for a design of `model` (the record defaulting to its `[record]`).
    ///
    /// # Errors
    /// Those of [`Self::record`] and [`Self::scenario_on`].
    pub fn scenario(&self, model: &AccelerometerModel) -> Result<Scenario> {
        self.scenario_on(self.record(model)?)
    }

    /// The scenario on `record`.
    ///
    /// # Errors
    /// Those of [`Self::motion`] and [`Self::navigation`].
    pub fn scenario_on(&self, record: Record) -> Result<Scenario> {
        Ok(Scenario {
            record,
            leakage: self.leakage,
            tau_s: self.tau_s.clone(),
            motion: self.motion(&record)?,
            navigation: self.navigation()?,
        })
    }

    /// The file the motion was read from (as outputs echo it); None at rest, for text of no
    /// file and for a sampled angular velocity.
    pub fn motion_file(&self) -> Option<String> {
        match &self.motion {
            Some(MotionInput::Input(i)) => i.file_name(),
            _ => None,
        }
    }

    /// The files the scenario reads.
    pub fn files(&self) -> Vec<&Path> {
        match &self.motion {
            Some(MotionInput::Input(i)) => i.path().into_iter().collect(),
            _ => Vec::new(),
        }
    }
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact defaults and factors
mod tests {
    use super::*;

    fn lf() -> DesignSpec {
        DesignSpec::new(Input::Path("lf".into()))
    }

    #[test]
    fn the_record_defaults_field_by_field_to_the_models() {
        let model = lf().model().unwrap();
        let own = model.record().unwrap();
        let s = ScenarioSpec {
            duration_s: Some(123.0),
            ..Default::default()
        };
        let r = s.record(&model).unwrap();
        assert_eq!(r.sample_rate_hz(), own.sample_rate_hz());
        assert_eq!(r.duration_s(), 123.0);
        let bare = AccelerometerModel::white(1e-6).unwrap();
        let e = ScenarioSpec::default()
            .record(&bare)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("invalid sample_rate_hz: no sample rate"),
            "{e}"
        );
        let e = ScenarioSpec {
            sample_rate_hz: Some(10.0),
            ..Default::default()
        }
        .record(&bare)
        .unwrap_err()
        .to_string();
        assert!(e.starts_with("invalid duration_s: no record length"), "{e}");
    }

    #[test]
    fn the_schuler_loop_is_read_only_with_gravity() {
        let flat = ScenarioSpec {
            schuler: true,
            ..Default::default()
        };
        assert_eq!(flat.navigation().unwrap(), Navigation::default());
        let earth = ScenarioSpec {
            gravity_m_s2: Some(crate::navigation::STANDARD_GRAVITY_M_S2),
            ..Default::default()
        };
        assert_eq!(earth.navigation().unwrap(), Navigation::on_earth());
        let no_schuler = ScenarioSpec {
            schuler: false,
            ..earth
        };
        assert!(!no_schuler.navigation().unwrap().schuler_on());
    }

    #[test]
    fn the_noise_scale_multiplies_every_sensors_amplitude() {
        let base = lf().resolve().unwrap();
        let scaled = DesignSpec {
            noise_scale: 3.0,
            ..lf()
        }
        .resolve()
        .unwrap();
        assert_eq!(scaled.model.asd_scale(), 3.0 * base.model.asd_scale());
        assert_eq!(scaled.sensor_models.models, vec![scaled.model.clone()]);
        assert_eq!(scaled.array.sensors().len(), 6);
    }

    #[test]
    fn a_size_rescales_the_cube_and_an_array_that_states_its_own() {
        let small = DesignSpec {
            half_size_m: Some(0.1),
            ..lf()
        }
        .resolve()
        .unwrap();
        let cube = SensorArray::cube(0.1).unwrap();
        assert_eq!(small.array.sensors(), cube.sensors());
        // The cube's sensors, in a file that states no size.
        let text: String = SensorArray::cube(0.25)
            .unwrap()
            .sensors()
            .iter()
            .map(|s| {
                format!(
                    "[[sensor]]\nposition_m = {:?}\naxis = {:?}\n",
                    s.position_m, s.axis
                )
            })
            .collect();
        let e = DesignSpec {
            half_size_m: Some(0.2),
            array: Some(Input::Text {
                text,
                label: "<array>".into(),
                dir: None,
            }),
            ..lf()
        }
        .resolve()
        .unwrap_err()
        .to_string();
        assert!(
            e.starts_with("invalid half_size_m: <array> states no half_size_m"),
            "{e}"
        );
    }

    #[test]
    fn a_motion_scale_without_a_motion_is_refused_and_with_one_scales_it() {
        let r = Record::new(10.0, 100.0).unwrap();
        let e = ScenarioSpec {
            motion_scale: Some(2.0),
            ..Default::default()
        }
        .motion(&r)
        .unwrap_err()
        .to_string();
        assert!(
            e.starts_with("invalid motion_scale: scales a motion"),
            "{e}"
        );
        let text =
            "[[angular_acceleration]]\naxis = \"x\"\namplitude_rad_s2 = 0.5\nfrequency_hz = 0.1\n";
        let given = |k: Option<f64>| ScenarioSpec {
            motion: Some(MotionInput::Input(Input::Text {
                text: text.into(),
                label: "<motion>".into(),
                dir: None,
            })),
            motion_scale: k,
            ..Default::default()
        };
        let one = given(None).motion(&r).unwrap().unwrap();
        let two = given(Some(2.0)).motion(&r).unwrap().unwrap();
        assert_eq!(two, one.scaled(2.0).unwrap());
        assert_ne!(two, one);
    }

    #[test]
    fn an_input_echoes_the_file_it_came_from() {
        assert_eq!(
            Input::<Motion>::Path("m.toml".into())
                .file_name()
                .as_deref(),
            Some("m.toml")
        );
        let t = |label: &str| Input::<Motion>::Text {
            text: String::new(),
            label: label.into(),
            dir: None,
        };
        assert_eq!(t("a/m.toml").file_name().as_deref(), Some("a/m.toml"));
        assert_eq!(t("<motion>").file_name(), None);
    }
}
