//! The study's tables: one row per run (`results.csv`, `results.parquet`) and one per cell with
//! mean and standard deviation over the repetitions (`aggregate.csv`).

use std::path::Path;

use vswarm_faults::FaultKind;
use vswarm_metrics::{Metric, Stat, SwarmSummary};
pub use vswarm_output::{Column, Table, read_csv};

use crate::stats::mean_and_sd;
use crate::store::{RunFaults, RunRow, Unfiltered};
use crate::study::{Study, value_text};

/// The fault columns of a run (NaN without faults recorded): how many, in how many robots, the
/// share of robot-time in any fault, and the share in each kind (`<kind>_share`).
type FaultColumn = (String, Box<dyn Fn(&RunFaults) -> f64>);

fn fault_columns() -> Vec<FaultColumn> {
    let mut columns: Vec<FaultColumn> = vec![
        ("fault_count".into(), Box::new(|f| f.count as f64)),
        ("fault_robots".into(), Box::new(|f| f.robots as f64)),
        ("fault_share".into(), Box::new(|f| f.share)),
    ];
    for kind in FaultKind::ALL {
        columns.push((
            format!("{}_share", kind.name().replace('-', "_")),
            Box::new(move |f| f.share_of(kind)),
        ));
    }
    columns
}

/// The runs' table: parameters, repetition, seed, each metric's time mean and time standard
/// deviation within the run, the samples summarised, the twin's P and samples before the
/// wall-avoidance filter (NaN for the idealised model), and the faults.
pub fn results(study: &Study, rows: &[RunRow]) -> Table {
    let mut columns = parameter_columns(study, rows.iter().map(|r| &r.values));
    columns.push((
        "repetition".into(),
        Column::Counts(rows.iter().map(|r| u64::from(r.repetition)).collect()),
    ));
    columns.push((
        "seed".into(),
        Column::Counts(rows.iter().map(|r| r.seed).collect()),
    ));
    for &metric in Metric::ALL {
        let of = |f: fn(&Stat) -> f64| {
            rows.iter()
                .map(|r| r.summary.as_ref().map_or(f64::NAN, |s| f(&metric.of(s))))
                .collect()
        };
        columns.push((metric.to_string(), Column::Numbers(of(|s| s.mean))));
        columns.push((format!("{metric}_time_std"), Column::Numbers(of(|s| s.std))));
    }
    columns.push((
        "samples".into(),
        Column::Counts(rows.iter().map(|r| r.samples as u64).collect()),
    ));
    let unfiltered = |f: fn(&Unfiltered) -> f64| {
        rows.iter()
            .map(|r| r.unfiltered.as_ref().map_or(f64::NAN, f))
            .collect()
    };
    columns.push((
        "polarization_unfiltered".into(),
        Column::Numbers(unfiltered(|u| u.polarization)),
    ));
    columns.push((
        "samples_unfiltered".into(),
        Column::Numbers(unfiltered(|u| u.samples as f64)),
    ));
    for (name, value) in fault_columns() {
        let values = rows
            .iter()
            .map(|r| r.faults.as_ref().map_or(f64::NAN, &value))
            .collect();
        columns.push((name, Column::Numbers(values)));
    }
    Table { columns }
}

/// The cells' table: parameters, the number of runs with a summary, and each metric's mean
/// and sample standard deviation over those runs (NaN below two).
pub fn aggregate(study: &Study, rows: &[RunRow]) -> Table {
    let mut cells: Vec<(&RunRow, Vec<&RunRow>)> = Vec::new();
    for row in rows {
        match cells
            .iter_mut()
            .find(|(first, _)| first.values == row.values)
        {
            Some((_, members)) => members.push(row),
            None => cells.push((row, vec![row])),
        }
    }
    let mut columns = parameter_columns(study, cells.iter().map(|(first, _)| &first.values));
    let summaries: Vec<Vec<&SwarmSummary>> = cells
        .iter()
        .map(|(_, members)| members.iter().filter_map(|r| r.summary.as_ref()).collect())
        .collect();
    columns.push((
        "runs".into(),
        Column::Counts(summaries.iter().map(|s| s.len() as u64).collect()),
    ));
    for &metric in Metric::ALL {
        let (means, stds): (Vec<f64>, Vec<f64>) = summaries
            .iter()
            .map(|runs| mean_and_sd(runs.iter().map(|s| metric.of(s).mean)))
            .unzip();
        columns.push((format!("{metric}_mean"), Column::Numbers(means)));
        columns.push((format!("{metric}_std"), Column::Numbers(stds)));
    }
    for (name, value) in fault_columns() {
        let (means, stds): (Vec<f64>, Vec<f64>) = cells
            .iter()
            .map(|(_, members)| {
                mean_and_sd(members.iter().filter_map(|r| r.faults.as_ref().map(&value)))
            })
            .unzip();
        columns.push((format!("{name}_mean"), Column::Numbers(means)));
        columns.push((format!("{name}_std"), Column::Numbers(stds)));
    }
    Table { columns }
}

/// Writes `text` to `path` whole, or not at all.
pub(crate) fn write_atomically(path: &Path, text: &str) -> Result<(), String> {
    vswarm_output::write_atomically(path, text.as_bytes())
}

/// Swept parameters and screened factors (from each row) then fixed ones (the same in every row).
fn parameter_columns<'a>(
    study: &Study,
    rows: impl Iterator<Item = &'a std::collections::BTreeMap<String, String>> + Clone,
) -> Vec<(String, Column)> {
    // A screen's factors follow the swept parameters, empty where a run has them at their default.
    let factors = study
        .screen
        .iter()
        .flat_map(|s| s.factors.iter().map(|(n, _)| n));
    let mut columns: Vec<(String, Column)> = study
        .swept
        .iter()
        .map(|(name, _)| name)
        .chain(factors)
        .map(|name| {
            let texts = rows
                .clone()
                .map(|values| values.get(name).cloned().unwrap_or_default())
                .collect();
            (name.clone(), Column::of_texts(texts))
        })
        .collect();
    let n = rows.count();
    for (name, value) in &study.fixed {
        columns.push((name.clone(), Column::of_texts(vec![value_text(value); n])));
    }
    columns
}

/// Writes `results.csv`, `results.parquet` and `aggregate.csv` into `dir`.
pub fn write_tables(study: &Study, rows: &[RunRow], dir: &Path) -> Result<(), String> {
    let results = results(study, rows);
    results.write_csv(&dir.join("results.csv"))?;
    results.write_parquet(&dir.join("results.parquet"), "results")?;
    aggregate(study, rows).write_csv(&dir.join("aggregate.csv"))
}
