//! `inoise bake`: tileable textures, periodic noise or a tiling fractal sampled on a pixel
//! grid, written as a 16-bit grayscale PNG or a one-channel 32-bit float OpenEXR
//! (`docs/BAKE.md`).
//!
//! The texture is the f32 profile of [`inoise::Noise::tiled2`] / [`inoise::Noise::tiled3`]
//! at pixel points `(px as f32) * scale` with `scale = period / size`, so the column after
//! the last is column 0 again and the texture tiles. Everything the options can get wrong
//! is refused (exit status 2) before any pixel is computed; the file is written to a
//! temporary file beside the output and renamed over it at the end, so a run that fails
//! leaves no partial file.

mod encode;

use crate::devices::DeviceArgs;
use crate::kinds::tiled::{self, TileSpec};
use crate::modules::{LoadedModule, Source};
use crate::options::ShapeArg;
use crate::{Failure, outln};
use anyhow::anyhow;
use indicatif::{ProgressBar, ProgressStyle};
use inoise::{Fractal, Noise, Shape};
use inoise_shaders::{GridFn, Kind};
use inoise_vk::Context;
use rayon::prelude::*;
use std::path::PathBuf;

pub use encode::{Format, Layout};

/// The largest side of a texture, in pixels.
pub const MAX_SIDE: u32 = 16384;

/// The most pixels (voxels) a texture may have: 64 Mi, 256 MiB of f32 values held while the
/// file is encoded (8192 x 8192, or 256 x 256 x 1024).
pub const MAX_PIXELS: u64 = 1 << 26;

/// Where the texture is computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Impl {
    /// The f32 profile on the CPU, on all cores.
    F32,
    /// The tiling grid kernel (`tiled2` / `tiled3`) on a Vulkan device: the same bits.
    Vk,
}

/// The options of `inoise bake`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The file to write: `.png` (16-bit grayscale) or `.exr` (32-bit float, channel Y),
    /// unless --format says which. A 3-D volume is one image of W x (H*D) pixels, slice z
    /// in rows z*H..(z+1)*H.
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// The file format (default: from the extension of --out).
    #[arg(long, value_enum)]
    pub format: Option<Format>,
    /// Texture size in pixels: N (N x N), W,H, or W,H,D for a 3-D volume; each side in
    /// 1..=16384.
    #[arg(long, value_name = "N|W,H|W,H,D", default_value = "256", value_parser = parse_dims)]
    pub size: Dims,
    /// Cells of the first octave across the texture: P on every axis, or PX,PY (PX,PY,PZ
    /// for a volume); each in 1..=256. It is the texture's frequency: there is no --frequency.
    #[arg(long, value_name = "P|PX,PY|PX,PY,PZ", default_value = "8", value_parser = parse_dims)]
    pub period: Dims,
    /// Octaves (1: the periodic noise itself, with --shape fbm).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=32))]
    pub octaves: u32,
    /// What each octave adds.
    #[arg(long, value_enum, default_value_t = ShapeArg::Fbm)]
    pub shape: ShapeArg,
    /// Frequency ratio between octaves: each octave's period, period * lacunarity^i cells,
    /// must be a whole number in 1..=256 (default 2).
    #[arg(long, value_name = "X", value_parser = parse_f32, allow_hyphen_values = true)]
    pub lacunarity: Option<f32>,
    /// Amplitude ratio between octaves (default 0.5; any finite number, negative too).
    #[arg(long, value_name = "X", value_parser = parse_f32, allow_hyphen_values = true)]
    pub gain: Option<f32>,
    /// With --shape ridged: the ridge height, each octave adds `(offset - |n|)^2` (default 1).
    #[arg(long, value_name = "X", value_parser = parse_f32, allow_hyphen_values = true)]
    pub offset: Option<f32>,
    /// Multiply the sum by 1 / (the sum of the amplitudes), so fBm stays in about [-1, 1].
    #[arg(long)]
    pub normalize: bool,
    /// Permutation seed (0 = Perlin's table).
    #[arg(long, default_value_t = 0, value_parser = crate::parse_seed, allow_hyphen_values = true)]
    pub seed: u64,
    /// PNG only: the values mapped to 0 and 65535, clamped outside [default: -1,1].
    #[arg(long, value_name = "LO,HI", value_parser = parse_range, allow_hyphen_values = true)]
    pub range: Option<[f64; 2]>,
    /// Compute the f32 profile on the CPU (`f32`, the default) or on a Vulkan device (`vk`):
    /// the same bits.
    #[arg(long = "impl", value_enum, default_value_t = Impl::F32)]
    pub imp: Impl,
    /// Which device (`--impl vk`).
    #[command(flatten)]
    pub device: DeviceArgs,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// `--size` or `--period` as given: one, two or three whole numbers.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Dims(pub Vec<u32>);

fn parse_dims(s: &str) -> Result<Dims, String> {
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() > 3 {
        return Err(format!("expected at most three numbers, got {s:?}"));
    }
    let one = |t: &str| t.trim().parse::<u32>().map_err(|_| format!("{t:?} is not a whole number"));
    Ok(Dims(parts.into_iter().map(one).collect::<Result<_, _>>()?))
}

/// A fractal parameter: rounded once from the decimal to f32, the precision the texture is
/// computed in, and finite.
fn parse_f32(s: &str) -> Result<f32, String> {
    let v: f32 = s.trim().parse().map_err(|_| format!("`{s}` is not a number"))?;
    if !v.is_finite() {
        return Err(format!("`{s}` is not a finite f32 (the octave sums would be NaN or infinite)"));
    }
    Ok(v)
}

fn parse_range(s: &str) -> Result<[f64; 2], String> {
    let parts: Vec<&str> = s.split(',').collect();
    let [lo, hi] = parts[..] else {
        return Err(format!("expected LO,HI, got {s:?}"));
    };
    let num = |t: &str| match t.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(format!("`{t}` is not a finite number")),
    };
    let (lo, hi) = (num(lo)?, num(hi)?);
    if lo >= hi {
        return Err(format!("LO {lo} must be below HI {hi}"));
    }
    Ok([lo, hi])
}

fn usage(msg: String) -> Failure {
    Failure::input(anyhow!(msg))
}

impl Args {
    /// The texture the options describe, every option checked: an option that does not
    /// apply, a size or period out of range, octave periods that are not whole numbers in
    /// 1..=256, amplitudes that overflow or sum to 0 under --normalize.
    pub fn spec(&self) -> Result<TileSpec, Failure> {
        if self.imp == Impl::F32
            && let Some(option) = self.device.given()
        {
            return Err(usage(format!("{option} applies only with --impl vk: --impl f32 runs on the CPU")));
        }
        if self.offset.is_some() && self.shape != ShapeArg::Ridged {
            return Err(usage("--offset is the ridge height of --shape ridged and applies only with it".into()));
        }
        let size = &self.size.0;
        let dims = match size.len() {
            1 | 2 => 2,
            _ => 3,
        };
        let size: [u32; 3] = match size[..] {
            [n] => [n, n, 1],
            [w, h] => [w, h, 1],
            [w, h, d] => [w, h, d],
            _ => unreachable!("parse_dims gives one to three numbers"),
        };
        for (a, &n) in size[..dims].iter().enumerate() {
            if !(1..=MAX_SIDE).contains(&n) {
                return Err(usage(format!("--size: side {n} (axis {}) is outside 1..={MAX_SIDE}", axis_name(a))));
            }
        }
        let pixels: u64 = size.iter().map(|&n| n as u64).product();
        if pixels > MAX_PIXELS {
            return Err(usage(format!(
                "--size {}: {pixels} pixels is more than the {MAX_PIXELS} a texture may have",
                self.size.0.iter().map(u32::to_string).collect::<Vec<_>>().join(",")
            )));
        }
        let period: [u32; 3] = match (&self.period.0[..], dims) {
            ([p], 2) => [*p, *p, 1],
            ([p], _) => [*p; 3],
            ([x, y], 2) => [*x, *y, 1],
            ([x, y, z], 3) => [*x, *y, *z],
            (_, 2) => return Err(usage("--period: a 2-D texture takes P or PX,PY".into())),
            _ => return Err(usage("--period: a volume (--size W,H,D) takes P or PX,PY,PZ".into())),
        };
        for (a, &p) in period[..dims].iter().enumerate() {
            if !(1..=256).contains(&p) {
                return Err(usage(format!("--period: {p} cells (axis {}) is outside 1..=256", axis_name(a))));
            }
        }
        let d = Fractal::DEFAULT;
        let fractal = Fractal {
            octaves: self.octaves,
            frequency: 1.0,
            lacunarity: self.lacunarity.map_or(d.lacunarity, f64::from),
            gain: self.gain.map_or(d.gain, f64::from),
            offset: self.offset.map_or(d.offset, f64::from),
            normalize: self.normalize,
        };
        let tiling = match dims {
            2 => fractal.check_tiling::<f32, 2>([period[0], period[1]]),
            _ => fractal.check_tiling::<f32, 3>(period),
        };
        tiling.map_err(|e| {
            usage(format!(
                "--period {} with --lacunarity {}: {e}",
                period_text(period, dims),
                fractal.lacunarity as f32
            ))
        })?;
        let sum = fractal.amplitude_sum::<f32>();
        if !sum.is_finite() {
            return Err(usage(format!(
                "--gain {} over {} octaves: the amplitudes overflow f32, so the texture would be infinite",
                fractal.gain as f32, fractal.octaves
            )));
        }
        // Each option is finite, but a sum can still pass f32::MAX: a ridged octave adds
        // (offset - |n|)^2, which for |offset| near 1.8e19 already overflows.
        let bound = fractal.magnitude_bound(self.shape.shape());
        if bound * (1.0 + 1e-5) > f64::from(f32::MAX) {
            let ridged = self.shape == ShapeArg::Ridged;
            return Err(usage(format!(
                "--shape {}, {} octave(s), gain {}{}: the sum can reach {bound:.3e}, past f32's largest value {:.3e}, \
                 so the texture would hold infinities; lower {}",
                self.shape.name(),
                fractal.octaves,
                fractal.gain as f32,
                if ridged { format!(", offset {}", fractal.offset as f32) } else { String::new() },
                f32::MAX,
                if ridged { "--offset or --gain" } else { "--gain or --octaves" }
            )));
        }
        if self.normalize && sum == 0.0 {
            return Err(usage(format!(
                "--normalize divides by the sum of the amplitudes, which is 0 here ({} octaves of gain {}: \
                 1 + gain + gain^2 + ... = 0); change --gain or --octaves",
                fractal.octaves, fractal.gain as f32
            )));
        }
        Ok(TileSpec { fractal, shape: self.shape.shape(), period, size, dims })
    }

    /// The format: `--format`, or the extension of `--out`.
    fn format(&self) -> Result<Format, Failure> {
        if let Some(f) = self.format {
            return Ok(f);
        }
        let ext = self.out.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("png") => Ok(Format::Png),
            Some("exr") => Ok(Format::Exr),
            Some(other) => Err(usage(format!(
                "--out {}: unknown extension .{other}; use .png or .exr, or say which with --format png|exr",
                self.out.display()
            ))),
            None => Err(usage(format!(
                "--out {}: no extension to tell the format by; use .png or .exr, or --format png|exr",
                self.out.display()
            ))),
        }
    }
}

fn axis_name(a: usize) -> char {
    ['x', 'y', 'z'][a]
}

fn period_text(period: [u32; 3], dims: usize) -> String {
    period[..dims].iter().map(u32::to_string).collect::<Vec<_>>().join(",")
}

/// Computes the texture on the CPU: the f32 reference of every pixel, rows in parallel
/// (rayon, all cores), `progress(done)` after each row.
pub fn render_cpu(noise: &Noise, spec: &TileSpec, progress: &(dyn Fn(u64) + Sync)) -> Vec<f32> {
    let w = spec.size[0] as usize;
    let mut values = vec![0f32; spec.pixels() as usize];
    values.par_chunks_mut(w).enumerate().for_each(|(row, out)| {
        let first = (row * w) as u64;
        for (i, v) in out.iter_mut().enumerate() {
            *v = spec.reference(noise, first + i as u64);
        }
        progress(w as u64);
    });
    values
}

/// The shipped tiling kernel for `spec` (they all read a table buffer, which takes any seed).
fn device_module(spec: &TileSpec) -> Result<LoadedModule, Failure> {
    let kind = Kind::Grid(if spec.dims == 2 { GridFn::Tiled2 } else { GridFn::Tiled3 });
    Source::Shipped.first(kind, |t| t.buffer())?.ok_or_else(|| {
        usage(format!("--impl vk: no shipped kernel renders {kind:?} with a table buffer; use --impl f32"))
    })
}

/// `inoise bake`: writes the texture `--out` names.
pub fn run(args: &Args) -> Result<(), Failure> {
    let spec = args.spec()?;
    encode::Output::check(&args.out).map_err(Failure::input)?;
    let format = args.format()?;
    if args.range.is_some() && format == Format::Exr {
        return Err(usage("--range maps values to PNG grey levels; an .exr holds the values themselves".into()));
    }
    let range = args.range.unwrap_or([-1.0, 1.0]);
    // The module and the device before any file: a missing kernel is exit 2, a missing
    // device exit 3, and neither leaves anything behind.
    let device = match args.imp {
        Impl::Vk => Some(device_module(&spec)?),
        Impl::F32 => None,
    };
    let device = match device {
        Some(m) => {
            args.device.watch_memory();
            Some((m, Context::new(&args.device.options(false)).map_err(Failure::device)?))
        }
        None => None,
    };
    // The temporary file next: an --out that cannot be written fails before the work.
    let file = encode::Output::create(&args.out).map_err(Failure::input)?;
    let noise = Noise::seeded(args.seed);

    let bar = if args.quiet { ProgressBar::hidden() } else { ProgressBar::new(spec.pixels()) };
    bar.set_style(
        ProgressStyle::with_template("{msg:>10} [{bar:30}] {percent}% ({eta})").expect("static").progress_chars("=> "),
    );
    bar.set_message("baking");
    let values = match &device {
        Some((m, ctx)) => tiled::render(ctx, m, &noise, &spec, &mut |done, _| bar.set_position(done))?,
        None => render_cpu(&noise, &spec, &|n| bar.inc(n)),
    };
    bar.set_message("writing");
    let layout = Layout { width: spec.size[0], height: spec.size[1] * spec.size[2] };
    let stats = encode::Stats::of(&values, range);
    // The options are refused up front where the sum can overflow ([`Args::spec`]); a value
    // that is not finite all the same is a bug, and no texture of it is written.
    if stats.not_finite > 0 {
        return Err(Failure {
            code: 1,
            error: anyhow!("{} values of the texture are not finite; nothing was written", stats.not_finite),
        });
    }
    match format {
        Format::Png => file.write_png(layout, &encode::to_u16(&values, range)),
        Format::Exr => file.write_exr(layout, values),
    }
    .map_err(|e| Failure { code: 3, error: e })?;
    bar.finish_and_clear();

    let [w, h, d] = spec.size;
    let what = match format {
        Format::Png => "16-bit grayscale PNG",
        Format::Exr => "32-bit float OpenEXR (channel Y)",
    };
    let size = match spec.dims {
        2 => format!("{w}x{h}"),
        _ => format!("{w}x{h}x{d} volume as a {w}x{} image (slice z at rows z*{h})", h * d),
    };
    outln!("{}: {what}, {size}", args.out.display());
    outln!(
        "  {} of {} octave(s), period {} cells, lacunarity {}, gain {}{}{}, seed {}, {}",
        args.shape.name(),
        spec.fractal.octaves,
        period_text(spec.period, spec.dims),
        // The f32 values the texture is computed with, in f32's shortest form.
        spec.fractal.lacunarity as f32,
        spec.fractal.gain as f32,
        if spec.shape == Shape::Ridged { format!(", offset {}", spec.fractal.offset as f32) } else { String::new() },
        if spec.fractal.normalize { ", normalised" } else { "" },
        args.seed,
        match &device {
            Some((m, ctx)) => format!("on {} by {}", ctx.device_info().name, m.name),
            None => "on the CPU (the f32 profile)".to_string(),
        }
    );
    outln!("  values in [{}, {}]", stats.min, stats.max);
    if format == Format::Png {
        outln!(
            "  range [{}, {}] -> 0..65535: {} pixel(s) below, {} above (clamped)",
            range[0],
            range[1],
            stats.below,
            stats.above
        );
    }
    Ok(())
}
