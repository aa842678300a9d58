//! `vswarm-twin export`: a recording's samples as CSV or Parquet tables, one row per robot per
//! sample, with the run's metadata beside them.

use std::collections::BTreeMap;
use std::path::PathBuf;

use clap::{Args, ValueEnum};
use serde::Serialize;
use vswarm_output::{refuse_existing, write_atomically};
use vswarm_record::{Recording, TABLE_NAMES, tables};

use crate::error::CliError;

/// Options of `export`.
#[derive(Debug, Args)]
pub struct ExportArgs {
    /// The recording (MCAP) of a `run` or `sil` (a killed run's PATH.partial too).
    pub recording: PathBuf,

    /// Table format.
    #[arg(long, value_enum, default_value = "csv")]
    pub format: TableFormat,

    /// Directory for the tables (poses, status, vision, detections) and run.json; created if
    /// missing.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,

    /// Replace tables already in DIR.
    #[arg(long)]
    pub force: bool,
}

/// The file format of exported tables.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum TableFormat {
    /// Comma-separated text with a header row; NaN for a missing number, empty for no text.
    Csv,
    /// Apache Parquet, one row group per table, nulls for no text.
    Parquet,
}

impl TableFormat {
    fn extension(self) -> &'static str {
        match self {
            TableFormat::Csv => "csv",
            TableFormat::Parquet => "parquet",
        }
    }
}

/// The run's metadata records, written beside the tables.
#[derive(Serialize)]
struct RunJson<'a> {
    recording: String,
    metadata: &'a BTreeMap<String, String>,
    run_end: &'a BTreeMap<String, String>,
    /// For a recording of a run that did not finish: the last time read, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    partial_until_s: Option<f64>,
}

pub fn run(args: &ExportArgs) -> Result<(), CliError> {
    let recording = Recording::read(&args.recording)?;
    std::fs::create_dir_all(&args.out).map_err(|e| {
        CliError::bad_input(format!(
            "export --out {}: cannot create the directory: {e}",
            args.out.display()
        ))
    })?;
    let extension = args.format.extension();
    let path_of = |name: &str| args.out.join(format!("{name}.{extension}"));
    let run_json = args.out.join("run.json");
    let meta = RunJson {
        recording: args.recording.display().to_string(),
        metadata: &recording.metadata,
        run_end: &recording.run_end,
        partial_until_s: recording.partial.as_ref().and_then(|p| p.last_time_s),
    };
    let meta_text =
        serde_json::to_string_pretty(&meta).map_err(|e| CliError::failed(e.to_string()))? + "\n";
    if !args.force {
        for path in TABLE_NAMES.iter().map(|name| path_of(name)) {
            refuse_existing(&path).map_err(CliError::bad_input)?;
        }
        // The other format's export of the same recording left the same run.json.
        if std::fs::read(&run_json).is_ok_and(|old| old != meta_text.as_bytes()) {
            refuse_existing(&run_json).map_err(CliError::bad_input)?;
        }
    }
    for (name, table) in tables(&recording) {
        let path = path_of(name);
        match args.format {
            TableFormat::Csv => table.write_csv(&path),
            TableFormat::Parquet => table.write_parquet(&path, name),
        }
        .map_err(CliError::failed)?;
        println!("{}: {} rows", path.display(), table.rows());
    }
    write_atomically(&run_json, meta_text.as_bytes()).map_err(CliError::failed)?;
    println!("{}: the run's metadata", run_json.display());
    if let Some(until) = meta.partial_until_s {
        eprintln!(
            "note: {} is a partial recording; the tables end at t = {until:.3} s",
            args.recording.display()
        );
    }
    Ok(())
}
