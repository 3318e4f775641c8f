// Shared by the point kernels (docs/SPEC.md §12): workgroup size and the linear index of
// a 2D dispatch, i = y * (groups.x * 64) + x.
#ifndef INOISE_POINT_GLSL
#define INOISE_POINT_GLSL

layout(local_size_x = 64, local_size_y = 1, local_size_z = 1) in;

uint inoise_point_index()
{
    return gl_GlobalInvocationID.y * (gl_NumWorkGroups.x * gl_WorkGroupSize.x) + gl_GlobalInvocationID.x;
}

#endif
