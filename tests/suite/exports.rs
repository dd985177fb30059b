//! The IMU noise exports (`--format kalibr|vins|openvins`): numbers YAML 1.1 reads as floats,
//! the bounding fit (on or above the prediction at every τ, and the least such pair), no
//! density of 0, the white-noise cube against the IEEE 952 closed forms. The files are also
//! loaded with their consumers' parsers (PyYAML, OpenCV) in python/tests/test_exports.py.

use gfins::output::kalibr::{fit_noise, yaml_float, ImuFit, FLOOR_VARIANCE_FRACTION};
use gfins::{predict, AccelerometerModel, Record, Scenario, SensorArray};

/// YAML 1.1's float: `[-+]?([0-9][0-9_]*)?\.[0-9.]*([eE][-+][0-9]+)?` (PyYAML's resolver).
fn is_yaml11_float(s: &str) -> bool {
    let s = s.strip_prefix(['-', '+']).unwrap_or(s);
    let (body, exp) = match s.find(['e', 'E']) {
        Some(i) => (&s[..i], Some(&s[i + 1..])),
        None => (s, None),
    };
    let Some(dot) = body.find('.') else {
        return false;
    };
    let (int, frac) = (&body[..dot], &body[dot + 1..]);
    let int_ok = int.is_empty()
        || (int.starts_with(|c: char| c.is_ascii_digit())
            && int.chars().all(|c| c.is_ascii_digit() || c == '_'));
    let frac_ok = frac.chars().all(|c| c.is_ascii_digit() || c == '.');
    let exp_ok = exp.map_or(true, |e| {
        let d = e.strip_prefix(['-', '+']);
        d.is_some_and(|d| !d.is_empty() && d.chars().all(|c| c.is_ascii_digit()))
    });
    int_ok && frac_ok && exp_ok
}

#[test]
fn every_exported_number_is_a_yaml_float_that_round_trips() {
    // Magnitudes from 1e-300 to 1e300 with awkward mantissas, the integers an update rate
    // takes, and the short forms that PyYAML reads as strings (`2e-6`, `1e0`, `100`).
    let mut values = vec![1.0, 100.0, 200.0, 2e-6, 1e-3, 1e7, 0.25, 9.80665];
    let mut v = 1.234_567_890_123_4e-300;
    while v < 1e300 {
        values.push(v);
        values.push(v * 3.0);
        v *= 1.0e7;
    }
    for v in values {
        let s = yaml_float(v);
        assert!(is_yaml11_float(&s), "{v} written as `{s}`");
        assert_eq!(s.parse::<f64>().unwrap(), v, "`{s}` does not round-trip");
    }
    assert!(!is_yaml11_float("2e-6") && !is_yaml11_float("0e0") && !is_yaml11_float("100"));
    assert_eq!(yaml_float(100.0), "100.0");
    assert_eq!(yaml_float(2e-6), "2.0e-6");
}

fn curve(taus: &[f64], n: f64, k: f64, bump: f64) -> Vec<f64> {
    taus.iter()
        .map(|&t| ((n * n / t + k * k * t / 3.0) * (1.0 + bump * (2.0 * t.ln()).sin())).sqrt())
        .collect()
}

#[test]
fn bound_recovers_an_exact_curve_and_is_the_least_pair_above_a_bumpy_one() {
    let taus: Vec<f64> = (0..40).map(|i| 0.1 * 1.3f64.powi(i)).collect();
    // An exact N²/τ + K²τ/3 is its own bound (every ratio 1): both coefficients to 1e-9.
    let f = fit_noise(&taus, &curve(&taus, 2e-3, 5e-5, 0.0), ImuFit::Bound).unwrap();
    assert!(
        (f.n / 2e-3 - 1.0).abs() < 1e-9 && (f.k / 5e-5 - 1.0).abs() < 1e-9,
        "{f:?}"
    );
    assert!((f.ratio_min - 1.0).abs() < 1e-9 && (f.ratio_max - 1.0).abs() < 1e-9);
    // A curve ±30 % off that shape: the pair is on or above it everywhere (to rounding) and
    // no pair on a fine scan of N² (with the least feasible K² for each) has a smaller
    // total over-estimate Σ model/σ².
    let adev = curve(&taus, 2e-3, 5e-5, 0.3);
    let f = fit_noise(&taus, &adev, ImuFit::Bound).unwrap();
    assert!(
        f.ratio_min >= 1.0 - 1e-12 && f.floored == (false, false),
        "{f:?}"
    );
    let objective = |x0: f64, x1: f64| -> f64 {
        taus.iter()
            .zip(&adev)
            .map(|(&t, &s)| (x0 / t + x1 * t / 3.0) / (s * s))
            .sum()
    };
    let least_x1 = |x0: f64| -> f64 {
        taus.iter()
            .zip(&adev)
            .map(|(&t, &s)| (s * s - x0 / t) * 3.0 / t)
            .fold(0.0f64, f64::max)
    };
    let x0_max = taus
        .iter()
        .zip(&adev)
        .map(|(&t, &s)| s * s * t)
        .fold(0.0f64, f64::max);
    let scan = (0..=20_000)
        .map(|i| {
            let x0 = x0_max * i as f64 / 20_000.0;
            objective(x0, least_x1(x0))
        })
        .fold(f64::INFINITY, f64::min);
    let ours = objective(f.n * f.n, f.k * f.k);
    assert!(ours <= scan * (1.0 + 1e-9), "{ours} > scan {scan}");
    // Least squares lies below the curve somewhere (it is not a bound).
    let ls = fit_noise(&taus, &adev, ImuFit::LeastSquares).unwrap();
    assert!(ls.ratio_min < 0.95, "{ls:?}");
}

#[test]
fn a_term_that_comes_out_zero_gets_the_floor_not_zero() {
    // Pure white σ = N/√τ: the bound's K is 0, and is raised to add exactly
    // FLOOR_VARIANCE_FRACTION of σ² at the longest τ, where K²τ/3 over σ² is largest.
    let taus: Vec<f64> = (0..20).map(|i| 1.5f64.powi(i)).collect();
    for fit in [ImuFit::Bound, ImuFit::LeastSquares] {
        let f = fit_noise(&taus, &curve(&taus, 1e-4, 0.0, 0.0), fit).unwrap();
        assert!(f.k > 0.0 && f.floored == (false, true), "{f:?}");
        assert!((f.n / 1e-4 - 1.0).abs() < 1e-12, "{f:?}");
        let want = (1.0 + FLOOR_VARIANCE_FRACTION).sqrt();
        assert!((f.ratio_max / want - 1.0).abs() < 1e-12, "{f:?}");
    }
}

/// `key: value` of an exported file (the first number after the key).
fn value(text: &str, key: &str) -> f64 {
    text.lines()
        .find_map(|l| l.trim_start().strip_prefix(&format!("{key}: ")))
        .and_then(|v| v.split_whitespace().next())
        .unwrap_or_else(|| panic!("no {key} in {text}"))
        .parse()
        .unwrap()
}

#[test]
fn white_noise_cube_exports_the_ieee952_closed_forms() {
    // White accelerometers of one-sided PSD G on the cube (ℓ = 0.25 m): the linear
    // acceleration is white with PSD G/2 (Kalibr density √(G/4)); the angular rate integrates
    // a white angular acceleration of PSD G/(2ℓ²) = 8G (gyroscope random walk √(4G)). At
    // ASD 1e-6 the leakage sets in after ~1.6e6 s (2ℓ√(fs/G)), far beyond the record, so the
    // closed forms hold within the band limit's 1.5 % at 10 samples; the 3 % is the
    // tolerance, for both fits.
    let g: f64 = 1e-12;
    let m = AccelerometerModel::white(g.sqrt()).unwrap();
    let b = predict(
        &m,
        &SensorArray::cube(0.25).unwrap(),
        &Scenario::new(Record::new(10.0, 4000.0).unwrap()),
    )
    .unwrap();
    for fit in [ImuFit::Bound, ImuFit::LeastSquares] {
        let opts = gfins::output::kalibr::ImuExport { fit, inflate: 1.0 };
        for (format, acc_n, gyr_w) in [
            (
                gfins::output::Format::Kalibr,
                "accelerometer_noise_density",
                "gyroscope_random_walk",
            ),
            (gfins::output::Format::Vins, "acc_n", "gyr_w"),
            (
                gfins::output::Format::OpenVins,
                "accelerometer_noise_density",
                "gyroscope_random_walk",
            ),
        ] {
            let text = gfins::output::export::render_with(&b, format, &opts).unwrap();
            let (n, k) = (value(&text, acc_n), value(&text, gyr_w));
            assert!(
                (n / (g / 4.0).sqrt() - 1.0).abs() < 0.03,
                "{fit:?} {format:?}: {n}"
            );
            assert!(
                (k / (4.0 * g).sqrt() - 1.0).abs() < 0.03,
                "{fit:?} {format:?}: {k}"
            );
        }
    }
    // The bounding pair lies on or above the predicted deviation at every τ it covers.
    let (acc, gyr, _) = gfins::output::kalibr::fit_budget(&b, ImuFit::Bound).unwrap();
    assert!(acc.ratio_min >= 1.0 - 1e-12 && gyr.ratio_min >= 1.0 - 1e-12);
}

#[test]
fn bound_lies_on_or_above_the_bundled_models_deviations() {
    // The bundled models' deviations are flat or red over most of τ: least squares is up to
    // ~6× under them somewhere (ratio_min), the bound never is, on every axis and τ kept.
    for name in ["lf", "hf"] {
        let m = gfins::input::load_model(name.as_ref()).unwrap();
        let b = predict(
            &m,
            &SensorArray::cube(0.25).unwrap(),
            &Scenario::new(m.record().unwrap()),
        )
        .unwrap();
        let (acc, gyr, (lo, hi)) = gfins::output::kalibr::fit_budget(&b, ImuFit::Bound).unwrap();
        for (f, adev) in [
            (acc, &b.linear_acceleration_adev),
            (gyr, &b.angular_velocity_adev),
        ] {
            assert!(f.n > 0.0 && f.k > 0.0);
            for (j, &t) in b.tau_s.iter().enumerate() {
                if t < lo || t > hi {
                    continue;
                }
                let model = (f.n * f.n / t + f.k * f.k * t / 3.0).sqrt();
                for a in 0..3 {
                    assert!(model >= adev.get(a)[j] * (1.0 - 1e-12), "{name} τ {t}");
                }
            }
        }
        let (ls, _, _) = gfins::output::kalibr::fit_budget(&b, ImuFit::LeastSquares).unwrap();
        assert!(ls.ratio_min < 0.5, "{name}: {ls:?}");
    }
}

#[cfg(feature = "cli")]
#[test]
fn cli_imu_formats_options_and_errors() {
    let run = |args: &[&str]| crate::cli::succeeds(args);
    let plain = run(&["predict", "lf", "--format", "vins"]);
    let inflated = run(&[
        "predict",
        "lf",
        "--format",
        "vins",
        "--kalibr-inflate",
        "10",
    ]);
    for key in ["acc_n", "gyr_n", "acc_w", "gyr_w"] {
        let (a, b) = (value(&plain, key), value(&inflated, key));
        assert!((b / a - 10.0).abs() < 1e-12, "{key}: {a} {b}");
    }
    assert_eq!(value(&inflated, "g_norm"), 9.80665);
    let ls = run(&[
        "predict",
        "lf",
        "--format",
        "kalibr",
        "--kalibr-fit",
        "least-squares",
    ]);
    assert!(ls.contains("Fit (least-squares)") && plain.contains("Fit (bound)"));
    // The bound's random walk is above least squares' (the +½ slope at long τ).
    assert!(value(&ls, "accelerometer_random_walk") < value(&plain, "acc_w"));
    crate::cli::fails(
        &["predict", "lf", "--kalibr-fit", "bound"],
        &["invalid --kalibr-fit", "kalibr, vins or openvins"],
    );
    crate::cli::fails(
        &[
            "predict",
            "lf",
            "--format",
            "openvins",
            "--kalibr-inflate",
            "0.5",
        ],
        &["invalid --kalibr-inflate", "between 1 and 1e6"],
    );
    crate::cli::fails(
        &[
            "predict",
            "lf",
            "--format",
            "kalibr",
            "--kalibr-fit",
            "median",
        ],
        &["--kalibr-fit", "bound or least-squares"],
    );
    // A record too short for two τ of 10 samples blames the record, given τ blame the τ.
    crate::cli::fails(
        &["predict", "lf", "--format", "kalibr", "--duration-s", "30"],
        &["invalid --duration-s", "10 samples", "at least 80 s"],
    );
    crate::cli::fails(
        &[
            "predict",
            "hf",
            "--format",
            "vins",
            "--tau-s",
            "0.01,0.05,0.1",
        ],
        &["invalid --tau-s", "tau >= 0.1 s", "1 of the 3 given"],
    );
    crate::cli::fails(
        &["fit", "--from-adev", "x.csv", "--format", "openvins"],
        &["invalid --format openvins"],
    );
}
