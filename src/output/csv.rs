//! CSV tables: read back by column name, logged row by row as a run goes, or written at once.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// A CSV file read back as named columns of numbers (text cells become NaN).
pub struct CsvTable {
    headers: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl CsvTable {
    /// Reads `path`.
    pub fn read(path: &Path) -> Result<CsvTable> {
        let mut r = csv::Reader::from_path(path).map_err(|e| Error::io(path, e))?;
        let headers = r.headers().map_err(|e| Error::io(path, e))?.iter().map(String::from).collect();
        let mut rows = Vec::new();
        for rec in r.records() {
            rows.push(rec.map_err(|e| Error::io(path, e))?.iter().map(String::from).collect());
        }
        Ok(CsvTable { headers, rows })
    }

    /// The column names.
    pub fn headers(&self) -> &[String] {
        &self.headers
    }

    /// The column at `index` as numbers.
    pub fn column_at(&self, index: usize) -> Vec<f64> {
        self.rows.iter().map(|r| r.get(index).and_then(|c| c.parse().ok()).unwrap_or(f64::NAN)).collect()
    }

    /// The column called `name` as numbers (empty if there is none).
    pub fn column(&self, name: &str) -> Vec<f64> {
        match self.headers.iter().position(|h| h == name) {
            Some(i) => self.column_at(i),
            None => Vec::new(),
        }
    }

    /// The text column called `name`.
    pub fn text(&self, name: &str) -> Vec<String> {
        match self.headers.iter().position(|h| h == name) {
            Some(i) => self.rows.iter().map(|r| r.get(i).cloned().unwrap_or_default()).collect(),
            None => Vec::new(),
        }
    }

    /// Pairs of two columns.
    pub fn xy(&self, x: &str, y: &str) -> Vec<(f64, f64)> {
        self.column(x).into_iter().zip(self.column(y)).collect()
    }
}

/// A CSV file written row by row and flushed as it goes, so an interrupted run keeps
/// what it had. Column names carry units (`axial_strain`, `sigma1_kpa`, ...).
pub struct CsvLog {
    path: PathBuf,
    writer: csv::Writer<std::fs::File>,
    columns: usize,
    /// The indices of the serialized fields written, when some are left out.
    keep: Option<Vec<usize>>,
}

impl CsvLog {
    /// Creates `path` with the header `columns`.
    pub fn create(path: impl AsRef<Path>, columns: &[&str]) -> Result<CsvLog> {
        let path = path.as_ref().to_path_buf();
        // The header is written here, so csv must not write one of its own on `serialize`.
        let mut writer =
            csv::WriterBuilder::new().has_headers(false).from_path(&path).map_err(|e| Error::io(&path, e))?;
        writer.write_record(columns).map_err(|e| Error::io(&path, e))?;
        writer.flush().map_err(|e| Error::io(&path, e))?;
        Ok(CsvLog { path, writer, columns: columns.len(), keep: None })
    }

    /// Creates `path` for rows of `T`, with `T`'s field names as the header; write them with
    /// [`CsvLog::serialize`], which keeps every float's shortest exact form and writes
    /// counts as integers.
    pub fn for_rows<T: serde::Serialize + Default>(path: impl AsRef<Path>) -> Result<CsvLog> {
        let header = csv_header::<T>(path.as_ref())?;
        let refs: Vec<&str> = header.iter().map(|s| s.as_str()).collect();
        CsvLog::create(path, &refs)
    }

    /// As [`CsvLog::for_rows`], without the columns named in `omit` (those that mean
    /// nothing for the case, as the bag's tensions for the soil without a bag).
    pub fn for_rows_without<T: serde::Serialize + Default>(path: impl AsRef<Path>, omit: &[&str]) -> Result<CsvLog> {
        let header = csv_header::<T>(path.as_ref())?;
        let keep: Vec<usize> = (0..header.len()).filter(|&i| !omit.contains(&header[i].as_str())).collect();
        let refs: Vec<&str> = keep.iter().map(|&i| header[i].as_str()).collect();
        let mut log = CsvLog::create(path, &refs)?;
        if keep.len() < header.len() {
            log.keep = Some(keep);
        }
        Ok(log)
    }

    /// Appends one row of a type with named fields and flushes it.
    pub fn serialize<T: serde::Serialize>(&mut self, row: &T) -> Result<()> {
        match &self.keep {
            None => self.writer.serialize(row).map_err(|e| Error::io(&self.path, e))?,
            Some(keep) => {
                let all = record_of(row, &self.path)?;
                self.writer.write_record(keep.iter().map(|&i| &all[i])).map_err(|e| Error::io(&self.path, e))?;
            }
        }
        self.writer.flush().map_err(|e| Error::io(&self.path, e))
    }

    /// Appends one row of numbers and flushes it.
    pub fn row(&mut self, values: &[f64]) -> Result<()> {
        debug_assert_eq!(values.len(), self.columns);
        self.writer.write_record(values.iter().map(|v| format!("{v:e}"))).map_err(|e| Error::io(&self.path, e))?;
        self.writer.flush().map_err(|e| Error::io(&self.path, e))
    }
}

/// The field names of `T` as csv's serde support writes them (`path` names the file for a
/// message).
fn csv_header<T: serde::Serialize + Default>(path: &Path) -> Result<Vec<String>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.serialize(T::default()).map_err(|e| Error::io(path, e))?;
    let bytes = w.into_inner().map_err(|e| Error::io(path, e.into_error()))?;
    let mut r = csv::Reader::from_reader(bytes.as_slice());
    let header = r.headers().map_err(|e| Error::io(path, e))?;
    Ok(header.iter().map(|s| s.to_string()).collect())
}

/// One row of `T` as csv's serde support writes it, field by field.
fn record_of<T: serde::Serialize>(row: &T, path: &Path) -> Result<csv::StringRecord> {
    let mut w = csv::WriterBuilder::new().has_headers(false).from_writer(Vec::new());
    w.serialize(row).map_err(|e| Error::io(path, e))?;
    let bytes = w.into_inner().map_err(|e| Error::io(path, e.into_error()))?;
    let mut r = csv::ReaderBuilder::new().has_headers(false).from_reader(bytes.as_slice());
    r.records().next().unwrap_or_else(|| Ok(csv::StringRecord::new())).map_err(|e| Error::io(path, e))
}

/// Writes a whole table of rows of `T` at once, `T`'s field names as the header.
pub fn write_rows<T: serde::Serialize + Default>(path: impl AsRef<Path>, rows: &[T]) -> Result<()> {
    write_rows_without(path, rows, &[])
}

/// As [`write_rows`], without the columns named in `omit`.
pub fn write_rows_without<T: serde::Serialize + Default>(
    path: impl AsRef<Path>,
    rows: &[T],
    omit: &[&str],
) -> Result<()> {
    let mut log = CsvLog::for_rows_without::<T>(path, omit)?;
    for r in rows {
        log.serialize(r)?;
    }
    Ok(())
}

/// Writes a whole table at once.
pub fn write_csv(path: impl AsRef<Path>, columns: &[&str], rows: &[Vec<f64>]) -> Result<()> {
    let mut log = CsvLog::create(path, columns)?;
    for r in rows {
        log.row(r)?;
    }
    Ok(())
}

/// Writes `v` as `format!("{v:e}")` does (the form of every number the CSV logs hold),
/// for a serde row's float fields.
pub fn exponent_form<S: serde::Serializer>(v: &f64, s: S) -> std::result::Result<S::Ok, S::Error> {
    s.collect_str(&format_args!("{v:e}"))
}
