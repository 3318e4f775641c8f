//! Tiling fractal kernels (`Kind::Grid(GridFn::Tiled2 | Tiled3)`), what `inoise bake --impl vk`
//! runs: pixel `i = first + invocation` of a `w x h` image (or `w x h x d` volume) at
//! `(px, py[, pz]) * scale`, octave `k` periodic with `period * freq_k` cells per axis
//! (`inoise::Noise::tiled2` / `tiled3`). The image runs in chunks of [`CHUNK`] pixels, each
//! its own dispatch with its `first` pixel, so the buffers stay bounded whatever the size and
//! a caller can show progress. The octave parameters are specialization constants; the
//! period and the normalising factor (`Fractal::norm::<f32>()`, computed here: a division on
//! the device may be 2.5 ULP off) are push constants.

use super::{Checked, Params};
use crate::conformance::{Expected, Match};
use crate::modules::LoadedModule;
use anyhow::{Context as _, Result, bail, ensure};
use inoise::{Fractal, Ftz32, Noise, Real, Shape};
use inoise_shaders::{GridFn, Kind};

/// A tiling texture (2-D) or volume (3-D): its fractal, the period of its first octave in
/// cells per side and its size in pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TileSpec {
    /// The octave settings (`frequency`, `lacunarity`, `gain`, `offset` reach the device as f32).
    pub fractal: Fractal,
    /// What each octave adds.
    pub shape: Shape,
    /// Cells of the first octave per side (`period[2]` unused in 2-D).
    pub period: [u32; 3],
    /// Pixels per side (`size[2]` unused in 2-D).
    pub size: [u32; 3],
    /// 2 or 3.
    pub dims: usize,
}

/// Pixels a dispatch covers at most: 4 MiB of output.
pub const CHUNK: u64 = 1 << 20;

impl TileSpec {
    /// scale[a] = (period[a] as f64 / size[a] as f64) as f32 (correctly rounded quotient)
    ///
    /// The f64 quotient rounded to f32 is the correctly rounded f32 quotient (f64 has more
    /// than 2 * 24 + 2 bits, so the double rounding is innocuous). An axis of size 0 (an
    /// unused one) gets 0.
    pub fn scale(&self) -> [f32; 3] {
        std::array::from_fn(
            |a| if self.size[a] == 0 { 0.0 } else { (self.period[a] as f64 / self.size[a] as f64) as f32 },
        )
    }

    /// Pixels: w * h (* d).
    pub fn pixels(&self) -> u64 {
        self.size[..self.dims.clamp(2, 3)].iter().map(|&s| s as u64).product()
    }

    /// Whether the spec can be rendered: 2 or 3 dimensions, every size at least 1, at most
    /// 2^32 - 1 pixels (the kernel's pixel index is a `uint`) and at most 2^24 a side (a pixel
    /// coordinate is an exact f32), and every octave's period a whole number of cells in
    /// `1..=256` in f32 arithmetic (`Fractal::check_tiling`).
    pub fn check(&self) -> Result<()> {
        ensure!(matches!(self.dims, 2 | 3), "a tiling fractal has 2 or 3 dimensions, not {}", self.dims);
        let sizes = &self.size[..self.dims];
        ensure!(sizes.iter().all(|&s| (1..=1 << 24).contains(&s)), "size {sizes:?}: each side must be in 1..=2^24");
        ensure!(self.pixels() <= u32::MAX as u64, "size {sizes:?}: {} pixels, at most 2^32 - 1", self.pixels());
        let tiling = match self.dims {
            2 => self.fractal.check_tiling::<f32, 2>([self.period[0], self.period[1]]),
            _ => self.fractal.check_tiling::<f32, 3>(self.period),
        };
        tiling.map_err(|e| anyhow::anyhow!("{e}"))
    }

    /// The normalising factor the kernel multiplies by: `Fractal::norm::<f32>()`, or 1
    /// without normalisation (`sum * 1.0 == sum`).
    pub fn norm(&self) -> f32 {
        if self.fractal.normalize { self.fractal.norm::<f32>() } else { 1.0 }
    }

    /// The point of pixel `i` in the profile `T`, as the kernel computes it.
    fn point<T: Real + From<f32>>(&self, i: u64) -> [T; 3] {
        let s = self.scale();
        let (w, h) = (self.size[0] as u64, self.size[1] as u64);
        let (px, py, pz) = match self.dims {
            2 => (i % w, i / w, 0),
            _ => (i % w, (i / w) % h, i / (w * h)),
        };
        [px as f32 * s[0], py as f32 * s[1], pz as f32 * s[2]].map(T::from)
    }

    /// The value of pixel `i` in the profile `T` (f32, or a mirror of it).
    fn profile<T: Real + From<f32>>(&self, noise: &Noise, i: u64) -> Result<T, inoise::TileError> {
        let p = self.point::<T>(i);
        match self.dims {
            2 => noise.tiled2([p[0], p[1]], &self.fractal, self.shape, [self.period[0], self.period[1]]),
            _ => noise.tiled3(p, &self.fractal, self.shape, self.period),
        }
    }

    /// The f32 reference of pixel i (the CPU mirror: Noise::tiled2 / tiled3 at the kernel's point).
    ///
    /// # Panics
    ///
    /// If the spec does not pass [`TileSpec::check`] (call it first; [`render`] does).
    pub fn reference(&self, noise: &Noise, i: u64) -> f32 {
        self.profile::<f32>(noise, i).expect("TileSpec::check passed")
    }

    /// The f64 reference of pixel `i` with the parameters as the device sees them (rounded
    /// once to f32), for the distance a report shows.
    fn reference64(&self, noise: &Noise, i: u64) -> f64 {
        let fractal = super::grid::device_fractal(&self.fractal);
        let p = self.point::<f64>(i);
        let v = match self.dims {
            2 => noise.tiled2([p[0], p[1]], &fractal, self.shape, [self.period[0], self.period[1]]),
            _ => noise.tiled3(p, &fractal, self.shape, self.period),
        };
        // In f64 a period may be whole where f32's was not; the f32 spec was checked.
        v.unwrap_or(f64::NAN)
    }

    /// What pixel `i` is compared with: the f32 mirror, its flush-to-zero form, the f64 value.
    fn expected(&self, noise: &Noise, i: u64) -> Expected {
        let flushed: Ftz32 = self.profile(noise, i).expect("TileSpec::check passed");
        Expected {
            want: self.reference(noise, i),
            flushed: Some(f32::from(flushed)),
            within: 0.0,
            reference: self.reference64(noise, i),
        }
    }

    /// The kernel kind that renders this spec.
    fn kind(&self) -> Kind {
        Kind::Grid(if self.dims == 2 { GridFn::Tiled2 } else { GridFn::Tiled3 })
    }

    /// The specialization values (ids 0..=5: octaves, lacunarity, gain, offset, shape, frequency).
    fn spec_constants(&self) -> Result<Vec<(u32, [u8; 4])>> {
        let f = &self.fractal;
        let octaves = i32::try_from(f.octaves).context("too many octaves")?;
        Ok(vec![
            (0, octaves.to_le_bytes()),
            (1, (f.lacunarity as f32).to_le_bytes()),
            (2, (f.gain as f32).to_le_bytes()),
            (3, (f.offset as f32).to_le_bytes()),
            (4, self.shape.glsl_id().to_le_bytes()),
            (5, (f.frequency as f32).to_le_bytes()),
        ])
    }
}

/// Renders every pixel on the device in chunks, calling progress(done, total) after each; the module is the
/// shipped Tiled2/Tiled3 kernel; `noise`'s permutation goes in the table buffer.
pub fn render(
    ctx: &inoise_vk::Context,
    module: &LoadedModule,
    noise: &Noise,
    spec: &TileSpec,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<Vec<f32>> {
    render_in(ctx, module, noise, spec, CHUNK, progress).map(|(v, _)| v)
}

/// [`render`] in chunks of `chunk` pixels, with the device statistics of every dispatch.
fn render_in(
    ctx: &inoise_vk::Context,
    m: &LoadedModule,
    noise: &Noise,
    spec: &TileSpec,
    chunk: u64,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<(Vec<f32>, Vec<inoise_vk::RunStats>)> {
    spec.check()?;
    ensure!(
        m.kind == spec.kind(),
        "{}: a {:?} module cannot render a {}-D tiling fractal (that is {:?})",
        m.name,
        m.kind,
        spec.dims,
        spec.kind()
    );
    if !m.tables.buffer() {
        bail!("{}: reads no table buffer, so it cannot take the noise's permutation", m.name);
    }
    let pipeline = m.pipeline(ctx, &spec.spec_constants()?)?;
    let words: Vec<u8> = noise.perm().gpu_words().iter().flat_map(|w| w.to_le_bytes()).collect();
    let tables = inoise_vk::Buffer::from_bytes(ctx, &words)?;
    let s = spec.scale();
    let p = spec.period.map(|v| v as i32);
    let mut push = m.push();
    push.u32("width", spec.size[0])?.u32("height", spec.size[1])?;
    push.vec4("scale", [s[0], s[1], s[2], 0.0])?.ivec4("period", [p[0], p[1], p[2], 0])?.f32("norm", spec.norm())?;
    push.u32("first", 0)?.checked_count()?;

    let total = spec.pixels();
    let mut values = Vec::with_capacity(total as usize);
    let mut stats = Vec::new();
    let mut out = vec![0u8; (chunk.min(total) * 4) as usize];
    let mut first = 0u64;
    while first < total {
        let n = chunk.min(total - first);
        let mut block = push.clone();
        block.u32("first", first as u32)?;
        let out = &mut out[..(n * 4) as usize];
        let run = ctx.run_elementwise(
            &pipeline,
            inoise_vk::ElementwiseJob {
                n,
                inputs: &[],
                outputs: &mut [(out, 4)],
                resident_buffers: &[&tables],
                push: &|count| block.with_count(count).expect("checked_count"),
                progress: None,
            },
        )?;
        // Within a dispatch the pixel index is `first + invocation`: a second inner chunk
        // would restart it.
        ensure!(run.chunks == 1, "{}: {n} pixels do not fit one dispatch of the memory budget", m.name);
        stats.push(run);
        values.extend(out.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])));
        first += n;
        progress(first, total);
    }
    Ok((values, stats))
}

fn fractal(octaves: u32, frequency: f64, lacunarity: f64, gain: f64, offset: f64, normalize: bool) -> Fractal {
    Fractal { octaves, frequency, lacunarity, gain, offset, normalize }
}

/// The textures a 2-D tiling kernel is checked on: each shape, odd and even periods, a
/// frequency below 1 (octave 0 at half the period), lacunarity 2 and 3, normalised and not.
pub fn check_specs_2d() -> [TileSpec; 3] {
    let t = |fractal, shape, period: [u32; 2], size: [u32; 2]| TileSpec {
        fractal,
        shape,
        period: [period[0], period[1], 1],
        size: [size[0], size[1], 1],
        dims: 2,
    };
    [
        t(fractal(4, 1.0, 2.0, 0.5, 1.0, true), Shape::Fbm, [3, 5], [48, 40]),
        t(fractal(3, 0.5, 2.0, 0.6, 1.0, false), Shape::Turbulence, [8, 2], [64, 24]),
        t(fractal(3, 1.0, 3.0, 0.45, 0.9, true), Shape::Ridged, [2, 7], [37, 29]),
    ]
}

/// The volumes a 3-D tiling kernel is checked on.
pub fn check_specs_3d() -> [TileSpec; 2] {
    let t = |fractal, shape, period, size| TileSpec { fractal, shape, period, size, dims: 3 };
    [
        t(fractal(3, 1.0, 2.0, 0.5, 1.0, true), Shape::Fbm, [4, 3, 5], [16, 12, 10]),
        t(fractal(4, 2.0, 2.0, 0.55, 0.95, false), Shape::Ridged, [2, 1, 2], [9, 11, 13]),
    ]
}

/// Pixels a check dispatches at a time: not a multiple of any check width, so chunks begin
/// mid-row and `first` is exercised.
const CHECK_CHUNK: u64 = 1000;

fn check_specs(f: GridFn) -> Vec<TileSpec> {
    match f {
        GridFn::Tiled2 => check_specs_2d().to_vec(),
        GridFn::Tiled3 => check_specs_3d().to_vec(),
        _ => Vec::new(),
    }
}

/// How many pixels [`check`] evaluates.
pub fn check_len(f: GridFn) -> u64 {
    check_specs(f).iter().map(TileSpec::pixels).sum()
}

/// Renders each check spec with a seeded permutation in chunks and compares every pixel
/// with the reference, bit for bit.
pub fn check(ctx: &inoise_vk::Context, m: &LoadedModule, f: GridFn, progress: &dyn Fn(u64)) -> Result<Checked> {
    let noise = Noise::seeded(Params::CHECK.seed);
    let mut r = Checked::new();
    for (k, spec) in check_specs(f).iter().enumerate() {
        let mut last = 0;
        let (got, stats) = render_in(ctx, m, &noise, spec, CHECK_CHUNK, &mut |done, _| {
            progress(done - last);
            last = done;
        })?;
        for s in &stats {
            r.account(s);
        }
        for (i, got) in got.into_iter().enumerate() {
            let i = i as u64;
            let input = || format!("spec {k} ({:?} {:?} period {:?}) pixel {i}", spec.shape, spec.fractal, spec.period);
            if r.tally.compare(r.points + i, 0, input, got, &spec.expected(&noise, i)) == Match::Flushed {
                r.tally.flushed_points += 1;
            }
        }
        r.points += spec.pixels();
    }
    Ok(r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_check_specs_tile() {
        for s in check_specs_2d().iter().chain(&check_specs_3d()) {
            s.check().unwrap();
        }
    }

    #[test]
    fn scale_is_the_correctly_rounded_quotient() {
        let s =
            TileSpec { fractal: Fractal::DEFAULT, shape: Shape::Fbm, period: [8, 3, 1], size: [256, 7, 1], dims: 2 };
        // 8 / 256 = 2^-5 exactly; 3 / 7 rounded to nearest f32 is 0x3EDB6DB7 (0.42857143...).
        assert_eq!(s.scale()[0], 0.03125);
        assert_eq!(s.scale()[1].to_bits(), 0x3EDB_6DB7);
        assert_eq!(s.pixels(), 256 * 7);
    }

    #[test]
    fn bad_specs_are_refused_with_a_reason() {
        let ok =
            TileSpec { fractal: Fractal::DEFAULT, shape: Shape::Fbm, period: [8, 8, 1], size: [64, 64, 1], dims: 2 };
        ok.check().unwrap();
        let too_many = TileSpec { period: [100, 8, 1], ..ok }; // 800 cells at octave 3
        assert!(too_many.check().unwrap_err().to_string().contains("octave"));
        assert!(TileSpec { dims: 4, ..ok }.check().is_err());
        assert!(TileSpec { size: [0, 64, 1], ..ok }.check().is_err());
        assert!(TileSpec { size: [1 << 16, 1 << 16, 1], ..ok }.check().is_err());
    }

    #[test]
    fn the_last_column_continues_into_the_first() {
        // The texture tiles: pixel (w, y) (one past the last column) has the value of (0, y).
        // Independent of the kernel: the library's tiled2 at the points the kernel uses.
        let s = check_specs_2d()[0];
        let n = Noise::seeded(Params::CHECK.seed);
        let sc = s.scale();
        for y in 0..s.size[1] {
            let py = y as f32 * sc[1];
            let wrap = s.size[0] as f32 * sc[0];
            let a = n.tiled2([wrap, py], &s.fractal, s.shape, [s.period[0], s.period[1]]).unwrap();
            assert_eq!(a.to_bits(), s.reference(&n, (y * s.size[0]) as u64).to_bits(), "row {y}");
        }
    }
}
