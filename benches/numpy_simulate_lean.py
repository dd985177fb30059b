"""The simulator's computation as a lean, vectorised numpy Monte Carlo, for a side-by-side
timing with gfins (the peer issue 23 names: "a lean vectorised numpy Monte Carlo of the same
steps").

The same work per realization as `gfins simulate` at rest and as benches/numpy_simulate.py,
written for numpy's speed rather than with the per-call peers: realizations in batches of
BATCH, the six sensors' coloured noise drawn as Fourier coefficients in float32 and shaped by
one inverse real FFT of L = 4N per sensor (scipy.fft, float32, both cores), the record its first
N samples (as gfins does); then the cube estimator (one matrix product), the trapezoidal
integrations (cumulative sums) of angular velocity, orientation, velocity and position, the
centripetal correction, the one-segment Hann periodogram of the six acceleration errors
(scipy.fft), overlapping Allan deviations (cumulative sums) of the linear acceleration and
angular velocity errors at gfins' default tau list, and |position| and |orientation| errors at
~120 log-spaced output times.

usage: python numpy_simulate_lean.py FS_HZ DURATION_S PSD_EXPONENT RUNS
Prints one JSON line: {"seconds": ..., "runs": ..., "seconds_per_run": ...}.
"""
import json
import os
import sys
import time

import numpy as np
import scipy.fft as sf

from numpy_simulate import setup  # the same cube, tau lags and output times

BATCH = 10


def main():
    fs = float(sys.argv[1])
    T = float(sys.argv[2])
    exponent = float(sys.argv[3])  # PSD ~ f^exponent
    runs = int(sys.argv[4])
    workers = os.cpu_count() or 1
    n, dt, ell, E, ms, out_idx = setup(fs, T)
    L = 4 * n
    f = np.arange(L // 2 + 1) * fs / L
    # A power law from 1/T up (the level is immaterial to the timing).
    inband = f >= 1 / T
    sigma = np.zeros(L // 2 + 1, dtype=np.float32)
    sigma[inband] = (1e-6 * f[inband] ** (exponent / 2)).astype(np.float32)
    window = np.hanning(n)
    s2 = np.sum(window ** 2)

    def trap(x):
        c = np.zeros_like(x)
        np.cumsum(0.5 * dt * (x[..., 1:] + x[..., :-1]), axis=-1, out=c[..., 1:])
        return c

    def oadev(y):
        # y: (..., n) -> (..., len(ms))
        x = np.zeros(y.shape[:-1] + (n + 1,))
        np.cumsum((y - y.mean(axis=-1, keepdims=True)) * dt, axis=-1, out=x[..., 1:])
        res = []
        for m in ms:
            d2 = x[..., 2 * m:] - 2 * x[..., m:-m] + x[..., :-2 * m]
            res.append(np.mean(d2 * d2, axis=-1) / (2 * (m * dt) ** 2))
        return np.stack(res, axis=-1)

    t0 = time.perf_counter()
    rng = np.random.default_rng(1)
    psd_acc = 0.0
    avs_acc = 0.0
    stored_acc = 0.0
    done = 0
    while done < runs:
        b = min(BATCH, runs - done)
        z = rng.standard_normal((b, 6, L // 2 + 1, 2), dtype=np.float32)
        spec = (z[..., 0] + 1j * z[..., 1]) * sigma
        noise = sf.irfft(spec, n=L, axis=-1, workers=workers)[..., :n].astype(np.float64)
        est = np.einsum("ks,bsn->bkn", E, noise)
        w = trap(est[:, 3:])
        lin = est[:, :3] + ell * np.stack([w[:, 1] * w[:, 2], w[:, 0] * w[:, 2], w[:, 0] * w[:, 1]], axis=1)
        errs = np.concatenate([lin, est[:, 3:]], axis=1)
        spec_e = sf.rfft(errs * window, axis=-1, workers=workers)
        psd_acc = psd_acc + np.sum(np.abs(spec_e) ** 2, axis=0) * (2 / (fs * s2))
        avs_acc = avs_acc + np.sum(oadev(np.concatenate([lin, w], axis=1)))
        pos = trap(trap(lin))
        theta = trap(w)
        stored_acc = stored_acc + np.sum(np.abs(np.concatenate([pos, theta], axis=1)[..., out_idx]))
        done += b
    dt_run = time.perf_counter() - t0
    print(json.dumps({"seconds": dt_run, "runs": runs, "seconds_per_run": dt_run / runs,
                      "samples": n, "batch": BATCH, "workers": workers,
                      "checksum": float(np.sum(psd_acc)) + float(avs_acc) + float(stored_acc)}))


if __name__ == "__main__":
    main()
