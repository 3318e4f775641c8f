//! Comparison of device results with the reference, reported the way conformance
//! suites (Amber, VkRunner, the CTS) do: on a mismatch the index, the input, both
//! values in decimal and hex bits and the ULP distance; one summary row per module.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::time::Duration;

/// An f32 kept as its bits in JSON (a NaN or an infinity is no JSON number), for the rows a
/// checking child process sends to `inoise check`.
mod f32_bits {
    use serde::{Deserialize, Deserializer, Serializer};
    pub fn serialize<S: Serializer>(v: &f32, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_u32(v.to_bits())
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f32, D::Error> {
        u32::deserialize(d).map(f32::from_bits)
    }
}

/// An f64 kept as its bits in JSON, as [`f32_bits`].
mod f64_bits {
    use serde::{Deserialize, Deserializer, Serializer};
    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_u64(v.to_bits())
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        u64::deserialize(d).map(f64::from_bits)
    }
}

/// Distance in units in the last place between two f32 values: the number of
/// representable floats between them. `+0` and `-0` are 0 apart; NaN against NaN is
/// 0, NaN against a number is `u64::MAX`.
pub fn ulp_distance(a: f32, b: f32) -> u64 {
    if a.is_nan() || b.is_nan() {
        return if a.is_nan() && b.is_nan() { 0 } else { u64::MAX };
    }
    // Map the sign-magnitude bit patterns onto a line where adjacent floats differ by 1.
    let key = |x: f32| -> i64 {
        let b = x.to_bits() as i64;
        if b & 0x8000_0000 != 0 { -(b & 0x7fff_ffff) } else { b }
    };
    (key(a) - key(b)).unsigned_abs()
}

/// Two f32 results are the same when their bits are, or when both are zeros (the sign
/// of a zero result is unspecified, `docs/SPEC.md` §9).
pub fn same(a: f32, b: f32) -> bool {
    a.to_bits() == b.to_bits() || (a == 0.0 && b == 0.0)
}

/// One value that differed.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Mismatch {
    /// Index of the point in the module's point list.
    pub index: u64,
    /// The input, as text.
    pub input: String,
    /// Which output component (0 = value, 1..=3 = gradient).
    pub component: usize,
    /// What the device computed.
    #[serde(with = "f32_bits")]
    pub got: f32,
    /// What the Rust f32 mirror computes.
    #[serde(with = "f32_bits")]
    pub want: f32,
}

impl fmt::Display for Mismatch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let what = ["value", "d/dx", "d/dy", "d/dz"].get(self.component).copied().unwrap_or("out");
        write!(
            f,
            "#{} {what} at {}: got {:e} (0x{:08x}), want {:e} (0x{:08x}), {} ULP",
            self.index,
            self.input,
            self.got,
            self.got.to_bits(),
            self.want,
            self.want.to_bits(),
            ulp_distance(self.got, self.want)
        )
    }
}

/// The comparison of one module's outputs with the reference.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Tally {
    /// Values compared.
    pub values: u64,
    /// Values bit-identical to the f32 mirror.
    pub exact: u64,
    /// Largest ULP distance to the f32 mirror.
    pub max_ulp: u64,
    /// Largest |device - f64 reference|.
    #[serde(with = "f64_bits")]
    pub max_err_f64: f64,
    /// Values that differ from the preserving mirror but equal the flush-to-zero mirror
    /// (a device may flush f32 subnormals: docs/SPEC.md).
    pub flushed: u64,
    /// Points with at least one such value.
    pub flushed_points: u64,
    /// Values that differ from both mirrors but lie within the stated tolerance (only with
    /// `--tolerance contracted`).
    pub within: u64,
    /// The first mismatches (at most [`Tally::KEEP`]).
    pub mismatches: Vec<Mismatch>,
}

impl Tally {
    /// How many mismatches are kept for the report.
    pub const KEEP: usize = 10;

    /// Adds one value: the device's, the f32 mirror's and the f64 reference's.
    pub fn add(
        &mut self,
        index: u64,
        component: usize,
        input: impl FnOnce() -> String,
        got: f32,
        want: f32,
        reference: f64,
    ) {
        self.compare(index, component, input, got, &Expected { want, flushed: None, within: 0.0, reference });
    }

    /// Compares one value with what is expected of it.
    pub fn compare(
        &mut self,
        index: u64,
        component: usize,
        input: impl FnOnce() -> String,
        got: f32,
        e: &Expected,
    ) -> Match {
        self.values += 1;
        let err = (got as f64 - e.reference).abs();
        if err > self.max_err_f64 || err.is_nan() {
            self.max_err_f64 = if err.is_nan() { f64::INFINITY } else { err };
        }
        if same(got, e.want) {
            self.exact += 1;
            return Match::Exact;
        }
        if e.flushed.is_some_and(|f| same(got, f)) {
            self.flushed += 1;
            return Match::Flushed;
        }
        if (got - e.want).abs() <= e.within {
            self.within += 1;
            return Match::Within;
        }
        self.max_ulp = self.max_ulp.max(ulp_distance(got, e.want));
        if self.mismatches.len() < Self::KEEP {
            self.mismatches.push(Mismatch { index, input: input(), component, got, want: e.want });
        }
        Match::Mismatch
    }

    /// Every value bit-identical to one of the accepted mirrors, or within the tolerance.
    pub fn passed(&self) -> bool {
        self.mismatched() == 0
    }

    /// Values that matched nothing accepted.
    pub fn mismatched(&self) -> u64 {
        self.values - self.exact - self.flushed - self.within
    }
}

/// What one output value is compared with.
#[derive(Clone, Copy, Debug)]
pub struct Expected {
    /// The f32 profile's value (the preserving mirror).
    pub want: f32,
    /// The flush-to-zero mirror's value, where a device may flush.
    pub flushed: Option<f32>,
    /// The largest |got - want| accepted besides the mirrors (0: bit for bit).
    pub within: f32,
    /// The f64 reference, for the record.
    pub reference: f64,
}

/// How a value compared.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Match {
    /// Bit-identical to the preserving mirror.
    Exact,
    /// Bit-identical to the flushing mirror only.
    Flushed,
    /// Within the tolerance.
    Within,
    /// None of these.
    Mismatch,
}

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
            Verdict::Pass { flushed, within, guards_only } => {
                let mut notes = Vec::new();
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
}

impl fmt::Display for Bounds {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Bounds::GuardsAndGpuAssisted { points } => {
                write!(f, "guard regions, and GPU-assisted validation on {points} points")
            }
            Bounds::GuardsOnly(why) => write!(f, "guard regions only ({why})"),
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

    fn empty(module: &str) -> Row {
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
            Bounds::GuardsAndGpuAssisted { .. } => None,
        };
        Verdict::Pass { flushed: self.tally.flushed_points, within: self.tally.within, guards_only }
    }

    /// Matched every value, no message, certifiable.
    pub fn passed(&self) -> bool {
        matches!(self.verdict(), Verdict::Pass { .. })
    }
}

/// Prints the table, the mismatches and the closing `N passed, M failed` line.
pub fn print_table(rows: &[Row], out: &mut impl std::io::Write) -> std::io::Result<()> {
    let w = rows.iter().map(|r| r.module.len()).max().unwrap_or(6).max(6);
    writeln!(
        out,
        "{:<w$}  {:>9}  {:>9}  {:>7}  {:>13}  {:>10}  {:>7}  result",
        "module", "points", "exact", "max ULP", "max |err| f64", "time", "GPU-AV"
    )?;
    for r in rows {
        let t = &r.tally;
        let time = format!("{:.1} ms{}", r.time.as_secs_f64() * 1e3, if r.gpu_time { "" } else { "*" });
        let av = match r.gpu_assisted_time {
            Duration::ZERO => "-".to_string(),
            d => format!("{:.1} s", d.as_secs_f64()),
        };
        let verdict = r.verdict();
        if let Verdict::NotSupported(_) | Verdict::NotChecked(_) = verdict {
            writeln!(
                out,
                "{:<w$}  {:>9}  {:>9}  {:>7}  {:>13}  {:>10}  {:>7}  {verdict}",
                r.module, "-", "-", "-", "-", "-", "-"
            )?;
            continue;
        }
        writeln!(
            out,
            "{:<w$}  {:>9}  {:>9}  {:>7}  {:>13.3e}  {:>10}  {av:>7}  {verdict}",
            r.module, r.points, t.exact, t.max_ulp, t.max_err_f64, time
        )?;
    }
    if rows.iter().any(|r| !r.gpu_time) {
        writeln!(out, "(* wall time: the device has no timestamp queries)")?;
    }
    for r in rows.iter().filter(|r| !r.tally.mismatches.is_empty()) {
        writeln!(
            out,
            "\n{}: {} of {} values differ; the first {}:",
            r.module,
            r.tally.mismatched(),
            r.tally.values,
            r.tally.mismatches.len()
        )?;
        for m in &r.tally.mismatches {
            writeln!(out, "  {m}")?;
        }
    }
    let c = counts(rows);
    let mut also = String::new();
    if c.not_supported > 0 {
        also += &format!(", {} not supported", c.not_supported);
    }
    if c.not_checked > 0 {
        also += &format!(", {} not checked", c.not_checked);
    }
    writeln!(out, "\n{} passed, {} failed{also}", c.passed, c.failed)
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

/// What a report says about the device: the line `check` prints and the fields of the JSON.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct DeviceSummary {
    /// `inoise_vk::DeviceInfo`'s one-line description.
    pub line: String,
    /// The device's name.
    pub name: String,
    /// `cpu`, `discrete-gpu`, ...
    pub device_type: String,
    /// The driver's name and its info string.
    pub driver: String,
    /// The driver's info string.
    pub driver_info: String,
    /// The Vulkan version it supports.
    pub api_version: String,
}

impl From<&inoise_vk::DeviceInfo> for DeviceSummary {
    fn from(d: &inoise_vk::DeviceInfo) -> Self {
        DeviceSummary {
            line: d.to_string(),
            name: d.name.clone(),
            device_type: d.device_type.clone(),
            driver: d.driver_name.clone(),
            driver_info: d.driver_info.clone(),
            api_version: d.api_version.clone(),
        }
    }
}

/// The table as JSON, with the device it ran on.
pub fn to_json(device: &DeviceSummary, rows: &[Row]) -> serde_json::Value {
    let modules: Vec<serde_json::Value> = rows
        .iter()
        .map(|r| {
            serde_json::json!({
                "module": r.module,
                "points": r.points,
                "values": r.tally.values,
                "exact": r.tally.exact,
                "max_ulp": r.tally.max_ulp,
                "max_err_f64": r.tally.max_err_f64,
                "time_ms": r.time.as_secs_f64() * 1e3,
                "timestamps": r.gpu_time,
                "validation_messages": r.validation_messages,
                "flushed_values": r.tally.flushed,
                "flushed_points": r.tally.flushed_points,
                "uncontracted_operations": r.uncontracted,
                "unproven_loops": r.unproven_loops,
                "gpu_assisted_seconds": r.gpu_assisted_time.as_secs_f64(),
                "verdict": r.verdict().to_string(),
                "bounds": r.bounds.to_string(),
                "out_of_bounds": r.out_of_bounds.as_ref().map(|o| serde_json::json!({
                    "binding": o.binding, "offset": o.offset, "access": o.access, "found_by": o.found_by,
                })),
                "passed": r.passed(),
                "mismatches": r.tally.mismatches.iter().map(|m| serde_json::json!({
                    "index": m.index, "input": m.input, "component": m.component,
                    "got": m.got, "got_bits": format!("0x{:08x}", m.got.to_bits()),
                    "want": m.want, "want_bits": format!("0x{:08x}", m.want.to_bits()),
                    "ulp": ulp_distance(m.got, m.want),
                })).collect::<Vec<_>>(),
            })
        })
        .collect();
    serde_json::json!({
        "device": { "name": device.name, "type": device.device_type, "driver": device.driver,
                    "driver_info": device.driver_info, "api_version": device.api_version },
        "modules": modules,
        "passed": counts(rows).passed,
        "failed": counts(rows).failed,
        "not_supported": counts(rows).not_supported,
        "not_checked": counts(rows).not_checked,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const FULL: Bounds = Bounds::GuardsAndGpuAssisted { points: 518 };

    #[test]
    fn a_pass_checked_by_guards_only_says_so() {
        let mut t = Tally::default();
        t.add(0, 0, String::new, 0.5, 0.5, 0.5);
        let row = Row { points: 1, tally: t, bounds: Bounds::GuardsOnly("--no-validation".into()), ..Row::empty("m") };
        assert!(row.passed());
        assert_eq!(
            row.verdict().to_string(),
            "pass (bounds checked by guard regions only, --no-validation: reads and accesses farther than 64 KiB \
             outside a buffer not checked)"
        );
        assert_eq!(Row { bounds: FULL, ..row }.verdict().to_string(), "pass");
    }

    #[test]
    fn ulp_distance_counts_representable_floats() {
        assert_eq!(ulp_distance(1.0, 1.0), 0);
        assert_eq!(ulp_distance(1.0, f32::from_bits(1.0f32.to_bits() + 1)), 1);
        assert_eq!(ulp_distance(0.0, -0.0), 0);
        assert_eq!(ulp_distance(f32::from_bits(1), -f32::from_bits(1)), 2);
        assert_eq!(ulp_distance(-1.0, f32::from_bits((-1.0f32).to_bits() + 3)), 3);
        assert_eq!(ulp_distance(f32::NAN, 1.0), u64::MAX);
        assert_eq!(ulp_distance(f32::NAN, f32::NAN), 0);
        // 1.0 and 2.0 are 2^23 floats apart.
        assert_eq!(ulp_distance(1.0, 2.0), 1 << 23);
    }

    #[test]
    fn a_mismatch_prints_both_values_in_decimal_and_hex() {
        let m =
            Mismatch { index: 7, input: "(1, 2, 3)".into(), component: 0, got: 1.0, want: f32::from_bits(0x3f80_0002) };
        let s = m.to_string();
        assert!(s.contains("#7 value at (1, 2, 3)"), "{s}");
        assert!(s.contains("0x3f800000") && s.contains("0x3f800002") && s.ends_with("2 ULP"), "{s}");
    }

    #[test]
    fn the_table_ends_with_the_count_line() {
        let mut ok = Tally::default();
        ok.add(0, 0, String::new, 0.5, 0.5, 0.5);
        let mut bad = Tally::default();
        bad.add(3, 1, || "p".into(), 0.5, 0.25, 0.25);
        let row = |name: &str, tally: Tally| Row { points: 1, tally, bounds: FULL, ..Row::empty(name) };
        let mut out = Vec::new();
        print_table(&[row("good", ok), row("bad", bad)], &mut out).unwrap();
        let s = String::from_utf8(out).unwrap();
        assert!(s.trim_end().ends_with("1 passed, 1 failed"), "{s}");
        assert!(s.contains("#3 d/dx at p"), "{s}");
    }

    #[test]
    fn a_tolerance_accepts_within_and_refuses_beyond() {
        let mut t = Tally::default();
        let e = |within| Expected { want: 0.5, flushed: None, within, reference: 0.5 };
        let near = 0.5 + 1e-6;
        assert_eq!(t.compare(0, 0, String::new, near, &e(0.0)), Match::Mismatch);
        assert_eq!(t.compare(1, 0, String::new, near, &e(1.2e-6)), Match::Within);
        assert_eq!(t.compare(2, 0, String::new, 0.5 + 2e-6, &e(1.2e-6)), Match::Mismatch);
        assert_eq!((t.within, t.mismatched()), (1, 2));
    }

    #[test]
    fn verdicts_follow_the_cts() {
        let mut flushed = Tally::default();
        let e = |want, reference| Expected { want, flushed: Some(0.0), within: 0.0, reference };
        assert_eq!(flushed.compare(0, 0, String::new, 0.5, &e(0.5, 0.5)), Match::Exact);
        assert_eq!(flushed.compare(1, 0, String::new, 0.0, &e(1e-40, 1e-40)), Match::Flushed);
        flushed.flushed_points = 1;
        let row = Row { points: 2, tally: flushed.clone(), bounds: FULL, ..Row::empty("m") };
        assert_eq!(row.verdict().to_string(), "pass (flushes subnormals: 1 points)");
        let audit = Row { points: 2, tally: flushed, uncontracted: 16, ..Row::empty("m") };
        assert_eq!(audit.verdict().to_string(), "not certifiable: 16 float operations lack NoContraction");
        let endless = Row { unproven_loops: vec!["a loop of f(vf3; has no exit".into()], ..audit.clone() };
        assert_eq!(
            endless.verdict().to_string(),
            "not certifiable: 16 float operations lack NoContraction; a loop of f(vf3; has no exit"
        );
        assert!(endless.verdict().failed());
        let stopped = Row::not_checked("m", "out of address space".into());
        assert!(!stopped.verdict().failed() && !stopped.passed());
        assert_eq!(counts(&[stopped]), Counts { not_checked: 1, ..Counts::default() });
        assert!(audit.verdict().failed());
        let unsupported = Row::not_supported("big", "local size 512 > 256".into());
        assert!(!unsupported.verdict().failed() && !unsupported.passed());
        let broken = Row::failed("lost", "device lost".into());
        let mut out = Vec::new();
        print_table(&[row, audit, unsupported, broken], &mut out).unwrap();
        let s = String::from_utf8(out).unwrap();
        assert!(s.contains("not supported (local size 512 > 256)") && s.contains("FAIL (device lost)"), "{s}");
        assert!(s.trim_end().ends_with("1 passed, 2 failed, 1 not supported"), "{s}");
    }
}
