//! Out-of-bounds detection: guard regions around every bound buffer, checked
//! after each dispatch, and GPU-assisted validation for what guards cannot see
//! (on lavapipe, which drops accesses past a descriptor's range).

mod common;

use common::{assert_clean, compile, context, options, run_f32};
use inoise_vk::{Access, BindingDesc, BoundsCheck, Buffer, ContextOptions, Error, GUARD_BYTES, KernelLayout, Pipeline};

/// `out[i] = in[i] + 1` for `i < count`, then `EXTRA` (a statement that may
/// step outside the buffers; `i`, `count` are in scope).
fn kernel_source(extra: &str) -> String {
    format!(
        "#version 450\n\
         layout(local_size_x = 64) in;\n\
         layout(set = 0, binding = 0) readonly buffer In {{ float v[]; }} inp;\n\
         layout(set = 0, binding = 1) buffer Out {{ float v[]; }} outp;\n\
         layout(set = 0, binding = 2) buffer Table {{ float v[]; }} table;\n\
         layout(push_constant) uniform Pc {{ uint count; }} pc;\n\
         void main() {{\n\
             uint i = gl_GlobalInvocationID.y * (gl_NumWorkGroups.x * gl_WorkGroupSize.x) + gl_GlobalInvocationID.x;\n\
             uint count = pc.count;\n\
             if (i >= count) return;\n\
             outp.v[i] = inp.v[i] + table.v[0];\n\
             {extra}\n\
         }}\n"
    )
}

fn layout() -> KernelLayout {
    let binding = |binding, readonly| BindingDesc { set: 0, binding, readonly };
    KernelLayout {
        entry_point: "main".into(),
        local_size: [64, 1, 1],
        local_size_x_id: None,
        workgroup_memory: 0,
        bindings: vec![binding(0, true), binding(1, false), binding(2, false)],
        push_constant_size: 4,
        spec_constants: vec![],
    }
}

/// Run the kernel with `extra` over `n` elements (chunks of at most `budget`
/// bytes' worth), the table a resident buffer of 4 floats.
fn run(opts: &ContextOptions, name: &str, extra: &str, n: usize) -> Result<Vec<f32>, Error> {
    let ctx = context(opts);
    let words = compile(name, &kernel_source(extra));
    let kernel = Pipeline::new(&ctx, &words, &layout(), &[]).expect("kernel");
    let table = Buffer::from_bytes(&ctx, bytemuck::cast_slice(&[1.0f32, 2.0, 3.0, 4.0])).expect("table");
    let input: Vec<f32> = (0..n).map(|i| i as f32).collect();
    let (r, output) = run_f32(&ctx, &kernel, &input, &[&table], &|c| c.to_le_bytes().to_vec());
    drop((kernel, table));
    // A finding is the error, not also a message.
    assert_clean(&ctx);
    r.map(|_| output)
}

fn gpu_assisted() -> ContextOptions {
    ContextOptions { gpu_assisted: true, ..options() }
}

/// The error's binding, offset, access and how it was found.
fn finding(r: Result<Vec<f32>, Error>) -> (Option<u32>, i64, u64, Access, BoundsCheck) {
    match r {
        Err(Error::OutOfBounds { binding, offset, size, access, check }) => (binding, offset, size, access, check),
        Err(e) => panic!("another error: {e}"),
        Ok(_) => panic!("the out-of-bounds access was not detected"),
    }
}

#[test]
fn a_clean_kernel_passes_both_checks() {
    for opts in [options(), gpu_assisted()] {
        let out = run(&opts, "clean", "", 1000).expect("no finding");
        assert!(out.iter().enumerate().all(|(i, &v)| v == i as f32 + 1.0));
    }
}

#[test]
fn a_write_just_past_the_end_changes_the_guard() {
    // 64 floats after the 1000 of the output: bytes 4000..4256 of binding 1.
    let r = run(&options(), "near", "outp.v[count + (i & 63u)] = -7.0;", 1000);
    let (binding, offset, size, access, check) = finding(r);
    assert_eq!((binding, offset, size, access), (Some(1), 4000, 4000, Access::Write));
    assert_eq!(check, BoundsCheck::Guard { changed: 256, guard: GUARD_BYTES });
}

#[test]
fn a_write_past_a_resident_buffer_names_its_binding() {
    let r = run(&options(), "table", "if (i == 0u) table.v[5] = -7.0;", 100);
    let (binding, offset, size, _, check) = finding(r);
    assert_eq!((binding, offset, size), (Some(2), 20, 16));
    assert!(matches!(check, BoundsCheck::Guard { changed: 4, .. }), "{check:?}");
}

#[test]
fn the_guard_follows_the_data_of_a_short_last_chunk() {
    // 4 KiB budget at 8 bytes an element: chunks of 256, the last one 1000 - 768 = 232
    // elements long in 256-element buffers: `out[count]` lies inside the vk::Buffer.
    let opts = ContextOptions { memory_budget: 4 << 10, ..options() };
    let (binding, offset, size, ..) = finding(run(&opts, "chunk", "if (i == 0u) outp.v[count] = -7.0;", 1000));
    assert_eq!((binding, offset, size), (Some(1), 1024, 1024), "already the first chunk");
    let last = "if (i == 0u && count < 256u) outp.v[count] = -7.0;";
    let (binding, offset, size, ..) = finding(run(&opts, "last", last, 1000));
    assert_eq!((binding, offset, size), (Some(1), 232 * 4, 232 * 4));
}

#[test]
fn a_write_of_the_guard_word_itself_is_not_seen() {
    // What the docs say: the pattern is an f32 signalling NaN, which arithmetic never yields.
    let same = format!("outp.v[count + (i & 63u)] = uintBitsToFloat({}u);", inoise_vk::GUARD_WORD);
    assert!(run(&options(), "pattern", &same, 1000).is_ok());
}

#[test]
fn gpu_assisted_validation_sees_what_guards_cannot() {
    // Before the start: lavapipe drops it (outside the descriptor), GPU-AV sees it.
    let before = "outp.v[int(i & 63u) - 64] = -7.0;";
    assert!(run(&options(), "before", before, 1000).is_ok(), "dropped by lavapipe: guards cannot see it");
    let (binding, offset, _, access, check) = finding(run(&gpu_assisted(), "before_av", before, 1000));
    assert_eq!((binding, access, check), (Some(1), Access::Write, BoundsCheck::GpuAssisted));
    // The highest byte of one of the stores to `v[-64]` .. `v[-1]`.
    assert!((-256..0).contains(&offset), "{offset}");

    // Far past the end, beyond the guard: a write, then a read.
    let far = "outp.v[count + (1u << 22) + i] = -7.0;";
    assert!(run(&options(), "far", far, 1000).is_ok(), "dropped by lavapipe");
    let (binding, offset, _, access, _) = finding(run(&gpu_assisted(), "far_av", far, 1000));
    assert_eq!((binding, access), (Some(1), Access::Write));
    assert!(offset >= 4 * (1000 + (1 << 22)), "{offset}");

    let read = "if (inp.v[count + (1u << 22) + i] == 12345.0) outp.v[i] = 0.0;";
    let (binding, _, size, access, _) = finding(run(&gpu_assisted(), "read_av", read, 1000));
    assert_eq!((binding, size, access), (Some(0), 4000, Access::Read));
}

#[test]
fn dispatch_checks_the_guards_of_every_buffer() {
    let ctx = context(&options());
    let words = compile("dispatch", &kernel_source("if (i == 0u) outp.v[count + 3u] = -7.0;"));
    let kernel = Pipeline::new(&ctx, &words, &layout(), &[]).expect("kernel");
    let buffers: Vec<Buffer> = [256u64, 256, 16].iter().map(|&s| Buffer::new(&ctx, s).expect("buffer")).collect();
    let refs: Vec<&Buffer> = buffers.iter().collect();
    // 64 elements of 4 bytes: the store lands 12 bytes past the end of binding 1.
    let e = ctx.dispatch(&kernel, &refs, &64u32.to_le_bytes(), [1, 1, 1]).unwrap_err();
    assert!(matches!(e, Error::OutOfBounds { binding: Some(1), offset: 268, size: 256, .. }), "{e}");
    assert_eq!(
        e.to_string(),
        "out-of-bounds access: the kernel wrote binding 1 at byte offset 268, after the end of its 256 bytes; \
         4 bytes changed in the 65536-byte guard region there"
    );
    drop(refs);
    drop((buffers, kernel));
    assert_clean(&ctx);
}
