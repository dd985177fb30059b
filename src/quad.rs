//! Quadrature rules for spectral integrals `∫ G(f)·K(f) df`.
//!
//! The integrands gfins meets are a (possibly singular at f = 0, possibly kinked) PSD times an
//! oscillating kernel. The rule, per band `[lo, hi]`:
//!
//! 1. `[lo, p/2]` (p the kernel's oscillation period in f): tanh-sinh (the `quadrature` crate)
//!    when `lo = 0`, which copes with integrable endpoint singularities; else log-spaced panels;
//! 2. `[p/2, 400 p]`: Gauss–Legendre on every half period — for a power-law term and a
//!    kernel of scaling form (Allan, double integral, uniform and Hann mean squares) from a
//!    per-term table of 16-point panel integrals shared by every τ and t (`Family`); for
//!    other kernels and measured terms 8 points per half period (error ~1e-11 relative,
//!    tested against the 16-point rule);
//! 3. `[400 p, hi]`: the kernel's period average on log-spaced panels. The neglected
//!    oscillating remainder is of relative order `1/(2π·400)²` or smaller (Riemann–Lebesgue with
//!    one integration by parts), below 1e-6.
//!
//! Non-oscillating kernels use step 1 then log panels. Log panels are 8 per decade with
//! 16-point Gauss–Legendre, exact to ~1e-12 for power laws.
//!
//! Kernels of the form `S(f) + Re(C(f)·e^{−i2πft})` with smooth S and C (the navigation
//! kernels far above 1/t) have a rule without step 3's approximation, `integrate_split`:
//! log panels for `g·S` and the Filon–Legendre weights (`filon_weights`) for `g·C`, which
//! integrate the oscillation exactly for the degree-15 interpolant of `g·C` on each panel.

use std::f64::consts::PI;
use std::sync::{Arc, Mutex, OnceLock};

use realfft::num_complex::Complex;

/// Kernels `K(f)` of the spectral integrals used by the engine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kernel {
    /// Allan variance transfer function `2 sin⁴(πfτ)/(πfτ)²` (NIST SP 1065 Eq. 65). With
    /// `integrated`, divided by `(2πf)²`: the Allan variance of the time integral of the
    /// quantity whose PSD is G.
    Allan {
        /// Averaging time τ in s.
        tau_s: f64,
        /// Apply to the integral of the quantity (extra factor `1/(2πf)²`).
        integrated: bool,
    },
    /// Variance gain of the double integral from zero, `p(t) = ∫₀ᵗ∫₀ˢ x du ds`:
    /// `|∫₀ᵗ (t − u) e^{iωu} du|² = (2 − 2cos ωt + ω²t² − 2ωt·sin ωt)/ω⁴`, → `t⁴/4` at f → 0.
    DoubleIntegral {
        /// Time t in s.
        time_s: f64,
    },
    /// Variance gain of the integral from zero, `v(t) = ∫₀ᵗ x du`:
    /// `|∫₀ᵗ e^{iωu} du|² = (2 − 2cos ωt)/ω²`, → `t²` at f → 0 (white G₀: `G₀t/2`).
    SingleIntegral {
        /// Time t in s.
        time_s: f64,
    },
    /// Time-weighted mean square of `∫₀ᵗ x dt'`: `∫W(t)·sin²(πft)/(πf)² dt / ∫W`
    /// `= (1 − Ĉ_W(f))/(2π²f²)` with `Ĉ_W` the weight's normalised cosine transform; it tends
    /// to `E_W[t²]` at f → 0. With [`TimeWeight::uniform`] it is the record average
    /// `(1 − sin(2πfT)/(2πfT))/(2π²f²)`.
    WeightedMeanSquare {
        /// The time weighting.
        weight: TimeWeight,
    },
}

/// A weighting of time over a record, for averages of non-stationary variances.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeWeight {
    /// The density of `U[0, a] + U[0, b]`: a trapezoid rising over `[0, a]`, flat, falling
    /// over `[b, a + b]` (a ≤ b). `a = 0` is the uniform weight on `[0, b]`.
    Trapezoid {
        /// Shorter box, s.
        a_s: f64,
        /// Longer box, s.
        b_s: f64,
    },
    /// `w(t)² = sin⁴(πt/T)` on `[0, T]`: the time weighting of a Hann-windowed periodogram
    /// of the whole record.
    HannSquared {
        /// Record length T, s.
        duration_s: f64,
    },
}

impl TimeWeight {
    /// Uniform weight over a record of `duration_s`.
    pub fn uniform(duration_s: f64) -> Self {
        TimeWeight::Trapezoid {
            a_s: 0.0,
            b_s: duration_s,
        }
    }

    fn span_s(&self) -> f64 {
        match *self {
            TimeWeight::Trapezoid { a_s, b_s } => a_s + b_s,
            TimeWeight::HannSquared { duration_s } => duration_s,
        }
    }

    /// `E_W[t²]` and `E_W[t⁴]`.
    fn moments(&self) -> (f64, f64) {
        match *self {
            TimeWeight::Trapezoid { a_s: a, b_s: b } => (
                a * a / 3.0 + a * b / 2.0 + b * b / 3.0,
                a.powi(4) / 5.0
                    + a.powi(3) * b / 2.0
                    + 2.0 * a * a * b * b / 3.0
                    + a * b.powi(3) / 2.0
                    + b.powi(4) / 5.0,
            ),
            TimeWeight::HannSquared { duration_s: t } => {
                // Closed forms of ∫₀¹ x^k sin⁴(πx) dx / (3/8).
                let m2 = 1.0 / 3.0 - 5.0 / (8.0 * PI * PI);
                let m4 = 1.0 / 5.0 - 5.0 / (4.0 * PI * PI) + 63.0 / (32.0 * PI.powi(4));
                (m2 * t * t, m4 * t.powi(4))
            }
        }
    }

    /// Normalised cosine transform `Ĉ(f) = ∫W(t)cos(2πft)dt / ∫W`.
    fn cosine_transform(&self, f_hz: f64) -> f64 {
        let w = 2.0 * PI * f_hz;
        match *self {
            TimeWeight::Trapezoid { a_s: a, b_s: b } => {
                sinc(0.5 * w * a) * sinc(0.5 * w * b) * (0.5 * w * (a + b)).cos()
            }
            TimeWeight::HannSquared { duration_s: t } => {
                // sin⁴(πt/T) = (3 − 4cos(2πt/T) + cos(4πt/T))/8 and ∫₀ᵀ cos(2πνt)dt = sin(2πνT)/(2πν).
                let re = |nu: f64| {
                    let x = 2.0 * PI * nu * t;
                    if x.abs() < 1e-12 {
                        t
                    } else {
                        x.sin() / (2.0 * PI * nu)
                    }
                };
                let d = 1.0 / t;
                let s = 3.0 * re(f_hz) - 2.0 * (re(f_hz + d) + re(f_hz - d))
                    + 0.5 * (re(f_hz + 2.0 * d) + re(f_hz - 2.0 * d));
                s / (3.0 * t)
            }
        }
    }
}

impl Kernel {
    /// The kernel's value at `f_hz`, finite at f = 0.
    pub fn eval(&self, f_hz: f64) -> f64 {
        match *self {
            Kernel::Allan { tau_s, integrated } => {
                let x = PI * f_hz * tau_s;
                let s = sinc(x);
                let s4 = s * s * s * s;
                if integrated {
                    0.5 * tau_s * tau_s * s4
                } else {
                    2.0 * x * x * s4
                }
            }
            Kernel::DoubleIntegral { time_s: t } => {
                let w = 2.0 * PI * f_hz;
                let x = w * t;
                if x < 0.05 {
                    let x2 = x * x;
                    t.powi(4) * (0.25 - x2 / 72.0 + x2 * x2 / 2880.0)
                } else {
                    (2.0 - 2.0 * x.cos() + x * x - 2.0 * x * x.sin()) / w.powi(4)
                }
            }
            Kernel::SingleIntegral { time_s: t } => {
                let w = 2.0 * PI * f_hz;
                let x = w * t;
                if x < 0.05 {
                    let x2 = x * x;
                    t * t * (1.0 - x2 / 12.0 + x2 * x2 / 360.0)
                } else {
                    (2.0 - 2.0 * x.cos()) / (w * w)
                }
            }
            Kernel::WeightedMeanSquare { weight } => {
                if 2.0 * PI * f_hz * weight.span_s() < 0.05 {
                    let (m2, m4) = weight.moments();
                    m2 - PI * PI * f_hz * f_hz / 3.0 * m4
                } else {
                    (1.0 - weight.cosine_transform(f_hz)) / (2.0 * PI * PI * f_hz * f_hz)
                }
            }
        }
    }

    /// The kernel averaged over its oscillation (used far above `1/period`).
    fn average(&self, f_hz: f64) -> f64 {
        match *self {
            Kernel::Allan { tau_s, integrated } => {
                let x = PI * f_hz * tau_s;
                let k = 0.75 / (x * x);
                if integrated {
                    k / (4.0 * PI * PI * f_hz * f_hz)
                } else {
                    k
                }
            }
            Kernel::WeightedMeanSquare { .. } => 1.0 / (2.0 * PI * PI * f_hz * f_hz),
            Kernel::DoubleIntegral { time_s: t } => {
                let w = 2.0 * PI * f_hz;
                (2.0 + w * w * t * t) / w.powi(4)
            }
            Kernel::SingleIntegral { .. } => 2.0 / (2.0 * PI * f_hz).powi(2),
        }
    }

    /// Oscillation period in f (Hz), if the kernel oscillates.
    fn period_hz(&self) -> Option<f64> {
        match *self {
            Kernel::Allan { tau_s, .. } => Some(1.0 / tau_s),
            Kernel::DoubleIntegral { time_s } | Kernel::SingleIntegral { time_s } => {
                Some(1.0 / time_s)
            }
            Kernel::WeightedMeanSquare { weight } => Some(1.0 / weight.span_s()),
        }
    }
}

/// The kernels whose shape does not depend on their parameter: `K_s(f) = s^q·K_1(f·s)` with
/// `s` the kernel's time (τ, t or the record span), `q` its power and `K_1` the same kernel
/// at s = 1. For such a kernel the panels `[m/(2s), (m+1)/(2s)]` of a power law
/// `c f^α` integrate to `c·s^{q−α−1}·∫_{m/2}^{(m+1)/2} y^α K_1(y) dy`: one table of those
/// integrals (per term and kernel family) serves every τ and t ([`PowerLawTables`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) enum Family {
    Allan,
    AllanIntegrated,
    DoubleIntegral,
    SingleIntegral,
    UniformMeanSquare,
    HannMeanSquare,
}

const FAMILIES: usize = 6;

impl Kernel {
    /// `(s, q, family)` when the kernel has the scaling form above.
    // A float literal pattern would read worse than the guard.
    #[allow(clippy::redundant_guards)]
    fn scaling(&self) -> Option<(f64, i32, Family)> {
        match *self {
            Kernel::Allan { tau_s, integrated } => Some(if integrated {
                (tau_s, 2, Family::AllanIntegrated)
            } else {
                (tau_s, 0, Family::Allan)
            }),
            Kernel::DoubleIntegral { time_s } => Some((time_s, 4, Family::DoubleIntegral)),
            Kernel::SingleIntegral { time_s } => Some((time_s, 2, Family::SingleIntegral)),
            Kernel::WeightedMeanSquare {
                weight: TimeWeight::Trapezoid { a_s, b_s },
            } if a_s == 0.0 => Some((b_s, 2, Family::UniformMeanSquare)),
            Kernel::WeightedMeanSquare {
                weight: TimeWeight::HannSquared { duration_s },
            } => Some((duration_s, 2, Family::HannMeanSquare)),
            Kernel::WeightedMeanSquare { .. } => None,
        }
    }
}

impl Family {
    fn unit(self) -> Kernel {
        match self {
            Family::Allan => Kernel::Allan {
                tau_s: 1.0,
                integrated: false,
            },
            Family::AllanIntegrated => Kernel::Allan {
                tau_s: 1.0,
                integrated: true,
            },
            Family::DoubleIntegral => Kernel::DoubleIntegral { time_s: 1.0 },
            Family::SingleIntegral => Kernel::SingleIntegral { time_s: 1.0 },
            Family::UniformMeanSquare => Kernel::WeightedMeanSquare {
                weight: TimeWeight::uniform(1.0),
            },
            Family::HannMeanSquare => Kernel::WeightedMeanSquare {
                weight: TimeWeight::HannSquared { duration_s: 1.0 },
            },
        }
    }
}

/// Number of half-period panels integrated exactly (up to [`EXACT_PERIODS`] periods).
const HALF_PERIODS: usize = 2 * EXACT_PERIODS as usize;

/// Per power-law term, the panel integrals `T_F[m] = ∫_{m/2}^{(m+1)/2} y^α K_1(y) dy`,
/// m = 1 … 799, of each kernel family F, built on first use (16-point Gauss–Legendre per
/// panel: exact to rounding, and built once for every τ and t). A kernel's aligned panels are
/// a window of them, summed directly (a prefix-sum difference would cancel: the panels of a
/// red law fall by decades).
///
/// A table depends only on the family and the exponent α, so built tables are also kept in
/// one process-wide cache ([`TABLE_CACHE_MAX`] entries of 6.4 kB): a trade study that prepares
/// a new engine for each record or noise level pays for them once (building the five costs
/// ~4.7 ms, half of an LF prediction).
#[derive(Debug, Default)]
pub(crate) struct PowerLawTables {
    tables: [OnceLock<Arc<[f64]>>; FAMILIES],
}

/// Most tables kept in the process-wide cache; it starts afresh beyond that.
pub const TABLE_CACHE_MAX: usize = 256;

type TableCache = std::collections::HashMap<(Family, u64), Arc<[f64]>>;

fn table_cache() -> &'static Mutex<TableCache> {
    static CACHE: OnceLock<Mutex<TableCache>> = OnceLock::new();
    CACHE.get_or_init(Default::default)
}

impl Clone for PowerLawTables {
    fn clone(&self) -> Self {
        PowerLawTables::default()
    }
}

impl PowerLawTables {
    fn panels(&self, family: Family, alpha: f64) -> &[f64] {
        self.tables[family as usize].get_or_init(|| {
            let key = (family, alpha.to_bits());
            // A panic elsewhere cannot leave a map of finished tables inconsistent.
            let lock = || table_cache().lock().unwrap_or_else(|e| e.into_inner());
            if let Some(t) = lock().get(&key) {
                return t.clone();
            }
            let unit = family.unit();
            let g = |y: f64| y.powf(alpha) * unit.eval(y);
            let mut panels = vec![0.0; HALF_PERIODS];
            for (m, t) in panels.iter_mut().enumerate().skip(1) {
                *t = gauss_legendre(&g, 0.5 * m as f64, 0.5 * (m + 1) as f64);
            }
            let table: Arc<[f64]> = panels.into();
            let mut cache = lock();
            if cache.len() >= TABLE_CACHE_MAX {
                cache.clear();
            }
            cache.insert(key, table.clone());
            table
        })
    }
}

/// `∫_lo^hi c·f^α·K(f) df`: [`integrate_kernel`] with the half-period panels of a kernel of
/// scaling form taken from `tables` (O(1) per kernel once the table exists).
pub(crate) fn integrate_power_law(
    c: f64,
    alpha: f64,
    lo: f64,
    hi: f64,
    kernel: &Kernel,
    tables: &PowerLawTables,
) -> f64 {
    let g = |f: f64| if f > 0.0 { c * f.powf(alpha) } else { 0.0 };
    let Some((s, q, family)) = kernel.scaling() else {
        return integrate_kernel(&g, lo, hi, kernel);
    };
    integrate_with(&g, lo, hi, kernel, &|exact, a, b| {
        let h = 0.5 / s;
        let m0 = (a / h).ceil();
        let m1 = (b / h).floor();
        if m1 <= m0 || m1 > HALF_PERIODS as f64 || m0 < 1.0 {
            return linear_panels(exact, a, b, h);
        }
        let panels = tables.panels(family, alpha);
        let (i0, i1) = (m0 as usize, m1 as usize);
        let window: f64 = panels[i0..i1].iter().rev().sum();
        let aligned = c * s.powf(q as f64 - alpha - 1.0) * window;
        let mut total = aligned;
        if m0 * h > a {
            total += gl8_panel(exact, a, m0 * h);
        }
        if b > m1 * h {
            total += gl8_panel(exact, m1 * h, b);
        }
        total
    })
}

/// `sin(x)/x`, with its series near 0.
pub(crate) fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-4 {
        1.0 - x * x / 6.0
    } else {
        x.sin() / x
    }
}

/// Number of periods integrated exactly before switching to the period average.
const EXACT_PERIODS: f64 = 400.0;

/// `∫_lo^hi g(f)·K(f) df` by the rule in the module docs. `hi` must be finite.
pub fn integrate_kernel(g: &dyn Fn(f64) -> f64, lo: f64, hi: f64, kernel: &Kernel) -> f64 {
    let half_period = kernel.period_hz().map_or(f64::INFINITY, |p| 0.5 * p);
    integrate_with(g, lo, hi, kernel, &|exact, a, b| {
        linear_panels(exact, a, b, half_period)
    })
}

/// The integrand `g·K` (0 where `g` is, so that a kernel's value never meets an empty band).
type Integrand<'a> = &'a dyn Fn(f64) -> f64;

/// The rule of the module docs with the oscillatory part `[p/2, 400p]` given by
/// `oscillatory(g·K, a, b)`.
fn integrate_with(
    g: &dyn Fn(f64) -> f64,
    lo: f64,
    hi: f64,
    kernel: &Kernel,
    oscillatory: &dyn Fn(Integrand<'_>, f64, f64) -> f64,
) -> f64 {
    if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
        return 0.0;
    }
    let exact = |f: f64| {
        let v = g(f);
        if v == 0.0 {
            0.0
        } else {
            v * kernel.eval(f)
        }
    };
    let mut total = 0.0;
    let mut a = lo;
    let first_end = match kernel.period_hz() {
        Some(p) => (0.5 * p).min(hi),
        None => {
            if lo == 0.0 {
                hi * 1e-3
            } else {
                hi
            }
        }
    };
    if a < first_end {
        total += if a == 0.0 {
            tanh_sinh(&exact, 0.0, first_end)
        } else {
            log_panels(&exact, a, first_end)
        };
        a = first_end;
    }
    match kernel.period_hz() {
        None => {
            if a < hi {
                total += log_panels(&exact, a, hi);
            }
        }
        Some(p) => {
            let osc_end = (EXACT_PERIODS * p).min(hi);
            if a < osc_end {
                total += oscillatory(&exact, a, osc_end);
                a = osc_end;
            }
            if a < hi {
                let avg = |f: f64| {
                    let v = g(f);
                    if v == 0.0 {
                        0.0
                    } else {
                        v * kernel.average(f)
                    }
                };
                total += log_panels(&avg, a, hi);
            }
        }
    }
    total
}

/// `∫_lo^hi g_m(f)·K(f) df` for `M` spectra `g_m` (`g(f, out)` writes the M values at f) and a
/// vector of `N` kernels sharing one oscillation period `period_hz` (`K = eval`, and
/// `average` its mean over an oscillation): the rule of [`integrate_kernel`] — the first half
/// period (from 0: 16-point Gauss–Legendre if `analytic_at_zero` — `g·K` analytic there —
/// else tanh-sinh per component; log panels from `lo > 0`), half-period panels with 8-point
/// Gauss–Legendre up to 400 periods, then log panels of the average. One evaluation of `eval`
/// serves every component and every spectrum (the spectra share the band `[lo, hi]`, and so
/// the nodes); each spectrum's result is the one it would have alone, to the bit.
#[allow(clippy::too_many_arguments)]
pub(crate) fn integrate_vector<const N: usize>(
    g: &dyn Fn(f64, &mut [f64]),
    m: usize,
    lo: f64,
    hi: f64,
    period_hz: f64,
    analytic_at_zero: bool,
    eval: &dyn Fn(f64) -> [f64; N],
    average: &dyn Fn(f64) -> [f64; N],
) -> Vec<[f64; N]> {
    let mut total = vec![[0.0; N]; m];
    if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
        return total;
    }
    let rule_sum = |rule: &(Vec<f64>, Vec<f64>),
                    k: &dyn Fn(f64) -> [f64; N],
                    a: f64,
                    b: f64,
                    acc: &mut [[f64; N]]| {
        let c = 0.5 * (b - a);
        let d = 0.5 * (a + b);
        let mut v = vec![0.0; m];
        for (xi, wi) in rule.0.iter().zip(&rule.1) {
            let f = c * xi + d;
            g(f, &mut v);
            if v.iter().all(|&x| x == 0.0) {
                continue;
            }
            let kv = k(f);
            for (acc, &vm) in acc.iter_mut().zip(&v) {
                if vm == 0.0 {
                    continue;
                }
                for j in 0..N {
                    acc[j] += wi * c * (vm * kv[j]);
                }
            }
        }
    };
    let log_sum = |k: &dyn Fn(f64) -> [f64; N], a: f64, b: f64, acc: &mut [[f64; N]]| {
        let n = (8.0 * (b / a).log10()).ceil().max(1.0) as usize;
        let r = (b / a).powf(1.0 / n as f64);
        let mut x = a;
        for i in 0..n {
            let y = if i + 1 == n { b } else { x * r };
            rule_sum(gl16(), k, x, y, acc);
            x = y;
        }
    };
    let first_end = (0.5 * period_hz).min(hi);
    let mut a = lo;
    if a < first_end {
        if a == 0.0 && analytic_at_zero {
            // g·K analytic on [0, p/2] (K is entire in f): 16-point Gauss–Legendre is exact
            // there to rounding.
            rule_sum(gl16(), eval, 0.0, first_end, &mut total);
        } else if a == 0.0 {
            // Adaptive: each spectrum and component on its own nodes.
            for (i, t) in total.iter_mut().enumerate() {
                let one = |f: f64| {
                    let mut v = vec![0.0; m];
                    g(f, &mut v);
                    v[i]
                };
                for (j, t) in t.iter_mut().enumerate() {
                    *t += tanh_sinh(
                        &|f| {
                            let v = one(f);
                            if v == 0.0 {
                                0.0
                            } else {
                                v * eval(f)[j]
                            }
                        },
                        0.0,
                        first_end,
                    );
                }
            }
        } else {
            log_sum(eval, a, first_end, &mut total);
        }
        a = first_end;
    }
    let osc_end = (EXACT_PERIODS * period_hz).min(hi);
    if a < osc_end {
        let width = 0.5 * period_hz;
        let n = ((osc_end - a) / width).ceil().max(1.0) as usize;
        let h = (osc_end - a) / n as f64;
        for i in 0..n {
            rule_sum(
                gl8(),
                eval,
                a + i as f64 * h,
                a + (i + 1) as f64 * h,
                &mut total,
            );
        }
        a = osc_end;
    }
    if a < hi {
        log_sum(average, a, hi, &mut total);
    }
    total
}

/// `j_n(κ)`, n = 0 … 15, the spherical Bessel functions: the power series for κ < 1, the
/// forward recurrence `j_{n+1} = (2n+1)/κ·j_n − j_{n−1}` for κ > 30 (stable while n < κ),
/// else Miller's backward recurrence from `n = 2κ + 40` normalised on the larger of the
/// closed forms `j_0`, `j_1` (the start's error is below `j_N/y_N < 1e-18` of the result).
pub(crate) fn spherical_bessel(kappa: f64) -> [f64; 16] {
    let k = kappa;
    let mut j = [0.0; 16];
    if k < 1.0 {
        // j_n = κⁿ/(2n+1)!! Σ_s (−κ²/2)^s / (s!·(2n+3)(2n+5)…(2n+2s+1)).
        let mut lead = 1.0;
        for (n, jn) in j.iter_mut().enumerate() {
            if n > 0 {
                lead *= k / (2 * n + 1) as f64;
            }
            let (mut term, mut sum) = (1.0, 1.0);
            for s in 1..16 {
                term *= -0.5 * k * k / (s as f64 * (2 * n + 2 * s + 1) as f64);
                sum += term;
            }
            *jn = lead * sum;
        }
        return j;
    }
    let (sin, cos) = k.sin_cos();
    let j0 = sin / k;
    let j1 = (sin / k - cos) / k;
    if k > 30.0 {
        j[0] = j0;
        j[1] = j1;
        for n in 1..15 {
            j[n + 1] = (2 * n + 1) as f64 / k * j[n] - j[n - 1];
        }
        return j;
    }
    let start = (2.0 * k).ceil() as usize + 40;
    let (mut above, mut here) = (0.0, 1e-280);
    for n in (1..=start).rev() {
        let below = (2 * n + 1) as f64 / k * here - above;
        above = here;
        here = below;
        if n - 1 < 16 {
            j[n - 1] = here;
        }
    }
    let scale = if j0.abs() >= j1.abs() {
        j0 / j[0]
    } else {
        j1 / j[1]
    };
    j.iter_mut().for_each(|v| *v *= scale);
    j
}

/// `T[n][i] = (2n+1)·w_i·P_n(x_i)` on the 16-point Gauss–Legendre nodes: the weights of the
/// Legendre coefficients of the degree-15 interpolant through the nodes.
fn filon_table() -> &'static [[f64; 16]; 16] {
    static TABLE: OnceLock<[[f64; 16]; 16]> = OnceLock::new();
    TABLE.get_or_init(|| {
        let (x, w) = gl16();
        let mut t = [[0.0; 16]; 16];
        for i in 0..16 {
            let (mut p0, mut p1) = (1.0, x[i]);
            t[0][i] = w[i];
            t[1][i] = 3.0 * w[i] * p1;
            for n in 1..15 {
                let p2 = ((2 * n + 1) as f64 * x[i] * p1 - n as f64 * p0) / (n + 1) as f64;
                p0 = p1;
                p1 = p2;
                t[n + 1][i] = (2 * n + 3) as f64 * w[i] * p1;
            }
        }
        t
    })
}

/// The Filon–Legendre weights `Ω_i(κ)` on the 16 Gauss–Legendre nodes:
/// `∫₋₁¹ h(x)·e^{−iκx} dx ≈ Σ_i Ω_i·h(x_i)`, exact for polynomials of degree ≤ 15 at every κ
/// (`∫ P_n e^{−iκx} = 2(−i)ⁿ j_n(κ)`); at κ = 0 they are the Gauss–Legendre weights.
pub(crate) fn filon_weights(kappa: f64) -> [Complex<f64>; 16] {
    let j = spherical_bessel(kappa);
    let t = filon_table();
    let mut out = [Complex::new(0.0, 0.0); 16];
    for (n, (row, &jn)) in t.iter().zip(&j).enumerate() {
        // (−i)ⁿ
        let phase = match n % 4 {
            0 => Complex::new(jn, 0.0),
            1 => Complex::new(0.0, -jn),
            2 => Complex::new(-jn, 0.0),
            _ => Complex::new(0.0, jn),
        };
        for (o, &r) in out.iter_mut().zip(row) {
            *o += phase * r;
        }
    }
    out
}

/// `∫_lo^hi g_m(f)·K_j(f) df` for `M` spectra and kernels of the form
/// `K_j = S_j(f) + Re(C_j(f)·e^{−i2πft})` with smooth `S_j`, `C_j` (`parts(f)` returns them):
/// log panels (8 per decade) with 16-point Gauss–Legendre for `g·S`, and the Filon–Legendre
/// rule (`filon_weights`) for `g·C` against the oscillation, exact for the degree-15
/// interpolant of `g·C` on each panel however many periods the panel spans. Requires
/// `lo > 0`, `g` smooth on the band (a power law). The oscillating part is integrated, not
/// neglected as beyond 400 periods in [`integrate_vector`].
pub(crate) fn integrate_split<const N: usize>(
    g: &dyn Fn(f64, &mut [f64]),
    m: usize,
    lo: f64,
    hi: f64,
    t_s: f64,
    parts: &dyn Fn(f64) -> ([f64; N], [Complex<f64>; N]),
) -> Vec<[f64; N]> {
    let mut total = vec![[0.0; N]; m];
    if !(lo > 0.0 && hi > lo) {
        return total;
    }
    let (x, w) = gl16();
    let n = (8.0 * (hi / lo).log10()).ceil().max(1.0) as usize;
    let r = (hi / lo).powf(1.0 / n as f64);
    let mut v = vec![0.0; m];
    let mut a = lo;
    for p in 0..n {
        let b = if p + 1 == n { hi } else { a * r };
        let c = 0.5 * (b - a);
        let d = 0.5 * (a + b);
        let omega = filon_weights(2.0 * PI * t_s * c);
        // e^{−i2πtd}, with the phase reduced mod 1 first (t·d can be ~1e6 cycles).
        let cycles = t_s * d;
        let phase = Complex::from_polar(1.0, -2.0 * PI * (cycles - cycles.round()));
        for i in 0..16 {
            let f = c * x[i] + d;
            g(f, &mut v);
            if v.iter().all(|&q| q == 0.0) {
                continue;
            }
            let (s, cc) = parts(f);
            let wo = phase * omega[i];
            for (acc, &vm) in total.iter_mut().zip(&v) {
                if vm == 0.0 {
                    continue;
                }
                for j in 0..N {
                    acc[j] += c * vm * (w[i] * s[j] + (wo * cc[j]).re);
                }
            }
        }
        a = b;
    }
    total
}

/// Gauss–Legendre nodes and weights on [−1, 1] (Newton iteration on P_n; Golub–Welsch-free).
pub(crate) fn gauss_legendre_rule(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    for i in 0..n {
        let mut z = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, z);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * z * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (z * p1 - p0) / (z * z - 1.0);
            let dz = p1 / dp;
            z -= dz;
            if dz.abs() < 1e-15 {
                break;
            }
        }
        x[i] = z;
        w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
    (x, w)
}

fn gl16() -> &'static (Vec<f64>, Vec<f64>) {
    static RULE: OnceLock<(Vec<f64>, Vec<f64>)> = OnceLock::new();
    RULE.get_or_init(|| gauss_legendre_rule(16))
}

fn gl8() -> &'static (Vec<f64>, Vec<f64>) {
    static RULE: OnceLock<(Vec<f64>, Vec<f64>)> = OnceLock::new();
    RULE.get_or_init(|| gauss_legendre_rule(8))
}

/// The 8-point Gauss–Legendre rule `(x, w)` on [−1, 1].
pub(crate) fn gl8_rule() -> &'static (Vec<f64>, Vec<f64>) {
    gl8()
}

/// The 4-point Gauss–Legendre rule `(x, w)` on [−1, 1].
pub(crate) fn gl4_rule() -> &'static (Vec<f64>, Vec<f64>) {
    static RULE: OnceLock<(Vec<f64>, Vec<f64>)> = OnceLock::new();
    RULE.get_or_init(|| gauss_legendre_rule(4))
}

/// The Gauss–Legendre rule `(x, w)` on [a, b].
fn apply_rule(rule: &(Vec<f64>, Vec<f64>), g: &dyn Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let c = 0.5 * (b - a);
    let d = 0.5 * (a + b);
    let mut s = 0.0;
    for (xi, wi) in rule.0.iter().zip(&rule.1) {
        s += wi * g(c * xi + d);
    }
    s * c
}

/// 16-point Gauss–Legendre on [a, b].
pub(crate) fn gauss_legendre(g: &dyn Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    apply_rule(gl16(), g, a, b)
}

/// Panels of width ≤ `width` (a half period of the kernel) with 8-point Gauss–Legendre each.
///
/// On a half period the kernels are `sin`/`cos` over an interval of π in phase times a
/// smooth factor; the 8-point rule's error there is of order `π^16/(16!·2^16) ≈ 1e-11`
/// relative (the 16-point rule's would be below rounding, at twice the cost).
fn linear_panels(g: &dyn Fn(f64) -> f64, a: f64, b: f64, width: f64) -> f64 {
    let n = ((b - a) / width).ceil().max(1.0) as usize;
    let h = (b - a) / n as f64;
    (0..n)
        .map(|i| gl8_panel(g, a + i as f64 * h, a + (i + 1) as f64 * h))
        .sum()
}

/// 8-point Gauss–Legendre on [a, b].
pub(crate) fn gl8_panel(g: &dyn Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    apply_rule(gl8(), g, a, b)
}

/// Log-spaced panels (8 per decade) with 16-point Gauss–Legendre each; requires `a > 0`.
fn log_panels(g: &dyn Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    log_panels_with(g, a, b, 8.0, gauss_legendre)
}

/// `per_decade` log-spaced panels on [a, b] (`a > 0`), each integrated by `panel`.
pub(crate) fn log_panels_with(
    g: &dyn Fn(f64) -> f64,
    a: f64,
    b: f64,
    per_decade: f64,
    panel: fn(&dyn Fn(f64) -> f64, f64, f64) -> f64,
) -> f64 {
    let n = (per_decade * (b / a).log10()).ceil().max(1.0) as usize;
    let r = (b / a).powf(1.0 / n as f64);
    let mut lo = a;
    let mut s = 0.0;
    for i in 0..n {
        let hi = if i + 1 == n { b } else { lo * r };
        s += panel(g, lo, hi);
        lo = hi;
    }
    s
}

/// tanh-sinh (double exponential) quadrature on [a, b], for endpoint singularities.
fn tanh_sinh(g: &dyn Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let rough = gauss_legendre(g, a, b).abs();
    let target = (rough * 1e-11).max(f64::MIN_POSITIVE);
    quadrature::double_exponential::integrate(g, a, b, target).integral
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tabulated panels (16-point Gauss–Legendre) and the direct rule (8-point, for kernels
    /// without a table) against a 16-point reference on half periods, for every kernel family
    /// and red, white and blue power laws whose bands start below, inside and above the first
    /// half period and end inside or beyond the oscillatory range. Tolerances: the table
    /// differs from the reference only in its partial end panels (8-point) and summation
    /// order: 1e-10; the direct rule by the 8-point error on every half period, which is
    /// largest for steep red laws on the first panels (measured worst 5e-11): 2e-10.
    #[test]
    fn tables_match_the_direct_rule() {
        let kernels = |s: f64| {
            [
                Kernel::Allan {
                    tau_s: s,
                    integrated: false,
                },
                Kernel::Allan {
                    tau_s: s,
                    integrated: true,
                },
                Kernel::DoubleIntegral { time_s: s },
                Kernel::SingleIntegral { time_s: s },
                Kernel::WeightedMeanSquare {
                    weight: TimeWeight::uniform(s),
                },
                Kernel::WeightedMeanSquare {
                    weight: TimeWeight::HannSquared { duration_s: s },
                },
            ]
        };
        for alpha in [-2.4, -1.0, 0.0, 1.3] {
            let tables = PowerLawTables::default();
            for (lo, hi) in [(0.01, 50.0), (0.3, 7.0), (2.0e-3, 0.4), (0.0, 3.0)] {
                if lo == 0.0 && alpha <= -1.0 {
                    continue;
                }
                for s in [0.07, 1.0, 13.0, 400.0] {
                    for k in kernels(s) {
                        let c = 3.7e-9;
                        let fast = integrate_power_law(c, alpha, lo, hi, &k, &tables);
                        let g = |f: f64| if f > 0.0 { c * f.powf(alpha) } else { 0.0 };
                        let direct = integrate_kernel(&g, lo, hi, &k);
                        let reference = integrate_with(&g, lo, hi, &k, &|exact, a, b| {
                            let n = ((b - a) * 2.0 * s).ceil().max(1.0) as usize;
                            let w = (b - a) / n as f64;
                            (0..n)
                                .map(|i| {
                                    let x0 = a + i as f64 * w;
                                    gauss_legendre(exact, x0, x0 + w)
                                })
                                .sum()
                        });
                        for (what, v, tol) in [("table", fast, 1e-10), ("direct", direct, 2e-10)] {
                            assert!(
                                (v - reference).abs() <= tol * reference.abs(),
                                "{what} α={alpha} [{lo}, {hi}] s={s} {k:?}: {v:e} vs \
                                 {reference:e}"
                            );
                        }
                    }
                }
            }
        }
    }

    /// `∫₋₁¹ h(x)e^{−iκx} dx` by brute force: 16-point Gauss–Legendre on panels of at most
    /// 1/8 of a period (exact to ~1e-15 for the smooth h here).
    fn brute_oscillatory(h: &dyn Fn(f64) -> f64, kappa: f64) -> Complex<f64> {
        let panels = ((kappa * 8.0 / PI).ceil() as usize).max(16);
        let (x, w) = gauss_legendre_rule(16);
        let d = 2.0 / panels as f64;
        let mut s = Complex::new(0.0, 0.0);
        for p in 0..panels {
            let c = -1.0 + (p as f64 + 0.5) * d;
            for (xi, wi) in x.iter().zip(&w) {
                let u = c + 0.5 * d * xi;
                s += Complex::from_polar(h(u), -kappa * u) * (0.5 * d * wi);
            }
        }
        s
    }

    /// `j_n(κ)` in each regime of [`spherical_bessel`] (series below 1, Miller to 30, forward
    /// above) against the closed forms of j₀…j₃ and, for every n ≤ 15, against
    /// `∫₋₁¹ P_n(x)e^{−iκx} dx = 2(−i)ⁿ j_n(κ)` by brute force. Tolerance: relative 1e-12 where
    /// `|j_n|` is above 1e-3 of its envelope `1/κ`, else absolute 1e-15 (rounding of the
    /// recurrences near a zero of j_n).
    #[test]
    fn spherical_bessel_matches_closed_forms_and_integrals() {
        for &k in &[
            0.05, 0.3, 0.999, 1.0, 1.7, 5.0, 17.3, 29.9, 30.1, 64.0, 200.0,
        ] {
            let j = spherical_bessel(k);
            let (s, c) = k.sin_cos();
            let closed = [
                s / k,
                s / (k * k) - c / k,
                (3.0 / (k * k) - 1.0) * s / k - 3.0 * c / (k * k),
                (15.0 / k.powi(3) - 6.0 / k) * s / k - (15.0 / (k * k) - 1.0) * c / k,
            ];
            for (n, want) in closed.iter().enumerate() {
                let err = (j[n] - want).abs();
                // The closed forms themselves cancel for small κ (j₃ at κ = 0.05 loses
                // ~κ⁻⁶ of its digits): for n ≥ 2 there only the integrals below check it.
                if k < 1.0 && n >= 2 {
                    continue;
                }
                assert!(
                    err <= 1e-12 * want.abs().max(1e-3 / k),
                    "n={n} κ={k}: {} vs {want}",
                    j[n]
                );
            }
            for (n, &jn) in j.iter().enumerate() {
                let p = |x: f64| {
                    let (mut p0, mut p1) = (1.0, x);
                    if n == 0 {
                        return 1.0;
                    }
                    for m in 1..n {
                        let p2 = ((2 * m + 1) as f64 * x * p1 - m as f64 * p0) / (m + 1) as f64;
                        p0 = p1;
                        p1 = p2;
                    }
                    p1
                };
                // The integral is 2(−i)ⁿ j_n.
                let unit = match n % 4 {
                    0 => Complex::new(1.0, 0.0),
                    1 => Complex::new(0.0, -1.0),
                    2 => Complex::new(-1.0, 0.0),
                    _ => Complex::new(0.0, 1.0),
                };
                let want = (brute_oscillatory(&p, k) / (unit * 2.0)).re;
                let err = (jn - want).abs();
                assert!(
                    err <= 1e-12 * jn.abs() + 1e-15,
                    "n={n} κ={k}: {jn} vs brute {want}"
                );
            }
        }
    }

    /// The Filon–Legendre weights integrate `xᵏ·e^{−iκx}` (k ≤ 15) exactly at every κ, from
    /// κ = 0 (the Gauss–Legendre weights) to thousands of periods, against brute force to
    /// 1e-13 absolute (the integrals are at most 2 in size).
    #[test]
    fn filon_weights_are_exact_for_polynomials() {
        let (x, _) = gl16();
        for &k in &[0.0, 0.4, 3.0, 29.0, 31.0, 400.0, 5000.0] {
            let w = filon_weights(k);
            for deg in 0..16 {
                let h = |u: f64| u.powi(deg);
                let got: Complex<f64> = x.iter().zip(&w).map(|(&xi, &wi)| wi * h(xi)).sum();
                let want = brute_oscillatory(&h, k);
                assert!(
                    (got - want).norm() < 1e-13,
                    "κ={k} x^{deg}: {got} vs {want}"
                );
            }
        }
    }

    /// `integrate_split` against half-period panels of the whole kernel, for a kernel of
    /// the split form with smooth parts: `K = S + Re(C·e^{−i2πft})`, `S = 1/(1 + (f/f₀)²)`,
    /// `C = (1 + 2i)·f₀/(f + f₀)`, and red, white and blue power laws over 2–4 decades at
    /// t = 300 s. Relative 1e-11: the reference's 16-point rule on half periods is exact to
    /// ~1e-14; the log panels' interpolation of `g·C` to ~1e-13.
    #[test]
    fn split_rule_matches_half_period_panels() {
        let t = 300.0;
        let f0 = 0.05;
        let parts = |f: f64| -> ([f64; 1], [Complex<f64>; 1]) {
            (
                [1.0 / (1.0 + (f / f0).powi(2))],
                [Complex::new(1.0, 2.0) * (f0 / (f + f0))],
            )
        };
        let kernel = |f: f64| {
            let (s, c) = parts(f);
            s[0] + (c[0] * Complex::from_polar(1.0, -2.0 * PI * f * t)).re
        };
        for &alpha in &[-2.0, -0.7, 0.0, 2.0] {
            for &(lo, hi) in &[(0.01, 0.5), (0.0123, 7.3), (0.02, 200.0)] {
                let g = |f: f64, out: &mut [f64]| out[0] = f.powf(alpha);
                let got = integrate_split(&g, 1, lo, hi, t, &parts)[0][0];
                let half = 0.5 / t;
                let n = ((hi - lo) / half).ceil() as usize;
                let h = (hi - lo) / n as f64;
                let want: f64 = (0..n)
                    .map(|i| {
                        let a = lo + i as f64 * h;
                        gauss_legendre(&|f| f.powf(alpha) * kernel(f), a, a + h)
                    })
                    .sum();
                assert!(
                    (got / want - 1.0).abs() < 1e-11,
                    "α={alpha} [{lo}, {hi}]: {got} vs {want}"
                );
            }
        }
    }
}
