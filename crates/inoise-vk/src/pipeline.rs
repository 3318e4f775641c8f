//! Compute pipelines: a kernel (a SPIR-V module) made into a pipeline with the layout the
//! caller describes.
//!
//! The layout is plain data the caller supplies, from its shader manifest or
//! from reflection (`inoise_reflect::kernel_layout`); `Pipeline::new` checks it
//! against the device limits, not against the module, whose mismatches the
//! validation layer reports. Each pipeline owns one descriptor set that every
//! dispatch rewrites; this is safe because dispatches are serialised and
//! waited for under the submit lock. Dropping a pipeline never waits: see
//! "Why `Drop` never takes the submit lock" in `context.rs`.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use ash::vk;

use crate::context::{Context, Inner};
use crate::error::{Error, Fault, Result, SpirvDefect, VkContext};

const SPIRV_MAGIC: u32 = 0x0723_0203;

/// One storage-buffer binding of a kernel.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BindingDesc {
    /// Descriptor set; only set 0 is supported.
    pub set: u32,
    /// Binding number inside the set.
    pub binding: u32,
    /// Whether the shader declares the buffer `readonly` (`NonWritable`).
    ///
    /// The descriptor type is the same either way; what it changes is that
    /// [`Context::run_elementwise`](crate::Context::run_elementwise) refuses
    /// to read an output back from a readonly binding
    /// ([`Error::ReadonlyOutput`]), because the kernel cannot have written it
    /// and the result would be whatever the chunk buffer held. `false` is
    /// always safe (naga's reflection, for one, reports read-write unless the
    /// module targets `vulkan1.0`).
    pub readonly: bool,
}

/// One specialization constant the kernel declares.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SpecDesc {
    /// `constant_id` in the shader.
    pub id: u32,
    /// Size in bytes; only 4 (int, uint, float, bool) is supported.
    pub size: u32,
}

/// Plain description of a compute kernel's interface.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct KernelLayout {
    /// Entry point name, usually `main`.
    pub entry_point: String,
    /// `local_size_x/y/z` declared by the shader (with a specialized x, its default).
    pub local_size: [u32; 3],
    /// The specialization constant that sets `local_size_x` (`local_size_x_id` in GLSL), if
    /// one does. A value given for it in `spec_values` is the workgroup size that
    /// [`Pipeline::new`] checks against the device and that dispatches use
    /// ([`Pipeline::layout`] reports it as `local_size`).
    pub local_size_x_id: Option<u32>,
    /// Bytes of workgroup (`shared`) memory the shader declares; checked against
    /// `maxComputeSharedMemorySize` (0 is always safe to give, the driver then decides).
    pub workgroup_memory: u32,
    /// Storage buffers, in the order buffers are passed to dispatch.
    pub bindings: Vec<BindingDesc>,
    /// Size in bytes of the push-constant block (0 for none).
    pub push_constant_size: u32,
    /// Specialization constants the shader declares.
    pub spec_constants: Vec<SpecDesc>,
}

/// A compute pipeline with its layouts and descriptor set. Freed on drop
/// (after the submission, if one that uses it timed out and may still run).
pub struct Pipeline {
    inner: Arc<Inner>,
    pub(crate) layout: KernelLayout,
    /// The module, to trace what GPU-assisted validation reports to a binding.
    pub(crate) words: Vec<u32>,
    set_layout: vk::DescriptorSetLayout,
    pub(crate) pipeline_layout: vk::PipelineLayout,
    pub(crate) pipeline: vk::Pipeline,
    pool: vk::DescriptorPool,
    pub(crate) set: vk::DescriptorSet,
    /// Cleared by the first submission that runs the pipeline, which may
    /// include the driver's compilation (lavapipe compiles at first dispatch).
    not_run_yet: AtomicBool,
}

/// Reject what is obviously not a SPIR-V module before the driver sees it.
fn check_spirv(words: &[u32]) -> Result<()> {
    let defect = match words.first() {
        None => SpirvDefect::Empty,
        Some(&w) if w == SPIRV_MAGIC.swap_bytes() => SpirvDefect::ByteSwapped,
        Some(&w) if w != SPIRV_MAGIC => SpirvDefect::Magic(w),
        // The header is five words; anything shorter has no instructions.
        _ if words.len() < 5 => SpirvDefect::TooShort(words.len()),
        _ => return Ok(()),
    };
    Err(Error::BadSpirv { defect })
}

/// `Err(DeviceLimit)` when `requested` exceeds `max`.
pub(crate) fn within(limit: &'static str, what: &'static str, requested: u64, max: impl Into<u64>) -> Result<()> {
    let max = max.into();
    if requested > max { Err(Error::DeviceLimit { limit, what, requested, max }) } else { Ok(()) }
}

/// `layout` as specialized by `spec_values`: the workgroup size they set.
fn specialized(layout: &KernelLayout, spec_values: &[(u32, [u8; 4])]) -> KernelLayout {
    let mut l = layout.clone();
    if let Some(id) = layout.local_size_x_id
        && let Some((_, v)) = spec_values.iter().find(|(i, _)| *i == id)
    {
        l.local_size[0] = u32::from_le_bytes(*v);
    }
    l
}

fn check_layout(ctx: &Context, layout: &KernelLayout, spec_values: &[(u32, [u8; 4])]) -> Result<()> {
    let limits = &ctx.device_info().limits;
    if layout.entry_point.is_empty() || layout.entry_point.contains('\0') {
        return Err(Error::EntryPointName { name: layout.entry_point.clone() });
    }
    let ls = layout.local_size;
    if ls.contains(&0) {
        return Err(Error::LocalSizeZero { local_size: ls });
    }
    const SIZE: [&str; 3] = ["maxComputeWorkGroupSize[0]", "maxComputeWorkGroupSize[1]", "maxComputeWorkGroupSize[2]"];
    const WHAT: [&str; 3] = ["local_size x", "local_size y", "local_size z"];
    for i in 0..3 {
        within(SIZE[i], WHAT[i], u64::from(ls[i]), limits.max_compute_work_group_size[i])?;
    }
    let invocations = u64::from(ls[0]) * u64::from(ls[1]) * u64::from(ls[2]);
    within(
        "maxComputeWorkGroupInvocations",
        "local_size x*y*z",
        invocations,
        limits.max_compute_work_group_invocations,
    )?;
    for (i, b) in layout.bindings.iter().enumerate() {
        if b.set != 0 {
            return Err(Error::UnsupportedSet { binding: b.binding, set: b.set });
        }
        if layout.bindings[..i].iter().any(|o| o.binding == b.binding) {
            return Err(Error::DuplicateBinding { binding: b.binding });
        }
    }
    let pc = layout.push_constant_size;
    if !pc.is_multiple_of(4) {
        return Err(Error::PushConstantAlignment { size: pc });
    }
    within("maxPushConstantsSize", "push_constant_size", u64::from(pc), limits.max_push_constants_size)?;
    within(
        "maxComputeSharedMemorySize",
        "workgroup (shared) memory in bytes",
        u64::from(layout.workgroup_memory),
        limits.max_compute_shared_memory_size,
    )?;
    if let Some(id) = layout.local_size_x_id
        && !layout.spec_constants.iter().any(|s| s.id == id)
    {
        let declared = layout.spec_constants.iter().map(|s| s.id).collect();
        return Err(Error::UnknownSpecConstant { id, declared });
    }
    if let Some(s) = layout.spec_constants.iter().find(|s| s.size != 4) {
        return Err(Error::SpecConstantSize { id: s.id, size: s.size });
    }
    for (i, (id, _)) in spec_values.iter().enumerate() {
        if !layout.spec_constants.iter().any(|s| s.id == *id) {
            let declared = layout.spec_constants.iter().map(|s| s.id).collect();
            return Err(Error::UnknownSpecConstant { id: *id, declared });
        }
        if spec_values[..i].iter().any(|(o, _)| o == id) {
            return Err(Error::DuplicateSpecConstant { id: *id });
        }
    }
    Ok(())
}

impl Pipeline {
    /// Build the pipeline for SPIR-V `words` described by `layout`, with
    /// specialization constants `spec_values` (id, 4 bytes); unset ones keep
    /// the shader's defaults. A value for the layout's `local_size_x_id` sets the
    /// workgroup size: the limits are checked against it, and it is what dispatches use.
    pub fn new(
        ctx: &Context,
        words: &[u32],
        layout: &KernelLayout,
        spec_values: &[(u32, [u8; 4])],
    ) -> Result<Pipeline> {
        check_spirv(words)?;
        let layout = &specialized(layout, spec_values);
        check_layout(ctx, layout, spec_values)?;
        if let Some(fault) = ctx.fault() {
            return Err(Error::Unusable { what: "pipeline creation", fault });
        }
        let inner = &ctx.inner;
        let d = &inner.device.0;
        let mut k = Pipeline {
            inner: inner.clone(),
            layout: layout.clone(),
            words: words.to_vec(),
            set_layout: vk::DescriptorSetLayout::null(),
            pipeline_layout: vk::PipelineLayout::null(),
            pipeline: vk::Pipeline::null(),
            pool: vk::DescriptorPool::null(),
            set: vk::DescriptorSet::null(),
            not_run_yet: AtomicBool::new(true),
        };
        let bindings: Vec<_> = layout
            .bindings
            .iter()
            .map(|b| {
                vk::DescriptorSetLayoutBinding::default()
                    .binding(b.binding)
                    .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                    .descriptor_count(1)
                    .stage_flags(vk::ShaderStageFlags::COMPUTE)
            })
            .collect();
        let ranges = [vk::PushConstantRange::default()
            .stage_flags(vk::ShaderStageFlags::COMPUTE)
            .size(layout.push_constant_size)];
        let ranges = if layout.push_constant_size > 0 { &ranges[..] } else { &[] };
        // check_layout ruled out interior NULs; map the error anyway.
        let entry = std::ffi::CString::new(layout.entry_point.as_str())
            .map_err(|_| Error::EntryPointName { name: layout.entry_point.clone() })?;

        // SAFETY: valid device; every create-info outlives its call; on error
        // `Drop` destroys what was created (null handles are ignored).
        unsafe {
            k.set_layout = d
                .create_descriptor_set_layout(&vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings), None)
                .vk("vkCreateDescriptorSetLayout")?;
            let set_layouts = [k.set_layout];
            k.pipeline_layout = d
                .create_pipeline_layout(
                    &vk::PipelineLayoutCreateInfo::default().set_layouts(&set_layouts).push_constant_ranges(ranges),
                    None,
                )
                .vk("vkCreatePipelineLayout")?;
            k.pipeline = compile(inner, words.to_vec(), entry, spec_values.to_vec(), k.pipeline_layout)?;

            // A pool of size 0 is invalid, so always reserve one descriptor.
            let sizes = [vk::DescriptorPoolSize::default()
                .ty(vk::DescriptorType::STORAGE_BUFFER)
                .descriptor_count(layout.bindings.len().max(1) as u32)];
            k.pool = d
                .create_descriptor_pool(&vk::DescriptorPoolCreateInfo::default().max_sets(1).pool_sizes(&sizes), None)
                .vk("vkCreateDescriptorPool")?;
            k.set = d
                .allocate_descriptor_sets(
                    &vk::DescriptorSetAllocateInfo::default().descriptor_pool(k.pool).set_layouts(&set_layouts),
                )
                .vk("vkAllocateDescriptorSets")?[0];
        }
        Ok(k)
    }

    /// How much longer than the fence timeout the next submission that runs
    /// this kernel may take: the compile timeout the first time, when the
    /// driver may compile the pipeline then, else nothing.
    pub(crate) fn allowance(&self) -> Duration {
        match self.not_run_yet.swap(false, Ordering::Relaxed) {
            true => self.inner.options.compile_timeout,
            false => Duration::ZERO,
        }
    }

    pub(crate) fn belongs_to(&self, inner: &Arc<Inner>) -> bool {
        Arc::ptr_eq(&self.inner, inner)
    }

    /// The layout this kernel was built with, its `local_size` as specialized.
    pub fn layout(&self) -> &KernelLayout {
        &self.layout
    }
}

/// Creates the shader module and the compute pipeline on a thread of its own and waits for
/// it up to the compile timeout: a driver's compiler may take as long and as much memory as
/// a module makes it (SwiftShader grew to 8 GB in 200 s on a user's loop), and no Vulkan
/// call can be interrupted. Past the timeout the context faults ([`Fault::CompileTimeout`])
/// and the thread is left in the driver.
fn compile(
    inner: &Arc<Inner>,
    words: Vec<u32>,
    entry: std::ffi::CString,
    spec_values: Vec<(u32, [u8; 4])>,
    layout: vk::PipelineLayout,
) -> Result<vk::Pipeline> {
    let d = inner.device.0.clone();
    let build = move || {
        let entries: Vec<_> = spec_values
            .iter()
            .enumerate()
            .map(|(i, (id, _))| vk::SpecializationMapEntry::default().constant_id(*id).offset(4 * i as u32).size(4))
            .collect();
        let spec_data: Vec<u8> = spec_values.iter().flat_map(|(_, v)| *v).collect();
        let spec = vk::SpecializationInfo::default().map_entries(&entries).data(&spec_data);
        // SAFETY: valid device and pipeline layout (a fault leaks both rather than destroy
        // them under this thread); every create-info outlives its call.
        unsafe {
            let module = d
                .create_shader_module(&vk::ShaderModuleCreateInfo::default().code(&words), None)
                .vk("vkCreateShaderModule")?;
            let stage = vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::COMPUTE)
                .module(module)
                .name(&entry)
                .specialization_info(&spec);
            let info = vk::ComputePipelineCreateInfo::default().stage(stage).layout(layout);
            let pipeline = d.create_compute_pipelines(vk::PipelineCache::null(), &[info], None);
            // The module is only needed while the pipeline is created.
            d.destroy_shader_module(module, None);
            pipeline.map(|p| p[0]).map_err(|(_, r)| Error::Vk { call: "vkCreateComputePipelines", result: r })
        }
    };
    let (sent, received) = std::sync::mpsc::channel();
    std::thread::Builder::new()
        .name("inoise-vk compile".into())
        .spawn(move || {
            let _ = sent.send(build());
        })
        .map_err(|_| Error::Vk {
            call: "vkCreateComputePipelines (thread)",
            result: vk::Result::ERROR_OUT_OF_HOST_MEMORY,
        })?;
    let after = inner.options.compile_timeout;
    match received.recv_timeout(after) {
        Ok(pipeline) => pipeline,
        Err(_) => {
            inner.submitter().record(Fault::CompileTimeout { after });
            Err(Error::CompileTimeout { after })
        }
    }
}

impl std::fmt::Debug for Pipeline {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Pipeline").field("layout", &self.layout).finish_non_exhaustive()
    }
}

impl Drop for Pipeline {
    fn drop(&mut self) {
        let (pool, pipeline, pipeline_layout, set_layout) =
            (self.pool, self.pipeline, self.pipeline_layout, self.set_layout);
        // Now, or after a timed-out submission that may still use the pipeline.
        self.inner.destroy_when_unused(move |d, _| {
            // SAFETY: no submission uses these any more
            // (`destroy_when_unused`); reverse creation order; null handles
            // from partial construction are ignored.
            unsafe {
                d.destroy_descriptor_pool(pool, None);
                d.destroy_pipeline(pipeline, None);
                d.destroy_pipeline_layout(pipeline_layout, None);
                d.destroy_descriptor_set_layout(set_layout, None);
            }
        });
    }
}
