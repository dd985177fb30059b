//! The propagation engine: gains on spectra, thermal-limit values, finite-record variance and
//! leakage, scaling laws, calibration of the bundled models, input checks.

use std::f64::consts::{LN_2, PI};

use gfins::allan::adev_from_psd;
use gfins::geometry::SensorArray;
use gfins::input::load_model;
use gfins::{predict, AccelerometerModel, Error, LeakageModel, NoiseBudget, Record, Scenario};

use crate::util::{assert_rel, rel};

fn run(model: &AccelerometerModel, l: f64, fs: f64, t: f64, leak: LeakageModel) -> NoiseBudget {
    let mut s = Scenario::new(Record::new(fs, t).unwrap());
    s.leakage = leak;
    predict(model, &SensorArray::cube(l).unwrap(), &s).unwrap()
}

#[test]
fn spectra_follow_the_estimator_gains() {
    let lf = load_model("lf".as_ref()).unwrap();
    let b = run(&lf, 0.25, 1.0, 2000.0, LeakageModel::FiniteRecord);
    for (i, &f) in b.frequency_hz.iter().enumerate() {
        let gn = b.accelerometer_asd[i].powi(2);
        // Exact gains: 1/(2ℓ²) = 8 (angular) and 1/2 (linear direct) at ℓ = 0.25 m, on the
        // same expected periodogram of the model (angular/linear = 16 exactly).
        let direct = b.linear_acceleration_direct_asd.y[i].powi(2);
        assert!(rel(b.angular_acceleration_asd.x[i].powi(2), 16.0 * direct) < 1e-12);
        // The window's kernel moves a red model's bins by G''/(6T²) = α(α+1)/(6k²) for a
        // power law f^−α (the kernel's second moment is 1/3 bin²): at most that of the
        // f^−2.03 excess alone once the bin is clear of the 1/T edge (1.03/k², 1e-4 at k = 101).
        let k = (i + 1) as f64;
        if k >= 20.0 {
            let bound = 1.05 * 2.03 * 3.03 / (6.0 * k * k);
            assert!(rel(direct, 0.5 * gn) < bound, "bin {k}");
        }
        // Eq. 11: Ω = ∫Ω̇ → divide the model's angular PSD by (2πf)² (no leakage for the
        // cube's angular rows).
        let w = (8.0 * gn).sqrt() / (2.0 * PI * f);
        assert!(rel(b.angular_velocity_asd.z[i], w) < 1e-12);
        // Total = direct + leakage in PSD.
        let tot = b.linear_acceleration_direct_asd.x[i].powi(2)
            + b.linear_acceleration_leakage_asd.x[i].powi(2);
        assert!(rel(b.linear_acceleration_asd.x[i].powi(2), tot) < 1e-12);
    }
    assert_rel("grid spacing 1/T", b.frequency_hz[0], 1.0 / 2000.0, 1e-12);
    assert_eq!(b.frequency_hz.len(), 1000);
}

#[test]
fn thermal_limit_flat_allan_deviation() {
    // ASD 5e-11/√f: one sensor σ = √(2 ln2)·5e-11 = 5.887e-11 m/s² (paper: ≈5.9e-11); the
    // cube's linear rows average four sensors with gain 1/2: 4.163e-11 (≈4.2e-11). With fs =
    // 100 Hz and T = 1e4 s the band [1/T, fs/2] cuts < 4e-4 of the variance at 1 ≤ τ ≤ 100 s;
    // tolerance 1e-3.
    let m = load_model("lf-thermal".as_ref()).unwrap();
    let single = (2.0 * LN_2).sqrt() * 5e-11;
    let band = m.band_limited(&Record::new(100.0, 1e4).unwrap()).unwrap();
    let d = adev_from_psd(
        &|f| gfins::Psd::psd(&band, f),
        1e-4,
        50.0,
        &[1.0, 10.0, 100.0],
    )
    .unwrap();
    for v in d {
        assert_rel("single-sensor thermal ADEV", v, single, 1e-3);
    }
    let mut s = Scenario::new(Record::new(100.0, 1e4).unwrap());
    s.tau_s = Some(vec![1.0, 10.0, 100.0]);
    let b = predict(&m, &SensorArray::cube(0.25).unwrap(), &s).unwrap();
    for a in 0..3 {
        for v in b.linear_acceleration_adev.get(a) {
            assert_rel("linear thermal ADEV", *v, single / 2f64.sqrt(), 1e-3);
        }
    }
    // "the leakage from angular velocity to linear acceleration is non-existent" (Sec. 5).
    assert!(b.leakage_crossover_hz.x.is_none());
}

#[test]
fn finite_record_variance_of_integrated_white_noise() {
    // White G₀ integrated from zero: Var Ω(t) = C·G₀t/2, record average C·G₀T/4. The engine
    // band-limits at fs/2, removing C·G₀/(π² fs) (relative 4/(π² fs T) = 4e-4 here); the
    // remaining sinc tail is O((fs T)⁻²). Tolerance 1e-5 around the band-limited value.
    let g0: f64 = 1e-4;
    let m = AccelerometerModel::white(g0.sqrt()).unwrap();
    let (fs, t) = (1.0, 1024.0);
    let b = run(&m, 0.25, fs, t, LeakageModel::FiniteRecord);
    let c = 8.0;
    let expected = c * (g0 * t / 4.0 - g0 / (PI * PI * fs));
    assert_rel(
        "record-mean variance",
        b.angular_velocity_record_rms.x.powi(2),
        expected,
        1e-5,
    );
}

#[test]
fn finite_record_leakage_asymptote_and_stationary_underestimate() {
    // Far above 1/T the leakage is dominated by the slowly varying angular-velocity error:
    // G_L(f) → 2·gain·V̄·g(f) with gain = 2tr(MCMC) = 1/(4ℓ²), V̄ = G₀T/4 (unit gain) and
    // g = G₀/(2πf)². The next term is the convolution of the parts near f/2, relative size
    // ~ 1/(π² f T)·ln(fT): ≈ 2e-3 at fT ≈ 400; tolerance 1 %.
    let g0: f64 = 1e-4;
    let l = 0.25;
    let m = AccelerometerModel::white(g0.sqrt()).unwrap();
    let (fs, t) = (1.0, 1024.0);
    let fin = run(&m, l, fs, t, LeakageModel::FiniteRecord);
    let v_bar = g0 * t / 4.0 - g0 / (PI * PI * fs);
    for k in [400usize, 450, 500] {
        let f = fin.frequency_hz[k - 1];
        let asym = 2.0 / (4.0 * l * l) * v_bar * g0 / (2.0 * PI * f).powi(2);
        assert_rel(
            &format!("leakage asymptote f={f}"),
            fin.linear_acceleration_leakage_asd.x[k - 1].powi(2),
            asym,
            1e-2,
        );
    }
    // The stationary convolution with a hard 1/T cut misses most of it (docs/theory.md, finite record:
    // "about an order of magnitude near f = 5/T").
    let sta = run(&m, l, fs, t, LeakageModel::Stationary);
    let i = 4; // f = 5/T
    let ratio = (fin.linear_acceleration_leakage_asd.x[i]
        / sta.linear_acceleration_leakage_asd.x[i])
        .powi(2);
    assert!(
        ratio > 5.0 && ratio < 30.0,
        "finite/stationary at 5/T = {ratio}"
    );
    // The leakage dominates this case below ~20/T (the simulator issue's strong-leakage case).
    let cross = fin.leakage_crossover_hz.x.unwrap();
    assert!(cross > 20.0 / t, "crossover {cross} Hz");
}

#[test]
fn leakage_scales_with_noise_squared_over_size() {
    // Leakage PSD ∝ G_n² · gain; gain ∝ 1/ℓ² for the cube. Exact scaling: 1e-9.
    let m = AccelerometerModel::white(1e-3).unwrap();
    let a = run(&m, 0.25, 2.0, 500.0, LeakageModel::FiniteRecord);
    let b = run(
        &m.clone().scaled(3.0).unwrap(),
        0.5,
        2.0,
        500.0,
        LeakageModel::FiniteRecord,
    );
    for i in [0usize, 10, 100, 499] {
        let r = (b.linear_acceleration_leakage_asd.z[i] / a.linear_acceleration_leakage_asd.z[i])
            .powi(2);
        assert_rel("leakage scaling", r, 81.0 / 4.0, 1e-9);
    }
}

#[test]
fn duplicated_array_halves_direct_noise_and_quarters_leakage() {
    // Two cubes' worth of sensors at the same places: E splits each weight in two, so P and C
    // halve while M_k stays; the Isserlis gain 2tr(MCMC) falls by 4.
    let cube = SensorArray::cube(0.25).unwrap();
    let mut s = cube.sensors().to_vec();
    s.extend(cube.sensors().iter().copied());
    let twelve = SensorArray::new("twelve", s).unwrap();
    let m = AccelerometerModel::white(1e-3).unwrap();
    let settings = Scenario::new(Record::new(1.0, 1000.0).unwrap());
    let a = predict(&m, &cube, &settings).unwrap();
    let b = predict(&m, &twelve, &settings).unwrap();
    for i in [0usize, 50, 499] {
        let rd =
            (b.linear_acceleration_direct_asd.x[i] / a.linear_acceleration_direct_asd.x[i]).powi(2);
        assert_rel("direct", rd, 0.5, 1e-9);
        let rl = (b.linear_acceleration_leakage_asd.x[i] / a.linear_acceleration_leakage_asd.x[i])
            .powi(2);
        assert_rel("leakage", rl, 0.25, 1e-9);
    }
}

#[test]
fn bundled_models_meet_the_papers_reported_values() {
    // The paper's reported values (Sections 3–4; the project's design notes tabulate them) (paper's records, ℓ = 0.25 m): linear ADEV(1 s) ~1e-5 (HF) / ~1e-7 (LF),
    // angular-velocity ADEV(1 s) ~5e-4 / ~1e-5. The paper's values are read off log plots
    // ("~"): ±30 % bounds.
    for (name, lin, ang) in [("hf", 1e-5, 5e-4), ("lf", 1e-7, 1e-5)] {
        let m = load_model(name.as_ref()).unwrap();
        let mut s = Scenario::new(m.record().unwrap());
        s.tau_s = Some(vec![1.0]);
        let b = predict(&m, &SensorArray::cube(0.25).unwrap(), &s).unwrap();
        let (l1, w1) = (
            b.linear_acceleration_adev.x[0],
            b.angular_velocity_adev.x[0],
        );
        assert!(rel(l1, lin) < 0.3, "{name}: linear ADEV(1 s) = {l1:e}");
        assert!(
            rel(w1, ang) < 0.3,
            "{name}: angular velocity ADEV(1 s) = {w1:e}"
        );
    }
}

#[test]
fn red_models_depend_on_record_length_not_grid() {
    // The LF angular-velocity ADEV depends on T through the 1/T lowest frequency
    // (σ² ≈ 4hτ²T for G_n = h/f²), and nowhere on anything else. The single power law h/f²
    // (the LF model before its recalibration) has the closed form.
    let lf = load_model("lf-power-law".as_ref()).unwrap();
    let mut s = Scenario::new(Record::new(1.0, 10_000.0).unwrap());
    s.tau_s = Some(vec![1.0]);
    let a = predict(&lf, &SensorArray::cube(0.25).unwrap(), &s).unwrap();
    s.record = Record::new(1.0, 40_000.0).unwrap();
    let b = predict(&lf, &SensorArray::cube(0.25).unwrap(), &s).unwrap();
    let r = b.angular_velocity_adev.x[0] / a.angular_velocity_adev.x[0];
    assert!(rel(r, 2.0) < 0.02, "√(T ratio) expected, got {r}");
    let h = 5e-8f64.powi(2);
    // Small-f form of the kernel: σ² = 2·(8h/4π²)·π²τ²/f_lo = 4hτ²T, to O(f_lo·τ) = 1e-4.
    let approx = (4.0 * h * 10_000.0).sqrt();
    assert!(rel(a.angular_velocity_adev.x[0], approx) < 1e-3);
}

#[test]
fn bad_settings_are_errors() {
    let m = AccelerometerModel::white(1e-3).unwrap();
    let cube = SensorArray::cube(0.25).unwrap();
    let mut s = Scenario::new(Record::new(1.0, 100.0).unwrap());
    s.tau_s = Some(vec![60.0]);
    let e = predict(&m, &cube, &s).unwrap_err();
    assert!(e.to_string().contains("tau_s"), "{e}");
    s.tau_s = Some(vec![0.5]);
    assert!(predict(&m, &cube, &s).is_err());
    s.tau_s = Some(vec![]);
    assert!(predict(&m, &cube, &s).is_err());
    let big = Scenario::new(Record::new(1e4, 1e4).unwrap());
    let e = predict(&m, &cube, &big).unwrap_err();
    assert!(matches!(e, Error::TooLarge { .. }), "{e}");
    assert!(Record::new(0.0, 10.0).is_err());
    assert!(Record::new(-1.0, 10.0).is_err());
    assert!(Record::new(f64::NAN, 10.0).is_err());
    assert!(Record::new(1.0, 1.5).is_err(), "T < 2/fs");
    assert!(Record::new(1.0, 2.0).is_ok());
}

#[test]
fn overflowing_models_are_errors_not_silent_zeros() {
    // The leakage squares the angular-velocity PSD: 1e300 (m/s²)²/Hz overflows f64.
    let m = AccelerometerModel::white(1e150).unwrap();
    let e = predict(
        &m,
        &SensorArray::cube(0.25).unwrap(),
        &Scenario::new(Record::new(10.0, 100.0).unwrap()),
    )
    .unwrap_err();
    assert!(e.to_string().contains("overflow"), "{e}");
}

#[test]
fn position_and_orientation_bounds_closed_forms() {
    // White one-sided G₀ on the accelerometers: the cube's linear error has G₀/2, so
    // Var p(t) = (G₀/2)·t³/6; orientation has G₀/(2ℓ²)·t³/6. The engine band-limits at fs/2,
    // which removes a relative ≈ 3/(2π²·fs·t)·… of the t³ law's variance (the kernel's
    // high-frequency tail ∝ t²/ω²): < 0.5 % for fs·t ≥ 100, so 1 % bounds there.
    let g0: f64 = 1e-8;
    let m = AccelerometerModel::white(g0.sqrt()).unwrap();
    let b = run(&m, 0.25, 100.0, 100.0, LeakageModel::FiniteRecord);
    for (i, &t) in b.time_s.iter().enumerate() {
        if t < 1.0 {
            continue;
        }
        let sp = (0.5 * g0 * t.powi(3) / 6.0).sqrt();
        let so = (g0 / (2.0 * 0.0625) * t.powi(3) / 6.0).sqrt();
        assert_rel(
            &format!("position t={t}"),
            b.position_error_p95_m.x[i],
            1.959_964 * sp,
            1e-2,
        );
        assert_rel(
            &format!("orientation t={t}"),
            b.orientation_error_p95_rad.z[i],
            1.959_964 * so,
            1e-2,
        );
    }
    // 1/f² accelerometer noise cut at 1/T acts as a slowly varying bias for t ≪ T:
    // Var p(t) → (P·h/f_lo)·t⁴/4 (P = 1/2, f_lo = 1/T), corrections O(t/T): 3 % at t ≤ T/100
    // (the single power law h/f², models/lf-power-law.toml).
    let lf = load_model("lf-power-law".as_ref()).unwrap();
    let b = run(&lf, 0.25, 1.0, 10_000.0, LeakageModel::FiniteRecord);
    let h = 5e-8f64.powi(2);
    for (i, &t) in b.time_s.iter().enumerate() {
        if !(10.0..=100.0).contains(&t) {
            continue;
        }
        let sp = (0.5 * h * 10_000.0 * t.powi(4) / 4.0).sqrt();
        assert_rel(
            &format!("red position t={t}"),
            b.position_error_p95_m.y[i],
            1.959_964 * sp,
            3e-2,
        );
    }
    // Crossing times are where the bound reaches the level.
    let t1 = b.position_error_p95_reaches_1m_s.x.unwrap();
    let i = b.time_s.iter().position(|&t| t >= t1).unwrap();
    assert!(b.position_error_p95_m.x[i] >= 1.0 && b.position_error_p95_m.x[i - 1] < 1.0);
}

/// Largest relative difference per field between two budgets' spectra, Allan deviations and
/// bounds.
fn budget_difference(a: &NoiseBudget, b: &NoiseBudget) -> Vec<(&'static str, f64)> {
    let mut worst: Vec<(&'static str, f64)> = Vec::new();
    let mut cmp = |name: &'static str, x: &[f64], y: &[f64]| {
        assert_eq!(x.len(), y.len(), "{name}");
        let mut w = 0.0f64;
        for (u, v) in x.iter().zip(y) {
            if u != v {
                w = w.max((u - v).abs() / u.abs().max(v.abs()));
            }
        }
        worst.push((name, w));
    };
    for i in 0..3 {
        cmp(
            "linear ASD",
            a.linear_acceleration_asd.get(i),
            b.linear_acceleration_asd.get(i),
        );
        cmp(
            "angular velocity ASD",
            a.angular_velocity_asd.get(i),
            b.angular_velocity_asd.get(i),
        );
        cmp(
            "leakage ASD",
            a.linear_acceleration_leakage_asd.get(i),
            b.linear_acceleration_leakage_asd.get(i),
        );
        cmp(
            "linear ADEV",
            a.linear_acceleration_adev.get(i),
            b.linear_acceleration_adev.get(i),
        );
        cmp(
            "angular velocity ADEV",
            a.angular_velocity_adev.get(i),
            b.angular_velocity_adev.get(i),
        );
        cmp(
            "angular acceleration ADEV",
            a.angular_acceleration_adev.get(i),
            b.angular_acceleration_adev.get(i),
        );
        cmp(
            "position bound",
            a.position_error_p95_m.get(i),
            b.position_error_p95_m.get(i),
        );
        cmp(
            "orientation bound",
            a.orientation_error_p95_rad.get(i),
            b.orientation_error_p95_rad.get(i),
        );
        cmp(
            "record rms",
            &[*a.angular_velocity_record_rms.get(i)],
            &[*b.angular_velocity_record_rms.get(i)],
        );
        if let (Some(x), Some(y)) = (
            &a.linear_acceleration_motion_asd,
            &b.linear_acceleration_motion_asd,
        ) {
            cmp("motion ASD", x.get(i), y.get(i));
        }
    }
    cmp(
        "accelerometer ASD",
        &a.accelerometer_asd,
        &b.accelerometer_asd,
    );
    worst
}

/// A prepared engine gives, for every array and noise scale, what a fresh `predict` gives:
/// the array-independent stages are computed once for the unit spectrum, so a noise scale k
/// rescales them exactly (direct ×k², leakage ×k⁴, motion ×k²). The two paths differ by a
/// few roundings (the prepared one multiplies by k² where the fresh one divides by a
/// k²-larger scale): tolerance 1e-12, except 1e-10 for the spectra built on the exact
/// finite-record periodograms (leakage, motion and the linear total), which are differences of
/// FFT products of similar size (windowed.rs, motion.rs) that amplify those roundings
/// (measured: 5.6e-12 leakage, 1.1e-11 motion, at k = 0.3). Covered: cube sizes, a skewed 9-sensor array whose angular rows carry
/// quadratic terms, and the paper's motion.
#[test]
fn prepared_engine_equals_predict_for_new_arrays_and_noise_scales() {
    use gfins::Predictor;
    let lf = load_model("lf".as_ref()).unwrap();
    let mut settings = Scenario::new(Record::new(1.0, 2000.0).unwrap());
    settings.motion = Some(gfins::input::load_motion("models/motion-paper.toml".as_ref()).unwrap());
    let predictor = Predictor::new(&lf, &settings).unwrap();
    let skewed = crate::util::skew9();
    assert!(skewed.estimator().unwrap().has_quadratic(3));
    let arrays = [
        SensorArray::cube(0.1).unwrap(),
        SensorArray::cube(0.7).unwrap(),
        skewed,
    ];
    for array in &arrays {
        for k in [1.0, 0.3, 4.0] {
            let prepared = predictor.budget_scaled(array, k).unwrap();
            let fresh = predict(&lf.clone().scaled(k).unwrap(), array, &settings).unwrap();
            for (field, d) in budget_difference(&prepared, &fresh) {
                let tol = match field {
                    "motion ASD" | "leakage ASD" | "linear ASD" => 1e-10,
                    _ => 1e-12,
                };
                assert!(d <= tol, "{} k={k}: {field} {d:e}", array.name());
            }
            assert_eq!(prepared.inputs.model, fresh.inputs.model);
            assert!(prepared.linear_acceleration_motion_asd.is_some());
        }
    }
    assert!(matches!(
        predictor.budget_scaled(&arrays[0], f64::NAN),
        Err(Error::InvalidParameter { .. })
    ));
}

#[test]
fn leakage_onset_of_the_white_cube_is_the_closed_form() {
    // White G₀ on the cube: the angular-velocity error integrated from zero has variance
    // v(t) = G₀(t/2 − 1/(π²fs)) per unit gain (the band limit at fs/2 removes ∫_{fs/2}^∞
    // 2/(2πf)² df), C = I/(2ℓ²), and the leakage's rms is √(2tr(MΣMΣ)) = v/(2ℓ); the direct
    // term's rms is √(G₀fs/4). They meet at t = 2ℓ√(fs/G₀) + 2/(π²fs) = 50.203 s for
    // ASD 1e-2, fs 1 Hz, ℓ = 0.25 m. v is linear in t there, so the interpolated crossing is
    // exact up to the oscillating remainder of the band edge, O(1/(π²fs²t)) ~ 2e-3 s: 0.01 s.
    // The noise scale k moves it as 1/k (leakage ∝ k², direct ∝ k).
    let g0: f64 = 1e-4;
    let m = AccelerometerModel::white(g0.sqrt()).unwrap();
    let b = run(&m, 0.25, 1.0, 1024.0, LeakageModel::FiniteRecord);
    let want = 2.0 * 0.25 * (1.0 / g0).sqrt() + 2.0 / (PI * PI);
    for a in 0..3 {
        let t = b.leakage_onset_s.get(a).expect("onset within the record");
        assert!((t - want).abs() < 0.01, "axis {a}: {t} vs {want}");
    }
    let mut s = Scenario::new(Record::new(1.0, 1024.0).unwrap());
    s.leakage = LeakageModel::FiniteRecord;
    let p = gfins::Predictor::new(&m, &s).unwrap();
    let b2 = p
        .budget_scaled(&SensorArray::cube(0.25).unwrap(), 2.0)
        .unwrap();
    let want2 = 2.0 * 0.25 * (1.0 / (4.0 * g0)).sqrt() + 2.0 / (PI * PI);
    assert!((b2.leakage_onset_s.x.unwrap() - want2).abs() < 0.01);
    // No quadratic term, no onset: the tensor estimator; and none within a short record.
    let t12 = gfins::input::load_array("tetra12".as_ref()).unwrap();
    assert_eq!(p.budget(&t12).unwrap().leakage_onset_s.x, None);
    let short = run(&m, 0.25, 1.0, 40.0, LeakageModel::FiniteRecord);
    assert_eq!(short.leakage_onset_s.x, None);
    // The finite record takes v(t) = 2D(t) from the structure function (5e-9 relative), the
    // stationary treatment integrates the kernel per time: the two agree to 1e-7.
    let st = run(&m, 0.25, 1.0, 1024.0, LeakageModel::Stationary);
    let (a, b) = (st.leakage_onset_s.x.unwrap(), b.leakage_onset_s.x.unwrap());
    assert!((a / b - 1.0).abs() < 1e-7, "{a} vs {b}");
    // And on a coloured model (a red term with a corner), where v(t) is not linear.
    let red = parse_red();
    let (f, s) = (
        run(&red, 0.25, 1.0, 2048.0, LeakageModel::FiniteRecord),
        run(&red, 0.25, 1.0, 2048.0, LeakageModel::Stationary),
    );
    let (a, b) = (f.leakage_onset_s.x.unwrap(), s.leakage_onset_s.x.unwrap());
    assert!((a / b - 1.0).abs() < 1e-7, "{a} vs {b}");
}

/// White floor plus a red f⁻² excess below 0.05 Hz.
fn parse_red() -> AccelerometerModel {
    gfins::input::parse_model(
        "name = \"red\"\nprovenance = \"test\"\n[[term]]\nkind = \"power_law\"\n\
         asd_at_1hz = 1e-2\nexponent = 0.0\n[[term]]\nkind = \"power_law\"\n\
         asd_at_1hz = 2e-4\nexponent = -2.0\nf_max_hz = 0.05\n",
        "red.toml",
        None,
    )
    .unwrap()
}

#[test]
fn leakage_onset_of_a_split_design_equals_the_uniform_one() {
    // The same model given to two groups of sensors goes through the multi-source path; the
    // covariance Σ(t) = Σ_s C_s v_s(t) and the direct power are sums over the sources, so the
    // onset must equal the single-model one to rounding (1e-12 relative).
    use gfins::propagation::sources::SensorModels;
    let m = AccelerometerModel::white(1e-2).unwrap();
    let cube = SensorArray::cube(0.25).unwrap();
    let s = Scenario::new(Record::new(1.0, 1024.0).unwrap());
    let uniform = predict(&m, &cube, &s).unwrap();
    let split = SensorModels {
        models: vec![m.clone(), m.clone()],
        of_sensor: vec![0, 1, 0, 1, 0, 1],
    };
    assert!(!split.is_uniform());
    let b = split.predict(&cube, &s).unwrap();
    for a in 0..3 {
        let (u, v) = (
            uniform.leakage_onset_s.get(a).unwrap(),
            b.leakage_onset_s.get(a).unwrap(),
        );
        assert!((u / v - 1.0).abs() < 1e-12, "axis {a}: {u} vs {v}");
    }
}

/// The motion term's Allan deviations are the overlapping estimator's exact expectation for a
/// motion of sinusoids on the finite record; a sampled motion (the grid of its spectrum) and
/// the stationary leakage (its local form) say so in `warnings`, and the exact path is what
/// changes the deviation: the same motion sampled differs from the sinusoids by the grid's
/// error (measured 0.86–0.98 of the simulated on LF, so more than 1 % somewhere).
#[test]
fn motion_adev_warnings_name_where_the_expectation_is_not_exact() {
    let lf = load_model("lf".as_ref()).unwrap();
    let record = Record::new(1.0, 2000.0).unwrap();
    let cube = SensorArray::cube(0.25).unwrap();
    let sines = gfins::input::load_motion("models/motion-paper.toml".as_ref()).unwrap();
    // The same angular velocity, sampled at the record's rate.
    let dir = tempfile::tempdir().unwrap();
    let mut csv = String::from("omega_x_rad_s,omega_y_rad_s,omega_z_rad_s\n");
    for i in 0..record.samples() {
        let w = sines.angular_velocity(i as f64 / record.sample_rate_hz());
        csv += &format!("{:e},{:e},{:e}\n", w[0], w[1], w[2]);
    }
    let path = dir.path().join("paper.csv");
    std::fs::write(&path, csv).unwrap();
    let sampled = gfins::input::load_motion_csv(&path, record.sample_rate_hz()).unwrap();
    let run = |motion: &gfins::motion::Motion, leakage: LeakageModel| {
        let mut s = Scenario::new(record);
        s.motion = Some(motion.clone());
        s.leakage = leakage;
        predict(&lf, &cube, &s).unwrap()
    };
    let has = |b: &NoiseBudget, what: &str| b.warnings.iter().any(|w| w.contains(what));
    let exact = run(&sines, LeakageModel::FiniteRecord);
    assert!(!has(&exact, "motion term's Allan deviations"));
    let grid = run(&sampled, LeakageModel::FiniteRecord);
    assert!(has(&grid, "for a sampled motion"), "{:?}", grid.warnings);
    let stationary = run(&sines, LeakageModel::Stationary);
    assert!(has(&stationary, "with the stationary leakage"));
    let worst = (0..3)
        .flat_map(|a| {
            let (e, g) = (
                exact.linear_acceleration_adev.get(a),
                grid.linear_acceleration_adev.get(a),
            );
            e.iter()
                .zip(g)
                .map(|(x, y)| (y / x - 1.0).abs())
                .collect::<Vec<_>>()
        })
        .fold(0.0, f64::max);
    assert!(worst > 0.01, "sampled against sinusoids: at most {worst}");
}
