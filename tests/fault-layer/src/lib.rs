//! `VK_LAYER_INOISE_device_lost`, an explicit Vulkan layer for tests: from the Nth call of
//! `vkWaitForFences` in the process on, on any device, every one returns `VK_ERROR_DEVICE_LOST` at once,
//! without waiting. N is [`LOSE_AT_VAR`] (`INOISE_FAULT_LAYER_LOSE_AT`), 1 when unset; earlier waits
//! and every other command pass through unchanged.
//!
//! lavapipe never loses its device, so a test that needs a loss injects it from outside the code under
//! test, where a real driver reports it. Like a real loss, the lost wait does not wait: the work may
//! still be running, and the program must not free what it uses.
//!
//! # Enabling it
//!
//! List this package as a dev-dependency: cargo then builds the layer, `libinoise_fault_layer.so`,
//! into the directory of the test executables (`target/<profile>/deps/`). A test writes the layer's
//! manifest with [`manifest`] and runs the program under test with the loader's variables:
//!
//! ```no_run
//! # fn main() -> std::io::Result<()> {
//! let dir = std::env::temp_dir().join("my-test-layers"); // in a test: env!("CARGO_TARGET_TMPDIR")
//! inoise_fault_layer::manifest(&dir)?;
//! let status = std::process::Command::new("path/to/program")
//!     .env("VK_ADD_LAYER_PATH", &dir) // where the loader also looks for layer manifests
//!     .env("VK_INSTANCE_LAYERS", inoise_fault_layer::LAYER_NAME) // the layers it enables
//!     .env(inoise_fault_layer::LOSE_AT_VAR, "2") // the second wait is lost
//!     .status()?;
//! # Ok(())
//! # }
//! ```
//!
//! `VK_LAYER_PATH` instead of `VK_ADD_LAYER_PATH` works too, but replaces the system's layer
//! directories, validation's among them. Layers that the program enables itself
//! (`ppEnabledLayerNames`, as the harness does validation) come below those of `VK_INSTANCE_LAYERS`,
//! so validation checks what this layer passes down but never sees a lost wait. To put validation
//! above, the program enables both itself, validation first: loader 1.3.239 (Debian bookworm)
//! ignores the order of `VK_INSTANCE_LAYERS` (`:`-separated) and enables the layers it names in the
//! order it found their manifests, so this one, in the `VK_ADD_LAYER_PATH` searched first, comes
//! above validation either way (Vulkan-Loader#1168, a regression of the loader that added
//! `VK_LOADER_LAYERS_ENABLE`, fixed by #1170 in April 2023). It also passes over a layer named there
//! that it cannot find without a word, even under `VK_LOADER_DEBUG=layer`, which otherwise shows
//! what it found and the chain it built; a missing layer that the program enables fails
//! `vkCreateInstance` with `VK_ERROR_LAYER_NOT_PRESENT`.
//!
//! A [`LOSE_AT_VAR`] that is not a whole number from 1 up makes `vkCreateInstance` fail with
//! `VK_ERROR_INITIALIZATION_FAILED`, since the layer prints nothing.

mod layer;
mod vk_layer;

use std::env::consts::{DLL_PREFIX, DLL_SUFFIX};
use std::io;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// The layer's name, for `VK_INSTANCE_LAYERS`.
pub const LAYER_NAME: &str = "VK_LAYER_INOISE_device_lost";

/// The environment variable with the call of `vkWaitForFences` from which on the device is lost,
/// counting from 1 (the default).
pub const LOSE_AT_VAR: &str = "INOISE_FAULT_LAYER_LOSE_AT";

/// Write the layer's manifest, `VK_LAYER_INOISE_device_lost.json`, into `dir` (created if need be)
/// and return its path. Its `library_path` is the layer library next to the running executable,
/// where cargo builds it for a test of a package that depends on this one; an error says so if it
/// is not there. The file is written whole and then renamed, so tests running at once may share
/// `dir`.
pub fn manifest(dir: &Path) -> io::Result<PathBuf> {
    let exe = std::env::current_exe()?;
    let library = exe.parent().unwrap_or(Path::new("")).join(format!("{DLL_PREFIX}inoise_fault_layer{DLL_SUFFIX}"));
    if !library.is_file() {
        return Err(io::Error::new(
            io::ErrorKind::NotFound,
            format!(
                "the {LAYER_NAME} library {} is not there: cargo builds it next to the tests of a package \
                 that lists inoise-fault-layer as a (dev-)dependency",
                library.display()
            ),
        ));
    }
    let Some(library) = library.to_str() else {
        return Err(io::Error::new(
            io::ErrorKind::InvalidData,
            format!("the layer library's path {} is not UTF-8, which a manifest cannot hold", library.display()),
        ));
    };
    let json = format!(
        r#"{{
    "file_format_version": "1.1.2",
    "layer": {{
        "name": "{LAYER_NAME}",
        "type": "GLOBAL",
        "library_path": {},
        "api_version": "1.3.0",
        "implementation_version": "1",
        "description": "For inoise tests: vkWaitForFences reports VK_ERROR_DEVICE_LOST from the call {LOSE_AT_VAR} on"
    }}
}}
"#,
        json_string(library)
    );
    static WRITES: AtomicUsize = AtomicUsize::new(0);
    std::fs::create_dir_all(dir)?;
    let path = dir.join(format!("{LAYER_NAME}.json"));
    // Not `.json`, so a loader that scans `dir` meanwhile skips it.
    let partial =
        dir.join(format!("{LAYER_NAME}.json.{}-{}", std::process::id(), WRITES.fetch_add(1, Ordering::Relaxed)));
    std::fs::write(&partial, json)?;
    std::fs::rename(&partial, &path)?;
    Ok(path)
}

/// `s` as a JSON string literal.
fn json_string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' | '\\' => {
                out.push('\\');
                out.push(c);
            }
            c if c < ' ' => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

#[cfg(test)]
mod tests {
    use super::json_string;

    #[test]
    fn json_string_escapes_quotes_backslashes_and_controls() {
        assert_eq!(json_string(r#"C:\a "b""#), r#""C:\\a \"b\"""#);
        assert_eq!(json_string("a\nb"), r#""a\u000ab""#);
    }
}
