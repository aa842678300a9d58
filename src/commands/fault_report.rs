//! The behavioural faults of a run (`run`, `sil`, `analyze`) as text and as JSON fields.

use std::collections::BTreeMap;
use std::io::{self, Write};

use serde::Serialize;
use vswarm_faults::{Fault, FaultReport};

/// The faults' part of a `--json` report.
#[derive(Serialize)]
pub struct FaultsJson {
    pub faults: Vec<Fault>,
    /// Share of robot-time (status samples, whole run) in at least one fault, 0-1.
    pub fault_share: f64,
    /// The share in each kind.
    pub fault_share_by_kind: BTreeMap<String, f64>,
    pub robots_with_faults: usize,
    /// Seconds a condition must last to be a fault.
    pub fault_after_s: f64,
}

impl FaultsJson {
    pub fn of(report: &FaultReport, after_s: f64) -> Self {
        Self {
            faults: report.faults.clone(),
            fault_share: report.robot_time_share,
            fault_share_by_kind: report
                .share_by_kind
                .iter()
                .map(|(k, s)| (k.name().to_string(), *s))
                .collect(),
            robots_with_faults: report.robots_with_faults,
            fault_after_s: after_s,
        }
    }
}

/// The faults section of a text report: a count and share line, then each fault with its rule.
pub fn write_faults(out: &mut impl Write, report: &FaultsJson) -> io::Result<()> {
    let after_s = report.fault_after_s;
    if report.faults.is_empty() {
        return writeln!(out, "faults: none (conditions lasting {after_s} s or more)");
    }
    writeln!(
        out,
        "faults: {} in {} robot{}, {:.1} % of robot-time (conditions lasting {after_s} s or more):",
        report.faults.len(),
        report.robots_with_faults,
        if report.robots_with_faults == 1 {
            ""
        } else {
            "s"
        },
        100.0 * report.fault_share
    )?;
    for fault in &report.faults {
        writeln!(out, "  {}", fault.describe())?;
        writeln!(out, "    rule: {}", fault.rule)?;
    }
    Ok(())
}
