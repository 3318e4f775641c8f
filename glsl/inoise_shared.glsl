// inoise_shared.glsl: the INOISE_TABLES_SHARED mode of inoise.glsl (compute shaders only).
//
// Include it right after inoise.glsl, with INOISE_TABLES_SHARED defined before both; inoise.glsl
// declares the functions this file defines and includes nothing itself. Every workgroup
// copies P (and, with INOISE_GRADIENT_EXPANDED, the GP codes) from the embedded or buffer
// tables into shared memory once, as pair tables, and the value walk (inoise_noise3,
// _cell, _periodic, the fractals) then reads one entry for both neighbours: 7 table reads a
// point instead of 14 (docs/SHADERS.md, docs/BENCHMARKS.md). The gradient walks keep the
// plain tables. Needs 2 KiB of shared memory (4 KiB with INOISE_GRADIENT_EXPANDED).
//
// Contract: a workgroup of local_size_x invocations (y = z = 1; local_size_x may be a
// specialization constant, `layout(local_size_x_id = N)`), declared BEFORE this file is
// included (define INOISE_TABLES_SHARED_AFTER_LAYOUT to say so; glsl/kernels/point.glsl does):
// glslang reads gl_WorkGroupSize as (1, 1, 1) above the layout declaration, and every
// invocation would then build the whole table (measured 30x slower on lavapipe). Call
// inoise_tables_shared_init() in every invocation, first in main, in uniform control flow (it
// holds a barrier()).

#ifndef INOISE_SHARED_GLSL
#define INOISE_SHARED_GLSL

#if !defined(INOISE_GLSL) || !defined(INOISE_TABLES_SHARED)
#error "inoise_shared.glsl: define INOISE_TABLES_SHARED, include inoise.glsl, then this file"
#endif

// Pair tables, one entry per uint: inoise_i_shared_p2[n] = P[n] | P[n + 1] << 8 and (with
// INOISE_GRADIENT_EXPANDED) inoise_i_shared_expanded2[n] = code(GP[n]) | code(GP[n + 1]) << 8, for n in
// 0..512 (P[512] = P[0]). Because P repeats with period 256, P[a + c1] = P[a + c0 + 1] for every
// index the walk forms (c1 = (c0 + 1) & 255), so one read gives both neighbours.
#if !defined(INOISE_TABLES_SHARED_AFTER_LAYOUT)
#error "INOISE_TABLES_SHARED: declare layout(local_size_x = ...) in; before including inoise_shared.glsl, and define INOISE_TABLES_SHARED_AFTER_LAYOUT"
#endif
shared uint inoise_i_shared_p2[512];
#if defined(INOISE_GRADIENT_EXPANDED)
shared uint inoise_i_shared_expanded2[512];
#endif

uint inoise_i_byte(uint w, int n) { return (w >> uint((n & 3) << 3)) & 255u; }

// Every invocation of the workgroup must call this before the first noise call. The stride is
// gl_WorkGroupSize.x: a constant, or a specialization constant that the driver folds when it
// creates the pipeline; as fast as a literal on lavapipe (docs/BENCHMARKS.md).
void inoise_tables_shared_init()
{
    for (uint k = gl_LocalInvocationIndex; k < 512u; k += gl_WorkGroupSize.x) {
        int n = int(k);
        int m = (n + 1) & 511;
        inoise_i_shared_p2[k] = inoise_i_byte(inoise_i_p_word(n >> 2), n) | (inoise_i_byte(inoise_i_p_word(m >> 2), m) << 8);
#if defined(INOISE_GRADIENT_EXPANDED)
        inoise_i_shared_expanded2[k] = inoise_i_byte(inoise_i_expanded_word(n >> 2), n) | (inoise_i_byte(inoise_i_expanded_word(m >> 2), m) << 8);
#endif
    }
    barrier();
}

// inoise_i_corner_codes from the pair tables (c1 is implied: each entry holds both
// neighbours). P[X0], P[X1]; then P[A0], P[A1] and P[B0], P[B1]; then both z neighbours of
// each corner's table entry.
void inoise_i_shared_corner_codes(ivec3 c0, out ivec4 h0, out ivec4 h1)
{
    uint qx = inoise_i_shared_p2[c0.x];
    uint qa = inoise_i_shared_p2[int(qx & 255u) + c0.y];
    uint qb = inoise_i_shared_p2[int(qx >> 8) + c0.y];
    ivec4 n0 = ivec4(qa & 255u, qb & 255u, qa >> 8, qb >> 8) + c0.z;
#if defined(INOISE_GRADIENT_EXPANDED)
    uvec4 h = uvec4(inoise_i_shared_expanded2[n0.x], inoise_i_shared_expanded2[n0.y], inoise_i_shared_expanded2[n0.z], inoise_i_shared_expanded2[n0.w]);
#else
    uvec4 h = uvec4(inoise_i_shared_p2[n0.x], inoise_i_shared_p2[n0.y], inoise_i_shared_p2[n0.z], inoise_i_shared_p2[n0.w]);
#endif
    h0 = ivec4(h & 255u);
    h1 = ivec4(h >> 8);
}

#endif // INOISE_SHARED_GLSL
