//! `inoise eval` end to end: the published values through the binary, the options
//! against the library, and bad input against exit status 2.
#![allow(clippy::approx_constant, reason = "3.14 is Perlin's published test input, not pi")]

use std::io::Write;
use std::process::{Command, Output, Stdio};

fn eval(args: &[&str], stdin: &str) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_inoise"))
        .arg("eval")
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run inoise");
    // The command may exit (on a clap error) before it reads its input.
    let _ = child.stdin.take().unwrap().write_all(stdin.as_bytes());
    child.wait_with_output().unwrap()
}

fn stdout(o: &Output) -> String {
    assert!(o.status.success(), "inoise failed: {}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout.clone()).unwrap()
}

#[test]
fn prints_the_published_values() {
    let o = eval(&[], "3.14 42 7\n# a comment\n\n  0.5\t0.5 0.5  \n");
    assert_eq!(stdout(&o), "0.13691995878400012\n-0.25\n");
}

#[test]
fn f32_profile_and_gradient() {
    let o = eval(&["--impl", "ref-f32"], "3.14 42 7\n");
    assert_eq!(stdout(&o), format!("{}\n", inoise::noise3_f32(3.14, 42.0, 7.0)));
    let o = eval(&["--gradient"], "0.5 0.5 0.5\n");
    // At the cell centre every corner offset is (+-0.5, +-0.5, +-0.5) and the fade
    // weights are 1/2; the value -0.25 is published, the gradient is the library's.
    let g = inoise::noise3_grad(0.5, 0.5, 0.5);
    assert_eq!(stdout(&o), format!("-0.25 {} {} {}\n", g[1], g[2], g[3]));
}

#[test]
fn options_select_the_library_functions() {
    let p = [1.25f64, -7.5, 300.75];
    let line = format!("{} {} {}\n", p[0], p[1], p[2]);
    let n = inoise::Noise::seeded(42).periodic([16, 32, 256]).unwrap();
    let o = eval(&["--seed", "42", "--period", "16,32,256"], &line);
    assert_eq!(stdout(&o), format!("{}\n", n.noise(p)));
    let o = eval(&["--classic"], &line);
    assert_eq!(stdout(&o), format!("{}\n", inoise::classic3(p[0], p[1], p[2])));
    let f = inoise::Fractal { octaves: 5, lacunarity: 1.9, gain: 0.45, offset: 1.0 };
    let o = eval(&["--fbm", "5", "--lacunarity", "1.9", "--gain", "0.45"], &line);
    assert_eq!(stdout(&o), format!("{}\n", inoise::Noise::PERLIN.fbm(p, &f)));
    let o = eval(&["--expanded"], "3.14 42 7\n");
    assert_eq!(stdout(&o), "0.13691995878400012\n");
}

#[test]
fn reads_a_file() {
    let path = std::env::temp_dir().join(format!("inoise-eval-{}.txt", std::process::id()));
    std::fs::write(&path, "3.14 42 7\n").unwrap();
    let o = eval(&["--input", path.to_str().unwrap()], "");
    std::fs::remove_file(&path).ok();
    assert_eq!(stdout(&o), "0.13691995878400012\n");
    let o = eval(&["--input", "/nonexistent/points.txt"], "");
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("/nonexistent/points.txt"));
}

#[test]
fn a_malformed_line_names_its_number_and_text() {
    for (input, why) in [
        ("1 2 3\n\n1 2\n", "line 3: expected three numbers"),
        ("# x\n1 2 zebra\n", "line 2: \"zebra\" is not a number"),
        ("1 2 3 4\n", "line 1: expected three numbers `x y z`, found 4"),
    ] {
        let o = eval(&[], input);
        assert_eq!(o.status.code(), Some(2), "{input:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(why), "{err}");
    }
    let o = eval(&["--period", "0,4,4"], "1 2 3\n");
    assert_eq!(o.status.code(), Some(2));
    let o = eval(&["--fbm", "3", "--classic"], "1 2 3\n");
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn nan_and_huge_inputs_give_defined_answers() {
    let o = eval(&[], "NaN 0.5 0.5\ninf 0 0\n1e300 0.3 0.7\n");
    let expected = format!("NaN\nNaN\n{}\n", inoise::noise3(0.0, 0.3, 0.7));
    assert_eq!(stdout(&o), expected);
}

/// `--impl vk` on the default Vulkan device (lavapipe here) prints exactly what the CPU's
/// f32 profile prints, for every option a point kernel supports. Fails without a device.
/// The name of the first shipped module of `kind` with `tables` (the tests name no module).
fn first(kind: inoise_shaders::Kind, tables: inoise_shaders::Tables) -> &'static str {
    inoise_shaders::MODULES.iter().find(|m| m.kind == kind && m.tables == tables).expect("shipped").name
}

#[test]
fn device_values_equal_the_f32_profile() {
    use inoise_shaders::{Kind, PointFn, Tables};
    let input = "3.14 42 7\n0.5 0.5 0.5\n-7.25 100.5 3.3\n1e6 -2.5e5 0.001\n";
    let buffer = first(Kind::Point(PointFn::Noise), Tables::Buffer);
    for opts in [
        &[][..],
        &["--gradient"],
        &["--expanded"],
        &["--seed", "9"],
        &["--seed", "9", "--gradient"],
        &["--seed", "9", "--expanded"],
        &["--period", "5,6,7"],
        &["--classic"],
        &["--classic", "--gradient"],
        &["--kernel", buffer],
    ] {
        let vk = eval(&[&["--impl", "vk"], opts].concat(), input);
        assert!(
            vk.status.success(),
            "--impl vk {opts:?} failed (a Vulkan device is needed: apt-get install mesa-vulkan-drivers libvulkan1): {}",
            String::from_utf8_lossy(&vk.stderr)
        );
        let cpu = eval(&[&["--impl", "ref-f32"], opts].concat(), input);
        assert_eq!(stdout(&vk), stdout(&cpu), "{opts:?}");
    }
}

#[test]
fn device_eval_refuses_what_no_kernel_computes() {
    use inoise_shaders::{Kind, PointFn, Tables};
    let classic = first(Kind::Point(PointFn::Classic), Tables::Embedded);
    for (opts, why) in [
        (&["--fbm", "3"][..], "fractal sums"),
        (&["--kernel", classic], "not what the options ask for"),
        (&["--kernel", "no_such_kernel"], "no module"),
        (&["--seed", "3", "--period", "4,4,4"], "--seed with --period"),
    ] {
        let o = eval(&[&["--impl", "vk"], opts].concat(), "1 2 3\n");
        assert_eq!(o.status.code(), Some(2), "{opts:?}");
        assert!(String::from_utf8_lossy(&o.stderr).contains(why), "{opts:?}: {}", String::from_utf8_lossy(&o.stderr));
    }
}
