#version 450
#extension GL_GOOGLE_include_directive : require
// Figure 2 of Perlin 2002 (docs/PAPER.md): high-frequency noise on the slice z = 0.37,
// 16 pixels a cell. Mirrors `inoise_cli::paper::fig2_value`; every operation is exact or
// the f32 profile, so the values are bit-identical to the CPU's.
#include "inoise.glsl"
#include "kernels/point.glsl"
// The scene constants INOISE_FIG2_*, generated from inoise::figures::fig2.
#define INOISE_PAPER_FIG2
#include "kernels/paper_scene.glsl"

layout(std430, set = 0, binding = 1) buffer inoise_Outputs { float inoise_out[]; };
layout(push_constant) uniform inoise_Push {
    uint count;
    uint size;      // the image is size x size pixels, row-major
    float inv_size; // 1 / size, computed on the CPU (a division here would not be exact)
    uint basis;     // 0: panel (a), classic 1985 noise; 1: panel (b), Improved Noise
} inoise_push;

void main()
{
    uint i = inoise_point_index();
    if (i >= inoise_push.count) {
        return;
    }
    uint px = i % inoise_push.size;
    uint py = i / inoise_push.size;
    INOISE_PRECISE vec3 p = vec3((float(px) + 0.5) * INOISE_FIG2_CELLS_PER_PIXEL,
                                 (float(py) + 0.5) * INOISE_FIG2_CELLS_PER_PIXEL, INOISE_FIG2_Z);
    inoise_out[i] = inoise_push.basis == 0u ? inoise_classic3(p) : inoise_noise3(p);
}
