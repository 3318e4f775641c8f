//! Every module the catalogue checks bit for bit, one test each, generated from the manifest
//! by `tests/build.rs` (nextest runs each in its own process).

use inoise_conformance::{check, shipped};

/// Checks the shipped module `name` with validation on: bit-exact and no message.
fn conforms(name: &str) {
    let row = check(&shipped(name));
    assert_eq!(row.validation_messages, 0, "validation messages while running {name}");
    assert!(row.tally.values > 0);
    // Bit-exact with the f32 mirror, or, where a device flushes subnormals (SPEC §13.1), with
    // its flush-to-zero mirror.
    assert!(row.tally.passed(), "{name}: {} values match neither mirror", row.tally.mismatched());
    assert!(row.passed(), "{name}: {}", row.verdict());
    // Nothing outside its buffers, seen by guards and (all but figures) GPU-assisted validation.
    let figure = matches!(shipped(name).kind, inoise_shaders::Kind::Figure(_));
    let gpu_assisted = matches!(row.bounds, inoise_cli::report::Bounds::GuardsAndGpuAssisted { .. });
    assert!(figure != gpu_assisted, "{name}: bounds checked by {}", row.bounds);
}

include!(concat!(env!("OUT_DIR"), "/modules.rs"));

#[test]
fn every_module_checked_bit_for_bit_has_a_test() {
    // The generated tests and the shipped manifest come from the same file: a module the
    // catalogue adds is tested without an edit here.
    let exact: Vec<&str> =
        inoise_shaders::MODULES.iter().filter(|m| m.check == inoise_shaders::Check::Exact).map(|m| m.name).collect();
    assert!(exact.len() >= 17, "{exact:?}");
}
