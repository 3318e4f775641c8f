//! The `inoise` command's library: each subcommand as a module, so the conformance
//! suite and the xtask can call the same code the binary runs.

pub mod bench;
pub mod check;
pub mod devices;
pub mod eval;
pub mod kinds;
pub mod modules;
pub mod paper;
pub mod paper_cmd;
pub mod report;

/// An error with the exit status it should end the process with.
#[derive(Debug)]
pub struct Failure {
    /// Exit status: 2 for bad input, 1 for anything else.
    pub code: u8,
    /// What went wrong.
    pub error: anyhow::Error,
}

impl Failure {
    /// Bad input: exit status 2.
    pub fn input(error: anyhow::Error) -> Self {
        Failure { code: 2, error }
    }
}

impl From<anyhow::Error> for Failure {
    fn from(error: anyhow::Error) -> Self {
        Failure { code: 1, error }
    }
}

impl From<std::io::Error> for Failure {
    fn from(e: std::io::Error) -> Self {
        Failure { code: 1, error: e.into() }
    }
}
