//! An interface as the harness's plain layout: the one conversion between the two models.

use inoise_shaders::Interface;
use inoise_vk::{BindingDesc, KernelLayout, SpecDesc};

/// The layout the harness needs to build a pipeline for a module with interface `i`.
pub fn kernel_layout(i: &Interface) -> KernelLayout {
    KernelLayout {
        entry_point: i.entry_point.to_string(),
        local_size: i.local_size,
        local_size_x_id: i.local_size_x_id.map(u32::from),
        workgroup_memory: i.workgroup_memory,
        bindings: i
            .bindings
            .iter()
            .map(|b| BindingDesc { set: b.set, binding: b.binding, readonly: b.readonly })
            .collect(),
        push_constant_size: i.push_constants.as_ref().map_or(0, |p| p.size),
        // Every specialization constant the reflection accepts is 4 bytes: a 32-bit scalar
        // or a `bool`, which Vulkan specializes as a 32-bit `VkBool32`.
        spec_constants: i.spec_constants.iter().map(|s| SpecDesc { id: u32::from(s.id), size: 4 }).collect(),
    }
}
