"""Type stubs of the native module ``gfins._gfins`` (PyO3). The public API is ``gfins``
(``gfins/__init__.py``, typed inline); these are the calls it makes. Numbers are SI; spectra
are one-sided. A gfins error raises ``ValueError`` with its one-line message."""

from typing import Any, Dict, List, Optional, Tuple, TypedDict

import numpy as np
import numpy.typing as npt

__version__: str
bundled_models: List[str]
bundled_arrays: List[str]

class Inputs(TypedDict):
    """The one description of a design and its scenario (``gfins._inputs``): a ``*_text``
    field set means its field is TOML text named so in messages, else a bundled name or a
    path; files a text names are relative to its ``*_dir``."""

    model: str
    model_text: Optional[str]
    model_dir: Optional[str]
    array: Optional[str]
    array_text: Optional[str]
    array_dir: Optional[str]
    half_size_m: Optional[float]
    estimator: Optional[str]
    noise_scale: float
    sample_rate_hz: Optional[float]
    duration_s: Optional[float]
    tau_s: Optional[List[float]]
    leakage: str
    motion: Optional[str]
    motion_text: Optional[str]
    motion_omega_rad_s: Optional[npt.NDArray[np.float64]]
    gravity_m_s2: Optional[float]
    schuler: bool
    initial_angular_velocity_error_rad_s: float
    initial_tilt_error_rad: float

class BudgetData:
    """A budget as the library holds it; pickles as its JSON."""

    def imu_yaml(self, stack: str, fit: str, inflate: float) -> str: ...
    def json(self) -> str: ...
    @staticmethod
    def from_json(text: str) -> "BudgetData": ...

def predict(inputs: Inputs, frequency_points: str) -> Tuple[Dict[str, Any], BudgetData]: ...
def simulate(inputs: Inputs, runs: int, seed: int) -> Dict[str, Any]: ...
def tolerance(
    inputs: Inputs,
    misalignment_rad: float,
    misplacement_m: float,
    scale_factor_ppm: float,
    draws: int,
    seed: int,
) -> Dict[str, Any]: ...
def array_info(array: str, text: Optional[str], dir: Optional[str]) -> Tuple[str, int]: ...
def motion_name(motion: str, text: str) -> str: ...
def sweep_json(spec: str, dir: Optional[str]) -> str: ...
def sweep_axes(spec: str) -> List[str]: ...
def toml_document(json: str) -> str: ...
def model_json(model: str, is_text: Optional[str], dir: Optional[str]) -> str: ...
def model_psd(
    model: str,
    is_text: Optional[str],
    dir: Optional[str],
    f_hz: npt.NDArray[np.float64],
    sample_rate_hz: float,
    duration_s: float,
) -> Dict[str, object]: ...
def adev_arrays(
    y: npt.NDArray[np.float64],
    sample_rate_hz: float,
    tau_s: Optional[List[float]],
    confidence: float,
) -> Dict[str, npt.NDArray[np.float64]]: ...
def psd_arrays(
    y: npt.NDArray[np.float64], sample_rate_hz: float, segment_s: Optional[float]
) -> Dict[str, npt.NDArray[np.float64]]: ...
def lpsd_arrays(
    y: npt.NDArray[np.float64],
    sample_rate_hz: float,
    points: int,
    window: str,
    psll_db: float,
    averages: int,
    overlap: Optional[float],
) -> Dict[str, object]: ...
def fit_json(
    y: Optional[npt.NDArray[np.float64]],
    sample_rate_hz: Optional[float],
    tau_s: Optional[List[float]],
    adev: Optional[List[float]],
    edf: Optional[List[float]],
    terms: List[str],
    bootstrap: int,
    seed: int,
) -> Tuple[str, str]: ...

class Predictor:
    def __new__(cls, inputs: Inputs) -> "Predictor": ...
    def summary(
        self, half_size_m: Optional[float], estimator: Optional[str], noise_scale: float
    ) -> tuple: ...
    def budget(
        self,
        half_size_m: Optional[float],
        estimator: Optional[str],
        noise_scale: float,
        frequency_points: str,
    ) -> Tuple[Dict[str, Any], BudgetData]: ...
