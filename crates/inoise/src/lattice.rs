//! The lattice walk shared by every noise function: split each coordinate into a
//! wrapped cell and a fraction, hash the eight corners through the permutation and
//! interpolate them in the reference's nesting (x innermost, then y, then z).
//!
//! The interpolated quantity is generic ([`Lerp`]), so the value, the value with its
//! gradient ([`Dual`]) and the second directional derivative ([`Jet`]) all come from
//! one walk, and the value part of each is bit-identical to plain `noise3`.
//!
//! [`walk`] is two halves, [`corner_indices`] (the hashing, generic over the [`Index`]
//! type) and [`corner_offsets`] + [`trilinear`] (the interpolation), because the batch
//! kernel (`batch.rs`) calls them separately: the hashing over 16 lanes at a time, the
//! interpolation per lane. What the batch writes again, its cell split and its `grad`,
//! is listed (with the measured reasons) in its module docs.
//!
//! The 2-D walk ([`walk2`]) hashes through the permutation composed with itself, `P2[i] =
//! P[P[i]]` (kept in `Noise`): the `z = 0` face's hash `P[P[P[x] + y] + 0]` is `P2[P[x] +
//! y]`, 6 lookups two deep instead of 10 three deep ([`corner_hashes2`]).
//!
//! The f32 fast paths that reach the same bits another way are in `fast.rs`.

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
        // The common case, `|x| < 2^31`: the floor and its integer from one truncation.
        if let Some((fl, i)) = x.floor_i32() {
            let c0 =
                if period.is_power_of_two() { i as u32 & (period - 1) } else { i.rem_euclid(period as i32) as u32 };
            let c1 = if c0 + 1 == period { 0 } else { c0 + 1 };
            return Axis { c0: c0 as usize, c1: c1 as usize, f: x - fl };
        }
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
        T::add_mul(a, t, b - a)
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
        let d = |k: usize| T::add_mul(T::add_mul(a.d[k], t.d[k], dv), t.v, b.d[k] - a.d[k]);
        Dual { v: T::add_mul(a.v, t.v, dv), d: [d(0), d(1), d(2)] }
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
            v: T::add_mul(a.v, t.v, dv),
            d1: T::add_mul(T::add_mul(a.d1, t.d1, dv), t.v, dd1),
            d2: T::add_mul(T::add_mul(T::add_mul(a.d2, t.d2, dv), two * t.d1, dd1), t.v, b.d2 - a.d2),
        }
    }
}

/// A table index: one (`usize`), or one per lane (`[u32; 16]` in `batch.rs`).
pub(crate) trait Index: Copy {
    /// `(self + cell) & 511`: the index of permutation entry `self` plus a cell. Both
    /// are <= 255, so the mask changes nothing but lets a lookup drop its bounds check.
    fn plus(self, cell: Self) -> Self;
}

impl Index for usize {
    #[inline(always)]
    fn plus(self, cell: usize) -> usize {
        (self + cell) & 511
    }
}

/// The hashing half of the walk: from the wrapped cells `[c0, c1]` of each axis and
/// the permutation lookup `perm(i) = P[i & 511]`, the table index of each corner's
/// hash, `P[P[P[x] + y] + z]` without its last lookup, corners in [`trilinear`]'s order.
#[inline(always)]
pub(crate) fn corner_indices<I: Index>(perm: impl Fn(I) -> I, cells: [[I; 2]; 3]) -> [I; 8] {
    let [[x0, x1], [y0, y1], [z0, z1]] = cells;
    let (pa, pb) = (perm(x0), perm(x1));
    let (a0, a1) = (perm(pa.plus(y0)), perm(pa.plus(y1)));
    let (b0, b1) = (perm(pb.plus(y0)), perm(pb.plus(y1)));
    [a0.plus(z0), b0.plus(z0), a1.plus(z0), b1.plus(z0), a0.plus(z1), b0.plus(z1), a1.plus(z1), b1.plus(z1)]
}

/// The hashing half of the 2-D walk: the four corner hashes of the `z = 0` face, in
/// [`bilinear`]'s order, from the lookups `perm(i) = P[i & 511]` and `perm2(i) = P2[i &
/// 511]`, where `P2[i] = P[P[i]]`. The z cell of `z = 0` is 0 for every period, so each
/// 3-D hash `P[P[P[x] + y] + 0]` is `P2[P[x] + y]`: the hashes are the 3-D face's.
#[inline(always)]
pub(crate) fn corner_hashes2<I: Index>(perm: impl Fn(I) -> I, perm2: impl Fn(I) -> I, cells: [[I; 2]; 2]) -> [I; 4] {
    let [[x0, x1], [y0, y1]] = cells;
    let (pa, pb) = (perm(x0), perm(x1));
    [perm2(pa.plus(y0)), perm2(pb.plus(y0)), perm2(pa.plus(y1)), perm2(pb.plus(y1))]
}

/// The offset of the point from each corner of the `z = 0` face (z offset +0 dropped).
#[inline(always)]
pub(crate) fn corner_offsets2<T: Real>(f: [T; 2]) -> [[T; 2]; 4] {
    let [x0, y0] = f;
    let (x1, y1) = (x0 - T::ONE, y0 - T::ONE);
    [[x0, y0], [x1, y0], [x0, y1], [x1, y1]]
}

/// The 3-D nesting without its last (z) step: x innermost, then y.
#[inline(always)]
pub(crate) fn bilinear<V: Lerp>(w: [V; 2], c: [V; 4]) -> V {
    let l = V::lerp;
    l(w[1], l(w[0], c[0], c[1]), l(w[0], c[2], c[3]))
}

/// [`walk`] on the `z = 0` face: four corners, no z step. `p` is the permutation, `p2`
/// its composition with itself ([`corner_hashes2`]); `corner(h, d)` is the contribution of
/// the corner whose hash is `h`.
#[inline(always)]
pub(crate) fn walk2<T: Real, V: Lerp>(
    p: &[u8; 512],
    p2: &[u8; 512],
    axes: [Axis<T>; 2],
    weight: impl Fn(usize, T) -> V,
    corner: impl Fn(u8, [T; 2]) -> V,
) -> V {
    let [ax, ay] = axes;
    let h = corner_hashes2(|i| p[i & 511] as usize, |i| p2[i & 511] as usize, [[ax.c0, ax.c1], [ay.c0, ay.c1]]);
    let d = corner_offsets2([ax.f, ay.f]);
    let w = [weight(0, ax.f), weight(1, ay.f)];
    let c = |k: usize| corner(h[k] as u8, d[k]);
    bilinear(w, [c(0), c(1), c(2), c(3)])
}

/// The offset of the point from each corner, corners in [`trilinear`]'s order: the
/// fraction `f`, less one along each axis where the corner is the far one.
#[inline(always)]
pub(crate) fn corner_offsets<T: Real>(f: [T; 3]) -> [[T; 3]; 8] {
    let [x0, y0, z0] = f;
    let (x1, y1, z1) = (x0 - T::ONE, y0 - T::ONE, z0 - T::ONE);
    [[x0, y0, z0], [x1, y0, z0], [x0, y1, z0], [x1, y1, z0], [x0, y0, z1], [x1, y0, z1], [x0, y1, z1], [x1, y1, z1]]
}

/// The interpolating half of the walk, in the reference's nesting: corner `k` is the
/// far one along x if bit 0 of `k` is set, along y if bit 1, along z if bit 2; x is
/// interpolated innermost, then y, then z, each `lerp(w[axis], near, far)`.
#[inline(always)]
pub(crate) fn trilinear<V: Lerp>(w: [V; 3], c: [V; 8]) -> V {
    let l = V::lerp;
    l(w[2], l(w[1], l(w[0], c[0], c[1]), l(w[0], c[2], c[3])), l(w[1], l(w[0], c[4], c[5]), l(w[0], c[6], c[7])))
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
    let [ax, ay, az] = axes;
    let n = corner_indices(|i| perm.at(i & 511), [[ax.c0, ax.c1], [ay.c0, ay.c1], [az.c0, az.c1]]);
    let d = corner_offsets([ax.f, ay.f, az.f]);
    let w = [weight(0, ax.f), weight(1, ay.f), weight(2, az.f)];
    let c = |k: usize| corner(n[k], d[k]);
    trilinear(w, [c(0), c(1), c(2), c(3), c(4), c(5), c(6), c(7)])
}
