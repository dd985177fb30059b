//! Linear (not circular) convolution on realfft, and the even-spectrum autoconvolution used
//! for the leakage term.

use std::sync::Arc;

use realfft::num_complex::Complex;
use realfft::{ComplexToReal, RealToComplex};

/// FFT convolution engine; plans come from the process-wide cache.
pub struct Convolver {
    _private: (),
}

impl Default for Convolver {
    fn default() -> Self {
        Self::new()
    }
}

impl std::fmt::Debug for Convolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Convolver")
    }
}

/// Half-width of the low-frequency block whose products are summed directly in
/// [`Convolver::even_autoconvolution`] (see there).
pub const DIRECT_HALF_WIDTH: usize = 64;

impl Convolver {
    /// A new engine.
    pub fn new() -> Self {
        Convolver { _private: () }
    }

    fn plans(&mut self, n: usize) -> (Arc<dyn RealToComplex<f64>>, Arc<dyn ComplexToReal<f64>>) {
        (crate::fft::forward(n), crate::fft::inverse(n))
    }

    /// Linear convolution `c_m = Σ_j a_j b_{m−j}`, length `a.len() + b.len() − 1`, by
    /// zero-padded real FFTs (O(N log N)). Empty if either input is empty.
    pub fn linear(&mut self, a: &[f64], b: &[f64]) -> Vec<f64> {
        self.convolve(a, Some(b))
    }

    /// Linear autoconvolution `c_m = Σ_j a_j a_{m−j}`: [`Self::linear`] of `a` with itself,
    /// with one forward transform instead of two.
    pub fn auto_linear(&mut self, a: &[f64]) -> Vec<f64> {
        self.convolve(a, None)
    }

    /// `a * b`, or `a * a` when `b` is `None` (one transform fewer).
    fn convolve(&mut self, a: &[f64], b: Option<&[f64]>) -> Vec<f64> {
        let b_len = b.map_or(a.len(), |b| b.len());
        if a.is_empty() || b_len == 0 {
            return Vec::new();
        }
        let out_len = a.len() + b_len - 1;
        let n = out_len.next_power_of_two().max(2);
        let (fwd, inv) = self.plans(n);
        let mut buf = vec![0.0; n];
        let transform = |x: &[f64], buf: &mut Vec<f64>| {
            buf.iter_mut().for_each(|v| *v = 0.0);
            buf[..x.len()].copy_from_slice(x);
            let mut out = fwd.make_output_vec();
            fwd.process(buf, &mut out)
                .expect("buffer sizes from the plan");
            out
        };
        let mut fa = transform(a, &mut buf);
        let scale = 1.0 / n as f64;
        match b {
            Some(b) => {
                let fb = transform(b, &mut buf);
                for (x, y) in fa.iter_mut().zip(&fb) {
                    *x = *x * *y * scale;
                }
            }
            None => fa.iter_mut().for_each(|x| *x = *x * *x * scale),
        }
        // Real inputs give exactly real DC and Nyquist bins; clear rounding residue anyway.
        fa[0] = Complex::new(fa[0].re, 0.0);
        let last = fa.len() - 1;
        fa[last] = Complex::new(fa[last].re, 0.0);
        inv.process(&mut fa, &mut buf)
            .expect("buffer sizes from the plan");
        buf.truncate(out_len);
        buf
    }

    /// Autoconvolution of an even two-sided spectrum given by its half `h[k] = a(f_k)`,
    /// `f_k = k·df`, `k = 0..=K` (so `a(−f_k) = h[k]`), band-limited to `|f| ≤ K·df`:
    /// returns `(a * a)(f_m) = Σ_j a_j a_{m−j} · df` for `m = 0..=K`.
    ///
    /// The products involving the low block `|j| ≤ J` ([`DIRECT_HALF_WIDTH`]) are summed
    /// directly and the rest by FFT: `a*a = 2·(a_L * a) − a_L * a_L + a_H * a_H`. For the red
    /// spectra of integrated noise the dominant products are the low-block ones, so the
    /// FFT's absolute rounding error (∝ ‖a_H‖²) stays far below the result even where it
    /// has fallen by many decades.
    pub fn even_autoconvolution(&mut self, h: &[f64], df: f64) -> Vec<f64> {
        let k = match h.len() {
            0 => return Vec::new(),
            n => n - 1,
        };
        let two_sided = |j: isize| h[j.unsigned_abs()];
        let jl = DIRECT_HALF_WIDTH.min(k) as isize;
        let ki = k as isize;
        let mut out = vec![0.0; k + 1];
        // Interior m (2J < m ≤ K − J): every product is in range and none is low–low, so
        // the direct part is a dot product with the reversed low block.
        let coef: Vec<f64> = (-jl..=jl).map(|j| two_sided(-j)).collect();
        let interior = (2 * jl + 1) as usize..=(k as isize - jl).max(0) as usize;
        for m in interior.clone() {
            let window = &h[m - jl as usize..=m + jl as usize];
            out[m] = 2.0 * dot8(&coef, window);
        }
        for (m, o) in out.iter_mut().enumerate() {
            if interior.contains(&m) {
                continue;
            }
            let m = m as isize;
            let mut direct = 0.0;
            let mut low_low = 0.0;
            for j in -jl..=jl {
                let r = m - j;
                if r.abs() <= ki {
                    let p = two_sided(j) * two_sided(r);
                    direct += p;
                    if r.abs() <= jl {
                        low_low += p;
                    }
                }
            }
            *o = 2.0 * direct - low_low;
        }
        if k as isize > jl {
            let hh = even_high_autoconvolution(h, jl as usize);
            for (o, v) in out.iter_mut().zip(&hh) {
                *o += v;
            }
        }
        out.iter_mut().for_each(|v| *v *= df);
        out
    }
}

/// `(a_H * a_H)(m)`, m = 0 … K, of the even sequence `a_H(j) = h[|j|]` for `J < |j| ≤ K`
/// (0 elsewhere).
///
/// A circular convolution of length `L ≥ 3K + 1` has no wrap-around for these m (the linear
/// result lives on `[−2K, 2K]`), and L is taken 5-smooth rather than the next power of two
/// above 4K + 1. The sequence is circularly even, so its transform S is real and even and
/// the inverse transform of S² is the forward one divided by L: one real-FFT plan, used twice
/// (planning costs about as much as a transform at these lengths).
fn even_high_autoconvolution(h: &[f64], jl: usize) -> Vec<f64> {
    let k = h.len() - 1;
    let l = smooth_even_at_least(3 * k + 1);
    let fwd = crate::fft::forward(l);
    let mut buf = vec![0.0; l];
    for j in jl + 1..=k {
        buf[j] = h[j];
        buf[l - j] = h[j];
    }
    let mut spec = fwd.make_output_vec();
    fwd.process(&mut buf, &mut spec)
        .expect("buffer sizes from the plan");
    let scale = 1.0 / l as f64;
    for (q, v) in spec.iter().enumerate() {
        let s2 = v.re * v.re * scale;
        buf[q] = s2;
        if q > 0 && q < l - q {
            buf[l - q] = s2;
        }
    }
    fwd.process(&mut buf, &mut spec)
        .expect("buffer sizes from the plan");
    spec.iter().take(k + 1).map(|v| v.re).collect()
}

/// The smallest even `2^a·3^b·5^c ≥ n` (fast FFT lengths).
fn smooth_even_at_least(n: usize) -> usize {
    let mut best = n.next_power_of_two().max(2);
    let mut p5 = 1usize;
    while p5 < best {
        let mut p35 = p5;
        while p35 < best {
            let mut v = p35 * 2;
            while v < n {
                v *= 2;
            }
            best = best.min(v);
            p35 *= 3;
        }
        p5 *= 5;
    }
    best
}

/// `Σ a_i b_i` with eight partial sums (the compiler vectorises it; a single running sum is
/// a chain of dependent additions).
fn dot8(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 8];
    let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for l in 0..8 {
            acc[l] += x[l] * y[l];
        }
    }
    let tail: f64 = ra.iter().zip(rb).map(|(x, y)| x * y).sum();
    acc.iter().sum::<f64>() + tail
}

/// Reference O(N·M) linear convolution, for tests and as the obviously-correct definition.
pub fn direct_linear(a: &[f64], b: &[f64]) -> Vec<f64> {
    if a.is_empty() || b.is_empty() {
        return Vec::new();
    }
    let mut c = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            c[i + j] += x * y;
        }
    }
    c
}

#[cfg(test)]
mod tests {
    use super::smooth_even_at_least;

    /// The smallest even 5-smooth number ≥ n, against a brute-force search.
    #[test]
    fn smooth_lengths_are_the_smallest_even_5_smooth() {
        let smooth = |mut v: usize| {
            for p in [2, 3, 5] {
                while v % p == 0 {
                    v /= p;
                }
            }
            v == 1
        };
        for n in 1..3000usize {
            let want = (n..).find(|&v| v % 2 == 0 && smooth(v)).unwrap();
            assert_eq!(smooth_even_at_least(n), want, "n = {n}");
        }
        assert_eq!(smooth_even_at_least(3_000_001), 3_037_500);
    }
}
