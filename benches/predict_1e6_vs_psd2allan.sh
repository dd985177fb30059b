#!/usr/bin/env bash
# The whole `gfins predict` process on a 1e6-bin record (white model, fs 1 Hz, T 2e6 s,
# 100 log-spaced tau from 1 s to 1e6 s, table output) against allantools' `psd2allan` on a
# 1e6 + 1-point grid (its own timing of PSD -> ADEV alone, 19 tau), run in turn, pair by pair,
# so that the machine's drift moves both. Prints each pair, the medians and their ratio.
#
#   bash ../shared/peers/setup.sh && cargo build --release && bash benches/predict_1e6_vs_psd2allan.sh [RUNS]
set -euo pipefail
runs=${1:-9}
here=$(cd "$(dirname "$0")/.." && pwd)
gfins=${GFINS_BIN:-$here/target/release/gfins}
python=${PEERS_PYTHON:-/tmp/gfins-peers-venv/bin/python}
bench=${PEER_BENCH:-$here/../shared/peers/peer_bench.py}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
printf 'name = "white"\nprovenance = "benches/predict_1e6_vs_psd2allan.sh"\n[[term]]\nkind = "power_law"\nasd_at_1hz = 1e-6\nexponent = 0.0\n' > "$dir/white.toml"
taus=$("$python" -c "import numpy as np; print(','.join(repr(float(t)) for t in np.logspace(0, 6, 100)))")
for _ in $(seq "$runs"); do
  "$python" - "$gfins" "$dir/white.toml" "$taus" <<'PY'
import subprocess, sys, time
t = time.perf_counter()
subprocess.run([sys.argv[1], "predict", sys.argv[2], "--sample-rate-hz", "1", "--duration-s", "2e6",
                "--tau-s", sys.argv[3]], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
print(f"{time.perf_counter() - t:.4f}", end=" ")
PY
  "$python" "$bench" psd2allan 1000001 | "$python" -c "import json, sys; print(json.load(sys.stdin)['seconds'])"
done | "$python" -c "
import sys, statistics as st
rows = [tuple(map(float, l.split())) for l in sys.stdin if l.strip()]
for g, p in rows:
    print(f'gfins predict {g:.3f} s   psd2allan {p:.3f} s   ratio {p / g:.1f}')
g = st.median(r[0] for r in rows); p = st.median(r[1] for r in rows)
print(f'median: gfins predict {g:.3f} s, psd2allan {p:.3f} s; ratio of the medians {p / g:.1f}, '
      f'median of the ratios {st.median(r[1] / r[0] for r in rows):.1f} ({len(rows)} pairs)')"
