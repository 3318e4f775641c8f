//! `cargo xtask shaders`: regenerate `glsl/inoise_tables.glsl`, compile every kernel with
//! glslang, validate it with spirv-val and naga, and write `spirv/<name>.spv`,
//! `spirv/manifest.json` and `crates/inoise-shaders/src/generated.rs`.
//!
//! Everything is built in a staging tree (a copy of `glsl/` with the fresh tables) with fixed
//! flags and relative paths, so the outputs are byte-reproducible; `--check` builds into a
//! temporary directory and compares, instead of writing.

pub mod glsl_scene;
pub mod glsl_tables;
pub use inoise_vk::reflect;
mod rustgen;
pub mod tools;

use anyhow::{Context, Result, bail};
use reflect::Interface;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use tools::{GLSLANG, SPIRV_VAL};

/// Arguments of `cargo xtask shaders`.
#[derive(clap::Args)]
pub struct Args {
    /// Rebuild into a temporary directory and fail if anything committed is stale.
    #[arg(long)]
    pub check: bool,
    /// Build from this tree instead of the workspace root (for tests).
    #[arg(long, hide = true)]
    pub root: Option<PathBuf>,
}

/// One SPIR-V module: a kernel source compiled with a set of defines.
pub struct Kernel {
    pub name: &'static str,
    /// Under `glsl/kernels/`.
    pub source: &'static str,
    pub defines: &'static [&'static str],
}

const NO_CLASSIC: &str = "INOISE_NO_CLASSIC";
const BUFFER: &str = "INOISE_TABLES_BUFFER";
const GP: &str = "INOISE_GRADIENT_EXPANDED";
const SHARED: &str = "INOISE_TABLES_SHARED";
/// The shared-table kernels run 512 invocations a workgroup (measured fastest; docs/BENCHMARKS.md).
const LOCAL_512: &str = "INOISE_POINT_LOCAL_SIZE=512";
const SHARED_512: &str = "INOISE_TABLES_SHARED_INVOCATIONS=512";

/// Every module, in manifest order.
pub const KERNELS: &[Kernel] = &[
    Kernel { name: "noise_hash", source: "noise.comp", defines: &[NO_CLASSIC] },
    Kernel { name: "noise_hash_buffer", source: "noise.comp", defines: &[NO_CLASSIC, BUFFER] },
    Kernel { name: "noise_gp", source: "noise.comp", defines: &[NO_CLASSIC, GP] },
    Kernel { name: "noise_gp_buffer", source: "noise.comp", defines: &[NO_CLASSIC, GP, BUFFER] },
    Kernel { name: "noise_grad", source: "noise_grad.comp", defines: &[NO_CLASSIC] },
    Kernel { name: "noise_grad_buffer", source: "noise_grad.comp", defines: &[NO_CLASSIC, BUFFER] },
    Kernel { name: "noise_cell", source: "cell.comp", defines: &[NO_CLASSIC] },
    Kernel { name: "noise_cell_grad", source: "cell_grad.comp", defines: &[NO_CLASSIC] },
    Kernel { name: "noise_periodic", source: "periodic.comp", defines: &[NO_CLASSIC] },
    Kernel { name: "classic", source: "classic.comp", defines: &[] },
    Kernel { name: "classic_grad", source: "classic_grad.comp", defines: &[] },
    Kernel { name: "fbm_grid", source: "fbm_grid.comp", defines: &[NO_CLASSIC] },
    Kernel { name: "paper_fig1", source: "paper_fig1.comp", defines: &[] },
    Kernel { name: "paper_fig2", source: "paper_fig2.comp", defines: &[] },
    Kernel {
        name: "noise_hash_shared",
        source: "noise.comp",
        defines: &[NO_CLASSIC, BUFFER, SHARED, LOCAL_512, SHARED_512],
    },
    Kernel {
        name: "noise_gp_shared",
        source: "noise.comp",
        defines: &[NO_CLASSIC, GP, BUFFER, SHARED, LOCAL_512, SHARED_512],
    },
    Kernel {
        name: "noise_grid",
        source: "noise_grid.comp",
        defines: &[NO_CLASSIC, BUFFER, SHARED, LOCAL_512, SHARED_512],
    },
    Kernel {
        name: "noise_gp_grid",
        source: "noise_grid.comp",
        defines: &[NO_CLASSIC, GP, BUFFER, SHARED, LOCAL_512, SHARED_512],
    },
    Kernel { name: "peer_mod289", source: "peer_mod289.comp", defines: &[] },
];

/// The fixed glslang flags (no `-g`: naga rejects line info and it would embed paths).
pub const FLAGS: &[&str] = &["-V", "--target-env", "vulkan1.0", "-Iglsl"];

/// The generated Rust data of `crates/inoise-shaders`.
pub const GENERATED_RS: &str = "crates/inoise-shaders/src/generated.rs";

/// `spirv/manifest.json`.
#[derive(Debug, Serialize, Deserialize)]
pub struct Manifest {
    pub generator: String,
    pub modules: Vec<ModuleEntry>,
}

/// One module of the manifest.
#[derive(Debug, Serialize, Deserialize)]
pub struct ModuleEntry {
    pub name: String,
    pub file: String,
    /// Size of the `.spv` in bytes.
    pub size: usize,
    pub sha256: String,
    pub sources: Vec<Source>,
    pub glslang: String,
    pub flags: Vec<String>,
    pub defines: Vec<String>,
    #[serde(flatten)]
    pub interface: Interface,
}

/// A source file that went into a module.
#[derive(Debug, Serialize, Deserialize)]
pub struct Source {
    pub path: String,
    pub sha256: String,
}

pub fn run(args: &Args) -> Result<()> {
    let start = std::time::Instant::now();
    let root = args.root.clone().unwrap_or_else(crate::root);
    let tmp = tempfile::tempdir()?;
    let stage = tmp.path();
    stage_tree(&root, stage)?;
    build(stage)?;
    if args.check {
        check(&root, stage)?;
        println!("shaders: up to date ({} modules, {:.1?})", KERNELS.len(), start.elapsed());
    } else {
        for rel in outputs(stage)? {
            let to = root.join(&rel);
            std::fs::create_dir_all(to.parent().unwrap())?;
            std::fs::copy(stage.join(&rel), &to).with_context(|| format!("writing {rel}"))?;
        }
        // Outputs from a previous build that no longer exist are removed.
        for rel in list_dir(&root, "spirv")? {
            if !stage.join(&rel).exists() {
                std::fs::remove_file(root.join(&rel))?;
            }
        }
        println!("shaders: built {} modules ({:.1?})", KERNELS.len(), start.elapsed());
    }
    Ok(())
}

/// Copies `glsl/` into the staging tree and writes the fresh tables there.
fn stage_tree(root: &Path, stage: &Path) -> Result<()> {
    for rel in list_dir(root, "glsl")? {
        let to = stage.join(&rel);
        std::fs::create_dir_all(to.parent().unwrap())?;
        std::fs::copy(root.join(&rel), to)?;
    }
    std::fs::write(stage.join(glsl_tables::PATH), glsl_tables::text())?;
    std::fs::write(stage.join(glsl_scene::PATH), glsl_scene::text())?;
    std::fs::create_dir_all(stage.join("spirv"))?;
    Ok(())
}

/// Builds every module in `stage` (a tree holding `glsl/`), writing `spirv/` and the Rust data.
pub fn build(stage: &Path) -> Result<()> {
    let version = tools::glslang_version()?;
    let entries: Vec<Result<ModuleEntry>> = std::thread::scope(|s| {
        let handles: Vec<_> = KERNELS.iter().map(|k| s.spawn(|| build_one(stage, k, &version))).collect();
        handles.into_iter().map(|h| h.join().expect("build thread panicked")).collect()
    });
    let mut modules = Vec::new();
    let mut errors = Vec::new();
    for (k, e) in KERNELS.iter().zip(entries) {
        match e {
            Ok(m) => modules.push(m),
            Err(e) => errors.push(format!("module `{}`: {e:#}", k.name)),
        }
    }
    if !errors.is_empty() {
        bail!("{} of {} modules failed:\n{}", errors.len(), KERNELS.len(), errors.join("\n"));
    }
    let manifest = Manifest { generator: "cargo xtask shaders".into(), modules };
    let mut json = serde_json::to_string_pretty(&manifest)?;
    json.push('\n');
    std::fs::write(stage.join("spirv/manifest.json"), json)?;
    let rs = rustgen::generated_rs(&manifest);
    let path = stage.join(GENERATED_RS);
    std::fs::create_dir_all(path.parent().unwrap())?;
    std::fs::write(path, rs)?;
    Ok(())
}

fn build_one(stage: &Path, k: &Kernel, version: &str) -> Result<ModuleEntry> {
    let source = format!("glsl/kernels/{}", k.source);
    let file = format!("spirv/{}.spv", k.name);
    let mut args: Vec<String> = FLAGS.iter().map(|s| s.to_string()).collect();
    args.extend(k.defines.iter().map(|d| format!("-D{d}")));
    args.extend(["-o".into(), file.clone(), source.clone()]);
    let out = GLSLANG.run(stage, &args)?;
    tools::ensure_success(&out, &format!("glslangValidator on {source}"))?;
    let val = SPIRV_VAL.run(stage, &["--target-env".into(), "vulkan1.0".into(), file.clone()])?;
    tools::ensure_success(&val, &format!("spirv-val on {file}"))?;
    let spv = std::fs::read(stage.join(&file))?;
    let interface = reflect::reflect(&spv).with_context(|| format!("naga on {file}"))?;
    let sources = include_closure(stage, &source)?
        .into_iter()
        .map(|path| Ok(Source { sha256: sha256_hex(&std::fs::read(stage.join(&path))?), path }))
        .collect::<Result<_>>()?;
    Ok(ModuleEntry {
        name: k.name.into(),
        file,
        size: spv.len(),
        sha256: sha256_hex(&spv),
        sources,
        glslang: version.into(),
        flags: FLAGS.iter().map(|s| s.to_string()).collect(),
        defines: k.defines.iter().map(|s| s.to_string()).collect(),
        interface,
    })
}

/// The file and everything it `#include`s, transitively, resolved as glslang does (the
/// including file's directory first, then `-Iglsl`), as relative paths in discovery order.
fn include_closure(stage: &Path, file: &str) -> Result<Vec<String>> {
    let mut out = vec![file.to_string()];
    let mut i = 0;
    while i < out.len() {
        let text = std::fs::read_to_string(stage.join(&out[i]))?;
        let dir = Path::new(&out[i]).parent().unwrap().to_path_buf();
        for line in text.lines() {
            let Some(rest) = line.trim().strip_prefix("#include") else {
                continue;
            };
            let name = rest.trim().trim_matches('"');
            let candidates = [dir.join(name), Path::new("glsl").join(name)];
            let found = candidates.iter().find(|c| stage.join(c).is_file());
            let found = found.with_context(|| format!("{}: cannot resolve #include \"{name}\"", out[i]))?;
            let rel = found.to_string_lossy().replace('\\', "/");
            if !out.contains(&rel) {
                out.push(rel);
            }
        }
        i += 1;
    }
    Ok(out)
}

pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

/// The files a build produces, relative to its tree.
fn outputs(stage: &Path) -> Result<Vec<String>> {
    let mut v = vec![glsl_tables::PATH.to_string(), glsl_scene::PATH.to_string(), GENERATED_RS.to_string()];
    v.extend(list_dir(stage, "spirv")?);
    Ok(v)
}

/// Every file under `root/dir`, as sorted relative paths with `/`.
fn list_dir(root: &Path, dir: &str) -> Result<Vec<String>> {
    let mut out = BTreeSet::new();
    let mut stack = vec![root.join(dir)];
    while let Some(d) = stack.pop() {
        if !d.exists() {
            continue;
        }
        for e in std::fs::read_dir(&d)? {
            let p = e?.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p.strip_prefix(root).unwrap().to_string_lossy().replace('\\', "/");
                out.insert(rel);
            }
        }
    }
    Ok(out.into_iter().collect())
}

/// Compares a fresh build in `stage` with what `root` holds.
fn check(root: &Path, stage: &Path) -> Result<()> {
    let mut problems = Vec::new();
    let fresh = outputs(stage)?;
    for rel in &fresh {
        match std::fs::read(root.join(rel)) {
            Err(_) => problems.push(format!("{rel}: missing")),
            Ok(have) if have != std::fs::read(stage.join(rel))? => problems.push(format!("{rel}: stale")),
            Ok(_) => {}
        }
    }
    for rel in list_dir(root, "spirv")? {
        if !fresh.contains(&rel) {
            problems.push(format!("{rel}: extra (no module builds it)"));
        }
    }
    if !problems.is_empty() {
        bail!("shader outputs are out of date (run `cargo xtask shaders`):\n  {}", problems.join("\n  "));
    }
    Ok(())
}
