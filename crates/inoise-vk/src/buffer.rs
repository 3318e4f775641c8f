//! Device-local storage buffers and the staged copies in and out of them.
//!
//! Buffers are `GpuOnly`; uploads go through a `CpuToGpu` staging buffer and
//! downloads through a `GpuToCpu` one with `vkCmdCopyBuffer`, which is the
//! path a discrete GPU needs (on lavapipe all memory is one type anyway).
//! Each copy starts with a barrier against all earlier compute and transfer
//! writes, so submissions never need to know about each other. Dropping a
//! buffer never waits: see "Why `Drop` never takes the submit lock" in
//! `context.rs`.
//!
//! Every buffer a kernel can bind has a guard region of [`GUARD_BYTES`] before
//! and after its data, filled with [`GUARD_WORD`] before each dispatch and read
//! back after it (`dispatch.rs`): a write just past either end lands there and
//! is seen. The descriptor starts at the data and covers the guard after it, so
//! a near overrun is an in-range write a robust driver performs rather than
//! drops; what it cannot cover (reads, far accesses) is GPU-assisted
//! validation's job (`ContextOptions::gpu_assisted`).

use std::sync::Arc;

use ash::vk;
use gpu_allocator::MemoryLocation;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};

use crate::context::{self, Context, Inner};
use crate::error::{Error, Result, VkContext};

/// Bytes of guard region before and after the data of every bindable buffer:
/// a multiple of every `minStorageBufferOffsetAlignment` Vulkan allows (at most
/// 256), so the data, where descriptors start, stays aligned.
pub const GUARD_BYTES: u64 = 64 << 10;

/// The word guard regions are filled with: an f32 signalling NaN, which no
/// arithmetic produces (it returns quiet NaNs). A kernel that stores exactly
/// this word in a guard goes unseen.
pub const GUARD_WORD: u32 = 0x7fa5_5aa5;

/// A `vk::Buffer` with its memory; freed on drop.
pub(crate) struct RawBuffer {
    inner: Arc<Inner>,
    /// What the buffer is for, e.g. `upload staging` (for errors).
    name: &'static str,
    pub(crate) buffer: vk::Buffer,
    allocation: Option<Allocation>,
    /// Bytes of data, after the leading guard.
    pub(crate) size: u64,
    /// Bytes of guard region before the data and after it (rounded up to 4
    /// bytes): [`GUARD_BYTES`] for bindable buffers, 0 for staging.
    pub(crate) guard: u64,
}

impl RawBuffer {
    pub(crate) fn new(
        inner: &Arc<Inner>,
        size: u64,
        guard: u64,
        usage: vk::BufferUsageFlags,
        location: MemoryLocation,
        name: &'static str,
    ) -> Result<Self> {
        if size == 0 {
            return Err(Error::ZeroSizedBuffer { what: name });
        }
        let d = &inner.device.0;
        let mut raw =
            RawBuffer { inner: inner.clone(), name, buffer: vk::Buffer::null(), allocation: None, size, guard };
        // Saturating: a size that large fails to allocate, with its size in the error.
        let total = (size.saturating_add(3) / 4 * 4).saturating_add(2 * guard);
        // SAFETY: valid device; on error `Drop` releases what was created.
        unsafe {
            raw.buffer = d
                .create_buffer(
                    &vk::BufferCreateInfo::default().size(total).usage(usage).sharing_mode(vk::SharingMode::EXCLUSIVE),
                    None,
                )
                .vk("vkCreateBuffer")?;
            let requirements = d.get_buffer_memory_requirements(raw.buffer);
            let allocation = inner
                .allocate(&AllocationCreateDesc {
                    name,
                    requirements,
                    location,
                    linear: true,
                    allocation_scheme: AllocationScheme::GpuAllocatorManaged,
                })
                .map_err(|source| Error::Alloc { what: name, size: total, source })?;
            let (memory, offset) = (allocation.memory(), allocation.offset());
            raw.allocation = Some(allocation);
            d.bind_buffer_memory(raw.buffer, memory, offset).vk("vkBindBufferMemory")?;
        }
        Ok(raw)
    }

    pub(crate) fn belongs_to(&self, inner: &Arc<Inner>) -> bool {
        Arc::ptr_eq(&self.inner, inner)
    }

    /// The persistently mapped data bytes of a host-visible buffer.
    pub(crate) fn mapped(&mut self) -> Result<&mut [u8]> {
        let (lo, hi) = (self.guard as usize, (self.guard + self.size) as usize);
        self.allocation
            .as_mut()
            .and_then(|a| a.mapped_slice_mut())
            .map(|s| &mut s[lo..hi])
            .ok_or(Error::NotHostMapped { what: self.name })
    }
}

impl Drop for RawBuffer {
    fn drop(&mut self) {
        let (buffer, allocation) = (self.buffer, self.allocation.take());
        // Now, or after a timed-out submission that may still use the buffer.
        self.inner.destroy_when_unused(move |d, allocator| {
            // SAFETY: no submission uses the buffer any more
            // (`destroy_when_unused`); null handles are ignored.
            unsafe { d.destroy_buffer(buffer, None) };
            if let Some(a) = allocation {
                context::free(allocator, a);
            }
        });
    }
}

/// A device-local storage buffer, bindable to kernels. Freed on drop (after
/// the submission, if one that uses it timed out and may still run).
pub struct Buffer {
    pub(crate) raw: RawBuffer,
}

impl Buffer {
    /// Allocate `size` bytes of device-local storage (contents undefined),
    /// between two guard regions of [`GUARD_BYTES`] (module docs).
    pub fn new(ctx: &Context, size: u64) -> Result<Buffer> {
        let usage = vk::BufferUsageFlags::STORAGE_BUFFER
            | vk::BufferUsageFlags::TRANSFER_SRC
            | vk::BufferUsageFlags::TRANSFER_DST;
        Ok(Buffer {
            raw: RawBuffer::new(&ctx.inner, size, GUARD_BYTES, usage, MemoryLocation::GpuOnly, "storage buffer")?,
        })
    }

    /// Allocate a buffer of `data.len()` bytes and upload `data` into it.
    pub fn from_bytes(ctx: &Context, data: &[u8]) -> Result<Buffer> {
        let b = Buffer::new(ctx, data.len() as u64)?;
        ctx.upload(&b, 0, data)?;
        Ok(b)
    }

    /// Size in bytes.
    pub fn size(&self) -> u64 {
        self.raw.size
    }
}

impl std::fmt::Debug for Buffer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Buffer").field("size", &self.raw.size).finish_non_exhaustive()
    }
}

/// Global memory barrier between two stage/access scopes.
pub(crate) fn barrier(
    d: &ash::Device,
    cmd: vk::CommandBuffer,
    src: (vk::PipelineStageFlags, vk::AccessFlags),
    dst: (vk::PipelineStageFlags, vk::AccessFlags),
) {
    let mb = [vk::MemoryBarrier::default().src_access_mask(src.1).dst_access_mask(dst.1)];
    // SAFETY: `cmd` is in the recording state (called from record closures).
    unsafe {
        d.cmd_pipeline_barrier(cmd, src.0, dst.0, vk::DependencyFlags::empty(), &mb, &[], &[]);
    }
}

/// Everything earlier submissions may have written to a buffer.
pub(crate) const PRIOR_WRITES: (vk::PipelineStageFlags, vk::AccessFlags) = (
    vk::PipelineStageFlags::from_raw(
        vk::PipelineStageFlags::COMPUTE_SHADER.as_raw() | vk::PipelineStageFlags::TRANSFER.as_raw(),
    ),
    vk::AccessFlags::from_raw(vk::AccessFlags::SHADER_WRITE.as_raw() | vk::AccessFlags::TRANSFER_WRITE.as_raw()),
);

fn check_range(op: &'static str, buffer: &Buffer, offset: u64, len: usize) -> Result<()> {
    let end = offset.checked_add(len as u64);
    if len == 0 || end.is_none_or(|e| e > buffer.size()) {
        return Err(Error::CopyRange { op, offset, len, size: buffer.size() });
    }
    Ok(())
}

impl Context {
    fn check_own(&self, buffer: &Buffer) -> Result<()> {
        if buffer.raw.belongs_to(&self.inner) { Ok(()) } else { Err(Error::ForeignObject { what: "buffer" }) }
    }

    /// Copy `data` into `buffer` at byte `offset`, through a staging buffer.
    pub fn upload(&self, buffer: &Buffer, offset: u64, data: &[u8]) -> Result<()> {
        self.check_own(buffer)?;
        check_range("upload", buffer, offset, data.len())?;
        let mut staging = RawBuffer::new(
            &self.inner,
            data.len() as u64,
            0,
            vk::BufferUsageFlags::TRANSFER_SRC,
            MemoryLocation::CpuToGpu,
            "upload staging",
        )?;
        // Host-coherent memory: vkQueueSubmit makes this write visible.
        staging.mapped()?.copy_from_slice(data);
        let region = vk::BufferCopy::default().dst_offset(buffer.raw.guard + offset).size(data.len() as u64);
        // `staging` may drop before or after the submit lock is released:
        // its drop takes no lock that `run` holds (module docs).
        self.inner.run("upload", |d, cmd| {
            barrier(d, cmd, PRIOR_WRITES, (vk::PipelineStageFlags::TRANSFER, vk::AccessFlags::TRANSFER_WRITE));
            // SAFETY: both buffers are alive and the region is in range.
            unsafe { d.cmd_copy_buffer(cmd, staging.buffer, buffer.raw.buffer, &[region]) };
            Ok(())
        })
    }

    /// Copy `out.len()` bytes from `buffer` at byte `offset` into `out`.
    pub fn download(&self, buffer: &Buffer, offset: u64, out: &mut [u8]) -> Result<()> {
        self.check_own(buffer)?;
        check_range("download", buffer, offset, out.len())?;
        let mut staging = RawBuffer::new(
            &self.inner,
            out.len() as u64,
            0,
            vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuToCpu,
            "download staging",
        )?;
        let region = vk::BufferCopy::default().src_offset(buffer.raw.guard + offset).size(out.len() as u64);
        self.inner.run("download", |d, cmd| {
            barrier(d, cmd, PRIOR_WRITES, (vk::PipelineStageFlags::TRANSFER, vk::AccessFlags::TRANSFER_READ));
            // SAFETY: both buffers are alive and the region is in range.
            unsafe { d.cmd_copy_buffer(cmd, buffer.raw.buffer, staging.buffer, &[region]) };
            barrier(
                d,
                cmd,
                (vk::PipelineStageFlags::TRANSFER, vk::AccessFlags::TRANSFER_WRITE),
                (vk::PipelineStageFlags::HOST, vk::AccessFlags::HOST_READ),
            );
            Ok(())
        })?;
        out.copy_from_slice(staging.mapped()?);
        Ok(())
    }
}
