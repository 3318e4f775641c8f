//! The lattice walk shared by every noise function: split each coordinate into a
//! wrapped cell and a fraction, hash the eight corners through the permutation and
//! interpolate them in the reference's nesting (x innermost, then y, then z).
//!
//! The interpolated quantity is generic ([`Lerp`]), so the value, the value with its
//! gradient ([`Dual`]) and the second directional derivative ([`Jet`]) all come from
//! one walk, and the value part of each is bit-identical to plain `noise3`.

use crate::perm::Perm;
use crate::real::{Real, floor_mod, floor_mod_of_integer};

/// One axis of a lookup: the two cell indices (already wrapped by the period) and the
/// fraction `x - floor(x)`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Axis<T> {
    pub c0: usize,
    pub c1: usize,
    pub f: T,
}

impl<T: Real> Axis<T> {
    /// The axis of coordinate `x` for a lattice of `period` cells (`1..=256`).
    #[inline(always)]
    pub fn of(x: T, period: u32) -> Self {
        // `x.floor()` is exact, so its widening is `floor(x.to_f64())`: the cell is
        // `floor_mod(x.to_f64(), period)`, computed from the one floor.
        let fl = x.floor();
        let c0 = floor_mod_of_integer(fl.to_f64(), period);
        // `(c0 + 1) % period` for `c0 < period`, without a division.
        let c1 = if c0 + 1 == period { 0 } else { c0 + 1 };
        Axis { c0: c0 as usize, c1: c1 as usize, f: x - fl }
    }

    /// The axis of the point `cell + frac`, exact for every `cell`.
    pub fn of_cell(cell: i32, frac: T, period: u32) -> Self {
        let c0 = (cell.rem_euclid(period as i32) as u32 + floor_mod(frac.to_f64(), period)) % period;
        Axis { c0: c0 as usize, c1: ((c0 + 1) % period) as usize, f: frac - frac.floor() }
    }
}

/// A quantity that can be interpolated as `a + t * (b - a)`.
pub(crate) trait Lerp: Copy {
    fn lerp(t: Self, a: Self, b: Self) -> Self;
}

impl<T: Real> Lerp for T {
    #[inline(always)]
    fn lerp(t: T, a: T, b: T) -> T {
        a + t * (b - a)
    }
}

/// A value with its three partial derivatives (forward-mode differentiation).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Dual<T> {
    pub v: T,
    pub d: [T; 3],
}

impl<T: Real> Lerp for Dual<T> {
    #[inline(always)]
    fn lerp(t: Self, a: Self, b: Self) -> Self {
        let dv = b.v - a.v;
        let d = |k: usize| a.d[k] + t.d[k] * dv + t.v * (b.d[k] - a.d[k]);
        Dual { v: a.v + t.v * dv, d: [d(0), d(1), d(2)] }
    }
}

/// A value with its first and second derivative along one axis.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Jet<T> {
    pub v: T,
    pub d1: T,
    pub d2: T,
}

impl<T: Real> Lerp for Jet<T> {
    #[inline(always)]
    fn lerp(t: Self, a: Self, b: Self) -> Self {
        let dv = b.v - a.v;
        let dd1 = b.d1 - a.d1;
        let two = T::ONE + T::ONE;
        Jet {
            v: a.v + t.v * dv,
            d1: a.d1 + t.d1 * dv + t.v * dd1,
            d2: a.d2 + t.d2 * dv + two * t.d1 * dd1 + t.v * (b.d2 - a.d2),
        }
    }
}

/// Walks the lattice around the point given by `axes`. `weight(axis, f)` gives the
/// interpolation weight of an axis from its fraction; `corner(n, d)` the contribution
/// of the corner whose hash is `perm[n]`, at offset `d` from it.
#[inline(always)]
pub(crate) fn walk<T: Real, V: Lerp>(
    perm: &Perm,
    axes: [Axis<T>; 3],
    weight: impl Fn(usize, T) -> V,
    corner: impl Fn(usize, [T; 3]) -> V,
) -> V {
    // Every table index is a permutation entry (<= 255) plus a cell (<= 255), so the
    // `& 511` masks change nothing but drop the bounds checks.
    let [ax, ay, az] = axes;
    let (x0, y0, z0) = (ax.f, ay.f, az.f);
    let (x1, y1, z1) = (x0 - T::ONE, y0 - T::ONE, z0 - T::ONE);
    let at = |i: usize| perm.at(i & 511);
    let (pa, pb) = (at(ax.c0), at(ax.c1));
    let (a0, a1) = (at(pa + ay.c0), at(pa + ay.c1));
    let (b0, b1) = (at(pb + ay.c0), at(pb + ay.c1));
    let (k0, k1) = (az.c0, az.c1);
    let w = [weight(0, x0), weight(1, y0), weight(2, z0)];
    let l = V::lerp;
    l(
        w[2],
        l(
            w[1],
            l(w[0], corner((a0 + k0) & 511, [x0, y0, z0]), corner((b0 + k0) & 511, [x1, y0, z0])),
            l(w[0], corner((a1 + k0) & 511, [x0, y1, z0]), corner((b1 + k0) & 511, [x1, y1, z0])),
        ),
        l(
            w[1],
            l(w[0], corner((a0 + k1) & 511, [x0, y0, z1]), corner((b0 + k1) & 511, [x1, y0, z1])),
            l(w[0], corner((a1 + k1) & 511, [x0, y1, z1]), corner((b1 + k1) & 511, [x1, y1, z1])),
        ),
    )
}
