//! `gfins plot predict|compare|json`: charts.

use super::*;

/// Chart output shared by the plot commands.
#[derive(Args, Debug)]
pub(super) struct ChartArgs {
    /// Output file: .png or .svg.
    #[arg(long, short, value_name = "FIG.png|FIG.svg")]
    output: PathBuf,
    /// Title across the top [default: one naming the inputs].
    #[arg(long, value_name = "TEXT")]
    title: Option<String>,
}

impl ChartArgs {
    fn check(&self) -> Result<()> {
        let ok = self
            .output
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("png") || e.eq_ignore_ascii_case("svg"));
        if ok {
            Ok(())
        } else {
            Err(anyhow!(
                "invalid --output {}: the chart format is chosen by the extension, .png or .svg",
                self.output.display()
            ))
        }
    }
}

/// Models and the record options of predict, for charts of several models.
#[derive(Args, Debug)]
#[command(allow_negative_numbers = true)]
pub(super) struct PlotPredictArgs {
    /// Accelerometer models (TOML files or bundled names: lf, hf, lf-thermal).
    #[arg(required = true, num_args = 1..)]
    models: Vec<PathBuf>,
    #[command(flatten)]
    array: ArrayArgs,
    /// Every model uses its own [record] unless these are given.
    #[command(flatten)]
    record: RecordArgs,
    /// Leakage treatment (see predict).
    #[arg(long, value_name = "MODEL", default_value = "finite-record")]
    leakage: LeakageModel,
    /// True motion (see predict).
    #[arg(long, value_name = "MOTION.toml")]
    motion: Option<PathBuf>,
    #[command(flatten)]
    chart: ChartArgs,
}

#[derive(Args, Debug)]
#[command(allow_negative_numbers = true)]
pub(super) struct PlotCompareArgs {
    #[command(flatten)]
    predict: PlotPredictArgs,
    /// Comparison devices, comma-separated: IEEE 952 device files or bundled names
    /// (adis16490, astrix-ns).
    #[arg(
        long,
        value_name = "DEV.toml,...",
        value_delimiter = ',',
        required = true
    )]
    devices: Vec<PathBuf>,
}

#[derive(Args, Debug)]
pub(super) struct PlotJsonArgs {
    /// Saved outputs (`--format json`).
    #[arg(required = true, num_args = 1..)]
    files: Vec<PathBuf>,
    /// For a simulate file: validation (spectra, deviations, bounds), histograms (error
    /// distributions) or traces (time series; simulate with --traces).
    #[arg(long, value_name = "KIND", default_value = "validation")]
    figure: SimFigure,
    #[command(flatten)]
    chart: ChartArgs,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub(super) enum SimFigure {
    Validation,
    Histograms,
    Traces,
}

/// Predicts every model of a plot command, each on its own record unless overridden.
pub(super) fn plot_budgets(a: &PlotPredictArgs) -> Result<Vec<(String, serde_json::Value)>> {
    a.chart.check()?;
    let array = a.array.resolve()?;
    let mut out = Vec::new();
    for path in &a.models {
        let model = load_model(path)?;
        let record = a.record.resolve(&model, path)?;
        let motion = a
            .motion
            .as_deref()
            .map(|p| read_motion(p, record.sample_rate_hz()))
            .transpose()?;
        let settings = Settings {
            record,
            leakage: a.leakage,
            tau_s: None,
            motion,
        };
        let budget =
            predict(&model, &array, &settings).with_context(|| path.display().to_string())?;
        let label = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("model")
            .to_uppercase();
        out.push((label, serde_json::to_value(&budget)?));
    }
    Ok(out)
}

pub(super) fn entries<'a>(
    values: &'a [(String, serde_json::Value)],
    names: &[PathBuf],
) -> Vec<gfins::figures::Entry<'a>> {
    values
        .iter()
        .zip(names)
        .enumerate()
        .map(|(i, ((label, v), p))| gfins::figures::Entry {
            label: label.clone(),
            color: gfins::figures::model_color(&p.display().to_string(), i),
            value: v,
        })
        .collect()
}

pub(super) fn save_chart(fig: &gfins::plot::Figure, chart: &ChartArgs) -> Result<()> {
    gfins::plot::save(fig, &chart.output)?;
    eprintln!("wrote {}", chart.output.display());
    Ok(())
}

pub(super) fn cmd_plot_predict(a: PlotPredictArgs) -> Result<()> {
    let values = plot_budgets(&a)?;
    let e = entries(&values, &a.models);
    let title = a.chart.title.clone().unwrap_or_else(|| {
        format!(
            "GF-INS noise budget: {}",
            values
                .iter()
                .map(|v| v.0.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        )
    });
    save_chart(&gfins::figures::budget_figure(&title, &e)?, &a.chart)
}

pub(super) fn cmd_plot_compare(a: PlotCompareArgs) -> Result<()> {
    a.predict.chart.check()?;
    let devices = a
        .devices
        .iter()
        .enumerate()
        .map(|(i, p)| {
            Ok((
                gfins::io::load_device(p)?,
                gfins::figures::device_color(&p.display().to_string(), i),
            ))
        })
        .collect::<Result<Vec<_>>>()?;
    let values = plot_budgets(&a.predict)?;
    let e = entries(&values, &a.predict.models);
    let title = a
        .predict
        .chart
        .title
        .clone()
        .unwrap_or_else(|| "Allan deviations: GF-INS against conventional sensors".into());
    save_chart(
        &gfins::figures::compare_figure(&title, &e, &devices)?,
        &a.predict.chart,
    )
}

pub(super) fn cmd_plot_json(a: PlotJsonArgs) -> Result<()> {
    use gfins::figures::{output_kind, OutputKind};
    a.chart.check()?;
    let mut values = Vec::new();
    for p in &a.files {
        let text = std::fs::read_to_string(p).with_context(|| p.display().to_string())?;
        let v: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| anyhow!("{}:{}:{}: not JSON: {e}", p.display(), e.line(), e.column()))?;
        let kind = output_kind(&v).map_err(|e| anyhow!("{}: {e}", p.display()))?;
        let label = p
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("output")
            .to_string();
        values.push((p.clone(), kind, label, v));
    }
    let named = |e: gfins::Error, p: &Path| anyhow!("{}: {e}", p.display());
    let kinds: Vec<OutputKind> = values.iter().map(|v| v.1).collect();
    let fig = if kinds.iter().all(|k| *k == OutputKind::Predict) {
        let e: Vec<_> = values
            .iter()
            .enumerate()
            .map(|(i, (p, _, label, v))| gfins::figures::Entry {
                label: label.clone(),
                color: gfins::figures::model_color(&p.display().to_string(), i),
                value: v,
            })
            .collect();
        let title = a
            .chart
            .title
            .clone()
            .unwrap_or_else(|| "GF-INS noise budget".into());
        gfins::figures::budget_figure(&title, &e).map_err(|e| named(e, &values[0].0))?
    } else if kinds[0] == OutputKind::Simulate {
        if values.len() > 2 || (values.len() == 2 && kinds[1] != OutputKind::Predict) {
            return Err(anyhow!(
                "plot json: give one simulate file, optionally followed by one predict file"
            ));
        }
        let (p, _, label, v) = &values[0];
        let e = gfins::figures::Entry {
            label: label.clone(),
            color: gfins::figures::model_color(label, 0),
            value: v,
        };
        let title = a.chart.title.clone().unwrap_or_default();
        match a.figure {
            SimFigure::Validation => {
                gfins::figures::simulation_figure(&title, &e, values.get(1).map(|x| &x.3))
            }
            SimFigure::Histograms => gfins::figures::histogram_figure(&title, v),
            SimFigure::Traces => gfins::figures::trace_figure(&title, &e),
        }
        .map_err(|e| named(e, p))?
    } else if values.len() == 1 {
        let (p, kind, label, v) = &values[0];
        let title = a.chart.title.clone().unwrap_or_else(|| label.clone());
        gfins::figures::measured_figure(&title, v, *kind).map_err(|e| named(e, p))?
    } else {
        return Err(anyhow!(
            "plot json: give predict files, or one simulate file (and its predict file), or one              adev or psd file"
        ));
    };
    save_chart(&fig, &a.chart)
}
