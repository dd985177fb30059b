//! The noise budget at one averaging time and one time: per output and axis, the total and
//! each contributor's value and share, largest first (`gfins predict --budget-at-tau S
//! --budget-at-time S`).
//!
//! At τ the outputs are the three Allan deviations. A contributor's value is the deviation
//! it would have alone, `√σ²_c(τ)` (signed, `−√|σ²_c|`, for a leakage cross term, whose
//! variance can be negative), and its share `σ²_c(τ)/σ²(τ)`: the shares add up to 1. At a
//! time the outputs are the 95 % position and orientation bounds; a contributor's value is
//! its bound alone and its share `(b_c/b)²`, the share of the variance for Gaussian parts
//! (the leakage's and the tilt path's bounds are not Gaussian or not apart from the others:
//! their shares need not add up to 1). The bounds are read between the output times by
//! log-log interpolation.

use serde::Serialize;

use crate::error::{Error, Result};
use crate::output::export::{Field, Report};
use crate::propagation::{Axes, Contribution, NoiseBudget};

/// One line of a [`BudgetAt`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BudgetLine {
    /// `linear_acceleration_adev`, `angular_velocity_adev`, `angular_acceleration_adev`,
    /// `position_error_p95_m`, `orientation_error_p95_rad`.
    pub output: &'static str,
    /// `x`, `y`, `z`.
    pub axis: &'static str,
    /// `total`, or the contributor's name ([`Contribution::name`]).
    pub contributor: String,
    /// `total`, or the contributor's kind ([`crate::propagation::ContributionKind::name`]).
    pub kind: &'static str,
    /// `tau_s` or `time_s`.
    pub at_name: &'static str,
    /// The averaging time or the time, s.
    pub at: f64,
    /// The value (module docs).
    pub value: f64,
    /// Its unit.
    pub unit: &'static str,
    /// Its share of the total (module docs).
    pub share: f64,
}

/// The budget at one τ and one time ([`NoiseBudget::budget_at`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BudgetAt {
    /// The averaging time, s.
    pub tau_s: Option<f64>,
    /// The time, s.
    pub time_s: Option<f64>,
    /// The lines, per output and axis: the total first, then the contributors by decreasing
    /// |value|.
    pub lines: Vec<BudgetLine>,
}

const AXES: [&str; 3] = ["x", "y", "z"];

/// `v` at `t` by log-log interpolation between the abscissae `x` (linear where a value is not
/// positive; the end values outside).
fn at_time(x: &[f64], v: &[f64], t: f64) -> f64 {
    let j = x.partition_point(|&u| u < t);
    if j == 0 {
        return v[0];
    }
    if j >= x.len() {
        return v[x.len() - 1];
    }
    let (x0, x1, v0, v1) = (x[j - 1], x[j], v[j - 1], v[j]);
    if x1 <= x0 {
        return v1;
    }
    if v0 > 0.0 && v1 > 0.0 && x0 > 0.0 {
        let w = (t / x0).ln() / (x1 / x0).ln();
        (v0.ln() + w * (v1 / v0).ln()).exp()
    } else {
        v0 + (v1 - v0) * (t - x0) / (x1 - x0)
    }
}

impl NoiseBudget {
    /// The budget at the averaging time `tau_s` (one of the budget's `tau_s`) and at the time
    /// `time_s` (within the output times), either optional (module docs).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `budget_at_tau_s` when the budget has no such τ
    /// (to 1e-9 relative), `budget_at_time_s` when the time is outside the output times.
    pub fn budget_at(&self, tau_s: Option<f64>, time_s: Option<f64>) -> Result<BudgetAt> {
        let mut lines = Vec::new();
        if let Some(tau) = tau_s {
            let i = self
                .tau_s
                .iter()
                .position(|&t| (t - tau).abs() <= 1e-9 * tau.abs())
                .ok_or_else(|| {
                    Error::invalid(
                        "budget_at_tau_s",
                        format!(
                            "{tau} s is not among the budget's averaging times (`tau_s`: {:?})",
                            self.tau_s
                        ),
                    )
                })?;
            type Get = fn(&Contribution) -> &Option<Axes<Vec<f64>>>;
            let outputs: [(&'static str, &'static str, &Axes<Vec<f64>>, Get); 3] = [
                (
                    "linear_acceleration_adev",
                    "m/s^2",
                    &self.linear_acceleration_adev,
                    |c| &c.linear_acceleration_avar,
                ),
                (
                    "angular_velocity_adev",
                    "rad/s",
                    &self.angular_velocity_adev,
                    |c| &c.angular_velocity_avar,
                ),
                (
                    "angular_acceleration_adev",
                    "rad/s^2",
                    &self.angular_acceleration_adev,
                    |c| &c.angular_acceleration_avar,
                ),
            ];
            for (output, unit, total, get) in outputs {
                for (a, axis) in AXES.iter().enumerate() {
                    let t = total.get(a)[i];
                    let t2 = t * t;
                    let parts = self.contributions.iter().filter_map(|c| {
                        let v = get(c).as_ref()?.get(a)[i];
                        Some((
                            c,
                            v.signum() * v.abs().sqrt(),
                            if t2 > 0.0 { v / t2 } else { 0.0 },
                        ))
                    });
                    push(&mut lines, output, axis, "tau_s", tau, unit, t, parts);
                }
            }
        }
        if let Some(time) = time_s {
            let (lo, hi) = (
                self.time_s.first().copied().unwrap_or(0.0),
                self.time_s.last().copied().unwrap_or(0.0),
            );
            if !(time >= lo && time <= hi) {
                return Err(Error::invalid(
                    "budget_at_time_s",
                    format!("{time} s is outside the output times, {lo} s to {hi} s"),
                ));
            }
            type Get = fn(&Contribution) -> &Option<Axes<Vec<f64>>>;
            let outputs: [(&'static str, &'static str, &Axes<Vec<f64>>, Get); 2] = [
                (
                    "position_error_p95_m",
                    "m",
                    &self.position_error_p95_m,
                    |c| &c.position_error_p95_m,
                ),
                (
                    "orientation_error_p95_rad",
                    "rad",
                    &self.orientation_error_p95_rad,
                    |c| &c.orientation_error_p95_rad,
                ),
            ];
            let x = &self.time_s;
            for (output, unit, total, get) in outputs {
                for (a, axis) in AXES.iter().enumerate() {
                    let t = at_time(x, total.get(a), time);
                    let parts = self.contributions.iter().filter_map(|c| {
                        let v = at_time(x, get(c).as_ref()?.get(a), time);
                        Some((c, v, if t > 0.0 { (v / t).powi(2) } else { 0.0 }))
                    });
                    push(&mut lines, output, axis, "time_s", time, unit, t, parts);
                }
            }
        }
        Ok(BudgetAt {
            tau_s,
            time_s,
            lines,
        })
    }
}

/// The total's line and its contributors', by decreasing |value|.
#[allow(clippy::too_many_arguments)]
fn push<'c>(
    lines: &mut Vec<BudgetLine>,
    output: &'static str,
    axis: &'static str,
    at_name: &'static str,
    at: f64,
    unit: &'static str,
    total: f64,
    parts: impl Iterator<Item = (&'c Contribution, f64, f64)>,
) {
    lines.push(BudgetLine {
        output,
        axis,
        contributor: "total".into(),
        kind: "total",
        at_name,
        at,
        value: total,
        unit,
        share: 1.0,
    });
    let mut parts: Vec<_> = parts.collect();
    parts.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
    // A contributor with no path to this output (the leakage of an output without a
    // quadratic term) is left out.
    for (c, value, share) in parts.into_iter().filter(|p| p.1 != 0.0) {
        lines.push(BudgetLine {
            output,
            axis,
            contributor: c.name.clone(),
            kind: c.kind.name(),
            at_name,
            at,
            value,
            unit,
            share,
        });
    }
}

impl Report for BudgetAt {
    fn table(&self) -> String {
        let mut s = String::new();
        let mut last = ("", "");
        for l in &self.lines {
            if (l.output, l.axis) != last {
                last = (l.output, l.axis);
                s += &format!(
                    "\n{} {} at {} = {} s ({}):\n",
                    l.output, l.axis, l.at_name, l.at, l.unit
                );
            }
            let what = if l.kind == "total" {
                "total".to_string()
            } else {
                format!("{:<18} {}", l.kind, l.contributor)
            };
            s += &format!("  {:>11.4e}  {:>6.1} %  {what}\n", l.value, 100.0 * l.share);
        }
        let mut head = String::from(
            "noise budget by contributor: value alone and share of the total (at τ: of the \
             Allan variance, the shares add up to 100 %; at a time: (bound / total bound)², \
             the variance share of a Gaussian part)\n",
        );
        head += &s;
        head
    }

    fn fields(&self) -> Vec<Field<'_>> {
        Vec::new()
    }

    fn check_finite(&self) -> Result<()> {
        for l in &self.lines {
            for v in [l.value, l.share, l.at] {
                if !v.is_finite() {
                    return Err(Error::NonFinite {
                        quantity: format!("{} ({}, {})", l.output, l.axis, l.contributor),
                        at: format!("{} = {}", l.at_name, l.at),
                        value: v,
                    });
                }
            }
        }
        Ok(())
    }

    fn csv(&self) -> Option<Result<String>> {
        let mut w = csv::Writer::from_writer(Vec::new());
        for l in &self.lines {
            if let Err(e) = w.serialize(l) {
                return Some(Err(Error::invalid("csv", e.to_string())));
            }
        }
        Some(
            w.into_inner()
                .map_err(|e| Error::invalid("csv", e.to_string()))
                .and_then(|b| {
                    String::from_utf8(b).map_err(|e| Error::invalid("csv", e.to_string()))
                }),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_log_interpolation_is_exact_for_a_power_law() {
        let x = [1.0, 10.0, 100.0];
        let v: Vec<f64> = x.iter().map(|t: &f64| 3.0 * t.powf(1.5)).collect();
        for t in [1.0, 2.0, 5.0, 31.6, 100.0] {
            let want = 3.0 * f64::powf(t, 1.5);
            assert!((at_time(&x, &v, t) / want - 1.0).abs() < 1e-12, "{t}");
        }
    }
}
