//! `inoise eval`: the reference at points given as text, printed in Rust's shortest
//! round-trip form so that another implementation can be compared bit for bit.

use crate::Failure;
use crate::kinds::{Params, point};
use crate::modules::{LoadedModule, Source};
use anyhow::{Context, anyhow};
use inoise::{Fractal, Noise, Real};
use inoise_shaders::{Kind, PointFn, Tables};
use std::io::{BufRead, BufWriter, Write};
use std::path::PathBuf;

/// Which implementation computes the values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Impl {
    /// The f64 reference (Perlin's bits).
    Ref,
    /// The f32 profile on the CPU (what the GPU computes).
    #[value(name = "ref-f32")]
    RefF32,
    /// A shipped kernel on a Vulkan device (f32).
    Vk,
}

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Read points from FILE instead of stdin.
    #[arg(long, value_name = "FILE")]
    input: Option<PathBuf>,
    /// Implementation.
    #[arg(long = "impl", value_enum, default_value_t = Impl::Ref)]
    imp: Impl,
    /// With `--impl vk`: the device and the fence timeout.
    #[command(flatten)]
    device: crate::devices::DeviceArgs,
    /// With `--impl vk`: the module to run (default: the one the other options select).
    #[arg(long, value_name = "NAME")]
    kernel: Option<String>,
    /// Print `value dx dy dz` (the analytic gradient).
    #[arg(long)]
    gradient: bool,
    /// Permutation seed (0 = Perlin's table).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Period per axis, each 1..=256, e.g. `--period 16,16,256`.
    #[arg(long, value_name = "PX,PY,PZ", value_parser = parse_period)]
    period: Option<[u32; 3]>,
    /// Classic (1985) noise instead of Improved Noise.
    #[arg(long, conflicts_with_all = ["fbm", "turbulence", "ridged", "expanded"])]
    classic: bool,
    /// Use the expanded gradient table (paper §4); same values.
    #[arg(long)]
    expanded: bool,
    /// fBm with this many octaves.
    #[arg(long, value_name = "OCTAVES", value_parser = clap::value_parser!(u32).range(1..=32),
          conflicts_with_all = ["turbulence", "ridged", "gradient", "expanded"])]
    fbm: Option<u32>,
    /// Turbulence (sum of |noise|) with this many octaves.
    #[arg(long, value_name = "OCTAVES", value_parser = clap::value_parser!(u32).range(1..=32),
          conflicts_with_all = ["ridged", "gradient", "expanded"])]
    turbulence: Option<u32>,
    /// Ridged noise with this many octaves.
    #[arg(long, value_name = "OCTAVES", value_parser = clap::value_parser!(u32).range(1..=32),
          conflicts_with_all = ["gradient", "expanded"])]
    ridged: Option<u32>,
    /// Frequency ratio between octaves.
    #[arg(long, default_value_t = 2.0)]
    lacunarity: f64,
    /// Amplitude ratio between octaves.
    #[arg(long, default_value_t = 0.5)]
    gain: f64,
    /// Ridge offset for --ridged.
    #[arg(long, default_value_t = 1.0)]
    offset: f64,
}

fn parse_period(s: &str) -> Result<[u32; 3], String> {
    let parts: Vec<&str> = s.split(',').collect();
    let [a, b, c] = parts[..] else {
        return Err(format!("expected three periods PX,PY,PZ, got {s:?}"));
    };
    let one = |t: &str| -> Result<u32, String> {
        let v: u32 = t.trim().parse().map_err(|_| format!("{t:?} is not a whole number"))?;
        if (1..=256).contains(&v) { Ok(v) } else { Err(format!("period {v} is outside 1..=256")) }
    };
    Ok([one(a)?, one(b)?, one(c)?])
}

/// What to compute at each point.
#[derive(Clone, Copy)]
enum Function {
    Noise { expanded: bool, gradient: bool },
    Classic { gradient: bool },
    Fbm(Fractal),
    Turbulence(Fractal),
    Ridged(Fractal),
}

impl Args {
    /// The shipped module that computes `function` with these options on a device: the one
    /// `--kernel` names, or the first of the catalogue whose kind and tables fit.
    fn device_module(&self, function: Function) -> Result<LoadedModule, Failure> {
        let seeded = self.seed != 0;
        let kind = match function {
            Function::Noise { gradient: true, expanded: true } => {
                return Err(unsupported("--gradient with --expanded"));
            }
            Function::Noise { gradient: true, .. } => Kind::Point(PointFn::NoiseGrad),
            Function::Noise { expanded: true, .. } => Kind::Point(PointFn::NoiseGp),
            Function::Noise { .. } if self.period.is_some() => Kind::Point(PointFn::NoisePeriodic),
            Function::Noise { .. } => Kind::Point(PointFn::Noise),
            Function::Classic { gradient: true } => Kind::Point(PointFn::ClassicGrad),
            Function::Classic { gradient: false } => Kind::Point(PointFn::Classic),
            _ => return Err(unsupported("fractal sums (the device's fractal grid kernel renders images, not points)")),
        };
        if self.period.is_some() && kind != Kind::Point(PointFn::NoisePeriodic) {
            return Err(unsupported("--period with --gradient, --expanded or --classic"));
        }
        // A seeded permutation needs a table buffer; Perlin's is in every kind of table.
        let tables_fit = |t: Tables| !seeded || t.buffer();
        let m = match &self.kernel {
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
                "kernel {} computes {:?} with {:?} tables, not what the options ask for ({kind:?}{})",
                m.name,
                m.kind,
                m.tables,
                if seeded { " with a seeded table" } else { "" }
            )));
        }
        Ok(m)
    }

    fn function(&self) -> Function {
        let fractal = |octaves| Fractal { octaves, lacunarity: self.lacunarity, gain: self.gain, offset: self.offset };
        match (self.classic, self.fbm, self.turbulence, self.ridged) {
            (true, ..) => Function::Classic { gradient: self.gradient },
            (_, Some(o), ..) => Function::Fbm(fractal(o)),
            (_, _, Some(o), _) => Function::Turbulence(fractal(o)),
            (_, _, _, Some(o)) => Function::Ridged(fractal(o)),
            _ => Function::Noise { expanded: self.expanded, gradient: self.gradient },
        }
    }

    fn noise(&self) -> anyhow::Result<Noise> {
        let n = Noise::seeded(self.seed);
        match self.period {
            Some(p) => Ok(n.periodic(p)?),
            None => Ok(n),
        }
    }
}

fn unsupported(what: &str) -> Failure {
    Failure::input(anyhow!("--impl vk: no shipped kernel computes {what}; use --impl ref-f32"))
}

/// Evaluates `f` at `p` in precision `T`, writing one output line.
fn eval_line<T: Real>(noise: &Noise, f: Function, p: [T; 3], out: &mut impl Write) -> std::io::Result<()> {
    let one = |v: T| [v, T::ZERO, T::ZERO, T::ZERO];
    let (vals, n) = match f {
        Function::Noise { gradient: true, .. } => (noise.noise_grad(p), 4),
        Function::Noise { expanded: true, .. } => (one(noise.noise_gp(p)), 1),
        Function::Noise { .. } => (one(noise.noise(p)), 1),
        Function::Classic { gradient: true } => (noise.classic_grad(p), 4),
        Function::Classic { gradient: false } => (one(noise.classic(p)), 1),
        Function::Fbm(fr) => (one(noise.fbm(p, &fr)), 1),
        Function::Turbulence(fr) => (one(noise.turbulence(p, &fr)), 1),
        Function::Ridged(fr) => (one(noise.ridged(p, &fr)), 1),
    };
    for (i, v) in vals[..n].iter().enumerate() {
        if i > 0 {
            out.write_all(b" ")?;
        }
        write!(out, "{v}")?;
    }
    out.write_all(b"\n")
}

/// Parses one input line: `None` for blank and comment lines.
pub fn parse_point(line: &str) -> Option<Result<[f64; 3], String>> {
    let t = line.trim();
    if t.is_empty() || t.starts_with('#') {
        return None;
    }
    let fields: Vec<&str> = t.split_whitespace().collect();
    if fields.len() != 3 {
        return Some(Err(format!("expected three numbers `x y z`, found {}", fields.len())));
    }
    let mut p = [0.0; 3];
    for (slot, f) in p.iter_mut().zip(&fields) {
        match f.parse::<f64>() {
            Ok(v) => *slot = v,
            Err(_) => return Some(Err(format!("{f:?} is not a number"))),
        }
    }
    Some(Ok(p))
}

pub fn run(args: &Args) -> Result<(), Failure> {
    let noise = args.noise().map_err(Failure::input)?;
    let function = args.function();
    let reader: Box<dyn BufRead> = match &args.input {
        Some(path) => Box::new(std::io::BufReader::new(
            std::fs::File::open(path)
                .with_context(|| format!("cannot open {}", path.display()))
                .map_err(Failure::input)?,
        )),
        None => Box::new(std::io::stdin().lock()),
    };
    let mut out = BufWriter::new(std::io::stdout().lock());
    let mut device_points = Vec::new();
    for (i, line) in reader.lines().enumerate() {
        let line = line.with_context(|| format!("reading line {}", i + 1))?;
        let p = match parse_point(&line) {
            None => continue,
            Some(Ok(p)) => p,
            Some(Err(why)) => {
                return Err(Failure::input(anyhow!("line {}: {why}: {:?}", i + 1, line)));
            }
        };
        match args.imp {
            Impl::Ref => eval_line(&noise, function, p, &mut out).map_err(Failure::stdout)?,
            // Parsing as f64 then rounding once to f32 is the same as parsing as f32
            // for every decimal (no double rounding can change the result here: Rust's
            // f64 -> f32 `as` rounds to nearest, and shortest f32 output round-trips).
            Impl::RefF32 => eval_line(&noise, function, p.map(|v| v as f32), &mut out).map_err(Failure::stdout)?,
            Impl::Vk => device_points.push(p.map(|v| v as f32)),
        }
    }
    if args.imp == Impl::Vk {
        let module = args.device_module(function)?;
        let params = Params { seed: args.seed, period: args.period.unwrap_or([256; 3]) };
        let options = args.device.options(false);
        let ctx = inoise_vk::Context::new(&options).map_err(Failure::device)?;
        let (values, _) = point::run(&ctx, &module, &params, point::Points::Vec3(&device_points), &|_| {})?;
        for row in values.chunks_exact(module.kind.outputs() as usize) {
            let text: Vec<String> = row.iter().map(|v| v.to_string()).collect();
            writeln!(out, "{}", text.join(" ")).map_err(Failure::stdout)?;
        }
    }
    out.flush().map_err(Failure::stdout)?;
    Ok(())
}
