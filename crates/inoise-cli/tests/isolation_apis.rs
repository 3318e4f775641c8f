//! `inoise check --api wgpu` and `--api gl` check each row in a child process of its own, as
//! `--api vulkan` does: a child that crashes ends its own row alone. The crash is made by the
//! test-only environment variable `INOISE_TEST_CRASH_ROW` (`inoise_cli::isolate::TEST_CRASH_ROW`),
//! which the `check-one` child alone reads: the child whose row it names ends by SIGSEGV, as a
//! driver crashing would end it. The other rows' counts follow from the corpora's definition
//! (6 golden points + 8 corpora of `--points` each; the cell corpus adds `--points` more) and
//! each kind's outputs. Without lavapipe or Mesa's EGL the checks fail and say how to get them.

use std::process::{Command, Output};

const POINTS: u64 = 200;

/// Points of a row: 6 golden points and 8 corpora, and the cell corpus for a cell kernel.
fn points(cell: bool) -> u64 {
    6 + 8 * POINTS + if cell { POINTS } else { 0 }
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

/// `inoise check ARGS --quiet --points 200 --json F` with `row`'s child made to crash: the
/// output and the JSON.
fn check_crashing(args: &[&str], row: &str) -> (Output, serde_json::Value) {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("check.json");
    let o = Command::new(env!("CARGO_BIN_EXE_inoise"))
        .args(["check", "--quiet", "--points", &POINTS.to_string()])
        .args(args)
        .arg("--json")
        .arg(&json)
        .env(inoise_cli::isolate::TEST_CRASH_ROW, row)
        .output()
        .expect("the inoise binary runs");
    assert_ne!(
        o.status.code(),
        Some(3),
        "no device here: `cargo xtask setup` installs lavapipe and Mesa's EGL and GL drivers\n{}",
        text(&o)
    );
    let v = std::fs::read(&json).unwrap_or_else(|e| panic!("no JSON ({e}): {}", text(&o)));
    (o, serde_json::from_slice(&v).unwrap())
}

const CRASHED: &str = "FAIL (the driver crashed: the checking process ended by signal 11 (SIGSEGV))";

/// Asserts that the JSON's rows are `want` in order, that `crashed` failed saying how its
/// child ended, and that every other row passed on all its points with `outputs(name)` values
/// each, every one exact.
fn assert_rows(json: &serde_json::Value, want: &[String], crashed: &str, outputs: impl Fn(&str) -> (u64, bool)) {
    let rows = json["modules"].as_array().unwrap();
    let names: Vec<&str> = rows.iter().map(|r| r["module"].as_str().unwrap()).collect();
    assert_eq!(names, want, "{json}");
    for r in rows {
        let name = r["module"].as_str().unwrap();
        let verdict = r["verdict"].as_str().unwrap();
        if name == crashed {
            assert_eq!(verdict, CRASHED, "{r}");
            assert_eq!(r["passed"], false, "{r}");
            assert_eq!(r["points"], 0, "{r}");
            continue;
        }
        let (outs, cell) = outputs(name.split(" (").next().unwrap());
        let n = points(cell);
        assert_eq!(r["passed"], true, "{name}: {r}");
        assert!(verdict.starts_with("pass"), "{name}: {verdict}");
        assert_eq!(r["points"], n, "{name}: {r}");
        assert_eq!(r["values"], n * outs, "{name}: {r}");
        assert_eq!(r["exact"], n * outs, "{name}: {r}");
    }
    assert_eq!(json["failed"], 1, "{json}");
}

/// Values a point of each WebGPU-core kernel, and whether it reads the cell corpus.
fn wgpu_outputs(name: &str) -> (u64, bool) {
    match name {
        "noise_grad" | "noise_grad_buffer" | "classic_grad" => (4, false),
        "noise_cell" => (1, true),
        "noise_cell_grad" => (4, true),
        "noise2_grad" | "noise2_grad_buffer" => (3, false),
        _ => (1, false),
    }
}

#[test]
fn a_wgpu_kernel_whose_child_crashes_fails_alone_and_the_run_goes_on() {
    let (o, json) = check_crashing(&["--api", "wgpu", "--backend", "vulkan"], "noise_grad");
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(stdout.matches("device: ").count(), 1, "{stdout}");
    assert!(stdout.starts_with("device: "), "{stdout}");
    let line = stdout.lines().find(|l| l.starts_with("noise_grad ")).unwrap();
    assert!(line.ends_with(CRASHED), "{line}");
    // The kernels after the crashed one ran, in fresh processes, and passed.
    let want: Vec<String> = [
        "noise_hash",
        "noise_hash_buffer",
        "noise_expanded",
        "noise_expanded_buffer",
        "noise_grad",
        "noise_grad_buffer",
        "noise_cell",
        "noise_cell_grad",
        "noise_periodic",
        "classic",
        "classic_grad",
        "noise2",
        "noise2_buffer",
        "noise2_grad",
        "noise2_grad_buffer",
    ]
    .map(String::from)
    .to_vec();
    assert_rows(&json, &want, "noise_grad", wgpu_outputs);
    assert!(stdout.trim_end().ends_with("14 passed, 1 failed"), "{stdout}");
}

#[test]
fn a_users_wgsl_function_whose_child_crashes_is_a_fail_that_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("f.wgsl");
    std::fs::write(&file, "fn f(p: vec3<f32>) -> f32 { return inoise_noise3(p); }\n").unwrap();
    let args = ["--wgsl", file.to_str().unwrap(), "--function", "f", "--backend", "vulkan"];
    let (o, json) = check_crashing(&args, "f (value)");
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert_rows(&json, &["f (value)".to_string()], "f (value)", |_| (1, false));
}

#[test]
fn a_gl_row_whose_child_crashes_fails_alone_and_the_run_goes_on() {
    let crashed = "noise_grad (ES 3.10 compute)";
    let (o, json) = check_crashing(&["--api", "gl", "--module", "noise_grad"], crashed);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(stdout.matches("device: ").count(), 1, "{stdout}");
    let line = stdout.lines().find(|l| l.starts_with(crashed)).unwrap();
    assert!(line.ends_with(CRASHED), "{line}");
    let want: Vec<String> = ["GL 4.30", "ES 3.10", "ES 3.20"].map(|l| format!("noise_grad ({l} compute)")).to_vec();
    assert_rows(&json, &want, crashed, |_| (4, false));
    assert!(stdout.trim_end().ends_with("2 passed, 1 failed"), "{stdout}");
}

/// A child that hangs without a word where no timeout reaches (the test-only
/// `INOISE_TEST_HANG_ROW`) is killed by the parent once it has been silent past the stall
/// limit, 2 x (--compile-timeout + --fence-timeout) + 30 s = 34 s here: its row fails saying
/// so, and the command ends with exit status 1 instead of waiting forever.
#[test]
fn a_child_that_hangs_silently_is_killed_and_the_run_goes_on() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("check.json");
    let start = std::time::Instant::now();
    let o = Command::new(env!("CARGO_BIN_EXE_inoise"))
        .args(["check", "--quiet", "--points", "64", "--compile-timeout", "1", "--fence-timeout", "1"])
        .args(["--module", "noise_hash", "--json"])
        .arg(&json)
        .env(inoise_cli::isolate::TEST_HANG_ROW, "noise_hash")
        .output()
        .expect("the inoise binary runs");
    let waited = start.elapsed();
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let verdict = v["modules"][0]["verdict"].as_str().unwrap();
    assert!(verdict.starts_with("FAIL (the checking process sent nothing for 3"), "{verdict}");
    assert!(verdict.contains("past 34 s") && verdict.contains("was killed"), "{verdict}");
    assert!(waited.as_secs() >= 34, "killed before the stall limit: {waited:?}");
}
