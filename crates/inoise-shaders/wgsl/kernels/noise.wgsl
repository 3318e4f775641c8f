// inoise_noise3 at the xyz of each vec4 point: modules noise_hash, noise_expanded and their _buffer
// forms (the table and gradient sources make the difference).
// Its bindings and `inoise_point(i)`, which `main` (kernels/point.wgsl) calls for each point
// (docs/SPEC.md §12).

@group(0) @binding(0) var<storage, read> inoise_in: array<vec4<f32>>;
@group(0) @binding(1) var<storage, read_write> inoise_out: array<f32>;

fn inoise_point(i: u32) {
    inoise_out[i] = inoise_noise3(inoise_in[i].xyz);
}
