//! `cargo xtask export --to DIR`: every SPIR-V module of `spirv/` translated by naga to WGSL,
//! MSL and HLSL. The WGSL is parsed and validated again through naga's WGSL front end, so an
//! export that would not load in a WGSL consumer fails here. A module naga cannot translate is
//! reported by name with the error, after all modules were tried.
//!
//! naga drops `precise` (SPIR-V `NoContraction`), so the exported sources do not carry the
//! no-contraction guarantee; they also keep push constants (WGSL `var<immediate>`), which
//! plain WebGPU does not offer.

use crate::ExportArgs;
use anyhow::{Context, Result, anyhow, bail};
use inoise_reflect as reflect;
use inoise_reflect::manifest::Manifest;
use std::path::Path;

pub fn run(args: &ExportArgs) -> Result<()> {
    let root = crate::root();
    let manifest: Manifest = serde_json::from_str(&std::fs::read_to_string(root.join("spirv/manifest.json"))?)
        .context("reading spirv/manifest.json (run `cargo xtask shaders` first)")?;
    std::fs::create_dir_all(&args.to)?;
    let mut failed = Vec::new();
    for m in &manifest.modules {
        let spv = std::fs::read(root.join(&m.file)).with_context(|| format!("reading {}", m.file))?;
        match export_module(&spv, m.name(), &args.to) {
            Ok(()) => println!("exported {}", m.name()),
            Err(e) => {
                eprintln!("error: module `{}`: {e:#}", m.name());
                failed.push(m.name().to_string());
            }
        }
    }
    crate::export_wgsl::write(&root, &manifest, &args.to)?;
    if !failed.is_empty() {
        bail!("{} of {} modules failed to export: {}", failed.len(), manifest.modules.len(), failed.join(", "));
    }
    println!("exported {} modules to {}", manifest.modules.len(), args.to.display());
    Ok(())
}

/// Translates one module, writing `<name>.wgsl`, `<name>.metal` and `<name>.hlsl` into `dir`.
pub fn export_module(spv: &[u8], name: &str, dir: &Path) -> Result<()> {
    let module = reflect::parse(spv)?;
    let info = reflect::validate(&module)?;
    let sources = translate(&module, &info)?;
    for (ext, text) in [("wgsl", &sources.wgsl), ("metal", &sources.msl), ("hlsl", &sources.hlsl)] {
        std::fs::write(dir.join(format!("{name}.{ext}")), text)?;
    }
    Ok(())
}

/// The three translations of one module.
pub struct Sources {
    pub wgsl: String,
    pub msl: String,
    pub hlsl: String,
}

/// Translates a validated module and checks that the WGSL round-trips through naga.
pub fn translate(module: &naga::Module, info: &naga::valid::ModuleInfo) -> Result<Sources> {
    use naga::back::{hlsl, msl, wgsl};
    let wgsl = wgsl::write_string(module, info, wgsl::WriterFlags::empty()).map_err(|e| anyhow!("WGSL writer: {e}"))?;
    let reparsed =
        naga::front::wgsl::parse_str(&wgsl).map_err(|e| anyhow!("WGSL re-parse: {}", e.emit_to_string(&wgsl)))?;
    reflect::validate(&reparsed).context("WGSL re-validation")?;

    // MSL and HLSL have no specialization constants: bake in the defaults.
    let (module, info) = naga::back::pipeline_constants::process_overrides(module, info, None, &Default::default())
        .map_err(|e| anyhow!("specialization constants: {e}"))?;
    let (msl, _) = msl::write_string(&module, &info, &msl::Options::default(), &msl::PipelineOptions::default())
        .map_err(|e| anyhow!("MSL writer: {e}"))?;
    // The HLSL writer needs an explicit home for the push constants: a cbuffer at b0, space0.
    let options = hlsl::Options {
        immediates_target: Some(hlsl::BindTarget { space: 0, register: 0, ..Default::default() }),
        ..Default::default()
    };
    let mut hlsl_text = String::new();
    hlsl::Writer::new(&mut hlsl_text, &options, &hlsl::PipelineOptions::default())
        .write(&module, &info, None)
        .map_err(|e| anyhow!("HLSL writer: {e}"))?;
    Ok(Sources { wgsl, msl, hlsl: hlsl_text })
}
