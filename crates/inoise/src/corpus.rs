//! Deterministic point sets for testing an implementation against the reference:
//! the awkward places of the function (cell faces, lattice points, tiny and near-one
//! fractions, negative and large coordinates, subnormals at every stage) and seeded random
//! points. They are f32
//! points, since the f32 profile is what devices compute; the f64 reference is
//! evaluated at the same points widened exactly.

use crate::prng::SplitMix64;
use std::vec::Vec;

/// A named set of points.
#[derive(Clone, Debug)]
pub struct Corpus {
    /// Short name (`faces`, `lattice`, ...).
    pub name: &'static str,
    /// The points.
    pub points: Vec<[f32; 3]>,
}

/// A named set of cell + fraction points.
#[derive(Clone, Debug)]
pub struct CellCorpus {
    /// Short name.
    pub name: &'static str,
    /// `(cell, frac)` pairs, `frac` in `[0, 1)`.
    pub points: Vec<([i32; 3], [f32; 3])>,
}

struct Gen(SplitMix64);

impl Gen {
    fn unit(&mut self) -> f32 {
        (self.0.next_u64() >> 40) as f32 * (1.0 / 16_777_216.0) // [0, 1), 24 bits
    }
    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.unit()
    }
    fn int(&mut self, lo: i32, hi: i32) -> i32 {
        lo + (self.0.next_below_inclusive((hi - lo) as u32)) as i32
    }
    fn pick<T: Copy>(&mut self, xs: &[T]) -> T {
        xs[self.0.next_below_inclusive(xs.len() as u32 - 1) as usize]
    }
}

/// The adversarial corpora plus `random` uniform points in `[-256, 256)^3`; `n` sets the
/// size of each generated set (the fixed sets are small).
pub fn corpora(seed: u64, n: usize) -> Vec<Corpus> {
    let mut g = Gen(SplitMix64::new(seed ^ 0x1_2002));
    let mut sets = Vec::new();

    let mut faces = Vec::with_capacity(n);
    for i in 0..n {
        let k = g.int(-300, 300) as f32;
        let on = [k, k.next_up(), k.next_down()][i % 3];
        let mut p = [g.range(-300.0, 300.0), g.range(-300.0, 300.0), g.range(-300.0, 300.0)];
        p[(i / 3) % 3] = on;
        faces.push(p);
    }
    sets.push(Corpus { name: "faces", points: faces });

    let lattice = (0..n).map(|_| [0; 3].map(|_: i32| g.int(-1000, 1000) as f32)).collect();
    sets.push(Corpus { name: "lattice", points: lattice });

    // Fractions that make the fade's intermediates tiny: 2^-k offsets from a lattice
    // point, down to subnormal inputs at the origin.
    let tiny_fracs: Vec<f32> = (8..150).map(pow2_neg).collect();
    let tiny = (0..n)
        .map(|_| {
            [0; 3].map(|_: i32| {
                let base = g.pick(&[0.0f32, 0.0, 1.0, -1.0, 7.0, -255.0]);
                let f = g.pick(&tiny_fracs);
                let s = g.pick(&[1.0f32, -1.0]);
                base + s * f
            })
        })
        .collect();
    sets.push(Corpus { name: "tiny", points: tiny });

    let near_one = (0..n)
        .map(|_| {
            [0; 3].map(|_: i32| {
                let k = g.int(-300, 300) as f32;
                let f = 1.0 - 2f32.powi(-g.int(12, 24));
                k + f
            })
        })
        .collect();
    sets.push(Corpus { name: "near_one", points: near_one });

    let negative = (0..n).map(|_| [0; 3].map(|_: i32| g.range(-1000.0, 0.0))).collect();
    sets.push(Corpus { name: "negative", points: negative });

    let large = (0..n)
        .map(|_| {
            [0; 3].map(|_: i32| {
                let mag = 10f32.powf(g.range(2.0, 6.0));
                mag * g.pick(&[1.0f32, -1.0]) + g.unit()
            })
        })
        .collect();
    sets.push(Corpus { name: "large", points: large });

    let random = (0..n).map(|_| [0; 3].map(|_: i32| g.range(-256.0, 256.0))).collect();
    sets.push(Corpus { name: "random", points: random });

    sets.push(Corpus { name: "subnormal", points: subnormal_points(&mut g, n) });
    sets
}

/// Points near the origin that make f32 subnormals appear at every stage of the walk
/// (`docs/SPEC.md` §13.1): subnormal inputs (so subnormal fractions, corner offsets and
/// gradient sums), tiny normal fractions `2^-40 … 2^-70` whose fade or whose fade's
/// intermediates underflow into the subnormal range (and so do the lerp products
/// `t * (b - a)` they weight), negative subnormals whose flushed floor is another cell, and
/// ordinary coordinates on the other axes so that the tiny weights meet ordinary corner
/// differences. Results are subnormal where all three coordinates are tiny.
fn subnormal_points(g: &mut Gen, n: usize) -> Vec<[f32; 3]> {
    let sign = |g: &mut Gen| if g.0.next_u64() & 1 == 0 { 1.0f32 } else { -1.0 };
    (0..n)
        .map(|_| {
            [0; 3].map(|_: i32| match g.0.next_below_inclusive(9) {
                // A subnormal: 1 … 2^23 - 1 ulps of 2^-149, either sign, often the smallest.
                0..=2 => {
                    let bits = match g.0.next_below_inclusive(3) {
                        0 => 1 + g.0.next_below_inclusive(15),
                        _ => 1 + (g.0.next_u64() >> 41) as u32,
                    };
                    sign(g) * f32::from_bits(bits)
                }
                // A tiny normal fraction `m * 2^-k`, m in [1, 2): its fade, or `t*t*t`, is
                // subnormal for k from about 43 to 50 (and `t*t` from 64).
                3..=5 => {
                    let k = g.int(40, 70);
                    pow2_neg(k) * (1.0 + g.unit())
                }
                // Zero of either sign: the corner offsets are exactly the other axes'.
                6 => sign(g) * 0.0,
                // An ordinary coordinate near the origin.
                _ => g.range(-2.0, 2.0),
            })
        })
        .collect()
}

/// Cell + fraction points around `|cell| = 10^9`, fractions random and at the edges.
pub fn cell_corpus(seed: u64, n: usize) -> CellCorpus {
    let mut g = Gen(SplitMix64::new(seed ^ 0x1_0e09));
    let edges = [0.0f32, 0.0f32.next_up(), 0.5, 1.0f32.next_down()];
    let points = (0..n)
        .map(|i| {
            let cell = [0; 3].map(|_: i32| {
                let base = g.pick(&[1_000_000_000, -1_000_000_000, i32::MAX - 2, i32::MIN + 2]);
                base.wrapping_add(g.int(-2, 2))
            });
            let frac = [0; 3].map(|_: i32| if i % 4 == 0 { g.pick(&edges) } else { g.unit() });
            (cell, frac)
        })
        .collect();
    CellCorpus { name: "cell_1e9", points }
}

/// `2^-k` for `k` in `1..=149`, subnormal from `k = 127` on.
fn pow2_neg(k: i32) -> f32 {
    if k <= 126 { f32::from_bits(((127 - k) as u32) << 23) } else { f32::from_bits(1 << (149 - k)) }
}

/// A point on a cell face and its mirror across the face.
#[derive(Clone, Copy, Debug)]
pub struct FacePair {
    /// The axis the face is normal to.
    pub axis: usize,
    /// On the face (`p[axis]` an integer: the cell to the right).
    pub on: [f64; 3],
    /// The same point one ulp below the face (the cell to the left).
    pub below: [f64; 3],
}

/// `n` points on cell faces (the axis cycling x, y, z) in `[-extent, extent)^3`, each with
/// its twin one ulp below the face: comparing a derivative at the two measures its jump.
pub fn face_pairs(seed: u64, n: usize, extent: f64) -> Vec<FacePair> {
    let mut r = SplitMix64::new(seed);
    (0..n)
        .map(|i| {
            let axis = i % 3;
            let mut on = [0; 3].map(|_: i32| (r.next_f64() * 2.0 - 1.0) * extent);
            on[axis] = on[axis].floor();
            let mut below = on;
            below[axis] = on[axis].next_down();
            FacePair { axis, on, below }
        })
        .collect()
}
