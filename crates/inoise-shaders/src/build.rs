//! For an engine's `build.rs` that compiles its own GLSL against the include (the `build`
//! feature): [`write_includes`] puts the include's files in `OUT_DIR` and returns the folder
//! to pass to glslang (or shaderc) as `-I`, so the build needs no checkout of inoise.
//!
//! ```no_run
//! // build.rs, with `inoise-shaders = { version = "...", features = ["build"] }` in
//! // [build-dependencies]
//! let out = std::env::var_os("OUT_DIR").unwrap();
//! let include = inoise_shaders::build::write_includes(&out).unwrap();
//! let status = std::process::Command::new("glslangValidator")
//!     .args(["-V", "--target-env", "vulkan1.0"])
//!     .arg(format!("-I{}", include.display()))
//!     .args(["-o", "my_kernel.spv", "shaders/my_kernel.comp"])
//!     .status()
//!     .unwrap();
//! assert!(status.success());
//! ```

use std::path::{Path, PathBuf};

/// The folder under `OUT_DIR` that [`write_includes`] fills.
pub const DIR: &str = "inoise-glsl";

/// Writes [`INCLUDE_FILES`](crate::INCLUDE_FILES) (`inoise.glsl`, `inoise_shared.glsl`) into
/// `out_dir/inoise-glsl/` and returns that folder, the `-I` path. A file that already holds the same text is left alone (its
/// modification time too), so tools that compare times do not rebuild. The texts are this
/// crate's own, so a build script needs no `cargo:rerun-if-changed` for them: a new version
/// of the crate reruns it anyway.
pub fn write_includes(out_dir: impl AsRef<Path>) -> std::io::Result<PathBuf> {
    let dir = out_dir.as_ref().join(DIR);
    std::fs::create_dir_all(&dir)?;
    for (name, text) in crate::INCLUDE_FILES {
        let path = dir.join(name);
        if std::fs::read(&path).is_ok_and(|have| have == text.as_bytes()) {
            continue;
        }
        std::fs::write(&path, text)?;
    }
    Ok(dir)
}
