#version 450
#extension GL_GOOGLE_include_directive : require
// 2-D point kernel (docs/SPEC.md §12): inoise_noise2_grad at (x, y) of each vec4 point,
// three floats out (value, d/dx, d/dy: 12 bytes a point, no padding).
#include "inoise.glsl"
#include "kernels/point.glsl"

struct inoise_Grad2 {
    float v;
    float dx;
    float dy;
};

layout(std430, set = 0, binding = 0) readonly buffer inoise_Inputs { vec4 inoise_in[]; };
layout(std430, set = 0, binding = 1) buffer inoise_Outputs { inoise_Grad2 inoise_out[]; };
layout(push_constant) uniform inoise_Push { uint count; } inoise_push;

void main()
{
    uint i = inoise_point_index();
    if (i >= inoise_push.count) {
        return;
    }
    vec3 g = inoise_noise2_grad(inoise_in[i].xy);
    inoise_out[i] = inoise_Grad2(g.x, g.y, g.z);
}
