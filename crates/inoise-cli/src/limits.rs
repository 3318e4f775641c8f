//! Bounds on what a user's input can make `inoise` do: how much of a file it reads, how long
//! and how large a tool it runs (glslang, spirv-val) may get, and how much memory the
//! process itself may grow to while a driver compiles or runs a module
//! (docs/CONFORMANCE.md, "Bounds on input").
//!
//! Every file a user names as a module, a GLSL file or a manifest is read through
//! [`read_file`]: a regular file only (a FIFO would block forever, `/dev/zero` never ends),
//! at most a stated size. A tool runs through [`run_tool`], with an address-space limit
//! (`RLIMIT_AS`, which a CPU-only tool can live with) and a wall-clock limit, after which it
//! is killed. A Vulkan driver cannot run under `RLIMIT_AS` (drivers of real GPUs reserve
//! far more address space than they use), so the process watches its own resident memory
//! instead ([`watch_memory`]).

use anyhow::{Context as _, Result, anyhow, bail};
use std::io::{Read as _, Write as _};
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// The largest SPIR-V module read (`--module`, a manifest's `.spv`): the shipped ones are
/// under 1 MiB.
pub const MAX_MODULE_BYTES: u64 = 64 << 20;

/// The largest GLSL file (`--glsl`) or manifest (`--manifest`) read.
pub const MAX_TEXT_BYTES: u64 = 16 << 20;

/// How long glslang or spirv-val may run on a user's file before it is killed.
pub const TOOL_TIME: Duration = Duration::from_secs(120);

/// The address space glslang or spirv-val may use (`RLIMIT_AS`): both take well under
/// 200 MiB on the shipped include.
pub const TOOL_ADDRESS_SPACE: u64 = 4 << 30;

/// `--memory-limit` when it is not given, in MiB: the resident memory a device command may
/// reach (the heaviest shipped module's check, `classic_grad` on SwiftShader under validation,
/// peaked at 265 MiB: docs/CONFORMANCE.md).
pub const DEFAULT_MEMORY_LIMIT_MIB: u64 = 4096;

/// The bytes of `path`, a regular file of at most `max` bytes; anything else is refused
/// before it is read (`what` names the option in the message). A FIFO or a device is opened
/// without blocking and refused by its type.
pub fn read_file(path: &Path, what: &str, max: u64) -> Result<Vec<u8>> {
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    std::os::unix::fs::OpenOptionsExt::custom_flags(&mut options, libc::O_NONBLOCK);
    let file = options.open(path).with_context(|| format!("{what} {}: cannot open it", path.display()))?;
    let meta = file.metadata().with_context(|| format!("{what} {}: cannot read its metadata", path.display()))?;
    if !meta.is_file() {
        bail!("{what} {}: is {}, not a regular file", path.display(), file_type(&meta));
    }
    if meta.len() > max {
        bail!("{what} {}: {} bytes, more than the {} MiB read from one file", path.display(), meta.len(), max >> 20);
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(max + 1).read_to_end(&mut bytes).with_context(|| format!("{what} {}: cannot read it", path.display()))?;
    if bytes.len() as u64 > max {
        bail!("{what} {}: grew past {} MiB while it was read", path.display(), max >> 20);
    }
    Ok(bytes)
}

/// What a file that is not a regular file is, for a message.
pub fn file_type(meta: &std::fs::Metadata) -> &'static str {
    let t = meta.file_type();
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt as _;
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_char_device() || t.is_block_device() {
            return "a device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if t.is_dir() {
        "a directory"
    } else if t.is_symlink() {
        "a symbolic link"
    } else if t.is_file() {
        "a regular file"
    } else {
        "a special file"
    }
}

/// Runs `cmd` (a tool named `tool`, from Debian package `package`) with `input` on its
/// stdin, under [`TOOL_ADDRESS_SPACE`] and [`TOOL_TIME`]. Returns its output whatever its
/// exit status; a tool that cannot be started, is killed at the time limit or ends by a
/// signal (most often running out of its address space) is an error saying so.
pub fn run_tool(mut cmd: Command, tool: &str, package: &str, input: Option<&[u8]>) -> Result<Output> {
    cmd.stdin(if input.is_some() { Stdio::piped() } else { Stdio::null() });
    cmd.stdout(Stdio::piped()).stderr(Stdio::piped());
    #[cfg(unix)]
    {
        use std::os::unix::process::CommandExt as _;
        // SAFETY: between fork and exec the closure calls only getrlimit and setrlimit,
        // which are async-signal-safe.
        unsafe {
            cmd.pre_exec(|| {
                let mut limit = libc::rlimit { rlim_cur: 0, rlim_max: 0 };
                if libc::getrlimit(libc::RLIMIT_AS, &mut limit) != 0 {
                    return Err(std::io::Error::last_os_error());
                }
                let bound = TOOL_ADDRESS_SPACE as libc::rlim_t;
                if limit.rlim_cur == libc::RLIM_INFINITY || limit.rlim_cur > bound {
                    limit.rlim_cur = bound.min(limit.rlim_max);
                    if libc::setrlimit(libc::RLIMIT_AS, &limit) != 0 {
                        return Err(std::io::Error::last_os_error());
                    }
                }
                Ok(())
            });
        }
    }
    let mut child = cmd
        .spawn()
        .map_err(|e| anyhow!("cannot run {tool} ({e}): install {package} (Debian: apt-get install {package})"))?;
    // Input and output on threads of their own: a tool that stops reading or fills its
    // output pipe cannot block this one, which keeps the clock.
    let stdin = child.stdin.take().zip(input.map(<[u8]>::to_vec));
    let writer = std::thread::spawn(move || match stdin {
        // A tool may exit before it has read everything (spirv-val stops at a bad header):
        // its status says why, so the write error is only reported if the status does not.
        Some((mut pipe, bytes)) => pipe.write_all(&bytes),
        None => Ok(()),
    });
    let (stdout, stderr) = (drain(child.stdout.take()), drain(child.stderr.take()));
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().with_context(|| format!("waiting for {tool}"))? {
            break status;
        }
        if start.elapsed() > TOOL_TIME {
            let _ = child.kill();
            let _ = child.wait();
            bail!("{tool} did not finish within {} s and was stopped", TOOL_TIME.as_secs());
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let written = writer.join().unwrap_or(Ok(()));
    let output =
        Output { status, stdout: stdout.join().unwrap_or_default(), stderr: stderr.join().unwrap_or_default() };
    #[cfg(unix)]
    if let Some(signal) = std::os::unix::process::ExitStatusExt::signal(&status) {
        bail!(
            "{tool} ended by signal {signal} (most often it ran out of the {} GiB of address space it may use)",
            TOOL_ADDRESS_SPACE >> 30
        );
    }
    if status.success() {
        written.with_context(|| format!("{tool} exited with status 0 without reading all of its input"))?;
    }
    Ok(output)
}

/// Reads a child's pipe to its end on a thread of its own.
fn drain(pipe: Option<impl std::io::Read + Send + 'static>) -> std::thread::JoinHandle<Vec<u8>> {
    std::thread::spawn(move || {
        let mut out = Vec::new();
        if let Some(mut p) = pipe {
            let _ = p.read_to_end(&mut out);
        }
        out
    })
}

/// Starts a thread that reads this process's resident memory every 50 ms and, when it
/// passes `limit` bytes, calls `exceeded(rss)` and then ends the process at once with exit
/// status 1 (`_exit`: a driver thread is then still at work, see [`inoise_vk::exit`]). Only
/// on Linux, where `/proc/self/statm` says; elsewhere the bound is not enforced.
pub fn watch_memory(limit: u64, exceeded: impl Fn(u64) + Send + 'static) {
    #[cfg(target_os = "linux")]
    {
        // SAFETY: sysconf reads a constant of the system.
        let page = unsafe { libc::sysconf(libc::_SC_PAGESIZE) }.max(4096) as u64;
        let rss = move || -> Option<u64> {
            let statm = std::fs::read_to_string("/proc/self/statm").ok()?;
            Some(statm.split_whitespace().nth(1)?.parse::<u64>().ok()? * page)
        };
        let spawned = std::thread::Builder::new().name("inoise memory watch".into()).spawn(move || {
            loop {
                if let Some(now) = rss()
                    && now > limit
                {
                    exceeded(now);
                    let _ = std::io::stdout().flush();
                    let _ = std::io::stderr().flush();
                    // SAFETY: `_exit` only ends the process.
                    unsafe { libc::_exit(1) }
                }
                std::thread::sleep(Duration::from_millis(50));
            }
        });
        // Without the thread the bound is not enforced; the run itself can go on.
        if let Err(e) = spawned {
            eprintln!("inoise: warning: cannot watch the memory bound: {e}");
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = (limit, exceeded);
}

/// The soft `RLIMIT_AS` in bytes, where the address space is limited.
#[cfg(unix)]
#[allow(clippy::useless_conversion, reason = "rlim_t is narrower than u64 on some targets")]
pub fn address_space_limit() -> Option<u64> {
    let mut limit = libc::rlimit { rlim_cur: 0, rlim_max: 0 };
    // SAFETY: getrlimit writes the struct it is given and nothing else.
    let ok = unsafe { libc::getrlimit(libc::RLIMIT_AS, &mut limit) } == 0;
    (ok && limit.rlim_cur != libc::RLIM_INFINITY).then(|| u64::try_from(limit.rlim_cur).unwrap_or(u64::MAX))
}

/// The soft `RLIMIT_AS` in bytes, where the address space is limited.
#[cfg(not(unix))]
pub fn address_space_limit() -> Option<u64> {
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_regular_files_of_bounded_size_are_read() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("m.spv");
        std::fs::write(&file, [1u8; 100]).unwrap();
        assert_eq!(read_file(&file, "--module", 100).unwrap().len(), 100);
        let e = read_file(&file, "--module", 99).unwrap_err().to_string();
        assert!(e.contains("100 bytes, more than"), "{e}");
        let e = read_file(dir.path(), "--glsl", 100).unwrap_err().to_string();
        assert!(e.contains("is a directory, not a regular file"), "{e}");
        #[cfg(unix)]
        {
            let e = read_file(Path::new("/dev/zero"), "--manifest", 100).unwrap_err().to_string();
            assert!(e.contains("is a device, not a regular file"), "{e}");
            let fifo = dir.path().join("fifo");
            let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
            // SAFETY: mkfifo reads the path it is given.
            assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
            // No writer: a blocking open would never return.
            let e = read_file(&fifo, "--module", 100).unwrap_err().to_string();
            assert!(e.contains("is a FIFO, not a regular file"), "{e}");
        }
    }

    #[cfg(unix)]
    #[test]
    fn a_tool_past_its_limits_is_an_error_not_a_hang() {
        // `true` stands for a tool that exits at once, before reading the input it was given.
        let out = run_tool(Command::new("true"), "true", "coreutils", Some(&[0u8; 1 << 20]));
        let e = out.unwrap_err().to_string();
        assert!(e.contains("without reading all of its input"), "{e}");
        let mut missing = Command::new("/nonexistent/tool");
        missing.arg("x");
        let e = run_tool(missing, "tool", "some-package", None).unwrap_err().to_string();
        assert!(e.contains("cannot run tool") && e.contains("apt-get install some-package"), "{e}");
    }
}
