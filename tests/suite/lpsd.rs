//! LPSD (`gfins psd --log-frequency`): against the `lpsd` package's stored output, white-noise
//! levels and spreads for both windows, and the output loading as a measured term.

use gfins::psd::lpsd::{lpsd, LpsdSettings, LpsdWindow};
use gfins::psd::{Extrapolation, MeasuredSpectrum};

use crate::util::Rng;

/// The series of `tests/data/lpsd_reference.csv`: u − ½ plus 1 % of its running sum (white
/// and random-walk parts), u from SplitMix64 seed 2006 (exact arithmetic: bit-identical to
/// the Python that made the reference).
fn reference_series() -> Vec<f64> {
    let mut rng = Rng::new(2006);
    let mut acc = 0.0;
    (0..8192)
        .map(|_| {
            let u = rng.uniform() - 0.5;
            acc += u;
            u + 0.01 * acc
        })
        .collect()
}

/// Same frequency plan as lpsd 1.0.6 (to 1e-12); where one segment is averaged the PSD is the
/// same to the package's float32 output (1e-6); elsewhere within 4 standard errors of ours.
/// (The package's running mean divides by j instead of j + 1, dropping the first segment:
/// with K segments the two differ by one segment's share, a statistical-size difference.)
#[test]
fn matches_the_lpsd_package() {
    let y = reference_series();
    let mut s = LpsdSettings::new(100);
    s.averages = 50;
    s.overlap = Some(0.5);
    let ours = lpsd(&y, 10.0, &s).unwrap();
    let reference = MeasuredSpectrum::from_csv(
        "tests/data/lpsd_reference.csv".as_ref(),
        Extrapolation::None,
    )
    .unwrap();
    let f = reference.frequency_hz();
    assert_eq!(ours.frequency_hz.len(), f.len());
    let mut within = 0;
    for i in 0..f.len() {
        assert!((ours.frequency_hz[i] / f[i] - 1.0).abs() < 1e-12, "f[{i}]");
        let (a, b) = (ours.psd[i], reference.psd_values()[i]);
        let k = ours.averages[i];
        // One segment has no spread to report (issue 27, class 7); two or more have one.
        assert_eq!(ours.psd_std[i].is_some(), k >= 2, "{i} (K = {k})");
        if k == 1 {
            assert!((a / b - 1.0).abs() < 1e-6, "{i}: {a} vs {b}");
        } else {
            // The two means differ by one segment's share, (X₀ − mean)/K, of SD ≈ psd_std/K:
            // well inside the standard error psd_std/√(K − 1); 4 of it leaves room for the
            // package's float32 output and the overlap's correlation.
            let se = ours.psd_std[i].unwrap() / (k as f64 - 1.0).sqrt();
            assert!(
                (a - b).abs() <= 4.0 * se,
                "{i} (K = {k}): {a} vs {b}, se {se}"
            );
            if (a / b - 1.0).abs() <= 2.0 / k as f64 + 1e-6 {
                within += 1;
            }
        }
    }
    // One segment's share of K: most points differ by less than 2/K.
    assert!(within * 10 >= 8 * f.len(), "{within} of {}", f.len());
}

/// White noise of variance σ² has the one-sided PSD 2σ²/fs at every frequency, and one
/// segment's |DFT|² is exponential (standard deviation = mean): both windows, to the spread
/// of the average over the high-K points.
#[test]
fn white_noise_level_and_spread() {
    let mut rng = Rng::new(7);
    let y: Vec<f64> = (0..1 << 15).map(|_| rng.normal()).collect();
    for window in [LpsdWindow::Hann, LpsdWindow::Kaiser { psll_db: 200.0 }] {
        let mut s = LpsdSettings::new(200);
        s.window = window;
        let r = lpsd(&y, 2.0, &s).unwrap();
        let idx: Vec<usize> = (0..r.psd.len()).filter(|&i| r.averages[i] >= 100).collect();
        assert!(idx.len() > 50, "{window:?}: {} points", idx.len());
        let level = idx.iter().map(|&i| r.psd[i]).sum::<f64>() / idx.len() as f64;
        let spread = idx
            .iter()
            .map(|&i| r.psd_std[i].unwrap() / r.psd[i])
            .sum::<f64>()
            / idx.len() as f64;
        // Each point's mean of K ≥ 100 exponential segments has relative SD ≈ 0.1 (a little
        // more with 50 % overlap); neighbouring points share data, so the > 50 points give the
        // level to ~1.5 %: 3 % is 2σ. One segment's |DFT|² has sd/mean = 1; its estimate from
        // K ≥ 100 segments scatters by ~0.1 and the average over the points by ~2 %: 5 % is
        // 2.5σ.
        assert!((level - 1.0).abs() < 0.03, "{window:?}: level {level}");
        assert!((spread - 1.0).abs() < 0.05, "{window:?}: spread {spread}");
        // ENBW: Hann 1.5 bins (NumPy's symmetric window: 1.5·L/(L−1)).
        if window == LpsdWindow::Hann {
            let i = idx[0];
            let bins = r.enbw_hz[i] / r.resolution_hz[i];
            let l = r.segment_len[i] as f64;
            assert!((bins / (1.5 * l / (l - 1.0)) - 1.0).abs() < 1e-9, "{bins}");
        }
    }
}

/// `gfins psd --log-frequency --format csv` loads as a measured term, PSD and standard
/// deviation kept; bad settings are one-line errors.
#[cfg(feature = "cli")]
#[test]
fn cli_output_loads_as_a_measured_term() {
    use crate::cli::{gfins, write};
    use gfins::Psd;
    let dir = tempfile::tempdir().unwrap();
    let y = reference_series();
    let text: String = y.iter().map(|v| format!("{v:e}\n")).collect();
    let data = write(dir.path(), "y.txt", &text);
    let csv = dir.path().join("spec.csv");
    let out = gfins()
        .args(["psd"])
        .arg(&data)
        .args([
            "--sample-rate-hz",
            "10",
            "--log-frequency",
            "60",
            "--format",
            "csv",
            "-o",
        ])
        .arg(&csv)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let model = write(
        dir.path(),
        "m.toml",
        "name = \"lpsd\"\nprovenance = \"p\"\n[[term]]\nkind = \"measured\"\nfile = \"spec.csv\"\n\
         extrapolate = \"power_law\"\n",
    );
    let m = gfins::input::load_model(&model).unwrap();
    let gfins::psd::Shape::Measured(spec) = m.terms()[0].shape() else {
        panic!("a measured term")
    };
    let direct = lpsd(&y, 10.0, &LpsdSettings::new(60)).unwrap();
    assert_eq!(spec.frequency_hz().len(), direct.frequency_hz.len());
    for i in 0..direct.psd.len() {
        assert!((spec.psd_values()[i] / direct.psd[i] - 1.0).abs() < 1e-12);
        // The round trip keeps the std where it is known and leaves it unknown elsewhere.
        match (spec.psd_std().unwrap()[i], direct.psd_std[i]) {
            (Some(a), Some(b)) => assert!((a - b).abs() <= 1e-12 * direct.psd[i], "{i}"),
            (a, b) => assert_eq!(a, b, "{i}"),
        }
    }
    assert!((spec.psd(direct.frequency_hz[3]) / direct.psd[3] - 1.0).abs() < 1e-12);
    for (args, needle) in [
        (vec!["--log-frequency", "1"], "--log-frequency"),
        (
            vec!["--log-frequency", "50", "--window", "flat"],
            "--window",
        ),
        (
            vec!["--log-frequency", "50", "--overlap", "1.5"],
            "--overlap",
        ),
        (
            vec!["--log-frequency", "50", "--segment-s", "10"],
            "cannot be used with",
        ),
    ] {
        let out = gfins()
            .args(["psd"])
            .arg(&data)
            .args(["--sample-rate-hz", "10"])
            .args(&args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && err.contains(needle),
            "{args:?}: {err}"
        );
    }
}

/// The top frequency of a short record with `min_bins` near 1 asked for a 2-sample segment,
/// whose symmetric Hann window is [0, 0]: its PSD was 0/0 (found by the fuzz test). Segments
/// now have at least 3 samples, and every estimate is finite and > 0 on white noise.
#[test]
fn short_segments_give_finite_estimates() {
    let mut rng = Rng::new(0);
    let y: Vec<f64> = (0..64).map(|_| rng.normal()).collect();
    for window in [LpsdWindow::Hann, LpsdWindow::Kaiser { psll_db: 100.0 }] {
        let s = LpsdSettings {
            frequencies: 2,
            averages: 1,
            min_bins: 1.0433364924400739,
            overlap: None,
            window,
        };
        let l = lpsd(&y, 2.0, &s).unwrap();
        assert!(l.segment_len.iter().all(|&n| n >= 3), "{:?}", l.segment_len);
        for (f, g) in l.frequency_hz.iter().zip(&l.psd) {
            assert!(g.is_finite() && *g > 0.0, "{window:?}: {f} Hz: {g}");
        }
    }
}
