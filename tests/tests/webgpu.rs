//! The WGSL kernels through wgpu's Vulkan backend on the suite's device (`INOISE_TEST_DEVICE`,
//! as `inoise check --api wgpu --backend vulkan --device` takes it): `cargo xtask test`'s
//! SwiftShader pass runs them on SwiftShader, which flushes subnormals, so a pass there may
//! carry "flushes subnormals" notes (docs/CONFORMANCE.md). Every value must equal the f32
//! profile or, where a device flushes, its flush-to-zero mirror.

use inoise_cli::conformance::Corpora;
use inoise_cli::kinds::Tolerance;
use inoise_cli::options::Backend;
use inoise_cli::webgpu::{CAVEAT, adapter, check_kernel, shipped};
use std::time::Duration;

/// Points in each generated corpus: the run budget of the suite.
const POINTS: usize = 2000;

#[test]
fn every_webgpu_kernel_passes_on_the_suites_device_through_wgpus_vulkan_backend() {
    let device = inoise_conformance::device();
    let adapter = adapter(Some(Backend::Vulkan), Some(&device)).unwrap_or_else(|f| {
        panic!(
            "wgpu found no Vulkan adapter for {device} ({:#}): run `cargo xtask setup` (lavapipe); for SwiftShader \
             set VK_ADD_DRIVER_FILES=<target>/swiftshader/vk_swiftshader_icd.json and {}=swiftshader",
            f.error,
            inoise_conformance::DEVICE_VAR
        )
    });
    eprintln!(
        "on {} ({:?}, {} {})",
        adapter.info.name, adapter.info.backend, adapter.info.driver, adapter.info.driver_info
    );
    let kernels = shipped(None).unwrap_or_else(|f| panic!("{:#}", f.error));
    assert_eq!(kernels.len(), 15);
    let corpora = Corpora::new(7, POINTS);
    let mut failed = Vec::new();
    for k in &kernels {
        let row = check_kernel(&adapter, Duration::from_secs(600), k, &corpora, Tolerance::Exact, &|_| {}, &|e| {
            eprintln!("{e}")
        });
        let t = &row.tally;
        let outputs = u64::from(k.module.kind.outputs());
        let verdict = row.verdict().to_string();
        eprintln!("{}: {} points, {} exact, {} flushed: {verdict}", k.name, row.points, t.exact, t.flushed);
        for m in &t.mismatches {
            eprintln!("  {m}");
        }
        let counted = row.points > 0 && t.values == row.points * outputs;
        if !(row.passed() && counted && t.exact + t.flushed == t.values && verdict.contains(CAVEAT)) {
            failed.push(format!("{}: {verdict}", k.name));
        }
    }
    assert!(failed.is_empty(), "{failed:#?}");
}
