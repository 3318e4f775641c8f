#version 450
#extension GL_GOOGLE_include_directive : require
// 2-D point kernel (docs/SPEC.md §12): inoise_noise2 at (x, y) of each vec4 point (z and w
// unused), one float out. Variants differ by -D defines (see spirv/manifest.json).
#include "inoise.glsl"
#include "kernels/point.glsl"

layout(std430, set = 0, binding = 0) readonly buffer inoise_Inputs { vec4 inoise_in[]; };
layout(std430, set = 0, binding = 1) buffer inoise_Outputs { float inoise_out[]; };
layout(push_constant) uniform inoise_Push { uint count; } inoise_push;

void main()
{
    uint i = inoise_point_index();
    if (i >= inoise_push.count) {
        return;
    }
    inoise_out[i] = inoise_noise2(inoise_in[i].xy);
}
