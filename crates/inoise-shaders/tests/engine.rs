//! What an engine relies on: the generated push-constant structs are laid out as the modules'
//! reflected blocks (the compiler's `size_of`/`offset_of!` against the SPIR-V's offsets), their
//! bytes put each member where the shader reads it, and the build-script helper writes an
//! include that glslang compiles against.

use inoise_shaders::{CountPush, FigurePush, GridPush, MODULES, Module, PeriodicPush, ValueType};

#[test]
fn every_push_struct_has_the_reflected_size_and_offsets() {
    let mut seen = 0;
    for m in MODULES {
        let Some(p) = &m.interface.push_constants else { continue };
        let rust = m.push_struct.unwrap_or_else(|| panic!("{}: no push struct", m.name));
        seen += 1;
        assert_eq!(rust.size, p.size as usize, "{}: size of {}", m.name, rust.name);
        let members: Vec<(&str, usize)> = p.members.iter().map(|x| (&*x.name, x.offset as usize)).collect();
        assert_eq!(rust.fields, &members[..], "{}: fields of {}", m.name, rust.name);
    }
    assert_eq!(seen, MODULES.len(), "every shipped module has push constants");
}

#[test]
fn each_kind_names_its_push_struct() {
    let name = |m: &Module| m.push_struct.unwrap().name;
    assert_eq!(name(&inoise_shaders::NOISE_HASH), "CountPush");
    assert_eq!(name(&inoise_shaders::NOISE_CELL_GRAD), "CountPush");
    assert_eq!(name(&inoise_shaders::NOISE_PERIODIC), "PeriodicPush");
    assert_eq!(name(&inoise_shaders::FBM_GRID), "GridPush");
    assert_eq!(name(&inoise_shaders::PAPER_FIG2), "FigurePush");
    // docs/SPEC.md §12 gives these sizes.
    assert_eq!(
        [CountPush::LAYOUT.size, PeriodicPush::LAYOUT.size, GridPush::LAYOUT.size, FigurePush::LAYOUT.size],
        [4, 32, 32, 16]
    );
}

/// The little-endian bytes of member `name` of `m`'s block, cut from `bytes` at its reflected
/// offset.
fn member<'a>(m: &Module, bytes: &'a [u8], name: &str) -> &'a [u8] {
    let x = m.interface.push_constants.as_ref().unwrap().members.iter().find(|x| x.name == name).unwrap();
    &bytes[x.offset as usize..(x.offset + x.size) as usize]
}

fn le(words: &[u32]) -> Vec<u8> {
    words.iter().flat_map(|w| w.to_le_bytes()).collect()
}

#[test]
fn push_struct_bytes_put_each_member_at_its_reflected_offset() {
    let grid = GridPush { count: 12, width: 4, height: 3, z: 0.5, origin: [-1.0, 2.0], scale: [0.25, 8.0] };
    let bytes = bytemuck::bytes_of(&grid);
    let m = &inoise_shaders::NOISE_GRID;
    assert_eq!(bytes.len(), 32);
    assert_eq!(member(m, bytes, "count"), le(&[12]));
    assert_eq!(member(m, bytes, "width"), le(&[4]));
    assert_eq!(member(m, bytes, "height"), le(&[3]));
    assert_eq!(member(m, bytes, "z"), le(&[0x3f00_0000]));
    assert_eq!(member(m, bytes, "origin"), le(&[0xbf80_0000, 0x4000_0000]));
    assert_eq!(member(m, bytes, "scale"), le(&[0x3e80_0000, 0x4100_0000]));

    let periodic = PeriodicPush { count: 7, period: [2, 256, -1, 0], ..Default::default() };
    let bytes = bytemuck::bytes_of(&periodic);
    let m = &inoise_shaders::NOISE_PERIODIC;
    assert_eq!(member(m, bytes, "count"), le(&[7]));
    assert_eq!(member(m, bytes, "period"), le(&[2, 256, u32::MAX, 0]));
    let period = m.interface.push_constants.as_ref().unwrap().members.iter().find(|x| x.name == "period").unwrap();
    assert_eq!(period.ty, ValueType::Vector(4, inoise_shaders::Scalar::I32));

    let figure = FigurePush { count: 9, size: 3, inv_size: 1.0 / 3.0, basis: 1 };
    let m = &inoise_shaders::PAPER_FIG1;
    let bytes = bytemuck::bytes_of(&figure);
    assert_eq!(member(m, bytes, "inv_size"), (1.0f32 / 3.0).to_le_bytes());
    assert_eq!(member(m, bytes, "basis"), le(&[1]));
    assert_eq!(bytemuck::bytes_of(&CountPush { count: 0x0102_0304 }), [4, 3, 2, 1]);
}

#[test]
fn write_includes_gives_an_include_path_glslang_compiles_against() {
    let out = tempfile::tempdir().unwrap();
    let dir = inoise_shaders::build::write_includes(out.path()).unwrap();
    assert_eq!(dir, out.path().join("inoise-glsl"));
    for (name, text) in inoise_shaders::INCLUDE_FILES {
        assert_eq!(std::fs::read_to_string(dir.join(name)).unwrap(), *text, "{name}");
    }
    // A second call leaves identical files untouched.
    let before = std::fs::metadata(dir.join("inoise.glsl")).unwrap().modified().unwrap();
    std::fs::write(dir.join("inoise_shared.glsl"), "stale").unwrap();
    assert_eq!(inoise_shaders::build::write_includes(out.path()).unwrap(), dir);
    assert_eq!(std::fs::metadata(dir.join("inoise.glsl")).unwrap().modified().unwrap(), before);
    assert_eq!(std::fs::read_to_string(dir.join("inoise_shared.glsl")).unwrap(), inoise_shaders::INOISE_SHARED_GLSL);

    // A user kernel compiled with that -I path and nothing from this repository.
    let src = out.path().join("user.comp");
    std::fs::write(
        &src,
        "#version 450\n#extension GL_GOOGLE_include_directive : require\n#include \"inoise.glsl\"\n\
         layout(local_size_x = 64) in;\nlayout(std430, binding = 0) buffer Out { float o[]; };\n\
         void main() { o[gl_GlobalInvocationID.x] = inoise_noise3(vec3(gl_GlobalInvocationID) * 0.1); }\n",
    )
    .unwrap();
    let spv = out.path().join("user.spv");
    let run = std::process::Command::new("glslangValidator")
        .args(["-V", "--target-env", "vulkan1.0"])
        .arg(format!("-I{}", dir.display()))
        .arg("-o")
        .arg(&spv)
        .arg(&src)
        .current_dir(out.path())
        .output()
        .expect("glslangValidator (Debian package glslang-tools)");
    assert!(run.status.success(), "{}{}", String::from_utf8_lossy(&run.stdout), String::from_utf8_lossy(&run.stderr));
    assert_eq!(std::fs::read(&spv).unwrap()[..4], 0x0723_0203u32.to_le_bytes());
}
