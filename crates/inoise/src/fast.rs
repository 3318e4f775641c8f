//! Faster ways to the same bits: on x86-64, `Noise::noise::<f32>` runs [`noise3_sse2`],
//! the lattice walk with the three cell splits in one SSE2 vector and the eight corners as
//! the lanes of two (`docs/BENCHMARKS.md`), and the other f32 Improved Noise values that go
//! through `Noise::value3_at` (`noise_cell`, the tiling fractals) run its corner half,
//! [`improved3_sse2`]; `Noise::noise_expanded::<f32>` runs [`noise3_expanded_sse2`], the same
//! walk with the corners read from the expanded table `GP` (one 4-byte load a corner). In 2-D the same: `Noise::noise2::<f32>` runs [`noise2_sse2`] (the
//! four corners are one vector), `Noise::noise2_grad::<f32>` [`noise2_grad_sse2`], and
//! `Noise::value2_at` (the 2-D tiling fractals) [`improved2_sse2`].
//!
//! The generic walks in `lattice.rs` stay the definition: the f64 reference, the device
//! models, the 3-D gradients and the classic functions use them, and so do
//! the f32 functions above for `|x| >= 2^23`, NaN and infinities, and on every other
//! architecture. The tests hold both to the reference transcriptions.
//!
//! [`FastPaths`] is how the generic code asks a float type for one of these: every method
//! answers `None` but f32's on x86-64, so the numeric trait ([`crate::Real`]) knows nothing
//! of Perlin's tables.

/// The fast paths a float type has (all `None` by default). A supertrait of the sealed
/// part of [`crate::Real`], so the crate's own types only.
pub trait FastPaths: Sized {
    /// Improved Noise's value from the wrapped cells and the fractions (f32 on x86-64:
    /// [`improved3_sse2`]).
    #[inline(always)]
    fn improved3(_p: &[u8; 512], _cells: [[usize; 2]; 3], _f: [Self; 3]) -> Option<Self> {
        None
    }
    /// Improved Noise's value at `x` for the table `p` and `period` (f32 on x86-64 for
    /// `|x| < 2^23`: [`noise3_sse2`]).
    #[inline(always)]
    fn noise3(_p: &[u8; 512], _period: [u32; 3], _x: [Self; 3]) -> Option<Self> {
        None
    }
    /// [`FastPaths::noise3`] with the corners from the expanded table `gp` (`Perm::expanded`;
    /// f32 on x86-64 for `|x| < 2^23`: [`noise3_expanded_sse2`]).
    #[inline(always)]
    fn noise3_expanded(_p: &[u8; 512], _gp: &[[i8; 3]; 512], _period: [u32; 3], _x: [Self; 3]) -> Option<Self> {
        None
    }
    /// Whether [`FastPaths::noise3`] and [`FastPaths::noise3_expanded`] ever answer (so that
    /// the generic walks behind them can be out of line).
    const FAST3: bool = false;
    /// [`FastPaths::improved3`] for the 2-D walk (`p2[i] = p[p[i]]`; f32 on x86-64:
    /// [`improved2_sse2`]).
    #[inline(always)]
    fn improved2(_p: &[u8; 512], _p2: &[u8; 512], _cells: [[usize; 2]; 2], _f: [Self; 2]) -> Option<Self> {
        None
    }
    /// [`FastPaths::noise3`] for 2-D Improved Noise (f32 on x86-64 for `|x| < 2^23`:
    /// [`noise2_sse2`]).
    #[inline(always)]
    fn noise2(_p: &[u8; 512], _p2: &[u8; 512], _period: [u32; 2], _x: [Self; 2]) -> Option<Self> {
        None
    }
    /// [`FastPaths::noise2`] for 2-D Improved Noise and its gradient, `[value, d/dx, d/dy]`
    /// (f32 on x86-64 for `|x| < 2^23`: [`noise2_grad_sse2`]).
    #[inline(always)]
    fn noise2_grad(_p: &[u8; 512], _p2: &[u8; 512], _period: [u32; 2], _x: [Self; 2]) -> Option<[Self; 3]> {
        None
    }
    /// Whether [`FastPaths::noise2`] and [`FastPaths::noise2_grad`] ever answer.
    const FAST2: bool = false;
}

impl FastPaths for f64 {}

#[cfg(not(all(target_arch = "x86_64", target_feature = "sse2")))]
impl FastPaths for f32 {}

#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
impl FastPaths for f32 {
    #[inline(always)]
    fn improved3(p: &[u8; 512], cells: [[usize; 2]; 3], f: [f32; 3]) -> Option<f32> {
        Some(improved3_sse2(p, cells, f))
    }
    #[inline(always)]
    fn noise3(p: &[u8; 512], period: [u32; 3], x: [f32; 3]) -> Option<f32> {
        noise3_sse2(p, period, x)
    }
    #[inline(always)]
    fn noise3_expanded(p: &[u8; 512], gp: &[[i8; 3]; 512], period: [u32; 3], x: [f32; 3]) -> Option<f32> {
        noise3_expanded_sse2(p, gp, period, x)
    }
    const FAST3: bool = true;
    #[inline(always)]
    fn improved2(p: &[u8; 512], p2: &[u8; 512], cells: [[usize; 2]; 2], f: [f32; 2]) -> Option<f32> {
        Some(improved2_sse2(p, p2, cells, f))
    }
    #[inline(always)]
    fn noise2(p: &[u8; 512], p2: &[u8; 512], period: [u32; 2], x: [f32; 2]) -> Option<f32> {
        noise2_sse2(p, p2, period, x)
    }
    #[inline(always)]
    fn noise2_grad(p: &[u8; 512], p2: &[u8; 512], period: [u32; 2], x: [f32; 2]) -> Option<[f32; 3]> {
        noise2_grad_sse2(p, p2, period, x)
    }
    const FAST2: bool = true;
}

/// The f32 walk's corner half with the eight corners as the lanes of two SSE2 vectors
/// (baseline x86-64, so no run-time detection): the same IEEE-754 operations as
/// [`crate::lattice::walk`] with Improved Noise's weight and `grad` ([`crate::Noise`]'s `value3_at`), lane
/// by lane, in the same order, never fused, so the same bits; only the instructions
/// differ. `grad`'s `u`/`v` choice is a mask select instead of an index into `[x, y, z]`
/// (which the scalar code spills to the stack), and the x, y and z interpolation
/// steps are 4, 2 and 1 lanes wide.
#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
#[inline(always)]
pub(crate) fn improved3_sse2(p: &[u8; 512], cells: [[usize; 2]; 3], f: [f32; 3]) -> f32 {
    use core::arch::x86_64::*;
    // SAFETY: SSE2 is part of every x86-64 target (checked by the `cfg`); the intrinsic
    // touches registers only.
    let f0 = unsafe { _mm_set_ps(0.0, f[2], f[1], f[0]) };
    corners_sse2(p, cells, f0)
}

/// Improved Noise in f32 at `x` with SSE2, the cell split included: the three floors at
/// once, exactly `Real::floor` and `Axis::of` (one truncation, stepped down where it
/// rounded up; the zeros are their own floor, so the fraction of `-0` is `+0`), then
/// [`corners_sse2`]. `None` unless every `|x| < 2^23` (NaN, infinities and larger values
/// take the generic walk, which handles every magnitude).
#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
#[inline(always)]
pub(crate) fn noise3_sse2(p: &[u8; 512], period: [u32; 3], x: [f32; 3]) -> Option<f32> {
    let (cells, f0) = split3_sse2(period, x)?;
    Some(corners_sse2(p, cells, f0))
}

/// [`noise3_sse2`] through the expanded gradient table `gp` (`Noise::noise_expanded`): the
/// same cell split and interpolation, the corners from [`expanded_corners_sse2`]. The same
/// IEEE-754 operations as the generic walk with `noise::dot_i8`, lane by lane, so the same
/// bits. `None` unless every `|x| < 2^23`.
#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
#[inline(always)]
pub(crate) fn noise3_expanded_sse2(p: &[u8; 512], gp: &[[i8; 3]; 512], period: [u32; 3], x: [f32; 3]) -> Option<f32> {
    let (cells, f0) = split3_sse2(period, x)?;
    Some(interpolate_sse2(p, cells, f0, |n, d| expanded_corners_sse2(gp, n, d)))
}

/// The wrapped cells and the fractions (lanes 0..3) of the point `x` for `period`
/// ([`split_sse2`], then [`wrap`]); `None` unless every `|x| < 2^23`.
#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
#[inline(always)]
fn split3_sse2(period: [u32; 3], x: [f32; 3]) -> Option<([[usize; 2]; 3], core::arch::x86_64::__m128)> {
    use core::arch::x86_64::*;
    // SAFETY: SSE2 is part of every x86-64 target (checked by the `cfg`); the intrinsics
    // touch registers only.
    let v = unsafe {
        // Lane by lane (a `movss` each): a point just stored as three f32s and read back
        // as one wider load would stall on store forwarding.
        let (a, b, c) = (_mm_set_ss(x[0]), _mm_set_ss(x[1]), _mm_set_ss(x[2]));
        _mm_movelh_ps(_mm_unpacklo_ps(a, b), c)
    };
    let (fi, f0) = split_sse2(v)?;
    Some(([wrap(fi[0], period[0]), wrap(fi[1], period[1]), wrap(fi[2], period[2])], f0))
}

/// The cell split of every lane of `v` at once: `floor(v)` as i32s and the fraction `v -
/// floor(v)`, exactly `Real::floor` and `Axis::of` (one truncation, stepped down where it
/// rounded up; the zeros are their own floor, so the fraction of `-0` is `+0`). `None`
/// unless every lane is below `2^23` in magnitude (false for NaN).
#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
#[inline(always)]
fn split_sse2(v: core::arch::x86_64::__m128) -> Option<([i32; 4], core::arch::x86_64::__m128)> {
    use core::arch::x86_64::*;
    // SAFETY: SSE2 is part of every x86-64 target (checked by the `cfg`); the intrinsics
    // touch registers only, and the store is to a local `[i32; 4]`.
    unsafe {
        let abs = _mm_and_ps(v, _mm_castsi128_ps(_mm_set1_epi32(i32::MAX)));
        // `|x| < 2^23` in every lane (false for NaN): the truncation fits an i32.
        if _mm_movemask_ps(_mm_cmplt_ps(abs, _mm_set1_ps(8_388_608.0))) != 0b1111 {
            return None;
        }
        let t = _mm_cvttps_epi32(v);
        // Truncation rounds negative non-integers up: add -1 (the all-ones mask) there.
        let fi = _mm_add_epi32(t, _mm_castps_si128(_mm_cmpgt_ps(_mm_cvtepi32_ps(t), v)));
        let nonzero = _mm_cmpneq_ps(v, _mm_setzero_ps());
        let fl = _mm_or_ps(_mm_and_ps(nonzero, _mm_cvtepi32_ps(fi)), _mm_andnot_ps(nonzero, v));
        let mut out = [0i32; 4];
        _mm_storeu_si128(out.as_mut_ptr().cast(), fi);
        Some((out, _mm_sub_ps(v, fl)))
    }
}

/// The wrapped cells `[c0, c1]` of a floor `i` for `period` (`Axis::of`'s).
#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
#[inline(always)]
fn wrap(i: i32, period: u32) -> [usize; 2] {
    let c0 = if period.is_power_of_two() { i as u32 & (period - 1) } else { i.rem_euclid(period as i32) as u32 };
    [c0 as usize, if c0 + 1 == period { 0 } else { c0 as usize + 1 }]
}

/// 2-D Improved Noise in f32 at `x` with SSE2: the two cell splits in one vector
/// ([`split_sse2`]), then [`corners2_sse2`]. `None` unless both `|x| < 2^23` (NaN,
/// infinities and larger values take the generic walk).
#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
#[inline(always)]
pub(crate) fn noise2_sse2(p: &[u8; 512], p2: &[u8; 512], period: [u32; 2], x: [f32; 2]) -> Option<f32> {
    use core::arch::x86_64::*;
    // SAFETY: SSE2 is part of every x86-64 target (checked by the `cfg`); the intrinsics
    // touch registers only. Lanes 2 and 3 are zeros.
    let v = unsafe { _mm_unpacklo_ps(_mm_set_ss(x[0]), _mm_set_ss(x[1])) };
    let (fi, f0) = split_sse2(v)?;
    Some(corners2_sse2(p, p2, [wrap(fi[0], period[0]), wrap(fi[1], period[1])], f0))
}

/// The 2-D walk's corner half from the wrapped cells and the fractions (`value2_at`).
#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
#[inline(always)]
pub(crate) fn improved2_sse2(p: &[u8; 512], p2: &[u8; 512], cells: [[usize; 2]; 2], f: [f32; 2]) -> f32 {
    use core::arch::x86_64::*;
    // SAFETY: as in `improved3_sse2`.
    let f0 = unsafe { _mm_set_ps(0.0, 0.0, f[1], f[0]) };
    corners2_sse2(p, p2, cells, f0)
}

/// The `z = 0` face's four corners as the lanes of one SSE2 vector: the same IEEE-754
/// operations as [`crate::lattice::walk2`] with Improved Noise's weight and `grad` at `z = +0`
/// (`Noise::value2_at`), lane by lane, in the same order, never fused, so the same bits.
/// The hashes are [`crate::lattice::corner_hashes2`]' (`P2 = P[P[i]]`: 6 lookups, two deep); the x
/// interpolation is 2 lanes wide, the y one scalar.
#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
#[inline(always)]
fn corners2_sse2(p: &[u8; 512], p2: &[u8; 512], cells: [[usize; 2]; 2], f0: core::arch::x86_64::__m128) -> f32 {
    use core::arch::x86_64::*;
    // Every cell is below its period (at most 256), so `u8` indices keep each lookup,
    // `P[u8] + u8 <= 510`, in bounds without a mask.
    let [[x0, x1], [y0, y1]] = cells.map(|a| a.map(|v| v as u8 as usize));
    let (pa, pb) = (p[x0] as usize, p[x1] as usize);
    let h = |i: usize| p2[i] as i32;
    // SAFETY: SSE2 is part of every x86-64 target (checked by the `cfg`); the intrinsics
    // touch registers only.
    unsafe {
        let hash = _mm_set_epi32(h(pb + y1), h(pa + y1), h(pb + y0), h(pa + y0));
        let f1 = _mm_sub_ps(f0, _mm_set1_ps(1.0));
        // Corner k is the far one along x if bit 0 of k is set, along y if bit 1.
        let x01 = _mm_unpacklo_ps(f0, f1); // [x0, x1, y0, y1]
        let dx = _mm_movelh_ps(x01, x01); // [x0, x1, x0, x1]
        let dy = _mm_shuffle_ps::<0b1111_1010>(x01, x01); // [y0, y0, y1, y1]
        let c = grad_sse2(hash, dx, dy, _mm_setzero_ps());
        // The quintic fade of both fractions at once: t*t*t*(t*(t*6-15)+10).
        let t = f0;
        let inner = _mm_sub_ps(_mm_mul_ps(t, _mm_set1_ps(6.0)), _mm_set1_ps(15.0));
        let mid = _mm_add_ps(_mm_mul_ps(t, inner), _mm_set1_ps(10.0));
        let w = _mm_mul_ps(_mm_mul_ps(_mm_mul_ps(t, t), t), mid);
        // x: (c0, c1), (c2, c3).
        let a = _mm_shuffle_ps::<0b10_00_10_00>(c, c);
        let b = _mm_shuffle_ps::<0b11_01_11_01>(c, c);
        let lx = _mm_add_ps(a, _mm_mul_ps(_mm_shuffle_ps::<0>(w, w), _mm_sub_ps(b, a))); // [l01, l23, ..]
        // y.
        let a = _mm_cvtss_f32(lx);
        let b = _mm_cvtss_f32(_mm_shuffle_ps::<0b01_01_01_01>(lx, lx));
        let wy = _mm_cvtss_f32(_mm_shuffle_ps::<0b01_01_01_01>(w, w));
        a + wy * (b - a)
    }
}

/// The x and y components of the 16 gradient slots as f32 (`GRAD16`, the zeros `+0`, as
/// `noise::i8v` converts them).
#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
const GRAD_XY: [[f32; 16]; 2] = {
    let mut g = [[0.0f32; 16]; 2];
    let mut i = 0;
    while i < 16 {
        g[0][i] = crate::tables::GRAD16[i][0] as f32;
        g[1][i] = crate::tables::GRAD16[i][1] as f32;
        i += 1;
    }
    g
};

/// 2-D Improved Noise and its gradient, `[value, d/dx, d/dy]`, in f32 with SSE2: the same
/// IEEE-754 operations as `Noise::noise2_grad`'s generic walk (the dual-number lerp of
/// [`crate::lattice::Dual`], weights `(fade(t), fade'(t) on its own axis, +0 on the other)`), in the same
/// order, so the same bits. The x step runs the two pairs of corners in two lanes (value)
/// and four (both derivatives), the y step is scalar. `None` unless both `|x| < 2^23`.
#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
#[inline(always)]
pub(crate) fn noise2_grad_sse2(p: &[u8; 512], p2: &[u8; 512], period: [u32; 2], x: [f32; 2]) -> Option<[f32; 3]> {
    use core::arch::x86_64::*;
    // SAFETY: SSE2 is part of every x86-64 target (checked by the `cfg`); the intrinsics
    // touch registers only. Lanes 2 and 3 are zeros.
    let v = unsafe { _mm_unpacklo_ps(_mm_set_ss(x[0]), _mm_set_ss(x[1])) };
    let (fi, f0) = split_sse2(v)?;
    let [[x0, x1], [y0, y1]] = [wrap(fi[0], period[0]), wrap(fi[1], period[1])].map(|a| a.map(|v| v as u8 as usize));
    let (pa, pb) = (p[x0] as usize, p[x1] as usize);
    // The corner hashes in `bilinear`'s order (`P[u8] + u8 <= 510`: in bounds).
    let h = [p2[pa + y0], p2[pb + y0], p2[pa + y1], p2[pb + y1]].map(|h| (h & 15) as usize);
    let (gx, gy) = (&GRAD_XY[0], &GRAD_XY[1]);
    // SAFETY: as above.
    unsafe {
        let hash = _mm_set_epi32(h[3] as i32, h[2] as i32, h[1] as i32, h[0] as i32);
        let f1 = _mm_sub_ps(f0, _mm_set1_ps(1.0));
        let x01 = _mm_unpacklo_ps(f0, f1); // [x0, x1, y0, y1]
        let dx = _mm_movelh_ps(x01, x01); // [x0, x1, x0, x1]
        let dy = _mm_shuffle_ps::<0b1111_1010>(x01, x01); // [y0, y0, y1, y1]
        let c = grad_sse2(hash, dx, dy, _mm_setzero_ps());
        // The fade and its derivative t*t*(t*(t*30-60)+30) of both fractions at once.
        let t = f0;
        let tt = _mm_mul_ps(t, t);
        let mid = _mm_add_ps(
            _mm_mul_ps(t, _mm_sub_ps(_mm_mul_ps(t, _mm_set1_ps(6.0)), _mm_set1_ps(15.0))),
            _mm_set1_ps(10.0),
        );
        let w = _mm_mul_ps(_mm_mul_ps(tt, t), mid);
        let mid1 = _mm_add_ps(
            _mm_mul_ps(t, _mm_sub_ps(_mm_mul_ps(t, _mm_set1_ps(30.0)), _mm_set1_ps(60.0))),
            _mm_set1_ps(30.0),
        );
        let dw = _mm_mul_ps(tt, mid1);
        // x: near corners (c0, c2), far ones (c1, c3); the derivatives as [d/dx of both,
        // d/dy of both]; the x weight's derivative is dw.x for d/dx and +0 for d/dy.
        let a = _mm_shuffle_ps::<0b10_00_10_00>(c, c);
        let b = _mm_shuffle_ps::<0b11_01_11_01>(c, c);
        let dv = _mm_sub_ps(b, a); // [dv01, dv23, dv01, dv23]
        let wx = _mm_shuffle_ps::<0>(w, w);
        let lv = _mm_add_ps(a, _mm_mul_ps(wx, dv)); // [l01, l23, ..]
        let ga = _mm_set_ps(gy[h[2]], gy[h[0]], gx[h[2]], gx[h[0]]);
        let gb = _mm_set_ps(gy[h[3]], gy[h[1]], gx[h[3]], gx[h[1]]);
        let tdx = _mm_movelh_ps(_mm_shuffle_ps::<0>(dw, dw), _mm_setzero_ps()); // [dw.x, dw.x, 0, 0]
        let ld = _mm_add_ps(_mm_add_ps(ga, _mm_mul_ps(tdx, dv)), _mm_mul_ps(wx, _mm_sub_ps(gb, ga)));
        // y, scalar: a = (l01, d/dx, d/dy), b = (l23, ...); the y weight's derivative is +0
        // for d/dx and dw.y for d/dy.
        let lane = |v: __m128, i: i32| -> f32 {
            let s = match i {
                0 => v,
                1 => _mm_shuffle_ps::<0b01_01_01_01>(v, v),
                2 => _mm_shuffle_ps::<0b10_10_10_10>(v, v),
                _ => _mm_shuffle_ps::<0b11_11_11_11>(v, v),
            };
            _mm_cvtss_f32(s)
        };
        let (av, bv) = (lane(lv, 0), lane(lv, 1));
        let (adx, bdx, ady, bdy) = (lane(ld, 0), lane(ld, 1), lane(ld, 2), lane(ld, 3));
        let (wy, dwy) = (lane(w, 1), lane(dw, 1));
        let dv = bv - av;
        Some([av + wy * dv, (adx + 0.0 * dv) + wy * (bdx - adx), (ady + dwy * dv) + wy * (bdy - ady)])
    }
}

/// The corner half of [`improved3_sse2`] from the fractions in lanes 0..3 of `f0`: the
/// corners by `grad` of their hashes `P[n]`.
#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
#[inline(always)]
fn corners_sse2(p: &[u8; 512], cells: [[usize; 2]; 3], f0: core::arch::x86_64::__m128) -> f32 {
    use core::arch::x86_64::*;
    interpolate_sse2(p, cells, f0, |n, [dx, dy, dz0, dz1]| {
        let h = |k: usize| p[n[k]] as i32;
        // SAFETY: SSE2 is part of every x86-64 target (checked by the `cfg`); the
        // intrinsics touch registers only.
        let (lo_h, hi_h) = unsafe { (_mm_set_epi32(h(3), h(2), h(1), h(0)), _mm_set_epi32(h(7), h(6), h(5), h(4))) };
        (grad_sse2(lo_h, dx, dy, dz0), grad_sse2(hi_h, dx, dy, dz1))
    })
}

/// The corners `GP[n] . d` of the expanded-table walk, corners 0..4 and 4..8 as two
/// vectors, from the corner indices `n` and the offsets `[dx, dy, dz0, dz1]` of
/// [`interpolate_sse2`]: per corner one 4-byte load, the entry's three bytes and the next
/// one's first (every `n <= 510`, so the load stays in the table's 1,536 bytes), each
/// component sign-extended by two shifts and converted (exactly -1, +0 or 1, as `noise::dot_i8`'s
/// `i8 as f32`), then `gx * dx + gy * dy`, plus `gz * dz`, never fused.
#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
#[inline(always)]
fn expanded_corners_sse2(
    gp: &[[i8; 3]; 512],
    n: [usize; 8],
    d: [core::arch::x86_64::__m128; 4],
) -> (core::arch::x86_64::__m128, core::arch::x86_64::__m128) {
    use core::arch::x86_64::*;
    let [dx, dy, dz0, dz1] = d;
    let bytes = gp.as_flattened();
    let entry = |k: usize| {
        let i = 3 * n[k];
        let e: &[i8; 4] = bytes[i..i + 4].try_into().expect("four bytes");
        // SAFETY: SSE2 is part of every x86-64 target (checked by the `cfg`); the load
        // reads the four bytes of `e` (no alignment needed).
        unsafe { _mm_loadu_si32(e.as_ptr().cast()) }
    };
    // SAFETY: as above; the intrinsics touch registers only.
    unsafe {
        let four = |k: usize| {
            _mm_unpacklo_epi64(
                _mm_unpacklo_epi32(entry(k), entry(k + 1)),
                _mm_unpacklo_epi32(entry(k + 2), entry(k + 3)),
            )
        };
        let dot = |w: __m128i, dz: __m128| {
            let gx = _mm_cvtepi32_ps(_mm_srai_epi32::<24>(_mm_slli_epi32::<24>(w)));
            let gy = _mm_cvtepi32_ps(_mm_srai_epi32::<24>(_mm_slli_epi32::<16>(w)));
            let gz = _mm_cvtepi32_ps(_mm_srai_epi32::<24>(_mm_slli_epi32::<8>(w)));
            _mm_add_ps(_mm_add_ps(_mm_mul_ps(gx, dx), _mm_mul_ps(gy, dy)), _mm_mul_ps(gz, dz))
        };
        (dot(four(0), dz0), dot(four(4), dz1))
    }
}

/// The walk around the wrapped `cells` with the fractions in lanes 0..3 of `f0`: the
/// corner indices `n` ([`crate::lattice::corner_indices`]' order, each `P[u8] + u8 <= 510`),
/// then `corners(n, [dx, dy, dz0, dz1])`, the eight corner values as two vectors (corners
/// 0..4 at `z` offset `dz0`, 4..8 at `dz1`), then the quintic fades and the reference's
/// x, y, z interpolation, 4, 2 and 1 lanes wide.
#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
#[inline(always)]
fn interpolate_sse2(
    p: &[u8; 512],
    cells: [[usize; 2]; 3],
    f0: core::arch::x86_64::__m128,
    corners: impl FnOnce(
        [usize; 8],
        [core::arch::x86_64::__m128; 4],
    ) -> (core::arch::x86_64::__m128, core::arch::x86_64::__m128),
) -> f32 {
    use core::arch::x86_64::*;
    // Every cell is below its period (at most 256), so `u8` indices keep each lookup,
    // `P[u8] + u8 <= 510`, in bounds without a mask.
    // [`corner_indices`]' lookups in its order, and the last one.
    let [[x0, x1], [y0, y1], [z0, z1]] = cells.map(|a| a.map(|v| v as u8 as usize));
    let at = |i: usize| p[i] as usize;
    let (pa, pb) = (at(x0), at(x1));
    let (a0, a1, b0, b1) = (at(pa + y0), at(pa + y1), at(pb + y0), at(pb + y1));
    let n = [a0 + z0, b0 + z0, a1 + z0, b1 + z0, a0 + z1, b0 + z1, a1 + z1, b1 + z1];
    // SAFETY: SSE2 is part of every x86-64 target (checked by the `cfg`); the intrinsics
    // touch registers only.
    unsafe {
        // The fractions less one, lane-wise (the far corners' offsets).
        let f1 = _mm_sub_ps(f0, _mm_set1_ps(1.0));
        // Corner k is the far one along x if bit 0 of k is set, along y if bit 1.
        let x01 = _mm_unpacklo_ps(f0, f1); // [x0, x1, y0, y1]
        let dx = _mm_movelh_ps(x01, x01); // [x0, x1, x0, x1]
        let dy = _mm_shuffle_ps::<0b1111_1010>(x01, x01); // [y0, y0, y1, y1]
        let dz0 = _mm_shuffle_ps::<0b1010_1010>(f0, f0);
        let dz1 = _mm_shuffle_ps::<0b1010_1010>(f1, f1);
        let (lo, hi) = corners(n, [dx, dy, dz0, dz1]);
        // The quintic fade of the three fractions at once: t*t*t*(t*(t*6-15)+10).
        let t = f0;
        let inner = _mm_sub_ps(_mm_mul_ps(t, _mm_set1_ps(6.0)), _mm_set1_ps(15.0));
        let mid = _mm_add_ps(_mm_mul_ps(t, inner), _mm_set1_ps(10.0));
        let w = _mm_mul_ps(_mm_mul_ps(_mm_mul_ps(t, t), t), mid);
        let lerp = |t: __m128, a: __m128, b: __m128| _mm_add_ps(a, _mm_mul_ps(t, _mm_sub_ps(b, a)));
        // x: (c0, c1), (c2, c3), (c4, c5), (c6, c7).
        let a = _mm_shuffle_ps::<0b10_00_10_00>(lo, hi);
        let b = _mm_shuffle_ps::<0b11_01_11_01>(lo, hi);
        let lx = lerp(_mm_shuffle_ps::<0>(w, w), a, b); // [l01, l23, l45, l67]
        // y: (l01, l23), (l45, l67).
        let a = _mm_shuffle_ps::<0b00_00_10_00>(lx, lx);
        let b = _mm_shuffle_ps::<0b00_00_11_01>(lx, lx);
        let ly = lerp(_mm_shuffle_ps::<0b01_01_01_01>(w, w), a, b); // [near z, far z, _, _]
        // z.
        let a = _mm_cvtss_f32(ly);
        let b = _mm_cvtss_f32(_mm_shuffle_ps::<0b01_01_01_01>(ly, ly));
        let wz = _mm_cvtss_f32(_mm_shuffle_ps::<0b10_10_10_10>(w, w));
        a + wz * (b - a)
    }
}

/// The reference `grad` on four lanes: `u = h < 8 ? x : y`, `v = h < 4 ? y : (h == 12 ||
/// h == 14 ? x : z)`, `(h & 1 ? -u : u) + (h & 2 ? -v : v)`, the negations as sign-bit
/// flips (the bits of `-u`, as `Real::neg_if`).
#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
#[inline(always)]
fn grad_sse2(
    hash: core::arch::x86_64::__m128i,
    x: core::arch::x86_64::__m128,
    y: core::arch::x86_64::__m128,
    z: core::arch::x86_64::__m128,
) -> core::arch::x86_64::__m128 {
    use core::arch::x86_64::*;
    // SAFETY: as in `improved3_sse2`.
    unsafe {
        let h = _mm_and_si128(hash, _mm_set1_epi32(15));
        let sel = |m: __m128i, a: __m128, b: __m128| {
            let m = _mm_castsi128_ps(m);
            _mm_or_ps(_mm_and_ps(m, a), _mm_andnot_ps(m, b))
        };
        let u = sel(_mm_cmplt_epi32(h, _mm_set1_epi32(8)), x, y);
        let x_or_z = sel(_mm_cmpeq_epi32(_mm_and_si128(h, _mm_set1_epi32(13)), _mm_set1_epi32(12)), x, z);
        let v = sel(_mm_cmplt_epi32(h, _mm_set1_epi32(4)), y, x_or_z);
        let su = _mm_castsi128_ps(_mm_slli_epi32::<31>(h));
        let sv = _mm_castsi128_ps(_mm_and_si128(_mm_slli_epi32::<30>(h), _mm_set1_epi32(i32::MIN)));
        _mm_add_ps(_mm_xor_ps(u, su), _mm_xor_ps(v, sv))
    }
}
