//! The pixel definition of a baked texture. A stand-in with the interface of
//! `kinds::tiled::TileSpec` (the device runner's, shared with it) until that lands.

use inoise::{Fractal, Noise, Shape};

/// A tileable texture: a tiling fractal sampled at pixel points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TileSpec {
    /// The octaves (frequency 1: the period sets the frequency).
    pub fractal: Fractal,
    /// What each octave adds.
    pub shape: Shape,
    /// Cells of the first octave across the texture, per axis (1 on z for a 2-D texture).
    pub period: [u32; 3],
    /// Pixels per axis (1 on z for a 2-D texture).
    pub size: [u32; 3],
    /// 2 or 3.
    pub dims: usize,
}

impl TileSpec {
    /// The step between pixels in cells of the first octave: `period / size`, rounded once
    /// from the f64 quotient to f32.
    pub fn scale(&self) -> [f32; 3] {
        [0, 1, 2].map(|a| (self.period[a] as f64 / self.size[a] as f64) as f32)
    }

    /// The pixel coordinates of pixel `i` (row-major: x fastest, then y, then z).
    pub fn pixel(&self, i: u64) -> [u32; 3] {
        let [w, h, _] = self.size.map(u64::from);
        [(i % w) as u32, ((i / w) % h) as u32, (i / (w * h)) as u32]
    }

    /// The f32 reference of pixel `i`: [`Noise::tiled2`] (or [`Noise::tiled3`]) at
    /// `(px as f32) * scale` per axis. The tiling must have been checked
    /// ([`Fractal::check_tiling`]): that is what makes the texture exist.
    pub fn reference(&self, noise: &Noise, i: u64) -> f32 {
        let s = self.scale();
        let p = self.pixel(i);
        let x = [0, 1, 2].map(|a| p[a] as f32 * s[a]);
        let v = match self.dims {
            2 => noise.tiled2([x[0], x[1]], &self.fractal, self.shape, [self.period[0], self.period[1]]),
            _ => noise.tiled3(x, &self.fractal, self.shape, self.period),
        };
        v.expect("the tiling is checked before any pixel is computed")
    }

    /// The number of pixels (voxels).
    pub fn pixels(&self) -> u64 {
        self.size.iter().map(|&n| n as u64).product()
    }
}
