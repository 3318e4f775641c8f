//! The loader's layer interface from its `vk_layer.h`: what the loader hands a layer in
//! `vkCreateInstance` and `vkCreateDevice`, and the struct of `vkNegotiateLoaderLayerInterfaceVersion`.
//! They are not in `vk.xml`, so ash has none. C enums are `i32`; every C function pointer, which may be
//! null, is an `Option`; the union members this layer never reads are kept only for their size.

use std::ffi::{c_char, c_void};

use ash::vk;

/// `VkLayerFunction`: which member of a create-info union is valid. The loader chains several
/// create infos of one `sType`, one per function.
pub type LayerFunction = i32;

/// `VK_LAYER_LINK_INFO`: the union holds the link to the next element of the chain.
pub const LAYER_LINK_INFO: LayerFunction = 0;

/// `VkNegotiateLayerStructType`.
pub type NegotiateLayerStructType = i32;

/// `LAYER_NEGOTIATE_INTERFACE_STRUCT`.
pub const LAYER_NEGOTIATE_INTERFACE_STRUCT: NegotiateLayerStructType = 1;

/// `PFN_GetPhysicalDeviceProcAddr`: the signature of `vkGetInstanceProcAddr`.
pub type PfnGetPhysicalDeviceProcAddr =
    Option<unsafe extern "system" fn(vk::Instance, *const c_char) -> vk::PFN_vkVoidFunction>;

/// `VkLayerInstanceLink`: one element of the instance chain, as seen from the element above it.
#[repr(C)]
pub struct LayerInstanceLink {
    pub p_next: *mut LayerInstanceLink,
    pub pfn_next_get_instance_proc_addr: Option<vk::PFN_vkGetInstanceProcAddr>,
    pub pfn_next_get_physical_device_proc_addr: PfnGetPhysicalDeviceProcAddr,
}

/// `VkLayerDeviceLink`: one element of the device chain, as seen from the element above it.
#[repr(C)]
pub struct LayerDeviceLink {
    pub p_next: *mut LayerDeviceLink,
    pub pfn_next_get_instance_proc_addr: Option<vk::PFN_vkGetInstanceProcAddr>,
    pub pfn_next_get_device_proc_addr: Option<vk::PFN_vkGetDeviceProcAddr>,
}

/// `VkLayerInstanceCreateInfo` (sType `VK_STRUCTURE_TYPE_LOADER_INSTANCE_CREATE_INFO`).
#[repr(C)]
pub struct LayerInstanceCreateInfo {
    pub s_type: vk::StructureType,
    pub p_next: *const c_void,
    pub function: LayerFunction,
    pub u: LayerInstanceCreateInfoUnion,
}

/// The union of [`LayerInstanceCreateInfo`].
#[repr(C)]
pub union LayerInstanceCreateInfoUnion {
    /// `pLayerInfo`, valid for [`LAYER_LINK_INFO`].
    pub p_layer_info: *mut LayerInstanceLink,
    /// The largest of the others, `layerDevice`: two function pointers.
    _layer_device: [vk::PFN_vkVoidFunction; 2],
}

/// `VkLayerDeviceCreateInfo` (sType `VK_STRUCTURE_TYPE_LOADER_DEVICE_CREATE_INFO`).
#[repr(C)]
pub struct LayerDeviceCreateInfo {
    pub s_type: vk::StructureType,
    pub p_next: *const c_void,
    pub function: LayerFunction,
    pub u: LayerDeviceCreateInfoUnion,
}

/// The union of [`LayerDeviceCreateInfo`].
#[repr(C)]
pub union LayerDeviceCreateInfoUnion {
    /// `pLayerInfo`, valid for [`LAYER_LINK_INFO`].
    pub p_layer_info: *mut LayerDeviceLink,
    /// `pfnSetDeviceLoaderData`.
    _set_device_loader_data: vk::PFN_vkVoidFunction,
}

/// `VkNegotiateLayerInterface`: the loader fills in its interface version, the layer answers with
/// its own and its `vkGet*ProcAddr`.
#[repr(C)]
pub struct NegotiateLayerInterface {
    pub s_type: NegotiateLayerStructType,
    pub p_next: *mut c_void,
    pub loader_layer_interface_version: u32,
    pub pfn_get_instance_proc_addr: Option<vk::PFN_vkGetInstanceProcAddr>,
    pub pfn_get_device_proc_addr: Option<vk::PFN_vkGetDeviceProcAddr>,
    pub pfn_get_physical_device_proc_addr: PfnGetPhysicalDeviceProcAddr,
}

/// A create info that the loader chains for layers, found by [`find_link_info`].
pub trait LayerCreateInfo {
    const S_TYPE: vk::StructureType;
    fn function(&self) -> LayerFunction;
}

impl LayerCreateInfo for LayerInstanceCreateInfo {
    const S_TYPE: vk::StructureType = vk::StructureType::LOADER_INSTANCE_CREATE_INFO;
    fn function(&self) -> LayerFunction {
        self.function
    }
}

impl LayerCreateInfo for LayerDeviceCreateInfo {
    const S_TYPE: vk::StructureType = vk::StructureType::LOADER_DEVICE_CREATE_INFO;
    fn function(&self) -> LayerFunction {
        self.function
    }
}

/// The link info the loader put in a create info's `pNext` chain: the `T` with
/// [`LAYER_LINK_INFO`]. It is `*mut` because the layer advances it before calling down, as the
/// loader expects, though the create info reaches the layer as `*const`.
///
/// # Safety
/// `p_next` is null or a valid Vulkan `pNext` chain.
pub unsafe fn find_link_info<T: LayerCreateInfo>(p_next: *const c_void) -> Option<*mut T> {
    let mut next = p_next.cast::<vk::BaseInStructure<'_>>();
    while let Some(header) = unsafe { next.as_ref() } {
        if header.s_type == T::S_TYPE && unsafe { &*next.cast::<T>() }.function() == LAYER_LINK_INFO {
            return Some(next.cast_mut().cast());
        }
        next = header.p_next;
    }
    None
}

#[cfg(all(test, target_pointer_width = "64"))]
mod tests {
    use std::mem::{offset_of, size_of};

    use super::*;

    /// The offsets and sizes of `vk_layer.h` on a 64-bit target (C's layout, worked out by hand).
    #[test]
    fn layout_matches_vk_layer_h() {
        assert_eq!(size_of::<LayerInstanceLink>(), 24);
        assert_eq!(size_of::<LayerDeviceLink>(), 24);
        assert_eq!(offset_of!(LayerInstanceCreateInfo, p_next), 8);
        assert_eq!(offset_of!(LayerInstanceCreateInfo, function), 16);
        assert_eq!(offset_of!(LayerInstanceCreateInfo, u), 24);
        assert_eq!(size_of::<LayerInstanceCreateInfo>(), 40);
        assert_eq!(offset_of!(LayerDeviceCreateInfo, u), 24);
        assert_eq!(size_of::<LayerDeviceCreateInfo>(), 32);
        assert_eq!(offset_of!(NegotiateLayerInterface, loader_layer_interface_version), 16);
        assert_eq!(offset_of!(NegotiateLayerInterface, pfn_get_instance_proc_addr), 24);
        assert_eq!(offset_of!(NegotiateLayerInterface, pfn_get_physical_device_proc_addr), 40);
        assert_eq!(size_of::<NegotiateLayerInterface>(), 48);
    }
}
