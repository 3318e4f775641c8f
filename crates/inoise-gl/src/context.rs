//! EGL: the library, the display and the contexts. One [`Egl`] holds the display; each
//! [`Context`] keeps it alive and is made current before each of its operations, so several
//! contexts can be open at once on one thread.

use crate::{Api, Error, Result, Version};
use glow::HasContext;
use khronos_egl as egl;
use std::collections::HashSet;
use std::fmt;
use std::rc::Rc;

/// `EGL_PLATFORM_SURFACELESS_MESA` (EGL_MESA_platform_surfaceless).
const PLATFORM_SURFACELESS_MESA: egl::Enum = 0x31DD;
/// `EGL_CONTEXT_OPENGL_ROBUST_ACCESS_EXT` (EGL_EXT_create_context_robustness), which GL and
/// ES contexts both take.
const CONTEXT_ROBUST_ACCESS_EXT: egl::Int = 0x30BF;
/// `GL_CONTEXT_ROBUST_ACCESS` (GL 4.5, GL_KHR_robustness, ES 3.2).
const GL_CONTEXT_ROBUST_ACCESS: u32 = 0x90F3;

type Instance = egl::DynamicInstance<egl::EGL1_4>;

/// The loaded library and the initialised display; terminated when the last user goes.
struct Shared {
    egl: Instance,
    display: egl::Display,
}

impl Drop for Shared {
    fn drop(&mut self) {
        let _ = self.egl.terminate(self.display);
    }
}

/// EGL, loaded and initialised on one display.
pub struct Egl {
    shared: Rc<Shared>,
    platform: &'static str,
    surfaceless_context: bool,
    robustness: bool,
    version: (i32, i32),
    vendor: String,
}

fn egl_error(what: &'static str) -> impl Fn(egl::Error) -> Error {
    move |e| Error::Egl { what, error: e.to_string() }
}

fn extensions(s: &std::ffi::CStr) -> HashSet<String> {
    s.to_string_lossy().split_whitespace().map(str::to_owned).collect()
}

impl Egl {
    /// Loads `libEGL.so.1` and initialises Mesa's surfaceless display where the client
    /// extensions offer `EGL_MESA_platform_surfaceless`, else the default display.
    pub fn open() -> Result<Egl> {
        // SAFETY: loading libEGL runs its initialisers; it is the system's EGL, loaded the way
        // every EGL program loads it.
        let egl = unsafe { Instance::load_required() }.map_err(|e| Error::NoEgl(e.to_string()))?;
        let client = egl.query_string(None, egl::EXTENSIONS).map(extensions).unwrap_or_default();
        let surfaceless_platform = client.contains("EGL_MESA_platform_surfaceless");
        let mut platform = "default display";
        let mut display = None;
        if surfaceless_platform && let Some(egl15) = egl.upcast::<egl::EGL1_5>() {
            // SAFETY: the surfaceless platform takes no native display (EGL_DEFAULT_DISPLAY).
            display = unsafe {
                egl15.get_platform_display(PLATFORM_SURFACELESS_MESA, egl::DEFAULT_DISPLAY, &[egl::ATTRIB_NONE])
            }
            .ok();
            platform = "surfaceless platform";
        }
        let display = match display {
            Some(d) => d,
            None => {
                platform = "default display";
                // SAFETY: EGL_DEFAULT_DISPLAY is the one native display every EGL accepts.
                unsafe { egl.get_display(egl::DEFAULT_DISPLAY) }
                    .ok_or_else(|| Error::NoDisplay("eglGetDisplay(EGL_DEFAULT_DISPLAY) gave no display".into()))?
            }
        };
        let version = egl.initialize(display).map_err(|e| Error::NoDisplay(format!("eglInitialize: {e}")))?;
        let shared = Rc::new(Shared { egl, display });
        let display_ext = shared.egl.query_string(Some(display), egl::EXTENSIONS).map(extensions).unwrap_or_default();
        let vendor = shared
            .egl
            .query_string(Some(display), egl::VENDOR)
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        Ok(Egl {
            surfaceless_context: display_ext.contains("EGL_KHR_surfaceless_context"),
            robustness: display_ext.contains("EGL_EXT_create_context_robustness"),
            shared,
            platform,
            version,
            vendor,
        })
    }

    /// The display and how contexts are made current: `EGL 1.5 (Mesa Project), surfaceless
    /// platform, no surface`.
    pub fn describe(&self) -> String {
        let current = if self.surfaceless_context { "no surface" } else { "1x1 pbuffer" };
        format!("EGL {}.{} ({}), {}, {current}", self.version.0, self.version.1, self.vendor, self.platform)
    }

    /// Opens a context of `version` (core profile for desktop GL 3.2 and later) with robust
    /// buffer access where EGL offers it. A version the driver cannot give is
    /// [`Error::NotSupported`].
    pub fn context(&self, version: Version) -> Result<Context> {
        let egl = &self.shared.egl;
        let display = self.shared.display;
        let (api, renderable) = match version.api {
            Api::Gl => (egl::OPENGL_API, egl::OPENGL_BIT),
            Api::Gles => (egl::OPENGL_ES_API, egl::OPENGL_ES3_BIT),
        };
        if version.api == Api::Gles && version.major < 3 {
            return Err(Error::Invalid(format!("{version}: only ES 3.0 and later are supported")));
        }
        egl.bind_api(api).map_err(|e| Error::NotSupported(format!("eglBindAPI for {version}: {e}")))?;
        let surface_type = if self.surfaceless_context { egl::DONT_CARE } else { egl::PBUFFER_BIT };
        let config = egl
            .choose_first_config(
                display,
                &[egl::RENDERABLE_TYPE, renderable, egl::SURFACE_TYPE, surface_type, egl::NONE],
            )
            .map_err(egl_error("eglChooseConfig"))?
            .ok_or_else(|| Error::NotSupported(format!("no EGL config renders {version}")))?;
        let mut attribs =
            vec![egl::CONTEXT_MAJOR_VERSION, version.major as i32, egl::CONTEXT_MINOR_VERSION, version.minor as i32];
        if version.api == Api::Gl && (version.major, version.minor) >= (3, 2) {
            attribs.extend([egl::CONTEXT_OPENGL_PROFILE_MASK, egl::CONTEXT_OPENGL_CORE_PROFILE_BIT]);
        }
        let plain = [attribs.as_slice(), &[egl::NONE]].concat();
        let robust = [attribs.as_slice(), &[CONTEXT_ROBUST_ACCESS_EXT, 1, egl::NONE]].concat();
        // Robust access where EGL offers it; a driver that refuses it for this version still
        // gives the plain context.
        let context = self
            .robustness
            .then(|| egl.create_context(display, config, None, &robust).ok())
            .flatten()
            .map_or_else(|| egl.create_context(display, config, None, &plain), Ok)
            .map_err(|e| {
                Error::NotSupported(format!("the driver offers no {version} context (eglCreateContext: {e:?})"))
            })?;
        let surface = if self.surfaceless_context {
            None
        } else {
            match egl.create_pbuffer_surface(display, config, &[egl::WIDTH, 1, egl::HEIGHT, 1, egl::NONE]) {
                Ok(s) => Some(s),
                Err(e) => {
                    let _ = egl.destroy_context(display, context);
                    return Err(egl_error("eglCreatePbufferSurface")(e));
                }
            }
        };
        let destroy = |shared: &Shared| {
            let _ = shared.egl.make_current(shared.display, None, None, None);
            if let Some(s) = surface {
                let _ = shared.egl.destroy_surface(shared.display, s);
            }
            let _ = shared.egl.destroy_context(shared.display, context);
        };
        if let Err(e) = egl.make_current(display, surface, surface, Some(context)) {
            destroy(&self.shared);
            return Err(egl_error("eglMakeCurrent")(e));
        }
        // SAFETY: the context is current on this thread; the loader returns EGL's pointers
        // (null for a name it does not know, which glow then does not call).
        let gl = unsafe {
            glow::Context::from_loader_function(|name| {
                egl.get_proc_address(name).map_or(std::ptr::null(), |f| f as *const std::ffi::c_void)
            })
        };
        let got = gl.version();
        let too_old =
            got.is_embedded != (version.api == Api::Gles) || (got.major, got.minor) < (version.major, version.minor);
        // SAFETY: the context is current; these are queries of fixed strings and integers.
        let info = unsafe {
            let robust_access = gl.get_parameter_i32(GL_CONTEXT_ROBUST_ACCESS) != 0;
            while gl.get_error() != glow::NO_ERROR {}
            Info {
                requested: version,
                vendor: gl.get_parameter_string(glow::VENDOR),
                renderer: gl.get_parameter_string(glow::RENDERER),
                version: gl.get_parameter_string(glow::VERSION),
                glsl_version: gl.get_parameter_string(glow::SHADING_LANGUAGE_VERSION),
                robust_access,
                extensions: gl.supported_extensions().clone(),
            }
        };
        if too_old {
            destroy(&self.shared);
            return Err(Error::NotSupported(format!("asked for {version}, the driver gave {}", info.version)));
        }
        Ok(Context { shared: self.shared.clone(), context, surface, gl, info })
    }
}

/// What a context is: the driver's strings and what the harness relies on.
#[derive(Clone, Debug)]
pub struct Info {
    /// The version asked for.
    pub requested: Version,
    /// `GL_VENDOR`.
    pub vendor: String,
    /// `GL_RENDERER`.
    pub renderer: String,
    /// `GL_VERSION` (what the driver gave: may be later than asked).
    pub version: String,
    /// `GL_SHADING_LANGUAGE_VERSION`: the latest `#version` the driver compiles.
    pub glsl_version: String,
    /// Whether `GL_CONTEXT_ROBUST_ACCESS` is true: robust buffer access is on.
    pub robust_access: bool,
    /// The extensions the context reports.
    pub extensions: HashSet<String>,
}

impl fmt::Display for Info {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} ({}), {}, GLSL {}", self.renderer, self.vendor, self.version, self.glsl_version)
    }
}

/// An open GL or GL ES context.
pub struct Context {
    shared: Rc<Shared>,
    context: egl::Context,
    surface: Option<egl::Surface>,
    pub(crate) gl: glow::Context,
    info: Info,
}

impl Context {
    /// What the driver says it is.
    pub fn info(&self) -> &Info {
        &self.info
    }

    /// Whether the context reports extension `name` (`GL_EXT_color_buffer_float`).
    pub fn has_extension(&self, name: &str) -> bool {
        self.info.extensions.contains(name)
    }

    /// Makes this context current on the calling thread (every operation does it first).
    pub(crate) fn current(&self) -> Result<&glow::Context> {
        let s = &self.shared;
        s.egl
            .make_current(s.display, self.surface, self.surface, Some(self.context))
            .map_err(egl_error("eglMakeCurrent"))?;
        Ok(&self.gl)
    }

    /// Drains `glGetError`: the first error, as an [`Error::Gl`] about `what`.
    pub(crate) fn check(&self, what: &'static str) -> Result<()> {
        // SAFETY: glGetError has no preconditions on a current context.
        let first = unsafe { self.gl.get_error() };
        if first == glow::NO_ERROR {
            return Ok(());
        }
        // SAFETY: as above; the queue of errors is finite.
        while unsafe { self.gl.get_error() } != glow::NO_ERROR {}
        Err(Error::Gl { what, detail: format!("error 0x{first:04x}") })
    }
}

impl Drop for Context {
    fn drop(&mut self) {
        let s = &self.shared;
        let _ = s.egl.make_current(s.display, None, None, None);
        if let Some(surface) = self.surface {
            let _ = s.egl.destroy_surface(s.display, surface);
        }
        let _ = s.egl.destroy_context(s.display, self.context);
    }
}
