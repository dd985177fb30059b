//! `gfins adev` and `gfins psd`: measured series.

use super::*;

#[derive(Args, Debug)]
#[command(allow_negative_numbers = true)]
pub(super) struct PsdArgs {
    /// Series: one number per line, or a CSV file with a header (see --column).
    data: PathBuf,
    /// Sample rate in Hz.
    #[arg(long, value_name = "HZ")]
    sample_rate_hz: f64,
    /// Column of a CSV file with a header holding the series.
    #[arg(long, value_name = "NAME")]
    column: Option<String>,
    /// Welch segment length in s (Hann window, 50 % overlap) [default: the whole series].
    #[arg(long, value_name = "S", conflicts_with = "log_frequency")]
    segment_s: Option<f64>,
    /// LPSD instead of Welch (Tröbs & Heinzel 2006): about N log-spaced frequencies, each
    /// with its own segment length; adds the per-point standard deviation. Its CSV loads as a
    /// `measured` model term (uncertainty kept).
    #[arg(long, value_name = "N")]
    log_frequency: Option<usize>,
    /// LPSD window: hann or kaiser.
    #[arg(
        long,
        value_name = "WINDOW",
        default_value = "hann",
        requires = "log_frequency"
    )]
    window: String,
    /// Kaiser window's peak side-lobe level, dB.
    #[arg(
        long,
        value_name = "DB",
        default_value_t = 200.0,
        requires = "log_frequency"
    )]
    psll_db: f64,
    /// LPSD desired number of averages per frequency.
    #[arg(
        long,
        value_name = "K",
        default_value_t = 100,
        requires = "log_frequency"
    )]
    averages: usize,
    /// LPSD segment overlap in [0, 1) [default: the window's recommended, 0.5 for Hann].
    #[arg(long, value_name = "X", requires = "log_frequency")]
    overlap: Option<f64>,
    #[command(flatten)]
    out: OutputArgs,
}

#[derive(Args, Debug)]
#[command(allow_negative_numbers = true)]
pub(super) struct AdevArgs {
    /// Rate series: one number per line, or a CSV file with a header (see --column).
    data: PathBuf,
    /// Sample rate in Hz.
    #[arg(long, value_name = "HZ")]
    sample_rate_hz: f64,
    /// Column of a CSV file with a header holding the series.
    #[arg(long, value_name = "NAME")]
    column: Option<String>,
    /// Averaging times in s, comma-separated, rounded to multiples of 1/fs [default: octaves
    /// from 1/fs to N/(4 fs)].
    #[arg(long, value_name = "S,S,...", value_delimiter = ',')]
    tau_s: Option<Vec<f64>>,
    /// Two-sided confidence of the intervals (chi-square with Greenhall's degrees of freedom
    /// for the noise type identified at each τ).
    #[arg(long, value_name = "P", default_value_t = 0.683)]
    confidence: f64,
    #[command(flatten)]
    out: OutputArgs,
}

pub(super) fn cmd_psd(a: PsdArgs) -> Result<()> {
    a.out.check_inputs(&[&a.data])?;
    let y = read_series_named(&a.data, a.column.as_deref())?;
    check_sample_rate(a.sample_rate_hz)?;
    if let Some(n) = a.log_frequency {
        use gfins::psd::lpsd::{lpsd, LpsdSettings, LpsdWindow};
        let window = match a.window.as_str() {
            "hann" => LpsdWindow::Hann,
            "kaiser" => LpsdWindow::Kaiser { psll_db: a.psll_db },
            w => return Err(anyhow!("invalid --window `{w}`: expected hann or kaiser")),
        };
        let settings = LpsdSettings {
            frequencies: n,
            averages: a.averages,
            min_bins: 1.0,
            window,
            overlap: a.overlap,
        };
        let est = lpsd(&y, a.sample_rate_hz, &settings).map_err(|e| {
            let m = e.to_string();
            let m = m
                .replace("frequencies:", "--log-frequency:")
                .replace("averages:", "--averages:")
                .replace("overlap:", "--overlap:")
                .replace("psll_db:", "--psll-db:");
            anyhow!("{}: {m}", a.data.display())
        })?;
        let report = gfins::report::LpsdReport {
            asd: est.psd.iter().map(|v| v.sqrt()).collect(),
            lpsd: est,
            settings,
            inputs: data_inputs(&a.data, &a.column, a.sample_rate_hz, y.len()),
        };
        return emit(&report, &a.out);
    }
    let seg = match a.segment_s {
        Some(s) if !(s.is_finite() && s > 0.0) => {
            return Err(anyhow!(
                "invalid --segment-s: must be finite and > 0 s, got {s}"
            ))
        }
        Some(s) => (s * a.sample_rate_hz).round() as usize,
        None => y.len(),
    };
    let (f, p) = gfins::psd::welch(&y, a.sample_rate_hz, seg).map_err(|e| {
        anyhow!(
            "{}: {}",
            a.data.display(),
            e.to_string().replace("segment_len", "--segment-s")
        )
    })?;
    let report = PsdReport {
        asd: p.iter().map(|v| v.sqrt()).collect(),
        frequency_hz: f,
        psd: p,
        segment_len: seg,
        inputs: data_inputs(&a.data, &a.column, a.sample_rate_hz, y.len()),
    };
    emit(&report, &a.out)
}

/// What a measured-series command (adev, psd) read, for its output.
pub(super) fn data_inputs(
    file: &Path,
    column: &Option<String>,
    fs: f64,
    samples: usize,
) -> AdevInputs {
    AdevInputs {
        file: file.display().to_string(),
        column: column.clone(),
        sample_rate_hz: fs,
        samples,
    }
}

pub(super) fn check_sample_rate(fs: f64) -> Result<()> {
    if fs.is_finite() && fs > 0.0 {
        Ok(())
    } else {
        Err(anyhow!(
            "invalid --sample-rate-hz: must be finite and > 0 Hz, got {fs}"
        ))
    }
}

pub(super) fn cmd_adev(a: AdevArgs) -> Result<()> {
    a.out.check_inputs(&[&a.data])?;
    let y = read_series_named(&a.data, a.column.as_deref())?;
    check_sample_rate(a.sample_rate_hz)?;
    let taus = match &a.tau_s {
        Some(t) => t.clone(),
        None => gfins::allan::octave_taus(y.len(), a.sample_rate_hz),
    };
    if !(a.confidence > 0.0 && a.confidence < 1.0) {
        return Err(anyhow!(
            "invalid --confidence: must be a probability in (0, 1), got {}",
            a.confidence
        ));
    }
    let dev = gfins::allan::confidence::overlapping_adev_with_ci(
        &y,
        a.sample_rate_hz,
        &taus,
        a.confidence,
    )
    .map_err(|e| with_flag_names(e).context(a.data.display().to_string()))?;
    let report = AdevReport {
        tau_s: dev.tau_s,
        adev: dev.adev,
        confidence: a.confidence,
        noise_alpha: dev.noise_alpha,
        noise_alpha_method: dev.noise_alpha_method,
        edf: dev.edf,
        adev_lo: dev.adev_lo,
        adev_hi: dev.adev_hi,
        inputs: data_inputs(&a.data, &a.column, a.sample_rate_hz, y.len()),
    };
    emit(&report, &a.out)
}

/// [`read_series`] with the column option named as the command line spells it.
pub(super) fn read_series_named(path: &Path, column: Option<&str>) -> Result<Vec<f64>> {
    read_series(path, column).map_err(|e| {
        anyhow!(
            "{}",
            e.to_string().replace("the column option", "--column NAME")
        )
    })
}
