//! Generates one conformance test per module that the catalogue marks `check = "exact"`,
//! from the `inoise-shaders` crate's module list (the typed form of `spirv/manifest.json`), so
//! the suite never restates the module list (and nextest runs each module in its own process,
//! with its own validation messages). Read through the crate and not from `../spirv/`, the
//! suite also builds where the workspace is not around it (`cargo package` verifies it so).

use std::fmt::Write;

fn main() {
    let mut out = String::new();
    for m in inoise_shaders::MODULES {
        if m.check != inoise_shaders::Check::Exact {
            continue;
        }
        let name = m.name;
        assert!(name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'), "module name {name:?}");
        writeln!(out, "#[test]\nfn {name}() {{\n    conforms({name:?});\n}}\n").unwrap();
    }
    let dest = std::path::Path::new(&std::env::var("OUT_DIR").unwrap()).join("modules.rs");
    std::fs::write(dest, out).unwrap();
}
