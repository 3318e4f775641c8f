//! The layer in a real chain on lavapipe. Each test runs this executable again, as a child that runs
//! only [`vulkan_child`] under the loader's variables: it submits an empty command buffer with a
//! fence and waits for it, a few times, and prints each wait's result, which the test compares.

use std::ffi::{CString, c_char};
use std::path::Path;
use std::process::Command;

use ash::vk;
use inoise_fault_layer::{LAYER_NAME, LOSE_AT_VAR};

const VALIDATION: &str = "VK_LAYER_KHRONOS_validation";

/// How many waits [`vulkan_child`] makes; it does nothing without it.
const WAITS_VAR: &str = "INOISE_FAULT_LAYER_TEST_WAITS";

/// The layers [`vulkan_child`] enables itself (`ppEnabledLayerNames`), `:`-separated.
const APP_LAYERS_VAR: &str = "INOISE_FAULT_LAYER_TEST_APP_LAYERS";

/// What starts each line of [`vulkan_child`] with a wait's result.
const RESULT: &str = "vkWaitForFences returned ";

/// The layers of one child: those named in `VK_INSTANCE_LAYERS` and those the child enables itself.
/// The loader puts the second below the first; in each list the first is nearest the application.
struct Layers<'a> {
    env: &'a [&'a str],
    app: &'a [&'a str],
}

/// The results of `waits` waits in a child with `layers` and `lose_at` as [`LOSE_AT_VAR`] (unset if
/// `None`), once the child has exited with status 0 and without a validation error.
fn wait_results(test: &str, layers: Layers, lose_at: Option<&str>, waits: usize) -> Vec<String> {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(test);
    inoise_fault_layer::manifest(&dir).expect("the layer's manifest");
    let mut child = Command::new(std::env::current_exe().expect("the test executable"));
    child
        .args(["--exact", "vulkan_child", "--ignored", "--nocapture"])
        .env("VK_ADD_LAYER_PATH", &dir)
        .env(APP_LAYERS_VAR, layers.app.join(":"))
        .env(WAITS_VAR, waits.to_string());
    match layers.env {
        [] => child.env_remove("VK_INSTANCE_LAYERS"),
        names => child.env("VK_INSTANCE_LAYERS", names.join(":")),
    };
    match lose_at {
        Some(n) => child.env(LOSE_AT_VAR, n),
        None => child.env_remove(LOSE_AT_VAR),
    };
    let out = child.output().expect("run the child");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "the child ended with {}:\n{stdout}\n{stderr}", out.status);
    // The validation layer reports to stdout when no messenger is set.
    assert!(!stdout.contains("Validation Error"), "{stdout}");
    // libtest may print the test's name on the line where the first result begins.
    stdout.lines().filter_map(|line| line.split_once(RESULT)).map(|(_, result)| result.to_string()).collect()
}

/// Only this layer, enabled by `VK_INSTANCE_LAYERS`.
const ONLY_THE_LAYER: Layers = Layers { env: &[LAYER_NAME], app: &[] };

#[test]
fn lose_at_1_loses_the_first_wait() {
    let results = wait_results("lose_at_1", ONLY_THE_LAYER, Some("1"), 2);
    assert_eq!(results, ["ERROR_DEVICE_LOST", "ERROR_DEVICE_LOST"]);
}

#[test]
fn lose_at_unset_is_1() {
    assert_eq!(wait_results("lose_at_unset", ONLY_THE_LAYER, None, 1), ["ERROR_DEVICE_LOST"]);
}

#[test]
fn lose_at_2_loses_the_second_wait_and_every_later_one() {
    let results = wait_results("lose_at_2", ONLY_THE_LAYER, Some("2"), 3);
    assert_eq!(results, ["SUCCESS", "ERROR_DEVICE_LOST", "ERROR_DEVICE_LOST"]);
}

#[test]
fn without_the_layer_enabled_every_wait_succeeds() {
    let results = wait_results("not_enabled", Layers { env: &[], app: &[] }, Some("1"), 2);
    assert_eq!(results, ["SUCCESS", "SUCCESS"]);
}

/// Both in `VK_INSTANCE_LAYERS`. Loader 1.3.239 ignores the variable's order and enables the
/// layers in the order it found their manifests (Vulkan-Loader#1168, fixed in #1170), which puts
/// this layer, in the `VK_ADD_LAYER_PATH` searched first, above validation; nor does it say when
/// a layer named there is missing, so the tests below, where the application enables validation,
/// are the ones that prove it is in the chain.
#[test]
fn validation_and_the_layer_in_vk_instance_layers() {
    let layers = Layers { env: &[VALIDATION, LAYER_NAME], app: &[] };
    assert_eq!(wait_results("validation_env", layers, Some("2"), 2), ["SUCCESS", "ERROR_DEVICE_LOST"]);
}

/// Validation enabled by the application, as the harness's tests do, below this layer.
#[test]
fn validation_below_the_layer() {
    let layers = Layers { env: &[LAYER_NAME], app: &[VALIDATION] };
    assert_eq!(wait_results("validation_below", layers, Some("2"), 2), ["SUCCESS", "ERROR_DEVICE_LOST"]);
}

/// Both enabled by the application, validation first: it sees the lost waits.
#[test]
fn validation_above_the_layer() {
    let layers = Layers { env: &[], app: &[VALIDATION, LAYER_NAME] };
    assert_eq!(wait_results("validation_above", layers, Some("2"), 2), ["SUCCESS", "ERROR_DEVICE_LOST"]);
}

/// The child of the tests above, which set [`WAITS_VAR`]; on its own it does nothing.
#[test]
#[ignore = "run by the other tests, in a child process"]
fn vulkan_child() {
    let Ok(waits) = std::env::var(WAITS_VAR) else { return };
    let gpu = Gpu::new();
    for _ in 0..waits.parse().expect(WAITS_VAR) {
        println!("{RESULT}{:?}", gpu.submit_and_wait());
    }
}

/// A device on lavapipe with a command buffer recorded empty, destroyed in reverse order.
struct Gpu {
    _entry: ash::Entry,
    instance: ash::Instance,
    device: ash::Device,
    queue: vk::Queue,
    pool: vk::CommandPool,
    commands: vk::CommandBuffer,
}

impl Gpu {
    fn new() -> Gpu {
        let entry = unsafe { ash::Entry::load() }.expect("the Vulkan loader");
        let names: Vec<CString> = std::env::var(APP_LAYERS_VAR)
            .unwrap_or_default()
            .split(':')
            .filter(|name| !name.is_empty())
            .map(|name| CString::new(name).expect(APP_LAYERS_VAR))
            .collect();
        let layers: Vec<*const c_char> = names.iter().map(|name| name.as_ptr()).collect();
        let app = vk::ApplicationInfo::default().api_version(vk::API_VERSION_1_1);
        let instance_info = vk::InstanceCreateInfo::default().application_info(&app).enabled_layer_names(&layers);
        let instance = unsafe { entry.create_instance(&instance_info, None) }.expect("vkCreateInstance");
        let physical = unsafe { instance.enumerate_physical_devices() }
            .expect("vkEnumeratePhysicalDevices")
            .into_iter()
            .find(|&physical| {
                let properties = unsafe { instance.get_physical_device_properties(physical) };
                properties.device_name_as_c_str().is_ok_and(|name| name.to_string_lossy().contains("llvmpipe"))
            })
            .expect("lavapipe (llvmpipe) among the Vulkan devices");
        let family = unsafe { instance.get_physical_device_queue_family_properties(physical) }
            .iter()
            .position(|family| family.queue_flags.contains(vk::QueueFlags::COMPUTE))
            .expect("a compute queue") as u32;
        let priorities = [1.0];
        let queue_info =
            [vk::DeviceQueueCreateInfo::default().queue_family_index(family).queue_priorities(&priorities)];
        let device_info = vk::DeviceCreateInfo::default().queue_create_infos(&queue_info);
        let device = unsafe { instance.create_device(physical, &device_info, None) }.expect("vkCreateDevice");
        let queue = unsafe { device.get_device_queue(family, 0) };
        let pool_info = vk::CommandPoolCreateInfo::default().queue_family_index(family);
        let pool = unsafe { device.create_command_pool(&pool_info, None) }.expect("vkCreateCommandPool");
        let alloc_info = vk::CommandBufferAllocateInfo::default().command_pool(pool).command_buffer_count(1);
        let commands = unsafe { device.allocate_command_buffers(&alloc_info) }.expect("vkAllocateCommandBuffers")[0];
        unsafe { device.begin_command_buffer(commands, &vk::CommandBufferBeginInfo::default()) }
            .expect("vkBeginCommandBuffer");
        unsafe { device.end_command_buffer(commands) }.expect("vkEndCommandBuffer");
        Gpu { _entry: entry, instance, device, queue, pool, commands }
    }

    /// Submit the command buffer with a new fence and wait for it: what the wait returned.
    fn submit_and_wait(&self) -> vk::Result {
        let fence = unsafe { self.device.create_fence(&vk::FenceCreateInfo::default(), None) }.expect("vkCreateFence");
        let submit = [vk::SubmitInfo::default().command_buffers(std::slice::from_ref(&self.commands))];
        unsafe { self.device.queue_submit(self.queue, &submit, fence) }.expect("vkQueueSubmit");
        let result = unsafe { self.device.wait_for_fences(&[fence], true, u64::MAX) };
        // A lost wait did not wait: the layer lets vkQueueWaitIdle through, so the fence and the
        // command buffer are free once it returns.
        unsafe { self.device.queue_wait_idle(self.queue) }.expect("vkQueueWaitIdle");
        unsafe { self.device.destroy_fence(fence, None) };
        result.err().unwrap_or(vk::Result::SUCCESS)
    }
}

impl Drop for Gpu {
    fn drop(&mut self) {
        unsafe {
            self.device.destroy_command_pool(self.pool, None);
            self.device.destroy_device(None);
            self.instance.destroy_instance(None);
        }
    }
}
