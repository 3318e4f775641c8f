//! The harness on the machine's GL driver (Mesa llvmpipe here): a broken shader's info log,
//! a compute dispatch and a fragment pass whose values follow from their inputs by hand.
//! Without EGL or a GL driver these fail and say how to get one.

use inoise_gl::{Dispatch, Egl, Error, FragmentPass, Target, Version, fullscreen_vertex_shader};

fn egl() -> Egl {
    Egl::open().unwrap_or_else(|e| {
        panic!("{e}: these tests need EGL and a GL driver (`cargo xtask setup` installs libegl1, libegl-mesa0, libgl1-mesa-dri)")
    })
}

#[test]
fn a_broken_shader_is_an_error_with_the_drivers_log() {
    let egl = egl();
    let ctx = egl.context(Version::GL_4_3).unwrap();
    let source = "#version 430\nlayout(local_size_x = 1) in;\nvoid main() { float x = undeclared_name; }\n";
    match ctx.compute_program(source) {
        Err(Error::Compile { stage, log }) => {
            assert_eq!(stage, "compute");
            assert!(log.contains("undeclared_name"), "the log names the identifier: {log}");
        }
        Err(e) => panic!("expected a compile error, got {e}"),
        Ok(_) => panic!("a shader with an undeclared name compiled"),
    }
}

#[test]
fn a_dispatch_reads_buffers_and_a_uniform() {
    let egl = egl();
    for version in [Version::GL_4_3, Version::ES_3_1] {
        let ctx = egl.context(version).unwrap();
        let source = format!(
            "{}\nlayout(local_size_x = 4) in;\n\
             layout(std430, binding = 0) readonly buffer In {{ float a[]; }};\n\
             layout(std430, binding = 1) buffer Out {{ float b[]; }};\n\
             layout(std140, binding = 0) uniform U {{ uint count; float add; }} u;\n\
             void main() {{ uint i = gl_GlobalInvocationID.x; if (i < u.count) b[i] = a[i] * 2.0 + u.add; }}\n",
            version.glsl_version_line()
        );
        let program = ctx.compute_program(&source).unwrap();
        let input: Vec<u8> = [1.0f32, -2.5, 0.25, 8.0, 3.0, 7.0].iter().flat_map(|v| v.to_le_bytes()).collect();
        let mut uniform = 5u32.to_le_bytes().to_vec();
        uniform.extend(0.5f32.to_le_bytes());
        uniform.resize(16, 0);
        let d =
            Dispatch { inputs: &[(0, &input)], output: (1, 8 * 4), uniform: Some((0, &uniform)), groups: [2, 1, 1] };
        let (out, _) = ctx.dispatch(&program, &d).unwrap();
        let got: Vec<u32> = out.chunks_exact(4).map(|b| u32::from_le_bytes(b.try_into().unwrap())).collect();
        let want = [2.5f32, -4.5, 1.0, 16.5, 6.5].map(f32::to_bits);
        assert_eq!(&got[..5], &want, "{version}");
        // Invocations 5..8 wrote nothing: the output's 0xff fill shows through.
        assert_eq!(&got[5..], &[u32::MAX; 3], "{version}");
    }
}

#[test]
fn a_fragment_pass_writes_what_the_shader_computes() {
    let egl = egl();
    for (version, precision) in
        [(Version::GL_3_3, ""), (Version::ES_3_0, "precision highp float;\nprecision highp int;\n")]
    {
        let ctx = egl.context(version).unwrap();
        let line = version.glsl_version_line();
        let fragment = format!(
            "{line}\n{precision}uniform highp sampler2D points;\nlayout(location = 0) out vec4 o;\n\
             void main() {{ vec4 t = texelFetch(points, ivec2(gl_FragCoord.xy), 0); o = vec4(t.x * t.y + gl_FragCoord.x, 0.0, 0.0, 0.0); }}\n"
        );
        let program = ctx.render_program(&fullscreen_vertex_shader(&line), &fragment).unwrap();
        let (w, h) = (5u32, 3u32);
        // Texel (x, y) holds (x + 10 y, -1.5, 0, 0): the pixel gets -1.5 (x + 10 y) + x + 0.5.
        let input: Vec<f32> =
            (0..h).flat_map(|y| (0..w).flat_map(move |x| [(x + 10 * y) as f32, -1.5, 0.0, 0.0])).collect();
        let (got, _) = ctx
            .fragment_pass(&program, &FragmentPass { width: w, height: h, input: &input, target: Target::R32F })
            .unwrap();
        let want: Vec<f32> =
            (0..h).flat_map(|y| (0..w).map(move |x| -1.5 * (x + 10 * y) as f32 + x as f32 + 0.5)).collect();
        assert_eq!(got, want, "{version}");
        // Values far beyond [0, 1] come back as written: nothing clamps the target.
        let fragment = format!(
            "{line}\n{precision}layout(location = 0) out vec4 o;\nvoid main() {{ o = vec4(-1e30, 3.5, 0.0, 1.0); }}\n"
        );
        let program = ctx.render_program(&fullscreen_vertex_shader(&line), &fragment).unwrap();
        let input = vec![0.0; 4];
        let (got, _) = ctx
            .fragment_pass(&program, &FragmentPass { width: 1, height: 1, input: &input, target: Target::RG32F })
            .unwrap();
        assert_eq!(got, vec![-1e30, 3.5], "{version}");
    }
}

#[test]
fn a_version_the_driver_lacks_is_not_supported() {
    let egl = egl();
    match egl.context(Version { api: inoise_gl::Api::Gles, major: 3, minor: 9 }) {
        Err(Error::NotSupported(_)) => {}
        Err(e) => panic!("expected not supported, got {e}"),
        Ok(c) => panic!("ES 3.9 opened: {}", c.info()),
    }
}
