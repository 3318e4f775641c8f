//! The WGSL part of `cargo xtask export --to DIR`: `DIR/wgsl/inoise.wgsl` (the library),
//! `DIR/wgsl/inoise_bevy.wgsl` (its Bevy form) and one `DIR/wgsl/<module>.wgsl` per module:
//! the WebGPU-core variant (`wgsl/kernels/`, a uniform buffer instead of push constants) where
//! the module has one, else naga's translation of the SPIR-V, which keeps the push constants
//! as `var<immediate>` (wgpu's `IMMEDIATES` feature and an explicit pipeline layout).
//! The committed files are copied as they are: `cargo xtask shaders --check` holds them.

use anyhow::{Context, Result, anyhow};
use inoise_reflect::manifest::Manifest;
use std::path::Path;

pub fn write(root: &Path, manifest: &Manifest, to: &Path) -> Result<()> {
    let dir = to.join("wgsl");
    std::fs::create_dir_all(&dir)?;
    for file in ["inoise.wgsl", "inoise_bevy.wgsl"] {
        std::fs::copy(root.join("wgsl").join(file), dir.join(file)).with_context(|| format!("copying wgsl/{file}"))?;
    }
    for m in &manifest.modules {
        let variant = root.join("wgsl/kernels").join(format!("{}.wgsl", m.name()));
        let text = if variant.is_file() {
            std::fs::read_to_string(&variant)?
        } else {
            let spv = std::fs::read(root.join(&m.file)).with_context(|| format!("reading {}", m.file))?;
            let module = inoise_reflect::parse(&spv)?;
            let info = inoise_reflect::validate(&module)?;
            naga::back::wgsl::write_string(&module, &info, naga::back::wgsl::WriterFlags::empty())
                .map_err(|e| anyhow!("module `{}`: WGSL writer: {e}", m.name()))?
        };
        std::fs::write(dir.join(format!("{}.wgsl", m.name())), text)?;
    }
    println!("exported the WGSL library and {} modules to {}", manifest.modules.len(), dir.display());
    Ok(())
}
