//! `inoise check --api wgpu` and `--wgsl`, and `inoise devices --api wgpu`: the WGSL kernels
//! run through wgpu on the backend chosen.

use crate::Failure;
use crate::check::Args;
use crate::options::Backend;
use anyhow::anyhow;

/// What a pass of a WGSL kernel means: WGSL has no `precise`, so a pass says the device did
/// not contract on these points, not that it never will (docs/SPEC.md §13.2). The browser
/// page (`inoise web`) shows the same words.
pub const CAVEAT: &str =
    "WGSL cannot forbid contraction: this device did not contract on these points (docs/SPEC.md §13.2)";

/// `inoise check --api wgpu` (or `--wgsl FILE --function NAME`).
pub fn check(_args: &Args) -> Result<(), Failure> {
    Err(Failure { code: 3, error: anyhow!("--api wgpu is not built yet") })
}

/// `inoise devices --api wgpu`: the adapters of `backend` (all backends when `None`).
pub fn devices(_backend: Option<Backend>) -> Result<(), Failure> {
    Err(Failure { code: 3, error: anyhow!("--api wgpu is not built yet") })
}
