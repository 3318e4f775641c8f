//! A module's interface: entry point, workgroup, descriptor bindings, push constants and
//! specialization constants. These are the only interface types of the workspace: the
//! generated [`Module`](crate::Module)s hold them as constants (names borrowed, `Cow::Borrowed`),
//! and `inoise_reflect::reflect` produces them, owned, for any SPIR-V module, so a shipped
//! module's record and a fresh reflection of its words compare with `==`.

use crate::{BindingKind, ValueType};
use alloc::borrow::Cow;
use alloc::format;
use alloc::string::String;
use alloc::vec::Vec;
use core::fmt;

/// What a module's interface is: what a harness needs to build its pipeline and bind it.
#[derive(Clone, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Interface {
    /// The entry point's name.
    pub entry_point: Cow<'static, str>,
    /// The shader stage, lowercase (`compute` for every module the harness runs).
    pub stage: Cow<'static, str>,
    /// The workgroup size; with a specialized x (`local_size_x_id`), its default.
    pub local_size: [u32; 3],
    /// The `SpecId` of the specialization constant that sets `local_size[0]`
    /// (`layout(local_size_x_id = N)`), if one does; that constant is also listed, as
    /// `local_size_x` whatever the shader calls it, in `spec_constants`.
    #[cfg_attr(feature = "serde", serde(default))]
    pub local_size_x_id: Option<u16>,
    /// Bytes of workgroup (`shared`) memory the module declares.
    #[cfg_attr(feature = "serde", serde(default))]
    pub workgroup_memory: u32,
    /// Descriptor bindings, by set and binding.
    pub bindings: Cow<'static, [Binding]>,
    /// The push-constant block, if any.
    pub push_constants: Option<PushConstants>,
    /// Specialization constants, by id.
    #[cfg_attr(feature = "serde", serde(rename = "specialization_constants"))]
    pub spec_constants: Cow<'static, [SpecConstant]>,
}

/// A descriptor binding: a buffer block holding one array.
#[derive(Clone, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Binding {
    /// Descriptor set.
    pub set: u32,
    /// Binding number.
    pub binding: u32,
    /// The buffer block's type name (`inoise_Inputs`, ...).
    pub name: Cow<'static, str>,
    /// What kind of descriptor it is (every shipped module uses storage buffers only).
    pub kind: BindingKind,
    /// No store reaches it.
    pub readonly: bool,
    /// No load reads it.
    pub writeonly: bool,
    /// One element of the block's array.
    pub element_type: ValueType,
    /// Bytes between elements.
    pub stride: u32,
    /// Element count of a fixed-size array; `None` for a runtime-sized one.
    pub length: Option<u32>,
}

/// The push-constant block.
#[derive(Clone, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PushConstants {
    /// The block's type name.
    pub name: Cow<'static, str>,
    /// Size in bytes.
    pub size: u32,
    /// Members in offset order.
    pub members: Cow<'static, [Member]>,
}

/// One push-constant member.
#[derive(Clone, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Member {
    /// Its name.
    pub name: Cow<'static, str>,
    /// Byte offset in the block.
    pub offset: u32,
    /// Its type.
    #[cfg_attr(feature = "serde", serde(rename = "type"))]
    pub ty: ValueType,
    /// Size in bytes.
    pub size: u32,
}

/// A specialization constant and its default.
#[derive(Clone, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(try_from = "serde_impls::RawSpecConstant"))]
pub struct SpecConstant {
    /// `SpecId`.
    pub id: u16,
    /// Its name.
    pub name: Cow<'static, str>,
    /// Its type.
    #[cfg_attr(feature = "serde", serde(rename = "type"))]
    pub ty: ValueType,
    /// Its default, `None` where it is not a 32-bit scalar or `bool` literal.
    pub default: Option<SpecValue>,
}

/// The default value of a specialization constant. Two values are equal when their bits are
/// (so `-0.0` and `0.0` differ, and a NaN equals itself).
#[derive(Clone, Copy, Debug)]
pub enum SpecValue {
    /// An `int` constant's default.
    I32(i32),
    /// A `uint` constant's default.
    U32(u32),
    /// A `float` constant's default.
    F32(f32),
    /// A `bool` constant's default.
    Bool(bool),
}

impl PartialEq for SpecValue {
    fn eq(&self, other: &SpecValue) -> bool {
        match (*self, *other) {
            (SpecValue::I32(a), SpecValue::I32(b)) => a == b,
            (SpecValue::U32(a), SpecValue::U32(b)) => a == b,
            (SpecValue::F32(a), SpecValue::F32(b)) => a.to_bits() == b.to_bits(),
            (SpecValue::Bool(a), SpecValue::Bool(b)) => a == b,
            _ => false,
        }
    }
}

impl Eq for SpecValue {}

impl fmt::Display for SpecValue {
    /// The manifest's spelling: `4`, `2.0`, `true`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SpecValue::I32(v) => write!(f, "{v}"),
            SpecValue::U32(v) => write!(f, "{v}"),
            SpecValue::F32(v) => write!(f, "{v:?}"),
            SpecValue::Bool(v) => write!(f, "{v}"),
        }
    }
}

impl Interface {
    /// Checks that `module`, the interface reflected from a module's words, has the layout this
    /// one records: the entry point and stage, workgroup size and memory, each binding's place,
    /// kind, stride, length and access, the push-constant block's size and members' offsets,
    /// types and sizes, the specialization constants' ids, types and defaults. Names of blocks,
    /// members and constants are not compared (an optimiser or a round trip through another
    /// language renames them); the first difference is the error. What runs a module with a
    /// recorded interface relies on exactly these.
    pub fn same_layout(&self, module: &Interface) -> Result<(), String> {
        let differs = |what: &str, recorded: String, found: String| {
            Err(format!("{what}: the record says {recorded}, the module {found}"))
        };
        if (&self.entry_point, &self.stage) != (&module.entry_point, &module.stage) {
            return differs(
                "entry point",
                format!("{} ({})", self.entry_point, self.stage),
                format!("{} ({})", module.entry_point, module.stage),
            );
        }
        let size = |i: &Interface| (i.local_size, i.local_size_x_id, i.workgroup_memory);
        if size(self) != size(module) {
            return differs(
                "workgroup (size, size id, memory)",
                format!("{:?}", size(self)),
                format!("{:?}", size(module)),
            );
        }
        let bindings = |i: &Interface| -> Vec<_> {
            i.bindings.iter().map(|b| (b.set, b.binding, b.kind, b.readonly, b.stride)).collect()
        };
        // A fixed length recorded where the module's array is runtime-sized is what the host
        // binds (HLSL cannot declare the table buffer's 256 words); the other way round is not.
        let lengths_fit =
            self.bindings.iter().zip(module.bindings.iter()).all(|(r, m)| m.length.is_none() || r.length == m.length);
        if bindings(self) != bindings(module) || !lengths_fit {
            let show = |i: &Interface| {
                let all: Vec<String> = i
                    .bindings
                    .iter()
                    .map(|b| {
                        format!("({}, {}, {}, {}, {}, {:?})", b.set, b.binding, b.kind, b.readonly, b.stride, b.length)
                    })
                    .collect();
                format!("[{}]", all.join(", "))
            };
            return differs("bindings (set, binding, kind, readonly, stride, length)", show(self), show(module));
        }
        let push = |i: &Interface| {
            i.push_constants.as_ref().map(|p| {
                let members: Vec<String> =
                    p.members.iter().map(|m| format!("({}, {}, {})", m.offset, m.ty, m.size)).collect();
                format!("{} bytes [{}]", p.size, members.join(", "))
            })
        };
        if push(self) != push(module) {
            let show = |i: &Interface| push(i).unwrap_or_else(|| "none".into());
            return differs("push constants (offset, type, size)", show(self), show(module));
        }
        let spec =
            |i: &Interface| -> Vec<_> { i.spec_constants.iter().map(|s| (s.id, s.ty.clone(), s.default)).collect() };
        if spec(self) != spec(module) {
            let show = |i: &Interface| {
                let all: Vec<String> = i
                    .spec_constants
                    .iter()
                    .map(|s| match s.default {
                        Some(d) => format!("({}, {}, {d})", s.id, s.ty),
                        None => format!("({}, {}, no default)", s.id, s.ty),
                    })
                    .collect();
                format!("[{}]", all.join(", "))
            };
            return differs("specialization constants (id, type, default)", show(self), show(module));
        }
        Ok(())
    }
}

/// The manifest's JSON spellings: a type as its WGSL-like name (`vec4<f32>`), a default as a
/// JSON number or `true`/`false` (read back with the constant's type).
#[cfg(feature = "serde")]
mod serde_impls {
    use super::{SpecConstant, SpecValue};
    use crate::ValueType;
    use alloc::borrow::Cow;
    use alloc::format;
    use alloc::string::String;

    impl serde::Serialize for ValueType {
        fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            s.collect_str(self)
        }
    }

    impl<'de> serde::Deserialize<'de> for ValueType {
        fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<ValueType, D::Error> {
            let text = <Cow<'de, str>>::deserialize(d)?;
            Ok(ValueType::parse(&text))
        }
    }

    impl serde::Serialize for SpecValue {
        /// A float as the f64 of the same value, so it reads back exactly.
        fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            match *self {
                SpecValue::I32(v) => s.serialize_i32(v),
                SpecValue::U32(v) => s.serialize_u32(v),
                SpecValue::F32(v) => s.serialize_f64(f64::from(v)),
                SpecValue::Bool(v) => s.serialize_bool(v),
            }
        }
    }

    /// A default as JSON has it, before the constant's type says what it is.
    #[derive(serde::Deserialize)]
    #[serde(untagged)]
    enum RawValue {
        Bool(bool),
        Unsigned(u64),
        Signed(i64),
        Float(f64),
    }

    #[derive(serde::Deserialize)]
    pub(super) struct RawSpecConstant {
        id: u16,
        name: Cow<'static, str>,
        #[serde(rename = "type")]
        ty: ValueType,
        default: Option<RawValue>,
    }

    impl TryFrom<RawSpecConstant> for SpecConstant {
        type Error = String;

        fn try_from(raw: RawSpecConstant) -> Result<SpecConstant, String> {
            use crate::Scalar;
            let wrong = || format!("specialization constant {}: the default does not fit type {}", raw.id, raw.ty);
            let default = match (&raw.ty, raw.default) {
                (_, None) => None,
                (ValueType::Scalar(Scalar::I32), Some(RawValue::Unsigned(v))) => {
                    Some(SpecValue::I32(i32::try_from(v).map_err(|_| wrong())?))
                }
                (ValueType::Scalar(Scalar::I32), Some(RawValue::Signed(v))) => {
                    Some(SpecValue::I32(i32::try_from(v).map_err(|_| wrong())?))
                }
                (ValueType::Scalar(Scalar::U32), Some(RawValue::Unsigned(v))) => {
                    Some(SpecValue::U32(u32::try_from(v).map_err(|_| wrong())?))
                }
                // Written from an f32, so the conversion back is exact.
                (ValueType::Scalar(Scalar::F32), Some(RawValue::Float(v))) => Some(SpecValue::F32(v as f32)),
                (ValueType::Scalar(Scalar::F32), Some(RawValue::Unsigned(v))) => Some(SpecValue::F32(v as f32)),
                (ValueType::Scalar(Scalar::F32), Some(RawValue::Signed(v))) => Some(SpecValue::F32(v as f32)),
                (ValueType::Scalar(Scalar::Bool), Some(RawValue::Bool(v))) => Some(SpecValue::Bool(v)),
                _ => return Err(wrong()),
            };
            Ok(SpecConstant { id: raw.id, name: raw.name, ty: raw.ty, default })
        }
    }
}
