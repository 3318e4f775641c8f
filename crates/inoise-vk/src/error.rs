//! One error enum for the whole harness.
//!
//! Every message names the failing step and what to do about it, because the
//! usual reader is someone whose CI machine lacks a Vulkan driver, not a
//! Vulkan expert. Raw `vk::Result`s always carry the name of the call.

use std::time::Duration;

use ash::vk;

/// Everything that can go wrong in this crate.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// `libvulkan.so.1` could not be loaded.
    #[error("Vulkan loader not found: install libvulkan1 (Debian: apt-get install libvulkan1) ({0})")]
    LoaderNotFound(String),

    /// The loader found no physical device (no ICD installed or none usable).
    #[error(
        "no Vulkan device: install mesa-vulkan-drivers for lavapipe, or set \
         VK_DRIVER_FILES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json ({0})"
    )]
    NoDevice(String),

    /// Validation was requested but `VK_LAYER_KHRONOS_validation` or
    /// `VK_EXT_debug_utils` is not available.
    #[error(
        "validation requested but {0} is not available: install vulkan-validationlayers \
         (Debian: apt-get install vulkan-validationlayers) or set validation: false"
    )]
    ValidationUnavailable(&'static str),

    /// The [`DeviceSelector`](crate::DeviceSelector) matched no device.
    #[error("no Vulkan device matches {selector}; available devices: {available}")]
    DeviceNotFound {
        /// The selector, rendered for humans.
        selector: String,
        /// `index: name` of every device, comma separated.
        available: String,
    },

    /// The selected device has no queue family with compute support.
    #[error("device {0} has no compute queue; select another device")]
    NoComputeQueue(String),

    /// A Vulkan call returned an error code.
    #[error("{call} failed: {result} (rerun with validation: true for details)")]
    Vk {
        /// The Vulkan entry point that failed.
        call: &'static str,
        /// The code it returned.
        result: vk::Result,
    },

    /// gpu-allocator could not provide memory.
    #[error("allocating {what} failed: {source} (lower memory_budget or free buffers)")]
    Alloc {
        /// What was being allocated.
        what: &'static str,
        /// The allocator's error.
        source: gpu_allocator::AllocationError,
    },

    /// A fence did not signal within `ContextOptions::fence_timeout`.
    #[error(
        "{what} did not finish within {after:?}: raise ContextOptions::fence_timeout \
         or dispatch less work per call"
    )]
    Timeout {
        /// The operation that was waited for.
        what: &'static str,
        /// The timeout that elapsed.
        after: Duration,
    },

    /// The SPIR-V words are not a SPIR-V module; rejected before the driver sees them.
    #[error("bad SPIR-V: {0}; pass the words of a module compiled with glslangValidator -V")]
    BadSpirv(String),

    /// The kernel layout does not fit this crate or the device.
    #[error("invalid kernel layout: {0}")]
    Layout(String),

    /// A call argument is inconsistent (sizes, counts, limits).
    #[error("invalid argument: {0}")]
    Argument(String),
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
