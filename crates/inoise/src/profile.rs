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

/// The tolerance of `inoise check --tolerance contracted` for a noise value: the largest
/// |contracted - exact| observed (SPEC §13.2: 1.103e-6 over `corpora(1, 100_000)` and
/// 100,000 uniform points) rounded up. A tolerance from observation, not a derived bound.
pub const CONTRACTED_VALUE_TOLERANCE: f32 = 1.2e-6;

/// The same for a gradient component (largest observed 5.50e-6).
pub const CONTRACTED_GRADIENT_TOLERANCE: f32 = 6.0e-6;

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

impl crate::fast::FastPaths for Ftz32 {}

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
impl crate::fast::FastPaths for Contracted32 {}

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

/// The `subnormal` corpus hits every stage: a probe type counts, per stage of the walk, the
/// operation results that are subnormal in the exact f32 profile.
#[cfg(all(test, feature = "std"))]
mod stage_tests {
    use super::*;
    use crate::lattice::{Axis, walk};
    use crate::noise::{Fade, grad};
    use std::cell::Cell;

    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    enum Stage {
        Fade,
        Corner,
        Lerp,
    }

    std::thread_local! {
        static STAGE: Cell<Stage> = const { Cell::new(Stage::Lerp) };
        // [fade, corner (gradient sums), lerp products, lerp sums]
        static HITS: Cell<[u32; 4]> = const { Cell::new([0; 4]) };
    }

    fn record(v: f32, is_mul: bool) -> f32 {
        if v.is_subnormal() {
            let slot = match (STAGE.with(|s| s.get()), is_mul) {
                (Stage::Fade, _) => 0,
                (Stage::Corner, _) => 1,
                (Stage::Lerp, true) => 2,
                (Stage::Lerp, false) => 3,
            };
            HITS.with(|h| {
                let mut a = h.get();
                a[slot] += 1;
                h.set(a)
            });
        }
        v
    }

    /// The exact f32 profile, recording subnormal results.
    #[derive(Clone, Copy, Debug, Default, PartialEq, PartialOrd)]
    struct Probe(f32);
    impl Add for Probe {
        type Output = Probe;
        fn add(self, o: Probe) -> Probe {
            Probe(record(self.0 + o.0, false))
        }
    }
    impl Sub for Probe {
        type Output = Probe;
        fn sub(self, o: Probe) -> Probe {
            Probe(record(self.0 - o.0, false))
        }
    }
    impl Mul for Probe {
        type Output = Probe;
        fn mul(self, o: Probe) -> Probe {
            Probe(record(self.0 * o.0, true))
        }
    }
    impl Neg for Probe {
        type Output = Probe;
        fn neg(self) -> Probe {
            Probe(-self.0)
        }
    }
    impl fmt::Display for Probe {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            fmt::Display::fmt(&self.0, f)
        }
    }
    impl Real for Probe {
        const ZERO: Self = Probe(0.0);
        const ONE: Self = Probe(1.0);
        fn from_f64(v: f64) -> Self {
            Probe(v as f32)
        }
        fn to_f64(self) -> f64 {
            self.0 as f64
        }
        fn floor(self) -> Self {
            Probe(<f32 as Real>::floor(self.0))
        }
        fn abs(self) -> Self {
            Probe(self.0.abs())
        }
        fn classic_grad(i: usize) -> [Self; 3] {
            crate::tables::CLASSIC_GRAD_F32[i].map(Probe)
        }
    }
    impl crate::fast::FastPaths for Probe {}
    impl sealed::Sealed for Probe {
        fn neg_if(self, neg: bool) -> Self {
            Probe(sealed::Sealed::neg_if(self.0, neg))
        }
        sealed::unfused!();
    }

    #[test]
    fn the_subnormal_corpus_makes_subnormals_appear_at_every_stage() {
        let c = crate::corpus::corpora(1, 20_000).into_iter().find(|c| c.name == "subnormal").unwrap();
        let perm = crate::Perm::PERLIN;
        let (mut input, mut fraction, mut result) = (0, 0, 0);
        for p in &c.points {
            input += p.iter().any(|v| v.is_subnormal()) as u32;
            let axes = p.map(|v| Axis::of(Probe(v), 256));
            fraction += axes.iter().any(|a| a.f.0.is_subnormal()) as u32;
            let set = |s: Stage| STAGE.with(|c| c.set(s));
            let v = walk(
                &perm,
                axes,
                |_, t| {
                    set(Stage::Fade);
                    let w = Fade::Quintic.value(t);
                    set(Stage::Lerp);
                    w
                },
                |n, d| {
                    set(Stage::Corner);
                    let g = grad(perm.table()[n], d[0], d[1], d[2]);
                    set(Stage::Lerp);
                    g
                },
            );
            // The probe computes the exact profile.
            assert_eq!(v.0.to_bits(), crate::Noise::PERLIN.noise(*p).to_bits());
            result += v.0.is_subnormal() as u32;
        }
        let [fade, corner, products, sums] = HITS.with(|h| h.get());
        std::println!(
            "subnormal corpus, {} points: subnormal input at {input}, fraction at {fraction}, result at {result}; \
             subnormal results of operations: fade {fade}, corner gradients {corner}, lerp products {products}, lerp sums {sums}",
            c.points.len()
        );
        for (stage, hits) in [
            ("input", input),
            ("fraction", fraction),
            ("fade", fade),
            ("corner", corner),
            ("lerp product", products),
            ("lerp sum", sums),
            ("result", result),
        ] {
            assert!(hits >= 100, "stage {stage}: {hits}");
        }
    }
}
