//! Side-by-side timing against the Python peers (allantools), on identical inputs, in one run.
//!
//! ```sh
//! bash ../shared/peers/setup.sh          # once: creates /tmp/gfins-peers-venv
//! cargo run --release --example peer_compare
//! ```
//!
//! For each operation it times gfins (best of 3, in process) and the peer (its own
//! `time.perf_counter` around the call, as `peer_bench.py` reports), checks that the results
//! agree, and prints the speed ratio. `PEERS_VENV` and `PEERS_DIR` override the locations.

use std::io::Write;
use std::process::Command;
use std::time::Instant;

use gfins::allan::{adev_from_grid, overlapping_adev};

fn logspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64))
        .collect()
}

/// Seeded white Gaussian samples (the simulator's stream for seed `seed`, realization 0).
fn white_samples(n: usize, seed: u64) -> Vec<f64> {
    let mut rng = gfins::synthesis::rng::Stream::new(seed, 0);
    (0..n).map(|_| rng.normal()).collect()
}

fn best_of<T>(runs: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..runs {
        let t0 = Instant::now();
        let r = f();
        best = best.min(t0.elapsed().as_secs_f64());
        out = Some(r);
    }
    (best, out.expect("runs > 0"))
}

fn peer(python: &str, script: &str, args: &[String]) -> Option<serde_json::Value> {
    let out = Command::new(python).arg(script).args(args).output().ok()?;
    if !out.status.success() {
        eprintln!("peer failed: {}", String::from_utf8_lossy(&out.stderr));
        return None;
    }
    serde_json::from_slice(&out.stdout).ok()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let venv = std::env::var("PEERS_VENV").unwrap_or_else(|_| "/tmp/gfins-peers-venv".into());
    let dir = std::env::var("PEERS_DIR").unwrap_or_else(|_| "../shared/peers".into());
    let python = format!("{venv}/bin/python");
    let script = format!("{dir}/peer_bench.py");
    let tmp = std::env::temp_dir().join(format!("gfins-peer-{}", std::process::id()));
    std::fs::create_dir_all(&tmp)?;

    // 1. Overlapping ADEV of 1e7 samples at 100 log-spaced τ.
    let n = 10_000_000;
    let y = white_samples(n, 1);
    let taus: Vec<f64> = logspace(1.0, (n / 4) as f64, 100)
        .into_iter()
        .map(|t| t.round())
        .collect();
    let data = tmp.join("samples.f64");
    let mut f = std::fs::File::create(&data)?;
    for v in &y {
        f.write_all(&v.to_le_bytes())?;
    }
    let tau_file = tmp.join("taus.txt");
    std::fs::write(
        &tau_file,
        taus.iter().map(|t| format!("{t}\n")).collect::<String>(),
    )?;
    let (ours, dev) = best_of(3, || overlapping_adev(&y, 1.0, &taus).expect("valid input"));
    println!("oadev 1e7 samples, 100 tau: gfins {ours:.3} s");
    if let Some(p) = peer(
        &python,
        &script,
        &[
            "oadev".into(),
            data.display().to_string(),
            "1".into(),
            tau_file.display().to_string(),
        ],
    ) {
        let secs = p["seconds"].as_f64().unwrap_or(f64::NAN);
        let list = |k: &str| -> Vec<f64> {
            p[k].as_array()
                .map(|a| a.iter().filter_map(|v| v.as_f64()).collect())
                .unwrap_or_default()
        };
        // allantools drops duplicate τ: match its results to ours by τ.
        let (their_tau, theirs) = (list("tau_s"), list("adev"));
        let worst = their_tau
            .iter()
            .zip(&theirs)
            .filter_map(|(t, b)| {
                let i = dev.tau_s.iter().position(|x| (x - t).abs() < 1e-9)?;
                Some(((dev.adev[i] - b) / b).abs())
            })
            .fold(0.0, f64::max);
        println!(
            "  allantools.oadev {secs:.3} s -> gfins is {:.1}x faster; max relative difference \
             of the {} deviations: {worst:.1e}",
            secs / ours,
            theirs.len()
        );
    }

    // 2. PSD -> ADEV on a 1e6-point grid (1e6 + 1 points: allantools' own resampling fails
    //    on exactly 1e6).
    let np = 1_000_001;
    let fgrid: Vec<f64> = (0..np).map(|i| 0.5 * i as f64 / (np - 1) as f64).collect();
    let s = vec![2e-10; np];
    let ptaus = logspace(2.0, 1e5, 100);
    let (ours, _) = best_of(3, || {
        adev_from_grid(&fgrid, &s, &ptaus).expect("valid input")
    });
    println!("psd->adev 1e6-point grid, 100 tau: gfins {ours:.3} s");
    // The whole gfins process on a 1e6-bin record (white model, fs 1 Hz, T 2e6 s, 100 τ,
    // table output): model in, every spectrum, leakage, Allan deviation and bound out.
    let model = tmp.join("white.toml");
    std::fs::write(
        &model,
        "name = \"white\"\nprovenance = \"peer_compare\"\n[[term]]\nkind = \"power_law\"\n\
         asd_at_1hz = 1e-6\nexponent = 0.0\n",
    )?;
    let whole_taus = logspace(1.0, 1e6, 100)
        .iter()
        .map(|t| format!("{t}"))
        .collect::<Vec<_>>()
        .join(",");
    let exe = std::env::current_exe()?
        .parent()
        .and_then(|d| d.parent())
        .map(|d| d.join("gfins"))
        .ok_or("no target directory")?;
    let (whole, ok) = best_of(3, || {
        Command::new(&exe)
            .arg("predict")
            .arg(&model)
            .args(["--sample-rate-hz", "1", "--duration-s", "2e6", "--tau-s"])
            .arg(&whole_taus)
            .output()
            .map(|o| o.status.success())
            .unwrap_or(false)
    });
    if ok {
        println!("gfins predict (whole process) 1e6-bin record, 100 tau, table: {whole:.3} s");
    } else {
        println!(
            "gfins predict (whole process): could not run {} (build the binary)",
            exe.display()
        );
    }
    if let Some(p) = peer(&python, &script, &["psd2allan".into(), np.to_string()]) {
        let secs = p["seconds"].as_f64().unwrap_or(f64::NAN);
        println!(
            "  allantools.psd2allan {secs:.3} s for {} tau -> gfins is {:.1}x faster (and \
             computes {} tau)",
            p["taus"],
            secs / ours,
            ptaus.len()
        );
        if ok {
            println!(
                "  whole-process gfins predict on 1e6 bins is {:.1}x faster than psd2allan \
                 on its 1e6-point grid",
                secs / whole
            );
        }
    }
    // 3. The Monte Carlo: 1000 realizations of each paper record (all statistics) against the
    //    same computation in numpy (benches/numpy_simulate.py, timed on fewer runs and scaled
    //    per run, since it is linear in the run count).
    let cube = gfins::SensorArray::cube(0.25)?;
    let mut total = 0.0;
    let mut peer_total = 0.0;
    let mut lean_total = 0.0;
    // The single power laws the numpy peer implements (models/hf-power-law.toml, lf-power-law.toml).
    for (name, exponent, peer_runs) in
        [("hf-power-law", -2.4, 20usize), ("lf-power-law", -2.0, 100)]
    {
        let model = gfins::input::load_model(name.as_ref())?;
        let record = model.record().ok_or("bundled model has a record")?;
        let mut s = gfins::simulate::SimulationSettings::new(record);
        s.runs = 1000;
        let (ours, _) = best_of(1, || {
            gfins::simulate::simulate(&model, &cube, &s, &|_| {}).expect("valid input")
        });
        total += ours;
        println!("simulate {name}, 1000 runs: gfins {ours:.2} s");
        if let Some(p) = peer(
            &python,
            "benches/numpy_simulate.py",
            &[
                record.sample_rate_hz().to_string(),
                record.duration_s().to_string(),
                exponent.to_string(),
                peer_runs.to_string(),
            ],
        ) {
            let per_run = p["seconds_per_run"].as_f64().unwrap_or(f64::NAN);
            peer_total += per_run * 1000.0;
            println!(
                "  numpy (colorednoise + cumsum + scipy welch) {:.2} s per 1000 runs \
                 ({peer_runs} timed) -> gfins is {:.1}x faster",
                per_run * 1000.0,
                per_run * 1000.0 / ours
            );
        }
        // The lean, vectorised numpy of the same steps (batched, float32 shaping FFTs on both
        // cores).
        if let Some(p) = peer(
            &python,
            "benches/numpy_simulate_lean.py",
            &[
                record.sample_rate_hz().to_string(),
                record.duration_s().to_string(),
                exponent.to_string(),
                (5 * peer_runs).to_string(),
            ],
        ) {
            let per_run = p["seconds_per_run"].as_f64().unwrap_or(f64::NAN);
            lean_total += per_run * 1000.0;
            println!(
                "  lean vectorised numpy (batched, float32 FFTs, {} workers) {:.2} s per 1000 \
                 runs ({} timed) -> gfins is {:.1}x faster",
                p["workers"],
                per_run * 1000.0,
                5 * peer_runs,
                per_run * 1000.0 / ours
            );
        }
    }
    println!(
        "simulate HF + LF, 1000 runs each: gfins {total:.2} s, numpy {peer_total:.1} s -> {:.1}x, \
         lean numpy {lean_total:.1} s -> {:.1}x",
        peer_total / total,
        lean_total / total
    );
    let _ = std::fs::remove_dir_all(&tmp);
    Ok(())
}
