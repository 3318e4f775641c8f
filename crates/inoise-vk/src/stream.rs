//! Element-wise streaming: run a point kernel over `n` elements in chunks.
//!
//! Chunk buffers (device-local plus staging) are allocated once, sized to
//! respect `maxStorageBufferRange` and `memory_budget`, and reused. Each chunk
//! is one submission: upload copies, dispatch, read-back copies. Workgroups
//! are laid out in 2D when one dimension is not enough; the kernel rebuilds
//! its linear index from `gl_GlobalInvocationID` and `gl_NumWorkGroups.x`.
//! Each chunk binds only its `count` elements of every array: the guard after
//! them (`guard.rs`) starts where the chunk's data ends, also in a last chunk
//! shorter than the buffers, and is checked after every chunk.

use std::time::{Duration, Instant};

use ash::vk;
use gpu_allocator::MemoryLocation;

use crate::buffer::{Buffer, GUARD_BYTES, PRIOR_WRITES, RawBuffer, barrier};
use crate::context::Context;
use crate::dispatch::{SHADER_RW, check_args, check_bounds, record_dispatch, write_set};
use crate::error::{Error, Result};
use crate::guard::{Bound, GuardCheck};
use crate::pipeline::Pipeline;

/// Host data and callbacks for [`Context::run_elementwise`].
pub struct ElementwiseJob<'a> {
    /// Number of elements.
    pub n: u64,
    /// Input arrays with their bytes per element; bound first.
    pub inputs: &'a [(&'a [u8], u32)],
    /// Output arrays with their bytes per element; bound after the inputs.
    pub outputs: &'a mut [(&'a mut [u8], u32)],
    /// Device buffers the caller owns (lookup tables, say), bound as they
    /// are after the outputs for every chunk: not streamed, not chunked, and
    /// not read back, so anything the kernel writes to them stays on the device.
    pub resident_buffers: &'a [&'a Buffer],
    /// Push-constant bytes for a chunk of the given element count.
    pub push: &'a dyn Fn(u32) -> Vec<u8>,
    /// Called after each chunk with (elements done, total).
    pub progress: Option<&'a dyn Fn(u64, u64)>,
}

impl std::fmt::Debug for ElementwiseJob<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ElementwiseJob")
            .field("n", &self.n)
            .field("inputs", &self.inputs.len())
            .field("outputs", &self.outputs.len())
            .field("resident_buffers", &self.resident_buffers.len())
            .finish_non_exhaustive()
    }
}

/// What [`Context::run_elementwise`] did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunStats {
    /// Number of chunks (submissions).
    pub chunks: u64,
    /// Sum of the dispatch times, where timestamps are supported.
    pub gpu_ns_total: Option<f64>,
    /// Wall-clock time of the whole run, allocation included.
    pub wall: Duration,
}

/// Workgroup counts for `count` invocations: x up to the limit, then y.
fn layout_groups(count: u64, local_x: u32, max: [u32; 3]) -> Result<[u32; 3]> {
    let groups = count.div_ceil(u64::from(local_x)).max(1);
    let x = groups.min(u64::from(max[0]));
    let y = groups.div_ceil(x);
    match u32::try_from(y) {
        Ok(y) if y <= max[1] => Ok([x as u32, y, 1]),
        _ => Err(Error::DeviceLimit {
            limit: "maxComputeWorkGroupCount[0] * maxComputeWorkGroupCount[1]",
            what: "workgroups for the elements of one chunk",
            requested: groups,
            max: u64::from(max[0]) * u64::from(max[1]),
        }),
    }
}

/// Largest chunk (in elements) that fits the device limits and the budget.
fn chunk_size(ctx: &Context, n: u64, sizes: &[u32], local_x: u32) -> Result<u64> {
    let limits = &ctx.device_info().limits;
    let per_elem: u64 = sizes.iter().map(|&s| u64::from(s)).sum();
    let budget = ctx.options().memory_budget;
    // Device buffer plus its staging twin for every array.
    let mut chunk = budget.checked_div(2 * per_elem).unwrap_or(u64::MAX);
    // The descriptor covers the trailing guard too.
    let range = u64::from(limits.max_storage_buffer_range).saturating_sub(GUARD_BYTES);
    for &s in sizes {
        chunk = chunk.min(range / u64::from(s));
    }
    let max = limits.max_compute_work_group_count;
    let max_groups = u64::from(max[0]) * u64::from(max[1]);
    chunk = chunk.min(max_groups * u64::from(local_x)).min(u64::from(u32::MAX)).min(n);
    // Whole workgroups per chunk, unless the chunk is the whole job.
    if chunk < n && chunk >= u64::from(local_x) {
        chunk -= chunk % u64::from(local_x);
    }
    if chunk == 0 {
        return Err(Error::MemoryBudget { budget, per_element: 2 * per_elem });
    }
    Ok(chunk)
}

/// A device buffer and its mapped staging twin for one input or output array.
struct Stream {
    device: RawBuffer,
    staging: RawBuffer,
    elem: u64,
}

impl Stream {
    fn new(ctx: &Context, chunk: u64, elem: u32, input: bool) -> Result<Stream> {
        let elem = u64::from(elem);
        let (usage, location, name) = if input {
            (vk::BufferUsageFlags::TRANSFER_SRC, MemoryLocation::CpuToGpu, "input staging")
        } else {
            (vk::BufferUsageFlags::TRANSFER_DST, MemoryLocation::GpuToCpu, "output staging")
        };
        let device_usage = vk::BufferUsageFlags::STORAGE_BUFFER
            | vk::BufferUsageFlags::TRANSFER_SRC
            | vk::BufferUsageFlags::TRANSFER_DST;
        Ok(Stream {
            device: RawBuffer::new(
                &ctx.inner,
                chunk * elem,
                GUARD_BYTES,
                device_usage,
                MemoryLocation::GpuOnly,
                "chunk buffer",
            )?,
            staging: RawBuffer::new(&ctx.inner, chunk * elem, 0, usage, location, name)?,
            elem,
        })
    }

    /// Byte offset and length in the host array of `count` elements from `done`.
    fn span(&self, done: u64, count: u64) -> (usize, usize) {
        // Fits usize: the host array of n * elem bytes exists.
        ((done * self.elem) as usize, (count * self.elem) as usize)
    }
}

/// Check the job against the kernel layout; return the bytes per element
/// of every array, inputs first.
fn check_job(kernel: &Pipeline, job: &ElementwiseJob<'_>) -> Result<Vec<u32>> {
    let layout = &kernel.layout;
    let (inputs, outputs, resident) = (job.inputs.len(), job.outputs.len(), job.resident_buffers.len());
    if inputs + outputs + resident != layout.bindings.len() {
        return Err(Error::JobBindingCount { inputs, outputs, resident, bindings: layout.bindings.len() });
    }
    if let Some((output, b)) = layout.bindings[inputs..inputs + outputs].iter().enumerate().find(|(_, b)| b.readonly) {
        return Err(Error::ReadonlyOutput { output, binding: b.binding });
    }
    if layout.local_size[1] != 1 || layout.local_size[2] != 1 {
        return Err(Error::NotElementwise { local_size: layout.local_size });
    }
    let arrays = job.inputs.iter().map(|(d, s)| ("input", d.len(), *s));
    let arrays = arrays.chain(job.outputs.iter().map(|(d, s)| ("output", d.len(), *s)));
    let mut sizes = Vec::new();
    for (i, (direction, len, element_size)) in arrays.enumerate() {
        let expect = job.n.checked_mul(u64::from(element_size));
        if element_size == 0 || expect != Some(len as u64) {
            let index = if i < inputs { i } else { i - inputs };
            return Err(Error::ArrayLength { direction, index, len, n: job.n, element_size });
        }
        sizes.push(element_size);
    }
    Ok(sizes)
}

/// Record one chunk: upload copies and guard fills, `dispatch`, read-back
/// copies of the outputs and the guards, with the barriers between them.
#[allow(clippy::too_many_arguments, reason = "one call site; the pieces of one command buffer")]
fn record_chunk(
    d: &ash::Device,
    cmd: vk::CommandBuffer,
    count: u64,
    ins: &[Stream],
    outs: &[Stream],
    bound: &[Bound<'_>],
    guards: &GuardCheck,
    dispatch: impl FnOnce(),
) {
    let transfer = |access| (vk::PipelineStageFlags::TRANSFER, access);
    barrier(d, cmd, PRIOR_WRITES, transfer(vk::AccessFlags::TRANSFER_WRITE));
    GuardCheck::record_fill(d, cmd, bound);
    for s in ins {
        let region = [vk::BufferCopy::default().dst_offset(s.device.guard).size(count * s.elem)];
        // SAFETY: recording; both buffers hold at least `count` elements.
        unsafe { d.cmd_copy_buffer(cmd, s.staging.buffer, s.device.buffer, &region) };
    }
    barrier(d, cmd, PRIOR_WRITES, SHADER_RW);
    dispatch();
    let shader_write = (vk::PipelineStageFlags::COMPUTE_SHADER, vk::AccessFlags::SHADER_WRITE);
    barrier(d, cmd, shader_write, transfer(vk::AccessFlags::TRANSFER_READ));
    guards.record_copy(d, cmd, bound);
    for s in outs {
        let region = [vk::BufferCopy::default().src_offset(s.device.guard).size(count * s.elem)];
        // SAFETY: recording; both buffers hold at least `count` elements.
        unsafe { d.cmd_copy_buffer(cmd, s.device.buffer, s.staging.buffer, &region) };
    }
    let host_read = (vk::PipelineStageFlags::HOST, vk::AccessFlags::HOST_READ);
    barrier(d, cmd, transfer(vk::AccessFlags::TRANSFER_WRITE), host_read);
}

impl Context {
    /// Run a point kernel over `job.n` elements, streaming the host arrays
    /// through reused chunk buffers. See [`ElementwiseJob`] for binding order.
    pub fn run_elementwise(&self, kernel: &Pipeline, job: ElementwiseJob<'_>) -> Result<RunStats> {
        let start = Instant::now();
        let n = job.n;
        let sizes = check_job(kernel, &job)?;
        if n == 0 {
            return Ok(RunStats { chunks: 0, gpu_ns_total: None, wall: start.elapsed() });
        }
        let local_x = kernel.layout.local_size[0];
        let chunk = chunk_size(self, n, &sizes, local_x)?;
        let (in_sizes, out_sizes) = sizes.split_at(job.inputs.len());
        let mut ins = in_sizes.iter().map(|&s| Stream::new(self, chunk, s, true)).collect::<Result<Vec<_>>>()?;
        let mut outs = out_sizes.iter().map(|&s| Stream::new(self, chunk, s, false)).collect::<Result<Vec<_>>>()?;

        let max_groups = self.device_info().limits.max_compute_work_group_count;
        let mut guards = GuardCheck::new(&self.inner, kernel.layout.bindings.len())?;
        let (mut done, mut chunks, mut gpu_ns) = (0u64, 0u64, Some(0.0));
        while done < n {
            let count = chunk.min(n - done);
            for (stream, (data, _)) in ins.iter_mut().zip(job.inputs) {
                let (lo, len) = stream.span(done, count);
                stream.staging.mapped()?[..len].copy_from_slice(&data[lo..lo + len]);
            }
            let groups = layout_groups(count, local_x, max_groups)?;
            let push = (job.push)(count as u32);
            let streamed = ins.iter().chain(&outs).map(|s| Bound { raw: &s.device, used: count * s.elem });
            let bound: Vec<Bound<'_>> =
                streamed.chain(job.resident_buffers.iter().map(|b| Bound::whole(&b.raw))).collect();
            check_args(self, kernel, &bound, &push, groups)?;

            let mut sub = self.inner.submitter();
            let query_pool = sub.query_pool;
            sub.run("element-wise chunk", kernel.allowance(), |d, cmd| {
                write_set(d, kernel, &bound);
                record_chunk(d, cmd, count, &ins, &outs, &bound, &guards, || {
                    record_dispatch(d, cmd, query_pool, kernel, &push, groups)
                });
                Ok(())
            })?;
            gpu_ns = match (gpu_ns, sub.elapsed_ns()?) {
                (Some(total), Some(t)) => Some(total + t),
                _ => None,
            };
            // Release the queue before calling back into user code.
            drop(sub);
            check_bounds(self, kernel, &mut guards, &bound)?;
            drop(bound);

            for (stream, (data, _)) in outs.iter_mut().zip(job.outputs.iter_mut()) {
                let (lo, len) = stream.span(done, count);
                data[lo..lo + len].copy_from_slice(&stream.staging.mapped()?[..len]);
            }
            done += count;
            chunks += 1;
            if let Some(p) = job.progress {
                p(done, n);
            }
        }
        Ok(RunStats { chunks, gpu_ns_total: gpu_ns, wall: start.elapsed() })
    }
}

#[cfg(test)]
mod tests {
    use super::layout_groups;

    #[test]
    fn groups_go_2d_past_the_x_limit() {
        let max = [65535, 65535, 65535];
        assert_eq!(layout_groups(100, 64, max).unwrap(), [2, 1, 1]);
        assert_eq!(layout_groups(65535 * 64, 64, max).unwrap(), [65535, 1, 1]);
        assert_eq!(layout_groups(65535 * 64 + 1, 64, max).unwrap(), [65535, 2, 1]);
        assert!(layout_groups(u64::MAX / 2, 1, max).is_err());
    }
}
