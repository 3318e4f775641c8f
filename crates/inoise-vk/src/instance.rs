//! Loader, instance and the debug-utils message collector.
//!
//! Validation messages are pushed into a shared `Vec` instead of printed, so
//! tests can assert that a whole run was clean. The messenger is also chained
//! into `VkInstanceCreateInfo` so instance creation and destruction are covered.
//! Only warnings and errors are collected: info messages are status banners.

use std::ffi::{CStr, c_void};
use std::fmt;
use std::sync::{Arc, Mutex};

use ash::vk;

use crate::device::{self, DeviceInfo};
use crate::error::{Error, Result, VkContext};

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

/// How bad a [`ValidationMessage`] is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Severity {
    /// Possible misuse or performance problem.
    Warning,
    /// Invalid API usage.
    Error,
}

/// One message delivered by `VK_EXT_debug_utils`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ValidationMessage {
    /// Severity of the message.
    pub severity: Severity,
    /// The VUID or message id name, e.g. `VUID-vkCmdDispatch-None-02697`.
    pub id_name: String,
    /// Full text of the message.
    pub message: String,
}

impl fmt::Display for ValidationMessage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "[{:?}] {}: {}", self.severity, self.id_name, self.message)
    }
}

pub(crate) type Messages = Arc<Mutex<Vec<ValidationMessage>>>;

unsafe extern "system" fn collect(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut c_void,
) -> vk::Bool32 {
    let severity = if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR) {
        Severity::Error
    } else {
        Severity::Warning
    };
    if data.is_null() || user.is_null() {
        return vk::FALSE;
    }
    // SAFETY: the loader passes a valid callback struct; `user` is the
    // `Mutex` inside the `Messages` Arc that `InstanceGuard` keeps alive
    // until after the messenger and instance are destroyed.
    let (data, sink) = unsafe { (&*data, &*(user as *const Mutex<Vec<ValidationMessage>>)) };
    let text = |s: Option<&CStr>| s.map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    // SAFETY: the pointers inside `data` are valid for the callback's duration.
    let (id_name, message) = unsafe { (text(data.message_id_name_as_c_str()), text(data.message_as_c_str())) };
    // A poisoned lock only means a reader panicked; never panic across FFI.
    if let Ok(mut v) = sink.lock() {
        v.push(ValidationMessage { severity, id_name, message });
    }
    vk::FALSE
}

/// Owns the loader, the instance and the messenger; destroys them on drop.
pub(crate) struct InstanceGuard {
    pub(crate) entry: ash::Entry,
    pub(crate) instance: ash::Instance,
    debug: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    pub(crate) messages: Messages,
}

impl InstanceGuard {
    /// Load Vulkan and create an instance, with validation if asked.
    pub(crate) fn new(validation: bool) -> Result<Self> {
        // SAFETY: loading the system loader library; ash checks the symbols.
        let entry = unsafe { ash::Entry::load() }.map_err(|e| Error::LoaderNotFound(e.to_string()))?;
        // SAFETY: plain queries on a loaded entry.
        let loader_version = unsafe { entry.try_enumerate_instance_version() }
            .vk("vkEnumerateInstanceVersion")?
            .unwrap_or(vk::API_VERSION_1_0);
        if loader_version < vk::API_VERSION_1_1 {
            return Err(Error::NoDevice(format!(
                "the loader only supports Vulkan {}.{}, 1.1 is required",
                vk::api_version_major(loader_version),
                vk::api_version_minor(loader_version)
            )));
        }
        let api_version = loader_version.min(vk::API_VERSION_1_3);

        let mut layers = Vec::new();
        let mut extensions = Vec::new();
        if validation {
            check_validation_support(&entry)?;
            layers.push(VALIDATION_LAYER.as_ptr());
            extensions.push(ash::ext::debug_utils::NAME.as_ptr());
        }

        let messages: Messages = Arc::default();
        let mut messenger_info = vk::DebugUtilsMessengerCreateInfoEXT::default()
            // Info and verbose are layer status and loader chatter (e.g. the
            // "Khronos Validation Layer Active" banner), never findings.
            .message_severity(
                vk::DebugUtilsMessageSeverityFlagsEXT::WARNING | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR,
            )
            .message_type(
                vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                    | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                    | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
            )
            .pfn_user_callback(Some(collect))
            .user_data(Arc::as_ptr(&messages) as *mut c_void);

        let app = vk::ApplicationInfo::default()
            .application_name(c"inoise")
            .engine_name(c"inoise-vk")
            .api_version(api_version);
        let mut info = vk::InstanceCreateInfo::default()
            .application_info(&app)
            .enabled_layer_names(&layers)
            .enabled_extension_names(&extensions);
        if validation {
            info = info.push_next(&mut messenger_info);
        }
        // SAFETY: all pointers in `info` outlive the call.
        let instance = unsafe { entry.create_instance(&info, None) }.map_err(|r| match r {
            vk::Result::ERROR_INCOMPATIBLE_DRIVER | vk::Result::ERROR_INITIALIZATION_FAILED => {
                Error::NoDevice(format!("vkCreateInstance returned {r}"))
            }
            r => Error::Vk { call: "vkCreateInstance", result: r },
        })?;
        let mut guard = InstanceGuard { entry, instance, debug: None, messages };
        if validation {
            let du = ash::ext::debug_utils::Instance::new(&guard.entry, &guard.instance);
            // SAFETY: the instance was created with VK_EXT_debug_utils enabled.
            let m = unsafe { du.create_debug_utils_messenger(&messenger_info, None) }
                .vk("vkCreateDebugUtilsMessengerEXT")?;
            guard.debug = Some((du, m));
        }
        Ok(guard)
    }

    /// All physical devices with their descriptions, in loader order.
    pub(crate) fn devices(&self) -> Result<Vec<(vk::PhysicalDevice, DeviceInfo)>> {
        // SAFETY: valid instance.
        let pds = match unsafe { self.instance.enumerate_physical_devices() } {
            Ok(pds) => pds,
            Err(vk::Result::ERROR_INITIALIZATION_FAILED) => Vec::new(),
            Err(r) => {
                return Err(Error::Vk { call: "vkEnumeratePhysicalDevices", result: r });
            }
        };
        if pds.is_empty() {
            return Err(Error::NoDevice("vkEnumeratePhysicalDevices found none".into()));
        }
        pds.into_iter().enumerate().map(|(i, pd)| Ok((pd, device::query(&self.instance, pd, i)?))).collect()
    }
}

fn check_validation_support(entry: &ash::Entry) -> Result<()> {
    // SAFETY: plain queries on a loaded entry.
    let layers = unsafe { entry.enumerate_instance_layer_properties() }.vk("vkEnumerateInstanceLayerProperties")?;
    if !layers.iter().any(|l| l.layer_name_as_c_str() == Ok(VALIDATION_LAYER)) {
        return Err(Error::ValidationUnavailable("VK_LAYER_KHRONOS_validation"));
    }
    let has_debug_utils = |layer: Option<&CStr>| -> Result<bool> {
        // SAFETY: plain query; `layer` is a valid C string if present.
        let exts = unsafe { entry.enumerate_instance_extension_properties(layer) }
            .vk("vkEnumerateInstanceExtensionProperties")?;
        Ok(exts.iter().any(|e| e.extension_name_as_c_str() == Ok(ash::ext::debug_utils::NAME)))
    };
    if !(has_debug_utils(None)? || has_debug_utils(Some(VALIDATION_LAYER))?) {
        return Err(Error::ValidationUnavailable("VK_EXT_debug_utils"));
    }
    Ok(())
}

impl Drop for InstanceGuard {
    fn drop(&mut self) {
        // SAFETY: every child object (device, buffers, ...) is dropped before
        // this guard, see the field order of `context::Inner`.
        unsafe {
            if let Some((du, m)) = self.debug.take() {
                du.destroy_debug_utils_messenger(m, None);
            }
            self.instance.destroy_instance(None);
        }
    }
}

/// Describe every Vulkan device, using a throwaway instance without validation.
pub fn list_devices() -> Result<Vec<DeviceInfo>> {
    let guard = InstanceGuard::new(false)?;
    Ok(guard.devices()?.into_iter().map(|(_, i)| i).collect())
}
