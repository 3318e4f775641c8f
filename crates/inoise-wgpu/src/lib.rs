//! A wgpu compute harness: it lists the adapters of any backend, opens a device on the one
//! chosen, runs one compute dispatch and returns what it wrote. It knows no noise.
//!
//! Every failure is a value ([`Error`]): wgpu reports validation errors asynchronously, so
//! each dispatch runs inside an error scope, the device's uncaptured-error handler (whose
//! default panics) and its device-lost callback only record what they are told, and the
//! wait for a dispatch has a timeout. A device that reported a loss or an uncaptured error
//! refuses further work; open a fresh one.

use std::sync::{Arc, Mutex};
use std::time::Duration;
use wgpu::util::DeviceExt;

pub use wgpu;
/// wgpu's own naga (its WGSL front end included), for a client that reads WGSL as wgpu does.
pub use wgpu::naga;

/// What went wrong, with the adapter or dispatch it concerns.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// No adapter of the backends asked for.
    #[error("wgpu found no adapter of backend {backends}")]
    NoAdapter {
        /// The backends searched.
        backends: String,
    },
    /// Adapters exist, but none matches the selector.
    #[error("no wgpu adapter matches {selector}; adapters: {available}")]
    NoMatch {
        /// The selector, as given.
        selector: String,
        /// The adapters found, by index and name.
        available: String,
    },
    /// `request_device` failed.
    #[error("{adapter}: requesting a device failed: {source}")]
    RequestDevice {
        /// The adapter's name.
        adapter: String,
        /// wgpu's error.
        source: wgpu::RequestDeviceError,
    },
    /// wgpu's validation (or an out-of-memory or internal error) refused a step.
    #[error("{step}: {message}")]
    Validation {
        /// Which step: compiling the shader, the dispatch, mapping the output.
        step: &'static str,
        /// wgpu's message.
        message: String,
    },
    /// The device was lost.
    #[error("the device was lost ({reason}): {message}")]
    DeviceLost {
        /// wgpu's reason.
        reason: String,
        /// wgpu's message.
        message: String,
    },
    /// The dispatch did not complete in time.
    #[error("the dispatch did not complete within {0:?}")]
    Timeout(Duration),
    /// Waiting for the device failed otherwise.
    #[error("waiting for the dispatch: {0}")]
    Poll(String),
    /// Mapping the output for reading failed.
    #[error("mapping the output: {0}")]
    Map(String),
}

/// An adapter as [`adapters`] lists it: what identifies it and the limits that matter for
/// compute.
#[derive(Clone, Debug)]
pub struct AdapterDesc {
    /// Its index among the adapters of the backends listed (what [`Selector::Index`] counts).
    pub index: usize,
    /// wgpu's description: name, backend, device type, driver and its info string.
    pub info: wgpu::AdapterInfo,
    /// Its limits.
    pub limits: wgpu::Limits,
}

impl std::fmt::Display for AdapterDesc {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.index, summary(&self.info))
    }
}

/// One line for an adapter: name, backend, type, driver and its info string.
pub fn summary(info: &wgpu::AdapterInfo) -> String {
    let driver = [info.driver.as_str(), info.driver_info.as_str()].into_iter().filter(|s| !s.is_empty());
    let driver = driver.collect::<Vec<_>>().join(" ");
    let driver = if driver.is_empty() { String::new() } else { format!(", {driver}") };
    format!("{} ({:?}, {:?}{driver})", info.name, info.backend, info.device_type)
}

/// Which adapter to open.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub enum Selector {
    /// The first one listed.
    #[default]
    Default,
    /// By its index among those listed.
    Index(usize),
    /// The first whose name contains this, ignoring case.
    Name(String),
}

impl std::fmt::Display for Selector {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Selector::Default => write!(f, "the default"),
            Selector::Index(i) => write!(f, "index {i}"),
            Selector::Name(n) => write!(f, "name {n:?}"),
        }
    }
}

fn instance(backends: wgpu::Backends) -> wgpu::Instance {
    wgpu::Instance::new(wgpu::InstanceDescriptor { backends, ..wgpu::InstanceDescriptor::new_without_display_handle() })
}

fn enumerate(backends: wgpu::Backends) -> Vec<wgpu::Adapter> {
    pollster::block_on(instance(backends).enumerate_adapters(backends))
}

/// The adapters of `backends`, in wgpu's order.
pub fn adapters(backends: wgpu::Backends) -> Vec<AdapterDesc> {
    enumerate(backends)
        .iter()
        .enumerate()
        .map(|(index, a)| AdapterDesc { index, info: a.get_info(), limits: a.limits() })
        .collect()
}

/// An adapter chosen by a [`Selector`], from which devices are opened ([`Adapter::open`]).
pub struct Adapter {
    adapter: wgpu::Adapter,
    /// wgpu's description of it.
    pub info: wgpu::AdapterInfo,
}

impl Adapter {
    /// The adapter of `backends` that `selector` names.
    pub fn select(backends: wgpu::Backends, selector: &Selector) -> Result<Adapter, Error> {
        let all = enumerate(backends);
        if all.is_empty() {
            return Err(Error::NoAdapter { backends: format!("{backends:?}") });
        }
        let infos: Vec<wgpu::AdapterInfo> = all.iter().map(wgpu::Adapter::get_info).collect();
        let found = match selector {
            Selector::Default => Some(0),
            Selector::Index(i) => (*i < all.len()).then_some(*i),
            Selector::Name(n) => {
                let n = n.to_lowercase();
                infos.iter().position(|i| i.name.to_lowercase().contains(&n))
            }
        };
        let Some(index) = found else {
            let available = infos.iter().enumerate().map(|(k, i)| format!("{k}: {}", summary(i)));
            return Err(Error::NoMatch {
                selector: selector.to_string(),
                available: available.collect::<Vec<_>>().join("; "),
            });
        };
        let adapter = all.into_iter().nth(index).expect("index found among them");
        Ok(Adapter { info: infos[index].clone(), adapter })
    }

    /// Opens a device with WebGPU's default limits where the adapter has them (else the
    /// downlevel defaults) and no features; `timeout` bounds the wait for each dispatch.
    pub fn open(&self, timeout: Duration) -> Result<Gpu, Error> {
        let wanted = wgpu::Limits::default();
        let limits =
            if wanted.check_limits(&self.adapter.limits()) { wanted } else { wgpu::Limits::downlevel_defaults() };
        let (device, queue) = pollster::block_on(self.adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("inoise-wgpu"),
            required_features: wgpu::Features::empty(),
            required_limits: limits,
            ..Default::default()
        }))
        .map_err(|source| Error::RequestDevice { adapter: self.info.name.clone(), source })?;
        let trouble = Arc::new(Mutex::new(None::<Error>));
        let record = trouble.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            let mut t = record.lock().unwrap_or_else(|p| p.into_inner());
            t.get_or_insert(Error::Validation { step: "uncaptured", message: e.to_string() });
        }));
        let record = trouble.clone();
        device.set_device_lost_callback(move |reason, message| {
            let mut t = record.lock().unwrap_or_else(|p| p.into_inner());
            *t = Some(Error::DeviceLost { reason: format!("{reason:?}"), message });
        });
        Ok(Gpu { device, queue, adapter: self.info.clone(), timeout, trouble })
    }
}

/// A device and its queue, on one adapter.
pub struct Gpu {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// The adapter it was opened on.
    pub adapter: wgpu::AdapterInfo,
    /// How long one dispatch may take.
    pub timeout: Duration,
    trouble: Arc<Mutex<Option<Error>>>,
}

/// One buffer of a dispatch: a binding of group 0 and its contents.
#[derive(Clone, Copy, Debug)]
pub enum Binding<'a> {
    /// A read-only storage buffer.
    Storage(u32, &'a [u8]),
    /// A uniform buffer.
    Uniform(u32, &'a [u8]),
}

/// A compute pipeline made by [`Gpu::pipeline`].
pub struct Pipeline(wgpu::ComputePipeline);

/// The default timeout of one dispatch ([`Gpu::new`]): a watchdog against a hung device, far
/// above what these dispatches take on a CPU device.
pub const DEFAULT_TIMEOUT: Duration = Duration::from_secs(600);

impl Gpu {
    /// A device on the first Vulkan adapter, with [`DEFAULT_TIMEOUT`].
    pub fn new() -> Result<Gpu, Error> {
        Adapter::select(wgpu::Backends::VULKAN, &Selector::Default)?.open(DEFAULT_TIMEOUT)
    }

    /// What the device-lost callback or the uncaptured-error handler reported, if either did.
    fn check_health(&self) -> Result<(), Error> {
        let mut t = self.trouble.lock().unwrap_or_else(|p| p.into_inner());
        match t.as_ref() {
            None => Ok(()),
            Some(Error::DeviceLost { reason, message }) => {
                Err(Error::DeviceLost { reason: reason.clone(), message: message.clone() })
            }
            Some(_) => Err(t.take().expect("is some")),
        }
    }

    /// Runs `work` inside a validation, an out-of-memory and an internal error scope; the
    /// first error any of them caught is `step`'s.
    fn scoped<T>(&self, step: &'static str, work: impl FnOnce() -> T) -> Result<T, Error> {
        self.check_health()?;
        let d = &self.device;
        let internal = d.push_error_scope(wgpu::ErrorFilter::Internal);
        let memory = d.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let validation = d.push_error_scope(wgpu::ErrorFilter::Validation);
        let out = work();
        let errors = [validation.pop(), memory.pop(), internal.pop()].map(pollster::block_on);
        if let Some(e) = errors.into_iter().flatten().next() {
            return Err(Error::Validation { step, message: e.to_string() });
        }
        self.check_health()?;
        Ok(out)
    }

    /// Compiles entry point `entry` of `source` (layout from the shader).
    pub fn pipeline(&self, source: wgpu::ShaderSource, entry: &str) -> Result<Pipeline, Error> {
        self.scoped("compiling the shader", || {
            let module = self.device.create_shader_module(wgpu::ShaderModuleDescriptor { label: None, source });
            self.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: None,
                layout: None,
                module: &module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                cache: None,
            })
        })
        .map(Pipeline)
    }

    /// Dispatches `groups` workgroups of `pipeline` with `bindings` and a `read_write`
    /// storage buffer of `out_bytes` bytes at `out_binding`, all of group 0; returns the
    /// output buffer's bytes.
    pub fn dispatch(
        &self,
        pipeline: &Pipeline,
        bindings: &[Binding],
        out_binding: u32,
        out_bytes: u64,
        groups: [u32; 3],
    ) -> Result<Vec<u8>, Error> {
        let d = &self.device;
        let readback = self.scoped("the dispatch", || {
            let buffers: Vec<(u32, wgpu::Buffer)> = bindings
                .iter()
                .map(|b| {
                    let (binding, contents, usage) = match *b {
                        Binding::Storage(n, bytes) => (n, bytes, wgpu::BufferUsages::STORAGE),
                        Binding::Uniform(n, bytes) => (n, bytes, wgpu::BufferUsages::UNIFORM),
                    };
                    let usage = usage | wgpu::BufferUsages::COPY_DST;
                    (binding, d.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: None, contents, usage }))
                })
                .collect();
            let out = d.create_buffer(&wgpu::BufferDescriptor {
                label: Some("out"),
                size: out_bytes,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            let readback = d.create_buffer(&wgpu::BufferDescriptor {
                label: Some("readback"),
                size: out_bytes,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let mut entries: Vec<wgpu::BindGroupEntry> = buffers
                .iter()
                .map(|(binding, buf)| wgpu::BindGroupEntry { binding: *binding, resource: buf.as_entire_binding() })
                .collect();
            entries.push(wgpu::BindGroupEntry { binding: out_binding, resource: out.as_entire_binding() });
            let group = d.create_bind_group(&wgpu::BindGroupDescriptor {
                label: None,
                layout: &pipeline.0.get_bind_group_layout(0),
                entries: &entries,
            });
            let mut enc = d.create_command_encoder(&Default::default());
            {
                let mut pass = enc.begin_compute_pass(&Default::default());
                pass.set_pipeline(&pipeline.0);
                pass.set_bind_group(0, &group, &[]);
                pass.dispatch_workgroups(groups[0], groups[1], groups[2]);
            }
            enc.copy_buffer_to_buffer(&out, 0, &readback, 0, out_bytes);
            self.queue.submit([enc.finish()]);
            readback
        })?;
        let slice = readback.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            tx.send(r).ok();
        });
        match d.poll(wgpu::PollType::Wait { submission_index: None, timeout: Some(self.timeout) }) {
            Ok(_) => {}
            Err(wgpu::PollError::Timeout) => return Err(Error::Timeout(self.timeout)),
            Err(e) => return Err(Error::Poll(e.to_string())),
        }
        self.check_health()?;
        match rx.try_recv() {
            Ok(Ok(())) => {}
            Ok(Err(e)) => return Err(Error::Map(e.to_string())),
            Err(_) => return Err(Error::Map("the map callback did not run after the wait".into())),
        }
        let bytes = slice.get_mapped_range().map_err(|e| Error::Map(e.to_string()))?.to_vec();
        readback.unmap();
        Ok(bytes)
    }

    /// Runs entry point `main` of `wgsl` over `count` invocations (`local_size` a
    /// workgroup, 1-D) with `bindings` and a `read_write` output buffer of `out_words` u32
    /// words at `out_binding`; returns the output.
    pub fn run(
        &self,
        wgsl: &str,
        local_size: u32,
        count: u32,
        bindings: &[Binding],
        out_binding: u32,
        out_words: usize,
    ) -> Result<Vec<u32>, Error> {
        self.run_source(wgpu::ShaderSource::Wgsl(wgsl.into()), local_size, count, bindings, out_binding, out_words)
    }

    /// [`Gpu::run`] for any shader source (a naga module, say).
    pub fn run_source(
        &self,
        source: wgpu::ShaderSource,
        local_size: u32,
        count: u32,
        bindings: &[Binding],
        out_binding: u32,
        out_words: usize,
    ) -> Result<Vec<u32>, Error> {
        let pipeline = self.pipeline(source, "main")?;
        let groups = [count.div_ceil(local_size), 1, 1];
        let bytes = self.dispatch(&pipeline, bindings, out_binding, (out_words * 4) as u64, groups)?;
        Ok(bytes.chunks_exact(4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect())
    }
}
