//! The external tools the shader build runs: glslangValidator and spirv-val. A missing tool
//! is reported with the Debian package that provides it.

use anyhow::{Context, Result, bail};
use std::path::Path;
use std::process::{Command, Output};

/// A command-line tool and the Debian package that ships it.
pub struct Tool {
    pub bin: &'static str,
    pub package: &'static str,
}

pub const GLSLANG: Tool = Tool { bin: "glslangValidator", package: "glslang-tools" };
pub const SPIRV_VAL: Tool = Tool { bin: "spirv-val", package: "spirv-tools" };

impl Tool {
    /// Runs the tool with `args` in `dir`, returning its output whatever the exit status.
    pub fn run(&self, dir: &Path, args: &[String]) -> Result<Output> {
        Command::new(self.bin).args(args).current_dir(dir).output().map_err(|e| {
            if e.kind() == std::io::ErrorKind::NotFound {
                anyhow::anyhow!(
                    "`{}` not found: install the Debian package `{}` (apt-get install {})",
                    self.bin,
                    self.package,
                    self.package
                )
            } else {
                anyhow::Error::new(e).context(format!("running `{}`", self.bin))
            }
        })
    }
}

/// The version string glslang reports (`Glslang Version: 11:12.0.0` -> `11:12.0.0`).
pub fn glslang_version() -> Result<String> {
    let out = GLSLANG.run(Path::new("."), &["--version".into()])?;
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text.lines().find_map(|l| l.strip_prefix("Glslang Version:"));
    Ok(line.context("unexpected `glslangValidator --version` output")?.trim().to_string())
}

/// The note `cargo xtask shaders --check` puts before its stale list when the glslang here is
/// not the one that built `spirv/` (`recorded`: the versions the committed manifest records,
/// one a module): glslang's output changes between releases, so on another version every
/// module may be stale for that reason alone. `None` when every module was built by
/// `installed`.
pub fn glslang_note(recorded: &[String], installed: &str) -> Option<String> {
    let mut other: Vec<&str> = recorded.iter().map(String::as_str).filter(|v| *v != installed).collect();
    other.sort_unstable();
    other.dedup();
    if other.is_empty() {
        return None;
    }
    Some(format!(
        "spirv/ was built with glslang {}; this machine has glslang {installed}: modules may differ for that reason alone",
        other.join(", ")
    ))
}

/// Text of a failed run: stdout then stderr, as the tool printed them.
pub fn output_text(out: &Output) -> String {
    let mut s = String::from_utf8_lossy(&out.stdout).into_owned();
    s.push_str(&String::from_utf8_lossy(&out.stderr));
    s.trim_end().to_string()
}

/// Fails with the tool's own messages (glslang's carry `file:line`) when `out` failed.
pub fn ensure_success(out: &Output, what: &str) -> Result<()> {
    if !out.status.success() {
        bail!("{what} failed ({}):\n{}", out.status, output_text(out));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::glslang_note;

    #[test]
    fn the_note_names_both_versions_only_when_they_differ() {
        let built = vec!["11:12.0.0".to_string(); 3];
        assert_eq!(glslang_note(&built, "11:12.0.0"), None);
        assert_eq!(
            glslang_note(&built, "11:14.1.0").as_deref(),
            Some(
                "spirv/ was built with glslang 11:12.0.0; this machine has glslang 11:14.1.0: modules may differ \
                 for that reason alone"
            )
        );
        let mixed = ["11:12.0.0", "11:14.1.0", "11:12.0.0"].map(String::from);
        let note = glslang_note(&mixed, "11:14.1.0").unwrap();
        assert!(note.starts_with("spirv/ was built with glslang 11:12.0.0; "), "{note}");
        assert_eq!(glslang_note(&[], "11:12.0.0"), None);
    }
}
