//! Allan deviations: closed forms, grid rule, NBS14 reference data, fast vs reference.

use std::f64::consts::{LN_2, PI};

use gfins::allan::time_domain::overlapping_adev_reference;
use gfins::allan::{adev_from_grid, adev_from_psd, overlapping_adev};
use gfins::psd::welch;

use crate::util::{assert_rel, Rng};

// Tolerance 1e-5 for the quadrature path: the band [0, 1e6 Hz] drops a tail of relative size
// ≤ 3/(4π²τ·1e6) < 1e-6 at τ ≥ 0.1 s, and the quadrature itself is good to ~1e-9; the issue
// asks for ≤ 1e-3.
const QUAD_TOL: f64 = 1e-5;
const HI_HZ: f64 = 1e6;

#[test]
fn white_noise_closed_form() {
    let g0 = 3e-9;
    let taus = [0.1, 1.0, 10.0, 100.0];
    let d = adev_from_psd(&|_| g0, 0.0, HI_HZ, &taus).unwrap();
    for (t, v) in taus.iter().zip(d) {
        assert_rel(&format!("white tau={t}"), v * v, g0 / (2.0 * t), QUAD_TOL);
    }
}

#[test]
fn flicker_closed_form() {
    let h = 2.5e-21;
    let taus = [0.1, 1.0, 10.0, 100.0];
    let d = adev_from_psd(&|f| h / f, 0.0, HI_HZ, &taus).unwrap();
    for (t, v) in taus.iter().zip(d) {
        assert_rel(&format!("1/f tau={t}"), v * v, 2.0 * LN_2 * h, QUAD_TOL);
    }
}

#[test]
fn random_walk_closed_form() {
    let h = 7e-12;
    let taus = [0.1, 1.0, 10.0, 100.0];
    let d = adev_from_psd(&|f| h / (f * f), 0.0, HI_HZ, &taus).unwrap();
    for (t, v) in taus.iter().zip(d) {
        assert_rel(
            &format!("1/f^2 tau={t}"),
            v * v,
            2.0 * PI * PI / 3.0 * h * t,
            QUAD_TOL,
        );
    }
}

#[test]
fn grid_rule_matches_quadrature() {
    // A white PSD on the allantools benchmark grid shape: f = linspace(0, 0.5, n). The
    // trapezoid rule on 1e5 points resolves the kernel for τ ≤ 1000 s (Δf·τ ≤ 0.005); its
    // error is O((Δf τ)²) ≈ 3e-5, so 2e-4 is a safe bound.
    let n = 100_000;
    let f: Vec<f64> = (0..n).map(|i| 0.5 * i as f64 / (n - 1) as f64).collect();
    let g: Vec<f64> = f
        .iter()
        .map(|&f| 2e-10 * (1.0 + 1e-3 / (f + 1e-3)))
        .collect();
    let taus = [2.0, 10.0, 100.0, 1000.0];
    let grid = adev_from_grid(&f, &g, &taus).unwrap();
    let quad = adev_from_psd(&|x| 2e-10 * (1.0 + 1e-3 / (x + 1e-3)), 0.0, 0.5, &taus).unwrap();
    for i in 0..taus.len() {
        assert_rel(
            &format!("grid vs quad tau={}", taus[i]),
            grid[i],
            quad[i],
            2e-4,
        );
    }
    // The non-uniform path (one point moved) agrees with the uniform path to the size of the
    // perturbation's effect.
    let mut f2 = f.clone();
    f2[n / 2] += 0.1 * (f[1] - f[0]);
    let non_uniform = adev_from_grid(&f2, &g, &taus).unwrap();
    for i in 0..taus.len() {
        assert_rel("non-uniform grid", non_uniform[i], grid[i], 1e-4);
    }
}

#[test]
fn grid_rule_rejects_bad_input() {
    let f = [0.0, 1.0, 2.0];
    assert!(adev_from_grid(&f, &[1.0, f64::NAN, 1.0], &[1.0]).is_err());
    assert!(adev_from_grid(&f, &[1.0, -1.0, 1.0], &[1.0]).is_err());
    assert!(adev_from_grid(&[0.0, 2.0, 1.0], &[1.0; 3], &[1.0]).is_err());
    assert!(adev_from_grid(&f, &[1.0; 3], &[0.0]).is_err());
    assert!(adev_from_grid(&f, &[1.0; 2], &[1.0]).is_err());
}

/// The NBS14 1000-point frequency data set (NIST SP 1065, Section 12.3, p. 107): the
/// Lewis–Goodman–Miller generator n_{i+1} = 16807 n_i mod (2^31 − 1), n_0 = 1234567890,
/// normalised by 2^31 − 1.
pub fn nbs14_1000() -> Vec<f64> {
    let mut n = vec![0u64; 1000];
    n[0] = 1_234_567_890;
    for i in 0..999 {
        n[i + 1] = (16807 * n[i]) % 2_147_483_647;
    }
    assert_eq!(
        (n[1], n[2], n[3]),
        (395_529_916, 1_209_410_747, 633_705_974)
    );
    n.iter().map(|&v| v as f64 / 2_147_483_647.0).collect()
}

#[test]
fn nbs14_overlapping_adev() {
    // NIST SP 1065 p. 108, Table "1000-point test suite": overlapping ADEV at τ = 1, 10, 100
    // (τ0 = 1). Published to 7 significant digits, so rounding alone allows 5e-7/0.0324 ≈
    // 1.5e-5 relative: tolerance 2e-5.
    let y = nbs14_1000();
    let d = overlapping_adev(&y, 1.0, &[1.0, 10.0, 100.0]).unwrap();
    let expected = [2.922319e-01, 9.159953e-02, 3.241343e-02];
    for i in 0..3 {
        assert_rel(
            &format!("NBS14 OADEV tau={}", d.tau_s[i]),
            d.adev[i],
            expected[i],
            2e-5,
        );
    }
}

#[test]
fn fast_oadev_matches_reference() {
    let mut rng = Rng::new(42);
    let y: Vec<f64> = (0..5000).map(|_| 1e3 + rng.normal()).collect();
    let ms = [1usize, 3, 17, 100, 2500];
    let taus: Vec<f64> = ms.iter().map(|&m| m as f64 * 0.01).collect();
    let d = overlapping_adev(&y, 100.0, &taus).unwrap();
    for (i, &m) in ms.iter().enumerate() {
        // Phase from a compensated cumulative sum vs direct averages: rounding only.
        assert_rel(
            &format!("m={m}"),
            d.adev[i],
            overlapping_adev_reference(&y, m),
            1e-9,
        );
        assert_rel("tau rounding", d.tau_s[i], taus[i], 1e-12);
    }
}

#[test]
fn white_samples_adev_and_welch_level() {
    // White samples of standard deviation σ at fs: ADEV(m) = σ/√m and one-sided level
    // G₀ = 2σ²/fs. With 2^17 samples, the relative standard error of the m = 8 ADEV is
    // ≈ 1/√(2·N/(3m))... below 1 %, and of the Welch level (256 segments of 1024) ≈ 3 %/√(bins
    // averaged): 5 % bounds are > 4 standard errors.
    let mut rng = Rng::new(7);
    let fs = 10.0;
    let sigma = 0.3;
    let y: Vec<f64> = (0..1 << 17).map(|_| sigma * rng.normal()).collect();
    let d = overlapping_adev(&y, fs, &[0.1, 0.8]).unwrap();
    assert_rel("white adev m=1", d.adev[0], sigma, 0.05);
    assert_rel("white adev m=8", d.adev[1], sigma / 8f64.sqrt(), 0.05);
    let (f, g) = welch(&y, fs, 1024).unwrap();
    let band: Vec<f64> = f
        .iter()
        .zip(&g)
        .filter(|(f, _)| **f > 0.5 && **f < 4.5)
        .map(|(_, g)| *g)
        .collect();
    let mean = band.iter().sum::<f64>() / band.len() as f64;
    assert_rel(
        "white Welch level 2σ²/fs",
        mean,
        2.0 * sigma * sigma / fs,
        0.05,
    );
}

#[test]
fn welch_parseval_one_sided() {
    // Σ G_k Δf equals Σ(w x)²/Σw² exactly for a single segment: fails if the one-sided bins
    // were not doubled (or DC/Nyquist were).
    let mut rng = Rng::new(3);
    for l in [64usize, 65] {
        let x: Vec<f64> = (0..l).map(|_| rng.normal() + 0.3).collect();
        let fs = 4.0;
        let (_, g) = welch(&x, fs, l).unwrap();
        let w: Vec<f64> = (0..l)
            .map(|n| (PI * n as f64 / l as f64).sin().powi(2))
            .collect();
        let num: f64 = x.iter().zip(&w).map(|(x, w)| (x * w).powi(2)).sum();
        let den: f64 = w.iter().map(|w| w * w).sum();
        let total: f64 = g.iter().sum::<f64>() * fs / l as f64;
        assert_rel(&format!("Parseval L={l}"), total, num / den, 1e-12);
    }
}

#[test]
fn time_domain_rejects_bad_input() {
    assert!(overlapping_adev(&[1.0, f64::NAN, 2.0], 1.0, &[1.0]).is_err());
    assert!(overlapping_adev(&[1.0; 10], 1.0, &[6.0]).is_err());
    assert!(overlapping_adev(&[1.0; 10], 1.0, &[0.2]).is_err());
    assert!(overlapping_adev(&[1.0; 10], 0.0, &[1.0]).is_err());
}

/// Reference values of allantools 2024.06 (`allantools/ci.py`, run in the peers' venv on
/// 2026-12-14): `edf_greenhall(alpha, d=2, m, N, overlapping=True, modified=False)`.
#[test]
fn greenhall_edf_matches_allantools() {
    let rows: [(i32, f64, f64, f64); 39] = [
        (2, 1.0, 1025.0, 526.378908542208),
        (2, 4.0, 1025.0, 524.0886749429947),
        (2, 16.0, 1025.0, 514.9529114805466),
        (2, 64.0, 1025.0, 478.8864199980161),
        (2, 256.0, 1025.0, 354.9143627781524),
        (2, 1.0, 100001.0, 51428.321634013315),
        (2, 1000.0, 100001.0, 50666.399382773045),
        (1, 1.0, 1025.0, 650.7267735247558),
        (1, 4.0, 1025.0, 398.271814120469),
        (1, 16.0, 1025.0, 195.29947964033835),
        (1, 64.0, 1025.0, 78.16681010053087),
        (1, 256.0, 1025.0, 23.247463582341613),
        (1, 1.0, 100001.0, 63586.55277928933),
        (1, 1000.0, 100001.0, 1200.7473374792703),
        (1, 30000.0, 100001.0, 53.18442334036743),
        (0, 1.0, 1025.0, 800.812906517026),
        (0, 4.0, 1025.0, 313.47486734987365),
        (0, 16.0, 1025.0, 88.49151258321412),
        (0, 64.0, 1025.0, 21.80118316473989),
        (0, 256.0, 1025.0, 4.003083004892885),
        (0, 1.0, 100001.0, 78260.29111584449),
        (0, 1000.0, 100001.0, 147.75534611439883),
        (0, 30000.0, 100001.0, 3.1524080504367094),
        (-1, 1.0, 1025.0, 916.750268653779),
        (-1, 4.0, 1025.0, 289.17017396678773),
        (-1, 16.0, 1025.0, 73.05878266818182),
        (-1, 64.0, 1025.0, 16.98361030281907),
        (-1, 256.0, 1025.0, 3.003046289196113),
        (-1, 1.0, 100001.0, 89594.74413575631),
        (-1, 1000.0, 100001.0, 115.54357572543017),
        (-1, 30000.0, 100001.0, 2.2419889397111903),
        (-2, 1.0, 1025.0, 780.5994211618065),
        (-2, 4.0, 1025.0, 232.57361294680516),
        (-2, 16.0, 1025.0, 57.800486109838225),
        (-2, 64.0, 1025.0, 13.313427064812336),
        (-2, 256.0, 1025.0, 2.2389143457398903),
        (-2, 1.0, 100001.0, 76286.63370527103),
        (-2, 1000.0, 100001.0, 91.14295421785638),
        (-2, 30000.0, 100001.0, 1.6609513415790607),
    ];
    for (alpha, m, n, want) in rows {
        let got = gfins::allan::confidence::edf_greenhall(alpha, 2, m, n, true).unwrap();
        assert_rel(&format!("edf alpha {alpha} m {m} N {n}"), got, want, 1e-9);
    }
    // allantools raises for white phase with too few averages; so do we (None).
    assert!(gfins::allan::confidence::edf_greenhall(2, 2, 30000.0, 100001.0, true).is_none());
}

/// scipy.stats.chi2.ppf (scipy in the peers' venv, 2026-12-14).
#[test]
fn chi_square_quantiles_match_scipy() {
    for (p, k, want) in [
        (0.1585, 1.0, 0.03999006879561293),
        (0.8415, 1.0, 1.9884790397914105),
        (0.1585, 3.7, 1.2336485219202988),
        (0.8415, 3.7, 6.184627319912632),
        (0.025, 50.0, 32.357363695658655),
        (0.975, 50.0, 71.42019518750642),
        (0.1585, 1234.5, 1184.7933782199948),
        (0.8415, 1234.5, 1284.2083817579232),
        (0.5, 0.3, 0.012469611517980431),
    ] {
        let got = gfins::allan::confidence::chi2_quantile(p, k);
        assert_rel(&format!("chi2 p {p} k {k}"), got, want, 1e-9);
    }
}

fn white512() -> Vec<f64> {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/white512.txt"
    ))
    .unwrap()
    .lines()
    .filter(|l| !l.starts_with('#'))
    .map(|l| l.parse().unwrap())
    .collect()
}

/// allantools 2024.06 `autocorr_noise_id(y, af, data_type="freq")` on tests/data/white512.txt
/// (white), its cumulative sum (random walk) and its first difference with a leading 0
/// (blue): (series, af, alpha_int, alpha, rho).
#[test]
fn lag1_noise_identification_matches_allantools() {
    let w = white512();
    let rw: Vec<f64> = w
        .iter()
        .scan(0.0, |s, v| {
            *s += v;
            Some(*s)
        })
        .collect();
    let blue: Vec<f64> = (0..w.len())
        .map(|i| w[i] - if i == 0 { 0.0 } else { w[i - 1] })
        .collect();
    let rows: [(&str, usize, i32, f64, f64); 12] = [
        ("white", 1, 0, 0.053645973043521075, -0.026822986521760538),
        ("white", 2, 0, 0.09984398138004118, -0.04992199069002059),
        ("white", 4, 0, 0.09790205101715027, -0.048951025508575136),
        ("white", 8, 0, 0.0783708811359768, -0.0391854405679884),
        ("rw", 1, -2, -1.9480636048777755, -0.025968197561112256),
        ("rw", 2, -2, -2.302994749294216, 0.15149737464710805),
        ("rw", 4, -2, -2.4230158461914204, 0.21150792309571026),
        ("rw", 8, -2, -2.4810430143067825, 0.24052150715339124),
        ("blue", 1, 2, 2.0800726384088417, -1.0400363192044209),
        ("blue", 2, 2, 1.926329951178115, -0.9631649755890574),
        ("blue", 4, 2, 1.8122232893659227, -0.9061116446829613),
        ("blue", 8, 2, 1.9653138351857542, -0.9826569175928771),
    ];
    for (name, af, alpha_int, alpha, _rho) in rows {
        let y = match name {
            "white" => &w,
            "rw" => &rw,
            _ => &blue,
        };
        let (ai, a) = gfins::allan::confidence::noise_id(y, af).unwrap();
        assert_eq!(ai, alpha_int, "{name} af {af}");
        assert!(
            (a - alpha).abs() <= 1e-9 * alpha.abs().max(1.0),
            "{name} af {af}: {a} vs {alpha}"
        );
    }
    assert!(
        gfins::allan::confidence::noise_id(&w, 20).is_none(),
        "fewer than 30 averages"
    );
}

/// allantools 2024.06 `oadev` on tests/data/white512.txt (rate 1 Hz) with, per τ, the noise
/// identified at that averaging factor, `edf_greenhall(..., overlapping=True)` and
/// `confidence_interval(dev, edf, ci=0.683)`: (m, adev, alpha, edf, lo, hi).
#[test]
fn adev_confidence_intervals_match_allantools() {
    let w = white512();
    let rows: [(usize, f64, i32, f64, f64, f64); 5] = [
        (
            1,
            0.9785241817651397,
            0,
            400.11730654635227,
            0.9456705744927499,
            1.015055892111635,
        ),
        (
            2,
            0.677650487264223,
            0,
            276.28030148438273,
            0.650553942383912,
            0.7084391173497517,
        ),
        (
            4,
            0.4739039064538677,
            0,
            155.96507407112077,
            0.4491874089401465,
            0.5032041153007067,
        ),
        (
            8,
            0.3361961008463704,
            0,
            84.08754822554293,
            0.3129980541385051,
            0.36545118767826834,
        ),
        (
            16,
            0.24946374369323807,
            0,
            43.23790444311295,
            0.22645004832236007,
            0.2812947796485992,
        ),
    ];
    let taus: Vec<f64> = rows.iter().map(|r| r.0 as f64).collect();
    let r = gfins::allan::confidence::overlapping_adev_with_ci(&w, 1.0, &taus, 0.683).unwrap();
    for (i, (m, adev, alpha, edf, lo, hi)) in rows.into_iter().enumerate() {
        assert_rel(&format!("adev m {m}"), r.adev[i], adev, 1e-12);
        assert_eq!(r.noise_alpha[i], Some(alpha));
        // The slope of the deviation agrees with allantools' lag-1 type at every τ here.
        assert_eq!(
            r.noise_alpha_method[i],
            Some(gfins::allan::confidence::NoiseIdMethod::Lag1)
        );
        assert_rel(&format!("edf m {m}"), r.edf[i].unwrap(), edf, 1e-9);
        assert_rel(&format!("lo m {m}"), r.adev_lo[i].unwrap(), lo, 1e-9);
        assert_rel(&format!("hi m {m}"), r.adev_hi[i].unwrap(), hi, 1e-9);
    }
}

#[cfg(feature = "cli")]
#[test]
fn cli_adev_reports_intervals() {
    let out = crate::cli::gfins()
        .args([
            "adev",
            "tests/data/white512.txt",
            "--sample-rate-hz",
            "1",
            "--format",
            "json",
        ])
        .args(["--tau-s", "1,2,4", "--confidence", "0.95"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["confidence"].as_f64(), Some(0.95));
    for key in [
        "edf",
        "adev_lo",
        "adev_hi",
        "noise_alpha",
        "noise_alpha_method",
    ] {
        assert_eq!(v[key].as_array().unwrap().len(), 3, "{key}");
    }
    // A 95 % interval is wider than the 68.3 % one of the same EDF (allantools' values above).
    let lo = v["adev_lo"][0].as_f64().unwrap();
    let hi = v["adev_hi"][0].as_f64().unwrap();
    assert!(lo < 0.9456705744927499 && hi > 1.015055892111635);
    crate::cli::fails(
        &[
            "adev",
            "tests/data/white512.txt",
            "--sample-rate-hz",
            "1",
            "--confidence",
            "1.5",
        ],
        &["invalid --confidence"],
    );
}

#[test]
fn predicted_single_record_intervals_match_the_simulated_spread() {
    // White accelerometer noise on tetra12 (no leakage: linear acceleration is white): the
    // overlapping Allan variance of one record is ≈ σ²·χ²_edf/edf, relative standard deviation
    // √(2/edf). The simulator's per-run spread of the Allan variance over 400 runs, sem·√R/mean,
    // estimates it with an SE of ~4 % (a χ² variance's sample std): 15 % (measured 0.93–1.10
    // at τ = 1, 4, 16, 64 s).
    let m = gfins::AccelerometerModel::white(1e-6).unwrap();
    let a = gfins::input::load_array("tetra12".as_ref()).unwrap();
    let record = gfins::Record::new(1.0, 1024.0).unwrap();
    let taus = vec![1.0, 4.0, 16.0, 64.0];
    let mut st = gfins::Scenario::new(record);
    st.tau_s = Some(taus.clone());
    let b = gfins::predict(&m, &a, &st).unwrap();
    let iv = b.adev_intervals.as_ref().unwrap();
    let mut s = gfins::simulate::SimulationSettings::new(record);
    s.runs = 400;
    s.seed = 8;
    s.tau_s = Some(taus.clone());
    let sim = gfins::simulate::simulate(&m, &a, &s, &|_| {}).unwrap();
    for (i, tau) in taus.iter().enumerate() {
        let ms = &sim.linear_acceleration_avar.x[i];
        let spread = ms.sem * (s.runs as f64).sqrt() / ms.mean;
        let edf = iv.linear_acceleration_edf.x[i];
        let want = (2.0 / edf).sqrt();
        assert!(
            (spread / want - 1.0).abs() < 0.15,
            "tau {tau}: spread {spread} vs √(2/edf) {want} (edf {edf})"
        );
        // The interval brackets the deviation.
        let d = b.linear_acceleration_adev.x[i];
        assert!(iv.linear_acceleration_adev_lo.x[i] < d && d < iv.linear_acceleration_adev_hi.x[i]);
    }
}

/// A seeded rate series of noise type `alpha` (`S_y ∝ f^α`) and length `n`, with its exact
/// overlapping Allan variance at averaging factor m (unit sample rate):
/// - 0: independent unit normals, σ²(m) = 1/m;
/// - −2: their running sum, σ²(m) = (2m² + 1)/(6m);
/// - −1: a sum of sinusoids at `f_k = k/(4n)`, `0 < k < 2n`, of variances `P_k = f_k⁻¹·Δf`
///   with Gaussian amplitudes (Timmer–König, by an inverse real FFT of length 4n), whose
///   variance at m is `Σ_k 2 P_k sin⁴(π f_k m)/(m sin(π f_k))²` (a line's averaged
///   differences, term by term).
fn typed_series(alpha: i32, n: usize, seed: u64) -> (Vec<f64>, Box<dyn Fn(usize) -> f64>) {
    let mut rng = Rng::new(seed);
    match alpha {
        0 => (
            (0..n).map(|_| rng.normal()).collect(),
            Box::new(|m| 1.0 / m as f64),
        ),
        -2 => {
            let mut s = 0.0;
            let y = (0..n)
                .map(|_| {
                    s += rng.normal();
                    s
                })
                .collect();
            (
                y,
                Box::new(|m| (2.0 * (m * m) as f64 + 1.0) / (6.0 * m as f64)),
            )
        }
        _ => {
            use realfft::num_complex::Complex;
            let l = 4 * n;
            let df = 1.0 / l as f64;
            let p: Vec<f64> = (0..=l / 2)
                .map(|k| {
                    if k == 0 || k == l / 2 {
                        0.0
                    } else {
                        df / (k as f64 * df)
                    }
                })
                .collect();
            let mut spec: Vec<Complex<f64>> = p
                .iter()
                .map(|pk| {
                    let a = pk.sqrt() / 2.0;
                    Complex::new(a * rng.normal(), -a * rng.normal())
                })
                .collect();
            let mut out = vec![0.0; l];
            realfft::RealFftPlanner::<f64>::new()
                .plan_fft_inverse(l)
                .process(&mut spec, &mut out)
                .unwrap();
            out.truncate(n);
            let var = move |m: usize| {
                let m = m as f64;
                (1..l / 2)
                    .map(|k| {
                        let f = k as f64 * df;
                        let d = m * (PI * f).sin();
                        2.0 * p[k] * (PI * f * m).sin().powi(4) / (d * d)
                    })
                    .sum()
            };
            (out, Box::new(var))
        }
    }
}

/// Issue 24 §2: white, flicker and random-walk rate noise at 20–60 block averages (6000
/// samples, m = 100 … 300), 400 seeds for each type and m (an independent series for each, so
/// that the trials are independent). The identification is right at ≥ 95 % of τ for each type
/// (measured here: 100 %, 99.9 %, 99.9 %), where the lag-1 method alone — allantools'
/// (`ci.autocorr_noise_id`, identical to ours on 100 seeds of each type) — manages 80–91 %,
/// 28–47 % and 80–86 % at 30–60 averages and nothing below 30. The 68.3 % intervals then
/// cover the exact deviation at 68.3 % ± 3 points for each type: 2400 independent trials
/// have a standard error of 0.95 points, so 3 points is 3.2σ (measured here 70.4 %, 68.1 %,
/// 68.4 %).
#[test]
fn noise_types_and_interval_coverage_at_few_averages() {
    use gfins::allan::confidence::{identify_noise, noise_id, overlapping_adev_with_ci};
    let n = 6000;
    let ms = [100usize, 120, 150, 200, 240, 300];
    let seeds = 400u64;
    for alpha in [0, -1, -2] {
        let (mut right, mut lag1_right, mut covered) = (0, 0, 0);
        for seed in 0..seeds {
            for (i, &m) in ms.iter().enumerate() {
                let s = 10_000 * (alpha + 3) as u64 + ms.len() as u64 * seed + i as u64;
                let (y, var) = typed_series(alpha, n, s);
                let id = identify_noise(&y, &[m])[0].map(|i| i.alpha);
                right += usize::from(id == Some(alpha));
                lag1_right += usize::from(noise_id(&y, m).map(|a| a.0) == Some(alpha));
                let ci = overlapping_adev_with_ci(&y, 1.0, &[m as f64], 0.683).unwrap();
                assert_eq!(ci.noise_alpha[0], id);
                let truth = var(m).sqrt();
                let (lo, hi) = (ci.adev_lo[0].unwrap(), ci.adev_hi[0].unwrap());
                covered += usize::from(lo <= truth && truth <= hi);
            }
        }
        let trials = (seeds as usize * ms.len()) as f64;
        let (right, lag1_right, covered) = (
            right as f64 / trials,
            lag1_right as f64 / trials,
            covered as f64 / trials,
        );
        assert!(right >= 0.95, "alpha {alpha}: type right at {right}");
        assert!(
            lag1_right < 0.95,
            "alpha {alpha}: the lag-1 method alone right at {lag1_right} (the case of the issue)"
        );
        assert!(
            (covered - 0.683).abs() <= 0.03,
            "alpha {alpha}: coverage {covered}"
        );
    }
}

/// The case: white rate noise, 50 000 samples, τ = 512 samples (97 averages), where
/// the lag-1 method calls it flicker phase (α = 1) on ≈ 3 % of seeds and Greenhall's EDF is
/// then 6.9× too large (988 against 144). The slope of the deviation calls it white rate noise.
#[test]
fn white_rate_noise_misread_as_flicker_phase_by_lag1_is_identified() {
    use gfins::allan::confidence::{edf_greenhall, identify_noise, noise_id, NoiseIdMethod};
    let (m, n) = (512usize, 50_000usize);
    let (seed, y) = (0..300u64)
        .map(|s| (s, typed_series(0, n, s).0))
        .find(|(_, y)| noise_id(y, m).map(|a| a.0) == Some(1))
        .expect("a seed where lag-1 says flicker phase");
    let id = identify_noise(&y, &[m])[0].unwrap();
    assert_eq!(id.alpha, 0, "seed {seed}");
    assert_eq!(id.method, NoiseIdMethod::Slope, "seed {seed}");
    let edf = |a| edf_greenhall(a, 2, m as f64, n as f64 + 1.0, true).unwrap();
    assert!(edf(1) / edf(0) > 5.0, "EDF {} against {}", edf(1), edf(0));
}
