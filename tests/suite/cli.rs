//! The command-line tool: contracts (JSON keys, formats) and one test per kind of bad input.

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use predicates::prelude::*;

pub fn gfins() -> Command {
    Command::cargo_bin("gfins").unwrap()
}

pub fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

const WHITE: &str = "name = \"white\"\nprovenance = \"test\"\n[record]\nsample_rate_hz = 1.0\n\
                     duration_s = 256.0\n[[term]]\nkind = \"power_law\"\nasd_at_1hz = 1e-3\nexponent = 0.0\n";

/// Runs and expects success (the stderr in the message otherwise); its stdout.
pub fn succeeds<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> String {
    let out = gfins().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{:?}: {}",
        args.iter().map(|a| a.as_ref()).collect::<Vec<_>>(),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// Runs and expects failure with a one-line message containing every `needle`.
pub fn fails(args: &[&str], needles: &[&str]) {
    let out = gfins().args(args).output().unwrap();
    assert!(!out.status.success(), "{args:?} succeeded");
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{args:?}: not one line: {err}"
    );
    for n in needles {
        assert!(err.contains(n), "{args:?}: `{n}` not in: {err}");
    }
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn predict_lf_table_summary() {
    gfins()
        .args(["predict", "models/lf.toml"])
        .assert()
        .success()
        .stdout(predicate::str::contains("linear acceleration ADEV"))
        .stdout(predicate::str::contains("leakage crossover"))
        // 1.193e-7 m/s² at τ = 1 s (one sample at 1 Hz), as models/lf.toml's provenance states (1.19e-7).
        .stdout(predicate::str::is_match(r"(?m)^\s+1\s+1\.193e-7").unwrap());
}

#[test]
fn predict_json_contract() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.json");
    gfins()
        .args([
            "predict", "lf", "--tau-s", "1,10,100", "--format", "json", "-o",
        ])
        .arg(&out)
        .assert()
        .success()
        .stdout("");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let n = v["frequency_hz"].as_array().unwrap().len();
    assert_eq!(n, 5000);
    assert_eq!(v["accelerometer_asd"].as_array().unwrap().len(), n);
    for key in [
        "angular_acceleration_asd",
        "angular_velocity_asd",
        "linear_acceleration_asd",
        "linear_acceleration_direct_asd",
        "linear_acceleration_leakage_asd",
    ] {
        for axis in ["x", "y", "z"] {
            assert_eq!(v[key][axis].as_array().unwrap().len(), n, "{key}.{axis}");
        }
    }
    assert_eq!(v["tau_s"], serde_json::json!([1.0, 10.0, 100.0]));
    for key in ["linear_acceleration_adev", "angular_velocity_adev"] {
        for axis in ["x", "y", "z"] {
            assert_eq!(v[key][axis].as_array().unwrap().len(), 3, "{key}.{axis}");
        }
    }
    let inputs = &v["inputs"];
    assert_eq!(inputs["sample_rate_hz"], 1.0);
    assert_eq!(inputs["duration_s"], 10000.0);
    assert_eq!(inputs["leakage"], "finite-record");
    assert_eq!(inputs["model_file"], "lf");
    assert!(inputs["array"]["sensors"].as_array().unwrap().len() == 6);
    // The paper's LF angular-velocity ADEV at 1 s, read off its log plot (~1e-5): ±30 %, as in
    // engine::bundled_models_meet_the_papers_reported_values.
    let w1 = v["angular_velocity_adev"]["x"][0].as_f64().unwrap();
    assert!((w1 / 1e-5 - 1.0).abs() < 0.3, "{w1}");
}

#[test]
fn predict_csv_and_overrides() {
    let dir = tempfile::tempdir().unwrap();
    let m = write(dir.path(), "w.toml", WHITE);
    let out = gfins()
        .arg("predict")
        .arg(&m)
        .args([
            "--sample-rate-hz",
            "100",
            "--duration-s",
            "10",
            "--half-size-m",
            "0.5",
        ])
        .args(["--leakage", "stationary"])
        .args(["--format", "csv", "--tau-s", "2"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), "quantity,axis,x_name,x,value,unit");
    // 500 bins: accelerometer, its one component + 5 spectra × 3 axes, and 3 Allan
    // quantities × 3 axes × 1 τ.
    // … the position and velocity bounds (95 %, median, direct 95 % each) and the orientation
    // bound at the output times, and the single-record
    // intervals and EDFs of two Allan quantities (6 × 3 axes × 1 τ).
    let times = gfins::Record::new(100.0, 10.0)
        .unwrap()
        .output_indices()
        .len();
    assert_eq!(
        lines.count(),
        2 * 500 + 5 * 3 * 500 + 9 + 7 * 3 * times + 18
    );
    // Linear direct ADEV for white G₀ = 1e-6 at τ = 2 s: √(G₀/2 / (2τ)); the 50 Hz band edge
    // removes 3/(2π²τ·50) = 1.5e-3 of the variance and the leakage (∝ G₀²) adds < 1e-4: 1 %.
    let row = text
        .lines()
        .find(|l| l.starts_with("linear_acceleration_adev,x,tau_s,2"))
        .unwrap();
    let v: f64 = row.split(',').nth(4).unwrap().parse().unwrap();
    assert!((v / (0.5e-6f64 / 4.0).sqrt() - 1.0).abs() < 0.01, "{v}");
}

#[test]
fn predict_with_array_file() {
    let dir = tempfile::tempdir().unwrap();
    let mut text = String::from("name = \"cube from file\"\n");
    let l = 0.25;
    for (r, u) in [
        ([0.0, 0.0, -l], [1.0, 1.0, 0.0]),
        ([0.0, -l, 0.0], [1.0, 0.0, 1.0]),
        ([-l, 0.0, 0.0], [0.0, 1.0, 1.0]),
        ([l, 0.0, 0.0], [0.0, -1.0, 1.0]),
        ([0.0, l, 0.0], [-1.0, 0.0, 1.0]),
        ([0.0, 0.0, l], [-1.0, 1.0, 0.0]),
    ] {
        text += &format!("[[sensor]]\nposition_m = {r:?}\naxis = {u:?}\n");
    }
    let a = write(dir.path(), "a.toml", &text);
    let from_file = gfins()
        .args(["predict", "lf", "--array"])
        .arg(&a)
        .output()
        .unwrap();
    let cube = gfins().args(["predict", "lf"]).output().unwrap();
    assert!(from_file.status.success());
    let strip = |o: &[u8]| {
        String::from_utf8(o.to_vec())
            .unwrap()
            .lines()
            .skip(3)
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(strip(&from_file.stdout), strip(&cube.stdout));
    // Bad arrays.
    let five: String = text
        .split("[[sensor]]")
        .take(6)
        .collect::<Vec<_>>()
        .join("[[sensor]]");
    let a5 = write(dir.path(), "a5.toml", &five);
    fails(
        &["predict", "lf", "--array", a5.to_str().unwrap()],
        &["a5.toml", "6 sensors"],
    );
    let flat = text.replace("[0.0, 1.0, 1.0]", "[0.0, 0.0, 0.0]");
    let af = write(dir.path(), "af.toml", &flat);
    fails(
        &["predict", "lf", "--array", af.to_str().unwrap()],
        &["af.toml", "axis"],
    );
    let mut parallel = String::new();
    for i in 0..6 {
        parallel += &format!(
            "[[sensor]]\nposition_m = [{}.0, 0.0, 0.0]\naxis = [0.0, 0.0, 1.0]\n",
            i
        );
    }
    let ap = write(dir.path(), "ap.toml", &parallel);
    fails(
        &["predict", "lf", "--array", ap.to_str().unwrap()],
        &["condition number"],
    );
    let extra = text.replacen("axis =", "gain = 1.0\naxis =", 1);
    let ae = write(dir.path(), "ae.toml", &extra);
    fails(
        &["predict", "lf", "--array", ae.to_str().unwrap()],
        &["ae.toml:", "gain"],
    );
}

#[test]
fn bad_numbers_on_the_command_line() {
    fails(&["predict", "lf", "--half-size-m", "0"], &["--half-size-m"]);
    fails(
        &["predict", "lf", "--half-size-m", "-1"],
        &["--half-size-m"],
    );
    fails(
        &["predict", "lf", "--half-size-m", "nan"],
        &["--half-size-m"],
    );
    fails(
        &["predict", "lf", "--sample-rate-hz", "0"],
        &["invalid --sample-rate-hz"],
    );
    fails(
        &["predict", "lf", "--sample-rate-hz", "-5"],
        &["invalid --sample-rate-hz"],
    );
    fails(
        &["predict", "lf", "--duration-s", "1"],
        &["duration_s", "2/sample_rate_hz"],
    );
    fails(
        &["predict", "lf", "--tau-s", "20000"],
        &["--tau-s", "record"],
    );
    fails(&["predict", "lf", "--tau-s", "0.1"], &["--tau-s"]);
    fails(&["predict", "lf", "--tau-s", "1,x"], &["--tau-s"]);
    fails(
        &["predict", "lf", "--noise-scale", "0"],
        &["invalid --noise-scale"],
    );
    fails(&["predict", "lf", "--leakage", "sometimes"], &["sometimes"]);
    fails(&["predict", "lf", "--format", "xml"], &["xml"]);
    fails(
        &[
            "predict",
            "lf",
            "--sample-rate-hz",
            "1e6",
            "--duration-s",
            "1e6",
        ],
        &["limit", "--sample-rate-hz"],
    );
    fails(
        &["predict", "lf", "--half-size-m", "1", "--array", "x.toml"],
        &["x.toml"],
    );
    fails(
        &["predict", "/nonexistent/m.toml"],
        &["/nonexistent/m.toml"],
    );
}

#[test]
fn bad_model_files() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        (
            "unknown.toml",
            WHITE.replace("exponent = 0.0", "exponent = 0.0\nslope = 2"),
            vec!["unknown.toml:", "slope"],
        ),
        (
            "both.toml",
            WHITE.replace("asd_at_1hz = 1e-3", "asd_at_1hz = 1e-3\npsd_at_1hz = 1e-6"),
            vec!["both.toml:6: term 1", "exactly one"],
        ),
        (
            "neither.toml",
            WHITE.replace("asd_at_1hz = 1e-3\n", ""),
            vec!["neither.toml", "asd_at_1hz"],
        ),
        (
            "nan.toml",
            WHITE.replace("1e-3", "nan"),
            vec!["nan.toml", "asd_at_1hz"],
        ),
        (
            "inf.toml",
            WHITE.replace("1e-3", "inf"),
            vec!["inf.toml", "asd_at_1hz"],
        ),
        (
            "neg.toml",
            WHITE.replace("asd_at_1hz = 1e-3", "psd_at_1hz = -1e-6"),
            vec!["neg.toml", "psd_at_1hz"],
        ),
        (
            "noname.toml",
            WHITE.replace("name = \"white\"\n", ""),
            vec!["noname.toml", "name"],
        ),
        (
            "syntax.toml",
            WHITE.replace("exponent = 0.0", "exponent = "),
            vec!["syntax.toml:"],
        ),
        (
            "norecord.toml",
            WHITE.replace("[record]\nsample_rate_hz = 1.0\nduration_s = 256.0\n", ""),
            vec!["norecord.toml", "--sample-rate-hz"],
        ),
    ];
    for (name, text, needles) in cases {
        let p = write(d, name, &text);
        fails(&["predict", p.to_str().unwrap()], &needles);
    }
    // Measured spectra: a bad CSV names its own line.
    write(
        d,
        "s.csv",
        "frequency_hz,asd\n0.001,1e-3\n0.5,1e-4\n0.2,1e-5\n",
    );
    let m = write(d, "meas.toml", "name = \"m\"\nprovenance = \"p\"\n[record]\nsample_rate_hz = 1.0\nduration_s = 1000.0\n[[term]]\nkind = \"measured\"\nfile = \"s.csv\"\n");
    fails(&["predict", m.to_str().unwrap()], &["s.csv:4", "increase"]);
    write(d, "s.csv", "frequency_hz,asd\n0.001,1e-3\n0.2,1e-5\n");
    fails(&["predict", m.to_str().unwrap()], &["s.csv", "extrapolate"]);
    write(d, "s.csv", "frequency_hz,asd\n0.001,1e-3\n0.5,-1e-5\n");
    fails(&["predict", m.to_str().unwrap()], &["s.csv:3", "asd"]);
}

#[test]
fn errors_leave_no_output_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o.json");
    fails(
        &[
            "predict",
            "lf",
            "--half-size-m",
            "-1",
            "--format",
            "json",
            "-o",
            out.to_str().unwrap(),
        ],
        &["--half-size-m"],
    );
    assert!(!out.exists());
    // An existing file is left untouched by a failing run.
    std::fs::write(&out, "keep").unwrap();
    fails(
        &[
            "predict",
            "lf",
            "--tau-s",
            "1e9",
            "-o",
            out.to_str().unwrap(),
        ],
        &["--tau-s"],
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "keep");
    // Unwritable destination: error names it, no temporary left behind.
    let bad = dir.path().join("missing-dir").join("o.json");
    fails(
        &["predict", "lf", "-o", bad.to_str().unwrap()],
        &["missing-dir"],
    );
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
        .collect();
    assert!(leftovers.is_empty());
}

#[test]
fn adev_of_nbs14_data() {
    let dir = tempfile::tempdir().unwrap();
    let y = crate::allan::nbs14_1000();
    let plain: String = y.iter().map(|v| format!("{v:.17e}\n")).collect();
    let p = write(dir.path(), "nbs14.txt", &plain);
    let out = gfins()
        .arg("adev")
        .arg(&p)
        .args([
            "--sample-rate-hz",
            "1",
            "--tau-s",
            "1,10,100",
            "--format",
            "json",
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let got: Vec<f64> = v["adev"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    for (g, e) in got.iter().zip([2.922319e-01, 9.159953e-02, 3.241343e-02]) {
        assert!((g / e - 1.0).abs() < 2e-5, "{g} vs {e}");
    }
    // A named column of a CSV with a header.
    let csv: String = std::iter::once("time_s,rate\n".to_string())
        .chain(y.iter().enumerate().map(|(i, v)| format!("{i},{v:.17e}\n")))
        .collect();
    let c = write(dir.path(), "nbs14.csv", &csv);
    gfins()
        .arg("adev")
        .arg(&c)
        .args(["--sample-rate-hz", "1", "--column", "rate", "--tau-s", "10"])
        .assert()
        .success()
        .stdout(predicate::str::contains("9.160e-2"));
    fails(
        &[
            "adev",
            c.to_str().unwrap(),
            "--sample-rate-hz",
            "1",
            "--column",
            "speed",
        ],
        &["nbs14.csv:1", "speed"],
    );
    let bad = write(dir.path(), "bad.txt", "1.0\n2.0\noops\n");
    fails(
        &["adev", bad.to_str().unwrap(), "--sample-rate-hz", "1"],
        &["bad.txt:3", "oops"],
    );
    let nan = write(dir.path(), "nan.txt", "1.0\nNaN\n3.0\n");
    fails(
        &["adev", nan.to_str().unwrap(), "--sample-rate-hz", "1"],
        &["nan.txt:2"],
    );
    fails(
        &[
            "adev",
            p.to_str().unwrap(),
            "--sample-rate-hz",
            "1",
            "--tau-s",
            "600",
        ],
        &["tau"],
    );
    fails(
        &["adev", p.to_str().unwrap(), "--sample-rate-hz", "0"],
        &["--sample-rate-hz"],
    );
}

#[test]
fn models_and_help() {
    gfins()
        .arg("models")
        .assert()
        .success()
        .stdout(predicate::str::contains("lf-thermal"))
        .stdout(predicate::str::contains("models/hf.toml"))
        .stdout(predicate::str::contains("adis16490"))
        .stdout(predicate::str::contains("accelerometer, gyro"))
        .stdout(predicate::str::contains("astrix-ns"));
    for sub in [
        "predict",
        "simulate",
        "check",
        "adev",
        "psd",
        "models",
        "plot",
        "reproduce",
    ] {
        gfins().args([sub, "--help"]).assert().success();
    }
    gfins()
        .args(["predict", "--help"])
        .assert()
        .stdout(predicate::str::contains("in m"))
        .stdout(predicate::str::contains("in Hz"));
}

#[test]
fn simulate_json_contract_and_reproducibility() {
    let dir = tempfile::tempdir().unwrap();
    let run = |threads: &str, name: &str| {
        let out = dir.path().join(name);
        gfins()
            .args([
                "simulate",
                "lf",
                "--duration-s",
                "1000",
                "--runs",
                "20",
                "--seed",
                "7",
            ])
            .args(["--threads", threads, "--format", "json", "-o"])
            .arg(&out)
            .assert()
            .success();
        std::fs::read_to_string(&out).unwrap()
    };
    let a = run("1", "a.json");
    let b = run("2", "b.json");
    assert_eq!(a, b, "output must not depend on --threads");
    let v: serde_json::Value = serde_json::from_str(&a).unwrap();
    for key in [
        "frequency_hz",
        "linear_acceleration_asd",
        "angular_acceleration_asd",
        "tau_s",
        "linear_acceleration_adev",
        "angular_velocity_adev",
        "time_s",
        "position_error_p95_m",
        "orientation_error_p95_rad",
        "seed",
        "runs",
        "inputs",
    ] {
        assert!(!v[key].is_null(), "missing {key}");
    }
    assert_eq!(v["seed"], 7);
    assert_eq!(v["runs"], 20);
    let n = v["time_s"].as_array().unwrap().len();
    for axis in ["x", "y", "z"] {
        assert_eq!(v["position_error_p95_m"][axis].as_array().unwrap().len(), n);
        assert_eq!(
            v["linear_acceleration_asd"][axis].as_array().unwrap().len(),
            501
        );
    }
    assert_eq!(v["inputs"]["settings"]["record"]["duration_s"], 1000.0);
}

#[test]
fn simulate_with_the_paper_motion_and_bad_inputs() {
    gfins()
        .args([
            "simulate",
            "lf",
            "--duration-s",
            "500",
            "--runs",
            "4",
            "--motion",
            "models/motion-paper.toml",
        ])
        .assert()
        .success()
        .stdout(predicate::str::contains("paper Eqs. 12-14"))
        .stdout(predicate::str::contains("seed 1"));
    let dir = tempfile::tempdir().unwrap();
    let m = write(
        dir.path(),
        "m.toml",
        "[[angular_acceleration]]\naxis = \"w\"\namplitude_rad_s2 = 1.0\nfrequency_hz = 0.1\n",
    );
    fails(
        &[
            "simulate",
            "lf",
            "--runs",
            "2",
            "--motion",
            m.to_str().unwrap(),
        ],
        &["m.toml:1", "axis"],
    );
    let m2 = write(
        dir.path(),
        "m2.toml",
        "[[angular_acceleration]]\naxis = \"x\"\namplitude_rad_s2 = 1.0\nfrequency_hz = -2\n",
    );
    fails(
        &[
            "simulate",
            "lf",
            "--runs",
            "2",
            "--motion",
            m2.to_str().unwrap(),
        ],
        &["m2.toml", "frequency_hz"],
    );
    let m3 = write(
        dir.path(),
        "m3.toml",
        "[[angular_acceleration]]\naxis = \"x\"\namplitude = 1.0\nfrequency_hz = 0.1\n",
    );
    fails(
        &[
            "simulate",
            "lf",
            "--runs",
            "2",
            "--motion",
            m3.to_str().unwrap(),
        ],
        &["m3.toml", "amplitude"],
    );
    let m4 = write(
        dir.path(),
        "m4.toml",
        "[[linear_acceleration]]\naxis = \"x\"\namplitude_m_s2 = 1.0\nfrequency_hz = 3.0\n",
    );
    fails(
        &[
            "simulate",
            "lf",
            "--runs",
            "2",
            "--motion",
            m4.to_str().unwrap(),
        ],
        &["Nyquist"],
    );
    fails(&["simulate", "lf", "--runs", "0"], &["runs"]);
    fails(&["simulate", "lf", "--threads", "0"], &["--threads"]);
    fails(
        &["simulate", "lf", "--runs", "2", "--segment-s", "-1"],
        &["--segment-s"],
    );
    fails(
        &["simulate", "lf", "--runs", "2", "--segment-s", "1e6"],
        &["segment"],
    );
    fails(
        &[
            "simulate",
            "lf",
            "--runs",
            "2",
            "--histogram-times-s",
            "1e6",
        ],
        &["--histogram-times-s"],
    );
    fails(
        &["simulate", "lf", "--runs", "2", "--tau-s", "1e5"],
        &["tau"],
    );
    fails(
        &["simulate", "lf", "--runs", "2", "--seed", "-3"],
        &["--seed"],
    );
}

/// Under a rotating motion the linear acceleration carries the motion term, which the position
/// and velocity bounds leave out: predict says so, and check does not compare them (they were
/// 2.6–3.3× low for LF under the paper's motion, 100 runs).
#[test]
fn bounds_under_a_rotating_motion_are_flagged_and_not_checked() {
    let args = [
        "check",
        "lf",
        "--duration-s",
        "2000",
        "--runs",
        "30",
        "--motion",
        "models/motion-paper.toml",
        "--format",
        "json",
    ];
    let out = gfins().args(args).output().unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let warned = v["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .any(|w| w.as_str().unwrap().contains("leave out the motion term"));
    assert!(warned, "{}", v["warnings"]);
    let quantities: Vec<&str> = v["comparisons"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["quantity"].as_str().unwrap())
        .collect();
    assert!(quantities.contains(&"linear_acceleration_adev"));
    assert!(!quantities
        .iter()
        .any(|q| q.starts_with("position_error") || q.starts_with("velocity_error")));
}

#[test]
fn check_passes_and_fails_by_tolerance() {
    let args = ["check", "lf", "--duration-s", "2000", "--runs", "60"];
    // Without gravity the position and velocity bounds are compared too (the leakage
    // included).
    gfins()
        .args(args)
        .assert()
        .success()
        .stdout(predicate::str::contains("PASS"))
        .stdout(predicate::str::contains("position_error_p50 x"))
        .stdout(predicate::str::contains("velocity_error_p95 z"));
    let out = gfins()
        .args(args)
        .args(["--tolerance", "0.001"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert!(stdout.contains("FAIL"));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("check failed") && err.trim_end().lines().count() == 1,
        "{err}"
    );
    fails(
        &["check", "lf", "--runs", "2", "--tolerance", "nan"],
        &["--tolerance"],
    );
    // 30 s at 1 Hz: no band between 5/T and fs/4, no τ between 4/fs and T/16.
    fails(
        &["check", "lf", "--duration-s", "30", "--runs", "2"],
        &["invalid --duration-s", "nothing to compare"],
    );
}

#[test]
fn psd_of_white_data() {
    // 2^14 white samples of σ = 0.5 at 4 Hz: level 2σ²/fs = 0.125; segments of 256 s (1024
    // samples, 31 segments): each bin has relative SE ≈ 1/√31·1.2; averaged over the ~500
    // inner bins below 1 %: 5 % bound.
    let dir = tempfile::tempdir().unwrap();
    let mut rng = crate::util::Rng::new(8);
    let text: String = (0..1 << 14)
        .map(|_| format!("{}\n", 0.5 * rng.normal()))
        .collect();
    let p = write(dir.path(), "w.txt", &text);
    let out = gfins()
        .arg("psd")
        .arg(&p)
        .args([
            "--sample-rate-hz",
            "4",
            "--segment-s",
            "256",
            "--format",
            "json",
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let f = v["frequency_hz"].as_array().unwrap();
    let g = v["psd"].as_array().unwrap();
    assert_eq!(f.len(), 513);
    let inner: Vec<f64> = f
        .iter()
        .zip(g)
        .filter(|(f, _)| f.as_f64().unwrap() > 0.1 && f.as_f64().unwrap() < 1.9)
        .map(|(_, g)| g.as_f64().unwrap())
        .collect();
    let mean = inner.iter().sum::<f64>() / inner.len() as f64;
    assert!((mean / 0.125 - 1.0).abs() < 0.05, "{mean}");
    fails(
        &[
            "psd",
            p.to_str().unwrap(),
            "--sample-rate-hz",
            "4",
            "--segment-s",
            "1e6",
        ],
        &["--segment-s"],
    );
    fails(
        &["psd", "/nonexistent.txt", "--sample-rate-hz", "4"],
        &["/nonexistent.txt"],
    );
}

#[test]
fn predict_with_motion_reports_the_motion_term() {
    let out = gfins()
        .args([
            "predict",
            "lf",
            "--motion",
            "models/motion-paper.toml",
            "--format",
            "json",
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // Figure 10: lines at 20 mHz (x), 10 and 20 mHz (y), 10 mHz (z) — bins 200 and 100 of T = 1e4 s.
    let at = |axis: &str, bin: usize| {
        v["linear_acceleration_motion_asd"][axis][bin - 1]
            .as_f64()
            .unwrap()
    };
    let bg = |axis: &str, bin: usize| at(axis, bin + 20);
    assert!(at("x", 200) > 30.0 * bg("x", 200) && at("x", 100) < 3.0 * bg("x", 100));
    assert!(at("y", 200) > 30.0 * bg("y", 200) && at("y", 100) > 30.0 * bg("y", 100));
    assert!(at("z", 100) > 30.0 * bg("z", 100) && at("z", 200) < 3.0 * bg("z", 200));
    for key in [
        "time_s",
        "position_error_p95_m",
        "orientation_error_p95_rad",
    ] {
        assert!(!v[key].is_null(), "{key}");
    }
    let dir = tempfile::tempdir().unwrap();
    let bad = write(
        dir.path(),
        "w.csv",
        "omega_x_rad_s,omega_y_rad_s,omega_z_rad_s\n0.1,0,0\n0,0,0\n",
    );
    fails(
        &["predict", "lf", "--motion", bad.to_str().unwrap()],
        &["w.csv:2", "rest"],
    );
    let short = write(
        dir.path(),
        "s.csv",
        "omega_x_rad_s,omega_y_rad_s,omega_z_rad_s\n0,0,0\n0.1,0,0\n",
    );
    fails(
        &["predict", "lf", "--motion", short.to_str().unwrap()],
        &["cover"],
    );
    let nocol = write(dir.path(), "n.csv", "omega_x,omega_y\n0,0\n0,0\n");
    fails(
        &["predict", "lf", "--motion", nocol.to_str().unwrap()],
        &["n.csv:1", "omega_x_rad_s"],
    );
}

fn json_of(args: &[&str]) -> serde_json::Value {
    let out = gfins().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// `--frequency-points N` reports, per band, the exact mean of the one-sided PSD over the
/// bins between its edges (recomputed here from the per-bin output), the mean frequency of
/// those bins, and edges that tile the band without gaps; `auto` bands only long records.
#[test]
fn frequency_points_are_exact_band_averages() {
    let dir = tempfile::tempdir().unwrap();
    let m = write(dir.path(), "w.toml", WHITE);
    let m = m.to_str().unwrap();
    let base = ["predict", m, "--duration-s", "3000", "--format", "json"];
    let all = json_of(&[&base[..], &["--frequency-points", "all"]].concat());
    let banded = json_of(&[&base[..], &["--frequency-points", "40"]].concat());
    assert!(all["inputs"]["frequency_points"].is_null());
    assert_eq!(banded["inputs"]["frequency_points"], 40);
    let f_all = floats(&all["frequency_hz"]);
    let f = floats(&banded["frequency_hz"]);
    let lo = floats(&banded["frequency_band_lower_hz"]);
    let hi = floats(&banded["frequency_band_upper_hz"]);
    assert!(f.len() <= 40 && f.len() >= 20, "{} bands", f.len());
    assert!((lo[0] - 0.5 / 3000.0).abs() < 1e-15);
    for i in 1..f.len() {
        assert!((lo[i] - hi[i - 1]).abs() < 1e-12, "gap at band {i}");
    }
    for key in ["angular_velocity_asd", "linear_acceleration_leakage_asd"] {
        let per_bin = floats(&all[key]["x"]);
        let band = floats(&banded[key]["x"]);
        for i in 0..f.len() {
            let idx: Vec<usize> = (0..f_all.len())
                .filter(|&k| f_all[k] > lo[i] && f_all[k] < hi[i])
                .collect();
            let mean_psd = idx.iter().map(|&k| per_bin[k].powi(2)).sum::<f64>() / idx.len() as f64;
            let mean_f = idx.iter().map(|&k| f_all[k]).sum::<f64>() / idx.len() as f64;
            assert!(
                (band[i].powi(2) / mean_psd - 1.0).abs() < 1e-12,
                "{key} band {i}"
            );
            assert!((f[i] / mean_f - 1.0).abs() < 1e-12, "frequency of band {i}");
        }
    }
    // Allan deviations are computed on every bin either way.
    assert_eq!(
        all["linear_acceleration_adev"],
        banded["linear_acceleration_adev"]
    );
    // auto: the paper's HF record (25 000 bins) keeps every bin; 1e5 bins get 4096 bands.
    let auto_short = json_of(&["predict", m, "--duration-s", "50000", "--format", "json"]);
    assert_eq!(floats(&auto_short["frequency_hz"]).len(), 25_000);
    let auto_long = json_of(&["predict", m, "--duration-s", "200000", "--format", "json"]);
    assert_eq!(auto_long["inputs"]["frequency_points"], 4096);
    assert!(floats(&auto_long["frequency_hz"]).len() <= 4096);
    fails(
        &["predict", m, "--frequency-points", "0"],
        &["--frequency-points", "expected a number of bands"],
    );
}

/// Output files are replaced atomically without trusting the path: an existing file keeps its
/// mode, a read-only file, a symbolic link and a device are refused untouched, and no
/// temporary file is left behind.
#[cfg(unix)]
#[test]
fn outputs_keep_modes_and_refuse_links_and_special_files() {
    use std::os::unix::fs::{symlink, PermissionsExt};
    let dir = tempfile::tempdir().unwrap();
    let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
    let kept = write(dir.path(), "kept.txt", "old");
    std::fs::set_permissions(&kept, std::fs::Permissions::from_mode(0o600)).unwrap();
    gfins()
        .args(["predict", "lf", "-o"])
        .arg(&kept)
        .assert()
        .success();
    assert_eq!(mode(&kept), 0o600);
    assert!(std::fs::read_to_string(&kept)
        .unwrap()
        .contains("gfins predict"));

    let target = write(dir.path(), "target.txt", "precious");
    let link = dir.path().join("link.txt");
    symlink(&target, &link).unwrap();
    let ro = write(dir.path(), "ro.txt", "read-only");
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o444)).unwrap();
    for (p, why) in [
        (&link, "symbolic link"),
        (&ro, "read-only"),
        (&PathBuf::from("/dev/null"), "not a regular file"),
    ] {
        fails(
            &["predict", "lf", "-o", p.to_str().unwrap()],
            &[p.to_str().unwrap(), why],
        );
    }
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "precious");
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(std::fs::read_to_string(&ro).unwrap(), "read-only");
    assert_eq!(mode(&ro), 0o444);
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp"))
        .collect();
    assert!(left.is_empty(), "temporary files left: {left:?}");
}

/// The skewed 9-sensor array of tests/suite/estimators.rs as a file (angular feedback).
const SKEW9: &str = "name = \"skew9\"\n\
    [[sensor]]\nposition_m = [0.0, 0.0, -0.25]\naxis = [1.0, 1.0, 0.0]\n\
    [[sensor]]\nposition_m = [0.0, -0.25, 0.0]\naxis = [1.0, 0.0, 1.0]\n\
    [[sensor]]\nposition_m = [-0.25, 0.0, 0.0]\naxis = [0.0, 1.0, 1.0]\n\
    [[sensor]]\nposition_m = [0.25, 0.0, 0.0]\naxis = [0.0, -1.0, 1.0]\n\
    [[sensor]]\nposition_m = [0.0, 0.25, 0.0]\naxis = [-1.0, 0.0, 1.0]\n\
    [[sensor]]\nposition_m = [0.0, 0.0, 0.25]\naxis = [-1.0, 1.0, 0.0]\n\
    [[sensor]]\nposition_m = [0.2, -0.1, 0.25]\naxis = [1.0, 0.2, -0.4]\n\
    [[sensor]]\nposition_m = [-0.15, 0.3, 0.05]\naxis = [0.1, -1.0, 0.3]\n\
    [[sensor]]\nposition_m = [0.05, 0.1, -0.3]\naxis = [0.5, 0.5, 1.0]\n";

#[test]
fn arrays_lists_the_bundled_designs() {
    let out = gfins().args(["arrays"]).output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    for needle in [
        "cube ",
        "tetra12",
        "face12",
        "integrating",
        "tensor",
        "6.928",
        "11.403",
    ] {
        assert!(text.contains(needle), "`{needle}` not in:\n{text}");
    }
    let out = gfins()
        .args(["arrays", "--format", "json", "--half-size-m", "0.5"])
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rows = v.as_array().unwrap();
    assert_eq!(rows.len(), 3);
    // The cube at ℓ = 0.5 m: angular gain 1/(2ℓ²) = 2; linear 1/2.
    assert_eq!(rows[0]["name"], "cube");
    assert!((rows[0]["gains"][3].as_f64().unwrap() - 2.0).abs() < 1e-12);
    assert!((rows[0]["gains"][0].as_f64().unwrap() - 0.5).abs() < 1e-12);
    assert_eq!(rows[1]["estimator"], "tensor");
    assert!(rows[1]["rate_squared_gain"].as_f64().unwrap() > 0.0);
}

#[test]
fn estimator_flag_and_bundled_arrays_on_predict() {
    // A bundled array by name, redrawn at another size, with either estimator.
    let json = |args: &[&str]| -> serde_json::Value {
        let out = gfins()
            .args(args)
            .args(["--format", "json"])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let t = json(&[
        "predict",
        "lf",
        "--array",
        "tetra12",
        "--half-size-m",
        "0.5",
    ]);
    assert_eq!(t["inputs"]["array"]["estimator"], "tensor");
    assert_eq!(t["inputs"]["array"]["name"], "tetra12 (half-size 0.5 m)");
    assert_eq!(t["warnings"], serde_json::json!([]));
    assert_eq!(t["feedback_index"], 0.0);
    let leak = t["linear_acceleration_leakage_asd"]["x"]
        .as_array()
        .unwrap();
    assert!(leak.iter().all(|v| v.as_f64() == Some(0.0)));
    let i = json(&[
        "predict",
        "lf",
        "--array",
        "tetra12",
        "--estimator",
        "integrating",
    ]);
    assert_eq!(i["inputs"]["array"]["estimator"], "integrating");
    // The cube file is the default cube.
    let a = json(&["predict", "lf", "--array", "cube"]);
    let b = json(&["predict", "lf"]);
    assert_eq!(a["linear_acceleration_adev"], b["linear_acceleration_adev"]);
    fails(
        &["predict", "lf", "--estimator", "tensor"],
        &["at least 12 sensors, got 6"],
    );
    fails(
        &[
            "predict",
            "lf",
            "--array",
            "face12",
            "--estimator",
            "kalman",
        ],
        &["--estimator", "\"kalman\""],
    );
    let dir = tempfile::tempdir().unwrap();
    let bad = write(
        dir.path(),
        "e.toml",
        &format!(
            "estimator = \"tensr\"\n{}",
            SKEW9.split_once('\n').unwrap().1
        ),
    );
    fails(
        &["predict", "lf", "--array", bad.to_str().unwrap()],
        &["e.toml:1", "\"tensr\""],
    );
    let skew = write(dir.path(), "skew9.toml", SKEW9);
    fails(
        &[
            "predict",
            "lf",
            "--array",
            skew.to_str().unwrap(),
            "--half-size-m",
            "0.5",
        ],
        &["--half-size-m", "states no half_size_m"],
    );
}

#[test]
fn feedback_above_the_threshold_warns_and_check_exits_3() {
    // The skewed array with white + red noise, 2048 s at 1 Hz: at noise scale 0.15 the
    // feedback index is ≈ 3 (tests/suite/estimators.rs).
    let dir = tempfile::tempdir().unwrap();
    let model = write(
        dir.path(),
        "wr.toml",
        "name = \"white + red\"\nprovenance = \"test\"\n[record]\nsample_rate_hz = 1.0\n\
         duration_s = 2048.0\n[[term]]\nkind = \"power_law\"\nasd_at_1hz = 1e-5\nexponent = 0.0\n\
         [[term]]\nkind = \"power_law\"\nasd_at_1hz = 1e-6\nexponent = -2.0\nf_min_hz = 1e-3\n",
    );
    let skew = write(dir.path(), "skew9.toml", SKEW9);
    let base = [
        model.to_str().unwrap(),
        "--array",
        skew.to_str().unwrap(),
        "--noise-scale",
        "0.15",
    ];
    let out = gfins()
        .arg("predict")
        .args(base)
        .args(["--format", "json"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.starts_with("warning: feedback index"), "{err}");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["warnings"].as_array().unwrap().len(), 1);
    assert!(v["feedback_index"].as_f64().unwrap() > 2.0);

    let out = gfins()
        .arg("simulate")
        .args(base)
        .args(["--runs", "64", "--format", "json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        !text.contains("NaN") && !text.contains("inf"),
        "non-finite output"
    );
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let diverged = v["diverged_runs"].as_u64().unwrap();
    assert!(diverged > 0 && diverged <= 32, "{diverged}");
    assert!(!v["warnings"].as_array().unwrap().is_empty());

    let out = gfins()
        .arg("check")
        .args(base)
        .args(["--runs", "64"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(3));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("OUTSIDE THE ANALYSIS' DOMAIN"), "{text}");
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.trim_end().ends_with("does not test the engine"),
        "{err}"
    );

    // Far above, more than half diverge: one line, exit 1, no output file.
    let o = dir.path().join("o.json");
    let out = gfins()
        .arg("simulate")
        .arg(&model)
        .args(["--array", skew.to_str().unwrap(), "--runs", "16", "-o"])
        .arg(&o)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("simulation diverged"), "{err}");
    assert!(!o.exists());
}

#[test]
fn plots_draw_several_arrays_side_by_side() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("a.svg");
    gfins()
        .args(["plot", "predict", "lf", "--array", "cube,tetra12", "-o"])
        .arg(&svg)
        .assert()
        .success();
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("LF · cube") && text.contains("LF · tetra12"));
    let svg = dir.path().join("c.svg");
    gfins()
        .args([
            "plot",
            "compare",
            "lf",
            "--array",
            "face12,cube",
            "--devices",
            "adis16490",
            "-o",
        ])
        .arg(&svg)
        .assert()
        .success();
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("LF · face12") && text.contains("LF · cube"));
    fails(
        &["plot", "predict", "lf", "--array", "cube,", "-o", "x.svg"],
        &["--array"],
    );
}

#[test]
fn hybrid_array_files_and_common_mode_terms() {
    // Sensors naming their own model (a bundled name or a file next to the array file); the
    // JSON echoes the assignment; a model that cannot be loaded names the array file's line.
    let dir = tempfile::tempdir().unwrap();
    let cube = std::fs::read_to_string("arrays/cube.toml").unwrap();
    let mut parts = cube.split("[[sensor]]");
    let mut text = parts
        .next()
        .unwrap()
        .replace("name = \"cube\"", "name = \"hybrid\"");
    for (i, p) in parts.enumerate() {
        text += "[[sensor]]";
        text += p.trim_end();
        text += if i % 2 == 1 {
            "\nmodel = \"quiet.toml\"\n\n"
        } else {
            "\n\n"
        };
    }
    write(dir.path(), "quiet.toml", WHITE);
    let hybrid = write(dir.path(), "hybrid.toml", &text);
    let out = gfins()
        .args(["predict", "lf", "--format", "json", "--array"])
        .arg(&hybrid)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let sm = &v["inputs"]["sensor_models"];
    assert_eq!(sm["of_sensor"], serde_json::json!([0, 1, 0, 1, 0, 1]));
    assert_eq!(sm["models"].as_array().unwrap().len(), 2);
    let bad = write(
        dir.path(),
        "bad.toml",
        &text.replace("quiet.toml", "nope.toml"),
    );
    fails(
        &["predict", "lf", "--array", bad.to_str().unwrap()],
        &["bad.toml:", "model = \"nope.toml\""],
    );
    // A common-mode fraction outside [0, 1] names the term.
    let m = write(
        dir.path(),
        "cm.toml",
        &format!("{WHITE}common_mode_fraction = 1.5\n"),
    );
    fails(
        &["predict", m.to_str().unwrap()],
        &["cm.toml:", "term 1", "common_mode_fraction", "1.5"],
    );
    // The common mode runs through simulate and check (exit 0: inside the domain).
    let m = write(
        dir.path(),
        "cm.toml",
        &format!("{WHITE}common_mode_fraction = 0.5\n"),
    );
    gfins()
        .args(["check", m.to_str().unwrap(), "--runs", "200"])
        .assert()
        .success();
}

#[test]
fn sweep_command_writes_rows_that_equal_predict() {
    // Two designs through the command line: each CSV row equals `gfins predict --format json`
    // of that design (half-size, noise scale) to 1e-12; JSON has the same columns in order;
    // any thread count writes the same bytes.
    let dir = tempfile::tempdir().unwrap();
    let sweep = write(
        dir.path(),
        "s.toml",
        "model = \"lf\"\narray = \"tetra12\"\n[record]\nsample_rate_hz = 1.0\nduration_s = 2000.0\n\
         [axes]\nhalf_size_m = [0.1, 0.4]\nnoise_scale = [3.0]\n[outputs]\ntau_s = [2.0, 20.0]\n",
    );
    let run = |threads: &str, format: &str| {
        let out = gfins()
            .arg("sweep")
            .arg(&sweep)
            .args(["--threads", threads, "--format", format])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).unwrap()
    };
    let csv = run("1", "csv");
    assert_eq!(csv, run("2", "csv"));
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        &header[..3],
        &[
            "half_size_m",
            "noise_scale",
            "linear_acceleration_adev_x_tau_2s"
        ]
    );
    assert_eq!(header.last(), Some(&"warnings"));
    for (line, half) in lines.zip(["0.1", "0.4"]) {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells[0], half);
        let out = gfins()
            .args(["predict", "lf", "--array", "tetra12", "--half-size-m", half])
            .args([
                "--noise-scale",
                "3",
                "--duration-s",
                "2000",
                "--tau-s",
                "2,20",
            ])
            .args(["--format", "json"])
            .output()
            .unwrap();
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
        for (q, axis, i, tau) in [
            ("linear_acceleration_adev", "x", 0, "2"),
            ("linear_acceleration_adev", "z", 1, "20"),
            ("angular_velocity_adev", "y", 1, "20"),
        ] {
            let got: f64 = cells[col(&format!("{q}_{axis}_tau_{tau}s"))]
                .parse()
                .unwrap();
            let want = v[q][axis][i].as_f64().unwrap();
            assert!(
                (got - want).abs() <= 1e-12 * want,
                "{q} {axis} {tau}: {got} vs {want}"
            );
        }
        let got: f64 = cells[col("position_error_p95_reaches_1m_s_x")]
            .parse()
            .unwrap();
        let want = v["position_error_p95_reaches_1m_s"]["x"].as_f64().unwrap();
        assert!((got - want).abs() <= 1e-12 * want, "{got} vs {want}");
        assert_eq!(
            cells[col("leakage_crossover_hz_x")],
            "",
            "tensor: no crossover"
        );
    }
    let json: serde_json::Value = serde_json::from_str(&run("2", "json")).unwrap();
    let keys: Vec<&String> = json.as_object().unwrap().keys().collect();
    assert_eq!(keys.len(), header.len());
    assert_eq!(json["half_size_m"], serde_json::json!([0.1, 0.4]));
    assert_eq!(
        json["leakage_crossover_hz_y"],
        serde_json::json!([null, null])
    );
    // The sweep file may not be its own output; a bad axis is one line naming file and line.
    fails(
        &[
            "sweep",
            sweep.to_str().unwrap(),
            "-o",
            sweep.to_str().unwrap(),
        ],
        &["--output", "it is the input"],
    );
    let bad = write(
        dir.path(),
        "b.toml",
        "model = \"lf\"\n[axes]\nsize = [1.0]\n",
    );
    fails(
        &["sweep", bad.to_str().unwrap()],
        &["b.toml:3: axes.size", "unknown axis"],
    );
}

#[test]
fn plot_sweep_draws_one_line_per_series() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = write(
        dir.path(),
        "s.toml",
        "model = \"lf\"\n[record]\nsample_rate_hz = 1.0\nduration_s = 1000.0\n[axes]\n\
         noise_scale = [0.1, 10.0]\n\
         half_size_m = { from = 0.01, to = 1.0, points = 9, spacing = \"log\" }\n",
    );
    let table = dir.path().join("t.csv");
    gfins()
        .arg("sweep")
        .arg(&sweep)
        .arg("-o")
        .arg(&table)
        .assert()
        .success();
    let svg = dir.path().join("p.svg");
    gfins()
        .args(["plot", "sweep"])
        .arg(&table)
        .args([
            "--x",
            "half_size_m",
            "--y",
            "angular_velocity_adev_x_tau_10s",
        ])
        .args(["--series", "noise_scale", "-o"])
        .arg(&svg)
        .assert()
        .success();
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("noise_scale = 0.1") && text.contains("noise_scale = 10"));
    let t = table.to_str().unwrap();
    // Another axis varies along x: an error, not a zigzag.
    fails(
        &[
            "plot",
            "sweep",
            t,
            "--x",
            "half_size_m",
            "--y",
            "angular_velocity_adev_x_tau_10s",
            "-o",
            "x.svg",
        ],
        &["several rows have half_size_m = 0.01", "--series"],
    );
    fails(
        &[
            "plot", "sweep", t, "--x", "size", "--y", "warnings", "-o", "x.svg",
        ],
        &["invalid --x", "no column \"size\""],
    );
    fails(
        &[
            "plot",
            "sweep",
            t,
            "--x",
            "warnings",
            "--y",
            "half_size_m",
            "-o",
            "x.svg",
        ],
        &["invalid --x", "not a number"],
    );
}

#[test]
fn plot_sweep_heatmap_with_colour_bar_and_contour() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = write(
        dir.path(),
        "s.toml",
        "model = \"lf\"\n[record]\nsample_rate_hz = 1.0\nduration_s = 1000.0\n[axes]\n\
         noise_scale = { from = 0.1, to = 10.0, points = 6, spacing = \"log\" }\n\
         half_size_m = { from = 0.05, to = 1.0, points = 5, spacing = \"log\" }\n\
         [outputs]\ntau_s = [10.0]\n",
    );
    let table = dir.path().join("t.csv");
    gfins()
        .arg("sweep")
        .arg(&sweep)
        .arg("-o")
        .arg(&table)
        .assert()
        .success();
    let svg = dir.path().join("h.svg");
    let t = table.to_str().unwrap();
    let x = dir.path().join("x.svg");
    let x = x.to_str().unwrap();
    gfins()
        .args([
            "plot",
            "sweep",
            t,
            "--x",
            "half_size_m",
            "--y",
            "noise_scale",
        ])
        .args([
            "--heatmap",
            "linear_acceleration_adev_x_tau_10s",
            "--contour",
            "1e-6",
            "-o",
        ])
        .arg(&svg)
        .assert()
        .success();
    let text = std::fs::read_to_string(&svg).unwrap();
    // 30 cells, a colour bar labelled with the column, the contour in the legend.
    assert!(text.matches("linear_acceleration_adev_x_tau_10s").count() >= 2);
    assert!(text.contains("= 1e-6"));
    fails(
        &[
            "plot",
            "sweep",
            t,
            "--x",
            "half_size_m",
            "--y",
            "noise_scale",
            "--heatmap",
            "linear_acceleration_adev_x_tau_10s",
            "--contour",
            "-1",
            "-o",
            x,
        ],
        &["invalid --contour"],
    );
    fails(
        &[
            "plot",
            "sweep",
            t,
            "--x",
            "half_size_m",
            "--y",
            "half_size_m",
            "--heatmap",
            "linear_acceleration_adev_x_tau_10s",
            "-o",
            x,
        ],
        &["several rows have half_size_m"],
    );
    fails(
        &[
            "plot",
            "sweep",
            t,
            "--x",
            "half_size_m",
            "--y",
            "noise_scale",
            "--contour",
            "1",
            "-o",
            x,
        ],
        &["--heatmap"],
    );
}

/// predict, simulate, check and tolerance read the design and the scenario through one path
/// (`gfins::spec`), so each refuses the same bad scenario with the same message: a τ below
/// 1/fs (0.6 s at 1 Hz, which the simulator once rounded up to one sample), an empty τ list,
/// a record the model does not give, --no-schuler without gravity.
#[test]
fn every_command_refuses_a_bad_scenario_alike() {
    let dir = tempfile::tempdir().unwrap();
    let bare = write(
        dir.path(),
        "bare.toml",
        "name = \"bare\"\nprovenance = \"test\"\n[[term]]\nkind = \"power_law\"\n\
         asd_at_1hz = 1e-6\nexponent = 0.0\n",
    );
    let bare = bare.to_str().unwrap();
    for cmd in [
        &["predict"][..],
        &["simulate", "--runs", "2"],
        &["check", "--runs", "2"],
        &[
            "tolerance",
            "--draws",
            "2",
            "--misalignment-rad",
            "1e-3",
            "--motion",
            "models/motion-paper.toml",
        ],
    ] {
        let with = |extra: &[&str]| -> Vec<String> {
            cmd.iter().chain(extra).map(|s| s.to_string()).collect()
        };
        let run = |extra: &[&str], needles: &[&str]| {
            let args = with(extra);
            let args: Vec<&str> = args.iter().map(String::as_str).collect();
            fails(&args, needles);
        };
        run(
            &["lf", "--duration-s", "100", "--tau-s", "0.6"],
            &["invalid --tau-s: tau 0.6 s is outside what the record supports: [1/fs, T/2] = [1, 50] s"],
        );
        run(
            &[bare, "--sample-rate-hz", "1"],
            &["bare.toml: invalid --duration-s: no record length: give --duration-s"],
        );
        run(
            &["lf", "--no-schuler"],
            &["invalid --no-schuler: the Schuler loop exists only with gravity"],
        );
    }
}
