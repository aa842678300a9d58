//! `vswarm-twin conformance`: the onboard controller against the robots' reference vectors.

use std::io::Write;
use std::path::PathBuf;

use clap::Args;

use crate::error::CliError;

/// The options of `conformance`.
#[derive(Debug, Args)]
pub struct ConformanceArgs {
    /// Directory holding any of the reference files (e.g. ../shared/conformance).
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,

    /// Print the report as one JSON object.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &ConformanceArgs) -> Result<(), CliError> {
    let report = vswarm_conformance::run_dir(&args.dir)?;
    let mut out = std::io::stdout().lock();
    let written = if args.json {
        serde_json::to_writer(&mut out, &report)
            .map_err(std::io::Error::other)
            .and_then(|()| writeln!(out))
    } else {
        writeln!(out, "{report}")
    };
    written.map_err(|e| CliError::failed(format!("writing the report: {e}")))?;
    match report.failed {
        0 => Ok(()),
        n => Err(CliError::failed(format!(
            "{n} conformance case{} failed",
            if n == 1 { "" } else { "s" }
        ))),
    }
}
