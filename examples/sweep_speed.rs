//! The sweep benchmark, side by side in one run: 10 000 designs (100 cube half-sizes ×
//! 100 noise scales on the LF paper record, τ = 1, 10, 100 s) by `gfins::sweep::run_sweep`,
//! against `gfins::predict` called per design (timed on every 100th design, 100 calls, and
//! scaled to 10 000: a full loop would take ~30 s). Best of 3 for the sweep. Then the same
//! sweep on Earth (`gravity_m_s2 = 9.80665`, the Schuler loop), once; and over a hybrid cube
//! (HF on sensors 2 and 5, LF on the others: one engine for both models), once.
//!
//! Run: `cargo run --release --example sweep_speed`

use std::time::Instant;

use gfins::input::load_model;
use gfins::sweep::{parse_sweep, run_sweep};
use gfins::{predict, Record, Scenario, SensorArray};

const SWEEP: &str = "model = \"lf\"\n[record]\nsample_rate_hz = 1.0\nduration_s = 10000.0\n\
    [axes]\nhalf_size_m = { from = 0.05, to = 1.0, points = 100, spacing = \"log\" }\n\
    noise_scale = { from = 0.1, to = 10.0, points = 100, spacing = \"log\" }\n\
    [outputs]\ntau_s = [1.0, 10.0, 100.0]\n";

fn main() -> gfins::Result<()> {
    let spec = parse_sweep(SWEEP, "sweep_speed")?;
    let n = spec.designs();
    let mut best = f64::INFINITY;
    let mut rows = 0;
    for _ in 0..3 {
        let t = Instant::now();
        let table = run_sweep(&spec, &|_| {})?;
        best = best.min(t.elapsed().as_secs_f64());
        rows = table.rows.len();
    }
    let lf = load_model("lf".as_ref())?;
    let mut settings = Scenario::new(Record::new(1.0, 10_000.0)?);
    settings.tau_s = Some(vec![1.0, 10.0, 100.0]);
    let t = Instant::now();
    let mut calls = 0;
    for i in (0..n).step_by(100) {
        let d = spec.design(i);
        let num = |k: &str| {
            d.iter()
                .find(|(n, _)| n == k)
                .and_then(|(_, v)| match v {
                    gfins::sweep::Value::Num(x) => Some(*x),
                    _ => None,
                })
                .unwrap_or(1.0)
        };
        let model = lf.clone().scaled(num("noise_scale"))?;
        let b = predict(&model, &SensorArray::cube(num("half_size_m"))?, &settings)?;
        assert!(b.linear_acceleration_adev.x[0] > 0.0);
        calls += 1;
    }
    let per_call = t.elapsed().as_secs_f64() / calls as f64;
    let loop_s = per_call * n as f64;
    println!(
        "sweep: {rows} designs in {best:.3} s ({:.1} µs a design, {} threads)",
        best / n as f64 * 1e6,
        rayon::current_num_threads()
    );
    println!(
        "predict per design: {:.2} ms a call ({calls} calls) -> {loop_s:.1} s for {n} designs",
        per_call * 1e3
    );
    println!("ratio: {:.0}x", loop_s / best);
    let earth = SWEEP.replacen(
        "model = \"lf\"\n",
        "model = \"lf\"\ngravity_m_s2 = 9.80665\n",
        1,
    );
    let spec = parse_sweep(&earth, "sweep_speed")?;
    let t = Instant::now();
    let table = run_sweep(&spec, &|_| {})?;
    let s = t.elapsed().as_secs_f64();
    println!(
        "sweep on Earth: {} designs in {s:.2} s ({:.2} ms a design)",
        table.rows.len(),
        s / n as f64 * 1e3
    );
    // The hybrid cube, written beside the sweep in a temporary directory.
    let dir = std::env::temp_dir().join(format!("gfins-sweep-speed-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| gfins::Error::invalid("dir", e.to_string()))?;
    let cube = gfins::input::bundled_arrays()
        .iter()
        .find(|b| b.name == "cube")
        .map(|b| b.text)
        .unwrap_or_default();
    let mut hybrid = String::new();
    for (i, part) in cube.split("[[sensor]]").enumerate() {
        if i > 0 {
            hybrid.push_str("[[sensor]]");
        }
        hybrid.push_str(part.trim_end());
        hybrid.push_str(if i == 2 || i == 5 {
            "\nmodel = \"hf\"\n\n"
        } else {
            "\n\n"
        });
    }
    let array = dir.join("hybrid.toml");
    std::fs::write(&array, hybrid).map_err(|e| gfins::Error::invalid("dir", e.to_string()))?;
    let hybrid_sweep = SWEEP.replacen(
        "model = \"lf\"\n",
        &format!(
            "model = \"lf\"\narray = {:?}\n",
            array.display().to_string()
        ),
        1,
    );
    let spec = parse_sweep(&hybrid_sweep, "sweep_speed")?;
    let t = Instant::now();
    let table = run_sweep(&spec, &|_| {})?;
    let s = t.elapsed().as_secs_f64();
    let _ = std::fs::remove_dir_all(&dir);
    println!(
        "sweep of the hybrid cube (LF and HF sensors): {} designs in {s:.2} s ({:.1} µs a design)",
        table.rows.len(),
        s / n as f64 * 1e6
    );
    Ok(())
}
