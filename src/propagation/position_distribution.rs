//! The distribution of the position and velocity errors with the leakage included (the
//! budget's `position_error_p50_m`, `position_error_p95_m` and the velocity's; theory.md §7,
//! validated against the simulator on the white leakage case, HF and LF, docs/validation.md).
//!
//! Along linear axis k the position error at time t is the double integral from zero of the
//! direct noise and of the leakage `L_k(u) = n(u)ᵀM_k n(u)` (the velocity error its single
//! integral: the weight 1 for `t − u` below):
//!
//! ```text
//! p_k(t) = X_k(t) + Q_k(t),   Q_k(t) = ∫₀ᵗ (t − u)·n(u)ᵀM_k n(u) du,
//! ```
//!
//! X Gaussian (the direct part, variance `σ_d²(t)`), n the Gaussian angular-velocity error of
//! covariance `E[n(u)n(v)ᵀ] = C·R(u, v)`, `R(u, v) = D(u) + D(v) − D(|u − v|)` from the unit
//! structure function D. On J midpoint nodes `u_i = (i + ½)t/J` with weights
//! `W_i = (t/J)(t − u_i)`, `Q = nᵀ(M ⊗ W)n` is a quadratic form in Gaussians whose covariance
//! is the Kronecker product `C ⊗ R`: its eigenvalues are the products `κ = μ_a·λ_j` of the
//! eigenvalues μ_a of `C^½ M C^½` (3, the design's) and λ_j of `W^½ R W^½` (J, the record's
//! and the spectrum's), so
//!
//! ```text
//! p = X + Σ_a Σ_j μ_a λ_j Z_aj²,   Z iid N(0, 1)
//! ```
//!
//! a generalised chi-square, independent of X when the linear and angular noise are (the
//! linear rows' gains orthogonal to the angular ones', as for the cube). Its cumulant
//! generating function is `K(s) = σ_d²s²/2 − ½ Σ ln(1 − 2κs)`. The |p| quantiles come from
//! a Gaussian mixture where the eigenvalues come in pairs ±κ (the cube, [`MixtureCdf`]) and
//! from the characteristic function's inversion otherwise ([`AbsCdf`]); the Lugannani–Rice
//! saddle point ([`GeneralisedChiSquare::abs_quantile`]) is kept as a check (good at 95 %, not
//! at the median). The smallest eigenvalues, beyond the [`KEPT`] largest λ_j, are folded into
//! the Gaussian part with their mean and variance.

use nalgebra::{DMatrix, SymmetricEigen};

/// Midpoint nodes of the quadratic form on [0, t].
pub(crate) const NODES: usize = 24;

/// Eigenvalues λ_j kept per output time (the rest go to the Gaussian part by moments).
pub(crate) const KEPT: usize = 16;

/// `D` at a fractional lag `x` (in samples) by linear interpolation (D(0) = 0).
pub(crate) fn d_at(d: &[f64], x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    let i = x.floor() as usize;
    if i + 1 >= d.len() {
        return *d.last().unwrap_or(&0.0);
    }
    let f = x - i as f64;
    d[i] * (1.0 - f) + d[i + 1] * f
}

/// Which integral from zero of the linear-acceleration error: once (velocity, weight 1) or
/// twice (position, weight `t − u`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Integral {
    /// Velocity: `∫₀ᵗ L(u) du`.
    Once,
    /// Position: `∫₀ᵗ (t − u) L(u) du`.
    Twice,
}

/// The eigenvalues of `W^½ R W^½` at time `t` (s) for the unit structure function `d` at the
/// record's lags (sample rate `fs`), largest first: the [`KEPT`] largest, and the sum and the
/// sum of squares of the rest. The weights are `W_i = (t/J)(t − u_i)` for the position and
/// `t/J` for the velocity.
pub(crate) fn record_eigenvalues(
    d: &[f64],
    fs: f64,
    t: f64,
    integral: Integral,
) -> (Vec<f64>, f64, f64) {
    let j = NODES;
    let h = t / j as f64;
    let u: Vec<f64> = (0..j).map(|i| (i as f64 + 0.5) * h).collect();
    let w: Vec<f64> = u
        .iter()
        .map(|ui| match integral {
            Integral::Once => h.sqrt(),
            Integral::Twice => (h * (t - ui)).sqrt(),
        })
        .collect();
    let du: Vec<f64> = u.iter().map(|ui| d_at(d, ui * fs)).collect();
    let m = DMatrix::from_fn(j, j, |a, b| {
        let r = du[a] + du[b] - d_at(d, (u[a] - u[b]).abs() * fs);
        w[a] * r * w[b]
    });
    let mut ev: Vec<f64> = SymmetricEigen::new(m).eigenvalues.iter().copied().collect();
    ev.sort_by(|a, b| b.total_cmp(a));
    let rest = &ev[KEPT.min(ev.len())..];
    let (s1, s2) = rest.iter().fold((0.0, 0.0), |(a, b), v| (a + v, b + v * v));
    ev.truncate(KEPT);
    (ev, s1, s2)
}

/// A Gaussian of variance `var` plus `Σ κ_i Z_i²` plus the constant `shift`.
#[derive(Debug, Clone)]
pub(crate) struct GeneralisedChiSquare {
    pub var: f64,
    pub kappa: Vec<f64>,
    pub shift: f64,
}

impl GeneralisedChiSquare {
    #[cfg(test)]
    fn k(&self, s: f64) -> f64 {
        0.5 * self.var * s * s + self.shift * s
            - 0.5
                * self
                    .kappa
                    .iter()
                    .map(|k| (1.0 - 2.0 * k * s).ln())
                    .sum::<f64>()
    }

    #[cfg(test)]
    fn k1(&self, s: f64) -> f64 {
        self.var * s
            + self.shift
            + self
                .kappa
                .iter()
                .map(|k| k / (1.0 - 2.0 * k * s))
                .sum::<f64>()
    }

    #[cfg(test)]
    fn k2(&self, s: f64) -> f64 {
        self.var
            + self
                .kappa
                .iter()
                .map(|k| {
                    let d = 1.0 - 2.0 * k * s;
                    2.0 * k * k / (d * d)
                })
                .sum::<f64>()
    }

    /// Mean and standard deviation.
    fn moments(&self) -> (f64, f64) {
        let mean = self.shift + self.kappa.iter().sum::<f64>();
        let var = self.var + 2.0 * self.kappa.iter().map(|k| k * k).sum::<f64>();
        (mean, var.sqrt())
    }

    /// The saddle point ŝ with K'(ŝ) = x, inside the domain `1 − 2κs > 0`.
    #[cfg(test)]
    fn saddle(&self, x: f64) -> f64 {
        let hi = self
            .kappa
            .iter()
            .filter(|k| **k > 0.0)
            .map(|k| 0.5 / k)
            .fold(f64::INFINITY, f64::min);
        let lo = self
            .kappa
            .iter()
            .filter(|k| **k < 0.0)
            .map(|k| 0.5 / k)
            .fold(f64::NEG_INFINITY, f64::max);
        // K' is increasing: bisection on a bracket inside (lo, hi), Newton steps inside it.
        let (mut a, mut b) = (lo, hi);
        let mut s = 0.0;
        for _ in 0..200 {
            let f = self.k1(s) - x;
            if f > 0.0 {
                b = s;
            } else {
                a = s;
            }
            let step = f / self.k2(s);
            let mut next = s - step;
            if !(next > a && next < b && next.is_finite()) {
                next = match (a.is_finite(), b.is_finite()) {
                    (true, true) => 0.5 * (a + b),
                    (true, false) => a.abs().max(1.0 / self.moments().1) * 2.0 + a,
                    (false, true) => b - b.abs().max(1.0 / self.moments().1) * 2.0,
                    (false, false) => s - step,
                };
            }
            if (next - s).abs() <= 1e-13 * s.abs().max(1e-300) {
                return next;
            }
            s = next;
        }
        s
    }

    /// `P(p > x)` by the Lugannani–Rice formula (the normal approximation with skewness at
    /// the mean, where the formula's two terms cancel).
    #[cfg(test)]
    pub fn tail(&self, x: f64) -> f64 {
        let (mean, sd) = self.moments();
        if sd == 0.0 {
            return if x < mean { 1.0 } else { 0.0 };
        }
        if self.var == 0.0 {
            // Outside the support of a one-signed sum of chi-squares.
            if self.kappa.iter().all(|k| *k <= 0.0) && x >= self.shift {
                return 0.0;
            }
            if self.kappa.iter().all(|k| *k >= 0.0) && x <= self.shift {
                return 1.0;
            }
        }
        let z = (x - mean) / sd;
        const NEAR: f64 = 2e-3;
        if z.abs() < NEAR {
            // Near the mean the formula's two terms cancel: interpolate linearly between two
            // points either side.
            let (a, b) = (
                self.tail_lr(mean - NEAR * sd, -NEAR),
                self.tail_lr(mean + NEAR * sd, NEAR),
            );
            return (a + (b - a) * (z + NEAR) / (2.0 * NEAR)).clamp(0.0, 1.0);
        }
        self.tail_lr(x, z)
    }

    /// The Lugannani–Rice tail at `x`, `z` standard deviations from the mean.
    #[cfg(test)]
    fn tail_lr(&self, x: f64, z: f64) -> f64 {
        let s = self.saddle(x);
        let w2 = 2.0 * (s * x - self.k(s));
        let w = w2.max(0.0).sqrt().copysign(s);
        let u = s * self.k2(s).sqrt();
        if !(w.is_finite() && u.is_finite()) || w == 0.0 || u == 0.0 {
            return normal_sf(z);
        }
        let p = normal_sf(w) + normal_pdf(w) * (1.0 / u - 1.0 / w);
        p.clamp(0.0, 1.0)
    }

    /// The value b with `P(|p| ≤ b) = prob`.
    #[cfg(test)]
    pub fn abs_quantile(&self, prob: f64) -> f64 {
        let (mean, sd) = self.moments();
        if sd == 0.0 {
            return mean.abs();
        }
        let neg = GeneralisedChiSquare {
            var: self.var,
            kappa: self.kappa.iter().map(|k| -k).collect(),
            shift: -self.shift,
        };
        let beyond = |b: f64| self.tail(b) + neg.tail(b);
        let target = 1.0 - prob;
        // Bracket on a log scale, then bisect on log b.
        let scale = sd + mean.abs();
        let (mut lo, mut hi) = (scale * 1e-3, scale);
        while beyond(hi) > target && hi < scale * 1e12 {
            lo = hi;
            hi *= 4.0;
        }
        while beyond(lo) < target && lo > scale * 1e-12 {
            hi = lo;
            lo /= 4.0;
        }
        for _ in 0..60 {
            let mid = (lo * hi).sqrt();
            if beyond(mid) > target {
                lo = mid;
            } else {
                hi = mid;
            }
            if hi / lo - 1.0 < 1e-6 {
                break;
            }
        }
        (lo * hi).sqrt()
    }
}

#[cfg(test)]
fn normal_pdf(x: f64) -> f64 {
    (-0.5 * x * x).exp() / (2.0 * std::f64::consts::PI).sqrt()
}

/// `P(Z > x)` for a standard normal.
#[cfg(test)]
fn normal_sf(x: f64) -> f64 {
    0.5 * crate::stats::erfc(x / std::f64::consts::SQRT_2)
}

/// The record's part of the quadratic form at each output time: the [`KEPT`] largest
/// eigenvalues of `W^½ R W^½` and the sum and sum of squares of the rest.
pub(crate) type RecordEigen = Vec<(Vec<f64>, f64, f64)>;

/// [`record_eigenvalues`] at every time of `times` (in parallel).
pub(crate) fn record_eigen(d: &[f64], fs: f64, times: &[f64], integral: Integral) -> RecordEigen {
    use rayon::prelude::*;
    times
        .par_iter()
        .map(|&t| record_eigenvalues(d, fs, t, integral))
        .collect()
}

/// The bounds of |error| per linear axis at the output times from [`bounds`].
#[derive(Debug, Clone, Default)]
pub(crate) struct Quantiles {
    /// The median.
    pub p50: [Vec<f64>; 3],
    /// The 95 % point.
    pub p95: [Vec<f64>; 3],
}

/// Below this share of the position variance the leakage is taken as Gaussian (its excess
/// kurtosis scales with the share squared).
const GAUSSIAN_SHARE: f64 = 1e-4;

/// The 50 % and 95 % bounds of |position error| per linear axis at the output times, the
/// leakage included: `direct_var[k][i]` the direct part's variance, `mu[k]` the nonzero
/// eigenvalues of `C^½M_kC^½` (absolute: times the angular-velocity error's scale), `eig`
/// the record's part ([`record_eigen`]). Axes with the same inputs are computed once.
pub(crate) fn bounds(eig: &RecordEigen, direct_var: [&[f64]; 3], mu: &[Vec<f64>; 3]) -> Quantiles {
    let mut out = Quantiles::default();
    // Newton starts from the previous time's quantiles in units of the standard deviation
    // (they move slowly along the output times), the Gaussian's at first.
    let mut start = [[super::MEDIAN_ABS_NORMAL, super::P95_FACTOR]; 3];
    for (i, e) in eig.iter().enumerate() {
        for k in 0..3 {
            if let Some(j) = same_axis(direct_var, mu, i, k) {
                let (a, b) = (out.p50[j][i], out.p95[j][i]);
                out.p50[k].push(a);
                out.p95[k].push(b);
                continue;
            }
            let at = At::new(e, direct_var[k][i], &mu[k]);
            let (p50, p95) = at.quantiles(start[k], true);
            if at.sd > 0.0 {
                start[k] = [p50 / at.sd, p95 / at.sd];
            }
            out.p50[k].push(p50);
            out.p95[k].push(p95);
        }
    }
    out
}

/// The first earlier axis whose inputs at time `i` equal axis `k`'s (computed once).
fn same_axis(direct_var: [&[f64]; 3], mu: &[Vec<f64>; 3], i: usize, k: usize) -> Option<usize> {
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * a.abs().max(b.abs());
    (0..k).find(|&j| {
        mu[j].len() == mu[k].len()
            && mu[j].iter().zip(&mu[k]).all(|(a, b)| close(*a, *b))
            && close(direct_var[j][i], direct_var[k][i])
    })
}

/// The distribution of one axis at one time.
struct At<'a> {
    dist: GeneralisedChiSquare,
    mean: f64,
    sd: f64,
    direct_var: f64,
    ev: &'a [f64],
    rest_sq: f64,
    /// `m` of a pair `±m` (the cube).
    pair: Option<f64>,
}

impl<'a> At<'a> {
    fn new(e: &'a (Vec<f64>, f64, f64), direct_var: f64, mu: &[f64]) -> Self {
        let (ev, s1, s2) = e;
        let mut kappa = Vec::with_capacity(mu.len() * ev.len());
        let (mut var, mut shift) = (direct_var, 0.0);
        for &m in mu {
            kappa.extend(ev.iter().map(|l| m * l));
            shift += m * s1;
            var += 2.0 * m * m * s2;
        }
        let dist = GeneralisedChiSquare { var, kappa, shift };
        let (mean, sd) = dist.moments();
        let pair = match mu {
            [a, b] if (a + b).abs() <= 1e-9 * b.abs() => Some(*b),
            _ => None,
        };
        At {
            dist,
            mean,
            sd,
            direct_var,
            ev,
            rest_sq: *s2,
            pair,
        }
    }

    /// An upper bound of the 95 % point (Chebyshev: `P(|p − mean| ≥ √20·sd) ≤ 1/20`).
    fn p95_at_most(&self) -> f64 {
        self.mean.abs() + 20f64.sqrt() * self.sd
    }

    /// The median (when `median`, else 0) and the 95 % point, Newton from `start` (in
    /// standard deviations).
    fn quantiles(&self, start: [f64; 2], median: bool) -> (f64, f64) {
        let sd = self.sd;
        let leak_var = sd * sd - self.direct_var;
        if leak_var <= GAUSSIAN_SHARE * sd * sd && self.mean.abs() <= 1e-3 * sd {
            return (super::MEDIAN_ABS_NORMAL * sd, super::P95_FACTOR * sd);
        }
        let both = |cdf: &dyn Fn(f64, f64) -> f64| {
            let p50 = if median { cdf(0.5, start[0] * sd) } else { 0.0 };
            (p50, cdf(0.95, start[1] * sd))
        };
        match self.pair {
            Some(m) => {
                let cdf = MixtureCdf::new(self.direct_var, m, self.ev, self.rest_sq);
                both(&|p, s| cdf.quantile(p, s))
            }
            None => {
                let cdf = AbsCdf::new(&self.dist);
                both(&|p, s| cdf.quantile(p, s))
            }
        }
    }
}

/// The first time the 95 % point of axis k reaches `level`, as
/// [`super::crossing_time_s`] of [`bounds`]'s `p95` gives it (to rounding), computing the
/// quantile only from the first time its Chebyshev bound reaches the level (before that it
/// cannot have): what a trade study's summary needs.
pub(crate) fn first_crossing(
    eig: &RecordEigen,
    direct_var: [&[f64]; 3],
    mu: &[Vec<f64>; 3],
    time_s: &[f64],
    level: f64,
) -> [Option<f64>; 3] {
    let mut out = [None; 3];
    for k in 0..3 {
        if let Some(j) =
            (0..k).find(|&j| (0..eig.len()).all(|i| same_axis(direct_var, mu, i, k) == Some(j)))
        {
            out[k] = out[j];
            continue;
        }
        let mut start = [super::MEDIAN_ABS_NORMAL, super::P95_FACTOR];
        let mut prev: Option<f64> = None;
        for (i, e) in eig.iter().enumerate() {
            let at = At::new(e, direct_var[k][i], &mu[k]);
            if at.p95_at_most() < level {
                prev = None;
                continue;
            }
            let p95 = at.quantiles(start, false).1;
            if at.sd > 0.0 {
                start[1] = p95 / at.sd;
            }
            if p95 >= level {
                out[k] = Some(if i == 0 {
                    time_s[0]
                } else {
                    let v0 = prev.unwrap_or_else(|| {
                        let a0 = At::new(&eig[i - 1], direct_var[k][i - 1], &mu[k]);
                        a0.quantiles(start, false).1
                    });
                    let (t0, t1) = (time_s[i - 1], time_s[i]);
                    t0 + (level - v0) / (p95 - v0) * (t1 - t0)
                });
                break;
            }
            prev = Some(p95);
        }
    }
    out
}

/// `P(|p| ≤ b)` of a [`GeneralisedChiSquare`] by inversion of its characteristic function
/// (Gil-Pelaez), on nodes fixed for every `b` up to the 95 % point's Chebyshev bound `√20·sd`:
/// `P = Σ_k a_k sin(b t_k)`, `a_k = (2/π) w_k |φ(t_k)| cos θ(t_k)/t_k`, with
/// `ln|φ| = −σ²t²/2 − ¼Σ ln(1 + 4κ²t²)` and `θ = shift·t + ½Σ atan(2κt)`, 8-point
/// Gauss–Legendre panels of at most 1.2 rad of `bt`, up to where `|φ| < 1e-7`.
struct AbsCdf {
    t: Vec<f64>,
    a: Vec<f64>,
    b_max: f64,
}

impl AbsCdf {
    fn new(d: &GeneralisedChiSquare) -> Self {
        let (mean, sd) = d.moments();
        let b_max = 20f64.sqrt() * sd + mean.abs();
        let width = (1.2 / b_max).min(0.5 / sd);
        let ln_phi = |t: f64| {
            -0.5 * d.var * t * t
                - 0.25
                    * d.kappa
                        .iter()
                        .map(|k| (4.0 * k * k * t * t).ln_1p())
                        .sum::<f64>()
        };
        let theta =
            |t: f64| d.shift * t + 0.5 * d.kappa.iter().map(|k| (2.0 * k * t).atan()).sum::<f64>();
        let (x, w) = crate::quad::gl8_rule();
        let (mut t, mut a) = (Vec::new(), Vec::new());
        let mut t0 = 0.0;
        for _ in 0..20_000 {
            let t1 = t0 + width;
            let (c, m) = (0.5 * width, 0.5 * (t0 + t1));
            for (xi, wi) in x.iter().zip(w) {
                let tk = c * xi + m;
                t.push(tk);
                a.push(
                    2.0 / std::f64::consts::PI * wi * c * ln_phi(tk).exp() * theta(tk).cos() / tk,
                );
            }
            t0 = t1;
            if ln_phi(t0) < -16.0 {
                break;
            }
        }
        AbsCdf { t, a, b_max }
    }

    fn cdf_pdf(&self, b: f64) -> (f64, f64) {
        let (mut c, mut p) = (0.0, 0.0);
        for (tk, ak) in self.t.iter().zip(&self.a) {
            let (s, co) = (b * tk).sin_cos();
            c += ak * s;
            p += ak * tk * co;
        }
        (c, p)
    }

    /// The b with `P(|p| ≤ b) = prob` (prob ≤ 0.95).
    fn quantile(&self, prob: f64, start: f64) -> f64 {
        newton_quantile(|b| self.cdf_pdf(b), self.b_max, prob, start)
    }
}

/// `P(|p| ≤ b)` when the quadratic form comes in pairs `±κ_j` (the cube: `M_k` couples two
/// axes, `eig(C^½M_kC^½) = ±m`). `κ(U² − V²) = 2κZ₁Z₂` is Gaussian given `Z₁`; the largest
/// pair is conditioned on its `Z₁` and the rest (the direct part, the other pairs and the
/// eigenvalues beyond the kept ones) is taken as Gaussian with its variance, so
/// `P(|p| ≤ b) = E[erf(b/√(2S))]`, `S = σ_rest² + 4κ₁²Z₁²`, integrated over `Z₁ ≥ 0` by 4-point
/// Gauss–Legendre panels graded from the width `√(σ_rest²/4κ₁²)` of the peak at 0. No
/// characteristic function, so no slow tail: ~30–70 error functions per evaluation (4-point panels give the 8-point ones' quantiles to 0.1 %). Against
/// [`AbsCdf`] on white noise, Gaussian- to leakage-dominated: within 0.33 % (tested).
struct MixtureCdf {
    /// `1/√(2S)` at the nodes.
    r: Vec<f64>,
    /// The nodes' weights.
    w: Vec<f64>,
    /// The weights of the density, `2w·r/√π`.
    wp: Vec<f64>,
    b_max: f64,
}

impl MixtureCdf {
    fn new(direct_var: f64, m: f64, ev: &[f64], rest_sq: f64) -> Self {
        let four_m2 = 4.0 * m * m;
        let total: f64 = ev.iter().map(|l| l * l).sum::<f64>() + rest_sq;
        let var = direct_var + four_m2 * total;
        // The largest pair conditioned on its Z₁; the rest Gaussian by its variance.
        let c = four_m2 * ev[0] * ev[0];
        // Summed, not `var − c`: leakage-dominated, that difference would cancel.
        let base = direct_var + four_m2 * (ev[1..].iter().map(|l| l * l).sum::<f64>() + rest_sq);
        // E over Z₁ ~ N(0, 1), z ≥ 0 (doubled): graded Gauss–Legendre panels from the
        // width √(base/c) of the peak at z = 0 out to z = 8.
        let (x, wx) = crate::quad::gl4_rule();
        let mut edges = vec![0.0];
        // The first width rounded down to a power of two, so that the layout (and so the
        // rule's error) is the same for inputs equal but for rounding, as a prepared budget at
        // noise scale k and a fresh one of the scaled model.
        let mut h = 2f64.powi((base / c).sqrt().clamp(1e-4, 1.0).log2().floor() as i32);
        while *edges.last().unwrap() < 8.0 {
            let next = (edges.last().unwrap() + h).min(8.0);
            edges.push(next);
            h *= 2.0;
        }
        let (mut s, mut w) = (Vec::new(), Vec::new());
        for e in edges.windows(2) {
            let (hw, mid) = (0.5 * (e[1] - e[0]), 0.5 * (e[0] + e[1]));
            for (xi, wi) in x.iter().zip(wx) {
                let z = mid + hw * xi;
                s.push(base + c * z * z);
                w.push(2.0 * wi * hw * (-0.5 * z * z).exp() / (2.0 * std::f64::consts::PI).sqrt());
            }
        }
        let r: Vec<f64> = s.iter().map(|si| 1.0 / (2.0 * si).sqrt()).collect();
        let wp = r
            .iter()
            .zip(&w)
            .map(|(ri, wi)| wi * 2.0 * ri / std::f64::consts::PI.sqrt())
            .collect();
        MixtureCdf {
            r,
            w,
            wp,
            b_max: 20f64.sqrt() * var.sqrt(),
        }
    }

    fn cdf_pdf(&self, b: f64) -> (f64, f64) {
        let (mut c, mut p) = (0.0, 0.0);
        for ((ri, wi), wpi) in self.r.iter().zip(&self.w).zip(&self.wp) {
            let x = b * ri;
            c += wi * libm::erf(x);
            p += wpi * (-x * x).exp();
        }
        (c, p)
    }

    fn quantile(&self, prob: f64, start: f64) -> f64 {
        newton_quantile(|b| self.cdf_pdf(b), self.b_max, prob, start)
    }
}

/// The b in `(0, b_max)` with `cdf(b) = prob`, by Newton steps kept inside a bracket.
// An exact hit of the target is the root (comparing it with a margin would stop early).
#[allow(clippy::float_cmp)]
fn newton_quantile(cdf_pdf: impl Fn(f64) -> (f64, f64), b_max: f64, prob: f64, start: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, b_max);
    let mut b = if start > 0.0 && start < hi {
        start
    } else {
        0.5 * hi
    };
    for _ in 0..100 {
        let (c, p) = cdf_pdf(b);
        if c == prob {
            return b;
        }
        if c < prob {
            lo = b;
        } else {
            hi = b;
        }
        let mut next = b - (c - prob) / p;
        if !(next > lo && next < hi && next.is_finite()) {
            next = 0.5 * (lo + hi);
        }
        // Newton converges quadratically: after a step of 1e-8·b the error of `next` is
        // ~1e-16·b, to rounding (a prepared budget at noise scale k and a fresh one of the
        // scaled model agree to 1e-12, tested). A bisection step is not trusted so.
        let newton = next != 0.5 * (lo + hi);
        if (newton && (next - b).abs() <= 1e-8 * b) || hi - lo <= 1e-15 * hi {
            return next;
        }
        b = next;
    }
    b
}

/// The nonzero eigenvalues of `C^½M_kC^½` per linear axis of the estimator `est`, times `gain`
/// (the angular-velocity error's covariance is `C` times `gain·R`, R of the unit structure
/// function: `gain = k²·scale`).
pub(crate) fn design_eigenvalues(
    est: &crate::geometry::Estimator,
    c: &[[f64; 3]; 3],
    gain: f64,
) -> [Vec<f64>; 3] {
    let c = nalgebra::Matrix3::from_fn(|i, j| c[i][j]);
    let ce = SymmetricEigen::new(c);
    let sqrt_c = ce.eigenvectors
        * nalgebra::Matrix3::from_diagonal(&ce.eigenvalues.map(|v| v.max(0.0).sqrt()))
        * ce.eigenvectors.transpose();
    std::array::from_fn(|k| {
        if !est.has_quadratic(k) {
            return Vec::new();
        }
        let m = nalgebra::Matrix3::from_fn(|i, j| est.quadratic[k][i][j]);
        let s = sqrt_c * m * sqrt_c;
        let s = 0.5 * (s + s.transpose());
        let ev = SymmetricEigen::new(s).eigenvalues;
        let largest = ev.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        // Round-off zeros (the cube's third eigenvalue) are dropped.
        let mut v: Vec<f64> = ev
            .iter()
            .filter(|v| v.abs() > 1e-12 * largest)
            .map(|v| v * gain)
            .collect();
        v.sort_by(f64::total_cmp);
        v
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chi_square_quantiles() {
        // κ all equal: κ·χ²_k, whose quantiles are exact.
        for k in [1usize, 2, 6, 20] {
            for prob in [0.5, 0.95] {
                let g = GeneralisedChiSquare {
                    var: 0.0,
                    kappa: vec![2.0; k],
                    shift: 0.0,
                };
                let b = g.abs_quantile(prob);
                let exact = 2.0 * crate::allan::confidence::chi2_quantile(prob, k as f64);
                // The saddle point's known weak spot is one degree of freedom near its mode
                // (measured −4.9 % at the median); elsewhere ≤ 0.5 % (measured ≤ 0.21 %).
                let tol = if k == 1 && prob < 0.9 { 0.06 } else { 0.005 };
                assert!(
                    (b / exact - 1.0).abs() < tol,
                    "k {k} prob {prob}: {b} vs {exact}"
                );
                let e = AbsCdf::new(&g).quantile(prob, 0.0);
                assert!(
                    (e / exact - 1.0).abs() < 1e-3,
                    "exact, k {k} prob {prob}: {e} vs {exact}"
                );
            }
        }
    }

    #[test]
    fn gaussian_quantiles() {
        let g = GeneralisedChiSquare {
            var: 4.0,
            kappa: vec![],
            shift: 0.0,
        };
        assert!((g.abs_quantile(0.95) / (2.0 * 1.959_963_984_540_054) - 1.0).abs() < 1e-5);
        assert!((g.abs_quantile(0.5) / (2.0 * 0.674_489_750_196_081_7) - 1.0).abs() < 1e-5);
    }

    #[test]
    fn product_of_normals() {
        // Z1·Z2 = (U² − V²)/2 with U, V iid N(0, 1): P(|Z1 Z2| > b) = (2/π)∫_b^∞ K₀.
        let g = GeneralisedChiSquare {
            var: 0.0,
            kappa: vec![0.5, -0.5],
            shift: 0.0,
        };
        // Monte Carlo of the product by a fixed quasi-random grid of Gaussian pairs.
        let n = 2000;
        let q = |i: usize| {
            let p = (i as f64 + 0.5) / n as f64;
            crate::allan::confidence::chi2_quantile(p, 1.0).sqrt()
        };
        let mut prods = Vec::with_capacity(n * n);
        for i in 0..n {
            for j in 0..n {
                prods.push(q(i) * q(j));
            }
        }
        prods.sort_by(f64::total_cmp);
        // The saddle point's tail is good at the 95 % level (measured 1.2 %); at the median,
        // next to the density's logarithmic peak at 0, it is 19 % high (0.436 against 0.365).
        // The characteristic function's inversion holds both (the grid of 2000² products
        // resolves the quantiles to ~1e-3).
        for prob in [0.5, 0.95] {
            let mc = prods[(prob * prods.len() as f64) as usize];
            let e = AbsCdf::new(&g).quantile(prob, 0.0);
            assert!((e / mc - 1.0).abs() < 5e-3, "exact {prob}: {e} vs {mc}");
        }
        let mc95 = prods[(0.95 * prods.len() as f64) as usize];
        assert!((g.abs_quantile(0.95) / mc95 - 1.0).abs() < 0.02);
        let mc50 = prods[prods.len() / 2];
        assert!(
            g.abs_quantile(0.5) / mc50 > 1.1,
            "the saddle point's median is off here"
        );
    }

    #[test]
    fn pair_mixture_matches_the_inversion() {
        // White angular acceleration at the end of a 1024-sample record, from Gaussian- to
        // leakage-dominated: the pairs' Gaussian mixture against the characteristic function.
        let fs = 1.0;
        let d: Vec<f64> = (0..1024).map(|i| 0.5 * i as f64 / fs).collect();
        let mut worst = 0.0f64;
        for t in [30.0, 300.0, 1023.0] {
            let (ev, s1, s2) = record_eigenvalues(&d, fs, t, Integral::Twice);
            let _ = s1;
            for direct in [0.0, 0.1, 1.0, 10.0] {
                let m = 1.0;
                let var = direct * ev[0] * ev[0];
                let mut kappa = Vec::new();
                for l in &ev {
                    kappa.push(m * l);
                    kappa.push(-m * l);
                }
                let g = GeneralisedChiSquare {
                    var: var + 4.0 * m * m * s2,
                    kappa,
                    shift: 0.0,
                };
                let inv = AbsCdf::new(&g);
                let mix = MixtureCdf::new(var, m, &ev, s2);
                for prob in [0.5, 0.95] {
                    let (a, b) = (inv.quantile(prob, 0.0), mix.quantile(prob, 0.0));
                    worst = worst.max((b / a - 1.0).abs());
                    assert!(
                        (b / a - 1.0).abs() < 5e-3,
                        "t {t} direct {direct} {prob}: {b} vs {a}"
                    );
                }
            }
        }
        eprintln!("pair mixture against the inversion: at most {worst:.2e}");
    }

    #[test]
    fn white_noise_eigenvalues_converge() {
        // White angular acceleration: D(τ) = τ/2 per unit (Var Ω = τ): R = min(u, v).
        let fs = 10.0;
        let d: Vec<f64> = (0..20_000).map(|i| 0.5 * i as f64 / fs).collect();
        let (ev, s1, _) = record_eigenvalues(&d, fs, 100.0, Integral::Twice);
        // Σλ = Σ W_i R(u_i, u_i) → ∫₀ᵗ (t − u)u du = t³/6.
        let total: f64 = ev.iter().sum::<f64>() + s1;
        assert!(
            (total / (100f64.powi(3) / 6.0) - 1.0).abs() < 1e-3,
            "{total}"
        );
        // The velocity's: Σλ → ∫₀ᵗ u du = t²/2; and Σλ² → ∫∫ min(u, v)² du dv = t⁴/6 (the
        // midpoint rule's error O(1/J²) with J = 24: within 1e-3).
        let (ev, s1, s2) = record_eigenvalues(&d, fs, 100.0, Integral::Once);
        let total: f64 = ev.iter().sum::<f64>() + s1;
        assert!((total / (1e4 / 2.0) - 1.0).abs() < 1e-3, "{total}");
        let sq: f64 = ev.iter().map(|l| l * l).sum::<f64>() + s2;
        assert!((sq / (1e8 / 6.0) - 1.0).abs() < 1e-3, "{sq}");
    }
}

/// The range (lo, hi) of predicted / simulated median and 95 % bound (each within 10 %, as
/// the issue asks) over the output times from `from_s`, against the simulated percentiles
/// averaged over the three axes (the cube's are alike: their standard error is then ≈ 2 %).
#[cfg(test)]
fn ratio_ranges(
    time_s: &[f64],
    predicted: [&[f64]; 2],
    simulated: [&crate::Axes<Vec<f64>>; 2],
    from_s: f64,
    what: &str,
) -> ([f64; 2], [f64; 2]) {
    let mean3 = |v: &crate::Axes<Vec<f64>>, i: usize| (v.x[i] + v.y[i] + v.z[i]) / 3.0;
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [0.0f64; 2]);
    for (i, t) in time_s.iter().enumerate().filter(|(_, t)| **t >= from_s) {
        for q in 0..2 {
            let r = predicted[q][i] / mean3(simulated[q], i);
            lo[q] = lo[q].min(r);
            hi[q] = hi[q].max(r);
            assert!(
                (r - 1.0).abs() <= 0.10,
                "{what} t {t}: p{} ratio {r}",
                [50, 95][q]
            );
        }
    }
    (lo, hi)
}

/// The budget's position and velocity bounds against the simulator's (both checked with
/// [`ratio_ranges`] from `from_s`), printed; returns the ranges (position, velocity).
#[cfg(test)]
fn check_budget(
    budget: &crate::NoiseBudget,
    sim: &crate::simulate::SimulationReport,
    from_s: f64,
    what: &str,
) -> [([f64; 2], [f64; 2]); 2] {
    assert!(budget.position_error_includes_leakage);
    let t = &budget.time_s;
    let pos = ratio_ranges(
        t,
        [
            &budget.position_error_p50_m.x,
            &budget.position_error_p95_m.x,
        ],
        [&sim.position_error_p50_m, &sim.position_error_p95_m],
        from_s,
        &format!("{what} position"),
    );
    let (v50, v95) = (
        budget.velocity_error_p50_m_s.as_ref().unwrap(),
        budget.velocity_error_p95_m_s.as_ref().unwrap(),
    );
    let vel = ratio_ranges(
        t,
        [&v50.x, &v95.x],
        [&sim.velocity_error_p50_m_s, &sim.velocity_error_p95_m_s],
        from_s,
        &format!("{what} velocity"),
    );
    for (name, (lo, hi)) in [("position", pos), ("velocity", vel)] {
        eprintln!(
            "{what} {name}: p50 {:.3}–{:.3}, p95 {:.3}–{:.3} of the simulated from {from_s} s",
            lo[0], hi[0], lo[1], hi[1]
        );
    }
    [pos, vel]
}

#[cfg(test)]
mod against_the_simulator {
    use crate::{AccelerometerModel, Record, Scenario, SensorArray};

    /// The white leakage case of issue 24 (ASD 1e-2 m/s²/√Hz, 1 Hz, 1024 s, the cube at
    /// rest) against 2000 simulated runs (seed 7), from 7 s to 1023 s, position and velocity,
    /// every output time within 10 %. The simulated percentiles' errors are correlated across
    /// the axes (they share the angular-velocity error) and the times (the same runs): with seed
    /// 7 the predicted median is 1.04–1.09× the simulated late in the record, with 8000 runs of
    /// seeds 11 and 12 0.97–1.04× (`GFINS_RUNS=8000 GFINS_SEED=11 cargo test --release --lib
    /// white_leakage_case -- --nocapture`).
    /// At 1 s (one sample) the direct part's continuous double integral is 1.33× the
    /// simulator's sampled one, in the Gaussian bound as well (not this module's).
    #[test]
    fn white_leakage_case() {
        let model = AccelerometerModel::white(1e-2).unwrap();
        let record = Record::new(1.0, 1024.0).unwrap();
        let pred = super::super::Predictor::new(&model, &Scenario::new(record)).unwrap();
        let array = SensorArray::cube(0.25).unwrap();
        let mut sim_settings = crate::simulate::SimulationSettings::new(record);
        sim_settings.runs = std::env::var("GFINS_RUNS").map_or(2000, |v| v.parse().unwrap());
        sim_settings.seed = std::env::var("GFINS_SEED").map_or(7, |v| v.parse().unwrap());
        let sim = crate::simulate::simulate(&model, &array, &sim_settings, &|_| {}).unwrap();
        let budget = pred.budget(&array).unwrap();
        super::check_budget(&budget, &sim, 7.0, "white");
        assert!(budget.time_s.iter().filter(|t| **t >= 7.0).count() > 40);
        // The Gaussian part alone is far below at the end of the record.
        let last = budget.time_s.len() - 1;
        assert!(
            budget.position_error_direct_p95_m.x[last] * 50.0 < budget.position_error_p95_m.x[last]
        );
        let from = budget
            .position_error_non_gaussian_from_s
            .x
            .expect("non-Gaussian");
        eprintln!("white: position non-Gaussian from {from} s");
        super::non_gaussian_time_matches(&budget, &sim, from, 7.0);
    }
}

/// The simulated tail ratio p95/p50 of |position error| (the three axes' mean percentiles)
/// against the Gaussian's 2.906 around the predicted onset `from`: within 10 % + 6 % (twice
/// the ratio's standard error, 3 % from the percentiles' 2 %) at the times from `from_s`
/// before it, beyond 10 % − 6 % at the first time the predicted ratio is 20 % off.
#[cfg(test)]
fn non_gaussian_time_matches(
    budget: &crate::NoiseBudget,
    sim: &crate::simulate::SimulationReport,
    from: f64,
    from_s: f64,
) {
    let gaussian = super::P95_FACTOR / super::MEDIAN_ABS_NORMAL;
    let mean3 = |v: &crate::Axes<Vec<f64>>, i: usize| (v.x[i] + v.y[i] + v.z[i]) / 3.0;
    let mut after = None;
    for (i, &t) in budget.time_s.iter().enumerate() {
        let sim_ratio =
            mean3(&sim.position_error_p95_m, i) / mean3(&sim.position_error_p50_m, i) / gaussian;
        let pred_ratio =
            budget.position_error_p95_m.x[i] / budget.position_error_p50_m.x[i] / gaussian;
        if t < from && t >= from_s {
            assert!((sim_ratio - 1.0).abs() < 0.16, "t {t}: {sim_ratio}");
        }
        if after.is_none() && (pred_ratio - 1.0).abs() > 0.2 {
            after = Some(t);
            assert!((sim_ratio - 1.0).abs() > 0.04, "t {t}: {sim_ratio}");
        }
        if std::env::var_os("GFINS_TAIL_RATIOS").is_some() {
            eprintln!("t {t}: tail ratio / Gaussian's, predicted {pred_ratio:.3}, simulated {sim_ratio:.3}");
        }
    }
    assert!(after.is_some());
}

#[cfg(test)]
mod summary {
    use crate::{AccelerometerModel, Record, Scenario, SensorArray};

    /// A trade study's summary computes the 95 % position bound only around its 1 m crossing
    /// (`first_crossing`); it gives the budget's crossing time, which uses the whole curve, to
    /// 1e-12 for designs crossing early, late (leakage-dominated) and never.
    #[test]
    fn reaching_1m_equals_the_budget() {
        let model = AccelerometerModel::white(1e-2).unwrap();
        let record = Record::new(1.0, 1024.0).unwrap();
        let pred = super::super::Predictor::new(&model, &Scenario::new(record)).unwrap();
        let mut reached = 0;
        for half in [0.1, 0.25, 1.0] {
            let array = SensorArray::cube(half).unwrap();
            for k in [1e-3, 0.03, 0.3, 1.0, 3.0] {
                let b = pred.budget_scaled(&array, k).unwrap();
                let s = pred.summary(&array, k).unwrap();
                for a in 0..3 {
                    match (
                        b.position_error_p95_reaches_1m_s.get(a),
                        s.position_error_p95_reaches_1m_s.get(a),
                    ) {
                        (Some(x), Some(y)) => {
                            reached += 1;
                            assert!((x - y).abs() <= 1e-12 * x, "ℓ {half} k {k}: {x} vs {y}");
                        }
                        (None, None) => {}
                        other => panic!("ℓ {half} k {k}: {other:?}"),
                    }
                }
            }
        }
        assert!(reached >= 30, "{reached}");
    }
}

#[cfg(test)]
mod paper_records {
    use crate::{Record, Scenario, SensorArray};

    /// The paper's HF and LF records against 1000 simulated runs (seed 1), position and
    /// velocity, every output time within 10 % (the simulated percentiles averaged over the
    /// three axes). Long (≈ 1 min, not in CI):
    /// `cargo test --release --lib paper_records -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn hf_and_lf() {
        for name in ["hf", "lf"] {
            let model = crate::input::model_file::load_model(std::path::Path::new(name)).unwrap();
            let record: Record = model.record().unwrap();
            let pred = super::super::Predictor::new(&model, &Scenario::new(record)).unwrap();
            let array = SensorArray::cube(0.25).unwrap();
            let t0 = std::time::Instant::now();
            let _ = pred.prepared(0).integral_eigen().unwrap();
            let t1 = std::time::Instant::now();
            let budget = pred.budget(&array).unwrap();
            let t2 = std::time::Instant::now();

            eprintln!(
                "{name}: the record's eigenvalues (velocity and position) {:?}, a budget then {:?}",
                t1 - t0,
                t2 - t1
            );
            let mut s = crate::simulate::SimulationSettings::new(record);
            s.runs = 1000;
            s.seed = 1;
            let sim = crate::simulate::simulate(&model, &array, &s, &|_| {}).unwrap();
            super::check_budget(&budget, &sim, 0.0, name);
            let from = budget
                .position_error_non_gaussian_from_s
                .x
                .expect("non-Gaussian");
            super::non_gaussian_time_matches(&budget, &sim, from, 0.0);
            let mean3 = |v: &crate::Axes<Vec<f64>>, i: usize| (v.x[i] + v.y[i] + v.z[i]) / 3.0;
            let last = budget.time_s.len() - 1;
            eprintln!(
                "{name}: Gaussian part's p95 at the end {:.3} of the simulated; non-Gaussian from {:?} s (position), {:?} s (velocity)",
                budget.position_error_direct_p95_m.x[last] / mean3(&sim.position_error_p95_m, last),
                budget.position_error_non_gaussian_from_s.x,
                budget.velocity_error_non_gaussian_from_s.as_ref().unwrap().x,
            );
        }
    }
}
