//! An interface as the harness's plain layout: the one conversion between the two models.

use crate::Interface;
use inoise_vk::{BindingDesc, KernelLayout, SpecDesc};

impl Interface {
    /// The layout the harness needs to build a pipeline for this module.
    pub fn kernel_layout(&self) -> KernelLayout {
        KernelLayout {
            entry_point: self.entry_point.clone(),
            local_size: self.local_size,
            local_size_x_id: self.local_size_x_id.map(u32::from),
            workgroup_memory: self.workgroup_memory,
            bindings: self
                .bindings
                .iter()
                .map(|b| BindingDesc { set: b.set, binding: b.binding, readonly: b.readonly })
                .collect(),
            push_constant_size: self.push_constants.as_ref().map_or(0, |p| p.size),
            // Every specialization constant the reflection accepts is a 32-bit scalar.
            spec_constants: self
                .specialization_constants
                .iter()
                .map(|s| SpecDesc { id: s.id as u32, size: 4 })
                .collect(),
        }
    }
}
