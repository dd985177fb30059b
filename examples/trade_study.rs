//! Trade study through the library: sweep the cube half-size ℓ and an accelerometer noise
//! scale factor, and tabulate the Allan deviations at τ = 1 s of linear acceleration and
//! angular velocity (x axis) for the bundled LF model on its own record. The engine is prepared
//! once ([`gfins::Predictor`]); each design is then a cheap `budget_scaled`.
//!
//! Run: `cargo run --release --example trade_study`

use gfins::io::load_model;
use gfins::{Predictor, Record, SensorArray, Settings};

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
    let base = load_model(std::path::Path::new("lf"))?;
    let record = base.record().unwrap_or(Record::new(1.0, 10_000.0)?);
    let mut settings = Settings::new(record);
    settings.tau_s = Some(vec![1.0]);
    let predictor = Predictor::new(&base, &settings)?;
    let mut rows = Vec::new();
    for &l in half_sizes_m {
        let array = SensorArray::cube(l)?;
        for &k in noise_scales {
            let b = predictor.budget_scaled(&array, k)?;
            rows.push(Row {
                half_size_m: l,
                noise_scale: k,
                linear_adev_1s: b.linear_acceleration_adev.x[0],
                angular_velocity_adev_1s: b.angular_velocity_adev.x[0],
            });
        }
    }
    Ok(rows)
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
