//! Every way a device command can end, run many times under load, ends by itself: with an
//! exit status, never a signal. After a device fault (a fence timeout, a lost device) the
//! driver may still be running the work in threads of its own; returning from `main` then ran
//! the C runtime's exit handlers under them, and most such runs died by SIGSEGV after their
//! last line (lavapipe's handler joined a thread in which LLVM was compiling the shader, with a
//! cold shader cache and two CPU-bound processes beside it). These runs recreate exactly that:
//! a fresh shader cache each, two busy threads, and `check` (whose module runs in a child
//! process), `bench` and `eval` (which fault in their own process).

mod common;

use std::process::{Command, Output};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

/// One way to end: the command, the exit status it must end with, and a line its output holds.
struct Ending {
    name: &'static str,
    args: Vec<String>,
    lose_device: bool,
    code: i32,
    says: &'static str,
}

#[test]
fn every_exit_path_ends_with_a_status_under_load() {
    let dir = tempfile::tempdir().unwrap();
    let layers = dir.path().join("layers");
    inoise_fault_layer::manifest(&layers).expect("the fault layer's manifest");
    let spv = common::endless_module(dir.path());
    let spv = spv.to_str().unwrap().to_string();
    let points = dir.path().join("points.txt");
    std::fs::write(&points, "0.5 0.5 0.5\n".repeat(100)).unwrap();
    let points = points.to_str().unwrap();
    let own = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let endings = [
        Ending {
            name: "check, normal",
            args: own(&["check", "--quiet", "--points", "64", "--module", "noise_hash"]),
            lose_device: false,
            code: 0,
            says: "1 passed, 0 failed",
        },
        // Timeouts short enough that the command ends while lavapipe still compiles the
        // kernel (it compiles at the first dispatch): pipeline creation or the first run,
        // with the layer (and its GPU-assisted run first) and without.
        Ending {
            name: "check, timeout",
            args: own(&["check", "--quiet", "--module", &spv, "--fence-timeout", "0.1", "--compile-timeout", "0.5"]),
            lose_device: false,
            code: 1,
            says: "did not finish within",
        },
        Ending {
            name: "check --no-validation, timeout",
            args: own(&[
                "check",
                "--quiet",
                "--no-validation",
                "--module",
                &spv,
                "--fence-timeout",
                "0.1",
                "--compile-timeout",
                "0.5",
            ]),
            lose_device: false,
            code: 1,
            says: "did not finish within",
        },
        Ending {
            name: "check, lost device",
            args: own(&["check", "--quiet", "--points", "64", "--module", "noise_hash"]),
            lose_device: true,
            code: 1,
            says: "the device was lost (VK_ERROR_DEVICE_LOST)",
        },
        Ending {
            name: "bench, timeout",
            args: own(&[
                "bench",
                "--quiet",
                "--no-cpu",
                "--n",
                "65536",
                "--module",
                &spv,
                "--fence-timeout",
                "0.1",
                "--compile-timeout",
                "0.5",
            ]),
            lose_device: false,
            code: 1,
            says: "did not finish within",
        },
        Ending {
            name: "eval, lost device",
            args: own(&["eval", "--impl", "vk", "--input", points]),
            lose_device: true,
            code: 1,
            says: "the device was lost (VK_ERROR_DEVICE_LOST)",
        },
    ];
    // Two busy threads for the whole test, beside whatever else runs.
    let stop = Arc::new(AtomicBool::new(false));
    let load: Vec<_> = (0..2)
        .map(|_| {
            let stop = stop.clone();
            std::thread::spawn(move || {
                let mut x = 1u64;
                while !stop.load(Ordering::Relaxed) {
                    x = x.wrapping_mul(6364136223846793005).wrapping_add(1);
                    std::hint::black_box(x);
                }
            })
        })
        .collect();
    // Each ending RUNS times, three runs at a time: with the busy threads, about the load
    // under which the runs crashed (7 of 36 timeout runs without `inoise_vk::exit`).
    const RUNS: usize = 8;
    let jobs =
        std::sync::Mutex::new((0..RUNS).flat_map(|run| endings.iter().map(move |e| (e, run))).collect::<Vec<_>>());
    let bad = std::sync::Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..3 {
            s.spawn(|| {
                while let Some((p, run)) = jobs.lock().unwrap().pop() {
                    // A fresh shader cache: the driver compiles while the command ends.
                    let cache = tempfile::tempdir().unwrap();
                    let mut cmd = Command::new(env!("CARGO_BIN_EXE_inoise"));
                    cmd.args(&p.args).env("XDG_CACHE_HOME", cache.path());
                    if p.lose_device {
                        cmd.env("VK_ADD_LAYER_PATH", &layers)
                            .env("VK_INSTANCE_LAYERS", inoise_fault_layer::LAYER_NAME)
                            .env(inoise_fault_layer::LOSE_AT_VAR, "1");
                    }
                    let o = cmd.output().expect("run inoise");
                    let t = text(&o);
                    // A checking child that crashed at exit shows in its module's row.
                    if o.status.code() != Some(p.code) || t.contains("crashed") || !t.contains(p.says) {
                        bad.lock().unwrap().push(format!("{} (run {run}): {}\n{t}", p.name, o.status));
                    }
                }
            });
        }
    });
    let bad = bad.into_inner().unwrap();
    stop.store(true, Ordering::Relaxed);
    for l in load {
        l.join().unwrap();
    }
    assert!(
        bad.is_empty(),
        "{} of {} runs did not end as they should:\n{}",
        bad.len(),
        RUNS * endings.len(),
        bad.join("\n")
    );
}
