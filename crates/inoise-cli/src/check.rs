//! `inoise check`: run every module on a Vulkan device over the golden and adversarial
//! corpora and compare each output, bit for bit, with the Rust f32 mirror (and, for the
//! record, with the f64 reference).

use crate::conformance::{Corpora, DEFAULT_POINTS, DEFAULT_SEED};
use crate::devices::DeviceArgs;
use crate::isolate::{Job, Selector};
use crate::kinds::{self, Tolerance};
use crate::modules::LoadedModule;
use crate::options::{Api, Backend, Computes, JsonOut, manifest_applies, select, source};
use crate::{Failure, outln};
use anyhow::anyhow;
use inoise_shaders::{Check, Kind};
use std::path::PathBuf;

/// The options of `inoise check`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Which device.
    #[command(flatten)]
    pub device: DeviceArgs,
    /// The API the kernels run through: `vulkan` (the SPIR-V modules), `wgpu` (the WGSL
    /// kernels through wgpu) or `gl` (the GLSL include compiled by an OpenGL or OpenGL ES
    /// driver). With `wgpu`: the 15 WebGPU-core kernels (or the one `--module` names), on the
    /// adapter `--backend` and `--device` select (as `inoise devices --api wgpu` lists them),
    /// each on a fresh device, over the same corpora; a pass carries WGSL's contraction caveat.
    /// `--points`, `--seed`, `--tolerance`, `--fence-timeout` (one dispatch), `--json` and
    /// `--quiet` apply, and `--memory-limit` bounds each kernel's child process (each kernel,
    /// as each module on Vulkan, is checked in a process of its own); `--manifest`, `--glsl`,
    /// `--no-validation` (wgpu always validates) and `--compile-timeout` are usage errors.
    #[arg(long, value_enum, default_value_t = Api::Vulkan)]
    pub api: Api,
    /// wgpu's backend, with `--api wgpu` or `--wgsl` [default: any; the first adapter wgpu
    /// finds, Vulkan before GL].
    #[arg(long, value_enum)]
    pub backend: Option<Backend>,
    /// A WGSL file holding the noise function `--function` names (implies `--api wgpu`): it is
    /// wrapped in the WebGPU kernel interface and checked like a shipped kernel, one row. Its
    /// signature (read by naga) must be `fn NAME(vec3<f32>) -> f32 | vec4<f32>` (value, value +
    /// gradient), `(vec3<i32>, vec3<f32>)` (cell forms) or `(vec2<f32>) -> f32 | vec3<f32>`
    /// (2-D). When the file uses a name that starts with `inoise_` and declares none, the WGSL
    /// library (`INOISE_WGSL`) is appended to it.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["glsl", "module"])]
    pub wgsl: Option<PathBuf>,
    /// One module: a manifest name (`noise_hash`, ...) or a `.spv` file implementing the
    /// point-kernel interface of docs/SPEC.md §12.
    #[arg(long, value_name = "NAME|FILE.spv", conflicts_with = "glsl")]
    pub module: Option<String>,
    /// What the `--module FILE.spv` computes, which its interface cannot tell: classic noise
    /// and 2-D noise read and write what Improved Noise does [default: read from the interface:
    /// noise, noise-grad, noise-periodic, noise2-grad, cell or cell-grad].
    #[arg(long, value_enum, value_name = "FUNCTION", requires = "module")]
    pub computes: Option<Computes>,
    /// A GLSL file of functions (no `#version`; it may `#include "inoise.glsl"`) holding the
    /// noise function `--function` names: it is wrapped in the point-kernel interface for each
    /// signature it has (`float|vec4 NAME(vec3)`, `float|vec4 NAME(ivec3, vec3)`, and the 2-D
    /// `float|vec3 NAME(vec2)`), compiled,
    /// audited and checked like a shipped module.
    #[arg(long, value_name = "FILE", requires = "function")]
    pub glsl: Option<PathBuf>,
    /// The function of `--glsl` or `--wgsl` to certify.
    #[arg(long, value_name = "NAME")]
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

/// `inoise check`. Each module is checked in a child process of this executable, started as
/// `<exe> check-one` ([`crate::isolate`]): the `inoise` binary, or any other whose `main`
/// hands that command to [`crate::isolate::run_child`].
pub fn run(args: &Args) -> Result<(), Failure> {
    if args.function.is_some() && args.glsl.is_none() && args.wgsl.is_none() {
        return Err(Failure::input(anyhow!("--function names a function of --glsl FILE or --wgsl FILE: give one")));
    }
    if args.computes.is_some() && (args.api != Api::Vulkan || args.wgsl.is_some()) {
        return Err(Failure::input(anyhow!("--computes applies to a .spv file, which only --api vulkan runs")));
    }
    match (args.api, &args.wgsl) {
        (Api::Gl, _) => return crate::gl::check(args),
        (Api::Wgpu, _) | (_, Some(_)) => return crate::webgpu::check(args),
        (Api::Vulkan, None) => {}
    }
    if let Some(backend) = args.backend {
        return Err(Failure::input(anyhow!("--backend {backend:?} applies to --api wgpu, not --api vulkan")));
    }
    manifest_applies(args.manifest.as_deref(), args.module.as_deref(), args.glsl.is_some())?;
    // Every module checked bit for bit; those compared within a bound (`inoise paper`) and
    // the peers (no reference) are left out unless named, and then refused with the reason.
    let source = source(args.manifest.as_deref());
    let (wrapped, modules) = match (&args.glsl, &args.function) {
        (Some(file), Some(function)) => {
            let w = crate::glsl::wrap(file, function)?;
            let mut modules = Vec::new();
            for (sig, spv) in &w.modules {
                let label = format!("{function} ({})", sig.label());
                let shown = format!("{} (--function {label})", file.display());
                let mut m = LoadedModule::user_file_as(spv, &shown, label).map_err(Failure::input)?;
                // The interface cannot tell a 2-D value from a 3-D one (both vec4 in, float out):
                // the wrapper says which it calls.
                m.kind = sig.kind;
                modules.push(m);
            }
            (Some(w), modules)
        }
        _ => {
            let mut modules =
                select(&source, args.module.as_deref(), |m| m.check == Check::Exact).map_err(Failure::input)?;
            if let Some(computes) = args.computes {
                let file = args.module.as_deref().is_some_and(crate::options::is_file);
                if !file {
                    return Err(Failure::input(anyhow!(
                        "--computes applies to a .spv file: a shipped module's function is its manifest entry's"
                    )));
                }
                for m in &mut modules {
                    computes.apply(m).map_err(Failure::input)?;
                }
            }
            (None, modules)
        }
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
    let info = crate::isolate::probe(&job(None, args, validation))?;
    outln!("device: {}", info.line);
    let corpora = Corpora::new(args.seed.unwrap_or(DEFAULT_SEED), args.points.unwrap_or(DEFAULT_POINTS) as usize);
    let total: u64 = modules.iter().map(|m| kinds::check_len(m, &corpora)).sum();
    let bar = crate::options::check_bar(total, args.quiet, 18);
    let mut rows = Vec::new();
    for m in &modules {
        bar.set_message(m.name.clone());
        let job = job(Some(m), args, validation);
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
    let end = crate::options::conclude(&info, &rows, json, "modules");
    drop(wrapped);
    end
}

/// The child's job for `m` (`None`: the probe that opens the device): everything but the
/// words, which follow.
pub fn job(m: Option<&LoadedModule>, args: &Args, validation: bool) -> Job {
    let options = args.device.options(validation);
    Job {
        module: m.map(|m| LoadedModule { words: Vec::new(), ..m.clone() }),
        words: m.map_or(0, |m| m.words.len()),
        seed: args.seed.unwrap_or(DEFAULT_SEED),
        points: args.points.unwrap_or(DEFAULT_POINTS),
        tolerance: args.tolerance,
        device: Selector::from(&options.device),
        validation,
        fence_timeout: options.fence_timeout,
        compile_timeout: options.compile_timeout,
        memory_limit: args.device.memory_limit(),
    }
}
