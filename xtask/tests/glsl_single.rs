//! The one-file include `glsl/inoise_single.glsl` (for loaders without `#include`): it has no
//! `#include` line, it is what `inoise-shaders` exports, `--check` holds it, and it compiles
//! in every profile and stage the include promises with no `-I` path. Also which GLSL ES
//! stages need `precision` lines (docs/SHADERS.md says: fragment only).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_path_buf()
}

fn text(out: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr))
}

fn single() -> String {
    std::fs::read_to_string(root().join("glsl/inoise_single.glsl")).unwrap()
}

/// Compiles `source` as `name` (its extension gives the stage) in an empty folder, so no
/// `#include` could be resolved.
fn glslang(name: &str, source: &str, args: &[&str]) -> Output {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join(name), source).unwrap();
    let mut cmd = Command::new("glslangValidator");
    cmd.args(args).arg(name);
    if args.contains(&"-V") {
        cmd.args(["-o", "out.spv"]);
    }
    cmd.current_dir(tmp.path()).output().expect("glslangValidator (Debian package glslang-tools)")
}

/// Calls every public function, so every profile type-checks all of them.
const CALLS: &str = "inoise_noise3(p) + inoise_noise3_cell(ivec3(1, 2, 3), p) + inoise_noise3_grad(p).y \
    + inoise_noise3_cell_grad(ivec3(4), p).z + inoise_noise3_periodic(p, ivec3(4, 5, 6)) + inoise_classic3(p) \
    + inoise_classic3_grad(p).w + inoise_fbm3(p, 4, 2.0, 0.5) + inoise_turbulence3(p, 3, 2.0, 0.5) \
    + inoise_ridged3(p, 3, 2.0, 0.5, 1.0)";

/// A shader of `stage` that calls every function, the include pasted in first.
fn shader(version: &str, preamble: &str, stage: &str) -> String {
    let body = match stage {
        "vert" => format!(
            "layout(location = 0) in vec3 pos;\n#ifdef VULKAN\nlayout(location = 0)\n#endif\nout float v;\nvoid main() {{ vec3 p = pos; v = {CALLS}; gl_Position = vec4(pos, v); }}\n"
        ),
        "frag" => format!(
            "#ifdef VULKAN\nlayout(location = 0)\n#endif\nin vec3 pos;\nlayout(location = 0) out vec4 color;\nvoid main() {{ vec3 p = pos; color = vec4({CALLS}); }}\n"
        ),
        _ => format!(
            "layout(local_size_x = 64) in;\nlayout(std430, binding = 0) buffer Out {{ float o[]; }};\n\
             void main() {{ vec3 p = vec3(gl_GlobalInvocationID); o[gl_GlobalInvocationID.x] = {CALLS}; }}\n"
        ),
    };
    format!("#version {version}\n{preamble}{}\n{body}", single())
}

#[test]
fn single_include_has_no_include_line_and_is_what_inoise_shaders_exports() {
    let s = single();
    let includes: Vec<&str> = s.lines().filter(|l| l.trim_start().starts_with("#include")).collect();
    assert!(includes.is_empty(), "{includes:?}");
    assert!(s == inoise_shaders::INOISE_GLSL_SINGLE, "INOISE_GLSL_SINGLE is not glsl/inoise_single.glsl");
    // The tables and the shared-table mode are inside, once each.
    assert_eq!(s.matches("#define INOISE_TABLES_GLSL\n").count(), 1);
    assert_eq!(s.matches("#define INOISE_SHARED_GLSL\n").count(), 1);
    assert!(s.contains(&std::fs::read_to_string(root().join("glsl/inoise_tables.glsl")).unwrap()));
}

#[test]
fn single_include_compiles_in_every_profile_and_stage_without_include_paths() {
    let es_frag = "precision highp float;\nprecision highp int;\n";
    let mut failures = Vec::new();
    for defines in ["", "#define INOISE_EMBED_CONST\n", "#define INOISE_GRADIENT_EXPANDED\n"] {
        for stage in ["vert", "frag", "comp"] {
            let es = if stage == "frag" { es_frag } else { "" };
            let cases = [
                ("vulkan 450", shader("450", defines, stage), vec!["-V", "--target-env", "vulkan1.0"]),
                ("GLSL 330 core", shader("330 core", defines, stage), vec![]),
                ("GLSL ES 3.00", shader("300 es", &format!("{es}{defines}"), stage), vec![]),
                ("GLSL ES 3.10", shader("310 es", &format!("{es}{defines}"), stage), vec![]),
                ("GLSL 450 (GL)", shader("450", defines, stage), vec![]),
            ];
            for (profile, src, args) in cases {
                // No compute stage before GLSL 4.30 / ES 3.10.
                if stage == "comp" && (profile == "GLSL 330 core" || profile == "GLSL ES 3.00") {
                    continue;
                }
                let out = glslang(&format!("user.{stage}"), &src, &args);
                if !out.status.success() {
                    failures.push(format!("{profile} {stage} [{}]: {}", defines.trim(), text(&out)));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The shared-table mode is in the one file too (it needed `#include` before).
#[test]
fn single_include_has_the_shared_table_mode() {
    let src = format!(
        "#version 450\nlayout(local_size_x = 128) in;\n#define INOISE_TABLES_SHARED\n\
         #define INOISE_TABLES_SHARED_AFTER_LAYOUT\n{}\n\
         layout(std430, binding = 0) buffer Out {{ float o[]; }};\n\
         void main() {{ inoise_tables_shared_init(); o[gl_GlobalInvocationID.x] = inoise_noise3(vec3(gl_GlobalInvocationID)); }}\n",
        single()
    );
    let out = glslang("user.comp", &src, &["-V", "--target-env", "vulkan1.0"]);
    assert!(out.status.success(), "{}", text(&out));
}

/// GLSL ES gives `float` no default precision in fragment shaders only; vertex and compute
/// shaders default to `highp` for `float` and `int` and compile without `precision` lines.
#[test]
fn es_needs_precision_lines_only_in_fragment_shaders() {
    for (version, stage) in [("300 es", "vert"), ("310 es", "vert"), ("310 es", "comp"), ("320 es", "comp")] {
        let out = glslang(&format!("user.{stage}"), &shader(version, "", stage), &[]);
        assert!(out.status.success(), "{version} {stage}: {}", text(&out));
    }
    for version in ["300 es", "310 es", "320 es"] {
        let out = glslang("user.frag", &shader(version, "", "frag"), &[]);
        assert!(!out.status.success(), "{version} frag compiled without precision lines");
        assert!(text(&out).contains("default precision"), "{version}: {}", text(&out));
    }
}

/// `cargo xtask shaders --check` fails when the one file is stale.
#[test]
fn shaders_check_holds_the_single_include() {
    let tmp = tempfile::tempdir().unwrap();
    let mut stack = vec![PathBuf::from("glsl")];
    while let Some(d) = stack.pop() {
        std::fs::create_dir_all(tmp.path().join(&d)).unwrap();
        for e in std::fs::read_dir(root().join(&d)).unwrap() {
            let rel = d.join(e.unwrap().file_name());
            if root().join(&rel).is_dir() {
                stack.push(rel);
            } else {
                std::fs::copy(root().join(&rel), tmp.path().join(&rel)).unwrap();
            }
        }
    }
    let xtask = |args: &[&str]| Command::new(env!("CARGO_BIN_EXE_xtask")).args(args).output().unwrap();
    let t = tmp.path().to_str().unwrap();
    let out = xtask(&["shaders", "--root", t]);
    assert!(out.status.success(), "{}", text(&out));
    let built = std::fs::read_to_string(tmp.path().join("glsl/inoise_single.glsl")).unwrap();
    assert!(built == single(), "a fresh build differs from the committed glsl/inoise_single.glsl");
    let out = xtask(&["shaders", "--check", "--root", t]);
    assert!(out.status.success(), "{}", text(&out));
    // An edit to the include the one file was not regenerated for.
    let include = tmp.path().join("glsl/inoise.glsl");
    let edited = std::fs::read_to_string(&include).unwrap() + "// an edit\n";
    std::fs::write(&include, edited).unwrap();
    let out = xtask(&["shaders", "--check", "--root", t]);
    assert!(!out.status.success());
    assert!(text(&out).contains("glsl/inoise_single.glsl: stale"), "{}", text(&out));
}
