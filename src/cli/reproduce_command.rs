//! `gfins reproduce`: the command (the figures and the report are in `reproduce`).

use super::*;

#[derive(Args, Debug)]
pub(super) struct ReproduceArgs {
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR", default_value = "reproduce")]
    out: PathBuf,
    /// Realizations per Monte Carlo run (the paper used 1000).
    #[arg(long, value_name = "R", default_value_t = 1000)]
    runs: usize,
    /// Seed of the first Monte Carlo run (the others use seed+1, seed+2).
    #[arg(long, value_name = "S", default_value_t = 1)]
    seed: u64,
}

pub(super) fn cmd_reproduce(a: ReproduceArgs) -> Result<()> {
    let settings = reproduce::ReproduceSettings {
        out_dir: a.out.clone(),
        runs: a.runs,
        seed: a.seed,
    };
    let start = std::time::Instant::now();
    let out = reproduce::reproduce(&settings, &|m| eprintln!("{m}"))?;
    eprintln!(
        "wrote {} figures and {} in {:.1} s",
        out.figures.len(),
        out.report.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
