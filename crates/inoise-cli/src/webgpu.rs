//! `inoise check --api wgpu` and `--wgsl`, and `inoise devices --api wgpu`: the WGSL kernels
//! run through wgpu on the backend chosen.
//!
//! Each kernel runs in a child process of its own ([`crate::isolate`]), on a device of its
//! own ([`inoise_wgpu::Adapter::open`]): wgpu reports a validation error or a lost device as
//! a value, which is the kernel's FAIL, and a driver that crashes, or a child that passes
//! `--memory-limit`, ends that kernel's child alone (its row says how it ended); the next
//! kernel starts in a fresh process. A probe child selects the adapter first, for the line
//! that names it and for the exit status of an environment without one. The points, the reference
//! ([`crate::kinds::point::expected`]) and the comparison ([`crate::conformance::Tally`]) are
//! those of the Vulkan path, as are the table, the JSON and the exit statuses.

pub mod user;

use crate::Failure;
use crate::check::Args;
use crate::conformance::{Corpora, DEFAULT_POINTS, DEFAULT_SEED};
use crate::isolate::{Report, Throttle, Work, send};
use crate::kinds::point::compare_corpora;
use crate::kinds::{Params, Tolerance};
use crate::modules::LoadedModule;
use crate::options::{Backend, JsonOut};
use crate::outln;
use crate::report::{Bounds, DeviceSummary, Row};
use anyhow::anyhow;
use inoise_shaders::{Check, Kind, PointFn, WgslKernel};
use inoise_wgpu::{Adapter, Binding, Gpu, Selector, wgpu};
use serde::{Deserialize, Serialize};
use std::time::{Duration, Instant};

/// What a pass of a WGSL kernel means: WGSL has no `precise`, so a pass says the device did
/// not contract on these points, not that it never will (docs/SPEC.md §13.2). The browser
/// page (`inoise web`) shows the same words.
pub const CAVEAT: &str =
    "WGSL cannot forbid contraction: this device did not contract on these points (docs/SPEC.md §13.2)";

/// How accesses outside a buffer are checked: WebGPU itself bounds every access of a
/// storage or uniform buffer, and the harness adds no check of its own.
const BOUNDS: &str = "WebGPU's robust buffer access";

/// How to get an adapter where wgpu finds none.
const GET_ONE: &str = "install lavapipe (Mesa's Vulkan on the CPU) and Mesa's EGL with `cargo xtask setup`, or add \
                       SwiftShader with VK_ADD_DRIVER_FILES=target/swiftshader/vk_swiftshader_icd.json";

/// One kernel to check: its row's name, the module whose reference it computes, its WGSL and
/// entry point.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Kernel {
    /// The row's name.
    pub name: String,
    /// What it computes (kind) and where its tables come from, as the reference reads them.
    pub module: LoadedModule,
    /// The whole WGSL text.
    pub wgsl: String,
    /// The entry point.
    pub entry: String,
    /// Its workgroup size (1-D).
    pub local_size: u32,
}

/// wgpu's backends for `--backend` (all four where it is not given).
pub fn backends(backend: Option<Backend>) -> wgpu::Backends {
    match backend {
        None => wgpu::Backends::VULKAN | wgpu::Backends::GL | wgpu::Backends::METAL | wgpu::Backends::DX12,
        Some(Backend::Vulkan) => wgpu::Backends::VULKAN,
        Some(Backend::Gl) => wgpu::Backends::GL,
        Some(Backend::Metal) => wgpu::Backends::METAL,
        Some(Backend::Dx12) => wgpu::Backends::DX12,
    }
}

/// `--device` (as [`crate::devices::parse_selector`] reads it) as the harness's selector.
pub fn selector(device: Option<&inoise_vk::DeviceSelector>) -> Selector {
    match device {
        None | Some(inoise_vk::DeviceSelector::Default) => Selector::Default,
        Some(inoise_vk::DeviceSelector::Index(i)) => Selector::Index(*i),
        Some(inoise_vk::DeviceSelector::Name(n)) => Selector::Name(n.clone()),
    }
}

/// The adapter of `backend` (any where `None`) that `device` selects: exit status 3 where
/// there is none, 2 where the selector matches none.
pub fn adapter(backend: Option<Backend>, device: Option<&inoise_vk::DeviceSelector>) -> Result<Adapter, Failure> {
    Adapter::select(backends(backend), &selector(device)).map_err(failure)
}

/// The harness's error as a failure of the command: no adapter is the environment (3), a
/// selector that matches none bad input (2), anything else a failure (1).
fn failure(e: inoise_wgpu::Error) -> Failure {
    match e {
        inoise_wgpu::Error::NoAdapter { .. } => Failure { code: 3, error: anyhow!("{e}: {GET_ONE}") },
        inoise_wgpu::Error::NoMatch { .. } => Failure::input(anyhow!("--device: {e}")),
        e => Failure { code: 3, error: anyhow::Error::new(e) },
    }
}

/// The options of `check` that the wgpu path refuses, with why: the first one given.
fn refused(args: &Args) -> Option<String> {
    let d = &args.device;
    let why = [
        (args.manifest.is_some(), "--manifest", "the WGSL kernels are built into inoise, not read from a manifest"),
        (args.glsl.is_some(), "--glsl", "a GLSL function is checked through --api vulkan or --api gl; give --wgsl"),
        (args.no_validation, "--no-validation", "wgpu validates every call and cannot be told not to"),
        (
            d.compile_timeout.is_some(),
            "--compile-timeout",
            "wgpu compiles a pipeline in one call of the checking process, which cannot be stopped",
        ),
    ];
    why.into_iter()
        .find(|(given, ..)| *given)
        .map(|(_, option, why)| format!("{option} does not apply to --api wgpu: {why}"))
}

/// The shipped kernels to check: every WebGPU-core kernel checked bit for bit, or the one
/// `--module` names.
pub fn shipped(module: Option<&str>) -> Result<Vec<Kernel>, Failure> {
    let kernel = |name: &str, k: WgslKernel| -> Kernel {
        let m = inoise_shaders::module(name).expect("a kernel's module is in the catalogue");
        let wgsl = k.to_string();
        Kernel { name: name.to_string(), module: LoadedModule::shipped(m), wgsl, entry: "main".into(), local_size: 64 }
    };
    let exact = |name: &str| inoise_shaders::module(name).is_some_and(|m| m.check == Check::Exact);
    match module {
        None => Ok(inoise_shaders::wgsl_kernels().filter(|(n, _)| exact(n)).map(|(n, k)| kernel(n, k)).collect()),
        Some(name) => {
            let forms = || inoise_shaders::wgsl_kernels().map(|(n, _)| n).collect::<Vec<_>>().join(", ");
            let Some(m) = inoise_shaders::module(name) else {
                return Err(Failure::input(anyhow!(
                    "--module {name}: no such module; the modules with a WebGPU form: {}",
                    forms()
                )));
            };
            let Some(k) = WgslKernel::of(m) else {
                return Err(Failure::input(anyhow!(
                    "--module {name} has no WebGPU form (a {:?} kernel{}): only point and cell kernels with embedded \
                     or buffer tables have one; they are {}",
                    m.kind,
                    if m.tables == inoise_shaders::Tables::Shared { " with workgroup-shared tables" } else { "" },
                    forms()
                )));
            };
            if m.check != Check::Exact {
                return Err(Failure::input(anyhow!("--module {name} is not checked bit for bit")));
            }
            Ok(vec![kernel(name, k)])
        }
    }
}

/// `inoise check --api wgpu` (or `--wgsl FILE --function NAME`).
pub fn check(args: &Args) -> Result<(), Failure> {
    if let Some(why) = refused(args) {
        return Err(Failure::input(anyhow!(why)));
    }
    let kernels = match (&args.wgsl, &args.function) {
        (Some(file), Some(function)) => {
            if let Some(m) = &args.module {
                return Err(Failure::input(anyhow!("--module {m} does not apply with --wgsl: it checks the function")));
            }
            vec![user::wrap(file, function)?]
        }
        (Some(_), None) => return Err(Failure::input(anyhow!("--wgsl FILE needs --function NAME"))),
        (None, _) => {
            if let Some(m) = args.module.as_deref().filter(|m| m.ends_with(".spv")) {
                return Err(Failure::input(anyhow!(
                    "--module {m}: a SPIR-V file runs through --api vulkan; --api wgpu runs WGSL (--wgsl FILE)"
                )));
            }
            shipped(args.module.as_deref())?
        }
    };
    let json = args.json.as_deref().map(JsonOut::open).transpose()?;
    let probe = Task {
        kernel: None,
        backends: backends(args.backend).bits(),
        device: args.device.device.as_ref().map_or(crate::isolate::Selector::Default, Into::into),
        fence_timeout: args.device.options(false).fence_timeout,
        seed: args.seed.unwrap_or(DEFAULT_SEED),
        points: args.points.unwrap_or(DEFAULT_POINTS),
        tolerance: args.tolerance,
        memory_limit: args.device.memory_limit(),
    };
    // The adapter is selected in a child (this process never loads a driver): its errors
    // are the command's (no adapter: 3; a selector that matches none: 2). Each kernel's
    // child then selects the same adapter among its own backend's alone.
    let probed = crate::isolate::probe_work(&Work::Wgpu(probe.clone()), "the wgpu adapter")?;
    let info = probed.device;
    outln!("device: {}", info.line);
    let task = |kernel: &Kernel| {
        let (backends, device) = match probed.adapter {
            Some((backends, index)) => (backends, crate::isolate::Selector::Index(index)),
            None => (probe.backends, probe.device.clone()),
        };
        Task { kernel: Some(kernel.clone()), backends, device, ..probe.clone() }
    };
    let corpora = Corpora::new(args.seed.unwrap_or(DEFAULT_SEED), args.points.unwrap_or(DEFAULT_POINTS) as usize);
    let total: u64 = kernels.iter().map(|k| crate::kinds::point::check_len(&k.module, &corpora)).sum();
    let bar = crate::options::check_bar(total, args.quiet, 18);
    let mut rows = Vec::new();
    let mut done = 0;
    for k in &kernels {
        bar.set_message(k.name.clone());
        let echo = bar.clone();
        let (row, _) = crate::isolate::check_work(&Work::Wgpu(task(k)), &[], &|n| bar.inc(n), move |line| {
            echo.suspend(|| eprintln!("{line}"))
        })
        .map_err(|error| Failure { code: 3, error })?;
        // A child that ended early reported less than its points.
        done += crate::kinds::point::check_len(&k.module, &corpora);
        bar.set_position(done);
        rows.push(row);
    }
    bar.finish_and_clear();
    crate::options::conclude(&info, &rows, json, "kernels")
}

/// What one child of `inoise check --api wgpu` checks ([`Work::Wgpu`]): a kernel's child
/// selects the adapter as the probe reported it ([`Report::Adapter`]), so it loads that
/// adapter's backend alone.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Task {
    /// The kernel, or none: the probe, which selects the adapter and reports it.
    pub kernel: Option<Kernel>,
    /// wgpu's backends to select from ([`wgpu::Backends::bits`]).
    pub backends: u32,
    /// `--device`.
    pub device: crate::isolate::Selector,
    /// `--fence-timeout`: the bound of one dispatch.
    pub fence_timeout: Duration,
    /// The corpora's seed.
    pub seed: u64,
    /// Points in each corpus.
    pub points: u64,
    /// Bit for bit or within the contracted bound.
    pub tolerance: Tolerance,
    /// `--memory-limit`, in bytes.
    pub memory_limit: u64,
}

/// The child of a [`Task`]: selects the adapter, then reports it (a probe) or checks the
/// kernel on a device of its own and reports the row. No adapter is exit status 3, a
/// selector that matches none 2.
pub fn run_child(task: Task) -> Result<(), Failure> {
    let device = inoise_vk::DeviceSelector::from(&task.device);
    let (backends, selector) = (wgpu::Backends::from_bits_truncate(task.backends), selector(Some(&device)));
    let adapter = Adapter::select(backends, &selector).map_err(failure)?;
    let Some(k) = task.kernel else {
        send(&Report::Device(summary(&adapter.info)));
        // Its place in the list the selector read (the index it names, else the first with
        // its info, as the first match of a name or the default is), and then among its own
        // backend's adapters, which wgpu lists in the same order.
        let all = inoise_wgpu::adapters(backends);
        let at = match selector {
            Selector::Index(i) => Some(i),
            _ => all.iter().position(|a| a.info == adapter.info),
        };
        if let Some(at) = at.filter(|&at| all.get(at).is_some_and(|a| a.info == adapter.info)) {
            let index = all[..at].iter().filter(|a| a.info.backend == adapter.info.backend).count();
            send(&Report::Adapter { backends: wgpu::Backends::from(adapter.info.backend).bits(), index });
        }
        return Ok(());
    };
    let corpora = Corpora::new(task.seed, task.points as usize);
    let throttle = Throttle::default();
    let report = |line: &str| eprintln!("inoise: {line}");
    let row = check_kernel(&adapter, task.fence_timeout, &k, &corpora, task.tolerance, &|n| throttle.add(n), &report);
    throttle.flush();
    send(&Report::Row(Box::new(row)));
    Ok(())
}

/// The device summary of the report, from wgpu's adapter info.
fn summary(info: &wgpu::AdapterInfo) -> DeviceSummary {
    let device_type = match info.device_type {
        wgpu::DeviceType::Other => "other",
        wgpu::DeviceType::IntegratedGpu => "integrated-gpu",
        wgpu::DeviceType::DiscreteGpu => "discrete-gpu",
        wgpu::DeviceType::VirtualGpu => "virtual-gpu",
        wgpu::DeviceType::Cpu => "cpu",
    };
    DeviceSummary {
        line: inoise_wgpu::summary(info),
        name: info.name.clone(),
        device_type: device_type.into(),
        driver: info.driver.clone(),
        driver_info: info.driver_info.clone(),
        api_version: format!("WebGPU through wgpu 30, {:?} backend", info.backend),
    }
}

/// The uniform of kernel `k` for `count` points: the SPIR-V module's push-constant bytes
/// (`{ count }`, padded to 16 bytes, or the periodic kernel's `{ count, pad x3, period }`).
fn uniform(k: &Kernel, params: &Params, count: u32) -> Vec<u8> {
    let mut words = vec![count, 0, 0, 0];
    if k.module.kind == Kind::Point(PointFn::NoisePeriodic) {
        words.extend(params.period.iter().copied().chain([0]));
    }
    words.iter().flat_map(|w| w.to_le_bytes()).collect()
}

/// Checks kernel `k` on a device of its own: every point of the corpora, a [`CHUNK`] a
/// dispatch, compared with the reference as the Vulkan path compares. An error (a
/// validation error, a lost device, a timeout) is the row's FAIL, and `report` gets it.
pub fn check_kernel(
    adapter: &Adapter,
    timeout: Duration,
    k: &Kernel,
    c: &Corpora,
    tolerance: Tolerance,
    progress: &dyn Fn(u64),
    report: &dyn Fn(&str),
) -> Row {
    run_kernel(adapter, timeout, k, c, tolerance, progress).unwrap_or_else(|e| {
        report(&format!("{}: {e}", k.name));
        Row { bounds: Bounds::ByApi(BOUNDS.into()), ..Row::failed(&k.name, e.to_string()) }
    })
}

fn run_kernel(
    adapter: &Adapter,
    timeout: Duration,
    k: &Kernel,
    c: &Corpora,
    tolerance: Tolerance,
    progress: &dyn Fn(u64),
) -> Result<Row, inoise_wgpu::Error> {
    let gpu = adapter.open(timeout)?;
    let result = compare_all(&gpu, k, c, tolerance, progress);
    if matches!(result, Err(inoise_wgpu::Error::Timeout(_))) {
        // The device may still be running the work: dropping it would wait for it.
        std::mem::forget(gpu);
    }
    result
}

fn compare_all(
    gpu: &Gpu,
    k: &Kernel,
    c: &Corpora,
    tolerance: Tolerance,
    progress: &dyn Fn(u64),
) -> Result<Row, inoise_wgpu::Error> {
    let m = &k.module;
    let params = Params::CHECK;
    let tables = params.table_bytes(m);
    let pipeline = gpu.pipeline(wgpu::ShaderSource::Wgsl(k.wgsl.as_str().into()), &k.entry)?;
    let outs = m.kind.outputs() as usize;
    let mut row = Row {
        bounds: Bounds::ByApi(BOUNDS.into()),
        caveat: Some(CAVEAT.into()),
        gpu_time: false,
        ..Row::empty(&k.name)
    };
    let mut time = Duration::ZERO;
    row.points = compare_corpora(m, c, tolerance, &mut row.tally, progress, |points| {
        let input = points.bytes();
        let count = points.len() as u32;
        let uniform = uniform(k, &params, count);
        let mut bindings = vec![Binding::Storage(0, &input), Binding::Uniform(3, &uniform)];
        if let Some(t) = &tables {
            bindings.push(Binding::Storage(2, t));
        }
        let start = Instant::now();
        let groups = [count.div_ceil(k.local_size), 1, 1];
        let bytes = gpu.dispatch(&pipeline, &bindings, 1, (points.len() * outs * 4) as u64, groups)?;
        time += start.elapsed();
        Ok(bytes.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect())
    })?;
    row.time = time;
    Ok(row)
}

/// `inoise devices --api wgpu`: the adapters of `backend` (all backends when `None`).
pub fn devices(backend: Option<Backend>) -> Result<(), Failure> {
    let backends = backends(backend);
    let adapters = inoise_wgpu::adapters(backends);
    if adapters.is_empty() {
        return Err(failure(inoise_wgpu::Error::NoAdapter { backends: format!("{backends:?}") }));
    }
    for a in &adapters {
        let l = &a.limits;
        outln!("{a}");
        outln!(
            "    vendor 0x{:04x} device 0x{:04x}, maxStorageBufferBindingSize {} MiB, maxBufferSize {} MiB",
            a.info.vendor,
            a.info.device,
            l.max_storage_buffer_binding_size >> 20,
            l.max_buffer_size >> 20
        );
        outln!(
            "    maxComputeWorkgroupsPerDimension {}, maxComputeInvocationsPerWorkgroup {}, \
             maxComputeWorkgroupSize {}x{}x{}, maxComputeWorkgroupStorageSize {} KiB, \
             maxStorageBuffersPerShaderStage {}",
            l.max_compute_workgroups_per_dimension,
            l.max_compute_invocations_per_workgroup,
            l.max_compute_workgroup_size_x,
            l.max_compute_workgroup_size_y,
            l.max_compute_workgroup_size_z,
            l.max_compute_workgroup_storage_size >> 10,
            l.max_storage_buffers_per_shader_stage
        );
    }
    Ok(())
}
