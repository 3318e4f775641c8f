// inoise WGSL gradient source: corner gradients from the expanded table GP (paper §4),
// GP[N] . (x, y, z): the same values as `hash & 15` up to the sign of a zero.

// The table code of the corner whose index is n: the code of GP[N].
fn inoise_i_code(n: i32) -> i32 {
    return inoise_i_expanded_code(n);
}

// The contribution of a corner at offset (x, y, z) from it, given its code: GP[N] . (x, y, z).
fn inoise_i_corner(code: i32, x: f32, y: f32, z: f32) -> f32 {
    return inoise_i_dot3(inoise_i_expanded_gradient(code), x, y, z);
}
