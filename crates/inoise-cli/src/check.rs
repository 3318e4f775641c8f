//! `inoise check`: run every module on a Vulkan device over the golden and adversarial
//! corpora and compare each output, bit for bit, with the Rust f32 mirror (and, for the
//! record, with the f64 reference).

use crate::Failure;
use crate::devices::parse_selector;
use crate::kernels::{self, Function, Grid, Points, Target};
use crate::paper::{self, Panel};
use crate::report::{self, Row, Tally};
use anyhow::{Context as _, anyhow};
use indicatif::{ProgressBar, ProgressStyle};
use inoise::corpus::{cell_corpus, corpora};
use inoise_vk::{Context, ContextOptions, DeviceSelector};
use std::path::{Path, PathBuf};
use std::time::Duration;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Device: an index from `inoise devices`, a name substring, or `default`.
    #[arg(long, value_parser = parse_selector, default_value = "default")]
    pub device: DeviceSelector,
    /// One module: a manifest name (`noise_hash`, ...) or a `.spv` file implementing the
    /// point-kernel interface of docs/SPEC.md §12.
    #[arg(long, value_name = "NAME|FILE.spv")]
    pub module: Option<String>,
    /// Points in each generated corpus (there are 7, plus the cell corpus).
    #[arg(long, default_value_t = 20_000, value_parser = clap::value_parser!(u64).range(1..=10_000_000))]
    pub points: u64,
    /// Seed of the generated corpora.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Also write the results as JSON.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Run without the Khronos validation layer (faster; messages cannot be checked).
    #[arg(long)]
    pub no_validation: bool,
}

/// The point sets every module is checked on.
pub struct Corpora {
    points: Vec<([f32; 3], &'static str)>,
    cells: Vec<([i32; 3], [f32; 3])>,
}

/// Published and hand-picked points, always first.
#[allow(clippy::approx_constant, reason = "3.14 is Perlin's published test input, not pi")]
const GOLDEN: [[f32; 3]; 6] = [
    [3.14, 42.0, 7.0],
    [0.5, 0.5, 0.5],
    [-0.5, -0.5, -0.5],
    [255.5, 256.5, -256.5],
    [1e-3, 0.999, 12.25],
    [0.0, 0.0, 0.0],
];

impl Corpora {
    /// The golden points, the adversarial corpora and the cell corpus.
    pub fn new(seed: u64, n: usize) -> Corpora {
        let mut points: Vec<([f32; 3], &'static str)> = GOLDEN.iter().map(|&p| (p, "golden")).collect();
        for c in corpora(seed, n) {
            points.extend(c.points.into_iter().map(|p| (p, c.name)));
        }
        // The cell kernels see the cell corpus (|cell| up to 2^31) and every vec3 point split.
        let mut cells = cell_corpus(seed, n).points;
        cells.extend(points.iter().map(|(p, _)| kernels::split_cell(*p)));
        Corpora { points, cells }
    }

    fn len(&self, f: Function) -> u64 {
        match f {
            Function::FbmGrid => (GRID.width * GRID.height * 3) as u64,
            f if f.noise_grid() => NOISE_GRIDS.iter().map(|g| (g.width * g.height) as u64).sum(),
            Function::Fig2 | Function::Fig1 => (FIG2_SIZE * FIG2_SIZE * 2) as u64,
            f if f.cells() => self.cells.len() as u64,
            _ => self.points.len() as u64,
        }
    }
}

/// The side of the Figure 2 image `paper_fig2` is checked on (both panels).
const FIG2_SIZE: u32 = 128;

/// The image `fbm_grid` is checked on (one chunk; three modes).
const GRID: Grid = Grid { width: 192, height: 160, z: 0.37, origin: [-3.7, 5.1], scale: [0.0371, 0.0413] };

/// The images `noise_grid` / `noise_gp_grid` are checked on: `GRID`, and one across the whole
/// period (every cell index along x and y, fractions everywhere in the cell).
const NOISE_GRIDS: [Grid; 2] =
    [GRID, Grid { width: 512, height: 384, z: -91.37, origin: [-300.71, -255.93], scale: [1.1713, 1.3391] }];

/// Runs one module over the corpora and compares it with the reference.
pub fn check_target(ctx: &Context, t: &Target, c: &Corpora, progress: &dyn Fn(u64)) -> anyhow::Result<Row> {
    let noise = t.noise();
    let mut tally = Tally::default();
    let mut time = Duration::ZERO;
    let mut gpu_time = true;
    let mut account = |stats: inoise_vk::RunStats| match stats.gpu_ns_total {
        Some(ns) => time += Duration::from_nanos(ns as u64),
        None => {
            gpu_time = false;
            time += stats.wall;
        }
    };
    let outs = t.function.outputs();

    anyhow::ensure!(t.function != Function::Peer, "{} is a peer, not Perlin's function: there is no reference", t.name);
    if t.function.noise_grid() {
        let mut base = 0u64;
        for (g, grid) in NOISE_GRIDS.iter().enumerate() {
            let n = grid.width * grid.height;
            let (got, stats) = kernels::run_image(ctx, t, n, &grid.push(), &[])?;
            account(stats);
            for (i, got) in got.into_iter().enumerate() {
                let p = grid.point(i as u32);
                let (want, reference) = kernels::reference_noise_grid(&noise, t.function, p);
                tally.add(base + i as u64, 0, || format!("grid {g} pixel {i} {p:?}"), got, want, reference);
            }
            base += n as u64;
            progress(n as u64);
        }
    } else if t.function == Function::FbmGrid {
        let n = GRID.width * GRID.height;
        for (mode, fractal) in kernels::grid_fractals() {
            let (got, stats) = kernels::run_image(ctx, t, n, &GRID.push(), &kernels::grid_spec(mode, &fractal))?;
            account(stats);
            for (i, got) in got.into_iter().enumerate() {
                let p = GRID.point(i as u32);
                let (want, reference) = kernels::reference_grid(&noise, mode, &fractal, p);
                let input = || format!("mode {mode} pixel {i} {p:?}");
                tally.add(i as u64, 0, input, got, want, reference);
            }
            progress(n as u64);
        }
    } else if t.function == Function::Fig2 {
        let size = FIG2_SIZE;
        for (basis, panel) in [(0, Panel::Classic), (1, Panel::Improved)] {
            let (got, stats) = kernels::run_image(ctx, t, size * size, &kernels::figure_push(size, basis), &[])?;
            account(stats);
            for (i, got) in got.into_iter().enumerate() {
                let (px, py) = (i as u32 % size, i as u32 / size);
                let want = paper::fig2_value(&noise, panel, px, py);
                let reference = paper::fig2_value_f64(&noise, panel, px, py);
                tally.add(i as u64, 0, || format!("panel {} pixel ({px}, {py})", panel.letter()), got, want, reference);
            }
            progress((size * size) as u64);
        }
    } else {
        let n = c.len(t.function);
        let vec3: Vec<[f32; 3]>;
        let points = if t.function.cells() {
            Points::Cells(&c.cells)
        } else {
            vec3 = c.points.iter().map(|(p, _)| *p).collect();
            Points::Vec3(&vec3)
        };
        let (got, stats) = kernels::run_points(ctx, t, points, progress)?;
        account(stats);
        for i in 0..n as usize {
            let (want, reference, input): ([f32; 4], [f64; 4], Box<dyn Fn() -> String>) = if t.function.cells() {
                let (cell, frac) = c.cells[i];
                let (w, r) = kernels::reference_cell(&noise, t.function, cell, frac);
                (w, r, Box::new(move || format!("cell {cell:?} + frac {frac:?}")))
            } else {
                let (p, set) = c.points[i];
                let (w, r) = kernels::reference(&noise, t.function, p);
                (w, r, Box::new(move || format!("{p:?} ({set})")))
            };
            for k in 0..outs {
                tally.add(i as u64, k, &input, got[i * outs + k], want[k], reference[k]);
            }
        }
    }
    let validation_messages = ctx.take_messages();
    for m in &validation_messages {
        eprintln!("validation ({}): {m}", t.name);
    }
    let points = c.len(t.function);
    Ok(Row { module: t.name.clone(), points, tally, time, gpu_time, validation_messages: validation_messages.len() })
}

/// The modules to check: all of the manifest, or the one named.
pub fn targets(module: Option<&str>) -> anyhow::Result<Vec<Target>> {
    match module {
        // Figure 1 shades with sqrt and pow, which Vulkan does not round correctly: it is
        // compared with the CPU within a bound by `inoise paper`, not checked for bits. A
        // peer is not Perlin's function: it has no reference.
        None => inoise_shaders::MODULES
            .iter()
            .map(|m| Target::shipped(m))
            .filter(|t| !matches!(t, Ok(t) if matches!(t.function, Function::Fig1 | Function::Peer)))
            .collect(),
        Some(m) if m.ends_with(".spv") || Path::new(m).is_file() => Ok(vec![Target::user_file(Path::new(m))?]),
        Some(name) => {
            let m = inoise_shaders::module(name).ok_or_else(|| {
                let names: Vec<&str> = inoise_shaders::MODULES.iter().map(|m| m.name).collect();
                anyhow!("no module {name:?} in the manifest; modules: {}", names.join(", "))
            })?;
            Ok(vec![Target::shipped(m)?])
        }
    }
}

pub fn run(args: &Args) -> Result<(), Failure> {
    let targets = targets(args.module.as_deref()).map_err(Failure::input)?;
    let options = ContextOptions { validation: !args.no_validation, device: args.device.clone(), ..Default::default() };
    let ctx = Context::new(&options).map_err(|e| Failure::from(anyhow::Error::new(e)))?;
    let info = ctx.device_info();
    println!("device: {info}");
    let corpora = Corpora::new(args.seed, args.points as usize);
    let total: u64 = targets.iter().map(|t| corpora.len(t.function)).sum();
    let bar = if args.quiet { ProgressBar::hidden() } else { ProgressBar::new(total) };
    bar.set_style(
        ProgressStyle::with_template("{msg:>18} [{bar:30}] {pos}/{len} points ({eta})")
            .expect("static template")
            .progress_chars("=> "),
    );
    let mut rows = Vec::new();
    for t in &targets {
        bar.set_message(t.name.clone());
        let row = check_target(&ctx, t, &corpora, &|n| bar.inc(n)).with_context(|| format!("module {}", t.name))?;
        rows.push(row);
    }
    bar.finish_and_clear();
    let mut out = std::io::stdout().lock();
    report::print_table(&rows, &mut out)?;
    if let Some(path) = &args.json {
        let json = report::to_json(info, &rows);
        std::fs::write(path, serde_json::to_string_pretty(&json).map_err(anyhow::Error::from)?)
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    if rows.iter().all(Row::passed) { Ok(()) } else { Err(Failure { code: 1, error: anyhow!("not conformant") }) }
}
