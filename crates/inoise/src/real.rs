//! The two float types the definition is written for. Every operation the noise
//! functions use is an IEEE-754 `+ - * /` (correctly rounded, never fused) or an exact
//! operation (floor, negation, comparison), so f64 gives the reference's bits and f32
//! gives the GPU profile's bits.

use core::fmt::{Debug, Display};
use core::ops::{Add, Mul, Neg, Sub};

/// An IEEE-754 binary float: `f32` (the GPU profile) or `f64` (the reference), or one
/// of the f32 device models of [`crate::profile`] ([`crate::Ftz32`], a device that flushes
/// subnormals; [`crate::Contracted32`], one that fuses multiply-adds).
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

pub(crate) mod sealed {
    /// Keeps [`super::Real`] to the crate's own types; also carries crate-internal
    /// operations.
    ///
    /// The four multiply-add forms mark, in the generic source, every place where a
    /// product feeds an add or a subtract, i.e. every place a compiler that contracts
    /// (GLSL without `precise`, WGSL, ...) may fuse. Each is written as exactly the
    /// expression it replaces, so for f32, f64 and `Ftz32` they compile to that
    /// expression (two roundings); only `Contracted32` fuses them (one rounding).
    pub trait Sealed: Sized + crate::fast::FastPaths {
        /// `-self` if `neg`, else `self`: the negation's sign-bit flip done by an xor
        /// (the same bits as `-self`, NaNs included), so it compiles without a branch.
        fn neg_if(self, neg: bool) -> Self;
        /// `a * b + c`.
        fn mul_add(a: Self, b: Self, c: Self) -> Self;
        /// `a * b - c`.
        fn mul_sub(a: Self, b: Self, c: Self) -> Self;
        /// `c + a * b`.
        fn add_mul(c: Self, a: Self, b: Self) -> Self;
        /// `c - a * b`.
        fn sub_mul(c: Self, a: Self, b: Self) -> Self;
        /// `floor(self)` (exactly [`super::Real::floor`], sign of zero included) and the
        /// same integer as an `i32`, for `|self| < 2^31`; `None` otherwise (NaN,
        /// infinities, huge values) and for the device models (which take the generic
        /// path).
        #[inline(always)]
        fn floor_i32(self) -> Option<(Self, i32)> {
            None
        }
    }

    /// `floor_i32` for f32 and f64: one truncation gives the floor as an integer, and
    /// the float floor is that integer converted back (exact below 2^31), or the value
    /// itself for the zeros and for values too large to have a fraction.
    macro_rules! floor_i32 {
        ($t:ty, $integers_from:expr) => {
            #[inline(always)]
            fn floor_i32(self) -> Option<(Self, i32)> {
                let a = self.abs();
                if a < $integers_from {
                    // SAFETY: |self| < 2^31 (checked), so the truncation fits an i32.
                    let t = unsafe { self.to_int_unchecked::<i32>() };
                    // Truncation rounds negative non-integers up: step down one.
                    let fi = t - ((t as $t) > self) as i32;
                    Some((if self != 0.0 { fi as $t } else { self }, fi))
                } else if a < 2_147_483_648.0 {
                    // An integer already (every value this large is): its own floor.
                    // SAFETY: |self| < 2^31 (checked), so it fits an i32.
                    Some((self, unsafe { self.to_int_unchecked::<i32>() }))
                } else {
                    None
                }
            }
        };
    }

    /// The four multiply-add forms as the plain expressions (never fused).
    macro_rules! unfused {
        () => {
            #[inline(always)]
            fn mul_add(a: Self, b: Self, c: Self) -> Self {
                a * b + c
            }
            #[inline(always)]
            fn mul_sub(a: Self, b: Self, c: Self) -> Self {
                a * b - c
            }
            #[inline(always)]
            fn add_mul(c: Self, a: Self, b: Self) -> Self {
                c + a * b
            }
            #[inline(always)]
            fn sub_mul(c: Self, a: Self, b: Self) -> Self {
                c - a * b
            }
        };
    }
    pub(crate) use unfused;

    impl Sealed for f32 {
        #[inline(always)]
        fn neg_if(self, neg: bool) -> Self {
            f32::from_bits(self.to_bits() ^ ((neg as u32) << 31))
        }
        unfused!();
        floor_i32!(f32, 8_388_608.0);
    }
    impl Sealed for f64 {
        #[inline(always)]
        fn neg_if(self, neg: bool) -> Self {
            f64::from_bits(self.to_bits() ^ ((neg as u64) << 63))
        }
        unfused!();
        floor_i32!(f64, 2_147_483_648.0);
    }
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
    #[inline]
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
    #[inline]
    fn floor(self) -> Self {
        // The same exact floor as `floor_f64(self as f64) as f32`, in f32: every f32
        // with |x| >= 2^23 is an integer, and NaN, infinities and both zeros are their
        // own floor; below that the truncation fits an i32.
        if self.abs() < 8_388_608.0 && self != 0.0 {
            let t = self as i32 as f32;
            // `t - 0.0 == t` (t is an integer, never -0): a select, not a branch.
            t - if t > self { 1.0 } else { 0.0 }
        } else {
            self
        }
    }
    fn abs(self) -> Self {
        f32::abs(self)
    }
    fn classic_grad(i: usize) -> [Self; 3] {
        crate::tables::CLASSIC_GRAD_F32[i]
    }
}

/// `floor(x)` without `std`: exact for every input; `floor(-0.0) = -0.0` as in IEEE.
#[inline]
pub(crate) fn floor_f64(x: f64) -> f64 {
    // NaN, infinities, |x| >= 2^52 (already integers) and both zeros are their own floor.
    if x.is_nan() || x.abs() >= 4_503_599_627_370_496.0 || x == 0.0 {
        return x;
    }
    let t = x as i64 as f64;
    // `t - 0.0 == t` (t is an integer, never -0): a select, not a branch.
    t - if t > x { 1.0 } else { 0.0 }
}

/// `floor(x) mod n` in `0..n`, exact for every finite `x` (the mathematical integer
/// `floor(x)`, not a saturated cast); `0` for NaN and infinities.
#[inline]
pub(crate) fn floor_mod(x: f64, n: u32) -> u32 {
    floor_mod_of_integer(floor_f64(x), n)
}

/// [`floor_mod`] of a value that is already its own floor (an integer, NaN or an
/// infinity), so `floor_mod(x, n) == floor_mod_of_integer(floor_f64(x), n)`.
#[inline]
pub(crate) fn floor_mod_of_integer(f: f64, n: u32) -> u32 {
    // Fast path: an exact i32, wrapped by a mask for a power of two (period 256), without
    // a division (the same mathematical `floor(x) mod n`).
    if f.abs() < 2_147_483_648.0 {
        let i = f as i32;
        return if n.is_power_of_two() { i as u32 & (n - 1) } else { i.rem_euclid(n as i32) as u32 };
    }
    floor_mod_wide(f, n)
}

#[cold]
fn floor_mod_wide(f: f64, n: u32) -> u32 {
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
