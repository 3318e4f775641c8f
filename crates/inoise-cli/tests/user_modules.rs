//! `inoise check --module FILE.spv` on modules that `spirv-val` accepts but naga's validator
//! refuses (docs/SPEC.md §12): a `writeonly` output buffer, and glslang's HLSL output, which
//! mixes signedness in integer adds. Then the HLSL round trip of `cargo xtask export`: every
//! exported point kernel compiles with glslang's HLSL front end and passes the check bit for
//! bit. No test here is skipped when a tool is missing: it fails, naming the Debian package.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn inoise(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_inoise")).args(args).output().expect("run inoise")
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

/// `glslangValidator ARGS`, failing the test (with the package to install) when it is missing.
fn glslang(args: &[&str]) -> Output {
    Command::new("glslangValidator")
        .args(args)
        .output()
        .expect("glslangValidator: install glslang-tools (Debian: apt-get install glslang-tools)")
}

/// Checks `spv` with `inoise check --module` and asserts one module passed bit for bit.
fn passes(spv: &Path) {
    let o = inoise(&["check", "--quiet", "--points", "2000", "--module", spv.to_str().unwrap()]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(0), "{}: {t}", spv.display());
    assert!(String::from_utf8_lossy(&o.stdout).trim_end().ends_with("1 passed, 0 failed"), "{}: {t}", spv.display());
}

/// SPEC §12 says binding 1 is written only: a kernel that says so (`writeonly`, SPIR-V
/// `NonReadable`, which naga's validator refuses for storage buffers) is accepted and exact.
#[test]
fn a_writeonly_output_buffer_is_accepted() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("writeonly.comp");
    std::fs::write(
        &src,
        "#version 450\n#extension GL_GOOGLE_include_directive : require\n\
         layout(local_size_x = 64) in;\n#include \"inoise.glsl\"\n\
         layout(std430, set = 0, binding = 0) readonly buffer In { vec4 points[]; };\n\
         layout(std430, set = 0, binding = 1) writeonly buffer Out { float values[]; };\n\
         layout(push_constant) uniform Push { uint count; } push;\n\
         void main() {\n\
             uint i = gl_GlobalInvocationID.y * (gl_NumWorkGroups.x * 64u) + gl_GlobalInvocationID.x;\n\
             if (i >= push.count) { return; }\n\
             values[i] = inoise_noise3(points[i].xyz);\n\
         }\n",
    )
    .unwrap();
    let spv = dir.path().join("writeonly.spv");
    let include = format!("-I{}", root().join("glsl").display());
    let o = glslang(&["-V", "--target-env", "vulkan1.0", &include, src.to_str().unwrap(), "-o", spv.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    passes(&spv);
}

/// Every exported HLSL file compiles with glslang's HLSL front end, and that of every point and
/// cell kernel gives the same values bit for bit: through `check --module` where that knows
/// the interface (Improved Noise or its gradient, `{ uint count; }`, no specialization
/// constants), through `check --manifest` for classic noise, its gradient, periodic noise, the
/// shared-table kernels and the 2-D kernels.
#[test]
fn exported_hlsl_compiles_with_glslang_and_passes_the_check() {
    let dir = tempfile::tempdir().unwrap();
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let o = Command::new(cargo)
        .args(["run", "--quiet", "-p", "xtask", "--features", "export", "--", "export", "--to"])
        .arg(dir.path())
        .current_dir(root())
        .output()
        .expect("run cargo");
    assert!(o.status.success(), "{}", text(&o));
    let mut checked = Vec::new();
    for m in inoise_shaders::MODULES {
        let hlsl = dir.path().join(format!("hlsl/{}.hlsl", m.name));
        let spv = dir.path().join(format!("{}.spv", m.name));
        let o = glslang(&["-D", "-V", "-S", "comp", "-e", "main", hlsl.to_str().unwrap(), "-o", spv.to_str().unwrap()]);
        assert!(o.status.success(), "{}: {}", m.name, text(&o));
        use inoise_shaders::{Kind, PointFn};
        let point =
            matches!(m.kind, Kind::Point(PointFn::Noise | PointFn::NoiseExpanded | PointFn::NoiseGrad) | Kind::Cell(_))
                && m.check == inoise_shaders::Check::Exact
                && m.interface.push_constants.as_ref().is_some_and(|p| p.size == 4)
                && m.interface.spec_constants.is_empty();
        if point {
            passes(&spv);
            checked.push(m.name);
        }
    }
    // noise_hash, noise_expanded, noise_grad, their _buffer variants and the two cell kernels.
    assert_eq!(checked.len(), 8, "{checked:?}");

    // The other point kernels are checked here through a manifest of their own, the shipped
    // entries (kind, interface) naming the round-tripped files, by `check --manifest`: the
    // manifest route of another tree's build. (`check --module FILE` reads them too, with
    // `--computes` for classic and 2-D noise: tests/optimised.rs.)
    let tree = dir.path().join("tree");
    std::fs::create_dir_all(tree.join("spirv")).unwrap();
    let shipped = std::fs::read_to_string(root().join("spirv/manifest.json")).unwrap();
    let mut manifest: serde_json::Value = serde_json::from_str(&shipped).unwrap();
    let others: Vec<&str> = inoise_shaders::MODULES
        .iter()
        .filter(|m| {
            matches!(m.kind, inoise_shaders::Kind::Point(_))
                && m.check == inoise_shaders::Check::Exact
                && !checked.contains(&m.name)
        })
        .map(|m| m.name)
        .collect();
    let entries = manifest["modules"].as_array_mut().unwrap();
    entries.retain(|e| others.contains(&e["name"].as_str().unwrap()));
    for e in entries.iter_mut() {
        let name = e["name"].as_str().unwrap().to_string();
        let bytes = std::fs::read(dir.path().join(format!("{name}.spv"))).unwrap();
        std::fs::write(tree.join(format!("spirv/{name}.spv")), &bytes).unwrap();
        e["file"] = format!("spirv/{name}.spv").into();
        e["size"] = bytes.len().into();
        e["sha256"] = inoise_reflect::manifest::sha256_hex(&bytes).into();
        if !e["local_size_x_id"].is_null() {
            // A specialized workgroup size: SPIRV-Cross writes it as a macro with the default,
            // which glslang fixes, so the round trip runs at the default size, unspecialized.
            e.as_object_mut().unwrap().remove("workgroup");
            e["local_size_x_id"] = serde_json::Value::Null;
            e["specialization_constants"] = serde_json::json!([]);
        }
    }
    assert_eq!(
        entries.len(),
        9,
        "classic, classic_grad, noise_periodic, the two shared-table kernels and the four 2-D ones: {others:?}"
    );
    let path = tree.join("spirv/manifest.json");
    std::fs::write(&path, serde_json::to_string_pretty(&manifest).unwrap()).unwrap();
    let o = inoise(&["check", "--quiet", "--points", "500", "--manifest", path.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(String::from_utf8_lossy(&o.stdout).trim_end().ends_with("9 passed, 0 failed"), "{}", text(&o));
}
