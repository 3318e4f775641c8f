#version 450
#extension GL_GOOGLE_include_directive : require
// fBm grid kernel (docs/SPEC.md §12): one float per pixel of a width x height image, pixel
// (px, py) = (i % width, i / width) sampled at (origin.x + px * scale.x, origin.y + py * scale.y, z).
// The shape and octave parameters are specialization constants; frequency (5) and the
// normalising factor (6, from the host: a division in the shader may be 2.5 ULP off) default
// to 1.0, which changes no bit, so hosts that set only 0-4 get the sums they always got.
#include "inoise.glsl"
#include "kernels/point.glsl"

layout(constant_id = 0) const int octaves = 4;
layout(constant_id = 1) const float lacunarity = 2.0;
layout(constant_id = 2) const float gain = 0.5;
layout(constant_id = 3) const float offset = 1.0;
// The fractal shape: INOISE_FRACTAL_FBM, _TURBULENCE or _RIDGED (0, 1, 2).
layout(constant_id = 4) const int shape = INOISE_FRACTAL_FBM;
layout(constant_id = 5) const float frequency = 1.0;
layout(constant_id = 6) const float norm = 1.0;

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
    uint i = inoise_point_index();
    if (i >= inoise_push.count) {
        return;
    }
    uint px = i % inoise_push.width;
    uint py = i / inoise_push.width;
    INOISE_PRECISE vec2 xy = inoise_push.origin + vec2(float(px), float(py)) * inoise_push.scale;
    inoise_out[i] = inoise_fractal3_scaled(vec3(xy, inoise_push.z), octaves, frequency, lacunarity, gain, offset, shape, norm);
}
