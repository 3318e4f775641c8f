#version 450
#extension GL_GOOGLE_include_directive : require
// PEER, not Perlin's function: a table-free gradient noise timed next to the inoise kernels
// (`inoise bench` marks it; `inoise check` has no reference for it). Written for inoise from
// the published description of permutation-polynomial hashing (Gustavson and McEwan, "webgl-noise",
// 2011): lattice coordinates are taken mod 289 and hashed with the permutation polynomial
// h(x) = (34 x^2 + x) mod 289; each corner's hash picks a gradient on the octahedron
// |gx| + |gy| + |gz| = 1 (a 7 x 7 grid folded onto its faces), normalised, and the eight corner
// values are blended with the quintic fade. Everything is float arithmetic; no tables, and no
// bit-exactness is claimed (no `precise`).
#include "kernels/point.glsl"

layout(std430, set = 0, binding = 0) readonly buffer inoise_Inputs { vec4 inoise_in[]; };
layout(std430, set = 0, binding = 1) buffer inoise_Outputs { float inoise_out[]; };
layout(push_constant) uniform inoise_Push { uint count; } inoise_push;

vec4 inoise_peer_mod289(vec4 x) { return x - floor(x * (1.0 / 289.0)) * 289.0; }
vec3 inoise_peer_mod289(vec3 x) { return x - floor(x * (1.0 / 289.0)) * 289.0; }
vec4 inoise_peer_hash(vec4 x) { return inoise_peer_mod289((x * 34.0 + 1.0) * x); }

// Gradients for four hashes, as (gx, gy, gz) in three vec4s.
void inoise_peer_gradients(vec4 h, out vec4 gx, out vec4 gy, out vec4 gz)
{
    vec4 a = h * (1.0 / 7.0);
    gx = fract(a) - 0.5;
    gy = fract(floor(a) * (1.0 / 7.0)) - 0.5;
    gz = 0.5 - abs(gx) - abs(gy);
    // Below the equator, fold x and y outwards onto the lower faces.
    vec4 below = step(gz, vec4(0.0));
    gx -= below * (step(vec4(0.0), gx) - 0.5);
    gy -= below * (step(vec4(0.0), gy) - 0.5);
    vec4 inv = inversesqrt(gx * gx + gy * gy + gz * gz);
    gx *= inv;
    gy *= inv;
    gz *= inv;
}

float inoise_peer_noise3(vec3 p)
{
    vec3 i0 = inoise_peer_mod289(floor(p));
    vec3 i1 = inoise_peer_mod289(i0 + 1.0);
    vec3 f0 = fract(p);
    vec3 f1 = f0 - 1.0;
    // Corners in the order (x, y) = (0,0), (1,0), (0,1), (1,1); z = 0 then z = 1.
    vec4 ix = vec4(i0.x, i1.x, i0.x, i1.x);
    vec4 iy = vec4(i0.y, i0.y, i1.y, i1.y);
    vec4 hxy = inoise_peer_hash(inoise_peer_hash(ix) + iy);
    vec4 h0 = inoise_peer_hash(hxy + i0.z);
    vec4 h1 = inoise_peer_hash(hxy + i1.z);
    vec4 gx0, gy0, gz0, gx1, gy1, gz1;
    inoise_peer_gradients(h0, gx0, gy0, gz0);
    inoise_peer_gradients(h1, gx1, gy1, gz1);
    vec4 dx = vec4(f0.x, f1.x, f0.x, f1.x);
    vec4 dy = vec4(f0.y, f0.y, f1.y, f1.y);
    vec4 n0 = gx0 * dx + gy0 * dy + gz0 * f0.z;
    vec4 n1 = gx1 * dx + gy1 * dy + gz1 * f1.z;
    vec3 t = f0 * f0 * f0 * (f0 * (f0 * 6.0 - 15.0) + 10.0);
    vec4 nz = mix(n0, n1, t.z);
    vec2 ny = mix(nz.xy, nz.zw, t.y);
    return 2.2 * mix(ny.x, ny.y, t.x);
}

void main()
{
    uint i = inoise_point_index();
    if (i >= inoise_push.count) {
        return;
    }
    inoise_out[i] = inoise_peer_noise3(inoise_in[i].xyz);
}
