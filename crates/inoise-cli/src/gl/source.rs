//! The GL sources `inoise check --api gl` compiles: the include pasted after `#version`, as
//! a user ships it to a GL driver (which has no `#include`), under the module's defines, and
//! a thin entry point per kind. The entry points are the SPIR-V kernels' (glsl/kernels/*.comp)
//! in GL's terms: the push-constant block becomes a std140 uniform block at binding 0, a
//! binding has no `set`, and the workgroup size is a literal (GL has no specialization
//! constants; a module's `INOISE_POINT_LOCAL_SIZE_ID` is left out, its
//! `INOISE_POINT_LOCAL_SIZE` kept).

use inoise_shaders::{CellFn, INOISE_GLSL, INOISE_SHARED_GLSL, Kind, PointFn};

/// The call and the output element of a point or cell kind: `(output type, expression)`,
/// with `inoise_in[i]` the input element. `None` for the other kinds.
fn call(kind: Kind) -> Option<(&'static str, &'static str)> {
    Some(match kind {
        Kind::Point(PointFn::Noise | PointFn::NoiseExpanded) => ("float", "inoise_noise3(inoise_in[i].xyz)"),
        Kind::Point(PointFn::NoiseGrad) => ("vec4", "inoise_noise3_grad(inoise_in[i].xyz)"),
        Kind::Point(PointFn::NoisePeriodic) => {
            ("float", "inoise_noise3_periodic(inoise_in[i].xyz, inoise_push.period.xyz)")
        }
        Kind::Point(PointFn::Classic) => ("float", "inoise_classic3(inoise_in[i].xyz)"),
        Kind::Point(PointFn::ClassicGrad) => ("vec4", "inoise_classic3_grad(inoise_in[i].xyz)"),
        Kind::Point(PointFn::Noise2) => ("float", "inoise_noise2(inoise_in[i].xy)"),
        Kind::Point(PointFn::Noise2Grad) => ("inoise_Grad2", "inoise_Grad2_of(inoise_noise2_grad(inoise_in[i].xy))"),
        Kind::Cell(CellFn::Noise) => ("float", "inoise_noise3_cell(inoise_in[i].cell.xyz, inoise_in[i].frac.xyz)"),
        Kind::Cell(CellFn::NoiseGrad) => {
            ("vec4", "inoise_noise3_cell_grad(inoise_in[i].cell.xyz, inoise_in[i].frac.xyz)")
        }
        _ => return None,
    })
}

/// `#define` lines for a module's `-D` defines (`NAME` or `NAME=VALUE`), leaving out the
/// specialization-constant id GL has no use for.
fn defines(defines: &[&str]) -> String {
    defines
        .iter()
        .filter(|d| !d.starts_with("INOISE_POINT_LOCAL_SIZE_ID"))
        .map(|d| match d.split_once('=') {
            Some((name, value)) => format!("#define {name} {value}\n"),
            None => format!("#define {d}\n"),
        })
        .collect()
}

/// The compute shader of a point or cell module for `version_line` (`#version 430`,
/// `#version 310 es`): `None` for another kind.
pub fn compute(version_line: &str, kind: Kind, module_defines: &[&str]) -> Option<String> {
    let (out, expr) = call(kind)?;
    let shared = module_defines.contains(&"INOISE_TABLES_SHARED");
    let input = if let Kind::Cell(_) = kind {
        "struct inoise_CellPoint { ivec4 cell; vec4 frac; };\n\
         layout(std430, binding = 0) readonly buffer inoise_Inputs { inoise_CellPoint inoise_in[]; };\n"
    } else {
        "layout(std430, binding = 0) readonly buffer inoise_Inputs { vec4 inoise_in[]; };\n"
    };
    let push = if kind == Kind::Point(PointFn::NoisePeriodic) {
        "layout(std140, binding = 0) uniform inoise_Push { uint count; uint pad0; uint pad1; uint pad2; ivec4 period; } inoise_push;\n"
    } else {
        "layout(std140, binding = 0) uniform inoise_Push { uint count; } inoise_push;\n"
    };
    let grad2 = if out == "inoise_Grad2" {
        // Three floats a point, 12 bytes (a vec3 array's stride would be 16).
        "struct inoise_Grad2 { float v; float dx; float dy; };\n\
         inoise_Grad2 inoise_Grad2_of(vec3 g) { return inoise_Grad2(g.x, g.y, g.z); }\n"
    } else {
        ""
    };
    Some(format!(
        "{version_line}\n{defines}\
         #ifndef INOISE_POINT_LOCAL_SIZE\n#define INOISE_POINT_LOCAL_SIZE 64\n#endif\n\
         layout(local_size_x = INOISE_POINT_LOCAL_SIZE, local_size_y = 1, local_size_z = 1) in;\n\
         #define INOISE_TABLES_SHARED_AFTER_LAYOUT\n\
         {INOISE_GLSL}\n{shared_glsl}\n\
         {input}{grad2}\
         layout(std430, binding = 1) buffer inoise_Outputs {{ {out} inoise_out[]; }};\n\
         {push}\n\
         void main()\n{{\n{init}    uint i = gl_GlobalInvocationID.x;\n    if (i >= inoise_push.count) {{\n        return;\n    }}\n    inoise_out[i] = {expr};\n}}\n",
        defines = defines(module_defines),
        shared_glsl = if shared { INOISE_SHARED_GLSL } else { "" },
        init = if shared { "    inoise_tables_shared_init();\n" } else { "" },
    ))
}

/// Workgroup size of [`compute`]'s shader for a module with these defines.
pub fn local_size(module_defines: &[&str]) -> u32 {
    module_defines
        .iter()
        .find_map(|d| d.strip_prefix("INOISE_POINT_LOCAL_SIZE="))
        .and_then(|v| v.parse().ok())
        .unwrap_or(64)
}

/// The fragment shader of the 2-D function (`noise2`, or `noise2_grad` when `grad`) for
/// `version_line`: each pixel reads its point's (x, y) from the points texture at
/// `gl_FragCoord.xy` and writes the value (and the gradient) to colour 0.
pub fn fragment(version_line: &str, es: bool, grad: bool) -> String {
    let precision = if es { "precision highp float;\nprecision highp int;\n" } else { "" };
    let body = if grad {
        "    inoise_frag = vec4(inoise_noise2_grad(p), 0.0);\n"
    } else {
        "    inoise_frag = vec4(inoise_noise2(p), 0.0, 0.0, 0.0);\n"
    };
    format!(
        "{version_line}\n{precision}#define INOISE_NO_CLASSIC\n{INOISE_GLSL}\n\
         uniform highp sampler2D inoise_points;\n\
         layout(location = 0) out vec4 inoise_frag;\n\n\
         void main()\n{{\n    vec2 p = texelFetch(inoise_points, ivec2(gl_FragCoord.xy), 0).xy;\n{body}}}\n"
    )
}
