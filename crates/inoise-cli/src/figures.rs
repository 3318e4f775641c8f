//! The paper's figures and defects (Perlin 2002, Figures 1 and 2, §2), computed on
//! the CPU from the reference. The device kernels `glsl/kernels/paper_fig*.comp`
//! mirror these formulas line by line in f32, so the two renders can be compared; both
//! take the scene constants from [`inoise::figures`] (the kernels through the generated
//! `glsl/kernels/paper_scene.glsl`).

use inoise::{Basis, Noise};

/// Which noise a figure panel uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Panel {
    /// (a): the 1985 noise, cubic interpolant and random unit gradients.
    Classic,
    /// (b): Improved Noise, quintic interpolant and the 12 edge gradients.
    Improved,
}

impl Panel {
    /// Both panels, (a) first.
    pub const BOTH: [Panel; 2] = [Panel::Classic, Panel::Improved];

    /// `a` or `b`.
    pub fn letter(self) -> char {
        match self {
            Panel::Classic => 'a',
            Panel::Improved => 'b',
        }
    }
}

/// The figures' scene constants: defined once in [`inoise::figures`], from which
/// `cargo xtask shaders` generates `glsl/kernels/paper_scene.glsl` for the kernels.
pub use inoise::figures::{fig1, fig2};

fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn normalize(a: [f32; 3]) -> [f32; 3] {
    let inv = 1.0 / dot(a, a).sqrt();
    [a[0] * inv, a[1] * inv, a[2] * inv]
}

/// Figure 1 at pixel `(px, py)` of a `size`-pixel square: a superquadric
/// `x^4 + y^4 + z^4 = 1` seen along -z, its normal tilted by the noise gradient
/// (bump mapping) and lit with a tight specular highlight. Returns intensity in [0, 1].
pub fn fig1_pixel(noise: &Noise, panel: Panel, px: u32, py: u32, size: u32) -> f32 {
    use fig1::*;
    // 1/size once, as the kernel receives it (a division there would not be exact).
    let inv = 1.0 / size as f32;
    let x = ((px as f32 + 0.5) * inv * 2.0 - 1.0) * EXTENT;
    let y = (1.0 - (py as f32 + 0.5) * inv * 2.0) * EXTENT;
    let r = 1.0 - x * x * x * x - y * y * y * y;
    if r <= 0.0 {
        return BACKGROUND;
    }
    let z = r.sqrt().sqrt();
    let n = normalize([x * x * x, y * y * y, z * z * z]);
    let q = [x * FREQ, y * FREQ, z * FREQ];
    let g = match panel {
        Panel::Classic => noise.classic_grad(q),
        Panel::Improved => noise.noise_grad(q),
    };
    let amp = if panel == Panel::Classic { AMP_CLASSIC } else { AMP };
    let g = [g[1] * FREQ, g[2] * FREQ, g[3] * FREQ];
    let gn = dot(g, n);
    let nb =
        normalize([n[0] - amp * (g[0] - gn * n[0]), n[1] - amp * (g[1] - gn * n[1]), n[2] - amp * (g[2] - gn * n[2])]);
    let l = normalize(LIGHT);
    let h = normalize([l[0], l[1], l[2] + 1.0]);
    // `pow` in the kernel; Rust's powf is more accurate, hence the comparison bound.
    let diffuse = dot(nb, l).max(0.0);
    let spec = dot(nb, h).max(0.0).powf(SHININESS);
    (0.05 + 0.55 * diffuse + 0.9 * spec).min(1.0)
}

/// Figure 2 at pixel `(px, py)`: the noise value on the slice `z = Z`.
pub fn fig2_value(noise: &Noise, panel: Panel, px: u32, py: u32) -> f32 {
    use fig2::*;
    let p = [(px as f32 + 0.5) * CELLS_PER_PIXEL, (py as f32 + 0.5) * CELLS_PER_PIXEL, Z];
    match panel {
        Panel::Classic => noise.classic(p),
        Panel::Improved => noise.noise(p),
    }
}

/// [`fig2_value`] in f64 at the same point (the reference, for the record).
pub fn fig2_value_f64(noise: &Noise, panel: Panel, px: u32, py: u32) -> f64 {
    use fig2::*;
    let p = [(px as f32 + 0.5) * CELLS_PER_PIXEL, (py as f32 + 0.5) * CELLS_PER_PIXEL, Z].map(|v| v as f64);
    match panel {
        Panel::Classic => noise.classic(p),
        Panel::Improved => noise.noise(p),
    }
}

/// Figure 2's display mapping of a noise value to an intensity.
pub fn fig2_intensity(panel: Panel, v: f32) -> f32 {
    let gain = if panel == Panel::Classic { fig2::GAIN_CLASSIC } else { fig2::GAIN };
    (0.5 + gain * v).clamp(0.0, 1.0)
}

/// An intensity in [0, 1] as an 8-bit grey level.
pub fn to_u8(v: f32) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

/// Renders a `size`-pixel square with `pixel`, row by row, reporting pixels to `progress`.
pub fn render(size: u32, pixel: impl Fn(u32, u32) -> f32, progress: &dyn Fn(u64)) -> Vec<f32> {
    let mut out = vec![0f32; (size * size) as usize];
    for (py, row) in out.chunks_mut(size as usize).enumerate() {
        for (px, v) in row.iter_mut().enumerate() {
            *v = pixel(px as u32, py as u32);
        }
        progress(size as u64);
    }
    out
}

/// The defect measurements of §2 of the paper, for one panel.
#[derive(Clone, Debug, PartialEq)]
pub struct Defects {
    /// Largest jump of d2n/dx2 across a cell face.
    pub d2_jump: f64,
    /// Largest jump across a cell face of the x-derivative of the bump-mapped normal
    /// of a plane (`normalize((0,0,1) - AMP * grad n)`), the quantity a highlight shows.
    pub normal_derivative_jump: f64,
    /// Standard deviation of n; the statistics below are in units of it, so that
    /// noises of different amplitude compare by the shape of their distributions.
    pub sigma: f64,
    /// Share of samples with |n| above [`CLUMP_SIGMAS`] standard deviations.
    pub share_high: f64,
    /// The 99.99th percentile of |n|, in standard deviations.
    pub q9999: f64,
    /// Largest |n| seen, in standard deviations.
    pub max_abs: f64,
    /// Kurtosis of n (3 for a Gaussian; higher means heavier tails: clumps).
    pub kurtosis: f64,
    /// Directional bias of the gradient: mean fourth power of the directional
    /// derivative along the 3 axes over that along the 4 body diagonals (1 when the
    /// field has no preferred direction).
    pub axis_diagonal_ratio: f64,
}

/// |n| above this many standard deviations counts as "anomalously high".
pub const CLUMP_SIGMAS: f64 = 3.0;

/// Measures the defects of one panel's noise over `samples` seeded points.
pub fn defects(noise: &Noise, panel: Panel, samples: usize, seed: u64) -> Defects {
    let basis = match panel {
        Panel::Classic => Basis::Classic,
        Panel::Improved => Basis::Improved,
    };
    let mut rng = inoise::prng::SplitMix64::new(seed);
    let mut point = |s: f64| [0; 3].map(|_: i32| (rng.next_f64() * 2.0 - 1.0) * s);
    let grad = |p: [f64; 3]| match panel {
        Panel::Classic => noise.classic_grad(p),
        Panel::Improved => noise.noise_grad(p),
    };

    // Continuity across faces: at the face and one ulp below it.
    let (mut d2_jump, mut normal_jump) = (0f64, 0f64);
    for f in inoise::corpus::face_pairs(seed ^ 0xface, (samples / 20).max(1000), 64.0) {
        let (p, left, a) = (f.on, f.below, f.axis);
        let (r, l) = (noise.axis_derivatives(basis, p, a), noise.axis_derivatives(basis, left, a));
        d2_jump = d2_jump.max((r[2] - l[2]).abs());
        if a == 0 {
            let h = 1e-6;
            let dn = |q: [f64; 3], dir: f64| {
                let mut q2 = q;
                q2[0] += dir * h;
                let (n0, n1) = (bump_normal(grad(q)), bump_normal(grad(q2)));
                [0, 1, 2].map(|k: usize| (n1[k] - n0[k]) / (dir * h))
            };
            let (dr, dl) = (dn(p, 1.0), dn(left, -1.0));
            let jump = ((dr[0] - dl[0]).powi(2) + (dr[1] - dl[1]).powi(2) + (dr[2] - dl[2]).powi(2)).sqrt();
            normal_jump = normal_jump.max(jump);
        }
    }

    // Value distribution and directional bias over the same points for both panels.
    let mut values = Vec::with_capacity(samples);
    let (mut axis2, mut diag2) = (0f64, 0f64);
    let diag = 1.0 / 3f64.sqrt();
    let diagonals = [[diag, diag, diag], [diag, diag, -diag], [diag, -diag, diag], [-diag, diag, diag]];
    for _ in 0..samples {
        let g = grad(point(256.0));
        values.push(g[0]);
        axis2 += (g[1].powi(4) + g[2].powi(4) + g[3].powi(4)) / 3.0;
        diag2 += diagonals.iter().map(|d| (g[1] * d[0] + g[2] * d[1] + g[3] * d[2]).powi(4)).sum::<f64>() / 4.0;
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let m2 = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    let m4 = values.iter().map(|v| (v - mean).powi(4)).sum::<f64>() / n;
    let sigma = m2.sqrt();
    let mut abs: Vec<f64> = values.iter().map(|v| v.abs() / sigma).collect();
    abs.sort_by(f64::total_cmp);
    Defects {
        d2_jump,
        normal_derivative_jump: normal_jump,
        sigma,
        share_high: abs.iter().filter(|&&v| v > CLUMP_SIGMAS).count() as f64 / n,
        q9999: abs[((n * 0.9999) as usize).min(abs.len() - 1)],
        max_abs: *abs.last().unwrap_or(&0.0),
        kurtosis: m4 / (m2 * m2),
        axis_diagonal_ratio: axis2 / diag2,
    }
}

/// The bump-mapped normal of the plane z = 0 under `grad = [n, dx, dy, dz]`.
fn bump_normal(g: [f64; 4]) -> [f64; 3] {
    let a = fig1::AMP as f64;
    let v = [-a * g[1], -a * g[2], 1.0];
    let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    v.map(|c| c / len)
}
