"""The Python binding's own cost, each in one run, Python against the same Rust work:

1. 500 `Predictor.summary` calls from Python against the same 500 calls in Rust
   (`_rust_summary_loop_s`), best of 15 each, interleaved;
2. `gfins.predict("lf")` and `gfins.predict("hf")` (numpy results built from the Rust buffers)
   against the same predict in Rust (`_rust_predict_loop_s`: the design read, the engine, the
   banding), best of 9 loops each;
3. a 10 000-design study as a Python loop over `Predictor.summary` against `gfins.sweep` of
   the same designs, both on one thread (`RAYON_NUM_THREADS=1`, set here before gfins loads).

Run: `python python/examples/overhead.py` (with gfins installed)."""

import os
import time

os.environ.setdefault("RAYON_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import gfins  # noqa: E402


def best(f, repeats):
    b = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        f()
        b = min(b, time.perf_counter() - t)
    return b


def summary_overhead(n=500, repeats=15):
    p = gfins.Predictor("lf", tau_s=[1.0, 10.0, 100.0])
    p.summary(half_size_m=0.3, noise_scale=2.0)  # first use: the record's eigenvalues
    py_best = rust_best = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        for _ in range(n):
            p.summary(half_size_m=0.3, noise_scale=2.0)
        py_best = min(py_best, time.perf_counter() - t)
        rust_best = min(rust_best, p._engine._rust_summary_loop_s(0.3, None, 2.0, n))
    print(f"summary: Python {py_best / n * 1e6:.1f} us a call; Rust {rust_best / n * 1e6:.1f} us;"
          f" the binding's cost {(py_best - rust_best) / n * 1e6:.1f} us a call "
          f"(LF record, {n} calls, best of {repeats})")


def predict_ratio(model, n, repeats=9):
    inputs = gfins._inputs(model)
    gfins.predict(model)  # warm-up
    def loop():
        for _ in range(n):
            gfins.predict(model)  # each result dropped before the next, as in the Rust loop

    py = best(loop, repeats) / n
    rust = min(gfins._gfins._rust_predict_loop_s(inputs, "auto", n) for _ in range(repeats)) / n
    print(f"gfins.predict({model!r}): Python {py * 1e3:.2f} ms; Rust {rust * 1e3:.2f} ms; "
          f"ratio {py / rust:.2f} ({n} calls a loop, best of {repeats})")


def study_ratio(repeats=3):
    sizes = np.geomspace(0.05, 1.0, 100)
    scales = np.geomspace(0.1, 10.0, 100)
    spec = {
        "model": "lf",
        "axes": {"half_size_m": [float(h) for h in sizes],
                 "noise_scale": [float(k) for k in scales]},
        "outputs": {"tau_s": [1.0, 10.0, 100.0]},
    }

    def loop():
        p = gfins.Predictor("lf", tau_s=[1.0, 10.0, 100.0])
        return [p.summary(half_size_m=h, noise_scale=k) for h in sizes for k in scales]

    py = best(loop, repeats)
    sw = best(lambda: gfins.sweep(spec), repeats)
    print(f"10 000 designs (LF, cube size x noise scale, one thread): Python loop over "
          f"Predictor.summary {py:.2f} s; gfins.sweep {sw:.2f} s; ratio {py / sw:.2f} "
          f"(best of {repeats})")


if __name__ == "__main__":
    summary_overhead()
    predict_ratio("lf", 20)
    predict_ratio("hf", 10)
    study_ratio()
