//! Sensor arrays and the estimator derived from their geometry.
//!
//! Sensor `i` sits at `r_i` (m, from the centre of mass) with unit sensitive axis `u_i`. For a
//! rigid body with linear acceleration `a`, angular acceleration `Ω̇` and angular velocity `Ω`
//! its reading is (paper Eqs. 1–3)
//!
//! ```text
//! A_i = u_i·(a + Ω̇ × r_i + Ω × (Ω × r_i))
//!     = [u_iᵀ, (r_i × u_i)ᵀ]·[a; Ω̇] + c_i(Ω),     c_i(Ω) = (u_i·Ω)(r_i·Ω) − (u_i·r_i)|Ω|².
//! ```
//!
//! Stacking the rows gives `A = H·[a; Ω̇] + c(Ω)` with the N×6 matrix `H`. The estimator is its
//! (least-squares) pseudo-inverse `E = (HᵀH)⁻¹Hᵀ`, so `[â; Ω̇̂] = E·(A − c(Ω̂))`: output `k` is
//! `Σ_i E_ki A_i + Ω̂ᵀ M_k Ω̂` with `M_k = −Σ_i E_ki Q_i` and `Q_i` the symmetric matrix of
//! `c_i`. For the paper's cube this reproduces Eqs. 4–5, including the correction
//! `+ℓ(Ω_yΩ_z, Ω_xΩ_z, Ω_xΩ_y)` on the linear rows and none on the angular rows.

// Small dense linear algebra reads best with explicit indices.
#![allow(clippy::needless_range_loop)]

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// 3-vector.
pub type Vec3 = [f64; 3];

fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// One uniaxial accelerometer.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sensor {
    /// Position from the centre of mass in m.
    #[serde(deserialize_with = "three")]
    pub position_m: Vec3,
    /// Sensitive axis (normalised on construction of the array).
    #[serde(deserialize_with = "three")]
    pub axis: Vec3,
}

/// A vector of exactly three numbers (a longer or shorter list is an error, not truncated).
fn three<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Vec3, D::Error> {
    let v: Vec<f64> = Deserialize::deserialize(d)?;
    <[f64; 3]>::try_from(v.as_slice()).map_err(|_| {
        serde::de::Error::custom(format!("expected 3 components [x, y, z], got {}", v.len()))
    })
}

/// Largest distance of a sensor from the centre of mass accepted, m (1000 km): beyond it the
/// design matrix's condition number (∝ the array's size) leaves any useful range, and its
/// products leave f64's.
pub const MAX_POSITION_M: f64 = 1e6;

/// Largest condition number of `H` accepted: beyond it an estimate loses more than 7 of f64's
/// 16 digits to the array's geometry, which no trade study should rely on.
pub const MAX_CONDITION_NUMBER: f64 = 1e7;

/// An array of N ≥ 6 uniaxial accelerometers on a rigid body.
///
/// Fields are private: an array always has ≥ 6 finite sensors with unit axes
/// ([`SensorArray::new`]), also when read back from a saved output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ArrayFields")]
pub struct SensorArray {
    name: String,
    sensors: Vec<Sensor>,
}

#[derive(Deserialize)]
struct ArrayFields {
    name: String,
    sensors: Vec<Sensor>,
}

impl TryFrom<ArrayFields> for SensorArray {
    type Error = Error;
    fn try_from(a: ArrayFields) -> Result<Self> {
        SensorArray::new(a.name, a.sensors)
    }
}

impl SensorArray {
    /// The paper's cube of side 2ℓ (`half_size_m` = ℓ): sensors at the face centres with axes
    /// along the face diagonals (the table in docs/theory.md, verified against Eqs. 4–5).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `half_size_m` unless ℓ is finite and > 0.
    pub fn cube(half_size_m: f64) -> Result<Self> {
        if !(half_size_m.is_finite() && half_size_m > 0.0 && half_size_m <= MAX_POSITION_M) {
            return Err(Error::invalid(
                "half_size_m",
                format!(
                    "must be a finite length > 0 m and at most 1e6 m, got {}",
                    crate::error::num(half_size_m)
                ),
            ));
        }
        let l = half_size_m;
        let table: [(Vec3, Vec3); 6] = [
            ([0.0, 0.0, -1.0], [1.0, 1.0, 0.0]),
            ([0.0, -1.0, 0.0], [1.0, 0.0, 1.0]),
            ([-1.0, 0.0, 0.0], [0.0, 1.0, 1.0]),
            ([1.0, 0.0, 0.0], [0.0, -1.0, 1.0]),
            ([0.0, 1.0, 0.0], [-1.0, 0.0, 1.0]),
            ([0.0, 0.0, 1.0], [-1.0, 1.0, 0.0]),
        ];
        let sensors = table
            .iter()
            .map(|(r, u)| Sensor {
                position_m: [r[0] * l, r[1] * l, r[2] * l],
                axis: *u,
            })
            .collect();
        SensorArray::new(
            format!("cube (half-size {} m)", crate::error::num(l)),
            sensors,
        )
    }

    /// An array from its sensors; axes are normalised.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for fewer than 6 sensors, a non-finite coordinate or a zero
    /// axis (naming the sensor, 1-based).
    pub fn new(name: impl Into<String>, mut sensors: Vec<Sensor>) -> Result<Self> {
        let name = name.into();
        if sensors.len() < 6 {
            return Err(Error::invalid(
                "sensor",
                format!(
                    "array {name}: a gyro-free INS needs at least 6 sensors, got {}",
                    sensors.len()
                ),
            ));
        }
        for (i, s) in sensors.iter_mut().enumerate() {
            if let Some(r) = s.position_m.iter().find(|v| v.abs() > MAX_POSITION_M) {
                return Err(Error::invalid(
                    format!("sensor {}", i + 1),
                    format!(
                        "array {name}: position_m component {} m is beyond {} m of the centre \
                         of mass",
                        crate::error::num(*r),
                        crate::error::num(MAX_POSITION_M)
                    ),
                ));
            }
            if !s.position_m.iter().chain(&s.axis).all(|v| v.is_finite()) {
                return Err(Error::invalid(
                    format!("sensor {}", i + 1),
                    format!("array {name}: position_m and axis must be finite numbers"),
                ));
            }
            // Axes of huge components are brought to unit size first, so that |u|² does not
            // overflow (the direction is all that matters).
            let big = s.axis.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if big > 1e150 {
                s.axis = [s.axis[0] / big, s.axis[1] / big, s.axis[2] / big];
            }
            let n = dot(s.axis, s.axis).sqrt();
            if n < 1e-12 {
                return Err(Error::invalid(
                    format!("sensor {} axis", i + 1),
                    format!("array {name}: the sensitive axis must be a non-zero vector"),
                ));
            }
            // An axis already of unit length (to rounding) is kept as it is, so that
            // normalising is idempotent and a saved array reads back bit for bit.
            if (n - 1.0).abs() > 4.0 * f64::EPSILON {
                s.axis = [s.axis[0] / n, s.axis[1] / n, s.axis[2] / n];
            }
        }
        Ok(SensorArray { name, sensors })
    }

    /// Name for messages and the inputs echo.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The sensors, axes normalised.
    pub fn sensors(&self) -> &[Sensor] {
        &self.sensors
    }

    /// The N×6 design matrix rows `[u_iᵀ, (r_i × u_i)ᵀ]`.
    pub fn design_matrix(&self) -> Vec<[f64; 6]> {
        self.sensors
            .iter()
            .map(|s| {
                let m = cross(s.position_m, s.axis);
                [s.axis[0], s.axis[1], s.axis[2], m[0], m[1], m[2]]
            })
            .collect()
    }

    /// The ideal (noise-free) readings for a rigid-body state.
    pub fn readings(&self, accel: Vec3, ang_accel: Vec3, ang_vel: Vec3) -> Vec<f64> {
        self.sensors
            .iter()
            .map(|s| {
                let r = s.position_m;
                let wxr = cross(ang_vel, r);
                let centripetal = cross(ang_vel, wxr);
                let tang = cross(ang_accel, r);
                let tot = [
                    accel[0] + tang[0] + centripetal[0],
                    accel[1] + tang[1] + centripetal[1],
                    accel[2] + tang[2] + centripetal[2],
                ];
                dot(s.axis, tot)
            })
            .collect()
    }

    /// The estimator of this array.
    ///
    /// # Errors
    /// [`Error::IllConditionedArray`] (with `condition_number`) when `H` is singular or its
    /// condition number `σ_max/σ_min` exceeds [`MAX_CONDITION_NUMBER`].
    pub fn estimator(&self) -> Result<Estimator> {
        let h = self.design_matrix();
        let n = h.len();
        let ill = |cond: f64, why: &str| Error::IllConditionedArray {
            name: self.name.clone(),
            condition_number: cond,
            message: format!(
                "condition number of the design matrix is {cond:.3e} (limit {:e}){why}: the \
                 sensors do not determine linear and angular acceleration; change positions or \
                 axes",
                MAX_CONDITION_NUMBER
            ),
        };
        if h.iter().flatten().any(|v| !v.is_finite()) {
            return Err(ill(f64::NAN, " (non-finite entries)"));
        }
        // E = H⁺ = V Σ⁻¹ Uᵀ from the SVD of H itself (not the normal equations, which would
        // square the condition number); the condition number is σ_max/σ_min.
        let hm = nalgebra::DMatrix::from_fn(n, 6, |i, j| h[i][j]);
        let svd = hm.svd(true, true);
        let (smin, smax) = svd
            .singular_values
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            });
        let cond = if smin > 0.0 {
            smax / smin
        } else {
            f64::INFINITY
        };
        if cond.is_nan() || cond > MAX_CONDITION_NUMBER {
            return Err(ill(cond, ""));
        }
        let (Some(u), Some(v_t)) = (svd.u.as_ref(), svd.v_t.as_ref()) else {
            return Err(ill(cond, " (no singular vectors)"));
        };
        // E = H⁺, 6 × N, stored as e[i][k] = E_ki.
        let mut e = vec![[0.0; 6]; n];
        for (i, row) in e.iter_mut().enumerate() {
            for (k, ek) in row.iter_mut().enumerate() {
                *ek = (0..6)
                    .map(|j| v_t[(j, k)] * u[(i, j)] / svd.singular_values[j])
                    .sum();
            }
        }
        // The SVD leaves rounding residue (~ε·cond relative) where the exact pseudo-inverse
        // has zeros (the cube's symmetric entries, and through them its M_k): clear it, so that
        // structural zeros stay exact zeros.
        let residue = 16.0 * f64::EPSILON * cond;
        let e_max = e.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
        e.iter_mut()
            .flatten()
            .filter(|v| v.abs() <= residue * e_max)
            .for_each(|v| *v = 0.0);
        // Quadratic forms: output k gets + Ωᵀ M_k Ω.
        let mut m = [[[0.0; 3]; 3]; 6];
        for (i, s) in self.sensors.iter().enumerate() {
            let (u, r) = (s.axis, s.position_m);
            let ur = dot(u, r);
            for k in 0..6 {
                for a in 0..3 {
                    for b in 0..3 {
                        let q = 0.5 * (u[a] * r[b] + r[a] * u[b]) - if a == b { ur } else { 0.0 };
                        m[k][a][b] -= e[i][k] * q;
                    }
                }
            }
        }
        let m_max = m
            .iter()
            .flatten()
            .flatten()
            .fold(0.0f64, |a, v| a.max(v.abs()));
        m.iter_mut()
            .flatten()
            .flatten()
            .filter(|v| v.abs() <= residue * m_max)
            .for_each(|v| *v = 0.0);
        Ok(Estimator {
            weights: e,
            quadratic: m,
            condition_number: cond,
        })
    }
}

/// The linear estimator `E` and the centripetal quadratic forms of an array.
///
/// Output order everywhere: `[a_x, a_y, a_z, Ω̇_x, Ω̇_y, Ω̇_z]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimator {
    /// `weights[i][k] = E_ki`: weight of sensor `i` in output `k`.
    pub weights: Vec<[f64; 6]>,
    /// `quadratic[k]` = `M_k`: output `k` gets `+ Ω̂ᵀ M_k Ω̂`.
    pub quadratic: [[[f64; 3]; 3]; 6],
    /// Condition number of the design matrix `H`.
    pub condition_number: f64,
}

impl Estimator {
    /// Applies the estimator to readings given the estimated angular velocity:
    /// `[â; Ω̇̂] = E·A + (Ω̂ᵀ M_k Ω̂)_k`.
    pub fn apply(&self, readings: &[f64], ang_vel: Vec3) -> [f64; 6] {
        let mut out = [0.0; 6];
        for (w, a) in self.weights.iter().zip(readings) {
            for k in 0..6 {
                out[k] += w[k] * a;
            }
        }
        for (k, o) in out.iter_mut().enumerate() {
            *o += quad_form(&self.quadratic[k], ang_vel);
        }
        out
    }

    /// Whether output `k` carries a quadratic (centripetal) term: `M_k` is not zero relative
    /// to the largest entry of all the `M` (for the cube the angular rows have none).
    pub fn has_quadratic(&self, k: usize) -> bool {
        let largest = |m: &[[f64; 3]; 3]| m.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
        let all = self.quadratic.iter().map(largest).fold(0.0f64, f64::max);
        largest(&self.quadratic[k]) > 1e-12 * all
    }

    /// Noise gain matrix `P = E Eᵀ` (6×6): for uncorrelated sensors of PSD `G_n`, the
    /// cross-spectrum of outputs k and l is `P_kl · G_n`.
    pub fn gain_matrix(&self) -> [[f64; 6]; 6] {
        let mut p = [[0.0; 6]; 6];
        for w in &self.weights {
            for a in 0..6 {
                for b in 0..6 {
                    p[a][b] += w[a] * w[b];
                }
            }
        }
        p
    }

    /// The 3×3 angular block `C = P[3..6, 3..6]`.
    pub fn angular_gain(&self) -> [[f64; 3]; 3] {
        let p = self.gain_matrix();
        let mut c = [[0.0; 3]; 3];
        for a in 0..3 {
            for b in 0..3 {
                c[a][b] = p[3 + a][3 + b];
            }
        }
        c
    }

    /// Gaussian-moment (Isserlis) leakage gain of output `k` with `l`:
    /// `2·tr(M_k C M_l C)`; the two-sided cross-spectrum of the quadratic terms is this gain
    /// times `σ * σ`, σ the two-sided unit angular-velocity spectrum.
    pub fn leakage_gain(&self, k: usize, l: usize) -> f64 {
        let c = self.angular_gain();
        let mk = mat_mul(&self.quadratic[k], &c);
        let ml = mat_mul(&self.quadratic[l], &c);
        let prod = mat_mul(&mk, &ml);
        2.0 * (prod[0][0] + prod[1][1] + prod[2][2])
    }
}

fn quad_form(m: &[[f64; 3]; 3], w: Vec3) -> f64 {
    (0..3)
        .map(|a| (0..3).map(|b| w[a] * m[a][b] * w[b]).sum::<f64>())
        .sum()
}

fn mat_mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}
