//! `cargo xtask shaders`: placeholder until the shader assets land.

use anyhow::Result;

/// Arguments of `cargo xtask shaders`.
#[derive(clap::Args)]
pub struct Args {
    /// Rebuild into a temporary directory and fail if anything committed is stale.
    #[arg(long)]
    pub check: bool,
}

pub fn run(_args: &Args) -> Result<()> {
    anyhow::bail!("no shaders yet")
}
