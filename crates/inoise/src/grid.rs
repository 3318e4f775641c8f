//! Grid fills: Improved Noise (f32 profile) at the points of a regular 2-D or 3-D grid,
//! bit-identical to [`Noise::noise2`] / [`Noise::noise`] at each point.
//!
//! Point `(i, j[, k])` is `origin + [i, j, k] as f32 * step`, each coordinate
//! `origin[a] + (i as f32) * step[a]` in f32 (what the GPU grid kernels compute), so a
//! column's x, and with it its cell, fraction and fade weight, is the same in every row:
//! they are computed once per column (`lattice::Axis::of`, exact at every magnitude, NaN and
//! infinities included), and a row's y (and z) once per row. A run of neighbouring
//! columns in the same x cell shares every corner hash of the row, so the hashing is
//! done once per run with scalar table reads and the hashes are broadcast over the run;
//! the per-point loop is then plain f32 arithmetic (the scalar walk's corner offsets,
//! `grad` and lerps, in its order, never fused), which the compiler vectorises at the
//! width of the kernel copy ([`Isa`]). No gathers, so the speed does not depend on the
//! processor's gather unit. Columns are processed in tiles of [`TILE`] on the stack
//! (no allocation; `no_std`). A grid whose x step is at least [`SPARSE_STEP`] in magnitude
//! (at most about two columns a cell) goes through the batch kernel instead, a tile of
//! points at a time.
//!
//! ```
//! use inoise::{Noise, fill_grid_2d};
//! let mut out = [0.0f32; 6];
//! fill_grid_2d(&Noise::PERLIN, [0.25, -1.5], [0.5, 0.75], [3, 2], &mut out).unwrap();
//! let y = -1.5f32 + 1.0 * 0.75;
//! assert_eq!(out[3 + 2].to_bits(), Noise::PERLIN.noise2([0.25f32 + 2.0 * 0.5, y]).to_bits());
//! assert!(fill_grid_2d(&Noise::PERLIN, [0.0; 2], [1.0; 2], [3, 2], &mut [0.0; 5]).is_err());
//! ```

#![allow(clippy::needless_range_loop, reason = "column-wise loops index several arrays by the same column")]

use crate::batch::{self, Isa, grad_select};
use crate::lattice::{Axis, Lerp};
use crate::noise::{Fade, Noise};

/// Columns per tile: the column data and the row's hashes live in `[_; TILE]` arrays.
pub const TILE: usize = 256;

/// Points per task (about) of the `_par` fills: each task fills whole rows.
#[cfg(feature = "rayon")]
pub const PAR_POINTS: usize = 16 * 1024;

/// A grid fill's output does not fit its size; nothing was written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GridError {
    /// The number of points (`w * h`, or `w * h * d`) overflows `usize`.
    TooLarge {
        /// The size asked for (`d = 1` for a 2-D grid).
        size: [usize; 3],
    },
    /// The output slice's length is not the number of points.
    Length {
        /// Points in the grid.
        points: usize,
        /// Length of the output slice.
        output: usize,
    },
}

impl core::fmt::Display for GridError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            GridError::TooLarge { size: [w, h, d] } => {
                write!(f, "grid {w} x {h} x {d} has more points than a usize can count")
            }
            GridError::Length { points, output } => {
                write!(f, "grid length mismatch: {points} points, {output} output slots")
            }
        }
    }
}

impl core::error::Error for GridError {}

/// The number of points of `size`, checked against `out`.
fn points(size: [usize; 3], out: usize) -> Result<usize, GridError> {
    let n = size[0].checked_mul(size[1]).and_then(|n| n.checked_mul(size[2])).ok_or(GridError::TooLarge { size })?;
    if n != out {
        return Err(GridError::Length { points: n, output: out });
    }
    Ok(n)
}

/// 2-D Improved Noise (f32 profile) over a `size[0] x size[1]` grid, row by row:
/// `out[j * w + i]` gets the bits of
/// `noise.noise2([origin[0] + (i as f32) * step[0], origin[1] + (j as f32) * step[1]])`.
///
/// Returns [`GridError`] without writing anything if `out.len() != w * h` or `w * h`
/// overflows.
pub fn fill_grid_2d(
    noise: &Noise,
    origin: [f32; 2],
    step: [f32; 2],
    size: [usize; 2],
    out: &mut [f32],
) -> Result<(), GridError> {
    fill_grid_2d_with(Isa::best(), noise, origin, step, size, out)
}

/// 3-D Improved Noise (f32 profile) over a `size[0] x size[1] x size[2]` grid, x fastest:
/// `out[(k * h + j) * w + i]` gets the bits of `noise.noise([origin[0] + (i as f32) *
/// step[0], origin[1] + (j as f32) * step[1], origin[2] + (k as f32) * step[2]])`.
///
/// Returns [`GridError`] without writing anything if `out.len() != w * h * d` or the
/// product overflows.
pub fn fill_grid_3d(
    noise: &Noise,
    origin: [f32; 3],
    step: [f32; 3],
    size: [usize; 3],
    out: &mut [f32],
) -> Result<(), GridError> {
    fill_grid_3d_with(Isa::best(), noise, origin, step, size, out)
}

/// [`fill_grid_2d`] with a chosen kernel copy (for testing and benchmarking each): `isa`
/// if the processor can run it, otherwise the best one below it that it can. Same bits.
pub fn fill_grid_2d_with(
    isa: Isa,
    noise: &Noise,
    origin: [f32; 2],
    step: [f32; 2],
    size: [usize; 2],
    out: &mut [f32],
) -> Result<(), GridError> {
    points([size[0], size[1], 1], out.len())?;
    let g = Grid::new(noise, [origin[0], origin[1], 0.0], [step[0], step[1], 0.0], [size[0], size[1], 1]);
    dispatch::<false>(isa, &g, 0, out);
    Ok(())
}

/// [`fill_grid_3d`] with a chosen kernel copy: `isa` if the processor can run it,
/// otherwise the best one below it that it can. Same bits.
pub fn fill_grid_3d_with(
    isa: Isa,
    noise: &Noise,
    origin: [f32; 3],
    step: [f32; 3],
    size: [usize; 3],
    out: &mut [f32],
) -> Result<(), GridError> {
    points(size, out.len())?;
    let g = Grid::new(noise, origin, step, size);
    dispatch::<true>(isa, &g, 0, out);
    Ok(())
}

/// [`fill_grid_2d`] on rayon's thread pool, whole rows per task (about [`PAR_POINTS`]
/// points). Same bits.
#[cfg(feature = "rayon")]
pub fn fill_grid_2d_par(
    noise: &Noise,
    origin: [f32; 2],
    step: [f32; 2],
    size: [usize; 2],
    out: &mut [f32],
) -> Result<(), GridError> {
    points([size[0], size[1], 1], out.len())?;
    let g = Grid::new(noise, [origin[0], origin[1], 0.0], [step[0], step[1], 0.0], [size[0], size[1], 1]);
    par::<false>(&g, out);
    Ok(())
}

/// [`fill_grid_3d`] on rayon's thread pool, whole rows per task (about [`PAR_POINTS`]
/// points; a task may span slabs). Same bits.
#[cfg(feature = "rayon")]
pub fn fill_grid_3d_par(
    noise: &Noise,
    origin: [f32; 3],
    step: [f32; 3],
    size: [usize; 3],
    out: &mut [f32],
) -> Result<(), GridError> {
    points(size, out.len())?;
    let g = Grid::new(noise, origin, step, size);
    par::<true>(&g, out);
    Ok(())
}

#[cfg(feature = "rayon")]
fn par<const D3: bool>(g: &Grid, out: &mut [f32]) {
    use rayon::prelude::*;
    let w = g.size[0];
    if w == 0 || out.is_empty() {
        return;
    }
    let rows = PAR_POINTS.div_ceil(w).max(1);
    out.par_chunks_mut(rows * w).enumerate().for_each(|(t, o)| dispatch::<D3>(Isa::best(), g, t * rows, o));
}

/// What every row needs: the noise and the grid.
struct Grid<'a> {
    noise: &'a Noise,
    origin: [f32; 3],
    step: [f32; 3],
    size: [usize; 3],
}

impl<'a> Grid<'a> {
    fn new(noise: &'a Noise, origin: [f32; 3], step: [f32; 3], size: [usize; 3]) -> Self {
        Grid { noise, origin, step, size }
    }

    /// Coordinate `a` of index `i`: `origin[a] + (i as f32) * step[a]`.
    #[inline(always)]
    fn coord(&self, a: usize, i: usize) -> f32 {
        self.origin[a] + (i as f32) * self.step[a]
    }
}

/// The x step from which a grid is filled point by point (`by_points`): from about this
/// step on, too few columns share a cell for the per-run hashing to pay, and the batch
/// kernel, which hashes each point with its loads overlapped with the arithmetic, is
/// faster. Measured on an AMD Zen 3 (256 x 256 points, `docs/BENCHMARKS.md`): at step 0.4
/// the two tie in 2-D (284 and 293 M/s) and the batch is 1.15x in 3-D; at step 1.37 it is
/// 1.8x in 2-D and 2.0x in 3-D.
pub const SPARSE_STEP: f32 = 0.4;

fn dispatch<const D3: bool>(isa: Isa, g: &Grid, row0: usize, out: &mut [f32]) {
    // NaN steps take the column path, whose cell split is exact for every value.
    if g.step[0].abs() >= SPARSE_STEP {
        #[cfg(all(feature = "std", target_arch = "x86_64"))]
        if isa >= Isa::Avx512 && Isa::Avx512.available() {
            // SAFETY: the processor has AVX-512F, checked just above.
            unsafe { by_points_avx512::<D3>(isa, g, row0, out) };
            return;
        }
        #[cfg(all(feature = "std", target_arch = "x86_64"))]
        if isa >= Isa::Avx2Loads && Isa::Avx2.available() {
            // SAFETY: the processor has AVX2, checked just above.
            unsafe { by_points_avx2::<D3>(isa, g, row0, out) };
            return;
        }
        by_points::<D3>(isa, g, row0, out);
        return;
    }
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    if isa >= Isa::Avx512 && Isa::Avx512.available() {
        // SAFETY: the processor has AVX-512F, checked just above.
        unsafe { rows_avx512::<D3>(g, row0, out) };
        return;
    }
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    // No gathers here: both AVX2 copies are the one AVX2 build.
    if isa >= Isa::Avx2Loads && Isa::Avx2.available() {
        // SAFETY: the processor has AVX2, checked just above.
        unsafe { rows_avx2::<D3>(g, row0, out) };
        return;
    }
    let _ = isa;
    rows::<D3>(g, row0, out);
}

#[cfg(all(feature = "std", target_arch = "x86_64"))]
#[target_feature(enable = "avx2")]
fn rows_avx2<const D3: bool>(g: &Grid, row0: usize, out: &mut [f32]) {
    rows::<D3>(g, row0, out)
}

#[cfg(all(feature = "std", target_arch = "x86_64"))]
#[target_feature(enable = "avx512f")]
fn rows_avx512<const D3: bool>(g: &Grid, row0: usize, out: &mut [f32]) {
    rows::<D3>(g, row0, out)
}

#[cfg(all(feature = "std", target_arch = "x86_64"))]
#[target_feature(enable = "avx2")]
fn by_points_avx2<const D3: bool>(isa: Isa, g: &Grid, row0: usize, out: &mut [f32]) {
    by_points::<D3>(isa, g, row0, out)
}

#[cfg(all(feature = "std", target_arch = "x86_64"))]
#[target_feature(enable = "avx512f")]
fn by_points_avx512<const D3: bool>(isa: Isa, g: &Grid, row0: usize, out: &mut [f32]) {
    by_points::<D3>(isa, g, row0, out)
}

/// The rows from `row0` through the batch kernel: each tile's points, `origin + index *
/// step` in f32 as [`Grid::coord`] gives them ([`tile`]), into the batch kernel
/// ([`batch::Tiles`]), which returns `Noise::noise` (`Noise::noise2`) bits at each: the grid's
/// own. Compiled for AVX-512F and for AVX2 as well (`by_points_avx512`, `by_points_avx2`), so
/// that the points are built in vectors: 1.2x in 2-D and 3-D on an AMD Zen 5.
#[inline(always)]
fn by_points<const D3: bool>(isa: Isa, g: &Grid, row0: usize, out: &mut [f32]) {
    let [w, h, _] = g.size;
    if w == 0 || h == 0 {
        return;
    }
    let tiles = batch::Tiles::new(isa, g.noise, D3);
    for (r, o) in out.chunks_mut(w).enumerate() {
        let row = row0 + r;
        let (y, z) = (g.coord(1, row % h), g.coord(2, row / h));
        let mut i0 = 0;
        for o in o.chunks_mut(TILE) {
            let n = o.len();
            if D3 {
                let mut p = [[0.0f32; 3]; TILE];
                tile(g, i0, &mut p[..n], |x| [x, y, z]);
                tiles.noise3(&p[..n], o);
            } else {
                let mut p = [[0.0f32; 2]; TILE];
                tile(g, i0, &mut p[..n], |x| [x, y]);
                tiles.noise2(&p[..n], o);
            }
            i0 += n;
        }
    }
}

/// The points of columns `i0..i0 + p.len()` of a row, `point(x)` with x as [`Grid::coord`]
/// gives it. Where the columns' indices fit a `u32` (every row shorter than 2^32), through a
/// `u32` index: `i as f32` is the same float from either width, but from a 64-bit index it
/// does not vectorise without AVX-512 DQ, and the scalar conversions cost the sparse fills
/// 1.29x in 2-D (measured on an AMD Zen 5, `docs/BENCHMARKS.md`).
#[inline(always)]
fn tile<P>(g: &Grid, i0: usize, p: &mut [P], point: impl Fn(f32) -> P) {
    if u32::try_from(i0 + p.len()).is_ok() {
        let (origin, step, i0) = (g.origin[0], g.step[0], i0 as u32);
        for (l, p) in p.iter_mut().enumerate() {
            *p = point(origin + ((i0 + l as u32) as f32) * step);
        }
    } else {
        for (l, p) in p.iter_mut().enumerate() {
            *p = point(g.coord(0, i0 + l));
        }
    }
}

/// One tile's columns: their axes, the fraction less one, the fade weight, and the runs
/// of columns that share a cell (`run_end[r]` is one past the last column of run `r`).
struct Cols {
    n: usize,
    c0: [u32; TILE],
    c1: [u32; TILE],
    f0: [f32; TILE],
    f1: [f32; TILE],
    w: [f32; TILE],
    runs: usize,
    run_end: [u16; TILE + 1],
}

impl Cols {
    #[inline(always)]
    fn new(g: &Grid, i0: usize, n: usize) -> Self {
        let mut c = Cols {
            n,
            c0: [0; TILE],
            c1: [0; TILE],
            f0: [0.0; TILE],
            f1: [0.0; TILE],
            w: [0.0; TILE],
            runs: 0,
            run_end: [0; TILE + 1],
        };
        let period = g.noise.period()[0];
        for l in 0..n {
            let a = Axis::<f32>::of(g.coord(0, i0 + l), period);
            (c.c0[l], c.c1[l], c.f0[l]) = (a.c0 as u32, a.c1 as u32, a.f);
            c.f1[l] = a.f - 1.0;
            c.w[l] = Fade::Quintic.value(a.f);
        }
        for l in 1..=n {
            if l == n || c.c0[l] != c.c0[l - 1] {
                c.run_end[c.runs] = l as u16;
                c.runs += 1;
            }
        }
        c
    }
}

/// Fills the rows `row0..` (flattened `k * h + j`) that `out` holds, whole rows.
#[inline(always)]
fn rows<const D3: bool>(g: &Grid, row0: usize, out: &mut [f32]) {
    let [w, h, _] = g.size;
    if w == 0 || h == 0 {
        return;
    }
    let nrows = out.len() / w;
    let period = g.noise.period();
    let p = g.noise.perm().table();
    let p2 = g.noise.composed();
    // The row's corner hashes per column, reused by every row (not zeroed per row).
    let mut hash = [[0u32; TILE]; 8];
    let mut i0 = 0;
    while i0 < w {
        let n = TILE.min(w - i0);
        let cols = Cols::new(g, i0, n);
        for r in 0..nrows {
            let row = row0 + r;
            let ay = Axis::<f32>::of(g.coord(1, row % h), period[1]);
            let o = &mut out[r * w + i0..r * w + i0 + n];
            if D3 {
                let az = Axis::<f32>::of(g.coord(2, row / h), period[2]);
                row3(p, &cols, ay, az, &mut hash, o);
            } else {
                row2(p, p2, &cols, ay, &mut hash, o);
            }
        }
        i0 += n;
    }
}

/// `P[P[x] + y]`-style index step of the walk (`lattice::Index::plus` for one point).
#[inline(always)]
fn at(p: &[u8; 512], i: usize) -> usize {
    p[i & 511] as usize
}

/// One row of the 2-D walk over a tile: per run, the four hashes of the `z = 0` face
/// (`lattice::corner_hashes2`, through `p2 = P[P[i]]`); per column, `Noise::value2_at`.
#[inline(always)]
fn row2(p: &[u8; 512], p2: &[u8; 512], cols: &Cols, ay: Axis<f32>, hash: &mut [[u32; TILE]; 8], out: &mut [f32]) {
    let mut start = 0;
    for r in 0..cols.runs {
        let end = cols.run_end[r] as usize;
        let (pa, pb) = (at(p, cols.c0[start] as usize), at(p, cols.c1[start] as usize));
        // `P[P[P[x] + y] + 0] = P2[P[x] + y]`: the 3-D hash with the z cell of `z = 0`.
        let hk = [at(p2, pa + ay.c0), at(p2, pb + ay.c0), at(p2, pa + ay.c1), at(p2, pb + ay.c1)];
        for k in 0..4 {
            hash[k][start..end].fill(hk[k] as u32);
        }
        start = end;
    }
    let (y0, y1, wy) = (ay.f, ay.f - 1.0, Fade::Quintic.value(ay.f));
    let n = cols.n.min(out.len());
    for l in 0..n {
        let (x0, x1, wx) = (cols.f0[l], cols.f1[l], cols.w[l]);
        let c0 = grad_select(hash[0][l], x0, y0, 0.0);
        let c1 = grad_select(hash[1][l], x1, y0, 0.0);
        let c2 = grad_select(hash[2][l], x0, y1, 0.0);
        let c3 = grad_select(hash[3][l], x1, y1, 0.0);
        out[l] = f32::lerp(wy, f32::lerp(wx, c0, c1), f32::lerp(wx, c2, c3));
    }
}

/// One row of the 3-D walk over a tile: per run, the eight corner hashes
/// (`lattice::corner_indices` and the last lookup); per column, `Noise::value3_at`.
#[inline(always)]
fn row3(p: &[u8; 512], cols: &Cols, ay: Axis<f32>, az: Axis<f32>, hash: &mut [[u32; TILE]; 8], out: &mut [f32]) {
    let mut start = 0;
    for r in 0..cols.runs {
        let end = cols.run_end[r] as usize;
        let (pa, pb) = (at(p, cols.c0[start] as usize), at(p, cols.c1[start] as usize));
        let (a0, a1) = (at(p, pa + ay.c0), at(p, pa + ay.c1));
        let (b0, b1) = (at(p, pb + ay.c0), at(p, pb + ay.c1));
        let (z0, z1) = (az.c0, az.c1);
        let hk = [
            at(p, a0 + z0),
            at(p, b0 + z0),
            at(p, a1 + z0),
            at(p, b1 + z0),
            at(p, a0 + z1),
            at(p, b0 + z1),
            at(p, a1 + z1),
            at(p, b1 + z1),
        ];
        for k in 0..8 {
            hash[k][start..end].fill(hk[k] as u32);
        }
        start = end;
    }
    let (y0, y1, wy) = (ay.f, ay.f - 1.0, Fade::Quintic.value(ay.f));
    let (z0, z1, wz) = (az.f, az.f - 1.0, Fade::Quintic.value(az.f));
    let n = cols.n.min(out.len());
    for l in 0..n {
        let (x0, x1, wx) = (cols.f0[l], cols.f1[l], cols.w[l]);
        let c = [
            grad_select(hash[0][l], x0, y0, z0),
            grad_select(hash[1][l], x1, y0, z0),
            grad_select(hash[2][l], x0, y1, z0),
            grad_select(hash[3][l], x1, y1, z0),
            grad_select(hash[4][l], x0, y0, z1),
            grad_select(hash[5][l], x1, y0, z1),
            grad_select(hash[6][l], x0, y1, z1),
            grad_select(hash[7][l], x1, y1, z1),
        ];
        let l2 = |a, b| f32::lerp(wx, a, b);
        out[l] =
            f32::lerp(wz, f32::lerp(wy, l2(c[0], c[1]), l2(c[2], c[3])), f32::lerp(wy, l2(c[4], c[5]), l2(c[6], c[7])));
    }
}
