//! The descriptor bindings of a module's variables, read from their `DescriptorSet` and
//! `Binding` decorations with rspirv (before naga, whose validator refuses two variables at one
//! binding while `spirv-val` accepts them), the debug instructions removed first
//! ([`crate::debug::strip_debug`]).

use rspirv::dr::Operand;
use rspirv::spirv::{Decoration, Op};
use std::collections::HashMap;

/// A variable with a `Binding` decoration.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BoundVariable {
    /// Its result id.
    pub id: u32,
    /// Its `DescriptorSet` (0 where it has none).
    pub set: u32,
    /// Its `Binding`.
    pub binding: u32,
    /// Its block's type name (glslang names the struct; an instance name may be empty), else
    /// the variable's own, where the module has a non-empty one.
    pub name: Option<String>,
}

/// Every variable of `words` with a `Binding` decoration, by id.
pub fn bound_variables(words: &[u32]) -> Result<Vec<BoundVariable>, crate::debug::StripError> {
    let words = crate::debug::strip_debug(words)?;
    let module = rspirv::dr::load_words(words).map_err(|e| crate::debug::StripError(e.to_string()))?;
    let id = |o: Option<&Operand>| match o {
        Some(Operand::IdRef(id)) => Some(*id),
        _ => None,
    };
    let literal = |o: Option<&Operand>| match o {
        Some(Operand::LiteralBit32(n)) => Some(*n),
        _ => None,
    };
    let mut set = HashMap::new();
    let mut binding = HashMap::new();
    for d in module.annotations.iter().filter(|i| i.class.opcode == Op::Decorate) {
        let (Some(target), Some(n)) = (id(d.operands.first()), literal(d.operands.get(2))) else { continue };
        match d.operands.get(1) {
            Some(Operand::Decoration(Decoration::DescriptorSet)) => set.insert(target, n),
            Some(Operand::Decoration(Decoration::Binding)) => binding.insert(target, n),
            _ => None,
        };
    }
    let names: HashMap<u32, &str> = module
        .debug_names
        .iter()
        .filter(|i| i.class.opcode == Op::Name)
        .filter_map(|i| match (id(i.operands.first()), i.operands.get(1)) {
            (Some(target), Some(Operand::LiteralString(s))) if !s.is_empty() => Some((target, s.as_str())),
            _ => None,
        })
        .collect();
    let pointee: HashMap<u32, u32> = module
        .types_global_values
        .iter()
        .filter(|i| i.class.opcode == Op::TypePointer)
        .filter_map(|i| Some((i.result_id?, id(i.operands.get(1))?)))
        .collect();
    let mut out: Vec<BoundVariable> = module
        .types_global_values
        .iter()
        .filter(|i| i.class.opcode == Op::Variable)
        .filter_map(|v| {
            let var = v.result_id?;
            let block = v.result_type.and_then(|p| pointee.get(&p)).and_then(|t| names.get(t));
            Some(BoundVariable {
                id: var,
                set: set.get(&var).copied().unwrap_or(0),
                binding: *binding.get(&var)?,
                name: block.or_else(|| names.get(&var)).map(|s| s.to_string()),
            })
        })
        .collect();
    out.sort_by_key(|v| v.id);
    Ok(out)
}
