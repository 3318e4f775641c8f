//! The conformance suite (`cargo test -p inoise-conformance`): every module of the manifest
//! on one Vulkan device (the default one, or the one `INOISE_TEST_DEVICE` selects), with the
//! Khronos validation layer on, against the Rust f32 mirror bit for bit. The tests live in
//! `tests/`; this library holds what they share. `cargo xtask test` runs the suite once per
//! device it has: as is, then with SwiftShader added and `INOISE_TEST_DEVICE=swiftshader`.

pub mod mutants;

use inoise_cli::certify::{check_module, open_gpu_assisted};
use inoise_cli::conformance::Corpora;
use inoise_cli::modules::{LoadedModule, Source};
use inoise_cli::report::Row;
use inoise_vk::{Context, ContextOptions, DeviceSelector};

/// Points in each generated corpus: small enough for CI on lavapipe, large enough to
/// cover every corpus (the full run is `inoise check`).
pub const POINTS: usize = 10_000;

/// The variable that selects the suite's device, as `inoise --device` takes it: an index
/// from `inoise devices`, a case-insensitive name substring, or `default`.
pub const DEVICE_VAR: &str = "INOISE_TEST_DEVICE";

/// The device `INOISE_TEST_DEVICE` selects, the default device when it is unset. A value
/// that does not parse is a panic, never a silent fall back to the default.
pub fn device() -> DeviceSelector {
    match std::env::var(DEVICE_VAR) {
        Ok(s) => inoise_cli::devices::parse_selector(&s).unwrap_or_else(|e| panic!("{DEVICE_VAR}={s:?}: {e}")),
        Err(std::env::VarError::NotPresent) => DeviceSelector::Default,
        Err(e) => panic!("{DEVICE_VAR}: {e}"),
    }
}

/// A context on [`device`] with validation on. Fails, never skips, when there is no such
/// device: a conformance suite that passes without a GPU proves nothing.
pub fn context() -> Context {
    let options = ContextOptions { validation: true, device: device(), ..Default::default() };
    Context::new(&options).unwrap_or_else(|e| {
        panic!(
            "the conformance suite needs a Vulkan device with the validation layer ({}): {e}\n\
             (Debian: apt-get install mesa-vulkan-drivers libvulkan1 vulkan-validationlayers; \
             SwiftShader: `cargo xtask setup`, then VK_ADD_DRIVER_FILES=<target>/swiftshader/vk_swiftshader_icd.json)",
            options.device
        )
    })
}

/// The shipped module called `name`.
pub fn shipped(name: &str) -> LoadedModule {
    Source::Shipped.module(name).unwrap_or_else(|e| panic!("{e:#}"))
}

/// Checks one module on a fresh context and returns its row, printing its mismatches. As
/// `inoise check` does, bounds are checked by guards and, first, by GPU-assisted validation on
/// a sample (its absence is a panic: the suite proves the shipped modules clean under it).
pub fn check(t: &LoadedModule) -> Row {
    let ctx = context();
    eprintln!("{}: on {}", t.name, ctx.device_info());
    let corpora = Corpora::new(7, POINTS);
    let av = open_gpu_assisted(ctx.options(), 7);
    if let Err(why) = &av {
        panic!("{why}");
    }
    let row = check_module(&ctx, &av, t, &corpora, inoise_cli::kinds::Tolerance::Exact, &|_| {})
        .unwrap_or_else(|e| panic!("{}: {e:#}", t.name));
    for m in &row.tally.mismatches {
        eprintln!("{}: {m}", t.name);
    }
    row
}

/// The README's Rust quick starts, compiled and run as doc tests (`cargo test --doc`).
#[doc = include_str!("../../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
