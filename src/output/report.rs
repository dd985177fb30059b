//! [`Report`] implementations: how each result reads as a table and as long-form CSV.

use serde::{Deserialize, Serialize};

use crate::output::export::{Field, Report, Row};
use crate::propagation::{crossing_time_s, Axes, NoiseBudget};

const AXES: [&str; 3] = ["x", "y", "z"];

fn sci(v: f64) -> String {
    format!("{v:>10.3e}")
}

/// An averaging time in a table's 10-character column: as written when that fits (1, 0.5,
/// 1000000), else to 6 significant digits (1.1497569953977358 → 1.14976), so that a τ list
/// from a logspace keeps the columns aligned.
fn tau_cell(t: f64) -> String {
    let short = format!("{t}");
    if short.len() <= 10 {
        return format!("{short:>10}");
    }
    let six = format!("{t:.5e}");
    let v: f64 = six.parse().unwrap_or(t);
    let plain = format!("{v}");
    if plain.len() <= 10 {
        format!("{plain:>10}")
    } else {
        format!("{:>10}", format!("{t:.4e}"))
    }
}

/// The linear-acceleration and angular-velocity Allan deviations side by side, one τ a row.
fn adev_table(tau_s: &[f64], linear: &Axes<Vec<f64>>, angular: &Axes<Vec<f64>>) -> String {
    let mut s = String::from(
        "            linear acceleration ADEV (m/s^2)     angular velocity ADEV (rad/s)\n   \
         tau (s)       x          y          z           x          y          z\n",
    );
    for (k, t) in tau_s.iter().enumerate() {
        s += &tau_cell(*t);
        for a in 0..3 {
            s += &format!(" {}", sci(linear.get(a)[k]));
        }
        s += " ";
        for a in 0..3 {
            s += &format!(" {}", sci(angular.get(a)[k]));
        }
        s += "\n";
    }
    s
}

impl Report for NoiseBudget {
    fn imu_yaml(
        &self,
        stack: crate::output::kalibr::ImuStack,
        opts: &crate::output::kalibr::ImuExport,
    ) -> Option<crate::Result<String>> {
        Some(crate::output::kalibr::imu_yaml(self, stack, opts))
    }

    fn table(&self) -> String {
        let i = &self.inputs;
        let mut s = String::new();
        s += &format!("gfins predict: {}\n", i.model.name());
        s += &format!(
            "array: {} ({} sensors, {} estimator, condition number {:.3})\n",
            i.array.name(),
            i.array.sensors().len(),
            i.array.estimator_kind(),
            i.condition_number
        );
        let bands = match i.frequency_points {
            Some(_) => format!(", spectra on {} log-spaced bands", self.frequency_hz.len()),
            None => String::new(),
        };
        s += &format!(
            "record: {} s at {} Hz ({} bins of {:.3e} Hz{bands}), leakage: {}\n\n",
            i.duration_s,
            i.sample_rate_hz,
            (0.5 * i.sample_rate_hz * i.duration_s + 1e-9).floor(),
            i.resolution_hz,
            match i.leakage {
                crate::LeakageModel::FiniteRecord => "finite-record",
                crate::LeakageModel::Stationary => "stationary",
            }
        );
        s += &adev_table(
            &self.tau_s,
            &self.linear_acceleration_adev,
            &self.angular_velocity_adev,
        );
        s += if self.position_error_includes_leakage {
            "\n95 % bounds (position: the leakage included; orientation: Gaussian):"
        } else if self.linear_analysis_valid_until_s.is_some() {
            "\n95 % bounds (horizontal and orientation: Gaussian; vertical: with its second-order tilt terms):"
        } else {
            "\n95 % bounds (Gaussian part):"
        };
        // On Earth a crossing past the linear analysis' domain is the linear bound's, not one
        // that holds: marked.
        let (lim_pos, lim_ori) = match &self.linear_analysis_valid_until_s {
            Some(d) => (
                [d.x, d.y, d.z],
                [d.x, d.y].into_iter().flatten().reduce(f64::min),
            ),
            None => ([None; 3], None),
        };
        let marked = |t: Option<f64>, lim: Option<f64>| {
            let beyond = matches!((t, lim), (Some(t), Some(l)) if t > l);
            opt_s(t)
                + if beyond {
                    " (beyond the linear domain)"
                } else {
                    ""
                }
        };
        for (a, name) in AXES.iter().enumerate() {
            s += &format!(
                "\n  {name}: |position error| reaches 1 m at {}, |orientation error| reaches 2π rad at {}",
                marked(*self.position_error_p95_reaches_1m_s.get(a), lim_pos[a]),
                marked(*self.orientation_error_p95_reaches_2pi_s.get(a), lim_ori)
            );
        }
        if let Some(d) = &self.linear_analysis_valid_until_s {
            s += "\nlinear analysis on Earth valid until (where the tilt 95 % bound reaches 0.1 rad; the vertical with its second-order tilt terms):";
            for (a, name) in AXES.iter().enumerate() {
                let t = d.get(a).map_or("the end".into(), |t| format!("{t:.4} s"));
                s += &format!(" {name} {t}");
                if a < 2 {
                    s += ",";
                }
            }
            s += " (the bounds beyond are outside the analysis' domain)";
        }
        if self.position_error_includes_leakage {
            s += "\nnon-Gaussian from (tail ratio p95/p50 of |error| more than 10 % from a Gaussian's):";
            for (a, name) in AXES.iter().enumerate() {
                s += &format!(
                    " {name} {}",
                    opt_s(*self.position_error_non_gaussian_from_s.get(a))
                );
                if let Some(v) = &self.velocity_error_non_gaussian_from_s {
                    s += &format!(" (velocity {})", opt_s(*v.get(a)));
                }
                if a < 2 {
                    s += ",";
                }
            }
        }
        s += "\n\nleakage crossover (leakage PSD = direct PSD):";
        for (a, name) in AXES.iter().enumerate() {
            match self.leakage_crossover_hz.get(a) {
                Some(f) => s += &format!(" {name} {f:.3e} Hz"),
                None => s += &format!(" {name} none"),
            }
            if a < 2 {
                s += ",";
            }
        }
        s += "\nleakage onset (leakage rms = direct rms in the time domain):";
        for (a, name) in AXES.iter().enumerate() {
            s += &format!(" {name} {}", opt_s(*self.leakage_onset_s.get(a)));
            if a < 2 {
                s += ",";
            }
        }
        s += "\n";
        if self.feedback_index > 0.0 {
            s += &format!(
                "feedback index of the angular rows: {:.3e}\n",
                self.feedback_index
            );
        }
        for w in &self.warnings {
            s += &format!("warning: {w}\n");
        }
        s
    }

    fn check_finite(&self) -> crate::Result<()> {
        self.each_row(&mut |r| r.check_finite())?;
        // The contributions (in the JSON, not the long-form CSV).
        for c in &self.contributions {
            let series = [
                ("linear_acceleration_psd", &c.linear_acceleration_psd),
                ("angular_acceleration_psd", &c.angular_acceleration_psd),
                ("angular_velocity_psd", &c.angular_velocity_psd),
                ("linear_acceleration_avar", &c.linear_acceleration_avar),
                ("angular_acceleration_avar", &c.angular_acceleration_avar),
                ("angular_velocity_avar", &c.angular_velocity_avar),
                ("position_error_p95_m", &c.position_error_p95_m),
                ("orientation_error_p95_rad", &c.orientation_error_p95_rad),
            ];
            for (name, v) in series {
                let Some(v) = v else { continue };
                for (a, axis) in AXES.iter().enumerate() {
                    if let Some((i, x)) = v.get(a).iter().enumerate().find(|(_, x)| !x.is_finite())
                    {
                        return Err(crate::Error::NonFinite {
                            quantity: format!("contributions[{}].{name} ({axis})", c.name),
                            at: format!("index {i}"),
                            value: *x,
                        });
                    }
                }
            }
        }
        Ok(())
    }

    fn fields(&self) -> Vec<Field<'_>> {
        const F: &str = "frequency_hz";
        const ASD_A: &str = "m/s^2/sqrt(Hz)";
        let f = &self.frequency_hz[..];
        let mut fields = vec![
            Field::one("accelerometer_asd", ASD_A, F, f, &self.accelerometer_asd),
            Field {
                name: "accelerometer_components",
                unit: ASD_A,
                grid: F,
                x: f,
                values: crate::output::export::Values::Components(&self.accelerometer_components),
            },
            Field::per_axis(
                "angular_acceleration_asd",
                "rad/s^2/sqrt(Hz)",
                F,
                f,
                &self.angular_acceleration_asd,
            ),
            Field::per_axis(
                "angular_velocity_asd",
                "rad/s/sqrt(Hz)",
                F,
                f,
                &self.angular_velocity_asd,
            ),
            Field::per_axis(
                "linear_acceleration_asd",
                ASD_A,
                F,
                f,
                &self.linear_acceleration_asd,
            ),
            Field::per_axis(
                "linear_acceleration_direct_asd",
                ASD_A,
                F,
                f,
                &self.linear_acceleration_direct_asd,
            ),
            Field::per_axis(
                "linear_acceleration_leakage_asd",
                ASD_A,
                F,
                f,
                &self.linear_acceleration_leakage_asd,
            ),
        ];
        if let Some(m) = &self.linear_acceleration_motion_asd {
            fields.push(Field::per_axis(
                "linear_acceleration_motion_asd",
                ASD_A,
                F,
                f,
                m,
            ));
        }
        if let (Some(lo), Some(hi)) = (&self.frequency_band_lower_hz, &self.frequency_band_upper_hz)
        {
            fields.push(Field::one("frequency_band_lower_hz", "Hz", F, f, lo));
            fields.push(Field::one("frequency_band_upper_hz", "Hz", F, f, hi));
        }
        let tau = &self.tau_s[..];
        let t = &self.time_s[..];
        fields.extend([
            Field::per_axis(
                "linear_acceleration_adev",
                "m/s^2",
                "tau_s",
                tau,
                &self.linear_acceleration_adev,
            ),
            Field::per_axis(
                "angular_velocity_adev",
                "rad/s",
                "tau_s",
                tau,
                &self.angular_velocity_adev,
            ),
            Field::per_axis(
                "angular_acceleration_adev",
                "rad/s^2",
                "tau_s",
                tau,
                &self.angular_acceleration_adev,
            ),
            Field::per_axis(
                "position_error_p95_m",
                "m",
                "time_s",
                t,
                &self.position_error_p95_m,
            ),
            Field::per_axis(
                "position_error_p50_m",
                "m",
                "time_s",
                t,
                &self.position_error_p50_m,
            ),
            Field::per_axis(
                "position_error_direct_p95_m",
                "m",
                "time_s",
                t,
                &self.position_error_direct_p95_m,
            ),
            Field::per_axis(
                "orientation_error_p95_rad",
                "rad",
                "time_s",
                t,
                &self.orientation_error_p95_rad,
            ),
        ]);
        for (name, v) in [
            ("velocity_error_p95_m_s", &self.velocity_error_p95_m_s),
            ("velocity_error_p50_m_s", &self.velocity_error_p50_m_s),
            (
                "velocity_error_direct_p95_m_s",
                &self.velocity_error_direct_p95_m_s,
            ),
        ] {
            if let Some(v) = v {
                fields.push(Field::per_axis(name, "m/s", "time_s", t, v));
            }
        }
        if let Some(tilt) = &self.position_error_tilt_p95_m {
            fields.push(Field::per_axis(
                "position_error_tilt_p95_m",
                "m",
                "time_s",
                t,
                tilt,
            ));
        }
        if let Some(iv) = &self.adev_intervals {
            for (name, unit, v) in [
                (
                    "linear_acceleration_adev_lo",
                    "m/s^2",
                    &iv.linear_acceleration_adev_lo,
                ),
                (
                    "linear_acceleration_adev_hi",
                    "m/s^2",
                    &iv.linear_acceleration_adev_hi,
                ),
                ("linear_acceleration_edf", "", &iv.linear_acceleration_edf),
                (
                    "angular_velocity_adev_lo",
                    "rad/s",
                    &iv.angular_velocity_adev_lo,
                ),
                (
                    "angular_velocity_adev_hi",
                    "rad/s",
                    &iv.angular_velocity_adev_hi,
                ),
                ("angular_velocity_edf", "", &iv.angular_velocity_edf),
            ] {
                fields.push(Field::per_axis(name, unit, "tau_s", tau, v));
            }
        }
        fields
    }
}

/// The result of `gfins adev`: overlapping Allan deviation of a measured rate series.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AdevReport {
    /// Averaging times actually used (multiples of 1/fs), s.
    pub tau_s: Vec<f64>,
    /// Overlapping Allan deviation, in the unit of the data.
    pub adev: Vec<f64>,
    /// Confidence of the intervals (two-sided), e.g. 0.683.
    #[serde(default)]
    pub confidence: f64,
    /// Noise type α per τ (`S_y ∝ f^α`; [`crate::allan::confidence::identify_noise`]).
    #[serde(default)]
    pub noise_alpha: Vec<Option<i32>>,
    /// How each τ's noise type was chosen: `lag1`, `slope` or `carried`
    /// ([`crate::allan::confidence::NoiseIdMethod`]); in the CSV, the `axis` column of the
    /// `noise_alpha` rows.
    #[serde(default)]
    pub noise_alpha_method: Vec<Option<crate::allan::confidence::NoiseIdMethod>>,
    /// Equivalent degrees of freedom per τ (Greenhall).
    #[serde(default)]
    pub edf: Vec<Option<f64>>,
    /// Lower bound of the confidence interval per τ.
    #[serde(default)]
    pub adev_lo: Vec<Option<f64>>,
    /// Upper bound of the confidence interval per τ.
    #[serde(default)]
    pub adev_hi: Vec<Option<f64>>,
    /// What was computed from.
    pub inputs: AdevInputs,
}

/// Inputs echoed by [`AdevReport`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AdevInputs {
    /// Data file.
    pub file: String,
    /// Column, when one was named.
    pub column: Option<String>,
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
    /// Number of samples.
    pub samples: usize,
}

impl Report for AdevReport {
    fn table(&self) -> String {
        let mut s = format!(
            "gfins adev: {}{} ({} samples at {} Hz), overlapping Allan deviation\n",
            self.inputs.file,
            self.inputs
                .column
                .as_ref()
                .map_or(String::new(), |c| format!(" column {c}")),
            self.inputs.samples,
            self.inputs.sample_rate_hz
        );
        s += &format!(
            "   tau (s)        adev   {:.1} % interval          edf   noise alpha (method)\n",
            100.0 * self.confidence
        );
        let opt = |v: &Vec<Option<f64>>, i: usize| v.get(i).copied().flatten();
        for (i, (t, d)) in self.tau_s.iter().zip(&self.adev).enumerate() {
            let ci = match (opt(&self.adev_lo, i), opt(&self.adev_hi, i)) {
                (Some(lo), Some(hi)) => format!("{}..{}", sci(lo), sci(hi)),
                _ => "-".into(),
            };
            let alpha = self.noise_alpha.get(i).copied().flatten();
            let method = self.noise_alpha_method.get(i).copied().flatten();
            let id = match (alpha, method) {
                (Some(a), Some(m)) => format!("{a} ({})", m.name()),
                (Some(a), None) => a.to_string(),
                _ => "-".into(),
            };
            s += &format!(
                "{} {} {ci:>21} {:>12}   {id}\n",
                tau_cell(*t),
                sci(*d),
                opt(&self.edf, i).map_or("-".into(), |e| format!("{e:.1}")),
            );
        }
        s
    }

    fn fields(&self) -> Vec<Field<'_>> {
        vec![Field::one("adev", "", "tau_s", &self.tau_s, &self.adev)]
    }

    /// The deviation, then per τ where they exist the interval, its EDF and the noise type.
    fn each_row<'s>(
        &'s self,
        f: &mut dyn FnMut(Row<'s>) -> crate::Result<()>,
    ) -> crate::Result<()> {
        for field in self.fields() {
            field.each_row(f)?;
        }
        let series: [(&'static str, &'static str, Vec<Option<f64>>); 3] = [
            ("adev_lo", "", self.adev_lo.clone()),
            ("adev_hi", "", self.adev_hi.clone()),
            ("edf", "", self.edf.clone()),
        ];
        for (quantity, unit, values) in series {
            optional_rows(quantity, unit, "tau_s", &self.tau_s, &values, f)?;
        }
        // The noise type's rows carry how it was chosen in the `axis` column.
        for (i, (x, a)) in self.tau_s.iter().zip(&self.noise_alpha).enumerate() {
            if let Some(a) = a {
                f(Row {
                    quantity: "noise_alpha",
                    axis: self
                        .noise_alpha_method
                        .get(i)
                        .copied()
                        .flatten()
                        .map_or("", |m| m.name()),
                    x_name: "tau_s",
                    x: *x,
                    value: f64::from(*a),
                    unit: "",
                })?;
            }
        }
        Ok(())
    }
}

/// The long-form rows of a series known only at some points (`None` elsewhere: no row).
fn optional_rows<'s>(
    quantity: &'static str,
    unit: &'static str,
    x_name: &'static str,
    x: &[f64],
    values: &[Option<f64>],
    f: &mut dyn FnMut(Row<'s>) -> crate::Result<()>,
) -> crate::Result<()> {
    for (x, v) in x.iter().zip(values) {
        if let Some(value) = *v {
            f(Row {
                quantity,
                axis: "",
                x_name,
                x: *x,
                value,
                unit,
            })?;
        }
    }
    Ok(())
}

fn opt_s(v: Option<f64>) -> String {
    v.map_or("not reached".into(), |t| format!("{t:.4} s"))
}

impl Report for crate::simulate::SimulationReport {
    fn table(&self) -> String {
        let i = &self.inputs;
        let mut s = format!(
            "gfins simulate: {} ({} runs, seed {})\narray: {}; record: {} s at {} Hz; motion: {}\n\
             integration: {}; Welch: Hann, segment {} samples\n\n",
            i.model.name(),
            self.runs,
            self.seed,
            i.array.name(),
            i.settings.record.duration_s(),
            i.settings.record.sample_rate_hz(),
            i.settings
                .motion
                .as_ref()
                .map_or("at rest".to_string(), |m| m.name.clone()),
            i.integration,
            i.segment_len
        );
        if self.diverged_runs > 0 {
            s += &format!(
                "diverged: {} of {} realizations (statistics over the other {})\n",
                self.diverged_runs,
                self.runs,
                self.runs - self.diverged_runs
            );
        }
        for w in &self.warnings {
            s += &format!("warning: {w}\n");
        }
        if self.diverged_runs > 0 || !self.warnings.is_empty() {
            s += "\n";
        }
        s += &adev_table(
            &self.tau_s,
            &self.linear_acceleration_adev,
            &self.angular_velocity_adev,
        );
        s += "\n95 % bounds:";
        for (a, name) in AXES.iter().enumerate() {
            s += &format!(
                "\n  {name}: |position error| reaches 1 m at {}, |orientation error| reaches 2π rad at {}",
                opt_s(crossing_time_s(&self.time_s, self.position_error_p95_m.get(a), 1.0)),
                opt_s(crossing_time_s(
                    &self.time_s,
                    self.orientation_error_p95_rad.get(a),
                    2.0 * std::f64::consts::PI
                ))
            );
        }
        s += "\n\nposition error distribution (x axis), Kolmogorov-Smirnov distance to fits:\n";
        for h in &self.histograms {
            let p = &h.position_error_m.x;
            s += &format!(
                "  t = {:>10.4} s: Gaussian {:.3}, Cauchy {:.3} -> {}\n",
                h.time_s, p.gaussian_ks, p.cauchy_ks, p.better_fit
            );
        }
        s
    }

    fn check_finite(&self) -> crate::Result<()> {
        for f in self.fields() {
            f.check_finite()?;
        }
        for h in &self.histograms {
            for (name, axes) in [
                ("position_error_m", &h.position_error_m),
                ("orientation_error_rad", &h.orientation_error_rad),
            ] {
                for (axis, fit) in [("x", &axes.x), ("y", &axes.y), ("z", &axes.z)] {
                    let values = [
                        fit.gaussian_mean,
                        fit.gaussian_sigma,
                        fit.cauchy_location,
                        fit.cauchy_scale,
                        fit.gaussian_ks,
                        fit.cauchy_ks,
                    ];
                    if let Some(v) = values
                        .into_iter()
                        .chain(fit.edges.iter().copied())
                        .chain(fit.density.iter().copied())
                        .find(|v| !v.is_finite())
                    {
                        return Err(crate::Error::NonFinite {
                            quantity: format!("histogram of {name} ({axis})"),
                            at: format!("time_s = {}", h.time_s),
                            value: v,
                        });
                    }
                }
            }
        }
        Ok(())
    }

    fn fields(&self) -> Vec<Field<'_>> {
        let f = &self.frequency_hz[..];
        let tau = &self.tau_s[..];
        let t = &self.time_s[..];
        vec![
            Field::per_axis(
                "linear_acceleration_asd",
                "m/s^2/sqrt(Hz)",
                "frequency_hz",
                f,
                &self.linear_acceleration_asd,
            ),
            Field::per_axis(
                "angular_acceleration_asd",
                "rad/s^2/sqrt(Hz)",
                "frequency_hz",
                f,
                &self.angular_acceleration_asd,
            ),
            Field::per_axis(
                "linear_acceleration_adev",
                "m/s^2",
                "tau_s",
                tau,
                &self.linear_acceleration_adev,
            ),
            Field::per_axis(
                "angular_velocity_adev",
                "rad/s",
                "tau_s",
                tau,
                &self.angular_velocity_adev,
            ),
            Field::per_axis(
                "position_error_p50_m",
                "m",
                "time_s",
                t,
                &self.position_error_p50_m,
            ),
            Field::per_axis(
                "position_error_p95_m",
                "m",
                "time_s",
                t,
                &self.position_error_p95_m,
            ),
            Field::per_axis(
                "orientation_error_p50_rad",
                "rad",
                "time_s",
                t,
                &self.orientation_error_p50_rad,
            ),
            Field::per_axis(
                "orientation_error_p95_rad",
                "rad",
                "time_s",
                t,
                &self.orientation_error_p95_rad,
            ),
            Field::per_axis(
                "velocity_error_p50_m_s",
                "m/s",
                "time_s",
                t,
                &self.velocity_error_p50_m_s,
            ),
            Field::per_axis(
                "velocity_error_p95_m_s",
                "m/s",
                "time_s",
                t,
                &self.velocity_error_p95_m_s,
            ),
        ]
    }
}

impl Report for crate::check::CheckReport {
    fn table(&self) -> String {
        let mut s = format!(
            "gfins check: simulated / predicted ({} runs, seed {}): {}\n",
            self.runs,
            self.seed,
            if !self.in_domain {
                "OUTSIDE THE ANALYSIS' DOMAIN"
            } else if self.pass {
                "PASS"
            } else {
                "FAIL"
            }
        );
        for w in &self.warnings {
            s += &format!("warning: {w}\n");
        }
        s += "quantity                   axis  band (Hz), tau or time (s)  simulated   predicted   ratio ± sigma     tol   \n";
        for c in &self.comparisons {
            let range = if c.quantity.is_psd() {
                format!("{:.3e}..{:.3e}", c.lo, c.hi)
            } else {
                format!("{}", c.lo)
            };
            let ratio = if c.cancelled {
                // Both sides are round-off of an output the design cancels.
                format!("{:<13}", "cancels")
            } else {
                format!("{:.3} ± {:.3}", c.ratio, c.ratio_sigma)
            };
            s += &format!(
                "{:<26} {:<4}  {:<26} {} {}  {ratio}  {:.2}  {}\n",
                c.quantity,
                c.axis,
                range,
                sci(c.simulated),
                sci(c.predicted),
                c.tolerance,
                if c.beyond_domain {
                    "beyond domain"
                } else if c.pass {
                    "ok"
                } else {
                    "FAIL"
                }
            );
        }
        s
    }

    fn check_finite(&self) -> crate::Result<()> {
        for c in &self.comparisons {
            for (v, what) in [
                (c.simulated, "simulated"),
                (c.predicted, "predicted"),
                (c.ratio, "ratio"),
                (c.ratio_sigma, "ratio_sigma"),
            ] {
                if !v.is_finite() {
                    return Err(crate::Error::NonFinite {
                        quantity: format!("{} ({}) {what}", c.quantity, c.axis),
                        at: format!("{}", c.lo),
                        value: v,
                    });
                }
            }
        }
        self.budget.check_finite()?;
        self.simulation.check_finite()
    }

    /// A check has no series of its own: its CSV is one row per comparison (the ratio).
    fn fields(&self) -> Vec<Field<'_>> {
        Vec::new()
    }

    fn each_row<'s>(
        &'s self,
        f: &mut dyn FnMut(Row<'s>) -> crate::Result<()>,
    ) -> crate::Result<()> {
        for c in &self.comparisons {
            f(Row {
                quantity: c.quantity.as_str(),
                axis: c.axis.as_str(),
                x_name: if c.quantity.is_psd() {
                    "band_lo_hz"
                } else if c.quantity.is_bound() {
                    "time_s"
                } else {
                    "tau_s"
                },
                x: c.lo,
                value: c.ratio,
                unit: "ratio",
            })?;
        }
        Ok(())
    }
}

/// The result of `gfins psd`: Welch PSD of a measured series.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PsdReport {
    /// Frequencies, Hz.
    pub frequency_hz: Vec<f64>,
    /// One-sided PSD, unit²/Hz.
    pub psd: Vec<f64>,
    /// ASD, unit/√Hz.
    pub asd: Vec<f64>,
    /// Segment length, samples.
    pub segment_len: usize,
    /// What was computed from.
    pub inputs: AdevInputs,
}

impl Report for PsdReport {
    fn table(&self) -> String {
        let mut s = format!(
            "gfins psd: {} ({} samples at {} Hz), Welch, Hann window, segment {} samples, 50 % overlap\n",
            self.inputs.file, self.inputs.samples, self.inputs.sample_rate_hz, self.segment_len
        );
        s += "  frequency (Hz)        asd\n";
        // A readable excerpt: ~30 log-spaced bins.
        let n = self.frequency_hz.len();
        let mut last = usize::MAX;
        for j in 0..=30 {
            let i = ((n - 1) as f64).powf(j as f64 / 30.0).round() as usize;
            if i == last || i == 0 {
                continue;
            }
            last = i;
            s += &format!("{:>16.6e} {}\n", self.frequency_hz[i], sci(self.asd[i]));
        }
        s
    }

    fn fields(&self) -> Vec<Field<'_>> {
        let f = &self.frequency_hz[..];
        vec![
            Field::one("psd", "unit^2/Hz", "frequency_hz", f, &self.psd),
            Field::one("asd", "unit/sqrt(Hz)", "frequency_hz", f, &self.asd),
        ]
    }
}

impl Report for crate::tolerance::ToleranceReport {
    fn table(&self) -> String {
        let i = &self.inputs;
        let t = &self.tolerances;
        let mut s = format!(
            "gfins tolerance: {} ({}), {} s at {} Hz, {}; {} draws, seed {}\n\
             tolerances: misalignment {} rad, misplacement {} m, scale factor {} ppm \
             (standard deviations per sensor)\n",
            i.array.name(),
            i.array.estimator_kind().as_str(),
            i.duration_s,
            i.sample_rate_hz,
            match i.gravity_m_s2 {
                Some(g) if i.schuler => format!("gravity {g} m/s², Schuler loop"),
                Some(g) => format!("gravity {g} m/s², flat Earth"),
                None => "no gravity".into(),
            },
            self.draws,
            self.seed,
            t.misalignment_rad,
            t.misplacement_m,
            t.scale_factor_ppm
        );
        s += "equivalent constant biases (first order, rms over draws)  x          y          z\n";
        let row = |name: &str, a: &Axes<f64>| {
            format!("  {name:<52} {} {} {}\n", sci(a.x), sci(a.y), sci(a.z))
        };
        s += &row(
            "all, linear acceleration (m/s²)",
            &self.linear_acceleration_bias_m_s2.rms,
        );
        s += &row(
            "all, angular acceleration (rad/s²)",
            &self.angular_acceleration_bias_rad_s2.rms,
        );
        for k in &self.kinds {
            s += &row(
                &format!("{} {} {}, linear acceleration", k.kind, k.sigma, k.unit),
                &k.linear_acceleration_bias_m_s2.rms,
            );
            s += &row(
                &format!("{} {} {}, angular acceleration", k.kind, k.sigma, k.unit),
                &k.angular_acceleration_bias_rad_s2.rms,
            );
        }
        s += "time (s)   95 % |position x|: first order  exact      noise      tolerance factor at which they are equal\n";
        let n = self.time_s.len();
        let mut last = usize::MAX;
        for j in 0..=12 {
            let idx = ((n - 1) as f64 * j as f64 / 12.0).round() as usize;
            let idx = ((n - 1) as f64)
                .powf(idx as f64 / (n - 1).max(1) as f64)
                .round() as usize;
            let idx = idx.min(n - 1);
            if idx == last {
                continue;
            }
            last = idx;
            s += &format!(
                "{:>10.4} {:>29} {} {} {}\n",
                self.time_s[idx],
                sci(self.position_error_m.p95.x[idx]),
                sci(self.position_error_exact_p95_m.x[idx]),
                sci(self.noise_position_error_p95_m.x[idx]),
                self.equal_noise_scale_position_p95[idx].map_or("-".into(), sci)
            );
        }
        s += &format!(
            "second order (exact vs first order > {:.0} %) from: x {}, y {}, z {}\n",
            100.0 * crate::tolerance::SECOND_ORDER_THRESHOLD,
            opt_s(self.second_order_from_s.x),
            opt_s(self.second_order_from_s.y),
            opt_s(self.second_order_from_s.z)
        );
        s += "tolerance at which the rms bias equals the noise's Allan deviation (worst axis):\n";
        s += "   tau (s)";
        for k in &self.kinds {
            s += &format!(
                " {:>20} {:>20}",
                format!("{} lin ({})", k.kind, k.unit),
                format!("{} ang ({})", k.kind, k.unit)
            );
        }
        s += "\n";
        for (j, tau) in self.tau_s.iter().enumerate() {
            s += &tau_cell(*tau);
            for k in &self.kinds {
                let f = |v: Option<f64>| v.map_or("-".into(), sci);
                s += &format!(
                    " {:>20} {:>20}",
                    f(k.equal_noise_linear_acceleration_adev[j]),
                    f(k.equal_noise_angular_acceleration_adev[j])
                );
            }
            s += "\n";
        }
        s
    }

    fn fields(&self) -> Vec<Field<'_>> {
        let t = &self.time_s[..];
        vec![
            Field::per_axis(
                "position_error_rms",
                "m",
                "time_s",
                t,
                &self.position_error_m.rms,
            ),
            Field::per_axis(
                "position_error_p95",
                "m",
                "time_s",
                t,
                &self.position_error_m.p95,
            ),
            Field::per_axis(
                "position_error_exact_p95",
                "m",
                "time_s",
                t,
                &self.position_error_exact_p95_m,
            ),
            Field::per_axis(
                "noise_position_error_p95",
                "m",
                "time_s",
                t,
                &self.noise_position_error_p95_m,
            ),
            Field::per_axis(
                "orientation_error_p95",
                "rad",
                "time_s",
                t,
                &self.orientation_error_rad.p95,
            ),
            Field::per_axis(
                "orientation_error_exact_p95",
                "rad",
                "time_s",
                t,
                &self.orientation_error_exact_p95_rad,
            ),
            Field::per_axis(
                "noise_orientation_error_p95",
                "rad",
                "time_s",
                t,
                &self.noise_orientation_error_p95_rad,
            ),
        ]
    }

    fn check_finite(&self) -> crate::Result<()> {
        for f in self.fields() {
            f.check_finite()?;
        }
        let bad = |what: &str, v: f64| -> crate::Result<()> {
            if v.is_finite() {
                Ok(())
            } else {
                Err(crate::Error::NonFinite {
                    quantity: what.to_string(),
                    at: "tolerance".into(),
                    value: v,
                })
            }
        };
        let spreads = std::iter::once((
            "linear_acceleration_bias_m_s2",
            &self.linear_acceleration_bias_m_s2,
        ))
        .chain(std::iter::once((
            "angular_acceleration_bias_rad_s2",
            &self.angular_acceleration_bias_rad_s2,
        )))
        .chain(self.kinds.iter().flat_map(|k| {
            [
                (
                    "linear_acceleration_bias_m_s2",
                    &k.linear_acceleration_bias_m_s2,
                ),
                (
                    "angular_acceleration_bias_rad_s2",
                    &k.angular_acceleration_bias_rad_s2,
                ),
            ]
        }));
        for (what, sp) in spreads {
            for a in 0..3 {
                bad(what, *sp.rms.get(a))?;
                bad(what, *sp.p95.get(a))?;
            }
        }
        let options = self
            .equal_noise_scale_position_p95
            .iter()
            .chain(self.kinds.iter().flat_map(|k| {
                k.equal_noise_linear_acceleration_adev
                    .iter()
                    .chain(&k.equal_noise_angular_acceleration_adev)
                    .chain(&k.equal_noise_position_p95)
            }));
        for v in options.flatten() {
            bad("equal_noise", *v)?;
        }
        Ok(())
    }
}

/// The result of `gfins fit`: IEEE 952 coefficients fitted to an Allan deviation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitReport {
    /// The fit: coefficients with 1σ uncertainties, the fitted and measured deviations and
    /// the residuals.
    #[serde(flatten)]
    pub fit: crate::allan::fit::Ieee952Fit,
    /// How the coefficients map to this crate's one-sided PSDs.
    pub convention: String,
    /// The model file written (`--output`), if any.
    pub model_file: Option<String>,
    /// What was fitted.
    pub inputs: FitInputs,
}

/// Inputs echoed by [`FitReport`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitInputs {
    /// Data file (a rate series, or an Allan-deviation table with `--from-adev`).
    pub file: String,
    /// Column, when one was named.
    pub column: Option<String>,
    /// Sample rate of the series, Hz (absent for an Allan-deviation table without one).
    pub sample_rate_hz: Option<f64>,
    /// Samples of the series (absent for an Allan-deviation table).
    pub samples: Option<usize>,
    /// Whether the input was an Allan-deviation table.
    pub from_adev: bool,
}

/// The convention line of [`FitReport::convention`].
pub const FIT_CONVENTION: &str = "sigma^2(tau) = 3Q^2/tau^2 + N^2/tau + (2 ln2/pi) B^2 + K^2 tau/3 + R^2 tau^2/2 (IEEE 952); one-sided PSDs G(f): white 2N^2, flicker B^2/(pi f), random walk K^2/(2 pi^2 f^2) (IEEE 952's two-sided forms are half)";

impl Report for FitReport {
    fn table(&self) -> String {
        let f = &self.fit;
        let mut s = format!(
            "gfins fit: {}{}, IEEE 952 coefficients ({} weights, {} uncertainties{})\n",
            self.inputs.file,
            self.inputs
                .column
                .as_ref()
                .map_or(String::new(), |c| format!(" column {c}")),
            f.weighting,
            f.uncertainty,
            if f.bootstrap_replicas > 0 {
                format!(
                    ": {} replicas, seed {}",
                    f.bootstrap_replicas,
                    f.bootstrap_seed.unwrap_or(0)
                )
            } else {
                String::new()
            }
        );
        s += "term             coefficient        1 sigma   unit\n";
        for c in &f.coefficients {
            s += &format!(
                "{:<13} {}  {}  {}   {}{}\n",
                c.term.name(),
                c.symbol,
                sci(c.value),
                sci(c.sigma),
                c.unit,
                if c.resolved {
                    ""
                } else {
                    "  (not resolved: upper limit)"
                }
            );
        }
        s += &format!("chi2 = {:.3} for {} degrees of freedom\n", f.chi2, f.dof);
        s += "   tau (s)        adev         fit   residual\n";
        for i in 0..f.tau_s.len() {
            s += &format!(
                "{} {} {} {:>+9.3}\n",
                tau_cell(f.tau_s[i]),
                sci(f.adev[i]),
                sci(f.adev_fit[i]),
                f.residual[i]
            );
        }
        s += &format!("convention: {}\n", self.convention);
        if let Some(m) = &self.model_file {
            s += &format!("wrote the model {m}\n");
        }
        s
    }

    fn fields(&self) -> Vec<Field<'_>> {
        vec![
            Field::one("adev", "", "tau_s", &self.fit.tau_s, &self.fit.adev),
            Field::one("adev_fit", "", "tau_s", &self.fit.tau_s, &self.fit.adev_fit),
            Field::one(
                "residual",
                "1",
                "tau_s",
                &self.fit.tau_s,
                &self.fit.residual,
            ),
        ]
    }

    /// The series, then one row per coefficient and one per uncertainty (x = 0).
    fn each_row<'s>(
        &'s self,
        f: &mut dyn FnMut(Row<'s>) -> crate::Result<()>,
    ) -> crate::Result<()> {
        for field in self.fields() {
            field.each_row(f)?;
        }
        for c in &self.fit.coefficients {
            for (axis, value) in [("value", c.value), ("sigma", c.sigma)] {
                f(Row {
                    quantity: c.symbol.as_str(),
                    axis,
                    x_name: "coefficient",
                    x: 0.0,
                    value,
                    unit: c.unit.as_str(),
                })?;
            }
        }
        Ok(())
    }

    fn check_finite(&self) -> crate::Result<()> {
        for field in self.fields() {
            field.check_finite()?;
        }
        for c in &self.fit.coefficients {
            for v in [c.value, c.sigma] {
                if !v.is_finite() {
                    return Err(crate::Error::NonFinite {
                        quantity: c.symbol.clone(),
                        at: "coefficient".into(),
                        value: v,
                    });
                }
            }
        }
        Ok(())
    }
}

/// The result of `gfins psd --log-frequency`: an LPSD estimate ([`crate::psd::lpsd`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LpsdReport {
    /// The estimate (frequencies, PSD, its per-segment standard deviation, resolution,
    /// segment lengths, averages, ENBW, overlap).
    #[serde(flatten)]
    pub lpsd: crate::psd::lpsd::Lpsd,
    /// ASD, unit/√Hz.
    pub asd: Vec<f64>,
    /// The settings.
    pub settings: crate::psd::lpsd::LpsdSettings,
    /// What was computed from.
    pub inputs: AdevInputs,
}

impl Report for LpsdReport {
    fn table(&self) -> String {
        let l = &self.lpsd;
        let mut s = format!(
            "gfins psd: {} ({} samples at {} Hz), LPSD (Troebs & Heinzel 2006), {} window, \
             {:.1} % overlap, {} frequencies\n",
            self.inputs.file,
            self.inputs.samples,
            self.inputs.sample_rate_hz,
            match self.settings.window {
                crate::psd::lpsd::LpsdWindow::Hann => "Hann".to_string(),
                crate::psd::lpsd::LpsdWindow::Kaiser { psll_db } =>
                    format!("Kaiser ({psll_db} dB side lobes)"),
            },
            100.0 * l.overlap,
            l.frequency_hz.len()
        );
        s += "  frequency (Hz)        asd     psd_std   averages\n";
        let n = l.frequency_hz.len();
        let step = (n / 30).max(1);
        for i in (0..n).step_by(step) {
            s += &format!(
                "{:>16.6e} {}  {}  {:>9}\n",
                l.frequency_hz[i],
                sci(self.asd[i]),
                l.psd_std[i].map_or_else(|| format!("{:>10}", "-"), sci),
                l.averages[i]
            );
        }
        s
    }

    fn fields(&self) -> Vec<Field<'_>> {
        let f = &self.lpsd.frequency_hz[..];
        vec![
            Field::one("psd", "unit^2/Hz", "frequency_hz", f, &self.lpsd.psd),
            Field::one("asd", "unit/sqrt(Hz)", "frequency_hz", f, &self.asd),
            Field::one(
                "resolution_hz",
                "Hz",
                "frequency_hz",
                f,
                &self.lpsd.resolution_hz,
            ),
            Field::one("enbw_hz", "Hz", "frequency_hz", f, &self.lpsd.enbw_hz),
        ]
    }

    /// The fields' rows, then `psd_std` where it is known (two or more averages).
    fn each_row<'s>(
        &'s self,
        f: &mut dyn FnMut(Row<'s>) -> crate::Result<()>,
    ) -> crate::Result<()> {
        for field in self.fields() {
            field.each_row(f)?;
        }
        optional_rows(
            "psd_std",
            "unit^2/Hz",
            "frequency_hz",
            &self.lpsd.frequency_hz,
            &self.lpsd.psd_std,
            f,
        )
    }
}

#[cfg(test)]
mod tests {
    /// A τ is written as it is when it fits the column, else to 6 significant digits (very
    /// small or large ones in exponent form), always 10 characters wide.
    #[test]
    fn tau_cells_fit_their_column() {
        for (t, want) in [
            (1.0, "1"),
            (0.5, "0.5"),
            (1e6, "1000000"),
            (1.1497569953977358, "1.14976"),
            (24.770763559917114, "24.7708"),
            (0.30000000000000004, "0.3"),
            (123456.789, "123456.789"),
            (1234567.891, "1234570"),
            (1.234567e-7, "1.2346e-7"),
        ] {
            let cell = super::tau_cell(t);
            assert_eq!(cell.len(), 10, "{t}: `{cell}`");
            assert_eq!(cell.trim(), want, "{t}");
        }
    }
}
