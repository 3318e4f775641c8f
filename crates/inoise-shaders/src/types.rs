//! The interface's vocabulary as typed values: what kind of descriptor a binding is and what
//! type an element, a push-constant member or a specialization constant has. The manifest
//! spells these as strings (`"storage"`, `"vec4<f32>"`); [`core::fmt::Display`] gives that
//! spelling back, so the JSON stays as it was and the two can be compared.

use core::fmt;

/// What kind of descriptor a [`Binding`](crate::Binding) is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BindingKind {
    /// A storage buffer (`VK_DESCRIPTOR_TYPE_STORAGE_BUFFER`): every binding of the shipped
    /// modules (`docs/SPEC.md` §12).
    StorageBuffer,
    /// A uniform buffer (`VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER`).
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
    F32,
    I32,
    U32,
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
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ValueType {
    /// `f32`, `u32`, ...
    Scalar(Scalar),
    /// `vecN<T>` with N in 2..=4.
    Vector(u8, Scalar),
    /// A struct, by its GLSL type name (`inoise_CellPoint`: `ivec4` cell, `vec4` fraction).
    Struct(&'static str),
}

impl ValueType {
    /// Bytes of one value, for scalars and vectors (a struct's size is the binding's stride).
    pub const fn size(self) -> Option<u32> {
        match self {
            ValueType::Scalar(s) => Some(s.size()),
            ValueType::Vector(n, s) => Some(n as u32 * s.size()),
            ValueType::Struct(_) => None,
        }
    }
}

impl fmt::Display for ValueType {
    /// The manifest's (WGSL's) spelling: `f32`, `vec4<f32>`, or the struct's name.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ValueType::Scalar(s) => write!(f, "{s}"),
            ValueType::Vector(n, s) => write!(f, "vec{n}<{s}>"),
            ValueType::Struct(name) => f.write_str(name),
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
        assert_eq!(ValueType::Struct("inoise_CellPoint").to_string(), "inoise_CellPoint");
        assert_eq!(BindingKind::StorageBuffer.to_string(), "storage");
        assert_eq!(ValueType::Vector(3, Scalar::U32).size(), Some(12));
        assert_eq!(ValueType::Struct("s").size(), None);
    }
}
