//! The [`super::Isa::Avx2Loads`] kernel for period 256 on every axis used (Perlin's noise
//! and every seeded one), 3-D and 2-D points: AVX2 arithmetic written with intrinsics, the
//! table reads as scalar loads.
//!
//! A chunk of 8 points goes in two halves. The first (`axes`, `hash3` / `hash2`) splits
//! the cells (`floor`, exact, sign of zero included; its truncation; `v - floor(v)`) and
//! walks the pair table (`Kernel::pp`, and `Kernel::pq` in 2-D) with scalar loads, 7 a
//! point (3 in 2-D), into memory. The second (`shade3` / `shade2`) is vector arithmetic:
//! [`super::grad_select`] as blends and sign flips, the fade and the interpolation as the
//! scalar walk's multiplies and adds in its order, never fused. `run` hashes each chunk
//! while it shades the one before, so the integer units' loads and the vector units'
//! arithmetic overlap: on an AMD Zen 3 that is 1.2-1.4x the 8-lane gathers of
//! [`super::Isa::Avx2`] in 3-D and 1.3-1.4x in 2-D (`docs/BENCHMARKS.md`). A lane outside
//! `|x| < 2^31` (huge, infinite, NaN) is redone by the scalar function, as in the portable
//! kernel. `tests/batch.rs` holds this kernel to `Noise::noise` and `Noise::noise2` bit
//! for bit.
//!
//! (The shading half must be inlined into `run`'s loop: called, it spills its registers
//! and the kernel loses a fifth of its speed. So each half has one call site, and the last,
//! partial chunk goes through the same loop, read from a padded copy.)

use core::arch::x86_64::*;

use super::{Input, Kernel};

/// Points a vector holds.
const W: usize = 8;

/// One axis of 8 points: the cell modulo 256, the fraction, and the lanes with `|x| < 2^31`
/// (all ones) that this path computes exactly.
#[target_feature(enable = "avx2")]
#[inline]
fn axis(v: __m256) -> (__m256i, __m256, __m256) {
    let fl = _mm256_floor_ps(v);
    let f = _mm256_sub_ps(v, fl);
    // For |v| < 2^31 the truncation of the floor is the cell; other lanes are redone.
    let cell = _mm256_and_si256(_mm256_cvttps_epi32(fl), _mm256_set1_epi32(255));
    let magnitude = _mm256_andnot_ps(_mm256_set1_ps(-0.0), v);
    let ok = _mm256_cmp_ps::<_CMP_LT_OQ>(magnitude, _mm256_set1_ps(2_147_483_648.0));
    (cell, f, ok)
}

/// `t*t*t*(t*(t*6 - 15) + 10)` in the scalar's order (`Fade::Quintic`).
#[target_feature(enable = "avx2")]
#[inline]
fn fade(t: __m256) -> __m256 {
    let inner = _mm256_sub_ps(_mm256_mul_ps(t, _mm256_set1_ps(6.0)), _mm256_set1_ps(15.0));
    let poly = _mm256_add_ps(_mm256_mul_ps(t, inner), _mm256_set1_ps(10.0));
    _mm256_mul_ps(_mm256_mul_ps(_mm256_mul_ps(t, t), t), poly)
}

/// `a + t*(b - a)`.
#[target_feature(enable = "avx2")]
#[inline]
fn lerp(t: __m256, a: __m256, b: __m256) -> __m256 {
    _mm256_add_ps(a, _mm256_mul_ps(t, _mm256_sub_ps(b, a)))
}

/// `v` selects `y` where `h & 15 < 4` and `x` where it is 12 or 14: a 16-entry byte table
/// for `vpshufb` (in both 128-bit halves), bit 7 set where `v` is one of those two rather
/// than `z`.
const V_NOT_Z: __m256i = {
    let mut t = [0i8; 32];
    let mut h = 0;
    while h < 16 {
        if h < 4 || h == 12 || h == 14 {
            t[h] = i8::MIN;
            t[h + 16] = i8::MIN;
        }
        h += 1;
    }
    // SAFETY: 32 bytes as a 256-bit vector; every bit pattern is a valid `__m256i`.
    unsafe { core::mem::transmute::<[i8; 32], __m256i>(t) }
};

/// [`super::grad_select`] lane-wise on hashes whose low 4 bits are the slot (bits above
/// them are ignored): `u` is `x` below 8 and `y` above; `v` is `y` below 4, `x` at 12 and
/// 14, `z` otherwise; bit 0 negates `u`, bit 1 `v`.
#[target_feature(enable = "avx2")]
#[inline]
fn grad(h: __m256i, x: __m256, y: __m256, z: __m256) -> __m256 {
    // Bit 3 in the sign bit, which is what `blendv` reads.
    let bit3 = _mm256_castsi256_ps(_mm256_slli_epi32::<28>(h));
    let u = _mm256_blendv_ps(x, y, bit3);
    let y_or_x = _mm256_blendv_ps(y, x, bit3);
    let not_z = _mm256_shuffle_epi8(V_NOT_Z, _mm256_and_si256(h, _mm256_set1_epi32(15)));
    let v = _mm256_blendv_ps(z, y_or_x, _mm256_castsi256_ps(_mm256_slli_epi32::<24>(not_z)));
    let neg_u = _mm256_castsi256_ps(_mm256_slli_epi32::<31>(h));
    let neg_v = _mm256_castsi256_ps(_mm256_and_si256(_mm256_slli_epi32::<30>(h), _mm256_set1_epi32(i32::MIN)));
    _mm256_add_ps(_mm256_xor_ps(u, neg_u), _mm256_xor_ps(v, neg_v))
}

/// The x, y and z of 8 points stored `[x, y, z]` one after another (24 floats at `p`).
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn deinterleave3(p: *const f32) -> (__m256, __m256, __m256) {
    // SAFETY: the caller gives 24 readable floats.
    let (m0, m1, m2) = unsafe { (_mm256_loadu_ps(p), _mm256_loadu_ps(p.add(8)), _mm256_loadu_ps(p.add(16))) };
    // x sits at 0, 3, 6 of m0, 1, 4, 7 of m1 and 2, 5 of m2; y and z one and two later.
    let x = _mm256_blend_ps::<0b0010_0100>(_mm256_blend_ps::<0b1001_0010>(m0, m1), m2);
    let y = _mm256_blend_ps::<0b0100_1001>(_mm256_blend_ps::<0b0010_0100>(m0, m1), m2);
    let z = _mm256_blend_ps::<0b1001_0010>(_mm256_blend_ps::<0b0100_1001>(m0, m1), m2);
    let order = |a: __m256, i: [i32; 8]| {
        _mm256_permutevar8x32_ps(a, _mm256_setr_epi32(i[0], i[1], i[2], i[3], i[4], i[5], i[6], i[7]))
    };
    (order(x, [0, 3, 6, 1, 4, 7, 2, 5]), order(y, [1, 4, 7, 2, 5, 0, 3, 6]), order(z, [2, 5, 0, 3, 6, 1, 4, 7]))
}

/// The x and y of 8 points stored `[x, y]` one after another (16 floats at `p`).
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn deinterleave2(p: *const f32) -> (__m256, __m256) {
    // SAFETY: the caller gives 16 readable floats.
    let (m0, m1) = unsafe { (_mm256_loadu_ps(p), _mm256_loadu_ps(p.add(8))) };
    // Within each 128-bit half: [x y x y] [x y x y] -> x x x x, y y y y, then the halves in order.
    let x = _mm256_shuffle_ps::<0b10_00_10_00>(m0, m1);
    let y = _mm256_shuffle_ps::<0b11_01_11_01>(m0, m1);
    let halves = |a: __m256| _mm256_castpd_ps(_mm256_permute4x64_pd::<0b11_01_10_00>(_mm256_castps_pd(a)));
    (halves(x), halves(y))
}

/// Cells, as the scalar hashing reads them: x, y and z rows of 8 lanes.
type Cells = [[u32; W]; 3];

/// The corner hashes of a chunk as pair-table entries, rows of 8 lanes (3-D: the corners
/// `(0, 4)`, `(1, 5)`, `(2, 6)`, `(3, 7)`, the near z face in the low byte; 2-D: `(0, 2)`,
/// `(1, 3)`, the near y in the low byte).
type Hashes = [[u32; W]; 4];

/// The 3-D corner hashes of 8 points from their cells: the pair-table walk, 7 scalar loads
/// a point, on the integer units while the vector units shade the chunk before.
#[inline(always)]
fn hash3(pp: &[u32; 512], c: &Cells, h: &mut Hashes) {
    for l in 0..W {
        // SAFETY: cells and table bytes are below 256, so every index is below 511.
        let t = |i: u32| unsafe { *pp.get_unchecked(i as usize) };
        let a = t(c[0][l]);
        let ra = t((a & 255) + c[1][l]);
        let rb = t((a >> 8) + c[1][l]);
        let z = c[2][l];
        h[0][l] = t((ra & 255) + z);
        h[1][l] = t((rb & 255) + z);
        h[2][l] = t((ra >> 8) + z);
        h[3][l] = t((rb >> 8) + z);
    }
}

/// The 2-D corner hashes of 8 points from their cells: `pp[x]`, then two `pq` pairs, 3
/// scalar loads a point.
#[inline(always)]
fn hash2(pp: &[u32; 512], pq: &[u32; 512], c: &Cells, h: &mut Hashes) {
    for l in 0..W {
        // SAFETY: cells and table bytes are below 256, so every index is below 511.
        let a = unsafe { *pp.get_unchecked(c[0][l] as usize) };
        let t = |i: u32| unsafe { *pq.get_unchecked(i as usize) };
        h[0][l] = t((a & 255) + c[1][l]);
        h[1][l] = t((a >> 8) + c[1][l]);
    }
}

/// A chunk between its two halves: the fractions, and the lanes computed exactly (bit `l`
/// set when lane `l` is).
#[derive(Clone, Copy)]
struct Axes {
    f: [__m256; 3],
    ok: i32,
}

/// The first half of a chunk: its cells into `cells`, its fractions and exact lanes (`D`
/// axes: 3, or 2 for the `z = 0` face, `z` unread).
#[target_feature(enable = "avx2")]
#[inline]
fn axes<const D: usize>(x: __m256, y: __m256, z: __m256, cells: &mut Cells) -> Axes {
    let (cx, x0, okx) = axis(x);
    let (cy, y0, oky) = axis(y);
    // SAFETY: each row of `cells` is 8 u32s.
    unsafe {
        _mm256_storeu_si256(cells[0].as_mut_ptr().cast(), cx);
        _mm256_storeu_si256(cells[1].as_mut_ptr().cast(), cy);
    }
    let ok = _mm256_and_ps(okx, oky);
    if D == 3 {
        let (cz, z0, okz) = axis(z);
        // SAFETY: as above.
        unsafe { _mm256_storeu_si256(cells[2].as_mut_ptr().cast(), cz) };
        Axes { f: [x0, y0, z0], ok: _mm256_movemask_ps(_mm256_and_ps(ok, okz)) }
    } else {
        Axes { f: [x0, y0, _mm256_setzero_ps()], ok: _mm256_movemask_ps(ok) }
    }
}

/// The second half of a 3-D chunk: the eight corners' `grad` and the trilinear
/// interpolation in the reference's nesting (x innermost, then y, then z).
#[target_feature(enable = "avx2")]
#[inline]
fn shade3(a: &Axes, h: &Hashes) -> __m256 {
    let [x0, y0, z0] = a.f;
    let one = _mm256_set1_ps(1.0);
    let (x1, y1, z1) = (_mm256_sub_ps(x0, one), _mm256_sub_ps(y0, one), _mm256_sub_ps(z0, one));
    let (wx, wy, wz) = (fade(x0), fade(y0), fade(z0));
    // SAFETY: each row of `h` is 8 u32s.
    let row = |r: &[u32; W]| unsafe { _mm256_loadu_si256(r.as_ptr().cast()) };
    let (h04, h15, h26, h37) = (row(&h[0]), row(&h[1]), row(&h[2]), row(&h[3]));
    // `grad` reads the low 4 bits: the near corner's byte needs no mask.
    let far = |h: __m256i| _mm256_srli_epi32::<8>(h);
    let x00 = lerp(wx, grad(h04, x0, y0, z0), grad(h15, x1, y0, z0));
    let x01 = lerp(wx, grad(far(h04), x0, y0, z1), grad(far(h15), x1, y0, z1));
    let x10 = lerp(wx, grad(h26, x0, y1, z0), grad(h37, x1, y1, z0));
    let x11 = lerp(wx, grad(far(h26), x0, y1, z1), grad(far(h37), x1, y1, z1));
    lerp(wz, lerp(wy, x00, x10), lerp(wy, x01, x11))
}

/// The second half of a 2-D chunk: four corners' `grad` at `z = +0` and the bilinear
/// interpolation (x, then y), as `super::chunk2` does.
#[target_feature(enable = "avx2")]
#[inline]
fn shade2(a: &Axes, h: &Hashes) -> __m256 {
    let [x0, y0, z] = a.f;
    let one = _mm256_set1_ps(1.0);
    let (x1, y1) = (_mm256_sub_ps(x0, one), _mm256_sub_ps(y0, one));
    let (wx, wy) = (fade(x0), fade(y0));
    // SAFETY: each row of `h` is 8 u32s.
    let row = |r: &[u32; W]| unsafe { _mm256_loadu_si256(r.as_ptr().cast()) };
    let (h02, h13) = (row(&h[0]), row(&h[1]));
    let far = |h: __m256i| _mm256_srli_epi32::<8>(h);
    let near_y = lerp(wx, grad(h02, x0, y0, z), grad(h13, x1, y0, z));
    let far_y = lerp(wx, grad(far(h02), x0, y1, z), grad(far(h13), x1, y1, z));
    lerp(wy, near_y, far_y)
}

/// Every point of `input` into `out` (same length), 8 at a time, each chunk hashed while
/// the one before is shaded; a last, partial chunk padded with zeros.
///
/// # Safety
/// The processor has AVX2, and every period of the axes used is 256 (`k.pairs`).
#[target_feature(enable = "avx2")]
pub(super) unsafe fn run(k: &Kernel, input: Input, out: &mut [f32]) {
    match input {
        Input::Aos2(_) => run_dim::<2>(k, input, out),
        _ => run_dim::<3>(k, input, out),
    }
}

/// The coordinates of the 8 points from `start` (`start + 8 <= n`).
#[target_feature(enable = "avx2")]
#[inline]
fn load(input: Input, start: usize) -> (__m256, __m256, __m256) {
    let n = match input {
        Input::Aos(p) => p.len(),
        Input::Aos2(p) => p.len(),
        Input::Soa(xs, ..) => xs.len(),
    };
    assert!(start + W <= n);
    // SAFETY: every input holds `n` points, so the 8 from `start` are readable.
    unsafe {
        match input {
            Input::Aos(p) => deinterleave3(p[start..].as_ptr().cast()),
            Input::Aos2(p) => {
                let (x, y) = deinterleave2(p[start..].as_ptr().cast());
                (x, y, _mm256_setzero_ps())
            }
            Input::Soa(xs, ys, zs) => {
                let at = |s: &[f32]| _mm256_loadu_ps(s[start..].as_ptr());
                (at(xs), at(ys), at(zs))
            }
        }
    }
}

/// The corner hashes of a chunk (`D` axes) from its cells.
#[inline(always)]
fn hash<const D: usize>(k: &Kernel, c: &Cells, h: &mut Hashes) {
    if D == 3 { hash3(&k.pp, c, h) } else { hash2(&k.pp, &k.pq, c, h) }
}

/// The value of a chunk (`D` axes) from its fractions and hashes.
#[target_feature(enable = "avx2")]
#[inline]
fn shade<const D: usize>(a: &Axes, h: &Hashes) -> __m256 {
    if D == 3 { shade3(a, h) } else { shade2(a, h) }
}

#[target_feature(enable = "avx2")]
#[inline]
fn run_dim<const D: usize>(k: &Kernel, input: Input, out: &mut [f32]) {
    let n = out.len();
    if n == 0 {
        return;
    }
    let full = n - n % W;
    // A last, partial chunk is read from a copy padded with zeros.
    let mut padded = [[0.0f32; 3]; W];
    for (l, p) in padded.iter_mut().enumerate().take(n - full) {
        *p = input.point(full + l);
    }
    let coordinates = |start: usize| {
        if start < full {
            load(input, start)
        } else {
            // SAFETY: `padded` is 24 floats.
            unsafe { deinterleave3(padded.as_ptr().cast()) }
        }
    };
    let mut cells = [[0u32; W]; 3];
    // The hashes of the chunk being shaded and of the next one.
    let mut h = [[[0u32; W]; 4]; 2];
    let (x, y, z) = coordinates(0);
    let mut cur = axes::<D>(x, y, z, &mut cells);
    hash::<D>(k, &cells, &mut h[0]);
    let mut which = 0;
    for start in (0..n).step_by(W) {
        let mut next = cur;
        if start + W < n {
            let (x, y, z) = coordinates(start + W);
            next = axes::<D>(x, y, z, &mut cells);
            hash::<D>(k, &cells, &mut h[1 - which]);
        }
        let v = shade::<D>(&cur, &h[which]);
        let lanes = W.min(n - start);
        let o = &mut out[start..start + lanes];
        if lanes == W {
            // SAFETY: `o` is 8 floats.
            unsafe { _mm256_storeu_ps(o.as_mut_ptr(), v) };
        } else {
            let mut t = [0.0f32; W];
            // SAFETY: `t` is 8 floats.
            unsafe { _mm256_storeu_ps(t.as_mut_ptr(), v) };
            o.copy_from_slice(&t[..lanes]);
        }
        // Padding lanes count as exact.
        let ok = cur.ok | !((1 << lanes) - 1);
        if ok != -1 {
            super::redo(k, input, start, ok as u32 as u64, o);
        }
        cur = next;
        which = 1 - which;
    }
}
