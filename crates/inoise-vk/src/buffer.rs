//! Device-local storage buffers and the staged copies in and out of them.
//!
//! Buffers are `GpuOnly`; uploads go through a `CpuToGpu` staging buffer and
//! downloads through a `GpuToCpu` one with `vkCmdCopyBuffer`, which is the
//! path a discrete GPU needs (on lavapipe all memory is one type anyway).
//! Each copy starts with a barrier against all earlier compute and transfer
//! writes, so submissions never need to know about each other.

use std::sync::Arc;

use ash::vk;
use gpu_allocator::MemoryLocation;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};

use crate::context::{Context, Inner};
use crate::error::{Error, Result, VkContext};

/// A `vk::Buffer` with its memory; freed on drop.
pub(crate) struct RawBuffer {
    inner: Arc<Inner>,
    pub(crate) buffer: vk::Buffer,
    allocation: Option<Allocation>,
    pub(crate) size: u64,
}

impl RawBuffer {
    pub(crate) fn new(
        inner: &Arc<Inner>,
        size: u64,
        usage: vk::BufferUsageFlags,
        location: MemoryLocation,
        name: &'static str,
    ) -> Result<Self> {
        if size == 0 {
            return Err(Error::Argument(format!("{name}: buffer size must be at least 1 byte")));
        }
        let d = &inner.device.0;
        let mut raw = RawBuffer { inner: inner.clone(), buffer: vk::Buffer::null(), allocation: None, size };
        // SAFETY: valid device; on error `Drop` releases what was created.
        unsafe {
            raw.buffer = d
                .create_buffer(
                    &vk::BufferCreateInfo::default().size(size).usage(usage).sharing_mode(vk::SharingMode::EXCLUSIVE),
                    None,
                )
                .vk("vkCreateBuffer")?;
            let requirements = d.get_buffer_memory_requirements(raw.buffer);
            let allocation = inner
                .allocator()
                .allocate(&AllocationCreateDesc {
                    name,
                    requirements,
                    location,
                    linear: true,
                    allocation_scheme: AllocationScheme::GpuAllocatorManaged,
                })
                .map_err(|source| Error::Alloc { what: name, source })?;
            let (memory, offset) = (allocation.memory(), allocation.offset());
            raw.allocation = Some(allocation);
            d.bind_buffer_memory(raw.buffer, memory, offset).vk("vkBindBufferMemory")?;
        }
        Ok(raw)
    }

    pub(crate) fn belongs_to(&self, inner: &Arc<Inner>) -> bool {
        Arc::ptr_eq(&self.inner, inner)
    }

    /// The persistently mapped bytes of a host-visible buffer.
    pub(crate) fn mapped(&mut self) -> Result<&mut [u8]> {
        let size = self.size as usize;
        self.allocation
            .as_mut()
            .and_then(|a| a.mapped_slice_mut())
            .map(|s| &mut s[..size])
            .ok_or(Error::Argument("staging buffer is not host-mapped".into()))
    }
}

impl Drop for RawBuffer {
    fn drop(&mut self) {
        // A timed-out submission may still use this buffer: let it finish
        // before freeing. Errors are ignored because drop cannot report them.
        self.inner.submitter().idle_for_drop();
        // SAFETY: the buffer is no longer in use; null handles are ignored.
        unsafe { self.inner.device.0.destroy_buffer(self.buffer, None) };
        if let Some(a) = self.allocation.take() {
            let _ = self.inner.allocator().free(a);
        }
    }
}

/// A device-local storage buffer, bindable to kernels. Freed on drop.
pub struct Buffer {
    pub(crate) raw: RawBuffer,
}

impl Buffer {
    /// Allocate `size` bytes of device-local storage (contents undefined).
    pub fn new(ctx: &Context, size: u64) -> Result<Buffer> {
        let usage = vk::BufferUsageFlags::STORAGE_BUFFER
            | vk::BufferUsageFlags::TRANSFER_SRC
            | vk::BufferUsageFlags::TRANSFER_DST;
        Ok(Buffer { raw: RawBuffer::new(&ctx.inner, size, usage, MemoryLocation::GpuOnly, "storage buffer")? })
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

fn check_range(what: &str, buffer: &Buffer, offset: u64, len: usize) -> Result<()> {
    let end = offset.checked_add(len as u64);
    if len == 0 || end.is_none_or(|e| e > buffer.size()) {
        return Err(Error::Argument(format!(
            "{what} of {len} bytes at offset {offset} does not fit a buffer of {} bytes \
             (length must be at least 1)",
            buffer.size()
        )));
    }
    Ok(())
}

impl Context {
    fn check_own(&self, buffer: &Buffer) -> Result<()> {
        if buffer.raw.belongs_to(&self.inner) {
            Ok(())
        } else {
            Err(Error::Argument("the buffer was created from another context".into()))
        }
    }

    /// Copy `data` into `buffer` at byte `offset`, through a staging buffer.
    pub fn upload(&self, buffer: &Buffer, offset: u64, data: &[u8]) -> Result<()> {
        self.check_own(buffer)?;
        check_range("upload", buffer, offset, data.len())?;
        let mut staging = RawBuffer::new(
            &self.inner,
            data.len() as u64,
            vk::BufferUsageFlags::TRANSFER_SRC,
            MemoryLocation::CpuToGpu,
            "upload staging",
        )?;
        // Host-coherent memory: vkQueueSubmit makes this write visible.
        staging.mapped()?.copy_from_slice(data);
        let region = vk::BufferCopy::default().dst_offset(offset).size(data.len() as u64);
        self.inner.submitter().run("upload", |d, cmd| {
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
            vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuToCpu,
            "download staging",
        )?;
        let region = vk::BufferCopy::default().src_offset(offset).size(out.len() as u64);
        self.inner.submitter().run("download", |d, cmd| {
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
