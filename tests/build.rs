//! Generates one conformance test per module that the catalogue marks `check = "exact"`,
//! from `spirv/manifest.json`, so the suite never restates the module list (and nextest
//! runs each module in its own process, with its own validation messages).

use std::fmt::Write;

fn main() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../spirv/manifest.json");
    println!("cargo::rerun-if-changed={path}");
    let text = std::fs::read_to_string(path).expect("spirv/manifest.json (run `cargo xtask shaders`)");
    let manifest: serde_json::Value = serde_json::from_str(&text).expect("the manifest is JSON");
    let mut out = String::new();
    for m in manifest["modules"].as_array().expect("a list of modules") {
        if m["check"] != "exact" {
            continue;
        }
        let name = m["name"].as_str().expect("a name");
        assert!(name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'), "module name {name:?}");
        writeln!(out, "#[test]\nfn {name}() {{\n    conforms({name:?});\n}}\n").unwrap();
    }
    let dest = std::path::Path::new(&std::env::var("OUT_DIR").unwrap()).join("modules.rs");
    std::fs::write(dest, out).unwrap();
}
