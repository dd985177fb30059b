//! Motion-induced noise (paper Eqs. 15–18, generalised): the cross terms of the centripetal
//! correction between the true angular velocity and its estimation error.
//!
//! With `Ω̂ = Ω + n`, output k's quadratic term `Ω̂ᵀM_kΩ̂` contains `2·Ωᵀ M_k n = 2 Σ_b c_kb(t) n_b(t)`,
//! `c_k(t) = M_k Ω(t)` known. For the record's Hann periodogram its expectation is exact in
//! terms of the angular-velocity error's covariance `C_bb'·R(t, s)`,
//! `R(t, s) = D(t) + D(s) − D(|t − s|)` (see `windowed`):
//!
//! ```text
//! P_k(ω) = 4 Σ_bb' C_bb' Σ_t Σ_s u_b,t u_b',s R(t, s) e^{−iω(t−s)},   u_b = w·c_kb
//!        = 4 Σ_bb' C_bb' [F(u_b D)·F(u_b')* + F(u_b)·F(u_b' D)* − F_τ(D_|τ|·r_{u_b u_b'}(τ))]
//! ```
//!
//! Far from the motion frequencies the local (stationary) form holds: for
//! `Ω_a(t) = DC_a + Σ_j Re(γ_aj e^{2πi f_j t})`,
//! `G(f) = 4[β₀ᵀCβ₀·g(f) + Σ_j ¼ γ_jᴴ C γ_j (g(|f − f_j|) + g(f + f_j))]` with `β₀ = M_k DC`,
//! `γ_j = M_k γ_{·j}`, `g = G_n/(2πf)²` — for one line on a cube axis, Eq. 18. gfins uses the
//! exact form up to where the two agree and the local form above (full dynamic range).

use std::f64::consts::PI;

use realfft::num_complex::Complex;

use crate::geometry::Estimator;
use crate::motion::Motion;
use crate::psd::{BandLimitedModel, Psd};
use crate::record::Record;

/// One-sided PSD of the motion term on the three linear axes, on `f_k = k/T`, k = 1..=K.
/// `d` is the unit structure function (finite record) or `None` (stationary: local form only).
#[allow(clippy::too_many_arguments)]
pub(crate) fn motion_psd(
    est: &Estimator,
    c: &[[f64; 3]; 3],
    motion: Option<&Motion>,
    omega0_var: f64,
    record: &Record,
    band: &BandLimitedModel,
    scale: f64,
    d: Option<&[f64]>,
    k_bins: usize,
) -> [Vec<f64>; 3] {
    let fs = record.sample_rate_hz();
    let df = record.resolution_hz();
    let n = record.samples() as usize;
    let g = |f: f64| {
        if f <= 0.0 {
            return 0.0;
        }
        let v = band.psd(f) / scale;
        v / (2.0 * PI * f).powi(2)
    };
    // The true angular velocity as DC + lines (grouped by frequency, complex amplitudes).
    let mut dc = [0.0; 3];
    let mut lines: Vec<(f64, [Complex<f64>; 3])> = Vec::new();
    let no_terms = Vec::new();
    let terms = motion.map_or(&no_terms, |m| &m.angular_acceleration);
    for s in terms {
        let w = 2.0 * PI * s.frequency_hz;
        dc[s.axis] += s.amplitude / w * s.phase_rad.cos();
        // −A/ω·cos(ωt + φ) = Re(−A/ω·e^{iφ}·e^{iωt})
        let amp = Complex::from_polar(-s.amplitude / w, s.phase_rad);
        match lines
            .iter_mut()
            .find(|(f, _)| (f - s.frequency_hz).abs() <= 1e-12 * s.frequency_hz)
        {
            Some((_, v)) => v[s.axis] += amp,
            None => {
                let mut v = [Complex::new(0.0, 0.0); 3];
                v[s.axis] = amp;
                lines.push((s.frequency_hz, v));
            }
        }
    }
    let f_max_line = lines.iter().map(|(f, _)| *f).fold(0.0, f64::max);
    let mat_vec = |m: &[[f64; 3]; 3], v: &[f64; 3]| -> [f64; 3] {
        std::array::from_fn(|b| (0..3).map(|a| m[b][a] * v[a]).sum())
    };
    let quad_c = |x: &[f64; 3]| -> f64 {
        (0..3)
            .map(|a| (0..3).map(|b| x[a] * c[a][b] * x[b]).sum::<f64>())
            .sum()
    };
    std::array::from_fn(|k| {
        let m = &est.quadratic[k];
        // Local form.
        let beta0 = mat_vec(m, &dc);
        // An initial rate error Ω₀ ~ N(0, σ²I) adds a DC term whose expectation is
        // σ²·Σ_a (M e_a)ᵀC(M e_a).
        let b0 = quad_c(&beta0)
            + omega0_var
                * (0..3)
                    .map(|a| {
                        let mut e = [0.0; 3];
                        e[a] = 1.0;
                        quad_c(&mat_vec(m, &e))
                    })
                    .sum::<f64>();
        let qs: Vec<(f64, f64)> = lines
            .iter()
            .map(|(f0, gam)| {
                let gk: [Complex<f64>; 3] =
                    std::array::from_fn(|b| (0..3).map(|a| gam[a] * m[b][a]).sum());
                let mut q = 0.0;
                for a in 0..3 {
                    for b in 0..3 {
                        q += (gk[a].conj() * gk[b]).re * c[a][b];
                    }
                }
                (*f0, q)
            })
            .collect();
        let local: Vec<f64> = (1..=k_bins)
            .map(|i| {
                let f = i as f64 * df;
                let mut v = b0 * g(f);
                for &(f0, q) in &qs {
                    v += 0.25 * q * (g((f - f0).abs()) + g(f + f0));
                }
                4.0 * v
            })
            .collect();
        let mut out = local.clone();
        if let Some(d) = d {
            let mut exact = match motion {
                Some(mo) => exact_hann(m, c, &|t| mo.angular_velocity(t), d, n, fs),
                None => vec![0.0; n / 2 + 1],
            };
            if omega0_var > 0.0 {
                let s = omega0_var.sqrt();
                for a in 0..3 {
                    let mut e = [0.0; 3];
                    e[a] = s;
                    let p = exact_hann(m, c, &|_| e, d, n, fs);
                    exact.iter_mut().zip(&p).for_each(|(x, y)| *x += y);
                }
            }
            let start = ((f_max_line / df).ceil() as usize + 32).min(k_bins);
            let mut switch = k_bins;
            for i in start.max(1)..=k_bins {
                if local[i - 1] > 0.0 && (exact[i] / local[i - 1] - 1.0).abs() <= 2e-3 {
                    switch = i;
                    break;
                }
            }
            for i in 1..=switch {
                out[i - 1] = exact[i].max(0.0);
            }
        }
        // Linear in the noise: the scale returns once.
        out.iter_mut().for_each(|v| *v *= scale);
        out
    })
}

/// Exact expected Hann periodogram (one-sided, unit noise) of `2Σ_b c_b n_b` for one output.
fn exact_hann(
    m: &[[f64; 3]; 3],
    c: &[[f64; 3]; 3],
    omega_of_t: &dyn Fn(f64) -> [f64; 3],
    d: &[f64],
    n: usize,
    fs: f64,
) -> Vec<f64> {
    let h = super::windowed::HannFft::new(n);
    let size = 2 * n;
    let w = &h.window;
    // u_b(t) = w(t)·(M Ω(t))_b.
    let omega: Vec<[f64; 3]> = (0..n).map(|t| omega_of_t(t as f64 / fs)).collect();
    let u: [Vec<f64>; 3] = std::array::from_fn(|b| {
        (0..n)
            .map(|t| w[t] * (0..3).map(|a| m[b][a] * omega[t][a]).sum::<f64>())
            .collect()
    });
    let fu: Vec<Vec<Complex<f64>>> = u.iter().map(|x| h.transform(x)).collect();
    let fud: Vec<Vec<Complex<f64>>> = u
        .iter()
        .map(|x| h.transform(&x.iter().zip(d).map(|(a, b)| a * b).collect::<Vec<_>>()))
        .collect();
    let bins = n / 2 + 1;
    let mut p = vec![0.0; bins];
    for b in 0..3 {
        for bp in 0..3 {
            let cb = c[b][bp];
            if cb == 0.0 {
                continue;
            }
            let r = h.correlate(&fu[b], &fu[bp]);
            let ft = h.even_lags(|tau| d[tau] * r[tau], |tau| d[tau] * r[size - tau]);
            let fdt = h.transform(&ft);
            for (k, pk) in p.iter_mut().enumerate() {
                let j = 2 * k;
                let v = fud[b][j] * fu[bp][j].conj() + fu[b][j] * fud[bp][j].conj() - fdt[j];
                *pk += 4.0 * cb * v.re;
            }
        }
    }
    p.iter().map(|v| 2.0 * v / (fs * h.w2)).collect()
}
