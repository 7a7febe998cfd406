//! Column reading shared by every reader of user tables (recordings, marks, tables, truth): CSV (every cell parsed here, so an error can
//! name its row) or Parquet (typed columns cast to f64), by file extension.

use crate::error::{Error, Result};
use polars::prelude::*;
use std::io::{Cursor, Read};
use std::path::Path;

/// Where a table comes from: a file, or bytes already in memory (a pipe, an archive member, a
/// fuzzer's input) with the name messages give them; the name's extension tells the format.
#[derive(Debug, Clone, Copy)]
pub enum Source<'a> {
    /// A CSV or Parquet file.
    File(&'a Path),
    /// CSV or Parquet bytes.
    Bytes {
        /// What messages call the data (and its format by extension).
        name: &'a Path,
        /// The file's content.
        bytes: &'a [u8],
    },
}

impl Source<'_> {
    /// The name messages give the data.
    pub fn name(&self) -> &Path {
        match self {
            Source::File(p) => p,
            Source::Bytes { name, .. } => name,
        }
    }
}

/// Reads everything from `reader` (for the `_from` readers).
fn read_all(mut reader: impl Read, name: &Path) -> Result<Vec<u8>> {
    let mut bytes = Vec::new();
    reader
        .read_to_end(&mut bytes)
        .map_err(|e| Error::io(name, e))?;
    Ok(bytes)
}

/// Required columns (all rows, in order) and optional ones (`None` when absent).
#[derive(Debug)]
pub struct NumericColumns {
    /// The required columns, in the order asked.
    pub required: Vec<Vec<f64>>,
    /// The optional columns, `None` when absent.
    pub optional: Vec<Option<Vec<f64>>>,
}

/// Numeric columns plus one optional text column (empty strings when absent).
#[derive(Debug)]
pub(crate) struct MixedColumns {
    /// The numeric columns, in the order asked.
    pub numbers: Vec<Vec<f64>>,
    /// The text column (empty strings when absent).
    pub text: Vec<String>,
}

enum Format {
    Csv,
    Parquet,
}

fn format_of(path: &Path) -> Result<Format> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
        .as_deref()
    {
        Some("csv") => Ok(Format::Csv),
        Some("parquet") | Some("pq") => Ok(Format::Parquet),
        _ => Err(Error::input(
            path,
            "file name",
            "unknown format: expected a .csv or .parquet file",
        )),
    }
}

/// Reads a whole table into a data frame; CSV cells stay text so they are parsed (and blamed) here.
fn read_frame(src: &Source) -> Result<(DataFrame, Format)> {
    let (df, fmt) = read_frame_or_header(src)?;
    if df.height() == 0 {
        return Err(Error::input(
            src.name(),
            "file",
            "no data rows (only a header)",
        ));
    }
    Ok((df, fmt))
}

/// [`read_frame`], a header without rows allowed.
fn read_frame_or_header(src: &Source) -> Result<(DataFrame, Format)> {
    let path = src.name();
    let empty = match src {
        Source::File(p) => std::fs::metadata(p).map_err(|e| Error::io(p, e))?.len() == 0,
        Source::Bytes { bytes, .. } => bytes.is_empty(),
    };
    if empty {
        return Err(Error::input(path, "file", "the file is empty"));
    }
    let fmt = format_of(path)?;
    let polars_err = |e: PolarsError| Error::input(path, "file", format!("cannot be read: {e}"));
    let csv = || {
        CsvReadOptions::default()
            .with_has_header(true)
            .with_infer_schema_length(Some(0))
    };
    let df = match (&fmt, src) {
        (Format::Csv, Source::File(p)) => csv()
            .try_into_reader_with_file_path(Some(p.to_path_buf()))
            .and_then(|r| r.finish()),
        (Format::Csv, Source::Bytes { bytes, .. }) => csv()
            .into_reader_with_file_handle(Cursor::new(*bytes))
            .finish(),
        (Format::Parquet, Source::File(p)) => {
            let f = std::fs::File::open(p).map_err(|e| Error::io(p, e))?;
            ParquetReader::new(f).finish()
        }
        (Format::Parquet, Source::Bytes { bytes, .. }) => {
            ParquetReader::new(Cursor::new(*bytes)).finish()
        }
    }
    .map_err(polars_err)?;
    Ok((df, fmt))
}

/// Where data row `row` (0-based) of `path` is, for messages: "row N (line N+1)" in a CSV file
/// (the header is line 1), "row N" in Parquet.
pub(crate) fn row_place(path: &Path, row: usize) -> String {
    match format_of(path) {
        Ok(Format::Parquet) => line_of(&Format::Parquet, row),
        _ => line_of(&Format::Csv, row),
    }
}

fn line_of(fmt: &Format, row: usize) -> String {
    match fmt {
        Format::Csv => format!("row {} (line {})", row + 1, row + 2),
        Format::Parquet => format!("row {}", row + 1),
    }
}

fn missing(path: &Path, df: &DataFrame, name: &str) -> Error {
    let have: Vec<String> = df
        .get_column_names()
        .iter()
        .map(|s| s.to_string())
        .collect();
    Error::input(
        path,
        format!("column `{name}`"),
        format!(
            "missing (the file has: {}); rename it in the recording's `columns` table if it is \
             called something else",
            have.join(", ")
        ),
    )
}

/// One numeric column, every value finite.
fn numeric(path: &Path, df: &DataFrame, fmt: &Format, name: &str) -> Result<Vec<f64>> {
    let col = df.column(name).map_err(|_| missing(path, df, name))?;
    let place = |row: usize| format!("{}, column `{name}`", line_of(fmt, row));
    let mut out = Vec::with_capacity(df.height());
    if let Ok(text) = col.str() {
        for (row, cell) in text.iter().enumerate() {
            let cell = cell.map(str::trim).unwrap_or("");
            if cell.is_empty() {
                return Err(Error::input(
                    path,
                    place(row),
                    "empty cell; expected a number",
                ));
            }
            let v: f64 = cell
                .parse()
                .map_err(|_| Error::input(path, place(row), format!("`{cell}` is not a number")))?;
            if !v.is_finite() {
                return Err(Error::input(
                    path,
                    place(row),
                    format!("{cell} is not finite"),
                ));
            }
            out.push(v);
        }
        return Ok(out);
    }
    let cast = col.cast(&DataType::Float64).map_err(|e| {
        Error::input(
            path,
            format!("column `{name}`"),
            format!("not numeric: {e}"),
        )
    })?;
    let values = cast.f64().map_err(|e| {
        Error::input(
            path,
            format!("column `{name}`"),
            format!("not numeric: {e}"),
        )
    })?;
    for (row, v) in values.iter().enumerate() {
        match v {
            None => {
                return Err(Error::input(
                    path,
                    place(row),
                    match fmt {
                        Format::Csv => "empty cell; expected a number",
                        Format::Parquet => "missing value (null); expected a number",
                    },
                ));
            }
            Some(v) if !v.is_finite() => {
                return Err(Error::input(path, place(row), format!("{v} is not finite")));
            }
            Some(v) => out.push(v),
        }
    }
    Ok(out)
}

/// A CSV file read with `columns` typed as f64 by polars (other columns as text): a third of the
/// memory of all-text cells on long recordings. `None` if polars cannot parse a cell (or
/// anything else fails): the caller then reads the file as text to name the bad cell.
fn read_csv_typed(src: &Source, columns: &[&str]) -> Option<DataFrame> {
    let schema: Schema = columns
        .iter()
        .map(|c| Field::new((*c).into(), DataType::Float64))
        .collect();
    let options = CsvReadOptions::default()
        .with_has_header(true)
        .with_infer_schema_length(Some(0))
        .with_schema_overwrite(Some(Arc::new(schema)));
    let df = match src {
        Source::File(p) => options
            .try_into_reader_with_file_path(Some(p.to_path_buf()))
            .and_then(|r| r.finish()),
        Source::Bytes { bytes, .. } => options
            .into_reader_with_file_handle(Cursor::new(*bytes))
            .finish(),
    }
    .ok()?;
    let typed = columns.iter().all(|c| {
        df.column(c)
            .map_or(true, |col| col.dtype() == &DataType::Float64)
    });
    (typed && df.height() > 0).then_some(df)
}

/// Reads `required` (error if absent) and `optional` numeric columns from a CSV or Parquet file.
pub fn read_numeric_columns(
    path: &Path,
    required: &[&str],
    optional: &[&str],
) -> Result<NumericColumns> {
    read_numeric_columns_in(&Source::File(path), required, optional)
}

/// [`read_numeric_columns`] of CSV or Parquet bytes from `reader`; `name` names them in
/// messages and tells the format by its extension.
pub fn read_numeric_columns_from(
    reader: impl Read,
    name: &Path,
    required: &[&str],
    optional: &[&str],
) -> Result<NumericColumns> {
    let bytes = read_all(reader, name)?;
    read_numeric_columns_in(
        &Source::Bytes {
            name,
            bytes: &bytes,
        },
        required,
        optional,
    )
}

/// [`read_numeric_columns`] of any [`Source`].
pub(crate) fn read_numeric_columns_in(
    src: &Source,
    required: &[&str],
    optional: &[&str],
) -> Result<NumericColumns> {
    let path = src.name();
    let typed = match format_of(path) {
        Ok(Format::Csv) => {
            let all: Vec<&str> = required.iter().chain(optional).copied().collect();
            read_csv_typed(src, &all)
        }
        _ => None,
    };
    let (df, fmt) = match typed {
        Some(df) => (df, Format::Csv),
        None => read_frame(src)?,
    };
    let required = required
        .iter()
        .map(|n| numeric(path, &df, &fmt, n))
        .collect::<Result<Vec<_>>>()?;
    let optional = optional
        .iter()
        .map(|n| match df.column(n) {
            Ok(_) => numeric(path, &df, &fmt, n).map(Some),
            Err(_) => Ok(None),
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(NumericColumns { required, optional })
}

/// Reads numeric columns and one optional text column.
pub(crate) fn read_columns_with_text(
    path: &Path,
    numbers: &[&str],
    text: &str,
) -> Result<MixedColumns> {
    let (df, fmt) = read_frame(&Source::File(path))?;
    let numbers = numbers
        .iter()
        .map(|n| numeric(path, &df, &fmt, n))
        .collect::<Result<Vec<_>>>()?;
    let text = match df.column(text) {
        Ok(c) => {
            let c = c.cast(&DataType::String).map_err(|e| {
                Error::input(path, format!("column `{text}`"), format!("not text: {e}"))
            })?;
            let s = c
                .str()
                .map_err(|e| Error::input(path, format!("column `{text}`"), e.to_string()))?;
            s.iter().map(|v| v.unwrap_or("").to_string()).collect()
        }
        Err(_) => vec![String::new(); df.height()],
    };
    Ok(MixedColumns { numbers, text })
}

/// Required text columns, and optional ones (`None` when absent).
pub(crate) type TextColumns = (Vec<Vec<String>>, Vec<Option<Vec<String>>>);

/// Text columns of a CSV or Parquet file: `required` (error if absent) and `optional` (`None`
/// when absent); missing cells are empty strings.
pub fn read_text_columns(path: &Path, required: &[&str], optional: &[&str]) -> Result<TextColumns> {
    read_text_columns_in(&Source::File(path), required, optional)
}

/// [`read_text_columns`] of CSV or Parquet bytes from `reader`, named `name` in messages.
pub fn read_text_columns_from(
    reader: impl Read,
    name: &Path,
    required: &[&str],
    optional: &[&str],
) -> Result<TextColumns> {
    let bytes = read_all(reader, name)?;
    read_text_columns_in(
        &Source::Bytes {
            name,
            bytes: &bytes,
        },
        required,
        optional,
    )
}

/// [`read_text_columns`] of any [`Source`].
pub(crate) fn read_text_columns_in(
    src: &Source,
    required: &[&str],
    optional: &[&str],
) -> Result<TextColumns> {
    let path = src.name();
    let (df, _) = read_frame(src)?;
    let text = |name: &str| -> Result<Vec<String>> {
        let c = df.column(name).map_err(|_| missing(path, &df, name))?;
        let c = c.cast(&DataType::String).map_err(|e| {
            Error::input(path, format!("column `{name}`"), format!("not text: {e}"))
        })?;
        let s = c
            .str()
            .map_err(|e| Error::input(path, format!("column `{name}`"), e.to_string()))?;
        Ok(s.iter()
            .map(|v| v.unwrap_or("").trim().to_string())
            .collect())
    };
    let req = required
        .iter()
        .map(|n| text(n))
        .collect::<Result<Vec<_>>>()?;
    let opt = optional
        .iter()
        .map(|n| match df.column(n) {
            Ok(_) => text(n).map(Some),
            Err(_) => Ok(None),
        })
        .collect::<Result<Vec<_>>>()?;
    Ok((req, opt))
}

/// Every column of a table as text, in the file's order: the header and the rows (cells as the
/// file holds them, a missing cell empty). For showing our own files (the report's tables).
pub fn read_table_text(path: &Path) -> Result<(Vec<String>, Vec<Vec<String>>)> {
    let (df, _) = read_frame_or_header(&Source::File(path))?;
    let mut rows = vec![Vec::with_capacity(df.width()); df.height()];
    for c in df.columns() {
        let name = c.name().to_string();
        let c = c.cast(&DataType::String).map_err(|e| {
            Error::input(path, format!("column `{name}`"), format!("not text: {e}"))
        })?;
        let s = c
            .str()
            .map_err(|e| Error::input(path, format!("column `{name}`"), e.to_string()))?;
        for (row, v) in rows.iter_mut().zip(s.iter()) {
            row.push(v.unwrap_or("").to_string());
        }
    }
    let header = df
        .get_column_names()
        .iter()
        .map(|n| n.to_string())
        .collect();
    Ok((header, rows))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bytes_read_like_the_file_they_came_from() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("g.csv");
        let text = "t,lat\n0.0,47.1\n0.05,47.2\n";
        std::fs::write(&p, text).unwrap();
        let a = read_numeric_columns(&p, &["t", "lat"], &["alt"]).unwrap();
        let b = read_numeric_columns_from(text.as_bytes(), &p, &["t", "lat"], &["alt"]).unwrap();
        assert_eq!(a.required, b.required);
        assert_eq!(b.required[1], vec![47.1, 47.2]);
        assert!(b.optional[0].is_none());
        // A bad cell is blamed on the name, row and column, as for a file.
        let bad = "t,lat\n0.0,x\n";
        let err =
            read_numeric_columns_from(bad.as_bytes(), Path::new("pipe.csv"), &["t", "lat"], &[])
                .unwrap_err()
                .to_string();
        assert!(
            err.contains("pipe.csv") && err.contains("row 1 (line 2), column `lat`"),
            "{err}"
        );
        let (text_cols, _) =
            read_text_columns_from("a,b\nx,y\n".as_bytes(), Path::new("t.csv"), &["b"], &[])
                .unwrap();
        assert_eq!(text_cols[0], vec!["y"]);
    }

    #[test]
    fn a_table_reads_as_text_with_quoted_fields_and_empty_cells() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("t.csv");
        std::fs::write(
            &p,
            "name,n,note\n\"Ways (RO, DR, P)\",3,\"say \"\"hi\"\"\"\nx,,\n",
        )
        .unwrap();
        let (header, rows) = read_table_text(&p).unwrap();
        assert_eq!(header, ["name", "n", "note"]);
        assert_eq!(rows[0], ["Ways (RO, DR, P)", "3", "say \"hi\""]);
        assert_eq!(rows[1], ["x", "", ""]);
        std::fs::write(&p, "a,b\n").unwrap();
        assert_eq!(
            read_table_text(&p).unwrap(),
            (vec!["a".into(), "b".into()], vec![])
        );
    }
}
