//! The contraction audit: which floating-point operations of a module a compiler or driver
//! may fuse into a multiply-add. SPIR-V lets an implementation contract `a * b + c` unless
//! the result carries `NoContraction`, and the f32 profile is defined without contraction,
//! so a module is certifiable only when every add, subtract, multiply and dot-like operation
//! carries it and none is an explicit `fma`. Lavapipe and SwiftShader never fuse, so running
//! a module there cannot show this: it is read from the module. The words are parsed with
//! rspirv (naga's IR drops decorations), without their debug instructions
//! ([`crate::debug::strip_debug`]), which compute nothing. Every function body is counted, so an
//! optimiser's inlined copies are counted where they are; `NoContraction` counts on the result
//! it names, directly or through a decoration group.

use rspirv::dr::Operand;
use rspirv::spirv::{Decoration, Op};
use std::collections::HashSet;

/// What the audit found.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ContractionAudit {
    /// Contractible float operations (`OpFAdd`, `OpFSub`, `OpFMul`, `OpDot`, `OpVectorTimesScalar`,
    /// the matrix products).
    pub operations: usize,
    /// Those without `NoContraction` on their result.
    pub uncontracted: usize,
    /// Explicit fused multiply-adds (`GLSL.std.450 Fma`): never the profile's operation sequence.
    pub fma: usize,
}

impl ContractionAudit {
    /// Operations that keep the module from being certified.
    pub fn lacking(&self) -> usize {
        self.uncontracted + self.fma
    }
}

/// A module rspirv cannot parse.
#[derive(Debug, thiserror::Error)]
#[error("rspirv cannot parse the module: {0}")]
pub struct AuditError(String);

const CONTRACTIBLE: &[Op] = &[
    Op::FAdd,
    Op::FSub,
    Op::FMul,
    Op::Dot,
    Op::VectorTimesScalar,
    Op::MatrixTimesScalar,
    Op::VectorTimesMatrix,
    Op::MatrixTimesVector,
    Op::MatrixTimesMatrix,
    Op::OuterProduct,
];

/// `GLSL.std.450 Fma`.
const GLSL_FMA: u32 = 50;

/// Audits the module `words`.
pub fn contraction_audit(words: &[u32]) -> Result<ContractionAudit, AuditError> {
    let words = crate::debug::strip_debug(words).map_err(|e| AuditError(e.to_string()))?;
    let module = rspirv::dr::load_words(words).map_err(|e| AuditError(e.to_string()))?;
    let id = |o: &Operand| match o {
        Operand::IdRef(id) => Some(*id),
        _ => None,
    };
    // `OpDecorate %x NoContraction`, where %x is a result or an `OpDecorationGroup`.
    let mut no_contraction: HashSet<u32> = module
        .annotations
        .iter()
        .filter(|i| i.class.opcode == Op::Decorate)
        .filter(|i| matches!(i.operands.get(1), Some(Operand::Decoration(Decoration::NoContraction))))
        .filter_map(|i| i.operands.first().and_then(id))
        .collect();
    // `OpGroupDecorate %group %targets...` of such a group.
    let grouped: Vec<u32> = module
        .annotations
        .iter()
        .filter(|i| i.class.opcode == Op::GroupDecorate)
        .filter(|i| i.operands.first().and_then(id).is_some_and(|g| no_contraction.contains(&g)))
        .flat_map(|i| i.operands[1..].iter().filter_map(id))
        .collect();
    no_contraction.extend(grouped);
    let glsl: HashSet<u32> = module
        .ext_inst_imports
        .iter()
        .filter(|i| matches!(i.operands.first(), Some(Operand::LiteralString(s)) if s == "GLSL.std.450"))
        .filter_map(|i| i.result_id)
        .collect();
    let mut audit = ContractionAudit::default();
    for inst in module.functions.iter().flat_map(|f| &f.blocks).flat_map(|b| &b.instructions) {
        let op = inst.class.opcode;
        if CONTRACTIBLE.contains(&op) {
            audit.operations += 1;
            if !inst.result_id.is_some_and(|id| no_contraction.contains(&id)) {
                audit.uncontracted += 1;
            }
        } else if op == Op::ExtInst
            && matches!(inst.operands.first(), Some(Operand::IdRef(set)) if glsl.contains(set))
            && matches!(inst.operands.get(1), Some(Operand::LiteralExtInstInteger(GLSL_FMA)))
        {
            audit.fma += 1;
        }
    }
    Ok(audit)
}
