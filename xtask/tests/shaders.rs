//! Tests of the shader assets: the committed outputs are fresh and reproducible, every module
//! validates, the include compiles in every profile and stage it promises, and the generated
//! tables decode to exactly the Rust tables.

mod common;

use common::{body, copy_glsl, root, text, xtask};
use std::path::Path;
use std::process::{Command, Output};

fn manifest() -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(root().join("spirv/manifest.json")).unwrap()).unwrap()
}

/// Compiles `source` as a file named `name` (its extension gives the stage) with `args`.
fn glslang(name: &str, source: &str, args: &[&str]) -> Output {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join(name);
    std::fs::write(&file, source).unwrap();
    let spv = tmp.path().join("out.spv");
    let mut cmd = Command::new("glslangValidator");
    cmd.args(args).arg(&file);
    if args.contains(&"-V") {
        cmd.arg("-o").arg(&spv);
    }
    cmd.current_dir(root()).output().expect("glslangValidator (Debian package glslang-tools)")
}

#[test]
fn shaders_check_is_clean() {
    let out = xtask(&["shaders", "--check"]);
    assert!(out.status.success(), "{}", text(&out));
}

#[test]
fn every_module_passes_spirv_val() {
    let m = manifest();
    let modules = m["modules"].as_array().unwrap();
    let names: Vec<&str> = modules.iter().map(|m| m["name"].as_str().unwrap()).collect();
    // The manifest is the catalogue, in its order, built.
    let catalogue: toml::Table =
        toml::from_str(&std::fs::read_to_string(root().join("glsl/kernels/catalogue.toml")).unwrap()).unwrap();
    let listed: Vec<&str> =
        catalogue["module"].as_array().unwrap().iter().map(|m| m["name"].as_str().unwrap()).collect();
    assert_eq!(names, listed);
    for module in modules {
        let file = module["file"].as_str().unwrap();
        let out = Command::new("spirv-val").args(["--target-env", "vulkan1.0", file]).current_dir(root()).output();
        let out = out.expect("spirv-val (Debian package spirv-tools)");
        assert!(out.status.success(), "{file}: {}", text(&out));
    }
}

#[test]
fn two_builds_are_byte_identical() {
    let (a, b) = (copy_glsl(), copy_glsl());
    for t in [&a, &b] {
        let out = xtask(&["shaders", "--root", t.path().to_str().unwrap()]);
        assert!(out.status.success(), "{}", text(&out));
    }
    let mut files: Vec<String> = vec![
        "glsl/inoise.glsl".into(),
        "glsl/kernels/paper_scene.glsl".into(),
        "crates/inoise-shaders/src/generated.rs".into(),
    ];
    for e in std::fs::read_dir(root().join("spirv")).unwrap() {
        files.push(format!("spirv/{}", e.unwrap().file_name().to_string_lossy()));
    }
    files.push("crates/inoise-shaders/wgsl/inoise_tables.wgsl".into());
    for f in &files {
        let (x, y) = (std::fs::read(a.path().join(f)).unwrap(), std::fs::read(b.path().join(f)).unwrap());
        assert!(x == y, "{f} differs between two builds");
        assert!(x == std::fs::read(root().join(f)).unwrap(), "{f} differs from the committed one");
    }
}

/// `inoise-shaders` reaches `glsl/` and `spirv/` (and the licence texts) through symbolic
/// links, so each file has one committed copy; cargo follows the links when it packs the
/// crate, so the package holds every file the crate embeds.
#[test]
fn the_crate_packs_the_one_copy_of_its_assets() {
    let krate = root().join("crates/inoise-shaders");
    for dir in ["glsl", "spirv"] {
        let link = std::fs::read_link(krate.join(dir)).unwrap_or_else(|e| panic!("crates/inoise-shaders/{dir}: {e}"));
        assert_eq!(link, Path::new("../..").join(dir), "crates/inoise-shaders/{dir} points elsewhere");
    }
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args(["package", "--list", "--allow-dirty", "-p", "inoise-shaders"])
        .current_dir(root())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out));
    let listed = String::from_utf8_lossy(&out.stdout);
    let mut want: Vec<String> =
        ["glsl/inoise.glsl", "glsl/inoise_shared.glsl", "spirv/manifest.json", "LICENSE-MIT", "LICENSE-APACHE"]
            .map(String::from)
            .to_vec();
    for e in std::fs::read_dir(root().join("spirv")).unwrap() {
        want.push(format!("spirv/{}", e.unwrap().file_name().to_string_lossy()));
    }
    assert!(want.len() > 20, "{want:?}");
    for f in &want {
        assert!(listed.lines().any(|l| l == f), "the package lacks {f}:\n{listed}");
    }
}

#[test]
fn broken_glsl_fails_with_file_and_line() {
    let t = copy_glsl();
    let path = t.path().join("glsl/kernels/noise.comp");
    let mut src = std::fs::read_to_string(&path).unwrap();
    let line = src.lines().count() + 1;
    src.push_str("this is not glsl;\n");
    std::fs::write(&path, src).unwrap();
    let out = xtask(&["shaders", "--root", t.path().to_str().unwrap()]);
    assert!(!out.status.success());
    let msg = text(&out);
    assert!(msg.contains(&format!("glsl/kernels/noise.comp:{line}")), "no file:line in:\n{msg}");
}

#[test]
fn manifest_bindings_match_naga_and_the_rust_data() {
    for module in manifest()["modules"].as_array().unwrap() {
        let name = module["name"].as_str().unwrap();
        let spv = std::fs::read(root().join(module["file"].as_str().unwrap())).unwrap();
        let ir = naga::front::spv::parse_u8_slice(&spv, &Default::default()).unwrap();
        let mut naga_bindings: Vec<(u32, u32, bool)> = ir
            .global_variables
            .iter()
            .filter_map(|(_, v)| match (v.space, &v.binding) {
                (naga::AddressSpace::Storage { access }, Some(b)) => {
                    Some((b.group, b.binding, !access.contains(naga::StorageAccess::STORE)))
                }
                _ => None,
            })
            .collect();
        naga_bindings.sort();
        let listed: Vec<(u32, u32, bool)> = module["bindings"]
            .as_array()
            .unwrap()
            .iter()
            .map(|b| {
                (
                    b["set"].as_u64().unwrap() as u32,
                    b["binding"].as_u64().unwrap() as u32,
                    b["readonly"].as_bool().unwrap(),
                )
            })
            .collect();
        assert_eq!(listed, naga_bindings, "{name}");
        // The point-kernel interface (docs/SPEC.md §12).
        // Image kernels (grids, the paper's figures) make their own points.
        let image = module["kind"].get("grid").is_some() || module["kind"].get("figure").is_some();
        assert_eq!(listed.contains(&(0, 0, true)), !image, "{name}: inputs");
        assert!(listed.contains(&(0, 1, false)), "{name}: outputs");
        let buffer = module["tables"] != "embedded";
        assert_eq!(listed.contains(&(0, 2, true)), buffer, "{name}: tables buffer");
        assert_eq!(module["push_constants"]["members"][0]["name"], "count", "{name}");
        // 64 invocations, except the shared-table kernels: 128 by default, local_size_x
        // specialization constant 100, raised by the harness (docs/SPEC.md §12).
        let shared = module["tables"] == "shared";
        let local = if shared { 128 } else { 64 };
        assert_eq!(module["local_size"], serde_json::json!([local, 1, 1]), "{name}");
        let id = if shared { serde_json::json!(100) } else { serde_json::Value::Null };
        assert_eq!(module["local_size_x_id"], id, "{name}");

        let rust = inoise_shaders::module(name).expect("module in inoise-shaders");
        let kind: inoise_shaders::Kind = serde_json::from_value(module["kind"].clone()).unwrap();
        assert_eq!(rust.kind, kind, "{name}: inoise-shaders and the manifest agree on the kind");
        let rust_bindings: Vec<(u32, u32, bool)> =
            rust.interface.bindings.iter().map(|b| (b.set, b.binding, b.readonly)).collect();
        assert_eq!(rust_bindings, listed, "{name}");
        assert_eq!(rust.sha256, module["sha256"].as_str().unwrap());
        let bytes: Vec<u8> = rust.spirv.iter().flat_map(|w| w.to_le_bytes()).collect();
        assert!(bytes == spv, "{name}: inoise-shaders words differ from the .spv");
    }
}

/// The include pasted in whole, as a loader without `#include` uses it.
fn spliced() -> String {
    std::fs::read_to_string(root().join("glsl/inoise.glsl")).unwrap() + "\n"
}

#[test]
fn include_compiles_in_every_profile_and_stage() {
    let es = "precision highp float;\nprecision highp int;\n";
    let mut failures = Vec::new();
    for defines in ["", "#define INOISE_EMBED_CONST\n", "#define INOISE_GRADIENT_EXPANDED\n"] {
        for stage in ["vert", "frag", "comp"] {
            // Vulkan GLSL 450 through #include and -I, as a user's build would.
            let vk = format!(
                "#version 450\n#extension GL_GOOGLE_include_directive : require\n{defines}#include \"inoise.glsl\"\n{}",
                body(stage)
            );
            let cases = [
                ("vulkan 450", vk, vec!["-V", "--target-env", "vulkan1.0", "-Iglsl"]),
                ("GLSL 330 core", format!("#version 330 core\n{defines}{}{}", spliced(), body(stage)), vec![]),
                ("GLSL ES 3.00", format!("#version 300 es\n{es}{defines}{}{}", spliced(), body(stage)), vec![]),
                ("GLSL ES 3.10", format!("#version 310 es\n{es}{defines}{}{}", spliced(), body(stage)), vec![]),
                ("GLSL 450 (GL)", format!("#version 450\n{defines}{}{}", spliced(), body(stage)), vec![]),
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

#[test]
fn tables_buffer_mode_compiles_with_chosen_binding() {
    let src = format!(
        "#version 450\n#extension GL_GOOGLE_include_directive : require\n#define INOISE_TABLES_BUFFER\n\
         #define INOISE_TABLES_SET 3\n#define INOISE_TABLES_BINDING 7\n#include \"inoise.glsl\"\n{}",
        body("frag")
    );
    let out = glslang("user.frag", &src, &["-V", "--target-env", "vulkan1.0", "-Iglsl", "-H"]);
    let t = text(&out);
    assert!(out.status.success(), "{t}");
    assert!(t.contains("DescriptorSet 3") && t.contains("Binding 7"), "{t}");
}

#[test]
fn user_names_do_not_clash() {
    let user = "float fade(float t) { return t; }\nfloat lerp(float t, float a, float b) { return a; }\n\
        float grad(int h, float x, float y, float z) { return x; }\nvec3 permute(vec3 x) { return x; }\n\
        vec3 mod289(vec3 x) { return x; }\nconst int P[4] = int[4](1, 2, 3, 4);\n\
        float noise(vec3 p) { return p.x; }\nint perm(int i) { return i; }\n";
    let vk = format!(
        "#version 450\n#extension GL_GOOGLE_include_directive : require\n{user}#include \"inoise.glsl\"\n{}",
        body("comp")
    );
    let out = glslang("user.comp", &vk, &["-V", "--target-env", "vulkan1.0", "-Iglsl"]);
    assert!(out.status.success(), "{}", text(&out));
    let gl = format!("#version 330 core\n{user}{}{}", spliced(), body("frag"));
    let out = glslang("user.frag", &gl, &[]);
    assert!(out.status.success(), "{}", text(&out));
}

#[test]
fn readme_example_compiles() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let section = readme.split("## Quick start: the GLSL include").nth(1).expect("README section");
    let block = section.split("```glsl\n").nth(1).unwrap().split("```").next().unwrap();
    let out = glslang("example.frag", block, &["-V", "--target-env", "vulkan1.0", "-Iglsl"]);
    assert!(out.status.success(), "{}", text(&out));
}

#[test]
fn export_translates_every_module() {
    let dir = tempfile::tempdir().unwrap();
    let out = xtask(&["export", "--to", dir.path().to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out));
    for module in manifest()["modules"].as_array().unwrap() {
        let name = module["name"].as_str().unwrap();
        for (sub, ext) in [("wgsl", "wgsl"), ("msl", "metal"), ("hlsl", "hlsl")] {
            let f = dir.path().join(format!("{sub}/{name}.{ext}"));
            assert!(std::fs::metadata(&f).map(|m| m.len() > 0).unwrap_or(false), "{}", f.display());
        }
    }
}

/// The words of a table macro `#define NAME uint[N](0x...u, ...)` or `#define NAME 0x...u`.
fn macro_words(tables: &str, name: &str) -> Vec<u32> {
    let prefix = format!("#define {name} ");
    let line = tables.lines().find_map(|l| l.strip_prefix(&prefix)).unwrap_or_else(|| panic!("{name}"));
    let inner = match line.find('(') {
        Some(i) => line[i + 1..].strip_suffix(')').unwrap(),
        None => line,
    };
    inner
        .split(',')
        .map(|t| u32::from_str_radix(t.trim().strip_prefix("0x").unwrap().strip_suffix('u').unwrap(), 16).unwrap())
        .collect()
}

#[test]
fn generated_tables_decode_to_the_rust_tables() {
    let include = std::fs::read_to_string(root().join("glsl/inoise.glsl")).unwrap();
    let begin = "// BEGIN generated tables (cargo xtask shaders)\n";
    let t = include.split(begin).nth(1).expect("the tables region").split("// END generated tables\n").next().unwrap();
    let (p, gp) = (macro_words(t, "INOISE_TABLE_P_WORDS"), macro_words(t, "INOISE_TABLE_EXPANDED_WORDS"));
    assert_eq!((p.len(), gp.len()), (128, 128));
    // The lookups exactly as inoise.glsl spells them (inoise_i_perm, inoise_i_gp, inoise_i_grad16).
    let byte = |w: &[u32], n: usize| ((w[n >> 2] >> ((n & 3) << 3)) & 255) as i32;
    for n in 0..512 {
        assert_eq!(byte(&p, n), inoise::tables::P[n] as i32, "P[{n}]");
        let code = byte(&gp, n);
        let g = [(code & 3) - 1, ((code >> 2) & 3) - 1, ((code >> 4) & 3) - 1];
        assert_eq!(g, inoise::tables::GP[n].map(i32::from), "GP[{n}]");
    }
    let words: Vec<u32> = p.iter().chain(&gp).copied().collect();
    assert_eq!(words, inoise::Perm::PERLIN.gpu_words().to_vec(), "SPEC §11 buffer layout");
    let axes = ["X", "Y", "Z"].map(|a| macro_words(t, &format!("INOISE_TABLE_GRAD16_{a}"))[0]);
    for h in 0..16 {
        let g = axes.map(|w| ((w >> (h << 1)) & 3) as i32 - 1);
        assert_eq!(g, inoise::tables::GRAD16[h].map(i32::from), "GRAD16[{h}]");
    }
    let bits = ["X", "Y", "Z"].map(|a| macro_words(t, &format!("INOISE_TABLE_CLASSIC_{a}")));
    assert_eq!(bits.each_ref().map(Vec::len), [256; 3]);
    for (i, g) in inoise::tables::CLASSIC_GRAD_F32.iter().enumerate() {
        for k in 0..3 {
            assert_eq!(bits[k][i], g[k].to_bits(), "G[{i}][{k}]");
        }
    }
}

#[test]
fn generated_scene_is_the_rust_constants() {
    use inoise::figures::{fig1, fig2};
    let t = std::fs::read_to_string(root().join("glsl/kernels/paper_scene.glsl")).unwrap();
    assert!(t.starts_with("// generated by `cargo xtask shaders`, do not edit."));
    // A `const float NAME = v;` or `const vec3 NAME = vec3(a, b, c);`, read as glslang reads a
    // literal: as a double, then rounded to float.
    let bits = |name: &str| -> Vec<u32> {
        let line = t.lines().find(|l| l.contains(&format!(" {name} = "))).unwrap_or_else(|| panic!("{name}"));
        let rhs = line.split(" = ").nth(1).unwrap().strip_suffix(';').unwrap();
        let inner = rhs.strip_prefix("vec3(").map_or(rhs, |r| r.strip_suffix(')').unwrap());
        inner.split(',').map(|v| (v.trim().parse::<f64>().unwrap() as f32).to_bits()).collect()
    };
    let cases: [(&str, &[f32]); 9] = [
        ("INOISE_FIG1_EXTENT", &[fig1::EXTENT]),
        ("INOISE_FIG1_FREQ", &[fig1::FREQ]),
        ("INOISE_FIG1_AMP", &[fig1::AMP]),
        ("INOISE_FIG1_AMP_CLASSIC", &[fig1::AMP_CLASSIC]),
        ("INOISE_FIG1_SHININESS", &[fig1::SHININESS]),
        ("INOISE_FIG1_LIGHT", &fig1::LIGHT),
        ("INOISE_FIG1_BACKGROUND", &[fig1::BACKGROUND]),
        ("INOISE_FIG2_CELLS_PER_PIXEL", &[fig2::CELLS_PER_PIXEL]),
        ("INOISE_FIG2_Z", &[fig2::Z]),
    ];
    for (name, want) in cases {
        assert_eq!(bits(name), want.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), "{name}");
    }
}

#[test]
fn every_float_operation_is_no_contraction() {
    for module in manifest()["modules"].as_array().unwrap() {
        // A peer is not Perlin's function and claims no bit-exactness (docs/SPEC.md §12).
        if module["name"].as_str().unwrap().starts_with("peer_") {
            continue;
        }
        let file = module["file"].as_str().unwrap();
        let out = Command::new("spirv-dis").args(["--raw-id", file]).current_dir(root()).output().unwrap();
        assert!(out.status.success(), "{}", text(&out));
        let dis = String::from_utf8(out.stdout).unwrap();
        let marked: std::collections::HashSet<&str> =
            dis.lines().filter_map(|l| l.trim().strip_prefix("OpDecorate ")?.strip_suffix(" NoContraction")).collect();
        for line in dis.lines() {
            let Some((id, op)) = line.trim().split_once(" = ") else {
                continue;
            };
            let arith = ["OpFMul ", "OpFAdd ", "OpFSub ", "OpVectorTimesScalar "];
            if arith.iter().any(|a| op.starts_with(a)) {
                assert!(marked.contains(id), "{file}: `{}` lacks NoContraction", line.trim());
            }
        }
    }
}

#[test]
fn missing_tool_names_its_debian_package() {
    let out = Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(["shaders", "--check"])
        .env("PATH", "/nonexistent")
        .current_dir(root())
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(text(&out).contains("glslang-tools"), "{}", text(&out));
}

/// On a glslang other than the one the manifest records, `--check` says so before its stale
/// list. The other glslang is the installed one behind a script that reports another version.
#[cfg(unix)]
#[test]
fn check_names_the_glslang_version_when_it_is_not_the_manifests() {
    use std::os::unix::fs::PermissionsExt;
    let recorded = manifest()["modules"][0]["glslang"].as_str().unwrap().to_string();
    let real =
        String::from_utf8(Command::new("sh").args(["-c", "command -v glslangValidator"]).output().unwrap().stdout)
            .unwrap();
    let bin = tempfile::tempdir().unwrap();
    let script = bin.path().join("glslangValidator");
    std::fs::write(
        &script,
        format!(
            "#!/bin/sh\nif [ \"$1\" = --version ]; then echo 'Glslang Version: 11:99.0.0'; exit 0; fi\nexec {} \"$@\"\n",
            real.trim()
        ),
    )
    .unwrap();
    std::fs::set_permissions(&script, std::fs::Permissions::from_mode(0o755)).unwrap();
    let path = format!("{}:{}", bin.path().display(), std::env::var("PATH").unwrap());
    let out = Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(["shaders", "--check"])
        .env("PATH", path)
        .current_dir(root())
        .output()
        .unwrap();
    assert!(!out.status.success());
    let want = format!(
        "spirv/ was built with glslang {recorded}; this machine has glslang 11:99.0.0: modules may differ for that \
         reason alone\nshader outputs are out of date"
    );
    assert!(text(&out).contains(&want), "{}", text(&out));
    assert!(text(&out).contains("spirv/manifest.json: stale"), "{}", text(&out));
}

/// Adding a module is one catalogue entry: a copy of the tree with one more entry (a
/// 128-invocation variant with a table buffer, which nothing ships) builds it, describes it
/// in the manifest, and `inoise check` runs and passes it, with no other edit.
#[test]
fn a_new_catalogue_entry_is_built_described_and_checked() {
    let t = copy_glsl();
    let catalogue = t.path().join("glsl/kernels/catalogue.toml");
    let mut entries = std::fs::read_to_string(&catalogue).unwrap();
    entries.push_str(
        "\n[[module]]\nname = \"added_by_a_test\"\nsource = \"noise.comp\"\n\
         defines = [\"INOISE_NO_CLASSIC\", \"INOISE_POINT_LOCAL_SIZE=128\"]\n\
         kind = { point = \"noise\" }\ntables = \"buffer\"\ncheck = \"exact\"\ntimed = true\n",
    );
    std::fs::write(&catalogue, entries).unwrap();
    let out = xtask(&["shaders", "--root", t.path().to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out));
    let path = t.path().join("spirv/manifest.json");
    let manifest: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let entry = manifest["modules"].as_array().unwrap().iter().find(|m| m["name"] == "added_by_a_test").unwrap();
    assert_eq!(entry["local_size"], serde_json::json!([128, 1, 1]));
    assert_eq!(entry["kind"], serde_json::json!({ "point": "noise" }));
    assert!(t.path().join("spirv/added_by_a_test.spv").is_file());

    // What `inoise check --manifest` does for the module, in this process (the command runs
    // each module in a child `inoise`, which this test has no path to).
    use inoise_cli::certify::{check_module, open_gpu_assisted};
    use inoise_cli::conformance::Corpora;
    let m = inoise_cli::modules::Source::Manifest(path.clone()).module("added_by_a_test").unwrap();
    let options = inoise_vk::ContextOptions { validation: true, ..Default::default() };
    let ctx = inoise_vk::Context::new(&options).expect("a Vulkan device: apt-get install mesa-vulkan-drivers");
    let av = open_gpu_assisted(ctx.options(), 1);
    let row = check_module(&ctx, &av, &m, &Corpora::new(1, 300), inoise_cli::kinds::Tolerance::Exact, &|_| {}).unwrap();
    assert!(row.passed(), "inoise check: {}", row.verdict());
    assert!(matches!(row.bounds, inoise_cli::report::Bounds::GuardsAndGpuAssisted { .. }), "{}", row.bounds);
}

/// A catalogue entry whose kind is not what its SPIR-V has is refused by the build.
#[test]
fn a_catalogue_entry_that_lies_about_its_kind_is_refused() {
    let t = copy_glsl();
    let catalogue = t.path().join("glsl/kernels/catalogue.toml");
    let entries = std::fs::read_to_string(&catalogue).unwrap();
    // The first value kernel claims to return value + gradient (four floats a point).
    let lie = entries.replacen("kind = { point = \"noise\" }", "kind = { point = \"noise_grad\" }", 1);
    assert_ne!(lie, entries);
    std::fs::write(&catalogue, lie).unwrap();
    let out = xtask(&["shaders", "--root", t.path().to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(text(&out).contains("binding 1 must be a runtime array of 16 bytes"), "{}", text(&out));
}

/// Every shipped module runs on every Vulkan device at its default size: at most 128
/// invocations a workgroup and 16 KiB of shared memory (the minimums Vulkan guarantees for
/// `maxComputeWorkGroupInvocations` and `maxComputeSharedMemorySize`). The shared memory is
/// summed here from naga's IR (the workgroup address space), not taken from the manifest;
/// the manifest must record the same number.
#[test]
fn every_module_fits_the_vulkan_minimum_limits() {
    use inoise_reflect::manifest::{PORTABLE_INVOCATIONS, PORTABLE_WORKGROUP_MEMORY};
    for module in manifest()["modules"].as_array().unwrap() {
        let name = module["name"].as_str().unwrap();
        let spv = std::fs::read(root().join(module["file"].as_str().unwrap())).unwrap();
        let naga = inoise_reflect::parse(&spv).unwrap();
        let [x, y, z] = naga.entry_points[0].workgroup_size;
        assert!(x * y * z <= PORTABLE_INVOCATIONS, "{name}: default local size {x} x {y} x {z}");
        let shared: u32 = naga
            .global_variables
            .iter()
            .filter(|(_, g)| g.space == naga::AddressSpace::WorkGroup)
            .map(|(_, g)| naga.types[g.ty].inner.size(naga.to_ctx()))
            .sum();
        assert!(shared <= PORTABLE_WORKGROUP_MEMORY, "{name}: {shared} bytes of shared memory");
        assert_eq!(module["workgroup_memory"], serde_json::json!(shared), "{name}: manifest");
        let specialized = module["local_size_x_id"].as_u64();
        assert_eq!(specialized.is_some(), module.get("workgroup").is_some(), "{name}: catalogue workgroup");
        if let Some(id) = specialized {
            // Recorded as a specialization constant whose default is the manifest's local size.
            let c = module["specialization_constants"].as_array().unwrap().iter().find(|c| c["id"] == id);
            let c = c.unwrap_or_else(|| panic!("{name}: local_size_x_id {id} is not a specialization constant"));
            assert_eq!(c["name"], "local_size_x", "{name}");
            assert_eq!(c["default"], serde_json::json!(x), "{name}");
            assert_eq!(module["workgroup"]["size_id"], serde_json::json!(id), "{name}");
        }
    }
}

/// The defines that `tables`, `kind` and `workgroup` imply are derived: a catalogue entry that
/// names one is refused before anything is built, and the Rust data lists them all.
#[test]
fn catalogue_defines_are_derived_from_the_typed_fields() {
    let expanded_shared = inoise_shaders::MODULES.iter().find(|m| m.name == "noise_expanded_shared").unwrap();
    let mut defines = expanded_shared.defines.to_vec();
    defines.sort_unstable();
    assert_eq!(
        defines,
        [
            "INOISE_GRADIENT_EXPANDED",
            "INOISE_NO_CLASSIC",
            "INOISE_POINT_LOCAL_SIZE=128",
            "INOISE_POINT_LOCAL_SIZE_ID=100",
            "INOISE_TABLES_BUFFER",
            "INOISE_TABLES_SHARED"
        ]
    );
    let tmp = copy_glsl();
    let cat = tmp.path().join("glsl/kernels/catalogue.toml");
    let original = std::fs::read_to_string(&cat).unwrap();
    let restated = original.replacen(
        "defines = [\"INOISE_NO_CLASSIC\"]\nkind = { point = \"noise\" }\ntables = \"buffer\"",
        "defines = [\"INOISE_NO_CLASSIC\", \"INOISE_TABLES_BUFFER\"]\nkind = { point = \"noise\" }\ntables = \"buffer\"",
        1,
    );
    assert_ne!(restated, original);
    std::fs::write(&cat, restated).unwrap();
    let out = xtask(&["shaders", "--root", tmp.path().to_str().unwrap()]);
    assert!(!out.status.success());
    let msg = text(&out);
    assert!(msg.contains("module `noise_hash_buffer`: `INOISE_TABLES_BUFFER` follows from `tables`"), "{msg}");
}

/// A module that needs more than every device runs is refused by the build.
#[test]
fn a_module_over_128_invocations_is_refused() {
    let tmp = copy_glsl();
    let cat = tmp.path().join("glsl/kernels/catalogue.toml");
    let original = std::fs::read_to_string(&cat).unwrap();
    let big = original.replacen("\"INOISE_POINT_LOCAL_SIZE=128\"", "\"INOISE_POINT_LOCAL_SIZE=512\"", 1);
    assert_ne!(big, original);
    std::fs::write(&cat, big).unwrap();
    let out = xtask(&["shaders", "--root", tmp.path().to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(text(&out).contains("512 invocations a workgroup"), "{}", text(&out));
}

/// The generated WGSL tables are held by `--check`: an edited table is stale.
#[test]
fn check_names_stale_wgsl_tables() {
    let t = copy_glsl();
    let dir = t.path().to_str().unwrap();
    let out = xtask(&["shaders", "--root", dir]);
    assert!(out.status.success(), "{}", text(&out));
    let tables = t.path().join("crates/inoise-shaders/wgsl/inoise_tables.wgsl");
    let edited = std::fs::read_to_string(&tables).unwrap().replacen("0x", "0x1", 1);
    std::fs::write(&tables, edited).unwrap();
    let out = xtask(&["shaders", "--check", "--root", dir]);
    assert!(!out.status.success());
    let msg = text(&out);
    assert!(msg.contains("crates/inoise-shaders/wgsl/inoise_tables.wgsl: stale"), "{msg}");
}
