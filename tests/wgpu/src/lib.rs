//! A real wgpu client of the WGSL library (`inoise_shaders::INOISE_WGSL`, its Bevy form and
//! its kernels): one compute dispatch through wgpu's Vulkan backend (lavapipe here) with the
//! harness of `inoise-wgpu`, the way an engine on wgpu would run them. The tests
//! (`tests/wgpu.rs`) compare what comes back with the f32 profile of `inoise`.
//!
//! There is no skipping: without a Vulkan adapter [`gpu`] panics, so the test fails.

pub use inoise_wgpu::{Binding, Gpu, wgpu};

/// A device on the first Vulkan adapter; panics (failing the test) with how to get one when
/// there is none.
pub fn gpu() -> Gpu {
    Gpu::new().unwrap_or_else(|e| {
        panic!("{e}: these tests need a Vulkan device (lavapipe: run `cargo xtask setup`, or set VK_DRIVER_FILES)")
    })
}

/// Whether `got` is `want` bit for bit, a zero of either sign counting as any zero (the
/// contract of glsl/inoise.glsl: "a zero result may come back as +0 or -0").
pub fn same(got: f32, want: f32) -> bool {
    got.to_bits() == want.to_bits() || (got == 0.0 && want == 0.0)
}
