//! Property tests: random mutations of valid inputs never make a parser panic, and whatever a
//! parser accepts keeps its invariants; through the CLI, a mutated model either fails with a
//! one-line error or succeeds with finite numbers only, within a time bound.
//!
//! Cases: `PROPTEST_CASES` (default 256 per parser, 12 for the CLI; the CLI test runs
//! `max(cases / 20, 12)`). Run once at length with `PROPTEST_CASES=4096`.

use proptest::prelude::*;

use gfins::io::{parse_array, parse_device, parse_model, parse_motion, parse_output};
use gfins::psd::Psd;

const ARRAY: &str = "name = \"a\"\n[[sensor]]\nposition_m = [0, 0, -0.25]\naxis = [1, 1, 0]\n\
[[sensor]]\nposition_m = [0, -0.25, 0]\naxis = [1, 0, 1]\n[[sensor]]\nposition_m = [-0.25, 0, 0]\n\
axis = [0, 1, 1]\n[[sensor]]\nposition_m = [0.25, 0, 0]\naxis = [0, -1, 1]\n[[sensor]]\n\
position_m = [0, 0.25, 0]\naxis = [-1, 0, 1]\n[[sensor]]\nposition_m = [0, 0, 0.25]\naxis = [-1, 1, 0]\n";

fn bundled(name: &str) -> &'static str {
    gfins::io::bundled_models()
        .iter()
        .map(|b| (b.name, b.text))
        .chain(
            gfins::io::bundled_devices()
                .iter()
                .map(|b| (b.name, b.text)),
        )
        .find(|(n, _)| *n == name)
        .map(|(_, t)| t)
        .unwrap()
}

/// Pieces a mutation inserts: syntax, signs, extreme and non-finite numbers, units.
const PIECES: &[&str] = &[
    "0",
    "-",
    "1e308",
    "-1e308",
    "1e-320",
    "nan",
    "inf",
    "\"",
    "[",
    "]",
    "=",
    "\n",
    ",",
    ".",
    "e",
    "1e9",
    "-3.0",
    "0.0",
    " ",
    "ug",
    "deg/h",
    "[[term]]\n",
    "[record]\n",
    "\u{feff}",
    "}",
];

/// Applies `edits` (position fraction, kind, piece) to `text` on char boundaries.
fn mutate(text: &str, edits: &[(f64, u8, usize)]) -> String {
    let mut s: Vec<char> = text.chars().collect();
    for &(at, kind, piece) in edits {
        let i = ((at * s.len() as f64) as usize).min(s.len());
        let p: Vec<char> = PIECES[piece % PIECES.len()].chars().collect();
        match kind % 3 {
            0 => {
                s.splice(i..i, p);
            }
            1 => {
                let j = (i + 1 + (piece % 7)).min(s.len());
                s.drain(i..j);
            }
            _ => {
                let j = (i + p.len()).min(s.len());
                s.splice(i..j, p);
            }
        }
    }
    s.into_iter().collect()
}

fn edits() -> impl Strategy<Value = Vec<(f64, u8, usize)>> {
    prop::collection::vec((0.0..1.0f64, any::<u8>(), any::<usize>()), 1..6)
}

proptest! {
    #![proptest_config(ProptestConfig { failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn model_parser_never_panics_and_keeps_its_invariants(e in edits(), which in 0..3usize) {
        let text = mutate(bundled(["lf", "hf", "lf-thermal"][which]), &e);
        if let Ok(m) = parse_model(&text, "m.toml", None) {
            prop_assert!(!m.terms().is_empty());
            if let Some(r) = m.record() {
                prop_assert!(r.sample_rate_hz() > 0.0 && r.duration_s() > 0.0);
                if let Ok(b) = m.band_limited(&r) {
                    let f = r.nyquist_hz() * 0.5;
                    prop_assert!(b.psd(f) >= 0.0 && !b.psd(f).is_nan());
                }
            }
        }
    }

    #[test]
    fn device_parser_never_panics(e in edits(), which in 0..2usize) {
        let text = mutate(bundled(["adis16490", "astrix-ns"][which]), &e);
        if let Ok(d) = parse_device(&text, "d.toml") {
            for q in [gfins::psd::Quantity::LinearAcceleration, gfins::psd::Quantity::AngularVelocity] {
                if let Some(t) = d.terms(q) {
                    let v = t.adev(1.0);
                    prop_assert!(v.is_finite() && v >= 0.0, "adev {v}");
                }
            }
        }
    }

    #[test]
    fn array_and_motion_parsers_never_panic(e in edits()) {
        if let Ok(a) = parse_array(&mutate(ARRAY, &e), "a.toml") {
            prop_assert!(a.sensors().len() >= 6);
            prop_assert!(a.sensors().iter().all(|s| s.position_m.iter().chain(&s.axis).all(|v| v.is_finite())));
        }
        let motion = mutate(
            "name = \"m\"\n[[angular_acceleration]]\naxis = \"x\"\namplitude_rad_s2 = 1e-3\nfrequency_hz = 0.01\nphase_rad = 0.5\n",
            &e,
        );
        if let Ok(m) = parse_motion(&motion, "m.toml") {
            let w = m.angular_acceleration(1.0);
            prop_assert!(w.iter().all(|v| v.is_finite()));
        }
    }

    #[test]
    fn saved_output_reader_never_panics(e in edits()) {
        let text = mutate(saved_budget(), &e);
        let _ = parse_output(&text, "p.json");
    }
}

/// A small saved `predict` output (white noise, 32 bins).
fn saved_budget() -> &'static str {
    static TEXT: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    TEXT.get_or_init(|| {
        let m = gfins::AccelerometerModel::white(1e-4).unwrap();
        let b = gfins::predict(
            &m,
            &gfins::SensorArray::cube(0.25).unwrap(),
            &gfins::Settings::new(gfins::Record::new(1.0, 64.0).unwrap()),
        )
        .unwrap();
        serde_json::to_string(&b).unwrap()
    })
}

/// Every number in a JSON value is finite (serde_json writes NaN and inf as null, so a null
/// inside an array of numbers counts as not finite).
#[cfg(feature = "cli")]
fn all_finite(v: &serde_json::Value) -> bool {
    match v {
        serde_json::Value::Number(n) => n.as_f64().is_some_and(f64::is_finite),
        serde_json::Value::Array(a) => {
            let numeric = a.iter().any(|x| x.is_number());
            a.iter().all(|x| !(numeric && x.is_null()) && all_finite(x))
        }
        serde_json::Value::Object(o) => o.values().all(all_finite),
        _ => true,
    }
}

#[cfg(feature = "cli")]
#[test]
fn cli_on_mutated_models_fails_cleanly_or_writes_finite_numbers() {
    use proptest::test_runner::{Config, TestRunner};
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse::<u32>().ok())
        .map_or(12, |c| (c / 20).max(12));
    let mut runner = TestRunner::new(Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    });
    let dir = tempfile::tempdir().unwrap();
    runner
        .run(&(edits(), 0..2usize), |(e, which)| {
            // Short records keep each run well inside the time bound.
            let base = bundled(["lf", "hf"][which])
                .replace("duration_s = 10000.0", "duration_s = 500.0")
                .replace("duration_s = 500.0", "duration_s = 50.0");
            let path = dir.path().join("m.toml");
            std::fs::write(&path, mutate(&base, &e)).unwrap();
            let out = crate::cli::gfins()
                .timeout(std::time::Duration::from_secs(60))
                .arg("predict")
                .arg(&path)
                .args(["--format", "json"])
                .output()
                .unwrap();
            let err = String::from_utf8_lossy(&out.stderr);
            prop_assert!(!err.contains("panicked"), "{err}");
            if out.status.success() {
                let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
                prop_assert!(all_finite(&v), "non-finite number in a successful output");
            } else {
                prop_assert_eq!(out.status.code(), Some(1), "{}", err);
                prop_assert_eq!(err.trim_end().lines().count(), 1, "{}", err);
            }
            Ok(())
        })
        .unwrap();
}
