//! Estimators beyond the cube: the tensor estimator, bundled arrays, rank-deficient designs,
//! the feedback index and diverged realizations.

use gfins::check::{check, ADEV_TOLERANCE, PSD_TOLERANCE};
use gfins::geometry::{EstimatorKind, Sensor, SensorArray, FEEDBACK_INDEX_LIMIT};
use gfins::io::{load_array, load_array_spec, load_model, load_motion, parse_model};
use gfins::simulate::{simulate, SimulationSettings};
use gfins::{predict, AccelerometerModel, Error, LeakageModel, Record, Settings};

use crate::util::{assert_rel, Rng};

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
    let settings = Settings::new(Record::new(1.0, 512.0).unwrap());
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
        let acc = b.accelerometer_asd[3].powi(2);
        for a in 0..3 {
            let lin = b.linear_acceleration_direct_asd.get(a)[3].powi(2) / acc;
            let ang = b.angular_acceleration_asd.get(a)[3].powi(2) / acc;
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
    let mut settings = Settings::new(Record::new(1.0, 2000.0).unwrap());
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

/// `check` for an array; every comparison must pass (the tolerances).
fn agreement(model: &AccelerometerModel, array: &SensorArray, s: &SimulationSettings) {
    let r = check(
        model,
        array,
        s,
        LeakageModel::FiniteRecord,
        PSD_TOLERANCE,
        ADEV_TOLERANCE,
        &quiet,
    )
    .unwrap();
    assert!(r.in_domain && r.warnings.is_empty(), "{:?}", r.warnings);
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

/// The skewed 9-sensor array of the issue (the cube plus three sensors): its angular rows
/// carry centripetal terms (feedback coefficient μ = 0.571).
fn skew9() -> SensorArray {
    let mut sensors = SensorArray::cube(0.25).unwrap().sensors().to_vec();
    for (p, u) in [
        ([0.2, -0.1, 0.25], [1.0, 0.2, -0.4]),
        ([-0.15, 0.3, 0.05], [0.1, -1.0, 0.3]),
        ([0.05, 0.1, -0.3], [0.5, 0.5, 1.0]),
    ] {
        sensors.push(Sensor {
            position_m: p,
            axis: u,
        });
    }
    SensorArray::new("skew9", sensors).unwrap()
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
    let b = predict(&low, &array, &Settings::new(record)).unwrap();
    assert!(
        b.feedback_index > 0.1 && b.feedback_index < FEEDBACK_INDEX_LIMIT,
        "{}",
        b.feedback_index
    );
    agreement(&low, &array, &s);

    let high = base.scaled(0.15).unwrap();
    let b = predict(&high, &array, &Settings::new(record)).unwrap();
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
    gfins::io::export::Report::check_finite(&sim).unwrap();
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
