//! `gfins sweep`: a trade study over the Cartesian product of design axes.

use super::*;

#[derive(Args, Debug)]
pub(super) struct SweepArgs {
    /// Sweep file (TOML; see the README): base design, [axes], [outputs].
    sweep: PathBuf,
    /// csv (a header, one row per design) or json (an object of columns).
    #[arg(long, value_name = "FORMAT", default_value = "csv")]
    format: SweepFormat,
    /// Write to this file (atomically) instead of standard output.
    #[arg(long, short, value_name = "PATH")]
    output: Option<PathBuf>,
    /// Worker threads [default: all cores]; the output does not depend on it.
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub(super) enum SweepFormat {
    Csv,
    Json,
}

pub(super) fn cmd_sweep(a: SweepArgs) -> Result<()> {
    if let Some(o) = &a.output {
        refuse_inputs("--output", o, &[a.sweep.as_path()])?;
    }
    let spec = gfins::sweep::load_sweep(&a.sweep)?;
    let n = spec.designs();
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(t) = a.threads {
        if t == 0 || t > MAX_THREADS {
            return Err(anyhow!(
                "invalid --threads: must be 1..={MAX_THREADS}, got {t}"
            ));
        }
        b = b.num_threads(t);
    }
    let pool = b
        .build()
        .map_err(|e| anyhow!("invalid --threads: cannot start the worker threads: {e}"))?;
    let pb = if n >= 1000 {
        progress_bar(n)
    } else {
        indicatif::ProgressBar::hidden()
    };
    let table =
        pool.install(|| gfins::sweep::run_sweep(&spec, &|done| pb.set_position(done as u64)))?;
    pb.finish_and_clear();
    // Every file the designs name has been read by now: an output that is one is refused
    // before anything is said about the rows.
    if let Some(o) = &a.output {
        gfins::output::export::check_output(o)?;
    }
    let warned = table
        .rows
        .iter()
        .filter(|r| matches!(r.last(), Some(gfins::sweep::Cell::Text(s)) if !s.is_empty()))
        .count();
    if warned > 0 {
        eprintln!(
            "warning: {warned} of {n} designs are outside the first-order analysis' domain \
             (column warnings)"
        );
    }
    let text = match a.format {
        SweepFormat::Csv => table.to_csv()?,
        SweepFormat::Json => table.to_json(),
    };
    match &a.output {
        Some(p) => write_atomic(p, text.as_bytes())?,
        None => write_stdout(&text)?,
    }
    Ok(())
}
