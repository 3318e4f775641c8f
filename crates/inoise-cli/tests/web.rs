//! `inoise web` end to end: the page written with `--points 1000`, served from 127.0.0.1 and
//! run by headless Chromium on its SwiftShader WebGPU adapter; the results it POSTs are held to
//! the definition of the corpora and to `inoise check --api wgpu` on SwiftShader. Also the page
//! without WebGPU, and the usage errors of `--out`.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, channel};
use std::time::Duration;

const CHROMIUM: &str = "/usr/bin/chromium";
/// Points a corpus: 8 corpora of it plus 6 golden points, and the cell corpus for cell kernels.
const POINTS: u64 = 1000;
/// How long Chromium may take before the test gives up on it: a watchdog, not a measure.
const WATCHDOG: Duration = Duration::from_secs(300);

fn inoise(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_inoise")).args(args).output().expect("run inoise")
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

fn temp_dir(what: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("inoise-web-{what}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// The cargo target directory: the test executable is `<target>/<profile>/deps/web-<hash>`.
fn target_dir() -> PathBuf {
    let exe = PathBuf::from(env!("CARGO_BIN_EXE_inoise"));
    exe.ancestors().nth(2).expect("<target>/<profile>/inoise").to_path_buf()
}

/// A static server of `dir` on an ephemeral port of 127.0.0.1 that hands the body of every
/// POST to `/results` to the receiver.
struct Server {
    port: u16,
    results: Receiver<String>,
    server: Arc<tiny_http::Server>,
}

impl Server {
    fn start(dir: &Path) -> Server {
        let server = Arc::new(tiny_http::Server::http("127.0.0.1:0").expect("bind 127.0.0.1"));
        let port = server.server_addr().to_ip().expect("an IP address").port();
        let (tx, results) = channel();
        let (s, dir) = (Arc::clone(&server), dir.to_path_buf());
        std::thread::spawn(move || {
            for mut request in s.incoming_requests() {
                let url = request.url().split('?').next().unwrap_or("").to_string();
                if *request.method() == tiny_http::Method::Post && url == "/results" {
                    let mut body = String::new();
                    let _ = request.as_reader().read_to_string(&mut body);
                    let _ = request.respond(tiny_http::Response::empty(204));
                    let _ = tx.send(body);
                    continue;
                }
                let rel = url.trim_start_matches('/');
                let path = dir.join(rel);
                let response = match std::fs::read(&path) {
                    Ok(bytes) if !rel.split('/').any(|c| c == "..") => {
                        let kind = match path.extension().and_then(|e| e.to_str()) {
                            Some("html") => "text/html; charset=utf-8",
                            Some("js") => "text/javascript",
                            Some("json") => "application/json",
                            Some("wgsl") => "text/plain; charset=utf-8",
                            _ => "application/octet-stream",
                        };
                        let header = tiny_http::Header::from_bytes("Content-Type", kind).expect("a header");
                        tiny_http::Response::from_data(bytes).with_header(header)
                    }
                    _ => tiny_http::Response::from_data(b"not found".to_vec()).with_status_code(404),
                };
                let _ = request.respond(response);
            }
        });
        Server { port, results, server }
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        self.server.unblock();
    }
}

/// Headless Chromium on `url` with `flags`, in a process group of its own, until the page
/// POSTs its results (or the watchdog ends it); Chromium and its children are then killed.
fn chromium_results(server: &Server, flags: &[&str]) -> Value {
    chromium_results_at(server, flags, "127.0.0.1")
}

/// [`chromium_results`] with the page's URL on `host` (which `flags` map to 127.0.0.1).
fn chromium_results_at(server: &Server, flags: &[&str], host: &str) -> Value {
    assert!(Path::new(CHROMIUM).exists(), "install chromium: cargo xtask setup ({CHROMIUM} is missing)");
    let profile = temp_dir(&format!("profile-{}", server.port));
    let log = profile.with_extension("log");
    let mut child = {
        use std::os::unix::process::CommandExt as _;
        Command::new(CHROMIUM)
            .args(["--headless=new", "--no-sandbox", "--disable-gpu-sandbox", "--no-first-run"])
            .args(["--no-default-browser-check", "--disable-background-networking", "--disable-extensions"])
            .args(flags)
            .arg(format!("--user-data-dir={}", profile.display()))
            .arg(format!("http://{host}:{}/index.html", server.port))
            .stdout(Stdio::null())
            .stderr(std::fs::File::create(&log).expect("chromium's log"))
            .process_group(0)
            .spawn()
            .expect("start chromium")
    };
    let got = server.results.recv_timeout(WATCHDOG);
    // SAFETY: kill(2) on the process group this test created for Chromium.
    unsafe { libc::kill(-(child.id() as i32), libc::SIGKILL) };
    let _ = child.wait();
    let stderr = std::fs::read_to_string(&log).unwrap_or_default();
    let _ = std::fs::remove_dir_all(&profile);
    let _ = std::fs::remove_file(&log);
    let body = got.unwrap_or_else(|_| {
        let tail: String =
            stderr.lines().rev().take(30).collect::<Vec<_>>().into_iter().rev().collect::<Vec<_>>().join("\n");
        panic!("the page posted no results within {WATCHDOG:?}; chromium's stderr ends:\n{tail}")
    });
    serde_json::from_str(&body).unwrap_or_else(|e| panic!("the page's results are not JSON ({e}): {body}"))
}

/// The flags that give headless Chromium WebGPU on SwiftShader (docs: DESIGN §3).
const WEBGPU: [&str; 5] = [
    "--enable-unsafe-webgpu",
    "--enable-features=Vulkan",
    "--use-vulkan=swiftshader",
    "--use-webgpu-adapter=swiftshader",
    "--use-angle=swiftshader",
];

fn write_page(dir: &Path, points: u64) {
    let o = inoise(&["web", "--out", dir.to_str().unwrap(), "--points", &points.to_string()]);
    assert!(o.status.success(), "inoise web: {}", text(&o));
}

/// Every module of `inoise check --api wgpu --device swiftshader --points 1000`, by name.
fn cli_rows() -> Result<Vec<Value>, String> {
    let icd = target_dir().join("swiftshader/vk_swiftshader_icd.json");
    if !icd.exists() {
        return Err(format!("no SwiftShader at {}: cargo xtask setup", icd.display()));
    }
    let json = temp_dir("cli").with_extension("json");
    let o = Command::new(env!("CARGO_BIN_EXE_inoise"))
        .args(["check", "--api", "wgpu", "--device", "swiftshader", "--quiet", "--points", &POINTS.to_string()])
        .arg("--json")
        .arg(&json)
        .env("VK_ADD_DRIVER_FILES", &icd)
        .output()
        .expect("run inoise check");
    let read = std::fs::read_to_string(&json);
    let _ = std::fs::remove_file(&json);
    let j: Value = match read {
        Ok(s) => serde_json::from_str(&s).map_err(|e| e.to_string())?,
        Err(_) => return Err(format!("inoise check --api wgpu wrote no JSON ({:?}): {}", o.status.code(), text(&o))),
    };
    Ok(j["modules"].as_array().cloned().unwrap_or_default())
}

#[test]
fn page_in_headless_chromium_gives_the_verdicts_of_the_cli() {
    let dir = temp_dir("page");
    write_page(&dir, POINTS);
    let server = Server::start(&dir);
    let r = chromium_results(&server, &WEBGPU);
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(r["webgpu"], true, "{r:#}");
    let adapter = &r["adapter"];
    println!("adapter: {adapter}");
    let modules = r["modules"].as_array().expect("modules");
    let names: Vec<&str> = inoise_shaders::wgsl_kernels().map(|(n, _)| n).collect();
    assert_eq!(modules.iter().map(|m| m["module"].as_str().unwrap_or("")).collect::<Vec<_>>(), names);
    // What the corpora are by definition: 6 golden points and 8 corpora of POINTS, and the
    // cell corpus of POINTS before them for a cell kernel; every output compared.
    for m in modules {
        let name = m["module"].as_str().unwrap();
        let module = inoise_shaders::module(name).expect("a shipped module");
        let cell = matches!(module.kind, inoise_shaders::Kind::Cell(_));
        let points = 6 + 8 * POINTS + if cell { POINTS } else { 0 };
        println!("{name}: {} points, {} exact, {}", m["points"], m["exact"], m["verdict"]);
        assert_eq!(m["points"], points, "{name}: {m:#}");
        assert_eq!(m["values"], points * u64::from(module.kind.outputs()), "{name}: {m:#}");
        let v = m["verdict"].as_str().unwrap_or("");
        assert!(v.starts_with(&format!("pass ({}", inoise_cli::webgpu::CAVEAT)), "{name}: {v}; {m:#}");
        assert_eq!(m["slice_mismatches"], 0, "{name}: the picture's slice: {m:#}");
    }
    // The CLI on the same SwiftShader, through wgpu: the same verdict for every kernel.
    let cli = cli_rows().unwrap_or_else(|e| panic!("inoise check --api wgpu gave no rows to compare with: {e}"));
    for m in modules {
        let name = m["module"].as_str().unwrap();
        let row = cli.iter().find(|c| c["module"] == name).unwrap_or_else(|| panic!("{name}: no row of the CLI"));
        assert_eq!(m["verdict"], row["verdict"], "{name}: the page vs inoise check --api wgpu");
        assert_eq!(m["points"], row["points"], "{name}");
    }
}

/// The page's own comparison, held to a known answer: one expected value of one kernel made
/// one ULP off (in both mirrors) fails that kernel alone, with that value, and one pixel of
/// another kernel's slice shows in its picture's count alone.
#[test]
fn page_finds_a_value_made_one_ulp_off_and_only_there() {
    let dir = temp_dir("ulp");
    write_page(&dir, 1);
    let flip = |file: &str, index: usize| {
        let path = dir.join(file);
        let mut bytes = std::fs::read(&path).unwrap();
        let word = u32::from_le_bytes(bytes[4 * index..4 * index + 4].try_into().unwrap());
        // The golden points are normal values: the next float up is one ULP away.
        bytes[4 * index..4 * index + 4].copy_from_slice(&(word + 1).to_le_bytes());
        std::fs::write(&path, bytes).unwrap();
    };
    for mirror in ["f32", "ftz"] {
        flip(&format!("expected/noise_grad.{mirror}.bin"), 1);
        flip(&format!("expected/classic.slice.{mirror}.bin"), 1000);
    }
    let server = Server::start(&dir);
    let r = chromium_results(&server, &WEBGPU);
    let _ = std::fs::remove_dir_all(&dir);
    for m in r["modules"].as_array().expect("modules") {
        let name = m["module"].as_str().unwrap();
        let v = m["verdict"].as_str().unwrap_or("");
        match name {
            "noise_grad" => {
                assert_eq!(v, "FAIL (1 values differ)", "{m:#}");
                assert_eq!(m["max_ulp"], 1, "{m:#}");
                let first = &m["mismatches"][0];
                assert_eq!((&first["index"], &first["component"], &first["ulp"]), (&0.into(), &1.into(), &1.into()));
            }
            _ => assert!(v.starts_with("pass ("), "{name}: {v}"),
        }
        let slice = if name == "classic" { 1 } else { 0 };
        assert_eq!(m["slice_mismatches"], slice, "{name}: {m:#}");
    }
}

#[test]
fn page_without_webgpu_says_so() {
    let dir = temp_dir("nogpu");
    write_page(&dir, 1);
    let server = Server::start(&dir);
    // WebGPU is for secure contexts: on a plain http:// host that is not this machine's name
    // there is no navigator.gpu. Without the browser feature, navigator.gpu gives no adapter.
    let resolve = "--host-resolver-rules=MAP inoise.test 127.0.0.1";
    // (`--enable-unsafe-webgpu` would override `--disable-features=WebGPU`: it is left out.)
    for (flags, host, says) in [
        (&[resolve, WEBGPU[0]][..], "inoise.test", "offers no WebGPU (navigator.gpu is missing"),
        (&["--disable-features=WebGPU"][..], "127.0.0.1", "gives no adapter (requestAdapter returned null)"),
    ] {
        let flag = flags[0];
        let r = chromium_results_at(&server, flags, host);
        assert_eq!(r["webgpu"], false, "{flag}: {r:#}");
        let error = r["error"].as_str().unwrap_or("");
        println!("{flag}: the page says: {error}");
        assert!(error.contains(says), "{flag}: {error}");
        assert_eq!(r["modules"], serde_json::json!([]), "{flag}: {r:#}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn out_that_is_a_file_or_a_foreign_directory_is_refused_with_status_2() {
    let file = temp_dir("file");
    std::fs::write(&file, "mine").unwrap();
    let o = inoise(&["web", "--out", file.to_str().unwrap(), "--points", "1"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("not a directory"), "{}", text(&o));
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "mine");
    // A directory that cannot be created (under a file).
    let o = inoise(&["web", "--out", file.join("page").to_str().unwrap(), "--points", "1"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("--out"), "{}", text(&o));
    std::fs::remove_file(&file).unwrap();
    // A directory of someone else's files is left as it is.
    let dir = temp_dir("foreign");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("index.html"), "mine").unwrap();
    let o = inoise(&["web", "--out", dir.to_str().unwrap(), "--points", "1"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("not empty"), "{}", text(&o));
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
    assert_eq!(std::fs::read_to_string(dir.join("index.html")).unwrap(), "mine");
    // A page written before is written again, and a file of the user's beside it kept.
    std::fs::remove_dir_all(&dir).unwrap();
    write_page(&dir, 1);
    std::fs::write(dir.join("notes.txt"), "mine").unwrap();
    write_page(&dir, 2);
    assert_eq!(std::fs::read_to_string(dir.join("notes.txt")).unwrap(), "mine");
    let manifest: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["points_per_corpus"], 2);
    std::fs::remove_dir_all(&dir).unwrap();
}
