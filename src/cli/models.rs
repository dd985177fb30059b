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
    for b in gfins::input::bundled_devices() {
        let d = gfins::input::parse_device(b.text, b.path)?;
        let what = match (&d.accelerometer, &d.gyro) {
            (Some(_), Some(_)) => "accelerometer, gyro",
            (Some(_), None) => "accelerometer",
            _ => "gyro",
        };
        out += &format!("{:<12} {:<24} {:<22} {}\n", b.name, b.path, what, d.name);
    }
    write_stdout(&out)
}

/// `gfins arrays`: the bundled arrays with their estimator, condition number and noise gains.
pub(super) fn cmd_arrays(args: &ArraysArgs) -> Result<()> {
    let mut rows = Vec::new();
    for b in gfins::input::bundled_arrays() {
        let spec = gfins::input::parse_array_spec(b.text, b.path)?;
        let array = spec
            .at_size(args.half_size_m)
            .map_err(super::with_flag_names)?;
        let array = match &args.estimator {
            Some(e) => array.with_estimator(e.parse::<EstimatorKind>()?),
            None => array,
        };
        rows.push(array_info(b.name, b.path, &array));
    }
    let text = match args.format {
        ArraysFormat::Json => serde_json::to_string_pretty(&rows)? + "\n",
        ArraysFormat::Table => {
            let mut out = format!(
                "{:<8} {:<20} {:>2} {:<11} {:>8} {:>9} {:>9} {:>9} {:>10} {:>10} {:>10} {:>8}\n",
                "array",
                "file",
                "N",
                "estimator",
                "cond",
                "P_ax",
                "P_ay",
                "P_az",
                "P_wdx",
                "P_wdy",
                "P_wdz",
                "mu"
            );
            for r in &rows {
                let (Some(g), Some(cond), Some(mu)) =
                    (&r.gains, r.condition_number, r.feedback_coefficient)
                else {
                    // No estimator for this design: no numbers, and the reason below.
                    out += &format!(
                        "{:<8} {:<20} {:>2} {:<11} (no estimator: see below)\n",
                        r.name, r.file, r.sensors, r.estimator
                    );
                    continue;
                };
                out +=
                    &format!(
                    "{:<8} {:<20} {:>2} {:<11} {:>8.3} {:>9.4} {:>9.4} {:>9.4} {:>10.4} {:>10.4} \
                     {:>10.4} {:>8.4}\n",
                    r.name, r.file, r.sensors, r.estimator, cond, g[0], g[1], g[2], g[3], g[4],
                    g[5], mu
                );
            }
            let mut errors = rows
                .iter()
                .filter_map(|r| Some((&r.name, r.error.as_ref()?)));
            if let Some((name, e)) = errors.next() {
                out += &format!("\n{name}: {e}\n");
                for (name, e) in errors {
                    out += &format!("{name}: {e}\n");
                }
            }
            out += "\nP_k: PSD gain of output k over one sensor's PSD (the diagonal of E Eᵀ; \
                    linear rows dimensionless,\nangular rows 1/m²); mu: feedback coefficient of \
                    the angular rows (0: no angular-velocity feedback).\nHalf-size ";
            out += &match args.half_size_m {
                Some(h) => format!("{h} m (--half-size-m).\n"),
                None => "0.25 m, as the files are written (--half-size-m redraws them).\n".into(),
            };
            out
        }
    };
    write_stdout(&text)
}

/// One row of `gfins arrays`.
#[derive(serde::Serialize)]
struct ArrayInfo {
    name: String,
    file: String,
    sensors: usize,
    estimator: String,
    /// `None` (JSON null) where the array has no estimator of this kind (then `error`).
    condition_number: Option<f64>,
    /// Diagonal of `E Eᵀ`: a_x, a_y, a_z, Ω̇_x, Ω̇_y, Ω̇_z.
    gains: Option<[f64; 6]>,
    /// PSD gain of `|Ω|² = −tr(W)/2` (tensor estimator), 1/m².
    rate_squared_gain: Option<f64>,
    feedback_coefficient: Option<f64>,
    error: Option<String>,
}

fn array_info(name: &str, file: &str, array: &SensorArray) -> ArrayInfo {
    let mut info = ArrayInfo {
        name: name.into(),
        file: file.into(),
        sensors: array.sensors().len(),
        estimator: array.estimator_kind().to_string(),
        condition_number: None,
        gains: None,
        rate_squared_gain: None,
        feedback_coefficient: None,
        error: None,
    };
    match array.estimator() {
        Ok(est) => {
            let p = est.gain_matrix();
            info.condition_number = Some(est.condition_number);
            info.gains = Some(std::array::from_fn(|k| p[k][k]));
            info.rate_squared_gain = est
                .rate_squared_weights()
                .map(|w| w.iter().map(|v| v * v).sum());
            info.feedback_coefficient = Some(est.feedback_coefficient());
        }
        Err(e) => info.error = Some(e.to_string()),
    }
    info
}
