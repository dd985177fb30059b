//! `gfins tolerance`: the systematic errors of mounting tolerances against the noise.

use super::*;

#[derive(Args, Debug)]
#[command(allow_negative_numbers = true)]
pub(super) struct ToleranceArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Standard deviation of each sensor's axis misalignment, rad (a small rotation
    /// θ ~ N(0, σ²I₃) per sensor).
    #[arg(long, value_name = "RAD", default_value_t = 0.0)]
    misalignment_rad: f64,
    /// Standard deviation of each sensor's position error per component, m.
    #[arg(long, value_name = "M", default_value_t = 0.0)]
    misplacement_m: f64,
    /// Standard deviation of each sensor's scale-factor error, ppm.
    #[arg(long, value_name = "PPM", default_value_t = 0.0)]
    scale_factor_ppm: f64,
    /// True motion (as simulate reads) [default: at rest].
    #[arg(long, value_name = "MOTION.toml")]
    motion: Option<PathBuf>,
    /// Number of draws of the mounting errors.
    #[arg(long, value_name = "N", default_value_t = 1000)]
    draws: usize,
    /// Seed (draw d uses a stream derived from (seed, d)).
    #[arg(long, value_name = "S", default_value_t = 1)]
    seed: u64,
    /// Averaging times of the noise's Allan deviations, s, comma-separated [default: 1-2-5
    /// per decade from 1/fs to T/4].
    #[arg(long, value_name = "S,S,...", value_delimiter = ',')]
    tau_s: Option<Vec<f64>>,
    /// Also draw the systematic against the noise-only 95 % bounds versus time (.png or .svg).
    #[arg(long, value_name = "FIG.png|FIG.svg")]
    chart: Option<PathBuf>,
    #[command(flatten)]
    out: OutputArgs,
}

pub(super) fn cmd_tolerance(a: ToleranceArgs) -> Result<()> {
    let mut inputs = a.scenario.inputs();
    inputs.extend(a.motion.as_deref());
    a.out.check_inputs(&inputs)?;
    if let Some(c) = &a.chart {
        refuse_inputs("--chart", c, &inputs)?;
        if a.out.output.as_deref() == Some(c.as_path()) {
            return Err(anyhow!("invalid --chart: it is also the --output file"));
        }
        let ext = c.extension().and_then(|e| e.to_str()).unwrap_or("");
        if !matches!(ext.to_ascii_lowercase().as_str(), "png" | "svg") {
            return Err(anyhow!(
                "invalid --chart {}: the extension must be .png or .svg",
                c.display()
            ));
        }
    }
    let design = a.scenario.resolve()?;
    let mut spec = a.scenario.scenario_spec(a.motion.as_deref(), None)?;
    spec.tau_s = a.tau_s.clone();
    let scenario = a.scenario.scenario(&spec, &design.model)?;
    let mut s = gfins::tolerance::ToleranceSettings::in_scenario(
        scenario,
        gfins::tolerance::Tolerances {
            misalignment_rad: a.misalignment_rad,
            misplacement_m: a.misplacement_m,
            scale_factor_ppm: a.scale_factor_ppm,
        },
    );
    s.draws = a.draws;
    s.seed = a.seed;
    let (array, models) = (design.array, design.sensor_models);
    let mut report = gfins::tolerance::tolerance(&models, &array, &s).map_err(|e| match e {
        gfins::Error::InvalidParameter { field, message } => {
            let flag = match field.as_str() {
                "misalignment_rad" => "--misalignment-rad",
                "misplacement_m" => "--misplacement-m",
                "scale_factor_ppm" => "--scale-factor-ppm",
                "draws" => "--draws",
                "gravity" => "--gravity",
                "tolerances" => "tolerances",
                other => {
                    return with_flag_names(gfins::Error::InvalidParameter {
                        field: other.to_string(),
                        message,
                    })
                }
            };
            anyhow!("invalid {flag}: {}", super::flags_in(&message))
        }
        other => with_flag_names(other),
    })?;
    (report.inputs.model_file, report.inputs.array_file) = a.scenario.files_echo();
    report.inputs.motion_file = a.motion.as_ref().map(|p| p.display().to_string());
    // Render first: nothing is written when a number is not finite; and both outputs are
    // checked before either is written.
    let text = gfins::output::export::render(&report, a.out.format)?;
    for p in [&a.chart, &a.out.output].into_iter().flatten() {
        gfins::output::export::check_output(p)?;
    }
    if let Some(c) = &a.chart {
        let title = format!(
            "Mounting tolerances: {} on {} (misalignment {} rad, misplacement {} m, scale factor {} ppm)",
            a.scenario.model.display(),
            array.name(),
            a.misalignment_rad,
            a.misplacement_m,
            a.scale_factor_ppm
        );
        gfins::plot::save(&gfins::figures::tolerance_figure(&title, &report), c)?;
        eprintln!("wrote {}", c.display());
    }
    match &a.out.output {
        Some(p) => write_atomic(p, text.as_bytes())?,
        None => write_stdout(&text)?,
    }
    Ok(())
}
