//! The `inoise` command's library: each subcommand as a module, so the conformance
//! suite and the xtask can call the same code the binary runs.

//!
//! The layers, each using only those below it: the commands (`bake`, `bench`, `check`,
//! `devices`, `eval`, `paper`, `web`), the other APIs' checks (`webgpu`, `gl`) and the per-module child process (`isolate`); a module's
//! certification (`certify`); the kinds' run loops (`kinds`); what the commands share
//! (`options`, `timing`, `glsl`, the figures' CPU renders in `figures`); the report
//! (`report`); the corpora and the comparison (`conformance`); the modules and the limits
//! on input (`modules`, `limits`).

pub mod bake;
pub mod bench;
pub mod certify;
pub mod check;
pub mod conformance;
pub mod devices;
pub mod eval;
pub mod figures;
pub mod gl;
pub mod glsl;
pub mod isolate;
pub mod kinds;
pub mod limits;
pub mod modules;
pub mod options;
pub mod paper;
pub mod report;
pub mod timing;
pub mod web;
pub mod webgpu;

/// `println!` that returns the write error instead of panicking: `outln!(...)?` in a
/// function returning `Result<_, Failure>`. A closed pipe ends the command quietly with
/// exit status 0 ([`StdoutClosed`]); any other write error (a full disk, `/dev/full`) is
/// exit status 3 with the reason.
#[macro_export]
macro_rules! outln {
    ($($arg:tt)*) => {{
        use ::std::io::Write as _;
        writeln!(::std::io::stdout().lock(), $($arg)*).map_err($crate::Failure::stdout)?
    }};
}

/// Parses `--seed`: a whole number in `0..=2^64-1`. Given with `allow_hyphen_values`, so that
/// `--seed -1` is this message rather than clap's "unexpected argument '-1'".
pub fn parse_seed(s: &str) -> Result<u64, String> {
    s.trim().parse::<u64>().map_err(|_| format!("`{s}` is not a seed: a seed is a whole number in 0..={}", u64::MAX))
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

/// Standard output was closed by its reader (`| head`): the command ends quietly with exit
/// status 0. Only [`Failure::stdout`] makes one, so a broken pipe to a tool the command runs
/// (spirv-val, glslang) is an error like any other.
#[derive(Debug, Clone, Copy)]
pub struct StdoutClosed;

impl std::fmt::Display for StdoutClosed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "standard output was closed")
    }
}

impl std::error::Error for StdoutClosed {}

impl Failure {
    /// Writing standard output failed. A closed pipe is [`StdoutClosed`] (the reader went
    /// away: `main` exits 0 and says nothing); anything else is the environment (3).
    pub fn stdout(e: std::io::Error) -> Self {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            return Failure { code: 0, error: anyhow::Error::new(StdoutClosed) };
        }
        Failure { code: 3, error: anyhow::Error::new(e).context("cannot write to standard output") }
    }

    /// Whether this is standard output closed by its reader ([`StdoutClosed`]).
    pub fn is_stdout_closed(&self) -> bool {
        self.error.downcast_ref::<StdoutClosed>().is_some()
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
        let advice = fault_advice(fault);
        Failure { code: 1, error: error.context(advice) }
    }
}

/// What a command-line user can do about a device fault: the option to raise, named as the
/// CLI spells it (the library's errors name `ContextOptions`' fields).
pub fn fault_advice(fault: inoise_vk::Fault) -> String {
    match fault {
        inoise_vk::Fault::Timeout { after, allowance, .. } => {
            let first = match allowance {
                std::time::Duration::ZERO => String::new(),
                a => format!(
                    " plus --compile-timeout {} s (the first run of a pipeline, which a driver may compile then)",
                    a.as_secs_f64()
                ),
            };
            format!(
                "the device did not finish within --fence-timeout {} s{first} and may still be running the work, \
                 so the module's check stops here (if the work is only slow, raise --fence-timeout)",
                after.as_secs_f64()
            )
        }
        inoise_vk::Fault::CompileTimeout { after } => format!(
            "creating the pipeline did not finish within --compile-timeout {} s and the driver may still be \
             compiling, so the module's check stops here (if the driver is only slow, raise --compile-timeout)",
            after.as_secs_f64()
        ),
        inoise_vk::Fault::DeviceLost { .. } => {
            "the device was lost (VK_ERROR_DEVICE_LOST), so the module's check stops here".to_string()
        }
        _ => "waiting for the device failed, so the module's check stops here".to_string(),
    }
}

/// The device fault an error comes from, if any (anywhere in its chain).
pub fn device_fault(e: &anyhow::Error) -> Option<inoise_vk::Fault> {
    use inoise_vk::{Error as E, Fault};
    e.chain().filter_map(|c| c.downcast_ref::<E>()).find_map(|v| match v {
        E::Timeout { what, after, allowance } => Some(Fault::Timeout { what, after: *after, allowance: *allowance }),
        E::CompileTimeout { after } => Some(Fault::CompileTimeout { after: *after }),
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
