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
