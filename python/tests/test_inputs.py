"""Inputs from Python objects: an array from N×3 positions and axes, a motion from sinusoids
or a sampled angular velocity, each equal to the command line on the file that holds the same
numbers; the type and value errors; budgets that pickle; long calls that release the GIL."""

import os
import pickle
import subprocess
import threading
import json
import time
from pathlib import Path

import numpy as np
import pytest

import gfins

ROOT = Path(__file__).resolve().parents[2]
GFINS = os.environ.get("GFINS_BIN", str(ROOT / "target" / "release" / "gfins"))

# The paper's cube as arrays/cube.toml writes it (l = 0.25 m).
CUBE_P = [[0, 0, -0.25], [0, -0.25, 0], [-0.25, 0, 0], [0.25, 0, 0], [0, 0.25, 0], [0, 0, 0.25]]
CUBE_A = [[1, 1, 0], [1, 0, 1], [0, 1, 1], [0, -1, 1], [-1, 0, 1], [-1, 1, 0]]


def cli_json(*args):
    r = subprocess.run([GFINS, *args, "--format", "json"], capture_output=True, text=True,
                       cwd=ROOT)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def assert_same(a, b, path=""):
    """Two results of the same design agree exactly, key by key (apart from the inputs echo,
    which names where an input came from)."""
    if isinstance(b, gfins.Result):
        for k in b.keys():
            if k != "inputs":
                assert_same(getattr(a, k), getattr(b, k), f"{path}.{k}")
    elif isinstance(b, np.ndarray):
        np.testing.assert_array_equal(a, b, err_msg=path)
    elif isinstance(b, list):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, f"{path}[{i}]")
    else:
        assert a == b, f"{path}: {a!r} vs {b!r}"


def test_an_array_from_positions_and_axes_is_the_bundled_cube():
    arr = gfins.Array.from_arrays(np.array(CUBE_P, float), CUBE_A, name="cube", half_size_m=0.25)
    assert arr.name.startswith("cube") and arr.sensors == 6
    for h in (None, 0.4):
        want = gfins.predict("lf", array="cube", half_size_m=h, tau_s=[1, 10])
        got = gfins.predict("lf", array=arr, half_size_m=h, tau_s=[1, 10])
        assert_same(got, want)
    # The prepared engine takes one too; and an Array pickles.
    p = gfins.Predictor("lf", array=pickle.loads(pickle.dumps(arr)), tau_s=[1, 10])
    assert_same(p.budget(half_size_m=0.4), gfins.predict("lf", half_size_m=0.4, tau_s=[1, 10]))


def test_an_array_with_per_sensor_models_equals_the_cli_on_its_file(tmp_path):
    models = ["hf", None, "hf", None, "hf", None]
    arr = gfins.Array.from_arrays(CUBE_P, CUBE_A, name="hybrid", half_size_m=0.25, models=models)
    f = tmp_path / "hybrid.toml"
    lines = ['name = "hybrid"', "half_size_m = 0.25"]
    for p, a, m in zip(CUBE_P, CUBE_A, models):
        lines += ["[[sensor]]", f"position_m = {[float(x) for x in p]}",
                  f"axis = {[float(x) for x in a]}"] + ([f'model = "{m}"'] if m else [])
    f.write_text("\n".join(lines) + "\n")
    want = cli_json("predict", "lf", "--array", str(f), "--duration-s", "2000", "--tau-s", "1,10")
    got = gfins.predict("lf", array=arr, duration_s=2000, tau_s=[1, 10])
    for k in ("linear_acceleration_adev", "angular_velocity_adev", "linear_acceleration_asd"):
        for ax in "xyz":
            np.testing.assert_allclose(getattr(getattr(got, k), ax), want[k][ax], rtol=1e-12)
    assert [c["name"] for c in want["contributions"]] == [c.name for c in got.contributions]


def test_motions_from_sinusoids_and_samples_equal_the_cli_on_their_files(tmp_path):
    paper = gfins.Motion.from_sinusoids(
        angular_acceleration=[
            {"axis": "x", "amplitude_rad_s2": 1e-3, "frequency_hz": 0.01, "phase_rad": 0.5},
            {"axis": "z", "amplitude_rad_s2": 3e-3, "frequency_hz": 0.02},
        ],
        name="paper Eqs. 12-14",
    )
    want = gfins.predict("lf", motion="models/motion-paper.toml", duration_s=2000, tau_s=[1, 10])
    got = gfins.predict("lf", motion=paper, duration_s=2000, tau_s=[1, 10])
    assert_same(got, want)
    assert got.linear_acceleration_motion_asd.x.max() > 0.0

    # A spin-up about z sampled at the record's rate (LF: 1 Hz), against the same CSV.
    t = np.arange(200.0)
    w = np.zeros((200, 3))
    w[:, 2] = 1e-3 * np.sin(2 * np.pi * 0.01 * t) ** 2
    w[:, 0] = 2e-4 * (1 - np.cos(2 * np.pi * 0.03 * t))
    f = tmp_path / "spin.csv"
    f.write_text("omega_x_rad_s,omega_y_rad_s,omega_z_rad_s\n"
                 + "".join(f"{a!r},{b!r},{c!r}\n" for a, b, c in w.tolist()))
    want = cli_json("predict", "lf", "--motion", str(f), "--duration-s", "200", "--tau-s", "1,10")
    sampled = gfins.Motion.from_angular_velocity(w)
    got = gfins.predict("lf", motion=sampled, duration_s=200, tau_s=[1, 10])
    for k in ("linear_acceleration_adev", "linear_acceleration_motion_asd", "angular_velocity_adev"):
        for ax in "xyz":
            np.testing.assert_allclose(getattr(getattr(got, k), ax), want[k][ax], rtol=1e-12)
    # The CSV file itself, through Motion(path) (read at the record's rate, as the CLI does).
    assert_same(gfins.predict("lf", motion=gfins.Motion(f), duration_s=200, tau_s=[1, 10]), got)
    assert pickle.loads(pickle.dumps(sampled))._omega.tolist() == w.tolist()


def test_inputs_of_the_wrong_type_or_value_name_their_field():
    with pytest.raises(TypeError, match="positions_m: must be an N×3 array"):
        gfins.Array.from_arrays(np.zeros((6, 2)), CUBE_A)
    with pytest.raises(TypeError, match="positions_m"):
        gfins.Array.from_arrays("not numbers", CUBE_A)
    bad = np.array(CUBE_P, float)
    bad[3, 1] = np.nan
    with pytest.raises(ValueError, match="positions_m: row 3 is not finite"):
        gfins.Array.from_arrays(bad, CUBE_A)
    with pytest.raises(ValueError, match="5 rows for 6 positions_m"):
        gfins.Array.from_arrays(CUBE_P, CUBE_A[:5])
    # The library's own check (six sensors at least), with the array's line.
    with pytest.raises(ValueError, match="<array>"):
        gfins.Array.from_arrays(CUBE_P[:5], CUBE_A[:5])
    with pytest.raises(TypeError, match="invalid array"):
        gfins.predict("lf", array=3)
    with pytest.raises(TypeError, match="invalid motion"):
        gfins.predict("lf", motion=[1, 2, 3])
    with pytest.raises(TypeError, match="half_size_m: must be a number"):
        gfins.predict("lf", half_size_m="big")
    with pytest.raises(ValueError, match="axis must be x, y or z"):
        gfins.Motion.from_sinusoids([{"axis": "w", "amplitude_rad_s2": 1.0, "frequency_hz": 1.0}])
    moving = np.zeros((10, 3))
    moving[0, 1] = 1e-3
    with pytest.raises(ValueError, match="omega_rad_s: row 0: the first sample must be at rest"):
        gfins.predict("lf", motion=gfins.Motion.from_angular_velocity(moving), duration_s=100)
    with pytest.raises(TypeError, match="omega_rad_s"):
        gfins.Motion.from_angular_velocity(np.zeros(10))


def test_budgets_pickle_with_their_exports():
    b = gfins.predict("lf", tau_s=[10, 100])
    b2 = pickle.loads(pickle.dumps(b))
    assert_same(b2, b)
    assert b2.to_kalibr() == b.to_kalibr()
    assert json.loads(b2._json)["linear_acceleration_adev"]["x"] == b.linear_acceleration_adev.x.tolist()


def test_long_calls_release_the_gil():
    # Two simulations started together on two threads: with the GIL held through a call, the
    # second could not start (record its start) until the first had returned, so the two
    # calls' intervals could not overlap. They overlap.
    spans = {}
    go = threading.Barrier(2)

    def run(k):
        go.wait()
        t0 = time.perf_counter()
        gfins.simulate("lf", duration_s=2000, runs=40, seed=k, tau_s=[1, 10])
        spans[k] = (t0, time.perf_counter())

    threads = [threading.Thread(target=run, args=(k,)) for k in (1, 2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    (a0, a1), (b0, b1) = spans[1], spans[2]
    assert max(a0, b0) < min(a1, b1), spans


def test_every_call_refuses_a_bad_scenario_alike():
    """predict, simulate and tolerance read the scenario through the library's one path
    (``gfins::spec``): the same τ outside [1/fs, T/2] (0.6 s at 1 Hz, which the simulator once
    rounded up to one sample) and the same bad leakage name get the same message, naming the
    library's parameters, as the command line gives with its flags."""
    calls = {
        "predict": lambda **k: gfins.predict("lf", **k),
        "simulate": lambda **k: gfins.simulate("lf", runs=2, **k),
        "tolerance": lambda **k: gfins.tolerance(
            "lf", misalignment_rad=1e-3, draws=2, motion="models/motion-paper.toml", **k),
    }
    want = "invalid tau_s: tau 0.6 s is outside what the record supports: [1/fs, T/2] = [1, 50] s"
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        for name, call in calls.items():
            with pytest.raises(ValueError) as e:
                call(duration_s=100.0, tau_s=[0.6])
            assert str(e.value) == want, name
        with pytest.raises(ValueError) as e:
            gfins.predict("lf", leakage="bogus")
        assert str(e.value) == 'invalid leakage: "bogus": use "finite-record" or "stationary"'
    finally:
        os.chdir(cwd)
