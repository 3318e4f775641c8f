//! `inoise check --module` on kernels that compute correct noise but touch memory outside
//! their buffers: each is `FAIL` with exit status 1, naming the binding.
//! The kernels are user GLSL implementing the point-kernel interface (docs/SPEC.md §12),
//! compiled here with glslangValidator.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn inoise(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_inoise")).args(args).output().expect("run inoise")
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

/// A point kernel computing `inoise_noise3` (so every value is right), then `extra`.
fn kernel(extra: &str) -> String {
    format!(
        "#version 450\n\
         #extension GL_GOOGLE_include_directive : require\n\
         layout(local_size_x = 64, local_size_y = 1, local_size_z = 1) in;\n\
         #include \"inoise.glsl\"\n\
         layout(std430, set = 0, binding = 0) readonly buffer inoise_Inputs {{ vec4 inoise_in[]; }};\n\
         layout(std430, set = 0, binding = 1) buffer inoise_Outputs {{ float inoise_out[]; }};\n\
         layout(push_constant) uniform inoise_Push {{ uint count; }} inoise_push;\n\
         void main()\n\
         {{\n\
             uint i = gl_GlobalInvocationID.y * (gl_NumWorkGroups.x * gl_WorkGroupSize.x) + gl_GlobalInvocationID.x;\n\
             if (i >= inoise_push.count) {{\n\
                 return;\n\
             }}\n\
             uint count = inoise_push.count;\n\
             float v = inoise_noise3(inoise_in[i].xyz);\n\
             inoise_out[i] = v;\n\
             {extra}\n\
         }}\n"
    )
}

/// The four kernels of the issue: writes near, far and before the output; a read far out.
const NEAR: &str = "inoise_out[count + (i & 63u)] = -7.0;";
const FAR: &str = "inoise_out[count + (1u << 22) + i] = -7.0;";
const BEFORE: &str = "inoise_out[int(i & 63u) - 64] = -7.0;";
const READ_FAR: &str = "if (inoise_in[count + (1u << 22) + i].w == 12345.0) { inoise_out[i] = 1.0; }";

/// Compile `extra`'s kernel into `dir/name.spv`.
fn compile(dir: &Path, name: &str, extra: &str) -> PathBuf {
    let src = dir.join(format!("{name}.comp"));
    let spv = dir.join(format!("{name}.spv"));
    std::fs::write(&src, kernel(extra)).unwrap();
    let include = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../glsl");
    let out = Command::new("glslangValidator")
        .args(["-V", "--target-env", "vulkan1.0"])
        .arg(format!("-I{}", include.display()))
        .arg("-o")
        .arg(&spv)
        .arg(&src)
        .output()
        .expect("glslangValidator (apt-get install glslang-tools)");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stdout));
    spv
}

/// `inoise check` of the kernel `extra` with `more` arguments: its output.
fn check(name: &str, extra: &str, more: &[&str]) -> Output {
    let dir = tempfile::tempdir().unwrap();
    let spv = compile(dir.path(), name, extra);
    let mut args = vec!["check", "--quiet", "--points", "300", "--module", spv.to_str().unwrap()];
    args.extend_from_slice(more);
    inoise(&args)
}

/// Exit status 1, one FAIL row naming `binding` and `how`, and the count line.
fn assert_fails(o: &Output, binding: u32, how: &str) {
    let t = text(o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    let stdout = String::from_utf8_lossy(&o.stdout);
    let row = stdout.lines().find(|l| l.contains("FAIL")).unwrap_or_else(|| panic!("no FAIL row: {t}"));
    assert!(row.contains("out-of-bounds access") && row.contains(&format!("binding {binding} ")), "{row}");
    assert!(row.contains(how), "{row}");
    assert!(stdout.trim_end().ends_with("0 passed, 1 failed"), "{t}");
}

#[test]
fn a_write_just_past_the_output_fails_by_its_guard() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("report.json");
    let o = check("near", NEAR, &["--json", json.to_str().unwrap()]);
    assert_fails(&o, 1, "guard region");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("wrote binding 1") && stdout.contains("after the end"), "{stdout}");
    // Found in the GPU-assisted run first, on its 6 + 8 * 64 points: the first byte past
    // their 518 floats.
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let m = &j["modules"][0];
    assert_eq!(m["passed"], false);
    assert_eq!(
        m["out_of_bounds"],
        serde_json::json!({ "binding": 1, "offset": 518 * 4, "access": "write", "found_by": "guard" })
    );
}

#[test]
fn a_write_far_past_the_output_fails_by_gpu_assisted_validation() {
    assert_fails(&check("far", FAR, &[]), 1, "GPU-assisted validation");
}

#[test]
fn a_write_before_the_output_fails_by_gpu_assisted_validation() {
    let o = check("before", BEFORE, &[]);
    assert_fails(&o, 1, "GPU-assisted validation");
    assert!(String::from_utf8_lossy(&o.stdout).contains("before the start"), "{}", text(&o));
}

#[test]
fn a_read_far_past_the_input_fails_by_gpu_assisted_validation() {
    let o = check("read_far", READ_FAR, &[]);
    assert_fails(&o, 0, "GPU-assisted validation");
    assert!(String::from_utf8_lossy(&o.stdout).contains("read binding 0"), "{}", text(&o));
}

/// Without the layer only the guards check bounds: the near write still fails; what lavapipe
/// drops (a far write) passes, and the row says that bounds were checked by guards only.
#[test]
fn without_validation_the_report_says_bounds_were_checked_by_guards_only() {
    assert_fails(&check("near_nv", NEAR, &["--no-validation"]), 1, "guard region");
    let o = check("far_nv", FAR, &["--no-validation"]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(0), "{t}");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains(
            "pass (bounds checked by guard regions only, --no-validation: reads and accesses farther than 64 KiB \
             outside a buffer not checked)"
        ),
        "{t}"
    );
}

#[test]
fn a_shipped_module_passes_both_checks() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("report.json");
    let o =
        inoise(&["check", "--quiet", "--points", "300", "--module", "noise_hash", "--json", json.to_str().unwrap()]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(0), "{t}");
    let row = String::from_utf8_lossy(&o.stdout).lines().find(|l| l.starts_with("noise_hash")).map(str::to_string);
    assert!(row.as_deref().is_some_and(|r| r.trim_end().ends_with("  pass")), "{t}");
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let m = &j["modules"][0];
    assert_eq!(m["bounds"], "guard regions, and GPU-assisted validation on 518 points");
    assert_eq!(m["out_of_bounds"], serde_json::Value::Null);
}
