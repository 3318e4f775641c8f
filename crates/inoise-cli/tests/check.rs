//! `inoise check` and `inoise devices` end to end on the default Vulkan device.

use std::process::{Command, Output};

fn inoise(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_inoise")).args(args).output().expect("run inoise")
}

/// The name of the first shipped module of `kind` (the tests name no module themselves).
fn first(kind: inoise_shaders::Kind) -> &'static str {
    inoise_shaders::MODULES.iter().find(|m| m.kind == kind).expect("a shipped module of that kind").name
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

#[test]
fn check_prints_a_row_per_module_and_the_count_line() {
    let json = std::env::temp_dir().join(format!("inoise-check-{}.json", std::process::id()));
    let grad = first(inoise_shaders::Kind::Point(inoise_shaders::PointFn::NoiseGrad));
    let o = inoise(&["check", "--quiet", "--points", "500", "--module", grad, "--json", json.to_str().unwrap()]);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains(grad) && t.trim_end().ends_with("1 passed, 0 failed"), "{t}");
    let j = std::fs::read_to_string(&json).unwrap();
    std::fs::remove_file(&json).ok();
    assert!(j.contains("\"passed\": 1") && j.contains("\"max_ulp\": 0"), "{j}");
}

#[test]
fn check_refuses_bad_modules_with_exit_status_2() {
    let bad = std::env::temp_dir().join(format!("inoise-bad-{}.spv", std::process::id()));
    std::fs::write(&bad, [3u8, 2, 0x23, 7, 0, 0]).unwrap();
    let o = inoise(&["check", "--quiet", "--module", bad.to_str().unwrap()]);
    std::fs::remove_file(&bad).ok();
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("not a whole number of SPIR-V words"), "{}", text(&o));
    let o = inoise(&["check", "--module", "no_such_module"]);
    assert_eq!(o.status.code(), Some(2));
    let noise = first(inoise_shaders::Kind::Point(inoise_shaders::PointFn::Noise));
    assert!(text(&o).contains(noise), "lists the modules: {}", text(&o));
    let o = inoise(&["check", "--device", "no-such-device", "--module", noise]);
    assert_eq!(o.status.code(), Some(2), "a selector that matches nothing is a usage error");
    assert!(text(&o).contains("no Vulkan device matches"), "{}", text(&o));
}

#[test]
fn devices_lists_the_default_device_with_its_limits() {
    let o = inoise(&["devices"]);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.starts_with("0: ") && t.contains("maxStorageBufferRange") && t.contains("timestamps"), "{t}");
}

#[test]
fn paper_refuses_bad_arguments() {
    for (args, why) in [
        (&["paper", "--size", "0"][..], "--size"),
        (&["paper", "--size", "100000"], "--size"),
        (&["paper", "--figure", "3"], "--figure"),
        (&["paper", "--samples", "5"], "--samples"),
    ] {
        let o = inoise(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(text(&o).contains(why), "{args:?}: {}", text(&o));
    }
}

#[test]
fn paper_writes_four_pngs() {
    let dir = std::env::temp_dir().join(format!("inoise-paper-{}", std::process::id()));
    let o = inoise(&["paper", "--quiet", "--size", "64", "--samples", "20000", "--out", dir.to_str().unwrap()]);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    for f in ["fig1a.png", "fig1b.png", "fig2a.png", "fig2b.png"] {
        let bytes = std::fs::read(dir.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert_eq!(&bytes[1..4], b"PNG", "{f}");
    }
    std::fs::remove_dir_all(&dir).ok();
    assert!(t.contains("largest jump of d2n/dx2") && t.contains("ratio"), "{t}");
}

/// Exit status 3 is the environment: no driver the loader can find (a device-less loader).
#[test]
fn no_driver_is_exit_status_3() {
    let o = Command::new(env!("CARGO_BIN_EXE_inoise"))
        .args(["check", "--quiet", "--module", first(inoise_shaders::Kind::Point(inoise_shaders::PointFn::Noise))])
        .env("VK_DRIVER_FILES", "/nonexistent/icd.json")
        .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
        .output()
        .expect("run inoise");
    assert_eq!(o.status.code(), Some(3), "{}", text(&o));
    assert!(text(&o).contains("mesa-vulkan-drivers"), "names the package: {}", text(&o));
}

/// A module that is compared within a bound, or a peer, named explicitly, is refused with
/// the reason (exit 2), not failed.
#[test]
fn modules_not_checked_bit_for_bit_are_refused_with_the_reason() {
    use inoise_shaders::{Figure, Kind};
    for (kind, why) in [(Kind::Figure(Figure::Fig1), "within a stated bound"), (Kind::Peer, "no reference")] {
        let o = inoise(&["check", "--quiet", "--module", first(kind)]);
        assert_eq!(o.status.code(), Some(2), "{}", text(&o));
        assert!(text(&o).contains(why), "{}", text(&o));
    }
}
