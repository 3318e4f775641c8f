//! SPIR-V reflection through naga's IR: a module's entry point, bindings, push constants and
//! specialization constants as an [`inoise_shaders::Interface`], the one interface model (the
//! shipped modules' generated data is of the same type, and `spirv/manifest.json` is its JSON),
//! and the manifest's own model ([`manifest`]). A shipped module is parsed and validated the way a consumer would
//! (naga's SPIR-V front end and validator, push constants allowed: [`reflect`]), so a module
//! naga rejects fails the build here and not later; a user's module, already accepted by
//! `spirv-val`, is reflected from naga's parse alone ([`reflect_spirv_valid`]), since naga's
//! validator refuses some valid SPIR-V. Only naga's SPIR-V front end is compiled: the build and the
//! checker need no back end.
//!
//! With the `vk` feature, [`kernel_layout`] turns an interface into the Vulkan harness's plain
//! `KernelLayout`, so shipped and user modules reach the harness the same way.

pub mod audit;
pub mod bindings;
pub mod debug;
pub mod loops;
pub mod manifest;
#[cfg(feature = "vk")]
mod vk;
mod workgroup;

#[cfg(feature = "vk")]
pub use vk::kernel_layout;

use inoise_shaders::{
    Binding, BindingKind, Interface, Member, PushConstants, Scalar, SpecConstant, SpecValue, ValueType,
};
use naga::{AddressSpace, ArraySize, Literal, Module, TypeInner};
use std::borrow::Cow;

/// A module that naga cannot parse or validate, or that does not have the shape of a kernel
/// interface. Each variant says where; naga's own errors are kept as sources.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReflectError {
    /// naga's SPIR-V front end refused the module.
    #[error("naga SPIR-V front end")]
    Parse(#[source] naga::front::spv::Error),
    /// naga's validator refused the module.
    #[error("naga validation")]
    Invalid(#[source] Box<naga::WithSpan<naga::valid::ValidationError>>),
    /// Not exactly one entry point.
    #[error("expected one entry point, found {found}")]
    EntryPoints {
        /// How many there are.
        found: usize,
    },
    /// A storage buffer without a descriptor binding.
    #[error("storage buffer `{variable}` has no binding")]
    Unbound {
        /// The variable's name (or its type's).
        variable: String,
    },
    /// A buffer block that is not a single array.
    #[error("buffer block `{block}` is not one array")]
    NotOneArray {
        /// The block's type name.
        block: String,
    },
    /// A push-constant block that is not a struct.
    #[error("push-constant block `{block}` is not a struct")]
    PushNotStruct {
        /// Its type name.
        block: String,
    },
    /// A uniform buffer (not part of the kernel interface).
    #[error("uniform buffer `{block}`: uniform buffers are not part of the kernel interface")]
    Uniform {
        /// Its type name.
        block: String,
    },
    /// A workgroup size whose y or z component is a specialization constant (only x may be).
    #[error("local_size y or z is a specialization constant (ids {ids:?}): only local_size_x_id is supported")]
    SpecializedYz {
        /// The `SpecId` per component.
        ids: [Option<u32>; 3],
    },
    /// A specialization constant without a `SpecId`.
    #[error("specialization constant `{name}` has no id")]
    SpecWithoutId {
        /// Its name.
        name: String,
    },
    /// rspirv could not parse the words to remove their debug instructions ([`debug::strip_debug`]).
    #[error("reading the module")]
    Strip(#[source] debug::StripError),
    /// naga panicked on the module (naga's SPIR-V front end unwraps on some malformed
    /// modules that `spirv-val` refuses): the panic is caught and the module refused.
    #[error("naga panicked on the module ({message}); run spirv-val on it first")]
    Panicked {
        /// The panic's message.
        message: String,
    },
}

type Result<T> = std::result::Result<T, ReflectError>;

/// Parses SPIR-V with naga's front end. The words naga reads are the module's without its
/// debug instructions ([`debug::strip_debug`]: naga's front end refuses an `OpLine` among the types,
/// which `glslc -g` writes), and a specialized workgroup size is read as its default (naga
/// cannot validate the `WorkgroupSize` composite of a specialization constant; see [`reflect`]).
pub fn parse(spv: &[u8]) -> Result<Module> {
    Ok(guarded(|| parse_sized(spv))?.0)
}

thread_local! {
    /// Set while [`guarded`] runs naga on this thread: its panics are caught, so the panic
    /// hook stays quiet about them.
    static CATCHING: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Runs `f` (naga's front end or validator, our own walk of its module) with a panic caught
/// and turned into [`ReflectError::Panicked`]. The first call installs, once per process, a
/// panic hook that defers to the previous one except for panics this function catches.
fn guarded<T>(f: impl FnOnce() -> Result<T>) -> Result<T> {
    static HOOK: std::sync::Once = std::sync::Once::new();
    HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !CATCHING.with(|c| c.get()) {
                previous(info);
            }
        }));
    });
    let was = CATCHING.with(|c| c.replace(true));
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    CATCHING.with(|c| c.set(was));
    result.unwrap_or_else(|payload| {
        let message = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "no message".into());
        Err(ReflectError::Panicked { message })
    })
}

/// [`parse`], with the `SpecId`s of a specialized workgroup size.
fn parse_sized(spv: &[u8]) -> Result<(Module, [Option<u32>; 3])> {
    let options = naga::front::spv::Options { adjust_coordinate_space: false, ..Default::default() };
    if !spv.len().is_multiple_of(4) {
        return naga::front::spv::parse_u8_slice(spv, &options).map(|m| (m, [None; 3])).map_err(ReflectError::Parse);
    }
    let words: Vec<u32> = spv.chunks_exact(4).map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]])).collect();
    let words = debug::strip_debug(&words).map_err(ReflectError::Strip)?;
    let (words, sized) = workgroup::for_naga(&words);
    let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
    let module = naga::front::spv::parse_u8_slice(&bytes, &options).map_err(ReflectError::Parse)?;
    Ok((module, sized.ids))
}

/// Validates a module with push constants allowed.
pub fn validate(module: &Module) -> Result<naga::valid::ModuleInfo> {
    use naga::valid::{Capabilities, ValidationFlags, Validator};
    guarded(|| {
        Validator::new(ValidationFlags::all(), Capabilities::IMMEDIATES)
            .validate(module)
            .map_err(|e| ReflectError::Invalid(Box::new(e)))
    })
}

/// Parses, validates and reflects a module. A workgroup size set by a specialization
/// constant (`local_size_x_id`) is recorded as `local_size_x_id`, its constant listed as
/// `local_size_x` with its default, and `local_size` is that default.
///
/// A panic inside naga is caught and returned as [`ReflectError::Panicked`]; callers that take
/// modules from users should still run `spirv-val` first (naga is not a SPIR-V validator).
pub fn reflect(spv: &[u8]) -> Result<Interface> {
    reflect_checked(spv, true)
}

/// [`reflect`] without naga's validator, for a module that `spirv-val` has already accepted
/// (a user's kernel): naga's validator is stricter than the SPIR-V rules (it refuses integer
/// adds that mix signedness, as glslang's HLSL front end writes them, and `NonReadable`
/// storage buffers, GLSL's `writeonly`), and the interface needs only naga's parse. The
/// build keeps [`reflect`], so the shipped modules still pass the validator too.
pub fn reflect_spirv_valid(spv: &[u8]) -> Result<Interface> {
    reflect_checked(spv, false)
}

fn reflect_checked(spv: &[u8], naga_validation: bool) -> Result<Interface> {
    let (module, ids) = guarded(|| parse_sized(spv))?;
    if naga_validation {
        validate(&module)?;
    }
    let mut i = guarded(|| interface(&module))?;
    if ids[1].is_some() || ids[2].is_some() {
        return Err(ReflectError::SpecializedYz { ids });
    }
    if let Some(id) = ids[0] {
        // naga's front end refuses a SpecId above u16::MAX (`SpecIdTooHigh`): it fits.
        let id = id as u16;
        i.local_size_x_id = Some(id);
        for s in i.spec_constants.to_mut().iter_mut().filter(|s| s.id == id) {
            s.name = Cow::Borrowed("local_size_x");
        }
    }
    Ok(i)
}

/// The interface of a parsed module.
pub fn interface(module: &Module) -> Result<Interface> {
    let [ep] = &module.entry_points[..] else {
        return Err(ReflectError::EntryPoints { found: module.entry_points.len() });
    };
    let mut bindings = Vec::new();
    let mut push_constants = None;
    let mut workgroup_memory = 0;
    for (_, var) in module.global_variables.iter() {
        match var.space {
            AddressSpace::WorkGroup => workgroup_memory += module.types[var.ty].inner.size(module.to_ctx()),
            AddressSpace::Storage { access } => {
                let rb = var.binding.as_ref().ok_or_else(|| ReflectError::Unbound {
                    variable: var.name.clone().unwrap_or_else(|| spelling(module, var.ty)),
                })?;
                let (element_type, stride, length) = block_array(module, var.ty)?;
                bindings.push(Binding {
                    set: rb.group,
                    binding: rb.binding,
                    name: spelling(module, var.ty).into(),
                    kind: BindingKind::StorageBuffer,
                    readonly: !access.contains(naga::StorageAccess::STORE),
                    writeonly: !access.contains(naga::StorageAccess::LOAD),
                    element_type,
                    stride,
                    length,
                });
            }
            AddressSpace::Immediate => {
                let TypeInner::Struct { members, span } = &module.types[var.ty].inner else {
                    return Err(ReflectError::PushNotStruct { block: spelling(module, var.ty) });
                };
                let members: Vec<Member> = members
                    .iter()
                    .map(|m| Member {
                        name: m.name.clone().unwrap_or_default().into(),
                        offset: m.offset,
                        ty: value_type(module, m.ty),
                        size: module.types[m.ty].inner.size(module.to_ctx()),
                    })
                    .collect();
                push_constants =
                    Some(PushConstants { name: spelling(module, var.ty).into(), size: *span, members: members.into() });
            }
            AddressSpace::Uniform => return Err(ReflectError::Uniform { block: spelling(module, var.ty) }),
            _ => {}
        }
    }
    bindings.sort_by_key(|b| (b.set, b.binding));
    let mut spec_constants = Vec::new();
    for (_, o) in module.overrides.iter() {
        let id = o.id.ok_or_else(|| ReflectError::SpecWithoutId { name: o.name.clone().unwrap_or_default() })?;
        let default = match o.init.map(|h| &module.global_expressions[h]) {
            Some(naga::Expression::Literal(l)) => spec_value(l),
            _ => None,
        };
        spec_constants.push(SpecConstant {
            id,
            name: o.name.clone().unwrap_or_default().into(),
            ty: value_type(module, o.ty),
            default,
        });
    }
    spec_constants.sort_by_key(|s| s.id);
    Ok(Interface {
        entry_point: ep.name.clone().into(),
        stage: format!("{:?}", ep.stage).to_lowercase().into(),
        local_size: ep.workgroup_size,
        local_size_x_id: None,
        workgroup_memory,
        bindings: bindings.into(),
        push_constants,
        spec_constants: spec_constants.into(),
    })
}

/// The array member of a buffer block: element type, stride and fixed length.
fn block_array(module: &Module, ty: naga::Handle<naga::Type>) -> Result<(ValueType, u32, Option<u32>)> {
    let inner = match &module.types[ty].inner {
        TypeInner::Struct { members, .. } if members.len() == 1 => &module.types[members[0].ty].inner,
        other => other,
    };
    match inner {
        TypeInner::Array { base, size, stride } => {
            let length = match size {
                ArraySize::Constant(n) => Some(n.get()),
                _ => None,
            };
            Ok((value_type(module, *base), *stride, length))
        }
        _ => Err(ReflectError::NotOneArray { block: spelling(module, ty) }),
    }
}

/// A specialization constant's default, where it is a 32-bit scalar or `bool` literal.
fn spec_value(l: &Literal) -> Option<SpecValue> {
    match *l {
        Literal::I32(v) => Some(SpecValue::I32(v)),
        Literal::U32(v) => Some(SpecValue::U32(v)),
        Literal::F32(v) => Some(SpecValue::F32(v)),
        Literal::Bool(v) => Some(SpecValue::Bool(v)),
        _ => None,
    }
}

/// The interface's type of `ty`: a 32-bit scalar or vector, a struct by its name, or any
/// other type by its WGSL-like [`spelling`].
fn value_type(module: &Module, ty: naga::Handle<naga::Type>) -> ValueType {
    let scalar = |s: naga::Scalar| match (s.kind, s.width) {
        (naga::ScalarKind::Float, 4) => Some(Scalar::F32),
        (naga::ScalarKind::Sint, 4) => Some(Scalar::I32),
        (naga::ScalarKind::Uint, 4) => Some(Scalar::U32),
        (naga::ScalarKind::Bool, _) => Some(Scalar::Bool),
        _ => None,
    };
    let t = &module.types[ty];
    let typed = match &t.inner {
        TypeInner::Scalar(s) => scalar(*s).map(ValueType::Scalar),
        TypeInner::Vector { size, scalar: s } => scalar(*s).map(|x| ValueType::Vector(*size as u8, x)),
        TypeInner::Struct { .. } => Some(ValueType::Struct(spelling(module, ty).into())),
        _ => None,
    };
    typed.unwrap_or_else(|| ValueType::Other(spelling(module, ty).into()))
}

/// A WGSL-like spelling of a type: `f32`, `vec4<f32>`, `array<u32, 256>`, or a struct's name.
fn spelling(module: &Module, ty: naga::Handle<naga::Type>) -> String {
    let t = &module.types[ty];
    match &t.inner {
        TypeInner::Scalar(s) => scalar_name(*s),
        TypeInner::Vector { size, scalar } => {
            format!("vec{}<{}>", *size as u8, scalar_name(*scalar))
        }
        TypeInner::Array { base, size: ArraySize::Constant(n), .. } => {
            format!("array<{}, {n}>", spelling(module, *base))
        }
        TypeInner::Array { base, .. } => format!("array<{}>", spelling(module, *base)),
        TypeInner::Struct { .. } => t.name.clone().unwrap_or_else(|| "struct".into()),
        other => format!("{other:?}"),
    }
}

fn scalar_name(s: naga::Scalar) -> String {
    let kind = match s.kind {
        naga::ScalarKind::Sint => "i",
        naga::ScalarKind::Uint => "u",
        naga::ScalarKind::Float => "f",
        naga::ScalarKind::Bool => return "bool".into(),
        _ => "?",
    };
    format!("{kind}{}", s.width as u32 * 8)
}
