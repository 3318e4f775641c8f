//! Programs and the two ways they run: one compute dispatch over storage buffers and a
//! uniform block, and one fragment pass over a float texture into a float framebuffer. Each
//! run creates its objects, reads the result back and deletes them: a check runs few enough
//! passes that reuse would buy nothing worth its state.

use crate::{Context, Error, Result};
use glow::HasContext;
use std::time::{Duration, Instant};

/// A linked program of a [`Context`].
pub struct Program<'a> {
    ctx: &'a Context,
    program: glow::Program,
}

impl Drop for Program<'_> {
    fn drop(&mut self) {
        if let Ok(gl) = self.ctx.current() {
            // SAFETY: the program belongs to this context, which is current.
            unsafe { gl.delete_program(self.program) };
        }
    }
}

/// How long a run took.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// The run's wall time, from its first command to `glFinish`. No GPU time: Mesa
    /// llvmpipe 22.3's `GL_TIME_ELAPSED` queries measured 0 ns around a compute dispatch and
    /// about 1537 s (a clock reading, not a duration) around a draw, so a timer query would
    /// give wrong numbers here.
    pub time: Duration,
    /// Whether `time` is GPU time (never, as said above; kept so that a caller's report says
    /// which it shows).
    pub gpu_time: bool,
}

/// One compute dispatch.
#[derive(Clone, Copy, Debug)]
pub struct Dispatch<'a> {
    /// Storage buffers the shader reads: `(binding, bytes)`.
    pub inputs: &'a [(u32, &'a [u8])],
    /// The storage buffer read back: `(binding, bytes)`. It is filled with `0xff` bytes
    /// before the dispatch, so a value the shader did not write reads as a NaN, never as a
    /// plausible zero.
    pub output: (u32, usize),
    /// A uniform block: `(binding, bytes in the block's std140 layout)`.
    pub uniform: Option<(u32, &'a [u8])>,
    /// Workgroups in x, y and z.
    pub groups: [u32; 3],
}

/// A float colour attachment of a fragment pass.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    /// One float a pixel (`GL_R32F`).
    R32F,
    /// Two (`GL_RG32F`).
    RG32F,
    /// Four (`GL_RGBA32F`).
    RGBA32F,
}

impl Target {
    /// Floats a pixel.
    pub fn channels(self) -> usize {
        match self {
            Target::R32F => 1,
            Target::RG32F => 2,
            Target::RGBA32F => 4,
        }
    }

    fn internal_format(self) -> u32 {
        match self {
            Target::R32F => glow::R32F,
            Target::RG32F => glow::RG32F,
            Target::RGBA32F => glow::RGBA32F,
        }
    }
}

/// One fragment pass: a full-screen triangle over a `width` × `height` framebuffer whose one
/// colour attachment is `target`, with `input` as an `RGBA32F` texture of the same size on
/// texture unit 0 (a `sampler2D` uniform's default unit; read it with `texelFetch`). Blending,
/// dithering and sRGB conversion are off, and float colours are not clamped, so each pixel
/// holds what the shader wrote, rounded to nothing.
#[derive(Clone, Copy, Debug)]
pub struct FragmentPass<'a> {
    /// Pixels a row.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// `width * height` texels of four floats, row by row from y = 0.
    pub input: &'a [f32],
    /// The colour attachment.
    pub target: Target,
}

/// A vertex shader for [`Context::fragment_pass`]: one triangle that covers the viewport,
/// from `gl_VertexID` alone (no attributes), in the language version of `version_line`
/// (`#version 330`, `#version 300 es`; a program's stages must agree on GLSL ES).
pub fn fullscreen_vertex_shader(version_line: &str) -> String {
    format!(
        "{version_line}\nvoid main()\n{{\n    vec2 p = vec2(float((gl_VertexID & 1) << 2), float((gl_VertexID & 2) << 1)) - 1.0;\n    gl_Position = vec4(p, 0.0, 1.0);\n}}\n"
    )
}

impl Context {
    /// Compiles `source` as a compute shader and links it: [`Error::Compile`] or
    /// [`Error::Link`] with the driver's info log where it fails.
    pub fn compute_program(&self, source: &str) -> Result<Program<'_>> {
        self.link(&[(glow::COMPUTE_SHADER, "compute", source)])
    }

    /// Compiles and links a vertex and a fragment shader.
    pub fn render_program(&self, vertex: &str, fragment: &str) -> Result<Program<'_>> {
        self.link(&[(glow::VERTEX_SHADER, "vertex", vertex), (glow::FRAGMENT_SHADER, "fragment", fragment)])
    }

    fn link(&self, stages: &[(u32, &'static str, &str)]) -> Result<Program<'_>> {
        let gl = self.current()?;
        // SAFETY: the context is current; every object created here is deleted on every path.
        unsafe {
            let program = gl.create_program().map_err(|detail| Error::Gl { what: "glCreateProgram", detail })?;
            let program = Program { ctx: self, program };
            let mut shaders = Vec::new();
            let mut result = Ok(());
            for &(ty, stage, source) in stages {
                let shader = match gl.create_shader(ty) {
                    Ok(s) => s,
                    Err(detail) => {
                        result = Err(Error::Gl { what: "glCreateShader", detail });
                        break;
                    }
                };
                shaders.push(shader);
                gl.shader_source(shader, source);
                gl.compile_shader(shader);
                if !gl.get_shader_compile_status(shader) {
                    result = Err(Error::Compile { stage, log: gl.get_shader_info_log(shader) });
                    break;
                }
                gl.attach_shader(program.program, shader);
            }
            if result.is_ok() {
                gl.link_program(program.program);
                if !gl.get_program_link_status(program.program) {
                    result = Err(Error::Link { log: gl.get_program_info_log(program.program) });
                }
            }
            for s in shaders {
                gl.delete_shader(s);
            }
            result.and_then(|()| self.check("linking a program")).map(|()| program)
        }
    }

    /// Runs `work` and waits for the GPU (`glFinish`): the wall time it took.
    fn timed(&self, work: impl FnOnce(&glow::Context)) -> Result<Stats> {
        let gl = &self.gl;
        let start = Instant::now();
        work(gl);
        // SAFETY: the context is current (every caller made it so).
        unsafe { gl.finish() };
        let stats = Stats { time: start.elapsed(), gpu_time: false };
        self.check("the run").map(|()| stats)
    }

    /// Runs `program` once as `d` says and returns the output buffer's bytes.
    pub fn dispatch(&self, program: &Program<'_>, d: &Dispatch<'_>) -> Result<(Vec<u8>, Stats)> {
        let gl = self.current()?;
        // SAFETY: the context is current; the buffers are created, bound, read and deleted
        // here; the mapped range is copied before it is unmapped.
        unsafe {
            let max_groups = (0..3).map(|i| gl.get_parameter_indexed_i32(glow::MAX_COMPUTE_WORK_GROUP_COUNT, i));
            for (axis, (want, max)) in d.groups.iter().zip(max_groups).enumerate() {
                if i64::from(*want) > i64::from(max) {
                    return Err(Error::NotSupported(format!(
                        "{want} workgroups along axis {axis}, GL_MAX_COMPUTE_WORK_GROUP_COUNT is {max}"
                    )));
                }
            }
            let mut buffers = Vec::new();
            let result = (|| {
                let mut make = |target: u32, binding: u32, bytes: &[u8]| -> Result<glow::Buffer> {
                    let b = gl.create_buffer().map_err(|detail| Error::Gl { what: "glCreateBuffer", detail })?;
                    buffers.push(b);
                    gl.bind_buffer(target, Some(b));
                    gl.buffer_data_u8_slice(target, bytes, glow::DYNAMIC_READ);
                    gl.bind_buffer_base(target, binding, Some(b));
                    Ok(b)
                };
                for &(binding, bytes) in d.inputs {
                    make(glow::SHADER_STORAGE_BUFFER, binding, bytes)?;
                }
                let out_len = i32::try_from(d.output.1)
                    .map_err(|_| Error::NotSupported(format!("an output of {} bytes", d.output.1)))?;
                let out = make(glow::SHADER_STORAGE_BUFFER, d.output.0, &vec![0xff; d.output.1])?;
                if let Some((binding, bytes)) = d.uniform {
                    make(glow::UNIFORM_BUFFER, binding, bytes)?;
                }
                self.check("creating the buffers")?;
                gl.use_program(Some(program.program));
                let stats = self.timed(|gl| {
                    gl.dispatch_compute(d.groups[0], d.groups[1], d.groups[2]);
                    gl.memory_barrier(glow::BUFFER_UPDATE_BARRIER_BIT | glow::SHADER_STORAGE_BARRIER_BIT);
                })?;
                gl.bind_buffer(glow::SHADER_STORAGE_BUFFER, Some(out));
                let ptr = gl.map_buffer_range(glow::SHADER_STORAGE_BUFFER, 0, out_len, glow::MAP_READ_BIT);
                if ptr.is_null() {
                    self.check("glMapBufferRange")?;
                    return Err(Error::Gl { what: "glMapBufferRange", detail: "no mapping".into() });
                }
                let bytes = std::slice::from_raw_parts(ptr, d.output.1).to_vec();
                gl.unmap_buffer(glow::SHADER_STORAGE_BUFFER);
                self.check("reading the output back")?;
                Ok((bytes, stats))
            })();
            gl.use_program(None);
            for b in buffers {
                gl.delete_buffer(b);
            }
            result
        }
    }

    /// Runs `program` (made with [`Context::render_program`]) once as `p` says and returns
    /// `target.channels()` floats a pixel, row by row from y = 0 (pixel (x, y) has
    /// `gl_FragCoord.xy = (x + 0.5, y + 0.5)`). On GL ES a float target needs
    /// `GL_EXT_color_buffer_float`: without it the pass is [`Error::NotSupported`].
    pub fn fragment_pass(&self, program: &Program<'_>, p: &FragmentPass<'_>) -> Result<(Vec<f32>, Stats)> {
        let gl = self.current()?;
        let es = gl.version().is_embedded;
        if es && !self.has_extension("GL_EXT_color_buffer_float") {
            return Err(Error::NotSupported("a float render target needs GL_EXT_color_buffer_float".into()));
        }
        let (w, h) = (p.width as usize, p.height as usize);
        if p.input.len() != w * h * 4 {
            return Err(Error::Invalid(format!(
                "{}x{} pixels take {} input floats, not {}",
                w,
                h,
                w * h * 4,
                p.input.len()
            )));
        }
        // SAFETY: the context is current; the objects are created, bound and deleted here;
        // read_pixels writes into a slice of exactly width * height * 4 floats.
        unsafe {
            let max =
                gl.get_parameter_i32(glow::MAX_TEXTURE_SIZE).min(gl.get_parameter_i32(glow::MAX_RENDERBUFFER_SIZE));
            if p.width == 0 || p.height == 0 || i64::from(p.width.max(p.height)) > i64::from(max) {
                return Err(Error::NotSupported(format!("a {w}x{h} target (the limit is {max} a side)")));
            }
            let (wi, hi) = (p.width as i32, p.height as i32);
            let mut textures = Vec::new();
            let mut fbo = None;
            let mut vao = None;
            let result = (|| {
                let mut texture = |format: u32, data: Option<&[u8]>| -> Result<glow::Texture> {
                    let t = gl.create_texture().map_err(|detail| Error::Gl { what: "glCreateTexture", detail })?;
                    textures.push(t);
                    gl.bind_texture(glow::TEXTURE_2D, Some(t));
                    gl.tex_storage_2d(glow::TEXTURE_2D, 1, format, wi, hi);
                    gl.tex_parameter_i32(glow::TEXTURE_2D, glow::TEXTURE_MIN_FILTER, glow::NEAREST as i32);
                    gl.tex_parameter_i32(glow::TEXTURE_2D, glow::TEXTURE_MAG_FILTER, glow::NEAREST as i32);
                    if let Some(bytes) = data {
                        gl.pixel_store_i32(glow::UNPACK_ALIGNMENT, 4);
                        gl.tex_sub_image_2d(
                            glow::TEXTURE_2D,
                            0,
                            0,
                            0,
                            wi,
                            hi,
                            glow::RGBA,
                            glow::FLOAT,
                            glow::PixelUnpackData::Slice(Some(bytes)),
                        );
                    }
                    Ok(t)
                };
                let input_bytes: Vec<u8> = p.input.iter().flat_map(|v| v.to_le_bytes()).collect();
                let target = texture(p.target.internal_format(), None)?;
                let input = texture(glow::RGBA32F, Some(&input_bytes))?;
                self.check("creating the textures")?;
                let f = gl.create_framebuffer().map_err(|detail| Error::Gl { what: "glCreateFramebuffer", detail })?;
                fbo = Some(f);
                gl.bind_framebuffer(glow::FRAMEBUFFER, Some(f));
                gl.framebuffer_texture_2d(
                    glow::FRAMEBUFFER,
                    glow::COLOR_ATTACHMENT0,
                    glow::TEXTURE_2D,
                    Some(target),
                    0,
                );
                gl.draw_buffers(&[glow::COLOR_ATTACHMENT0]);
                let status = gl.check_framebuffer_status(glow::FRAMEBUFFER);
                if status != glow::FRAMEBUFFER_COMPLETE {
                    return Err(Error::NotSupported(format!(
                        "a {:?} framebuffer is not complete here (status 0x{status:04x})",
                        p.target
                    )));
                }
                let v = gl.create_vertex_array().map_err(|detail| Error::Gl { what: "glCreateVertexArray", detail })?;
                vao = Some(v);
                gl.bind_vertex_array(Some(v));
                gl.active_texture(glow::TEXTURE0);
                gl.bind_texture(glow::TEXTURE_2D, Some(input));
                gl.disable(glow::BLEND);
                gl.disable(glow::DITHER);
                gl.disable(glow::DEPTH_TEST);
                gl.disable(glow::STENCIL_TEST);
                gl.disable(glow::SCISSOR_TEST);
                gl.disable(glow::CULL_FACE);
                gl.disable(glow::SAMPLE_ALPHA_TO_COVERAGE);
                gl.color_mask(true, true, true, true);
                // Float colours are read back unclamped: GL_CLAMP_READ_COLOR's core default,
                // GL_FIXED_ONLY, clamps fixed-point buffers only (glow has no glClampColor),
                // and GL ES never clamps a float buffer.
                if !es {
                    gl.disable(glow::FRAMEBUFFER_SRGB);
                    gl.disable(glow::MULTISAMPLE);
                }
                gl.viewport(0, 0, wi, hi);
                gl.use_program(Some(program.program));
                self.check("setting up the pass")?;
                let stats = self.timed(|gl| gl.draw_arrays(glow::TRIANGLES, 0, 3))?;
                let mut rgba = vec![0u8; w * h * 16];
                gl.pixel_store_i32(glow::PACK_ALIGNMENT, 4);
                gl.read_buffer(glow::COLOR_ATTACHMENT0);
                gl.read_pixels(0, 0, wi, hi, glow::RGBA, glow::FLOAT, glow::PixelPackData::Slice(Some(&mut rgba)));
                self.check("glReadPixels")?;
                let n = p.target.channels();
                let floats = rgba
                    .chunks_exact(16)
                    .flat_map(|px| {
                        (0..n)
                            .map(move |c| f32::from_le_bytes([px[4 * c], px[4 * c + 1], px[4 * c + 2], px[4 * c + 3]]))
                    })
                    .collect();
                Ok((floats, stats))
            })();
            gl.use_program(None);
            gl.bind_vertex_array(None);
            gl.bind_framebuffer(glow::FRAMEBUFFER, None);
            if let Some(v) = vao {
                gl.delete_vertex_array(v);
            }
            if let Some(f) = fbo {
                gl.delete_framebuffer(f);
            }
            for t in textures {
                gl.delete_texture(t);
            }
            result
        }
    }
}
