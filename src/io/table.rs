//! Writing tables of named columns as CSV (fixed decimals per column, empty cell for a missing
//! value) or Parquet (zstd, nulls), by file extension, atomically.

use crate::error::{Error, Result};
use crate::io::{PendingFile, write_atomic};
use polars::prelude::*;
use std::fmt::Write as _;
use std::path::Path;

/// One column's values (serialised for `run --report-only`: a missing number as `null`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Values {
    /// Numbers written with `decimals` places; NaN is a missing value.
    F64 {
        /// The numbers (NaN written as an empty cell).
        #[serde(with = "missing_as_null")]
        values: Vec<f64>,
        /// Decimals written in CSV.
        decimals: usize,
    },
    /// Integers.
    Int(Vec<i64>),
    /// Text.
    Text(Vec<String>),
}

/// A named column.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TableColumn {
    /// Column name (header).
    pub name: String,
    /// The values.
    pub values: Values,
}

impl TableColumn {
    /// A number column written with `decimals` places.
    pub fn f64(name: &str, values: Vec<f64>, decimals: usize) -> Self {
        Self {
            name: name.to_string(),
            values: Values::F64 { values, decimals },
        }
    }
    /// An integer column.
    pub(crate) fn int(name: &str, values: Vec<i64>) -> Self {
        Self {
            name: name.to_string(),
            values: Values::Int(values),
        }
    }
    /// A text column.
    pub fn text(name: &str, values: Vec<String>) -> Self {
        Self {
            name: name.to_string(),
            values: Values::Text(values),
        }
    }
    /// Row `r` as the CSV writes it, unquoted: a number with the column's decimals (empty when
    /// missing or not finite), an integer, or the text.
    pub fn cell(&self, r: usize) -> String {
        match &self.values {
            Values::F64 { values, decimals } => {
                let v = values[r];
                if v.is_finite() {
                    format!("{:.*}", decimals, v)
                } else {
                    String::new()
                }
            }
            Values::Int(v) => v[r].to_string(),
            Values::Text(v) => v[r].clone(),
        }
    }

    /// Rows.
    pub(crate) fn len(&self) -> usize {
        match &self.values {
            Values::F64 { values, .. } => values.len(),
            Values::Int(v) => v.len(),
            Values::Text(v) => v.len(),
        }
    }
}

/// Writes `columns` to `path` (`.csv` or `.parquet`).
pub fn write_table(path: &Path, columns: &[TableColumn]) -> Result<()> {
    let rows = columns.first().map(TableColumn::len).unwrap_or(0);
    if columns.iter().any(|c| c.len() != rows) {
        return Err(Error::Invalid(format!(
            "{}: internal error: columns of different lengths",
            path.display()
        )));
    }
    match path.extension().and_then(|e| e.to_str()) {
        Some("parquet") | Some("pq") => write_parquet(path, columns, rows),
        Some("csv") => write_atomic(path, csv_text(columns, rows).as_bytes()),
        _ => Err(Error::input(
            path,
            "file name",
            "unknown output format: expected a .csv or .parquet file name",
        )),
    }
}

/// The CSV text of a table (also used for Markdown-free previews in tests).
pub(crate) fn csv_text(columns: &[TableColumn], rows: usize) -> String {
    let mut s = String::with_capacity(rows * columns.len() * 10 + 64);
    let names: Vec<&str> = columns.iter().map(|c| c.name.as_str()).collect();
    s.push_str(&names.join(","));
    s.push('\n');
    for r in 0..rows {
        for (k, c) in columns.iter().enumerate() {
            if k > 0 {
                s.push(',');
            }
            let t = c.cell(r);
            if t.contains([',', '"', '\n']) {
                let _ = write!(s, "\"{}\"", t.replace('"', "\"\""));
            } else {
                s.push_str(&t);
            }
        }
        s.push('\n');
    }
    s
}

/// Numbers with NaN (and ±∞, which the CSV leaves empty too) as `null`, read back as NaN.
mod missing_as_null {
    use serde::{Deserialize, Deserializer, Serializer};

    pub(crate) fn serialize<S: Serializer>(values: &[f64], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(values.iter().map(|v| v.is_finite().then_some(*v)))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        let values: Vec<Option<f64>> = Vec::deserialize(d)?;
        Ok(values.into_iter().map(|v| v.unwrap_or(f64::NAN)).collect())
    }
}

fn write_parquet(path: &Path, columns: &[TableColumn], rows: usize) -> Result<()> {
    let cols: Vec<Column> = columns
        .iter()
        .map(|c| match &c.values {
            Values::F64 { values, .. } => Column::new(
                c.name.as_str().into(),
                values
                    .iter()
                    .map(|v| v.is_finite().then_some(*v))
                    .collect::<Vec<Option<f64>>>(),
            ),
            Values::Int(v) => Column::new(c.name.as_str().into(), v.clone()),
            Values::Text(v) => Column::new(c.name.as_str().into(), v.clone()),
        })
        .collect();
    let mut df = DataFrame::new(rows, cols)
        .map_err(|e| Error::Invalid(format!("{}: {e}", path.display())))?;
    let pending = PendingFile::new(path)?;
    let f = std::fs::File::create(pending.path()).map_err(|e| Error::io(path, e))?;
    ParquetWriter::new(f)
        .with_compression(ParquetCompression::Zstd(None))
        .finish(&mut df)
        .map_err(|e| Error::Invalid(format!("{}: writing Parquet: {e}", path.display())))?;
    pending.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_has_fixed_decimals_and_empty_missing_cells() {
        let cols = [
            TableColumn::f64("a", vec![1.0, f64::NAN], 2),
            TableColumn::text("b", vec!["x".into(), "y,z".into()]),
            TableColumn::int("c", vec![3, -1]),
        ];
        assert_eq!(csv_text(&cols, 2), "a,b,c\n1.00,x,3\n,\"y,z\",-1\n");
    }

    #[test]
    fn parquet_round_trips_through_the_reader() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("t.parquet");
        write_table(&p, &[TableColumn::f64("t", vec![1.0, 2.5], 3)]).unwrap();
        let cols = crate::io::columns::read_numeric_columns(&p, &["t"], &[]).unwrap();
        assert_eq!(cols.required[0], vec![1.0, 2.5]);
    }

    /// The file `write_table` writes for a `.csv` name is the text written out here by hand
    /// (quotes doubled inside a quoted cell, ±∞ left empty like NaN), and an unknown extension
    /// is refused naming the file.
    #[test]
    fn a_csv_file_is_the_text_by_hand_and_other_names_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("t.csv");
        let cols = [
            TableColumn::f64("v", vec![0.125, f64::INFINITY, -2.0], 1),
            TableColumn::text("s", vec!["a\"b".into(), "".into(), "line\nbreak".into()]),
        ];
        write_table(&p, &cols).unwrap();
        assert_eq!(
            std::fs::read_to_string(&p).unwrap(),
            "v,s\n0.1,\"a\"\"b\"\n,\n-2.0,\"line\nbreak\"\n"
        );
        let e = write_table(&dir.path().join("t.txt"), &cols)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("t.txt") && e.contains("unknown output format"),
            "{e}"
        );
        let short = [
            TableColumn::int("a", vec![1]),
            TableColumn::int("b", vec![]),
        ];
        assert!(
            write_table(&p, &short).is_err(),
            "columns of different lengths"
        );
    }

    /// `run --report-only` reads the columns back from JSON: a missing number (NaN, ±∞) is
    /// `null` there and NaN again after, every other value and the decimals unchanged.
    #[test]
    fn columns_round_trip_through_json_with_missing_numbers_as_null() {
        let cols = vec![
            TableColumn::f64("v", vec![1.5, f64::NAN, f64::NEG_INFINITY], 3),
            TableColumn::int("n", vec![7, 0, -3]),
            TableColumn::text("s", vec!["x".into(), "".into(), "z".into()]),
        ];
        let json = serde_json::to_string(&cols).unwrap();
        assert!(json.contains("[1.5,null,null]"), "{json}");
        let back: Vec<TableColumn> = serde_json::from_str(&json).unwrap();
        assert_eq!(csv_text(&back, 3), csv_text(&cols, 3));
        assert_eq!(back[0].cell(0), "1.500");
        assert!(matches!(&back[0].values, Values::F64 { values, .. } if values[1].is_nan()));
    }
}
