//! `inoise check --wgsl FILE --function NAME`: certify a user's WGSL noise function as
//! `--glsl` certifies a GLSL one. WGSL has no overloading, so the function has one signature,
//! which is read from the file by naga's WGSL front end (wgpu's own naga, the one that will
//! compile the kernel: `inoise_wgpu::naga`), not found by trial compilation. It must be one of
//! docs/SPEC.md §12 ([`crate::glsl::signatures`]): `fn NAME(p: vec3<f32>) -> f32` (value) or
//! `-> vec4<f32>` (value + gradient), the cell forms `(vec3<i32>, vec3<f32>)`, and the 2-D
//! `fn NAME(p: vec2<f32>) -> f32 | vec3<f32>`. A kernel is generated that calls it, with the
//! interface of the WebGPU-core kernels and names that start with `inoise_check_`.
//!
//! The library: when the file uses a name that starts with `inoise_` and declares none such
//! name itself, the WGSL library (`inoise_shaders::INOISE_WGSL`) is appended to it (WGSL's
//! module-scope declarations are order-independent, so the file's own line numbers hold in
//! every message).

use super::Kernel;
use crate::Failure;
use crate::glsl::Signature;
use crate::limits::{self, MAX_TEXT_BYTES};
use crate::modules::LoadedModule;
use anyhow::anyhow;
use inoise_shaders::{Check, Interface, Kind, Tables};
use inoise_wgpu::naga;
use std::borrow::Cow;
use std::collections::BTreeSet;
use std::path::Path;

/// The names the generated kernel uses, which the file cannot declare.
const RESERVED_PREFIX: &str = "inoise_check_";

/// The generated kernel's entry point.
const ENTRY: &str = "inoise_check_main";

/// The generated kernel's workgroup size.
const LOCAL_SIZE: u32 = 64;

/// A WGSL value type of the signatures: `f32` or `i32` scalars and vectors.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Ty {
    /// `f32` (1) or `vecN<f32>`.
    F32(u8),
    /// `i32` (1) or `vecN<i32>`.
    I32(u8),
}

impl Ty {
    fn of(module: &naga::Module, ty: naga::Handle<naga::Type>) -> Option<Ty> {
        let (n, scalar) = match module.types[ty].inner {
            naga::TypeInner::Scalar(s) => (1, s),
            naga::TypeInner::Vector { size, scalar } => (size as u8, scalar),
            _ => return None,
        };
        match scalar {
            naga::Scalar::F32 => Some(Ty::F32(n)),
            naga::Scalar::I32 => Some(Ty::I32(n)),
            _ => None,
        }
    }

    fn wgsl(self) -> String {
        match self {
            Ty::F32(1) => "f32".into(),
            Ty::I32(1) => "i32".into(),
            Ty::F32(n) => format!("vec{n}<f32>"),
            Ty::I32(n) => format!("vec{n}<i32>"),
        }
    }
}

/// The parameter and return types of a signature.
fn types(sig: &Signature) -> (Vec<Ty>, Ty) {
    let outputs = sig.kind.outputs() as u8;
    match sig.kind {
        Kind::Point(f) => (vec![Ty::F32(f.dimension() as u8)], Ty::F32(outputs)),
        _ => (vec![Ty::I32(3), Ty::F32(3)], Ty::F32(outputs)),
    }
}

/// The list of certifiable signatures, for a message.
fn certifiable(function: &str) -> String {
    let sigs = crate::glsl::signatures().into_iter().map(|s| {
        let (params, ret) = types(&s);
        let params = params.iter().map(|t| t.wgsl()).collect::<Vec<_>>().join(", ");
        format!("fn {function}({params}) -> {} ({})", ret.wgsl(), s.label())
    });
    sigs.collect::<Vec<_>>().join("; ")
}

/// The identifiers of WGSL `text`, comments left out (WGSL's block comments nest).
fn identifiers(text: &str) -> Vec<&str> {
    let bytes = text.as_bytes();
    let (mut i, mut out) = (0, Vec::new());
    while i < bytes.len() {
        if bytes[i..].starts_with(b"//") {
            i += text[i..].find('\n').unwrap_or(text.len() - i);
        } else if bytes[i..].starts_with(b"/*") {
            let mut depth = 0;
            while i < bytes.len() {
                if bytes[i..].starts_with(b"/*") {
                    depth += 1;
                    i += 2;
                } else if bytes[i..].starts_with(b"*/") {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
        } else if bytes[i].is_ascii_alphabetic() || bytes[i] == b'_' {
            let start = i;
            while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                i += 1;
            }
            out.push(&text[start..i]);
        } else {
            i += 1;
        }
    }
    out
}

/// Whether the file needs the library: it uses an `inoise_` name and declares none.
fn needs_library(text: &str) -> bool {
    let ids = identifiers(text);
    let declares = ["fn", "struct", "alias", "const", "override", "var", "let"];
    // `var<storage, read> name`: the address space and access mode are not the name.
    let template = ["storage", "uniform", "private", "workgroup", "function", "read", "read_write"];
    let declared: BTreeSet<&str> = (0..ids.len())
        .filter(|&k| declares.contains(&ids[k]))
        .filter_map(|k| ids[k + 1..].iter().copied().find(|n| !template.contains(n)))
        .collect();
    let used: BTreeSet<&str> = ids.iter().copied().filter(|n| n.starts_with("inoise_")).collect();
    !used.is_empty() && !declared.iter().any(|n| n.starts_with("inoise_"))
}

/// The generated kernel: bindings 0 (points), 1 (results) and 3 (`{ count }`) as the
/// WebGPU-core kernels, calling `function` with `sig`.
fn wrapper(function: &str, sig: &Signature) -> String {
    let (input, args) = match sig.kind {
        Kind::Point(f) => ("vec4<f32>", format!("inoise_check_in[i].{}", &"xyzw"[..f.dimension()])),
        _ => ("inoise_check_CellPoint", "inoise_check_in[i].cell.xyz, inoise_check_in[i].frac.xyz".into()),
    };
    let (output, store) = match sig.kind.outputs() {
        3 => (
            "inoise_check_Grad2".to_string(),
            format!("let g = {function}({args});\n    inoise_check_out[i] = inoise_check_Grad2(g.x, g.y, g.z);"),
        ),
        n => (Ty::F32(n as u8).wgsl(), format!("inoise_check_out[i] = {function}({args});")),
    };
    format!(
        "\n// Generated by `inoise check --wgsl`: the interface of the WebGPU-core kernels (docs/SPEC.md §12),\n\
         // calling the function under test.\n\
         struct inoise_check_CellPoint {{ cell: vec4<i32>, frac: vec4<f32> }}\n\
         struct inoise_check_Grad2 {{ v: f32, dx: f32, dy: f32 }}\n\
         struct inoise_check_Push {{ count: u32 }}\n\
         @group(0) @binding(0) var<storage, read> inoise_check_in: array<{input}>;\n\
         @group(0) @binding(1) var<storage, read_write> inoise_check_out: array<{output}>;\n\
         @group(0) @binding(3) var<uniform> inoise_check_push: inoise_check_Push;\n\
         @compute @workgroup_size({LOCAL_SIZE})\n\
         fn {ENTRY}(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {{\n\
         \x20   let i = id.y * (groups.x * {LOCAL_SIZE}u) + id.x;\n\
         \x20   if (i >= inoise_check_push.count) {{\n\
         \x20       return;\n\
         \x20   }}\n\
         \x20   {store}\n\
         }}\n"
    )
}

/// Whether `name` can be the function under test: a WGSL identifier outside the generated
/// kernel's prefix.
fn check_name(name: &str) -> Result<(), String> {
    let identifier = name.chars().next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        && name != "_";
    if !identifier {
        return Err(format!("--function {name:?} is not a WGSL identifier"));
    }
    if name.starts_with("__") || name.starts_with(RESERVED_PREFIX) {
        return Err(format!(
            "--function {name}: names that start with `__` (WGSL) or `{RESERVED_PREFIX}` (the kernel the checker \
             generates) are reserved"
        ));
    }
    Ok(())
}

/// The kernel that checks `function` of `file`. A file or function that cannot be checked is
/// bad input (exit status 2).
pub fn wrap(file: &Path, function: &str) -> Result<Kernel, Failure> {
    check_name(function).map_err(|e| Failure::input(anyhow!(e)))?;
    let bytes = limits::read_file(file, "--wgsl", MAX_TEXT_BYTES).map_err(Failure::input)?;
    let text =
        String::from_utf8(bytes).map_err(|e| Failure::input(anyhow!("--wgsl {}: not UTF-8 ({e})", file.display())))?;
    let library = needs_library(&text);
    let source = if library { format!("{text}\n{}", inoise_shaders::INOISE_WGSL) } else { text.clone() };
    let path = file.display().to_string();
    let parsed = naga::front::wgsl::parse_str(&source)
        .map_err(|e| Failure::input(anyhow!("--wgsl {path}:\n{}", e.emit_to_string_with_path(&source, &path))))?;
    let found = parsed.functions.iter().find(|(_, f)| f.name.as_deref() == Some(function));
    let Some((_, f)) = found else {
        let library = if library { " (nor in the inoise library appended to it)" } else { "" };
        return Err(Failure::input(anyhow!("--wgsl {path}: no function `{function}` in the file{library}")));
    };
    let params: Option<Vec<Ty>> = f.arguments.iter().map(|a| Ty::of(&parsed, a.ty)).collect();
    let ret = f.result.as_ref().and_then(|r| Ty::of(&parsed, r.ty));
    let sig =
        crate::glsl::signatures().into_iter().find(|s| params.as_ref().zip(ret) == Some((&types(s).0, types(s).1)));
    let Some(sig) = sig else {
        return Err(Failure::input(anyhow!(
            "--wgsl {path}: `{function}` has no signature of docs/SPEC.md §12; the certifiable ones: {}",
            certifiable(function)
        )));
    };
    let wgsl = format!("{source}{}", wrapper(function, &sig));
    // The whole kernel through naga's validator with WebGPU's capabilities, here rather than
    // at pipeline creation: a file the kernel cannot be built from is bad input.
    let module = naga::front::wgsl::parse_str(&wgsl)
        .map_err(|e| Failure::input(anyhow!("--wgsl {path}: the generated kernel:\n{}", e.emit_to_string(&wgsl))))?;
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::default())
        .validate(&module)
        .map_err(|e| Failure::input(anyhow!("--wgsl {path}:\n{}", e.emit_to_string_with_path(&wgsl, &path))))?;
    let name = format!("{function} ({})", sig.label());
    let interface = Interface {
        entry_point: Cow::Borrowed(ENTRY),
        stage: Cow::Borrowed("compute"),
        local_size: [LOCAL_SIZE, 1, 1],
        local_size_x_id: None,
        workgroup_memory: 0,
        bindings: Cow::Borrowed(&[]),
        push_constants: None,
        spec_constants: Cow::Borrowed(&[]),
    };
    let module = LoadedModule {
        name: name.clone(),
        words: Vec::new(),
        interface,
        kind: sig.kind,
        tables: Tables::Embedded,
        check: Check::Exact,
        timed: false,
        workgroup: None,
    };
    Ok(Kernel { name, module, wgsl, entry: ENTRY.into(), local_size: LOCAL_SIZE })
}

#[cfg(test)]
mod tests {
    use super::{identifiers, needs_library};

    #[test]
    fn the_library_is_appended_to_a_file_that_uses_it_and_defines_none_of_it() {
        assert_eq!(identifiers("a /* b /* c */ d */ e // f\ng_1"), ["a", "e", "g_1"]);
        assert!(needs_library("fn f(p: vec3<f32>) -> f32 { return inoise_noise3(p); }"));
        assert!(!needs_library("fn f(p: vec3<f32>) -> f32 { return p.x; } // inoise_noise3"));
        assert!(!needs_library(
            "fn inoise_f(p: vec3<f32>) -> f32 { return p.x; }\nfn g() -> f32 { return inoise_f(vec3(0.0)); }"
        ));
        assert!(!needs_library("var<private> inoise_x: f32; fn g() -> f32 { return inoise_x + inoise_y; }"));
    }
}
