//! Confidence intervals of the overlapping Allan deviation of a measured series (NIST SP 1065
//! §5.3–5.4): the noise type at each τ by the lag-1 autocorrelation method (Riley & Greenhall
//! 2004), its equivalent degrees of freedom by Greenhall's algorithm (Greenhall & Riley, "Uncertainty
//! of stability variances based on finite differences", 2004), and chi-square bounds
//! `σ²·edf/χ²_{1−p/2}` … `σ²·edf/χ²_{p/2}` (SP 1065 Eq. 45).
//!
//! Noise types are the exponent α of the rate's PSD, `S_y ∝ f^α`: 2 white phase (a differenced
//! white rate), 1 flicker phase, 0 white rate, −1 flicker rate, −2 random-walk rate. The
//! translation follows allantools 2024.06 (`ci.py`: `autocorr_noise_id` for frequency data,
//! `edf_greenhall` for the unmodified variances, `confidence_interval`), and is tested against
//! its values (tests/suite/allan.rs).

/// Lag-1 autocorrelation `Σ(x_n − x̄)(x_{n+1} − x̄)/Σ(x_n − x̄)²`.
fn lag1_acf(x: &[f64]) -> f64 {
    let mu = x.iter().sum::<f64>() / x.len() as f64;
    let a: f64 = x.windows(2).map(|w| (w[0] - mu) * (w[1] - mu)).sum();
    let b: f64 = x.iter().map(|v| (v - mu) * (v - mu)).sum();
    a / b
}

/// `x` less its least-squares line over the index.
fn detrend_linear(x: &[f64]) -> Vec<f64> {
    let n = x.len() as f64;
    let tm = (n - 1.0) / 2.0;
    let xm = x.iter().sum::<f64>() / n;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (i, v) in x.iter().enumerate() {
        let d = i as f64 - tm;
        sxy += d * (v - xm);
        sxx += d * d;
    }
    let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    x.iter()
        .enumerate()
        .map(|(i, v)| v - (xm + slope * (i as f64 - tm)))
        .collect()
}

/// The noise type at averaging factor `m` of a rate series `y`: the series averaged over
/// blocks of `m`, detrended, then differenced until its lag-1 autocorrelation's
/// `ρ = r₁/(1 + r₁)` is below 0.25 (at most twice); α = −round(2ρ) − 2d. Returns
/// `(α, the unrounded −2(ρ + d))`, or `None` when fewer than 30 block averages remain.
pub fn noise_id(y: &[f64], m: usize) -> Option<(i32, f64)> {
    // The type is scale-free: data beyond 1e±100 are scaled first (their squares would leave
    // f64's range and give a NaN autocorrelation).
    let Ok((y, _)) = crate::stats::rescaled(y) else {
        return None;
    };
    let y = &y[..];
    let m = m.max(1);
    let blocks = y.len() / m;
    if blocks < 30 {
        return None;
    }
    let avg: Vec<f64> = (0..blocks)
        .map(|b| y[b * m..(b + 1) * m].iter().sum::<f64>() / m as f64)
        .collect();
    let mut x = detrend_linear(&avg);
    let mut d = 0i32;
    loop {
        let r1 = lag1_acf(&x);
        let rho = r1 / (1.0 + r1);
        if rho < 0.25 || d >= 2 {
            let alpha = -(2.0 * rho).round_ties_even() as i32 - 2 * d;
            return Some((alpha, -2.0 * (rho + d as f64)));
        }
        x = x.windows(2).map(|w| w[1] - w[0]).collect();
        d += 1;
    }
}

/// Greenhall's `sw(t)` for noise type α.
fn sw(t: f64, alpha: i32) -> f64 {
    let lg = |p: i32| {
        if t == 0.0 {
            0.0
        } else {
            t.powi(p) * t.abs().ln()
        }
    };
    match alpha {
        2 => -t.abs(),
        1 => lg(2),
        0 => t.abs().powi(3),
        -1 => lg(4),
        -2 => t.abs().powi(5),
        -3 => lg(6),
        -4 => t.abs().powi(7),
        _ => f64::NAN,
    }
}

/// `sx(t, F)`; `F = None` is F = ∞ (`sw(t, α + 2)`).
fn sx(t: f64, f: Option<f64>, alpha: i32) -> f64 {
    match f {
        None => sw(t, alpha + 2),
        Some(f) => f * f * (2.0 * sw(t, alpha) - sw(t - 1.0 / f, alpha) - sw(t + 1.0 / f, alpha)),
    }
}

/// `sz(t, F)` for the difference order `d` (1 first difference, 2 Allan, 3 Hadamard).
fn sz(t: f64, f: Option<f64>, alpha: i32, d: usize) -> f64 {
    let s = |k: f64| sx(t + k, f, alpha);
    match d {
        1 => 2.0 * s(0.0) - s(-1.0) - s(1.0),
        2 => 6.0 * s(0.0) - 4.0 * s(-1.0) - 4.0 * s(1.0) + s(-2.0) + s(2.0),
        _ => {
            20.0 * s(0.0) - 15.0 * s(-1.0) - 15.0 * s(1.0) + 6.0 * s(-2.0) + 6.0 * s(2.0)
                - s(-3.0)
                - s(3.0)
        }
    }
}

fn basic_sum(j: f64, m: f64, s: f64, f: Option<f64>, alpha: i32, d: usize) -> f64 {
    let first = sz(0.0, f, alpha, d).powi(2);
    let second = (1.0 - j / m) * sz(j / s, f, alpha, d).powi(2);
    let third: f64 = (1..j as usize)
        .map(|k| {
            let k = k as f64;
            2.0 * (1.0 - k / m) * sz(k / s, f, alpha, d).powi(2)
        })
        .sum();
    first + second + third
}

fn table2(alpha: i32, d: usize) -> Option<(f64, f64)> {
    let t: [[(f64, f64); 3]; 6] = [
        [(1.5, 0.5), (35.0 / 18.0, 1.0), (231.0 / 100.0, 1.5)],
        [(78.6, 25.2), (790.0, 410.0), (9950.0, 6520.0)],
        [
            (2.0 / 3.0, 1.0 / 6.0),
            (2.0 / 3.0, 1.0 / 3.0),
            (7.0 / 9.0, 0.5),
        ],
        [(-1.0, -1.0), (0.852, 0.375), (0.997, 0.617)],
        [(-1.0, -1.0), (1.079, 0.368), (1.033, 0.607)],
        [(-1.0, -1.0), (-1.0, -1.0), (1.053, 0.553)],
    ];
    let v = *t.get((2 - alpha) as usize)?.get(d - 1)?;
    (v.0 > 0.0).then_some(v)
}

fn binomial(n: usize, k: usize) -> f64 {
    (0..k).map(|i| (n - i) as f64 / (i + 1) as f64).product()
}

/// Equivalent degrees of freedom of the unmodified variance of difference order `d` (2: Allan)
/// at averaging factor `m` from `n_phase` phase points (a rate series of N samples has N + 1),
/// overlapping (stride 1) or not, for noise type α. `None` where Greenhall's algorithm has no
/// case (α outside −3..2 for d = 2, or white phase with fewer than d + 1 averages).
pub fn edf_greenhall(alpha: i32, d: usize, m: f64, n_phase: f64, overlapping: bool) -> Option<f64> {
    if !(1..=3).contains(&d) || f64::from(alpha) + 2.0 * d as f64 <= 1.0 || alpha > 2 {
        return None;
    }
    let f = m;
    let s = if overlapping { m } else { 1.0 };
    let l = m / f + m * d as f64;
    let big_m = 1.0 + (s * (n_phase - l) / m).floor();
    if big_m < 1.0 {
        return None;
    }
    let j = big_m.min((d as f64 + 1.0) * s);
    let j_max = 100.0;
    let r = big_m / s;
    let inv = match alpha {
        a if a <= 0 => {
            if j <= j_max {
                let mp = (m * (d as f64 + 1.0) <= j_max).then_some(m);
                basic_sum(j, big_m, s, mp, a, d) / (sz(0.0, mp, a, d).powi(2) * big_m)
            } else if r > d as f64 + 1.0 {
                let (a0, a1) = table2(a, d)?;
                (a0 - a1 / r) / r
            } else {
                let mp = j_max / r;
                basic_sum(j_max, j_max, mp, None, a, d) / (sz(0.0, None, a, d).powi(2) * j_max)
            }
        }
        1 => {
            let (b0, b1) = [(6.0, 4.0), (15.23, 12.0), (47.8, 40.0)][d - 1];
            if j <= j_max {
                basic_sum(j, big_m, s, Some(m), 1, d) / (sz(0.0, Some(m), 1, d).powi(2) * big_m)
            } else if r > d as f64 + 1.0 {
                let (a0, a1) = table2(1, d)?;
                (a0 - a1 / r) / ((b0 + b1 * m.ln()).powi(2) * r)
            } else {
                let mp = j_max / r;
                basic_sum(j_max, j_max, mp, Some(mp), 1, d) / ((b0 + b1 * m.ln()).powi(2) * j_max)
            }
        }
        _ => {
            if r.ceil() <= d as f64 {
                return None;
            }
            let a0 = binomial(4 * d, 2 * d) / binomial(2 * d, d).powi(2);
            let a1 = d as f64 / 2.0;
            (a0 - a1 / r) / big_m
        }
    };
    let edf = 1.0 / inv;
    (edf.is_finite() && edf > 0.0).then_some(edf)
}

/// `ln Γ(x)`, x > 0 (libm's `lgamma`, the tested port of FreeBSD's msun).
fn ln_gamma(x: f64) -> f64 {
    libm::lgamma(x)
}

/// Regularized lower incomplete gamma `P(a, x)` (series below a + 1, Lentz's continued
/// fraction above). Kept rather than statrs' `gamma_lr`, which it equals to 1e-12 (tested
/// below): every Newton step of the Allan intervals' chi-square quantiles (per τ, axis and
/// bound) calls it, and with statrs' the prepared HF budget took 8.2 ms instead of 6.7 ms
/// (criterion, `predict/prepared_budget_new_size/hf`, 2026-12-20, back to back).
fn gamma_p(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    let lead = a * x.ln() - x - ln_gamma(a);
    if x < a + 1.0 {
        let (mut sum, mut term, mut n) = (1.0 / a, 1.0 / a, a);
        for _ in 0..10_000 {
            n += 1.0;
            term *= x / n;
            sum += term;
            if term.abs() < sum.abs() * 1e-17 {
                break;
            }
        }
        (sum.ln() + lead).exp()
    } else {
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..10_000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let del = d * c;
            h *= del;
            if (del - 1.0).abs() < 1e-16 {
                break;
            }
        }
        1.0 - (lead.exp() * h)
    }
}

/// The standard normal quantile (Acklam's rational approximation, relative error 1.2e-9; only
/// a starting point here).
fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969_683_028_665_376e1,
        2.209_460_984_245_205e2,
        -2.759_285_104_469_687e2,
        1.383_577_518_672_69e2,
        -3.066_479_806_614_716e1,
        2.506_628_277_459_239,
    ];
    const B: [f64; 5] = [
        -5.447_609_879_822_406e1,
        1.615_858_368_580_409e2,
        -1.556_989_798_598_866e2,
        6.680_131_188_771_972e1,
        -1.328_068_155_288_572e1,
    ];
    const C: [f64; 6] = [
        -7.784_894_002_430_293e-3,
        -3.223_964_580_411_365e-1,
        -2.400_758_277_161_838,
        -2.549_732_539_343_734,
        4.374_664_141_464_968,
        2.938_163_982_698_783,
    ];
    const D: [f64; 4] = [
        7.784_695_709_041_462e-3,
        3.224_671_290_700_398e-1,
        2.445_134_137_142_996,
        3.754_408_661_907_416,
    ];
    let tail = |q: f64| {
        let q = (-2.0 * q.ln()).sqrt();
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    if p < 0.02425 {
        tail(p)
    } else if p > 1.0 - 0.02425 {
        -tail(1.0 - p)
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    }
}

/// The chi-square quantile `χ²_p(k)`: `P(k/2, x/2) = p`, by Newton's method from the
/// Wilson–Hilferty approximation, kept inside a bisection bracket (relative 1e-14).
pub fn chi2_quantile(p: f64, k: f64) -> f64 {
    let h = 0.5 * k;
    let cdf = |x: f64| gamma_p(h, 0.5 * x);
    let ln_norm = h * 2f64.ln() + ln_gamma(h);
    let pdf = |x: f64| ((h - 1.0) * x.ln() - 0.5 * x - ln_norm).exp();
    let z = normal_quantile(p);
    let c = 2.0 / (9.0 * k);
    let mut x = (k * (1.0 - c + z * c.sqrt()).powi(3)).max(1e-300);
    let (mut lo, mut hi) = (0.0f64, f64::INFINITY);
    for _ in 0..200 {
        let f = cdf(x) - p;
        if f < 0.0 {
            lo = lo.max(x);
        } else {
            hi = hi.min(x);
        }
        let step = f / pdf(x);
        let mut next = x - step;
        if !(next > lo && next < hi && next.is_finite()) {
            next = if hi.is_finite() {
                0.5 * (lo + hi)
            } else {
                2.0 * x.max(1.0)
            };
        }
        if (next - x).abs() <= 1e-14 * x {
            return next;
        }
        x = next;
    }
    x
}

/// The bounds `(lo, hi)` of a deviation `dev` with `edf` degrees of freedom at confidence
/// `confidence` (two-sided): `dev·√(edf/χ²_{1−q})`, `dev·√(edf/χ²_q)`, q = (1 − confidence)/2.
///
/// allantools' `confidence_interval` takes `q = min(c, 1 − c)/2`, so that 0.01 gives the 99 %
/// interval; here a confidence is what it says (0.01 gives the narrow 1 % interval), equal to
/// allantools for every confidence ≥ 0.5.
pub fn confidence_interval(dev: f64, edf: f64, confidence: f64) -> (f64, f64) {
    let q = (1.0 - confidence) / 2.0;
    let (chi_lo, chi_hi) = (chi2_quantile(q, edf), chi2_quantile(1.0 - q, edf));
    (dev * (edf / chi_hi).sqrt(), dev * (edf / chi_lo).sqrt())
}

/// How the noise type at one τ was chosen ([`identify_noise`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NoiseIdMethod {
    /// The lag-1 autocorrelation ([`noise_id`]), with at least 30 block averages, agreeing
    /// with the slope of the deviation (or no slope to compare: τ = 1/fs).
    Lag1,
    /// The dominant slope of the deviation over the three octaves up to τ: fewer than 30
    /// averages for the lag-1 method, or a lag-1 type the slope contradicts.
    Slope,
    /// Phase noise by the slope (σ ∝ 1/τ, which cannot tell white from flicker phase) with
    /// too few averages for the lag-1 method: the phase type identified at the nearest shorter
    /// τ, or flicker phase (α = 1, the smaller EDF) when none was.
    Carried,
}

impl NoiseIdMethod {
    /// The name in outputs: `lag1`, `slope` or `carried`.
    pub fn name(self) -> &'static str {
        match self {
            NoiseIdMethod::Lag1 => "lag1",
            NoiseIdMethod::Slope => "slope",
            NoiseIdMethod::Carried => "carried",
        }
    }
}

/// The noise type at one τ and how it was chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NoiseId {
    /// α of `S_y ∝ f^α`, −2 … 2.
    pub alpha: i32,
    /// How α was chosen.
    pub method: NoiseIdMethod,
}

/// The slope μ of the deviation used by [`identify_noise`] at averaging factor `m`: σ² ∝ τ^μ
/// between `max(1, ⌊m/8⌋)` and `m` (three octaves, fewer at the shortest τ).
fn slope_span(m: usize) -> Option<usize> {
    let lo = (m / 8).max(1);
    (lo < m).then_some(lo)
}

/// The noise type of a rate series `y` at each averaging factor in `ms` (each in
/// `1 ..= y.len()/2`).
///
/// The lag-1 method alone ([`noise_id`], as allantools) needs 30 block averages and, measured
/// on seeded series at 20–60 averages, names the type right at only 80–91 % of τ for white
/// rate noise, 28–47 % for flicker rate and 80–86 % for random-walk rate (flicker rate's
/// block averages sit at ρ ≈ 0.22, on the boundary between types; docs/validation.md). The
/// slope of the deviation over several octaves pools the many more averages of the shorter τ,
/// so it decides here: with `μ` the slope of σ² from `max(1, ⌊m/8⌋)` to `m`,
///
/// - `μ ≥ −1.5`: a rate type, `α = round(−μ − 1)` clamped to −2 … 0; the lag-1 type is kept
///   when it agrees (method [`NoiseIdMethod::Lag1`]), else the slope's
///   ([`NoiseIdMethod::Slope`]);
/// - `μ < −1.5`: phase noise, whose white and flicker kinds share σ ∝ 1/τ: the lag-1 type if it
///   is a phase type, flicker phase (1) if lag-1 calls it a rate type, and without lag-1 the
///   phase type of the nearest shorter τ ([`NoiseIdMethod::Carried`]);
/// - at m = 1 (no shorter τ) the lag-1 type alone.
///
/// `None` where neither method applies (m = 1 with fewer than 30 samples, or a deviation of
/// 0).
pub fn identify_noise(y: &[f64], ms: &[usize]) -> Vec<Option<NoiseId>> {
    let mut all: Vec<usize> = ms
        .iter()
        .flat_map(|&m| std::iter::once(m).chain(slope_span(m)))
        .collect();
    all.sort_unstable();
    all.dedup();
    let taus: Vec<f64> = all.iter().map(|&m| m as f64).collect();
    // Deviations, not their squares: data near f64's limits keep a finite ratio.
    let adev: Vec<f64> = crate::allan::overlapping_adev(y, 1.0, &taus)
        .map(|d| d.adev)
        .unwrap_or_default();
    let adev_at = |m: usize| {
        all.binary_search(&m)
            .ok()
            .and_then(|i| adev.get(i).copied())
            .filter(|v| *v > 0.0 && v.is_finite())
    };
    let mut last_phase = None;
    ms.iter()
        .map(|&m| {
            let lag = noise_id(y, m).map(|(a, _)| a.clamp(-2, 2));
            let mu = slope_span(m).and_then(|lo| {
                let (a, b) = (adev_at(lo)?, adev_at(m)?);
                Some(2.0 * (b / a).ln() / (m as f64 / lo as f64).ln())
            });
            let id = match (mu, lag) {
                (None, None) => None,
                (None, Some(a)) => Some(NoiseId {
                    alpha: a,
                    method: NoiseIdMethod::Lag1,
                }),
                (Some(mu), lag) if mu < -1.5 => Some(match lag {
                    Some(a) if a >= 1 => NoiseId {
                        alpha: a,
                        method: NoiseIdMethod::Lag1,
                    },
                    Some(_) => NoiseId {
                        alpha: 1,
                        method: NoiseIdMethod::Slope,
                    },
                    None => NoiseId {
                        alpha: last_phase.unwrap_or(1),
                        method: NoiseIdMethod::Carried,
                    },
                }),
                (Some(mu), lag) => {
                    let by_slope = ((-mu - 1.0).round() as i32).clamp(-2, 0);
                    Some(if lag == Some(by_slope) {
                        NoiseId {
                            alpha: by_slope,
                            method: NoiseIdMethod::Lag1,
                        }
                    } else {
                        NoiseId {
                            alpha: by_slope,
                            method: NoiseIdMethod::Slope,
                        }
                    })
                }
            };
            if let Some(NoiseId { alpha, .. }) = id {
                if alpha >= 1 {
                    last_phase = Some(alpha);
                }
            }
            id
        })
        .collect()
}

/// Overlapping Allan deviations with their noise types, degrees of freedom and confidence
/// intervals.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AdevWithCi {
    /// Averaging times used (multiples of 1/fs), s.
    pub tau_s: Vec<f64>,
    /// Overlapping Allan deviation.
    pub adev: Vec<f64>,
    /// Noise type α per τ (`S_y ∝ f^α`, [`identify_noise`]); null where none could be
    /// identified.
    pub noise_alpha: Vec<Option<i32>>,
    /// How each τ's type was chosen (null where none was).
    pub noise_alpha_method: Vec<Option<NoiseIdMethod>>,
    /// Equivalent degrees of freedom (null where Greenhall's algorithm has no case).
    pub edf: Vec<Option<f64>>,
    /// Lower bound of the interval.
    pub adev_lo: Vec<Option<f64>>,
    /// Upper bound of the interval.
    pub adev_hi: Vec<Option<f64>>,
}

/// [`crate::allan::overlapping_adev`] with, per τ, the noise type ([`identify_noise`]), the
/// EDF of the overlapping estimator ([`edf_greenhall`], d = 2, N + 1 phase points) and the
/// interval at `confidence` ([`confidence_interval`]).
///
/// # Errors
/// As [`crate::allan::overlapping_adev`]; [`crate::Error::InvalidParameter`] naming
/// `confidence` unless it is in (0, 1).
pub fn overlapping_adev_with_ci(
    y: &[f64],
    fs: f64,
    taus: &[f64],
    confidence: f64,
) -> crate::Result<AdevWithCi> {
    if !(confidence > 0.0 && confidence < 1.0) {
        return Err(crate::Error::invalid(
            "confidence",
            format!("must be a probability in (0, 1), got {confidence}"),
        ));
    }
    let dev = crate::allan::overlapping_adev(y, fs, taus)?;
    let ms: Vec<usize> = dev
        .tau_s
        .iter()
        .map(|t| (t * fs).round().max(1.0) as usize)
        .collect();
    let ids = identify_noise(y, &ms);
    let mut out = AdevWithCi {
        tau_s: dev.tau_s.clone(),
        adev: dev.adev.clone(),
        noise_alpha: ids.iter().map(|i| i.map(|i| i.alpha)).collect(),
        noise_alpha_method: ids.iter().map(|i| i.map(|i| i.method)).collect(),
        edf: Vec::new(),
        adev_lo: Vec::new(),
        adev_hi: Vec::new(),
    };
    for ((d, &m), id) in dev.adev.iter().zip(&ms).zip(&ids) {
        let edf = id.and_then(|i| edf_greenhall(i.alpha, 2, m as f64, y.len() as f64 + 1.0, true));
        let ci = edf.map(|e| confidence_interval(*d, e, confidence));
        out.edf.push(edf);
        out.adev_lo.push(ci.map(|c| c.0));
        out.adev_hi.push(ci.map(|c| c.1));
    }
    Ok(out)
}

/// The interval a single record of `samples` samples at `fs` would show around predicted
/// deviations `adev` at `tau_s`: the noise type from the local log-log slope of the predicted
/// Allan variance (`σ² ∝ τ^μ`, `α = round(−μ − 1)` clamped to the rate types −2…0 — bluer
/// slopes are taken as white, whose EDF is the smaller, so the interval the wider), Greenhall's
/// EDF for the overlapping estimator, and chi-square bounds. Returns `(lo, hi, edf, α)` per τ.
pub fn predicted_interval(
    tau_s: &[f64],
    adev: &[f64],
    fs: f64,
    samples: u64,
    confidence: f64,
) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<i32>) {
    let n = tau_s.len();
    let ln_var = |i: usize| 2.0 * adev[i].max(f64::MIN_POSITIVE).ln();
    let slope = |i: usize| -> f64 {
        if n < 2 {
            return -1.0;
        }
        let (a, b) = if i == 0 {
            (0, 1)
        } else if i == n - 1 {
            (n - 2, n - 1)
        } else {
            (i - 1, i + 1)
        };
        (ln_var(b) - ln_var(a)) / (tau_s[b].ln() - tau_s[a].ln())
    };
    let mut out = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for i in 0..n {
        let alpha = ((-slope(i) - 1.0).round() as i32).clamp(-2, 0);
        let m = (tau_s[i] * fs).round().max(1.0);
        let edf = edf_greenhall(alpha, 2, m, samples as f64 + 1.0, true).unwrap_or(1.0);
        let (lo, hi) = confidence_interval(adev[i], edf, confidence);
        out.0.push(lo);
        out.1.push(hi);
        out.2.push(edf);
        out.3.push(alpha);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The incomplete gamma against statrs' (an independent implementation: Numerical
    /// Recipes' series and continued fraction in its own arrangement), over the shapes the
    /// intervals use (a = edf/2 from 1/4 to 10⁴) and x on both sides of a.
    #[test]
    fn incomplete_gamma_equals_statrs() {
        for a in [0.25, 0.5, 1.0, 2.5, 10.0, 50.0, 500.0, 1e4] {
            for r in [0.05, 0.3, 0.8, 0.95, 1.0, 1.05, 1.3, 2.0, 4.0] {
                let x = a * r;
                let (ours, theirs) = (gamma_p(a, x), statrs::function::gamma::gamma_lr(a, x));
                // Relative where P is away from 0, absolute near it.
                let err = (ours - theirs).abs() / theirs.max(1e-3);
                assert!(err < 1e-12, "P({a}, {x}): {ours} vs {theirs} ({err:e})");
            }
        }
    }
}
