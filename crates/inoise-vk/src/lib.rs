//! Minimal Vulkan compute harness: open a device, load a SPIR-V kernel,
//! move bytes in and out of device-local buffers, dispatch, time it.
//!
//! The crate knows Vulkan and nothing about noise: callers describe a kernel
//! with a plain [`KernelLayout`] and pass bytes. Everything is synchronous
//! (submit, then wait on a fence with a timeout), which keeps it small and
//! makes every error point at the call that caused it.

#![warn(missing_docs, missing_debug_implementations)]

mod buffer;
mod context;
mod device;
mod dispatch;
mod error;
mod instance;
mod kernel;
mod stream;

pub use buffer::Buffer;
pub use context::{Context, ContextOptions};
pub use device::{DeviceInfo, DeviceLimits, DeviceSelector, MemoryHeap};
pub use dispatch::Dispatch;
pub use error::{Error, Result};
pub use instance::{Severity, ValidationMessage, list_devices};
pub use kernel::{BindingDesc, Kernel, KernelLayout, SpecDesc};
pub use stream::{ElementwiseJob, RunStats};

#[cfg(test)]
mod tests {
    /// Contexts, buffers and kernels may be shared across threads: all
    /// queue access goes through the submit lock.
    #[test]
    fn handles_are_send_and_sync() {
        fn check<T: Send + Sync>() {}
        check::<crate::Context>();
        check::<crate::Buffer>();
        check::<crate::Kernel>();
    }
}
