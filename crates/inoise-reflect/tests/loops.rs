//! The loop-termination audit on the shipped modules and on small shaders compiled here, each
//! as glslang writes it (counters in memory) and after `spirv-opt -O` (counters as OpPhi); and
//! the shipped gradient function's control flow, which decides how fast SwiftShader compiles
//! the loops that call it.

use inoise_reflect::loops::{LoopAudit, loop_audit};
use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

#[test]
fn every_shipped_module_has_only_proven_loops() {
    let mut loops = BTreeMap::new();
    for m in inoise_shaders::MODULES {
        let a = loop_audit(m.spirv).unwrap_or_else(|e| panic!("{}: {e}", m.name));
        assert!(a.unproven.is_empty(), "{}: {} loops, unproven: {:?}", m.name, a.loops, a.unproven);
        loops.insert(m.name, a.loops);
    }
    // The shared-table kernels copy their tables in a loop strided by the workgroup size; the
    // fractal and tiling kernels loop over octaves.
    let expected = [
        ("noise_hash_shared", 1),
        ("noise_expanded_shared", 1),
        ("noise_grid", 1),
        ("noise_expanded_grid", 1),
        ("fbm_grid", 1),
        ("fractal2_grid", 1),
        ("tiled2", 1),
        ("tiled3", 1),
    ];
    for (name, n) in expected {
        assert_eq!(loops.get(name), Some(&n), "{name}; loops per module: {loops:?}");
    }
    assert_eq!(loops.values().sum::<usize>(), 8, "only those have loops: {loops:?}");
}

/// `inoise_i_grad` (glsl/inoise.glsl) is one block in every shipped module that has it: its
/// choices are selects, not branches (with a branch in each corner, SwiftShader compiled a loop
/// of noise3 100x slower; docs/BENCHMARKS.md).
#[test]
fn the_shipped_gradient_has_no_branches() {
    use rspirv::dr::Operand;
    let mut seen = Vec::new();
    for m in inoise_shaders::MODULES {
        let module = rspirv::dr::load_words(m.spirv).unwrap_or_else(|e| panic!("{}: {e}", m.name));
        let grad = module.debug_names.iter().find_map(|n| match n.operands.as_slice() {
            [Operand::IdRef(id), Operand::LiteralString(name)] if name.starts_with("inoise_i_grad(") => Some(*id),
            _ => None,
        });
        let Some(grad) = grad else { continue };
        let f = module
            .functions
            .iter()
            .find(|f| f.def.as_ref().and_then(|d| d.result_id) == Some(grad))
            .unwrap_or_else(|| panic!("{}: inoise_i_grad is named but not defined", m.name));
        assert_eq!(f.blocks.len(), 1, "{}: inoise_i_grad has {} blocks (branches)", m.name, f.blocks.len());
        seen.push(m.name);
    }
    // The point, cell, grid and fractal kernels of Improved Noise and its gradient call it.
    assert!(seen.len() >= 10 && seen.contains(&"fbm_grid") && seen.contains(&"tiled3"), "{seen:?}");
}

/// Runs a tool the test shaders need; fails clearly when it is missing or refuses.
fn run(cmd: &mut Command) {
    let tool = cmd.get_program().to_string_lossy().into_owned();
    let out = cmd.output().unwrap_or_else(|e| panic!("{tool} (needed on PATH to build the test shaders): {e}"));
    let log = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "{tool} failed:\n{log}");
}

fn words(path: &Path) -> Vec<u32> {
    let bytes = std::fs::read(path).expect("the compiled module");
    bytes.chunks_exact(4).map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]])).collect()
}

/// Audits `body` (which defines `float run(uint id)`) as glslang writes it and after
/// `spirv-opt -O`.
fn audit(body: &str) -> (LoopAudit, LoopAudit) {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let src = format!(
        "#version 450\n\
         layout(local_size_x_id = 0) in;\n\
         layout(std430, binding = 0) buffer Data {{ float o[]; }};\n\
         layout(push_constant) uniform Pc {{ int n; float f; }} pc;\n\
         {body}\n\
         void main() {{ o[gl_GlobalInvocationID.x] = run(gl_GlobalInvocationID.x); }}\n"
    );
    let (comp, spv, opt) = (dir.path().join("t.comp"), dir.path().join("t.spv"), dir.path().join("t.opt.spv"));
    std::fs::write(&comp, src).expect("the shader source");
    run(Command::new("glslangValidator").args(["-V", "--target-env", "vulkan1.0", "-o"]).arg(&spv).arg(&comp));
    run(Command::new("spirv-opt").arg("-O").arg(&spv).arg("-o").arg(&opt));
    let audit = |p: &Path| loop_audit(&words(p)).expect("the audit reads the module");
    let (plain, optimised) = (audit(&spv), audit(&opt));
    // The optimised module is the SSA form: its counters are OpPhi.
    let module = rspirv::dr::load_words(words(&opt)).expect("rspirv reads the optimised module");
    let phis = module.functions.iter().flat_map(|f| &f.blocks).flat_map(|b| &b.instructions);
    let phis = phis.filter(|i| i.class.opcode == rspirv::spirv::Op::Phi).count();
    assert!(optimised.loops == 0 || phis > 0, "spirv-opt -O left no OpPhi:\n{body}");
    (plain, optimised)
}

/// Both forms have `loops` loops, all proven.
fn proven(body: &str, loops: usize) {
    let (plain, optimised) = audit(body);
    assert_eq!((plain.loops, plain.unproven), (loops, vec![]), "glslang:\n{body}");
    assert_eq!((optimised.loops, optimised.unproven), (loops, vec![]), "spirv-opt -O:\n{body}");
}

/// glslang's module has one loop, unproven, and its reason says `why`.
fn unproven(body: &str, why: &str) {
    let (a, _) = audit(body);
    assert_eq!(a.loops, 1, "{body}");
    assert_eq!(a.unproven.len(), 1, "{body}");
    assert!(a.unproven[0].why.contains(why), "{body}\n{}", a.unproven[0]);
}

#[test]
fn counted_loops_are_proven() {
    proven("float run(uint id) { float s = 0.0; for (int i = 0; i < 4; i++) s += o[i]; return s; }", 1);
    proven("float run(uint id) { float s = 0.0; for (int i = 0; i < pc.n; ++i) s += o[i]; return s; }", 1);
    proven(
        "float sum(int n) { float s = 0.0; for (int i = 0; i < n; ++i) s += o[i]; return s; }\n\
         float run(uint id) { return sum(pc.n); }",
        1,
    );
    proven(
        "shared float t[512];\n\
         float run(uint id) {\n\
           for (uint k = gl_LocalInvocationIndex; k < 512u; k += gl_WorkGroupSize.x) t[k] = o[k];\n\
           barrier(); return t[id & 511u]; }",
        1,
    );
    proven("float run(uint id) { float s = 0.0; for (int i = 0; i < 9; i += 2) s += o[i]; return s; }", 1);
    proven(
        "float run(uint id) { float s = 0.0;\n\
           for (int i = 0; i < 4; i++) for (int j = 0; j < pc.n; j++) s += o[i * 4 + j]; return s; }",
        2,
    );
    // Downwards, `!=`, and a do-while testing its counter after the step.
    proven("float run(uint id) { float s = 0.0; for (int i = pc.n; i > 0; i--) s += o[i]; return s; }", 1);
    proven("float run(uint id) { float s = 0.0; for (uint i = 0u; i != id; i++) s += o[i]; return s; }", 1);
    proven("float run(uint id) { float s = 0.0; int j = 0; do { s += o[j]; j++; } while (j < pc.n); return s; }", 1);
    proven("float run(uint id) { float s = 0.0; int i = 0; while (++i < pc.n) s += o[i]; return s; }", 1);
    // Other exits besides the counter's, and a bound read from a readonly buffer.
    proven(
        "float run(uint id) { float s = 0.0;\n\
           for (int i = 0; ; i++) { if (i >= pc.n) return s; if (o[i] < 0.0) break; s += o[i]; } return -s; }",
        1,
    );
    proven(
        "layout(std430, binding = 1) readonly buffer R { int len; } r;\n\
         float run(uint id) { float s = 0.0; for (int i = 0; i < r.len; i++) s += o[i]; return s; }",
        1,
    );
}

#[test]
fn loops_that_may_not_end_are_reported() {
    unproven(
        "float run(uint id) { float s = 0.0; for (int i = 0; i < pc.n; i += 2) s += o[i]; return s; }",
        "may wrap",
    );
    unproven("float run(uint id) { while (true) {} return 0.0; }", "it has no exit");
    unproven("float run(uint id) { vec3 x = vec3(o[id]); while (x.x == x.x) {} return x.y; }", "not a counter");
    unproven(
        "float run(uint id) { float v = o[id]; for (;;) { if (v > 1.0) break; v *= 2.0; } return v; }",
        "not a counter",
    );
    unproven(
        "float run(uint id) { float s = 0.0; for (float t = 0.0; t < 4.0; t += 1.0) s += t; return s; }",
        "not a counter",
    );
    // `<=` a bound that may be the largest int; a step not taken on every iteration; a bound
    // in a writable buffer, and one the body changes.
    unproven("float run(uint id) { float s = 0.0; for (int i = 0; i <= pc.n; i++) s += o[i]; return s; }", "may wrap");
    unproven(
        "float run(uint id) { float s = 0.0; for (int i = 0; i < 4;) { if (o[i] > 0.0) i++; s += 1.0; } return s; }",
        "not a counter",
    );
    unproven(
        "layout(std430, binding = 1) buffer R { int len; } r;\n\
         float run(uint id) { float s = 0.0; for (int i = 0; i < r.len; i++) s += o[i]; return s; }",
        "bound may change",
    );
    unproven(
        "float run(uint id) { int n = pc.n; for (int i = 0; i < n; i++) n += int(o[i]); return float(n); }",
        "bound may change",
    );
}
