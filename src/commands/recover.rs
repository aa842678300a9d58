//! `vswarm-twin recover`: a killed run's partial recording rewritten as a whole MCAP file.

use std::path::PathBuf;

use clap::Args;

use crate::error::CliError;

/// The options of `recover`.
#[derive(Debug, Args)]
pub struct RecoverArgs {
    /// The partial recording (for example run.mcap.partial).
    pub recording: PathBuf,

    /// Where the whole recording is written.
    #[arg(long, value_name = "PATH")]
    pub out: PathBuf,

    /// Replace an existing file at --out.
    #[arg(long)]
    pub force: bool,
}

pub fn run(args: &RecoverArgs) -> Result<(), CliError> {
    let recovery = vswarm_record::recover(&args.recording, &args.out, args.force)?;
    let end = &recovery.end;
    let until = end
        .last_time_s
        .map_or("no message".to_string(), |t| format!("t = {t:.3} s"));
    let how = match (&end.stopped_by, end.complete) {
        (_, true) => "the file was already whole".to_string(),
        (Some(reason), false) => format!("the rest is cut off ({reason})"),
        (None, false) => "the file ends there".to_string(),
    };
    println!(
        "recovered {} messages on {} topics, up to {until}, into {}; {how}",
        end.messages,
        recovery.topics.len(),
        args.out.display()
    );
    Ok(())
}
