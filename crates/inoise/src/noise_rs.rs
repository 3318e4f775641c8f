//! The `noise` feature: [`noise::NoiseFn`] (noise-rs 0.9) for [`Noise`] and for fractal
//! sums, so noise-rs combinators (`ScalePoint`, `Add`, `Turbulence`, ...) and builders
//! (`PlaneMapBuilder`, ...) take them. Each `get` is the direct call in f64, the reference:
//! `get([x, y])` is [`Noise::noise2`], `get([x, y, z])` is [`Noise::noise`].
//!
//! ```
//! use noise::NoiseFn;
//! assert_eq!(inoise::Noise::PERLIN.get([3.14, 42.0, 7.0]), 0.13691995878400012);
//! let f = inoise::FractalNoise::fbm(inoise::Noise::seeded(3), inoise::Fractal::default());
//! assert_eq!(f.get([0.3, 0.7]), inoise::Noise::seeded(3).fbm2([0.3, 0.7], &inoise::Fractal::default()));
//! ```

use crate::noise::Noise;

impl ::noise::NoiseFn<f64, 2> for Noise {
    fn get(&self, p: [f64; 2]) -> f64 {
        self.noise2(p)
    }
}

impl ::noise::NoiseFn<f64, 3> for Noise {
    fn get(&self, p: [f64; 3]) -> f64 {
        self.noise(p)
    }
}

impl ::noise::NoiseFn<f64, 2> for crate::FractalNoise {
    fn get(&self, p: [f64; 2]) -> f64 {
        self.get2(p)
    }
}

impl ::noise::NoiseFn<f64, 3> for crate::FractalNoise {
    fn get(&self, p: [f64; 3]) -> f64 {
        self.get3(p)
    }
}
