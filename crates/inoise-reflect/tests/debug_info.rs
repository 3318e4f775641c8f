//! Reflection and the audits of modules as users build them: stripped of their names
//! (`spirv-opt --strip-debug`, `glslc -O`) or full of debug information (`glslc -g`'s `OpLine`s,
//! glslang's `-gVS` NonSemantic debug info). The expected layouts are docs/SPEC.md §12's; the
//! expected operation counts are read from `spirv-dis`, not from the code under test.

use inoise_reflect::audit::contraction_audit;
use inoise_reflect::loops::loop_audit;
use inoise_reflect::reflect_spirv_valid;
use inoise_shaders::{Scalar, ValueType};
use std::path::{Path, PathBuf};
use std::process::Command;

/// Runs a tool the test needs; fails clearly when it is missing or refuses. Returns stdout.
fn run(cmd: &mut Command) -> Vec<u8> {
    let tool = cmd.get_program().to_string_lossy().into_owned();
    let out = cmd.output().unwrap_or_else(|e| panic!("{tool} (needed on PATH; `cargo xtask setup` installs it): {e}"));
    let log = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "{tool} failed:\n{log}");
    out.stdout
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn shipped(name: &str) -> &'static inoise_shaders::Module {
    inoise_shaders::module(name).unwrap_or_else(|| panic!("no shipped module {name}"))
}

fn write_shipped(dir: &Path, name: &str) -> PathBuf {
    let path = dir.join(format!("{name}.spv"));
    let bytes: Vec<u8> = shipped(name).spirv.iter().flat_map(|w| w.to_le_bytes()).collect();
    std::fs::write(&path, bytes).unwrap();
    path
}

fn words(path: &Path) -> Vec<u32> {
    let bytes = std::fs::read(path).expect("the built module");
    bytes.chunks_exact(4).map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]])).collect()
}

fn disassembly(path: &Path) -> String {
    String::from_utf8_lossy(&run(Command::new("spirv-dis").arg("--raw-id").arg(path))).into_owned()
}

fn validate(path: &Path) {
    run(Command::new("spirv-val").args(["--target-env", "vulkan1.0"]).arg(path));
}

/// The float operations the contraction audit is defined on, and those of them whose result
/// carries `NoContraction`, counted in `spirv-dis` text.
fn float_ops(dis: &str) -> (usize, usize) {
    const OPS: &[&str] = &[
        "OpFAdd",
        "OpFSub",
        "OpFMul",
        "OpDot",
        "OpVectorTimesScalar",
        "OpMatrixTimesScalar",
        "OpVectorTimesMatrix",
        "OpMatrixTimesVector",
        "OpMatrixTimesMatrix",
        "OpOuterProduct",
    ];
    let decorated: std::collections::HashSet<&str> =
        dis.lines().filter_map(|l| l.trim().strip_prefix("OpDecorate ")?.strip_suffix(" NoContraction")).collect();
    let ops: Vec<&str> = dis
        .lines()
        .filter_map(|l| {
            let (id, rest) = l.trim().split_once(" = ")?;
            OPS.contains(&rest.split_whitespace().next()?).then_some(id)
        })
        .collect();
    (ops.len(), ops.iter().filter(|id| decorated.contains(*id)).count())
}

/// The periodic kernel with its names stripped: the push constants are found at SPEC §12's
/// offsets with their types (`{ uint count; uint pad0, pad1, pad2; ivec4 period; }` at 0, 4, 8,
/// 12, 16, 32 bytes), unnamed, and the bindings by their decorations.
#[test]
fn a_stripped_module_is_reflected_by_offset_and_type() {
    let dir = tempfile::tempdir().unwrap();
    let spv = write_shipped(dir.path(), "noise_periodic");
    let stripped = dir.path().join("stripped.spv");
    run(Command::new("spirv-opt").arg("--strip-debug").arg(&spv).arg("-o").arg(&stripped));
    validate(&stripped);
    let dis = disassembly(&stripped);
    assert!(!dis.contains("OpName") && !dis.contains("OpMemberName"), "spirv-opt left names:\n{dis}");

    let bytes = std::fs::read(&stripped).unwrap();
    let i = reflect_spirv_valid(&bytes).expect("a stripped module reflects");
    let push = i.push_constants.as_ref().expect("push constants");
    let u32_ = ValueType::Scalar(Scalar::U32);
    let members: Vec<(u32, ValueType, u32, &str)> =
        push.members.iter().map(|m| (m.offset, m.ty.clone(), m.size, &*m.name)).collect();
    assert_eq!(
        members,
        [
            (0, u32_.clone(), 4, ""),
            (4, u32_.clone(), 4, ""),
            (8, u32_.clone(), 4, ""),
            (12, u32_, 4, ""),
            (16, ValueType::Vector(4, Scalar::I32), 16, ""),
        ]
    );
    assert_eq!(push.size, 32);
    let bindings: Vec<(u32, u32, u32, bool)> =
        i.bindings.iter().map(|b| (b.set, b.binding, b.stride, b.readonly)).collect();
    assert_eq!(bindings, [(0, 0, 16, true), (0, 1, 4, false)]);
    // The layout is the shipped module's; only the names are gone.
    shipped("noise_periodic").interface.same_layout(&i).unwrap();
    assert_eq!(i.entry_point, "main");
}

/// A point kernel of docs/SPEC.md §12 (`{ uint count; }` at offset 0, a `vec4` in, a `float`
/// out) whose one multiply-add is `precise`, in a function an optimiser inlines.
const SMALL: &str = "#version 450
layout(local_size_x = 64) in;
layout(set = 0, binding = 0) readonly buffer In { vec4 p[]; } inp;
layout(set = 0, binding = 1) writeonly buffer Out { float v[]; } outp;
layout(push_constant) uniform Pc { uint count; } pc;
float f(vec4 a) { precise float r = a.x * a.y + a.z; return r; }
void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.count) return;
    outp.v[i] = f(inp.p[i]);
}
";

/// Reflects and audits the module at `path`, holding the audit to the counts `spirv-dis` shows;
/// then the same module with every `NoContraction` removed (in its disassembly, reassembled by
/// `spirv-as`), where every float operation must be counted as lacking it.
fn reflect_and_audit(path: &Path) -> inoise_shaders::Interface {
    let shown = path.display();
    validate(path);
    let bytes = std::fs::read(path).unwrap();
    let i = reflect_spirv_valid(&bytes).unwrap_or_else(|e| panic!("{shown}: {e}"));
    let dis = disassembly(path);
    let (ops, decorated) = float_ops(&dis);
    assert!(ops > 0 && ops == decorated, "{shown}: {ops} float ops, {decorated} with NoContraction");
    let w = words(path);
    let audit = contraction_audit(&w).unwrap_or_else(|e| panic!("{shown}: {e}"));
    assert_eq!((audit.operations, audit.lacking()), (ops, 0), "{shown}");
    let loops = loop_audit(&w).unwrap_or_else(|e| panic!("{shown}: {e}"));
    assert!(loops.unproven.is_empty(), "{shown}: {:?}", loops.unproven);

    let dir = path.parent().unwrap();
    let text = dir.join("dropped.spvasm");
    let dropped = dir.join("dropped.spv");
    let kept: String = dis.lines().filter(|l| !l.ends_with(" NoContraction")).map(|l| format!("{l}\n")).collect();
    std::fs::write(&text, kept).unwrap();
    run(Command::new("spirv-as")
        .args(["--target-env", "vulkan1.0", "--preserve-numeric-ids", "-o"])
        .arg(&dropped)
        .arg(&text));
    validate(&dropped);
    let audit = contraction_audit(&words(&dropped)).unwrap();
    assert_eq!((audit.operations, audit.uncontracted), (ops, ops), "{shown} without NoContraction");
    i
}

/// `glslc -O -g` (an `OpLine` between the types and the function, which naga's front end refuses, and
/// `OpString`/`OpSource`) and glslang's `-gVS` (NonSemantic.Shader.DebugInfo.100 instructions
/// among the types and in the code, which rspirv's module loader refuses): both reflect to the
/// layout of SPEC §12, `count: u32` at offset 0, and the audits count every float operation.
#[test]
fn a_module_with_debug_information_is_reflected_and_audited() {
    let dir = tempfile::tempdir().unwrap();
    let comp = dir.path().join("small.comp");
    std::fs::write(&comp, SMALL).unwrap();
    let lines = dir.path().join("lines.spv");
    run(Command::new("glslc").args(["-O", "-g", "--target-env=vulkan1.0", "-o"]).arg(&lines).arg(&comp));
    let debug_info = dir.path().join("debug_info.spv");
    run(Command::new("glslangValidator")
        .args(["-V", "--target-env", "vulkan1.0", "-gVS", "-o"])
        .arg(&debug_info)
        .arg(&comp));
    let plain = dir.path().join("plain.spv");
    run(Command::new("glslangValidator").args(["-V", "--target-env", "vulkan1.0", "-o"]).arg(&plain).arg(&comp));

    let reference = reflect_and_audit(&plain);
    for (path, marker) in [(&lines, "OpLine"), (&debug_info, "NonSemantic.Shader.DebugInfo.100")] {
        assert!(disassembly(path).contains(marker), "{}: no {marker}", path.display());
        let i = reflect_and_audit(path);
        reference.same_layout(&i).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let push = i.push_constants.as_ref().expect("push constants");
        let members: Vec<(u32, ValueType)> = push.members.iter().map(|m| (m.offset, m.ty.clone())).collect();
        assert_eq!((members, push.size), (vec![(0, ValueType::Scalar(Scalar::U32))], 4), "{}", path.display());
        let bindings: Vec<(u32, u32, u32)> = i.bindings.iter().map(|b| (b.set, b.binding, b.stride)).collect();
        assert_eq!(bindings, [(0, 0, 16), (0, 1, 4)], "{}", path.display());
    }
}

/// glslang's `-g` (alone or under glslc) writes the text of an `#include`d file into `OpSource`
/// with its non-ASCII bytes mangled (point.glsl's `§` becomes `\xc2\xff`), a literal string
/// that is not UTF-8, which `spirv-val` does not check and rspirv refuses: reflection and the
/// audits say so, without a panic; without its debug information (what the CLI then checks)
/// the module has the shipped module's layout and every float operation carries NoContraction.
#[test]
fn a_module_whose_debug_strings_are_not_utf8_is_refused_until_stripped() {
    let dir = tempfile::tempdir().unwrap();
    let m = shipped("noise_grad");
    let defines: Vec<String> = m.defines.iter().map(|d| format!("-D{d}")).collect();
    let include = format!("-I{}", root().join("glsl").display());
    let g = dir.path().join("g.spv");
    run(Command::new("glslangValidator")
        .args(["-V", "--target-env", "vulkan1.0", "-g", &include])
        .args(&defines)
        .arg("-o")
        .arg(&g)
        .arg(root().join(m.source)));
    validate(&g);
    let bytes = std::fs::read(&g).unwrap();
    assert!(bytes.windows(2).any(|w| w == [0xc2, 0xff]), "no mangled text");
    assert!(matches!(reflect_spirv_valid(&bytes), Err(inoise_reflect::ReflectError::Strip(_))));
    assert!(contraction_audit(&words(&g)).is_err());

    let stripped = dir.path().join("stripped.spv");
    run(Command::new("spirv-opt").args(["--strip-debug", "--strip-nonsemantic"]).arg(&g).arg("-o").arg(&stripped));
    let i = reflect_and_audit(&stripped);
    m.interface.same_layout(&i).unwrap();
}

/// The variables at descriptor bindings, read from their decorations with rspirv, are the
/// bindings naga reflects for every shipped module, with their blocks' names; stripped of its
/// names, a module's variables keep their bindings and have no name.
#[test]
fn bound_variables_are_read_from_the_decorations() {
    for m in inoise_shaders::MODULES {
        let vars = inoise_reflect::bindings::bound_variables(m.spirv).unwrap();
        let mut found: Vec<(u32, u32, Option<String>)> =
            vars.iter().map(|v| (v.set, v.binding, v.name.clone())).collect();
        found.sort();
        let want: Vec<(u32, u32, Option<String>)> =
            m.interface.bindings.iter().map(|b| (b.set, b.binding, Some(b.name.to_string()))).collect();
        assert_eq!(found, want, "{}", m.name);
    }
    let dir = tempfile::tempdir().unwrap();
    let spv = write_shipped(dir.path(), "noise_hash_buffer");
    let stripped = dir.path().join("stripped.spv");
    run(Command::new("spirv-opt").arg("--strip-debug").arg(&spv).arg("-o").arg(&stripped));
    let vars = inoise_reflect::bindings::bound_variables(&words(&stripped)).unwrap();
    let mut found: Vec<(u32, u32, Option<String>)> = vars.iter().map(|v| (v.set, v.binding, v.name.clone())).collect();
    found.sort();
    assert_eq!(found, [(0, 0, None), (0, 1, None), (0, 2, None)]);
}
