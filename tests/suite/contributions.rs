//! The noise budget by contributor: the contributions add up to the total, each contributor
//! alone equals the budget of that contributor as a model of its own, and the budget table.

use gfins::geometry::SensorArray;
use gfins::input::{load_model, parse_model};
use gfins::propagation::sources::SensorModels;
use gfins::propagation::{Contribution, ContributionKind};
use gfins::{predict, Axes, NoiseBudget, Record, Scenario};

use crate::util::assert_rel;

type Get = fn(&Contribution) -> &Option<Axes<Vec<f64>>>;
/// An output: its name, its total ASD and the contributors' PSDs, its total ADEV and the
/// contributors' Allan variances.
type Output<'a> = (&'a str, &'a Axes<Vec<f64>>, Get, &'a Axes<Vec<f64>>, Get);

/// Every contribution's PSD adds up to the total's bin by bin, and its Allan variance to
/// the total's τ by τ, to `tol` of the total (the total is computed by the engine's own
/// sums, the contributions term by term: only rounding separates them).
fn assert_adds_up(what: &str, b: &NoiseBudget, tol: f64) {
    let outputs: [Output<'_>; 3] = [
        (
            "linear acceleration",
            &b.linear_acceleration_asd,
            |c| &c.linear_acceleration_psd,
            &b.linear_acceleration_adev,
            |c| &c.linear_acceleration_avar,
        ),
        (
            "angular acceleration",
            &b.angular_acceleration_asd,
            |c| &c.angular_acceleration_psd,
            &b.angular_acceleration_adev,
            |c| &c.angular_acceleration_avar,
        ),
        (
            "angular velocity",
            &b.angular_velocity_asd,
            |c| &c.angular_velocity_psd,
            &b.angular_velocity_adev,
            |c| &c.angular_velocity_avar,
        ),
    ];
    assert!(!b.contributions.is_empty(), "{what}: no contributions");
    for (name, asd, psd_of, adev, avar_of) in outputs {
        for a in 0..3 {
            for (total, get, grid) in [(asd, psd_of, "bin"), (adev, avar_of, "tau")] {
                let t = total.get(a);
                for i in 0..t.len() {
                    let sum: f64 = b
                        .contributions
                        .iter()
                        .filter_map(|c| get(c).as_ref().map(|v| v.get(a)[i]))
                        .sum();
                    assert_rel(
                        &format!("{what}: {name} axis {a} {grid} {i}"),
                        sum,
                        t[i] * t[i],
                        tol,
                    );
                }
            }
        }
    }
}

fn kinds(b: &NoiseBudget) -> Vec<ContributionKind> {
    b.contributions.iter().map(|c| c.kind).collect()
}

#[test]
fn contributions_add_up_to_the_total() {
    let (lf, hf) = (
        load_model("lf".as_ref()).unwrap(),
        load_model("hf".as_ref()).unwrap(),
    );
    let cube = SensorArray::cube(0.25).unwrap();
    let b = predict(&lf, &cube, &Scenario::new(lf.record().unwrap())).unwrap();
    assert_adds_up("lf", &b, 1e-9);
    assert_eq!(
        kinds(&b),
        [
            ContributionKind::Direct,
            ContributionKind::Direct,
            ContributionKind::Leakage
        ]
    );
    // The leakage's bound alone: at the record's end, where the direct part is ~1 % of the
    // total in amplitude (the excess's alone, 5e1 m against 6e3 m), it is the total's bound
    // to well within 1 %; at 60 s, where the direct part dominates, far below it.
    let leak = b
        .contributions
        .iter()
        .find(|c| c.kind == ContributionKind::Leakage)
        .unwrap();
    let lp = leak
        .position_error_p95_m
        .as_ref()
        .expect("the cube's leakage bound");
    let n = b.time_s.len();
    assert_rel(
        "leakage alone at the end",
        lp.x[n - 1],
        b.position_error_p95_m.x[n - 1],
        1e-2,
    );
    let i60 = b.time_s.partition_point(|&t| t < 60.0);
    assert!(lp.x[i60] < 0.1 * b.position_error_p95_m.x[i60]);
    // Banded spectra: the bands' plain means keep the sums.
    assert_adds_up("lf, 64 bands", &b.clone().banded(64), 1e-9);
    let b = predict(&hf, &cube, &Scenario::new(hf.record().unwrap())).unwrap();
    assert_adds_up("hf", &b, 1e-9);
    // A hybrid array: LF on three sensors, HF on three; the leakage's cross term is a
    // contributor of its own.
    let hybrid = SensorModels {
        models: vec![lf.clone(), hf.clone()],
        of_sensor: vec![1, 0, 0, 1, 0, 1],
    };
    let settings = Scenario::new(Record::new(1.0, 2000.0).unwrap());
    let b = hybrid.predict(&cube, &settings).unwrap();
    assert_adds_up("hybrid", &b, 1e-9);
    assert_eq!(
        b.contributions
            .iter()
            .filter(|c| c.kind == ContributionKind::LeakageCross)
            .count(),
        1
    );
    assert_eq!(
        b.contributions
            .iter()
            .filter(|c| c.kind == ContributionKind::Direct)
            .count(),
        4,
        "two components of two models"
    );
    // Motion, gravity and initial errors.
    let motion = gfins::input::load_motion("models/motion-paper.toml".as_ref()).unwrap();
    let mut s = Scenario::new(lf.record().unwrap());
    s.motion = Some(motion);
    s.navigation = gfins::navigation::Navigation {
        initial_angular_velocity_error_rad_s: 1e-6,
        initial_tilt_error_rad: 1e-5,
        ..gfins::navigation::Navigation::on_earth()
    };
    let b = predict(&lf, &cube, &s).unwrap();
    assert_adds_up("lf, motion, gravity, initial errors", &b, 1e-9);
    for k in [
        ContributionKind::Motion,
        ContributionKind::InitialRateCross,
        ContributionKind::InitialErrors,
        ContributionKind::GravityTilt,
    ] {
        assert!(kinds(&b).contains(&k), "{k:?} missing: {:?}", kinds(&b));
    }
    // Its budget at a τ and a time: the shares of every Allan variance add up to 1.
    let tau = b.tau_s[b.tau_s.len() / 2];
    let at = b.budget_at(Some(tau), Some(30.0)).unwrap();
    for output in ["linear_acceleration_adev", "angular_velocity_adev"] {
        for axis in ["x", "y", "z"] {
            let shares: f64 = at
                .lines
                .iter()
                .filter(|l| l.output == output && l.axis == axis && l.kind != "total")
                .map(|l| l.share)
                .sum();
            assert_rel(&format!("{output} {axis} shares"), shares, 1.0, 1e-12);
        }
    }
    assert!(at.lines.iter().any(|l| l.kind == "gravity_tilt"));
    // The tilt's contributor is the budget's tilt path on x and y.
    let tilt = b
        .contributions
        .iter()
        .find(|c| c.kind == ContributionKind::GravityTilt)
        .unwrap();
    let t = tilt.position_error_p95_m.as_ref().unwrap();
    assert_eq!(&t.x, &b.position_error_tilt_p95_m.as_ref().unwrap().x);
    // A datasheet model: each IEEE 952 coefficient is a contributor of its own.
    let ds = parse_model(
        "name = \"datasheet\"\nprovenance = \"test\"\n[record]\nsample_rate_hz = 10.0\n\
         duration_s = 2000.0\n[[term]]\nkind = \"ieee952\"\nrandom_walk = \"25 ug/sqrt(Hz)\"\n\
         bias_instability_adev = \"3.6 ug\"\nrate_random_walk = \"1e-6 m/s^2/sqrt(s)\"\n",
        "datasheet.toml",
        None,
    )
    .unwrap();
    let b = predict(&ds, &cube, &Scenario::new(ds.record().unwrap())).unwrap();
    assert_adds_up("IEEE 952", &b, 1e-9);
    let direct: Vec<&str> = b
        .contributions
        .iter()
        .filter(|c| c.kind == ContributionKind::Direct)
        .map(|c| c.name.as_str())
        .collect();
    assert_eq!(direct.len(), 3, "{direct:?}");
    // Common mode: a fraction of the excess shared by every sensor.
    let text = std::fs::read_to_string("models/lf.toml").unwrap().replace(
        "exponent = -2.03",
        "exponent = -2.03\ncommon_mode_fraction = 0.5",
    );
    let cm = parse_model(&text, "lf-cm.toml", None).unwrap();
    let b = predict(&cm, &cube, &Scenario::new(cm.record().unwrap())).unwrap();
    assert_adds_up("common mode", &b, 1e-9);
    assert!(b
        .contributions
        .iter()
        .any(|c| c.common_mode && c.kind == ContributionKind::Direct));
}

#[test]
fn a_component_alone_is_the_budget_of_that_component() {
    // LF's two components, read-out floor (white) and excess (red): each direct contributor
    // against the budget of a model of that term alone, prepared on its own (its own grid
    // spectra, quadratures and navigation kernels). Its Allan variances and direct bounds
    // come from the same quadrature of the same term: to 1e-9. Its spectrum is the
    // expected Hann periodogram on the whole model's mask of bins integrated in full,
    // which a one-term model chooses by its own shape: where one integrates a bin in full
    // and the other applies the second-order form, they differ by the form's error, below
    // 1e-5 of the bin (windowed.rs).
    let lf = load_model("lf".as_ref()).unwrap();
    let text = std::fs::read_to_string("models/lf.toml").unwrap();
    let (head, terms) = text.split_once("[[term]]").unwrap();
    let term_texts: Vec<String> = terms
        .split("[[term]]")
        .map(|t| format!("{head}[[term]]{t}"))
        .collect();
    let cube = SensorArray::cube(0.25).unwrap();
    for nav in [
        gfins::navigation::Navigation::default(),
        gfins::navigation::Navigation::on_earth(),
    ] {
        let mut s = Scenario::new(Record::new(1.0, 2000.0).unwrap());
        s.navigation = nav;
        let b = predict(&lf, &cube, &s).unwrap();
        for (text, name) in term_texts.iter().zip(["read-out floor", "excess"]) {
            let one = parse_model(text, "one.toml", None).unwrap();
            let alone = predict(&one, &cube, &s).unwrap();
            let c = b.contributions.iter().find(|c| c.name == name).unwrap();
            for a in 0..3 {
                let avar = c.linear_acceleration_avar.as_ref().unwrap().get(a);
                let direct_avar = |i: usize| {
                    // The one-term model's ADEV includes its leakage: take its direct part
                    // from its own contributions.
                    alone
                        .contributions
                        .iter()
                        .find(|c| c.kind == ContributionKind::Direct)
                        .unwrap()
                        .linear_acceleration_avar
                        .as_ref()
                        .unwrap()
                        .get(a)[i]
                };
                for i in 0..avar.len() {
                    assert_rel(&format!("{name} avar {i}"), avar[i], direct_avar(i), 1e-9);
                }
                let w = c.angular_velocity_avar.as_ref().unwrap().get(a);
                for i in 0..w.len() {
                    // The cube's angular rows have no leakage: the whole deviation.
                    assert_rel(
                        &format!("{name} angular velocity avar {i}"),
                        w[i],
                        alone.angular_velocity_adev.get(a)[i].powi(2),
                        1e-9,
                    );
                }
                let p = c.position_error_p95_m.as_ref().unwrap().get(a);
                let o = c.orientation_error_p95_rad.as_ref().unwrap().get(a);
                for i in 0..p.len() {
                    assert_rel(
                        &format!("{name} position {i} {nav:?}"),
                        p[i],
                        alone.position_error_direct_p95_m.get(a)[i],
                        1e-9,
                    );
                    assert_rel(
                        &format!("{name} orientation {i} {nav:?}"),
                        o[i],
                        alone.orientation_error_p95_rad.get(a)[i],
                        1e-9,
                    );
                }
                let psd = c.linear_acceleration_psd.as_ref().unwrap().get(a);
                for i in 0..psd.len() {
                    assert_rel(
                        &format!("{name} psd {i}"),
                        psd[i],
                        alone.linear_acceleration_direct_asd.get(a)[i].powi(2),
                        1e-5,
                    );
                }
            }
        }
    }
}

#[test]
fn the_budget_at_a_tau_shares_the_allan_variance() {
    let lf = load_model("lf".as_ref()).unwrap();
    let b = predict(
        &lf,
        &SensorArray::cube(0.25).unwrap(),
        &Scenario::new(lf.record().unwrap()),
    )
    .unwrap();
    let at = b.budget_at(Some(100.0), Some(60.0)).unwrap();
    let i = b.tau_s.iter().position(|&t| t == 100.0).unwrap();
    for output in ["linear_acceleration_adev", "angular_velocity_adev"] {
        let lines: Vec<_> = at
            .lines
            .iter()
            .filter(|l| l.output == output && l.axis == "x")
            .collect();
        assert_eq!(lines[0].kind, "total");
        let total = match output {
            "linear_acceleration_adev" => b.linear_acceleration_adev.x[i],
            _ => b.angular_velocity_adev.x[i],
        };
        assert_eq!(lines[0].value, total);
        let shares: f64 = lines[1..].iter().map(|l| l.share).sum();
        assert_rel(output, shares, 1.0, 1e-12);
        // Largest first.
        for w in lines[1..].windows(2) {
            assert!(w[0].value.abs() >= w[1].value.abs());
        }
    }
    // At 100 s on LF's record the leakage dominates the linear acceleration (the paper's
    // Figure 5: it crosses the direct term near 5 mHz).
    let top = at
        .lines
        .iter()
        .find(|l| l.output == "linear_acceleration_adev" && l.kind != "total")
        .unwrap();
    assert_eq!(top.kind, "leakage");
    // The position at 60 s: between output times, log-log interpolated; the total's line is
    // the budget's bound there.
    let p = at
        .lines
        .iter()
        .find(|l| l.output == "position_error_p95_m" && l.axis == "x")
        .unwrap();
    let j = b.time_s.partition_point(|&t| t < 60.0);
    let (lo, hi) = (b.position_error_p95_m.x[j - 1], b.position_error_p95_m.x[j]);
    assert!(p.value > lo.min(hi) && p.value < lo.max(hi), "{}", p.value);
    let e = b.budget_at(Some(123.0), None).unwrap_err().to_string();
    assert!(e.contains("budget_at_tau_s"), "{e}");
    let e = b.budget_at(None, Some(1e9)).unwrap_err().to_string();
    assert!(e.contains("budget_at_time_s"), "{e}");
}

#[cfg(feature = "cli")]
mod cli {
    use crate::cli::{fails, succeeds};

    #[test]
    fn predict_writes_the_budget_at_a_tau_and_a_time() {
        let csv = succeeds(&[
            "predict",
            "lf",
            "--budget-at-tau",
            "100",
            "--budget-at-time",
            "60",
            "--format",
            "csv",
        ]);
        let mut r = csv::Reader::from_reader(csv.as_bytes());
        let head: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
        assert_eq!(
            head,
            [
                "output",
                "axis",
                "contributor",
                "kind",
                "at_name",
                "at",
                "value",
                "unit",
                "share"
            ]
        );
        let rows: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
        let of = |output: &str, axis: &str| -> Vec<&csv::StringRecord> {
            rows.iter()
                .filter(|x| &x[0] == output && &x[1] == axis)
                .collect()
        };
        let json: serde_json::Value =
            serde_json::from_str(&succeeds(&["predict", "lf", "--format", "json"])).unwrap();
        let taus: Vec<f64> = serde_json::from_value(json["tau_s"].clone()).unwrap();
        let i = taus.iter().position(|&t| t == 100.0).unwrap();
        for (output, key) in [
            ("linear_acceleration_adev", "linear_acceleration_adev"),
            ("angular_velocity_adev", "angular_velocity_adev"),
        ] {
            let lines = of(output, "y");
            assert_eq!(&lines[0][3], "total");
            let total: f64 = lines[0][6].parse().unwrap();
            assert_eq!(total, json[key]["y"][i].as_f64().unwrap(), "{output}");
            let shares: f64 = lines[1..]
                .iter()
                .map(|l| l[8].parse::<f64>().unwrap())
                .sum();
            assert!((shares - 1.0).abs() < 1e-12, "{output}: shares {shares}");
        }
        assert_eq!(
            of("position_error_p95_m", "z")[0][5]
                .parse::<f64>()
                .unwrap(),
            60.0
        );
        let table = succeeds(&["predict", "lf", "--budget-at-tau", "100"]);
        assert!(
            table.contains("linear_acceleration_adev x at tau_s = 100 s")
                && table.contains("leakage"),
            "{table}"
        );
        // A τ outside the record, a time outside the output times, an IMU format.
        fails(
            &["predict", "lf", "--budget-at-tau", "1e6"],
            &["--budget-at-tau", "[1/fs, T/2]"],
        );
        fails(
            &["predict", "lf", "--budget-at-time", "1e9"],
            &["--budget-at-time", "outside the output times"],
        );
        fails(
            &[
                "predict",
                "lf",
                "--budget-at-tau",
                "10",
                "--format",
                "kalibr",
            ],
            &["--format kalibr", "table, json or csv"],
        );
    }

    #[cfg(feature = "charts")]
    #[test]
    fn plot_predict_draws_the_budget_by_contributor() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("b.svg");
        let o = out.to_str().unwrap();
        succeeds(&["plot", "predict", "lf", "--budget", "-o", o]);
        let svg = std::fs::read_to_string(&out).unwrap();
        // The total and every contributor in the legend.
        for name in ["total", "leakage", "excess", "read-out floor"] {
            assert!(svg.contains(name), "{name} missing");
        }
        fails(
            &["plot", "predict", "lf", "hf", "--budget", "-o", o],
            &["--budget", "one model and one array"],
        );
    }
}

/// `a` and `b` (two budgets as JSON) are equal: every number to `tol` relative (of the
/// larger, or exactly 0 for both), everything else exactly.
fn assert_json_close(
    what: &str,
    path: &str,
    a: &serde_json::Value,
    b: &serde_json::Value,
    tol: f64,
) {
    use serde_json::Value;
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let (kx, ky): (Vec<_>, Vec<_>) = (x.keys().collect(), y.keys().collect());
            assert_eq!(kx, ky, "{what}: keys of {path}");
            for (k, v) in x {
                assert_json_close(what, &format!("{path}.{k}"), v, &y[k], tol);
            }
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{what}: length of {path}");
            for (i, (u, v)) in x.iter().zip(y).enumerate() {
                assert_json_close(what, &format!("{path}[{i}]"), u, v, tol);
            }
        }
        (Value::Number(x), Value::Number(y)) => {
            let (u, v) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            let scale = u.abs().max(v.abs());
            assert!(
                (u - v).abs() <= tol * scale,
                "{what}: {path}: {u:e} against {v:e}"
            );
        }
        _ => assert_eq!(a, b, "{what}: {path}"),
    }
}

/// The budget made on bands ([`gfins::Predictor::budget_with_options`], each spectrum summed
/// band by band as it is made) is the budget on every bin averaged onto the same bands
/// ([`NoiseBudget::banded`]): its spectra and contributions to 1e-12 (the bands' means of the
/// PSD against the means of the ASD squared: rounding only), every other field exactly; and
/// its contributions still add up to the total band by band. On lf, hf, a hybrid array and a
/// case with motion, gravity and initial errors.
#[test]
fn a_budget_made_on_bands_is_the_banded_budget() {
    use gfins::propagation::bands::FrequencyPoints;
    let (lf, hf) = (
        load_model("lf".as_ref()).unwrap(),
        load_model("hf".as_ref()).unwrap(),
    );
    let cube = SensorArray::cube(0.25).unwrap();
    let motion = gfins::input::load_motion("models/motion-paper.toml".as_ref()).unwrap();
    let mut moving = Scenario::new(lf.record().unwrap());
    moving.motion = Some(motion);
    moving.navigation = gfins::navigation::Navigation {
        initial_angular_velocity_error_rad_s: 1e-6,
        initial_tilt_error_rad: 1e-5,
        ..gfins::navigation::Navigation::on_earth()
    };
    let cases: Vec<(&str, SensorModels, Scenario)> = vec![
        (
            "lf",
            SensorModels::uniform(&lf, 6),
            Scenario::new(lf.record().unwrap()),
        ),
        (
            "hf",
            SensorModels::uniform(&hf, 6),
            Scenario::new(hf.record().unwrap()),
        ),
        (
            "hybrid",
            SensorModels {
                models: vec![lf.clone(), hf.clone()],
                of_sensor: vec![1, 0, 0, 1, 0, 1],
            },
            Scenario::new(Record::new(1.0, 2000.0).unwrap()),
        ),
        (
            "lf, motion, gravity, initial errors",
            SensorModels::uniform(&lf, 6),
            moving,
        ),
    ];
    for (what, models, scenario) in cases {
        let engine = gfins::Predictor::with_models(&models.models, &scenario).unwrap();
        let design = models.design(cube.clone());
        let full = engine.budget_of(&design).unwrap();
        for points in [64usize, 700] {
            let what = format!("{what}, {points} bands");
            let options = gfins::BudgetOptions {
                contributions: true,
                frequency_points: FrequencyPoints::Bands(points),
            };
            let made = engine.budget_with_options(&design, options).unwrap();
            assert!(made.frequency_hz.len() <= points, "{what}");
            assert!(made.frequency_band_lower_hz.is_some(), "{what}");
            assert_adds_up(&what, &made, 1e-9);
            let expected = serde_json::to_value(full.clone().banded(points)).unwrap();
            let got = serde_json::to_value(&made).unwrap();
            assert_json_close(&what, "", &got, &expected, 1e-12);
            // The totals alone are the same totals.
            let totals = engine
                .budget_with_options(
                    &design,
                    gfins::BudgetOptions {
                        contributions: false,
                        ..options
                    },
                )
                .unwrap();
            assert!(totals.contributions.is_empty());
            assert_eq!(
                totals.linear_acceleration_asd, made.linear_acceleration_asd,
                "{what}"
            );
            assert_eq!(
                totals.angular_velocity_asd, made.angular_velocity_asd,
                "{what}"
            );
        }
        // Every bin: the budget itself, to the bit.
        let all = engine
            .budget_with_options(&design, gfins::BudgetOptions::default())
            .unwrap();
        assert_eq!(
            serde_json::to_string(&all).unwrap(),
            serde_json::to_string(&full).unwrap(),
            "{what}: every bin"
        );
    }
}
