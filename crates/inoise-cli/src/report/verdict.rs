//! A module's verdict, as the Vulkan CTS reports one (pass, not supported, fail, not
//! checked; the run goes on either way), the row it is read from, and the classification
//! of the errors that decide between them (a device limit is `not supported`, an access
//! outside a buffer is a failure with where it was).

use crate::conformance::Tally;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::time::Duration;

/// A module's verdict, as the Vulkan CTS reports: pass, not supported (with the reason),
/// fail, or not checked when the environment stopped the run (the CTS's resource error);
/// the run goes on either way.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Every value matched; `flushed` points needed the flush-to-zero mirror.
    Pass {
        /// Points that matched only the flushing mirror.
        flushed: u64,
        /// Values accepted within the contracted tolerance.
        within: u64,
        /// Why bounds were checked by guard regions only, where they were (reads and
        /// accesses farther than a guard from a buffer were then not checked).
        guards_only: Option<String>,
        /// What a pass means where the language cannot forbid contraction (WGSL, GLSL below
        /// 4.00 / ES 3.20): this device did not contract on these points ([`Row::caveat`]).
        caveat: Option<String>,
    },
    /// The device lacks what the module needs (a limit or feature); nothing was compared.
    NotSupported(String),
    /// Every value matched, but the module is not certified: float operations lack
    /// `NoContraction` (a device that contracts may differ), or a loop is not proven to end
    /// (CPU drivers stop such loops, a GPU may hang). Each reason, in that order.
    NotCertifiable(Vec<String>),
    /// Values differ, the layer reported messages, or the run failed.
    Fail(String),
    /// The environment stopped the check before it could conclude (the process ran out of
    /// address space, say): nothing is said about the module.
    NotChecked(String),
}

impl Verdict {
    /// Whether the verdict counts as a failure (exit status 1).
    pub fn failed(&self) -> bool {
        matches!(self, Verdict::Fail(_) | Verdict::NotCertifiable(_))
    }
}

impl fmt::Display for Verdict {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Verdict::Pass { flushed, within, guards_only, caveat } => {
                let mut notes = Vec::new();
                if let Some(caveat) = caveat {
                    notes.push(caveat.clone());
                }
                if let Some(why) = guards_only {
                    notes.push(format!(
                        "bounds checked by guard regions only, {why}: reads and accesses farther than {} KiB \
                         outside a buffer not checked",
                        inoise_vk::GUARD_BYTES >> 10
                    ));
                }
                if *flushed > 0 {
                    notes.push(format!("flushes subnormals: {flushed} points"));
                }
                if *within > 0 {
                    notes.push(format!("within the contracted bound: {within} values"));
                }
                if notes.is_empty() { write!(f, "pass") } else { write!(f, "pass ({})", notes.join("; ")) }
            }
            Verdict::NotSupported(why) => write!(f, "not supported ({why})"),
            Verdict::NotCertifiable(why) => write!(f, "not certifiable: {}", why.join("; ")),
            Verdict::Fail(why) if why.is_empty() => write!(f, "FAIL"),
            Verdict::Fail(why) => write!(f, "FAIL ({why})"),
            Verdict::NotChecked(why) => write!(f, "not checked ({why})"),
        }
    }
}

/// One row of the conformance table.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Row {
    /// Module name.
    pub module: String,
    /// Points evaluated.
    pub points: u64,
    /// The comparison.
    pub tally: Tally,
    /// Device time (timestamp queries) if available, else wall time.
    pub time: Duration,
    /// Whether `time` comes from timestamp queries.
    pub gpu_time: bool,
    /// Wall time of the run under GPU-assisted validation (its pipelines' compilation
    /// included), zero where it did not run.
    pub gpu_assisted_time: Duration,
    /// Validation messages collected while the module ran.
    pub validation_messages: usize,
    /// Float operations without `NoContraction` (the contraction audit; 0: certifiable).
    pub uncontracted: usize,
    /// The loops not proven to end (the loop audit), one line each.
    pub unproven_loops: Vec<String>,
    /// Why the module could not run on this device, if it could not.
    pub not_supported: Option<String>,
    /// The error that stopped the run, if one did.
    pub error: Option<String>,
    /// Why the environment stopped the check, if it did ([`Verdict::NotChecked`]).
    pub not_checked: Option<String>,
    /// How accesses outside the module's buffers were checked.
    pub bounds: Bounds,
    /// The access outside a buffer that failed the module, if one did.
    pub out_of_bounds: Option<OutOfBounds>,
    /// What a pass means for this row where it is less than a certificate of the bits on
    /// every run (the language has no `precise`): shown with the verdict.
    #[serde(default)]
    pub caveat: Option<String>,
}

/// How a row's accesses outside its buffers were checked (docs/CONFORMANCE.md, "Bounds").
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Bounds {
    /// Guard regions on every dispatch of the run, and GPU-assisted validation on a run of
    /// `points` points.
    GuardsAndGpuAssisted {
        /// Points of the GPU-assisted run.
        points: u64,
    },
    /// Guard regions only, for the reason given.
    GuardsOnly(String),
    /// What the API itself guarantees (WebGPU's and GL's robust buffer access): the harness
    /// adds no check of its own.
    ByApi(String),
}

impl fmt::Display for Bounds {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Bounds::GuardsAndGpuAssisted { points } => {
                write!(f, "guard regions, and GPU-assisted validation on {points} points")
            }
            Bounds::GuardsOnly(why) => write!(f, "guard regions only ({why})"),
            Bounds::ByApi(what) => write!(f, "by the API ({what})"),
        }
    }
}

/// An access outside a buffer, as [`inoise_vk::Error::OutOfBounds`] reports it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct OutOfBounds {
    /// The binding, where the access was traced to one.
    pub binding: Option<u32>,
    /// Byte offset from the start of the binding's data (negative: before it).
    pub offset: i64,
    /// `read`, `write` or `unknown`.
    pub access: String,
    /// `guard` or `gpu-assisted validation`.
    pub found_by: String,
}

impl OutOfBounds {
    /// The out-of-bounds error in `e`'s chain, if there is one.
    pub fn find(e: &anyhow::Error) -> Option<OutOfBounds> {
        e.chain().filter_map(|c| c.downcast_ref::<inoise_vk::Error>()).find_map(|v| match v {
            inoise_vk::Error::OutOfBounds { binding, offset, access, check, .. } => Some(OutOfBounds {
                binding: *binding,
                offset: *offset,
                access: match access {
                    inoise_vk::Access::Read => "read",
                    inoise_vk::Access::Write => "write",
                    _ => "unknown",
                }
                .into(),
                found_by: match check {
                    inoise_vk::BoundsCheck::Guard { .. } => "guard",
                    _ => "gpu-assisted validation",
                }
                .into(),
            }),
            _ => None,
        })
    }
}

impl Row {
    /// A row for a module that did not run because the device lacks what it needs.
    pub fn not_supported(module: &str, why: String) -> Row {
        Row { not_supported: Some(why), ..Row::empty(module) }
    }

    /// A row for a module whose run failed with `error`.
    pub fn failed(module: &str, error: String) -> Row {
        Row { error: Some(error), ..Row::empty(module) }
    }

    /// A row for a module whose check the environment stopped ([`Verdict::NotChecked`]).
    pub fn not_checked(module: &str, why: String) -> Row {
        Row { not_checked: Some(why), ..Row::empty(module) }
    }

    pub(crate) fn empty(module: &str) -> Row {
        Row {
            module: module.into(),
            points: 0,
            tally: Tally::default(),
            time: Duration::ZERO,
            gpu_time: true,
            gpu_assisted_time: Duration::ZERO,
            validation_messages: 0,
            uncontracted: 0,
            unproven_loops: Vec::new(),
            not_supported: None,
            error: None,
            not_checked: None,
            bounds: Bounds::GuardsOnly("not run".into()),
            out_of_bounds: None,
            caveat: None,
        }
    }

    /// The verdict.
    pub fn verdict(&self) -> Verdict {
        if let Some(why) = &self.not_checked {
            return Verdict::NotChecked(why.clone());
        }
        if let Some(why) = &self.not_supported {
            return Verdict::NotSupported(why.clone());
        }
        if let Some(e) = &self.error {
            return Verdict::Fail(e.clone());
        }
        let mut why = Vec::new();
        if !self.tally.passed() {
            why.push(format!("{} values differ", self.tally.mismatched()));
        }
        if self.validation_messages > 0 {
            why.push(format!("{} validation messages", self.validation_messages));
        }
        if !why.is_empty() {
            return Verdict::Fail(why.join(", "));
        }
        let mut uncertified = Vec::new();
        if self.uncontracted > 0 {
            uncertified.push(format!("{} float operations lack NoContraction", self.uncontracted));
        }
        uncertified.extend(self.unproven_loops.iter().cloned());
        if !uncertified.is_empty() {
            return Verdict::NotCertifiable(uncertified);
        }
        let guards_only = match &self.bounds {
            Bounds::GuardsOnly(why) => Some(why.clone()),
            Bounds::GuardsAndGpuAssisted { .. } | Bounds::ByApi(_) => None,
        };
        let caveat = self.caveat.clone();
        Verdict::Pass { flushed: self.tally.flushed_points, within: self.tally.within, guards_only, caveat }
    }

    /// Matched every value, no message, certifiable.
    pub fn passed(&self) -> bool {
        matches!(self.verdict(), Verdict::Pass { .. })
    }
}

/// How many rows ended in each verdict.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counts {
    /// Passed.
    pub passed: usize,
    /// Failed or not certifiable.
    pub failed: usize,
    /// Not supported by the device.
    pub not_supported: usize,
    /// Not checked: the environment stopped the check.
    pub not_checked: usize,
}

/// Rows passed, failed (fail or not certifiable), not supported and not checked.
pub fn counts(rows: &[Row]) -> Counts {
    let mut c = Counts::default();
    for v in rows.iter().map(Row::verdict) {
        match v {
            Verdict::Pass { .. } => c.passed += 1,
            Verdict::Fail(_) | Verdict::NotCertifiable(_) => c.failed += 1,
            Verdict::NotSupported(_) => c.not_supported += 1,
            Verdict::NotChecked(_) => c.not_checked += 1,
        }
    }
    c
}

/// The device limit behind a failed run, if that is why it failed: the module needs more
/// than the device has (workgroup size, workgroup memory, push constants, ...), so the
/// verdict is `not supported` rather than `fail`, and the other modules still run.
pub fn not_supported(e: &anyhow::Error) -> Option<&inoise_vk::Error> {
    e.chain()
        .filter_map(|c| c.downcast_ref::<inoise_vk::Error>())
        .find(|v| matches!(v, inoise_vk::Error::DeviceLimit { .. }))
}
