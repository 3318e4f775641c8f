//! Ken Perlin's *Improved Noise* (SIGGRAPH 2002), defined once.
//!
//! In `f64` every function here gives the bits of Perlin's reference code; in `f32` it
//! gives the GPU profile of `docs/SPEC.md`, the same operations in the same order with
//! no fused multiply-add, which is what the shipped shaders compute. The tables live in
//! [`tables`]; everything else is one lattice walk interpolating different quantities.
//!
//! ```
//! assert_eq!(inoise::noise3(3.14, 42.0, 7.0), 0.13691995878400012);
//! assert_eq!(inoise::noise3(0.5, 0.5, 0.5), -0.25);
//! let v: f32 = inoise::noise3(3.14, 42.0, 7.0);
//! assert!((v as f64 - 0.136919958784).abs() < 1e-6);
//! ```
#![cfg_attr(not(feature = "std"), no_std)]
#![warn(missing_docs)]

mod fractal;
mod lattice;
mod noise;
mod perm;
pub mod prng;
mod real;
pub mod tables;

pub use fractal::Fractal;
pub use noise::{Basis, Fade, Noise, PeriodError, grad};
pub use perm::{GPU_WORDS, NotAPermutation, Perm};
pub use real::Real;

/// Improved Noise at `(x, y, z)` with Perlin's table: in f64 the reference's bits.
pub fn noise3<T: Real>(x: T, y: T, z: T) -> T {
    Noise::PERLIN.noise([x, y, z])
}

/// Improved Noise through the expanded gradient table `GP` (paper §4).
pub fn noise3_gp<T: Real>(x: T, y: T, z: T) -> T {
    Noise::PERLIN.noise_gp([x, y, z])
}

/// Improved Noise at `cell + frac`: full precision at any world position.
pub fn noise3_cell<T: Real>(cell: [i32; 3], frac: [T; 3]) -> T {
    Noise::PERLIN.noise_cell(cell, frac)
}

/// Improved Noise and its analytic gradient, `[value, d/dx, d/dy, d/dz]`.
pub fn noise3_grad<T: Real>(x: T, y: T, z: T) -> [T; 4] {
    Noise::PERLIN.noise_grad([x, y, z])
}

/// Classic (1985) noise at `(x, y, z)`.
pub fn classic3<T: Real>(x: T, y: T, z: T) -> T {
    Noise::PERLIN.classic([x, y, z])
}

/// Classic noise and its analytic gradient, `[value, d/dx, d/dy, d/dz]`.
pub fn classic3_grad<T: Real>(x: T, y: T, z: T) -> [T; 4] {
    Noise::PERLIN.classic_grad([x, y, z])
}
