//! The conformance table as JSON (`inoise check --json`), with the device it ran on.

use super::{Row, counts};
use crate::conformance::ulp_distance;
use serde::{Deserialize, Serialize};

/// What a report says about the device: the line `check` prints and the fields of the JSON.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct DeviceSummary {
    /// `inoise_vk::DeviceInfo`'s one-line description.
    pub line: String,
    /// The device's name.
    pub name: String,
    /// `cpu`, `discrete-gpu`, ...
    pub device_type: String,
    /// The driver's name and its info string.
    pub driver: String,
    /// The driver's info string.
    pub driver_info: String,
    /// The Vulkan version it supports.
    pub api_version: String,
}

impl From<&inoise_vk::DeviceInfo> for DeviceSummary {
    fn from(d: &inoise_vk::DeviceInfo) -> Self {
        DeviceSummary {
            line: d.to_string(),
            name: d.name.clone(),
            device_type: d.device_type.clone(),
            driver: d.driver_name.clone(),
            driver_info: d.driver_info.clone(),
            api_version: d.api_version.clone(),
        }
    }
}

/// The table as JSON, with the device it ran on.
pub fn to_json(device: &DeviceSummary, rows: &[Row]) -> serde_json::Value {
    let modules: Vec<serde_json::Value> = rows
        .iter()
        .map(|r| {
            serde_json::json!({
                "module": r.module,
                "points": r.points,
                "values": r.tally.values,
                "exact": r.tally.exact,
                "max_ulp": r.tally.max_ulp,
                "max_err_f64": r.tally.max_err_f64,
                "time_ms": r.time.as_secs_f64() * 1e3,
                "timestamps": r.gpu_time,
                "validation_messages": r.validation_messages,
                "flushed_values": r.tally.flushed,
                "flushed_points": r.tally.flushed_points,
                "uncontracted_operations": r.uncontracted,
                "unproven_loops": r.unproven_loops,
                "gpu_assisted_seconds": r.gpu_assisted_time.as_secs_f64(),
                "verdict": r.verdict().to_string(),
                "bounds": r.bounds.to_string(),
                "out_of_bounds": r.out_of_bounds.as_ref().map(|o| serde_json::json!({
                    "binding": o.binding, "offset": o.offset, "access": o.access, "found_by": o.found_by,
                })),
                "passed": r.passed(),
                "mismatches": r.tally.mismatches.iter().map(|m| serde_json::json!({
                    "index": m.index, "input": m.input, "component": m.component,
                    "got": m.got, "got_bits": format!("0x{:08x}", m.got.to_bits()),
                    "want": m.want, "want_bits": format!("0x{:08x}", m.want.to_bits()),
                    "ulp": ulp_distance(m.got, m.want),
                })).collect::<Vec<_>>(),
            })
        })
        .collect();
    serde_json::json!({
        "device": { "name": device.name, "type": device.device_type, "driver": device.driver,
                    "driver_info": device.driver_info, "api_version": device.api_version },
        "modules": modules,
        "passed": counts(rows).passed,
        "failed": counts(rows).failed,
        "not_supported": counts(rows).not_supported,
        "not_checked": counts(rows).not_checked,
    })
}
