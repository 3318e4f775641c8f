//! `inoise devices` and the `--device` option shared by the device commands.

use crate::options::{Api, Backend};
use crate::{Failure, outln};
use inoise_vk::{ContextOptions, DeviceSelector, list_devices};
use std::time::Duration;

/// The options every device command takes: which device, and how long one submission may run.
/// They have no clap defaults, so that a command can tell an option given from one left out
/// ([`DeviceArgs::given`]) and refuse one that does not apply.
#[derive(clap::Args, Debug, Clone)]
pub struct DeviceArgs {
    /// Device: an index from `inoise devices`, a name substring, or `default` [default: default].
    #[arg(long, value_parser = parse_selector)]
    pub device: Option<DeviceSelector>,
    /// Seconds one submission may run before the command gives up with an error (exit 1).
    /// After a timeout the device is not waited for again: the command ends at once
    /// [default: 60].
    #[arg(long, value_name = "SECONDS", value_parser = parse_fence_timeout)]
    pub fence_timeout: Option<Duration>,
    /// Seconds creating one pipeline may take (a driver may also compile at a pipeline's first
    /// run, which then has this much longer than --fence-timeout) [default: 300].
    #[arg(long, value_name = "SECONDS", value_parser = parse_fence_timeout)]
    pub compile_timeout: Option<Duration>,
    /// MiB of resident memory the process may reach while a driver compiles or runs a module;
    /// past it the run stops (`check` fails that module and goes on) [default: 4096].
    #[arg(long, value_name = "MIB", value_parser = clap::value_parser!(u64).range(64..=1 << 30))]
    pub memory_limit: Option<u64>,
}

impl DeviceArgs {
    /// The context options these arguments select. Robust buffer access is on: an access
    /// outside a buffer (a user's module, a kernel with a bug) then cannot crash the driver.
    pub fn options(&self, validation: bool) -> ContextOptions {
        let defaults = ContextOptions::default();
        ContextOptions {
            validation,
            device: self.device.clone().unwrap_or(DeviceSelector::Default),
            fence_timeout: self.fence_timeout.unwrap_or(defaults.fence_timeout),
            compile_timeout: self.compile_timeout.unwrap_or(defaults.compile_timeout),
            robust_buffer_access: true,
            ..defaults
        }
    }

    /// `--memory-limit` in bytes.
    pub fn memory_limit(&self) -> u64 {
        self.memory_limit.unwrap_or(crate::limits::DEFAULT_MEMORY_LIMIT_MIB) << 20
    }

    /// Starts watching the process's memory against `--memory-limit`: past it, the command
    /// ends at once with exit status 1 and says so (`check` runs each module in a process of
    /// its own, which reports the module failed instead).
    pub fn watch_memory(&self) {
        let limit = self.memory_limit();
        crate::limits::watch_memory(limit, move |rss| {
            eprintln!(
                "inoise: stopped at {} MiB of resident memory, past --memory-limit {} MiB (a driver compiling or \
                 running a module); raise --memory-limit if the work needs more",
                rss >> 20,
                limit >> 20
            )
        });
    }

    /// The first of these options given on the command line, if any (for a usage error
    /// where no device is used).
    pub fn given(&self) -> Option<&'static str> {
        [
            (self.device.is_some(), "--device"),
            (self.fence_timeout.is_some(), "--fence-timeout"),
            (self.compile_timeout.is_some(), "--compile-timeout"),
            (self.memory_limit.is_some(), "--memory-limit"),
        ]
        .into_iter()
        .find_map(|(given, name)| given.then_some(name))
    }
}

/// Parses `--fence-timeout` and `--compile-timeout`: a finite number of seconds in 0.001..=86400.
pub fn parse_fence_timeout(s: &str) -> Result<Duration, String> {
    let secs: f64 = s.trim().parse().map_err(|_| format!("`{s}` is not a number of seconds"))?;
    if !secs.is_finite() || !(0.001..=86_400.0).contains(&secs) {
        return Err(format!("{s} seconds is outside 0.001..=86400"));
    }
    Ok(Duration::from_secs_f64(secs))
}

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

/// The options of `inoise devices`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Whose devices: Vulkan's, wgpu's adapters, or the GL / GLES contexts EGL can open.
    #[arg(long, value_enum, default_value_t = Api::Vulkan)]
    pub api: Api,
    /// Only wgpu's adapters of this backend (`--api wgpu`).
    #[arg(long, value_enum)]
    pub backend: Option<Backend>,
}

/// Prints the devices of `--api` with the properties and limits that matter here.
pub fn run(args: &Args) -> Result<(), Failure> {
    match args.api {
        Api::Vulkan if args.backend.is_some() => {
            Err(Failure::input(anyhow::anyhow!("--backend applies to --api wgpu, not --api vulkan")))
        }
        Api::Vulkan => vulkan(),
        Api::Wgpu => crate::webgpu::devices(args.backend),
        Api::Gl if args.backend.is_some() => {
            Err(Failure::input(anyhow::anyhow!("--backend applies to --api wgpu, not --api gl")))
        }
        Api::Gl => crate::gl::devices(),
    }
}

/// Prints every Vulkan device with the properties and limits that matter here.
fn vulkan() -> Result<(), Failure> {
    let devices = list_devices().map_err(Failure::device)?;
    for d in &devices {
        let l = &d.limits;
        outln!("{d}");
        outln!(
            "    vendor 0x{:04x} device 0x{:04x}, driver version 0x{:08x}",
            d.vendor_id,
            d.device_id,
            d.driver_version
        );
        outln!(
            "    maxStorageBufferRange {} MiB, maxComputeWorkGroupCount {:?}, maxComputeWorkGroupInvocations {}",
            l.max_storage_buffer_range >> 20,
            l.max_compute_work_group_count,
            l.max_compute_work_group_invocations
        );
        outln!(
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
        outln!("    memory heaps: {}", heaps.join(", "));
    }
    Ok(())
}
