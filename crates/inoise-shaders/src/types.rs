//! The interface's vocabulary as typed values: what kind of descriptor a binding is and what
//! type an element, a push-constant member or a specialization constant has. The manifest
//! spells these as strings (`"storage"`, `"vec4<f32>"`); [`core::fmt::Display`] gives that
//! spelling back and [`ValueType::parse`] reads it.

use alloc::borrow::Cow;
use alloc::string::String;
use core::fmt;

/// What kind of descriptor a [`Binding`](crate::Binding) is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum BindingKind {
    /// A storage buffer (`VK_DESCRIPTOR_TYPE_STORAGE_BUFFER`): every binding of the shipped
    /// modules (`docs/SPEC.md` §12).
    #[cfg_attr(feature = "serde", serde(rename = "storage"))]
    StorageBuffer,
    /// A uniform buffer (`VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER`).
    #[cfg_attr(feature = "serde", serde(rename = "uniform"))]
    UniformBuffer,
}

impl fmt::Display for BindingKind {
    /// The manifest's spelling: `storage` or `uniform`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            BindingKind::StorageBuffer => "storage",
            BindingKind::UniformBuffer => "uniform",
        })
    }
}

/// A 32-bit scalar type (the only width the modules use), or `bool`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Scalar {
    /// `float` / `f32`.
    F32,
    /// `int` / `i32`.
    I32,
    /// `uint` / `u32`.
    U32,
    /// `bool`.
    Bool,
}

impl Scalar {
    /// Bytes of one value in a buffer or push-constant block (a `bool` is never stored
    /// there; as a specialization constant it is 4 bytes too).
    pub const fn size(self) -> u32 {
        4
    }
}

impl fmt::Display for Scalar {
    /// WGSL's spelling: `f32`, `i32`, `u32`, `bool`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Scalar::F32 => "f32",
            Scalar::I32 => "i32",
            Scalar::U32 => "u32",
            Scalar::Bool => "bool",
        })
    }
}

/// The type of a buffer element, a push-constant member or a specialization constant.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum ValueType {
    /// `f32`, `u32`, ...
    Scalar(Scalar),
    /// `vecN<T>` with N in 2..=4.
    Vector(u8, Scalar),
    /// A struct, by its type name (`inoise_CellPoint`: `ivec4` cell, `vec4` fraction).
    Struct(Cow<'static, str>),
    /// A type the kernel interface has no use for (an array, a matrix, a 64-bit or 8-bit
    /// scalar, ...), by its WGSL-like spelling (`array<u32, 4>`, `f64`): reflection of a
    /// user's module still describes it.
    Other(Cow<'static, str>),
}

impl ValueType {
    /// Bytes of one value, for scalars and vectors (a struct's size is the binding's stride).
    pub const fn size(&self) -> Option<u32> {
        match self {
            ValueType::Scalar(s) => Some(s.size()),
            ValueType::Vector(n, s) => Some(*n as u32 * s.size()),
            ValueType::Struct(_) | ValueType::Other(_) => None,
        }
    }

    /// The type a spelling of [`Display`](fmt::Display) names: `f32`, `vec4<f32>`, a struct's
    /// name. A spelling that is a WGSL type other than a 32-bit scalar or vector (it contains
    /// one of `<>(){}, `, or is a sized scalar such as `f64` or `i8`) is [`ValueType::Other`];
    /// any other is a struct's name (so a struct named like a WGSL type reads back as that
    /// type).
    pub fn parse(text: &str) -> ValueType {
        let scalar = |t: &str| match t {
            "f32" => Some(Scalar::F32),
            "i32" => Some(Scalar::I32),
            "u32" => Some(Scalar::U32),
            "bool" => Some(Scalar::Bool),
            _ => None,
        };
        if let Some(s) = scalar(text) {
            return ValueType::Scalar(s);
        }
        let vector = text.strip_prefix("vec").and_then(|r| r.strip_suffix('>')).and_then(|r| r.split_once('<'));
        if let Some((n @ ("2" | "3" | "4"), t)) = vector
            && let Some(s) = scalar(t)
        {
            return ValueType::Vector(n.as_bytes()[0] - b'0', s);
        }
        let sized_scalar = text.len() > 1
            && matches!(text.as_bytes()[0], b'f' | b'i' | b'u')
            && text[1..].bytes().all(|b| b.is_ascii_digit());
        if sized_scalar || text.contains(['<', '>', '(', ')', '{', '}', ',', ' ']) {
            ValueType::Other(Cow::Owned(String::from(text)))
        } else {
            ValueType::Struct(Cow::Owned(String::from(text)))
        }
    }
}

impl fmt::Display for ValueType {
    /// The manifest's (WGSL's) spelling: `f32`, `vec4<f32>`, the struct's name, or the other
    /// type's spelling.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ValueType::Scalar(s) => write!(f, "{s}"),
            ValueType::Vector(n, s) => write!(f, "vec{n}<{s}>"),
            ValueType::Struct(name) | ValueType::Other(name) => f.write_str(name),
        }
    }
}

/// A generated `#[repr(C)]` push-constant struct as the Rust compiler lays it out
/// (`size_of` and `offset_of!`, evaluated at compile time), next to the reflected layout in
/// [`PushConstants`](crate::PushConstants): the crate's tests hold the two equal.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PushStruct {
    /// The Rust type's name (`CountPush`, ...).
    pub name: &'static str,
    /// `size_of` the type.
    pub size: usize,
    /// Each block member's field and its `offset_of!`, in member order (explicit padding
    /// fields, named `_pad*`, are not listed).
    pub fields: &'static [(&'static str, usize)],
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::string::ToString;

    #[test]
    fn types_are_spelled_as_the_manifest_spells_them() {
        assert_eq!(ValueType::Vector(4, Scalar::F32).to_string(), "vec4<f32>");
        assert_eq!(ValueType::Vector(2, Scalar::I32).to_string(), "vec2<i32>");
        assert_eq!(ValueType::Scalar(Scalar::U32).to_string(), "u32");
        assert_eq!(ValueType::Scalar(Scalar::Bool).to_string(), "bool");
        assert_eq!(ValueType::Struct(Cow::Borrowed("inoise_CellPoint")).to_string(), "inoise_CellPoint");
        assert_eq!(BindingKind::StorageBuffer.to_string(), "storage");
        assert_eq!(ValueType::Vector(3, Scalar::U32).size(), Some(12));
        assert_eq!(ValueType::Struct(Cow::Borrowed("s")).size(), None);
    }

    #[test]
    fn every_spelling_reads_back_as_its_type() {
        let types = [
            ValueType::Scalar(Scalar::F32),
            ValueType::Scalar(Scalar::Bool),
            ValueType::Vector(2, Scalar::I32),
            ValueType::Vector(4, Scalar::U32),
            ValueType::Struct(Cow::Borrowed("inoise_CellPoint")),
            ValueType::Struct(Cow::Borrowed("type.StructuredBuffer.float4")),
            ValueType::Other(Cow::Borrowed("f64")),
            ValueType::Other(Cow::Borrowed("i8")),
            ValueType::Other(Cow::Borrowed("vec3<f64>")),
            ValueType::Other(Cow::Borrowed("array<u32, 256>")),
            ValueType::Other(Cow::Borrowed("Matrix { columns: Quad }")),
        ];
        for t in types {
            assert_eq!(ValueType::parse(&t.to_string()), t, "{t}");
        }
        // Not a vector: five components.
        assert_eq!(ValueType::parse("vec5<f32>"), ValueType::Other(Cow::Borrowed("vec5<f32>")));
    }
}
