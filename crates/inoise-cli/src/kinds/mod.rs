//! One module per kind of kernel (`inoise_shaders::Kind`): each owns its input packing, its
//! reference and its run loop, for checking and for timing. [`check`] and [`time`] only pick
//! the kind's own code.

pub mod figure;
pub mod grid;
pub mod point;
pub mod tiled;

use crate::conformance::{Corpora, Tally};
use crate::modules::LoadedModule;
use anyhow::{Result, bail};
use inoise::{Noise, Perm};
use inoise_shaders::{Check, GridFn, Kind, Point, PointFn};
use std::time::Duration;

/// The noise configuration a module runs with: the permutation bound to a table buffer and
/// the period pushed to a periodic kernel. Modules with embedded tables use Perlin's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Params {
    /// Permutation seed for a table buffer (0 = Perlin's table).
    pub seed: u64,
    /// Period per axis for a periodic kernel.
    pub period: [u32; 3],
}

impl Params {
    /// What `inoise check` uses: a seeded permutation (so a table buffer proves a non-default
    /// table reaches the device) and periods that are odd, a power of two and the full 256.
    pub const CHECK: Params = Params { seed: 2002, period: [7, 16, 256] };

    /// The reference noise that `m` computes with these parameters.
    pub fn noise(&self, m: &LoadedModule) -> Noise {
        let base = if m.tables.buffer() { Noise::seeded(self.seed) } else { Noise::PERLIN };
        match m.kind {
            Kind::Point(PointFn::NoisePeriodic) => base.periodic(self.period).expect("periods are checked when set"),
            _ => base,
        }
    }

    /// The table buffer to bind to `m`, if it reads one (docs/SPEC.md §11).
    pub fn table_bytes(&self, m: &LoadedModule) -> Option<Vec<u8>> {
        m.tables.buffer().then(|| Perm::seeded(self.seed).gpu_words().iter().flat_map(|w| w.to_le_bytes()).collect())
    }
}

/// What a check accepts besides the two mirrors (the f32 profile and its flush-to-zero form).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize)]
pub enum Tolerance {
    /// Bit for bit.
    #[default]
    Exact,
    /// Within the contracted profile's observed distance (SPEC §13.2: 1.2e-6 for a value,
    /// 6.0e-6 for a gradient component), for profiles that cannot say `precise`. Point and
    /// cell kernels only; no NoContraction audit.
    Contracted,
}

impl Tolerance {
    /// The largest accepted |got - want| for output component `k` (0 = value).
    pub fn bound(self, k: usize) -> f32 {
        match (self, k) {
            (Tolerance::Exact, _) => 0.0,
            (Tolerance::Contracted, 0) => inoise::profile::CONTRACTED_VALUE_TOLERANCE,
            (Tolerance::Contracted, _) => inoise::profile::CONTRACTED_GRADIENT_TOLERANCE,
        }
    }
}

/// What a run of a module measured, for the conformance table.
#[derive(Debug, Default)]
pub struct Checked {
    /// The comparison with the reference.
    pub tally: Tally,
    /// Points evaluated.
    pub points: u64,
    /// Device time (timestamps) where every run had it, else wall time.
    pub time: Duration,
    /// Whether `time` comes from timestamps.
    pub gpu_time: bool,
}

impl Checked {
    fn new() -> Checked {
        Checked { gpu_time: true, ..Default::default() }
    }

    fn account(&mut self, stats: &inoise_vk::RunStats) {
        match stats.gpu_ns_total {
            Some(ns) => self.time += Duration::from_nanos(ns as u64),
            None => {
                self.gpu_time = false;
                self.time += stats.wall;
            }
        }
    }
}

/// Runs an image kernel (no input) that writes `n` floats, in one chunk: its pixel index
/// would restart in a second one.
fn run_image(
    ctx: &inoise_vk::Context,
    m: &LoadedModule,
    spec: &[(u32, [u8; 4])],
    push: &[u8],
    resident: &[&inoise_vk::Buffer],
    n: u32,
) -> Result<(Vec<f32>, inoise_vk::RunStats)> {
    let pipeline = m.pipeline(ctx, spec)?;
    let mut out = vec![0u8; n as usize * 4];
    let stats = ctx.run_elementwise(
        &pipeline,
        inoise_vk::ElementwiseJob {
            n: n as u64,
            inputs: &[],
            outputs: &mut [(&mut out, 4)],
            resident_buffers: resident,
            push: &|_| push.to_vec(),
            progress: None,
        },
    )?;
    anyhow::ensure!(stats.chunks == 1, "{}: {n} pixels do not fit one chunk of the memory budget", m.name);
    Ok((out.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect(), stats))
}

/// Runs `m` over the corpora and compares every output with the reference, bit for bit (or
/// within `tolerance`).
pub fn check(
    ctx: &inoise_vk::Context,
    m: &LoadedModule,
    c: &Corpora,
    tolerance: Tolerance,
    progress: &dyn Fn(u64),
) -> Result<Checked> {
    match m.check {
        Check::Exact => {}
        Check::Bound => bail!("{} is compared within a stated bound by `inoise paper`, not bit for bit", m.name),
        Check::None => bail!("{} is a peer, not Perlin's function: there is no reference", m.name),
    }
    match m.kind {
        Kind::Point(_) | Kind::Cell(_) => point::check(ctx, m, c, tolerance, progress),
        _ if tolerance != Tolerance::Exact => bail!("{}: no contracted bound is stated for {:?}", m.name, m.kind),
        Kind::Grid(f @ (GridFn::Tiled2 | GridFn::Tiled3)) => tiled::check(ctx, m, f, progress),
        Kind::Grid(f) => grid::check(ctx, m, f, progress),
        Kind::Figure(f) => figure::check(ctx, m, f, progress),
        Kind::Peer => bail!("{} is a peer, not Perlin's function: there is no reference", m.name),
    }
}

/// How many points [`check`] evaluates for `m`.
pub fn check_len(m: &LoadedModule, c: &Corpora) -> u64 {
    match m.kind {
        Kind::Point(_) | Kind::Cell(_) | Kind::Peer => point::check_len(m, c),
        Kind::Grid(f @ (GridFn::Tiled2 | GridFn::Tiled3)) => tiled::check_len(f),
        Kind::Grid(f) => grid::check_len(f),
        Kind::Figure(_) => figure::check_len(),
    }
}

/// Times `m` on `n` points (or an image of `n` pixels): throughputs in M samples/s of the
/// `repeat` runs after a warm-up, its output checked on a sample.
pub fn time(ctx: &inoise_vk::Context, m: &LoadedModule, pts: &[Point], repeat: u64) -> Result<Vec<f64>> {
    match m.kind {
        Kind::Point(_) | Kind::Cell(_) | Kind::Peer => point::time(ctx, m, pts, repeat),
        Kind::Grid(f) => grid::time(ctx, m, f, pts.len() as u64, repeat),
        Kind::Figure(_) => bail!("{}: a figure is not per-point noise and has no timing loop", m.name),
    }
}
