//! SPIR-V reflection through naga's IR: entry point, bindings, push constants and
//! specialization constants, as they land in `spirv/manifest.json`, and the manifest's own
//! model ([`manifest`]). A shipped module is parsed and validated the way a consumer would
//! (naga's SPIR-V front end and validator, push constants allowed: [`reflect`]), so a module
//! naga rejects fails the build here and not later; a user's module, already accepted by
//! `spirv-val`, is reflected from naga's parse alone ([`reflect_spirv_valid`]), since naga's
//! validator refuses some valid SPIR-V. Only naga's SPIR-V front end is compiled: the build and the
//! checker need no back end.
//!
//! With the `vk` feature, [`Interface::kernel_layout`] turns an interface into the Vulkan
//! harness's plain `KernelLayout`, so shipped and user modules reach the harness the same way.

pub mod audit;
pub mod loops;
pub mod manifest;
#[cfg(feature = "vk")]
mod vk;
mod workgroup;

use naga::{AddressSpace, ArraySize, Literal, Module, TypeInner};
use serde::{Deserialize, Serialize};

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
    /// naga panicked on the module (naga 31's SPIR-V front end unwraps on some malformed
    /// modules that `spirv-val` refuses): the panic is caught and the module refused.
    #[error("naga panicked on the module ({message}); run spirv-val on it first")]
    Panicked {
        /// The panic's message.
        message: String,
    },
}

type Result<T> = std::result::Result<T, ReflectError>;

/// One descriptor binding.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Binding {
    /// Descriptor set.
    pub set: u32,
    /// Binding number.
    pub binding: u32,
    /// The block's type name (`inoise_Inputs`, ...).
    pub name: String,
    /// `storage` (the only kind the kernels use) or `uniform`.
    pub kind: String,
    /// No store reaches it.
    pub readonly: bool,
    /// No load reads it.
    pub writeonly: bool,
    /// Type of one element of the block's array member.
    pub element_type: String,
    /// Stride of that array in bytes.
    pub stride: u32,
    /// Element count for a fixed-size array, `null` for a runtime-sized one.
    pub length: Option<u32>,
}

/// One member of the push-constant block.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Member {
    /// Name.
    pub name: String,
    /// Byte offset in the block.
    pub offset: u32,
    /// Type (WGSL-like spelling).
    #[serde(rename = "type")]
    pub ty: String,
    /// Size in bytes.
    pub size: u32,
}

/// The push-constant block.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PushConstants {
    /// Name.
    pub name: String,
    /// Size in bytes.
    pub size: u32,
    /// Members in offset order.
    pub members: Vec<Member>,
}

/// One specialization constant.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpecConstant {
    /// `SpecId`.
    pub id: u16,
    /// Name.
    pub name: String,
    /// Type (WGSL-like spelling).
    #[serde(rename = "type")]
    pub ty: String,
    /// Default value, `null` where it is not a literal.
    pub default: serde_json::Value,
}

/// What the manifest records about a module's interface.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Interface {
    /// Entry point name.
    pub entry_point: String,
    /// Shader stage (`compute`).
    pub stage: String,
    /// Workgroup size (with a specialized x, its default: the `LocalSize` execution mode).
    pub local_size: [u32; 3],
    /// The `SpecId` of the specialization constant that sets `local_size[0]`
    /// (`layout(local_size_x_id = N)`), if one does; it is also listed, as `local_size_x`
    /// whatever the shader calls it, in `specialization_constants`.
    #[serde(default)]
    pub local_size_x_id: Option<u16>,
    /// Bytes of workgroup (`shared`) memory the module declares.
    #[serde(default)]
    pub workgroup_memory: u32,
    /// Descriptor bindings, by set and binding.
    pub bindings: Vec<Binding>,
    /// The push-constant block, if any.
    pub push_constants: Option<PushConstants>,
    /// Specialization constants, by id.
    pub specialization_constants: Vec<SpecConstant>,
}

impl Interface {
    /// Checks that `module`, the interface reflected from a module's words, has the layout this
    /// one records: the entry point, workgroup size and memory, each binding's place, stride,
    /// length and access, the push-constant block's size and members' offsets and types, the
    /// specialization constants' ids, types and defaults. Names are not compared (an optimiser
    /// or a round trip through another language renames them); the first difference is the
    /// error. What runs a module with a recorded interface relies on exactly these.
    pub fn same_layout(&self, module: &Interface) -> std::result::Result<(), String> {
        let differs = |what: &str, recorded: String, found: String| {
            Err(format!("{what}: the record says {recorded}, the module {found}"))
        };
        if (&self.entry_point, &self.stage) != (&module.entry_point, &module.stage) {
            return differs(
                "entry point",
                format!("{} ({})", self.entry_point, self.stage),
                module.entry_point.clone(),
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
            i.bindings.iter().map(|b| (b.set, b.binding, b.kind.clone(), b.readonly, b.stride)).collect()
        };
        // A fixed length recorded where the module's array is runtime-sized is what the host
        // binds (HLSL cannot declare the table buffer's 256 words); the other way round is not.
        let lengths_fit =
            self.bindings.iter().zip(&module.bindings).all(|(r, m)| m.length.is_none() || r.length == m.length);
        if bindings(self) != bindings(module) || !lengths_fit {
            let show = |i: &Interface| {
                format!(
                    "{:?}",
                    i.bindings
                        .iter()
                        .map(|b| (b.set, b.binding, b.kind.clone(), b.readonly, b.stride, b.length))
                        .collect::<Vec<_>>()
                )
            };
            return differs("bindings (set, binding, kind, readonly, stride, length)", show(self), show(module));
        }
        let push = |i: &Interface| {
            i.push_constants
                .as_ref()
                .map(|p| (p.size, p.members.iter().map(|m| (m.offset, m.ty.clone(), m.size)).collect::<Vec<_>>()))
        };
        if push(self) != push(module) {
            return differs("push constants", format!("{:?}", push(self)), format!("{:?}", push(module)));
        }
        let spec = |i: &Interface| -> Vec<_> {
            i.specialization_constants.iter().map(|s| (s.id, s.ty.clone(), s.default.clone())).collect()
        };
        if spec(self) != spec(module) {
            return differs("specialization constants", format!("{:?}", spec(self)), format!("{:?}", spec(module)));
        }
        Ok(())
    }
}

/// Parses SPIR-V with naga's front end. A specialized workgroup size is read as its default
/// (naga 31 cannot validate the `WorkgroupSize` composite of a specialization constant; see
/// [`reflect`]).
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
    let (words, sized) = workgroup::for_naga(&words);
    let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
    let module = naga::front::spv::parse_u8_slice(&bytes, &options).map_err(ReflectError::Parse)?;
    Ok((module, sized.ids))
}

/// Validates a module with push constants allowed.
pub fn validate(module: &Module) -> Result<naga::valid::ModuleInfo> {
    use naga::valid::{Capabilities, ValidationFlags, Validator};
    guarded(|| {
        Validator::new(ValidationFlags::all(), Capabilities::IMMEDIATES).validate(module).map_err(ReflectError::Invalid)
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
        for s in i.specialization_constants.iter_mut().filter(|s| s.id == id) {
            s.name = "local_size_x".into();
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
                    variable: var.name.clone().unwrap_or_else(|| type_name(module, var.ty)),
                })?;
                let (element_type, stride, length) = block_array(module, var.ty)?;
                bindings.push(Binding {
                    set: rb.group,
                    binding: rb.binding,
                    name: type_name(module, var.ty),
                    kind: "storage".into(),
                    readonly: !access.contains(naga::StorageAccess::STORE),
                    writeonly: !access.contains(naga::StorageAccess::LOAD),
                    element_type,
                    stride,
                    length,
                });
            }
            AddressSpace::Immediate => {
                let TypeInner::Struct { members, span } = &module.types[var.ty].inner else {
                    return Err(ReflectError::PushNotStruct { block: type_name(module, var.ty) });
                };
                let members = members
                    .iter()
                    .map(|m| Member {
                        name: m.name.clone().unwrap_or_default(),
                        offset: m.offset,
                        ty: type_name(module, m.ty),
                        size: module.types[m.ty].inner.size(module.to_ctx()),
                    })
                    .collect();
                push_constants = Some(PushConstants { name: type_name(module, var.ty), size: *span, members });
            }
            AddressSpace::Uniform => return Err(ReflectError::Uniform { block: type_name(module, var.ty) }),
            _ => {}
        }
    }
    bindings.sort_by_key(|b| (b.set, b.binding));
    let mut specialization_constants = Vec::new();
    for (_, o) in module.overrides.iter() {
        let id = o.id.ok_or_else(|| ReflectError::SpecWithoutId { name: o.name.clone().unwrap_or_default() })?;
        let default = match o.init.map(|h| &module.global_expressions[h]) {
            Some(naga::Expression::Literal(l)) => literal_json(l),
            _ => serde_json::Value::Null,
        };
        specialization_constants.push(SpecConstant {
            id,
            name: o.name.clone().unwrap_or_default(),
            ty: type_name(module, o.ty),
            default,
        });
    }
    specialization_constants.sort_by_key(|s| s.id);
    Ok(Interface {
        entry_point: ep.name.clone(),
        stage: format!("{:?}", ep.stage).to_lowercase(),
        local_size: ep.workgroup_size,
        local_size_x_id: None,
        workgroup_memory,
        bindings,
        push_constants,
        specialization_constants,
    })
}

/// The array member of a buffer block: element type, stride and fixed length.
fn block_array(module: &Module, ty: naga::Handle<naga::Type>) -> Result<(String, u32, Option<u32>)> {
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
            Ok((type_name(module, *base), *stride, length))
        }
        _ => Err(ReflectError::NotOneArray { block: type_name(module, ty) }),
    }
}

fn literal_json(l: &Literal) -> serde_json::Value {
    match *l {
        Literal::I32(v) => v.into(),
        Literal::U32(v) => v.into(),
        Literal::F32(v) => serde_json::Value::from(v as f64),
        Literal::Bool(v) => v.into(),
        _ => serde_json::Value::Null,
    }
}

/// A WGSL-like spelling of a type: `f32`, `vec4<f32>`, `array<u32, 256>`, or a struct's name.
pub fn type_name(module: &Module, ty: naga::Handle<naga::Type>) -> String {
    let t = &module.types[ty];
    match &t.inner {
        TypeInner::Scalar(s) => scalar_name(*s),
        TypeInner::Vector { size, scalar } => {
            format!("vec{}<{}>", *size as u8, scalar_name(*scalar))
        }
        TypeInner::Array { base, size: ArraySize::Constant(n), .. } => {
            format!("array<{}, {n}>", type_name(module, *base))
        }
        TypeInner::Array { base, .. } => format!("array<{}>", type_name(module, *base)),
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

/// The static interface data `inoise-shaders` generates for an engine, in this model: the
/// same facts the manifest holds (every shipped module is a compute kernel whose bindings are
/// storage buffers, as [`reflect`] requires). `tests/static_data.rs` holds the two equal.
impl From<&inoise_shaders::Module> for Interface {
    fn from(m: &inoise_shaders::Module) -> Interface {
        Interface {
            entry_point: m.entry_point.into(),
            stage: "compute".into(),
            local_size: m.local_size,
            local_size_x_id: m.local_size_x_id,
            workgroup_memory: m.workgroup_memory,
            bindings: m
                .bindings
                .iter()
                .map(|b| Binding {
                    set: b.set,
                    binding: b.binding,
                    name: b.name.into(),
                    kind: b.kind.to_string(),
                    readonly: b.readonly,
                    writeonly: b.writeonly,
                    element_type: b.element_type.to_string(),
                    stride: b.stride,
                    length: b.length,
                })
                .collect(),
            push_constants: m.push_constants.map(|p| PushConstants {
                name: p.name.into(),
                size: p.size,
                members: p
                    .members
                    .iter()
                    .map(|x| Member { name: x.name.into(), offset: x.offset, ty: x.ty.to_string(), size: x.size })
                    .collect(),
            }),
            specialization_constants: m
                .spec_constants
                .iter()
                .map(|c| SpecConstant {
                    id: c.id,
                    name: c.name.into(),
                    ty: c.ty.to_string(),
                    default: match c.default {
                        inoise_shaders::SpecValue::I32(v) => v.into(),
                        inoise_shaders::SpecValue::U32(v) => v.into(),
                        inoise_shaders::SpecValue::F32(v) => serde_json::Value::from(v as f64),
                        inoise_shaders::SpecValue::Bool(v) => v.into(),
                    },
                })
                .collect(),
        }
    }
}
