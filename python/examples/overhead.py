"""The Python binding's own cost on a prepared engine, in one run: 1000 `Predictor.summary`
calls from Python against the same 1000 calls in Rust (`_rust_summary_loop_s`), best of 5
each. Run: `python python/examples/overhead.py` (with gfins installed)."""

import time

import gfins


def main(n=1000, repeats=5):
    p = gfins.Predictor("lf", tau_s=[1.0, 10.0, 100.0])
    p.summary(half_size_m=0.3, noise_scale=2.0)  # first use: the record's eigenvalues
    py_best = rust_best = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        for _ in range(n):
            p.summary(half_size_m=0.3, noise_scale=2.0)
        py_best = min(py_best, time.perf_counter() - t)
        rust_best = min(rust_best, p._engine._rust_summary_loop_s(0.3, None, 2.0, n))
    print(f"Python: {py_best / n * 1e6:.1f} us a summary; Rust: {rust_best / n * 1e6:.1f} us; "
          f"the binding's cost: {(py_best - rust_best) / n * 1e6:.1f} us a call "
          f"(LF record, {n} calls, best of {repeats})")


if __name__ == "__main__":
    main()
