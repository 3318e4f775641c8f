#version 450
#extension GL_GOOGLE_include_directive : require
// Figure 1 of Perlin 2002 (docs/PAPER.md): a superquadric x^4 + y^4 + z^4 = 1 seen along -z,
// its normal tilted by the noise gradient and lit with a tight highlight that shows the
// normal's derivative. Mirrors `inoise_cli::paper::fig1_pixel` operation for operation;
// sqrt and pow are not correctly rounded in Vulkan, so the image is compared with a bound.
#include "inoise.glsl"
#include "kernels/point.glsl"
// The scene constants INOISE_FIG1_*, generated from inoise::figures::fig1.
#define INOISE_PAPER_FIG1
#include "kernels/paper_scene.glsl"

layout(std430, set = 0, binding = 1) buffer inoise_Outputs { float inoise_out[]; };
layout(push_constant) uniform inoise_Push {
    uint count;
    uint size;      // the image is size x size pixels, row-major
    float inv_size; // 1 / size, computed on the CPU (a division here would not be exact)
    uint basis;     // 0: panel (a), classic 1985 noise; 1: panel (b), Improved Noise
} inoise_push;

float inoise_fig1_dot(vec3 a, vec3 b)
{
    INOISE_PRECISE float r = a.x * b.x + a.y * b.y + a.z * b.z;
    return r;
}

vec3 inoise_fig1_normalize(vec3 a)
{
    INOISE_PRECISE float inv = 1.0 / sqrt(inoise_fig1_dot(a, a));
    INOISE_PRECISE vec3 r = vec3(a.x * inv, a.y * inv, a.z * inv);
    return r;
}

void main()
{
    uint i = inoise_point_index();
    if (i >= inoise_push.count) {
        return;
    }
    uint px = i % inoise_push.size;
    uint py = i / inoise_push.size;
    INOISE_PRECISE float x = ((float(px) + 0.5) * inoise_push.inv_size * 2.0 - 1.0) * INOISE_FIG1_EXTENT;
    INOISE_PRECISE float y = (1.0 - (float(py) + 0.5) * inoise_push.inv_size * 2.0) * INOISE_FIG1_EXTENT;
    INOISE_PRECISE float r = 1.0 - x * x * x * x - y * y * y * y;
    if (r <= 0.0) {
        inoise_out[i] = INOISE_FIG1_BACKGROUND;
        return;
    }
    float z = sqrt(sqrt(r));
    INOISE_PRECISE vec3 cube = vec3(x * x * x, y * y * y, z * z * z);
    vec3 n = inoise_fig1_normalize(cube);
    INOISE_PRECISE vec3 q = vec3(x * INOISE_FIG1_FREQ, y * INOISE_FIG1_FREQ, z * INOISE_FIG1_FREQ);
    vec4 g = inoise_push.basis == 0u ? inoise_classic3_grad(q) : inoise_noise3_grad(q);
    float amp = inoise_push.basis == 0u ? INOISE_FIG1_AMP_CLASSIC : INOISE_FIG1_AMP;
    INOISE_PRECISE vec3 gg = vec3(g.y * INOISE_FIG1_FREQ, g.z * INOISE_FIG1_FREQ, g.w * INOISE_FIG1_FREQ);
    float gn = inoise_fig1_dot(gg, n);
    INOISE_PRECISE vec3 tilted = vec3(n.x - amp * (gg.x - gn * n.x), n.y - amp * (gg.y - gn * n.y),
                                      n.z - amp * (gg.z - gn * n.z));
    vec3 nb = inoise_fig1_normalize(tilted);
    vec3 l = inoise_fig1_normalize(INOISE_FIG1_LIGHT);
    INOISE_PRECISE vec3 lv = vec3(l.x, l.y, l.z + 1.0);
    vec3 h = inoise_fig1_normalize(lv);
    float diffuse = max(inoise_fig1_dot(nb, l), 0.0);
    float spec = pow(max(inoise_fig1_dot(nb, h), 0.0), INOISE_FIG1_SHININESS);
    INOISE_PRECISE float shade = 0.05 + 0.55 * diffuse + 0.9 * spec;
    inoise_out[i] = min(shade, 1.0);
}
