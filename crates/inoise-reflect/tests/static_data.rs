//! The engine-facing static data of `inoise-shaders`, the manifest and the SPIR-V describe every
//! module the same way: reflecting each shipped module's words gives exactly the interface its
//! generated constant holds, the manifest records that interface too, and its catalogue entry
//! conforms to it.

use inoise_reflect::manifest::{Manifest, conforms};

/// `spirv/manifest.json`, read here as a user's tree would be (the crate ships the typed data).
const MANIFEST_JSON: &str = include_str!("../../../spirv/manifest.json");

fn bytes(m: &inoise_shaders::Module) -> Vec<u8> {
    m.spirv.iter().flat_map(|w| w.to_le_bytes()).collect()
}

/// The independent path: naga's parse of the words against the data `cargo xtask shaders`
/// generated into `generated.rs`.
#[test]
fn reflecting_each_shipped_module_gives_its_generated_interface() {
    assert!(inoise_shaders::MODULES.len() >= 20, "{} modules", inoise_shaders::MODULES.len());
    for m in inoise_shaders::MODULES {
        let reflected = inoise_reflect::reflect(&bytes(m)).unwrap_or_else(|e| panic!("{}: {e}", m.name));
        assert_eq!(reflected, m.interface, "{}: reflection vs generated data", m.name);
        assert_eq!(reflected.same_layout(&m.interface), Ok(()), "{}", m.name);
        conforms(m.kind, m.tables, m.workgroup, &m.interface).unwrap_or_else(|e| panic!("{}: {e}", m.name));
    }
}

#[test]
fn static_data_manifest_and_spirv_agree() {
    let manifest = Manifest::parse(MANIFEST_JSON).expect("the shipped manifest");
    assert_eq!(manifest.modules.len(), inoise_shaders::MODULES.len());
    for (entry, m) in manifest.modules.iter().zip(inoise_shaders::MODULES) {
        assert_eq!(entry.name(), m.name);
        assert_eq!(entry.interface, m.interface, "{}: manifest vs generated data", m.name);
        let c = &entry.catalogue;
        assert_eq!(
            (c.kind, c.tables, c.check, c.timed, c.workgroup),
            (m.kind, m.tables, m.check, m.timed, m.workgroup),
            "{}",
            m.name
        );
        assert_eq!(inoise_reflect::manifest::sha256_hex(&bytes(m)), entry.sha256, "{}", m.name);
    }
}

/// The typed model writes the manifest's JSON back byte for byte: its spellings (`storage`,
/// `vec4<f32>`, a float default as `2.0`) are the manifest's.
#[test]
fn the_manifest_round_trips_through_the_typed_model() {
    let manifest = Manifest::parse(MANIFEST_JSON).expect("the shipped manifest");
    let again = serde_json::to_string_pretty(&manifest).unwrap() + "\n";
    assert!(again == MANIFEST_JSON, "the manifest does not round-trip");
}

/// A layout difference is named; a renamed block is not one.
#[test]
fn same_layout_names_the_first_difference_and_ignores_names() {
    let recorded = &inoise_shaders::NOISE_PERIODIC.interface;
    let mut renamed = recorded.clone();
    renamed.bindings.to_mut()[0].name = "Points".into();
    renamed.push_constants.as_mut().unwrap().members.to_mut()[4].name = "p".into();
    assert_eq!(recorded.same_layout(&renamed), Ok(()));

    let mut moved = recorded.clone();
    let period = &mut moved.push_constants.as_mut().unwrap().members.to_mut()[4];
    assert_eq!(period.name, "period");
    period.offset = 20;
    let err = recorded.same_layout(&moved).unwrap_err();
    assert!(err.starts_with("push constants (offset, type, size): the record says"), "{err}");
    assert!(err.contains("(16, vec4<i32>, 16)") && err.contains("(20, vec4<i32>, 16)"), "{err}");

    let fractal = &inoise_shaders::FBM_GRID.interface;
    let mut other_default = fractal.clone();
    other_default.spec_constants.to_mut()[1].default = Some(inoise_shaders::SpecValue::F32(3.0));
    let err = fractal.same_layout(&other_default).unwrap_err();
    assert!(err.contains("(1, f32, 2.0)") && err.contains("(1, f32, 3.0)"), "{err}");
}

#[test]
fn a_manifest_whose_entry_contradicts_its_interface_is_refused() {
    // The first value kernel said to write value + gradient: the output stride says otherwise.
    let lie = MANIFEST_JSON.replacen("\"point\": \"noise\"", "\"point\": \"noise_grad\"", 1);
    assert_ne!(lie, MANIFEST_JSON);
    let err = Manifest::parse(&lie).expect_err("a contradicting manifest");
    assert!(err.to_string().contains("binding 1 must be a runtime array of 16 bytes"), "{err}");
}

/// A default that does not fit its constant's type is refused, not wrapped.
#[test]
fn a_spec_default_outside_its_type_is_refused() {
    let lie = MANIFEST_JSON.replacen("\"default\": 4", "\"default\": -4.5", 1);
    assert_ne!(lie, MANIFEST_JSON);
    let err = Manifest::parse(&lie).expect_err("an i32 default of -4.5");
    let chain = format!("{:?}", anyhow_chain(&err));
    assert!(chain.contains("the default does not fit type i32"), "{chain}");
}

fn anyhow_chain(e: &dyn std::error::Error) -> Vec<String> {
    let mut out = vec![e.to_string()];
    let mut at = e.source();
    while let Some(s) = at {
        out.push(s.to_string());
        at = s.source();
    }
    out
}

/// Every module checked bit for bit carries NoContraction on every contractible operation
/// (the audit `inoise check` applies to user modules, held to the shipped ones).
#[test]
fn every_checked_module_passes_the_contraction_audit() {
    for m in inoise_shaders::MODULES.iter().filter(|m| m.check == inoise_shaders::Check::Exact) {
        let a = inoise_reflect::audit::contraction_audit(m.spirv).expect("parses");
        assert!(a.operations > 0, "{}: no float operations found", m.name);
        assert_eq!(a.lacking(), 0, "{}: {a:?}", m.name);
    }
}
