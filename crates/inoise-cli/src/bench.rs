//! `inoise bench`: throughput of every kernel from timestamp queries (median of R runs
//! after a warm-up that absorbs the JIT), next to the CPU paths, in one run, as ratios to
//! a named baseline. Each kernel's output is checked on a sample so a fast wrong kernel
//! cannot win.

use crate::Failure;
use crate::check::targets;
use crate::devices::parse_selector;
use crate::kernels::{self, Target};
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
    /// Only this module (a manifest name).
    #[arg(long)]
    pub module: Option<String>,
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

pub(crate) fn points(n: u64) -> Vec<[f32; 3]> {
    let mut r = SplitMix64::new(0xbe_c4);
    (0..n).map(|_| [0; 3].map(|_: i32| (r.next_f64() * 512.0 - 256.0) as f32)).collect()
}

/// Times one kernel: a warm-up run, then `repeat` timed runs; checks a sample.
pub(crate) fn time_kernel(ctx: &Context, t: &Target, pts: &[[f32; 3]], repeat: u64) -> anyhow::Result<f64> {
    ensure!(!t.function.cells() && !t.function.image(), "only vec3 point kernels are benchmarked");
    let outs = t.function.outputs();
    let mut times = Vec::new();
    let mut got = Vec::new();
    for run in 0..=repeat {
        let (values, stats) = kernels::run_points(ctx, t, kernels::Points::Vec3(pts), &|_| {})?;
        let ns = stats.gpu_ns_total.unwrap_or(stats.wall.as_nanos() as f64);
        if run > 0 {
            times.push(pts.len() as f64 / ns * 1e3);
        }
        got = values;
    }
    let noise = t.noise();
    for i in (0..pts.len()).step_by((pts.len() / 997).max(1)) {
        let (want, _) = kernels::reference(&noise, t.function, pts[i]);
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
    Ok(median(times))
}

pub(crate) fn time_cpu(repeat: u64, mut f: impl FnMut() -> u64) -> f64 {
    let mut v = Vec::new();
    for run in 0..=repeat {
        let t = Instant::now();
        let n = f();
        if run > 0 {
            v.push(n as f64 / t.elapsed().as_secs_f64() / 1e6);
        }
    }
    median(v)
}

/// The CPU paths on the same points: scalar f64 and f32, batch f32 (one thread, and
/// all threads with the `rayon` path).
fn cpu_paths(pts: &[[f32; 3]], repeat: u64) -> Vec<Measure> {
    let n = inoise::Noise::PERLIN;
    let mut out = vec![0f32; pts.len()];
    let mut sink = 0f64;
    let mut m = Vec::new();
    let mut add = |name: &str, msps: f64| m.push(Measure { name: name.into(), on: "cpu", msps, peer: false });
    add(
        "cpu scalar f64",
        time_cpu(repeat, || {
            sink += pts.iter().map(|p| inoise::noise3(p[0] as f64, p[1] as f64, p[2] as f64)).sum::<f64>();
            pts.len() as u64
        }),
    );
    add(
        "cpu scalar f32",
        time_cpu(repeat, || {
            sink += pts.iter().map(|p| inoise::noise3_f32(p[0], p[1], p[2]) as f64).sum::<f64>();
            pts.len() as u64
        }),
    );
    add(
        "cpu batch f32 (1 thread)",
        time_cpu(repeat, || {
            inoise::noise3_batch_f32(&n, pts, &mut out).expect("same lengths");
            pts.len() as u64
        }),
    );
    add(
        "cpu batch f32 (all threads)",
        time_cpu(repeat, || {
            inoise::batch::noise3_batch_f32_par(&n, pts, &mut out).expect("same lengths");
            pts.len() as u64
        }),
    );
    std::hint::black_box(sink);
    m
}

pub fn run(args: &Args) -> Result<(), Failure> {
    let all = targets(args.module.as_deref()).map_err(Failure::input)?;
    let targets: Vec<Target> = all.into_iter().filter(|t| !t.function.cells() && !t.function.image()).collect();
    let options = ContextOptions { validation: false, device: args.device.clone(), ..Default::default() };
    let ctx = Context::new(&options).map_err(|e| Failure::from(anyhow::Error::new(e)))?;
    println!("device: {}", ctx.device_info());
    println!("N = {} points, median of {} runs after a warm-up", args.n, args.repeat);
    let pts = points(args.n);
    let bar = if args.quiet { ProgressBar::hidden() } else { ProgressBar::new(targets.len() as u64 + 1) };
    bar.set_style(
        ProgressStyle::with_template("{msg:>24} [{bar:30}] {pos}/{len}").expect("static").progress_chars("=> "),
    );
    let mut rows = Vec::new();
    for t in &targets {
        bar.set_message(t.name.clone());
        let msps = time_kernel(&ctx, t, &pts, args.repeat).with_context(|| format!("module {}", t.name))?;
        rows.push(Measure { name: t.name.clone(), on: "device", msps, peer: false });
        bar.inc(1);
    }
    bar.set_message("cpu paths");
    rows.extend(cpu_paths(&pts, args.repeat));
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
