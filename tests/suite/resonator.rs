//! Resonator noise (`kind = "resonator"`): thermal and read-out closed forms, the model-file
//! contract, per-component budgets and the bundled physical models.

use std::f64::consts::PI;

use gfins::input::model_file::{load_model, parse_model};
use gfins::psd::resonator::{BOLTZMANN_J_K, READOUT, READOUT_EXCESS, THERMAL};
use gfins::psd::{Damping, Readout, Resonator};
use gfins::{predict, Psd, Record, Scenario, SensorArray};
use realfft::num_complex::Complex64;

use crate::util::assert_rel;

fn viscous(q: f64) -> Resonator {
    Resonator {
        mass_kg: 2.6e-3,
        resonance_hz: 4.715,
        damping: Damping::Viscous { quality_factor: q },
        temperature_k: 293.15,
        readout_displacement_asd_m: 1e-12,
        readout_corner_hz: None,
    }
}

fn structural(phi: f64) -> Resonator {
    Resonator {
        damping: Damping::Structural { loss_angle: phi },
        ..viscous(1.0)
    }
}

/// Thermal noise of both damping kinds against 4kTω₀/(mQ) and 4kTω₀²φ/(mω), evaluated here
/// from the constants, at frequencies below, at and above resonance.
#[test]
fn thermal_closed_forms() {
    let kt4 = 4.0 * 1.380_649e-23 * 293.15;
    let w0 = 2.0 * PI * 4.715;
    let (q, phi) = (4.76e5, 3.3e-6);
    let v = viscous(q).thermal().unwrap();
    let s = structural(phi).thermal().unwrap();
    for f in [1e-4, 0.1, 1.0, 4.715, 30.0, 1e4] {
        assert_rel(
            concat!("resonator.rs:", line!()),
            v.psd(f),
            kt4 * w0 / (2.6e-3 * q),
            1e-9,
        );
        assert_rel(
            concat!("resonator.rs:", line!()),
            s.psd(f),
            kt4 * w0 * w0 * phi / (2.6e-3 * 2.0 * PI * f),
            1e-9,
        );
    }
    assert_eq!(v.exponent(), 0.0);
    assert_eq!(s.exponent(), -1.0);
}

/// At resonance the two forms agree when φ = 1/Q (and only there: the structural one is ∝ 1/f).
#[test]
fn viscous_equals_structural_at_resonance_when_phi_is_one_over_q() {
    for q in [10.0, 4.76e5, 1e9] {
        let v = viscous(q).thermal().unwrap();
        let s = structural(1.0 / q).thermal().unwrap();
        assert_rel(
            concat!("resonator.rs:", line!()),
            s.psd(4.715),
            v.psd(4.715),
            1e-12,
        );
        assert_rel(
            concat!("resonator.rs:", line!()),
            s.psd(0.4715),
            10.0 * v.psd(0.4715),
            1e-12,
        );
    }
}

/// The read-out term is S_x·|χ|⁻², with χ⁻¹ = ω₀² − ω² + iωω₀/Q or ω₀²(1 + iφ) − ω²,
/// evaluated here in complex arithmetic, to 1e-9; its limits are x_n²ω₀⁴ well below resonance
/// and x_n²ω⁴ well above.
#[test]
fn readout_through_the_susceptibility() {
    let (f0, xn2) = (10_000.0, 4e-32);
    let w0 = 2.0 * PI * f0;
    for (damping, inv_chi) in [
        (
            Damping::Viscous {
                quality_factor: 50.0,
            },
            Box::new(move |w: f64| Complex64::new(w0 * w0 - w * w, w * w0 / 50.0))
                as Box<dyn Fn(f64) -> Complex64>,
        ),
        (
            Damping::Structural { loss_angle: 0.02 },
            Box::new(move |w: f64| Complex64::new(w0 * w0 - w * w, w0 * w0 * 0.02)),
        ),
    ] {
        let r = Readout::new(xn2, 0.0, f0, damping).unwrap();
        for f in [1e-3, 1.0, 3e3, 9.9e3, 1e4, 1.01e4, 5e4, 1e6] {
            let w = 2.0 * PI * f;
            assert_rel(
                concat!("resonator.rs:", line!()),
                r.psd(f),
                xn2 * inv_chi(w).norm_sqr(),
                1e-9,
            );
        }
        // Flat limit: relative correction O((f/f0)²) = 1e-10 at f = 1e-5 f0 (plus φ² for
        // structural damping, which is part of the exact level).
        let flat = match damping {
            Damping::Viscous { .. } => xn2 * w0.powi(4),
            Damping::Structural { loss_angle } => xn2 * w0.powi(4) * (1.0 + loss_angle.powi(2)),
        };
        assert_rel(
            concat!("resonator.rs:", line!()),
            r.psd(1e-5 * f0),
            flat,
            1e-9,
        );
        // ω⁴ rise: relative correction O((f0/f)²) = 2e-8 at f = 1e4 f0.
        let w = 2.0 * PI * 1e4 * f0;
        assert_rel(
            concat!("resonator.rs:", line!()),
            r.psd(1e4 * f0),
            xn2 * w.powi(4),
            1e-7,
        );
        assert_rel(
            concat!("resonator.rs:", line!()),
            r.psd(2e4 * f0) / r.psd(1e4 * f0),
            16.0,
            1e-7,
        );
    }
    // The 1/f excess: S_x = x_n²·f_c/f.
    let e = Readout::new(
        xn2 * 0.1,
        -1.0,
        f0,
        Damping::Viscous {
            quality_factor: 50.0,
        },
    )
    .unwrap();
    let r = Readout::new(
        xn2,
        0.0,
        f0,
        Damping::Viscous {
            quality_factor: 50.0,
        },
    )
    .unwrap();
    for f in [1e-3, 0.1, 7.0] {
        assert_rel(
            concat!("resonator.rs:", line!()),
            e.psd(f),
            r.psd(f) * 0.1 / f,
            1e-12,
        );
    }
}

/// A `resonator` term expands into its labelled components; the file's read-out corner adds
/// the excess; the parameters are checked with one-line errors naming the field.
#[test]
fn model_file_contract() {
    let head = "name = \"r\"\nprovenance = \"p\"\n[[term]]\nkind = \"resonator\"\n";
    let body = "mass_kg = 2.6e-3\nresonance_hz = 4.715\ntemperature_k = 293.15\n\
                readout_displacement_asd_m = 1e-12\n";
    let m = parse_model(
        &format!("{head}{body}loss_angle = 2.1e-6\nreadout_corner_hz = 0.05\n"),
        "r.toml",
        None,
    )
    .unwrap();
    let names: Vec<String> = m.terms().iter().map(|t| t.component()).collect();
    assert_eq!(names, [THERMAL, READOUT, READOUT_EXCESS]);
    let record = Record::new(1.0, 10_000.0).unwrap();
    let band = m.band_limited(&record).unwrap();
    let r = Resonator {
        readout_corner_hz: Some(0.05),
        ..structural(2.1e-6)
    };
    for f in [1e-3, 0.05, 0.3] {
        assert_rel(
            concat!("resonator.rs:", line!()),
            band.psd(f),
            r.psd(f).unwrap(),
            1e-12,
        );
        let w0 = 2.0 * PI * 4.715;
        let w = 2.0 * PI * f;
        let chi2 = (w0 * w0 - w * w).powi(2) + (w0 * w0 * 2.1e-6).powi(2);
        assert_rel(
            concat!("resonator.rs:", line!()),
            band.component_psd(READOUT_EXCESS, f),
            1e-24 * 0.05 / f * chi2,
            1e-12,
        );
    }
    // The 1/f excess and the structural thermal term are not integrable at 0 (lowest 1/T);
    // the white read-out is.
    for t in &band.terms {
        let lo = if t.component == READOUT { 0.0 } else { 1e-4 };
        assert_eq!(t.lo_hz, lo, "{}", t.component);
    }
    let cases = [
        ("", "needs quality_factor (viscous damping) or loss_angle"),
        (
            "quality_factor = 10.0\nloss_angle = 0.1\n",
            "both quality_factor and loss_angle",
        ),
        (
            "quality_factor = -1.0\n",
            "quality_factor: must be finite and > 0",
        ),
        ("loss_angle = 0.0\n", "loss_angle: must be finite and > 0"),
        (
            "quality_factor = 10.0\nreadout_corner_hz = -2.0\n",
            "readout_corner_hz",
        ),
        (
            "quality_factor = 10.0\nspring = 1.0\n",
            "unknown field `spring`",
        ),
    ];
    for (extra, needle) in cases {
        let e = parse_model(&format!("{head}{body}{extra}"), "r.toml", None)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("r.toml:") && e.contains(needle),
            "{extra}: {e}"
        );
        assert_eq!(e.lines().count(), 1, "{e}");
    }
    let e = parse_model(
        &format!(
            "{head}{}quality_factor = 10.0\n",
            body.replace("2.6e-3", "0.0")
        ),
        "r.toml",
        None,
    );
    let e = match e {
        Ok(_) => panic!("a zero mass must be refused"),
        Err(e) => e.to_string(),
    };
    assert!(
        e.contains("r.toml:3: term 1") && e.contains("mass_kg"),
        "{e}"
    );
}

/// The budget reports each component on the grid; their PSDs sum to the accelerometer's.
#[test]
fn budget_reports_components() {
    let m = load_model("lf-resonator".as_ref()).unwrap();
    let settings = Scenario::new(Record::new(1.0, 2000.0).unwrap());
    let b = predict(&m, &SensorArray::cube(0.25).unwrap(), &settings).unwrap();
    let names: Vec<&str> = b
        .accelerometer_components
        .iter()
        .map(|c| c.name.as_str())
        .collect();
    assert_eq!(names, [THERMAL, READOUT]);
    // The components' PSDs sum to the accelerometer's, to rounding (1e-12).
    let sums_to_total = |b: &gfins::NoiseBudget| {
        for i in 0..b.frequency_hz.len() {
            let sum: f64 = b
                .accelerometer_components
                .iter()
                .map(|c| c.asd[i].powi(2))
                .sum();
            assert_rel("components", sum, b.accelerometer_asd[i].powi(2), 1e-12);
        }
    };
    sums_to_total(&b);
    for (i, f) in b.frequency_hz.iter().enumerate() {
        // Thermal: structural, 4kTω₀²φ/(mω).
        let w0 = 2.0 * PI * 4.715;
        let th = 4.0 * BOLTZMANN_J_K * 293.15 * w0 * w0 * 2.10e-6 / (2.6e-3 * 2.0 * PI * f);
        assert_rel(
            concat!("resonator.rs:", line!()),
            b.accelerometer_components[0].asd[i].powi(2),
            th,
            1e-9,
        );
    }
    // Banded budgets average each component's PSD like the others.
    let banded = b.clone().banded(16);
    assert_eq!(banded.accelerometer_components.len(), 2);
    sums_to_total(&banded);
    // A single-term model has one component: itself.
    let lf = load_model("lf-power-law".as_ref()).unwrap();
    let b = predict(&lf, &SensorArray::cube(0.25).unwrap(), &settings).unwrap();
    assert_eq!(b.accelerometer_components.len(), 1);
    assert_eq!(b.accelerometer_components[0].name, "power law f^-2");
    assert_eq!(b.accelerometer_components[0].asd, b.accelerometer_asd);
}

/// The bundled physical models land where their publications say: LF thermal 4.3e-11 at 1 Hz
/// (the paper's "5e-11/√f", rounded), HF read-out floor x_n·ω₀² = 7.9e-7 m/s²/√Hz.
#[test]
fn bundled_physical_models() {
    let lf = load_model("lf-resonator".as_ref()).unwrap();
    let th = lf.terms()[0].clone();
    assert_eq!(th.component(), THERMAL);
    let record = Record::new(1.0, 10_000.0).unwrap();
    let band = lf.band_limited(&record).unwrap();
    let thermal_1hz = band.component_psd(THERMAL, 0.5).sqrt() * 0.5f64.sqrt();
    assert!((4.0e-11..5.0e-11).contains(&thermal_1hz), "{thermal_1hz}");
    let hf = load_model("hf-resonator".as_ref()).unwrap();
    let band = hf
        .band_limited(&Record::new(100.0, 500.0).unwrap())
        .unwrap();
    let w0 = 2.0 * PI * 1e4;
    assert_rel(
        concat!("resonator.rs:", line!()),
        band.component_psd(READOUT, 1e-2).sqrt(),
        2e-16 * w0 * w0,
        1e-9,
    );
    assert!((7e-7..1e-6).contains(&(2e-16 * w0 * w0)));
}

/// The engine integrates a read-out term (no closed form) by quadrature: well below resonance
/// it is white to O((f/f₀)²) = 2.5e-5 at fs/2, so its Allan deviations equal those of a white
/// power law of the same level to that order.
#[test]
fn readout_term_integrates_like_the_white_noise_it_approximates() {
    let hf = load_model("hf-resonator".as_ref()).unwrap();
    let record = Record::new(100.0, 500.0).unwrap();
    let settings = Scenario::new(record);
    let band = hf.band_limited(&record).unwrap();
    let white = gfins::AccelerometerModel::white(band.psd(1e-3).sqrt()).unwrap();
    let cube = SensorArray::cube(0.25).unwrap();
    let a = predict(&hf, &cube, &settings).unwrap();
    let b = predict(&white, &cube, &settings).unwrap();
    for (x, y) in a
        .linear_acceleration_adev
        .x
        .iter()
        .zip(&b.linear_acceleration_adev.x)
    {
        assert_rel(concat!("resonator.rs:", line!()), *x, *y, 1e-4);
    }
    for (x, y) in a
        .angular_velocity_adev
        .x
        .iter()
        .zip(&b.angular_velocity_adev.x)
    {
        assert_rel(concat!("resonator.rs:", line!()), *x, *y, 1e-4);
    }
}
