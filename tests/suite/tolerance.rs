//! Mounting tolerances (`gfins tolerance`): first-order rms against the hand formulas for the
//! cube at rest under 1 g, and second order against exact geometry.

use gfins::geometry::SensorArray;
use gfins::navigation::{Navigation, STANDARD_GRAVITY_M_S2};
use gfins::propagation::sources::SensorModels;
use gfins::tolerance::{
    static_errors, tolerance, Perturbation, ToleranceReport, ToleranceSettings, Tolerances,
};
use gfins::{AccelerometerModel, Record};

use crate::util::assert_rel;

const G: f64 = STANDARD_GRAVITY_M_S2;

fn run(tol: Tolerances, draws: usize, nav: Navigation, record: Record) -> ToleranceReport {
    let cube = SensorArray::cube(0.25).unwrap();
    let m = AccelerometerModel::white(1e-6).unwrap();
    let mut s = ToleranceSettings::new(record, tol);
    s.draws = draws;
    s.seed = 3;
    s.navigation = nav;
    tolerance(&SensorModels::uniform(&m, 6), &cube, &s).unwrap()
}

fn flat() -> Navigation {
    Navigation {
        schuler: false,
        ..Navigation::on_earth()
    }
}

#[test]
fn static_misalignment_and_scale_factor_match_the_hand_formulas() {
    // At rest under 1 g the reading errors are δA_i = g(θ_i × u_i)_z (misalignment) and
    // δA_i = g·s_i·u_iz (scale factor), so output k's bias has variance
    // g²σ²Σ_i E_ik²(1 − u_iz²) and g²σ_s²Σ_i E_ik²u_iz² (E the cube's estimator weights,
    // u_i its face-diagonal axes). 4000 draws: the sample rms has a relative SE of
    // 1/√(2·4000) = 1.1 %: 5 %. Misplacement does nothing at rest.
    let cube = SensorArray::cube(0.25).unwrap();
    let est = cube.estimator().unwrap();
    let record = Record::new(10.0, 20.0).unwrap();
    let (sig_t, sig_s) = (2e-5, 40.0);
    let r = run(
        Tolerances {
            misalignment_rad: sig_t,
            misplacement_m: 1e-3,
            scale_factor_ppm: sig_s,
        },
        4000,
        flat(),
        record,
    );
    assert_eq!(r.kinds.len(), 3);
    for k in &r.kinds {
        for out in 0..6 {
            let hand: f64 = cube
                .sensors()
                .iter()
                .zip(&est.weights)
                .map(|(s, w)| {
                    let uz2 = s.axis[2] * s.axis[2];
                    w[out]
                        * w[out]
                        * match k.kind.as_str() {
                            "misalignment" => G * G * sig_t * sig_t * (1.0 - uz2),
                            "scale_factor" => G * G * (sig_s * 1e-6).powi(2) * uz2,
                            _ => 0.0,
                        }
                })
                .sum::<f64>()
                .sqrt();
            let got = if out < 3 {
                *k.linear_acceleration_bias_m_s2.rms.get(out)
            } else {
                *k.angular_acceleration_bias_rad_s2.rms.get(out - 3)
            };
            if k.kind == "misplacement" {
                assert_eq!(got, 0.0);
            } else {
                assert_rel(&format!("{} output {out}", k.kind), got, hand, 0.05);
            }
        }
    }
    // The three add in quadrature (independent draws).
    let all = r.linear_acceleration_bias_m_s2.rms.x;
    let parts: f64 = r
        .kinds
        .iter()
        .map(|k| k.linear_acceleration_bias_m_s2.rms.x.powi(2))
        .sum();
    assert_rel("sum", all, parts.sqrt(), 0.05);
}

#[test]
fn static_biases_integrate_into_position_as_c2_and_s3() {
    // Flat Earth: a constant bias b_a on a_x and b_ω on Ω̇_y give x = b_a·t²/2 + g·b_ω·t⁴/24
    // (the trapezoidal rule is exact for these polynomials to O(h²/t²)). With the hand
    // covariances of the misalignment biases, C_kl = g²σ²Σ_i E_ik E_il (1 − u_iz²):
    // E[x²] = C_aa t⁴/4 + g²C_ωω t⁸/576 + 2g·C_aω t⁶/48. 2000 draws: the sample rms has a
    // relative SE of 1/√4000 = 1.6 %: 5 %.
    let cube = SensorArray::cube(0.25).unwrap();
    let est = cube.estimator().unwrap();
    let sigma = 1e-5;
    let cov = |k: usize, l: usize| -> f64 {
        cube.sensors()
            .iter()
            .zip(&est.weights)
            .map(|(s, w)| G * G * sigma * sigma * w[k] * w[l] * (1.0 - s.axis[2] * s.axis[2]))
            .sum()
    };
    let record = Record::new(10.0, 30.0).unwrap();
    let r = run(
        Tolerances {
            misalignment_rad: sigma,
            ..Default::default()
        },
        2000,
        flat(),
        record,
    );
    for (i, &t) in r.time_s.iter().enumerate() {
        if t < 2.0 {
            continue;
        }
        let want = (cov(0, 0) * t.powi(4) / 4.0
            + G * G * cov(4, 4) * t.powi(8) / 576.0
            + 2.0 * G * cov(0, 4) * t.powi(6) / 48.0)
            .sqrt();
        assert_rel("x rms", r.position_error_m.rms.x[i], want, 0.05);
    }
}

#[test]
fn second_order_is_the_exact_geometrys_next_term() {
    // One deterministic perturbation of every sensor at rest under 1 g, scaled by ε: the exact
    // reading error is g·(1 + s)(R(θ)u)_z − g·u_z = g[(θ×u)_z + s·u_z] + g[½(θ×(θ×u))_z +
    // s(θ×u)_z] + O(ε³). Exact minus first order must equal E times the second-order
    // bracket to O(ε³): its residual falls 8× per halving of ε, and is below 1e-2 of the
    // second-order term at ε = 1e-3.
    let cube = SensorArray::cube(0.25).unwrap();
    let est = cube.estimator().unwrap();
    let base_t = [
        [0.3, -1.0, 0.5],
        [1.2, 0.2, -0.7],
        [-0.4, 0.9, 0.1],
        [0.8, 0.6, -1.1],
        [-1.0, -0.3, 0.4],
        [0.2, 1.1, 0.9],
    ];
    let base_s = [0.5, -1.0, 0.3, 0.8, -0.2, 1.1];
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let residual = |eps: f64| -> (f64, f64) {
        let p = Perturbation {
            theta_rad: base_t.iter().map(|t| t.map(|v| v * eps)).collect(),
            dr_m: vec![[0.0; 3]; 6],
            scale: base_s.iter().map(|v| v * eps).collect(),
        };
        let (first, exact) = static_errors(&cube, &p, G).unwrap();
        let mut worst: (f64, f64) = (0.0, 0.0);
        for k in 0..6 {
            let second: f64 = cube
                .sensors()
                .iter()
                .enumerate()
                .map(|(i, s)| {
                    let (t, u) = (p.theta_rad[i], s.axis);
                    let txu = cross(t, u);
                    let bracket = 0.5 * cross(t, txu)[2] + p.scale[i] * txu[2];
                    est.weights[i][k] * G * bracket
                })
                .sum();
            let r = (exact[k] - first[k] - second).abs();
            worst = (worst.0.max(r), worst.1.max(second.abs()));
        }
        worst
    };
    let (r1, s1) = residual(1e-3);
    let (r2, _) = residual(5e-4);
    assert!(
        r1 < 1e-2 * s1,
        "residual {r1:e} against second order {s1:e}"
    );
    let order = r1 / r2;
    assert!(
        (6.0..10.0).contains(&order),
        "residual ratio {order}: not third order"
    );
}

#[test]
fn second_order_starts_earlier_for_larger_tolerances() {
    // Over time the integrated angular-acceleration bias δΩ = b_ω·t feeds the centripetal
    // correction ℓ·δΩ_xδΩ_y (second order, growing as t²) into a_z: the time from which
    // exact geometry and first order differ by 10 % on z comes earlier for larger σ (as
    // 1/σ^½ to 1/σ: between 3× and 30× earlier for a 30× larger σ).
    let record = Record::new(2.0, 2000.0).unwrap();
    let at = |sigma: f64| {
        run(
            Tolerances {
                misalignment_rad: sigma,
                ..Default::default()
            },
            300,
            flat(),
            record,
        )
        .second_order_from_s
        .z
    };
    let (ts, tl) = (at(1e-5), at(3e-4));
    let (ts, tl) = (
        ts.expect("small σ reaches it"),
        tl.expect("large σ reaches it"),
    );
    assert!((3.0..30.0).contains(&(ts / tl)), "{ts} {tl}");
}

#[test]
fn bad_tolerance_inputs_are_errors() {
    let cube = SensorArray::cube(0.25).unwrap();
    let m = AccelerometerModel::white(1e-6).unwrap();
    let models = SensorModels::uniform(&m, 6);
    let record = Record::new(1.0, 100.0).unwrap();
    let ok = Tolerances {
        misalignment_rad: 1e-4,
        ..Default::default()
    };
    for (tol, nav, draws, field) in [
        (Tolerances::default(), flat(), 10, "tolerances"),
        (
            Tolerances {
                misalignment_rad: -1.0,
                ..ok
            },
            flat(),
            10,
            "misalignment_rad",
        ),
        (
            Tolerances {
                scale_factor_ppm: f64::NAN,
                ..ok
            },
            flat(),
            10,
            "scale_factor_ppm",
        ),
        (ok, Navigation::default(), 10, "gravity"),
        (ok, flat(), 1, "draws"),
    ] {
        let mut s = ToleranceSettings::new(record, tol);
        s.navigation = nav;
        s.draws = draws;
        let e = tolerance(&models, &cube, &s).unwrap_err().to_string();
        assert!(e.contains(field), "{field}: {e}");
    }
}

#[cfg(feature = "cli")]
#[test]
fn cli_tolerance_writes_json_and_a_chart() {
    use crate::cli::{fails, gfins};
    let dir = tempfile::tempdir().unwrap();
    let chart = dir.path().join("tol.png");
    let out = gfins()
        .args([
            "tolerance",
            "lf",
            "--gravity",
            "--duration-s",
            "200",
            "--draws",
            "50",
        ])
        .args([
            "--misalignment-rad",
            "1e-5",
            "--scale-factor-ppm",
            "10",
            "--format",
            "json",
        ])
        .arg("--chart")
        .arg(&chart)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let n = v["time_s"].as_array().unwrap().len();
    for key in [
        "position_error_exact_p95_m",
        "noise_position_error_p95_m",
        "orientation_error_exact_p95_rad",
    ] {
        assert_eq!(v[key]["x"].as_array().unwrap().len(), n, "{key}");
    }
    assert_eq!(
        v["position_error_m"]["p95"]["z"].as_array().unwrap().len(),
        n
    );
    assert_eq!(v["kinds"].as_array().unwrap().len(), 2);
    assert_eq!(
        v["equal_noise_scale_position_p95"]
            .as_array()
            .unwrap()
            .len(),
        n
    );
    assert_eq!(v["inputs"]["gravity_m_s2"].as_f64(), Some(G));
    assert!(std::fs::metadata(&chart).unwrap().len() > 10_000);
    fails(
        &["tolerance", "lf", "--gravity"],
        &["invalid tolerances", "--misalignment-rad"],
    );
    fails(
        &["tolerance", "lf", "--misalignment-rad", "1e-4"],
        &["invalid --gravity", "at rest without gravity"],
    );
    fails(
        &["tolerance", "lf", "--gravity", "--misalignment-rad", "0.5"],
        &["invalid --misalignment-rad"],
    );
}
