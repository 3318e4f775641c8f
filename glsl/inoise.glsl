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
// Public API block, the INOISE_* configuration macros, the INOISE_TABLE_* macros of the
// generated tables region and the inoise_TablesBuffer block of INOISE_TABLES_BUFFER) is public.
//
// This file includes nothing: #include it, or paste it after #version where the compiler has no
// #include (any resolver works, also one that substitutes #include lines without evaluating
// #if). The tables are a region that
// `cargo xtask shaders` writes from crates/inoise and `cargo xtask shaders --check` holds; the
// rest is hand-written.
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
//                             workgroup builds in shared memory. The mode's code is a second file,
//                             glsl/inoise_shared.glsl: include it right after this one. Declare the
//                             workgroup, (local_size_x, 1, 1) (a specialization constant is fine),
//                             before both, define INOISE_TABLES_SHARED_AFTER_LAYOUT, and call
//                             inoise_tables_shared_init() first in main
//   INOISE_PRECISE            the no-contraction qualifier; default `precise` on GLSL >= 4.00 and
//                             ES >= 3.20, empty below (those profiles lose the guarantee)
//
// GLSL ES fragment shaders need `precision highp float; precision highp int;` before the
// include (vertex and compute shaders default to highp).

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

// Improved Noise at p, period 256 (SPEC §2, §3): inoise::Noise::noise, or noise_expanded with
// INOISE_GRADIENT_EXPANDED (same value up to the sign of a zero). Range |v| <= 1.0363538
// (SPEC §10). No bound on |f32 - f64| is derived (SPEC §10): the largest observed over the
// corpora of inoise::corpus is 2.44e-6 (value) and 7.63e-6 (gradient component). The input is a float: at |x| ~ 10^4 it resolves only
// 2^-10 of a cell (error up to 3.1e-3 against the exact point); use inoise_noise3_cell for
// world coordinates (SPEC §4). 0 at every lattice point.
float inoise_noise3(vec3 p);

// Improved Noise at the exact point cell + frac (SPEC §4): inoise::Noise::noise_cell. Full
// fraction precision at any cell (frac in [0, 1) is used as given; other fracs move the cell
// by floor(frac)). inoise_noise3_cell(ivec3(0), p) == inoise_noise3(p).
float inoise_noise3_cell(ivec3 cell, vec3 frac);

// Improved Noise and its analytic gradient, (v, dv/dx, dv/dy, dv/dz), by forward
// differentiation of the same walk (SPEC §3): inoise::Noise::noise_grad. Always the
// `hash & 15` path; .x is bit-identical to inoise_noise3 (hash path). No bound on the
// gradient's distance from the f64 gradient is derived: the largest observed, any component,
// over the corpora of inoise::corpus is 7.63e-6 (SPEC §10).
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
// other periods give an unspecified value, as do points with |p * freq_i| >= 2^31 - 256. The
// result tiles with period / frequency along each axis. inoise_tiled2 uses the 2-D walk.
float inoise_tiled2(vec2 p, int octaves, float frequency, float lacunarity, float gain, float offset, int shape, float norm, ivec2 period);
float inoise_tiled3(vec3 p, int octaves, float frequency, float lacunarity, float gain, float offset, int shape, float norm, ivec3 period);

#if defined(INOISE_TABLES_SHARED)
// Compute shaders only, defined by glsl/inoise_shared.glsl (include it after this file):
// builds this workgroup's shared pair tables. Every invocation must call it once, first in
// main, in uniform control flow (it holds a barrier()), before any noise call.
void inoise_tables_shared_init();
#endif

// =======================================================================================
// Internals.

// BEGIN generated tables (cargo xtask shaders)
// From crates/inoise: inoise::Perm::PERLIN.gpu_words(), inoise::tables::GRAD16 and
// inoise::tables::CLASSIC_GRAD_F32 (layout: docs/SPEC.md §11). Do not edit this region:
// `cargo xtask shaders` rewrites it and `cargo xtask shaders --check` compares it.
// P[0..512]: entry n in bits 8*(n&3).. of word n>>2.
#define INOISE_TABLE_P_WORDS uint[128](0x5b89a097u, 0x0d830f5au, 0x35605fc9u, 0xe107e9c2u, 0x1e67248cu, 0x63088e45u, 0x0a15f025u, 0x9406be17u, 0x4bea78f7u, 0x3ec51a00u, 0xcbdbfc5eu, 0x200b2375u, 0x5821b139u, 0x573895edu, 0x887d14aeu, 0xaf44a8abu, 0x8647a54au, 0xa61b308bu, 0xe79e924du, 0x7ae56f53u, 0xe685d33cu, 0x295c69dcu, 0x28f52e37u, 0x368f66f4u, 0xa13f1941u, 0x4950d801u, 0xbb844cd1u, 0xa91259d0u, 0x8287c4c8u, 0x569fbc74u, 0xc66d64a4u, 0x4003baadu, 0xfae2d934u, 0xca057b7cu, 0x7e769326u, 0xd45552ffu, 0xe33bcecfu, 0x113a102fu, 0x2a1cbdb6u, 0xd5aab7dfu, 0x0298f877u, 0x46a39a2cu, 0x9b6599ddu, 0x09ac2ba7u, 0xfd271681u, 0x6e6c6213u, 0xe8e0714fu, 0x6870b9b2u, 0xe461f6dau, 0xc1f222fbu, 0x0c90d2eeu, 0xf1a2b3bfu, 0xeb913351u, 0x6bef0ef9u, 0x1fd6c031u, 0x9d6ac7b5u, 0xb0cc54b8u, 0x2d327973u, 0xfe96047fu, 0x5dcdec8au, 0x1d4372deu, 0x8df34818u, 0x424ec380u, 0xb49c3dd7u, 0x5b89a097u, 0x0d830f5au, 0x35605fc9u, 0xe107e9c2u, 0x1e67248cu, 0x63088e45u, 0x0a15f025u, 0x9406be17u, 0x4bea78f7u, 0x3ec51a00u, 0xcbdbfc5eu, 0x200b2375u, 0x5821b139u, 0x573895edu, 0x887d14aeu, 0xaf44a8abu, 0x8647a54au, 0xa61b308bu, 0xe79e924du, 0x7ae56f53u, 0xe685d33cu, 0x295c69dcu, 0x28f52e37u, 0x368f66f4u, 0xa13f1941u, 0x4950d801u, 0xbb844cd1u, 0xa91259d0u, 0x8287c4c8u, 0x569fbc74u, 0xc66d64a4u, 0x4003baadu, 0xfae2d934u, 0xca057b7cu, 0x7e769326u, 0xd45552ffu, 0xe33bcecfu, 0x113a102fu, 0x2a1cbdb6u, 0xd5aab7dfu, 0x0298f877u, 0x46a39a2cu, 0x9b6599ddu, 0x09ac2ba7u, 0xfd271681u, 0x6e6c6213u, 0xe8e0714fu, 0x6870b9b2u, 0xe461f6dau, 0xc1f222fbu, 0x0c90d2eeu, 0xf1a2b3bfu, 0xeb913351u, 0x6bef0ef9u, 0x1fd6c031u, 0x9d6ac7b5u, 0xb0cc54b8u, 0x2d327973u, 0xfe96047fu, 0x5dcdec8au, 0x1d4372deu, 0x8df34818u, 0x424ec380u, 0xb49c3dd7u)
// GP[0..512]: each byte (gx + 1) | (gy + 1) << 2 | (gz + 1) << 4, packed as P.
#define INOISE_TABLE_EXPANDED_WORDS uint[128](0x01211a04u, 0x21100109u, 0x241a0121u, 0x18042112u, 0x1804261au, 0x10291824u, 0x09241a24u, 0x26061804u, 0x01092904u, 0x1824091au, 0x01011a18u, 0x1a011024u, 0x29181821u, 0x04292421u, 0x29212618u, 0x01262901u, 0x06042409u, 0x06011a01u, 0x04181221u, 0x09240110u, 0x0624101au, 0x211a211au, 0x29241804u, 0x06010626u, 0x18012118u, 0x211a2918u, 0x01261a18u, 0x2112211au, 0x12042629u, 0x06011a26u, 0x06212626u, 0x1a100921u, 0x09122126u, 0x0924011au, 0x18061006u, 0x26241201u, 0x10011801u, 0x18091a01u, 0x091a2106u, 0x24090401u, 0x12292904u, 0x0610091au, 0x01242121u, 0x211a0104u, 0x21040618u, 0x181a1210u, 0x291a1801u, 0x291a2112u, 0x26180609u, 0x18121201u, 0x1a1a1218u, 0x18121001u, 0x01181018u, 0x01011821u, 0x01061a18u, 0x21090424u, 0x1a1a2629u, 0x21122110u, 0x18062601u, 0x21211a09u, 0x21101218u, 0x21102929u, 0x1218101au, 0x261a2104u, 0x01211a04u, 0x21100109u, 0x241a0121u, 0x18042112u, 0x1804261au, 0x10291824u, 0x09241a24u, 0x26061804u, 0x01092904u, 0x1824091au, 0x01011a18u, 0x1a011024u, 0x29181821u, 0x04292421u, 0x29212618u, 0x01262901u, 0x06042409u, 0x06011a01u, 0x04181221u, 0x09240110u, 0x0624101au, 0x211a211au, 0x29241804u, 0x06010626u, 0x18012118u, 0x211a2918u, 0x01261a18u, 0x2112211au, 0x12042629u, 0x06011a26u, 0x06212626u, 0x1a100921u, 0x09122126u, 0x0924011au, 0x18061006u, 0x26241201u, 0x10011801u, 0x18091a01u, 0x091a2106u, 0x24090401u, 0x12292904u, 0x0610091au, 0x01242121u, 0x211a0104u, 0x21040618u, 0x181a1210u, 0x291a1801u, 0x291a2112u, 0x26180609u, 0x18121201u, 0x1a1a1218u, 0x18121001u, 0x01181018u, 0x01011821u, 0x01061a18u, 0x21090424u, 0x1a1a2629u, 0x21122110u, 0x18062601u, 0x21211a09u, 0x21101218u, 0x21102929u, 0x1218101au, 0x261a2104u)
// GRAD16[h].x + 1 (resp. .y, .z) in bits 2h..2h+2.
#define INOISE_TABLE_GRAD16_X 0x46552222u
#define INOISE_TABLE_GRAD16_Y 0x2222550au
#define INOISE_TABLE_GRAD16_Z 0x190a0a55u
// Classic gradients G[0..256].x (resp. .y, .z) as f32 bit patterns (uintBitsToFloat).
#define INOISE_TABLE_CLASSIC_X uint[256](0x3f55f70au, 0x3ec72484u, 0xbdf53d45u, 0x3e53aa69u, 0x3eed7ac7u, 0x3f665820u, 0x3f75b4d0u, 0x3e889c7du, 0xbe0bfeb1u, 0x3dec840bu, 0xbf421126u, 0xbea911f4u, 0xbf511cb1u, 0x3f36cf60u, 0x3e9153d9u, 0x3f2b3a2du, 0xbf6063abu, 0xbf67aa13u, 0xbba7ad52u, 0x3ef999f5u, 0xbd3fd9eeu, 0x3f736696u, 0x3f07406du, 0x3e5e5413u, 0x3f14d6c8u, 0xbf5c8fc4u, 0xbf340e94u, 0x3efe3c24u, 0x3da63578u, 0xbf1a1d34u, 0x3ed3b5a2u, 0x3ec23b19u, 0x3f2cab7bu, 0xbf15abeeu, 0xbebd32fau, 0x3f7f8dccu, 0x3f597816u, 0x3f514fa7u, 0x3f3ece4au, 0xbe9ff8deu, 0xbb030f59u, 0xbf2d51c0u, 0x3db5f368u, 0x3d73f76eu, 0x3e4ec8feu, 0x3f70328bu, 0x3ebd999au, 0x3f62606cu, 0xbf15531bu, 0xbee3b120u, 0xbed389fdu, 0xbeb09d4au, 0xbf128174u, 0xbf7906dfu, 0x3f387beeu, 0x3d9487f9u, 0x3f3ddb80u, 0xbeb71b8fu, 0x3f4dd1c3u, 0x3eeb9d5au, 0x3f673ffdu, 0xbe524c72u, 0x3daf8effu, 0xbebc118eu, 0x3f501074u, 0x3e855dceu, 0x3ee08cceu, 0x3f059938u, 0x3f2d5e8eu, 0x3f25d9dbu, 0xbdb30484u, 0x3ef575f2u, 0xbf1297aeu, 0x3f51317du, 0x3ef66236u, 0xbf7f2696u, 0xbbd6ba14u, 0xbee9f050u, 0xbe86dfd7u, 0x3e9f4a35u, 0xbf2004bfu, 0xbdda94b2u, 0x3f1bdd02u, 0x3f65efdbu, 0x3e9dcb40u, 0xbf785909u, 0xbf48bb85u, 0xbf14ec86u, 0x3efdae7du, 0xbf7a5732u, 0x3dd65d2cu, 0x3f55d8edu, 0xbf6b9a2fu, 0x3f55906bu, 0xbd692665u, 0xbf18c8c1u, 0xbf6515eeu, 0xbf63b4a2u, 0xbde039d5u, 0x3ef251a7u, 0xbe5e9adau, 0xbcd3e1deu, 0x3ee7fb65u, 0x3f6be3ffu, 0x3ecfe92au, 0x3f62e80eu, 0xbc3ac21au, 0xbdbea56cu, 0x3de962b2u, 0x3f331fa3u, 0x3f1e803fu, 0xbeee9280u, 0xbeb18324u, 0xbeb8062bu, 0x3e51ff76u, 0x3f692fbfu, 0xbf6df483u, 0xbe811076u, 0xbf3e9780u, 0xbf482d8du, 0xbf14221au, 0xbf047c65u, 0xbeab895au, 0xbe5d9e4du, 0x3e9642a0u, 0xbf26ef1au, 0x3f757240u, 0x3f3cc3c6u, 0xbe91f0f1u, 0x3ea1e307u, 0x3f455b62u, 0xbf7d55b2u, 0xbf2d6cbau, 0xbf38e9b9u, 0x3f527d71u, 0xbf184607u, 0x3d5c3db2u, 0xbf348cc1u, 0xbceb16e0u, 0xbdfacfeeu, 0x3f1e9620u, 0x3c3aa72bu, 0xbf114543u, 0x3e995a22u, 0x3ed243c2u, 0xbf52c17bu, 0x3f43c244u, 0xbf12a433u, 0x3e0044b0u, 0x3e81bef9u, 0xbe46eae8u, 0x3f4aa86bu, 0xbd4d81a2u, 0xbf38ad27u, 0x3f124e7au, 0x3ee11f18u, 0x3d7923c1u, 0x3f7f57c8u, 0x3f1ee77bu, 0x3f079e54u, 0x3eabcc11u, 0xbf79f487u, 0x3c943203u, 0xbe5561deu, 0x3f00238cu, 0x3f585658u, 0x3f739de8u, 0xbf0e793du, 0x3f6008deu, 0xbf018777u, 0x3d839815u, 0xbf4019f1u, 0xbeea77ceu, 0x3d5ab5ebu, 0x3e964a16u, 0xbf0a0c03u, 0xbf53cad5u, 0x3e2bc585u, 0x3ec3b83cu, 0x3f1febe1u, 0xbf041564u, 0xbf4d3de9u, 0x3f75f874u, 0xbecae5deu, 0x3f534999u, 0x3f37aa7au, 0xbf0aa8e3u, 0x3f2ccb9bu, 0xbe557611u, 0x3f29ff60u, 0x3f2f7fedu, 0xbf611ea6u, 0xbd3283c6u, 0xbde75a4bu, 0x3f7716c8u, 0xbf46219bu, 0xbf1297b2u, 0x3f42d08eu, 0xbf1a77dbu, 0x3ec0f892u, 0x3e89a8d7u, 0xbf128c87u, 0x3f36c452u, 0x3f38fcf6u, 0x3e3e5ac3u, 0x3e952a63u, 0x3eea69c5u, 0xbf788132u, 0x3f4e4b61u, 0x3f1a5ff1u, 0xbf47c91bu, 0x3e230921u, 0xbf4788c6u, 0xbea738d2u, 0xbf11b2b7u, 0x3f403e79u, 0xbf546ea2u, 0xbf550144u, 0x3e02da8du, 0xbf690250u, 0x3eba35cau, 0xbef9ea66u, 0x3f6f6f98u, 0xbeceae0cu, 0x3cb834cdu, 0x3f6e8c1cu, 0x3ef3d639u, 0x3f64f8d1u, 0x3f32dd75u, 0xbe9287aau, 0x3f6f5db8u, 0xbe382b75u, 0xbe505b00u, 0xbee3c952u, 0x3f352cccu, 0xbf584904u, 0xbf6dfaa4u, 0x3f5bedefu, 0xbf235faeu, 0xbee6ffcau, 0x3c8af4d6u, 0x3e9e36b6u, 0x3cc96cd6u, 0x3f1d46dcu, 0xbee3775du, 0xbede6deau, 0xbf53c0f3u, 0x3e55ca47u, 0xbf3caac1u, 0xbe99747fu, 0xbf061fc5u, 0xbeb83fc1u, 0x3f421988u, 0x3eefd732u, 0xbf72cbb6u, 0xbe918268u)
#define INOISE_TABLE_CLASSIC_Y uint[256](0xbf074536u, 0x3f306a38u, 0xbe63f45cu, 0x3eda5d6cu, 0x3eca00f1u, 0xbe134148u, 0x3e3e5114u, 0x3f751295u, 0xbf733075u, 0xbd2b6fdbu, 0x3f1b5574u, 0x3f6d49aau, 0x3d1154c5u, 0xbe2348afu, 0xbf1db4ccu, 0xbf3c6001u, 0xbed404bbu, 0xbed96f74u, 0xbe3eb7ceu, 0xbf5a6c27u, 0xbece5aedu, 0x3e31eb8du, 0x3f40bd28u, 0x3f2746d0u, 0x3e71aacfu, 0xbed05dfau, 0xbeb15636u, 0xbf5e18e3u, 0x3c262fd1u, 0xbef1330cu, 0xbf602cc4u, 0x3f49b5bdu, 0x3f2c5c54u, 0xbf17b340u, 0x3f2deaddu, 0x3cbb8ab8u, 0x3f002fd9u, 0xbc9202aeu, 0xbe5931c5u, 0xbf60b508u, 0x3f5e7adfu, 0x3edbb303u, 0x3ede2605u, 0x3e898e26u, 0x3f79fc93u, 0x3e9a7fbdu, 0xbe8cdb00u, 0xbdf01468u, 0x3e84efc2u, 0xbf580b39u, 0x3f5b9871u, 0x3ec250b3u, 0xbdf69fc2u, 0x3e6d59aau, 0x3ebbbbe2u, 0xbe6ee4adu, 0xbee51094u, 0xbf12fd04u, 0xbedf3bfdu, 0x3f0dc2ccu, 0x3eb4ae44u, 0x3f0cc178u, 0xbccb9dd8u, 0x3f66d553u, 0xbde1f5b7u, 0x3ece072bu, 0x3f6609f2u, 0x3c0b0360u, 0x3f06468au, 0xbeaff249u, 0x3f3b55e6u, 0xbf2ea482u, 0x3f4929d2u, 0x3eb2821du, 0x3f5705a9u, 0x3cf25fd1u, 0xbe94269bu, 0xbf312110u, 0x3f3dc65bu, 0x3f0ecd0bu, 0xbeba87e4u, 0x3ebae197u, 0x3ee0d698u, 0xbde2d4e8u, 0x3f5a0bbfu, 0x3c3e0b59u, 0xbf080603u, 0x3f071cf6u, 0x3f189e2bu, 0x3e54e7f1u, 0xbe8f9da6u, 0x3ee15b4eu, 0x3e289d20u, 0xbb7c98acu, 0xbf0eb85fu, 0xbf4154b1u, 0xbea91873u, 0x3e647b9eu, 0xbf578f88u, 0x3f54d67eu, 0x3e5e6929u, 0xbec45a92u, 0x3e9f27a3u, 0xbe8aef7cu, 0x3e94b0c0u, 0xbe63ab4cu, 0x3e0318bfu, 0xbf56742eu, 0x3f1d83bau, 0x3e98708du, 0xbd64186eu, 0x3e4cd226u, 0x3e8072d7u, 0x3dabe398u, 0xbe9c983du, 0x3ea9c921u, 0xbe193ad9u, 0x3f71314bu, 0xbf1d3f52u, 0xbec3c692u, 0xbf4ba752u, 0x3c746692u, 0xbf6e1e02u, 0x3f6382d8u, 0x3f3864f4u, 0xbed8de25u, 0xbd8e5aa1u, 0x3e1794bfu, 0xbf1cf824u, 0x3f716d15u, 0x3ef78412u, 0xbe1268cbu, 0x3f0c4daau, 0xbef6f75bu, 0x3f0fb41eu, 0xbe895e73u, 0xbf24e266u, 0xbe53e8ffu, 0x3f6c9dbdu, 0xbee55c3du, 0xbdd18765u, 0x3f679468u, 0xbf43bc4du, 0x3f717c6du, 0x3f56f089u, 0x3efc187eu, 0xbf248929u, 0xbf1c6f1cu, 0x3f763627u, 0xbec9f7deu, 0xbf6aac23u, 0x3f05cd46u, 0xbea91b2fu, 0xbedccdd0u, 0x3e8a82f6u, 0xbec8217cu, 0xbeb66f9au, 0x3d9125edu, 0xbf0345a6u, 0x3f591dfdu, 0x3d6d5afau, 0xbe2f2ea2u, 0x3f53343fu, 0x3f5a74bdu, 0xbec8d190u, 0xbf02d2b5u, 0x3e3ca788u, 0xbf4a67dfu, 0xbe882748u, 0xbdf15ff7u, 0xbe5e680cu, 0x3f214331u, 0xbe3ff517u, 0x3f5ea8ddu, 0x3e639cf0u, 0x3f517aa2u, 0xbf0ed87eu, 0x3f7502e3u, 0x3d5063e0u, 0x3eb2a9ecu, 0x3ed4da52u, 0xbf189af0u, 0x3d22d8f6u, 0xbf1909eeu, 0xbeadb765u, 0x3f25a388u, 0xbf539659u, 0x3ee313ebu, 0x3d224215u, 0x3f2a7decu, 0x3f35a33eu, 0xbee0aadfu, 0xbf50353du, 0x3f4440fcu, 0x3cf6663bu, 0xbf1c5a51u, 0x3f39d20eu, 0xbf25b83bu, 0x3f3ea1beu, 0xbd5fbd3du, 0x3e95ddcdu, 0xbf3e5398u, 0x3cf992f2u, 0x3ee9dc4bu, 0x3f4d8918u, 0x3f290aa4u, 0x3f11ea60u, 0xbe68b318u, 0x3ee66c4eu, 0xbf1f8f84u, 0xbebf5af0u, 0xbf442eb1u, 0xbeac0e45u, 0xbedd3ed4u, 0x3f43a69du, 0xbf1d35f9u, 0xbf0a3e31u, 0x3ea1a9cau, 0xbd8fb12fu, 0x3e1bffccu, 0x3ea4b0bfu, 0x3f5f3b5fu, 0x3e8de13du, 0x3e867d7fu, 0xbf23a297u, 0x3cea941bu, 0xbf232947u, 0x3ec71e1fu, 0x3f10b0b8u, 0x3f6c00c2u, 0xbdec9106u, 0x3e56978au, 0xbf04938fu, 0x3d882a65u, 0x3f1fbba7u, 0x3f08f02eu, 0x3e1a7deeu, 0xbf02c410u, 0x3f348a34u, 0x3ef28a2du, 0xbf006850u, 0xbf492f46u, 0xbf7c5eb2u, 0x3e7c342au, 0xbe8ccc00u, 0xbe932f27u, 0x3f04429fu, 0xbeadc951u, 0x3eae5effu, 0xbf65535fu, 0x3f544797u, 0xbf3e63f1u, 0xbe9d7a27u, 0xbe1976deu, 0xbea0c120u, 0x3f30f329u)
#define INOISE_TABLE_CLASSIC_Z uint[256](0xbe18ad89u, 0x3f1c85cau, 0x3f77afbau, 0xbf616c03u, 0x3f4b10b3u, 0x3ed2eca9u, 0xbe576e1fu, 0xbde3a6b0u, 0xbe8fce6bu, 0xbf7e0fb0u, 0x3e74cc97u, 0xbe369e54u, 0x3f13656cu, 0x3f2e7fe9u, 0xbf3c1bb8u, 0xbdd874c2u, 0x3e7b50cdu, 0xbcddeb2eu, 0x3f7b846du, 0xbe3dd69au, 0xbf69faddu, 0x3e835b32u, 0x3ec8f1e2u, 0xbf39a5e1u, 0x3f4754afu, 0xbe9b5ccfu, 0xbf1ee9cau, 0x3ce2387cu, 0xbf7f2470u, 0xbf250c12u, 0xbe7f6303u, 0x3ef8560bu, 0x3e9b160eu, 0x3f0dd9a2u, 0x3f224b81u, 0x3d5ec5f9u, 0xbe2a3cf3u, 0x3f1352a7u, 0x3f21ce09u, 0xbeb9f4c9u, 0xbefd491fu, 0x3f19111fu, 0xbf65861fu, 0xbf761db9u, 0x3d99ec0fu, 0xbe2d253bu, 0xbf6321c3u, 0x3ee76bfcu, 0x3f45073au, 0x3e999fffu, 0xbe9c8bb3u, 0x3f5bc4c3u, 0x3f4fa85fu, 0xbb54124bu, 0xbf16a250u, 0xbf783e1eu, 0xbeffe8fbu, 0x3f3c8aeau, 0x3ecf0940u, 0xbf31a7a9u, 0x3e79bcfcu, 0x3f4f446du, 0x3f7efa72u, 0x3e6990aau, 0x3f127318u, 0xbf60ac02u, 0x3c61d0a0u, 0x3f5a5d1eu, 0xbf041860u, 0xbf2e0a6au, 0xbf2d08a0u, 0x3f0d539eu, 0x3e6f5494u, 0xbeeb0381u, 0x3e8074e0u, 0xbd9b4734u, 0xbf750afbu, 0x3f0f1b3bu, 0xbf1e07e4u, 0x3f44fa86u, 0xbf30b988u, 0x3f6cc433u, 0xbf2920fcu, 0xbed9d124u, 0xbed8f43au, 0x3e78361fu, 0x3ea4322au, 0x3f1e6fbbu, 0xbf21b9c8u, 0x3cb67a8cu, 0x3f7441deu, 0x3ea8a0eau, 0xbeb5aa8fu, 0x3f0d2846u, 0x3f540667u, 0xbe8acc26u, 0x3e99b83du, 0x3ecc30a2u, 0x3f0737e9u, 0xbe951535u, 0xbf739cecu, 0xbf6c5557u, 0x3f55e431u, 0x3e8e5981u, 0xbf5dd0bdu, 0xbecff0eeu, 0xbf7de06au, 0xbf09c268u, 0xbf47af5au, 0xbf2641b5u, 0x3f48865cu, 0x3f5ca57cu, 0x3f675f8eu, 0xbf6decb5u, 0xbf6e02deu, 0xbe7b7fecu, 0xbeac9448u, 0xbe6231deu, 0xbe85ed09u, 0xbefc0dbeu, 0xbe3813a9u, 0xbf5b049eu, 0xbe19e1fdu, 0x3eceee24u, 0xbf20e77fu, 0xbf20f829u, 0xbe8d12fdu, 0xbf28b95eu, 0x3f3c9af0u, 0xbdd34c2bu, 0x3ed45286u, 0xbc86ea37u, 0xbefb3220u, 0xbefdbba8u, 0x3dc089e2u, 0x3f41fcd7u, 0x3f435852u, 0xbf2d9550u, 0xbec2e1f9u, 0x3f62b816u, 0xbf473fe0u, 0x3eda28afu, 0x3e9c762du, 0x3e127e71u, 0xbeb608e6u, 0xbe90a2feu, 0x3d3ef6d2u, 0xbf0bdc0cu, 0x3e7966e4u, 0xbf621e68u, 0x3eb2cb57u, 0xbea205d4u, 0x3f714abdu, 0xbf0ab737u, 0xbf4653fdu, 0xbf4f0279u, 0x3f6eb096u, 0x3c2726a0u, 0xbf17d51bu, 0x3bf8d0b1u, 0xbf70b3abu, 0xbe071392u, 0xbf109808u, 0x3ef4ae63u, 0x3f45923fu, 0xbe20f8e0u, 0x3e7bcaabu, 0xbe82ad96u, 0xbecefa87u, 0xbf5abdd5u, 0x3f7958cfu, 0xbe4d0950u, 0xbf5e7633u, 0x3efb2c05u, 0xbf6e03ecu, 0x3e4bddb0u, 0xbd84b25eu, 0x3e720992u, 0x3f6c32ddu, 0x3f32d50cu, 0xbf3fbcdcu, 0x3d31c2f6u, 0xbe8c70deu, 0x3f326404u, 0xbee713f1u, 0xbe842925u, 0xbe1cfc93u, 0xbf16f3deu, 0x3f7a2ba9u, 0xbeae0108u, 0x3e2706beu, 0x3e3d3d86u, 0xbf148783u, 0x3f21d0a8u, 0x3e8505c1u, 0xbe2b4ab1u, 0x3ec31d27u, 0x3d2f7250u, 0x3e921561u, 0xbf6cb56du, 0xbf6ae961u, 0x3eb10899u, 0xbf3315c3u, 0x3f04d36bu, 0x3f11014du, 0xbf313221u, 0x3f2ea9cfu, 0x3d9f6bfau, 0x3ec506e3u, 0xbefee915u, 0x3f00536au, 0xbf1f5563u, 0xbf075b2bu, 0xbf573149u, 0xbe9b4a77u, 0xbe789c9au, 0x3e1014e0u, 0xbee98147u, 0x3f7d43deu, 0xbec532ccu, 0x3f5fccf5u, 0x3d16fd6eu, 0xbe615a1fu, 0xbf605ac2u, 0xbf44ca50u, 0x3eb93aa0u, 0x3f1b14e6u, 0xbe6220ffu, 0xbee0921cu, 0x3e85ba91u, 0xbeaba4efu, 0xbf760b71u, 0xbf54b62fu, 0x3f64a2efu, 0xbea9ab8du, 0x3c09c536u, 0x3eac2a55u, 0xbd034b36u, 0xbe9e1e61u, 0x3f419f38u, 0xbf5d6c97u, 0xbf091f9au, 0x3e29fab0u, 0xbf3fe5b8u, 0xbf5a46e7u, 0x3f5a856bu, 0x3e6266b3u, 0x3f6acba7u, 0xbf1576beu, 0x3ea807fdu, 0xbe475cacu, 0xbf10395au, 0x3f132db6u, 0x3f5ee5afu, 0x3d33687au, 0x3f2a17b7u)
// END generated tables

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
uint inoise_i_expanded_word(int i) { return inoise_tables_words[128 + i]; }
#else
INOISE_I_TABLE_STORAGE uint inoise_i_p_words[128] = INOISE_TABLE_P_WORDS;
INOISE_I_TABLE_STORAGE uint inoise_i_expanded_words[128] = INOISE_TABLE_EXPANDED_WORDS;
uint inoise_i_p_word(int i) { return inoise_i_p_words[i]; }
uint inoise_i_expanded_word(int i) { return inoise_i_expanded_words[i]; }
#endif

#if !defined(INOISE_NO_CLASSIC)
// Classic gradients: G[i] = (x[i], y[i], z[i]) as f32 bit patterns, exact by construction.
// Three tables of 256 words, not one of 768: lavapipe's JIT time grows faster than a private
// array's length (docs/SHADERS.md, "Table storage").
INOISE_I_TABLE_STORAGE uint inoise_i_classic_x[256] = INOISE_TABLE_CLASSIC_X;
INOISE_I_TABLE_STORAGE uint inoise_i_classic_y[256] = INOISE_TABLE_CLASSIC_Y;
INOISE_I_TABLE_STORAGE uint inoise_i_classic_z[256] = INOISE_TABLE_CLASSIC_Z;
vec3 inoise_i_classic_gradient(int i)
{
    return uintBitsToFloat(uvec3(inoise_i_classic_x[i], inoise_i_classic_y[i], inoise_i_classic_z[i]));
}
#endif

// P[n] for n in 0..512.
int inoise_i_perm(int n) { return int((inoise_i_p_word(n >> 2) >> uint((n & 3) << 3)) & 255u); }

// The code of GP[n] for n in 0..512: (gx + 1) | (gy + 1) << 2 | (gz + 1) << 4.
int inoise_i_expanded_code(int n) { return int((inoise_i_expanded_word(n >> 2) >> uint((n & 3) << 3)) & 255u); }

// A GP code as its gradient, floats -1, 0, 1.
vec3 inoise_i_expanded_gradient(int code)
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
// The corner codes from the shared-memory pair tables: defined by glsl/inoise_shared.glsl.
void inoise_i_shared_corner_codes(ivec3 c0, out ivec4 h0, out ivec4 h1);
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

// The reference grad(hash, x, y, z). Each choice is between named values, which glslang
// emits as a select rather than a branch: with branches in every corner, SwiftShader took
// 10 s, not 0.05 s, to compile a loop of inoise_noise3 (the fractal sums; docs/BENCHMARKS.md).
float inoise_i_grad(int hash, float x, float y, float z)
{
    int h = hash & 15;
    float u = h < 8 ? x : y;
    float x_or_z = (h == 12 || h == 14) ? x : z;
    float v = h < 4 ? y : x_or_z;
    float minus_u = -u;
    float minus_v = -v;
    INOISE_PRECISE float r = ((h & 1) == 0 ? u : minus_u) + ((h & 2) == 0 ? v : minus_v);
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
    return inoise_i_dot3(inoise_i_expanded_gradient(code), x, y, z);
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
    return inoise_i_expanded_code(n);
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

// The tiling fractals' cells: a mod p in 0..p for p in 1..=256 and |a| < 2^31 - 256, with
// unsigned operations only: a plus the least multiple of p at or above 2^31 is in 0..2^32, so its
// unsigned remainder is a mod p. Not inoise_i_imod: inside an octave loop its signed remainder
// and select made SwiftShader's compiler (Subzero) grow without bound in the 3-D walk (measured:
// > 4 GB in 50 s; this form compiles at once).
int inoise_i_tile_mod(int a, int p)
{
    uint up = uint(p);
    uint bias = 0x80000000u + (up - 0x80000000u % up) % up;
    return int((uint(a) + bias) % up);
}

// The cell of one axis of an octave of a tiling fractal and the next one, wrapped by period.
ivec2 inoise_i_tile_cells(float fl, int period)
{
    int c0 = inoise_i_tile_mod(int(fl), period) & 255;
    int c1 = c0 + 1 == period ? 0 : c0 + 1;
    return ivec2(c0, c1 & 255);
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
        ivec2 period_i = ivec2(cells);
        vec2 fl = floor(q);
        ivec2 x = inoise_i_tile_cells(fl.x, period_i.x), y = inoise_i_tile_cells(fl.y, period_i.y);
        INOISE_PRECISE vec2 f = q - fl;
        sum = sum + amp * inoise_i_shape(inoise_i_value2_at(ivec2(x.x, y.x), ivec2(x.y, y.y), f), shape, offset);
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
        ivec3 period_i = ivec3(cells);
        vec3 fl = floor(q);
        ivec2 x = inoise_i_tile_cells(fl.x, period_i.x), y = inoise_i_tile_cells(fl.y, period_i.y),
              z = inoise_i_tile_cells(fl.z, period_i.z);
        INOISE_PRECISE vec3 f = q - fl;
        float n = inoise_i_value_wrapped(ivec3(x.x, y.x, z.x), ivec3(x.y, y.y, z.y), f);
        sum = sum + amp * inoise_i_shape(n, shape, offset);
        freq = freq * lacunarity;
        amp = amp * gain;
    }
    INOISE_PRECISE float r = sum * norm;
    return r;
}

#endif // INOISE_GLSL
