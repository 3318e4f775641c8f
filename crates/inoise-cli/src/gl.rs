//! `inoise check --api gl` and `inoise devices --api gl`: the GLSL include compiled by an
//! OpenGL or OpenGL ES driver, through EGL.

use crate::Failure;
use crate::check::Args;
use anyhow::anyhow;

/// `inoise check --api gl`.
pub fn check(_args: &Args) -> Result<(), Failure> {
    Err(Failure { code: 3, error: anyhow!("--api gl is not built yet") })
}

/// `inoise devices --api gl`: the contexts EGL can open.
pub fn devices() -> Result<(), Failure> {
    Err(Failure { code: 3, error: anyhow!("--api gl is not built yet") })
}
