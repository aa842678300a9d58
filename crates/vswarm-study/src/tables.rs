//! The study's tables: one row per run (`results.csv`, `results.parquet`) and one per cell with
//! mean and standard deviation over the repetitions (`aggregate.csv`).

use std::path::Path;
use std::sync::Arc;
use vswarm_output::AtomicFile;

use parquet::basic::{ConvertedType, Repetition, Type as PhysicalType};
use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;
use vswarm_faults::FaultKind;
use vswarm_metrics::{Stat, SwarmSummary};

use crate::store::{RunFaults, RunRow};
use crate::study::{Study, value_text};

/// One column of a table.
#[derive(Clone, Debug, PartialEq)]
pub enum Column {
    Numbers(Vec<f64>),
    Counts(Vec<u64>),
    Texts(Vec<String>),
}

impl Column {
    /// Cell `row` as text.
    pub fn cell(&self, row: usize) -> String {
        match self {
            Column::Numbers(v) => v[row].to_string(),
            Column::Counts(v) => v[row].to_string(),
            Column::Texts(v) => v[row].clone(),
        }
    }

    fn len(&self) -> usize {
        match self {
            Column::Numbers(v) => v.len(),
            Column::Counts(v) => v.len(),
            Column::Texts(v) => v.len(),
        }
    }

    /// Numbers if every text parses as one, else text.
    fn of_texts(texts: Vec<String>) -> Self {
        let numbers: Option<Vec<f64>> = texts.iter().map(|t| t.parse().ok()).collect();
        numbers.map_or(Column::Texts(texts), Column::Numbers)
    }
}

/// Named columns of equal length.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    pub columns: Vec<(String, Column)>,
}

/// The metrics in table order, with their column stem.
pub const METRICS: [&str; 6] = [
    "polarization",
    "mean_distance",
    "overlap_percent",
    "circularity",
    "largest_cluster",
    "stand_off_percent",
];

fn stats(summary: &SwarmSummary) -> [Stat; 6] {
    [
        summary.polarization,
        summary.mean_distance,
        summary.overlap_percent,
        summary.circularity,
        summary.largest_cluster,
        summary.stand_off_percent,
    ]
}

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

impl Table {
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, |(_, c)| c.len())
    }

    /// The column called `name`.
    pub fn column(&self, name: &str) -> Option<&Column> {
        self.columns.iter().find(|(n, _)| n == name).map(|(_, c)| c)
    }

    /// The runs' table: parameters, repetition, seed, each metric's time mean and time standard
    /// deviation within the run, and the samples summarised.
    pub fn results(study: &Study, rows: &[RunRow]) -> Self {
        let mut columns = parameter_columns(study, rows.iter().map(|r| &r.values));
        columns.push((
            "repetition".into(),
            Column::Counts(rows.iter().map(|r| u64::from(r.repetition)).collect()),
        ));
        columns.push((
            "seed".into(),
            Column::Counts(rows.iter().map(|r| r.seed).collect()),
        ));
        for (k, metric) in METRICS.iter().enumerate() {
            let of = |f: fn(&Stat) -> f64| {
                rows.iter()
                    .map(|r| r.summary.as_ref().map_or(f64::NAN, |s| f(&stats(s)[k])))
                    .collect()
            };
            columns.push((metric.to_string(), Column::Numbers(of(|s| s.mean))));
            columns.push((format!("{metric}_time_std"), Column::Numbers(of(|s| s.std))));
        }
        columns.push((
            "samples".into(),
            Column::Counts(rows.iter().map(|r| r.samples as u64).collect()),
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
    pub fn aggregate(study: &Study, rows: &[RunRow]) -> Self {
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
        for (k, metric) in METRICS.iter().enumerate() {
            let (means, stds): (Vec<f64>, Vec<f64>) = summaries
                .iter()
                .map(|runs| mean_and_sample_std(runs.iter().map(|s| stats(s)[k].mean)))
                .unzip();
            columns.push((format!("{metric}_mean"), Column::Numbers(means)));
            columns.push((format!("{metric}_std"), Column::Numbers(stds)));
        }
        for (name, value) in fault_columns() {
            let (means, stds): (Vec<f64>, Vec<f64>) = cells
                .iter()
                .map(|(_, members)| {
                    mean_and_sample_std(
                        members.iter().filter_map(|r| r.faults.as_ref().map(&value)),
                    )
                })
                .unzip();
            columns.push((format!("{name}_mean"), Column::Numbers(means)));
            columns.push((format!("{name}_std"), Column::Numbers(stds)));
        }
        Table { columns }
    }

    /// Writes the table as CSV with a header row.
    pub fn write_csv(&self, path: &Path) -> Result<(), String> {
        let fail = |e: String| format!("{}: {e}", path.display());
        let mut writer = csv::Writer::from_writer(AtomicFile::create(path)?);
        writer
            .write_record(self.columns.iter().map(|(n, _)| n))
            .map_err(|e| fail(e.to_string()))?;
        for row in 0..self.rows() {
            writer
                .write_record(self.columns.iter().map(|(_, c)| c.cell(row)))
                .map_err(|e| fail(e.to_string()))?;
        }
        let file = writer.into_inner().map_err(|e| fail(e.to_string()))?;
        file.finish().map(|_| ())
    }

    /// Writes the table as one Parquet row group: numbers as DOUBLE, counts as unsigned INT64,
    /// text as UTF-8.
    pub fn write_parquet(&self, path: &Path) -> Result<(), String> {
        let fail = |e: String| format!("{}: {e}", path.display());
        let fields = self
            .columns
            .iter()
            .map(|(name, column)| {
                let (physical, converted) = match column {
                    Column::Numbers(_) => (PhysicalType::DOUBLE, ConvertedType::NONE),
                    Column::Counts(_) => (PhysicalType::INT64, ConvertedType::UINT_64),
                    Column::Texts(_) => (PhysicalType::BYTE_ARRAY, ConvertedType::UTF8),
                };
                Type::primitive_type_builder(name, physical)
                    .with_repetition(Repetition::REQUIRED)
                    .with_converted_type(converted)
                    .build()
                    .map(Arc::new)
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| fail(e.to_string()))?;
        let schema = Type::group_type_builder("results")
            .with_fields(fields)
            .build()
            .map_err(|e| fail(e.to_string()))?;
        let file = AtomicFile::create(path)?;
        let write = || -> parquet::errors::Result<AtomicFile> {
            let properties = Arc::new(WriterProperties::builder().build());
            let mut writer = SerializedFileWriter::new(file, Arc::new(schema), properties)?;
            let mut group = writer.next_row_group()?;
            let mut index = 0;
            while let Some(mut column) = group.next_column()? {
                match &self.columns[index].1 {
                    Column::Numbers(v) => {
                        column.typed::<DoubleType>().write_batch(v, None, None)?;
                    }
                    Column::Counts(v) => {
                        let bits: Vec<i64> = v.iter().map(|&x| x as i64).collect();
                        column.typed::<Int64Type>().write_batch(&bits, None, None)?;
                    }
                    Column::Texts(v) => {
                        let bytes: Vec<ByteArray> =
                            v.iter().map(|s| ByteArray::from(s.as_str())).collect();
                        column
                            .typed::<ByteArrayType>()
                            .write_batch(&bytes, None, None)?;
                    }
                }
                column.close()?;
                index += 1;
            }
            group.close()?;
            writer.into_inner()
        };
        let file = write().map_err(|e| fail(e.to_string()))?;
        file.finish().map(|_| ())
    }
}

/// Reads a table written by [`Table::write_csv`]; columns whose every cell is a number become
/// numbers.
pub fn read_csv(path: &Path) -> Result<Table, String> {
    let fail = |e: String| format!("{}: {e}", path.display());
    let mut reader = csv::Reader::from_path(path).map_err(|e| fail(e.to_string()))?;
    let names: Vec<String> = reader
        .headers()
        .map_err(|e| fail(e.to_string()))?
        .iter()
        .map(String::from)
        .collect();
    let mut cells: Vec<Vec<String>> = vec![Vec::new(); names.len()];
    for record in reader.records() {
        let record = record.map_err(|e| fail(e.to_string()))?;
        for (column, cell) in cells.iter_mut().zip(record.iter()) {
            column.push(cell.to_string());
        }
    }
    Ok(Table {
        columns: names
            .into_iter()
            .zip(cells)
            .map(|(name, texts)| (name, Column::of_texts(texts)))
            .collect(),
    })
}

impl Column {
    /// The column's numbers, if it holds numbers.
    pub fn numbers(&self) -> Option<Vec<f64>> {
        match self {
            Column::Numbers(v) => Some(v.clone()),
            Column::Counts(v) => Some(v.iter().map(|&x| x as f64).collect()),
            Column::Texts(_) => None,
        }
    }
}

/// Writes `text` to `path` whole, or not at all.
pub(crate) fn write_atomically(path: &Path, text: &str) -> Result<(), String> {
    vswarm_output::write_atomically(path, text.as_bytes())
}

/// Swept parameters (from each row) then fixed ones (the same in every row).
fn parameter_columns<'a>(
    study: &Study,
    rows: impl Iterator<Item = &'a std::collections::BTreeMap<String, String>> + Clone,
) -> Vec<(String, Column)> {
    let mut columns: Vec<(String, Column)> = study
        .swept
        .iter()
        .map(|(name, _)| {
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

/// Mean and sample standard deviation (n - 1), NaN-free inputs assumed; NaN std below two.
fn mean_and_sample_std(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let values: Vec<f64> = values.filter(|v| !v.is_nan()).collect();
    let n = values.len();
    if n == 0 {
        return (f64::NAN, f64::NAN);
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    if n < 2 {
        return (mean, f64::NAN);
    }
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    (mean, var.sqrt())
}

/// Writes `results.csv`, `results.parquet` and `aggregate.csv` into `dir`.
pub fn write_tables(study: &Study, rows: &[RunRow], dir: &Path) -> Result<(), String> {
    let results = Table::results(study, rows);
    results.write_csv(&dir.join("results.csv"))?;
    results.write_parquet(&dir.join("results.parquet"))?;
    Table::aggregate(study, rows).write_csv(&dir.join("aggregate.csv"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_std_over_repetitions() {
        let (m, s) = mean_and_sample_std([1.0, 3.0].into_iter());
        assert_eq!((m, s), (2.0, 2f64.sqrt()));
        let (m, s) = mean_and_sample_std([5.0, f64::NAN].into_iter());
        assert_eq!(m, 5.0);
        assert!(s.is_nan());
    }
}
