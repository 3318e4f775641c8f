//! The generated tables region of `glsl/inoise.glsl`: the tables of `tables.rs` as GLSL
//! macros.
//!
//! The region sits between [`BEGIN`] and [`END`] in the hand-written include, the way
//! rust-analyzer's sourcegen keeps generated code inside a hand-written file: one file to
//! include, with no `#include` of its own, and `cargo xtask shaders --check` still holds the
//! tables to the Rust ones. Every table is a macro holding an array constructor on one line, so
//! the region defines no global name and reads in any GLSL version (line continuation only
//! exists from GLSL 4.20).

use super::tables::{self, Value, hex};
use anyhow::{Result, bail};

/// The relative path of the file that holds the region.
pub const PATH: &str = "glsl/inoise.glsl";

/// The line that opens the region.
pub const BEGIN: &str = "// BEGIN generated tables (cargo xtask shaders)\n";
/// The line that closes the region.
pub const END: &str = "// END generated tables\n";

/// The region's text, [`BEGIN`] and [`END`] included.
pub fn region() -> String {
    let mut s = String::from(BEGIN);
    s.push_str("// From crates/inoise: inoise::Perm::PERLIN.gpu_words(), inoise::tables::GRAD16 and\n");
    s.push_str("// inoise::tables::CLASSIC_GRAD_F32 (layout: docs/SPEC.md §11). Do not edit this region:\n");
    s.push_str("// `cargo xtask shaders` rewrites it and `cargo xtask shaders --check` compares it.\n");
    s.push_str(&tables::print("uintBitsToFloat", |name, value| match value {
        Value::Words(words) => {
            let body: Vec<String> = words.iter().map(|&w| hex(w)).collect();
            format!("#define {name} uint[{}]({})\n", words.len(), body.join(", "))
        }
        Value::Word(w) => format!("#define {name} {}\n", hex(*w)),
    }));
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
