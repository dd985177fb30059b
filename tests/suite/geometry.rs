//! The estimator derived from geometry: Eqs. 4–5 of the paper, centripetal sign, gains,
//! general arrays, ill-conditioned arrays.

use std::f64::consts::SQRT_2;

use gfins::geometry::{Sensor, SensorArray};
use gfins::Error;

use crate::util::Rng;

const EXACT: f64 = 1e-12;

fn close(a: f64, b: f64, what: &str) {
    assert!(
        (a - b).abs() <= EXACT * (1.0 + b.abs()),
        "{what}: {a} vs {b}"
    );
}

#[test]
fn cube_reproduces_eq4_and_eq5() {
    let l = 0.25;
    let est = SensorArray::cube(l).unwrap().estimator().unwrap();
    let mut rng = Rng::new(1);
    for _ in 0..20 {
        let a: Vec<f64> = (0..6).map(|_| rng.normal()).collect();
        let out = est.apply(&a, [0.0; 3]);
        let (a1, a2, a3, a4, a5, a6) = (a[0], a[1], a[2], a[3], a[4], a[5]);
        let k = 1.0 / (2.0 * SQRT_2 * l);
        close(out[3], k * (a1 - a2 + a5 - a6), "Eq. 4 x");
        close(out[4], k * (-a1 + a3 - a4 - a6), "Eq. 4 y");
        close(out[5], k * (a2 - a3 - a4 + a5), "Eq. 4 z");
        let k = 1.0 / (2.0 * SQRT_2);
        close(out[0], k * (a1 + a2 - a5 - a6), "Eq. 5 x");
        close(out[1], k * (a1 + a3 - a4 + a6), "Eq. 5 y");
        close(out[2], k * (a2 + a3 + a4 + a5), "Eq. 5 z");
    }
}

#[test]
fn cube_centripetal_correction_sign() {
    // Eq. 5: + ℓ(Ω_yΩ_z, Ω_xΩ_z, Ω_xΩ_y) on the linear rows, nothing on the angular rows.
    let l = 0.4;
    let est = SensorArray::cube(l).unwrap().estimator().unwrap();
    let mut rng = Rng::new(2);
    for _ in 0..20 {
        let w = [rng.normal(), rng.normal(), rng.normal()];
        let out = est.apply(&[0.0; 6], w);
        close(out[0], l * w[1] * w[2], "x");
        close(out[1], l * w[0] * w[2], "y");
        close(out[2], l * w[0] * w[1], "z");
        for (k, o) in out.iter().enumerate().skip(3) {
            close(*o, 0.0, &format!("angular row {k}"));
        }
    }
}

fn random_state(rng: &mut Rng) -> ([f64; 3], [f64; 3], [f64; 3]) {
    let mut v = || [rng.normal(), rng.normal(), rng.normal()];
    (v(), v(), v())
}

#[test]
fn estimator_recovers_rigid_body_state() {
    // Readings A_i = u_i·(a + Ω̇×r_i + Ω×(Ω×r_i)) of random states; with the true Ω the
    // estimator returns a and Ω̇ exactly, for the cube and for a 12-sensor least-squares array.
    let cube = SensorArray::cube(0.25).unwrap();
    let mut sensors = cube.sensors().to_vec();
    let mut rng = Rng::new(3);
    for _ in 0..6 {
        sensors.push(Sensor {
            position_m: [rng.normal() * 0.3, rng.normal() * 0.3, rng.normal() * 0.3],
            axis: [rng.normal(), rng.normal(), rng.normal()],
        });
    }
    let twelve = SensorArray::new("twelve", sensors).unwrap();
    for array in [cube, twelve] {
        let est = array.estimator().unwrap();
        for _ in 0..20 {
            let (a, wd, w) = random_state(&mut rng);
            let out = est.apply(&array.readings(a, wd, w), w);
            for i in 0..3 {
                assert!((out[i] - a[i]).abs() < 1e-10, "{}: a[{i}]", array.name());
                assert!(
                    (out[3 + i] - wd[i]).abs() < 1e-10,
                    "{}: wdot[{i}]",
                    array.name()
                );
            }
        }
    }
}

#[test]
fn cube_noise_gains() {
    // Angular rows: 4 sensors weighted 1/(2√2ℓ) → 4/(8ℓ²) = 1/(2ℓ²) (Eq. 6 prints 1/(8ℓ²));
    // linear rows: 4 sensors weighted 1/(2√2) → 1/2. Off-diagonal gains vanish.
    for l in [0.1, 0.25, 1.0] {
        let p = SensorArray::cube(l)
            .unwrap()
            .estimator()
            .unwrap()
            .gain_matrix();
        for k in 0..3 {
            close(p[k][k], 0.5, "linear gain");
            close(p[3 + k][3 + k], 1.0 / (2.0 * l * l), "angular gain");
        }
        for a in 0..6 {
            for b in 0..6 {
                if a != b {
                    close(p[a][b], 0.0, "off-diagonal");
                }
            }
        }
    }
    let p = SensorArray::cube(0.25)
        .unwrap()
        .estimator()
        .unwrap()
        .gain_matrix();
    close(p[3][3], 8.0, "angular gain at 0.25 m");
}

#[test]
fn leakage_gain_is_the_isserlis_sum_and_matches_monte_carlo() {
    // A skewed 7-sensor array has correlated angular-velocity errors (C not diagonal).
    let mut rng = Rng::new(4);
    let mut sensors = SensorArray::cube(0.3).unwrap().sensors().to_vec();
    sensors[2].axis = [0.3, 1.0, 0.8];
    sensors.push(Sensor {
        position_m: [0.2, -0.1, 0.25],
        axis: [1.0, 0.2, -0.4],
    });
    let est = SensorArray::new("skewed", sensors)
        .unwrap()
        .estimator()
        .unwrap();
    let c = est.angular_gain();
    assert!(
        c[0][1].abs() > 1e-3 * c[0][0],
        "test needs correlated errors"
    );
    for k in 0..3 {
        let m = est.quadratic[k];
        // Isserlis: Var(wᵀMw) = Σ M_ab M_cd (C_ac C_bd + C_ad C_bc).
        let mut s = 0.0;
        for a in 0..3 {
            for b in 0..3 {
                for cc in 0..3 {
                    for d in 0..3 {
                        s += m[a][b] * m[cc][d] * (c[a][cc] * c[b][d] + c[a][d] * c[b][cc]);
                    }
                }
            }
        }
        let g = est.leakage_gain(k, k);
        assert!(
            (g - s).abs() <= 1e-12 * s.abs(),
            "trace form {g} vs sum {s}"
        );
        // Monte Carlo: w ~ N(0, C) by Cholesky; 200 000 draws give the variance of a
        // quadratic form to ≈ √(κ/n) ≈ 0.6 % (κ ≤ 8 for Gaussian quadratic forms): 3 %.
        let l00 = c[0][0].sqrt();
        let l10 = c[1][0] / l00;
        let l11 = (c[1][1] - l10 * l10).sqrt();
        let l20 = c[2][0] / l00;
        let l21 = (c[2][1] - l20 * l10) / l11;
        let l22 = (c[2][2] - l20 * l20 - l21 * l21).sqrt();
        let n = 200_000;
        let (mut sum, mut sum2) = (0.0, 0.0);
        for _ in 0..n {
            let z = [rng.normal(), rng.normal(), rng.normal()];
            let w = [
                l00 * z[0],
                l10 * z[0] + l11 * z[1],
                l20 * z[0] + l21 * z[1] + l22 * z[2],
            ];
            let q: f64 = (0..3)
                .map(|a| (0..3).map(|b| w[a] * m[a][b] * w[b]).sum::<f64>())
                .sum();
            sum += q;
            sum2 += q * q;
        }
        let var = sum2 / n as f64 - (sum / n as f64).powi(2);
        assert!(((var - g) / g).abs() < 0.03, "Monte Carlo {var} vs {g}");
    }
}

/// The cube's design matrix has HᵀH = diag(2I, 2ℓ²I) (six face-diagonal axes; each lever arm
/// r × u of length ℓ), so its singular values are √2 and √2ℓ and the condition number is
/// max(ℓ, 1/ℓ): the SVD must give it to rounding.
#[test]
fn cube_condition_number_closed_form() {
    for l in [0.1, 0.25, 0.7, 1.0, 3.0] {
        let c = SensorArray::cube(l)
            .unwrap()
            .estimator()
            .unwrap()
            .condition_number;
        let expected = if l < 1.0 { 1.0 / l } else { l };
        assert!(
            (c / expected - 1.0).abs() < 1e-13,
            "ℓ={l}: {c} vs {expected}"
        );
    }
}

#[test]
fn degenerate_arrays_are_errors() {
    // All axes parallel: angular acceleration about that axis is unobservable.
    let sensors: Vec<Sensor> = (0..6)
        .map(|i| Sensor {
            position_m: [i as f64 * 0.1, (i % 2) as f64 * 0.2, 0.0],
            axis: [0.0, 0.0, 1.0],
        })
        .collect();
    let err = SensorArray::new("parallel", sensors)
        .unwrap()
        .estimator()
        .unwrap_err();
    match &err {
        Error::IllConditionedArray {
            condition_number, ..
        } => assert!(*condition_number > 1e7, "{condition_number}"),
        e => panic!("{e}"),
    }
    assert!(err.to_string().contains("condition number"), "{err}");

    let five = SensorArray::cube(0.25).unwrap().sensors()[..5].to_vec();
    assert!(SensorArray::new("five", five).is_err());
    let mut zero = SensorArray::cube(0.25).unwrap().sensors().to_vec();
    zero[0].axis = [0.0; 3];
    assert!(SensorArray::new("zero axis", zero).is_err());
    for l in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(SensorArray::cube(l).is_err(), "half-size {l}");
    }
}
