//! Typed outputs: every result serialises to JSON and reads back, through the validating
//! constructors, to a value equal to the original (bit for bit: serde_json's
//! `float_roundtrip`), and the CSV export carries every series the JSON does.

use gfins::check::{check, ADEV_TOLERANCE, PSD_TOLERANCE};
use gfins::input::{load_model, parse_model};
use gfins::motion::Motion;
use gfins::output::{parse_output, Output};
use gfins::psd::{Extrapolation, MeasuredSpectrum, Shape, Term};
use gfins::simulate::{simulate, SimulationSettings};
use gfins::{predict, AccelerometerModel, LeakageModel, Record, Scenario, SensorArray};

fn quiet(_: usize) {}

fn round_trip(json: &str) -> Output {
    parse_output(json, "test.json").unwrap_or_else(|e| panic!("{e}"))
}

/// A model with a power law, a band-limited term and a measured spectrum.
fn mixed_model() -> AccelerometerModel {
    let measured = MeasuredSpectrum::new(
        "bench.csv",
        vec![1e-3, 1e-1, 1.0, 10.0],
        vec![4e-14, 1e-14, 3e-15, 2e-15],
        Extrapolation::PowerLaw,
    )
    .unwrap();
    let text = "name = \"mixed\"\nprovenance = \"test\"\n[record]\nsample_rate_hz = 4.0\n\
                duration_s = 512.0\n[[term]]\nkind = \"power_law\"\nasd_at_1hz = 1e-6\n\
                exponent = 0.0\n[[term]]\nkind = \"power_law\"\nasd_at_1hz = 1e-7\n\
                exponent = -2.0\nf_min_hz = 0.01\nf_max_hz = 1.0\n";
    let base = parse_model(text, "mixed.toml", None).unwrap();
    let mut terms = base.terms().to_vec();
    terms.push(Term::new(Shape::Measured(measured)));
    AccelerometerModel::new("mixed", terms)
        .unwrap()
        .with_provenance("test")
        .with_record(base.record())
        .scaled(1.5)
        .unwrap()
}

#[test]
fn predict_outputs_read_back_equal() {
    let lf = load_model("lf".as_ref()).unwrap();
    let motion: Motion = gfins::input::load_motion("models/motion-paper.toml".as_ref()).unwrap();
    let mut settings = Scenario::new(lf.record().unwrap());
    settings.motion = Some(motion);
    let b = predict(&lf, &SensorArray::cube(0.25).unwrap(), &settings).unwrap();
    assert!(b.linear_acceleration_motion_asd.is_some());
    match round_trip(&serde_json::to_string(&b).unwrap()) {
        Output::Predict(r) => assert!(*r == b, "predict read back differs"),
        o => panic!("read back as {}", o.command()),
    }
    // Banded, with a measured spectrum in the echoed model.
    let m = mixed_model();
    let b = predict(
        &m,
        &SensorArray::cube(0.1).unwrap(),
        &Scenario::new(m.record().unwrap()),
    )
    .unwrap()
    .banded(50);
    assert!(b.frequency_band_lower_hz.is_some());
    match round_trip(&serde_json::to_string_pretty(&b).unwrap()) {
        Output::Predict(r) => assert!(*r == b, "banded predict read back differs"),
        o => panic!("read back as {}", o.command()),
    }
}

#[test]
fn simulate_and_check_outputs_read_back_equal() {
    let m = AccelerometerModel::white(1e-4).unwrap();
    let mut s = SimulationSettings::new(Record::new(10.0, 64.0).unwrap());
    s.runs = 16;
    s.seed = 7;
    s.trace_runs = 2;
    let sim = simulate(&m, &SensorArray::cube(0.25).unwrap(), &s, &quiet).unwrap();
    assert_eq!(sim.traces.len(), 2);
    match round_trip(&serde_json::to_string(&sim).unwrap()) {
        Output::Simulate(r) => assert!(*r == sim, "simulate read back differs"),
        o => panic!("read back as {}", o.command()),
    }
    // Without traces (their keys are then left out of the JSON) for the check.
    s.trace_runs = 0;
    let c = check(
        &m,
        &SensorArray::cube(0.25).unwrap(),
        &s,
        LeakageModel::FiniteRecord,
        PSD_TOLERANCE,
        ADEV_TOLERANCE,
        &quiet,
    )
    .unwrap();
    match round_trip(&serde_json::to_string(&c).unwrap()) {
        Output::Check(r) => {
            assert!(c.simulation.traces.is_empty());
            assert!(*r == c, "check read back differs")
        }
        o => panic!("read back as {}", o.command()),
    }
}

#[test]
fn read_back_rejects_invalid_inputs_by_field() {
    let m = AccelerometerModel::white(1e-4).unwrap();
    let b = predict(
        &m,
        &SensorArray::cube(0.25).unwrap(),
        &Scenario::new(Record::new(1.0, 64.0).unwrap()),
    )
    .unwrap();
    let v = serde_json::to_value(&b).unwrap();
    let cases: [(&str, serde_json::Value, &str); 3] = [
        (
            "/inputs/array/sensors",
            serde_json::json!([]),
            "field inputs.array: invalid sensor: array",
        ),
        (
            "/inputs/model/terms/0/psd_at_1hz",
            serde_json::json!(-1.0),
            "field inputs.model.terms[0]: invalid psd_at_1hz",
        ),
        (
            "/inputs/model/asd_scale",
            serde_json::json!(0.0),
            "field inputs.model: invalid noise_scale",
        ),
    ];
    for (ptr, bad, needle) in cases {
        let mut w = v.clone();
        *w.pointer_mut(ptr).unwrap() = bad;
        let e = parse_output(&w.to_string(), "b.json")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("b.json: ") && e.contains(needle),
            "{ptr}: {e}"
        );
        assert_eq!(e.lines().count(), 1, "{e}");
    }
}

/// The top-level JSON keys that hold numeric series: arrays of numbers, or `{x, y, z}` objects
/// of them.
fn numeric_series(v: &serde_json::Value) -> std::collections::BTreeSet<String> {
    let numbers = |a: &serde_json::Value| {
        a.as_array()
            .is_some_and(|a| !a.is_empty() && a.iter().all(|x| x.is_number()))
    };
    v.as_object()
        .unwrap()
        .iter()
        .filter(|(_, x)| {
            numbers(x)
                || x.as_object().is_some_and(|o| {
                    o.len() == 3
                        && ["x", "y", "z"]
                            .iter()
                            .all(|k| o.get(*k).is_some_and(numbers))
                })
        })
        .map(|(k, _)| k.clone())
        .collect()
}

/// Every numeric series of the JSON is a CSV field or a field's grid (`extra` lists the
/// exceptions, with their reason at the call), and every field's values and abscissa are the
/// JSON's, exactly.
fn fields_match_json<R: gfins::output::export::Report>(r: &R, extra: &[&str]) {
    use gfins::output::export::Values;
    let v = serde_json::to_value(r).unwrap();
    let fields = r.fields();
    let mut covered: std::collections::BTreeSet<String> =
        extra.iter().map(|s| s.to_string()).collect();
    for f in &fields {
        covered.insert(f.name.to_string());
        covered.insert(f.grid.to_string());
        let grid: Vec<f64> = serde_json::from_value(v[f.grid].clone()).unwrap();
        assert_eq!(grid, f.x, "{}: abscissa {}", f.name, f.grid);
        match f.values {
            Values::One(x) => {
                let j: Vec<f64> = serde_json::from_value(v[f.name].clone()).unwrap();
                assert_eq!(j, x, "{}", f.name);
            }
            Values::PerAxis(a) => {
                let j: gfins::Axes<Vec<f64>> = serde_json::from_value(v[f.name].clone()).unwrap();
                assert_eq!(&j, a, "{}", f.name);
            }
            Values::Components(c) => {
                let j: Vec<gfins::propagation::AccelerometerComponent> =
                    serde_json::from_value(v[f.name].clone()).unwrap();
                assert_eq!(j, c, "{}", f.name);
                assert!(
                    !c.is_empty(),
                    "{}: a budget has at least one component",
                    f.name
                );
            }
        }
    }
    let series = numeric_series(&v);
    let missing: Vec<_> = series.difference(&covered).collect();
    assert!(
        missing.is_empty(),
        "JSON series without a CSV field: {missing:?}"
    );
    // The CSV has one row per point of every field.
    let points: usize = fields
        .iter()
        .map(|f| match f.values {
            Values::One(x) => x.len(),
            Values::PerAxis(a) => a.x.len() + a.y.len() + a.z.len(),
            Values::Components(c) => c.iter().map(|c| c.asd.len()).sum(),
        })
        .sum();
    let csv = gfins::output::export::render(r, gfins::output::Format::Csv).unwrap();
    let rows = r.rows().len();
    assert_eq!(csv.lines().count(), rows + 1, "CSV rows (with header)");
    // Every point of every field, and rows of their own only for the `extra` series.
    if extra.is_empty() {
        assert_eq!(rows, points);
    } else {
        assert!(rows >= points);
    }
}

#[test]
fn csv_fields_cover_every_json_series() {
    let lf = load_model("lf".as_ref()).unwrap();
    let motion = gfins::input::load_motion("models/motion-paper.toml".as_ref()).unwrap();
    let mut settings = Scenario::new(lf.record().unwrap());
    settings.motion = Some(motion);
    let b = predict(&lf, &SensorArray::cube(0.25).unwrap(), &settings).unwrap();
    fields_match_json(&b, &[]);
    fields_match_json(&b.banded(64), &[]);
    let m = AccelerometerModel::white(1e-4).unwrap();
    let mut s = SimulationSettings::new(Record::new(10.0, 64.0).unwrap());
    s.runs = 8;
    s.trace_runs = 1;
    let sim = simulate(&m, &SensorArray::cube(0.25).unwrap(), &s, &quiet).unwrap();
    // trace_time_s: the abscissa of the traces, which are per-run objects, not CSV series.
    fields_match_json(&sim, &["trace_time_s"]);
    let inputs = gfins::report::AdevInputs {
        file: "d.csv".into(),
        column: None,
        sample_rate_hz: 1.0,
        samples: 8,
    };
    let adev = gfins::report::AdevReport {
        tau_s: vec![1.0, 2.0],
        adev: vec![0.5, 0.25],
        confidence: 0.683,
        noise_alpha: vec![Some(0), Some(0)],
        noise_alpha_method: vec![
            Some(gfins::allan::confidence::NoiseIdMethod::Lag1),
            Some(gfins::allan::confidence::NoiseIdMethod::Slope),
        ],
        edf: vec![Some(10.0), None],
        adev_lo: vec![Some(0.4), None],
        adev_hi: vec![Some(0.7), None],
        inputs: inputs.clone(),
    };
    // The intervals are CSV rows where they exist (not fields: they may be null).
    fields_match_json(
        &adev,
        &[
            "adev_lo",
            "adev_hi",
            "edf",
            "noise_alpha",
            "noise_alpha_method",
        ],
    );
    let rows = gfins::output::export::Report::rows(&adev);
    assert_eq!(rows.iter().filter(|r| r.quantity == "adev_lo").count(), 1);
    let methods: Vec<&str> = rows
        .iter()
        .filter(|r| r.quantity == "noise_alpha")
        .map(|r| r.axis)
        .collect();
    assert_eq!(methods, ["lag1", "slope"], "the method in the axis column");
    let psd = gfins::report::PsdReport {
        frequency_hz: vec![0.0, 0.25, 0.5],
        psd: vec![4.0, 1.0, 0.25],
        asd: vec![2.0, 1.0, 0.5],
        segment_len: 4,
        inputs,
    };
    fields_match_json(&psd, &[]);
}

#[test]
fn kalibr_fit_recovers_closed_form_coefficients() {
    // Exact σ(τ) = √(N²/τ + K²τ/3) on a log grid: both coefficients to 1e-10; a pure white
    // or pure random-walk curve gives the other coefficient 0.
    let taus: Vec<f64> = (0..30).map(|i| 0.1 * 1.4f64.powi(i)).collect();
    let adev = |n: f64, k: f64| -> Vec<f64> {
        taus.iter()
            .map(|t| (n * n / t + k * k * t / 3.0).sqrt())
            .collect()
    };
    let (n, k, miss) =
        gfins::output::kalibr::fit_white_and_random_walk(&taus, &adev(2e-3, 5e-5)).unwrap();
    assert!((n / 2e-3 - 1.0).abs() < 1e-10 && (k / 5e-5 - 1.0).abs() < 1e-10 && miss < 1e-10);
    let (n, k, _) =
        gfins::output::kalibr::fit_white_and_random_walk(&taus, &adev(3e-4, 0.0)).unwrap();
    assert!((n / 3e-4 - 1.0).abs() < 1e-10 && k < 1e-12);
    assert!(gfins::output::kalibr::fit_white_and_random_walk(&taus[..1], &[1.0]).is_err());
}

/// On a deviation two terms cannot follow (flicker-like, ∝ τ^0.2 then flat), the least-squares
/// pair (the IEEE 952 fitter with the data's weights) is the minimum of its objective
/// `Σ (model/σ² − 1)²` over N², K² ≥ 0: every step of ±1 % in either makes it larger; two
/// points, which leave the fit no degree of freedom, are fitted exactly.
#[test]
fn kalibr_least_squares_is_the_minimum_of_the_relative_misfit() {
    let taus: Vec<f64> = (0..20).map(|i| 10f64.powf(i as f64 / 4.0)).collect();
    let adev: Vec<f64> = taus
        .iter()
        .map(|t| 1e-6 * t.powf(0.2).min(10.0) + 2e-7 / t.sqrt())
        .collect();
    let (n, k, _) = gfins::output::kalibr::fit_white_and_random_walk(&taus, &adev).unwrap();
    assert!(n > 0.0 && k > 0.0, "{n} {k}");
    let cost = |n2: f64, k2: f64| -> f64 {
        taus.iter()
            .zip(&adev)
            .map(|(t, s)| ((n2 / t + k2 * t / 3.0) / (s * s) - 1.0).powi(2))
            .sum()
    };
    let best = cost(n * n, k * k);
    for (dn, dk) in [(1.01, 1.0), (0.99, 1.0), (1.0, 1.01), (1.0, 0.99)] {
        assert!(cost(n * n * dn, k * k * dk) > best, "({dn}, {dk})");
    }
    let two = [1.0f64, 100.0];
    let exact: Vec<f64> = two
        .iter()
        .map(|t| (4e-6 / t + 9e-10 * t / 3.0).sqrt())
        .collect();
    let (n, k, miss) = gfins::output::kalibr::fit_white_and_random_walk(&two, &exact).unwrap();
    assert!((n / 2e-3 - 1.0).abs() < 1e-9 && (k / 3e-5 - 1.0).abs() < 1e-9 && miss < 1e-9);
}

#[test]
fn kalibr_export_of_a_white_tensor_array() {
    // White accelerometer noise G (ASD 1e-6) on tetra12 (tensor estimator, no leakage):
    // linear acceleration is white with PSD P_aa·G, so Kalibr's density is √(P_aa·G/2); the
    // angular rate integrates white angular acceleration of PSD P_ωω·G, Kalibr's gyroscope
    // random walk √(P_ωω·G/2). The band limit lowers the white deviation by 1.5 % at 10
    // samples, less beyond (measured): 1 % on the fitted density; the other two coefficients
    // must add less than 2 % to the variance over the fitted τ.
    let g: f64 = 1e-12;
    let m = AccelerometerModel::white(g.sqrt()).unwrap();
    let a = gfins::input::load_array("tetra12".as_ref()).unwrap();
    let b = predict(&m, &a, &Scenario::new(Record::new(10.0, 4000.0).unwrap())).unwrap();
    let p = b.inputs.gain_matrix;
    let text = gfins::output::export::render(&b, gfins::output::Format::Kalibr).unwrap();
    let value = |key: &str| -> f64 {
        text.lines()
            .find_map(|l| l.strip_prefix(&format!("{key}: ")))
            .and_then(|v| v.split_whitespace().next())
            .unwrap_or_else(|| panic!("no {key} in {text}"))
            .parse()
            .unwrap()
    };
    let na = (p[0][0].max(p[1][1]).max(p[2][2]) * g / 2.0).sqrt();
    let kg = (p[3][3].max(p[4][4]).max(p[5][5]) * g / 2.0).sqrt();
    let (n, k) = (
        value("accelerometer_noise_density"),
        value("gyroscope_random_walk"),
    );
    assert!((n / na - 1.0).abs() < 0.01, "{n} vs {na}");
    assert!((k / kg - 1.0).abs() < 0.01, "{k} vs {kg}");
    // A random walk K adds K²τ/3 against N²/τ: at the longest τ (T/4 = 1000 s), below 2 %
    // when K < √0.06·N/τ.
    assert!(value("accelerometer_random_walk") < 0.06f64.sqrt() * na / 1000.0);
    // A white rate density N_g adds N_g²/τ against K²τ/3: at 10 samples (1 s), below 2 % when
    // N_g < √(0.02/3)·K·τ.
    assert!(value("gyroscope_noise_density") < (0.02f64 / 3.0).sqrt() * kg);
    assert_eq!(value("update_rate"), 10.0);
}
