//! An OpenGL / OpenGL ES harness over EGL: contexts, compute dispatches and fragment passes
//! into float targets. It knows no noise.
//!
//! EGL is loaded at run time (`libEGL.so.1`, through `khronos-egl`'s `dynamic` feature), so a
//! program built on this crate starts where there is no EGL and gets [`Error::NoEgl`] when it
//! asks for a context. The display is Mesa's surfaceless platform
//! (`EGL_MESA_platform_surfaceless`) where the client extensions offer it, else the default
//! display; a context is made current without a surface where `EGL_KHR_surfaceless_context`
//! allows, else on a 1×1 pbuffer. Either way every pass renders into a framebuffer object of
//! its own, never into a window-system buffer. GL calls go through `glow`.
//!
//! ```no_run
//! let egl = inoise_gl::Egl::open()?;
//! let ctx = egl.context(inoise_gl::Version::GL_4_3)?;
//! println!("{}", ctx.info());
//! let program = ctx.compute_program("#version 430\nlayout(local_size_x = 1) in;\nvoid main() {}")?;
//! # Ok::<(), inoise_gl::Error>(())
//! ```

mod context;
mod run;

pub use context::{Context, Egl, Info};
pub use run::{Dispatch, FragmentPass, Program, Stats, Target, fullscreen_vertex_shader};

use std::fmt;

/// Which client API a context speaks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Api {
    /// Desktop OpenGL, core profile (3.2 and later; below 3.2 there is no profile).
    Gl,
    /// OpenGL ES.
    Gles,
}

/// A context version to ask EGL for. The driver may give a later, compatible version (Mesa
/// gives its highest): [`Info::version`] says what it gave.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Version {
    /// The client API.
    pub api: Api,
    /// Major version.
    pub major: u32,
    /// Minor version.
    pub minor: u32,
}

impl Version {
    /// Desktop GL 3.3 core (GLSL 3.30: fragment shaders, no compute, no `precise`).
    pub const GL_3_3: Version = Version { api: Api::Gl, major: 3, minor: 3 };
    /// Desktop GL 4.0 core (GLSL 4.00: the first with `precise`).
    pub const GL_4_0: Version = Version { api: Api::Gl, major: 4, minor: 0 };
    /// Desktop GL 4.3 core (GLSL 4.30: compute shaders and storage buffers).
    pub const GL_4_3: Version = Version { api: Api::Gl, major: 4, minor: 3 };
    /// OpenGL ES 3.0 (GLSL ES 3.00: fragment shaders, no compute, no `precise`).
    pub const ES_3_0: Version = Version { api: Api::Gles, major: 3, minor: 0 };
    /// OpenGL ES 3.1 (GLSL ES 3.10: compute shaders, no `precise`).
    pub const ES_3_1: Version = Version { api: Api::Gles, major: 3, minor: 1 };
    /// OpenGL ES 3.2 (GLSL ES 3.20: compute shaders and `precise`).
    pub const ES_3_2: Version = Version { api: Api::Gles, major: 3, minor: 2 };

    /// The shading language's `#version` line for this version: `#version 430` (core is the
    /// default profile of a desktop `#version`), `#version 310 es`.
    pub fn glsl_version_line(self) -> String {
        let n = self.glsl_version();
        match self.api {
            Api::Gl => format!("#version {n}"),
            Api::Gles => format!("#version {n} es"),
        }
    }

    /// The shading language version number that goes with this context version (330 for
    /// GL 3.3, 310 for ES 3.1; desktop GL 3.2 and below have their own numbering, 150 for 3.2).
    pub fn glsl_version(self) -> u32 {
        match (self.api, self.major, self.minor) {
            (Api::Gl, 3, 2) => 150,
            (Api::Gl, 3, 1) => 140,
            (Api::Gl, 3, 0) => 130,
            (_, major, minor) => major * 100 + minor * 10,
        }
    }

    /// Whether a context of this version runs compute shaders (GL 4.3, ES 3.1 and later).
    pub fn has_compute(self) -> bool {
        match self.api {
            Api::Gl => (self.major, self.minor) >= (4, 3),
            Api::Gles => (self.major, self.minor) >= (3, 1),
        }
    }

    /// Whether its shading language has `precise` (GLSL 4.00, GLSL ES 3.20 and later).
    pub fn has_precise(self) -> bool {
        match self.api {
            Api::Gl => self.major >= 4,
            Api::Gles => (self.major, self.minor) >= (3, 2),
        }
    }
}

impl fmt::Display for Version {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.api {
            Api::Gl => write!(f, "GL {}.{} core", self.major, self.minor),
            Api::Gles => write!(f, "ES {}.{}", self.major, self.minor),
        }
    }
}

/// What can go wrong. Every error is a value; nothing here panics on a driver's answer.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// `libEGL.so.1` could not be loaded, or lacks what EGL 1.4 requires.
    #[error("no EGL library ({0})")]
    NoEgl(String),
    /// EGL has no display this harness can use (no driver behind libEGL).
    #[error("EGL has no usable display: {0}")]
    NoDisplay(String),
    /// The driver cannot give what was asked for: a context version, an extension, a limit.
    #[error("not supported: {0}")]
    NotSupported(String),
    /// An EGL call failed.
    #[error("EGL: {what} failed: {error}")]
    Egl {
        /// The call.
        what: &'static str,
        /// EGL's error.
        error: String,
    },
    /// A shader did not compile: the driver's info log.
    #[error("the {stage} shader did not compile:\n{log}")]
    Compile {
        /// `compute`, `vertex` or `fragment`.
        stage: &'static str,
        /// The driver's info log.
        log: String,
    },
    /// A program did not link: the driver's info log.
    #[error("the program did not link:\n{log}")]
    Link {
        /// The driver's info log.
        log: String,
    },
    /// A GL call failed (`glGetError`, an incomplete framebuffer, an object not created).
    #[error("GL: {what}: {detail}")]
    Gl {
        /// What was being done.
        what: &'static str,
        /// The error code or message.
        detail: String,
    },
    /// The caller's request is malformed (sizes that do not agree, a missing `#version`).
    #[error("{0}")]
    Invalid(String),
}

/// Results of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;
