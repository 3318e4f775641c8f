//! Limits of `inoise check`, `bench` and `paper` as a user meets them, through a child
//! process: memory bounded by the chunk rather than the number of points, `--json` and
//! `--out` paths refused before the run (and nothing left behind by a failed run), and
//! options that do not apply refused with the reason (exit 2).

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn inoise(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_inoise")).args(args).output().expect("run inoise")
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

/// The name of the first shipped module of `kind` (the tests name no module themselves).
fn first(kind: inoise_shaders::Kind) -> &'static str {
    inoise_shaders::MODULES.iter().find(|m| m.kind == kind).expect("a shipped module of that kind").name
}

fn noise() -> &'static str {
    first(inoise_shaders::Kind::Point(inoise_shaders::PointFn::Noise))
}

/// A fresh path in the temporary directory, nothing there yet.
fn temp(name: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("inoise-limits-{}-{name}", std::process::id()));
    assert!(!p.exists(), "{}", p.display());
    p
}

/// Exit status 2 and a line naming `why`.
fn refused(args: &[&str], why: &str) {
    let o = inoise(args);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o));
    assert!(text(&o).contains(why), "{args:?}: {}", text(&o));
}

/// Runs `args`, returning the child's exit status and its peak resident set size in bytes
/// (`ru_maxrss` of wait4(2), in KiB on Linux). A watchdog kills a child still running after
/// 20 minutes, so a hang fails the test instead of stalling it; it is not a time limit on
/// the work (the run takes about ten seconds here).
#[allow(clippy::zombie_processes, reason = "the child is reaped by wait4, which also gives its rusage")]
fn peak_rss(args: &[&str]) -> (Option<i32>, u64) {
    let child = Command::new(env!("CARGO_BIN_EXE_inoise"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("run inoise");
    let pid = child.id() as libc::pid_t;
    let done = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let watchdog = {
        let done = done.clone();
        std::thread::spawn(move || {
            for _ in 0..1200 {
                std::thread::sleep(std::time::Duration::from_secs(1));
                if done.load(std::sync::atomic::Ordering::SeqCst) {
                    return;
                }
            }
            // SAFETY: kill(2) on our own child, which has not been waited for (so its pid is
            // not reused).
            unsafe { libc::kill(pid, libc::SIGKILL) };
        })
    };
    let mut status = 0;
    // SAFETY: a zeroed rusage is a valid value of the plain C struct; wait4 fills it.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: `pid` is our child; `status` and `usage` outlive the call.
    let r = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    done.store(true, std::sync::atomic::Ordering::SeqCst);
    watchdog.join().unwrap();
    assert_eq!(r, pid, "wait4: {}", std::io::Error::last_os_error());
    let code = libc::WIFEXITED(status).then(|| libc::WEXITSTATUS(status));
    (code, usage.ru_maxrss as u64 * 1024)
}

/// `check` takes its corpora a chunk at a time. Built whole, they would make it peak at 1.6 GB
/// at 2,000,000 points a corpus (1.08 GB at 1,000,000 and 7.6 GB at 10,000,000, about 760
/// bytes a point). Streamed, the peak is the
/// process's base (the Vulkan loader, lavapipe, the validation layer) plus one chunk: 107 MB
/// at 2M, 108 MB at 1M, the same at 10M (`/usr/bin/time -v`, lavapipe). 400 MB leaves
/// room for other driver and layer versions and still fails a check that holds even a fifth
/// of its 16,000,006 points at today's 760 bytes each.
#[test]
fn check_memory_does_not_grow_with_the_points() {
    let (code, rss) = peak_rss(&["check", "--quiet", "--points", "2000000", "--module", noise()]);
    assert_eq!(code, Some(0));
    assert!(rss < 400 << 20, "peak RSS {} MB", rss >> 20);
}

#[test]
fn an_unwritable_json_path_is_refused_before_the_run() {
    let missing = temp("no-such-dir").join("out.json");
    let path = missing.to_str().unwrap();
    for args in [
        &["check", "--quiet", "--points", "10", "--module", noise(), "--json", path][..],
        &["bench", "--quiet", "--n", "1024", "--repeat", "1", "--no-cpu", "--module", noise(), "--json", path],
    ] {
        let o = inoise(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o));
        assert!(text(&o).contains("--json") && text(&o).contains(path), "{}", text(&o));
        // Refused before the device is opened: nothing was run, no table printed.
        assert!(o.stdout.is_empty(), "{}", text(&o));
    }
    // A directory is not a file to write either.
    let dir = std::env::temp_dir();
    refused(&["check", "--quiet", "--module", noise(), "--json", dir.to_str().unwrap()], "--json");
}

#[test]
fn a_json_file_is_written_at_the_end_and_a_failed_run_leaves_none() {
    let json = temp("ok.json");
    let p = json.to_str().unwrap();
    let o = inoise(&["bench", "--quiet", "--n", "1024", "--repeat", "1", "--no-cpu", "--module", noise(), "--json", p]);
    assert!(o.status.success(), "{}", text(&o));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["n"], 1024);
    assert_eq!(v["results"][0]["name"], noise());
    // A shorter result replaces a longer one whole (the file is truncated when written).
    std::fs::write(&json, " ".repeat(100_000)).unwrap();
    let o = inoise(&["check", "--quiet", "--points", "10", "--module", noise(), "--json", p]);
    assert!(o.status.success(), "{}", text(&o));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["passed"], 1);
    std::fs::remove_file(&json).unwrap();
    // A reader that goes away after the first line (`| head -1`): exit 0, and the file,
    // written before the table, is there.
    let mut child = Command::new(env!("CARGO_BIN_EXE_inoise"))
        .args(["check", "--quiet", "--module", noise(), "--json", p])
        .stdout(Stdio::piped())
        .spawn()
        .expect("run inoise");
    let mut first = String::new();
    std::io::BufRead::read_line(&mut std::io::BufReader::new(child.stdout.take().unwrap()), &mut first).unwrap();
    assert!(first.starts_with("device: "), "{first}");
    assert!(child.wait().unwrap().success());
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["modules"][0]["points"], 160_006);
    std::fs::remove_file(&json).unwrap();
    // The device cannot be opened: the file this run created is gone again.
    let o = inoise(&["check", "--quiet", "--module", noise(), "--device", "no such device", "--json", p]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(!json.exists());
}

/// A run of `paper` that fails makes no `--out` directory, and one that cannot make it is
/// refused before any work.
#[test]
fn paper_leaves_no_directory_when_it_fails() {
    let out = temp("paper").join("sub");
    let o = inoise(&["paper", "--quiet", "--device", "no such device", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(!out.parent().unwrap().exists(), "{} was created", out.display());

    let file = temp("file");
    std::fs::write(&file, "").unwrap();
    let under = file.join("figures");
    refused(&["paper", "--quiet", "--impl", "f32", "--out", under.to_str().unwrap()], "is not a directory");
    std::fs::remove_file(&file).unwrap();

    let made = temp("made").join("a/b");
    let o = inoise(&[
        "paper",
        "--quiet",
        "--impl",
        "f32",
        "--size",
        "16",
        "--samples",
        "10000",
        "--out",
        made.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let names = |d: &Path| {
        let mut v: Vec<String> =
            std::fs::read_dir(d).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
        v.sort();
        v
    };
    assert_eq!(names(&made), ["fig1a.png", "fig1b.png", "fig2a.png", "fig2b.png"]);
    std::fs::remove_dir_all(made.parent().unwrap().parent().unwrap()).unwrap();
}

/// Every option that does not apply to the run is a usage error with the reason.
#[test]
fn options_that_do_not_apply_are_refused() {
    use inoise_shaders::{Figure, GridFn, Kind};
    let grid = first(Kind::Grid(GridFn::Noise));
    let fractal = first(Kind::Grid(GridFn::Fractal));
    let fig2 = first(Kind::Figure(Figure::Fig2));
    // paper --impl f32 renders on the CPU: no device to choose or wait for.
    refused(&["paper", "--impl", "f32", "--device", "0"], "--device does not apply with --impl f32");
    refused(&["paper", "--impl", "f32", "--fence-timeout", "5"], "--fence-timeout does not apply with --impl f32");
    // Grid and figure kernels walk fixed images: no corpus to size or seed.
    for m in [grid, fractal, fig2] {
        refused(&["check", "--module", m, "--points", "100"], "--points does not apply");
        refused(&["check", "--module", m, "--seed", "3"], "--seed does not apply");
    }
    refused(&["check", "--module", grid, "--tolerance", "contracted"], "no contracted bound");
    // --manifest names modules by name: a .spv file or --glsl has none to look up.
    let spv = format!("{}/../../spirv/{}.spv", env!("CARGO_MANIFEST_DIR"), noise());
    let manifest = format!("{}/../../spirv/manifest.json", env!("CARGO_MANIFEST_DIR"));
    refused(&["check", "--module", &spv, "--manifest", &manifest], "--manifest");
    refused(&["bench", "--module", &spv, "--manifest", &manifest], "--manifest");
    let glsl = temp("f.glsl");
    std::fs::write(&glsl, "float f(vec3 p) { return p.x; }\n").unwrap();
    let o = inoise(&["check", "--glsl", glsl.to_str().unwrap(), "--function", "f", "--manifest", &manifest]);
    std::fs::remove_file(&glsl).unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("--manifest"), "{}", text(&o));
    // bench times per-point noise: a figure or a fractal grid has no timing loop.
    refused(&["bench", "--module", fig2], "no timing loop");
    refused(&["bench", "--module", fractal], "no timing loop");
}
