//! The GF-INS as a virtual IMU for the estimation stacks: Kalibr's `imu.yaml`, VINS-Fusion's
//! `acc_n, gyr_n, acc_w, gyr_w` and OpenVINS' `imu.yaml` (`gfins predict --format
//! kalibr|vins|openvins`; theory.md §15).
//!
//! All three take Kalibr's IMU noise model: per sensor, a white noise of continuous-time
//! density σ (`E[n(t)n(t')] = σ²δ(t − t')`: a one-sided PSD `2σ²`) and a bias random walk of
//! density σ_b (`ḃ = σ_b·w`). Their Allan variances are `σ²/τ` and `σ_b²τ/3`: the IEEE 952
//! coefficients N and K. gfins chooses `(N, K)` for `σ²(τ) = N²/τ + K²τ/3` against the
//! predicted Allan deviation (the largest axis) at τ ≥ 10/fs (below, the band limit lowers a
//! white deviation), by one of two rules ([`ImuFit`]):
//!
//! - **bound** (default): the smallest pair whose deviation lies on or above the predicted one
//!   at every τ of the range — the linear programme `min Σ_j r_j·x` subject to `r_j·x ≥ 1`,
//!   `x = (N², K²) ≥ 0`, `r_j = (1/(τ_jσ_j²), τ_j/(3σ_j²))`: the least total over-estimate of
//!   the variance, solved exactly at a vertex of the feasible region. A filter tuned with it is
//!   never over-confident at any τ of the range.
//! - **least-squares**: least squares on `r_j·x − 1` (non-negative coefficients): the closest
//!   pair, under the predicted deviation where the shape does not fit.
//!
//! A density is never written as 0, which Kalibr refuses: a coefficient that comes out 0 is
//! set to the value at which its term adds 1 % to the predicted variance (0.5 % to the
//! deviation) where it is largest in the range ([`FLOOR_VARIANCE_FRACTION`]). Every number is
//! written as YAML 1.1 reads a float (a decimal point, a signed exponent: PyYAML, which Kalibr
//! uses, reads `2e-6` as a string).
//!
//! | key | from |
//! |---|---|
//! | `accelerometer_noise_density` / `acc_n` | N of the linear-acceleration ADEV (largest axis), m/s²/√Hz |
//! | `accelerometer_random_walk` / `acc_w` | K of the same, m/s³/√Hz |
//! | `gyroscope_noise_density` / `gyr_n` | N of the angular-velocity ADEV, rad/s/√Hz |
//! | `gyroscope_random_walk` / `gyr_w` | K of the same, rad/s²/√Hz |
//! | `update_rate` | the record's sample rate, Hz |
//!
//! For a gyro-free array the angular rate is the integral of the angular-acceleration noise: a
//! white angular acceleration of one-sided PSD G is exactly Kalibr's gyroscope random walk with
//! `σ_b = √(G/2)`, and the gyroscope's white density is what is left (near zero when the
//! angular acceleration is white).

use crate::error::{Error, Result};
use crate::propagation::NoiseBudget;

/// The estimation stack whose file is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImuStack {
    /// Kalibr's `imu.yaml` (flat keys; read with PyYAML).
    Kalibr,
    /// VINS-Fusion's IMU block (`acc_n`, `gyr_n`, `acc_w`, `gyr_w`, `g_norm`; read with
    /// OpenCV's `FileStorage`), to merge into its configuration file.
    Vins,
    /// OpenVINS' `imu.yaml` (Kalibr's keys under `imu0`, with its identity intrinsics; read
    /// with OpenCV's `FileStorage`).
    OpenVins,
}

/// How the two coefficients of each sensor are chosen (`--kalibr-fit`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ImuFit {
    /// The smallest pair whose deviation lies on or above the predicted one at every τ.
    #[default]
    Bound,
    /// Least squares on the relative misfit of the variance.
    LeastSquares,
}

impl std::str::FromStr for ImuFit {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "bound" => Ok(ImuFit::Bound),
            "least-squares" => Ok(ImuFit::LeastSquares),
            _ => Err(format!(
                "unknown fit `{s}`: expected bound or least-squares"
            )),
        }
    }
}

impl ImuFit {
    fn as_str(self) -> &'static str {
        match self {
            ImuFit::Bound => "bound",
            ImuFit::LeastSquares => "least-squares",
        }
    }
}

/// The options of an IMU export.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImuExport {
    /// The rule that chooses (N, K).
    pub fit: ImuFit,
    /// Every density is multiplied by this factor (≥ 1), as practitioners inflate Kalibr's
    /// values for unmodelled effects.
    pub inflate: f64,
}

impl Default for ImuExport {
    fn default() -> Self {
        ImuExport {
            fit: ImuFit::Bound,
            inflate: 1.0,
        }
    }
}

impl ImuExport {
    /// Checks the options.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `inflate` when it is not a finite number ≥ 1.
    pub fn validate(&self) -> Result<()> {
        if !(self.inflate.is_finite() && self.inflate >= 1.0 && self.inflate <= 1e6) {
            return Err(Error::invalid(
                "inflate",
                format!(
                    "the inflation factor must be between 1 and 1e6, got {}: below 1 the \
                     densities would claim less noise than the prediction",
                    self.inflate
                ),
            ));
        }
        Ok(())
    }
}

/// Fraction of the predicted variance that a coefficient which came out 0 adds where its term
/// is largest: 1 % (0.5 % in deviation), so that no density is 0 and the pair stays as close.
pub const FLOOR_VARIANCE_FRACTION: f64 = 0.01;

/// One fitted sensor: `(N, K)`, the rule used, and how the pair meets the predicted deviation
/// over the range: the largest relative misfit of the deviation (least squares) or the
/// smallest and largest ratio of the pair's deviation to the predicted one (bound, the smallest
/// ratio is 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseFit {
    /// White density N (`σ = N/√τ`).
    pub n: f64,
    /// Random-walk density K (`σ = K√(τ/3)`).
    pub k: f64,
    /// Smallest ratio of the pair's deviation to the predicted one over the range.
    pub ratio_min: f64,
    /// Largest ratio.
    pub ratio_max: f64,
    /// Coefficients raised from 0 to the floor: `(N, K)`.
    pub floored: (bool, bool),
}

impl NoiseFit {
    /// Largest relative misfit of the deviation, `max |ratio − 1|`.
    pub fn misfit(&self) -> f64 {
        (self.ratio_max - 1.0).max(1.0 - self.ratio_min)
    }
}

/// Rows `[1/(τσ²), τ/(3σ²)]`: the pair's variance over the predicted one is `row · (N², K²)`.
fn rows(tau_s: &[f64], adev: &[f64]) -> Result<Vec<[f64; 2]>> {
    if tau_s.len() < 2 || tau_s.len() != adev.len() {
        return Err(Error::invalid(
            "tau_s",
            "the IMU noise fit needs at least two averaging times from 10 samples on",
        ));
    }
    if let Some(v) = adev.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
        return Err(Error::invalid(
            "adev",
            format!("the IMU noise fit needs positive, finite deviations, got {v}"),
        ));
    }
    let rows: Vec<[f64; 2]> = tau_s
        .iter()
        .zip(adev)
        .map(|(&t, &s)| [1.0 / (t * s * s), t / (3.0 * s * s)])
        .collect();
    if rows.iter().flatten().any(|v| !(v.is_finite() && *v > 0.0)) {
        return Err(Error::invalid(
            "adev",
            "the IMU noise fit's variances overflow f64 (deviations beyond ~1e±150)",
        ));
    }
    Ok(rows)
}

/// `(N, K, worst relative misfit of the deviation)` of `σ²(τ) = N²/τ + K²τ/3` fitted to
/// `adev` at `tau_s` (the IEEE 952 fit of the two terms, relative misfits of the variance of
/// equal weight, coefficients ≥ 0; a coefficient may come out 0).
///
/// # Errors
/// [`Error::InvalidParameter`] for fewer than two points or a non-positive deviation.
pub fn fit_white_and_random_walk(tau_s: &[f64], adev: &[f64]) -> Result<(f64, f64, f64)> {
    let rows = rows(tau_s, adev)?;
    let x = least_squares(tau_s, adev)?;
    let (lo, hi) = ratio_range(&rows, x);
    Ok((x[0].sqrt(), x[1].sqrt(), (hi - 1.0).max(1.0 - lo)))
}

/// `(N², K²)` closest to the predicted variance: least squares on `model/σ² − 1` with
/// coefficients ≥ 0, every τ of equal weight; the IEEE 952 fitter of the white and
/// random-walk terms with the data's weights
/// ([`crate::allan::fit::fit_ieee952_data_weights`]), so that gfins has one fitter of these
/// terms.
fn least_squares(tau_s: &[f64], adev: &[f64]) -> Result<[f64; 2]> {
    use crate::allan::fit::{fit_ieee952_data_weights, FitTerm};
    let equal = vec![1.0; tau_s.len()];
    let f = fit_ieee952_data_weights(
        tau_s,
        adev,
        Some(&equal),
        &[FitTerm::White, FitTerm::RandomWalk],
    )?;
    Ok([
        f.coefficients[0].value.powi(2),
        f.coefficients[1].value.powi(2),
    ])
}

/// The smallest `(N², K²)` whose variance is at least the predicted one at every row: the
/// linear programme `min Σ r·x`, `r·x ≥ 1`, `x ≥ 0`. For a given `x₀ = N²` the least feasible
/// `x₁(x₀) = max(0, max_j (1 − r_j0·x₀)/r_j1)` is convex and piecewise linear, so the objective
/// is too; its minimum lies at a breakpoint — an `x₀` where two rows cross (or where a row
/// reaches `x₁ = 0`), or an end. The objective is convex over the sorted breakpoints, so a
/// bisection finds it (O(n² log n) for n τ).
fn bound(rows: &[[f64; 2]]) -> [f64; 2] {
    let c0: f64 = rows.iter().map(|r| r[0]).sum();
    let c1: f64 = rows.iter().map(|r| r[1]).sum();
    let x1_of = |x0: f64| -> f64 {
        rows.iter()
            .map(|r| (1.0 - r[0] * x0) / r[1])
            .fold(0.0f64, f64::max)
    };
    let x0_max = rows.iter().map(|r| 1.0 / r[0]).fold(0.0f64, f64::max);
    // Candidate x₀: both ends, every pairwise crossing inside, every row's zero of x₁.
    let mut cands = vec![0.0, x0_max];
    for (i, a) in rows.iter().enumerate() {
        cands.push(1.0 / a[0]);
        for b in &rows[i + 1..] {
            // (1 − a0·x)/a1 = (1 − b0·x)/b1  ⇔  x = (b1 − a1)/(a0·b1 − b0·a1).
            let den = a[0] * b[1] - b[0] * a[1];
            if den != 0.0 {
                let x = (b[1] - a[1]) / den;
                if x > 0.0 && x < x0_max {
                    cands.push(x);
                }
            }
        }
    }
    cands.sort_by(f64::total_cmp);
    cands.dedup();
    // The objective is convex over the sorted candidates: bisect for the first one after
    // which it no longer falls (O(log n) evaluations of O(n) each).
    let obj = |x0: f64| c0 * x0 + c1 * x1_of(x0);
    let (mut lo, mut hi) = (0, cands.len() - 1);
    while lo < hi {
        let mid = (lo + hi) / 2;
        if obj(cands[mid + 1]) < obj(cands[mid]) {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    [cands[lo], x1_of(cands[lo])]
}

/// `(min, max)` over the rows of the pair's deviation over the predicted one.
fn ratio_range(rows: &[[f64; 2]], x: [f64; 2]) -> (f64, f64) {
    rows.iter()
        .map(|r| (r[0] * x[0] + r[1] * x[1]).sqrt())
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        })
}

/// The pair of one sensor by `fit`, with no coefficient 0 (see [`FLOOR_VARIANCE_FRACTION`]).
///
/// # Errors
/// As [`fit_white_and_random_walk`].
pub fn fit_noise(tau_s: &[f64], adev: &[f64], fit: ImuFit) -> Result<NoiseFit> {
    let rows = rows(tau_s, adev)?;
    let mut x = match fit {
        ImuFit::Bound => bound(&rows),
        ImuFit::LeastSquares => least_squares(tau_s, adev)?,
    };
    let mut floored = (false, false);
    for c in 0..2 {
        // A zero term set to add FLOOR_VARIANCE_FRACTION of σ² where its row is largest (the
        // shortest τ for N, the longest for K, when σ is monotone).
        if x[c].is_nan() || x[c] <= 0.0 {
            let largest = rows.iter().map(|r| r[c]).fold(0.0f64, f64::max);
            x[c] = FLOOR_VARIANCE_FRACTION / largest;
            if c == 0 {
                floored.0 = true;
            } else {
                floored.1 = true;
            }
        }
    }
    if fit == ImuFit::Bound {
        // The vertex is feasible up to rounding: scale onto the bound exactly.
        let (lo, _) = ratio_range(&rows, x);
        if lo < 1.0 {
            let s = 1.0 / (lo * lo);
            x = [x[0] * s, x[1] * s];
        }
    }
    let (ratio_min, ratio_max) = ratio_range(&rows, x);
    Ok(NoiseFit {
        n: x[0].sqrt(),
        k: x[1].sqrt(),
        ratio_min,
        ratio_max,
        floored,
    })
}

/// A positive finite number as YAML 1.1 (and OpenCV's `FileStorage`) reads a float: plain
/// decimals with a point for moderate magnitudes (`100.0`, `0.25`), otherwise the shortest
/// round-trip mantissa with a point and a signed exponent (`2.0e-6`, `1.0857343721346456e-5`).
pub fn yaml_float(v: f64) -> String {
    let plain = format!("{v}");
    if v == 0.0 || (v.abs() >= 1e-3 && v.abs() < 1e7 && plain.len() <= 18) {
        return if plain.contains('.') {
            plain
        } else {
            plain + ".0"
        };
    }
    let e = format!("{v:e}");
    let (mantissa, exponent) = e.split_once('e').expect("`{:e}` has an exponent");
    let mantissa = if mantissa.contains('.') {
        mantissa.to_string()
    } else {
        format!("{mantissa}.0")
    };
    let exponent = if exponent.starts_with('-') {
        exponent.to_string()
    } else {
        format!("+{exponent}")
    };
    format!("{mantissa}e{exponent}")
}

/// The largest of the three axes' deviations at the τ kept.
fn largest(a: &crate::propagation::Axes<Vec<f64>>, keep: &[usize]) -> Vec<f64> {
    keep.iter()
        .map(|&i| a.x[i].max(a.y[i]).max(a.z[i]))
        .collect()
}

/// Shortest τ used, in samples: below ~10 samples the band limit at fs/2 makes a white
/// noise's deviation fall below `N/√τ` (by 7.5 % at 2 samples, 1.5 % at 10, 0.15 % at 100).
pub const MIN_TAU_SAMPLES: f64 = 10.0;

/// The two sensors' fits of a budget, over the τ from [`MIN_TAU_SAMPLES`] on: linear
/// acceleration (accelerometer) and angular velocity (gyroscope), and that range.
///
/// # Errors
/// As [`fit_noise`] (a budget with fewer than two averaging times from 10 samples on).
pub fn fit_budget(b: &NoiseBudget, fit: ImuFit) -> Result<(NoiseFit, NoiseFit, (f64, f64))> {
    let min_tau = MIN_TAU_SAMPLES / b.inputs.sample_rate_hz * (1.0 - 1e-9);
    let keep: Vec<usize> = (0..b.tau_s.len())
        .filter(|&j| b.tau_s[j] >= min_tau)
        .collect();
    let taus: Vec<f64> = keep.iter().map(|&j| b.tau_s[j]).collect();
    if taus.len() < 2 {
        // The record's own τ (1/fs to T/4) are too short: the record is; else the τ given.
        let defaults = crate::record::Record::new(b.inputs.sample_rate_hz, b.inputs.duration_s)
            .map(|r| r.default_taus() == b.tau_s)
            .unwrap_or(false);
        let min_tau = MIN_TAU_SAMPLES / b.inputs.sample_rate_hz;
        return Err(if defaults {
            Error::invalid(
                "duration_s",
                format!(
                    "the IMU noise fit needs two averaging times of {MIN_TAU_SAMPLES} samples \
                     or more (tau >= {min_tau} s) within T/4: a record of at least {} s at \
                     {} Hz",
                    8.0 * min_tau,
                    b.inputs.sample_rate_hz
                ),
            )
        } else {
            Error::invalid(
                "tau_s",
                format!(
                    "the IMU noise fit needs two averaging times of {MIN_TAU_SAMPLES} samples \
                     or more (tau >= {min_tau} s); {} of the {} given reach it",
                    taus.len(),
                    b.tau_s.len()
                ),
            )
        });
    }
    let acc = fit_noise(&taus, &largest(&b.linear_acceleration_adev, &keep), fit)?;
    let gyr = fit_noise(&taus, &largest(&b.angular_velocity_adev, &keep), fit)?;
    let range = (
        taus.first().copied().unwrap_or(0.0),
        taus.last().copied().unwrap_or(0.0),
    );
    Ok((acc, gyr, range))
}

/// One sensor's fit, in words, for the file's comments.
fn describe(label: &str, f: &NoiseFit, fit: ImuFit) -> String {
    let how = match fit {
        ImuFit::Bound => format!(
            "on or above the prediction at every tau (ratio of deviations {:.3} to {:.3})",
            f.ratio_min, f.ratio_max
        ),
        ImuFit::LeastSquares => format!(
            "largest relative misfit of the deviation {:.1} % (ratio {:.3} to {:.3})",
            100.0 * f.misfit(),
            f.ratio_min,
            f.ratio_max
        ),
    };
    let floor = match f.floored {
        (true, true) => "; both terms came out 0 and are set to the floor",
        (true, false) => "; the white term came out 0 and adds the floor, 1 % of the variance",
        (false, true) => "; the random walk came out 0 and adds the floor, 1 % of the variance",
        (false, false) => "",
    };
    format!("# {label}: {how}{floor}.\n")
}

/// The text of a budget's IMU noise file for `stack`.
///
/// # Errors
/// As [`fit_budget`]; [`ImuExport::validate`]'s.
pub fn imu_yaml(b: &NoiseBudget, stack: ImuStack, opts: &ImuExport) -> Result<String> {
    opts.validate()?;
    let i = &b.inputs;
    let (acc, gyr, (lo, hi)) = fit_budget(b, opts.fit)?;
    let k = opts.inflate;
    let one_line = |s: &str| s.replace(['\n', '\r'], " ");
    let stack_name = match stack {
        ImuStack::Kalibr => "Kalibr's imu.yaml",
        ImuStack::Vins => "VINS-Fusion's IMU parameters",
        ImuStack::OpenVins => "OpenVINS' imu.yaml",
    };
    let mut head = format!(
        "# gfins {}: a gyro-free INS as a virtual IMU, {stack_name} (docs/theory.md section 15).\n\
         # Model: {}; array: {} ({} estimator); record: {} s at {} Hz{}.\n\
         # Convention: Kalibr's continuous-time densities. White noise of density N:\n\
         # E[n(t)n(t')] = N^2 delta(t - t'), one-sided PSD 2 N^2, Allan variance N^2/tau. Bias\n\
         # random walk of density K: db/dt = K w(t), Allan variance K^2 tau/3.\n\
         # Fit ({}): sigma^2(tau) = N^2/tau + K^2 tau/3 against the predicted Allan deviation\n\
         # (largest axis) over tau = {lo}..{hi} s; {}.\n",
        env!("CARGO_PKG_VERSION"),
        one_line(i.model.name()),
        one_line(i.array.name()),
        i.array.estimator_kind(),
        i.duration_s,
        i.sample_rate_hz,
        match i.gravity_m_s2 {
            Some(_) => ", with gravity (the spectra and deviations do not change with it)",
            None => "",
        },
        opts.fit.as_str(),
        match opts.fit {
            ImuFit::Bound => "the smallest pair on or above it at every tau",
            ImuFit::LeastSquares => "least squares on the relative misfit of the variance",
        },
    );
    head += &describe("accelerometer", &acc, opts.fit);
    head += &describe("gyroscope", &gyr, opts.fit);
    if k > 1.0 {
        head += &format!("# Every density is multiplied by the inflation factor {k}.\n");
    }
    let f = yaml_float;
    let (an, aw, gn, gw) = (f(k * acc.n), f(k * acc.k), f(k * gyr.n), f(k * gyr.k));
    let rate = f(i.sample_rate_hz);
    Ok(match stack {
        ImuStack::Kalibr => format!(
            "{head}\
             accelerometer_noise_density: {an}   # [m/s^2/sqrt(Hz)]\n\
             accelerometer_random_walk: {aw}   # [m/s^3/sqrt(Hz)]\n\
             gyroscope_noise_density: {gn}   # [rad/s/sqrt(Hz)]\n\
             gyroscope_random_walk: {gw}   # [rad/s^2/sqrt(Hz)] (the integral of the angular-acceleration noise)\n\
             rostopic: /imu0\n\
             update_rate: {rate}   # [Hz]\n"
        ),
        ImuStack::Vins => format!(
            "%YAML 1.0\n---\n{head}\
             # VINS-Fusion reads these four with OpenCV's FileStorage: merge them into its\n\
             # configuration file. They are the continuous-time densities above (as imu_utils and\n\
             # Kalibr give them); VINS-Fusion's comments call them standard deviations.\n\
             imu: 1\n\
             acc_n: {an}   # accelerometer white noise [m/s^2/sqrt(Hz)]\n\
             gyr_n: {gn}   # gyroscope white noise [rad/s/sqrt(Hz)]\n\
             acc_w: {aw}   # accelerometer bias random walk [m/s^3/sqrt(Hz)]\n\
             gyr_w: {gw}   # gyroscope bias random walk [rad/s^2/sqrt(Hz)]\n\
             g_norm: {}   # gravity magnitude [m/s^2]{}\n",
            f(i.gravity_m_s2.unwrap_or(crate::navigation::STANDARD_GRAVITY_M_S2)),
            if i.gravity_m_s2.is_none() {
                " (standard gravity: the prediction is without it)"
            } else {
                ""
            }
        ),
        ImuStack::OpenVins => {
            let row = |r: &[f64]| {
                let v: Vec<String> = r.iter().map(|&x| f(x)).collect();
                format!("[{}]", v.join(", "))
            };
            let mat = |n: usize, zero: bool| -> String {
                (0..n)
                    .map(|a| {
                        let r: Vec<f64> = (0..n)
                            .map(|b| if a == b && !zero { 1.0 } else { 0.0 })
                            .collect();
                        format!("    - {}\n", row(&r))
                    })
                    .collect()
            };
            format!(
                "%YAML 1.0\n---\n{head}\
                 # OpenVINS reads this file with OpenCV's FileStorage (its kalibr_imu_chain.yaml):\n\
                 # the array's outputs are in its own frame, so T_i_b and the intrinsics are\n\
                 # identities (Tg zero).\n\
                 imu0:\n  T_i_b:\n{}\
                 \x20 accelerometer_noise_density: {an}   # [m/s^2/sqrt(Hz)]\n\
                 \x20 accelerometer_random_walk: {aw}   # [m/s^3/sqrt(Hz)]\n\
                 \x20 gyroscope_noise_density: {gn}   # [rad/s/sqrt(Hz)]\n\
                 \x20 gyroscope_random_walk: {gw}   # [rad/s^2/sqrt(Hz)]\n\
                 \x20 rostopic: /imu0\n\
                 \x20 time_offset: 0.0\n\
                 \x20 update_rate: {rate}   # [Hz]\n\
                 \x20 model: \"kalibr\"\n\
                 \x20 Tw:\n{m3}\
                 \x20 R_IMUtoGYRO:\n{m3}\
                 \x20 Ta:\n{m3}\
                 \x20 R_IMUtoACC:\n{m3}\
                 \x20 Tg:\n{z3}",
                mat(4, false),
                m3 = mat(3, false),
                z3 = mat(3, true),
            )
        }
    })
}

/// Kalibr's `imu.yaml` of a budget with the default options (the bounding fit, no inflation).
///
/// # Errors
/// As [`imu_yaml`].
pub fn kalibr_yaml(b: &NoiseBudget) -> Result<String> {
    imu_yaml(b, ImuStack::Kalibr, &ImuExport::default())
}
