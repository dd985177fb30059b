//! Trade-study sweeps: rows equal single predictions, axis parsing and products, identical
//! output for any thread count, bad sweep files.

use gfins::input::{load_array_spec, load_model, load_motion};
use gfins::sweep::{parse_sweep, run_sweep, Cell, SweepSpec, Value};
use gfins::{predict, LeakageModel, Record, Scenario, SensorArray};

use crate::util::Rng;

fn quiet(_: usize) {}

fn spec(text: &str) -> SweepSpec {
    parse_sweep(text, "s.toml").unwrap()
}

/// `predict` for one design the way the command line does it: the model scaled first, a fresh
/// engine.
#[allow(clippy::too_many_arguments)]
fn single(
    model: &str,
    array: Option<&str>,
    half: Option<f64>,
    k: f64,
    fs: f64,
    t: f64,
    leakage: LeakageModel,
    motion_scale: Option<f64>,
    tau_s: &[f64],
) -> gfins::NoiseBudget {
    single_on(
        model,
        array,
        half,
        k,
        Record::new(fs, t).unwrap(),
        leakage,
        motion_scale,
        tau_s,
        Default::default(),
    )
}

/// [`single`] with navigation on Earth.
#[allow(clippy::too_many_arguments)]
fn single_on(
    model: &str,
    array: Option<&str>,
    half: Option<f64>,
    k: f64,
    record: Record,
    leakage: LeakageModel,
    motion_scale: Option<f64>,
    tau_s: &[f64],
    navigation: gfins::navigation::Navigation,
) -> gfins::NoiseBudget {
    let m = load_model(model.as_ref()).unwrap().scaled(k).unwrap();
    let a = match array {
        Some(a) => load_array_spec(a.as_ref()).unwrap().at_size(half).unwrap(),
        None => SensorArray::cube(half.unwrap_or(0.25)).unwrap(),
    };
    let mut s = Scenario::new(record);
    s.navigation = navigation;
    s.leakage = leakage;
    s.tau_s = Some(tau_s.to_vec());
    s.motion = motion_scale.map(|ms| {
        let mut m = load_motion("models/motion-paper.toml".as_ref()).unwrap();
        for x in m.angular_acceleration.iter_mut() {
            x.amplitude *= ms;
        }
        m
    });
    predict(&m, &a, &s).unwrap()
}

fn check_row(row: &[Cell], first: usize, b: &gfins::NoiseBudget, what: &str) {
    let mut j = first;
    let close = |got: &Cell, want: f64, name: &str| match got {
        Cell::Num(v) => assert!(
            (v - want).abs() <= 1e-12 * want.abs(),
            "{what}: {name}: {v:e} vs {want:e} ({:e})",
            (v - want).abs() / want.abs()
        ),
        other => panic!("{what}: {name}: {other:?}"),
    };
    for q in [&b.linear_acceleration_adev, &b.angular_velocity_adev] {
        for a in 0..3 {
            for &v in q.get(a) {
                close(&row[j], v, "adev");
                j += 1;
            }
        }
    }
    for q in [
        &b.position_error_p95_reaches_1m_s,
        &b.orientation_error_p95_reaches_2pi_s,
        &b.leakage_crossover_hz,
    ] {
        for a in 0..3 {
            match q.get(a) {
                Some(v) => close(&row[j], *v, "crossing"),
                None => assert_eq!(row[j], Cell::Empty, "{what}"),
            }
            j += 1;
        }
    }
    for a in 0..3 {
        match b
            .linear_analysis_valid_until_s
            .as_ref()
            .and_then(|d| *d.get(a))
        {
            Some(v) => close(&row[j], v, "domain"),
            None => assert_eq!(row[j], Cell::Empty, "{what}"),
        }
        j += 1;
    }
    // The dominant contributor per axis and τ: the budget's contribution with the largest
    // Allan variance.
    let s = gfins::propagation::DesignSummary::of(b);
    for q in [
        &s.linear_acceleration_dominant,
        &s.angular_velocity_dominant,
    ] {
        for a in 0..3 {
            for name in q.get(a) {
                assert!(!name.is_empty(), "{what}: no contributor");
                assert_eq!(row[j], Cell::Text(name.clone()), "{what}: dominant");
                j += 1;
            }
        }
    }
    assert_eq!(row[j], Cell::Text(b.warnings.join("; ")), "{what}");
}

#[test]
fn sweep_rows_equal_single_predictions() {
    // Random designs over model, array (with half-size), estimator-free and tensor arrays,
    // noise scale, record and leakage; and the paper's motion with a motion scale. Each row
    // equals `predict` of that design with the model scaled first and a fresh engine (what
    // `gfins predict --noise-scale K` runs) to 1e-12: the sweep's prepared engine rescales
    // the unit spectrum instead, which moves the last digits only.
    let mut rng = Rng::new(61);
    let mut halves: Vec<f64> = (0..3).map(|_| 0.05 + rng.uniform()).collect();
    halves.sort_by(f64::total_cmp);
    let ks: Vec<f64> = (0..3)
        .map(|_| 10f64.powf(2.0 * rng.uniform() - 1.0))
        .collect();
    let text = format!(
        "model = \"lf\"\n[record]\nsample_rate_hz = 1.0\nduration_s = 2000.0\n[axes]\n\
         model = [\"lf\", \"hf\"]\narray = [\"cube\", \"tetra12\"]\nhalf_size_m = {halves:?}\n\
         noise_scale = {ks:?}\nleakage = [\"finite-record\", \"stationary\"]\n\
         [outputs]\ntau_s = [1.0, 5.0, 50.0]\n"
    );
    let s = spec(&text);
    assert_eq!(s.designs(), 2 * 2 * 3 * 3 * 2);
    let table = run_sweep(&s, &quiet).unwrap();
    assert_eq!(table.rows.len(), s.designs());
    assert_eq!(
        &table.columns[..5],
        &["model", "array", "half_size_m", "noise_scale", "leakage"]
    );
    for i in (0..s.designs()).step_by(5) {
        let row = &table.rows[i];
        let (Cell::Text(m), Cell::Text(a), Cell::Num(h), Cell::Num(k), Cell::Text(l)) =
            (&row[0], &row[1], &row[2], &row[3], &row[4])
        else {
            panic!("{row:?}")
        };
        let leak = if l == "stationary" {
            LeakageModel::Stationary
        } else {
            LeakageModel::FiniteRecord
        };
        let b = single(
            m,
            Some(a),
            Some(*h),
            *k,
            1.0,
            2000.0,
            leak,
            None,
            &[1.0, 5.0, 50.0],
        );
        check_row(row, 5, &b, &format!("design {i}"));
    }
    // The paper's motion scaled: the motion term enters the linear Allan deviations.
    let s = spec(
        "model = \"lf\"\nmotion = \"models/motion-paper.toml\"\n[record]\nsample_rate_hz = 1.0\n\
         duration_s = 2000.0\n[axes]\nmotion_scale = [0.5, 2.0]\n[outputs]\ntau_s = [10.0]\n",
    );
    let table = run_sweep(&s, &quiet).unwrap();
    for (row, ms) in table.rows.iter().zip([0.5, 2.0]) {
        let b = single(
            "lf",
            None,
            None,
            1.0,
            1.0,
            2000.0,
            LeakageModel::FiniteRecord,
            Some(ms),
            &[10.0],
        );
        check_row(row, 1, &b, &format!("motion scale {ms}"));
    }
    assert_ne!(table.rows[0][1], table.rows[1][1]);
}

#[test]
fn sweep_rows_with_common_mode_and_per_sensor_models_equal_single_predictions() {
    // A model with a common-mode part (its two parts and their sum are prepared once per
    // record) and an array whose sensors name models of their own (the engine prepared for
    // all of them): each row equals `predict` of that design as the command line runs it (the
    // models scaled first, a fresh engine) to 1e-12.
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("cm.toml"),
        "name = \"cm\"\nprovenance = \"test\"\n[[term]]\nkind = \"power_law\"\n\
         psd_at_1hz = 1e-12\nexponent = 0.0\ncommon_mode_fraction = 0.9\n[[term]]\n\
         kind = \"power_law\"\npsd_at_1hz = 1e-14\nexponent = -2.0\n",
    )
    .unwrap();
    let cube = std::fs::read_to_string("arrays/cube.toml").unwrap();
    let mut hybrid = String::new();
    for (i, part) in cube.split("[[sensor]]").enumerate() {
        if i > 0 {
            hybrid.push_str("[[sensor]]");
        }
        hybrid.push_str(part.trim_end());
        hybrid.push_str(if i == 2 || i == 5 {
            "\nmodel = \"hf\"\n\n"
        } else {
            "\n\n"
        });
    }
    std::fs::write(dir.path().join("hybrid.toml"), hybrid).unwrap();
    let cm = dir.path().join("cm.toml").display().to_string();
    let hy = dir.path().join("hybrid.toml").display().to_string();
    let text = format!(
        "model = \"lf\"\n[record]\nsample_rate_hz = 10.0\nduration_s = 500.0\n[axes]\n\
         model = [{cm:?}, \"lf\"]\narray = [\"cube\", {hy:?}]\nnoise_scale = [0.5, 2.0]\n\
         [outputs]\ntau_s = [1.0, 10.0]\n"
    );
    let s = spec(&text);
    let table = run_sweep(&s, &quiet).unwrap();
    assert_eq!(table.rows.len(), 8);
    for (i, row) in table.rows.iter().enumerate() {
        let (Cell::Text(m), Cell::Text(a), Cell::Num(k)) = (&row[0], &row[1], &row[2]) else {
            panic!("{row:?}")
        };
        let model = load_model(m.as_ref()).unwrap().scaled(*k).unwrap();
        let spec_a = load_array_spec(a.as_ref()).unwrap();
        let models = spec_a.sensor_models(&model, *k).unwrap();
        let mut settings = Scenario::new(Record::new(10.0, 500.0).unwrap());
        settings.tau_s = Some(vec![1.0, 10.0]);
        let b = models.predict(&spec_a.array, &settings).unwrap();
        check_row(row, 3, &b, &format!("design {i} ({m}, {a}, k {k})"));
    }
    // (Before the engine took the common-mode part, a sweep read this model as if all its
    // noise were independent: the angular-velocity deviation on x 3.2× predict's.)
}

#[test]
fn sweep_rows_on_earth_equal_single_predictions() {
    // Gravity (off and on), the Schuler loop and an initial tilt error as axes: each row, the
    // vertical's second-order term and the domain included, equals `predict` of that design.
    let s = spec(
        "model = \"hf\"\n[record]\nsample_rate_hz = 20.0\nduration_s = 100.0\n[axes]\n\
         gravity_m_s2 = [0, 9.80665]\nschuler = [true, false]\n\
         initial_tilt_error_rad = [0.0, 1e-3]\nhalf_size_m = [0.1, 0.4]\n\
         [outputs]\ntau_s = [1.0, 10.0]\n",
    );
    let table = run_sweep(&s, &quiet).unwrap();
    assert_eq!(table.rows.len(), 16);
    let domains = table
        .columns
        .iter()
        .position(|c| c == "linear_analysis_valid_until_s_x")
        .unwrap();
    let mut on_earth_ended = 0;
    for row in &table.rows {
        let (Cell::Num(g), Cell::Text(sch), Cell::Num(tilt), Cell::Num(h)) =
            (&row[0], &row[1], &row[2], &row[3])
        else {
            panic!("{row:?}")
        };
        let nav = gfins::navigation::Navigation {
            gravity_m_s2: (*g != 0.0).then_some(*g),
            schuler: sch == "true",
            initial_tilt_error_rad: *tilt,
            initial_angular_velocity_error_rad_s: 0.0,
        };
        let b = single_on(
            "hf",
            None,
            Some(*h),
            1.0,
            Record::new(20.0, 100.0).unwrap(),
            LeakageModel::FiniteRecord,
            None,
            &[1.0, 10.0],
            nav,
        );
        check_row(row, 4, &b, &format!("{row:?}"));
        if *g == 0.0 {
            assert_eq!(row[domains], Cell::Empty);
        } else if matches!(row[domains], Cell::Num(_)) {
            on_earth_ended += 1;
        }
    }
    // HF's tilt passes 0.1 rad within 100 s for every design on Earth.
    assert_eq!(on_earth_ended, 8);
}

#[test]
fn axes_are_parsed_and_multiplied_in_order() {
    let s = spec(
        "model = \"lf\"\nnoise_scale = 2.0\n[axes]\nnoise_scale = [1, 3]\n\
         half_size_m = { from = 0.1, to = 1000.0, points = 5, spacing = \"log\" }\n\
         duration_s = { from = 100.0, to = 200.0, points = 3 }\n",
    );
    assert_eq!(s.axes.len(), 3);
    assert_eq!(s.axes[0].0, "noise_scale");
    assert_eq!(s.axes[1].0, "half_size_m");
    let h: Vec<f64> = s.axes[1]
        .1
        .iter()
        .map(|v| match v {
            Value::Num(x) => *x,
            _ => panic!(),
        })
        .collect();
    for (got, want) in h.iter().zip([0.1, 1.0, 10.0, 100.0, 1000.0]) {
        assert!((got / want - 1.0).abs() < 1e-14, "{got} vs {want}");
    }
    assert_eq!(h[4], 1000.0);
    assert_eq!(
        s.axes[2].1,
        vec![Value::Num(100.0), Value::Num(150.0), Value::Num(200.0)]
    );
    assert_eq!(s.designs(), 2 * 5 * 3);
    // The last axis is fastest; the axis overrides the base value.
    let d = s.design(1);
    let get = |d: &[(String, Value)], k: &str| d.iter().find(|(n, _)| n == k).unwrap().1.clone();
    assert_eq!(get(&d, "duration_s"), Value::Num(150.0));
    assert_eq!(get(&d, "noise_scale"), Value::Num(1.0));
    let d = s.design(15);
    assert_eq!(get(&d, "noise_scale"), Value::Num(3.0));
    assert_eq!(get(&d, "half_size_m"), Value::Num(0.1));
    // Default τ and a sweep with no axes: one design.
    let s = spec("model = \"hf\"\n");
    assert_eq!(s.designs(), 1);
    assert_eq!(s.tau_s, vec![1.0, 10.0, 100.0]);
}

#[test]
fn sweep_output_is_identical_for_any_thread_count() {
    let s = spec(
        "model = \"lf\"\n[record]\nsample_rate_hz = 1.0\nduration_s = 3000.0\n[axes]\n\
         half_size_m = { from = 0.1, to = 1.0, points = 7, spacing = \"log\" }\n\
         noise_scale = [0.5, 1.0, 2.0]\n",
    );
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| run_sweep(&s, &quiet).unwrap())
    };
    let one = run(1);
    assert_eq!(one, run(2));
    assert_eq!(one.to_csv().unwrap(), run(3).to_csv().unwrap());
}

#[test]
fn bad_sweep_files_are_one_line_errors() {
    for (text, needles) in [
        ("[axes]\nnoise_scale = [1.0]\n", vec!["s.toml", "needs model"]),
        ("model = \"lf\"\n[axes]\nsize = [1.0]\n", vec!["s.toml:3: axes.size", "unknown axis"]),
        ("model = \"lf\"\n[axes]\nnoise_scale = []\n", vec!["s.toml:3: axes.noise_scale", "at least one"]),
        ("model = \"lf\"\n[axes]\nnoise_scale = [\"a\"]\n", vec!["axes.noise_scale", "expected numbers"]),
        ("model = \"lf\"\n[axes]\nmodel = [1.0]\n", vec!["axes.model", "expected strings"]),
        (
            "model = \"lf\"\n[axes]\nhalf_size_m = { from = 0.0, to = 1.0, points = 3, spacing = \"log\" }\n",
            vec!["axes.half_size_m", "log range needs from and to > 0"],
        ),
        (
            "model = \"lf\"\n[axes]\nhalf_size_m = { from = 0.1, to = 1.0, points = 3, spacing = \"cubic\" }\n",
            vec!["spacing", "\"cubic\""],
        ),
        (
            "model = \"lf\"\n[axes]\nhalf_size_m = { from = 0.1, to = 1.0 }\n",
            vec!["needs `points`"],
        ),
        ("model = \"lf\"\ncolour = \"red\"\n", vec!["s.toml:2", "unknown field `colour`"]),
        ("model = \"lf\"\n[outputs]\ntau_s = []\n", vec!["outputs.tau_s"]),
        ("model = 3\n", vec!["s.toml:1: model", "expected a string"]),
    ] {
        let err = parse_sweep(text, "s.toml").unwrap_err().to_string();
        assert!(!err.contains('\n'), "{err}");
        for n in needles {
            assert!(err.contains(n), "`{n}` not in: {err}");
        }
    }
    // Errors found while running name the design.
    let s = spec("model = \"lf\"\n[axes]\nnoise_scale = [1.0, -2.0]\n");
    let err = run_sweep(&s, &quiet).unwrap_err().to_string();
    assert!(
        err.contains("design 2 (noise_scale = -2)") && err.contains("noise_scale"),
        "{err}"
    );
    // Navigation parameters: checked per design, named.
    for (text, needles) in [
        (
            "model = \"lf\"\n[axes]\ngravity_m_s2 = [9.8, -1.0]\n",
            vec!["design 2 (gravity_m_s2 = -1)", "gravity_m_s2"],
        ),
        (
            "model = \"lf\"\n[axes]\nschuler = [\"maybe\"]\n",
            vec!["design 1", "schuler", "\"maybe\": use true or false"],
        ),
        (
            "model = \"lf\"\ngravity_m_s2 = 9.8\n[axes]\ninitial_tilt_error_rad = [0.5]\n",
            vec!["design 1", "initial_tilt_error_rad"],
        ),
    ] {
        let err = run_sweep(&spec(text), &quiet).unwrap_err().to_string();
        assert!(!err.contains('\n'), "{err}");
        for n in needles {
            assert!(err.contains(n), "`{n}` not in: {err}");
        }
    }
    let err = parse_sweep("model = \"lf\"\nschuler = 1\n", "s.toml")
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("s.toml:2: schuler") && err.contains("expected a string"),
        "{err}"
    );
    let s = spec("model = \"nope.toml\"\n");
    let err = run_sweep(&s, &quiet).unwrap_err().to_string();
    assert!(
        err.contains("design 1") && err.contains("nope.toml"),
        "{err}"
    );
}

#[test]
fn axes_keep_the_order_written_however_the_keys_are_spelled() {
    // Issue 27, class 10: a quoted key or an inline `axes = {...}` table came out in
    // alphabetical order, and a repeated τ repeated its column names.
    let names = |s: &SweepSpec| -> Vec<String> { s.axes.iter().map(|(k, _)| k.clone()).collect() };
    let want = ["noise_scale", "leakage", "half_size_m"];
    for text in [
        "model = \"lf\"\n[axes]\n\"noise_scale\" = [1.0, 2.0]\n'leakage' = [\"stationary\"]\n\
         half_size_m = [0.1]\n",
        "model = \"lf\"\naxes = { noise_scale = [1.0, 2.0], leakage = [\"stationary\"], \
         \"half_size_m\" = [0.1] }\n",
    ] {
        assert_eq!(names(&spec(text)), want, "{text}");
    }
    let e = parse_sweep(
        "model = \"lf\"\n[axes]\nnoise_scale = [1.0]\n[outputs]\ntau_s = [1.0, 10.0, 10]\n",
        "s.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("s.toml: outputs.tau_s") && e.contains("10 s is given twice"),
        "{e}"
    );
    // A quoted unknown axis is reported on its own line.
    let e = parse_sweep("model = \"lf\"\n[axes]\n\"noise\" = [1.0]\n", "s.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("s.toml:3: axes.noise") && e.contains("unknown axis"),
        "{e}"
    );
}

#[test]
fn a_scaled_motion_is_checked_after_scaling() {
    // Issue 27, class 5: motion_scale = 1e300 silently removed the motion and ~1e150 passed
    // the 1e100 amplitude limit; motion_scale without a motion was ignored. The paper's
    // motion (amplitudes ~1e-3) scaled by 1e104 and 1e200 is beyond the limit, named by design.
    let dir = tempfile::tempdir().unwrap();
    let motion = std::fs::read_to_string("models/motion-paper.toml").unwrap();
    std::fs::write(dir.path().join("m.toml"), motion).unwrap();
    let run = |text: &str| -> Result<gfins::sweep::SweepTable, gfins::Error> {
        let mut s = parse_sweep(text, "s.toml")?;
        s.dir = Some(dir.path().to_path_buf());
        run_sweep(&s, &quiet)
    };
    let base = "model = \"lf\"\nmotion = \"m.toml\"\n[record]\nsample_rate_hz = 1.0\n\
                duration_s = 400.0\n[axes]\n";
    for scale in ["1e104", "1e200"] {
        let e = run(&format!("{base}motion_scale = [1.0, {scale}]\n"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("design 2") && e.contains("motion_scale"), "{e}");
        assert!(e.contains("beyond 1e100"), "{e}");
    }
    let e = run("model = \"lf\"\n[axes]\nmotion_scale = [2.0]\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("motion_scale") && e.contains("has none"), "{e}");
    // A zero scale is the design at rest, and runs.
    assert!(run(&format!("{base}motion_scale = [0.0]\n")).is_ok());
}
