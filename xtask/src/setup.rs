//! `cargo xtask setup`: placeholder.
use anyhow::Result;
pub fn run() -> Result<()> {
    Ok(())
}
