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
//! `+ℓ(Ω_yΩ_z, Ω_xΩ_z, Ω_xΩ_y)` on the linear rows and none on the angular rows. This is the
//! **integrating** estimator ([`EstimatorKind::Integrating`], the default).
//!
//! The **tensor** estimator ([`EstimatorKind::Tensor`], N ≥ 12) writes the reading as linear
//! in twelve unknowns, `A_i = u_i·(a + W r_i)` with `W = [Ω̇×] + [Ω×]²`: the N×12 design
//! matrix has rows `[u_iᵀ, vec(u_i r_iᵀ)ᵀ]` (`W_ab` multiplies `u_a r_b`). Its pseudo-inverse
//! gives `a` and `W` with no angular-velocity estimate at all — so no quadratic term, no
//! leakage and no motion up-conversion — and `Ω̇` from the skew part of `W`:
//! `Ω̇_x = (W_zy − W_yz)/2`, `Ω̇_y = (W_xz − W_zx)/2`, `Ω̇_z = (W_yx − W_xy)/2`. The symmetric
//! part is `ΩΩᵀ − |Ω|²I`, so `|Ω|² = −tr(W)/2` ([`Estimator::rate_squared_weights`]) and the
//! rotation axis up to its sign; at rest it carries no rate information.

// Small dense linear algebra reads best with explicit indices.
#![allow(clippy::needless_range_loop)]

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// 3-vector.
pub type Vec3 = [f64; 3];

pub(crate) fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn cross(a: Vec3, b: Vec3) -> Vec3 {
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
pub(crate) fn three<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Vec3, D::Error> {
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

/// Which estimator an array's readings go through (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EstimatorKind {
    /// Least squares for `[a; Ω̇]` with the centripetal correction from the integrated
    /// angular-velocity estimate (N ≥ 6; the paper's estimator).
    #[default]
    Integrating,
    /// Least squares for `a` and the angular-acceleration tensor `W` (N ≥ 12): no
    /// angular-velocity feedback, no leakage, no motion up-conversion.
    Tensor,
}

impl EstimatorKind {
    /// The name used in files and on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            EstimatorKind::Integrating => "integrating",
            EstimatorKind::Tensor => "tensor",
        }
    }

    /// Fewest sensors the estimator needs.
    pub fn min_sensors(self) -> usize {
        match self {
            EstimatorKind::Integrating => 6,
            EstimatorKind::Tensor => 12,
        }
    }
}

impl std::fmt::Display for EstimatorKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for EstimatorKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "integrating" => Ok(EstimatorKind::Integrating),
            "tensor" => Ok(EstimatorKind::Tensor),
            other => Err(Error::invalid(
                "estimator",
                format!("{other:?} is not an estimator; use \"integrating\" or \"tensor\""),
            )),
        }
    }
}

/// An array of N ≥ 6 uniaxial accelerometers on a rigid body, and the estimator its readings
/// go through.
///
/// Fields are private: an array always has ≥ 6 finite sensors with unit axes
/// ([`SensorArray::new`]), also when read back from a saved output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ArrayFields")]
pub struct SensorArray {
    name: String,
    sensors: Vec<Sensor>,
    estimator: EstimatorKind,
}

#[derive(Deserialize)]
struct ArrayFields {
    name: String,
    sensors: Vec<Sensor>,
    #[serde(default)]
    estimator: EstimatorKind,
}

impl TryFrom<ArrayFields> for SensorArray {
    type Error = Error;
    fn try_from(a: ArrayFields) -> Result<Self> {
        Ok(SensorArray::new(a.name, a.sensors)?.with_estimator(a.estimator))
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
        Ok(SensorArray {
            name,
            sensors,
            estimator: EstimatorKind::Integrating,
        })
    }

    /// The same array with readings going through estimator `kind`.
    pub fn with_estimator(mut self, kind: EstimatorKind) -> Self {
        self.estimator = kind;
        self
    }

    /// The estimator the readings go through.
    pub fn estimator_kind(&self) -> EstimatorKind {
        self.estimator
    }

    /// The same array drawn for a size `to_m` instead of `from_m` (every position becomes
    /// `r·to_m/from_m`, computed as `(r/from_m)·to_m` so that a bundled array rescaled to its
    /// own size is unchanged bit for bit), axes unchanged, with a new name.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `half_size_m` unless both sizes are finite, > 0 and
    /// at most [`MAX_POSITION_M`]; as [`SensorArray::new`] for positions beyond it.
    pub fn rescaled(&self, from_m: f64, to_m: f64, name: impl Into<String>) -> Result<Self> {
        for v in [from_m, to_m] {
            if !(v.is_finite() && v > 0.0 && v <= MAX_POSITION_M) {
                return Err(Error::invalid(
                    "half_size_m",
                    format!(
                        "must be a finite length > 0 m and at most 1e6 m, got {}",
                        crate::error::num(v)
                    ),
                ));
            }
        }
        let sensors = self
            .sensors
            .iter()
            .map(|s| Sensor {
                position_m: s.position_m.map(|v| v / from_m * to_m),
                ..*s
            })
            .collect();
        Ok(SensorArray::new(name, sensors)?.with_estimator(self.estimator))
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

    /// The N×12 design matrix of the tensor estimator, rows `[u_iᵀ, vec(u_i r_iᵀ)ᵀ]`: the
    /// unknowns are `[a; W_xx, W_xy, W_xz, W_yx, …, W_zz]` (row-major `W`).
    pub fn tensor_design_matrix(&self) -> Vec<[f64; 12]> {
        self.sensors
            .iter()
            .map(|s| {
                let (u, r) = (s.axis, s.position_m);
                let mut row = [0.0; 12];
                row[..3].copy_from_slice(&u);
                for a in 0..3 {
                    for b in 0..3 {
                        row[3 + 3 * a + b] = u[a] * r[b];
                    }
                }
                row
            })
            .collect()
    }

    /// The estimator of this array ([`SensorArray::estimator_kind`]).
    ///
    /// # Errors
    /// [`Error::IllConditionedArray`] (with `condition_number`) when the design matrix is rank
    /// deficient (the message names the unobservable combinations of the unknowns) or its
    /// condition number `σ_max/σ_min` exceeds [`MAX_CONDITION_NUMBER`]; for the tensor
    /// estimator also with fewer than 12 sensors.
    pub fn estimator(&self) -> Result<Estimator> {
        match self.estimator {
            EstimatorKind::Integrating => self.integrating_estimator(),
            EstimatorKind::Tensor => self.tensor_estimator(),
        }
    }

    fn integrating_estimator(&self) -> Result<Estimator> {
        let h = self.design_matrix();
        const NAMES: [&str; 6] = ["a_x", "a_y", "a_z", "wdot_x", "wdot_y", "wdot_z"];
        let (e, cond) = self.pseudo_inverse(&h, &NAMES)?;
        let residue = 16.0 * f64::EPSILON * cond;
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
        // Rounding residue relative to each row's own scale Σ_i |E_ki|·2|r_i| (|Q_i| ≤ 2|r_i|),
        // so that a row whose exact M_k vanishes gets exact zeros even when every row does.
        for (k, mk) in m.iter_mut().enumerate() {
            let bound: f64 = self
                .sensors
                .iter()
                .zip(&e)
                .map(|(s, ei)| ei[k].abs() * 2.0 * dot(s.position_m, s.position_m).sqrt())
                .sum();
            mk.iter_mut()
                .flatten()
                .filter(|v| v.abs() <= residue * bound)
                .for_each(|v| *v = 0.0);
        }
        Ok(Estimator {
            kind: EstimatorKind::Integrating,
            weights: e,
            quadratic: m,
            condition_number: cond,
            tensor_weights: None,
        })
    }

    fn tensor_estimator(&self) -> Result<Estimator> {
        let n = self.sensors.len();
        if n < 12 {
            return Err(Error::IllConditionedArray {
                name: self.name.clone(),
                condition_number: f64::INFINITY,
                message: format!(
                    "the tensor estimator has 12 unknowns (a and the 9 entries of W) and needs \
                     at least 12 sensors, got {n}; use estimator = \"integrating\""
                ),
            });
        }
        const NAMES: [&str; 12] = [
            "a_x", "a_y", "a_z", "W_xx", "W_xy", "W_xz", "W_yx", "W_yy", "W_yz", "W_zx", "W_zy",
            "W_zz",
        ];
        let h = self.tensor_design_matrix();
        let (e12, cond) = self.pseudo_inverse(&h, &NAMES)?;
        // W_ab is unknown 3 + 3a + b.
        let w = |a: usize, b: usize| 3 + 3 * a + b;
        let weights = e12
            .iter()
            .map(|r| {
                [
                    r[0],
                    r[1],
                    r[2],
                    0.5 * (r[w(2, 1)] - r[w(1, 2)]),
                    0.5 * (r[w(0, 2)] - r[w(2, 0)]),
                    0.5 * (r[w(1, 0)] - r[w(0, 1)]),
                ]
            })
            .collect();
        Ok(Estimator {
            kind: EstimatorKind::Tensor,
            weights,
            quadratic: [[[0.0; 3]; 3]; 6],
            condition_number: cond,
            tensor_weights: Some(e12),
        })
    }

    /// The pseudo-inverse `H⁺` of a design matrix with `P` unknowns named `names`, stored as
    /// `e[i][k]` (weight of sensor i in unknown k), and its condition number.
    fn pseudo_inverse<const P: usize>(
        &self,
        h: &[[f64; P]],
        names: &[&str; P],
    ) -> Result<(Vec<[f64; P]>, f64)> {
        let n = h.len();
        let ill = |cond: f64, why: String| Error::IllConditionedArray {
            name: self.name.clone(),
            condition_number: cond,
            message: why,
        };
        let too_large = |cond: f64, extra: &str| {
            ill(
                cond,
                format!(
                    "condition number of the design matrix is {cond:.3e} (limit {:e}){extra}: \
                     the sensors do not determine {}; change positions or axes",
                    MAX_CONDITION_NUMBER,
                    if P == 6 {
                        "linear and angular acceleration"
                    } else {
                        "linear acceleration and the angular-acceleration tensor"
                    }
                ),
            )
        };
        if h.iter().flatten().any(|v| !v.is_finite()) {
            return Err(too_large(f64::NAN, " (non-finite entries)"));
        }
        // E = H⁺ = V Σ⁻¹ Uᵀ from the SVD of H itself (not the normal equations, which would
        // square the condition number); the condition number is σ_max/σ_min.
        let hm = nalgebra::DMatrix::from_fn(n, P, |i, j| h[i][j]);
        let svd = hm.svd(true, true);
        let sv = &svd.singular_values;
        let smax = sv.iter().fold(0.0f64, |a, &v| a.max(v));
        let smin = sv.iter().fold(f64::INFINITY, |a, &v| a.min(v));
        let cond = if smin > 0.0 {
            smax / smin
        } else {
            f64::INFINITY
        };
        let (Some(u), Some(v_t)) = (svd.u.as_ref(), svd.v_t.as_ref()) else {
            return Err(too_large(cond, " (no singular vectors)"));
        };
        // Rank: singular values above the rounding level of H.
        let tol = (n.max(P) as f64) * f64::EPSILON * smax * 64.0;
        let null: Vec<Vec<f64>> = (0..P)
            .filter(|&j| sv[j] <= tol)
            .map(|j| (0..P).map(|c| v_t[(j, c)]).collect())
            .collect();
        if !null.is_empty() {
            return Err(ill(
                f64::INFINITY,
                format!(
                    "the design matrix has rank {} of {P} (condition number inf): the readings \
                     never see {}; change positions or axes{}",
                    P - null.len(),
                    describe_null_space(null, names),
                    if P == 12 {
                        " (axes out of the face planes, or triaxial clusters)"
                    } else {
                        ""
                    }
                ),
            ));
        }
        if cond.is_nan() || cond > MAX_CONDITION_NUMBER {
            return Err(too_large(cond, ""));
        }
        let mut e = vec![[0.0; P]; n];
        for (i, row) in e.iter_mut().enumerate() {
            for (k, ek) in row.iter_mut().enumerate() {
                *ek = (0..P).map(|j| v_t[(j, k)] * u[(i, j)] / sv[j]).sum();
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
        Ok((e, cond))
    }
}

/// The null space of a design matrix (rows: basis vectors over the unknowns) in reduced row
/// echelon form, so that each combination is as sparse as the space allows, written out:
/// `W_xx, W_yy, W_zz` or `a_x − 0.25 W_yz`.
fn describe_null_space(mut rows: Vec<Vec<f64>>, names: &[&str]) -> String {
    let p = names.len();
    let mut used = vec![false; p];
    for r in 0..rows.len() {
        // Pivot: the largest remaining entry of this row.
        let Some(col) = (0..p)
            .filter(|&c| !used[c])
            .max_by(|&a, &b| rows[r][a].abs().total_cmp(&rows[r][b].abs()))
        else {
            break;
        };
        used[col] = true;
        let piv = rows[r][col];
        rows[r].iter_mut().for_each(|v| *v /= piv);
        for o in 0..rows.len() {
            if o != r {
                let f = rows[o][col];
                for c in 0..p {
                    rows[o][c] -= f * rows[r][c];
                }
            }
        }
    }
    // In the order of the unknowns (each row's first non-zero entry).
    let lead = |r: &Vec<f64>| r.iter().position(|v| v.abs() > 1e-9).unwrap_or(p);
    rows.sort_by_key(lead);
    let combos: Vec<String> = rows
        .iter()
        .map(|row| {
            let big = row.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let mut out = String::new();
            for (c, &v) in row.iter().enumerate() {
                let v = v / big;
                if v.abs() < 1e-9 {
                    continue;
                }
                // Three significant digits: 0.25, 1.5e-4 (a fixed 3 decimals printed a small
                // coefficient of a near-planar array as 0).
                let mag = if v.abs() >= 0.01 {
                    let m = format!("{:.3}", v.abs());
                    m.trim_end_matches('0').trim_end_matches('.').to_string()
                } else {
                    format!("{:.2e}", v.abs())
                };
                let coef = if mag == "1" {
                    String::new()
                } else {
                    format!("{mag} ")
                };
                if out.is_empty() {
                    out = format!("{}{coef}{}", if v < 0.0 { "-" } else { "" }, names[c]);
                } else {
                    out += &format!(" {} {coef}{}", if v < 0.0 { "-" } else { "+" }, names[c]);
                }
            }
            out
        })
        .collect();
    combos.join(", ")
}

/// The estimator as built, stepped through a record: the one time-stepping estimator of the
/// simulator and of `tolerance`. At each sample it takes the linear outputs `E·A` and returns
/// `(â, Ω̇̂, Ω̂)`: Ω̂ by the trapezoid from its initial value (a predictor–corrector, Heun, for
/// arrays whose angular rows are quadratic in Ω̂), `â = (E·A)_lin + Ω̂ᵀM_kΩ̂`. The quadratic
/// forms are evaluated as six coefficients on the monomials of Ω̂ (the symmetric part of M).
#[derive(Debug, Clone)]
pub struct EstimatorStepper {
    m: [[f64; 6]; 6],
    angular_quadratic: bool,
    dt: f64,
    w_hat: Vec3,
    wd_prev: Vec3,
    started: bool,
}

impl EstimatorStepper {
    /// A stepper for `est` at the step `dt_s` (s) from the estimated angular velocity `w0`.
    pub fn new(est: &Estimator, dt_s: f64, w0: Vec3) -> Self {
        let coefficients = |m: &[[f64; 3]; 3]| {
            [
                m[0][0],
                m[1][1],
                m[2][2],
                m[0][1] + m[1][0],
                m[0][2] + m[2][0],
                m[1][2] + m[2][1],
            ]
        };
        EstimatorStepper {
            m: std::array::from_fn(|k| coefficients(&est.quadratic[k])),
            angular_quadratic: (3..6).any(|k| est.has_quadratic(k)),
            dt: dt_s,
            w_hat: w0,
            wd_prev: [0.0; 3],
            started: false,
        }
    }

    /// The estimated angular velocity after the last step (the initial value before the first).
    pub fn angular_velocity(&self) -> Vec3 {
        self.w_hat
    }

    /// One sample: `lin` the estimator's linear outputs `E·A` at it. Returns the estimated
    /// linear acceleration, angular acceleration and angular velocity at the sample.
    #[inline]
    pub fn step(&mut self, lin: &[f64; 6]) -> (Vec3, Vec3, Vec3) {
        #[inline]
        fn monomials(w: Vec3) -> [f64; 6] {
            [
                w[0] * w[0],
                w[1] * w[1],
                w[2] * w[2],
                w[0] * w[1],
                w[0] * w[2],
                w[1] * w[2],
            ]
        }
        #[inline]
        fn dot6(a: &[f64; 6], b: &[f64; 6]) -> f64 {
            a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5]
        }
        let dt = self.dt;
        if self.started {
            let mut wd_next = [lin[3], lin[4], lin[5]];
            if self.angular_quadratic {
                let pred = monomials(std::array::from_fn(|c| {
                    self.w_hat[c] + dt * self.wd_prev[c]
                }));
                for c in 0..3 {
                    wd_next[c] += dot6(&self.m[3 + c], &pred);
                }
            }
            for c in 0..3 {
                self.w_hat[c] += 0.5 * dt * (self.wd_prev[c] + wd_next[c]);
            }
        }
        self.started = true;
        let mono = monomials(self.w_hat);
        let mut wd = [lin[3], lin[4], lin[5]];
        if self.angular_quadratic {
            for c in 0..3 {
                wd[c] += dot6(&self.m[3 + c], &mono);
            }
        }
        let a = std::array::from_fn(|c| lin[c] + dot6(&self.m[c], &mono));
        self.wd_prev = wd;
        (a, wd, self.w_hat)
    }
}

/// The linear estimator `E` and the centripetal quadratic forms of an array.
///
/// Output order everywhere: `[a_x, a_y, a_z, Ω̇_x, Ω̇_y, Ω̇_z]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimator {
    /// Which estimator this is.
    pub kind: EstimatorKind,
    /// `weights[i][k] = E_ki`: weight of sensor `i` in output `k`.
    pub weights: Vec<[f64; 6]>,
    /// `quadratic[k]` = `M_k`: output `k` gets `+ Ω̂ᵀ M_k Ω̂`.
    pub quadratic: [[[f64; 3]; 3]; 6],
    /// Condition number of the design matrix `H` (N×6, or N×12 for the tensor estimator).
    pub condition_number: f64,
    /// Tensor estimator: `tensor_weights[i][j]`, the weight of sensor `i` in unknown `j` of
    /// `[a_x, a_y, a_z, W_xx, W_xy, W_xz, W_yx, …, W_zz]` (None for the integrating estimator).
    pub tensor_weights: Option<Vec<[f64; 12]>>,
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

    /// Tensor estimator: the linear acceleration and the tensor `W = [Ω̇×] + [Ω×]²` from
    /// readings (None for the integrating estimator).
    pub fn apply_tensor(&self, readings: &[f64]) -> Option<(Vec3, [[f64; 3]; 3])> {
        let t = self.tensor_weights.as_ref()?;
        let mut x = [0.0; 12];
        for (w, r) in t.iter().zip(readings) {
            for j in 0..12 {
                x[j] += w[j] * r;
            }
        }
        Some((
            [x[0], x[1], x[2]],
            std::array::from_fn(|a| std::array::from_fn(|b| x[3 + 3 * a + b])),
        ))
    }

    /// Tensor estimator: the weight of each sensor in `|Ω|² = −tr(W)/2` (the symmetric part
    /// of `W` is `ΩΩᵀ − |Ω|²I`). Its PSD is `Σ_i w_i²·G_n`; at a rate `|Ω| > 0` the rate error
    /// is `δ|Ω| = δ(|Ω|²)/(2|Ω|)` to first order; at rest it carries no rate information.
    pub fn rate_squared_weights(&self) -> Option<Vec<f64>> {
        let t = self.tensor_weights.as_ref()?;
        Some(t.iter().map(|r| -0.5 * (r[3] + r[7] + r[11])).collect())
    }

    /// Whether output `k` carries a quadratic (centripetal) term: `M_k` is not zero relative
    /// to the largest entry of all the `M` (for the cube the angular rows have none).
    pub fn has_quadratic(&self, k: usize) -> bool {
        let largest = |m: &[[f64; 3]; 3]| m.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
        let all = self.quadratic.iter().map(largest).fold(0.0f64, f64::max);
        largest(&self.quadratic[k]) > 1e-12 * all
    }

    /// Feedback coefficient μ of the angular rows (dimensionless): the quadratic terms the
    /// integrated angular-velocity error feeds back into the angular-acceleration estimate,
    /// `δΩ̇_k = e_k + δΩᵀM_kδΩ` (k = Ω̇_x, Ω̇_y, Ω̇_z), are bounded by `μ|δΩ|²` with
    /// `μ = √(Σ_k ‖M_k‖₂²)` (‖·‖₂ the largest |eigenvalue| of the symmetric `M_k`). Zero for
    /// the cube and for the tensor estimator. `|δΩ|' ≤ |e| + μ|δΩ|²` blows up from `|δΩ| = x`
    /// after `1/(μx)`: see [`feedback_index`].
    pub fn feedback_coefficient(&self) -> f64 {
        self.quadratic[3..]
            .iter()
            .map(|m| {
                let sym = nalgebra::Matrix3::from_fn(|a, b| 0.5 * (m[a][b] + m[b][a]));
                let norm = sym
                    .symmetric_eigenvalues()
                    .iter()
                    .fold(0.0f64, |acc, v| acc.max(v.abs()));
                norm * norm
            })
            .sum::<f64>()
            .sqrt()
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

/// The feedback index κ of an integrating estimator over a record of `duration_s`:
/// `κ = μ·σ_Ω·T`, with μ the [`Estimator::feedback_coefficient`] and `σ_Ω` the record rms of
/// the first-order angular-velocity error magnitude (rad/s). It is the record length in units
/// of the blow-up time `1/(μσ_Ω)` of the Riccati-type error equation
/// `|δΩ|' ≤ |e| + μ|δΩ|²` started from a typical error, and the first-order analysis' relative
/// error grows like κ. docs/theory.md derives it and justifies the threshold
/// [`FEEDBACK_INDEX_LIMIT`] with the simulator.
pub fn feedback_index(mu: f64, omega_rms_rad_s: f64, duration_s: f64) -> f64 {
    mu * omega_rms_rad_s * duration_s
}

/// Above this feedback index `predict` warns that its first-order analysis is outside its
/// domain (docs/theory.md: the threshold from the simulator).
pub const FEEDBACK_INDEX_LIMIT: f64 = 0.5;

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

#[cfg(test)]
mod stepper_tests {
    use super::*;

    /// The stepper on constant linear outputs: Ω̂ is the trapezoid's exact line `w0 + α·t`
    /// (the cube's angular rows have no quadratic term), and each output equals
    /// [`Estimator::apply`] at that Ω̂ (the full quadratic forms, against the stepper's
    /// monomials: to rounding, 1e-14 relative).
    #[test]
    fn the_stepper_integrates_and_applies_the_estimator() {
        let cube = SensorArray::cube(0.25).unwrap();
        let est = cube.estimator().unwrap();
        let dt = 0.01;
        let w0 = [0.1, -0.2, 0.05];
        let lin = [0.3, -0.1, 0.2, 1e-3, 2e-3, -5e-4];
        let mut st = EstimatorStepper::new(&est, dt, w0);
        for k in 0..500 {
            let (a, wd, w) = st.step(&lin);
            let t = k as f64 * dt;
            for c in 0..3 {
                let want = w0[c] + lin[3 + c] * t;
                assert!((w[c] - want).abs() < 1e-14, "{k}: {w:?}");
                assert_eq!(wd[c].to_bits(), lin[3 + c].to_bits());
            }
            // The linear rows carry the centripetal term Ω̂ᵀM_kΩ̂.
            for c in 0..3 {
                let q = quad_form(&est.quadratic[c], w);
                assert!((a[c] - (lin[c] + q)).abs() <= 1e-14 * (lin[c].abs() + q.abs()));
            }
        }
    }
}
