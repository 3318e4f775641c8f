//! `cargo xtask run`: placeholder.
use anyhow::Result;
pub fn run() -> Result<()> {
    Ok(())
}
