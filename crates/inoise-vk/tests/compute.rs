//! End-to-end tests on the real Vulkan device (lavapipe in CI), validation on.

mod common;

use std::cell::Cell;

use common::{assert_clean, context, layout, options, push, spirv, table_kernel};
use inoise_vk::{Buffer, ContextOptions, DeviceSelector, ElementwiseJob, Error, Kernel};

const SCALE_2: [(u32, [u8; 4]); 1] = [(0, 2.0f32.to_le_bytes())];

/// Run the scale kernel over `n` elements and check every output exactly.
fn run_scale(opts: &ContextOptions, n: usize, offset: u32) -> inoise_vk::RunStats {
    let ctx = context(opts);
    let kernel = Kernel::new(&ctx, spirv(), &layout(), &SCALE_2).expect("kernel");
    let input: Vec<f32> = (0..n).map(|i| i as f32).collect();
    let mut output = vec![-1.0f32; n];
    let calls = Cell::new(0u64);
    let progress = |done: u64, total: u64| {
        assert!(done <= total);
        calls.set(calls.get() + 1);
    };
    let stats = ctx
        .run_elementwise(
            &kernel,
            ElementwiseJob {
                n: n as u64,
                inputs: &[(bytemuck::cast_slice(&input), 4)],
                outputs: &mut [(bytemuck::cast_slice_mut(&mut output), 4)],
                constants: &[],
                push: &|count| push(count, offset),
                progress: Some(&progress),
            },
        )
        .expect("run_elementwise");
    assert_eq!(calls.get(), stats.chunks);
    for (i, &v) in output.iter().enumerate() {
        assert_eq!(v, i as f32 * 2.0 + offset as f32, "element {i}");
    }
    drop(kernel);
    assert_clean(&ctx);
    stats
}

#[test]
fn small_run_is_exact_and_timed() {
    let stats = run_scale(&options(), 1000, 7);
    assert_eq!(stats.chunks, 1);
    assert!(stats.gpu_ns_total.is_some_and(|t| t >= 0.0), "lavapipe has timestamps");
}

#[test]
fn tiny_budget_forces_chunks() {
    // 4 bytes in + 4 out, doubled for staging: 16 bytes per element, so 64 KiB
    // holds 4096 elements and 10_000 elements need three chunks.
    let opts = ContextOptions { memory_budget: 64 << 10, ..options() };
    let stats = run_scale(&opts, 10_000, 3);
    assert_eq!(stats.chunks, 3);
}

#[test]
fn more_than_65535_groups_uses_2d_dispatch() {
    let stats = run_scale(&options(), 65535 * 64 + 100, 1);
    assert_eq!(stats.chunks, 1);
}

#[test]
fn budget_too_small_for_one_element_is_an_error() {
    let opts = ContextOptions { memory_budget: 8, ..options() };
    let ctx = context(&opts);
    let kernel = Kernel::new(&ctx, spirv(), &layout(), &SCALE_2).expect("kernel");
    let input = [0.0f32; 4];
    let mut output = [0.0f32; 4];
    let err = ctx
        .run_elementwise(
            &kernel,
            ElementwiseJob {
                n: 4,
                inputs: &[(bytemuck::cast_slice(&input), 4)],
                outputs: &mut [(bytemuck::cast_slice_mut(&mut output), 4)],
                constants: &[],
                push: &|c| push(c, 0),
                progress: None,
            },
        )
        .expect_err("budget of 8 bytes");
    assert!(err.to_string().contains("memory_budget"), "{err}");
    assert_clean(&ctx);
}

#[test]
fn wrong_lengths_and_counts_are_errors() {
    let ctx = context(&options());
    let kernel = Kernel::new(&ctx, spirv(), &layout(), &SCALE_2).expect("kernel");
    let input = [0.0f32; 3];
    let mut output = [0.0f32; 4];
    let err = ctx
        .run_elementwise(
            &kernel,
            ElementwiseJob {
                n: 4,
                inputs: &[(bytemuck::cast_slice(&input), 4)],
                outputs: &mut [(bytemuck::cast_slice_mut(&mut output), 4)],
                constants: &[],
                push: &|c| push(c, 0),
                progress: None,
            },
        )
        .expect_err("input too short");
    assert!(matches!(err, Error::Argument(_)), "{err}");

    let a = Buffer::new(&ctx, 256).expect("buffer");
    let b = Buffer::new(&ctx, 256).expect("buffer");
    // Push block of the wrong size, too many groups, too few buffers.
    assert!(ctx.dispatch(&kernel, &[&a, &b], &[0; 4], [1, 1, 1]).is_err());
    assert!(ctx.dispatch(&kernel, &[&a, &b], &push(64, 0), [u32::MAX, 1, 1]).is_err());
    assert!(ctx.dispatch(&kernel, &[&a], &push(64, 0), [1, 1, 1]).is_err());
    // Spec constant not in the layout.
    assert!(Kernel::new(&ctx, spirv(), &layout(), &[(9, [0; 4])]).is_err());
    drop((a, b, kernel));
    assert_clean(&ctx);
}

#[test]
fn dispatch_with_own_buffers_and_timestamps() {
    let ctx = context(&options());
    let kernel = Kernel::new(&ctx, spirv(), &layout(), &SCALE_2).expect("kernel");
    let n = 256usize;
    let input: Vec<f32> = (0..n).map(|i| i as f32 * 0.5).collect();
    let inb = Buffer::from_bytes(&ctx, bytemuck::cast_slice(&input)).expect("input buffer");
    let outb = Buffer::new(&ctx, (n * 4) as u64).expect("output buffer");
    let d = ctx.dispatch(&kernel, &[&inb, &outb], &push(n as u32, 10), [(n / 64) as u32, 1, 1]).expect("dispatch");
    assert!(d.gpu_ns.is_some(), "timestamps on lavapipe");
    let mut out = vec![0.0f32; n];
    ctx.download(&outb, 0, bytemuck::cast_slice_mut(&mut out)).expect("download");
    for (i, v) in out.iter().enumerate() {
        assert_eq!(*v, i as f32 + 10.0);
    }
    drop((inb, outb, kernel));
    assert_clean(&ctx);
}

#[test]
fn upload_download_round_trip() {
    let ctx = context(&options());
    let buf = Buffer::new(&ctx, 1024).expect("buffer");
    let data: Vec<u8> = (0..1024u32).map(|i| (i * 7 % 251) as u8).collect();
    ctx.upload(&buf, 0, &data).expect("upload");
    ctx.upload(&buf, 100, &[0xAB; 16]).expect("upload at offset");
    let mut back = vec![0u8; 1024];
    ctx.download(&buf, 0, &mut back).expect("download");
    let mut expect = data.clone();
    expect[100..116].fill(0xAB);
    assert_eq!(back, expect);
    let mut part = [0u8; 16];
    ctx.download(&buf, 100, &mut part).expect("download at offset");
    assert_eq!(part, [0xAB; 16]);
    // Out of range, and empty, are errors rather than driver calls.
    assert!(ctx.upload(&buf, 1020, &[0; 8]).is_err());
    assert!(ctx.download(&buf, 0, &mut []).is_err());
    assert!(Buffer::new(&ctx, 0).is_err());
    drop(buf);
    assert_clean(&ctx);
}

#[test]
fn bad_spirv_is_rejected_before_the_driver() {
    let ctx = context(&options());
    for words in [&[][..], &[0xdead_beef; 16][..], &[0x0302_2307, 0, 0, 0, 0][..], &[0x0723_0203, 0][..]] {
        let err = Kernel::new(&ctx, words, &layout(), &[]).expect_err("bad SPIR-V accepted");
        assert!(matches!(err, Error::BadSpirv(_)), "{err}");
    }
    let mut bad = layout();
    bad.bindings[1].set = 1;
    assert!(matches!(Kernel::new(&ctx, spirv(), &bad, &[]), Err(Error::Layout(_))));
    assert_clean(&ctx);
}

#[test]
fn select_device_by_name() {
    let opts = ContextOptions { device: DeviceSelector::Name("LLVMpipe".into()), ..options() };
    let ctx = context(&opts);
    let info = ctx.device_info();
    assert!(info.name.to_lowercase().contains("llvmpipe"), "{info}");
    assert_eq!(info.device_type, "cpu");
    assert!(info.timestamp_supported);
    assert!(info.limits.max_compute_work_group_count[0] >= 65535);
    assert!(!info.driver_name.is_empty(), "driver properties queried");
    assert_clean(&ctx);

    let opts = ContextOptions { device: DeviceSelector::Name("no-such-gpu".into()), ..options() };
    let err = inoise_vk::Context::new(&opts).expect_err("unknown name accepted");
    let msg = err.to_string();
    assert!(matches!(err, Error::DeviceNotFound { .. }), "{msg}");
    assert!(msg.to_lowercase().contains("llvmpipe"), "lists devices: {msg}");
    assert!(inoise_vk::Context::new(&ContextOptions { device: DeviceSelector::Index(99), ..options() }).is_err());
}

#[test]
fn list_devices_reports_lavapipe() {
    let devices = inoise_vk::list_devices().unwrap_or_else(|e| panic!("{e}"));
    assert!(!devices.is_empty());
    let d = &devices[0];
    assert_eq!(d.index, 0);
    assert!(d.api_version.starts_with("1."), "{}", d.api_version);
    assert!(d.subgroup_size > 0);
    assert!(!d.memory_heaps.is_empty());
}

#[test]
fn validation_messages_are_collected() {
    // The shader's push block is 8 bytes; declaring 4 is invalid usage that
    // the layer reports at pipeline creation. This proves the empty message
    // lists asserted elsewhere mean something.
    let ctx = context(&options());
    let mut short = layout();
    short.push_constant_size = 4;
    let kernel = Kernel::new(&ctx, spirv(), &short, &SCALE_2);
    assert!(ctx.messages_count() > 0, "no validation message collected");
    let messages = ctx.take_messages();
    assert!(messages.iter().any(|m| m.severity == inoise_vk::Severity::Error), "{messages:?}");
    assert_eq!(ctx.messages_count(), 0);
    drop(kernel);
}

#[test]
fn fence_timeout_is_reported_and_recovered_from() {
    // A 1 ns timeout almost certainly expires while lavapipe runs 4M
    // elements; either way the results must be exact or the error a Timeout,
    // and dropping everything afterwards must not destroy in-use objects
    // (the validation layer would report that).
    let opts = ContextOptions { fence_timeout: std::time::Duration::from_nanos(1), ..options() };
    let ctx = context(&opts);
    let kernel = Kernel::new(&ctx, spirv(), &layout(), &SCALE_2).expect("kernel");
    let n = 65535 * 64 + 100;
    let input: Vec<f32> = (0..n).map(|i| i as f32).collect();
    let mut output = vec![0.0f32; n];
    let result = ctx.run_elementwise(
        &kernel,
        ElementwiseJob {
            n: n as u64,
            inputs: &[(bytemuck::cast_slice(&input), 4)],
            outputs: &mut [(bytemuck::cast_slice_mut(&mut output), 4)],
            constants: &[],
            push: &|c| push(c, 0),
            progress: None,
        },
    );
    eprintln!("1 ns fence timeout gave: {:?}", result.as_ref().map(|_| ()));
    match result {
        Err(Error::Timeout { after, .. }) => assert_eq!(after, opts.fence_timeout),
        Err(e) => panic!("unexpected error: {e}"),
        Ok(_) => assert!(output.iter().enumerate().all(|(i, &v)| v == i as f32 * 2.0)),
    }
    drop(kernel);
    assert_clean(&ctx);
}

#[test]
fn constant_buffers_are_bound_after_outputs() {
    let opts = ContextOptions { memory_budget: 4 << 10, ..options() };
    let ctx = context(&opts);
    let (words, layout) = table_kernel();
    let kernel = Kernel::new(&ctx, words, &layout, &[]).expect("kernel");
    let table = [0.25f32, 1.0, 100.0, -3.0];
    let table = Buffer::from_bytes(&ctx, bytemuck::cast_slice(&table)).expect("table");
    let n = 1001;
    let input: Vec<f32> = (0..n).map(|i| i as f32).collect();
    let mut output = vec![0.0f32; n];
    let stats = ctx
        .run_elementwise(
            &kernel,
            ElementwiseJob {
                n: n as u64,
                inputs: &[(bytemuck::cast_slice(&input), 4)],
                outputs: &mut [(bytemuck::cast_slice_mut(&mut output), 4)],
                constants: &[&table],
                push: &|c| c.to_le_bytes().to_vec(),
                progress: None,
            },
        )
        .expect("run_elementwise");
    // 4 KiB at 16 bytes per element: chunks of 256 elements. The kernel's
    // index is chunk-local, and 256 is a multiple of 4, so `i % 4` agrees
    // with the global index.
    assert_eq!(stats.chunks, 4);
    let t = [0.25f32, 1.0, 100.0, -3.0];
    for (i, &v) in output.iter().enumerate() {
        assert_eq!(v, i as f32 + t[i % 4], "element {i}");
    }
    drop((kernel, table));
    assert_clean(&ctx);
}
