//! `inoise check` checks each module in a child process of its own, as the Vulkan CTS
//! runner isolates its tests: a driver that crashes, compiles without end, grows without
//! bound or loses its device on one module takes that child with it, and the run goes on
//! with the next module in a fresh process, so nothing one module does can change another
//! module's verdict. The child is this executable's hidden `check-one` command. The same
//! holds for every API: `--api vulkan` (a module, [`Job`]), `--api wgpu` and `--wgsl` (a
//! kernel, [`crate::webgpu::Task`]) and `--api gl` (a module on a profile,
//! [`crate::gl::Task`]) each check one row a child ([`Work`]).
//!
//! The parent writes the [`Work`] to the child's stdin as one JSON line followed by the
//! module's words (Vulkan only), and reads [`Report`]s from its stdout, one JSON line each:
//! progress, then the row (and, after a device fault, the advice to print). The child's
//! stderr (validation messages, notes) is passed on line by line. How the child ended
//! decides what a row without a report means ([`outcome`]).

use crate::Failure;
use crate::certify::{GpuAssisted, check_module, open_gpu_assisted};
use crate::conformance::Corpora;
use crate::kinds::Tolerance;
use crate::modules::LoadedModule;
use crate::report::{DeviceSummary, OutOfBounds, Row};
use anyhow::Context as _;
use inoise_vk::{ContextOptions, DeviceSelector};
use serde::{Deserialize, Serialize};
use std::io::{BufRead as _, Read as _, Write as _};
use std::process::{Command, ExitStatus, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// What one child of `--api vulkan` checks, and how.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Job {
    /// The module (its words follow the JSON line: [`Job::words`] of them), or none: the
    /// child then only opens the device and reports it ([`probe`]).
    pub module: Option<LoadedModule>,
    /// How many words follow.
    pub words: usize,
    /// The corpora's seed and size.
    pub seed: u64,
    /// Points in each corpus.
    pub points: u64,
    /// Bit for bit or within the contracted bound.
    pub tolerance: Tolerance,
    /// The device and the bounds of the run.
    pub device: Selector,
    /// The Khronos validation layer (and GPU-assisted validation) on.
    pub validation: bool,
    /// `--fence-timeout`.
    pub fence_timeout: Duration,
    /// `--compile-timeout`.
    pub compile_timeout: Duration,
    /// `--memory-limit`, in bytes.
    pub memory_limit: u64,
}

/// [`DeviceSelector`] as JSON.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum Selector {
    /// The first device.
    Default,
    /// An index of `inoise devices`.
    Index(usize),
    /// A name substring.
    Name(String),
}

impl From<&DeviceSelector> for Selector {
    fn from(d: &DeviceSelector) -> Self {
        match d {
            DeviceSelector::Index(i) => Selector::Index(*i),
            DeviceSelector::Name(n) => Selector::Name(n.clone()),
            _ => Selector::Default,
        }
    }
}

impl From<&Selector> for DeviceSelector {
    fn from(s: &Selector) -> Self {
        match s {
            Selector::Default => DeviceSelector::Default,
            Selector::Index(i) => DeviceSelector::Index(*i),
            Selector::Name(n) => DeviceSelector::Name(n.clone()),
        }
    }
}

impl Job {
    /// The context options of the child's main context (robust buffer access on: a far read
    /// of a user's module must not crash the driver; GPU-assisted validation sees it).
    pub fn options(&self) -> ContextOptions {
        ContextOptions {
            validation: self.validation,
            device: DeviceSelector::from(&self.device),
            fence_timeout: self.fence_timeout,
            compile_timeout: self.compile_timeout,
            robust_buffer_access: true,
            ..ContextOptions::default()
        }
    }
}

/// What one child is given: one row of one API, or (a probe) the device alone.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum Work {
    /// A SPIR-V module on a Vulkan device (`--api vulkan`).
    Vulkan(Job),
    /// A WGSL kernel through wgpu (`--api wgpu`, `--wgsl`).
    Wgpu(crate::webgpu::Task),
    /// A module on a GL or GL ES profile (`--api gl`).
    Gl(crate::gl::Task),
}

impl Work {
    /// The row's name; `None` for a probe.
    pub fn row(&self) -> Option<String> {
        match self {
            Work::Vulkan(job) => job.module.as_ref().map(|m| m.name.clone()),
            Work::Wgpu(task) => task.kernel.as_ref().map(|k| k.name.clone()),
            Work::Gl(task) => task.row.as_ref().map(crate::gl::RowSpec::name),
        }
    }

    /// `--memory-limit`, in bytes.
    pub fn memory_limit(&self) -> u64 {
        match self {
            Work::Vulkan(job) => job.memory_limit,
            Work::Wgpu(task) => task.memory_limit,
            Work::Gl(task) => task.memory_limit,
        }
    }

    /// How long the child may send nothing before the parent takes it for hung and kills it:
    /// twice a pipeline's compilation and a submission's wait (`--compile-timeout` and
    /// `--fence-timeout`; a check compiles and runs the GPU-assisted pipeline, then its own,
    /// before its first progress report), plus [`STALL_MARGIN`]. The child's own timeouts
    /// bound what it waits for; this bounds what they do not, such as a driver that hangs
    /// while the device is opened. GL has no timeouts of its own: the defaults apply.
    pub fn stall_limit(&self) -> Duration {
        let d = ContextOptions::default();
        let (compile, fence) = match self {
            Work::Vulkan(job) => (job.compile_timeout, job.fence_timeout),
            Work::Wgpu(task) => (d.compile_timeout, task.fence_timeout),
            Work::Gl(_) => (d.compile_timeout, d.fence_timeout),
        };
        2 * (compile + fence) + STALL_MARGIN
    }

    /// How many words of a module follow the JSON line.
    fn words(&self) -> usize {
        match self {
            Work::Vulkan(job) => job.words,
            Work::Wgpu(_) | Work::Gl(_) => 0,
        }
    }
}

/// What [`Work::stall_limit`] adds to the child's own timeouts: the process's start and the
/// instance's creation.
pub const STALL_MARGIN: Duration = Duration::from_secs(30);

/// One line from the child.
#[derive(Debug, Serialize, Deserialize)]
pub enum Report {
    /// The device the child opened (the probe's report).
    Device(DeviceSummary),
    /// The wgpu adapter the probe selected, as each kernel's child then selects it: among
    /// `backends` (its own backend's bits) alone, by `index`, so that no other backend's
    /// driver is loaded there.
    Adapter {
        /// [`wgpu::Backends::bits`](inoise_wgpu::wgpu::Backends::bits) of its backend.
        backends: u32,
        /// Its index among that backend's adapters.
        index: usize,
    },
    /// More points were evaluated.
    Progress(u64),
    /// The module's row: the last report of a child that concluded.
    Row(Box<Row>),
    /// The device faulted (a timeout, a lost device): what a user can do about it.
    Fault(String),
    /// The process passed `--memory-limit` and stops at once.
    Memory {
        /// Resident memory when it was seen, in bytes.
        rss: u64,
    },
}

/// Writes one report line to stdout (the pipe to the parent).
pub fn send(report: &Report) {
    let line = serde_json::to_string(report).expect("reports serialize");
    let mut out = std::io::stdout().lock();
    // The parent reads until the child ends; a write it cannot take means it is gone, and
    // then nobody is left to tell.
    let _ = writeln!(out, "{line}").and_then(|()| out.flush());
}

/// A child's progress, sent at most ten times a second (the parent's bar needs no more):
/// [`Throttle::add`] as points are evaluated, [`Throttle::flush`] before the row.
#[derive(Debug)]
pub struct Throttle {
    last: Mutex<Instant>,
    pending: Mutex<u64>,
}

impl Default for Throttle {
    fn default() -> Self {
        Throttle { last: Mutex::new(Instant::now()), pending: Mutex::new(0) }
    }
}

impl Throttle {
    /// `n` more points were evaluated.
    pub fn add(&self, n: u64) {
        let mut p = self.pending.lock().unwrap_or_else(|e| e.into_inner());
        *p += n;
        let mut t = self.last.lock().unwrap_or_else(|e| e.into_inner());
        if t.elapsed() > Duration::from_millis(100) {
            send(&Report::Progress(std::mem::take(&mut *p)));
            *t = Instant::now();
        }
    }

    /// Sends what is not sent yet.
    pub fn flush(&self) {
        let rest = std::mem::take(&mut *self.pending.lock().unwrap_or_else(|e| e.into_inner()));
        if rest > 0 {
            send(&Report::Progress(rest));
        }
    }
}

/// The environment variable by which a test makes one row's child crash as a driver would:
/// where it names a row (`INOISE_TEST_CRASH_ROW=<row name>`), the child checking that row
/// ends by SIGSEGV before it opens anything. It exists for the tests of the isolation
/// (crates/inoise-cli/tests/isolation_apis.rs), is read only in the `check-one` child and
/// changes nothing where it is unset.
pub const TEST_CRASH_ROW: &str = "INOISE_TEST_CRASH_ROW";

/// The environment variable by which a test makes one row's child hang as a driver would
/// where no timeout reaches: the child checking the row it names sleeps without a word, so
/// the parent's stall watchdog ([`Work::stall_limit`]) must end it. Like [`TEST_CRASH_ROW`], read
/// only in the `check-one` child, and nothing where it is unset.
pub const TEST_HANG_ROW: &str = "INOISE_TEST_HANG_ROW";

/// Ends this process by SIGSEGV (SIGABRT off Unix) where [`TEST_CRASH_ROW`] names `row`, or
/// hangs it where [`TEST_HANG_ROW`] does.
fn test_crash(row: &str) {
    if std::env::var_os(TEST_HANG_ROW).is_some_and(|v| v == row) {
        loop {
            std::thread::sleep(Duration::from_secs(3600));
        }
    }
    if std::env::var_os(TEST_CRASH_ROW).is_none_or(|v| v != row) {
        return;
    }
    #[cfg(unix)]
    // SAFETY: the default action of SIGSEGV ends the process; nothing runs after it.
    unsafe {
        libc::signal(libc::SIGSEGV, libc::SIG_DFL);
        libc::raise(libc::SIGSEGV);
    }
    std::process::abort();
}

/// The child: reads the work from stdin, checks the row, reports it.
pub fn run_child() -> Result<(), Failure> {
    let mut stdin = std::io::stdin().lock();
    let mut line = String::new();
    stdin.read_line(&mut line).map_err(Failure::from)?;
    let work: Work = serde_json::from_str(&line).context("inoise check-one: the job").map_err(Failure::input)?;
    let mut bytes = vec![0u8; work.words() * 4];
    stdin.read_exact(&mut bytes).context("inoise check-one: the module's words").map_err(Failure::input)?;
    // What a row makes the driver do is bounded, not what opening the device takes (a probe).
    if let Some(row) = work.row() {
        crate::limits::watch_memory(work.memory_limit(), |rss| send(&Report::Memory { rss }));
        test_crash(&row);
    }
    match work {
        Work::Vulkan(job) => vulkan_child(&job, &bytes),
        Work::Wgpu(task) => crate::webgpu::run_child(task),
        Work::Gl(task) => crate::gl::run_child(task),
    }
}

/// The child of a [`Job`]: `bytes` are the module's words.
fn vulkan_child(job: &Job, bytes: &[u8]) -> Result<(), Failure> {
    let ctx = inoise_vk::Context::new(&job.options()).map_err(Failure::device)?;
    let Some(mut m) = job.module.clone() else {
        crate::certify::print_notes(&ctx, "opening the device");
        send(&Report::Device(DeviceSummary::from(ctx.device_info())));
        return Ok(());
    };
    m.words = bytes.chunks_exact(4).map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]])).collect();
    let av: GpuAssisted = match job.validation {
        true => open_gpu_assisted(&job.options(), job.seed),
        false => Err("--no-validation".into()),
    };
    let corpora = Corpora::new(job.seed, job.points as usize);
    let throttle = Throttle::default();
    let row = match check_module(&ctx, &av, &m, &corpora, job.tolerance, &|n| throttle.add(n)) {
        Ok(row) => row,
        Err(e) => match (crate::report::not_supported(&e), out_of_resources(&e)) {
            (Some(limit), _) => Row::not_supported(&m.name, limit.to_string()),
            (None, Some(why)) => Row::not_checked(&m.name, why),
            (None, None) => {
                if let Some(fault) = ctx.fault() {
                    send(&Report::Fault(crate::fault_advice(fault)));
                }
                Row { out_of_bounds: OutOfBounds::find(&e), ..Row::failed(&m.name, format!("{e:#}")) }
            }
        },
    };
    throttle.flush();
    send(&Report::Row(Box::new(row)));
    Ok(())
}

/// Why the environment, not the module, stopped the check, where `e` says so: memory could
/// not be had (the allocator, the driver), which with a limited address space (`RLIMIT_AS`)
/// is the limit's doing.
fn out_of_resources(e: &anyhow::Error) -> Option<String> {
    let out_of_memory =
        e.chain().filter_map(|c| c.downcast_ref::<inoise_vk::Error>()).any(inoise_vk::Error::is_out_of_memory);
    out_of_memory.then(|| format!("out of memory: {e:#}{}", address_space_note()))
}

/// `; the address space is limited to N MiB (RLIMIT_AS) ...` where it is.
fn address_space_note() -> String {
    match crate::limits::address_space_limit() {
        Some(limit) => format!(
            "; the address space is limited to {} MiB (RLIMIT_AS, `ulimit -v`), which is the likely cause: \
             raise the limit (docs/CONFORMANCE.md, \"Address-space limits\")",
            limit >> 20
        ),
        None => String::new(),
    }
}

/// How a child ended: what it reported, its status and the end of its stderr.
struct Ended {
    row: Option<Row>,
    device: Option<DeviceSummary>,
    adapter: Option<(u32, usize)>,
    advice: Option<String>,
    memory: Option<u64>,
    /// The child sent nothing for this long and was killed ([`Work::stall_limit`]).
    stalled: Option<Duration>,
    status: ExitStatus,
    stderr: Vec<String>,
}

/// Runs `work` in a child process, with `words`. `progress` is told the points evaluated,
/// `echo` gets each line the child writes to stderr.
fn run(
    work: &Work,
    words: &[u32],
    progress: &dyn Fn(u64),
    echo: impl Fn(&str) + Send + Sync + 'static,
) -> anyhow::Result<Ended> {
    let echo = Arc::new(echo);
    let exe = std::env::current_exe().context("cannot find the inoise executable to check a module in")?;
    let mut child = Command::new(&exe)
        .arg("check-one")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .with_context(|| format!("cannot start {} check-one", exe.display()))?;
    let mut head = serde_json::to_string(work)?;
    head.push('\n');
    let mut input: Vec<u8> = head.into_bytes();
    input.extend(words.iter().flat_map(|w| w.to_le_bytes()));
    let mut stdin = child.stdin.take().expect("stdin is piped");
    // A child that dies early stops reading: how it ended says why, so a failed write here
    // is not reported itself.
    let writer = std::thread::spawn(move || {
        let _ = stdin.write_all(&input);
    });
    // Every line from the child, on either stream, is a sign of life; a child silent for
    // longer than the stall limit is killed, so a driver that hangs where no timeout reaches
    // (opening the device) cannot hang the run.
    let heard = Arc::new(Mutex::new(Instant::now()));
    let stall = Stall::watch(child.id(), work.stall_limit(), heard.clone());
    let tail = Arc::new(Mutex::new(Vec::<String>::new()));
    let stderr = child.stderr.take().expect("stderr is piped");
    let (kept, echo_err, heard_err) = (tail.clone(), echo.clone(), heard.clone());
    let echoer = std::thread::spawn(move || {
        for line in std::io::BufReader::new(stderr).lines().map_while(Result::ok) {
            *heard_err.lock().unwrap_or_else(|e| e.into_inner()) = Instant::now();
            echo_err(&line);
            let mut t = kept.lock().unwrap_or_else(|e| e.into_inner());
            t.push(line);
            if t.len() > 8 {
                t.remove(0);
            }
        }
    });
    let (mut row, mut device, mut adapter, mut advice, mut memory) = (None, None, None, None, None);
    let stdout = child.stdout.take().expect("stdout is piped");
    for line in std::io::BufReader::new(stdout).lines().map_while(Result::ok) {
        *heard.lock().unwrap_or_else(|e| e.into_inner()) = Instant::now();
        match serde_json::from_str::<Report>(&line) {
            Ok(Report::Progress(n)) => progress(n),
            Ok(Report::Device(d)) => device = Some(d),
            Ok(Report::Adapter { backends, index }) => adapter = Some((backends, index)),
            Ok(Report::Row(r)) => row = Some(*r),
            Ok(Report::Fault(a)) => advice = Some(a),
            Ok(Report::Memory { rss }) => memory = Some(rss),
            Err(_) => echo(&line),
        }
    }
    let status = child.wait().context("waiting for the checking process")?;
    let stalled = stall.stop();
    let _ = writer.join();
    let _ = echoer.join();
    let stderr = tail.lock().unwrap_or_else(|e| e.into_inner()).clone();
    Ok(Ended { row, device, adapter, advice, memory, stalled, status, stderr })
}

/// The watchdog of one child: kills it (SIGKILL) when nothing has been heard from it for
/// `limit`. Where there is no `kill` (not Unix) it only waits.
struct Stall {
    done: Arc<std::sync::atomic::AtomicBool>,
    killed: Arc<Mutex<Option<Duration>>>,
    thread: std::thread::JoinHandle<()>,
}

impl Stall {
    fn watch(pid: u32, limit: Duration, heard: Arc<Mutex<Instant>>) -> Stall {
        let done = Arc::new(std::sync::atomic::AtomicBool::new(false));
        let killed = Arc::new(Mutex::new(None));
        let (d, k) = (done.clone(), killed.clone());
        let thread = std::thread::spawn(move || {
            while !d.load(std::sync::atomic::Ordering::Acquire) {
                std::thread::sleep(Duration::from_millis(100));
                let silent = heard.lock().unwrap_or_else(|e| e.into_inner()).elapsed();
                if silent > limit && !d.load(std::sync::atomic::Ordering::Acquire) {
                    *k.lock().unwrap_or_else(|e| e.into_inner()) = Some(silent);
                    kill(pid);
                    return;
                }
            }
        });
        Stall { done, killed, thread }
    }

    /// Stops watching (the child has ended); how long it had been silent if it was killed.
    fn stop(self) -> Option<Duration> {
        self.done.store(true, std::sync::atomic::Ordering::Release);
        let _ = self.thread.join();
        *self.killed.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// Sends SIGKILL to the child `pid` (which has not been waited for, so the pid is its own).
#[cfg(unix)]
fn kill(pid: u32) {
    // SAFETY: kill(2) has no memory-safety preconditions.
    unsafe {
        libc::kill(pid as libc::pid_t, libc::SIGKILL);
    }
}

#[cfg(not(unix))]
fn kill(_pid: u32) {}

/// Checks `job` in a child process, with `words`. `progress` is told the points evaluated,
/// `echo` gets each line the child writes to stderr. Returns the row, and the advice to
/// print where the device faulted; an error only if the child could not be started.
pub fn check_in_child(
    job: &Job,
    words: &[u32],
    progress: &dyn Fn(u64),
    echo: impl Fn(&str) + Send + Sync + 'static,
) -> anyhow::Result<(Row, Option<String>)> {
    check_work(&Work::Vulkan(job.clone()), words, progress, echo)
}

/// Checks the row of `work` in a child process, with `words` (a Vulkan module's; none for
/// the other APIs), as [`check_in_child`] does.
pub fn check_work(
    work: &Work,
    words: &[u32],
    progress: &dyn Fn(u64),
    echo: impl Fn(&str) + Send + Sync + 'static,
) -> anyhow::Result<(Row, Option<String>)> {
    let ended = run(work, words, progress, echo)?;
    let advice = ended.advice.clone();
    let name = work.row().unwrap_or_else(|| "module".into());
    let row = match ended.stalled {
        Some(silent) => stalled(&name, silent, work.stall_limit()),
        None => outcome(&name, work.memory_limit(), ended.row, ended.memory, ended.status, &ended.stderr),
    };
    Ok((row, advice))
}

/// Opens the device of `job` in a child process and returns what it says about it: so the
/// process that runs the whole check never loads the driver, which under a small address
/// space crashed inside `vkCreateDevice`. The child's errors are the command's: the device
/// selector (exit 2), no driver or layer (exit 3); a crash is the environment's (3).
pub fn probe(job: &Job) -> Result<DeviceSummary, Failure> {
    let probe = Job { module: None, words: 0, ..job.clone() };
    probe_work(&Work::Vulkan(probe), "the Vulkan device").map(|p| p.device)
}

/// What a probe child reported.
#[derive(Debug)]
pub struct Probed {
    /// The device it opened.
    pub device: DeviceSummary,
    /// The wgpu adapter it selected, as [`Report::Adapter`] says: `(backends, index)`.
    pub adapter: Option<(u32, usize)>,
}

/// Runs the probe `work` (one without a row) in a child process and returns what it
/// reports, as [`probe`] does; `what` names what it opens (`the wgpu adapter`).
pub fn probe_work(work: &Work, what: &str) -> Result<Probed, Failure> {
    // The child's own error (from its `inoise: ` line on) comes back as this command's
    // error: not printed twice.
    let erred = std::sync::atomic::AtomicBool::new(false);
    let echo = move |line: &str| {
        if line.starts_with("inoise: ") {
            erred.store(true, std::sync::atomic::Ordering::Relaxed);
        }
        if !erred.load(std::sync::atomic::Ordering::Relaxed) {
            eprintln!("{line}")
        }
    };
    let ended = run(work, &[], &|_| {}, echo).map_err(|error| Failure { code: 3, error })?;
    if let Some(device) = ended.device {
        return Ok(Probed { device, adapter: ended.adapter });
    }
    if let Some(silent) = ended.stalled {
        let error = anyhow::anyhow!(
            "opening {what} did not finish: the process sent nothing for {:.0} s and was killed{}",
            silent.as_secs_f64(),
            address_space_note()
        );
        return Err(Failure { code: 3, error });
    }
    let said = last_message(&ended.stderr);
    let error = match (signal_of(ended.status), ended.status.code()) {
        (Some(sig), _) => {
            anyhow::anyhow!("opening {what} crashed the driver ({sig}){}", address_space_note())
        }
        (None, Some(code @ (2 | 3))) => return Err(Failure { code: code as u8, error: anyhow::anyhow!("{said}") }),
        (None, code) => anyhow::anyhow!("opening {what} failed (exit status {code:?}): {said}"),
    };
    Err(Failure { code: 3, error })
}

/// What the child said last as `inoise: ...` (its error, with the lines that follow it),
/// else its last line.
fn last_message(stderr: &[String]) -> String {
    match stderr.iter().rposition(|l| l.starts_with("inoise: ")) {
        Some(at) => stderr[at..].join("\n").trim_start_matches("inoise: ").to_string(),
        None => stderr.last().map_or("no message".to_string(), String::clone),
    }
}

/// The row `name` of a child killed after `silent` without a word, past `limit`
/// ([`Work::stall_limit`]): the environment's doing where the address space is limited
/// (`not checked`), else the driver hung where no timeout reaches (FAIL).
fn stalled(name: &str, silent: Duration, limit: Duration) -> Row {
    let why = format!(
        "the checking process sent nothing for {:.0} s, past {:.0} s (2 x (compile timeout + fence timeout) + {} s), \
         and was killed: the driver hung where no timeout reaches",
        silent.as_secs_f64(),
        limit.as_secs_f64(),
        STALL_MARGIN.as_secs()
    );
    match crate::limits::address_space_limit() {
        Some(_) => Row::not_checked(name, format!("{why}{}", address_space_note())),
        None => Row::failed(name, why),
    }
}

/// The row `name` of a child that ended with `status`, having reported `row` (or not) and
/// passed the memory bound of `memory_limit` bytes at `memory` bytes (or not); `stderr` is
/// the end of what it wrote there.
pub fn outcome(
    name: &str,
    memory_limit: u64,
    row: Option<Row>,
    memory: Option<u64>,
    status: ExitStatus,
    stderr: &[String],
) -> Row {
    if let Some(rss) = memory {
        return Row::failed(
            name,
            format!(
                "stopped at {} MiB of resident memory, past --memory-limit {} MiB, while the driver compiled or ran \
                 the module",
                rss >> 20,
                memory_limit >> 20
            ),
        );
    }
    let signal = signal_of(status);
    match (row, signal) {
        (Some(row), None) => row,
        // A crash is a bug wherever it happens: after the row too.
        (Some(row), Some(sig)) => {
            let why = format!("the checking process crashed at exit ({sig}) after its check");
            let error = row.error.as_ref().map_or(why.clone(), |e| format!("{e}; {why}"));
            Row { error: Some(error), ..row }
        }
        (None, Some(sig)) => match crate::limits::address_space_limit() {
            Some(_) => Row::not_checked(name, format!("the driver crashed ({sig}){}", address_space_note())),
            None => Row::failed(name, format!("the driver crashed: the checking process ended by {sig}")),
        },
        (None, None) => {
            let said = last_message(stderr).lines().next().unwrap_or_default().to_string();
            // Without a signal there is an exit code; `status` says so itself otherwise.
            let code = status.code().map_or_else(|| status.to_string(), |c| format!("exit status {c}"));
            match (status.code(), crate::limits::address_space_limit()) {
                // The environment (no device, no layer, no address space to open it).
                (Some(3), _) => Row::not_checked(name, said),
                // glibc ends a process that cannot set up a thread (`cannot allocate memory
                // for thread-local data`, status 127): with a limited address space, the
                // limit's doing.
                (_, Some(_)) => {
                    Row::not_checked(name, format!("the check ended with {code}: {said}{}", address_space_note()))
                }
                (_, None) => Row::failed(name, format!("the check ended with {code}: {said}")),
            }
        }
    }
}

/// `signal 11 (SIGSEGV)` where the process ended by a signal.
fn signal_of(status: ExitStatus) -> Option<String> {
    #[cfg(unix)]
    {
        let sig = std::os::unix::process::ExitStatusExt::signal(&status)?;
        let name = match sig {
            libc::SIGSEGV => " (SIGSEGV)",
            libc::SIGABRT => " (SIGABRT)",
            libc::SIGBUS => " (SIGBUS)",
            libc::SIGKILL => " (SIGKILL)",
            libc::SIGILL => " (SIGILL)",
            libc::SIGFPE => " (SIGFPE)",
            _ => "",
        };
        Some(format!("signal {sig}{name}"))
    }
    #[cfg(not(unix))]
    {
        let _ = status;
        None
    }
}

#[cfg(all(test, unix))]
mod tests {
    use std::os::unix::process::ExitStatusExt;

    use super::*;

    /// A child that exits without a row or a signal: its exit code is named as a number,
    /// with the last thing it said; the module's failure, or the environment's where the
    /// address space is limited (as it may be for the tests themselves).
    #[test]
    fn an_exit_without_a_row_names_the_code_and_the_message() {
        let said = ["cannot allocate memory for thread-local data: ABORT".to_string()];
        let row = outcome("noise_hash", 1 << 30, None, None, ExitStatus::from_raw(127 << 8), &said);
        let why = match crate::limits::address_space_limit() {
            None => row.error,
            Some(_) => row.not_checked,
        };
        let why = why.expect("a reason");
        assert!(
            why.starts_with(
                "the check ended with exit status 127: cannot allocate memory for thread-local data: ABORT"
            ),
            "{why}"
        );
    }
}
