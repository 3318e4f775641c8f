//! `inoise check --api gl` and `inoise devices --api gl` on the machine's GL driver (Mesa
//! llvmpipe here, through EGL). Without EGL or a GL driver the checks fail and say how to get
//! one. The expected counts follow from the corpora's definition (6 golden points + 8
//! corpora of `--points` each; the cell corpus adds `--points` more) and each kind's outputs.

use std::process::{Command, Output};

const POINTS: u64 = 2000;

fn inoise() -> Command {
    Command::new(env!("CARGO_BIN_EXE_inoise"))
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

/// Fails with how to get a driver where the command found none (exit status 3).
fn needs_driver(o: &Output) {
    assert_ne!(
        o.status.code(),
        Some(3),
        "no EGL / GL driver here: `cargo xtask setup` installs libegl1, libegl-mesa0 and libgl1-mesa-dri\n{}",
        text(o)
    );
}

/// Floats a point for each shipped module the GL rows run, and whether it takes cells.
fn outputs(module: &str) -> (u64, bool) {
    match module {
        "noise_grad" | "noise_grad_buffer" | "classic_grad" => (4, false),
        "noise_cell" => (1, true),
        "noise_cell_grad" => (4, true),
        "noise2_grad" | "noise2_grad_buffer" => (3, false),
        _ => (1, false),
    }
}

#[test]
fn every_kernel_passes_on_every_profile_with_exact_counts() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("gl.json");
    let o = inoise()
        .args(["check", "--api", "gl", "--quiet", "--points", &POINTS.to_string(), "--json"])
        .arg(&json)
        .output()
        .unwrap();
    needs_driver(&o);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.starts_with("device: "), "{stdout}");
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let rows = v["modules"].as_array().unwrap();
    let compute = [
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
        "noise_hash_shared",
        "noise_expanded_shared",
    ];
    let mut want: Vec<String> = Vec::new();
    for level in ["GL 4.30", "ES 3.10", "ES 3.20"] {
        want.extend(compute.iter().map(|m| format!("{m} ({level} compute)")));
    }
    for level in ["GL 3.30", "ES 3.00", "GL 4.00", "ES 3.20"] {
        want.extend(["noise2", "noise2_grad"].map(|m| format!("{m} ({level} fragment)")));
    }
    let got: Vec<&str> = rows.iter().map(|r| r["module"].as_str().unwrap()).collect();
    assert_eq!(got, want);
    let corpus_points = 6 + 8 * POINTS;
    for r in rows {
        let name = r["module"].as_str().unwrap();
        let module = name.split(' ').next().unwrap();
        let (outs, cells) = outputs(module);
        let points = if cells { corpus_points + POINTS } else { corpus_points };
        assert_eq!(r["points"], points, "{name}");
        assert_eq!(r["values"], points * outs, "{name}");
        let verdict = r["verdict"].as_str().unwrap();
        assert!(verdict.starts_with("pass"), "{name}: {verdict}");
        // Compute rows are bit for bit; llvmpipe's fragment stage flushes subnormals, which
        // the flush-to-zero mirror accepts (and the verdict says).
        let (exact, flushed) = (r["exact"].as_u64().unwrap(), r["flushed_values"].as_u64().unwrap());
        if name.ends_with("compute)") {
            assert_eq!((exact, flushed), (points * outs, 0), "{name}");
        } else {
            assert_eq!(exact + flushed, points * outs, "{name}");
        }
        let no_precise = ["ES 3.10", "GL 3.30", "ES 3.00"].iter().any(|l| name.contains(l));
        assert_eq!(verdict.contains("has no precise: this device did not contract"), no_precise, "{name}: {verdict}");
        assert!(r["bounds"].as_str().unwrap().starts_with("by the API (robust buffer access is"), "{name}");
    }
    assert_eq!(v["passed"], want.len());
    assert_eq!(v["failed"], 0);
    assert!(stdout.contains(&format!("{} passed, 0 failed", want.len())), "{stdout}");
}

#[test]
fn module_runs_its_compute_rows_only() {
    let o = inoise()
        .args(["check", "--api", "gl", "--quiet", "--points", "100", "--module", "noise_cell"])
        .output()
        .unwrap();
    needs_driver(&o);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    for level in ["GL 4.30", "ES 3.10", "ES 3.20"] {
        assert!(stdout.contains(&format!("noise_cell ({level} compute)")), "{stdout}");
    }
    assert!(stdout.contains("\n3 passed, 0 failed"), "{stdout}");
}

#[test]
fn a_profile_the_driver_cannot_open_is_not_supported_and_the_run_goes_on() {
    // Mesa caps its GL ES contexts at 3.0: the ES 3.10 and 3.20 rows cannot run.
    let o = inoise()
        .args(["check", "--api", "gl", "--quiet", "--points", "100", "--module", "noise_hash"])
        .env("MESA_GLES_VERSION_OVERRIDE", "3.0")
        .output()
        .unwrap();
    needs_driver(&o);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    let row = |name: &str| stdout.lines().find(|l| l.starts_with(name)).unwrap_or_else(|| panic!("{name}: {stdout}"));
    assert!(row("noise_hash (GL 4.30 compute)").ends_with("pass"), "{stdout}");
    for level in ["ES 3.10", "ES 3.20"] {
        let line = row(&format!("noise_hash ({level} compute)"));
        assert!(line.contains("not supported (the driver offers no ES 3."), "{line}");
    }
    assert!(stdout.contains("\n1 passed, 0 failed, 2 not supported"), "{stdout}");
}

#[test]
fn options_of_other_apis_are_usage_errors() {
    for args in [
        vec!["--manifest", "x/spirv/manifest.json"],
        vec!["--backend", "vulkan"],
        vec!["--glsl", "f.glsl", "--function", "f"],
        vec!["--wgsl", "f.wgsl", "--function", "f"],
        vec!["--module", "fbm_grid"],
        vec!["--module", "no_such_module"],
        vec!["--device", "0"],
    ] {
        let o = inoise().args(["check", "--api", "gl"]).args(&args).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o));
    }
}

#[test]
fn no_gl_driver_is_exit_3_with_how_to_get_one() {
    // glvnd's libEGL with no vendor library: EGL loads, but no display initialises.
    for command in [&["check", "--api", "gl"][..], &["devices", "--api", "gl"]] {
        let o = inoise().args(command).env("__EGL_VENDOR_LIBRARY_FILENAMES", "/nonexistent.json").output().unwrap();
        assert_eq!(o.status.code(), Some(3), "{command:?}: {}", text(&o));
        assert!(text(&o).contains("cargo xtask setup"), "{}", text(&o));
    }
}

#[test]
fn devices_lists_the_contexts_egl_opens() {
    let o = inoise().args(["devices", "--api", "gl"]).output().unwrap();
    needs_driver(&o);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    for v in ["GL 4.3 core", "ES 3.0", "ES 3.2"] {
        let line = stdout.lines().find(|l| l.trim_start().starts_with(v)).unwrap_or_else(|| panic!("{v}: {stdout}"));
        assert!(line.contains("GLSL"), "{line}");
    }
}
