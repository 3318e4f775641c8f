//! Shared helpers: compile the test shader once per process, open contexts
//! with validation, and check that no validation message was produced.

#![allow(dead_code)]

use std::path::PathBuf;
use std::process::Command;
use std::sync::OnceLock;

use inoise_vk::{
    BindingDesc, Buffer, Context, ContextOptions, ElementwiseJob, KernelLayout, Pipeline, RunStats, SpecDesc,
};

/// `out[i] = in[i] * SCALE + float(pc.offset)` over the first `pc.count` elements.
const SHADER: &str = r#"#version 450
layout(local_size_x = 64) in;
layout(constant_id = 0) const float SCALE = 1.0;
layout(set = 0, binding = 0) readonly buffer In { float v[]; } inp;
layout(set = 0, binding = 1) writeonly buffer Out { float v[]; } outp;
layout(push_constant) uniform Pc { uint count; uint offset; } pc;
void main() {
    uint i = gl_GlobalInvocationID.y * (gl_NumWorkGroups.x * gl_WorkGroupSize.x)
           + gl_GlobalInvocationID.x;
    if (i >= pc.count) return;
    outp.v[i] = inp.v[i] * SCALE + float(pc.offset);
}
"#;

/// [`SHADER`]'s interface around a loop that never ends: it would stop only
/// when an input holds a NaN pattern no test writes, read afresh each time
/// (`volatile`), so no compiler can drop it. lavapipe's JIT caps a shader at
/// 65535 loop iterations (gallivm's loop limiter, observed on Mesa 22.3.6),
/// so the body is 4096 dependent multiply-adds: 2.7e8 of them per
/// invocation, seconds per 8-wide SIMD group, so hours for a few thousand
/// elements: a run that never ends as far as any test can tell.
pub const ENDLESS_SHADER: &str = r#"#version 450
layout(local_size_x = 64) in;
layout(constant_id = 0) const float SCALE = 1.0;
layout(set = 0, binding = 0) volatile readonly buffer In { float v[]; } inp;
layout(set = 0, binding = 1) buffer Out { float v[]; } outp;
layout(push_constant) uniform Pc { uint count; uint offset; } pc;
#define S acc = acc * 0.9999999 + SCALE;
#define S8 S S S S S S S S
#define S64 S8 S8 S8 S8 S8 S8 S8 S8
#define S512 S64 S64 S64 S64 S64 S64 S64 S64
void main() {
    uint i = gl_GlobalInvocationID.y * (gl_NumWorkGroups.x * gl_WorkGroupSize.x)
           + gl_GlobalInvocationID.x;
    if (i >= pc.count) return;
    float acc = 0.0;
    while (floatBitsToUint(inp.v[i]) != 0x7fc0deadu) {
        S512 S512 S512 S512 S512 S512 S512 S512
    }
    outp.v[i] = acc;
}
"#;

/// SPIR-V words of [`ENDLESS_SHADER`]; its layout is [`layout`].
pub fn endless_spirv() -> &'static [u32] {
    static WORDS: OnceLock<Vec<u32>> = OnceLock::new();
    WORDS.get_or_init(|| compile("endless", ENDLESS_SHADER))
}

/// `out[i] = in[i] + table[i % 4]`: exercises a constant buffer bound last.
const TABLE_SHADER: &str = r#"#version 450
layout(local_size_x = 32) in;
layout(set = 0, binding = 0) readonly buffer In { float v[]; } inp;
layout(set = 0, binding = 1) writeonly buffer Out { float v[]; } outp;
layout(set = 0, binding = 2) readonly buffer Table { float v[4]; } table;
layout(push_constant) uniform Pc { uint count; } pc;
void main() {
    uint i = gl_GlobalInvocationID.y * (gl_NumWorkGroups.x * gl_WorkGroupSize.x)
           + gl_GlobalInvocationID.x;
    if (i >= pc.count) return;
    outp.v[i] = inp.v[i] + table.v[i % 4];
}
"#;

/// `out[i] = in[i] + float(gl_WorkGroupSize.x)`, local_size_x specialization constant 1
/// (default 32), through a shared array of 64 floats.
const SIZED_SHADER: &str = r#"#version 450
layout(local_size_x_id = 1, local_size_x = 32) in;
layout(set = 0, binding = 0) readonly buffer In { float v[]; } inp;
layout(set = 0, binding = 1) writeonly buffer Out { float v[]; } outp;
layout(push_constant) uniform Pc { uint count; } pc;
shared float size_seen[64];
void main() {
    if (gl_LocalInvocationIndex == 0u) size_seen[0] = float(gl_WorkGroupSize.x);
    barrier();
    uint i = gl_GlobalInvocationID.y * (gl_NumWorkGroups.x * gl_WorkGroupSize.x)
           + gl_GlobalInvocationID.x;
    if (i >= pc.count) return;
    outp.v[i] = inp.v[i] + size_seen[0];
}
"#;

/// SPIR-V words of [`SIZED_SHADER`] and its layout (local_size_x = spec constant 1).
pub fn sized_kernel() -> (&'static [u32], KernelLayout) {
    static WORDS: OnceLock<Vec<u32>> = OnceLock::new();
    let words = WORDS.get_or_init(|| compile("sized", SIZED_SHADER));
    let binding = |binding, readonly| BindingDesc { set: 0, binding, readonly };
    let layout = KernelLayout {
        entry_point: "main".into(),
        local_size: [32, 1, 1],
        local_size_x_id: Some(1),
        workgroup_memory: 256,
        bindings: vec![binding(0, true), binding(1, false)],
        push_constant_size: 4,
        spec_constants: vec![SpecDesc { id: 1, size: 4 }],
    };
    (words, layout)
}

/// Compile GLSL compute source with glslangValidator into SPIR-V words.
pub fn compile(name: &str, source: &str) -> Vec<u32> {
    let dir: PathBuf = std::env::temp_dir().join(format!("inoise-vk-test-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("create temp dir");
    let src = dir.join(format!("{name}.comp"));
    let out = dir.join(format!("{name}.spv"));
    std::fs::write(&src, source).expect("write shader");
    let status = Command::new("glslangValidator")
        .args(["-V", "--target-env", "vulkan1.1", "-o"])
        .arg(&out)
        .arg(&src)
        .output()
        .expect("glslangValidator not found: install glslang-tools");
    assert!(status.status.success(), "glslangValidator failed: {}", String::from_utf8_lossy(&status.stdout));
    let bytes = std::fs::read(&out).expect("read spv");
    let _ = std::fs::remove_dir_all(&dir);
    bytes.chunks_exact(4).map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect()
}

/// SPIR-V words of [`SHADER`], compiled on first use.
pub fn spirv() -> &'static [u32] {
    static WORDS: OnceLock<Vec<u32>> = OnceLock::new();
    WORDS.get_or_init(|| compile("scale", SHADER))
}

/// SPIR-V words of [`TABLE_SHADER`] and its layout.
pub fn table_kernel() -> (&'static [u32], KernelLayout) {
    static WORDS: OnceLock<Vec<u32>> = OnceLock::new();
    let words = WORDS.get_or_init(|| compile("table", TABLE_SHADER));
    let binding = |binding, readonly| BindingDesc { set: 0, binding, readonly };
    let layout = KernelLayout {
        entry_point: "main".into(),
        local_size: [32, 1, 1],
        local_size_x_id: None,
        workgroup_memory: 0,
        bindings: vec![binding(0, true), binding(1, false), binding(2, true)],
        push_constant_size: 4,
        spec_constants: vec![],
    };
    (words, layout)
}

/// The layout of [`SHADER`].
pub fn layout() -> KernelLayout {
    KernelLayout {
        entry_point: "main".into(),
        local_size: [64, 1, 1],
        local_size_x_id: None,
        workgroup_memory: 0,
        bindings: vec![
            BindingDesc { set: 0, binding: 0, readonly: true },
            BindingDesc { set: 0, binding: 1, readonly: false },
        ],
        push_constant_size: 8,
        spec_constants: vec![SpecDesc { id: 0, size: 4 }],
    }
}

/// Push constants for [`SHADER`].
pub fn push(count: u32, offset: u32) -> Vec<u8> {
    bytemuck::cast_slice(&[count, offset]).to_vec()
}

/// Options with validation on.
pub fn options() -> ContextOptions {
    ContextOptions { validation: true, ..Default::default() }
}

/// Open a context or fail the test with the error's advice.
pub fn context(options: &ContextOptions) -> Context {
    Context::new(options).unwrap_or_else(|e| panic!("Context::new failed: {e}"))
}

/// Runs `body` in a child process, this test executable running the test `name` alone, and
/// asserts that the child ended by itself with status 0. For tests whose context faults: the
/// process then ends through `inoise_vk::exit` (driver threads may still run the work, and the
/// C runtime's exit handlers would tear down what they use), so the test's own process must
/// not be the one; and the child's exit status shows a crash at exit, which a test that
/// returned could not.
pub fn in_child_process(name: &str, body: impl FnOnce()) {
    const VAR: &str = "INOISE_VK_TEST_CHILD";
    if std::env::var(VAR).as_deref() == Ok(name) {
        body();
        inoise_vk::exit(0);
    }
    let exe = std::env::current_exe().expect("the test executable");
    let out = Command::new(exe)
        .args(["--exact", name, "--nocapture", "--test-threads=1"])
        .env(VAR, name)
        .output()
        .expect("run the test in a child process");
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert_eq!(out.status.code(), Some(0), "the child running {name} ended with {}:\n{text}", out.status);
}

/// Fail if the validation layer said anything.
pub fn assert_clean(ctx: &Context) {
    let messages = ctx.take_messages();
    assert!(
        messages.is_empty(),
        "validation messages:\n{}",
        messages.iter().map(|m| m.to_string()).collect::<Vec<_>>().join("\n")
    );
}

/// One `f32` input and one `f32` output of `input.len()` elements through `kernel`, with
/// `resident` bound after them and `push` as the push constants of each chunk.
pub fn run_f32(
    ctx: &Context,
    kernel: &Pipeline,
    input: &[f32],
    resident: &[&Buffer],
    push: &dyn Fn(u32) -> Vec<u8>,
) -> (inoise_vk::Result<RunStats>, Vec<f32>) {
    let mut output = vec![0.0f32; input.len()];
    let r = ctx.run_elementwise(
        kernel,
        ElementwiseJob {
            n: input.len() as u64,
            inputs: &[(bytemuck::cast_slice(input), 4)],
            outputs: &mut [(bytemuck::cast_slice_mut(&mut output), 4)],
            resident_buffers: resident,
            push,
            progress: None,
        },
    );
    (r, output)
}
