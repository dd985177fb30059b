"""Load test of `gfins serve` on loopback: REQUESTS requests from CLIENTS concurrent clients
(each on its own keep-alive connection) over a mix of designs, as the explorer and scripts
send them. Bounded: it stops by itself after the requests or DEADLINE_S, whichever is first
(the deadline is a failure). Every answer must be the one expected (200 with JSON, SVG or
CSV; 400 with a one-line error for the refused requests of the mix); any other is a failure.

Reports the latency p50/p99 (ms), the throughput and the server's peak resident memory
(VmHWM), and writes them to ARTEFACTS/load.json.

    GFINS_BIN=target/release/gfins python tests/serve/load_test.py
"""

import http.client
import json
import os
import random
import statistics
import subprocess
import sys
import threading
import time
import urllib.parse

BIN = os.environ.get("GFINS_BIN", "target/release/gfins")
ARTEFACTS = os.environ.get("ARTEFACTS", "target/serve-artefacts")
REQUESTS = int(os.environ.get("REQUESTS", "2000"))
CLIENTS = int(os.environ.get("CLIENTS", "32"))
DEADLINE_S = 600.0
SEED = 1

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def mix(rng):
    """One request of the mix: (method, path, body or None, expected status)."""
    model = rng.choice(["lf", "lf", "hf", "lf-thermal"])
    array = rng.choice(["cube", "cube", "tetra12", "face12"])
    q = {"model": model, "array": array,
         "half_size_m": f"{rng.choice([0.05, 0.1, 0.2, 0.25, 0.3, 0.5, 1.0]):g}",
         "noise_scale": f"{rng.choice([0.5, 1, 2]):g}"}
    if rng.random() < 0.2:
        q["gravity"] = "true"
    kind = rng.random()
    if kind < 0.45:
        q["frequency_points"] = "64"
        return "GET", "/api/predict?" + urllib.parse.urlencode(q), None, 200
    if kind < 0.75:
        return "GET", "/api/chart/predict.svg?" + urllib.parse.urlencode(q), None, 200
    if kind < 0.82:
        return "GET", "/api/files?" + urllib.parse.urlencode(q), None, 200
    if kind < 0.87:
        q["format"] = "csv"
        q["frequency_points"] = "256"
        return "GET", "/api/predict?" + urllib.parse.urlencode(q), None, 200
    if kind < 0.92:
        with open(os.path.join(ROOT, "models", "hf.toml")) as f:
            body = {"model_toml": f.read(), "half_size_m": 0.2, "frequency_points": 64}
        return "POST", "/api/predict", json.dumps(body).encode(), 200
    # Refused: a bad size, a file path, an unknown option, a record too large.
    bad = rng.choice([{"half_size_m": "-1"}, {"model": "/etc/passwd"}, {"warp": "9"},
                      {"sample_rate_hz": "1e6", "duration_s": "1e6"}])
    q.update(bad)
    return "GET", "/api/predict?" + urllib.parse.urlencode(q), None, 400


def peak_kib(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmHWM:"):
                return int(line.split()[1])
    return None


def main():
    os.makedirs(ARTEFACTS, exist_ok=True)
    server = subprocess.Popen([BIN, "serve", "--port", "0"], stdout=subprocess.PIPE, text=True)
    host, port = server.stdout.readline().split("http://")[1].split("/")[0].split(":")
    rng = random.Random(SEED)
    work = [mix(rng) for _ in range(REQUESTS)]
    lock = threading.Lock()
    latencies, failures = [], []
    next_i = [0]
    start = time.monotonic()

    def client():
        conn = http.client.HTTPConnection(host, int(port), timeout=120)
        while True:
            with lock:
                i = next_i[0]
                next_i[0] += 1
            if i >= len(work) or time.monotonic() - start > DEADLINE_S:
                break
            method, path, body, want = work[i]
            t = time.monotonic()
            try:
                headers = {"content-type": "application/json"} if body else {}
                conn.request(method, path, body=body, headers=headers)
                r = conn.getresponse()
                data = r.read()
                ms = (time.monotonic() - t) * 1e3
                ok = r.status == want
                if ok and want == 400:
                    err = json.loads(data)["error"]
                    ok = bool(err) and "\n" not in err
                elif ok:
                    media = r.getheader("content-type", "")
                    ok = (data[:1] == b"{" and "json" in media) or \
                         (data[:4] == b"<svg" and "svg" in media) or \
                         ("csv" in media and data.startswith(b"quantity,"))
                with lock:
                    latencies.append(ms)
                    if not ok:
                        failures.append((path[:120], r.status, data[:200]))
            except Exception as e:  # noqa: BLE001 - any failure of a request is reported
                with lock:
                    failures.append((path[:120], "exception", repr(e)))
                conn.close()
                conn = http.client.HTTPConnection(host, int(port), timeout=120)
        conn.close()

    threads = [threading.Thread(target=client) for _ in range(CLIENTS)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    wall = time.monotonic() - start
    peak = peak_kib(server.pid)
    server.terminate()
    server.wait()
    lat = sorted(latencies)
    summary = {
        "requests": len(lat), "clients": CLIENTS, "seed": SEED, "failures": len(failures),
        "wall_s": round(wall, 2), "requests_per_s": round(len(lat) / wall, 1),
        "p50_ms": round(statistics.median(lat), 1),
        "p99_ms": round(lat[min(len(lat) - 1, int(0.99 * len(lat)))], 1),
        "max_ms": round(lat[-1], 1),
        "server_peak_rss_mib": round(peak / 1024, 1) if peak else None,
        "cores": os.cpu_count(),
    }
    with open(os.path.join(ARTEFACTS, "load.json"), "w") as f:
        json.dump({"summary": summary, "failures": failures[:20]}, f, indent=1)
    print("load test:", json.dumps(summary))
    for f in failures[:10]:
        print("failure:", f)
    if failures or len(lat) < REQUESTS:
        print(f"load test: FAILED ({len(failures)} failures, {len(lat)}/{REQUESTS} answered)")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
