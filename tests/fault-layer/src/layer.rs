//! The layer's entry points. Each instance and device is found by its dispatch key, the loader's
//! dispatch pointer in the first word of the object a dispatchable handle points at: a physical
//! device shares its instance's key (so `vkCreateDevice` finds the instance it calls down with) and
//! a queue or command buffer its device's. Nothing here panics, since a panic cannot unwind into
//! the loader's C (Rust would abort the process), and nothing prints.
//!
//! The exported symbols only forward to private functions, and those are what the layer hands
//! out: a pointer to an exported symbol could resolve, through the dynamic linker, to the loader's
//! own function of the same name.

use std::collections::HashMap;
use std::ffi::{CStr, OsStr, c_char};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{LazyLock, Mutex, MutexGuard, PoisonError};

use ash::vk;

use crate::vk_layer::{
    LAYER_NEGOTIATE_INTERFACE_STRUCT, LayerDeviceCreateInfo, LayerInstanceCreateInfo, NegotiateLayerInterface,
    find_link_info,
};

/// The next element of the chain below one instance.
struct NextInstance {
    instance: vk::Instance,
    get_instance_proc_addr: vk::PFN_vkGetInstanceProcAddr,
    destroy_instance: Option<vk::PFN_vkDestroyInstance>,
}

/// The next element of the chain below one device.
struct NextDevice {
    get_device_proc_addr: vk::PFN_vkGetDeviceProcAddr,
    destroy_device: Option<vk::PFN_vkDestroyDevice>,
    wait_for_fences: Option<vk::PFN_vkWaitForFences>,
}

static INSTANCES: LazyLock<Mutex<HashMap<usize, NextInstance>>> = LazyLock::new(Default::default);
static DEVICES: LazyLock<Mutex<HashMap<usize, NextDevice>>> = LazyLock::new(Default::default);

/// `vkWaitForFences` calls so far, on every device of the process.
static WAITS: AtomicU64 = AtomicU64::new(0);

/// The call of `vkWaitForFences` from which on every one is lost, counting from 1
/// ([`crate::LOSE_AT_VAR`], read by each `vkCreateInstance`).
static LOSE_AT: AtomicU64 = AtomicU64::new(1);

/// [`crate::LOSE_AT_VAR`]'s value: 1 when unset, `None` unless a whole number from 1 up.
fn parse_lose_at(value: Option<&OsStr>) -> Option<u64> {
    match value {
        None => Some(1),
        Some(value) => value.to_str()?.trim().parse().ok().filter(|&n| n >= 1),
    }
}

/// The map's contents stay consistent whatever a thread holding the lock did, so a poisoned lock is
/// taken as it is.
fn lock<T>(map: &Mutex<T>) -> MutexGuard<'_, T> {
    map.lock().unwrap_or_else(PoisonError::into_inner)
}

/// The dispatch key of a dispatchable handle; `None` for a null one.
///
/// # Safety
/// A non-null `handle` is a live dispatchable object created through the loader.
unsafe fn dispatch_key(handle: impl vk::Handle) -> Option<usize> {
    let object = handle.as_raw() as usize as *const usize;
    (!object.is_null()).then(|| unsafe { *object })
}

/// The command `$name` (a C string literal) of the next element through `$gpa`, its
/// `vkGet*ProcAddr`, as the function pointer type `$pfn`.
macro_rules! next_fn {
    ($gpa:expr, $handle:expr, $name:literal as $pfn:ty) => {
        unsafe { ($gpa)($handle, $name.as_ptr()) }
            .map(|f| unsafe { std::mem::transmute::<unsafe extern "system" fn(), $pfn>(f) })
    };
}

/// One of this layer's functions, checked against the command's type `$pfn`, as the loader's
/// untyped function pointer.
macro_rules! void_fn {
    ($f:expr, $pfn:ty) => {
        Some(unsafe { std::mem::transmute::<$pfn, unsafe extern "system" fn()>($f) })
    };
}

/// This layer's device-level commands by name.
fn device_command(name: &CStr) -> vk::PFN_vkVoidFunction {
    match name.to_bytes() {
        b"vkGetDeviceProcAddr" => void_fn!(get_device_proc_addr, vk::PFN_vkGetDeviceProcAddr),
        b"vkDestroyDevice" => void_fn!(destroy_device, vk::PFN_vkDestroyDevice),
        b"vkWaitForFences" => void_fn!(wait_for_fences, vk::PFN_vkWaitForFences),
        _ => None,
    }
}

/// This layer's commands by name, the device-level ones included.
fn instance_command(name: &CStr) -> vk::PFN_vkVoidFunction {
    match name.to_bytes() {
        b"vkGetInstanceProcAddr" => void_fn!(get_instance_proc_addr, vk::PFN_vkGetInstanceProcAddr),
        b"vkCreateInstance" => void_fn!(create_instance, vk::PFN_vkCreateInstance),
        b"vkDestroyInstance" => void_fn!(destroy_instance, vk::PFN_vkDestroyInstance),
        b"vkCreateDevice" => void_fn!(create_device, vk::PFN_vkCreateDevice),
        _ => device_command(name),
    }
}

unsafe extern "system" fn get_instance_proc_addr(
    instance: vk::Instance,
    name: *const c_char,
) -> vk::PFN_vkVoidFunction {
    if name.is_null() {
        return None;
    }
    let name = unsafe { CStr::from_ptr(name) };
    if let Some(f) = instance_command(name) {
        return Some(f);
    }
    let key = unsafe { dispatch_key(instance) }?;
    let next = lock(&INSTANCES).get(&key).map(|next| next.get_instance_proc_addr)?;
    unsafe { next(instance, name.as_ptr()) }
}

unsafe extern "system" fn get_device_proc_addr(device: vk::Device, name: *const c_char) -> vk::PFN_vkVoidFunction {
    if name.is_null() {
        return None;
    }
    let name = unsafe { CStr::from_ptr(name) };
    if let Some(f) = device_command(name) {
        return Some(f);
    }
    let key = unsafe { dispatch_key(device) }?;
    let next = lock(&DEVICES).get(&key).map(|next| next.get_device_proc_addr)?;
    unsafe { next(device, name.as_ptr()) }
}

unsafe extern "system" fn create_instance(
    create_info: *const vk::InstanceCreateInfo<'_>,
    allocator: *const vk::AllocationCallbacks<'_>,
    p_instance: *mut vk::Instance,
) -> vk::Result {
    let Some(info) = (unsafe { create_info.as_ref() }) else { return vk::Result::ERROR_INITIALIZATION_FAILED };
    let Some(lose_at) = parse_lose_at(std::env::var_os(crate::LOSE_AT_VAR).as_deref()) else {
        return vk::Result::ERROR_INITIALIZATION_FAILED;
    };
    let Some(link_info) = (unsafe { find_link_info::<LayerInstanceCreateInfo>(info.p_next) }) else {
        return vk::Result::ERROR_INITIALIZATION_FAILED;
    };
    let Some(link) = (unsafe { (*link_info).u.p_layer_info.as_ref() }) else {
        return vk::Result::ERROR_INITIALIZATION_FAILED;
    };
    let Some(gipa) = link.pfn_next_get_instance_proc_addr else { return vk::Result::ERROR_INITIALIZATION_FAILED };
    let Some(create) = next_fn!(gipa, vk::Instance::null(), c"vkCreateInstance" as vk::PFN_vkCreateInstance) else {
        return vk::Result::ERROR_INITIALIZATION_FAILED;
    };
    // The next element reads the link after this one.
    unsafe { (*link_info).u.p_layer_info = link.p_next };
    let result = unsafe { create(create_info, allocator, p_instance) };
    if result != vk::Result::SUCCESS {
        return result;
    }
    LOSE_AT.store(lose_at, Ordering::Relaxed);
    let instance = unsafe { *p_instance };
    let next = NextInstance {
        instance,
        get_instance_proc_addr: gipa,
        destroy_instance: next_fn!(gipa, instance, c"vkDestroyInstance" as vk::PFN_vkDestroyInstance),
    };
    if let Some(key) = unsafe { dispatch_key(instance) } {
        lock(&INSTANCES).insert(key, next);
    }
    result
}

unsafe extern "system" fn destroy_instance(instance: vk::Instance, allocator: *const vk::AllocationCallbacks<'_>) {
    let Some(key) = (unsafe { dispatch_key(instance) }) else { return };
    let next = lock(&INSTANCES).remove(&key);
    if let Some(destroy) = next.and_then(|next| next.destroy_instance) {
        unsafe { destroy(instance, allocator) };
    }
}

unsafe extern "system" fn create_device(
    physical_device: vk::PhysicalDevice,
    create_info: *const vk::DeviceCreateInfo<'_>,
    allocator: *const vk::AllocationCallbacks<'_>,
    p_device: *mut vk::Device,
) -> vk::Result {
    let Some(info) = (unsafe { create_info.as_ref() }) else { return vk::Result::ERROR_INITIALIZATION_FAILED };
    let Some(link_info) = (unsafe { find_link_info::<LayerDeviceCreateInfo>(info.p_next) }) else {
        return vk::Result::ERROR_INITIALIZATION_FAILED;
    };
    let Some(link) = (unsafe { (*link_info).u.p_layer_info.as_ref() }) else {
        return vk::Result::ERROR_INITIALIZATION_FAILED;
    };
    let (Some(gipa), Some(gdpa)) = (link.pfn_next_get_instance_proc_addr, link.pfn_next_get_device_proc_addr) else {
        return vk::Result::ERROR_INITIALIZATION_FAILED;
    };
    let key = unsafe { dispatch_key(physical_device) };
    let instance = key.and_then(|key| lock(&INSTANCES).get(&key).map(|next| next.instance));
    let Some(create) = next_fn!(gipa, instance.unwrap_or_default(), c"vkCreateDevice" as vk::PFN_vkCreateDevice) else {
        return vk::Result::ERROR_INITIALIZATION_FAILED;
    };
    unsafe { (*link_info).u.p_layer_info = link.p_next };
    let result = unsafe { create(physical_device, create_info, allocator, p_device) };
    if result != vk::Result::SUCCESS {
        return result;
    }
    let device = unsafe { *p_device };
    let next = NextDevice {
        get_device_proc_addr: gdpa,
        destroy_device: next_fn!(gdpa, device, c"vkDestroyDevice" as vk::PFN_vkDestroyDevice),
        wait_for_fences: next_fn!(gdpa, device, c"vkWaitForFences" as vk::PFN_vkWaitForFences),
    };
    if let Some(key) = unsafe { dispatch_key(device) } {
        lock(&DEVICES).insert(key, next);
    }
    result
}

unsafe extern "system" fn destroy_device(device: vk::Device, allocator: *const vk::AllocationCallbacks<'_>) {
    let Some(key) = (unsafe { dispatch_key(device) }) else { return };
    let next = lock(&DEVICES).remove(&key);
    if let Some(destroy) = next.and_then(|next| next.destroy_device) {
        unsafe { destroy(device, allocator) };
    }
}

/// From the [`LOSE_AT`]th call on, the device is lost at once, as after a real loss, while the
/// work may still be running.
unsafe extern "system" fn wait_for_fences(
    device: vk::Device,
    fence_count: u32,
    p_fences: *const vk::Fence,
    wait_all: vk::Bool32,
    timeout: u64,
) -> vk::Result {
    let call = WAITS.fetch_add(1, Ordering::Relaxed).saturating_add(1);
    if call >= LOSE_AT.load(Ordering::Relaxed) {
        return vk::Result::ERROR_DEVICE_LOST;
    }
    let key = unsafe { dispatch_key(device) };
    let next = key.and_then(|key| lock(&DEVICES).get(&key).and_then(|next| next.wait_for_fences));
    match next {
        Some(wait) => unsafe { wait(device, fence_count, p_fences, wait_all, timeout) },
        // Not a device of this layer's: there is nothing to wait with.
        None => vk::Result::ERROR_DEVICE_LOST,
    }
}

/// Interface version 2: the loader takes the two `vkGet*ProcAddr` from here rather than by
/// symbol name. An older loader finds the exported symbols.
///
/// # Safety
/// Called by the loader with a valid struct.
#[unsafe(no_mangle)]
#[allow(non_snake_case)]
pub unsafe extern "system" fn vkNegotiateLoaderLayerInterfaceVersion(
    version: *mut NegotiateLayerInterface,
) -> vk::Result {
    let Some(version) = (unsafe { version.as_mut() }) else { return vk::Result::ERROR_INITIALIZATION_FAILED };
    if version.s_type != LAYER_NEGOTIATE_INTERFACE_STRUCT {
        return vk::Result::ERROR_INITIALIZATION_FAILED;
    }
    if version.loader_layer_interface_version >= 2 {
        version.loader_layer_interface_version = 2;
        version.pfn_get_instance_proc_addr = Some(get_instance_proc_addr);
        version.pfn_get_device_proc_addr = Some(get_device_proc_addr);
        version.pfn_get_physical_device_proc_addr = None;
    }
    vk::Result::SUCCESS
}

/// # Safety
/// The contract of `vkGetInstanceProcAddr`.
#[unsafe(no_mangle)]
#[allow(non_snake_case)]
pub unsafe extern "system" fn vkGetInstanceProcAddr(
    instance: vk::Instance,
    name: *const c_char,
) -> vk::PFN_vkVoidFunction {
    unsafe { get_instance_proc_addr(instance, name) }
}

/// # Safety
/// The contract of `vkGetDeviceProcAddr`.
#[unsafe(no_mangle)]
#[allow(non_snake_case)]
pub unsafe extern "system" fn vkGetDeviceProcAddr(device: vk::Device, name: *const c_char) -> vk::PFN_vkVoidFunction {
    unsafe { get_device_proc_addr(device, name) }
}

#[cfg(test)]
mod tests {
    use std::ffi::OsStr;

    use super::parse_lose_at;

    #[test]
    fn lose_at_is_1_by_default_and_a_whole_number_from_1() {
        assert_eq!(parse_lose_at(None), Some(1));
        assert_eq!(parse_lose_at(Some(OsStr::new("1"))), Some(1));
        assert_eq!(parse_lose_at(Some(OsStr::new(" 25 "))), Some(25));
        for bad in ["0", "-1", "", "two", "1.5"] {
            assert_eq!(parse_lose_at(Some(OsStr::new(bad))), None, "{bad:?}");
        }
    }
}
