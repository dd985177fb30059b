"""A large sweep mapped over a Dask cluster: one sub-sweep per value of the first axis, run on
the workers, concatenated in order — exactly the single-process table (the test
`python/tests/test_gfins.py` checks it). Run: `python python/examples/dask_sweep.py`."""

import json

import numpy as np
from dask.distributed import Client, LocalCluster

import gfins

SPEC = {
    "model": "lf",
    "axes": {
        "half_size_m": {"from": 0.05, "to": 1.0, "points": 50, "spacing": "log"},
        "noise_scale": {"from": 0.1, "to": 10.0, "points": 200, "spacing": "log"},
    },
    "outputs": {"tau_s": [1.0, 10.0, 100.0]},
}

if __name__ == "__main__":
    # The first axis' values exactly as the full sweep draws them (a one-point sweep).
    first = gfins.sweep({**SPEC, "axes": {"half_size_m": SPEC["axes"]["half_size_m"]}})
    parts = []
    for h in first["half_size_m"]:
        s = json.loads(json.dumps(SPEC))
        s["axes"]["half_size_m"] = [float(h)]
        parts.append(s)
    with LocalCluster(n_workers=2, threads_per_worker=1) as cluster, Client(cluster) as client:
        results = client.gather(client.map(gfins.sweep, parts))
    table = {k: np.concatenate([r[k] for r in results]) if isinstance(results[0][k], np.ndarray)
             else sum((r[k] for r in results), []) for k in results[0]}
    print(f"{len(table['half_size_m'])} designs on {len(parts)} tasks")
