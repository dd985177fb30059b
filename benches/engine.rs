//! Criterion benchmarks of the engine's hot paths, on the same inputs as the Python peers
//! (`examples/peer_compare.rs` runs both side by side and prints the ratios).
//!
//! `cargo bench --bench engine`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};

use gfins::allan::{adev_from_grid, overlapping_adev};
use gfins::input::load_model;
use gfins::{predict, Scenario, SensorArray};

/// `n` log-spaced values from `lo` to `hi`.
fn logspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64))
        .collect()
}

fn bench_predict(c: &mut Criterion) {
    let mut g = c.benchmark_group("predict");
    let cube = SensorArray::cube(0.25).unwrap();
    for name in ["lf", "hf"] {
        let model = load_model(name.as_ref()).unwrap();
        let settings = Scenario::new(model.record().unwrap());
        g.bench_function(BenchmarkId::new("paper_record", name), |b| {
            b.iter(|| predict(&model, &cube, &settings).unwrap())
        });
        // A prepared engine: a budget for a new cube size, and for a new noise scale.
        let predictor = gfins::Predictor::new(&model, &settings).unwrap();
        let other = SensorArray::cube(0.4).unwrap();
        g.bench_function(BenchmarkId::new("prepared_budget_new_size", name), |b| {
            b.iter(|| predictor.budget(&other).unwrap())
        });
        g.bench_function(BenchmarkId::new("prepared_budget_noise_scale", name), |b| {
            b.iter(|| predictor.budget_scaled(&cube, 0.3).unwrap())
        });
        // The same without the contributions (what a table or a chart of totals uses).
        let design = gfins::Design::new(other.clone());
        g.bench_function(BenchmarkId::new("prepared_totals_new_size", name), |b| {
            b.iter(|| predictor.budget_totals_of(&design).unwrap())
        });
    }
    g.finish();
}

fn bench_psd_to_adev(c: &mut Criterion) {
    // allantools.psd2allan's benchmark input: a white PSD of 2e-10 on f = linspace(0, 0.5, n).
    let n = 1_000_000;
    let f: Vec<f64> = (0..n).map(|i| 0.5 * i as f64 / (n - 1) as f64).collect();
    let s = vec![2e-10; n];
    let taus = logspace(2.0, 1e5, 100);
    let mut g = c.benchmark_group("psd_to_adev");
    g.sample_size(10);
    g.bench_function("grid_1e6_points_100_tau", |b| {
        b.iter(|| adev_from_grid(&f, &s, &taus).unwrap())
    });
    g.finish();
}

fn bench_oadev(c: &mut Criterion) {
    // 1e7 white samples (SplitMix64 + Box–Muller, seed 1), 100 log-spaced τ from 1 to N/4.
    let n = 10_000_000;
    let y = white_samples(n, 1);
    let taus: Vec<f64> = logspace(1.0, (n / 4) as f64, 100)
        .into_iter()
        .map(|t| t.round())
        .collect();
    let mut g = c.benchmark_group("oadev");
    g.sample_size(10);
    g.bench_function("1e7_samples_100_tau", |b| {
        b.iter(|| overlapping_adev(&y, 1.0, &taus).unwrap())
    });
    g.finish();
}

/// Seeded white Gaussian samples (the simulator's stream for seed `seed`, realization 0).
fn white_samples(n: usize, seed: u64) -> Vec<f64> {
    let mut rng = gfins::synthesis::rng::Stream::new(seed, 0);
    (0..n).map(|_| rng.normal()).collect()
}

fn bench_simulate(c: &mut Criterion) {
    // 100 realizations of each paper record with every statistic (the full 1000-run figures
    // come from `examples/peer_compare.rs`).
    let mut g = c.benchmark_group("simulate");
    g.sample_size(10);
    let cube = SensorArray::cube(0.25).unwrap();
    for name in ["lf", "hf"] {
        let model = load_model(name.as_ref()).unwrap();
        let mut s = gfins::simulate::SimulationSettings::new(model.record().unwrap());
        s.runs = 100;
        g.bench_function(BenchmarkId::new("100_runs", name), |b| {
            b.iter(|| gfins::simulate::simulate(&model, &cube, &s, &|_| {}).unwrap())
        });
    }
    g.finish();
}

fn bench_charts(c: &mut Criterion) {
    // The six-panel noise budget of `gfins plot predict lf hf` (HF: 25 000 bins per spectrum).
    let cube = SensorArray::cube(0.25).unwrap();
    let values: Vec<gfins::NoiseBudget> = ["lf", "hf"]
        .iter()
        .map(|n| {
            let m = load_model(n.as_ref()).unwrap();
            predict(&m, &cube, &Scenario::new(m.record().unwrap())).unwrap()
        })
        .collect();
    let entries: Vec<gfins::figures::Entry<'_, gfins::NoiseBudget>> = values
        .iter()
        .zip(["lf", "hf"])
        .enumerate()
        .map(|(i, (v, n))| gfins::figures::Entry {
            label: n.to_uppercase(),
            color: gfins::figures::model_color(n, i),
            output: v,
        })
        .collect();
    let fig = gfins::figures::budget_figure("budget", &entries).unwrap();
    let mut g = c.benchmark_group("chart");
    g.sample_size(10);
    g.bench_function("budget_png_1800x1730", |b| {
        b.iter(|| gfins::plot::render_png(&fig).unwrap())
    });
    g.bench_function("budget_svg", |b| {
        b.iter(|| gfins::plot::render_svg(&fig).unwrap())
    });
    g.finish();
}

criterion_group!(
    benches,
    bench_predict,
    bench_psd_to_adev,
    bench_oadev,
    bench_simulate,
    bench_charts
);
criterion_main!(benches);
