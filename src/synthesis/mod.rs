//! Noise synthesis, below everything that draws random numbers: seeded, splittable random
//! streams ([`rng`]) and Gaussian noise with a model's spectrum ([`noise`]). The simulator
//! draws its sensors' noise here, and the IEEE 952 fit its bootstrap series.

pub mod noise;
pub mod rng;
