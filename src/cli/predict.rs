//! `gfins predict`: the analytic noise budget.

use super::*;
use gfins::output::export::render_with;

#[derive(Args, Debug)]
#[command(allow_negative_numbers = true)]
pub(super) struct PredictArgs {
    #[command(flatten)]
    pub(super) scenario: ScenarioArgs,
    /// Leakage treatment: finite-record (angular-velocity error integrated from zero over
    /// the record) or stationary (hard cut at 1/T, as the paper's Figure 4).
    #[arg(long, value_name = "MODEL", default_value = "finite-record")]
    leakage: LeakageModel,
    /// Averaging times in s, comma-separated [default: 1,10,100 for the table; 1-2-5 per
    /// decade from 1/fs to T/4 otherwise].
    #[arg(long, value_name = "S,S,...", value_delimiter = ',')]
    tau_s: Option<Vec<f64>>,
    /// True motion (TOML sinusoids or CSV angular velocity, as simulate reads); adds the
    /// motion-induced term `linear_acceleration_motion_asd` [default: at rest].
    #[arg(long, value_name = "MOTION.toml")]
    motion: Option<PathBuf>,
    /// Spectra in the output: `all` (one point per bin k/T), N (averaged onto at most N
    /// log-spaced bands, with each band's edges), or `auto`: every bin up to 65536 bins,
    /// 4096 bands above. Allan deviations and bounds always use every bin.
    #[arg(long, value_name = "N|all|auto", default_value = "auto")]
    frequency_points: gfins::propagation::bands::FrequencyPoints,
    /// With --format kalibr|vins|openvins: how each sensor's white density N and random walk
    /// K are chosen: `bound`, the smallest pair whose deviation lies on or above the predicted
    /// one at every τ from 10 samples on, or `least-squares`, the closest pair [default: bound].
    #[arg(long, value_name = "bound|least-squares")]
    kalibr_fit: Option<gfins::output::kalibr::ImuFit>,
    /// With --format kalibr|vins|openvins: multiply every density by K (1 to 1e6), as
    /// practitioners inflate Kalibr's values for unmodelled effects [default: 1].
    #[arg(long, value_name = "K")]
    kalibr_inflate: Option<f64>,
    /// Write the noise budget by contributor at this averaging time instead of the budget:
    /// per Allan deviation and axis, the total and each contributor's deviation alone and
    /// share of the Allan variance, largest first (the τ is added to --tau-s).
    #[arg(long, value_name = "S")]
    budget_at_tau: Option<f64>,
    /// Write the noise budget by contributor at this time (s, within the record): per 95 %
    /// position and orientation bound and axis, the total and each contributor's bound alone.
    #[arg(long, value_name = "S")]
    budget_at_time: Option<f64>,
    #[command(flatten)]
    pub(super) out: OutputArgs,
    /// The motion file's text when `motion` is [`MOTION_TOML`] (uploaded to `gfins serve`).
    #[arg(skip)]
    pub(super) motion_toml: Option<String>,
}

pub(super) fn cmd_predict(a: PredictArgs) -> Result<()> {
    let mut inputs = a.scenario.inputs();
    inputs.extend(a.motion.as_deref());
    a.out.check_inputs(&inputs)?;
    let (text, warnings) = predict_text(&a)?;
    warn(&warnings, &a.out)?;
    match &a.out.output {
        Some(p) => write_atomic(p, text.as_bytes())?,
        None => write_stdout(&text)?,
    }
    Ok(())
}

/// What `gfins predict` writes for `a`, in its format, and its warnings; no file is written
/// (`gfins serve` answers with it).
pub(super) fn predict_text(a: &PredictArgs) -> Result<(String, Vec<String>)> {
    let imu = imu_export(a)?;
    let ResolvedDesign {
        model,
        array,
        sensor_models: models,
    } = a.scenario.resolve()?;
    let mut spec = a
        .scenario
        .scenario_spec(a.motion.as_deref(), a.motion_toml.as_deref())?;
    spec.leakage = a.leakage;
    let record = a.scenario.record(&spec, &model)?;
    gfins::output::export::check_output_size(
        &record,
        a.frequency_points,
        a.out.format,
        a.motion.is_some(),
        gfins::propagation::sources::contributions_bound(&models.models, &record)
            .map_err(with_flag_names)?,
    )
    .map_err(with_flag_names)?;
    let tau_s = match (&a.tau_s, a.out.format) {
        (Some(t), _) => Some(t.clone()),
        (None, Format::Table) => {
            let t: Vec<f64> = [1.0, 10.0, 100.0]
                .into_iter()
                .filter(|&t| record.check_tau(t).is_ok())
                .collect();
            (!t.is_empty()).then_some(t)
        }
        (None, _) => None,
    };
    // The budget's τ among the averaging times.
    let tau_s = match a.budget_at_tau {
        None => tau_s,
        Some(t) => {
            if record.check_tau(t).is_err() {
                return Err(anyhow!(
                    "invalid --budget-at-tau: {t} s is outside what the record supports: \
                     [1/fs, T/2] = [{}, {}] s",
                    1.0 / record.sample_rate_hz(),
                    record.duration_s() / 2.0
                ));
            }
            let mut list = tau_s.unwrap_or_else(|| record.default_taus());
            if !list.iter().any(|&u| (u - t).abs() <= 1e-9 * t) {
                list.push(t);
                list.sort_by(f64::total_cmp);
            }
            Some(list)
        }
    };
    spec.tau_s = tau_s;
    let settings = spec.scenario_on(record).map_err(with_flag_names)?;
    let by_contributor = a.budget_at_tau.is_some() || a.budget_at_time.is_some();
    // The table shows the totals only: the contributions are left out there.
    let totals = a.out.format == Format::Table && !by_contributor;
    // The spectra on the bands they are written on, made band by band.
    let options = gfins::BudgetOptions {
        contributions: !totals,
        frequency_points: a.frequency_points,
    };
    let mut budget = budget_of(&models, &array, &settings, options).map_err(with_flag_names)?;
    (budget.inputs.model_file, budget.inputs.array_file) = a.scenario.files_echo();
    let warnings = budget.warnings.clone();
    if by_contributor {
        if a.out.format.imu_stack().is_some() {
            return Err(anyhow!(
                "invalid --format {}: the budget by contributor (--budget-at-tau, \
                 --budget-at-time) is written as table, json or csv",
                a.out.format.name()
            ));
        }
        let at = budget
            .budget_at(a.budget_at_tau, a.budget_at_time)
            .map_err(with_flag_names)?;
        let text = render_with(
            &at,
            a.out.format,
            &gfins::output::kalibr::ImuExport::default(),
        )
        .map_err(with_flag_names)?;
        return Ok((text, warnings));
    }
    let text = render_with(&budget, a.out.format, &imu).map_err(with_flag_names)?;
    Ok((text, warnings))
}

/// The IMU export options, refused with a format that has no IMU noise file.
fn imu_export(a: &PredictArgs) -> Result<gfins::output::kalibr::ImuExport> {
    let mut imu = gfins::output::kalibr::ImuExport::default();
    if a.out.format.imu_stack().is_none() {
        for (flag, given) in [
            ("--kalibr-fit", a.kalibr_fit.is_some()),
            ("--kalibr-inflate", a.kalibr_inflate.is_some()),
        ] {
            if given {
                return Err(anyhow!(
                    "invalid {flag}: it applies to --format kalibr, vins or openvins, not {}",
                    a.out.format.name()
                ));
            }
        }
    }
    if let Some(f) = a.kalibr_fit {
        imu.fit = f;
    }
    if let Some(k) = a.kalibr_inflate {
        imu.inflate = k;
    }
    imu.validate().map_err(with_flag_names)?;
    Ok(imu)
}
