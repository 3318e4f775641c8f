//! A `--device` that matches nothing is bad input, exit status 2, for every device command
//! alike.

use std::io::Write as _;
use std::process::{Command, Stdio};

#[test]
fn a_device_that_matches_nothing_is_exit_status_2_everywhere() {
    let commands: [&[&str]; 4] = [
        &["check", "--module", "noise_hash", "--points", "64"],
        &["bench", "--n", "1024", "--no-cpu"],
        &["paper", "--size", "16", "--samples", "10000"],
        &["eval", "--impl", "vk"],
    ];
    let dir = tempfile::tempdir().unwrap();
    for args in commands {
        let mut child = Command::new(env!("CARGO_BIN_EXE_inoise"))
            .args(args)
            .args(["--device", "no-such-device"])
            .current_dir(dir.path())
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("run inoise");
        // eval reads points: give it one, so only the device can be what is refused.
        let _ = child.stdin.take().unwrap().write_all(b"0.5 0.5 0.5\n");
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "inoise {args:?} --device no-such-device: {stderr}");
        assert!(stderr.contains("no Vulkan device matches"), "inoise {args:?}: {stderr}");
    }
}
