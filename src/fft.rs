//! One process-wide cache of real FFT plans (f64), shared by every engine stage.
//!
//! Planning a length-2^20 transform costs about twice as long as running it (measured: 19 ms
//! against 9 ms here), so plans are kept across calls: a second prediction on the same record
//! reuses them. Plans up to [`CACHED_PLAN_MAX`] points are cached, at most [`CACHED_POINTS_MAX`]
//! points in all (their twiddle tables are ~16 bytes a point, so the cache stays below ~70 MB);
//! the cache starts afresh beyond that, and larger plans are made for the call and dropped.

use std::sync::{Arc, Mutex, OnceLock};

use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};

/// Largest total length of the cached plans.
pub const CACHED_POINTS_MAX: usize = 1 << 22;

/// Largest plan kept in the cache.
pub const CACHED_PLAN_MAX: usize = 1 << 21;

struct Cache {
    planner: RealFftPlanner<f64>,
    lengths: Vec<usize>,
}

fn cache() -> &'static Mutex<Cache> {
    static CACHE: OnceLock<Mutex<Cache>> = OnceLock::new();
    CACHE.get_or_init(|| {
        Mutex::new(Cache {
            planner: RealFftPlanner::new(),
            lengths: Vec::new(),
        })
    })
}

fn with_planner<T>(n: usize, f: impl FnOnce(&mut RealFftPlanner<f64>) -> T) -> T {
    if n > CACHED_PLAN_MAX {
        return f(&mut RealFftPlanner::new());
    }
    // A panic while planning cannot leave the planner inconsistent: recover from poisoning.
    let mut c = cache().lock().unwrap_or_else(|e| e.into_inner());
    if !c.lengths.contains(&n) {
        if c.lengths.iter().sum::<usize>() + n > CACHED_POINTS_MAX {
            c.planner = RealFftPlanner::new();
            c.lengths.clear();
        }
        c.lengths.push(n);
    }
    f(&mut c.planner)
}

/// Forward real-to-complex plan of length `n`.
pub(crate) fn forward(n: usize) -> Arc<dyn RealToComplex<f64>> {
    with_planner(n, |p| p.plan_fft_forward(n))
}

/// Inverse complex-to-real plan of length `n`.
pub(crate) fn inverse(n: usize) -> Arc<dyn ComplexToReal<f64>> {
    with_planner(n, |p| p.plan_fft_inverse(n))
}
