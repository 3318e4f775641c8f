//! Out-of-bounds detection around each dispatch: guard regions, and the
//! findings of GPU-assisted validation turned into [`Error::OutOfBounds`].
//!
//! Guards see writes that land within [`GUARD_BYTES`] of either end of a
//! buffer's data, on every device and for every point of the run; they cannot
//! see reads, nor writes that a robust driver drops (beyond the descriptor's
//! range, which ends with the trailing guard) or that land farther away. The
//! layer's GPU-assisted mode instruments the shader and sees any access past the
//! descriptor's range, reads included, at a large cost in speed. Its message
//! names an instruction of the module, which [`trace`] follows back to the
//! variable's `Binding` decoration.

use ash::vk;
use gpu_allocator::MemoryLocation;

use crate::buffer::{GUARD_BYTES, GUARD_WORD, RawBuffer};
use crate::context::Inner;
use crate::error::{Access, BoundsCheck, Error, Result};
use crate::instance::ValidationMessage;

/// A buffer as one dispatch binds it: `used` bytes of data from the start.
#[derive(Clone, Copy)]
pub(crate) struct Bound<'a> {
    pub(crate) raw: &'a RawBuffer,
    pub(crate) used: u64,
}

impl Bound<'_> {
    /// The whole buffer.
    pub(crate) fn whole(raw: &RawBuffer) -> Bound<'_> {
        Bound { raw, used: raw.size }
    }

    /// The descriptor's offset and range: the data and the guard after it.
    pub(crate) fn descriptor(&self) -> (u64, u64) {
        (self.raw.guard, self.used + self.raw.guard)
    }

    /// Byte offsets, in the `vk::Buffer`, of the guard before and after the data.
    fn guards(&self) -> [u64; 2] {
        [0, self.raw.guard + self.used.next_multiple_of(4)]
    }
}

/// A host-readable copy of every guard of one dispatch, checked after it.
pub(crate) struct GuardCheck {
    readback: RawBuffer,
}

impl GuardCheck {
    /// Room for the two guards of `bindings` buffers.
    pub(crate) fn new(inner: &std::sync::Arc<Inner>, bindings: usize) -> Result<GuardCheck> {
        let size = (2 * bindings.max(1)) as u64 * GUARD_BYTES;
        let usage = vk::BufferUsageFlags::TRANSFER_DST;
        Ok(GuardCheck { readback: RawBuffer::new(inner, size, 0, usage, MemoryLocation::GpuToCpu, "guard readback")? })
    }

    /// Fill every guard with [`GUARD_WORD`]. Record after a barrier that orders
    /// earlier writes before transfer writes, and before the dispatch's barrier.
    pub(crate) fn record_fill(d: &ash::Device, cmd: vk::CommandBuffer, bound: &[Bound<'_>]) {
        for b in bound.iter().filter(|b| b.raw.guard > 0) {
            for at in b.guards() {
                // SAFETY: recording; both guards lie inside the vk::Buffer
                // (`RawBuffer::new` sizes it) and are 4-byte aligned.
                unsafe { d.cmd_fill_buffer(cmd, b.raw.buffer, at, b.raw.guard, GUARD_WORD) };
            }
        }
    }

    /// Copy every guard into the readback buffer. Record after the barrier from
    /// shader writes to transfer reads, before the one to host reads.
    pub(crate) fn record_copy(&self, d: &ash::Device, cmd: vk::CommandBuffer, bound: &[Bound<'_>]) {
        for (k, b) in bound.iter().enumerate().filter(|(_, b)| b.raw.guard > 0) {
            for (side, at) in b.guards().into_iter().enumerate() {
                let dst = (2 * k + side) as u64 * GUARD_BYTES;
                let region = [vk::BufferCopy::default().src_offset(at).dst_offset(dst).size(b.raw.guard)];
                // SAFETY: recording; both regions are in range.
                unsafe { d.cmd_copy_buffer(cmd, b.raw.buffer, self.readback.buffer, &region) };
            }
        }
    }

    /// After the submission: the first guard that changed, as an error naming
    /// its binding (`bindings[k]` for `bound[k]`).
    pub(crate) fn verify(&mut self, bound: &[Bound<'_>], bindings: &[u32]) -> Result<()> {
        let bytes = self.readback.mapped()?;
        let pattern = GUARD_WORD.to_le_bytes();
        for (k, b) in bound.iter().enumerate().filter(|(_, b)| b.raw.guard > 0) {
            for side in 0..2 {
                let lo = (2 * k + side) * GUARD_BYTES as usize;
                let guard = &bytes[lo..lo + b.raw.guard as usize];
                let changed: Vec<usize> =
                    guard.iter().enumerate().filter(|(i, v)| **v != pattern[i % 4]).map(|(i, _)| i).collect();
                // The changed byte nearest the data: the last one before it, the first one after.
                let offset = match (side, changed.first(), changed.last()) {
                    (_, None, _) | (_, _, None) => continue,
                    (0, _, Some(&last)) => last as i64 - b.raw.guard as i64,
                    (_, Some(&first), _) => (b.used.next_multiple_of(4) + first as u64) as i64,
                };
                return Err(Error::OutOfBounds {
                    binding: bindings.get(k).copied(),
                    offset,
                    size: b.used,
                    access: Access::Write,
                    check: BoundsCheck::Guard { changed: changed.len() as u64, guard: b.raw.guard },
                });
            }
        }
        Ok(())
    }
}

/// The out-of-bounds finding of GPU-assisted validation among `messages`, if
/// any: removed from them (it becomes the error) with any further ones of the
/// same dispatch.
pub(crate) fn gpu_assisted_finding(
    messages: &mut Vec<ValidationMessage>,
    words: &[u32],
    bound: &[Bound<'_>],
    bindings: &[u32],
) -> Result<()> {
    let is_finding = |m: &ValidationMessage| m.message.contains("access out of bounds. Descriptor size is");
    let Some(first) = messages.iter().position(is_finding) else { return Ok(()) };
    let text = messages[first].message.clone();
    messages.retain(|m| !is_finding(m));
    let size = number_after(&text, "Descriptor size is ");
    let highest = number_after(&text, "highest byte accessed was ");
    let traced = number_after(&text, "Shader Instruction Index = ").and_then(|i| trace(words, i as usize));
    let (binding, access) = match traced {
        Some((binding, access)) => (Some(binding), access),
        // Not traced: the binding whose descriptor range the layer names, if only one has it.
        None => {
            let mut same = bound.iter().zip(bindings).filter(|(b, _)| Some(b.descriptor().1) == size);
            match (same.next(), same.next()) {
                (Some((_, &binding)), None) => (Some(binding), Access::Unknown),
                _ => (None, Access::Unknown),
            }
        }
    };
    let used = binding.and_then(|n| bindings.iter().position(|&b| b == n)).map_or(0, |k| bound[k].used);
    // The layer computes the offset in 32 bits: one "above" 2^31 is before the start. A
    // message without it (another layer version) still fails the module, at the descriptor's end.
    let offset = match highest.or(size) {
        Some(h) if (1 << 31..1 << 32).contains(&h) => h as i64 - (1 << 32),
        Some(h) => i64::try_from(h).unwrap_or(i64::MAX),
        None => 0,
    };
    Err(Error::OutOfBounds { binding, offset, size: used, access, check: BoundsCheck::GpuAssisted })
}

/// The decimal number right after `label` in `text`.
fn number_after(text: &str, label: &str) -> Option<u64> {
    let rest = &text[text.find(label)? + label.len()..];
    let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
    digits.parse().ok()
}

/// The binding and kind of access of instruction `index` (0 = the first after
/// the header) of SPIR-V `words`: its pointer operand followed through access
/// chains to a variable with a `Binding` decoration.
pub(crate) fn trace(words: &[u32], index: usize) -> Option<(u32, Access)> {
    const DECORATE: u32 = 71;
    const BINDING: u32 = 33;
    const ACCESS_CHAINS: [u32; 4] = [65, 66, 67, 4424]; // OpAccessChain, OpInBounds.., OpPtr.., OpInBoundsPtr..
    const LOAD: u32 = 61;
    const STORE: u32 = 62;
    const COPY_MEMORY: u32 = 63;
    const ATOMIC_STORE: u32 = 228;
    let mut instructions = Vec::new();
    let mut at = 5;
    while at < words.len() {
        let count = (words[at] >> 16) as usize;
        if count == 0 || at + count > words.len() {
            return None;
        }
        instructions.push(&words[at..at + count]);
        at += count;
    }
    let (op, operands) = instructions.get(index).map(|w| (w[0] & 0xffff, &w[1..]))?;
    let (pointer, access) = match op {
        LOAD => (*operands.get(2)?, Access::Read),
        STORE => (*operands.first()?, Access::Write),
        COPY_MEMORY => (*operands.first()?, Access::Write),
        ATOMIC_STORE => (*operands.first()?, Access::Unknown),
        // The other atomics (OpAtomicLoad .. OpAtomicXor): result type, result, pointer.
        227 | 229..=242 => (*operands.get(2)?, Access::Unknown),
        _ => return None,
    };
    let binding_of = |id: u32| {
        instructions
            .iter()
            .find_map(|w| (w[0] & 0xffff == DECORATE && w.len() >= 4 && w[1] == id && w[2] == BINDING).then(|| w[3]))
    };
    let mut id = pointer;
    // Each step goes to an access chain's base; a module has fewer chains than words.
    for _ in 0..words.len() {
        if let Some(b) = binding_of(id) {
            return Some((b, access));
        }
        let chain =
            instructions.iter().find(|w| ACCESS_CHAINS.contains(&(w[0] & 0xffff)) && w.len() >= 4 && w[2] == id)?;
        id = chain[3];
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A hand-assembled module: `%10` = variable decorated `Binding 1`,
    /// `%11` = an access chain into it, then a store through `%11` and a load.
    fn module() -> Vec<u32> {
        let mut w = vec![0x0723_0203, 0x0001_0000, 0, 20, 0];
        let mut inst = |op: u32, operands: &[u32]| {
            w.push(((operands.len() as u32 + 1) << 16) | op);
            w.extend_from_slice(operands);
        };
        inst(71, &[10, 33, 1]); // 0: OpDecorate %10 Binding 1
        inst(71, &[10, 34, 0]); // 1: OpDecorate %10 DescriptorSet 0
        inst(65, &[5, 11, 10, 3, 4]); // 2: %11 = OpAccessChain %5 %10 %3 %4
        inst(62, &[11, 7]); // 3: OpStore %11 %7
        inst(61, &[6, 12, 11]); // 4: %12 = OpLoad %6 %11
        inst(61, &[6, 13, 9]); // 5: %13 = OpLoad %6 %9 (a pointer not from a binding)
        w
    }

    #[test]
    fn an_instruction_is_traced_to_its_binding() {
        let w = module();
        assert_eq!(trace(&w, 3), Some((1, Access::Write)));
        assert_eq!(trace(&w, 4), Some((1, Access::Read)));
        assert_eq!(trace(&w, 5), None, "no binding");
        assert_eq!(trace(&w, 0), None, "not an access");
        assert_eq!(trace(&w, 99), None, "no such instruction");
        assert_eq!(trace(&w[..w.len() - 1], 0), None, "truncated module");
    }

    #[test]
    fn numbers_are_read_after_their_label() {
        let t = "Descriptor size is 6424 and highest byte accessed was 16783643 Command buffer";
        assert_eq!(number_after(t, "Descriptor size is "), Some(6424));
        assert_eq!(number_after(t, "highest byte accessed was "), Some(16_783_643));
        assert_eq!(number_after(t, "Shader Instruction Index = "), None);
    }

    #[test]
    fn a_layer_message_becomes_an_error_naming_binding_and_offset() {
        let message = |text: &str| ValidationMessage {
            severity: crate::Severity::Error,
            id_name: "VUID-vkCmdDispatch-None-02706".into(),
            message: text.into(),
        };
        let other = ValidationMessage { message: "something else".into(), ..message("") };
        let finding = "Descriptor index 0 access out of bounds. Descriptor size is 6424 and highest byte accessed \
                       was 4294967043 Command buffer (0x1). Shader Instruction Index = 3.  Stage = Compute.";
        let mut messages = vec![other.clone(), message(finding), message(finding)];
        let err = gpu_assisted_finding(&mut messages, &module(), &[], &[]).unwrap_err();
        assert_eq!(messages, vec![other], "findings removed, the rest kept");
        match err {
            Error::OutOfBounds { binding, offset, access, check, .. } => {
                assert_eq!((binding, offset, access, check), (Some(1), -253, Access::Write, BoundsCheck::GpuAssisted));
            }
            e => panic!("{e}"),
        }
        assert!(gpu_assisted_finding(&mut messages, &module(), &[], &[]).is_ok());
    }
}
