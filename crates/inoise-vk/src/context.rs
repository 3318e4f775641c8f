//! The `Context`: instance, one device, one compute queue, the allocator.
//!
//! All GPU work goes through one command buffer and one fence behind a mutex
//! (the submit lock): every operation records, submits and waits (with a
//! timeout) before returning, which keeps synchronisation trivial and is
//! plenty for batch compute. Vulkan objects live in `Inner`, shared by `Arc`
//! with buffers and kernels, and its field order is the reverse of creation
//! order.
//!
//! # Why `Drop` never takes the submit lock
//!
//! Vulkan forbids destroying a buffer, pipeline or descriptor pool while a
//! submission that uses it is still executing (e.g.
//! `VUID-vkDestroyBuffer-buffer-00922`), but `vkDestroy*` needs external
//! synchronisation of the destroyed object only, not of the queue. A
//! `Buffer` or `Pipeline` drops only when nothing borrows it, so no submission
//! can start using it meanwhile; the one that may still use it is an earlier
//! submission whose fence wait timed out ([`Error::Timeout`]). The submitter
//! publishes "a submission may be in flight" in an atomic flag, set after
//! `vkQueueSubmit` and cleared after a successful fence wait. A drop reads
//! it: clear, the object is destroyed at once; set, its handles go over a
//! channel to the submitter, which destroys them after its next successful
//! wait. So a drop never waits for the GPU or the queue, any thread may drop
//! while another submits, and the order in which a submit guard and a staging
//! buffer drop does not matter. The only lock a drop takes is the allocator's
//! (gpu-allocator frees through `&mut Allocator`); it is a leaf lock, held
//! around single gpu-allocator calls and never while taking another lock or
//! running caller code, so it cannot deadlock. Lock order: submit, then
//! allocator.
//!
//! # Why a fault leaks the context
//!
//! A timed-out fence wait, `VK_ERROR_DEVICE_LOST` or a failed wait is a
//! [`Fault`]: the submission may still be running, and waiting for it
//! (`vkWaitForFences` without a limit, `vkDeviceWaitIdle`, or the waits that
//! destroying the device implies) lasts as long as it runs, which for a
//! kernel that never ends is forever.
//! So after a fault the submitter refuses new work ([`Error::Unusable`]), the
//! flag stays set (drops hand everything to the channel, which is never
//! drained), and `Inner::drop` waits for nothing and destroys nothing: the
//! fence, command pool, pipelines, buffers, memory, device and instance are
//! all leaked, because destroying an object a running submission uses, or the
//! device under it, is undefined behaviour (the driver may crash or block).
//! The memory returns to the system when the process exits; a long-lived
//! program that wants to go on opens a new context. The process must then end
//! through [`exit`], not by returning from `main`: the C runtime's exit
//! handlers would run while the driver's threads still run (or compile) the
//! work, and lavapipe's handler joins its threads while LLVM's state is torn
//! down under them (SIGSEGV at exit). `_exit` ends every thread at once
//! (inoise-cli's `tests/exits.rs` counts signals over many such exits, and
//! `tests/compute.rs` drops a faulted context under a hang guard).
//!
//! A pipeline whose creation does not return within the compile timeout is a
//! fault too ([`Fault::CompileTimeout`]): the driver is still compiling in the
//! thread that called it, which is left there.

use std::mem::ManuallyDrop;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, Sender};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::time::Duration;

use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, Allocator, AllocatorCreateDesc};

use crate::device::{self, DeviceInfo, DeviceSelector};
use crate::error::{Error, Fault, Result, VkContext};
use crate::instance::{InstanceGuard, ValidationMessage};

/// Set for good once any context of this process faulted: its driver may still be running
/// (or compiling) work in threads of its own, which [`exit`] must not tear down.
static WORK_LEFT_IN_DRIVER: AtomicBool = AtomicBool::new(false);

/// Whether a context of this process faulted ([`Context::fault`]), so that driver threads
/// may still be running its work: then the process must end through [`exit`].
pub fn driver_work_left() -> bool {
    WORK_LEFT_IN_DRIVER.load(Ordering::Acquire)
}

/// Ends the process with `code`, after flushing standard output and error.
///
/// Returning from `main` (or `std::process::exit`) runs the C runtime's exit handlers and
/// the libraries' destructors. After a fault a driver thread may still be running or
/// compiling the work of the leaked context, and those handlers tear down what it uses:
/// Mesa's lavapipe joins its queue threads while LLVM compiles in one of them, and the
/// process ended by SIGSEGV after its last line (most runs with a cold shader cache and two
/// CPU-bound processes beside it). So where [`driver_work_left`], the process ends with
/// `_exit`, which runs no handler and ends every thread at once; otherwise it exits as usual.
pub fn exit(code: i32) -> ! {
    use std::io::Write as _;
    let _ = std::io::stdout().flush();
    let _ = std::io::stderr().flush();
    #[cfg(unix)]
    if driver_work_left() {
        // SAFETY: `_exit` only ends the process; the standard streams were flushed above.
        unsafe { libc::_exit(code) }
    }
    std::process::exit(code)
}

/// Destroys Vulkan objects once no submission uses them (see the module docs).
pub(crate) type Destroy = Box<dyn FnOnce(&ash::Device, &Mutex<Allocator>) + Send>;

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // Both mutexes guard state a panic cannot leave half-updated in a way
    // that matters: every `run` starts by waiting on the fence, and
    // gpu-allocator's calls do not unwind halfway through a block list.
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// How to open a [`Context`].
#[derive(Clone, Debug)]
pub struct ContextOptions {
    /// Enable `VK_LAYER_KHRONOS_validation` and collect its messages.
    pub validation: bool,
    /// With `validation`, also the layer's GPU-assisted mode
    /// (`VK_EXT_validation_features`): shaders are instrumented, and an access
    /// outside a descriptor's range (reads and far writes, which guard regions
    /// cannot see) is [`Error::OutOfBounds`]. Many times slower; ignored
    /// without `validation`.
    pub gpu_assisted: bool,
    /// Which physical device to use.
    pub device: DeviceSelector,
    /// How long to wait for any one submission before [`Error::Timeout`],
    /// after which the context runs nothing more (see [`Context::fault`]).
    pub fence_timeout: Duration,
    /// How long pipeline creation may take before [`Error::CompileTimeout`] (the
    /// context then runs nothing more, as after a fence timeout). A driver may
    /// also compile at the first dispatch of a pipeline (lavapipe does), so the
    /// first submission that runs a new [`Pipeline`](crate::Pipeline) is waited
    /// for up to `compile_timeout + fence_timeout`.
    pub compile_timeout: Duration,
    /// Enable the `robustBufferAccess` feature (every Vulkan device has it): an
    /// access outside a descriptor's range then reads zeros or values of the
    /// buffer and writes nothing outside it, instead of being undefined
    /// behaviour (a far read crashed SwiftShader). Ignored with `gpu_assisted`,
    /// whose bounds checks skip robust accesses.
    pub robust_buffer_access: bool,
    /// Upper bound, in bytes, for the chunk buffers of
    /// [`Context::run_elementwise`] (device plus staging memory).
    pub memory_budget: u64,
}

impl Default for ContextOptions {
    fn default() -> Self {
        ContextOptions {
            validation: false,
            gpu_assisted: false,
            device: DeviceSelector::Default,
            fence_timeout: Duration::from_secs(60),
            compile_timeout: Duration::from_secs(300),
            robust_buffer_access: false,
            memory_budget: 256 << 20,
        }
    }
}

/// Destroys the logical device last among device-level objects.
pub(crate) struct DeviceGuard(pub(crate) ash::Device);

impl Drop for DeviceGuard {
    fn drop(&mut self) {
        // SAFETY: all children were destroyed first (field order of `Inner`).
        // This runs only when no fault happened (`Inner::drop` leaks the
        // device otherwise), so nothing is in flight and the wait is at once.
        unsafe {
            // Ignoring the result: nothing useful can be done in drop.
            let _ = self.0.device_wait_idle();
            crate::loader::destroy_device(&self.0);
        }
    }
}

/// The one command buffer, fence and timestamp pool, used under a mutex.
pub(crate) struct Submitter {
    device: ash::Device,
    queue: vk::Queue,
    pool: vk::CommandPool,
    cmd: vk::CommandBuffer,
    fence: vk::Fence,
    /// Whether a submission may still be running: set after a successful
    /// submit, cleared by a successful wait. Written only under the submit
    /// lock; read without it by drops (module docs). Set only while a `run`
    /// waits, or for good after a fault.
    pending: Arc<AtomicBool>,
    /// Set once a wait timed out or failed, or the device was lost: from
    /// then on nothing is submitted or waited for (module docs).
    fault: Option<Fault>,
    /// Destructors that drops handed over while `pending` was set.
    retired: Receiver<Destroy>,
    allocator: Arc<Mutex<Allocator>>,
    /// Two timestamp queries, present when the queue supports timestamps.
    pub(crate) query_pool: vk::QueryPool,
    timeout: Duration,
    /// `vkQueueSubmit` itself may wait for the work: GPU-assisted validation reads its
    /// results back inside the submit, where no fence timeout applies. The submit then
    /// runs on a thread of its own, waited for with the fence timeout ([`Submitter::run`]).
    submit_waits: bool,
    timestamp_mask: u64,
    timestamp_period: f64,
}

impl Submitter {
    /// The submitter, and the sending end of its channel for retired objects.
    fn new(
        device: &ash::Device,
        queue: vk::Queue,
        family: u32,
        info: &DeviceInfo,
        timeout: Duration,
        submit_waits: bool,
        allocator: Arc<Mutex<Allocator>>,
    ) -> Result<(Self, Sender<Destroy>)> {
        let bits = info.timestamp_valid_bits;
        let (retire, retired) = std::sync::mpsc::channel();
        let mut s = Submitter {
            device: device.clone(),
            queue,
            pool: vk::CommandPool::null(),
            cmd: vk::CommandBuffer::null(),
            fence: vk::Fence::null(),
            pending: Arc::default(),
            fault: None,
            retired,
            allocator,
            query_pool: vk::QueryPool::null(),
            timeout,
            submit_waits,
            timestamp_mask: if bits >= 64 { u64::MAX } else { (1u64 << bits) - 1 },
            timestamp_period: f64::from(info.limits.timestamp_period),
        };
        // SAFETY: valid device; on error `Drop` destroys what was created.
        unsafe {
            s.pool = device
                .create_command_pool(
                    &vk::CommandPoolCreateInfo::default()
                        .queue_family_index(family)
                        .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER),
                    None,
                )
                .vk("vkCreateCommandPool")?;
            s.cmd = device
                .allocate_command_buffers(
                    &vk::CommandBufferAllocateInfo::default()
                        .command_pool(s.pool)
                        .level(vk::CommandBufferLevel::PRIMARY)
                        .command_buffer_count(1),
                )
                .vk("vkAllocateCommandBuffers")?[0];
            s.fence = device.create_fence(&vk::FenceCreateInfo::default(), None).vk("vkCreateFence")?;
            if info.timestamp_supported {
                s.query_pool = device
                    .create_query_pool(
                        &vk::QueryPoolCreateInfo::default().query_type(vk::QueryType::TIMESTAMP).query_count(2),
                        None,
                    )
                    .vk("vkCreateQueryPool")?;
            }
        }
        Ok((s, retire))
    }

    /// Record a fault: from now on nothing is submitted or waited for, drops
    /// hand their objects over for good, and the process must end through
    /// [`exit`] (driver threads may still run the work).
    pub(crate) fn record(&mut self, fault: Fault) {
        self.pending.store(true, Ordering::Release);
        WORK_LEFT_IN_DRIVER.store(true, Ordering::Release);
        self.fault = Some(fault);
    }

    /// Wait for the submitted work, if any, up to the fence timeout plus
    /// `allowance`; once nothing is in flight, clear `pending` and destroy what
    /// drops handed over meanwhile. A timeout or failure records the fault and
    /// leaves `pending` set for good.
    fn wait(&mut self, what: &'static str, allowance: Duration) -> Result<()> {
        if self.pending.load(Ordering::Relaxed) {
            let ns = u64::try_from(self.timeout.saturating_add(allowance).as_nanos()).unwrap_or(u64::MAX);
            // SAFETY: valid fence.
            match unsafe { self.device.wait_for_fences(&[self.fence], true, ns) } {
                // Release: a drop that reads `false` sees the work finished.
                Ok(()) => self.pending.store(false, Ordering::Release),
                Err(vk::Result::TIMEOUT) => {
                    let after = self.timeout;
                    self.record(Fault::Timeout { what, after, allowance });
                    return Err(Error::Timeout { what, after, allowance });
                }
                Err(r) => return Err(self.failed("vkWaitForFences", r, true)),
            }
        }
        self.destroy_retired();
        Ok(())
    }

    /// Record what a failed call means for the context: a lost device is a
    /// fault whatever the call, any failure of a wait is one too (whether
    /// the work still runs is unknown); other failures leave nothing behind.
    fn failed(&mut self, call: &'static str, result: vk::Result, waiting: bool) -> Error {
        match result {
            vk::Result::ERROR_DEVICE_LOST => {
                self.record(Fault::DeviceLost { call });
                Error::DeviceLost { call }
            }
            result => {
                if waiting {
                    self.record(Fault::WaitFailed { result });
                }
                Error::Vk { call, result }
            }
        }
    }

    /// Run the destructors drops handed over. Call only when nothing is in
    /// flight: every submission they could refer to was made before their
    /// drop, and the one fence has signalled since.
    fn destroy_retired(&mut self) {
        for destroy in self.retired.try_iter() {
            destroy(&self.device, &self.allocator);
        }
    }

    /// Record with `record`, submit, and wait for completion, up to the fence
    /// timeout plus `allowance` (the compile timeout, where the work runs a
    /// pipeline for the first time). After a fault, refuse at once
    /// ([`Error::Unusable`]).
    pub(crate) fn run(
        &mut self,
        what: &'static str,
        allowance: Duration,
        record: impl FnOnce(&ash::Device, vk::CommandBuffer) -> Result<()>,
    ) -> Result<()> {
        if let Some(fault) = self.fault {
            return Err(Error::Unusable { what, fault });
        }
        // Without a fault nothing is in flight (every run waited for its
        // fence): this only destroys what drops retired meanwhile.
        self.wait(what, Duration::ZERO)?;
        let (d, cmd) = (self.device.clone(), self.cmd);
        // SAFETY: the command buffer is not pending (no fault: its last
        // submission's fence signalled).
        let submitted = unsafe {
            (|| {
                d.reset_command_buffer(cmd, vk::CommandBufferResetFlags::empty()).vk("vkResetCommandBuffer")?;
                d.begin_command_buffer(
                    cmd,
                    &vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT),
                )
                .vk("vkBeginCommandBuffer")?;
                record(&d, cmd)?;
                d.end_command_buffer(cmd).vk("vkEndCommandBuffer")?;
                d.reset_fences(&[self.fence]).vk("vkResetFences")
            })()
        };
        match submitted.and_then(|()| self.submit(what, allowance)) {
            Ok(()) => {}
            Err(Error::Vk { call, result }) => return Err(self.failed(call, result, false)),
            Err(e) => return Err(e),
        }
        // Only a successful submit can leave work in flight; a failed one
        // must not make every later call wait for a fence that never signals.
        self.pending.store(true, Ordering::Release);
        self.wait(what, allowance)
    }

    /// Submit the recorded command buffer with the fence. Where the submit itself may wait
    /// for the work ([`Submitter::submit_waits`]), it runs on a thread of its own: past the
    /// fence timeout the work is taken to be still running, the fault recorded, and the
    /// thread left where it is (blocked in the driver or the layer until the process ends;
    /// with the fault set, nothing else uses the queue, and dropping the context waits for
    /// nothing: module docs).
    fn submit(&mut self, what: &'static str, allowance: Duration) -> Result<()> {
        let (d, queue, cmd, fence) = (self.device.clone(), self.queue, self.cmd, self.fence);
        // SAFETY: the command buffer is recorded and not pending; the fence is unsignalled;
        // the queue is used by this submitter alone, under the submit lock (or, after a
        // timeout below, by nobody: the fault refuses every later run).
        let submit = move || unsafe {
            let cmds = [cmd];
            d.queue_submit(queue, &[vk::SubmitInfo::default().command_buffers(&cmds)], fence)
        };
        if !self.submit_waits {
            return submit().vk("vkQueueSubmit");
        }
        let (sent, received) = std::sync::mpsc::channel();
        std::thread::Builder::new()
            .name("inoise-vk submit".into())
            .spawn(move || {
                let _ = sent.send(submit());
            })
            .map_err(|_| Error::Vk { call: "vkQueueSubmit (thread)", result: vk::Result::ERROR_OUT_OF_HOST_MEMORY })?;
        let after = self.timeout;
        match received.recv_timeout(after.saturating_add(allowance)) {
            Ok(r) => r.vk("vkQueueSubmit"),
            Err(_) => {
                self.record(Fault::Timeout { what, after, allowance });
                Err(Error::Timeout { what, after, allowance })
            }
        }
    }

    /// Nanoseconds between the two timestamps of the last submission.
    pub(crate) fn elapsed_ns(&self) -> Result<Option<f64>> {
        if self.query_pool == vk::QueryPool::null() {
            return Ok(None);
        }
        let mut t = [0u64; 2];
        // SAFETY: both queries were written by the completed submission.
        unsafe {
            self.device
                .get_query_pool_results(self.query_pool, 0, &mut t, vk::QueryResultFlags::TYPE_64)
                .vk("vkGetQueryPoolResults")?;
        }
        let ticks = t[1].wrapping_sub(t[0]) & self.timestamp_mask;
        Ok(Some(ticks as f64 * self.timestamp_period))
    }
}

impl Drop for Submitter {
    fn drop(&mut self) {
        // SAFETY: this runs only without a fault (`Inner::drop`) or during
        // construction, so no submission is in flight; null handles (partial
        // construction) are ignored by Vulkan.
        unsafe {
            self.device.destroy_query_pool(self.query_pool, None);
            self.device.destroy_fence(self.fence, None);
            // Destroying the pool frees its command buffer.
            self.device.destroy_command_pool(self.pool, None);
        }
    }
}

/// Shared Vulkan state. `Inner::drop` drops the Vulkan fields top to bottom
/// (reverse creation order), or leaks them all after a fault (module docs).
pub(crate) struct Inner {
    pub(crate) submit: ManuallyDrop<Mutex<Submitter>>,
    /// The submitter's `pending` flag, for drops.
    pub(crate) pending: Arc<AtomicBool>,
    /// Where drops send destructors while `pending` is set.
    retire: Sender<Destroy>,
    /// Shared with the submitter, which frees retired buffers; this is the
    /// last reference once the submitter has dropped, so the allocator frees
    /// its memory blocks after the submitter and before the device.
    allocator: ManuallyDrop<Arc<Mutex<Allocator>>>,
    pub(crate) device: ManuallyDrop<DeviceGuard>,
    pub(crate) instance: ManuallyDrop<InstanceGuard>,
    pub(crate) info: DeviceInfo,
    pub(crate) options: ContextOptions,
}

impl Inner {
    /// The submit lock.
    pub(crate) fn submitter(&self) -> MutexGuard<'_, Submitter> {
        lock(&self.submit)
    }

    /// Record with `record`, submit and wait, under the submit lock, which is
    /// released before this returns.
    pub(crate) fn run(
        &self,
        what: &'static str,
        record: impl FnOnce(&ash::Device, vk::CommandBuffer) -> Result<()>,
    ) -> Result<()> {
        let mut submitter = self.submitter();
        submitter.run(what, Duration::ZERO, record)
    }

    /// What the allocator holds, for tests.
    #[cfg(test)]
    pub(crate) fn allocate_report(&self) -> gpu_allocator::AllocatorReport {
        lock(&self.allocator).generate_report()
    }

    /// Allocate memory; the allocator lock is held for this call only.
    pub(crate) fn allocate(
        &self,
        desc: &AllocationCreateDesc<'_>,
    ) -> std::result::Result<Allocation, gpu_allocator::AllocationError> {
        let mut allocator = lock(&self.allocator);
        allocator.allocate(desc)
    }

    /// For `Drop`: run `destroy` now if no submission is in flight, else hand
    /// it to the submitter for after its next successful wait. Never blocks
    /// on the GPU or the submit lock (module docs).
    pub(crate) fn destroy_when_unused(&self, destroy: impl FnOnce(&ash::Device, &Mutex<Allocator>) + Send + 'static) {
        // Acquire: pairs with the submitter's Release stores, so `false`
        // means every earlier submission has finished.
        if self.pending.load(Ordering::Acquire) {
            // The receiver lives in this `Inner`, so sending cannot fail; if
            // it did, leaking the handles would be the safe outcome.
            let _ = self.retire.send(Box::new(destroy));
        } else {
            destroy(&self.device.0, &self.allocator);
        }
    }
}

/// Free an allocation, for destructors (errors cannot be reported from drop).
pub(crate) fn free(allocator: &Mutex<Allocator>, allocation: Allocation) {
    let _ = lock(allocator).free(allocation);
}

impl Drop for Inner {
    fn drop(&mut self) {
        // No buffer or kernel is alive (they hold this Arc) and `&mut self`
        // makes the queue ours.
        let submitter = self.submit.get_mut().unwrap_or_else(PoisonError::into_inner);
        if submitter.fault.is_some() {
            // A submission may still be running: leak every Vulkan object
            // rather than wait for it or destroy what it uses (module docs).
            // The debug messenger stays too, and with it the message sink
            // its callback points at, in case a driver thread still reports.
            return;
        }
        // No fault: nothing is in flight, so what was retired can go, then
        // the rest in reverse creation order.
        submitter.destroy_retired();
        // SAFETY: each field is dropped once, here, and not used afterwards.
        unsafe {
            ManuallyDrop::drop(&mut self.submit);
            ManuallyDrop::drop(&mut self.allocator);
            ManuallyDrop::drop(&mut self.device);
            ManuallyDrop::drop(&mut self.instance);
        }
    }
}

/// An open Vulkan device ready for compute work. Cheap to share by reference;
/// buffers and kernels keep the device alive on their own.
pub struct Context {
    pub(crate) inner: Arc<Inner>,
}

impl std::fmt::Debug for Context {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Context")
            .field("device", &self.inner.info.name)
            .field("options", &self.inner.options)
            .finish_non_exhaustive()
    }
}

impl Context {
    /// Load Vulkan, open the selected device and set up the compute queue.
    /// Under a limited address space, an environmental failure is
    /// [`Error::AddressSpace`], naming the limit.
    pub fn new(options: &ContextOptions) -> Result<Context> {
        Self::open(options).map_err(crate::instance::blame_address_space)
    }

    fn open(options: &ContextOptions) -> Result<Context> {
        let instance = InstanceGuard::new(options.validation, options.validation && options.gpu_assisted)?;
        let devices = instance.devices()?;
        let infos: Vec<DeviceInfo> = devices.iter().map(|(_, i)| i.clone()).collect();
        let index = device::select(&infos, &options.device)?;
        let (pd, info) = devices[index].clone();
        let (family, _) = device::compute_queue_family(&instance.instance, pd)
            .ok_or_else(|| Error::NoComputeQueue { device: info.name.clone() })?;

        let priorities = [1.0f32];
        let queues = [vk::DeviceQueueCreateInfo::default().queue_family_index(family).queue_priorities(&priorities)];
        // Vulkan 1.0 requires every device to support robustBufferAccess; asked all the same.
        // SAFETY: `pd` belongs to this instance.
        let supported = unsafe { instance.instance.get_physical_device_features(pd) };
        let robust = options.robust_buffer_access && !options.gpu_assisted && supported.robust_buffer_access != 0;
        let features = vk::PhysicalDeviceFeatures::default().robust_buffer_access(robust);
        let create = vk::DeviceCreateInfo::default().queue_create_infos(&queues).enabled_features(&features);
        // SAFETY: `pd` belongs to this instance; `queues` and `features` outlive the call.
        let device = unsafe { crate::loader::create_device(&instance.instance, pd, &create) }.vk("vkCreateDevice")?;
        let device = DeviceGuard(device);
        if options.gpu_assisted {
            // A status note, not a finding: without shaderInt64 (SwiftShader) GPU-assisted
            // validation cannot check buffer device addresses, which this crate never enables.
            lock(&instance.messages.findings).retain(|m| !m.message.contains("No buffer device address checking"));
        }
        // SAFETY: queue 0 of `family` was requested above.
        let queue = unsafe { device.0.get_device_queue(family, 0) };

        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance.instance.clone(),
            device: device.0.clone(),
            physical_device: pd,
            debug_settings: Default::default(),
            buffer_device_address: false,
            allocation_sizes: Default::default(),
        })
        .map_err(Error::AllocatorCreation)?;
        let allocator = Arc::new(Mutex::new(allocator));
        let (submit, retire) = Submitter::new(
            &device.0,
            queue,
            family,
            &info,
            options.fence_timeout,
            options.validation && options.gpu_assisted,
            allocator.clone(),
        )?;
        Ok(Context {
            inner: Arc::new(Inner {
                pending: submit.pending.clone(),
                submit: ManuallyDrop::new(Mutex::new(submit)),
                retire,
                allocator: ManuallyDrop::new(allocator),
                device: ManuallyDrop::new(device),
                instance: ManuallyDrop::new(instance),
                info,
                options: options.clone(),
            }),
        })
    }

    /// The opened device.
    pub fn device_info(&self) -> &DeviceInfo {
        &self.inner.info
    }

    /// Why this context runs no more work, if it does not: a submission
    /// timed out (and may still be running) or the device was lost. Every
    /// later operation fails with [`Error::Unusable`] at once, and dropping
    /// the context leaks its Vulkan objects instead of waiting for the device.
    /// Takes the submit lock: a submission in progress on another thread is
    /// waited for (up to the fence timeout) first.
    pub fn fault(&self) -> Option<Fault> {
        self.inner.submitter().fault
    }

    /// The options this context was opened with.
    pub fn options(&self) -> &ContextOptions {
        &self.inner.options
    }

    /// Remove and return every validation message collected so far: the
    /// validation layer's warnings and errors (and the loader's, where it
    /// checks API usage), the messages a clean run has none of.
    pub fn take_messages(&self) -> Vec<ValidationMessage> {
        std::mem::take(&mut *lock(&self.inner.instance.messages.findings))
    }

    /// How many validation messages are waiting in [`Context::take_messages`].
    pub fn messages_count(&self) -> usize {
        lock(&self.inner.instance.messages.findings).len()
    }

    /// Remove and return the advice of the layer's best-practices checks collected so far
    /// (on where the user enabled them): style and speed, not invalid use (`instance.rs`).
    pub fn take_advice(&self) -> Vec<ValidationMessage> {
        std::mem::take(&mut *lock(&self.inner.instance.messages.advice))
    }

    /// Remove and return the general warnings and errors collected so far:
    /// remarks on the environment rather than on the API usage, e.g. the
    /// loader's note that `VK_INSTANCE_LAYERS` added layers. Collected only
    /// with validation on, like the validation messages.
    pub fn take_notes(&self) -> Vec<ValidationMessage> {
        std::mem::take(&mut *lock(&self.inner.instance.messages.notes))
    }
}
