//! SplitMix64 (Steele, Lea and Flood, "Fast splittable pseudorandom number
//! generators", OOPSLA 2014): the one generator the specification names, used for
//! seeded permutations and for the classic gradient table.

/// The SplitMix64 generator, as specified in `docs/SPEC.md` §5.
#[derive(Clone, Debug)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator whose first output is derived from `seed + 0x9e3779b97f4a7c15`.
    pub const fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// The next 64-bit output.
    pub const fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// A uniform `f64` in `[0, 1)`: the top 53 bits times `2^-53`.
    pub const fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
    }

    /// A uniform integer in `0..=bound` (`bound < 2^32`) by the multiply-shift map
    /// `((next >> 32) * (bound + 1)) >> 32`.
    pub const fn next_below_inclusive(&mut self, bound: u32) -> u32 {
        (((self.next_u64() >> 32) * (bound as u64 + 1)) >> 32) as u32
    }
}
