//! The `inoise` command's library: each subcommand as a module, so the conformance
//! suite and the xtask can call the same code the binary runs.

pub mod bench;
pub mod check;
pub mod devices;
pub mod eval;
pub mod glsl;
pub mod kinds;
pub mod modules;
pub mod paper;
pub mod paper_cmd;
pub mod report;

/// `println!` that returns the write error instead of panicking: `outln!(...)?` in a
/// function returning `Result<_, Failure>`. A closed pipe ends the command quietly with
/// exit status 0 (`main` treats `BrokenPipe` so); any other write error (a full disk,
/// `/dev/full`) is exit status 3 with the reason.
#[macro_export]
macro_rules! outln {
    ($($arg:tt)*) => {{
        use ::std::io::Write as _;
        writeln!(::std::io::stdout().lock(), $($arg)*).map_err($crate::Failure::stdout)?
    }};
}

/// An error with the exit status it should end the process with.
#[derive(Debug)]
pub struct Failure {
    /// Exit status: 1 for a failed check (or any other failure), 2 for bad input (usage, an
    /// unusable module, a device selector that matches nothing), 3 for the environment (no
    /// Vulkan loader, no device or driver, no validation layer).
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

impl Failure {
    /// Writing standard output failed. A closed pipe keeps its `BrokenPipe` kind (the reader
    /// went away: `main` exits 0 and says nothing); anything else is the environment (3).
    pub fn stdout(e: std::io::Error) -> Self {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            return Failure { code: 0, error: e.into() };
        }
        Failure { code: 3, error: anyhow::Error::new(e).context("cannot write to standard output") }
    }

    /// Opening a device failed: the environment (exit 3) unless the selector was bad (2).
    pub fn device(e: inoise_vk::Error) -> Self {
        use inoise_vk::Error as E;
        let code = match &e {
            E::LoaderNotFound(_) | E::LoaderTooOld { .. } | E::NoDevice { .. } | E::ValidationUnavailable { .. } => 3,
            E::DeviceNotFound { .. } => 2,
            _ => 1,
        };
        Failure { code, error: e.into() }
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
