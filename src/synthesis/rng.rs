//! Seeded random streams: xoshiro256++ (Blackman & Vigna 2018; `rand_xoshiro`) with
//! ziggurat Gaussian deviates (`rand_distr::StandardNormal`), one stream per realization.
//!
//! Realization `k` of a run seeded `seed` draws from `Stream::new(seed, k)`, whose state is
//! four outputs of SplitMix64 started at a hash of `(seed, k)`. Streams therefore do not depend
//! on thread count or execution order, and results reproduce bit for bit.
//!
//! The project's hand-written generator was replaced by these crates: measured on 2e7 normals
//! here, `rand_distr`'s 53-bit ziggurat took 90–104 ms against 124–159 ms for the hand-written
//! one-per-draw ziggurat and 91–113 ms for its two-per-draw variant with 25-bit uniforms —
//! no faster, and coarser.

use rand_distr::Distribution;
use rand_xoshiro::rand_core::{RngCore, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// SplitMix64 step (Steele, Lea & Flood 2014), used to seed and to hash.
fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A xoshiro256++ stream with Gaussian deviates.
#[derive(Clone, Debug)]
pub struct Stream {
    rng: Xoshiro256PlusPlus,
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
        Self::from_state(s)
    }

    /// The generator with state words `s` (xoshiro256++'s `s[0..4]`).
    fn from_state(s: [u64; 4]) -> Self {
        let mut bytes = [0u8; 32];
        for (chunk, w) in bytes.chunks_exact_mut(8).zip(s) {
            chunk.copy_from_slice(&w.to_le_bytes());
        }
        Stream {
            rng: Xoshiro256PlusPlus::from_seed(bytes),
        }
    }

    /// Next 64 random bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        self.rng.next_u64()
    }

    /// Uniform in the open interval (0, 1), 53 random bits.
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
    }

    /// Standard normal deviate.
    #[inline(always)]
    pub fn normal(&mut self) -> f64 {
        rand_distr::StandardNormal.sample(&mut self.rng)
    }

    /// Two independent standard normal deviates.
    #[inline(always)]
    pub fn normal_pair(&mut self) -> (f64, f64) {
        (self.normal(), self.normal())
    }
}

#[cfg(test)]
mod known_answers {
    use super::*;

    /// xoshiro256++ seeded with the state (0, 0, 0, 1) (our word order into `rand_xoshiro`'s
    /// little-endian seed) gives the reference implementation's first
    /// outputs (Blackman & Vigna's `xoshiro256plusplus.c`, as tabulated in the test data of
    /// the xoshiro-fortran port, DSCF-1224/xoshiro-fortran `test/README.md`, "without jump").
    #[test]
    fn xoshiro256plusplus_matches_the_reference_outputs() {
        let mut st = Stream::from_state([0, 0, 0, 1]);
        let expected: [u64; 10] = [
            0x0000_0000_0080_0000,
            0x0000_0000_0080_0011,
            0x0002_2000_0080_0011,
            0x0002_2000_4400_0020,
            0x0002_2000_4480_08A1,
            0x0110_2100_8022_08A0,
            0x0114_0022_8420_0880,
            0x0402_8966_44A6_4095,
            0x8A14_A0A2_44AC_C891,
            0x8C88_BA46_80B2_0495,
        ];
        for (i, &e) in expected.iter().enumerate() {
            assert_eq!(st.next_u64(), e, "output {}", i + 1);
        }
    }

    /// SplitMix64 from 0 gives the reference outputs of Vigna's `splitmix64.c` (the values
    /// every port checks: 0xE220A8397B1DCDAF, 0x6E789E6AA1B965F4, 0x06C45D188009454F).
    #[test]
    fn splitmix64_matches_the_reference_outputs() {
        let mut s = 0u64;
        for e in [
            0xE220_A839_7B1D_CDAF,
            0x6E78_9E6A_A1B9_65F4,
            0x06C4_5D18_8009_454F,
        ] {
            assert_eq!(splitmix64(&mut s), e);
        }
    }
}
