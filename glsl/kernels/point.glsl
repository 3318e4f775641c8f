// Shared by the point kernels (docs/SPEC.md §12): workgroup size and the linear index of
// a 2D dispatch, i = y * (groups.x * local_size_x) + x.
#ifndef INOISE_POINT_GLSL
#define INOISE_POINT_GLSL

// INOISE_POINT_LOCAL_SIZE: invocations a workgroup (64 unless the module is built with another;
// the manifest records each module's local size). With INOISE_POINT_LOCAL_SIZE_ID=N,
// local_size_x is specialization constant N and INOISE_POINT_LOCAL_SIZE its default (at most 128,
// what every Vulkan device runs): the harness raises it per device (catalogue `workgroup`).
#ifndef INOISE_POINT_LOCAL_SIZE
#define INOISE_POINT_LOCAL_SIZE 64
#endif
#if defined(INOISE_POINT_LOCAL_SIZE_ID)
layout(local_size_x_id = INOISE_POINT_LOCAL_SIZE_ID, local_size_x = INOISE_POINT_LOCAL_SIZE, local_size_y = 1, local_size_z = 1) in;
#else
layout(local_size_x = INOISE_POINT_LOCAL_SIZE, local_size_y = 1, local_size_z = 1) in;
#endif

// The workgroup size is declared: inoise_shared.glsl may read gl_WorkGroupSize (include this
// file before inoise.glsl and inoise_shared.glsl).
#define INOISE_TABLES_SHARED_AFTER_LAYOUT

uint inoise_point_index()
{
    return gl_GlobalInvocationID.y * (gl_NumWorkGroups.x * gl_WorkGroupSize.x) + gl_GlobalInvocationID.x;
}

#endif
