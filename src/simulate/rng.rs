//! Seeded random streams: xoshiro256++ (Blackman & Vigna 2018) with ziggurat Gaussian deviates,
//! one stream per realization.
//!
//! Realization `k` of a run seeded `seed` draws from `Stream::new(seed, k)`, whose state is
//! four outputs of SplitMix64 started at a hash of `(seed, k)`. Streams therefore do not depend
//! on thread count or execution order, and results reproduce bit for bit.

/// SplitMix64 step (Steele, Lea & Flood 2014), used to seed and to hash.
fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A xoshiro256++ stream with Gaussian deviates.
#[derive(Clone)]
pub struct Stream {
    s: [u64; 4],
    zig: &'static Ziggurat,
}

impl Stream {
    /// The stream of realization `k` for `seed`.
    pub fn new(seed: u64, k: u64) -> Self {
        let mut h = seed ^ 0x6A09_E667_F3BC_C908;
        let a = splitmix64(&mut h);
        let mut st = a ^ k.wrapping_mul(0xD1B5_4A32_D192_ED03);
        let s = [
            splitmix64(&mut st),
            splitmix64(&mut st),
            splitmix64(&mut st),
            splitmix64(&mut st),
        ];
        Stream { s, zig: ziggurat() }
    }

    /// Next 64 random bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[0].wrapping_add(s[3]).rotate_left(23).wrapping_add(s[0]);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Uniform in the open interval (0, 1), 53 random bits.
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
    }

    /// Standard normal deviate: the ziggurat method of Marsaglia & Tsang (2000) with 128
    /// layers, in Doornik's (2005) formulation — layer index and uniform from one 64-bit draw.
    #[inline(always)]
    pub fn normal(&mut self) -> f64 {
        let bits = self.next_u64();
        let i = (bits & 0x7F) as usize;
        let u = 2.0 * (((bits >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)) - 1.0;
        let z = self.zig;
        if u.abs() < z.r[i] {
            return u * z.x[i];
        }
        self.normal_slow(i, u)
    }

    /// Two standard normal deviates from one 64-bit draw: each half gives a layer index
    /// (7 bits) and a 25-bit uniform (resolution 6e-8, ample for noise). The rare cases redraw
    /// with full precision.
    #[inline(always)]
    pub fn normal_pair(&mut self) -> (f64, f64) {
        let bits = self.next_u64();
        let a = self.normal_from_u32(bits as u32);
        let b = self.normal_from_u32((bits >> 32) as u32);
        (a, b)
    }

    #[inline(always)]
    fn normal_from_u32(&mut self, b: u32) -> f64 {
        let i = (b & 0x7F) as usize;
        let u = 2.0 * (((b >> 7) as f64 + 0.5) * (1.0 / (1u32 << 25) as f64)) - 1.0;
        let z = self.zig;
        if u.abs() < z.r[i] {
            return u * z.x[i];
        }
        self.normal_slow(i, u)
    }

    /// The ziggurat's rare cases: the base strip's tail and the wedges.
    #[cold]
    #[inline(never)]
    fn normal_slow(&mut self, mut i: usize, mut u: f64) -> f64 {
        let z = self.zig;
        loop {
            if u.abs() < z.r[i] {
                return u * z.x[i];
            }
            if i == 0 {
                // Tail beyond R (Marsaglia 1964).
                loop {
                    let x = self.uniform().ln() / ZIG_R;
                    let y = self.uniform().ln();
                    if -2.0 * y >= x * x {
                        return if u < 0.0 { x - ZIG_R } else { ZIG_R - x };
                    }
                }
            }
            let x = u * z.x[i];
            let f0 = (-0.5 * (z.x[i] * z.x[i] - x * x)).exp();
            let f1 = (-0.5 * (z.x[i + 1] * z.x[i + 1] - x * x)).exp();
            if f1 + self.uniform() * (f0 - f1) < 1.0 {
                return x;
            }
            let bits = self.next_u64();
            i = (bits & 0x7F) as usize;
            u = 2.0 * (((bits >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)) - 1.0;
        }
    }
}

const ZIG_C: usize = 128;
const ZIG_R: f64 = 3.442_619_855_899;
const ZIG_V: f64 = 9.912_563_035_262_17e-3;

pub(crate) struct Ziggurat {
    x: [f64; ZIG_C + 1],
    r: [f64; ZIG_C],
}

fn ziggurat() -> &'static Ziggurat {
    static TABLE: std::sync::OnceLock<Ziggurat> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        let mut x = [0.0; ZIG_C + 1];
        let mut f = (-0.5 * ZIG_R * ZIG_R).exp();
        x[0] = ZIG_V / f;
        x[1] = ZIG_R;
        for i in 2..ZIG_C {
            x[i] = (-2.0 * (ZIG_V / x[i - 1] + f).ln()).sqrt();
            f = (-0.5 * x[i] * x[i]).exp();
        }
        x[ZIG_C] = 0.0;
        let r = std::array::from_fn(|i| x[i + 1] / x[i]);
        Ziggurat { x, r }
    })
}

impl std::fmt::Debug for Stream {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Stream({:x?})", self.s)
    }
}
