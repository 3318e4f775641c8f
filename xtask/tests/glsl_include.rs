//! The include as engines load it. `glsl/inoise.glsl` has no `#include` line, so a resolver
//! that substitutes every `#include "name"` line it sees without evaluating `#if` (moderngl's,
//! and other engines' loaders) handles it; the shared-table mode is a second file the kernel
//! includes itself. Also which GLSL ES stages need `precision` lines (docs/SHADERS.md says:
//! fragment only).

mod common;

use common::{body, copy_glsl, read, root, text, xtask};
use std::process::{Command, Output};

/// A textual include resolver such as moderngl's: every line `#include "name"` is replaced by
/// the text registered as `name` (recursively), whatever `#if` it sits in; a name that is not
/// registered is an error, `cannot include "name"`.
fn resolve(source: &str, files: &[(&str, String)], depth: usize) -> Result<String, String> {
    assert!(depth < 8, "#include nested too deep");
    let mut out = String::new();
    for line in source.lines() {
        match line.trim().strip_prefix("#include") {
            Some(rest) => {
                let name = rest.trim().trim_matches('"');
                let (_, text) =
                    files.iter().find(|(n, _)| *n == name).ok_or_else(|| format!("cannot include \"{name}\""))?;
                out.push_str(&resolve(text, files, depth + 1)?);
            }
            None => out.push_str(line),
        }
        out.push('\n');
    }
    Ok(out)
}

/// Compiles `source` as `name` (its extension gives the stage) in an empty folder, so glslang
/// itself could resolve no `#include`.
fn glslang(name: &str, source: &str, args: &[&str]) -> (Output, Option<Vec<u8>>) {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join(name), source).unwrap();
    let mut cmd = Command::new("glslangValidator");
    cmd.args(args).arg(name);
    if args.contains(&"-V") {
        cmd.args(["-o", "out.spv"]);
    }
    let out = cmd.current_dir(tmp.path()).output().expect("glslangValidator (Debian package glslang-tools)");
    let spv = std::fs::read(tmp.path().join("out.spv")).ok();
    (out, spv)
}

const VK: &[&str] = &["-V", "--target-env", "vulkan1.0"];

#[test]
fn the_include_has_no_include_line_and_is_what_inoise_shaders_exports() {
    let s = read("glsl/inoise.glsl");
    let includes: Vec<&str> = s.lines().filter(|l| l.trim_start().starts_with("#include")).collect();
    assert!(includes.is_empty(), "{includes:?}");
    assert!(s == inoise_shaders::INOISE_GLSL, "INOISE_GLSL is not glsl/inoise.glsl");
    assert!(read("glsl/inoise_shared.glsl") == inoise_shaders::INOISE_SHARED_GLSL);
    // The tables are inside, once.
    assert_eq!(s.matches("#define INOISE_TABLE_P_WORDS ").count(), 1);
}

/// A user shader that includes only `inoise.glsl`, through the textual resolver with nothing
/// else registered, compiles; the same resolver stops at the shared mode's include when that
/// file is not registered, whatever `#if` is around it, so it is the resolver that moderngl's
/// `cannot include` came from.
#[test]
fn a_textual_resolver_that_ignores_if_handles_the_include() {
    let files = [("inoise.glsl", read("glsl/inoise.glsl"))];
    let user = "#version 450\n#include \"inoise.glsl\"\nlayout(local_size_x = 64) in;\n\
        layout(std430, binding = 0) buffer Out { float o[]; };\n\
        void main() { vec3 p = vec3(gl_GlobalInvocationID) * 0.1; \
        o[gl_GlobalInvocationID.x] = inoise_noise3(p) + inoise_noise3_grad(p).y + inoise_fbm3(p, 4, 2.0, 0.5); }\n";
    let resolved = resolve(user, &files, 0).unwrap();
    for args in [VK, &[][..]] {
        let (out, _) = glslang("user.comp", &resolved, args);
        assert!(out.status.success(), "{args:?}: {}", text(&out));
    }
    let guarded = "#version 450\n#include \"inoise.glsl\"\n#if defined(INOISE_TABLES_SHARED)\n\
        #include \"inoise_shared.glsl\"\n#endif\n";
    assert_eq!(resolve(guarded, &files, 0), Err("cannot include \"inoise_shared.glsl\"".into()));
}

/// A shipped shared-table kernel resolved by the textual resolver from the files of `glsl/`
/// compiles to exactly the shipped module, which glslang built with its own `#include`: the
/// resolver changes nothing, and the kernel includes `inoise_shared.glsl` itself.
#[test]
fn a_shared_table_kernel_resolves_textually_to_the_shipped_module() {
    let files = [
        ("inoise.glsl", read("glsl/inoise.glsl")),
        ("inoise_shared.glsl", read("glsl/inoise_shared.glsl")),
        ("kernels/point.glsl", read("glsl/kernels/point.glsl")),
    ];
    let mut checked = 0;
    for m in inoise_shaders::MODULES.iter().filter(|m| m.tables == inoise_shaders::Tables::Shared) {
        let kernel = read(m.source);
        assert!(kernel.contains("#include \"inoise_shared.glsl\"\n"), "{}", m.source);
        let resolved = resolve(&kernel, &files, 0).unwrap();
        let mut args: Vec<String> = VK.iter().map(|s| s.to_string()).collect();
        args.extend(m.defines.iter().map(|d| format!("-D{d}")));
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let (out, spv) = glslang("kernel.comp", &resolved, &args);
        assert!(out.status.success(), "{}: {}", m.name, text(&out));
        let shipped = std::fs::read(root().join(format!("spirv/{}.spv", m.name))).unwrap();
        assert!(spv.as_deref() == Some(&shipped[..]), "{}: the textual resolution differs from spirv/", m.name);
        checked += 1;
    }
    assert_eq!(checked, 4, "noise_hash_shared, noise_expanded_shared, noise_grid, noise_expanded_grid");
}

/// Shared mode in a user's shader: define the macro, include both files, in this order.
#[test]
fn a_user_shader_in_shared_mode_compiles_and_one_without_the_second_file_does_not() {
    let files = [("inoise.glsl", read("glsl/inoise.glsl")), ("inoise_shared.glsl", read("glsl/inoise_shared.glsl"))];
    let shader = |includes: &str| {
        format!(
            "#version 450\nlayout(local_size_x = 128) in;\n#define INOISE_TABLES_SHARED\n\
             #define INOISE_TABLES_SHARED_AFTER_LAYOUT\n{includes}\
             layout(std430, binding = 0) buffer Out {{ float o[]; }};\n\
             void main() {{ inoise_tables_shared_init(); o[gl_GlobalInvocationID.x] = inoise_noise3(vec3(gl_GlobalInvocationID)); }}\n"
        )
    };
    let both = resolve(&shader("#include \"inoise.glsl\"\n#include \"inoise_shared.glsl\"\n"), &files, 0).unwrap();
    let (out, _) = glslang("user.comp", &both, VK);
    assert!(out.status.success(), "{}", text(&out));
    // Without the second file the mode's functions have no body: a link error, not a silent
    // fallback.
    let one = resolve(&shader("#include \"inoise.glsl\"\n"), &files, 0).unwrap();
    let (out, _) = glslang("user.comp", &one, VK);
    assert!(!out.status.success());
    assert!(text(&out).contains("inoise_tables_shared_init"), "{}", text(&out));
    // The second file alone, or before the first, says what to do.
    let (out, _) = glslang("user.comp", &resolve(&shader("#include \"inoise_shared.glsl\"\n"), &files, 0).unwrap(), VK);
    assert!(!out.status.success());
    assert!(text(&out).contains("include inoise.glsl, then this file"), "{}", text(&out));
}

/// A shader of `stage` that calls every function, the include pasted in after the preamble.
fn shader(version: &str, preamble: &str, stage: &str) -> String {
    format!("#version {version}\n{preamble}{}\n{}", read("glsl/inoise.glsl"), body(stage))
}

/// GLSL ES gives `float` no default precision in fragment shaders only; vertex and compute
/// shaders default to `highp` for `float` and `int` and compile without `precision` lines.
#[test]
fn es_needs_precision_lines_only_in_fragment_shaders() {
    for (version, stage) in [("300 es", "vert"), ("310 es", "vert"), ("310 es", "comp"), ("320 es", "comp")] {
        let (out, _) = glslang(&format!("user.{stage}"), &shader(version, "", stage), &[]);
        assert!(out.status.success(), "{version} {stage}: {}", text(&out));
    }
    for version in ["300 es", "310 es", "320 es"] {
        let (out, _) = glslang("user.frag", &shader(version, "", "frag"), &[]);
        assert!(!out.status.success(), "{version} frag compiled without precision lines");
        assert!(text(&out).contains("default precision"), "{version}: {}", text(&out));
    }
    let es = "precision highp float;\nprecision highp int;\n";
    let (out, _) = glslang("user.frag", &shader("300 es", es, "frag"), &[]);
    assert!(out.status.success(), "{}", text(&out));
}

/// `cargo xtask shaders --check` holds the tables region of the include: an edit inside it is
/// stale, and a build rewrites the region and keeps every hand-written line.
#[test]
fn shaders_check_holds_the_tables_region() {
    let tmp = copy_glsl();
    let t = tmp.path().to_str().unwrap();
    let out = xtask(&["shaders", "--root", t]);
    assert!(out.status.success(), "{}", text(&out));
    let include = tmp.path().join("glsl/inoise.glsl");
    let committed = read("glsl/inoise.glsl");
    assert!(std::fs::read_to_string(&include).unwrap() == committed, "a build changed glsl/inoise.glsl");
    // One table word changed inside the region, one comment added outside it.
    let word = "#define INOISE_TABLE_P_WORDS uint[128](0x5b89a097u,";
    assert!(committed.contains(word), "Perlin's P starts 151, 160, 137, 91");
    let edited = committed.replacen(word, "#define INOISE_TABLE_P_WORDS uint[128](0x5b89a096u,", 1) + "// a note\n";
    std::fs::write(&include, &edited).unwrap();
    let out = xtask(&["shaders", "--check", "--root", t]);
    assert!(!out.status.success());
    assert!(text(&out).contains("glsl/inoise.glsl: stale"), "{}", text(&out));
    let out = xtask(&["shaders", "--root", t]);
    assert!(out.status.success(), "{}", text(&out));
    assert!(std::fs::read_to_string(&include).unwrap() == committed.clone() + "// a note\n");
}
