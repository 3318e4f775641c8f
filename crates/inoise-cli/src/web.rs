//! `inoise web --out DIR`: a static page that runs the WebGPU conformance check in a browser.

use crate::Failure;
use anyhow::anyhow;
use std::path::PathBuf;

/// The options of `inoise web`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The directory to write the page into (created if need be).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// `inoise web`.
pub fn run(_args: &Args) -> Result<(), Failure> {
    Err(Failure { code: 3, error: anyhow!("inoise web is not built yet") })
}
