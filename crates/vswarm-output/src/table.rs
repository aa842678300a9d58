//! Tables of named columns, written whole as CSV or Parquet for pandas, polars or R.

use std::path::Path;
use std::sync::Arc;

use parquet::basic::{ConvertedType, Repetition, Type as PhysicalType};
use parquet::data_type::{BoolType, ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;

use crate::AtomicFile;

/// One column of a table.
#[derive(Clone, Debug, PartialEq)]
pub enum Column {
    /// Parquet DOUBLE; NaN where there is no value.
    Numbers(Vec<f64>),
    /// Parquet unsigned INT64.
    Counts(Vec<u64>),
    /// Parquet signed INT64.
    Integers(Vec<i64>),
    /// Parquet BOOLEAN; `true`/`false` in CSV.
    Flags(Vec<bool>),
    /// Parquet UTF-8.
    Texts(Vec<String>),
    /// Parquet optional UTF-8 (null where `None`); an empty cell in CSV.
    OptionalTexts(Vec<Option<String>>),
}

impl Column {
    /// Cell `row` as text.
    pub fn cell(&self, row: usize) -> String {
        match self {
            Column::Numbers(v) => v[row].to_string(),
            Column::Counts(v) => v[row].to_string(),
            Column::Integers(v) => v[row].to_string(),
            Column::Flags(v) => v[row].to_string(),
            Column::Texts(v) => v[row].clone(),
            Column::OptionalTexts(v) => v[row].clone().unwrap_or_default(),
        }
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        match self {
            Column::Numbers(v) => v.len(),
            Column::Counts(v) => v.len(),
            Column::Integers(v) => v.len(),
            Column::Flags(v) => v.len(),
            Column::Texts(v) => v.len(),
            Column::OptionalTexts(v) => v.len(),
        }
    }

    /// Whether the column has no cells.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The column's numbers, if it holds numbers.
    pub fn numbers(&self) -> Option<Vec<f64>> {
        match self {
            Column::Numbers(v) => Some(v.clone()),
            Column::Counts(v) => Some(v.iter().map(|&x| x as f64).collect()),
            Column::Integers(v) => Some(v.iter().map(|&x| x as f64).collect()),
            _ => None,
        }
    }

    /// Numbers if every text parses as one, else text.
    pub fn of_texts(texts: Vec<String>) -> Self {
        let numbers: Option<Vec<f64>> = texts.iter().map(|t| t.parse().ok()).collect();
        numbers.map_or(Column::Texts(texts), Column::Numbers)
    }

    /// Parquet's physical and converted type, and whether cells may be null.
    fn parquet_type(&self) -> (PhysicalType, ConvertedType, Repetition) {
        const OPTIONAL: Repetition = Repetition::OPTIONAL;
        const REQUIRED: Repetition = Repetition::REQUIRED;
        match self {
            Column::Numbers(_) => (PhysicalType::DOUBLE, ConvertedType::NONE, REQUIRED),
            Column::Counts(_) => (PhysicalType::INT64, ConvertedType::UINT_64, REQUIRED),
            Column::Integers(_) => (PhysicalType::INT64, ConvertedType::INT_64, REQUIRED),
            Column::Flags(_) => (PhysicalType::BOOLEAN, ConvertedType::NONE, REQUIRED),
            Column::Texts(_) => (PhysicalType::BYTE_ARRAY, ConvertedType::UTF8, REQUIRED),
            Column::OptionalTexts(_) => (PhysicalType::BYTE_ARRAY, ConvertedType::UTF8, OPTIONAL),
        }
    }
}

/// Named columns of equal length.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Table {
    pub columns: Vec<(String, Column)>,
}

impl Table {
    /// Number of rows (that of the first column).
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, |(_, c)| c.len())
    }

    /// The column called `name`.
    pub fn column(&self, name: &str) -> Option<&Column> {
        self.columns.iter().find(|(n, _)| n == name).map(|(_, c)| c)
    }

    /// Adds a column at the end.
    pub fn push(&mut self, name: &str, column: Column) {
        self.columns.push((name.to_string(), column));
    }

    /// A column whose length differs from the first's, as an error naming both.
    fn check_lengths(&self) -> Result<(), String> {
        let rows = self.rows();
        match self.columns.iter().find(|(_, c)| c.len() != rows) {
            Some((name, c)) => Err(format!(
                "column {name} has {} rows where the table has {rows}",
                c.len()
            )),
            None => Ok(()),
        }
    }

    /// Writes the table as CSV with a header row, whole or not at all.
    pub fn write_csv(&self, path: &Path) -> Result<(), String> {
        let fail = |e: String| format!("{}: {e}", path.display());
        self.check_lengths().map_err(fail)?;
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

    /// Writes the table as one Parquet row group named `name`, uncompressed, whole or not at all.
    pub fn write_parquet(&self, path: &Path, name: &str) -> Result<(), String> {
        let fail = |e: String| format!("{}: {e}", path.display());
        self.check_lengths().map_err(fail)?;
        let fields = self
            .columns
            .iter()
            .map(|(name, column)| {
                let (physical, converted, repetition) = column.parquet_type();
                Type::primitive_type_builder(name, physical)
                    .with_repetition(repetition)
                    .with_converted_type(converted)
                    .build()
                    .map(Arc::new)
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| fail(e.to_string()))?;
        let schema = Type::group_type_builder(name)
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
                    Column::Integers(v) => {
                        column.typed::<Int64Type>().write_batch(v, None, None)?;
                    }
                    Column::Flags(v) => {
                        column.typed::<BoolType>().write_batch(v, None, None)?;
                    }
                    Column::Texts(v) => {
                        let bytes: Vec<ByteArray> =
                            v.iter().map(|s| ByteArray::from(s.as_str())).collect();
                        column
                            .typed::<ByteArrayType>()
                            .write_batch(&bytes, None, None)?;
                    }
                    Column::OptionalTexts(v) => {
                        let levels: Vec<i16> = v.iter().map(|s| i16::from(s.is_some())).collect();
                        let bytes: Vec<ByteArray> = v
                            .iter()
                            .flatten()
                            .map(|s| ByteArray::from(s.as_str()))
                            .collect();
                        column
                            .typed::<ByteArrayType>()
                            .write_batch(&bytes, Some(&levels), None)?;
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
/// numbers, the others text.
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

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Table {
        let mut t = Table::default();
        t.push("time_s", Column::Numbers(vec![0.5, f64::NAN]));
        t.push("robot", Column::Counts(vec![0, 7]));
        t.push("target", Column::Integers(vec![-3, 4]));
        t.push("touching", Column::Flags(vec![true, false]));
        t.push("mode", Column::Texts(vec!["vision".into(), "hold".into()]));
        t.push(
            "cause",
            Column::OptionalTexts(vec![None, Some("wall".into())]),
        );
        t
    }

    #[test]
    fn csv_has_a_header_and_one_line_per_row() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.csv");
        sample().write_csv(&path).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(
            text,
            "time_s,robot,target,touching,mode,cause\n0.5,0,-3,true,vision,\nNaN,7,4,false,hold,wall\n"
        );
        let back = read_csv(&path).unwrap();
        assert_eq!(back.rows(), 2);
        assert_eq!(
            back.column("target").unwrap().numbers(),
            Some(vec![-3.0, 4.0])
        );
    }

    #[test]
    fn columns_of_unequal_length_write_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let mut t = sample();
        t.push("short", Column::Numbers(vec![1.0]));
        let path = dir.path().join("t.parquet");
        let e = t.write_parquet(&path, "t").unwrap_err();
        assert!(
            e.contains("column short has 1 rows where the table has 2"),
            "{e}"
        );
        assert!(!path.exists());
    }

    #[test]
    fn parquet_starts_and_ends_with_its_magic() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.parquet");
        sample().write_parquet(&path, "t").unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[..4], b"PAR1");
        assert_eq!(&bytes[bytes.len() - 4..], b"PAR1");
    }
}
