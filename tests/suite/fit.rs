//! IEEE 952 fits (`gfins fit`): exact recovery from closed-form deviations, and the round trip
//! model → the simulator's noise generator → series → fit, whose stated uncertainties must
//! cover the true coefficients.

use gfins::allan::fit::{fit_ieee952, fit_series, FitTerm};
use gfins::psd::{AccelerometerModel, Ieee952, Quantity, Shape, Term};
use gfins::synthesis::noise::{NoiseGenerator, NoiseScratch};
use gfins::synthesis::rng::Stream;
use gfins::Record;

use crate::util::assert_rel;

fn closed_form(q: f64, n: f64, b: f64, k: f64, r: f64, t: f64) -> f64 {
    (3.0 * q * q / (t * t)
        + n * n / t
        + 2.0 * std::f64::consts::LN_2 / std::f64::consts::PI * b * b
        + k * k * t / 3.0
        + r * r * t * t / 2.0)
        .sqrt()
}

/// Every coefficient back to 1e-6 from exact closed-form points (the `--from-adev` case), with
/// all five terms and with the default three.
#[test]
fn exact_points_recover_the_coefficients() {
    let (q, n, b, k, r) = (2e-5, 3e-4, 5e-5, 2e-6, 1e-8);
    let taus: Vec<f64> = (0..18).map(|i| 0.01 * 2f64.powi(i)).collect();
    let adev: Vec<f64> = taus
        .iter()
        .map(|&t| closed_form(q, n, b, k, r, t))
        .collect();
    let fit = fit_ieee952(&taus, &adev, None, &FitTerm::ALL).unwrap();
    for (term, v) in FitTerm::ALL.into_iter().zip([q, n, b, k, r]) {
        assert_rel(term.name(), fit.value(term), v, 1e-6);
    }
    assert!(
        fit.residual.iter().all(|e| e.abs() < 1e-9),
        "{:?}",
        fit.residual
    );
    let adev: Vec<f64> = taus
        .iter()
        .map(|&t| closed_form(0.0, n, b, k, 0.0, t))
        .collect();
    let fit = fit_ieee952(&taus, &adev, None, &FitTerm::DEFAULT).unwrap();
    for (term, v) in FitTerm::DEFAULT.into_iter().zip([n, b, k]) {
        assert_rel(term.name(), fit.value(term), v, 1e-6);
    }
    // A term absent from the data is fitted as zero (non-negative least squares) and marked
    // unresolved, with an upper limit.
    let fit = fit_ieee952(&taus, &adev, None, &FitTerm::ALL).unwrap();
    for c in &fit.coefficients {
        let absent = matches!(c.term, FitTerm::Quantization | FitTerm::RateRamp);
        assert_eq!(c.resolved, !absent, "{:?}", c);
    }
}

fn series(model: &AccelerometerModel, record: &Record, seed: u64) -> Vec<f64> {
    let band = model.band_limited(record).unwrap();
    let g = NoiseGenerator::new(&band, record);
    let mut out = vec![vec![0.0; g.len()]];
    g.generate(
        &mut Stream::new(seed, 0),
        &mut NoiseScratch::default(),
        &mut out,
    );
    out.pop().unwrap()
}

/// Round trip: N, B, K as an IEEE 952 model → series of 2¹⁶ samples from the simulator's
/// generator → fit (40 bootstrap replicas). The truth must lie within ±2σ (95 % for a Gaussian estimate)
/// of the fitted value in at least 90 % of 120 seeds, for each coefficient.
///
/// 120 seeds, not 40: N's intervals cover ~92 % (110 of these 120 seeds, with the generator's
/// 4N lines and with its split lines alike), and with 40 seeds a coverage of 92 % falls below
/// 90 % (35 of 40) with probability ~0.3, so that any change of the realizations could fail
/// the test by chance; with 120 the same threshold misses a 92 % coverage with probability
/// ~0.13 and a 95 % one with ~0.002.
#[test]
fn round_trip_coverage() {
    let (n, b, k) = (1e-4, 2e-5, 4e-7);
    let m = Ieee952::new(Quantity::LinearAcceleration, n, b, k).unwrap();
    let record = Record::new(10.0, 6553.6).unwrap();
    // IEEE 952's terms have power down to f = 0; here they keep it down to 1/(4T).
    let terms: Vec<Term> = m
        .power_laws()
        .into_iter()
        .map(|p| {
            Term::new(Shape::PowerLaw(p))
                .with_band(Some(0.25 / record.duration_s()), None)
                .unwrap()
        })
        .collect();
    let model = AccelerometerModel::new("nbk", terms).unwrap();
    let seeds = 120;
    let mut inside = [0usize; 3];
    let mut z = [Vec::new(), Vec::new(), Vec::new()];

    for seed in 0..seeds {
        let y = series(&model, &record, seed);
        let fit = fit_series(&y, 10.0, &FitTerm::DEFAULT, 40, 1000 + seed).unwrap();
        for (i, (term, truth)) in FitTerm::DEFAULT.into_iter().zip([n, b, k]).enumerate() {
            let c = fit.coefficients.iter().find(|c| c.term == term).unwrap();
            let zz = (c.value - truth) / c.sigma;

            z[i].push(zz);
            if zz.abs() <= 2.0 {
                inside[i] += 1;
            }
        }
    }
    for i in 0..3 {
        assert!(
            inside[i] * 10 >= seeds as usize * 9,
            "{i}: {inside:?} of {seeds}"
        );
        // Coverage alone would pass inflated uncertainties: the standardised errors must also
        // spread like N(0, 1) (the sample SD of 40 has SD ≈ 0.11; ±3 of it).
        let mean = z[i].iter().sum::<f64>() / z[i].len() as f64;
        let sd = (z[i].iter().map(|x| (x - mean).powi(2)).sum::<f64>() / z[i].len() as f64).sqrt();
        assert!(
            (0.67..1.33).contains(&sd),
            "{i}: SD of (fit − truth)/σ = {sd}"
        );
        assert!(mean.abs() < 0.5, "{i}: mean of (fit − truth)/σ = {mean}");
    }
}

/// `gfins fit --from-adev` on exact closed-form points: every coefficient to 1e-6, the model
/// file it writes loads in predict with the one-sided PSDs 2N², B²/(πf), K²/(2π²f²), and bad
/// input is a one-line error with nothing written.
#[cfg(feature = "cli")]
#[test]
fn cli_from_adev_and_model_file() {
    use crate::cli::{gfins, write};
    let dir = tempfile::tempdir().unwrap();
    let (n, b, k) = (3e-4, 5e-5, 2e-6);
    let mut csv = String::from("# a datasheet curve\ntau_s,adev\n");
    for i in 0..16 {
        let t = 0.01 * 2f64.powi(i);
        csv += &format!("{t:e},{:e}\n", closed_form(0.0, n, b, k, 0.0, t));
    }
    let table = write(dir.path(), "adev.csv", &csv);
    let model = dir.path().join("fit.toml");
    let out = gfins()
        .args(["fit", "--from-adev"])
        .arg(&table)
        .arg("--output")
        .arg(&model)
        .args(["--format", "json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let coef = |s: &str| -> f64 {
        v["coefficients"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["symbol"] == s)
            .unwrap()["value"]
            .as_f64()
            .unwrap()
    };
    assert_rel("N", coef("N"), n, 1e-6);
    assert_rel("B", coef("B"), b, 1e-6);
    assert_rel("K", coef("K"), k, 1e-6);
    assert_eq!(v["weighting"], "relative");
    let m = gfins::input::load_model(&model).unwrap();
    let band = m
        .band_limited(&Record::new(100.0, 1000.0).unwrap())
        .unwrap();
    let pi = std::f64::consts::PI;
    let f = 0.37;
    let want = 2.0 * n * n + b * b / (pi * f) + k * k / (2.0 * pi * pi * f * f);
    assert_rel("model PSD", gfins::Psd::psd(&band, f), want, 1e-5);
    // Bad input: one line naming the file and line or flag, nothing written.
    let bad = write(dir.path(), "bad.csv", "tau_s,adev\n1,2e-4\n2,nan\n");
    let gone = dir.path().join("never.toml");
    for (args, needle) in [
        (
            vec!["fit", "--from-adev", bad.to_str().unwrap()],
            "bad.csv:3",
        ),
        (
            vec![
                "fit",
                "--from-adev",
                table.to_str().unwrap(),
                "--terms",
                "white,pink",
            ],
            "--terms",
        ),
        (vec!["fit", table.to_str().unwrap()], "--sample-rate-hz"),
        (
            vec![
                "fit",
                "--from-adev",
                table.to_str().unwrap(),
                "--output",
                table.to_str().unwrap(),
            ],
            "it is the input",
        ),
    ] {
        let mut cmd = gfins();
        cmd.args(&args);
        if !args.contains(&"--output") {
            cmd.arg("--output").arg(&gone);
        }
        let out = cmd.output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(!gone.exists());
    }
}

/// `gfins fit` on a series: the report's seed and replicas, and the series form of the
/// round trip through the CLI (white noise: N within 3σ; the fit states its bootstrap).
#[cfg(feature = "cli")]
#[test]
fn cli_series_fit() {
    use crate::cli::{gfins, write};
    let dir = tempfile::tempdir().unwrap();
    let model = AccelerometerModel::white(1e-4).unwrap();
    let y = series(&model, &Record::new(10.0, 1638.4).unwrap(), 3);
    let text: String = y.iter().map(|v| format!("{v:e}\n")).collect();
    let data = write(dir.path(), "y.txt", &text);
    let out = gfins()
        .args(["fit"])
        .arg(&data)
        .args([
            "--sample-rate-hz",
            "10",
            "--terms",
            "white",
            "--bootstrap",
            "50",
            "--seed",
            "9",
        ])
        .args(["--format", "json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["bootstrap_seed"], 9);
    assert_eq!(v["bootstrap_replicas"], 50);
    let c = &v["coefficients"][0];
    let (val, sig) = (c["value"].as_f64().unwrap(), c["sigma"].as_f64().unwrap());
    // One-sided 2N² = G₀ = 1e-8: N = 7.07e-5.
    let truth = (1e-8f64 / 2.0).sqrt();
    assert!(
        (val - truth).abs() < 3.0 * sig,
        "{val} ± {sig} against {truth}"
    );
    assert!(sig < 0.05 * truth, "{sig}");
}
