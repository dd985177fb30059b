//! `gfins plot predict|compare|json`: charts.

use super::*;
use gfins::figures::Entry;
use gfins::output::Output;
use gfins::simulate::SimulationReport;

/// Most points of a spectrum in a chart: more than a panel has pixels across, so that the
/// banding does not show, and few enough that a chart of the paper's HF record (25 000 bins)
/// is drawn, sent and shown quickly (the explorer redraws it as a slider moves).
const CHART_BANDS: usize = 1024;

/// Chart output shared by the plot commands.
#[derive(Args, Debug)]
pub(super) struct ChartArgs {
    /// Output file: .png or .svg.
    #[arg(long, short, value_name = "FIG.png|FIG.svg")]
    output: PathBuf,
    /// Title across the top [default: one naming the inputs].
    #[arg(long, value_name = "TEXT")]
    title: Option<String>,
    /// Drawn in memory (`gfins serve`): `output` only names the format, no file is looked at.
    #[arg(skip)]
    pub(super) in_memory: bool,
}

impl ChartArgs {
    /// The extension chooses the format, and the chart may not replace an input.
    fn check(&self, inputs: &[&Path]) -> Result<()> {
        if self.in_memory {
            return Ok(());
        }
        refuse_inputs("--output", &self.output, inputs)?;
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
    pub(super) models: Vec<PathBuf>,
    #[command(flatten)]
    pub(super) array: PlotArrayArgs,
    /// Every model uses its own [record] unless these are given.
    #[command(flatten)]
    record: RecordArgs,
    /// Multiply every model's noise amplitude (ASD) by this factor (see predict).
    #[arg(long, value_name = "FACTOR", default_value_t = 1.0)]
    noise_scale: f64,
    /// Leakage treatment (see predict).
    #[arg(long, value_name = "MODEL", default_value = "finite-record")]
    leakage: LeakageModel,
    /// True motion (see predict).
    #[arg(long, value_name = "MOTION.toml")]
    motion: Option<PathBuf>,
    #[command(flatten)]
    navigation: NavigationArgs,
    /// Draw the noise budget by contributor (one model and one array): the total in black,
    /// each contributor alone in colour, the legend ordered by size.
    #[arg(long)]
    budget: bool,
    #[command(flatten)]
    pub(super) chart: ChartArgs,
    /// Uploaded model and motion text (`gfins serve`), for the paths [`MODEL_TOML`] and
    /// [`MOTION_TOML`].
    #[arg(skip)]
    pub(super) model_toml: Option<String>,
    #[arg(skip)]
    pub(super) motion_toml: Option<String>,
}

/// One or more arrays for a chart: designs side by side.
#[derive(Args, Debug)]
pub(super) struct PlotArrayArgs {
    /// Half-size ℓ in m of the cube or of the bundled arrays (see predict) [default: 0.25].
    #[arg(long, value_name = "M")]
    half_size_m: Option<f64>,
    /// Sensor arrays, comma-separated (bundled names cube, tetra12, face12, or TOML files):
    /// each model is drawn on each array [default: the paper's cube].
    #[arg(long, value_name = "ARRAY,...", value_delimiter = ',', value_parser = device_name)]
    pub(super) array: Vec<PathBuf>,
    /// Estimator for every array (see predict) [default: each array's].
    #[arg(long, value_name = "KIND")]
    estimator: Option<String>,
    /// An array file's text, for the array named [`ARRAY_TOML`] (uploaded to `gfins serve`).
    #[arg(skip)]
    pub(super) array_toml: Option<String>,
}

impl PlotArrayArgs {
    /// One [`ArrayArgs`] per array (the cube when none is given).
    fn each(&self) -> Vec<ArrayArgs> {
        let one = |array: Option<PathBuf>| ArrayArgs {
            half_size_m: self.half_size_m,
            array,
            estimator: self.estimator.clone(),
            array_toml: self.array_toml.clone(),
        };
        if self.array.is_empty() {
            vec![one(None)]
        } else {
            self.array.iter().map(|p| one(Some(p.clone()))).collect()
        }
    }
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
        required = true,
        value_parser = device_name
    )]
    devices: Vec<PathBuf>,
}

/// A device name or file of `--devices` (an empty one is a stray comma).
fn device_name(s: &str) -> std::result::Result<PathBuf, String> {
    if s.trim().is_empty() {
        Err("an empty name: a trailing or doubled comma?".into())
    } else {
        Ok(PathBuf::from(s))
    }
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

/// Predicts every model of a plot command on every array, each model on its own record
/// unless overridden. Labels are the model's (`LF`), or with several arrays the model's and
/// the array's (`LF · tetra12`).
pub(super) fn plot_budgets(a: &PlotPredictArgs) -> Result<Vec<(String, gfins::NoiseBudget)>> {
    let mut inputs: Vec<&Path> = a.models.iter().map(PathBuf::as_path).collect();
    inputs.extend(a.array.array.iter().map(PathBuf::as_path));
    inputs.extend(a.motion.as_deref());
    a.chart.check(&inputs)?;
    let arrays = a.array.each();
    let estimator = estimator_of(a.array.estimator.as_deref())?;
    // Each design: one of the models on one of the arrays, through the library's one path.
    let design_of = |path: &Path, args: &ArrayArgs| DesignSpec {
        model: input_of(path, MODEL_TOML, a.model_toml.as_deref()),
        array: args.input(),
        half_size_m: args.half_size_m,
        estimator,
        noise_scale: a.noise_scale,
    };
    let resolved: Vec<_> = arrays
        .iter()
        .map(|x| {
            x.input()
                .map(|i| i.read())
                .transpose()
                .map_err(with_flag_names)
        })
        .collect::<Result<_>>()?;
    let mut spec =
        a.record
            .scenario_spec(&a.navigation, a.motion.as_deref(), a.motion_toml.as_deref())?;
    spec.leakage = a.leakage;
    let mut out = Vec::new();
    for path in &a.models {
        let model =
            input_of::<AccelerometerModel>(path, MODEL_TOML, a.model_toml.as_deref()).read()?;
        let record = record_of(&spec, &model, path)?;
        let settings = spec.scenario_on(record).map_err(with_flag_names)?;
        for (args, array_spec) in arrays.iter().zip(&resolved) {
            let ResolvedDesign {
                array,
                sensor_models: models,
                ..
            } = design_of(path, args)
                .resolve_with(&model, array_spec.as_ref())
                .map_err(with_flag_names)?;
            // The contributions only for the chart of them.
            // A chart cannot show more points than it has pixels (a panel is < 900 px wide):
            // spectra of more bins are made as CHART_BANDS log-spaced band averages (as
            // `predict --frequency-points 1024` writes them).
            let options = gfins::BudgetOptions {
                contributions: a.budget,
                frequency_points: gfins::propagation::bands::FrequencyPoints::Bands(CHART_BANDS),
            };
            let budget = budget_of(&models, &array, &settings, options)
                .with_context(|| path.display().to_string())?;
            // Every input has been read: a chart path that is one is refused before any
            // warning, so that the error is the one line said.
            if !a.chart.in_memory {
                gfins::output::export::check_output(&a.chart.output)?;
                for w in &budget.warnings {
                    eprintln!("warning: {}: {w}", path.display());
                }
            }
            let mut label = label_of(path, "model").to_uppercase();
            if arrays.len() > 1 {
                let name = args
                    .array
                    .as_deref()
                    .map_or("cube".to_string(), |p| label_of(p, "array"));
                label = format!("{label} · {name}");
            }
            out.push((label, budget));
        }
    }
    Ok(out)
}

/// A chart label from a file name: `models/lf.toml` → `lf`.
fn label_of(path: &Path, fallback: &str) -> String {
    path.file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or(fallback)
        .to_string()
}

/// Chart entries of [`plot_budgets`]: a bundled model keeps its colour when there is one array;
/// with several arrays every curve gets its own colour of the cycle.
pub(super) fn entries<'a>(
    values: &'a [(String, gfins::NoiseBudget)],
    names: &[PathBuf],
) -> Vec<Entry<'a, gfins::NoiseBudget>> {
    let per_model = values.len() / names.len().max(1);
    values
        .iter()
        .enumerate()
        .map(|(i, (label, b))| Entry {
            label: label.clone(),
            color: if per_model > 1 {
                gfins::figures::model_color("", i)
            } else {
                gfins::figures::model_color(&names[i].display().to_string(), i)
            },
            output: b,
        })
        .collect()
}

pub(super) fn save_chart(fig: &gfins::plot::Figure, chart: &ChartArgs) -> Result<()> {
    gfins::plot::save(fig, &chart.output)?;
    eprintln!("wrote {}", chart.output.display());
    Ok(())
}

pub(super) fn cmd_plot_predict(a: PlotPredictArgs) -> Result<()> {
    save_chart(&plot_predict_figure(&a)?, &a.chart)
}

/// The figure `gfins plot predict` draws.
pub(super) fn plot_predict_figure(a: &PlotPredictArgs) -> Result<gfins::plot::Figure> {
    let values = plot_budgets(a)?;
    if a.budget {
        let [(label, b)] = values.as_slice() else {
            return Err(anyhow!(
                "invalid --budget: it draws one prediction's contributors; give one model and \
                 one array (got {} designs)",
                values.len()
            ));
        };
        let title = a
            .chart
            .title
            .clone()
            .unwrap_or_else(|| format!("GF-INS noise budget by contributor: {label}"));
        return Ok(gfins::figures::contributions_figure(&title, b)?);
    }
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
    Ok(gfins::figures::budget_figure(&title, &e)?)
}

pub(super) fn cmd_plot_compare(a: PlotCompareArgs) -> Result<()> {
    let devices: Vec<&Path> = a.devices.iter().map(PathBuf::as_path).collect();
    a.predict.chart.check(&devices)?;
    let devices = a
        .devices
        .iter()
        .enumerate()
        .map(|(i, p)| {
            Ok((
                gfins::input::load_device(p)?,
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
    let fig = gfins::figures::compare_figure(&title, &e, &devices)?;
    // A device whose curve lies wholly outside the axes (coefficients of 1e300 or 1e-300)
    // would vanish from the chart and its legend without a word.
    let names: Vec<String> = devices.iter().map(|(d, _)| d.name.clone()).collect();
    gfins::plot::save_checked(&fig, &a.predict.chart.output, |panels| {
        for n in &names {
            let drawn: usize = panels
                .iter()
                .flat_map(|p| &p.series)
                .filter(|(label, _)| label == n)
                .map(|(_, k)| k)
                .sum();
            if drawn == 0 {
                return Err(gfins::Error::Plot(format!(
                    "device {n}: its Allan deviation lies outside the range the chart shows \
                     (check its coefficients)"
                )));
            }
        }
        Ok(())
    })?;
    eprintln!("wrote {}", a.predict.chart.output.display());
    Ok(())
}

/// The one simulation of a `plot json` call and the prediction drawn with it, if any.
fn simulation_and_prediction(
    outputs: &[(PathBuf, Output)],
) -> Option<(&Path, &SimulationReport, Option<&gfins::NoiseBudget>)> {
    match outputs {
        [(p, Output::Simulate(s))] => Some((p, s, None)),
        [(p, Output::Simulate(s)), (_, Output::Predict(b))] => Some((p, s, Some(&**b))),
        [(p, Output::Check(c))] => Some((p, &c.simulation, Some(&c.budget))),
        _ => None,
    }
}

pub(super) fn cmd_plot_json(a: PlotJsonArgs) -> Result<()> {
    use gfins::figures;
    let files: Vec<&Path> = a.files.iter().map(PathBuf::as_path).collect();
    a.chart.check(&files)?;
    let outputs = a
        .files
        .iter()
        .map(|p| Ok((p.clone(), gfins::output::read_output(p)?)))
        .collect::<Result<Vec<_>>>()?;
    let named = |e: gfins::Error, p: &Path| anyhow!("{}: {e}", p.display());
    let title = a.chart.title.clone();
    let fig = if outputs.iter().all(|(_, o)| matches!(o, Output::Predict(_))) {
        let e: Vec<_> = outputs
            .iter()
            .enumerate()
            .filter_map(|(i, (p, o))| match o {
                Output::Predict(b) => Some(Entry {
                    label: label_of(p, "output"),
                    color: figures::model_color(&p.display().to_string(), i),
                    output: &**b,
                }),
                _ => None,
            })
            .collect();
        let title = title.unwrap_or_else(|| "GF-INS noise budget".into());
        figures::budget_figure(&title, &e).map_err(|e| named(e, &outputs[0].0))?
    } else if let Some((p, sim, prediction)) = simulation_and_prediction(&outputs) {
        let label = label_of(p, "output");
        let e = Entry {
            label: label.clone(),
            color: figures::model_color(&label, 0),
            output: sim,
        };
        let title = title.unwrap_or_default();
        match a.figure {
            SimFigure::Validation => figures::simulation_figure(&title, &e, prediction),
            SimFigure::Histograms => figures::histogram_figure(&title, sim),
            SimFigure::Traces => figures::trace_figure(&title, &e),
        }
        .map_err(|e| named(e, p))?
    } else {
        match &outputs[..] {
            [(p, Output::Adev(r))] => {
                figures::adev_figure(&title.unwrap_or_else(|| label_of(p, "adev")), r)
            }
            [(p, Output::Psd(r))] => {
                figures::psd_figure(&title.unwrap_or_else(|| label_of(p, "psd")), r)
            }
            _ => {
                return Err(anyhow!(
                    "plot json: give predict files, or one simulate file (optionally followed \
                     by its predict file), or one check, adev or psd file; got {}",
                    outputs
                        .iter()
                        .map(|(_, o)| o.command())
                        .collect::<Vec<_>>()
                        .join(", ")
                ))
            }
        }
    };
    save_chart(&fig, &a.chart)
}

#[derive(Args, Debug)]
#[command(allow_negative_numbers = true)]
pub(super) struct PlotSweepArgs {
    /// A `gfins sweep` CSV output.
    table: PathBuf,
    /// Column on the x axis (a numeric axis of the sweep).
    #[arg(long, value_name = "COLUMN")]
    x: String,
    /// Column on the y axis (any numeric column).
    #[arg(long, value_name = "COLUMN")]
    y: String,
    /// One line per value of this column [default: a single line].
    #[arg(long, value_name = "COLUMN", conflicts_with = "heatmap")]
    series: Option<String>,
    /// Draw this column as a heatmap over the two axes --x and --y (log colour scale, with a
    /// labelled colour bar).
    #[arg(long, value_name = "COLUMN")]
    heatmap: Option<String>,
    /// With --heatmap: draw the contour where the column equals this value.
    #[arg(long, value_name = "VALUE", requires = "heatmap")]
    contour: Option<f64>,
    #[command(flatten)]
    chart: ChartArgs,
}

/// `gfins plot sweep`: a column of a sweep table against another, one line per value of a
/// third; log axes where the data are positive and span a decade or more.
pub(super) fn cmd_plot_sweep(a: PlotSweepArgs) -> Result<()> {
    use gfins::sweep::{Cell, SweepTable};
    a.chart.check(&[a.table.as_path()])?;
    let file = a.table.display().to_string();
    let text = gfins::files::read_input(&a.table)?;
    let t = SweepTable::from_csv(&text, &file)?;
    let (xi, yi) = (t.column(&a.x, "--x")?, t.column(&a.y, "--y")?);
    if let Some(z) = &a.heatmap {
        return plot_heatmap(&a, &t, &file, xi, yi, t.column(z, "--heatmap")?, z);
    }
    let si = a
        .series
        .as_deref()
        .map(|s| t.column(s, "--series"))
        .transpose()?;
    let key = |c: &Cell| match c {
        Cell::Num(v) => format!("{v}"),
        Cell::Text(s) => s.clone(),
        Cell::Empty => String::new(),
    };
    // Groups in order of first appearance.
    let mut groups: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for (i, r) in t.rows.iter().enumerate() {
        let Cell::Num(x) = r[xi] else {
            return Err(not_numeric("--x", &a.x, &file, i, &r[xi]));
        };
        let y = match r[yi] {
            Cell::Num(y) => y,
            Cell::Empty => continue, // not reached
            Cell::Text(_) => return Err(not_numeric("--y", &a.y, &file, i, &r[yi])),
        };
        let g = si.map_or(String::new(), |s| key(&r[s]));
        match groups.iter_mut().find(|(k, _)| *k == g) {
            Some((_, pts)) => pts.push((x, y)),
            None => groups.push((g, vec![(x, y)])),
        }
    }
    for (g, pts) in &mut groups {
        pts.sort_by(|p, q| p.0.total_cmp(&q.0));
        if let Some(w) = pts.windows(2).find(|w| w[0].0 == w[1].0) {
            return Err(anyhow!(
                "{file}: several rows have {} = {}{}: another axis of the sweep varies too; \
                 give it as --series, or sweep one axis less",
                a.x,
                w[0].0,
                if g.is_empty() {
                    String::new()
                } else {
                    format!(" in series {g}")
                }
            ));
        }
    }
    let scale = |v: &mut dyn Iterator<Item = f64>| {
        let (lo, hi) = v.fold((f64::INFINITY, 0.0f64), |(lo, hi), x| {
            (lo.min(x), hi.max(x))
        });
        if lo > 0.0 && hi / lo >= 10.0 {
            gfins::plot::Scale::Log
        } else {
            gfins::plot::Scale::Linear
        }
    };
    let all = || groups.iter().flat_map(|(_, p)| p.iter());
    if all().next().is_none() {
        return Err(anyhow!("{file}: column {} has no value to draw", a.y));
    }
    let xs = scale(&mut all().map(|p| p.0));
    let ys = scale(&mut all().map(|p| p.1));
    let title = a
        .chart
        .title
        .clone()
        .unwrap_or_else(|| format!("{} against {}", a.y, a.x));
    let mut chart = gfins::plot::Chart::new(title.clone(), a.x.clone(), a.y.clone(), xs, ys);
    for (i, (g, pts)) in groups.iter().enumerate() {
        let label = match &a.series {
            Some(s) => format!("{s} = {g}"),
            None => String::new(),
        };
        chart.series.push(gfins::plot::Series::line(
            label,
            pts.iter().map(|p| p.0).collect(),
            pts.iter().map(|p| p.1).collect(),
            gfins::plot::colors::CYCLE[i % gfins::plot::colors::CYCLE.len()],
        ));
    }
    if a.series.is_none() {
        chart.legend = gfins::plot::Legend::Hidden;
    }
    let mut fig = gfins::plot::Figure::single(chart);
    fig.title = String::new();
    save_chart(&fig, &a.chart)
}

/// A sweep table's cell that a chart needs as a number and is not, named by its line.
fn not_numeric(
    flag: &str,
    column: &str,
    file: &str,
    row: usize,
    cell: &gfins::sweep::Cell,
) -> anyhow::Error {
    let what = match cell {
        gfins::sweep::Cell::Text(s) => format!("`{s}`"),
        _ => "an empty cell".to_string(),
    };
    anyhow!(
        "invalid {flag} {column}: {file}:{} has {what} in column {column:?}, not a number",
        row + 2
    )
}

/// `plot sweep --heatmap`: column `zi` over the axes `xi` and `yi`.
fn plot_heatmap(
    a: &PlotSweepArgs,
    t: &gfins::sweep::SweepTable,
    file: &str,
    xi: usize,
    yi: usize,
    zi: usize,
    z_name: &str,
) -> Result<()> {
    use gfins::sweep::Cell;
    if let Some(c) = a.contour {
        if !(c.is_finite() && c > 0.0) {
            return Err(anyhow!(
                "invalid --contour {c}: a level > 0 on the log colour scale"
            ));
        }
    }
    let num = |c: &Cell, flag: &str, name: &str, i: usize| match c {
        Cell::Num(v) => Ok(*v),
        _ => Err(not_numeric(flag, name, file, i, c)),
    };
    let mut xs: Vec<f64> = Vec::new();
    let mut ys: Vec<f64> = Vec::new();
    let mut pts = Vec::new();
    for (i, r) in t.rows.iter().enumerate() {
        let (x, y) = (num(&r[xi], "--x", &a.x, i)?, num(&r[yi], "--y", &a.y, i)?);
        let z = match &r[zi] {
            Cell::Num(v) => Some(*v),
            Cell::Empty => None,
            c @ Cell::Text(_) => return Err(not_numeric("--heatmap", z_name, file, i, c)),
        };
        xs.push(x);
        ys.push(y);
        pts.push((x, y, z));
    }
    let uniq = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v.dedup();
    };
    uniq(&mut xs);
    uniq(&mut ys);
    let mut z = vec![vec![None; xs.len()]; ys.len()];
    let mut seen = vec![vec![false; xs.len()]; ys.len()];
    for (x, y, v) in pts {
        let i = xs.partition_point(|&p| p < x);
        let j = ys.partition_point(|&p| p < y);
        if seen[j][i] {
            return Err(anyhow!(
                "{file}: several rows have {} = {x} and {} = {y}: another axis of the sweep \
                 varies too; sweep only the two axes of the heatmap",
                a.x,
                a.y
            ));
        }
        seen[j][i] = true;
        z[j][i] = v;
    }
    if !z.iter().flatten().flatten().any(|v| *v > 0.0) {
        return Err(anyhow!(
            "{file}: column {z_name} has no positive value to draw"
        ));
    }
    let scale = |v: &[f64]| {
        let (lo, hi) = (v[0], v[v.len() - 1]);
        if lo > 0.0 && hi / lo >= 10.0 {
            gfins::plot::Scale::Log
        } else {
            gfins::plot::Scale::Linear
        }
    };
    let title = a
        .chart
        .title
        .clone()
        .unwrap_or_else(|| format!("{z_name} over {} and {}", a.x, a.y));
    let mut chart =
        gfins::plot::Chart::new(title, a.x.clone(), a.y.clone(), scale(&xs), scale(&ys));
    chart.legend = gfins::plot::Legend::UpperRight;
    let h = gfins::plot::Heatmap {
        x: xs,
        y: ys,
        z,
        z_label: z_name.to_string(),
        contour: a.contour,
    };
    // The axes end at the cells.
    if let Some((xr, yr)) = h.extent(chart.x_scale, chart.y_scale) {
        chart.x_range = Some(xr);
        chart.y_range = Some(yr);
    }
    chart.heatmap = Some(h);
    let mut fig = gfins::plot::Figure::single(chart);
    fig.width_px = 1000;
    save_chart(&fig, &a.chart)
}
