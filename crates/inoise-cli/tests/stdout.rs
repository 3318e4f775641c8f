//! Standard output that cannot be written: a reader that went away ends the command quietly
//! with exit status 0; a full device is exit status 3 with the reason. Never a panic (101).

use std::process::{Command, Stdio};

fn inoise() -> Command {
    Command::new(env!("CARGO_BIN_EXE_inoise"))
}

/// Runs with stdout a pipe whose read end is closed before the child writes anything.
fn with_closed_pipe(args: &[String]) -> (Option<i32>, String) {
    let mut child = inoise().args(args).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("run inoise");
    drop(child.stdout.take());
    let out = child.wait_with_output().expect("wait");
    (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
}

fn with_full_disk(args: &[String]) -> (Option<i32>, String) {
    let full = std::fs::OpenOptions::new().write(true).open("/dev/full").expect("/dev/full");
    let out = inoise().args(args).stdout(full).output().expect("run inoise");
    (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
}

/// One invocation of each command that writes to stdout, with its own scratch directory.
fn commands(dir: &std::path::Path) -> Vec<Vec<String>> {
    let points = dir.join("points.txt");
    std::fs::write(&points, "0.5 0.25 0.125\n".repeat(1000)).unwrap();
    let out = dir.join("figures");
    let tile = dir.join("tile.png");
    let s = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    vec![
        s(&["devices"]),
        s(&["check", "--module", "noise_hash", "--points", "64", "--quiet"]),
        s(&["eval", "--input", points.to_str().unwrap()]),
        s(&[
            "paper",
            "--impl",
            "f32",
            "--figure",
            "1",
            "--size",
            "16",
            "--samples",
            "10000",
            "--out",
            out.to_str().unwrap(),
        ]),
        s(&["bake", "--size", "32", "--period", "4", "--quiet", "--out", tile.to_str().unwrap()]),
    ]
}

#[test]
fn a_closed_pipe_ends_every_command_quietly() {
    let dir = tempfile::tempdir().unwrap();
    for args in commands(dir.path()) {
        let (code, stderr) = with_closed_pipe(&args);
        assert_eq!(code, Some(0), "inoise {args:?} | (closed): {stderr}");
        assert!(!stderr.contains("panicked"), "inoise {args:?}: {stderr}");
    }
}

#[test]
fn a_full_stdout_is_exit_status_3_with_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    for args in commands(dir.path()) {
        let (code, stderr) = with_full_disk(&args);
        assert_eq!(code, Some(3), "inoise {args:?} > /dev/full: {stderr}");
        assert!(stderr.contains("cannot write to standard output"), "inoise {args:?}: {stderr}");
        assert!(stderr.contains("No space left on device"), "inoise {args:?}: {stderr}");
    }
}
