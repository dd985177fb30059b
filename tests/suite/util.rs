//! Shared test helpers: tolerances in one place, a seeded generator.

/// Relative difference |a − b| / |b|.
pub fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// Asserts |a − b| ≤ tol·|b| with a message naming what is compared.
#[track_caller]
pub fn assert_rel(what: &str, a: f64, b: f64, tol: f64) {
    assert!(
        rel(a, b) <= tol,
        "{what}: got {a:e}, expected {b:e} (relative error {:e} > {tol:e})",
        rel(a, b)
    );
}

/// SplitMix64: a small, well-mixed, seeded generator for test data.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in (0, 1).
    pub fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// Standard normal (Box–Muller).
    pub fn normal(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

/// The skewed 9-sensor array (the cube plus three skewed sensors): its angular rows carry
/// centripetal terms (feedback coefficient μ = 0.571).
pub fn skew9() -> gfins::SensorArray {
    let mut sensors = gfins::SensorArray::cube(0.25).unwrap().sensors().to_vec();
    for (p, u) in [
        ([0.2, -0.1, 0.25], [1.0, 0.2, -0.4]),
        ([-0.15, 0.3, 0.05], [0.1, -1.0, 0.3]),
        ([0.05, 0.1, -0.3], [0.5, 0.5, 1.0]),
    ] {
        sensors.push(gfins::Sensor {
            position_m: p,
            axis: u,
        });
    }
    gfins::SensorArray::new("skew9", sensors).unwrap()
}
