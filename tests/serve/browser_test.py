"""Drives `gfins serve`'s page in headless Chromium (Debian's chromium and chromium-driver,
through Selenium; nothing is downloaded at run time).

Checks: the page loads and draws; moving the half-size slider with the keyboard and choosing
another array change the chart and the numbers, which equal `gfins plot predict`'s SVG and
`gfins predict`'s JSON; two designs go side by side; the contributors' chart is `plot predict
--budget`'s; a model file picked from disk gives that file's numbers; a bad duration shows the
command line's one-line message. Measures the redraw
time (control change to chart and numbers drawn) over slider moves for the paper's LF and HF
records. Saves screenshots and a JSON summary in ARTEFACTS (default target/serve-artefacts).

    GFINS_BIN=target/release/gfins python tests/serve/browser_test.py
"""

import json
import os
import statistics
import subprocess
import sys
import time

from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys
from selenium.webdriver.support.ui import Select, WebDriverWait

BIN = os.environ.get("GFINS_BIN", "target/release/gfins")
ARTEFACTS = os.environ.get("ARTEFACTS", "target/serve-artefacts")
# The redraw budget the issue sets for the paper's records on this 2-core machine, ms. The
# median over the slider moves is held to it (one slow move on a shared machine is noise; the
# slowest is reported).
REDRAW_BUDGET_MS = 150.0
MOVES = 12


def start_server():
    p = subprocess.Popen([BIN, "serve", "--port", "0"], stdout=subprocess.PIPE, text=True)
    line = p.stdout.readline()
    url = line.split("open ")[1].split(" ")[0]
    return p, url


def cli_json(args):
    out = subprocess.run([BIN, "predict", *args, "--format", "json"], check=True,
                         capture_output=True, text=True)
    return json.loads(out.stdout)


def cli_error(args):
    out = subprocess.run([BIN, "predict", *args, "--format", "json"], capture_output=True,
                         text=True)
    assert out.returncode != 0, args
    return out.stderr.strip().splitlines()[-1]


def driver():
    o = webdriver.ChromeOptions()
    o.binary_location = "/usr/bin/chromium"
    for a in ["--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1440,1100",
              "--disable-dev-shm-usage"]:
        o.add_argument(a)
    return webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=o)


def redraws(d):
    return d.execute_script("return window.gfinsRedraws")


def wait_redraw(d, before, timeout=30):
    WebDriverWait(d, timeout).until(lambda d: redraws(d) > before)
    # Later events of the same change (a slider's several inputs) settle.
    time.sleep(0.05)
    WebDriverWait(d, timeout).until(
        lambda d: d.execute_script("return document.getElementById('status').textContent")
        != "computing…")


def cells(d):
    """The numbers table: {(key, tau): text}."""
    out = {}
    for td in d.find_elements(By.CSS_SELECTOR, "#numbers_table td[data-key]"):
        out[(td.get_attribute("data-key"), float(td.get_attribute("data-tau")))] = td.text
    return out


def check_numbers(d, args):
    """The page's numbers equal `gfins predict`'s (as the page formats them)."""
    b = cli_json(args)
    got = cells(d)
    assert got, "no numbers on the page"
    for (key, tau), text in got.items():
        i = min(range(len(b["tau_s"])), key=lambda j: abs(b["tau_s"][j] - tau))
        want = b[key]["x"][i]
        assert abs(float(text) / want - 1) < 5e-4, (key, tau, text, want)
    return got


def chart(d):
    """The chart on the page: its SVG text and the options it was asked for."""
    return d.execute_script("return window.gfinsChart")


def check_chart(d, tmp):
    """The chart on the page is the one `gfins plot predict` draws for its options."""
    c = chart(d)
    assert c and c["svg"].startswith("<svg"), "no chart drawn"
    opts = dict(c["options"])
    args = ["plot", "predict", *opts.pop("model").split(",")]
    for k, v in opts.items():
        flag = "--" + k.replace("_", "-")
        args += [flag] if v == "true" else [f"{flag}={v}"]
    out = os.path.join(tmp, "chart.svg")
    subprocess.run([BIN, *args, "-o", out], check=True, capture_output=True)
    with open(out) as f:
        assert f.read() == c["svg"], ("the page's chart is not plot predict's", args)
    return c["svg"]


def slider_moves(d, model, summary):
    sel = Select(d.find_element(By.ID, "model"))
    if sel.first_selected_option.get_attribute("value") != model:
        n = redraws(d)
        sel.select_by_value(model)
        wait_redraw(d, n)
    times = []
    slider = d.find_element(By.ID, "half_size_m_r")
    for k in range(MOVES):
        n = redraws(d)
        slider.send_keys(Keys.ARROW_RIGHT if k % 2 == 0 else Keys.ARROW_LEFT)
        wait_redraw(d, n)
        times.append(d.execute_script("return window.gfinsLastRedrawMs"))
    summary[f"redraw_ms_{model}"] = {
        "median": statistics.median(times), "max": max(times), "moves": len(times),
        "all": [round(t, 1) for t in times]}
    print(f"{model}: redraw median {statistics.median(times):.0f} ms, max {max(times):.0f} ms "
          f"over {len(times)} slider moves")
    assert statistics.median(times) <= REDRAW_BUDGET_MS, (model, times)


def main():
    os.makedirs(ARTEFACTS, exist_ok=True)
    server, url = start_server()
    d = driver()
    summary = {"url": url}
    try:
        d.get(url)
        WebDriverWait(d, 30).until(lambda d: redraws(d) >= 1)
        wait_redraw(d, 0)
        assert "gfins design explorer" in d.title
        err = d.find_element(By.ID, "error")
        assert not err.is_displayed(), err.text
        first = check_numbers(d, ["lf"])
        src0 = check_chart(d, ARTEFACTS)
        cmd = d.find_element(By.ID, "command").text
        assert cmd.startswith("gfins predict lf"), cmd

        # The half-size slider, moved with the keyboard.
        slider = d.find_element(By.ID, "half_size_m_r")
        n = redraws(d)
        for _ in range(10):
            slider.send_keys(Keys.ARROW_RIGHT)
        wait_redraw(d, n)
        half = d.find_element(By.ID, "half_size_m").get_attribute("value")
        assert float(half) != 0.25, half
        moved = check_numbers(d, ["lf", "--half-size-m", half])
        assert moved != first, "the numbers did not change with the half-size"
        src1 = check_chart(d, ARTEFACTS)
        assert src1 != src0, "the chart did not change with the half-size"
        assert f"--half-size-m {half}" in d.find_element(By.ID, "command").text

        # Another array.
        n = redraws(d)
        Select(d.find_element(By.ID, "array")).select_by_value("tetra12")
        wait_redraw(d, n)
        on_tetra = check_numbers(d, ["lf", "--array", "tetra12", "--half-size-m", half])
        assert on_tetra != moved, "the numbers did not change with the array"
        assert check_chart(d, ARTEFACTS) != src1, "the chart did not change with the array"
        d.save_screenshot(os.path.join(ARTEFACTS, "explorer.png"))

        # Two designs side by side.
        d.find_element(By.ID, "pin").click()
        WebDriverWait(d, 30).until(
            lambda d: len(d.find_elements(By.CSS_SELECTOR, "#designs figure")) == 1)
        n = redraws(d)
        Select(d.find_element(By.ID, "array")).select_by_value("cube")
        wait_redraw(d, n)
        d.find_element(By.ID, "pin").click()
        WebDriverWait(d, 30).until(
            lambda d: len(d.find_elements(By.CSS_SELECTOR, "#designs figure")) == 2)
        rows = d.find_elements(By.CSS_SELECTOR, "#compare_table tr")
        assert len(rows) >= 3, len(rows)

        # The budget by contributor: `plot predict --budget`'s chart.
        n = redraws(d)
        d.find_element(By.ID, "tab_contrib").click()
        wait_redraw(d, n)
        assert chart(d)["options"].get("budget") == "true"
        check_chart(d, ARTEFACTS)
        n = redraws(d)
        d.find_element(By.ID, "tab_budget").click()
        wait_redraw(d, n)

        # A model file picked from disk: sent as text (POST), the numbers those of the file.
        root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
        hf = os.path.join(root, "models", "hf.toml")
        n = redraws(d)
        d.find_element(By.ID, "model_file").send_keys(hf)
        wait_redraw(d, n)
        assert not err.is_displayed(), err.text
        check_numbers(d, [hf, "--half-size-m", half])
        assert d.find_element(By.ID, "command").text.startswith("gfins predict model.toml")
        n = redraws(d)
        d.execute_script("const f = document.getElementById('model_file'); f.value = '';"
                         "f.dispatchEvent(new Event('change'))")
        wait_redraw(d, n)
        check_numbers(d, ["lf", "--half-size-m", half])

        # A refused input: the command line's message on the page.
        box = d.find_element(By.ID, "duration_s")
        n = redraws(d)
        box.send_keys("-5", Keys.TAB)
        wait_redraw(d, n)
        WebDriverWait(d, 10).until(lambda d: err.is_displayed())
        want = cli_error(["lf", "--half-size-m", half, "--duration-s", "-5"])
        assert err.text == want, (err.text, want)
        summary["error_shown"] = err.text
        d.save_screenshot(os.path.join(ARTEFACTS, "explorer-error.png"))
        n = redraws(d)
        box.clear()
        box.send_keys(Keys.TAB)
        d.execute_script("document.getElementById('duration_s').dispatchEvent(new Event('change'))")
        wait_redraw(d, n)
        WebDriverWait(d, 10).until(lambda d: not err.is_displayed())

        # Redraw time over slider moves, the paper's records (LF 1 Hz × 10 000 s, HF 100 Hz ×
        # 500 s).
        for model in ["lf", "hf"]:
            slider_moves(d, model, summary)
        d.save_screenshot(os.path.join(ARTEFACTS, "explorer-hf.png"))
    finally:
        d.quit()
        server.terminate()
        server.wait()
    with open(os.path.join(ARTEFACTS, "browser.json"), "w") as f:
        json.dump(summary, f, indent=1)
    print("browser test: passed;", json.dumps({k: v for k, v in summary.items()
                                                if k.startswith("redraw")}))


if __name__ == "__main__":
    sys.exit(main())
