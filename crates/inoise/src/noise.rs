//! Improved Noise (Perlin 2002) and classic noise (Perlin 1985) over one lattice walk.

use crate::lattice::{Axis, Dual, Jet, walk, walk2};
use crate::perm::Perm;
use crate::real::Real;
use crate::tables::{GRAD16, PERM};

/// The interpolant of a noise function.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fade {
    /// `6t^5 - 15t^4 + 10t^3`, written `t*t*t*(t*(t*6-15)+10)` (Improved Noise).
    Quintic,
    /// `3t^2 - 2t^3`, written `t*t*(3-2*t)` (the 1985 noise).
    Cubic,
}

impl Fade {
    /// The interpolant at `t`.
    #[inline(always)]
    pub fn value<T: Real>(self, t: T) -> T {
        let c = T::from_f64;
        match self {
            Fade::Quintic => t * t * t * T::mul_add(t, T::mul_sub(t, c(6.0), c(15.0)), c(10.0)),
            Fade::Cubic => t * t * T::sub_mul(c(3.0), c(2.0), t),
        }
    }

    /// Its first derivative: `t*t*(t*(t*30-60)+30)`, or `t*(6-6*t)`.
    #[inline(always)]
    pub fn d1<T: Real>(self, t: T) -> T {
        let c = T::from_f64;
        match self {
            Fade::Quintic => t * t * T::mul_add(t, T::mul_sub(t, c(30.0), c(60.0)), c(30.0)),
            Fade::Cubic => t * T::sub_mul(c(6.0), c(6.0), t),
        }
    }

    /// Its second derivative: `t*(t*(t*120-180)+60)`, or `6-12*t`.
    #[inline(always)]
    pub fn d2<T: Real>(self, t: T) -> T {
        let c = T::from_f64;
        match self {
            Fade::Quintic => t * T::mul_add(t, T::mul_sub(t, c(120.0), c(180.0)), c(60.0)),
            Fade::Cubic => T::sub_mul(c(6.0), c(12.0), t),
        }
    }
}

/// The reference `grad(hash, x, y, z)`: slot `hash & 15` dotted with `(x, y, z)`,
/// with the reference's choice of `u`, `v` and signs.
#[inline(always)]
pub fn grad<T: Real>(hash: u8, x: T, y: T, z: T) -> T {
    // `u = h < 8 ? x : y; v = h < 4 ? y : (h == 12 || h == 14 ? x : z)`, picked by
    // table (0 = x, 1 = y, 2 = z) instead of by branches on the unpredictable hash.
    const U: [u8; 16] = [0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 1, 1];
    const V: [u8; 16] = [1, 1, 1, 1, 2, 2, 2, 2, 2, 2, 2, 2, 0, 2, 0, 2];
    let h = (hash & 15) as usize;
    let d = [x, y, z];
    let (u, v) = (d[U[h] as usize], d[V[h] as usize]);
    // `(h & 1 ? -u : u) + (h & 2 ? -v : v)`, the negations as sign-bit flips.
    u.neg_if(h & 1 != 0) + v.neg_if(h & 2 != 0)
}

/// `g . d` for an integer gradient, summed x, y, z in that order (the expanded-table path).
#[inline(always)]
fn dot_i8<T: Real>(g: [i8; 3], d: [T; 3]) -> T {
    let c = |v: i8| T::from_f64(v as f64);
    T::add_mul(T::add_mul(c(g[0]) * d[0], c(g[1]), d[1]), c(g[2]), d[2])
}

#[inline(always)]
fn dot<T: Real>(g: [T; 3], d: [T; 3]) -> T {
    T::add_mul(T::add_mul(g[0] * d[0], g[1], d[1]), g[2], d[2])
}

fn i8v<T: Real>(g: [i8; 3]) -> [T; 3] {
    g.map(|v| T::from_f64(v as f64))
}

/// Which gradient set a noise function uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Basis {
    /// Improved Noise: quintic fade, the 16 slots chosen by `hash & 15`.
    Improved,
    /// The 1985 noise: cubic fade, 256 random unit gradients chosen by the hash.
    Classic,
}

/// A period given to [`Noise::periodic`] is outside `1..=256`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PeriodError {
    /// The offending period.
    pub period: u32,
}

impl core::fmt::Display for PeriodError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "period {} is outside 1..=256", self.period)
    }
}

/// A noise function: a permutation and a period per axis (256 = the table's own).
#[derive(Clone, PartialEq)]
pub struct Noise {
    perm: Perm,
    period: [u32; 3],
    /// `P2[i] = P[P[i]]`, the permutation composed with itself: the 2-D walk's corner hash
    /// `P[P[P[x] + y] + 0]` is `P2[P[x] + y]`, one lookup instead of two (a function of
    /// `perm`, so it changes nothing about equality).
    p2: [u8; 512],
}

impl core::fmt::Debug for Noise {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Noise").field("perm", &self.perm).field("period", &self.period).finish()
    }
}

/// `P[P[i]]` for `i` in `0..512`, from the 256 entries `t` of `P` (`P[i] = t[i & 255]`,
/// and `P[i] <= 255`, so `P[P[i]] = t[t[i & 255]]`).
const fn composed(t: &[u8; 256]) -> [u8; 512] {
    let mut p2 = [0u8; 512];
    let mut i = 0;
    while i < 512 {
        p2[i] = t[t[i & 255] as usize];
        i += 1;
    }
    p2
}

impl Default for Noise {
    fn default() -> Self {
        Noise::PERLIN
    }
}

impl Noise {
    /// Perlin's reference noise: the standard table, period 256.
    pub const PERLIN: Noise = Noise { perm: Perm::PERLIN, period: [256; 3], p2: composed(&PERM) };

    /// Noise over the permutation selected by `seed` (0 is Perlin's).
    pub fn seeded(seed: u64) -> Noise {
        Noise::with_perm(Perm::seeded(seed))
    }

    /// Noise over a given permutation.
    pub fn with_perm(perm: Perm) -> Noise {
        let p2 = composed(&perm.table256());
        Noise { perm, period: [256; 3], p2 }
    }

    /// The same noise, tiling with `period[a]` cells along axis `a` (each `1..=256`).
    pub fn periodic(self, period: [u32; 3]) -> Result<Noise, PeriodError> {
        for &p in &period {
            if !(1..=256).contains(&p) {
                return Err(PeriodError { period: p });
            }
        }
        Ok(Noise { period, ..self })
    }

    /// The permutation.
    pub fn perm(&self) -> &Perm {
        &self.perm
    }

    /// The period per axis.
    pub fn period(&self) -> [u32; 3] {
        self.period
    }

    /// `P2[i] = P[P[i]]` (the 2-D walk's corner hash is `P2[P[x] + y]`).
    pub(crate) fn composed(&self) -> &[u8; 512] {
        &self.p2
    }

    #[inline(always)]
    fn axes<T: Real>(&self, p: [T; 3]) -> [Axis<T>; 3] {
        let q = self.period;
        [Axis::of(p[0], q[0]), Axis::of(p[1], q[1]), Axis::of(p[2], q[2])]
    }

    fn cell_axes<T: Real>(&self, cell: [i32; 3], frac: [T; 3]) -> [Axis<T>; 3] {
        [0, 1, 2].map(|a| Axis::of_cell(cell[a], frac[a], self.period[a]))
    }

    #[inline(always)]
    fn axes2<T: Real>(&self, p: [T; 2]) -> [Axis<T>; 2] {
        let q = self.period;
        [Axis::of(p[0], q[0]), Axis::of(p[1], q[1])]
    }

    #[inline(always)]
    pub(crate) fn value3_at<T: Real>(&self, axes: [Axis<T>; 3]) -> T {
        let p = &self.perm;
        let [ax, ay, az] = axes;
        if let Some(v) = T::improved3(p.table(), [[ax.c0, ax.c1], [ay.c0, ay.c1], [az.c0, az.c1]], [ax.f, ay.f, az.f]) {
            return v;
        }
        walk(p, axes, |_, t| Fade::Quintic.value(t), |n, d| grad(p.table()[n], d[0], d[1], d[2]))
    }

    /// The 2-D walk: the four corners of the `z = 0` face of the 3-D walk, each `grad` at
    /// `z = +0` (the fraction of `z = 0`), interpolated x then y (`docs/SPEC.md` §14).
    #[inline(always)]
    pub(crate) fn value2_at<T: Real>(&self, axes: [Axis<T>; 2]) -> T {
        let p = self.perm.table();
        let [ax, ay] = axes;
        if let Some(v) = T::improved2(p, &self.p2, [[ax.c0, ax.c1], [ay.c0, ay.c1]], [ax.f, ay.f]) {
            return v;
        }
        walk2(p, &self.p2, axes, |_, t| Fade::Quintic.value(t), |h, d| grad(h, d[0], d[1], T::ZERO))
    }

    fn grad_at<T: Real>(&self, axes: [Axis<T>; 3]) -> [T; 4] {
        let p = &self.perm;
        let r = walk(
            p,
            axes,
            |a, t| weight_dual(Fade::Quintic, a, t),
            |n, d| {
                let h = p.table()[n];
                Dual { v: grad(h, d[0], d[1], d[2]), d: i8v(GRAD16[(h & 15) as usize]) }
            },
        );
        [r.v, r.d[0], r.d[1], r.d[2]]
    }

    /// Improved Noise at `p`: in f64 the reference's bits, in f32 the GPU profile.
    #[inline]
    pub fn noise<T: Real>(&self, p: [T; 3]) -> T {
        if T::FAST3 {
            return match T::noise3(self.perm.table(), self.period, p) {
                Some(v) => v,
                None => self.noise_wide(p),
            };
        }
        self.value3_at(self.axes(p))
    }

    /// [`Noise::noise`]'s generic walk where a type's fast path declines (f32 beyond
    /// `2^23`, NaN, infinities), out of line so that the fast path stays small.
    #[cold]
    #[inline(never)]
    fn noise_wide<T: Real>(&self, p: [T; 3]) -> T {
        self.value3_at(self.axes(p))
    }

    /// 2-D Improved Noise: exactly [`Noise::noise`] at `[p[0], p[1], 0]`, bit for bit up to
    /// the sign of a zero (`docs/SPEC.md` §14), from the four corners of the `z = 0` face.
    /// A periodic noise tiles with its first two periods.
    ///
    /// ```
    /// use inoise::Noise;
    /// let n = Noise::seeded(7);
    /// assert_eq!(n.noise2([3.14, 42.5]), n.noise([3.14, 42.5, 0.0]));
    /// assert_eq!(n.noise2([1.5f32, -2.25]).to_bits(), n.noise([1.5f32, -2.25, 0.0]).to_bits());
    /// ```
    #[inline]
    pub fn noise2<T: Real>(&self, p: [T; 2]) -> T {
        if T::FAST2 {
            return match T::noise2(self.perm.table(), &self.p2, [self.period[0], self.period[1]], p) {
                Some(v) => v,
                None => self.noise2_wide(p),
            };
        }
        self.value2_at(self.axes2(p))
    }

    /// [`Noise::noise2`]'s generic walk where a type's fast path declines, out of line
    /// (as [`Noise::noise_wide`]).
    #[cold]
    #[inline(never)]
    fn noise2_wide<T: Real>(&self, p: [T; 2]) -> T {
        self.value2_at(self.axes2(p))
    }

    /// 2-D Improved Noise and its analytic gradient, `[value, d/dx, d/dy]`: the first three
    /// of [`Noise::noise_grad`] at `[p[0], p[1], 0]`, up to the sign of a zero. (The 3-D
    /// `d/dz` there is not 0: it is the bilinear blend of the face corners' z gradients,
    /// `docs/SPEC.md` §14.)
    #[inline]
    pub fn noise2_grad<T: Real>(&self, p: [T; 2]) -> [T; 3] {
        if T::FAST2 {
            return match T::noise2_grad(self.perm.table(), &self.p2, [self.period[0], self.period[1]], p) {
                Some(v) => v,
                None => self.noise2_grad_wide(p),
            };
        }
        self.noise2_grad_walk(p)
    }

    /// [`Noise::noise2_grad`]'s generic walk where a type's fast path declines, out of line.
    #[cold]
    #[inline(never)]
    fn noise2_grad_wide<T: Real>(&self, p: [T; 2]) -> [T; 3] {
        self.noise2_grad_walk(p)
    }

    #[inline(always)]
    fn noise2_grad_walk<T: Real>(&self, p: [T; 2]) -> [T; 3] {
        let r = walk2(
            self.perm.table(),
            &self.p2,
            self.axes2(p),
            |a, t| weight_dual(Fade::Quintic, a, t),
            |h, d| Dual { v: grad(h, d[0], d[1], T::ZERO), d: i8v(GRAD16[(h & 15) as usize]) },
        );
        [r.v, r.d[0], r.d[1]]
    }

    /// Improved Noise through the expanded gradient table (paper §4). The same
    /// function as [`Noise::noise`]: equal values, up to the sign of a zero.
    #[inline]
    pub fn noise_expanded<T: Real>(&self, p: [T; 3]) -> T {
        if T::FAST3 {
            return match T::noise3_expanded(self.perm.table(), self.perm.expanded(), self.period, p) {
                Some(v) => v,
                None => self.noise_expanded_wide(p),
            };
        }
        self.noise_expanded_walk(p)
    }

    /// [`Noise::noise_expanded`]'s generic walk where a type's fast path declines, out of
    /// line (as [`Noise::noise_wide`]).
    #[cold]
    #[inline(never)]
    fn noise_expanded_wide<T: Real>(&self, p: [T; 3]) -> T {
        self.noise_expanded_walk(p)
    }

    #[inline(always)]
    fn noise_expanded_walk<T: Real>(&self, p: [T; 3]) -> T {
        let gp = self.perm.expanded();
        walk(&self.perm, self.axes(p), |_, t| Fade::Quintic.value(t), |n, d| dot_i8(gp[n], d))
    }

    /// Improved Noise at the point `cell + frac`, exact at any world position.
    pub fn noise_cell<T: Real>(&self, cell: [i32; 3], frac: [T; 3]) -> T {
        self.value3_at(self.cell_axes(cell, frac))
    }

    /// Improved Noise and its analytic gradient: `[value, d/dx, d/dy, d/dz]`. The value
    /// is bit-identical to [`Noise::noise`].
    pub fn noise_grad<T: Real>(&self, p: [T; 3]) -> [T; 4] {
        self.grad_at(self.axes(p))
    }

    /// [`Noise::noise_grad`] at the point `cell + frac`.
    pub fn noise_cell_grad<T: Real>(&self, cell: [i32; 3], frac: [T; 3]) -> [T; 4] {
        self.grad_at(self.cell_axes(cell, frac))
    }

    /// Classic (1985) noise at `p`: cubic fade, random unit gradients `G[P[P[P[i]+j]+k]]`.
    pub fn classic<T: Real>(&self, p: [T; 3]) -> T {
        let perm = &self.perm;
        walk(perm, self.axes(p), |_, t| Fade::Cubic.value(t), |n, d| dot(T::classic_grad(perm.table()[n] as usize), d))
    }

    /// Classic noise and its analytic gradient: `[value, d/dx, d/dy, d/dz]`.
    pub fn classic_grad<T: Real>(&self, p: [T; 3]) -> [T; 4] {
        let perm = &self.perm;
        let r = walk(
            perm,
            self.axes(p),
            |a, t| weight_dual(Fade::Cubic, a, t),
            |n, d| {
                let g = T::classic_grad(perm.table()[n] as usize);
                Dual { v: dot(g, d), d: g }
            },
        );
        [r.v, r.d[0], r.d[1], r.d[2]]
    }

    /// The value and the first and second derivatives along `axis` (0, 1, 2) of the
    /// improved or classic noise at `p`, analytically (for continuity measurements).
    pub fn axis_derivatives<T: Real>(&self, basis: Basis, p: [T; 3], axis: usize) -> [T; 3] {
        let perm = &self.perm;
        let fade = match basis {
            Basis::Improved => Fade::Quintic,
            Basis::Classic => Fade::Cubic,
        };
        let weight = |a: usize, t: T| {
            let on = a == axis;
            Jet {
                v: fade.value(t),
                d1: if on { fade.d1(t) } else { T::ZERO },
                d2: if on { fade.d2(t) } else { T::ZERO },
            }
        };
        let r = walk(perm, self.axes(p), weight, |n, d| {
            let g = match basis {
                Basis::Improved => i8v(GRAD16[(perm.table()[n] & 15) as usize]),
                Basis::Classic => T::classic_grad(perm.table()[n] as usize),
            };
            Jet { v: dot(g, d), d1: g[axis], d2: T::ZERO }
        });
        [r.v, r.d1, r.d2]
    }
}

#[inline(always)]
fn weight_dual<T: Real>(fade: Fade, axis: usize, t: T) -> Dual<T> {
    let mut d = [T::ZERO; 3];
    d[axis] = fade.d1(t);
    Dual { v: fade.value(t), d }
}

impl core::error::Error for PeriodError {}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::prng::SplitMix64;

    /// `noise_expanded::<f32>` (on x86-64 the SSE2 path of `fast.rs`) against the generic walk
    /// with `dot_i8`, bit for bit (signed zeros included: the two do the same operations),
    /// for several permutations and periods, at every scale the fast path takes and beyond
    /// `2^23`, where it hands over to the walk.
    #[test]
    fn expanded_fast_path_equals_the_generic_walk_bit_for_bit() {
        let mut r = SplitMix64::new(23);
        let mut checked = 0u32;
        for seed in [0, 7, 12_345] {
            for period in [[256; 3], [16, 7, 256], [1, 3, 255]] {
                let n = Noise::seeded(seed).periodic(period).unwrap();
                for i in 0..60_000u32 {
                    let s = [1.0f32, 16.0, 256.0, 65_536.0, 3.0e7][(i % 5) as usize];
                    let p = [0; 3].map(|_: i32| (r.next_f64() as f32 * 2.0 - 1.0) * s);
                    let (fast, walk) = (n.noise_expanded(p), n.noise_expanded_walk(p));
                    assert_eq!(fast.to_bits(), walk.to_bits(), "seed {seed} period {period:?} at {p:?}");
                    checked += 1;
                }
                for p in [[0.0f32, -0.0, 0.5], [-0.5, -1.0, 255.5], [-0.0, -0.0, -0.0], [1e-40, -1e-40, 7.0]] {
                    assert_eq!(n.noise_expanded(p).to_bits(), n.noise_expanded_walk(p).to_bits(), "{p:?}");
                }
            }
        }
        assert_eq!(checked, 540_000);
    }
}
