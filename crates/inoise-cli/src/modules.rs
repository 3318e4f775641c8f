//! The modules the CLI runs, loaded from a manifest: the shipped one (built into
//! `inoise-shaders`), another tree's (`--manifest`), or a user's own `.spv` implementing the
//! point-kernel interface. Whatever the source, a [`LoadedModule`] carries its SPIR-V, its reflected
//! interface and the catalogue's typed meaning; nothing here knows a module by its name.

use crate::limits::{self, MAX_MODULE_BYTES, MAX_TEXT_BYTES};
use anyhow::{Context as _, Result, anyhow, bail, ensure};
use inoise_reflect::manifest::{Manifest, conforms};
use inoise_shaders::{
    CellFn, Check, Interface, Kind, Member, PointFn, PushConstants, Scalar, Tables, ValueType, Workgroup,
};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A module ready to run.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct LoadedModule {
    /// Its name in the manifest, or a user file's name.
    pub name: String,
    /// SPIR-V words.
    pub words: Vec<u32>,
    /// What reflection found.
    pub interface: Interface,
    /// What it computes and how its points arrive.
    pub kind: Kind,
    /// Where it reads its tables from.
    pub tables: Tables,
    /// How it is checked.
    pub check: Check,
    /// Whether `inoise bench` times it.
    pub timed: bool,
    /// The workgroup size the harness raises per device, if the catalogue gives one.
    pub workgroup: Option<Workgroup>,
}

/// Where the modules come from: the shipped modules or another tree's manifest.
#[derive(Clone, Debug, Default)]
pub enum Source {
    /// `inoise_shaders::MODULES`: the typed data and words built into the binary.
    #[default]
    Shipped,
    /// `DIR/spirv/manifest.json` and the `.spv` files it names, as `cargo xtask shaders`
    /// writes them into the tree `DIR`.
    Manifest(PathBuf),
}

impl Source {
    /// Every module of the manifest, in catalogue order.
    pub fn modules(&self) -> Result<Vec<LoadedModule>> {
        match self {
            Source::Shipped => Ok(inoise_shaders::MODULES.iter().copied().map(LoadedModule::shipped).collect()),
            Source::Manifest(path) => {
                let bytes = limits::read_file(path, "--manifest", MAX_TEXT_BYTES)?;
                let text =
                    String::from_utf8(bytes).with_context(|| format!("--manifest {}: not UTF-8", path.display()))?;
                let manifest = Manifest::parse(&text).with_context(|| format!("{}", path.display()))?;
                // `file` is relative to the tree the manifest was built in: spirv/manifest.json's grandparent.
                let root = path.parent().and_then(Path::parent).unwrap_or(Path::new("."));
                manifest.modules.into_iter().map(|e| LoadedModule::from_file_entry(e, root)).collect()
            }
        }
    }

    /// The module called `name`.
    pub fn module(&self, name: &str) -> Result<LoadedModule> {
        let all = self.modules()?;
        let names: Vec<String> = all.iter().map(|m| m.name.clone()).collect();
        all.into_iter()
            .find(|m| m.name == name)
            .ok_or_else(|| anyhow!("no module {name:?} in the manifest; modules: {}", names.join(", ")))
    }

    /// The first module (in catalogue order) of `kind` whose tables satisfy `want`.
    pub fn first(&self, kind: Kind, want: impl Fn(Tables) -> bool) -> Result<Option<LoadedModule>> {
        Ok(self.modules()?.into_iter().find(|m| m.kind == kind && want(m.tables)))
    }
}

impl LoadedModule {
    /// A module built into `inoise-shaders`: its words and interface as generated (the crate's
    /// tests hold the interface to a fresh reflection of the words, and the catalogue entry to
    /// the interface).
    pub fn shipped(m: &inoise_shaders::Module) -> LoadedModule {
        LoadedModule {
            name: m.name.to_string(),
            words: m.spirv.to_vec(),
            interface: m.interface.clone(),
            kind: m.kind,
            tables: m.tables,
            check: m.check,
            timed: m.timed,
            workgroup: m.workgroup,
        }
    }

    fn from_entry(e: inoise_reflect::manifest::ModuleEntry, words: Vec<u32>) -> LoadedModule {
        let c = e.catalogue;
        LoadedModule {
            name: c.name,
            words,
            interface: e.interface,
            kind: c.kind,
            tables: c.tables,
            check: c.check,
            timed: c.timed,
            workgroup: c.workgroup,
        }
    }

    /// A module another tree's manifest names: read from its file (a regular file, at most
    /// [`MAX_MODULE_BYTES`]), held to the manifest's sha256, run through `spirv-val` like a
    /// user's module, and its interface read from the words, whose layout must be the one the
    /// manifest records ([`Interface::same_layout`]: a manifest can name a module that is not
    /// what it says). It runs with the manifest's record, whose names a round trip through
    /// another language may have lost in the module.
    fn from_file_entry(e: inoise_reflect::manifest::ModuleEntry, root: &Path) -> Result<LoadedModule> {
        let file = root.join(&e.file);
        let bytes = limits::read_file(&file, &format!("module {}", e.name()), MAX_MODULE_BYTES)?;
        let sha = inoise_reflect::manifest::sha256_hex(&bytes);
        ensure!(sha == e.sha256, "{}: sha256 {sha} is not the manifest's {}", file.display(), e.sha256);
        let module = Validated::new(words_of(&bytes, &file)?, &file)?;
        let interface =
            module.reflect().with_context(|| format!("{}: naga cannot read the module's interface", file.display()))?;
        e.interface.same_layout(&interface).map_err(|problem| {
            anyhow!("{}: not the module the manifest describes as {}: {problem}", file.display(), e.name())
        })?;
        Ok(LoadedModule::from_entry(e, module.words))
    }

    /// A user's own module implementing the point-kernel interface (SPEC §12): checked with
    /// `spirv-val` before naga reads its interface and anything reaches the driver. The
    /// interface is read by its SPIR-V meaning, so a module an optimiser stripped of its names
    /// or a debug build full of `OpLine`s is read as well as the shipped ones: bindings by their
    /// `DescriptorSet` and `Binding` decorations, push constants by offset and type (names,
    /// where the module has them, only appear in messages). Its kind follows from its strides
    /// (16 or 32 bytes in, 4 or 16 out; 16 in and 12 out is the 2-D value + gradient, and
    /// `check --glsl` sets the 2-D value's kind, which the strides cannot tell from the 3-D
    /// one) and, for 16 in and 4 out, from its push constants (an `ivec4` where
    /// `noise_periodic` has `period` makes it the periodic kernel); its tables from binding 2;
    /// a `local_size_x_id` workgroup size runs at its default.
    pub fn user_file(path: &Path) -> Result<LoadedModule> {
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "module".into());
        LoadedModule::user_file_as(path, &path.display().to_string(), name)
    }

    /// [`LoadedModule::user_file`] for a module the checker made (`check --glsl`): messages
    /// name it `shown` (the user's file and function, not a temporary path), the row `name`.
    pub fn user_file_as(path: &Path, shown: &str, name: String) -> Result<LoadedModule> {
        let module = Validated::new(read_words(path)?, Path::new(shown))?;
        for warning in aliased_bindings(&module.words) {
            eprintln!("warning: {shown}: {warning}");
        }
        let mut interface =
            module.reflect().with_context(|| format!("{shown}: naga cannot read the module's interface"))?;
        let words = module.words;
        let stride = |n: u32| interface.bindings.iter().find(|b| b.set == 0 && b.binding == n).map(|b| b.stride);
        let periodic = Kind::Point(PointFn::NoisePeriodic);
        let kind = match (stride(0), stride(1)) {
            (Some(16), Some(4)) if has_period(&interface) => periodic,
            (Some(16), Some(4)) => Kind::Point(PointFn::Noise),
            (Some(16), Some(16)) => Kind::Point(PointFn::NoiseGrad),
            (Some(16), Some(12)) => Kind::Point(PointFn::Noise2Grad),
            (Some(32), Some(4)) => Kind::Cell(CellFn::Noise),
            (Some(32), Some(16)) => Kind::Cell(CellFn::NoiseGrad),
            (a, b) => bail!(
                "{shown}: not the point-kernel interface of docs/SPEC.md §12: input stride {a:?} and output stride \
                 {b:?}, want 16 or 32 in, 4 or 16 out (or 16 in, 12 out)"
            ),
        };
        let tables = if stride(2).is_some() { Tables::Buffer } else { Tables::Embedded };
        // A specialized workgroup size (SPEC §12's shared-table kernels) runs at its default.
        let workgroup =
            interface.local_size_x_id.map(|size_id| Workgroup { size_id, preferred: interface.local_size[0] });
        name_push_members(kind, &mut interface)
            .and_then(|()| conforms(kind, tables, workgroup, &interface))
            .map_err(|e| anyhow!("{shown}: not the point-kernel interface of docs/SPEC.md §12: {e}"))?;
        Ok(LoadedModule { name, words, interface, kind, tables, check: Check::Exact, timed: true, workgroup })
    }

    /// The harness's layout for this module. Blocks that share a binding (aliases, which
    /// [`aliased_bindings`] warns about, where reflection accepts them) are one descriptor, read-only only if all are.
    pub fn layout(&self) -> inoise_vk::KernelLayout {
        let mut layout = inoise_reflect::kernel_layout(&self.interface);
        layout.bindings.dedup_by(|later, kept| {
            let same = (later.set, later.binding) == (kept.set, kept.binding);
            kept.readonly &= !same || later.readonly;
            same
        });
        layout
    }

    /// A pipeline for this module on `ctx`, with specialization values and, where the
    /// catalogue gives the module a [`Workgroup`], the workgroup size chosen for this device
    /// ([`LoadedModule::workgroup_size`]). A device whose limits the module exceeds even at
    /// its default size gives an error that [`crate::report::not_supported`] recognises.
    pub fn pipeline(&self, ctx: &inoise_vk::Context, spec: &[(u32, [u8; 4])]) -> Result<inoise_vk::Pipeline> {
        let mut spec = spec.to_vec();
        if let Some(size) = self.workgroup_size(&ctx.device_info().limits)
            && let Some(w) = self.workgroup
        {
            spec.push((u32::from(w.size_id), size.to_le_bytes()));
        }
        Ok(inoise_vk::Pipeline::new(ctx, &self.words, &self.layout(), &spec)?)
    }

    /// The workgroup size this module runs at on a device with `limits`, where the catalogue
    /// lets the harness choose it (`None`: the module's own `local_size`): its
    /// [`Workgroup::preferred`] size clamped to `maxComputeWorkGroupInvocations` and
    /// `maxComputeWorkGroupSize[0]` ([`Workgroup::size_for`]); never below the default, so a
    /// device that cannot run the default is refused by the harness with its limit. Workgroup
    /// memory does not grow with the size (the shared tables are 512 entries whatever the
    /// workgroup); the harness checks it against `maxComputeSharedMemorySize`.
    pub fn workgroup_size(&self, limits: &inoise_vk::DeviceLimits) -> Option<u32> {
        let w = self.workgroup?;
        let default = self.interface.local_size[0];
        Some(w.size_for(default, limits.max_compute_work_group_invocations, limits.max_compute_work_group_size[0]))
    }

    /// An empty push-constant block of this module, to fill by member name.
    pub fn push(&self) -> Push<'_> {
        let size = self.interface.push_constants.as_ref().map_or(0, |p| p.size);
        Push { module: self, bytes: vec![0; size as usize] }
    }
}

/// A push-constant block written by member name at the offsets reflection found, so no
/// caller spells an offset or a padding.
#[derive(Clone, Debug)]
pub struct Push<'a> {
    module: &'a LoadedModule,
    bytes: Vec<u8>,
}

impl Push<'_> {
    /// Writes `words` (4-byte values) into member `name`, which must be of type `ty`.
    fn put(&mut self, name: &str, ty: ValueType, words: &[[u8; 4]]) -> Result<&mut Self> {
        let block = self.module.interface.push_constants.as_ref();
        let m = block
            .and_then(|b| b.members.iter().find(|m| m.name == name))
            .with_context(|| format!("{}: no push constant `{name}`", self.module.name))?;
        ensure!(m.ty == ty, "{}: push constant `{name}` is {}, not {ty}", self.module.name, m.ty);
        ensure!(words.len() * 4 == m.size as usize, "{}: `{name}` is {} bytes", self.module.name, m.size);
        for (k, w) in words.iter().enumerate() {
            let at = m.offset as usize + 4 * k;
            self.bytes[at..at + 4].copy_from_slice(w);
        }
        Ok(self)
    }

    /// Sets a `u32` member.
    pub fn u32(&mut self, name: &str, v: u32) -> Result<&mut Self> {
        self.put(name, ValueType::Scalar(Scalar::U32), &[v.to_le_bytes()])
    }

    /// Sets an `f32` member.
    pub fn f32(&mut self, name: &str, v: f32) -> Result<&mut Self> {
        self.put(name, ValueType::Scalar(Scalar::F32), &[v.to_le_bytes()])
    }

    /// Sets a `vec2<f32>` member.
    pub fn vec2(&mut self, name: &str, v: [f32; 2]) -> Result<&mut Self> {
        self.put(name, ValueType::Vector(2, Scalar::F32), &v.map(f32::to_le_bytes))
    }

    /// Sets a `vec4<f32>` member.
    pub fn vec4(&mut self, name: &str, v: [f32; 4]) -> Result<&mut Self> {
        self.put(name, ValueType::Vector(4, Scalar::F32), &v.map(f32::to_le_bytes))
    }

    /// Sets an `ivec4` member.
    pub fn ivec4(&mut self, name: &str, v: [i32; 4]) -> Result<&mut Self> {
        self.put(name, ValueType::Vector(4, Scalar::I32), &v.map(i32::to_le_bytes))
    }

    /// A copy with `count` set: the block of one chunk. Fails only if the module has no
    /// `count: u32` member, which [`Push::checked_count`] tells up front.
    pub fn with_count(&self, count: u32) -> Result<Vec<u8>> {
        let mut p = self.clone();
        p.u32("count", count)?;
        Ok(p.bytes)
    }

    /// Checks that `count` can be set, so the per-chunk [`Push::with_count`] cannot fail.
    pub fn checked_count(&self) -> Result<&Self> {
        self.with_count(0)?;
        Ok(self)
    }

    /// The block's bytes.
    pub fn bytes(&self) -> &[u8] {
        &self.bytes
    }
}

/// The push-constant block SPEC §12 gives `kind`, as the shipped modules of that kind have it
/// (`crates/inoise-shaders/tests/doc_figures.rs` holds them to the SPEC's table).
fn spec_push(kind: Kind) -> Option<&'static PushConstants> {
    inoise_shaders::MODULES.iter().find(|m| m.kind == kind).and_then(|m| m.interface.push_constants.as_ref())
}

/// A member as messages show it: its name where the module has one, its type and offset.
fn shown_member(m: &Member) -> String {
    let name = if m.name.is_empty() { String::new() } else { format!("`{}`, ", m.name) };
    format!("{name}{} at offset {}", m.ty, m.offset)
}

/// Whether a module's push constants have an `ivec4` where `noise_periodic`'s have `period`.
fn has_period(i: &Interface) -> bool {
    let Some(want) =
        spec_push(Kind::Point(PointFn::NoisePeriodic)).and_then(|p| p.members.iter().find(|m| m.name == "period"))
    else {
        return false;
    };
    i.push_constants.as_ref().is_some_and(|p| p.members.iter().any(|m| m.offset == want.offset && m.ty == want.ty))
}

/// Finds the push constants `kind` needs (SPEC §12: `count: u32` at offset 0, the periodic
/// kernel's `period: ivec4` at offset 16) by offset and type and gives them the SPEC's names,
/// which the harness sets them by; the block must be the SPEC's size. A module's own names
/// are not required (an optimiser strips them) and are shown where something is missing.
fn name_push_members(kind: Kind, i: &mut Interface) -> std::result::Result<(), String> {
    let want =
        spec_push(kind).ok_or_else(|| format!("no shipped module of kind {kind:?} to take its push constants from"))?;
    let layout = || {
        let members: Vec<String> =
            want.members.iter().map(|m| format!("{}: {} at {}", m.name, m.ty, m.offset)).collect();
        format!("{{ {} }}, {} bytes", members.join(", "), want.size)
    };
    let Some(block) = i.push_constants.as_mut() else {
        return Err(format!("no push constants, want {}", layout()));
    };
    let mut problems = Vec::new();
    let mut members = block.members.to_vec();
    for &(name, _) in kind.push_members() {
        let Some(w) = want.members.iter().find(|m| m.name == name) else { continue };
        match members.iter_mut().find(|m| m.offset == w.offset && m.ty == w.ty) {
            Some(m) => m.name = w.name.clone(),
            None => {
                let found = members
                    .iter()
                    .find(|m| m.offset == w.offset)
                    .map_or_else(|| "nothing there".to_string(), |m| format!("the module has {}", shown_member(m)));
                problems.push(format!("no push constant `{name}: {}` at offset {} ({found})", w.ty, w.offset));
            }
        }
    }
    if block.size != want.size {
        problems.push(format!("the push-constant block is {} bytes, want {}", block.size, layout()));
    }
    block.members = members.into();
    if problems.is_empty() { Ok(()) } else { Err(problems.join("; ")) }
}

/// A module's words from a file (a regular file, at most [`MAX_MODULE_BYTES`]), refusing
/// what cannot be SPIR-V before anything else reads it.
fn read_words(path: &Path) -> Result<Vec<u32>> {
    let bytes = limits::read_file(path, "--module", MAX_MODULE_BYTES)?;
    words_of(&bytes, path)
}

/// `bytes` (read from `path`) as SPIR-V words, refusing what cannot be SPIR-V.
fn words_of(bytes: &[u8], path: &Path) -> Result<Vec<u32>> {
    ensure!(
        !bytes.is_empty() && bytes.len().is_multiple_of(4),
        "{}: {} bytes is not a whole number of SPIR-V words",
        path.display(),
        bytes.len()
    );
    ensure!(
        bytes[..4] == 0x0723_0203u32.to_le_bytes(),
        "{}: not a SPIR-V module (magic number 0x{:08x}, want 0x07230203 little-endian)",
        path.display(),
        u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]])
    );
    Ok(bytes.chunks_exact(4).map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]])).collect())
}

/// A user's SPIR-V words that `spirv-val` accepted. naga is not a validator (its front end
/// panics on some malformed modules), so a user's module reaches naga only through this
/// type, whose one constructor runs `spirv-val` on exactly these words (on its stdin: not
/// the file again, which could have changed since it was read).
struct Validated {
    words: Vec<u32>,
}

impl Validated {
    /// Runs `spirv-val --target-env vulkan1.0` on `words` (read from `origin`, named in the
    /// error); a missing tool names its Debian package.
    ///
    /// Reflection and the audits read a module through rspirv, which refuses a literal string
    /// that is not UTF-8, while `spirv-val` does not check them: `glslc -g` (shaderc 2023.2)
    /// writes the text of an `#include`d file with its non-ASCII bytes mangled into `OpSource`.
    /// Such strings are debug information only, so a module rspirv cannot read is run and
    /// checked without its debug information, as `spirv-opt --strip-debug --strip-nonsemantic`
    /// writes it (validated again), and a note on stderr says so.
    fn new(words: Vec<u32>, origin: &Path) -> Result<Validated> {
        validate(&words, origin)?;
        let Err(unreadable) = inoise_reflect::debug::strip_debug(&words) else {
            return Ok(Validated { words });
        };
        let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
        let mut cmd = std::process::Command::new("spirv-opt");
        cmd.args(["--strip-debug", "--strip-nonsemantic", "-", "-o", "-"]);
        let out = limits::run_tool(cmd, "spirv-opt", "spirv-tools", Some(&bytes))
            .with_context(|| format!("{}: {unreadable}; removing its debug information", origin.display()))?;
        ensure!(
            out.status.success(),
            "{}: {unreadable}; spirv-opt --strip-debug cannot remove its debug information:\n{}",
            origin.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        );
        let stripped = words_of(&out.stdout, origin)?;
        validate(&stripped, origin)?;
        if let Err(e) = inoise_reflect::debug::strip_debug(&stripped) {
            bail!("{}: {e}, even without its debug information", origin.display());
        }
        eprintln!(
            "note: {}: {unreadable}: checking the module without its debug information (spirv-opt --strip-debug \
             --strip-nonsemantic)",
            origin.display()
        );
        Ok(Validated { words: stripped })
    }

    /// The interface of the validated words, from naga's parse without naga's validator
    /// (stricter than `spirv-val`, which has accepted them); a panic inside naga is a refusal.
    fn reflect(&self) -> std::result::Result<Interface, inoise_reflect::ReflectError> {
        let bytes: Vec<u8> = self.words.iter().flat_map(|w| w.to_le_bytes()).collect();
        inoise_reflect::reflect_spirv_valid(&bytes)
    }
}

/// Runs `spirv-val --target-env vulkan1.0` on `words` (read from `origin`, named in the error).
fn validate(words: &[u32], origin: &Path) -> Result<()> {
    let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
    let mut cmd = std::process::Command::new("spirv-val");
    cmd.args(["--target-env", "vulkan1.0", "-"]);
    let out = limits::run_tool(cmd, "spirv-val", "spirv-tools", Some(&bytes))
        .with_context(|| format!("{}: validating the module", origin.display()))?;
    if !out.status.success() {
        let why =
            [out.stderr, out.stdout].iter().map(|b| String::from_utf8_lossy(b).trim().to_string()).collect::<Vec<_>>();
        bail!("{}: spirv-val rejects the module:\n{}", origin.display(), why.join("\n").trim());
    }
    Ok(())
}

/// One line for every descriptor binding that more than one variable uses, read from the
/// SPIR-V decorations (so before naga, whose validator refuses such modules while `spirv-val`
/// accepts them). SPIR-V and Vulkan allow aliases and glslang passes them silently, but in a
/// point kernel one is a mistake: a user's own buffer at set 0, binding 2 next to
/// `-DINOISE_TABLES_BUFFER` reads (or overwrites) the tables there (docs/SHADERS.md).
pub fn aliased_bindings(words: &[u32]) -> Vec<String> {
    use std::collections::BTreeMap;
    // Words rspirv cannot read have no warning here; reading them for the interface says why.
    let variables = inoise_reflect::bindings::bound_variables(words).unwrap_or_default();
    let mut by_binding: BTreeMap<(u32, u32), Vec<&inoise_reflect::bindings::BoundVariable>> = BTreeMap::new();
    for v in &variables {
        by_binding.entry((v.set, v.binding)).or_default().push(v);
    }
    let mut out = Vec::new();
    for ((s, b), vars) in by_binding.into_iter().filter(|(_, vars)| vars.len() > 1) {
        let blocks: Vec<String> =
            vars.iter().map(|v| format!("`{}`", v.name.clone().unwrap_or_else(|| format!("%{}", v.id)))).collect();
        let hint = if (s, b) == (0, 2) && blocks.iter().any(|n| n == "`inoise_TablesBuffer`") {
            "; INOISE_TABLES_BUFFER puts the tables there: move your buffer or define INOISE_TABLES_BINDING"
        } else {
            ""
        };
        out.push(format!(
            "set {s}, binding {b} holds {} blocks ({}): they alias one buffer{hint}",
            vars.len(),
            blocks.join(", ")
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::{Source, name_push_members};
    use inoise_shaders::{Interface, Kind, PointFn, Scalar, ValueType};

    /// The shipped module's interface with every push-constant name replaced by `names`.
    fn renamed(module: &str, names: &[&'static str]) -> Interface {
        let mut i = inoise_shaders::module(module).unwrap().interface.clone();
        let block = i.push_constants.as_mut().unwrap();
        let mut members = block.members.to_vec();
        for (m, name) in members.iter_mut().zip(names) {
            m.name = (*name).into();
        }
        block.members = members.into();
        i
    }

    fn names(i: &Interface) -> Vec<String> {
        i.push_constants.as_ref().unwrap().members.iter().map(|m| m.name.to_string()).collect()
    }

    /// Push constants are found by offset and type (SPEC §12): unnamed or named otherwise,
    /// they get the SPEC's names, which the harness sets them by.
    #[test]
    fn push_constants_are_found_by_offset_and_type() {
        let mut i = renamed("noise_hash", &[""]);
        name_push_members(Kind::Point(PointFn::Noise), &mut i).unwrap();
        assert_eq!(names(&i), ["count"]);
        let periodic = Kind::Point(PointFn::NoisePeriodic);
        let mut i = renamed("noise_periodic", &["n", "", "", "", "p"]);
        assert!(super::has_period(&i));
        name_push_members(periodic, &mut i).unwrap();
        assert_eq!(names(&i), ["count", "", "", "", "period"]);
        assert!(!super::has_period(&renamed("noise_hash", &[""])));
    }

    /// A member of another type at a SPEC offset is named in the refusal, with the module's
    /// own name where it has one; a block of another size is refused with the SPEC's layout.
    #[test]
    fn a_push_constant_of_another_type_or_size_is_refused_with_the_modules_names() {
        let mut i = renamed("noise_hash", &["n"]);
        let block = i.push_constants.as_mut().unwrap();
        let mut members = block.members.to_vec();
        members[0].ty = ValueType::Scalar(Scalar::F32);
        block.members = members.into();
        let e = name_push_members(Kind::Point(PointFn::Noise), &mut i).unwrap_err();
        assert_eq!(e, "no push constant `count: u32` at offset 0 (the module has `n`, f32 at offset 0)");

        let mut i = renamed("noise_periodic", &["", "", "", "", ""]);
        let e = name_push_members(Kind::Point(PointFn::Noise), &mut i).unwrap_err();
        assert_eq!(e, "the push-constant block is 32 bytes, want { count: u32 at 0 }, 4 bytes");
    }

    fn limits(invocations: u32, size_x: u32) -> inoise_vk::DeviceLimits {
        inoise_vk::DeviceLimits {
            max_storage_buffer_range: 1 << 27,
            max_compute_work_group_count: [65535; 3],
            max_compute_work_group_invocations: invocations,
            max_compute_work_group_size: [size_x, size_x, 64],
            max_push_constants_size: 128,
            max_compute_shared_memory_size: 16384,
            timestamp_period: 1.0,
        }
    }

    #[test]
    fn shared_table_kernels_run_at_the_largest_size_the_device_allows() {
        let modules = Source::Shipped.modules().unwrap();
        let shared: Vec<_> = modules.iter().filter(|m| m.workgroup.is_some()).collect();
        assert_eq!(shared.len(), 4, "the four shared-table kernels");
        for m in shared {
            assert_eq!(m.interface.local_size, [128, 1, 1], "{}: portable default", m.name);
            assert_eq!(m.workgroup_size(&limits(1024, 1024)), Some(512), "{}: lavapipe", m.name);
            assert_eq!(m.workgroup_size(&limits(256, 256)), Some(256), "{}: SwiftShader", m.name);
            assert_eq!(m.workgroup_size(&limits(128, 128)), Some(128), "{}: Vulkan's minimum", m.name);
        }
        for m in modules.iter().filter(|m| m.workgroup.is_none()) {
            assert_eq!(m.workgroup_size(&limits(1024, 1024)), None, "{}: its own local size", m.name);
        }
    }

    /// The shipped modules are the generated data, in catalogue order, with their words.
    #[test]
    fn shipped_modules_are_the_generated_data() {
        let modules = Source::Shipped.modules().unwrap();
        assert_eq!(modules.len(), inoise_shaders::MODULES.len());
        for (m, s) in modules.iter().zip(inoise_shaders::MODULES) {
            assert_eq!((m.name.as_str(), &m.words[..], &m.interface), (s.name, s.spirv, &s.interface));
            assert_eq!(
                (m.kind, m.tables, m.check, m.timed, m.workgroup),
                (s.kind, s.tables, s.check, s.timed, s.workgroup)
            );
        }
    }
}
