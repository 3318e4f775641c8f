//! A real wgpu client of the WGSL library (`inoise_shaders::INOISE_WGSL`, its Bevy form and
//! its kernels): one compute dispatch through wgpu's Vulkan backend (lavapipe here), the way an
//! engine on wgpu would run them. The tests (`tests/wgpu.rs`) compare what comes back with the
//! f32 profile of `inoise`.
//!
//! There is no skipping: without a Vulkan adapter [`Gpu::new`] panics, so the test fails.

use std::time::Duration;
use wgpu::util::DeviceExt;

/// How long one dispatch may take before the test fails: a watchdog against a hung device,
/// far above the seconds lavapipe needs (not a timing assertion).
const WATCHDOG: Duration = Duration::from_secs(600);

/// A wgpu device on the Vulkan backend with WebGPU's default limits and no features.
pub struct Gpu {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub adapter: wgpu::AdapterInfo,
}

/// One buffer of a dispatch: a binding of group 0 and its contents.
pub enum Binding<'a> {
    /// A read-only storage buffer.
    Storage(u32, &'a [u8]),
    /// A uniform buffer.
    Uniform(u32, &'a [u8]),
}

impl Gpu {
    /// The first Vulkan adapter; panics (failing the test) when there is none.
    pub fn new() -> Gpu {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
            backends: wgpu::Backends::VULKAN,
            ..wgpu::InstanceDescriptor::new_without_display_handle()
        });
        let adapters = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::VULKAN));
        let adapter = adapters.into_iter().next().expect("no Vulkan adapter: wgpu found no device to run on");
        let info = adapter.get_info();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("inoise-wgpu-conformance"),
            required_features: wgpu::Features::empty(),
            required_limits: wgpu::Limits::default(),
            ..Default::default()
        }))
        .unwrap_or_else(|e| panic!("{}: request_device failed: {e}", info.name));
        Gpu { device, queue, adapter: info }
    }

    /// Runs entry point `main` of `wgsl` over `count` invocations (`local_size` a workgroup,
    /// 1-D) with `bindings` and a `read_write` output buffer of `out_words` u32 words at
    /// `out_binding`; returns the output. Any wgpu validation error panics.
    pub fn run(
        &self,
        wgsl: &str,
        local_size: u32,
        count: u32,
        bindings: &[Binding],
        out_binding: u32,
        out_words: usize,
    ) -> Vec<u32> {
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
    ) -> Vec<u32> {
        let d = &self.device;
        let scope = d.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = d.create_shader_module(wgpu::ShaderModuleDescriptor { label: None, source });
        let pipeline = d.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: None,
            layout: None,
            module: &module,
            entry_point: Some("main"),
            compilation_options: Default::default(),
            cache: None,
        });
        let usage = |u| u | wgpu::BufferUsages::COPY_DST;
        let buffers: Vec<(u32, wgpu::Buffer)> = bindings
            .iter()
            .map(|b| {
                let (binding, bytes, u) = match *b {
                    Binding::Storage(n, bytes) => (n, bytes, wgpu::BufferUsages::STORAGE),
                    Binding::Uniform(n, bytes) => (n, bytes, wgpu::BufferUsages::UNIFORM),
                };
                let buf = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: None,
                    contents: bytes,
                    usage: usage(u),
                });
                (binding, buf)
            })
            .collect();
        let out_size = (out_words * 4) as u64;
        let out = d.create_buffer(&wgpu::BufferDescriptor {
            label: Some("out"),
            size: out_size,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let readback = d.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: out_size,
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
            layout: &pipeline.get_bind_group_layout(0),
            entries: &entries,
        });
        let mut enc = d.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&Default::default());
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &group, &[]);
            pass.dispatch_workgroups(count.div_ceil(local_size), 1, 1);
        }
        enc.copy_buffer_to_buffer(&out, 0, &readback, 0, out_size);
        self.queue.submit([enc.finish()]);
        if let Some(e) = pollster::block_on(scope.pop()) {
            panic!("wgpu validation error: {e}");
        }
        let slice = readback.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| tx.send(r).expect("receiver alive"));
        d.poll(wgpu::PollType::Wait { submission_index: None, timeout: Some(WATCHDOG) })
            .unwrap_or_else(|e| panic!("waiting for the dispatch: {e}"));
        rx.recv().expect("map callback ran").unwrap_or_else(|e| panic!("mapping the output: {e}"));
        let view = slice.get_mapped_range().unwrap_or_else(|e| panic!("reading the output: {e}"));
        let words = bytemuck::cast_slice::<u8, u32>(&view).to_vec();
        drop(view);
        readback.unmap();
        words
    }
}

impl Default for Gpu {
    fn default() -> Self {
        Gpu::new()
    }
}

/// Whether `got` is `want` bit for bit, a zero of either sign counting as any zero (the
/// contract of glsl/inoise.glsl: "a zero result may come back as +0 or -0").
pub fn same(got: f32, want: f32) -> bool {
    got.to_bits() == want.to_bits() || (got == 0.0 && want == 0.0)
}
