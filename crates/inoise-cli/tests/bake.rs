//! `inoise bake` end to end: the files decoded with the `png` and `exr` crates and held
//! against the library's tiling fractals (`inoise::Noise::tiled2` / `tiled3`), the seams,
//! and every bad argument against exit status 2 with nothing left behind.

use inoise::{Fractal, Noise, Shape};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bake(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_inoise")).arg("bake").args(args).output().expect("run inoise")
}

fn ok(o: &Output) -> String {
    assert!(o.status.success(), "inoise bake failed: {}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout.clone()).unwrap()
}

fn code_and_stderr(o: &Output) -> (Option<i32>, String) {
    (o.status.code(), String::from_utf8_lossy(&o.stderr).into_owned())
}

fn dir() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

fn path(d: &tempfile::TempDir, name: &str) -> PathBuf {
    d.path().join(name)
}

/// The file names in `d`, hidden ones (the temporary files) included.
fn listing(d: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(d).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

/// The step between pixels as the texture defines it: `period / size` rounded once to f32.
fn scale(period: u32, size: u32) -> f32 {
    (period as f64 / size as f64) as f32
}

/// The 16-bit grey level of `v` over `[lo, hi]`, from the definition in docs/BAKE.md.
fn level(v: f32, lo: f64, hi: f64) -> u16 {
    (((v as f64 - lo) / (hi - lo)).clamp(0.0, 1.0) * 65535.0).round() as u16
}

/// A 16-bit grayscale PNG as read back: its size and its samples, row by row.
struct Gray16 {
    width: u32,
    height: u32,
    samples: Vec<u16>,
}

impl Gray16 {
    fn dimensions(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    fn get(&self, x: u32, y: u32) -> u16 {
        self.samples[(y * self.width + x) as usize]
    }

    /// `(x, y, sample)` for every pixel, row by row.
    fn enumerate(&self) -> impl Iterator<Item = (u32, u32, u16)> + '_ {
        self.samples.iter().enumerate().map(|(i, &v)| (i as u32 % self.width, i as u32 / self.width, v))
    }
}

fn read_png16(p: &Path) -> Gray16 {
    let file = std::io::BufReader::new(std::fs::File::open(p).unwrap());
    let mut r = png::Decoder::new(file).read_info().unwrap();
    let info = r.info();
    let (width, height) = (info.width, info.height);
    assert_eq!(
        (info.color_type, info.bit_depth),
        (png::ColorType::Grayscale, png::BitDepth::Sixteen),
        "{} is not 16-bit grayscale",
        p.display()
    );
    let mut buf = vec![0; r.output_buffer_size().unwrap()];
    let frame = r.next_frame(&mut buf).unwrap();
    let samples = buf[..frame.buffer_size()].chunks_exact(2).map(|b| u16::from_be_bytes([b[0], b[1]])).collect();
    Gray16 { width, height, samples }
}

/// The one channel of an EXR: its name, size and f32 samples.
fn read_exr(p: &Path) -> (String, (usize, usize), Vec<f32>) {
    use exr::prelude::*;
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_file(p)
        .unwrap();
    let layer = image.layer_data;
    assert_eq!(layer.channel_data.list.len(), 1, "one channel");
    let c = &layer.channel_data.list[0];
    let FlatSamples::F32(values) = &c.sample_data else { panic!("channel {} is not f32", c.name) };
    (c.name.to_string(), (layer.size.0, layer.size.1), values.clone())
}

// The tile engines ask for first: `inoise bake --size 256 --period 8 --out tile.png` writes a
// 256x256 16-bit PNG that tiles.
#[test]
fn the_issue_s_tile_is_a_16_bit_png_that_tiles() {
    let d = dir();
    let out = path(&d, "tile.png");
    let o = bake(&["--size", "256", "--period", "8", "--out", out.to_str().unwrap()]);
    assert!(ok(&o).contains("16-bit grayscale PNG, 256x256"));
    let img = read_png16(&out);
    assert_eq!(img.dimensions(), (256, 256));
    // Only the output is there: the temporary file was renamed.
    assert_eq!(listing(d.path()), ["tile.png"]);

    // Every pixel is periodic noise at (px * scale, py * scale), mapped over [-1, 1].
    let n = Noise::PERLIN.periodic([8, 8, 256]).unwrap();
    let s = scale(8, 256);
    for (x, y, px) in img.enumerate() {
        let v = n.noise2([x as f32 * s, y as f32 * s]);
        assert_eq!(px, level(v, -1.0, 1.0), "pixel ({x}, {y}): noise {v}");
    }
    // Column 256 (and row 256), one step past the last, is column 0 again, bit for bit.
    let f = Fractal { octaves: 1, ..Fractal::DEFAULT };
    for k in 0..=256u32 {
        let t = k as f32 * s;
        let at = |x: f32, y: f32| Noise::PERLIN.tiled2([x, y], &f, Shape::Fbm, [8, 8]).unwrap().to_bits();
        assert_eq!(at(256.0 * s, t), at(0.0, t), "column 256 at row {k}");
        assert_eq!(at(t, 256.0 * s), at(t, 0.0), "row 256 at column {k}");
    }
    assert_seamless(&img);
}

/// The step from the last column to the first (and the last row to the first) is like the
/// steps between neighbouring columns (rows): no larger than the largest of them, and its
/// mean within a factor of two of theirs.
fn assert_seamless(img: &Gray16) {
    let (w, h) = img.dimensions();
    let g = |x: u32, y: u32| img.get(x % w, y % h) as f64;
    for (axis, len, other) in [("column", w, h), ("row", h, w)] {
        let step = |i: u32, j: u32| match axis {
            "column" => (g(i + 1, j) - g(i, j)).abs(),
            _ => (g(j, i + 1) - g(j, i)).abs(),
        };
        let inner: Vec<f64> =
            (0..len - 1).flat_map(|i| (0..other).map(move |j| (i, j))).map(|(i, j)| step(i, j)).collect();
        let seam: Vec<f64> = (0..other).map(|j| step(len - 1, j)).collect();
        let max = |v: &[f64]| v.iter().cloned().fold(0.0, f64::max);
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        assert!(max(&seam) <= max(&inner), "{axis} seam: max step {} > {}", max(&seam), max(&inner));
        let ratio = mean(&seam) / mean(&inner);
        assert!((0.5..2.0).contains(&ratio), "{axis} seam: mean step {} vs {} inside", mean(&seam), mean(&inner));
    }
}

#[test]
fn a_fractal_png_is_the_library_s_tiling_fractal() {
    let d = dir();
    let out = path(&d, "ridged.png");
    let args = [
        "--size",
        "128,64",
        "--period",
        "4,2",
        "--octaves",
        "5",
        "--shape",
        "ridged",
        "--gain",
        "0.6",
        "--offset",
        "0.9",
        "--seed",
        "11",
        "--normalize",
        "--range",
        "0,1.5",
        "--quiet",
        "--out",
    ];
    ok(&bake(&[&args[..], &[out.to_str().unwrap()]].concat()));
    let img = read_png16(&out);
    assert_eq!(img.dimensions(), (128, 64));
    let f = Fractal { octaves: 5, gain: 0.6f32 as f64, offset: 0.9f32 as f64, normalize: true, ..Fractal::DEFAULT };
    let n = Noise::seeded(11);
    let (sx, sy) = (scale(4, 128), scale(2, 64));
    for (x, y, px) in img.enumerate() {
        let v = n.tiled2([x as f32 * sx, y as f32 * sy], &f, Shape::Ridged, [4, 2]).unwrap();
        assert_eq!(px, level(v, 0.0, 1.5), "pixel ({x}, {y})");
    }
    assert_seamless(&img);
}

#[test]
fn an_exr_holds_the_f32_values_themselves() {
    let d = dir();
    let out = path(&d, "fbm.exr");
    ok(&bake(&[
        "--size",
        "96,40",
        "--period",
        "6,5",
        "--octaves",
        "3",
        "--gain",
        "-0.5",
        "--lacunarity",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]));
    let (name, size, values) = read_exr(&out);
    assert_eq!((name.as_str(), size), ("Y", (96, 40)));
    let f = Fractal { octaves: 3, gain: -0.5, ..Fractal::DEFAULT };
    let (sx, sy) = (scale(6, 96), scale(5, 40));
    for (i, v) in values.iter().enumerate() {
        let (x, y) = ((i % 96) as f32, (i / 96) as f32);
        let want = Noise::PERLIN.tiled2([x * sx, y * sy], &f, Shape::Fbm, [6, 5]).unwrap();
        assert_eq!(v.to_bits(), want.to_bits(), "pixel {i}: {v} vs {want}");
    }
    // --format says what the extension does not.
    let raw = path(&d, "fbm.data");
    ok(&bake(&["--size", "8", "--period", "2", "--format", "exr", "--out", raw.to_str().unwrap()]));
    assert_eq!(read_exr(&raw).1, (8, 8));
}

#[test]
fn a_volume_is_a_stack_of_slices_that_tiles_in_z() {
    let d = dir();
    let (w, h, depth) = (16u32, 12u32, 8u32);
    let exr = path(&d, "volume.exr");
    let png = path(&d, "volume.png");
    for out in [&exr, &png] {
        let o = bake(&[
            "--size",
            "16,12,8",
            "--period",
            "4,3,2",
            "--octaves",
            "2",
            "--shape",
            "turbulence",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(ok(&o).contains("16x12x8 volume as a 16x96 image"));
    }
    let (_, size, values) = read_exr(&exr);
    assert_eq!(size, (16, 96), "slice z at rows z*12..(z+1)*12");
    let f = Fractal { octaves: 2, ..Fractal::DEFAULT };
    let s = [scale(4, w), scale(3, h), scale(2, depth)];
    let at = |x: u32, y: u32, z: u32| {
        let p = [x as f32 * s[0], y as f32 * s[1], z as f32 * s[2]];
        Noise::PERLIN.tiled3(p, &f, Shape::Turbulence, [4, 3, 2]).unwrap()
    };
    for (i, v) in values.iter().enumerate() {
        let i = i as u32;
        let (x, y, z) = (i % w, (i / w) % h, i / (w * h));
        assert_eq!(v.to_bits(), at(x, y, z).to_bits(), "voxel ({x}, {y}, {z})");
    }
    let img = read_png16(&png);
    assert_eq!(img.dimensions(), (16, 96));
    for (i, px) in img.samples.iter().enumerate() {
        assert_eq!(*px, level(values[i], -1.0, 1.0), "voxel {i}");
    }
    // Slice `depth` (one past the last) is slice 0, bit for bit (scale 2/8 is exact).
    for y in 0..h {
        for x in 0..w {
            assert_eq!(at(x, y, depth).to_bits(), at(x, y, 0).to_bits(), "({x}, {y}) past the last slice");
        }
    }
    // The step from the last slice to the first is like the steps between slices.
    let v = |x: u32, y: u32, z: u32| values[(x + w * (y + h * (z % depth))) as usize] as f64;
    let steps = |z: u32| -> f64 {
        (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).map(|(x, y)| (v(x, y, z + 1) - v(x, y, z)).abs()).sum()
    };
    let inner: Vec<f64> = (0..depth - 1).map(steps).collect();
    let seam = steps(depth - 1);
    let max = inner.iter().cloned().fold(0.0, f64::max);
    let min = inner.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(seam <= max * 1.5 && seam >= min * 0.5, "seam {seam}, between slices {min}..{max}");
}

#[test]
fn an_existing_file_is_replaced_whole() {
    let d = dir();
    let out = path(&d, "t.png");
    std::fs::write(&out, b"old").unwrap();
    ok(&bake(&["--size", "4", "--period", "1", "--out", out.to_str().unwrap()]));
    assert_eq!(read_png16(&out).dimensions(), (4, 4));
    assert_eq!(listing(d.path()), ["t.png"]);
}

/// Every bad argument is exit status 2 with a message, and leaves nothing in the directory
/// (an existing file of that name is left as it was).
#[test]
fn bad_arguments_are_exit_2_and_leave_no_file() {
    let d = dir();
    let keep = path(&d, "keep.png");
    std::fs::write(&keep, b"keep me").unwrap();
    let file_dir = path(&d, "plain-file");
    std::fs::write(&file_dir, b"").unwrap();
    let keep_s = keep.to_str().unwrap().to_string();
    let in_dir = |name: &str| path(&d, name).to_str().unwrap().to_string();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec!["--size".into(), "0".into()], "side 0 (axis x) is outside 1..=16384"),
        (vec!["--size".into(), "16,0".into()], "side 0 (axis y)"),
        (vec!["--size".into(), "16385".into()], "outside 1..=16384"),
        (vec!["--size".into(), "16384,8192".into()], "more than the 67108864"),
        (vec!["--size".into(), "1,2,3,4".into()], "at most three numbers"),
        (vec!["--size".into(), "x".into()], "is not a whole number"),
        (vec!["--period".into(), "0".into()], "0 cells (axis x) is outside 1..=256"),
        (vec!["--period".into(), "257".into()], "outside 1..=256"),
        (vec!["--period".into(), "4,4,4".into()], "a 2-D texture takes P or PX,PY"),
        (vec!["--size".into(), "8,8,8".into(), "--period".into(), "4,4".into()], "a volume"),
        // 64 * 2^2 = 256 is the last octave that fits; the fourth would need 512.
        (vec!["--period".into(), "64".into(), "--octaves".into(), "4".into()], "octave 3 would need a period of 512"),
        (
            vec!["--period".into(), "3".into(), "--octaves".into(), "2".into(), "--lacunarity".into(), "1.5".into()],
            "octave 1 would need a period of 4.5",
        ),
        (vec!["--octaves".into(), "0".into()], "--octaves"),
        (
            vec!["--octaves".into(), "2".into(), "--gain".into(), "-1".into(), "--normalize".into()],
            "sum of the amplitudes, which is 0",
        ),
        (
            vec!["--octaves".into(), "3".into(), "--lacunarity".into(), "1".into(), "--gain".into(), "1e30".into()],
            "overflow f32",
        ),
        (vec!["--gain".into(), "nan".into()], "is not a finite f32"),
        (vec!["--lacunarity".into(), "1e39".into()], "is not a finite f32"),
        (vec!["--offset".into(), "0.5".into()], "--offset is the ridge height of --shape ridged"),
        (vec!["--shape".into(), "billow".into()], "billow"),
        (vec!["--range".into(), "1,1".into()], "must be below HI"),
        (vec!["--range".into(), "0".into()], "expected LO,HI"),
        (vec!["--range".into(), "0,inf".into()], "not a finite number"),
        (vec!["--device".into(), "0".into()], "--device applies only with --impl vk"),
        (vec!["--fence-timeout".into(), "5".into()], "--fence-timeout applies only with --impl vk"),
        (vec!["--format".into(), "bmp".into()], "bmp"),
        (vec!["--frequency".into(), "2".into()], "--frequency"),
        // Each octave adds (offset - |n|)^2 = 9e76 here: past f32, every pixel infinite.
        (
            vec!["--shape".into(), "ridged".into(), "--offset".into(), "3e38".into(), "--octaves".into(), "2".into()],
            "the sum can reach 1.350e77, past f32's largest value 3.403e38",
        ),
        (
            vec!["--shape".into(), "ridged".into(), "--offset".into(), "2e19".into()],
            "so the texture would hold infinities; lower --offset or --gain",
        ),
    ];
    for (args, why) in cases {
        let all: Vec<&str> = args.iter().map(String::as_str).chain(["--out", &keep_s]).collect();
        let (code, err) = code_and_stderr(&bake(&all));
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(err.contains(why), "{args:?}: {err}");
        assert_eq!(std::fs::read(&keep).unwrap(), b"keep me", "{args:?} touched the file");
    }
    for (out, extra, why) in [
        (in_dir("t.jpg"), None, "unknown extension .jpg"),
        (in_dir("t"), None, "no extension"),
        (in_dir("t.exr"), Some("--range=-2,2"), "--range maps values to PNG grey levels"),
        (in_dir("missing/t.png"), None, "does not exist"),
        (format!("{}/t.png", file_dir.display()), None, "plain-file is not a directory"),
        (d.path().to_str().unwrap().to_string(), None, "is a directory"),
        ("/proc/inoise-bake-test.png".to_string(), None, "cannot write in /proc"),
    ] {
        let mut args = vec!["--out", out.as_str()];
        args.extend(extra);
        let (code, err) = code_and_stderr(&bake(&args));
        assert_eq!(code, Some(2), "{out}: {err}");
        assert!(err.contains(why), "{out}: {err}");
    }
    assert_eq!(listing(d.path()), ["keep.png", "plain-file"], "nothing left behind");
}

/// `--out` names a regular file, which the finished texture replaces, or a new name: a
/// symbolic link, a FIFO, a directory (also spelled with a trailing `/`) is refused before any
/// pixel is computed, and left as it was.
#[cfg(unix)]
#[test]
fn anything_but_a_regular_file_at_out_is_refused_and_left_alone() {
    let d = dir();
    let target = path(&d, "target.png");
    std::fs::write(&target, b"the link's target").unwrap();
    let link = path(&d, "link.png");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let fifo = path(&d, "fifo.png");
    let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: mkfifo reads the path it is given.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    let slash = format!("{}/", path(&d, "new.png").display());
    // A device that does not exist: were --out checked only after the device is opened (or
    // the texture computed), the error would be about the device.
    let before_any_work = ["--impl", "vk", "--device", "no-such-device"];
    for (out, why) in [
        (link.to_str().unwrap(), "is a symbolic link; bake writes only to a regular file or a new name"),
        (fifo.to_str().unwrap(), "is a FIFO; bake writes only to a regular file or a new name"),
        (slash.as_str(), "ends with `/`, so it names a directory"),
    ] {
        let mut args = vec!["--out", out, "--format", "png"];
        args.extend(before_any_work);
        let (code, err) = code_and_stderr(&bake(&args));
        assert_eq!(code, Some(2), "{out}: {err}");
        assert!(err.contains(why) && !err.contains("no Vulkan device"), "{out}: {err}");
    }
    let meta = std::fs::symlink_metadata(&link).unwrap();
    assert!(meta.file_type().is_symlink(), "the link is still a link");
    assert_eq!(std::fs::read(&target).unwrap(), b"the link's target");
    use std::os::unix::fs::FileTypeExt as _;
    assert!(std::fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo(), "the FIFO is still a FIFO");
    assert_eq!(listing(d.path()), ["fifo.png", "link.png", "target.png"], "nothing made");
}

/// `--impl vk` on the default Vulkan device (lavapipe here) writes the same files as the
/// CPU, byte for byte: the same f32 bits, encoded alike. Fails without a device.
#[test]
fn device_bake_gives_the_cpu_s_bits() {
    let d = dir();
    for (name, args) in [
        ("tile.png", &["--size", "256", "--period", "8"][..]),
        ("fbm.exr", &["--size", "200,120", "--period", "5,3", "--octaves", "5", "--normalize", "--seed", "4"]),
        (
            "ridged.exr",
            &[
                "--size",
                "96",
                "--period",
                "2",
                "--octaves",
                "4",
                "--shape",
                "ridged",
                "--lacunarity",
                "3",
                "--gain",
                "-0.7",
                "--offset",
                "0.8",
            ],
        ),
        (
            "turb.png",
            &[
                "--size",
                "64,32",
                "--period",
                "1,2",
                "--octaves",
                "6",
                "--shape",
                "turbulence",
                "--lacunarity",
                "2",
                "--range",
                "0,1.2",
            ],
        ),
        ("volume.exr", &["--size", "24,16,20", "--period", "3,2,5", "--octaves", "3", "--seed", "2002"]),
        // More pixels than one dispatch of the runner (2^20) holds.
        ("big.exr", &["--size", "1100,1000", "--period", "11,10", "--octaves", "2"]),
    ] {
        let (cpu, vk) = (path(&d, &format!("cpu-{name}")), path(&d, &format!("vk-{name}")));
        ok(&bake(&[args, &["--out", cpu.to_str().unwrap()]].concat()));
        let o = bake(&[args, &["--impl", "vk", "--out", vk.to_str().unwrap()]].concat());
        assert!(
            o.status.success(),
            "--impl vk {args:?} failed (a Vulkan device is needed: apt-get install mesa-vulkan-drivers libvulkan1): {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(String::from_utf8_lossy(&o.stdout).contains(" by tiled"), "{}", String::from_utf8_lossy(&o.stdout));
        if name.ends_with(".exr") {
            let (a, b) = (read_exr(&cpu).2, read_exr(&vk).2);
            let diff = a.iter().zip(&b).position(|(x, y)| x.to_bits() != y.to_bits());
            assert_eq!(diff, None, "{args:?}: pixel {diff:?} differs");
        }
        assert!(std::fs::read(&cpu).unwrap() == std::fs::read(&vk).unwrap(), "{args:?}: the files differ");
    }
}

#[test]
fn device_options_apply_only_with_impl_vk_and_a_bad_device_leaves_no_file() {
    let d = dir();
    let out = path(&d, "t.png");
    let (code, err) =
        code_and_stderr(&bake(&["--impl", "vk", "--device", "no-such-device", "--out", out.to_str().unwrap()]));
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("no-such-device"), "{err}");
    assert!(listing(d.path()).is_empty());
}

/// Ctrl-C (SIGINT), SIGTERM or SIGHUP during a bake removes the temporary file: the process
/// ends with `128 + signal` and leaves nothing.
#[cfg(unix)]
#[test]
fn a_signal_during_the_bake_leaves_no_file() {
    for signal in [libc::SIGINT, libc::SIGTERM, libc::SIGHUP] {
        let d = dir();
        let out = path(&d, "big.exr");
        // Long enough on two cores (seconds) that the signal comes while it works.
        let mut child = Command::new(env!("CARGO_BIN_EXE_inoise"))
            .args(["bake", "--size", "8192", "--period", "32", "--octaves", "4", "--quiet", "--out"])
            .arg(&out)
            .stdout(std::process::Stdio::null())
            .spawn()
            .unwrap();
        // A watchdog, not a timing assertion: wait for the temporary file to appear.
        let start = std::time::Instant::now();
        while listing(d.path()).is_empty() {
            assert!(child.try_wait().unwrap().is_none(), "the bake ended before it could be interrupted");
            assert!(start.elapsed() < std::time::Duration::from_secs(120), "no temporary file after 120 s");
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        // SAFETY: kill sends a signal to our own child, which has not been waited for.
        assert_eq!(unsafe { libc::kill(child.id() as libc::pid_t, signal) }, 0);
        let status = child.wait().unwrap();
        assert_eq!(status.code(), Some(128 + signal), "signal {signal}: {status:?}");
        assert_eq!(listing(d.path()), Vec::<String>::new(), "signal {signal} left a file");
    }
}
