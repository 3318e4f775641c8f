//! SwiftShader, the second Vulkan implementation the project checks against. Debian ships it
//! inside `chromium-common`; the xtask downloads that package with `apt-get download` (no
//! install, no Chromium), extracts it with `dpkg -x` and keeps only the driver and its ICD json,
//! side by side, in `<target>/swiftshader/` (the json's `library_path` is `./libvk_swiftshader.so`,
//! relative to the json, so nothing is rewritten). SwiftShader is optional: when it cannot be
//! fetched, setup says so and everything still runs on lavapipe.
//!
//! The loader sees it only when asked: the xtask's own SwiftShader passes add the json with
//! `VK_ADD_DRIVER_FILES` (which keeps the system's drivers; the loader lists added drivers
//! first) and pick the device by name, never as `default`. Every other run, and every user who
//! does not export the variable, keeps the default device it had.

use anyhow::{Context as _, Result, bail, ensure};
use std::fmt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The Debian package that ships SwiftShader.
pub const PACKAGE: &str = "chromium-common";
/// The driver library and its ICD manifest, in the package and in the cache.
pub const LIBRARY: &str = "libvk_swiftshader.so";
pub const ICD_JSON: &str = "vk_swiftshader_icd.json";
/// Where the package keeps them.
const IN_PACKAGE: &str = "usr/lib/chromium";
/// The cache's record of the package version its two files came from.
const VERSION_FILE: &str = "VERSION";
/// The Vulkan loader variable that adds a driver to the system's ones (measured to work on 1.3.239).
pub const LOADER_VAR: &str = "VK_ADD_DRIVER_FILES";
/// The `--device` / `INOISE_TEST_DEVICE` selector that picks it (a name substring).
pub const SELECTOR: &str = "swiftshader";

/// The cache directory of a target directory.
pub fn cache_in(target_dir: &Path) -> Cache {
    Cache { dir: target_dir.join("swiftshader") }
}

/// The ICD json of the cache under the workspace's target directory, if the cache is complete.
/// Fetches nothing (that is `cargo xtask setup`).
pub fn icd() -> Option<PathBuf> {
    let cache = cache_in(&crate::target_dir().ok()?);
    match cache.state() {
        State::Complete { .. } => Some(cache.icd()),
        _ => None,
    }
}

/// `cargo xtask setup`'s part: make sure the cache is there and current. Never fails: a
/// SwiftShader that cannot be had is a message, and lavapipe still runs.
pub fn setup() {
    let outcome = match crate::target_dir() {
        Ok(target) => ensure_cache(&cache_in(&target), &Apt),
        Err(e) => Outcome::Unavailable {
            reason: format!("cannot find the cargo target directory: {e:#}"),
            by_hand: by_hand(Path::new("target/swiftshader")),
        },
    };
    match outcome.icd() {
        None => eprintln!("setup: {outcome}"),
        Some(icd) => {
            println!("setup: {outcome}");
            println!("setup: to use it: export {LOADER_VAR}={} and pass --device {SELECTOR}", icd.display());
        }
    }
}

/// A cache directory: `libvk_swiftshader.so`, `vk_swiftshader_icd.json`, `VERSION`.
#[derive(Clone, Debug)]
pub struct Cache {
    pub dir: PathBuf,
}

/// What a cache directory holds.
#[derive(Debug, PartialEq)]
pub enum State {
    Missing,
    Complete { version: String },
    Broken { reason: String },
}

impl Cache {
    pub fn icd(&self) -> PathBuf {
        self.dir.join(ICD_JSON)
    }

    pub fn state(&self) -> State {
        if !self.dir.exists() {
            return State::Missing;
        }
        match self.check() {
            Ok(version) => State::Complete { version },
            Err(e) => State::Broken { reason: format!("{e:#}") },
        }
    }

    /// The recorded version, if the driver, its json and the record are all there and agree.
    fn check(&self) -> Result<String> {
        let json = self.icd();
        let text = std::fs::read_to_string(&json).with_context(|| format!("no {ICD_JSON}"))?;
        let value: serde_json::Value =
            serde_json::from_str(&text).with_context(|| format!("{ICD_JSON} is not JSON"))?;
        let lib =
            value["ICD"]["library_path"].as_str().with_context(|| format!("{ICD_JSON} has no ICD.library_path"))?;
        let lib_path = self.dir.join(lib);
        let size = std::fs::metadata(&lib_path).map(|m| m.len()).unwrap_or(0);
        ensure!(size > 0, "{ICD_JSON} names {lib}, which is missing or empty");
        let version = std::fs::read_to_string(self.dir.join(VERSION_FILE))
            .with_context(|| format!("no {VERSION_FILE} record"))?
            .trim()
            .to_string();
        ensure!(!version.is_empty(), "the {VERSION_FILE} record is empty");
        Ok(version)
    }
}

/// Where the package comes from: `apt-get` here, a stand-in in the tests.
pub trait PackageSource {
    /// The version the package source would deliver now, if it can tell without the network.
    fn candidate(&self) -> Option<String>;
    /// Downloads the package's `.deb` into `dir` and returns its path.
    fn download(&self, dir: &Path) -> Result<PathBuf>;
}

/// The ordinary Debian package client.
pub struct Apt;

impl PackageSource for Apt {
    fn candidate(&self) -> Option<String> {
        let out = Command::new("apt-cache").args(["policy", PACKAGE]).output().ok()?;
        let text = String::from_utf8_lossy(&out.stdout);
        let candidate = text.lines().find_map(|l| l.trim().strip_prefix("Candidate:"))?.trim();
        (!candidate.is_empty() && candidate != "(none)").then(|| candidate.to_string())
    }

    fn download(&self, dir: &Path) -> Result<PathBuf> {
        let download = || Command::new("apt-get").args(["download", PACKAGE]).current_dir(dir).output();
        let mut out = download().context("cannot run apt-get")?;
        if !out.status.success() && list_is_missing_or_stale(&out) && is_root() {
            // The package lists are missing (a fresh container) or name a version the mirror
            // no longer has: refresh them once, as root only, and try again.
            println!("setup: `apt-get download {PACKAGE}` needs fresh package lists: running `apt-get update`");
            let update = Command::new("apt-get").arg("update").output().context("cannot run apt-get update")?;
            ensure!(update.status.success(), "`apt-get update` failed:\n{}", last_lines(&update));
            out = download().context("cannot run apt-get")?;
        }
        ensure!(out.status.success(), "`apt-get download {PACKAGE}` failed ({}):\n{}", out.status, last_lines(&out));
        find_deb(dir)
    }
}

fn list_is_missing_or_stale(out: &Output) -> bool {
    let err = String::from_utf8_lossy(&out.stderr);
    ["Unable to locate package", "has no installation candidate", "Can't select", "404"].iter().any(|s| err.contains(s))
}

fn is_root() -> bool {
    Command::new("id").arg("-u").output().map(|o| String::from_utf8_lossy(&o.stdout).trim() == "0").unwrap_or(false)
}

/// The last few lines of a command's stderr (then stdout), indented, for a message.
fn last_lines(out: &Output) -> String {
    let text = format!("{}{}", String::from_utf8_lossy(&out.stderr), String::from_utf8_lossy(&out.stdout));
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    lines[lines.len().saturating_sub(4)..].iter().map(|l| format!("      {l}")).collect::<Vec<_>>().join("\n")
}

fn find_deb(dir: &Path) -> Result<PathBuf> {
    let debs: Vec<PathBuf> = std::fs::read_dir(dir)?
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "deb"))
        .collect();
    match debs.as_slice() {
        [one] => Ok(one.clone()),
        _ => bail!("expected one .deb in {} after the download, found {}", dir.display(), debs.len()),
    }
}

/// What setup did with the cache.
#[derive(Debug)]
pub enum Outcome {
    /// Already there and current: nothing downloaded.
    Cached { version: String, icd: PathBuf },
    /// Downloaded and extracted now (`replaced`: the reason the old cache was not kept).
    Fetched { version: String, icd: PathBuf, replaced: Option<String> },
    /// A complete cache kept although the source offers another version it could not fetch.
    Kept { version: String, icd: PathBuf, wanted: String, error: String },
    /// No usable cache: the reason and the commands that would fetch it by hand.
    Unavailable { reason: String, by_hand: String },
}

impl Outcome {
    pub fn icd(&self) -> Option<&Path> {
        match self {
            Outcome::Cached { icd, .. } | Outcome::Fetched { icd, .. } | Outcome::Kept { icd, .. } => Some(icd),
            Outcome::Unavailable { .. } => None,
        }
    }
}

impl fmt::Display for Outcome {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self {
            Outcome::Cached { version, icd } => {
                write!(f, "SwiftShader {version} (Debian {PACKAGE}) cached: {}", icd.display())
            }
            Outcome::Fetched { version, icd, replaced } => {
                if let Some(why) = replaced {
                    write!(f, "SwiftShader cache replaced ({why})\nsetup: ")?;
                }
                write!(f, "SwiftShader {version} fetched from Debian {PACKAGE}: {}", icd.display())
            }
            Outcome::Kept { version, icd, wanted, error } => write!(
                f,
                "SwiftShader {version} cached: {} (keeping it: {PACKAGE} {wanted} is available but could not be \
                 fetched: {error})",
                icd.display()
            ),
            Outcome::Unavailable { reason, by_hand } => write!(
                f,
                "SwiftShader not available: only lavapipe will be checked.\n    {reason}\n    \
                 Fix the cause and run `cargo xtask setup` again, or fetch it by hand:\n{by_hand}"
            ),
        }
    }
}

/// The manual equivalent of the fetch, for the messages.
fn by_hand(cache: &Path) -> String {
    let c = cache.display();
    [
        "cd \"$(mktemp -d)\"".to_string(),
        format!("apt-get download {PACKAGE}        # as root, if it says 'Unable to locate': apt-get update first"),
        format!("dpkg -x {PACKAGE}_*.deb x"),
        format!("mkdir -p {c} && cp x/{IN_PACKAGE}/{LIBRARY} x/{IN_PACKAGE}/{ICD_JSON} {c}/"),
        format!("dpkg-deb -f {PACKAGE}_*.deb Version > {c}/{VERSION_FILE}"),
    ]
    .iter()
    .map(|l| format!("        {l}"))
    .collect::<Vec<_>>()
    .join("\n")
}

/// Makes the cache complete and current if it can; skips everything when it already is.
pub fn ensure_cache(cache: &Cache, source: &dyn PackageSource) -> Outcome {
    let replaced = match cache.state() {
        State::Complete { version } => match source.candidate() {
            // Offline or the same version: nothing to do.
            None => return Outcome::Cached { version, icd: cache.icd() },
            Some(c) if c == version => return Outcome::Cached { version, icd: cache.icd() },
            Some(wanted) => match fetch(cache, source) {
                Ok(new) => Some(format!("{version} -> {new}")),
                Err(e) => return Outcome::Kept { version, icd: cache.icd(), wanted, error: format!("{e:#}") },
            },
        },
        State::Broken { reason } => {
            // Never leave a half cache that a later run could mistake for a driver.
            let why = format!("{} was broken: {reason}", cache.dir.display());
            if let Err(e) = std::fs::remove_dir_all(&cache.dir) {
                return unavailable(cache, format!("{why}, and cannot be removed: {e}"));
            }
            match fetch(cache, source) {
                Ok(_) => Some(why),
                Err(e) => return unavailable(cache, format!("{why}; fetching it again failed: {e:#}")),
            }
        }
        State::Missing => match fetch(cache, source) {
            Ok(_) => None,
            Err(e) => return unavailable(cache, format!("{e:#}")),
        },
    };
    match cache.state() {
        State::Complete { version } => Outcome::Fetched { version, icd: cache.icd(), replaced },
        other => unavailable(cache, format!("the fetched cache is not complete: {other:?}")),
    }
}

fn unavailable(cache: &Cache, reason: String) -> Outcome {
    Outcome::Unavailable { reason, by_hand: by_hand(&cache.dir) }
}

/// Downloads and extracts into a scratch directory beside the cache, then moves the two files
/// and the version record into place in one rename; returns the version.
fn fetch(cache: &Cache, source: &dyn PackageSource) -> Result<String> {
    let parent = cache.dir.parent().context("the cache has a parent")?;
    std::fs::create_dir_all(parent).with_context(|| format!("cannot create {}", parent.display()))?;
    // In the target directory, not /tmp: the package unpacks to a few hundred MB.
    let scratch = tempfile::Builder::new().prefix(".swiftshader-").tempdir_in(parent)?;
    let deb = source.download(scratch.path())?;
    let version = run_ok(Command::new("dpkg-deb").arg("-f").arg(&deb).arg("Version"))
        .with_context(|| format!("cannot read the version of {}", deb.display()))?;
    let version = version.trim().to_string();
    ensure!(!version.is_empty(), "{} has no Version field", deb.display());
    let extracted = scratch.path().join("x");
    run_ok(Command::new("dpkg").arg("-x").arg(&deb).arg(&extracted))
        .with_context(|| format!("`dpkg -x {}` failed", deb.display()))?;
    let staged = scratch.path().join("cache");
    std::fs::create_dir(&staged)?;
    for file in [LIBRARY, ICD_JSON] {
        let from = extracted.join(IN_PACKAGE).join(file);
        ensure!(from.is_file(), "{PACKAGE} {version} has no {IN_PACKAGE}/{file}");
        std::fs::copy(&from, staged.join(file)).with_context(|| format!("cannot copy {}", from.display()))?;
    }
    std::fs::write(staged.join(VERSION_FILE), format!("{version}\n"))?;
    if cache.dir.exists() {
        std::fs::remove_dir_all(&cache.dir).with_context(|| format!("cannot replace {}", cache.dir.display()))?;
    }
    std::fs::rename(&staged, &cache.dir).with_context(|| format!("cannot create {}", cache.dir.display()))?;
    Ok(version)
}

/// Runs a command, returning its stdout, failing with its stderr.
fn run_ok(cmd: &mut Command) -> Result<String> {
    let out = cmd.output().with_context(|| format!("cannot run {:?}", cmd.get_program()))?;
    ensure!(out.status.success(), "{}:\n{}", out.status, last_lines(&out));
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

/// One device the xtask runs its checks on: a label, the environment the loader needs and the
/// selector (`inoise --device`, `INOISE_TEST_DEVICE`).
#[derive(Debug, PartialEq)]
pub struct Device {
    pub label: &'static str,
    pub env: Vec<(&'static str, PathBuf)>,
    pub selector: &'static str,
}

/// The devices to run on: the default device with the environment untouched (lavapipe on a
/// machine without a GPU), then SwiftShader when its ICD is cached, added for that run only.
pub fn devices(icd: Option<&Path>) -> Vec<Device> {
    let mut v = vec![Device { label: "the default device", env: vec![], selector: "default" }];
    if let Some(icd) = icd {
        v.push(Device { label: "SwiftShader", env: vec![(LOADER_VAR, icd.to_path_buf())], selector: SELECTOR });
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;

    const JSON: &str = r#"{"file_format_version": "1.0.0", "ICD": {"library_path": "./libvk_swiftshader.so", "api_version": "1.0.5"}}"#;

    /// A package source that has no network: every download fails.
    struct Offline;
    impl PackageSource for Offline {
        fn candidate(&self) -> Option<String> {
            None
        }
        fn download(&self, _: &Path) -> Result<PathBuf> {
            bail!("`apt-get download {PACKAGE}` failed: no network in this test")
        }
    }

    /// A package source that hands out a `.deb` built here with `dpkg-deb` from `files`
    /// (paths in the package, contents), and counts its downloads.
    struct FakeDeb {
        version: &'static str,
        files: Vec<(String, Vec<u8>)>,
        downloads: Cell<usize>,
        corrupt: bool,
    }

    impl FakeDeb {
        fn new(version: &'static str) -> Self {
            let files = vec![
                (format!("{IN_PACKAGE}/{LIBRARY}"), b"\x7fELF not really a driver".to_vec()),
                (format!("{IN_PACKAGE}/{ICD_JSON}"), JSON.as_bytes().to_vec()),
                (format!("{IN_PACKAGE}/resources.pak"), b"the rest of chromium".to_vec()),
                ("usr/share/doc/chromium-common/copyright".into(), b"BSD".to_vec()),
            ];
            FakeDeb { version, files, downloads: Cell::new(0), corrupt: false }
        }
    }

    impl PackageSource for FakeDeb {
        fn candidate(&self) -> Option<String> {
            Some(self.version.into())
        }
        fn download(&self, dir: &Path) -> Result<PathBuf> {
            self.downloads.set(self.downloads.get() + 1);
            let deb = dir.join(format!("{PACKAGE}_{}_amd64.deb", self.version));
            if self.corrupt {
                std::fs::write(&deb, b"!<arch>\ntruncated")?;
                return Ok(deb);
            }
            let tree = tempfile::tempdir()?;
            for (path, bytes) in &self.files {
                let p = tree.path().join(path);
                std::fs::create_dir_all(p.parent().unwrap())?;
                std::fs::write(p, bytes)?;
            }
            std::fs::create_dir(tree.path().join("DEBIAN"))?;
            let control = format!(
                "Package: {PACKAGE}\nVersion: {}\nArchitecture: amd64\nMaintainer: test <t@t>\nDescription: test\n",
                self.version
            );
            std::fs::write(tree.path().join("DEBIAN/control"), control)?;
            run_ok(Command::new("dpkg-deb").args(["--root-owner-group", "--build"]).arg(tree.path()).arg(&deb))?;
            Ok(deb)
        }
    }

    fn temp_cache() -> (tempfile::TempDir, Cache) {
        let target = tempfile::tempdir().unwrap();
        let cache = cache_in(target.path());
        (target, cache)
    }

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> =
            std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        v.sort();
        v
    }

    fn assert_unavailable(outcome: &Outcome, cause: &str) {
        let text = outcome.to_string();
        assert!(outcome.icd().is_none(), "{text}");
        for needle in ["SwiftShader not available: only lavapipe will be checked", PACKAGE, "apt-get download", cause] {
            assert!(text.contains(needle), "{needle:?} missing from:\n{text}");
        }
    }

    #[test]
    fn a_json_without_its_library_is_a_broken_cache_reported_without_failing() {
        let (target, cache) = temp_cache();
        std::fs::create_dir_all(&cache.dir).unwrap();
        std::fs::write(cache.icd(), JSON).unwrap();
        std::fs::write(cache.dir.join(VERSION_FILE), "1.0\n").unwrap();
        assert!(
            matches!(cache.state(), State::Broken { ref reason } if reason.contains(LIBRARY)),
            "{:?}",
            cache.state()
        );

        let outcome = ensure_cache(&cache, &Offline);
        assert_unavailable(&outcome, "was broken");
        assert!(outcome.to_string().contains(LIBRARY), "{outcome}");
        // The half cache is gone, so nothing later mistakes it for a driver; the scratch too.
        assert_eq!(cache.state(), State::Missing);
        assert!(names(target.path()).is_empty(), "{:?}", names(target.path()));
    }

    #[test]
    fn a_missing_cache_that_cannot_be_downloaded_is_a_message() {
        let (_target, cache) = temp_cache();
        assert_unavailable(&ensure_cache(&cache, &Offline), "no network");
        assert_eq!(cache.state(), State::Missing);
    }

    #[test]
    fn a_fetch_keeps_only_the_driver_and_its_json_unchanged_and_is_not_repeated() {
        let (target, cache) = temp_cache();
        let source = FakeDeb::new("156.0-1~deb12u1");
        let outcome = ensure_cache(&cache, &source);
        assert!(
            matches!(outcome, Outcome::Fetched { ref version, replaced: None, .. } if version == "156.0-1~deb12u1")
        );
        assert_eq!(outcome.icd(), Some(cache.icd().as_path()));
        assert_eq!(names(&cache.dir), [VERSION_FILE, LIBRARY, ICD_JSON]);
        assert_eq!(std::fs::read_to_string(cache.icd()).unwrap(), JSON);
        assert_eq!(names(target.path()), ["swiftshader"], "the scratch directory is removed");

        let again = ensure_cache(&cache, &source);
        assert!(matches!(again, Outcome::Cached { .. }), "{again}");
        assert_eq!(source.downloads.get(), 1);
        // Offline, a complete cache is used as it is.
        assert!(matches!(ensure_cache(&cache, &Offline), Outcome::Cached { .. }));
    }

    #[test]
    fn a_broken_cache_is_fetched_again() {
        let (_target, cache) = temp_cache();
        std::fs::create_dir_all(&cache.dir).unwrap();
        std::fs::write(cache.icd(), "{ not json").unwrap();
        let outcome = ensure_cache(&cache, &FakeDeb::new("2"));
        assert!(
            matches!(outcome, Outcome::Fetched { replaced: Some(ref why), .. } if why.contains("not JSON")),
            "{outcome}"
        );
    }

    #[test]
    fn a_new_version_replaces_the_cache_and_a_failed_update_keeps_the_old_one() {
        let (_target, cache) = temp_cache();
        ensure_cache(&cache, &FakeDeb::new("1"));
        let outcome = ensure_cache(&cache, &FakeDeb::new("2"));
        assert!(matches!(outcome, Outcome::Fetched { ref replaced, .. } if replaced.as_deref() == Some("1 -> 2")));
        let mut broken = FakeDeb::new("3");
        broken.corrupt = true;
        let outcome = ensure_cache(&cache, &broken);
        assert!(matches!(outcome, Outcome::Kept { ref version, .. } if version == "2"), "{outcome}");
        assert_eq!(cache.state(), State::Complete { version: "2".into() });
    }

    #[test]
    fn a_package_that_dpkg_cannot_read_or_without_the_driver_is_a_message() {
        let (_target, cache) = temp_cache();
        let mut corrupt = FakeDeb::new("1");
        corrupt.corrupt = true;
        assert_unavailable(&ensure_cache(&cache, &corrupt), "dpkg-deb");
        let mut no_driver = FakeDeb::new("1");
        no_driver.files.retain(|(p, _)| !p.ends_with(LIBRARY));
        assert_unavailable(&ensure_cache(&cache, &no_driver), &format!("has no {IN_PACKAGE}/{LIBRARY}"));
        assert_eq!(cache.state(), State::Missing);
    }

    #[test]
    fn the_default_device_run_keeps_the_environment_and_swiftshader_is_picked_by_name() {
        // Without the cache: one run, the environment untouched.
        let plain = devices(None);
        assert_eq!(plain, [Device { label: "the default device", env: vec![], selector: "default" }]);
        // With it: the default run still sees no added driver (so `default` is what it was),
        // and the SwiftShader run adds the json and never relies on the loader's order.
        let icd = Path::new("/t/swiftshader").join(ICD_JSON);
        let both = devices(Some(&icd));
        assert_eq!(both[0], plain[0]);
        assert_eq!(both[1].env, [(LOADER_VAR, icd)]);
        assert_ne!(both[1].selector, "default");
        assert!("SwiftShader Device (Subzero)".to_lowercase().contains(both[1].selector));
    }
}
