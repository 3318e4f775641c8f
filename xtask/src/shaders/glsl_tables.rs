//! The generated tables region of `glsl/inoise.glsl`: Perlin's permutation and the expanded
//! gradient table packed four bytes to a word exactly as `inoise::Perm::gpu_words()` lays out
//! the GPU buffer (docs/SPEC.md §11), the 16 gradient slots as three 2-bit-field words, and the
//! classic gradients as f32 bit patterns (exact, no decimal round trip to trust).
//!
//! The region sits between [`BEGIN`] and [`END`] in the hand-written include, the way
//! rust-analyzer's sourcegen keeps generated code inside a hand-written file: one file to
//! include, with no `#include` of its own, and `cargo xtask shaders --check` still holds the
//! tables to the Rust ones. Every table is a macro holding an array constructor on one line, so
//! the region defines no global name and reads in any GLSL version (line continuation only
//! exists from GLSL 4.20).

use anyhow::{Result, bail};
use inoise::Perm;
use inoise::tables::{CLASSIC_GRAD_F32, GRAD16};

/// The relative path of the file that holds the region.
pub const PATH: &str = "glsl/inoise.glsl";

/// The line that opens the region.
pub const BEGIN: &str = "// BEGIN generated tables (cargo xtask shaders)\n";
/// The line that closes the region.
pub const END: &str = "// END generated tables\n";

/// The region's text, [`BEGIN`] and [`END`] included.
pub fn region() -> String {
    let words = Perm::PERLIN.gpu_words();
    let mut s = String::from(BEGIN);
    s.push_str("// From crates/inoise: inoise::Perm::PERLIN.gpu_words(), inoise::tables::GRAD16 and\n");
    s.push_str("// inoise::tables::CLASSIC_GRAD_F32 (layout: docs/SPEC.md §11). Do not edit this region:\n");
    s.push_str("// `cargo xtask shaders` rewrites it and `cargo xtask shaders --check` compares it.\n");
    s.push_str("// P[0..512]: entry n in bits 8*(n&3).. of word n>>2.\n");
    s.push_str(&array_macro("INOISE_TABLE_P_WORDS", &words[..128]));
    s.push_str("// GP[0..512]: each byte (gx + 1) | (gy + 1) << 2 | (gz + 1) << 4, packed as P.\n");
    s.push_str(&array_macro("INOISE_TABLE_EXPANDED_WORDS", &words[128..]));
    s.push_str("// GRAD16[h].x + 1 (resp. .y, .z) in bits 2h..2h+2.\n");
    for (axis, name) in ["X", "Y", "Z"].iter().enumerate() {
        s.push_str(&format!("#define INOISE_TABLE_GRAD16_{name} {}\n", hex(grad16_word(axis))));
    }
    s.push_str("// Classic gradients G[0..256] as (x, y, z) f32 bit patterns (uintBitsToFloat).\n");
    let bits: Vec<u32> = CLASSIC_GRAD_F32.iter().flatten().map(|v| v.to_bits()).collect();
    s.push_str(&array_macro("INOISE_TABLE_CLASSIC_BITS", &bits));
    s.push_str(END);
    s
}

/// `include` (the text of `glsl/inoise.glsl`) with its region replaced by a fresh
/// [`region`]; the text outside the region is kept byte for byte. Fails unless the file has
/// exactly one [`BEGIN`] line followed by one [`END`] line.
pub fn splice(include: &str) -> Result<String> {
    let (Some(begin), Some(end)) = (find_line(include, BEGIN), find_line(include, END)) else {
        bail!("{PATH}: no generated tables region (lines {:?} ... {:?})", BEGIN.trim(), END.trim());
    };
    if begin > end
        || find_line(&include[begin + BEGIN.len()..], BEGIN).is_some()
        || find_line(&include[end + END.len()..], END).is_some()
    {
        bail!(
            "{PATH}: the generated tables region must be one {:?} line, then one {:?} line",
            BEGIN.trim(),
            END.trim()
        );
    }
    Ok(format!("{}{}{}", &include[..begin], region(), &include[end + END.len()..]))
}

/// The byte offset of the first line of `text` that is exactly `line` (which ends in `\n`).
fn find_line(text: &str, line: &str) -> Option<usize> {
    let mut at = 0;
    for l in text.split_inclusive('\n') {
        if l == line {
            return Some(at);
        }
        at += l.len();
    }
    None
}

/// The GRAD16 components of one axis as 16 two-bit fields `g + 1`.
pub fn grad16_word(axis: usize) -> u32 {
    GRAD16.iter().enumerate().map(|(h, g)| ((g[axis] + 1) as u32) << (2 * h)).fold(0, |a, b| a | b)
}

fn hex(w: u32) -> String {
    format!("0x{w:08x}u")
}

fn array_macro(name: &str, words: &[u32]) -> String {
    let body: Vec<String> = words.iter().map(|&w| hex(w)).collect();
    format!("#define {name} uint[{}]({})\n", words.len(), body.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splice_replaces_the_region_and_keeps_the_rest() {
        let text = format!("a\n{BEGIN}old\n{END}b\n");
        assert_eq!(splice(&text).unwrap(), format!("a\n{}b\n", region()));
    }

    #[test]
    fn splice_refuses_a_missing_or_doubled_region() {
        for text in [
            "no region\n".to_string(),
            format!("{END}{BEGIN}"),
            format!("{BEGIN}{END}{BEGIN}{END}"),
            format!("{BEGIN}{BEGIN}{END}"),
            format!("{BEGIN}x\n"),
        ] {
            let e = splice(&text).unwrap_err().to_string();
            assert!(e.contains("generated tables region"), "{text:?}: {e}");
        }
    }
}
