//! A user's point kernel with `-DINOISE_TABLES_BUFFER` and a buffer of its own at set 0,
//! binding 2: glslang and `spirv-val` pass it silently (two blocks, one binding), so
//! `inoise check --module` names the clash on stderr before anything else.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

fn glsl_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../glsl")
}

/// Compiles a point kernel (docs/SPEC.md §12) whose own buffer `Mine` sits at `binding`.
fn kernel(dir: &Path, binding: u32) -> PathBuf {
    let source = format!(
        "#version 450\n#extension GL_GOOGLE_include_directive : require\n\
         #define INOISE_TABLES_BUFFER\n#define INOISE_NO_CLASSIC\n#include \"inoise.glsl\"\n\
         layout(local_size_x = 64) in;\n\
         layout(set = 0, binding = 0) readonly buffer In {{ vec4 p[]; }} inp;\n\
         layout(set = 0, binding = 1) buffer Out {{ float v[]; }} outp;\n\
         layout(set = 0, binding = {binding}) readonly buffer Mine {{ uint words[]; }} mine;\n\
         layout(push_constant) uniform Pc {{ uint count; }} pc;\n\
         void main() {{\n\
             uint i = gl_GlobalInvocationID.y * (gl_NumWorkGroups.x * gl_WorkGroupSize.x) + gl_GlobalInvocationID.x;\n\
             if (i >= pc.count || mine.words.length() == 0) return;\n\
             outp.v[i] = inoise_noise3(inp.p[i].xyz);\n\
         }}\n"
    );
    let comp = dir.join(format!("mine{binding}.comp"));
    let spv = dir.join(format!("mine{binding}.spv"));
    std::fs::write(&comp, source).unwrap();
    let out = Command::new("glslangValidator")
        .args(["-V", "--target-env", "vulkan1.0"])
        .arg(format!("-I{}", glsl_dir().display()))
        .arg("-o")
        .arg(&spv)
        .arg(&comp)
        .output()
        .expect("glslangValidator not found: install glslang-tools");
    assert!(out.status.success(), "{}", text(&out));
    let val = Command::new("spirv-val").args(["--target-env", "vulkan1.0"]).arg(&spv).output().expect("spirv-val");
    assert!(val.status.success(), "spirv-val accepts the aliasing module: {}", text(&val));
    spv
}

fn check(spv: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_inoise"))
        .args(["check", "--quiet", "--points", "2000", "--module"])
        .arg(spv)
        .output()
        .unwrap()
}

#[test]
fn a_user_buffer_at_the_tables_binding_is_named_by_check() {
    let dir = tempfile::tempdir().unwrap();
    let out = check(&kernel(dir.path(), 2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("warning: ")
            && stderr.contains("set 0, binding 2 holds 2 blocks (`inoise_TablesBuffer`, `Mine`)")
            && stderr.contains("INOISE_TABLES_BINDING"),
        "{}",
        text(&out)
    );
    // The reflection of a user's module does not hinge on naga's validator (which refuses two
    // blocks at one binding): the aliases are one descriptor, and the module is checked with
    // its tables read there.
    assert!(out.status.success(), "{}", text(&out));
}

#[test]
fn a_user_buffer_elsewhere_gets_no_warning() {
    let dir = tempfile::tempdir().unwrap();
    let spv = kernel(dir.path(), 3);
    let out = check(&spv);
    assert!(!String::from_utf8_lossy(&out.stderr).contains("warning"), "{}", text(&out));
}
