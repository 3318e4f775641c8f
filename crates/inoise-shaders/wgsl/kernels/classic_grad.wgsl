// The entry point of a WebGPU-core point kernel (docs/SPEC.md §12).
// inoise_classic3_grad at the xyz of each vec4 point: module classic_grad.
// The SPIR-V module's interface, but for the push constants, which are a uniform buffer at
// @group(0) @binding(3) (the same bytes). inoise_shaders::wgsl_kernel puts the library first.



struct inoise_Push {
    count: u32,
}

@group(0) @binding(0) var<storage, read> inoise_in: array<vec4<f32>>;
@group(0) @binding(1) var<storage, read_write> inoise_out: array<vec4<f32>>;
@group(0) @binding(3) var<uniform> inoise_push: inoise_Push;

const INOISE_POINT_LOCAL_SIZE: u32 = 64u;

@compute @workgroup_size(INOISE_POINT_LOCAL_SIZE)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    // The linear index of a 2-D dispatch, as the SPIR-V kernels compute it.
    let i = id.y * (groups.x * INOISE_POINT_LOCAL_SIZE) + id.x;
    if (i >= inoise_push.count) {
        return;
    }
    inoise_out[i] = inoise_classic3_grad(inoise_in[i].xyz);
}
