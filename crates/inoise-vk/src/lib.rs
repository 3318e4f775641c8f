//! Minimal Vulkan compute harness: open a device, load a SPIR-V kernel,
//! move bytes in and out of device-local buffers, dispatch, time it.
//!
//! The crate knows Vulkan and nothing about noise: callers describe a kernel
//! with a plain [`KernelLayout`] and pass bytes. Everything is synchronous
//! (submit, then wait on a fence with a timeout), which keeps it small and
//! makes every error point at the call that caused it.

#![warn(missing_debug_implementations)]

mod buffer;
mod context;
mod device;
mod dispatch;
mod error;
mod guard;
mod instance;
mod loader;
mod pipeline;
mod stream;

pub use buffer::{Buffer, GUARD_BYTES, GUARD_WORD};
pub use context::{Context, ContextOptions, driver_work_left, exit};
pub use device::{DeviceInfo, DeviceLimits, DeviceSelector, MemoryHeap};
pub use dispatch::Dispatch;
pub use error::{Access, BoundsCheck, DriverEnv, Error, Fault, Result, SpirvDefect};
pub use instance::{Severity, ValidationMessage, list_devices};
pub use pipeline::{BindingDesc, KernelLayout, Pipeline, SpecDesc};
pub use stream::{ElementwiseJob, RunStats};

// The unit tests below share the integration tests' helpers, which name
// this crate `inoise_vk`.
#[cfg(test)]
extern crate self as inoise_vk;

#[cfg(test)]
#[path = "../tests/common/mod.rs"]
mod common;

#[cfg(test)]
mod tests {
    use std::sync::atomic::Ordering;
    use std::sync::mpsc;
    use std::time::Duration;

    use crate::common::{assert_clean, context, layout, options, spirv};
    use crate::{Buffer, Context, Pipeline};

    /// Contexts, buffers and kernels may be shared across threads: all
    /// queue access goes through the submit lock.
    #[test]
    fn handles_are_send_and_sync() {
        fn check<T: Send + Sync>() {}
        check::<crate::Context>();
        check::<crate::Buffer>();
        check::<crate::Pipeline>();
    }

    fn live_allocations(ctx: &Context) -> usize {
        ctx.inner.allocate_report().allocations.len()
    }

    #[test]
    fn drops_do_not_wait_for_the_submit_lock() {
        let ctx = context(&options());
        let kernel = Pipeline::new(&ctx, spirv(), &layout(), &[]).expect("kernel");
        let buffer = Buffer::new(&ctx, 256).expect("buffer");
        // As if another thread were in the middle of a submission.
        let held = ctx.inner.submitter();
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            drop((kernel, buffer));
            let _ = tx.send(());
        });
        // Bounded: a drop that takes the lock would block until `held` goes.
        let dropped = rx.recv_timeout(Duration::from_secs(60));
        drop(held);
        assert!(dropped.is_ok(), "dropping a Buffer and a Pipeline waited for the submit lock");
        assert_eq!(live_allocations(&ctx), 0);
        assert_clean(&ctx);
    }

    #[test]
    fn drops_while_a_submission_may_run_are_deferred_to_the_next_wait() {
        let ctx = context(&options());
        let buffer = Buffer::new(&ctx, 256).expect("buffer");
        let kernel = Pipeline::new(&ctx, spirv(), &layout(), &[]).expect("kernel");
        assert_eq!(live_allocations(&ctx), 1);
        {
            // What a timed-out submission leaves behind, without one: under
            // the lock so no `run` waits on the fence meanwhile.
            let _held = ctx.inner.submitter();
            ctx.inner.pending.store(true, Ordering::Release);
            drop((buffer, kernel));
            assert_eq!(live_allocations(&ctx), 1, "destroyed while a submission might use it");
            ctx.inner.pending.store(false, Ordering::Release);
        }
        // The next operation's wait destroys what was retired, first thing.
        let other = Buffer::from_bytes(&ctx, &[1, 2, 3, 4]).expect("upload");
        assert_eq!(live_allocations(&ctx), 1, "retired buffer freed, new one alive");
        drop(other);
        assert_eq!(live_allocations(&ctx), 0);
        assert_clean(&ctx);
    }

    #[test]
    fn retired_objects_are_destroyed_with_the_context() {
        let ctx = context(&options());
        let buffer = Buffer::new(&ctx, 256).expect("buffer");
        {
            let _held = ctx.inner.submitter();
            ctx.inner.pending.store(true, Ordering::Release);
            drop(buffer);
            ctx.inner.pending.store(false, Ordering::Release);
        }
        // Inner::drop must destroy the retired buffer before the allocator
        // and device go; gpu-allocator and the layer would report a leak.
        let messages = ctx.inner.instance.messages.clone();
        drop(ctx);
        let messages = messages.findings.lock().unwrap();
        assert!(messages.is_empty(), "{messages:?}");
    }
}
