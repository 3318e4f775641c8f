//! Module loading under corrupted input: a deterministic set of mutants of the shipped
//! modules (`inoise_conformance::mutants`) through the loader `inoise check --module` uses.
//! Each is refused with a reason or checked; none panics, crashes or hangs.

use inoise_cli::certify::check_module;
use inoise_cli::conformance::Corpora;
use inoise_cli::kinds::Tolerance;
use inoise_cli::modules::LoadedModule;
use inoise_conformance::mutants::{MUTATIONS, Mutation, mutant};
use std::collections::BTreeMap;
use std::panic::{AssertUnwindSafe, catch_unwind};

fn shipped_bytes() -> Vec<(&'static str, Vec<u8>)> {
    inoise_shaders::MODULES.iter().map(|m| (m.name, m.spirv.iter().flat_map(|w| w.to_le_bytes()).collect())).collect()
}

fn panic_message(p: Box<dyn std::any::Any + Send>) -> String {
    p.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| p.downcast_ref::<String>().cloned()).unwrap_or_default()
}

/// naga alone (no spirv-val first) panics on some of these mutants; `inoise_reflect::reflect`
/// must turn every such panic into a refusal. The count of caught panics is asserted nonzero
/// so that this test shows the guard at work: if a later naga stops panicking on all of them,
/// the assertion says so and the mutant set (or the test) needs a new witness.
#[test]
fn naga_panics_on_mutants_are_refusals() {
    let mut caught = 0;
    let mut tried = 0;
    for (name, bytes) in shipped_bytes() {
        for index in 0..120 {
            let (kind, b) = mutant(&bytes, index);
            tried += 1;
            match catch_unwind(|| inoise_reflect::reflect(&b)) {
                Err(p) => panic!("{name} mutant {index} ({kind:?}): a panic escaped reflect: {}", panic_message(p)),
                Ok(Err(inoise_reflect::ReflectError::Panicked { .. })) => caught += 1,
                Ok(_) => {}
            }
        }
    }
    eprintln!("{caught} of {tried} mutants made naga panic (caught, refused)");
    assert!(caught > 0, "no mutant made naga panic: the guard in inoise_reflect::reflect is not exercised");
}

/// What became of one mutant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Outcome {
    /// The loader refused it (spirv-val, naga or the interface check): `check` exits 2.
    Refused,
    /// Loaded and checked: every point bit-exact.
    Passed,
    /// Loaded and checked: a FAIL row (mismatches, a validation message, a run error).
    Failed,
}

/// Mutants of every shipped module through `LoadedModule::user_file`, the loader of
/// `inoise check --module FILE.spv`; those it accepts are checked on the suite's device.
#[test]
fn mutants_through_the_check_loader_are_refused_or_checked() {
    const PER_MODULE: u64 = 18;
    let dir = tempfile::tempdir().unwrap();
    let ctx = inoise_conformance::context();
    let corpora = Corpora::new(7, 64);
    // Loading is what is under test: bounds are checked by the guards alone (GPU-assisted
    // validation would only make the loaded mutants' checks slower).
    let av: inoise_cli::certify::GpuAssisted = Err("not used for mutants".into());
    let mut outcomes: BTreeMap<(Mutation, Outcome), usize> = BTreeMap::new();
    for (name, bytes) in shipped_bytes() {
        for index in 0..PER_MODULE {
            let (kind, b) = mutant(&bytes, index);
            let path = dir.path().join(format!("{name}-{index}.spv"));
            std::fs::write(&path, &b).unwrap();
            let loaded = catch_unwind(|| LoadedModule::user_file(&path)).unwrap_or_else(|p| {
                panic!("{name} mutant {index} ({kind:?}): the loader panicked: {}", panic_message(p))
            });
            let outcome = match loaded {
                Err(e) => {
                    let why = format!("{e:#}");
                    assert!(why.contains(&*path.to_string_lossy()), "the refusal names the file: {why}");
                    Outcome::Refused
                }
                Ok(m) => {
                    let row = catch_unwind(AssertUnwindSafe(|| {
                        check_module(&ctx, &av, &m, &corpora, Tolerance::Exact, &|_| {})
                    }))
                    .unwrap_or_else(|p| {
                        panic!("{name} mutant {index} ({kind:?}): the check panicked: {}", panic_message(p))
                    });
                    match row {
                        Ok(row) if row.passed() => Outcome::Passed,
                        _ => Outcome::Failed,
                    }
                }
            };
            *outcomes.entry((kind, outcome)).or_default() += 1;
        }
    }
    let total: usize = outcomes.values().sum();
    eprintln!("{total} mutants:");
    for ((kind, outcome), n) in &outcomes {
        eprintln!("  {kind:?} {outcome:?}: {n}");
    }
    assert_eq!(total, inoise_shaders::MODULES.len() * PER_MODULE as usize);
    // Every mutation kind was tried, and a cut module or one with swapped bytes is never
    // loaded: the loader or spirv-val refuses it before naga sees it.
    for kind in MUTATIONS {
        assert!(outcomes.keys().any(|(k, _)| *k == kind), "{kind:?} not tried");
    }
    for kind in [Mutation::Truncate, Mutation::Endianness] {
        assert!(!outcomes.contains_key(&(kind, Outcome::Passed)), "a {kind:?} mutant passed");
        assert!(!outcomes.contains_key(&(kind, Outcome::Failed)), "a {kind:?} mutant was loaded");
    }
}
