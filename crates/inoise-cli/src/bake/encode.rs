//! Writing a baked texture: the value-to-grey mapping of the PNG, the one-channel EXR, and
//! the temporary file that becomes the output only once it is complete.
//!
//! The image is written to a hidden temporary file in the output's own directory (so the
//! final rename cannot cross file systems) and renamed over `--out` when it is complete; on
//! any error the temporary file is removed, so `--out` never names a partial file. On Unix a
//! SIGINT, SIGTERM or SIGHUP (Ctrl-C, `timeout`, a closed terminal) removes it too before the
//! process exits with `128 + signal`; only a signal that cannot be caught (SIGKILL) leaves it.

use anyhow::{Context as _, anyhow, bail};
use std::io::{BufWriter, Write as _};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The temporary file being written, for the signal thread to remove.
static PENDING: Mutex<Option<PathBuf>> = Mutex::new(None);

/// Starts (once) a thread that, on SIGINT, SIGTERM or SIGHUP, removes the [`PENDING`] file
/// and ends the process with `128 + signal`, as the default action's status reads in a shell.
#[cfg(unix)]
fn remove_on_signal() -> anyhow::Result<()> {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    static STARTED: std::sync::Once = std::sync::Once::new();
    let mut result = Ok(());
    STARTED.call_once(|| {
        result = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP])
            .context("cannot install the signal handlers that remove the temporary file")
            .map(|mut signals| {
                std::thread::spawn(move || {
                    if let Some(signal) = signals.forever().next() {
                        let pending = PENDING.lock().unwrap_or_else(|e| e.into_inner()).take();
                        if let Some(path) = pending {
                            std::fs::remove_file(path).ok();
                        }
                        std::process::exit(128 + signal);
                    }
                });
            });
    });
    result
}

/// The file format of a baked texture.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// 16-bit grayscale PNG: each value mapped through --range to 0..=65535.
    Png,
    /// One-channel (Y) 32-bit float OpenEXR, ZIP-compressed (lossless): the values themselves.
    Exr,
}

/// The image written: `width` x `height` pixels, row-major, top row first (a volume's
/// slices one below the other).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    /// Pixels across.
    pub width: u32,
    /// Pixels down.
    pub height: u32,
}

/// The grey level of `v` with `range = [lo, hi]`:
/// `round(clamp((v - lo) / (hi - lo), 0, 1) * 65535)` in f64 (`v` is exact in it), rounding
/// half away from zero. NaN is 0.
pub fn level(v: f32, [lo, hi]: [f64; 2]) -> u16 {
    let t = (v as f64 - lo) / (hi - lo);
    if t.is_nan() { 0 } else { (t.clamp(0.0, 1.0) * 65535.0).round() as u16 }
}

/// Every value's grey level ([`level`]).
pub fn to_u16(values: &[f32], range: [f64; 2]) -> Vec<u16> {
    values.iter().map(|&v| level(v, range)).collect()
}

/// What the run prints about its values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stats {
    /// The smallest and largest finite value.
    pub min: f32,
    pub max: f32,
    /// Values below `lo` and above `hi` of the range (clamped in a PNG).
    pub below: u64,
    pub above: u64,
    /// Values that are NaN or infinite (a ridged `--offset` near the f32 limit can overflow).
    pub not_finite: u64,
}

impl Stats {
    pub fn of(values: &[f32], [lo, hi]: [f64; 2]) -> Stats {
        let mut s = Stats { min: f32::INFINITY, max: f32::NEG_INFINITY, below: 0, above: 0, not_finite: 0 };
        for &v in values {
            if !v.is_finite() {
                s.not_finite += 1;
                continue;
            }
            s.min = s.min.min(v);
            s.max = s.max.max(v);
            s.below += u64::from((v as f64) < lo);
            s.above += u64::from((v as f64) > hi);
        }
        s
    }
}

/// The output file while it is written: a temporary file beside it, removed when dropped
/// unless [`Output::write_png`] or [`Output::write_exr`] completed and renamed it.
pub struct Output {
    temp: tempfile::NamedTempFile,
    path: PathBuf,
}

impl Output {
    /// The directory and file name of `path`, refused unless `path` is a regular file (which
    /// the finished texture replaces) or a new name in a directory that exists: a directory,
    /// a symbolic link, a FIFO, a device or a socket at `path` is left as it is, and so is a
    /// path that ends in `/`. Nothing is made.
    pub fn check(path: &Path) -> anyhow::Result<(&Path, &std::ffi::OsStr)> {
        if path.as_os_str().as_encoded_bytes().ends_with(b"/") {
            return Err(anyhow!(
                "--out {}: ends with `/`, so it names a directory; name the file to write",
                path.display()
            ));
        }
        match std::fs::symlink_metadata(path) {
            Ok(meta) if meta.is_dir() => {
                return Err(anyhow!("--out {}: is a directory; name the file to write", path.display()));
            }
            Ok(meta) if !meta.is_file() => {
                return Err(anyhow!(
                    "--out {}: is {}; bake writes only to a regular file or a new name, and leaves this one as it is",
                    path.display(),
                    crate::limits::file_type(&meta)
                ));
            }
            Ok(_) => {}
            // A missing directory on the way is said below, naming it.
            Err(e) if matches!(e.kind(), std::io::ErrorKind::NotFound | std::io::ErrorKind::NotADirectory) => {}
            Err(e) => return Err(anyhow!("--out {}: {e}", path.display())),
        }
        let name = path.file_name().ok_or_else(|| anyhow!("--out {}: names no file", path.display()))?;
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        if !dir.is_dir() {
            let why = if dir.exists() { "is not a directory" } else { "does not exist" };
            return Err(anyhow!("--out {}: {} {why}", path.display(), dir.display()));
        }
        Ok((dir, name))
    }

    /// Makes the temporary file for `path`. Fails (with the reason) where `path` is a
    /// directory, its directory does not exist, or nothing can be written there.
    pub fn create(path: &Path) -> anyhow::Result<Output> {
        let (dir, name) = Output::check(path)?;
        let prefix = format!(".{}.", name.to_string_lossy());
        let mut builder = tempfile::Builder::new();
        builder.prefix(&prefix).suffix(".tmp");
        // A temporary file is private (0600) by default; the texture gets what the umask
        // gives any new file, as if it were written in place.
        #[cfg(unix)]
        builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666));
        #[cfg(unix)]
        remove_on_signal()?;
        // Held while the file is made, so that a signal in between waits until it is known.
        let mut pending = PENDING.lock().unwrap_or_else(|e| e.into_inner());
        let temp = builder
            .tempfile_in(dir)
            .with_context(|| format!("--out {}: cannot write in {}", path.display(), dir.display()))?;
        *pending = Some(temp.path().to_path_buf());
        Ok(Output { temp, path: path.to_path_buf() })
    }

    /// Writes a 16-bit grayscale PNG of `levels` and renames it to the output.
    pub fn write_png(self, layout: Layout, levels: &[u16]) -> anyhow::Result<()> {
        if levels.len() as u64 != layout.width as u64 * layout.height as u64 {
            bail!("{} levels are not a {}x{} image", levels.len(), layout.width, layout.height);
        }
        // PNG stores 16-bit samples big-endian.
        let bytes: Vec<u8> = levels.iter().flat_map(|l| l.to_be_bytes()).collect();
        let mut w = BufWriter::new(self.temp.as_file());
        let encode = |w: &mut BufWriter<&std::fs::File>| -> Result<(), png::EncodingError> {
            let mut png = png::Encoder::new(w, layout.width, layout.height);
            png.set_color(png::ColorType::Grayscale);
            png.set_depth(png::BitDepth::Sixteen);
            let mut out = png.write_header()?;
            out.write_image_data(&bytes)?;
            out.finish()
        };
        encode(&mut w).with_context(|| self.failed())?;
        w.flush().with_context(|| self.failed())?;
        drop(w);
        self.finish()
    }

    /// Writes a one-channel (`Y`) f32 OpenEXR of `values` and renames it to the output.
    pub fn write_exr(self, layout: Layout, values: Vec<f32>) -> anyhow::Result<()> {
        use exr::prelude::*;
        let channel = AnyChannel::new("Y", FlatSamples::F32(values));
        let layer = Layer::new(
            (layout.width as usize, layout.height as usize),
            LayerAttributes::default(),
            Encoding::SMALL_LOSSLESS,
            AnyChannels::sort(SmallVec::from_vec(vec![channel])),
        );
        let mut w = BufWriter::new(self.temp.as_file());
        Image::from_layer(layer).write().to_buffered(&mut w).with_context(|| self.failed())?;
        w.flush().with_context(|| self.failed())?;
        drop(w);
        self.finish()
    }

    fn failed(&self) -> String {
        format!("writing {} failed (nothing is left there)", self.path.display())
    }

    /// Flushes the file to disk and renames it to the output, unless something other than a
    /// regular file took the output's place meanwhile.
    fn finish(self) -> anyhow::Result<()> {
        self.temp.as_file().sync_all().with_context(|| self.failed())?;
        Output::check(&self.path)?;
        let path = self.path;
        self.temp.persist(&path).map_err(|e| anyhow::Error::new(e.error)).with_context(|| {
            format!("cannot rename the finished file to {} (nothing is left there)", path.display())
        })?;
        // Only now: a signal before the rename must still find the temporary file to remove.
        PENDING.lock().unwrap_or_else(|e| e.into_inner()).take();
        Ok(())
    }
}
