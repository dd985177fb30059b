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

use super::windowed::Neumaier;
use crate::geometry::Estimator;
use crate::motion::Motion;
use crate::psd::{BandLimitedModel, Psd};
use crate::record::Record;

/// The true angular velocity of a motion of sinusoids, `Ω(t) = dc + Re Σ_j γ_j e^{2πi f_j t}`
/// (lines grouped by frequency, complex amplitudes in rad/s).
pub(crate) struct Lines {
    pub(crate) dc: [f64; 3],
    pub(crate) lines: Vec<(f64, [Complex<f64>; 3])>,
}

impl Lines {
    /// The sinusoids of `motion` (its sampled part, if any, is not included).
    pub(crate) fn of(motion: Option<&Motion>) -> Self {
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
        Lines { dc, lines }
    }
}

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
    let Lines { dc, lines } = Lines::of(motion);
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

/// The overlapping Allan variance's exact expectation (unit noise) of output k's motion term
/// `x_i = 2u_iᵀn_i`, `u_i = M_k Ω(t_i)`, at the lags `m = τ·fs` (rounded) of `taus`.
///
/// The angular-velocity error, integrated from zero, has the covariance `C·R(i, i')` with
/// `R = D(i) + D(i') − D(|i − i'|)` (`d`, the unit structure function at the record's lags):
/// its increments are stationary, its values are not, and the product with a varying true
/// rate is neither — so no spectrum on the record's grid gives this expectation (the motion's
/// expected periodogram, taken to an Allan variance as if stationary, was 16 % high on LF
/// under the paper's motion and 1.9× with power below 1/T). With `Δ_j = Σ_l a_l x_{j+l}`,
/// `a_l = ∓1/m` on the two halves of the window, over the `K = N − 2m + 1` offsets,
///
/// ```text
/// E[σ²] = (1/2K)·Σ_j E[Δ_j²] = 2·[2·⟨SD_jᵀC S_j⟩ − ⟨T_j⟩]
/// S_j = Σ_l a_l u_{j+l},  SD_j = Σ_l a_l u_{j+l} D(j+l)               (prefix sums, O(N))
/// ⟨T_j⟩ = Σ_pq Λ_pq·Dir(θ_p + θ_q)·Σ_{l,l'} a_l a_l' D(|l − l'|) z_p^l z_q^l'
/// ```
///
/// where `u_i = Σ_p γ_p z_p^i` (the DC and each line at `z = e^{±iθ}`, `θ = 2πf/fs`),
/// `Λ_pq = γ_pᵀCγ_q` and `Dir(θ) = (1/K)Σ_j e^{iθj}`: the average over offsets of the
/// Toeplitz part is exact for sinusoids, and its double sum is `O(m)` per pair of components,
/// the sum over `l` at each lag `l − l'` being at most three geometric series.
pub(crate) fn exact_motion_avar(
    quadratic: &[[[f64; 3]; 3]; 3],
    c: &[[f64; 3]; 3],
    lines: &Lines,
    d: &[f64],
    fs: f64,
    taus: &[f64],
) -> [Vec<f64>; 3] {
    use rayon::prelude::*;
    let n = d.len();
    // The frequencies θ_p of the components: the DC, then each line at +θ and −θ (`neg`
    // maps a component to its conjugate's index).
    let mut theta = vec![0.0];
    for (f, _) in &lines.lines {
        let t = 2.0 * PI * f / fs;
        theta.push(t);
        theta.push(-t);
    }
    let p_count = theta.len();
    let neg = |i: usize| {
        if i == 0 {
            0
        } else if i % 2 == 1 {
            i + 1
        } else {
            i - 1
        }
    };
    // γ_p of u = M_k Ω for each output.
    let gammas: [Vec<[Complex<f64>; 3]>; 3] = std::array::from_fn(|k| {
        let m_k = &quadratic[k];
        let mv = |v: &[Complex<f64>; 3]| -> [Complex<f64>; 3] {
            std::array::from_fn(|b| (0..3).map(|a| v[a] * m_k[b][a]).sum())
        };
        let mut g = vec![mv(&lines.dc.map(|x| Complex::new(x, 0.0)))];
        for (_, gam) in &lines.lines {
            let v = mv(gam);
            g.push(v.map(|z| 0.5 * z));
            g.push(v.map(|z| 0.5 * z.conj()));
        }
        g
    });
    let lambda = |p: &[Complex<f64>; 3], q: &[Complex<f64>; 3]| -> Complex<f64> {
        let mut s = Complex::new(0.0, 0.0);
        for a in 0..3 {
            for b in 0..3 {
                s += p[a] * q[b] * c[a][b];
            }
        }
        s
    };
    // The pairs each output needs (Λ_pq ≠ 0).
    let needed: Vec<Vec<bool>> = (0..p_count)
        .map(|p| {
            (0..p_count)
                .map(|q| gammas.iter().any(|g| lambda(&g[p], &g[q]).norm() > 0.0))
                .collect()
        })
        .collect();
    // u_i (real) per output and the prefix sums of u and u·D.
    let rot: Vec<Vec<Complex<f64>>> = theta
        .iter()
        .map(|&t| super::windowed::phasors(n, t))
        .collect();
    let prefix = |x: &dyn Fn(usize) -> f64| -> Vec<f64> {
        let mut s = vec![0.0; n + 1];
        let mut acc = Neumaier::default();
        for i in 0..n {
            acc.add(x(i));
            s[i + 1] = acc.value();
        }
        s
    };
    // (Σ u, Σ u·D) per output.
    let sums: [(Axes3, Axes3); 3] = std::array::from_fn(|k| {
        let u: [Vec<f64>; 3] = std::array::from_fn(|b| {
            (0..n)
                .map(|i| (0..p_count).map(|p| (gammas[k][p][b] * rot[p][i]).re).sum())
                .collect()
        });
        (
            std::array::from_fn(|b| prefix(&|i| u[b][i])),
            std::array::from_fn(|b| prefix(&|i| u[b][i] * d[i])),
        )
    });
    let per_tau: Vec<[f64; 3]> = taus
        .par_iter()
        .map(|&t| {
            let m = ((t * fs).round() as usize).clamp(1, n / 2);
            let k_off = n + 1 - 2 * m;
            // The Toeplitz sums, shared by the outputs: Q(p, q) = Q(q, p) and
            // Q(−p, −q) = conj Q(p, q) (a and D are real).
            let mut q_pq = vec![vec![None::<Complex<f64>>; p_count]; p_count];
            for p in 0..p_count {
                for q in p..p_count {
                    if !needed[p][q] {
                        continue;
                    }
                    let v = match q_pq[neg(p)][neg(q)] {
                        Some(v) => v.conj(),
                        None => toeplitz_sum(d, m, theta[p], theta[p] + theta[q]),
                    };
                    q_pq[p][q] = Some(v);
                    q_pq[q][p] = Some(v);
                }
            }
            let mf = m as f64;
            let win = |s: &[f64], j: usize| (s[j + 2 * m] - 2.0 * s[j + m] + s[j]) / mf;
            std::array::from_fn(|k| {
                let (pu, pud) = &sums[k];
                let mut sep = Neumaier::default();
                for j in 0..k_off {
                    let s: [f64; 3] = std::array::from_fn(|b| win(&pu[b], j));
                    let sd: [f64; 3] = std::array::from_fn(|b| win(&pud[b], j));
                    let mut v = 0.0;
                    for a in 0..3 {
                        for b in 0..3 {
                            v += sd[a] * c[a][b] * s[b];
                        }
                    }
                    sep.add(v);
                }
                let sep = sep.value() / k_off as f64;
                let g = &gammas[k];
                let mut t_avg = 0.0;
                for p in 0..p_count {
                    for q in 0..p_count {
                        let lam = lambda(&g[p], &g[q]);
                        if lam.norm() == 0.0 {
                            continue;
                        }
                        let qv = q_pq[p][q].expect("computed for every needed pair");
                        t_avg += (lam * dirichlet(theta[p] + theta[q], k_off) * qv).re;
                    }
                }
                2.0 * (2.0 * sep - t_avg)
            })
        })
        .collect();
    std::array::from_fn(|k| per_tau.iter().map(|v| v[k]).collect())
}

/// A series per axis.
type Axes3 = [Vec<f64>; 3];

/// `(1/K)·Σ_{j<K} e^{iθj}`.
fn dirichlet(theta: f64, k: usize) -> Complex<f64> {
    if theta == 0.0 {
        return Complex::new(1.0, 0.0);
    }
    let z = Complex::from_polar(1.0, theta);
    (Complex::from_polar(1.0, theta * k as f64) - 1.0) / ((z - 1.0) * k as f64)
}

/// `Σ_{l,l' < 2m} a_l a_l' D(|l − l'|) e^{iθ_p l}·e^{iθ_q l'}` with `w = θ_p + θ_q`, as
/// `Σ_δ D(|δ|) e^{iθ_p δ}·Σ_{l'} a_{l'+δ} a_{l'} e^{iwl'}`: for each lag δ = l − l' the sum
/// over l' runs over at most three pieces of constant sign (split where l' or l' + δ
/// crosses m), each a geometric series.
fn toeplitz_sum(d: &[f64], m: usize, theta_p: f64, w: f64) -> Complex<f64> {
    let two_m = 2 * m;
    let pw = super::windowed::phasors(two_m + 1, w);
    let zp = super::windowed::phasors(two_m, theta_p);
    let den = pw[1] - 1.0;
    let geo = |a: usize, b: usize| -> Complex<f64> {
        if b <= a {
            Complex::new(0.0, 0.0)
        } else if w == 0.0 {
            Complex::new((b - a) as f64, 0.0)
        } else {
            (pw[b] - pw[a]) / den
        }
    };
    let h = |x: usize| if x < m { -1.0 } else { 1.0 };
    let mut total = Complex::new(0.0, 0.0);
    let mi = m as i64;
    for delta in -(two_m as i64 - 1)..=(two_m as i64 - 1) {
        let dv = d[delta.unsigned_abs() as usize];
        if dv == 0.0 {
            continue;
        }
        let lo = (-delta).max(0);
        let hi = (two_m as i64).min(two_m as i64 - delta);
        let mut cuts = [lo, mi.clamp(lo, hi), (mi - delta).clamp(lo, hi), hi];
        cuts[1..3].sort_unstable();
        let mut e = Complex::new(0.0, 0.0);
        for piece in cuts.windows(2) {
            let (a, b) = (piece[0] as usize, piece[1] as usize);
            if b > a {
                let sign = h(a) * h((a as i64 + delta) as usize);
                e += geo(a, b) * sign;
            }
        }
        let z = if delta >= 0 {
            zp[delta as usize]
        } else {
            zp[(-delta) as usize].conj()
        };
        total += z * e * dv;
    }
    total / (m as f64 * m as f64)
}

#[cfg(test)]
mod exact_avar_tests {
    use super::*;

    /// The prefix-sum and geometric-series form equals the defining quadruple sum
    /// `(1/2K)Σ_j Σ_{i,i'} a a 4u_iᵀC u_i' R(i, i')` on a short record, for a motion of two
    /// lines and a DC on three axes and a full C (a structure function of a random walk plus
    /// a flicker-like part), to 1e-10 relative.
    #[test]
    fn exact_motion_avar_equals_the_defining_sum() {
        let n = 64;
        let fs = 2.0;
        let d: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64 / fs;
                0.7 * t + 0.3 * (1.0 + t).ln() + 0.05 * t * t / (1.0 + t)
            })
            .collect();
        let lines = Lines {
            dc: [0.3, -0.2, 0.1],
            lines: vec![
                (
                    0.11,
                    [
                        Complex::new(0.5, 0.2),
                        Complex::new(0.0, -0.4),
                        Complex::new(0.1, 0.0),
                    ],
                ),
                (
                    0.37,
                    [
                        Complex::new(-0.2, 0.3),
                        Complex::new(0.25, 0.0),
                        Complex::new(0.0, 0.6),
                    ],
                ),
            ],
        };
        let m_k = [[0.0, 0.4, -0.3], [0.4, 0.2, 0.5], [-0.3, 0.5, -0.1]];
        let c = [[1.0, 0.2, -0.1], [0.2, 0.8, 0.3], [-0.1, 0.3, 1.2]];
        let taus: Vec<f64> = [1usize, 2, 5, 11, 20, 32]
            .iter()
            .map(|&m| m as f64 / fs)
            .collect();
        let others = [[0.1, 0.0, 0.2], [0.0, -0.3, 0.0], [0.2, 0.0, 0.4]];
        let got = exact_motion_avar(&[others, m_k, [[0.0; 3]; 3]], &c, &lines, &d, fs, &taus);
        // A zero output has no motion term.
        assert!(got[2].iter().all(|&v| v == 0.0));
        let omega = |i: usize| -> [f64; 3] {
            let t = i as f64 / fs;
            std::array::from_fn(|a| {
                lines.dc[a]
                    + lines
                        .lines
                        .iter()
                        .map(|(f, g)| (g[a] * Complex::from_polar(1.0, 2.0 * PI * f * t)).re)
                        .sum::<f64>()
            })
        };
        let r = |i: usize, j: usize| d[i] + d[j] - d[i.abs_diff(j)];
        for (mat, got) in [(others, &got[0]), (m_k, &got[1])] {
            let u: Vec<[f64; 3]> = (0..n)
                .map(|i| {
                    let o = omega(i);
                    std::array::from_fn(|b| (0..3).map(|a| mat[b][a] * o[a]).sum())
                })
                .collect();
            for (t, g) in taus.iter().zip(got) {
                let m = (t * fs).round() as usize;
                let k = n + 1 - 2 * m;
                let a = |l: usize| if l < m { -1.0 } else { 1.0 } / m as f64;
                let mut total = 0.0;
                for j in 0..k {
                    for l in 0..2 * m {
                        for lp in 0..2 * m {
                            let (i, ip) = (j + l, j + lp);
                            let mut q = 0.0;
                            for x in 0..3 {
                                for y in 0..3 {
                                    q += u[i][x] * c[x][y] * u[ip][y];
                                }
                            }
                            total += a(l) * a(lp) * 4.0 * q * r(i, ip);
                        }
                    }
                }
                let want = total / (2.0 * k as f64);
                assert!(
                    (g / want - 1.0).abs() < 1e-10,
                    "m = {m}: {g} against the defining sum {want}"
                );
            }
        }
    }
}
