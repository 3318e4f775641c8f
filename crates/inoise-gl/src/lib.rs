//! An OpenGL / OpenGL ES harness over EGL: contexts, compute dispatches and fragment passes
//! into float targets. It knows no noise.
