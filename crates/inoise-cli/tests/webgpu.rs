//! `inoise check --api wgpu`, `--wgsl FILE --function NAME` and `inoise devices --api wgpu`,
//! run as a user runs them: on lavapipe through wgpu's Vulkan backend and on Mesa's llvmpipe
//! through wgpu's GL backend (EGL). Without an adapter these tests fail, saying how to get
//! one: a check that passes without a device proves nothing.

use std::path::Path;
use std::process::{Command, Output};

/// Points per generated corpus: 6 golden points, 8 corpora of this many, and for the cell
/// kernels the cell corpus of as many again (docs/CONFORMANCE.md).
const POINTS: u64 = 2000;

fn inoise(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_inoise")).args(args).output().expect("the inoise binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The 15 WebGPU-core kernels with the values each computes per point (docs/SPEC.md §12:
/// value 1, 3-D value + gradient 4, 2-D value + gradient 3) and whether it takes the cell
/// points.
const KERNELS: [(&str, u64, bool); 15] = [
    ("noise_hash", 1, false),
    ("noise_hash_buffer", 1, false),
    ("noise_expanded", 1, false),
    ("noise_expanded_buffer", 1, false),
    ("noise_grad", 4, false),
    ("noise_grad_buffer", 4, false),
    ("noise_cell", 1, true),
    ("noise_cell_grad", 4, true),
    ("noise_periodic", 1, false),
    ("classic", 1, false),
    ("classic_grad", 4, false),
    ("noise2", 1, false),
    ("noise2_buffer", 1, false),
    ("noise2_grad", 3, false),
    ("noise2_grad_buffer", 3, false),
];

fn points(cell: bool) -> u64 {
    6 + 8 * POINTS + if cell { POINTS } else { 0 }
}

/// `inoise check --api wgpu --backend B --points 2000 --json F`: the exit status and the JSON.
fn check_backend(backend: &str) -> (Option<i32>, serde_json::Value, Output) {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("check.json");
    let n = POINTS.to_string();
    let args = ["check", "--api", "wgpu", "--backend", backend, "--points", &n, "--quiet", "--json"];
    let out =
        Command::new(env!("CARGO_BIN_EXE_inoise")).args(args).arg(&json).output().expect("the inoise binary runs");
    let text = std::fs::read_to_string(&json).unwrap_or_else(|e| {
        panic!(
            "no JSON ({e}), exit {:?}: {}\n(these tests need lavapipe and Mesa's EGL: run `cargo xtask setup`)",
            out.status.code(),
            stderr(&out)
        )
    });
    (out.status.code(), serde_json::from_str(&text).unwrap(), out)
}

/// The row of `name` in the JSON.
fn row<'a>(json: &'a serde_json::Value, name: &str) -> &'a serde_json::Value {
    let rows = json["modules"].as_array().unwrap();
    rows.iter().find(|r| r["module"] == name).unwrap_or_else(|| panic!("no row {name} in {json}"))
}

/// Asserts that `name`'s row passed with every value bit for bit the f32 profile's and the
/// WGSL caveat, on the points the corpora hold.
fn assert_exact(json: &serde_json::Value, name: &str, outputs: u64, cell: bool) {
    let r = row(json, name);
    let n = points(cell);
    assert_eq!(r["points"], n, "{name}: {r}");
    assert_eq!(r["values"], n * outputs, "{name}: {r}");
    assert_eq!(r["exact"], n * outputs, "{name}: {r}");
    assert_eq!(r["passed"], true, "{name}: {r}");
    let verdict = r["verdict"].as_str().unwrap();
    assert!(verdict.starts_with("pass (WGSL cannot forbid contraction"), "{name}: {verdict}");
    assert_eq!(r["bounds"], "by the API (WebGPU's robust buffer access)", "{name}");
}

#[test]
fn every_webgpu_kernel_passes_bit_for_bit_on_lavapipe_through_wgpus_vulkan_backend() {
    let (code, json, out) = check_backend("vulkan");
    assert_eq!(code, Some(0), "{}", stderr(&out));
    assert_eq!(json["modules"].as_array().unwrap().len(), 15, "{json}");
    for (name, outputs, cell) in KERNELS {
        assert_exact(&json, name, outputs, cell);
    }
    assert_eq!((json["passed"].as_u64(), json["failed"].as_u64()), (Some(15), Some(0)));
    assert!(json["device"]["name"].as_str().unwrap().contains("llvmpipe"), "{}", json["device"]);
    assert!(json["device"]["api_version"].as_str().unwrap().contains("Vulkan backend"), "{}", json["device"]);
    let table = stdout(&out);
    assert!(table.lines().any(|l| l.starts_with("device: llvmpipe") && l.contains("(Vulkan, Cpu")), "{table}");
    assert!(table.trim_end().ends_with("15 passed, 0 failed"), "{table}");
}

#[test]
fn the_webgpu_kernels_on_llvmpipe_through_wgpus_gl_backend() {
    let (code, json, out) = check_backend("gl");
    assert!(json["device"]["api_version"].as_str().unwrap().contains("Gl backend"), "{}", json["device"]);
    // Every kernel, the periodic one included: its cell wrap avoids `%`, which naga's GLSL back
    // end writes as GLSL's, undefined for a negative operand.
    for (name, outputs, cell) in KERNELS {
        assert_exact(&json, name, outputs, cell);
    }
    assert_eq!(code, Some(0), "{}", stderr(&out));
    assert!(stdout(&out).trim_end().ends_with("15 passed, 0 failed"), "{}", stdout(&out));
}

/// A copy of the library's `inoise_noise3` and its value walk under other names, calling the
/// library's helpers (so the library is appended); `z1` is the constant the wrong copy changes.
const MY_NOISE: &str = "// inoise_noise3 under another name.
fn my_value_at(c0: vec3<i32>, c1: vec3<i32>, f: vec3<f32>) -> f32 {
    let n = inoise_i_corners(c0, c1);
    let h0 = vec4<i32>(inoise_i_code(n.low.x), inoise_i_code(n.low.y), inoise_i_code(n.low.z), inoise_i_code(n.low.w));
    let h1 = vec4<i32>(inoise_i_code(n.high.x), inoise_i_code(n.high.y), inoise_i_code(n.high.z), inoise_i_code(n.high.w));
    let x0 = f.x;
    let y0 = f.y;
    let z0 = f.z;
    let x1 = x0 - 1.0;
    let y1 = y0 - 1.0;
    let z1 = z0 - 1.0;
    let t = vec3<f32>(inoise_i_fade(x0), inoise_i_fade(y0), inoise_i_fade(z0));
    return inoise_i_trilinear(
        inoise_i_corner(h0.x, x0, y0, z0), inoise_i_corner(h0.y, x1, y0, z0),
        inoise_i_corner(h0.z, x0, y1, z0), inoise_i_corner(h0.w, x1, y1, z0),
        inoise_i_corner(h1.x, x0, y0, z1), inoise_i_corner(h1.y, x1, y0, z1),
        inoise_i_corner(h1.z, x0, y1, z1), inoise_i_corner(h1.w, x1, y1, z1),
        t);
}

fn my_noise(p: vec3<f32>) -> f32 {
    let a = inoise_i_axes(p);
    return my_value_at(a.cell, a.next, a.frac);
}
";

/// `inoise check --wgsl FILE --function F --points 2000` on `text`.
fn check_wgsl(dir: &Path, text: &[u8], function: &str) -> Output {
    let file = dir.join(format!("{function}.wgsl"));
    std::fs::write(&file, text).unwrap();
    let n = POINTS.to_string();
    inoise(&["check", "--wgsl", file.to_str().unwrap(), "--function", function, "--points", &n, "--quiet"])
}

/// The one row of a `--wgsl` table: its label and its result.
fn only_row(out: &Output) -> String {
    let table = stdout(out);
    let rows: Vec<&str> = table.lines().skip(2).take_while(|l| !l.is_empty() && !l.starts_with('(')).collect();
    assert_eq!(rows.len(), 1, "{table}\n{}", stderr(out));
    rows[0].to_string()
}

#[test]
fn a_users_wgsl_function_is_certified_and_a_wrong_one_fails() {
    let dir = tempfile::tempdir().unwrap();
    let good = check_wgsl(dir.path(), MY_NOISE.as_bytes(), "my_noise");
    assert_eq!(good.status.code(), Some(0), "{}{}", stdout(&good), stderr(&good));
    let r = only_row(&good);
    let n = points(false).to_string();
    assert!(r.starts_with("my_noise (value)") && r.matches(n.as_str()).count() == 2, "{r}");
    assert!(r.contains("pass (WGSL cannot forbid contraction"), "{r}");

    let wrong = MY_NOISE.replace("let z1 = z0 - 1.0;", "let z1 = z0 - 1.0001;").replace("my_noise", "my_wrong");
    let bad = check_wgsl(dir.path(), wrong.as_bytes(), "my_wrong");
    assert_eq!(bad.status.code(), Some(1), "{}{}", stdout(&bad), stderr(&bad));
    assert!(only_row(&bad).contains("FAIL ("), "{}", stdout(&bad));

    // A function that uses no `inoise_` name gets no library: a constant is not noise.
    let flat = check_wgsl(dir.path(), b"fn flat(p: vec3<f32>) -> f32 { return 0.0; }\n", "flat");
    assert_eq!(flat.status.code(), Some(1), "{}{}", stdout(&flat), stderr(&flat));
}

#[test]
fn the_2d_and_cell_signatures_are_rows_labelled_like_glsls() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, &str, &str, u64); 3] = [
        ("fn n2(p: vec2<f32>) -> vec3<f32> { return inoise_noise2_grad(p); }", "n2", "n2 (2-D value+gradient)", 3),
        ("fn v2(p: vec2<f32>) -> f32 { return inoise_noise2(p); }", "v2", "v2 (2-D value)", 1),
        (
            "fn c(cell: vec3<i32>, frac: vec3<f32>) -> vec4<f32> { return inoise_noise3_cell_grad(cell, frac); }",
            "c",
            "c (cell value+gradient)",
            4,
        ),
    ];
    for (text, function, label, outputs) in cases {
        let out = check_wgsl(dir.path(), text.as_bytes(), function);
        assert_eq!(out.status.code(), Some(0), "{label}: {}{}", stdout(&out), stderr(&out));
        let r = only_row(&out);
        let cell = label.contains("cell");
        let exact = (points(cell) * outputs).to_string();
        assert!(r.starts_with(label) && r.split_whitespace().any(|w| w == exact), "{label}: {r}");
        assert!(r.contains("pass (WGSL cannot forbid contraction"), "{r}");
    }
}

#[test]
fn a_bad_wgsl_file_is_a_usage_error_that_says_why() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&[u8], &str, &str); 5] = [
        (b"\xff\xfe not text", "f", "not UTF-8"),
        (b"fn f(p: vec3<f32>) -> f32 { return p.x +; }", "f", "expected expression"),
        (b"fn g(p: vec3<f32>) -> f32 { return p.x; }", "f", "no function `f`"),
        (b"fn f(p: vec4<f32>) -> f32 { return p.x; }", "f", "no signature of docs/SPEC.md"),
        (b"fn f(p: vec3<f32>) -> f32 { return p.x; }", "inoise_check_f", "reserved"),
    ];
    for (text, function, says) in cases {
        let out = check_wgsl(dir.path(), text, function);
        assert_eq!(out.status.code(), Some(2), "{says}: {}", stderr(&out));
        assert!(stderr(&out).contains(says), "{says}: {}", stderr(&out));
    }
    // Larger than MAX_TEXT_BYTES (16 MiB).
    let big = vec![b' '; (16 << 20) + 1];
    let out = check_wgsl(dir.path(), &big, "f");
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let out = inoise(&["check", "--wgsl", dir.path().join("f.wgsl").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
}

#[test]
fn options_that_do_not_apply_and_modules_without_a_webgpu_form_are_usage_errors() {
    let cases: [(&[&str], &str); 5] = [
        (&["--module", "noise_hash_shared"], "has no WebGPU form"),
        (&["--module", "no_such"], "no such module"),
        (&["--no-validation"], "--no-validation does not apply to --api wgpu"),
        (&["--compile-timeout", "5"], "--compile-timeout does not apply"),
        (&["--device", "no such adapter"], "no wgpu adapter matches"),
    ];
    for (extra, says) in cases {
        let out = inoise(&[&["check", "--api", "wgpu"], extra].concat());
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {}", stderr(&out));
        assert!(stderr(&out).contains(says), "{extra:?}: {}", stderr(&out));
    }
}

#[test]
fn one_module_is_one_row_and_no_adapter_is_the_environment() {
    let out = inoise(&["check", "--api", "wgpu", "--module", "noise_cell", "--points", "100", "--quiet"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(stdout(&out).trim_end().ends_with("1 passed, 0 failed"), "{}", stdout(&out));
    // No Metal on Linux: exit 3, and how to get an adapter.
    #[cfg(target_os = "linux")]
    for args in
        [&["check", "--api", "wgpu", "--backend", "metal"][..], &["devices", "--api", "wgpu", "--backend", "metal"]]
    {
        let out = inoise(args);
        assert_eq!(out.status.code(), Some(3), "{args:?}: {}", stderr(&out));
        assert!(stderr(&out).contains("cargo xtask setup"), "{}", stderr(&out));
    }
}

#[test]
fn devices_lists_the_adapters_of_each_backend() {
    let out = inoise(&["devices", "--api", "wgpu"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let text = stdout(&out);
    assert!(text.lines().any(|l| l.starts_with("0: llvmpipe") && l.contains("(Vulkan, Cpu")), "{text}");
    assert!(text.lines().any(|l| l.contains("llvmpipe") && l.contains("(Gl, Cpu")), "{text}");
    assert!(text.contains("maxStorageBufferBindingSize") && text.contains("maxComputeInvocationsPerWorkgroup"));
    let gl = inoise(&["devices", "--api", "wgpu", "--backend", "gl"]);
    assert_eq!(gl.status.code(), Some(0), "{}", stderr(&gl));
    assert!(stdout(&gl).lines().next().is_some_and(|l| l.starts_with("0: llvmpipe") && l.contains("(Gl,")));
}
