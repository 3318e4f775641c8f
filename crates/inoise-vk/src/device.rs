//! Physical-device description and selection.
//!
//! `DeviceInfo` is plain owned data (strings, numbers) so callers can print or
//! serialize it without touching ash. Properties come from one
//! `vkGetPhysicalDeviceProperties2` call with the driver (1.2) and subgroup
//! (1.1) structs chained, the driver struct only where the device supports it.

use std::ffi::CStr;
use std::fmt;

use ash::vk;

use crate::error::{Error, Result, VkContext};

/// Which physical device [`Context::new`](crate::Context::new) opens.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub enum DeviceSelector {
    /// The first physical device the loader reports.
    #[default]
    Default,
    /// The device at this index of [`list_devices`](crate::list_devices).
    Index(usize),
    /// The first device whose name contains this string, ignoring case.
    Name(String),
}

impl fmt::Display for DeviceSelector {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DeviceSelector::Default => write!(f, "the default device"),
            DeviceSelector::Index(i) => write!(f, "device index {i}"),
            DeviceSelector::Name(n) => write!(f, "name {n:?}"),
        }
    }
}

/// Device limits that matter for compute dispatch.
#[derive(Clone, Debug, PartialEq)]
pub struct DeviceLimits {
    /// Largest range of one storage-buffer descriptor, in bytes.
    pub max_storage_buffer_range: u32,
    /// Most workgroups per dispatch dimension.
    pub max_compute_work_group_count: [u32; 3],
    /// Most invocations in one workgroup.
    pub max_compute_work_group_invocations: u32,
    /// Largest workgroup size per dimension.
    pub max_compute_work_group_size: [u32; 3],
    /// Largest push-constant block, in bytes.
    pub max_push_constants_size: u32,
    /// Most workgroup (`shared`) memory a compute shader may declare, in bytes.
    pub max_compute_shared_memory_size: u32,
    /// Nanoseconds per timestamp tick.
    pub timestamp_period: f32,
}

/// One memory heap of the device.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MemoryHeap {
    /// Heap size in bytes.
    pub size: u64,
    /// Whether the heap is device-local.
    pub device_local: bool,
}

/// Everything this crate reports about a physical device.
#[derive(Clone, Debug, PartialEq)]
pub struct DeviceInfo {
    /// Index in the loader's enumeration order.
    pub index: usize,
    /// `deviceName`, e.g. `llvmpipe (LLVM 15.0.6, 256 bits)`.
    pub name: String,
    /// `cpu`, `integrated-gpu`, `discrete-gpu`, `virtual-gpu` or `other`.
    pub device_type: String,
    /// Driver name (empty before Vulkan 1.2 without `VK_KHR_driver_properties`).
    pub driver_name: String,
    /// Driver info string, e.g. the Mesa version.
    pub driver_info: String,
    /// Supported API version as `major.minor.patch`.
    pub api_version: String,
    /// Raw, vendor-encoded driver version.
    pub driver_version: u32,
    /// PCI vendor id.
    pub vendor_id: u32,
    /// PCI device id.
    pub device_id: u32,
    /// Compute-relevant limits.
    pub limits: DeviceLimits,
    /// Whether the chosen compute queue family has timestamp bits.
    pub timestamp_supported: bool,
    /// `timestampValidBits` of the compute queue family.
    pub timestamp_valid_bits: u32,
    /// Default subgroup size.
    pub subgroup_size: u32,
    /// Memory heaps.
    pub memory_heaps: Vec<MemoryHeap>,
}

impl fmt::Display for DeviceInfo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: {} ({}, Vulkan {}, {} {})",
            self.index, self.name, self.device_type, self.api_version, self.driver_name, self.driver_info
        )
    }
}

fn c_str(r: std::result::Result<&CStr, std::ffi::FromBytesUntilNulError>) -> String {
    r.map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()
}

fn version_string(v: u32) -> String {
    format!("{}.{}.{}", vk::api_version_major(v), vk::api_version_minor(v), vk::api_version_patch(v))
}

fn type_string(t: vk::PhysicalDeviceType) -> &'static str {
    match t {
        vk::PhysicalDeviceType::CPU => "cpu",
        vk::PhysicalDeviceType::INTEGRATED_GPU => "integrated-gpu",
        vk::PhysicalDeviceType::DISCRETE_GPU => "discrete-gpu",
        vk::PhysicalDeviceType::VIRTUAL_GPU => "virtual-gpu",
        _ => "other",
    }
}

/// The first queue family with compute support, and its timestamp bits.
pub(crate) fn compute_queue_family(instance: &ash::Instance, pd: vk::PhysicalDevice) -> Option<(u32, u32)> {
    // SAFETY: `pd` was enumerated from `instance`.
    let families = unsafe { instance.get_physical_device_queue_family_properties(pd) };
    families
        .iter()
        .position(|f| f.queue_flags.contains(vk::QueueFlags::COMPUTE))
        .map(|i| (i as u32, families[i].timestamp_valid_bits))
}

/// Query everything for one physical device.
pub(crate) fn query(instance: &ash::Instance, pd: vk::PhysicalDevice, index: usize) -> Result<DeviceInfo> {
    // SAFETY: `pd` was enumerated from `instance`; all structs outlive the calls.
    unsafe {
        let base = instance.get_physical_device_properties(pd);
        let has_driver_ext = crate::loader::enumerate_device_extension_properties(instance, pd)
            .vk("vkEnumerateDeviceExtensionProperties")?
            .iter()
            .any(|e| e.extension_name_as_c_str() == Ok(ash::khr::driver_properties::NAME));
        let mut driver = vk::PhysicalDeviceDriverProperties::default();
        let mut subgroup = vk::PhysicalDeviceSubgroupProperties::default();
        let mut props2 = vk::PhysicalDeviceProperties2::default().push_next(&mut subgroup);
        // Chaining an unsupported struct is invalid usage, so only chain it
        // where Vulkan 1.2 or the extension guarantees it is understood.
        if base.api_version >= vk::API_VERSION_1_2 || has_driver_ext {
            props2 = props2.push_next(&mut driver);
        }
        instance.get_physical_device_properties2(pd, &mut props2);
        let p = props2.properties;
        let mem = instance.get_physical_device_memory_properties(pd);
        let (ts_bits, ts_supported) = match compute_queue_family(instance, pd) {
            Some((_, bits)) => (bits, bits > 0),
            None => (0, false),
        };
        let l = &p.limits;
        Ok(DeviceInfo {
            index,
            name: c_str(p.device_name_as_c_str()),
            device_type: type_string(p.device_type).to_string(),
            driver_name: c_str(driver.driver_name_as_c_str()),
            driver_info: c_str(driver.driver_info_as_c_str()),
            api_version: version_string(p.api_version),
            driver_version: p.driver_version,
            vendor_id: p.vendor_id,
            device_id: p.device_id,
            limits: DeviceLimits {
                max_storage_buffer_range: l.max_storage_buffer_range,
                max_compute_work_group_count: l.max_compute_work_group_count,
                max_compute_work_group_invocations: l.max_compute_work_group_invocations,
                max_compute_work_group_size: l.max_compute_work_group_size,
                max_push_constants_size: l.max_push_constants_size,
                max_compute_shared_memory_size: l.max_compute_shared_memory_size,
                timestamp_period: l.timestamp_period,
            },
            timestamp_supported: ts_supported,
            timestamp_valid_bits: ts_bits,
            subgroup_size: subgroup.subgroup_size,
            memory_heaps: mem
                .memory_heaps_as_slice()
                .iter()
                .map(|h| MemoryHeap { size: h.size, device_local: h.flags.contains(vk::MemoryHeapFlags::DEVICE_LOCAL) })
                .collect(),
        })
    }
}

/// Pick the device the selector names among `infos`.
pub(crate) fn select(infos: &[DeviceInfo], selector: &DeviceSelector) -> Result<usize> {
    let found = match selector {
        DeviceSelector::Default => infos.first().map(|i| i.index),
        DeviceSelector::Index(i) => infos.iter().find(|d| d.index == *i).map(|d| d.index),
        DeviceSelector::Name(n) => {
            let n = n.to_lowercase();
            infos.iter().find(|d| d.name.to_lowercase().contains(&n)).map(|d| d.index)
        }
    };
    found.ok_or_else(|| Error::DeviceNotFound {
        selector: selector.clone(),
        available: infos.iter().map(|d| format!("{}: {}", d.index, d.name)).collect(),
    })
}
