// inoise WGSL table source: P and GP from a storage buffer of 256 words at @group(0)
// @binding(2), laid out as inoise::Perm::gpu_words() writes it (docs/SPEC.md §11): the P words,
// then the GP words. A seeded permutation is a buffer upload, not a new shader.

@group(0) @binding(2) var<storage, read> inoise_tables_words: array<u32, 256>;

// Word i of P (entries 4i..4i + 4), i in 0..128.
fn inoise_i_p_word(i: i32) -> u32 {
    return inoise_tables_words[i];
}

// Word i of GP, i in 0..128.
fn inoise_i_expanded_word(i: i32) -> u32 {
    return inoise_tables_words[128 + i];
}
