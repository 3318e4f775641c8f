//! What a check reports: each module's [`Verdict`] and the [`Row`] it is read from
//! ([`verdict`]), the table on standard output ([`table`]) and the JSON ([`json`]). The
//! comparison they report on is [`crate::conformance`]'s.

pub mod json;
pub mod table;
pub mod verdict;

pub use json::{DeviceSummary, to_json};
pub use table::print_table;
pub use verdict::{Bounds, Counts, OutOfBounds, Row, Verdict, counts, not_supported};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::conformance::{Expected, Match, Mismatch, Tally, ulp_distance};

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

    #[test]
    fn a_device_limit_is_not_supported_and_other_errors_are_not() {
        let limit = inoise_vk::Error::DeviceLimit {
            limit: "maxComputeWorkGroupInvocations",
            what: "local_size x*y*z",
            requested: 128,
            max: 64,
        };
        let e = anyhow::Error::new(limit).context("module noise_hash_shared");
        assert!(matches!(not_supported(&e), Some(inoise_vk::Error::DeviceLimit { max: 64, .. })));
        assert!(not_supported(&anyhow::anyhow!("4 of 10 values differ")).is_none());
    }
}
