//! One module's certification, in whichever process runs it: the NoContraction and loop
//! audits, the run under GPU-assisted validation on a sample of the corpora, the full run
//! over the corpora and the [`Row`] that says what came of them. `inoise check` runs it in
//! a child process per module ([`crate::isolate`]); the conformance suite calls it directly.

use crate::conformance::{Corpora, GPU_ASSISTED_POINTS};
use crate::kinds::{self, Tolerance};
use crate::modules::LoadedModule;
use crate::report::{Bounds, OutOfBounds, Row};
use inoise_shaders::Kind;
use inoise_vk::Context;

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
        caveat: None,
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
