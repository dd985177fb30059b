//! `gfins fit`: IEEE 952 coefficients from a rate series or an Allan-deviation table.

use super::*;
use gfins::allan::fit::{fit_ieee952, fit_series, FitTerm, DEFAULT_BOOTSTRAP};
use gfins::report::{FitInputs, FitReport, FIT_CONVENTION};

#[derive(Args, Debug)]
#[command(allow_negative_numbers = true)]
pub(super) struct FitArgs {
    /// Rate series in m/s^2: one number per line, or a CSV file with a header (see --column).
    /// With --from-adev, omit it.
    #[arg(required_unless_present = "from_adev", conflicts_with = "from_adev")]
    data: Option<PathBuf>,
    /// Fit an Allan-deviation table instead: a CSV with `tau_s` and `adev` columns (and
    /// optionally `edf`: without it every τ has the same relative weight), or the CSV of
    /// `gfins adev --format csv`.
    #[arg(long, value_name = "ADEV.csv")]
    from_adev: Option<PathBuf>,
    /// Sample rate of the series in Hz (with --from-adev: optional, it places the
    /// quantization term's cut-off fs/2 in the model file).
    #[arg(long, value_name = "HZ")]
    sample_rate_hz: Option<f64>,
    /// Column of a CSV file with a header holding the series.
    #[arg(long, value_name = "NAME")]
    column: Option<String>,
    /// Terms to fit, comma-separated: quantization, white, flicker, random-walk, rate-ramp.
    #[arg(
        long,
        value_name = "T,T,...",
        value_delimiter = ',',
        default_value = "white,flicker,random-walk"
    )]
    terms: Vec<String>,
    /// Parametric-bootstrap replicas for the uncertainties of a series fit (0: the weighted
    /// least squares' covariance, which ignores the correlation between τ).
    #[arg(long, value_name = "N", default_value_t = DEFAULT_BOOTSTRAP)]
    bootstrap: usize,
    /// Seed of the bootstrap (replica k uses the stream (seed, k)).
    #[arg(long, value_name = "S", default_value_t = 1)]
    seed: u64,
    /// Write the fitted noise as an accelerometer model file (TOML, one-sided power laws)
    /// that predict, simulate and check load.
    #[arg(long, short, value_name = "MODEL.toml")]
    output: Option<PathBuf>,
    /// Output format of the fit: table, json or csv.
    #[arg(long, value_name = "FORMAT", default_value = "table")]
    format: Format,
    /// Write the fit (in --format) to this file instead of standard output.
    #[arg(long, value_name = "PATH")]
    report: Option<PathBuf>,
}

pub(super) fn cmd_fit(a: FitArgs) -> Result<()> {
    let input = a
        .data
        .as_ref()
        .or(a.from_adev.as_ref())
        .expect("clap requires DATA or --from-adev");
    for (flag, out) in [("--output", &a.output), ("--report", &a.report)] {
        if let Some(o) = out {
            refuse_inputs(flag, o, &[input])?;
        }
    }
    // Every output is checked before anything is written (one failing must not leave the
    // other replaced).
    for p in [&a.output, &a.report].into_iter().flatten() {
        gfins::output::export::check_output(p)?;
    }
    if let (Some(o), Some(r)) = (&a.output, &a.report) {
        if same_file(o, r) || o == r {
            return Err(anyhow!(
                "invalid --report {}: it is the --output model file; choose another",
                r.display()
            ));
        }
    }
    if a.format.imu_stack().is_some() {
        return Err(anyhow!(
            "invalid --format {}: fit writes table, json or csv",
            a.format.name()
        ));
    }
    let terms = a
        .terms
        .iter()
        .map(|t| FitTerm::parse(t.trim()))
        .collect::<gfins::Result<Vec<_>>>()
        .map_err(|e| {
            anyhow!(
                "invalid --terms: {}",
                e.to_string().trim_start_matches("terms: ")
            )
        })?;
    if let Some(fs) = a.sample_rate_hz {
        check_sample_rate(fs)?;
    }
    let flagged = |e: gfins::Error| -> anyhow::Error {
        let msg = e.to_string();
        if let Some(m) = msg.strip_prefix("invalid replicas: ") {
            return anyhow!("invalid --bootstrap: {m}");
        }
        let msg = msg
            .strip_prefix("terms: ")
            .map(|m| format!("invalid --terms: {m}"))
            .unwrap_or(msg);
        anyhow!("{}: {msg}", input.display())
    };
    let (fit, inputs, record) = match (&a.data, &a.from_adev) {
        (Some(data), None) => {
            let fs = a
                .sample_rate_hz
                .ok_or_else(|| anyhow!("a series needs --sample-rate-hz (its sample rate, Hz)"))?;
            let y = super::data::read_series_named(data, a.column.as_deref())?;
            let fit = fit_series(&y, fs, &terms, a.bootstrap, a.seed).map_err(flagged)?;
            let record = gfins::Record::new(fs, y.len() as f64 / fs).ok();
            let inputs = FitInputs {
                file: data.display().to_string(),
                column: a.column.clone(),
                sample_rate_hz: Some(fs),
                samples: Some(y.len()),
                from_adev: false,
            };
            (fit, inputs, record)
        }
        (None, Some(table)) => {
            if a.column.is_some() {
                return Err(anyhow!(
                    "invalid --column: an Allan-deviation table has fixed columns (tau_s, adev, edf)"
                ));
            }
            let t = gfins::input::data_file::read_adev_table(table)?;
            let fit = fit_ieee952(&t.tau_s, &t.adev, t.edf.as_deref(), &terms).map_err(flagged)?;
            let inputs = FitInputs {
                file: table.display().to_string(),
                column: None,
                sample_rate_hz: a.sample_rate_hz,
                samples: None,
                from_adev: true,
            };
            (fit, inputs, None)
        }
        _ => unreachable!("clap: exactly one of DATA and --from-adev"),
    };
    let report = FitReport {
        fit,
        convention: FIT_CONVENTION.to_string(),
        model_file: a.output.as_ref().map(|p| p.display().to_string()),
        inputs,
    };
    // Render before writing anything: a fit with a non-finite number writes nothing.
    let text = render(&report, a.format)?;
    if let Some(path) = &a.output {
        let name = format!("IEEE 952 fit of {}", report.inputs.file);
        let provenance = format!(
            "Fitted by `gfins fit` to the overlapping Allan deviation of {} ({} weights, {} \
             uncertainties); coefficients and 1-sigma uncertainties are in the comments above.",
            report.inputs.file, report.fit.weighting, report.fit.uncertainty
        );
        let toml = report
            .fit
            .model_toml(&name, &provenance, a.sample_rate_hz, record)
            .map_err(flagged)?;
        write_atomic(path, toml.as_bytes())?;
    }
    match &a.report {
        Some(p) => write_atomic(p, text.as_bytes())?,
        None => write_stdout(&text)?,
    }
    Ok(())
}
