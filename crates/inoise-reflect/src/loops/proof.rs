//! The proof that one loop ends: its counter, its step, its exit test and its bound.

use super::cfg::{Cfg, Loop, returns};
use super::facts::{Facts, written_pointer};
use super::{GENERIC, WORKGROUP_SIZE_MAX, id, literal};
use rspirv::dr::Operand;
use rspirv::spirv::{Op, StorageClass};

/// How the counter must compare with the bound for the loop to go on.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Rel {
    Below { strict: bool },
    Above { strict: bool },
    Ne,
    Eq,
}

impl Rel {
    pub(super) fn negated(self) -> Rel {
        match self {
            Rel::Below { strict } => Rel::Above { strict: !strict },
            Rel::Above { strict } => Rel::Below { strict: !strict },
            Rel::Ne => Rel::Eq,
            Rel::Eq => Rel::Ne,
        }
    }

    /// With the operands swapped.
    pub(super) fn mirrored(self) -> Rel {
        match self {
            Rel::Below { strict } => Rel::Above { strict },
            Rel::Above { strict } => Rel::Below { strict },
            r => r,
        }
    }
}

/// An integer comparison: its relation and whether it is signed.
pub(super) fn comparison(op: Op) -> Option<(Rel, bool)> {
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
pub(super) struct Step {
    pub(super) min: i128,
    pub(super) max: i128,
}

/// The proof (or not) that one loop ends.
pub(super) struct Proof<'a, 'm> {
    pub(super) m: &'a Facts<'m>,
    pub(super) cfg: &'a Cfg<'m>,
    pub(super) l: &'a Loop,
    pub(super) all: &'a [Loop],
}

impl Proof<'_, '_> {
    pub(super) fn ends(&self) -> Result<(), String> {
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
    pub(super) fn own(&self, b: usize) -> bool {
        self.l.blocks[b]
            && !self.all.iter().any(|o| o.header != self.l.header && self.l.blocks[o.header] && o.blocks[b])
    }

    /// A branch to `b` leaves the loop: `b` is outside it, or returns, or goes straight out.
    pub(super) fn leaves(&self, b: usize) -> bool {
        let out = |b: usize| !self.l.blocks[b] || b == self.l.merge;
        out(b)
            || returns(self.cfg.terminator(b))
            || self.cfg.terminator(b).is_some_and(|t| t.class.opcode == Op::Branch && out(self.cfg.succ[b][0]))
    }

    /// Proves the loop ends by the condition `cond` (the loop leaves when it is `exit_when`).
    /// `Err(None)`: no counter there; `Err(Some(why))`: a counter that may not reach its bound.
    pub(super) fn counted(&self, cond: u32, exit_when: bool, latch: usize) -> Result<(), Option<String>> {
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
    pub(super) fn counter(&self, x: u32, latch: usize) -> Option<Step> {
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

    pub(super) fn in_loop(&self, v: u32) -> bool {
        self.cfg.block_of.get(&v).is_some_and(|&b| self.l.blocks[b])
    }

    /// SSA form: `p` is an `OpPhi` of the header whose value from the back edge is `p` plus a
    /// step. The step and that next value.
    pub(super) fn phi_counter(&self, p: u32, latch: usize) -> Option<(Step, u32)> {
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
    pub(super) fn memory_counter(&self, v: u32, latch: usize) -> Option<(Step, u32)> {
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
    pub(super) fn increment(&self, next: u32, is_current: impl Fn(u32) -> bool) -> Option<Step> {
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
    pub(super) fn step(&self, s: u32) -> Option<Step> {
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
    pub(super) fn invariant(&self, v: u32, depth: u32) -> bool {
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
    pub(super) fn unchanged(&self, p: u32, depth: u32) -> bool {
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
    pub(super) fn block_type(&self, root: u32) -> Option<u32> {
        let m = self.m;
        let mut ty = id(m.def(m.def(root)?.result_type?)?, 1)?;
        while let Some(t) = m.def(ty).filter(|t| matches!(t.class.opcode, Op::TypeArray | Op::TypeRuntimeArray)) {
            ty = id(t, 0)?;
        }
        Some(ty)
    }

    pub(super) fn is_buffer_block(&self, root: u32) -> bool {
        self.block_type(root).is_some_and(|t| self.m.buffer_block.contains(&t))
    }

    /// A `readonly` buffer, or a `readonly` member of one. `index` is the access chain's
    /// first index: the member unless the variable is a descriptor array.
    pub(super) fn read_only(&self, root: u32, index: Option<u32>) -> bool {
        let m = self.m;
        let pointee = m.def(root).and_then(|v| m.def(v.result_type?)).and_then(|p| id(p, 1));
        let member =
            index.and_then(|i| m.constant(i)).filter(|_| pointee.and_then(|t| m.op(t)) == Some(Op::TypeStruct));
        m.non_writable.contains(&root)
            || pointee.zip(member).is_some_and(|(t, k)| m.member_non_writable.contains(&(t, k as u32)))
    }

    /// Some store inside the loop (or in a function it calls) may reach `root`.
    pub(super) fn stored_in_loop(&self, root: u32) -> bool {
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
pub(super) fn value(bits: u64, width: u32, signed: bool) -> i128 {
    let width = width.clamp(1, 64);
    let v = (bits as u128) & ((1u128 << width) - 1);
    if signed && v >> (width - 1) == 1 { v as i128 - (1i128 << width) } else { v as i128 }
}

/// Whether a counter that goes on while `counter rel bound` and moves by `step` each iteration
/// reaches its bound without wrapping: from the last value that goes on, one more step must
/// stay in range. A bound that is not a constant may be any value of the type.
pub(super) fn reaches(rel: Rel, signed: bool, width: u32, step: Step, bound: Option<i128>) -> Result<(), String> {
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
