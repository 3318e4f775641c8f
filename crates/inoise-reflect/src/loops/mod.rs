//! The loop-termination audit: every loop in a function an entry point reaches must be proven
//! to end. CPU drivers cut a runaway shader loop short (lavapipe after 65535 iterations), so a
//! loop that never ends can still give the right values there and hang a GPU: a run cannot show
//! it, so it is read from the module. A loop is proven only when it is a counted loop: an integer
//! counter that moves by a nonzero constant (or a workgroup-size component) once per iteration,
//! tested on every iteration against a loop-invariant bound it cannot wrap past. Anything else
//! is reported, never guessed at. The words are parsed with rspirv, like the contraction audit.

mod cfg;
mod facts;
mod proof;

use cfg::Cfg;
use facts::Facts;
use proof::Proof;
use rspirv::dr::{Function, Instruction, Operand};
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
    let words = crate::debug::strip_debug(words).map_err(|e| LoopError::Parse(e.to_string()))?;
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
