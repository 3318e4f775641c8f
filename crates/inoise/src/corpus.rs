//! Deterministic point sets for testing an implementation against the reference:
//! the awkward places of the function (cell faces, lattice points, tiny and near-one
//! fractions, negative and large coordinates, subnormals at every stage) and seeded random
//! points. They are f32
//! points, since the f32 profile is what devices compute; the f64 reference is
//! evaluated at the same points widened exactly.
//!
//! Each set is a stream ([`CorpusPoints`], [`CellPoints`]): one generator draws point after
//! point, so a checker of millions of points can take them a chunk at a time and hold only
//! the chunk. [`corpora`] and [`cell_corpus`] collect the same streams, so both give the
//! same points in the same order.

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

#[derive(Clone, Debug)]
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

/// The sets of [`corpora`], in the order they are drawn.
pub const CORPUS_NAMES: [&str; 8] =
    ["faces", "lattice", "tiny", "near_one", "negative", "large", "random", "subnormal"];

/// The points of [`corpora`] as a stream: set after set (in [`CORPUS_NAMES`] order), `n`
/// points each, with the name of their set.
#[derive(Clone, Debug)]
pub struct CorpusPoints {
    g: Gen,
    n: usize,
    /// Index into [`CORPUS_NAMES`] of the set being drawn.
    set: usize,
    /// Index of the next point in that set.
    i: usize,
}

impl CorpusPoints {
    /// The stream of `corpora(seed, n)`.
    pub fn new(seed: u64, n: usize) -> CorpusPoints {
        let set = if n == 0 { CORPUS_NAMES.len() } else { 0 };
        CorpusPoints { g: Gen(SplitMix64::new(seed ^ 0x1_2002)), n, set, i: 0 }
    }

    /// Points left in the stream.
    fn remaining(&self) -> usize {
        (CORPUS_NAMES.len() - self.set) * self.n - self.i
    }
}

impl Iterator for CorpusPoints {
    type Item = (&'static str, [f32; 3]);

    fn next(&mut self) -> Option<Self::Item> {
        let name = *CORPUS_NAMES.get(self.set)?;
        let (g, i) = (&mut self.g, self.i);
        let p = match self.set {
            0 => face_point(g, i),
            1 => [0; 3].map(|_: i32| g.int(-1000, 1000) as f32),
            2 => [0; 3].map(|_: i32| tiny_coordinate(g)),
            3 => [0; 3].map(|_: i32| {
                let k = g.int(-300, 300) as f32;
                let f = 1.0 - 2f32.powi(-g.int(12, 24));
                k + f
            }),
            4 => [0; 3].map(|_: i32| g.range(-1000.0, 0.0)),
            5 => [0; 3].map(|_: i32| {
                let mag = 10f32.powf(g.range(2.0, 6.0));
                mag * g.pick(&[1.0f32, -1.0]) + g.unit()
            }),
            6 => [0; 3].map(|_: i32| g.range(-256.0, 256.0)),
            _ => [0; 3].map(|_: i32| subnormal_coordinate(g)),
        };
        self.i += 1;
        if self.i == self.n {
            self.set += 1;
            self.i = 0;
        }
        Some((name, p))
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        (self.remaining(), Some(self.remaining()))
    }
}

impl ExactSizeIterator for CorpusPoints {}

/// The adversarial corpora plus `random` uniform points in `[-256, 256)^3`; `n` sets the
/// size of each set: [`CorpusPoints`] collected.
pub fn corpora(seed: u64, n: usize) -> Vec<Corpus> {
    let mut points = CorpusPoints::new(seed, n);
    CORPUS_NAMES
        .iter()
        .map(|&name| Corpus { name, points: points.by_ref().take(n).map(|(_, p)| p).collect() })
        .collect()
}

/// Point `i` of `faces`: on a cell face (an integer, or one ulp either side of it) along the
/// axis `(i / 3) % 3`, random on the others.
fn face_point(g: &mut Gen, i: usize) -> [f32; 3] {
    let k = g.int(-300, 300) as f32;
    let on = [k, k.next_up(), k.next_down()][i % 3];
    let mut p = [g.range(-300.0, 300.0), g.range(-300.0, 300.0), g.range(-300.0, 300.0)];
    p[(i / 3) % 3] = on;
    p
}

/// A coordinate of `tiny`: a fraction that makes the fade's intermediates tiny, a `2^-k`
/// offset (`k` in `8..150`) from a lattice point, down to subnormal inputs at the origin.
fn tiny_coordinate(g: &mut Gen) -> f32 {
    let base = g.pick(&[0.0f32, 0.0, 1.0, -1.0, 7.0, -255.0]);
    let f = pow2_neg(8 + g.0.next_below_inclusive(149 - 8) as i32);
    let s = g.pick(&[1.0f32, -1.0]);
    base + s * f
}

/// A coordinate of `subnormal`: points near the origin that make f32 subnormals appear at
/// every stage of the walk (`docs/SPEC.md` §13.1): subnormal inputs (so subnormal fractions,
/// corner offsets and gradient sums), tiny normal fractions `2^-40 … 2^-70` whose fade or
/// whose fade's intermediates underflow into the subnormal range (and so do the lerp
/// products `t * (b - a)` they weight), negative subnormals whose flushed floor is another
/// cell, and ordinary coordinates on the other axes so that the tiny weights meet ordinary
/// corner differences. Results are subnormal where all three coordinates are tiny.
fn subnormal_coordinate(g: &mut Gen) -> f32 {
    let sign = |g: &mut Gen| if g.0.next_u64() & 1 == 0 { 1.0f32 } else { -1.0 };
    match g.0.next_below_inclusive(9) {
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
    }
}

/// The points of [`cell_corpus`] as a stream.
#[derive(Clone, Debug)]
pub struct CellPoints {
    g: Gen,
    n: usize,
    i: usize,
}

impl CellPoints {
    /// The stream of `cell_corpus(seed, n)`.
    pub fn new(seed: u64, n: usize) -> CellPoints {
        CellPoints { g: Gen(SplitMix64::new(seed ^ 0x1_0e09)), n, i: 0 }
    }
}

impl Iterator for CellPoints {
    type Item = ([i32; 3], [f32; 3]);

    fn next(&mut self) -> Option<Self::Item> {
        if self.i == self.n {
            return None;
        }
        let g = &mut self.g;
        let edges = [0.0f32, 0.0f32.next_up(), 0.5, 1.0f32.next_down()];
        let cell = [0; 3].map(|_: i32| {
            let base = g.pick(&[1_000_000_000, -1_000_000_000, i32::MAX - 2, i32::MIN + 2]);
            base.wrapping_add(g.int(-2, 2))
        });
        let frac = [0; 3].map(|_: i32| if self.i.is_multiple_of(4) { g.pick(&edges) } else { g.unit() });
        self.i += 1;
        Some((cell, frac))
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        (self.n - self.i, Some(self.n - self.i))
    }
}

impl ExactSizeIterator for CellPoints {}

/// Cell + fraction points around `|cell| = 10^9`, fractions random and at the edges:
/// [`CellPoints`] collected.
pub fn cell_corpus(seed: u64, n: usize) -> CellCorpus {
    CellCorpus { name: "cell_1e9", points: CellPoints::new(seed, n).collect() }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// FNV-1a over the names, lengths and bits of the sets.
    fn digest(seed: u64, n: usize) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let mut eat = |w: u32| {
            h ^= w as u64;
            h = h.wrapping_mul(0x100_0000_01b3);
        };
        for c in corpora(seed, n) {
            c.name.bytes().for_each(|b| eat(b as u32));
            eat(c.points.len() as u32);
            c.points.iter().flatten().for_each(|v| eat(v.to_bits()));
        }
        for (c, f) in cell_corpus(seed, n).points {
            c.iter().for_each(|&v| eat(v as u32));
            f.iter().for_each(|v| eat(v.to_bits()));
        }
        h
    }

    /// The streams draw the points the sets held when they were built whole (digests taken
    /// from that former implementation before it was replaced by the streams): the
    /// observed figures of docs/SPEC.md are over these points, so a change here would make
    /// them stale.
    #[test]
    fn the_streams_give_the_points_the_whole_sets_gave() {
        assert_eq!(digest(1, 20_000), 0x2a69_4570_6350_b6d6);
        assert_eq!(digest(7, 10_000), 0xbf61_5d0f_cf60_badd);
        assert_eq!(digest(3, 1), 0xde47_e3d9_4e4c_8193);
        assert_eq!(digest(1, 0), 0x7129_9c51_ecf8_6882);
    }

    #[test]
    fn a_stream_counts_down_and_names_each_set_in_turn() {
        let mut s = CorpusPoints::new(5, 3);
        assert_eq!(s.len(), 24);
        let names: Vec<&str> = s.by_ref().take(7).map(|(name, _)| name).collect();
        assert_eq!(names, ["faces", "faces", "faces", "lattice", "lattice", "lattice", "tiny"]);
        assert_eq!(s.len(), 17);
        assert_eq!(s.count(), 17);
        assert_eq!(CorpusPoints::new(5, 0).count(), 0);
        assert_eq!(CellPoints::new(5, 4).len(), 4);
        // Lattice points are integers; faces have one integer coordinate (or one ulp off).
        for (name, p) in CorpusPoints::new(9, 30) {
            match name {
                "lattice" => assert!(p.iter().all(|v| v.fract() == 0.0), "{p:?}"),
                "faces" => assert!(
                    p.iter().any(|&v| [v, v.next_up(), v.next_down()].iter().any(|w| w.fract() == 0.0)),
                    "{p:?}"
                ),
                _ => {}
            }
        }
    }
}
