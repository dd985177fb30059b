//! Navigation on Earth (issue 12): gravity–tilt coupling, the Schuler loop, initial-condition
//! errors — closed forms, and the engine against the simulator.

use gfins::check::{check, ADEV_TOLERANCE, PSD_TOLERANCE};
use gfins::geometry::SensorArray;
use gfins::input::load_model;
use gfins::navigation::{Navigation, EARTH_RADIUS_M, STANDARD_GRAVITY_M_S2};
use gfins::propagation::P95_FACTOR;
use gfins::simulate::{simulate, SimulationSettings};
use gfins::{predict, AccelerometerModel, LeakageModel, Record, Scenario};

use crate::util::{assert_rel, rel, skew9};

fn quiet(_: usize) {}

const G: f64 = STANDARD_GRAVITY_M_S2;

fn settings(record: Record, nav: Navigation) -> Scenario {
    let mut s = Scenario::new(record);
    s.navigation = nav;
    s
}

fn flat_gravity() -> Navigation {
    Navigation {
        schuler: false,
        ..Navigation::on_earth()
    }
}

#[test]
fn white_noise_position_follows_the_t3_and_t7_laws() {
    // Cube ℓ = 0.25 m, white one-sided PSD G₀ (ASD 1e-6): the linear channel P_aa·G₀ = G₀/2
    // gives Var = (G₀/2)/2·t³/3; the tilt channel, angular acceleration P_ωω·G₀ = 8G₀ double
    // integrated into θ and, times g, double integrated into position: g²·(8G₀)/2·t⁷/252.
    // The band limit fs/2 = 50 Hz changes the double integrals by O(1/(fs·t)) (< 1e-3 from
    // t = 5 s): 1 %.
    let g0: f64 = 1e-12;
    let m = AccelerometerModel::white(g0.sqrt()).unwrap();
    let cube = SensorArray::cube(0.25).unwrap();
    let record = Record::new(100.0, 200.0).unwrap();
    let earth = predict(&m, &cube, &settings(record, flat_gravity())).unwrap();
    let plain = predict(&m, &cube, &Scenario::new(record)).unwrap();
    let schuler = predict(&m, &cube, &settings(record, Navigation::on_earth())).unwrap();
    let mut checked = 0;
    for (i, &t) in earth.time_s.iter().enumerate() {
        if t < 5.0 {
            continue;
        }
        let lin = 0.5 * g0 / 2.0 * t.powi(3) / 3.0;
        let tilt = G * G * 8.0 * g0 / 2.0 * t.powi(7) / 252.0;
        let sd = |v: f64| v / P95_FACTOR;
        assert_rel(
            "flat x",
            sd(earth.position_error_p95_m.x[i]),
            (lin + tilt).sqrt(),
            0.01,
        );
        assert_rel(
            "flat y",
            sd(earth.position_error_p95_m.y[i]),
            (lin + tilt).sqrt(),
            0.01,
        );
        let tp = earth.position_error_tilt_p95_m.as_ref().unwrap();
        assert_rel("tilt part", sd(tp.x[i]), tilt.sqrt(), 0.01);
        assert_rel(
            "vertical",
            sd(earth.position_error_direct_p95_m.z[i]),
            lin.sqrt(),
            0.01,
        );
        assert_rel(
            "no gravity",
            sd(plain.position_error_p95_m.x[i]),
            lin.sqrt(),
            0.01,
        );
        // The figure: at 100 s, 0.3 mm against 12 m.
        if (t - 100.0).abs() < 2.0 {
            assert!((lin.sqrt() - 2.9e-4).abs() < 0.1e-4 && (tilt.sqrt() - 12.4).abs() < 0.1);
        }
        // With the Schuler loop the response s₃ = v³/6 − ω_s²v⁵/120 + … is lower by at most
        // (ω_s t)²/20 relative (≤ 3e-3 here), never higher.
        let ws2t2 = G / EARTH_RADIUS_M * t * t;
        let (sx, fx) = (
            schuler.position_error_p95_m.x[i],
            earth.position_error_p95_m.x[i],
        );
        assert!(
            sx <= fx && rel(sx, fx) <= ws2t2 / 20.0,
            "schuler t={t}: {sx} {fx}"
        );
        // Orientation is the double integral of angular acceleration either way.
        assert_rel(
            "orientation",
            earth.orientation_error_p95_rad.y[i],
            plain.orientation_error_p95_rad.y[i],
            1e-9,
        );
        checked += 1;
    }
    assert!(checked > 20);
    assert_eq!(earth.inputs.gravity_m_s2, Some(G));
    assert!(!earth.inputs.schuler && schuler.inputs.schuler);
    assert!(plain.position_error_tilt_p95_m.is_none());
}

#[test]
fn initial_tilt_error_grows_as_g_sigma_t2_over_2_and_schuler_bounds_it() {
    // Negligible noise (ASD 1e-15): the initial tilt σ alone. Flat: x = gθ₀t²/2, θ = θ₀;
    // Schuler: x = gθ₀(1 − cos ω_s t)/ω_s², θ = θ₀cos ω_s t. The bound is 1.96·σ·|response|
    // (1e-6: the noise adds < 1e-12).
    let m = AccelerometerModel::white(1e-15).unwrap();
    let cube = SensorArray::cube(0.25).unwrap();
    let record = Record::new(0.5, 20000.0).unwrap();
    let sigma = 1e-3;
    let with = |nav: Navigation| Navigation {
        initial_tilt_error_rad: sigma,
        ..nav
    };
    let flat = predict(&m, &cube, &settings(record, with(flat_gravity()))).unwrap();
    let earth = predict(&m, &cube, &settings(record, with(Navigation::on_earth()))).unwrap();
    let ws = (G / EARTH_RADIUS_M).sqrt();
    for (i, &t) in flat.time_s.iter().enumerate() {
        if t < 10.0 {
            continue;
        }
        assert_rel(
            "flat",
            flat.position_error_p95_m.x[i],
            P95_FACTOR * G * sigma * t * t / 2.0,
            1e-6,
        );
        assert_rel(
            "flat tilt",
            flat.orientation_error_p95_rad.x[i],
            P95_FACTOR * sigma,
            1e-6,
        );
        let x = G * sigma * (1.0 - (ws * t).cos()) / (ws * ws);
        assert_rel(
            "schuler",
            earth.position_error_p95_m.y[i],
            P95_FACTOR * x,
            1e-6,
        );
        let th = P95_FACTOR * sigma * (ws * t).cos().abs();
        assert!(
            (earth.orientation_error_p95_rad.y[i] - th).abs() <= 1e-6 * P95_FACTOR * sigma,
            "tilt t={t}"
        );
        // The vertical has none of the first-order tilt (flat: the noise alone), and its
        // second-order term `−(g/2)(θx₀² + θy₀²)·t²/2 = −(gσ²t²/4)·χ²₂`, whose 95 % point is
        // `gσ²t²·ln 20/2` (measured within 3e-6).
        assert!(flat.position_error_direct_p95_m.z[i] < 1e-6 * x);
        assert_rel(
            "vertical, second order",
            flat.position_error_p95_m.z[i],
            G * sigma * sigma * t * t * 20f64.ln() / 2.0,
            1e-4,
        );
        let mean = flat.position_error_mean_m.as_ref().unwrap();
        assert_rel(
            "its mean",
            mean.z[i],
            -G * sigma * sigma * t * t / 2.0,
            1e-4,
        );
    }
    // The Schuler loop bounds the tilt's position error at 2gθ₀/ω_s² (≈ 12.7 km per mrad).
    let most = earth
        .position_error_p95_m
        .x
        .iter()
        .fold(0.0f64, |a, &b| a.max(b));
    assert!(most <= P95_FACTOR * 2.0 * G * sigma / (ws * ws) * (1.0 + 1e-9));
}

#[test]
fn initial_rate_error_integrates_into_orientation_and_position() {
    // A constant initial rate error σ per axis: θ_z = Ω₀t (yaw), θ_x,y = Ω₀ sin(ω_s t)/ω_s
    // with the Schuler loop, and the flat position gΩ₀t³/6. For the cube the bias
    // Ω₀ᵀM_xΩ₀ = ℓΩ₀_yΩ₀_z has second moment ℓ²σ⁴ (adds (ℓσ²t²/2)² to x's variance).
    let m = AccelerometerModel::white(1e-15).unwrap();
    let l = 0.25;
    let cube = SensorArray::cube(l).unwrap();
    let record = Record::new(1.0, 4000.0).unwrap();
    let sigma = 2e-4;
    let nav = Navigation {
        initial_angular_velocity_error_rad_s: sigma,
        ..flat_gravity()
    };
    let b = predict(&m, &cube, &settings(record, nav)).unwrap();
    let no_g = predict(
        &m,
        &cube,
        &settings(
            record,
            Navigation {
                initial_angular_velocity_error_rad_s: sigma,
                ..Default::default()
            },
        ),
    )
    .unwrap();
    let schuler = predict(
        &m,
        &cube,
        &settings(
            record,
            Navigation {
                initial_angular_velocity_error_rad_s: sigma,
                ..Navigation::on_earth()
            },
        ),
    )
    .unwrap();
    let ws = (G / EARTH_RADIUS_M).sqrt();
    for (i, &t) in b.time_s.iter().enumerate() {
        if t < 10.0 {
            continue;
        }
        assert_rel(
            "yaw",
            b.orientation_error_p95_rad.z[i],
            P95_FACTOR * sigma * t,
            1e-6,
        );
        let bias = l * sigma * sigma * t * t / 2.0;
        let pos = ((G * sigma * t.powi(3) / 6.0).powi(2) + bias * bias).sqrt();
        assert_rel(
            "position",
            b.position_error_p95_m.x[i],
            P95_FACTOR * pos,
            1e-6,
        );
        assert_rel(
            "bias only",
            no_g.position_error_p95_m.x[i],
            P95_FACTOR * bias,
            1e-6,
        );
        let tilt = sigma * ((ws * t).sin() / ws).abs();
        assert!(
            (schuler.orientation_error_p95_rad.x[i] - P95_FACTOR * tilt).abs()
                <= 1e-6 * P95_FACTOR * sigma * t
        );
    }
}

#[test]
fn simulated_initial_tilt_error_matches_g_sigma_t2_over_2() {
    // The simulator draws θ₀ ~ N(0, σ²) per run and axis: the 95th percentile of |x| over
    // 1000 runs is 1.96·gσt²/2 with an SE of 3 % (position_and_orientation_spread_of_white_noise):
    // 12 % (4 SE). Every time shares the runs, so x and y are checked at one time each.
    let m = AccelerometerModel::white(1e-12).unwrap();
    let mut s = SimulationSettings::new(Record::new(10.0, 100.0).unwrap());
    s.runs = 1000;
    s.seed = 9;
    s.navigation = Navigation {
        initial_tilt_error_rad: 1e-3,
        ..flat_gravity()
    };
    let r = simulate(&m, &SensorArray::cube(0.25).unwrap(), &s, &quiet).unwrap();
    let i = r.time_s.len() - 1;
    let t = r.time_s[i];
    let want = 1.96 * G * 1e-3 * t * t / 2.0;
    assert!(
        rel(r.position_error_p95_m.x[i], want) < 0.12,
        "{} vs {want}",
        r.position_error_p95_m.x[i]
    );
    assert!(rel(r.position_error_p95_m.y[i], want) < 0.12);
    assert!(rel(r.orientation_error_p95_rad.x[i], 1.96e-3) < 0.12);
    // Same noise with and without: the streams of the initial errors are their own.
    let mut plain = s.clone();
    plain.navigation = Default::default();
    let p = simulate(&m, &SensorArray::cube(0.25).unwrap(), &plain, &quiet).unwrap();
    let mut lin = s.clone();
    lin.linearized = true;
    let l = simulate(&m, &SensorArray::cube(0.25).unwrap(), &lin, &quiet).unwrap();
    assert_eq!(p.linear_acceleration_adev, l.linear_acceleration_adev);
    // The strapdown navigator's sensors read gravity too: its linear-acceleration error is
    // the estimate of g·ẑ + noise minus g·ẑ, which f64 rounds at ulp(9.8) = 1.8e-15 against a
    // per-sample error of ~3e-12 here (a few 1e-4 per sample, averaged down over the record).
    assert!(r.inputs.strapdown && !l.inputs.strapdown);
    for a in 0..3 {
        for (x, y) in r
            .linear_acceleration_adev
            .get(a)
            .iter()
            .zip(p.linear_acceleration_adev.get(a))
        {
            assert!(rel(*x, *y) < 1e-5, "axis {a}: {x} against {y}");
        }
    }
}

/// A large initial tilt through the strapdown simulator, hand-computed: θ₀ ~ N(0, σ²) on x
/// and y (σ = 0.05 rad), no noise to speak of, flat Earth. The navigator resolves g·ẑ through
/// Exp([θ₀]×), so its vertical reads g·cos|θ₀| and `|δz| = g(1 − cos|θ₀|)t²/2` exactly, a
/// monotone function of |θ₀|² ~ σ²χ²₂: its median and 95th percentile are at
/// `|θ₀| = σ√(2 ln 2)` and `σ√(2 ln 20)`. The error equations (`linearized`) have no such
/// term: their vertical is the noise alone. 2000 runs: the sample quantiles of χ²₂ have a
/// relative standard error of 3.2 % (median) and 3.3 % (95 %); tolerance 12 % (≈ 4 SE).
#[test]
fn strapdown_vertical_reads_g_cos_theta_under_a_large_initial_tilt() {
    let m = AccelerometerModel::white(1e-12).unwrap();
    let mut s = SimulationSettings::new(Record::new(10.0, 100.0).unwrap());
    s.runs = 2000;
    s.seed = 4;
    let sigma = 0.05;
    s.navigation = Navigation {
        initial_tilt_error_rad: sigma,
        ..flat_gravity()
    };
    let cube = SensorArray::cube(0.25).unwrap();
    let r = simulate(&m, &cube, &s, &quiet).unwrap();
    let i = r.time_s.len() - 1;
    let t = r.time_s[i];
    let dz = |q: f64| G * (1.0 - (sigma * (2.0 * q).sqrt()).cos()) * t * t / 2.0;
    let (p50, p95) = (dz(2f64.ln()), dz(20f64.ln()));
    assert!(
        rel(r.position_error_p50_m.z[i], p50) < 0.12,
        "{} vs {p50}",
        r.position_error_p50_m.z[i]
    );
    assert!(
        rel(r.position_error_p95_m.z[i], p95) < 0.12,
        "{} vs {p95}",
        r.position_error_p95_m.z[i]
    );
    s.linearized = true;
    let l = simulate(&m, &cube, &s, &quiet).unwrap();
    assert!(l.position_error_p95_m.z[i] < 1e-6 * p95);
    // The horizontal is first order in both: `g·(sin|θ|/|θ|)·θ_y` against `g·θ_y`, and
    // sin|θ|/|θ| > 0.995 for |θ| < 3.5σ.
    assert!(rel(r.position_error_p95_m.x[i], l.position_error_p95_m.x[i]) < 1e-2);
}

/// predict's second-order tilt mean and domain against closed forms on the white cube (ASD
/// √G₀ = 1e-6, fs 10 Hz, T 1000 s, flat Earth): the tilt variance per axis `4G₀t³/3` (the
/// angular-acceleration PSD 8G₀ double integrated), so the vertical mean is
/// `−(g/2)·∫∫ 8G₀u³/3 = −gG₀t⁵/15`, to 2e-3 from 50 s (the band limit at fs/2 changes the
/// tilt variance by O(1/(fs·t)): 5e-3 at 10 s; the log-log interpolation between output
/// times is exact for a power law; the trapezoid on 4096 steps); the linear vertical 95 % bound
/// is `1.96·√(G₀t³/12)`, so the vertical domain ends where `gG₀t⁵/15 = 0.1·1.96√(G₀t³/12)`
/// (25.7 s), and the horizontal where the tilt bound `1.96√(4G₀t³/3)` reaches 0.1 rad
/// (1250 s: beyond the record, so null).
#[test]
fn second_order_tilt_mean_and_domain_match_closed_forms() {
    let g0: f64 = 1e-12;
    let m = AccelerometerModel::white(g0.sqrt()).unwrap();
    let cube = SensorArray::cube(0.25).unwrap();
    let record = Record::new(10.0, 1000.0).unwrap();
    let b = predict(&m, &cube, &settings(record, flat_gravity())).unwrap();
    let mean = b.position_error_mean_m.as_ref().unwrap();
    let mut checked = 0;
    for (i, &t) in b.time_s.iter().enumerate() {
        if t < 50.0 {
            continue;
        }
        assert_rel("mean z", mean.z[i], -G * g0 * t.powi(5) / 15.0, 2e-3);
        assert_eq!(mean.x[i], 0.0);
        checked += 1;
    }
    assert!(checked > 10);
    // The tilt stays below 0.1 rad over the 1000 s: the analysis holds on every axis.
    let d = b.linear_analysis_valid_until_s.as_ref().unwrap();
    assert!(d.x.is_none() && d.y.is_none() && d.z.is_none());
    // The vertical's distribution against a seeded sample of its definition, built apart
    // from the engine: X + Q, X ~ N(0, σ_d²) (the direct bound), Q = −(g/2)Σ∫(t − u)θ² du
    // with θ_x, θ_y independent integrals of Brownian motions whose variance at t is the
    // engine's tilt (white angular acceleration: Var θ(u) ∝ u³), on 400 trapezoid steps;
    // 20 000 draws, the sample quantiles' standard error ~1 %: within 4 %.
    let mut rng = gfins::synthesis::rng::Stream::new(5, 0);
    for t_out in [100.0, 300.0] {
        let i = b.time_s.iter().position(|&t| t >= t_out).unwrap();
        let t = b.time_s[i];
        let var_t = (b.orientation_error_p95_rad.x[i] / P95_FACTOR).powi(2);
        let sd_d = b.position_error_direct_p95_m.z[i] / P95_FACTOR;
        // Var θ(u) = 2s²u³/3 for Var W(u) = 2s²u.
        let s2 = 1.5 * var_t / t.powi(3);
        let steps = 400;
        let h = t / steps as f64;
        let mut draws: Vec<f64> = (0..20_000)
            .map(|_| {
                let mut q = 0.0;
                for _ in 0..2 {
                    let (mut w, mut th) = (0.0f64, 0.0f64);
                    let mut prev = 0.0;
                    for k in 1..=steps {
                        let w1 = w + (2.0 * s2 * h).sqrt() * rng.normal();
                        th += 0.5 * h * (w + w1);
                        w = w1;
                        let u = k as f64 * h;
                        let f = (t - u) * th * th;
                        q += 0.5 * h * (prev + f);
                        prev = f;
                    }
                }
                (sd_d * rng.normal() - 0.5 * G * q).abs()
            })
            .collect();
        draws.sort_by(f64::total_cmp);
        assert_rel(
            "vertical p95",
            b.position_error_p95_m.z[i],
            draws[19_000],
            0.04,
        );
        assert_rel(
            "vertical p50",
            b.position_error_p50_m.z[i],
            draws[10_000],
            0.04,
        );
    }
    // Without gravity: neither.
    let plain = predict(&m, &cube, &Scenario::new(record)).unwrap();
    assert!(plain.linear_analysis_valid_until_s.is_none() && plain.position_error_mean_m.is_none());
}

#[test]
fn analytic_and_simulated_agree_with_gravity_and_schuler() {
    // CI-sized: the LF model at 1 Hz over 2000 s (Schuler period 5063 s) and the HF model at
    // 100 Hz over 50 s, 1000 runs each. Bounds: a Gaussian percentile's SE is 0.95/√1000 = 3 %,
    // but the vertical's is wider (its second-order tilt term is chi-square-like: `check`'s
    // own SE for LF's vertical 95 % bound at 30–100 s is 4–7 % at 400 runs, 3.6–5.9 % at 1000),
    // so the tolerance 15 % is ≥ 2.5 of its SE at 1000 runs (the times share runs: one draw
    // decides them all); spectra and ADEV as every check.
    let cube = SensorArray::cube(0.25).unwrap();
    for (name, fs, t, nav) in [
        ("lf", 1.0, 2000.0, Navigation::on_earth()),
        (
            "hf",
            100.0,
            50.0,
            Navigation {
                initial_angular_velocity_error_rad_s: 1e-4,
                initial_tilt_error_rad: 1e-4,
                ..flat_gravity()
            },
        ),
    ] {
        let m = load_model(name.as_ref()).unwrap();
        let mut s = SimulationSettings::new(Record::new(fs, t).unwrap());
        s.runs = 1000;
        s.seed = 12;
        s.navigation = nav;
        let r = check(
            &m,
            &cube,
            &s,
            LeakageModel::FiniteRecord,
            PSD_TOLERANCE,
            ADEV_TOLERANCE,
            &quiet,
        )
        .unwrap();
        let bounds = r
            .comparisons
            .iter()
            .filter(|c| c.quantity.is_bound())
            .count();
        assert!(bounds > 100, "{name}: {bounds} bound comparisons");
        // The tilt passes 0.1 rad within both records (LF at ≈ 80 s of its 2000, HF at 24 s
        // of 50): the later bounds are shown, not judged (the strapdown simulator's LF
        // horizontal is 0.1–0.3 of the linear one at the end).
        let beyond = r.comparisons.iter().filter(|c| c.beyond_domain).count();
        assert!(
            beyond > 0 && beyond < bounds,
            "{name}: {beyond} of {bounds} beyond the domain"
        );
        let worst = r
            .comparisons
            .iter()
            .max_by(|a, b| (a.ratio - 1.0).abs().total_cmp(&(b.ratio - 1.0).abs()))
            .unwrap();
        assert!(
            r.pass && r.in_domain,
            "{name}: worst {} {} at {}: {}",
            worst.quantity,
            worst.axis,
            worst.lo,
            worst.ratio
        );
    }
}

#[test]
fn initial_rate_error_cross_term_spectrum_matches_the_simulator() {
    // σ = 1e-2 rad/s: the cross term 2Ω₀ᵀM_xδΩ exceeds the direct noise below ~3 mHz on the
    // LF model; its expected spectrum (the motion engine with Ω₀'s covariance) and its Allan
    // deviation against 400 runs, with check's tolerances.
    let m = load_model("lf".as_ref()).unwrap();
    let cube = SensorArray::cube(0.25).unwrap();
    let mut s = SimulationSettings::new(Record::new(1.0, 2000.0).unwrap());
    s.runs = 400;
    s.seed = 4;
    s.navigation = Navigation {
        initial_angular_velocity_error_rad_s: 1e-2,
        ..Default::default()
    };
    let r = check(
        &m,
        &cube,
        &s,
        LeakageModel::FiniteRecord,
        PSD_TOLERANCE,
        ADEV_TOLERANCE,
        &quiet,
    )
    .unwrap();
    let motion = r.budget.linear_acceleration_motion_asd.as_ref().unwrap();
    assert!(motion.x[0] > 5.0 * r.budget.linear_acceleration_direct_asd.x[0]);
    for c in r.comparisons.iter().filter(|c| !c.quantity.is_bound()) {
        assert!(c.pass, "{} {} at {}: {}", c.quantity, c.axis, c.lo, c.ratio);
    }
}

#[test]
fn bad_navigation_inputs_are_errors() {
    let m = AccelerometerModel::white(1e-6).unwrap();
    let record = Record::new(1.0, 100.0).unwrap();
    let cube = SensorArray::cube(0.25).unwrap();
    for (nav, field) in [
        (
            Navigation {
                gravity_m_s2: Some(-9.8),
                ..Default::default()
            },
            "gravity_m_s2",
        ),
        (
            Navigation {
                gravity_m_s2: Some(f64::NAN),
                ..Default::default()
            },
            "gravity_m_s2",
        ),
        (
            Navigation {
                initial_tilt_error_rad: 0.5,
                ..Default::default()
            },
            "initial_tilt_error_rad",
        ),
        (
            Navigation {
                initial_angular_velocity_error_rad_s: -1.0,
                ..Default::default()
            },
            "initial_angular_velocity_error_rad_s",
        ),
    ] {
        let e = predict(&m, &cube, &settings(record, nav))
            .unwrap_err()
            .to_string();
        assert!(e.contains(field), "{e}");
        let mut s = SimulationSettings::new(record);
        s.navigation = nav;
        assert!(simulate(&m, &cube, &s, &quiet)
            .unwrap_err()
            .to_string()
            .contains(field));
    }
    // An initial rate error with quadratic angular rows is outside the analysis.
    let nav = Navigation {
        initial_angular_velocity_error_rad_s: 1e-3,
        ..Default::default()
    };
    let e = predict(&m, &skew9(), &settings(record, nav))
        .unwrap_err()
        .to_string();
    assert!(e.contains("quadratic"), "{e}");
}

#[cfg(feature = "cli")]
#[test]
fn cli_gravity_flags_and_keys() {
    use crate::cli::gfins;
    let out = gfins()
        .args([
            "predict",
            "lf",
            "--gravity",
            "--duration-s",
            "2000",
            "--format",
            "json",
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["inputs"]["gravity_m_s2"].as_f64(), Some(G));
    assert_eq!(v["inputs"]["schuler"].as_bool(), Some(true));
    let n = v["time_s"].as_array().unwrap().len();
    assert_eq!(
        v["position_error_tilt_p95_m"]["x"]
            .as_array()
            .unwrap()
            .len(),
        n
    );
    // The tilt part is most of the horizontal bound and none of the vertical.
    let last = |k: &str, a: &str| v[k][a].as_array().unwrap()[n - 1].as_f64().unwrap();
    assert!(last("position_error_tilt_p95_m", "x") > 0.99 * last("position_error_p95_m", "x"));
    assert_eq!(last("position_error_tilt_p95_m", "z"), 0.0);
    // The domain per axis and the second-order mean (vertical only), and the warning.
    let d = &v["linear_analysis_valid_until_s"];
    // z, which carries the second-order tilt term, ends with the earlier of the tilts'
    // domains (x's and y's differ in the last digits: the cube's C_xx and C_yy do).
    let (dx, dy) = (d["x"].as_f64().unwrap(), d["y"].as_f64().unwrap());
    assert!((dx / dy - 1.0).abs() < 1e-12);
    assert_eq!(d["z"].as_f64(), Some(dx.min(dy)));
    assert!(last("position_error_p95_m", "z") > last("position_error_direct_p95_m", "z"));
    assert!(last("position_error_mean_m", "z") < 0.0);
    assert_eq!(last("position_error_mean_m", "x"), 0.0);
    assert!(v["warnings"].as_array().unwrap().iter().any(|w| w
        .as_str()
        .unwrap()
        .contains("linear analysis of navigation on Earth ends within the record")));
    // The table says where the domain ends and marks the crossings past it (HF's orientation
    // reaches 2π long after the tilt passes 0.1 rad).
    let table = gfins()
        .args(["predict", "hf", "--gravity"])
        .output()
        .unwrap();
    let table = String::from_utf8(table.stdout).unwrap();
    assert!(
        table.contains("linear analysis on Earth valid until"),
        "{table}"
    );
    assert!(table.contains("reaches 2π rad at") && table.contains("(beyond the linear domain)"));
    // --linearized chooses the navigator on Earth: without gravity it is refused.
    crate::cli::fails(
        &[
            "simulate",
            "lf",
            "--duration-s",
            "100",
            "--runs",
            "2",
            "--linearized",
        ],
        &["invalid --linearized", "--gravity"],
    );
    for (args, msg) in [
        (vec!["--no-schuler"], "invalid --no-schuler"),
        (vec!["--gravity-m-s2", "-1"], "invalid --gravity-m-s2"),
        (
            vec!["--initial-tilt-error-rad", "0.3"],
            "invalid --initial-tilt-error-rad",
        ),
        (
            vec!["--initial-angular-velocity-error-rad-s", "nan"],
            "invalid --initial-angular-velocity-error-rad-s",
        ),
    ] {
        for cmd in ["predict", "simulate"] {
            let mut argv = vec![cmd, "lf", "--duration-s", "100"];
            if cmd == "simulate" {
                argv.extend(["--runs", "2"]);
            }
            argv.extend(args.iter().copied());
            crate::cli::fails(&argv, &[msg]);
        }
    }
    // The unstable vertical channel over a long record overflows: a clear error, no output.
    crate::cli::fails(
        &[
            "predict",
            "lf",
            "--gravity",
            "--duration-s",
            "1e6",
            "--sample-rate-hz",
            "0.01",
        ],
        &["invalid --duration-s", "2g/R", "--no-schuler"],
    );
}

#[cfg(feature = "cli")]
#[test]
fn cli_kalibr_is_for_predict_only() {
    let out = crate::cli::gfins()
        .args(["predict", "hf", "--format", "kalibr"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("gyroscope_random_walk: ") && text.contains("update_rate: 100"));
    crate::cli::fails(
        &[
            "simulate",
            "lf",
            "--runs",
            "2",
            "--duration-s",
            "100",
            "--format",
            "kalibr",
        ],
        &["invalid format", "predict only"],
    );
}

/// Issue 24, §1 (the stationary leakage with an initial angular-velocity error): the
/// stationary form has no start, so the initial error's cross term with the integrated noise
/// cannot be formed there; the combination is refused by name (library, CLI, check), and the
/// finite-record form takes it.
#[test]
fn stationary_leakage_refuses_an_initial_angular_velocity_error() {
    let m = load_model("lf".as_ref()).unwrap();
    let cube = SensorArray::cube(0.25).unwrap();
    let mut s = gfins::Scenario::new(Record::new(1.0, 400.0).unwrap());
    s.navigation.initial_angular_velocity_error_rad_s = 1e-3;
    s.leakage = LeakageModel::Stationary;
    let e = gfins::predict(&m, &cube, &s).unwrap_err();
    assert!(
        matches!(&e, gfins::Error::InvalidParameter { field, .. } if field == "leakage"),
        "{e}"
    );
    s.leakage = LeakageModel::FiniteRecord;
    assert!(gfins::predict(&m, &cube, &s).is_ok());
    s.navigation.initial_angular_velocity_error_rad_s = 0.0;
    s.leakage = LeakageModel::Stationary;
    assert!(gfins::predict(&m, &cube, &s).is_ok());
    #[cfg(feature = "cli")]
    for cmd in ["predict", "check"] {
        crate::cli::fails(
            &[
                cmd,
                "lf",
                "--leakage",
                "stationary",
                "--duration-s",
                "400",
                "--initial-angular-velocity-error-rad-s",
                "1e-3",
            ],
            &[
                "invalid --leakage",
                "--initial-angular-velocity-error-rad-s",
                "finite-record",
            ],
        );
    }
}
