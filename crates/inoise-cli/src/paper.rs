//! `inoise paper`: the paper's Figures 1 and 2 rendered by the kernels built from the
//! include (or on the CPU, in the f32 profile, with `--impl f32`), written as PNG, and its defects measured.

use crate::devices::DeviceArgs;
use crate::figures::{self, Defects, Panel};
use crate::kinds::figure;
use crate::modules::Source;
use crate::{Failure, outln};
use anyhow::{Context as _, anyhow};
use indicatif::{ProgressBar, ProgressStyle};
use inoise::Noise;
use inoise_shaders::{Figure, Kind, PointFn, Tables};
use inoise_vk::Context;
use std::path::{Path, PathBuf};

/// Largest image side: 4096^2 floats are 64 MiB, the most one chunk of the default
/// memory budget holds with its staging copy.
pub const MAX_SIZE: u32 = 4096;

/// Where the figures are rendered.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Renderer {
    /// On the Vulkan device, by the figure kernels (and compared with the CPU).
    Vk,
    /// On the CPU, from the Rust reference in the f32 profile (what the kernels compute).
    F32,
}

/// Which figures (`--figure`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Figures {
    /// Figure 1: the interpolants (creases on a shaded surface).
    #[value(name = "1")]
    One,
    /// Figure 2: the gradients (clumping in high-frequency noise).
    #[value(name = "2")]
    Two,
    /// Both.
    All,
}

/// The options of `inoise paper`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Which device.
    #[command(flatten)]
    pub device: DeviceArgs,
    /// Output directory for fig1a.png, fig1b.png, fig2a.png, fig2b.png, created with the first
    /// figure; a run that fails removes what it created.
    #[arg(long, default_value = "target/inoise")]
    pub out: PathBuf,
    /// Image side in pixels.
    #[arg(long, default_value_t = 512, value_parser = clap::value_parser!(u32).range(16..=MAX_SIZE as i64))]
    pub size: u32,
    /// Render on the device (default) or on the CPU (`f32`: then `--device` and
    /// `--fence-timeout` do not apply).
    #[arg(long = "impl", value_enum, default_value_t = Renderer::Vk)]
    pub imp: Renderer,
    /// Which figures to render.
    #[arg(long, value_enum, default_value_t = Figures::All)]
    pub figure: Figures,
    /// Samples for the distribution statistics.
    #[arg(long, default_value_t = 2_000_000, value_parser = clap::value_parser!(u64).range(10_000..=100_000_000))]
    pub samples: u64,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// How a device render compares with the CPU render of the same figure.
#[derive(Clone, Copy, Debug, Default)]
pub struct ImageDiff {
    /// Pixels compared.
    pub pixels: usize,
    /// Pixels whose float value is bit-identical.
    pub exact: usize,
    /// Largest |device - cpu| of the float values.
    pub max_abs: f32,
    /// Largest difference of the 8-bit grey levels written to the PNG.
    pub max_levels: u8,
}

/// Per-pixel bound between device and CPU renders of Figure 1 (sqrt and pow are not
/// correctly rounded in Vulkan): one 8-bit grey level.
pub const FIG1_LEVELS_BOUND: u8 = 1;

fn grey(fig: Figure, panel: Panel, v: f32) -> u8 {
    figures::to_u8(match fig {
        Figure::Fig1 => v,
        Figure::Fig2 => figures::fig2_intensity(panel, v),
    })
}

/// 1 or 2.
fn number(fig: Figure) -> u8 {
    match fig {
        Figure::Fig1 => 1,
        Figure::Fig2 => 2,
    }
}

/// Renders one panel of a figure on the CPU.
pub fn render_cpu(noise: &Noise, fig: Figure, panel: Panel, size: u32, progress: &dyn Fn(u64)) -> Vec<f32> {
    match fig {
        Figure::Fig1 => figures::render(size, |x, y| figures::fig1_pixel(noise, panel, x, y, size), progress),
        Figure::Fig2 => figures::render(size, |x, y| figures::fig2_value(noise, panel, x, y), progress),
    }
}

/// Renders one panel of a figure on the device.
pub fn render_device(ctx: &Context, fig: Figure, panel: Panel, size: u32) -> anyhow::Result<Vec<f32>> {
    let m =
        Source::Shipped.first(Kind::Figure(fig), |_| true)?.ok_or_else(|| anyhow!("no {fig:?} kernel is shipped"))?;
    Ok(figure::render(ctx, &m, panel, size)?.0)
}

/// Compares a device render with the CPU render.
pub fn compare(fig: Figure, panel: Panel, device: &[f32], cpu: &[f32]) -> ImageDiff {
    let mut d = ImageDiff { pixels: device.len(), ..Default::default() };
    for (&a, &b) in device.iter().zip(cpu) {
        d.exact += usize::from(a.to_bits() == b.to_bits());
        d.max_abs = d.max_abs.max((a - b).abs());
        d.max_levels = d.max_levels.max(grey(fig, panel, a).abs_diff(grey(fig, panel, b)));
    }
    d
}

fn save(path: &Path, size: u32, fig: Figure, panel: Panel, values: &[f32]) -> anyhow::Result<()> {
    let pixels: Vec<u8> = values.iter().map(|&v| grey(fig, panel, v)).collect();
    let write = || -> anyhow::Result<()> {
        let mut file = std::io::BufWriter::new(std::fs::File::create(path)?);
        let mut png = png::Encoder::new(&mut file, size, size);
        png.set_color(png::ColorType::Grayscale);
        png.set_depth(png::BitDepth::Eight);
        let mut w = png.write_header()?;
        w.write_image_data(&pixels)?;
        w.finish()?;
        std::io::Write::flush(&mut file)?;
        Ok(())
    };
    write().with_context(|| format!("cannot write {}", path.display()))
}

fn print_defects(a: &Defects, b: &Defects) -> Result<(), Failure> {
    outln!("\n{:<58} {:>14} {:>14}", "defect (same points for both)", "(a) classic", "(b) improved");
    let e = |what: &str, x: f64, y: f64, prec: usize| format!("{what:<58} {x:>14.prec$e} {y:>14.prec$e}");
    let f = |what: &str, x: f64, y: f64, prec: usize| format!("{what:<58} {x:>14.prec$} {y:>14.prec$}");
    let rows = [
        e("largest jump of d2n/dx2 across a cell face", a.d2_jump, b.d2_jump, 2),
        e(
            "largest jump of d(bump normal)/dx across a cell face",
            a.normal_derivative_jump,
            b.normal_derivative_jump,
            2,
        ),
        f("standard deviation of n", a.sigma, b.sigma, 4),
        f("share of samples with |n| > 3 sigma (Gaussian: 0.0027)", a.share_high, b.share_high, 6),
        f("99.99th percentile of |n| / sigma", a.q9999, b.q9999, 3),
        f("largest |n| / sigma", a.max_abs, b.max_abs, 3),
        f("kurtosis of n (Gaussian: 3)", a.kurtosis, b.kurtosis, 3),
        f(
            "directional bias: E[(grad . axis)^4] / E[(grad . diagonal)^4]",
            a.axis_diagonal_ratio,
            b.axis_diagonal_ratio,
            3,
        ),
    ];
    for row in rows {
        outln!("{row}");
    }
    Ok(())
}

/// The `--out` directory, made before the work. Until [`OutDir::keep`] (every
/// figure written) the files and directories it made are removed when it is dropped, so a
/// run that fails before it has all its figures leaves nothing behind (files that were
/// there before are overwritten, not removed).
struct OutDir {
    dir: PathBuf,
    /// The directories made, outermost first.
    made_dirs: Vec<PathBuf>,
    /// The files written that did not exist before.
    made_files: Vec<PathBuf>,
    keep: bool,
}

impl OutDir {
    /// Makes the directory (with its parents) and tries a file in it, before any work is
    /// done: one that cannot be made or written in (a file in its way, `/proc`, no
    /// permission) is refused with exit status 2. What it made goes again on failure.
    fn new(dir: &Path) -> Result<OutDir, Failure> {
        if let Some(file) = dir.ancestors().find(|a| a.exists() && !a.is_dir()) {
            let why = format!("{} is not a directory", file.display());
            return Err(Failure::input(anyhow!("--out {}: {why}", dir.display())));
        }
        let mut out = OutDir { dir: dir.to_path_buf(), made_dirs: Vec::new(), made_files: Vec::new(), keep: false };
        out.make()
            .and_then(|()| {
                tempfile::Builder::new()
                    .prefix(".inoise-paper")
                    .tempfile_in(&out.dir)
                    .map(drop)
                    .map_err(anyhow::Error::from)
            })
            .with_context(|| format!("--out {}: cannot write there", dir.display()))
            .map_err(Failure::input)?;
        Ok(out)
    }

    /// Makes the directory and its missing parents, remembering which it made.
    fn make(&mut self) -> anyhow::Result<()> {
        if !self.dir.is_dir() {
            let missing: Vec<PathBuf> = self
                .dir
                .ancestors()
                .take_while(|a| !a.as_os_str().is_empty() && !a.exists())
                .map(Path::to_path_buf)
                .collect();
            std::fs::create_dir_all(&self.dir).with_context(|| format!("cannot create {}", self.dir.display()))?;
            self.made_dirs.extend(missing.into_iter().rev());
        }
        Ok(())
    }

    /// The path of `name` in the directory, which is made (with its parents) if need be.
    fn file(&mut self, name: &str) -> anyhow::Result<PathBuf> {
        self.make()?;
        let path = self.dir.join(name);
        if !path.exists() {
            self.made_files.push(path.clone());
        }
        Ok(path)
    }

    /// The run went through: keep what was written.
    fn keep(mut self) {
        self.keep = true;
    }
}

impl Drop for OutDir {
    fn drop(&mut self) {
        if self.keep {
            return;
        }
        for f in &self.made_files {
            std::fs::remove_file(f).ok();
        }
        for d in self.made_dirs.iter().rev() {
            std::fs::remove_dir(d).ok();
        }
    }
}

/// `inoise paper`: the paper's Figures 1 and 2 and its defects as numbers.
pub fn run(args: &Args) -> Result<(), Failure> {
    if args.imp == Renderer::F32
        && let Some(option) = args.device.given()
    {
        return Err(Failure::input(anyhow!(
            "{option} does not apply with --impl f32: the figures are rendered on the CPU"
        )));
    }
    let mut out = OutDir::new(&args.out)?;
    let figs: &[Figure] = match args.figure {
        Figures::One => &[Figure::Fig1],
        Figures::Two => &[Figure::Fig2],
        Figures::All => &[Figure::Fig1, Figure::Fig2],
    };
    let ctx = match args.imp {
        Renderer::Vk => {
            let options = args.device.options(false);
            args.device.watch_memory();
            Some(Context::new(&options).map_err(Failure::device)?)
        }
        Renderer::F32 => None,
    };
    let noise = Noise::PERLIN;
    let pixels = (args.size as u64).pow(2);
    let cpu_work = figs.len() as u64 * 2 * pixels;
    let bar = if args.quiet { ProgressBar::hidden() } else { ProgressBar::new(cpu_work) };
    bar.set_style(
        ProgressStyle::with_template("{msg:>22} [{bar:30}] {percent}% ({eta})").expect("static").progress_chars("=> "),
    );
    let mut written = Vec::new();
    let mut diffs = Vec::new();
    for &fig in figs {
        for panel in Panel::BOTH {
            bar.set_message(format!("figure {}{}", number(fig), panel.letter()));
            let cpu = render_cpu(&noise, fig, panel, args.size, &|n| bar.inc(n));
            let image = match &ctx {
                Some(ctx) => {
                    let device = render_device(ctx, fig, panel, args.size)?;
                    diffs.push((fig, panel, compare(fig, panel, &device, &cpu)));
                    device
                }
                None => cpu,
            };
            let path = out.file(&format!("fig{}{}.png", number(fig), panel.letter()))?;
            save(&path, args.size, fig, panel, &image)?;
            written.push(path);
        }
    }
    // Every figure is written: they are the run's result whatever follows (even where they
    // differ beyond the bounds, or standard output closes).
    out.keep();
    bar.set_message("defects");
    let a = figures::defects(&noise, Panel::Classic, args.samples as usize, 2002);
    let b = figures::defects(&noise, Panel::Improved, args.samples as usize, 2002);
    bar.finish_and_clear();

    let on = match &ctx {
        Some(c) => format!("rendered on {}", c.device_info().name),
        None => "rendered on the CPU (--impl f32)".to_string(),
    };
    outln!("{on}, {0}x{0}:", args.size);
    for p in &written {
        outln!("  {}", p.display());
    }
    for (fig, panel, d) in &diffs {
        outln!(
            "  device vs CPU, figure {}{}: {} of {} pixels bit-identical, max |diff| {:.2e}, max {} grey level(s){}",
            number(*fig),
            panel.letter(),
            d.exact,
            d.pixels,
            d.max_abs,
            d.max_levels,
            if *fig == Figure::Fig1 { format!(" (bound {FIG1_LEVELS_BOUND})") } else { " (bound: exact)".into() }
        );
    }
    print_defects(&a, &b)?;
    speed(ctx.as_ref())?;
    let bad = diffs.iter().any(|(fig, _, d)| match fig {
        Figure::Fig1 => d.max_levels > FIG1_LEVELS_BOUND,
        Figure::Fig2 => d.exact != d.pixels,
    });
    if bad {
        return Err(Failure {
            code: 1,
            error: anyhow!("the device's figures differ from the CPU's beyond the bounds above"),
        });
    }
    Ok(())
}

/// Interleaved improved/classic pairs of CPU runs the speed ratio is taken from.
const PAIRS: u64 = 15;

/// Paper §4: "the new algorithm runs approximately ten percent faster than the original",
/// as a ratio of throughputs measured in this run, on the CPU and (if any) on the device.
/// On the CPU the two run in interleaved pairs, improved then classic, and the ratio is that
/// of each one's best run: a load on the machine only ever slows a run, so the best of many
/// is the least disturbed, and interleaving gives both the same chances of a quiet moment.
fn speed(ctx: Option<&Context>) -> Result<(), Failure> {
    let pts = crate::timing::points(1 << 20);
    let mut sink = 0f32;
    let mut improved = || {
        sink += pts.iter().map(|p| inoise::noise3_f32(p[0], p[1], p[2])).sum::<f32>();
        pts.len() as u64
    };
    let mut sink_c = 0f32;
    let mut classic = || {
        sink_c += pts.iter().map(|p| inoise::classic3_f32(p[0], p[1], p[2])).sum::<f32>();
        pts.len() as u64
    };
    let pairs = crate::timing::time_cpu_pairs(PAIRS, &mut improved, &mut classic);
    std::hint::black_box((sink, sink_c));
    let best = |f: fn(&(f64, f64)) -> f64| pairs.iter().map(f).fold(0.0, f64::max);
    let (i, c) = (best(|p| p.0), best(|p| p.1));
    outln!("\npaper §4, improved vs classic speed (1,048,576 points):");
    outln!(
        "  CPU scalar f32 (best of {PAIRS} interleaved runs each): improved {i:.1} M/s, classic {c:.1} M/s, ratio {:.2}",
        i / c
    );
    if let Some(ctx) = ctx {
        // The two embedded-table point kernels, so the tables cost the same.
        let t = |f: PointFn| -> anyhow::Result<(String, f64)> {
            let m = Source::Shipped
                .first(Kind::Point(f), |t| t == Tables::Embedded)?
                .ok_or_else(|| anyhow!("no {f:?} kernel with embedded tables is shipped"))?;
            let runs = crate::kinds::time(ctx, &m, &pts, 5)?;
            Ok((m.name, crate::timing::median(runs)))
        };
        let ((ni, i), (nc, c)) = (t(PointFn::Noise)?, t(PointFn::Classic)?);
        outln!(
            "  device ({ni} vs {nc}, embedded tables, median of 5 each): improved {i:.1} M/s, classic {c:.1} M/s, \
             ratio {:.2}",
            i / c
        );
    }
    Ok(())
}
