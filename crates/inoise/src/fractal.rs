//! Sums of octaves of Improved Noise: fBm, turbulence (Perlin 1985) and ridged noise.
//!
//! Each octave `i` samples `noise(p * freq_i)` with `freq_0 = 1`, `freq_{i+1} =
//! freq_i * lacunarity` and weights it by `amp_0 = 1`, `amp_{i+1} = amp_i * gain`, all
//! in the working precision, so the f32 sums are what the GPU kernels compute.

use crate::noise::Noise;
use crate::real::Real;

/// Octave settings of a fractal sum.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fractal {
    /// Number of octaves (0 gives 0).
    pub octaves: u32,
    /// Frequency ratio between octaves.
    pub lacunarity: f64,
    /// Amplitude ratio between octaves.
    pub gain: f64,
    /// Ridge height for [`Noise::ridged`]: each octave adds `(offset - |n|)^2`.
    pub offset: f64,
}

impl Default for Fractal {
    /// 4 octaves, lacunarity 2, gain 0.5, offset 1.
    fn default() -> Self {
        Fractal { octaves: 4, lacunarity: 2.0, gain: 0.5, offset: 1.0 }
    }
}

impl Noise {
    fn octaves<T: Real>(&self, p: [T; 3], f: &Fractal, shape: impl Fn(T) -> T) -> T {
        let (lacunarity, gain) = (T::from_f64(f.lacunarity), T::from_f64(f.gain));
        let (mut sum, mut amp, mut freq) = (T::ZERO, T::ONE, T::ONE);
        for _ in 0..f.octaves {
            let n = self.noise([p[0] * freq, p[1] * freq, p[2] * freq]);
            sum = T::add_mul(sum, amp, shape(n));
            freq = freq * lacunarity;
            amp = amp * gain;
        }
        sum
    }

    /// Fractional Brownian motion: `sum amp_i * noise(p * freq_i)`.
    pub fn fbm<T: Real>(&self, p: [T; 3], f: &Fractal) -> T {
        self.octaves(p, f, |n| n)
    }

    /// Turbulence (Perlin 1985): `sum amp_i * |noise(p * freq_i)|`.
    pub fn turbulence<T: Real>(&self, p: [T; 3], f: &Fractal) -> T {
        self.octaves(p, f, |n| n.abs())
    }

    /// Ridged noise: `sum amp_i * (offset - |noise(p * freq_i)|)^2`.
    pub fn ridged<T: Real>(&self, p: [T; 3], f: &Fractal) -> T {
        let offset = T::from_f64(f.offset);
        self.octaves(p, f, |n| {
            let r = offset - n.abs();
            r * r
        })
    }
}
