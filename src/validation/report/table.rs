//! Markdown tables of the report, and number lists in its text.

use std::path::Path;

use crate::error::{Error, Result};

/// A CSV file read back as named columns of numbers (text cells become NaN).
pub struct Table {
    pub(super) headers: Vec<String>,
    pub(super) rows: Vec<Vec<String>>,
}

impl Table {
    /// Reads `path`.
    pub fn read(path: &Path) -> Result<Table> {
        let mut r = csv::Reader::from_path(path).map_err(|e| Error::io(path, e))?;
        let headers = r.headers().map_err(|e| Error::io(path, e))?.iter().map(String::from).collect();
        let mut rows = Vec::new();
        for rec in r.records() {
            rows.push(rec.map_err(|e| Error::io(path, e))?.iter().map(String::from).collect());
        }
        Ok(Table { headers, rows })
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

pub(super) fn fmt_list(v: &[f64], digits: usize) -> String {
    v.iter().map(|x| format!("{x:.digits$}")).collect::<Vec<_>>().join(" / ")
}
