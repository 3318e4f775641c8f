//! One error enum for the whole harness.
//!
//! Every variant carries what failed and where as data (the Vulkan call and
//! its `vk::Result`, the limit with both numbers, the buffer and its size), so
//! callers can match on it, and its message names the failing step and what
//! to do about it, because the usual reader is someone whose CI machine lacks
//! a Vulkan driver, not a Vulkan expert. Underlying errors stay reachable
//! through [`std::error::Error::source`] and are not repeated in the message
//! (print the chain, e.g. anyhow's `{:#}`, to see them).

use std::fmt;
use std::time::Duration;

use ash::vk;

use crate::device::DeviceSelector;

/// Everything that can go wrong in this crate.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// `libvulkan.so.1` could not be loaded; the source is ash's loading error.
    #[error("Vulkan loader not found: install libvulkan1 (Debian: apt-get install libvulkan1)")]
    LoaderNotFound(#[source] ash::LoadingError),

    /// The loader implements only Vulkan 1.0; this crate needs 1.1.
    #[error(
        "the Vulkan loader supports only Vulkan {}.{}, 1.1 is required: upgrade libvulkan1",
        vk::api_version_major(*.version),
        vk::api_version_minor(*.version)
    )]
    LoaderTooOld {
        /// The loader's `vkEnumerateInstanceVersion`, packed as `VK_MAKE_API_VERSION`.
        version: u32,
    },

    /// The loader found no physical device (no ICD installed or none usable).
    /// The advice depends on what [`DriverEnv`] found: the package to install
    /// only where no driver manifest exists, the address-space limit where
    /// one is set.
    #[error(
        "no Vulkan device ({call} {}): {env}",
        .result.map_or("found none".to_string(), |r| format!("returned {r:?}"))
    )]
    NoDevice {
        /// The call that found no device: `vkCreateInstance` or `vkEnumeratePhysicalDevices`.
        call: &'static str,
        /// What it returned, where it failed rather than returning an empty list.
        #[source]
        result: Option<vk::Result>,
        /// The driver manifests and the address-space limit at the time.
        env: DriverEnv,
    },

    /// Opening the device failed while the address space is limited
    /// (`RLIMIT_AS`): the likely cause, since lavapipe needs more than small
    /// limits allow (it fails, or crashes, inside the driver). The source is
    /// the error the failing step returned.
    #[error(
        "opening the Vulkan device failed with the address space limited to {} MiB: {}",
        .limit >> 20,
        LAVAPIPE_ADDRESS_SPACE
    )]
    AddressSpace {
        /// The soft `RLIMIT_AS`, in bytes.
        limit: u64,
        /// What failed.
        #[source]
        cause: Box<Error>,
    },

    /// Validation was requested but `VK_LAYER_KHRONOS_validation` or
    /// `VK_EXT_debug_utils` is not available.
    #[error(
        "validation requested but {missing} is not available: install vulkan-validationlayers \
         (Debian: apt-get install vulkan-validationlayers) or set validation: false"
    )]
    ValidationUnavailable {
        /// The missing layer or extension.
        missing: &'static str,
    },

    /// The [`DeviceSelector`] matched no device.
    #[error("no Vulkan device matches {selector}; available devices: {}", .available.join(", "))]
    DeviceNotFound {
        /// The selector that matched nothing.
        selector: DeviceSelector,
        /// `index: name` of every device, in loader order.
        available: Vec<String>,
    },

    /// The selected device has no queue family with compute support.
    #[error("device {device} has no compute queue; select another device")]
    NoComputeQueue {
        /// The device's name.
        device: String,
    },

    /// A Vulkan call returned an error code (the source, whose message is the spec's description).
    #[error("{call} failed with {result:?} (rerun with validation: true for details)")]
    Vk {
        /// The Vulkan entry point that failed.
        call: &'static str,
        /// The code it returned.
        #[source]
        result: vk::Result,
    },

    /// gpu-allocator could not be set up for the device.
    #[error("creating the memory allocator failed")]
    AllocatorCreation(#[source] gpu_allocator::AllocationError),

    /// gpu-allocator could not provide memory for a buffer.
    #[error("allocating {size} bytes for the {what} failed (lower memory_budget or free buffers)")]
    Alloc {
        /// Which buffer was being allocated, e.g. `upload staging`.
        what: &'static str,
        /// Its size in bytes.
        size: u64,
        /// The allocator's error.
        #[source]
        source: gpu_allocator::AllocationError,
    },

    /// A fence did not signal within `ContextOptions::fence_timeout`. The work
    /// may still be running, so the context runs nothing more
    /// ([`Error::Unusable`]) and, when dropped, leaks its Vulkan objects instead
    /// of waiting for the device.
    #[error(
        "{what} did not finish within {:?}{}: raise ContextOptions::fence_timeout \
         or dispatch less work per call (the work may still be running, so this context runs nothing more)",
        *.after + *.allowance,
        first_run(*.allowance)
    )]
    Timeout {
        /// The operation that was waited for.
        what: &'static str,
        /// The fence timeout.
        after: Duration,
        /// What the wait was given on top: the compile timeout, where the submission was the
        /// first to run a pipeline (a driver may compile it then), else zero.
        allowance: Duration,
    },

    /// `vkCreateComputePipelines` (or `vkCreateShaderModule`) did not return
    /// within `ContextOptions::compile_timeout`. The driver may still be
    /// compiling, so the context runs nothing more ([`Error::Unusable`]) and
    /// leaks its objects when dropped.
    #[error(
        "creating the pipeline did not finish within {after:?}: raise ContextOptions::compile_timeout \
         (the driver may still be compiling, so this context runs nothing more)"
    )]
    CompileTimeout {
        /// The timeout that elapsed.
        after: Duration,
    },

    /// A Vulkan call returned `VK_ERROR_DEVICE_LOST`: the context runs nothing
    /// more ([`Error::Unusable`]) and leaks its objects when dropped.
    #[error(
        "{call} reported the device lost (VK_ERROR_DEVICE_LOST): this context runs nothing more; \
         the driver or the GPU may need a reset"
    )]
    DeviceLost {
        /// The call that reported it.
        call: &'static str,
    },

    /// An earlier submission timed out or the device was lost ([`Fault`]):
    /// the context refuses new work rather than wait for the device again.
    #[error("cannot run the {what}: this context runs nothing more since {fault}; open a new context")]
    Unusable {
        /// The operation that was refused.
        what: &'static str,
        /// What happened earlier.
        fault: Fault,
    },

    /// The words are not a SPIR-V module; rejected before the driver sees them.
    #[error("bad SPIR-V: {defect}; pass the words of a module compiled with glslangValidator -V")]
    BadSpirv {
        /// What is wrong with the words.
        defect: SpirvDefect,
    },

    /// A request exceeds a limit of the device (`VkPhysicalDeviceLimits`).
    #[error("{what} is {requested}, more than the device's {limit} of {max}{}", hint(.limit))]
    DeviceLimit {
        /// The limit's name in the Vulkan spec, with the dimension where it has
        /// three, e.g. `maxComputeWorkGroupCount[0]`.
        limit: &'static str,
        /// What was measured against it, e.g. `workgroup count x`.
        what: &'static str,
        /// The requested value.
        requested: u64,
        /// The device's limit.
        max: u64,
    },

    /// The kernel layout's entry point is empty or contains a NUL byte.
    #[error("invalid kernel layout: entry point {name:?} is not a valid name")]
    EntryPointName {
        /// The name as given.
        name: String,
    },

    /// A `local_size` component is 0.
    #[error("invalid kernel layout: local_size {local_size:?} has a 0 component")]
    LocalSizeZero {
        /// The layout's `local_size`.
        local_size: [u32; 3],
    },

    /// A binding uses a descriptor set other than 0.
    #[error("invalid kernel layout: binding {binding} uses set {set}; only set 0 is supported")]
    UnsupportedSet {
        /// The binding number.
        binding: u32,
        /// Its set.
        set: u32,
    },

    /// A binding number appears twice in the layout.
    #[error("invalid kernel layout: binding {binding} is listed twice")]
    DuplicateBinding {
        /// The binding number.
        binding: u32,
    },

    /// The push-constant block size is not a multiple of 4.
    #[error("invalid kernel layout: push_constant_size {size} is not a multiple of 4")]
    PushConstantAlignment {
        /// The layout's `push_constant_size`.
        size: u32,
    },

    /// A specialization constant has a size other than 4 bytes.
    #[error("invalid kernel layout: spec constant {id} has size {size}; only 4 is supported")]
    SpecConstantSize {
        /// `constant_id`.
        id: u32,
        /// Its declared size.
        size: u32,
    },

    /// A specialization value names an id the layout does not declare.
    #[error("spec constant id {id} is not declared in the layout (declared: {declared:?})")]
    UnknownSpecConstant {
        /// The id given.
        id: u32,
        /// The ids the layout declares.
        declared: Vec<u32>,
    },

    /// A specialization value is given twice.
    #[error("spec constant id {id} is given twice")]
    DuplicateSpecConstant {
        /// The id given twice.
        id: u32,
    },

    /// A kernel or buffer was created from a different [`Context`](crate::Context).
    #[error("the {what} was created from another context than the one it is used with")]
    ForeignObject {
        /// `kernel` or `buffer`.
        what: &'static str,
    },

    /// The number of buffers does not match the kernel's bindings.
    #[error("{given} buffers given, the kernel layout has {bindings} bindings")]
    BufferCount {
        /// Buffers passed.
        given: usize,
        /// Bindings in the layout.
        bindings: usize,
    },

    /// An element-wise job's arrays and buffers do not add up to the kernel's bindings.
    #[error(
        "{inputs} inputs + {outputs} outputs + {resident} resident buffers, \
         the kernel layout has {bindings} bindings"
    )]
    JobBindingCount {
        /// `ElementwiseJob::inputs.len()`.
        inputs: usize,
        /// `ElementwiseJob::outputs.len()`.
        outputs: usize,
        /// `ElementwiseJob::resident_buffers.len()`.
        resident: usize,
        /// Bindings in the layout.
        bindings: usize,
    },

    /// An element-wise job would read an output back from a binding the
    /// layout declares `readonly`: the kernel cannot have written it.
    #[error(
        "output {output} is bound to binding {binding}, which the kernel layout declares readonly; \
         fix the layout or the order of inputs and outputs"
    )]
    ReadonlyOutput {
        /// Index into `ElementwiseJob::outputs`.
        output: usize,
        /// The binding number.
        binding: u32,
    },

    /// The push-constant bytes do not match the layout's block size.
    #[error("{given} push-constant bytes given, the kernel layout declares {declared}")]
    PushConstantSize {
        /// Bytes given.
        given: usize,
        /// `KernelLayout::push_constant_size`.
        declared: u32,
    },

    /// Element-wise kernels must have `local_size` `[x, 1, 1]`.
    #[error("element-wise kernels need local_size [x, 1, 1], got {local_size:?}")]
    NotElementwise {
        /// The layout's `local_size`.
        local_size: [u32; 3],
    },

    /// A host array of an element-wise job has the wrong length.
    #[error(
        "{direction} array {index} has {len} bytes, expected n = {n} elements of {element_size} bytes \
         (which must be non-zero)"
    )]
    ArrayLength {
        /// `input` or `output`.
        direction: &'static str,
        /// Index into the job's inputs or outputs.
        index: usize,
        /// The array's length in bytes.
        len: usize,
        /// `ElementwiseJob::n`.
        n: u64,
        /// Bytes per element as given.
        element_size: u32,
    },

    /// `memory_budget` cannot hold the chunk buffers of a single element.
    #[error(
        "memory_budget {budget} bytes is too small for one element ({per_element} bytes with staging); \
         raise ContextOptions::memory_budget"
    )]
    MemoryBudget {
        /// `ContextOptions::memory_budget`.
        budget: u64,
        /// Device plus staging bytes one element needs.
        per_element: u64,
    },

    /// A buffer of 0 bytes was requested.
    #[error("the {what} must be at least 1 byte")]
    ZeroSizedBuffer {
        /// Which buffer, e.g. `storage buffer`.
        what: &'static str,
    },

    /// An upload or download of 0 bytes, or one past the end of the buffer.
    #[error(
        "{op} of {len} bytes at offset {offset} does not fit a buffer of {size} bytes \
         (length must be at least 1)"
    )]
    CopyRange {
        /// `upload` or `download`.
        op: &'static str,
        /// Byte offset into the buffer.
        offset: u64,
        /// Bytes to copy.
        len: usize,
        /// The buffer's size.
        size: u64,
    },

    /// A kernel touched memory outside a bound buffer: a guard region around
    /// the buffer changed, or GPU-assisted validation saw the access.
    #[error(
        "out-of-bounds access: the kernel {} binding {} at byte offset {offset}, {}; {}",
        access.verb(),
        binding_text(*.binding),
        side(*.offset, *.size),
        check.describe(*.size)
    )]
    OutOfBounds {
        /// The binding number, where the access could be traced to one.
        binding: Option<u32>,
        /// Byte offset of the access from the start of the binding's data:
        /// negative before it, `size` or more after it. For a guard, the
        /// changed byte nearest the data; for GPU-assisted validation, the
        /// highest byte the access touched.
        offset: i64,
        /// The binding's data bytes in this dispatch.
        size: u64,
        /// Whether it was a read or a write, where known.
        access: Access,
        /// How it was found.
        check: BoundsCheck,
    },

    /// A staging buffer came back from the allocator without a host mapping
    /// (an allocator or driver bug; the memory type should be host-visible).
    #[error("the {what} is not host-mapped")]
    NotHostMapped {
        /// Which staging buffer.
        what: &'static str,
    },
}

impl Error {
    /// Whether memory ran out: the allocator or a Vulkan call could not have it (with a
    /// limited address space, most often the limit's doing).
    pub fn is_out_of_memory(&self) -> bool {
        match self {
            Error::Alloc { .. } | Error::AllocatorCreation(_) | Error::AddressSpace { .. } => true,
            Error::Vk { result, .. } => matches!(
                *result,
                vk::Result::ERROR_OUT_OF_HOST_MEMORY
                    | vk::Result::ERROR_OUT_OF_DEVICE_MEMORY
                    | vk::Result::ERROR_OUT_OF_POOL_MEMORY
            ),
            _ => false,
        }
    }
}

/// Why a [`Context`](crate::Context) runs no more work: a submission that may
/// still be running, or a lost device. See [`Context::fault`](crate::Context::fault).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Fault {
    /// A submission did not finish within the fence timeout ([`Error::Timeout`]).
    Timeout {
        /// The operation that was waited for.
        what: &'static str,
        /// The fence timeout.
        after: Duration,
        /// The compile timeout added for the first run of a pipeline, else zero.
        allowance: Duration,
    },
    /// A call returned `VK_ERROR_DEVICE_LOST` ([`Error::DeviceLost`]).
    DeviceLost {
        /// The call that reported it.
        call: &'static str,
    },
    /// Waiting for a submission failed otherwise: whether it still runs is unknown.
    WaitFailed {
        /// What `vkWaitForFences` returned.
        result: vk::Result,
    },
    /// Creating a pipeline did not return within the compile timeout
    /// ([`Error::CompileTimeout`]).
    CompileTimeout {
        /// The timeout that elapsed.
        after: Duration,
    },
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Fault::Timeout { what, after, allowance } => {
                write!(f, "the {what} did not finish within {:?}{}", *after + *allowance, first_run(*allowance))
            }
            Fault::DeviceLost { call } => write!(f, "{call} reported the device lost"),
            Fault::WaitFailed { result } => write!(f, "vkWaitForFences failed with {result:?}"),
            Fault::CompileTimeout { after } => write!(f, "creating a pipeline did not finish within {after:?}"),
        }
    }
}

/// How a timeout's message says that the wait included the compile timeout.
fn first_run(allowance: Duration) -> String {
    match allowance {
        Duration::ZERO => String::new(),
        a => {
            format!(" (the first run of a pipeline, which a driver may compile then: {a:?} of it the compile timeout)")
        }
    }
}

/// What lavapipe needs, measured (docs/CONFORMANCE.md, "Address-space limits").
const LAVAPIPE_ADDRESS_SPACE: &str = "lavapipe needs more (inoise check needed 800 MiB with 2 CPUs and 1600 MiB \
     with 16 llvmpipe threads, Mesa 22.3.6; below that it fails or crashes inside the driver): raise the limit \
     (ulimit -v, prlimit --as)";

/// What the environment says about the drivers, for [`Error::NoDevice`].
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct DriverEnv {
    /// The driver manifests (ICD JSON files) the Vulkan loader reads, found
    /// by its search rules on Linux (`VK_DRIVER_FILES` or `VK_ICD_FILENAMES`
    /// if set, else the XDG and system `vulkan/icd.d` directories, plus
    /// `VK_ADD_DRIVER_FILES`); `None` where those rules are not known.
    pub driver_files: Option<Vec<std::path::PathBuf>>,
    /// The soft `RLIMIT_AS` in bytes, where the address space is limited.
    pub address_space_limit: Option<u64>,
}

/// The advice: the limit if one is set, the package if no driver file exists,
/// else how to see why the loader's drivers gave no device.
impl fmt::Display for DriverEnv {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut advice = Vec::new();
        if let Some(limit) = self.address_space_limit {
            advice.push(format!(
                "the address space is limited to {} MiB (RLIMIT_AS) and {LAVAPIPE_ADDRESS_SPACE}",
                limit >> 20
            ));
        }
        match &self.driver_files {
            Some(files) if !files.is_empty() => {
                if advice.is_empty() {
                    let files: Vec<String> = files.iter().map(|p| p.display().to_string()).collect();
                    advice.push(format!(
                        "the loader has driver files ({}) but none gave a device: rerun with \
                         VK_LOADER_DEBUG=driver to see why",
                        files.join(", ")
                    ));
                }
            }
            _ => advice.push(
                "install mesa-vulkan-drivers for lavapipe, or set \
                 VK_DRIVER_FILES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json"
                    .to_string(),
            ),
        }
        write!(f, "{}", advice.join("; "))
    }
}

/// What is wrong with words passed as SPIR-V, in [`Error::BadSpirv`].
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum SpirvDefect {
    /// No words at all.
    Empty,
    /// The magic number is byte-swapped: the words were read with the wrong endianness.
    ByteSwapped,
    /// The first word is not the SPIR-V magic number.
    Magic(u32),
    /// Fewer words than the 5-word header.
    TooShort(usize),
}

impl fmt::Display for SpirvDefect {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SpirvDefect::Empty => write!(f, "no words"),
            SpirvDefect::ByteSwapped => {
                write!(f, "byte-swapped magic number; the words were read with the wrong endianness")
            }
            SpirvDefect::Magic(w) => write!(f, "magic number {w:#010x}, expected 0x07230203"),
            SpirvDefect::TooShort(n) => write!(f, "{n} words, a module has at least a 5-word header"),
        }
    }
}

/// Whether an out-of-bounds access read or wrote, in [`Error::OutOfBounds`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Access {
    /// A load.
    Read,
    /// A store (every access a guard sees is one).
    Write,
    /// An atomic or an instruction not traced.
    Unknown,
}

impl Access {
    fn verb(self) -> &'static str {
        match self {
            Access::Read => "read",
            Access::Write => "wrote",
            Access::Unknown => "accessed",
        }
    }
}

/// How an out-of-bounds access was found, in [`Error::OutOfBounds`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BoundsCheck {
    /// A guard region around the buffer no longer holds its pattern.
    Guard {
        /// Bytes of that guard region that changed.
        changed: u64,
        /// The guard region's size in bytes.
        guard: u64,
    },
    /// The validation layer's GPU-assisted mode (`VUID-vkCmdDispatch-None-02706`).
    GpuAssisted,
}

impl BoundsCheck {
    fn describe(self, size: u64) -> String {
        match self {
            BoundsCheck::Guard { changed, guard } => {
                format!("{changed} bytes changed in the {guard}-byte guard region there")
            }
            BoundsCheck::GpuAssisted => {
                format!(
                    "found by GPU-assisted validation (the descriptor covers the {size} bytes and the guard after them)"
                )
            }
        }
    }
}

fn binding_text(binding: Option<u32>) -> String {
    binding.map_or_else(|| "? (the access was not traced to a binding)".into(), |b| b.to_string())
}

fn side(offset: i64, size: u64) -> String {
    if offset < 0 { "before the start of its data".into() } else { format!("after the end of its {size} bytes") }
}

/// What to do about an exceeded device limit, for [`Error::DeviceLimit`].
fn hint(limit: &str) -> &'static str {
    match limit {
        l if l.starts_with("maxComputeWorkGroupCount") => "; lay the work out in 2D or split it",
        "maxStorageBufferRange" => "; split the work",
        _ => "",
    }
}

/// Short for `Result<T, inoise_vk::Error>`.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Attach the call name to a `vk::Result`.
pub(crate) trait VkContext<T> {
    fn vk(self, call: &'static str) -> Result<T>;
}

impl<T> VkContext<T> for std::result::Result<T, vk::Result> {
    fn vk(self, call: &'static str) -> Result<T> {
        self.map_err(|result| Error::Vk { call, result })
    }
}

#[cfg(test)]
mod tests {
    use std::error::Error as _;

    use super::*;

    #[test]
    fn vk_errors_keep_the_result_as_source() {
        let e = Err::<(), _>(vk::Result::ERROR_OUT_OF_DEVICE_MEMORY).vk("vkAllocateMemory").unwrap_err();
        assert_eq!(
            e.to_string(),
            "vkAllocateMemory failed with ERROR_OUT_OF_DEVICE_MEMORY (rerun with validation: true for details)"
        );
        let source = e.source().and_then(|s| s.downcast_ref::<vk::Result>());
        assert_eq!(source, Some(&vk::Result::ERROR_OUT_OF_DEVICE_MEMORY));
    }

    #[test]
    fn no_device_names_the_package_and_the_call() {
        let missing = DriverEnv { driver_files: Some(vec![]), address_space_limit: None };
        let e = Error::NoDevice { call: "vkEnumeratePhysicalDevices", result: None, env: missing };
        let msg = e.to_string();
        assert!(msg.contains("mesa-vulkan-drivers") && msg.contains("vkEnumeratePhysicalDevices found none"), "{msg}");
        assert!(e.source().is_none());
        let e = Error::NoDevice {
            call: "vkCreateInstance",
            result: Some(vk::Result::ERROR_INCOMPATIBLE_DRIVER),
            env: DriverEnv::default(),
        };
        assert!(e.to_string().contains("vkCreateInstance returned ERROR_INCOMPATIBLE_DRIVER"), "{e}");
        assert!(e.to_string().contains("mesa-vulkan-drivers"), "unknown driver files: name the package: {e}");
        assert!(e.source().is_some());
    }

    /// The package is named only where no driver file exists; a limited address space is
    /// named with its size in MiB whatever the files.
    #[test]
    fn no_device_advice_follows_the_environment() {
        let lvp = std::path::PathBuf::from("/usr/share/vulkan/icd.d/lvp_icd.x86_64.json");
        let no_device = |driver_files: Option<Vec<std::path::PathBuf>>, address_space_limit| {
            let env = DriverEnv { driver_files, address_space_limit };
            Error::NoDevice { call: "vkEnumeratePhysicalDevices", result: None, env }.to_string()
        };
        let msg = no_device(Some(vec![lvp.clone()]), None);
        assert!(!msg.contains("mesa-vulkan-drivers") && msg.contains("VK_LOADER_DEBUG=driver"), "{msg}");
        assert!(msg.contains("lvp_icd.x86_64.json"), "{msg}");
        let msg = no_device(Some(vec![lvp]), Some(200 << 20));
        assert!(msg.contains("address space is limited to 200 MiB") && msg.contains("800 MiB"), "{msg}");
        assert!(!msg.contains("mesa-vulkan-drivers") && !msg.contains("VK_LOADER_DEBUG"), "{msg}");
        let msg = no_device(Some(vec![]), Some(200 << 20));
        assert!(msg.contains("limited to 200 MiB") && msg.contains("mesa-vulkan-drivers"), "{msg}");
    }

    #[test]
    fn address_space_errors_give_the_limit_and_keep_the_cause() {
        let cause = Err::<(), _>(vk::Result::ERROR_UNKNOWN).vk("vkCreateDevice").unwrap_err();
        let e = Error::AddressSpace { limit: 260 << 20, cause: Box::new(cause) };
        assert!(
            e.to_string().starts_with("opening the Vulkan device failed with the address space limited to 260 MiB")
        );
        let source = e.source().expect("the cause");
        assert!(source.to_string().starts_with("vkCreateDevice failed with ERROR_UNKNOWN"), "{source}");
    }

    #[test]
    fn limit_errors_carry_both_numbers_and_advice() {
        let e = Error::DeviceLimit {
            limit: "maxComputeWorkGroupCount[0]",
            what: "workgroup count x",
            requested: 70000,
            max: 65535,
        };
        assert_eq!(
            e.to_string(),
            "workgroup count x is 70000, more than the device's maxComputeWorkGroupCount[0] of 65535; \
             lay the work out in 2D or split it"
        );
    }

    #[test]
    fn device_not_found_lists_devices() {
        let e = Error::DeviceNotFound {
            selector: DeviceSelector::Index(3),
            available: vec!["0: llvmpipe".into(), "1: other".into()],
        };
        assert_eq!(e.to_string(), "no Vulkan device matches device index 3; available devices: 0: llvmpipe, 1: other");
    }
}
