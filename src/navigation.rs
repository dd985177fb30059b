//! Navigation on Earth: the navigation-frame error equations of a gyro-free INS at rest
//! (theory.md §13).
//!
//! The navigation frame's z axis is up; the body axes are taken as the navigation axes (a
//! body at rest, or small attitude excursions). Inputs are the estimator's errors: linear
//! acceleration `δa`, angular acceleration `δΩ̇` (and its integral `δΩ`). With gravity `g`
//! the tilt error `θ` turns the specific force `g·ẑ` into `θ × g·ẑ = g(θ_y, −θ_x, 0)`;
//! with the Schuler loop (`ω_s² = g/R`, R = 6.371e6 m) the level frame follows the
//! velocity error:
//!
//! ```text
//! δv̇_x = δa_x + g·θ_y      θ̇_y = δΩ_y − δv_x/R      ẋ = δv_x
//! δv̇_y = δa_y − g·θ_x      θ̇_x = δΩ_x + δv_y/R      ẏ = δv_y
//! δv̇_z = δa_z + 2ω_s²·δz  (the free-inertial vertical channel, unstable)
//! θ̇_z = δΩ_z
//! ```
//!
//! From zero initial conditions the Laplace transfers are `δx = δa_x/(s² + λ²) +
//! g·δΩ̇_y/(s²(s² + λ²))`, `θ_y = (δΩ̇_y − δa_x/R)/(s² + λ²)` with `λ² = ω_s²` (0 for the
//! flat Earth, `--no-schuler`), and `δz = δa_z/(s² − 2ω_s²)`. Their impulse responses are
//! the functions `s₁(v) = Σ_k (−λ²)^k v^{2k+1}/(2k+1)!` (`sin(ω_s v)/ω_s`; `sinh` for the
//! vertical channel), `c₂ = ∫s₁` and `s₃ = ∫c₂`. For a stationary input of one-sided PSD G
//! the variance at time t is `∫ G(f)·|F_t[h](2πf)|² df` with the exact finite-time transform
//! `F_t[h](ω) = ∫₀ᵗ h(v)e^{−iωv} dv` ([`transfer`]), as the flat double integral's kernel.

// The kernels' parts are indexed in step.
#![allow(clippy::needless_range_loop)]

use std::f64::consts::PI;

use realfft::num_complex::Complex;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

type C = Complex<f64>;

/// Standard gravity, m/s² (`--gravity`).
pub const STANDARD_GRAVITY_M_S2: f64 = 9.80665;
/// Mean Earth radius, m (the Schuler loop's R).
pub const EARTH_RADIUS_M: f64 = 6.371e6;
/// Largest initial tilt error accepted, rad: the error equations are first order in angles.
pub const MAX_TILT_ERROR_RAD: f64 = 0.1;

/// Gravity, the Schuler loop and initial-condition errors of a prediction or simulation.
/// The default is today's flat, gravity-free navigation from exact initial conditions.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(default)]
pub struct Navigation {
    /// Gravity, m/s² (`None`: none, the paper's Section 4.1).
    pub gravity_m_s2: Option<f64>,
    /// The Schuler loop on the horizontal channels and the vertical channel's `2g/R` (only
    /// with gravity).
    pub schuler: bool,
    /// Standard deviation of the initial angular-velocity error, per axis, rad/s (a constant
    /// drawn per realization).
    pub initial_angular_velocity_error_rad_s: f64,
    /// Standard deviation of the initial tilt error about x and y, rad.
    pub initial_tilt_error_rad: f64,
}

impl Navigation {
    /// Standard gravity with the Schuler loop.
    pub fn on_earth() -> Self {
        Navigation {
            gravity_m_s2: Some(STANDARD_GRAVITY_M_S2),
            schuler: true,
            ..Default::default()
        }
    }

    /// Whether anything differs from the flat, gravity-free, exactly initialised default.
    pub fn is_active(&self) -> bool {
        self.gravity_m_s2.is_some()
            || self.initial_angular_velocity_error_rad_s > 0.0
            || self.initial_tilt_error_rad > 0.0
    }

    /// Gravity, m/s² (0 without).
    pub fn gravity(&self) -> f64 {
        self.gravity_m_s2.unwrap_or(0.0)
    }

    /// Whether the Schuler loop is on (gravity and `schuler`).
    pub fn schuler_on(&self) -> bool {
        self.gravity_m_s2.is_some() && self.schuler
    }

    /// `λ² = ω_s² = g/R` of the horizontal channels (0: flat Earth).
    pub fn horizontal_lambda2(&self) -> f64 {
        if self.schuler_on() {
            self.gravity() / EARTH_RADIUS_M
        } else {
            0.0
        }
    }

    /// `λ² = −2ω_s²` of the vertical channel (0 without the Schuler loop).
    pub fn vertical_lambda2(&self) -> f64 {
        -2.0 * self.horizontal_lambda2()
    }

    /// `1/R` of the tilt's velocity feedback (0: flat Earth).
    pub fn inverse_radius(&self) -> f64 {
        if self.schuler_on() {
            1.0 / EARTH_RADIUS_M
        } else {
            0.0
        }
    }

    /// Checks the parameters (finite; gravity > 0; errors ≥ 0; tilt ≤ [`MAX_TILT_ERROR_RAD`]).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the field.
    pub fn validate(&self) -> Result<()> {
        if let Some(g) = self.gravity_m_s2 {
            if !(g.is_finite() && g > 0.0 && g <= 1e3) {
                return Err(Error::invalid(
                    "gravity_m_s2",
                    format!("must be finite, > 0 and at most 1e3 m/s², got {g}"),
                ));
            }
        }
        let s = self.initial_angular_velocity_error_rad_s;
        if !(s.is_finite() && (0.0..=1e3).contains(&s)) {
            return Err(Error::invalid(
                "initial_angular_velocity_error_rad_s",
                format!("must be finite, >= 0 and at most 1e3 rad/s, got {s}"),
            ));
        }
        let s = self.initial_tilt_error_rad;
        if !(s.is_finite() && (0.0..=MAX_TILT_ERROR_RAD).contains(&s)) {
            return Err(Error::invalid(
                "initial_tilt_error_rad",
                format!(
                    "must be finite, >= 0 and at most {MAX_TILT_ERROR_RAD} rad (the error \
                     equations are first order in angles), got {s}"
                ),
            ));
        }
        Ok(())
    }
}

/// The simulator's integration of the error equations over one step `h`: the trapezoidal
/// rule, solved exactly for each horizontal channel's coupled (δv, θ) pair and for the
/// vertical (δv, δz) pair (A-stable, second order: its error on the Schuler oscillation is
/// `(ω_s h)²/12` relative).
#[derive(Debug, Clone, Copy)]
pub struct Integrator {
    h: f64,
    g: f64,
    inv_r: f64,
    kappa2: f64,
}

impl Integrator {
    /// For `nav` and the step `h_s`.
    pub fn new(nav: &Navigation, h_s: f64) -> Self {
        Integrator {
            h: h_s,
            g: nav.gravity(),
            inv_r: nav.inverse_radius(),
            kappa2: -nav.vertical_lambda2(),
        }
    }

    /// Advances `vp = [velocity, position]` errors and the orientation errors `theta` from
    /// the inputs `ea = [δa before, δa after]` and `ew = [δΩ before, δΩ after]`.
    pub fn step(
        &self,
        vp: &mut [[f64; 3]; 2],
        theta: &mut [f64; 3],
        ea: [[f64; 3]; 2],
        ew: [[f64; 3]; 2],
    ) {
        let Integrator {
            h,
            g,
            inv_r,
            kappa2,
        } = *self;
        let q = 0.25 * h * h * g * inv_r;
        // x with θ_y (+), y with −θ_x.
        for (c, w, sign) in [(0usize, 1usize, 1.0), (1, 0, -1.0)] {
            let (v0, psi0) = (vp[0][c], sign * theta[w]);
            let (e0, e1) = (sign * ew[0][w], sign * ew[1][w]);
            let v1 = (v0 * (1.0 - q)
                + 0.5 * h * (ea[0][c] + ea[1][c])
                + h * g * psi0
                + 0.25 * h * h * g * (e0 + e1))
                / (1.0 + q);
            let psi1 = psi0 + 0.5 * h * (e0 + e1) - 0.5 * h * inv_r * (v0 + v1);
            vp[0][c] = v1;
            vp[1][c] += 0.5 * h * (v0 + v1);
            theta[w] = sign * psi1;
        }
        // Vertical: δv̇ = δa_z + κ²δz.
        let p = 0.25 * h * h * kappa2;
        let (v0, z0) = (vp[0][2], vp[1][2]);
        let sa = ea[0][2] + ea[1][2];
        let z1 = (z0 * (1.0 + p) + h * v0 + 0.25 * h * h * sa) / (1.0 - p);
        vp[0][2] = v0 + 0.5 * h * sa + 0.5 * h * kappa2 * (z0 + z1);
        vp[1][2] = z1;
        theta[2] += 0.5 * h * (ew[0][2] + ew[1][2]);
    }
}

/// Highest moment index kept by [`moments`].
const MOMENTS: usize = 16;
/// Terms of the λ-series (`|λ|t ≤ 1/4`: the 7th term is below 1e-17 of the first).
const SERIES_TERMS: usize = 7;
/// `|λ²|t²` up to which the series is used; above it the modal closed forms lose at most a
/// factor `6/(λt)² ≈ 100` to cancellation.
const SERIES_LIMIT: f64 = 1.0 / 16.0;

/// `I_n(y) = ∫₀¹ uⁿ e^{−iyu} du`, n = 0 … `count − 1` (≤ 15): forward recurrence
/// `iy·I_n = n·I_{n−1} − e^{−iy}` where it is stable (|y| ≥ 16), else the same recurrence run
/// backwards from n = 36 + 3|y| (Miller: the start's error shrinks by `∏ |y|/k < 1e-28`).
fn moments(y: f64, count: usize) -> [C; MOMENTS] {
    let e = C::from_polar(1.0, -y);
    let iy = C::new(0.0, y);
    let mut out = [C::new(0.0, 0.0); MOMENTS];
    if y.abs() >= MOMENTS as f64 {
        out[0] = (C::new(1.0, 0.0) - e) / iy;
        for n in 1..count {
            out[n] = (out[n - 1] * n as f64 - e) / iy;
        }
    } else {
        // `(iy·I + e)/n` with iy·I written out (iy is imaginary) and 1/n from a table: the
        // recurrence is a chain of dependent steps, and a division per step doubled its cost.
        let inv = reciprocals();
        let (mut re, mut im) = (0.0f64, 0.0f64);
        let start = 36 + (3.0 * y.abs()).ceil() as usize;
        for n in (1..=start).rev() {
            let r = inv[n];
            (re, im) = ((e.re - y * im) * r, (e.im + y * re) * r);
            if n - 1 < MOMENTS {
                out[n - 1] = C::new(re, im);
            }
        }
    }
    out
}

/// `1/n` for the backward recurrence of [`moments`] (its start is at most `36 + 3·16`).
fn reciprocals() -> &'static [f64; 90] {
    static TABLE: std::sync::OnceLock<[f64; 90]> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| std::array::from_fn(|n| if n == 0 { 0.0 } else { 1.0 / n as f64 }))
}

/// The non-oscillating parts `(A_n, B_n)` of `I_n(y) = A_n e^{−iy} + B_n` (forward
/// recurrence; for |y| ≥ 16 only).
fn moment_parts(y: f64, count: usize) -> [(C, C); MOMENTS] {
    let iy = C::new(0.0, y);
    let mut out = [(C::new(0.0, 0.0), C::new(0.0, 0.0)); MOMENTS];
    out[0] = (-1.0 / iy, 1.0 / iy);
    for n in 1..count {
        let (a, b) = out[n - 1];
        out[n] = ((a * n as f64 - 1.0) / iy, b * n as f64 / iy);
    }
    out
}

/// Terms of the λ-series needed for `|μ| = |λ²|t² ≤ 1/16`: until `|μ|^k/(2k+1)! < 1e-17`.
fn series_terms(mu: f64) -> usize {
    let mut p = 1.0;
    for k in 1..SERIES_TERMS {
        p *= mu.abs();
        if p / factorial(2 * k + 1) < 1e-17 {
            return k;
        }
    }
    SERIES_TERMS
}

fn factorial(n: usize) -> f64 {
    (1..=n).map(|k| k as f64).product()
}

/// `φ₁(z) = (e^z − 1)/z` (series near 0).
fn phi1(z: C) -> C {
    if z.norm() < 0.5 {
        let mut term = C::new(1.0, 0.0);
        let mut sum = term;
        for j in 1..20 {
            term = term * z / (j + 1) as f64;
            sum += term;
        }
        sum
    } else {
        (z.exp() - 1.0) / z
    }
}

/// The finite-time transforms at one (t, ω) of the three responses of a channel with
/// parameter `λ²`: `f1 = F_t[s₁]`, `f3 = F_t[s₃]`, `fc2 = F_t[c₂]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transfer {
    /// `F_t[s₁]`: linear acceleration to position, angular acceleration to tilt.
    pub f1: C,
    /// `F_t[s₃]`: angular acceleration to position (times g).
    pub f3: C,
    /// `F_t[c₂]`: angular velocity to position.
    pub fc2: C,
}

/// `F_t[h](ω)` of `s₁`, `s₃` and `c₂` for `λ²` at time `t_s` and angular frequency
/// `omega_rad_s`: a series in `λ²t²` (`|λ|t ≤ 1/4`) over the moments `I_n(ωt)`, else the
/// modes `e^{±rv}`, `r² = −λ²`, with `F_t[e^{ρv}] = t·φ₁((ρ − iω)t)` (no singularity at
/// resonance).
pub fn transfer(t_s: f64, omega_rad_s: f64, lambda2: f64) -> Transfer {
    let y = omega_rad_s * t_s;
    transfer_with(
        t_s,
        omega_rad_s,
        lambda2,
        &moments(y, moment_count(t_s, lambda2)),
    )
}

/// The moments [`transfer`] needs at `t_s` for `λ²`.
fn moment_count(t_s: f64, lambda2: f64) -> usize {
    let mu = -lambda2 * t_s * t_s;
    if mu.abs() <= SERIES_LIMIT {
        2 * series_terms(mu) + 2
    } else {
        2
    }
}

/// [`transfer`] from the moments `m = I_n(ωt)` (at least [`moment_count`] of them): one set
/// serves both channels at one (t, ω).
fn transfer_with(t_s: f64, omega_rad_s: f64, lambda2: f64, m: &[C; MOMENTS]) -> Transfer {
    let t = t_s;
    let mu = -lambda2 * t * t;
    if mu.abs() <= SERIES_LIMIT {
        let terms = series_terms(mu);
        let (mut f1, mut f3, mut fc2) = (C::new(0.0, 0.0), C::new(0.0, 0.0), C::new(0.0, 0.0));
        let mut p = 1.0;
        for k in 0..terms {
            f1 += m[2 * k + 1] * (p / factorial(2 * k + 1));
            fc2 += m[2 * k + 2] * (p / factorial(2 * k + 2));
            f3 += m[2 * k + 3] * (p / factorial(2 * k + 3));
            p *= mu;
            if mu == 0.0 {
                break;
            }
        }
        return Transfer {
            f1: f1 * t * t,
            f3: f3 * t.powi(4),
            fc2: fc2 * t.powi(3),
        };
    }
    let r = if lambda2 > 0.0 {
        C::new(0.0, lambda2.sqrt())
    } else {
        C::new((-lambda2).sqrt(), 0.0)
    };
    let iw = C::new(0.0, omega_rad_s);
    let e = |rho: C| phi1((rho - iw) * t) * t;
    let (ep, em) = (e(r), e(-r));
    let r2 = r * r;
    let f1 = (ep - em) / (r * 2.0);
    Transfer {
        f1,
        f3: (f1 - m[1] * (t * t)) / r2,
        fc2: (ep + em - m[0] * (2.0 * t)) / (r2 * 2.0),
    }
}

/// The parts `(A, B)` of each transform, `F = A·e^{−iωt} + B` (for ωt ≥ 16): the kernel's
/// average over its oscillation is `|A|² + |B|²`.
fn transfer_parts(t_s: f64, omega_rad_s: f64, lambda2: f64) -> [(C, C); 3] {
    let t = t_s;
    let y = omega_rad_s * t;
    let mu = -lambda2 * t * t;
    let terms = if mu.abs() <= SERIES_LIMIT {
        series_terms(mu)
    } else {
        1
    };
    let m = moment_parts(y, 2 * terms + 2);
    let scale = |(a, b): (C, C), s: f64| (a * s, b * s);
    if mu.abs() <= SERIES_LIMIT {
        let mut out = [(C::new(0.0, 0.0), C::new(0.0, 0.0)); 3];
        let mut p = 1.0;
        for k in 0..terms {
            for (j, n) in [(0, 2 * k + 1), (1, 2 * k + 3), (2, 2 * k + 2)] {
                let c = p / factorial(n);
                out[j].0 += m[n].0 * c;
                out[j].1 += m[n].1 * c;
            }
            p *= mu;
            if mu == 0.0 {
                break;
            }
        }
        return [
            scale(out[0], t * t),
            scale(out[1], t.powi(4)),
            scale(out[2], t.powi(3)),
        ];
    }
    let r = if lambda2 > 0.0 {
        C::new(0.0, lambda2.sqrt())
    } else {
        C::new((-lambda2).sqrt(), 0.0)
    };
    let iw = C::new(0.0, omega_rad_s);
    let e = |rho: C| ((rho * t).exp() / (rho - iw), -1.0 / (rho - iw));
    let (ep, em) = (e(r), e(-r));
    let r2 = r * r;
    let f1 = ((ep.0 - em.0) / (r * 2.0), (ep.1 - em.1) / (r * 2.0));
    let p1 = scale(m[1], t * t);
    let p0 = scale(m[0], 2.0 * t);
    [
        f1,
        ((f1.0 - p1.0) / r2, (f1.1 - p1.1) / r2),
        (
            (ep.0 + em.0 - p0.0) / (r2 * 2.0),
            (ep.1 + em.1 - p0.1) / (r2 * 2.0),
        ),
    ]
}

/// The deterministic responses at `t_s`: `(s₁(t), c₂(t), s₃(t))` for `λ²`.
pub fn responses(t_s: f64, lambda2: f64) -> (f64, f64, f64) {
    let t = t_s;
    let mu = -lambda2 * t * t;
    if mu.abs() <= SERIES_LIMIT {
        let (mut s1, mut c2, mut s3) = (0.0, 0.0, 0.0);
        let mut p = 1.0;
        for k in 0..SERIES_TERMS {
            s1 += p / factorial(2 * k + 1);
            c2 += p / factorial(2 * k + 2);
            s3 += p / factorial(2 * k + 3);
            p *= mu;
        }
        return (s1 * t, c2 * t * t, s3 * t.powi(3));
    }
    if lambda2 > 0.0 {
        let w = lambda2.sqrt();
        let x = w * t;
        (
            x.sin() / w,
            (1.0 - x.cos()) / lambda2,
            (t - x.sin() / w) / lambda2,
        )
    } else {
        let k = (-lambda2).sqrt();
        let x = k * t;
        (
            x.sinh() / k,
            (x.cosh() - 1.0) / (-lambda2),
            (x.sinh() / k - t) / (-lambda2),
        )
    }
}

/// Number of kernel integrals kept per time ([`NavKernels`]).
pub const PARTS: usize = 9;

/// The products of transforms integrated against the accelerometer PSD, per time:
/// horizontal `|F1|², |F3|², |Fc2|², Re F1F3*, Re F1Fc2*, Re F3Fc2*`, vertical
/// `|F1|², |Fc2|², Re F1Fc2*`.
fn kernel_values(t: f64, f_hz: f64, lh: f64, lv: f64) -> [f64; PARTS] {
    let w = 2.0 * PI * f_hz;
    let m = moments(w * t, moment_count(t, lh).max(moment_count(t, lv)));
    let h = transfer_with(t, w, lh, &m);
    let v = if lv.to_bits() == lh.to_bits() {
        h
    } else {
        transfer_with(t, w, lv, &m)
    };
    let re = |a: C, b: C| (a * b.conj()).re;
    [
        h.f1.norm_sqr(),
        h.f3.norm_sqr(),
        h.fc2.norm_sqr(),
        re(h.f1, h.f3),
        re(h.f1, h.fc2),
        re(h.f3, h.fc2),
        v.f1.norm_sqr(),
        v.fc2.norm_sqr(),
        re(v.f1, v.fc2),
    ]
}

fn kernel_averages(t: f64, f_hz: f64, lh: f64, lv: f64) -> [f64; PARTS] {
    let w = 2.0 * PI * f_hz;
    let h = transfer_parts(t, w, lh);
    let v = if lv.to_bits() == lh.to_bits() {
        h
    } else {
        transfer_parts(t, w, lv)
    };
    let sq = |p: (C, C)| p.0.norm_sqr() + p.1.norm_sqr();
    let re = |a: (C, C), b: (C, C)| (a.0 * b.0.conj()).re + (a.1 * b.1.conj()).re;
    [
        sq(h[0]),
        sq(h[1]),
        sq(h[2]),
        re(h[0], h[1]),
        re(h[0], h[2]),
        re(h[1], h[2]),
        sq(v[0]),
        sq(v[2]),
        re(v[0], v[2]),
    ]
}

/// The kernels split as `K_j = S_j + Re(C_j·e^{−iωt})` (for ωt ≥ 16): with `F = A·e^{−iωt} + B`,
/// `|F|²` has `S = |A|² + |B|²`, `C = 2AB̄`, and `Re(F_a F̄_b)` has `S = Re(A_aĀ_b + B_aB̄_b)`,
/// `C = A_aB̄_b + A_bB̄_a`; `S` is [`kernel_averages`].
fn kernel_split(t: f64, f_hz: f64, lh: f64, lv: f64) -> ([f64; PARTS], [C; PARTS]) {
    let w = 2.0 * PI * f_hz;
    let h = transfer_parts(t, w, lh);
    let v = if lv.to_bits() == lh.to_bits() {
        h
    } else {
        transfer_parts(t, w, lv)
    };
    let sq = |p: (C, C)| p.0.norm_sqr() + p.1.norm_sqr();
    let re = |a: (C, C), b: (C, C)| (a.0 * b.0.conj()).re + (a.1 * b.1.conj()).re;
    let osc = |a: (C, C), b: (C, C)| a.0 * b.1.conj() + b.0 * a.1.conj();
    (
        [
            sq(h[0]),
            sq(h[1]),
            sq(h[2]),
            re(h[0], h[1]),
            re(h[0], h[2]),
            re(h[1], h[2]),
            sq(v[0]),
            sq(v[2]),
            re(v[0], v[2]),
        ],
        [
            osc(h[0], h[0]),
            osc(h[1], h[1]),
            osc(h[2], h[2]),
            osc(h[0], h[1]),
            osc(h[0], h[2]),
            osc(h[1], h[2]),
            osc(v[0], v[0]),
            osc(v[2], v[2]),
            osc(v[0], v[2]),
        ],
    )
}

/// The rule of one piece of a term's band in [`kernels_by_component`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Rule {
    /// `[lo, 1/(2t)]`: the kernels from [`FirstHalfPeriod`].
    First,
    /// Half-period panels ([`crate::quad::integrate_vector`]).
    Panels,
    /// Filon's rule on log panels ([`crate::quad::integrate_split`]).
    Split,
}

/// Chebyshev points (first kind) of [`FirstHalfPeriod`].
const FIRST_NODES: usize = 20;

/// The kernels on `[0, 1/(2t)]` as their interpolant on [`FIRST_NODES`] Chebyshev points:
/// `|F_t|²` and the cross terms are entire in f and vary on the scale 1/t, so on half a
/// period (`ωt ≤ π`) the interpolant's error is of order `(π/2)^n/(2^{n−1} n!)`, below 1e-17
/// for n = 20 (tested to 1e-13 against the kernels). A term's integral over the first half
/// period (log panels from 1/T, or tanh-sinh from 0) then costs 20 kernel evaluations per
/// time, not hundreds.
struct FirstHalfPeriod {
    b: f64,
    nodes: [f64; FIRST_NODES],
    weights: [f64; FIRST_NODES],
    values: [[f64; PARTS]; FIRST_NODES],
}

impl FirstHalfPeriod {
    fn new(t: f64, lh: f64, lv: f64) -> Self {
        let b = 0.5 / t;
        let n = FIRST_NODES;
        let theta = |k: usize| PI * (k as f64 + 0.5) / n as f64;
        let nodes: [f64; FIRST_NODES] = std::array::from_fn(|k| 0.5 * b * (1.0 - theta(k).cos()));
        let weights = std::array::from_fn(|k| {
            let s = theta(k).sin();
            if k % 2 == 0 {
                s
            } else {
                -s
            }
        });
        let values = std::array::from_fn(|k| kernel_values(t, nodes[k], lh, lv));
        FirstHalfPeriod {
            b,
            nodes,
            weights,
            values,
        }
    }

    /// The interpolant at `f_hz` ∈ [0, 1/(2t)] (barycentric form).
    fn at(&self, f_hz: f64) -> [f64; PARTS] {
        debug_assert!((0.0..=self.b * (1.0 + 1e-12)).contains(&f_hz));
        let mut num = [0.0; PARTS];
        let mut den = 0.0;
        for k in 0..FIRST_NODES {
            let d = f_hz - self.nodes[k];
            if d == 0.0 {
                return self.values[k];
            }
            let c = self.weights[k] / d;
            den += c;
            for j in 0..PARTS {
                num[j] += c * self.values[k][j];
            }
        }
        num.map(|v| v / den)
    }
}

/// Periods of `1/t` above which [`kernels_by_component`] splits the kernels (ωt ≥ 6π > 16,
/// where [`transfer_parts`]' forward recurrence is stable).
const SPLIT_PERIODS: f64 = 3.0;

/// The kernel integrals `∫G·K_j df` at each time (absolute, unit gains).
#[derive(Debug, Clone, PartialEq)]
pub struct NavKernels {
    /// Times, s.
    pub time_s: Vec<f64>,
    /// `[part][time]`, in the order of [`PARTS`].
    pub parts: [Vec<f64>; PARTS],
}

/// The kernels integrated against `band` at `times` (the rule of [`crate::quad`]: the first
/// half period, half-period panels over 400 periods, then the period average), and those of
/// each of its components named in `components` (its terms with that
/// [`crate::psd::BandLimitedTerm::component`]) from the same per-term integrals: the
/// components' kernels cost only their sums.
pub(crate) fn kernels_by_component(
    band: &crate::psd::BandLimitedModel,
    times: &[f64],
    nav: &Navigation,
    components: &[String],
) -> (NavKernels, Vec<NavKernels>) {
    use crate::psd::Psd;
    use rayon::prelude::*;
    let (lh, lv) = (nav.horizontal_lambda2(), nav.vertical_lambda2());
    let terms: Vec<(&crate::psd::BandLimitedTerm, Option<usize>)> = band
        .terms
        .iter()
        .filter(|x| x.lo_hz < x.hi_hz)
        .map(|t| (t, components.iter().position(|c| c == &t.component)))
        .collect();
    let n_comp = components.len();
    // Above `split_from(t)` the transforms are `A·e^{−iωt} + B` with smooth A, B (ωt ≥ 16, and
    // clear of the Schuler resonance's poles of A and B at f_s): a power-law term's integral
    // there is Filon's ([`crate::quad::integrate_split`], the oscillation integrated on log
    // panels), below it the rule of [`crate::quad`] on half periods. Other shapes (measured,
    // read-out notches) keep that rule on their whole band.
    let schuler_hz = if lh > 0.0 {
        lh.sqrt() / (2.0 * PI)
    } else {
        0.0
    };
    let split_from = |t: f64| (SPLIT_PERIODS / t).max(3.0 * schuler_hz);
    let smooth: Vec<bool> = terms
        .iter()
        .map(|(t, _)| matches!(t.shape(), crate::psd::Shape::PowerLaw(_)))
        .collect();
    // Analytic at f = 0 (a power law of non-negative integer exponent): the first half period
    // by 16-point Gauss–Legendre, exact there, instead of tanh-sinh per part.
    let analytic: Vec<bool> = terms
        .iter()
        .map(|(t, _)| match t.shape() {
            crate::psd::Shape::PowerLaw(p) => p.exponent() >= 0.0 && p.exponent().fract() == 0.0,
            _ => false,
        })
        .collect();
    let per_time: Vec<Vec<[f64; PARTS]>> = times
        .par_iter()
        .map(|&t| {
            // Each term's band in pieces: below half a period of 1/t (the kernels from a
            // Chebyshev interpolant, [`FirstHalfPeriod`]), half-period panels up to
            // `split_from(t)`, then Filon's split rule. Pieces with one band and rule share
            // the nodes (each term's integral is the one it would have alone, to the bit).
            let half = 0.5 / t;
            let x = split_from(t);
            let mut pieces: Vec<(usize, f64, f64, Rule)> = Vec::new();
            for (i, (term, _)) in terms.iter().enumerate() {
                let (lo, hi) = (term.lo_hz, term.hi_hz);
                let split_at = if smooth[i] && hi - lo.max(x) >= 2.0 / t {
                    lo.max(x)
                } else {
                    hi
                };
                let first_end = half.min(split_at);
                if lo < first_end {
                    pieces.push((i, lo, first_end, Rule::First));
                }
                if lo.max(half) < split_at {
                    pieces.push((i, lo.max(half), split_at, Rule::Panels));
                }
                if split_at < hi {
                    pieces.push((i, split_at, hi, Rule::Split));
                }
            }
            let mut groups: Vec<Vec<usize>> = Vec::new();
            for (k, p) in pieces.iter().enumerate() {
                match groups.iter_mut().find(|g| {
                    let q = pieces[g[0]];
                    q.1.to_bits() == p.1.to_bits()
                        && q.2.to_bits() == p.2.to_bits()
                        && q.3 == p.3
                        && (p.1 > 0.0 || analytic[q.0] == analytic[p.0])
                }) {
                    Some(g) => g.push(k),
                    None => groups.push(vec![k]),
                }
            }
            let first = std::cell::OnceCell::new();
            let mut of_term = vec![[0.0; PARTS]; terms.len()];
            for group in &groups {
                let (term, lo, hi, rule) = pieces[group[0]];
                let g = |f: f64, out: &mut [f64]| {
                    for (o, &k) in out.iter_mut().zip(group) {
                        *o = terms[pieces[k].0].0.psd(f);
                    }
                };
                let v = match rule {
                    Rule::Split => crate::quad::integrate_split(&g, group.len(), lo, hi, t, &|f| {
                        kernel_split(t, f, lh, lv)
                    }),
                    Rule::Panels => crate::quad::integrate_vector(
                        &g,
                        group.len(),
                        lo,
                        hi,
                        1.0 / t,
                        false,
                        &|f| kernel_values(t, f, lh, lv),
                        &|f| kernel_averages(t, f, lh, lv),
                    ),
                    Rule::First => {
                        let k: &FirstHalfPeriod =
                            first.get_or_init(|| FirstHalfPeriod::new(t, lh, lv));
                        crate::quad::integrate_vector(
                            &g,
                            group.len(),
                            lo,
                            hi,
                            1.0 / t,
                            analytic[term],
                            &|f| k.at(f),
                            &|f| k.at(f),
                        )
                    }
                };
                for (&k, v) in group.iter().zip(v) {
                    let o = &mut of_term[pieces[k].0];
                    for j in 0..PARTS {
                        o[j] += v[j];
                    }
                }
            }
            // [0]: the whole band; [1 + c]: component c; summed in the terms' order.
            let mut total = vec![[0.0; PARTS]; 1 + n_comp];
            for (&(_, comp), v) in terms.iter().zip(&of_term) {
                for j in 0..PARTS {
                    total[0][j] += v[j];
                    if let Some(c) = comp {
                        total[1 + c][j] += v[j];
                    }
                }
            }
            total
        })
        .collect();
    let of = |i: usize| NavKernels {
        time_s: times.to_vec(),
        parts: std::array::from_fn(|j| per_time.iter().map(|v| v[i][j]).collect()),
    };
    (of(0), (0..n_comp).map(|c| of(1 + c)).collect())
}

/// One noise source's gains for [`bounds`]: its kernels, its flat double-integral variance
/// (for yaw) and its 6×6 output cross-spectral gain (noise scale included).
pub(crate) struct SourceGains<'a> {
    pub kernels: &'a NavKernels,
    pub double_integral: &'a [f64],
    pub p: [[f64; 6]; 6],
}

/// The 95 % bounds of the navigation errors.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct NavBounds {
    pub position: [Vec<f64>; 3],
    pub tilt_position: [Vec<f64>; 3],
    pub orientation: [Vec<f64>; 3],
}

fn mat3(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
}

fn trace(a: &[[f64; 3]; 3]) -> f64 {
    a[0][0] + a[1][1] + a[2][2]
}

/// `1.95996·√(second moment)` of the position, its tilt part and the orientation at each time:
/// the Gaussian noise terms of every source, the initial-condition terms (Gaussian in the
/// initial errors) and the initial rate error's bias `Ω₀ᵀM_kΩ₀` and cross term
/// `2Ω₀ᵀM_k δΩ` (their second moments: a Gaussian approximation of a mixture). `quadratic`
/// holds the estimator's `M_k`.
pub(crate) fn bounds(
    sources: &[SourceGains<'_>],
    quadratic: &[[[f64; 3]; 3]; 6],
    nav: &Navigation,
) -> NavBounds {
    let times = &sources[0].kernels.time_s;
    let n = times.len();
    let g = nav.gravity();
    let inv_r = nav.inverse_radius();
    let (lh, lv) = (nav.horizontal_lambda2(), nav.vertical_lambda2());
    let s_w = nav.initial_angular_velocity_error_rad_s;
    let s_t = nav.initial_tilt_error_rad;
    let (w2, t2) = (s_w * s_w, s_t * s_t);
    let mm: Vec<[[f64; 3]; 3]> = (0..3).map(|k| mat3(&quadratic[k], &quadratic[k])).collect();
    // E[(Ω₀ᵀMΩ₀)²] = σ⁴(tr(M)² + 2tr(M²)).
    let bias2: Vec<f64> = (0..3)
        .map(|k| w2 * w2 * (trace(&quadratic[k]).powi(2) + 2.0 * trace(&mm[k])))
        .collect();
    let mut pos = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
    let mut tilt = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
    let mut ori = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
    for s in sources {
        let k = &s.kernels.parts;
        let p = &s.p;
        let c: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| p[3 + i][3 + j]));
        // 4σ²·tr(M_k M_k C): the expected cross term's gain.
        let cross: Vec<f64> = (0..3)
            .map(|a| 4.0 * w2 * trace(&mat3(&mm[a], &c)))
            .collect();
        for i in 0..n {
            // x: δa_x with g·δΩ̇_y (+); y: δa_y with g·δΩ̇_x (−).
            for (a, w, sign) in [(0usize, 4usize, 1.0), (1, 3, -1.0)] {
                pos[a][i] += p[a][a] * k[0][i]
                    + g * g * p[w][w] * k[1][i]
                    + 2.0 * g * sign * p[a][w] * k[3][i]
                    + cross[a] * k[2][i];
                tilt[a][i] += g * g * p[w][w] * k[1][i];
                // θ_y = F1(δΩ̇_y − δa_x/R), θ_x = F1(δΩ̇_x + δa_y/R).
                let o = w - 3;
                ori[o][i] +=
                    k[0][i] * (p[w][w] - 2.0 * sign * p[a][w] * inv_r + p[a][a] * inv_r * inv_r);
            }
            pos[2][i] += p[2][2] * k[6][i] + cross[2] * k[7][i];
            ori[2][i] += p[5][5] * s.double_integral[i];
        }
    }
    for (i, &t) in times.iter().enumerate() {
        let (s1h, c2h, s3h) = responses(t, lh);
        let (_, c2v, _) = responses(t, lv);
        for a in 0..2 {
            let ic = g * g * (w2 * s3h * s3h + t2 * c2h * c2h);
            pos[a][i] += ic + bias2[a] * c2h * c2h;
            tilt[a][i] += ic;
            ori[a][i] += w2 * s1h * s1h + t2 * (1.0 - lh * c2h).powi(2);
        }
        pos[2][i] += bias2[2] * c2v * c2v;
        ori[2][i] += w2 * t * t;
    }
    let p95 = |v: [Vec<f64>; 3]| {
        v.map(|x| {
            x.into_iter()
                .map(|v| crate::stats::P95_FACTOR * v.max(0.0).sqrt())
                .collect()
        })
    };
    NavBounds {
        position: p95(pos),
        tilt_position: p95(tilt),
        orientation: p95(ori),
    }
}

/// Where the analysis of navigation on Earth ends: the tilt 95 % bound at which the
/// horizontal channels are no longer first order, and the vertical's second-order tilt term
/// no longer its leading nonlinear one (`linear_analysis_valid_until_s`).
pub const DOMAIN_TILT_RAD: f64 = 0.1;

/// The mean of the vertical position error's second-order tilt term at `time_s`: a navigator
/// resolving the specific force `g·ẑ` through a tilt θ reads `g cos θ`, a vertical acceleration
/// error `−g(θ_x² + θ_y²)/2 + O(θ⁴)` whose mean is `b(t) = −(g/2)(σ_x² + σ_y²)`, fed through
/// the vertical channel `z̈ = κ²z + b` (κ² = 2g/R with the Schuler loop, 0 flat) from rest.
/// σ from the tilt 95 % bounds `ori95_x`, `ori95_y` (÷ [`crate::stats::P95_FACTOR`]), interpolated log-log between
/// the output times (a power law below the first); the channel integrated by the implicit
/// trapezoid on 4096 log-spaced steps (exact for a flat Earth's power laws to ~1e-5).
pub fn vertical_tilt_mean_m(
    nav: &Navigation,
    time_s: &[f64],
    ori95_x: &[f64],
    ori95_y: &[f64],
) -> Vec<f64> {
    const STEPS: usize = 4096;
    let g = nav.gravity();
    if g == 0.0 || time_s.is_empty() {
        return vec![0.0; time_s.len()];
    }
    let var: Vec<f64> = ori95_x
        .iter()
        .zip(ori95_y)
        .map(|(x, y)| (x * x + y * y) / crate::stats::P95_FACTOR.powi(2))
        .collect();
    let (t0, t_end) = (time_s[0], time_s[time_s.len() - 1]);
    // The grid only rises: the interval of each node by a cursor, and each interval's
    // exponent once (the values of `tilt_variance_at`, to the bit, at a fraction of its cost).
    let exponents: Vec<f64> = (0..time_s.len().saturating_sub(1))
        .map(|i| log_log_exponent(time_s, &var, i, i + 1))
        .collect();
    let kappa2 = -nav.vertical_lambda2();
    let start = t0 / 64.0;
    let ratio = (t_end / start).powf(1.0 / STEPS as f64);
    let mut grid = Vec::with_capacity(STEPS + 2);
    grid.push(0.0);
    let mut t = start;
    for _ in 0..=STEPS {
        grid.push(t.min(t_end));
        t *= ratio;
    }
    // The variance along the grid: in each interval of the output times `va·(u/ta)^p`, exact
    // (`tilt_variance_in`) at the interval's first grid point and then by the factor `ratio^p`
    // per grid step (the grid is geometric; one multiplication instead of a `powf`, equal to
    // ~1e-14 over an interval's steps). Clamped points at the end are evaluated exactly.
    let cursor = std::cell::Cell::new((usize::MAX, 0.0f64, 0.0f64, 0.0f64));
    let var_at = |u: f64| {
        let (mut j, prev_u, prev_v, step) = cursor.get();
        let from = if j == usize::MAX { 0 } else { j };
        j = from;
        while j < time_s.len() && time_s[j] < u {
            j += 1;
        }
        // The next point of the geometric grid (built as `t *= ratio`, so equal to the bit).
        let next = u.to_bits() == (prev_u * ratio).to_bits();
        let same = j == from && step > 0.0 && next && u < t_end;
        let (v, step) = if same {
            (prev_v * step, step)
        } else {
            let v = tilt_variance_in(time_s, &var, u, j, Some(&exponents));
            // The factor per grid step of the law `tilt_variance_in` uses at u (0: none).
            let step = if u <= 0.0 {
                0.0
            } else {
                let n = time_s.len();
                let (i0, i1) = match j {
                    0 => (0, 1.min(n - 1)),
                    j if j >= n => (n - 2.min(n - 1), n - 1),
                    j => (j - 1, j),
                };
                let (ta, tb, va, vb) = (time_s[i0], time_s[i1], var[i0], var[i1]);
                if i0 == i1 || va <= 0.0 || vb <= 0.0 || tb <= ta {
                    if va > 0.0 {
                        ratio.powi(3)
                    } else {
                        0.0
                    }
                } else {
                    ratio.powf(exponents[i0])
                }
            };
            (v, step)
        };
        cursor.set((j, u, v, step));
        v
    };
    let b = |u: f64| -0.5 * g * var_at(u);
    let mut z = vec![0.0; grid.len()];
    let (mut zc, mut vc, mut bc) = (0.0f64, 0.0f64, b(0.0));
    for k in 1..grid.len() {
        let h = grid[k] - grid[k - 1];
        let b1 = b(grid[k]);
        let p = 0.25 * h * h * kappa2;
        let z1 = (zc * (1.0 + p) + h * vc + 0.25 * h * h * (bc + b1)) / (1.0 - p);
        vc += 0.5 * h * (bc + b1) + 0.5 * h * kappa2 * (zc + z1);
        zc = z1;
        bc = b1;
        z[k] = zc;
    }
    time_s
        .iter()
        .map(|&t| {
            let j = grid.partition_point(|&u| u < t).clamp(1, grid.len() - 1);
            let (ua, ub) = (grid[j - 1], grid[j]);
            if ub <= ua {
                return z[j];
            }
            z[j - 1] + (z[j] - z[j - 1]) * (t - ua) / (ub - ua)
        })
        .collect()
}

/// A variance tabulated at the output times `time_s`, at `u`: log-log between them, a `u³`
/// power law below the first (the tilt of white angular acceleration), the last two's power
/// law beyond the last.
pub(crate) fn tilt_variance_at(time_s: &[f64], var: &[f64], u: f64) -> f64 {
    let j = time_s.partition_point(|&t| t < u);
    tilt_variance_in(time_s, var, u, j, None)
}

/// The log-log exponent between the tabulated points `i0 < i1` (clamped to ±8).
fn log_log_exponent(time_s: &[f64], var: &[f64], i0: usize, i1: usize) -> f64 {
    let (ta, tb, va, vb) = (time_s[i0], time_s[i1], var[i0], var[i1]);
    ((vb / va).ln() / (tb / ta).ln()).clamp(-8.0, 8.0)
}

/// [`tilt_variance_at`] with `j` the number of times below `u`, and optionally each
/// interval's exponent ([`log_log_exponent`] of `(i, i + 1)`) computed beforehand.
fn tilt_variance_in(
    time_s: &[f64],
    var: &[f64],
    u: f64,
    j: usize,
    exponents: Option<&[f64]>,
) -> f64 {
    if time_s.is_empty() {
        return 0.0;
    }
    if u <= 0.0 {
        // The limit at 0: an initial tilt error's variance when the first two are level.
        let flat = var.len() > 1 && var[0] > 0.0 && (var[1] / var[0] - 1.0).abs() < 1e-9;
        return if flat { var[0] } else { 0.0 };
    }
    let (i0, i1) = match j {
        0 => (0, 1.min(time_s.len() - 1)),
        j if j >= time_s.len() => (time_s.len() - 2.min(time_s.len() - 1), time_s.len() - 1),
        j => (j - 1, j),
    };
    let (ta, tb, va, vb) = (time_s[i0], time_s[i1], var[i0], var[i1]);
    if i0 == i1 || va <= 0.0 || vb <= 0.0 || tb <= ta {
        return if va > 0.0 { va * (u / ta).powi(3) } else { 0.0 };
    }
    let p = match exponents {
        Some(e) => e[i0],
        None => log_log_exponent(time_s, var, i0, i1),
    };
    va * (u / ta).powf(p)
}

/// `linear_analysis_valid_until_s` per axis (`None`: it holds at every output time): x and y
/// until the tilt 95 % bound of the axis that tilts into them (θ_y for x, θ_x for y) reaches
/// [`DOMAIN_TILT_RAD`] (at 0.1 rad `sin θ` and `g cos θ` depart from their first-order forms by
/// 0.17 % and 0.5 %; the strapdown simulator's horizontal bounds stay within 4 % of the
/// linear ones to ≈0.3 rad and leave 10 % at ≈1 rad, docs/validation.md); z, whose bounds carry
/// the second-order tilt term (`g cos θ`'s next term, `gθ⁴/24`, is θ²/12 of it: 0.08 % at
/// 0.1 rad), until the earlier of the two.
pub fn linear_domain_s(time_s: &[f64], ori95: [&[f64]; 2]) -> [Option<f64>; 3] {
    let cross = |v: &[f64], level: f64| crate::stats::crossing_time_s(time_s, v, level);
    let x = cross(ori95[1], DOMAIN_TILT_RAD);
    let y = cross(ori95[0], DOMAIN_TILT_RAD);
    let z = [x, y].into_iter().flatten().reduce(f64::min);
    [x, y, z]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tilt term's mean on the fine grid against a closed form and against the grid
    /// evaluated point by point: a tilt variance `A·u³` (white angular acceleration) on a flat
    /// Earth gives `z̄(t) = −(g/2)·A·∫₀ᵗ (t − u)u³ du = −(g/2)·A·t⁵/20`; the grid's steps are
    /// second order (4096 geometric steps: 2.1e-5 here, at the earliest times); the per-step factors `ratio^p` equal the
    /// point-by-point `tilt_variance_at` to 1e-13 on a tabulation with bends.
    #[test]
    fn vertical_tilt_mean_is_the_closed_form_and_the_pointwise_grid() {
        let nav = Navigation {
            schuler: false,
            ..Navigation::on_earth()
        };
        let g = nav.gravity();
        let a = 1e-9;
        let time_s: Vec<f64> = (1..=200).map(|i| i as f64 * 5.0).collect();
        let ori = |v: f64| (v.sqrt() * crate::stats::P95_FACTOR) / 2f64.sqrt();
        let o: Vec<f64> = time_s.iter().map(|&t| ori(a * t.powi(3))).collect();
        let z = vertical_tilt_mean_m(&nav, &time_s, &o, &o);
        let mut worst = 0.0f64;
        for (t, z) in time_s.iter().zip(&z) {
            let want = -0.5 * g * a * t.powi(5) / 20.0;
            worst = worst.max((z / want - 1.0).abs());
        }
        assert!(worst < 3e-5, "closed form: {worst:e}");
        // A tabulation with bends (a power law changing slope) and the Schuler loop.
        let nav = Navigation::on_earth();
        let var: Vec<f64> = time_s
            .iter()
            .map(|&t| 1e-10 * t.powi(3) / (1.0 + (t / 300.0).powi(2)) + 1e-12 * t)
            .collect();
        let o: Vec<f64> = var.iter().map(|&v| ori(v)).collect();
        let z = vertical_tilt_mean_m(&nav, &time_s, &o, &o);
        // The same grid and steps with the variance evaluated at every point.
        let total: Vec<f64> = o
            .iter()
            .map(|x| 2.0 * x * x / crate::stats::P95_FACTOR.powi(2))
            .collect();
        let (t0, t_end) = (time_s[0], time_s[time_s.len() - 1]);
        let start = t0 / 64.0;
        let ratio = (t_end / start).powf(1.0 / 4096.0);
        let mut grid = vec![0.0];
        let mut t = start;
        for _ in 0..=4096 {
            grid.push(t.min(t_end));
            t *= ratio;
        }
        let kappa2 = -nav.vertical_lambda2();
        let b = |u: f64| -0.5 * g * tilt_variance_at(&time_s, &total, u);
        let (mut zc, mut vc, mut bc) = (0.0f64, 0.0f64, b(0.0));
        let mut zs = vec![0.0; grid.len()];
        for k in 1..grid.len() {
            let h = grid[k] - grid[k - 1];
            let b1 = b(grid[k]);
            let p = 0.25 * h * h * kappa2;
            let z1 = (zc * (1.0 + p) + h * vc + 0.25 * h * h * (bc + b1)) / (1.0 - p);
            vc += 0.5 * h * (bc + b1) + 0.5 * h * kappa2 * (zc + z1);
            zc = z1;
            bc = b1;
            zs[k] = zc;
        }
        for (i, &t) in time_s.iter().enumerate() {
            let j = grid.partition_point(|&u| u < t).clamp(1, grid.len() - 1);
            let (ua, ub) = (grid[j - 1], grid[j]);
            let want = if ub <= ua {
                zs[j]
            } else {
                zs[j - 1] + (zs[j] - zs[j - 1]) * (t - ua) / (ub - ua)
            };
            assert!(
                (z[i] / want - 1.0).abs() < 1e-13,
                "t = {t}: {:e} vs {want:e}",
                z[i]
            );
        }
    }

    /// `F_t[h](ω)` by brute force: composite Gauss–Legendre over [0, t] on the response.
    fn brute(t: f64, w: f64, h: &dyn Fn(f64) -> f64) -> C {
        let (x, wt) = crate::quad::gauss_legendre_rule(16);
        let panels = ((w * t) as usize).max(200);
        let d = t / panels as f64;
        let mut s = C::new(0.0, 0.0);
        for p in 0..panels {
            for (xi, wi) in x.iter().zip(&wt) {
                let v = d * (p as f64 + 0.5 + 0.5 * xi);
                s += C::from_polar(1.0, -w * v) * h(v) * (0.5 * d * wi);
            }
        }
        s
    }

    #[test]
    fn transforms_match_brute_force_in_every_regime() {
        // Flat, Schuler below and above the series limit, the vertical (sinh) channel, at
        // frequencies below, at and above resonance. Brute force is exact to ~1e-13 here.
        let ws = (STANDARD_GRAVITY_M_S2 / EARTH_RADIUS_M).sqrt();
        for &l2 in &[0.0, ws * ws, -2.0 * ws * ws] {
            for &t in &[0.5, 100.0, 3000.0, 10000.0] {
                for &w in &[0.0, 1e-4, ws, 1.7e-3, 0.03, 2.0] {
                    let (s1, c2, s3) = (
                        |v: f64| responses(v, l2).0,
                        |v: f64| responses(v, l2).1,
                        |v: f64| responses(v, l2).2,
                    );
                    let tr = transfer(t, w, l2);
                    for (what, got, h) in [
                        ("f1", tr.f1, &s1 as &dyn Fn(f64) -> f64),
                        ("fc2", tr.fc2, &c2),
                        ("f3", tr.f3, &s3),
                    ] {
                        let want = brute(t, w, h);
                        let err = (got - want).norm() / want.norm();
                        assert!(err < 1e-9, "{what} λ²={l2:e} t={t} ω={w}: {got} vs {want}");
                    }
                }
            }
        }
    }

    #[test]
    fn averages_are_the_oscillation_means() {
        // Far above 1/t the mean of |F|² over one period of ω equals |A|² + |B|².
        let ws2 = STANDARD_GRAVITY_M_S2 / EARTH_RADIUS_M;
        for &l2 in &[0.0, ws2, -2.0 * ws2] {
            for &t in &[3.0, 5000.0] {
                let f0 = 500.0 / t;
                let n = 64;
                let mut mean = [0.0; PARTS];
                for j in 0..n {
                    let f = f0 + (j as f64 + 0.5) / n as f64 / t;
                    let v = kernel_values(t, f, l2, -2.0 * l2.abs());
                    for p in 0..PARTS {
                        mean[p] += v[p] / n as f64;
                    }
                }
                let avg = kernel_averages(t, f0 + 0.5 / t, l2, -2.0 * l2.abs());
                // Each part against its own scale: a square against itself, a cross term
                // Re(F G*) against √(|F|²|G|²), its Cauchy–Schwarz bound. The mean over one
                // period of f differs from the average at its centre by the kernel's slope:
                // ~1/(f t) = 2e-3 relative.
                let own = [0, 1, 2, 0, 0, 1, 6, 7, 6];
                let other = [0, 1, 2, 1, 2, 2, 6, 7, 7];
                for p in 0..PARTS {
                    let scale = (avg[own[p]] * avg[other[p]]).sqrt();
                    assert!(
                        scale > 0.0 && (mean[p] - avg[p]).abs() <= 5e-3 * scale,
                        "part {p} λ²={l2:e} t={t}: {} vs {}",
                        mean[p],
                        avg[p]
                    );
                }
            }
        }
    }

    /// Each part against its own scale: a square against itself, a cross term `Re(F G*)`
    /// against `√(|F|²|G|²)`, its Cauchy–Schwarz bound.
    fn part_scale(v: &[f64; PARTS], p: usize) -> f64 {
        let own = [0, 1, 2, 0, 0, 1, 6, 7, 6];
        let other = [0, 1, 2, 1, 2, 2, 6, 7, 7];
        (v[own[p]] * v[other[p]]).abs().sqrt()
    }

    /// The split `S + Re(C·e^{−iωt})` is the kernel itself from ωt = 6π on (the Filon rule's
    /// start), flat, Schuler (both sides of the series limit) and vertical, up to 400 periods:
    /// relative 1e-11 of each part's scale. Both sides round: the modal form of `F_t[s₃]`
    /// cancels up to 100× above the series limit (`SERIES_LIMIT`), in the kernel and in its
    /// parts alike (largest seen 1.0e-12, |F₃|² at t = 900 s).
    #[test]
    fn split_kernels_are_the_kernels() {
        let ws2 = STANDARD_GRAVITY_M_S2 / EARTH_RADIUS_M;
        for &(lh, lv) in &[(0.0, 0.0), (ws2, -2.0 * ws2)] {
            for &t in &[2.0, 150.0, 900.0, 10_000.0] {
                // (Pointwise, far beyond a few hundred periods both sides carry the rounding of
                // the phase ωt itself, ~ωt·1e-16; the Filon rule does not: its parts have no
                // phase, and it reduces the panel's phase mod one cycle.)
                for &periods in &[3.0, 3.7, 40.0, 399.0] {
                    let f = periods / t;
                    let k = kernel_values(t, f, lh, lv);
                    let (sp, cp) = kernel_split(t, f, lh, lv);
                    let e = C::from_polar(1.0, -2.0 * PI * f * t);
                    for p in 0..PARTS {
                        let got = sp[p] + (cp[p] * e).re;
                        let scale = part_scale(&k, p);
                        assert!(
                            (got - k[p]).abs() <= 1e-11 * scale,
                            "part {p} λ²={lh:e} t={t} {periods} periods: {got} vs {}",
                            k[p]
                        );
                    }
                }
            }
        }
    }

    /// The first half period's interpolant against the kernels at points between its nodes,
    /// flat, Schuler and vertical, from 1 s to 1e5 s: within 1e-13 of each part's largest
    /// scale on the half period (a kernel can pass near zero there: the Schuler response
    /// after almost two periods at t = 1e4 s; relative to such a value the interpolant is only
    /// as good as that scale allows).
    #[test]
    fn first_half_period_interpolant_is_the_kernels() {
        let ws2 = STANDARD_GRAVITY_M_S2 / EARTH_RADIUS_M;
        for &(lh, lv) in &[(0.0, 0.0), (ws2, -2.0 * ws2), (ws2, ws2)] {
            for &t in &[1.0, 77.0, 2_000.0, 10_000.0, 1e5] {
                let k = FirstHalfPeriod::new(t, lh, lv);
                let f: Vec<f64> = (0..=40)
                    .map(|i| 0.5 / t * (i as f64 / 40.0).powi(2))
                    .collect();
                let want: Vec<[f64; PARTS]> =
                    f.iter().map(|&f| kernel_values(t, f, lh, lv)).collect();
                for (&f, here) in f.iter().zip(&want) {
                    let got = k.at(f);
                    for p in 0..PARTS {
                        let scale = want.iter().map(|w| part_scale(w, p)).fold(0.0, f64::max);
                        assert!(
                            (got[p] - here[p]).abs() <= 1e-13 * scale,
                            "part {p} λ²=({lh:e}, {lv:e}) t={t} f={f:e}: {} vs {}",
                            got[p],
                            here[p]
                        );
                    }
                }
            }
        }
    }

    /// [`kernels_by_component`] (interpolated first half period, half-period panels, Filon's
    /// split rule) against a reference that evaluates the kernels themselves everywhere with
    /// no average: 16-point Gauss–Legendre on every half period of the band, log panels from
    /// 1/T to the first half period. The LF model's two power laws (white from 0 and
    /// f^−2.03 from 1/T) on Earth over its 1e4 s record. Relative 1e-9 of each part's scale
    /// (measured: below 1e-11); the old rule's neglected oscillation beyond 400 periods was
    /// up to 1e-6.
    #[test]
    fn kernels_match_a_reference_without_averages() {
        use crate::psd::Psd;
        let nav = Navigation::on_earth();
        let (lh, lv) = (nav.horizontal_lambda2(), nav.vertical_lambda2());
        let record = crate::record::Record::new(1.0, 10_000.0).unwrap();
        let model = crate::input::load_model("lf".as_ref()).unwrap();
        let band = model.band_limited(&record).unwrap();
        let times = [3.0, 40.0, 700.0, 4_000.0, 9_999.0];
        let (got, _) = kernels_by_component(&band, &times, &nav, &[]);
        for (ti, &t) in times.iter().enumerate() {
            let mut want = [0.0; PARTS];
            for term in band.terms.iter().filter(|x| x.lo_hz < x.hi_hz) {
                let (lo, hi) = (term.lo_hz, term.hi_hz);
                let half = 0.5 / t;
                let mut add = |a: f64, b: f64| {
                    for p in 0..PARTS {
                        want[p] += crate::quad::gauss_legendre(
                            &|f| term.psd(f) * kernel_values(t, f, lh, lv)[p],
                            a,
                            b,
                        );
                    }
                };
                let mut a = lo;
                if a < half {
                    let end = half.min(hi);
                    if a == 0.0 {
                        add(0.0, end);
                    } else {
                        let n = (16.0 * (end / a).log10()).ceil().max(1.0) as usize;
                        let r = (end / a).powf(1.0 / n as f64);
                        for _ in 0..n {
                            add(a, (a * r).min(end));
                            a *= r;
                        }
                    }
                    a = end;
                }
                let n = ((hi - a) / half).ceil() as usize;
                let h = (hi - a) / n.max(1) as f64;
                for i in 0..n {
                    add(a + i as f64 * h, a + (i + 1) as f64 * h);
                }
            }
            let g: [f64; PARTS] = std::array::from_fn(|p| got.parts[p][ti]);
            for p in 0..PARTS {
                let scale = part_scale(&want, p);
                assert!(
                    (g[p] - want[p]).abs() <= 1e-9 * scale,
                    "part {p} t={t}: {} vs {}",
                    g[p],
                    want[p]
                );
            }
        }
    }

    #[test]
    fn integrator_follows_the_schuler_and_vertical_closed_forms() {
        // A constant accelerometer bias b on every axis, at rest, for two Schuler periods at
        // 1 Hz: δx = b(1 − cos ω_s t)/ω_s² and δz = b(cosh κt − 1)/κ² (κ² = 2ω_s²). The
        // trapezoidal rule's phase error is (ω_s h)²/12 ≈ 1.3e-7 per radian of ω_s·t, on a
        // response of amplitude b/ω_s²: twice that bound (1.6e-6·b/ω_s² after one period).
        let nav = Navigation::on_earth();
        let ws2 = nav.horizontal_lambda2();
        let step = Integrator::new(&nav, 1.0);
        let b = 1e-5;
        let (mut vp, mut th) = ([[0.0; 3]; 2], [0.0; 3]);
        let n = (2.0 * 2.0 * PI / ws2.sqrt()) as usize;
        for i in 1..=n {
            step.step(&mut vp, &mut th, [[b; 3]; 2], [[0.0; 3]; 2]);
            if i % 500 == 0 || i == n {
                let t = i as f64;
                let x = b * responses(t, ws2).1;
                let z = b * responses(t, -2.0 * ws2).1;
                let closed = b * (1.0 - (ws2.sqrt() * t).cos()) / ws2;
                assert!(
                    (x - closed).abs() <= 1e-9 * b / ws2,
                    "response {x} {closed}"
                );
                for (got, want) in [(vp[1][0], x), (vp[1][1], x)] {
                    assert!(
                        (got - want).abs() <= 2.0 * ws2 / 12.0 * (1.0 + ws2.sqrt() * t) * b / ws2,
                        "t={t}: {got:e} vs {want:e}"
                    );
                }
                // The unstable vertical mode: the rule's relative error (κh)²/12 = 2.6e-7
                // per unit of κt.
                let kt = (2.0 * ws2).sqrt() * t;
                assert!(
                    (vp[1][2] - z).abs() <= 3e-7 * (1.0 + kt) * z.abs(),
                    "vertical t={t}: {:e} vs {z:e}",
                    vp[1][2]
                );
                // The tilt follows: θ_y = −δx/R, θ_x = +δy/R.
                assert!(
                    (th[1] + vp[1][0] / EARTH_RADIUS_M).abs()
                        <= 1e-6 * (vp[1][0] / EARTH_RADIUS_M).abs()
                );
                assert!(
                    (th[0] - vp[1][1] / EARTH_RADIUS_M).abs()
                        <= 1e-6 * (vp[1][1] / EARTH_RADIUS_M).abs()
                );
            }
        }
    }

    #[test]
    fn dc_transfer_is_the_bias_response() {
        // F_t[s₁](0) = ∫₀ᵗ s₁ = c₂(t): a constant bias's position b(1 − cos ω_s t)/ω_s² from
        // the spectral kernel at f = 0, through both regimes (series below t = 201 s).
        let ws2 = STANDARD_GRAVITY_M_S2 / EARTH_RADIUS_M;
        for &t in &[1.0, 50.0, 200.0, 202.0, 2500.0, 5063.0, 12000.0] {
            let closed = (1.0 - (ws2.sqrt() * t).cos()) / ws2;
            let got = transfer(t, 0.0, ws2).f1;
            assert!(
                (got.re - closed).abs() <= 1e-6 * closed && got.im.abs() <= 1e-12 * closed,
                "t={t}: {got} vs {closed}"
            );
        }
    }

    #[test]
    fn responses_are_the_closed_forms() {
        let ws2 = STANDARD_GRAVITY_M_S2 / EARTH_RADIUS_M;
        let w = ws2.sqrt();
        for &t in &[150.0, 201.0, 5000.0] {
            let (s1, c2, s3) = responses(t, ws2);
            let x = w * t;
            assert!((s1 - x.sin() / w).abs() <= 1e-12 * t);
            assert!((c2 - (1.0 - x.cos()) / ws2).abs() <= 1e-10 * t * t);
            let want = (t - x.sin() / w) / ws2;
            assert!((s3 - want).abs() <= 1e-9 * t.powi(3), "{s3} {want}");
        }
    }
}
