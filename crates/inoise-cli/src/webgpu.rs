//! `inoise check --api wgpu` and `--wgsl`, and `inoise devices --api wgpu`: the WGSL kernels
//! run through wgpu on the backend chosen.

use crate::Failure;
use crate::check::Args;
use crate::options::Backend;
use anyhow::anyhow;

/// `inoise check --api wgpu` (or `--wgsl FILE --function NAME`).
pub fn check(_args: &Args) -> Result<(), Failure> {
    Err(Failure { code: 3, error: anyhow!("--api wgpu is not built yet") })
}

/// `inoise devices --api wgpu`: the adapters of `backend` (all backends when `None`).
pub fn devices(_backend: Option<Backend>) -> Result<(), Failure> {
    Err(Failure { code: 3, error: anyhow!("--api wgpu is not built yet") })
}
