//! `inoise bench`: throughput of every kernel from timestamp queries (median of R runs
//! after a warm-up that absorbs the JIT), next to the CPU paths, in one run, as ratios to
//! a named baseline. Each kernel's output is checked on a sample so a fast wrong kernel
//! cannot win (a peer, which is not Perlin's function, is timed but not checked). Grid
//! kernels make their own points: they are timed on an image of the same size.

use crate::Failure;
use crate::check::targets;
use crate::devices::parse_selector;
use crate::kernels::{self, Function, Grid, Target};
use anyhow::{Context as _, anyhow, ensure};
use indicatif::{ProgressBar, ProgressStyle};
use inoise::prng::SplitMix64;
use inoise_vk::{Context, ContextOptions, DeviceSelector};
use std::path::PathBuf;
use std::time::Instant;

/// The kernel every ratio is taken against.
pub const BASELINE: &str = "noise_hash_buffer";

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Device: an index from `inoise devices`, a name substring, or `default`.
    #[arg(long, value_parser = parse_selector, default_value = "default")]
    pub device: DeviceSelector,
    /// Points per run.
    #[arg(long, default_value_t = 4_194_304, value_parser = clap::value_parser!(u64).range(1024..=67_108_864))]
    pub n: u64,
    /// Timed runs per kernel (after one warm-up); the median is reported.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u64).range(1..=100))]
    pub repeat: u64,
    /// Only this module (a manifest name or a `.spv` file implementing SPEC §12).
    #[arg(long)]
    pub module: Option<String>,
    /// Also time these `.spv` files (point-kernel interface, SPEC §12), in the same run.
    #[arg(long, value_name = "FILE.spv")]
    pub also: Vec<PathBuf>,
    /// Report the fastest timed run instead of the median (other load only slows runs down).
    #[arg(long)]
    pub best: bool,
    /// Leave out the CPU paths.
    #[arg(long)]
    pub no_cpu: bool,
    /// Also write the results as JSON.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// One measured path.
#[derive(Clone, Debug)]
pub struct Measure {
    /// Kernel or CPU path.
    pub name: String,
    /// Where it ran.
    pub on: &'static str,
    /// Median M samples/s.
    pub msps: f64,
    /// Not Perlin's function (a peer timed for comparison).
    pub peer: bool,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The statistic reported over the timed runs (throughputs).
fn summary(v: Vec<f64>, best: bool) -> f64 {
    if best { v.into_iter().fold(0.0, f64::max) } else { median(v) }
}

pub(crate) fn points(n: u64) -> Vec<[f32; 3]> {
    let mut r = SplitMix64::new(0xbe_c4);
    (0..n).map(|_| [0; 3].map(|_: i32| (r.next_f64() * 512.0 - 256.0) as f32)).collect()
}

/// Times one kernel: a warm-up run, then `repeat` timed runs; checks a sample.
pub(crate) fn time_kernel(ctx: &Context, t: &Target, pts: &[[f32; 3]], repeat: u64) -> anyhow::Result<f64> {
    time_kernel_runs(ctx, t, pts, repeat).map(median)
}

/// The image every grid kernel is timed on: `n` pixels, 1024 a row, across the whole period.
fn bench_grid(n: u64) -> Grid {
    let width = 1024;
    let height = (n / 1024) as u32;
    Grid { width, height, z: 17.37, origin: [-256.71, -255.93], scale: [0.5011, 512.0 / height as f32] }
}

/// Times a grid kernel (`noise_grid`, ...) on [`bench_grid`]: throughputs of the timed runs.
fn time_grid_runs(ctx: &Context, t: &Target, n: u64, repeat: u64) -> anyhow::Result<Vec<f64>> {
    let grid = bench_grid(n);
    let n = grid.width * grid.height;
    let mut times = Vec::new();
    let mut got = Vec::new();
    for run in 0..=repeat {
        let (values, stats) = kernels::run_image(ctx, t, n, &grid.push(), &[])?;
        let ns = stats.gpu_ns_total.unwrap_or(stats.wall.as_nanos() as f64);
        if run > 0 {
            times.push(n as f64 / ns * 1e3);
        }
        got = values;
    }
    let noise = t.noise();
    for i in (0..n).step_by((n as usize / 997).max(1)) {
        let (want, _) = kernels::reference_noise_grid(&noise, t.function, grid.point(i));
        ensure!(
            crate::report::same(got[i as usize], want),
            "{}: pixel {i} is {} but the reference gives {want}: a wrong kernel is not benchmarked",
            t.name,
            got[i as usize]
        );
    }
    Ok(times)
}

/// Throughputs of the timed runs of a point kernel (a peer's outputs are not checked:
/// it has no reference). Cell kernels get the same points split into cell + fraction.
fn time_kernel_runs(ctx: &Context, t: &Target, pts: &[[f32; 3]], repeat: u64) -> anyhow::Result<Vec<f64>> {
    ensure!(!t.function.image(), "image kernels are timed by time_grid_runs");
    let outs = t.function.outputs();
    let cells: Vec<([i32; 3], [f32; 3])> =
        if t.function.cells() { pts.iter().map(|&p| kernels::split_cell(p)).collect() } else { Vec::new() };
    let input = if t.function.cells() { kernels::Points::Cells(&cells) } else { kernels::Points::Vec3(pts) };
    let mut times = Vec::new();
    let mut got = Vec::new();
    for run in 0..=repeat {
        let (values, stats) = kernels::run_points(ctx, t, input, &|_| {})?;
        let ns = stats.gpu_ns_total.unwrap_or(stats.wall.as_nanos() as f64);
        if run > 0 {
            times.push(pts.len() as f64 / ns * 1e3);
        }
        got = values;
    }
    if t.function == Function::Peer {
        return Ok(times);
    }
    let noise = t.noise();
    for i in (0..pts.len()).step_by((pts.len() / 997).max(1)) {
        let (want, _) = if t.function.cells() {
            kernels::reference_cell(&noise, t.function, cells[i].0, cells[i].1)
        } else {
            kernels::reference(&noise, t.function, pts[i])
        };
        for k in 0..outs {
            ensure!(
                crate::report::same(got[i * outs + k], want[k]),
                "{}: output {i}.{k} is {} but the reference gives {}: a wrong kernel is not benchmarked",
                t.name,
                got[i * outs + k],
                want[k]
            );
        }
    }
    Ok(times)
}

pub(crate) fn time_cpu(repeat: u64, f: impl FnMut() -> u64) -> f64 {
    median(time_cpu_runs(repeat, f))
}

fn time_cpu_runs(repeat: u64, mut f: impl FnMut() -> u64) -> Vec<f64> {
    let mut v = Vec::new();
    for run in 0..=repeat {
        let t = Instant::now();
        let n = f();
        if run > 0 {
            v.push(n as f64 / t.elapsed().as_secs_f64() / 1e6);
        }
    }
    v
}

fn summary_cpu(repeat: u64, best: bool, f: impl FnMut() -> u64) -> f64 {
    summary(time_cpu_runs(repeat, f), best)
}

/// The CPU paths on the same points: scalar f64 and f32, batch f32 (one thread, and
/// all threads with the `rayon` path).
fn cpu_paths(pts: &[[f32; 3]], repeat: u64, best: bool) -> Vec<Measure> {
    let n = inoise::Noise::PERLIN;
    let mut out = vec![0f32; pts.len()];
    let mut sink = 0f64;
    let mut m = Vec::new();
    let mut add = |name: &str, msps: f64| m.push(Measure { name: name.into(), on: "cpu", msps, peer: false });
    add(
        "cpu scalar f64",
        summary_cpu(repeat, best, || {
            sink += pts.iter().map(|p| inoise::noise3(p[0] as f64, p[1] as f64, p[2] as f64)).sum::<f64>();
            pts.len() as u64
        }),
    );
    add(
        "cpu scalar f32",
        summary_cpu(repeat, best, || {
            sink += pts.iter().map(|p| inoise::noise3_f32(p[0], p[1], p[2]) as f64).sum::<f64>();
            pts.len() as u64
        }),
    );
    add(
        "cpu batch f32 (1 thread)",
        summary_cpu(repeat, best, || {
            inoise::noise3_batch_f32(&n, pts, &mut out).expect("same lengths");
            pts.len() as u64
        }),
    );
    add(
        "cpu batch f32 (all threads)",
        summary_cpu(repeat, best, || {
            inoise::batch::noise3_batch_f32_par(&n, pts, &mut out).expect("same lengths");
            pts.len() as u64
        }),
    );
    std::hint::black_box(sink);
    m
}

pub fn run(args: &Args) -> Result<(), Failure> {
    let mut all = targets(args.module.as_deref()).map_err(Failure::input)?;
    if args.module.is_none() {
        // `targets` leaves the peers out (nothing to check them against); bench times them.
        for m in inoise_shaders::MODULES {
            let t = Target::shipped(m).map_err(Failure::input)?;
            if t.function == Function::Peer {
                all.push(t);
            }
        }
    }
    // Every point kernel (vec3 and cell), the grid kernels that evaluate plain noise, and the
    // peers. `fbm_grid` and the figure kernels are not per-point noise and are not timed.
    let mut targets: Vec<Target> = all.into_iter().filter(|t| !t.function.image() || t.function.noise_grid()).collect();
    for path in &args.also {
        targets.push(Target::user_file(path).map_err(Failure::input)?);
    }
    let options = ContextOptions { validation: false, device: args.device.clone(), ..Default::default() };
    let ctx = Context::new(&options).map_err(|e| Failure::from(anyhow::Error::new(e)))?;
    println!("device: {}", ctx.device_info());
    let stat = if args.best { "fastest" } else { "median" };
    println!("N = {} points, {stat} of {} runs after a warm-up", args.n, args.repeat);
    let pts = points(args.n);
    let bar = if args.quiet { ProgressBar::hidden() } else { ProgressBar::new(targets.len() as u64 + 1) };
    bar.set_style(
        ProgressStyle::with_template("{msg:>24} [{bar:30}] {pos}/{len}").expect("static").progress_chars("=> "),
    );
    let mut rows = Vec::new();
    for t in &targets {
        bar.set_message(t.name.clone());
        let runs = if t.function.noise_grid() {
            time_grid_runs(&ctx, t, args.n, args.repeat)
        } else {
            time_kernel_runs(&ctx, t, &pts, args.repeat)
        };
        let msps = summary(runs.with_context(|| format!("module {}", t.name))?, args.best);
        rows.push(Measure { name: t.name.clone(), on: "device", msps, peer: t.function == Function::Peer });
        bar.inc(1);
    }
    if !args.no_cpu {
        bar.set_message("cpu paths");
        rows.extend(cpu_paths(&pts, args.repeat, args.best));
    }
    bar.finish_and_clear();
    let base = rows.iter().find(|r| r.name == BASELINE).map(|r| r.msps);
    println!("{:<28} {:>7} {:>12} {:>10}", "path", "on", "M samples/s", "ratio");
    for r in &rows {
        let ratio = base.map_or("-".to_string(), |b| format!("{:.2}x", r.msps / b));
        println!(
            "{:<28} {:>7} {:>12.2} {:>10}{}",
            r.name,
            r.on,
            r.msps,
            ratio,
            if r.peer { "  (peer: not Perlin's function)" } else { "" }
        );
    }
    match base {
        Some(_) => println!("ratios are to {BASELINE} (the `hash & 15` kernel with the table in a storage buffer)"),
        None => println!("(baseline {BASELINE} not run: no ratios)"),
    }
    if let Some(path) = &args.json {
        let json = serde_json::json!({
            "device": ctx.device_info().name, "n": args.n, "repeat": args.repeat, "baseline": BASELINE,
            "results": rows.iter().map(|r| serde_json::json!({"name": r.name, "on": r.on, "msps": r.msps, "peer": r.peer,
                "ratio": base.map(|b| r.msps / b)})).collect::<Vec<_>>(),
        });
        std::fs::write(path, serde_json::to_string_pretty(&json).map_err(|e| anyhow!(e))?)
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(())
}
