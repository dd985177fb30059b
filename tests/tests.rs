//! The one integration-test binary (modules under `tests/suite/`).

// Numerical tests index several arrays in step; explicit indices read best.
#![allow(clippy::needless_range_loop)]

#[path = "suite/util.rs"]
mod util;

#[path = "suite/allan.rs"]
mod allan;
#[cfg(feature = "cli")]
#[path = "suite/cli.rs"]
mod cli;
#[path = "suite/contributions.rs"]
mod contributions;
#[path = "suite/convolution.rs"]
mod convolution;
#[path = "suite/engine.rs"]
mod engine;
#[path = "suite/estimators.rs"]
mod estimators;
#[path = "suite/exports.rs"]
mod exports;
#[path = "suite/fit.rs"]
mod fit;
#[path = "suite/fuzz.rs"]
mod fuzz;
#[path = "suite/geometry.rs"]
mod geometry;
#[cfg(feature = "cli")]
#[path = "suite/hardening.rs"]
mod hardening;
#[path = "suite/lpsd.rs"]
mod lpsd;
#[path = "suite/models.rs"]
mod models;
#[path = "suite/navigation.rs"]
mod navigation;
#[path = "suite/outputs.rs"]
mod outputs;
#[cfg(feature = "charts")]
#[path = "suite/plot.rs"]
mod plot;
#[path = "suite/resonator.rs"]
mod resonator;
#[cfg(feature = "serve")]
#[path = "suite/serve.rs"]
mod serve;
#[path = "suite/simulate.rs"]
mod simulate;
#[path = "suite/sweep.rs"]
mod sweep;
#[path = "suite/tolerance.rs"]
mod tolerance;
#[path = "suite/trade_study.rs"]
mod trade_study;
