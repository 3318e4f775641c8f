#version 450
#extension GL_GOOGLE_include_directive : require
// Tiling fractal kernel (docs/SPEC.md §12), what `inoise bake --impl vk` runs: pixel
// i = first + invocation index of a width x height image (2-D) or width x height x depth
// volume (INOISE_TILED_3D), at (px * scale.x, py * scale.y[, pz * scale.z]), with
// inoise_tiled2 / inoise_tiled3. `first` lets an image run in chunks. The octave parameters
// are specialization constants; the period (cells of the first octave per side, validated by
// the host with inoise::Fractal::check_tiling) and the normalising factor (1.0: none) come
// from the host. Tables from the buffer at binding 2 (any seed).
#include "inoise.glsl"
#include "kernels/point.glsl"

layout(constant_id = 0) const int octaves = 4;
layout(constant_id = 1) const float lacunarity = 2.0;
layout(constant_id = 2) const float gain = 0.5;
layout(constant_id = 3) const float offset = 1.0;
// The fractal shape: INOISE_FRACTAL_FBM, _TURBULENCE or _RIDGED (0, 1, 2).
layout(constant_id = 4) const int shape = INOISE_FRACTAL_FBM;
layout(constant_id = 5) const float frequency = 1.0;

layout(std430, set = 0, binding = 1) buffer inoise_Outputs { float inoise_out[]; };
layout(push_constant) uniform inoise_Push {
    uint count;
    uint first;
    uint width;
    uint height;
    vec4 scale;
    ivec4 period;
    float norm;
} inoise_push;

void main()
{
    uint k = inoise_point_index();
    if (k >= inoise_push.count) {
        return;
    }
    uint i = inoise_push.first + k;
    uint px = i % inoise_push.width;
#if defined(INOISE_TILED_3D)
    uint py = (i / inoise_push.width) % inoise_push.height;
    uint pz = i / (inoise_push.width * inoise_push.height);
    INOISE_PRECISE vec3 p = vec3(float(px), float(py), float(pz)) * inoise_push.scale.xyz;
    inoise_out[k] = inoise_tiled3(p, octaves, frequency, lacunarity, gain, offset, shape, inoise_push.norm,
                                  inoise_push.period.xyz);
#else
    uint py = i / inoise_push.width;
    INOISE_PRECISE vec2 p = vec2(float(px), float(py)) * inoise_push.scale.xy;
    inoise_out[k] = inoise_tiled2(p, octaves, frequency, lacunarity, gain, offset, shape, inoise_push.norm,
                                  inoise_push.period.xy);
#endif
}
