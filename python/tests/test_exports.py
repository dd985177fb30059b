"""The IMU noise exports loaded by their consumers' own parsers: PyYAML's `safe_load` (Kalibr's
reader) for every format, and OpenCV's `FileStorage` (VINS-Fusion's and OpenVINS' reader) for
vins and openvins. Every density must load as a float > 0; the white-noise cube must give the
IEEE 952 closed forms; the bounding fit must lie on or above the predicted deviation at every
tau it covers (checked here against predict's JSON, independently of the Rust code)."""

import json
import math
import os
import subprocess
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
GFINS = os.environ.get("GFINS_BIN", str(ROOT / "target" / "release" / "gfins"))

KEYS = {
    "kalibr": [
        "accelerometer_noise_density",
        "accelerometer_random_walk",
        "gyroscope_noise_density",
        "gyroscope_random_walk",
    ],
    "vins": ["acc_n", "acc_w", "gyr_n", "gyr_w"],
    "openvins": [
        "accelerometer_noise_density",
        "accelerometer_random_walk",
        "gyroscope_noise_density",
        "gyroscope_random_walk",
    ],
}

WHITE = """name = "white"
provenance = "test: white noise, ASD 1e-6 m/s^2/sqrt(Hz)"
[record]
sample_rate_hz = 10.0
duration_s = 4000.0
[[term]]
kind = "power_law"
asd_at_1hz = 1e-6
exponent = 0.0
"""


def run(*args):
    r = subprocess.run([GFINS, *args], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    return r.stdout


def densities(text, fmt):
    d = yaml.safe_load(text)
    if fmt == "openvins":
        d = d["imu0"]
    return d, [d[k] for k in KEYS[fmt]]


@pytest.fixture(scope="module")
def white(tmp_path_factory):
    p = tmp_path_factory.mktemp("m") / "white.toml"
    p.write_text(WHITE)
    return str(p)


@pytest.mark.parametrize("fit", ["bound", "least-squares"])
@pytest.mark.parametrize("fmt", ["kalibr", "vins", "openvins"])
@pytest.mark.parametrize("model", ["lf", "hf", "lf-thermal", "white"])
def test_every_export_loads_with_pyyaml_as_positive_floats(model, fmt, fit, white):
    m = white if model == "white" else model
    text = run("predict", m, "--format", fmt, "--kalibr-fit", fit)
    d, vals = densities(text, fmt)
    for k, v in zip(KEYS[fmt], vals):
        # bool is an int subclass; a string such as "2e-6" is what PyYAML makes of a float
        # written without a point.
        assert type(v) is float and v > 0 and math.isfinite(v), (k, v)
    if fmt != "vins":
        assert type(d["update_rate"]) is float and d["update_rate"] > 0
    else:
        assert type(d["g_norm"]) is float and d["imu"] == 1


@pytest.mark.parametrize("fmt", ["vins", "openvins"])
def test_vins_and_openvins_load_with_opencv_filestorage(fmt, tmp_path):
    cv2 = pytest.importorskip("cv2")
    p = tmp_path / f"{fmt}.yaml"
    text = run("predict", "hf", "--format", fmt)
    p.write_text(text)
    fs = cv2.FileStorage(str(p), cv2.FILE_STORAGE_READ)
    assert fs.isOpened()
    node = fs.getNode("imu0") if fmt == "openvins" else fs.root()
    _, want = densities(text, fmt)
    got = [node.getNode(k).real() for k in KEYS[fmt]]
    assert got == want
    if fmt == "openvins":
        assert node.getNode("update_rate").real() == 100.0
        assert node.getNode("T_i_b").size() == 4
        assert node.getNode("model").string() == "kalibr"
    fs.release()


def test_white_cube_equals_the_ieee952_closed_forms(white):
    # Linear acceleration white with PSD G/2: Kalibr density sqrt(G/4); angular rate the
    # integral of white angular acceleration of PSD G/(2 l^2) = 8 G: random walk sqrt(4 G).
    g = 1e-12
    for fit in ["bound", "least-squares"]:
        d = yaml.safe_load(run("predict", white, "--format", "kalibr", "--kalibr-fit", fit))
        assert abs(d["accelerometer_noise_density"] / math.sqrt(g / 4) - 1) < 0.03
        assert abs(d["gyroscope_random_walk"] / math.sqrt(4 * g) - 1) < 0.03


@pytest.mark.parametrize("model", ["lf", "hf"])
def test_bound_lies_on_or_above_the_predicted_deviation(model):
    b = json.loads(run("predict", model, "--format", "json"))
    d = yaml.safe_load(run("predict", model, "--format", "kalibr"))
    fs = b["inputs"]["sample_rate_hz"]
    pairs = [
        ("linear_acceleration_adev", "accelerometer_noise_density", "accelerometer_random_walk"),
        ("angular_velocity_adev", "gyroscope_noise_density", "gyroscope_random_walk"),
    ]
    for key, kn, kk in pairs:
        n, k = d[kn], d[kk]
        for j, tau in enumerate(b["tau_s"]):
            if tau < 10 / fs * (1 - 1e-9):
                continue
            model_adev = math.sqrt(n * n / tau + k * k * tau / 3)
            for axis in "xyz":
                # 1e-12: the file's 17 significant digits round-trip the fitted numbers.
                assert model_adev >= b[key][axis][j] * (1 - 1e-12), (key, tau, axis)
