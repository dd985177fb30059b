//! Trade study through the library's sweep API (`gfins::sweep`, what `gfins sweep` runs): the
//! cube half-size ℓ against an accelerometer noise scale factor for the bundled LF model on its
//! own record, tabulating the Allan deviations at τ = 1 s of linear acceleration and angular
//! velocity (x axis). The engine is prepared once; each design is a cheap summary.
//!
//! Run: `cargo run --release --example trade_study`

use gfins::sweep::{parse_sweep, run_sweep, Cell};

/// One row of the study.
#[derive(Debug, Clone, Copy)]
pub struct Row {
    /// Cube half-size, m.
    pub half_size_m: f64,
    /// ASD scale factor applied to the accelerometer model.
    pub noise_scale: f64,
    /// Linear-acceleration ADEV at 1 s, m/s².
    pub linear_adev_1s: f64,
    /// Angular-velocity ADEV at 1 s, rad/s.
    pub angular_velocity_adev_1s: f64,
}

/// Runs the sweep.
pub fn sweep(half_sizes_m: &[f64], noise_scales: &[f64]) -> gfins::Result<Vec<Row>> {
    let spec = parse_sweep(
        &format!(
            "model = \"lf\"\n[axes]\nhalf_size_m = {half_sizes_m:?}\nnoise_scale = {noise_scales:?}\n\
             [outputs]\ntau_s = [1.0]\n"
        ),
        "trade_study",
    )?;
    let table = run_sweep(&spec, &|_| {})?;
    let col = |name: &str| table.columns.iter().position(|c| c == name);
    let (lin, ang) = (
        col("linear_acceleration_adev_x_tau_1s"),
        col("angular_velocity_adev_x_tau_1s"),
    );
    let num = |r: &[Cell], j: Option<usize>| match j.map(|j| &r[j]) {
        Some(Cell::Num(v)) => *v,
        _ => f64::NAN,
    };
    Ok(table
        .rows
        .iter()
        .map(|r| Row {
            half_size_m: num(r, Some(0)),
            noise_scale: num(r, Some(1)),
            linear_adev_1s: num(r, lin),
            angular_velocity_adev_1s: num(r, ang),
        })
        .collect())
}

/// The sweep as a printable table.
pub fn table(rows: &[Row]) -> String {
    let mut s = String::from(
        "half_size_m  noise_scale  linear_adev_1s_m_s2  angular_velocity_adev_1s_rad_s\n",
    );
    for r in rows {
        s += &format!(
            "{:>11} {:>12} {:>20.4e} {:>31.4e}\n",
            r.half_size_m, r.noise_scale, r.linear_adev_1s, r.angular_velocity_adev_1s
        );
    }
    s
}

#[allow(dead_code)]
fn main() -> gfins::Result<()> {
    let rows = sweep(&[0.05, 0.1, 0.25, 0.5, 1.0], &[0.01, 0.1, 1.0])?;
    print!("{}", table(&rows));
    Ok(())
}
