//! Messages and exit statuses for what a user gets wrong: each names what is wrong in the
//! user's terms (the option, the file, the function), with the documented status: 2 for bad
//! input, 3 for the environment.

use std::process::{Command, Output};

fn inoise(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_inoise")).args(args).output().expect("run inoise")
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

fn glsl(dir: &std::path::Path, source: &str) -> String {
    let file = dir.join("mine.glsl");
    std::fs::write(&file, source).unwrap();
    file.to_str().unwrap().to_string()
}

#[test]
fn function_names_are_checked_and_none_clashes_with_the_generated_kernel() {
    let dir = tempfile::tempdir().unwrap();
    let file = glsl(dir.path(), "#include \"inoise.glsl\"\nfloat i(vec3 p) { return inoise_noise3(p); }\n");
    for (name, why) in [
        ("", "--function \"\" is not a GLSL identifier"),
        ("2d", "is not a GLSL identifier"),
        ("main", "are reserved"),
        ("gl_thing", "are reserved"),
        ("inoise_check_i", "are reserved"),
    ] {
        let o = inoise(&["check", "--quiet", "--glsl", &file, "--function", name]);
        assert_eq!(o.status.code(), Some(2), "{name:?}: {}", text(&o));
        assert!(text(&o).contains(why), "{name:?}: {}", text(&o));
    }
    // `i` is the generated kernel's index nowhere: the function is found and certified.
    let o = inoise(&["check", "--quiet", "--points", "100", "--glsl", &file, "--function", "i"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(text(&o).contains("i (value)") && text(&o).contains("1 passed, 0 failed"), "{}", text(&o));
}

/// A buffer of the user's own at a binding the interface does not have: the message names
/// the user's file and the function, not the checker's temporary wrapper.
#[test]
fn a_wrapped_function_s_interface_error_names_the_users_file() {
    let dir = tempfile::tempdir().unwrap();
    let file = glsl(
        dir.path(),
        "#include \"inoise.glsl\"\n\
         layout(std430, set = 0, binding = 3) readonly buffer Mine { float scale[]; };\n\
         float f(vec3 p) { return inoise_noise3(p) * scale[0]; }\n",
    );
    let o = inoise(&["check", "--quiet", "--glsl", &file, "--function", "f"]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(t.contains(&format!("{file} (--function f (value)): not the point-kernel interface")), "{t}");
    assert!(t.contains("binding 3") && !t.contains("wrapper"), "{t}");
}

/// No temporary directory for the generated kernels is the environment's fault, and the
/// message says which variable points there.
#[test]
fn no_temporary_directory_is_exit_3_naming_tmpdir() {
    let dir = tempfile::tempdir().unwrap();
    let file = glsl(dir.path(), "#include \"inoise.glsl\"\nfloat f(vec3 p) { return inoise_noise3(p); }\n");
    let o = Command::new(env!("CARGO_BIN_EXE_inoise"))
        .args(["check", "--quiet", "--glsl", &file, "--function", "f"])
        .env("TMPDIR", "/nonexistent")
        .output()
        .unwrap();
    let t = text(&o);
    assert_eq!(o.status.code(), Some(3), "{t}");
    assert!(t.contains("in /nonexistent (the temporary directory: TMPDIR)"), "{t}");
}

#[test]
fn a_negative_seed_is_said_to_be_no_seed() {
    for args in [&["check", "--seed", "-1"][..], &["eval", "--seed", "-1"], &["bake", "--out", "x.png", "--seed", "-1"]]
    {
        let o = inoise(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o));
        assert!(text(&o).contains("`-1` is not a seed: a seed is a whole number in 0..="), "{args:?}: {}", text(&o));
    }
}

#[test]
fn a_directory_as_eval_input_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let o = inoise(&["eval", "--input", dir.path().to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("is a directory; name a file of points"), "{}", text(&o));
}

/// An output directory that cannot be written is refused before the figures are rendered
/// (a device that does not exist shows the order: the refusal is about --out, not it).
#[test]
fn paper_refuses_an_unwritable_out_before_any_work() {
    let o = inoise(&["paper", "--out", "/proc/inoise-paper", "--device", "no-such-device"]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(t.contains("--out /proc/inoise-paper: cannot write there") && !t.contains("no Vulkan device"), "{t}");
}
