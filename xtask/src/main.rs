//! `cargo xtask`: the project's build tasks, one module per subcommand.

#[cfg(feature = "export")]
mod export;
#[cfg(feature = "export")]
mod export_wgsl;
mod run;
mod setup;
mod shaders;
mod swiftshader;
mod test;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};

#[derive(Parser)]
#[command(name = "cargo xtask", about = "Build, check and test inoise")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Check the system tools (install missing Debian packages when root, else print the command)
    /// and fetch SwiftShader into the target directory's cache.
    Setup,
    /// Build and validate the SPIR-V modules from glsl/ (`--check`: fail if spirv/ is stale).
    Shaders(shaders::Args),
    /// Translate every SPIR-V module to WGSL (naga), MSL and HLSL (SPIRV-Cross) under DIR/{wgsl,msl,hlsl}.
    Export(ExportArgs),
    /// The main job: set up, build the modules, run the conformance check, print the table.
    Run,
    /// The whole test suite: fmt, clippy, shaders --check and every test.
    Test,
    /// `cargo package --workspace`: pack every crate and verify each builds from its package
    /// alone (against the others' packages, not the workspace). Publishes nothing.
    Package(PackageArgs),
}

/// Arguments of `cargo xtask package`.
#[derive(clap::Args)]
pub struct PackageArgs {
    /// Package uncommitted changes too (cargo refuses a dirty tree otherwise).
    #[arg(long)]
    pub allow_dirty: bool,
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.cmd {
        Cmd::Setup => setup::run(),
        Cmd::Shaders(args) => shaders::run(&args),
        Cmd::Export(args) => export(&args),
        Cmd::Run => run::run(),
        Cmd::Test => test::run(),
        Cmd::Package(args) => package(&args),
    };
    if let Err(e) = result {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

/// Arguments of `cargo xtask export`.
#[derive(clap::Args)]
pub struct ExportArgs {
    /// Output directory (created if missing).
    #[arg(long)]
    pub to: PathBuf,
}

/// The export needs naga's WGSL back end, which the build does not: compiled with the `export`
/// feature, it runs here; without, the xtask runs itself again with the feature.
fn export(args: &ExportArgs) -> Result<()> {
    #[cfg(feature = "export")]
    return export::run(args);
    #[cfg(not(feature = "export"))]
    {
        let to = args.to.to_str().ok_or_else(|| anyhow::anyhow!("{}: not UTF-8", args.to.display()))?;
        cargo(&["run", "--quiet", "--package", "xtask", "--features", "export", "--", "export", "--to", to])
    }
}

/// `cargo package --workspace`, timed. Not part of `cargo xtask test`: verification builds every
/// crate again in cargo's plain `dev` profile, which took longer than the suite's budget allows
/// (README, "Installing the CLI").
fn package(args: &PackageArgs) -> Result<()> {
    let start = std::time::Instant::now();
    let mut cmd = vec!["package", "--workspace"];
    if args.allow_dirty {
        cmd.push("--allow-dirty");
    }
    forget_unpacked_members()?;
    // The same for what was compiled from them: cargo fingerprints a registry crate by name,
    // version and source, not by its contents, so the previous run's build of a member that
    // others depend on would be reused too (seen: `inoise-cli` verified against a stale
    // `inoise-shaders`). `cargo clean -p` removes every build of the named packages, whatever
    // their source; the workspace build compiles them again next time.
    let members = ["inoise", "inoise-shaders", "inoise-vk", "inoise-wgpu", "inoise-gl", "inoise-reflect"];
    let clean: Vec<&str> = std::iter::once("clean").chain(members.iter().flat_map(|m| ["-p", *m])).collect();
    cargo(&clean)?;
    cargo(&cmd)?;
    println!(
        "package: every crate packed and verified ({:.0?}) in {}",
        start.elapsed(),
        target_dir()?.join("package").display()
    );
    Ok(())
}

/// Verification builds each crate against the others' `.crate` files, which cargo publishes
/// to a temporary local registry and unpacks under `$CARGO_HOME/registry/src/-<hash>/` (a
/// local registry's directory name starts with `-`; crates.io's is `index.crates.io-…`).
/// Cargo unpacks a `name-version` only if that directory does not exist yet, so after a code
/// change without a version bump the verification compiled against the previous run's sources
/// (seen: `inoise-cli` failing on `inoise::Shape`, new since the last run). Removing our own
/// crates' unpacked copies there makes every run verify the sources it packs; cargo unpacks
/// them again from the new `.crate` files. crates.io's sources are not touched.
fn forget_unpacked_members() -> Result<()> {
    let home = match std::env::var_os("CARGO_HOME") {
        Some(h) => PathBuf::from(h),
        None => match std::env::var_os("HOME") {
            Some(h) => PathBuf::from(h).join(".cargo"),
            None => return Ok(()),
        },
    };
    let src = home.join("registry").join("src");
    let Ok(registries) = std::fs::read_dir(&src) else { return Ok(()) };
    let members = ["inoise-", "xtask-"];
    for registry in registries.flatten() {
        if !registry.file_name().to_string_lossy().starts_with('-') {
            continue;
        }
        for entry in std::fs::read_dir(registry.path())?.flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            if members.iter().any(|m| name.starts_with(m)) {
                std::fs::remove_dir_all(entry.path())
                    .with_context(|| format!("removing the stale unpacked {}", entry.path().display()))?;
            }
        }
    }
    Ok(())
}

/// The workspace root (the parent of `xtask/`).
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("xtask lives in the workspace").to_path_buf()
}

/// Cargo's target directory for this workspace (so `CARGO_TARGET_DIR` and `build.target-dir`
/// are honoured), asked once from `cargo metadata`.
pub fn target_dir() -> Result<PathBuf> {
    static DIR: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    if let Some(d) = DIR.get() {
        return Ok(d.clone());
    }
    let dir = ask_target_dir(&[])?;
    Ok(DIR.get_or_init(|| dir).clone())
}

/// What `cargo metadata` run in the workspace root, with the variables `env` added, gives as
/// the target directory: where every `cargo` the xtask runs (all in the root) puts its outputs.
fn ask_target_dir(env: &[(&str, &std::ffi::OsStr)]) -> Result<PathBuf> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = std::process::Command::new(&cargo)
        .args(["metadata", "--format-version", "1", "--no-deps"])
        .envs(env.iter().copied())
        .current_dir(root())
        .output()?;
    anyhow::ensure!(out.status.success(), "`cargo metadata` failed: {}", String::from_utf8_lossy(&out.stderr));
    let meta: serde_json::Value = serde_json::from_slice(&out.stdout)?;
    let dir =
        meta["target_directory"].as_str().ok_or_else(|| anyhow::anyhow!("`cargo metadata` has no target_directory"))?;
    Ok(PathBuf::from(dir))
}

/// Runs `cargo` with `args` in the workspace root, failing on a non-zero exit.
pub fn cargo(args: &[&str]) -> Result<()> {
    cargo_with(args, &[])
}

/// Runs `cargo` with `args` and the variables `env` added, in the workspace root, failing on a
/// non-zero exit (the message names the variables too).
pub fn cargo_with(args: &[&str], env: &[(&str, &std::ffi::OsStr)]) -> Result<()> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status =
        std::process::Command::new(&cargo).args(args).envs(env.iter().copied()).current_dir(root()).status()?;
    let vars: String = env.iter().map(|(k, v)| format!("{k}={} ", v.to_string_lossy())).collect();
    anyhow::ensure!(status.success(), "`{vars}cargo {}` failed ({status})", args.join(" "));
    Ok(())
}

/// Runs `exe args` with `input` on stdin and returns its stdout, failing on a non-zero exit.
pub fn pipe(exe: &Path, args: &[&str], input: &str) -> Result<String> {
    use std::io::Write;
    use std::process::{Command, Stdio};
    let mut child = Command::new(exe)
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .map_err(|e| anyhow::anyhow!("cannot run {}: {e}", exe.display()))?;
    child.stdin.take().expect("stdin is piped").write_all(input.as_bytes())?;
    let out = child.wait_with_output()?;
    anyhow::ensure!(out.status.success(), "`{} {}` failed ({})", exe.display(), args.join(" "), out.status);
    Ok(String::from_utf8(out.stdout)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `CARGO_TARGET_DIR` moves every path the xtask derives from the target directory (the
    /// `inoise` binary of `run`, the SwiftShader cache, the JSON and figures): absolute as
    /// given, relative against the workspace root, where the xtask runs every `cargo`.
    #[test]
    fn the_target_directory_follows_cargo_target_dir() {
        let elsewhere = tempfile::tempdir().unwrap();
        let got = ask_target_dir(&[("CARGO_TARGET_DIR", elsewhere.path().as_os_str())]).unwrap();
        assert_eq!(got, elsewhere.path());
        let got = ask_target_dir(&[("CARGO_TARGET_DIR", std::ffi::OsStr::new("some/dir"))]).unwrap();
        assert_eq!(got, root().join("some/dir"));
        assert_eq!(run::cli_exe(&got), root().join("some/dir/release/inoise"));
        assert_eq!(swiftshader::cache_in(&got).dir, root().join("some/dir/swiftshader"));
    }
}
