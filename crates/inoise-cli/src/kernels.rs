//! What each shipped kernel computes, in terms of the reference, and how its inputs and
//! outputs are laid out (`docs/SPEC.md` §12). This is where the harness (which knows
//! Vulkan), the assets (which know SPIR-V) and the reference (which knows noise) meet.

use anyhow::{Context as _, Result, bail, ensure};
use inoise::{Fractal, Noise, Perm};
use inoise_vk::reflect::Interface;
use inoise_vk::{BindingDesc, KernelLayout, SpecDesc};
use std::path::Path;

/// Period used to check `noise_periodic` (one odd, one power of two, one full).
pub const CHECK_PERIOD: [u32; 3] = [7, 16, 256];
/// Permutation seed used to check the `*_buffer` kernels, so that they prove a
/// non-default table reaches the device.
pub const CHECK_PERM_SEED: u64 = 2002;

/// The reference function a kernel computes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Function {
    /// `noise` (`hash & 15`).
    Noise,
    /// `noise_gp` (expanded table).
    NoiseGp,
    /// `noise_grad`.
    NoiseGrad,
    /// `noise_cell`.
    Cell,
    /// `noise_cell_grad`.
    CellGrad,
    /// `noise` with a period.
    Periodic,
    /// Classic noise.
    Classic,
    /// Classic noise with gradient.
    ClassicGrad,
    /// The fBm/turbulence/ridged image kernel.
    FbmGrid,
    /// Figure 1 of the paper (shaded superquadric; sqrt and pow, so compared with a bound).
    Fig1,
    /// Figure 2 of the paper (noise values on a slice; exact).
    Fig2,
    /// `noise` on a grid the kernel makes itself (`noise_grid`).
    NoiseGrid,
    /// `noise_gp` on such a grid (`noise_gp_grid`).
    NoiseGpGrid,
    /// A peer that is not Perlin's function (timed by `inoise bench`, no reference).
    Peer,
}

impl Function {
    /// Outputs per point (1 value, or value + gradient).
    pub fn outputs(self) -> usize {
        match self {
            Function::NoiseGrad | Function::CellGrad | Function::ClassicGrad => 4,
            _ => 1,
        }
    }

    /// Bytes of one input element (0: the kernel makes its own points).
    pub fn input_stride(self) -> u32 {
        match self {
            Function::Cell | Function::CellGrad => 32,
            Function::FbmGrid | Function::Fig1 | Function::Fig2 | Function::NoiseGrid | Function::NoiseGpGrid => 0,
            _ => 16,
        }
    }

    /// Whether the kernel makes its own points (an image).
    pub fn image(self) -> bool {
        matches!(
            self,
            Function::FbmGrid | Function::Fig1 | Function::Fig2 | Function::NoiseGrid | Function::NoiseGpGrid
        )
    }

    /// Whether the kernel computes `noise` / `noise_gp` over a [`Grid`] (push constants as `fbm_grid`).
    pub fn noise_grid(self) -> bool {
        matches!(self, Function::NoiseGrid | Function::NoiseGpGrid)
    }

    /// Whether the kernel takes cell + fraction points.
    pub fn cells(self) -> bool {
        matches!(self, Function::Cell | Function::CellGrad)
    }

    fn from_source(source: &str, defines: &[&str]) -> Result<Function> {
        let stem = Path::new(source).file_stem().and_then(|s| s.to_str()).unwrap_or_default();
        Ok(match stem {
            "noise" if defines.contains(&"INOISE_GRADIENT_EXPANDED") => Function::NoiseGp,
            "noise" => Function::Noise,
            "noise_grad" => Function::NoiseGrad,
            "cell" => Function::Cell,
            "cell_grad" => Function::CellGrad,
            "periodic" => Function::Periodic,
            "classic" => Function::Classic,
            "classic_grad" => Function::ClassicGrad,
            "fbm_grid" => Function::FbmGrid,
            "paper_fig1" => Function::Fig1,
            "paper_fig2" => Function::Fig2,
            "noise_grid" if defines.contains(&"INOISE_GRADIENT_EXPANDED") => Function::NoiseGpGrid,
            "noise_grid" => Function::NoiseGrid,
            "peer_mod289" => Function::Peer,
            other => bail!("no reference is known for kernel source {other:?}"),
        })
    }
}

/// A kernel ready to be checked: its SPIR-V, layout and meaning.
#[derive(Clone, Debug)]
pub struct Target {
    /// Module name (or the file name of a user module).
    pub name: String,
    /// SPIR-V words.
    pub words: Vec<u32>,
    /// Layout for the harness.
    pub layout: KernelLayout,
    /// What it computes.
    pub function: Function,
    /// Whether it reads its tables from binding 2.
    pub tables_buffer: bool,
    /// Permutation seed of the table buffer (`*_buffer` kernels only).
    pub seed: u64,
    /// Period pushed to `noise_periodic`.
    pub period: [u32; 3],
}

impl Target {
    /// A module of the manifest.
    pub fn shipped(m: &inoise_shaders::Module) -> Result<Target> {
        let function = Function::from_source(m.source, m.defines)?;
        let layout = KernelLayout {
            entry_point: m.entry_point.to_string(),
            local_size: m.local_size,
            bindings: m
                .bindings
                .iter()
                .map(|b| BindingDesc { set: b.set, binding: b.binding, readonly: b.readonly })
                .collect(),
            push_constant_size: m.push_constants.map_or(0, |p| p.size),
            spec_constants: m.spec_constants.iter().map(|s| SpecDesc { id: s.id as u32, size: 4 }).collect(),
        };
        Ok(Target {
            name: m.name.to_string(),
            words: m.spirv.to_vec(),
            layout,
            function,
            tables_buffer: m.bindings.iter().any(|b| b.binding == 2),
            seed: CHECK_PERM_SEED,
            period: CHECK_PERIOD,
        })
    }

    /// A user's own module implementing the point-kernel interface (SPEC §12): checked
    /// with `spirv-val` and naga before anything reaches the driver.
    pub fn user_file(path: &Path) -> Result<Target> {
        let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
        ensure!(
            !bytes.is_empty() && bytes.len() % 4 == 0,
            "{}: {} bytes is not a whole number of SPIR-V words",
            path.display(),
            bytes.len()
        );
        ensure!(
            bytes[..4] == 0x0723_0203u32.to_le_bytes(),
            "{}: not a SPIR-V module (magic number 0x{:08x}, want 0x07230203 little-endian)",
            path.display(),
            u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]])
        );
        spirv_val(path)?;
        let iface = inoise_vk::reflect::reflect(&bytes)
            .with_context(|| format!("{}: naga rejects the module", path.display()))?;
        let (function, tables_buffer) = point_interface(&iface)
            .with_context(|| format!("{}: not the point-kernel interface of docs/SPEC.md §12", path.display()))?;
        let words = bytes.chunks_exact(4).map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]])).collect();
        let layout = KernelLayout {
            entry_point: iface.entry_point.clone(),
            local_size: iface.local_size,
            bindings: iface
                .bindings
                .iter()
                .map(|b| BindingDesc { set: b.set, binding: b.binding, readonly: b.readonly })
                .collect(),
            push_constant_size: iface.push_constants.as_ref().map_or(0, |p| p.size),
            spec_constants: Vec::new(),
        };
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "module".into());
        Ok(Target { name, words, layout, function, tables_buffer, seed: CHECK_PERM_SEED, period: CHECK_PERIOD })
    }

    /// The noise the reference evaluates for this kernel.
    pub fn noise(&self) -> Noise {
        let base = if self.tables_buffer { Noise::seeded(self.seed) } else { Noise::PERLIN };
        match self.function {
            Function::Periodic => base.periodic(self.period).expect("periods are checked when set"),
            _ => base,
        }
    }

    /// The table buffer to bind, for `*_buffer` kernels.
    pub fn table_words(&self) -> Option<[u32; inoise::GPU_WORDS]> {
        self.tables_buffer.then(|| Perm::seeded(self.seed).gpu_words())
    }

    /// Push constants for a chunk of `count` points.
    pub fn push(&self, count: u32) -> Vec<u8> {
        let mut p = count.to_le_bytes().to_vec();
        if self.function == Function::Periodic {
            p.extend_from_slice(&[0u8; 12]);
            for v in self.period {
                p.extend_from_slice(&v.to_le_bytes());
            }
            p.extend_from_slice(&0u32.to_le_bytes());
        }
        p
    }
}

/// Runs `spirv-val` on a file; a missing tool names its Debian package.
fn spirv_val(path: &Path) -> Result<()> {
    let out = std::process::Command::new("spirv-val").args(["--target-env", "vulkan1.0"]).arg(path).output().map_err(
        |e| anyhow::anyhow!("cannot run spirv-val ({e}): install spirv-tools (Debian: apt-get install spirv-tools)"),
    )?;
    if !out.status.success() {
        bail!("{}: spirv-val rejects the module:\n{}", path.display(), String::from_utf8_lossy(&out.stderr).trim());
    }
    Ok(())
}

/// Checks a reflected interface against SPEC §12 and infers the function from it.
fn point_interface(i: &Interface) -> Result<(Function, bool)> {
    ensure!(i.stage == "compute", "stage is {}, want compute", i.stage);
    ensure!(i.local_size[1] == 1 && i.local_size[2] == 1, "local size {:?}, want (x, 1, 1)", i.local_size);
    ensure!(i.specialization_constants.is_empty(), "point kernels take no specialization constants");
    let find = |b: u32| i.bindings.iter().find(|x| x.set == 0 && x.binding == b);
    ensure!(i.bindings.iter().all(|b| b.set == 0 && b.binding <= 2), "bindings must be set 0, bindings 0..=2");
    let input = find(0).context("no input buffer at set 0, binding 0")?;
    let output = find(1).context("no output buffer at set 0, binding 1")?;
    ensure!(input.readonly, "binding 0 (inputs) must be readonly");
    ensure!(input.length.is_none() && output.length.is_none(), "inputs and outputs must be runtime-sized arrays");
    let function = match (input.stride, output.stride) {
        (16, 4) => Function::Noise,
        (16, 16) => Function::NoiseGrad,
        (32, 4) => Function::Cell,
        (32, 16) => Function::CellGrad,
        (a, b) => bail!("input stride {a} and output stride {b}: want 16 or 32 in, 4 or 16 out"),
    };
    let tables = match find(2) {
        Some(t) => {
            ensure!(
                t.readonly && t.stride == 4,
                "binding 2 must be the readonly table buffer of SPEC §11 (uint words)"
            );
            true
        }
        None => false,
    };
    let push = i.push_constants.as_ref().context("no push-constant block (want `uint count` at offset 0)")?;
    ensure!(
        push.members.first().is_some_and(|m| m.offset == 0 && m.ty == "u32") && push.size == 4,
        "push constants must be exactly {{ uint count; }}"
    );
    Ok((function, tables))
}

/// The f32 mirror and f64 reference of `noise_grid` / `noise_gp_grid` at `p`.
pub fn reference_noise_grid(noise: &Noise, function: Function, p: [f32; 3]) -> (f32, f64) {
    let v = if function == Function::NoiseGpGrid { noise.noise_gp(p) } else { noise.noise(p) };
    (v, noise.noise(p.map(|v| v as f64)))
}

/// A grid the `fbm_grid` kernel is checked on: its push constants and the point of each pixel.
#[derive(Clone, Copy, Debug)]
pub struct Grid {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Slice.
    pub z: f32,
    /// Position of pixel (0, 0).
    pub origin: [f32; 2],
    /// Step per pixel.
    pub scale: [f32; 2],
}

impl Grid {
    /// Push constants (SPEC §12).
    pub fn push(&self) -> Vec<u8> {
        let mut p = Vec::with_capacity(32);
        for w in [self.width * self.height, self.width, self.height, self.z.to_bits()] {
            p.extend_from_slice(&w.to_le_bytes());
        }
        for f in [self.origin[0], self.origin[1], self.scale[0], self.scale[1]] {
            p.extend_from_slice(&f.to_le_bytes());
        }
        p
    }

    /// The point of pixel `i`, as the kernel computes it.
    pub fn point(&self, i: u32) -> [f32; 3] {
        let (px, py) = (i % self.width, i / self.width);
        [self.origin[0] + px as f32 * self.scale[0], self.origin[1] + py as f32 * self.scale[1], self.z]
    }
}

/// Fractal settings `fbm_grid` is checked with: one per mode (fBm, turbulence, ridged).
pub fn grid_fractals() -> [(u32, Fractal); 3] {
    [
        (0, Fractal { octaves: 5, lacunarity: 2.0, gain: 0.5, offset: 1.0 }),
        (1, Fractal { octaves: 4, lacunarity: 1.9, gain: 0.55, offset: 1.0 }),
        (2, Fractal { octaves: 6, lacunarity: 2.1, gain: 0.45, offset: 0.9 }),
    ]
}

/// Specialization values for `fbm_grid` (ids 0..=4: octaves, lacunarity, gain, offset, mode).
pub fn grid_spec(mode: u32, f: &Fractal) -> Vec<(u32, [u8; 4])> {
    vec![
        (0, (f.octaves as i32).to_le_bytes()),
        (1, (f.lacunarity as f32).to_le_bytes()),
        (2, (f.gain as f32).to_le_bytes()),
        (3, (f.offset as f32).to_le_bytes()),
        (4, (mode as i32).to_le_bytes()),
    ]
}

/// The f32 mirror and the f64 reference of one output set at a vec3 point.
pub fn reference(noise: &Noise, function: Function, p: [f32; 3]) -> ([f32; 4], [f64; 4]) {
    let w = p.map(|v| v as f64);
    let one32 = |v: f32| [v, 0.0, 0.0, 0.0];
    let one64 = |v: f64| [v, 0.0, 0.0, 0.0];
    match function {
        Function::Noise | Function::Periodic => (one32(noise.noise(p)), one64(noise.noise(w))),
        Function::NoiseGp => (one32(noise.noise_gp(p)), one64(noise.noise(w))),
        Function::NoiseGrad => (noise.noise_grad(p), noise.noise_grad(w)),
        Function::Classic => (one32(noise.classic(p)), one64(noise.classic(w))),
        Function::ClassicGrad => (noise.classic_grad(p), noise.classic_grad(w)),
        Function::Cell
        | Function::CellGrad
        | Function::FbmGrid
        | Function::Fig1
        | Function::Fig2
        | Function::NoiseGrid
        | Function::NoiseGpGrid
        | Function::Peer => {
            unreachable!("cell and image kernels have their own reference paths; a peer has none")
        }
    }
}

/// The f32 mirror and the f64 reference at a cell + fraction point.
pub fn reference_cell(noise: &Noise, function: Function, cell: [i32; 3], frac: [f32; 3]) -> ([f32; 4], [f64; 4]) {
    let w = frac.map(|v| v as f64);
    match function {
        Function::Cell => ([noise.noise_cell(cell, frac), 0.0, 0.0, 0.0], [noise.noise_cell(cell, w), 0.0, 0.0, 0.0]),
        _ => (noise.noise_cell_grad(cell, frac), noise.noise_cell_grad(cell, w)),
    }
}

/// The f32 mirror and f64 reference of `fbm_grid` in `mode` at `p`.
pub fn reference_grid(noise: &Noise, mode: u32, f: &Fractal, p: [f32; 3]) -> (f32, f64) {
    // The device sees the parameters as f32: round them once, as the spec values are.
    let f32s = Fractal {
        lacunarity: f.lacunarity as f32 as f64,
        gain: f.gain as f32 as f64,
        offset: f.offset as f32 as f64,
        ..*f
    };
    let w = p.map(|v| v as f64);
    match mode {
        0 => (noise.fbm(p, &f32s), noise.fbm(w, &f32s)),
        1 => (noise.turbulence(p, &f32s), noise.turbulence(w, &f32s)),
        _ => (noise.ridged(p, &f32s), noise.ridged(w, &f32s)),
    }
}

/// A vec3 point as the cell + fraction input of the cell kernels (`floor` and the exact
/// remainder, so `cell + frac` is the same point).
pub fn split_cell(p: [f32; 3]) -> ([i32; 3], [f32; 3]) {
    let c = p.map(f32::floor);
    ([c[0] as i32, c[1] as i32, c[2] as i32], [p[0] - c[0], p[1] - c[1], p[2] - c[2]])
}

/// The points a point kernel is run on.
#[derive(Clone, Copy, Debug)]
pub enum Points<'a> {
    /// `vec3` points (sent as `vec4`).
    Vec3(&'a [[f32; 3]]),
    /// Cell + fraction points.
    Cells(&'a [([i32; 3], [f32; 3])]),
}

impl Points<'_> {
    fn len(&self) -> usize {
        match self {
            Points::Vec3(p) => p.len(),
            Points::Cells(c) => c.len(),
        }
    }

    /// The input buffer's bytes (SPEC §12).
    fn bytes(&self) -> Vec<u8> {
        match self {
            Points::Vec3(p) => {
                p.iter().flat_map(|p| [p[0], p[1], p[2], 0.0].into_iter().flat_map(f32::to_le_bytes)).collect()
            }
            Points::Cells(c) => c
                .iter()
                .flat_map(|(cell, f)| {
                    let ints = [cell[0], cell[1], cell[2], 0].into_iter().flat_map(i32::to_le_bytes);
                    ints.chain([f[0], f[1], f[2], 0.0].into_iter().flat_map(f32::to_le_bytes))
                })
                .collect(),
        }
    }
}

/// Runs a point kernel over `points`: its outputs (`outputs()` floats per point) and the
/// run's statistics. `progress` gets the number of points each chunk completed.
pub fn run_points(
    ctx: &inoise_vk::Context,
    t: &Target,
    points: Points<'_>,
    progress: &dyn Fn(u64),
) -> Result<(Vec<f32>, inoise_vk::RunStats)> {
    ensure!(!t.function.image(), "{} makes its own points", t.name);
    ensure!(t.function.cells() == matches!(points, Points::Cells(_)), "{}: wrong kind of input points", t.name);
    let kernel = inoise_vk::Kernel::new(ctx, &t.words, &t.layout, &[])?;
    let tables = t
        .table_words()
        .map(|w| inoise_vk::Buffer::from_bytes(ctx, &w.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<u8>>()))
        .transpose()?;
    let resident: Vec<&inoise_vk::Buffer> = tables.iter().collect();
    let input = points.bytes();
    let outs = t.function.outputs();
    let mut out = vec![0u8; points.len() * 4 * outs];
    let last = std::cell::Cell::new(0u64);
    let step = |done: u64, _total: u64| {
        progress(done - last.get());
        last.set(done);
    };
    let stats = ctx.run_elementwise(
        &kernel,
        inoise_vk::ElementwiseJob {
            n: points.len() as u64,
            inputs: &[(&input, t.function.input_stride())],
            outputs: &mut [(&mut out, 4 * outs as u32)],
            resident_buffers: &resident,
            push: &|count| t.push(count),
            progress: Some(&step),
        },
    )?;
    let values = out.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
    Ok((values, stats))
}

/// Runs an image kernel (`fbm_grid`, `paper_fig*`) that writes `n` floats, in one chunk
/// (its pixel index would restart in a second one).
pub fn run_image(
    ctx: &inoise_vk::Context,
    t: &Target,
    n: u32,
    push: &[u8],
    spec: &[(u32, [u8; 4])],
) -> Result<(Vec<f32>, inoise_vk::RunStats)> {
    ensure!(t.function.image(), "{} is a point kernel", t.name);
    let kernel = inoise_vk::Kernel::new(ctx, &t.words, &t.layout, spec)?;
    let tables = t
        .table_words()
        .map(|w| inoise_vk::Buffer::from_bytes(ctx, &w.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<u8>>()))
        .transpose()?;
    let resident: Vec<&inoise_vk::Buffer> = tables.iter().collect();
    let mut out = vec![0u8; n as usize * 4];
    let stats = ctx.run_elementwise(
        &kernel,
        inoise_vk::ElementwiseJob {
            n: n as u64,
            inputs: &[],
            outputs: &mut [(&mut out, 4)],
            resident_buffers: &resident,
            push: &|_| push.to_vec(),
            progress: None,
        },
    )?;
    ensure!(stats.chunks == 1, "{}: {n} pixels do not fit one chunk of the memory budget", t.name);
    let values = out.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
    Ok((values, stats))
}

/// Push constants of the `paper_fig*` kernels: `{ count, size, 1/size, basis }`.
pub fn figure_push(size: u32, basis: u32) -> Vec<u8> {
    let words = [size * size, size, (1.0 / size as f32).to_bits(), basis];
    words.iter().flat_map(|w| w.to_le_bytes()).collect()
}
