// The uniform of the WebGPU-core periodic kernel: the SPIR-V module's push-constant block
// (count, three words of padding, the period), the same bytes, at @group(0) @binding(3).

struct inoise_Push {
    count: u32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
    period: vec4<i32>,
}

@group(0) @binding(3) var<uniform> inoise_push: inoise_Push;
