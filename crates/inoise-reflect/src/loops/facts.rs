//! What the whole module says that a loop's proof needs: definitions, names, decorations, the
//! functions the entry points reach and what each may store to.

use super::{id, instructions, literal};
use rspirv::dr::{Function, Instruction, Module, Operand};
use rspirv::spirv::{BuiltIn, Decoration, Op, StorageClass};
use std::collections::{HashMap, HashSet};

/// Module-wide facts: definitions, names, decorations, reachable functions and what each
/// function may write.
pub(super) struct Facts<'m> {
    pub(super) defs: HashMap<u32, &'m Instruction>,
    pub(super) names: HashMap<u32, &'m str>,
    pub(super) workgroup_size: HashSet<u32>,
    pub(super) non_writable: HashSet<u32>,
    pub(super) member_non_writable: HashSet<(u32, u32)>,
    pub(super) buffer_block: HashSet<u32>,
    pub(super) glsl: HashSet<u32>,
    pub(super) reachable: HashSet<u32>,
    pub(super) writes: HashMap<u32, Writes>,
}

/// What a function may store to, seen from its caller.
#[derive(Clone, Default)]
pub(super) struct Writes {
    pub(super) globals: HashSet<u32>,
    pub(super) params: HashSet<usize>,
    pub(super) unknown: bool,
}

impl<'m> Facts<'m> {
    pub(super) fn new(module: &'m Module) -> Facts<'m> {
        let mut defs = HashMap::new();
        let globals = module.types_global_values.iter();
        let functions = module.functions.iter().flat_map(|f| f.def.iter().chain(&f.parameters).chain(instructions(f)));
        for inst in globals.chain(functions) {
            if let Some(r) = inst.result_id {
                defs.insert(r, inst);
            }
        }
        let names = module
            .debug_names
            .iter()
            .filter(|i| i.class.opcode == Op::Name)
            .filter_map(|i| match (id(i, 0), i.operands.get(1)) {
                (Some(t), Some(Operand::LiteralString(s))) => Some((t, s.as_str())),
                _ => None,
            })
            .collect();
        let mut m = Facts {
            defs,
            names,
            workgroup_size: HashSet::new(),
            non_writable: HashSet::new(),
            member_non_writable: HashSet::new(),
            buffer_block: HashSet::new(),
            glsl: module
                .ext_inst_imports
                .iter()
                .filter(|i| matches!(i.operands.first(), Some(Operand::LiteralString(s)) if s == "GLSL.std.450"))
                .filter_map(|i| i.result_id)
                .collect(),
            reachable: HashSet::new(),
            writes: HashMap::new(),
        };
        for a in &module.annotations {
            let Some(target) = id(a, 0) else { continue };
            match (a.class.opcode, a.operands.get(1), a.operands.get(2)) {
                (
                    Op::Decorate,
                    Some(Operand::Decoration(Decoration::BuiltIn)),
                    Some(Operand::BuiltIn(BuiltIn::WorkgroupSize)),
                ) => {
                    m.workgroup_size.insert(target);
                }
                (Op::Decorate, Some(Operand::Decoration(Decoration::NonWritable)), _) => {
                    m.non_writable.insert(target);
                }
                (Op::Decorate, Some(Operand::Decoration(Decoration::BufferBlock)), _) => {
                    m.buffer_block.insert(target);
                }
                (
                    Op::MemberDecorate,
                    Some(Operand::LiteralBit32(member)),
                    Some(Operand::Decoration(Decoration::NonWritable)),
                ) => {
                    m.member_non_writable.insert((target, *member));
                }
                _ => {}
            }
        }
        let by_id: HashMap<u32, &Function> =
            module.functions.iter().filter_map(|f| Some((f.def.as_ref()?.result_id?, f))).collect();
        let mut todo: Vec<u32> = module.entry_points.iter().filter_map(|e| id(e, 1)).collect();
        while let Some(f) = todo.pop() {
            if m.reachable.insert(f) {
                let calls = by_id.get(&f).into_iter().flat_map(|f| instructions(f));
                todo.extend(calls.filter(|i| i.class.opcode == Op::FunctionCall).filter_map(|i| id(i, 0)));
            }
        }
        for &f in by_id.keys() {
            m.summarise(f, &by_id, &mut HashSet::new());
        }
        m
    }

    pub(super) fn name(&self, id: u32) -> String {
        self.names.get(&id).map_or_else(|| format!("%{id}"), |s| s.to_string())
    }

    pub(super) fn def(&self, id: u32) -> Option<&'m Instruction> {
        self.defs.get(&id).copied()
    }

    pub(super) fn op(&self, id: u32) -> Option<Op> {
        self.def(id).map(|i| i.class.opcode)
    }

    /// Through copies and bit casts, which change no bits.
    pub(super) fn strip(&self, mut v: u32) -> u32 {
        while let Some(i) = self.def(v).filter(|i| matches!(i.class.opcode, Op::CopyObject | Op::Bitcast)) {
            match id(i, 0) {
                Some(x) => v = x,
                None => break,
            }
        }
        v
    }

    /// The storage class of a pointer-typed variable or parameter.
    pub(super) fn storage_class(&self, v: u32) -> Option<StorageClass> {
        let ty = self.def(self.def(v)?.result_type?)?;
        match (ty.class.opcode, ty.operands.first()) {
            (Op::TypePointer, Some(Operand::StorageClass(sc))) => Some(*sc),
            _ => None,
        }
    }

    /// An `OpTypeInt`'s width and signedness.
    pub(super) fn int_type(&self, value: u32) -> Option<(u32, bool)> {
        let ty = self.def(self.def(value)?.result_type?)?;
        (ty.class.opcode == Op::TypeInt).then_some((literal(ty, 0)? as u32, literal(ty, 1)? == 1))
    }

    /// The bits of a non-specialization integer constant.
    pub(super) fn constant(&self, v: u32) -> Option<u64> {
        let c = self.def(self.strip(v))?;
        match c.class.opcode {
            Op::Constant => literal(c, 0),
            Op::ConstantNull => Some(0),
            _ => None,
        }
    }

    /// The pointer a load or store goes through, followed to its variable or parameter.
    pub(super) fn root(&self, mut p: u32) -> Option<u32> {
        loop {
            let i = self.def(p)?;
            match i.class.opcode {
                Op::Variable | Op::FunctionParameter => return Some(p),
                Op::AccessChain | Op::InBoundsAccessChain | Op::CopyObject => p = id(i, 0)?,
                _ => return None,
            }
        }
    }

    pub(super) fn is_local(&self, root: u32) -> bool {
        self.op(root) == Some(Op::Variable) && self.storage_class(root) == Some(StorageClass::Function)
    }

    /// Fills `writes` for `f` and its callees (Vulkan forbids recursion: a cycle is unknown).
    pub(super) fn summarise(&mut self, f: u32, by_id: &HashMap<u32, &'m Function>, open: &mut HashSet<u32>) -> Writes {
        if let Some(w) = self.writes.get(&f) {
            return w.clone();
        }
        let Some(func) = by_id.get(&f).copied() else { return Writes { unknown: true, ..Writes::default() } };
        if !open.insert(f) {
            return Writes { unknown: true, ..Writes::default() };
        }
        let params: Vec<u32> = func.parameters.iter().filter_map(|p| p.result_id).collect();
        let mut w = Writes::default();
        for inst in instructions(func) {
            if let Some(p) = written_pointer(inst) {
                self.note(&params, self.root(p), &mut w);
            } else if inst.class.opcode == Op::FunctionCall {
                let callee = self.summarise(id(inst, 0).unwrap_or(0), by_id, open);
                w.unknown |= callee.unknown;
                w.globals.extend(&callee.globals);
                for &i in &callee.params {
                    self.note(&params, id(inst, i + 1).and_then(|a| self.root(a)), &mut w);
                }
            }
        }
        open.remove(&f);
        self.writes.insert(f, w.clone());
        w
    }

    /// Records a store through a pointer rooted at `root` (a local is the function's own).
    pub(super) fn note(&self, params: &[u32], root: Option<u32>, w: &mut Writes) {
        match root {
            Some(r) if self.is_local(r) => {}
            Some(r) => match params.iter().position(|&p| p == r) {
                Some(i) => _ = w.params.insert(i),
                None => _ = w.globals.insert(r),
            },
            None => w.unknown = true,
        }
    }
}

/// The pointer an instruction stores through (calls are summarised separately).
pub(super) fn written_pointer(inst: &Instruction) -> Option<u32> {
    const GLSL_MODF: u32 = 35;
    const GLSL_FREXP: u32 = 51;
    match inst.class.opcode {
        Op::Store | Op::CopyMemory | Op::CopyMemorySized => id(inst, 0),
        Op::ExtInst => match inst.operands.get(1) {
            Some(Operand::LiteralExtInstInteger(GLSL_MODF | GLSL_FREXP)) => id(inst, 3),
            _ => None,
        },
        op if inst.class.opname.starts_with("Atomic") && op != Op::AtomicLoad => id(inst, 0),
        _ => None,
    }
}
