//! Permutation tables: Perlin's standard one and seeded ones.
//!
//! A seed selects a permutation by a Fisher–Yates shuffle of the identity driven by
//! SplitMix64, both fully specified in `docs/SPEC.md` §5, so any implementation can
//! reproduce the table from the seed alone.

use crate::prng::SplitMix64;
use crate::tables::{self, PERM};

/// A 256-entry permutation, stored doubled (512 entries) with its expanded gradient table.
#[derive(Clone, PartialEq, Eq)]
pub struct Perm {
    p: [u8; 512],
    gp: [[i8; 3]; 512],
}

/// Number of `u32` words in [`Perm::gpu_words`] (1024 bytes).
pub const GPU_WORDS: usize = 256;

/// A table given to [`Perm::from_table`] is not a permutation of `0..=255`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NotAPermutation {
    /// A value that occurs more than once.
    pub repeated: u8,
}

impl core::fmt::Display for NotAPermutation {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "not a permutation of 0..=255: {} occurs more than once", self.repeated)
    }
}

impl Perm {
    /// Perlin's standard permutation.
    pub const PERLIN: Perm = Perm::from_table_unchecked(&PERM);

    const fn from_table_unchecked(t: &[u8; 256]) -> Perm {
        let mut p = [0u8; 512];
        let mut i = 0;
        while i < 512 {
            p[i] = t[i & 255];
            i += 1;
        }
        Perm { gp: tables::expand(&p), p }
    }

    /// A permutation from its 256 entries; every value `0..=255` must occur once.
    pub fn from_table(t: &[u8; 256]) -> Result<Perm, NotAPermutation> {
        let mut seen = [false; 256];
        for &v in t {
            if seen[v as usize] {
                return Err(NotAPermutation { repeated: v });
            }
            seen[v as usize] = true;
        }
        Ok(Perm::from_table_unchecked(t))
    }

    /// The permutation selected by `seed`: seed 0 is Perlin's table, any other seed is a
    /// SplitMix64-driven Fisher–Yates shuffle of the identity (`docs/SPEC.md` §5).
    pub fn seeded(seed: u64) -> Perm {
        if seed == 0 {
            return Perm::PERLIN;
        }
        Perm::from_table_unchecked(&shuffle(seed))
    }

    /// The 512 entries (`p[i] == p[i + 256]`).
    pub fn table(&self) -> &[u8; 512] {
        &self.p
    }

    /// The first 256 entries.
    pub fn table256(&self) -> [u8; 256] {
        let mut out = [0u8; 256];
        out.copy_from_slice(&self.p[..256]);
        out
    }

    /// The expanded gradient table `GP[n] = GRAD16[p[n] & 15]`.
    pub fn expanded(&self) -> &[[i8; 3]; 512] {
        &self.gp
    }

    /// The table buffer the shaders read (`docs/SPEC.md` §11): 256 little-endian `u32`
    /// words, words `0..128` holding the 512 permutation entries (entry `n` in byte `n & 3`
    /// of word `n >> 2`), words `128..256` the 512 expanded-gradient entries, each byte
    /// `(gx + 1) | (gy + 1) << 2 | (gz + 1) << 4`.
    pub fn gpu_words(&self) -> [u32; GPU_WORDS] {
        let mut w = [0u32; GPU_WORDS];
        for n in 0..512 {
            let g = self.gp[n];
            let code = ((g[0] + 1) | (g[1] + 1) << 2 | (g[2] + 1) << 4) as u32;
            w[n >> 2] |= (self.p[n] as u32) << (8 * (n & 3));
            w[128 + (n >> 2)] |= code << (8 * (n & 3));
        }
        w
    }

    #[inline(always)]
    pub(crate) fn at(&self, i: usize) -> usize {
        self.p[i] as usize
    }
}

impl core::fmt::Debug for Perm {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Perm").field("p", &&self.p[..256]).finish()
    }
}

/// The seeded shuffle: start from the identity; for `i` from 255 down to 1, draw
/// `j = next_below_inclusive(i)` and swap entries `i` and `j`.
fn shuffle(seed: u64) -> [u8; 256] {
    let mut rng = SplitMix64::new(seed);
    let mut t = [0u8; 256];
    for (i, v) in t.iter_mut().enumerate() {
        *v = i as u8;
    }
    for i in (1..256usize).rev() {
        let j = rng.next_below_inclusive(i as u32) as usize;
        t.swap(i, j);
    }
    t
}

impl core::error::Error for NotAPermutation {}
