//! `inoise eval`: the reference at points given as text, printed in Rust's shortest
//! round-trip form so that another implementation can be compared bit for bit.
//!
//! Input is read a line at a time as bytes, each line at most [`MAX_LINE`] bytes, and the
//! device path runs [`CHUNK`] points at a time, so memory does not grow with the input.
//! Every option is checked, the module chosen and the device opened before the first line
//! is read: a bad option fails at once, not after the whole input.

use crate::Failure;
use crate::kinds::{Params, point};
use crate::modules::{LoadedModule, Source};
use crate::options::ShapeArg;
use anyhow::{Context, anyhow};
use inoise::{Fractal, Noise, Real, Shape};
use inoise_shaders::{Kind, Point, PointFn, Tables};
use inoise_vk::{ContextOptions, DeviceSelector};
use std::io::{BufRead, BufWriter, Read, Write};
use std::path::PathBuf;
use std::str::FromStr;
use std::time::Duration;

/// The longest input line, in bytes: room for three numbers written out in full (the
/// exact decimal of an f64 can run to about 770 digits) with plenty to spare. A longer
/// data line is refused (exit status 2) without being read further; a longer comment is
/// skipped whatever its length.
pub const MAX_LINE: usize = 64 * 1024;

/// Points run on the device at a time by `--impl vk`: about 30 MB of buffers, host and
/// device together, for a gradient kernel. Each chunk builds the kernel's pipeline again
/// (`kinds::point::run`), tens of milliseconds on lavapipe, so much smaller chunks cost time.
pub const CHUNK: usize = 1 << 18;

/// How much of a bad line or field an error message shows, in characters.
const SHOWN: usize = 60;

/// Which implementation computes the values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Impl {
    /// The f64 reference (Perlin's bits).
    Ref,
    /// The f32 profile on the CPU (what the GPU computes).
    F32,
    /// A shipped kernel on a Vulkan device (f32).
    Vk,
}

/// The options of `inoise eval`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Read points from FILE instead of stdin.
    #[arg(long, value_name = "FILE")]
    input: Option<PathBuf>,
    /// Implementation.
    #[arg(long = "impl", value_enum, default_value_t = Impl::Ref)]
    imp: Impl,
    /// With `--impl vk` only: the device, an index from `inoise devices`, a name substring,
    /// or `default` (the default).
    #[arg(long, value_parser = crate::devices::parse_selector)]
    device: Option<DeviceSelector>,
    /// With `--impl vk` only: seconds one submission may run before the command gives up
    /// with an error (exit 1); default 60. After a timeout the device is not waited for again.
    #[arg(long, value_name = "SECONDS", value_parser = crate::devices::parse_fence_timeout)]
    fence_timeout: Option<Duration>,
    /// With `--impl vk` only: seconds creating the pipeline may take, and the first run of it
    /// more than --fence-timeout (a driver may compile it then); default 300.
    #[arg(long, value_name = "SECONDS", value_parser = crate::devices::parse_fence_timeout)]
    compile_timeout: Option<Duration>,
    /// With `--impl vk` only: the module to run (default: the one the other options select).
    #[arg(long, value_name = "NAME")]
    module: Option<String>,
    /// Dimensions of a point: 3 reads `x y z` lines, 2 reads `x y` lines and computes the
    /// 2-D noise (exactly the 3-D function at z = 0).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u8).range(DIMS))]
    dims: u8,
    /// Print `value dx dy dz` (the analytic gradient); with `--dims 2`, `value dx dy`.
    #[arg(long)]
    gradient: bool,
    /// Permutation seed (0 = Perlin's table).
    #[arg(long, default_value_t = 0, value_parser = crate::parse_seed, allow_hyphen_values = true)]
    seed: u64,
    /// Period per axis, each 1..=256, e.g. `--period 16,16,256`; with `--dims 2` two of
    /// them, `--period 16,16`.
    #[arg(long, value_name = "PX,PY[,PZ]", value_parser = parse_period)]
    period: Option<Period>,
    /// Classic (1985) noise instead of Improved Noise.
    #[arg(long, conflicts_with_all = ["octaves", "expanded"])]
    classic: bool,
    /// Use the expanded gradient table (paper §4); same values. It has no gradient form.
    #[arg(long, conflicts_with = "gradient")]
    expanded: bool,
    /// A fractal sum of this many octaves (each of the shape --shape says) instead of the noise.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=32),
          conflicts_with_all = ["gradient", "expanded"])]
    octaves: Option<u32>,
    /// With --octaves: what each octave adds (default fbm).
    #[arg(long, value_enum)]
    shape: Option<ShapeArg>,
    /// With --octaves: frequency of the first octave, the point is
    /// scaled by it (default 1; any finite number, negative too).
    #[arg(long, value_name = "X", value_parser = parse_param, allow_hyphen_values = true)]
    frequency: Option<Param>,
    /// With --octaves: frequency ratio between octaves (default 2;
    /// any finite number, negative too).
    #[arg(long, value_name = "X", value_parser = parse_param, allow_hyphen_values = true)]
    lacunarity: Option<Param>,
    /// With --octaves: amplitude ratio between octaves (default 0.5;
    /// any finite number, negative too).
    #[arg(long, value_name = "X", value_parser = parse_param, allow_hyphen_values = true)]
    gain: Option<Param>,
    /// With --shape ridged: the ridge height, each octave adds `(offset - |n|)^2` (default 1; any
    /// finite number, negative too).
    #[arg(long, value_name = "X", value_parser = parse_param, allow_hyphen_values = true)]
    offset: Option<Param>,
    /// With --octaves: multiply the sum by 1 / (the sum of the
    /// amplitudes `1 + gain + gain^2 + ...`), so fBm stays in about [-1, 1].
    #[arg(long)]
    normalize: bool,
}

/// `--period` as given: two or three periods, each in `1..=256`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Period {
    /// The periods given, then 256 (the table's own) for an axis not given.
    pub axes: [u32; 3],
    /// How many were given (2 or 3).
    pub given: usize,
}

/// Parses `--period`: `PX,PY,PZ` or `PX,PY` (whether that many fit `--dims` is checked with
/// the other options).
fn parse_period(s: &str) -> Result<Period, String> {
    let parts: Vec<&str> = s.split(',').collect();
    if !(2..=3).contains(&parts.len()) {
        return Err(format!("expected periods PX,PY,PZ (or PX,PY with --dims 2), got {s:?}"));
    }
    let mut axes = [256; 3];
    for (a, t) in parts.iter().enumerate() {
        let v: u32 = t.trim().parse().map_err(|_| format!("{t:?} is not a whole number"))?;
        if !(1..=256).contains(&v) {
            return Err(format!("period {v} is outside 1..=256"));
        }
        axes[a] = v;
    }
    Ok(Period { axes, given: parts.len() })
}

/// A fractal parameter as written, rounded once to each precision from the decimal (an f32
/// rounded from the f64 could be off by one ulp: double rounding).
#[derive(Clone, Copy, Debug)]
struct Param {
    f64: f64,
    f32: f32,
}

/// Parses `--lacunarity`, `--gain`, `--offset`: a finite number. NaN or an infinity would
/// only make every octave sum NaN or infinite.
fn parse_param(s: &str) -> Result<Param, String> {
    let t = s.trim();
    let (Ok(f64), Ok(f32)) = (t.parse::<f64>(), t.parse::<f32>()) else {
        return Err(format!("`{s}` is not a number"));
    };
    if !f64.is_finite() {
        return Err(format!("`{s}` is not a finite number (the octave sums would be NaN or infinite)"));
    }
    Ok(Param { f64, f32 })
}

/// `--dims`: the dimensions of the point functions (`PointFn::dimension`).
const DIMS: std::ops::RangeInclusive<i64> = *PointFn::DIMENSIONS.start() as i64..=*PointFn::DIMENSIONS.end() as i64;

/// The axes of a point, in order, for the messages that name them.
const AXES: [&str; 4] = ["x", "y", "z", "w"];

/// What to compute at each point.
#[derive(Clone, Copy)]
enum Function {
    /// A point function: its dimension is `--dims`, and a point kernel computes it.
    Point(PointFn),
    /// A fractal sum in `dims` dimensions (2 or 3).
    Fractal { shape: Shape, fractal: Fractal, dims: u8 },
}

fn usage(msg: String) -> Failure {
    Failure::input(anyhow!(msg))
}

impl Args {
    /// Refuses options that would do nothing with the function and implementation chosen (a
    /// silently ignored option is a silently wrong answer to what was asked), and a function
    /// with no form in `--dims` dimensions; the function asked for.
    fn check_options_apply(&self) -> Result<Function, Failure> {
        if self.imp != Impl::Vk {
            let given = [
                ("--module", self.module.is_some()),
                ("--device", self.device.is_some()),
                ("--fence-timeout", self.fence_timeout.is_some()),
                ("--compile-timeout", self.compile_timeout.is_some()),
            ];
            if let Some((name, _)) = given.iter().find(|(_, g)| *g) {
                return Err(usage(format!(
                    "{name} applies only with --impl vk: --impl {} runs on the CPU, not on a device",
                    if self.imp == Impl::Ref { "ref" } else { "f32" }
                )));
            }
        }
        let fractal = self.octaves.is_some();
        for (name, given) in [
            ("--shape", self.shape.is_some()),
            ("--lacunarity", self.lacunarity.is_some()),
            ("--gain", self.gain.is_some()),
            ("--frequency", self.frequency.is_some()),
            ("--normalize", self.normalize),
        ] {
            if given && !fractal {
                return Err(usage(format!("{name} applies only to a fractal sum: add --octaves N")));
            }
        }
        if self.offset.is_some() && self.shape != Some(ShapeArg::Ridged) {
            return Err(usage("--offset is the ridge height of --shape ridged and applies only with it".into()));
        }
        if let Some(p) = self.period
            && p.given != self.dims as usize
        {
            return Err(usage(match self.dims {
                2 => "--dims 2 takes two periods, --period PX,PY (a 2-D point has no z to tile)".into(),
                _ => "--period needs three periods PX,PY,PZ for 3-D points (two only with --dims 2)".into(),
            }));
        }
        let function = self.function()?;
        let params = [
            ("--lacunarity", self.lacunarity),
            ("--gain", self.gain),
            ("--offset", self.offset),
            ("--frequency", self.frequency),
        ];
        if self.imp == Impl::F32 {
            for (name, p) in params {
                if let Some(p) = p.filter(|p| !p.f32.is_finite()) {
                    return Err(usage(format!(
                        "{name} {:e} overflows f32 (largest {:e}), the precision of --impl f32",
                        p.f64,
                        f32::MAX
                    )));
                }
            }
        }
        if let Function::Fractal { fractal, .. } = function
            && fractal.normalize
        {
            // The sum in the precision that normalises: 1 / 0 or 1 / inf would make every
            // value NaN, infinite or 0, never a normalised sum.
            let (sum, precision) = match self.imp {
                Impl::Ref => (fractal.amplitude_sum::<f64>(), "f64"),
                _ => (fractal.amplitude_sum::<f32>() as f64, "f32"),
            };
            if sum == 0.0 {
                return Err(usage(format!(
                    "--normalize divides by the sum of the amplitudes, which is 0 here ({} octaves of gain {}: \
                     1 + gain + gain^2 + ... = 0); change --gain or the number of octaves",
                    fractal.octaves, fractal.gain
                )));
            }
            if !sum.is_finite() {
                return Err(usage(format!(
                    "--normalize divides by the sum of the amplitudes, which overflows {precision} here \
                     ({} octaves of gain {})",
                    fractal.octaves, fractal.gain
                )));
            }
        }
        Ok(function)
    }

    /// The shipped module that computes `function` with these options on a device: the one
    /// `--module` names, or the first of the catalogue whose kind and tables fit.
    fn device_module(&self, function: Function) -> Result<LoadedModule, Failure> {
        let seeded = self.seed != 0;
        let f = match function {
            Function::Point(f) => f,
            Function::Fractal { .. } => {
                return Err(unsupported("fractal sums (the device's fractal grid kernel renders images, not points)"));
            }
        };
        // The CPU computes a period with the noise configuration; on a device it is a kernel of its own.
        let kind = Kind::Point(match self.period {
            None => f,
            Some(_) if f == PointFn::Noise => PointFn::NoisePeriodic,
            Some(_) if f.dimension() == 3 => {
                return Err(unsupported("--period with --gradient, --expanded or --classic"));
            }
            Some(_) => {
                let d = f.dimension();
                return Err(unsupported(&format!("{d}-D periodic noise (--dims {d} with --period)")));
            }
        });
        // A seeded permutation needs a table buffer; Perlin's is in every kind of table.
        let tables_fit = |t: Tables| !seeded || t.buffer();
        let m = match &self.module {
            Some(name) => Source::Shipped.module(name).map_err(Failure::input)?,
            None => Source::Shipped
                .first(kind, |t| if seeded { t.buffer() } else { t == Tables::Embedded })?
                .ok_or_else(|| match seeded {
                    true if self.period.is_some() => unsupported("--seed with --period"),
                    true => unsupported("--seed with this function (no kernel reads a table buffer)"),
                    false => unsupported("this function with Perlin's embedded table"),
                })?,
        };
        if m.kind != kind || !tables_fit(m.tables) {
            return Err(Failure::input(anyhow!(
                "module {} computes {:?} with {:?} tables, not what the options ask for ({kind:?}{})",
                m.name,
                m.kind,
                m.tables,
                if seeded { " with a seeded table" } else { "" }
            )));
        }
        Ok(m)
    }

    /// The function the options ask for, in `--dims` dimensions; an error (exit status 2)
    /// where it has no form in that many. Fractal parameters are taken in the precision that
    /// computes with them: `Fractal` holds f64, and an f32 parameter is exact in it.
    fn function(&self) -> Result<Function, Failure> {
        let dims = usize::from(self.dims);
        if let Some(octaves) = self.octaves {
            if !(2..=3).contains(&dims) {
                return Err(usage(format!("--octaves has no {dims}-D form: a fractal sum is 2-D or 3-D")));
            }
            let d = Fractal::default();
            let value = |p: Option<Param>, default: f64| match (p, self.imp) {
                (None, _) => default,
                (Some(p), Impl::Ref) => p.f64,
                (Some(p), _) => p.f32 as f64,
            };
            return Ok(Function::Fractal {
                shape: self.shape.unwrap_or(ShapeArg::Fbm).shape(),
                fractal: Fractal {
                    octaves,
                    frequency: value(self.frequency, d.frequency),
                    lacunarity: value(self.lacunarity, d.lacunarity),
                    gain: value(self.gain, d.gain),
                    offset: value(self.offset, d.offset),
                    normalize: self.normalize,
                },
                dims: self.dims,
            });
        }
        // The function by its options, then its form in `dims` dimensions.
        let (named, option) = match (self.classic, self.expanded, self.gradient) {
            (true, _, true) => (PointFn::ClassicGrad, "--classic"),
            (true, _, false) => (PointFn::Classic, "--classic"),
            (_, true, _) => (PointFn::NoiseExpanded, "--expanded"),
            (_, _, true) => (PointFn::NoiseGrad, "--gradient"),
            _ => (PointFn::Noise, "noise"),
        };
        named.with_dimension(dims).map(Function::Point).ok_or_else(|| {
            // A point of fewer coordinates is the one with the others 0.
            let hint = match dims < 3 {
                true => format!(": leave out --dims {dims} and give `{} 0`", AXES[..dims].join(" ")),
                false => String::new(),
            };
            usage(format!("{option} has no {dims}-D form{hint}"))
        })
    }

    fn noise(&self) -> anyhow::Result<Noise> {
        let n = Noise::seeded(self.seed);
        match self.period {
            Some(p) => Ok(n.periodic(p.axes)?),
            None => Ok(n),
        }
    }

    fn context_options(&self) -> ContextOptions {
        let d = ContextOptions::default();
        ContextOptions {
            device: self.device.clone().unwrap_or_else(|| d.device.clone()),
            fence_timeout: self.fence_timeout.unwrap_or(d.fence_timeout),
            compile_timeout: self.compile_timeout.unwrap_or(d.compile_timeout),
            robust_buffer_access: true,
            ..d
        }
    }
}

fn unsupported(what: &str) -> Failure {
    Failure::input(anyhow!("--impl vk: no shipped kernel computes {what}; use --impl f32"))
}

/// Evaluates `f` at the point `p` (its first `--dims` components the coordinates, the rest
/// 0) in precision `T`, writing one output line.
fn eval_line<T: Real>(noise: &Noise, f: Function, p: [T; 4], out: &mut impl Write) -> std::io::Result<()> {
    match f {
        Function::Point(f) => write_values(&f.eval(noise, p)[..f.outputs()], out),
        Function::Fractal { shape, fractal, dims: 2 } => {
            write_values(&[noise.fractal2([p[0], p[1]], &fractal, shape)], out)
        }
        Function::Fractal { shape, fractal, .. } => {
            write_values(&[noise.fractal([p[0], p[1], p[2]], &fractal, shape)], out)
        }
    }
}

fn write_values<T: std::fmt::Display>(vals: &[T], out: &mut impl Write) -> std::io::Result<()> {
    for (i, v) in vals.iter().enumerate() {
        if i > 0 {
            out.write_all(b" ")?;
        }
        write!(out, "{v}")?;
    }
    out.write_all(b"\n")
}

/// `s` quoted for an error message: whole if short, else its first [`SHOWN`] characters
/// and its length, so a huge line does not flood the terminal.
pub fn excerpt(s: &str) -> String {
    match s.char_indices().nth(SHOWN) {
        None => format!("{s:?}"),
        Some((end, _)) => format!("{:?}... ({} bytes)", &s[..end], s.len()),
    }
}

/// Parses a data line (trimmed, not blank, not a comment) as a point of `dims` coordinates
/// (`x y` for 2, `x y z` for 3), each number rounded once from the decimal to `T`
/// (`str::parse` rounds correctly); the components past them are 0.
pub fn parse_coords<T: FromStr + Copy + Default>(t: &str, dims: usize) -> Result<[T; 4], String> {
    let count = t.split_whitespace().count();
    if count != dims || dims > AXES.len() {
        const NUMBERS: [&str; 5] = ["no numbers", "one number", "two numbers", "three numbers", "four numbers"];
        let axes = AXES[..dims.min(AXES.len())].join(" ");
        let what = NUMBERS.get(dims).copied().unwrap_or("too many numbers");
        let option = if dims == 3 { String::new() } else { format!(" (--dims {dims})") };
        return Err(format!("expected {what} `{axes}`{option}, found {count}"));
    }
    let mut p = [T::default(); 4];
    for (v, f) in p.iter_mut().zip(t.split_whitespace()) {
        *v = f.parse::<T>().map_err(|_| format!("{} is not a number", excerpt(f)))?;
    }
    Ok(p)
}

/// Calls `each(number, text)` for every data line of `reader`: the line trimmed, its number
/// counted from 1. Blank lines and comments (the first non-blank character `#`, then any
/// bytes at all) are skipped. A data line that is not UTF-8 or is longer than [`MAX_LINE`]
/// is an error naming its number (exit status 2). Holds at most one line in memory.
pub fn for_each_line(
    mut reader: impl BufRead,
    mut each: impl FnMut(usize, &str) -> Result<(), Failure>,
) -> Result<(), Failure> {
    let mut buf = Vec::with_capacity(256);
    for number in 1.. {
        buf.clear();
        let read = |r: &mut dyn BufRead, buf: &mut Vec<u8>| {
            r.take(MAX_LINE as u64 + 1).read_until(b'\n', buf).with_context(|| format!("reading line {number}"))
        };
        if read(&mut reader, &mut buf)? == 0 {
            break;
        }
        let complete = buf.len() <= MAX_LINE || buf.ends_with(b"\n");
        let (valid, bad) = match std::str::from_utf8(&buf) {
            Ok(s) => (s, None),
            Err(e) => (std::str::from_utf8(&buf[..e.valid_up_to()]).unwrap_or_default(), Some(e)),
        };
        let t = valid.trim_start();
        if t.starts_with('#') {
            // Skip the rest of a long comment, a bounded piece at a time.
            let mut rest = Vec::new();
            let mut more = !complete;
            while more {
                rest.clear();
                more = read(&mut reader, &mut rest)? != 0 && !rest.ends_with(b"\n");
            }
            continue;
        }
        if !complete {
            let head = String::from_utf8_lossy(&buf[..buf.len().min(4 * SHOWN)]);
            return Err(usage(format!(
                "line {number}: longer than {MAX_LINE} bytes, which no point `x y z` needs; it starts {}",
                excerpt(&head)
            )));
        }
        if let Some(e) = bad {
            let at = e.valid_up_to();
            return Err(usage(format!(
                "line {number}: not UTF-8 (byte 0x{:02x} at column {}); only a `#` comment may hold other bytes",
                buf[at],
                at + 1
            )));
        }
        let t = t.trim_end();
        if !t.is_empty() {
            each(number, t)?;
        }
    }
    Ok(())
}

/// `--impl vk`: the module and the open device, chosen before any input is read.
struct Device {
    ctx: inoise_vk::Context,
    module: LoadedModule,
    params: Params,
}

impl Device {
    /// Runs one chunk of points and writes one line per point.
    fn run(&self, points: &[Point], out: &mut impl Write) -> Result<(), Failure> {
        let (values, _) = point::run(&self.ctx, &self.module, &self.params, point::Points::Points(points), &|_| {})?;
        for row in values.chunks_exact(self.module.kind.outputs() as usize) {
            write_values(row, out).map_err(Failure::stdout)?;
        }
        Ok(())
    }
}

/// `inoise eval`: one line out per point read.
pub fn run(args: &Args) -> Result<(), Failure> {
    let function = args.check_options_apply()?;
    let noise = args.noise().map_err(Failure::input)?;
    let module = match args.imp {
        Impl::Vk => Some(args.device_module(function)?),
        _ => None,
    };
    let reader: Box<dyn BufRead> = match &args.input {
        // A stream of any length is fine (a FIFO, a device): it is read a line at a time. A
        // directory is not something to read points from.
        Some(path) if path.is_dir() => {
            return Err(usage(format!("--input {}: is a directory; name a file of points", path.display())));
        }
        Some(path) => Box::new(std::io::BufReader::new(
            std::fs::File::open(path)
                .with_context(|| format!("cannot open {}", path.display()))
                .map_err(Failure::input)?,
        )),
        None => Box::new(std::io::stdin().lock()),
    };
    let device = match module {
        Some(module) => Some(Device {
            ctx: inoise_vk::Context::new(&args.context_options()).map_err(Failure::device)?,
            module,
            params: Params { seed: args.seed, period: args.period.map_or([256; 3], |p| p.axes) },
        }),
        None => None,
    };
    let mut out = BufWriter::new(std::io::stdout().lock());
    let bad = |n: usize, why: String, t: &str| usage(format!("line {n}: {why}: {}", excerpt(t)));
    let dims = usize::from(args.dims);
    let mut chunk: Vec<Point> = Vec::with_capacity(if device.is_some() { CHUNK } else { 0 });
    for_each_line(reader, |n, t| {
        match (&device, args.imp) {
            (_, Impl::Ref) => {
                let p = parse_coords::<f64>(t, dims).map_err(|why| bad(n, why, t))?;
                eval_line(&noise, function, p, &mut out).map_err(Failure::stdout)?;
            }
            (Some(device), _) => {
                chunk.push(parse_coords::<f32>(t, dims).map_err(|why| bad(n, why, t))?);
                if chunk.len() == CHUNK {
                    device.run(&chunk, &mut out)?;
                    chunk.clear();
                }
            }
            (None, _) => {
                let p = parse_coords::<f32>(t, dims).map_err(|why| bad(n, why, t))?;
                eval_line(&noise, function, p, &mut out).map_err(Failure::stdout)?;
            }
        }
        Ok(())
    })?;
    if let Some(device) = &device
        && !chunk.is_empty()
    {
        device.run(&chunk, &mut out)?;
    }
    out.flush().map_err(Failure::stdout)?;
    Ok(())
}
