//! `cargo xtask run`: the main job, end to end on this machine: tools, modules, the
//! conformance check on the default Vulkan device, the table.

use crate::cargo;
use anyhow::{Result, ensure};

pub fn run() -> Result<()> {
    crate::setup::run()?;
    step("build and validate the SPIR-V modules (glslangValidator, spirv-val, naga)");
    crate::shaders::run(&crate::shaders::Args { check: false, root: None })?;
    cargo(&["build", "--release", "--quiet", "-p", "inoise-cli"])?;
    let exe = crate::root().join("target/release/inoise");

    step("the reference: published values");
    let input = "3.14 42 7\n0.5 0.5 0.5\n";
    for (imp, label) in [("ref", "f64 reference"), ("ref-f32", "f32 profile")] {
        let out = crate::pipe(&exe, &["eval", "--impl", imp], input)?;
        let vals: Vec<&str> = out.lines().collect();
        println!("  {label:<14} noise(3.14, 42, 7) = {:<22} noise(0.5, 0.5, 0.5) = {}", vals[0], vals[1]);
    }
    println!("  {:<14} noise(3.14, 42, 7) = {:<22} noise(0.5, 0.5, 0.5) = -0.25", "published", "0.13691995878400012");

    step("conformance: every module on the default Vulkan device, validation on (inoise check)");
    let json = crate::root().join("target/inoise/check.json");
    std::fs::create_dir_all(json.parent().expect("has a parent"))?;
    let status =
        std::process::Command::new(&exe).args(["check", "--json"]).arg(&json).current_dir(crate::root()).status()?;
    ensure!(status.success(), "inoise check failed ({status}); the table above names the modules");
    println!("  (JSON: {})", json.display());

    step("the paper: Figures 1 and 2 rendered on the device, the defects measured (inoise paper)");
    let out = crate::root().join("target/inoise");
    let status =
        std::process::Command::new(&exe).args(["paper", "--out"]).arg(&out).current_dir(crate::root()).status()?;
    ensure!(status.success(), "inoise paper failed ({status})");
    Ok(())
}

fn step(what: &str) {
    println!("\n==> {what}");
}
