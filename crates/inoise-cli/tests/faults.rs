//! The CLI under faults of its environment and its device: the layer variable, a kernel that
//! never ends, a memory bound, a small address space. Each case is a child process, since the
//! loader reads its variables and the kernel hangs a whole process.

mod common;

use common::{HEAVY_BODY, endless_module};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

/// Runs `cmd` to the end, or kills it after `limit`. The limit is a hang guard, far above
/// anything these commands need, not a timing assertion: a child still running then is stuck.
/// Its output is read while it runs, so a child that writes much cannot block on a full pipe.
fn run_guarded(mut cmd: Command, limit: Duration) -> Output {
    use std::io::Read as _;
    let mut child = cmd.stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("run inoise");
    let drain = |mut pipe: Box<dyn std::io::Read + Send>| {
        std::thread::spawn(move || {
            let mut out = Vec::new();
            let _ = pipe.read_to_end(&mut out);
            out
        })
    };
    let stdout = drain(Box::new(child.stdout.take().unwrap()));
    let stderr = drain(Box::new(child.stderr.take().unwrap()));
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait for inoise") {
            break status;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            let o = Output {
                status: child.wait().unwrap(),
                stdout: stdout.join().unwrap(),
                stderr: stderr.join().unwrap(),
            };
            panic!("inoise did not exit within {limit:?} (hang guard), killed:\n{}", text(&o));
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    Output { status, stdout: stdout.join().unwrap(), stderr: stderr.join().unwrap() }
}

fn inoise(args: &[&str]) -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_inoise"));
    cmd.args(args);
    cmd
}

/// The hang guard of every run here.
const GUARD: Duration = Duration::from_secs(120);

/// `VK_INSTANCE_LAYERS` makes the loader send a warning (type GENERAL, `Loader Message`)
/// through the validation messenger, for any value. It is a note on stderr, not a validation
/// message: the module passes, set to the validation layer, to a layer that does not exist,
/// or unset.
#[test]
fn any_instance_layers_value_leaves_a_clean_module_passing() {
    for value in [None, Some("VK_LAYER_KHRONOS_validation"), Some("VK_LAYER_INOISE_no_such_layer")] {
        let mut cmd = inoise(&["check", "--quiet", "--module", "noise_hash", "--points", "64"]);
        match value {
            Some(v) => cmd.env("VK_INSTANCE_LAYERS", v),
            None => cmd.env_remove("VK_INSTANCE_LAYERS"),
        };
        let o = run_guarded(cmd, GUARD);
        let (t, stdout) = (text(&o), String::from_utf8_lossy(&o.stdout));
        assert_eq!(o.status.code(), Some(0), "VK_INSTANCE_LAYERS={value:?}:\n{t}");
        assert!(stdout.trim_end().ends_with("1 passed, 0 failed"), "VK_INSTANCE_LAYERS={value:?}:\n{t}");
        if let Some(v) = value {
            let stderr = String::from_utf8_lossy(&o.stderr);
            assert!(stderr.contains("note: ") && stderr.contains(&format!("adding layers \"{v}\"")), "{t}");
        }
    }
}

/// The layer's best-practices checks (enabled through its own variable) are advice about the
/// API usage of the harness and the module's style, not findings about what it computes: a
/// shipped module still passes, and the advice is printed as notes.
#[test]
fn best_practices_advice_is_a_note_and_fails_no_module() {
    let mut cmd = inoise(&["check", "--quiet", "--module", "noise_hash", "--points", "64"]);
    cmd.env("VK_INSTANCE_LAYERS", "VK_LAYER_KHRONOS_validation")
        .env("VK_LAYER_ENABLES", "VK_VALIDATION_FEATURE_ENABLE_BEST_PRACTICES_EXT");
    let o = run_guarded(cmd, GUARD);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(0), "{t}");
    assert!(String::from_utf8_lossy(&o.stdout).trim_end().ends_with("1 passed, 0 failed"), "{t}");
    // The layer does give advice here (the debug-utils extension is for debugging, ...).
    assert!(t.contains("note: best practices (noise_hash): [Warning] UNASSIGNED-BestPractices-"), "{t}");
}

/// The error names the options a CLI user can change, and the command ends by itself (the
/// first run of a pipeline had --compile-timeout on top of --fence-timeout).
fn assert_stopped_by_the_timeout(o: &Output) {
    let t = text(o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("did not finish within --fence-timeout 1 s plus --compile-timeout 2 s")
            && stderr.contains("raise --fence-timeout"),
        "{t}"
    );
}

/// A kernel that never ends: `check` reports the module failed, names the timeout, and exits
/// by itself.
#[test]
fn a_kernel_that_never_ends_stops_check_at_the_fence_timeout() {
    let dir = tempfile::tempdir().unwrap();
    let spv = endless_module(dir.path());
    let args =
        ["check", "--quiet", "--module", spv.to_str().unwrap(), "--fence-timeout", "1", "--compile-timeout", "2"];
    let o = run_guarded(inoise(&args), GUARD);
    assert_stopped_by_the_timeout(&o);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("loop.spv") && stdout.contains("FAIL (element-wise chunk did not finish within 3s"),
        "{}",
        text(&o)
    );
}

/// `bench` runs the same kernel through the same context: the same end.
#[test]
fn a_kernel_that_never_ends_stops_bench_at_the_fence_timeout() {
    let dir = tempfile::tempdir().unwrap();
    let spv = endless_module(dir.path());
    let spv = spv.to_str().unwrap();
    let args = [
        "bench",
        "--quiet",
        "--no-cpu",
        "--n",
        "65536",
        "--module",
        spv,
        "--fence-timeout",
        "1",
        "--compile-timeout",
        "2",
    ];
    let o = run_guarded(inoise(&args), GUARD);
    assert_stopped_by_the_timeout(&o);
    assert!(String::from_utf8_lossy(&o.stderr).contains("module loop.spv"), "{}", text(&o));
}

/// A function with two signatures is two modules, each checked in a process of its own: the
/// first never ends and times out (under GPU-assisted validation, then in the full run), and
/// the second, Perlin's noise itself, is checked as if nothing had happened: its own
/// GPU-assisted run, its verdict `pass`.
#[test]
fn a_timeout_in_one_module_changes_nothing_for_the_next() {
    let dir = tempfile::tempdir().unwrap();
    // The loop ends only at a NaN pattern no corpus holds, which the compiler cannot know.
    let glsl = format!(
        "#include \"inoise.glsl\"\n{HEAVY_BODY}\
         float endless(vec3 p) {{ float acc = p.x; while (floatBitsToUint(p.x) != 0x7fc0deadu) {{ S4096 }} return acc; }}\n\
         float endless(ivec3 c, vec3 f) {{ return inoise_noise3_cell(c, f); }}\n"
    );
    let file = dir.path().join("endless.glsl");
    std::fs::write(&file, glsl).unwrap();
    let file = file.to_str().unwrap();
    let args =
        ["check", "--quiet", "--glsl", file, "--function", "endless", "--fence-timeout", "1", "--compile-timeout", "2"];
    let o = run_guarded(inoise(&args), GUARD);
    assert_stopped_by_the_timeout(&o);
    let (t, stdout) = (text(&o), String::from_utf8_lossy(&o.stdout));
    let row =
        |label: &str| stdout.lines().find(|l| l.starts_with(label)).unwrap_or_else(|| panic!("no row {label}: {t}"));
    assert!(row("endless (value) ").contains("FAIL (element-wise chunk did not finish"), "{t}");
    let cell = row("endless (cell) ");
    assert!(cell.trim_end().ends_with("  pass"), "the next module's own verdict, GPU-assisted run included: {t}");
    assert!(stdout.trim_end().ends_with("1 passed, 1 failed"), "{t}");
    assert!(String::from_utf8_lossy(&o.stderr).contains("module endless (value)"), "{t}");
}

/// `--memory-limit` bounds the resident memory of each module's check (here below what
/// lavapipe itself takes): the module fails with the bound named, and the run goes on to the
/// next, which meets the same bound.
#[test]
fn a_module_past_the_memory_limit_fails_and_the_run_goes_on() {
    let args = ["check", "--quiet", "--points", "64", "--memory-limit", "64", "--module", "noise_hash"];
    let o = run_guarded(inoise(&args), GUARD);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    assert!(t.contains("FAIL (stopped at") && t.contains("MiB of resident memory, past --memory-limit 64 MiB"), "{t}");
    assert!(String::from_utf8_lossy(&o.stdout).trim_end().ends_with("0 passed, 1 failed"), "{t}");
    // bench runs its modules in one process: it stops there, and says why.
    let o = run_guarded(inoise(&["bench", "--quiet", "--no-cpu", "--n", "65536", "--memory-limit", "64"]), GUARD);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    assert!(t.contains("inoise: stopped at") && t.contains("past --memory-limit 64 MiB"), "{t}");
}

/// Runs `args` with the address space limited to `mib` MiB (RLIMIT_AS, as `prlimit --as` or
/// `ulimit -v` would set it).
#[cfg(unix)]
fn with_address_space(mib: u64, args: &[&str]) -> Output {
    with_address_space_guarded(mib, args, GUARD)
}

/// The guard of a run whose child the stall watchdog may have to end: above its 170 s.
#[cfg(unix)]
const STALL_GUARD: Duration = Duration::from_secs(240);

/// [`with_address_space`] with the hang guard `guard`.
#[cfg(unix)]
fn with_address_space_guarded(mib: u64, args: &[&str], guard: Duration) -> Output {
    use std::os::unix::process::CommandExt;
    let mut cmd = inoise(args);
    let bytes = (mib << 20) as libc::rlim_t;
    // SAFETY: between fork and exec the closure calls only setrlimit, which is async-signal-safe.
    unsafe {
        cmd.pre_exec(move || {
            let limit = libc::rlimit { rlim_cur: bytes, rlim_max: bytes };
            if libc::setrlimit(libc::RLIMIT_AS, &limit) == 0 { Ok(()) } else { Err(std::io::Error::last_os_error()) }
        });
    }
    run_guarded(cmd, guard)
}

/// Under a small address space lavapipe cannot start (and under a somewhat larger one it
/// crashes inside the driver, docs/CONFORMANCE.md): the error names the limit, exit status 3
/// (the environment), and does not send the user to install a package they have.
#[cfg(unix)]
#[test]
fn a_small_address_space_is_named_with_exit_status_3() {
    for args in [&["check", "--quiet", "--module", "noise_hash", "--points", "64"][..], &["devices"]] {
        let o = with_address_space(160, args);
        let t = text(&o);
        assert_eq!(o.status.code(), Some(3), "{args:?}: {t}");
        assert!(t.contains("address space") && t.contains("limited to 160 MiB"), "{args:?}: {t}");
        assert!(t.contains("lavapipe needs more"), "{args:?}: {t}");
        assert!(!t.contains("mesa-vulkan-drivers"), "the driver is installed here: {args:?}: {t}");
    }
}

/// Between what lavapipe needs to start and what it needs to check a module, a limited
/// address space makes the driver crash (SIGSEGV, or an abort) or fail an allocation. The
/// driver runs only in child processes, so whatever happens there, the verdict is the
/// environment's: `not checked`, exit status 3, naming the limit; or, where the limit is
/// enough, a pass. Nor may the child hang until the stall watchdog kills it: the validation
/// layer's `std::bad_alloc` out of `vkCreateInstance` leaves the loader's lock held, and a
/// drop run by unwinding on into Rust (`vkDestroyDevice`) would wait on it for ever, which
/// `inoise_vk` prevents (its `loader` module).
#[cfg(unix)]
#[test]
fn any_address_space_limit_is_a_pass_or_the_environment_never_a_crash_or_a_fail() {
    for mib in [300, 500, 700, 900, 1100, 1300] {
        // Timeouts generous for noise_hash under load (its compilation takes well under a second
        // quiet), yet small enough that the parent's stall watchdog, 2 x (60 + 10) + 30 s =
        // 170 s, ends a child the driver hangs in within this test's guard (STALL_GUARD): a hang
        // is the environment here too, never a run that does not end.
        let args = ["check", "--quiet", "--module", "noise_hash", "--points", "64"];
        let o = with_address_space_guarded(
            mib,
            &[&args[..], &["--compile-timeout", "60", "--fence-timeout", "10"]].concat(),
            STALL_GUARD,
        );
        let t = text(&o);
        match o.status.code() {
            Some(0) => assert!(t.contains("1 passed, 0 failed"), "{mib} MiB: {t}"),
            Some(3) => assert!(t.contains(&format!("limited to {mib} MiB")), "{mib} MiB: {t}"),
            other => panic!("{mib} MiB: exit status {other:?} ({}):\n{t}", o.status),
        }
        assert!(!t.contains("FAIL") && !t.contains("crashed at exit"), "{mib} MiB: {t}");
        assert!(!t.contains("sent nothing for"), "{mib} MiB: the checking process hung:\n{t}");
    }
}

/// `eval --impl vk` goes through the same context. Its kernels are the shipped ones, which
/// end, so timeouts of 1 ms over a million points are only likely to fire: either the values
/// are all there, or the command stops naming the timeout that fired.
#[test]
fn eval_on_the_device_stops_at_the_fence_timeout_too() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("points.txt");
    let n = 1_000_000;
    std::fs::write(&input, "0.5 0.5 0.5\n".repeat(n)).unwrap();
    let input = input.to_str().unwrap();
    let args = ["eval", "--impl", "vk", "--fence-timeout", "0.001", "--compile-timeout", "0.001", "--input", input];
    let o = run_guarded(inoise(&args), GUARD);
    let stderr = String::from_utf8_lossy(&o.stderr);
    match o.status.code() {
        // noise(0.5, 0.5, 0.5) = -0.25 (Perlin's current code, docs/SPEC.md).
        Some(0) => assert!(String::from_utf8_lossy(&o.stdout).lines().filter(|l| *l == "-0.25").count() == n),
        Some(1) => assert!(
            stderr.contains("did not finish within --fence-timeout 0.001 s")
                || stderr.contains("creating the pipeline did not finish within --compile-timeout 0.001 s"),
            "{stderr}"
        ),
        c => panic!("exit status {c:?}: {stderr}"),
    }
}
