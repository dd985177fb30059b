//! `gfins simulate` and `gfins check`: the Monte Carlo and its comparison with the engine.

use super::*;

#[derive(Args, Debug)]
#[command(allow_negative_numbers = true)]
pub(super) struct SimulateArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    #[command(flatten)]
    mc: MonteCarloArgs,
    #[command(flatten)]
    out: OutputArgs,
}

#[derive(Args, Debug)]
#[command(allow_negative_numbers = true)]
pub(super) struct CheckArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    #[command(flatten)]
    mc: MonteCarloArgs,
    /// Leakage treatment of the prediction (see predict).
    #[arg(long, value_name = "MODEL", default_value = "finite-record")]
    leakage: LeakageModel,
    /// Largest accepted |simulated/predicted − 1| for PSD bands.
    #[arg(long, value_name = "FRACTION", default_value_t = gfins::check::PSD_TOLERANCE)]
    tolerance: f64,
    /// Largest accepted |simulated/predicted − 1| for Allan deviations.
    #[arg(long, value_name = "FRACTION", default_value_t = gfins::check::ADEV_TOLERANCE)]
    adev_tolerance: f64,
    #[command(flatten)]
    out: OutputArgs,
}

pub(super) fn cmd_simulate(a: SimulateArgs) -> Result<()> {
    let mut inputs = a.scenario.inputs();
    inputs.extend(a.mc.motion.as_deref());
    a.out.check_inputs(&inputs)?;
    let (array, models, settings) = a.scenario.simulation(&a.mc)?;
    let pb = progress_bar(settings.runs);
    let mut report =
        a.mc.pool()?
            .install(|| {
                gfins::simulate::simulate_sensors(&models, &array, &settings, &|done| {
                    pb.set_position(done as u64)
                })
            })
            .map_err(with_flag_names)?;
    pb.finish_and_clear();
    (report.inputs.model_file, report.inputs.array_file) = a.scenario.files_echo();
    report.inputs.motion_file = a.mc.motion.as_ref().map(|p| p.display().to_string());
    warn(&report.warnings, &a.out)?;
    emit(&report, &a.out)
}

pub(super) fn cmd_check(a: CheckArgs) -> Result<()> {
    let mut inputs = a.scenario.inputs();
    inputs.extend(a.mc.motion.as_deref());
    a.out.check_inputs(&inputs)?;
    let (array, models, settings) = a.scenario.simulation(&a.mc)?;
    for (flag, v) in [
        ("--tolerance", a.tolerance),
        ("--adev-tolerance", a.adev_tolerance),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(anyhow!(
                "invalid {flag}: must be a finite fraction > 0, got {v}"
            ));
        }
    }
    let pb = progress_bar(settings.runs);
    let report =
        a.mc.pool()?
            .install(|| {
                gfins::check::check_sensors(
                    &models,
                    &array,
                    &settings,
                    a.leakage,
                    a.tolerance,
                    a.adev_tolerance,
                    &|done| pb.set_position(done as u64),
                )
            })
            .map_err(with_flag_names)?;
    pb.finish_and_clear();
    // The prediction in the output: band averages for long records, as predict's default.
    let mut report = report;
    let bins = report.budget.frequency_hz.len();
    if bins > gfins::propagation::bands::AUTO_BANDS_ABOVE_BINS {
        report.budget = report
            .budget
            .clone()
            .banded(gfins::propagation::bands::AUTO_BANDS);
    }
    warn(&report.warnings, &a.out)?;
    emit(&report, &a.out)?;
    if !report.in_domain {
        Err(anyhow::Error::new(OutsideDomain))
    } else if report.pass {
        Ok(())
    } else {
        let failed = report.comparisons.iter().filter(|c| !c.pass).count();
        Err(anyhow!(
            "check failed: {failed} of {} comparisons outside the tolerance",
            report.comparisons.len()
        ))
    }
}
