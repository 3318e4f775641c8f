//! End-to-end tests on the real Vulkan device (lavapipe in CI), validation on.

mod common;

use std::cell::Cell;

use common::{
    assert_clean, context, endless_spirv, in_child_process, layout, options, push, run_f32, sized_kernel, spirv,
    table_kernel,
};
use inoise_vk::{Buffer, ContextOptions, DeviceSelector, ElementwiseJob, Error, Pipeline};

const SCALE_2: [(u32, [u8; 4]); 1] = [(0, 2.0f32.to_le_bytes())];

/// Run the scale kernel over `n` elements and check every output exactly.
fn run_scale(opts: &ContextOptions, n: usize, offset: u32) -> inoise_vk::RunStats {
    let ctx = context(opts);
    let kernel = Pipeline::new(&ctx, spirv(), &layout(), &SCALE_2).expect("kernel");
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
                resident_buffers: &[],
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
    let kernel = Pipeline::new(&ctx, spirv(), &layout(), &SCALE_2).expect("kernel");
    let input = [0.0f32; 4];
    let mut output = [0.0f32; 4];
    let err = ctx
        .run_elementwise(
            &kernel,
            ElementwiseJob {
                n: 4,
                inputs: &[(bytemuck::cast_slice(&input), 4)],
                outputs: &mut [(bytemuck::cast_slice_mut(&mut output), 4)],
                resident_buffers: &[],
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
    let kernel = Pipeline::new(&ctx, spirv(), &layout(), &SCALE_2).expect("kernel");
    let input = [0.0f32; 3];
    let mut output = [0.0f32; 4];
    let err = ctx
        .run_elementwise(
            &kernel,
            ElementwiseJob {
                n: 4,
                inputs: &[(bytemuck::cast_slice(&input), 4)],
                outputs: &mut [(bytemuck::cast_slice_mut(&mut output), 4)],
                resident_buffers: &[],
                push: &|c| push(c, 0),
                progress: None,
            },
        )
        .expect_err("input too short");
    assert!(
        matches!(err, Error::ArrayLength { direction: "input", index: 0, len: 12, n: 4, element_size: 4 }),
        "{err}"
    );

    let a = Buffer::new(&ctx, 256).expect("buffer");
    let b = Buffer::new(&ctx, 256).expect("buffer");
    // Push block of the wrong size, too many groups, too few buffers.
    let err = ctx.dispatch(&kernel, &[&a, &b], &[0; 4], [1, 1, 1]).expect_err("4 push bytes");
    assert!(matches!(err, Error::PushConstantSize { given: 4, declared: 8 }), "{err}");
    let err = ctx.dispatch(&kernel, &[&a], &push(64, 0), [1, 1, 1]).expect_err("one buffer");
    assert!(matches!(err, Error::BufferCount { given: 1, bindings: 2 }), "{err}");
    // Spec constant not in the layout.
    let err = Pipeline::new(&ctx, spirv(), &layout(), &[(9, [0; 4])]).expect_err("spec id 9");
    assert!(matches!(&err, Error::UnknownSpecConstant { id: 9, declared } if declared == &[0]), "{err}");
    drop((a, b, kernel));
    assert_clean(&ctx);
}

#[test]
fn limit_errors_name_the_limit_and_both_numbers() {
    let ctx = context(&options());
    let limits = ctx.device_info().limits.clone();
    let kernel = Pipeline::new(&ctx, spirv(), &layout(), &SCALE_2).expect("kernel");
    let a = Buffer::new(&ctx, 256).expect("buffer");
    let b = Buffer::new(&ctx, 256).expect("buffer");
    let err = ctx.dispatch(&kernel, &[&a, &b], &push(64, 0), [1, u32::MAX, 1]).expect_err("too many groups");
    match &err {
        Error::DeviceLimit { limit, requested, max, .. } => {
            assert_eq!(*limit, "maxComputeWorkGroupCount[1]");
            assert_eq!(*requested, u64::from(u32::MAX));
            assert_eq!(*max, u64::from(limits.max_compute_work_group_count[1]));
        }
        e => panic!("unexpected error: {e}"),
    }
    let msg = err.to_string();
    assert!(msg.contains(&u32::MAX.to_string()) && msg.contains(&limits.max_compute_work_group_count[1].to_string()));

    let mut big = layout();
    big.local_size[0] = limits.max_compute_work_group_invocations + 1;
    let err = Pipeline::new(&ctx, spirv(), &big, &SCALE_2).expect_err("local size over the limit");
    assert!(matches!(err, Error::DeviceLimit { .. }), "{err}");
    drop((a, b, kernel));
    assert_clean(&ctx);
}

#[test]
fn dispatch_with_own_buffers_and_timestamps() {
    let ctx = context(&options());
    let kernel = Pipeline::new(&ctx, spirv(), &layout(), &SCALE_2).expect("kernel");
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
        let err = Pipeline::new(&ctx, words, &layout(), &[]).expect_err("bad SPIR-V accepted");
        assert!(matches!(err, Error::BadSpirv { .. }), "{err}");
    }
    let err = Pipeline::new(&ctx, &[0x0302_2307, 0, 0, 0, 0], &layout(), &[]).expect_err("byte-swapped");
    assert!(matches!(err, Error::BadSpirv { defect: inoise_vk::SpirvDefect::ByteSwapped }), "{err}");
    let mut bad = layout();
    bad.bindings[1].set = 1;
    let err = Pipeline::new(&ctx, spirv(), &bad, &[]).expect_err("set 1");
    assert!(matches!(err, Error::UnsupportedSet { binding: 1, set: 1 }), "{err}");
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
    assert!(
        matches!(&err, Error::DeviceNotFound { selector: DeviceSelector::Name(n), available }
            if n == "no-such-gpu" && !available.is_empty()),
        "{msg}"
    );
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
    let kernel = Pipeline::new(&ctx, spirv(), &short, &SCALE_2);
    assert!(ctx.messages_count() > 0, "no validation message collected");
    let messages = ctx.take_messages();
    assert!(messages.iter().any(|m| m.severity == inoise_vk::Severity::Error), "{messages:?}");
    assert_eq!(ctx.messages_count(), 0);
    drop(kernel);
}

#[test]
fn fence_timeout_is_reported_and_the_context_runs_nothing_more() {
    in_child_process("fence_timeout_is_reported_and_the_context_runs_nothing_more", fence_timeout_body);
}

fn fence_timeout_body() {
    // A 1 ns timeout almost certainly expires while lavapipe runs 4M
    // elements (the first chunk has the compile timeout on top, the others
    // not); either way the results must be exact or the error a Timeout.
    // After a timeout the context refuses work at once (no second wait for
    // the device) and says why; dropping everything leaks rather than
    // destroying what the submission may still use (the validation layer
    // would report that).
    let opts = ContextOptions { fence_timeout: std::time::Duration::from_nanos(1), ..options() };
    let ctx = context(&opts);
    let kernel = Pipeline::new(&ctx, spirv(), &layout(), &SCALE_2).expect("kernel");
    let n = 65535 * 64 + 100;
    let input: Vec<f32> = (0..n).map(|i| i as f32).collect();
    let (result, output) = run_f32(&ctx, &kernel, &input, &[], &|c| push(c, 0));
    eprintln!("1 ns fence timeout gave: {:?}", result.as_ref().map(|_| ()));
    match result {
        Err(Error::Timeout { after, what, allowance }) => {
            assert_eq!(after, opts.fence_timeout);
            assert!(allowance == opts.compile_timeout || allowance.is_zero(), "{allowance:?}");
            assert_eq!(ctx.fault(), Some(inoise_vk::Fault::Timeout { what, after, allowance }));
            assert!(inoise_vk::driver_work_left(), "a fault marks the process");
            let again = Buffer::from_bytes(&ctx, &[1, 2, 3, 4]).expect_err("no work after a timeout");
            match again {
                Error::Unusable { what: "upload", fault } => assert_eq!(Some(fault), ctx.fault()),
                e => panic!("unexpected error: {e}"),
            }
            assert!(again.to_string().contains("runs nothing more"), "{again}");
            let refused = Pipeline::new(&ctx, spirv(), &layout(), &SCALE_2).expect_err("no pipeline after a fault");
            assert!(matches!(refused, Error::Unusable { .. }), "{refused}");
        }
        Err(e) => panic!("unexpected error: {e}"),
        Ok(_) => {
            assert!(output.iter().enumerate().all(|(i, &v)| v == i as f32 * 2.0));
            assert_eq!(ctx.fault(), None);
        }
    }
    drop(kernel);
    assert_clean(&ctx);
}

/// A kernel that never ends: the fence wait gives up after the timeout (the first run of
/// the pipeline after the fence and compile timeouts together), later work is refused at
/// once, and dropping the context does not wait for the device. The channel's 60 s limit is
/// a hang guard (a drop that waited would wait for hours), not a timing assertion. The
/// process then ends by itself, with status 0 ([`in_child_process`]).
#[test]
fn a_kernel_that_never_ends_times_out_and_the_context_drops_without_waiting() {
    in_child_process("a_kernel_that_never_ends_times_out_and_the_context_drops_without_waiting", endless_body);
}

fn endless_body() {
    let second = std::time::Duration::from_secs(1);
    let opts = ContextOptions { fence_timeout: second, compile_timeout: 2 * second, ..options() };
    let ctx = context(&opts);
    let kernel = Pipeline::new(&ctx, endless_spirv(), &layout(), &SCALE_2).expect("kernel");
    let n = 4096;
    let (result, _) = run_f32(&ctx, &kernel, &vec![0.0f32; n], &[], &|c| push(c, 0));
    match result {
        Err(Error::Timeout { after, allowance, .. }) => assert_eq!((after, allowance), (second, 2 * second)),
        Err(e) => panic!("unexpected error: {e}"),
        Ok(_) => panic!("a kernel that never ends finished"),
    }
    assert!(matches!(ctx.fault(), Some(inoise_vk::Fault::Timeout { .. })), "{:?}", ctx.fault());
    let refused = Buffer::from_bytes(&ctx, &[0; 4]).expect_err("work after a timeout");
    assert!(matches!(refused, Error::Unusable { .. }), "{refused}");
    // Nothing was destroyed under the running submission, so the layer has nothing to say.
    assert_clean(&ctx);
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        drop(kernel);
        drop(ctx);
        let _ = tx.send(());
    });
    assert!(rx.recv_timeout(std::time::Duration::from_secs(60)).is_ok(), "dropping the context waited for the device");
}

/// Pipeline creation that does not return within the compile timeout (here 1 ns, shorter than
/// any driver's) is a fault: the driver may still be compiling in the thread left behind, so
/// the context refuses work and leaks, and the process must end by `inoise_vk::exit`.
#[test]
fn pipeline_creation_past_the_compile_timeout_faults_the_context() {
    in_child_process("pipeline_creation_past_the_compile_timeout_faults_the_context", || {
        let opts = ContextOptions { compile_timeout: std::time::Duration::from_nanos(1), ..options() };
        let ctx = context(&opts);
        match Pipeline::new(&ctx, endless_spirv(), &layout(), &SCALE_2) {
            Err(Error::CompileTimeout { after }) => assert_eq!(after, opts.compile_timeout),
            other => panic!("a 1 ns compile timeout gave {other:?}"),
        }
        assert_eq!(ctx.fault(), Some(inoise_vk::Fault::CompileTimeout { after: opts.compile_timeout }));
        let refused = Buffer::from_bytes(&ctx, &[0; 4]).expect_err("work after the fault");
        assert!(refused.to_string().contains("creating a pipeline did not finish"), "{refused}");
    });
}

#[test]
fn constant_buffers_are_bound_after_outputs() {
    let opts = ContextOptions { memory_budget: 4 << 10, ..options() };
    let ctx = context(&opts);
    let (words, layout) = table_kernel();
    let kernel = Pipeline::new(&ctx, words, &layout, &[]).expect("kernel");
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
                resident_buffers: &[&table],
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

#[test]
fn readonly_output_binding_is_refused() {
    let ctx = context(&options());
    let mut ro = layout();
    ro.bindings[1].readonly = true;
    // The layout now disagrees with the module, which the layer does not
    // check; run_elementwise refuses before any GPU work.
    let kernel = Pipeline::new(&ctx, spirv(), &ro, &SCALE_2).expect("kernel");
    let input = [0.0f32; 4];
    let mut output = [0.0f32; 4];
    let err = ctx
        .run_elementwise(
            &kernel,
            ElementwiseJob {
                n: 4,
                inputs: &[(bytemuck::cast_slice(&input), 4)],
                outputs: &mut [(bytemuck::cast_slice_mut(&mut output), 4)],
                resident_buffers: &[],
                push: &|c| push(c, 0),
                progress: None,
            },
        )
        .expect_err("output bound to a readonly binding");
    assert!(matches!(err, Error::ReadonlyOutput { output: 0, binding: 1 }), "{err}");
    drop(kernel);
    assert_clean(&ctx);
}

#[test]
fn buffers_and_kernels_drop_on_other_threads_while_the_context_is_busy() {
    // No Drop takes the submit lock: two workers keep the queue busy while a
    // third thread drops each worker's buffers and kernel, and staging
    // buffers drop around every upload and download. A deadlock shows up as
    // the bounded wait running out; plain (not scoped) threads, so a stuck one
    // cannot keep the test from failing.
    let ctx = std::sync::Arc::new(context(&options()));
    let n = 4096usize;
    let (done_tx, done_rx) = std::sync::mpsc::channel();
    let mut workers = Vec::new();
    for worker in 0..2u32 {
        let (ctx, done) = (ctx.clone(), done_tx.clone());
        workers.push(std::thread::spawn(move || {
            let input: Vec<f32> = (0..n).map(|i| i as f32).collect();
            for round in 0..8u32 {
                let kernel = Pipeline::new(&ctx, spirv(), &layout(), &SCALE_2).expect("kernel");
                let inb = Buffer::from_bytes(&ctx, bytemuck::cast_slice(&input)).expect("input");
                let outb = Buffer::new(&ctx, (n * 4) as u64).expect("output");
                let groups = [(n / 64) as u32, 1, 1];
                ctx.dispatch(&kernel, &[&inb, &outb], &push(n as u32, round), groups).expect("dispatch");
                let mut out = vec![0.0f32; n];
                ctx.download(&outb, 0, bytemuck::cast_slice_mut(&mut out)).expect("download");
                let exact = out.iter().enumerate().all(|(i, &v)| v == i as f32 * 2.0 + round as f32);
                assert!(exact, "worker {worker}, round {round}");
                std::thread::spawn(move || drop((kernel, inb, outb))).join().expect("dropping thread");
            }
            done.send(worker).expect("main thread waits");
        }));
    }
    // A worker that panics drops its sender, so the wait ends early then.
    drop(done_tx);
    for _ in 0..2 {
        let r = done_rx.recv_timeout(std::time::Duration::from_secs(300));
        assert!(r.is_ok(), "a worker failed or is stuck: {r:?}");
    }
    // A worker drops its clone of the context after it sends: joined, the last
    // reference is this thread's. Without the join a worker could destroy the
    // context (and the loader unload the driver) while this process exits,
    // which crashed it by SIGSEGV after `test result: ok`: the exiting thread
    // called an exit handler in the driver library the worker had unloaded.
    for w in workers {
        w.join().expect("worker");
    }
    assert_eq!(std::sync::Arc::strong_count(&ctx), 1, "only this thread holds the context");
    assert_clean(&ctx);
}

/// A workgroup size set by a specialization constant is the size `Pipeline::new` checks and the
/// dispatch uses; beyond the device's limits it is a `DeviceLimit`, as is too much shared memory.
#[test]
fn specialized_workgroup_size_is_checked_and_dispatched() {
    let ctx = context(&options());
    let limits = ctx.device_info().limits.clone();
    let (words, layout) = sized_kernel();
    let n = 5000usize;
    let input: Vec<f32> = (0..n).map(|i| i as f32).collect();
    for size in [32u32, 128] {
        let kernel = Pipeline::new(&ctx, words, &layout, &[(1, size.to_le_bytes())]).expect("kernel");
        assert_eq!(kernel.layout().local_size, [size, 1, 1]);
        let mut output = vec![-1.0f32; n];
        ctx.run_elementwise(
            &kernel,
            ElementwiseJob {
                n: n as u64,
                inputs: &[(bytemuck::cast_slice(&input), 4)],
                outputs: &mut [(bytemuck::cast_slice_mut(&mut output), 4)],
                resident_buffers: &[],
                push: &|count| count.to_le_bytes().to_vec(),
                progress: None,
            },
        )
        .expect("run");
        for (i, &v) in output.iter().enumerate() {
            assert_eq!(v, i as f32 + size as f32, "size {size}, element {i}");
        }
    }
    let too_big = limits.max_compute_work_group_invocations + 1;
    match Pipeline::new(&ctx, words, &layout, &[(1, too_big.to_le_bytes())]) {
        Err(Error::DeviceLimit { requested, .. }) => assert_eq!(requested, u64::from(too_big)),
        other => panic!("{too_big} invocations: {other:?}"),
    }
    let mut hungry = layout.clone();
    hungry.workgroup_memory = limits.max_compute_shared_memory_size + 4;
    match Pipeline::new(&ctx, words, &hungry, &[]) {
        Err(Error::DeviceLimit { limit, .. }) => assert_eq!(limit, "maxComputeSharedMemorySize"),
        other => panic!("too much shared memory: {other:?}"),
    }
    assert_clean(&ctx);
}
