// Shared by the WebGPU-core point and cell kernels (docs/SPEC.md §12): the workgroup size and
// the entry point. `main` computes the linear index of a 2-D dispatch as the SPIR-V kernels do,
// i = id.y * (groups.x * local size) + id.x, and calls the kernel's own `inoise_point(i)` for each
// i below the uniform's `count` (push.wgsl or push_periodic.wgsl declares the uniform).

// Invocations a workgroup: the SPIR-V modules' default local size.
const INOISE_POINT_LOCAL_SIZE: u32 = 64u;

@compute @workgroup_size(INOISE_POINT_LOCAL_SIZE)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = id.y * (groups.x * INOISE_POINT_LOCAL_SIZE) + id.x;
    if (i >= inoise_push.count) {
        return;
    }
    inoise_point(i);
}
