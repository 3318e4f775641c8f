//! A module without its debug information, for the readers that cannot take it.
//!
//! What `spirv-val` accepts may carry debug instructions anywhere they are allowed: `OpLine` and
//! `OpNoLine` among the types and in function bodies (`glslc -g`), `OpString`, `OpSource*` and
//! `OpModuleProcessed`, and the `NonSemantic.*` extended instruction sets (glslang's `-gV`
//! writes `NonSemantic.Shader.DebugInfo.100`), whose `OpExtInst`s sit among the types as well as
//! in the functions. naga's SPIR-V front end refuses an `OpLine` among the types, and rspirv's
//! module loader refuses an `OpExtInst` outside a function; neither kind of instruction changes
//! what a module computes (non-semantic instructions are defined to have no semantic impact),
//! so the interface and the audits read the module with them removed. `OpName` and
//! `OpMemberName` stay: names are shown in messages where a module has them.
//!
//! The words are parsed by rspirv's binary parser and every kept instruction re-assembled by
//! rspirv, in its original order.

use rspirv::binary::{Assemble, Consumer, ParseAction};
use rspirv::dr::{Instruction, ModuleHeader, Operand};
use rspirv::spirv::Op;
use std::collections::HashSet;

/// Words rspirv cannot parse as SPIR-V.
#[derive(Debug, thiserror::Error)]
#[error("rspirv cannot parse the module: {0}")]
pub struct StripError(pub(crate) String);

/// The extension that permits `NonSemantic.*` instruction sets.
const NON_SEMANTIC_INFO: &str = "SPV_KHR_non_semantic_info";

/// `words` without its debug instructions: `OpLine`, `OpNoLine`, `OpString`, `OpSource`,
/// `OpSourceContinued`, `OpSourceExtension`, `OpModuleProcessed`, every `OpExtInst` of a
/// `NonSemantic.*` set, those sets' `OpExtInstImport`s and the `SPV_KHR_non_semantic_info`
/// extension. Everything else is kept, in order, names and decorations included; a module
/// without debug instructions comes back as the same words.
pub fn strip_debug(words: &[u32]) -> Result<Vec<u32>, StripError> {
    let mut strip = Strip::default();
    rspirv::binary::parse_words(words, &mut strip).map_err(|e| StripError(e.to_string()))?;
    Ok(strip.out)
}

#[derive(Default)]
struct Strip {
    out: Vec<u32>,
    /// The result ids of the `NonSemantic.*` imports (which precede every use).
    non_semantic: HashSet<u32>,
}

impl Strip {
    fn is_debug(&mut self, inst: &Instruction) -> bool {
        let string = |k: usize| match inst.operands.get(k) {
            Some(Operand::LiteralString(s)) => Some(s.as_str()),
            _ => None,
        };
        match inst.class.opcode {
            Op::Line
            | Op::NoLine
            | Op::String
            | Op::Source
            | Op::SourceContinued
            | Op::SourceExtension
            | Op::ModuleProcessed => true,
            Op::Extension => string(0) == Some(NON_SEMANTIC_INFO),
            Op::ExtInstImport if string(0).is_some_and(|s| s.starts_with("NonSemantic.")) => {
                self.non_semantic.extend(inst.result_id);
                true
            }
            Op::ExtInst => {
                matches!(inst.operands.first(), Some(Operand::IdRef(set)) if self.non_semantic.contains(set))
            }
            _ => false,
        }
    }
}

impl Consumer for Strip {
    fn initialize(&mut self) -> ParseAction {
        ParseAction::Continue
    }

    fn finalize(&mut self) -> ParseAction {
        ParseAction::Continue
    }

    fn consume_header(&mut self, header: ModuleHeader) -> ParseAction {
        header.assemble_into(&mut self.out);
        ParseAction::Continue
    }

    fn consume_instruction(&mut self, inst: Instruction) -> ParseAction {
        if !self.is_debug(&inst) {
            inst.assemble_into(&mut self.out);
        }
        ParseAction::Continue
    }
}

#[cfg(test)]
mod tests {
    use super::strip_debug;
    use rspirv::binary::Assemble;

    /// A shipped module (glslang without `-g`: `OpSource` and `OpSourceExtension`, no lines)
    /// loses exactly its source instructions, as rspirv's own module loader sorts them, and
    /// nothing else; stripping again changes nothing.
    #[test]
    fn only_the_debug_instructions_go() {
        for m in inoise_shaders::MODULES {
            let mut want = rspirv::dr::load_words(m.spirv).unwrap();
            assert!(!want.debug_string_source.is_empty(), "{}: glslang writes OpSource", m.name);
            want.debug_string_source.clear();
            let stripped = strip_debug(m.spirv).unwrap();
            assert_eq!(stripped, want.assemble(), "{}", m.name);
            assert_eq!(strip_debug(&stripped).unwrap(), stripped, "{}", m.name);
        }
    }

    /// Words that are not SPIR-V are an error, not a panic.
    #[test]
    fn words_that_are_not_spirv_are_refused() {
        assert!(strip_debug(&[0xdead_beef, 1, 2, 3, 4]).is_err());
        assert!(strip_debug(&[]).is_err());
        let truncated = &inoise_shaders::MODULES[0].spirv[..6]; // the header and half of `OpCapability Shader`
        assert!(strip_debug(truncated).is_err());
    }
}
