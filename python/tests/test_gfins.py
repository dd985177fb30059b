"""The Python package against the command line: every key of gfins.predict equals the CLI's
JSON for the bundled models (1e-12), errors are ValueErrors with the CLI's one-line messages,
results and models pickle, sweeps equal `gfins sweep`, and a sweep split across a Dask
LocalCluster gives exactly the single-process result."""

import json
import math
import os
import pickle
import subprocess
from pathlib import Path

import numpy as np
import pytest

import gfins

ROOT = Path(__file__).resolve().parents[2]
GFINS = os.environ.get("GFINS_BIN", str(ROOT / "target" / "release" / "gfins"))


def cli(*args):
    r = subprocess.run([GFINS, *args], capture_output=True, text=True, cwd=ROOT)
    return r


def cli_json(*args):
    r = cli(*args, "--format", "json")
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def same(a, b, path="", tol=1e-12):
    """Every key and value of the CLI's JSON `b` in the Python result `a`."""
    if isinstance(b, dict):
        for k, v in b.items():
            same(getattr(a, k) if not isinstance(a, dict) else a[k], v, f"{path}.{k}", tol)
    elif isinstance(b, list) and b and all(isinstance(x, (int, float)) for x in b):
        a = np.asarray(a, dtype=float)
        b = np.asarray(b, dtype=float)
        assert a.shape == b.shape, path
        # A contribution's PSD or Allan variance is the square of an ASD or a deviation:
        # twice its relative difference.
        squared = ".contributions" in path and path.rsplit(".", 2)[-2].endswith(("_psd", "_avar"))
        bad = np.abs(a - b) > (2.0 if squared else 1.0) * tol * np.abs(b)
        assert not bad.any(), f"{path}: {a[bad][:3]} vs {b[bad][:3]}"
    elif isinstance(b, list):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            same(x, y, f"{path}[{i}]", tol)
    elif isinstance(b, float):
        assert abs(a - b) <= tol * abs(b), f"{path}: {a} vs {b}"
    else:
        assert a == b, f"{path}: {a!r} vs {b!r}"


@pytest.mark.parametrize("model", ["lf", "hf", "lf-thermal"])
def test_predict_equals_the_cli_json_for_every_key(model):
    want = cli_json("predict", model, "--tau-s", "1,10,100")
    got = gfins.predict(model, tau_s=[1, 10, 100])
    same(got, want)
    assert isinstance(got.linear_acceleration_asd.x, np.ndarray)
    assert set(want) <= set(got.keys())


def test_arrays_estimators_and_noise_scale_equal_the_cli():
    want = cli_json(
        "predict", "lf", "--array", "tetra12", "--half-size-m", "0.4", "--noise-scale", "3",
        "--duration-s", "2000", "--tau-s", "2,20",
    )
    got = gfins.predict(
        "lf", array="tetra12", half_size_m=0.4, noise_scale=3, duration_s=2000, tau_s=[2, 20]
    )
    same(got, want)
    assert got.inputs.array.estimator == "tensor"
    assert np.all(got.linear_acceleration_leakage_asd.x == 0.0)


def test_errors_are_value_errors_with_the_cli_message():
    r = cli("predict", "lf", "--estimator", "tensor")
    assert r.returncode == 1
    cli_msg = r.stderr.strip().removeprefix("error: ")
    with pytest.raises(ValueError) as e:
        gfins.predict("lf", estimator="tensor")
    assert str(e.value) == cli_msg
    with pytest.raises(ValueError, match="no such file|No such file"):
        gfins.predict("no-such-model.toml")
    with pytest.raises(ValueError, match="common_mode_fraction"):
        gfins.Model.from_terms(
            "w", [{"kind": "power_law", "psd_at_1hz": 1e-12, "exponent": 0.0,
                   "common_mode_fraction": 2.0}]
        )


def test_models_from_text_and_terms_and_pickling():
    text = (ROOT / "models" / "lf.toml").read_text()
    a = gfins.predict(gfins.Model.from_toml(text), tau_s=[1.0])
    b = gfins.predict("lf", tau_s=[1.0])
    assert a.linear_acceleration_adev.x[0] == b.linear_acceleration_adev.x[0]
    m = gfins.Model.from_terms(
        "white", [{"kind": "power_law", "asd_at_1hz": 1e-6, "exponent": 0.0}],
        record=(1.0, 1000.0),
    )
    m2 = pickle.loads(pickle.dumps(m))
    assert m2.name == "white" and m2.record == m.record
    r = gfins.predict(m2, tau_s=[1.0])
    # White noise ASD 1e-6 on the cube: linear PSD gain 1/2, direct ADEV at 1 s from the
    # band-limited white integral (tests in Rust pin the closed forms; here: finite, positive).
    assert 0 < r.linear_acceleration_adev.x[0] < 1e-6
    r2 = pickle.loads(pickle.dumps(r))
    np.testing.assert_array_equal(r2.angular_velocity_asd.y, r.angular_velocity_asd.y)


def test_simulate_equals_the_cli_for_the_same_seed():
    want = cli_json("simulate", "lf", "--duration-s", "500", "--runs", "8", "--seed", "7",
                    "--tau-s", "1,10")
    got = gfins.simulate("lf", duration_s=500, runs=8, seed=7, tau_s=[1, 10])
    same(got.linear_acceleration_adev, want["linear_acceleration_adev"], tol=0.0)
    assert got.seed == 7 and got.diverged_runs == 0 and got.warnings == []


def test_navigation_on_earth_equals_the_cli():
    want = cli_json("predict", "lf", "--gravity", "--no-schuler", "--duration-s", "2000",
                    "--initial-tilt-error-rad", "1e-5", "--tau-s", "1,10")
    got = gfins.predict("lf", duration_s=2000, tau_s=[1, 10], gravity_m_s2=9.80665,
                        schuler=False, initial_tilt_error_rad=1e-5)
    same(got, want)
    assert got.inputs.gravity_m_s2 == 9.80665 and got.inputs.schuler is False
    assert np.all(got.position_error_tilt_p95_m.x <= got.position_error_p95_m.x)
    sim = cli_json("simulate", "lf", "--gravity", "--duration-s", "300", "--runs", "8",
                   "--seed", "2", "--initial-angular-velocity-error-rad-s", "1e-4")
    got = gfins.simulate("lf", duration_s=300, runs=8, seed=2, gravity_m_s2=9.80665,
                         initial_angular_velocity_error_rad_s=1e-4)
    same(got.position_error_p95_m, sim["position_error_p95_m"], tol=0.0)
    with pytest.raises(ValueError, match="initial_tilt_error_rad"):
        gfins.predict("lf", initial_tilt_error_rad=1.0)


SWEEP = {
    "model": "lf",
    "record": {"sample_rate_hz": 1.0, "duration_s": 2000.0},
    "axes": {
        "half_size_m": {"from": 0.05, "to": 1.0, "points": 12, "spacing": "log"},
        "noise_scale": [0.3, 1.0, 3.0],
    },
    "outputs": {"tau_s": [1.0, 100.0]},
}


def test_sweep_equals_the_cli(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text(gfins.sweep_toml(SWEEP))
    r = cli("sweep", str(f), "--format", "json")
    assert r.returncode == 0, r.stderr
    want = json.loads(r.stdout)
    got = gfins.sweep(SWEEP)
    assert list(got) == list(want)
    for k, v in want.items():
        if isinstance(got[k], np.ndarray):
            w = np.array([math.nan if x is None else x for x in v], dtype=float)
            np.testing.assert_array_equal(got[k], w, err_msg=k)
        else:
            assert got[k] == v, k
    assert len(got["half_size_m"]) == 36
    assert gfins.sweep(str(f))["noise_scale"].tolist() == got["noise_scale"].tolist()


def test_sweep_split_across_a_dask_cluster_is_the_single_process_result():
    from dask.distributed import Client, LocalCluster

    base = gfins.sweep(SWEEP)
    halves = SWEEP["axes"]["half_size_m"]
    parts = []
    # One sub-sweep per half-size (the first axis, as the full sweep drew them): the same
    # designs in the same order.
    h = base["half_size_m"][:: len(SWEEP["axes"]["noise_scale"])]
    assert len(h) == halves["points"]
    for x in h:
        s = json.loads(json.dumps(SWEEP))
        s["axes"]["half_size_m"] = [float(x)]
        parts.append(s)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        futures = client.map(gfins.sweep, parts)
        results = client.gather(futures)
    for k in base:
        if isinstance(base[k], np.ndarray):
            joined = np.concatenate([r[k] for r in results])
            np.testing.assert_array_equal(joined, base[k], err_msg=k)
        else:
            assert sum((r[k] for r in results), []) == base[k], k


def test_arguments_are_the_types_they_say(tmp_path):
    # Issue 27, class 11: a truthy string was a Schuler loop, a float a run count, and
    # schuler=False without gravity passed where the CLI refuses --no-schuler.
    for bad in ["off", 0, None]:
        with pytest.raises(TypeError, match="schuler"):
            gfins.predict("lf", gravity_m_s2=9.8, schuler=bad, duration_s=200)
    with pytest.raises(ValueError, match="schuler.*gravity"):
        gfins.predict("lf", schuler=False, duration_s=200)
    for bad in [3.5, "4", True]:
        with pytest.raises(TypeError, match="runs"):
            gfins.simulate("lf", runs=bad, duration_s=100)
    r = gfins.simulate("lf", runs=np.int64(3), seed=2.0, duration_s=100)
    assert r.runs == 3 and r.seed == 2


def test_keys_cannot_inject_toml(tmp_path):
    # A key is written bare or quoted, never as raw text: this one would have opened a
    # [record] table of its own; now it is one (unknown) key of the term.
    key = "exponent = 0.0\n[record]\nsample_rate_hz"
    with pytest.raises(ValueError, match="unknown field") as e:
        gfins.Model.from_terms("w", [{"kind": "power_law", "psd_at_1hz": 1e-12, key: 5.0}])
    # The whole text is one field's name (its newlines shown as spaces), on the term's line.
    assert "unknown field `exponent = 0.0 [record] sample_rate_hz`" in str(e.value)
    with pytest.raises(ValueError, match="axis"):
        gfins.sweep({"model": "lf", "axes": {"noise_scale]\n[record": [1.0]}})
    with pytest.raises(TypeError, match="keys are strings"):
        gfins.Model.from_terms("w", [{1: 2.0}])


def test_a_file_model_is_read_once_and_travels_with_its_text(tmp_path, monkeypatch):
    # A file Model re-read its path at every call and pickled it relative: a worker after
    # chdir failed or read another file. It is now its text and its absolute directory.
    d = tmp_path / "a"
    d.mkdir()
    text = (ROOT / "models" / "lf.toml").read_text()
    (d / "m.toml").write_text(text)
    monkeypatch.chdir(d)
    m = gfins.Model("m.toml")
    want = gfins.predict(m, tau_s=[1, 10]).linear_acceleration_adev.x
    blob = pickle.dumps(m)
    (d / "m.toml").write_text(text.replace("asd_at_1hz", "asd_at_1hz_typo"))
    other = tmp_path / "b"
    other.mkdir()
    monkeypatch.chdir(other)
    back = pickle.loads(blob)
    got = gfins.predict(back, tau_s=[1, 10]).linear_acceleration_adev.x
    assert np.array_equal(got, want)
    assert np.array_equal(gfins.predict(m, tau_s=[1, 10]).linear_acceleration_adev.x, want)
    # Errors in a file model still name the file.
    (other / "bad.toml").write_text("name = 1\n")
    with pytest.raises(ValueError, match="bad.toml"):
        gfins.Model("bad.toml")


def test_long_records_get_the_clis_frequency_points_and_limit():
    # Issue 27, class 13: duration_s=1.6e7 (8e6 bins) built 5 GB of JSON and panicked. The
    # default is the CLI's auto banding (4096 bands above 65 536 bins), and every bin of it
    # is refused by name like the CLI's --frequency-points all.
    with pytest.raises(ValueError, match="frequency_points.*more than the limit of 2 GiB"):
        gfins.predict("lf", duration_s=1.6e7, frequency_points="all", tau_s=[1])
    r = gfins.predict("lf-thermal", duration_s=4e5, tau_s=[1, 10])
    assert len(r.frequency_hz) <= 4096 and r.inputs.frequency_points == 4096
    want = cli_json("predict", "lf-thermal", "--duration-s", "4e5", "--tau-s", "1,10")
    same(r, want)
    few = gfins.predict("lf", frequency_points=50, tau_s=[1])
    assert len(few.frequency_hz) <= 50
    with pytest.raises(ValueError, match="frequency_points"):
        gfins.predict("lf", frequency_points="many")


def test_adev_on_arrays_equals_the_cli_and_allantools(tmp_path):
    # A seeded random walk plus white noise (two noise types), 20 000 samples at 10 Hz.
    rng = np.random.default_rng(4)
    y = np.cumsum(rng.normal(size=20_000)) * 1e-3 + rng.normal(size=20_000)
    f = tmp_path / "y.csv"
    np.savetxt(f, y, fmt="%.17g")  # one number per line, every digit
    want = cli_json("adev", str(f), "--sample-rate-hz", "10")
    got = gfins.adev(y, 10.0)
    assert isinstance(got, gfins.Adev)
    tau, dev, lo, hi, edf, alpha = got  # unpacks in the documented order
    assert np.array_equal(tau, np.array(want["tau_s"]))
    np.testing.assert_allclose(dev, want["adev"], rtol=1e-12)
    for k in ("adev_lo", "adev_hi", "edf", "noise_alpha"):
        w = np.array([np.nan if v is None else v for v in want[k]], dtype=float)
        np.testing.assert_allclose(getattr(got, k), w, rtol=1e-12, err_msg=k)
    # Plain lists and integer arrays are numbers too; explicit τ and confidence.
    two = gfins.adev(list(y), 10.0, tau_s=[0.1, 1.0, 10.0], confidence=0.95)
    w = cli_json("adev", str(f), "--sample-rate-hz", "10", "--tau-s", "0.1,1,10",
                 "--confidence", "0.95")
    np.testing.assert_allclose(two.adev_hi, w["adev_hi"], rtol=1e-12)
    assert gfins.adev(np.arange(100), 1.0).adev.shape == (5,)
    allantools = pytest.importorskip("allantools")
    t2, ad, _, _ = allantools.oadev(y, rate=10.0, data_type="freq", taus=tau)
    assert np.array_equal(t2, tau)
    np.testing.assert_allclose(dev, ad, rtol=1e-10)


def test_adev_errors_are_the_libraries_messages():
    y = np.ones(100)
    y[2] = np.nan
    with pytest.raises(ValueError, match="sample 3 is not a finite number"):
        gfins.adev(y, 1.0)
    with pytest.raises(ValueError, match="tau_s.*outside what the record supports"):
        gfins.adev(np.ones(100), 1.0, tau_s=[1000.0])
    with pytest.raises(ValueError, match="sample_rate_hz"):
        gfins.adev(np.ones(100), 0.0)
    with pytest.raises(ValueError, match="confidence"):
        gfins.adev(np.ones(100), 1.0, confidence=1.5)
    with pytest.raises(TypeError, match="1-D"):
        gfins.adev(np.ones((10, 10)), 1.0)
    with pytest.raises(TypeError, match="real numbers"):
        gfins.adev(np.array(["a", "b"]), 1.0)


def test_a_prepared_predictor_answers_designs_as_predict_does(tmp_path):
    # One engine, many designs: each budget equals the CLI's predict of that design to 1e-11
    # (the prepared engine rescales the unit spectrum, the leakage by k⁴, where the CLI scales
    # the model first: the leakage's last digits move, by 6e-12 at most here), and each
    # summary equals the CLI's numbers to 1e-12.
    p = gfins.Predictor("lf", duration_s=2000, tau_s=[1, 10, 100])
    for h, k in [(0.1, 1.0), (0.4, 3.0), (1.0, 0.3)]:
        want = cli_json(
            "predict", "lf", "--duration-s", "2000", "--tau-s", "1,10,100",
            "--half-size-m", str(h), "--noise-scale", str(k),
        )
        b = p.budget(half_size_m=h, noise_scale=k)
        same(b, want, tol=1e-11)
        s = p.summary(half_size_m=h, noise_scale=k)
        np.testing.assert_array_equal(s.tau_s, want["tau_s"])
        for i, a in enumerate("xyz"):
            np.testing.assert_allclose(
                s.linear_acceleration_adev[i], want["linear_acceleration_adev"][a], rtol=1e-12
            )
            np.testing.assert_allclose(
                s.angular_velocity_adev[i], want["angular_velocity_adev"][a], rtol=1e-12
            )
            reach = want["position_error_p95_reaches_1m_s"][a]
            got = s.position_error_p95_reaches_1m_s[i]
            assert (math.isnan(got) and reach is None) or abs(got - reach) <= 1e-12 * reach
        assert s.warnings == want["warnings"]
        assert s.linear_analysis_valid_until_s is None
        # The dominant contributor per axis and τ: the budget's largest Allan variance.
        for i, a in enumerate("xyz"):
            for j in range(len(s.tau_s)):
                best = max(
                    want["contributions"],
                    key=lambda c: c["linear_acceleration_avar"][a][j],
                )
                assert s.linear_acceleration_dominant[i][j] == best["name"]
    # An array whose sensors name models: the engine is prepared for them.
    cube = (ROOT / "arrays" / "cube.toml").read_text().split("[[sensor]]")
    hybrid = cube[0] + "".join(
        "[[sensor]]" + part.rstrip() + ('\nmodel = "hf"\n\n' if i in (1, 4) else "\n\n")
        for i, part in enumerate(cube[1:])
    )
    f = tmp_path / "hybrid.toml"
    f.write_text(hybrid)
    p = gfins.Predictor("lf", array=str(f), duration_s=500, tau_s=[1, 10])
    want = cli_json(
        "predict", "lf", "--array", str(f), "--duration-s", "500", "--tau-s", "1,10",
        "--half-size-m", "0.2",
    )
    same(p.budget(half_size_m=0.2), want)
    # On Earth, the domain of the linear analysis.
    p = gfins.Predictor("hf", duration_s=30, gravity_m_s2=9.80665, tau_s=[0.1, 1])
    want = cli_json(
        "predict", "hf", "--duration-s", "30", "--gravity", "--tau-s", "0.1,1",
    )
    s = p.summary()
    z = want["linear_analysis_valid_until_s"]["z"]
    assert z is not None and abs(s.linear_analysis_valid_until_s[2] - z) <= 1e-12 * z
    with pytest.raises(ValueError, match="noise_scale"):
        p.summary(noise_scale=-1.0)


def test_the_contributions_add_up_to_the_total():
    # The budget by contributor: the contributions' PSDs add up to the total's squared ASD
    # bin by bin, their Allan variances to the squared deviations τ by τ (to 1e-9: only the
    # sums' rounding separates them, 3e-15 measured).
    b = gfins.predict("lf", duration_s=2000)
    names = [c.name for c in b.contributions]
    assert names == ["read-out floor", "excess", "leakage"], names
    for a in "xyz":
        for total, key in [
            (b.linear_acceleration_asd, "linear_acceleration_psd"),
            (b.angular_velocity_asd, "angular_velocity_psd"),
        ]:
            s = sum(getattr(getattr(c, key), a) for c in b.contributions if hasattr(c, key))
            np.testing.assert_allclose(s, getattr(total, a) ** 2, rtol=1e-9)
        s = sum(c.linear_acceleration_avar.__dict__[a] for c in b.contributions)
        np.testing.assert_allclose(s, b.linear_acceleration_adev.__dict__[a] ** 2, rtol=1e-9)


def _series_file(tmp_path, y, name="y.csv"):
    f = tmp_path / name
    np.savetxt(f, y, fmt="%.17g")  # one number per line, every digit
    return f


def test_psd_and_lpsd_on_arrays_equal_the_cli(tmp_path):
    # White plus a random walk, 8192 samples at 10 Hz; the same samples to both.
    rng = np.random.default_rng(7)
    y = rng.normal(size=8192) * 1e-6 + np.cumsum(rng.normal(size=8192)) * 1e-8
    f = _series_file(tmp_path, y)
    want = cli_json("psd", str(f), "--sample-rate-hz", "10", "--segment-s", "40")
    got = gfins.psd(y, 10.0, segment_s=40)
    assert isinstance(got, gfins.Psd)
    # The same estimator on the same samples: only the text round trip (17 digits) differs.
    np.testing.assert_array_equal(got.frequency_hz, want["frequency_hz"])
    np.testing.assert_allclose(got.psd, want["psd"], rtol=1e-12)
    np.testing.assert_allclose(got.asd, want["asd"], rtol=1e-12)
    whole = gfins.psd(list(y), 10.0)  # default: one segment, the whole series
    assert whole.frequency_hz.shape == (4097,)
    want = cli_json("psd", str(f), "--sample-rate-hz", "10", "--log-frequency", "60",
                    "--window", "kaiser", "--psll-db", "150", "--averages", "20")
    got = gfins.lpsd(y, 10.0, points=60, window="kaiser", psll_db=150, averages=20)
    assert isinstance(got, gfins.Lpsd)
    lp = want  # the report's LPSD fields are at its top level
    np.testing.assert_allclose(got.frequency_hz, lp["frequency_hz"], rtol=1e-12)
    for k in ("psd", "resolution_hz", "enbw_hz", "segment_len", "averages"):
        np.testing.assert_allclose(getattr(got, k), lp[k], rtol=1e-12, err_msg=k)
    std = np.array([np.nan if v is None else v for v in lp["psd_std"]], dtype=float)
    np.testing.assert_allclose(got.psd_std, std, rtol=1e-12)
    assert got.overlap == lp["overlap"]
    # One-sided Parseval on the Welch estimate of white noise: the PSD's integral is the
    # variance within the estimate's scatter (8192 samples, 40 s segments: ~2 %).
    w = rng.normal(size=8192)
    p = gfins.psd(w, 10.0, segment_s=40)
    df = p.frequency_hz[1] - p.frequency_hz[0]
    assert abs(np.sum(p.psd) * df / np.var(w) - 1) < 0.05


def test_fit_on_arrays_equals_the_cli(tmp_path):
    rng = np.random.default_rng(11)
    y = rng.normal(size=20_000) * 3e-6 + np.cumsum(rng.normal(size=20_000)) * 2e-9
    f = _series_file(tmp_path, y)
    model = tmp_path / "fit.toml"
    want = cli_json("fit", str(f), "--sample-rate-hz", "10", "--bootstrap", "30", "--seed", "5",
                    "--terms", "white,random-walk", "-o", str(model))
    got = gfins.fit(y, 10.0, terms=["white", "random-walk"], bootstrap=30, seed=5)
    assert isinstance(got, gfins.Fit)
    for c in want["coefficients"]:
        mine = got.coefficients[c["term"]]
        for k in ("value", "sigma", "bootstrap_bias"):
            assert mine[k] == pytest.approx(c[k], rel=1e-12, abs=1e-300), (c["term"], k)
        assert mine["resolved"] == c["resolved"] and mine["symbol"] == c["symbol"]
    np.testing.assert_allclose(got.adev_fit, want["adev_fit"], rtol=1e-12)
    assert got.chi2 == pytest.approx(want["chi2"], rel=1e-12)
    # The fitted model is the CLI's model file: the same PSD on the same record.
    fr = np.logspace(-3, np.log10(5.0), 40)
    np.testing.assert_allclose(got.model.psd(fr).psd, gfins.Model(str(model)).psd(fr).psd,
                               rtol=1e-12)
    # White samples of standard deviation σ at fs have σ_A(τ) = σ/√(fs·τ): N = σ/√fs (the
    # bootstrap's 1σ is ~1 % here; 5 % leaves room for the random walk's share).
    assert got.coefficients["white"]["value"] == pytest.approx(3e-6 / np.sqrt(10), rel=0.05)
    # From an Allan-deviation table, as `gfins fit --from-adev`.
    a = gfins.adev(y, 10.0)
    table = tmp_path / "adev.csv"
    with open(table, "w") as fh:
        fh.write("tau_s,adev,edf\n")
        for t, d, e in zip(a.tau_s, a.adev, a.edf):
            fh.write(f"{float(t)!r},{float(d)!r},{float(e)!r}\n")
    want = cli_json("fit", "--from-adev", str(table), "--terms", "white,random-walk")
    got = gfins.fit(tau_s=a.tau_s, adev=a.adev, edf=a.edf, terms=["white", "random-walk"])
    for c in want["coefficients"]:
        assert got.coefficients[c["term"]]["value"] == pytest.approx(c["value"], rel=1e-12)
        assert got.coefficients[c["term"]]["sigma"] == pytest.approx(c["sigma"], rel=1e-12)
    assert got.uncertainty == want["uncertainty"] == "covariance"


def test_model_psd_is_predicts_accelerometer_spectrum():
    want = cli_json("predict", "lf")
    f = np.array(want["frequency_hz"])
    got = gfins.Model("lf").psd(f)
    np.testing.assert_allclose(np.sqrt(got.psd), want["accelerometer_asd"], rtol=1e-12)
    total = sum(got.components.values())
    np.testing.assert_allclose(total, got.psd, rtol=1e-12)
    # The band: LF's record is 1 Hz, so nothing above 0.5 Hz; shapes follow f_hz.
    two = gfins.Model("lf").psd([[0.1, 0.6], [0.2, 0.3]])
    assert two.psd.shape == (2, 2) and two.psd[0, 1] == 0.0
    with pytest.raises(ValueError, match="f_hz"):
        gfins.Model("lf").psd([np.nan])
    with pytest.raises(ValueError, match="sample_rate_hz and duration_s"):
        gfins.Model.from_terms("w", [{"kind": "power_law", "asd_at_1hz": 1e-6,
                                      "exponent": 0.0}]).psd([1.0])


def test_analysis_errors_are_the_libraries_messages():
    y = np.ones(100)
    with pytest.raises(ValueError, match="invalid segment_s: must be between 2"):
        gfins.psd(y, 1.0, segment_s=1000)
    with pytest.raises(ValueError, match="invalid segment_s: must be finite"):
        gfins.psd(y, 1.0, segment_s=-1)
    with pytest.raises(ValueError, match="invalid points"):
        gfins.lpsd(y, 1.0, points=1)
    with pytest.raises(ValueError, match="invalid window"):
        gfins.lpsd(y, 1.0, window="boxcar")
    with pytest.raises(ValueError, match="invalid averages: must be >= 0"):
        gfins.lpsd(y, 1.0, averages=-3)
    with pytest.raises(ValueError, match="sample_rate_hz"):
        gfins.fit(np.random.default_rng(1).normal(size=1000))
    with pytest.raises(ValueError, match="unknown term `bogus`"):
        gfins.fit(np.ones(1000), 1.0, terms=["bogus"])
    with pytest.raises(ValueError, match="not both"):
        gfins.fit(np.ones(1000), 1.0, tau_s=[1.0], adev=[1.0])
    with pytest.raises(ValueError, match="invalid bootstrap: a bootstrap needs at least 10"):
        gfins.fit(np.random.default_rng(1).normal(size=1000), 1.0, bootstrap=5)
    with pytest.raises(TypeError, match="1-D"):
        gfins.psd(np.ones((3, 3)), 1.0)


@pytest.mark.parametrize("stack", ["kalibr", "vins", "openvins"])
def test_budget_to_kalibr_is_the_clis_file(stack):
    # The same budget's file as `gfins predict --format STACK`, to the byte; Kalibr's is read
    # with its consumer's parser (PyYAML) and holds the four densities.
    b = gfins.predict("hf", array="tetra12")
    assert isinstance(b, gfins.Budget) and "_json" not in b.keys()
    for fit, inflate in (("bound", 1.0), ("least-squares", 3.0)):
        got = b.to_kalibr(stack, fit=fit, inflate=inflate)
        args = ["predict", "hf", "--array", "tetra12", "--format", stack, "--kalibr-fit", fit]
        if inflate != 1.0:
            args += ["--kalibr-inflate", "3"]
        r = cli(*args)
        assert r.returncode == 0, r.stderr
        assert got == r.stdout, (stack, fit)
    if stack == "kalibr":
        yaml = pytest.importorskip("yaml")
        d = yaml.safe_load(b.to_kalibr())
        for k in ("accelerometer_noise_density", "accelerometer_random_walk",
                  "gyroscope_noise_density", "gyroscope_random_walk"):
            assert d[k] > 0
    p = gfins.Predictor("hf", array="tetra12")
    assert p.budget().to_kalibr(stack) == b.to_kalibr(stack)
    with pytest.raises(ValueError, match="invalid inflate"):
        b.to_kalibr(stack, inflate=0.5)
    with pytest.raises(ValueError, match="unknown fit `median`"):
        b.to_kalibr(stack, fit="median")
    with pytest.raises(ValueError, match="unknown stack"):
        b.to_kalibr("ros")


def test_tolerance_equals_the_cli_for_the_same_seed():
    # HF on Earth, 200 s, all three tolerances, 60 draws: every key of the CLI's JSON.
    args = ["tolerance", "hf", "--gravity", "--duration-s", "200", "--misalignment-rad", "1e-4",
            "--misplacement-m", "1e-4", "--scale-factor-ppm", "100", "--draws", "60",
            "--seed", "3", "--tau-s", "1,10"]
    want = cli_json(*args)
    got = gfins.tolerance("hf", duration_s=200, misalignment_rad=1e-4, misplacement_m=1e-4,
                          scale_factor_ppm=100, draws=60, seed=3, tau_s=[1, 10],
                          gravity_m_s2=9.80665)
    same(got, want, tol=0.0)
    with pytest.raises(ValueError, match="tolerances"):
        gfins.tolerance("hf", gravity_m_s2=9.80665)
    with pytest.raises(ValueError, match="invalid draws: must be >= 0"):
        gfins.tolerance("hf", draws=-1, misalignment_rad=1e-4, gravity_m_s2=9.80665)


def test_the_package_is_typed_and_the_stub_matches_the_native_module():
    # `py.typed` and `_gfins.pyi` are installed with the package; every function and class
    # of the native module has a stub, every stub's parameters are the function's own
    # (PyO3 records them in `__text_signature__`), and no stub names a function that is gone.
    import ast
    import inspect

    pkg = Path(gfins.__file__).parent
    assert (pkg / "py.typed").exists()
    tree = ast.parse((pkg / "_gfins.pyi").read_text())
    stubs = {n.name: n for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    native = {
        n for n in dir(gfins._gfins)
        if not n.startswith("_") and n not in ("bundled_models", "bundled_arrays")
    }
    # `Inputs` is the stub's name for the dict every design call takes, not a native object.
    assert native | {"Inputs"} == set(stubs), native ^ set(stubs)
    for name, node in stubs.items():
        if isinstance(node, ast.FunctionDef):
            want = list(inspect.signature(getattr(gfins._gfins, name)).parameters)
            assert [a.arg for a in node.args.args] == want, name
    for cls_name, names in (("Predictor", ("summary", "budget")),
                            ("BudgetData", ("imu_yaml", "json"))):
        methods = {m.name: m for m in stubs[cls_name].body if isinstance(m, ast.FunctionDef)}
        for name in names:
            want = list(inspect.signature(getattr(getattr(gfins._gfins, cls_name), name)).parameters)
            assert [a.arg for a in methods[name].args.args] == want, name
    # The dict every design call takes has exactly the keys `_inputs` builds.
    fields = [n.target.id for n in stubs["Inputs"].body if isinstance(n, ast.AnnAssign)]
    assert fields == list(gfins._inputs("lf")), fields


def test_budgets_simulations_and_sweeps_as_xarray_and_pandas(monkeypatch):
    xr = pytest.importorskip("xarray")
    pd = pytest.importorskip("pandas")
    b = gfins.predict("lf", tau_s=[1, 10, 100])
    ds = b.to_xarray()
    assert isinstance(ds, xr.Dataset)
    assert ds["linear_acceleration_adev"].dims == ("axis", "tau_s")
    assert ds["linear_acceleration_asd"].dims == ("axis", "frequency_hz")
    assert ds["position_error_p95_m"].dims == ("axis", "time_s")
    np.testing.assert_array_equal(ds["linear_acceleration_adev"].sel(axis="y"),
                                  b.linear_acceleration_adev.y)
    np.testing.assert_array_equal(ds["tau_s"], b.tau_s)
    assert ds["linear_acceleration_asd"].attrs["units"] == "m/s^2/sqrt(Hz)"
    assert ds["angular_velocity_adev"].attrs["units"] == "rad/s"
    assert ds["orientation_error_p95_rad"].attrs["units"] == "rad"
    assert ds.attrs["inputs_sample_rate_hz"] == 1.0 and ds.attrs["inputs_duration_s"] == 1e4
    # The contributors along their own dimension: their PSDs add up to the total's (the
    # budget's contract, to 1e-9 as in the Rust tests).
    power = ds["contribution_linear_acceleration_psd"].sum("contributor")
    np.testing.assert_allclose(power, ds["linear_acceleration_asd"] ** 2, rtol=1e-9)
    assert list(ds["contributor"].values) == [c.name for c in b.contributions]
    s = gfins.simulate("lf", duration_s=1000, runs=8, seed=2)
    assert isinstance(s, gfins.Simulation)
    sd = s.to_xarray()
    np.testing.assert_array_equal(sd["position_error_p95_m"].sel(axis="z"),
                                  s.position_error_p95_m.z)
    assert sd.attrs["seed"] == 2 and sd.attrs["runs"] == 8
    t = gfins.sweep(SWEEP)
    assert isinstance(t, gfins.SweepTable) and t.axes == ["half_size_m", "noise_scale"]
    df = t.to_pandas()
    assert isinstance(df, pd.DataFrame) and len(df) == 36
    np.testing.assert_array_equal(df["noise_scale"].to_numpy(), t["noise_scale"])
    grid = t.to_xarray()
    assert grid["linear_acceleration_adev_x_tau_100s"].dims == ("half_size_m", "noise_scale")
    row = 7
    at = grid["angular_velocity_adev_x_tau_1s"].sel(
        half_size_m=t["half_size_m"][row], noise_scale=t["noise_scale"][row])
    assert float(at) == t["angular_velocity_adev_x_tau_1s"][row]
    assert pickle.loads(pickle.dumps(t)).axes == t.axes
    # A missing optional package is an ImportError that names it.
    import importlib

    real = importlib.import_module

    def missing(name, *a, **k):
        if name == "xarray":
            raise ImportError("No module named 'xarray'")
        return real(name, *a, **k)

    monkeypatch.setattr(importlib, "import_module", missing)
    with pytest.raises(ImportError, match="pip install xarray"):
        b.to_xarray()


def test_files_are_written_by_the_librarys_toml_writer():
    # The package had its own TOML writer, which wrote a name beyond the Basic Multilingual
    # Plane as JSON's surrogate escapes ("\ud83d\ude00"), text that TOML refuses. Files are
    # now written by gfins::toml_text, the writer `gfins fit` uses.
    m = gfins.Model.from_terms(
        "probe \U0001F600",
        [{"kind": "power_law", "asd_at_1hz": 1e-6, "exponent": 0.0, "component": "floor \u00e9"}],
    )
    assert m.name == "probe \U0001F600"
    with pytest.raises(ValueError, match=r"invalid term\[0\]\.asd_at_1hz: must be finite"):
        gfins.Model.from_terms("w", [{"kind": "power_law", "asd_at_1hz": float("nan")}])
    text = gfins.sweep_toml({"model": "lf", "axes": {"noise_scale": np.array([1.0, 2.0])}})
    assert text == 'model = "lf"\n\n[axes]\nnoise_scale = [1.0, 2.0]\n'
