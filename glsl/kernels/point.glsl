// Shared by the point kernels (docs/SPEC.md §12): workgroup size and the linear index of
// a 2D dispatch, i = y * (groups.x * local_size_x) + x.
#ifndef INOISE_POINT_GLSL
#define INOISE_POINT_GLSL

// INOISE_POINT_LOCAL_SIZE: invocations a workgroup (64 unless the module is built with another;
// the manifest records each module's local size).
#ifndef INOISE_POINT_LOCAL_SIZE
#define INOISE_POINT_LOCAL_SIZE 64
#endif
layout(local_size_x = INOISE_POINT_LOCAL_SIZE, local_size_y = 1, local_size_z = 1) in;

uint inoise_point_index()
{
    return gl_GlobalInvocationID.y * (gl_NumWorkGroups.x * gl_WorkGroupSize.x) + gl_GlobalInvocationID.x;
}

#endif
