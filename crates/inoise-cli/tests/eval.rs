//! `inoise eval` end to end: the published values through the binary, the options
//! against the library, and bad input against exit status 2.
#![allow(clippy::approx_constant, reason = "3.14 is Perlin's published test input, not pi")]

use std::io::Write;
use std::process::{Command, Output, Stdio};

fn eval(args: &[&str], stdin: &str) -> Output {
    eval_bytes(args, stdin.as_bytes().to_vec())
}

/// `inoise eval ARGS` started with all three streams piped.
fn spawn_eval(args: &[&str]) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_inoise"))
        .arg("eval")
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run inoise")
}

/// Runs `inoise eval ARGS` with `stdin` written by a thread, so that a large input and a
/// large output cannot block each other.
fn eval_bytes(args: &[&str], stdin: Vec<u8>) -> Output {
    let mut child = spawn_eval(args);
    let mut pipe = child.stdin.take().unwrap();
    // The command may exit (on a usage error, or at a bad line) before it reads all its input.
    let writer = std::thread::spawn(move || {
        let _ = pipe.write_all(&stdin);
    });
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap();
    out
}

fn code_and_stderr(o: &Output) -> (Option<i32>, String) {
    (o.status.code(), String::from_utf8_lossy(&o.stderr).into_owned())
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
    let o = eval(&["--impl", "f32"], "3.14 42 7\n");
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
    let f = inoise::Fractal { octaves: 5, lacunarity: 1.9, gain: 0.45, offset: 1.0, ..inoise::Fractal::DEFAULT };
    let o = eval(&["--octaves", "5", "--lacunarity", "1.9", "--gain", "0.45"], &line);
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
    let o = eval(&["--octaves", "3", "--classic"], "1 2 3\n");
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
        &["--module", buffer],
    ] {
        let vk = eval(&[&["--impl", "vk"], opts].concat(), input);
        assert!(
            vk.status.success(),
            "--impl vk {opts:?} failed (a Vulkan device is needed: apt-get install mesa-vulkan-drivers libvulkan1): {}",
            String::from_utf8_lossy(&vk.stderr)
        );
        // `--module` names a device module: the CPU computes the same function without it.
        let cpu_opts: &[&str] = if opts.first() == Some(&"--module") { &[] } else { opts };
        let cpu = eval(&[&["--impl", "f32"], cpu_opts].concat(), input);
        assert_eq!(stdout(&vk), stdout(&cpu), "{opts:?}");
    }
}

#[test]
fn device_eval_refuses_what_no_kernel_computes() {
    use inoise_shaders::{Kind, PointFn, Tables};
    let classic = first(Kind::Point(PointFn::Classic), Tables::Embedded);
    for (opts, why) in [
        (&["--octaves", "3"][..], "fractal sums"),
        (&["--module", classic], "not what the options ask for"),
        (&["--module", "no_such_kernel"], "no module"),
        (&["--seed", "3", "--period", "4,4,4"], "--seed with --period"),
    ] {
        let o = eval(&[&["--impl", "vk"], opts].concat(), "1 2 3\n");
        assert_eq!(o.status.code(), Some(2), "{opts:?}");
        assert!(String::from_utf8_lossy(&o.stderr).contains(why), "{opts:?}: {}", String::from_utf8_lossy(&o.stderr));
    }
}

// Input is bytes; a data line that is not UTF-8 is exit status 2 naming
// it, and a comment may hold any bytes.
#[test]
fn a_line_that_is_not_utf8_is_exit_2_and_a_comment_may_hold_any_bytes() {
    let o = eval_bytes(&[], b"3.14 42 7\n  # caf\xe9 \xff\xfe\x00\n0.5 0.5 0.5\n".to_vec());
    assert_eq!(stdout(&o), "0.13691995878400012\n-0.25\n");
    for imp in ["ref", "f32"] {
        let o = eval_bytes(&["--impl", imp], b"3.14 42 7\n# ok\n1 2 \xff3\n".to_vec());
        let (code, err) = code_and_stderr(&o);
        assert_eq!(code, Some(2), "{imp}: {err}");
        assert!(err.contains("line 3: not UTF-8 (byte 0xff at column 5)"), "{imp}: {err}");
    }
}

/// The f32 after 1.0: `1 + 2^-23`.
fn one_up() -> f32 {
    f32::from_bits(1.0f32.to_bits() + 1)
}

/// The decimal just above the midpoint `1 + 2^-24` of 1.0 and the next f32: correctly
/// rounded to f32 it is [`one_up`]; rounded to f64 first it is the midpoint, which then
/// rounds (to even) to 1.0.
const ABOVE_MIDPOINT: &str = "1.0000000596046447753906250000001";

// f32 coordinates are rounded once, from the decimal.
#[test]
fn f32_coordinates_are_rounded_once_from_the_decimal() {
    let line = format!("{ABOVE_MIDPOINT} 0.5 0.5\n");
    // The issue's figures: -0.25 at 1.0 (Perlin's published centre value), -0.24999994 at 1 + 2^-23.
    assert_eq!(inoise::noise3_f32(one_up(), 0.5, 0.5).to_string(), "-0.24999994");
    let o = eval(&["--impl", "f32"], &line);
    assert_eq!(stdout(&o), "-0.24999994\n");
    let o = eval(&["--impl", "vk"], &line);
    assert_eq!(stdout(&o), "-0.24999994\n", "--impl vk (a Vulkan device is needed)");
}

#[test]
fn f32_fractal_parameters_are_rounded_once_from_the_decimal() {
    let p = [3.14f32, 42.0, 7.0];
    let fbm = |lacunarity: f32, gain: f32| {
        let f = inoise::Fractal {
            octaves: 3,
            lacunarity: lacunarity as f64,
            gain: gain as f64,
            offset: 1.0,
            ..inoise::Fractal::DEFAULT
        };
        inoise::Noise::PERLIN.fbm(p, &f)
    };
    for (opt, want, twice) in
        [("--gain", fbm(2.0, one_up()), fbm(2.0, 1.0)), ("--lacunarity", fbm(one_up(), 0.5), fbm(1.0, 0.5))]
    {
        assert_ne!(want, twice, "{opt}: the point must tell the two roundings apart");
        let o = eval(&["--impl", "f32", "--octaves", "3", opt, ABOVE_MIDPOINT], "3.14 42 7\n");
        assert_eq!(stdout(&o), format!("{want}\n"), "{opt}");
    }
}

// Fractal parameters are finite, and a negative one is accepted however
// it is written.
#[test]
fn fractal_parameters_must_be_finite() {
    for args in [
        &["--octaves", "3", "--gain", "nan"][..],
        &["--octaves", "3", "--lacunarity", "inf"],
        &["--octaves", "3", "--shape", "turbulence", "--lacunarity=-inf"],
        &["--octaves", "3", "--gain", "1e400"],
        &["--octaves", "3", "--shape", "ridged", "--offset", "NaN"],
    ] {
        let (code, err) = code_and_stderr(&eval(args, "1 2 3\n"));
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(err.contains("is not a finite number"), "{args:?}: {err}");
    }
    let (code, err) = code_and_stderr(&eval(&["--impl", "f32", "--octaves", "3", "--gain", "1e39"], "1 2 3\n"));
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("--gain 1e39 overflows f32"), "{err}");
    // A value that is an option's name is not a number.
    let (code, err) = code_and_stderr(&eval(&["--octaves", "3", "--gain", "--classic"], "1 2 3\n"));
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("`--classic` is not a number"), "{err}");
}

#[test]
fn negative_fractal_parameters_are_accepted_in_every_spelling() {
    let p = [1.25f64, -7.5, 300.75];
    let line = "1.25 -7.5 300.75\n";
    let n = inoise::Noise::PERLIN;
    let f =
        |lacunarity, gain, offset| inoise::Fractal { octaves: 4, lacunarity, gain, offset, ..inoise::Fractal::DEFAULT };
    for (args, want) in [
        (&["--octaves", "4", "--lacunarity", "-2"][..], n.fbm(p, &f(-2.0, 0.5, 1.0))),
        (&["--octaves", "4", "--lacunarity=-2"], n.fbm(p, &f(-2.0, 0.5, 1.0))),
        (&["--octaves", "4", "--gain", "-.5"], n.fbm(p, &f(2.0, -0.5, 1.0))),
        (&["--octaves", "4", "--gain", "-5e-1"], n.fbm(p, &f(2.0, -0.5, 1.0))),
        (&["--octaves", "4", "--gain=-0.5"], n.fbm(p, &f(2.0, -0.5, 1.0))),
        (&["--octaves", "4", "--shape", "ridged", "--offset", "-0.25"], n.ridged(p, &f(2.0, 0.5, -0.25))),
        (
            &["--octaves", "4", "--shape", "turbulence", "--lacunarity", "-1.5", "--gain", "-0.75"],
            n.turbulence(p, &f(-1.5, -0.75, 1.0)),
        ),
    ] {
        assert_eq!(stdout(&eval(args, line)), format!("{want}\n"), "{args:?}");
    }
}

// A long line is neither echoed whole nor read without limit.
#[test]
fn a_long_line_is_quoted_briefly() {
    let long_field = format!("1 2 {}\n", "z".repeat(60_000));
    let too_long = format!("1 2 {}\n", "3".repeat(10 << 20));
    for (input, why) in [
        (long_field, "z\"... (60000 bytes) is not a number: \"1 2 zzz"),
        (too_long, "line 1: longer than 65536 bytes, which no point `x y z` needs; it starts \"1 2 333"),
    ] {
        let (code, err) = code_and_stderr(&eval(&[], &input));
        assert_eq!(code, Some(2), "{}", &err[..err.len().min(500)]);
        assert!(err.len() < 1000, "{} bytes of error: {}...", err.len(), &err[..500]);
        assert!(err.contains("inoise: line 1: ") && err.contains(why), "{err}");
    }
    // A comment may be as long as it likes.
    let o = eval(&[], &format!("#{}\n3.14 42 7\n", "x".repeat(10 << 20)));
    assert_eq!(stdout(&o), "0.13691995878400012\n");
}

#[test]
fn an_endless_line_is_refused_in_bounded_memory() {
    use std::os::unix::process::CommandExt;
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_inoise"));
    cmd.args(["eval", "--input", "/dev/zero"]);
    // 2 GiB of address space, as in the issue: reading the endless line whole aborted there.
    // SAFETY: setrlimit is async-signal-safe and touches no memory of the parent.
    unsafe {
        cmd.pre_exec(|| {
            let limit = libc::rlimit { rlim_cur: 2 << 30, rlim_max: 2 << 30 };
            match libc::setrlimit(libc::RLIMIT_AS, &limit) {
                0 => Ok(()),
                _ => Err(std::io::Error::last_os_error()),
            }
        });
    }
    let (code, err) = code_and_stderr(&cmd.output().unwrap());
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("line 1: longer than 65536 bytes"), "{err}");
    assert!(err.contains(r#"it starts "\0\0\0"#), "{err}");
}

/// Runs `inoise eval --impl vk` on `n` generated points, checks that it prints one line per
/// point (a sample of them against the f32 profile) and returns its peak RSS in kB (`wait4`'s
/// rusage for that child alone). Input is generated and output consumed as they stream, so that
/// this process stays small: a child's peak includes its parent's at the spawn.
fn device_peak_rss_kb(n: usize) -> libc::c_long {
    use std::io::{BufRead, BufReader};
    let point = |i: usize| [(i % 1999) as f32 * 0.37 - 300.0, (i % 997) as f32 * 1.5, (i / 1000) as f32 * -0.25];
    #[allow(clippy::zombie_processes, reason = "reaped by wait4 below, which also gives its rusage")]
    let mut child = Command::new(env!("CARGO_BIN_EXE_inoise"))
        .args(["eval", "--impl", "vk"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run inoise");
    let mut pipe = std::io::BufWriter::new(child.stdin.take().unwrap());
    let writer = std::thread::spawn(move || {
        for i in 0..n {
            let p = point(i);
            writeln!(pipe, "{} {} {}", p[0], p[1], p[2]).expect("write points");
        }
    });
    let mut stderr = child.stderr.take().unwrap();
    let errors = std::thread::spawn(move || std::io::read_to_string(&mut stderr).unwrap_or_default());
    let mut count = 0;
    for (i, line) in BufReader::new(child.stdout.take().unwrap()).lines().enumerate() {
        let line = line.unwrap();
        if i % 9973 == 0 || i + 1 == n {
            let p = point(i);
            assert_eq!(line, inoise::noise3_f32(p[0], p[1], p[2]).to_string(), "point {i} {p:?}");
        }
        count += 1;
    }
    writer.join().unwrap();
    let (mut status, mut usage) = (0, unsafe { std::mem::zeroed::<libc::rusage>() });
    // SAFETY: wait4 reaps our own child and writes one int and one rusage to valid pointers;
    // `child` is not waited for again.
    let pid = unsafe { libc::wait4(child.id() as libc::pid_t, &mut status, 0, &mut usage) };
    assert_eq!(pid, child.id() as libc::pid_t, "wait4: {}", std::io::Error::last_os_error());
    let err = errors.join().unwrap();
    assert!(libc::WIFEXITED(status) && libc::WEXITSTATUS(status) == 0, "inoise eval --impl vk failed: {err}");
    assert_eq!(count, n, "one line out per point");
    usage.ru_maxrss
}

// `--impl vk` runs the input in chunks, so its memory does not grow with it.
#[test]
fn device_eval_streams_in_bounded_memory() {
    let floor = device_peak_rss_kb(1);
    let peak = device_peak_rss_kb(2_000_000);
    // Measured on lavapipe (peak RSS from wait4, as here): one point 78 MB (the driver and
    // LLVM); before streaming 2M points took 219 MB (1M 152 MB, 10M 653 MB: about 55 MB a
    // million points above that floor); streamed in chunks of 2^18 points, 100 MB at 1M, 2M
    // and 10M alike, 21 MB above the floor. The limit, 64 MB above the floor, is three chunks'
    // worth and less than half of the 141 MB that holding 2M points cost; measuring from the
    // floor keeps a driver's own size out of it.
    let excess = peak - floor;
    assert!(excess < 64 << 10, "peak RSS {peak} kB, {excess} kB above one point's: --impl vk holds more than a chunk");
}

// A bad option fails before any input is read (stdin stays open and
// empty here: reading it would block, and the watchdog would end the test).
#[test]
fn bad_options_fail_before_any_input_is_read() {
    for (args, why) in [
        (&["--impl", "vk", "--octaves", "3"][..], "fractal sums"),
        (&["--impl", "vk", "--module", "no_such_kernel"], "no module"),
        (&["--impl", "vk", "--device", "no-such-device-name"], "no-such-device-name"),
        (&["--gain", "0.3"], "applies only to a fractal sum"),
    ] {
        let mut child = spawn_eval(args);
        let stdin = child.stdin.take();
        // A watchdog, not a timing assertion: 120 s is far beyond what refusing an option takes
        // (milliseconds; opening lavapipe well under a second) and only ends a child that hangs.
        let start = std::time::Instant::now();
        while child.try_wait().unwrap().is_none() {
            if start.elapsed() > std::time::Duration::from_secs(120) {
                child.kill().ok();
                panic!("{args:?}: still waiting for input after 120 s instead of refusing the option");
            }
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        drop(stdin);
        let (code, err) = code_and_stderr(&child.wait_with_output().unwrap());
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(err.contains(why), "{args:?}: {err}");
    }
}

// An option that would do nothing is a usage error that says why.
#[test]
fn options_that_do_not_apply_are_refused() {
    for (args, why) in [
        (&["--module", "noise_hash"][..], "--module applies only with --impl vk"),
        (&["--impl", "f32", "--device", "0"], "--device applies only with --impl vk"),
        (&["--fence-timeout", "5"], "--fence-timeout applies only with --impl vk"),
        (&["--gain", "0.4"], "--gain applies only to a fractal sum"),
        (&["--classic", "--lacunarity", "3"], "--lacunarity applies only to a fractal sum"),
        (&["--octaves", "3", "--offset", "0.5"], "--offset is the ridge height of --shape ridged"),
        (&["--expanded", "--gradient"], "cannot be used with"),
    ] {
        let (code, err) = code_and_stderr(&eval(args, "1 2 3\n"));
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(err.contains(why), "{args:?}: {err}");
    }
    // Where they apply they are taken.
    let vk = eval(&["--impl", "vk", "--device", "default", "--fence-timeout", "30"], "3.14 42 7\n");
    assert_eq!(stdout(&vk), format!("{}\n", inoise::noise3_f32(3.14, 42.0, 7.0)));
}

/// Output errors from the device path are the same as the CPU's: `/dev/full` is exit 3.
#[test]
fn device_eval_to_a_full_disk_is_exit_3() {
    let full = std::fs::OpenOptions::new().write(true).open("/dev/full").expect("/dev/full");
    let mut child = Command::new(env!("CARGO_BIN_EXE_inoise"))
        .args(["eval", "--impl", "vk"])
        .stdin(Stdio::piped())
        .stdout(full)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The command stops reading at the first failed write.
    let _ = child.stdin.take().unwrap().write_all("0.5 0.25 0.125\n".repeat(100_000).as_bytes());
    let (code, err) = code_and_stderr(&child.wait_with_output().unwrap());
    assert_eq!(code, Some(3), "{err}");
    assert!(err.contains("cannot write to standard output"), "{err}");
}

// `--dims 2` reads `x y` lines and is the 3-D function at z = 0.

/// Coordinates for the 2-D/3-D comparison: cell corners and centres, negative and huge
/// values, signed zeros, subnormals, the edge of i32, NaN and infinities.
fn plane_points() -> Vec<String> {
    let specials = [
        "0",
        "-0",
        "0.5",
        "-0.5",
        "1",
        "-1",
        "3.14",
        "42",
        "255.75",
        "256",
        "-256.25",
        "1e-310",
        "-1e-40",
        "1e-7",
        "123456.789",
        "2147483647.5",
        "-2147483648.5",
        "1e300",
        "-1e300",
        "inf",
        "-inf",
        "NaN",
    ];
    let mut lines = Vec::new();
    for x in specials {
        for y in specials {
            lines.push(format!("{x} {y}"));
        }
    }
    // And a spread of ordinary points.
    for i in 0..500 {
        let x = (i as f64 * 0.7548776662466927).fract() * 600.0 - 300.0;
        let y = (i as f64 * 0.5698402909980532).fract() * 40.0 - 20.0;
        lines.push(format!("{x} {y}"));
    }
    lines
}

/// Whether two printed numbers are the same bits, or both zeros (2-D noise equals the 3-D
/// function at z = 0 up to the sign of a zero, docs/SPEC.md §14).
fn same_number(a: &str, b: &str) -> bool {
    a == b || (a.parse::<f64>() == Ok(0.0) && b.parse::<f64>() == Ok(0.0))
}

#[test]
fn dims_2_equals_the_3d_function_at_z_0() {
    let points = plane_points();
    let input2: String = points.iter().map(|p| format!("{p}\n")).collect();
    let input3: String = points.iter().map(|p| format!("{p} 0\n")).collect();
    for imp in ["ref", "f32"] {
        for (opts2, opts3, fields) in [
            (&[][..], &[][..], 1),
            (&["--gradient"], &["--gradient"], 3),
            (&["--seed", "77"], &["--seed", "77"], 1),
            (&["--seed", "77", "--gradient"], &["--seed", "77", "--gradient"], 3),
            // The third period is never sampled at z = 0: any value gives the same face.
            (&["--period", "5,12"], &["--period", "5,12,3"], 1),
            (&["--period", "256,1", "--gradient"], &["--period", "256,1,256", "--gradient"], 3),
            (
                &["--octaves", "5", "--frequency", "0.75", "--gain", "-0.6"],
                &["--octaves", "5", "--frequency", "0.75", "--gain", "-0.6"],
                1,
            ),
            (
                &["--octaves", "3", "--shape", "ridged", "--normalize"],
                &["--octaves", "3", "--shape", "ridged", "--normalize"],
                1,
            ),
        ] {
            let two = eval(&[&["--impl", imp, "--dims", "2"], opts2].concat(), &input2);
            let three = eval(&[&["--impl", imp], opts3].concat(), &input3);
            let (two, three) = (stdout(&two), stdout(&three));
            assert_eq!(two.lines().count(), points.len(), "{imp} {opts2:?}");
            for ((p, a), b) in points.iter().zip(two.lines()).zip(three.lines()) {
                let (a, b): (Vec<&str>, Vec<&str>) = (a.split(' ').collect(), b.split(' ').collect());
                assert_eq!(a.len(), fields, "{imp} {opts2:?} at {p}: {a:?}");
                for k in 0..fields {
                    assert!(same_number(a[k], b[k]), "{imp} {opts2:?} at {p}: 2-D {a:?}, 3-D at z = 0 {b:?}");
                }
            }
        }
    }
}

#[test]
fn dims_2_gives_the_library_values() {
    let p = [1.25f64, -7.5];
    let line = "1.25 -7.5\n";
    let n = inoise::Noise::seeded(3).periodic([6, 9, 256]).unwrap();
    let o = eval(&["--dims", "2", "--seed", "3", "--period", "6,9"], line);
    assert_eq!(stdout(&o), format!("{}\n", n.noise2(p)));
    let g = inoise::noise2_grad_f32(1.25, -7.5);
    let o = eval(&["--dims", "2", "--impl", "f32", "--gradient"], line);
    assert_eq!(stdout(&o), format!("{} {} {}\n", g[0], g[1], g[2]));
}

#[test]
fn dims_2_refuses_a_line_that_is_not_two_numbers() {
    for (input, why) in [
        ("1 2\n1 2 0\n", "line 2: expected two numbers `x y` (--dims 2), found 3"),
        ("0.5\n", "line 1: expected two numbers `x y` (--dims 2), found 1"),
        ("1 zebra\n", "line 1: \"zebra\" is not a number"),
    ] {
        for imp in ["ref", "f32"] {
            let (code, err) = code_and_stderr(&eval(&["--dims", "2", "--impl", imp], input));
            assert_eq!(code, Some(2), "{input:?}: {err}");
            assert!(err.contains(why), "{imp} {input:?}: {err}");
        }
    }
    // The default is still three.
    let (code, err) = code_and_stderr(&eval(&[], "1 2\n"));
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("expected three numbers `x y z`, found 2"), "{err}");
}

#[test]
fn dims_2_options_that_do_not_fit_are_refused() {
    for (args, why) in [
        (&["--dims", "2", "--period", "4,4,4"][..], "--dims 2 takes two periods"),
        (&["--period", "4,4"], "--period needs three periods PX,PY,PZ"),
        (&["--dims", "2", "--classic"], "--classic has no 2-D form"),
        (&["--dims", "2", "--expanded"], "--expanded has no 2-D form"),
        (&["--dims", "4"], "--dims"),
        (&["--dims", "2", "--period", "4"], "expected periods"),
    ] {
        let (code, err) = code_and_stderr(&eval(args, "1 2\n"));
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(err.contains(why), "{args:?}: {err}");
    }
}

// --frequency and --normalize, in 2-D and 3-D, as the library computes them.
#[test]
fn frequency_and_normalize_give_the_library_values() {
    use inoise::{Fractal, Noise, Shape};
    let (p3, p2) = ([1.25f64, -7.5, 30.75], [1.25f64, -7.5]);
    let (q3, q2) = ([1.25f32, -7.5, 30.75], [1.25f32, -7.5]);
    let n = Noise::seeded(5);
    for (name, shape) in [("fbm", Shape::Fbm), ("turbulence", Shape::Turbulence), ("ridged", Shape::Ridged)] {
        for (extra, frequency, normalize) in [
            (&["--frequency", "0.37"][..], 0.37f64, false),
            (&["--normalize"], 1.0, false),
            (&["--frequency", "-3", "--normalize", "--gain", "0.7"], -3.0, true),
        ] {
            let normalize = normalize || extra.contains(&"--normalize");
            let gain = if extra.contains(&"0.7") { 0.7 } else { 0.5 };
            let f = Fractal { octaves: 4, frequency, gain, normalize, ..Fractal::DEFAULT };
            let f32_of = |v: f64| v as f32 as f64;
            let g = Fractal { frequency: f32_of(frequency), gain: f32_of(gain), ..f };
            let args = |imp: &'static str, dims: &'static str| {
                [&["--impl", imp, "--dims", dims, "--octaves", "4", "--shape", name, "--seed", "5"], extra].concat()
            };
            for (imp, dims, line, want) in [
                ("ref", "3", "1.25 -7.5 30.75\n", n.fractal(p3, &f, shape).to_string()),
                ("ref", "2", "1.25 -7.5\n", n.fractal2(p2, &f, shape).to_string()),
                ("f32", "3", "1.25 -7.5 30.75\n", n.fractal(q3, &g, shape).to_string()),
                ("f32", "2", "1.25 -7.5\n", n.fractal2(q2, &g, shape).to_string()),
            ] {
                let a = args(imp, dims);
                assert_eq!(stdout(&eval(&a, line)), format!("{want}\n"), "{a:?}");
            }
        }
    }
}

/// The same options checked without the library's fractal code: one octave at frequency F
/// is the noise at the scaled point, and normalising multiplies by 1 / (1 + gain + ...).
#[test]
fn frequency_and_normalize_follow_their_definitions() {
    // 1 octave at frequency 2.5: noise(p * 2.5), with p * 2.5 exact here.
    let o = eval(&["--octaves", "1", "--frequency", "2.5"], "1.25 -7.5 30.75\n");
    assert_eq!(stdout(&o), format!("{}\n", inoise::noise3(3.125, -18.75, 76.875)));
    let o = eval(&["--dims", "2", "--octaves", "1", "--frequency", "2.5"], "1.25 -7.5\n");
    assert_eq!(stdout(&o), format!("{}\n", inoise::noise3(3.125, -18.75, 0.0)));
    // Three octaves of gain 0.5 sum to 1.75: normalised = plain * (1 / 1.75).
    for dims in ["2", "3"] {
        let line = if dims == "2" { "0.3 -4.1\n" } else { "0.3 -4.1 9.9\n" };
        let plain: f64 =
            stdout(&eval(&["--dims", dims, "--octaves", "3", "--shape", "turbulence"], line)).trim().parse().unwrap();
        let normed: f64 =
            stdout(&eval(&["--dims", dims, "--octaves", "3", "--shape", "turbulence", "--normalize"], line))
                .trim()
                .parse()
                .unwrap();
        assert_eq!(normed, plain * (1.0 / 1.75), "--dims {dims}");
        assert!(normed < plain && normed > 0.0, "--dims {dims}: {plain} -> {normed}");
    }
}

#[test]
fn frequency_and_normalize_are_checked() {
    for (args, why) in [
        (&["--frequency", "2"][..], "--frequency applies only to a fractal sum"),
        (&["--normalize"], "--normalize applies only to a fractal sum"),
        (&["--dims", "2", "--normalize"], "--normalize applies only to a fractal sum"),
        (&["--octaves", "3", "--frequency", "nan"], "is not a finite number"),
        (&["--octaves", "3", "--frequency=-inf"], "is not a finite number"),
        // 1 + (-1) = 0: nothing to divide by.
        (&["--octaves", "2", "--gain", "-1", "--normalize"], "sum of the amplitudes, which is 0"),
        (&["--dims", "2", "--octaves", "4", "--shape", "ridged", "--gain", "-1", "--normalize"], "which is 0"),
        (&["--impl", "f32", "--octaves", "2", "--gain", "-1", "--normalize"], "which is 0"),
        (&["--impl", "f32", "--octaves", "3", "--gain", "1e30", "--normalize"], "overflows f32"),
        (&["--octaves", "3", "--gain", "1e200", "--normalize"], "overflows f64"),
        (&["--impl", "f32", "--octaves", "3", "--frequency", "1e39"], "--frequency 1e39 overflows f32"),
    ] {
        let (code, err) = code_and_stderr(&eval(args, "1 2 3\n"));
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(err.contains(why), "{args:?}: {err}");
    }
    // Without --normalize an amplitude sum of 0 is a valid sum.
    let o = eval(&["--octaves", "2", "--gain", "-1"], "1.25 -7.5 30.75\n");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// `--impl vk --dims 2` on the default Vulkan device (lavapipe here) prints what the CPU's
/// f32 profile prints, bit for bit, with Perlin's table and a seeded one. Fails without a device.
#[test]
fn device_eval_dims_2_equals_the_f32_profile() {
    // The ordinary points of the 2-D corpus and finite specials: cell corners, signed zeros,
    // a subnormal (lavapipe preserves them), far from the origin.
    let corners = ["0", "-0", "0.5", "-0.5", "1", "255.75", "256", "-256.25", "-1e-40", "1e-7", "123456.789"];
    let mut input: String = corners.iter().flat_map(|x| corners.iter().map(move |y| format!("{x} {y}\n"))).collect();
    input.extend(plane_points().into_iter().skip(22 * 22).map(|p| format!("{p}\n")));
    for opts in [&[][..], &["--gradient"], &["--seed", "9"], &["--seed", "9", "--gradient"]] {
        let vk = eval(&[&["--impl", "vk", "--dims", "2"], opts].concat(), &input);
        assert!(
            vk.status.success(),
            "--impl vk --dims 2 {opts:?} failed (a Vulkan device is needed: apt-get install mesa-vulkan-drivers libvulkan1): {}",
            String::from_utf8_lossy(&vk.stderr)
        );
        let cpu = eval(&[&["--impl", "f32", "--dims", "2"], opts].concat(), &input);
        let (vk, cpu) = (stdout(&vk), stdout(&cpu));
        assert_eq!(vk.lines().count(), input.lines().count(), "{opts:?}");
        for ((p, a), b) in input.lines().zip(vk.lines()).zip(cpu.lines()) {
            assert_eq!(a, b, "{opts:?} at {p}: device vs f32 profile");
        }
    }
}

#[test]
fn device_eval_dims_2_refuses_what_no_kernel_computes() {
    for (opts, why) in [
        (&["--period", "4,4"][..], "2-D periodic noise"),
        (&["--octaves", "3"], "fractal sums"),
        (&["--gradient", "--module", "noise2"], "not what the options ask for"),
    ] {
        let (code, err) = code_and_stderr(&eval(&[&["--impl", "vk", "--dims", "2"][..], opts].concat(), "1 2\n"));
        assert_eq!(code, Some(2), "{opts:?}: {err}");
        assert!(err.contains(why), "{opts:?}: {err}");
    }
}
