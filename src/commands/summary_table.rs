//! The human-readable form of a metric summary.

use std::io::{self, Write};

use vswarm_metrics::{Metric, SwarmSummary};

/// Writes one line per metric: its label, mean and standard deviation.
pub fn write_table(out: &mut impl Write, s: &SwarmSummary) -> io::Result<()> {
    for &metric in Metric::ALL {
        let stat = metric.of(s);
        writeln!(
            out,
            "  {:<28} {:>10.4} +- {:.4}",
            metric.label(),
            stat.mean,
            stat.std
        )?;
    }
    Ok(())
}
