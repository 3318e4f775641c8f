//! The loop-termination audit: every loop in a function an entry point reaches must be proven
//! to end. CPU drivers cut a runaway shader loop short (lavapipe after 65535 iterations), so a
//! loop that never ends can still give the right values there and hang a GPU: a run cannot show
//! it, so it is read from the module. A loop is proven only when it is a counted loop: an integer
//! counter that moves by a nonzero constant (or a workgroup-size component) once per iteration,
//! tested on every iteration against a loop-invariant bound it cannot wrap past. Anything else
//! is reported, never guessed at. The words are parsed with rspirv, like the contraction audit.

use rspirv::dr::{Block, Function, Instruction, Module, Operand};
use rspirv::spirv::{BuiltIn, Decoration, Op, StorageClass};
use std::collections::{HashMap, HashSet};
use std::fmt;

/// What the audit found in the functions the entry points reach.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct LoopAudit {
    /// Loops (reachable blocks with `OpLoopMerge`).
    pub loops: usize,
    /// Those not proven to end, in module order.
    pub unproven: Vec<UnprovenLoop>,
}

/// A loop the audit could not prove ends.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnprovenLoop {
    /// The function's `OpName` (`f(vf3;`), or `%id` without one.
    pub function: String,
    /// The id of the loop's header block.
    pub header: u32,
    /// Why it is not proven (`it has no exit`, ...).
    pub why: String,
}

impl fmt::Display for UnprovenLoop {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "loop %{} in {}: {}", self.header, self.function, self.why)
    }
}

/// A module the audit cannot read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LoopError {
    /// rspirv refused the words.
    #[error("rspirv cannot parse the module: {0}")]
    Parse(String),
    /// A branch to an id that is no block of its function.
    #[error("function {function}: a branch to %{target}, which is no block of the function")]
    NoSuchBlock {
        /// The function's name.
        function: String,
        /// The branch target.
        target: u32,
    },
}

/// The largest a specialized workgroup-size component is taken to be. Its value is not known
/// here and Vulkan sets no maximum (`maxComputeWorkGroupSize[0]` is at least 128); devices
/// report 1024 or so, far below this.
pub const WORKGROUP_SIZE_MAX: u32 = 1 << 16;

const GENERIC: &str = "its exit condition is not a counter compared with a bound";

/// Audits the loops of the module `words`: those of every function an `OpEntryPoint` reaches
/// through `OpFunctionCall`. A loop is proven to end when
/// - an integer counter moves by the same step once per iteration: an `OpPhi` of the header
///   whose value from the back edge is `OpIAdd`/`OpISub` of it and the step (SSA form), or a
///   local variable whose one store in the loop, on every path to the back edge, stores
///   `OpIAdd`/`OpISub` of a load of it and the step, its address going nowhere else (glslang);
/// - the step is a nonzero `OpConstant` or a component of the `WorkgroupSize` built-in
///   (at least 1, assumed at most [`WORKGROUP_SIZE_MAX`] when specialized);
/// - a conditional branch that every path to the back edge passes, in no nested loop, leaves the
///   loop on one side (to the merge, or a block that returns or branches straight out) and
///   compares the counter (or its next value) with a bound the loop does not change: a constant,
///   a value from outside the loop, a load nothing in the loop (its calls included) may store
///   to (a parameter, a local, a push constant, a uniform or `readonly` buffer member);
/// - the comparison goes on only while the counter is below the bound for a positive step
///   (above for a negative one), and one more step from the last value that goes on stays in
///   the type's range (with a bound that is not a constant: any value of the type, so only
///   `<` and `>` with a step of ±1); `!=` with a step of ±1 also ends.
///
/// A loop with no exit at all says so; every other loop that is not proven says which rule
/// it misses.
pub fn loop_audit(words: &[u32]) -> Result<LoopAudit, LoopError> {
    let module = rspirv::dr::load_words(words).map_err(|e| LoopError::Parse(e.to_string()))?;
    let m = Facts::new(&module);
    let mut audit = LoopAudit::default();
    for f in &module.functions {
        let Some(fid) = f.def.as_ref().and_then(|d| d.result_id).filter(|id| m.reachable.contains(id)) else {
            continue;
        };
        let name = m.name(fid);
        let cfg = Cfg::new(f).map_err(|target| LoopError::NoSuchBlock { function: name.clone(), target })?;
        let loops = cfg.loops();
        for l in &loops {
            audit.loops += 1;
            if let Err(why) = (Proof { m: &m, cfg: &cfg, l, all: &loops }).ends() {
                audit.unproven.push(UnprovenLoop { function: name.clone(), header: cfg.label(l.header), why });
            }
        }
    }
    Ok(audit)
}

/// Module-wide facts: definitions, names, decorations, reachable functions and what each
/// function may write.
struct Facts<'m> {
    defs: HashMap<u32, &'m Instruction>,
    names: HashMap<u32, &'m str>,
    workgroup_size: HashSet<u32>,
    non_writable: HashSet<u32>,
    member_non_writable: HashSet<(u32, u32)>,
    buffer_block: HashSet<u32>,
    glsl: HashSet<u32>,
    reachable: HashSet<u32>,
    writes: HashMap<u32, Writes>,
}

/// What a function may store to, seen from its caller.
#[derive(Clone, Default)]
struct Writes {
    globals: HashSet<u32>,
    params: HashSet<usize>,
    unknown: bool,
}

fn id(inst: &Instruction, i: usize) -> Option<u32> {
    inst.operands.get(i).and_then(Operand::id_ref_any)
}

fn literal(inst: &Instruction, i: usize) -> Option<u64> {
    match inst.operands.get(i)? {
        Operand::LiteralBit32(v) => Some(*v as u64),
        Operand::LiteralBit64(v) => Some(*v),
        _ => None,
    }
}

fn instructions(f: &Function) -> impl Iterator<Item = &Instruction> {
    f.blocks.iter().flat_map(|b| b.label.iter().chain(&b.instructions))
}

impl<'m> Facts<'m> {
    fn new(module: &'m Module) -> Facts<'m> {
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

    fn name(&self, id: u32) -> String {
        self.names.get(&id).map_or_else(|| format!("%{id}"), |s| s.to_string())
    }

    fn def(&self, id: u32) -> Option<&'m Instruction> {
        self.defs.get(&id).copied()
    }

    fn op(&self, id: u32) -> Option<Op> {
        self.def(id).map(|i| i.class.opcode)
    }

    /// Through copies and bit casts, which change no bits.
    fn strip(&self, mut v: u32) -> u32 {
        while let Some(i) = self.def(v).filter(|i| matches!(i.class.opcode, Op::CopyObject | Op::Bitcast)) {
            match id(i, 0) {
                Some(x) => v = x,
                None => break,
            }
        }
        v
    }

    /// The storage class of a pointer-typed variable or parameter.
    fn storage_class(&self, v: u32) -> Option<StorageClass> {
        let ty = self.def(self.def(v)?.result_type?)?;
        match (ty.class.opcode, ty.operands.first()) {
            (Op::TypePointer, Some(Operand::StorageClass(sc))) => Some(*sc),
            _ => None,
        }
    }

    /// An `OpTypeInt`'s width and signedness.
    fn int_type(&self, value: u32) -> Option<(u32, bool)> {
        let ty = self.def(self.def(value)?.result_type?)?;
        (ty.class.opcode == Op::TypeInt).then_some((literal(ty, 0)? as u32, literal(ty, 1)? == 1))
    }

    /// The bits of a non-specialization integer constant.
    fn constant(&self, v: u32) -> Option<u64> {
        let c = self.def(self.strip(v))?;
        match c.class.opcode {
            Op::Constant => literal(c, 0),
            Op::ConstantNull => Some(0),
            _ => None,
        }
    }

    /// The pointer a load or store goes through, followed to its variable or parameter.
    fn root(&self, mut p: u32) -> Option<u32> {
        loop {
            let i = self.def(p)?;
            match i.class.opcode {
                Op::Variable | Op::FunctionParameter => return Some(p),
                Op::AccessChain | Op::InBoundsAccessChain | Op::CopyObject => p = id(i, 0)?,
                _ => return None,
            }
        }
    }

    fn is_local(&self, root: u32) -> bool {
        self.op(root) == Some(Op::Variable) && self.storage_class(root) == Some(StorageClass::Function)
    }

    /// Fills `writes` for `f` and its callees (Vulkan forbids recursion: a cycle is unknown).
    fn summarise(&mut self, f: u32, by_id: &HashMap<u32, &'m Function>, open: &mut HashSet<u32>) -> Writes {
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
    fn note(&self, params: &[u32], root: Option<u32>, w: &mut Writes) {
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
fn written_pointer(inst: &Instruction) -> Option<u32> {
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

/// A function's control-flow graph with dominators (Cooper, Harvey and Kennedy's algorithm).
struct Cfg<'m> {
    blocks: &'m [Block],
    /// Values defined in the function, by the block that defines them.
    block_of: HashMap<u32, usize>,
    succ: Vec<Vec<usize>>,
    /// The immediate dominator; `None` for an unreachable block, the entry for itself.
    idom: Vec<Option<usize>>,
}

/// A loop: its header, merge and member blocks.
struct Loop {
    header: usize,
    merge: usize,
    blocks: Vec<bool>,
}

impl<'m> Cfg<'m> {
    fn new(f: &'m Function) -> Result<Cfg<'m>, u32> {
        let blocks = &f.blocks[..];
        let index: HashMap<u32, usize> =
            blocks.iter().enumerate().filter_map(|(i, b)| Some((b.label.as_ref()?.result_id?, i))).collect();
        let mut block_of = HashMap::new();
        let mut succ = Vec::new();
        for (i, b) in blocks.iter().enumerate() {
            block_of.extend(b.instructions.iter().filter_map(|x| x.result_id).map(|r| (r, i)));
            let mut s = Vec::new();
            for t in b.instructions.last().map(targets).unwrap_or_default() {
                s.push(*index.get(&t).ok_or(t)?);
            }
            succ.push(s);
        }
        let mut cfg = Cfg { blocks, block_of, succ, idom: vec![None; blocks.len()] };
        cfg.dominators();
        Ok(cfg)
    }

    fn dominators(&mut self) {
        if self.blocks.is_empty() {
            return;
        }
        // Reverse postorder from the entry, by an explicit stack.
        let n = self.blocks.len();
        let (mut post, mut seen, mut stack) = (Vec::new(), vec![false; n], vec![(0, 0)]);
        seen[0] = true;
        while let Some((b, next)) = stack.pop() {
            if let Some(&s) = self.succ[b].get(next) {
                stack.push((b, next + 1));
                if !seen[s] {
                    seen[s] = true;
                    stack.push((s, 0));
                }
            } else {
                post.push(b);
            }
        }
        let mut order = vec![usize::MAX; n];
        for (i, &b) in post.iter().enumerate() {
            order[b] = i;
        }
        let mut preds = vec![Vec::new(); n];
        for (b, s) in self.succ.iter().enumerate() {
            for &t in s {
                preds[t].push(b);
            }
        }
        self.idom[0] = Some(0);
        let mut changed = true;
        while changed {
            changed = false;
            for &b in post.iter().rev().skip(1) {
                let mut new: Option<usize> = None;
                for &p in preds[b].iter().filter(|&&p| self.idom[p].is_some()) {
                    new = Some(match new {
                        None => p,
                        Some(mut a) => {
                            let mut p = p;
                            while a != p {
                                while order[a] < order[p] {
                                    a = self.idom[a].unwrap_or(0);
                                }
                                while order[p] < order[a] {
                                    p = self.idom[p].unwrap_or(0);
                                }
                            }
                            a
                        }
                    });
                }
                if new.is_some() && self.idom[b] != new {
                    self.idom[b] = new;
                    changed = true;
                }
            }
        }
    }

    fn dominates(&self, a: usize, mut b: usize) -> bool {
        if self.idom[b].is_none() {
            return false;
        }
        while b != a {
            match self.idom[b] {
                Some(d) if d != b => b = d,
                _ => return false,
            }
        }
        true
    }

    fn label(&self, b: usize) -> u32 {
        self.blocks[b].label.as_ref().and_then(|l| l.result_id).unwrap_or(0)
    }

    fn terminator(&self, b: usize) -> Option<&'m Instruction> {
        self.blocks[b].instructions.last()
    }

    /// The reachable loops, in block order. Its blocks: those its header dominates and its
    /// merge does not (the SPIR-V loop construct).
    fn loops(&self) -> Vec<Loop> {
        let index = |id: u32| self.blocks.iter().position(|b| b.label.as_ref().and_then(|l| l.result_id) == Some(id));
        let mut loops = Vec::new();
        for (h, b) in self.blocks.iter().enumerate().filter(|(h, _)| self.idom[*h].is_some()) {
            let Some(merge) = b.instructions.iter().find(|i| i.class.opcode == Op::LoopMerge) else { continue };
            let Some(merge) = id(merge, 0).and_then(index) else { continue };
            let blocks = (0..self.blocks.len()).map(|x| self.dominates(h, x) && !self.dominates(merge, x)).collect();
            loops.push(Loop { header: h, merge, blocks });
        }
        loops
    }

    /// The successors a branch can take: a constant condition takes one side only.
    fn taken(&self, m: &Facts, b: usize) -> Vec<usize> {
        let t = self.terminator(b);
        match t.map(|t| (t.class.opcode, id(t, 0).and_then(|c| m.op(c)))) {
            Some((Op::BranchConditional, Some(Op::ConstantTrue))) => self.succ[b][..1].to_vec(),
            Some((Op::BranchConditional, Some(Op::ConstantFalse))) => self.succ[b][1..2].to_vec(),
            _ => self.succ[b].clone(),
        }
    }
}

/// Branch targets of a terminator.
fn targets(t: &Instruction) -> Vec<u32> {
    match t.class.opcode {
        Op::Branch => id(t, 0).into_iter().collect(),
        Op::BranchConditional => [id(t, 1), id(t, 2)].into_iter().flatten().collect(),
        Op::Switch => t.operands.iter().skip(1).filter_map(Operand::id_ref_any).collect(),
        _ => Vec::new(),
    }
}

fn returns(t: Option<&Instruction>) -> bool {
    let op = t.map(|t| t.class.opcode);
    matches!(op, Some(Op::Return | Op::ReturnValue | Op::Kill | Op::TerminateInvocation | Op::Unreachable))
}

/// How the counter must compare with the bound for the loop to go on.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Rel {
    Below { strict: bool },
    Above { strict: bool },
    Ne,
    Eq,
}

impl Rel {
    fn negated(self) -> Rel {
        match self {
            Rel::Below { strict } => Rel::Above { strict: !strict },
            Rel::Above { strict } => Rel::Below { strict: !strict },
            Rel::Ne => Rel::Eq,
            Rel::Eq => Rel::Ne,
        }
    }

    /// With the operands swapped.
    fn mirrored(self) -> Rel {
        match self {
            Rel::Below { strict } => Rel::Above { strict },
            Rel::Above { strict } => Rel::Below { strict },
            r => r,
        }
    }
}

/// An integer comparison: its relation and whether it is signed.
fn comparison(op: Op) -> Option<(Rel, bool)> {
    let (below, above) = (|strict| Rel::Below { strict }, |strict| Rel::Above { strict });
    Some(match op {
        Op::SLessThan => (below(true), true),
        Op::SLessThanEqual => (below(false), true),
        Op::SGreaterThan => (above(true), true),
        Op::SGreaterThanEqual => (above(false), true),
        Op::ULessThan => (below(true), false),
        Op::ULessThanEqual => (below(false), false),
        Op::UGreaterThan => (above(true), false),
        Op::UGreaterThanEqual => (above(false), false),
        Op::INotEqual => (Rel::Ne, false),
        Op::IEqual => (Rel::Eq, false),
        _ => return None,
    })
}

/// What one iteration adds to the counter: a signed amount in `min..=max`, never zero.
#[derive(Clone, Copy)]
struct Step {
    min: i128,
    max: i128,
}

/// The proof (or not) that one loop ends.
struct Proof<'a, 'm> {
    m: &'a Facts<'m>,
    cfg: &'a Cfg<'m>,
    l: &'a Loop,
    all: &'a [Loop],
}

impl Proof<'_, '_> {
    fn ends(&self) -> Result<(), String> {
        let inside = |b: usize| self.l.blocks[b];
        let (l, cfg) = (self.l, self.cfg);
        let loop_blocks = || (0..l.blocks.len()).filter(|&b| inside(b));
        if !loop_blocks().any(|b| returns(cfg.terminator(b)) || cfg.taken(self.m, b).iter().any(|&s| !inside(s))) {
            return Err("it has no exit".into());
        }
        let back: Vec<usize> = loop_blocks().filter(|&b| cfg.taken(self.m, b).contains(&l.header)).collect();
        let latch = match back[..] {
            [] => return Ok(()), // it never repeats
            [latch] => latch,
            _ => return Err("it has more than one back edge".into()),
        };
        // An exit tested on every iteration: a conditional branch in a block of this loop (not
        // of a loop inside it) that every path to the back edge passes.
        let mut why = None;
        for b in loop_blocks().filter(|&b| self.own(b) && cfg.dominates(b, latch)) {
            let Some(t) = cfg.terminator(b).filter(|t| t.class.opcode == Op::BranchConditional) else { continue };
            let (Some(cond), &[yes, no, ..]) = (id(t, 0), &cfg.succ[b][..]) else { continue };
            let (leaves_yes, leaves_no) = (self.leaves(yes), self.leaves(no));
            if leaves_yes == leaves_no {
                continue;
            }
            match self.counted(cond, leaves_yes, latch) {
                Ok(()) => return Ok(()),
                Err(Some(w)) => why = why.or(Some(w)),
                Err(None) => {}
            }
        }
        Err(why.unwrap_or_else(|| GENERIC.into()))
    }

    /// The block is in this loop and in no loop nested in it.
    fn own(&self, b: usize) -> bool {
        self.l.blocks[b]
            && !self.all.iter().any(|o| o.header != self.l.header && self.l.blocks[o.header] && o.blocks[b])
    }

    /// A branch to `b` leaves the loop: `b` is outside it, or returns, or goes straight out.
    fn leaves(&self, b: usize) -> bool {
        let out = |b: usize| !self.l.blocks[b] || b == self.l.merge;
        out(b)
            || returns(self.cfg.terminator(b))
            || self.cfg.terminator(b).is_some_and(|t| t.class.opcode == Op::Branch && out(self.cfg.succ[b][0]))
    }

    /// Proves the loop ends by the condition `cond` (the loop leaves when it is `exit_when`).
    /// `Err(None)`: no counter there; `Err(Some(why))`: a counter that may not reach its bound.
    fn counted(&self, cond: u32, exit_when: bool, latch: usize) -> Result<(), Option<String>> {
        let mut cond = cond;
        let mut goes_on_when = !exit_when;
        while let Some(i) = self.m.def(cond).filter(|i| i.class.opcode == Op::LogicalNot) {
            cond = id(i, 0).ok_or(None)?;
            goes_on_when = !goes_on_when;
        }
        let c = self.m.def(cond).ok_or(None)?;
        let (rel, signed) = comparison(c.class.opcode).ok_or(None)?;
        let rel = if goes_on_when { rel } else { rel.negated() };
        let (a, b) = (id(c, 0).ok_or(None)?, id(c, 1).ok_or(None)?);
        let mut why = None;
        for (x, bound, rel) in [(a, b, rel), (b, a, rel.mirrored())] {
            let Some(step) = self.counter(x, latch) else { continue };
            let Some((width @ 1..=64, _)) = self.m.int_type(x) else { continue };
            if !self.invariant(bound, 0) {
                why = Some("its bound may change while the loop runs".to_string());
                continue;
            }
            let bound = self.m.constant(bound).map(|bits| value(bits, width, signed));
            match reaches(rel, signed, width, step, bound) {
                Ok(()) => return Ok(()),
                Err(w) => why = Some(w),
            }
        }
        Err(why)
    }

    /// The counter's step when `x` holds it (its value or its next value) at the exit test.
    fn counter(&self, x: u32, latch: usize) -> Option<Step> {
        let m = self.m;
        let x = m.strip(x);
        let current = |x: u32| match m.def(x)?.class.opcode {
            Op::Phi => self.phi_counter(x, latch),
            Op::Load if self.in_loop(x) => self.memory_counter(id(m.def(x)?, 0)?, latch),
            _ => None,
        };
        if let Some((step, _)) = current(x) {
            return Some(step);
        }
        // Or the next value, compared before it is stored back (`while (++i < n)`).
        let i = m.def(x).filter(|i| matches!(i.class.opcode, Op::IAdd | Op::ISub))?;
        let mut operands = [id(i, 0)?, id(i, 1)?].into_iter();
        operands.find_map(|o| current(m.strip(o)).filter(|&(_, next)| next == x)).map(|(s, _)| s)
    }

    fn in_loop(&self, v: u32) -> bool {
        self.cfg.block_of.get(&v).is_some_and(|&b| self.l.blocks[b])
    }

    /// SSA form: `p` is an `OpPhi` of the header whose value from the back edge is `p` plus a
    /// step. The step and that next value.
    fn phi_counter(&self, p: u32, latch: usize) -> Option<(Step, u32)> {
        let m = self.m;
        let i = m.def(p).filter(|_| self.cfg.block_of.get(&p) == Some(&self.l.header))?;
        let latch = Some(self.cfg.label(latch));
        let mut nexts = i.operands.chunks(2).filter(|c| c.get(1).and_then(Operand::id_ref_any) == latch);
        let (Some(next), None) = (nexts.next(), nexts.next()) else { return None };
        let next = m.strip(next[0].id_ref_any()?);
        Some((self.increment(next, |v| m.strip(v) == p)?, next))
    }

    /// Memory form: `v` is a local variable the loop stores once per iteration (on every path to
    /// the back edge, in no nested loop), with a value loaded from it plus a step, and whose
    /// address goes nowhere else. The step and the stored value.
    fn memory_counter(&self, v: u32, latch: usize) -> Option<(Step, u32)> {
        let m = self.m;
        if !m.is_local(v) {
            return None;
        }
        let mut store = None;
        for b in (0..self.l.blocks.len()).filter(|&b| self.l.blocks[b]) {
            for i in &self.cfg.blocks[b].instructions {
                let uses = i.operands.iter().filter(|o| o.id_ref_any() == Some(v)).count();
                match (i.class.opcode, uses) {
                    (_, 0) => {}
                    (Op::Load, 1) if id(i, 0) == Some(v) => {}
                    (Op::Store, 1) if id(i, 0) == Some(v) && store.is_none() => store = Some((b, id(i, 1)?)),
                    _ => return None, // a second store, or its address taken
                }
            }
        }
        let (b, value) = store?;
        if !self.own(b) || !self.cfg.dominates(b, latch) {
            return None;
        }
        let value = m.strip(value);
        let loads_v = |u: u32| {
            let u = m.strip(u);
            self.in_loop(u) && m.def(u).is_some_and(|l| l.class.opcode == Op::Load && id(l, 0) == Some(v))
        };
        Some((self.increment(value, loads_v)?, value))
    }

    /// The step when `next` is `c + step`, `step + c` or `c - step` for a `c` that `is_current`.
    fn increment(&self, next: u32, is_current: impl Fn(u32) -> bool) -> Option<Step> {
        let i = self.m.def(next)?;
        let (a, b) = (id(i, 0)?, id(i, 1)?);
        match i.class.opcode {
            Op::IAdd if is_current(a) => self.step(b),
            Op::IAdd if is_current(b) => self.step(a),
            Op::ISub if is_current(a) => self.step(b).map(|s| Step { min: -s.max, max: -s.min }),
            _ => None,
        }
    }

    /// A nonzero integer constant, or a component of the `WorkgroupSize` built-in.
    fn step(&self, s: u32) -> Option<Step> {
        let m = self.m;
        let s = m.strip(s);
        let i = m.def(s)?;
        let (width, _) = m.int_type(s)?;
        let exact = |bits: u64| Some(value(bits, width, true)).filter(|&v| v != 0).map(|v| Step { min: v, max: v });
        let component = |ws: u32, k: u64| {
            let c = m.def(m.strip(ws)).filter(|_| m.workgroup_size.contains(&m.strip(ws)))?;
            self.step(id(c, k as usize)?)
        };
        match (i.class.opcode, i.operands.first()) {
            (Op::Constant, _) => exact(literal(i, 0)?),
            (Op::CompositeExtract, _) => component(id(i, 0)?, literal(i, 1)?),
            (Op::SpecConstantOp, Some(Operand::LiteralSpecConstantOpInteger(op))) => match op {
                Op::CompositeExtract => component(id(i, 1)?, literal(i, 2)?),
                // glslang's `int(gl_WorkGroupSize.x)`: `x + 0`.
                Op::IAdd if m.constant(id(i, 2)?) == Some(0) => self.step(id(i, 1)?),
                Op::Bitcast => self.step(id(i, 1)?),
                _ => None,
            },
            // A specialized size: Vulkan makes every component at least 1.
            (Op::SpecConstant, _)
                if m.workgroup_size
                    .iter()
                    .any(|&ws| m.def(ws).is_some_and(|c| c.operands.iter().any(|o| o.id_ref_any() == Some(s)))) =>
            {
                Some(Step { min: 1, max: WORKGROUP_SIZE_MAX.into() })
            }
            _ => None,
        }
    }

    /// The value is the same on every iteration.
    fn invariant(&self, v: u32, depth: u32) -> bool {
        let m = self.m;
        let Some(i) = m.def(v).filter(|_| depth < 64) else { return false };
        if i.class.opcode == Op::Undef {
            return false; // each use may see another value
        }
        let Some(&b) = self.cfg.block_of.get(&v) else { return true }; // a constant or a parameter
        if !self.l.blocks[b] {
            return true;
        }
        let ids = || i.operands.iter().filter_map(Operand::id_ref_any);
        match i.class.opcode {
            Op::Load => id(i, 0).is_some_and(|p| self.unchanged(p, depth)),
            Op::ExtInst if id(i, 0).is_some_and(|set| m.glsl.contains(&set)) => {
                ids().skip(1).all(|x| self.invariant(x, depth + 1))
            }
            op if PURE.contains(&op) => ids().all(|x| self.invariant(x, depth + 1)),
            _ => false,
        }
    }

    /// Nothing stores to `p` while the loop runs (nor does another invocation).
    fn unchanged(&self, p: u32, depth: u32) -> bool {
        let m = self.m;
        // The access chain's indices must not change either.
        let mut q = p;
        let mut first_index = None;
        while let Some(i) =
            m.def(q).filter(|i| matches!(i.class.opcode, Op::AccessChain | Op::InBoundsAccessChain | Op::CopyObject))
        {
            let in_loop = self.cfg.block_of.get(&q).is_some_and(|&b| self.l.blocks[b]);
            if in_loop
                && !i.operands.iter().skip(1).filter_map(Operand::id_ref_any).all(|x| self.invariant(x, depth + 1))
            {
                return false;
            }
            first_index = id(i, 1).or(first_index);
            q = match id(i, 0) {
                Some(base) => base,
                None => return false,
            };
        }
        let Some(root) = m.root(p) else { return false };
        match m.storage_class(root) {
            Some(StorageClass::PushConstant | StorageClass::Input | StorageClass::UniformConstant) => true,
            Some(StorageClass::Uniform) if !self.is_buffer_block(root) => true,
            Some(StorageClass::Uniform | StorageClass::StorageBuffer) => self.read_only(root, first_index),
            Some(StorageClass::Function | StorageClass::Private | StorageClass::Output) => !self.stored_in_loop(root),
            _ => false, // workgroup memory: other invocations write it
        }
    }

    /// The struct a buffer variable points to (through descriptor arrays).
    fn block_type(&self, root: u32) -> Option<u32> {
        let m = self.m;
        let mut ty = id(m.def(m.def(root)?.result_type?)?, 1)?;
        while let Some(t) = m.def(ty).filter(|t| matches!(t.class.opcode, Op::TypeArray | Op::TypeRuntimeArray)) {
            ty = id(t, 0)?;
        }
        Some(ty)
    }

    fn is_buffer_block(&self, root: u32) -> bool {
        self.block_type(root).is_some_and(|t| self.m.buffer_block.contains(&t))
    }

    /// A `readonly` buffer, or a `readonly` member of one. `index` is the access chain's
    /// first index: the member unless the variable is a descriptor array.
    fn read_only(&self, root: u32, index: Option<u32>) -> bool {
        let m = self.m;
        let pointee = m.def(root).and_then(|v| m.def(v.result_type?)).and_then(|p| id(p, 1));
        let member =
            index.and_then(|i| m.constant(i)).filter(|_| pointee.and_then(|t| m.op(t)) == Some(Op::TypeStruct));
        m.non_writable.contains(&root)
            || pointee.zip(member).is_some_and(|(t, k)| m.member_non_writable.contains(&(t, k as u32)))
    }

    /// Some store inside the loop (or in a function it calls) may reach `root`.
    fn stored_in_loop(&self, root: u32) -> bool {
        let m = self.m;
        let is_param = |r: u32| m.op(r) == Some(Op::FunctionParameter);
        // A parameter may point at the caller's variable, which another parameter or a global
        // may also reach; a local of this function is reachable only through its own id.
        let may_alias = |w: Option<u32>| match w {
            None => true,
            Some(w) => w == root || (is_param(root) && !m.is_local(w)) || (is_param(w) && !m.is_local(root)),
        };
        let mut insts =
            (0..self.l.blocks.len()).filter(|&b| self.l.blocks[b]).flat_map(|b| &self.cfg.blocks[b].instructions);
        insts.any(|i| {
            if let Some(p) = written_pointer(i) {
                return may_alias(m.root(p));
            }
            if i.class.opcode != Op::FunctionCall {
                return false;
            }
            let Some(w) = id(i, 0).and_then(|f| m.writes.get(&f)) else { return true };
            w.unknown
                || w.globals.iter().any(|&g| may_alias(Some(g)))
                || w.params.iter().any(|&k| may_alias(id(i, k + 1).and_then(|a| m.root(a))))
        })
    }
}

/// Operations whose result depends only on their operands.
#[rustfmt::skip]
const PURE: &[Op] = &[
    Op::CopyObject, Op::Bitcast, Op::UConvert, Op::SConvert, Op::ConvertFToS, Op::ConvertFToU,
    Op::CompositeExtract, Op::CompositeConstruct, Op::Select, Op::IAdd, Op::ISub, Op::IMul, Op::SDiv,
    Op::UDiv, Op::SRem, Op::SMod, Op::UMod, Op::SNegate, Op::Not, Op::BitwiseAnd, Op::BitwiseOr,
    Op::BitwiseXor, Op::ShiftLeftLogical, Op::ShiftRightLogical, Op::ShiftRightArithmetic,
];

/// The integer `bits` hold as a `width`-bit signed or unsigned value.
fn value(bits: u64, width: u32, signed: bool) -> i128 {
    let width = width.clamp(1, 64);
    let v = (bits as u128) & ((1u128 << width) - 1);
    if signed && v >> (width - 1) == 1 { v as i128 - (1i128 << width) } else { v as i128 }
}

/// Whether a counter that goes on while `counter rel bound` and moves by `step` each iteration
/// reaches its bound without wrapping: from the last value that goes on, one more step must
/// stay in range. A bound that is not a constant may be any value of the type.
fn reaches(rel: Rel, signed: bool, width: u32, step: Step, bound: Option<i128>) -> Result<(), String> {
    let (min, max) =
        if signed { (-(1i128 << (width - 1)), (1i128 << (width - 1)) - 1) } else { (0, (1i128 << width) - 1) };
    let by = if step.min == step.max { format!("{}", step.min) } else { format!("{}..={}", step.min, step.max) };
    let wraps = || match bound {
        Some(b) => format!("its counter steps by {by} and may wrap past its bound {b}"),
        None => format!("its counter steps by {by} and may wrap past a bound that is not a constant"),
    };
    match rel {
        Rel::Ne if step.min == step.max && step.min.abs() == 1 => Ok(()),
        Rel::Ne => Err(format!("it compares with != and its counter steps by {by}")),
        Rel::Eq => Err("it goes on while its counter equals its bound".into()),
        Rel::Below { strict } if step.min > 0 => {
            let last = bound.unwrap_or(max) - i128::from(strict);
            if last + step.max <= max { Ok(()) } else { Err(wraps()) }
        }
        Rel::Above { strict } if step.max < 0 => {
            let last = bound.unwrap_or(min) + i128::from(strict);
            if last + step.min >= min { Ok(()) } else { Err(wraps()) }
        }
        Rel::Below { .. } | Rel::Above { .. } => Err("its counter steps away from its bound".into()),
    }
}
