// inoise WGSL table source: Perlin's permutation P and the expanded gradients GP embedded in the
// shader (private copies of the constants of inoise_tables.wgsl). The library's default.

var<private> inoise_i_p_words: array<u32, 128> = INOISE_TABLE_P_WORDS;
var<private> inoise_i_expanded_words: array<u32, 128> = INOISE_TABLE_EXPANDED_WORDS;

// Word i of P (entries 4i..4i + 4), i in 0..128.
fn inoise_i_p_word(i: i32) -> u32 {
    return inoise_i_p_words[i];
}

// Word i of GP, i in 0..128.
fn inoise_i_expanded_word(i: i32) -> u32 {
    return inoise_i_expanded_words[i];
}
