//! The vertical position error on Earth with its second-order tilt term (theory.md §13.3).
//!
//! A navigator resolving the measured specific force through its tilted attitude reads
//! `g cos θ` on the vertical: an acceleration error `−(g/2)(θx² + θy²) + O(θ⁴)`, fed through the
//! vertical channel `z̈ = κ²z + b` from rest (κ² = 2g/R with the Schuler loop, 0 flat), whose
//! response at t to an impulse at u is `k(t − u) = sinh(κ(t − u))/κ` (`t − u` flat):
//!
//! ```text
//! z(t) = X(t) + Q(t),   Q(t) = −(g/2) Σ_{a = x, y} ∫₀ᵗ k(t − u) θ_a(u)² du,
//! ```
//!
//! X the linear analysis' Gaussian vertical error, θ the Gaussian tilt, taken as independent
//! (exact when the linear rows' gains are orthogonal to the angular ones', as for the cube).
//! θ is the integral of the angular-velocity error ω plus the initial errors `θ₀ + δω·u`. With
//! `E[ω_a(s)ω_b(s')] = Σ_sources c_ab·R(s, s')`, `R(s, s') = D(s) + D(s') − D(|s − s'|)` (D the
//! unit structure function of [`super::structure`]):
//!
//! ```text
//! E[θ_a(u)θ_b(v)] = Σ c_ab·[v·D₁(u) + u·D₁(v) − D₂(u) − D₂(v) + D₂(|u − v|)]
//!                   + δ_ab·(σ_θ₀² + σ_ω₀²·u·v),     D₁ = ∫₀ D,  D₂ = ∫₀ D₁,
//! ```
//!
//! D₁ and D₂ exact for D linear between the record's lags (without a structure function —
//! records beyond 2^20 samples, or the stationary leakage — the shape of white angular
//! acceleration, `D(s) ∝ s`). On J = [`NODES`] midpoint nodes `u_i = (i + ½)t/J` with weights
//! `W_i = (t/J)·k(t − u_i)`, `Q = −(g/2)·θᵀ(I₂ ⊗ W)θ`: a generalised chi-square whose
//! eigenvalues are `−(g/2)·eig(W^½ Σ W^½)`, Σ the tilt covariance at the nodes. Two
//! adjustments tie it to the engine: Σ's diagonal is scaled to the engine's tilt variance (the
//! orientation bound; on a flat Earth the factor is 1 to rounding, with the Schuler loop it
//! carries the velocity error's feedback on the tilt), and the eigenvalues are scaled so that
//! their sum is the mean computed on a fine grid ([`crate::navigation::vertical_tilt_mean_m`];
//! the midpoint rule's O(1/J²)).
//!
//! With the Schuler loop the indicated position moves on the sphere, and the altitude's
//! equation has the centripetal acceleration of the horizontal velocity error,
//! `+(δv_x² + δv_y²)/R`: at t its mean is about `0.3·g t²/R` of the tilt term's (white angular
//! acceleration), 10 % at 470 s, measured 24 % at 1000 s on the white cube. From
//! `g t²/R ≥` [`CENTRIPETAL_FROM`] both are one quadratic form in the joint Gaussian
//! `(θ_y, δv_x)`, `(θ_x, δv_y)` at the nodes: the Schuler responses to ω, `cos ω_s τ` for the
//! tilt and `g sin(ω_s τ)/ω_s` for the velocity (module [`crate::navigation`]; the linear
//! acceleration's part of δv is left out), on [`SUB`] sub-cells per node, `Σ = K R Kᵀ`, and
//! the eigenvalues of `Λ^½VᵀMVΛ^½` (Σ = VΛVᵀ, M the form's diagonal weights `−(g/2)W_i` and
//! `W_i/R`), of both signs. The mean (`position_error_mean_m`) is then the two terms'.
//!
//! A prepared engine answers many designs over one record (a sweep): the matrices per unit c —
//! the flat path's tilt covariance of each source at the nodes, the Schuler path's `K R Kᵀ` —
//! depend on the time, the record and navigation only and are kept per spectrum
//! ([`ShapeMemo`], exact); and the form's eigenvalues per unit of the tilt term's mean (its
//! shape) are kept under the design's inputs divided by its scale `Σ (c_xx + c_yy)` and rounded
//! to 44 bits ([`Context::normalised`]), computed from those rounded inputs, so that designs
//! differing only in scale share one eigenproblem and no answer depends on the order of the
//! designs (3e-14 of rounding in the inputs; 1.2e-13 measured in the outputs).
//!
//! The quantiles of |z|: the eigenvalues of at least [`KEPT_SHARE`] of the standard deviation
//! (at most [`KEPT_MAX`]; a pair of equal ones as one χ²₂) enter as the exact masses of their
//! scaled χ² laws on [`CELLS`] cells, convolved by FFT with the rest and X as one Gaussian of
//! their mean and variance. A Fourier inversion of the characteristic function, as for the
//! leakage ([`super::position_distribution`]), would converge slowly here: the tilt's form is
//! one-signed and dominated by two eigenvalues, so |φ| falls only as 1/t.

use nalgebra::{DMatrix, SymmetricEigen};
use rayon::prelude::*;
use realfft::num_complex::Complex;

use super::{IntegralBounds, MEDIAN_ABS_NORMAL, NON_GAUSSIAN_LIMIT, P95_FACTOR};
use crate::navigation::Navigation;

/// Midpoint nodes of the quadratic form on [0, t].
pub(crate) const NODES: usize = 24;

/// Cells of the convolution grid.
const CELLS: usize = 2048;

/// Largest number of eigenvalues kept as χ² laws.
const KEPT_MAX: usize = 12;

/// Eigenvalues below this fraction of the standard deviation join the Gaussian part.
const KEPT_SHARE: f64 = 0.05;

/// Sub-cells per node of the Schuler path's quadrature.
pub(crate) const SUB: usize = 4;

/// From this `g t²/R` on, the Schuler path has the centripetal term (below it the term's
/// mean is under ~3e-4 of the tilt term's).
pub(crate) const CENTRIPETAL_FROM: f64 = 1e-3;

/// One noise source's angular-velocity error, as the tilt's covariance needs it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TiltSource<'a> {
    /// The absolute covariance factor of ω per unit R (rad²/s² per unit of the structure
    /// function: the design's C times the noise scale² and the engine's scale).
    pub c: [[f64; 3]; 3],
    /// The unit structure function at the record's lags (`None`: white angular acceleration's
    /// shape).
    pub d: Option<&'a [f64]>,
    /// Where the form's per-unit-c matrices of this source are kept between designs (a
    /// prepared engine's, for its spectrum); `None` computes them each time.
    pub memo: Option<&'a ShapeMemo>,
}

/// The design-independent matrices of one source's quadratic form, per output time: the tilt's
/// covariance at the nodes per unit c (flat path) and the tilt and velocity responses' `K R Kᵀ`
/// (Schuler path). They depend on the source's structure function, the record's rate,
/// navigation and the time only, so the designs a prepared engine answers — a sweep's — share
/// them; a design's form is then its c times these, as when they are computed afresh (the
/// same numbers, to the bit). Bounded: cleared when it holds [`ShapeMemo::MAX`] entries.
#[derive(Debug, Default)]
pub(crate) struct ShapeMemo {
    map: std::sync::Mutex<std::collections::HashMap<[u64; 5], std::sync::Arc<DMatrix<f64>>>>,
    /// The forms' shapes under their normalised inputs ([`Context::normalised`]).
    forms: std::sync::Mutex<std::collections::HashMap<Vec<u64>, std::sync::Arc<FormShape>>>,
}

/// A form's shape: eigenvalues and mean per unit of the tilt term's mean (None: not scalable).
type FormShape = Option<(Vec<f64>, f64)>;

/// A clone starts empty: the engine it belongs to then computes every shape afresh, as a
/// newly prepared one does (the same numbers to the bit as a fresh `gfins predict`).
impl Clone for ShapeMemo {
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl ShapeMemo {
    /// Entries kept (an engine's output times, for both paths, many times over).
    const MAX: usize = 4096;

    /// The matrix under `key`, built by `make` when absent.
    fn get(
        &self,
        key: [u64; 5],
        make: impl FnOnce() -> DMatrix<f64>,
    ) -> std::sync::Arc<DMatrix<f64>> {
        memoised(&self.map, key, make)
    }

    /// The form's shape under `key`, computed by `make` when absent.
    fn form(&self, key: Vec<u64>, make: impl FnOnce() -> FormShape) -> std::sync::Arc<FormShape> {
        memoised(&self.forms, key, make)
    }
}

/// The value under `key` in `map`, made by `make` when absent (outside the lock: two threads
/// may both make it, and the answers are equal); the map is cleared when it holds
/// [`ShapeMemo::MAX`] entries.
fn memoised<K: std::hash::Hash + Eq, V>(
    map: &std::sync::Mutex<std::collections::HashMap<K, std::sync::Arc<V>>>,
    key: K,
    make: impl FnOnce() -> V,
) -> std::sync::Arc<V> {
    if let Some(v) = map.lock().ok().and_then(|m| m.get(&key).cloned()) {
        return v;
    }
    let v = std::sync::Arc::new(make());
    if let Ok(mut m) = map.lock() {
        if m.len() >= ShapeMemo::MAX {
            m.clear();
        }
        m.insert(key, v.clone());
    }
    v
}

/// A source's matrix for `key`: from its memo, or built.
fn shape_of(
    src: &TiltSource<'_>,
    key: [u64; 5],
    make: impl FnOnce() -> DMatrix<f64>,
) -> std::sync::Arc<DMatrix<f64>> {
    match src.memo {
        Some(memo) => memo.get(key, make),
        None => std::sync::Arc::new(make()),
    }
}

/// The memo key of a path's matrix at t: the path, t, the record's rate and navigation.
fn memo_key(path: u64, t: f64, fs: f64, nav: &Navigation) -> [u64; 5] {
    [
        path | u64::from(nav.schuler_on()) << 8,
        t.to_bits(),
        fs.to_bits(),
        nav.gravity().to_bits(),
        nav.inverse_radius().to_bits(),
    ]
}

/// D₁ and D₂ of one source's structure function.
struct Integrals<'a> {
    d: Option<&'a [f64]>,
    h: f64,
    p1: Vec<f64>,
    p2: Vec<f64>,
}

impl<'a> Integrals<'a> {
    fn new(d: Option<&'a [f64]>, fs: f64) -> Self {
        let h = 1.0 / fs;
        let (mut p1, mut p2) = (Vec::new(), Vec::new());
        if let Some(d) = d {
            p1.reserve(d.len());
            p2.reserve(d.len());
            let (mut a, mut b) = (0.0f64, 0.0f64);
            p1.push(a);
            p2.push(b);
            for w in d.windows(2) {
                b += h * a + h * h * (2.0 * w[0] + w[1]) / 6.0;
                a += 0.5 * h * (w[0] + w[1]);
                p1.push(a);
                p2.push(b);
            }
        }
        Integrals { d, h, p1, p2 }
    }

    /// `(D₁(t), D₂(t))`, D linear between lags (constant beyond the last).
    fn at(&self, t: f64) -> (f64, f64) {
        let Some(d) = self.d.filter(|d| !d.is_empty()) else {
            return (0.5 * t * t, t * t * t / 6.0);
        };
        if t <= 0.0 {
            return (0.0, 0.0);
        }
        let n = ((t / self.h).floor() as usize).min(d.len() - 1);
        let s = t - n as f64 * self.h;
        let slope = if n + 1 < d.len() {
            (d[n + 1] - d[n]) / self.h
        } else {
            0.0
        };
        let (p1, p2, d0) = (self.p1[n], self.p2[n], d[n]);
        (
            p1 + d0 * s + 0.5 * slope * s * s,
            p2 + p1 * s + 0.5 * d0 * s * s + slope * s * s * s / 6.0,
        )
    }
}

/// Replaces the vertical (z) bounds of `position` with those of `X + Q` (module docs) at
/// `time_s`: `position.direct_p95.z` is X's 95 % bound, `ori95` the engine's tilt bounds,
/// `mean_tilt` the tilt term's mean ([`crate::navigation::vertical_tilt_mean_m`]), `fs` the
/// record's sample rate. Sets the z median and 95 % point, the time the distribution turns
/// non-Gaussian and `position.mean_z`, Q's mean (the centripetal term's included). With
/// `alone`, writes there the 95 % point of Q alone (X = 0), from the same eigenvalues.
#[allow(clippy::too_many_arguments)]
pub(crate) fn apply(
    position: &mut IntegralBounds,
    nav: &Navigation,
    fs: f64,
    time_s: &[f64],
    sources: &[TiltSource<'_>],
    ori95: [&[f64]; 2],
    mean_tilt: &[f64],
    alone: Option<&mut Vec<f64>>,
) {
    if nav.gravity() == 0.0 || time_s.is_empty() {
        return;
    }
    let ctx = Context::new(nav, fs, time_s, sources, ori95);
    let direct = &position.direct_p95.z;
    let want_alone = alone.is_some();
    let both: Vec<((f64, f64, f64), Option<f64>)> = (0..time_s.len())
        .into_par_iter()
        .map(|i| ctx.at_with_alone(i, direct[i], mean_tilt[i], want_alone))
        .collect();
    if let Some(a) = alone {
        *a = both.iter().map(|v| v.1.unwrap_or(0.0)).collect();
    }
    let out: Vec<(f64, f64, f64)> = both.into_iter().map(|v| v.0).collect();
    let gaussian = P95_FACTOR / MEDIAN_ABS_NORMAL;
    position.non_gaussian_from_s.z = out
        .iter()
        .position(|(m, p, _)| *m > 0.0 && (p / m / gaussian - 1.0).abs() > NON_GAUSSIAN_LIMIT)
        .map(|i| time_s[i]);
    position.p50.z = out.iter().map(|v| v.0).collect();
    position.p95.z = out.iter().map(|v| v.1).collect();
    position.mean_z = Some(out.iter().map(|v| v.2).collect());
}

/// The first time the vertical 95 % point of [`apply`] reaches `level`, as
/// [`super::crossing_time_s`] of its `p95.z` gives it, found by bisection over the output
/// times (the point grows with time): what a trade study's summary needs, at ~log₂ of the
/// times' cost. `direct_z` is X's 95 % bound.
#[allow(clippy::too_many_arguments)]
pub(crate) fn first_crossing(
    nav: &Navigation,
    fs: f64,
    time_s: &[f64],
    sources: &[TiltSource<'_>],
    ori95: [&[f64]; 2],
    mean_tilt: &[f64],
    direct_z: &[f64],
    level: f64,
) -> Option<f64> {
    if nav.gravity() == 0.0 {
        return super::crossing_time_s(time_s, direct_z, level);
    }
    let ctx = Context::new(nav, fs, time_s, sources, ori95);
    let memo = std::cell::RefCell::new(vec![None; time_s.len()]);
    let p95 = |i: usize| -> f64 {
        if let Some(v) = memo.borrow()[i] {
            return v;
        }
        let v = ctx.at(i, direct_z[i], mean_tilt[i]).1;
        memo.borrow_mut()[i] = Some(v);
        v
    };
    let n = time_s.len();
    if n == 0 {
        return None;
    }
    // The first index at or above the level. The search starts where a cheap estimate of the
    // 95 % point crosses it — X's bound and three times the tilt term's mean (a χ²₂'s 95 %
    // point is ln 20 ≈ 3 of its mean) — and gallops from there to a bracket `p95(lo) < level
    // ≤ p95(hi)`: the point grows with time, so the bracket is the one a bisection over all
    // the times finds, and two exact evaluations suffice when the estimate is within a step
    // (the LF sweep on Earth: 2–3 a design against 9).
    let est = |i: usize| direct_z[i].hypot(3.0 * mean_tilt[i].abs());
    let guess = (0..n).find(|&i| est(i) >= level).unwrap_or(n - 1);
    let (mut lo, mut hi) = if p95(guess) >= level {
        let (mut hi, mut step) = (guess, 1);
        loop {
            if hi == 0 {
                return Some(time_s[0]);
            }
            let j = hi.saturating_sub(step);
            if p95(j) < level {
                break (j, hi);
            }
            hi = j;
            step *= 2;
        }
    } else {
        let (mut lo, mut step) = (guess, 1);
        loop {
            if lo == n - 1 {
                return None;
            }
            let j = (lo + step).min(n - 1);
            if p95(j) >= level {
                break (lo, j);
            }
            lo = j;
            step *= 2;
        }
    };
    while hi - lo > 1 {
        let mid = (lo + hi) / 2;
        if p95(mid) >= level {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let (v0, v1) = (p95(hi - 1), p95(hi));
    let (t0, t1) = (time_s[hi - 1], time_s[hi]);
    Some(t0 + (level - v0) / (v1 - v0) * (t1 - t0))
}

/// What the eigenvalues at one time need.
struct Context<'a> {
    nav: Navigation,
    fs: f64,
    sources: Vec<TiltSource<'a>>,
    /// D₁ and D₂ per source, for the flat path (built on its first use: the Schuler path
    /// reads the structure function itself, and a sweep's summary visits a few times only).
    /// (Shared with the normalised contexts made from this one: they depend on the sources'
    /// structure functions only.)
    integrals: std::sync::Arc<std::sync::OnceLock<Vec<Integrals<'a>>>>,
    time_s: &'a [f64],
    /// The engine's tilt variances at the output times (x, y).
    tilt_var: [Vec<f64>; 2],
}

impl<'a> Context<'a> {
    fn new(
        nav: &'a Navigation,
        fs: f64,
        time_s: &'a [f64],
        sources: &'a [TiltSource<'a>],
        ori95: [&[f64]; 2],
    ) -> Self {
        Context {
            nav: *nav,
            fs,
            sources: sources.to_vec(),
            integrals: Default::default(),
            time_s,
            tilt_var: ori95.map(|v| v.iter().map(|b| (b / P95_FACTOR).powi(2)).collect()),
        }
    }
}

impl<'a> Context<'a> {
    /// `(p50, p95, mean)` of the vertical at output time `i`: X's 95 % bound `direct`, the tilt
    /// term's mean `mean_tilt`.
    fn at(&self, i: usize, direct: f64, mean_tilt: f64) -> (f64, f64, f64) {
        self.at_with_alone(i, direct, mean_tilt, false).0
    }

    /// [`Self::at`], and with `alone` the 95 % point of the second-order terms alone (`X = 0`)
    /// from the same eigenvalues.
    fn at_with_alone(
        &self,
        i: usize,
        direct: f64,
        mean_tilt: f64,
        alone: bool,
    ) -> ((f64, f64, f64), Option<f64>) {
        let t = self.time_s[i];
        let var_x = (direct / P95_FACTOR).powi(2);
        let tilt = mean_tilt.abs();
        // A one-signed form's variance is at most 2·mean²: below these the Gaussian holds
        // (and the centripetal term is smaller still).
        let gaussian = tilt <= 1e-3 * var_x.sqrt() || t <= 0.0;
        if gaussian && !(alone && tilt > 0.0 && t > 0.0) {
            let sd = var_x.sqrt();
            return (
                (MEDIAN_ABS_NORMAL * sd, P95_FACTOR * sd, -tilt),
                alone.then_some(0.0),
            );
        }
        let (kappa, mean) = self.form(i, tilt);
        let total = if gaussian {
            let sd = var_x.sqrt();
            (MEDIAN_ABS_NORMAL * sd, P95_FACTOR * sd, -tilt)
        } else {
            let (p50, p95) = abs_quantiles(var_x, &kappa);
            (p50, p95, -mean)
        };
        (total, alone.then(|| abs_quantiles(0.0, &kappa).1))
    }

    /// The quadratic form's eigenvalues at output time `i`, scaled to the tilt term's mean
    /// `tilt`, and the form's mean (the centripetal term's included). Both are `tilt` times a
    /// shape that does not depend on the design's scale; with a memo (a prepared engine's) the
    /// shape is kept under the design's normalised inputs ([`Self::normalised`]), so designs
    /// that differ only in scale — a sweep's noise scales — share one eigenproblem.
    fn form(&self, i: usize, tilt: f64) -> (Vec<f64>, f64) {
        let t = self.time_s[i];
        let memo = self.sources.first().and_then(|s| s.memo);
        if let Some((memo, (key, norm))) = memo.zip(self.normalised(i)) {
            let shape = memo.form(key, || norm.shape(t));
            if let Some((kappa, ratio)) = shape.as_ref() {
                return (kappa.iter().map(|v| v * tilt).collect(), tilt * ratio);
            }
        }
        match self.shape(t) {
            Some((kappa, ratio)) => (kappa.iter().map(|v| v * tilt).collect(), tilt * ratio),
            None => {
                // The Schuler path without a tilt on its nodes: as computed, unscaled.
                let (k, tilt_disc, cent_disc) = self.schuler(t);
                (k, tilt_disc - cent_disc)
            }
        }
    }

    /// The form's shape at t: its eigenvalues per unit of the tilt term's mean, and its mean per
    /// unit of the same (1 on a flat Earth; with the centripetal term, less). None on the
    /// Schuler path when the tilt's mean on the nodes is zero (nothing to scale to).
    fn shape(&self, t: f64) -> Option<(Vec<f64>, f64)> {
        let nav = &self.nav;
        let g = nav.gravity();
        let centripetal = nav.schuler_on() && g * t * t * nav.inverse_radius() >= CENTRIPETAL_FROM;
        if centripetal {
            // Scaled so that the tilt term's mean is the fine grid's.
            let (k, tilt_disc, cent_disc) = self.schuler(t);
            if tilt_disc > 0.0 {
                let r = 1.0 / tilt_disc;
                return Some((
                    k.iter().map(|v| v * r).collect(),
                    r * (tilt_disc - cent_disc),
                ));
            }
            return None;
        }
        let c = self.flat(t);
        let sum: f64 = c.iter().sum();
        Some(if sum > 0.0 {
            (c.iter().map(|v| v / sum).collect(), 1.0)
        } else {
            (vec![1.0], 1.0)
        })
    }

    /// The inputs of the form at output time `i` divided by the design's scale
    /// `s = Σ (c_xx + c_yy)` and rounded to 44 bits (a relative 3e-14), as a memo key and the
    /// context built from them: the sources' c, the engine's tilt variances up to t and the
    /// initial errors' variances. The shape computed from these depends on the key only, so a
    /// memo's answers do not depend on which design asked first. None without a scale.
    fn normalised(&self, i: usize) -> Option<(Vec<u64>, Context<'a>)> {
        let s: f64 = self.sources.iter().map(|x| x.c[0][0] + x.c[1][1]).sum();
        if !(s.is_finite() && s > 0.0) {
            return None;
        }
        let snap = |x: f64| f64::from_bits((x.to_bits() + (1 << 7)) & !((1u64 << 8) - 1));
        let nav = &self.nav;
        let last = i.max(1).min(self.time_s.len() - 1);
        let mut key: Vec<u64> = vec![
            u64::from(nav.schuler_on()),
            self.time_s[i].to_bits(),
            self.fs.to_bits(),
            nav.gravity().to_bits(),
            nav.inverse_radius().to_bits(),
            self.sources.len() as u64,
            last as u64,
        ];
        let sources: Vec<TiltSource<'a>> = self
            .sources
            .iter()
            .map(|x| TiltSource {
                c: x.c.map(|r| r.map(|v| snap(v / s))),
                ..*x
            })
            .collect();
        for (x, n) in self.sources.iter().zip(&sources) {
            key.push(x.d.map_or(0, |d| d.as_ptr() as u64));
            key.push(x.memo.map_or(0, |m| m as *const ShapeMemo as u64));
            key.extend(n.c.iter().flatten().map(|v| v.to_bits()));
        }
        let tilt_var = [0, 1].map(|a| {
            self.tilt_var[a][..=last]
                .iter()
                .map(|v| snap(v / s))
                .collect::<Vec<f64>>()
        });
        for v in tilt_var.iter().flatten() {
            key.push(v.to_bits());
        }
        let (w0, t0) = (
            snap(nav.initial_angular_velocity_error_rad_s.powi(2) / s),
            snap(nav.initial_tilt_error_rad.powi(2) / s),
        );
        key.push(w0.to_bits());
        key.push(t0.to_bits());
        let nav = Navigation {
            initial_angular_velocity_error_rad_s: w0.sqrt(),
            initial_tilt_error_rad: t0.sqrt(),
            ..*nav
        };
        Some((
            key,
            Context {
                nav,
                fs: self.fs,
                sources,
                integrals: self.integrals.clone(),
                time_s: &self.time_s[..=last],
                tilt_var,
            },
        ))
    }

    /// The engine's tilt variance of `axis` at u.
    fn engine_var(&self, axis: usize, u: f64) -> f64 {
        crate::navigation::tilt_variance_at(self.time_s, &self.tilt_var[axis], u)
    }

    /// The midpoint nodes and `W_i` at t (the vertical channel's kernel).
    fn nodes(&self, t: f64) -> (Vec<f64>, Vec<f64>) {
        let h = t / NODES as f64;
        let kappa2 = -self.nav.vertical_lambda2();
        let kernel = |s: f64| {
            if kappa2 > 0.0 {
                let k = kappa2.sqrt();
                (k * s).sinh() / k
            } else {
                s
            }
        };
        let u: Vec<f64> = (0..NODES).map(|i| (i as f64 + 0.5) * h).collect();
        let w = u.iter().map(|ui| h * kernel(t - ui)).collect();
        (u, w)
    }

    fn flat(&self, t: f64) -> Vec<f64> {
        eigenvalues(t, self)
    }

    /// The Schuler path (module docs): the signed eigenvalues (positive: downward), and the
    /// tilt's and the centripetal term's means on the nodes (both ≥ 0).
    fn schuler(&self, t: f64) -> (Vec<f64>, f64, f64) {
        let (j, m) = (NODES, SUB);
        let n = j * m;
        let dl = t / n as f64;
        let (u, w) = self.nodes(t);
        let nav = &self.nav;
        let g = nav.gravity();
        let ws = nav.horizontal_lambda2().sqrt();
        let inv_r = nav.inverse_radius();
        let s: Vec<f64> = (0..n).map(|k| (k as f64 + 0.5) * dl).collect();
        // Rows: θ at the nodes, then δv; the sub-cells before each node. The responses
        // `cos ω_s(u − s)`, `g·sin ω_s(u − s)/ω_s` by the angle-difference formulas from the
        // sines and cosines of ω_s·u and ω_s·s (120 evaluations instead of ~2300).
        let (su, cu): (Vec<f64>, Vec<f64>) = u.iter().map(|&x| (ws * x).sin_cos()).unzip();
        let (ss, cs): (Vec<f64>, Vec<f64>) = s.iter().map(|&x| (ws * x).sin_cos()).unzip();
        let mut k = DMatrix::zeros(2 * j, n);
        for i in 0..j {
            for c in 0..(i * m + m / 2).min(n) {
                let cos = cu[i] * cs[c] + su[i] * ss[c];
                let sin = su[i] * cs[c] - cu[i] * ss[c];
                k[(i, c)] = dl * cos;
                k[(j + i, c)] = dl * (g * sin / ws);
            }
        }
        // K R Kᵀ per source (R of unit c), kept between designs.
        let key = memo_key(2, t, self.fs, nav);
        let shapes: Vec<std::sync::Arc<DMatrix<f64>>> = self
            .sources
            .iter()
            .map(|src| {
                shape_of(src, key, || {
                    let d_of = |x: f64| match src.d {
                        Some(d) => super::position_distribution::d_at(d, x * self.fs),
                        None => x,
                    };
                    let dk: Vec<f64> = s.iter().map(|&x| d_of(x)).collect();
                    let lag: Vec<f64> = (0..n).map(|q| d_of(q as f64 * dl)).collect();
                    let r = DMatrix::from_fn(n, n, |p, q| dk[p] + dk[q] - lag[p.abs_diff(q)]);
                    &k * r * k.transpose()
                })
            })
            .collect();
        // Initial errors: (θ, δv) responses to θ₀ and to δω₀.
        let init = |sigma: f64, of: &dyn Fn(f64) -> (f64, f64)| -> Option<DMatrix<f64>> {
            (sigma > 0.0).then(|| {
                let v = DMatrix::from_fn(2 * j, 1, |p, _| {
                    let (a, b) = of(u[p % j]);
                    sigma * if p < j { a } else { b }
                });
                &v * v.transpose()
            })
        };
        let tilt0 = init(nav.initial_tilt_error_rad, &|x| {
            ((ws * x).cos(), g * (ws * x).sin() / ws)
        });
        let rate0 = init(nav.initial_angular_velocity_error_rad_s, &|x| {
            ((ws * x).sin() / ws, g * (1.0 - (ws * x).cos()) / (ws * ws))
        });
        let block = |a: usize, b: usize| {
            let mut out = DMatrix::zeros(2 * j, 2 * j);
            for (src, sh) in self.sources.iter().zip(&shapes) {
                if src.c[a][b] != 0.0 {
                    out += &**sh * src.c[a][b];
                }
            }
            if a == b {
                for e in [&tilt0, &rate0].into_iter().flatten() {
                    out += e;
                }
            }
            out
        };
        // Per-node factors to the engine's tilt variance (θ and δv rows of the node alike).
        let factors = |m: &DMatrix<f64>, axis: usize| -> Vec<f64> {
            (0..2 * j)
                .map(|p| {
                    let i = p % j;
                    let (own, target) = (m[(i, i)], self.engine_var(axis, u[i]));
                    if own > 0.0 && target > 0.0 {
                        (target / own).sqrt()
                    } else {
                        1.0
                    }
                })
                .collect()
        };
        let coupled = coupled(&self.sources);
        let (xx, yy) = (block(0, 0), block(1, 1));
        let (fx, fy) = (factors(&xx, 0), factors(&yy, 1));
        let scaled = |m: &DMatrix<f64>, fa: &[f64], fb: &[f64]| {
            DMatrix::from_fn(m.nrows(), m.ncols(), |p, q| fa[p] * m[(p, q)] * fb[q])
        };
        let sx = scaled(&xx, &fx, &fx);
        let sy = scaled(&yy, &fy, &fy);
        // The form's weights: −(g/2)W on θ, W/R on δv, as positive-down.
        let weight = |p: usize| {
            let i = p % (2 * j);
            if i < j {
                0.5 * g * w[i]
            } else {
                -w[i - j] * inv_r
            }
        };
        let means = |m: &DMatrix<f64>| {
            let (mut a, mut b) = (0.0, 0.0);
            for i in 0..j {
                a += 0.5 * g * w[i] * m[(i, i)];
                b += w[i] * inv_r * m[(j + i, j + i)];
            }
            (a, b)
        };
        let (mx, my) = (means(&sx), means(&sy));
        // The eigenvalues of MΣ: those of LᵀML for Σ = LLᵀ (a jitter of 1e-12 of the mean
        // variance keeps the Cholesky factor of a nearly singular Σ real), by eigenvalues only.
        let form_eigen = |mut sigma: DMatrix<f64>| -> Vec<f64> {
            let dim = sigma.nrows();
            let jitter = 1e-12 * sigma.trace().max(0.0) / dim as f64;
            for p in 0..dim {
                sigma[(p, p)] += jitter;
            }
            let l = match sigma.clone().cholesky() {
                Some(c) => c.unpack(),
                None => {
                    // Not positive: Λ^½ from the eigen-decomposition.
                    let e = SymmetricEigen::new(sigma);
                    let mut a = e.eigenvectors;
                    for (q, mut col) in a.column_iter_mut().enumerate() {
                        col *= e.eigenvalues[q].max(0.0).sqrt();
                    }
                    a
                }
            };
            let mut ml = l.clone();
            for (r, mut row) in ml.row_iter_mut().enumerate() {
                row *= weight(r);
            }
            let b = l.transpose() * ml;
            b.symmetric_eigenvalues().iter().copied().collect()
        };
        let xy = coupled.then(|| scaled(&block(0, 1), &fx, &fy));
        let kappa = axis_eigenvalues(sx, sy, xy, form_eigen);
        (kappa, mx.0 + my.0, mx.1 + my.1)
    }
}

/// Whether a source's C couples the x and y tilts beyond rounding: the cube's `C_xy` is 2e-16
/// of its diagonal, and taking that for a coupling made the form one 96×96 matrix instead of
/// two equal 48×48 ones (8× the eigenvalues' cost, for eigenvalues that differ by ~1e-16).
fn coupled(sources: &[TiltSource<'_>]) -> bool {
    sources.iter().any(|s| {
        let scale = (s.c[0][0] * s.c[1][1]).abs().sqrt();
        s.c[0][1].abs().max(s.c[1][0].abs()) > 1e-12 * scale
    })
}

/// The positive coefficients `c_j` of `Q = −Σ c_j Z_j²` at time t without the centripetal
/// term (D₁ and D₂ exact), before the scaling to the mean.
fn eigenvalues(t: f64, ctx: &Context<'_>) -> Vec<f64> {
    let (nav, sources) = (&ctx.nav, &ctx.sources[..]);
    let integrals = ctx.integrals.get_or_init(|| {
        sources
            .iter()
            .map(|s| Integrals::new(s.d, ctx.fs))
            .collect()
    });
    let j = NODES;
    let h = t / j as f64;
    let (u, w) = ctx.nodes(t);
    let sqrt_w: Vec<f64> = w.iter().map(|v| v.sqrt()).collect();
    // R_θ of each source at the nodes: D₁, D₂ at the nodes and D₂ at the J lags |u_i − u_k|
    // (kept between designs).
    let key = memo_key(1, t, ctx.fs, nav);
    let shapes: Vec<std::sync::Arc<DMatrix<f64>>> = sources
        .iter()
        .zip(integrals)
        .map(|(src, int)| {
            shape_of(src, key, || {
                let at: Vec<(f64, f64)> = u.iter().map(|&x| int.at(x)).collect();
                let lag2: Vec<f64> = (0..j).map(|k| int.at(k as f64 * h).1).collect();
                DMatrix::from_fn(j, j, |a, b| {
                    let ((p1a, p2a), (p1b, p2b)) = (at[a], at[b]);
                    u[b] * p1a + u[a] * p1b - p2a - p2b + lag2[a.abs_diff(b)]
                })
            })
        })
        .collect();
    let (s_w, s_t) = (
        nav.initial_angular_velocity_error_rad_s.powi(2),
        nav.initial_tilt_error_rad.powi(2),
    );
    let block = |a: usize, b: usize| {
        let mut m = DMatrix::from_fn(
            j,
            j,
            |p, q| {
                if a == b {
                    s_t + s_w * u[p] * u[q]
                } else {
                    0.0
                }
            },
        );
        for (s, r) in sources.iter().zip(&shapes) {
            if s.c[a][b] != 0.0 {
                m += &**r * s.c[a][b];
            }
        }
        m
    };
    let (xx, yy) = (block(0, 0), block(1, 1));
    let coupled = coupled(sources);
    // The diagonal scaled to the engine's tilt variance, then the weights.
    let scale = |m: &DMatrix<f64>, axis: usize| -> Vec<f64> {
        (0..j)
            .map(|i| {
                let target = ctx.engine_var(axis, u[i]);
                let own = m[(i, i)];
                let f = if own > 0.0 && target > 0.0 {
                    (target / own).sqrt()
                } else {
                    1.0
                };
                f * sqrt_w[i]
            })
            .collect()
    };
    let (fx, fy) = (scale(&xx, 0), scale(&yy, 1));
    let weigh = |m: &DMatrix<f64>, fa: &[f64], fb: &[f64]| {
        DMatrix::from_fn(m.nrows(), m.ncols(), |p, q| fa[p] * m[(p, q)] * fb[q])
    };
    let half_g = 0.5 * nav.gravity();
    let eig = |m: DMatrix<f64>| -> Vec<f64> {
        m.symmetric_eigenvalues()
            .iter()
            .map(|v| half_g * v.max(0.0))
            .collect()
    };
    let xy = coupled.then(|| weigh(&block(0, 1), &fx, &fy));
    axis_eigenvalues(weigh(&xx, &fx, &fx), weigh(&yy, &fy, &fy), xy, eig)
}

/// The eigenvalues `eig` gives for the two tilt axes' blocks `xx`, `yy`: of the whole matrix
/// when the axes are coupled (`xy`), else of each block (once when the two are equal, as the
/// cube's).
fn axis_eigenvalues(
    xx: DMatrix<f64>,
    yy: DMatrix<f64>,
    xy: Option<DMatrix<f64>>,
    eig: impl Fn(DMatrix<f64>) -> Vec<f64>,
) -> Vec<f64> {
    let n = xx.nrows();
    if let Some(c) = xy {
        let mut m = DMatrix::zeros(2 * n, 2 * n);
        m.view_mut((0, 0), (n, n)).copy_from(&xx);
        m.view_mut((n, n), (n, n)).copy_from(&yy);
        m.view_mut((0, n), (n, n)).copy_from(&c);
        m.view_mut((n, 0), (n, n)).copy_from(&c.transpose());
        return eig(m);
    }
    let same = xx
        .iter()
        .zip(yy.iter())
        .all(|(a, b)| (a - b).abs() <= 1e-12 * a.abs().max(b.abs()));
    let mut ev = eig(xx);
    if same {
        ev.extend_from_within(..);
    } else {
        ev.extend(eig(yy));
    }
    ev
}

/// The median and 95 % point of `|X + S|`, X ~ N(0, `var`) and `S = Σ κ_j Z_j²` (κ_j of either
/// sign), on the grid of the module docs.
pub(crate) fn abs_quantiles(var: f64, kappa: &[f64]) -> (f64, f64) {
    let mean: f64 = kappa.iter().sum();
    let q_var: f64 = 2.0 * kappa.iter().map(|v| v * v).sum::<f64>();
    let sd = (var + q_var).sqrt();
    if sd == 0.0 {
        return (0.0, 0.0);
    }
    if q_var <= 1e-4 * sd * sd && mean.abs() <= 1e-3 * sd {
        return (MEDIAN_ABS_NORMAL * sd, P95_FACTOR * sd);
    }
    let mut c: Vec<f64> = kappa.to_vec();
    c.sort_by(|a, b| b.abs().total_cmp(&a.abs()));
    let kept = c
        .iter()
        .take(KEPT_MAX)
        .take_while(|v| v.abs() >= KEPT_SHARE * sd)
        .count();
    let rest = &c[kept..];
    let m_rest: f64 = rest.iter().sum();
    let var_y = var + 2.0 * rest.iter().map(|v| v * v).sum::<f64>();
    // The kept laws: (κ, degrees of freedom), equal neighbours paired into one χ²₂.
    let mut laws: Vec<(f64, u8)> = Vec::with_capacity(kept);
    let mut i = 0;
    while i < kept {
        if i + 1 < kept && (c[i] - c[i + 1]).abs() <= 1e-9 * c[i].abs() {
            laws.push((c[i], 2));
            i += 2;
        } else {
            laws.push((c[i], 1));
            i += 1;
        }
    }
    // The window: 8 standard deviations beyond each side's mean.
    let side = |positive: bool| {
        let (m, v) = laws
            .iter()
            .filter(|(k, _)| (*k > 0.0) == positive)
            .fold((0.0, 0.0), |(m, v), &(k, d)| {
                (m + k.abs() * d as f64, v + 2.0 * k * k * d as f64)
            });
        m + 8.0 * v.sqrt()
    };
    let sd_y = var_y.sqrt();
    let lo = m_rest - 8.0 * sd_y - side(false);
    let hi = m_rest + 8.0 * sd_y + side(true);
    let h = (hi - lo) / CELLS as f64;
    // The Gaussian part's cell masses on [lo + ih, lo + (i + 1)h].
    let normal_sf = |x: f64| {
        if sd_y > 0.0 {
            0.5 * crate::stats::erfc((x - m_rest) / (sd_y * std::f64::consts::SQRT_2))
        } else if x < m_rest {
            1.0
        } else {
            0.0
        }
    };
    // (Each cell edge's value once: the masses are the differences of neighbours.)
    let edges: Vec<f64> = (0..=CELLS).map(|i| normal_sf(lo + i as f64 * h)).collect();
    let mut acc: Vec<f64> = edges.windows(2).map(|e| e[0] - e[1]).collect();
    // Lumping each part's cell masses at the cells' centres moves its mean by up to half a
    // cell (a narrow Gaussian part, a χ²'s first cell): `shift` adds back, part by part, the
    // exact mean of the mass on the window less the lumped one.
    let mut shift = m_rest * acc.iter().sum::<f64>()
        - acc
            .iter()
            .enumerate()
            .map(|(i, m)| m * (lo + (i as f64 + 0.5) * h))
            .sum::<f64>();
    let n_fft = 2 * CELLS;
    let fwd = crate::fft::forward(n_fft);
    let inv = crate::fft::inverse(n_fft);
    let mut buf = vec![0.0; n_fft];
    let mut spec_a = fwd.make_output_vec();
    let mut spec_b = fwd.make_output_vec();
    for &(k, dof) in &laws {
        // P(|κ|·χ²_dof > x).
        let scale = k.abs();
        let sf = |x: f64| -> f64 {
            if x <= 0.0 {
                return 1.0;
            }
            let y = x / scale;
            if dof == 1 {
                crate::stats::erfc((0.5 * y).sqrt())
            } else {
                (-0.5 * y).exp()
            }
        };
        buf.iter_mut().for_each(|v| *v = 0.0);
        buf[..CELLS].copy_from_slice(&acc);
        fwd.process(&mut buf, &mut spec_a)
            .expect("buffer sizes from the plan");
        buf.iter_mut().for_each(|v| *v = 0.0);
        // A positive law on [0, CELLS·h]; a negative one on [−CELLS·h, 0], cells reversed.
        let mut lumped = 0.0;
        let mut upper = sf(0.0);
        for q in 0..CELLS {
            let next = sf((q + 1) as f64 * h);
            let mass = upper - next;
            upper = next;
            let at = if k > 0.0 { q } else { CELLS - 1 - q };
            buf[at] = mass;
            lumped += mass * (q as f64 + 0.5) * h;
        }
        // E[X; X < a] = κ·dof·F_{dof+2}(a/κ) for X = κχ²_dof (x·f_k(x) = k·f_{k+2}(x)).
        let y = CELLS as f64 * h / scale;
        let f_next = if dof == 1 {
            1.0 - crate::stats::erfc((0.5 * y).sqrt())
                - (2.0 * y / std::f64::consts::PI).sqrt() * (-0.5 * y).exp()
        } else {
            1.0 - (-0.5 * y).exp() * (1.0 + 0.5 * y)
        };
        shift += k.signum() * (scale * dof as f64 * f_next - lumped);
        fwd.process(&mut buf, &mut spec_b)
            .expect("buffer sizes from the plan");
        spec_a
            .iter_mut()
            .zip(&spec_b)
            .for_each(|(a, b): (&mut Complex<f64>, _)| *a *= b);
        inv.process(&mut spec_a, &mut buf)
            .expect("buffer sizes from the plan");
        let norm = 1.0 / n_fft as f64;
        let from = if k > 0.0 { 0 } else { CELLS };
        for (a, b) in acc.iter_mut().zip(&buf[from..from + CELLS]) {
            *a = (b * norm).max(0.0);
        }
    }
    // Cell n of the sum spans [e_n, e_n + h], e_n = lo + (n + K/2)h + shift: each law's masses
    // sit at its cells' centres, so each adds half a cell.
    let offset = lo + 0.5 * laws.len() as f64 * h + shift.clamp(-h, h);
    let mut prefix = Vec::with_capacity(CELLS + 1);
    prefix.push(0.0);
    let mut total = 0.0;
    for m in &acc {
        total += m;
        prefix.push(total);
    }
    let cdf = |x: f64| -> f64 {
        let r = (x - offset) / h;
        if r <= 0.0 {
            return 0.0;
        }
        let n = r.floor() as usize;
        if n >= CELLS {
            return prefix[CELLS];
        }
        prefix[n] + acc[n] * (r - n as f64)
    };
    let prob = |b: f64| cdf(b) - cdf(-b);
    let quantile = |p: f64| -> f64 {
        let (mut a, mut b) = (0.0, hi.max(-lo));
        for _ in 0..64 {
            let m = 0.5 * (a + b);
            if prob(m) < p {
                a = m;
            } else {
                b = m;
            }
        }
        0.5 * (a + b)
    };
    (quantile(0.5), quantile(0.95))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against closed forms: a Gaussian alone; one χ²₁ (95 % point 3.8415κ, median 0.4549κ);
    /// two equal (χ²₂, an exponential of mean 2κ: 95 % point 2κ·ln 20, median 2κ·ln 2).
    /// The grid (2048 cells over ±8 sd, each part's lumping corrected in the mean) is within
    /// 1e-3 relative.
    #[test]
    fn quantiles_match_closed_forms() {
        let (p50, p95) = abs_quantiles(4.0, &[]);
        assert!((p50 / (2.0 * MEDIAN_ABS_NORMAL) - 1.0).abs() < 1e-12);
        assert!((p95 / (2.0 * P95_FACTOR) - 1.0).abs() < 1e-12);
        let tiny = 1e-20;
        let (p50, p95) = abs_quantiles(tiny, &[1.5]);
        assert!(
            (p95 / (1.5 * 3.841_458_820_694_124) - 1.0).abs() < 1e-3,
            "{p95}"
        );
        assert!(
            (p50 / (1.5 * 0.454_936_423_119_572_8) - 1.0).abs() < 1e-3,
            "{p50}"
        );
        let (p50, p95) = abs_quantiles(tiny, &[0.7, 0.7]);
        assert!((p95 / (1.4 * 20f64.ln()) - 1.0).abs() < 1e-3, "{p95}");
        assert!((p50 / (1.4 * 2f64.ln()) - 1.0).abs() < 1e-3, "{p50}");
    }

    /// Against a seeded sample of 400 000 draws of |X + Σ c Z²|: with a Gaussian as large as the
    /// quadratic part and unequal eigenvalues, some folded into the Gaussian part; and with
    /// both signs (the tilt and the centripetal term) and a small Gaussian. The sample
    /// quantiles' standard error is ~0.2 %; within 1 %.
    #[test]
    fn quantiles_match_a_sample() {
        let mut rng = crate::synthesis::rng::Stream::new(7, 0);
        let cases: [(&[f64], f64); 2] = [
            (&[1.0, 0.6, 0.25, 0.1, 0.04, 0.02, 0.01], 1.3),
            (&[1.0, 1.0, -0.3, -0.3, 0.05, -0.02], 0.01),
        ];
        for (c, var) in cases {
            let mut x: Vec<f64> = (0..400_000)
                .map(|_| {
                    let q: f64 = c.iter().map(|k| k * rng.normal().powi(2)).sum();
                    (var.sqrt() * rng.normal() + q).abs()
                })
                .collect();
            x.sort_by(f64::total_cmp);
            let (p50, p95) = abs_quantiles(var, c);
            let (s50, s95) = (x[200_000], x[380_000]);
            assert!((p50 / s50 - 1.0).abs() < 0.01, "{c:?}: {p50} {s50}");
            assert!((p95 / s95 - 1.0).abs() < 0.01, "{c:?}: {p95} {s95}");
        }
    }

    /// The white-acceleration shape: D(s) = s gives D₁ = s²/2, D₂ = s³/6 whether tabulated
    /// (1 kHz lags) or closed form; the tilt variance of white angular acceleration is
    /// `2u³/3` per unit D (Var ∫₀ᵘ W for Var W(s) = 2s).
    #[test]
    fn integrals_of_a_linear_structure_function() {
        let fs = 1000.0;
        let d: Vec<f64> = (0..5000).map(|i| i as f64 / fs).collect();
        let tab = Integrals::new(Some(&d), fs);
        let closed = Integrals::new(None, fs);
        for &t in &[0.0123, 0.5, 1.7777, 4.9] {
            let (a1, a2) = tab.at(t);
            let (b1, b2) = closed.at(t);
            assert!(
                (a1 / b1 - 1.0).abs() < 1e-9 && (a2 / b2 - 1.0).abs() < 1e-9,
                "{t}"
            );
            let var = 2.0 * t * a1 - 2.0 * a2;
            assert!((var / (2.0 * t.powi(3) / 3.0) - 1.0).abs() < 1e-9);
        }
    }
}

#[cfg(test)]
mod memo_tests {
    use super::*;

    /// The designs of an engine share its memo. On both paths (flat Earth; the Schuler loop
    /// with its centripetal term), two sources: (1) the per-unit-c matrices change no bit — a
    /// vertical whose matrices come from the memo equals the one that built them; (2) the
    /// forms' shapes are kept under the design's inputs normalised and rounded to 44 bits, so
    /// a design's vertical is the one computed afresh to 1e-12 (3e-14 of rounding in the
    /// inputs; measured ≤ 3e-15 on the LF sweep on Earth), does not depend on which design
    /// asked first, and a design differing only in scale reads the other's shape.
    #[test]
    fn the_memo_keeps_the_vertical() {
        let fs = 10.0;
        let d: Vec<f64> = (0..=4000)
            .map(|k| {
                let s = k as f64 / fs;
                s + 0.3 * s.sqrt()
            })
            .collect();
        let time_s: Vec<f64> = (1..=40).map(|i| i as f64 * 10.0).collect();
        for nav in [
            Navigation {
                schuler: false,
                ..Navigation::on_earth()
            },
            Navigation::on_earth(),
        ] {
            let run = |k: f64, memos: Option<&[ShapeMemo; 2]>| {
                let c = |a: f64| {
                    [
                        [a * k, 0.0, 0.0],
                        [0.0, 0.7 * a * k, 0.0],
                        [0.0, 0.0, a * k],
                    ]
                };
                let src = [
                    TiltSource {
                        c: c(1e-8),
                        d: Some(&d[..]),
                        memo: memos.map(|m| &m[0]),
                    },
                    TiltSource {
                        c: c(3e-9),
                        d: None,
                        memo: memos.map(|m| &m[1]),
                    },
                ];
                let ori: Vec<f64> = time_s
                    .iter()
                    .map(|t| 1e-4 * k.sqrt() * t.powf(1.5))
                    .collect();
                let mean: Vec<f64> = time_s.iter().map(|t| -1e-7 * k * t.powi(5)).collect();
                let direct: Vec<f64> = time_s.iter().map(|t| 1e-5 * t * t).collect();
                let ctx = Context::new(&nav, fs, &time_s, &src, [&ori, &ori]);
                (0..time_s.len())
                    .map(|i| ctx.at_with_alone(i, direct[i], mean[i], true))
                    .collect::<Vec<_>>()
            };
            type Row = ((f64, f64, f64), Option<f64>);
            let close = |a: &[Row], b: &[Row]| {
                for (x, y) in a.iter().zip(b) {
                    let pairs = [
                        (x.0 .0, y.0 .0),
                        (x.0 .1, y.0 .1),
                        (x.0 .2, y.0 .2),
                        (x.1.unwrap(), y.1.unwrap()),
                    ];
                    for (p, q) in pairs {
                        assert!((p - q).abs() <= 1e-12 * q.abs(), "{p:e} vs {q:e}");
                    }
                }
            };
            // Either order of two designs differing in scale (2.5× the variance).
            let (ab, ba) = (
                [ShapeMemo::default(), ShapeMemo::default()],
                [ShapeMemo::default(), ShapeMemo::default()],
            );
            let forms = |m: &[ShapeMemo; 2]| m[0].forms.lock().unwrap().len();
            let a1 = run(1.0, Some(&ab));
            let n = forms(&ab);
            let b1 = run(2.5, Some(&ab));
            // The second design read the first's shapes: no new form in the memo.
            assert_eq!(forms(&ab), n);
            assert!(n > 0);
            let b2 = run(2.5, Some(&ba));
            let a2 = run(1.0, Some(&ba));
            assert_eq!(a1, a2, "order");
            assert_eq!(b1, b2, "order");
            assert_eq!(run(1.0, Some(&ab)), a1, "from the memo");
            close(&a1, &run(1.0, None));
            close(&b1, &run(2.5, None));
            assert!(!ab[0].map.lock().unwrap().is_empty());
            assert!(!ab[1].map.lock().unwrap().is_empty());
        }
    }

    /// The per-unit-c matrices from the memo are the ones built afresh, to the bit (the
    /// Schuler path's `K R Kᵀ` and the flat path's tilt covariance, read at three times).
    #[test]
    fn the_matrices_from_the_memo_change_no_bit() {
        let fs = 10.0;
        let time_s: Vec<f64> = (1..=30).map(|i| i as f64 * 10.0).collect();
        let nav = Navigation::on_earth();
        let memo = ShapeMemo::default();
        fn src(m: Option<&ShapeMemo>) -> [TiltSource<'_>; 1] {
            [TiltSource {
                c: [[1e-8, 0.0, 0.0], [0.0, 1e-8, 0.0], [0.0, 0.0, 1e-8]],
                d: None,
                memo: m,
            }]
        }
        let ori: Vec<f64> = time_s.iter().map(|t| 1e-4 * t.powf(1.5)).collect();
        let (s_with, s_without) = (src(Some(&memo)), src(None));
        for t in [50.0, 150.0, 300.0] {
            let with = Context::new(&nav, fs, &time_s, &s_with, [&ori, &ori]);
            let without = Context::new(&nav, fs, &time_s, &s_without, [&ori, &ori]);
            let first = with.schuler(t);
            assert_eq!(first, without.schuler(t));
            assert_eq!(with.schuler(t), first, "from the memo");
            assert_eq!(with.flat(t), without.flat(t));
            assert_eq!(with.flat(t), without.flat(t), "from the memo");
        }
    }
}
