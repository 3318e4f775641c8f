//! The tables the GLSL include and the WGSL library embed, taken from `crates/inoise` once:
//! Perlin's permutation and the expanded gradient table packed four bytes to a word exactly as
//! `inoise::Perm::gpu_words()` lays out the GPU buffer (docs/SPEC.md §11), the 16 gradient
//! slots as three 2-bit-field words, and the classic gradients as three tables (x, y, z) of f32 bit
//! patterns (exact, no decimal round trip to trust). `glsl_tables` and `wgsl` only spell them.

use inoise::Perm;
use inoise::tables::{CLASSIC_GRAD_F32, GRAD16};

/// A table's value: an array of words or one word.
pub enum Value {
    /// `u32[N]`.
    Words(Vec<u32>),
    /// One `u32`.
    Word(u32),
}

/// One table: the comment line above it (empty for none), its name and its value.
struct Table {
    comment: String,
    name: &'static str,
    value: Value,
}

/// Every table, in the order both files print them. `bitcast` is the language's name of the
/// bits-to-float conversion, for the classic table's comment.
fn tables(bitcast: &str) -> Vec<Table> {
    let words = Perm::PERLIN.gpu_words();
    let table = |comment: &str, name, value| Table { comment: comment.to_string(), name, value };
    let grad16 = |axis: usize| GRAD16.iter().enumerate().fold(0, |w, (h, g)| w | ((g[axis] + 1) as u32) << (2 * h));
    let classic = |axis: usize| Value::Words(CLASSIC_GRAD_F32.iter().map(|g| g[axis].to_bits()).collect());
    vec![
        table(
            "P[0..512]: entry n in bits 8*(n&3).. of word n>>2.",
            "INOISE_TABLE_P_WORDS",
            Value::Words(words[..128].to_vec()),
        ),
        table(
            "GP[0..512]: each byte (gx + 1) | (gy + 1) << 2 | (gz + 1) << 4, packed as P.",
            "INOISE_TABLE_EXPANDED_WORDS",
            Value::Words(words[128..].to_vec()),
        ),
        table("GRAD16[h].x + 1 (resp. .y, .z) in bits 2h..2h+2.", "INOISE_TABLE_GRAD16_X", Value::Word(grad16(0))),
        table("", "INOISE_TABLE_GRAD16_Y", Value::Word(grad16(1))),
        table("", "INOISE_TABLE_GRAD16_Z", Value::Word(grad16(2))),
        table(
            &format!("Classic gradients G[0..256].x (resp. .y, .z) as f32 bit patterns ({bitcast})."),
            "INOISE_TABLE_CLASSIC_X",
            classic(0),
        ),
        table("", "INOISE_TABLE_CLASSIC_Y", classic(1)),
        table("", "INOISE_TABLE_CLASSIC_Z", classic(2)),
    ]
}

/// A word as a GLSL and WGSL `u32` literal.
pub fn hex(w: u32) -> String {
    format!("0x{w:08x}u")
}

/// Every table as `comment` lines and `spell(name, value)` lines.
pub fn print(bitcast: &str, spell: impl Fn(&str, &Value) -> String) -> String {
    let mut s = String::new();
    for t in tables(bitcast) {
        if !t.comment.is_empty() {
            s.push_str(&format!("// {}\n", t.comment));
        }
        s.push_str(&spell(t.name, &t.value));
    }
    s
}
