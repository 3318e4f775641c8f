// inoise_noise2_grad at the xy of each vec4 point, three floats out (value, d/dx, d/dy: 12
// bytes a point): modules noise2_grad and noise2_grad_buffer.
// Its bindings and `inoise_point(i)`, which `main` (kernels/point.wgsl) calls for each point
// (docs/SPEC.md §12).

struct inoise_Grad2 {
    v: f32,
    dx: f32,
    dy: f32,
}

@group(0) @binding(0) var<storage, read> inoise_in: array<vec4<f32>>;
@group(0) @binding(1) var<storage, read_write> inoise_out: array<inoise_Grad2>;

fn inoise_point(i: u32) {
    let g = inoise_noise2_grad(inoise_in[i].xy);
    inoise_out[i] = inoise_Grad2(g.x, g.y, g.z);
}
