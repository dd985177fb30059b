"""Type stubs of the native module ``gfins._gfins`` (PyO3). The public API is ``gfins``
(``gfins/__init__.py``, typed inline); these are the calls it makes. Numbers are SI; spectra
are one-sided. A gfins error raises ``ValueError`` with its one-line message."""

from typing import Dict, List, Optional, Tuple

import numpy as np
import numpy.typing as npt

__version__: str
bundled_models: List[str]

def predict_json(
    model: str,
    model_text_name: Optional[str],
    model_dir: Optional[str],
    array: Optional[str],
    half_size_m: Optional[float],
    estimator: Optional[str],
    noise_scale: float,
    sample_rate_hz: Optional[float],
    duration_s: Optional[float],
    tau_s: Optional[List[float]],
    leakage: str,
    motion: Optional[str],
    gravity_m_s2: Optional[float],
    schuler: bool,
    initial_angular_velocity_error_rad_s: float,
    initial_tilt_error_rad: float,
    frequency_points: str,
) -> str: ...
def simulate_json(
    model: str,
    model_text_name: Optional[str],
    model_dir: Optional[str],
    array: Optional[str],
    half_size_m: Optional[float],
    estimator: Optional[str],
    noise_scale: float,
    sample_rate_hz: Optional[float],
    duration_s: Optional[float],
    tau_s: Optional[List[float]],
    runs: int,
    seed: int,
    motion: Optional[str],
    gravity_m_s2: Optional[float],
    schuler: bool,
    initial_angular_velocity_error_rad_s: float,
    initial_tilt_error_rad: float,
) -> str: ...
def tolerance_json(
    model: str,
    model_text_name: Optional[str],
    model_dir: Optional[str],
    array: Optional[str],
    half_size_m: Optional[float],
    estimator: Optional[str],
    noise_scale: float,
    sample_rate_hz: Optional[float],
    duration_s: Optional[float],
    tau_s: Optional[List[float]],
    misalignment_rad: float,
    misplacement_m: float,
    scale_factor_ppm: float,
    draws: int,
    seed: int,
    motion: Optional[str],
    gravity_m_s2: Optional[float],
    schuler: bool,
    initial_angular_velocity_error_rad_s: float,
    initial_tilt_error_rad: float,
) -> str: ...
def sweep_json(spec: str, dir: Optional[str]) -> str: ...
def sweep_axes(spec: str) -> List[str]: ...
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
def imu_yaml(budget: str, stack: str, fit: str, inflate: float) -> str: ...

class Predictor:
    def __new__(
        cls,
        model: str,
        model_text_name: Optional[str],
        model_dir: Optional[str],
        array: Optional[str],
        sample_rate_hz: Optional[float],
        duration_s: Optional[float],
        tau_s: Optional[List[float]],
        leakage: str,
        motion: Optional[str],
        gravity_m_s2: Optional[float],
        schuler: bool,
        initial_angular_velocity_error_rad_s: float,
        initial_tilt_error_rad: float,
    ) -> "Predictor": ...
    def summary(
        self, half_size_m: Optional[float], estimator: Optional[str], noise_scale: float
    ) -> tuple: ...
    def budget_json(
        self,
        half_size_m: Optional[float],
        estimator: Optional[str],
        noise_scale: float,
        frequency_points: str,
    ) -> str: ...
