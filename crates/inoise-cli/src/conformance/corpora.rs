//! The points every module is checked on: Perlin's published and hand-picked golden
//! points, then the adversarial corpora of `inoise::corpus` (generated from a seed, so a
//! run is reproduced by its seed and size), and the cell corpus.

use inoise::corpus::{CORPUS_NAMES, CellPoints, CorpusPoints};
use inoise_shaders::Point;

/// Points in each generated corpus of the run under GPU-assisted validation (docs/CONFORMANCE.md,
/// "Bounds"): 6 golden + 8 x 64 points, 64 + 518 cell points. It is 30 to almost 10000 times
/// slower than a plain run on lavapipe (device time per module), so it runs on this sample, before the full run.
pub const GPU_ASSISTED_POINTS: usize = 64;

/// The point sets every module is checked on, as streams: a check takes them a chunk at a
/// time ([`kinds::point::CHUNK`]), so its memory does not grow with the number of points.
#[derive(Clone, Copy, Debug)]
pub struct Corpora {
    seed: u64,
    n: usize,
}

/// `--points` when it is not given.
pub const DEFAULT_POINTS: u64 = 20_000;
/// `--seed` when it is not given.
pub const DEFAULT_SEED: u64 = 1;

/// Published and hand-picked points, always first.
#[allow(clippy::approx_constant, reason = "3.14 is Perlin's published test input, not pi")]
const GOLDEN: [[f32; 3]; 6] = [
    [3.14, 42.0, 7.0],
    [0.5, 0.5, 0.5],
    [-0.5, -0.5, -0.5],
    [255.5, 256.5, -256.5],
    [1e-3, 0.999, 12.25],
    [0.0, 0.0, 0.0],
];

impl Corpora {
    /// The golden points, the adversarial corpora of `n` points each and the cell corpus.
    pub fn new(seed: u64, n: usize) -> Corpora {
        Corpora { seed, n }
    }

    /// How many of a point's components the corpora fill: they are 3-D, and every point
    /// function is checked on them (a 2-D kernel reads x and y of the very points a 3-D one is
    /// checked on, and must ignore z).
    pub const COORDINATES: usize = 3;

    /// The points the point functions are checked on, with the name of their corpus: the
    /// golden points, then the corpora; x, y, z, and 0.
    pub fn points(&self) -> impl Iterator<Item = (Point, &'static str)> + use<> {
        let generated = CorpusPoints::new(self.seed, self.n).map(|(name, p)| (p, name));
        GOLDEN.map(|p| (p, "golden")).into_iter().chain(generated).map(|([x, y, z], name)| ([x, y, z, 0.0], name))
    }

    /// How many points [`points`](Corpora::points) gives.
    pub fn points_len(&self) -> u64 {
        (GOLDEN.len() + CORPUS_NAMES.len() * self.n) as u64
    }

    /// The cell + fraction points: the cell corpus (|cell| up to 2^31), then every 3-D
    /// point split.
    pub fn cells(&self) -> impl Iterator<Item = ([i32; 3], [f32; 3])> + use<> {
        CellPoints::new(self.seed, self.n).chain(self.points().map(|(p, _)| split_cell(p)))
    }

    /// How many cell + fraction points there are.
    pub fn cells_len(&self) -> u64 {
        self.n as u64 + self.points_len()
    }
}

/// A point's x, y, z as the cell + fraction input of the cell kernels (`floor` and the exact
/// remainder, so `cell + frac` is the same point).
pub fn split_cell(p: Point) -> ([i32; 3], [f32; 3]) {
    let c = [p[0], p[1], p[2]].map(f32::floor);
    ([c[0] as i32, c[1] as i32, c[2] as i32], [p[0] - c[0], p[1] - c[1], p[2] - c[2]])
}
