//! Every file `inoise check` reads from a user is bounded, and every module reaches the
//! driver only after `spirv-val`, whatever named it: special files and oversized files are
//! refused before they are read, a manifest's modules are validated like `--module`'s, and a
//! tool that misbehaves is an error, not a silent pass. Cases run the real binary, under a
//! hang guard where a regression would block.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

/// Runs `inoise args` with `env`, killed after a minute (a hang guard, not a timing
/// assertion: each case here ends in well under a second when it works).
fn inoise_env(args: &[&str], env: &[(&str, &std::ffi::OsStr)]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_inoise"))
        .args(args)
        .envs(env.iter().copied())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run inoise");
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            panic!("inoise {args:?} did not exit within 60 s (hang guard)");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn inoise(args: &[&str]) -> Output {
    inoise_env(args, &[])
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A FIFO at `path` (no writer ever opens it).
#[cfg(unix)]
fn fifo(path: &Path) {
    let c = std::ffi::CString::new(path.to_str().unwrap()).unwrap();
    // SAFETY: mkfifo reads the path it is given.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0, "mkfifo {}", path.display());
}

#[cfg(unix)]
#[test]
fn special_files_are_refused_before_they_are_read() {
    let dir = tempfile::tempdir().unwrap();
    let pipe = dir.path().join("module.spv");
    fifo(&pipe);
    let cases: [(&[&str], &str); 4] = [
        (&["check", "--module", pipe.to_str().unwrap()], "is a FIFO, not a regular file"),
        (&["check", "--glsl", "/dev/zero", "--function", "f"], "is a device, not a regular file"),
        (&["check", "--manifest", "/dev/zero"], "is a device, not a regular file"),
        (&["check", "--glsl", dir.path().to_str().unwrap(), "--function", "f"], "is a directory, not a regular file"),
    ];
    for (args, why) in cases {
        let o = inoise(args);
        let t = text(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {t}");
        assert!(t.contains(why), "{args:?}: {t}");
    }
}

#[test]
fn files_past_the_size_bounds_are_refused_unread() {
    let dir = tempfile::tempdir().unwrap();
    // Sparse: no disk is used, and reading one would take the whole bound.
    let big = |name: &str, len: u64| {
        let path = dir.path().join(name);
        std::fs::File::create(&path).unwrap().set_len(len).unwrap();
        path
    };
    let spv = big("big.spv", (64 << 20) + 4);
    let glsl = big("big.glsl", (16 << 20) + 1);
    let o = inoise(&["check", "--module", spv.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("more than the 64 MiB read from one file"), "{}", text(&o));
    let o = inoise(&["check", "--glsl", glsl.to_str().unwrap(), "--function", "f"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("more than the 16 MiB read from one file"), "{}", text(&o));
}

/// A manifest names modules by file: each is validated as `--module` would be. A truncated
/// module and one of random words (with the manifest's sha256 made to match, so only the
/// validation can refuse them) and one whose words say another interface than the record.
#[test]
fn a_manifests_modules_pass_spirv_val_and_their_recorded_layout_first() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("spirv")).unwrap();
    let shipped: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root().join("spirv/manifest.json")).unwrap()).unwrap();
    let entry = |name: &str| shipped["modules"].as_array().unwrap().iter().find(|m| m["name"] == name).unwrap().clone();
    let words = |name: &str| std::fs::read(root().join(format!("spirv/{name}.spv"))).unwrap();
    let hash = std::fs::read(root().join("spirv/noise_hash.spv")).unwrap();
    let mut random = hash[..20].to_vec();
    let mut x = 0x2545_f491_4f6c_dd1du64;
    random.extend((0..4000).map(|_| {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        x as u8
    }));
    let cases: [(&str, Vec<u8>, &str); 3] = [
        ("truncated", hash[..hash.len() / 2 / 4 * 4].to_vec(), "spirv-val rejects the module"),
        ("random words after the header", random, "spirv-val rejects the module"),
        // noise_grad's words under noise_hash's record: valid SPIR-V, another output stride.
        ("another module's words", words("noise_grad"), "not the module the manifest describes as noise_hash"),
    ];
    for (what, bytes, why) in cases {
        let mut e = entry("noise_hash");
        std::fs::write(dir.path().join("spirv/noise_hash.spv"), &bytes).unwrap();
        e["size"] = bytes.len().into();
        e["sha256"] = inoise_reflect::manifest::sha256_hex(&bytes).into();
        let mut m = shipped.clone();
        m["modules"] = serde_json::json!([e]);
        let path = dir.path().join("spirv/manifest.json");
        std::fs::write(&path, serde_json::to_string(&m).unwrap()).unwrap();
        let o = inoise(&["check", "--quiet", "--manifest", path.to_str().unwrap()]);
        let t = text(&o);
        assert_eq!(o.status.code(), Some(2), "{what}: {t}");
        assert!(t.contains(why), "{what}: {t}");
    }
}

/// A `spirv-val` that exits 0 before reading the module (a broken tool) must not make the
/// broken pipe look like a closed stdout, which ends a command quietly with status 0.
#[cfg(unix)]
#[test]
fn a_tool_that_stops_reading_is_an_error_not_a_quiet_success() {
    use std::os::unix::fs::PermissionsExt as _;
    let dir = tempfile::tempdir().unwrap();
    let tool = dir.path().join("spirv-val");
    // It closes its input at once, so the module cannot be written to it, and then says yes.
    std::fs::write(&tool, "#!/bin/sh\nexec 0<&-\nsleep 0.3\nexit 0\n").unwrap();
    std::fs::set_permissions(&tool, std::fs::Permissions::from_mode(0o755)).unwrap();
    // A module larger than a pipe's buffer (64 KiB), so that its write cannot complete before
    // the tool has closed its end: the header of a shipped module, then zero words.
    let mut bytes = std::fs::read(root().join("spirv/classic.spv")).unwrap()[..20].to_vec();
    bytes.resize(1 << 20, 0);
    let module = dir.path().join("big.spv");
    std::fs::write(&module, bytes).unwrap();
    let path = format!("{}:{}", dir.path().display(), std::env::var("PATH").unwrap_or_default());
    let o = inoise_env(&["check", "--quiet", "--module", module.to_str().unwrap()], &[("PATH", path.as_ref())]);
    let t = text(&o);
    assert_ne!(o.status.code(), Some(0), "{t}");
    assert!(t.contains("spirv-val exited with status 0 without reading all of its input"), "{t}");
}
