//! `gfins models`: the bundled models and devices.

use super::*;

pub(super) fn cmd_models() -> Result<()> {
    let mut out = format!("{:<12} {:<24} {:<22} name\n", "model", "file", "record");
    for b in bundled_models() {
        let m = parse_model(b.text, b.path, Some(Path::new("models")))?;
        let rec = m.record().map_or("-".to_string(), |r| {
            format!("{} Hz, {} s", r.sample_rate_hz(), r.duration_s())
        });
        out += &format!("{:<12} {:<24} {:<22} {}\n", b.name, b.path, rec, m.name());
    }
    out += &format!(
        "\n{:<12} {:<24} {:<22} name\n",
        "device", "file", "measures"
    );
    for b in gfins::io::bundled_devices() {
        let d = gfins::io::parse_device(b.text, b.path)?;
        let what = match (&d.accelerometer, &d.gyro) {
            (Some(_), Some(_)) => "accelerometer, gyro",
            (Some(_), None) => "accelerometer",
            _ => "gyro",
        };
        out += &format!("{:<12} {:<24} {:<22} {}\n", b.name, b.path, what, d.name);
    }
    write_stdout(&out)
}
