//! `inoise web --out DIR`: a static page that runs the WebGPU conformance check in a browser.
//!
//! Everything the check needs is prepared here, in Rust: the WGSL of each WebGPU-core kernel
//! (`inoise_shaders::wgsl_kernels`), the corpora of `inoise check` as little-endian binary
//! files, the table buffer, and the expected bits of every output (the f32 profile and its
//! flush-to-zero mirror, from [`kinds::point::expected`]). The page's JavaScript
//! (`crates/inoise-cli/web/`) only dispatches and compares, with the rule of
//! [`crate::conformance::compare`], so the browser's verdicts are the CLI's by construction of
//! the data rather than by a second implementation of the reference.
//!
//! The page holds the corpora and two mirrors of every output: 58 MB at the default 20000
//! points a corpus, about 2.4 MB more per 1000 (`du -sh` of `inoise web --points N` output:
//! 14 MB at 1000, 105 MB at 40000). The page reads one kernel's expected bits at a time.
//!
//! The page never overwrites what it did not write: `DIR` must be new, empty, or a page an
//! earlier `inoise web` wrote (its `manifest.json` says so). Into such a page only the page's
//! own files are written; nothing is deleted.

use crate::conformance::{Corpora, DEFAULT_POINTS, DEFAULT_SEED, split_cell};
use crate::kinds::point::{Points, chunked, expected};
use crate::kinds::{Params, Tolerance};
use crate::modules::LoadedModule;
use crate::webgpu::CAVEAT;
use crate::{Failure, outln};
use anyhow::{Context as _, Result, anyhow};
use inoise_shaders::{Input, Kind, Point, PointFn};
use rayon::prelude::*;
use serde_json::json;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// The options of `inoise web`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The directory to write the page into (created if need be). It must be new, empty, or
    /// a page `inoise web` wrote before: only the page's own files are written, nothing is
    /// deleted.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Points in each generated corpus (there are 8, plus the cell corpus) [default: 20000],
    /// as `inoise check --points`.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=10_000_000))]
    pub points: Option<u64>,
    /// Seed of the generated corpora [default: 1], as `inoise check --seed`.
    #[arg(long, value_parser = crate::parse_seed, allow_hyphen_values = true)]
    pub seed: Option<u64>,
}

/// The page's HTML (`crates/inoise-cli/web/index.html`).
pub const INDEX_HTML: &str = include_str!("../web/index.html");
/// The page's script (`crates/inoise-cli/web/inoise-web.js`): fetch, dispatch, compare, show.
pub const SCRIPT_JS: &str = include_str!("../web/inoise-web.js");

/// What `manifest.json`'s `generator` says: the mark of a directory this command wrote.
pub const GENERATOR: &str = "inoise web";

/// The side of the square 2-D slice every kernel also computes, for the picture.
pub const SLICE: usize = 256;
/// Lattice cells per slice pixel: the slice spans 8 cells a side.
const SLICE_STEP: f32 = 1.0 / 32.0;
/// The slice's z (3-D kernels; 2-D ones ignore it).
const SLICE_Z: f32 = 0.3;

/// `inoise web`.
pub fn run(args: &Args) -> Result<(), Failure> {
    let out = &args.out;
    prepare_dir(out).map_err(Failure::input)?;
    let seed = args.seed.unwrap_or(DEFAULT_SEED);
    let n = args.points.unwrap_or(DEFAULT_POINTS) as usize;
    let corpora = Corpora::new(seed, n);
    let kernels = write_page(out, &corpora, seed, n).map_err(Failure::input)?;
    outln!("wrote {} ({kernels} kernels): serve it and open index.html in a browser with WebGPU", out.display());
    Ok(())
}

/// Refuses a `--out` that is a file, or a non-empty directory that is not an earlier page,
/// and creates the directory.
fn prepare_dir(out: &Path) -> Result<()> {
    match std::fs::metadata(out) {
        Ok(meta) if !meta.is_dir() => {
            return Err(anyhow!("--out {}: not a directory", out.display()));
        }
        Ok(_) => {
            let mut entries =
                std::fs::read_dir(out).with_context(|| format!("--out {}: cannot be read", out.display()))?;
            if entries.next().is_some() && !is_page(out) {
                return Err(anyhow!(
                    "--out {}: not empty, and not a page `inoise web` wrote (no manifest.json of ours): \
                     give a new or empty directory",
                    out.display()
                ));
            }
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(anyhow!(e).context(format!("--out {}", out.display()))),
    }
    for dir in ["", "kernels", "data", "expected"] {
        let d = out.join(dir);
        std::fs::create_dir_all(&d)
            .with_context(|| format!("--out {}: cannot create {}", out.display(), d.display()))?;
    }
    Ok(())
}

/// Whether `dir` holds a page this command wrote.
fn is_page(dir: &Path) -> bool {
    let Ok(text) = std::fs::read_to_string(dir.join("manifest.json")) else { return false };
    serde_json::from_str::<serde_json::Value>(&text).is_ok_and(|v| v["generator"] == GENERATOR)
}

/// Writes `bytes` to `dir/name`.
fn write(dir: &Path, name: &str, bytes: &[u8]) -> Result<()> {
    let path = dir.join(name);
    std::fs::write(&path, bytes).with_context(|| format!("cannot write {}", path.display()))
}

/// A file written a chunk at a time.
fn create(dir: &Path, name: &str) -> Result<std::io::BufWriter<std::fs::File>> {
    let path = dir.join(name);
    let file = std::fs::File::create(&path).with_context(|| format!("cannot create {}", path.display()))?;
    Ok(std::io::BufWriter::new(file))
}

/// The slice's points, row by row from the top: pixel centres, 8 lattice cells a side.
fn slice_points() -> Vec<Point> {
    (0..SLICE * SLICE)
        .map(|i| {
            let (px, py) = ((i % SLICE) as f32, (i / SLICE) as f32);
            [(px + 0.5) * SLICE_STEP, (py + 0.5) * SLICE_STEP, SLICE_Z, 0.0]
        })
        .collect()
}

/// The expected bits of `m` on `points`: the f32 profile's and the flushed mirror's, the
/// first `outs` outputs of each point, as little-endian u32 words.
fn expected_bits(m: &LoadedModule, points: Points<'_>, outs: usize) -> (Vec<u8>, Vec<u8>) {
    let noise = Params::CHECK.noise(m);
    let rows: Vec<[[u32; 4]; 2]> = (0..points.len())
        .into_par_iter()
        .map(|i| {
            let e = expected(&noise, m, points, i, Tolerance::Exact).expect("a WebGPU kernel has a reference");
            [e.map(|e| e.want.to_bits()), e.map(|e| e.flushed.unwrap_or(e.want).to_bits())]
        })
        .collect();
    let bytes = |k: usize| rows.iter().flat_map(|r| r[k][..outs].iter().flat_map(|w| w.to_le_bytes())).collect();
    (bytes(0), bytes(1))
}

/// Writes the whole page into `out`.
fn write_page(out: &Path, corpora: &Corpora, seed: u64, n: usize) -> Result<usize> {
    // First the mark, so that a page cut short is still recognised as ours and rewritten.
    write(
        out,
        "manifest.json",
        serde_json::to_string(&json!({ "generator": GENERATOR, "complete": false }))?.as_bytes(),
    )?;
    let data = out.join("data");
    // The inputs, shared by every kernel of their layout.
    let mut f = create(&data, "points.bin")?;
    chunked(corpora.points().map(|(p, _)| p), |c| f.write_all(&Points::Points(c).bytes()))?;
    f.flush()?;
    let mut f = create(&data, "cells.bin")?;
    chunked(corpora.cells(), |c| f.write_all(&Points::Cells(c).bytes()))?;
    f.flush()?;
    let slice = slice_points();
    let slice_cells: Vec<([i32; 3], [f32; 3])> = slice.iter().map(|&p| split_cell(p)).collect();
    write(&data, "slice_points.bin", &Points::Points(&slice).bytes())?;
    write(&data, "slice_cells.bin", &Points::Cells(&slice_cells).bytes())?;
    let mut tables_written = false;
    let mut kernels = Vec::new();
    for (name, kernel) in inoise_shaders::wgsl_kernels() {
        let module = inoise_shaders::module(name).ok_or_else(|| anyhow!("{name}: not in the catalogue"))?;
        let m = LoadedModule::shipped(module);
        let outs = m.kind.outputs() as usize;
        let wgsl = format!("kernels/{name}.wgsl");
        write(out, &wgsl, kernel.to_string().as_bytes())?;
        // The uniform buffer holds the push-constant block's bytes (count set per dispatch).
        let mut push = m.push();
        if m.kind == Kind::Point(PointFn::NoisePeriodic) {
            let p = Params::CHECK.period.map(|v| v as i32);
            push.ivec4("period", [p[0], p[1], p[2], 0])?;
        }
        let count_offset = m
            .interface
            .push_constants
            .as_ref()
            .and_then(|b| b.members.iter().find(|mem| mem.name == "count"))
            .map(|mem| mem.offset)
            .ok_or_else(|| anyhow!("{name}: no `count` in the push-constant block"))?;
        let tables = match Params::CHECK.table_bytes(&m) {
            Some(bytes) => {
                if !tables_written {
                    write(&data, "tables.bin", &bytes)?;
                    tables_written = true;
                }
                Some("data/tables.bin")
            }
            None => None,
        };
        // The expected bits, chunk by chunk, and over the slice (the value only).
        let (input, stride, count) = match m.kind.input() {
            Input::Cell => ("cells", 32, corpora.cells_len()),
            _ => ("points", 16, corpora.points_len()),
        };
        let (f32_name, ftz_name) = (format!("expected/{name}.f32.bin"), format!("expected/{name}.ftz.bin"));
        let (mut want, mut flushed) = (create(out, &f32_name)?, create(out, &ftz_name)?);
        let mut put = |points: Points<'_>| -> Result<()> {
            let (w, f) = expected_bits(&m, points, outs);
            want.write_all(&w)?;
            flushed.write_all(&f)?;
            Ok(())
        };
        match m.kind.input() {
            Input::Cell => chunked(corpora.cells(), |c| put(Points::Cells(c)))?,
            _ => chunked(corpora.points().map(|(p, _)| p), |c| put(Points::Points(c)))?,
        }
        want.flush()?;
        flushed.flush()?;
        let slice_input = match m.kind.input() {
            Input::Cell => Points::Cells(&slice_cells),
            _ => Points::Points(&slice),
        };
        let (sw, sf) = expected_bits(&m, slice_input, 1);
        let (slice_f32, slice_ftz) =
            (format!("expected/{name}.slice.f32.bin"), format!("expected/{name}.slice.ftz.bin"));
        write(out, &slice_f32, &sw)?;
        write(out, &slice_ftz, &sf)?;
        let mut bindings = vec![
            json!({ "binding": 0, "type": "read-only-storage", "buffer": "input" }),
            json!({ "binding": 1, "type": "storage", "buffer": "output" }),
        ];
        if tables.is_some() {
            bindings.push(json!({ "binding": 2, "type": "read-only-storage", "buffer": "tables" }));
        }
        bindings.push(json!({ "binding": 3, "type": "uniform", "buffer": "uniform" }));
        kernels.push(json!({
            "name": name,
            "wgsl": wgsl,
            "bindings": bindings,
            "uniform": push.bytes(),
            "count_offset": count_offset,
            "tables": tables,
            "input": input,
            "input_stride": stride,
            "outputs": outs,
            "points": count,
            "expected": { "f32": f32_name, "ftz": ftz_name },
            "slice": { "input": format!("slice_{input}"), "f32": slice_f32, "ftz": slice_ftz },
            "caveat": CAVEAT,
        }));
    }
    let count = kernels.len();
    let manifest = json!({
        "generator": GENERATOR,
        "complete": true,
        "version": env!("CARGO_PKG_VERSION"),
        "seed": seed,
        "points_per_corpus": n,
        "local_size": 64,
        "inputs": {
            "points": { "file": "data/points.bin", "count": corpora.points_len(), "stride": 16 },
            "cells": { "file": "data/cells.bin", "count": corpora.cells_len(), "stride": 32 },
            "slice_points": { "file": "data/slice_points.bin", "count": SLICE * SLICE, "stride": 16 },
            "slice_cells": { "file": "data/slice_cells.bin", "count": SLICE * SLICE, "stride": 32 },
        },
        "slice": { "width": SLICE, "height": SLICE, "x0": 0.0, "y0": 0.0, "step": SLICE_STEP, "z": SLICE_Z },
        "kernels": kernels,
    });
    write(out, "index.html", INDEX_HTML.as_bytes())?;
    write(out, "inoise-web.js", SCRIPT_JS.as_bytes())?;
    write(out, "manifest.json", serde_json::to_string_pretty(&manifest)?.as_bytes())?;
    Ok(count)
}
