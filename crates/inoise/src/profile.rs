//! Two models of devices that compute the f32 profile differently and are still what
//! their specifications allow (`docs/SPEC.md` §13): [`Ftz32`], a device that flushes
//! subnormals, and [`Contracted32`], a compiler that fuses every multiply-add the source
//! allows. Both implement [`Real`], so every generic function of [`crate::Noise`] (value,
//! gradient, cell, periodic, expanded table, classic, fractal sums) runs on them through
//! the same lattice walk and gives that device's bits:
//!
//! ```
//! use inoise::{Ftz32, Noise};
//! let p = [1.148e-41f32, 3.0092655e-36, 9.1835e-41];
//! let exact: f32 = Noise::PERLIN.noise(p);
//! let flushed: f32 = Noise::PERLIN.noise(p.map(Ftz32::from)).into();
//! assert_eq!(exact, 1.03315e-40); // subnormal
//! assert_eq!(flushed, 0.0); // what SwiftShader returns
//! ```
//!
//! They are newtypes rather than flags on `f32` so that the f32 path stays exactly the
//! code it was: a plain `f32` never passes through anything here.

use core::fmt;
use core::ops::{Add, Mul, Neg, Sub};

use crate::real::{Real, sealed};

/// `x` with a subnormal replaced by the zero of the same sign.
#[inline(always)]
pub fn flush_f32(x: f32) -> f32 {
    if x.is_subnormal() { f32::from_bits(x.to_bits() & 0x8000_0000) } else { x }
}

/// The f32 profile on a device that flushes subnormals to zero (`docs/SPEC.md` §13): every
/// input is flushed when it enters, and the result of every `+ - *` is flushed, keeping the
/// sign of the zero. A value of this type is never subnormal, so each operation also sees
/// its operands flushed, and `floor`, comparisons and the cell computation see the flushed
/// input (a `-1e-45` coordinate is `-0`, in cell 0, not `-1`).
///
/// Build points with `Ftz32::from(f32)` (or [`Ftz32::new`]); read results with
/// `f32::from(Ftz32)` (or [`Ftz32::get`]).
#[derive(Clone, Copy, Default, PartialEq, PartialOrd)]
#[repr(transparent)]
pub struct Ftz32(f32);

impl Ftz32 {
    /// `x`, flushed if subnormal.
    #[inline(always)]
    pub fn new(x: f32) -> Ftz32 {
        Ftz32(flush_f32(x))
    }

    /// The f32 value (never subnormal).
    #[inline(always)]
    pub fn get(self) -> f32 {
        self.0
    }
}

impl From<f32> for Ftz32 {
    fn from(x: f32) -> Ftz32 {
        Ftz32::new(x)
    }
}

impl From<Ftz32> for f32 {
    fn from(x: Ftz32) -> f32 {
        x.0
    }
}

/// The f32 profile as a compiler that contracts would compute it (`docs/SPEC.md` §13):
/// every multiply whose result feeds an add or a subtract in the source is fused with it
/// into one `fma` (one rounding, `f32::mul_add`); everything else is the exact profile,
/// subnormals preserved. The fused places are listed in SPEC §13.2. Needs the `std`
/// feature (`f32::mul_add` is not in `core`).
///
/// Build points with `Contracted32::from(f32)`; read results with `f32::from`.
#[cfg(feature = "std")]
#[derive(Clone, Copy, Default, PartialEq, PartialOrd)]
#[repr(transparent)]
pub struct Contracted32(f32);

#[cfg(feature = "std")]
impl Contracted32 {
    /// `x` as it is.
    #[inline(always)]
    pub fn new(x: f32) -> Contracted32 {
        Contracted32(x)
    }

    /// The f32 value.
    #[inline(always)]
    pub fn get(self) -> f32 {
        self.0
    }
}

#[cfg(feature = "std")]
impl From<f32> for Contracted32 {
    fn from(x: f32) -> Contracted32 {
        Contracted32(x)
    }
}

#[cfg(feature = "std")]
impl From<Contracted32> for f32 {
    fn from(x: Contracted32) -> f32 {
        x.0
    }
}

/// The arithmetic, formatting and `Real` impls of an f32 newtype whose every result
/// passes through `$wrap` (the flush for `Ftz32`, nothing for `Contracted32`).
macro_rules! f32_newtype {
    ($t:ident, $wrap:expr) => {
        impl Add for $t {
            type Output = $t;
            #[inline(always)]
            fn add(self, o: $t) -> $t {
                $t($wrap(self.0 + o.0))
            }
        }
        impl Sub for $t {
            type Output = $t;
            #[inline(always)]
            fn sub(self, o: $t) -> $t {
                $t($wrap(self.0 - o.0))
            }
        }
        impl Mul for $t {
            type Output = $t;
            #[inline(always)]
            fn mul(self, o: $t) -> $t {
                $t($wrap(self.0 * o.0))
            }
        }
        impl Neg for $t {
            type Output = $t;
            #[inline(always)]
            fn neg(self) -> $t {
                $t(-self.0)
            }
        }
        impl fmt::Debug for $t {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                fmt::Debug::fmt(&self.0, f)
            }
        }
        impl fmt::Display for $t {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                fmt::Display::fmt(&self.0, f)
            }
        }
        impl Real for $t {
            const ZERO: Self = $t(0.0);
            const ONE: Self = $t(1.0);
            fn from_f64(v: f64) -> Self {
                $t($wrap(v as f32))
            }
            fn to_f64(self) -> f64 {
                self.0 as f64
            }
            #[inline]
            fn floor(self) -> Self {
                // The floor of a value that is not subnormal is an integer, never subnormal.
                $t(<f32 as Real>::floor(self.0))
            }
            fn abs(self) -> Self {
                $t(self.0.abs())
            }
            fn classic_grad(i: usize) -> [Self; 3] {
                crate::tables::CLASSIC_GRAD_F32[i].map(|g| $t($wrap(g)))
            }
        }
    };
}

f32_newtype!(Ftz32, flush_f32);

impl sealed::Sealed for Ftz32 {
    #[inline(always)]
    fn neg_if(self, neg: bool) -> Self {
        Ftz32(sealed::Sealed::neg_if(self.0, neg))
    }
    // Two operations, each result flushed (through `Mul` and `Add`/`Sub` above).
    sealed::unfused!();
}

#[cfg(feature = "std")]
f32_newtype!(Contracted32, core::convert::identity);

#[cfg(feature = "std")]
impl sealed::Sealed for Contracted32 {
    #[inline(always)]
    fn neg_if(self, neg: bool) -> Self {
        Contracted32(sealed::Sealed::neg_if(self.0, neg))
    }
    // `fma(a, b, ±c)` and `fma(-a, b, c)`: negating an operand is exact, so each is the
    // exact `a*b ± c` (resp. `c - a*b`) rounded once.
    #[inline(always)]
    fn mul_add(a: Self, b: Self, c: Self) -> Self {
        Contracted32(a.0.mul_add(b.0, c.0))
    }
    #[inline(always)]
    fn mul_sub(a: Self, b: Self, c: Self) -> Self {
        Contracted32(a.0.mul_add(b.0, -c.0))
    }
    #[inline(always)]
    fn add_mul(c: Self, a: Self, b: Self) -> Self {
        Contracted32(a.0.mul_add(b.0, c.0))
    }
    #[inline(always)]
    fn sub_mul(c: Self, a: Self, b: Self) -> Self {
        Contracted32((-a.0).mul_add(b.0, c.0))
    }
}
