//! `cargo xtask test`: placeholder.
use anyhow::Result;
pub fn run() -> Result<()> {
    crate::cargo(&["test", "--workspace"])
}
