//! What the options commands share mean: which modules `--module` and `--manifest` select
//! (`check`, `bench`), the `--json` file opened before the run, and the fractal sum's
//! `--shape` (`eval`, `bake`).

use crate::Failure;
use crate::modules::{LoadedModule, Source};
use anyhow::{Context as _, anyhow};
use clap::ValueEnum as _;
use inoise::Shape;
use std::path::{Path, PathBuf};

/// The API a device command runs the kernels through (`--api`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Api {
    /// Vulkan through `inoise-vk`: the SPIR-V modules, as shipped.
    #[default]
    Vulkan,
    /// WebGPU through wgpu: the WGSL kernels, on the backend `--backend` names.
    Wgpu,
    /// OpenGL or OpenGL ES through EGL: the GLSL include compiled by the driver.
    Gl,
}

/// wgpu's backend (`--backend`, with `--api wgpu`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Backend {
    /// Vulkan.
    Vulkan,
    /// OpenGL / OpenGL ES (EGL on Linux).
    Gl,
    /// Metal (macOS, iOS).
    Metal,
    /// Direct3D 12 (Windows).
    Dx12,
}

/// What a user's `.spv` module computes (`check --module FILE.spv --computes`): the point
/// function its output is compared with. The interface tells the input and the number of
/// outputs, not the function: classic noise and 2-D noise read and write what Improved Noise
/// does.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Computes {
    /// Improved Noise, 3-D (`noise_hash`): one float a point.
    Noise,
    /// Improved Noise with its gradient (`noise_grad`): four floats a point.
    NoiseGrad,
    /// Periodic Improved Noise (`noise_periodic`), the period in the push constants.
    NoisePeriodic,
    /// Perlin's 1985 noise (`classic`).
    Classic,
    /// Perlin's 1985 noise with its gradient (`classic_grad`).
    ClassicGrad,
    /// 2-D Improved Noise at the point's x, y (`noise2`).
    Noise2,
    /// 2-D Improved Noise with its gradient (`noise2_grad`): three floats a point.
    Noise2Grad,
    /// Improved Noise of a cell + fraction point (`noise_cell`).
    Cell,
    /// The same with its gradient (`noise_cell_grad`).
    CellGrad,
}

impl Computes {
    /// The kind of kernel that computes it.
    pub fn kind(self) -> inoise_shaders::Kind {
        use inoise_shaders::{CellFn, Kind, PointFn};
        match self {
            Computes::Noise => Kind::Point(PointFn::Noise),
            Computes::NoiseGrad => Kind::Point(PointFn::NoiseGrad),
            Computes::NoisePeriodic => Kind::Point(PointFn::NoisePeriodic),
            Computes::Classic => Kind::Point(PointFn::Classic),
            Computes::ClassicGrad => Kind::Point(PointFn::ClassicGrad),
            Computes::Noise2 => Kind::Point(PointFn::Noise2),
            Computes::Noise2Grad => Kind::Point(PointFn::Noise2Grad),
            Computes::Cell => Kind::Cell(CellFn::Noise),
            Computes::CellGrad => Kind::Cell(CellFn::NoiseGrad),
        }
    }

    /// Gives `m` (a user's module, its kind read from its interface) this function, or says why
    /// its interface cannot compute it.
    pub fn apply(self, m: &mut LoadedModule) -> anyhow::Result<()> {
        use inoise_shaders::{Kind, PointFn};
        let (want, read) = (self.kind(), m.kind);
        let periodic = |k: Kind| k == Kind::Point(PointFn::NoisePeriodic);
        anyhow::ensure!(
            want.input() == read.input() && want.outputs() == read.outputs() && periodic(want) == periodic(read),
            "{}: --computes {}: the module's interface is that of {read:?} ({:?} in, {} floats out{}), not {want:?}'s \
             ({:?} in, {} floats out{})",
            m.name,
            self.to_possible_value().expect("no skipped variants").get_name(),
            read.input(),
            read.outputs(),
            if periodic(read) { ", a period" } else { "" },
            want.input(),
            want.outputs(),
            if periodic(want) { ", a period" } else { "" },
        );
        m.kind = want;
        Ok(())
    }
}

/// What each octave adds (`--shape`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ShapeArg {
    /// fBm: `amp * n` (with one octave, the periodic noise itself).
    Fbm,
    /// Turbulence: `amp * |n|`.
    Turbulence,
    /// Ridged: `amp * (offset - |n|)^2`.
    Ridged,
}

impl ShapeArg {
    /// The shape it names.
    pub fn shape(self) -> Shape {
        match self {
            ShapeArg::Fbm => Shape::Fbm,
            ShapeArg::Turbulence => Shape::Turbulence,
            ShapeArg::Ridged => Shape::Ridged,
        }
    }

    /// How a message names it.
    pub fn name(self) -> &'static str {
        match self {
            ShapeArg::Fbm => "fBm",
            ShapeArg::Turbulence => "turbulence",
            ShapeArg::Ridged => "ridged",
        }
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
pub fn is_file(module: &str) -> bool {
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

/// The progress bar of a check over `total` points (hidden with `--quiet`), the row's name
/// right-aligned in `width` columns.
pub fn check_bar(total: u64, quiet: bool, width: usize) -> indicatif::ProgressBar {
    let bar = if quiet { indicatif::ProgressBar::hidden() } else { indicatif::ProgressBar::new(total) };
    bar.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{{msg:>{width}}} [{{bar:30}}] {{pos}}/{{len}} points ({{eta}})"
        ))
        .expect("static template")
        .progress_chars("=> "),
    );
    bar
}

/// How every check ends, whatever the API: the JSON file first (a reader of stdout that goes
/// away, `| head`, does not lose it), then the table, then the exit status: 1 when a row
/// failed, 3 when one could not be checked or none passed, else 0. `noun` names the rows in
/// the messages (`modules`, `kernels`, `rows`).
pub fn conclude(
    device: &crate::report::DeviceSummary,
    rows: &[crate::report::Row],
    json: Option<JsonOut>,
    noun: &str,
) -> Result<(), Failure> {
    if let Some(json) = json {
        json.write(&crate::report::to_json(device, rows))?;
    }
    let mut out = std::io::stdout().lock();
    crate::report::print_table(rows, &mut out).map_err(Failure::stdout)?;
    let c = crate::report::counts(rows);
    let n = rows.len();
    if c.failed > 0 {
        return Err(Failure { code: 1, error: anyhow!("{} of {n} {noun} failed", c.failed) });
    }
    if c.not_checked > 0 {
        return Err(Failure {
            code: 3,
            error: anyhow!("{} of {n} {noun} could not be checked here (the reason is in the table)", c.not_checked),
        });
    }
    if c.passed == 0 {
        return Err(Failure { code: 3, error: anyhow!("nothing is certified: none of the {n} {noun} passed here") });
    }
    Ok(())
}
