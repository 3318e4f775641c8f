//! Shared helpers: compile the test shader once per process, open contexts
//! with validation, and check that no validation message was produced.

#![allow(dead_code)]

use std::path::PathBuf;
use std::process::Command;
use std::sync::OnceLock;

use inoise_vk::{BindingDesc, Context, ContextOptions, KernelLayout, SpecDesc};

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

/// SPIR-V words of [`SHADER`], compiled with glslangValidator on first use.
pub fn spirv() -> &'static [u32] {
    static WORDS: OnceLock<Vec<u32>> = OnceLock::new();
    WORDS.get_or_init(|| {
        let dir: PathBuf =
            std::env::temp_dir().join(format!("inoise-vk-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("create temp dir");
        let src = dir.join("scale.comp");
        let out = dir.join("scale.spv");
        std::fs::write(&src, SHADER).expect("write shader");
        let status = Command::new("glslangValidator")
            .args(["-V", "--target-env", "vulkan1.1", "-o"])
            .arg(&out)
            .arg(&src)
            .output()
            .expect("glslangValidator not found: install glslang-tools");
        assert!(
            status.status.success(),
            "glslangValidator failed: {}",
            String::from_utf8_lossy(&status.stdout)
        );
        let bytes = std::fs::read(&out).expect("read spv");
        let _ = std::fs::remove_dir_all(&dir);
        bytes
            .chunks_exact(4)
            .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect()
    })
}

/// The layout of [`SHADER`].
pub fn layout() -> KernelLayout {
    KernelLayout {
        entry_point: "main".into(),
        local_size: [64, 1, 1],
        bindings: vec![
            BindingDesc {
                set: 0,
                binding: 0,
                readonly: true,
            },
            BindingDesc {
                set: 0,
                binding: 1,
                readonly: false,
            },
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
    ContextOptions {
        validation: true,
        ..Default::default()
    }
}

/// Open a context or fail the test with the error's advice.
pub fn context(options: &ContextOptions) -> Context {
    Context::new(options).unwrap_or_else(|e| panic!("Context::new failed: {e}"))
}

/// Fail if the validation layer said anything.
pub fn assert_clean(ctx: &Context) {
    let messages = ctx.take_messages();
    assert!(
        messages.is_empty(),
        "validation messages:\n{}",
        messages
            .iter()
            .map(|m| m.to_string())
            .collect::<Vec<_>>()
            .join("\n")
    );
}
