//! `cargo xtask test`: everything CI checks, in the order that fails fastest.

use crate::cargo;
use anyhow::Result;
use std::process::Command;

pub fn run() -> Result<()> {
    crate::setup::run()?;
    step("cargo fmt --check");
    cargo(&["fmt", "--all", "--check"])?;
    // All features, so the export's back-end code (xtask feature `export`) is linted too.
    step("cargo clippy --workspace --all-targets --all-features -- -D warnings");
    cargo(&["clippy", "--workspace", "--all-targets", "--all-features", "--", "-D", "warnings"])?;
    step("cargo xtask shaders --check");
    crate::shaders::run(&crate::shaders::Args { check: true, root: None })?;
    // One process per test (nextest) keeps each GPU test's validation messages its own;
    // plain `cargo test` is the fallback where nextest is not installed.
    if Command::new("cargo-nextest").arg("--version").output().is_ok() {
        // Doc tests first, so the run ends with nextest's summary of the whole suite.
        step("cargo test --doc");
        cargo(&["test", "--workspace", "--doc"])?;
        step("cargo nextest run --workspace");
        cargo(&["nextest", "run", "--workspace", "--no-fail-fast"])?;
    } else {
        step("cargo test --workspace");
        cargo(&["test", "--workspace", "--no-fail-fast"])?;
    }
    Ok(())
}

fn step(what: &str) {
    println!("\n==> {what}");
}
