//! A function's control flow: its blocks, successors, dominators and loops.

use super::facts::Facts;
use super::id;
use rspirv::dr::{Block, Function, Instruction, Operand};
use rspirv::spirv::Op;
use std::collections::HashMap;

/// A function's control-flow graph with dominators (Cooper, Harvey and Kennedy's algorithm).
pub(super) struct Cfg<'m> {
    pub(super) blocks: &'m [Block],
    /// Values defined in the function, by the block that defines them.
    pub(super) block_of: HashMap<u32, usize>,
    pub(super) succ: Vec<Vec<usize>>,
    /// The immediate dominator; `None` for an unreachable block, the entry for itself.
    pub(super) idom: Vec<Option<usize>>,
}

/// A loop: its header, merge and member blocks.
pub(super) struct Loop {
    pub(super) header: usize,
    pub(super) merge: usize,
    pub(super) blocks: Vec<bool>,
}

impl<'m> Cfg<'m> {
    pub(super) fn new(f: &'m Function) -> Result<Cfg<'m>, u32> {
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

    pub(super) fn dominators(&mut self) {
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

    pub(super) fn dominates(&self, a: usize, mut b: usize) -> bool {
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

    pub(super) fn label(&self, b: usize) -> u32 {
        self.blocks[b].label.as_ref().and_then(|l| l.result_id).unwrap_or(0)
    }

    pub(super) fn terminator(&self, b: usize) -> Option<&'m Instruction> {
        self.blocks[b].instructions.last()
    }

    /// The reachable loops, in block order. Its blocks: those its header dominates and its
    /// merge does not (the SPIR-V loop construct).
    pub(super) fn loops(&self) -> Vec<Loop> {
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
    pub(super) fn taken(&self, m: &Facts, b: usize) -> Vec<usize> {
        let t = self.terminator(b);
        match t.map(|t| (t.class.opcode, id(t, 0).and_then(|c| m.op(c)))) {
            Some((Op::BranchConditional, Some(Op::ConstantTrue))) => self.succ[b][..1].to_vec(),
            Some((Op::BranchConditional, Some(Op::ConstantFalse))) => self.succ[b][1..2].to_vec(),
            _ => self.succ[b].clone(),
        }
    }
}

/// Branch targets of a terminator.
pub(super) fn targets(t: &Instruction) -> Vec<u32> {
    match t.class.opcode {
        Op::Branch => id(t, 0).into_iter().collect(),
        Op::BranchConditional => [id(t, 1), id(t, 2)].into_iter().flatten().collect(),
        Op::Switch => t.operands.iter().skip(1).filter_map(Operand::id_ref_any).collect(),
        _ => Vec::new(),
    }
}

pub(super) fn returns(t: Option<&Instruction>) -> bool {
    let op = t.map(|t| t.class.opcode);
    matches!(op, Some(Op::Return | Op::ReturnValue | Op::Kill | Op::TerminateInvocation | Op::Unreachable))
}
