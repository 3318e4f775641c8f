//! `cargo xtask shaders`: regenerate the tables region of `glsl/inoise.glsl` and
//! `glsl/kernels/paper_scene.glsl`, compile every module of the catalogue
//! (`glsl/kernels/catalogue.toml`) with glslang, validate it with spirv-val and naga, refuse
//! it unless its reflected interface is the one its kind promises, and write
//! `spirv/<name>.spv`, `spirv/manifest.json` and `crates/inoise-shaders/src/generated.rs`,
//! and the WGSL tables `crates/inoise-shaders/wgsl/inoise_tables.wgsl`.
//! The crate reaches `glsl/` and `spirv/` through the symbolic links `crates/inoise-shaders/glsl`
//! and `spirv` (cargo follows them when it packs the crate), so each file has one copy.
//!
//! Everything is built in a staging tree (a copy of `glsl/` with the fresh tables) with fixed
//! flags and relative paths, so the outputs are byte-reproducible; `--check` builds into a
//! temporary directory and compares, instead of writing.

pub mod glsl_scene;
pub mod glsl_tables;
mod rustgen;
mod tables;
pub mod tools;
pub mod wgsl;

use anyhow::{Context, Result, bail};
use inoise_reflect::manifest::{
    Catalogue, CatalogueEntry, Manifest, ModuleEntry, Source, conforms, portable, sha256_hex,
};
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

/// The kernel catalogue, relative to a tree's root: the one place that names the modules.
pub const CATALOGUE: &str = "glsl/kernels/catalogue.toml";

/// The fixed glslang flags (no `-g`: naga rejects line info and it would embed paths).
pub const FLAGS: &[&str] = &["-V", "--target-env", "vulkan1.0", "-Iglsl"];

/// The generated Rust data of `crates/inoise-shaders`.
pub const GENERATED_RS: &str = "crates/inoise-shaders/src/generated.rs";

/// Reads and checks the catalogue of the tree at `root`: known keys only, unique names,
/// each entry consistent with itself.
pub fn catalogue(root: &Path) -> Result<Vec<CatalogueEntry>> {
    let path = root.join(CATALOGUE);
    let text = std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let table: toml::Table = toml::from_str(&text).with_context(|| format!("{CATALOGUE}: not TOML"))?;
    let cat: Catalogue = table.clone().try_into().with_context(|| format!("{CATALOGUE}: not a catalogue"))?;
    // serde cannot refuse unknown keys of a flattened struct: compare with what the entry
    // serialises back to, so a misspelt key is an error and not a silent default.
    let given = table.get("module").and_then(|m| m.as_array()).map_or(&[][..], |a| &a[..]);
    let mut names = BTreeSet::new();
    for (entry, raw) in cat.modules.iter().zip(given) {
        let known = toml::Table::try_from(entry)?;
        if let Some(key) = raw.as_table().and_then(|t| t.keys().find(|k| !known.contains_key(*k))) {
            bail!("{CATALOGUE}: module `{}`: unknown key `{key}`", entry.name);
        }
        if !names.insert(entry.name.as_str()) {
            bail!("{CATALOGUE}: module `{}` is listed twice", entry.name);
        }
        entry.consistent().map_err(|e| anyhow::anyhow!("{CATALOGUE}: module `{}`: {e}", entry.name))?;
    }
    Ok(cat.modules)
}

pub fn run(args: &Args) -> Result<()> {
    let start = std::time::Instant::now();
    let root = args.root.clone().unwrap_or_else(crate::root);
    let tmp = tempfile::tempdir()?;
    let stage = tmp.path();
    stage_tree(&root, stage)?;
    let n = build(stage)?;
    if args.check {
        check(&root, stage)?;
        println!("shaders: up to date ({n} modules, {:.1?})", start.elapsed());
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
        println!("shaders: built {n} modules ({:.1?})", start.elapsed());
    }
    Ok(())
}

/// Copies `glsl/` into the staging tree and writes the fresh tables region and scene there.
fn stage_tree(root: &Path, stage: &Path) -> Result<()> {
    for rel in list_dir(root, "glsl")? {
        let to = stage.join(&rel);
        std::fs::create_dir_all(to.parent().unwrap())?;
        std::fs::copy(root.join(&rel), to)?;
    }
    let include = stage.join(glsl_tables::PATH);
    let text = std::fs::read_to_string(&include).with_context(|| format!("reading {}", glsl_tables::PATH))?;
    std::fs::write(&include, glsl_tables::splice(&text)?)?;
    std::fs::write(stage.join(glsl_scene::PATH), glsl_scene::text())?;
    std::fs::create_dir_all(stage.join("spirv"))?;
    Ok(())
}

/// Builds every module of the catalogue in `stage` (a tree holding `glsl/`), writing
/// `spirv/` and the Rust data; returns the number of modules.
pub fn build(stage: &Path) -> Result<usize> {
    let kernels = catalogue(stage)?;
    let version = tools::glslang_version()?;
    let entries: Vec<Result<ModuleEntry>> = std::thread::scope(|s| {
        let handles: Vec<_> = kernels.iter().map(|k| s.spawn(|| build_one(stage, k, &version))).collect();
        handles.into_iter().map(|h| h.join().expect("build thread panicked")).collect()
    });
    let mut modules = Vec::new();
    let mut errors = Vec::new();
    for (k, e) in kernels.iter().zip(entries) {
        match e {
            Ok(m) => modules.push(m),
            Err(e) => errors.push(format!("module `{}`: {e:#}", k.name)),
        }
    }
    if !errors.is_empty() {
        bail!("{} of {} modules failed:\n{}", errors.len(), kernels.len(), errors.join("\n"));
    }
    let manifest = Manifest { generator: "cargo xtask shaders".into(), modules };
    let mut json = serde_json::to_string_pretty(&manifest)?;
    json.push('\n');
    std::fs::write(stage.join("spirv/manifest.json"), json)?;
    let rs = rustgen::generated_rs(&manifest);
    let path = stage.join(GENERATED_RS);
    std::fs::create_dir_all(path.parent().unwrap())?;
    std::fs::write(path, rs)?;
    let tables = stage.join(wgsl::TABLES);
    std::fs::create_dir_all(tables.parent().unwrap())?;
    std::fs::write(tables, wgsl::tables())?;
    Ok(manifest.modules.len())
}

fn build_one(stage: &Path, k: &CatalogueEntry, version: &str) -> Result<ModuleEntry> {
    let source = format!("glsl/kernels/{}", k.source);
    let file = format!("spirv/{}.spv", k.name);
    let mut args: Vec<String> = FLAGS.iter().map(|s| s.to_string()).collect();
    args.extend(k.defines().iter().map(|d| format!("-D{d}")));
    args.extend(["-o".into(), file.clone(), source.clone()]);
    let out = GLSLANG.run(stage, &args)?;
    tools::ensure_success(&out, &format!("glslangValidator on {source}"))?;
    let val = SPIRV_VAL.run(stage, &["--target-env".into(), "vulkan1.0".into(), file.clone()])?;
    tools::ensure_success(&val, &format!("spirv-val on {file}"))?;
    let spv = std::fs::read(stage.join(&file))?;
    let interface = inoise_reflect::reflect(&spv).with_context(|| format!("naga on {file}"))?;
    conforms(k.kind, k.tables, k.workgroup, &interface)
        .map_err(|e| anyhow::anyhow!("{file} is not the interface of {:?} with {:?} tables: {e}", k.kind, k.tables))?;
    portable(&interface).map_err(|e| anyhow::anyhow!("{file} does not run on every Vulkan device: {e}"))?;
    let sources = include_closure(stage, &source)?
        .into_iter()
        .map(|path| Ok(Source { sha256: sha256_hex(&std::fs::read(stage.join(&path))?), path }))
        .collect::<Result<_>>()?;
    Ok(ModuleEntry {
        catalogue: k.clone(),
        file,
        size: spv.len(),
        sha256: sha256_hex(&spv),
        sources,
        glslang: version.into(),
        flags: FLAGS.iter().map(|s| s.to_string()).collect(),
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

/// The files a build produces, relative to its tree.
fn outputs(stage: &Path) -> Result<Vec<String>> {
    let mut v = vec![glsl_tables::PATH.to_string(), glsl_scene::PATH.to_string(), GENERATED_RS.to_string()];
    v.extend(list_dir(stage, "spirv")?);
    v.push(wgsl::TABLES.to_string());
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
        let note = recorded_glslang(root).and_then(|v| tools::glslang_note(&v, &tools::glslang_version().ok()?));
        let note = note.map_or(String::new(), |n| format!("{n}\n"));
        bail!("{note}shader outputs are out of date (run `cargo xtask shaders`):\n  {}", problems.join("\n  "));
    }
    Ok(())
}

/// The glslang versions the committed `spirv/manifest.json` of `root` records, one a module;
/// `None` where there is no readable manifest.
fn recorded_glslang(root: &Path) -> Option<Vec<String>> {
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(root.join("spirv/manifest.json")).ok()?).ok()?;
    let modules = json.get("modules")?.as_array()?;
    Some(modules.iter().filter_map(|m| Some(m.get("glslang")?.as_str()?.to_string())).collect())
}
