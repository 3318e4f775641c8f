//! `cargo xtask run`: the main job, end to end on this machine: tools, modules, the
//! conformance check on every device it has (the default one, then SwiftShader when
//! `cargo xtask setup` cached it), one table each, and the paper's figures.

use crate::cargo;
use crate::swiftshader;
use anyhow::{Result, bail, ensure};

pub fn run() -> Result<()> {
    crate::setup::run()?;
    step("build and validate the SPIR-V modules (glslangValidator, spirv-val, naga)");
    crate::shaders::run(&crate::shaders::Args { check: false, root: None })?;
    cargo(&["build", "--release", "--quiet", "-p", "inoise-cli"])?;
    let target = crate::target_dir()?;
    let exe = cli_exe(&target);

    step("the reference: published values");
    let input = "3.14 42 7\n0.5 0.5 0.5\n";
    for (imp, label) in [("ref", "f64 reference"), ("f32", "f32 profile")] {
        let out = crate::pipe(&exe, &["eval", "--impl", imp], input)?;
        let vals: Vec<&str> = out.lines().collect();
        println!("  {label:<14} noise(3.14, 42, 7) = {:<22} noise(0.5, 0.5, 0.5) = {}", vals[0], vals[1]);
    }
    println!("  {:<14} noise(3.14, 42, 7) = {:<22} noise(0.5, 0.5, 0.5) = -0.25", "published", "0.13691995878400012");

    // One `inoise check` per device, each with only the variables its loader needs, so the
    // default device is what it is without the xtask; SwiftShader is picked by name.
    let icd = swiftshader::icd();
    let devices = swiftshader::devices(icd.as_deref());
    let out = target.join("inoise");
    std::fs::create_dir_all(&out)?;
    let mut failed = Vec::new();
    for device in &devices {
        let json = match device.selector {
            "default" => out.join("check.json"),
            s => out.join(format!("check-{s}.json")),
        };
        let vars: String = device.env.iter().map(|(k, v)| format!("{k}={} ", v.display())).collect();
        step(&format!(
            "conformance on {}: every module, validation on ({vars}inoise check --device {})",
            device.label, device.selector
        ));
        let status = std::process::Command::new(&exe)
            .args(["check", "--device", device.selector, "--json"])
            .arg(&json)
            .envs(device.env.iter().map(|(k, v)| (k, v)))
            .current_dir(crate::root())
            .status()?;
        println!("  ({}: JSON {})", device.label, json.display());
        if !status.success() {
            failed.push(format!("{} ({status})", device.label));
        }
    }
    if icd.is_none() {
        println!("\n  SwiftShader not available: only lavapipe was checked (run `cargo xtask setup` for the reason)");
    }

    step("the paper: Figures 1 and 2 rendered on the device, the defects measured (inoise paper)");
    let status =
        std::process::Command::new(&exe).args(["paper", "--out"]).arg(&out).current_dir(crate::root()).status()?;
    ensure!(status.success(), "inoise paper failed ({status})");
    if !failed.is_empty() {
        bail!("inoise check failed on {}; the tables above name the modules", failed.join(", "));
    }
    Ok(())
}

/// The `inoise` binary that `cargo build --release -p inoise-cli` writes in `target`.
pub fn cli_exe(target: &std::path::Path) -> std::path::PathBuf {
    target.join("release").join(format!("inoise{}", std::env::consts::EXE_SUFFIX))
}

fn step(what: &str) {
    println!("\n==> {what}");
}
