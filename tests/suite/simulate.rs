//! The simulator: its noise matches its model, seeds reproduce across thread counts, and it
//! agrees with the engine (analytic vs simulated) on the cases.

use gfins::check::{check, ADEV_TOLERANCE, PSD_TOLERANCE};
use gfins::geometry::SensorArray;
use gfins::input::load_model;
use gfins::psd::welch;
use gfins::simulate::{simulate, SimulationSettings};
use gfins::stats::fitted_histogram;
use gfins::synthesis::noise::{NoiseGenerator, NoiseScratch};
use gfins::synthesis::rng::Stream;
use gfins::{AccelerometerModel, LeakageModel, Record};

use crate::util::{assert_rel, rel};

fn quiet(_: usize) {}

#[test]
fn white_generator_variance_and_level() {
    // White G₀ at fs: variance G₀·fs/2 and Welch level G₀. 64 records of 4096 samples: the
    // variance estimate has relative SE √(2/262144) ≈ 0.3 %, the band-averaged Welch level
    // (64 records × ~1600 bins) < 1 %: 3 % bounds.
    let g0: f64 = 4e-6;
    let m = AccelerometerModel::white(g0.sqrt()).unwrap();
    let rec = Record::new(8.0, 512.0).unwrap();
    let band = m.band_limited(&rec).unwrap();
    let gen = NoiseGenerator::new(&band, &rec);
    let mut scratch = NoiseScratch::default();
    let mut x = vec![vec![0.0; gen.len()]];
    let (mut var, mut level) = (0.0, 0.0);
    for k in 0..64 {
        gen.generate(&mut Stream::new(9, k), &mut scratch, &mut x);
        let x = &x[0];
        var += x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64 / 64.0;
        let (f, g) = welch(x, 8.0, 4096).unwrap();
        let inner: Vec<f64> = f
            .iter()
            .zip(&g)
            .filter(|(f, _)| **f > 0.1 && **f < 3.9)
            .map(|(_, g)| *g)
            .collect();
        level += inner.iter().sum::<f64>() / inner.len() as f64 / 64.0;
    }
    assert_rel("white variance G0 fs/2", var, g0 * 8.0 / 2.0, 0.03);
    assert_rel("white Welch level", level, g0, 0.03);
}

#[test]
fn shaped_generator_matches_a_red_model() {
    // The LF model (ASD 5e-8/f, cut at 1/T): Welch PSD of the generated records over
    // [10/T, fs/4] against the model. 200 records, bins pooled in 1/3-decade bands of ≥ 20
    // bins: SE ≤ 1/√(200·20) ≈ 1.6 %; Hann leakage of a f⁻² spectrum at ≥ 10 bins < 1 %:
    // 6 % bounds.
    let lf = load_model("lf".as_ref()).unwrap();
    let rec = Record::new(1.0, 4000.0).unwrap();
    let band = lf.band_limited(&rec).unwrap();
    let gen = NoiseGenerator::new(&band, &rec);
    let mut scratch = NoiseScratch::default();
    let mut x = vec![vec![0.0; gen.len()]; 2];
    let mut acc = vec![0.0; 2001];
    for k in 0..200 {
        gen.generate(&mut Stream::new(4, k), &mut scratch, &mut x);
        for rec in &x {
            let (_, g) = welch(rec, 1.0, 4000).unwrap();
            acc.iter_mut().zip(&g).for_each(|(a, b)| *a += b / 400.0);
        }
    }
    let mut lo = 10usize;
    while lo < 1000 {
        let hi = ((lo as f64) * 2.154).ceil() as usize;
        let (mut s, mut p) = (0.0, 0.0);
        for k in lo..hi.min(1001) {
            let f = k as f64 / 4000.0;
            s += acc[k];
            p += gfins::Psd::psd(&band, f);
        }
        assert_rel(&format!("red PSD band from bin {lo}"), s, p, 0.06);
        lo = hi;
    }
}

#[test]
fn seeds_reproduce_bit_for_bit_across_thread_counts() {
    let m = load_model("hf".as_ref()).unwrap();
    let cube = SensorArray::cube(0.25).unwrap();
    let mut s = SimulationSettings::new(Record::new(20.0, 40.0).unwrap());
    s.runs = 37; // not a multiple of the wave size
    s.seed = 12345;
    let run = |threads: usize, s: &SimulationSettings| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| simulate(&m, &cube, s, &quiet).unwrap())
    };
    let one = run(1, &s);
    let two = run(2, &s);
    let three = run(3, &s);
    assert_eq!(one, two);
    assert_eq!(one, three);
    assert_eq!(one.seed, 12345);
    s.seed = 12346;
    let other = run(2, &s);
    assert_ne!(one.linear_acceleration_adev, other.linear_acceleration_adev);
}

/// `check` with the tolerances: every comparison must pass.
fn agreement(model: &AccelerometerModel, record: Record, runs: usize, seed: u64) {
    let mut s = SimulationSettings::new(record);
    s.runs = runs;
    s.seed = seed;
    let r = check(
        model,
        &SensorArray::cube(0.25).unwrap(),
        &s,
        LeakageModel::FiniteRecord,
        PSD_TOLERANCE,
        ADEV_TOLERANCE,
        &quiet,
    )
    .unwrap();
    assert!(r.comparisons.len() > 20, "too few comparisons");
    for c in &r.comparisons {
        assert!(
            c.pass,
            "{} {} at {:e}: ratio {:.3} ± {:.3} outside ±{}",
            c.quantity, c.axis, c.lo, c.ratio, c.ratio_sigma, c.tolerance
        );
    }
}

// Analytic vs simulated, the acceptance: PSD within 20 % over [5/T, fs/4] and ADEV
// within 15 % over [4/fs, T/16]. Run counts are CI-sized (300): the standard error of the
// lowest, least averaged PSD band is then ≈ 6 % and of the ADEV ≤ 3 %, while the model error
// measured with 1000 runs (docs/validation.md) is ≤ 8 % (PSD) and ≤ 5 % (ADEV), so the
// tolerances hold by ≥ 2.5 standard errors. Seeds are fixed: deterministic.

#[test]
fn analytic_vs_simulated_white_strong_leakage() {
    // ASD 1e-2 m/s²/√Hz, fs = 1 Hz, T = 1024 s: the leakage dominates below ~20/T.
    let m = AccelerometerModel::white(1e-2).unwrap();
    agreement(&m, Record::new(1.0, 1024.0).unwrap(), 300, 21);
}

#[test]
fn analytic_vs_simulated_lf_paper_record() {
    let m = load_model("lf".as_ref()).unwrap();
    agreement(&m, m.record().unwrap(), 300, 22);
}

#[test]
fn analytic_vs_simulated_hf_paper_record() {
    let m = load_model("hf".as_ref()).unwrap();
    agreement(&m, m.record().unwrap(), 300, 23);
}

#[test]
fn noise_free_motion_is_recovered_to_the_integration_order() {
    // Zero noise, the paper's angular motion plus a linear one. The estimator integrates its
    // (here exact) angular acceleration by the trapezoidal rule; the rule's O(Δt²) error in Ω
    // enters the centripetal term, so the linear-acceleration error must fall 16× when the
    // sample rate rises 4× (between 14× and 18× allowing the O(Δt⁴) remainder), and the
    // orientation error vanishes (the error is measured against the same rule).
    let m = AccelerometerModel::white(0.0).unwrap();
    let motion = gfins::input::parse_motion(
        "name = \"t\"\n[[angular_acceleration]]\naxis = \"x\"\namplitude_rad_s2 = 1e-3\nfrequency_hz = 0.01\nphase_rad = 0.5\n\
         [[angular_acceleration]]\naxis = \"z\"\namplitude_rad_s2 = 3e-3\nfrequency_hz = 0.02\n\
         [[linear_acceleration]]\naxis = \"y\"\namplitude_m_s2 = 0.5\nfrequency_hz = 0.05\n",
        "m.toml",
    )
    .unwrap();
    let worst = |fs: f64| {
        let mut s = SimulationSettings::new(Record::new(fs, 400.0).unwrap());
        s.runs = 2;
        s.tau_s = Some(vec![4.0]);
        s.motion = Some(motion.clone());
        let r = simulate(&m, &SensorArray::cube(0.25).unwrap(), &s, &quiet).unwrap();
        for a in 0..3 {
            let o = r
                .orientation_error_p95_rad
                .get(a)
                .iter()
                .fold(0.0f64, |m, v| m.max(*v));
            assert!(o < 1e-12, "orientation error {o:e} (rounding only)");
        }
        (0..3)
            .map(|a| r.linear_acceleration_adev.get(a)[0])
            .fold(0.0, f64::max)
    };
    let (coarse, fine) = (worst(1.0), worst(4.0));
    assert!(coarse > 0.0 && fine < 1e-8, "errors {coarse:e}, {fine:e}");
    let order = coarse / fine;
    assert!(order > 14.0 && order < 18.0, "error ratio {order}");
}

#[test]
fn position_and_orientation_spread_of_white_noise() {
    // White accelerometer noise G₀, a large cube (ℓ = 50 m) so that leakage is negligible:
    // linear errors have one-sided PSD G₀/2 and position variance (G₀/2)·t³/6; orientation has
    // G₀/(2ℓ²)·t³/6. The 95 % bound of |N(0, σ²)| is 1.96σ. The sample 95th percentile of
    // |N| from n runs has SE √(0.95·0.05/n)/(2φ(1.96)) = 3 % of 1.96 at n = 1000: 12 % bounds
    // (4 SE; the times share runs, so their deviations are correlated).
    let g0: f64 = 1e-6;
    let l = 50.0;
    let m = AccelerometerModel::white(g0.sqrt()).unwrap();
    let mut s = SimulationSettings::new(Record::new(10.0, 100.0).unwrap());
    s.runs = 1000;
    s.seed = 5;
    let r = simulate(&m, &SensorArray::cube(l).unwrap(), &s, &quiet).unwrap();
    for (i, &t) in r.time_s.iter().enumerate() {
        if t < 20.0 {
            continue;
        }
        let sp = (0.5 * g0 * t.powi(3) / 6.0).sqrt();
        let so = (g0 / (2.0 * l * l) * t.powi(3) / 6.0).sqrt();
        for a in 0..3 {
            assert!(
                rel(r.position_error_p95_m.get(a)[i], 1.96 * sp) < 0.12,
                "position t={t}"
            );
            assert!(
                rel(r.orientation_error_p95_rad.get(a)[i], 1.96 * so) < 0.12,
                "orientation t={t}"
            );
        }
    }
}

#[test]
fn distribution_fits_tell_gaussian_from_cauchy() {
    let mut rng = Stream::new(77, 0);
    let gauss: Vec<f64> = (0..2000).map(|_| 3.0 + 2.0 * rng.normal()).collect();
    let cauchy: Vec<f64> = (0..2000)
        .map(|_| -1.0 + 0.5 * (std::f64::consts::PI * (rng.uniform() - 0.5)).tan())
        .collect();
    let g = fitted_histogram(&gauss, 40);
    assert_eq!(g.better_fit, gfins::stats::Fit::Gaussian);
    // MLE with n = 2000: SE of the mean σ/√n = 0.045, of σ ≈ σ/√(2n) = 0.03: 4 SE bounds.
    assert!((g.gaussian_mean - 3.0).abs() < 0.18 && (g.gaussian_sigma - 2.0).abs() < 0.12);
    let c = fitted_histogram(&cauchy, 40);
    assert_eq!(c.better_fit, gfins::stats::Fit::Cauchy);
    // Cauchy MLE SE: location and scale ≈ γ·√(2/n) = 0.016: 4 SE bounds.
    assert!((c.cauchy_location + 1.0).abs() < 0.064 && (c.cauchy_scale - 0.5).abs() < 0.064);
    let area: f64 = c
        .density
        .iter()
        .zip(c.edges.windows(2))
        .map(|(d, e)| d * (e[1] - e[0]))
        .sum();
    assert!(
        (area - 0.99).abs() < 0.005,
        "histogram holds the central 99 %: {area}"
    );
}

#[test]
fn bad_simulation_settings_are_errors() {
    let m = AccelerometerModel::white(1e-3).unwrap();
    let cube = SensorArray::cube(0.25).unwrap();
    let base = SimulationSettings::new(Record::new(1.0, 100.0).unwrap());
    let mut s = base.clone();
    s.runs = 0;
    assert!(simulate(&m, &cube, &s, &quiet)
        .unwrap_err()
        .to_string()
        .contains("runs"));
    let mut s = base.clone();
    s.tau_s = Some(vec![80.0]);
    assert!(simulate(&m, &cube, &s, &quiet)
        .unwrap_err()
        .to_string()
        .contains("tau"));
    let mut s = base.clone();
    s.segment_len = Some(1000);
    assert!(simulate(&m, &cube, &s, &quiet)
        .unwrap_err()
        .to_string()
        .contains("segment"));
    let mut s = base.clone();
    s.histogram_times_s = Some(vec![500.0]);
    assert!(simulate(&m, &cube, &s, &quiet).is_err());
    let big = SimulationSettings::new(Record::new(1e4, 1e5).unwrap());
    assert!(simulate(&m, &cube, &big, &quiet).is_err());
}

#[test]
fn analytic_position_and_orientation_bounds_match_the_simulator() {
    // Where the leakage is negligible (t ≤ 200 s for the LF model) the 95 % bounds of the
    // Gaussian part agree with the simulated 95th percentiles. 600 runs: the percentile's SE
    // is ≈ 4 % (see position_and_orientation_spread_of_white_noise); 15 % bounds.
    let m = load_model("lf".as_ref()).unwrap();
    let record = Record::new(1.0, 2000.0).unwrap();
    let mut s = SimulationSettings::new(record);
    s.runs = 600;
    s.seed = 31;
    let cube = SensorArray::cube(0.25).unwrap();
    let sim = simulate(&m, &cube, &s, &quiet).unwrap();
    let pred = gfins::predict(&m, &cube, &gfins::Scenario::new(record)).unwrap();
    assert_eq!(sim.time_s, pred.time_s);
    for (i, &t) in sim.time_s.iter().enumerate() {
        if !(5.0..=200.0).contains(&t) {
            continue;
        }
        for a in 0..3 {
            let rp = sim.position_error_p95_m.get(a)[i] / pred.position_error_p95_m.get(a)[i];
            let ro =
                sim.orientation_error_p95_rad.get(a)[i] / pred.orientation_error_p95_rad.get(a)[i];
            assert!((rp - 1.0).abs() < 0.15, "position t={t} axis {a}: {rp}");
            assert!((ro - 1.0).abs() < 0.15, "orientation t={t} axis {a}: {ro}");
        }
    }
}

#[test]
fn single_sinusoid_motion_peaks_where_and_as_high_as_simulated() {
    // Ω̇_z = 3e-3 sin(2π·0.02 t): the cross terms ℓ(Ω_z n_y) on x and ℓ(Ω_z n_x) on y put the
    // angular-velocity noise below 1/T at ±20 mHz; z has no cross term. The LF model over
    // 2000 s at 1 Hz; 300 runs: the peak bin's SE ≈ 1/√300·(heavy tail) ≈ 8 %; the issue's
    // target for the peak ratio is 30 %.
    let m = load_model("lf".as_ref()).unwrap();
    let motion = gfins::input::parse_motion(
        "[[angular_acceleration]]\naxis = \"z\"\namplitude_rad_s2 = 3e-3\nfrequency_hz = 0.02\n",
        "z.toml",
    )
    .unwrap();
    let record = Record::new(1.0, 2000.0).unwrap();
    let cube = SensorArray::cube(0.25).unwrap();
    let mut ps = gfins::Scenario::new(record);
    ps.motion = Some(motion.clone());
    let pred = gfins::predict(&m, &cube, &ps).unwrap();
    let mo = pred.linear_acceleration_motion_asd.as_ref().unwrap();
    let k0 = 40; // 0.02 Hz × 2000 s
                 // Ω_z = A/ω(1 − cos ωt) from rest also has a mean A/ω, which lifts the whole red noise
                 // spectrum: the line is a local peak, well above its surroundings.
    for a in 0..2 {
        let v = mo.get(a);
        let near = (k0 - 10..=k0 + 10)
            .max_by(|&i, &j| v[i - 1].total_cmp(&v[j - 1]))
            .unwrap();
        assert_eq!(near, k0, "axis {a} peaks at bin {near}");
        assert!(v[k0 - 1] > 10.0 * v[k0 + 9], "axis {a}: no clear line");
    }
    assert!(mo.z.iter().all(|v| *v == 0.0), "no cross term on z");
    let mut s = SimulationSettings::new(record);
    s.runs = 300;
    s.seed = 41;
    s.motion = Some(motion);
    let sim = simulate(&m, &cube, &s, &quiet).unwrap();
    for a in 0..3 {
        let p = pred.linear_acceleration_asd.get(a)[k0 - 1].powi(2);
        let q = sim.linear_acceleration_asd.get(a)[k0].powi(2);
        assert!(
            (q / p - 1.0).abs() < 0.3,
            "axis {a}: simulated/predicted at the peak {}",
            q / p
        );
    }
}

#[test]
fn sampled_angular_velocity_csv_equals_the_sinusoids() {
    let dir = tempfile::tempdir().unwrap();
    let motion = gfins::input::load_motion("models/motion-paper.toml".as_ref()).unwrap();
    let record = Record::new(1.0, 4000.0).unwrap();
    let mut csv = String::from("time_s,omega_x_rad_s,omega_y_rad_s,omega_z_rad_s\n");
    for i in 0..4000 {
        let w = motion.angular_velocity(i as f64);
        csv += &format!("{i},{:.17e},{:.17e},{:.17e}\n", w[0], w[1], w[2]);
    }
    let p = dir.path().join("omega.csv");
    std::fs::write(&p, csv).unwrap();
    let sampled = gfins::input::load_motion_csv(&p, 1.0).unwrap();
    let m = load_model("lf".as_ref()).unwrap();
    let cube = SensorArray::cube(0.25).unwrap();
    let run = |mo| {
        let mut s = gfins::Scenario::new(record);
        s.motion = Some(mo);
        gfins::predict(&m, &cube, &s).unwrap()
    };
    let (a, b) = (run(motion), run(sampled));
    for ax in 0..3 {
        for k in [40usize, 80] {
            let (x, y) = (
                a.linear_acceleration_asd.get(ax)[k - 1],
                b.linear_acceleration_asd.get(ax)[k - 1],
            );
            assert!((x / y - 1.0).abs() < 1e-3, "axis {ax} bin {k}: {x} vs {y}");
        }
    }
    // A record longer than the series is an error.
    let mut s = gfins::Scenario::new(Record::new(1.0, 5000.0).unwrap());
    s.motion = Some(gfins::input::load_motion_csv(&p, 1.0).unwrap());
    assert!(gfins::predict(&m, &cube, &s)
        .unwrap_err()
        .to_string()
        .contains("cover"));
}

#[test]
fn gaussian_deviates_have_normal_moments_and_tails() {
    // 10^6 deviates of each kind: SE of the mean 1e-3, of the variance 1.4e-3, of the
    // kurtosis √(24/n) ≈ 5e-3, of P(|x| > 3) = 0.0027 about 5.2e-5: bounds of 4–5 SE.
    let n = 1_000_000;
    let mut rng = Stream::new(123, 4);
    let singles: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
    let pairs: Vec<f64> = (0..n / 2)
        .flat_map(|_| {
            let (a, b) = rng.normal_pair();
            [a, b]
        })
        .collect();
    for (name, x) in [("normal", singles), ("normal_pair", pairs)] {
        let m = x.iter().sum::<f64>() / n as f64;
        let v = x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / n as f64;
        let k = x.iter().map(|v| (v - m).powi(4)).sum::<f64>() / n as f64 / (v * v);
        let tail = x.iter().filter(|v| v.abs() > 3.0).count() as f64 / n as f64;
        assert!(m.abs() < 4e-3, "{name} mean {m}");
        assert!((v - 1.0).abs() < 7e-3, "{name} variance {v}");
        assert!((k - 3.0).abs() < 0.025, "{name} kurtosis {k}");
        assert!((tail - 0.002_699_8).abs() < 2.6e-4, "{name} tail {tail}");
    }
}

#[test]
fn generator_levels_scale_exactly_for_any_psd_level() {
    // The f32 shaping is normalised: scaling the model's ASD by 1e40 (and 1e-80) scales the
    // simulated angular-acceleration ASD (a direct term) by the same factor, to f64 rounding.
    // (1e40 takes lf's largest PSD to 3e71, inside the models' domain [1e-250, 1e100].)
    let lf = load_model("lf".as_ref()).unwrap();
    let cube = SensorArray::cube(0.25).unwrap();
    let mut s = SimulationSettings::new(Record::new(1.0, 500.0).unwrap());
    s.runs = 3;
    let base = simulate(&lf, &cube, &s, &quiet).unwrap();
    for k in [1e40, 1e-80] {
        let big = simulate(&lf.clone().scaled(k).unwrap(), &cube, &s, &quiet).unwrap();
        for (a, b) in base
            .angular_acceleration_asd
            .x
            .iter()
            .zip(&big.angular_acceleration_asd.x)
            .skip(1)
        {
            assert!((b / a / k - 1.0).abs() < 1e-12, "{k}: {b} vs {a}");
        }
    }
}

#[test]
fn leakage_rms_at_the_onset_matches_the_simulator() {
    // At predict's leakage_onset_s the leakage's rms equals the direct term's rms √(G₀fs/4).
    // White cube, ASD 1e-2, fs 1 Hz, T 1024 s: the onset is at 50.2 s, and the leakage's rms
    // grows as the angular-velocity variance, v(t) = G₀(t − 2/π²)/2 in the engine; the
    // navigator as built integrates by the trapezoid rule, whose variance after n samples is
    // G₀(n − ½)/2 (a third of a sample from the engine's: the sampled-kernel difference). So
    // at the trace sample t = 50 s (every 10th sample kept) the simulated ensemble mean square
    // of the estimated linear acceleration over the direct variance must be
    // 1 + ((50 − ½)/(onset − 2/π²))² = 1.980 (direct and leakage are uncorrelated).
    // 8000 runs, three axes pooled: the leakage's square has variance 8× its mean² (a product
    // of Gaussians), ~16 000 effectively independent values (the axes share factors): sd
    // ≈ 0.022 on the ratio; seeds 41, 42, 43 gave 1.942, 1.960, 1.962. 0.08 is 3.5σ.
    let g0: f64 = 1e-4;
    let m = AccelerometerModel::white(g0.sqrt()).unwrap();
    let cube = SensorArray::cube(0.25).unwrap();
    let rec = Record::new(1.0, 1024.0).unwrap();
    let onset = gfins::predict(&m, &cube, &gfins::Scenario::new(rec))
        .unwrap()
        .leakage_onset_s
        .x
        .unwrap();
    let mut s = SimulationSettings::new(rec);
    s.runs = 8000;
    s.seed = 41;
    s.trace_runs = 8000;
    s.trace_points = 103;
    let r = simulate(&m, &cube, &s, &quiet).unwrap();
    let i = r
        .trace_time_s
        .iter()
        .position(|&t| (t - 50.0).abs() < 1e-9)
        .expect("a trace sample at 50 s");
    let (mut sum, mut n) = (0.0, 0.0);
    for tr in &r.traces {
        for a in 0..3 {
            let v = tr.linear_acceleration_m_s2.get(a)[i];
            sum += v * v;
            n += 1.0;
        }
    }
    let ratio = sum / n / (g0 / 4.0);
    let c = 2.0 / (std::f64::consts::PI * std::f64::consts::PI);
    let want = 1.0 + ((50.0 - 0.5) / (onset - c)).powi(2);
    assert!(
        (ratio - want).abs() < 0.08,
        "mean square / direct = {ratio}, want {want}"
    );
}

/// The Allan deviations at m = 1…10 samples, where the estimator on samples and the
/// continuous kernel differ most (by ≈ 3/(2π²m) in deviation for white noise: 15 % at m = 1,
/// 1.5 % at m = 10), agree with the simulator within 1 % (issue 24). Sizes: 5 000 samples ×
/// 200 runs puts the standard error of a simulated deviation at m = 10 near 0.2 % (white) —
/// the 1 % tolerance is ≥ 4 of them, and the continuous kernel's error at m ≤ 10 (≥ 1.5 %)
/// fails it. White (ASD 1e-4, a random-walk angular velocity) and hf (read-out floor and red
/// excess, on a 50 s record). hf's angular velocity is left out: its deviation at m ≤ 10 is
/// the record's lowest-frequency drift (ADEV ∝ τ), where the two kernels agree to 1e-6 and a
/// 200-run estimate scatters by ~1.5 % (1 500 runs on the paper record: 0.998–1.006).
#[test]
fn short_tau_adev_matches_the_estimator_on_samples() {
    let cases = [
        (AccelerometerModel::white(1e-4).unwrap(), 31, true),
        (load_model("hf".as_ref()).unwrap(), 32, false),
    ];
    let record = Record::new(100.0, 50.0).unwrap();
    let taus: Vec<f64> = (1..=10).map(|m| m as f64 / 100.0).collect();
    let cube = SensorArray::cube(0.25).unwrap();
    for (model, seed, angular) in &cases {
        let mut p = gfins::Scenario::new(record);
        p.tau_s = Some(taus.clone());
        let b = gfins::propagation::predict(model, &cube, &p).unwrap();
        let mut s = SimulationSettings::new(record);
        s.runs = 200;
        s.seed = *seed;
        s.tau_s = Some(taus.clone());
        let r = simulate(model, &cube, &s, &quiet).unwrap();
        for a in 0..3 {
            for i in 0..taus.len() {
                for (what, sim, pred) in [
                    (
                        "linear",
                        r.linear_acceleration_adev.get(a)[i],
                        b.linear_acceleration_adev.get(a)[i],
                    ),
                    (
                        "angular velocity",
                        r.angular_velocity_adev.get(a)[i],
                        b.angular_velocity_adev.get(a)[i],
                    ),
                ] {
                    if what != "linear" && !angular {
                        continue;
                    }
                    assert!(
                        (sim / pred - 1.0).abs() < 0.01,
                        "{}: {what} axis {a} at m = {}: simulated / predicted {}",
                        model.name(),
                        i + 1,
                        sim / pred
                    );
                }
            }
        }
    }
}

/// A model with power below 1/T on a 2000 s record: flat below a 0.17 mHz corner (down to
/// f = 0), f⁻² above it, and a white floor of 1e-8 m/s²/√Hz (low enough that the leakage is
/// negligible).
fn flat_below_a_corner() -> AccelerometerModel {
    let term = |asd: f64, exp: f64, band: (Option<f64>, Option<f64>)| {
        gfins::psd::Term::new(gfins::psd::Shape::PowerLaw(
            gfins::psd::PowerLaw::new(asd * asd, exp).unwrap(),
        ))
        .with_band(band.0, band.1)
        .unwrap()
    };
    let corner = 1.7e-4;
    AccelerometerModel::new(
        "flat below 0.17 mHz, f^-2 above",
        vec![
            term(1e-8, 0.0, (None, None)),
            term(1e-9, -2.0, (Some(corner), None)),
            term(1e-9 / corner, 0.0, (None, Some(corner))),
        ],
    )
    .unwrap()
}

/// Power below 1/T in the motion term `2Ω(t)ᵀM n(t)` (issue 24): the model of the test below
/// (flat below a 0.17 mHz corner, f⁻² above, white floor; fs 10 Hz, T = 2000 s) under the
/// paper's motion (Eqs. 12–14, lines at 10 and 20 mHz). The product of the varying true rate
/// and an error integrated from zero is not stationary, so the motion's expected periodogram
/// taken to an Allan variance (the engine before) gave 1.9× the simulated variance at
/// τ ≥ 50 s (ADEV ratio 0.52–0.55); the overlapping estimator's exact expectation
/// (`motion::exact_motion_avar`) is what is tested. The motion term carries the deviation from
/// τ ≈ 5 s (asserted). Tolerance 10 % (the issue's): the term scales with the integrated
/// error's low-frequency part, nearly one χ² draw per run and axis, so at 400 runs the
/// ratio's standard error is ≈ 0.03 (3σ inside 10 %).
#[test]
fn motion_term_holds_the_power_below_one_over_t() {
    let model = flat_below_a_corner();
    let record = Record::new(10.0, 2000.0).unwrap();
    let taus = vec![5.0, 10.0, 20.0, 50.0, 100.0, 200.0];
    let cube = SensorArray::cube(0.25).unwrap();
    let motion = gfins::input::load_motion("models/motion-paper.toml".as_ref()).unwrap();
    let mut p = gfins::Scenario::new(record);
    p.tau_s = Some(taus.clone());
    let b0 = gfins::propagation::predict(&model, &cube, &p).unwrap();
    p.motion = Some(motion.clone());
    let b = gfins::propagation::predict(&model, &cube, &p).unwrap();
    let mut s = SimulationSettings::new(record);
    s.runs = 400;
    s.seed = 1;
    s.tau_s = Some(taus.clone());
    s.motion = Some(motion);
    let r = simulate(&model, &cube, &s, &quiet).unwrap();
    for a in [0, 2] {
        for (i, tau) in taus.iter().enumerate() {
            // Without the motion the deviation is a fraction of it: the term is what is tested.
            assert!(
                b0.linear_acceleration_adev.get(a)[i] < 0.5 * b.linear_acceleration_adev.get(a)[i],
                "axis {a}, τ = {tau} s: the motion term does not dominate"
            );
        }
    }
    for a in 0..3 {
        for (i, tau) in taus.iter().enumerate() {
            let ratio = r.linear_acceleration_adev.get(a)[i] / b.linear_acceleration_adev.get(a)[i];
            assert!(
                (ratio - 1.0).abs() < 0.10,
                "axis {a}, τ = {tau} s: simulated / predicted {ratio}"
            );
        }
    }
}

/// Power below 1/T in the initial angular-velocity error's cross term `2Ω₀ᵀM n`: a model
/// flat below a 0.17 mHz corner (down to f = 0) and f⁻² above it, with a white floor, on a
/// T = 2000 s record (1/T = 0.5 mHz), Ω₀ ~ N(0, (3e-2 rad/s)²) per axis. The noise is low
/// enough (floor 1e-8 m/s²/√Hz) that the leakage is negligible and the cross term carries the
/// linear deviation from τ ≈ 2 s. Its expectation is exact from the model's own quadrature
/// (the increments of the integrated error are stationary); the grid of bins k/T, used before,
/// held only the part of the power below 1/T that the window leaks into k ≥ 1 and gave 1.8×
/// the simulated at τ = 10 s. Tolerance 10 % (the issue's): at 400 runs the ratio's standard
/// error is ≤ 0.04 (it scatters with Ω₀², one draw per run; 2 000 runs: 0.976–0.992).
#[test]
fn initial_rate_cross_term_holds_the_power_below_one_over_t() {
    let model = flat_below_a_corner();
    let record = Record::new(10.0, 2000.0).unwrap();
    let taus = vec![2.0, 5.0, 10.0, 20.0, 50.0, 100.0];
    let cube = SensorArray::cube(0.25).unwrap();
    let mut p = gfins::Scenario::new(record);
    p.tau_s = Some(taus.clone());
    p.navigation.initial_angular_velocity_error_rad_s = 3e-2;
    let b = gfins::propagation::predict(&model, &cube, &p).unwrap();
    let mut s = SimulationSettings::new(record);
    s.runs = 400;
    s.seed = 1;
    s.tau_s = Some(taus.clone());
    s.navigation = p.navigation;
    let r = simulate(&model, &cube, &s, &quiet).unwrap();
    // Without Ω₀ the deviation at τ = 10 s is a quarter of it: the cross term is what is tested.
    let mut p0 = p.clone();
    p0.navigation.initial_angular_velocity_error_rad_s = 0.0;
    let b0 = gfins::propagation::predict(&model, &cube, &p0).unwrap();
    assert!(b0.linear_acceleration_adev.x[2] < 0.3 * b.linear_acceleration_adev.x[2]);
    for a in 0..3 {
        for (i, tau) in taus.iter().enumerate() {
            let ratio = r.linear_acceleration_adev.get(a)[i] / b.linear_acceleration_adev.get(a)[i];
            assert!(
                (ratio - 1.0).abs() < 0.10,
                "axis {a}, τ = {tau} s: simulated / predicted {ratio}"
            );
        }
    }
}
