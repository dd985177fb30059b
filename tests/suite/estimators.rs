//! Estimators beyond the cube: the tensor estimator, bundled arrays, rank-deficient designs,
//! the feedback index and diverged realizations.

use gfins::check::{check, check_sensors, ADEV_TOLERANCE, PSD_TOLERANCE};
use gfins::geometry::{EstimatorKind, Sensor, SensorArray, FEEDBACK_INDEX_LIMIT};
use gfins::input::{load_array, load_array_spec, load_model, load_motion, parse_model};
use gfins::propagation::sources::SensorModels;
use gfins::simulate::{simulate, SimulationSettings};
use gfins::{predict, AccelerometerModel, Error, LeakageModel, Record, Scenario};

use crate::util::{assert_rel, skew9, Rng};

fn quiet(_: usize) {}

fn random_state(rng: &mut Rng) -> ([f64; 3], [f64; 3], [f64; 3]) {
    let mut v = || [rng.normal(), rng.normal(), rng.normal()];
    (v(), v(), v())
}

/// `[Ω̇×] + [Ω×]²`, written out from its definition.
fn w_tensor(wd: [f64; 3], w: [f64; 3]) -> [[f64; 3]; 3] {
    let skew = |v: [f64; 3]| [[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]];
    let (a, b) = (skew(wd), skew(w));
    std::array::from_fn(|i| {
        std::array::from_fn(|j| a[i][j] + (0..3).map(|k| b[i][k] * b[k][j]).sum::<f64>())
    })
}

fn random_array(rng: &mut Rng, n: usize) -> SensorArray {
    let sensors = (0..n)
        .map(|_| Sensor {
            position_m: [rng.normal() * 0.3, rng.normal() * 0.3, rng.normal() * 0.3],
            axis: [rng.normal(), rng.normal(), rng.normal()],
        })
        .collect();
    SensorArray::new("random", sensors)
        .unwrap()
        .with_estimator(EstimatorKind::Tensor)
}

#[test]
fn tensor_estimator_recovers_a_and_w_exactly() {
    // Readings of random rigid-body states: the tensor estimator returns a, W, Ω̇ (skew part)
    // and |Ω|² = −tr(W)/2 to rounding, with no angular-velocity estimate (apply ignores it).
    let mut rng = Rng::new(11);
    let arrays = [
        load_array("tetra12".as_ref()).unwrap(),
        load_array("face12".as_ref()).unwrap(),
        random_array(&mut rng, 12),
        random_array(&mut rng, 17),
    ];
    for array in &arrays {
        assert_eq!(array.estimator_kind(), EstimatorKind::Tensor);
        let est = array.estimator().unwrap();
        assert!((0..6).all(|k| !est.has_quadratic(k)), "{}", array.name());
        for _ in 0..20 {
            let (a, wd, w) = random_state(&mut rng);
            let readings = array.readings(a, wd, w);
            let (a_hat, w_hat) = est.apply_tensor(&readings).unwrap();
            let wt = w_tensor(wd, w);
            let tol = 1e-12 * est.condition_number * 10.0;
            for i in 0..3 {
                assert!((a_hat[i] - a[i]).abs() < tol, "{}: a", array.name());
                for j in 0..3 {
                    assert!((w_hat[i][j] - wt[i][j]).abs() < tol, "{}: W", array.name());
                }
            }
            let out = est.apply(&readings, [1e3, -1e3, 7.0]);
            for i in 0..3 {
                assert!((out[i] - a[i]).abs() < tol, "{}: a out", array.name());
                assert!((out[3 + i] - wd[i]).abs() < tol, "{}: wdot", array.name());
            }
            let rate2: f64 = est
                .rate_squared_weights()
                .unwrap()
                .iter()
                .zip(&readings)
                .map(|(p, q)| p * q)
                .sum();
            let w2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
            assert!(
                (rate2 - w2).abs() < tol * (1.0 + w2),
                "{}: |Ω|²",
                array.name()
            );
        }
    }
}

#[test]
fn tensor_noise_gains_are_the_diagonal_of_e_et() {
    // E computed independently by the normal equations (HᵀH)⁻¹Hᵀ of the 12-column design; the
    // predicted direct PSDs over the accelerometer PSD are diag(E Eᵀ) of the rows a and
    // (W_zy − W_yz)/2, ... to 1e-10.
    let mut rng = Rng::new(12);
    let model = AccelerometerModel::white(1e-6).unwrap();
    let settings = Scenario::new(Record::new(1.0, 512.0).unwrap());
    for array in [
        load_array("tetra12".as_ref()).unwrap(),
        load_array("face12".as_ref()).unwrap(),
        random_array(&mut rng, 14),
    ] {
        let rows = array.tensor_design_matrix();
        let h = nalgebra::DMatrix::from_fn(rows.len(), 12, |i, j| rows[i][j]);
        let e = (h.transpose() * &h).try_inverse().unwrap() * h.transpose(); // 12 × N
        let n = rows.len();
        let at = |j: usize| -> Vec<f64> { (0..n).map(|i| e[(j, i)]).collect() };
        let half_diff = |p: usize, q: usize| -> Vec<f64> {
            at(p)
                .iter()
                .zip(at(q))
                .map(|(x, y)| 0.5 * (x - y))
                .collect()
        };
        let gains: Vec<f64> = [
            at(0),
            at(1),
            at(2),
            half_diff(10, 8),
            half_diff(5, 9),
            half_diff(6, 4),
        ]
        .iter()
        .map(|r| r.iter().map(|v| v * v).sum::<f64>())
        .collect();
        let gain = |k: usize| gains[k];
        let b = predict(&model, &array, &settings).unwrap();
        // Bin 101: the direct spectra are the expected Hann periodogram of the model, which
        // for white noise is the model itself, exactly away from the lowest bins (where it is
        // a quadrature, to ~1e-9).
        let k = 100;
        let acc = b.accelerometer_asd[k].powi(2);
        for a in 0..3 {
            let lin = b.linear_acceleration_direct_asd.get(a)[k].powi(2) / acc;
            let ang = b.angular_acceleration_asd.get(a)[k].powi(2) / acc;
            assert_rel(
                &format!("{} linear gain {a}", array.name()),
                lin,
                gain(a),
                1e-10,
            );
            assert_rel(
                &format!("{} angular gain {a}", array.name()),
                ang,
                gain(3 + a),
                1e-10,
            );
            assert_rel("gain matrix", b.inputs.gain_matrix[a][a], gain(a), 1e-10);
        }
        // No angular-velocity feedback: leakage exactly zero, no crossover, index zero.
        for a in 0..3 {
            assert!(b
                .linear_acceleration_leakage_asd
                .get(a)
                .iter()
                .all(|&v| v == 0.0));
            assert!(b.leakage_crossover_hz.get(a).is_none());
        }
        assert_eq!(b.feedback_index, 0.0);
        assert!(b.warnings.is_empty());
    }
}

#[test]
fn bundled_arrays_are_the_documented_designs() {
    // cube.toml is SensorArray::cube bit for bit, at its size and redrawn at another.
    let spec = load_array_spec("cube".as_ref()).unwrap();
    assert_eq!(spec.half_size_m, Some(0.25));
    assert_eq!(spec.array, SensorArray::cube(0.25).unwrap());
    for l in [0.1, 0.7, 2.0] {
        assert_eq!(
            spec.at_size(Some(l)).unwrap(),
            SensorArray::cube(l).unwrap(),
            "cube at {l} m"
        );
    }
    // tetra12: condition number 4√3 (vertices at ℓ from the centre), gains 1/4 (linear: each
    // axis read by 4 parallel sensors) and 3/(8ℓ²) (angular).
    let t = load_array("tetra12".as_ref()).unwrap().estimator().unwrap();
    assert_rel(
        "tetra12 condition number",
        t.condition_number,
        4.0 * 3f64.sqrt(),
        1e-12,
    );
    let p = t.gain_matrix();
    for a in 0..3 {
        assert_rel("tetra12 linear gain", p[a][a], 0.25, 1e-12);
        assert_rel(
            "tetra12 angular gain",
            p[3 + a][3 + a],
            3.0 / (8.0 * 0.0625),
            1e-12,
        );
    }
    // face12: normal sensors give a_n = (A₊ − A₋)/2 (gain 1/2); condition number 11.40.
    let f = load_array("face12".as_ref()).unwrap().estimator().unwrap();
    assert!(
        (f.condition_number - 11.4028).abs() < 1e-4,
        "{}",
        f.condition_number
    );
    let p = f.gain_matrix();
    for a in 0..3 {
        assert_rel("face12 linear gain", p[a][a], 0.5, 1e-12);
        assert_rel("face12 angular gain", p[3 + a][3 + a], 8.0, 1e-12);
    }
    // The integrating estimator works on both (N ≥ 6), with the cube's feedback-free rows.
    for name in ["tetra12", "face12"] {
        let est = load_array(name.as_ref())
            .unwrap()
            .with_estimator(EstimatorKind::Integrating)
            .estimator()
            .unwrap();
        assert_eq!(est.feedback_coefficient(), 0.0, "{name}");
    }
}

#[test]
fn rank_deficient_designs_name_what_is_unobservable() {
    // Both face diagonals at every face centre: rank 9, the diagonal of W is never seen.
    let cube = SensorArray::cube(0.25).unwrap();
    let mut sensors = cube.sensors().to_vec();
    for s in cube.sensors() {
        let (r, u) = (s.position_m, s.axis);
        sensors.push(Sensor {
            position_m: r,
            axis: [
                r[1] * u[2] - r[2] * u[1],
                r[2] * u[0] - r[0] * u[2],
                r[0] * u[1] - r[1] * u[0],
            ],
        });
    }
    let both = SensorArray::new("both diagonals", sensors)
        .unwrap()
        .with_estimator(EstimatorKind::Tensor);
    let err = both.estimator().unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, Error::IllConditionedArray { .. }), "{msg}");
    assert!(msg.contains("rank 9 of 12"), "{msg}");
    assert!(msg.contains("never see W_xx, W_yy, W_zz;"), "{msg}");
    // Fewer than 12 sensors for 12 unknowns.
    let msg = cube
        .clone()
        .with_estimator(EstimatorKind::Tensor)
        .estimator()
        .unwrap_err()
        .to_string();
    assert!(msg.contains("at least 12 sensors, got 6"), "{msg}");
    // An integrating design with all axes along z: a_x, a_y and Ω̇_z are never seen.
    let z: Vec<Sensor> = cube
        .sensors()
        .iter()
        .map(|s| Sensor {
            axis: [0.0, 0.0, 1.0],
            ..*s
        })
        .collect();
    let msg = SensorArray::new("z only", z)
        .unwrap()
        .estimator()
        .unwrap_err()
        .to_string();
    assert!(msg.contains("never see a_x, a_y, wdot_z"), "{msg}");
}

#[test]
fn tensor_estimator_has_no_motion_lines_where_the_integrating_cube_has() {
    // The paper's motion: the integrating cube's linear acceleration carries the motion
    // up-conversion; the tensor estimator's motion and leakage terms are present and zero.
    let lf = load_model("lf".as_ref()).unwrap();
    let mut settings = Scenario::new(Record::new(1.0, 2000.0).unwrap());
    settings.motion = Some(load_motion("models/motion-paper.toml".as_ref()).unwrap());
    let cube = predict(&lf, &SensorArray::cube(0.25).unwrap(), &settings).unwrap();
    let peak = |b: &gfins::NoiseBudget| {
        b.linear_acceleration_motion_asd
            .as_ref()
            .unwrap()
            .x
            .iter()
            .fold(0.0f64, |m, &v| m.max(v / 1.0))
    };
    let cube_peak = peak(&cube);
    assert!(
        cube_peak > cube.linear_acceleration_direct_asd.x[0],
        "{cube_peak:e}"
    );
    for name in ["tetra12", "face12"] {
        let b = predict(&lf, &load_array(name.as_ref()).unwrap(), &settings).unwrap();
        assert_eq!(peak(&b), 0.0, "{name}");
        assert_eq!(
            b.linear_acceleration_asd, b.linear_acceleration_direct_asd,
            "{name}"
        );
    }
}

/// `check` for an array of identical, independent sensors; every comparison must pass (the
/// issue's tolerances).
fn agreement(model: &AccelerometerModel, array: &SensorArray, s: &SimulationSettings) {
    agreement_sensors(
        &SensorModels::uniform(model, array.sensors().len()),
        array,
        s,
    );
}

// Analytic vs simulated for the tensor estimator: the LF model on 2000 s (fs 1 Hz), 200 runs,
// at rest and under the paper's motion (the simulator's readings then carry the true
// centripetal terms, which the tensor estimator absorbs). Tolerances as for the cube
// (tests/suite/simulate.rs): with 200 runs the lowest PSD band's standard error is ≈ 7 %.

#[test]
fn analytic_vs_simulated_tensor_estimator_at_rest_and_under_motion() {
    let lf = load_model("lf".as_ref()).unwrap();
    let mut s = SimulationSettings::new(Record::new(1.0, 2000.0).unwrap());
    s.runs = 200;
    s.seed = 31;
    let tetra = load_array("tetra12".as_ref()).unwrap();
    agreement(&lf, &tetra, &s);
    s.motion = Some(load_motion("models/motion-paper.toml".as_ref()).unwrap());
    s.seed = 32;
    agreement(&lf, &load_array("face12".as_ref()).unwrap(), &s);
}

fn white_red() -> AccelerometerModel {
    parse_model(
        "name = \"white + band-limited red\"\nprovenance = \"test\"\n\
         [[term]]\nkind = \"power_law\"\nasd_at_1hz = 1e-5\nexponent = 0.0\n\
         [[term]]\nkind = \"power_law\"\nasd_at_1hz = 1e-6\nexponent = -2.0\nf_min_hz = 1e-3\n",
        "white-red",
        None,
    )
    .unwrap()
}

#[test]
fn feedback_coefficient_is_the_largest_quadratic_form() {
    // μ = √(Σ_k ‖M_k‖²) over the angular rows, against a brute-force maximum of |xᵀM_k x| on
    // 20 000 random unit vectors (which approaches ‖M_k‖ from below, to ~1e-3).
    let est = skew9().estimator().unwrap();
    let mut rng = Rng::new(13);
    let mut max = [0.0f64; 3];
    for _ in 0..20_000 {
        let x = [rng.normal(), rng.normal(), rng.normal()];
        let n = (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt();
        let x = x.map(|v| v / n);
        for k in 0..3 {
            let m = &est.quadratic[3 + k];
            let q: f64 = (0..3)
                .map(|a| (0..3).map(|b| x[a] * m[a][b] * x[b]).sum::<f64>())
                .sum();
            max[k] = max[k].max(q.abs());
        }
    }
    let brute = (max[0] * max[0] + max[1] * max[1] + max[2] * max[2]).sqrt();
    let mu = est.feedback_coefficient();
    assert!(mu >= brute && mu < brute * 1.003, "μ {mu} vs {brute}");
    assert_eq!(
        SensorArray::cube(0.25)
            .unwrap()
            .estimator()
            .unwrap()
            .feedback_coefficient(),
        0.0
    );
}

#[test]
fn skewed_array_below_and_above_the_feedback_threshold() {
    // fs 1 Hz, T 2048 s. Noise scale 0.01 gives κ ≈ 0.2 (below the limit 0.5): the engine
    // agrees with the simulator within the usual tolerances and nothing warns. Scale 0.15
    // gives κ ≈ 3: predict warns, simulate reports diverged runs, writes no NaN, and check
    // says the comparison is outside the domain.
    let base = white_red();
    let record = Record::new(1.0, 2048.0).unwrap();
    let array = skew9();
    let mut s = SimulationSettings::new(record);
    s.runs = 200;
    s.seed = 41;
    let low = base.clone().scaled(0.01).unwrap();
    let b = predict(&low, &array, &Scenario::new(record)).unwrap();
    assert!(
        b.feedback_index > 0.1 && b.feedback_index < FEEDBACK_INDEX_LIMIT,
        "{}",
        b.feedback_index
    );
    agreement(&low, &array, &s);

    let high = base.scaled(0.15).unwrap();
    let b = predict(&high, &array, &Scenario::new(record)).unwrap();
    assert!(b.feedback_index > 2.0, "{}", b.feedback_index);
    assert_eq!(b.warnings.len(), 1);
    assert!(
        b.warnings[0].contains("feedback index"),
        "{}",
        b.warnings[0]
    );
    let sim = simulate(&high, &array, &s, &quiet).unwrap();
    assert!(
        sim.diverged_runs > 0 && sim.diverged_runs * 2 <= s.runs,
        "{}",
        sim.diverged_runs
    );
    assert!(
        sim.warnings.iter().any(|w| w.contains("diverged")),
        "{:?}",
        sim.warnings
    );
    // Every statistic is finite (the exporters refuse anything else).
    gfins::output::export::Report::check_finite(&sim).unwrap();
    let r = check(
        &high,
        &array,
        &s,
        LeakageModel::FiniteRecord,
        0.2,
        0.15,
        &quiet,
    )
    .unwrap();
    assert!(!r.in_domain && !r.pass);
    assert!(r
        .warnings
        .iter()
        .any(|w| w.contains("outside the analysis' domain")));

    // Far above: more than half diverge, a one-line error.
    let err = simulate(&white_red().scaled(1.0).unwrap(), &array, &s, &quiet).unwrap_err();
    assert!(matches!(err, Error::Diverged { .. }), "{err}");
    assert!(!err.to_string().contains('\n'));
}

/// Sensors alternating between two models.
fn alternating(a: &AccelerometerModel, b: &AccelerometerModel, n: usize) -> SensorModels {
    SensorModels {
        models: vec![a.clone(), b.clone()],
        of_sensor: (0..n).map(|i| i % 2).collect(),
    }
}

#[test]
fn two_copies_of_one_model_are_that_model() {
    // The same spectrum under two names (two sources) must reproduce the one-source engine:
    // the leakage cross terms come by polarization from the spectrum prepared for the doubled
    // one, L[2R] = 4L[R], so (4 − 1 − 1)/2 = 1; the two spectra are proportional (α = 1), so
    // the bounds carry the leakage's distribution, with C = C₁ + C₂. Covered: the
    // skewed array (quadratic terms on every row, angular-velocity leakage) under the paper's
    // motion, on 2000 s of LF. Tolerance 1e-9: the two paths round differently in the
    // finite-record periodograms (tests/suite/engine.rs measures 1e-11 between such paths);
    // 3e-3 for the motion term and the linear total that contains it: the motion term is the
    // exact periodogram up to the first bin where it meets the local form to 2e-3, and where
    // that is depends on the covariance, so each source hands over at its own bin (measured:
    // 6.5e-4 at most).
    let lf = load_model("lf".as_ref()).unwrap();
    let copy = lf.clone().with_name("lf, again");
    let mut settings = Scenario::new(Record::new(1.0, 2000.0).unwrap());
    settings.motion = Some(load_motion("models/motion-paper.toml".as_ref()).unwrap());
    let array = skew9();
    let single = predict(&lf, &array, &settings).unwrap();
    let mixed = alternating(&lf, &copy, 9)
        .predict(&array, &settings)
        .unwrap();
    assert!(mixed.inputs.sensor_models.is_some());
    let m1 = single.linear_acceleration_motion_asd.as_ref().unwrap();
    let m2 = mixed.linear_acceleration_motion_asd.as_ref().unwrap();
    for ax in 0..3 {
        for (i, (x, y)) in m1.get(ax).iter().zip(m2.get(ax)).enumerate() {
            assert!(
                (x - y).abs() <= 3e-3 * x.abs().max(1e-300),
                "motion {ax} bin {i}: {x:e} vs {y:e}"
            );
        }
    }
    let pairs = [
        (
            &single.linear_acceleration_leakage_asd,
            &mixed.linear_acceleration_leakage_asd,
            "leak",
        ),
        (
            &single.linear_acceleration_direct_asd,
            &mixed.linear_acceleration_direct_asd,
            "direct",
        ),
        (
            &single.linear_acceleration_asd,
            &mixed.linear_acceleration_asd,
            "linear",
        ),
        (
            &single.angular_acceleration_asd,
            &mixed.angular_acceleration_asd,
            "angular",
        ),
        (
            &single.angular_velocity_asd,
            &mixed.angular_velocity_asd,
            "angular velocity",
        ),
        (
            &single.linear_acceleration_adev,
            &mixed.linear_acceleration_adev,
            "linear adev",
        ),
        (
            &single.angular_velocity_adev,
            &mixed.angular_velocity_adev,
            "omega adev",
        ),
        (
            &single.position_error_p95_m,
            &mixed.position_error_p95_m,
            "position",
        ),
        (
            &single.position_error_p50_m,
            &mixed.position_error_p50_m,
            "position p50",
        ),
        (
            &single.orientation_error_p95_rad,
            &mixed.orientation_error_p95_rad,
            "orientation",
        ),
    ];
    for (a, b, what) in pairs {
        let tol = if what.starts_with("linear") {
            3e-3
        } else {
            1e-9
        };
        for ax in 0..3 {
            for (x, y) in a.get(ax).iter().zip(b.get(ax)) {
                assert!(
                    (x - y).abs() <= tol * x.abs().max(1e-300),
                    "{what} {ax}: {x:e} vs {y:e}"
                );
            }
        }
    }
    assert!(single.position_error_includes_leakage && mixed.position_error_includes_leakage);
    assert_rel(
        "feedback index",
        mixed.feedback_index,
        single.feedback_index,
        1e-12,
    );
}

#[test]
fn two_copies_of_one_model_are_that_model_on_earth() {
    // As above on Earth (HF, 60 s, the Schuler loop, an initial tilt error): the navigation
    // bounds are sums over the sources' kernels, the vertical's second-order term takes the
    // sources' tilt covariances together; both must give the one-source numbers to rounding
    // (1e-9), the domain and the mean included.
    let hf = load_model("hf".as_ref()).unwrap();
    let copy = hf.clone().with_name("hf, again");
    let mut settings = Scenario::new(Record::new(100.0, 60.0).unwrap());
    settings.navigation.gravity_m_s2 = Some(9.80665);
    settings.navigation.initial_tilt_error_rad = 1e-4;
    let cube = SensorArray::cube(0.25).unwrap();
    let single = predict(&hf, &cube, &settings).unwrap();
    let mixed = alternating(&hf, &copy, 6)
        .predict(&cube, &settings)
        .unwrap();
    let mean = |b: &gfins::NoiseBudget| b.position_error_mean_m.clone().unwrap();
    let until = |b: &gfins::NoiseBudget| b.linear_analysis_valid_until_s.clone().unwrap();
    for (what, a, b) in [
        (
            "position",
            &single.position_error_p95_m,
            &mixed.position_error_p95_m,
        ),
        (
            "position p50",
            &single.position_error_p50_m,
            &mixed.position_error_p50_m,
        ),
        (
            "orientation",
            &single.orientation_error_p95_rad,
            &mixed.orientation_error_p95_rad,
        ),
        ("mean", &mean(&single), &mean(&mixed)),
    ] {
        for ax in 0..3 {
            for (x, y) in a.get(ax).iter().zip(b.get(ax)) {
                assert!(
                    (x - y).abs() <= 1e-9 * x.abs().max(1e-300),
                    "{what} {ax}: {x:e} vs {y:e}"
                );
            }
        }
    }
    let (u, v) = (until(&single), until(&mixed));
    assert!(u.z.is_some(), "HF's domain ends within 60 s");
    for ax in 0..3 {
        match (u.get(ax), v.get(ax)) {
            (Some(x), Some(y)) => assert_rel("domain", *y, *x, 1e-9),
            (None, None) => {}
            other => panic!("axis {ax}: {other:?}"),
        }
    }
}

#[test]
fn a_mixed_design_is_the_sum_of_its_sources() {
    // LF on three sensors of the cube and HF on the other three: every term linear in the
    // noise covariance is the sum over the two sources of the one-model budget times the
    // source's share of the gain, `Σ_{i∈S} E_ki² / Σ_i E_ki²` (the direct spectra, the
    // angular rows' (no quadratic term on the cube) spectra and Allan variances, the
    // orientation bound's variance, the direct position and velocity variances). To 1e-9:
    // each source is prepared by the same code as the one-model budget, so only the sums'
    // rounding differs.
    let (lf, hf) = (
        load_model("lf".as_ref()).unwrap(),
        load_model("hf".as_ref()).unwrap(),
    );
    let settings = Scenario::new(Record::new(1.0, 2000.0).unwrap());
    let cube = SensorArray::cube(0.3).unwrap();
    let models = SensorModels {
        models: vec![lf.clone(), hf.clone()],
        of_sensor: vec![1, 0, 0, 1, 0, 1],
    };
    let mixed = models.predict(&cube, &settings).unwrap();
    let alone = [
        predict(&lf, &cube, &settings).unwrap(),
        predict(&hf, &cube, &settings).unwrap(),
    ];
    let est = cube.estimator().unwrap();
    let share = |m: usize, k: usize| -> f64 {
        let of = |i: usize| est.weights[i][k].powi(2);
        (0..6)
            .filter(|&i| models.of_sensor[i] == m)
            .map(of)
            .sum::<f64>()
            / (0..6).map(of).sum::<f64>()
    };
    let check =
        |what: &str, get: &dyn Fn(&gfins::NoiseBudget) -> &gfins::Axes<Vec<f64>>, row: usize| {
            for ax in 0..3 {
                let want: Vec<f64> = (0..get(&mixed).get(ax).len())
                    .map(|i| {
                        (0..2)
                            .map(|m| share(m, row + ax) * get(&alone[m]).get(ax)[i].powi(2))
                            .sum::<f64>()
                            .sqrt()
                    })
                    .collect();
                for (i, (x, y)) in get(&mixed).get(ax).iter().zip(&want).enumerate() {
                    assert!(
                        (x - y).abs() <= 1e-9 * y,
                        "{what} {ax} [{i}]: {x:e} vs {y:e}"
                    );
                }
            }
        };
    check("direct", &|b| &b.linear_acceleration_direct_asd, 0);
    check("angular acceleration", &|b| &b.angular_acceleration_asd, 3);
    check("angular velocity", &|b| &b.angular_velocity_asd, 3);
    check(
        "angular acceleration adev",
        &|b| &b.angular_acceleration_adev,
        3,
    );
    check("angular velocity adev", &|b| &b.angular_velocity_adev, 3);
    check("orientation", &|b| &b.orientation_error_p95_rad, 3);
    check("position direct", &|b| &b.position_error_direct_p95_m, 0);
    check(
        "velocity direct",
        &|b| b.velocity_error_direct_p95_m_s.as_ref().unwrap(),
        0,
    );
    // The mean accelerometer spectrum and the components: each model's on its share of the
    // sensors (half each), named by model.
    for i in (0..mixed.frequency_hz.len()).step_by(37) {
        let want = (0.5
            * (alone[0].accelerometer_asd[i].powi(2) + alone[1].accelerometer_asd[i].powi(2)))
        .sqrt();
        assert_rel("accelerometer", mixed.accelerometer_asd[i], want, 1e-12);
        let power: f64 = mixed
            .accelerometer_components
            .iter()
            .map(|c| c.asd[i].powi(2))
            .sum();
        assert_rel("components", power.sqrt(), want, 1e-9);
    }
    let names: Vec<&str> = mixed
        .accelerometer_components
        .iter()
        .map(|c| c.name.as_str())
        .collect();
    assert!(
        names.iter().any(|n| n.starts_with(lf.name()))
            && names.iter().any(|n| n.starts_with(hf.name())),
        "{names:?}"
    );
    // The models' spectra are not proportional: the bounds are the direct part, and say so.
    assert!(!mixed.position_error_includes_leakage);
    assert!(mixed
        .warnings
        .iter()
        .any(|w| w.contains("leave out the leakage")));
    // The summary a sweep tabulates is the budget's, bit for bit, for this design too.
    let p = gfins::Predictor::with_models(&models.models, &settings).unwrap();
    let design = models.design(cube.clone()).with_noise_scale(1.7);
    let b = p.budget_of(&design).unwrap();
    let s = p.summary_of(&design).unwrap();
    assert_eq!(gfins::propagation::DesignSummary::of(&b), s);
}

#[test]
fn common_mode_noise_cancels_where_the_estimator_rows_sum_to_zero() {
    // The cube (Eqs. 4–5): the rows of a_x, Ω̇_x, Ω̇_z sum to zero over the sensors, so a
    // noise common to all six cancels there; a_y = (A1 + A3 − A4 + A6)/(2√2) gets
    // (2/(2√2))² = G/2, a_z = (A2 + A3 + A4 + A5)/(2√2) gets (4/(2√2))² = 2 G and
    // Ω̇_y = (−A1 + A3 − A4 − A6)/(2√2ℓ) gets (2/(2√2ℓ))² = 1/(2ℓ²) G.
    // With fraction φ: (1 − φ)·(independent gain) + φ·(common gain).
    let l = 0.25;
    let cube = SensorArray::cube(l).unwrap();
    let settings = Scenario::new(Record::new(1.0, 512.0).unwrap());
    for phi in [1.0, 0.3] {
        let model = parse_model(
            &format!(
                "name = \"w\"\nprovenance = \"t\"\n[[term]]\nkind = \"power_law\"\n\
                 psd_at_1hz = 1e-12\nexponent = 0.0\ncommon_mode_fraction = {phi}\n"
            ),
            "w",
            None,
        )
        .unwrap();
        assert!(model.has_common_mode());
        let b = SensorModels::uniform(&model, 6)
            .predict(&cube, &settings)
            .unwrap();
        // One fraction for all terms: the two parts are proportional, so the bounds carry the
        // leakage; the engine prepared for the model gives the same budget, and its summary
        // is the budget's bit for bit.
        assert!(b.position_error_includes_leakage, "φ={phi}");
        let p = gfins::Predictor::new(&model, &settings).unwrap();
        let again = p.budget(&cube).unwrap();
        assert_eq!(again.position_error_p95_m, b.position_error_p95_m);
        assert_eq!(
            gfins::propagation::DesignSummary::of(&p.budget_scaled(&cube, 0.7).unwrap()),
            p.summary(&cube, 0.7).unwrap()
        );
        let g = 1e-12;
        let psd = |v: &[f64]| v[10] * v[10];
        let expect = [
            (psd(&b.linear_acceleration_direct_asd.x), 0.5 * (1.0 - phi)),
            (
                psd(&b.linear_acceleration_direct_asd.y),
                0.5 * (1.0 - phi) + 0.5 * phi,
            ),
            (
                psd(&b.linear_acceleration_direct_asd.z),
                0.5 * (1.0 - phi) + 2.0 * phi,
            ),
            (psd(&b.angular_acceleration_asd.x), 8.0 * (1.0 - phi)),
            (
                psd(&b.angular_acceleration_asd.y),
                8.0 * (1.0 - phi) + phi / (2.0 * l * l),
            ),
            (psd(&b.angular_acceleration_asd.z), 8.0 * (1.0 - phi)),
        ];
        for (i, (got, gain)) in expect.into_iter().enumerate() {
            if gain == 0.0 {
                assert!(got < 1e-30, "output {i} φ={phi}: {got:e}");
            } else {
                assert_rel(&format!("output {i} φ={phi}"), got, gain * g, 1e-9);
            }
        }
    }
    let bad = parse_model(
        "name = \"w\"\nprovenance = \"t\"\n[[term]]\nkind = \"power_law\"\n\
         psd_at_1hz = 1e-12\nexponent = 0.0\ncommon_mode_fraction = 1.5\n",
        "w.toml",
        None,
    )
    .unwrap_err()
    .to_string();
    assert!(
        bad.contains("w.toml:3: term 1: invalid common_mode_fraction")
            || bad.contains("common_mode_fraction"),
        "{bad}"
    );
}

/// `check_sensors`; every comparison must pass (the tolerances).
fn agreement_sensors(models: &SensorModels, array: &SensorArray, s: &SimulationSettings) {
    let r = check_sensors(
        models,
        array,
        s,
        LeakageModel::FiniteRecord,
        PSD_TOLERANCE,
        ADEV_TOLERANCE,
        &quiet,
    )
    .unwrap();
    // No warning but one: a design of sources of different spectral shapes has Gaussian
    // position bounds only (and so check compares no position or velocity bound for it).
    let gaussian_only = r
        .warnings
        .iter()
        .any(|w| w.starts_with("the position and velocity bounds leave out the leakage"));
    assert!(
        r.in_domain && r.warnings.len() == usize::from(gaussian_only),
        "{:?}",
        r.warnings
    );
    if gaussian_only {
        assert!(!r
            .comparisons
            .iter()
            .any(|c| c.quantity == gfins::check::Checked::PositionErrorP95));
    }
    assert!(r.comparisons.len() > 20, "too few comparisons");
    for c in &r.comparisons {
        assert!(
            c.pass,
            "{}: {} {} at {:e}: ratio {:.3} ± {:.3} outside ±{}",
            array.name(),
            c.quantity,
            c.axis,
            c.lo,
            c.ratio,
            c.ratio_sigma,
            c.tolerance
        );
    }
}

// Analytic vs simulated with sensors that differ or share noise (2000 s at 1 Hz, ~0.4 s for
// 1000 runs; tolerances as for the cube). Hybrid: the cube with LF accelerometers on three
// faces and HF (×30, so that both matter) on the other three: the leakage then has an HF–LF
// cross term, by polarization; its heavy-tailed lowest bands need 1000 runs (at 200 the
// standard error of one band was 14 %). Common mode: LF with half of its PSD shared by all six
// sensors.

#[test]
fn analytic_vs_simulated_hybrid_array() {
    let lf = load_model("lf".as_ref()).unwrap();
    let hf = load_model("hf".as_ref()).unwrap().scaled(30.0).unwrap();
    let models = SensorModels {
        models: vec![lf, hf],
        of_sensor: vec![0, 1, 0, 1, 0, 1],
    };
    let mut s = SimulationSettings::new(Record::new(1.0, 2000.0).unwrap());
    s.runs = 1000;
    s.seed = 51;
    agreement_sensors(&models, &SensorArray::cube(0.25).unwrap(), &s);
}

#[test]
fn analytic_vs_simulated_common_mode_with_the_leakage_in_the_bounds() {
    // One common-mode fraction for the whole model: its two parts are proportional, so the
    // position and velocity bounds carry the leakage's distribution (C = Σ α_s C_s). White
    // noise of 1e-2 m/s²/√Hz at 1 Hz over 1024 s is leakage-dominated: at the end the direct
    // part alone is 1/160 of the bound. Every comparison of `check` passes, the bounds
    // included (2000 runs, seed 1: simulated / predicted 95 % position 0.90–1.07 from 7 s).
    let model = parse_model(
        "name = \"w\"\nprovenance = \"t\"\n[[term]]\nkind = \"power_law\"\n\
         asd_at_1hz = 1e-2\nexponent = 0.0\ncommon_mode_fraction = 0.5\n",
        "w",
        None,
    )
    .unwrap();
    let mut s = SimulationSettings::new(Record::new(1.0, 1024.0).unwrap());
    s.runs = 300;
    s.seed = 53;
    let models = SensorModels::uniform(&model, 6);
    let cube = SensorArray::cube(0.25).unwrap();
    let b = models.predict(&cube, &Scenario::new(s.record)).unwrap();
    assert!(b.position_error_includes_leakage);
    let last = b.time_s.len() - 1;
    assert!(b.position_error_direct_p95_m.x[last] * 50.0 < b.position_error_p95_m.x[last]);
    let r = check_sensors(
        &models,
        &cube,
        &s,
        LeakageModel::FiniteRecord,
        PSD_TOLERANCE,
        ADEV_TOLERANCE,
        &quiet,
    )
    .unwrap();
    let bounds: Vec<_> = r
        .comparisons
        .iter()
        .filter(|c| c.quantity == gfins::check::Checked::PositionErrorP95)
        .collect();
    assert!(bounds.len() > 30, "{}", bounds.len());
    for c in &r.comparisons {
        assert!(c.pass, "{c:?}");
    }
}

#[test]
fn analytic_vs_simulated_common_mode() {
    let text = std::fs::read_to_string("models/lf.toml").unwrap();
    let half = parse_model(
        &format!("{text}common_mode_fraction = 0.5\n"),
        "lf-common",
        None,
    )
    .unwrap();
    assert!(half.has_common_mode());
    let mut s = SimulationSettings::new(Record::new(1.0, 2000.0).unwrap());
    s.runs = 200;
    s.seed = 52;
    agreement_sensors(
        &SensorModels::uniform(&half, 6),
        &SensorArray::cube(0.25).unwrap(),
        &s,
    );
}
