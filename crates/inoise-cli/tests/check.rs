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

/// Perlin's reference code (improved noise, 2002) ported by hand to plain GLSL, the way an
/// engine would, with `precise` on every value that the reference computes with `+ - *`.
fn reference_port(fade: &str) -> String {
    // Packed four to a word in a private global: a `const` array is copied for every dynamic
    // index by glslang (docs/SHADERS.md), far too slow to run.
    let words: Vec<String> = inoise::tables::PERM
        .chunks_exact(4)
        .map(|b| format!("{}u", u32::from_le_bytes([b[0], b[1], b[2], b[3]])))
        .collect();
    format!(
        "uint port_words[64] = uint[64]({words});\n\
         int port_perm(int i) {{ return int((port_words[(i & 255) >> 2] >> (8 * (i & 3))) & 255u); }}\n\
         float port_fade(float t) {{ precise float r = {fade}; return r; }}\n\
         float port_lerp(float t, float a, float b) {{ precise float r = a + t * (b - a); return r; }}\n\
         float port_grad(int hash, float x, float y, float z) {{\n\
             int h = hash & 15;\n\
             float u = h < 8 ? x : y;\n\
             float v = h < 4 ? y : (h == 12 || h == 14 ? x : z);\n\
             precise float r = ((h & 1) == 0 ? u : -u) + ((h & 2) == 0 ? v : -v);\n\
             return r;\n\
         }}\n\
         float port_noise(vec3 p) {{\n\
             vec3 f = floor(p);\n\
             int X = int(f.x) & 255, Y = int(f.y) & 255, Z = int(f.z) & 255;\n\
             precise float x = p.x - f.x;\n\
             precise float y = p.y - f.y;\n\
             precise float z = p.z - f.z;\n\
             precise float x1 = x - 1.0;\n\
             precise float y1 = y - 1.0;\n\
             precise float z1 = z - 1.0;\n\
             float u = port_fade(x), v = port_fade(y), w = port_fade(z);\n\
             int A = port_perm(X) + Y, AA = port_perm(A) + Z, AB = port_perm(A + 1) + Z;\n\
             int B = port_perm(X + 1) + Y, BA = port_perm(B) + Z, BB = port_perm(B + 1) + Z;\n\
             return port_lerp(w, port_lerp(v, port_lerp(u, port_grad(port_perm(AA), x, y, z), port_grad(port_perm(BA), x1, y, z)),\n\
                                              port_lerp(u, port_grad(port_perm(AB), x, y1, z), port_grad(port_perm(BB), x1, y1, z))),\n\
                                 port_lerp(v, port_lerp(u, port_grad(port_perm(AA + 1), x, y, z1), port_grad(port_perm(BA + 1), x1, y, z1)),\n\
                                              port_lerp(u, port_grad(port_perm(AB + 1), x, y1, z1), port_grad(port_perm(BB + 1), x1, y1, z1))));\n\
         }}\n",
        words = words.join(", ")
    )
}

/// `inoise check --glsl`: the port with the quintic fade is certified; with a cubic fade it fails.
#[test]
fn a_port_of_the_reference_is_certified_and_a_cubic_fade_is_not() {
    let dir = tempfile::tempdir().unwrap();
    let quintic = dir.path().join("port.glsl");
    std::fs::write(&quintic, reference_port("t * t * t * (t * (t * 6.0 - 15.0) + 10.0)")).unwrap();
    let o = inoise(&[
        "check",
        "--quiet",
        "--points",
        "300",
        "--glsl",
        quintic.to_str().unwrap(),
        "--function",
        "port_noise",
    ]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(0), "{t}");
    assert!(t.contains("port_noise (value)") && t.trim_end().ends_with("1 passed, 0 failed"), "{t}");

    let cubic = dir.path().join("cubic.glsl");
    std::fs::write(&cubic, reference_port("t * t * (3.0 - 2.0 * t)")).unwrap();
    let o =
        inoise(&["check", "--quiet", "--points", "300", "--glsl", cubic.to_str().unwrap(), "--function", "port_noise"]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("FAIL") && stdout.trim_end().ends_with("0 passed, 1 failed"), "{t}");

    let o = inoise(&["check", "--quiet", "--glsl", quintic.to_str().unwrap(), "--function", "no_such_function"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("no function `no_such_function`"), "{}", text(&o));
}

/// `inoise check --glsl` on 2-D functions: the 3-D port at z = 0 is certified as 2-D noise
/// (docs/SPEC.md §14: the same function, sign of a zero aside, which the check allows), at
/// z = 0.5 it fails; a `vec3 f(vec2)` is checked as the 2-D value and gradient.
#[test]
fn two_d_functions_are_checked_against_noise2() {
    let dir = tempfile::tempdir().unwrap();
    let port = reference_port("t * t * t * (t * (t * 6.0 - 15.0) + 10.0)");
    let file = dir.path().join("port2.glsl");
    std::fs::write(
        &file,
        format!(
            "{port}\nfloat port2_at0(vec2 p) {{ return port_noise(vec3(p, 0.0)); }}\n\
             float port2_at_half(vec2 p) {{ return port_noise(vec3(p, 0.5)); }}\n\
             #include \"inoise.glsl\"\nvec3 shipped2_grad(vec2 p) {{ return inoise_noise2_grad(p); }}\n"
        ),
    )
    .unwrap();
    let check = |function: &str| {
        inoise(&["check", "--quiet", "--points", "300", "--glsl", file.to_str().unwrap(), "--function", function])
    };
    let o = check("port2_at0");
    let t = text(&o);
    assert_eq!(o.status.code(), Some(0), "{t}");
    assert!(t.contains("port2_at0 (2-D value)") && t.trim_end().ends_with("1 passed, 0 failed"), "{t}");
    let o = check("port2_at_half");
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("FAIL"), "{}", text(&o));
    let o = check("shipped2_grad");
    let t = text(&o);
    assert_eq!(o.status.code(), Some(0), "{t}");
    assert!(t.contains("shipped2_grad (2-D value+gradient)"), "{t}");
}

/// The same port without `precise` (what GLSL 330 or ES 3.00 can say): bit-exact here, since
/// lavapipe never contracts, but not certifiable; with `--tolerance contracted` it passes, and
/// a cubic fade fails that too.
#[test]
fn a_port_without_precise_is_not_certified_but_passes_the_contracted_tolerance() {
    let dir = tempfile::tempdir().unwrap();
    let plain = dir.path().join("plain.glsl");
    std::fs::write(&plain, reference_port("t * t * t * (t * (t * 6.0 - 15.0) + 10.0)").replace("precise ", ""))
        .unwrap();
    let args = |file: &std::path::Path, tolerance: &str| {
        let f = file.to_str().unwrap().to_string();
        inoise(&[
            "check",
            "--quiet",
            "--points",
            "300",
            "--glsl",
            &f,
            "--function",
            "port_noise",
            "--tolerance",
            tolerance,
        ])
    };
    let o = args(&plain, "exact");
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("float operations lack NoContraction"), "{}", text(&o));
    let o = args(&plain, "contracted");
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let cubic = dir.path().join("cubic.glsl");
    std::fs::write(&cubic, reference_port("t * t * (3.0 - 2.0 * t)").replace("precise ", "")).unwrap();
    let o = args(&cubic, "contracted");
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
}
