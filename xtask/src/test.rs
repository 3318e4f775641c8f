//! `cargo xtask test`: everything CI checks, in the order that fails fastest. The tests run
//! on the default device (lavapipe here); the conformance suite then runs a second time on
//! SwiftShader when `cargo xtask setup` could cache it, so CI proves both implementations.

use crate::swiftshader;
use crate::{cargo, cargo_with};
use anyhow::{Result, bail};
use std::ffi::OsStr;
use std::process::Command;
use std::time::Instant;

/// Whether the conformance suite also runs on SwiftShader (when it is cached). Turn it to
/// `false` only while SwiftShader has known failures that are being fixed; the lavapipe run
/// is unaffected either way, and no test changes.
pub const SWIFTSHADER_SUITE: bool = true;

/// `inoise_conformance::DEVICE_VAR`: the suite's device selector (the xtask does not link the suite).
const TEST_DEVICE_VAR: &str = "INOISE_TEST_DEVICE";

pub fn run() -> Result<()> {
    crate::setup::run()?;
    step("cargo fmt --check");
    cargo(&["fmt", "--all", "--check"])?;
    // All features, so the export's back-end code (xtask feature `export`) is linted too.
    step("cargo clippy --workspace --all-targets --all-features -- -D warnings");
    cargo(&["clippy", "--workspace", "--all-targets", "--all-features", "--", "-D", "warnings"])?;
    // `inoise` promises `no_std` without its default `std` feature: nothing else builds it so.
    step("cargo build -p inoise --no-default-features");
    cargo(&["build", "-p", "inoise", "--no-default-features"])?;
    step("cargo xtask shaders --check");
    crate::shaders::run(&crate::shaders::Args { check: true, root: None })?;
    // One process per test (nextest) keeps each GPU test's validation messages its own;
    // plain `cargo test` is the fallback where nextest is not installed.
    let nextest = Command::new("cargo-nextest").arg("--version").output().is_ok();
    if nextest {
        // Doc tests first, so the run ends with nextest's summary of the whole suite.
        step("cargo test --doc");
        cargo(&["test", "--workspace", "--doc"])?;
    }
    let icd = swiftshader::icd();
    let devices = swiftshader::devices(if SWIFTSHADER_SUITE { icd.as_deref() } else { None });
    let mut failed = Vec::new();
    for (i, device) in devices.iter().enumerate() {
        // The first run is the whole workspace on the default device, the environment as it
        // is; each further one is the conformance suite on one added device, chosen by name.
        // With nextest the later runs filter the workspace's tests rather than build one package
        // alone, which would unify features differently and compile much of the tree again.
        let scope: &[&str] = match (i, nextest) {
            (0, _) => &["--workspace"],
            (_, true) => &["--workspace", "-E", "package(inoise-conformance)"],
            (_, false) => &["-p", "inoise-conformance"],
        };
        let mut env: Vec<(&str, &OsStr)> = device.env.iter().map(|(k, v)| (*k, v.as_os_str())).collect();
        if i > 0 {
            env.push((TEST_DEVICE_VAR, OsStr::new(device.selector)));
        }
        let args: Vec<&str> = if nextest {
            [&["nextest", "run"][..], scope, &["--no-fail-fast"]].concat()
        } else {
            [&["test"][..], scope, &["--no-fail-fast"]].concat()
        };
        let vars: String = env.iter().map(|(k, v)| format!("{k}={} ", v.to_string_lossy())).collect();
        step(&format!("on {}: {vars}cargo {}", device.label, args.join(" ")));
        let start = Instant::now();
        let result = cargo_with(&args, &env);
        println!("    ({}: {:.0} s)", device.label, start.elapsed().as_secs_f64());
        if let Err(e) = result {
            failed.push(format!("{}: {e:#}", device.label));
        }
    }
    if !SWIFTSHADER_SUITE {
        println!(
            "\nSwiftShader suite is off (SWIFTSHADER_SUITE in xtask/src/test.rs): only the default device was tested"
        );
    } else if icd.is_none() {
        println!("\nSwiftShader not available: only lavapipe was checked (run `cargo xtask setup` for the reason)");
    }
    if !failed.is_empty() {
        bail!("tests failed:\n  {}", failed.join("\n  "));
    }
    Ok(())
}

fn step(what: &str) {
    println!("\n==> {what}");
}
