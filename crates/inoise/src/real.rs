//! The two float types the definition is written for. Every operation the noise
//! functions use is an IEEE-754 `+ - * /` (correctly rounded, never fused) or an exact
//! operation (floor, negation, comparison), so f64 gives the reference's bits and f32
//! gives the GPU profile's bits.

use core::fmt::{Debug, Display};
use core::ops::{Add, Mul, Neg, Sub};

/// An IEEE-754 binary float: `f32` (the GPU profile) or `f64` (the reference).
pub trait Real:
    Copy
    + Debug
    + Display
    + Default
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Neg<Output = Self>
    + sealed::Sealed
{
    /// `0.0`.
    const ZERO: Self;
    /// `1.0`.
    const ONE: Self;
    /// `v as Self` (round to nearest).
    fn from_f64(v: f64) -> Self;
    /// Exact widening to f64.
    fn to_f64(self) -> f64;
    /// `floor`, exact, keeping the sign of zero, NaN and infinities as they are.
    fn floor(self) -> Self;
    /// `|self|`.
    fn abs(self) -> Self;
    /// The classic gradient table in this precision.
    fn classic_grad(i: usize) -> [Self; 3];
}

mod sealed {
    pub trait Sealed {}
    impl Sealed for f32 {}
    impl Sealed for f64 {}
}

impl Real for f64 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    fn from_f64(v: f64) -> Self {
        v
    }
    fn to_f64(self) -> f64 {
        self
    }
    fn floor(self) -> Self {
        floor_f64(self)
    }
    fn abs(self) -> Self {
        f64::abs(self)
    }
    fn classic_grad(i: usize) -> [Self; 3] {
        crate::tables::CLASSIC_GRAD[i]
    }
}

impl Real for f32 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    fn from_f64(v: f64) -> Self {
        v as f32
    }
    fn to_f64(self) -> f64 {
        self as f64
    }
    fn floor(self) -> Self {
        // The floor of an f32 is an f32; computing it in f64 is exact.
        floor_f64(self as f64) as f32
    }
    fn abs(self) -> Self {
        f32::abs(self)
    }
    fn classic_grad(i: usize) -> [Self; 3] {
        crate::tables::CLASSIC_GRAD_F32[i]
    }
}

/// `floor(x)` without `std`: exact for every input; `floor(-0.0) = -0.0` as in IEEE.
pub(crate) fn floor_f64(x: f64) -> f64 {
    // NaN, infinities, |x| >= 2^52 (already integers) and both zeros are their own floor.
    if x.is_nan() || x.abs() >= 4_503_599_627_370_496.0 || x == 0.0 {
        return x;
    }
    let t = x as i64 as f64;
    if t > x { t - 1.0 } else { t }
}

/// `floor(x) mod n` in `0..n`, exact for every finite `x` (the mathematical integer
/// `floor(x)`, not a saturated cast); `0` for NaN and infinities.
pub(crate) fn floor_mod(x: f64, n: u32) -> u32 {
    let f = floor_f64(x);
    let n64 = n as u64;
    if f.abs() < 9_223_372_036_854_775_808.0 {
        return (f as i64).rem_euclid(n as i64) as u32;
    }
    if !f.is_finite() {
        return 0;
    }
    // |f| >= 2^63: f = m * 2^e exactly, with e > 0.
    let bits = f.to_bits();
    let e = ((bits >> 52) & 0x7ff) as u32 - 1075;
    let m = (bits & ((1u64 << 52) - 1)) | (1u64 << 52);
    let mut p2 = 1 % n64;
    for _ in 0..e {
        p2 = (p2 * 2) % n64;
    }
    let r = (m % n64) * p2 % n64;
    (if f < 0.0 { (n64 - r) % n64 } else { r }) as u32
}
