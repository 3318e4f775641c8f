//! `cargo xtask run`: the main job, end to end on this machine: tools, modules, the
//! conformance check on every device it has (the default one, then SwiftShader when
//! `cargo xtask setup` cached it), one table each for the SPIR-V modules on Vulkan, the WGSL
//! kernels through wgpu and the include on GL, the browser page, and the paper's figures.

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

    // One `inoise check` per device and API, each with only the variables its loader needs,
    // so the default device is what it is without the xtask; SwiftShader is picked by name.
    // The SPIR-V modules on Vulkan, then the WGSL kernels through wgpu's Vulkan backend.
    let icd = swiftshader::icd();
    let devices = swiftshader::devices(icd.as_deref());
    let out = target.join("inoise");
    std::fs::create_dir_all(&out)?;
    let mut failed = Vec::new();
    let mut check =
        |label: String, json: std::path::PathBuf, args: &[&str], env: &[(&'static str, std::path::PathBuf)]| {
            let vars: String = env.iter().map(|(k, v)| format!("{k}={} ", v.display())).collect();
            step(&format!("conformance {label} ({vars}inoise check {})", args.join(" ")));
            let status = std::process::Command::new(&exe)
                .arg("check")
                .args(args)
                .arg("--json")
                .arg(&json)
                .envs(env.iter().map(|(k, v)| (k, v)))
                .current_dir(crate::root())
                .status()?;
            println!("  (JSON {})", json.display());
            if !status.success() {
                failed.push(format!("{label} ({status})"));
            }
            anyhow::Ok(())
        };
    for device in &devices {
        let suffix = match device.selector {
            "default" => String::new(),
            s => format!("-{s}"),
        };
        check(
            format!("on {}: every SPIR-V module on Vulkan, validation on", device.label),
            out.join(format!("check{suffix}.json")),
            &["--device", device.selector],
            &device.env,
        )?;
        check(
            format!("on {}: the WGSL kernels through wgpu's Vulkan backend", device.label),
            out.join(format!("check-wgpu{suffix}.json")),
            &["--api", "wgpu", "--backend", "vulkan", "--device", device.selector],
            &device.env,
        )?;
    }
    check(
        "on Mesa's GL driver: the WGSL kernels through wgpu's GL backend".into(),
        out.join("check-wgpu-gl.json"),
        &["--api", "wgpu", "--backend", "gl"],
        &[],
    )?;
    check(
        "on Mesa's GL driver: the GLSL include compiled by the driver (GL and GLES)".into(),
        out.join("check-gl.json"),
        &["--api", "gl"],
        &[],
    )?;
    if icd.is_none() {
        println!("\n  SwiftShader not available: only lavapipe was checked (run `cargo xtask setup` for the reason)");
    }

    step("the browser page: the WebGPU check as a static page (inoise web)");
    let web = out.join("web");
    let status =
        std::process::Command::new(&exe).args(["web", "--out"]).arg(&web).current_dir(crate::root()).status()?;
    ensure!(status.success(), "inoise web failed ({status})");
    println!("  (serve {} and open index.html in a browser with WebGPU)", web.display());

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
