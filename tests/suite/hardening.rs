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
        let killed = std::process::Command::new("kill")
            .args(["-TERM", &pid])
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
