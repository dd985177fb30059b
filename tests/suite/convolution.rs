//! The convolution engine against a direct O(N²) sum, a delta, and the Lorentzian pair.

use std::f64::consts::PI;

use gfins::propagation::convolution::{direct_linear, Convolver, DIRECT_HALF_WIDTH};

use crate::util::{assert_rel, Rng};

#[test]
fn fft_matches_direct_sum() {
    let mut rng = Rng::new(11);
    let mut conv = Convolver::new();
    for (na, nb) in [(1, 1), (5, 3), (100, 37), (1000, 1000)] {
        let a: Vec<f64> = (0..na).map(|_| rng.uniform()).collect();
        let b: Vec<f64> = (0..nb).map(|_| rng.uniform() - 0.5).collect();
        let fast = conv.linear(&a, &b);
        let slow = direct_linear(&a, &b);
        assert_eq!(fast.len(), na + nb - 1);
        let scale = slow.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (f, s) in fast.iter().zip(&slow) {
            // FFT rounding is absolute, ~eps·log2(N)·max: 1e-12 of the peak is generous.
            assert!((f - s).abs() <= 1e-12 * scale, "{f} vs {s}");
        }
        // The autoconvolution (one forward transform) against the direct sum.
        let fast = conv.auto_linear(&b);
        let slow = direct_linear(&b, &b);
        assert_eq!(fast.len(), 2 * nb - 1);
        let scale = slow.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (f, s) in fast.iter().zip(&slow) {
            assert!((f - s).abs() <= 1e-12 * scale, "auto {f} vs {s}");
        }
    }
}

#[test]
fn delta_returns_input() {
    let mut rng = Rng::new(5);
    let a: Vec<f64> = (0..300).map(|_| rng.uniform()).collect();
    let mut delta = vec![0.0; 7];
    delta[0] = 1.0;
    let c = Convolver::new().linear(&a, &delta);
    for i in 0..a.len() {
        assert!((c[i] - a[i]).abs() < 1e-14, "index {i}");
    }
    assert!(c[a.len()..].iter().all(|v| v.abs() < 1e-14));
}

#[test]
fn even_autoconvolution_matches_two_sided_direct_sum() {
    // Red spectrum with a large DC bin, like the leakage input; compared with the definition.
    for k in [10usize, DIRECT_HALF_WIDTH + 1, 700] {
        let df = 0.01;
        let mut h: Vec<f64> = (0..=k).map(|j| 1.0 / (1.0 + (j * j) as f64)).collect();
        h[0] = 50.0;
        let two: Vec<f64> = (0..=2 * k)
            .map(|i| h[(i as isize - k as isize).unsigned_abs()])
            .collect();
        let full = direct_linear(&two, &two);
        let fast = Convolver::new().even_autoconvolution(&h, df);
        for m in 0..=k {
            let expected = full[m + 2 * k] * df;
            // Direct low-block products plus FFT for the rest: relative 1e-10 even where the
            // result has fallen by 5 decades.
            assert_rel(&format!("K={k} m={m}"), fast[m], expected, 1e-10);
        }
    }
}

#[test]
fn lorentzian_pair() {
    // L_a(f) = (a/π)/(a² + f²); L_a * L_b = L_{a+b} on the whole line. On a grid of spacing
    // Δf = 0.002 the Riemann sum of these smooth functions is exact to O(exp(−2πa/Δf)); what
    // is lost is the truncation at |f| = 200, where each factor has fallen to ~a/(πf²):
    // O(1e-7) relative for |f| ≤ 5 (measured: 1e-8 at f = 0, 2e-7 at f = 5). Tolerance 1e-6.
    let (a, b) = (0.5, 0.8);
    let df = 0.002;
    let k = 100_000;
    let la = |f: f64, w: f64| (w / PI) / (w * w + f * f);
    let ha: Vec<f64> = (0..=k).map(|j| la(j as f64 * df, a)).collect();
    let hb: Vec<f64> = (0..=k).map(|j| la(j as f64 * df, b)).collect();
    let two = |h: &[f64]| -> Vec<f64> {
        (0..=2 * k)
            .map(|i| h[(i as isize - k as isize).unsigned_abs()])
            .collect()
    };
    let c = Convolver::new().linear(&two(&ha), &two(&hb));
    for m in [0usize, 100, 500, 1000, 2500] {
        let f = m as f64 * df;
        let got = c[m + 2 * k] * df;
        assert_rel(&format!("Lorentzian f={f}"), got, la(f, a + b), 1e-6);
    }
    // The even autoconvolution of L_a gives L_{2a}.
    let auto = Convolver::new().even_autoconvolution(&ha, df);
    for m in [0usize, 250, 1000] {
        let f = m as f64 * df;
        assert_rel(
            &format!("auto Lorentzian f={f}"),
            auto[m],
            la(f, 2.0 * a),
            1e-2,
        );
    }
}
