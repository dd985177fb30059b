//! Model files: the TOML contract, measured spectra, band resolution, error locations.

use std::path::Path;

use gfins::input::model_file::parse_model;
use gfins::psd::{Extrapolation, MeasuredSpectrum};
use gfins::{Psd, Record};

use crate::util::assert_rel;

fn err(text: &str) -> String {
    parse_model(text, "m.toml", None).unwrap_err().to_string()
}

const HEAD: &str = "name = \"t\"\nprovenance = \"p\"\n";

#[test]
fn contract_example_parses() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("hf-measured.csv"),
        "frequency_hz,asd\n0.0001,1e-3\n1,1e-5\n1000,1e-6\n",
    )
    .unwrap();
    let text = r#"
name = "LF opto-mechanical accelerometer (thermal limit)"
provenance = "where the numbers come from"
[record]                 # optional defaults for predict/simulate
sample_rate_hz = 1.0
duration_s = 10000.0
[[term]]
kind = "power_law"       # G(f) = psd_at_1hz * f^exponent
asd_at_1hz = 5e-11       # or psd_at_1hz; exactly one of the two
exponent = -1.0          # PSD exponent
f_min_hz = 1e-5          # optional band limits (> 0 for PSD exponents <= -1)
f_max_hz = 1e9
[[term]]
kind = "measured"        # CSV with a header: frequency_hz and either asd or psd
file = "hf-measured.csv" # relative to the model file
"#;
    let m = parse_model(text, "x.toml", Some(dir.path())).unwrap();
    assert_eq!(m.terms().len(), 2);
    assert_eq!(m.record(), Some(Record::new(1.0, 10_000.0).unwrap()));
    let band = m.band_limited(&m.record().unwrap()).unwrap();
    // f_min_hz given explicitly: the flicker term starts there; measured defaults to 1/T.
    assert_eq!(band.terms[0].lo_hz, 1e-5);
    assert_rel("measured lo", band.terms[1].lo_hz, 1e-4, 1e-12);
    assert_rel("nyquist", band.terms[0].hi_hz, 0.5, 1e-12);
    // At 1 Hz: 2.5e-21 + 1e-10.
    assert_rel(
        "sum at 1 Hz",
        band.psd(0.4),
        2.5e-21 / 0.4 + band.terms[1].psd(0.4),
        1e-12,
    );
}

#[test]
fn lowest_frequency_rule() {
    let text = format!(
        "{HEAD}[[term]]\nkind=\"power_law\"\npsd_at_1hz=1.0\nexponent=0.0\n\
         [[term]]\nkind=\"power_law\"\npsd_at_1hz=1.0\nexponent=-0.5\n\
         [[term]]\nkind=\"power_law\"\npsd_at_1hz=1.0\nexponent=-1.0\n\
         [[term]]\nkind=\"power_law\"\npsd_at_1hz=1.0\nexponent=-2.0\nf_min_hz=1e-6\n"
    );
    let m = parse_model(&text, "m.toml", None).unwrap();
    let b = m.band_limited(&Record::new(10.0, 100.0).unwrap()).unwrap();
    let lo: Vec<f64> = b.terms.iter().map(|t| t.lo_hz).collect();
    assert_eq!(lo, vec![0.0, 0.0, 0.01, 1e-6]);
}

#[test]
fn measured_interpolation_is_log_log() {
    // Power-law data are reproduced exactly between and (extrapolated) beyond the points.
    let f = vec![0.1, 1.0, 10.0];
    let g: Vec<f64> = f.iter().map(|x: &f64| 4e-6 * x.powf(-1.5)).collect();
    let m = MeasuredSpectrum::new("mem", f, g, Extrapolation::PowerLaw).unwrap();
    for x in [0.01, 0.3, 1.0, 2.7, 50.0] {
        assert_rel(
            &format!("f={x}"),
            m.psd(x),
            4e-6 * f64::powf(x, -1.5),
            1e-12,
        );
    }
}

#[test]
fn measured_coverage_is_checked() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("s.csv"),
        "frequency_hz,psd\n0.01,1e-6\n10,1e-8\n",
    )
    .unwrap();
    let text = format!("{HEAD}[[term]]\nkind=\"measured\"\nfile=\"s.csv\"\n");
    let m = parse_model(&text, "m.toml", Some(dir.path())).unwrap();
    let e = m
        .band_limited(&Record::new(100.0, 1000.0).unwrap())
        .unwrap_err()
        .to_string();
    assert!(e.contains("s.csv") && e.contains("extrapolate"), "{e}");
    let text = format!("{text}extrapolate=\"power_law\"\n");
    let m = parse_model(&text, "m.toml", Some(dir.path())).unwrap();
    assert!(m.band_limited(&Record::new(100.0, 1000.0).unwrap()).is_ok());
}

#[test]
fn toml_errors_name_file_line_and_field() {
    let unknown = err(&format!(
        "{HEAD}colour = 3\n[[term]]\nkind=\"power_law\"\npsd_at_1hz=1.0\nexponent=0.0\n"
    ));
    assert!(
        unknown.starts_with("m.toml:3:") && unknown.contains("colour"),
        "{unknown}"
    );
    let unknown_term = err(&format!(
        "{HEAD}[[term]]\nkind=\"power_law\"\npsd_at_1hz=1.0\nexponent=0.0\nslope=1\n"
    ));
    assert!(
        unknown_term.contains("slope") && unknown_term.starts_with("m.toml:"),
        "{unknown_term}"
    );
    let both = err(&format!(
        "{HEAD}[[term]]\nkind=\"power_law\"\npsd_at_1hz=1.0\nasd_at_1hz=1.0\nexponent=0.0\n"
    ));
    assert!(
        both.starts_with("m.toml:3: term 1") && both.contains("exactly one"),
        "{both}"
    );
    let neither = err(&format!(
        "{HEAD}[[term]]\nkind=\"power_law\"\nexponent=0.0\n"
    ));
    assert!(neither.contains("asd_at_1hz"), "{neither}");
    let missing = err(&format!(
        "{HEAD}[[term]]\nkind=\"power_law\"\npsd_at_1hz=1.0\n"
    ));
    assert!(missing.contains("exponent"), "{missing}");
    let negative = err(&format!(
        "{HEAD}[[term]]\nkind=\"power_law\"\npsd_at_1hz=-1.0\nexponent=0.0\n"
    ));
    assert!(negative.contains("psd_at_1hz"), "{negative}");
    let nan = err(&format!(
        "{HEAD}[[term]]\nkind=\"power_law\"\nasd_at_1hz=nan\nexponent=0.0\n"
    ));
    assert!(nan.contains("asd_at_1hz"), "{nan}");
    let band = err(&format!("{HEAD}[[term]]\nkind=\"power_law\"\npsd_at_1hz=1.0\nexponent=0.0\nf_min_hz=2.0\nf_max_hz=1.0\n"));
    assert!(band.contains("f_max_hz"), "{band}");
    let kind = err(&format!("{HEAD}[[term]]\nkind=\"pink\"\n"));
    assert!(kind.contains("pink"), "{kind}");
    let no_terms = err(HEAD);
    assert!(no_terms.contains("term"), "{no_terms}");
    let no_name =
        err("provenance = \"p\"\n[[term]]\nkind=\"power_law\"\npsd_at_1hz=1.0\nexponent=0.0\n");
    assert!(no_name.contains("name"), "{no_name}");
    let rec = err(&format!("{HEAD}[record]\nsample_rate_hz=0.0\nduration_s=10.0\n[[term]]\nkind=\"power_law\"\npsd_at_1hz=1.0\nexponent=0.0\n"));
    assert!(rec.contains("sample_rate_hz"), "{rec}");
    for e in [unknown, both, neither, negative, band] {
        assert!(!e.contains('\n'), "one line: {e}");
    }
}

#[test]
fn csv_errors_name_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "frequency_hz,psd\n1,1e-6\n0.5,1e-6\n",
            "s.csv:3",
            "increase",
        ),
        ("frequency_hz,psd\n1,1e-6\n2,NaN\n", "s.csv:3", "finite"),
        ("frequency_hz,psd\n1,1e-6\n2,-1\n", "s.csv:3", "> 0"),
        (
            "frequency_hz,psd\n1,1e-6\n2,abc\n",
            "s.csv:3",
            "not a number",
        ),
        ("frequency_hz,psd\n0,1e-6\n2,1\n", "s.csv:2", "> 0"),
        (
            "frequency_hz,asd,psd\n1,1,1\n2,1,1\n",
            "s.csv:1",
            "exactly one",
        ),
        ("freq,psd\n1,1\n2,1\n", "s.csv:1", "frequency_hz"),
    ];
    for (content, loc, what) in cases {
        let p = dir.path().join("s.csv");
        std::fs::write(&p, content).unwrap();
        let e = MeasuredSpectrum::from_csv(&p, Extrapolation::None)
            .unwrap_err()
            .to_string();
        assert!(e.contains(loc) && e.contains(what), "{content:?}: {e}");
    }
    let missing = MeasuredSpectrum::from_csv(Path::new("/nonexistent/x.csv"), Extrapolation::None);
    assert!(missing
        .unwrap_err()
        .to_string()
        .contains("/nonexistent/x.csv"));
}

/// Error lines come from the TOML spans, whatever the layout: a `[[term]]` mentioned in a
/// comment does not shift them, and inline arrays of tables get their own line.
#[test]
fn term_errors_name_the_line_of_the_term() {
    let commented = "name = \"x\"\nprovenance = \"p\"\n\n# a [[term]] in a comment\n[[term]]\n\
                     kind = \"power_law\"\nasd_at_1hz = -1.0\nexponent = 0.0\n";
    let err = gfins::input::parse_model(commented, "c.toml", None)
        .unwrap_err()
        .to_string();
    assert!(err.starts_with("c.toml:5: term 1: asd_at_1hz"), "{err}");
    let inline = "name = \"x\"\nprovenance = \"p\"\nterm = [\n  { kind = \"power_law\", \
                  asd_at_1hz = 1e-6, exponent = 0.0 },\n  { kind = \"power_law\", asd_at_1hz = \
                  -1.0, exponent = 0.0 } ]\n";
    let err = gfins::input::parse_model(inline, "i.toml", None)
        .unwrap_err()
        .to_string();
    assert!(err.starts_with("i.toml:5: term 2: asd_at_1hz"), "{err}");
    // Six sensors, two lines apart after a comment line; the third has no axis (line 8).
    let mut array = String::from("# [[sensor]] tables follow\n");
    for i in 0..6 {
        let axis = if i == 2 { "[0, 0, 0]" } else { "[1, 1, 0]" };
        array += &format!(
            "[[sensor]]\nposition_m = [0, 0, {}]\naxis = {axis}\n",
            i as f64 * 0.1
        );
    }
    let err = gfins::input::parse_array(&array, "a.toml")
        .unwrap_err()
        .to_string();
    assert!(err.starts_with("a.toml:8: sensor 3"), "{err}");
}
