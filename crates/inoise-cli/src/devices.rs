//! `inoise devices` and the `--device` option shared by the device commands.

use crate::Failure;
use inoise_vk::{DeviceSelector, list_devices};

/// Parses `--device`: a number is an index into `inoise devices`, anything else a
/// case-insensitive substring of the device name; `default` is the first device.
pub fn parse_selector(s: &str) -> Result<DeviceSelector, String> {
    let s = s.trim();
    if s.is_empty() {
        return Err("empty device name".into());
    }
    if s.eq_ignore_ascii_case("default") {
        return Ok(DeviceSelector::Default);
    }
    Ok(match s.parse::<usize>() {
        Ok(i) => DeviceSelector::Index(i),
        Err(_) => DeviceSelector::Name(s.to_string()),
    })
}

/// Prints every Vulkan device with the properties and limits that matter here.
pub fn run() -> Result<(), Failure> {
    let devices = list_devices().map_err(|e| Failure::from(anyhow::Error::new(e)))?;
    for d in &devices {
        let l = &d.limits;
        println!("{d}");
        println!(
            "    vendor 0x{:04x} device 0x{:04x}, driver version 0x{:08x}",
            d.vendor_id, d.device_id, d.driver_version
        );
        println!(
            "    maxStorageBufferRange {} MiB, maxComputeWorkGroupCount {:?}, maxComputeWorkGroupInvocations {}",
            l.max_storage_buffer_range >> 20,
            l.max_compute_work_group_count,
            l.max_compute_work_group_invocations
        );
        println!(
            "    maxPushConstantsSize {} B, subgroup size {}, timestamps {} ({} ns/tick, {} valid bits)",
            l.max_push_constants_size,
            d.subgroup_size,
            if d.timestamp_supported { "yes" } else { "no" },
            l.timestamp_period,
            d.timestamp_valid_bits
        );
        let heaps: Vec<String> = d
            .memory_heaps
            .iter()
            .map(|h| format!("{} MiB{}", h.size >> 20, if h.device_local { " device-local" } else { "" }))
            .collect();
        println!("    memory heaps: {}", heaps.join(", "));
    }
    Ok(())
}
