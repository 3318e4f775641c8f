#version 450
#extension GL_GOOGLE_include_directive : require
// Point kernel (docs/SPEC.md §12). Variants differ by -D defines (see spirv/manifest.json).
// point.glsl first: it declares the workgroup size, which inoise_shared.glsl reads.
#include "kernels/point.glsl"
#include "inoise.glsl"
#if defined(INOISE_TABLES_SHARED)
#include "inoise_shared.glsl"
#endif

layout(std430, set = 0, binding = 0) readonly buffer inoise_Inputs { vec4 inoise_in[]; };
layout(std430, set = 0, binding = 1) buffer inoise_Outputs { float inoise_out[]; };
layout(push_constant) uniform inoise_Push { uint count; } inoise_push;

void main()
{
#if defined(INOISE_TABLES_SHARED)
    inoise_tables_shared_init();
#endif
    uint i = inoise_point_index();
    if (i >= inoise_push.count) {
        return;
    }
    inoise_out[i] = inoise_noise3(inoise_in[i].xyz);
}
