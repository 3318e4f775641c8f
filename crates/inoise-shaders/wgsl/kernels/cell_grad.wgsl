// inoise_noise3_cell_grad at each (cell, frac) point: module noise_cell_grad.
// Its bindings and `inoise_point(i)`, which `main` (kernels/point.wgsl) calls for each point
// (docs/SPEC.md §12).

struct inoise_CellPoint {
    cell: vec4<i32>,
    frac: vec4<f32>,
}

@group(0) @binding(0) var<storage, read> inoise_in: array<inoise_CellPoint>;
@group(0) @binding(1) var<storage, read_write> inoise_out: array<vec4<f32>>;

fn inoise_point(i: u32) {
    inoise_out[i] = inoise_noise3_cell_grad(inoise_in[i].cell.xyz, inoise_in[i].frac.xyz);
}
