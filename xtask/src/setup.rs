//! `cargo xtask setup`: the system tools the project needs. Missing Debian packages
//! are installed when running as root (as on CI); otherwise the exact command is
//! printed and the task fails, so nothing later runs against a half-installed system.
//! Then SwiftShader, the optional second device, is fetched into the build tree
//! (`swiftshader.rs`); that part only ever warns.

use anyhow::{Result, bail};
use std::path::Path;
use std::process::Command;

/// A system dependency and how to tell that it is present.
struct Need {
    package: &'static str,
    what: &'static str,
    present: fn() -> bool,
}

fn on_path(tool: &str) -> bool {
    Command::new(tool).arg("--version").output().is_ok()
}

fn any_exists(paths: &[&str]) -> bool {
    paths.iter().any(|p| Path::new(p).exists())
}

const NEEDS: &[Need] = &[
    Need { package: "glslang-tools", what: "glslangValidator", present: || on_path("glslangValidator") },
    Need { package: "spirv-tools", what: "spirv-val", present: || on_path("spirv-val") },
    Need { package: "spirv-cross", what: "spirv-cross (MSL and HLSL exports)", present: || on_path("spirv-cross") },
    // shaderc's compiler, as engines' pipelines build SPIR-V: the optimised rebuilds the checker is tested on.
    Need { package: "glslc", what: "glslc (shaderc)", present: || on_path("glslc") },
    // The browser the WebGPU page is tested in (`inoise web`), on SwiftShader.
    Need { package: "chromium", what: "chromium (headless, for the WebGPU page)", present: || on_path("chromium") },
    // `inoise check --api gl` and wgpu's GL backend: EGL and Mesa's GL drivers (llvmpipe).
    Need {
        package: "libegl1",
        what: "the EGL loader (libEGL.so.1)",
        present: || any_exists(&["/usr/lib/x86_64-linux-gnu/libEGL.so.1", "/usr/lib/aarch64-linux-gnu/libEGL.so.1"]),
    },
    Need {
        package: "libegl-mesa0",
        what: "Mesa's EGL (libEGL_mesa.so.0)",
        present: || {
            any_exists(&["/usr/lib/x86_64-linux-gnu/libEGL_mesa.so.0", "/usr/lib/aarch64-linux-gnu/libEGL_mesa.so.0"])
        },
    },
    Need {
        package: "libgl1-mesa-dri",
        what: "Mesa's GL drivers (llvmpipe, swrast_dri.so)",
        present: || {
            any_exists(&["/usr/lib/x86_64-linux-gnu/dri/swrast_dri.so", "/usr/lib/aarch64-linux-gnu/dri/swrast_dri.so"])
        },
    },
    Need {
        package: "libvulkan1",
        what: "the Vulkan loader (libvulkan.so.1)",
        present: || {
            any_exists(&["/usr/lib/x86_64-linux-gnu/libvulkan.so.1", "/usr/lib/aarch64-linux-gnu/libvulkan.so.1"])
        },
    },
    Need {
        package: "mesa-vulkan-drivers",
        what: "lavapipe (lvp_icd.*.json)",
        present: || {
            std::fs::read_dir("/usr/share/vulkan/icd.d")
                .map(|d| d.flatten().any(|e| e.file_name().to_string_lossy().starts_with("lvp_icd")))
                .unwrap_or(false)
        },
    },
    Need {
        package: "vulkan-validationlayers",
        what: "the Khronos validation layer",
        present: || any_exists(&["/usr/share/vulkan/explicit_layer.d/VkLayer_khronos_validation.json"]),
    },
];

fn is_root() -> bool {
    Command::new("id").arg("-u").output().map(|o| String::from_utf8_lossy(&o.stdout).trim() == "0").unwrap_or(false)
}

/// Makes sure every system package is there (installing the missing ones when root),
/// then that SwiftShader is cached if it can be.
pub fn run() -> Result<()> {
    system()?;
    crate::swiftshader::setup();
    Ok(())
}

fn system() -> Result<()> {
    let missing: Vec<&Need> = NEEDS.iter().filter(|n| !(n.present)()).collect();
    if missing.is_empty() {
        println!("setup: system tools present ({})", NEEDS.iter().map(|n| n.package).collect::<Vec<_>>().join(", "));
        return Ok(());
    }
    let packages: Vec<&str> = missing.iter().map(|n| n.package).collect();
    for n in &missing {
        println!("setup: missing {} (Debian package {})", n.what, n.package);
    }
    let command = format!("apt-get update && apt-get install -y --no-install-recommends {}", packages.join(" "));
    if !is_root() {
        bail!("install the missing packages first:\n    sudo sh -c '{command}'");
    }
    println!("setup: running as root: {command}");
    let status = Command::new("sh").arg("-c").arg(&command).env("DEBIAN_FRONTEND", "noninteractive").status()?;
    if !status.success() {
        bail!("`{command}` failed ({status})");
    }
    let still: Vec<&str> = NEEDS.iter().filter(|n| !(n.present)()).map(|n| n.what).collect();
    if !still.is_empty() {
        bail!("still missing after the install: {}", still.join(", "));
    }
    Ok(())
}
