#version 450
#extension GL_GOOGLE_include_directive : require
// Noise grid kernel (docs/SPEC.md §12): inoise_noise3 at every pixel of a width x height
// image, pixel (px, py) = (i % width, i / width) sampled at
// (origin.x + px * scale.x, origin.y + py * scale.y, z); no input buffer.
// point.glsl first: it declares the workgroup size, which inoise_shared.glsl reads.
#include "kernels/point.glsl"
#include "inoise.glsl"
#if defined(INOISE_TABLES_SHARED)
#include "inoise_shared.glsl"
#endif

layout(std430, set = 0, binding = 1) buffer inoise_Outputs { float inoise_out[]; };
layout(push_constant) uniform inoise_Push {
    uint count;
    uint width;
    uint height;
    float z;
    vec2 origin;
    vec2 scale;
} inoise_push;

void main()
{
#if defined(INOISE_TABLES_SHARED)
    inoise_tables_shared_init();
#endif
    uint i = inoise_point_index();
    if (i >= inoise_push.count) {
        return;
    }
    uint px = i % inoise_push.width;
    uint py = i / inoise_push.width;
    INOISE_PRECISE vec2 xy = inoise_push.origin + vec2(float(px), float(py)) * inoise_push.scale;
    inoise_out[i] = inoise_noise3(vec3(xy, inoise_push.z));
}
