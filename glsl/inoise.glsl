// inoise.glsl: Ken Perlin's Improved Noise (SIGGRAPH 2002) as a GLSL include.
//
// The f32 profile of docs/SPEC.md §3: the same operations in the same order as the Rust
// reference (crates/inoise), so a Vulkan device that honours NoContraction returns the
// bits of `inoise::Noise::noise::<f32>`. Usage, macros and caveats: docs/SHADERS.md.
//
// Layout: configuration, then the Public API (documented prototypes), then the internals,
// then the public definitions last.
//
// Names: every global name starts with `inoise_`, every macro with `INOISE_`. Internal
// helpers, tables and macros are `inoise_i_*` / `INOISE_I_*` ("i" for internal): not a
// stable interface, they may change in any release. Everything else declared here (the
// Public API block, the INOISE_* configuration macros, the INOISE_TABLE_* macros of
// inoise_tables.glsl and the inoise_TablesBuffer block of INOISE_TABLES_BUFFER) is public.
//
// Configuration macros (define before the include):
//   INOISE_GRADIENT_EXPANDED  corner gradients from the expanded table GP (paper §4)
//                             instead of `hash & 15` (same values, up to the sign of a zero)
//   INOISE_TABLES_BUFFER      read P and GP from a storage buffer (docs/SPEC.md §11) bound at
//                             INOISE_TABLES_SET (default 0) / INOISE_TABLES_BINDING (default 2);
//                             needs GLSL 4.30+ / ES 3.10+. Default: tables embedded in the shader.
//   INOISE_EMBED_CONST        embedded tables as `const` arrays instead of private globals
//   INOISE_NO_CLASSIC         leave out classic (1985) noise and its 768-word gradient table
//   INOISE_TABLES_SHARED      compute shaders only: the value walk reads pair tables that every
//                             workgroup builds in shared memory (glsl/inoise_shared.glsl, which
//                             this file includes; needs #include support); call
//                             inoise_tables_shared_init() first in main, in a workgroup of
//                             (local_size_x, 1, 1) (a specialization constant is fine) declared
//                             before this include, then define INOISE_TABLES_SHARED_AFTER_LAYOUT
//   INOISE_PRECISE            the no-contraction qualifier; default `precise` on GLSL >= 4.00 and
//                             ES >= 3.20, empty below (those profiles lose the guarantee)
//
// GLSL ES fragment shaders need `precision highp float; precision highp int;` before the
// include (vertex and compute shaders default to highp). Without #include support, use the
// generated one-file form glsl/inoise_single.glsl.

#ifndef INOISE_GLSL
#define INOISE_GLSL

#ifndef INOISE_PRECISE
#if defined(GL_ES)
#if __VERSION__ >= 320
#define INOISE_PRECISE precise
#else
#define INOISE_PRECISE
#endif
#elif __VERSION__ >= 400
#define INOISE_PRECISE precise
#else
#define INOISE_PRECISE
#endif
#endif

// =======================================================================================
// Public API. Prototypes here, definitions at the end of the file (GLSL needs helpers
// declared before use). Every function is the f32 profile (docs/SPEC.md §3) of the Rust
// function named, with Perlin's permutation (or the buffer's, with INOISE_TABLES_BUFFER):
// bit-identical on a device that honours NoContraction, where `precise` exists (GLSL >= 4.00,
// ES >= 3.20; see INOISE_PRECISE). A zero result may come back as +0 or -0 (compare with ==);
// NaN and infinite inputs give an unspecified value (indices stay in range, SPEC §9).

// Improved Noise at p, period 256 (SPEC §2, §3): inoise::Noise::noise, or noise_gp with
// INOISE_GRADIENT_EXPANDED (same value up to the sign of a zero). Range |v| <= 1.0363538
// (SPEC §10); |f32 - f64| <= 2^-18. The input is a float: at |x| ~ 10^4 it resolves only
// 2^-10 of a cell (error up to 3.1e-3 against the exact point); use inoise_noise3_cell for
// world coordinates (SPEC §4). 0 at every lattice point.
float inoise_noise3(vec3 p);

// Improved Noise at the exact point cell + frac (SPEC §4): inoise::Noise::noise_cell. Full
// fraction precision at any cell (frac in [0, 1) is used as given; other fracs move the cell
// by floor(frac)). inoise_noise3_cell(ivec3(0), p) == inoise_noise3(p).
float inoise_noise3_cell(ivec3 cell, vec3 frac);

// Improved Noise and its analytic gradient, (v, dv/dx, dv/dy, dv/dz), by forward
// differentiation of the same walk (SPEC §3): inoise::Noise::noise_grad. Always the
// `hash & 15` path; .x is bit-identical to inoise_noise3 (hash path). Gradient within 4.2e-6
// of the f64 gradient (SPEC §10).
vec4 inoise_noise3_grad(vec3 p);

// inoise_noise3_grad at the exact point cell + frac: inoise::Noise::noise_cell_grad.
vec4 inoise_noise3_cell_grad(ivec3 cell, vec3 frac);

// Improved Noise tiling with period[a] cells along axis a (SPEC §6), each in 1..=256:
// inoise::Noise::periodic(period).noise; noise(p + period * e_a) == noise(p). Needs
// |p| < 2^31 (an int conversion); beyond that the cell is undefined. Period 256 equals
// inoise_noise3.
float inoise_noise3_periodic(vec3 p, ivec3 period);

// 2-D Improved Noise (SPEC §14): inoise::Noise::noise2, exactly inoise_noise3(vec3(p, 0.0))
// bit for bit up to the sign of a zero, from the four corners of the z = 0 face only (hash
// P[P[P[X] + Y]], grad at z = +0, x then y). With INOISE_GRADIENT_EXPANDED the corners come
// from GP (same value up to the sign of a zero). Range and precision as inoise_noise3.
float inoise_noise2(vec2 p);

// 2-D Improved Noise and its analytic gradient, (v, dv/dx, dv/dy): inoise::Noise::noise2_grad,
// the first three of inoise_noise3_grad(vec3(p, 0.0)) (whose d/dz is not 0 there; it is
// dropped). Always the `hash & 15` path.
vec3 inoise_noise2_grad(vec2 p);

// 2-D Improved Noise tiling with period[a] cells along axis a, each in 1..=256 (|p| < 2^31):
// inoise::Noise::periodic([period.x, period.y, any]).noise2.
float inoise_noise2_periodic(vec2 p, ivec2 period);

#if !defined(INOISE_NO_CLASSIC)
// Classic (1985) noise (SPEC §7): cubic fade, 256 random unit gradients G[P[N]]:
// inoise::Noise::classic. For comparison with Improved Noise; not C2 across cell faces.
float inoise_classic3(vec3 p);

// Classic noise and its analytic gradient, (v, dv/dx, dv/dy, dv/dz): inoise::Noise::classic_grad.
vec4 inoise_classic3_grad(vec3 p);
#endif

// Fractal sums of Improved Noise (SPEC §8): sum = 0, amp = 1, freq = frequency; per octave
// sum = sum + amp * shape(noise(p * freq)); freq = freq * lacunarity; amp = amp * gain; and
// last sum * norm. octaves <= 0 gives 0 (times norm). Without normalisation (norm = 1.0,
// which changes no bit) the range grows with the octaves (fBm: up to 1.0363538 * sum of amp).
// The functions without `frequency` and `norm` have frequency 1 and no normalisation.
const int INOISE_FRACTAL_FBM = 0;        // shape(v) = v
const int INOISE_FRACTAL_TURBULENCE = 1; // shape(v) = |v| (Perlin 1985)
const int INOISE_FRACTAL_RIDGED = 2;     // shape(v) = (offset - |v|)^2

// The fractal sum with one of the INOISE_FRACTAL_* shapes (offset is used by RIDGED only;
// any other shape value counts as FBM): inoise::Fractal with that shape.
float inoise_fractal3(vec3 p, int octaves, float lacunarity, float gain, float offset, int shape);
// fBm: inoise::Noise::fbm.
float inoise_fbm3(vec3 p, int octaves, float lacunarity, float gain);
// Turbulence: inoise::Noise::turbulence.
float inoise_turbulence3(vec3 p, int octaves, float lacunarity, float gain);
// Ridged: inoise::Noise::ridged.
float inoise_ridged3(vec3 p, int octaves, float lacunarity, float gain, float offset);

// The fractal sum with frequency and a normalising factor: inoise::Noise::fractal with
// inoise::Fractal { frequency, normalize, .. }, where norm is Fractal::norm::<f32>() with
// normalisation and 1.0 without. Pass norm from the host (a uniform or push constant):
// inoise_fractal_norm computes it in the shader with a division, which Vulkan lets be 2.5 ULP
// off (SPEC §8), so only a host-computed factor is bit-exact.
float inoise_fractal3_scaled(vec3 p, int octaves, float frequency, float lacunarity, float gain, float offset, int shape, float norm);
// The same in 2-D: inoise::Noise::fractal2 (the 3-D sum at z = 0, up to the sign of a zero).
float inoise_fractal2(vec2 p, int octaves, float frequency, float lacunarity, float gain, float offset, int shape, float norm);
// fBm, turbulence and ridged in 2-D, frequency 1, not normalised: inoise::Noise::fbm2,
// turbulence2, ridged2.
float inoise_fbm2(vec2 p, int octaves, float lacunarity, float gain);
float inoise_turbulence2(vec2 p, int octaves, float lacunarity, float gain);
float inoise_ridged2(vec2 p, int octaves, float lacunarity, float gain, float offset);

// The normalising factor 1 / (1 + gain + ... + gain^(octaves - 1)), the amplitudes summed in
// octave order as inoise::Fractal::amplitude_sum does; 1.0 for octaves <= 0. Computed in the
// shader with a division, which Vulkan only bounds to 2.5 ULP: it may differ from the
// correctly rounded inoise::Fractal::norm::<f32>() in the last bits. For bit-exact results
// compute the factor on the host and pass it in (the shipped kernels do).
float inoise_fractal_norm(int octaves, float gain);

// Tiling fractals (SPEC §8): octave i is periodic noise with int(float(period) * freq_i)
// cells per axis at p * freq_i, otherwise as inoise_fractal2 / inoise_fractal3_scaled:
// inoise::Noise::tiled2 / tiled3. The host must have validated the periods with
// inoise::Fractal::check_tiling (each octave's a whole number in 1..=256 in f32 arithmetic);
// other periods give an unspecified value. The result tiles with period / frequency along
// each axis. inoise_tiled2 uses the 2-D walk.
float inoise_tiled2(vec2 p, int octaves, float frequency, float lacunarity, float gain, float offset, int shape, float norm, ivec2 period);
float inoise_tiled3(vec3 p, int octaves, float frequency, float lacunarity, float gain, float offset, int shape, float norm, ivec3 period);

#if defined(INOISE_TABLES_SHARED)
// Compute shaders only (glsl/inoise_shared.glsl): builds this workgroup's shared pair tables.
// Every invocation must call it once, first in main, in uniform control flow (it holds a
// barrier()), before any noise call.
void inoise_tables_shared_init();
#endif

// =======================================================================================
// Internals.

#ifndef INOISE_TABLES_GLSL
#include "inoise_tables.glsl"
#endif

// ---------------------------------------------------------------------------------------
// Tables. P[n] is byte (n & 3) of word (n >> 2) of the P words; GP[n] likewise of the GP
// words, each byte (gx + 1) | (gy + 1) << 2 | (gz + 1) << 4 (docs/SPEC.md §11).

#if defined(INOISE_EMBED_CONST)
#define INOISE_I_TABLE_STORAGE const
#else
#define INOISE_I_TABLE_STORAGE
#endif

#if defined(INOISE_TABLES_BUFFER)
#ifndef INOISE_TABLES_SET
#define INOISE_TABLES_SET 0
#endif
#ifndef INOISE_TABLES_BINDING
#define INOISE_TABLES_BINDING 2
#endif
#if defined(VULKAN)
layout(std430, set = INOISE_TABLES_SET, binding = INOISE_TABLES_BINDING)
#else
layout(std430, binding = INOISE_TABLES_BINDING)
#endif
readonly buffer inoise_TablesBuffer {
    uint inoise_tables_words[256];
};
uint inoise_i_p_word(int i) { return inoise_tables_words[i]; }
uint inoise_i_gp_word(int i) { return inoise_tables_words[128 + i]; }
#else
INOISE_I_TABLE_STORAGE uint inoise_i_p_words[128] = INOISE_TABLE_P_WORDS;
INOISE_I_TABLE_STORAGE uint inoise_i_gp_words[128] = INOISE_TABLE_GP_WORDS;
uint inoise_i_p_word(int i) { return inoise_i_p_words[i]; }
uint inoise_i_gp_word(int i) { return inoise_i_gp_words[i]; }
#endif

#if !defined(INOISE_NO_CLASSIC)
// Classic gradients: 256 x (x, y, z) as f32 bit patterns, exact by construction.
INOISE_I_TABLE_STORAGE uint inoise_i_classic_bits[768] = INOISE_TABLE_CLASSIC_BITS;
vec3 inoise_i_classic_gradient(int i)
{
    int k = 3 * i;
    return vec3(uintBitsToFloat(inoise_i_classic_bits[k]), uintBitsToFloat(inoise_i_classic_bits[k + 1]),
                uintBitsToFloat(inoise_i_classic_bits[k + 2]));
}
#endif

// P[n] for n in 0..512.
int inoise_i_perm(int n) { return int((inoise_i_p_word(n >> 2) >> uint((n & 3) << 3)) & 255u); }

// The code of GP[n] for n in 0..512: (gx + 1) | (gy + 1) << 2 | (gz + 1) << 4.
int inoise_i_gp_code(int n) { return int((inoise_i_gp_word(n >> 2) >> uint((n & 3) << 3)) & 255u); }

// A GP code as its gradient, floats -1, 0, 1.
vec3 inoise_i_gp_gradient(int code)
{
    return vec3(float((code & 3) - 1), float(((code >> 2) & 3) - 1), float(((code >> 4) & 3) - 1));
}

// GRAD16[h & 15] as floats: per axis 16 two-bit fields (g + 1) in one constant word.
vec3 inoise_i_grad16(int h)
{
    uint s = uint((h & 15) << 1);
    return vec3(float(int((INOISE_TABLE_GRAD16_X >> s) & 3u) - 1), float(int((INOISE_TABLE_GRAD16_Y >> s) & 3u) - 1),
                float(int((INOISE_TABLE_GRAD16_Z >> s) & 3u) - 1));
}

#if defined(INOISE_TABLES_SHARED)
// The shared-memory pair tables and inoise_tables_shared_init (compute only).
#include "inoise_shared.glsl"
#endif

// ---------------------------------------------------------------------------------------
// Scalar building blocks, each result `precise` so no multiply-add is fused.

float inoise_i_fade(float t)
{
    INOISE_PRECISE float r = t * t * t * (t * (t * 6.0 - 15.0) + 10.0);
    return r;
}

float inoise_i_fade_d1(float t)
{
    INOISE_PRECISE float r = t * t * (t * (t * 30.0 - 60.0) + 30.0);
    return r;
}

float inoise_i_fade_cubic(float t)
{
    INOISE_PRECISE float r = t * t * (3.0 - 2.0 * t);
    return r;
}

float inoise_i_fade_cubic_d1(float t)
{
    INOISE_PRECISE float r = t * (6.0 - 6.0 * t);
    return r;
}

float inoise_i_lerp(float t, float a, float b)
{
    INOISE_PRECISE float r = a + t * (b - a);
    return r;
}

// The reference grad(hash, x, y, z).
float inoise_i_grad(int hash, float x, float y, float z)
{
    int h = hash & 15;
    float u = h < 8 ? x : y;
    float v = h < 4 ? y : ((h == 12 || h == 14) ? x : z);
    INOISE_PRECISE float r = ((h & 1) == 0 ? u : -u) + ((h & 2) == 0 ? v : -v);
    return r;
}

// g . d summed x, y, z left to right (expanded-table and classic corners).
float inoise_i_dot3(vec3 g, float x, float y, float z)
{
    INOISE_PRECISE float r = g.x * x + g.y * y + g.z * z;
    return r;
}

// The contribution of a corner at offset (x, y, z) from it, given its table code (see
// inoise_i_corner_codes): grad(P[N], x, y, z), or GP[N] . (x, y, z) with INOISE_GRADIENT_EXPANDED.
float inoise_i_corner(int code, float x, float y, float z)
{
#if defined(INOISE_GRADIENT_EXPANDED)
    return inoise_i_dot3(inoise_i_gp_gradient(code), x, y, z);
#else
    return inoise_i_grad(code, x, y, z);
#endif
}

// A value with its gradient, (v, dv/dx, dv/dy, dv/dz), interpolated by forward-mode rules.
vec4 inoise_i_lerp_dual(vec4 t, vec4 a, vec4 b)
{
    INOISE_PRECISE float dv = b.x - a.x;
    INOISE_PRECISE float v = a.x + t.x * dv;
    INOISE_PRECISE vec3 d = a.yzw + t.yzw * dv + t.x * (b.yzw - a.yzw);
    return vec4(v, d);
}

// The reference's interpolation of the eight corner values, shared by every walk: c_ijk is
// the value at corner (i, j, k) of the cell; interpolated over x first (weight t.x), then
// y (t.y), then z (t.z), in the reference's nesting (docs/SPEC.md §2).
float inoise_i_trilinear(float c000, float c100, float c010, float c110, float c001, float c101, float c011,
                         float c111, vec3 t)
{
    return inoise_i_lerp(t.z, inoise_i_lerp(t.y, inoise_i_lerp(t.x, c000, c100), inoise_i_lerp(t.x, c010, c110)),
                         inoise_i_lerp(t.y, inoise_i_lerp(t.x, c001, c101), inoise_i_lerp(t.x, c011, c111)));
}

// The same nesting for values with their gradients (inoise_i_lerp_dual), with the dual
// weights u, v, w of the x, y and z axes.
vec4 inoise_i_trilinear_dual(vec4 c000, vec4 c100, vec4 c010, vec4 c110, vec4 c001, vec4 c101, vec4 c011,
                             vec4 c111, vec4 u, vec4 v, vec4 w)
{
    return inoise_i_lerp_dual(
        w, inoise_i_lerp_dual(v, inoise_i_lerp_dual(u, c000, c100), inoise_i_lerp_dual(u, c010, c110)),
        inoise_i_lerp_dual(v, inoise_i_lerp_dual(u, c001, c101), inoise_i_lerp_dual(u, c011, c111)));
}

// ---------------------------------------------------------------------------------------
// Cells. floor(x) mod 256 in float (every step exact; 2^-8 instead of a division, which
// Vulkan only bounds to 2.5 ULP), then int, then & 255 so indices stay in range even for
// NaN and infinities (docs/SPEC.md §3, §9).

int inoise_i_wrap256(float fx)
{
    INOISE_PRECISE float m = fx - 256.0 * floor(fx * 0.00390625);
    return int(m) & 255;
}

// The wrapped cell c0, the next cell c1 and the fraction of p, period 256.
void inoise_i_axes(vec3 p, out ivec3 c0, out ivec3 c1, out vec3 f)
{
    vec3 fl = floor(p);
    c0 = ivec3(inoise_i_wrap256(fl.x), inoise_i_wrap256(fl.y), inoise_i_wrap256(fl.z));
    c1 = (c0 + 1) & 255;
    INOISE_PRECISE vec3 r = p - fl;
    f = r;
}

// The same for the exact point cell + frac (docs/SPEC.md §4).
void inoise_i_cell_axes(ivec3 cell, vec3 frac, out ivec3 c0, out ivec3 c1, out vec3 f)
{
    vec3 fl = floor(frac);
    ivec3 w = ivec3(inoise_i_wrap256(fl.x), inoise_i_wrap256(fl.y), inoise_i_wrap256(fl.z));
    c0 = ((cell & 255) + w) & 255;
    c1 = (c0 + 1) & 255;
    INOISE_PRECISE vec3 r = frac - fl;
    f = r;
}

// a mod p in 0..p for p >= 1: the truncated remainder (integer division rounds toward zero),
// moved up by p when negative. Equal to ((a % p) + p) % p, spelled without `%` because naga's
// SPIR-V front end mistranslates OpSMod.
int inoise_i_imod(int a, int p)
{
    int r = a - (a / p) * p;
    return r < 0 ? r + p : r;
}

// The same with a period in 1..=256 per axis: floor(x) mod p as an int, for |x| < 2^31.
void inoise_i_periodic_axes(vec3 p, ivec3 period, out ivec3 c0, out ivec3 c1, out vec3 f)
{
    vec3 fl = floor(p);
    c0 = ivec3(inoise_i_imod(int(fl.x), period.x), inoise_i_imod(int(fl.y), period.y), inoise_i_imod(int(fl.z), period.z)) & 255;
    c1 = ivec3(inoise_i_imod(c0.x + 1, period.x), inoise_i_imod(c0.y + 1, period.y), inoise_i_imod(c0.z + 1, period.z)) & 255;
    INOISE_PRECISE vec3 r = p - fl;
    f = r;
}

// Corner indices: the hash of corner (i, j, k) is P[N]; n0 holds the corners with k = 0 in
// the order (0,0), (1,0), (0,1), (1,1) of (i, j), n1 those with k = 1.
void inoise_i_corners(ivec3 c0, ivec3 c1, out ivec4 n0, out ivec4 n1)
{
    int pa = inoise_i_perm(c0.x);
    int pb = inoise_i_perm(c1.x);
    ivec4 ab = ivec4(inoise_i_perm(pa + c0.y), inoise_i_perm(pb + c0.y), inoise_i_perm(pa + c1.y), inoise_i_perm(pb + c1.y));
    n0 = ab + c0.z;
    n1 = ab + c1.z;
}

// ---------------------------------------------------------------------------------------
// The lattice walk, in the reference's nesting (x innermost, then y, then z).

// The table codes of the eight corners (inoise_i_corner): P[N], or the code of GP[N] with
// INOISE_GRADIENT_EXPANDED; h0 holds the corners with k = 0 in the order (i, j) = (0,0),
// (1,0), (0,1), (1,1), h1 those with k = 1. With INOISE_TABLES_SHARED, from the pair tables.
// The table code of the corner whose index is n: P[N], or the code of GP[N] with
// INOISE_GRADIENT_EXPANDED.
int inoise_i_code(int n)
{
#if defined(INOISE_GRADIENT_EXPANDED)
    return inoise_i_gp_code(n);
#else
    return inoise_i_perm(n);
#endif
}

// The corner codes read from the tables themselves, for any next cell c1 (a periodic
// walk's c1 may wrap to 0 before 256, which the shared pair tables cannot express).
void inoise_i_corner_codes_direct(ivec3 c0, ivec3 c1, out ivec4 h0, out ivec4 h1)
{
    ivec4 n0, n1;
    inoise_i_corners(c0, c1, n0, n1);
    h0 = ivec4(inoise_i_code(n0.x), inoise_i_code(n0.y), inoise_i_code(n0.z), inoise_i_code(n0.w));
    h1 = ivec4(inoise_i_code(n1.x), inoise_i_code(n1.y), inoise_i_code(n1.z), inoise_i_code(n1.w));
}

// The same for period 256 (c1 = (c0 + 1) & 255), from the pair tables with INOISE_TABLES_SHARED.
void inoise_i_corner_codes(ivec3 c0, ivec3 c1, out ivec4 h0, out ivec4 h1)
{
#if defined(INOISE_TABLES_SHARED)
    inoise_i_shared_corner_codes(c0, h0, h1);
#else
    inoise_i_corner_codes_direct(c0, c1, h0, h1);
#endif
}

// The interpolation half of the value walk: the eight corner codes at the fraction f.
float inoise_i_value_of(ivec4 h0, ivec4 h1, vec3 f)
{
    float x0 = f.x, y0 = f.y, z0 = f.z;
    INOISE_PRECISE float x1 = x0 - 1.0;
    INOISE_PRECISE float y1 = y0 - 1.0;
    INOISE_PRECISE float z1 = z0 - 1.0;
    vec3 t = vec3(inoise_i_fade(x0), inoise_i_fade(y0), inoise_i_fade(z0));
    return inoise_i_trilinear(
        inoise_i_corner(h0.x, x0, y0, z0), inoise_i_corner(h0.y, x1, y0, z0),
        inoise_i_corner(h0.z, x0, y1, z0), inoise_i_corner(h0.w, x1, y1, z0),
        inoise_i_corner(h1.x, x0, y0, z1), inoise_i_corner(h1.y, x1, y0, z1),
        inoise_i_corner(h1.z, x0, y1, z1), inoise_i_corner(h1.w, x1, y1, z1),
        t);
}

// The value walk: Improved Noise in the cell c0 (next cell c1 = (c0 + 1) & 255) at the fraction f.
float inoise_i_value_at(ivec3 c0, ivec3 c1, vec3 f)
{
    ivec4 h0, h1;
    inoise_i_corner_codes(c0, c1, h0, h1);
    return inoise_i_value_of(h0, h1, f);
}

// The same for a periodic walk, whose c1 may wrap early.
float inoise_i_value_wrapped(ivec3 c0, ivec3 c1, vec3 f)
{
    ivec4 h0, h1;
    inoise_i_corner_codes_direct(c0, c1, h0, h1);
    return inoise_i_value_of(h0, h1, f);
}

// A corner of the gradient walk: (grad(h, d), GRAD16[h & 15]).
vec4 inoise_i_corner_dual(int n, float x, float y, float z)
{
    int h = inoise_i_perm(n);
    return vec4(inoise_i_grad(h, x, y, z), inoise_i_grad16(h));
}

vec4 inoise_i_grad_at(ivec3 c0, ivec3 c1, vec3 f)
{
    ivec4 n0, n1;
    inoise_i_corners(c0, c1, n0, n1);
    float x0 = f.x, y0 = f.y, z0 = f.z;
    INOISE_PRECISE float x1 = x0 - 1.0;
    INOISE_PRECISE float y1 = y0 - 1.0;
    INOISE_PRECISE float z1 = z0 - 1.0;
    vec4 u = vec4(inoise_i_fade(x0), inoise_i_fade_d1(x0), 0.0, 0.0);
    vec4 v = vec4(inoise_i_fade(y0), 0.0, inoise_i_fade_d1(y0), 0.0);
    vec4 w = vec4(inoise_i_fade(z0), 0.0, 0.0, inoise_i_fade_d1(z0));
    return inoise_i_trilinear_dual(
        inoise_i_corner_dual(n0.x, x0, y0, z0), inoise_i_corner_dual(n0.y, x1, y0, z0),
        inoise_i_corner_dual(n0.z, x0, y1, z0), inoise_i_corner_dual(n0.w, x1, y1, z0),
        inoise_i_corner_dual(n1.x, x0, y0, z1), inoise_i_corner_dual(n1.y, x1, y0, z1),
        inoise_i_corner_dual(n1.z, x0, y1, z1), inoise_i_corner_dual(n1.w, x1, y1, z1),
        u, v, w);
}

// ---------------------------------------------------------------------------------------
// The 2-D walk (docs/SPEC.md §14): the z = 0 face of the 3-D walk. The z cell of z = 0 is 0
// and its fraction +0, so the z fade weight is 0 and a + 0 * (b - a) = a: the 3-D value is
// the bilinear blend of the face's four corners, each grad(P[P[P[X] + Y]], x, y, +0).

// The indices of the face's corners (i, j) = (0,0), (1,0), (0,1), (1,1): P[P[X] + Y] (+ 0).
ivec4 inoise_i_corners2(ivec2 c0, ivec2 c1)
{
    int pa = inoise_i_perm(c0.x);
    int pb = inoise_i_perm(c1.x);
    return ivec4(inoise_i_perm(pa + c0.y), inoise_i_perm(pb + c0.y), inoise_i_perm(pa + c1.y), inoise_i_perm(pb + c1.y));
}

// x first, then y: the 3-D nesting without its z step.
float inoise_i_bilinear(float c00, float c10, float c01, float c11, vec2 t)
{
    return inoise_i_lerp(t.y, inoise_i_lerp(t.x, c00, c10), inoise_i_lerp(t.x, c01, c11));
}

// The 2-D value walk in the cell c0 (next cell c1, which may wrap early) at the fraction f.
// It reads the tables directly, also with INOISE_TABLES_SHARED (a periodic c1 needs it).
float inoise_i_value2_at(ivec2 c0, ivec2 c1, vec2 f)
{
    ivec4 n = inoise_i_corners2(c0, c1);
    ivec4 h = ivec4(inoise_i_code(n.x), inoise_i_code(n.y), inoise_i_code(n.z), inoise_i_code(n.w));
    float x0 = f.x, y0 = f.y;
    INOISE_PRECISE float x1 = x0 - 1.0;
    INOISE_PRECISE float y1 = y0 - 1.0;
    vec2 t = vec2(inoise_i_fade(x0), inoise_i_fade(y0));
    return inoise_i_bilinear(inoise_i_corner(h.x, x0, y0, 0.0), inoise_i_corner(h.y, x1, y0, 0.0),
                             inoise_i_corner(h.z, x0, y1, 0.0), inoise_i_corner(h.w, x1, y1, 0.0), t);
}

// The 2-D gradient walk (vec4 duals as in 3-D; their z part is computed and dropped).
vec3 inoise_i_grad2_at(ivec2 c0, ivec2 c1, vec2 f)
{
    ivec4 n = inoise_i_corners2(c0, c1);
    float x0 = f.x, y0 = f.y;
    INOISE_PRECISE float x1 = x0 - 1.0;
    INOISE_PRECISE float y1 = y0 - 1.0;
    vec4 u = vec4(inoise_i_fade(x0), inoise_i_fade_d1(x0), 0.0, 0.0);
    vec4 v = vec4(inoise_i_fade(y0), 0.0, inoise_i_fade_d1(y0), 0.0);
    vec4 r = inoise_i_lerp_dual(
        v, inoise_i_lerp_dual(u, inoise_i_corner_dual(n.x, x0, y0, 0.0), inoise_i_corner_dual(n.y, x1, y0, 0.0)),
        inoise_i_lerp_dual(u, inoise_i_corner_dual(n.z, x0, y1, 0.0), inoise_i_corner_dual(n.w, x1, y1, 0.0)));
    return r.xyz;
}

// The wrapped cells and the fraction of a 2-D point, period 256.
void inoise_i_axes2(vec2 p, out ivec2 c0, out ivec2 c1, out vec2 f)
{
    vec2 fl = floor(p);
    c0 = ivec2(inoise_i_wrap256(fl.x), inoise_i_wrap256(fl.y));
    c1 = (c0 + 1) & 255;
    INOISE_PRECISE vec2 r = p - fl;
    f = r;
}

// The same with a period in 1..=256 per axis (|p| < 2^31).
void inoise_i_periodic_axes2(vec2 p, ivec2 period, out ivec2 c0, out ivec2 c1, out vec2 f)
{
    vec2 fl = floor(p);
    c0 = ivec2(inoise_i_imod(int(fl.x), period.x), inoise_i_imod(int(fl.y), period.y)) & 255;
    c1 = ivec2(inoise_i_imod(c0.x + 1, period.x), inoise_i_imod(c0.y + 1, period.y)) & 255;
    INOISE_PRECISE vec2 r = p - fl;
    f = r;
}

// What an octave of a fractal adds before its amplitude: n, |n| or (offset - |n|)^2.
float inoise_i_shape(float n, int shape, float offset)
{
    float s = n;
    if (shape == INOISE_FRACTAL_TURBULENCE) {
        s = abs(n);
    } else if (shape == INOISE_FRACTAL_RIDGED) {
        INOISE_PRECISE float r = offset - abs(n);
        INOISE_PRECISE float rr = r * r;
        s = rr;
    }
    return s;
}

// =======================================================================================
// Public definitions (and the classic walk's helpers); the contracts are in the Public API
// block at the top.

// ---------------------------------------------------------------------------------------
// Improved Noise.

// Improved Noise at p (period 256): the f32 profile of inoise::Noise::noise.
float inoise_noise3(vec3 p)
{
    ivec3 c0, c1;
    vec3 f;
    inoise_i_axes(p, c0, c1, f);
    return inoise_i_value_at(c0, c1, f);
}

// Improved Noise at the exact point cell + frac: full fraction precision at any position.
float inoise_noise3_cell(ivec3 cell, vec3 frac)
{
    ivec3 c0, c1;
    vec3 f;
    inoise_i_cell_axes(cell, frac, c0, c1, f);
    return inoise_i_value_at(c0, c1, f);
}

// Improved Noise and its analytic gradient: (value, d/dx, d/dy, d/dz). The value is
// bit-identical to inoise_noise3 (hash path).
vec4 inoise_noise3_grad(vec3 p)
{
    ivec3 c0, c1;
    vec3 f;
    inoise_i_axes(p, c0, c1, f);
    return inoise_i_grad_at(c0, c1, f);
}

// inoise_noise3_grad at the point cell + frac.
vec4 inoise_noise3_cell_grad(ivec3 cell, vec3 frac)
{
    ivec3 c0, c1;
    vec3 f;
    inoise_i_cell_axes(cell, frac, c0, c1, f);
    return inoise_i_grad_at(c0, c1, f);
}

// Improved Noise tiling with period[a] cells along axis a, each in 1..=256 (|p| < 2^31).
float inoise_noise3_periodic(vec3 p, ivec3 period)
{
    ivec3 c0, c1;
    vec3 f;
    inoise_i_periodic_axes(p, period, c0, c1, f);
    return inoise_i_value_wrapped(c0, c1, f);
}

// ---------------------------------------------------------------------------------------
// 2-D Improved Noise: the z = 0 face of the 3-D walk (docs/SPEC.md §14).

float inoise_noise2(vec2 p)
{
    ivec2 c0, c1;
    vec2 f;
    inoise_i_axes2(p, c0, c1, f);
    return inoise_i_value2_at(c0, c1, f);
}

vec3 inoise_noise2_grad(vec2 p)
{
    ivec2 c0, c1;
    vec2 f;
    inoise_i_axes2(p, c0, c1, f);
    return inoise_i_grad2_at(c0, c1, f);
}

float inoise_noise2_periodic(vec2 p, ivec2 period)
{
    ivec2 c0, c1;
    vec2 f;
    inoise_i_periodic_axes2(p, period, c0, c1, f);
    return inoise_i_value2_at(c0, c1, f);
}

// ---------------------------------------------------------------------------------------
// Classic (1985) noise: cubic fade, random unit gradients G[P[N]] (docs/SPEC.md §7).

#if !defined(INOISE_NO_CLASSIC)
float inoise_i_classic_corner(int n, float x, float y, float z)
{
    return inoise_i_dot3(inoise_i_classic_gradient(inoise_i_perm(n)), x, y, z);
}

vec4 inoise_i_classic_corner_dual(int n, float x, float y, float z)
{
    vec3 g = inoise_i_classic_gradient(inoise_i_perm(n));
    return vec4(inoise_i_dot3(g, x, y, z), g);
}

float inoise_classic3(vec3 p)
{
    ivec3 c0, c1;
    vec3 f;
    inoise_i_axes(p, c0, c1, f);
    ivec4 n0, n1;
    inoise_i_corners(c0, c1, n0, n1);
    float x0 = f.x, y0 = f.y, z0 = f.z;
    INOISE_PRECISE float x1 = x0 - 1.0;
    INOISE_PRECISE float y1 = y0 - 1.0;
    INOISE_PRECISE float z1 = z0 - 1.0;
    vec3 t = vec3(inoise_i_fade_cubic(x0), inoise_i_fade_cubic(y0), inoise_i_fade_cubic(z0));
    return inoise_i_trilinear(
        inoise_i_classic_corner(n0.x, x0, y0, z0), inoise_i_classic_corner(n0.y, x1, y0, z0),
        inoise_i_classic_corner(n0.z, x0, y1, z0), inoise_i_classic_corner(n0.w, x1, y1, z0),
        inoise_i_classic_corner(n1.x, x0, y0, z1), inoise_i_classic_corner(n1.y, x1, y0, z1),
        inoise_i_classic_corner(n1.z, x0, y1, z1), inoise_i_classic_corner(n1.w, x1, y1, z1),
        t);
}

// Classic noise and its analytic gradient: (value, d/dx, d/dy, d/dz).
vec4 inoise_classic3_grad(vec3 p)
{
    ivec3 c0, c1;
    vec3 f;
    inoise_i_axes(p, c0, c1, f);
    ivec4 n0, n1;
    inoise_i_corners(c0, c1, n0, n1);
    float x0 = f.x, y0 = f.y, z0 = f.z;
    INOISE_PRECISE float x1 = x0 - 1.0;
    INOISE_PRECISE float y1 = y0 - 1.0;
    INOISE_PRECISE float z1 = z0 - 1.0;
    vec4 u = vec4(inoise_i_fade_cubic(x0), inoise_i_fade_cubic_d1(x0), 0.0, 0.0);
    vec4 v = vec4(inoise_i_fade_cubic(y0), 0.0, inoise_i_fade_cubic_d1(y0), 0.0);
    vec4 w = vec4(inoise_i_fade_cubic(z0), 0.0, 0.0, inoise_i_fade_cubic_d1(z0));
    return inoise_i_trilinear_dual(
        inoise_i_classic_corner_dual(n0.x, x0, y0, z0), inoise_i_classic_corner_dual(n0.y, x1, y0, z0),
        inoise_i_classic_corner_dual(n0.z, x0, y1, z0), inoise_i_classic_corner_dual(n0.w, x1, y1, z0),
        inoise_i_classic_corner_dual(n1.x, x0, y0, z1), inoise_i_classic_corner_dual(n1.y, x1, y0, z1),
        inoise_i_classic_corner_dual(n1.z, x0, y1, z1), inoise_i_classic_corner_dual(n1.w, x1, y1, z1),
        u, v, w);
}
#endif

// ---------------------------------------------------------------------------------------
// Fractal sums (docs/SPEC.md §8): sum = 0, amp = 1, freq = frequency; per octave
// sum = sum + amp * shape(noise(p * freq)); freq = freq * lacunarity; amp = amp * gain;
// then sum * norm (norm = 1.0 changes no bit, so the plain forms are the same sums).

float inoise_fractal3_scaled(vec3 p, int octaves, float frequency, float lacunarity, float gain, float offset,
                             int shape, float norm)
{
    INOISE_PRECISE float sum = 0.0;
    INOISE_PRECISE float amp = 1.0;
    INOISE_PRECISE float freq = frequency;
    for (int i = 0; i < octaves; ++i) {
        INOISE_PRECISE vec3 q = p * freq;
        sum = sum + amp * inoise_i_shape(inoise_noise3(q), shape, offset);
        freq = freq * lacunarity;
        amp = amp * gain;
    }
    INOISE_PRECISE float r = sum * norm;
    return r;
}

float inoise_fractal3(vec3 p, int octaves, float lacunarity, float gain, float offset, int shape)
{
    return inoise_fractal3_scaled(p, octaves, 1.0, lacunarity, gain, offset, shape, 1.0);
}

float inoise_fbm3(vec3 p, int octaves, float lacunarity, float gain)
{
    return inoise_fractal3(p, octaves, lacunarity, gain, 0.0, INOISE_FRACTAL_FBM);
}

float inoise_turbulence3(vec3 p, int octaves, float lacunarity, float gain)
{
    return inoise_fractal3(p, octaves, lacunarity, gain, 0.0, INOISE_FRACTAL_TURBULENCE);
}

float inoise_ridged3(vec3 p, int octaves, float lacunarity, float gain, float offset)
{
    return inoise_fractal3(p, octaves, lacunarity, gain, offset, INOISE_FRACTAL_RIDGED);
}

float inoise_fractal2(vec2 p, int octaves, float frequency, float lacunarity, float gain, float offset, int shape,
                      float norm)
{
    INOISE_PRECISE float sum = 0.0;
    INOISE_PRECISE float amp = 1.0;
    INOISE_PRECISE float freq = frequency;
    for (int i = 0; i < octaves; ++i) {
        INOISE_PRECISE vec2 q = p * freq;
        sum = sum + amp * inoise_i_shape(inoise_noise2(q), shape, offset);
        freq = freq * lacunarity;
        amp = amp * gain;
    }
    INOISE_PRECISE float r = sum * norm;
    return r;
}

float inoise_fbm2(vec2 p, int octaves, float lacunarity, float gain)
{
    return inoise_fractal2(p, octaves, 1.0, lacunarity, gain, 0.0, INOISE_FRACTAL_FBM, 1.0);
}

float inoise_turbulence2(vec2 p, int octaves, float lacunarity, float gain)
{
    return inoise_fractal2(p, octaves, 1.0, lacunarity, gain, 0.0, INOISE_FRACTAL_TURBULENCE, 1.0);
}

float inoise_ridged2(vec2 p, int octaves, float lacunarity, float gain, float offset)
{
    return inoise_fractal2(p, octaves, 1.0, lacunarity, gain, offset, INOISE_FRACTAL_RIDGED, 1.0);
}

// A division: Vulkan bounds OpFDiv to 2.5 ULP, so this may miss Fractal::norm's bits.
float inoise_fractal_norm(int octaves, float gain)
{
    INOISE_PRECISE float total = 0.0;
    INOISE_PRECISE float amp = 1.0;
    for (int i = 0; i < octaves; ++i) {
        total = total + amp;
        amp = amp * gain;
    }
    return octaves <= 0 ? 1.0 : 1.0 / total;
}

// Tiling fractals: octave i is periodic with int(float(period) * freq_i) cells per axis.

float inoise_tiled2(vec2 p, int octaves, float frequency, float lacunarity, float gain, float offset, int shape,
                    float norm, ivec2 period)
{
    INOISE_PRECISE float sum = 0.0;
    INOISE_PRECISE float amp = 1.0;
    INOISE_PRECISE float freq = frequency;
    for (int i = 0; i < octaves; ++i) {
        INOISE_PRECISE vec2 q = p * freq;
        INOISE_PRECISE vec2 cells = vec2(period) * freq;
        ivec2 c0, c1;
        vec2 f;
        inoise_i_periodic_axes2(q, ivec2(cells), c0, c1, f);
        sum = sum + amp * inoise_i_shape(inoise_i_value2_at(c0, c1, f), shape, offset);
        freq = freq * lacunarity;
        amp = amp * gain;
    }
    INOISE_PRECISE float r = sum * norm;
    return r;
}

float inoise_tiled3(vec3 p, int octaves, float frequency, float lacunarity, float gain, float offset, int shape,
                    float norm, ivec3 period)
{
    INOISE_PRECISE float sum = 0.0;
    INOISE_PRECISE float amp = 1.0;
    INOISE_PRECISE float freq = frequency;
    for (int i = 0; i < octaves; ++i) {
        INOISE_PRECISE vec3 q = p * freq;
        INOISE_PRECISE vec3 cells = vec3(period) * freq;
        ivec3 c0, c1;
        vec3 f;
        inoise_i_periodic_axes(q, ivec3(cells), c0, c1, f);
        sum = sum + amp * inoise_i_shape(inoise_i_value_wrapped(c0, c1, f), shape, offset);
        freq = freq * lacunarity;
        amp = amp * gain;
    }
    INOISE_PRECISE float r = sum * norm;
    return r;
}

#endif // INOISE_GLSL
