//! The scene constants of the paper's Figures 1 and 2 (Perlin 2002; `docs/PAPER.md`), defined
//! once. The CPU renders (`inoise_cli::figures`) read them here, and `cargo xtask shaders` writes
//! them into the generated `glsl/kernels/paper_scene.glsl` that `paper_fig1.comp` and
//! `paper_fig2.comp` include, so the device and the CPU draw the same scene.
//!
//! Every value is an `f32` (the precision both renders work in); the generator prints each in a
//! form that glslang reads back to the same bits, and checks that it does.

/// Figure 1: a bump-mapped superquadric `x^4 + y^4 + z^4 = 1` seen along -z.
pub mod fig1 {
    /// Half-width of the view, in object units.
    pub const EXTENT: f32 = 1.15;
    /// Noise frequency on the surface (cells per object unit).
    pub const FREQ: f32 = 3.0;
    /// Bump amplitude for Improved Noise: how far the noise tilts the normal.
    pub const AMP: f32 = 0.09;
    /// Bump amplitude for the classic noise: `AMP` times the ratio of the two noises'
    /// standard deviations (0.270 / 0.181), so both surfaces are equally rough.
    pub const AMP_CLASSIC: f32 = 0.134;
    /// Specular exponent: a tight highlight shows the normal's derivative.
    pub const SHININESS: f32 = 90.0;
    /// Light direction (normalised by both renders).
    pub const LIGHT: [f32; 3] = [-0.45, 0.55, 0.70];
    /// Background intensity.
    pub const BACKGROUND: f32 = 0.06;
}

/// Figure 2: noise on a slice of the volume, one panel per basis.
pub mod fig2 {
    /// Noise cells per pixel: 1/16, i.e. 16 pixels a cell (32 cells across 512 pixels).
    pub const CELLS_PER_PIXEL: f32 = 0.0625;
    /// The slice of the noise volume shown (off the lattice planes).
    pub const Z: f32 = 0.37;
    /// Display mapping `0.5 + GAIN * n` for Improved Noise: +-3 standard deviations
    /// (sigma = 0.270) span black to white. CPU only (the kernel returns the noise value).
    pub const GAIN: f32 = 0.62;
    /// The same for the classic noise (sigma = 0.181). CPU only.
    pub const GAIN_CLASSIC: f32 = 0.92;
}
