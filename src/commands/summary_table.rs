//! The human-readable form of a metric summary.

use std::io::{self, Write};

use vswarm_metrics::SwarmSummary;

/// Writes one line per metric: name, mean and standard deviation.
pub fn write_table(out: &mut impl Write, s: &SwarmSummary, overlap_name: &str) -> io::Result<()> {
    for (name, stat) in [
        ("polarization", s.polarization),
        ("mean distance", s.mean_distance),
        (overlap_name, s.overlap_percent),
        ("circularity", s.circularity),
        ("largest cluster", s.largest_cluster),
        ("stand-off (%)", s.stand_off_percent),
    ] {
        writeln!(out, "  {name:<28} {:>10.4} +- {:.4}", stat.mean, stat.std)?;
    }
    Ok(())
}
