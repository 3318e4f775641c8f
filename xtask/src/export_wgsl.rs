//! The WGSL part of `cargo xtask export --to DIR`: `DIR/wgsl/inoise.wgsl` (the library,
//! `inoise_shaders::INOISE_WGSL`), `DIR/wgsl/inoise_bevy.wgsl` (its Bevy form) and one
//! `DIR/wgsl/<module>.wgsl` per module: the WebGPU-core kernel (`inoise_shaders::WgslKernel`:
//! the hand-written library, uniform block, shared entry point and kernel file; a uniform buffer
//! instead of push constants) where the module has one, else naga's translation of the SPIR-V, which keeps the push
//! constants as `var<immediate>` (wgpu's `IMMEDIATES` feature and an explicit pipeline layout).

use anyhow::{Context, Result, anyhow};
use inoise_reflect::manifest::Manifest;
use std::path::Path;

pub fn write(root: &Path, manifest: &Manifest, to: &Path) -> Result<()> {
    let dir = to.join("wgsl");
    std::fs::create_dir_all(&dir)?;
    std::fs::write(dir.join("inoise.wgsl"), inoise_shaders::INOISE_WGSL)?;
    std::fs::write(dir.join("inoise_bevy.wgsl"), inoise_shaders::INOISE_WGSL_BEVY)?;
    for m in &manifest.modules {
        let text = match inoise_shaders::WgslKernel::new(m.catalogue.kind, m.catalogue.tables) {
            Some(kernel) => kernel.to_string(),
            None => {
                let spv = std::fs::read(root.join(&m.file)).with_context(|| format!("reading {}", m.file))?;
                let module = inoise_reflect::parse(&spv)?;
                let info = inoise_reflect::validate(&module)?;
                naga::back::wgsl::write_string(&module, &info, naga::back::wgsl::WriterFlags::empty())
                    .map_err(|e| anyhow!("module `{}`: WGSL writer: {e}", m.name()))?
            }
        };
        std::fs::write(dir.join(format!("{}.wgsl", m.name())), text)?;
    }
    println!("exported the WGSL library and {} modules to {}", manifest.modules.len(), dir.display());
    Ok(())
}
