//! One kernel dispatch: descriptor update, push constants, timestamps.
//!
//! The recording helpers are shared with the element-wise streamer, which
//! puts copies and a dispatch into one command buffer per chunk. Timestamps
//! are written at `BOTTOM_OF_PIPE` on both sides, so the interval covers
//! exactly the dispatch and not the copies recorded before it.

use ash::vk;

use crate::buffer::{Buffer, PRIOR_WRITES, barrier};
use crate::context::Context;
use crate::error::{Error, Result};
use crate::guard::{Bound, GuardCheck, gpu_assisted_finding};
use crate::pipeline::{Pipeline, within};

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

/// Transfer writes (copies, fills).
pub(crate) const TRANSFER_WRITE: (vk::PipelineStageFlags, vk::AccessFlags) =
    (vk::PipelineStageFlags::TRANSFER, vk::AccessFlags::TRANSFER_WRITE);

/// Transfer reads (copies out of a buffer).
pub(crate) const TRANSFER_READ: (vk::PipelineStageFlags, vk::AccessFlags) =
    (vk::PipelineStageFlags::TRANSFER, vk::AccessFlags::TRANSFER_READ);

/// The host reading mapped memory.
pub(crate) const HOST_READ: (vk::PipelineStageFlags, vk::AccessFlags) =
    (vk::PipelineStageFlags::HOST, vk::AccessFlags::HOST_READ);

/// Check that buffers and push constants match the kernel's layout.
pub(crate) fn check_args(
    ctx: &Context,
    kernel: &Pipeline,
    buffers: &[Bound<'_>],
    push: &[u8],
    groups: [u32; 3],
) -> Result<()> {
    let layout = &kernel.layout;
    let limits = &ctx.device_info().limits;
    if !kernel.belongs_to(&ctx.inner) {
        return Err(Error::ForeignObject { what: "kernel" });
    }
    if !buffers.iter().all(|b| b.raw.belongs_to(&ctx.inner)) {
        return Err(Error::ForeignObject { what: "buffer" });
    }
    if buffers.len() != layout.bindings.len() {
        return Err(Error::BufferCount { given: buffers.len(), bindings: layout.bindings.len() });
    }
    for b in buffers {
        // The descriptor covers the trailing guard too.
        let range = b.descriptor().1;
        within(
            "maxStorageBufferRange",
            "a bound buffer's size plus its guard",
            range,
            limits.max_storage_buffer_range,
        )?;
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
pub(crate) fn write_set(d: &ash::Device, kernel: &Pipeline, buffers: &[Bound<'_>]) {
    let infos: Vec<[vk::DescriptorBufferInfo; 1]> = buffers
        .iter()
        .map(|b| {
            let (offset, range) = b.descriptor();
            [vk::DescriptorBufferInfo::default().buffer(b.raw.buffer).offset(offset).range(range)]
        })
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
    kernel: &Pipeline,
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

/// After a submission: an out-of-bounds access the guards or GPU-assisted
/// validation saw, as [`Error::OutOfBounds`].
pub(crate) fn check_bounds(
    ctx: &Context,
    kernel: &Pipeline,
    guards: &mut GuardCheck,
    bound: &[Bound<'_>],
) -> Result<()> {
    let bindings: Vec<u32> = kernel.layout.bindings.iter().map(|b| b.binding).collect();
    if ctx.options().gpu_assisted {
        // GPU-assisted validation reports in vkQueueSubmit, which waits for the work.
        let mut messages =
            ctx.inner.instance.messages.findings.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        gpu_assisted_finding(&mut messages, &kernel.words, bound, &bindings)?;
    }
    guards.verify(bound, &bindings)
}

impl Context {
    /// Run `kernel` once over `groups` workgroups with `buffers` bound in the
    /// order of `layout.bindings`, and wait for it. A guard region that changed,
    /// or an access GPU-assisted validation saw, is [`Error::OutOfBounds`].
    pub fn dispatch(
        &self,
        kernel: &Pipeline,
        buffers: &[&Buffer],
        push_constants: &[u8],
        groups: [u32; 3],
    ) -> Result<Dispatch> {
        let bound: Vec<Bound<'_>> = buffers.iter().map(|b| Bound::whole(&b.raw)).collect();
        check_args(self, kernel, &bound, push_constants, groups)?;
        let mut guards = GuardCheck::new(&self.inner, bound.len())?;
        let mut sub = self.inner.submitter();
        let query_pool = sub.query_pool;
        sub.run("dispatch", kernel.allowance(), |d, cmd| {
            write_set(d, kernel, &bound);
            barrier(d, cmd, PRIOR_WRITES, TRANSFER_WRITE);
            GuardCheck::record_fill(d, cmd, &bound);
            barrier(d, cmd, PRIOR_WRITES, SHADER_RW);
            record_dispatch(d, cmd, query_pool, kernel, push_constants, groups);
            barrier(d, cmd, SHADER_RW, TRANSFER_READ);
            guards.record_copy(d, cmd, &bound);
            barrier(d, cmd, TRANSFER_WRITE, HOST_READ);
            Ok(())
        })?;
        let gpu_ns = sub.elapsed_ns()?;
        drop(sub);
        check_bounds(self, kernel, &mut guards, &bound)?;
        Ok(Dispatch { gpu_ns })
    }
}
