//! One kernel dispatch: descriptor update, push constants, timestamps.
//!
//! The recording helpers are shared with the element-wise streamer, which
//! puts copies and a dispatch into one command buffer per chunk. Timestamps
//! are written at `BOTTOM_OF_PIPE` on both sides, so the interval covers
//! exactly the dispatch and not the copies recorded before it.

use ash::vk;

use crate::buffer::{Buffer, PRIOR_WRITES, RawBuffer, barrier};
use crate::context::Context;
use crate::error::{Error, Result};
use crate::kernel::{Kernel, within};

/// Result of [`Context::dispatch`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dispatch {
    /// GPU time of the dispatch in nanoseconds, where timestamps are supported.
    pub gpu_ns: Option<f64>,
}

/// Stage and access of a compute shader reading and writing storage buffers.
pub(crate) const SHADER_RW: (vk::PipelineStageFlags, vk::AccessFlags) = (
    vk::PipelineStageFlags::COMPUTE_SHADER,
    vk::AccessFlags::from_raw(vk::AccessFlags::SHADER_READ.as_raw() | vk::AccessFlags::SHADER_WRITE.as_raw()),
);

/// Check that buffers and push constants match the kernel's layout.
pub(crate) fn check_args(
    ctx: &Context,
    kernel: &Kernel,
    buffers: &[&RawBuffer],
    push: &[u8],
    groups: [u32; 3],
) -> Result<()> {
    let layout = &kernel.layout;
    let limits = &ctx.device_info().limits;
    if !kernel.belongs_to(&ctx.inner) {
        return Err(Error::ForeignObject { what: "kernel" });
    }
    if !buffers.iter().all(|b| b.belongs_to(&ctx.inner)) {
        return Err(Error::ForeignObject { what: "buffer" });
    }
    if buffers.len() != layout.bindings.len() {
        return Err(Error::BufferCount { given: buffers.len(), bindings: layout.bindings.len() });
    }
    for b in buffers {
        within("maxStorageBufferRange", "a bound buffer's size", b.size, limits.max_storage_buffer_range)?;
    }
    if push.len() != layout.push_constant_size as usize {
        return Err(Error::PushConstantSize { given: push.len(), declared: layout.push_constant_size });
    }
    const COUNT: [&str; 3] =
        ["maxComputeWorkGroupCount[0]", "maxComputeWorkGroupCount[1]", "maxComputeWorkGroupCount[2]"];
    const WHAT: [&str; 3] = ["workgroup count x", "workgroup count y", "workgroup count z"];
    for i in 0..3 {
        within(COUNT[i], WHAT[i], u64::from(groups[i]), limits.max_compute_work_group_count[i])?;
    }
    Ok(())
}

/// Point the kernel's descriptor set at `buffers`. Call only with the submit
/// lock held and the previous submission finished.
pub(crate) fn write_set(d: &ash::Device, kernel: &Kernel, buffers: &[&RawBuffer]) {
    let infos: Vec<[vk::DescriptorBufferInfo; 1]> = buffers
        .iter()
        .map(|b| [vk::DescriptorBufferInfo::default().buffer(b.buffer).offset(0).range(b.size)])
        .collect();
    let writes: Vec<_> = kernel
        .layout
        .bindings
        .iter()
        .zip(&infos)
        .map(|(b, info)| {
            vk::WriteDescriptorSet::default()
                .dst_set(kernel.set)
                .dst_binding(b.binding)
                .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                .buffer_info(info)
        })
        .collect();
    // SAFETY: the set is not in use by a pending command buffer (caller).
    unsafe { d.update_descriptor_sets(&writes, &[]) };
}

/// Record bind, push constants and the dispatch between two timestamps.
pub(crate) fn record_dispatch(
    d: &ash::Device,
    cmd: vk::CommandBuffer,
    query_pool: vk::QueryPool,
    kernel: &Kernel,
    push: &[u8],
    groups: [u32; 3],
) {
    let timed = query_pool != vk::QueryPool::null();
    // SAFETY: `cmd` is recording; all handles are alive.
    unsafe {
        if timed {
            d.cmd_reset_query_pool(cmd, query_pool, 0, 2);
            d.cmd_write_timestamp(cmd, vk::PipelineStageFlags::BOTTOM_OF_PIPE, query_pool, 0);
        }
        d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, kernel.pipeline);
        d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::COMPUTE, kernel.pipeline_layout, 0, &[kernel.set], &[]);
        if !push.is_empty() {
            d.cmd_push_constants(cmd, kernel.pipeline_layout, vk::ShaderStageFlags::COMPUTE, 0, push);
        }
        d.cmd_dispatch(cmd, groups[0], groups[1], groups[2]);
        if timed {
            d.cmd_write_timestamp(cmd, vk::PipelineStageFlags::BOTTOM_OF_PIPE, query_pool, 1);
        }
    }
}

impl Context {
    /// Run `kernel` once over `groups` workgroups with `buffers` bound in the
    /// order of `layout.bindings`, and wait for it.
    pub fn dispatch(
        &self,
        kernel: &Kernel,
        buffers: &[&Buffer],
        push_constants: &[u8],
        groups: [u32; 3],
    ) -> Result<Dispatch> {
        let raws: Vec<&RawBuffer> = buffers.iter().map(|b| &b.raw).collect();
        check_args(self, kernel, &raws, push_constants, groups)?;
        let mut sub = self.inner.submitter();
        let query_pool = sub.query_pool;
        sub.run("dispatch", |d, cmd| {
            write_set(d, kernel, &raws);
            barrier(d, cmd, PRIOR_WRITES, SHADER_RW);
            record_dispatch(d, cmd, query_pool, kernel, push_constants, groups);
            Ok(())
        })?;
        let gpu_ns = sub.elapsed_ns()?;
        drop(sub);
        Ok(Dispatch { gpu_ns })
    }
}
