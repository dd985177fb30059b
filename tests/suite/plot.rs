//! Charts, IEEE 952 device models, `gfins plot` and `gfins reproduce`.

use std::f64::consts::PI;
use std::path::Path;

use gfins::input::{load_device, parse_device, parse_model};
use gfins::plot::{colors, save, Chart, Figure, Series};
use gfins::psd::ieee952::{parse_coefficient, Coefficient, Ieee952, BIAS_INSTABILITY_FLOOR};
use gfins::psd::Quantity;

use crate::cli::{fails, gfins, write};
use crate::util::assert_rel;

// ---------------------------------------------------------------- IEEE 952 terms and devices

#[test]
fn ieee952_units_convert_to_si() {
    // Exact conversions: 1° = π/180 rad, 1 h = 3600 s (√h = 60 √s), g = 9.80665 m/s².
    let deg = PI / 180.0;
    let cases = [
        (
            "0.09 deg/sqrt(h)",
            Quantity::AngularVelocity,
            Coefficient::RandomWalk,
            0.09 * deg / 60.0,
        ),
        (
            "0.09 °/√hr",
            Quantity::AngularVelocity,
            Coefficient::RandomWalk,
            0.09 * deg / 60.0,
        ),
        (
            "5.4 deg/h/sqrt(Hz)",
            Quantity::AngularVelocity,
            Coefficient::RandomWalk,
            5.4 * deg / 3600.0,
        ),
        (
            "1.8 deg/h",
            Quantity::AngularVelocity,
            Coefficient::BiasInstability,
            1.8 * deg / 3600.0,
        ),
        (
            "2 deg/h/sqrt(h)",
            Quantity::AngularVelocity,
            Coefficient::RateRandomWalk,
            2.0 * deg / 3600.0 / 60.0,
        ),
        (
            "0.008 m/s/sqrt(h)",
            Quantity::LinearAcceleration,
            Coefficient::RandomWalk,
            0.008 / 60.0,
        ),
        (
            "3.6 µg",
            Quantity::LinearAcceleration,
            Coefficient::BiasInstability,
            3.6e-6 * 9.806_65,
        ),
        (
            "25ug/√Hz",
            Quantity::LinearAcceleration,
            Coefficient::RandomWalk,
            25e-6 * 9.806_65,
        ),
        (
            "1e-7 m/s^2/sqrt(s)",
            Quantity::LinearAcceleration,
            Coefficient::RateRandomWalk,
            1e-7,
        ),
    ];
    for (text, q, c, want) in cases {
        let got = parse_coefficient(text, q, c, "f").unwrap();
        assert_rel(text, got, want, 1e-14);
    }
    for (text, q, needle) in [
        (
            "0.09 deg/sqrt(h)",
            Quantity::LinearAcceleration,
            "unknown unit \"deg/sqrt(h)\" for an accelerometer",
        ),
        ("0.09", Quantity::AngularVelocity, "has no unit"),
        (
            "fast deg/h",
            Quantity::AngularVelocity,
            "expected \"<number> <unit>\"",
        ),
        (
            "-1 deg/h",
            Quantity::AngularVelocity,
            "must be finite and >= 0",
        ),
        (
            "NaN deg/h",
            Quantity::AngularVelocity,
            "must be finite and >= 0",
        ),
    ] {
        let e = parse_coefficient(text, q, Coefficient::RandomWalk, "random_walk")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("random_walk") && e.contains(needle),
            "{text}: {e}"
        );
    }
}

#[test]
fn ieee952_adev_is_the_allan_integral_of_its_psd() {
    // σ²(τ) = N²/τ + (2 ln2/π)B² + K²τ/3 must equal 2∫G sin⁴(πfτ)/(πfτ)² df of the one-sided
    // PSD 2N² + B²/(πf) + K²/(2π²f²). The band [1e-7, 1e5] Hz truncates: white above 1e5 Hz
    // loses ~1/(π² 1e5 τ) ≤ 1e-5 relative at τ ≥ 0.1 s; flicker below 1e-7 Hz at τ ≤ 100 s
    // loses ≈ (πfτ)²-small; the RRW tail below 1e-7 Hz is ≈ 1e-6 relative. Bound 1e-3.
    let m = Ieee952::new(Quantity::AngularVelocity, 2.6e-5, 1.3e-5, 4e-7).unwrap();
    let taus = [0.1, 1.0, 10.0, 100.0];
    let psd = |f: f64| gfins::Psd::psd(&m, f);
    let num = gfins::allan::adev_from_psd(&psd, 1e-7, 1e5, &taus).unwrap();
    for (t, v) in taus.iter().zip(num) {
        assert_rel(&format!("tau {t}"), v, m.adev(*t), 1e-3);
    }
    // The flicker floor alone: 0.664·B (IEEE 952's constant √(2 ln2/π)).
    let b = Ieee952::new(Quantity::AngularVelocity, 0.0, 1.0, 0.0).unwrap();
    assert_rel("floor", b.adev(3.0), BIAS_INSTABILITY_FLOOR, 1e-12);
    assert_rel(
        "√(2 ln2/π)",
        BIAS_INSTABILITY_FLOOR,
        (2.0 * 2f64.ln() / PI).sqrt(),
        1e-10,
    );
    assert!(Ieee952::new(Quantity::AngularVelocity, 0.0, 0.0, 0.0).is_err());
}

#[test]
fn ieee952_model_term_becomes_power_laws() {
    let text = "name = \"MEMS\"\nprovenance = \"test\"\n[[term]]\nkind = \"ieee952\"\n\
                random_walk = \"1e-4 m/s^2/sqrt(Hz)\"\nbias_instability_adev = \"1 ug\"\n";
    let m = parse_model(text, "mems.toml", None).unwrap();
    assert_eq!(m.terms().len(), 2);
    let rec = gfins::Record::new(100.0, 1000.0).unwrap();
    let band = m.band_limited(&rec).unwrap();
    // One-sided white level 2N² and flicker B²/(πf) with B = 1 µg / 0.664.
    let b = 1e-6 * 9.806_65 / BIAS_INSTABILITY_FLOOR;
    assert_rel(
        "G(1 Hz)",
        gfins::Psd::psd(&band, 1.0),
        2e-8 + b * b / PI,
        1e-12,
    );
    assert_rel(
        "G(10 Hz)",
        gfins::Psd::psd(&band, 10.0),
        2e-8 + b * b / (10.0 * PI),
        1e-12,
    );
    let bad = text.replace("1e-4 m/s^2/sqrt(Hz)", "1e-4 deg/sqrt(h)");
    let e = parse_model(&bad, "mems.toml", None)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("mems.toml:3: term 1: random_walk: unknown unit"),
        "{e}"
    );
    let both = format!("{text}bias_instability = \"1 ug\"\n");
    let e = parse_model(&both, "mems.toml", None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("not both"), "{e}");
}

#[test]
fn bundled_devices_carry_their_datasheet_values() {
    let deg_h = PI / 180.0 / 3600.0;
    let adis = load_device(Path::new("adis16490")).unwrap();
    let g = adis.gyro.unwrap();
    let a = adis.accelerometer.unwrap();
    // Allan floors are the data sheet's in-run bias stability; random walks at τ = 1 h.
    assert_rel(
        "gyro floor",
        g.bias_instability() * BIAS_INSTABILITY_FLOOR,
        1.8 * deg_h,
        1e-12,
    );
    assert_rel("ARW", g.random_walk(), 0.09 * PI / 180.0 / 60.0, 1e-12);
    assert_rel(
        "accel floor",
        a.bias_instability() * BIAS_INSTABILITY_FLOOR,
        3.6e-6 * 9.806_65,
        1e-12,
    );
    assert_rel("VRW", a.random_walk(), 0.008 / 60.0, 1e-12);
    assert!(!adis.uncertain.is_empty() && adis.source.contains("ADIS16490"));
    let astrix = load_device(Path::new("models/astrix-ns.toml")).unwrap();
    assert!(astrix.accelerometer.is_none());
    assert!(astrix.uncertain.iter().any(|u| u.contains("Astrix 120")));
    // At long τ a device without RRW flattens at its floor: at τ = 1e7 s the ARW term adds
    // N²/τ ≈ 3e-20 to a floor² of 2.4e-15, 1e-5 relative, well inside 1e-3.
    let fog = astrix.gyro.unwrap();
    assert_rel("FOG floor", fog.adev(1e7), 0.01 * deg_h, 1e-3);
}

#[test]
fn device_file_errors_name_the_table_and_field() {
    let base = "name = \"d\"\nsource = \"s\"\n[gyro]\nkind = \"ieee952\"\nrandom_walk = \"0.1 deg/sqrt(h)\"\n";
    assert!(parse_device(base, "d.toml").is_ok());
    for (text, needles) in [
        (
            base.replace("ieee952", "power_law"),
            vec!["d.toml:3: [gyro]", "kind = \"power_law\""],
        ),
        (
            base.replace("deg/sqrt(h)", "m/s/sqrt(h)"),
            vec!["d.toml:3: [gyro]", "random_walk", "unknown unit"],
        ),
        (
            "name = \"d\"\nsource = \"s\"\n".to_string(),
            vec!["needs an [accelerometer] or a [gyro]"],
        ),
        (
            format!("{base}colour = 1\n"),
            vec!["d.toml:6", "unknown field `colour`"],
        ),
    ] {
        let e = parse_device(&text, "d.toml").unwrap_err().to_string();
        for n in needles {
            assert!(e.contains(n), "`{n}` not in {e}");
        }
    }
}

// ------------------------------------------------------------------------------- charts

/// Decodes a PNG, checks its size and returns (pixels of `color`, non-white pixels in the top
/// `band` rows).
fn png_stats(path: &Path, w: u32, h: u32, color: gfins::plot::Rgb, band: u32) -> (usize, usize) {
    let img = image::open(path).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (w, h), "{}", path.display());
    let mut of_color = 0;
    let mut top = 0;
    for (_, y, p) in img.enumerate_pixels() {
        if p.0 == [color.0, color.1, color.2] {
            of_color += 1;
        }
        if y < band && p.0 != [255, 255, 255] {
            top += 1;
        }
    }
    (of_color, top)
}

/// Count of SVG polylines stroked with `color`.
fn polylines(svg: &str, color: gfins::plot::Rgb) -> usize {
    let stroke = format!("stroke=\"{}\"", color.hex());
    svg.split("<polyline")
        .skip(1)
        .filter(|p| p.split("/>").next().unwrap_or("").contains(&stroke))
        .count()
}

fn every_chart_kind() -> Vec<(&'static str, Figure, usize)> {
    let f: Vec<f64> = (1..=100).map(|k| k as f64 * 0.01).collect();
    let mut asd_y: Vec<f64> = f.iter().map(|x| 1e-6 / x).collect();
    asd_y[49] = 0.0; // not drawable on a log axis: splits the line
    let asd = Chart::asd("ASD", "m/s^2")
        .with(Series::line("red noise", f.clone(), asd_y, colors::LF))
        .with(Series::dashed(
            "white",
            f.clone(),
            vec![3e-6; 100],
            colors::HF,
        ));
    let taus = vec![0.01, 0.1, 1.0, 10.0, 100.0];
    let adev = Chart::adev("ADEV", "rad/s")
        .with(Series::line(
            "gyro",
            taus.clone(),
            taus.iter().map(|t| 1e-5 / t.sqrt()).collect(),
            colors::FOG,
        ))
        .with(Series::markers(
            "sim",
            taus.clone(),
            taus.iter().map(|t| 1.1e-5 / t.sqrt()).collect(),
            colors::MEMS,
        ));
    let t: Vec<f64> = (1..=50).map(|k| k as f64 * 10.0).collect();
    let unc = Chart::uncertainty("Position", "95 % |error|", "m")
        .with(Series::line(
            "HF",
            t.clone(),
            t.iter().map(|t| (t / 100.0).powi(3)).collect(),
            colors::HF,
        ))
        .with_reference(1.0, "1 m");
    let mut rng = crate::util::Rng::new(5);
    let data: Vec<f64> = (0..2000).map(|_| rng.normal()).collect();
    let h = gfins::stats::fitted_histogram(&data, 30);
    let hist = Chart::histogram("Histogram", "x error", "m", &h);
    let series = Chart::time_series("Trace", "estimated", "m/s^2").with(Series::line(
        "x",
        t.clone(),
        t.iter().map(|t| (t / 50.0).sin()).collect(),
        colors::AXES[0],
    ));
    vec![
        ("asd", Figure::single(asd), 2),
        ("adev", Figure::single(adev), 2),
        ("uncertainty", Figure::single(unc), 1),
        ("histogram", Figure::single(hist), 3),
        ("time-series", Figure::single(series), 1),
    ]
}

#[test]
fn every_chart_kind_renders_to_png_and_svg_with_its_content() {
    let dir = tempfile::tempdir().unwrap();
    for (name, fig, n_series) in every_chart_kind() {
        let png = dir.path().join(format!("{name}.png"));
        let svg = dir.path().join(format!("{name}.svg"));
        let s1 = save(&fig, &png).unwrap();
        let s2 = save(&fig, &svg).unwrap();
        assert_eq!(s1, s2, "{name}: backends drew different things");
        let p = &s1[0];
        let drawn = p.series.iter().filter(|(_, n)| *n > 0).count();
        assert_eq!(
            drawn,
            n_series + fig.panels[0].reference_lines.len(),
            "{name}: {p:?}"
        );
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(text.starts_with("<svg"), "{name}");
        for (label, _) in &p.series {
            assert!(
                label.is_empty() || text.contains(label.as_str()),
                "{name}: legend `{label}` missing"
            );
        }
        for lbl in [&fig.panels[0].x_label, &fig.panels[0].y_label] {
            assert!(
                text.contains(lbl.as_str()),
                "{name}: axis label `{lbl}` missing"
            );
        }
        // Bars are drawn translucent: look for the first line's exact colour.
        let first = fig.panels[0]
            .series
            .iter()
            .find(|s| s.style != gfins::plot::Style::Bars)
            .unwrap()
            .color;
        let (of_color, top) = png_stats(&png, 900, 600, first, 40);
        assert!(
            of_color > 100,
            "{name}: only {of_color} pixels of the first series' colour"
        );
        assert!(
            top > 50,
            "{name}: no title text rendered (bundled font): {top} pixels"
        );
    }
}

#[test]
fn log_axes_span_whole_decades_and_split_at_undrawable_points() {
    let (_, fig, _) = every_chart_kind().remove(0);
    let (svg, summary) = gfins::plot::render_svg(&fig).unwrap();
    let p = &summary[0];
    // f from 0.01 to 1 Hz; y from 1e-6 to 1e-4 (1e-6/f) with the white line at 3e-6.
    assert_eq!(p.x_range, (1e-2, 1.0));
    assert_rel("y lo", p.y_range.0, 1e-6, 1e-12);
    assert_rel("y hi", p.y_range.1, 1e-4, 1e-12);
    assert_eq!(p.series[0], ("red noise".to_string(), 99));
    // Two segments around the zero, plus the legend swatch.
    assert_eq!(polylines(&svg, colors::LF), 3, "segments of the red series");
    // Decade labels as powers of ten.
    for l in ["10⁻²", "10⁻¹", "10⁰", "10⁻⁶", "10⁻⁵", "10⁻⁴"] {
        assert!(svg.contains(l), "tick {l} missing");
    }
}

#[test]
fn chart_errors_are_clear() {
    let dir = tempfile::tempdir().unwrap();
    let (_, fig, _) = every_chart_kind().remove(1);
    let pdf = dir.path().join("fig.pdf");
    let e = save(&fig, &pdf).unwrap_err().to_string();
    assert!(e.contains("output") && e.contains(".png or .svg"), "{e}");
    assert!(!pdf.exists());
    let empty = Figure::single(Chart::adev("nothing", "m").with(Series::line(
        "neg",
        vec![1.0, 2.0],
        vec![-1.0, f64::NAN],
        colors::HF,
    )));
    let e = save(&empty, &dir.path().join("e.png"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("nothing to plot"), "{e}");
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "a file was left behind"
    );
}

// ------------------------------------------------------------------------------- CLI

#[test]
fn plot_predict_and_compare_write_charts() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("budget.png");
    gfins()
        .args(["plot", "predict", "lf", "hf", "-o"])
        .arg(&png)
        .assert()
        .success();
    // 2 columns × 3 rows of 900 × 560 and a 50 px title.
    let (lf_px, top) = png_stats(&png, 1800, 1730, colors::LF, 40);
    let (hf_px, _) = png_stats(&png, 1800, 1730, colors::HF, 0);
    assert!(
        lf_px > 1000 && hf_px > 1000 && top > 100,
        "{lf_px} {hf_px} {top}"
    );
    let svg = dir.path().join("fig11.svg");
    gfins()
        .args([
            "plot",
            "compare",
            "lf",
            "hf",
            "lf-thermal",
            "--devices",
            "adis16490,astrix-ns",
            "-o",
        ])
        .arg(&svg)
        .assert()
        .success();
    let text = std::fs::read_to_string(&svg).unwrap();
    for needle in [
        "ADIS16490",
        "Astrix NS",
        "LF GF-INS",
        "HF GF-INS",
        "LF-THERMAL GF-INS",
        "Linear acceleration",
        "Angular velocity",
    ] {
        assert!(
            text.contains(needle),
            "{needle} missing from the comparison chart"
        );
    }
    // ADIS has an accelerometer and a gyro: two dashed magenta curves (plus their legend
    // swatches); Astrix only a gyro.
    assert!(polylines(&text, colors::MEMS) > polylines(&text, colors::FOG));
    assert!(polylines(&text, colors::FOG) > 0);
}

#[test]
fn plot_json_draws_saved_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let pred = dir.path().join("white.json");
    let model = write(dir.path(), "white.toml", "name = \"w\"\nprovenance = \"t\"\n[record]\nsample_rate_hz = 10.0\nduration_s = 100.0\n[[term]]\nkind = \"power_law\"\nasd_at_1hz = 1e-5\nexponent = 0.0\n");
    gfins()
        .arg("predict")
        .arg(&model)
        .args(["--format", "json", "-o"])
        .arg(&pred)
        .assert()
        .success();
    let sim = dir.path().join("sim.json");
    gfins()
        .arg("simulate")
        .arg(&model)
        .args(["--runs", "20", "--traces", "3", "--format", "json", "-o"])
        .arg(&sim)
        .assert()
        .success();
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&sim).unwrap()).unwrap();
    assert_eq!(v["traces"].as_array().unwrap().len(), 3);
    for (args, out) in [
        (vec![pred.clone()], "budget.svg"),
        (vec![sim.clone(), pred.clone()], "validation.svg"),
    ] {
        let o = dir.path().join(out);
        gfins()
            .args(["plot", "json"])
            .args(&args)
            .arg("-o")
            .arg(&o)
            .assert()
            .success();
        let text = std::fs::read_to_string(&o).unwrap();
        assert!(text.contains("Allan deviation"), "{out}");
        if out == "validation.svg" {
            assert!(text.contains("simulated (20 runs)") && text.contains("predicted"));
        }
    }
    for (kind, needle) in [("histograms", "Cauchy fit"), ("traces", "(3 realizations)")] {
        let o = dir.path().join(format!("{kind}.svg"));
        gfins()
            .args(["plot", "json"])
            .arg(&sim)
            .args(["--figure", kind, "-o"])
            .arg(&o)
            .assert()
            .success();
        assert!(
            std::fs::read_to_string(&o).unwrap().contains(needle),
            "{kind}"
        );
    }
    // Bad input: one line, non-zero exit, no output written.
    let bad = write(dir.path(), "bad.json", "{\"a\": [1, 2,\n");
    let other = write(dir.path(), "other.json", "{\"a\": 1}");
    let o = dir.path().join("x.png");
    let os = o.to_str().unwrap();
    fails(
        &["plot", "json", bad.to_str().unwrap(), "-o", os],
        &["bad.json:2:", "not JSON"],
    );
    fails(
        &["plot", "json", other.to_str().unwrap(), "-o", os],
        &["other.json", "not a gfins"],
    );
    fails(
        &[
            "plot",
            "json",
            pred.to_str().unwrap(),
            "-o",
            dir.path().join("x.pdf").to_str().unwrap(),
        ],
        &["--output", ".png or .svg"],
    );
    fails(
        &["plot", "predict", "lf", "-o", os, "--duration-s", "-5"],
        &["invalid --duration-s"],
    );
    fails(
        &[
            "plot",
            "compare",
            "lf",
            "--devices",
            "nosuch.toml",
            "-o",
            os,
        ],
        &["nosuch.toml"],
    );
    let mut broken = v.clone();
    broken["histograms"][0]["position_error_m"]["x"]["edges"] = serde_json::json!([]);
    let broken_path = write(dir.path(), "broken.json", &broken.to_string());
    fails(
        &[
            "plot",
            "json",
            broken_path.to_str().unwrap(),
            "--figure",
            "histograms",
            "-o",
            os,
        ],
        &[
            "broken.json",
            "histograms[0].position_error_m.x.edges",
            "one more edge than bins",
        ],
    );
    // A missing field, a wrong type and an invalid echoed input are named by their path.
    let budget: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&pred).unwrap()).unwrap();
    let mut missing = budget.clone();
    missing.as_object_mut().unwrap().remove("tau_s");
    let mut wrong = budget.clone();
    wrong["linear_acceleration_asd"]["x"][2] = serde_json::json!("a");
    let mut invalid = budget.clone();
    invalid["inputs"]["model"]["record"]["duration_s"] = serde_json::json!(-1.0);
    for (name, v, needles) in [
        (
            "missing.json",
            missing,
            vec!["missing.json", "missing field `tau_s`"],
        ),
        (
            "wrong.json",
            wrong,
            vec![
                "wrong.json",
                "field linear_acceleration_asd.x[2]",
                "invalid type",
            ],
        ),
        (
            "invalid.json",
            invalid,
            vec!["invalid.json", "field inputs.model.record", "duration_s"],
        ),
    ] {
        let p = write(dir.path(), name, &v.to_string());
        fails(&["plot", "json", p.to_str().unwrap(), "-o", os], &needles);
    }
    assert!(!o.exists());
}

#[test]
fn reproduce_writes_every_figure_and_a_row_per_stated_number() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rep");
    let run = gfins()
        .args(["reproduce", "--runs", "24", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let progress = String::from_utf8(run.stderr).unwrap();
    assert!(
        progress.contains("[1/16]") && progress.contains("[16/16]"),
        "{progress}"
    );
    for f in [
        "fig02-accelerometers",
        "fig04-leakage",
        "fig05-time-domain",
        "fig06-spectra",
        "fig07-histograms-hf",
        "fig08-histograms-lf",
        "fig09-uncertainty",
        "fig10-motion",
        "fig11-comparison",
        "fig12-arrays",
        "fig13-gravity",
        "fig14-tolerance",
        "validation-hf",
        "validation-lf",
    ] {
        let p = out.join(format!("{f}.png"));
        let img = image::open(&p).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(img.width() >= 900 && img.height() >= 560, "{f}");
    }
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    // The 12-sensor designs: the tensor estimator's deviations do not change under the motion.
    let design = |name: &str| -> Vec<f64> {
        let line = report
            .lines()
            .find(|l| l.starts_with(&format!("| {name} (")))
            .unwrap_or_else(|| panic!("no row for {name}"));
        line.split('|')
            .skip(3)
            .filter_map(|c| c.trim().parse::<f64>().ok())
            .collect()
    };
    for name in ["tetra12", "face12"] {
        let v = design(name);
        assert_eq!(v.len(), 8, "{name}");
        assert_eq!(v[..4], v[4..], "{name}");
    }
    // On Earth: 1 m is reached far sooner with gravity; the Schuler loop changes little by
    // 100 s. The tolerance rows are linear in σ (first order) and exact geometry agrees.
    let cells = |prefix: &str| -> Vec<Vec<String>> {
        report
            .lines()
            .filter(|l| l.starts_with(prefix))
            .map(|l| l.split('|').map(|c| c.trim().to_string()).collect())
            .collect()
    };
    let hf = cells("| HF | ");
    let reach = |case: &str| -> f64 {
        hf.iter().find(|r| r[2] == case).unwrap()[3]
            .parse()
            .unwrap()
    };
    assert!(reach("gravity, flat Earth") < 0.2 * reach("no gravity (paper)"));
    let tol: Vec<&Vec<String>> = hf.iter().filter(|r| r[2].contains("e-")).collect();
    assert_eq!(tol.len(), 5);
    for w in tol.windows(2) {
        let (a, b): (f64, f64) = (w[0][3].parse().unwrap(), w[1][3].parse().unwrap());
        assert!(
            (b / a - 10.0).abs() < 1e-2,
            "first order is linear in σ: {a} {b}"
        );
    }
    for r in &tol {
        let (first, exact): (f64, f64) = (r[3].parse().unwrap(), r[4].parse().unwrap());
        assert!((exact / first - 1.0).abs() < 0.01, "{r:?}");
    }
    let cube = design("cube");
    assert!(
        cube[4] > 10.0 * cube[0],
        "the cube's motion lines: {cube:?}"
    );
    let numbered = |columns: usize| -> Vec<Vec<&str>> {
        report
            .lines()
            .filter(|l| {
                l.starts_with("| ")
                    && l.split('|').count() == columns + 2
                    && l.split('|')
                        .nth(1)
                        .is_some_and(|c| c.trim().parse::<usize>().is_ok())
            })
            .map(|l| l.split('|').map(str::trim).collect())
            .collect()
    };
    let rows = numbered(8);
    // The recalibration table: the 17 engine rows on both models, each saying how it moved;
    // the HF angular-velocity deviation and the HF 1 m crossing move closer to the paper.
    let recal = numbered(6);
    assert_eq!(recal.len(), 17, "{report}");
    for r in &recal {
        assert!(["no", "closer", "further", "—"].contains(&r[6]), "{r:?}");
    }
    for n in ["3", "12"] {
        let r = recal.iter().find(|r| r[1] == n).unwrap();
        assert_eq!(r[6], "closer", "{r:?}");
    }
    // The paper's reported values (8), thermal limit (3), crossover (2), Cauchy onset (2), growth laws (2),
    // Figure 10 lines (4), Figure 11 statements (4), Eq. 6, the 1000x thermal ratio, engine
    // bounds (2); then the abstract's and Section 4's: thermal-limit angular velocity at 1 s
    // and 1 h, the gyro crossings (2), the abstract's 10 s, the leakage onsets (2), the
    // Discussion's thermal limit; the engine's non-Gaussian onsets (2).
    assert_eq!(rows.len(), 38, "{report}");
    let find = |q: &str| {
        rows.iter()
            .find(|r| r[2].contains(q))
            .unwrap_or_else(|| panic!("no row {q}"))
    };
    // Closed numbers: Eq. 6 is 4x low. The 1 s deviations are deterministic engine values
    // fitted to the paper's "~" figures (1.15, 1.13, 1.06 measured): 20 % is the paper's
    // one-significant-figure rounding, not a statistical bound.
    assert_eq!(find("PSD gain")[7], "4.00");
    for q in [
        "HF linear-acceleration ADEV",
        "LF linear-acceleration ADEV",
        "LF angular-velocity ADEV",
    ] {
        let ratio: f64 = find(q)[7].parse().unwrap();
        assert!((ratio - 1.0).abs() < 0.2, "{q}: {ratio}");
    }
    // The Discussion's 1e-11 against the bundled 5e-11; the HF leakage onset is an engine
    // number (55.8 s measured) against the paper's "~50 s" read off Figure 5: 20 %, its
    // one-significant-figure rounding.
    assert_eq!(find("Thermal limit of the LF accelerometer")[7], "5.00");
    let onset: f64 = find("HF linear acceleration diverges")[7].parse().unwrap();
    assert!((onset - 1.0).abs() < 0.2, "HF onset ratio {onset}");
    // The Figure 10 lines are found at their frequencies even with 24 runs (they stand
    // 100x above the noise).
    for r in rows.iter().filter(|r| r[2].starts_with("Fig. 10")) {
        assert_eq!(r[7], "1.00", "{r:?}");
    }
    // Every row explains itself.
    assert!(rows.iter().all(|r| r[8].len() > 20));
}

#[test]
fn simulator_traces_are_estimates_and_change_nothing_else() {
    use gfins::simulate::{simulate, SimulationSettings};
    let m = gfins::input::load_model(Path::new("lf")).unwrap();
    let cube = gfins::SensorArray::cube(0.25).unwrap();
    let motion = gfins::input::parse_motion(
        "[[angular_acceleration]]\naxis = \"z\"\namplitude_rad_s2 = 3e-3\nfrequency_hz = 0.02\n",
        "z.toml",
    )
    .unwrap();
    let mut s = SimulationSettings::new(gfins::Record::new(1.0, 500.0).unwrap());
    s.runs = 5;
    s.seed = 9;
    s.motion = Some(motion.clone());
    let plain = simulate(&m, &cube, &s, &|_| {}).unwrap();
    s.trace_runs = 2;
    s.trace_points = 500;
    let traced = simulate(&m, &cube, &s, &|_| {}).unwrap();
    assert_eq!(
        plain.linear_acceleration_asd,
        traced.linear_acceleration_asd
    );
    assert_eq!(plain.position_error_p95_m, traced.position_error_p95_m);
    assert!(plain.traces.is_empty());
    assert_eq!(traced.traces.len(), 2);
    assert_eq!(traced.trace_time_s.len(), 500);
    // Estimated Ω̇_z = injected + noise: the LF angular-acceleration noise is ~1e-5 rad/s²
    // (σ² = 8·∫G, G = 2.5e-15/f² from 1/T), so over 500 samples |error| < 1e-4 and > 0.
    let tr = &traced.traces[0];
    let err: Vec<f64> = traced
        .trace_time_s
        .iter()
        .zip(&tr.angular_acceleration_rad_s2.z)
        .map(|(&t, &v)| v - motion.angular_acceleration(t)[2])
        .collect();
    let max = err.iter().fold(0.0f64, |a, e| a.max(e.abs()));
    assert!(max < 1e-4 && max > 1e-8, "max |error| {max}");
    assert_ne!(traced.traces[0], traced.traces[1], "realizations differ");
    // Decimation keeps every ceil(N/points)-th sample.
    s.trace_points = 120;
    let d = simulate(&m, &cube, &s, &|_| {}).unwrap();
    assert_eq!(d.trace_time_s[1], 5.0);
    assert_eq!(
        d.traces[0].linear_acceleration_m_s2.x[1],
        tr.linear_acceleration_m_s2.x[5]
    );
}

#[test]
fn io_errors_name_the_cause_once() {
    let out = gfins()
        .args(["predict", "/nonexistent/model.toml"])
        .output()
        .unwrap();
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.matches("No such file").count(), 1, "{err}");
    assert!(err.contains("/nonexistent/model.toml"), "{err}");
}

#[test]
fn lines_leaving_a_fixed_range_are_clipped_at_its_edge() {
    // y = 1/x² from x = 1 to 100 on y ∈ [1e-2, 10]: the line leaves through the bottom at
    // x = 10 and must stop there, as one run (not vanish, not run along the edge).
    let x: Vec<f64> = (0..=20).map(|i| 10f64.powf(i as f64 / 10.0)).collect();
    let y: Vec<f64> = x.iter().map(|x| 1.0 / (x * x)).collect();
    let mut c = Chart::adev("clip", "m").with(Series::line("1/x²", x, y, colors::LF));
    c.y_range = Some((1e-2, 10.0));
    let (svg, summary) = gfins::plot::render_svg(&Figure::single(c)).unwrap();
    // Points with y ≥ 1e-2: x = 10^(i/10), i = 0..=10 → 11 drawn.
    assert_eq!(summary[0].series[0].1, 11);
    assert_eq!(summary[0].y_range, (1e-2, 10.0));
    assert_eq!(
        polylines(&svg, colors::LF),
        2,
        "one run plus the legend swatch"
    );
}

/// A saved check file draws its simulation against its prediction.
#[test]
fn plot_json_draws_a_check_file() {
    let dir = tempfile::tempdir().unwrap();
    let model = crate::cli::write(
        dir.path(),
        "w.toml",
        "name = \"w\"\nprovenance = \"t\"\n[record]\nsample_rate_hz = 4.0\nduration_s = 256.0\n\
         [[term]]\nkind = \"power_law\"\nasd_at_1hz = 1e-5\nexponent = 0.0\n",
    );
    let json = dir.path().join("c.json");
    // The comparison may pass or fail at this run count; either way the file is written.
    let _ = crate::cli::gfins()
        .arg("check")
        .arg(&model)
        .args(["--runs", "40", "--format", "json", "-o"])
        .arg(&json)
        .output()
        .unwrap();
    let svg = dir.path().join("c.svg");
    crate::cli::gfins()
        .args(["plot", "json"])
        .arg(&json)
        .arg("-o")
        .arg(&svg)
        .assert()
        .success();
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("simulated (40 runs)") && text.contains("predicted"));
}
