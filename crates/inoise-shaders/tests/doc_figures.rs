//! What the docs state about the shipped modules, held to the modules: the push-constant table
//! of `docs/SPEC.md` §12 (which modules share a block, the members' offsets and the block's
//! size in bytes) against each module's reflected interface in `MODULES`, and
//! `docs/SHADERS.md`'s claim that `spirv-opt -O` keeps `NoContraction`, read from
//! `spirv-dis`'s text rather than from this workspace's reflection.

use std::collections::{BTreeMap, BTreeSet};
use std::ffi::OsStr;
use std::path::Path;
use std::process::Command;

/// `docs/SPEC.md` of the workspace (read at run time: the crate's package has no `docs/`).
fn spec() -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/SPEC.md");
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("reading {}: {e}", path.display()))
}

/// One row of the §12 push-constant table: the modules it names, the member offsets in the
/// block column's last parentheses, and the "push bytes" column.
struct Row {
    modules: Vec<String>,
    offsets: Vec<u32>,
    bytes: u32,
}

/// The rows of the table whose header has a `push bytes` column.
fn push_table(spec: &str) -> Result<Vec<Row>, String> {
    let mut lines = spec.lines().map(str::trim);
    lines
        .by_ref()
        .find(|l| l.starts_with('|') && l.contains("| push bytes |"))
        .ok_or("docs/SPEC.md has no table with a `push bytes` column")?;
    let separator = lines.next().unwrap_or_default();
    if !separator.starts_with("|---") {
        return Err(format!("the push table's header is followed by {separator:?}, not |---|"));
    }
    lines
        .take_while(|l| l.starts_with('|'))
        .map(|line| {
            let cells: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
            let [modules, block, bytes] = cells[..] else {
                return Err(format!("a push table row without three cells: {line}"));
            };
            let modules: Vec<String> = modules.split('`').skip(1).step_by(2).map(str::to_owned).collect();
            let open = block.rfind('(').ok_or_else(|| format!("no offsets in: {line}"))?;
            let offsets = block[open + 1..]
                .trim_end_matches(')')
                .split(',')
                .map(|o| o.trim().parse().map_err(|e| format!("offset {o:?} in {line}: {e}")))
                .collect::<Result<_, _>>()?;
            let bytes = bytes.parse().map_err(|e| format!("push bytes {bytes:?} in {line}: {e}"))?;
            Ok(Row { modules, offsets, bytes })
        })
        .collect()
}

#[test]
fn spec_push_constant_table_is_the_modules() {
    let spec = spec();
    let rows = push_table(&spec).unwrap();
    assert!(rows.len() >= 5, "the push table has only {} rows", rows.len());

    let mut documented = BTreeMap::new();
    for row in &rows {
        assert!(!row.modules.is_empty(), "a push table row names no module");
        for name in &row.modules {
            let previous = documented.insert(name.as_str(), row);
            assert!(previous.is_none(), "docs/SPEC.md §12 lists `{name}` in two push table rows");
        }
    }

    for m in inoise_shaders::MODULES {
        let row = documented
            .remove(m.name)
            .unwrap_or_else(|| panic!("docs/SPEC.md §12's push table does not list `{}`", m.name));
        let push =
            m.interface.push_constants.as_ref().unwrap_or_else(|| {
                panic!("`{}` has no push constants, docs/SPEC.md gives it {} bytes", m.name, row.bytes)
            });
        assert_eq!(push.size, row.bytes, "push bytes of `{}`: the module's, then the doc's", m.name);
        let offsets: Vec<u32> = push.members.iter().map(|member| member.offset).collect();
        assert_eq!(offsets, row.offsets, "member offsets of `{}`: the module's, then the doc's", m.name);
    }
    assert!(
        documented.is_empty(),
        "docs/SPEC.md §12's push table lists modules that do not exist: {:?}",
        documented.keys().collect::<Vec<_>>()
    );
}

/// Of a module's contractible float operations (the instructions Vulkan may fuse), how many
/// there are, how many lack `NoContraction`, and how many `Fma` instructions it has, from
/// `spirv-dis --raw-id`.
fn contraction(dis: &str) -> (usize, usize, usize) {
    const CONTRACTIBLE: &[&str] = &[
        "OpFAdd",
        "OpFSub",
        "OpFMul",
        "OpVectorTimesScalar",
        "OpDot",
        "OpMatrixTimesScalar",
        "OpVectorTimesMatrix",
        "OpMatrixTimesVector",
        "OpMatrixTimesMatrix",
    ];
    let mut marked = BTreeSet::new();
    let (mut ops, mut fma) = (Vec::new(), 0);
    for line in dis.lines() {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words[..] {
            ["OpDecorate", id, "NoContraction", ..] => {
                marked.insert(id);
            }
            [id, "=", op, ..] if CONTRACTIBLE.contains(&op) => ops.push(id),
            _ => {}
        }
        fma += words.iter().filter(|w| **w == "Fma").count();
    }
    let lacking = ops.iter().filter(|id| !marked.contains(*id)).count();
    (ops.len(), lacking, fma)
}

fn spirv_tool(tool: &str, args: &[&OsStr]) -> String {
    let out = Command::new(tool).args(args).output().unwrap_or_else(|e| panic!("{tool} (Debian: spirv-tools): {e}"));
    assert!(out.status.success(), "{tool} {args:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn spirv_opt_keeps_every_no_contraction_of_the_shipped_modules() {
    let dir = tempfile::tempdir().unwrap();
    let mut unmarked = Vec::new();
    for m in inoise_shaders::MODULES {
        let shipped = dir.path().join(format!("{}.spv", m.name));
        let optimised = dir.path().join(format!("{}.opt.spv", m.name));
        let bytes: Vec<u8> = m.spirv.iter().flat_map(|w| w.to_le_bytes()).collect();
        std::fs::write(&shipped, bytes).unwrap();
        spirv_tool("spirv-opt", &["-O".as_ref(), shipped.as_ref(), "-o".as_ref(), optimised.as_ref()]);
        let before = contraction(&spirv_tool("spirv-dis", &["--raw-id".as_ref(), shipped.as_ref()]));
        let after = contraction(&spirv_tool("spirv-dis", &["--raw-id".as_ref(), optimised.as_ref()]));
        if before.1 > 0 {
            unmarked.push(m.name);
            continue;
        }
        assert!(before.0 > 0, "`{}` has no contractible operation to keep", m.name);
        assert_eq!((after.1, after.2), (0, 0), "`{}` after spirv-opt -O: (unmarked, Fma) of {after:?}", m.name);
    }
    // The peer is not Perlin's function and says no `precise` (docs/SHADERS.md, "Exports").
    assert_eq!(unmarked, ["peer_mod289"], "modules with operations not marked NoContraction");
}
