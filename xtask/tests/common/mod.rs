//! What the xtask's integration tests share: the tree, the xtask binary, a copy of `glsl/`,
//! and shader bodies that call every public function of the include.

#![allow(dead_code)] // each test file uses its own part

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The workspace root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_path_buf()
}

/// Runs the xtask binary in the workspace root.
pub fn xtask(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_xtask")).args(args).current_dir(root()).output().unwrap()
}

/// A process's stdout and stderr, for assertion messages.
pub fn text(out: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr))
}

/// A file of the workspace, by its path from the root.
pub fn read(rel: &str) -> String {
    std::fs::read_to_string(root().join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

/// Copies `glsl/` into a fresh temporary tree.
pub fn copy_glsl() -> tempfile::TempDir {
    let tmp = tempfile::tempdir().unwrap();
    let mut stack = vec![PathBuf::from("glsl")];
    while let Some(d) = stack.pop() {
        std::fs::create_dir_all(tmp.path().join(&d)).unwrap();
        for e in std::fs::read_dir(root().join(&d)).unwrap() {
            let rel = d.join(e.unwrap().file_name());
            if root().join(&rel).is_dir() {
                stack.push(rel);
            } else {
                std::fs::copy(root().join(&rel), tmp.path().join(&rel)).unwrap();
            }
        }
    }
    tmp
}

/// Calls every public function, so every profile type-checks all of them.
pub const CALLS: &str = "inoise_noise3(p) + inoise_noise3_cell(ivec3(1, 2, 3), p) + inoise_noise3_grad(p).y \
    + inoise_noise3_cell_grad(ivec3(4), p).z + inoise_noise3_periodic(p, ivec3(4, 5, 6)) + inoise_classic3(p) \
    + inoise_classic3_grad(p).w + inoise_fbm3(p, 4, 2.0, 0.5) + inoise_turbulence3(p, 3, 2.0, 0.5) \
    + inoise_ridged3(p, 3, 2.0, 0.5, 1.0) + inoise_fractal3_scaled(p, 3, 0.5, 2.0, 0.5, 1.0, 2, 0.5) \
    + inoise_noise2(p.xy) + inoise_noise2_grad(p.xy).z + inoise_noise2_periodic(p.xy, ivec2(3, 5)) \
    + inoise_fractal2(p.xy, 3, 0.5, 2.0, 0.5, 1.0, 1, 0.5) + inoise_fbm2(p.xy, 4, 2.0, 0.5) \
    + inoise_turbulence2(p.xy, 3, 2.0, 0.5) + inoise_ridged2(p.xy, 3, 2.0, 0.5, 1.0) + inoise_fractal_norm(4, 0.5) \
    + inoise_tiled2(p.xy, 3, 1.0, 2.0, 0.5, 1.0, 0, 1.0, ivec2(4, 2)) \
    + inoise_tiled3(p, 2, 1.0, 2.0, 0.5, 1.0, 2, 1.0, ivec3(4, 2, 8))";

/// A shader body of `stage` (`vert`, `frag`, else compute) that calls every public function.
pub fn body(stage: &str) -> String {
    match stage {
        "vert" => format!(
            "layout(location = 0) in vec3 pos;\n#ifdef VULKAN\nlayout(location = 0)\n#endif\nout float v;\nvoid main() {{ vec3 p = pos; v = {CALLS}; gl_Position = vec4(pos, v); }}\n"
        ),
        "frag" => format!(
            "#ifdef VULKAN\nlayout(location = 0)\n#endif\nin vec3 pos;\nlayout(location = 0) out vec4 color;\nvoid main() {{ vec3 p = pos; color = vec4({CALLS}); }}\n"
        ),
        _ => format!(
            "layout(local_size_x = 64) in;\nlayout(std430, binding = 0) buffer Out {{ float o[]; }};\n\
             void main() {{ vec3 p = vec3(gl_GlobalInvocationID); o[gl_GlobalInvocationID.x] = {CALLS}; }}\n"
        ),
    }
}
