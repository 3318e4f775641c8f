//! The conformance suite (`cargo test -p inoise-conformance`): every module of the manifest
//! on the default Vulkan device, with the Khronos validation layer on, against the Rust f32
//! mirror bit for bit. The tests live in `tests/`; this library holds what they share.

use inoise_cli::check::{Corpora, check_module};
use inoise_cli::modules::{LoadedModule, Source};
use inoise_cli::report::Row;
use inoise_vk::{Context, ContextOptions};

/// Points in each generated corpus: small enough for CI on lavapipe, large enough to
/// cover every corpus (the full run is `inoise check`).
pub const POINTS: usize = 10_000;

/// A context on the default device with validation on. Fails, never skips, when there
/// is no device: a conformance suite that passes without a GPU proves nothing.
pub fn context() -> Context {
    let options = ContextOptions { validation: true, ..Default::default() };
    Context::new(&options).unwrap_or_else(|e| {
        panic!(
            "the conformance suite needs a Vulkan device with the validation layer: {e}\n\
             (Debian: apt-get install mesa-vulkan-drivers libvulkan1 vulkan-validationlayers)"
        )
    })
}

/// The shipped module called `name`.
pub fn shipped(name: &str) -> LoadedModule {
    Source::Shipped.module(name).unwrap_or_else(|e| panic!("{e:#}"))
}

/// Checks one module on a fresh context and returns its row, printing its mismatches.
pub fn check(t: &LoadedModule) -> Row {
    let ctx = context();
    let corpora = Corpora::new(7, POINTS);
    let row = check_module(&ctx, t, &corpora, inoise_cli::kinds::Tolerance::Exact, &|_| {})
        .unwrap_or_else(|e| panic!("{}: {e:#}", t.name));
    for m in &row.tally.mismatches {
        eprintln!("{}: {m}", t.name);
    }
    row
}
