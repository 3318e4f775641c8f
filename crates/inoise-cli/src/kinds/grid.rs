//! Grid kernels (`Kind::Grid`): no input buffer; the kernel walks an image whose pixel `i`
//! is at `origin + (i % width, i / width) * scale` on the slice `z` (SPEC §12). The fractal
//! grids take their shape and parameters as specialization constants; the 2-D fractal grid
//! takes the normalising factor `norm` in its push constants instead of `z` (the host's
//! `Fractal::norm::<f32>()`: a division on the device may be 2.5 ULP off). An image runs in
//! one chunk: its pixel index would restart in a second one. (The tiling grids are in
//! `tiled.rs`.)

use super::{Checked, Params};
use crate::conformance::{Expected, Match, same};
use crate::modules::LoadedModule;
use anyhow::{Result, ensure};
use inoise::{Fractal, Ftz32, Noise, Real, Shape};
use inoise_shaders::GridFn;

/// An image a grid kernel walks: its push constants and the point of each pixel.
#[derive(Clone, Copy, Debug)]
pub struct Grid {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Slice.
    pub z: f32,
    /// Position of pixel (0, 0).
    pub origin: [f32; 2],
    /// Step per pixel.
    pub scale: [f32; 2],
}

impl Grid {
    /// Pixels.
    pub fn pixels(&self) -> u32 {
        self.width * self.height
    }

    /// The push constants of `m` for this grid, by member name: `z`, or for the 2-D
    /// fractal grid the normalising factor `norm` (`None`: the 3-D kinds).
    fn push(&self, m: &LoadedModule, norm: Option<f32>) -> Result<Vec<u8>> {
        let mut p = m.push();
        p.u32("count", self.pixels())?.u32("width", self.width)?.u32("height", self.height)?;
        match norm {
            Some(norm) => p.f32("norm", norm)?,
            None => p.f32("z", self.z)?,
        };
        p.vec2("origin", self.origin)?.vec2("scale", self.scale)?;
        Ok(p.bytes().to_vec())
    }

    /// The point of pixel `i`, as the kernel computes it.
    pub fn point(&self, i: u32) -> [f32; 3] {
        let (px, py) = (i % self.width, i / self.width);
        [self.origin[0] + px as f32 * self.scale[0], self.origin[1] + py as f32 * self.scale[1], self.z]
    }
}

/// The 3-D fractal sum of `shape` at `p` computed in `T` (f32, or a mirror of it), with the
/// parameters as the device sees them: rounded once to f32, as the specialization values are.
fn fractal_profile<T: Real + From<f32>>(shape: Shape, noise: &Noise, f: &Fractal, p: [T; 3]) -> T {
    noise.fractal(p, &device_fractal(f), shape)
}

/// The specialization values of the 3-D fractal grid (ids 0..=6: octaves, lacunarity, gain,
/// offset, shape, frequency, and the host's normalising factor, 1.0 without normalisation).
fn fractal_spec(shape: Shape, f: &Fractal) -> Vec<(u32, [u8; 4])> {
    let norm = if f.normalize { f.norm::<f32>() } else { 1.0 };
    vec![
        (0, (f.octaves as i32).to_le_bytes()),
        (1, (f.lacunarity as f32).to_le_bytes()),
        (2, (f.gain as f32).to_le_bytes()),
        (3, (f.offset as f32).to_le_bytes()),
        (4, shape.glsl_id().to_le_bytes()),
        (5, (f.frequency as f32).to_le_bytes()),
        (6, norm.to_le_bytes()),
    ]
}

/// The fractal settings the 3-D fractal grid is checked with: each shape at frequency 1 and
/// not normalised (what hosts that set only constants 0-4 get), and fBm and ridged with a
/// frequency and normalised (the device gets `Fractal::norm::<f32>()`).
pub const CHECK_FRACTALS: [(Shape, Fractal); 5] = [
    (Shape::Fbm, Fractal { octaves: 5, lacunarity: 2.0, gain: 0.5, offset: 1.0, ..Fractal::DEFAULT }),
    (Shape::Turbulence, Fractal { octaves: 4, lacunarity: 1.9, gain: 0.55, offset: 1.0, ..Fractal::DEFAULT }),
    (Shape::Ridged, Fractal { octaves: 6, lacunarity: 2.1, gain: 0.45, offset: 0.9, ..Fractal::DEFAULT }),
    (Shape::Fbm, Fractal { octaves: 4, frequency: 0.43, gain: 0.6, normalize: true, ..Fractal::DEFAULT }),
    (Shape::Ridged, Fractal { octaves: 3, frequency: 2.7, lacunarity: 1.8, gain: 0.5, offset: 1.1, normalize: true }),
];

/// The 2-D fractal settings the 2-D fractal grid is checked with: each shape, frequencies
/// below and above 1, normalised and not (the device gets `Fractal::norm::<f32>()`).
pub const CHECK_FRACTALS_2D: [(Shape, Fractal); 4] = [
    (Shape::Fbm, Fractal { octaves: 5, frequency: 0.37, normalize: true, ..Fractal::DEFAULT }),
    (Shape::Fbm, Fractal { octaves: 3, frequency: 1.0, lacunarity: 2.3, gain: 0.6, ..Fractal::DEFAULT }),
    (
        Shape::Turbulence,
        Fractal { octaves: 4, frequency: 2.5, lacunarity: 1.9, gain: 0.55, normalize: true, ..Fractal::DEFAULT },
    ),
    (Shape::Ridged, Fractal { octaves: 6, frequency: 0.8, lacunarity: 2.1, gain: 0.45, offset: 0.9, normalize: true }),
];

/// The image a fractal grid is checked on (three shapes).
pub const CHECK_GRID: Grid = Grid { width: 192, height: 160, z: 0.37, origin: [-3.7, 5.1], scale: [0.0371, 0.0413] };

/// The images a noise grid is checked on: [`CHECK_GRID`], and one across the whole period
/// (every cell index along x and y, fractions everywhere in the cell).
pub const CHECK_NOISE_GRIDS: [Grid; 2] =
    [CHECK_GRID, Grid { width: 512, height: 384, z: -91.37, origin: [-300.71, -255.93], scale: [1.1713, 1.3391] }];

/// What a grid kernel computes at each pixel in one run.
#[derive(Clone, Copy, Debug)]
enum Work {
    /// `noise` or `noise_expanded`.
    Noise { expanded: bool },
    /// A fractal sum.
    Fractal(Shape, Fractal),
    /// A 2-D fractal sum at the pixel's (x, y), with frequency and normalisation.
    Fractal2(Shape, Fractal),
}

impl Work {
    /// The value at `p` in the profile `T`.
    fn profile<T: Real + From<f32>>(&self, noise: &Noise, p: [f32; 3]) -> f32
    where
        f32: From<T>,
    {
        let p = p.map(T::from);
        f32::from(match self {
            Work::Noise { expanded: true } => noise.noise_expanded(p),
            Work::Noise { expanded: false } => noise.noise(p),
            Work::Fractal(shape, f) => fractal_profile(*shape, noise, f, p),
            Work::Fractal2(shape, f) => noise.fractal2([p[0], p[1]], f, *shape),
        })
    }

    /// What a pixel at `p` is compared with: the f32 mirror, its flush-to-zero form, the f64
    /// reference.
    fn expected(&self, noise: &Noise, p: [f32; 3]) -> Expected {
        let w = p.map(|v| v as f64);
        let reference = match self {
            Work::Noise { .. } => noise.noise(w),
            Work::Fractal(shape, f) => fractal_profile(*shape, noise, f, w),
            Work::Fractal2(shape, f) => noise.fractal2([w[0], w[1]], &device_fractal(f), *shape),
        };
        Expected {
            want: self.profile::<f32>(noise, p),
            flushed: Some(self.profile::<Ftz32>(noise, p)),
            within: 0.0,
            reference,
        }
    }

    fn spec(&self) -> Vec<(u32, [u8; 4])> {
        match self {
            Work::Noise { .. } => Vec::new(),
            Work::Fractal(shape, f) => fractal_spec(*shape, f),
            Work::Fractal2(shape, f) => vec![
                (0, (f.octaves as i32).to_le_bytes()),
                (1, (f.lacunarity as f32).to_le_bytes()),
                (2, (f.gain as f32).to_le_bytes()),
                (3, (f.offset as f32).to_le_bytes()),
                (4, shape.glsl_id().to_le_bytes()),
                (5, (f.frequency as f32).to_le_bytes()),
            ],
        }
    }

    /// The push constant `norm` of a 2-D fractal grid (1.0 without normalisation, which
    /// changes no bit), `None` for the other grids.
    fn norm(&self) -> Option<f32> {
        match self {
            Work::Fractal2(_, f) => Some(if f.normalize { f.norm::<f32>() } else { 1.0 }),
            _ => None,
        }
    }
}

/// The fractal parameters as the device sees them: rounded once to f32, as the
/// specialization values are (the f32 profile rounds them itself; the f64 value needs it).
pub(crate) fn device_fractal(f: &Fractal) -> Fractal {
    let r = |v: f64| v as f32 as f64;
    Fractal { frequency: r(f.frequency), lacunarity: r(f.lacunarity), gain: r(f.gain), offset: r(f.offset), ..*f }
}

/// The runs a check makes: each grid with each piece of work.
fn check_runs(f: GridFn) -> Vec<(Grid, Work)> {
    match f {
        GridFn::Noise | GridFn::NoiseExpanded => {
            let w = Work::Noise { expanded: f == GridFn::NoiseExpanded };
            CHECK_NOISE_GRIDS.iter().map(|&g| (g, w)).collect()
        }
        GridFn::Fractal => CHECK_FRACTALS.iter().map(|&(s, fr)| (CHECK_GRID, Work::Fractal(s, fr))).collect(),
        GridFn::Fractal2 => CHECK_FRACTALS_2D.iter().map(|&(s, fr)| (CHECK_GRID, Work::Fractal2(s, fr))).collect(),
        // The tiling kernels have their own runner and check (`tiled.rs`).
        GridFn::Tiled2 | GridFn::Tiled3 => Vec::new(),
    }
}

/// Runs `m` once over `grid`: the pixels' values and the run's statistics.
fn run(
    ctx: &inoise_vk::Context,
    m: &LoadedModule,
    grid: &Grid,
    work: &Work,
) -> Result<(Vec<f32>, inoise_vk::RunStats)> {
    let tables = Params::CHECK.table_bytes(m).map(|b| inoise_vk::Buffer::from_bytes(ctx, &b)).transpose()?;
    let bound: Vec<&inoise_vk::Buffer> = tables.iter().collect();
    super::run_image(ctx, m, &work.spec(), &grid.push(m, work.norm())?, &bound, grid.pixels())
}

/// How many pixels [`check`] evaluates.
pub fn check_len(f: GridFn) -> u64 {
    check_runs(f).iter().map(|(g, _)| g.pixels() as u64).sum()
}

/// Runs `m` over its check images and compares every pixel with the reference.
pub fn check(ctx: &inoise_vk::Context, m: &LoadedModule, f: GridFn, progress: &dyn Fn(u64)) -> Result<Checked> {
    let noise = Params::CHECK.noise(m);
    let mut r = Checked::new();
    for (k, (grid, work)) in check_runs(f).into_iter().enumerate() {
        let (got, stats) = run(ctx, m, &grid, &work)?;
        r.account(&stats);
        for (i, got) in got.into_iter().enumerate() {
            let p = grid.point(i as u32);
            let input = || format!("run {k} ({work:?}) pixel {i} {p:?}");
            if r.tally.compare(r.points + i as u64, 0, input, got, &work.expected(&noise, p)) == Match::Flushed {
                r.tally.flushed_points += 1;
            }
        }
        r.points += grid.pixels() as u64;
        progress(grid.pixels() as u64);
    }
    Ok(r)
}

/// The image a grid kernel is timed on: `n` pixels, 1024 a row, across the whole period.
fn bench_grid(n: u64) -> Grid {
    let height = (n / 1024).max(1) as u32;
    Grid { width: 1024, height, z: 17.37, origin: [-256.71, -255.93], scale: [0.5011, 512.0 / height as f32] }
}

/// Throughputs of the timed runs of a noise grid on an image of about `n` pixels.
pub fn time(ctx: &inoise_vk::Context, m: &LoadedModule, f: GridFn, n: u64, repeat: u64) -> Result<Vec<f64>> {
    ensure!(
        matches!(f, GridFn::Noise | GridFn::NoiseExpanded),
        "{}: a fractal grid is not per-point noise and has no timing loop",
        m.name
    );
    let grid = bench_grid(n);
    let work = Work::Noise { expanded: f == GridFn::NoiseExpanded };
    let mut times = Vec::new();
    let mut got = Vec::new();
    for run_index in 0..=repeat {
        let (values, stats) = run(ctx, m, &grid, &work)?;
        let ns = stats.gpu_ns_total.unwrap_or(stats.wall.as_nanos() as f64);
        if run_index > 0 {
            times.push(grid.pixels() as f64 / ns * 1e3);
        }
        got = values;
    }
    let noise = Params::CHECK.noise(m);
    for i in (0..grid.pixels()).step_by((grid.pixels() as usize / 997).max(1)) {
        let e = work.expected(&noise, grid.point(i));
        let want = e.want;
        ensure!(
            same(got[i as usize], want) || e.flushed.is_some_and(|f| same(got[i as usize], f)),
            "{}: pixel {i} is {} but the reference gives {want}: a wrong kernel is not benchmarked",
            m.name,
            got[i as usize]
        );
    }
    Ok(times)
}
