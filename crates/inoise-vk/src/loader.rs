//! The Vulkan commands whose loader entry points hold the loader's global lock, called so
//! that a C++ exception thrown beneath one of them ends the process where it is thrown.
//!
//! The validation layer is C++. When one of its allocations fails (under an address space
//! limited with `RLIMIT_AS`, say), `operator new` throws `std::bad_alloc` out of the
//! layer's entry point. The loader is C and does not see the exception pass, so a command
//! that took its lock (`vkCreateInstance`, `vkCreateDevice`, ...) leaves the lock held for
//! good. Called the way ash calls it, the exception would go on through Rust frames, running
//! their drops on its way to the top of the stack (where Rust aborts on any foreign
//! exception), and the first drop that calls the loader, such as `vkDestroyDevice` of a
//! device opened earlier, would wait on that lock for ever. So each command here is called
//! through a pointer declared `"system-unwind"` inside a function that cannot unwind
//! (`extern "C"`): the exception stops in that frame, and Rust aborts the process with
//! "panic in a function that cannot unwind" before any drop runs.
//!
//! The other commands take no loader lock: an exception from them unwinds into Rust as ash
//! calls them, and ends at the top of the stack in the same abort.

use std::ffi::c_char;
use std::mem::transmute;
use std::ptr;

use ash::prelude::VkResult;
use ash::vk;

/// Runs `f`, which calls Vulkan through `"system-unwind"` pointers, in a frame that cannot
/// unwind: anything unwinding out of `f` aborts the process here.
#[allow(improper_ctypes_definitions)] // Called from Rust only: the ABI is what stops the unwinding.
extern "C" fn no_unwind<R>(f: impl FnOnce() -> R) -> R {
    f()
}

type CreateInstance = unsafe extern "system-unwind" fn(
    *const vk::InstanceCreateInfo<'_>,
    *const vk::AllocationCallbacks<'_>,
    *mut vk::Instance,
) -> vk::Result;
type DestroyInstance = unsafe extern "system-unwind" fn(vk::Instance, *const vk::AllocationCallbacks<'_>);
type EnumeratePhysicalDevices =
    unsafe extern "system-unwind" fn(vk::Instance, *mut u32, *mut vk::PhysicalDevice) -> vk::Result;
type EnumerateDeviceExtensionProperties = unsafe extern "system-unwind" fn(
    vk::PhysicalDevice,
    *const c_char,
    *mut u32,
    *mut vk::ExtensionProperties,
) -> vk::Result;
type CreateDevice = unsafe extern "system-unwind" fn(
    vk::PhysicalDevice,
    *const vk::DeviceCreateInfo<'_>,
    *const vk::AllocationCallbacks<'_>,
    *mut vk::Device,
) -> vk::Result;
type DestroyDevice = unsafe extern "system-unwind" fn(vk::Device, *const vk::AllocationCallbacks<'_>);
type CreateMessenger = unsafe extern "system-unwind" fn(
    vk::Instance,
    *const vk::DebugUtilsMessengerCreateInfoEXT<'_>,
    *const vk::AllocationCallbacks<'_>,
    *mut vk::DebugUtilsMessengerEXT,
) -> vk::Result;
type DestroyMessenger =
    unsafe extern "system-unwind" fn(vk::Instance, vk::DebugUtilsMessengerEXT, *const vk::AllocationCallbacks<'_>);

/// `vkCreateInstance`, without allocation callbacks.
///
/// # Safety
/// As [`ash::Entry::create_instance`].
pub(crate) unsafe fn create_instance(entry: &ash::Entry, info: &vk::InstanceCreateInfo<'_>) -> VkResult<ash::Instance> {
    // SAFETY: the same function, declared able to unwind, which it is.
    let f: CreateInstance = unsafe { transmute(entry.fp_v1_0().create_instance) };
    let mut raw = vk::Instance::null();
    // SAFETY: `info` and `raw` outlive the call (the caller's contract).
    no_unwind(|| unsafe { f(info, ptr::null(), &mut raw) }).result()?;
    // SAFETY: `raw` was just created from this entry.
    Ok(unsafe { ash::Instance::load(entry.static_fn(), raw) })
}

/// `vkDestroyInstance`.
///
/// # Safety
/// As [`ash::Instance::destroy_instance`].
pub(crate) unsafe fn destroy_instance(instance: &ash::Instance) {
    // SAFETY: the same function, declared able to unwind.
    let f: DestroyInstance = unsafe { transmute(instance.fp_v1_0().destroy_instance) };
    // SAFETY: the caller's contract.
    no_unwind(|| unsafe { f(instance.handle(), ptr::null()) });
}

/// `vkEnumeratePhysicalDevices`, all of them.
///
/// # Safety
/// As [`ash::Instance::enumerate_physical_devices`].
pub(crate) unsafe fn enumerate_physical_devices(instance: &ash::Instance) -> VkResult<Vec<vk::PhysicalDevice>> {
    // SAFETY: the same function, declared able to unwind.
    let f: EnumeratePhysicalDevices = unsafe { transmute(instance.fp_v1_0().enumerate_physical_devices) };
    // SAFETY: `count` and `data` (with room for `count`) outlive each call.
    read_all(|count, data| no_unwind(|| unsafe { f(instance.handle(), count, data) }))
}

/// `vkEnumerateDeviceExtensionProperties` of the device itself (no layer).
///
/// # Safety
/// As [`ash::Instance::enumerate_device_extension_properties`].
pub(crate) unsafe fn enumerate_device_extension_properties(
    instance: &ash::Instance,
    pd: vk::PhysicalDevice,
) -> VkResult<Vec<vk::ExtensionProperties>> {
    // SAFETY: the same function, declared able to unwind.
    let f: EnumerateDeviceExtensionProperties =
        unsafe { transmute(instance.fp_v1_0().enumerate_device_extension_properties) };
    // SAFETY: `count` and `data` (with room for `count`) outlive each call.
    read_all(|count, data| no_unwind(|| unsafe { f(pd, ptr::null(), count, data) }))
}

/// `vkCreateDevice`, without allocation callbacks.
///
/// # Safety
/// As [`ash::Instance::create_device`].
pub(crate) unsafe fn create_device(
    instance: &ash::Instance,
    pd: vk::PhysicalDevice,
    info: &vk::DeviceCreateInfo<'_>,
) -> VkResult<ash::Device> {
    // SAFETY: the same function, declared able to unwind.
    let f: CreateDevice = unsafe { transmute(instance.fp_v1_0().create_device) };
    let mut raw = vk::Device::null();
    // SAFETY: `info` and `raw` outlive the call (the caller's contract).
    no_unwind(|| unsafe { f(pd, info, ptr::null(), &mut raw) }).result()?;
    // SAFETY: `raw` was just created from this instance.
    Ok(unsafe { ash::Device::load(instance.fp_v1_0(), raw) })
}

/// `vkDestroyDevice`.
///
/// # Safety
/// As [`ash::Device::destroy_device`].
pub(crate) unsafe fn destroy_device(device: &ash::Device) {
    // SAFETY: the same function, declared able to unwind.
    let f: DestroyDevice = unsafe { transmute(device.fp_v1_0().destroy_device) };
    // SAFETY: the caller's contract.
    no_unwind(|| unsafe { f(device.handle(), ptr::null()) });
}

/// `vkCreateDebugUtilsMessengerEXT`, without allocation callbacks.
///
/// # Safety
/// As [`ash::ext::debug_utils::Instance::create_debug_utils_messenger`].
pub(crate) unsafe fn create_messenger(
    du: &ash::ext::debug_utils::Instance,
    info: &vk::DebugUtilsMessengerCreateInfoEXT<'_>,
) -> VkResult<vk::DebugUtilsMessengerEXT> {
    // SAFETY: the same function, declared able to unwind.
    let f: CreateMessenger = unsafe { transmute(du.fp().create_debug_utils_messenger_ext) };
    let mut raw = vk::DebugUtilsMessengerEXT::null();
    // SAFETY: `info` and `raw` outlive the call (the caller's contract).
    no_unwind(|| unsafe { f(du.instance(), info, ptr::null(), &mut raw) }).result_with_success(raw)
}

/// `vkDestroyDebugUtilsMessengerEXT`.
///
/// # Safety
/// As [`ash::ext::debug_utils::Instance::destroy_debug_utils_messenger`].
pub(crate) unsafe fn destroy_messenger(du: &ash::ext::debug_utils::Instance, messenger: vk::DebugUtilsMessengerEXT) {
    // SAFETY: the same function, declared able to unwind.
    let f: DestroyMessenger = unsafe { transmute(du.fp().destroy_debug_utils_messenger_ext) };
    // SAFETY: the caller's contract.
    no_unwind(|| unsafe { f(du.instance(), messenger, ptr::null()) });
}

/// The two-call idiom: `call(&mut count, null)`, then `call(&mut count, data)` until the
/// list stops growing between the two (`VK_INCOMPLETE`).
fn read_all<T: Default + Clone>(mut call: impl FnMut(*mut u32, *mut T) -> vk::Result) -> VkResult<Vec<T>> {
    loop {
        let mut count = 0;
        call(&mut count, ptr::null_mut()).result()?;
        let mut data = vec![T::default(); count as usize];
        match call(&mut count, data.as_mut_ptr()) {
            vk::Result::INCOMPLETE => continue,
            r => r.result()?,
        }
        data.truncate(count as usize);
        return Ok(data);
    }
}

#[cfg(all(test, unix))]
mod tests {
    use std::os::unix::process::ExitStatusExt;
    use std::process::Command;

    use super::no_unwind;

    const CHILD: &str = "INOISE_VK_NO_UNWIND_CHILD";
    const NAME: &str = "loader::tests::an_unwind_out_of_a_command_aborts_before_any_drop";

    /// What stops the exception, shown with a Rust panic standing in for it (both unwind
    /// through the same landing pads): a command declared as ash declares it, called as
    /// this module calls it, panics with a value that needs dropping above the call. The
    /// process aborts in the barrier (SIGABRT, Rust's "panic in a function that cannot
    /// unwind"), and the drop never runs. Run in a child, since the test's process ends.
    #[test]
    fn an_unwind_out_of_a_command_aborts_before_any_drop() {
        if std::env::var_os(CHILD).is_some() {
            child();
        }
        let exe = std::env::current_exe().expect("the test binary");
        let out = Command::new(exe)
            .args(["--exact", NAME, "--nocapture", "--test-threads=1"])
            .env(CHILD, "1")
            .output()
            .expect("run the test binary");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.signal(), Some(libc::SIGABRT), "{}:\n{stderr}", out.status);
        assert!(stderr.contains("the command threw"), "{stderr}");
        assert!(stderr.contains("panic in a function that cannot unwind"), "{stderr}");
        assert!(!stderr.contains("dropped"), "a drop ran while unwinding:\n{stderr}");
    }

    fn child() {
        struct Loud;
        impl Drop for Loud {
            fn drop(&mut self) {
                eprintln!("dropped");
            }
        }
        extern "system-unwind" fn throws(_: u32) -> u32 {
            panic!("the command threw")
        }
        type Unwinding = unsafe extern "system-unwind" fn(u32) -> u32;
        type Declared = unsafe extern "system" fn(u32) -> u32;
        // As ash types a command, and opaque, as a pointer from the loader is.
        let command = std::hint::black_box(unsafe { std::mem::transmute::<Unwinding, Declared>(throws) });
        let _loud = Loud;
        // SAFETY: the same function, declared able to unwind, which it is.
        let f: Unwinding = unsafe { std::mem::transmute(command) };
        // SAFETY: `throws` has no preconditions.
        no_unwind(|| unsafe { f(1) });
        unreachable!("the command returned");
    }
}
