//! The engine-facing static data of `inoise-shaders` and the manifest describe every module
//! the same way, and the manifest is true of the SPIR-V: reflecting each shipped module again
//! gives the interface the manifest records, and its catalogue entry conforms to it.

use inoise_reflect::Interface;
use inoise_reflect::manifest::{Manifest, conforms};

#[test]
fn static_data_manifest_and_spirv_agree() {
    let manifest = Manifest::parse(inoise_shaders::MANIFEST_JSON).expect("the shipped manifest");
    assert_eq!(manifest.modules.len(), inoise_shaders::MODULES.len());
    for (entry, m) in manifest.modules.iter().zip(inoise_shaders::MODULES) {
        assert_eq!(entry.name(), m.name);
        assert_eq!(Interface::from(*m), entry.interface, "{}: static data vs manifest", m.name);
        let c = &entry.catalogue;
        assert_eq!(
            (c.kind, c.tables, c.check, c.timed, c.workgroup),
            (m.kind, m.tables, m.check, m.timed, m.workgroup),
            "{}",
            m.name
        );
        let bytes: Vec<u8> = m.spirv.iter().flat_map(|w| w.to_le_bytes()).collect();
        assert_eq!(inoise_reflect::manifest::sha256_hex(&bytes), entry.sha256, "{}", m.name);
        assert_eq!(inoise_reflect::reflect(&bytes).expect("reflects"), entry.interface, "{}: reflection", m.name);
        conforms(c.kind, c.tables, c.workgroup, &entry.interface).unwrap_or_else(|e| panic!("{}: {e}", m.name));
    }
}

#[test]
fn a_manifest_whose_entry_contradicts_its_interface_is_refused() {
    // The first value kernel said to write value + gradient: the output stride says otherwise.
    let lie = inoise_shaders::MANIFEST_JSON.replacen("\"point\": \"noise\"", "\"point\": \"noise_grad\"", 1);
    assert_ne!(lie, inoise_shaders::MANIFEST_JSON);
    let err = Manifest::parse(&lie).expect_err("a contradicting manifest");
    assert!(err.to_string().contains("binding 1 must be a runtime array of 16 bytes"), "{err}");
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
