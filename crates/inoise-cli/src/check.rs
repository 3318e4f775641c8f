//! `inoise check`: run every module on a Vulkan device over the golden and adversarial
//! corpora and compare each output, bit for bit, with the Rust f32 mirror (and, for the
//! record, with the f64 reference).

use crate::devices::DeviceArgs;
use crate::kinds::{self, Tolerance, point::split_cell};
use crate::modules::{LoadedModule, Source};
use crate::report::{self, Bounds, OutOfBounds, Row};
use crate::{Failure, outln};
use anyhow::{Context as _, anyhow};
use indicatif::{ProgressBar, ProgressStyle};
use inoise::corpus::{CORPUS_NAMES, CellPoints, CorpusPoints};
use inoise_shaders::{Check, Kind};
use inoise_vk::Context;
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub device: DeviceArgs,
    /// One module: a manifest name (`noise_hash`, ...) or a `.spv` file implementing the
    /// point-kernel interface of docs/SPEC.md §12.
    #[arg(long, value_name = "NAME|FILE.spv", conflicts_with = "glsl")]
    pub module: Option<String>,
    /// A GLSL file of functions (no `#version`; it may `#include "inoise.glsl"`) holding the
    /// noise function `--function` names: it is wrapped in the point-kernel interface for each
    /// signature it has (`float|vec4 NAME(vec3)`, `float|vec4 NAME(ivec3, vec3)`, and the 2-D
    /// `float|vec3 NAME(vec2)`), compiled,
    /// audited and checked like a shipped module.
    #[arg(long, value_name = "FILE", requires = "function")]
    pub glsl: Option<PathBuf>,
    /// The function of `--glsl` to certify.
    #[arg(long, value_name = "NAME", requires = "glsl")]
    pub function: Option<String>,
    /// The modules of another tree's manifest (`DIR/spirv/manifest.json`, as `cargo xtask
    /// shaders --root DIR` writes it) instead of the shipped ones.
    #[arg(long, value_name = "FILE")]
    pub manifest: Option<PathBuf>,
    /// Points in each generated corpus (there are 8, plus the cell corpus) [default: 20000].
    /// Grid and figure kernels walk fixed images: for them alone it is a usage error.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=10_000_000))]
    pub points: Option<u64>,
    /// Seed of the generated corpora [default: 1]; like `--points`, only where a module
    /// reads the corpora.
    #[arg(long, value_parser = crate::parse_seed, allow_hyphen_values = true)]
    pub seed: Option<u64>,
    /// Also write the results as JSON (the file is opened before the run, so a path that
    /// cannot be written is refused at once).
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// `exact` (bit for bit, the default) or `contracted`: within the contracted profile's
    /// observed distance (docs/SPEC.md §13.2), for modules built from profiles that cannot say
    /// `precise`; point and cell kernels only, no NoContraction audit.
    #[arg(long, value_enum, default_value_t = Tolerance::Exact)]
    pub tolerance: Tolerance,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Run without the Khronos validation layer (faster; messages cannot be checked, and
    /// bounds are checked by guard regions only).
    #[arg(long)]
    pub no_validation: bool,
}

/// Points in each generated corpus of the run under GPU-assisted validation (docs/CONFORMANCE.md,
/// "Bounds"): 6 golden + 8 x 64 vec3 points, 64 + 518 cell points. It is 30 to almost 10000 times
/// slower than a plain run on lavapipe (device time per module), so it runs on this sample, before the full run.
pub const GPU_ASSISTED_POINTS: usize = 64;

/// The second context, with GPU-assisted validation, and the sample it runs; or why there is none.
pub type GpuAssisted = Result<(Context, Corpora), String>;

/// The GPU-assisted context on the device `options` select (validation forced on), and the
/// sample of the corpora of `seed`.
pub fn open_gpu_assisted(options: &inoise_vk::ContextOptions, seed: u64) -> GpuAssisted {
    let options = inoise_vk::ContextOptions { validation: true, gpu_assisted: true, ..options.clone() };
    let ctx = Context::new(&options).map_err(|e| format!("GPU-assisted validation unavailable: {e}"))?;
    // What the layer says while the context is made (its setup, the device's features) is
    // about the environment, not about a module: a note, never a module's failure.
    for msg in ctx.take_messages() {
        eprintln!("note: GPU-assisted validation setup: {msg}");
    }
    print_advice(&ctx, "GPU-assisted validation setup");
    Ok((ctx, Corpora::new(seed, GPU_ASSISTED_POINTS)))
}

/// Runs `m` under GPU-assisted validation where it can: `Ok(bounds)` when nothing was out of
/// bounds, `Err(row)` (a FAIL row) when something was, or the layer said anything else. Figures are not run (their fixed image
/// takes minutes under it: docs/CONFORMANCE.md).
fn gpu_assisted_run(av: &GpuAssisted, m: &LoadedModule, tolerance: Tolerance) -> Result<Bounds, Box<Row>> {
    let (ctx, sample) = match av {
        Err(why) => return Ok(Bounds::GuardsOnly(why.clone())),
        Ok(_) if matches!(m.kind, Kind::Figure(_)) => {
            return Ok(Bounds::GuardsOnly("a figure is not run under GPU-assisted validation".into()));
        }
        Ok((ctx, sample)) => (ctx, sample),
    };
    let r = kinds::check(ctx, m, sample, tolerance, &|_| {});
    let messages = ctx.take_messages();
    for msg in &messages {
        eprintln!("validation, GPU-assisted ({}): {msg}", m.name);
    }
    print_advice(ctx, &m.name);
    match r {
        Ok(checked) if messages.is_empty() => Ok(Bounds::GuardsAndGpuAssisted { points: checked.points }),
        Ok(_) => Err(Box::new(Row::failed(&m.name, format!("{} GPU-assisted validation messages", messages.len())))),
        Err(e) => match OutOfBounds::find(&e) {
            Some(oob) => Err(Box::new(Row { out_of_bounds: Some(oob), ..Row::failed(&m.name, format!("{e:#}")) })),
            // Any other failure shows again in the full run, which reports it.
            None => Ok(Bounds::GuardsOnly(format!("the GPU-assisted run failed: {e:#}"))),
        },
    }
}

/// The point sets every module is checked on, as streams: a check takes them a chunk at a
/// time ([`kinds::point::CHUNK`]), so its memory does not grow with the number of points.
#[derive(Clone, Copy, Debug)]
pub struct Corpora {
    seed: u64,
    n: usize,
}

/// `--points` when it is not given.
pub const DEFAULT_POINTS: u64 = 20_000;
/// `--seed` when it is not given.
pub const DEFAULT_SEED: u64 = 1;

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
    /// The golden points, the adversarial corpora of `n` points each and the cell corpus.
    pub fn new(seed: u64, n: usize) -> Corpora {
        Corpora { seed, n }
    }

    /// The vec3 points with the name of their corpus: the golden points, then the corpora.
    pub fn points(&self) -> impl Iterator<Item = ([f32; 3], &'static str)> + use<> {
        let generated = CorpusPoints::new(self.seed, self.n).map(|(name, p)| (p, name));
        GOLDEN.map(|p| (p, "golden")).into_iter().chain(generated)
    }

    /// How many vec3 points there are.
    pub fn points_len(&self) -> u64 {
        (GOLDEN.len() + CORPUS_NAMES.len() * self.n) as u64
    }

    /// The cell + fraction points: the cell corpus (|cell| up to 2^31), then every vec3
    /// point split.
    pub fn cells(&self) -> impl Iterator<Item = ([i32; 3], [f32; 3])> + use<> {
        CellPoints::new(self.seed, self.n).chain(self.points().map(|(p, _)| split_cell(p)))
    }

    /// How many cell + fraction points there are.
    pub fn cells_len(&self) -> u64 {
        self.n as u64 + self.points_len()
    }
}

/// Runs one module over the corpora and compares it with the reference, first under
/// GPU-assisted validation where `av` has it: a module found out of bounds there is not run
/// again (out-of-bounds reads have crashed SwiftShader).
pub fn check_module(
    ctx: &Context,
    av: &GpuAssisted,
    m: &LoadedModule,
    c: &Corpora,
    tolerance: Tolerance,
    progress: &dyn Fn(u64),
) -> anyhow::Result<Row> {
    let start = std::time::Instant::now();
    let bounds = gpu_assisted_run(av, m, tolerance);
    let ran = av.is_ok() && !matches!(m.kind, Kind::Figure(_));
    let gpu_assisted_time = if ran { start.elapsed() } else { std::time::Duration::ZERO };
    let bounds = match bounds {
        Ok(bounds) => bounds,
        Err(failed) => return Ok(Row { gpu_assisted_time, ..*failed }),
    };
    // The module is run and compared either way; without NoContraction everywhere it is
    // not certified, since a device that contracts may return other bits (lavapipe and
    // SwiftShader never do, so only the module itself can tell). With the contracted
    // tolerance contraction is what is allowed for, so the audit does not apply.
    let audit = inoise_reflect::audit::contraction_audit(&m.words)?;
    // CPU drivers stop a runaway loop themselves (lavapipe after 65535 iterations), so a loop
    // that would hang a GPU can compute the right values here: each loop must be proven to end.
    let loops = inoise_reflect::loops::loop_audit(&m.words)?;
    let r = kinds::check(ctx, m, c, tolerance, progress)?;
    let validation_messages = ctx.take_messages();
    for msg in &validation_messages {
        eprintln!("validation ({}): {msg}", m.name);
    }
    print_notes(ctx, &m.name);
    Ok(Row {
        module: m.name.clone(),
        points: r.points,
        tally: r.tally,
        time: r.time,
        gpu_time: r.gpu_time,
        gpu_assisted_time,
        validation_messages: validation_messages.len(),
        uncontracted: if tolerance == Tolerance::Exact { audit.lacking() } else { 0 },
        unproven_loops: loops
            .unproven
            .iter()
            .map(|l| format!("{l}, so it may not end on a GPU (CPU drivers stop such a loop themselves)"))
            .collect(),
        not_supported: None,
        not_checked: None,
        error: None,
        bounds,
        out_of_bounds: None,
    })
}

/// The loader's and the layer's general remarks (e.g. that `VK_INSTANCE_LAYERS` added layers)
/// and the best-practices advice, on stderr: they are about the environment or the style, so
/// they never fail a module.
pub fn print_notes(ctx: &Context, what: &str) {
    for note in ctx.take_notes() {
        eprintln!("note: {note}");
    }
    print_advice(ctx, what);
}

/// The best-practices advice the layer gave on `what` (where the user enabled those checks),
/// on stderr: advice on style and speed, not a finding about the module, so it fails nothing.
fn print_advice(ctx: &Context, what: &str) {
    for advice in ctx.take_advice() {
        eprintln!("note: best practices ({what}): {advice}");
    }
}

/// The modules to run: every module of `source` that `keep` accepts, or the one named (a
/// manifest name, or a `.spv` file implementing SPEC §12).
pub fn select(
    source: &Source,
    module: Option<&str>,
    keep: impl Fn(&LoadedModule) -> bool,
) -> anyhow::Result<Vec<LoadedModule>> {
    match module {
        None => Ok(source.modules()?.into_iter().filter(keep).collect()),
        Some(m) if is_file(m) => Ok(vec![LoadedModule::user_file(Path::new(m))?]),
        Some(name) => Ok(vec![source.module(name)?]),
    }
}

/// The modules source of `--manifest`.
pub fn source(manifest: Option<&Path>) -> Source {
    manifest.map_or(Source::Shipped, |p| Source::Manifest(p.to_path_buf()))
}

/// `--manifest` names where modules come from by name: with `--glsl` or a `.spv` file there
/// is no name to look up, so it does not apply.
pub fn manifest_applies(manifest: Option<&Path>, module: Option<&str>, glsl: bool) -> Result<(), Failure> {
    let Some(manifest) = manifest else { return Ok(()) };
    let why = if glsl {
        "--glsl wraps a function of its own"
    } else if module.is_some_and(is_file) {
        "--module names a .spv file"
    } else {
        return Ok(());
    };
    Err(Failure::input(anyhow!("--manifest {} does not apply: {why}, not a module of a manifest", manifest.display())))
}

/// Whether `--module` names a file rather than a manifest entry.
fn is_file(module: &str) -> bool {
    module.ends_with(".spv") || Path::new(module).is_file()
}

/// A `--json` file, opened (created if need be) before the run so that a path that cannot
/// be written is a usage error at once rather than after the run; written at the end. A
/// file this run created and never wrote is removed again, so a run that fails leaves
/// nothing behind.
pub struct JsonOut {
    path: PathBuf,
    file: std::fs::File,
    created: bool,
    written: bool,
}

impl JsonOut {
    /// Opens `path` for writing without truncating it yet (exit 2 if it cannot be).
    pub fn open(path: &Path) -> Result<JsonOut, Failure> {
        let created = !path.exists();
        let file = std::fs::OpenOptions::new()
            .write(true)
            .create(true)
            .truncate(false)
            .open(path)
            .with_context(|| format!("--json {}: cannot be written", path.display()))
            .map_err(Failure::input)?;
        Ok(JsonOut { path: path.to_path_buf(), file, created, written: false })
    }

    /// Replaces the file's contents with `json`. A write that fails here (a full disk) is the
    /// environment: exit 3.
    pub fn write(mut self, json: &serde_json::Value) -> Result<(), Failure> {
        use std::io::Write as _;
        self.written = true;
        let text = serde_json::to_string_pretty(json).map_err(anyhow::Error::from)?;
        let mut f = &self.file;
        f.set_len(0)
            .and_then(|()| f.write_all(text.as_bytes()))
            .and_then(|()| f.flush())
            .with_context(|| format!("cannot write {}", self.path.display()))
            .map_err(|error| Failure { code: 3, error })
    }
}

impl Drop for JsonOut {
    fn drop(&mut self) {
        if self.created && !self.written {
            std::fs::remove_file(&self.path).ok();
        }
    }
}

/// `inoise check`. Each module is checked in a child process of this executable, started as
/// `<exe> check-one` ([`crate::isolate`]): the `inoise` binary, or any other whose `main`
/// hands that command to [`crate::isolate::run_child`].
pub fn run(args: &Args) -> Result<(), Failure> {
    manifest_applies(args.manifest.as_deref(), args.module.as_deref(), args.glsl.is_some())?;
    // Every module checked bit for bit; those compared within a bound (`inoise paper`) and
    // the peers (no reference) are left out unless named, and then refused with the reason.
    let source = source(args.manifest.as_deref());
    let (wrapped, modules) = match (&args.glsl, &args.function) {
        (Some(file), Some(function)) => {
            let w = crate::glsl::wrap(file, function)?;
            let mut modules = Vec::new();
            for (sig, spv) in &w.modules {
                let label = format!("{function} ({})", sig.label);
                let shown = format!("{} (--function {label})", file.display());
                let mut m = LoadedModule::user_file_as(spv, &shown, label).map_err(Failure::input)?;
                // The interface cannot tell a 2-D value from a 3-D one (both vec4 in, float out):
                // the wrapper says which it calls.
                m.kind = sig.kind;
                modules.push(m);
            }
            (Some(w), modules)
        }
        _ => (None, select(&source, args.module.as_deref(), |m| m.check == Check::Exact).map_err(Failure::input)?),
    };
    // Nothing to check certifies nothing: a manifest without a module checked bit for bit is
    // refused rather than reported as `0 passed, 0 failed`.
    if modules.is_empty() {
        let what = match &args.manifest {
            Some(path) => format!("--manifest {}", path.display()),
            None => "the shipped manifest".to_string(),
        };
        return Err(Failure::input(anyhow!(
            "{what} has no module that is checked bit for bit (`check = \"exact\"`): nothing to certify"
        )));
    }
    // The contracted bound is stated for point and cell kernels: the others are left out,
    // or refused when named.
    let contracted = |m: &LoadedModule| matches!(m.kind, Kind::Point(_) | Kind::Cell(_));
    let modules: Vec<LoadedModule> = match (args.tolerance, args.module.is_some()) {
        (Tolerance::Contracted, false) => modules.into_iter().filter(contracted).collect(),
        (Tolerance::Contracted, true) if !modules.iter().all(contracted) => {
            return Err(Failure::input(anyhow!("--tolerance contracted: no contracted bound is stated for this kind")));
        }
        _ => modules,
    };
    if modules.is_empty() {
        return Err(Failure::input(anyhow!(
            "--tolerance contracted: no module is a point or cell kernel, the kinds the contracted bound is stated for"
        )));
    }
    if let Some(m) = modules.iter().find(|m| m.check != Check::Exact) {
        let why = match m.check {
            Check::Bound => "is compared within a stated bound by `inoise paper`, not bit for bit",
            _ => "is a peer, not Perlin's function: there is no reference",
        };
        return Err(Failure::input(anyhow!("{} {why}", m.name)));
    }
    // Grid and figure kernels walk fixed images: the corpora's size and seed are theirs to
    // ignore, so naming either where only such modules run is a usage error.
    if !modules.iter().any(|m| matches!(m.kind, Kind::Point(_) | Kind::Cell(_))) {
        let given = [(args.points.is_some(), "--points"), (args.seed.is_some(), "--seed")];
        if let Some((_, option)) = given.iter().find(|(given, _)| *given) {
            return Err(Failure::input(anyhow!(
                "{option} does not apply to {}: grid and figure kernels walk fixed images, not the generated corpora",
                modules.iter().map(|m| m.name.as_str()).collect::<Vec<_>>().join(", ")
            )));
        }
    }
    let json = args.json.as_deref().map(JsonOut::open).transpose()?;
    let validation = !args.no_validation;
    // The device is opened once before any module, in a child process (this one never
    // loads the driver): for the line that names it, and so that the environment's errors
    // (no device, no validation layer, an address space too small to open it) end the
    // command with their exit status. Each module is then checked in a process of its own
    // (`isolate`), so that one module's crash, runaway compilation or device fault cannot
    // change another module's verdict.
    let info = crate::isolate::probe(&crate::isolate::job(None, args, validation))?;
    outln!("device: {}", info.line);
    let corpora = Corpora::new(args.seed.unwrap_or(DEFAULT_SEED), args.points.unwrap_or(DEFAULT_POINTS) as usize);
    let total: u64 = modules.iter().map(|m| kinds::check_len(m, &corpora)).sum();
    let bar = if args.quiet { ProgressBar::hidden() } else { ProgressBar::new(total) };
    bar.set_style(
        ProgressStyle::with_template("{msg:>18} [{bar:30}] {pos}/{len} points ({eta})")
            .expect("static template")
            .progress_chars("=> "),
    );
    let mut rows = Vec::new();
    for m in &modules {
        bar.set_message(m.name.clone());
        let job = crate::isolate::job(Some(m), args, validation);
        let echo = bar.clone();
        let (row, advice) = crate::isolate::check_in_child(&job, &m.words, &|n| bar.inc(n), move |line| {
            echo.suspend(|| eprintln!("{line}"))
        })
        .map_err(|error| Failure { code: 3, error })?;
        // A device fault ends the module's child, not the run: the next module runs in a
        // fresh process. What the user can do about the fault is said here.
        if let Some(advice) = advice {
            bar.suspend(|| eprintln!("inoise: module {}: {advice}", m.name));
        }
        rows.push(row);
    }
    bar.finish_and_clear();
    // The file first: a reader of stdout that goes away (`| head`) does not lose it.
    if let Some(json) = json {
        json.write(&report::to_json(&info, &rows))?;
    }
    let mut out = std::io::stdout().lock();
    report::print_table(&rows, &mut out).map_err(Failure::stdout)?;
    drop(wrapped);
    let c = report::counts(&rows);
    let n = rows.len();
    if c.failed > 0 {
        return Err(Failure { code: 1, error: anyhow!("{} of {n} modules failed", c.failed) });
    }
    if c.not_checked > 0 {
        return Err(Failure {
            code: 3,
            error: anyhow!("{} of {n} modules could not be checked here (the reason is in the table)", c.not_checked),
        });
    }
    if c.passed == 0 {
        return Err(Failure {
            code: 3,
            error: anyhow!("nothing is certified: no module of the {n} is supported by this device"),
        });
    }
    Ok(())
}
