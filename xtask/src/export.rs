//! `cargo xtask export --to DIR`: every SPIR-V module of `spirv/` translated to WGSL
//! (`DIR/wgsl/`, naga), MSL (`DIR/msl/`, SPIRV-Cross) and HLSL (`DIR/hlsl/`, SPIRV-Cross).
//! A module that cannot be translated is reported by name with the error, after all modules
//! were tried.
//!
//! The translator is chosen per language by what it keeps (measured, docs/SHADERS.md): naga
//! drops `NoContraction`, SPIRV-Cross keeps it (MSL `[[clang::optnone]]` helpers such as
//! `spvFMul`, HLSL `precise`), so MSL and HLSL come from Debian's `spirv-cross`. WGSL has no
//! `precise` at all and stays with naga, whose output is parsed and validated again here.
//! Each translation is checked for what can be checked without its compiler: every manifest
//! binding at its index, and the no-contraction spelling present wherever the module has
//! `NoContraction` operations.

use crate::ExportArgs;
use anyhow::{Context, Result, anyhow, bail, ensure};
use inoise_reflect as reflect;
use inoise_reflect::manifest::{Manifest, ModuleEntry};
use std::path::Path;
use std::process::Command;

/// The Metal buffer index of the push-constant block: the first after SPEC §12's three
/// bindings, whose indices are their binding numbers.
pub const MSL_PUSH_BUFFER: u32 = 3;
/// The Metal Shading Language version asked of SPIRV-Cross, as it spells it and as Metal
/// does (`-std=metal2.3`).
pub const MSL_VERSION: (&str, &str) = ("20300", "2.3");
/// The HLSL shader model asked of SPIRV-Cross (5.0: D3D11 and every D3D12 device).
pub const HLSL_SHADER_MODEL: &str = "50";

pub fn run(args: &ExportArgs) -> Result<()> {
    let root = crate::root();
    let manifest: Manifest = serde_json::from_str(&std::fs::read_to_string(root.join("spirv/manifest.json"))?)
        .context("reading spirv/manifest.json (run `cargo xtask shaders` first)")?;
    for sub in ["wgsl", "msl", "hlsl"] {
        std::fs::create_dir_all(args.to.join(sub))?;
    }
    let mut failed = Vec::new();
    for m in &manifest.modules {
        let spv = std::fs::read(root.join(&m.file)).with_context(|| format!("reading {}", m.file))?;
        match export_module(&spv, m, &args.to) {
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

/// Translates one module, writing `wgsl/<name>.wgsl`, `msl/<name>.metal` and
/// `hlsl/<name>.hlsl` under `dir`.
pub fn export_module(spv: &[u8], m: &ModuleEntry, dir: &Path) -> Result<()> {
    let module = reflect::parse(spv)?;
    let info = reflect::validate(&module)?;
    let wgsl = wgsl(&module, &info)?;
    let words: Vec<u32> = spv.chunks_exact(4).map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]])).collect();
    let msl = msl(&words, m)?;
    let hlsl = hlsl(&words, m)?;
    let name = m.name();
    std::fs::write(dir.join(format!("wgsl/{name}.wgsl")), wgsl)?;
    std::fs::write(dir.join(format!("msl/{name}.metal")), msl)?;
    std::fs::write(dir.join(format!("hlsl/{name}.hlsl")), hlsl)?;
    Ok(())
}

/// naga's WGSL, checked to round-trip through naga's WGSL front end and validator.
fn wgsl(module: &naga::Module, info: &naga::valid::ModuleInfo) -> Result<String> {
    use naga::back::wgsl;
    let text = wgsl::write_string(module, info, wgsl::WriterFlags::empty()).map_err(|e| anyhow!("WGSL writer: {e}"))?;
    let reparsed =
        naga::front::wgsl::parse_str(&text).map_err(|e| anyhow!("WGSL re-parse: {}", e.emit_to_string(&text)))?;
    reflect::validate(&reparsed).context("WGSL re-validation")?;
    Ok(text)
}

/// How many operations the module marks `NoContraction` (SPIR-V `OpDecorate %x 42`).
pub fn no_contraction_count(words: &[u32]) -> usize {
    instructions(words).filter(|i| i[0] & 0xffff == 71 && i.len() == 3 && i[2] == 42).count()
}

/// The module's instructions after the 5-word header, each with its opcode word first.
fn instructions(words: &[u32]) -> impl Iterator<Item = &[u32]> {
    let mut at = 5.min(words.len());
    std::iter::from_fn(move || {
        let len = (*words.get(at)? >> 16) as usize;
        let i = words.get(at..at + len.max(1))?;
        at += len.max(1);
        Some(i)
    })
}

/// Runs Debian's `spirv-cross` on `words` with `args`, returning its output text.
fn spirv_cross(words: &[u32], args: &[&str]) -> Result<String> {
    let tmp = tempfile::tempdir()?;
    let input = tmp.path().join("module.spv");
    std::fs::write(&input, words.iter().flat_map(|w| w.to_le_bytes()).collect::<Vec<u8>>())?;
    let out = Command::new("spirv-cross").arg(&input).args(args).output().map_err(|e| {
        anyhow!("cannot run spirv-cross ({e}): install spirv-cross (Debian: apt-get install spirv-cross)")
    })?;
    ensure!(
        out.status.success(),
        "spirv-cross {} failed ({}): {}",
        args.join(" "),
        out.status,
        String::from_utf8_lossy(&out.stderr).trim()
    );
    Ok(String::from_utf8(out.stdout)?)
}

/// The words with `Binding 3` ([`MSL_PUSH_BUFFER`]) added to the push-constant variable, so
/// `--msl-decoration-binding` puts it after the descriptor bindings instead of at 0 (where
/// it would share `[[buffer(0)]]` with the inputs). Only SPIRV-Cross reads these words: a
/// Binding on a push-constant block is not valid for Vulkan.
fn with_push_binding(words: &[u32]) -> Vec<u32> {
    const OP_VARIABLE: u32 = 59;
    const OP_DECORATE: u32 = 71;
    const PUSH_CONSTANT: u32 = 9;
    const BINDING: u32 = 33;
    let push = instructions(words).find(|i| i[0] & 0xffff == OP_VARIABLE && i.get(3) == Some(&PUSH_CONSTANT));
    let Some(push) = push.map(|i| i[2]) else { return words.to_vec() };
    let mut out = words[..5].to_vec();
    let mut placed = false;
    for i in instructions(words) {
        if !placed && i[0] & 0xffff == OP_DECORATE {
            out.extend([4 << 16 | OP_DECORATE, push, BINDING, MSL_PUSH_BUFFER]);
            placed = true;
        }
        out.extend_from_slice(i);
    }
    out
}

/// SPIRV-Cross's MSL with the manifest's binding numbers as buffer indices, checked for a
/// `[[buffer(n)]]` per binding (and the push constants at [`MSL_PUSH_BUFFER`]) and for its
/// `optnone` helpers where the module has `NoContraction` operations.
pub fn msl(words: &[u32], m: &ModuleEntry) -> Result<String> {
    let text =
        spirv_cross(&with_push_binding(words), &["--msl", "--msl-version", MSL_VERSION.0, "--msl-decoration-binding"])?;
    let entry = text.lines().find(|l| l.starts_with("kernel void")).ok_or_else(|| anyhow!("MSL has no kernel"))?;
    let mut want: Vec<u32> = m.interface.bindings.iter().map(|b| b.binding).collect();
    ensure!(m.interface.bindings.iter().all(|b| b.set == 0), "MSL: only set 0 maps to buffer indices");
    if m.interface.push_constants.is_some() {
        want.push(MSL_PUSH_BUFFER);
    }
    let mut got: Vec<u32> = entry
        .split("[[buffer(")
        .skip(1)
        .map(|s| s.split(')').next().unwrap_or("").parse::<u32>())
        .collect::<std::result::Result<_, _>>()
        .context("MSL buffer index")?;
    want.sort_unstable();
    got.sort_unstable();
    ensure!(
        got == want,
        "MSL buffer indices {got:?}, want {want:?} (the bindings, push constants at {MSL_PUSH_BUFFER})"
    );
    if no_contraction_count(words) > 0 {
        ensure!(text.contains("[[clang::optnone]]"), "MSL lost NoContraction: no optnone helper");
    }
    Ok(format!(
        "// generated by `cargo xtask export` (spirv-cross --msl, Metal Shading Language {}), do not edit.\n\
         // Buffers: [[buffer(n)]] is set 0, binding n (docs/SPEC.md §12); the push constants are [[buffer({MSL_PUSH_BUFFER})]].\n{text}",
        MSL_VERSION.1,
    ))
}

/// SPIRV-Cross's HLSL, made to keep the interface through an HLSL compiler: typed
/// `StructuredBuffer`s (not `ByteAddressBuffer`s, which compile to `uint` arrays) with the
/// manifest's strides, the push constants in `b0` (`[[vk::push_constant]]` when compiled for
/// Vulkan), the number of workgroups in `b1`. Checked for `precise` where the module has
/// `NoContraction` operations.
pub fn hlsl(words: &[u32], m: &ModuleEntry) -> Result<String> {
    let text = spirv_cross(words, &["--hlsl", "--shader-model", HLSL_SHADER_MODEL])?;
    let text = structured_buffers(&text, m)?;
    let text = constant_buffers(&text, words)?;
    if no_contraction_count(words) > 0 {
        ensure!(text.contains("precise "), "HLSL lost NoContraction: no `precise`");
    }
    Ok(format!(
        "// generated by `cargo xtask export` (spirv-cross --hlsl, shader model 5.0), do not edit.\n\
         // Registers: t<n>/u<n> is set 0, binding n (docs/SPEC.md §12); b0 the push constants; b1 the\n\
         // dispatch's number of workgroups (uint3), which HLSL has no system value for: write it per dispatch.\n\
         // Compiled for Vulkan by glslang (VULKAN defined), b0 is a push-constant block and there is no\n\
         // number of workgroups (glslang's HLSL front end cannot declare it): dispatch one row of groups.\n{text}"
    ))
}

/// The HLSL element type of a buffer with `stride` bytes an element, and the member that
/// holds the 16 bytes at `offset` (SPIRV-Cross reads elements as `uint` / `uint4` words).
fn element(stride: u32) -> Result<&'static str> {
    Ok(match stride {
        4 => "uint",
        // Not `uint3`: glslang aligns a `uint3` element to 16 bytes (a 16-byte stride).
        12 => "inoise_uint1x3",
        16 => "uint4",
        32 => "inoise_uint4x2",
        s => bail!("HLSL: no structured type for a {s}-byte element"),
    })
}

/// Replaces SPIRV-Cross's `ByteAddressBuffer`s by `StructuredBuffer`s of the manifest's
/// element size and rewrites their `Load`/`Store` calls into element accesses. Every access
/// must be `NAME.LoadK(INDEX * STRIDE + OFFSET)` or a `NAME.StoreK(INDEX * STRIDE + OFFSET, V);`
/// statement, as SPIRV-Cross writes them for these kernels; anything else fails the export.
fn structured_buffers(text: &str, m: &ModuleEntry) -> Result<String> {
    use regex::Regex;
    let decl = Regex::new(r"^(RW)?ByteAddressBuffer (\w+) : register\(([tu])(\d+)\);$").expect("regex");
    let mut buffers = Vec::new();
    let mut lines = Vec::new();
    for line in text.lines() {
        if let Some(c) = decl.captures(line) {
            let binding: u32 = c[4].parse()?;
            let b = m
                .interface
                .bindings
                .iter()
                .find(|b| b.binding == binding)
                .ok_or_else(|| anyhow!("HLSL register {}{binding} is no binding of the manifest", &c[3]))?;
            let rw = c.get(1).map_or("", |_| "RW");
            lines.push(format!(
                "{rw}StructuredBuffer<{}> {} : register({}{binding});",
                element(b.stride)?,
                &c[2],
                &c[3]
            ));
            buffers.push((c[2].to_string(), b.stride));
        } else {
            lines.push(line.to_string());
        }
    }
    if buffers.iter().any(|b| b.1 == 32) {
        let at = lines.iter().position(|l| l.contains("StructuredBuffer")).unwrap_or(0);
        lines.insert(at, "struct inoise_uint4x2 { uint4 w0; uint4 w1; };".into());
    }
    if buffers.iter().any(|b| b.1 == 12) {
        let at = lines.iter().position(|l| l.contains("StructuredBuffer")).unwrap_or(0);
        lines.insert(at, "struct inoise_uint1x3 { uint x; uint y; uint z; };".into());
    }
    let mut text = lines.join("\n") + "\n";
    for (name, stride) in &buffers {
        let index = r"(\w+|\([^()]*\))";
        let member = |offset: u32, width: u32| -> Result<String> {
            match (*stride, offset, width) {
                (4, 0, 1) | (16, 0, 4) => Ok(String::new()),
                // The 2-D gradient's three floats (value, d/dx, d/dy), stored one by one.
                (12, 0 | 4 | 8, 1) => Ok(format!(".{}", ["x", "y", "z"][offset as usize / 4])),
                (32, 0 | 16, 4) => Ok(format!(".w{}", offset / 16)),
                _ => bail!("HLSL: `{name}` accessed at byte {offset}, {width} words, of a {stride}-byte element"),
            }
        };
        let width = |k: &str| if k.is_empty() { 1 } else { k.parse().unwrap_or(0) };
        let store = Regex::new(&format!(r"(?m)^(\s*){name}\.Store(\d?)\({index} \* {stride} \+ (\d+), (.*)\);$"))?;
        let mut error = None;
        text = store
            .replace_all(&text, |c: &regex::Captures| {
                member(c[4].parse().unwrap_or(u32::MAX), width(&c[2]))
                    .map(|mem| format!("{}{name}[{}]{mem} = {};", &c[1], &c[3], &c[5]))
                    .unwrap_or_else(|e| {
                        error = Some(e);
                        String::new()
                    })
            })
            .into_owned();
        let load = Regex::new(&format!(r"{name}\.Load(\d?)\({index} \* {stride} \+ (\d+)\)"))?;
        text = load
            .replace_all(&text, |c: &regex::Captures| {
                member(c[3].parse().unwrap_or(u32::MAX), width(&c[1]))
                    .map(|mem| format!("{name}[{}]{mem}", &c[2]))
                    .unwrap_or_else(|e| {
                        error = Some(e);
                        String::new()
                    })
            })
            .into_owned();
        if let Some(e) = error {
            return Err(e);
        }
        ensure!(
            !text.contains(&format!("{name}.Load")) && !text.contains(&format!("{name}.Store")),
            "HLSL: an access to `{name}` is not of the form this export rewrites"
        );
    }
    Ok(text)
}

/// Gives SPIRV-Cross's two constant buffers their registers: the push constants `b0`
/// (a push-constant block under glslang's `VULKAN`), the number of workgroups `b1` (under
/// `VULKAN`, a constant 0: one row).
fn constant_buffers(text: &str, words: &[u32]) -> Result<String> {
    use regex::Regex;
    let groups = Regex::new(r"cbuffer SPIRV_Cross_NumWorkgroups\n\{\n    uint3 (\w+) : packoffset\(c0\);\n\};\n")?;
    let mut text = text.to_string();
    if let Some(c) = groups.captures(&text.clone()) {
        let var = c[1].to_string();
        text = groups
            .replace(
                &text,
                format!(
                    "#ifdef VULKAN\n\
                     static const uint3 {var} = uint3(0u, 1u, 1u);\n\
                     #else\n\
                     cbuffer SPIRV_Cross_NumWorkgroups : register(b1)\n{{\n    uint3 {var} : packoffset(c0);\n}};\n\
                     #endif\n"
                ),
            )
            .into_owned();
    }
    ensure!(!text.contains("SPIRV_Cross_NumWorkgroups\n{"), "HLSL: the number of workgroups is not where expected");
    let push = Regex::new(r"(?m)^cbuffer (\w+)\n\{")?;
    let pushes: Vec<String> =
        push.captures_iter(&text).map(|c| c[1].to_string()).filter(|n| n != "SPIRV_Cross_NumWorkgroups").collect();
    ensure!(pushes.len() <= 1, "HLSL: constant buffers {pushes:?}, want at most the push constants");
    if let Some(p) = pushes.first() {
        if let Some(instance) = push_instance(words) {
            text = push_member_names(&text, p, &instance)?;
        }
        text = text.replacen(
            &format!("cbuffer {p}\n{{"),
            // glslang gives a register's binding to a push-constant block too, which Vulkan refuses.
            &format!("#ifdef VULKAN\n[[vk::push_constant]] cbuffer {p}\n#else\ncbuffer {p} : register(b0)\n#endif\n{{"),
            1,
        );
    }
    Ok(text)
}

/// Gives the members of the push-constant cbuffer `block` their SPIR-V names: SPIRV-Cross
/// prefixes them with the instance name `instance` (`inoise_push_count`), since cbuffer members are
/// globals in HLSL, and SPEC §12's interface is named `count`. Where a bare name is already in
/// use (it would shadow or be shadowed), the block keeps SPIRV-Cross's names.
fn push_member_names(text: &str, block: &str, instance: &str) -> Result<String> {
    use regex::Regex;
    let body = Regex::new(&format!(r"cbuffer {block}\n\{{\n((?:    .*\n)*)\}};"))?;
    let Some(c) = body.captures(text) else { bail!("HLSL: cbuffer {block} is not where expected") };
    let member = Regex::new(r"^    \w+ (\w+) : packoffset")?;
    let word = |w: &str| Regex::new(&format!(r"\b{w}\b"));
    let mut renames = Vec::new();
    for line in c[1].lines() {
        let m = member.captures(line).ok_or_else(|| anyhow!("HLSL: push-constant member `{line}`"))?;
        let prefixed = m[1].to_string();
        if let Some(bare) = prefixed.strip_prefix(&format!("{instance}_")) {
            if word(bare)?.is_match(text) {
                // A bare name in use elsewhere (`z` in the grid kernels): keep every prefix.
                return Ok(text.to_string());
            }
            renames.push((prefixed.clone(), bare.to_string()));
        }
    }
    let mut text = text.to_string();
    for (prefixed, bare) in renames {
        text = word(&prefixed)?.replace_all(&text, bare.as_str()).into_owned();
    }
    Ok(text)
}

/// The `OpName` of the push-constant variable, if it has one.
fn push_instance(words: &[u32]) -> Option<String> {
    let id = instructions(words).find(|i| i[0] & 0xffff == 59 && i.get(3) == Some(&9))?[2];
    let name = instructions(words).find(|i| i[0] & 0xffff == 5 && i.get(1) == Some(&id))?;
    let bytes: Vec<u8> = name[2..].iter().flat_map(|w| w.to_le_bytes()).take_while(|&b| b != 0).collect();
    String::from_utf8(bytes).ok()
}
