//! The `inoise` command's library: each subcommand as a module, so the conformance
//! suite and the xtask can call the same code the binary runs.

pub mod bake;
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
    /// Exit status: 1 for a failed check (or any other failure, a fence timeout or a lost
    /// device included), 2 for bad input (usage, an unusable module, a device selector that
    /// matches nothing), 3 for the environment (no Vulkan loader, no device or driver, no
    /// validation layer, too small an address space to open the device).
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
            E::LoaderNotFound(_)
            | E::LoaderTooOld { .. }
            | E::NoDevice { .. }
            | E::AddressSpace { .. }
            | E::ValidationUnavailable { .. } => 3,
            E::DeviceNotFound { .. } => 2,
            _ => 1,
        };
        Failure { code, error: e.into() }
    }
}

impl Failure {
    /// The device stopped answering: a submission timed out (it may still be running) or the
    /// device was lost. Exit status 1, with what a command-line user can do about it: the
    /// library's advice names `ContextOptions::fence_timeout`, which the CLI spells
    /// `--fence-timeout`. `inoise_vk` leaks the context instead of waiting for the device, so
    /// the command ends at once.
    pub fn device_fault(fault: inoise_vk::Fault, error: anyhow::Error) -> Self {
        let advice = match fault {
            inoise_vk::Fault::Timeout { after, .. } => format!(
                "the device did not finish within --fence-timeout {} s and may still be running the work, \
                 so the command stops here (if the work is only slow, raise --fence-timeout)",
                after.as_secs_f64()
            ),
            inoise_vk::Fault::DeviceLost { .. } => {
                "the device was lost (VK_ERROR_DEVICE_LOST), so the command stops here".to_string()
            }
            _ => "waiting for the device failed, so the command stops here".to_string(),
        };
        Failure { code: 1, error: error.context(advice) }
    }
}

/// The device fault an error comes from, if any (anywhere in its chain).
pub fn device_fault(e: &anyhow::Error) -> Option<inoise_vk::Fault> {
    use inoise_vk::{Error as E, Fault};
    e.chain().filter_map(|c| c.downcast_ref::<E>()).find_map(|v| match v {
        E::Timeout { what, after } => Some(Fault::Timeout { what, after: *after }),
        E::DeviceLost { call } => Some(Fault::DeviceLost { call }),
        E::Unusable { fault, .. } => Some(*fault),
        _ => None,
    })
}

/// Any failure is exit status 1; one that comes from a device fault says so, naming
/// `--fence-timeout` ([`Failure::device_fault`]).
impl From<anyhow::Error> for Failure {
    fn from(error: anyhow::Error) -> Self {
        match device_fault(&error) {
            Some(fault) => Failure::device_fault(fault, error),
            None => Failure { code: 1, error },
        }
    }
}

impl From<std::io::Error> for Failure {
    fn from(e: std::io::Error) -> Self {
        Failure { code: 1, error: e.into() }
    }
}
