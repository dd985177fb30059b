//! Bad inputs by class (issue 10): each asserts the exit status, that stderr is one line
//! naming the input, and that no file was created, changed or had its mode changed.

use std::path::{Path, PathBuf};
use std::time::Duration;

use crate::cli::{fails, gfins, write};

const WHITE: &str = "name = \"white\"\nprovenance = \"test\"\n[record]\nsample_rate_hz = 1.0\n\
                     duration_s = 256.0\n[[term]]\nkind = \"power_law\"\nasd_at_1hz = 1e-3\nexponent = 0.0\n";

/// Bytes, mode, length and modification time of a file, to compare before and after.
#[derive(Debug, PartialEq)]
struct Snapshot(Vec<u8>, std::fs::Permissions, std::time::SystemTime);

fn snapshot(p: &Path) -> Snapshot {
    let m = std::fs::metadata(p).unwrap();
    Snapshot(
        std::fs::read(p).unwrap(),
        m.permissions(),
        m.modified().unwrap(),
    )
}

/// Every entry of a directory (names), to see that nothing was left behind.
fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[cfg(unix)]
#[test]
fn an_output_that_is_an_input_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let model = write(dir.path(), "m.toml", WHITE);
    let series = write(dir.path(), "s.txt", &"1\n2\n3\n5\n4\n2\n1\n0\n".repeat(8));
    // The same file under another name: a hard link.
    let linked = dir.path().join("linked.json");
    std::fs::hard_link(&model, &linked).unwrap();
    let chart = dir.path().join("chart.png");
    std::fs::hard_link(&model, &chart).unwrap();
    let before = snapshot(&model);
    let s_before = snapshot(&series);
    let listing = entries(dir.path());
    let (m, l, s, c) = (
        model.to_str().unwrap(),
        linked.to_str().unwrap(),
        series.to_str().unwrap(),
        chart.to_str().unwrap(),
    );
    fails(
        &["predict", m, "-o", m],
        &["--output", "is the input", "m.toml"],
    );
    fails(
        &["predict", m, "--format", "json", "-o", l],
        &["--output", "linked.json", "is the input"],
    );
    fails(
        &["simulate", m, "--runs", "4", "-o", l],
        &["--output", "is the input"],
    );
    fails(
        &["adev", s, "--sample-rate-hz", "1", "-o", s],
        &["--output", "is the input", "s.txt"],
    );
    fails(
        &["psd", s, "--sample-rate-hz", "1", "-o", s],
        &["--output", "is the input"],
    );
    fails(
        &["plot", "predict", m, "-o", c],
        &["--output", "chart.png", "is the input"],
    );
    assert_eq!(snapshot(&model), before);
    assert_eq!(snapshot(&series), s_before);
    assert_eq!(entries(dir.path()), listing);
}

#[cfg(target_os = "linux")]
#[test]
fn a_failed_write_to_standard_output_is_an_error() {
    for args in [
        vec!["models"],
        vec!["predict", "lf"],
        vec!["predict", "lf", "--format", "csv"],
    ] {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let out = std::process::Command::new(assert_cmd::cargo::cargo_bin("gfins"))
            .args(&args)
            .stdout(full)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(
            err.contains("standard output") && err.contains("No space"),
            "{err}"
        );
    }
}

/// SIGTERM during `reproduce`: its staging directory is removed and the output directory is
/// not created; during `simulate -o`, no temporary file is left.
#[cfg(unix)]
#[test]
fn an_interrupted_run_leaves_no_partial_output() {
    let dir = tempfile::tempdir().unwrap();
    let bin = assert_cmd::cargo::cargo_bin("gfins");
    let out = dir.path().join("rep");
    let runs: [(Vec<String>, PathBuf); 2] = [
        (
            vec![
                "reproduce".into(),
                "--runs".into(),
                "400".into(),
                "--out".into(),
                out.display().to_string(),
            ],
            out.clone(),
        ),
        (
            vec![
                "simulate".into(),
                "lf".into(),
                "--runs".into(),
                "2000".into(),
                "-o".into(),
                dir.path().join("sim.txt").display().to_string(),
            ],
            dir.path().join("sim.txt"),
        ),
    ];
    for (args, target) in runs {
        let mut child = std::process::Command::new(&bin)
            .args(&args)
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(400));
        let pid = child.id().to_string();
        // The shell's builtin `kill`: no procps package needed.
        let killed = std::process::Command::new("sh")
            .args(["-c", &format!("kill -TERM {pid}")])
            .status()
            .unwrap();
        assert!(killed.success());
        let status = child.wait().unwrap();
        assert_eq!(status.code(), Some(130), "{args:?}: {status:?}");
        assert!(
            !target.exists(),
            "{args:?}: {} was created",
            target.display()
        );
        assert!(
            entries(dir.path()).is_empty(),
            "{args:?}: left {:?}",
            entries(dir.path())
        );
    }
}

#[test]
fn resource_flags_are_bounded_before_allocating() {
    fails(
        &["simulate", "lf", "--runs", "18446744073709551615"],
        &["bytes of memory", "--runs"],
    );
    fails(
        &["simulate", "lf", "--runs", "1000000000"],
        &["bytes of memory", "limit"],
    );
    fails(
        &["simulate", "lf", "--threads", "100000"],
        &["--threads", "1..=256"],
    );
    fails(&["check", "lf", "--threads", "0"], &["--threads"]);
    fails(
        &["simulate", "lf", "--runs", "1"],
        &["--runs", "at least 2"],
    );
    fails(
        &[
            "reproduce",
            "--seed",
            "18446744073709551614",
            "--out",
            "/nonexistent/x",
        ],
        &["--seed", "S+2"],
    );
}

/// A file named like a bundled model in the current directory does not replace it; a path
/// (`./lf`) is read from disk.
#[test]
fn bundled_names_resolve_to_the_bundled_files() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "lf", "this is not a model");
    write(dir.path(), "adis16490", "nor a device");
    let out = gfins()
        .current_dir(dir.path())
        .args(["predict", "lf"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8(out.stdout).unwrap().contains("LF"));
    let png = dir.path().join("c.png");
    gfins()
        .current_dir(dir.path())
        .args(["plot", "compare", "lf", "--devices", "adis16490", "-o"])
        .arg(&png)
        .assert()
        .success();
    let out = gfins()
        .current_dir(dir.path())
        .args(["predict", "./lf"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("./lf") && err.lines().count() == 1, "{err}");
}

fn model_with(dir: &Path, name: &str, term: &str) -> PathBuf {
    write(
        dir,
        name,
        &format!(
            "name = \"m\"\nprovenance = \"t\"\n[record]\nsample_rate_hz = 1.0\nduration_s = 256.0\n\
             [[term]]\n{term}\n"
        ),
    )
}

/// Results that would be NaN, inf or meaningless are refused with a one-line error; none is
/// written with exit status 0.
#[test]
fn no_non_finite_or_meaningless_result_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let out = d.join("out.json");
    let o = out.to_str().unwrap();
    let huge_motion = write(
        d,
        "motion.toml",
        "name = \"m\"\n[[angular_acceleration]]\naxis = \"x\"\namplitude_rad_s2 = 3e160\nfrequency_hz = 0.01\n",
    );
    let white = model_with(
        d,
        "w.toml",
        "kind = \"power_law\"\nasd_at_1hz = 1e-3\nexponent = 0.0",
    );
    let (w, hm) = (white.to_str().unwrap(), huge_motion.to_str().unwrap());
    fails(
        &["predict", w, "--motion", hm, "-o", o],
        &["motion.toml:", "amplitude"],
    );
    fails(
        &["simulate", w, "--runs", "4", "--motion", hm, "-o", o],
        &["motion.toml:", "amplitude"],
    );
    // A level whose spectra overflow: refused by predict and simulate alike, at the model,
    // before any work (issue 27, class 6: the models' domain).
    let loud = model_with(
        d,
        "loud.toml",
        "kind = \"power_law\"\npsd_at_1hz = 1e307\nexponent = 0.0",
    );
    let l = loud.to_str().unwrap();
    let needles = [
        "model",
        "largest PSD",
        "1.000e307",
        "outside [1e-250, 1e100]",
    ];
    fails(&["predict", l, "-o", o], &needles);
    fails(&["simulate", l, "--runs", "4", "-o", o], &needles);
    // A noise-free model has nothing to check against.
    let silent = model_with(
        d,
        "zero.toml",
        "kind = \"power_law\"\npsd_at_1hz = 0.0\nexponent = 0.0",
    );
    fails(
        &["check", silent.to_str().unwrap(), "--runs", "8", "-o", o],
        &["model", "noise-free"],
    );
    // Data of extreme magnitude: the deviation scales exactly instead of overflowing.
    let small: Vec<f64> = (0..64).map(|i| ((i * 37) % 11) as f64 - 5.0).collect();
    let text = |k: f64| {
        small
            .iter()
            .map(|v| format!("{:e}\n", v * k))
            .collect::<String>()
    };
    let adev = |name: &str, k: f64| -> f64 {
        let p = write(d, name, &text(k));
        let run = gfins()
            .args([
                "adev",
                p.to_str().unwrap(),
                "--sample-rate-hz",
                "1",
                "--tau-s",
                "2",
                "--format",
                "csv",
            ])
            .output()
            .unwrap();
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        let csv = String::from_utf8(run.stdout).unwrap();
        csv.lines()
            .nth(1)
            .unwrap()
            .split(',')
            .nth(4)
            .unwrap()
            .parse()
            .unwrap()
    };
    let (a1, a2) = (adev("unit.txt", 1.0), adev("huge.txt", 1e200));
    assert!((a2 / a1 / 1e200 - 1.0).abs() < 1e-12, "{a1:e} {a2:e}");
    let p = write(d, "s.txt", &text(1.0));
    fails(
        &[
            "adev",
            p.to_str().unwrap(),
            "--sample-rate-hz",
            "1e300",
            "-o",
            o,
        ],
        &["--sample-rate-hz", "not finite"],
    );
    assert!(!out.exists());
}

#[test]
fn non_integrable_spectra_and_dropped_input_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = d.join("o.json");
    let o = o.to_str().unwrap();
    for (name, term, needles) in [
        (
            "steep.toml",
            "kind = \"power_law\"\nasd_at_1hz = 1e-6\nexponent = -3.0\nf_min_hz = 0.0",
            vec!["term 1 f_min_hz", "diverges"],
        ),
        (
            "flicker.toml",
            "kind = \"power_law\"\nasd_at_1hz = 1e-6\nexponent = -1.0\nf_min_hz = 0.0",
            vec!["term 1 f_min_hz"],
        ),
        (
            "rrw.toml",
            "kind = \"ieee952\"\nrate_random_walk = \"1 ug/sqrt(s)\"\nf_min_hz = 0.0",
            vec!["f_min_hz", "diverges"],
        ),
        (
            "outside.toml",
            "kind = \"power_law\"\nasd_at_1hz = 1e-6\nexponent = 0.0\nf_min_hz = 10.0\nf_max_hz = 20.0",
            vec!["no term reaches", "band"],
        ),
    ] {
        let m = model_with(d, name, term);
        fails(&["predict", m.to_str().unwrap(), "-o", o], &needles);
        fails(&["simulate", m.to_str().unwrap(), "--runs", "4", "-o", o], &needles);
    }
    let mut array = String::from("name = \"a\"\n");
    for (i, (r, u)) in [
        ("[0, 0, -0.25, 99]", "[1, 1, 0]"),
        ("[0, -0.25, 0]", "[1, 0, 1]"),
        ("[-0.25, 0, 0]", "[0, 1, 1]"),
        ("[0.25, 0, 0]", "[0, -1, 1]"),
        ("[0, 0.25, 0]", "[-1, 0, 1]"),
        ("[0, 0, 0.25]", "[-1, 1]"),
    ]
    .iter()
    .enumerate()
    {
        let _ = i;
        array += &format!("[[sensor]]\nposition_m = {r}\naxis = {u}\n");
    }
    let a = write(d, "a.toml", &array);
    fails(
        &["predict", "lf", "--array", a.to_str().unwrap(), "-o", o],
        &["a.toml:", "expected 3 components", "got 4"],
    );
    assert!(!Path::new(o).exists());
}

/// A saved simulation whose traces span ±1e308 (a linear axis cannot show it) fails at once
/// instead of looping.
#[test]
fn charts_of_unplottable_data_fail_promptly() {
    let dir = tempfile::tempdir().unwrap();
    let sim = dir.path().join("sim.json");
    let model = write(dir.path(), "w.toml", WHITE);
    gfins()
        .arg("simulate")
        .arg(&model)
        .args(["--runs", "4", "--traces", "2", "--format", "json", "-o"])
        .arg(&sim)
        .assert()
        .success();
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&sim).unwrap()).unwrap();
    let x = &mut v["traces"][0]["linear_acceleration_m_s2"]["x"];
    x[0] = serde_json::json!(-1.7e308);
    x[1] = serde_json::json!(1.7e308);
    let wide = write(dir.path(), "wide.json", &v.to_string());
    let png = dir.path().join("t.png");
    let out = gfins()
        .timeout(Duration::from_secs(30))
        .args(["plot", "json"])
        .arg(&wide)
        .args(["--figure", "traces", "-o"])
        .arg(&png)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("too wide") && err.lines().count() == 1,
        "{err}"
    );
    assert!(!png.exists());
}

/// Errors name what the user typed (the argument, the flag), with numbers in a short form.
#[test]
fn errors_name_the_argument_or_flag_at_fault() {
    fails(&["predict"], &["required", "<MODEL>"]);
    fails(
        &["plot", "predict", "-o", "x.png"],
        &["required", "<MODELS>"],
    );
    fails(&["adev", "--sample-rate-hz", "1"], &["required", "<DATA>"]);
    fails(
        &[
            "plot",
            "compare",
            "lf",
            "--devices",
            "adis16490,",
            "-o",
            "x.png",
        ],
        &["--devices", "an empty name"],
    );
    fails(
        &["predict", "lf", "--noise-scale", "1e200"],
        &["--noise-scale", "1e200"],
    );
    fails(
        &["predict", "lf", "--half-size-m", "1e300"],
        &["--half-size-m", "1e300"],
    );
    fails(
        &["predict", "lf", "--sample-rate-hz", "1e-300"],
        &["1e-300"],
    );
    for args in [
        vec!["predict", "lf", "--half-size-m", "1e300"],
        vec!["predict", "lf", "--tau-s", "1e300"],
        vec!["predict", "lf", "--duration-s", "1e-300"],
    ] {
        let out = gfins().args(&args).output().unwrap();
        let err = String::from_utf8(out.stderr).unwrap();
        assert!(!err.contains("00000000000000"), "{args:?}: {err}");
    }
}

/// A byte-order mark is not part of the first key or number; a model of too many terms and
/// an output of gigabytes are refused before any work.
#[test]
fn boms_term_counts_and_output_sizes() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let bom = "\u{feff}";
    let series = write(d, "s.txt", &format!("{bom}1\n2\n3\n5\n4\n2\n1\n0\n"));
    gfins()
        .args(["adev", series.to_str().unwrap(), "--sample-rate-hz", "1"])
        .assert()
        .success();
    let model = write(d, "m.toml", &format!("{bom}{WHITE}"));
    let json = d.join("p.json");
    gfins()
        .arg("predict")
        .arg(&model)
        .args(["--format", "json", "-o"])
        .arg(&json)
        .assert()
        .success();
    let with_bom = write(
        d,
        "b.json",
        &format!("{bom}{}", std::fs::read_to_string(&json).unwrap()),
    );
    gfins()
        .args(["plot", "json"])
        .arg(&with_bom)
        .arg("-o")
        .arg(d.join("b.svg"))
        .assert()
        .success();
    let mut many = String::from("name = \"many\"\nprovenance = \"t\"\n");
    for _ in 0..300 {
        many += "[[term]]\nkind = \"power_law\"\nasd_at_1hz = 1e-6\nexponent = 0.0\n";
    }
    let many = write(d, "many.toml", &many);
    fails(
        &["predict", many.to_str().unwrap()],
        &["many.toml", "at most 256 terms", "300"],
    );
    for format in ["csv", "json"] {
        fails(
            &[
                "predict",
                "lf",
                "--sample-rate-hz",
                "1",
                "--duration-s",
                "16777216",
                "--frequency-points",
                "all",
                "--format",
                format,
            ],
            &["--frequency-points", "GB", "limit"],
        );
    }
}

/// Coefficients whose PSD level leaves f64 are refused where they are read; an axis of huge
/// components keeps its direction.
#[test]
fn extreme_coefficients_and_axes() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("c.png");
    let p = png.to_str().unwrap();
    for (name, value) in [("huge.toml", "1e200"), ("tiny.toml", "1e-200")] {
        let dev = write(
            dir.path(),
            name,
            &format!(
                "name = \"D\"\nsource = \"t\"\n[accelerometer]\nkind = \"ieee952\"\nrandom_walk = \"{value} ug/sqrt(Hz)\"\n"
            ),
        );
        fails(
            &[
                "plot",
                "compare",
                "lf",
                "--devices",
                dev.to_str().unwrap(),
                "-o",
                p,
            ],
            &[name, "random_walk", "outside what a PSD level can hold"],
        );
    }
    // Valid, but 140 decades below the GF-INS curves: it would vanish from the chart.
    let faint = write(
        dir.path(),
        "faint.toml",
        "name = \"Faint\"\nsource = \"t\"\n[accelerometer]\nkind = \"ieee952\"\nrandom_walk = \"1e-140 ug/sqrt(Hz)\"\n",
    );
    fails(
        &[
            "plot",
            "compare",
            "lf",
            "--devices",
            faint.to_str().unwrap(),
            "-o",
            p,
        ],
        &["device Faint", "outside the range the chart shows"],
    );
    assert!(!png.exists());
    let mut array = String::from("name = \"a\"\n");
    for (r, u) in [
        ("[0, 0, -0.25]", "[1e300, 1e300, 0]"),
        ("[0, -0.25, 0]", "[1, 0, 1]"),
        ("[-0.25, 0, 0]", "[0, 1, 1]"),
        ("[0.25, 0, 0]", "[0, -1, 1]"),
        ("[0, 0.25, 0]", "[-1, 0, 1]"),
        ("[0, 0, 0.25]", "[-1, 1, 0]"),
    ] {
        array += &format!("[[sensor]]\nposition_m = {r}\naxis = {u}\n");
    }
    let a = write(dir.path(), "a.toml", &array);
    // The same directions as the cube: condition number 1/ℓ = 4.
    gfins()
        .args(["predict", "lf", "--array", a.to_str().unwrap()])
        .assert()
        .success()
        .stdout(predicates::str::contains("condition number 4.000"));
}

/// Under a 2 GB address-space cap, every limit refuses with a one-line error (it is checked
/// before allocating), instead of aborting when an allocation fails.
#[cfg(target_os = "linux")]
#[test]
fn limits_hold_under_a_memory_cap() {
    let dir = tempfile::tempdir().unwrap();
    let bin = assert_cmd::cargo::cargo_bin("gfins");
    // 1000 sensors on a sphere-like spiral, for the simulation memory estimate.
    let mut array = String::from("name = \"many\"\n");
    for i in 0..1000 {
        let t = i as f64 * 0.61;
        let z = -1.0 + 2.0 * (i as f64 + 0.5) / 1000.0;
        let r = (1.0 - z * z).sqrt();
        array += &format!(
            "[[sensor]]\nposition_m = [{}, {}, {}]\naxis = [{}, {}, {}]\n",
            0.3 * r * t.cos(),
            0.3 * r * t.sin(),
            0.3 * z,
            (t * 1.7).cos(),
            (t * 1.3).sin(),
            (t * 0.7).cos() + 0.1
        );
    }
    let many = write(dir.path(), "many.toml", &array);
    let cases: [(String, &str); 4] = [
        ("simulate lf --runs 1000000000".into(), "bytes of memory"),
        (format!("simulate lf --array {} --duration-s 1000000", many.display()), "bytes of memory"),
        (
            "predict lf --sample-rate-hz 1 --duration-s 16777216 --frequency-points all --format csv"
                .into(),
            "--frequency-points",
        ),
        ("predict lf --sample-rate-hz 1 --duration-s 1e9".into(), "points"),
    ];
    for (args, needle) in cases {
        let out = std::process::Command::new("sh")
            .arg("-c")
            .arg(format!("ulimit -v 2000000; exec {} {args}", bin.display()))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args}: {err}");
        assert!(err.contains(needle), "{args}: {err}");
    }
}

// Issue 27 (hardening, round three): one test per class, on instances other than the issue's.

/// A deterministic zero-mean series (a multiplicative congruence, uniform on ±0.5).
fn series(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| (((i * 7919) % 1009) as f64 - 504.0) * 1e-3)
        .collect()
}

/// [`series`] written one value a line to `dir/y.csv`.
fn series_csv(dir: &Path, n: usize) -> PathBuf {
    let text: String = series(n).iter().map(|v| format!("{v}\n")).collect();
    write(dir, "y.csv", &text)
}

#[test]
fn negative_numbers_reach_the_flag_that_refuses_them() {
    // clap takes `-1` after a flag only where a command allows negative numbers, and never
    // `-3e2` or a list `-1e1,10`; the CLI joins such a value to its flag, so the flag's own
    // check names it (class 18), on every command. Library field names never leak
    // (`noise_scale` for `--noise-scale`, class 17).
    for (args, flag) in [
        (
            &["tolerance", "lf", "--scale-factor-ppm", "-3e2"][..],
            "invalid --scale-factor-ppm",
        ),
        (
            &[
                "predict",
                "lf",
                "--initial-tilt-error-rad",
                "-1e-3",
                "--gravity",
            ][..],
            "invalid --initial-tilt-error-rad",
        ),
        (
            &["arrays", "--half-size-m", "-2.5e-1"][..],
            "invalid --half-size-m",
        ),
        (
            &["predict", "lf", "--tau-s", "-1e1,10"][..],
            "invalid --tau-s",
        ),
        (
            &["predict", "lf", "--noise-scale", "-2e-3"][..],
            "invalid --noise-scale",
        ),
        (
            &["simulate", "lf", "--runs", "-5", "--duration-s", "100"][..],
            "'--runs <R>'",
        ),
        (
            &["predict", "lf", "--no-schuler", "-1e-3"][..],
            "'--no-schuler'",
        ),
    ] {
        fails(args, &[flag]);
    }
}

#[test]
fn arrays_without_an_estimator_print_the_reason_not_nan() {
    // The cube has 6 sensors: no tensor estimator. Its row says so and the reason follows the
    // table (class 8); the JSON carries nulls and the error, never NaN.
    let out = gfins()
        .args(["arrays", "--estimator", "tensor", "--half-size-m", "0.1"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(!text.to_lowercase().contains("nan"), "{text}");
    assert!(text.contains("(no estimator: see below)"), "{text}");
    assert!(text.contains("cube: sensor array cube") && text.contains("at least 12 sensors"));
    // face12's angular gain is the cube's 8 m⁻² at ℓ = 0.25 m, ∝ 1/ℓ²: 50 at 0.1 m.
    let face12 = text.lines().find(|l| l.starts_with("face12")).unwrap();
    assert_eq!(
        face12.split_whitespace().nth(8),
        Some("50.0000"),
        "{face12}"
    );
    let out = gfins()
        .args(["arrays", "--estimator", "tensor", "--format", "json"])
        .output()
        .unwrap();
    let rows: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let cube = &rows[0];
    assert_eq!(cube["name"], "cube");
    assert!(cube["gains"].is_null() && cube["condition_number"].is_null());
    assert!(cube["error"].as_str().unwrap().contains("12 sensors"));
    assert!(rows[1]["gains"][0].as_f64().unwrap() > 0.0);
}

#[test]
fn a_kaiser_side_lobe_level_no_window_has_names_itself() {
    // Below 13.3 dB (the rectangular window's side lobes) no Kaiser window exists and the
    // recommended-overlap fit goes negative: the error names --psll-db, not an --overlap the
    // user never gave (class 16). At the bound it runs.
    let dir = tempfile::tempdir().unwrap();
    let csv = series_csv(dir.path(), 512);
    let csv = csv.to_str().unwrap();
    let base = [
        "psd",
        csv,
        "--sample-rate-hz",
        "10",
        "--log-frequency",
        "20",
        "--window",
        "kaiser",
        "--psll-db",
    ];
    for bad in ["12", "0.5", "401"] {
        let args: Vec<&str> = base.iter().copied().chain([bad]).collect();
        fails(&args, &["invalid --psll-db", "13.3"]);
    }
    let args: Vec<&str> = base.iter().copied().chain(["13.3"]).collect();
    crate::cli::succeeds(&args);
}

#[test]
fn a_bootstrap_is_large_enough_to_mean_something_and_bounded() {
    // Fewer than MIN_BOOTSTRAP replicas would report a σ of (almost) nothing and call every
    // coefficient resolved (class 7); more than MAX_BOOTSTRAP_WORK replica-samples would run
    // for hours (class 15). Both are refused by --bootstrap's name before any output exists;
    // 0 keeps the covariance.
    let dir = tempfile::tempdir().unwrap();
    let csv = series_csv(dir.path(), 20_000);
    let out = dir.path().join("m.toml");
    let (csv, out_s) = (csv.to_str().unwrap(), out.to_str().unwrap());
    for (n, needle) in [
        ("3", "at least 10 replicas"),
        ("9", "at least 10"),
        ("200000", "at most 100000 replicas"),
    ] {
        fails(
            &[
                "fit",
                csv,
                "--sample-rate-hz",
                "10",
                "--bootstrap",
                n,
                "-o",
                out_s,
            ],
            &["invalid --bootstrap", needle],
        );
        assert!(!out.exists());
    }
    let ok = crate::cli::succeeds(&[
        "fit",
        csv,
        "--sample-rate-hz",
        "10",
        "--bootstrap",
        "0",
        "--format",
        "json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&ok).unwrap();
    assert_eq!(v["bootstrap_replicas"], 0);
}

#[test]
fn a_device_given_as_a_text_input_is_refused_before_reading() {
    // /dev/zero read 4 GB of NULs before failing (class 15): every text input (model, array,
    // motion, sweep, data, ADEV table) now goes through one reader that refuses a device at
    // once and reads nothing beyond MAX_TEXT_BYTES. Bounded in time: each must fail within
    // the 10 s that reading even 1 GiB would not need.
    for dev in ["/dev/urandom", "/dev/full"] {
        for args in [
            &["predict", dev][..],
            &["simulate", "lf", "--array", dev, "--runs", "2"][..],
            &["predict", "lf", "--motion", dev][..],
            &["sweep", dev][..],
            &["psd", dev, "--sample-rate-hz", "1"][..],
            &["fit", "--from-adev", dev][..],
            &["plot", "json", dev, "-o", "/tmp/never-written.png"][..],
        ] {
            let started = std::time::Instant::now();
            fails(args, &[dev, "is a device, not a text file"]);
            assert!(started.elapsed() < Duration::from_secs(10), "{args:?}");
        }
    }
}

#[test]
fn a_confidence_below_one_half_is_that_confidence() {
    // `--confidence 0.01` gave the 99 % interval (allantools' min(c, 1 − c) convention;
    // class 7). With ~400 degrees of freedom the chi-square interval's width is, to
    // ~1/√edf = 5 %, proportional to the normal quantile z((1 + c)/2) (standard normal
    // table: z(0.505) = 0.012533, z(0.6) = 0.253347, z(0.75) = 0.674490, z(0.8415) = 1.000359,
    // z(0.975) = 1.959964): each width over the 68.3 % one must follow.
    let dev = 0.31;
    let edf = 409.0;
    let width = |c: f64| {
        // (A central interval of the chi-square sits around its median, edf − 2/3, so a
        // 1 % interval lies just above the estimate: only lo < hi is asked of every c.)
        let (lo, hi) = gfins::allan::confidence::confidence_interval(dev, edf, c);
        assert!(lo < hi, "{c}: {lo} {hi}");
        hi - lo
    };
    let w683 = width(0.683);
    for (c, z) in [
        (0.01, 0.012533),
        (0.2, 0.253347),
        (0.5, 0.674490),
        (0.95, 1.959964),
    ] {
        let r = width(c) / w683 / (z / 1.000359);
        assert!(
            (r - 1.0).abs() < 0.05,
            "confidence {c}: width ratio off by {r}"
        );
    }
}

#[test]
fn an_overlap_near_one_neither_repeats_segments_nor_runs_for_minutes() {
    // Class 15: with an overlap of 1 − 1e-9 the reference plan asks for ~1e9 segments per
    // frequency, all but n − L + 1 of them the last one repeated. Segments are now at most
    // one per sample of shift, and a plan beyond psd::lpsd::MAX_WORK is refused by name.
    use gfins::psd::lpsd::{lpsd, LpsdSettings};
    let y = series(3000);
    let mut s = LpsdSettings::new(50);
    s.overlap = Some(1.0 - 1e-9);
    let started = std::time::Instant::now();
    let r = lpsd(&y, 1.0, &s).unwrap();
    assert!(started.elapsed() < Duration::from_secs(10));
    for (k, l) in r.averages.iter().zip(&r.segment_len) {
        assert!(*k <= y.len() - l + 1, "{k} segments of {l} in {}", y.len());
    }
    let long: Vec<f64> = (0..200_000).map(|i| ((i % 17) as f64).sin()).collect();
    s.overlap = Some(0.99999);
    let e = lpsd(&long, 1.0, &s).unwrap_err().to_string();
    assert!(
        e.contains("invalid overlap") && e.contains("multiply-adds"),
        "{e}"
    );
}

#[test]
fn tolerances_stay_inside_the_first_order_analysis() {
    // Class 12: the misalignment was capped at 0.1 rad because the analysis is first order;
    // the scale factor (1 + ε) and the lever arm (r + δr) get the same 0.1: 1e5 ppm, and 0.1 of
    // the smallest sensor distance from the centre (0.025 m on the 0.25 m cube, 0.01 m at
    // 0.1 m). The values just inside run.
    let base = [
        "tolerance",
        "lf",
        "--gravity",
        "--draws",
        "2",
        "--duration-s",
        "50",
    ];
    let with = |extra: &[&str]| -> Vec<String> {
        base.iter().chain(extra).map(|s| s.to_string()).collect()
    };
    for (extra, needle) in [
        (
            &["--scale-factor-ppm", "2e5"][..],
            "invalid --scale-factor-ppm",
        ),
        (
            &["--misplacement-m", "0.03"][..],
            "invalid --misplacement-m",
        ),
        (
            &["--misplacement-m", "0.011", "--half-size-m", "0.1"][..],
            "0.1 of the smallest sensor distance",
        ),
    ] {
        let args = with(extra);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        fails(&args, &[needle]);
    }
    for extra in [
        &["--scale-factor-ppm", "1e5"][..],
        &["--misplacement-m", "0.025"][..],
    ] {
        crate::cli::succeeds(&with(extra));
    }
}

#[test]
fn a_command_with_two_outputs_checks_both_before_writing_either() {
    // Class 3: `fit -o M --report R` wrote M, then failed on R; `tolerance --chart C -o O`
    // likewise wrote C first. Both outputs are now checked before either is written.
    use std::os::unix::fs::{symlink, PermissionsExt};
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let csv = series_csv(d, 4000);
    let model = write(d, "prev.toml", "# a previous model\n");
    let before = snapshot(&model);
    let target = write(d, "target.txt", "precious");
    let link = d.join("report-link.txt");
    symlink(&target, &link).unwrap();
    let ro = write(d, "ro.txt", "read-only");
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o444)).unwrap();
    let (csv, model_s) = (csv.to_str().unwrap(), model.to_str().unwrap());
    for (report, why) in [(&link, "symbolic link"), (&ro, "read-only")] {
        let r = report.to_str().unwrap();
        fails(
            &[
                "fit",
                csv,
                "--sample-rate-hz",
                "10",
                "--bootstrap",
                "0",
                "-o",
                model_s,
                "--report",
                r,
            ],
            &[r, why],
        );
        assert_eq!(snapshot(&model), before, "the model file was replaced");
    }
    let chart = d.join("tol.png");
    let missing = d.join("no-such-dir").join("t.json");
    fails(
        &[
            "tolerance",
            "lf",
            "--gravity",
            "--draws",
            "2",
            "--duration-s",
            "50",
            "--misalignment-rad",
            "1e-4",
            "--chart",
            chart.to_str().unwrap(),
            "-o",
            missing.to_str().unwrap(),
        ],
        &["t.json", "directory does not exist"],
    );
    assert!(
        !chart.exists(),
        "the chart was written before the output was checked"
    );
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "precious");
}

#[test]
fn a_csv_header_without_a_column_names_the_option_and_the_columns() {
    // Class 19: `t,rate,other` is not a number said nothing of --column. A first line of
    // names now says which option to give and lists the header's columns; a bad number
    // further down is still reported as one, on its line.
    let dir = tempfile::tempdir().unwrap();
    let csv = write(dir.path(), "h.csv", "time_s, accel_x\n0,1e-6\n1,2e-6\n");
    for cmd in ["psd", "adev", "fit"] {
        fails(
            &[cmd, csv.to_str().unwrap(), "--sample-rate-hz", "1"],
            &[
                "h.csv:1",
                "CSV header",
                "--column NAME",
                "`time_s`, `accel_x`",
            ],
        );
    }
    let bad = write(dir.path(), "b.txt", "1.0\n2.0\n3,0\n");
    fails(
        &["adev", bad.to_str().unwrap(), "--sample-rate-hz", "1"],
        &["b.txt:3", "`3,0` is not a number"],
    );
}

/// The cube's array file with `model = "<name>"` on every other sensor.
fn cube_with_sensor_model(name: &str) -> String {
    let cube = std::fs::read_to_string("arrays/cube.toml").unwrap();
    let mut parts = cube.split("[[sensor]]");
    let mut text = parts.next().unwrap().replace("\"cube\"", "\"mixed\"");
    for (i, p) in parts.enumerate() {
        text += "[[sensor]]";
        text += p.trim_end();
        text += &if i % 2 == 1 {
            format!("\nmodel = \"{name}\"\n\n")
        } else {
            "\n\n".to_string()
        };
    }
    text
}

/// Issue 27, classes 1 and 2: a file that any input names, at any depth (a sweep's model,
/// array and motion; an array's per-sensor model; a model's measured spectrum), and a hard
/// link to one, is an input: no output replaces it, and it is left as it was.
#[cfg(unix)]
#[test]
fn no_output_replaces_a_file_an_input_names() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let spectrum = write(
        d,
        "spectrum.csv",
        "frequency_hz,psd\n1e-4,1e-12\n1,1e-12\n100,1e-12\n",
    );
    let measured = write(
        d,
        "measured.toml",
        "name = \"measured\"\nprovenance = \"test\"\n[record]\nsample_rate_hz = 10.0\n\
         duration_s = 1000.0\n[[term]]\nkind = \"measured\"\nfile = \"spectrum.csv\"\n",
    );
    let quiet = write(d, "quiet.toml", WHITE);
    let array = write(d, "mixed.toml", &cube_with_sensor_model("quiet.toml"));
    let motion = write(
        d,
        "motion.toml",
        &std::fs::read_to_string("models/motion-paper.toml").unwrap(),
    );
    let sweep = write(
        d,
        "s.toml",
        "model = \"measured.toml\"\narray = \"mixed.toml\"\nmotion = \"motion.toml\"\n\
         [axes]\nhalf_size_m = [0.1, 0.2]\n",
    );
    let linked = d.join("linked.csv");
    std::fs::hard_link(&quiet, &linked).unwrap();
    let chart = d.join("chart.svg");
    std::fs::hard_link(&spectrum, &chart).unwrap();
    let guarded = [
        &spectrum, &measured, &quiet, &array, &motion, &sweep, &linked, &chart,
    ];
    let before: Vec<Snapshot> = guarded.iter().map(|p| snapshot(p)).collect();
    let listing = entries(d);
    let s = sweep.to_str().unwrap();
    let m = measured.to_str().unwrap();
    let a = array.to_str().unwrap();
    for target in [&spectrum, &measured, &quiet, &array, &motion, &linked] {
        let t = target.to_str().unwrap();
        fails(
            &["sweep", s, "-o", t],
            &[t, "is an input of this run", "refusing to replace it"],
        );
    }
    // predict: the measured spectrum its model names, the per-sensor model its array names
    // (and the hard link to it, named as what it was read as).
    for (target, needle) in [
        (&spectrum, "spectrum.csv"),
        (&quiet, "quiet.toml"),
        (&linked, "(read as"),
    ] {
        fails(
            &["predict", m, "--array", a, "-o", target.to_str().unwrap()],
            &["is an input of this run", needle],
        );
    }
    // The same in the other formats and commands that write a table.
    fails(
        &[
            "predict",
            m,
            "--format",
            "json",
            "-o",
            spectrum.to_str().unwrap(),
        ],
        &["spectrum.csv", "is an input of this run"],
    );
    fails(
        &[
            "plot",
            "predict",
            m,
            "--array",
            a,
            "-o",
            chart.to_str().unwrap(),
        ],
        &["chart.svg", "is an input of this run", "(read as"],
    );
    let after: Vec<Snapshot> = guarded.iter().map(|p| snapshot(p)).collect();
    assert_eq!(after, before);
    assert_eq!(entries(d), listing);
    // Another output path in the same directory is written.
    let out = d.join("out.csv");
    crate::cli::succeeds(&["sweep", s, "-o", out.to_str().unwrap()]);
    assert!(std::fs::read_to_string(&out)
        .unwrap()
        .starts_with("half_size_m,"));
}

/// Issue 27, class 4: a relative name inside a file (a sweep's model, array and motion; an
/// array's per-sensor model) is the file beside the one that names it, even when the
/// current directory holds a file of that name.
#[test]
fn names_inside_files_are_found_beside_the_file_that_names_them() {
    let root = tempfile::tempdir().unwrap();
    let d = root.path().join("d");
    let decoys = root.path().join("decoys");
    let empty = root.path().join("empty");
    for p in [&d, &decoys, &empty] {
        std::fs::create_dir(p).unwrap();
    }
    write(&d, "m.toml", WHITE);
    write(&d, "q.toml", &WHITE.replace("1e-3", "3e-3"));
    write(&d, "a.toml", &cube_with_sensor_model("q.toml"));
    let motion = std::fs::read_to_string("models/motion-paper.toml").unwrap();
    write(&d, "mo.toml", &motion);
    let sweep = write(
        &d,
        "s.toml",
        "model = \"m.toml\"\narray = \"a.toml\"\nmotion = \"mo.toml\"\n\
         [axes]\nhalf_size_m = [0.1, 0.2]\n",
    );
    // Files of the same names in the current directory, each a different design.
    write(&decoys, "m.toml", &WHITE.replace("1e-3", "1e-6"));
    write(&decoys, "q.toml", &WHITE.replace("1e-3", "1e-9"));
    write(
        &decoys,
        "a.toml",
        &std::fs::read_to_string("arrays/tetra12.toml").unwrap(),
    );
    write(
        &decoys,
        "mo.toml",
        &motion.replace("amplitude", "amplitude_was"),
    );
    let run = |cwd: &Path, args: &[&str]| -> Vec<u8> {
        let out = gfins().current_dir(cwd).args(args).output().unwrap();
        assert!(
            out.status.success(),
            "{args:?} in {}: {}",
            cwd.display(),
            String::from_utf8_lossy(&out.stderr)
        );
        out.stdout
    };
    let s = sweep.to_str().unwrap();
    let reference = run(&empty, &["sweep", s]);
    assert_eq!(run(&decoys, &["sweep", s]), reference);
    assert_eq!(run(&d, &["sweep", "s.toml"]), reference);
    let a = d.join("a.toml");
    let args = [
        "predict",
        "lf",
        "--format",
        "json",
        "--array",
        a.to_str().unwrap(),
    ];
    let reference = run(&empty, &args);
    assert_eq!(run(&decoys, &args), reference);
    // And the per-sensor model really is d/q.toml: three times the base model's level.
    let v: serde_json::Value = serde_json::from_slice(&reference).unwrap();
    let models = v["inputs"]["sensor_models"]["models"].as_array().unwrap();
    assert_eq!(models.len(), 2, "{models:?}");
    let psd = models[1]["terms"][0]["psd_at_1hz"].as_f64().unwrap();
    assert!((psd / 9e-6 - 1.0).abs() < 1e-12, "{psd}");
}

/// Issue 27, class 6: the scale-free analyses of data (deviation, noise type, intervals,
/// Welch and LPSD spectra, the IEEE 952 fit and its bootstrap) of data at 1e±200 are those of
/// the same data at unit size, rescaled; what f64 cannot hold is refused by name.
#[test]
fn extreme_magnitudes_are_rescaled_or_refused_never_zero() {
    use gfins::allan::confidence::overlapping_adev_with_ci;
    use gfins::allan::fit::{fit_ieee952, fit_series, FitTerm};
    use gfins::psd::lpsd::{lpsd, LpsdSettings};
    let mut rng = crate::util::Rng::new(27);
    let y: Vec<f64> = (0..4096).map(|_| rng.normal()).collect();
    let close = |a: f64, b: f64, what: &str| {
        assert!((a / b - 1.0).abs() < 1e-12, "{what}: {a:e} vs {b:e}");
    };
    let taus = [1.0, 4.0, 16.0, 64.0, 256.0];
    let terms = [FitTerm::White, FitTerm::Flicker, FitTerm::RandomWalk];
    let base = overlapping_adev_with_ci(&y, 1.0, &taus, 0.683).unwrap();
    let (f0, p0) = gfins::psd::welch(&y, 1.0, 512).unwrap();
    let l0 = lpsd(&y, 1.0, &LpsdSettings::new(30)).unwrap();
    let fit0 = fit_series(&y, 1.0, &terms, 20, 5).unwrap();
    // 1e±150 keep their squares (1e±300) normal; the deviation alone goes further.
    for k in [1e200, 1e150, 3e-120, 1e-150] {
        let z: Vec<f64> = y.iter().map(|v| v * k).collect();
        let d = overlapping_adev_with_ci(&z, 1.0, &taus, 0.683).unwrap();
        assert_eq!(d.noise_alpha, base.noise_alpha, "{k}");
        assert_eq!(d.edf, base.edf, "{k}");
        for i in 0..taus.len() {
            close(d.adev[i], k * base.adev[i], "adev");
            close(
                d.adev_lo[i].unwrap(),
                k * base.adev_lo[i].unwrap(),
                "adev_lo",
            );
        }
        let fit = fit_series(&z, 1.0, &terms, 20, 5).unwrap();
        for (c, c0) in fit.coefficients.iter().zip(&fit0.coefficients) {
            assert_eq!(c.resolved, c0.resolved, "{k} {}", c.symbol);
            if c0.value > 0.0 {
                close(c.value, k * c0.value, &c.symbol);
            }
            close(c.sigma, k * c0.sigma, &c.symbol);
        }
        let table = fit_ieee952(&base.tau_s, &d.adev, None, &terms).unwrap();
        let table0 = fit_ieee952(&base.tau_s, &base.adev, None, &terms).unwrap();
        for (c, c0) in table.coefficients.iter().zip(&table0.coefficients) {
            if c0.value > 0.0 {
                close(c.value, k * c0.value, &c.symbol);
            }
        }
        if !(k * k).is_normal() {
            let e = gfins::psd::welch(&z, 1.0, 512).unwrap_err().to_string();
            assert!(e.contains("data") && e.contains("square"), "{e}");
            continue;
        }
        let (f, p) = gfins::psd::welch(&z, 1.0, 512).unwrap();
        assert_eq!(f, f0);
        for (a, b) in p.iter().zip(&p0).skip(1) {
            close(*a, k * k * b, "welch");
        }
        let l = lpsd(&z, 1.0, &LpsdSettings::new(30)).unwrap();
        for i in 0..l.psd.len() {
            close(l.psd[i], k * k * l0.psd[i], "lpsd");
            if let (Some(a), Some(b)) = (l.psd_std[i], l0.psd_std[i]) {
                close(a, k * k * b, "psd_std");
            }
        }
    }
    // Refused by name: a spectrum whose scale (the square) f64 cannot hold, subnormal data,
    // a constant series in the fit.
    let tiny: Vec<f64> = y.iter().map(|v| v * 1e-300).collect();
    let e = gfins::psd::welch(&tiny, 1.0, 512).unwrap_err().to_string();
    assert!(e.contains("data") && e.contains("square"), "{e}");
    let e = lpsd(&tiny, 1.0, &LpsdSettings::new(30))
        .unwrap_err()
        .to_string();
    assert!(e.contains("data") && e.contains("square"), "{e}");
    assert!(overlapping_adev_with_ci(&tiny, 1.0, &taus, 0.683).is_ok());
    let sub: Vec<f64> = y.iter().map(|v| v * 1e-310).collect();
    let e = gfins::allan::overlapping_adev(&sub, 1.0, &taus)
        .unwrap_err()
        .to_string();
    assert!(e.contains("data") && e.contains("subnormal"), "{e}");
    let e = fit_series(&vec![3.0; 4096], 1.0, &terms, 0, 1)
        .unwrap_err()
        .to_string();
    assert!(e.contains("data") && e.contains("constant"), "{e}");
}

/// Issue 27, class 6, the model side: the engine is not scale-free (the leakage squares the
/// PSD), so a level whose square leaves f64 is refused by name, and inside the domain the
/// ADEVs scale exactly (the direct terms dominate) instead of coming out 0.
#[test]
fn model_levels_outside_f64_are_refused_and_inside_scale_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let adev_x = |args: &[&str]| -> (Vec<f64>, Vec<f64>) {
        let mut a = args.to_vec();
        a.extend(["--format", "json"]);
        let v: serde_json::Value = serde_json::from_str(&crate::cli::succeeds(&a)).unwrap();
        let x = |k: &str| -> Vec<f64> {
            v[k]["x"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        };
        (x("linear_acceleration_adev"), x("angular_velocity_adev"))
    };
    // The angular velocity is a direct term: exactly linear in the noise scale. The linear
    // acceleration's leakage share scales as the noise scale itself (it is the PSD's
    // square), so below ~1e-20 it is gone to rounding and the deviation is exactly linear too.
    let (_, ang) = adev_x(&["predict", "hf"]);
    let (mid, _) = adev_x(&["predict", "hf", "--noise-scale", "1e-60"]);
    let (qlin, qang) = adev_x(&["predict", "hf", "--noise-scale", "1e-120"]);
    for (a, b) in qang.iter().zip(&ang) {
        assert!(
            *a > 0.0 && (a / b / 1e-120 - 1.0).abs() < 1e-9,
            "{a:e} vs {b:e}"
        );
    }
    for (a, b) in qlin.iter().zip(&mid) {
        assert!(
            *a > 0.0 && (a / b / 1e-60 - 1.0).abs() < 1e-9,
            "{a:e} vs {b:e}"
        );
    }
    let tiny = model_with(
        d,
        "tiny.toml",
        "kind = \"power_law\"\nasd_at_1hz = 1e-170\nexponent = 0.0",
    );
    fails(
        &["predict", tiny.to_str().unwrap()],
        &["tiny.toml", "asd_at_1hz", "normal range"],
    );
    let faint = model_with(
        d,
        "faint.toml",
        "kind = \"power_law\"\npsd_at_1hz = 1e-260\nexponent = 0.0",
    );
    for cmd in ["predict", "simulate"] {
        fails(
            &[cmd, faint.to_str().unwrap()],
            &[
                "model",
                "largest PSD",
                "1.000e-260",
                "outside [1e-250, 1e100]",
            ],
        );
    }
    fails(
        &["predict", "lf", "--noise-scale", "1e-160"],
        &["--noise-scale", "normal range"],
    );
    // Resonator terms name the fields written, not derived ones (class 16).
    let resonator = |extra: &str| {
        format!(
            "kind = \"resonator\"\nmass_kg = 1e-3\nresonance_hz = 5.0\nquality_factor = 1e5\n\
             temperature_k = 300.0\n{extra}"
        )
    };
    for (extra, needle) in [
        (
            "readout_displacement_asd_m = 1e170",
            "readout_displacement_asd_m",
        ),
        (
            "readout_displacement_asd_m = 1e-170",
            "readout_displacement_asd_m",
        ),
        (
            "readout_displacement_asd_m = 1e10\nreadout_corner_hz = 1e300\n",
            "readout_corner_hz",
        ),
    ] {
        let m = model_with(d, "r.toml", &resonator(extra));
        let out = gfins()
            .args(["predict", m.to_str().unwrap()])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && err.contains(needle),
            "{extra}: {err}"
        );
        assert!(!err.contains("displacement_psd_at_1hz"), "{err}");
    }
    fails(
        &["predict", "lf", "--noise-scale", "1e60"],
        &["model", "largest PSD", "after the noise scale 1e60"],
    );
}

/// Issue 27, class 9: outputs a design cancels exactly (fully common-mode noise on the cube:
/// the linear x and angular x, z axes) are round-off on both sides; `check` marks them
/// cancelled instead of failing on the ratio of two round-offs, and still compares the rest.
#[test]
fn check_of_a_fully_common_mode_model_compares_what_does_not_cancel() {
    let dir = tempfile::tempdir().unwrap();
    let m = model_with(
        dir.path(),
        "cm.toml",
        "kind = \"power_law\"\nasd_at_1hz = 1e-3\nexponent = 0.0\ncommon_mode_fraction = 1.0",
    );
    let out = crate::cli::succeeds(&[
        "check",
        m.to_str().unwrap(),
        "--runs",
        "8",
        "--format",
        "json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["pass"], true);
    let rows = v["comparisons"].as_array().unwrap();
    let cancelled: Vec<&serde_json::Value> =
        rows.iter().filter(|c| c["cancelled"] == true).collect();
    let compared = rows.len() - cancelled.len();
    assert!(
        !cancelled.is_empty() && compared >= 10,
        "{} {compared}",
        cancelled.len()
    );
    for c in &cancelled {
        // Both sides are ~1e-16 of the outputs that do not cancel.
        assert!(c["predicted"].as_f64().unwrap() < 1e-15, "{c}");
        assert!(c["simulated"].as_f64().unwrap() < 1e-15, "{c}");
    }
    assert!(rows
        .iter()
        .any(|c| c["quantity"] == "linear_acceleration_adev"
            && c["axis"] == "x"
            && c["cancelled"] == true));
    let table = crate::cli::succeeds(&["check", m.to_str().unwrap(), "--runs", "8"]);
    assert!(
        table.contains("cancels") && table.contains("PASS"),
        "{table}"
    );
}

/// Issue 27, classes 14 and 15: memory and work go through their estimates before any work
/// (a sweep's engines, prepared again per thread for per-sensor models; tolerance draws that
/// keep every output time), and the tolerance work limit is about a minute.
#[test]
fn sweeps_and_tolerances_estimate_memory_before_working() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // An engine holds a prepared spectrum per part of its models and per pair of parts: a
    // model with a common-mode part and HF on some sensors are three parts, six spectra of
    // 8e6 bins (12 GB at 256 B a bin).
    write(d, "mixed.toml", &cube_with_sensor_model("hf"));
    write(
        d,
        "cm.toml",
        "name = \"cm\"\nprovenance = \"t\"\n[[term]]\nkind = \"power_law\"\n\
         psd_at_1hz = 1e-12\nexponent = 0.0\ncommon_mode_fraction = 0.5\n",
    );
    let sweep = write(
        d,
        "s.toml",
        "model = \"cm.toml\"\narray = \"mixed.toml\"\n[record]\nsample_rate_hz = 1.0\n\
         duration_s = 1.6e7\n[axes]\nhalf_size_m = [0.1, 0.2]\n",
    );
    fails(
        &["sweep", sweep.to_str().unwrap(), "--threads", "4"],
        &[
            "bytes of memory",
            "the largest engine 12288 MB",
            "limit of 8589934592",
        ],
    );
    fails(
        &[
            "tolerance",
            "lf",
            "--gravity",
            "--misalignment-rad",
            "1e-4",
            "--sample-rate-hz",
            "1",
            "--duration-s",
            "200",
            "--draws",
            "300000",
        ],
        &[
            "300000 draws",
            "72 output times",
            "bytes of memory",
            "--draws",
        ],
    );
    fails(
        &[
            "tolerance",
            "lf",
            "--gravity",
            "--misalignment-rad",
            "1e-4",
            "--sample-rate-hz",
            "1",
            "--duration-s",
            "2000",
            "--draws",
            "200000",
        ],
        &["sample-draws", "limit of 300000000"],
    );
}

/// Issue 27, class 14: a sweep over records too large to keep together prepares them in
/// batches and drops each batch; the rows are those of the same designs swept one by one.
#[test]
fn a_sweep_over_many_records_matches_single_designs() {
    // 6 records of 1e6 bins at 1 Hz, 256 MB estimated each: batches of four and two engines
    // (at most 1 GiB held); rows 1 and 5 (one of each batch) against the design swept alone.
    let durations: Vec<String> = (0..6)
        .map(|i| format!("{}.0", 2e6 + 1e4 * i as f64))
        .collect();
    let text = format!(
        "model = \"lf\"\n[record]\nsample_rate_hz = 1.0\nduration_s = 1000.0\n[axes]\n\
         duration_s = [{}]\n",
        durations.join(", ")
    );
    let dir = tempfile::tempdir().unwrap();
    let all = crate::cli::succeeds(&[
        "sweep",
        write(dir.path(), "all.toml", &text).to_str().unwrap(),
    ]);
    let rows: Vec<&str> = all.lines().skip(1).collect();
    assert_eq!(rows.len(), 6);
    for (i, dur) in durations.iter().enumerate().step_by(4) {
        let one = text.replace(&format!("[{}]", durations.join(", ")), &format!("[{dur}]"));
        let p = write(dir.path(), "one.toml", &one);
        let single = crate::cli::succeeds(&["sweep", p.to_str().unwrap()]);
        assert_eq!(single.lines().nth(1).unwrap(), rows[i], "{dur}");
    }
}

/// Issue 27, class 17: messages name what the user wrote. The CLI's name the flags (library
/// hints quote the library's parameters, which the CLI maps); a sweep's name the sweep file's
/// keys, since that is what its designs are written in, and say where a misplaced key goes.
#[test]
fn messages_name_what_the_user_wrote() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // The same library limit, on the command line and in a sweep.
    fails(
        &["predict", "lf", "--duration-s", "1e9"],
        &["lower --sample-rate-hz or --duration-s"],
    );
    let big = write(
        d,
        "big.toml",
        "model = \"lf\"\n[record]\nsample_rate_hz = 1.0\nduration_s = 1e9\n[axes]\n\
         half_size_m = [0.1]\n",
    );
    let out = gfins()
        .args(["sweep", big.to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("lower `sample_rate_hz` or `duration_s`"),
        "{err}"
    );
    assert!(!err.contains("--duration-s"), "{err}");
    fails(
        &["simulate", "lf", "--runs", "100000000"],
        &["--runs", "--threads", "bytes of memory"],
    );
    // A library message names its parameters; the command line, its flags.
    fails(
        &["tolerance", "lf", "--misalignment-rad", "1e-4"],
        &["--gravity-m-s2", "--motion"],
    );
    fails(
        &["tolerance", "lf", "--gravity"],
        &[
            "--misalignment-rad",
            "--misplacement-m",
            "--scale-factor-ppm",
        ],
    );
    // A record written at the top of a sweep; a CSV motion in a sweep.
    let top = write(
        d,
        "top.toml",
        "model = \"lf\"\nsample_rate_hz = 2.0\n[axes]\nhalf_size_m = [0.1]\n",
    );
    fails(
        &["sweep", top.to_str().unwrap()],
        &["top.toml:2", "sample_rate_hz", "[record] table"],
    );
    write(d, "w.csv", "0.0,0.0,0.0\n");
    let csv = write(
        d,
        "csv.toml",
        "model = \"lf\"\nmotion = \"w.csv\"\n[axes]\nhalf_size_m = [0.1]\n",
    );
    fails(
        &["sweep", csv.to_str().unwrap()],
        &["design 1", "w.csv", "TOML file of sinusoids"],
    );
    let e = gfins::input::load_motion(&d.join("w.csv"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("sampled at the record's rate") && !e.contains("use load_motion_csv"),
        "{e}"
    );
}

/// Issue 27, class 16: `reproduce` checks its three simulations (runs, memory) before the
/// first of its 16 steps, and names the one flag the user can change.
#[test]
fn reproduce_refuses_its_runs_before_any_step() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rep");
    let o = out.to_str().unwrap();
    for (runs, needles) in [
        ("1", &["invalid --runs", "at least 2"][..]),
        ("0", &["invalid --runs", "at least 2"][..]),
        ("100000000", &["bytes of memory", "lower --runs"][..]),
    ] {
        let r = gfins()
            .args(["reproduce", "--out", o, "--runs", runs])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(1), "{runs}: {err}");
        assert!(!err.contains("[1/16]"), "{runs}: a step ran: {err}");
        for n in needles {
            assert!(err.contains(n), "{runs}: {n} not in {err}");
        }
        assert!(!err.contains("--duration-s"), "{err}");
        assert!(!out.exists(), "{runs}: {o} was created");
    }
    assert!(entries(dir.path()).is_empty());
}

/// Issue 27, class 19: a sweep table edited to hold a NaN or an infinity is refused at its
/// line (gfins writes neither); a chart's non-numeric cell is named by its line; a
/// near-planar array's unseen combinations keep their small coefficients.
#[test]
fn hints_name_the_row_and_keep_small_coefficients() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let sweep = write(
        d,
        "s.toml",
        "model = \"lf\"\n[axes]\nhalf_size_m = [0.1, 0.2, 0.3]\n",
    );
    let table = d.join("t.csv");
    crate::cli::succeeds(&[
        "sweep",
        sweep.to_str().unwrap(),
        "-o",
        table.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&table).unwrap();
    let y = "linear_acceleration_adev_x_tau_1s";
    let svg = d.join("c.svg");
    for (row, col, bad) in [(2, 1, "NaN"), (3, 0, "inf"), (1, 1, "-inf")] {
        let mut lines: Vec<Vec<String>> = text
            .lines()
            .map(|l| l.split(',').map(str::to_string).collect())
            .collect();
        lines[row][col] = bad.to_string();
        let edited: String = lines.iter().map(|l| l.join(",") + "\n").collect();
        let p = write(d, "edited.csv", &edited);
        fails(
            &[
                "plot",
                "sweep",
                p.to_str().unwrap(),
                "--x",
                "half_size_m",
                "--y",
                y,
                "-o",
                svg.to_str().unwrap(),
            ],
            &[
                &format!("edited.csv:{}", row + 1),
                &format!("`{bad}` is not a finite number"),
            ],
        );
    }
    fails(
        &[
            "plot",
            "sweep",
            table.to_str().unwrap(),
            "--x",
            "warnings",
            "--y",
            y,
            "-o",
            svg.to_str().unwrap(),
        ],
        &["invalid --x warnings", "t.csv:2", "not a number"],
    );
    assert!(!svg.exists());
    // Sensors in the plane z = 1e-4 x with in-plane axes: the unseen acceleration is along
    // the plane's normal (−1e-4, 0, 1), and its small coefficient is printed, not 0.
    let e = 1e-4;
    let pts = [
        (1.0, 0.0),
        (0.0, 1.0),
        (-1.0, 0.0),
        (0.0, -1.0),
        (0.7, 0.7),
        (-0.7, 0.7),
    ];
    let axes = [
        (0.0, 1.0),
        (1.0, 0.0),
        (0.0, 1.0),
        (1.0, 0.0),
        (1.0, -1.0),
        (1.0, 1.0),
    ];
    let mut a = String::from("name = \"tilted\"\n");
    for ((x, y), (ax, ay)) in pts.iter().zip(axes) {
        a += &format!(
            "[[sensor]]\nposition_m = [{x:?}, {y:?}, {:?}]\naxis = [{ax:?}, {ay:?}, {:?}]\n",
            e * x,
            e * ax
        );
    }
    let p = write(d, "tilted.toml", &a);
    fails(
        &["predict", "lf", "--array", p.to_str().unwrap()],
        &[
            "rank 3 of 6",
            "-1.00e-4 a_x + a_z",
            "wdot_x + 1.00e-4 wdot_z",
        ],
    );
}

/// Issue 27, class 7: an ADEV table fitted with relative weights and no degrees of freedom
/// left has no scatter to give uncertainties; it is refused instead of reporting σ = 0 and
/// "resolved". With an edf column the uncertainties are absolute and the fit stands.
#[test]
fn a_fit_with_no_degrees_of_freedom_claims_no_uncertainty() {
    use gfins::allan::fit::{fit_ieee952, FitTerm};
    let (tau, adev) = ([1.0, 100.0], [1e-3, 1.2e-4]);
    let terms = [FitTerm::White, FitTerm::Flicker];
    let e = fit_ieee952(&tau, &adev, None, &terms)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("0 degrees of freedom") && e.contains("edf"),
        "{e}"
    );
    let f = fit_ieee952(&tau, &adev, Some(&[100.0, 5.0]), &terms).unwrap();
    assert_eq!(f.dof, 0);
    assert!(
        f.coefficients.iter().all(|c| c.sigma > 0.0),
        "{:?}",
        f.coefficients
    );
    let dir = tempfile::tempdir().unwrap();
    let t = write(dir.path(), "a.csv", "tau_s,adev\n1,1e-3\n100,1.2e-4\n");
    fails(
        &[
            "fit",
            "--from-adev",
            t.to_str().unwrap(),
            "--terms",
            "white,flicker",
        ],
        &["0 degrees of freedom"],
    );
}
