"""gfins: noise of gyro-free inertial navigation systems (accelerometer arrays), from Python.

The functions call the Rust library (``gfins._gfins``) and return plain objects whose
attributes are numpy arrays under the same keys as ``gfins predict --format json`` (per-axis
quantities as objects with ``.x``, ``.y``, ``.z``). Errors raise ``ValueError`` with gfins'
one-line messages. Long calls release the GIL; every result and ``Model`` pickles, so a sweep
can be mapped over a cluster (see ``python/examples/dask_sweep.py``).
"""

from __future__ import annotations

import json
import math
import os
from types import SimpleNamespace
from typing import Any, Iterable, List, Mapping, NamedTuple, Optional, Sequence, Union

import numpy as np

from . import _gfins

__all__ = [
    "Adev",
    "Array",
    "Budget",
    "Fit",
    "Lpsd",
    "Model",
    "Motion",
    "Predictor",
    "Psd",
    "Result",
    "Simulation",
    "Summary",
    "SweepTable",
    "adev",
    "fit",
    "lpsd",
    "predict",
    "psd",
    "simulate",
    "sweep",
    "tolerance",
    "__version__",
]
__version__ = _gfins.__version__


class Result(SimpleNamespace):
    """An output: attributes under the JSON keys; lists of numbers are numpy arrays and
    ``{"x", "y", "z"}`` objects are ``Result``s with those attributes."""

    def keys(self):
        return [k for k in vars(self) if not k.startswith("_")]


class Budget(Result):
    """``gfins.predict``'s result (and ``Predictor.budget``'s): the keys of ``gfins predict
    --format json`` as attributes, and the IMU noise files of the estimation stacks."""

    def to_kalibr(self, stack: str = "kalibr", fit: str = "bound", inflate: float = 1.0) -> str:
        """The file ``gfins predict --format STACK`` writes for this budget: Kalibr's
        ``imu.yaml`` (``stack="kalibr"``), VINS-Fusion's IMU block (``"vins"``) or OpenVINS'
        ``imu.yaml`` (``"openvins"``); ``fit`` the rule choosing each sensor's white density
        and random walk (``"bound"``: the smallest pair on or above the predicted deviation at
        every τ; ``"least-squares"``), ``inflate`` a factor (1 to 1e6) on every density."""
        return self._data.imu_yaml(str(stack), str(fit), float(inflate))

    @property
    def _json(self) -> str:
        """The budget as ``gfins predict --format json`` writes it."""
        return self._data.json()

    def to_xarray(self):
        """The budget as an xarray Dataset: per-axis spectra over ``(axis, frequency_hz)``,
        Allan deviations over ``(axis, tau_s)``, bounds over ``(axis, time_s)``, per-axis
        numbers over ``axis``, the contributions over ``contributor`` (NaN where a
        contributor has no such output); units in each variable's ``units``, the inputs as
        attributes. Needs xarray."""
        return _dataset(self, "predict")


class Simulation(Result):
    """``gfins.simulate``'s result: the keys of ``gfins simulate --format json``."""

    def to_xarray(self):
        """The simulation as an xarray Dataset (as ``Budget.to_xarray``). Needs xarray."""
        return _dataset(self, "simulate")


def _budget(out) -> Budget:
    obj, data = out
    b = Budget(**{k: _wrap(x) for k, x in obj.items()})
    b._data = data  # the engine's budget itself, for the exports
    return b


def _wrap(v: Any) -> Any:
    if isinstance(v, dict):
        return Result(**{k: _wrap(x) for k, x in v.items()})
    if isinstance(v, list):
        if v and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
            return np.asarray(v, dtype=float)
        if v and all(isinstance(x, list) for x in v) and all(
            all(isinstance(y, (int, float)) for y in x) for x in v
        ):
            try:
                return np.asarray(v, dtype=float)
            except ValueError:
                pass
        return [_wrap(x) for x in v]
    return v


_BARE_KEY = set("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_-")


def _toml_key(k: Any) -> str:
    """A key as TOML writes it: bare when it can be, else quoted (never raw text, so a key
    cannot start a table of its own)."""
    if not isinstance(k, str):
        raise TypeError(f"a gfins file's keys are strings, got {k!r}")
    return k if k and set(k) <= _BARE_KEY else json.dumps(k)


def _bool(v: Any, name: str) -> bool:
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    raise TypeError(f"invalid {name}: must be True or False, got {v!r}")


def _count(v: Any, name: str) -> int:
    n = _int(v, name)
    if n < 0:
        raise ValueError(f"invalid {name}: must be >= 0, got {n}")
    return n


def _int(v: Any, name: str) -> int:
    if isinstance(v, (bool, np.bool_)):
        raise TypeError(f"invalid {name}: must be an integer, got {v!r}")
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)) and float(v).is_integer():
        return int(v)
    raise TypeError(f"invalid {name}: must be an integer, got {v!r}")


def _schuler(schuler: Any, gravity_m_s2: Any) -> bool:
    on = _bool(schuler, "schuler")
    if not on and gravity_m_s2 is None:
        raise ValueError(
            "invalid schuler: False turns the Schuler loop off, which exists only with "
            "gravity: give gravity_m_s2 (e.g. 9.80665)"
        )
    return on


def _toml_plain(v: Any, name: str) -> Any:
    """A value as the JSON that the one TOML writer (``gfins::toml_text``) takes: keys checked
    to be strings, numpy scalars and arrays as Python's, NaN and infinity refused by name."""
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        x = float(v)
        if not math.isfinite(x):
            raise ValueError(f"invalid {name}: must be finite, got {x}")
        return x
    if isinstance(v, str):
        return v
    if isinstance(v, Mapping):
        out = {}
        for k, x in v.items():
            _toml_key(k)
            out[k] = _toml_plain(x, f"{name}.{k}" if name else k)
        return out
    if isinstance(v, (np.ndarray, Iterable)):
        return [_toml_plain(x, f"{name}[{i}]") for i, x in enumerate(v)]
    raise ValueError(f"cannot write {v!r} in a gfins file")


def _toml_document(tables: Mapping[str, Any]) -> str:
    """A gfins input file's TOML text from its tables (plain keys, ``[tables]``, lists of
    tables as ``[[tables]]``), by the library's writer."""
    return _gfins.toml_document(json.dumps(_toml_plain(tables, "")))


class _FileOrText:
    """A gfins input that is a bundled name, a file (read once, when made: the input is its text
    and its directory, absolute, so later calls, a changed file or a worker in another directory
    see the same) or TOML text. It pickles as its text and where its files are."""

    _placeholder = "<input>"

    def _set_source(self, source, text, dir, bundled) -> None:
        source = os.fspath(source)
        if not text and source not in bundled and os.path.isfile(source):
            path = os.path.abspath(source)
            with open(path, encoding="utf-8-sig") as f:
                source, text = f.read(), path
            dir = os.path.dirname(path)
        self._source = source
        # The name of the text in messages (the file it came from), or False for a name.
        self._text = self._placeholder if text is True else text
        self._dir = None if dir is None else os.path.abspath(os.fspath(dir))

    def _label(self):
        return self._text or None

    def __getstate__(self):
        return {"source": self._source, "text": self._text, "dir": self._dir}

    def __setstate__(self, s):
        self.__init__(s["source"], _text=s["text"], _dir=s["dir"])


class Model(_FileOrText):
    """An accelerometer model: a bundled name (``"lf"``), a TOML file, TOML text, or terms.

    ``Model("lf")`` or ``Model("path/to/model.toml")`` names one; ``Model.from_toml(text)``
    parses text; ``Model.from_terms(name, terms, provenance=..., record=(fs, T))`` builds one
    from term tables as in a model file (``{"kind": "power_law", "asd_at_1hz": 1e-6,
    "exponent": 0.0}``). A model pickles (it is its text and where its files are)."""

    _placeholder = "<model>"

    def __init__(self, source: Union[str, os.PathLike], *, _text: Any = False, _dir=None):
        self._set_source(source, _text, _dir, _gfins.bundled_models)
        info = json.loads(_gfins.model_json(self._source, self._label(), self._dir))
        self.name: str = info["name"]
        self.provenance: str = info["provenance"]
        self.record = info.get("record")

    @classmethod
    def from_toml(cls, text: str, dir: Optional[Union[str, os.PathLike]] = None) -> "Model":
        """A model from TOML text; measured-term files are relative to ``dir``."""
        return cls(text, _text=True, _dir=dir)

    @classmethod
    def from_terms(
        cls,
        name: str,
        terms: Sequence[Mapping[str, Any]],
        provenance: str = "built with gfins.Model.from_terms",
        record: Optional[tuple] = None,
    ) -> "Model":
        """A model from term tables (the keys of a model file's ``[[term]]``)."""
        doc: dict = {"name": name, "provenance": provenance}
        if record is not None:
            fs, t = record
            doc["record"] = {"sample_rate_hz": float(fs), "duration_s": float(t)}
        if terms:
            doc["term"] = [dict(term) for term in terms]
        return cls.from_toml(_toml_document(doc))

    def psd(
        self,
        f_hz: Any,
        sample_rate_hz: Optional[float] = None,
        duration_s: Optional[float] = None,
    ) -> Result:
        """The model's one-sided PSD ((m/s²)²/Hz) at the frequencies ``f_hz`` (Hz, any
        array-like of finite values >= 0) as predict sees it on a record: each term limited
        to its band on ``sample_rate_hz`` and ``duration_s`` (default the model's
        ``[record]``). Returns ``.psd`` (the total, a numpy array shaped as ``f_hz``) and
        ``.components`` (a dict: each noise component's PSD)."""
        record = self.record or {}
        fs = sample_rate_hz if sample_rate_hz is not None else record.get("sample_rate_hz")
        t = duration_s if duration_s is not None else record.get("duration_s")
        if fs is None or t is None:
            raise ValueError(
                "invalid record: the model has no [record]; give sample_rate_hz and duration_s "
                "(a term's band depends on them)"
            )
        f = np.asarray(f_hz, dtype=np.float64)
        out = _gfins.model_psd(*self._args(), np.ascontiguousarray(f.ravel()), float(fs), float(t))
        return Result(
            psd=out["psd"].reshape(f.shape),
            components={k: v.reshape(f.shape) for k, v in out["components"].items()},
        )

    def _args(self):
        return self._source, self._label(), self._dir

    def __repr__(self) -> str:
        return f"gfins.Model({self.name!r})"


class Array(_FileOrText):
    """A sensor array: a bundled name (``"cube"``, ``"tetra12"``, ``"face12"``), an array
    file, TOML text, or positions and axes.

    ``Array("tetra12")`` or ``Array("path/to/array.toml")`` names one (a file is read once,
    here); ``Array.from_toml(text, dir=None)`` parses text (sensor model files relative to
    ``dir``); ``Array.from_arrays(positions_m, axes, ...)`` builds one from two N×3 arrays.
    It is checked when made (a ``ValueError`` with the file's line, or naming the field); it
    pickles. Every ``array=`` keyword takes an ``Array``, a bundled name or a path."""

    _placeholder = "<array>"

    def __init__(self, source: Union[str, os.PathLike], *, _text: Any = False, _dir=None):
        self._set_source(source, _text, _dir, _gfins.bundled_arrays)
        self.name, self.sensors = _gfins.array_info(self._source, self._text or None, self._dir)

    @classmethod
    def from_toml(cls, text: str, dir: Optional[Union[str, os.PathLike]] = None) -> "Array":
        """An array from the TOML of an array file; sensor model files relative to ``dir``."""
        return cls(text, _text=True, _dir=dir)

    @classmethod
    def from_arrays(
        cls,
        positions_m: Any,
        axes: Any,
        name: str = "array",
        half_size_m: Optional[float] = None,
        estimator: Optional[str] = None,
        models: Optional[Sequence[Optional[Union[str, os.PathLike]]]] = None,
    ) -> "Array":
        """An array from each sensor's position (m, from the centre of mass) and sensitive
        axis (normalised on load), both N×3 array-likes (N ≥ 6; 12 for
        ``estimator="tensor"``). ``half_size_m`` is the size the positions are drawn for
        (then ``half_size_m=`` of a call rescales them); ``models`` each sensor's model (a
        bundled name or a model file; None: the call's model)."""
        p = _rows3(positions_m, "positions_m")
        a = _rows3(axes, "axes")
        if len(p) != len(a):
            raise ValueError(
                f"invalid axes: {len(a)} rows for {len(p)} positions_m rows (one per sensor)"
            )
        if models is not None and len(models) != len(p):
            raise ValueError(f"invalid models: {len(models)} entries for {len(p)} sensors")
        doc: dict = {"name": str(name)}
        if half_size_m is not None:
            doc["half_size_m"] = float(half_size_m)
        if estimator is not None:
            doc["estimator"] = str(estimator)
        sensors = []
        for i in range(len(p)):
            row = {"position_m": [float(x) for x in p[i]], "axis": [float(x) for x in a[i]]}
            if models is not None and models[i] is not None:
                m = models[i]
                row["model"] = m._source if isinstance(m, Model) and not m._text else os.fspath(m)
            sensors.append(row)
        if sensors:
            doc["sensor"] = sensors
        return cls.from_toml(_toml_document(doc))

    def __repr__(self) -> str:
        return f"gfins.Array({self.name!r}, {self.sensors} sensors)"


class Motion:
    """A motion of the body: a motion file (TOML sinusoids, or a CSV angular velocity read at
    the record's rate, as the CLI reads one), TOML text, sinusoids, or a sampled angular
    velocity.

    ``Motion("models/motion-paper.toml")``; ``Motion.from_toml(text)``;
    ``Motion.from_sinusoids(angular_acceleration=[{"axis": "x", "amplitude_rad_s2": 1e-3,
    "frequency_hz": 0.01, "phase_rad": 0.5}], linear_acceleration=[{"axis": "z",
    "amplitude_m_s2": 0.1, "frequency_hz": 1.0}])``; ``Motion.from_angular_velocity(omega)``
    with ``omega`` an N×3 array (rad/s) sampled at the record's rate from rest (its first row
    zero), linear between samples. Every ``motion=`` keyword takes a ``Motion`` or a path. It
    pickles."""

    def __init__(self, source: Union[str, os.PathLike], *, _text: Any = False, _omega=None):
        source = os.fspath(source)
        self._omega = None
        if _omega is not None:
            self._omega = _omega
            _text = False
        elif not _text and os.path.isfile(source) and not source.lower().endswith(".csv"):
            path = os.path.abspath(source)
            with open(path, encoding="utf-8-sig") as f:
                source, _text = f.read(), path
        elif not _text:
            source = os.path.abspath(source)
        self._source = source
        self._text = "<motion>" if _text is True else _text
        if self._text:
            self.name = _gfins.motion_name(self._source, self._text)
        else:
            self.name = source

    @classmethod
    def from_toml(cls, text: str) -> "Motion":
        """A motion from the TOML of a motion file."""
        return cls(text, _text=True)

    @classmethod
    def from_sinusoids(
        cls,
        angular_acceleration: Sequence[Mapping[str, Any]] = (),
        linear_acceleration: Sequence[Mapping[str, Any]] = (),
        name: str = "motion",
    ) -> "Motion":
        """A motion from sinusoids: each angular term ``{"axis": "x"|"y"|"z",
        "amplitude_rad_s2", "frequency_hz", "phase_rad" (default 0)}`` (rad/s², Hz, rad), each
        linear term the same with ``"amplitude_m_s2"`` (m/s²) — a motion file's tables."""
        doc: dict = {"name": str(name)}
        for table, terms in (
            ("angular_acceleration", angular_acceleration),
            ("linear_acceleration", linear_acceleration),
        ):
            if terms:
                doc[table] = [dict(term) for term in terms]
        return cls.from_toml(_toml_document(doc))

    @classmethod
    def from_angular_velocity(cls, omega_rad_s: Any, name: str = "<angular velocity>") -> "Motion":
        """A sampled true angular velocity: an N×3 array-like (rad/s; N ≥ 2), row k at
        ``k / sample_rate_hz`` of the record it is used with, from rest (row 0 zero)."""
        w = _rows3(omega_rad_s, "omega_rad_s")
        return cls(str(name), _omega=np.ascontiguousarray(w, dtype=np.float64))

    def _fields(self) -> dict:
        if self._omega is not None:
            return {"motion": self._source, "motion_text": None, "motion_omega_rad_s": self._omega}
        return {"motion": self._source, "motion_text": self._text or None,
                "motion_omega_rad_s": None}

    def __getstate__(self):
        return {"source": self._source, "text": self._text, "omega": self._omega}

    def __setstate__(self, s):
        self.__init__(s["source"], _text=s["text"], _omega=s["omega"])

    def __repr__(self) -> str:
        return f"gfins.Motion({self.name!r})"


def _rows3(v: Any, name: str) -> np.ndarray:
    """An N×3 float64 array, or a TypeError naming ``name``."""
    try:
        a = np.asarray(v, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise TypeError(f"invalid {name}: must be an N×3 array of numbers ({e})") from None
    if a.ndim != 2 or a.shape[1] != 3:
        raise TypeError(f"invalid {name}: must be an N×3 array, got shape {a.shape}")
    bad = np.argwhere(~np.isfinite(a))
    if len(bad):
        raise ValueError(f"invalid {name}: row {bad[0][0]} is not finite: {a[bad[0][0]].tolist()}")
    return a


def _array(array: Any) -> Optional[Array]:
    if array is None or isinstance(array, Array):
        return array
    if isinstance(array, (str, os.PathLike)):
        return Array(array)
    raise TypeError(f"invalid array: a gfins.Array, a bundled name or a path, got {array!r}")


def _motion(motion: Any) -> Optional[Motion]:
    if motion is None or isinstance(motion, Motion):
        return motion
    if isinstance(motion, (str, os.PathLike)):
        return Motion(motion)
    raise TypeError(f"invalid motion: a gfins.Motion or a path, got {motion!r}")


def _opt_float(v: Any, name: str) -> Optional[float]:
    if v is None:
        return None
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise TypeError(f"invalid {name}: must be a number, got {v!r}")
    return float(v)


def _inputs(
    model: Union[str, os.PathLike, Model],
    array: Any = None,
    half_size_m: Optional[float] = None,
    estimator: Optional[str] = None,
    noise_scale: float = 1.0,
    sample_rate_hz: Optional[float] = None,
    duration_s: Optional[float] = None,
    tau_s: Optional[Sequence[float]] = None,
    leakage: str = "finite-record",
    motion: Any = None,
    gravity_m_s2: Optional[float] = None,
    schuler: bool = True,
    initial_angular_velocity_error_rad_s: float = 0.0,
    initial_tilt_error_rad: float = 0.0,
) -> dict:
    """The one description of a design and its scenario that every call hands to Rust."""
    m = _model(model)
    a = _array(array)
    mo = _motion(motion)
    d = {
        "model": m._source,
        "model_text": m._label(),
        "model_dir": m._dir,
        "array": None if a is None else a._source,
        "array_text": None if a is None else a._label(),
        "array_dir": None if a is None else a._dir,
        "half_size_m": _opt_float(half_size_m, "half_size_m"),
        "estimator": None if estimator is None else str(estimator),
        "noise_scale": _opt_float(noise_scale, "noise_scale"),
        "sample_rate_hz": _opt_float(sample_rate_hz, "sample_rate_hz"),
        "duration_s": _opt_float(duration_s, "duration_s"),
        "tau_s": _floats(tau_s),
        "leakage": str(leakage),
        **(mo._fields() if mo is not None else
           {"motion": None, "motion_text": None, "motion_omega_rad_s": None}),
        "gravity_m_s2": _opt_float(gravity_m_s2, "gravity_m_s2"),
        "schuler": _schuler(schuler, gravity_m_s2),
        "initial_angular_velocity_error_rad_s": _opt_float(
            initial_angular_velocity_error_rad_s, "initial_angular_velocity_error_rad_s"
        ),
        "initial_tilt_error_rad": _opt_float(initial_tilt_error_rad, "initial_tilt_error_rad"),
    }
    return d


def _points(frequency_points: Union[int, str]) -> str:
    if isinstance(frequency_points, str):
        return frequency_points
    return str(_int(frequency_points, "frequency_points"))


def _model(model: Union[str, os.PathLike, Model]) -> Model:
    return model if isinstance(model, Model) else Model(model)


def _floats(v) -> Optional[list]:
    return None if v is None else [float(x) for x in np.atleast_1d(v)]


class Adev(NamedTuple):
    """Overlapping Allan deviations of a rate series (``gfins.adev``), numpy arrays per τ:
    the averaging times used (s, multiples of 1/fs), the deviation (the series' unit), the
    interval's bounds, Greenhall's equivalent degrees of freedom and the identified noise type
    α (``S_y ∝ f^α``); NaN where an interval, EDF or type has no value."""

    tau_s: np.ndarray
    adev: np.ndarray
    adev_lo: np.ndarray
    adev_hi: np.ndarray
    edf: np.ndarray
    noise_alpha: np.ndarray


def adev(
    y: Any,
    sample_rate_hz: float,
    tau_s: Optional[Sequence[float]] = None,
    confidence: float = 0.683,
) -> Adev:
    """``gfins adev`` on an array: the overlapping Allan deviation of the rate series ``y``
    (1-D, any numeric array-like; sampled at ``sample_rate_hz``, Hz) at ``tau_s`` (s; each
    rounded to a multiple of 1/fs; default the octaves 1/fs, 2/fs, … up to a quarter of the
    record), with its noise type, EDF and the interval at ``confidence`` (default 0.683,
    one sigma). The same numbers as the command line's on the same samples; equal to
    allantools' ``oadev`` (tested to 1e-10). Raises ``ValueError`` with gfins' one-line
    message (a non-finite sample, a τ the record cannot hold), ``TypeError`` for an array that
    is not 1-D or not numeric. Releases the GIL."""
    out = _gfins.adev_arrays(_series(y), float(sample_rate_hz), _floats(tau_s), float(confidence))
    return Adev(**{k: out[k] for k in Adev._fields})


def _series(y: Any, name: str = "y") -> np.ndarray:
    """A 1-D real series as a contiguous float64 array (``TypeError`` otherwise)."""
    a = np.asarray(y)
    if a.ndim != 1:
        raise TypeError(f"{name} must be a 1-D array, got {a.ndim} dimensions (shape {a.shape})")
    if not (np.issubdtype(a.dtype, np.number) or a.dtype == np.bool_) or np.iscomplexobj(a):
        raise TypeError(f"{name} must be real numbers, got dtype {a.dtype}")
    return np.ascontiguousarray(a, dtype=np.float64)


class Psd(NamedTuple):
    """A Welch PSD (``gfins.psd``): frequencies (Hz), the one-sided PSD (the series' unit²/Hz)
    and its square root, the ASD."""

    frequency_hz: np.ndarray
    psd: np.ndarray
    asd: np.ndarray


def psd(y: Any, sample_rate_hz: float, segment_s: Optional[float] = None) -> Psd:
    """``gfins psd`` on an array: the Welch PSD of ``y`` (sampled at ``sample_rate_hz``, Hz)
    with a Hann window on segments of ``segment_s`` seconds (default the whole series),
    50 % overlap, one-sided. The same numbers as the command line's on the same samples.
    Raises ``ValueError`` with gfins' one-line message, ``TypeError`` for an array that is not
    1-D and real. Releases the GIL."""
    seg = None if segment_s is None else float(segment_s)
    out = _gfins.psd_arrays(_series(y), float(sample_rate_hz), seg)
    return Psd(**{k: out[k] for k in Psd._fields})


class Lpsd(NamedTuple):
    """An LPSD estimate (``gfins.lpsd``), per frequency: the frequency (Hz), the one-sided PSD
    and ASD, the standard deviation of one segment's PSD over the segments (NaN where one
    segment is averaged), the resolution fs/L (Hz), the segment length L and the segments
    averaged K, the window's equivalent noise bandwidth (Hz); and the overlap used."""

    frequency_hz: np.ndarray
    psd: np.ndarray
    asd: np.ndarray
    psd_std: np.ndarray
    resolution_hz: np.ndarray
    segment_len: np.ndarray
    averages: np.ndarray
    enbw_hz: np.ndarray
    overlap: float


def lpsd(
    y: Any,
    sample_rate_hz: float,
    points: int = 100,
    window: str = "hann",
    psll_db: float = 200.0,
    averages: int = 100,
    overlap: Optional[float] = None,
) -> Lpsd:
    """``gfins psd --log-frequency POINTS`` on an array: the LPSD of Tröbs & Heinzel (2006),
    about ``points`` log-spaced frequencies, each with its own segment length; ``window``
    ``"hann"`` or ``"kaiser"`` (peak side-lobe level ``psll_db``, dB), ``averages`` the
    desired number of segments per frequency, ``overlap`` in [0, 1) (default the window's
    recommended, 0.5 for Hann). The command line's defaults and numbers. Releases the GIL."""
    ov = None if overlap is None else float(overlap)
    out = _gfins.lpsd_arrays(
        _series(y), float(sample_rate_hz), _count(points, "points"), str(window),
        float(psll_db), _count(averages, "averages"), ov,
    )
    return Lpsd(**{k: out[k] for k in Lpsd._fields})


class Fit(NamedTuple):
    """An IEEE 952 fit (``gfins.fit``): ``coefficients`` maps each term (``"white"``, …) to a
    dict of its ``value``, 1σ ``sigma`` (for an unresolved term, the 1σ upper limit),
    ``symbol`` (N, K, …), ``unit``, ``resolved`` and ``bootstrap_bias``; the fitted τ (s),
    the deviations and the fit's at them, the residuals ``adev/adev_fit − 1``, χ² and its
    degrees of freedom, the weighting and how the uncertainties were found; ``model``, the
    fitted noise as a ``gfins.Model`` that predict takes; ``model_toml``, its file."""

    coefficients: dict
    tau_s: np.ndarray
    adev: np.ndarray
    adev_fit: np.ndarray
    residual: np.ndarray
    chi2: float
    dof: int
    weighting: str
    uncertainty: str
    model: "Model"
    model_toml: str


def fit(
    y: Any = None,
    sample_rate_hz: Optional[float] = None,
    *,
    tau_s: Any = None,
    adev: Any = None,
    edf: Any = None,
    terms: Sequence[str] = ("white", "flicker", "random-walk"),
    bootstrap: int = 200,
    seed: int = 1,
) -> Fit:
    """``gfins fit`` on arrays: the IEEE 952 coefficients (quantization, white, flicker,
    random-walk, rate-ramp) of a rate series ``y`` (m/s², at ``sample_rate_hz``) with 1σ
    uncertainties from a parametric bootstrap of ``bootstrap`` replicas seeded ``seed``; or,
    with ``tau_s`` and ``adev`` (and optionally ``edf``) instead of ``y``, of an Allan
    deviation table (covariance uncertainties). The command line's defaults and numbers.
    Releases the GIL."""
    series = None if y is None else _series(y)
    table = [None if v is None else [float(x) for x in np.atleast_1d(v)] for v in (tau_s, adev, edf)]
    fs = None if sample_rate_hz is None else float(sample_rate_hz)
    text, toml = _gfins.fit_json(
        series, fs, *table, [str(t) for t in terms], _count(bootstrap, "bootstrap"), _count(seed, "seed")
    )
    d = json.loads(text)
    coefficients = {
        c["term"]: {k: c[k] for k in ("value", "sigma", "symbol", "unit", "resolved", "bootstrap_bias")}
        for c in d["coefficients"]
    }
    return Fit(
        coefficients=coefficients,
        tau_s=np.asarray(d["tau_s"]),
        adev=np.asarray(d["adev"]),
        adev_fit=np.asarray(d["adev_fit"]),
        residual=np.asarray(d["residual"]),
        chi2=float(d["chi2"]),
        dof=int(d["dof"]),
        weighting=d["weighting"],
        uncertainty=d["uncertainty"],
        model=Model.from_toml(toml),
        model_toml=toml,
    )


def predict(
    model: Union[str, os.PathLike, Model],
    array: Union[str, os.PathLike, "Array", None] = None,
    half_size_m: Optional[float] = None,
    sample_rate_hz: Optional[float] = None,
    duration_s: Optional[float] = None,
    tau_s: Optional[Sequence[float]] = None,
    leakage: str = "finite-record",
    estimator: Optional[str] = None,
    noise_scale: float = 1.0,
    motion: Union[str, os.PathLike, "Motion", None] = None,
    gravity_m_s2: Optional[float] = None,
    schuler: bool = True,
    initial_angular_velocity_error_rad_s: float = 0.0,
    initial_tilt_error_rad: float = 0.0,
    frequency_points: Union[int, str] = "auto",
) -> Budget:
    """``gfins predict``: the noise budget of a design, with its budget by contributor.

    Parameters (SI units throughout; the CLI's flag in brackets)
    ----------
    model : a bundled name (``"lf"``, ``"hf"``, ...), a model file, or a ``gfins.Model``
        (from TOML text or term tables) [MODEL.toml].
    array : a bundled name (``"cube"``, ``"tetra12"``, ``"face12"``), an array file, or a
        ``gfins.Array`` (from N×3 positions and axes); default the paper's cube [--array].
    half_size_m : the array's half-size ℓ, m (default as written; 0.25 m for the cube)
        [--half-size-m].
    sample_rate_hz, duration_s : the record, Hz and s (default the model's ``[record]``).
    tau_s : averaging times, s (default 1-2-5 per decade from 1/fs to T/4) [--tau-s].
    leakage : ``"finite-record"`` (the angular-velocity error integrated from zero over the
        record, default) or ``"stationary"`` (a hard cut at 1/T, the paper's Figure 4)
        [--leakage].
    estimator : ``"integrating"`` or ``"tensor"`` (N ≥ 12); default the array's.
    noise_scale : a factor on every accelerometer amplitude spectral density [--noise-scale].
    motion : a motion file (TOML sinusoids; CSV angular velocity at the record's rate) or a
        ``gfins.Motion`` (sinusoids, or a sampled angular velocity) [--motion].
    gravity_m_s2 : navigate on Earth with this gravity, m/s² (e.g. 9.80665); with the Schuler
        loop unless ``schuler=False`` (a flat Earth) [--gravity-m-s2, --no-schuler].
    initial_angular_velocity_error_rad_s, initial_tilt_error_rad : initial errors, 1σ per
        axis, rad/s and rad [--initial-angular-velocity-error-rad-s, --initial-tilt-error-rad].
    frequency_points : ``"auto"`` (every bin up to 65 536 bins, 4096 log-spaced bands above),
        ``"all"`` or a number of bands [--frequency-points]; the spectra are refused beyond
        the CLI's 2 GiB of JSON.

    Returns
    -------
    Budget
        The keys of ``gfins predict --format json`` as attributes: numpy arrays (one-sided
        PSDs as ASDs in unit/√Hz, Allan deviations, 95 % bounds over ``time_s``), per-axis
        quantities with ``.x``, ``.y``, ``.z``, ``contributions`` (a list, one per
        contributor), ``warnings`` (where an analysis stops holding: the linear analysis on
        Earth ends at ``linear_analysis_valid_until_s``). ``to_kalibr()`` writes the
        estimation stacks' IMU noise files, ``to_xarray()`` a labelled Dataset.

    Raises
    ------
    ValueError
        The library's one-line message (a bad file names its line; a bad value its field).
    TypeError
        An argument of the wrong type (named).
    """
    return _budget(
        _gfins.predict(
            _inputs(
                model, array, half_size_m, estimator, noise_scale, sample_rate_hz, duration_s,
                tau_s, leakage, motion, gravity_m_s2, schuler,
                initial_angular_velocity_error_rad_s, initial_tilt_error_rad,
            ),
            _points(frequency_points),
        )
    )


class Summary(NamedTuple):
    """What a trade study tabulates for one design (``Predictor.summary``; the columns of
    ``gfins sweep``): numpy arrays, per axis (x, y, z) in rows, NaN where not reached."""

    tau_s: np.ndarray
    """Averaging times, s."""
    linear_acceleration_adev: np.ndarray
    """Linear-acceleration Allan deviation, m/s², shape (3, len(tau_s))."""
    angular_velocity_adev: np.ndarray
    """Angular-velocity Allan deviation, rad/s, shape (3, len(tau_s))."""
    position_error_p95_reaches_1m_s: np.ndarray
    """First time the 95 % position bound reaches 1 m, s, per axis."""
    orientation_error_p95_reaches_2pi_s: np.ndarray
    """First time the 95 % orientation bound reaches 2π rad, s, per axis."""
    leakage_crossover_hz: np.ndarray
    """Highest frequency at which the leakage PSD reaches the direct PSD, Hz, per axis."""
    feedback_index: float
    """Feedback index of the angular rows (the first-order analysis holds below 0.5)."""
    linear_analysis_valid_until_s: Optional[np.ndarray]
    """On Earth, where the linear analysis ends, s, per axis (NaN: holds throughout)."""
    warnings: list
    """The design's warnings, one line each."""
    linear_acceleration_dominant: list
    """Per axis (x, y, z), per τ, the name of the contributor with the largest part of the
    linear-acceleration Allan variance (the budget's ``contributions``)."""
    angular_velocity_dominant: list
    """The same of the angular-velocity Allan variance."""


class Predictor:
    """The engine prepared once (``gfins::Predictor``): a model (and the models an array's
    sensors name) on a record, with the leakage treatment, τ, a motion and navigation on
    Earth — the keywords of ``predict``. ``summary`` and ``budget`` then answer a design (the
    array's half-size, its estimator, the noise scale) without preparing again::

        p = gfins.Predictor("lf", duration_s=2000.0, tau_s=[1.0, 10.0])
        rows = [p.summary(half_size_m=h, noise_scale=k) for h in sizes for k in scales]

    Each answer equals ``predict`` of that design (tested). The preparation and each call
    release the GIL."""

    def __init__(
        self,
        model: Union[str, os.PathLike, Model],
        array: Union[str, os.PathLike, "Array", None] = None,
        sample_rate_hz: Optional[float] = None,
        duration_s: Optional[float] = None,
        tau_s: Optional[Sequence[float]] = None,
        leakage: str = "finite-record",
        motion: Union[str, os.PathLike, "Motion", None] = None,
        gravity_m_s2: Optional[float] = None,
        schuler: bool = True,
        initial_angular_velocity_error_rad_s: float = 0.0,
        initial_tilt_error_rad: float = 0.0,
    ):
        self._engine = _gfins.Predictor(
            _inputs(
                model, array, None, None, 1.0, sample_rate_hz, duration_s, tau_s, leakage,
                motion, gravity_m_s2, schuler, initial_angular_velocity_error_rad_s,
                initial_tilt_error_rad,
            )
        )

    def summary(
        self,
        half_size_m: Optional[float] = None,
        estimator: Optional[str] = None,
        noise_scale: float = 1.0,
    ) -> Summary:
        """The design's tabulated numbers (``Summary``), without its spectra."""
        return Summary._make(
            self._engine.summary(
                None if half_size_m is None else float(half_size_m), estimator, float(noise_scale)
            )
        )

    def budget(
        self,
        half_size_m: Optional[float] = None,
        estimator: Optional[str] = None,
        noise_scale: float = 1.0,
        frequency_points: Union[int, str] = "auto",
    ) -> Budget:
        """The design's full budget, as ``predict`` returns it."""
        return _budget(
            self._engine.budget(
                _opt_float(half_size_m, "half_size_m"),
                estimator,
                _opt_float(noise_scale, "noise_scale"),
                _points(frequency_points),
            )
        )


def simulate(
    model: Union[str, os.PathLike, Model],
    array: Union[str, os.PathLike, "Array", None] = None,
    half_size_m: Optional[float] = None,
    sample_rate_hz: Optional[float] = None,
    duration_s: Optional[float] = None,
    tau_s: Optional[Sequence[float]] = None,
    runs: int = 1000,
    seed: int = 1,
    estimator: Optional[str] = None,
    noise_scale: float = 1.0,
    motion: Union[str, os.PathLike, "Motion", None] = None,
    gravity_m_s2: Optional[float] = None,
    schuler: bool = True,
    initial_angular_velocity_error_rad_s: float = 0.0,
    initial_tilt_error_rad: float = 0.0,
) -> Simulation:
    """``gfins simulate``: the time-domain Monte Carlo of a design, ``predict``'s checker.

    It simulates the physical system: the true rigid body (at rest or under ``motion``), each
    sensor's reading with its noise, the navigator as built (the estimator with its
    centripetal correction, exact attitude increments; on Earth, with ``gravity_m_s2``, a
    nonlinear strapdown navigator on a spherical Earth, or a flat one with
    ``schuler=False``). The keywords are ``predict``'s (the same units); ``runs``
    realizations from ``seed`` (the same numbers for the same seed, any thread count).

    Returns a ``Simulation``: the keys of ``gfins simulate --format json`` (the simulated
    Allan deviations with their spread over the runs, the 95 % error quantiles over
    ``time_s``, the divergence accounting, the seed), numpy arrays, ``to_xarray()``.
    """
    out = _gfins.simulate(
        _inputs(
            model, array, half_size_m, estimator, noise_scale, sample_rate_hz, duration_s, tau_s,
            "finite-record", motion, gravity_m_s2, schuler,
            initial_angular_velocity_error_rad_s, initial_tilt_error_rad,
        ),
        _count(runs, "runs"),
        _count(seed, "seed"),
    )
    return Simulation(**{k: _wrap(x) for k, x in out.items()})


def tolerance(
    model: Union[str, os.PathLike, Model],
    array: Union[str, os.PathLike, "Array", None] = None,
    half_size_m: Optional[float] = None,
    sample_rate_hz: Optional[float] = None,
    duration_s: Optional[float] = None,
    tau_s: Optional[Sequence[float]] = None,
    misalignment_rad: float = 0.0,
    misplacement_m: float = 0.0,
    scale_factor_ppm: float = 0.0,
    draws: int = 1000,
    seed: int = 1,
    estimator: Optional[str] = None,
    noise_scale: float = 1.0,
    motion: Union[str, os.PathLike, "Motion", None] = None,
    gravity_m_s2: Optional[float] = None,
    schuler: bool = True,
    initial_angular_velocity_error_rad_s: float = 0.0,
    initial_tilt_error_rad: float = 0.0,
) -> Result:
    """``gfins tolerance``: the systematic errors of mounting tolerances — each sensor
    misaligned by ``misalignment_rad`` (rad, 1σ per axis), misplaced by ``misplacement_m``
    (m), its scale factor off by ``scale_factor_ppm`` (ppm) — against the noise, first order
    and in exact geometry, over ``draws`` seeded draws; at rest on Earth (``gravity_m_s2``,
    e.g. 9.80665) or under ``motion`` (a motion file). The keys of ``gfins tolerance --format
    json``; the same numbers for the same seed."""
    return _wrap(
        _gfins.tolerance(
            _inputs(
                model, array, half_size_m, estimator, noise_scale, sample_rate_hz, duration_s,
                tau_s, "finite-record", motion, gravity_m_s2, schuler,
                initial_angular_velocity_error_rad_s, initial_tilt_error_rad,
            ),
            float(misalignment_rad),
            float(misplacement_m),
            float(scale_factor_ppm),
            _count(draws, "draws"),
            _count(seed, "seed"),
        )
    )


def _optional(name: str):
    """An optional dependency, or an ImportError naming the package to install."""
    import importlib

    try:
        return importlib.import_module(name)
    except ImportError as e:
        raise ImportError(
            f"this needs the optional package `{name}`: pip install {name}"
        ) from e


_QUANTITY_UNITS = {
    "linear_acceleration": "m/s^2",
    "angular_acceleration": "rad/s^2",
    "angular_velocity": "rad/s",
    "accelerometer": "m/s^2",
}


def _unit(key: str) -> str:
    """The unit of a JSON key (gfins names its keys with their units)."""
    for q, u in _QUANTITY_UNITS.items():
        if key.startswith(q):
            rest = key[len(q):]
            if rest.endswith("_asd"):
                return f"{u}/sqrt(Hz)"
            if rest.endswith("_psd"):
                return f"({u})^2/Hz"
            if rest.endswith("_avar"):
                return f"({u})^2"
            if rest.endswith("_edf"):
                return "1"
            if "_adev" in rest or rest.endswith("_rms"):
                return u
    for suffix, u in (("_m_s", "m/s"), ("_rad", "rad"), ("_hz", "Hz"), ("_s", "s"), ("_m", "m")):
        if key.endswith(suffix):
            return u
    return "1"


def _dim(key: str, n: int, sizes: Mapping[str, int]) -> Optional[str]:
    """The coordinate a per-axis curve of length n runs along."""
    if key.endswith(("_asd", "_psd")):
        want = "frequency_hz"
    elif "_adev" in key or key.endswith(("_edf", "_avar")):
        want = "tau_s"
    else:
        want = "time_s"
    return want if sizes.get(want) == n else None


def _axes_values(v: Any) -> Optional[list]:
    if isinstance(v, Result) and sorted(v.keys()) == ["x", "y", "z"]:
        return [getattr(v, a) for a in "xyz"]
    return None


def _dataset(r: Result, what: str):
    """An xarray Dataset of a budget or a simulation: dimensions ``axis``, ``frequency_hz``,
    ``tau_s``, ``time_s`` (and ``contributor`` for a budget's contributions), units in each
    variable's ``units``, the scalar inputs as attributes."""
    xr = _optional("xarray")
    coords: dict = {"axis": ["x", "y", "z"]}
    sizes = {}
    for d in ("frequency_hz", "tau_s", "time_s"):
        if d in r.keys():
            coords[d] = (d, np.asarray(getattr(r, d), dtype=float), {"units": _unit(d)})
            sizes[d] = len(getattr(r, d))
    data: dict = {}
    attrs: dict = {"gfins": what, "gfins_version": __version__}

    def per_axis(key, vals):
        if all(isinstance(a, np.ndarray) and a.ndim == 1 for a in vals):
            dim = _dim(key, len(vals[0]), sizes)
            if dim is not None and all(len(a) == sizes[dim] for a in vals):
                return (("axis", dim), np.vstack(vals))
            return None
        if all(a is None or isinstance(a, (int, float)) and not isinstance(a, bool) for a in vals):
            return (("axis",), np.array([np.nan if a is None else a for a in vals], dtype=float))
        return None

    for k in r.keys():
        if k in coords or k in ("inputs", "contributions"):
            continue
        v = getattr(r, k)
        vals = _axes_values(v)
        if vals is not None:
            got = per_axis(k, vals)
            if got is not None:
                data[k] = (*got, {"units": _unit(k)})
        elif isinstance(v, np.ndarray) and v.ndim == 1:
            dim = _dim(k, len(v), sizes)
            if dim is not None:
                data[k] = ((dim,), v, {"units": _unit(k)})
        elif isinstance(v, (int, float, str)) and not isinstance(v, bool):
            attrs[k] = v
        elif isinstance(v, bool):
            attrs[k] = int(v)
        elif k == "warnings" and isinstance(v, list):
            attrs[k] = "\n".join(str(w) for w in v)
    contributions = getattr(r, "contributions", None) if "contributions" in r.keys() else None
    if contributions:
        names = [c.name for c in contributions]
        coords["contributor"] = names
        coords["contributor_kind"] = ("contributor", [c.kind for c in contributions])
        fields = []
        for c in contributions:
            for k in c.keys():
                if _axes_values(getattr(c, k)) is not None and k not in fields:
                    fields.append(k)
        for k in fields:
            stack = []
            for c in contributions:
                vals = _axes_values(getattr(c, k, None)) if k in c.keys() else None
                got = per_axis(k, vals) if vals is not None else None
                stack.append(got)
            shape = next((g for g in stack if g is not None), None)
            if shape is None:
                continue
            dims, arr = shape
            filled = [g[1] if g is not None else np.full(arr.shape, np.nan) for g in stack]
            data[f"contribution_{k}"] = (("contributor", *dims), np.stack(filled), {"units": _unit(k)})
    inputs = getattr(r, "inputs", None)
    if isinstance(inputs, Result):
        for k in inputs.keys():
            v = getattr(inputs, k)
            if isinstance(v, bool):
                attrs[f"inputs_{k}"] = int(v)
            elif isinstance(v, (int, float, str)):
                attrs[f"inputs_{k}"] = v
    return xr.Dataset(data_vars=data, coords=coords, attrs=attrs)


class SweepTable(dict):
    """``gfins.sweep``'s result: its columns in order (numpy arrays, NaN where not reached;
    lists for text columns), ``axes`` the names of the sweep's axes (its leading columns)."""

    axes: List[str]

    def to_pandas(self):
        """A pandas DataFrame, one row per design (tidy: the axes and every output column,
        axis and τ in the column names as the CLI writes them). Needs pandas."""
        pd = _optional("pandas")
        return pd.DataFrame({k: v for k, v in self.items()})

    def to_xarray(self):
        """An xarray Dataset with the sweep's axes as dimensions (each output column a
        variable over them). Needs pandas and xarray."""
        _optional("xarray")
        df = self.to_pandas()
        return df.set_index(list(self.axes)).to_xarray()


def sweep_toml(spec: Mapping[str, Any]) -> str:
    """A sweep file's text from a dict: top-level keys, and the tables ``record``, ``axes``
    and ``outputs``."""
    return _toml_document(spec)


def sweep(spec: Union[str, os.PathLike, Mapping[str, Any]], dir=None) -> SweepTable:
    """``gfins sweep``: a dict of columns (numpy arrays for numeric columns, NaN where a time
    or crossover is not reached; lists for text columns), in the table's order. ``spec`` is a
    sweep file's path, its TOML text, or a dict of the same keys."""
    if isinstance(spec, Mapping):
        text = sweep_toml(spec)
    elif os.path.exists(os.fspath(spec)):
        path = os.fspath(spec)
        with open(path, encoding="utf-8") as f:
            text = f.read()
        dir = dir if dir is not None else os.path.dirname(os.path.abspath(path))
    else:
        text = str(spec)
    cols = json.loads(_gfins.sweep_json(text, None if dir is None else os.fspath(dir)))
    out = SweepTable()
    out.axes = _gfins.sweep_axes(text)
    for k, v in cols.items():
        if all(x is None or isinstance(x, (int, float)) for x in v) and any(
            isinstance(x, (int, float)) for x in v
        ):
            out[k] = np.array([np.nan if x is None else x for x in v], dtype=float)
        elif all(x is None for x in v):
            out[k] = np.full(len(v), np.nan)
        else:
            out[k] = list(v)
    return out
