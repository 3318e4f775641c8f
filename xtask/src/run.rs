//! `cargo xtask run`: the main job, end to end on this machine.

use crate::cargo;
use anyhow::Result;

pub fn run() -> Result<()> {
    crate::setup::run()?;
    println!("\n==> the reference: published values and facts of docs/SPEC.md");
    cargo(&["build", "--release", "--quiet", "-p", "inoise-cli"])?;
    let exe = crate::root().join("target/release/inoise");
    let input = "3.14 42 7\n0.5 0.5 0.5\n";
    for (imp, label) in [("ref", "f64 reference"), ("ref-f32", "f32 profile")] {
        let out = crate::pipe(&exe, &["eval", "--impl", imp], input)?;
        let vals: Vec<&str> = out.lines().collect();
        println!("  {label:<14} noise(3.14, 42, 7) = {:<22} noise(0.5, 0.5, 0.5) = {}", vals[0], vals[1]);
    }
    println!("  {:<14} noise(3.14, 42, 7) = {:<22} noise(0.5, 0.5, 0.5) = -0.25", "published", "0.13691995878400012");
    Ok(())
}
