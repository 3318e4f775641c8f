//! Sums of octaves of Improved Noise: fBm, turbulence (Perlin 1985) and ridged noise, in
//! three and two dimensions, and their tiling forms (`docs/SPEC.md` §8).
//!
//! Each octave `i` samples `noise(p * freq_i)` with `freq_0 = frequency`, `freq_{i+1} =
//! freq_i * lacunarity` and weights it by `amp_0 = 1`, `amp_{i+1} = amp_i * gain`, all
//! in the working precision, so the f32 sums are what the GPU kernels compute. With
//! `normalize`, the sum is multiplied by [`Fractal::norm`], the reciprocal of the sum of
//! the amplitudes.

use crate::lattice::Axis;
use crate::noise::Noise;
use crate::real::Real;

/// Octave settings of a fractal sum.
///
/// ```
/// use inoise::{Fractal, Noise};
/// let f = Fractal { octaves: 3, frequency: 0.5, normalize: true, ..Fractal::default() };
/// let p = [1.3, -2.7];
/// let o = |k: f64| Noise::PERLIN.noise2([p[0] * k, p[1] * k]);
/// let sum = o(0.5) + 0.5 * o(1.0) + 0.25 * o(2.0);
/// assert_eq!(Noise::PERLIN.fbm2(p, &f), sum * (1.0 / 1.75));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fractal {
    /// Number of octaves (0 gives 0).
    pub octaves: u32,
    /// Frequency of the first octave: the point is scaled by it.
    pub frequency: f64,
    /// Frequency ratio between octaves.
    pub lacunarity: f64,
    /// Amplitude ratio between octaves.
    pub gain: f64,
    /// Ridge height for [`Noise::ridged`]: each octave adds `(offset - |n|)^2`.
    pub offset: f64,
    /// Multiply the sum by [`Fractal::norm`] (`1 / sum of the amplitudes`), so that fBm of
    /// noise in `[-1, 1]` stays in `[-1, 1]`.
    pub normalize: bool,
}

impl Fractal {
    /// 4 octaves, frequency 1, lacunarity 2, gain 0.5, offset 1, not normalised.
    pub const DEFAULT: Fractal =
        Fractal { octaves: 4, frequency: 1.0, lacunarity: 2.0, gain: 0.5, offset: 1.0, normalize: false };
}

impl Default for Fractal {
    /// [`Fractal::DEFAULT`].
    fn default() -> Self {
        Fractal::DEFAULT
    }
}

/// Which quantity each octave adds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Shape {
    /// fBm: `amp * n`.
    Fbm,
    /// Turbulence (Perlin 1985): `amp * |n|`.
    Turbulence,
    /// Ridged: `amp * (offset - |n|)^2`.
    Ridged,
}

impl Shape {
    /// The GLSL constant of the shape (`INOISE_FRACTAL_FBM`, `_TURBULENCE`, `_RIDGED`).
    pub const fn glsl_id(self) -> i32 {
        match self {
            Shape::Fbm => 0,
            Shape::Turbulence => 1,
            Shape::Ridged => 2,
        }
    }

    #[inline(always)]
    fn apply<T: Real>(self, n: T, offset: T) -> T {
        match self {
            Shape::Fbm => n,
            Shape::Turbulence => n.abs(),
            Shape::Ridged => {
                let r = offset - n.abs();
                r * r
            }
        }
    }
}

/// A tiling fractal was asked for whose octave periods are not whole numbers of cells in
/// `1..=256` (`docs/SPEC.md` §8).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TileError {
    /// The octave (0 is the first).
    pub octave: u32,
    /// The axis.
    pub axis: usize,
    /// `period[axis] * freq_octave`, the period that octave would need.
    pub period: f64,
}

impl core::fmt::Display for TileError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "octave {} would need a period of {} cells on axis {}: a tiling fractal needs whole periods in 1..=256 \
             (use an integer lacunarity and fewer octaves or a smaller period)",
            self.octave, self.period, self.axis
        )
    }
}

impl core::error::Error for TileError {}

/// A bound on `|noise|` in 2-D and 3-D for every permutation: `docs/SPEC.md` §10 derives the
/// largest value, 1.03635 (published analyses of Improved Noise give the same).
pub const NOISE_BOUND: f64 = 1.0364;

impl Fractal {
    /// A bound on the magnitude of every term and partial sum of `shape`'s octave sum in exact
    /// arithmetic (before [`Fractal::norm`]): `sum |amp_i| * t`, where a term is at most
    /// `t = NOISE_BOUND` (fBm, turbulence) or `(|offset| + NOISE_BOUND)^2` (ridged). Computed
    /// in f64, where it is finite whenever the f32 sum could be: above `f32::MAX` (less a
    /// margin for rounding), the f32 sum may overflow to an infinity.
    pub fn magnitude_bound(&self, shape: Shape) -> f64 {
        let term = match shape {
            Shape::Fbm | Shape::Turbulence => NOISE_BOUND,
            Shape::Ridged => {
                // `powi` is std's: the square as a product keeps the crate `no_std`.
                let b = self.offset.abs() + NOISE_BOUND;
                b * b
            }
        };
        let (mut total, mut amp) = (0.0f64, 1.0f64);
        for _ in 0..self.octaves {
            total += amp.abs() * term;
            amp *= self.gain;
        }
        total
    }

    /// The sum of the amplitudes, `1 + gain + gain^2 + ...` over the octaves, accumulated
    /// in `T` in octave order (0 for no octaves).
    pub fn amplitude_sum<T: Real>(&self) -> T {
        let gain = T::from_f64(self.gain);
        let (mut total, mut amp) = (T::ZERO, T::ONE);
        for _ in 0..self.octaves {
            total = total + amp;
            amp = amp * gain;
        }
        total
    }

    /// The normalising factor `1 / amplitude_sum` in `T` (correctly rounded), or 1 for no
    /// octaves. A GPU kernel takes it from the host: a Vulkan `OpFDiv` may be 2.5 ULP off,
    /// a multiplication is exact (`docs/SPEC.md` §8).
    pub fn norm<T: Real>(&self) -> T {
        if self.octaves == 0 {
            return T::ONE;
        }
        // For f32, the f64 quotient rounded to f32 is the correctly rounded f32 quotient:
        // f64 has more than `2 * 24 + 2` bits, so the double rounding is innocuous (Figueroa,
        // "When is double rounding innocuous?", SIGNUM 1995). For f64 it is the f64 quotient.
        T::from_f64(1.0 / self.amplitude_sum::<T>().to_f64())
    }

    /// The factor the sum is multiplied by: [`Fractal::norm`] with `normalize`, else none.
    #[inline]
    fn finish<T: Real>(&self, sum: T) -> T {
        if self.normalize { sum * self.norm::<T>() } else { sum }
    }

    /// The period of each octave of a tiling fractal whose first octave has `period`
    /// cells along an axis: `period * freq_i`, each of which must be a whole number in
    /// `1..=256`. Calls `each(periods, freq_i)` for each octave in order and stops at the
    /// first octave whose periods are not.
    fn octave_periods<T: Real, const N: usize>(
        &self,
        period: [u32; N],
        mut each: impl FnMut([u32; N], T),
    ) -> Result<(), TileError> {
        let lacunarity = T::from_f64(self.lacunarity);
        let mut freq = T::from_f64(self.frequency);
        for i in 0..self.octaves {
            let mut q = [0u32; N];
            for a in 0..N {
                let v = (T::from_f64(period[a] as f64) * freq).to_f64();
                if !(1.0..=256.0).contains(&v) || v != crate::real::floor_f64(v) {
                    return Err(TileError { octave: i, axis: a, period: v });
                }
                q[a] = v as u32;
            }
            each(q, freq);
            freq = freq * lacunarity;
        }
        Ok(())
    }

    /// Whether the tiling fractal of [`Noise::tiled2`] / [`Noise::tiled3`] exists for a
    /// first-octave period of `period` cells per axis (in `T`'s arithmetic).
    pub fn check_tiling<T: Real, const N: usize>(&self, period: [u32; N]) -> Result<(), TileError> {
        self.octave_periods::<T, N>(period, |_, _| {})
    }
}

impl Noise {
    #[inline(always)]
    fn octaves<T: Real>(&self, f: &Fractal, shape: Shape, octave: impl Fn(T) -> T) -> T {
        let (lacunarity, gain, offset) = (T::from_f64(f.lacunarity), T::from_f64(f.gain), T::from_f64(f.offset));
        let (mut sum, mut amp, mut freq) = (T::ZERO, T::ONE, T::from_f64(f.frequency));
        for _ in 0..f.octaves {
            sum = T::add_mul(sum, amp, shape.apply(octave(freq), offset));
            freq = freq * lacunarity;
            amp = amp * gain;
        }
        f.finish(sum)
    }

    /// The fractal sum of `shape` at `p` (3-D).
    pub fn fractal<T: Real>(&self, p: [T; 3], f: &Fractal, shape: Shape) -> T {
        self.octaves(f, shape, |k| self.noise([p[0] * k, p[1] * k, p[2] * k]))
    }

    /// The fractal sum of `shape` at `p` in 2-D: the 3-D sum at `z = 0`, bit for bit up to
    /// the sign of a zero (`docs/SPEC.md` §14).
    pub fn fractal2<T: Real>(&self, p: [T; 2], f: &Fractal, shape: Shape) -> T {
        self.octaves(f, shape, |k| self.noise2([p[0] * k, p[1] * k]))
    }

    /// Fractional Brownian motion: `sum amp_i * noise(p * freq_i)`.
    pub fn fbm<T: Real>(&self, p: [T; 3], f: &Fractal) -> T {
        self.fractal(p, f, Shape::Fbm)
    }

    /// Turbulence (Perlin 1985): `sum amp_i * |noise(p * freq_i)|`.
    pub fn turbulence<T: Real>(&self, p: [T; 3], f: &Fractal) -> T {
        self.fractal(p, f, Shape::Turbulence)
    }

    /// Ridged noise: `sum amp_i * (offset - |noise(p * freq_i)|)^2`.
    pub fn ridged<T: Real>(&self, p: [T; 3], f: &Fractal) -> T {
        self.fractal(p, f, Shape::Ridged)
    }

    /// [`Noise::fbm`] in 2-D.
    pub fn fbm2<T: Real>(&self, p: [T; 2], f: &Fractal) -> T {
        self.fractal2(p, f, Shape::Fbm)
    }

    /// [`Noise::turbulence`] in 2-D.
    pub fn turbulence2<T: Real>(&self, p: [T; 2], f: &Fractal) -> T {
        self.fractal2(p, f, Shape::Turbulence)
    }

    /// [`Noise::ridged`] in 2-D.
    pub fn ridged2<T: Real>(&self, p: [T; 2], f: &Fractal) -> T {
        self.fractal2(p, f, Shape::Ridged)
    }

    /// A fractal that tiles with `period[a]` cells of its first octave along axis `a`
    /// (2-D): octave `i` is periodic noise with period `period * freq_i` per axis, which
    /// must be a whole number of cells in `1..=256` ([`TileError`] otherwise). The noise's
    /// own period is not used.
    ///
    /// ```
    /// use inoise::{Fractal, Noise, Shape};
    /// let f = Fractal::default(); // 4 octaves, lacunarity 2: periods 8, 16, 32, 64
    /// let n = Noise::PERLIN;
    /// let a = n.tiled2([0.25f32, 3.5], &f, Shape::Fbm, [8, 8]).unwrap();
    /// let b = n.tiled2([8.25f32, 3.5], &f, Shape::Fbm, [8, 8]).unwrap();
    /// assert_eq!(a.to_bits(), b.to_bits());
    /// assert!(n.tiled2([0.0f32, 0.0], &f, Shape::Fbm, [100, 8]).is_err()); // 800 > 256
    /// ```
    pub fn tiled2<T: Real>(&self, p: [T; 2], f: &Fractal, shape: Shape, period: [u32; 2]) -> Result<T, TileError> {
        self.tiled(p, f, shape, period, |axes| self.value2_at(axes))
    }

    /// [`Noise::tiled2`] in 3-D: a volume that tiles along every axis.
    pub fn tiled3<T: Real>(&self, p: [T; 3], f: &Fractal, shape: Shape, period: [u32; 3]) -> Result<T, TileError> {
        self.tiled(p, f, shape, period, |axes| self.value3_at(axes))
    }

    /// The tiling sum over `N` axes, each octave's noise the walk `value` on its periodic axes.
    #[inline(always)]
    fn tiled<T: Real, const N: usize>(
        &self,
        p: [T; N],
        f: &Fractal,
        shape: Shape,
        period: [u32; N],
        value: impl Fn([Axis<T>; N]) -> T,
    ) -> Result<T, TileError> {
        let (gain, offset) = (T::from_f64(f.gain), T::from_f64(f.offset));
        let (mut sum, mut amp) = (T::ZERO, T::ONE);
        f.octave_periods::<T, N>(period, |q, freq| {
            let axes: [Axis<T>; N] = core::array::from_fn(|a| Axis::of(p[a] * freq, q[a]));
            sum = T::add_mul(sum, amp, shape.apply(value(axes), offset));
            amp = amp * gain;
        })?;
        Ok(f.finish(sum))
    }
}

/// A noise function with its fractal settings and shape: one value to hand to code that
/// takes a noise function (with the `noise` feature, noise-rs's `NoiseFn`).
#[derive(Clone, Debug, PartialEq)]
pub struct FractalNoise {
    /// The noise each octave samples.
    pub noise: Noise,
    /// The octave settings.
    pub fractal: Fractal,
    /// The quantity each octave adds.
    pub shape: Shape,
}

impl FractalNoise {
    /// fBm of `noise` with `fractal`.
    pub fn fbm(noise: Noise, fractal: Fractal) -> Self {
        FractalNoise { noise, fractal, shape: Shape::Fbm }
    }

    /// Turbulence of `noise` with `fractal`.
    pub fn turbulence(noise: Noise, fractal: Fractal) -> Self {
        FractalNoise { noise, fractal, shape: Shape::Turbulence }
    }

    /// Ridged noise of `noise` with `fractal`.
    pub fn ridged(noise: Noise, fractal: Fractal) -> Self {
        FractalNoise { noise, fractal, shape: Shape::Ridged }
    }

    /// The sum at a 2-D point ([`Noise::fractal2`]).
    pub fn get2<T: Real>(&self, p: [T; 2]) -> T {
        self.noise.fractal2(p, &self.fractal, self.shape)
    }

    /// The sum at a 3-D point ([`Noise::fractal`]).
    pub fn get3<T: Real>(&self, p: [T; 3]) -> T {
        self.noise.fractal(p, &self.fractal, self.shape)
    }
}
