//! Loader, instance and the debug-utils message collector.
//!
//! Validation messages are pushed into a shared `Vec` instead of printed, so
//! tests can assert that a whole run was clean. The messenger is also chained
//! into `VkInstanceCreateInfo` so instance creation and destruction are covered.
//! Only warnings and errors are collected: info messages are status banners.
//!
//! The same messenger hears the loader, which reports on the environment, not
//! on our use of the API: with `VK_INSTANCE_LAYERS` set (to any value, even
//! `VK_LAYER_KHRONOS_validation`) it sends, twice, a warning of type GENERAL,
//! id `Loader Message`: "env var 'VK_INSTANCE_LAYERS' defined and adding layers
//! ..." (loader 1.3.239; a layer that does not exist draws nothing more). The
//! validation layer gives every warning and error the VALIDATION type and its
//! performance warnings the PERFORMANCE type (`DebugReportFlagsToAnnotFlags`
//! in its logging code), as the loader does for its own API-usage checks. So a
//! message with either type is a finding; a GENERAL-only one is a note, kept
//! apart ([`crate::Context::take_notes`]) so that a loader remark cannot fail
//! a check.
//!
//! The layer's best-practices checks (enabled by the user, e.g. with
//! `VK_LAYER_ENABLES=VK_VALIDATION_FEATURE_ENABLE_BEST_PRACTICES_EXT`) send
//! warnings of the same types, with ids that name them (`UNASSIGNED-BestPractices-...`
//! on 1.3.239, `BestPractices-...` on newer layers): advice on style and speed
//! ("the debug-utils extension is for debugging", "SPIR-V 1.6 deprecates the
//! WorkgroupSize built-in"), not invalid use. They are kept apart too
//! ([`crate::Context::take_advice`]).

use std::ffi::{CStr, c_void};
use std::fmt;
use std::panic::AssertUnwindSafe;
use std::sync::{Arc, Mutex, PoisonError};

use ash::vk;

use crate::device::{self, DeviceInfo};
use crate::error::{DriverEnv, Error, Result, VkContext};
use crate::loader;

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

/// Where the callback puts messages: findings (validation and performance
/// messages) and notes (general ones, such as the loader's), see the module docs.
#[derive(Debug, Default)]
pub(crate) struct Sink {
    pub(crate) findings: Mutex<Vec<ValidationMessage>>,
    pub(crate) notes: Mutex<Vec<ValidationMessage>>,
    pub(crate) advice: Mutex<Vec<ValidationMessage>>,
}

impl Sink {
    /// Which list a message of these types and this id belongs in.
    fn list(&self, types: vk::DebugUtilsMessageTypeFlagsEXT, id_name: &str) -> &Mutex<Vec<ValidationMessage>> {
        let finding = vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE;
        if id_name.starts_with("UNASSIGNED-BestPractices-") || id_name.starts_with("BestPractices-") {
            &self.advice
        } else if types.intersects(finding) {
            &self.findings
        } else {
            &self.notes
        }
    }
}

pub(crate) type Messages = Arc<Sink>;

/// The debug-utils callback. Unwinding out of an `extern "system"` function
/// aborts the process, so the body runs under `catch_unwind` and a panic (an
/// allocation failure while copying the strings, say) drops the message; a
/// poisoned lock only means some thread panicked while holding it, and a
/// `Vec` push or take cannot be left half done, so messages keep coming.
unsafe extern "system" fn collect(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut c_void,
) -> vk::Bool32 {
    if data.is_null() || user.is_null() {
        return vk::FALSE;
    }
    // SAFETY: the loader passes a valid callback struct; `user` is the
    // `Sink` inside the `Messages` Arc that `InstanceGuard` keeps alive
    // until after the messenger and instance are destroyed (or forever, when
    // a context is leaked after a fault).
    let (data, sink) = unsafe { (&*data, &*(user as *const Sink)) };
    never_unwind(|| {
        let severity = if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR) {
            Severity::Error
        } else {
            Severity::Warning
        };
        let text = |s: Option<&CStr>| s.map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        // SAFETY: the pointers inside `data` are valid for the callback's duration.
        let (id_name, message) = unsafe { (text(data.message_id_name_as_c_str()), text(data.message_as_c_str())) };
        let list = sink.list(types, &id_name);
        list.lock().unwrap_or_else(PoisonError::into_inner).push(ValidationMessage { severity, id_name, message });
    });
    // VK_FALSE: never abort the Vulkan call that triggered the message.
    vk::FALSE
}

/// Run `f`, swallowing a panic instead of letting it unwind into C.
fn never_unwind(f: impl FnOnce()) {
    // AssertUnwindSafe: after a panic nothing `f` touched is looked at again
    // except the mutex, whose poisoning is handled by its users.
    let _ = std::panic::catch_unwind(AssertUnwindSafe(f));
}

/// Load the Vulkan loader library: `libvulkan.so.1` (`None`) or a given path.
pub(crate) fn load_entry(path: Option<&std::ffi::OsStr>) -> Result<ash::Entry> {
    // SAFETY: loading the loader library runs its initialisers, which is what
    // every Vulkan application does; ash checks the entry-point symbols.
    let entry = unsafe {
        match path {
            None => ash::Entry::load(),
            Some(p) => ash::Entry::load_from(p),
        }
    };
    entry.map_err(Error::LoaderNotFound)
}

/// Owns the loader, the instance and the messenger; destroys them on drop.
pub(crate) struct InstanceGuard {
    pub(crate) entry: ash::Entry,
    pub(crate) instance: ash::Instance,
    debug: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    pub(crate) messages: Messages,
}

impl InstanceGuard {
    /// Load Vulkan and create an instance, with validation if asked, and
    /// its GPU-assisted mode if `gpu_assisted` (which needs `validation`).
    pub(crate) fn new(validation: bool, gpu_assisted: bool) -> Result<Self> {
        let entry = load_entry(None)?;
        // SAFETY: plain queries on a loaded entry.
        let loader_version = unsafe { entry.try_enumerate_instance_version() }
            .vk("vkEnumerateInstanceVersion")?
            .unwrap_or(vk::API_VERSION_1_0);
        if loader_version < vk::API_VERSION_1_1 {
            return Err(Error::LoaderTooOld { version: loader_version });
        }
        let api_version = loader_version.min(vk::API_VERSION_1_3);

        let mut layers = Vec::new();
        let mut extensions = Vec::new();
        if validation {
            check_validation_support(&entry)?;
            layers.push(VALIDATION_LAYER.as_ptr());
            extensions.push(ash::ext::debug_utils::NAME.as_ptr());
        }
        if gpu_assisted {
            check_layer_extension(&entry, ash::ext::validation_features::NAME)?;
            extensions.push(ash::ext::validation_features::NAME.as_ptr());
        }
        // The layer picks the device features GPU-assisted validation needs
        // itself, and keeps one descriptor set for its own use (we use set 0).
        let enables = [vk::ValidationFeatureEnableEXT::GPU_ASSISTED];
        let mut features = vk::ValidationFeaturesEXT::default().enabled_validation_features(&enables);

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
        if gpu_assisted {
            info = info.push_next(&mut features);
        }
        // SAFETY: all pointers in `info` outlive the call.
        let instance = unsafe { loader::create_instance(&entry, &info) }.map_err(|r| match r {
            vk::Result::ERROR_INCOMPATIBLE_DRIVER | vk::Result::ERROR_INITIALIZATION_FAILED => {
                Error::NoDevice { call: "vkCreateInstance", result: Some(r), env: driver_env() }
            }
            r => Error::Vk { call: "vkCreateInstance", result: r },
        })?;
        let mut guard = InstanceGuard { entry, instance, debug: None, messages };
        if validation {
            let du = ash::ext::debug_utils::Instance::new(&guard.entry, &guard.instance);
            // SAFETY: the instance was created with VK_EXT_debug_utils enabled.
            let m = unsafe { loader::create_messenger(&du, &messenger_info) }.vk("vkCreateDebugUtilsMessengerEXT")?;
            guard.debug = Some((du, m));
        }
        Ok(guard)
    }

    /// All physical devices with their descriptions, in loader order.
    pub(crate) fn devices(&self) -> Result<Vec<(vk::PhysicalDevice, DeviceInfo)>> {
        const CALL: &str = "vkEnumeratePhysicalDevices";
        // SAFETY: valid instance.
        let pds = match unsafe { loader::enumerate_physical_devices(&self.instance) } {
            Ok(pds) if pds.is_empty() => return Err(Error::NoDevice { call: CALL, result: None, env: driver_env() }),
            Ok(pds) => pds,
            Err(r @ vk::Result::ERROR_INITIALIZATION_FAILED) => {
                return Err(Error::NoDevice { call: CALL, result: Some(r), env: driver_env() });
            }
            Err(r) => return Err(Error::Vk { call: CALL, result: r }),
        };
        pds.into_iter().enumerate().map(|(i, pd)| Ok((pd, device::query(&self.instance, pd, i)?))).collect()
    }
}

fn check_validation_support(entry: &ash::Entry) -> Result<()> {
    // SAFETY: plain queries on a loaded entry.
    let layers = unsafe { entry.enumerate_instance_layer_properties() }.vk("vkEnumerateInstanceLayerProperties")?;
    if !layers.iter().any(|l| l.layer_name_as_c_str() == Ok(VALIDATION_LAYER)) {
        return Err(Error::ValidationUnavailable { missing: "VK_LAYER_KHRONOS_validation" });
    }
    let has_debug_utils = |layer: Option<&CStr>| -> Result<bool> {
        // SAFETY: plain query; `layer` is a valid C string if present.
        let exts = unsafe { entry.enumerate_instance_extension_properties(layer) }
            .vk("vkEnumerateInstanceExtensionProperties")?;
        Ok(exts.iter().any(|e| e.extension_name_as_c_str() == Ok(ash::ext::debug_utils::NAME)))
    };
    if !(has_debug_utils(None)? || has_debug_utils(Some(VALIDATION_LAYER))?) {
        return Err(Error::ValidationUnavailable { missing: "VK_EXT_debug_utils" });
    }
    Ok(())
}

/// `Err(ValidationUnavailable)` unless the validation layer offers `name`.
fn check_layer_extension(entry: &ash::Entry, name: &'static CStr) -> Result<()> {
    // SAFETY: plain query; the layer name is a valid C string.
    let exts = unsafe { entry.enumerate_instance_extension_properties(Some(VALIDATION_LAYER)) }
        .vk("vkEnumerateInstanceExtensionProperties")?;
    if exts.iter().any(|e| e.extension_name_as_c_str() == Ok(name)) {
        Ok(())
    } else {
        Err(Error::ValidationUnavailable { missing: "VK_EXT_validation_features (GPU-assisted validation)" })
    }
}

impl Drop for InstanceGuard {
    fn drop(&mut self) {
        // SAFETY: every child object (device, buffers, ...) is dropped before
        // this guard, see the field order of `context::Inner`.
        unsafe {
            if let Some((du, m)) = self.debug.take() {
                loader::destroy_messenger(&du, m);
            }
            loader::destroy_instance(&self.instance);
        }
    }
}

/// Describe every Vulkan device, using a throwaway instance without validation.
pub fn list_devices() -> Result<Vec<DeviceInfo>> {
    let list = || -> Result<Vec<DeviceInfo>> {
        let guard = InstanceGuard::new(false, false)?;
        Ok(guard.devices()?.into_iter().map(|(_, i)| i).collect())
    };
    list().map_err(blame_address_space)
}

/// What the loader and the process limits say, for [`Error::NoDevice`].
pub(crate) fn driver_env() -> DriverEnv {
    DriverEnv { driver_files: driver_files(), address_space_limit: address_space_limit() }
}

/// The soft `RLIMIT_AS`, where the address space is limited.
#[cfg(unix)]
#[allow(clippy::useless_conversion, reason = "rlim_t is narrower than u64 on some targets")]
fn address_space_limit() -> Option<u64> {
    let mut limit = libc::rlimit { rlim_cur: 0, rlim_max: 0 };
    // SAFETY: getrlimit writes the struct it is given and nothing else.
    let ok = unsafe { libc::getrlimit(libc::RLIMIT_AS, &mut limit) } == 0;
    (ok && limit.rlim_cur != libc::RLIM_INFINITY).then(|| u64::try_from(limit.rlim_cur).unwrap_or(u64::MAX))
}

#[cfg(not(unix))]
fn address_space_limit() -> Option<u64> {
    None
}

/// An environmental failure to open a device, under a limited address space,
/// becomes [`Error::AddressSpace`]: small limits make lavapipe fail in
/// whichever call first runs out (vkCreateInstance, vkCreateDevice, the
/// allocator), or crash. Errors with their own advice (no device at all, a
/// selector that matches nothing) are left as they are.
pub(crate) fn blame_address_space(e: Error) -> Error {
    match (&e, address_space_limit()) {
        (Error::NoDevice { .. } | Error::DeviceNotFound { .. } | Error::NoComputeQueue { .. }, _) | (_, None) => e,
        (_, Some(limit)) => Error::AddressSpace { limit, cause: Box::new(e) },
    }
}

/// The driver manifests the Vulkan loader reads on Linux, by the search rules
/// of its documentation (LoaderDriverInterface.md, "Driver Discovery on
/// Linux"): `VK_DRIVER_FILES` (or the older `VK_ICD_FILENAMES`) replaces the
/// search, `VK_ADD_DRIVER_FILES` adds to it; each entry is a file or a folder
/// of `*.json` files. Only files that exist are returned.
#[cfg(target_os = "linux")]
fn driver_files() -> Option<Vec<std::path::PathBuf>> {
    use std::path::PathBuf;
    let var = |name: &str| std::env::var_os(name).filter(|v| !v.is_empty());
    let split = |v: std::ffi::OsString| std::env::split_paths(&v).collect::<Vec<PathBuf>>();
    let mut entries: Vec<PathBuf> = match var("VK_DRIVER_FILES").or_else(|| var("VK_ICD_FILENAMES")) {
        Some(v) => split(v),
        None => {
            let home = var("HOME").map(PathBuf::from);
            let config_home =
                var("XDG_CONFIG_HOME").map(PathBuf::from).or_else(|| home.as_ref().map(|h| h.join(".config")));
            let data_home =
                var("XDG_DATA_HOME").map(PathBuf::from).or_else(|| home.as_ref().map(|h| h.join(".local/share")));
            let config_dirs = var("XDG_CONFIG_DIRS").map_or_else(|| vec![PathBuf::from("/etc/xdg")], split);
            let data_dirs = var("XDG_DATA_DIRS")
                .map_or_else(|| vec![PathBuf::from("/usr/local/share"), PathBuf::from("/usr/share")], split);
            config_home
                .into_iter()
                .chain(config_dirs)
                .chain([PathBuf::from("/etc")])
                .chain(data_home)
                .chain(data_dirs)
                .map(|d| d.join("vulkan/icd.d"))
                .collect()
        }
    };
    entries.extend(var("VK_ADD_DRIVER_FILES").map(split).unwrap_or_default());
    let mut files = Vec::new();
    for entry in entries {
        if entry.is_file() {
            files.push(entry);
        } else if let Ok(dir) = std::fs::read_dir(&entry) {
            let mut found: Vec<PathBuf> = dir
                .filter_map(|f| f.ok().map(|f| f.path()))
                .filter(|p| p.extension().is_some_and(|e| e == "json"))
                .collect();
            found.sort();
            files.extend(found);
        }
    }
    Some(files)
}

#[cfg(not(target_os = "linux"))]
fn driver_files() -> Option<Vec<std::path::PathBuf>> {
    None
}

#[cfg(test)]
mod tests {
    use std::error::Error as _;
    use std::sync::{Arc, Mutex};

    use ash::vk;

    use super::*;

    #[test]
    fn missing_loader_keeps_ash_error_as_source() {
        let Err(err) = load_entry(Some("/nonexistent/libvulkan.so.1".as_ref())) else {
            panic!("a loader at /nonexistent");
        };
        assert!(matches!(err, Error::LoaderNotFound(_)), "{err}");
        assert!(err.to_string().contains("apt-get install libvulkan1"), "{err}");
        let source = err.source().expect("a source");
        assert!(source.downcast_ref::<ash::LoadingError>().is_some(), "{source:?}");
        // ash's error in turn names what libloading said.
        assert!(source.to_string().contains("/nonexistent"), "{source}");
    }

    /// Call the callback the way the loader does, with `message` as text.
    fn deliver_typed(
        sink: &Sink,
        types: vk::DebugUtilsMessageTypeFlagsEXT,
        id: &std::ffi::CStr,
        message: &std::ffi::CStr,
    ) -> vk::Bool32 {
        let data = vk::DebugUtilsMessengerCallbackDataEXT::default().message_id_name(id).message(message);
        // SAFETY: `data` and `sink` outlive the call, as the loader guarantees.
        unsafe {
            collect(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR, types, &data, sink as *const Sink as *mut c_void)
        }
    }

    fn deliver(sink: &Sink, message: &std::ffi::CStr) -> vk::Bool32 {
        deliver_typed(sink, vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION, c"VUID-test", message)
    }

    #[test]
    fn callback_collects_even_after_the_lock_was_poisoned() {
        let messages: Messages = Arc::default();
        let poisoner = messages.clone();
        let _ = std::thread::spawn(move || {
            let _guard = poisoner.findings.lock().unwrap();
            panic!("poison the message lock (expected in this test)");
        })
        .join();
        assert!(messages.findings.is_poisoned());
        assert_eq!(deliver(&messages, c"first"), vk::FALSE);
        let got = messages.findings.lock().unwrap_or_else(PoisonError::into_inner);
        assert_eq!(got.len(), 1);
        assert_eq!(
            (got[0].severity, got[0].id_name.as_str(), got[0].message.as_str()),
            (Severity::Error, "VUID-test", "first")
        );
    }

    /// The loader's `VK_INSTANCE_LAYERS` warning (GENERAL, `Loader Message`) is a note; a
    /// message with the validation or performance type is a finding, also with GENERAL set,
    /// unless its id says it is best-practices advice.
    #[test]
    fn general_messages_are_notes_and_validation_messages_findings() {
        use vk::DebugUtilsMessageTypeFlagsEXT as T;
        let sink = Sink::default();
        let loader = c"env var 'VK_INSTANCE_LAYERS' defined and adding layers \"VK_LAYER_KHRONOS_validation\"";
        deliver_typed(&sink, T::GENERAL, c"Loader Message", loader);
        deliver_typed(&sink, T::VALIDATION, c"VUID-a", c"a");
        deliver_typed(&sink, T::PERFORMANCE, c"UNASSIGNED-b", c"b");
        deliver_typed(&sink, T::GENERAL | T::VALIDATION, c"VUID-c", c"c");
        let ids =
            |l: &Mutex<Vec<ValidationMessage>>| l.lock().unwrap().iter().map(|m| m.id_name.clone()).collect::<Vec<_>>();
        deliver_typed(&sink, T::VALIDATION, c"UNASSIGNED-BestPractices-SpirvDeprecated_WorkgroupSize", c"d");
        deliver_typed(&sink, T::PERFORMANCE, c"BestPractices-vkAllocateMemory-small-allocation", c"e");
        assert_eq!(ids(&sink.findings), ["VUID-a", "UNASSIGNED-b", "VUID-c"]);
        assert_eq!(ids(&sink.notes), ["Loader Message"]);
        assert_eq!(
            ids(&sink.advice),
            [
                "UNASSIGNED-BestPractices-SpirvDeprecated_WorkgroupSize",
                "BestPractices-vkAllocateMemory-small-allocation"
            ]
        );
    }

    #[test]
    fn callback_ignores_null_pointers() {
        // SAFETY: the callback must check both pointers before using them.
        let r = unsafe {
            collect(
                vk::DebugUtilsMessageSeverityFlagsEXT::WARNING,
                vk::DebugUtilsMessageTypeFlagsEXT::GENERAL,
                std::ptr::null(),
                std::ptr::null_mut(),
            )
        };
        assert_eq!(r, vk::FALSE);
    }

    #[test]
    fn a_panic_inside_the_callback_body_does_not_unwind() {
        let mut reached = false;
        never_unwind(|| {
            reached = true;
            panic!("inside the debug callback (expected in this test)");
        });
        assert!(reached);
    }
}
