//! `inoise check` on the shipped point and cell kernels as users build them: rebuilt from their
//! GLSL sources and defines with `glslc -O` (names stripped, functions inlined) and
//! `glslc -O -g` (`OpLine`s between the types and the code, the sources in `OpSource`), and the
//! shipped `.spv` through `spirv-opt -O` and `spirv-opt --strip-debug`. Each rebuild must pass
//! bit for bit, or, where its float operations really lack `NoContraction`, be refused as not
//! certifiable with their number; which one is read from the rebuild's `spirv-dis` text, not from
//! the checker. A module whose kind its interface tells (Improved Noise and its gradient,
//! periodic noise, the 2-D gradient, the cell kernels, the shared-table kernels) is checked as
//! `check --module FILE`; classic noise, its gradient and 2-D noise have the interface of
//! Improved Noise, so they are checked as `check --module FILE --computes F`. No test here is
//! skipped when a tool is missing: it fails, naming the tool.

use inoise_shaders::{CellFn, Check, Kind, PointFn};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

/// Runs a tool; fails the test, naming it, when it is missing or refuses. Returns stdout.
fn run(cmd: &mut Command) -> Vec<u8> {
    let tool = cmd.get_program().to_string_lossy().into_owned();
    let o = cmd.output().unwrap_or_else(|e| panic!("{tool} (on PATH; `cargo xtask setup` installs it): {e}"));
    assert!(o.status.success(), "{tool} {:?} failed:\n{}", cmd.get_args().collect::<Vec<_>>(), text(&o));
    o.stdout
}

/// The four rebuilds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Rebuild {
    GlslcO,
    GlslcOg,
    SpirvOptO,
    StripDebug,
}

impl Rebuild {
    const ALL: [Rebuild; 4] = [Rebuild::GlslcO, Rebuild::GlslcOg, Rebuild::SpirvOptO, Rebuild::StripDebug];

    fn label(self) -> &'static str {
        match self {
            Rebuild::GlslcO => "glslc -O",
            Rebuild::GlslcOg => "glslc -O -g",
            Rebuild::SpirvOptO => "spirv-opt -O",
            Rebuild::StripDebug => "spirv-opt --strip-debug",
        }
    }

    fn suffix(self) -> &'static str {
        match self {
            Rebuild::GlslcO => "glslc_O",
            Rebuild::GlslcOg => "glslc_O_g",
            Rebuild::SpirvOptO => "opt_O",
            Rebuild::StripDebug => "strip_debug",
        }
    }

    /// Builds `m` this way into `dir`, with glslc given the defines and include directory the
    /// xtask gives glslang (`xtask/src/shaders.rs`: `-V --target-env vulkan1.0 -Iglsl -D...`).
    fn build(self, m: &inoise_shaders::Module, dir: &Path) -> PathBuf {
        let out = dir.join(format!("{}.{}.spv", m.name, self.suffix()));
        let shipped = root().join(format!("spirv/{}.spv", m.name));
        let mut cmd = match self {
            Rebuild::GlslcO | Rebuild::GlslcOg => {
                let mut c = Command::new("glslc");
                c.arg("-O");
                if self == Rebuild::GlslcOg {
                    c.arg("-g");
                }
                c.arg("--target-env=vulkan1.0").arg(format!("-I{}", root().join("glsl").display()));
                c.args(m.defines.iter().map(|d| format!("-D{d}"))).arg(root().join(m.source));
                c
            }
            Rebuild::SpirvOptO => {
                let mut c = Command::new("spirv-opt");
                c.arg("-O").arg(shipped);
                c
            }
            Rebuild::StripDebug => {
                let mut c = Command::new("spirv-opt");
                c.arg("--strip-debug").arg(shipped);
                c
            }
        };
        run(cmd.arg("-o").arg(&out));
        run(Command::new("spirv-val").args(["--target-env", "vulkan1.0"]).arg(&out));
        out
    }
}

/// What `spirv-dis` shows: the float operations the contraction audit is defined on (SPEC §13)
/// whose result is not decorated `NoContraction`, plus the explicit `Fma`s.
fn lacking_no_contraction(spv: &Path) -> usize {
    const OPS: &[&str] = &[
        "OpFAdd",
        "OpFSub",
        "OpFMul",
        "OpDot",
        "OpVectorTimesScalar",
        "OpMatrixTimesScalar",
        "OpVectorTimesMatrix",
        "OpMatrixTimesVector",
        "OpMatrixTimesMatrix",
        "OpOuterProduct",
    ];
    let dis = String::from_utf8_lossy(&run(Command::new("spirv-dis").arg("--raw-id").arg(spv))).into_owned();
    let decorated: std::collections::HashSet<&str> =
        dis.lines().filter_map(|l| l.trim().strip_prefix("OpDecorate ")?.strip_suffix(" NoContraction")).collect();
    let mut lacking = 0;
    for line in dis.lines() {
        let Some((id, rest)) = line.trim().split_once(" = ") else { continue };
        let mut words = rest.split_whitespace();
        let op = words.next().unwrap_or("");
        if OPS.contains(&op) && !decorated.contains(id) {
            lacking += 1;
        }
        if op == "OpExtInst" && words.nth(2) == Some("Fma") {
            lacking += 1;
        }
    }
    lacking
}

/// The verdict the checker must give a module with `lacking` such operations.
fn expected_verdict(lacking: usize) -> String {
    if lacking == 0 { "pass".into() } else { format!("not certifiable: {lacking} float operations lack NoContraction") }
}

/// Whether `check --module FILE` can tell the module's kind from its interface.
fn by_interface(kind: Kind) -> bool {
    matches!(
        kind,
        Kind::Point(
            PointFn::Noise | PointFn::NoiseExpanded | PointFn::NoiseGrad | PointFn::NoisePeriodic | PointFn::Noise2Grad
        ) | Kind::Cell(CellFn::Noise | CellFn::NoiseGrad)
    )
}

/// The `--computes` value of a module whose interface does not tell its function.
fn computes(kind: Kind) -> &'static str {
    match kind {
        Kind::Point(PointFn::Classic) => "classic",
        Kind::Point(PointFn::ClassicGrad) => "classic-grad",
        Kind::Point(PointFn::Noise2) => "noise2",
        other => panic!("{other:?}: its interface tells it"),
    }
}

/// One checked rebuild: the module, how it was built, the file, the verdict `spirv-dis` implies,
/// and the `check` arguments that name it (`--module FILE`, and `--computes F` where needed).
struct Case {
    module: &'static str,
    rebuild: String,
    file: PathBuf,
    want: String,
    args: Vec<String>,
}

/// `inoise check --quiet --points 500 --json J ARGS`: exit status and each row's (module, verdict).
fn check(dir: &Path, tag: &str, args: &[&str]) -> (Option<i32>, Vec<(String, String)>, String) {
    let json = dir.join(format!("{tag}.json"));
    let o = Command::new(env!("CARGO_BIN_EXE_inoise"))
        .args(["check", "--quiet", "--points", "500", "--json"])
        .arg(&json)
        .args(args)
        .output()
        .expect("run inoise");
    let rows = std::fs::read_to_string(&json)
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|v| {
            let rows = v["modules"].as_array()?.iter().map(|r| {
                (r["module"].as_str().unwrap_or("").to_string(), r["verdict"].as_str().unwrap_or("").to_string())
            });
            Some(rows.collect())
        })
        .unwrap_or_default();
    (o.status.code(), rows, text(&o))
}

#[test]
fn optimised_and_debug_builds_of_every_point_and_cell_kernel_pass_or_lack_no_contraction() {
    let dir = tempfile::tempdir().unwrap();
    let modules: Vec<&inoise_shaders::Module> = inoise_shaders::MODULES
        .iter()
        .copied()
        .filter(|m| matches!(m.kind, Kind::Point(_) | Kind::Cell(_)) && m.check == Check::Exact)
        .collect();
    assert_eq!(modules.len(), 17, "the point and cell kernels checked bit for bit");

    let mut cases = Vec::new();
    for m in &modules {
        for r in Rebuild::ALL {
            let file = r.build(m, dir.path());
            let want = expected_verdict(lacking_no_contraction(&file));
            let mut args = vec!["--module".into(), file.display().to_string()];
            let rebuild = if by_interface(m.kind) {
                r.label().to_string()
            } else {
                let computes = computes(m.kind);
                args.extend(["--computes".into(), computes.into()]);
                format!("{} (--computes {computes})", r.label())
            };
            cases.push(Case { module: m.name, rebuild, file, want, args });
        }
    }
    // A module whose NoContraction decorations are really gone (removed from the disassembly of
    // the shipped module through spirv-opt -O and reassembled) must be refused, not passed.
    let optimised = cases.iter().find(|c| c.module == "noise_hash" && c.rebuild == "spirv-opt -O").unwrap();
    let dis =
        String::from_utf8_lossy(&run(Command::new("spirv-dis").arg("--raw-id").arg(&optimised.file))).into_owned();
    let kept: String = dis.lines().filter(|l| !l.ends_with(" NoContraction")).map(|l| format!("{l}\n")).collect();
    let asm = dir.path().join("dropped.spvasm");
    std::fs::write(&asm, kept).unwrap();
    let dropped = dir.path().join("noise_hash.dropped.spv");
    run(Command::new("spirv-as")
        .args(["--target-env", "vulkan1.0", "--preserve-numeric-ids", "-o"])
        .arg(&dropped)
        .arg(&asm));
    let want = expected_verdict(lacking_no_contraction(&dropped));
    assert_ne!(want, "pass", "the decorations were removed");
    let args = vec!["--module".into(), dropped.display().to_string()];
    cases.push(Case {
        module: "noise_hash",
        rebuild: "spirv-opt -O, NoContraction removed".into(),
        file: dropped,
        want,
        args,
    });

    // One `check` a case, as many at a time as there are cores (lavapipe's own threads share them).
    let workers = std::thread::available_parallelism().map_or(2, |n| n.get()).min(4);
    let next = std::sync::atomic::AtomicUsize::new(0);
    let results: std::sync::Mutex<Vec<_>> = Default::default();
    std::thread::scope(|s| {
        for _ in 0..workers {
            s.spawn(|| {
                loop {
                    let k = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some(c) = cases.get(k) else { break };
                    let args: Vec<&str> = c.args.iter().map(String::as_str).collect();
                    let r = check(dir.path(), &format!("case{k}"), &args);
                    results.lock().unwrap().push((k, r));
                }
            });
        }
    });

    let mut table = vec![format!("{:<22} {:<38} {:>4}  verdict", "module", "rebuild", "exit")];
    let mut problems = Vec::new();
    let mut results = results.into_inner().unwrap();
    results.sort_by_key(|(k, _)| *k);
    for (k, (status, rows, log)) in results {
        let c = &cases[k];
        let verdict = rows.first().map_or("(no row)", |r| r.1.as_str());
        table.push(format!("{:<22} {:<38} {:>4}  {verdict}", c.module, c.rebuild, status.map_or(-1, |s| s)));
        let want_status = if c.want == "pass" { 0 } else { 1 };
        if (status, rows.len(), verdict) != (Some(want_status), 1, c.want.as_str()) {
            problems.push(format!(
                "{} ({}): exit {status:?}, verdict {verdict:?}; want exit {want_status}, {:?}\n{log}",
                c.module, c.rebuild, c.want
            ));
        }
    }
    eprintln!("{}", table.join("\n"));
    assert!(problems.is_empty(), "{}", problems.join("\n\n"));
}

/// `--computes` names what the interface cannot tell; one the interface cannot compute, or one
/// given for a shipped module, is a usage error. Without it classic noise is compared with
/// Improved Noise, and fails.
#[test]
fn computes_names_the_function_the_interface_cannot_tell() {
    let classic = root().join("spirv/classic.spv");
    let run = |extra: &[&str]| {
        let o = Command::new(env!("CARGO_BIN_EXE_inoise"))
            .args(["check", "--quiet", "--points", "200", "--module"])
            .arg(&classic)
            .args(extra)
            .output()
            .expect("run inoise");
        (o.status.code(), text(&o))
    };
    let (code, out) = run(&["--computes", "classic"]);
    assert_eq!(code, Some(0), "{out}");
    assert!(out.contains("1 passed, 0 failed"), "{out}");
    let (code, out) = run(&[]);
    assert_eq!(code, Some(1), "compared with Improved Noise: {out}");
    assert!(out.contains("values differ"), "{out}");
    let (code, out) = run(&["--computes", "cell"]);
    assert_eq!(code, Some(2), "{out}");
    assert!(out.contains("--computes cell: the module's interface is that of"), "{out}");
    let o = Command::new(env!("CARGO_BIN_EXE_inoise"))
        .args(["check", "--quiet", "--module", "classic", "--computes", "classic"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("--computes applies to a .spv file"), "{}", text(&o));
}
