// inoise WGSL gradient source: corner gradients from `hash & 15`, the reference's grad(). The
// library's default.

// The table code of the corner whose index is n: P[N].
fn inoise_i_code(n: i32) -> i32 {
    return inoise_i_perm(n);
}

// The contribution of a corner at offset (x, y, z) from it, given its code: grad(P[N], x, y, z).
fn inoise_i_corner(code: i32, x: f32, y: f32, z: f32) -> f32 {
    return inoise_i_grad(code, x, y, z);
}
