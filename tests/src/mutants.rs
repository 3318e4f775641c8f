//! Deterministic mutants of SPIR-V modules: what a corrupted download, a bad build step or
//! a hand-edited file could hand to `inoise check --module`. The set depends only on the
//! module's bytes and the index, so every run tries the same mutants.

use inoise::prng::SplitMix64;

/// What a mutant did to the original bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Mutation {
    /// One bit of one byte flipped.
    BitFlip,
    /// One byte replaced with a random value.
    ByteSet,
    /// The module cut at a random length (not always a word boundary).
    Truncate,
    /// A word replaced with a small number (an id, a count, an opcode).
    SmallWord,
    /// A word replaced with a random 32-bit value.
    RandomWord,
    /// A run of whole words removed from the instruction stream.
    DropWords,
    /// A run of whole words duplicated in place.
    DuplicateWords,
    /// A header word (magic, version, generator, bound, schema) changed.
    Header,
    /// Every word byte-swapped (a big-endian module).
    Endianness,
}

/// The mutation kinds, in the order [`mutant`] cycles through them.
pub const MUTATIONS: [Mutation; 9] = [
    Mutation::BitFlip,
    Mutation::ByteSet,
    Mutation::Truncate,
    Mutation::SmallWord,
    Mutation::RandomWord,
    Mutation::DropWords,
    Mutation::DuplicateWords,
    Mutation::Header,
    Mutation::Endianness,
];

/// Mutant number `index` of `module` (SPIR-V bytes, a whole number of words, at least the
/// five header words): the mutation kind cycles with `index`, its position and values come
/// from SplitMix64 seeded with `index`. Positions past the header are chosen in the
/// instruction stream, where the interesting damage is.
pub fn mutant(module: &[u8], index: u64) -> (Mutation, Vec<u8>) {
    assert!(module.len() >= 20 && module.len().is_multiple_of(4), "not a SPIR-V module");
    let mut rng = SplitMix64::new(index.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ 0x5eed);
    let kind = MUTATIONS[(index % MUTATIONS.len() as u64) as usize];
    let mut b = module.to_vec();
    let words = b.len() / 4;
    let below = |rng: &mut SplitMix64, n: usize| (rng.next_u64() % n as u64) as usize;
    let body_word = |rng: &mut SplitMix64| 5 + below(rng, words - 5);
    let set_word = |b: &mut Vec<u8>, w: usize, v: u32| b[4 * w..4 * w + 4].copy_from_slice(&v.to_le_bytes());
    match kind {
        Mutation::BitFlip => {
            let i = 20 + below(&mut rng, b.len() - 20);
            b[i] ^= 1 << below(&mut rng, 8);
        }
        Mutation::ByteSet => {
            let i = 20 + below(&mut rng, b.len() - 20);
            b[i] = b[i].wrapping_add(1 + below(&mut rng, 255) as u8);
        }
        Mutation::Truncate => b.truncate(below(&mut rng, b.len())),
        Mutation::SmallWord => {
            let w = body_word(&mut rng);
            set_word(&mut b, w, below(&mut rng, 64) as u32);
        }
        Mutation::RandomWord => {
            let w = body_word(&mut rng);
            set_word(&mut b, w, rng.next_u64() as u32);
        }
        Mutation::DropWords => {
            let w = body_word(&mut rng);
            let n = (1 + below(&mut rng, 8)).min(words - w);
            b.drain(4 * w..4 * (w + n));
        }
        Mutation::DuplicateWords => {
            let w = body_word(&mut rng);
            let n = (1 + below(&mut rng, 8)).min(words - w);
            let run = b[4 * w..4 * (w + n)].to_vec();
            b.splice(4 * w..4 * w, run);
        }
        Mutation::Header => {
            let w = below(&mut rng, 5);
            let v = match below(&mut rng, 3) {
                0 => 0,
                1 => u32::MAX,
                _ => rng.next_u64() as u32,
            };
            set_word(&mut b, w, v);
        }
        Mutation::Endianness => {
            for w in b.chunks_exact_mut(4) {
                w.reverse();
            }
        }
    }
    (kind, b)
}
