//! The strapdown navigator on Earth, simulated as built (issue 23): not the error equations.
//!
//! The navigator propagates its attitude `R̂` (body to the start's navigation frame, z up) by
//! exact rotation increments of its own angular-velocity estimate (`R̂ ← R̂·Exp(φ)`,
//! `φ = Δt·(Ω̂_{k−1} + Ω̂_k)/2`, Rodrigues' formula — to rounding by its series below
//! |φ| = 1e-2), resolves its estimated specific force `f̂` through it, adds its gravity model at
//! its own indicated position — point mass `γ(p) = −μp/|p|³`, `μ = gR²`, about the Earth's
//! centre `(0, 0, −R)` from the start, or uniform `−g·ẑ` on the flat Earth — and integrates
//! velocity and position (trapezoid, the gravity at a predicted position). The truth is the
//! rigid body (at rest at the start, or turning under the motion about its centre, whose
//! linear acceleration moves it), its attitude propagated by the same increments of the true
//! rate. The Schuler loop and the vertical channel's `2g/R` instability come out of the
//! gravity model; nothing is linearised.
//!
//! Errors are read against the truth: velocity and position in the start's navigation frame;
//! the orientation error as the rotation vector of `E = L(p̂)ᵀ·R̂·R_tᵀ·L(p_t)`, the navigator's
//! attitude relative to its indicated local level against the true attitude relative to the
//! true local level (`L(p)` turns ẑ into the local vertical at p; the identity on the flat
//! Earth). To first order `E = I + [θ]×` with `θ_y = θ_{n,y} − δx/R`, `θ_x = θ_{n,x} + δy/R`:
//! the level-frame tilt of the error equations (theory.md §13).

use crate::navigation::{Navigation, EARTH_RADIUS_M};

pub(crate) type Mat3 = [[f64; 3]; 3];
pub(crate) type Vec3 = [f64; 3];

pub(crate) const IDENTITY: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// `a·b` for 3×3 matrices.
pub(crate) fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
}

/// `aᵀ·b`.
fn mat_t_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[k][i] * b[k][j]).sum()))
}

/// `a·bᵀ`.
fn mat_mul_t(a: &Mat3, b: &Mat3) -> Mat3 {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[j][k]).sum()))
}

pub(crate) fn mat_vec(a: &Mat3, v: &Vec3) -> Vec3 {
    std::array::from_fn(|i| (0..3).map(|k| a[i][k] * v[k]).sum())
}

pub(crate) fn mat_t_vec(a: &Mat3, v: &Vec3) -> Vec3 {
    std::array::from_fn(|i| (0..3).map(|k| a[k][i] * v[k]).sum())
}

/// The rotation `Exp([φ]×)` (Rodrigues), by its series where `|φ| < 1e-2` (the first term left
/// out is `|φ|⁶/720 < 1.4e-15`).
pub(crate) fn exp_so3(phi: &Vec3) -> Mat3 {
    let a2 = phi[0] * phi[0] + phi[1] * phi[1] + phi[2] * phi[2];
    let (s, c) = if a2 < 1e-4 {
        // sin a / a and (1 − cos a)/a².
        (
            1.0 - a2 / 6.0 * (1.0 - a2 / 20.0),
            0.5 * (1.0 - a2 / 12.0 * (1.0 - a2 / 30.0)),
        )
    } else {
        let a = a2.sqrt();
        (a.sin() / a, (1.0 - a.cos()) / a2)
    };
    // I + s·[φ]× + c·[φ]×², with [φ]×² = φφᵀ − |φ|²I.
    let [x, y, z] = *phi;
    let d = 1.0 - c * a2;
    let (sx, sy, sz) = (s * x, s * y, s * z);
    let (cxy, cxz, cyz) = (c * x * y, c * x * z, c * y * z);
    [
        [d + c * x * x, cxy - sz, cxz + sy],
        [cxy + sz, d + c * y * y, cyz - sx],
        [cxz - sy, cyz + sx, d + c * z * z],
    ]
}

/// The rotation vector of a rotation matrix (angle in [0, π]).
pub(crate) fn log_so3(r: &Mat3) -> Vec3 {
    let v = [
        0.5 * (r[2][1] - r[1][2]),
        0.5 * (r[0][2] - r[2][0]),
        0.5 * (r[1][0] - r[0][1]),
    ];
    let s = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let c = 0.5 * (r[0][0] + r[1][1] + r[2][2] - 1.0);
    let angle = s.atan2(c);
    if s < 1e-300 {
        return [0.0; 3];
    }
    if angle < 3.0 {
        let f = angle / s;
        return v.map(|x| x * f);
    }
    // Near π the skew part loses its digits: the axis from the symmetric part.
    let b: Mat3 = std::array::from_fn(|i| {
        std::array::from_fn(|j| 0.5 * (r[i][j] + r[j][i]) - c * IDENTITY[i][j])
    });
    let i = (0..3)
        .max_by(|&a, &b2| b[a][a].total_cmp(&b[b2][b2]))
        .unwrap_or(0);
    let norm = b[i][i].max(0.0).sqrt();
    let mut axis: Vec3 = std::array::from_fn(|j| b[i][j] / norm.max(1e-300));
    let n = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
    axis = axis.map(|x| x / n.max(1e-300));
    // The skew part's sign fixes the direction.
    if axis[0] * v[0] + axis[1] * v[1] + axis[2] * v[2] < 0.0 {
        axis = axis.map(|x| -x);
    }
    axis.map(|x| x * angle)
}

/// The navigator's gravity model and the truth's: the point mass about `(0, 0, −R)` of the
/// start's frame (positions relative to the start), or uniform.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Gravity {
    g: f64,
    /// `None`: uniform (flat Earth).
    radius_m: Option<f64>,
}

impl Gravity {
    pub(crate) fn of(nav: &Navigation) -> Option<Self> {
        let g = nav.gravity_m_s2?;
        Some(Gravity {
            g,
            radius_m: nav.schuler.then_some(EARTH_RADIUS_M),
        })
    }

    /// Gravity (not specific force) at `p` relative to the start.
    pub(crate) fn at(&self, p: &Vec3) -> Vec3 {
        match self.radius_m {
            None => [0.0, 0.0, -self.g],
            Some(r) => {
                let q = [p[0], p[1], r + p[2]];
                let d2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2];
                let f = -self.g * r * r / (d2 * d2.sqrt());
                q.map(|x| f * x)
            }
        }
    }

    /// `L(p)`: the rotation that turns ẑ into the local vertical at `p` (about ẑ × u).
    fn level(&self, p: &Vec3) -> Mat3 {
        let Some(r) = self.radius_m else {
            return IDENTITY;
        };
        let q = [p[0], p[1], r + p[2]];
        let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]).sqrt();
        let u = q.map(|x| x / n);
        // ẑ × u = (−u_y, u_x, 0); angle atan2(|ẑ × u|, u_z).
        let s = (u[0] * u[0] + u[1] * u[1]).sqrt();
        if s == 0.0 {
            return IDENTITY;
        }
        let angle = s.atan2(u[2]);
        exp_so3(&[-u[1] / s * angle, u[0] / s * angle, 0.0])
    }
}

/// One state: attitude, velocity and position (relative to the start).
#[derive(Clone, Copy, Debug)]
pub(crate) struct State {
    pub(crate) attitude: Mat3,
    pub(crate) velocity: Vec3,
    pub(crate) position: Vec3,
    /// Acceleration at the last step (specific force resolved plus gravity).
    accel: Vec3,
}

impl State {
    /// At rest at the start with `attitude`, the specific force `f_body` measured there.
    pub(crate) fn start(attitude: Mat3, f_body: &Vec3, gravity: &Gravity) -> Self {
        let fw = mat_vec(&attitude, f_body);
        let gw = gravity.at(&[0.0; 3]);
        State {
            attitude,
            velocity: [0.0; 3],
            position: [0.0; 3],
            accel: std::array::from_fn(|c| fw[c] + gw[c]),
        }
    }

    /// One step of `h`: the body rates `w0` (before) and `w1` (after), the specific force
    /// `f1` in the body frame after the step.
    pub(crate) fn step(&mut self, h: f64, w0: &Vec3, w1: &Vec3, f1: &Vec3, gravity: &Gravity) {
        let phi: Vec3 = std::array::from_fn(|c| 0.5 * h * (w0[c] + w1[c]));
        self.attitude = mat_mul(&self.attitude, &exp_so3(&phi));
        let fw = mat_vec(&self.attitude, f1);
        let (v0, a0) = (self.velocity, self.accel);
        // Gravity at the position predicted from the last acceleration.
        let pred: Vec3 =
            std::array::from_fn(|c| self.position[c] + h * v0[c] + 0.5 * h * h * a0[c]);
        let gw = gravity.at(&pred);
        let a1: Vec3 = std::array::from_fn(|c| fw[c] + gw[c]);
        for c in 0..3 {
            self.velocity[c] = v0[c] + 0.5 * h * (a0[c] + a1[c]);
            self.position[c] += 0.5 * h * (v0[c] + self.velocity[c]);
        }
        self.accel = a1;
    }

    /// One step of the true body: rates `w0`, `w1` and the kinematic acceleration `a1` of its
    /// centre in body axes after the step (its world acceleration `R_t·a1`, gravity or not).
    pub(crate) fn step_kinematic(&mut self, h: f64, w0: &Vec3, w1: &Vec3, a1: &Vec3) {
        let phi: Vec3 = std::array::from_fn(|c| 0.5 * h * (w0[c] + w1[c]));
        self.attitude = mat_mul(&self.attitude, &exp_so3(&phi));
        let aw = mat_vec(&self.attitude, a1);
        let (v0, a0) = (self.velocity, self.accel);
        for c in 0..3 {
            self.velocity[c] = v0[c] + 0.5 * h * (a0[c] + aw[c]);
            self.position[c] += 0.5 * h * (v0[c] + self.velocity[c]);
        }
        self.accel = aw;
    }

    /// The velocity and position errors of `self` (the navigator) against `truth`: the
    /// horizontal components in the start's frame, the vertical ones as the altitude's (the
    /// distance from the Earth's centre, and its rate) with a point-mass Earth, so that a
    /// horizontal error does not read as a vertical `−(x² + y²)/2R` of the start's frame.
    pub(crate) fn navigation_error(&self, truth: &State, gravity: &Gravity) -> [Vec3; 2] {
        let mut dv: Vec3 = std::array::from_fn(|c| self.velocity[c] - truth.velocity[c]);
        let mut dp: Vec3 = std::array::from_fn(|c| self.position[c] - truth.position[c]);
        if let Some(r) = gravity.radius_m {
            let radial = |s: &State| {
                let q = [s.position[0], s.position[1], r + s.position[2]];
                let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]).sqrt();
                let rate = (q[0] * s.velocity[0] + q[1] * s.velocity[1] + q[2] * s.velocity[2]) / n;
                // |q| − r without the cancellation of a large radius.
                let h = (q[0] * q[0] + q[1] * q[1] + s.position[2] * (2.0 * r + s.position[2]))
                    / (n + r);
                (h, rate)
            };
            let ((hn, vn), (ht, vt)) = (radial(self), radial(truth));
            dp[2] = hn - ht;
            dv[2] = vn - vt;
        }
        [dv, dp]
    }

    /// The orientation error of `self` (the navigator) against `truth`, in the level frames
    /// (module docs).
    pub(crate) fn orientation_error(&self, truth: &State, gravity: &Gravity) -> Vec3 {
        let e = mat_mul_t(&self.attitude, &truth.attitude);
        let li = gravity.level(&self.position);
        let lt = gravity.level(&truth.position);
        log_so3(&mat_mul(&mat_t_mul(&li, &e), &lt))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flat(g: f64) -> Gravity {
        Gravity { g, radius_m: None }
    }

    #[test]
    fn exp_and_log_are_inverse_and_exact() {
        for phi in [
            [1e-9, -2e-9, 3e-9],
            [3e-3, 1e-3, -2e-3],
            [0.4, -0.2, 0.1],
            [1.0, 2.0, -0.5],
            [0.0, 0.0, 3.1],
        ] {
            let r = exp_so3(&phi);
            // Orthonormal to rounding.
            let rtr = mat_t_mul(&r, &r);
            for i in 0..3 {
                for j in 0..3 {
                    assert!((rtr[i][j] - IDENTITY[i][j]).abs() < 1e-15);
                }
            }
            let back = log_so3(&r);
            let n = phi.iter().map(|x| x * x).sum::<f64>().sqrt();
            for c in 0..3 {
                assert!(
                    (back[c] - phi[c]).abs() <= 1e-13 * n.max(1e-300) + 1e-24,
                    "{phi:?}"
                );
            }
        }
        // The series and the closed form meet at |φ| = 1e-2.
        let a = exp_so3(&[0.00999999, 0.0, 0.0]);
        let b = exp_so3(&[0.01000001, 0.0, 0.0]);
        assert!((a[1][2] - b[1][2]).abs() < 3e-8 && (a[1][1] - b[1][1]).abs() < 1e-9);
    }

    /// A large initial tilt θ₀ about x, no noise, flat Earth: the navigator resolves the
    /// specific force g·ẑ into g(0, −sin θ₀, cos θ₀), so `δy = −g sin θ₀ t²/2` and
    /// `δz = −g(1 − cos θ₀)t²/2` — the vertical's second-order term, exact here — and the
    /// orientation error stays θ₀. The trapezoid is exact for a constant acceleration.
    #[test]
    fn a_large_tilt_gives_the_closed_form() {
        let g = 9.80665;
        let grav = flat(g);
        let th = 0.3;
        let f = [0.0, 0.0, g];
        let mut s = State::start(exp_so3(&[th, 0.0, 0.0]), &f, &grav);
        let truth = State::start(IDENTITY, &f, &grav);
        let h = 0.01;
        let n = 1000;
        for _ in 0..n {
            s.step(h, &[0.0; 3], &[0.0; 3], &f, &grav);
        }
        let t = h * n as f64;
        let want_y = -0.5 * g * th.sin() * t * t;
        let want_z = -0.5 * g * (1.0 - th.cos()) * t * t;
        assert!(
            (s.position[1] / want_y - 1.0).abs() < 1e-12,
            "{}",
            s.position[1]
        );
        assert!(
            (s.position[2] / want_z - 1.0).abs() < 1e-10,
            "{}",
            s.position[2]
        );
        assert!(s.position[0].abs() < 1e-15);
        let e = s.orientation_error(&truth, &grav);
        assert!((e[0] - th).abs() < 1e-14 && e[1].abs() < 1e-15 && e[2].abs() < 1e-15);
    }

    /// The point-mass gravity at the indicated position gives the Schuler loop and the
    /// vertical instability without their being put in: a small initial tilt θ₀ about y gives
    /// `δx = gθ₀(1 − cos ω_s t)/ω_s²` and the level-frame tilt `θ₀ cos ω_s t` (ω_s² = g/R);
    /// an initial height error z₀ grows as `z₀ cosh(√(2g/R)·t)`. Against the linear closed
    /// forms to O(θ₀) relative (θ₀ = 1e-6) and the step's O((ω_s h)²).
    #[test]
    fn schuler_and_vertical_channels_come_out_of_the_gravity_model() {
        let g = 9.80665;
        let grav = Gravity {
            g,
            radius_m: Some(EARTH_RADIUS_M),
        };
        let f = [0.0, 0.0, g];
        let th = 1e-6;
        let mut s = State::start(exp_so3(&[0.0, th, 0.0]), &f, &grav);
        let truth = State::start(IDENTITY, &f, &grav);
        let ws = (g / EARTH_RADIUS_M).sqrt();
        let h = 1.0;
        let mut t = 0.0;
        for k in 1..=4000 {
            s.step(h, &[0.0; 3], &[0.0; 3], &f, &grav);
            t += h;
            if k % 500 == 0 {
                let want = g * th * (1.0 - (ws * t).cos()) / (ws * ws);
                assert!(
                    (s.position[0] - want).abs() < 1e-4 * (g * th / (ws * ws)),
                    "t {t}"
                );
                let e = s.orientation_error(&truth, &grav);
                assert!(
                    (e[1] - th * (ws * t).cos()).abs() < 1e-4 * th,
                    "t {t}: {}",
                    e[1]
                );
            }
        }
        // The vertical: start 1 m high (the truth at the start).
        let mut s = State::start(IDENTITY, &f, &grav);
        s.position[2] = 1.0;
        s.accel = {
            let gw = grav.at(&s.position);
            [gw[0], gw[1], gw[2] + g]
        };
        let kappa = (2.0 * g / EARTH_RADIUS_M).sqrt();
        for _ in 0..2000 {
            s.step(h, &[0.0; 3], &[0.0; 3], &f, &grav);
        }
        let want = (kappa * 2000.0).cosh();
        assert!(
            (s.position[2] / want - 1.0).abs() < 1e-5,
            "{}",
            s.position[2]
        );
    }
}
