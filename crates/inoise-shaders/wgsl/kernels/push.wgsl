// The uniform of the WebGPU-core point and cell kernels: the SPIR-V module's push-constant
// block, the same bytes, at @group(0) @binding(3) (plain WebGPU has no push constants).

struct inoise_Push {
    count: u32,
}

@group(0) @binding(3) var<uniform> inoise_push: inoise_Push;
