//! The exact expected Hann-windowed periodogram of the leakage over a finite record.
//!
//! The angular-velocity error starts at zero: `Ω(t) = ∫₀ᵗ x`, with unit structure function
//! `D(τ) = ½·Var Ω(τ) = ½∫ G_n(f)·sin²(πfτ)/(πf)² df` and covariance
//! `R(t, s) = D(t) + D(s) − D(|t − s|)`. For Gaussian errors the quadratic term has covariance
//! `gain·R(t, s)²` (Isserlis), so the expected periodogram of a record of N samples with window
//! `w` is `gain·Σ_t Σ_s w_t w_s e^{−iω(t−s)} R(t, s)²`. Expanding the square,
//!
//! ```text
//! (D_t + D_s − D_τ)² = D_t² + D_s² + 2D_tD_s + D_τ² − 2(D_t + D_s)D_τ,   τ = t − s,
//! ```
//!
//! every term is a product of a function of t, of s and of τ, so the double sum is
//! `2Re(B·Ū) + 2|A|²` with `A = F[wD]`, `B = F[wD²]`, `U = F[w]`, plus the transform over τ of
//! `D_τ²·r_ww(τ) − 2D_τ·(r_aw(τ) + r_aw(−τ))`, with `a = wD` and `r` the cross-correlations:
//! three real FFTs of length N (see [`hann_periodogram_of_square`]). O(N log N), exact for the
//! time-varying variance — and as accurate as f64
//! allows, which at high frequency (where the result has fallen by many decades) is not enough:
//! the engine uses it up to the frequency where it meets the local form `4V̄_w·g(f)`.

use std::f64::consts::PI;

use realfft::num_complex::Complex;

/// The Hann window of a record of N samples and the zero-padded FFTs of length 2N used to
/// evaluate windowed double sums without wrap-around.
pub(crate) struct HannFft {
    /// `w_t = sin²(πt/N)`.
    pub window: Vec<f64>,
    /// `Σ w_t²`.
    pub w2: f64,
    size: usize,
    fwd: std::sync::Arc<dyn realfft::RealToComplex<f64>>,
    inv: std::sync::Arc<dyn realfft::ComplexToReal<f64>>,
}

impl HannFft {
    pub(crate) fn new(n: usize) -> Self {
        let window: Vec<f64> = (0..n)
            .map(|t| (PI * t as f64 / n as f64).sin().powi(2))
            .collect();
        let w2 = window.iter().map(|v| v * v).sum();
        let size = 2 * n;
        HannFft {
            window,
            w2,
            size,
            fwd: crate::fft::forward(size),
            inv: crate::fft::inverse(size),
        }
    }

    /// `Σ_t x_t e^{−2πijt/2N}`, j = 0 … N (x zero-padded to 2N).
    pub(crate) fn transform(&self, x: &[f64]) -> Vec<Complex<f64>> {
        let mut buf = vec![0.0; self.size];
        buf[..x.len()].copy_from_slice(x);
        let mut out = self.fwd.make_output_vec();
        self.fwd
            .process(&mut buf, &mut out)
            .expect("buffer sizes from the plan");
        out
    }

    /// Cross-correlation `r(τ) = Σ_s x_{s+τ} y_s` from the transforms, lags stored circularly
    /// (τ mod 2N; no wrap for |τ| < N).
    pub(crate) fn correlate(&self, fx: &[Complex<f64>], fy: &[Complex<f64>]) -> Vec<f64> {
        let mut prod: Vec<Complex<f64>> = fx.iter().zip(fy).map(|(x, y)| x * y.conj()).collect();
        prod[0].im = 0.0;
        let last = prod.len() - 1;
        prod[last].im = 0.0;
        let mut out = self.inv.make_output_vec();
        self.inv
            .process(&mut prod, &mut out)
            .expect("buffer sizes from the plan");
        out.iter_mut().for_each(|v| *v /= self.size as f64);
        out
    }

    /// `f(|τ|)` for τ = −(N−1) … N−1, stored circularly for [`Self::transform`].
    pub(crate) fn even_lags(
        &self,
        f: impl Fn(usize) -> f64,
        also: impl Fn(usize) -> f64,
    ) -> Vec<f64> {
        let n = self.size / 2;
        let mut v = vec![0.0; self.size];
        for tau in 0..n {
            v[tau] = f(tau);
            if tau > 0 {
                v[self.size - tau] = also(tau);
            }
        }
        v
    }
}

/// `Σ_t Σ_s w_t w_s e^{−2πik(t−s)/N} R(t,s)²` for k = 0 … N/2, with the Hann window
/// `w_t = sin²(πt/N)`, as the one-sided PSD `2·P_k/(fs·Σw²)` of a unit-gain quadratic term;
/// and the same periodogram of the unit mean `E[Ωᵀ·Ω] = 2D(t)` (for arrays whose quadratic
/// forms have a trace).
///
/// Only frequencies k/N are wanted, so every transform has length N (a lag sum over
/// `τ ∈ (−N, N)` folds onto τ mod N). The Hann window's own transform has three lines
/// (`U_0 = N/2`, `U_{±1} = −N/4`), and its correlations with any `a_t` are O(N) from running
/// sums of `a_t` and `a_t·e^{2πit/N}` (`w_s = ½ − ½cos 2πs/N`): three real FFTs in all.
pub(crate) fn hann_periodogram_of_square(d: &[f64], fs_hz: f64) -> (Vec<f64>, Vec<f64>) {
    let n = d.len();
    let (cos_t, sin_t) = twiddles(n);
    let window: Vec<f64> = cos_t.iter().map(|c| 0.5 - 0.5 * c).collect();
    let w2: f64 = window.iter().map(|v| v * v).sum();
    let a: Vec<f64> = window.iter().zip(d).map(|(w, v)| w * v).collect();
    let b: Vec<f64> = a.iter().zip(d).map(|(x, v)| x * v).collect();
    let (r_ww, _) = hann_correlations(&window, &cos_t, &sin_t);
    let (r_aw_pos, r_aw_neg) = hann_correlations(&a, &cos_t, &sin_t);
    // F(τ) = D_τ²·r_ww(τ) − 2D_τ·(r_aw(τ) + r_aw(−τ)), even in τ, folded mod N.
    let f = |tau: usize| {
        let dt = d[tau];
        dt * dt * r_ww[tau] - 2.0 * dt * (r_aw_pos[tau] + r_aw_neg[tau])
    };
    let folded: Vec<f64> = (0..n)
        .map(|tau| if tau == 0 { f(0) } else { f(tau) + f(n - tau) })
        .collect();
    let fwd = crate::fft::forward(n);
    let transform = |x: Vec<f64>| {
        let mut buf = x;
        let mut out = fwd.make_output_vec();
        fwd.process(&mut buf, &mut out)
            .expect("buffer sizes from the plan");
        out
    };
    let (fa, fb, ft) = (transform(a), transform(b), transform(folded));
    let norm = 2.0 / (fs_hz * w2);
    let u = |k: usize| match k {
        0 => 0.5 * n as f64,
        1 => -0.25 * n as f64,
        _ => 0.0,
    };
    let fluctuation = (0..=n / 2)
        .map(|k| norm * (2.0 * fb[k].re * u(k) + 2.0 * fa[k].norm_sqr() + ft[k].re))
        .collect();
    let mean = (0..=n / 2).map(|k| norm * 4.0 * fa[k].norm_sqr()).collect();
    (fluctuation, mean)
}

/// `(cos 2πt/N, sin 2πt/N)`, t = 0 … N−1.
fn twiddles(n: usize) -> (Vec<f64>, Vec<f64>) {
    phasors(n, 2.0 * PI / n as f64)
        .into_iter()
        .map(|z| (z.re, z.im))
        .unzip()
}

/// `e^{ik·step}`, k = 0 … n−1, by rotation re-anchored on an exact `sin_cos` every 64 points
/// (rounding grows by ~1 ulp a step between anchors).
pub(crate) fn phasors(n: usize, step: f64) -> Vec<Complex<f64>> {
    let rot = Complex::from_polar(1.0, step);
    let mut z = Complex::new(1.0, 0.0);
    (0..n)
        .map(|k| {
            if k % 64 == 0 {
                let (s, c) = (k as f64 * step).sin_cos();
                z = Complex::new(c, s);
            } else {
                z *= rot;
            }
            z
        })
        .collect()
}

/// Hann-window correlations of `a`: `r(τ) = Σ_s a_{s+τ} w_s` and `r(−τ) = Σ_s a_s w_{s+τ}`,
/// τ = 0 … N−1, with `w_s = ½ − ½cos θs`, θ = 2π/N:
/// `r(τ) = ½·Σ_{t≥τ} a_t − ½·Re[e^{−iθτ}·Σ_{t≥τ} a_t e^{iθt}]` and
/// `r(−τ) = ½·Σ_{s<N−τ} a_s − ½·Re[e^{iθτ}·Σ_{s<N−τ} a_s e^{iθs}]`, the running sums
/// compensated (Neumaier).
fn hann_correlations(a: &[f64], cos_t: &[f64], sin_t: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let n = a.len();
    // prefix[L] = Σ_{s<L} (a_s, a_s cos θs, a_s sin θs).
    let mut prefix = vec![[0.0f64; 3]; n + 1];
    let mut acc = [
        Neumaier::default(),
        Neumaier::default(),
        Neumaier::default(),
    ];
    for t in 0..n {
        acc[0].add(a[t]);
        acc[1].add(a[t] * cos_t[t]);
        acc[2].add(a[t] * sin_t[t]);
        prefix[t + 1] = [acc[0].value(), acc[1].value(), acc[2].value()];
    }
    let total = prefix[n];
    let mut pos = vec![0.0; n];
    let mut neg = vec![0.0; n];
    for tau in 0..n {
        // Suffix from τ: total − prefix[τ]; e^{−iθτ} = (cos θτ, −sin θτ).
        let (c, s) = (cos_t[tau], sin_t[tau]);
        let p = prefix[tau];
        let (s0, sc, ss) = (total[0] - p[0], total[1] - p[1], total[2] - p[2]);
        pos[tau] = 0.5 * s0 - 0.5 * (c * sc + s * ss);
        let q = prefix[n - tau];
        neg[tau] = 0.5 * q[0] - 0.5 * (c * q[1] - s * q[2]);
    }
    (pos, neg)
}

/// Compensated running sum.
#[derive(Default, Clone, Copy)]
struct Neumaier {
    sum: f64,
    comp: f64,
}

impl Neumaier {
    fn add(&mut self, x: f64) {
        let t = self.sum + x;
        if self.sum.abs() >= x.abs() {
            self.comp += (self.sum - t) + x;
        } else {
            self.comp += (x - t) + self.sum;
        }
        self.sum = t;
    }
    fn value(&self) -> f64 {
        self.sum + self.comp
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The FFT expansion equals the defining O(N²) double sum for any structure function.
    #[test]
    fn fft_expansion_matches_the_double_sum() {
        for n in [17usize, 64, 100] {
            // A positive, growing, wiggly D with D(0) = 0.
            let d: Vec<f64> = (0..n)
                .map(|t| {
                    let x = t as f64;
                    0.3 * x + 0.01 * x * x + 0.5 * (0.7 * x).sin().abs()
                })
                .collect();
            let fs = 2.0;
            let (fast, mean) = hann_periodogram_of_square(&d, fs);
            let w: Vec<f64> = (0..n)
                .map(|t| (PI * t as f64 / n as f64).sin().powi(2))
                .collect();
            let w2: f64 = w.iter().map(|v| v * v).sum();
            for k in 0..=n / 2 {
                let om = 2.0 * PI * k as f64 / n as f64;
                let (mut re, mut m_re, mut m_im) = (0.0, 0.0, 0.0);
                for t in 0..n {
                    m_re += w[t] * 2.0 * d[t] * (om * t as f64).cos();
                    m_im -= w[t] * 2.0 * d[t] * (om * t as f64).sin();
                    for s in 0..n {
                        let r = d[t] + d[s] - d[t.abs_diff(s)];
                        re += w[t] * w[s] * (om * (t as f64 - s as f64)).cos() * r * r;
                    }
                }
                let slow = 2.0 * re / (fs * w2);
                let slow_mean = 2.0 * (m_re * m_re + m_im * m_im) / (fs * w2);
                let scale =
                    2.0 * (0..n).map(|t| w[t] * d[t] * d[t]).sum::<f64>() * w.iter().sum::<f64>();
                assert!(
                    (fast[k] - slow).abs() <= 1e-10 * scale.max(slow.abs()),
                    "n={n} k={k}: {} vs {slow}",
                    fast[k]
                );
                assert!(
                    (mean[k] - slow_mean).abs() <= 1e-10 * slow_mean.max(1.0),
                    "mean n={n} k={k}"
                );
            }
        }
    }
}

/// Exact expectation of the overlapping Allan variance, at lag `m` samples, of a unit quadratic
/// term with covariance `R(t,s)²` (and, separately, of its mean `2D(t)`), over a record of
/// `d.len()` samples at `fs_hz`.
///
/// With `h` the Allan filter (−1 on `[0, m)`, +1 on `[m, 2m)`) and `n_i = N − 2m + 1` windows,
/// `Σ_i Σ_t Σ_s h_i(t) h_i(s) (D_t + D_s − D_{|t−s|})²` reduces (`Σ h = 0` removes the `D_t²`
/// terms) to `2Σ_i a_i² + n_i·Σ_τ ρ_h(τ) D_|τ|² − 4Σ_u h(u) q(u) Σ_i D_{i+u}`, with
/// `a_i = Σ_t h_i(t) D_t`, `ρ_h` the filter's autocorrelation and `q(u) = Σ_j h(j) D_{|u−j|}`:
/// all O(N + m) with prefix sums of D. Returns `(fluctuation, mean)` Allan variances.
pub(crate) fn allan_of_square(d: &[f64], fs_hz: f64, m: usize) -> (f64, f64) {
    let n = d.len();
    let dt = 1.0 / fs_hz;
    let tau = m as f64 * dt;
    let ni = n + 1 - 2 * m;
    // s[k] = Σ_{τ<k} D_τ.
    let mut s = vec![0.0; n + 1];
    for k in 0..n {
        s[k + 1] = s[k] + d[k];
    }
    // Σ_{j=a}^{b−1} D_{|u−j|}.
    let sum_abs = |u: usize, a: usize, b: usize| -> f64 {
        if b <= a {
            return 0.0;
        }
        if u + 1 >= b {
            s[u - a + 1] - s[u + 1 - b]
        } else if u < a {
            s[b - u] - s[a - u]
        } else {
            (s[u - a + 1] - s[0]) + (s[b - u] - s[1])
        }
    };
    let h = |j: usize| if j < m { -1.0 } else { 1.0 };
    // 2 Σ a_i², a_i = Σ_t h(t − i) D_t = (S[i+2m] − S[i+m]) − (S[i+m] − S[i]).
    let a2: f64 = (0..ni)
        .map(|i| {
            let a = (s[i + 2 * m] - s[i + m]) - (s[i + m] - s[i]);
            a * a
        })
        .sum();
    // ρ_h(τ) for |τ| < 2m: Σ_j h(j)h(j+τ) = 2m − 3τ for τ ≤ m, τ − 2m for m ≤ τ < 2m.
    let rho = |t: usize| -> f64 {
        if t <= m {
            2.0 * m as f64 - 3.0 * t as f64
        } else {
            t as f64 - 2.0 * m as f64
        }
    };
    let b: f64 = d
        .iter()
        .take((2 * m).min(n))
        .enumerate()
        .map(|(t, &v)| if t == 0 { 1.0 } else { 2.0 } * rho(t) * v * v)
        .sum();
    // C = Σ_u h(u) q(u) (S[u + n_i] − S[u]).
    let c: f64 = (0..2 * m)
        .map(|u| {
            let q = sum_abs(u, m, 2 * m) - sum_abs(u, 0, m);
            h(u) * q * (s[u + ni] - s[u])
        })
        .sum();
    let norm = dt * dt / (2.0 * tau * tau * ni as f64);
    (norm * (2.0 * a2 + ni as f64 * b - 4.0 * c), norm * 4.0 * a2)
}

#[cfg(test)]
mod allan_tests {
    use super::*;

    /// The prefix-sum form equals the defining triple sum.
    #[test]
    fn allan_of_square_matches_the_triple_sum() {
        let n = 60;
        let d: Vec<f64> = (0..n)
            .map(|t| {
                let x = t as f64;
                0.2 * x + 0.02 * x * x + (0.9 * x).cos().abs()
            })
            .collect();
        let fs = 4.0;
        for m in [1usize, 3, 7, 20, 30] {
            let (fast, fast_mean) = allan_of_square(&d, fs, m);
            let ni = n + 1 - 2 * m;
            let h = |j: isize| -> f64 {
                if j < 0 || j >= 2 * m as isize {
                    0.0
                } else if (j as usize) < m {
                    -1.0
                } else {
                    1.0
                }
            };
            let (mut tot, mut mean) = (0.0, 0.0);
            for i in 0..ni {
                let mut a = 0.0;
                for t in 0..n {
                    let ht = h(t as isize - i as isize);
                    a += ht * 2.0 * d[t];
                    for s in 0..n {
                        let r = d[t] + d[s] - d[t.abs_diff(s)];
                        tot += ht * h(s as isize - i as isize) * r * r;
                    }
                }
                mean += a * a;
            }
            let dt = 1.0 / fs;
            let tau = m as f64 * dt;
            let norm = dt * dt / (2.0 * tau * tau * ni as f64);
            let slow = norm * tot;
            assert!(
                (fast - slow).abs() <= 1e-9 * slow.abs().max(1e-300),
                "m={m}: {fast} vs {slow}"
            );
            assert!(
                (fast_mean - norm * mean).abs() <= 1e-9 * (norm * mean),
                "mean m={m}"
            );
        }
    }
}
