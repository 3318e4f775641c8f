//! Comparison of device results with the reference, reported the way conformance
//! suites (Amber, VkRunner, the CTS) do: on a mismatch the index, the input, both
//! values in decimal and hex bits and the ULP distance; one summary row per module.

use std::fmt;
use std::time::Duration;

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
#[derive(Clone, Debug)]
pub struct Mismatch {
    /// Index of the point in the module's point list.
    pub index: u64,
    /// The input, as text.
    pub input: String,
    /// Which output component (0 = value, 1..=3 = gradient).
    pub component: usize,
    /// What the device computed.
    pub got: f32,
    /// What the Rust f32 mirror computes.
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
#[derive(Clone, Debug, Default)]
pub struct Tally {
    /// Values compared.
    pub values: u64,
    /// Values bit-identical to the f32 mirror.
    pub exact: u64,
    /// Largest ULP distance to the f32 mirror.
    pub max_ulp: u64,
    /// Largest |device - f64 reference|.
    pub max_err_f64: f64,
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
        self.values += 1;
        let err = (got as f64 - reference).abs();
        if err > self.max_err_f64 || err.is_nan() {
            self.max_err_f64 = if err.is_nan() { f64::INFINITY } else { err };
        }
        if same(got, want) {
            self.exact += 1;
            return;
        }
        self.max_ulp = self.max_ulp.max(ulp_distance(got, want));
        if self.mismatches.len() < Self::KEEP {
            self.mismatches.push(Mismatch { index, input: input(), component, got, want });
        }
    }

    /// Every value bit-identical.
    pub fn passed(&self) -> bool {
        self.exact == self.values
    }
}

/// One row of the conformance table.
#[derive(Clone, Debug)]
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
    /// Validation messages collected while the module ran.
    pub validation_messages: usize,
}

impl Row {
    /// Bit-exact and no validation message.
    pub fn passed(&self) -> bool {
        self.tally.passed() && self.validation_messages == 0
    }
}

/// Prints the table, the mismatches and the closing `N passed, M failed` line.
pub fn print_table(rows: &[Row], out: &mut impl std::io::Write) -> std::io::Result<()> {
    let w = rows.iter().map(|r| r.module.len()).max().unwrap_or(6).max(6);
    writeln!(
        out,
        "{:<w$}  {:>9}  {:>9}  {:>7}  {:>13}  {:>10}  result",
        "module", "points", "exact", "max ULP", "max |err| f64", "time"
    )?;
    for r in rows {
        let t = &r.tally;
        let time = format!("{:.1} ms{}", r.time.as_secs_f64() * 1e3, if r.gpu_time { "" } else { "*" });
        let verdict = match (t.passed(), r.validation_messages) {
            (true, 0) => "pass".to_string(),
            (true, n) => format!("FAIL ({n} validation messages)"),
            (false, _) => "FAIL".to_string(),
        };
        writeln!(
            out,
            "{:<w$}  {:>9}  {:>9}  {:>7}  {:>13.3e}  {:>10}  {verdict}",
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
            r.tally.values - r.tally.exact,
            r.tally.values,
            r.tally.mismatches.len()
        )?;
        for m in &r.tally.mismatches {
            writeln!(out, "  {m}")?;
        }
    }
    let passed = rows.iter().filter(|r| r.passed()).count();
    writeln!(out, "\n{} passed, {} failed", passed, rows.len() - passed)
}

/// The table as JSON, with the device it ran on.
pub fn to_json(device: &inoise_vk::DeviceInfo, rows: &[Row]) -> serde_json::Value {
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
        "device": { "name": device.name, "type": device.device_type, "driver": device.driver_name,
                    "driver_info": device.driver_info, "api_version": device.api_version },
        "modules": modules,
        "passed": rows.iter().filter(|r| r.passed()).count(),
        "failed": rows.iter().filter(|r| !r.passed()).count(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let row = |name: &str, tally: Tally| Row {
            module: name.into(),
            points: 1,
            tally,
            time: Duration::from_millis(2),
            gpu_time: true,
            validation_messages: 0,
        };
        let mut out = Vec::new();
        print_table(&[row("good", ok), row("bad", bad)], &mut out).unwrap();
        let s = String::from_utf8(out).unwrap();
        assert!(s.trim_end().ends_with("1 passed, 1 failed"), "{s}");
        assert!(s.contains("#3 d/dx at p"), "{s}");
    }
}
