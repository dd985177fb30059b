//! Typed outputs: every result serialises to JSON and reads back, through the validating
//! constructors, to a value equal to the original (bit for bit: serde_json's
//! `float_roundtrip`), and the CSV export carries every series the JSON does.

use gfins::check::{check, ADEV_TOLERANCE, PSD_TOLERANCE};
use gfins::io::{load_model, parse_model, parse_output, Output};
use gfins::motion::Motion;
use gfins::psd::{Extrapolation, MeasuredSpectrum, Shape, Term};
use gfins::simulate::{simulate, SimulationSettings};
use gfins::{predict, AccelerometerModel, LeakageModel, Record, SensorArray, Settings};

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
    let motion: Motion = gfins::io::load_motion("models/motion-paper.toml".as_ref()).unwrap();
    let mut settings = Settings::new(lf.record().unwrap());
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
        &Settings::new(m.record().unwrap()),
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
        Output::Check(r) => assert!(*r == c, "check read back differs"),
        o => panic!("read back as {}", o.command()),
    }
}

#[test]
fn read_back_rejects_invalid_inputs_by_field() {
    let m = AccelerometerModel::white(1e-4).unwrap();
    let b = predict(
        &m,
        &SensorArray::cube(0.25).unwrap(),
        &Settings::new(Record::new(1.0, 64.0).unwrap()),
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
