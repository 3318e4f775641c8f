//! Point kernels (`Kind::Point`, `Kind::Cell`, `Kind::Peer`): points streamed from the input
//! buffer at binding 0 (SPEC §12), `outputs()` floats per point out, the chunks sized by the
//! harness. A point kind's dimension is its function's ([`PointFn::dimension`]): every
//! point travels as binding 0's `vec4` ([`Point`]), so nothing here depends on it. The point
//! and the cell + fraction layouts share one run loop.

use super::{Checked, Params, Tolerance};
use crate::conformance::{Corpora, Expected, Match, Tally, same, split_cell};
use crate::modules::{LoadedModule, Push};
use anyhow::{Result, ensure};
use inoise::{Ftz32, Noise};
use inoise_shaders::{Input, Kind, Point, PointFn};

/// The points a point kernel is run on.
#[derive(Clone, Copy, Debug)]
pub enum Points<'a> {
    /// Points as binding 0's `vec4`s (the kernel reads its function's dimension of them).
    Points(&'a [Point]),
    /// Cell + fraction points.
    Cells(&'a [([i32; 3], [f32; 3])]),
}

impl Points<'_> {
    /// How many.
    pub fn len(&self) -> usize {
        match self {
            Points::Points(p) => p.len(),
            Points::Cells(c) => c.len(),
        }
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn input(&self) -> Input {
        match self {
            Points::Points(_) => Input::Point,
            Points::Cells(_) => Input::Cell,
        }
    }

    /// The input buffer's bytes (SPEC §12).
    pub fn bytes(&self) -> Vec<u8> {
        match self {
            Points::Points(p) => p.iter().flatten().flat_map(|v| v.to_le_bytes()).collect(),
            Points::Cells(c) => c
                .iter()
                .flat_map(|(cell, f)| {
                    let ints = [cell[0], cell[1], cell[2], 0].into_iter().flat_map(i32::to_le_bytes);
                    ints.chain([f[0], f[1], f[2], 0.0].into_iter().flat_map(f32::to_le_bytes))
                })
                .collect(),
        }
    }
}

/// What output `k` of point `i` is compared with: the f32 mirror, the flush-to-zero mirror
/// and, with `--tolerance contracted`, the contracted bound. `None` for a kind with no
/// reference here. Every API's check compares with these.
pub fn expected(
    noise: &Noise,
    m: &LoadedModule,
    points: Points<'_>,
    i: usize,
    tolerance: Tolerance,
) -> Option<[Expected; 4]> {
    let (want, flushed, reference) = match (m.kind, points) {
        (Kind::Point(f), Points::Points(p)) => {
            let p = p[i];
            (f.f32_profile::<f32>(noise, p), f.f32_profile::<Ftz32>(noise, p), f.reference64(noise, p))
        }
        (Kind::Cell(f), Points::Cells(c)) => {
            let (cell, frac) = c[i];
            (
                f.f32_profile::<f32>(noise, cell, frac),
                f.f32_profile::<Ftz32>(noise, cell, frac),
                f.reference64(noise, cell, frac),
            )
        }
        _ => return None,
    };
    Some(std::array::from_fn(|k| Expected {
        want: want[k],
        flushed: Some(flushed[k]),
        within: tolerance.bound(k),
        reference: reference[k],
    }))
}

/// A point kernel made ready to run once (its pipeline, its table buffer, its push
/// constants) and then run on as many sets of points as needed: a check runs it chunk by
/// chunk.
pub struct Runner<'a> {
    ctx: &'a inoise_vk::Context,
    m: &'a LoadedModule,
    pipeline: inoise_vk::Pipeline,
    tables: Option<inoise_vk::Buffer>,
    push: Push<'a>,
}

impl<'a> Runner<'a> {
    /// Builds `m`'s pipeline and binds the tables and period of `params`.
    pub fn new(ctx: &'a inoise_vk::Context, m: &'a LoadedModule, params: &Params) -> Result<Runner<'a>> {
        let mut push = m.push();
        if m.kind == Kind::Point(PointFn::NoisePeriodic) {
            let p = params.period.map(|v| v as i32);
            push.ivec4("period", [p[0], p[1], p[2], 0])?;
        }
        push.checked_count()?;
        let pipeline = m.pipeline(ctx, &[])?;
        let tables = params.table_bytes(m).map(|b| inoise_vk::Buffer::from_bytes(ctx, &b)).transpose()?;
        Ok(Runner { ctx, m, pipeline, tables, push })
    }

    /// Runs the kernel over `points`: its outputs (`outputs()` floats per point) and the
    /// run's statistics. `progress` gets the number of points each chunk completed.
    pub fn run(&self, points: Points<'_>, progress: &dyn Fn(u64)) -> Result<(Vec<f32>, inoise_vk::RunStats)> {
        let m = self.m;
        ensure!(m.kind.input() == points.input(), "{}: {:?} takes {:?} points", m.name, m.kind, m.kind.input());
        let bound: Vec<&inoise_vk::Buffer> = self.tables.iter().collect();
        let input = points.bytes();
        let outs = m.kind.outputs();
        let mut out = vec![0u8; points.len() * 4 * outs as usize];
        let last = std::cell::Cell::new(0u64);
        let step = |done: u64, _total: u64| {
            progress(done - last.get());
            last.set(done);
        };
        let stats = self.ctx.run_elementwise(
            &self.pipeline,
            inoise_vk::ElementwiseJob {
                n: points.len() as u64,
                inputs: &[(&input, m.kind.input().stride())],
                outputs: &mut [(&mut out, 4 * outs)],
                resident_buffers: &bound,
                push: &|count| self.push.with_count(count).expect("checked_count"),
                progress: Some(&step),
            },
        )?;
        let values = out.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
        Ok((values, stats))
    }
}

/// Runs a point kernel over `points` once ([`Runner`] for more than one run).
pub fn run(
    ctx: &inoise_vk::Context,
    m: &LoadedModule,
    params: &Params,
    points: Points<'_>,
    progress: &dyn Fn(u64),
) -> Result<(Vec<f32>, inoise_vk::RunStats)> {
    Runner::new(ctx, m, params)?.run(points, progress)
}

/// Points a check takes from its corpora at a time: what it holds (the points, their
/// input and output bytes, the device's values) is sized by this, not by the corpora. At
/// 2^16 the chunk's buffers are a few MiB, and a chunk is still thousands of workgroups.
pub const CHUNK: usize = 1 << 16;

/// Feeds `items` to `f` in chunks of [`CHUNK`], reusing one buffer.
pub fn chunked<T, E>(
    items: impl Iterator<Item = T>,
    mut f: impl FnMut(&[T]) -> std::result::Result<(), E>,
) -> std::result::Result<(), E> {
    let mut items = items.peekable();
    let mut chunk = Vec::with_capacity(CHUNK);
    while items.peek().is_some() {
        chunk.clear();
        chunk.extend(items.by_ref().take(CHUNK));
        f(&chunk)?;
    }
    Ok(())
}

/// How many points [`check`] evaluates.
pub fn check_len(m: &LoadedModule, c: &Corpora) -> u64 {
    match m.kind.input() {
        Input::Cell => c.cells_len(),
        _ => c.points_len(),
    }
}

/// The corpora a point kernel of `m`'s input is checked on, a [`CHUNK`] at a time: `run`
/// computes a chunk's outputs (`outputs()` floats a point) on whatever API it drives, and each
/// is compared with the reference (bit for bit, the flush-to-zero mirror, or within
/// `tolerance`) into `tally`. Every API's check goes through here, so all compare alike.
/// Returns the points compared; `run`'s first error ends the walk.
pub fn compare_corpora<E>(
    m: &LoadedModule,
    c: &Corpora,
    tolerance: Tolerance,
    tally: &mut Tally,
    progress: &dyn Fn(u64),
    mut run: impl FnMut(Points<'_>) -> std::result::Result<Vec<f32>, E>,
) -> std::result::Result<u64, E> {
    let noise = Params::CHECK.noise(m);
    let outs = m.kind.outputs() as usize;
    let mut done = 0u64;
    let mut compare = |points: Points<'_>, names: &[&str]| -> std::result::Result<(), E> {
        let got = run(points)?;
        for i in 0..points.len() {
            let e = expected(&noise, m, points, i, tolerance).expect("a checked point kernel has a reference");
            let input = || match points {
                Points::Cells(cells) => format!("cell {:?} + frac {:?}", cells[i].0, cells[i].1),
                Points::Points(p) => format!("{:?} ({})", &p[i][..Corpora::COORDINATES], names[i]),
            };
            let mut flushed = false;
            for (k, e) in e.iter().enumerate().take(outs) {
                flushed |= tally.compare(done + i as u64, k, input, got[i * outs + k], e) == Match::Flushed;
            }
            tally.flushed_points += u64::from(flushed);
        }
        done += points.len() as u64;
        progress(points.len() as u64);
        Ok(())
    };
    match m.kind.input() {
        Input::Cell => chunked(c.cells(), |cells| compare(Points::Cells(cells), &[]))?,
        _ => chunked(c.points(), |chunk| {
            let (points, names): (Vec<Point>, Vec<&str>) = chunk.iter().copied().unzip();
            compare(Points::Points(&points), &names)
        })?,
    }
    Ok(done)
}

/// Runs `m` over the corpora, a [`CHUNK`] at a time, and compares each output with the
/// reference.
pub fn check(
    ctx: &inoise_vk::Context,
    m: &LoadedModule,
    c: &Corpora,
    tolerance: Tolerance,
    progress: &dyn Fn(u64),
) -> Result<Checked> {
    let runner = Runner::new(ctx, m, &Params::CHECK)?;
    let mut r = Checked::new();
    let mut tally = Tally::default();
    // The progress of each chunk is the runner's, reported as its dispatches complete.
    let points = compare_corpora(m, c, tolerance, &mut tally, &|_| {}, |points| {
        let (got, stats) = runner.run(points, progress)?;
        r.account(&stats);
        anyhow::Ok(got)
    })?;
    r.points = points;
    r.tally = tally;
    Ok(r)
}

/// Throughputs of the timed runs of `m` on `pts` (cell kernels get the same points split
/// into cell + fraction); a sample of the output is checked, except a peer's.
pub fn time(ctx: &inoise_vk::Context, m: &LoadedModule, pts: &[Point], repeat: u64) -> Result<Vec<f64>> {
    let params = Params::CHECK;
    let cells: Vec<([i32; 3], [f32; 3])> =
        if m.kind.input() == Input::Cell { pts.iter().map(|&p| split_cell(p)).collect() } else { Vec::new() };
    let input = if m.kind.input() == Input::Cell { Points::Cells(&cells) } else { Points::Points(pts) };
    let runner = Runner::new(ctx, m, &params)?;
    let mut times = Vec::new();
    let mut got = Vec::new();
    for run_index in 0..=repeat {
        let (values, stats) = runner.run(input, &|_| {})?;
        let ns = stats.gpu_ns_total.unwrap_or(stats.wall.as_nanos() as f64);
        if run_index > 0 {
            times.push(pts.len() as f64 / ns * 1e3);
        }
        got = values;
    }
    let noise = params.noise(m);
    let outs = m.kind.outputs() as usize;
    for i in (0..pts.len()).step_by((pts.len() / 997).max(1)) {
        let Some(e) = expected(&noise, m, input, i, Tolerance::Exact) else { break };
        let want = e.map(|e| e.want);
        for k in 0..outs {
            ensure!(
                same(got[i * outs + k], want[k]) || e[k].flushed.is_some_and(|f| same(got[i * outs + k], f)),
                "{}: output {i}.{k} is {} but the reference gives {}: a wrong kernel is not benchmarked",
                m.name,
                got[i * outs + k],
                want[k]
            );
        }
    }
    Ok(times)
}
