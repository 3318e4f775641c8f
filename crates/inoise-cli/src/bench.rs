//! `inoise bench`: throughput of every kernel from timestamp queries (median of R runs
//! after a warm-up that absorbs the JIT), next to the CPU paths, in one run, as ratios to
//! a named baseline. Each kernel's output is checked on a sample so a fast wrong kernel
//! cannot win (a peer, which is not Perlin's function, is timed but not checked). Grid
//! kernels make their own points: they are timed on an image of the same size. Which
//! modules are timed is the catalogue's `timed`; how, their kind's (`crate::kinds`).

use crate::devices::DeviceArgs;
use crate::kinds;
use crate::modules::LoadedModule;
use crate::options::{JsonOut, manifest_applies, select, source};
use crate::timing::{median, points, time_cpu_runs};
use crate::{Failure, outln};
use anyhow::anyhow;
use indicatif::{ProgressBar, ProgressStyle};
use inoise_shaders::{GridFn, Kind, PointFn, Tables};
use inoise_vk::Context;
use std::path::PathBuf;

/// What every ratio is taken against: the first module computing `noise` at vec3 points
/// with its tables in a plain storage buffer (the simplest device path).
fn is_baseline(m: &LoadedModule) -> bool {
    m.kind == Kind::Point(PointFn::Noise) && m.tables == Tables::Buffer
}

/// The options of `inoise bench`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Which device.
    #[command(flatten)]
    pub device: DeviceArgs,
    /// Points per run.
    #[arg(long, default_value_t = 4_194_304, value_parser = clap::value_parser!(u64).range(1024..=67_108_864))]
    pub n: u64,
    /// Timed runs per kernel (after one warm-up); the median is reported.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u64).range(1..=100))]
    pub repeat: u64,
    /// Only this module (a manifest name or a `.spv` file implementing SPEC §12).
    #[arg(long)]
    pub module: Option<String>,
    /// The modules of another tree's manifest (`DIR/spirv/manifest.json`).
    #[arg(long, value_name = "FILE")]
    pub manifest: Option<PathBuf>,
    /// Also time these `.spv` files (point-kernel interface, SPEC §12), in the same run.
    #[arg(long, value_name = "FILE.spv")]
    pub also: Vec<PathBuf>,
    /// Report the fastest timed run instead of the median (other load only slows runs down).
    #[arg(long)]
    pub best: bool,
    /// Leave out the CPU paths.
    #[arg(long)]
    pub no_cpu: bool,
    /// Also write the results as JSON (opened before the run: a path that cannot be written
    /// is refused at once).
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
    /// The path the ratios are taken against.
    pub baseline: bool,
}

/// The statistic reported over the timed runs (throughputs).
fn summary(v: Vec<f64>, best: bool) -> f64 {
    if best { v.into_iter().fold(0.0, f64::max) } else { median(v) }
}

fn summary_cpu(repeat: u64, best: bool, f: impl FnMut() -> u64) -> f64 {
    summary(time_cpu_runs(repeat, f), best)
}

/// The CPU paths on the x, y, z of the same points: scalar f64 and f32, batch f32 (one thread, and
/// all threads with the `rayon` path).
fn cpu_paths(pts: &[[f32; 3]], repeat: u64, best: bool) -> Vec<Measure> {
    let n = inoise::Noise::PERLIN;
    let mut out = vec![0f32; pts.len()];
    let mut sink = 0f64;
    let mut m = Vec::new();
    let mut add =
        |name: &str, msps: f64| m.push(Measure { name: name.into(), on: "cpu", msps, peer: false, baseline: false });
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

/// Whether `m` has a timing loop: a figure, or a fractal or tiling grid, is not per-point noise.
fn timeable(m: &LoadedModule) -> bool {
    !matches!(
        m.kind,
        Kind::Figure(_) | Kind::Grid(GridFn::Fractal | GridFn::Fractal2 | GridFn::Tiled2 | GridFn::Tiled3)
    )
}

/// `inoise bench`: times the modules on the device (and the CPU paths beside them).
pub fn run(args: &Args) -> Result<(), Failure> {
    manifest_applies(args.manifest.as_deref(), args.module.as_deref(), false)?;
    let source = source(args.manifest.as_deref());
    let mut targets = select(&source, args.module.as_deref(), |m| m.timed && timeable(m)).map_err(Failure::input)?;
    for path in &args.also {
        targets.push(LoadedModule::user_file(path).map_err(Failure::input)?);
    }
    if let Some(m) = targets.iter().find(|m| !timeable(m)) {
        return Err(Failure::input(anyhow!(
            "{}: a {:?} kernel is not per-point noise and has no timing loop",
            m.name,
            m.kind
        )));
    }
    let json = args.json.as_deref().map(JsonOut::open).transpose()?;
    let options = args.device.options(false);
    args.device.watch_memory();
    let ctx = Context::new(&options).map_err(Failure::device)?;
    outln!("device: {}", ctx.device_info());
    let stat = if args.best { "fastest" } else { "median" };
    outln!("N = {} points, {stat} of {} runs after a warm-up", args.n, args.repeat);
    let pts = points(args.n);
    let bar = if args.quiet { ProgressBar::hidden() } else { ProgressBar::new(targets.len() as u64 + 1) };
    bar.set_style(
        ProgressStyle::with_template("{msg:>24} [{bar:30}] {pos}/{len}").expect("static").progress_chars("=> "),
    );
    let mut rows = Vec::new();
    for t in &targets {
        bar.set_message(t.name.clone());
        let runs = match kinds::time(&ctx, t, &pts, args.repeat) {
            Ok(runs) => runs,
            // A module the device cannot run is left out of the table; the others still run.
            Err(e) if crate::report::not_supported(&e).is_some() => {
                bar.suspend(|| eprintln!("module {}: not supported on this device: {e:#}", t.name));
                bar.inc(1);
                continue;
            }
            Err(e) => return Err(e.context(format!("module {}", t.name)).into()),
        };
        let msps = summary(runs, args.best);
        rows.push(Measure {
            name: t.name.clone(),
            on: "device",
            msps,
            peer: t.kind == Kind::Peer,
            baseline: is_baseline(t),
        });
        bar.inc(1);
    }
    if !args.no_cpu {
        bar.set_message("cpu paths");
        let xyz: Vec<[f32; 3]> = pts.iter().map(|&[x, y, z, _]| [x, y, z]).collect();
        rows.extend(cpu_paths(&xyz, args.repeat, args.best));
    }
    bar.finish_and_clear();
    let baseline = rows.iter().find(|r| r.baseline).map(|r| r.name.clone());
    let base = rows.iter().find(|r| r.baseline).map(|r| r.msps);
    // The file first: a reader of stdout that goes away (`| head`) does not lose it.
    if let Some(out) = json {
        let json = serde_json::json!({
            "device": ctx.device_info().name, "n": args.n, "repeat": args.repeat, "baseline": baseline,
            "results": rows.iter().map(|r| serde_json::json!({"name": r.name, "on": r.on, "msps": r.msps, "peer": r.peer,
                "ratio": base.map(|b| r.msps / b)})).collect::<Vec<_>>(),
        });
        out.write(&json)?;
    }
    outln!("{:<28} {:>7} {:>12} {:>10}", "path", "on", "M samples/s", "ratio");
    for r in &rows {
        let ratio = base.map_or("-".to_string(), |b| format!("{:.2}x", r.msps / b));
        outln!(
            "{:<28} {:>7} {:>12.2} {:>10}{}",
            r.name,
            r.on,
            r.msps,
            ratio,
            if r.peer { "  (peer: not Perlin's function)" } else { "" }
        );
    }
    match &baseline {
        Some(b) => outln!("ratios are to {b} (the `hash & 15` kernel with the table in a storage buffer)"),
        None => outln!("(no baseline, a `noise` kernel with a table buffer, was run: no ratios)"),
    }
    Ok(())
}
