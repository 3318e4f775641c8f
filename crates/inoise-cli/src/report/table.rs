//! The conformance table on standard output: one row per module, the mismatches, and the
//! closing `N passed, M failed` line.

use super::{Row, Verdict, counts};
use std::time::Duration;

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
        writeln!(out, "(* wall time: no timestamp queries, on this device or through this API)")?;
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
