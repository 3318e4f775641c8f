//! What more than one test file here needs: the kernel that never ends.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

/// 4096 dependent multiply-adds: lavapipe's JIT ends any loop after 65535 iterations
/// (gallivm's loop limiter, seen on Mesa 22.3.6), so a loop that never ends needs a body that
/// makes even 65535 iterations last: 2.7e8 dependent operations an invocation, hours for
/// check's 160,000 points on this machine's 2 cores (and far beyond the hang guard on 16).
pub const HEAVY_BODY: &str = "#define S acc = acc * 0.9999999 + 1.0;\n\
    #define S8 S S S S S S S S\n\
    #define S64 S8 S8 S8 S8 S8 S8 S8 S8\n\
    #define S512 S64 S64 S64 S64 S64 S64 S64 S64\n\
    #define S4096 S512 S512 S512 S512 S512 S512 S512 S512\n";

/// A `.spv` implementing the point-kernel interface of docs/SPEC.md §12 whose loop never ends:
/// it stops only when an input's `w` holds a NaN pattern the harness never writes (it writes
/// 0), read afresh every time (`volatile`), so no compiler can remove or shorten it.
pub fn endless_module(dir: &Path) -> PathBuf {
    let source = format!(
        "#version 450\n\
         layout(local_size_x = 64) in;\n\
         layout(set = 0, binding = 0) volatile readonly buffer In {{ vec4 p[]; }} inp;\n\
         layout(set = 0, binding = 1) buffer Out {{ float v[]; }} outp;\n\
         layout(push_constant) uniform Pc {{ uint count; }} pc;\n\
         {HEAVY_BODY}\
         void main() {{\n\
             uint i = gl_GlobalInvocationID.y * (gl_NumWorkGroups.x * gl_WorkGroupSize.x) + gl_GlobalInvocationID.x;\n\
             if (i >= pc.count) return;\n\
             float acc = 0.0;\n\
             while (floatBitsToUint(inp.p[i].w) != 0x7fc0deadu) {{ S4096 }}\n\
             outp.v[i] = acc;\n\
         }}\n"
    );
    let comp = dir.join("loop.comp");
    let spv = dir.join("loop.spv");
    std::fs::write(&comp, source).unwrap();
    let out = Command::new("glslangValidator")
        .args(["-V", "--target-env", "vulkan1.0", "-o"])
        .arg(&spv)
        .arg(&comp)
        .output()
        .expect("glslangValidator not found: install glslang-tools");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stdout));
    spv
}
