//! The generated `#[repr(C)]` push-constant structs: one per distinct reflected layout, named
//! after the kinds that use it, with explicit `_pad*` fields wherever std430 leaves a gap
//! (so `bytemuck::Pod`, which refuses implicit padding, can be derived). Each struct carries
//! its own layout as the compiler computes it (`size_of`, `offset_of!`), which the crate's
//! tests compare with the reflected one.

use inoise_reflect::manifest::Manifest;
use inoise_shaders::{GridFn, Kind, PointFn, PushConstants, Scalar, ValueType};
use std::fmt::Write;

/// A distinct push-constant layout, its Rust name and the modules that use it.
pub struct Layout {
    pub name: String,
    pub block: PushConstants,
    pub modules: Vec<String>,
}

/// The struct's base name for a kind: what its push constants are for.
fn base_name(kind: Kind) -> &'static str {
    match kind {
        Kind::Point(PointFn::NoisePeriodic) => "PeriodicPush",
        Kind::Point(_) | Kind::Cell(_) | Kind::Peer => "CountPush",
        Kind::Grid(GridFn::Tiled2 | GridFn::Tiled3) => "TiledPush",
        Kind::Grid(GridFn::Fractal2) => "Fractal2Push",
        Kind::Grid(_) => "GridPush",
        Kind::Figure(_) => "FigurePush",
    }
}

/// The distinct layouts of `manifest`, in first-use order. Layouts equal in everything but
/// the block's GLSL name share a struct.
pub fn layouts(manifest: &Manifest) -> Vec<Layout> {
    let mut out: Vec<Layout> = Vec::new();
    for m in &manifest.modules {
        let Some(p) = &m.interface.push_constants else { continue };
        if let Some(l) = out.iter_mut().find(|l| same(&l.block, p)) {
            l.modules.push(m.name().to_string());
            continue;
        }
        let base = base_name(m.catalogue.kind);
        // Two different layouts for kinds of one name: number the later ones.
        let n = out.iter().filter(|l| l.name.trim_end_matches(|c: char| c.is_ascii_digit()) == base).count();
        let name = if n == 0 { base.to_string() } else { format!("{base}{}", n + 1) };
        out.push(Layout { name, block: p.clone(), modules: vec![m.name().to_string()] });
    }
    out
}

fn same(a: &PushConstants, b: &PushConstants) -> bool {
    a.size == b.size && a.members == b.members
}

/// The Rust name of the struct for block `p` (one of `layouts`).
pub fn name_of<'a>(layouts: &'a [Layout], p: &PushConstants) -> &'a str {
    &layouts.iter().find(|l| same(&l.block, p)).expect("every block has a layout").name
}

/// A member type as a Rust field type (vectors as arrays: std430 places them at their own
/// alignment, which the explicit padding reproduces).
fn rust_type(ty: &ValueType) -> String {
    let scalar = |x: &Scalar| match x {
        Scalar::F32 => "f32",
        Scalar::I32 => "i32",
        Scalar::U32 => "u32",
        Scalar::Bool => panic!("a bool push-constant member has no std430 layout"),
    };
    match ty {
        ValueType::Scalar(x) => scalar(x).to_string(),
        ValueType::Vector(n, x) => format!("[{}; {n}]", scalar(x)),
        other => panic!("push-constant member of type {other}"),
    }
}

/// The struct, its `LAYOUT` constant and its docs.
pub fn write_struct(s: &mut String, l: &Layout) {
    let b = &l.block;
    let users: Vec<String> = l.modules.iter().map(|m| format!("[`{}`]", m.to_uppercase())).collect();
    writeln!(s, "/// The push constants `{}` ({} bytes) of {}.", b.name, b.size, users.join(", ")).unwrap();
    s.push_str("///\n/// `#[repr(C)]` with explicit padding: its bytes are the block's std430 layout, ready for\n");
    s.push_str("/// `vkCmdPushConstants` (with the `bytemuck` feature, `bytemuck::bytes_of(&push)`).\n");
    s.push_str("#[repr(C)]\n#[derive(Clone, Copy, Debug, Default, PartialEq)]\n");
    s.push_str("#[cfg_attr(feature = \"bytemuck\", derive(bytemuck::Pod, bytemuck::Zeroable))]\n");
    writeln!(s, "pub struct {} {{", l.name).unwrap();
    let mut at = 0;
    let mut pads = 0;
    for m in b.members.iter() {
        assert!(m.offset >= at && (m.offset - at).is_multiple_of(4), "{}: member {} at {}", l.name, m.name, m.offset);
        if m.offset > at {
            writeln!(s, "    /// std430 padding before `{}`.", m.name).unwrap();
            writeln!(s, "    pub _pad{pads}: [u32; {}],", (m.offset - at) / 4).unwrap();
            pads += 1;
        }
        writeln!(s, "    /// `{}` at offset {}.", m.ty, m.offset).unwrap();
        writeln!(s, "    pub {}: {},", m.name, rust_type(&m.ty)).unwrap();
        at = m.offset + m.size;
    }
    assert!(b.size >= at && (b.size - at).is_multiple_of(4), "{}: size {}", l.name, b.size);
    if b.size > at {
        writeln!(s, "    /// std430 padding to the block's size.").unwrap();
        writeln!(s, "    pub _pad{pads}: [u32; {}],", (b.size - at) / 4).unwrap();
    }
    s.push_str("}\n\n");
    writeln!(s, "impl {} {{", l.name).unwrap();
    s.push_str("    /// This struct as the compiler lays it out.\n");
    s.push_str("    pub const LAYOUT: PushStruct = PushStruct {\n");
    writeln!(s, "        name: {:?},", l.name).unwrap();
    s.push_str("        size: core::mem::size_of::<Self>(),\n        fields: &[\n");
    for m in b.members.iter() {
        writeln!(s, "            ({:?}, core::mem::offset_of!(Self, {})),", m.name, m.name).unwrap();
    }
    s.push_str("        ],\n    };\n}\n\n");
}
