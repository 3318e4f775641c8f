//! Without any Vulkan driver, `Context::new` must say how to get one.
//!
//! Environment variables are process-wide and the loader reads them at
//! instance creation, so the check runs in a child copy of this test binary.

use std::process::Command;

const CHILD: &str = "INOISE_VK_NO_DEVICE_CHILD";

#[test]
fn no_driver_gives_actionable_error() {
    let out = Command::new(std::env::current_exe().expect("current exe"))
        .args(["--exact", "child_reports_error", "--ignored", "--nocapture", "--test-threads=1"])
        .env(CHILD, "1")
        .env("VK_DRIVER_FILES", "/nonexistent")
        .env("VK_ICD_FILENAMES", "/nonexistent")
        .output()
        .expect("spawn child test");
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "child failed:\n{text}");
    assert!(text.contains("mesa-vulkan-drivers"), "{text}");
}

#[test]
#[ignore = "run by no_driver_gives_actionable_error in a child process"]
fn child_reports_error() {
    if std::env::var_os(CHILD).is_none() {
        return;
    }
    let opts = inoise_vk::ContextOptions { validation: true, ..Default::default() };
    let err = inoise_vk::Context::new(&opts).expect_err("a context without drivers");
    println!("error: {err}");
    assert!(matches!(err, inoise_vk::Error::NoDevice { .. }), "{err}");
    let err = inoise_vk::list_devices().expect_err("devices without drivers");
    assert!(err.to_string().contains("mesa-vulkan-drivers"), "{err}");
}
