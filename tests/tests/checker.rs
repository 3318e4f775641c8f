//! The checker itself: it must fail a wrong kernel, and it must refuse a malformed or
//! mismatched module before the driver sees it.

use inoise_cli::modules::LoadedModule;
use inoise_conformance::check;
use inoise_shaders::{GridFn, Kind, PointFn, Tables};
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("tests/ is in the workspace").to_path_buf()
}

/// The first shipped module of `kind` with `tables`.
fn shipped(kind: Kind, tables: Tables) -> &'static inoise_shaders::Module {
    inoise_shaders::MODULES.iter().copied().find(|m| m.kind == kind && m.tables == tables).expect("shipped")
}

/// Builds `glsl/kernels/noise.comp` as the embedded-table `noise` module is built, from a
/// copy of `glsl/` in which `edit` has changed the include.
fn build_noise_kernel(dir: &Path, edit: impl Fn(String) -> String) -> PathBuf {
    let glsl = dir.join("glsl");
    std::fs::create_dir_all(glsl.join("kernels")).unwrap();
    for f in ["inoise.glsl", "kernels/noise.comp", "kernels/point.glsl"] {
        let text = std::fs::read_to_string(root().join("glsl").join(f)).unwrap();
        let text = if f == "inoise.glsl" { edit(text) } else { text };
        std::fs::write(glsl.join(f), text).unwrap();
    }
    let out = dir.join("kernel.spv");
    let m = shipped(Kind::Point(PointFn::Noise), Tables::Embedded);
    let mut cmd = Command::new("glslangValidator");
    cmd.args(["-V", "--target-env", "vulkan1.0"]).arg(format!("-I{}", glsl.display()));
    for d in m.defines {
        cmd.arg(format!("-D{d}"));
    }
    let status = cmd
        .arg("-o")
        .arg(&out)
        .arg(glsl.join("kernels/noise.comp"))
        .status()
        .expect("glslangValidator (glslang-tools)");
    assert!(status.success());
    out
}

#[test]
fn a_kernel_with_the_cubic_fade_is_not_conformant() {
    let dir = tempfile::tempdir().unwrap();
    let quintic = "t * t * t * (t * (t * 6.0 - 15.0) + 10.0)";
    let spv = build_noise_kernel(dir.path(), |s| {
        assert!(s.contains(quintic), "the include's fade changed: update this test");
        s.replacen(quintic, "t * t * (3.0 - 2.0 * t)", 1)
    });
    let row = check(&LoadedModule::user_file(&spv).expect("a valid point kernel"));
    assert_eq!(row.validation_messages, 0);
    assert!(!row.passed(), "a cubic fade must fail the check");
    // Only lattice-plane points (fade 0 or 1 either way) can agree.
    assert!(row.tally.exact * 2 < row.tally.values, "{} of {} exact", row.tally.exact, row.tally.values);
    assert!(row.tally.max_ulp > 1000 && row.tally.max_err_f64 > 0.01, "{:?}", row.tally);
    assert_eq!(row.tally.mismatches.len(), inoise_cli::conformance::Tally::KEEP);
}

#[test]
fn an_unmodified_copy_built_by_hand_is_conformant() {
    let dir = tempfile::tempdir().unwrap();
    let spv = build_noise_kernel(dir.path(), |s| s);
    let row = check(&LoadedModule::user_file(&spv).expect("a valid point kernel"));
    assert!(row.passed(), "{:?}", row.tally);
}

#[test]
fn malformed_and_mismatched_modules_are_refused_before_the_driver() {
    let dir = tempfile::tempdir().unwrap();
    let spv = |m: &inoise_shaders::Module| m.spirv.iter().flat_map(|w| w.to_le_bytes()).collect::<Vec<u8>>();
    let good = spv(shipped(Kind::Point(PointFn::Noise), Tables::Embedded));
    let case = |name: &str, bytes: &[u8], expect: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, bytes).unwrap();
        let err = format!("{:#}", LoadedModule::user_file(&p).expect_err(name));
        assert!(err.contains(expect), "{name}: {err}");
    };
    case("empty.spv", &[], "not a whole number of SPIR-V words");
    case("odd.spv", &good[..good.len() - 3], "not a whole number of SPIR-V words");
    case("text.spv", b"#version 450\nvoid main() {}\n", "not a SPIR-V module");
    case("truncated.spv", &good[..(good.len() / 8) * 4], "spirv-val rejects the module");
    let mut flipped = good.clone();
    flipped[40..48].copy_from_slice(&[0xff; 8]);
    case("corrupt.spv", &flipped, "rejects");
    let grid = spv(shipped(Kind::Grid(GridFn::Fractal), Tables::Embedded));
    case("grid.spv", &grid, "not the point-kernel interface");
    // The periodic kernel is read by its push constants' offsets and types (an `ivec4` at 16):
    // a user's file of it is that kernel, not refused.
    let periodic = spv(shipped(Kind::Point(PointFn::NoisePeriodic), Tables::Embedded));
    let p = dir.path().join("periodic.spv");
    std::fs::write(&p, &periodic).unwrap();
    assert_eq!(LoadedModule::user_file(&p).expect("the periodic kernel").kind, Kind::Point(PointFn::NoisePeriodic));
    let missing = format!("{:#}", LoadedModule::user_file(&dir.path().join("missing.spv")).unwrap_err());
    assert!(missing.contains("cannot open it"), "{missing}");
}

/// A contracted module: the embedded-table noise kernel with every `NoContraction`
/// removed and then `spirv-opt -O` (which fuses what it may into `Fma`). Lavapipe never
/// fuses, so every value still matches; the audit must refuse to certify it, naming
/// NoContraction.
#[test]
fn a_module_without_no_contraction_is_not_certified() {
    use rspirv::binary::Assemble;
    use rspirv::dr::Operand;
    use rspirv::spirv::{Decoration, Op};
    let dir = tempfile::tempdir().unwrap();
    let m = shipped(Kind::Point(PointFn::Noise), Tables::Embedded);
    let mut module = rspirv::dr::load_words(m.spirv).unwrap();
    let before = module.annotations.len();
    module.annotations.retain(|i| {
        !(i.class.opcode == Op::Decorate
            && matches!(i.operands.get(1), Some(Operand::Decoration(Decoration::NoContraction))))
    });
    assert!(module.annotations.len() < before, "the shipped module has NoContraction decorations");
    let stripped = dir.path().join("stripped.spv");
    let bytes: Vec<u8> = module.assemble().iter().flat_map(|w| w.to_le_bytes()).collect();
    std::fs::write(&stripped, bytes).unwrap();
    let optimised = dir.path().join("optimised.spv");
    let status = Command::new("spirv-opt")
        .args(["-O", "--target-env=vulkan1.0"])
        .arg(&stripped)
        .arg("-o")
        .arg(&optimised)
        .status()
        .expect("spirv-opt (spirv-tools)");
    assert!(status.success());
    let words: Vec<u32> =
        std::fs::read(&optimised).unwrap().chunks_exact(4).map(|w| u32::from_le_bytes(w.try_into().unwrap())).collect();
    let audit = inoise_reflect::audit::contraction_audit(&words).unwrap();
    assert!(audit.fma > 0 && audit.lacking() > 0, "{audit:?}");
    let row = check(&LoadedModule::user_file(&optimised).expect("a valid point kernel"));
    assert!(row.tally.passed(), "lavapipe does not fuse: {:?}", row.tally);
    let verdict = row.verdict();
    assert!(verdict.failed(), "{verdict}");
    assert!(verdict.to_string().contains("lack NoContraction"), "{verdict}");
}

/// A read far past the input, checked with validation off (so no GPU-assisted run finds it
/// first and keeps the module from running): the checker's context enables
/// `robustBufferAccess`, so the read is defined and cannot crash the driver or change a value
/// (without it the read was undefined behaviour: on SwiftShader it crashed the process by
/// SIGSEGV, or read what made a value differ). The values are right, and the row says that
/// bounds were checked by guard regions only.
#[test]
fn a_far_read_with_validation_off_does_not_crash_the_device() {
    use inoise_cli::isolate::{Job, Selector};
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("read_far.comp");
    std::fs::write(
        &src,
        "#version 450\n\
         #extension GL_GOOGLE_include_directive : require\n\
         layout(local_size_x = 64, local_size_y = 1, local_size_z = 1) in;\n\
         #include \"inoise.glsl\"\n\
         layout(std430, set = 0, binding = 0) readonly buffer inoise_Inputs { vec4 inoise_in[]; };\n\
         layout(std430, set = 0, binding = 1) buffer inoise_Outputs { float inoise_out[]; };\n\
         layout(push_constant) uniform inoise_Push { uint count; } inoise_push;\n\
         void main() {\n\
             uint i = gl_GlobalInvocationID.y * (gl_NumWorkGroups.x * gl_WorkGroupSize.x) + gl_GlobalInvocationID.x;\n\
             if (i >= inoise_push.count) { return; }\n\
             inoise_out[i] = inoise_noise3(inoise_in[i].xyz);\n\
             if (inoise_in[inoise_push.count + (1u << 22) + i].w == 12345.0) { inoise_out[i] = 1.0; }\n\
         }\n",
    )
    .unwrap();
    let spv = dir.path().join("read_far.spv");
    let status = Command::new("glslangValidator")
        .args(["-V", "--target-env", "vulkan1.0"])
        .arg(format!("-I{}", root().join("glsl").display()))
        .arg("-o")
        .arg(&spv)
        .arg(&src)
        .status()
        .expect("glslangValidator (glslang-tools)");
    assert!(status.success());
    let m = LoadedModule::user_file(&spv).unwrap();
    // The options a checking child opens its context with.
    let job = Job {
        words: m.words.len(),
        module: Some(m.clone()),
        seed: 7,
        points: 20_000,
        tolerance: inoise_cli::kinds::Tolerance::Exact,
        device: Selector::from(&inoise_conformance::device()),
        validation: false,
        fence_timeout: std::time::Duration::from_secs(60),
        compile_timeout: std::time::Duration::from_secs(300),
        memory_limit: 4 << 30,
    };
    assert!(job.options().robust_buffer_access);
    let ctx = inoise_vk::Context::new(&job.options()).expect("the device");
    // 20,000 points a corpus: where, on SwiftShader without robust access, the read lands in
    // memory that holds the value the kernel looks for (a value then differs) or is unmapped.
    let corpora = inoise_cli::conformance::Corpora::new(7, 20_000);
    let av: inoise_cli::certify::GpuAssisted = Err("--no-validation".into());
    let row = inoise_cli::certify::check_module(&ctx, &av, &m, &corpora, inoise_cli::kinds::Tolerance::Exact, &|_| {})
        .unwrap();
    assert!(row.tally.passed() && row.tally.values == 160_006, "{:?}", row.tally);
    assert!(
        row.verdict().to_string().starts_with("pass (bounds checked by guard regions only, --no-validation"),
        "{}",
        row.verdict()
    );
}
