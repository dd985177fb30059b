"""The simulator's computation written with numpy, for a side-by-side timing with gfins.

Same work per realization as `gfins simulate` at rest: six coloured-noise sensor records
(colorednoise.powerlaw_psd_gaussian, the peer named in the issue), the cube estimator, the
trapezoidal integrations (numpy cumulative sums) of angular velocity, orientation, velocity and
position, the centripetal correction, scipy's Welch PSD (Hann, one segment = the record) of the
six acceleration errors, overlapping Allan deviations (numpy cumulative sums) of the linear
acceleration and angular velocity errors at the same tau list, and the stored |position| and
|orientation| errors at the output times.

usage: python numpy_simulate.py FS_HZ DURATION_S PSD_EXPONENT RUNS
Prints one JSON line: {"seconds": ..., "runs": ..., "seconds_per_run": ...}.
"""
import json
import sys
import time

import numpy as np
import scipy.signal as ss
import colorednoise


def setup(fs, T):
    """What both numpy peers share: samples, step, the cube (half-size 0.25 m) and its
    estimator, the Allan lags of gfins' default tau list, the ~120 log-spaced output indices."""
    n = int(round(fs * T))
    dt = 1.0 / fs
    l = 0.25
    r = np.array([[0, 0, -1], [0, -1, 0], [-1, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]) * l
    u = np.array([[1, 1, 0], [1, 0, 1], [0, 1, 1], [0, -1, 1], [-1, 0, 1], [-1, 1, 0]]) / np.sqrt(2)
    E = np.linalg.pinv(np.hstack([u, np.cross(r, u)]))
    taus = []
    d = 10 ** np.floor(np.log10(dt))
    while d <= T / 4 * 10:
        for m in (1, 2, 5):
            t = d * m
            if dt * (1 - 1e-9) <= t <= T / 4 * (1 + 1e-9):
                taus.append(t)
        d *= 10
    ms = sorted(set(int(round(t * fs)) for t in taus))
    out_idx = np.unique(np.round((n - 1) ** (np.arange(121) / 120)).astype(int))
    out_idx = out_idx[out_idx >= 1]
    return n, dt, l, E, ms, out_idx


def main():
    fs = float(sys.argv[1])
    T = float(sys.argv[2])
    beta = -float(sys.argv[3])  # colorednoise: PSD ~ f^-beta
    runs = int(sys.argv[4])
    n, dt, l, E, ms, out_idx = setup(fs, T)

    def trap(x):
        c = np.zeros_like(x)
        c[..., 1:] = np.cumsum(0.5 * dt * (x[..., 1:] + x[..., :-1]), axis=-1)
        return c

    def oadev(y):
        x = np.concatenate([[0.0], np.cumsum(y - y.mean()) * dt])
        res = []
        for m in ms:
            d2 = x[2 * m:] - 2 * x[m:-m] + x[:-2 * m]
            res.append(np.mean(d2 * d2) / (2 * (m * dt) ** 2))
        return res

    t0 = time.perf_counter()
    rng = np.random.default_rng(1)
    psd_acc = 0
    for _ in range(runs):
        # Generated on four times the record and cut, as gfins does (the record is then neither
        # periodic nor biased at its lowest frequencies by the wrap-around).
        noise = np.stack([colorednoise.powerlaw_psd_gaussian(beta, 4 * n, random_state=rng)[:n] for _ in range(6)])
        est = E @ noise
        w = trap(est[3:])
        lin = est[:3] + l * np.stack([w[1] * w[2], w[0] * w[2], w[0] * w[1]])
        errs = np.vstack([lin, est[3:]])
        f, p = ss.welch(errs, fs=fs, window="hann", nperseg=n, axis=-1)
        psd_acc = psd_acc + p
        avs = [oadev(errs[i]) for i in range(3)] + [oadev(w[i]) for i in range(3)]
        pos = trap(trap(lin))
        theta = trap(w)
        stored = np.abs(np.vstack([pos, theta])[:, out_idx])
    dt_run = time.perf_counter() - t0
    print(json.dumps({"seconds": dt_run, "runs": runs, "seconds_per_run": dt_run / runs,
                      "samples": n, "checksum": float(np.sum(psd_acc)) + float(np.sum(stored)) + float(np.sum(avs))}))


if __name__ == "__main__":
    main()
