//! Ken Perlin's *Improved Noise* (SIGGRAPH 2002), defined once.
//!
//! In `f64` the Improved Noise functions give the bits of Perlin's 2002 reference code (the
//! expanded-table `noise_expanded` up to the sign of a zero; classic noise follows the 1985
//! algorithm with the documented gradient table of `docs/SPEC.md` §7, for which there are no
//! reference bits); in `f32` they give the GPU profile of `docs/SPEC.md`, the same operations
//! in the same order with no fused multiply-add, which is what the shipped shaders compute.
//! The tables live in [`tables`]; the scalar functions are one lattice walk interpolating
//! different quantities, and the batch path shares its hashing and interpolation
//! (ARCHITECTURE.md, "One lattice walk").
//!
//! ```
//! assert_eq!(inoise::noise3(3.14, 42.0, 7.0), 0.13691995878400012);
//! assert_eq!(inoise::noise3(0.5, 0.5, 0.5), -0.25);
//! let v = inoise::noise3_f32(3.14, 42.0, 7.0);
//! assert!((v as f64 - 0.136919958784).abs() < 1e-6);
//! ```
//!
//! Besides `f32` and `f64`, the generic functions of [`Noise`] run on two models of devices
//! that compute the f32 profile differently and are still conformant to their APIs
//! (`docs/SPEC.md` §13, module [`profile`]): [`Ftz32`], a device that flushes subnormals
//! to zero, and [`Contracted32`] (with `std`), a compiler that fuses every multiply-add
//! the source allows. Points go in as `Ftz32::from(x)` and results come out as
//! `f32::from(r)`:
//!
//! ```
//! use inoise::{Contracted32, Ftz32, Noise};
//! let p = [-236.69675f32, -128.27658, -1e-45];
//! let flushed: f32 = Noise::PERLIN.noise(p.map(Ftz32::from)).into();
//! assert_eq!(flushed.to_bits(), 0xbe79c9ba); // SwiftShader's value
//! assert_eq!(Noise::PERLIN.noise(p).to_bits(), 0xbe79c9b8); // the exact f32 profile
//! let fused: [Contracted32; 4] = Noise::PERLIN.noise_grad(p.map(Contracted32::from));
//! assert!((f32::from(fused[0]) - flushed).abs() < 1e-5);
//! ```
#![cfg_attr(not(feature = "std"), no_std)]

pub mod batch;
#[cfg(feature = "std")]
pub mod corpus;
mod fast;
pub mod figures;
mod fractal;
pub mod grid;
mod lattice;
mod noise;
#[cfg(feature = "noise")]
pub mod noise_rs;
mod perm;
pub mod prng;
pub mod profile;
mod real;
pub mod tables;

pub use batch::{BatchError, noise2_batch_f32, noise3_batch_f32, noise3_batch_soa_f32};
pub use fractal::{Fractal, FractalNoise, NOISE_BOUND, Shape, TileError};
pub use grid::{GridError, fill_grid_2d, fill_grid_3d};
#[cfg(feature = "rayon")]
pub use grid::{fill_grid_2d_par, fill_grid_3d_par};
pub use noise::{Basis, Fade, Noise, PeriodError, grad};
pub use perm::{GPU_WORDS, NotAPermutation, Perm};
#[cfg(feature = "std")]
pub use profile::Contracted32;
pub use profile::Ftz32;
pub use real::Real;

/// Improved Noise at `(x, y, z)` with Perlin's table, in f64: the reference.
pub fn noise3(x: f64, y: f64, z: f64) -> f64 {
    Noise::PERLIN.noise([x, y, z])
}

/// Improved Noise at `(x, y, z)` with Perlin's table, in f32: the GPU profile.
pub fn noise3_f32(x: f32, y: f32, z: f32) -> f32 {
    Noise::PERLIN.noise([x, y, z])
}

/// 2-D Improved Noise at `(x, y)` with Perlin's table, in f64: [`noise3`] at `z = 0`, bit
/// for bit up to the sign of a zero (`docs/SPEC.md` §14).
pub fn noise2(x: f64, y: f64) -> f64 {
    Noise::PERLIN.noise2([x, y])
}

/// 2-D Improved Noise at `(x, y)` with Perlin's table, in f32: [`noise3_f32`] at `z = 0`.
pub fn noise2_f32(x: f32, y: f32) -> f32 {
    Noise::PERLIN.noise2([x, y])
}

/// 2-D Improved Noise and its gradient, `[value, d/dx, d/dy]`, in f64.
pub fn noise2_grad(x: f64, y: f64) -> [f64; 3] {
    Noise::PERLIN.noise2_grad([x, y])
}

/// 2-D Improved Noise and its gradient, `[value, d/dx, d/dy]`, in f32.
pub fn noise2_grad_f32(x: f32, y: f32) -> [f32; 3] {
    Noise::PERLIN.noise2_grad([x, y])
}

/// Improved Noise through the expanded gradient table `GP` (paper §4), in f64: the reference.
pub fn noise3_expanded(x: f64, y: f64, z: f64) -> f64 {
    Noise::PERLIN.noise_expanded([x, y, z])
}

/// Improved Noise through the expanded gradient table `GP` (paper §4), in f32: the GPU profile.
pub fn noise3_expanded_f32(x: f32, y: f32, z: f32) -> f32 {
    Noise::PERLIN.noise_expanded([x, y, z])
}

/// Improved Noise at the point `cell + frac`: full precision at any world position, in f64: the reference.
pub fn noise3_cell(cell: [i32; 3], frac: [f64; 3]) -> f64 {
    Noise::PERLIN.noise_cell(cell, frac)
}

/// Improved Noise at the point `cell + frac`: full precision at any world position, in f32: the GPU profile.
pub fn noise3_cell_f32(cell: [i32; 3], frac: [f32; 3]) -> f32 {
    Noise::PERLIN.noise_cell(cell, frac)
}

/// Improved Noise and its analytic gradient, `[value, d/dx, d/dy, d/dz]`, in f64: the reference.
pub fn noise3_grad(x: f64, y: f64, z: f64) -> [f64; 4] {
    Noise::PERLIN.noise_grad([x, y, z])
}

/// Improved Noise and its analytic gradient, `[value, d/dx, d/dy, d/dz]`, in f32: the GPU profile.
pub fn noise3_grad_f32(x: f32, y: f32, z: f32) -> [f32; 4] {
    Noise::PERLIN.noise_grad([x, y, z])
}

/// Classic (1985) noise at `(x, y, z)`, in f64: the reference.
pub fn classic3(x: f64, y: f64, z: f64) -> f64 {
    Noise::PERLIN.classic([x, y, z])
}

/// Classic (1985) noise at `(x, y, z)`, in f32: the GPU profile.
pub fn classic3_f32(x: f32, y: f32, z: f32) -> f32 {
    Noise::PERLIN.classic([x, y, z])
}

/// Classic noise and its analytic gradient, `[value, d/dx, d/dy, d/dz]`, in f64: the reference.
pub fn classic3_grad(x: f64, y: f64, z: f64) -> [f64; 4] {
    Noise::PERLIN.classic_grad([x, y, z])
}

/// Classic noise and its analytic gradient, `[value, d/dx, d/dy, d/dz]`, in f32: the GPU profile.
pub fn classic3_grad_f32(x: f32, y: f32, z: f32) -> [f32; 4] {
    Noise::PERLIN.classic_grad([x, y, z])
}
