//! A workgroup size that is a specialization constant, read from the SPIR-V words.
//!
//! GLSL's `layout(local_size_x_id = N, local_size_x = D) in;` compiles (SPIR-V 1.0, as the
//! modules target `vulkan1.0`) to an `OpSpecConstant` with `SpecId N` and default `D`, and an
//! `OpSpecConstantComposite` decorated `BuiltIn WorkgroupSize` made of it; the `LocalSize`
//! execution mode keeps the default. naga's SPIR-V front end turns that composite into a
//! `Constant` initialised from an `Override`, which its validator refuses
//! (`InitializerExprType`), so no module with a specialized workgroup size would pass. This
//! module finds the composite and rewrites, for naga's eyes only, each specialized component
//! into a plain `OpConstant` of its default: the `OpSpecConstant` itself stays, so naga still
//! reports it as an override with its id and default, and the module naga validates is the
//! module as built with its default size. The shipped words are never changed.

const OP_DECORATE: u16 = 71;
const OP_CONSTANT: u16 = 43;
const OP_SPEC_CONSTANT: u16 = 50;
const OP_SPEC_CONSTANT_COMPOSITE: u16 = 51;
const OP_CONSTANT_COMPOSITE: u16 = 44;
const DECORATION_SPEC_ID: u32 = 1;
const DECORATION_BUILT_IN: u32 = 11;
const BUILT_IN_WORKGROUP_SIZE: u32 = 25;

/// What the rewrite found: the `SpecId` of each specialized workgroup-size component.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct SpecializedSize {
    /// `SpecId` per component (x, y, z); `None` where the component is a literal.
    pub ids: [Option<u32>; 3],
}

/// Iterates the instructions after the header as (word offset, opcode, word count).
fn instructions(words: &[u32]) -> impl Iterator<Item = (usize, u16, usize)> + '_ {
    let mut at = 5;
    std::iter::from_fn(move || {
        let w = *words.get(at)?;
        let (count, op) = ((w >> 16) as usize, (w & 0xffff) as u16);
        if count == 0 || at + count > words.len() {
            return None;
        }
        let here = at;
        at += count;
        Some((here, op, count))
    })
}

/// The words naga should read and the workgroup size's specialization ids. Words that are not
/// a well-formed module, or have no specialized workgroup size, come back unchanged.
pub(crate) fn for_naga(words: &[u32]) -> (Vec<u32>, SpecializedSize) {
    let mut found = SpecializedSize::default();
    if words.len() < 5 {
        return (words.to_vec(), found);
    }
    let mut builtin = None;
    let mut spec_ids = std::collections::HashMap::new();
    let mut spec_constants = std::collections::HashMap::new();
    let mut composite = None;
    for (at, op, count) in instructions(words) {
        let w = &words[at..at + count];
        match op {
            OP_DECORATE if count >= 4 && w[2] == DECORATION_BUILT_IN && w[3] == BUILT_IN_WORKGROUP_SIZE => {
                builtin = Some(w[1])
            }
            OP_DECORATE if count >= 4 && w[2] == DECORATION_SPEC_ID => {
                spec_ids.insert(w[1], w[3]);
            }
            // OpSpecConstant result-type result value (32-bit scalars only).
            OP_SPEC_CONSTANT if count == 4 => {
                spec_constants.insert(w[2], (w[1], w[3]));
            }
            OP_SPEC_CONSTANT_COMPOSITE if count == 6 && Some(w[2]) == builtin => composite = Some(at),
            _ => {}
        }
    }
    let Some(at) = composite else {
        return (words.to_vec(), found);
    };
    let mut bound = words[3];
    let mut inserted = Vec::new();
    let mut rewritten = words[at..at + 6].to_vec();
    rewritten[0] = (6 << 16) | u32::from(OP_CONSTANT_COMPOSITE);
    for k in 0..3 {
        let c = rewritten[3 + k];
        if let (Some(&id), Some(&(ty, default))) = (spec_ids.get(&c), spec_constants.get(&c)) {
            found.ids[k] = Some(id);
            inserted.extend([(4 << 16) | u32::from(OP_CONSTANT), ty, bound, default]);
            rewritten[3 + k] = bound;
            bound += 1;
        }
    }
    let mut out = Vec::with_capacity(words.len() + inserted.len());
    out.extend_from_slice(&words[..at]);
    out.extend(inserted);
    out.extend(rewritten);
    out.extend_from_slice(&words[at + 6..]);
    out[3] = bound;
    (out, found)
}
