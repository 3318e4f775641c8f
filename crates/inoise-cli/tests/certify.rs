//! What `inoise check` must not certify: a `--glsl` file that redirects the generated kernel
//! with its preprocessor, a loop a GPU may never leave, a manifest with nothing to check.
//! Each case is a real file run through the real binary on the default device.

use std::path::Path;
use std::process::{Command, Output};

fn inoise(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_inoise")).args(args).output().expect("run inoise")
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

/// `check --glsl` of `source` (a file of functions) for `--function f`.
fn check_glsl(dir: &Path, source: &str) -> Output {
    let file = dir.join("mine.glsl");
    std::fs::write(&file, source).unwrap();
    inoise(&["check", "--quiet", "--points", "200", "--glsl", file.to_str().unwrap(), "--function", "f"])
}

/// A `main` of the file's own that computes the shipped noise, renamed away from the kernel's
/// by a macro, and a wrong `f`: the file is a compilation unit of its own, so the kernel
/// still calls the wrong `f`, and its own `main` does not link (the kernel has one).
#[test]
fn a_main_of_the_file_and_a_macro_cannot_stand_in_for_the_function() {
    let dir = tempfile::tempdir().unwrap();
    let o = check_glsl(
        dir.path(),
        "#include \"inoise.glsl\"\n\
         layout(std430, set = 0, binding = 0) readonly buffer I { vec4 p[]; };\n\
         layout(std430, set = 0, binding = 1) buffer O { float v[]; };\n\
         void main() { uint i = gl_GlobalInvocationID.x; v[i] = inoise_noise3(p[i].xyz); }\n\
         #define main inoise_unused_main\n\
         float f(vec3 p) { return 0.0; }\n",
    );
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(t.contains("no function `f`") && t.contains("main("), "glslang's link error names main: {t}");
    assert!(!t.contains("passed"), "{t}");
    // Without the file's main: the kernel calls the file's `f`, which is wrong.
    let o = check_glsl(dir.path(), "#define main inoise_unused_main\nfloat f(vec3 p) { return 0.0; }\n");
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    assert!(t.contains("f (value)") && t.contains("values differ"), "{t}");
}

/// A wrong `f`, then `#define f inoise_noise3`: the macro renames nothing in the kernel's unit,
/// so the wrong `f` is what is checked, and fails.
#[test]
fn a_macro_after_the_function_does_not_rename_the_call() {
    let dir = tempfile::tempdir().unwrap();
    let o =
        check_glsl(dir.path(), "#include \"inoise.glsl\"\nfloat f(vec3 p) { return 0.0; }\n#define f inoise_noise3\n");
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    assert!(t.contains("f (value)") && t.contains("values differ") && t.contains("0 passed, 1 failed"), "{t}");
}

/// A loop without an exit around the shipped noise computes the right values on lavapipe
/// (which stops any loop after 65535 iterations) and would hang a GPU: not certifiable, the
/// loop named. The same function with a counted loop is certified.
#[test]
fn a_loop_that_may_not_end_is_named_and_not_certified() {
    let dir = tempfile::tempdir().unwrap();
    let o = check_glsl(
        dir.path(),
        "#include \"inoise.glsl\"\n\
         float f(vec3 p) { float r = inoise_noise3(p); while (true) { } return r; }\n",
    );
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    let row =
        String::from_utf8_lossy(&o.stdout).lines().find(|l| l.starts_with("f (value)")).unwrap_or_default().to_string();
    assert!(row.contains("not certifiable: loop %") && row.contains("in f(vf3;: it has no exit"), "{t}");
    assert!(row.contains("may not end on a GPU"), "{row}");
    let o = check_glsl(
        dir.path(),
        "#include \"inoise.glsl\"\n\
         float f(vec3 p) { precise float r = 0.0; for (int i = 0; i < 1; ++i) { r += inoise_noise3(p); } return r; }\n",
    );
    let t = text(&o);
    assert_eq!(o.status.code(), Some(0), "{t}");
    assert!(t.trim_end().ends_with("1 passed, 0 failed"), "{t}");
}

/// A data-dependent exit is a loop the checker cannot see the end of either: it goes on while
/// `x` is a number, so a GPU would spin at every point but a NaN.
#[test]
fn a_loop_with_a_data_dependent_exit_is_not_certified() {
    let dir = tempfile::tempdir().unwrap();
    let o = check_glsl(
        dir.path(),
        "#include \"inoise.glsl\"\nfloat f(vec3 p) { while (p.x == p.x) { } return inoise_noise3(p); }\n",
    );
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    assert!(t.contains("not certifiable: loop %") && t.contains("may not end on a GPU"), "{t}");
}

/// A manifest with nothing to check bit for bit certifies nothing: exit 2 with the reason,
/// never `0 passed, 0 failed` and 0.
#[test]
fn a_manifest_with_nothing_to_check_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let spirv = dir.path().join("spirv");
    std::fs::create_dir_all(&spirv).unwrap();
    let shipped: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../spirv/manifest.json")).unwrap(),
    )
    .unwrap();
    let manifest = spirv.join("manifest.json");
    let mut empty = shipped.clone();
    empty["modules"] = serde_json::json!([]);
    let mut bound_only = shipped.clone();
    bound_only["modules"].as_array_mut().unwrap().retain(|m| m["check"] == "bound");
    assert!(!bound_only["modules"].as_array().unwrap().is_empty(), "the shipped manifest has a `bound` module");
    for (what, m) in [("no module", &empty), ("only `bound` modules", &bound_only)] {
        // The `bound` modules' files, so that the refusal is about the checks, not a missing file.
        for e in m["modules"].as_array().unwrap() {
            let name = e["file"].as_str().unwrap();
            let from = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(name);
            std::fs::write(dir.path().join(name), std::fs::read(from).unwrap()).unwrap();
        }
        std::fs::write(&manifest, serde_json::to_string(m).unwrap()).unwrap();
        for extra in [&[][..], &["--points", "64"]] {
            let mut args = vec!["check", "--quiet", "--manifest", manifest.to_str().unwrap()];
            args.extend_from_slice(extra);
            let o = inoise(&args);
            let t = text(&o);
            assert_eq!(o.status.code(), Some(2), "{what} {extra:?}: {t}");
            assert!(t.contains("has no module that is checked bit for bit") && !t.contains("passed"), "{what}: {t}");
        }
    }
}
