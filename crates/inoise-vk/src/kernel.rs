//! Compute kernels: SPIR-V module plus the layout the caller describes.
//!
//! The layout is plain data (no reflection): the caller already has a
//! manifest for its shaders and converts it into a `KernelLayout`. Each
//! kernel owns one descriptor set that every dispatch rewrites; this is safe
//! because dispatches are serialised and waited for under the submit lock.

use std::sync::Arc;

use ash::vk;

use crate::context::{Context, Inner};
use crate::error::{Error, Result, VkContext};

const SPIRV_MAGIC: u32 = 0x0723_0203;

/// One storage-buffer binding of a kernel.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BindingDesc {
    /// Descriptor set; only set 0 is supported.
    pub set: u32,
    /// Binding number inside the set.
    pub binding: u32,
    /// Whether the shader only reads the buffer (documentation for callers;
    /// the descriptor type is the same).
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
    /// `local_size_x/y/z` declared by the shader.
    pub local_size: [u32; 3],
    /// Storage buffers, in the order buffers are passed to dispatch.
    pub bindings: Vec<BindingDesc>,
    /// Size in bytes of the push-constant block (0 for none).
    pub push_constant_size: u32,
    /// Specialization constants the shader declares.
    pub spec_constants: Vec<SpecDesc>,
}

/// A compute pipeline with its layouts and descriptor set. Freed on drop.
pub struct Kernel {
    inner: Arc<Inner>,
    pub(crate) layout: KernelLayout,
    set_layout: vk::DescriptorSetLayout,
    pub(crate) pipeline_layout: vk::PipelineLayout,
    pub(crate) pipeline: vk::Pipeline,
    pool: vk::DescriptorPool,
    pub(crate) set: vk::DescriptorSet,
}

/// Reject what is obviously not a SPIR-V module before the driver sees it.
fn check_spirv(words: &[u32]) -> Result<()> {
    match words.first() {
        None => Err(Error::BadSpirv("no words".into())),
        Some(&w) if w == SPIRV_MAGIC.swap_bytes() => {
            Err(Error::BadSpirv("byte-swapped magic number; the words were read with the wrong endianness".into()))
        }
        Some(&w) if w != SPIRV_MAGIC => {
            Err(Error::BadSpirv(format!("magic number {w:#010x}, expected {SPIRV_MAGIC:#010x}")))
        }
        // The header is five words; anything shorter has no instructions.
        _ if words.len() < 5 => {
            Err(Error::BadSpirv(format!("{} words, a module has at least a 5-word header", words.len())))
        }
        _ => Ok(()),
    }
}

fn check_layout(ctx: &Context, layout: &KernelLayout, spec_values: &[(u32, [u8; 4])]) -> Result<()> {
    let limits = &ctx.device_info().limits;
    let bad = |m: String| Err(Error::Layout(m));
    if layout.entry_point.is_empty() || layout.entry_point.contains('\0') {
        return bad(format!("entry point {:?} is not a valid name", layout.entry_point));
    }
    let ls = layout.local_size;
    let invocations = u64::from(ls[0]) * u64::from(ls[1]) * u64::from(ls[2]);
    if ls.contains(&0)
        || (0..3).any(|i| ls[i] > limits.max_compute_work_group_size[i])
        || invocations > u64::from(limits.max_compute_work_group_invocations)
    {
        return bad(format!(
            "local_size {ls:?} exceeds the device limits {:?} / {} invocations (or is 0)",
            limits.max_compute_work_group_size, limits.max_compute_work_group_invocations
        ));
    }
    for (i, b) in layout.bindings.iter().enumerate() {
        if b.set != 0 {
            return bad(format!("binding {} uses set {}; only set 0 is supported", b.binding, b.set));
        }
        if layout.bindings[..i].iter().any(|o| o.binding == b.binding) {
            return bad(format!("binding {} is listed twice", b.binding));
        }
    }
    let pc = layout.push_constant_size;
    if !pc.is_multiple_of(4) || pc > limits.max_push_constants_size {
        return bad(format!(
            "push_constant_size {pc} must be a multiple of 4 and at most the device limit {}",
            limits.max_push_constants_size
        ));
    }
    if let Some(s) = layout.spec_constants.iter().find(|s| s.size != 4) {
        return bad(format!("spec constant {} has size {}; only 4 is supported", s.id, s.size));
    }
    for (i, (id, _)) in spec_values.iter().enumerate() {
        if !layout.spec_constants.iter().any(|s| s.id == *id) {
            return Err(Error::Argument(format!(
                "spec constant id {id} is not declared in the layout (declared: {:?})",
                layout.spec_constants.iter().map(|s| s.id).collect::<Vec<_>>()
            )));
        }
        if spec_values[..i].iter().any(|(o, _)| o == id) {
            return Err(Error::Argument(format!("spec constant id {id} is given twice")));
        }
    }
    Ok(())
}

impl Kernel {
    /// Build the pipeline for SPIR-V `words` described by `layout`, with
    /// specialization constants `spec_values` (id, 4 bytes); unset ones keep
    /// the shader's defaults.
    pub fn new(ctx: &Context, words: &[u32], layout: &KernelLayout, spec_values: &[(u32, [u8; 4])]) -> Result<Kernel> {
        check_spirv(words)?;
        check_layout(ctx, layout, spec_values)?;
        let inner = &ctx.inner;
        let d = &inner.device.0;
        let mut k = Kernel {
            inner: inner.clone(),
            layout: layout.clone(),
            set_layout: vk::DescriptorSetLayout::null(),
            pipeline_layout: vk::PipelineLayout::null(),
            pipeline: vk::Pipeline::null(),
            pool: vk::DescriptorPool::null(),
            set: vk::DescriptorSet::null(),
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
        let entries: Vec<_> = spec_values
            .iter()
            .enumerate()
            .map(|(i, (id, _))| vk::SpecializationMapEntry::default().constant_id(*id).offset(4 * i as u32).size(4))
            .collect();
        let spec_data: Vec<u8> = spec_values.iter().flat_map(|(_, v)| *v).collect();
        let spec = vk::SpecializationInfo::default().map_entries(&entries).data(&spec_data);
        // Checked in check_layout: no interior NUL.
        let entry = std::ffi::CString::new(layout.entry_point.as_str()).map_err(|e| Error::Layout(e.to_string()))?;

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
            let module = d
                .create_shader_module(&vk::ShaderModuleCreateInfo::default().code(words), None)
                .vk("vkCreateShaderModule")?;
            let stage = vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::COMPUTE)
                .module(module)
                .name(&entry)
                .specialization_info(&spec);
            let info = vk::ComputePipelineCreateInfo::default().stage(stage).layout(k.pipeline_layout);
            let pipeline = d.create_compute_pipelines(vk::PipelineCache::null(), &[info], None);
            // The module is only needed while the pipeline is created.
            d.destroy_shader_module(module, None);
            k.pipeline = pipeline.map_err(|(_, r)| Error::Vk { call: "vkCreateComputePipelines", result: r })?[0];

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

    pub(crate) fn belongs_to(&self, inner: &Arc<Inner>) -> bool {
        Arc::ptr_eq(&self.inner, inner)
    }

    /// The layout this kernel was built with.
    pub fn layout(&self) -> &KernelLayout {
        &self.layout
    }
}

impl std::fmt::Debug for Kernel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Kernel").field("layout", &self.layout).finish_non_exhaustive()
    }
}

impl Drop for Kernel {
    fn drop(&mut self) {
        // Let a timed-out submission that uses this pipeline finish first.
        self.inner.submitter().idle_for_drop();
        let d = &self.inner.device.0;
        // SAFETY: not in use any more; reverse creation order; null handles
        // from partial construction are ignored.
        unsafe {
            d.destroy_descriptor_pool(self.pool, None);
            d.destroy_pipeline(self.pipeline, None);
            d.destroy_pipeline_layout(self.pipeline_layout, None);
            d.destroy_descriptor_set_layout(self.set_layout, None);
        }
    }
}
