//! `inoise check --api gl` and `inoise devices --api gl`: the GLSL include compiled by an
//! OpenGL or OpenGL ES driver, through EGL.
//!
//! Every shipped point and cell kernel runs as a compute shader on GL 4.30 core, GLSL ES 3.10
//! (no `precise`) and GLSL ES 3.20; the 2-D function, value and value + gradient, runs in a
//! fragment shader into a float target on GLSL 3.30 core and ES 3.00 (no `precise`) and on
//! GLSL 4.00 core and ES 3.20. The corpora, the comparison with the f32 mirror and its
//! flush-to-zero form, the rows and the exit statuses are the Vulkan check's. Each row runs
//! in a child process of its own ([`crate::isolate`]), which opens EGL and the row's profile:
//! a profile the driver cannot open is that row's `not supported`, and a driver that crashes,
//! or a child that passes `--memory-limit`, ends that row's child alone (its row says how it
//! ended); the next row runs in a fresh process. A probe child opens EGL and the first
//! profile it can first, for the line that names the device and for the exit status of an
//! environment without EGL or a driver.

mod source;

use crate::check::Args;
use crate::conformance::{Corpora, DEFAULT_POINTS, DEFAULT_SEED, Tally};
use crate::isolate::{Report, Throttle, Work, send};
use crate::kinds::point::{Points, compare_corpora};
use crate::kinds::{Params, Tolerance};
use crate::modules::LoadedModule;
use crate::options::JsonOut;
use crate::report::{Bounds, DeviceSummary, Row};
use crate::{Failure, outln};
use anyhow::anyhow;
use inoise_gl::{Api, Dispatch, Egl, FragmentPass, Target, Version};
use inoise_shaders::{Check, Kind, PointFn};
use serde::{Deserialize, Serialize};
use std::time::Duration;

/// What to do where there is no EGL or no GL driver.
const SETUP: &str = "`cargo xtask setup` installs Mesa's EGL and GL drivers (libegl1, libegl-mesa0, libgl1-mesa-dri)";

/// The profiles the compute rows run on.
const COMPUTE: [Version; 3] = [Version::GL_4_3, Version::ES_3_1, Version::ES_3_2];
/// The profiles the fragment rows run on: without `precise` (3.30, ES 3.00) and with it.
const FRAGMENT: [Version; 4] = [Version::GL_3_3, Version::ES_3_0, Version::GL_4_0, Version::ES_3_2];
/// Pixels a row of a fragment pass; a pass is at most [`crate::kinds::point::CHUNK`] points.
const WIDTH: usize = 256;

/// How a row names its language level: `GL 4.30`, `ES 3.00`.
fn level(v: Version) -> String {
    let n = v.glsl_version();
    let api = if v.api == Api::Gl { "GL" } else { "ES" };
    format!("{api} {}.{:02}", n / 100, n % 100)
}

/// What a pass means where the language has no `precise`.
fn caveat(v: Version) -> Option<String> {
    (!v.has_precise()).then(|| {
        let es = if v.api == Api::Gles { " ES" } else { "" };
        let n = v.glsl_version();
        format!(
            "GLSL{es} {}.{:02} has no precise: this device did not contract on these points (docs/SPEC.md §13.2)",
            n / 100,
            n % 100
        )
    })
}

/// How accesses outside a buffer or texture were checked: by nothing the harness adds.
fn bounds(info: &inoise_gl::Info) -> Bounds {
    Bounds::ByApi(if info.robust_access {
        "robust buffer access is on (GL_CONTEXT_ROBUST_ACCESS): an access outside a buffer reads inside it or \
         zero and writes nowhere else; none is detected"
            .into()
    } else {
        "robust buffer access is off: GL leaves an access outside a buffer undefined, and none is detected".into()
    })
}

/// A failed run's driver message, on one line.
fn one_line(e: &inoise_gl::Error) -> String {
    e.to_string().lines().map(str::trim).filter(|l| !l.is_empty()).take(4).collect::<Vec<_>>().join(" | ")
}

/// One row to run: a module on a profile, as a compute shader or in a fragment pass.
struct Job {
    module: LoadedModule,
    defines: &'static [&'static str],
    version: Version,
    fragment: bool,
}

impl Job {
    fn name(&self) -> String {
        self.spec().name()
    }

    fn spec(&self) -> RowSpec {
        RowSpec { module: self.module.name.clone(), profile: self.version.into(), fragment: self.fragment }
    }
}

/// A context version, as a child is told it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Profile {
    /// OpenGL ES, not desktop GL.
    pub es: bool,
    /// Major version.
    pub major: u32,
    /// Minor version.
    pub minor: u32,
}

impl From<Version> for Profile {
    fn from(v: Version) -> Self {
        Profile { es: v.api == Api::Gles, major: v.major, minor: v.minor }
    }
}

impl From<Profile> for Version {
    fn from(p: Profile) -> Self {
        Version { api: if p.es { Api::Gles } else { Api::Gl }, major: p.major, minor: p.minor }
    }
}

/// One row of `inoise check --api gl`: a shipped module on a profile and stage.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RowSpec {
    /// The shipped module's name.
    pub module: String,
    /// The profile.
    pub profile: Profile,
    /// A fragment pass, not a compute shader.
    pub fragment: bool,
}

impl RowSpec {
    /// The row's name: `noise_hash (GL 4.30 compute)`.
    pub fn name(&self) -> String {
        let stage = if self.fragment { "fragment" } else { "compute" };
        format!("{} ({} {stage})", self.module, level(self.profile.into()))
    }
}

/// What one child of `inoise check --api gl` checks ([`Work::Gl`]).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Task {
    /// The row, or none: the probe, which opens EGL and the first of [`Task::profiles`] the
    /// driver can, and reports the device.
    pub row: Option<RowSpec>,
    /// The profiles of the run, in order (the probe's).
    pub profiles: Vec<Profile>,
    /// The corpora's seed.
    pub seed: u64,
    /// Points in each corpus.
    pub points: u64,
    /// Bit for bit or within the contracted bound.
    pub tolerance: Tolerance,
    /// `--memory-limit`, in bytes.
    pub memory_limit: u64,
}

/// The device summary of the report: the context's renderer, vendor and versions, and EGL's.
fn summary(egl: &Egl, ctx: &inoise_gl::Context) -> DeviceSummary {
    let i = ctx.info();
    DeviceSummary {
        line: format!("{i}; {}", egl.describe()),
        name: i.renderer.clone(),
        device_type: "gl".into(),
        driver: i.vendor.clone(),
        driver_info: i.version.clone(),
        api_version: i.glsl_version.clone(),
    }
}

/// The child of a [`Task`]: opens EGL (none is exit status 3, with how to get it), then
/// reports the device of the first profile that opens (a probe; none is exit status 3) or
/// checks the row on its profile (one the driver cannot open is `not supported`).
pub fn run_child(task: Task) -> Result<(), Failure> {
    let egl = Egl::open().map_err(|e| Failure { code: 3, error: anyhow!("{e}: {SETUP}") })?;
    let Some(spec) = task.row else {
        let mut why = None;
        for &p in &task.profiles {
            match egl.context(p.into()) {
                Ok(ctx) => {
                    send(&Report::Device(summary(&egl, &ctx)));
                    return Ok(());
                }
                Err(e) => {
                    why.get_or_insert_with(|| not_supported("", &e).not_supported.unwrap_or_default());
                }
            }
        }
        let why = why.unwrap_or_default();
        return Err(Failure { code: 3, error: anyhow!("EGL opened no context of any profile ({why}): {SETUP}") });
    };
    let m = inoise_shaders::module(&spec.module)
        .ok_or_else(|| Failure::input(anyhow!("inoise check-one: no shipped module {}", spec.module)))?;
    let job = Job {
        module: LoadedModule::shipped(m),
        defines: m.defines,
        version: spec.profile.into(),
        fragment: spec.fragment,
    };
    let row = match egl.context(job.version) {
        Ok(ctx) => {
            let corpora = Corpora::new(task.seed, task.points as usize);
            let throttle = Throttle::default();
            let row = run(&ctx, &job, &corpora, task.tolerance, &|n| throttle.add(n));
            throttle.flush();
            row
        }
        Err(e) => not_supported(&job.name(), &e),
    };
    send(&Report::Row(Box::new(row)));
    Ok(())
}

/// `inoise check --api gl`.
pub fn check(args: &Args) -> Result<(), Failure> {
    let refuse = |option: &str, why: &str| Err(Failure::input(anyhow!("{option} {why}, not --api gl")));
    if args.wgsl.is_some() {
        return refuse("--wgsl", "applies to --api wgpu");
    }
    if args.glsl.is_some() {
        return refuse("--glsl", "applies to --api vulkan");
    }
    if args.backend.is_some() {
        return refuse("--backend", "applies to --api wgpu");
    }
    if args.manifest.is_some() {
        return refuse("--manifest", "names SPIR-V modules, which --api vulkan runs");
    }
    // `--memory-limit` bounds each row's child, as on Vulkan; the others are Vulkan's.
    let d = &args.device;
    let vulkan = [
        (d.device.is_some(), "--device"),
        (d.fence_timeout.is_some(), "--fence-timeout"),
        (d.compile_timeout.is_some(), "--compile-timeout"),
    ];
    if let Some((_, option)) = vulkan.into_iter().find(|(given, _)| *given) {
        return refuse(option, "applies to --api vulkan (EGL's display is the device here)");
    }
    if args.no_validation {
        return refuse("--no-validation", "applies to --api vulkan");
    }
    let selected = select(args.module.as_deref())?;
    let json = args.json.as_deref().map(JsonOut::open).transpose()?;
    let mut jobs = Vec::new();
    for version in COMPUTE {
        for m in &selected {
            jobs.push(Job { module: LoadedModule::shipped(m), defines: m.defines, version, fragment: false });
        }
    }
    if args.module.is_none() {
        for version in FRAGMENT {
            for name in ["noise2", "noise2_grad"] {
                let m = inoise_shaders::module(name).expect("a shipped module");
                jobs.push(Job { module: LoadedModule::shipped(m), defines: m.defines, version, fragment: true });
            }
        }
    }
    let mut profiles: Vec<Profile> = Vec::new();
    for p in jobs.iter().map(|j| Profile::from(j.version)) {
        if !profiles.contains(&p) {
            profiles.push(p);
        }
    }
    let task = |row: Option<RowSpec>| Task {
        row,
        profiles: profiles.clone(),
        seed: args.seed.unwrap_or(DEFAULT_SEED),
        points: args.points.unwrap_or(DEFAULT_POINTS),
        tolerance: args.tolerance,
        memory_limit: args.device.memory_limit(),
    };
    // EGL and the device are opened in a child first (this process never loads the
    // driver): the line that names the device is the first profile's that opens, and no EGL
    // or no profile at all ends the command with exit status 3.
    let info = crate::isolate::probe_work(&Work::Gl(task(None)), "EGL's GL contexts")?.device;
    outln!("device: {}", info.line);
    let corpora = Corpora::new(args.seed.unwrap_or(DEFAULT_SEED), args.points.unwrap_or(DEFAULT_POINTS) as usize);
    let total: u64 = jobs.iter().map(|j| crate::kinds::check_len(&j.module, &corpora)).sum();
    let bar = crate::options::check_bar(total, args.quiet, 30);
    let mut rows = Vec::new();
    let mut done = 0;
    for job in &jobs {
        bar.set_message(job.name());
        let echo = bar.clone();
        let (row, _) =
            crate::isolate::check_work(&Work::Gl(task(Some(job.spec()))), &[], &|n| bar.inc(n), move |line| {
                echo.suspend(|| eprintln!("{line}"))
            })
            .map_err(|error| Failure { code: 3, error })?;
        // A row not supported, or a child that ended early, reported less than its points.
        done += crate::kinds::check_len(&job.module, &corpora);
        bar.set_position(done);
        rows.push(row);
    }
    bar.finish_and_clear();
    crate::options::conclude(&info, &rows, json, "rows")
}

/// The shipped modules the compute rows run: every point and cell kernel checked bit for bit,
/// or the one `--module` names.
fn select(module: Option<&str>) -> Result<Vec<&'static inoise_shaders::Module>, Failure> {
    let runs = |m: &inoise_shaders::Module| matches!(m.kind, Kind::Point(_) | Kind::Cell(_)) && m.check == Check::Exact;
    match module {
        None => Ok(inoise_shaders::MODULES.iter().copied().filter(|m| runs(m)).collect()),
        Some(name) => {
            let m = inoise_shaders::module(name).ok_or_else(|| {
                Failure::input(anyhow!(
                    "--api gl: no shipped module is called `{name}` (a .spv file runs on --api vulkan)"
                ))
            })?;
            if !runs(m) {
                return Err(Failure::input(anyhow!(
                    "--api gl runs the point and cell kernels checked bit for bit; {name} is {:?}",
                    m.kind
                )));
            }
            Ok(vec![m])
        }
    }
}

fn not_supported(name: &str, e: &inoise_gl::Error) -> Row {
    let why = match e {
        inoise_gl::Error::NotSupported(why) => why.clone(),
        other => one_line(other),
    };
    Row::not_supported(name, why)
}

/// Checks one job: compiles its shader, runs it over the corpora a [`crate::kinds::point::CHUNK`] at a time and
/// compares every value.
fn run(ctx: &inoise_gl::Context, job: &Job, c: &Corpora, tolerance: Tolerance, progress: &dyn Fn(u64)) -> Row {
    let name = job.name();
    let m = &job.module;
    let line = job.version.glsl_version_line();
    let program = if job.fragment {
        let grad = m.kind == Kind::Point(PointFn::Noise2Grad);
        let fragment = source::fragment(&line, job.version.api == Api::Gles, grad);
        ctx.render_program(&inoise_gl::fullscreen_vertex_shader(&line), &fragment)
    } else {
        match source::compute(&line, m.kind, job.defines) {
            Some(src) => ctx.compute_program(&src),
            None => return Row::failed(&name, format!("{:?} has no GL entry point", m.kind)),
        }
    };
    let program = match program {
        Ok(p) => p,
        Err(e @ inoise_gl::Error::NotSupported(_)) => return not_supported(&name, &e),
        Err(e) => return Row::failed(&name, one_line(&e)),
    };
    let params = Params::CHECK;
    let tables = params.table_bytes(m);
    let local = source::local_size(job.defines) as usize;
    let outs = m.kind.outputs() as usize;
    let mut tally = Tally::default();
    let mut time = Duration::ZERO;
    let mut gpu_time = true;
    let result = compare_corpora(m, c, tolerance, &mut tally, progress, |pts| {
        let n = pts.len();
        let (got, stats) = if job.fragment {
            let Points::Points(p) = pts else { unreachable!("fragment rows take points") };
            let rows = n.div_ceil(WIDTH);
            let mut texels: Vec<f32> = p.iter().flatten().copied().collect();
            texels.resize(rows * WIDTH * 4, 0.0);
            let target = if outs == 1 { Target::R32F } else { Target::RGBA32F };
            let pass = FragmentPass { width: WIDTH as u32, height: rows as u32, input: &texels, target };
            let (values, stats) = ctx.fragment_pass(&program, &pass)?;
            let ch = target.channels();
            let values: Vec<f32> = (0..n).flat_map(|i| values[i * ch..i * ch + outs].to_vec()).collect();
            (values, stats)
        } else {
            let input = pts.bytes();
            let mut uniform = (n as u32).to_le_bytes().to_vec();
            uniform.resize(16, 0);
            let p = params.period.map(|v| v as i32);
            uniform.extend([p[0], p[1], p[2], 0].into_iter().flat_map(i32::to_le_bytes));
            let mut inputs = vec![(0, input.as_slice())];
            if let Some(t) = &tables {
                inputs.push((2, t.as_slice()));
            }
            let d = Dispatch {
                inputs: &inputs,
                output: (1, n * outs * 4),
                uniform: Some((0, &uniform)),
                groups: [n.div_ceil(local) as u32, 1, 1],
            };
            let (bytes, stats) = ctx.dispatch(&program, &d)?;
            (bytes.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect(), stats)
        };
        time += stats.time;
        gpu_time &= stats.gpu_time;
        Ok(got)
    });
    match result {
        Err(e @ inoise_gl::Error::NotSupported(_)) => not_supported(&name, &e),
        Err(e) => Row::failed(&name, one_line(&e)),
        Ok(points) => Row {
            points,
            tally,
            time,
            gpu_time,
            bounds: bounds(ctx.info()),
            caveat: caveat(job.version),
            ..Row::empty(&name)
        },
    }
}

/// `inoise devices --api gl`: the contexts EGL can open.
pub fn devices() -> Result<(), Failure> {
    let egl = Egl::open().map_err(|e| Failure { code: 3, error: anyhow!("{e}: {SETUP}") })?;
    outln!("{}", egl.describe());
    let mut any = false;
    let versions = [
        Version::GL_3_3,
        Version::GL_4_0,
        Version::GL_4_3,
        Version { api: Api::Gl, major: 4, minor: 6 },
        Version::ES_3_0,
        Version::ES_3_1,
        Version::ES_3_2,
    ];
    for v in versions {
        match egl.context(v) {
            Ok(ctx) => {
                any = true;
                let i = ctx.info();
                let robust = if i.robust_access { "robust buffer access" } else { "no robust buffer access" };
                outln!("  {v:<12} {i}; {robust}");
            }
            Err(inoise_gl::Error::NotSupported(why)) => outln!("  {v:<12} not supported ({why})"),
            Err(e) => outln!("  {v:<12} failed ({})", one_line(&e)),
        }
    }
    if !any {
        return Err(Failure { code: 3, error: anyhow!("EGL opened no GL or GL ES context: {SETUP}") });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_name_their_language_level() {
        assert_eq!(level(Version::GL_4_3), "GL 4.30");
        assert_eq!(level(Version::ES_3_0), "ES 3.00");
        assert!(caveat(Version::ES_3_1).unwrap().starts_with("GLSL ES 3.10 has no precise"));
        assert!(caveat(Version::GL_3_3).unwrap().starts_with("GLSL 3.30 has no precise"));
        assert_eq!(caveat(Version::ES_3_2), None);
    }
}
