//! Property tests: random mutations of valid inputs never make a parser panic, and whatever a
//! parser accepts keeps its invariants; through the CLI, a mutated model either fails with a
//! one-line error or succeeds with finite numbers only, within a time bound.
//!
//! Cases: `PROPTEST_CASES` (default 256 per parser, 12 for the CLI; the CLI test runs
//! `max(cases / 20, 12)`). Run once at length with `PROPTEST_CASES=4096`. The cases are drawn
//! from a fixed seed, so that a run is reproducible (a CI run found the LPSD's 2-sample
//! segments with a random one); `PROPTEST_RNG_SEED=N` explores others.

use proptest::prelude::*;

use gfins::input::{parse_array, parse_device, parse_model, parse_motion};
use gfins::output::parse_output;
use gfins::psd::Psd;

/// The seed the cases are drawn from: `PROPTEST_RNG_SEED`, else a fixed one.
fn seed() -> proptest::test_runner::RngSeed {
    let s = std::env::var("PROPTEST_RNG_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(20_261_221);
    proptest::test_runner::RngSeed::Fixed(s)
}

const ARRAY: &str = "name = \"a\"\n[[sensor]]\nposition_m = [0, 0, -0.25]\naxis = [1, 1, 0]\n\
[[sensor]]\nposition_m = [0, -0.25, 0]\naxis = [1, 0, 1]\n[[sensor]]\nposition_m = [-0.25, 0, 0]\n\
axis = [0, 1, 1]\n[[sensor]]\nposition_m = [0.25, 0, 0]\naxis = [0, -1, 1]\n[[sensor]]\n\
position_m = [0, 0.25, 0]\naxis = [-1, 0, 1]\n[[sensor]]\nposition_m = [0, 0, 0.25]\naxis = [-1, 1, 0]\n";

fn bundled(name: &str) -> &'static str {
    gfins::input::bundled_models()
        .iter()
        .map(|b| (b.name, b.text))
        .chain(
            gfins::input::bundled_devices()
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
    #![proptest_config(ProptestConfig { failure_persistence: None, rng_seed: seed(), ..ProptestConfig::default() })]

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

const SWEEP: &str = "model = \"lf\"\narray = \"cube\"\nleakage = \"finite-record\"\n\
noise_scale = 1.0\n[record]\nsample_rate_hz = 1.0\nduration_s = 200.0\n[outputs]\ntau_s = [1.0, 10.0]\n\
[axes]\nhalf_size_m = [0.1, 0.25]\nnoise_scale = { from = 0.5, to = 2.0, points = 3, scale = \"log\" }\n\
estimator = [\"integrating\"]\n";

const ADEV_TABLE: &str = "tau_s,adev,edf\n1,1e-3,500\n2,7.1e-4,300\n4,5e-4,150\n8,3.6e-4,80\n\
16,2.6e-4,40\n32,1.9e-4,20\n";

/// Numbers a generated setting takes: ordinary, extreme, zero, negative, non-finite.
fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => 1e-6..10.0f64,
        1 => prop::sample::select(vec![0.0, -1.0, 1e-320, 1e300, f64::NAN, f64::INFINITY, -0.0, 0.999_999_999]),
    ]
}

/// A sweep cannot be run faster than its designs: cases that parse are run only when small.
const RUN_DESIGNS: usize = 8;

proptest! {
    #![proptest_config(ProptestConfig { failure_persistence: None, rng_seed: seed(), ..ProptestConfig::default() })]

    /// Issue 27: the sweep parser never panics; what it accepts has axes of finite values
    /// (or text), at most MAX_DESIGNS designs and written order; a small accepted sweep runs
    /// or fails with an error, and its table holds only finite numbers.
    #[test]
    fn sweep_parser_never_panics_and_keeps_its_invariants(e in edits()) {
        let text = mutate(SWEEP, &e);
        if let Ok(spec) = gfins::sweep::parse_sweep(&text, "s.toml") {
            prop_assert!(spec.designs() >= 1 && spec.designs() <= gfins::sweep::MAX_DESIGNS);
            for (name, values) in &spec.axes {
                prop_assert!(!values.is_empty(), "{name}");
                for v in values {
                    if let gfins::sweep::Value::Num(x) = v {
                        prop_assert!(x.is_finite(), "{name} {x}");
                    }
                }
            }
            prop_assert!(spec.tau_s.iter().all(|t| t.is_finite() && *t > 0.0));
            if spec.designs() <= RUN_DESIGNS {
                if let Ok(t) = gfins::sweep::run_sweep(&spec, &|_| {}) {
                    prop_assert_eq!(t.rows.len(), spec.designs());
                    for r in &t.rows {
                        for c in r {
                            if let gfins::sweep::Cell::Num(x) = c {
                                prop_assert!(x.is_finite());
                            }
                        }
                    }
                }
            }
        }
    }

    /// The fit's table reader and the fit never panic; an accepted table gives coefficients
    /// and uncertainties that are finite and >= 0.
    #[test]
    fn fit_table_reader_and_fit_never_panic(e in edits(), which in 0..4usize) {
        use gfins::allan::fit::{fit_ieee952, FitTerm};
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("t.csv");
        std::fs::write(&p, mutate(ADEV_TABLE, &e)).unwrap();
        if let Ok(t) = gfins::input::data_file::read_adev_table(&p) {
            prop_assert!(t.tau_s.windows(2).all(|w| w[0] < w[1]));
            let terms = [
                &[FitTerm::White][..],
                &[FitTerm::White, FitTerm::RandomWalk],
                &[FitTerm::White, FitTerm::Flicker, FitTerm::RandomWalk],
                &[FitTerm::Quantization, FitTerm::White, FitTerm::Flicker, FitTerm::RandomWalk, FitTerm::RateRamp],
            ][which];
            if let Ok(f) = fit_ieee952(&t.tau_s, &t.adev, t.edf.as_deref(), terms) {
                for c in &f.coefficients {
                    prop_assert!(c.value.is_finite() && c.value >= 0.0, "{} {}", c.symbol, c.value);
                    prop_assert!(c.sigma.is_finite() && c.sigma >= 0.0, "{} {}", c.symbol, c.sigma);
                }
                prop_assert!(f.chi2.is_finite());
            }
        }
    }

    /// LPSD never panics on any settings; an accepted estimate has increasing frequencies, a
    /// finite PSD >= 0, and a spread exactly where two or more segments were averaged.
    #[test]
    fn lpsd_settings_never_panic_and_keep_their_invariants(
        frequencies in 0..80usize,
        averages in 0..200usize,
        min_bins in wild(),
        overlap in prop::option::of(wild()),
        psll in prop::option::of(prop_oneof![0.0..500.0f64, Just(f64::NAN)]),
        n in 0..600usize,
        seed in any::<u64>(),
        scale in prop::sample::select(vec![1.0, 1e-120, 1e140, 1e-300]),
    ) {
        use gfins::psd::lpsd::{lpsd, LpsdSettings, LpsdWindow};
        let mut rng = crate::util::Rng::new(seed);
        let y: Vec<f64> = (0..n).map(|_| scale * rng.normal()).collect();
        let s = LpsdSettings {
            frequencies,
            averages,
            min_bins,
            overlap,
            window: psll.map_or(LpsdWindow::Hann, |psll_db| LpsdWindow::Kaiser { psll_db }),
        };
        if let Ok(l) = lpsd(&y, 2.0, &s) {
            prop_assert!(l.frequency_hz.windows(2).all(|w| w[0] < w[1]));
            for i in 0..l.psd.len() {
                prop_assert!(l.psd[i].is_finite() && l.psd[i] >= 0.0, "{}", l.psd[i]);
                prop_assert_eq!(l.psd_std[i].is_some(), l.averages[i] >= 2);
                prop_assert!(l.psd_std[i].is_none_or(|v| v.is_finite() && v >= 0.0));
            }
        }
    }
}

proptest! {
    // Each case runs a (small) tolerance analysis: fewer cases.
    #![proptest_config(ProptestConfig { failure_persistence: None, rng_seed: seed(), cases: 48, ..ProptestConfig::default() })]

    /// The tolerance settings never make the analysis panic; what it accepts it answers in
    /// finite numbers only.
    #[test]
    fn tolerance_settings_never_panic_and_answer_finitely(
        misalignment in wild(),
        misplacement in wild(),
        ppm in wild(),
        draws in 0..40usize,
        fs in prop::sample::select(vec![1.0, 10.0, 0.0, f64::NAN]),
        t in prop::sample::select(vec![20.0, 64.0, 1e-3, 1e12]),
        gravity in prop::option::of(prop::sample::select(vec![9.80665, 0.0, -1.0, 1e300])),
        schuler in any::<bool>(),
        tilt in wild(),
    ) {
        use gfins::navigation::Navigation;
        use gfins::propagation::sources::SensorModels;
        use gfins::tolerance::{tolerance, ToleranceSettings, Tolerances};
        let Ok(record) = gfins::Record::new(fs, t) else { return Ok(()); };
        let mut s = ToleranceSettings::new(
            record,
            Tolerances {
                misalignment_rad: misalignment * 1e-4,
                misplacement_m: misplacement * 1e-3,
                scale_factor_ppm: ppm * 100.0,
            },
        );
        s.draws = draws;
        s.navigation = Navigation {
            gravity_m_s2: gravity,
            schuler,
            initial_tilt_error_rad: tilt * 1e-3,
            ..Navigation::default()
        };
        let m = gfins::AccelerometerModel::white(1e-5).unwrap();
        let cube = gfins::SensorArray::cube(0.25).unwrap();
        if let Ok(r) = tolerance(&SensorModels::uniform(&m, 6), &cube, &s) {
            let v = serde_json::to_value(&r).unwrap();
            prop_assert!(all_finite(&v), "{v}");
        }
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
            &gfins::Scenario::new(gfins::Record::new(1.0, 64.0).unwrap()),
        )
        .unwrap();
        serde_json::to_string(&b).unwrap()
    })
}

/// Every number in a JSON value is finite (serde_json writes NaN and inf as null, so a null
/// inside an array of numbers counts as not finite).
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
        rng_seed: seed(),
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

/// What the motion fuzzing found: a 1e308 Hz term parsed, and its phase `2πf·t` overflowed to
/// a NaN motion. The parser now names the field and the limit.
#[test]
fn a_motion_frequency_beyond_the_limit_is_refused() {
    let text = "name = \"m\"\n[[angular_acceleration]]\naxis = \"x\"\namplitude_rad_s2 = 1e-3\n\
                frequency_hz =1e308\nphase_rad = 0.5\n";
    let err = parse_motion(text, "m.toml").unwrap_err().to_string();
    assert!(
        err.contains("m.toml") && err.contains("frequency_hz") && err.contains("at most 1e12"),
        "{err}"
    );
    let ok = text.replace("1e308", "1e12");
    assert!(parse_motion(&ok, "m.toml").is_ok());
}
